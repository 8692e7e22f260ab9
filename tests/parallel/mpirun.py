"""Running lesph under the mpiexec of this environment (MPICH from the ``mpich`` wheel)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

from lesph import io as lio

MPIEXEC = Path(sys.executable).parent / "mpiexec"
TIMEOUT = 300


def lesph_cmd(ranks: int, *args) -> list[str]:
    """``lesph ARGS`` as a plain process (ranks = 0) or on ``ranks`` MPI ranks."""
    head = [sys.executable, "-m", "lesph"]
    if ranks:
        head = [str(MPIEXEC), "-n", str(ranks)] + head
    return head + [str(a) for a in args]


def lesph(ranks: int, *args, cwd=None, timeout=TIMEOUT, env=None) -> subprocess.CompletedProcess:
    return subprocess.run(lesph_cmd(ranks, *args), cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env=env)


def final(run: Path) -> tuple[dict, dict]:
    """The last checkpoint's arrays, particles in id order, and its attributes."""
    arrays, attrs = lio.read_checkpoint(sorted((run / "checkpoints").glob("ckpt_*.h5"))[-1])
    order = np.argsort(arrays["id"])
    return {k: v if k == "budget_work" else v[..., order] for k, v in arrays.items()}, attrs


def series(run: Path) -> tuple[list[str], list[list]]:
    cols, rows = lio.read_csv(run / "timeseries.csv")
    keep = [k for k, c in enumerate(cols) if c != "wall_s"]
    return [cols[k] for k in keep], [[r[k] for k in keep] for r in rows]


def same(a, b) -> bool:
    """Bitwise equal floats (NaN equal to NaN), or equal labels."""
    if isinstance(a, float) and isinstance(b, float):
        return np.float64(a).tobytes() == np.float64(b).tobytes()
    return a == b


def differences(ref: Path, run: Path) -> dict[str, float]:
    """Largest relative difference of ``run`` against ``ref`` per state array and over the time
    series (0.0 means bitwise equal); ``steps`` differs if the runs took different steps."""
    (a, at), (b, bt) = final(ref), final(run)
    out = {"steps": float(at["step"] != bt["step"])}
    for k in ("x", "u", "rho", "m", "id", "x_build", "budget_work"):
        if a[k].shape != b[k].shape:
            out[k] = np.inf
            continue
        scale = float(np.abs(a[k]).max()) or 1.0
        out[k] = float(np.abs(a[k] - b[k]).max()) / scale
        if out[k] == 0.0 and a[k].tobytes() != b[k].tobytes():
            out[k] = 1e-300                       # equal values, different bits (-0.0)
    ca, ra = series(ref)
    cb, rb = series(run)
    worst = 0.0 if (ca == cb and len(ra) == len(rb)) else np.inf
    for x, y in zip(ra, rb):
        for p, q in zip(x, y):
            if not same(p, q):
                worst = max(worst, abs(p - q) / max(abs(p), 1e-300)
                            if isinstance(p, float) else np.inf)
    out["series"] = worst
    return out
