"""Schemes by name: composition of physics terms into passes (see each module)."""

from .delta_les import DeltaLES
from .delta_sph import DeltaSPH
from .ql_delta_les import QLDeltaLES
from .sps import SPS

SCHEMES = {s.name: s for s in (DeltaSPH, QLDeltaLES, DeltaLES, SPS)}
DEFAULT_SCHEME = DeltaSPH.name
