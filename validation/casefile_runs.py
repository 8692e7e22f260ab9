"""What the validation scripts of case files share (examples/*.py, validation/sloshing): the
case file's module, and a run of it made once into a folder of the script's runs/ (a folder
with a checkpoint is a finished run and is reused).  A script imports it with its own folder's
parent on sys.path."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path


def module(case_file: Path):
    """The case file's module (its functions: the exact solution, the metrics)."""
    from lesph.cases import load_file
    return load_file(case_file, register_it=False).module


def run_once(case_file: Path, out: Path, settings: dict, threads: int = 0) -> Path:
    """``lesph run case_file --out out --set k=v ...`` unless ``out`` has a checkpoint."""
    if not list((out / "checkpoints").glob("*.h5")):
        sets = [a for k, v in (settings | {"numerics.threads": threads}).items()
                for a in ("--set", f"{k}={v}")]
        subprocess.run([sys.executable, "-m", "lesph", "run", str(case_file), "--out", str(out),
                        *sets, "--quiet"], check=True)
    return out
