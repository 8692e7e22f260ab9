"""lesph.io.vtk: VTP particle snapshots and the PVD collection."""

from __future__ import annotations

import base64
import math
import struct
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from lesph import io as lio
from lesph.io.vtk import vtp_size
from helpers import temp_files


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


def test_vtp_float32_rounds_floats_keeps_integers_and_halves_the_data(tmp_path):
    """precision="float32": points and float fields written as Float32 (each value the nearest
    float32), integer fields untouched; the file within 0.5 % of vtp_size's estimate and its
    float data half that of the float64 file; the .pvtp index declares the same types."""
    rng = np.random.default_rng(3)
    n = 2000
    pts = rng.random((2, n))
    fields = {"rho": 1 + 1e-3 * rng.random(n), "u": rng.standard_normal((2, n)),
              "id": np.arange(n, dtype=np.int64)}
    p32, p64 = tmp_path / "a32.vtp", tmp_path / "a64.vtp"
    lio.write_vtp(p32, pts, fields, precision="float32")
    lio.write_vtp(p64, pts, fields)
    rpts, rdata = lio.read_vtp(p32)
    assert np.array_equal(rpts[:2], pts.astype(np.float32).astype(np.float64))
    assert rdata["rho"].dtype == np.float32 and np.array_equal(rdata["rho"],
                                                             fields["rho"].astype(np.float32))
    assert np.array_equal(rdata["u"][:2], fields["u"].astype(np.float32))
    assert rdata["id"].dtype == np.int64 and np.array_equal(rdata["id"], fields["id"])
    types = {e.get("Name"): e.get("type") for e in ET.parse(p32).iter("DataArray")}
    assert types["rho"] == types["u"] == types["Points"] == "Float32" and types["id"] == "Int64"
    layout = {"rho": (1, "<f8"), "u": (2, "<f8"), "id": (1, "<i8")}
    for path, prec in ((p32, "float32"), (p64, "float64")):
        assert abs(path.stat().st_size / vtp_size(n, layout, 2, prec) - 1) < 5e-3
    ints = 4 * 8 * n * 3 / 3            # id, connectivity, offsets: 8 bytes each, base64
    assert abs((p32.stat().st_size - ints) / (p64.stat().st_size - ints) - 0.5) < 0.01
    lio.write_pvtp(tmp_path / "i.pvtp", ["a32.vtp"], fields, 2, precision="float32")
    idx = ET.parse(tmp_path / "i.pvtp").getroot()
    assert {e.get("Name"): e.get("type") for e in idx.iter("PDataArray")}.get("rho") == "Float32"
    assert np.array_equal(lio.read_vtp(tmp_path / "i.pvtp")[1]["rho"], rdata["rho"])
    with pytest.raises(ValueError, match="precision"):
        lio.write_vtp(tmp_path / "b.vtp", pts, fields, precision="half")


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
    assert temp_files(tmp_path) == []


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


def test_pvtp_index_of_pieces_reads_back_as_one_dataset(tmp_path):
    """Three pieces and their .pvtp index (as an MPI run writes them) read back as the
    concatenation of the pieces, in index order."""
    rng = np.random.default_rng(5)
    pieces, parts = [], []
    for r, n in enumerate((4, 0, 7)):
        x = rng.random((2, n))
        f = {"velocity": rng.random((2, n)), "rho": rng.random(n),
             "id": np.arange(10 * r, 10 * r + n, dtype=np.int64)}
        (tmp_path / "snap").mkdir(exist_ok=True)
        lio.write_vtp(tmp_path / "snap" / f"piece_{r}.vtp", x, f, time=0.5)
        pieces.append(f"snap/piece_{r}.vtp")
        parts.append((x, f))
    lio.write_pvtp(tmp_path / "snap.pvtp", pieces, parts[0][1], 2, time=0.5)
    pts, data = lio.read_vtp(tmp_path / "snap.pvtp")
    assert pts.shape == (3, 11)
    assert np.array_equal(pts[:2], np.concatenate([x for x, _ in parts], axis=1))
    assert np.array_equal(data["id"], np.concatenate([f["id"] for _, f in parts]))
    assert np.array_equal(data["velocity"][:2],
                          np.concatenate([f["velocity"] for _, f in parts], axis=1))
    text = (tmp_path / "snap.pvtp").read_text()
    assert 'type="PPolyData"' in text and text.count("<Piece Source=") == 3
    assert '<PDataArray type="Int64" Name="id" NumberOfComponents="1"/>' in text
    (tmp_path / "snap" / "piece_2.vtp").unlink()
    with pytest.raises(FileNotFoundError):
        lio.read_vtp(tmp_path / "snap.pvtp")
