"""Resolution of a run's parameters: case + scheme + generic sections, all validated."""

from __future__ import annotations

from .cases import CASES, DEFAULT_CASE
from .config import SECTIONS, ConfigError, check_section, merge
from .schemes import DEFAULT_SCHEME, SCHEMES


def resolve(raw: dict) -> dict:
    """Validated, complete parameters from a raw nested dict (file and/or --set overrides).

    Layout: ``case = NAME``, ``scheme = NAME``, a section named after the case, one named after
    the scheme, and the generic sections ``time``, ``output``, ``numerics``.
    """
    if not isinstance(raw, dict):
        raise ConfigError("parameters must be a table")
    case_name = raw.get("case", DEFAULT_CASE)
    if not isinstance(case_name, str):
        raise ConfigError(f"case: expected a case name, got {case_name!r}")
    if case_name not in CASES:
        raise ConfigError(f"case: unknown case {case_name!r}; built-in cases: "
                          f"{', '.join(sorted(CASES))}")
    case = CASES[case_name]
    scheme_name = raw.get("scheme", getattr(case, "DEFAULTS", {}).get("scheme", DEFAULT_SCHEME))
    if not isinstance(scheme_name, str):
        raise ConfigError(f"scheme: expected a scheme name, got {scheme_name!r}")
    if scheme_name not in SCHEMES:
        raise ConfigError(f"scheme: unknown scheme {scheme_name!r}; available: "
                          f"{', '.join(sorted(SCHEMES))}")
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
