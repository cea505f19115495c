"""Mean curvature flow: the shrinking sphere r(t) = sqrt(r0^2 - 4t) and smoothing of noise."""

import numpy as np
import pytest

import meshcurv
from meshcurv.applications.flow import explicit_step, implicit_step, mean_curvature_flow
from meshcurv.reference.meshes import icosphere


@pytest.fixture(scope="module")
def sphere():
    return icosphere(3, radius=1.5)


@pytest.mark.parametrize(
    "method, step, steps",
    [
        ("implicit", 0.005, 20),
        ("conformal", 0.005, 20),
        pytest.param("explicit", 0.001, 100, marks=pytest.mark.slow),
    ],
)
def test_sphere_radius_follows_sqrt_r0sq_minus_4t(sphere, method, step, steps):
    V = mean_curvature_flow(sphere.vertices, sphere.faces, step, steps, method=method)
    r = np.linalg.norm(V, axis=1)
    expected = np.sqrt(1.5**2 - 4 * step * steps)  # t = 0.1
    assert abs(r.mean() / expected - 1) < 0.01
    assert r.std() < 1e-3 * r.mean()  # stays round
    assert np.abs(V.mean(axis=0)).max() < 1e-9  # and centred


def test_flow_direction_follows_the_sign_convention(sphere):
    """dp/dt = -2 H n: H = 1/r > 0, outward n: the sphere shrinks, whatever the winding."""
    V1 = implicit_step(sphere.vertices, sphere.faces, 0.01)
    V2 = implicit_step(sphere.vertices, sphere.faces[:, ::-1], 0.01)
    assert np.linalg.norm(V1, axis=1).max() < 1.5
    np.testing.assert_allclose(V1, V2, atol=1e-12)
    r = 1.5
    np.testing.assert_allclose(np.linalg.norm(V1, axis=1), r / (1 + 2 * 0.01 / r**2), rtol=1e-3)


def test_explicit_flow_short(sphere):
    V = mean_curvature_flow(sphere.vertices, sphere.faces, 0.001, 5, method="explicit")
    r = np.linalg.norm(V, axis=1)
    assert abs(r.mean() / np.sqrt(1.5**2 - 4 * 0.005) - 1) < 1e-3


def test_explicit_step_is_minus_two_tau_hn(sphere):
    hn = meshcurv.compute_curvatures(sphere.vertices, sphere.faces, principal=False).mean_normal
    V = explicit_step(sphere.vertices, sphere.faces, 1e-3)
    np.testing.assert_allclose(V, sphere.vertices - 2e-3 * hn, rtol=0, atol=1e-15)


@pytest.mark.slow
def test_noisy_sphere_curvature_spread_falls_monotonically():
    s = icosphere(3)
    rng = np.random.default_rng(0)
    V0 = s.vertices * (1 + 0.02 * rng.standard_normal((s.n_vertices, 1)))
    for method in ("implicit", "conformal"):
        states = mean_curvature_flow(V0, s.faces, 2e-3, 8, method=method, history=True)
        assert states.shape == (9, s.n_vertices, 3)
        np.testing.assert_array_equal(states[0], V0)
        spread = []
        for V in states:
            H = meshcurv.compute_curvatures(V, s.faces, principal=False).mean
            spread.append(np.std(H) / np.mean(H))  # scale-free: the sphere shrinks meanwhile
        assert np.all(np.diff(spread) < 0), spread
        assert spread[-1] < 0.3 * spread[0]


def test_zero_steps_and_defaults_pinned(sphere):
    V = mean_curvature_flow(sphere.vertices, sphere.faces, 0.01, 0)
    np.testing.assert_array_equal(V, sphere.vertices)
    a = mean_curvature_flow(sphere.vertices, sphere.faces, 0.01, 2)
    b = mean_curvature_flow(
        sphere.vertices, sphere.faces, 0.01, 2, method="implicit", history=False
    )
    np.testing.assert_array_equal(a, b)


def test_inputs_not_modified_and_isolated_vertex_stays(sphere):
    V = np.vstack([sphere.vertices, [[9.0, 9.0, 9.0]]])
    keep = V.copy()
    out = mean_curvature_flow(V, sphere.faces, 0.01, 2)
    np.testing.assert_array_equal(V, keep)
    np.testing.assert_array_equal(out[-1], [9.0, 9.0, 9.0])
    assert np.isfinite(out).all()


def test_bad_arguments(sphere):
    V, F = sphere.vertices, sphere.faces
    with pytest.raises(ValueError, match="time_step"):
        mean_curvature_flow(V, F, 0.0, 1)
    with pytest.raises(TypeError, match="time_step"):
        mean_curvature_flow(V, F, "0.1", 1)
    with pytest.raises(ValueError, match="steps"):
        mean_curvature_flow(V, F, 0.1, -1)
    with pytest.raises(ValueError, match="method"):
        mean_curvature_flow(V, F, 0.1, 1, method="willmore")
