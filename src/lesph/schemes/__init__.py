"""Schemes by name.  Each module declares its right-hand side as a stage list (``STAGES``)."""

from .delta_les import DeltaLES
from .delta_sph import DeltaSPH
from .ql_delta_les import QLDeltaLES
from .sps import SPS

SCHEMES = {s.name: s for s in (DeltaSPH, QLDeltaLES, DeltaLES, SPS)}
DEFAULT_SCHEME = QLDeltaLES.name
# the order in which reports show schemes: the seed's comparison, baseline models first
REPORT_ORDER = ("sps", "delta_les", "ql_delta_les", "delta_sph")


def operator_settings(scheme: str, operator: str) -> dict:
    """The scheme's settings that put every one of its viscous operators (``viscous_operator``,
    and ``eddy_operator`` where it has one; docs/physics.md §2.7) to ``operator``."""
    return {k: operator for k in ("viscous_operator", "eddy_operator")
            if k in SCHEMES[scheme].PARAMS}
