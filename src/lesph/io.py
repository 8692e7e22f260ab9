"""Crash-safe output for lesph: VTK snapshots, PVD index, HDF5 checkpoints, CSV.

Every writer in this module goes through :func:`atomic_write`: the bytes are
written to a temporary file next to the target, flushed and fsync'ed, and
only then renamed over the final name with :func:`os.replace`.  A run that is
killed (OOM killer, wall-clock limit, Ctrl-C) in the middle of a write
therefore never leaves a truncated file under the final name, and whatever
file was there before stays complete and readable.  Restart logic relies on
this: a checkpoint or ``.pvd`` that exists under its final name is whole.

Public interface
----------------
* :func:`atomic_write`, :func:`atomic_write_text`, :func:`atomic_write_bytes`
* :func:`write_vtp`, :func:`read_vtp` -- VTK XML PolyData particle snapshots
* :class:`PVDIndex` -- ParaView ``.pvd`` collection of snapshots
* :func:`write_checkpoint`, :func:`read_checkpoint`, :class:`CheckpointError`
* :func:`write_csv`, :func:`read_csv`
"""

from __future__ import annotations

import base64
import contextlib
import csv
import io as _stdio
import json
import math
import os
import struct
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Mapping, Sequence
from typing import BinaryIO
from xml.sax.saxutils import quoteattr

import h5py
import numpy as np

__all__ = [
    "CheckpointError",
    "PVDIndex",
    "atomic_write",
    "atomic_write_bytes",
    "atomic_write_text",
    "read_checkpoint",
    "read_csv",
    "read_vtp",
    "write_checkpoint",
    "write_csv",
    "write_vtp",
]

PathLike = str | os.PathLike


# --------------------------------------------------------------------------
# Atomic file replacement
# --------------------------------------------------------------------------


def _fsync_directory(directory: str) -> None:
    """fsync a directory so the rename itself survives a power cut.

    Best-effort: some platforms (Windows) and filesystems cannot open or
    fsync a directory; the data file was already fsync'ed, so losing the
    rename on a crash only means the *previous* version is what survives.
    """
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_write(path: PathLike) -> Iterator[BinaryIO]:
    """Open a temporary file that atomically replaces ``path`` on success.

    Yields a binary file object (opened ``"w+b"``, so readers/writers that
    seek and read back, such as h5py, can use it) on
    ``.{basename}.tmp-{pid}`` in the same directory as ``path``.  The temp
    file lives in the same directory because :func:`os.replace` is only
    atomic within one filesystem.

    On normal exit of the ``with`` block the file is flushed, fsync'ed,
    closed and renamed onto ``path``; then the directory is fsync'ed
    (best-effort).  If the block raises (any exception, including
    ``KeyboardInterrupt``), the temp file is removed, ``path`` is left
    untouched and the exception propagates.

    If the process is killed outright, a stale temp file may remain; it is a
    dot-file with a distinct name, so nothing reads it by mistake, and the
    next write from a process with the same pid simply truncates it.

    Example::

        with atomic_write("out/summary.json") as f:
            f.write(b"{}")
    """
    path = os.fspath(path)
    directory, base = os.path.split(os.path.abspath(path))
    tmp = os.path.join(directory, f".{base}.tmp-{os.getpid()}")
    f = open(tmp, "w+b")  # noqa: SIM115 -- closed explicitly below
    try:
        yield f
        if f.closed:
            # The caller closed it (e.g. a library that closes what it is
            # given); the data is in the page cache but not yet on disk.
            fd = os.open(tmp, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
        else:
            f.flush()
            # fsync *before* the rename: otherwise a crash could persist the
            # rename but not the data, leaving an empty file under `path`.
            os.fsync(f.fileno())
            f.close()
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(Exception):
            f.close()
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    _fsync_directory(directory)


def atomic_write_bytes(path: PathLike, data: bytes) -> None:
    """Atomically replace ``path`` with ``data`` (see :func:`atomic_write`)."""
    with atomic_write(path) as f:
        f.write(data)


def atomic_write_text(path: PathLike, text: str, encoding: str = "utf-8") -> None:
    """Atomically replace ``path`` with ``text`` encoded as ``encoding``."""
    atomic_write_bytes(path, text.encode(encoding))


# --------------------------------------------------------------------------
# VTK XML PolyData (.vtp)
# --------------------------------------------------------------------------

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
              time: float | None = None) -> None:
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
    pts3 = np.zeros((n, 3), dtype="<f8")
    pts3[:, :dim] = pts.T

    if not isinstance(point_data, Mapping):
        raise ValueError("point_data must be a mapping name -> array")
    # Validate everything before opening the file so a bad field cannot even
    # leave a temp file behind.
    fields = [(name, *_field_for_vtk(name, value, n, dim)) for name, value in point_data.items()]
    if time is not None:
        time = float(time)

    with atomic_write(path) as f:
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
        w(_data_array(pts3, "Float64", 3, "Points").encode())
        w(b"</Points>\n<Verts>\n")
        w(_data_array(np.arange(n, dtype="<i8"), "Int64", 1, "connectivity").encode())
        w(_data_array(np.arange(1, n + 1, dtype="<i8"), "Int64", 1, "offsets").encode())
        w(b"</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n")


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


# --------------------------------------------------------------------------
# ParaView collection (.pvd)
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
        atomic_write_text(self.path, "\n".join(lines))

    def __len__(self) -> int:
        return len(self._entries)

    def __repr__(self) -> str:
        return f"PVDIndex({self.path!r}, {len(self._entries)} entries)"


# --------------------------------------------------------------------------
# HDF5 checkpoints
# --------------------------------------------------------------------------

_COMPLETE_ATTR = "lesph_checkpoint_complete"
_JSON_ATTRS = "lesph_json_attrs"
_RESERVED_ATTRS = frozenset({_COMPLETE_ATTR, _JSON_ATTRS})


class CheckpointError(ValueError):
    """A checkpoint cannot be used: missing, not HDF5, truncated or incomplete."""


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def _check_json_value(value: object, where: str) -> None:
    """Reject values whose JSON round trip would not give back an equal object."""
    if value is None or isinstance(value, (bool, int, float, str)):
        return
    if isinstance(value, list):
        for i, v in enumerate(value):
            _check_json_value(v, f"{where}[{i}]")
        return
    if isinstance(value, dict):
        for k, v in value.items():
            if not isinstance(k, str):
                raise ValueError(f"{where}: dict key {k!r} is not a string (JSON would change it)")
            _check_json_value(v, f"{where}[{k!r}]")
        return
    raise ValueError(
        f"{where}: {type(value).__name__} is not JSON-native "
        "(use dict with str keys, list, str, int, float, bool, None)"
    )


def _attr_for_hdf5(name: str, value: object) -> tuple[object, bool]:
    """Return (value to store, is_json)."""
    # bool before int: bool is an int subclass but must come back as bool.
    if isinstance(value, (bool, np.bool_)):
        return np.bool_(value), False
    if isinstance(value, (int, np.integer)):
        v = int(value)
        if not -(2**63) <= v < 2**63:
            raise ValueError(f"checkpoint attr {name!r}: int {v} does not fit in int64")
        return np.int64(v), False
    if isinstance(value, (float, np.floating)):
        return np.float64(value), False
    if isinstance(value, str):
        return value, False
    if isinstance(value, dict):
        _check_json_value(value, f"checkpoint attr {name!r}")
        return json.dumps(value), True
    raise ValueError(
        f"checkpoint attr {name!r} has unsupported type {type(value).__name__} "
        "(int, float, str, bool or dict)"
    )


def write_checkpoint(path: PathLike, arrays: Mapping[str, np.ndarray],
                     attrs: Mapping[str, object]) -> None:
    """Write a restart checkpoint as an HDF5 file, atomically.

    Every array becomes a root-group dataset with its exact dtype and shape
    (no compression, no chunking: the round trip is bitwise).  ``attrs``
    values may be int, float, str, bool or dict; dicts are stored as JSON
    strings and listed in the ``lesph_json_attrs`` attribute so that
    :func:`read_checkpoint` decodes them back.  The attribute
    ``lesph_checkpoint_complete = True`` is written last.

    The file is produced through :func:`atomic_write` (h5py writes into the
    temp file object), so an interrupted write never replaces an existing
    checkpoint.

    Raises
    ------
    ValueError
        For an invalid array name (empty, not str, containing ``/``), a
        non-numeric array, a reserved or unsupported attribute.
    """
    checked_arrays = {}
    for name, value in arrays.items():
        if not isinstance(name, str) or not name or "/" in name or name in (".", ".."):
            raise ValueError(f"checkpoint array name {name!r} must be a non-empty string without '/'")
        arr = np.asarray(value)
        if arr.dtype.kind not in "biufc":
            raise ValueError(f"checkpoint array {name!r} has non-numeric dtype {arr.dtype}")
        checked_arrays[name] = arr
    checked_attrs = {}
    json_names = []
    for name, value in attrs.items():
        if not isinstance(name, str) or not name:
            raise ValueError(f"checkpoint attr name {name!r} must be a non-empty string")
        if name in _RESERVED_ATTRS:
            raise ValueError(f"checkpoint attr name {name!r} is reserved by lesph")
        stored, is_json = _attr_for_hdf5(name, value)
        checked_attrs[name] = stored
        if is_json:
            json_names.append(name)

    with atomic_write(path) as f:
        # h5py writes through the Python file object, so the same fsync /
        # replace / cleanup path as every other writer applies.
        with h5py.File(f, "w") as h5:
            for name, arr in checked_arrays.items():
                h5.create_dataset(name, data=arr)
            for name, stored in checked_attrs.items():
                h5.attrs[name] = stored
            h5.attrs[_JSON_ATTRS] = json.dumps(json_names)
            # Last, so that a file that somehow lacks it (written by a buggy
            # or foreign tool) is recognisable as incomplete.
            h5.attrs[_COMPLETE_ATTR] = True


def _attr_from_hdf5(value: object) -> object:
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    if isinstance(value, bytes):
        return value.decode("utf-8")
    return value


def read_checkpoint(path: PathLike) -> tuple[dict[str, np.ndarray], dict[str, object]]:
    """Read a checkpoint written by :func:`write_checkpoint`.

    Returns ``(arrays, attrs)``: numpy arrays bitwise identical to those
    written, and attributes as Python ``int``/``float``/``str``/``bool``/``dict``
    (the ``lesph_*`` bookkeeping attributes are not included).

    Raises
    ------
    CheckpointError
        With a one-line message naming ``path`` and the reason: file missing,
        not an HDF5 file, truncated/unreadable, or missing the completion flag.
    """
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise CheckpointError(f"{path}: checkpoint file not found")
    try:
        is_hdf5 = h5py.is_hdf5(path)
    except OSError as exc:
        raise CheckpointError(f"{path}: cannot read checkpoint ({_one_line(exc)})") from None
    if not is_hdf5:
        raise CheckpointError(f"{path}: not an HDF5 file (no HDF5 signature)")
    try:
        with h5py.File(path, "r") as h5:
            raw_attrs = {k: h5.attrs[k] for k in h5.attrs.keys()}
            if not bool(raw_attrs.get(_COMPLETE_ATTR, False)):
                raise CheckpointError(
                    f"{path}: incomplete checkpoint (no {_COMPLETE_ATTR} flag)"
                )
            arrays = {}
            for name, obj in h5.items():
                if not isinstance(obj, h5py.Dataset):
                    raise CheckpointError(f"{path}: unexpected HDF5 group {name!r} in checkpoint")
                arrays[name] = np.asarray(obj[...])
    except CheckpointError:
        raise
    except Exception as exc:  # h5py raises OSError, KeyError, RuntimeError...
        raise CheckpointError(
            f"{path}: unreadable or truncated HDF5 file ({_one_line(exc)})"
        ) from None
    try:
        json_names = set(json.loads(_attr_from_hdf5(raw_attrs.get(_JSON_ATTRS, "[]"))))
        attrs = {}
        for name, value in raw_attrs.items():
            if name in _RESERVED_ATTRS:
                continue
            value = _attr_from_hdf5(value)
            attrs[name] = json.loads(value) if name in json_names else value
    except (TypeError, ValueError) as exc:
        raise CheckpointError(f"{path}: corrupt JSON attribute ({_one_line(exc)})") from None
    return arrays, attrs


# --------------------------------------------------------------------------
# CSV
# --------------------------------------------------------------------------


def _csv_cell(value: object, where: str) -> str:
    # bool before int (bool is an int subclass); written as 0/1 so the file
    # stays purely numeric.
    if isinstance(value, (bool, np.bool_)):
        return "1" if value else "0"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        # float.__repr__ on a plain float: shortest exact round-trip string
        # (repr(np.float64) would give "np.float64(...)" under numpy 2).
        return float.__repr__(float(value))
    if isinstance(value, str):
        # labels such as the binding time-step limit; must not parse as a number
        try:
            float(value)
        except ValueError:
            return value
        raise ValueError(f"{where}: string {value!r} would read back as a number")
    raise ValueError(f"{where}: {type(value).__name__} value {value!r} is not a number or label")


def write_csv(path: PathLike, columns: Sequence[str], rows: Sequence[Sequence[object]]) -> None:
    """Atomically write a numeric CSV table with a header line.

    Floats are written with ``repr`` (exact round trip, ``nan``/``inf``
    included), ints as ints, bools as 0/1.

    Raises
    ------
    ValueError
        For empty/duplicate/non-str column names, a row of the wrong length,
        or a non-numeric value (the message gives row and column).
    """
    cols = list(columns)
    if not cols:
        raise ValueError("write_csv needs at least one column")
    for c in cols:
        if not isinstance(c, str) or not c:
            raise ValueError(f"CSV column name {c!r} must be a non-empty string")
    if len(set(cols)) != len(cols):
        raise ValueError(f"duplicate CSV column names in {cols!r}")
    buf = _stdio.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(cols)
    for i, row in enumerate(rows):
        row = list(row)
        if len(row) != len(cols):
            raise ValueError(f"CSV row {i} has {len(row)} values, expected {len(cols)}")
        writer.writerow([_csv_cell(v, f"CSV row {i} column {cols[j]!r}") for j, v in enumerate(row)])
    atomic_write_text(path, buf.getvalue())


def _csv_value(cell: str) -> float | str:
    try:
        return float(cell)
    except ValueError:
        return cell


def read_csv(path: PathLike) -> tuple[list[str], list[list[float | str]]]:
    """Read a CSV written by :func:`write_csv`: ``(columns, rows of floats)``.

    Ints come back as floats (exact up to 2**53), non-numeric cells as strings.
    Blank lines are skipped.

    Raises
    ------
    ValueError
        Naming ``path`` if the header is missing, a row has the wrong number
        of cells.
    """
    path = os.fspath(path)
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        try:
            columns = next(reader)
        except StopIteration:
            raise ValueError(f"{path}: empty CSV file (no header line)") from None
        except csv.Error as exc:
            raise ValueError(f"{path}: malformed CSV ({exc})") from None
        rows = []
        try:
            for row in reader:
                if not row:
                    continue
                if len(row) != len(columns):
                    raise ValueError(
                        f"{path}: line {reader.line_num} has {len(row)} cells, expected {len(columns)}"
                    )
                rows.append([_csv_value(cell) for cell in row])
        except csv.Error as exc:
            raise ValueError(f"{path}: malformed CSV ({exc})") from None
    return columns, rows
