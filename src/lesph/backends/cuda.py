"""CUDA backend (numba-cuda): the particle arrays live on one NVIDIA GPU for the whole run.

A body ``body(i, P, O)`` becomes the kernel

    def kernel(n, P, O):
        i = cuda.grid(1)                  # one thread per particle (or grid node) ...
        while i < n:                      # ... in a grid-stride loop
            body(i, P, O)
            i += cuda.gridsize(1)

with the body and everything it calls inlined at Numba IR level, so that the PTX has no
``call`` instruction: the physics functions, the vector algebra and the pair loop become one
straight kernel per pass, from the same source as the CPU's launchers.  :func:`ptx` compiles a
kernel for a compute capability without a GPU (NVVM from the CUDA toolkit wheels), which the
test suite does on machines without one.

Floating point.  Kernels are compiled without Numba's fast-math flags (which would include
no-NaN/no-Inf and drop the health check's ``isfinite``); NVVM contracts a*b + c into fused
multiply-adds by default, and the CPU launchers reassociate their sums (``cpu.FASTMATH``), so
one right-hand side differs between the backends by round-off (docs/numerics.md, "CPU and GPU").
On one GPU every result is bitwise reproducible: bodies are gathers (no floating-point atomics),
reductions combine in a fixed tree (:mod:`lesph.backends.cuda_kernels`), and the cell sort
orders every cell by particle index, as the CPU's does.

The simulator.  With ``NUMBA_ENABLE_CUDASIM=1`` numba-cuda runs kernels as Python, one OS
thread per CUDA thread; the backend then launches a few threads per kernel (the grid-stride
loop covers all i) and each runs the body compiled by Numba for the CPU without fast-math, on
the simulator's arrays.  The simulator thus checks everything the backend does on the host and
in its own kernels (reductions, sort, permutations, data staying on the device), the bodies'
results without fast-math, and the launch protocol; what it cannot check is NVVM's code, which
the PTX test and ``benchmarks/gpu/run.sh`` on a real GPU do.

numba-cuda is an optional dependency (``pip install -e '.[gpu]'``); this module imports it only
when a kernel or a backend is made.
"""

from __future__ import annotations

import math
import sys
from functools import lru_cache

import numba as nb
import numpy as np

from .base import Backend, BackendUnavailable

cuda = None         # numba.cuda, imported on first use (a module global: the simulator swaps it)

# Numba fast-math for the kernels: off (see the module docstring)
FASTMATH = False


def _cuda():
    global cuda
    if cuda is None:
        from numba import cuda as c
        cuda = c
    return cuda


def simulator() -> bool:
    """True when numba-cuda runs in its simulator (NUMBA_ENABLE_CUDASIM=1)."""
    return bool(nb.config.ENABLE_CUDASIM) if hasattr(nb.config, "ENABLE_CUDASIM") else False


def available() -> tuple[bool, str]:
    """(True, "") if numba-cuda and the NVVM library can compile PTX here, else (False, why)."""
    try:
        _cuda()
        from numba.cuda.cudadrv.nvvm import NVVM
        NVVM()
    except Exception as e:              # ImportError, or NvvmSupportError without the wheels
        return False, f"{type(e).__name__}: {' '.join(str(e).split())[:200]}"
    return True, ""


def require() -> str:
    """The GPU a CUDA backend would run on (one line); raises :class:`BackendUnavailable`,
    whose message says why, where it cannot run here."""
    ok, why = device_status()
    if not ok:
        raise BackendUnavailable(f"numerics.backend = 'cuda' cannot run here: {why}")
    return why


def device_status() -> tuple[bool, str]:
    """(True, description) if a GPU can run kernels here (or the simulator is on), else
    (False, why not)."""
    try:
        c = _cuda()
    except Exception as e:
        return False, (f"numba-cuda is not installed ({type(e).__name__}); "
                       "install it with pip install -e '.[gpu]'")
    if simulator():
        return True, "numba-cuda simulator (NUMBA_ENABLE_CUDASIM=1)"
    try:
        if not c.is_available():
            return False, "no usable NVIDIA GPU or CUDA driver was found"
        dev = c.get_current_device()
        name = dev.name.decode() if isinstance(dev.name, bytes) else str(dev.name)
        return True, f"{name} (compute capability {dev.compute_capability[0]}." \
                     f"{dev.compute_capability[1]})"
    except Exception as e:
        return False, f"the CUDA driver failed: {' '.join(str(e).split())[:200]}"


@lru_cache(maxsize=None)
def kernel_function(body):
    """The Python kernel function of a body (compiled by ``cuda.jit`` or ``compile_ptx``).

    In the simulator the kernel calls the body compiled for the CPU (no fast-math, as the
    kernels), through a disk-cached wrapper as the CPU launchers are."""
    _cuda()
    f = _simulated_body(body) if simulator() else nb.njit(inline="always")(body.py_func)

    def kernel(n, P, O):
        i = cuda.grid(1)
        stride = cuda.gridsize(1)
        while i < n:
            f(i, P, O)
            i += stride

    kernel.__qualname__ = f"kernel[{body.stage}]"
    return kernel


def _simulated_body(body):
    from .cpu import _KeyedCache
    f = nb.njit(fastmath=FASTMATH)(body.py_func)

    def item(i, P, O):
        f(i, P, O)

    d = nb.njit(item)
    d._cache = _KeyedCache(item, body.key + "|cudasim")
    return d


@lru_cache(maxsize=None)
def kernel(body):
    """The compiled (lazily, per argument types) kernel of a body, cached on disk."""
    d = _cuda().jit(kernel_function(body), fastmath=FASTMATH)
    if not simulator():
        cache = _keyed_cache_class()
        if cache is not None:
            d._cache = cache(d.py_func, body.key)
    return d


@lru_cache(maxsize=None)
def _keyed_cache_class():
    """numba-cuda's kernel cache with an explicit key, as the CPU launchers' (the kernel is a
    closure over the body, which numba-cuda would key by pickling it with a per-process id, so
    it would never hit).  A cache that fails to load or save is a miss, never an error.  None
    where this numba-cuda has no such cache."""
    try:
        import hashlib

        import numba_cuda
        from numba.cuda.core.caching import IndexDataCacheFile
        from numba.cuda.dispatcher import CUDACache

        from .cpu import SOURCE_HASH
    except Exception:
        return None

    class KeyedCudaCache(CUDACache):
        def __init__(self, py_func, key):
            super().__init__(py_func)
            self._digest = hashlib.sha256(key.encode()).hexdigest()
            base = f"{self._impl.filename_base}-{self._digest[:20]}"
            self._cache_file = IndexDataCacheFile(
                cache_path=self._cache_path, filename_base=base,
                source_stamp=self._impl.locator.get_source_stamp())
            self._launch_config_marker_path = f"{self._cache_path}/{base}.lcs"

        def _index_key(self, sig, codegen):
            key = (sig, codegen.magic_tuple(), numba_cuda.__version__,
                   (self._digest, SOURCE_HASH))
            if self._launch_config_key is not None:
                key += (("launch_config", self._launch_config_key),)
            return key

        def load_overload(self, sig, target_context):
            try:
                return super().load_overload(sig, target_context)
            except Exception:
                return None

        def save_overload(self, sig, data):
            try:
                super().save_overload(sig, data)
            except Exception:
                pass

    return KeyedCudaCache


def ptx(body, P_type, O_type, cc=(9, 0)) -> str:
    """PTX of the body's kernel for Numba argument types of its inputs and outputs."""
    text, _ = _cuda().compile_ptx(kernel_function(body), (nb.int64, P_type, O_type), cc=cc,
                                  fastmath=FASTMATH)
    return text


def calls(ptx_text: str) -> list[str]:
    """The ``call`` instructions of a PTX text, each with its operands (PTX may continue an
    instruction on the following lines, up to the ';'); an empty list: everything was
    inlined."""
    code = [ln.split("//", 1)[0].strip() for ln in ptx_text.splitlines()]
    out = []
    for k, ln in enumerate(code):
        if ln.startswith("call"):
            ins = ln
            while not ins.endswith(";") and k + 1 < len(code):
                k += 1
                ins += " " + code[k]
            out.append(ins)
    return out


def _serialise_simulator_shared_arrays() -> None:
    """Make the simulator's ``cuda.shared.array`` thread-safe.

    numba-cuda's simulator keys a block's shared arrays by the calling source line and creates
    one on the first call, without a lock: two threads that both find none each make their
    own, and the block's tree reduction then combines partials a thread never sees (seen here
    as a wrong max of rho in one run of the simulator checks).  The allocation is done here
    under a lock, with the simulator's own keying, for the static arrays lesph's kernels use."""
    import threading
    import traceback

    from numba.core import types
    from numba.np import numpy_support
    from numba.cuda.simulator import kernelapi
    cls = kernelapi.FakeCUDAShared
    if getattr(cls, "_lesph_serialised", False):
        return
    original, lock = cls.array, threading.Lock()

    def array(self, shape, dtype, alignment=None):
        if shape == 0 or alignment is not None:
            return original(self, shape, dtype, alignment)
        if isinstance(dtype, types.Type):
            dtype = numpy_support.as_dtype(dtype)
        caller = tuple(traceback.extract_stack(sys._getframe())[-2][0:2])
        with lock:
            res = self._allocations.get(caller)
            if res is None:
                res = self._allocations[caller] = np.empty(shape, dtype)
        return res

    cls.array = array
    cls._lesph_serialised = True


class CudaBackend(Backend):
    """Device arrays of numba-cuda; bodies as kernels, one thread per item.

    ``threads_per_block``: CUDA block size of the body kernels (128: every pass's registers
    fit at full block residency on sm_90).  Reductions use blocks of ``reduce_threads``
    threads with ``reduce_items`` elements per thread.
    """

    name = "cuda"

    def __init__(self, threads: int | None = 0):
        super().__init__()
        self.device = require()
        self.sim = simulator()
        c = _cuda()
        from . import cuda_kernels as ck
        self.k = ck
        self._c = c
        if self.sim:
            # a few simulated threads per launch: the simulator starts an OS thread per thread,
            # and its block manager polls them for syncthreads, so that a short thread switch
            # interval decides its speed (10x at 1e-4 s: a setting of the simulator only)
            self.threads_per_block, self.max_blocks = 4, 2
            self.reduce_threads, self.reduce_items = 4, 256
            sys.setswitchinterval(min(sys.getswitchinterval(), 1e-4))
            _serialise_simulator_shared_arrays()
        else:
            self.threads_per_block, self.max_blocks = 128, 1 << 20
            self.reduce_threads, self.reduce_items = 256, 16
        self.scan_threads = 4 if self.sim else 1024
        self._const: dict = {}
        self._works: dict = {}
        self._events: list = []
        self._stage_seconds: dict[str, float] = {}
        self.timing = False

    # ------------------------------------------------------------------ timing
    @property
    def stage_seconds(self) -> dict[str, float]:
        """GPU seconds per stage (from CUDA events; recorded only while ``timing`` is on)."""
        self._fold_events()
        return self._stage_seconds

    @stage_seconds.setter
    def stage_seconds(self, value):
        self._stage_seconds = value

    def _fold_events(self):
        if self._events:
            self._events[-1][2].synchronize()
            for stage, e0, e1 in self._events:
                self._stage_seconds[stage] = (self._stage_seconds.get(stage, 0.0)
                                              + 1e-3 * e0.elapsed_time(e1))
            self._events.clear()

    def synchronize(self) -> None:
        """Wait until every launched kernel has finished (for wall-clock timings)."""
        self._c.synchronize()

    # ------------------------------------------------------------------ arrays
    def empty(self, shape, dtype=np.float64):
        return self._c.device_array(shape, dtype=dtype)

    def zeros(self, shape, dtype=np.float64):
        a = self.empty(shape, dtype)
        if a.size:
            self._fill(a, 0)
        return a

    def _fill(self, a, value):
        flat = a.reshape(a.size)
        self.k.fill_kernel[self._grid(a.size), self.threads_per_block](flat, a.size, value, 0)

    def copy(self, a):
        b = self._c.device_array(a.shape, dtype=a.dtype)
        if a.size:
            b.copy_to_device(a)
        return b

    def copyto(self, dst, src) -> None:
        if dst.size:
            dst.copy_to_device(src)

    def arange(self, n: int):
        a = self.empty(n, np.int64)
        if n:
            self.k.fill_kernel[self._grid(n), self.threads_per_block](a, n, 0, 1)
        return a

    def permute(self, a, order):
        shape = tuple(a.shape)          # (the simulator's shape takes no negative index)
        n = shape[-1]
        out = self.empty(shape, a.dtype)
        if a.size:
            rows = a.size // n
            self.k.permute_kernel[self._grid(n), self.threads_per_block](
                a.reshape(rows, n), order, rows, n, out.reshape(rows, n))
        return out

    def to_device(self, a):
        return self._c.to_device(np.ascontiguousarray(a))

    def to_host(self, a) -> np.ndarray:
        return a.copy_to_host() if hasattr(a, "copy_to_host") else np.asarray(a)

    def constant(self, a):
        """A small host array (box edges, periodic flags, cell counts) on the device, copied
        once per distinct value."""
        a = np.ascontiguousarray(a)
        key = (a.dtype.str, a.shape, a.tobytes())
        d = self._const.get(key)
        if d is None:
            d = self._const[key] = self._c.to_device(a)
        return d

    # ------------------------------------------------------------------ kernels
    def _grid(self, n: int) -> int:
        return max(1, min(self.max_blocks, -(-n // self.threads_per_block)))

    def _device_args(self, where, T):
        """T with every device array as the simulator's host view (simulator only: there the
        bodies run compiled for the CPU); a host NumPy array is an error in either mode, since
        numba-cuda would copy it to the device and back at every launch."""
        vals = []
        for f, v in zip(T._fields, T):
            if isinstance(v, np.ndarray):
                raise TypeError(f"{where}: {type(T).__name__}.{f} is a host array; the CUDA "
                                "backend launches on device arrays only")
            vals.append(v._ary if self.sim and hasattr(v, "_ary") else v)
        return type(T)(*vals)

    def launch(self, body, n, P, O) -> None:
        if n == 0:
            return
        P, O = self._device_args(body.stage, P), self._device_args(body.stage, O)
        k = kernel(body)[self._grid(n), self.threads_per_block]
        if self.timing:
            e0, e1 = self._c.event(), self._c.event()
            e0.record()
            k(n, P, O)
            e1.record()
            self._events.append((body.stage, e0, e1))
            if len(self._events) > 4096:
                self._fold_events()
        else:
            k(n, P, O)

    # ------------------------------------------------------------------ reductions
    def _reduce(self, a, m: int, L: int, sq: int, sj: int, op: str):
        """(m,) host array: op over j < L of a[q*sq + j*sj] for each q (a flat)."""
        integer = np.issubdtype(a.dtype, np.integer)
        T, ITEMS = self.reduce_threads, self.reduce_items
        kern = self.k.reduce_kernel(op, integer, T, ITEMS)
        acc = np.int64 if integer else np.float64
        if L == 0:
            return np.full(m, self.k.identity(op, integer), dtype=acc)
        CH = T * ITEMS
        while True:
            nblocks = -(-L // CH)
            out = self.empty(m * nblocks, acc)
            kern[(nblocks, m), T](a, L, sq, sj, nblocks, out)
            if nblocks == 1:
                return out.copy_to_host()
            a, L, sq, sj = out, nblocks, nblocks, 1

    def sum(self, a, axis=None):
        flat = a.reshape(a.size)
        if axis is None or a.ndim == 1:
            return float(self._reduce(flat, 1, a.size, 0, 1, "sum")[0])
        rows, cols = a.shape
        if axis == 1:
            return self._reduce(flat, rows, cols, cols, 1, "sum")
        return self._reduce(flat, cols, rows, 1, cols, "sum")

    def max(self, a) -> float:
        return self._extreme(a, "max", -math.inf)

    def min(self, a) -> float:
        return self._extreme(a, "min", math.inf)

    def _extreme(self, a, op: str, empty: float):
        """max or min over all elements (int for an integer array; ``empty`` for no element)."""
        if a.size == 0:
            return empty
        r = self._reduce(a.reshape(a.size), 1, a.size, 0, 1, op)[0]
        return int(r) if np.issubdtype(a.dtype, np.integer) else float(r)

    def max_norm(self, v) -> float:
        dim, n = v.shape
        if n == 0:
            return 0.0
        w = self._work("norm", n, np.float64)
        self.k.norm_kernel(dim)[self._grid(n), self.threads_per_block](v, n, w)
        return self.max(w)

    def _work(self, name: str, n: int, dtype):
        """A work array of the backend's own kernels, kept between calls."""
        a = self._works.get(name)
        if a is None or a.shape[0] != n or a.dtype != dtype:
            a = self._works[name] = self.empty(n, dtype)
        return a

    # ------------------------------------------------------------------ cells
    def sort_cells(self, x, lo, inv_cs, nc, key=None):
        dim, n = x.shape
        nc_h = np.asarray(nc, dtype=np.int64)
        ncell = int(np.prod(nc_h))
        tpb, grid = self.threads_per_block, self._grid(n)
        coords = self.empty((dim, n), np.int64)
        cell = self._work("cell", n, np.int64)
        count = self._work("count", ncell, np.int64)
        start = self.empty(ncell + 1, np.int64)
        order = self.empty(n, np.int64)
        self._fill(count, 0)
        if n:
            self.k.cell_kernel(dim)[grid, tpb](x, self.constant(lo), self.constant(inv_cs),
                                               self.constant(nc_h), n, coords, cell, count)
        self.k.scan_kernel(self.scan_threads)[1, self.scan_threads](count, ncell, start)
        if n:
            fill = self._work("fill", ncell, np.int64)
            fill.copy_to_device(start[:ncell])
            self.k.scatter_kernel[grid, tpb](cell, n, fill, order)
            if key is None:
                key = self.arange(n)
            self.k.sort_cells_kernel[self._grid(ncell), tpb](start, ncell, key, order)
        return order, start, coords

    def describe(self) -> str:
        return f"cuda, {self.device}"

