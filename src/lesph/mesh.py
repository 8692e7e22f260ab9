"""Closed triangulated surfaces (STL and the other formats trimesh reads) as regions of space
for fluid fill and wall layers (:mod:`lesph.geometry`), 3D.

    from lesph.case import Mesh, fill, wall_layers
    body = Mesh("hull.stl", scale=1e-3)              # millimetres in the file
    xw, N = wall_layers(body, dx, within, thickness)
    xf = fill(within - body, dx, within)

The signed distance is computed here, not by the mesh library: the distance is the smallest
over the triangles of the distance to the triangle (the closest point by Voronoi regions,
Ericson 2005, §5.1.5), its sign that of the generalised winding number
w(x) = sum_t Omega_t(x) / (4 pi) (Jacobson et al. 2013; Omega_t the solid angle of triangle t
seen from x, van Oosterom & Strackee 1983): inside where w > 1/2, negative there.  The normal
at a point is the direction from its closest surface point (the distance's gradient), the
face's own normal on the surface.  A mesh that is not closed (an edge not shared by exactly two
faces) is refused.  Cost: (points x triangles), in chunks; meshes of up to some 10^4
triangles.  Reading files needs trimesh (``pip install -e '.[geometry]'``); a mesh given as
(vertices, faces) arrays does not.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .config import ConfigError
from .geometry import Region, _pts, projector

CHUNK = 200_000            # points x triangles per chunk (about 100 MB of temporaries)


def _load(source) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(source, (str, Path)):
        path = Path(source)
        if not path.is_file():
            raise ConfigError(f"Mesh: {path} does not exist")
        try:
            import trimesh
        except ImportError:
            raise ConfigError(f"Mesh: reading {path.name} needs trimesh: "
                              f"pip install -e '.[geometry]'") from None
        try:
            m = trimesh.load(str(path), force="mesh", process=True)
        except Exception as e:                        # the library's own errors: one line
            raise ConfigError(f"Mesh: {path}: cannot be read: {type(e).__name__}: {e}") \
                from None
        return np.asarray(m.vertices, dtype=np.float64), np.asarray(m.faces, dtype=np.int64)
    try:
        v, f = source
        v, f = np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64)
    except (TypeError, ValueError) as e:
        raise ConfigError(f"Mesh: give a file or (vertices, faces) arrays: {e}") from None
    return v, f


class Mesh(Region):
    """The solid inside a closed triangulated surface: a file trimesh reads (STL, OBJ, PLY,
    ...) or ``(vertices (n, 3), faces (m, 3))``; positions scaled by ``scale`` and then moved
    by ``offset`` (3 numbers, m)."""

    dim = 3

    def __init__(self, source, scale: float = 1.0, offset=(0.0, 0.0, 0.0)):
        v, f = _load(source)
        if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3 or not len(f):
            raise ConfigError(f"Mesh: vertices must be (n, 3) and faces (m, 3) with m > 0, got "
                              f"{v.shape} and {f.shape}")
        if not np.isfinite(v).all() or f.min() < 0 or f.max() >= len(v):
            raise ConfigError("Mesh: non-finite vertices or faces that index no vertex")
        self.V = v * float(scale) + np.asarray(offset, dtype=np.float64).reshape(1, 3)
        self.F = f
        self._check_closed()
        T = self.V[self.F]                            # (m, 3 vertices, 3)
        n = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])
        area2 = np.linalg.norm(n, axis=1)
        if not (area2 > 0).all():
            raise ConfigError(f"Mesh: {(area2 <= 0).sum()} degenerate (zero-area) faces")
        volume = np.einsum("ij,ij->", T[:, 0], n) / 6.0
        if volume < 0:                                # inward-facing: turn every face
            self.F = self.F[:, ::-1].copy()
            T, n = self.V[self.F], -n
        self.T = T
        self.face_normal = n / area2[:, None]
        self.volume = abs(volume)

    def _check_closed(self) -> None:
        e = np.sort(np.concatenate([self.F[:, [0, 1]], self.F[:, [1, 2]], self.F[:, [2, 0]]]),
                    axis=1)
        _, counts = np.unique(e, axis=0, return_counts=True)
        if (counts != 2).any():
            raise ConfigError(f"Mesh: the surface is not closed ({(counts != 2).sum()} edges "
                              f"not shared by exactly two faces): it bounds no solid")

    # ---------------------------------------------------------------- distance
    def _closest(self, x: np.ndarray):
        """(distance, closest point (3, n), triangle index) of points x (3, n)."""
        n, m = x.shape[1], len(self.T)
        dist = np.empty(n)
        close = np.empty((3, n))
        tri = np.empty(n, dtype=np.int64)
        step = max(1, CHUNK // m)
        A, B, C = (self.T[:, k][None] for k in range(3))     # (1, m, 3)
        for s in range(0, n, step):
            p = x[:, s:s + step].T[:, None, :]               # (c, 1, 3)
            q = closest_on_triangles(p, A, B, C)              # (c, m, 3)
            d2 = ((q - p) ** 2).sum(axis=2)
            k = np.argmin(d2, axis=1)
            r = np.arange(len(k))
            dist[s:s + step] = np.sqrt(d2[r, k])
            close[:, s:s + step] = q[r, k].T
            tri[s:s + step] = k
        return dist, close, tri

    def winding(self, x: np.ndarray) -> np.ndarray:
        """The generalised winding number of points x (3, n): 1 inside, 0 outside."""
        x = _pts(x, 3)
        out = np.empty(x.shape[1])
        step = max(1, CHUNK // len(self.T))
        for s in range(0, x.shape[1], step):
            p = x[:, s:s + step].T[:, None, :]
            a, b, c = (self.T[:, k][None] - p for k in range(3))
            la, lb, lc = (np.linalg.norm(v, axis=2) for v in (a, b, c))
            num = np.einsum("ijk,ijk->ij", a, np.cross(b, c))
            den = (la * lb * lc + np.einsum("ijk,ijk->ij", a, b) * lc
                   + np.einsum("ijk,ijk->ij", a, c) * lb + np.einsum("ijk,ijk->ij", b, c) * la)
            out[s:s + step] = (2.0 * np.arctan2(num, den)).sum(axis=1) / (4.0 * np.pi)
        return out

    def sdf(self, x):
        x = _pts(x, 3)
        d, _, _ = self._closest(x)
        return np.where(self.winding(x) > 0.5, -d, d)

    def normal_space(self, x):
        x = _pts(x, 3)
        d, c, t = self._closest(x)
        g = x - c
        on = d <= 1e-12 * max(1.0, np.abs(self.V).max())
        g[:, on] = self.face_normal[t[on]].T
        g /= np.linalg.norm(g, axis=0)
        return projector(g)


def closest_on_triangles(p, a, b, c):
    """The closest points to p on the triangles (a, b, c), broadcast over leading axes, last
    axis the 3 coordinates (Ericson, Real-Time Collision Detection, 2005, §5.1.5: the Voronoi
    region of p among the triangle's vertices, edges and face)."""
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = (ab * ap).sum(-1), (ac * ap).sum(-1)
    bp = p - b
    d3, d4 = (ab * bp).sum(-1), (ac * bp).sum(-1)
    cp = p - c
    d5, d6 = (ab * cp).sum(-1), (ac * cp).sum(-1)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        # the face: barycentric (1 - v - w, v, w)
        den = va + vb + vc
        v, w = vb / den, vc / den
        q = a + ab * v[..., None] + ac * w[..., None]
        # edge ab, ac, bc
        t_ab = d1 / (d1 - d3)
        t_ac = d2 / (d2 - d6)
        t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
    on_ab = (vc <= 0) & (d1 >= 0) & (d3 <= 0)
    on_ac = (vb <= 0) & (d2 >= 0) & (d6 <= 0)
    on_bc = (va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0)
    q = np.where(on_bc[..., None], b + (c - b) * t_bc[..., None], q)
    q = np.where(on_ac[..., None], a + ac * t_ac[..., None], q)
    q = np.where(on_ab[..., None], a + ab * t_ab[..., None], q)
    # the vertices last: their regions take precedence
    q = np.where(((d6 >= 0) & (d5 <= d6))[..., None], np.broadcast_to(c, q.shape), q)
    q = np.where(((d3 >= 0) & (d4 <= d3))[..., None], np.broadcast_to(b, q.shape), q)
    q = np.where(((d1 <= 0) & (d2 <= 0))[..., None], np.broadcast_to(a, q.shape), q)
    return q
