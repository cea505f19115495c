"""The one place that sets Numba compile options for every meshcurv kernel.

Every kernel in the package is decorated with :func:`kernel` (serial loops, or loops that
accumulate into shared arrays) or :func:`parallel_kernel` (per-vertex loops in which iteration
``v`` writes only ``out[v]``, so ``numba.prange`` is safe).

Options
-------
cache=True
    compiled machine code is stored in meshcurv's cache folder (see "Cache directory"), so a
    second process does not recompile.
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
Compiled kernels are cached in a per-user folder, never next to the source, so an installed
package stays exactly as pip installed it (and ``pip uninstall`` removes all of it):
``$XDG_CACHE_HOME/meshcurv`` (``~/.cache/meshcurv`` when unset) on Linux,
``~/Library/Caches/meshcurv`` on macOS, ``%LOCALAPPDATA%/meshcurv/Cache`` on Windows, or
``$NUMBA_CACHE_DIR/meshcurv`` when ``NUMBA_CACHE_DIR`` is set. Inside it, each version of the
sources has its own sub-folder, ``<version>-<hash>``, the hash covering every module that
defines kernels (:func:`source_stamp`): Numba checks only a kernel's own file before loading it
from its cache, while a kernel embeds the helper kernels it calls from other files, so an edited
helper now gives every kernel a fresh folder. Old sub-folders are not removed; deleting the
whole folder is always safe. :class:`PackageCacheLocator` is the Numba cache locator that puts
meshcurv's kernels (and only those) there.

When the user folder cannot be written (a read-only home: a service account, a container),
kernels are cached in a private folder under the system temporary folder
(``meshcurv-numba-<uid>``), and when there is none either (or ``NUMBA_CACHE_DIR`` is not
writable), compiled without a cache; either is said once, in one line on stderr.

A first call that will compile for a while (its kernels are not in the cache) says so once:
an INFO record of the ``meshcurv`` logger, and on the command line a line on stderr
(:func:`announce_compilation`).

Threads
-------
Per-vertex kernels run on Numba's threads (``NUMBA_NUM_THREADS``, default: every core; change it
at run time with ``numba.set_num_threads``). Four rules keep threads from ever making a call
slower than one thread, or crashing it:

* a call on a mesh with fewer than :data:`SERIAL_BELOW` vertices runs the serial compilation
  of every kernel (:func:`threads_for`): below that, waking and joining threads costs more than
  it saves, and a process that only sees small meshes never compiles parallel code;
* ``OMP_WAIT_POLICY`` defaults to ``PASSIVE`` (set at import unless already set), so OpenMP
  worker threads sleep instead of spinning between kernels: on a machine where other processes
  keep the cores busy, a spinning worker that the scheduler has descheduled stalls every parallel
  kernel at its barrier (measured: 0.16 s instead of 0.75 ms for a 256-vertex call);
* in a child process forked (``multiprocessing`` with the ``fork`` start method, the default on
  Linux before Python 3.14) after the parent has started GNU OpenMP's threads, parallel kernels
  run their serial compilation: GNU OpenMP cannot start threads again in such a child, and
  Numba terminates the child instead (a ``Pool`` then waits forever). The parent keeps OpenMP,
  which is thread-safe and schedules per-vertex loops well; children of a pool share the cores
  out anyway. Children made with ``spawn`` or ``forkserver`` are fresh processes and use threads;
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
import hashlib
import importlib
import logging
import os
import re
import sys
import tempfile
import threading
import types

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")  # before Numba loads OpenMP (see "Threads")

import numba  # noqa: E402
import numba.core.caching  # noqa: E402
import numpy as np  # noqa: E402

KERNEL_OPTIONS = {"cache": True, "error_model": "numpy", "nogil": True}

#: :data:`KERNEL_OPTIONS` plus the fast-math flags that only reorder sums (see "Options" above).
REDUCTION_OPTIONS = {**KERNEL_OPTIONS, "fastmath": {"reassoc", "contract"}}

#: Meshes with fewer vertices than this are computed on one thread (see "Threads" above).
SERIAL_BELOW = 20_000

_JIT_DISABLED = bool(numba.config.DISABLE_JIT)


# --- the cache directory (see "Cache directory" above) ------------------------------------------

#: The folder of the package's sources (``.../meshcurv``); only kernels defined in it are cached
#: by :class:`PackageCacheLocator`.
PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))

_cache_state = {"dir": None, "chosen": False, "stamp": None, "noted": set(), "checked": set()}


def _note(message: str) -> None:
    """Say once per process, in one line on stderr, where compiled kernels go instead."""
    if message in _cache_state["noted"]:
        return
    _cache_state["noted"].add(message)
    sys.stderr.write(f"meshcurv: note: {message} (set NUMBA_CACHE_DIR to choose a cache folder)\n")


def package_version() -> str:
    """``meshcurv.__version__``, read from ``__init__.py`` (this module loads before it)."""
    try:
        with open(os.path.join(PACKAGE_DIR, "__init__.py"), encoding="utf-8") as f:
            found = re.search(r"^__version__ = [\"']([^\"']+)[\"']", f.read(), re.MULTILINE)
    except OSError:
        found = None
    return found.group(1) if found else "unknown"


_DEFINES_KERNELS = re.compile(rb"^@(?:kernel|parallel_kernel|reduction_kernel|_allocator)\b", re.M)


def kernel_sources() -> list[str]:
    """The modules that define kernels: ``_jit.py`` and every module with a kernel decorator.

    Paths relative to :data:`PACKAGE_DIR`, sorted, ``/``-separated.
    """
    found = []
    for folder, subfolders, names in os.walk(PACKAGE_DIR):
        subfolders[:] = sorted(name for name in subfolders if name != "__pycache__")
        for name in sorted(names):
            if not name.endswith(".py"):
                continue
            path = os.path.join(folder, name)
            rel = os.path.relpath(path, PACKAGE_DIR).replace(os.sep, "/")
            with open(path, "rb") as f:
                if rel == "_jit.py" or _DEFINES_KERNELS.search(f.read()):
                    found.append(rel)
    return found


def source_stamp() -> str:
    """SHA-256 (hex) of every kernel source (:func:`kernel_sources`), names included.

    A kernel compiled against a helper kernel in another module embeds the helper's machine
    code, and Numba checks only the caller's own file before loading it from the cache; hashing
    every kernel source makes an edited helper invalidate every cached kernel.
    """
    if _cache_state["stamp"] is None:
        digest = hashlib.sha256()
        for rel in kernel_sources():
            with open(os.path.join(PACKAGE_DIR, *rel.split("/")), "rb") as f:
                data = f.read()
            digest.update(f"{rel}\0{len(data)}\0".encode())
            digest.update(data)
        _cache_state["stamp"] = digest.hexdigest()
    return _cache_state["stamp"]


def cache_key() -> str:
    """The name of the sub-folder the kernels are cached in: ``<version>-<source hash>``."""
    return f"{package_version()}-{source_stamp()[:16]}"


def user_cache_root() -> str:
    r"""The per-user cache folder of meshcurv (not created).

    ``$XDG_CACHE_HOME/meshcurv`` (``~/.cache/meshcurv`` when it is unset or relative) on Linux
    and other POSIX systems, ``~/Library/Caches/meshcurv`` on macOS and
    ``%LOCALAPPDATA%\meshcurv\Cache`` on Windows.
    """
    home = os.path.expanduser("~")
    if sys.platform == "win32":
        base = os.environ.get("LOCALAPPDATA") or os.path.join(home, "AppData", "Local")
        return os.path.join(base, "meshcurv", "Cache")
    if sys.platform == "darwin":
        return os.path.join(home, "Library", "Caches", "meshcurv")
    xdg = os.environ.get("XDG_CACHE_HOME", "")
    return os.path.join(xdg if os.path.isabs(xdg) else os.path.join(home, ".cache"), "meshcurv")


def _writable(path: str) -> bool:
    """Whether ``path`` exists as a folder (made if needed) in which a file can be created."""
    try:
        os.makedirs(path, mode=0o700, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
    except OSError:
        return False
    return True


def _private_temp_dir() -> str | None:
    """A folder under the system temporary folder that only this user can write, or None."""
    try:
        base = tempfile.gettempdir()  # raises when no temporary folder is usable at all
        uid = os.getuid()
    except (OSError, AttributeError):  # no usable temporary folder; not POSIX
        uid = None
    else:
        path = os.path.join(base, f"meshcurv-numba-{uid}")
        try:
            os.makedirs(path, mode=0o700, exist_ok=True)
            st = os.stat(path)
            if st.st_uid == uid and not st.st_mode & 0o022:
                return path
        except OSError:
            pass
    try:  # somebody else's (or an unsafe) folder of that name, or no user ids: a fresh one
        return tempfile.mkdtemp(prefix="meshcurv-numba-")
    except OSError:
        return None


def _choose_cache_dir() -> str | None:
    """Where compiled kernels go, chosen once per process (see "Cache directory" above)."""
    key = cache_key()
    if numba.config.CACHE_DIR:
        path = os.path.join(numba.config.CACHE_DIR, "meshcurv", key)
        if _writable(path):
            return path
        _note(f"cannot write NUMBA_CACHE_DIR={numba.config.CACHE_DIR}; compiling without a cache")
        return None
    root = user_cache_root()
    path = os.path.join(root, key)
    if _writable(path):
        return path
    private = _private_temp_dir()
    if private is not None and _writable(os.path.join(private, key)):
        _note(f"cannot write {root}; caching compiled kernels in {private}")
        return os.path.join(private, key)
    _note(f"cannot write {root} nor a temporary folder; compiling without a cache")
    return None


def cache_dir() -> str | None:
    """The folder meshcurv's compiled kernels are cached in, or None (compiled every time).

    Chosen on first use and kept for the life of the process.
    """
    if not _cache_state["chosen"]:
        _cache_state["dir"] = _choose_cache_dir()
        _cache_state["chosen"] = True
    return _cache_state["dir"]


class PackageCacheLocator(numba.core.caching._CacheLocator):
    """Numba cache locator for meshcurv's kernels: ``<cache_dir()>/<folder in the package>``.

    Numba asks each locator in turn for a function's cache folder; this one answers for
    functions defined under :data:`PACKAGE_DIR` only (None for any other, which Numba then asks
    its own locators about) and never writes next to the source. The source stamp Numba keeps in
    each index file is :func:`source_stamp`, the hash of every kernel source.
    """

    def __init__(self, py_func, py_file):
        self._lineno = py_func.__code__.co_firstlineno
        folder = os.path.relpath(os.path.dirname(os.path.abspath(py_file)), PACKAGE_DIR)
        self._cache_path = os.path.normpath(os.path.join(cache_dir(), folder))

    def ensure_cache_path(self):
        """Make the cache folder and check that it is writable (once per folder)."""
        if self._cache_path not in _cache_state["checked"]:
            super().ensure_cache_path()
            _cache_state["checked"].add(self._cache_path)

    def get_cache_path(self):
        """The folder of this function's index and data files."""
        return self._cache_path

    def get_source_stamp(self):
        """The hash of every kernel source (:func:`source_stamp`)."""
        return source_stamp()

    def get_disambiguator(self):
        """The line of the ``def`` (as Numba's own locators)."""
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        """A locator for ``py_func`` if it is one of meshcurv's and a cache folder exists."""
        path = os.path.abspath(py_file)
        try:
            inside = os.path.commonpath([path, PACKAGE_DIR]) == PACKAGE_DIR
        except ValueError:  # another drive (Windows)
            inside = False
        if not inside or not os.path.exists(path):
            return None
        if cache_dir() is None:
            return None
        self = cls(py_func, py_file)
        try:
            self.ensure_cache_path()
        except OSError:
            return None
        return self


def _install_locator() -> None:
    """Put :class:`PackageCacheLocator` first in the list of locators Numba tries."""
    impl = getattr(numba.core.caching, "CacheImpl", None) or numba.core.caching._CacheImpl
    if PackageCacheLocator not in impl._locator_classes:
        impl._locator_classes.insert(0, PackageCacheLocator)


_install_locator()


def _njit(fn, **options):
    """``numba.njit(**options)(fn)``, with ``cache=True`` only if meshcurv has a cache folder.

    Without one (see :func:`cache_dir`) the kernel is compiled without a cache rather than let
    Numba write next to the source. If Numba still refuses the cache (its own locators chosen
    with ``NUMBA_CACHE_LOCATOR_CLASSES``, none of which works), the same.
    """
    if options.get("cache") and (_JIT_DISABLED or cache_dir() is None):
        options = {**options, "cache": False}
    try:
        return numba.njit(**options)(fn)
    except RuntimeError as exc:
        if "cache" not in str(exc) or not options.get("cache"):
            raise
    _note("Numba's cache locators found no cache folder; compiling without a cache")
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

#: ``serial``: every parallel kernel of this process runs its serial compilation (a forked child).
_process = {"serial": False}


def _openmp_threads_started() -> bool:
    """Whether this process has started the threads of Numba's OpenMP layer on Linux (GNU)."""
    if not sys.platform.startswith("linux"):  # elsewhere Numba's OpenMP survives fork()
        return False
    try:
        return numba.threading_layer() == "omp"
    except ValueError:  # no threads started yet
        return False


def _after_fork_in_child() -> None:
    """In a child forked after GNU OpenMP started its threads, run parallel kernels serially.

    GNU OpenMP cannot run parallel regions in such a child: Numba's OpenMP layer terminates the
    child's first parallel kernel ("fork() called from a process already using GNU OpenMP"), and
    a ``multiprocessing.Pool`` waits for the lost task forever.
    """
    if _openmp_threads_started():
        _process["serial"] = True


if hasattr(os, "register_at_fork"):  # POSIX
    os.register_at_fork(after_in_child=_after_fork_in_child)


@contextlib.contextmanager
def threads_for(n_vertices: int):
    """Run the block's parallel kernels serially when the mesh has < :data:`SERIAL_BELOW` vertices.

    Serially means the kernel's serial compilation (``prange`` as ``range``), so a small call
    neither wakes the thread pool nor, in a fresh process, compiles the parallel code. The
    setting belongs to the calling thread only.
    """
    if _JIT_DISABLED:
        yield
    elif n_vertices >= SERIAL_BELOW and not _process["serial"]:  # pragma: no cover - compiled
        announce_compilation(parallel=True)
        yield
    else:  # pragma: no cover - compiled kernels only (plain Python has no second compilation)
        announce_compilation(parallel=False)
        previous = getattr(_calling_thread, "serial", False)
        _calling_thread.serial = True
        try:
            yield
        finally:
            _calling_thread.serial = previous


def parallel_blocks() -> int:
    """Blocks for a kernel that splits its work by hand: Numba's threads, 1 when serial.

    1 where the calling thread runs the serial compilations (:func:`threads_for` on a small
    mesh, a forked child) or the kernels are plain Python.
    """
    if _JIT_DISABLED or _process["serial"] or getattr(_calling_thread, "serial", False):
        return 1
    return max(1, numba.get_num_threads())  # pragma: no cover - compiled kernels only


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


def serial_twin(fn):
    """A copy of the function ``fn`` named ``<name>_serial``, compiled (and cached) on its own."""
    twin = types.FunctionType(
        fn.__code__, fn.__globals__, fn.__name__ + "_serial", fn.__defaults__, fn.__closure__
    )
    twin.__qualname__ = fn.__qualname__ + "_serial"
    twin.__module__ = fn.__module__
    return twin


# --- the notice before a long compilation (see "Cache directory" above) -------------------------

logger = logging.getLogger("meshcurv")

#: Seconds a first call of the default :func:`meshcurv.compute_curvatures` compiled for with an
#: empty cache (2 shared cores): serial kernels (small meshes), parallel ones (large meshes).
COMPILE_SECONDS = {False: 40, True: 25}

#: A kernel of the default call: when its cache index is absent, the cache is cold.
COLD_PROBE = "curvature_pass_kernel"

#: Per-vertex kernels by name, recorded by :func:`parallel_kernel`.
PARALLEL_FUNCTIONS: dict = {}

_notice_state = {"stderr": False, "done": set()}


def notice_on_stderr(on: bool = True) -> None:
    """Also print the compilation notice on stderr (the command line does; see below)."""
    _notice_state["stderr"] = bool(on)


def index_file(fn) -> str | None:
    """The Numba cache index (``.nbi``) of the plain function ``fn``, or None without a cache."""
    if cache_dir() is None:
        return None
    impl = numba.core.caching.CompileResultCacheImpl(fn)
    return os.path.join(impl.locator.get_cache_path(), impl.filename_base + ".nbi")


def announce_compilation(parallel: bool) -> None:
    """Say, once per process and kind, that a call is about to compile for a while.

    The kind is the serial or the parallel compilation of the per-vertex kernels. The cache is
    cold when the index file of :data:`COLD_PROBE` is absent (every kernel is cached in one
    folder per source hash, so they are filled together). The notice is an INFO record of the
    ``meshcurv`` logger, and a line on stderr after :func:`notice_on_stderr`.
    """
    if parallel in _notice_state["done"]:
        return
    _notice_state["done"].add(parallel)
    fn = PARALLEL_FUNCTIONS.get(COLD_PROBE)
    if fn is None:
        return
    try:
        path = index_file(fn if parallel else serial_twin(fn))
    except RuntimeError:  # Numba's own locators (NUMBA_CACHE_LOCATOR_CLASSES) found none
        return
    if path is not None and os.path.exists(path):
        return
    later = (
        "later runs start in under a second"
        if path is not None
        else "no writable cache folder, so every run compiles again"
    )
    message = (
        f"compiling {'parallel' if parallel else 'serial'} kernels on first use "
        f"(about {COMPILE_SECONDS[parallel]} s); {later}"
    )
    logger.info(message)
    if _notice_state["stderr"]:
        sys.stderr.write(f"meshcurv: {message}\n")
        sys.stderr.flush()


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
            self._serial = _njit(serial_twin(self.py_func), **KERNEL_OPTIONS)
        return self._serial

    @property
    def signatures(self) -> list:
        """Signatures compiled so far, parallel then serial."""
        return list(self.parallel.signatures) + list(self.serial.signatures)

    def __call__(self, *args):
        if _process["serial"] or getattr(_calling_thread, "serial", False):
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
    PARALLEL_FUNCTIONS[fn.__name__] = fn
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
