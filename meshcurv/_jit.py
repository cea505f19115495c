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
"""

from __future__ import annotations

import numba

KERNEL_OPTIONS = {"cache": True, "error_model": "numpy", "nogil": True}


def kernel(fn):
    """Compile ``fn`` as a serial meshcurv kernel (``numba.njit`` with :data:`KERNEL_OPTIONS`)."""
    return numba.njit(**KERNEL_OPTIONS)(fn)


def parallel_kernel(fn):
    """Compile ``fn`` as a per-element parallel kernel (its outer loop uses ``numba.prange``)."""
    return numba.njit(parallel=True, **KERNEL_OPTIONS)(fn)


prange = numba.prange
