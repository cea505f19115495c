"""Shared test set-up: markers, hypothesis profile, and helpers for comparing with analytic values.

Large meshes are marked ``slow``; the suite's second pass under ``NUMBA_DISABLE_JIT=1`` (plain
Python kernels, for coverage) deselects them with ``-m "not slow"``.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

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


@pytest.fixture(scope="module")
def inprocess_client():
    """A Dask cluster of one worker thread in this process (starts in milliseconds).

    Runs the client code paths of ``meshcurv.batch`` and ``meshcurv.chunked`` without starting
    worker processes; the process-cluster tests are marked ``slow``. Closed at the end of each
    module: its event loop keeps running in a thread, which slows down every later test.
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
