"""lesph.mesh: a closed triangulated surface as a region.  A cube of 12 triangles has the
Block's signed distance (to 1e-12) and its wall layers (the same points; the same normals on
the faces); an icosphere's distance is the sphere's to its faceting error; an STL file written
by trimesh reads back as the same solid; open or degenerate meshes are one-line errors."""

import numpy as np
import pytest

from lesph.case import Block, Sphere, fill, wall_layers
from lesph.config import ConfigError
from lesph.mesh import Mesh, closest_on_triangles

CUBE_V = np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)])
CUBE_F = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                   [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])


def test_a_cube_mesh_is_the_block():
    cube, block = Mesh((CUBE_V, CUBE_F)), Block((0, 0, 0), (1, 1, 1))
    x = np.random.default_rng(1).uniform(-0.6, 1.6, size=(3, 3000))
    np.testing.assert_allclose(cube.sdf(x), block.sdf(x), atol=1e-12)
    assert abs(cube.volume - 1.0) < 1e-14
    within = Block((-0.5, -0.5, -0.5), (1.5, 1.5, 1.5))
    dx = 0.125
    xm, Nm = wall_layers(cube, dx, within, 0.3)
    xb, Nb = wall_layers(block, dx, within, 0.3)
    assert np.array_equal(xm, xb)
    # on the faces (one component of the normal): the same projector; behind edges and
    # corners the block sums its faces' projectors, the mesh takes the distance's gradient
    face = (np.abs(Nb.reshape(3, 3, -1)).sum(axis=(0, 1)) == 1.0)
    assert face.sum() > 0.4 * face.size
    np.testing.assert_allclose(Nm[:, face], Nb[:, face], atol=1e-12)
    assert np.array_equal(fill(within - cube, dx, within), fill(within - block, dx, within))
    # inward-facing faces are turned: the same solid
    inv = Mesh((CUBE_V, CUBE_F[:, ::-1]))
    np.testing.assert_allclose(inv.sdf(x), block.sdf(x), atol=1e-12)


def test_an_icosphere_is_a_sphere_to_its_faceting_and_reads_back_from_stl(tmp_path):
    import trimesh                      # the [geometry] extra, part of [test]
    ico = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    m = Mesh((ico.vertices, ico.faces), scale=0.5, offset=(1.0, 2.0, 3.0))
    s = Sphere((1.0, 2.0, 3.0), 0.5)
    x = np.random.default_rng(2).normal(size=(3, 800)) * 0.6 + np.array([[1.0], [2.0], [3.0]])
    # the inscribed faceting: the flat faces lie at most 0.5 (1 - cos theta) inside the sphere
    assert np.abs(m.sdf(x) - s.sdf(x)).max() < 0.5 * 0.01
    assert (m.contains(x) == s.contains(x)).mean() > 0.98
    path = tmp_path / "ball.stl"
    ico.export(path)
    again = Mesh(path, scale=0.5, offset=(1.0, 2.0, 3.0))
    np.testing.assert_allclose(again.sdf(x), m.sdf(x), atol=1e-6)   # STL stores float32


def test_closest_points_on_a_triangle_in_every_region():
    a, b, c = (np.array(v, dtype=float) for v in ((0, 0, 0), (1, 0, 0), (0, 1, 0)))
    pts = {(-1, -1, 2): a, (2, -0.5, 1): b, (-0.3, 3, -1): c, (0.5, -1, 0.5): (0.5, 0, 0),
           (-1, 0.4, 0): (0, 0.4, 0), (1, 1, 3): (0.5, 0.5, 0), (0.2, 0.3, -2): (0.2, 0.3, 0)}
    for p, q in pts.items():
        np.testing.assert_allclose(closest_on_triangles(np.array(p, float), a, b, c), q,
                                   atol=1e-15)


@pytest.mark.parametrize("v, f, msg", [
    (CUBE_V, CUBE_F[:-1], "not closed"),
    (CUBE_V, np.vstack([CUBE_F, [[0, 0, 1]]]), "not closed"),
    (CUBE_V[:, :2], CUBE_F, r"vertices must be \(n, 3\)"),
    (CUBE_V, CUBE_F + 8, "index no vertex"),
])
def test_bad_meshes_are_one_line(v, f, msg):
    with pytest.raises(ConfigError, match=msg) as e:
        Mesh((v, f))
    assert "\n" not in str(e.value)


def test_a_missing_file_is_one_line(tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        Mesh(tmp_path / "none.stl")
