"""Typed, strict run parameters.

A run is described by a nested dict (a TOML file, or the built-in defaults of a case)::

    case = "taylor_green"
    scheme = "delta_sph"
    [case]      # parameters of the case (see ``lesph.cases``)
    [scheme]    # parameters of the scheme (see ``lesph.schemes``)
    [time]      # end time, time-step rule
    [output]    # snapshot / checkpoint / time-series schedules
    [numerics]  # threads, neighbour skin, blow-up band

Every key is declared with a :class:`Param` (type, default, range, doc); an unknown key, a
wrong type or a value out of range raises :class:`ConfigError` naming the key.  ``--set
section.key=value`` overrides are parsed as TOML values.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from typing import Any


class ConfigError(ValueError):
    """Invalid run parameters; the message names the offending key."""


@dataclass(frozen=True)
class Param:
    type: type
    default: Any
    doc: str
    lo: float | None = None            # inclusive lower bound
    hi: float | None = None            # inclusive upper bound
    lo_open: bool = False              # lower bound exclusive
    choices: tuple | None = None

    def check(self, key: str, value: Any) -> Any:
        t = self.type
        if t is float:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(f"{key}: expected a number, got {value!r}")
            try:
                value = float(value)
            except OverflowError:
                raise ConfigError(f"{key}: {value!r} is out of the floating-point range") from None
            if not math.isfinite(value):
                raise ConfigError(f"{key}: must be finite, got {value!r}")
        elif t is int:
            if isinstance(value, bool) or not isinstance(value, int):
                if isinstance(value, float) and value.is_integer():
                    value = int(value)
                else:
                    raise ConfigError(f"{key}: expected an integer, got {value!r}")
        elif t is bool:
            if not isinstance(value, bool):
                raise ConfigError(f"{key}: expected true or false, got {value!r}")
        elif t is str:
            if not isinstance(value, str):
                raise ConfigError(f"{key}: expected a string, got {value!r}")
        if self.choices is not None and value not in self.choices:
            raise ConfigError(f"{key}: must be one of {list(self.choices)}, got {value!r}")
        if self.lo is not None:
            if (value <= self.lo) if self.lo_open else (value < self.lo):
                op = ">" if self.lo_open else ">="
                raise ConfigError(f"{key}: must be {op} {self.lo:g}, got {value!r}")
        if self.hi is not None and value > self.hi:
            raise ConfigError(f"{key}: must be <= {self.hi:g}, got {value!r}")
        return value


TIME = {
    "t_end": Param(float, 1.0, "end time (s)", lo=0.0, lo_open=True),
    # 1.5 (the delta-SPH house habit): the scan in validation/cfl ran every LES scheme to the end
    # at 1.5 and beyond (docs/numerics.md "Time integration")
    "cfl_acoustic": Param(float, 1.5, "C_a in dt = C_a h/(c0 + U_max)  [docs/physics.md §6.3]",
                          lo=0.0, lo_open=True, hi=3.0),
    "cfl_viscous": Param(float, 0.125, "C_nu in dt = C_nu h^2/nu  [docs/physics.md §6.3]",
                         lo=0.0, lo_open=True, hi=1.0),
    "cfl_force": Param(float, 0.25, "C_f in dt = C_f sqrt(h/|a|_max)  [docs/physics.md §6.3]",
                       lo=0.0, lo_open=True, hi=1.0),
    "dt": Param(float, 0.0, "fixed time step (s); 0 = adaptive rule", lo=0.0),
    "max_steps": Param(int, 0, "stop after this many steps; 0 = no limit", lo=0),
}

OUTPUT = {
    "snapshot_every": Param(float, 0.0, "simulated time between particle snapshots "
                            "(0 = first and last only)", lo=0.0),
    "snapshot_precision": Param(str, "float64", "precision of the snapshots' positions and "
                                "float fields: float64, or float32 (about half the bytes; "
                                "checkpoints stay float64)", choices=("float64", "float32")),
    "snapshot_fields": Param(str, "all", "the snapshots' fields, comma-separated (e.g. "
                             "'velocity,p'; 'all': every field; a wrong name lists them); id "
                             "and kind are always written"),
    "checkpoint_every": Param(float, 0.0, "simulated time between HDF5 checkpoints "
                              "(0 = last only)", lo=0.0),
    "checkpoint_every_steps": Param(int, 0, "steps between checkpoints (0 = off)", lo=0),
    "checkpoint_every_wall": Param(float, 0.0, "wall-clock seconds between checkpoints, e.g. "
                                   "1800 under a batch time limit (0 = off)", lo=0.0),
    "checkpoint_keep": Param(int, 2, "number of most recent checkpoints kept", lo=1),
    "series_every": Param(int, 1, "steps between rows of the time-series CSV", lo=1),
    "log_every": Param(float, 10.0, "wall seconds between log lines when not on a terminal",
                       lo=0.0),
}

NUMERICS = {
    "backend": Param(str, "cpu", "where the particles live and the kernels run (lesph.backends)",
                     choices=("cpu", "cuda")),
    "threads": Param(int, 0, "worker threads (0 = all cores)", lo=0),
    # 0.7: at the default Ma = 0.1 a particle moves up to ~0.28 dx per step, so a table of
    # skin/2 = 0.35 dx lasts a step and is rebuilt, with the particles reordered, at the step's
    # start; 0.5 expires inside every step (docs/numerics.md, "Skin and rebuilds")
    "neighbour_skin": Param(float, 0.7, "Verlet skin in units of dx (0 = rebuild the list at "
                            "every right-hand side)", lo=0.0, hi=4.0),
    "rho_band": Param(float, 0.2, "blow-up if |rho/rho0 - 1| exceeds this", lo=0.0,
                      lo_open=True, hi=1.0),
    # on by default: the heats Q_nu, Q_T, Q_delta are part of what the study reports; off saves
    # the ~10-20 % that the per-term sums add to the momentum/continuity pass
    "energy_budget": Param(bool, True, "integrate the power of every term into the heats Q_* "
                           "of the time series  [docs/physics.md §7]"),
}

SECTIONS = {"time": TIME, "output": OUTPUT, "numerics": NUMERICS}


def parse_override(item: str) -> tuple[str, Any]:
    """'section.key=value' -> (dotted key, value parsed as a TOML value or a bare string)."""
    if "=" not in item:
        raise ConfigError(f"--set {item!r}: expected key=value")
    key, text = item.split("=", 1)
    key = key.strip()
    if not key:
        raise ConfigError(f"--set {item!r}: empty key")
    try:
        value = tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        value = text
    return key, value


def set_dotted(cfg: dict, key: str, value: Any) -> None:
    parts = key.split(".")
    d = cfg
    for p in parts[:-1]:
        nxt = d.setdefault(p, {})
        if not isinstance(nxt, dict):
            raise ConfigError(f"{key}: {p!r} is a value, not a section")
        d = nxt
    d[parts[-1]] = value


def merge(base: dict, top: dict) -> dict:
    out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    for k, v in top.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = merge(out[k], v)
        else:
            out[k] = v
    return out


def check_section(name: str, spec: dict, given: Any) -> dict:
    """Validate one section against its Param spec; fill defaults."""
    if given is None:
        given = {}
    if not isinstance(given, dict):
        raise ConfigError(f"{name}: expected a section (table), got {given!r}")
    unknown = sorted(set(given) - set(spec))
    if unknown:
        raise ConfigError(f"unknown key {name}.{unknown[0]}; known keys in [{name}]: "
                          f"{', '.join(sorted(spec)) or '(none)'}")
    return {k: p.check(f"{name}.{k}", given.get(k, p.default)) for k, p in spec.items()}


def load_toml(path) -> dict:
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise ConfigError(f"case file {path} not found") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ConfigError(f"cannot read case file {path}: {e}") from None
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"case file {path} is not valid TOML: {e}") from None


def format_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(format_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} to TOML")


def dumps_toml(cfg: dict) -> str:
    """TOML text for a dict of scalars and one level of sections (enough for run parameters)."""
    lines = [f"{k} = {format_value(v)}" for k, v in cfg.items() if not isinstance(v, dict)]
    for k, v in cfg.items():
        if isinstance(v, dict):
            lines.append("")
            lines.append(f"[{k}]")
            lines += [f"{kk} = {format_value(vv)}" for kk, vv in v.items()]
    return "\n".join(lines) + "\n"
