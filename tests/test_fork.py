"""A process that has used threads can fork workers that call meshcurv (fork start method)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numba
import pytest

from meshcurv import _jit

REPO = Path(__file__).resolve().parent.parent

FORK_POOL = """
import multiprocessing
import numpy as np
import meshcurv
from meshcurv.reference.meshes import icosphere, torus

small = icosphere(2)
large = torus(160, 130)  # above the serial threshold: the parent runs the parallel kernels
meshcurv.compute_curvatures(small.vertices, small.faces)
expected = meshcurv.compute_curvatures(large.vertices, large.faces)

def mean_curvature(i):
    mesh = large if i % 2 else small
    return meshcurv.compute_curvatures(mesh.vertices, mesh.faces).mean

with multiprocessing.get_context("fork").Pool(2) as pool:
    results = pool.map(mean_curvature, range(4))
np.testing.assert_array_equal(results[1], expected.mean)
np.testing.assert_array_equal(results[3], expected.mean)
small_mean = meshcurv.compute_curvatures(small.vertices, small.faces).mean
np.testing.assert_array_equal(results[0], small_mean)
import numba
print("ok", numba.threading_layer())
"""


@pytest.mark.skipif(
    bool(numba.config.DISABLE_JIT) or not hasattr(os, "fork"),
    reason="threads of compiled kernels; fork() is POSIX only",
)
def test_fork_pool_after_a_threaded_call(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(REPO), "NUMBA_NUM_THREADS": "2"}
    env.pop("NUMBA_THREADING_LAYER", None)
    result = subprocess.run(
        [sys.executable, "-c", FORK_POOL], env=env, capture_output=True, text=True,
        timeout=240, cwd=tmp_path,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.split()[0] == "ok", result.stdout
    assert "unsafe" not in result.stderr and "Terminating" not in result.stderr


def test_a_child_forked_after_openmp_started_runs_serially(monkeypatch):
    monkeypatch.setattr(_jit, "_process", {"serial": False})
    monkeypatch.setattr(sys, "platform", "linux")
    monkeypatch.setattr(numba, "threading_layer", lambda: "omp")
    _jit._after_fork_in_child()
    assert _jit._process["serial"] is True


@pytest.mark.parametrize(("platform", "layer"), [("linux", "workqueue"), ("linux", None),
                                                 ("darwin", "omp")])  # fmt: skip
def test_other_forked_children_keep_their_threads(monkeypatch, platform, layer):
    def threading_layer():
        if layer is None:
            raise ValueError("Threading layer is not initialized.")
        return layer

    monkeypatch.setattr(_jit, "_process", {"serial": False})
    monkeypatch.setattr(sys, "platform", platform)
    monkeypatch.setattr(numba, "threading_layer", threading_layer)
    _jit._after_fork_in_child()
    assert _jit._process["serial"] is False
