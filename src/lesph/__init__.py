"""lesph: weakly-compressible SPH with the delta-SPH and LES-SPH schemes.

Public facade::

    from lesph import resolve, Simulation
    sim = Simulation(resolve({"case": "taylor_green"}), run_dir="runs/tg")
"""

from .version import __version__


def __getattr__(name):
    # lazy: importing lesph should not compile kernels
    if name == "Simulation":
        from .simulation import Simulation
        return Simulation
    if name == "resolve":
        from .runconfig import resolve
        return resolve
    raise AttributeError(name)
