"""The cases: the built-in ones, those of case files (``lesph run my_flow.py``) and those
installed packages register under the entry-point group ``lesph.cases``.

A case is a :class:`lesph.case.Case` or a module with the same attributes: NAME, DOC, PARAMS
(Param specs), DEFAULTS (for the other sections), ``check(params, run)``,
``setup(params) -> Setup`` and ``particles(params, setup) -> Particles`` (optionally
``probes`` and ``verdict``).  :data:`CASES` maps names to cases; :func:`get` also finds the
cases of installed packages; :func:`load_file` imports a case file and registers its case.
"""

from __future__ import annotations

import hashlib
import importlib.util
import sys
import traceback
from pathlib import Path

from ..config import ConfigError
from . import (dam_break, decaying_turbulence, duct, hydrostatic_tank, lid_driven_cavity,
               poiseuille, taylor_green, taylor_green_3d)

CASES = {m.NAME: m for m in (taylor_green, taylor_green_3d, decaying_turbulence,
                             hydrostatic_tank, poiseuille, lid_driven_cavity, dam_break,
                             duct)}
BUILT_IN = frozenset(CASES)
DEFAULT_CASE = taylor_green.NAME
ENTRY_POINTS = "lesph.cases"

# the directory of a run that keeps a copy of its case file, and the record of it
RUN_CASE_DIR = "case"
RUN_CASE_RECORD = "case.toml"

_entry_points_loaded = False


class CaseFileError(ConfigError):
    """A case file that cannot be used: missing, raising, or not defining one Case."""


def sha256(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def register(case, replace: bool = False) -> None:
    """Add ``case`` to :data:`CASES`.  A built-in name is refused, and so is another case of a
    registered name unless ``replace`` or it comes from a file with the same contents."""
    name = case.NAME
    old = CASES.get(name)
    if old is not None and old is not case:
        if name in BUILT_IN:
            raise CaseFileError(f"case {name!r} of {_origin(case)} has the name of a built-in "
                                f"case; rename it")
        same = (getattr(old, "source", None) and getattr(case, "source", None)
                and old.source[1] == case.source[1])
        if not (same or replace):
            raise CaseFileError(f"case {name!r} of {_origin(case)} differs from the case "
                                f"{name!r} already loaded from {_origin(old)}")
    CASES[name] = case


def _origin(case) -> str:
    src = getattr(case, "source", None)
    return str(src[0]) if src else f"module {getattr(case, '__name__', case)!r}"


def _user_line(e: BaseException, path: Path) -> str:
    """'file:line' of the innermost frame of ``e`` in ``path`` (or just the file)."""
    if isinstance(e, SyntaxError) and e.lineno is not None:
        return f"{path}:{e.lineno}"
    line = None
    for fr in traceback.extract_tb(e.__traceback__):
        if Path(fr.filename).resolve() == path.resolve():
            line = fr.lineno
    return f"{path}:{line}" if line is not None else str(path)


def call_user(path, what: str, f, *args):
    """``f(*args)`` of a case file, its exceptions as one CaseFileError naming the file and
    line (a ConfigError it raises, the user's own or one of lesph's API it calls, stays a
    ConfigError, its message after the file and line)."""
    try:
        return f(*args)
    except ConfigError as e:
        raise type(e)(f"{_user_line(e, Path(path))}: {what}: {e}") from None
    except Exception as e:                                    # a user's code: anything
        raise CaseFileError(f"{_user_line(e, Path(path))}: {what}: {type(e).__name__}: "
                            f"{e}") from None


def load_file(path, register_it: bool = True):
    """Import the case file ``path`` and return its one :class:`lesph.case.Case` (registered
    in :data:`CASES` unless ``register_it`` is false; the imported module is its ``module``);
    errors are one CaseFileError line naming the file (and the line where the file raised)."""
    from ..case import Case
    path = Path(path)
    if not path.is_file():
        raise CaseFileError(f"case file {path} does not exist")
    digest = sha256(path)
    modname = f"lesph_case_{path.stem}_{digest[:12]}"
    if modname in sys.modules:
        module = sys.modules[modname]
    else:
        spec = importlib.util.spec_from_file_location(modname, path)
        if spec is None or spec.loader is None:
            raise CaseFileError(f"case file {path} cannot be imported (a .py file is needed)")
        module = importlib.util.module_from_spec(spec)
        try:
            spec.loader.exec_module(module)
        except ConfigError as e:
            raise CaseFileError(f"{path}: {e}") from None
        except Exception as e:                                # a user's code: anything
            raise CaseFileError(f"{_user_line(e, path)}: {type(e).__name__}: {e}") from None
        sys.modules[modname] = module
    found = [v for v in vars(module).values() if isinstance(v, Case)]
    if len(found) != 1:
        raise CaseFileError(f"case file {path} must define exactly one lesph.case.Case, "
                            f"found {len(found)}")
    case = found[0]
    case.module = module
    if case.source is None:
        case.source = (path, digest)
        _wrap_user_functions(case, path)
    if register_it:
        register(case)
    return case


def _wrap_user_functions(case, path: Path) -> None:
    """The case's own functions report their failures as one line naming the file."""
    for attr in ("_setup", "_particles", "_check"):
        f = getattr(case, attr)
        if f is not None:
            setattr(case, attr, lambda *a, _f=f, _w=attr[1:]: call_user(path, f"{_w}()", _f, *a))
    for attr in ("probes", "verdict", "motion"):
        f = case.__dict__.get(attr)
        if f is not None:
            setattr(case, attr, lambda *a, _f=f, _w=attr: call_user(path, f"{_w}()", _f, *a))


def load_entry_points() -> None:
    """Register the cases of installed packages (entry-point group ``lesph.cases``), once."""
    global _entry_points_loaded
    if _entry_points_loaded:
        return
    _entry_points_loaded = True
    from importlib.metadata import entry_points
    for ep in entry_points(group=ENTRY_POINTS):
        try:
            case = ep.load()
        except Exception as e:                                # another package's code
            raise CaseFileError(f"the case {ep.name!r} of entry point {ep.value!r} cannot be "
                                f"loaded: {type(e).__name__}: {e}") from None
        if getattr(case, "NAME", None) != ep.name:
            raise CaseFileError(f"entry point {ep.name!r} ({ep.value}) gives a case named "
                                f"{getattr(case, 'NAME', None)!r}; the names must agree")
        if ep.name not in CASES:
            register(case)


def get(name: str):
    """The case called ``name``: built-in, loaded from a file, or of an installed package."""
    if name not in CASES:
        load_entry_points()
    return CASES[name]


def case_file(name: str):
    """(path, sha256) of the file the case ``name`` was loaded from, or None."""
    c = CASES.get(name)
    return getattr(c, "source", None) if c is not None else None


def load_run_case(run_dir, keep_loaded: bool = False) -> None:
    """Register the case a run directory recorded (``RUN/case/``: a copy of its case file and
    its SHA-256), so that its params.toml resolves without the original file.  A copy whose
    hash does not match its record is refused.  ``keep_loaded``: a case of that name already
    registered (the one being started) is kept (``--init-from`` a run of an earlier version)."""
    from ..config import load_toml
    d = Path(run_dir) / RUN_CASE_DIR
    rec = d / RUN_CASE_RECORD
    if not rec.is_file():
        return
    r = load_toml(rec)
    copy = d / str(r.get("file", ""))
    if not copy.is_file() or sha256(copy) != r.get("sha256"):
        raise CaseFileError(f"{copy}: the run's copy of its case file is missing or does not "
                            f"match the SHA-256 in {rec}")
    if keep_loaded and r.get("name") in CASES:
        return
    load_file(copy)


def record_case(case, run_dir) -> None:
    """Write the copy of ``case``'s file and its record into ``run_dir`` (a case that did not
    come from a file: nothing)."""
    from ..config import dumps_toml
    from ..io import atomic_write_bytes, atomic_write_text
    src = getattr(case, "source", None)
    if not src:
        return
    path, digest = src
    d = Path(run_dir) / RUN_CASE_DIR
    d.mkdir(exist_ok=True)
    atomic_write_bytes(d / path.name, path.read_bytes())
    atomic_write_text(d / RUN_CASE_RECORD, dumps_toml(
        {"name": case.NAME, "file": path.name, "sha256": digest,
         "original": str(path.resolve())}))
