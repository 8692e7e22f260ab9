"""HDF5 restart checkpoints: arrays bitwise, attributes typed, a SHA-256 checksum of both that
:func:`read_checkpoint` verifies, and a completion flag written last."""

from __future__ import annotations

import hashlib
import json
import os
import warnings
from collections.abc import Mapping

import h5py
import numpy as np

from . import atomic
from .atomic import PathLike


_COMPLETE_ATTR = "lesph_checkpoint_complete"
_JSON_ATTRS = "lesph_json_attrs"
_CHECKSUM_ATTR = "lesph_sha256"
_RESERVED_ATTRS = frozenset({_COMPLETE_ATTR, _JSON_ATTRS, _CHECKSUM_ATTR})


def checksum(arrays: Mapping[str, np.ndarray], attrs: Mapping[str, object]) -> str:
    """SHA-256 of a checkpoint's content: every array (name, dtype, shape, bytes, by name) and
    the attributes as canonical JSON.  Computed from the values, not the file, so it detects a
    changed bit in any dataset or attribute whatever HDF5 does with the layout."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}\0{a.dtype.str}\0{a.shape}\0".encode())
        h.update(a.tobytes())
    h.update(json.dumps(dict(attrs), sort_keys=True, allow_nan=True).encode())
    return h.hexdigest()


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

    # the attributes as read_checkpoint returns them, which the checksum covers
    canonical = {name: attrs[name] if name in json_names else _attr_from_hdf5(stored)
                 for name, stored in checked_attrs.items()}
    with atomic.atomic_write(path) as f:
        # h5py writes through the Python file object, so the same fsync /
        # replace / cleanup path as every other writer applies.
        with h5py.File(f, "w") as h5:
            for name, arr in checked_arrays.items():
                h5.create_dataset(name, data=arr)
            for name, stored in checked_attrs.items():
                h5.attrs[name] = stored
            h5.attrs[_JSON_ATTRS] = json.dumps(json_names)
            h5.attrs[_CHECKSUM_ATTR] = checksum(checked_arrays, canonical)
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
    stored = _attr_from_hdf5(raw_attrs.get(_CHECKSUM_ATTR, ""))
    if not stored:
        # written before lesph stored checksums: still the format it reads, used unverified
        warnings.warn(f"{path} has no checksum (written by an earlier lesph); it is used "
                      f"unverified", stacklevel=2)
    elif stored != checksum(arrays, attrs):
        raise CheckpointError(f"{path}: checksum mismatch: the file was changed or damaged "
                              f"after it was written")
    return arrays, attrs


# --------------------------------------------------------------------------
