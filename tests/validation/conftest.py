"""Shared by the tests of the validation/ scripts."""

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def cavity_script():
    """validation/lid_driven_cavity/run.py as a module (it is a script, not in a package)."""
    spec = importlib.util.spec_from_file_location(
        "cavity_run", ROOT / "validation" / "lid_driven_cavity" / "run.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod
