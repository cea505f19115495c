"""The one place that sets Numba compile options for every meshcurv kernel.

Every kernel in the package is decorated with :func:`kernel` (serial loops, or loops that
accumulate into shared arrays) or :func:`parallel_kernel` (per-vertex loops in which iteration
``v`` writes only ``out[v]``, so ``numba.prange`` is safe).

Options
-------
cache=True
    compiled machine code is stored next to the source, so a second process does not recompile.
error_model="numpy"
    division by zero gives inf/NaN instead of raising; this lets LLVM vectorise loops with
    divisions. Kernels guard their divisions explicitly where it matters.
fastmath
    deliberately *not* enabled: the degenerate-geometry guards rely on NaN/inf checks, which
    ``nnan``/``ninf`` would remove.

With ``NUMBA_DISABLE_JIT=1`` every kernel runs as plain Python (``prange`` becomes ``range``),
which is how the test-suite covers the loops and how a student can step through them.

Allocation
----------
Kernels allocate their large outputs with the ``empty_*`` functions below instead of
``np.empty``. They are ``np.empty`` run by NumPy itself (in a ``numba.objmode`` block), because
NumPy asks Linux for transparent huge pages for large arrays and Numba's runtime does not. On a
million-vertex mesh a kernel's first write into a fresh array then takes one page fault per 2 MB
instead of one per 4 kB: writing a fresh 384 MB array took 84 ms instead of 145 ms, and later
gathers from the array miss the TLB less (measured in ``bench/``). The block costs a few
microseconds per array and, like the rest of the kernel, is cached. These functions are the only
place that does this; everything else is plain ``np`` code.
"""

from __future__ import annotations

import numba
import numpy as np

KERNEL_OPTIONS = {"cache": True, "error_model": "numpy", "nogil": True}


def kernel(fn):
    """Compile ``fn`` as a serial meshcurv kernel (``numba.njit`` with :data:`KERNEL_OPTIONS`)."""
    return numba.njit(**KERNEL_OPTIONS)(fn)


def parallel_kernel(fn):
    """Compile ``fn`` as a per-element parallel kernel (its outer loop uses ``numba.prange``)."""
    return numba.njit(parallel=True, **KERNEL_OPTIONS)(fn)


prange = numba.prange


# --- NumPy-allocated outputs (see "Allocation" above) -------------------------------------------


def _allocator(fn):
    """Compile an ``empty_*`` function (cached; without ``nogil``: the block takes the GIL)."""
    return numba.njit(cache=True)(fn)


@_allocator
def empty_floats(n):
    """``np.empty(n)``: ``(n,)`` float64, allocated by NumPy."""
    with numba.objmode(out="float64[::1]"):
        out = np.empty(n)
    return out


@_allocator
def empty_vectors(n):
    """``np.empty((n, 3))``: ``(n, 3)`` float64, allocated by NumPy."""
    with numba.objmode(out="float64[:, ::1]"):
        out = np.empty((n, 3))
    return out


@_allocator
def empty_ints(n):
    """``np.empty(n, np.int64)``, allocated by NumPy."""
    with numba.objmode(out="int64[::1]"):
        out = np.empty(n, np.int64)
    return out


@_allocator
def empty_int32s(n):
    """``np.empty(n, np.int32)``, allocated by NumPy."""
    with numba.objmode(out="int32[::1]"):
        out = np.empty(n, np.int32)
    return out


@_allocator
def empty_int8s(n):
    """``np.empty(n, np.int8)``, allocated by NumPy."""
    with numba.objmode(out="int8[::1]"):
        out = np.empty(n, np.int8)
    return out


@_allocator
def empty_bools(n):
    """``np.empty(n, np.bool_)``, allocated by NumPy."""
    with numba.objmode(out="boolean[::1]"):
        out = np.empty(n, np.bool_)
    return out
