"""A 3D run whose initial state is a particle file written with NumPy.

    python examples/write_taylor_green_3d.py tg3d.npz --L-dx 32     # the file (NumPy only)
    lesph run examples/particles_from_numpy.py --set particles_from_numpy.file=tg3d.npz \\
        --set particles_from_numpy.L_dx=32

The case is a triply periodic cube of side L whose particles come from ``file`` (``.npz``,
``.csv``, ``.vtp`` or ``.h5``: positions and velocities, optionally density, mass or volume,
kind, id; lesph.case.read_particles), which must be spaced by dx = L / L_dx (the median
nearest distance within 15 %).  Whatever velocity field the file holds is run; the file of
examples/write_taylor_green_3d.py holds the 3D Taylor-Green vortex, and the run then equals
``lesph run taylor_green_3d`` at the same settings, bitwise.  A relative path is taken from
the directory lesph runs in; ``--restart`` continues from the run's checkpoint and does not
read the particle file again.
"""

from lesph.case import Box, Case, ConfigError, Param, Setup, read_particles, smoothing_length


def setup(p):
    L, U = p["L"], p["U"]
    dx = L / p["L_dx"]
    return Setup(dim=3, box=Box((0.0,) * 3, (L,) * 3, (True,) * 3), dx=dx,
                 h=smoothing_length(dx), rho0=p["rho0"], c0=U / p["Ma"], nu=U * L / p["Re"],
                 U=U)


def particles(p, s):
    return read_particles(p["file"], s)


def check(p, run):
    if not p["file"]:
        raise ConfigError("particles_from_numpy.file: give the particle file, e.g. --set "
                          "particles_from_numpy.file=tg3d.npz")


case = Case(
    "particles_from_numpy", setup=setup, particles=particles, check=check,
    doc="a triply periodic cube whose initial particles come from a file (e.g. written by NumPy)",
    params={
        "file": Param(str, "", "the particle file (.npz, .csv, .vtp, .h5)"),
        "L_dx": Param(int, 32, "particles per side L / dx (the file's spacing)", lo=16),
        "L": Param(float, 1.0, "cube side L (m)", lo=0.0, lo_open=True),
        "U": Param(float, 1.0, "the largest speed expected (m/s); c0 = U / Ma", lo=0.0,
                   lo_open=True),
        "Re": Param(float, 100.0, "Reynolds number U L / nu", lo=0.0, lo_open=True),
        "rho0": Param(float, 1.0, "reference density (kg/m^3)", lo=0.0, lo_open=True),
        "Ma": Param(float, 0.1, "Mach number U / c0", lo=0.0, lo_open=True, hi=0.1),
    },
    defaults={"scheme": "ql_delta_les", "time": {"t_end": 1.0},
              "output": {"snapshot_every": 0.1, "checkpoint_every": 0.5}})
