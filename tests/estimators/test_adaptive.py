"""The noise-adaptive default jet: sensing, the choice, the cover fit, ``k_error``, fallbacks.

Noisy meshes: every vertex moved along its normal by ``level * h * N(0, 1)`` (``h`` the mean
edge length), as ``bench/accuracy.py`` does.
"""

from __future__ import annotations

import inspect
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import meshcurv
from meshcurv import config
from meshcurv.config import CREASE_ANGLE_DEGREES
from meshcurv.estimators import adaptive
from meshcurv.estimators.jet import (
    cover_by_centres,
    height_fit_cover_kernel,
    height_fit_tensor_kernel,
    jet_fit_at,
    jet_offset_at,
)
from meshcurv.mesh import flags
from meshcurv.reference.meshes import ellipsoid, height_field, icosphere, torus

MIN_COS = math.cos(math.radians(CREASE_ANGLE_DEGREES))


def noisy(mesh, level, seed=7):
    c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, principal=False)
    z = np.random.default_rng(seed).standard_normal(mesh.n_vertices)
    return mesh.vertices + (level * c.mean_edge_length * z)[:, None] * c.normals


def rms_error(mesh, c):
    inside = mesh.interior
    e = np.sqrt(((c.k1 - mesh.k1) ** 2 + (c.k2 - mesh.k2) ** 2) / 2)[inside]
    scale = np.sqrt(np.mean(mesh.k1[inside] ** 2 + mesh.k2[inside] ** 2) / 2)
    return float(np.sqrt(np.mean(e**2)) / scale)


def test_defaults_are_pinned():
    sig = inspect.signature(meshcurv.compute_curvatures)
    assert sig.parameters["adapt_to_noise"].default is True
    assert config.NOISE_MIN_RATIO == 2e-4
    assert config.NOISE_MAX_SAMPLES == 120
    assert config.NOISE_SAMPLE_VERTICES == 400
    assert config.NOISE_ERROR_SLACK == 1.25
    assert config.NOISE_BIAS == {3: 0.5, 4: 0.5}
    assert (4, 3.0) in config.NOISE_CANDIDATES and (3, 3.0) in config.NOISE_CANDIDATES
    assert max(u for _, u in config.NOISE_CANDIDATES) == 12.0


# --- sensing: clean meshes keep the default fit, noisy ones do not ------------------------------


CLEAN = {
    "torus 1152": lambda: torus(48, 24),
    "alternating torus 1152": lambda: torus(48, 24, diagonal="alternate"),
    "jittered torus": lambda: torus(48, 24, jitter=0.3, seed=1),
    "ellipsoid 162": lambda: ellipsoid(2),
    "ellipsoid 642": lambda: ellipsoid(3),
    "torus 288": lambda: torus(24, 12),
    "icosphere": lambda: icosphere(3),
    "jittered saddle": lambda: height_field("saddle", 21, jitter=0.3),
}


#: Run also as plain Python (the others, 3-5 s each there, with the compiled kernels only).
PLAIN = ("torus 1152", "ellipsoid 162", "jittered saddle")


@pytest.mark.parametrize(
    "name", [n if n in PLAIN else pytest.param(n, marks=pytest.mark.slow) for n in CLEAN]
)
def test_a_clean_mesh_keeps_the_fixed_fit(name):
    mesh = CLEAN[name]()
    c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces)
    fixed = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, adapt_to_noise=False)
    assert c.fit_radius == 0.0
    assert np.array_equal(c.k1, fixed.k1, equal_nan=True)
    assert np.array_equal(c.k2, fixed.k2, equal_nan=True)
    assert np.array_equal(c.flags, fixed.flags)
    assert c.k_error is not None and np.isfinite(c.k_error[c.usable]).all()


@pytest.mark.slow
def test_noise_is_sensed_at_its_level():
    mesh = torus(96, 48)
    for level in (0.005, 0.01, 0.02):
        c = meshcurv.compute_curvatures(noisy(mesh, level), mesh.faces)
        assert 0.8 * level < c.noise < 1.3 * level
        assert c.fit_radius >= 3.0


@pytest.mark.slow
def test_explicit_neighbourhoods_and_degrees_are_not_adapted():
    mesh = torus(96, 48)
    V = noisy(mesh, 0.01)
    for options in ({"rings": 3}, {"radius": 0.2}, {"jet_degree": 4}, {"adapt_to_noise": False}):
        c = meshcurv.compute_curvatures(V, mesh.faces, **options)
        assert math.isnan(c.fit_radius)
    assert meshcurv.compute_curvatures(V, mesh.faces, estimator="quadric").k_error is None


@pytest.mark.slow
def test_the_noise_threshold_from_both_sides(monkeypatch):
    mesh = torus(96, 48)
    V = noisy(mesh, 0.005)
    sensed = meshcurv.compute_curvatures(V, mesh.faces).noise
    monkeypatch.setattr(adaptive, "NOISE_MIN_RATIO", sensed * 1.01)
    assert meshcurv.compute_curvatures(V, mesh.faces).fit_radius == 0.0
    monkeypatch.setattr(adaptive, "NOISE_MIN_RATIO", sensed * 0.99)
    assert meshcurv.compute_curvatures(V, mesh.faces).fit_radius > 0.0


@pytest.mark.slow
def test_the_error_slack_takes_the_smallest_ball_nearly_as_good(monkeypatch):
    mesh = torus(96, 48)
    V = noisy(mesh, 0.02)
    monkeypatch.setattr(adaptive, "NOISE_ERROR_SLACK", 1.0)
    best = meshcurv.compute_curvatures(V, mesh.faces).fit_radius
    monkeypatch.setattr(adaptive, "NOISE_ERROR_SLACK", 3.0)
    assert meshcurv.compute_curvatures(V, mesh.faces).fit_radius <= best


@pytest.mark.slow
@pytest.mark.parametrize("level", [0.01, 0.02])
def test_noise_is_separated_from_truncation_on_a_coarse_torus(level):
    """On 1152 vertices truncation is a large part of the 3-ring's residual: the split of the
    residuals into noise and truncation (truncation growing as rho^4) still finds the level."""
    mesh = torus(48, 24)
    c = meshcurv.compute_curvatures(noisy(mesh, level), mesh.faces)
    assert 0.8 * level < c.noise < 1.25 * level


def test_principal_errors_follow_each_eigenvector():
    """The variances of k1 and k2 are those of the eigenvalues' first-order change along their
    own eigenvectors, checked against numerical derivatives on an anisotropic covariance."""
    rng = np.random.default_rng(3)
    tensors = np.array([[1.0, 0.0, 0.0], [2.0, 0.7, -1.0], [-0.5, 1.5, 0.25], [0.3, -0.4, 2.0]])
    A = rng.standard_normal((4, 3, 3))
    cov = A @ A.transpose(0, 2, 1) + np.diag([0.1, 4.0, 9.0])  # anisotropic on (s11, s12, s22)
    stats = np.zeros((4, 7))
    for i, (a, b) in enumerate([(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]):
        stats[:, i + 1] = cov[:, a, b]
    got = adaptive.principal_errors(tensors, stats, 0.0)

    def eigenvalues(t):
        return np.linalg.eigvalsh(np.array([[t[0], t[1]], [t[1], t[2]]]))[::-1]

    for t, C, g in zip(tensors, cov, got, strict=True):
        d = 1e-6
        J = np.array(
            [(eigenvalues(t + d * e) - eigenvalues(t - d * e)) / (2 * d) for e in np.eye(3)]
        )
        var = [J[:, k] @ C @ J[:, k] for k in range(2)]  # k1 then k2
        assert g == pytest.approx(math.sqrt(0.5 * (var[0] + var[1])), rel=1e-6)
    # the bias is added in quadrature
    with_bias = adaptive.principal_errors(tensors, stats, 0.5)
    assert np.allclose(with_bias, np.sqrt(got**2 + 0.25), rtol=1e-14)


def test_the_noisy_path_on_a_small_mesh(monkeypatch):
    """Sense, choose from two candidates at 64 sample vertices, cover fit (also plain Python)."""
    monkeypatch.setattr(adaptive, "NOISE_CANDIDATES", ((3, 3.0), (4, 4.0)))
    monkeypatch.setattr(adaptive, "NOISE_SAMPLE_VERTICES", 64)
    mesh = torus(64, 32)
    V = noisy(mesh, 0.02)
    c = meshcurv.compute_curvatures(V, mesh.faces)
    assert c.fit_radius in (3.0, 4.0) and 0.015 < c.noise < 0.03
    assert np.isfinite(c.k1).all() and np.isfinite(c.k_error).all()
    fixed = meshcurv.compute_curvatures(V, mesh.faces, adapt_to_noise=False)
    assert rms_error(mesh, c) < 0.8 * rms_error(mesh, fixed)
    e = np.sqrt(((c.k1 - mesh.k1) ** 2 + (c.k2 - mesh.k2) ** 2) / 2)
    assert np.mean(e <= 2.0 * c.k_error) >= 0.8


# --- accuracy and calibration on noisy tori -----------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("level", [0.005, 0.01, 0.02])
def test_noisy_torus_error_and_calibrated_standard_error(level):
    mesh = torus(96, 48)
    V = noisy(mesh, level)
    c = meshcurv.compute_curvatures(V, mesh.faces)
    fixed = meshcurv.compute_curvatures(V, mesh.faces, adapt_to_noise=False)
    assert rms_error(mesh, c) < 0.5 * rms_error(mesh, fixed)
    assert rms_error(mesh, c) < 6.0 * level  # 0.5% noise: under 3% error
    e = np.sqrt(((c.k1 - mesh.k1) ** 2 + (c.k2 - mesh.k2) ** 2) / 2)
    assert np.mean(e <= 2.0 * c.k_error) >= 0.8
    ratio = np.sqrt(np.mean(e**2) / np.mean(c.k_error**2))
    assert 0.5 <= ratio <= 2.0


@pytest.mark.slow
def test_noisy_18k_torus_error():
    mesh = torus(192, 96)
    errors = [
        rms_error(mesh, meshcurv.compute_curvatures(noisy(mesh, x), mesh.faces))
        for x in (0.005, 0.01, 0.02)
    ]
    assert errors[0] < 0.012 and errors[1] < 0.022 and errors[2] < 0.035


# --- invariance of the choice ----------------------------------------------------------------


@pytest.mark.slow
@settings(max_examples=6, deadline=None)
@given(
    exponent=st.integers(-40, 40),
    angles=st.tuples(*[st.floats(-math.pi, math.pi)] * 3),
)
def test_the_choice_does_not_depend_on_units_or_orientation(exponent, angles):
    mesh = torus(48, 24)
    V = noisy(mesh, 0.01)
    base = meshcurv.compute_curvatures(V, mesh.faces)
    s = 2.0**exponent
    R = Rotation.from_euler("xyz", angles).as_matrix()
    moved = meshcurv.compute_curvatures(s * V @ R.T, mesh.faces)
    assert moved.fit_radius == base.fit_radius
    assert math.isclose(moved.noise, base.noise, rel_tol=1e-6)
    np.testing.assert_allclose(moved.k1 * s, base.k1, rtol=1e-6, atol=1e-8 * abs(base.k1).max())
    np.testing.assert_allclose(moved.k_error * s, base.k_error, rtol=1e-6)


# --- the fast kernels against the per-vertex teaching functions ---------------------------------


def _messy(name):
    if name == "noisy torus":
        t = torus(24, 12)
        return noisy(t, 0.02), t.faces
    if name == "jittered torus":
        t = torus(16, 8, jitter=0.3, seed=5)
        return t.vertices, t.faces
    from messy_cases import grid, split_vertex

    if name == "open grid with a split vertex":
        return split_vertex(*grid(7, z=lambda x, y: 0.05 * x * y), 24)
    return grid(9, z=lambda x, y: np.where(x > 4, 1.2 * (x - 4), 0.0))


MESSY = ["noisy torus", "jittered torus", "open grid with a split vertex", "bent plate"]


def _inputs(V, F):
    m = meshcurv.MeshPipeline(V, F)
    return m, (m.V, m.normals, m.adj.vv_indptr, m.adj.vv_indices)


def _close(fast, slow):
    assert np.array_equal(np.isnan(fast), np.isnan(slow))
    ok = ~np.isnan(fast)
    assert ok.any()
    np.testing.assert_allclose(fast[ok], slow[ok], rtol=1e-12, atol=1e-12 * np.abs(slow[ok]).max())


@pytest.mark.parametrize("name", MESSY)
@pytest.mark.parametrize("stride, first", [(1, 1), (2, 0), (3, 0)])
def test_fit_statistics_kernel_equals_the_teaching_function(name, stride, first):
    V, F = _messy(name)
    m, args = _inputs(V, F)
    radius = 3.0 * m.mean_edge_length
    fast_t, fast_s = height_fit_tensor_kernel(
        *args, len(V), radius, MIN_COS, 4, 2, stride, first, 7
    )
    slow_t, slow_s = [], []
    for v in range(len(V)):
        row = np.empty(7)
        slow_t.append(jet_fit_at(v, *args, len(V), radius, MIN_COS, 4, stride, first, row))
        slow_s.append(row)
    _close(fast_t, np.array(slow_t))
    _close(fast_s, np.array(slow_s))


@pytest.mark.parametrize("name", MESSY)
def test_cover_kernel_equals_the_teaching_function(name):
    V, F = _messy(name)
    m, args = _inputs(V, F)
    radius = 4.0 * m.mean_edge_length
    owner = cover_by_centres(m.normals, m.adj.vv_indptr, m.adj.vv_indices, MIN_COS)
    centres = np.flatnonzero(owner == np.arange(len(V)))
    slot = np.searchsorted(centres, owner)
    order = np.argsort(slot, kind="stable").astype(np.int64)
    indptr = np.zeros(centres.size + 1, np.int64)
    np.cumsum(np.bincount(slot, minlength=centres.size), out=indptr[1:])
    fast, stats = height_fit_cover_kernel(
        *args, len(V), radius, MIN_COS, 4, 1, 0, centres, indptr, order, 2
    )
    slow = np.array(
        [jet_offset_at(v, owner[v], *args, len(V), radius, MIN_COS, 4, 1, 0) for v in range(len(V))]
    )
    _close(fast, slow)
    # at a centre the cover fit is the centre's own fit
    own, _ = height_fit_tensor_kernel(*args, len(V), radius, MIN_COS, 4, 1, 1, 0, 7, centres)
    _close(fast[centres], own)


def test_every_vertex_is_a_centre_or_next_to_its_centre():
    mesh = torus(48, 24, jitter=0.3, seed=2)
    m, _ = _inputs(mesh.vertices, mesh.faces)
    owner = cover_by_centres(m.normals, m.adj.vv_indptr, m.adj.vv_indices, MIN_COS)
    assert (owner >= 0).all()
    centres = owner == np.arange(mesh.n_vertices)
    assert np.array_equal(owner[owner], owner)  # a centre owns itself
    for v in np.flatnonzero(~centres):
        ring = m.adj.vv_indices[m.adj.vv_indptr[v] : m.adj.vv_indptr[v + 1]]
        assert owner[v] in ring
    assert 0.1 < centres.mean() < 0.35


def test_the_cover_reads_the_fitted_surface_at_the_vertex():
    """On a sphere the fit of a neighbour, read off at ``v``, gives ``1/r`` at ``v`` as well."""
    sphere = icosphere(4, radius=2.0)
    V = noisy(sphere, 0.0)
    m, args = _inputs(V, sphere.faces)
    radius = 5.0 * m.mean_edge_length
    v = 10
    centre = int(m.adj.vv_indices[m.adj.vv_indptr[v]])
    read = np.array(jet_offset_at(v, centre, *args, len(V), radius, MIN_COS, 4, 1, 0))
    own = np.array(jet_offset_at(centre, centre, *args, len(V), radius, MIN_COS, 4, 1, 0))
    sphere_tensor = np.array([0.5, 0.0, 0.5])
    own_error = np.abs(own - sphere_tensor).max()
    assert own_error < 2e-3  # the fit's own bias over a ball of 5 edges
    assert np.abs(read - sphere_tensor).max() < 2.0 * own_error


# --- no NaN where a fit fails -----------------------------------------------------------------


def test_unsolvable_fits_get_the_fallback_and_keep_the_flag(monkeypatch):
    """With a crease angle of almost 0 no neighbour is in any patch: every fit fails."""
    import meshcurv.estimators as estimators

    mesh = torus(24, 12)
    monkeypatch.setattr(estimators, "CREASE_ANGLE_DEGREES", 180.0)  # no crease test
    quadric = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, estimator="quadric")
    monkeypatch.setattr(estimators, "CREASE_ANGLE_DEGREES", 1e-6)
    monkeypatch.setattr(adaptive, "CREASE_ANGLE_DEGREES", 1e-6)
    c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, adapt_to_noise=False)
    assert (c.flags & flags.FIT_FALLBACK).all()
    assert np.isfinite(c.k1).all() and np.isfinite(c.k2).all()
    # the fallback is the quadric over the 2-ring without the crease test
    np.testing.assert_allclose(c.k1, quadric.k1, rtol=1e-9)
    np.testing.assert_allclose(c.k2, quadric.k2, rtol=1e-9, atol=1e-9)


def test_the_last_fallback_is_the_one_ring_normal_fit():
    from meshcurv.estimators import fill_fit_fallbacks

    mesh = torus(24, 12)
    pipeline = meshcurv.MeshPipeline(mesh.vertices, mesh.faces)
    # a vertex whose 2-ring quadric also fails: its neighbours at its own position
    tensor = np.full((mesh.n_vertices, 3), np.nan)
    unsolved = fill_fit_fallbacks(pipeline, tensor)
    assert unsolved.all() and np.isfinite(tensor).all()


@pytest.mark.slow
def test_no_nan_on_the_jittered_100k_torus():
    mesh = torus(448, 224, jitter=0.3, seed=1)
    c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces)
    assert np.isfinite(c.k1).all() and np.isfinite(c.k2).all()


@pytest.mark.slow  # about 35 s as plain Python
def test_the_residual_gate_from_both_sides(monkeypatch):
    """A mesh whose whole residual is below half the noise threshold is not sensed further."""
    mesh = torus(96, 48)
    V = noisy(mesh, 0.005)
    calls = []
    real = adaptive._fit
    monkeypatch.setattr(adaptive, "_fit", lambda *a, **k: calls.append(a[3]) or real(*a, **k))
    meshcurv.compute_curvatures(V, mesh.faces)
    assert 3 in calls  # the cubic sensing fits ran
    calls.clear()
    monkeypatch.setattr(adaptive, "NOISE_MIN_RATIO", 1.0)  # far above any residual
    c = meshcurv.compute_curvatures(V, mesh.faces)
    assert calls == [4, 4] and c.fit_radius == 0.0  # the gate, then the default fit
