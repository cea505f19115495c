"""The flow bounds its step count and its history, and reports progress."""

from __future__ import annotations

import numpy as np
import pytest

from meshcurv import _validate
from meshcurv.applications.flow import mean_curvature_flow
from meshcurv.config import MAX_FLOW_STEPS
from meshcurv.reference.meshes import icosphere

S = icosphere(2)


def test_a_billion_steps_is_refused_at_once():
    with pytest.raises(ValueError, match="at most"):
        mean_curvature_flow(S.vertices, S.faces, 0.01, 10**9)


def test_the_step_limit_from_both_sides():
    with pytest.raises(ValueError, match=f"at most {MAX_FLOW_STEPS:,}"):
        mean_curvature_flow(S.vertices, S.faces, 0.01, MAX_FLOW_STEPS + 1)
    calls = []

    def stop_at_once(done, steps):
        calls.append((done, steps))
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):  # MAX_FLOW_STEPS itself is accepted, and can be stopped
        mean_curvature_flow(S.vertices, S.faces, 0.01, MAX_FLOW_STEPS, progress=stop_at_once)
    assert calls == [(1, MAX_FLOW_STEPS)]


def test_progress_is_called_after_every_step():
    seen = []
    V = mean_curvature_flow(S.vertices, S.faces, 0.01, 3, progress=lambda d, n: seen.append((d, n)))
    assert seen == [(1, 3), (2, 3), (3, 3)]
    np.testing.assert_array_equal(V, mean_curvature_flow(S.vertices, S.faces, 0.01, 3))
    with pytest.raises(TypeError, match="progress"):
        mean_curvature_flow(S.vertices, S.faces, 0.01, 3, progress=5)


def test_a_history_that_cannot_fit_is_refused_before_the_first_step(monkeypatch):
    monkeypatch.setattr(_validate, "available_memory", lambda: 10 * S.vertices.nbytes)
    with pytest.raises(MemoryError, match="history=True"):
        mean_curvature_flow(S.vertices, S.faces, 0.01, 100, history=True)
    states = mean_curvature_flow(S.vertices, S.faces, 0.01, 5, history=True)  # 6 states fit
    assert states.shape == (6, *S.vertices.shape)
