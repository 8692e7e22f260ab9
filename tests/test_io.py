"""Tests for lesph.io: atomic writes, VTP/PVD output, HDF5 checkpoints, CSV."""

from __future__ import annotations

import base64
import hashlib
import math
import os
import struct
import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
import pytest

SRC_DIR = Path(__file__).resolve().parents[1] / "src"

try:
    from lesph import io as lio
except ImportError:  # not installed: run against the source tree
    sys.path.insert(0, str(SRC_DIR))
    from lesph import io as lio


def _temp_files(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if ".tmp-" in p.name)


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


# --------------------------------------------------------------------------
# atomic_write
# --------------------------------------------------------------------------


def test_atomic_write_uses_hidden_temp_then_replaces(tmp_path):
    target = tmp_path / "out.bin"
    target.write_bytes(b"old")
    with lio.atomic_write(target) as f:
        assert Path(f.name) == tmp_path / f".out.bin.tmp-{os.getpid()}"
        f.write(b"new contents")
        # Until the block exits, the old file is what readers see.
        assert target.read_bytes() == b"old"
    assert target.read_bytes() == b"new contents"
    assert _temp_files(tmp_path) == []


def test_atomic_write_exception_keeps_old_file_and_removes_temp(tmp_path):
    target = tmp_path / "out.bin"
    target.write_bytes(b"old")

    class Boom(RuntimeError):
        pass

    with pytest.raises(Boom):
        with lio.atomic_write(target) as f:
            f.write(b"half written")
            raise Boom
    assert target.read_bytes() == b"old"
    assert _temp_files(tmp_path) == []


def test_atomic_write_keyboard_interrupt_cleans_up(tmp_path):
    # Ctrl-C is a BaseException, not an Exception: it must still clean up.
    target = tmp_path / "out.bin"
    target.write_bytes(b"old")
    with pytest.raises(KeyboardInterrupt):
        with lio.atomic_write(target) as f:
            f.write(b"partial")
            raise KeyboardInterrupt
    assert target.read_bytes() == b"old"
    assert _temp_files(tmp_path) == []


def test_atomic_write_new_file_exception_creates_nothing(tmp_path):
    with pytest.raises(KeyError):
        with lio.atomic_write(tmp_path / "new.bin") as f:
            f.write(b"x")
            raise KeyError("x")
    assert list(tmp_path.iterdir()) == []


def test_atomic_write_tolerates_caller_closing_file(tmp_path):
    target = tmp_path / "closed.bin"
    with lio.atomic_write(target) as f:
        f.write(b"abc")
        f.close()
    assert target.read_bytes() == b"abc"


def test_atomic_write_text_and_bytes(tmp_path):
    lio.atomic_write_text(tmp_path / "a.txt", "héllo\n")
    assert (tmp_path / "a.txt").read_text(encoding="utf-8") == "héllo\n"
    lio.atomic_write_bytes(tmp_path / "b.bin", b"\x00\x01\xff")
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\x01\xff"
    lio.atomic_write_bytes(tmp_path / "b.bin", b"")
    assert (tmp_path / "b.bin").read_bytes() == b""
    assert _temp_files(tmp_path) == []


# --------------------------------------------------------------------------
# VTP
# --------------------------------------------------------------------------


def _decode_inline(elem: ET.Element, dtype) -> np.ndarray:
    """Independent decoder (not lio's) for one binary UInt64-header DataArray."""
    blob = base64.b64decode(elem.text.strip())
    (nbytes,) = struct.unpack("<Q", blob[:8])
    assert nbytes == len(blob) - 8
    return np.frombuffer(blob[8:], dtype=dtype)


def test_vtp_roundtrip_2d(tmp_path):
    rng = np.random.default_rng(1)
    n = 37
    pts = rng.random((2, n))
    fields = {
        "rho": rng.random(n),
        "p32": rng.random(n).astype(np.float32),
        "id32": np.arange(n, dtype=np.int32) - 5,
        "id64": np.arange(n, dtype=np.int64) * (2**40),
        "u": rng.standard_normal((2, n)),
        "four": rng.standard_normal((4, n)),
        "one": rng.random((1, n)),
    }
    path = tmp_path / "snap2d.vtp"
    lio.write_vtp(path, pts, fields)
    rpts, rdata = lio.read_vtp(path)

    assert rpts.shape == (3, n) and rpts.dtype == np.float64
    assert np.array_equal(rpts[:2], pts)
    assert np.array_equal(rpts[2], np.zeros(n))
    assert set(rdata) == set(fields)
    for name in ("rho", "p32", "id32", "id64"):
        assert rdata[name].dtype == fields[name].dtype, name
        assert rdata[name].shape == (n,)
        assert np.array_equal(rdata[name], fields[name]), name
    # 2D vector padded to 3 components with zeros.
    assert rdata["u"].shape == (3, n)
    assert np.array_equal(rdata["u"][:2], fields["u"])
    assert np.array_equal(rdata["u"][2], np.zeros(n))
    assert rdata["four"].shape == (4, n)
    assert np.array_equal(rdata["four"], fields["four"])
    assert rdata["one"].shape == (n,)
    assert np.array_equal(rdata["one"], fields["one"][0])


def test_vtp_roundtrip_3d_with_nan_and_byteorder(tmp_path):
    rng = np.random.default_rng(2)
    n = 50
    pts = rng.standard_normal((3, n))
    rho = rng.random(n)
    rho[3] = np.nan
    fields = {
        "rho": rho,
        "vel": rng.standard_normal((3, n)),
        "tau": rng.standard_normal((6, n)),
        "big_endian": rng.random(n).astype(">f8"),
        "strided": rng.random((3, 2 * n))[:, ::2],
        "tag": rng.integers(-100, 100, n).astype(np.int32),
    }
    path = tmp_path / "snap3d.vtp"
    lio.write_vtp(path, pts, fields)
    rpts, rdata = lio.read_vtp(path)
    assert np.array_equal(rpts, pts)
    assert np.array_equal(rdata["rho"], rho, equal_nan=True)
    assert math.isnan(rdata["rho"][3])
    assert np.array_equal(rdata["vel"], fields["vel"])
    assert np.array_equal(rdata["tau"], fields["tau"])
    assert rdata["big_endian"].dtype == np.float64
    assert np.array_equal(rdata["big_endian"], fields["big_endian"])
    assert np.array_equal(rdata["strided"], fields["strided"])
    assert rdata["tag"].dtype == np.int32
    assert np.array_equal(rdata["tag"], fields["tag"])


def test_vtp_xml_structure_and_time(tmp_path):
    n = 5
    pts = np.arange(3 * n, dtype=np.float64).reshape(3, n)
    path = tmp_path / "t.vtp"
    lio.write_vtp(path, pts, {"u": pts * 2, "rho": np.ones(n)}, time=0.1 + 0.2)
    root = ET.parse(path).getroot()
    assert root.tag == "VTKFile"
    assert root.get("type") == "PolyData"
    assert root.get("header_type") == "UInt64"
    assert root.get("byte_order") == "LittleEndian"
    piece = root.find("PolyData/Piece")
    assert piece.get("NumberOfPoints") == str(n)
    assert piece.get("NumberOfVerts") == str(n)

    tv = root.find("PolyData/FieldData/DataArray")
    assert tv.get("Name") == "TimeValue" and tv.get("type") == "Float64"
    assert tv.get("NumberOfTuples") == "1"
    assert _decode_inline(tv, "<f8").tolist() == [0.1 + 0.2]

    conn = piece.find("Verts/DataArray[@Name='connectivity']")
    offs = piece.find("Verts/DataArray[@Name='offsets']")
    assert conn.get("type") == offs.get("type") == "Int64"
    assert _decode_inline(conn, "<i8").tolist() == list(range(n))
    assert _decode_inline(offs, "<i8").tolist() == list(range(1, n + 1))

    u = piece.find("PointData/DataArray[@Name='u']")
    assert u.get("NumberOfComponents") == "3" and u.get("format") == "binary"
    # Interleaved tuples: x0 y0 z0 x1 ...
    assert np.array_equal(_decode_inline(u, "<f8").reshape(n, 3), (pts * 2).T)
    p = piece.find("Points/DataArray")
    assert np.array_equal(_decode_inline(p, "<f8").reshape(n, 3), pts.T)


def test_vtp_without_time_has_no_field_data(tmp_path):
    path = tmp_path / "nt.vtp"
    lio.write_vtp(path, np.zeros((3, 2)), {})
    assert ET.parse(path).getroot().find("PolyData/FieldData") is None
    pts, data = lio.read_vtp(path)
    assert pts.shape == (3, 2) and data == {}


def test_vtp_zero_particles(tmp_path):
    path = tmp_path / "empty.vtp"
    lio.write_vtp(path, np.zeros((2, 0)), {"rho": np.zeros(0), "u": np.zeros((2, 0))})
    pts, data = lio.read_vtp(path)
    assert pts.shape == (3, 0)
    assert data["rho"].shape == (0,) and data["u"].shape == (3, 0)


@pytest.mark.parametrize(
    "field, match",
    [
        ({"rho": np.zeros(9)}, "'rho'.*length 9"),
        ({"vel": np.zeros((10, 3))}, "'vel'.*shape"),
        ({"cube": np.zeros((3, 10, 2))}, "'cube'.*ndim 3"),
        ({"flag": np.zeros(10, dtype=np.uint8)}, "'flag'.*dtype"),
        ({"z": np.zeros(10, dtype=complex)}, "'z'.*dtype"),
        ({"": np.zeros(10)}, "name"),
    ],
)
def test_vtp_validation_names_field_and_writes_nothing(tmp_path, field, match):
    path = tmp_path / "bad.vtp"
    with pytest.raises(ValueError, match=match):
        lio.write_vtp(path, np.zeros((3, 10)), field)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("shape", [(10,), (4, 10), (1, 10), (3, 4, 10)])
def test_vtp_validation_points(tmp_path, shape):
    with pytest.raises(ValueError, match="points"):
        lio.write_vtp(tmp_path / "bad.vtp", np.zeros(shape), {})


def test_read_vtp_malformed_files_raise_valueerror_with_path(tmp_path):
    good = tmp_path / "good.vtp"
    lio.write_vtp(good, np.random.default_rng(3).random((3, 100)), {"rho": np.ones(100)})
    raw = good.read_bytes()

    cases = {
        "garbage.vtp": b"this is not xml at all",
        "truncated.vtp": raw[: len(raw) // 2],
        "wrongtype.vtp": raw.replace(b'type="PolyData"', b'type="UnstructuredGrid"', 1),
        "badcount.vtp": raw.replace(b'NumberOfPoints="100"', b'NumberOfPoints="99"', 1),
        "badb64.vtp": raw.replace(b'format="binary">', b'format="binary">@@@@', 1),
    }
    for name, content in cases.items():
        p = tmp_path / name
        p.write_bytes(content)
        with pytest.raises(ValueError, match=name):
            lio.read_vtp(p)
    with pytest.raises(FileNotFoundError):
        lio.read_vtp(tmp_path / "missing.vtp")


# --------------------------------------------------------------------------
# PVD
# --------------------------------------------------------------------------


def test_pvd_add_truncate_reload(tmp_path):
    path = tmp_path / "run.pvd"
    pvd = lio.PVDIndex(path)
    assert pvd.entries == []
    assert not path.exists()  # absence tolerated, nothing written yet

    times = [0.0, 0.1 + 0.2, 1.0 / 3.0, 2.5]
    for i, t in enumerate(times):
        pvd.add(t, f"snap/s_{i:04d}.vtp")
    expected = [(t, f"snap/s_{i:04d}.vtp") for i, t in enumerate(times)]
    assert pvd.entries == expected
    assert lio.PVDIndex(path).entries == expected  # exact float round trip

    root = ET.parse(path).getroot()
    assert root.get("type") == "Collection"
    ds = root.findall("Collection/DataSet")
    assert len(ds) == 4
    assert ds[1].get("timestep") == repr(0.1 + 0.2)
    assert ds[1].get("group") == "" and ds[1].get("part") == "0"
    assert ds[1].get("file") == "snap/s_0001.vtp"

    reloaded = lio.PVDIndex(path)
    reloaded.truncate_after(1.0 / 3.0)
    assert reloaded.entries == expected[:3]
    assert lio.PVDIndex(path).entries == expected[:3]

    # Continue after restart: new entries are appended after the kept ones.
    reloaded.add(0.5, "snap/s_new.vtp")
    assert lio.PVDIndex(path).entries == expected[:3] + [(0.5, "snap/s_new.vtp")]

    reloaded.truncate_after(-1.0)
    assert lio.PVDIndex(path).entries == []
    assert _temp_files(tmp_path) == []


def test_pvd_readding_same_file_replaces_entry(tmp_path):
    pvd = lio.PVDIndex(tmp_path / "r.pvd")
    pvd.add(1.0, "a.vtp")
    pvd.add(2.0, "b.vtp")
    pvd.add(2.0, "b.vtp")
    assert lio.PVDIndex(tmp_path / "r.pvd").entries == [(1.0, "a.vtp"), (2.0, "b.vtp")]


def test_pvd_rejects_bad_input_and_malformed_file(tmp_path):
    pvd = lio.PVDIndex(tmp_path / "r.pvd")
    with pytest.raises(ValueError):
        pvd.add(float("nan"), "a.vtp")
    with pytest.raises(ValueError):
        pvd.add(1.0, "")
    bad = tmp_path / "bad.pvd"
    bad.write_text("<VTKFile type='Collection'><Collection><DataSet file='x.vtp'/>")
    with pytest.raises(ValueError, match="bad.pvd"):
        lio.PVDIndex(bad)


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
    assert _temp_files(tmp_path) == []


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
    before = _sha256(path)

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
    assert _sha256(path) == before
    assert _temp_files(tmp_path) == []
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


# --------------------------------------------------------------------------
# Atomicity under a hard kill (subprocess)
# --------------------------------------------------------------------------

# Shared by the child process and the parent test so both know the data.
_DATA_SRC = textwrap.dedent(
    """
    import numpy as np

    def first_data():
        rng = np.random.default_rng(20240611)
        n = 64
        pts = rng.random((3, n))
        fields = {
            "rho": rng.random(n),
            "u": rng.standard_normal((3, n)),
            "id": np.arange(n, dtype=np.int64),
        }
        arrays = {"x": pts, "v": fields["u"], "id": fields["id"]}
        attrs = {"step": 42, "time": 1.5, "case": "tgv", "cfg": {"nx": 8, "nu": 0.01}}
        return pts, fields, arrays, attrs
    """
)

_CHILD_SRC = _DATA_SRC + textwrap.dedent(
    """
    import builtins, hashlib, os, sys
    from lesph import io as lio

    kind, target, d = sys.argv[1], sys.argv[2], sys.argv[3]
    pts, fields, arrays, attrs = first_data()
    lio.write_vtp(os.path.join(d, "first.vtp"), pts, fields, time=1.5)
    lio.write_checkpoint(os.path.join(d, "first.h5"), arrays, attrs)
    for name in ("first.vtp", "first.h5"):
        with open(os.path.join(d, name), "rb") as f:
            print(name, hashlib.sha256(f.read()).hexdigest(), flush=True)

    real_open = builtins.open

    class DieMidWrite:
        # Proxy for the temp file: the first write puts half of its bytes on
        # disk, then the process dies without any cleanup (like SIGKILL).
        def __init__(self, f):
            self._f = f
        def __getattr__(self, name):
            return getattr(self._f, name)
        def write(self, data):
            mv = memoryview(data).cast("B")
            self._f.write(mv[: max(1, len(mv) // 2)])
            self._f.flush()
            os.fsync(self._f.fileno())
            os._exit(86)

    def killing_open(file, mode="r", *args, **kwargs):
        f = real_open(file, mode, *args, **kwargs)
        if ".tmp-" in os.fspath(file) and "w" in mode:
            return DieMidWrite(f)
        return f

    builtins.open = killing_open
    stem = "first" if target == "overwrite" else "second"
    if kind == "vtp":
        lio.write_vtp(os.path.join(d, stem + ".vtp"), pts * 2.0, {"rho": fields["rho"] + 1.0})
    else:
        lio.write_checkpoint(os.path.join(d, stem + ".h5"), {"x": pts * 2.0}, {"step": 43})
    print("NOT KILLED", flush=True)
    """
)


@pytest.mark.parametrize("target", ["new", "overwrite"])
@pytest.mark.parametrize("kind", ["vtp", "ckpt"])
def test_killed_mid_write_leaves_previous_files_intact(tmp_path, kind, target):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(SRC_DIR), *filter(None, [env.get("PYTHONPATH")])])
    proc = subprocess.run(
        [sys.executable, "-c", _CHILD_SRC, kind, target, str(tmp_path)],
        env=env, capture_output=True, text=True, timeout=120,
    )
    # 86 is the child's os._exit code: the kill really happened mid-write
    # (an ordinary exception would exit with 1, a missed hook with 0).
    assert proc.returncode == 86, proc.stdout + proc.stderr
    hashes = dict(line.split() for line in proc.stdout.splitlines())
    assert "NOT KILLED" not in proc.stdout

    ext = "vtp" if kind == "vtp" else "h5"
    # The killed write did begin: its partial temp file is still there...
    stale = _temp_files(tmp_path)
    stem = "first" if target == "overwrite" else "second"
    assert len(stale) == 1 and stale[0].startswith(f".{stem}.{ext}.tmp-"), stale
    assert (tmp_path / stale[0]).stat().st_size > 0
    # ...but nothing was created under the second final name.
    assert not (tmp_path / "second.vtp").exists()
    assert not (tmp_path / "second.h5").exists()

    # The first files are byte-identical to what was written, and readable.
    assert _sha256(tmp_path / "first.vtp") == hashes["first.vtp"]
    assert _sha256(tmp_path / "first.h5") == hashes["first.h5"]
    ns: dict = {}
    exec(_DATA_SRC, ns)
    pts, fields, arrays, attrs = ns["first_data"]()
    rpts, rdata = lio.read_vtp(tmp_path / "first.vtp")
    assert np.array_equal(rpts, pts)
    for name, a in fields.items():
        assert np.array_equal(rdata[name], a)
    rarrays, rattrs = lio.read_checkpoint(tmp_path / "first.h5")
    for name, a in arrays.items():
        assert rarrays[name].tobytes() == a.tobytes()
    assert rattrs == attrs


# --------------------------------------------------------------------------
# CSV
# --------------------------------------------------------------------------


def test_csv_roundtrip_exact(tmp_path):
    columns = ["step", "time", "E_kin", "flag"]
    rows = [
        [0, 0.0, 1.0 / 3.0, True],
        [1, 0.1 + 0.2, 1e-300, False],
        [2**52, np.float64(2.0 / 7.0), float("nan"), 1],
        [-3, float("inf"), -0.0, np.int64(5)],
        [4, np.float32(0.1), 5e-324, 0],
    ]
    path = tmp_path / "diag.csv"
    lio.write_csv(path, columns, rows)

    text = path.read_text()
    lines = text.splitlines()
    assert lines[0] == "step,time,E_kin,flag"
    assert lines[1] == "0,0.0,0.3333333333333333,1"
    assert lines[3].startswith(f"{2**52},{float(2.0 / 7.0)!r},nan,1")

    rcols, rrows = lio.read_csv(path)
    assert rcols == columns
    assert len(rrows) == len(rows)
    for got, want in zip(rrows, rows):
        assert all(type(v) is float for v in got)
        for g, w in zip(got, want):
            w = float(w)
            if math.isnan(w):
                assert math.isnan(g)
            else:
                assert g == w and math.copysign(1.0, g) == math.copysign(1.0, w)
    assert rrows[4][1] == float(np.float32(0.1))


def test_csv_header_only_and_errors(tmp_path):
    path = tmp_path / "h.csv"
    lio.write_csv(path, ["a", "b"], [])
    assert lio.read_csv(path) == (["a", "b"], [])

    with pytest.raises(ValueError, match="row 1"):
        lio.write_csv(tmp_path / "x.csv", ["a", "b"], [[1, 2], [3]])
    with pytest.raises(ValueError, match="'b'"):
        lio.write_csv(tmp_path / "x.csv", ["a", "b"], [[1, "2.5"]])   # label that looks numeric
    with pytest.raises(ValueError, match="'b'"):
        lio.write_csv(tmp_path / "x.csv", ["a", "b"], [[1, None]])
    with pytest.raises(ValueError, match="duplicate"):
        lio.write_csv(tmp_path / "x.csv", ["a", "a"], [])
    assert not (tmp_path / "x.csv").exists()

    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n3\n")
    with pytest.raises(ValueError, match="bad.csv"):
        lio.read_csv(bad)
    lab = tmp_path / "labels.csv"
    lio.write_csv(lab, ["a", "limit"], [[1, "acoustic"], [2.5, "force,t_end"]])
    assert lio.read_csv(lab) == (["a", "limit"], [[1.0, "acoustic"], [2.5, "force,t_end"]])
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    with pytest.raises(ValueError, match="empty"):
        lio.read_csv(empty)
