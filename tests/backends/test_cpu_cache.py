import subprocess
import sys

from lesph import operators
from lesph.backends import cpu

SNIPPET = """
import numpy as np
from lesph import operators
from lesph.domain import Box
from lesph.neighbours import NeighbourList
n = 20; dx = 1.0 / n
g = (np.arange(n) + 0.5) * dx
X, Y = np.meshgrid(g, g, indexing="ij")
x = np.vstack([X.ravel(), Y.ravel()])
nl = NeighbourList(Box((0.0, 0.0), (1.0, 1.0), (True, True)), 4 * dx, 0.0)
nl.build(x)
out = operators.kernel_moments(x, np.full(n * n, dx * dx), nl, 2 * dx)
print(round(float(out.gamma[0]), 4))
"""


def test_stale_cache_index_is_replaced_not_fatal(tmp_path):
    """A launcher cache index that cannot be unpickled (e.g. written by another lesph version,
    naming a class that no longer exists) must be treated as a miss."""
    d = cpu.launcher(operators.moments_body(2))
    index = d._cache._cache_file._index_path
    run = lambda: subprocess.run([sys.executable, "-c", SNIPPET], capture_output=True, text=True,
                                 timeout=300)
    r = run()                                   # make sure an index exists
    assert r.returncode == 0 and r.stdout.strip() == "1.0012", r.stderr
    with open(index, "wb") as f:
        f.write(b"\x80\x04not a pickle")
    r = run()
    assert r.returncode == 0 and r.stdout.strip() == "1.0012", r.stderr
