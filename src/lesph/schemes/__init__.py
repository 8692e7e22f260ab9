"""Schemes by name: composition of physics terms into passes (see each module)."""

from .delta_les import DeltaLES
from .delta_sph import DeltaSPH
from .ql_delta_les import QLDeltaLES

SCHEMES = {s.name: s for s in (DeltaSPH, QLDeltaLES, DeltaLES)}
DEFAULT_SCHEME = DeltaSPH.name
