"""ParaView output: VTK XML PolyData particle snapshots (``.vtp``) and the ``.pvd`` collection."""

from __future__ import annotations

import base64
import math
import os
import struct
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from xml.sax.saxutils import quoteattr

import numpy as np

from . import atomic
from .atomic import PathLike


# dtypes we write, keyed by (kind, itemsize) so that byte order does not
# matter on input (we always write little-endian).
_VTK_WRITE_TYPES = {
    ("f", 8): "Float64",
    ("f", 4): "Float32",
    ("i", 4): "Int32",
    ("i", 8): "Int64",
}
# The reader accepts every fixed-size VTK numeric type, so files produced by
# other tools (ParaView, meshio, ...) can be inspected too.
_VTK_READ_TYPES = {
    "Float64": np.float64,
    "Float32": np.float32,
    "Int8": np.int8,
    "UInt8": np.uint8,
    "Int16": np.int16,
    "UInt16": np.uint16,
    "Int32": np.int32,
    "UInt32": np.uint32,
    "Int64": np.int64,
    "UInt64": np.uint64,
}
_HEADER_FORMATS = {"UInt32": "<I", "UInt64": "<Q"}


# snapshot precisions: the dtype of points and float fields, and its VTK type
FLOAT_TYPES = {"float64": ("<f8", "Float64"), "float32": ("<f4", "Float32")}


def _at_precision(value, precision: str):
    """A float array in the snapshot precision (rounded to nearest); others unchanged."""
    a = np.asarray(value)
    return a.astype(np.float32) if precision == "float32" and a.dtype.kind == "f" else a


def _vtk_binary(arr: np.ndarray) -> str:
    """Base64 payload for an inline ``format="binary"`` DataArray.

    Layout expected by VTK for uncompressed data with ``header_type="UInt64"``:
    an 8-byte little-endian byte count followed by the raw little-endian
    values, base64-encoded together as one string.
    """
    raw = np.ascontiguousarray(arr, dtype=arr.dtype.newbyteorder("<")).tobytes()
    return base64.b64encode(struct.pack("<Q", len(raw)) + raw).decode("ascii")


def _data_array(arr: np.ndarray, vtk_type: str, ncomp: int, name: str | None = None,
                ntuples: int | None = None) -> str:
    attrs = f'type="{vtk_type}"'
    if name is not None:
        attrs += f" Name={quoteattr(name)}"
    attrs += f' NumberOfComponents="{ncomp}"'
    if ntuples is not None:
        attrs += f' NumberOfTuples="{ntuples}"'
    return f'<DataArray {attrs} format="binary">{_vtk_binary(arr)}</DataArray>\n'


def _field_for_vtk(name: object, value: object, n: int, dim: int) -> tuple[np.ndarray, str, int]:
    """Validate one point-data field; return (tuples (n, ncomp), vtk type, ncomp)."""
    if not isinstance(name, str) or not name:
        raise ValueError(f"point_data field name {name!r} must be a non-empty string")
    arr = np.asarray(value)
    vtk_type = _VTK_WRITE_TYPES.get((arr.dtype.kind, arr.dtype.itemsize))
    if vtk_type is None:
        raise ValueError(
            f"point_data field {name!r} has unsupported dtype {arr.dtype}; "
            "use float64, float32, int32 or int64"
        )
    if arr.ndim == 1:
        if arr.shape[0] != n:
            raise ValueError(
                f"point_data field {name!r} has length {arr.shape[0]}, expected {n} (number of points)"
            )
        return arr.reshape(n, 1), vtk_type, 1
    if arr.ndim == 2:
        k, m = arr.shape
        if m != n or k == 0:
            raise ValueError(
                f"point_data field {name!r} has shape {arr.shape}, expected ({n},) or (k, {n}) "
                "with components first"
            )
        if dim == 2 and k == 2:
            # Pad 2D vectors with z=0 so ParaView treats them as 3-vectors
            # (Glyph and Stream Tracer only accept 3-component vectors).
            arr = np.concatenate([arr, np.zeros((1, n), dtype=arr.dtype)], axis=0)
            k = 3
        # VTK stores tuples interleaved (x0 y0 z0 x1 y1 z1 ...), i.e. (n, k).
        return arr.T, vtk_type, k
    raise ValueError(
        f"point_data field {name!r} has ndim {arr.ndim} (shape {arr.shape}), expected 1 or 2"
    )


def write_vtp(path: PathLike, points: np.ndarray, point_data: Mapping[str, np.ndarray],
              time: float | None = None, precision: str = "float64") -> None:
    """Write particles as a VTK XML PolyData file (``.vtp``) readable by ParaView.

    Parameters
    ----------
    path:
        Destination file; replaced atomically.
    points:
        Particle positions, shape ``(DIM, n)`` with ``DIM`` in {2, 3}.  Cast
        to float64; 2D positions are written with ``z = 0``.
    point_data:
        ``name -> array``.  Shape ``(n,)``: scalar field.  Shape ``(DIM, n)``:
        vector, written with 3 components (2D vectors padded with zeros).
        Shape ``(k, n)`` for any other ``k``: ``k``-component field.  Dtypes
        float64, float32, int32, int64 are written as such; NaN is allowed.
    time:
        Optional simulation time, stored as FieldData ``TimeValue`` (Float64,
        one tuple), which ParaView shows as the dataset's time.
    precision:
        ``"float32"`` writes the points and every float field as Float32
        (rounded to nearest; half the bytes of float64 data); ``"float64"``
        (default) writes floats as they are.

    Each particle is one vertex cell (connectivity ``0..n-1``, offsets
    ``1..n``), so ParaView renders it without a Glyph filter.  Data are inline
    base64 (``format="binary"``, ``header_type="UInt64"``, little-endian):
    one self-contained file per snapshot, no appended raw section to corrupt.

    Raises
    ------
    ValueError
        If ``points`` or a field has the wrong shape or dtype; the message
        names the offending field.
    """
    pts = np.asarray(points)
    if pts.ndim != 2 or pts.shape[0] not in (2, 3):
        raise ValueError(f"points has shape {pts.shape}, expected (DIM, n) with DIM in {{2, 3}}")
    if pts.dtype.kind not in "fiu":
        raise ValueError(f"points has unsupported dtype {pts.dtype}, expected float64")
    dim, n = pts.shape
    if precision not in FLOAT_TYPES:
        raise ValueError(f"precision {precision!r}: expected one of {list(FLOAT_TYPES)}")
    pts3 = np.zeros((n, 3), dtype=FLOAT_TYPES[precision][0])
    pts3[:, :dim] = pts.T

    if not isinstance(point_data, Mapping):
        raise ValueError("point_data must be a mapping name -> array")
    point_data = {k: _at_precision(v, precision) for k, v in point_data.items()}
    # Validate everything before opening the file so a bad field cannot even
    # leave a temp file behind.
    fields = [(name, *_field_for_vtk(name, value, n, dim)) for name, value in point_data.items()]
    if time is not None:
        time = float(time)

    with atomic.atomic_write(path) as f:
        w = f.write
        w(b'<?xml version="1.0"?>\n')
        w(b'<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" '
          b'header_type="UInt64">\n<PolyData>\n')
        if time is not None:
            w(b"<FieldData>\n")
            w(_data_array(np.array([time], dtype="<f8"), "Float64", 1, "TimeValue", 1).encode())
            w(b"</FieldData>\n")
        w(f'<Piece NumberOfPoints="{n}" NumberOfVerts="{n}" NumberOfLines="0" '
          f'NumberOfStrips="0" NumberOfPolys="0">\n'.encode())
        w(b"<PointData>\n")
        for name, tuples, vtk_type, ncomp in fields:
            # Strings are written one array at a time so memory stays at one
            # base64 copy of the largest field, not of the whole file.
            w(_data_array(tuples, vtk_type, ncomp, name).encode("utf-8"))
        w(b"</PointData>\n<Points>\n")
        w(_data_array(pts3, FLOAT_TYPES[precision][1], 3, "Points").encode())
        w(b"</Points>\n<Verts>\n")
        w(_data_array(np.arange(n, dtype="<i8"), "Int64", 1, "connectivity").encode())
        w(_data_array(np.arange(1, n + 1, dtype="<i8"), "Int64", 1, "offsets").encode())
        w(b"</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n")


def vtp_size(n: int, layout: Mapping[str, tuple[int, str]], dim: int,
             precision: str = "float64") -> int:
    """Bytes of the :func:`write_vtp` file of ``n`` particles whose fields have the
    (components, dtype) of ``layout``, up to the XML tags (~100 bytes a field): each array is a
    UInt64 byte count and its values, base64-encoded (4 characters per 3 bytes); a
    ``dim``-component vector is written with 3; points and float fields in ``precision``;
    connectivity and offsets Int64."""
    def b64(raw: int) -> int:
        return 4 * (-(-(8 + raw) // 3))
    fbytes = np.dtype(FLOAT_TYPES[precision][0]).itemsize
    total = 0
    for ncomp, dtype in layout.values():
        dt = np.dtype(dtype)
        size = fbytes if dt.kind == "f" else dt.itemsize
        total += b64(n * (3 if ncomp == dim else ncomp) * size) + 100
    return total + b64(3 * fbytes * n) + 2 * b64(8 * n) + 600


def write_pvtp(path: PathLike, pieces: list[str], point_data: Mapping[str, np.ndarray],
               dim: int, time: float | None = None, precision: str = "float64") -> None:
    """Write the ParaView index (``.pvtp``, PPolyData) of a snapshot written as pieces, one
    ``.vtp`` per process (:func:`write_vtp`), listed by path relative to ``path``'s directory.

    ``point_data`` is one piece's fields (any piece: they all have the same names, types and
    component counts), from which the index declares them; ``dim`` the dimension of the points.
    ParaView opens the index as one dataset; :func:`read_vtp` reads it back as one.
    ``precision``: that of the pieces (:func:`write_vtp`).
    """
    fields = [(name, *_field_for_vtk(name, _at_precision(value, precision),
                                     np.shape(value)[-1], dim)[1:])
              for name, value in point_data.items()]
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="PPolyData" version="1.0" byte_order="LittleEndian" '
             'header_type="UInt64">', '<PPolyData GhostLevel="0">']
    if time is not None:
        lines += ["<FieldData>",
                  _data_array(np.array([float(time)], dtype="<f8"), "Float64", 1, "TimeValue",
                              1).rstrip("\n"), "</FieldData>"]
    lines.append("<PPointData>")
    lines += [f'<PDataArray type="{vtk_type}" Name={quoteattr(name)} '
              f'NumberOfComponents="{ncomp}"/>' for name, vtk_type, ncomp in fields]
    lines += ["</PPointData>", f'<PPoints><PDataArray type="{FLOAT_TYPES[precision][1]}" '
              'NumberOfComponents="3"/></PPoints>']
    lines += [f"<Piece Source={quoteattr(p)}/>" for p in pieces]
    lines += ["</PPolyData>", "</VTKFile>", ""]
    atomic.atomic_write_text(path, "\n".join(lines))


def _decode_data_array(elem: ET.Element, header_fmt: str, byte_order: str,
                       ntuples: int) -> tuple[np.ndarray, int]:
    """Decode one DataArray into shape (ntuples, ncomp); return (array, ncomp)."""
    vtk_type = elem.get("type")
    if vtk_type not in _VTK_READ_TYPES:
        raise ValueError(f"unsupported DataArray type {vtk_type!r}")
    dtype = np.dtype(_VTK_READ_TYPES[vtk_type]).newbyteorder("<" if byte_order == "LittleEndian" else ">")
    ncomp = int(elem.get("NumberOfComponents", "1"))
    if ncomp < 1:
        raise ValueError(f"NumberOfComponents={ncomp}")
    fmt = elem.get("format", "ascii")
    text = "".join((elem.text or "").split())
    if fmt == "binary":
        hsize = struct.calcsize(header_fmt)
        hchars = 4 * -(-hsize // 3)
        head = text[:hchars]
        if head.endswith("="):
            # Header encoded on its own (padded), data encoded separately.
            header = base64.b64decode(head, validate=True)
            raw = base64.b64decode(text[hchars:], validate=True)
        else:
            # Header and data encoded together as one stream (what we write).
            blob = base64.b64decode(text, validate=True)
            header, raw = blob[:hsize], blob[hsize:]
        if len(header) != hsize:
            raise ValueError("truncated binary header")
        (nbytes,) = struct.unpack(header_fmt, header)
        if nbytes > len(raw):
            raise ValueError(f"binary header says {nbytes} bytes but only {len(raw)} present")
        values = np.frombuffer(raw[:nbytes], dtype=dtype)
    elif fmt == "ascii":
        values = np.array((elem.text or "").split(), dtype=dtype)
    else:
        raise ValueError(f"unsupported DataArray format {fmt!r} (only binary and ascii)")
    if values.size != ntuples * ncomp:
        raise ValueError(
            f"DataArray has {values.size} values, expected {ntuples} x {ncomp}"
        )
    # Native byte order, own memory (frombuffer views are read-only).
    return values.astype(dtype.newbyteorder("="), copy=True).reshape(ntuples, ncomp), ncomp


def read_vtp(path: PathLike) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Read a ``.vtp`` file written by :func:`write_vtp` (or a compatible one).

    Returns
    -------
    points:
        float64 array of shape ``(3, n)`` (2D files have ``z == 0``).
    point_data:
        ``name -> array``: shape ``(n,)`` for 1-component arrays, ``(ncomp, n)``
        otherwise (so a 2D vector comes back as ``(3, n)`` with zero z).

    Supports uncompressed inline ``binary`` (UInt32 or UInt64 header) and
    ``ascii`` DataArrays with a single Piece.  FieldData (e.g. ``TimeValue``)
    is not returned.

    Raises
    ------
    ValueError
        If the file is not a well-formed single-piece PolyData file; the
        message names ``path``.  A missing file raises ``FileNotFoundError``.
    """
    path = os.fspath(path)
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise ValueError(f"{path}: malformed VTP file (XML error: {exc})") from None
    if root.tag == "VTKFile" and root.get("type") == "PPolyData":
        return _read_pieces(path, root)
    try:
        if root.tag != "VTKFile" or root.get("type") != "PolyData":
            raise ValueError(f"not a VTKFile of type PolyData (root <{root.tag}> type={root.get('type')!r})")
        if root.get("compressor"):
            raise ValueError(f"compressed data ({root.get('compressor')}) is not supported")
        header_type = root.get("header_type", "UInt32")
        if header_type not in _HEADER_FORMATS:
            raise ValueError(f"unsupported header_type {header_type!r}")
        header_fmt = _HEADER_FORMATS[header_type]
        byte_order = root.get("byte_order", "LittleEndian")
        if byte_order not in ("LittleEndian", "BigEndian"):
            raise ValueError(f"unknown byte_order {byte_order!r}")
        if byte_order == "BigEndian":
            header_fmt = ">" + header_fmt[1:]
        pieces = root.findall("./PolyData/Piece")
        if len(pieces) != 1:
            raise ValueError(f"expected exactly one <Piece>, found {len(pieces)}")
        piece = pieces[0]
        n = int(piece.get("NumberOfPoints", ""))
        pts_elem = piece.find("./Points/DataArray")
        if pts_elem is None:
            raise ValueError("missing <Points><DataArray>")
        pts, ncomp = _decode_data_array(pts_elem, header_fmt, byte_order, n)
        if ncomp != 3:
            raise ValueError(f"Points have {ncomp} components, expected 3")
        points = np.ascontiguousarray(pts.T, dtype=np.float64)
        data: dict[str, np.ndarray] = {}
        for elem in piece.findall("./PointData/DataArray"):
            name = elem.get("Name")
            if not name:
                raise ValueError("PointData DataArray without Name")
            try:
                values, ncomp = _decode_data_array(elem, header_fmt, byte_order, n)
            except ValueError as exc:
                raise ValueError(f"point data {name!r}: {exc}") from None
            data[name] = values[:, 0].copy() if ncomp == 1 else np.ascontiguousarray(values.T)
    except (ValueError, TypeError, KeyError, struct.error) as exc:
        # binascii.Error (bad base64) is a ValueError subclass.
        raise ValueError(f"{path}: malformed VTP file ({exc})") from None
    return points, data


def _read_pieces(path: str, root: ET.Element) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The pieces of a ``.pvtp`` index read as one dataset (pieces in index order)."""
    sources = [p.get("Source") for p in root.findall("./PPolyData/Piece")]
    if not sources or not all(sources):
        raise ValueError(f"{path}: malformed PVTP file (no pieces, or a piece without Source)")
    base = os.path.dirname(path)
    parts = [read_vtp(os.path.join(base, s)) for s in sources]
    names = set(parts[0][1])
    if any(set(d) != names for _, d in parts):
        raise ValueError(f"{path}: the pieces of this PVTP file have different fields")
    points = np.concatenate([p for p, _ in parts], axis=1)
    data = {k: np.concatenate([d[k] for _, d in parts], axis=-1) for k in parts[0][1]}
    return points, data


# --------------------------------------------------------------------------


class PVDIndex:
    """ParaView ``.pvd`` collection file listing snapshots by time.

    ``PVDIndex(path)`` loads ``path`` if it exists (an absent file is an empty
    index; nothing is written until the first change).  Every change rewrites
    the whole file atomically, so ParaView, or a restart, never sees a
    half-written index.

    ``relpath`` entries are stored as given (with ``/`` separators);
    ParaView resolves them relative to the ``.pvd`` file's directory.
    """

    def __init__(self, path: PathLike) -> None:
        self.path = os.fspath(path)
        self._entries: list[tuple[float, str]] = []
        if os.path.exists(self.path):
            self._entries = self._load()

    def _load(self) -> list[tuple[float, str]]:
        try:
            root = ET.parse(self.path).getroot()
        except ET.ParseError as exc:
            raise ValueError(f"{self.path}: malformed PVD file (XML error: {exc})") from None
        if root.tag != "VTKFile" or root.get("type") != "Collection":
            raise ValueError(f"{self.path}: malformed PVD file (not a VTKFile of type Collection)")
        entries = []
        for ds in root.findall("./Collection/DataSet"):
            ts, file = ds.get("timestep"), ds.get("file")
            if ts is None or not file:
                raise ValueError(f"{self.path}: malformed PVD file (DataSet without timestep or file)")
            try:
                entries.append((float(ts), file))
            except ValueError:
                raise ValueError(f"{self.path}: malformed PVD file (bad timestep {ts!r})") from None
        return entries

    @property
    def entries(self) -> list[tuple[float, str]]:
        """A copy of the ``(time, relpath)`` entries, in file order."""
        return list(self._entries)

    def add(self, time: float, relpath: str) -> None:
        """Append a snapshot at ``time`` and rewrite the file.

        If ``relpath`` is already indexed, its old entry is dropped first: a
        restarted run that rewrites the same snapshot file must not list it
        twice.
        """
        t = float(time)
        if not math.isfinite(t):
            raise ValueError(f"PVD timestep must be finite, got {time!r}")
        if not isinstance(relpath, str) or not relpath:
            raise ValueError(f"PVD file entry must be a non-empty string, got {relpath!r}")
        relpath = relpath.replace(os.sep, "/")
        self._entries = [e for e in self._entries if e[1] != relpath]
        self._entries.append((t, relpath))
        self._write()

    def truncate_after(self, time: float) -> None:
        """Drop entries with ``timestep > time`` and rewrite the file.

        Used on restart from a checkpoint at ``time``: snapshots written after
        the checkpoint belong to the abandoned trajectory.
        """
        t = float(time)
        self._entries = [e for e in self._entries if e[0] <= t]
        self._write()

    def _write(self) -> None:
        lines = [
            '<?xml version="1.0"?>',
            '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
            "  <Collection>",
        ]
        for t, rel in self._entries:
            # repr(float) is the shortest string that round-trips exactly, so
            # truncate_after() comparisons after a reload are exact.
            lines.append(
                f'    <DataSet timestep="{t!r}" group="" part="0" file={quoteattr(rel)}/>'
            )
        lines += ["  </Collection>", "</VTKFile>", ""]
        atomic.atomic_write_text(self.path, "\n".join(lines))

    def __len__(self) -> int:
        return len(self._entries)

    def __repr__(self) -> str:
        return f"PVDIndex({self.path!r}, {len(self._entries)} entries)"


# --------------------------------------------------------------------------
