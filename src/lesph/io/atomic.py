"""Crash-safe file replacement: every writer of lesph goes through :func:`atomic_write`.

The bytes are written to a temporary file next to the target, flushed and fsync'ed, and only
then renamed over the final name with :func:`os.replace`.  A run that is killed (OOM killer,
wall-clock limit, Ctrl-C) in the middle of a write therefore never leaves a truncated file under
the final name, and whatever file was there before stays complete and readable.  Restart logic
relies on this: a checkpoint or ``.pvd`` that exists under its final name is whole.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from typing import BinaryIO

PathLike = str | os.PathLike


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
