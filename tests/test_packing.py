import numpy as np

from lesph import packing


def test_pack_2d_converges_from_random_start():
    p = packing.pack(30, dim=2, seed=3)
    assert p.converged and p.residual < packing.TOL
    assert p.gamma_std < 1e-3                      # target of issue 3
    assert abs(p.gamma_mean - 1.0012) < 1e-3      # the lattice value of sum V W
    assert np.all((p.x >= 0) & (p.x < 1))
    # deterministic for a seed
    q = packing.pack(30, dim=2, seed=3)
    assert np.array_equal(p.x, q.x)


def test_pack_3d_reduces_disorder():
    start = packing.pack(16, dim=3, seed=1, max_iter=1)
    p = packing.pack(16, dim=3, seed=1, max_iter=400)
    assert p.gamma_std < 0.1 * start.gamma_std


def test_packed_positions_are_cached(tmp_path, monkeypatch):
    monkeypatch.setenv("LESPH_CACHE", str(tmp_path))
    x1, rep1 = packing.packed_positions(24, seed=2)
    files = list((tmp_path / "packing").glob("*.npz"))
    assert len(files) == 1
    calls = []
    monkeypatch.setattr(packing, "pack", lambda *a, **k: calls.append(a))
    x2, rep2 = packing.packed_positions(24, seed=2)
    assert calls == [] and np.array_equal(x1, x2) and rep1 == rep2
    # an unreadable cache entry is repacked, not trusted
    files[0].write_bytes(b"junk")
    monkeypatch.undo()
    monkeypatch.setenv("LESPH_CACHE", str(tmp_path))
    x3, _ = packing.packed_positions(24, seed=2)
    assert np.array_equal(x1, x3)
