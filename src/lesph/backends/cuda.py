"""CUDA kernels from lesph bodies, with numba-cuda.

A body ``body(i, P, O)`` becomes the kernel

    def kernel(n, P, O):
        i = cuda.grid(1)          # one thread per particle (or grid node)
        if i < n:
            body(i, P, O)

with the body and everything it calls inlined at Numba IR level, so that the PTX has no
``call`` instruction: the physics functions, the vector algebra and the pair loop become one
straight kernel per pass.  The CUDA backend launches these kernels; :func:`ptx` compiles one for
a compute capability without a GPU (NVVM from the CUDA toolkit wheels; numba-cuda needs no
driver for it), which is what the test suite does on machines without a GPU.

numba-cuda is an optional dependency (``pip install -e '.[gpu]'`` or the test extras); this
module imports it only when a kernel is built.
"""

from __future__ import annotations

from functools import lru_cache

import numba as nb


def available() -> tuple[bool, str]:
    """(True, "") if numba-cuda and the NVVM library can compile PTX here, else (False, why)."""
    try:
        from numba import cuda  # noqa: F401
        from numba.cuda.cudadrv.nvvm import NVVM
        NVVM()
    except Exception as e:              # ImportError, or NvvmSupportError without the wheels
        return False, f"{type(e).__name__}: {' '.join(str(e).split())[:200]}"
    return True, ""


@lru_cache(maxsize=None)
def kernel_function(body):
    """The Python kernel function of a body (compiled by ``cuda.jit`` or ``compile_ptx``)."""
    from numba import cuda
    inlined = nb.njit(inline="always")(body.py_func)

    def kernel(n, P, O):
        i = cuda.grid(1)
        if i < n:
            inlined(i, P, O)

    kernel.__qualname__ = f"kernel[{body.stage}]"
    return kernel


def ptx(body, P_type, O_type, cc=(9, 0)) -> str:
    """PTX of the body's kernel for Numba argument types of its inputs and outputs."""
    from numba import cuda
    text, _ = cuda.compile_ptx(kernel_function(body), (nb.int64, P_type, O_type), cc=cc,
                               fastmath=body.fastmath)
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
