"""lesph.io.atomic: atomic replacement, also when the writer is killed mid-write."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from lesph import io as lio
from helpers import sha256, temp_files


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
    assert temp_files(tmp_path) == []


class Boom(RuntimeError):
    pass


# Ctrl-C is a BaseException, not an Exception: it must clean up as well.
@pytest.mark.parametrize("error", [Boom, KeyboardInterrupt])
def test_atomic_write_error_keeps_old_file_and_removes_temp(tmp_path, error):
    target = tmp_path / "out.bin"
    target.write_bytes(b"old")
    with pytest.raises(error):
        with lio.atomic_write(target) as f:
            f.write(b"half written")
            raise error
    assert target.read_bytes() == b"old"
    assert temp_files(tmp_path) == []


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
    assert temp_files(tmp_path) == []


# --------------------------------------------------------------------------
# Checkpoints
# --------------------------------------------------------------------------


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
    proc = subprocess.run(
        [sys.executable, "-c", _CHILD_SRC, kind, target, str(tmp_path)],
        capture_output=True, text=True, timeout=120,
    )
    # 86 is the child's os._exit code: the kill really happened mid-write
    # (an ordinary exception would exit with 1, a missed hook with 0).
    assert proc.returncode == 86, proc.stdout + proc.stderr
    hashes = dict(line.split() for line in proc.stdout.splitlines())
    assert "NOT KILLED" not in proc.stdout

    ext = "vtp" if kind == "vtp" else "h5"
    # The killed write did begin: its partial temp file is still there...
    stale = temp_files(tmp_path)
    stem = "first" if target == "overwrite" else "second"
    assert len(stale) == 1 and stale[0].startswith(f".{stem}.{ext}.tmp-"), stale
    assert (tmp_path / stale[0]).stat().st_size > 0
    # ...but nothing was created under the second final name.
    assert not (tmp_path / "second.vtp").exists()
    assert not (tmp_path / "second.h5").exists()

    # The first files are byte-identical to what was written, and readable.
    assert sha256(tmp_path / "first.vtp") == hashes["first.vtp"]
    assert sha256(tmp_path / "first.h5") == hashes["first.h5"]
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
