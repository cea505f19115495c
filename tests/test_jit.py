"""meshcurv._jit: the threading-layer prediction and the allocators.

The cache folder is tested in ``test_cache_dir.py``.
"""

from __future__ import annotations

import numba
import numpy as np
import pytest

from meshcurv import _jit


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
