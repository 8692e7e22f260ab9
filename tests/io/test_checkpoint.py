"""lesph.io.checkpoint: HDF5 restart files."""

from __future__ import annotations


import h5py
import numpy as np
import pytest

from lesph import io as lio
from helpers import sha256, temp_files


# --------------------------------------------------------------------------
# Checkpoints
# --------------------------------------------------------------------------


def _checkpoint_payload():
    rng = np.random.default_rng(1234)
    arrays = {
        "x": rng.random((3, 1000)),
        "rho": rng.standard_normal(1000),
        "f32": rng.random(17).astype(np.float32),
        "ids": rng.integers(-(2**62), 2**62, 1000, dtype=np.int64),
        "i32": rng.integers(-1000, 1000, (2, 7)).astype(np.int32),
        "mask": rng.random(9) > 0.5,
        "be": rng.random(5).astype(">f8"),
        "scalar": np.array(3.25),
        "empty": np.zeros((0, 3)),
        "fortran": np.asfortranarray(rng.random((4, 5))),
    }
    attrs = {
        "step": 123456,
        "time": 0.1 + 0.2,
        "dt": 1e-300,
        "case": "taylor-green ✓",
        "empty_str": "",
        "restarted": True,
        "ok": False,
        "np_int": np.int32(7),
        "config": {"nx": 64, "nu": 1e-3, "scheme": "les", "box": [0.0, 1.0], "sub": {"a": None}},
    }
    return arrays, attrs


def test_checkpoint_roundtrip_bitwise(tmp_path):
    arrays, attrs = _checkpoint_payload()
    path = tmp_path / "ckpt.h5"
    lio.write_checkpoint(path, arrays, attrs)
    rarrays, rattrs = lio.read_checkpoint(path)

    assert set(rarrays) == set(arrays)
    for name, a in arrays.items():
        r = rarrays[name]
        assert isinstance(r, np.ndarray), name
        assert r.dtype == a.dtype, name
        assert r.shape == a.shape, name
        assert r.tobytes(order="C") == a.tobytes(order="C"), name

    assert rattrs == {**attrs, "np_int": 7}
    assert type(rattrs["step"]) is int
    assert type(rattrs["time"]) is float
    assert type(rattrs["restarted"]) is bool and type(rattrs["ok"]) is bool
    assert type(rattrs["config"]) is dict
    assert rattrs["config"]["box"] == [0.0, 1.0]

    with h5py.File(path, "r") as h5:
        assert bool(h5.attrs["lesph_checkpoint_complete"]) is True
        assert h5["x"].compression is None
        assert isinstance(h5.attrs["config"], str)  # stored as a JSON string
    assert temp_files(tmp_path) == []


def test_checkpoint_overwrite_replaces(tmp_path):
    path = tmp_path / "c.h5"
    lio.write_checkpoint(path, {"a": np.arange(3)}, {"step": 1})
    lio.write_checkpoint(path, {"b": np.arange(4.0)}, {"step": 2})
    arrays, attrs = lio.read_checkpoint(path)
    assert list(arrays) == ["b"] and attrs == {"step": 2}


@pytest.mark.parametrize(
    "arrays, attrs, match",
    [
        ({"a/b": np.zeros(2)}, {}, "a/b"),
        ({"s": np.array(["x"])}, {}, "'s'"),
        ({}, {"lesph_checkpoint_complete": True}, "reserved"),
        ({}, {"lst": [1, 2]}, "'lst'"),
        ({}, {"none": None}, "'none'"),
        ({}, {"cfg": {1: "int key"}}, "'cfg'"),
        ({}, {"cfg": {"t": (1, 2)}}, "'cfg'"),
        ({}, {"huge": 2**70}, "'huge'"),
    ],
)
def test_checkpoint_write_validation(tmp_path, arrays, attrs, match):
    with pytest.raises(ValueError, match=match):
        lio.write_checkpoint(tmp_path / "c.h5", arrays, attrs)
    assert list(tmp_path.iterdir()) == []


def test_checkpoint_failure_mid_write_keeps_old_and_removes_temp(tmp_path, monkeypatch):
    path = tmp_path / "c.h5"
    lio.write_checkpoint(path, {"a": np.arange(10.0)}, {"step": 1})
    before = sha256(path)

    calls = {"n": 0}
    real = h5py.Group.create_dataset

    def failing(self, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 2:
            raise RuntimeError("disk full (simulated)")
        return real(self, *args, **kwargs)

    monkeypatch.setattr(h5py.Group, "create_dataset", failing)
    with pytest.raises(RuntimeError, match="simulated"):
        lio.write_checkpoint(path, {"a": np.arange(5.0), "b": np.arange(5.0)}, {"step": 2})
    assert sha256(path) == before
    assert temp_files(tmp_path) == []
    assert lio.read_checkpoint(path)[1] == {"step": 1}


def _assert_one_line_error(exc_info, path):
    msg = str(exc_info.value)
    assert str(path) in msg
    assert "\n" not in msg
    assert isinstance(exc_info.value, ValueError)


def test_checkpoint_error_missing_file(tmp_path):
    path = tmp_path / "nope.h5"
    with pytest.raises(lio.CheckpointError, match="not found") as ei:
        lio.read_checkpoint(path)
    _assert_one_line_error(ei, path)


def test_checkpoint_error_truncated_file(tmp_path):
    arrays, attrs = _checkpoint_payload()
    path = tmp_path / "trunc.h5"
    lio.write_checkpoint(path, arrays, attrs)
    raw = path.read_bytes()
    path.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(lio.CheckpointError) as ei:
        lio.read_checkpoint(path)
    _assert_one_line_error(ei, path)


def test_checkpoint_error_plain_text_file(tmp_path):
    path = tmp_path / "notes.h5"
    path.write_text("step,time\n1,0.5\n")
    with pytest.raises(lio.CheckpointError, match="not an HDF5 file") as ei:
        lio.read_checkpoint(path)
    _assert_one_line_error(ei, path)


def test_checkpoint_error_missing_completion_flag(tmp_path):
    path = tmp_path / "foreign.h5"
    with h5py.File(path, "w") as h5:
        h5.create_dataset("x", data=np.arange(3))
        h5.attrs["step"] = 1
    with pytest.raises(lio.CheckpointError, match="lesph_checkpoint_complete") as ei:
        lio.read_checkpoint(path)
    _assert_one_line_error(ei, path)


@pytest.mark.parametrize("what", ["one bit of a dataset", "an attribute", "the checksum"])
def test_checksum_detects_a_change_after_writing(tmp_path, what):
    """A file changed in place, HDF5 structure intact, is refused with a one-line reason."""
    arrays, attrs = _checkpoint_payload()
    path = tmp_path / "ck.h5"
    lio.write_checkpoint(path, arrays, attrs)
    lio.read_checkpoint(path)
    with h5py.File(path, "r+") as h5:
        if what == "one bit of a dataset":
            rho = h5["rho"][...]
            rho.view(np.uint64)[500] ^= np.uint64(1)     # the last bit of one value
            h5["rho"][...] = rho
        elif what == "an attribute":
            h5.attrs["step"] = np.int64(123457)
        else:
            h5.attrs["lesph_sha256"] = "0" * 64
    with pytest.raises(lio.CheckpointError, match="checksum mismatch") as e:
        lio.read_checkpoint(path)
    assert "\n" not in str(e.value)


def test_checkpoint_without_checksum_is_read_with_a_warning(tmp_path):
    """A checkpoint of an earlier lesph (no checksum) still restarts, unverified, and says so."""
    arrays, attrs = _checkpoint_payload()
    path = tmp_path / "ck.h5"
    lio.write_checkpoint(path, arrays, attrs)
    with h5py.File(path, "r+") as h5:
        del h5.attrs["lesph_sha256"]
    with pytest.warns(UserWarning, match="no checksum"):
        back, _ = lio.read_checkpoint(path)
    assert np.array_equal(back["x"], arrays["x"])
