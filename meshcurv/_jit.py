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
    ``nnan``/``ninf`` would remove. One exception, :func:`reduction_kernel`: the moment sums of
    the height fits get LLVM's ``reassoc`` and ``contract`` flags only (no ``nnan``/``ninf``,
    so NaN and inf propagate and compare as without them). Reordering a running sum over the
    samples lets LLVM add several samples at once in vector registers: the 60 degree-4 moments
    of 36 samples took 278 ns instead of 458 ns, and differ from the in-order sums by a few
    units in the last place (measured 5e-15 relative).

Cache directory
---------------
Numba stores compiled kernels next to the source (``meshcurv/__pycache__``), or in the user's
cache directory when that is not writable. On a read-only install with an unwritable home (a
service account, a container) neither works and Numba refuses ``cache=True``; meshcurv then
caches in a private directory under the system temporary directory (``meshcurv-numba-<uid>``)
and says so in one line on stderr, or, if even that fails, compiles without a cache. Set
``NUMBA_CACHE_DIR`` to choose the directory yourself.

Threads
-------
Per-vertex kernels run on Numba's threads (``NUMBA_NUM_THREADS``, default: every core; change it
at run time with ``numba.set_num_threads``). Three rules keep threads from ever making a call
slower than one thread, or crashing it:

* a call on a mesh with fewer than :data:`SERIAL_BELOW` vertices runs the serial compilation
  of every kernel (:func:`threads_for`): below that, waking and joining threads costs more than
  it saves, and a process that only sees small meshes never compiles parallel code;
* ``OMP_WAIT_POLICY`` defaults to ``PASSIVE`` (set at import unless already set), so OpenMP
  worker threads sleep instead of spinning between kernels: on a machine where other processes
  keep the cores busy, a spinning worker that the scheduler has descheduled stalls every parallel
  kernel at its barrier (measured: 0.16 s instead of 0.75 ms for a 256-vertex call);
* under the ``workqueue`` threading layer (Numba's fallback when neither OpenMP nor TBB is
  available, or ``NUMBA_THREADING_LAYER=workqueue``), which aborts the process when two Python
  threads launch parallel kernels at once, parallel kernels are called under one lock, so
  concurrent calls wait for each other instead.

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
microseconds per array, but Numba compiles an object-mode block when it first runs in a process
(not cached: a quarter of a second for each of the six functions on a busy machine), so arrays
of fewer than :data:`LARGE_ARRAY` elements, for which huge pages do not matter, are plain
``np.empty``: a process that only sees small meshes never compiles the blocks. These functions
are the only place that does this; everything else is plain ``np`` code.
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import os
import sys
import tempfile
import threading
import types

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")  # before Numba loads OpenMP (see "Threads")

import numba  # noqa: E402
import numpy as np  # noqa: E402

KERNEL_OPTIONS = {"cache": True, "error_model": "numpy", "nogil": True}

#: :data:`KERNEL_OPTIONS` plus the fast-math flags that only reorder sums (see "Options" above).
REDUCTION_OPTIONS = {**KERNEL_OPTIONS, "fastmath": {"reassoc", "contract"}}

#: Meshes with fewer vertices than this are computed on one thread (see "Threads" above).
SERIAL_BELOW = 20_000

_JIT_DISABLED = bool(numba.config.DISABLE_JIT)


# --- the cache directory (see "Cache directory" above) ------------------------------------------

_cache_state = {"fallback_dir": None, "tried": False, "noted": set()}


def _note(outcome: str) -> None:
    """Say once per process, in one line on stderr, where compiled kernels go instead."""
    if outcome in _cache_state["noted"]:
        return
    _cache_state["noted"].add(outcome)
    sys.stderr.write(
        f"meshcurv: note: no writable Numba cache directory (read-only install?); {outcome} "
        "(set NUMBA_CACHE_DIR to choose a cache directory)\n"
    )


def _private_temp_dir() -> str | None:
    """A directory under the system temporary directory that only this user can write, or None."""
    try:
        uid = os.getuid()
    except AttributeError:  # not POSIX
        uid = None
    base = tempfile.gettempdir()
    if uid is not None:
        path = os.path.join(base, f"meshcurv-numba-{uid}")
        try:
            os.makedirs(path, mode=0o700, exist_ok=True)
            st = os.stat(path)
            if st.st_uid == uid and not st.st_mode & 0o022:
                return path
        except OSError:
            pass
    try:  # somebody else's (or an unsafe) directory of that name: a fresh one
        return tempfile.mkdtemp(prefix="meshcurv-numba-")
    except OSError:
        return None


def _njit(fn, **options):
    """``numba.njit(**options)(fn)``; if Numba finds no writable cache directory, fall back.

    The fallback is a private temporary directory (``numba.config.CACHE_DIR`` is set only while
    ``fn`` is decorated, so other Numba users in the process are not redirected), and failing
    that, no cache. Either is announced once, in one line on stderr.
    """
    try:
        return numba.njit(**options)(fn)
    except RuntimeError as exc:
        if "cache" not in str(exc) or not options.get("cache"):
            raise
    state = _cache_state
    if not state["tried"]:
        state["tried"] = True
        state["fallback_dir"] = _private_temp_dir()
    if state["fallback_dir"] is not None:
        previous = numba.config.CACHE_DIR
        numba.config.CACHE_DIR = state["fallback_dir"]
        try:
            compiled = numba.njit(**options)(fn)
        except RuntimeError:
            pass
        else:
            _note(f"caching compiled kernels in {state['fallback_dir']}")
            return compiled
        finally:
            numba.config.CACHE_DIR = previous
    _note("compiling without a cache")
    return numba.njit(**{**options, "cache": False})(fn)


# --- the threading layer and the thread count (see "Threads" above) -----------------------------


def _layer_importable(name: str) -> bool:
    module = {"tbb": "tbbpool", "omp": "omppool", "workqueue": "workqueue"}[name]
    try:
        importlib.import_module(f"numba.np.ufunc.{module}")
    except ImportError:
        return False
    return True


def _will_use_workqueue() -> bool:
    """Whether Numba will pick the ``workqueue`` layer (its own choice, predicted before it)."""
    layer = str(numba.config.THREADING_LAYER).lower()
    if layer == "workqueue":
        return True
    if layer == "default":
        candidates = list(numba.config.THREADING_LAYER_PRIORITY)
    elif layer == "forksafe":
        candidates = ["tbb", "workqueue"] if sys.platform.startswith("linux") else ["tbb", "omp"]
    else:  # tbb, omp, safe, threadsafe: never workqueue
        return False
    for name in candidates:
        if name == "workqueue":
            return True
        if _layer_importable(name):
            return False
    return False


#: Held around every parallel kernel call when the layer is ``workqueue`` (not thread-safe).
PARALLEL_LOCK = threading.RLock()
SERIALISE_PARALLEL = not _JIT_DISABLED and _will_use_workqueue()

_calling_thread = threading.local()  # .serial: run the serial compilation of parallel kernels


@contextlib.contextmanager
def threads_for(n_vertices: int):
    """Run the block's parallel kernels serially when the mesh has < :data:`SERIAL_BELOW` vertices.

    Serially means the kernel's serial compilation (``prange`` as ``range``), so a small call
    neither wakes the thread pool nor, in a fresh process, compiles the parallel code. The
    setting belongs to the calling thread only.
    """
    if _JIT_DISABLED or n_vertices >= SERIAL_BELOW:
        yield
    else:  # pragma: no cover - compiled kernels only (plain Python has no second compilation)
        previous = getattr(_calling_thread, "serial", False)
        _calling_thread.serial = True
        try:
            yield
        finally:
            _calling_thread.serial = previous


@contextlib.contextmanager
def limit_threads(n: int | None):
    """Run the block on at most ``n`` of Numba's threads (the calling thread only).

    ``None`` leaves the count as it is. For work that is already spread over processes, such
    as one file or one chunk per Dask worker: the count is set here, in the task, because a
    worker process has imported Numba, and read ``NUMBA_NUM_THREADS``, before Dask applies a
    worker's ``env=``.
    """
    if n is None or _JIT_DISABLED:
        yield
        return
    previous = numba.get_num_threads()
    numba.set_num_threads(max(1, min(int(n), numba.config.NUMBA_NUM_THREADS)))
    try:
        yield
    finally:
        numba.set_num_threads(previous)


def threads_per_task(threads, on_client: bool) -> int | None:
    """The ``threads=`` of a batch or chunked run, checked: what :func:`limit_threads` gets.

    ``None`` means 1 on a Dask client (its workers already share out the cores, one task per
    worker thread) and Numba's own count otherwise; anything but a positive integer is a
    ValueError naming ``threads``.
    """
    if threads is None:
        return 1 if on_client else None
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ValueError(
            f"threads must be a positive integer (Numba threads per task); got {threads!r}"
        )
    return threads


class ParallelKernel:  # pragma: no cover - made only with compiled kernels (parallel_kernel)
    """A per-element kernel compiled twice: with ``parallel=True`` and serially, each on demand.

    Calls run the serial compilation inside :func:`threads_for` for a small mesh, the parallel
    one otherwise (under :data:`PARALLEL_LOCK` with the ``workqueue`` layer). Each is compiled
    on its first use and cached under its own name (``<kernel>`` and ``<kernel>_serial``), so a
    process that only sees small meshes never compiles parallel code. Parallel kernels are
    called from Python only, never from another kernel.
    """

    def __init__(self, fn):
        functools.update_wrapper(self, fn)
        self.py_func = fn
        self._parallel = None
        self._serial = None

    @property
    def parallel(self):
        """The ``parallel=True`` compilation (a Numba dispatcher, made on first use)."""
        if self._parallel is None:
            self._parallel = _njit(self.py_func, parallel=True, **KERNEL_OPTIONS)
        return self._parallel

    @property
    def serial(self):
        """The serial compilation, cached as ``<kernel>_serial`` (made on first use)."""
        if self._serial is None:
            fn = self.py_func
            twin = types.FunctionType(
                fn.__code__, fn.__globals__, fn.__name__ + "_serial", fn.__defaults__,
                fn.__closure__,
            )  # fmt: skip
            twin.__qualname__ = fn.__qualname__ + "_serial"
            twin.__module__ = fn.__module__
            self._serial = _njit(twin, **KERNEL_OPTIONS)
        return self._serial

    @property
    def signatures(self) -> list:
        """Signatures compiled so far, parallel then serial."""
        return list(self.parallel.signatures) + list(self.serial.signatures)

    def __call__(self, *args):
        if getattr(_calling_thread, "serial", False):
            return (self._serial or self.serial)(*args)
        if SERIALISE_PARALLEL:
            with PARALLEL_LOCK:
                return self.parallel(*args)
        return (self._parallel or self.parallel)(*args)


# --- the two decorators -------------------------------------------------------------------------


def kernel(fn):
    """Compile ``fn`` as a serial meshcurv kernel (``numba.njit`` with :data:`KERNEL_OPTIONS`)."""
    return _njit(fn, **KERNEL_OPTIONS)


def reduction_kernel(fn):
    """Compile ``fn`` as a serial kernel whose sums may be reordered (:data:`REDUCTION_OPTIONS`).

    For loops that only accumulate sums of products (no NaN tests, no early exits).
    """
    return _njit(fn, **REDUCTION_OPTIONS)


def parallel_kernel(fn):
    """Compile ``fn`` as a per-element parallel kernel (its outer loop uses ``numba.prange``).

    Returns a :class:`ParallelKernel` (the function itself with ``NUMBA_DISABLE_JIT=1``).
    """
    if _JIT_DISABLED:
        return fn
    return ParallelKernel(fn)  # pragma: no cover - compiled kernels only


prange = numba.prange


# --- NumPy-allocated outputs (see "Allocation" above) -------------------------------------------


#: Arrays with at least this many elements (rows for ``empty_vectors``) are allocated by NumPy.
LARGE_ARRAY = 1 << 18


def _allocator(fn):
    """Compile an ``empty_*`` function (cached; without ``nogil``: the block takes the GIL)."""
    return _njit(fn, cache=True)


@_allocator
def empty_floats(n):
    """``np.empty(n)``: ``(n,)`` float64, allocated by NumPy."""
    if n < LARGE_ARRAY:
        return np.empty(n, np.float64)
    with numba.objmode(out="float64[::1]"):
        out = np.empty(n)
    return out


@_allocator
def empty_vectors(n):
    """``np.empty((n, 3))``: ``(n, 3)`` float64, allocated by NumPy."""
    if n < LARGE_ARRAY:
        return np.empty((n, 3), np.float64)
    with numba.objmode(out="float64[:, ::1]"):
        out = np.empty((n, 3))
    return out


@_allocator
def empty_ints(n):
    """``np.empty(n, np.int64)``, allocated by NumPy."""
    if n < LARGE_ARRAY:
        return np.empty(n, np.int64)
    with numba.objmode(out="int64[::1]"):
        out = np.empty(n, np.int64)
    return out


@_allocator
def empty_int32s(n):
    """``np.empty(n, np.int32)``, allocated by NumPy."""
    if n < LARGE_ARRAY:
        return np.empty(n, np.int32)
    with numba.objmode(out="int32[::1]"):
        out = np.empty(n, np.int32)
    return out


@_allocator
def empty_int8s(n):
    """``np.empty(n, np.int8)``, allocated by NumPy."""
    if n < LARGE_ARRAY:
        return np.empty(n, np.int8)
    with numba.objmode(out="int8[::1]"):
        out = np.empty(n, np.int8)
    return out


@_allocator
def empty_bools(n):
    """``np.empty(n, np.bool_)``, allocated by NumPy."""
    if n < LARGE_ARRAY:
        return np.empty(n, np.bool_)
    with numba.objmode(out="boolean[::1]"):
        out = np.empty(n, np.bool_)
    return out
