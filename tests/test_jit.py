"""meshcurv._jit: the cache-directory fallback, the threading-layer prediction, the allocators.

These run in-process with Numba's ``njit`` replaced by a stand-in that refuses to cache, so the
fallback logic is checked without a read-only install (the subprocess versions, which need
compiled kernels, are in ``test_runtime_env.py``).
"""

from __future__ import annotations

import os
import tempfile

import numba
import numpy as np
import pytest

from meshcurv import _jit


def _square(x):
    return x * x


class FakeNjit:
    """``numba.njit`` that refuses ``cache=True`` unless ``CACHE_DIR`` is in ``works_in``."""

    def __init__(
        self, works_in=(), message="cannot cache function '_square': no locator available"
    ):
        self.works_in = set(works_in)
        self.message = message
        self.calls = []

    def __call__(self, **options):
        self.calls.append((dict(options), numba.config.CACHE_DIR))
        if options.get("cache") and numba.config.CACHE_DIR not in self.works_in:
            raise RuntimeError(self.message)
        return lambda fn: fn


@pytest.fixture
def fresh(monkeypatch, tmp_path):
    """A fresh fallback state and a private system temporary directory."""
    monkeypatch.setattr(
        _jit, "_cache_state", {"fallback_dir": None, "tried": False, "noted": set()}
    )
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    monkeypatch.setattr(numba.config, "CACHE_DIR", "")
    return tmp_path


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="POSIX user ids")
def test_no_cache_directory_falls_back_to_a_private_temporary_one(fresh, monkeypatch, capsys):
    private = fresh / f"meshcurv-numba-{os.getuid()}"
    fake = FakeNjit(works_in={str(private)})
    monkeypatch.setattr(numba, "njit", fake)
    kernel = _jit.kernel(_square)
    assert kernel(3) == 9
    assert private.is_dir() and (private.stat().st_mode & 0o777) == 0o700
    assert fake.calls[-1] == ({**_jit.KERNEL_OPTIONS}, str(private))  # cached there
    assert numba.config.CACHE_DIR == ""  # only while decorating: other Numba users unaffected
    _jit.kernel(_square)  # a second kernel: same directory, no second note
    assert fake.calls[-1][1] == str(private)
    err = capsys.readouterr().err
    assert err == (
        f"meshcurv: note: no writable Numba cache directory (read-only install?); caching "
        f"compiled kernels in {private} (set NUMBA_CACHE_DIR to choose a cache directory)\n"
    )


def test_no_cache_anywhere_compiles_without_a_cache(fresh, monkeypatch, capsys):
    fake = FakeNjit(works_in=())
    monkeypatch.setattr(numba, "njit", fake)
    assert _jit.kernel(_square)(4) == 16
    assert fake.calls[-1][0] == {**_jit.KERNEL_OPTIONS, "cache": False}
    _jit.kernel(_square)
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "; compiling without a cache (set NUMBA_CACHE_DIR" in err[0]


def test_other_compile_errors_are_not_hidden(fresh, monkeypatch):
    monkeypatch.setattr(numba, "njit", FakeNjit(message="some other failure"))
    with pytest.raises(RuntimeError, match="some other failure"):
        _jit.kernel(_square)

    def refuses_always(**options):
        raise RuntimeError("cannot cache")

    monkeypatch.setattr(numba, "njit", refuses_always)
    with pytest.raises(RuntimeError, match="cannot cache"):
        _jit._njit(_square, cache=False)  # nothing to fall back from without cache=True


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="POSIX user ids")
def test_an_unsafe_directory_of_that_name_is_not_used(fresh):
    shared = fresh / f"meshcurv-numba-{os.getuid()}"
    shared.mkdir()
    shared.chmod(0o777)  # anyone could plant compiled code here
    try:
        path = _jit._private_temp_dir()
    finally:
        shared.chmod(0o700)
    assert path is not None and path != str(shared)
    assert os.path.basename(path).startswith("meshcurv-numba-")
    assert (os.stat(path).st_mode & 0o777) == 0o700


def test_private_temp_dir_without_user_ids_or_a_writable_temp(fresh, monkeypatch):
    def no_uid():
        raise AttributeError("getuid")

    monkeypatch.setattr(os, "getuid", no_uid, raising=False)
    path = _jit._private_temp_dir()
    assert os.path.dirname(path) == str(fresh)
    assert os.path.basename(path).startswith("meshcurv-numba-")

    def unwritable(**kwargs):
        raise OSError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkdtemp", unwritable)
    assert _jit._private_temp_dir() is None


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="POSIX user ids")
def test_private_temp_dir_when_the_named_one_cannot_be_made(fresh, monkeypatch):
    def refuse(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "makedirs", refuse)
    path = _jit._private_temp_dir()
    assert path != str(fresh / f"meshcurv-numba-{os.getuid()}")
    assert os.path.basename(path).startswith("meshcurv-numba-") and os.path.isdir(path)


@pytest.mark.parametrize(
    ("layer", "priority", "importable", "expected"),
    [
        ("workqueue", None, (), True),
        ("tbb", None, (), False),
        ("omp", None, (), False),
        ("safe", None, (), False),
        ("threadsafe", None, (), False),
        ("default", ["tbb", "omp", "workqueue"], ("omp",), False),
        ("default", ["tbb", "omp", "workqueue"], (), True),
        ("default", ["workqueue", "omp"], ("omp", "tbb"), True),
        ("default", ["tbb"], (), False),
        ("forksafe", None, ("tbb",), False),
    ],
)
def test_workqueue_prediction(monkeypatch, layer, priority, importable, expected):
    monkeypatch.setattr(numba.config, "THREADING_LAYER", layer)
    if priority is not None:
        monkeypatch.setattr(numba.config, "THREADING_LAYER_PRIORITY", priority)
    monkeypatch.setattr(_jit, "_layer_importable", lambda name: name in importable)
    assert _jit._will_use_workqueue() is expected


def test_forksafe_layer_on_linux_falls_back_to_workqueue(monkeypatch):
    monkeypatch.setattr(numba.config, "THREADING_LAYER", "forksafe")
    monkeypatch.setattr(_jit, "_layer_importable", lambda name: False)
    monkeypatch.setattr(_jit.sys, "platform", "linux")
    assert _jit._will_use_workqueue() is True
    monkeypatch.setattr(_jit.sys, "platform", "darwin")  # tbb, then omp: never workqueue
    assert _jit._will_use_workqueue() is False


def test_layer_importable(monkeypatch):
    assert _jit._layer_importable("workqueue") is True  # always built with Numba

    def missing(name):
        raise ImportError(name)

    monkeypatch.setattr(_jit.importlib, "import_module", missing)
    assert _jit._layer_importable("tbb") is False


@pytest.mark.parametrize(
    ("allocate", "dtype", "tail"),
    [
        (_jit.empty_floats, np.float64, ()),
        (_jit.empty_vectors, np.float64, (3,)),
        (_jit.empty_ints, np.int64, ()),
        (_jit.empty_int32s, np.int32, ()),
        (_jit.empty_int8s, np.int8, ()),
        (_jit.empty_bools, np.bool_, ()),
    ],
)
@pytest.mark.parametrize("n", [0, 5, _jit.LARGE_ARRAY - 1, _jit.LARGE_ARRAY])
def test_allocators_on_both_sides_of_the_large_array_threshold(allocate, dtype, tail, n):
    out = allocate(n)
    assert out.shape == (n, *tail) and out.dtype == dtype
    assert out.flags.c_contiguous and out.flags.writeable
