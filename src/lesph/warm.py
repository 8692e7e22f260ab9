"""Compile a run's kernels in a child process, so that the run executes cached code only.

The process in which Numba compiles a parallel kernel runs another copy of its machine code
than the one Numba caches (docs/numerics.md, "Reproducibility"): the two copies group the
vectorised sums differently, so a run that compiles its kernels rounds differently from every
run that loads them, and a checkpoint it writes is not continued bitwise by a restart.
``lesph run`` therefore first runs one step of its own configuration at the smallest
resolution in a child process (``python -m lesph.warm``, the parameters on stdin), which
compiles and caches every kernel the run needs; the run itself then loads them all. A marker
file per configuration, source version and Numba version, beside the kernel cache, skips the
child once it has run. Where the child fails (or the cache cannot be written) the run simply
compiles its kernels itself.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

# the child's bound: a cold compile of a 3D scheme with the budget takes about a minute
TIMEOUT_S = 900


def configuration(params: dict) -> dict:
    """The parameters that decide which kernels a run compiles: the case (its dimension), the
    scheme with its parameters (compile-time options, the default terms), the energy budget
    and the Shepard filter; values such as Re or the resolution only enter at run time."""
    from .cases import case_file
    scheme = params["scheme"]
    out = {"case": params["case"], "scheme": scheme, scheme: params[scheme],
           "energy_budget": params["numerics"]["energy_budget"]}
    src = case_file(params["case"])
    if src is not None:                      # a case file: its contents decide its setup
        out["case_sha256"] = src[1]
    return out


def small(params: dict) -> dict:
    """The same configuration at the smallest resolution a built-in case allows (a case file's
    at its own), for one step on one thread, with the Shepard filter (if any) at every
    step."""
    from .cases import BUILT_IN, taylor_green
    p = json.loads(json.dumps(params))
    case = p[p["case"]]
    # a built-in case's L_dx is its resolution; a case file's parameters mean what it says
    if "L_dx" in case and p["case"] in BUILT_IN:
        # 16: also what the packing (its own skin of 1 dx) needs for three cells
        case["L_dx"] = max(16, taylor_green.min_resolution(p["numerics"]["neighbour_skin"]))
    p["time"].update(max_steps=1)
    if case.get("settle_steps", 0) > 0:
        case["settle_steps"] = 2                  # compiles the settling's body too
    p["numerics"]["threads"] = 1
    if p["scheme"] == "sps" and p["sps"]["shepard_every"] > 0:
        p["sps"]["shepard_every"] = 1
    return p


def marker(params: dict) -> Path:
    """The marker file of a configuration, in the directory of the kernel cache."""
    import numba

    from .backends.cpu import SOURCE_HASH, cache_dir
    key = json.dumps([configuration(params), SOURCE_HASH, numba.__version__], sort_keys=True)
    return cache_dir() / f"lesph-warm-{hashlib.sha256(key.encode()).hexdigest()[:24]}"


def serial_env() -> dict:
    """This process's environment without the variables of an MPI launcher: the child is a
    plain single process, even when this one is a rank of ``mpiexec`` (it would otherwise try
    to join the launcher's job, fail, and leave the run to compile its own kernels)."""
    drop = ("PMI_", "PMIX_", "OMPI_", "MPI_LOCAL", "HYDRA_", "I_MPI_")
    return {k: v for k, v in os.environ.items() if not k.startswith(drop)}


def ensure(params: dict) -> None:
    """Compile the kernels of ``params`` in a child process unless that was done already
    (CPU backend only: a GPU kernel runs the same code whether compiled or loaded)."""
    if params["numerics"]["backend"] != "cpu":
        return
    m = marker(params)
    if m.exists():
        return
    print("lesph: compiling the kernels of this configuration (once; they are cached)",
          file=sys.stderr, flush=True)
    from .cases import case_file
    src = case_file(params["case"])
    payload = {"params": params, "case_file": str(src[0]) if src else None}
    try:
        r = subprocess.run([sys.executable, "-m", "lesph.warm"], input=json.dumps(payload),
                           capture_output=True, text=True, timeout=TIMEOUT_S,
                           env=serial_env())
    except (OSError, subprocess.SubprocessError):
        return
    if r.returncode == 0:
        try:
            m.parent.mkdir(parents=True, exist_ok=True)
            m.touch()
        except OSError:
            pass


def main() -> int:
    from .cases import load_file
    from .simulation import Simulation
    payload = json.loads(sys.stdin.read())
    if payload["case_file"]:
        load_file(payload["case_file"])
    sim = Simulation(small(payload["params"]))
    sim.initialise()
    sim.step()
    sim.record()
    sim.fields()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
