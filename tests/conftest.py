"""Shared test set-up: markers, hypothesis profile, and helpers for comparing with analytic values.

Large meshes are marked ``slow``; the suite's second pass under ``NUMBA_DISABLE_JIT=1`` (plain
Python kernels, for coverage) deselects them with ``-m "not slow"``.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

# the shared helpers (naive.py, messy_cases.py, render_meshes.py) import from any test folder
sys.path.insert(0, str(Path(__file__).parent))

# tests/mutation is a maintainer's tool (run_mutants.py), not tests
collect_ignore = ["mutation"]

JIT_DISABLED = os.environ.get("NUMBA_DISABLE_JIT", "0") == "1"

settings.register_profile(
    "meshcurv",
    deadline=None,
    max_examples=10 if JIT_DISABLED else 25,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    derandomize=True,
)
settings.load_profile("meshcurv")


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: large meshes; skipped in the NUMBA_DISABLE_JIT pass")


def relative_rms(estimate: np.ndarray, exact: np.ndarray, mask=None) -> float:
    """RMS of ``estimate - exact`` divided by the RMS of ``exact`` (over ``mask``)."""
    if mask is None:
        mask = np.ones(exact.shape[0], dtype=bool)
    err = np.asarray(estimate)[mask] - np.asarray(exact)[mask]
    return float(np.sqrt(np.mean(err**2)) / np.sqrt(np.mean(np.asarray(exact)[mask] ** 2)))


def angle_error_degrees(dirs: np.ndarray, exact: np.ndarray, mask) -> np.ndarray:
    """Unsigned angle between estimated and exact directions (directions have no sign)."""
    cos = np.abs(np.sum(dirs[mask] * exact[mask], axis=1))
    return np.degrees(np.arccos(np.clip(cos, 0.0, 1.0)))


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)


def convergence_meshes(family: str, level: int):
    """Meshes of the convergence tests; ``level + 1`` has 4x the vertices of ``level``.

    ``family``: ``"regular"`` (valence 6), ``"alternating"`` (diagonals alternating: valence 4
    and 8), ``"jittered"`` (vertices moved 30% of the spacing) tori of 16 x 8 x 4^level
    vertices, or ``"icosphere"`` (subdivision ``2 + level``).
    """
    from meshcurv.reference.meshes import icosphere, torus

    a = 8 * 2**level
    if family == "regular":
        return torus(2 * a, a)
    if family == "alternating":
        return torus(2 * a, a, diagonal="alternate")
    if family == "jittered":
        return torus(2 * a, a, jitter=0.3, seed=1)
    if family == "icosphere":
        return icosphere(2 + level)
    raise ValueError(family)


CONVERGENCE_FAMILIES = ("regular", "alternating", "jittered", "icosphere")


def curvature_error(mesh, k1, k2, unsigned: bool = False) -> float:
    """``hypot`` of the RMS errors of k1 and k2 over the interior, over the RMS curvature.

    ``unsigned``: compare with the magnitudes ``|k|``, larger first.
    """
    a1, a2 = mesh.k1, mesh.k2
    if unsigned:
        big = np.abs(a1) >= np.abs(a2)
        a1, a2 = np.where(big, np.abs(a1), np.abs(a2)), np.where(big, np.abs(a2), np.abs(a1))
    inside = mesh.interior
    scale = np.sqrt(np.mean(a1[inside] ** 2 + a2[inside] ** 2) / 2)
    e1 = np.sqrt(np.mean((k1 - a1)[inside] ** 2)) / scale
    e2 = np.sqrt(np.mean((k2 - a2)[inside] ** 2)) / scale
    return float(np.hypot(e1, e2))


@pytest.fixture(scope="module")
def inprocess_client():
    """A Dask cluster of one worker thread in this process (starts in milliseconds).

    Runs the client code paths of ``meshcurv.scale.batch`` and ``meshcurv.scale.chunked`` without
    starting worker processes; the process-cluster tests are marked ``slow``. Closed at the end of
    each module: its event loop keeps running in a thread, which slows down every later test.
    """
    distributed = pytest.importorskip("distributed")
    import logging

    cluster = distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None,
        silence_logs=logging.ERROR,
    )  # fmt: skip
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()
