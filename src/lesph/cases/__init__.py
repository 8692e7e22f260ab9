"""Built-in cases.  Each module defines NAME, DOC, PARAMS (Param specs), DEFAULTS (for the other
sections), ``setup(params) -> Setup`` and ``particles(params, setup) -> Particles``."""

from . import taylor_green

CASES = {taylor_green.NAME: taylor_green}
DEFAULT_CASE = taylor_green.NAME
