"""The version of lesph and, for a git checkout, its commit (``lesph --version``,
``versions.json`` of every run)."""

from __future__ import annotations

import subprocess
from pathlib import Path

__version__ = "0.1.0"


def git_commit() -> str | None:
    """The commit of the source tree lesph is imported from, with ``+dirty`` if it has
    uncommitted changes; None for an installed wheel or without git."""
    here = Path(__file__).resolve().parent
    try:
        r = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True,
                           text=True, timeout=5)
        if r.returncode != 0:
            return None
        sha = r.stdout.strip()
        # only the package's own files: a run directory inside the clone is not a change
        d = subprocess.run(["git", "-C", str(here), "status", "--porcelain",
                            "--untracked-files=no", "--", "."],
                           capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    return sha + ("+dirty" if d.returncode == 0 and d.stdout.strip() else "")


def describe() -> str:
    """``lesph 0.1.0 (commit 1a2b3c4d5e6f)``, or without the commit where it is not known."""
    c = git_commit()
    if c is None:
        return f"lesph {__version__}"
    sha, _, dirty = c.partition("+")
    return f"lesph {__version__} (commit {sha[:12]}{' with uncommitted changes' if dirty else ''})"
