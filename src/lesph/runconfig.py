"""Resolution of a run's parameters: case + scheme + generic sections, all validated."""

from __future__ import annotations

from .cases import CASES, DEFAULT_CASE, load_entry_points
from .config import SECTIONS, ConfigError, check_section, merge
from .schemes import DEFAULT_SCHEME, SCHEMES


def _name(raw: dict, key: str, registry: dict, default: str, listing: str) -> str:
    """raw[key] (default ``default``), checked to be a name in ``registry``."""
    name = raw.get(key, default)
    if not isinstance(name, str):
        raise ConfigError(f"{key}: expected a {key} name, got {name!r}")
    if name not in registry:
        raise ConfigError(f"{key}: unknown {key} {name!r}; {listing}: "
                          f"{', '.join(sorted(registry))}")
    return name


def resolve(raw: dict) -> dict:
    """Validated, complete parameters from a raw nested dict (file and/or --set overrides).

    Layout: ``case = NAME``, ``scheme = NAME``, a section named after the case, one named after
    the scheme, and the generic sections ``time``, ``output``, ``numerics``.
    """
    if not isinstance(raw, dict):
        raise ConfigError("parameters must be a table")
    if isinstance(raw.get("case"), str) and raw["case"] not in CASES:
        load_entry_points()                  # the cases of installed packages
    case_name = _name(raw, "case", CASES, DEFAULT_CASE, "cases (or a case file: lesph run "
                      "my_flow.py)")
    case = CASES[case_name]
    scheme_name = _name(raw, "scheme", SCHEMES,
                        getattr(case, "DEFAULTS", {}).get("scheme", DEFAULT_SCHEME), "available")
    scheme = SCHEMES[scheme_name]
    allowed = {"case", "scheme", case_name, scheme_name, *SECTIONS}
    for k, v in raw.items():
        if k not in allowed:
            if k in CASES or k in SCHEMES:
                raise ConfigError(f"section [{k}] given, but the run uses case {case_name!r} "
                                  f"and scheme {scheme_name!r}")
            raise ConfigError(f"unknown key {k!r}; top-level keys: case, scheme, [{case_name}], "
                              f"[{scheme_name}], " + ", ".join(f"[{s}]" for s in SECTIONS))
    raw = merge({k: v for k, v in getattr(case, "DEFAULTS", {}).items() if k != "scheme"}, raw)
    out = {"case": case_name, "scheme": scheme_name,
           case_name: check_section(case_name, case.PARAMS, raw.get(case_name)),
           scheme_name: check_section(scheme_name, scheme.PARAMS, raw.get(scheme_name))}
    for s, spec in SECTIONS.items():
        out[s] = check_section(s, spec, raw.get(s))
    case.check(out[case_name], out)
    return out
