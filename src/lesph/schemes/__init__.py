"""Schemes by name: composition of physics terms into passes (see each module)."""

from .delta_sph import DeltaSPH

SCHEMES = {DeltaSPH.name: DeltaSPH}
DEFAULT_SCHEME = DeltaSPH.name
