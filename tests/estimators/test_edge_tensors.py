"""The edge-based tensors (normal cycle, normal jump, literal normal jump): default neighbourhood.

Their default neighbourhood grows with the mesh (``meshcurv.estimators.default_neighbourhood``:
the 2-ring on small meshes, then a ball of ``0.28 h n^(1/4)``; the k-ring of
``k = max(2, ceil(n^(1/4) / 4.5))`` for the literal tensor), so that their error falls under
refinement on regular, alternating-diagonal, jittered and geodesic meshes alike; ``rings=1`` is
the one-ring they used before.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import CONVERGENCE_FAMILIES, convergence_meshes, curvature_error

import meshcurv
from meshcurv.config import (
    EDGE_MIN_BALL,
    EDGE_RADIUS_SCALE,
    RING_SCALE_DIVISOR,
    SCALED_MIN_RINGS,
)
from meshcurv.estimators import (
    EDGE_BALL_ESTIMATORS,
    SCALED_RING_ESTIMATORS,
    default_neighbourhood,
    support_rings,
)
from meshcurv.reference.meshes import height_field, torus

EDGE_ESTIMATORS = ("normal_cycle", "edge_tensor")


def _run(mesh, estimator, **options):
    c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, estimator=estimator, **options)
    return c.k1, c.k2


def _errors(estimator, family, levels, **options):
    out = []
    for level in levels:
        mesh = convergence_meshes(family, level)
        out.append(curvature_error(mesh, *_run(mesh, estimator, **options)))
    return out


def _literal_limit_error(mesh, k1, k2):
    """Error against the literal tensor's limit ``+-(k1 - k2) / 2`` (its traceless part)."""
    half = np.abs(mesh.k1 - mesh.k2) / 2
    inside = mesh.interior
    scale = np.sqrt(np.mean(mesh.k1[inside] ** 2 + mesh.k2[inside] ** 2) / 2)
    e1 = np.sqrt(np.mean((k1 - half)[inside] ** 2))
    e2 = np.sqrt(np.mean((k2 + half)[inside] ** 2))
    return float(np.hypot(e1, e2) / scale)


# --- the rule -----------------------------------------------------------------------------------


def test_default_ring_count_grows_as_the_fourth_root_of_the_vertex_count():
    for estimator in SCALED_RING_ESTIMATORS:
        counts = [default_neighbourhood(estimator, n)[0] for n in (4, 500, 6_000, 7_000)]
        assert counts == [2, 2, 2, 3]
        assert default_neighbourhood(estimator, 100_000) == (4, None)
        assert default_neighbourhood(estimator, 10**6) == (8, None)
    # the threshold from 2 to 3 rings, from both sides: n^(1/4) / 4.5 = 2
    threshold = (2 * RING_SCALE_DIVISOR) ** 4
    assert default_neighbourhood("edge_tensor_literal", int(threshold))[0] == SCALED_MIN_RINGS
    assert default_neighbourhood("edge_tensor_literal", int(threshold) + 1)[0] == 3
    sizes = np.unique(np.geomspace(1, 10**8, 2000).astype(np.int64))
    counts = np.array([default_neighbourhood("edge_tensor_literal", int(n))[0] for n in sizes])
    assert np.all(np.diff(counts) >= 0)
    # at 4x the vertices (h halves) the patch k h always shrinks in length: k(4n) < 2 k(n)
    finer = np.array([default_neighbourhood("edge_tensor_literal", 4 * n)[0] for n in sizes])
    assert np.all(finer < 2 * counts)
    assert np.all(finer >= counts)


@pytest.mark.parametrize("estimator", EDGE_BALL_ESTIMATORS)
def test_default_ball_radius_grows_as_h_times_the_fourth_root_of_the_vertex_count(estimator):
    # the switch from the 2-ring to the ball, from both sides: 0.28 n^(1/4) = 2 at n = 2603.08
    assert EDGE_RADIUS_SCALE == 0.28 and EDGE_MIN_BALL == 2.0
    assert default_neighbourhood(estimator, 2603, 0.1) == (SCALED_MIN_RINGS, None)
    rings, radius = default_neighbourhood(estimator, 2604, 0.1)
    assert rings is None and radius == pytest.approx(0.2, rel=1e-3)
    assert default_neighbourhood(estimator, 12_800, 1.0)[1] == pytest.approx(2.978, abs=1e-3)
    assert default_neighbourhood(estimator, 100_000, 1.0)[1] == pytest.approx(4.979, abs=1e-3)
    assert default_neighbourhood(estimator, 10**6, 2.0)[1] == pytest.approx(17.71, abs=1e-2)
    # a length in, a length out: the radius follows the mean edge length
    assert default_neighbourhood(estimator, 10**5, 3e-9)[1] == pytest.approx(3e-9 * 4.979, 1e-3)
    for h in (None, 0.0, -1.0, float("nan"), float("inf")):  # no length: the 2-ring
        assert default_neighbourhood(estimator, 10**5, h) == (SCALED_MIN_RINGS, None)
    sizes = np.unique(np.geomspace(2604, 10**8, 500).astype(np.int64))
    radii = np.array([default_neighbourhood(estimator, int(n), 1.0)[1] for n in sizes])
    assert np.all(np.diff(radii) > 0)  # grows in edges ...
    finer = np.array([default_neighbourhood(estimator, 4 * int(n), 0.5)[1] for n in sizes])
    np.testing.assert_allclose(finer, radii / np.sqrt(2))  # ... and shrinks in length
    with pytest.raises(ValueError, match="n_vertices"):
        support_rings(estimator)
    assert support_rings(estimator, n_vertices=2603) == SCALED_MIN_RINGS
    assert support_rings(estimator, n_vertices=2604) is None


@pytest.mark.slow
@pytest.mark.parametrize("estimator", EDGE_BALL_ESTIMATORS)
def test_default_equals_the_explicit_ball(estimator):
    mesh = torus(80, 40, diagonal="alternate")  # 3200 vertices: a ball of 2.1 mean edges
    c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, principal=False)
    rings, radius = default_neighbourhood(estimator, mesh.n_vertices, c.mean_edge_length)
    assert rings is None and radius == pytest.approx(2.106 * c.mean_edge_length, rel=1e-3)
    default = _run(mesh, estimator)
    explicit = _run(mesh, estimator, radius=radius)
    np.testing.assert_array_equal(default[0], explicit[0])
    np.testing.assert_array_equal(default[1], explicit[1])


@pytest.mark.parametrize(
    ("estimator", "n_major", "rings"),
    [
        *[(name, 24, 2) for name in SCALED_RING_ESTIMATORS + EDGE_BALL_ESTIMATORS],
        # at 7200 vertices only the literal tensor's default is a k-ring (the others' a ball)
        *[pytest.param(name, 120, 3, marks=pytest.mark.slow) for name in SCALED_RING_ESTIMATORS],
    ],
)
def test_default_equals_the_explicit_ring_count(estimator, n_major, rings):
    mesh = torus(n_major, n_major // 2, jitter=0.3, seed=2)  # 288 or 7200 vertices
    assert default_neighbourhood(estimator, mesh.n_vertices) == (rings, None)
    default = _run(mesh, estimator)
    explicit = _run(mesh, estimator, rings=rings)
    np.testing.assert_array_equal(default[0], explicit[0])
    np.testing.assert_array_equal(default[1], explicit[1])
    one_ring = _run(mesh, estimator, rings=1)  # the former default, one argument away
    assert not np.array_equal(default[0], one_ring[0])
    assert support_rings(estimator, n_vertices=mesh.n_vertices) == rings


# --- convergence with the default ---------------------------------------------------------------


@pytest.mark.parametrize("family", CONVERGENCE_FAMILIES)
@pytest.mark.parametrize("estimator", EDGE_ESTIMATORS)
def test_default_converges(estimator, family):
    # measured (levels 0, 1): regular 0.30 -> 0.10, alternating 0.40 -> 0.24, jittered
    # 0.32 -> 0.13, icosphere 0.098 -> 0.032 (normal_cycle); edge_tensor alike
    coarse, fine = _errors(estimator, family, (0, 1))
    assert fine < 0.8 * coarse


@pytest.mark.slow
@pytest.mark.parametrize("family", CONVERGENCE_FAMILIES)
@pytest.mark.parametrize("estimator", EDGE_ESTIMATORS)
def test_default_converges_on_finer_meshes(estimator, family):
    # measured (levels 1, 2; 512 -> 2048 vertices): ratios 0.26-0.79, the largest on the
    # alternating-diagonal torus
    coarse, fine = _errors(estimator, family, (1, 2))
    assert fine < 0.85 * coarse


@pytest.mark.slow
@pytest.mark.parametrize("estimator", EDGE_ESTIMATORS)
@pytest.mark.parametrize("diagonal,jitter", [("alternate", 0.0), ("same", 0.3)])
def test_default_ball_on_tori_of_12800_and_51200_vertices(estimator, diagonal, jitter):
    # measured (k1, k2 RMS relative): alternating diagonals 0.024-0.026 -> 0.013-0.016,
    # jittered 0.020-0.025 -> 0.011-0.015; the former 3- and 4-ring defaults 0.097-0.102 and
    # 0.067-0.070 on the alternating-diagonal tori
    errors = []
    for n in (80, 160):
        mesh = torus(2 * n, n, diagonal=diagonal, jitter=jitter, seed=1)
        errors.append(max(rel_errors(mesh, *_run(mesh, estimator))))
    assert errors[0] <= 0.05
    assert errors[1] < 0.75 * errors[0]


def rel_errors(mesh, k1, k2):
    """RMS errors of k1 and of k2 over the RMS curvature (``bench/accuracy.py``)."""
    scale = np.sqrt(np.mean(mesh.k1**2 + mesh.k2**2) / 2)
    return (
        float(np.sqrt(np.mean((k1 - mesh.k1) ** 2)) / scale),
        float(np.sqrt(np.mean((k2 - mesh.k2) ** 2)) / scale),
    )


@pytest.mark.parametrize("estimator", EDGE_ESTIMATORS)
def test_the_one_ring_does_not_converge_on_valence_4_8_grids(estimator):
    # why the default grows: one ring stays at about 0.56 at every resolution
    coarse, fine = _errors(estimator, "alternating", (1, 2), rings=1)
    assert fine > 0.95 * coarse > 0.45


@pytest.mark.parametrize("family", CONVERGENCE_FAMILIES)
def test_literal_tensor_converges_to_its_traceless_limit(family):
    # sym(dn (x) t_e) is the shape operator turned by 90 degrees and symmetrised: eigenvalues
    # +-(k1 - k2) / 2. Against that limit its error falls; against the curvature it cannot.
    limit, curvature = [], []
    for level in (0, 1):
        mesh = convergence_meshes(family, level)
        k1, k2 = _run(mesh, "edge_tensor_literal")
        limit.append(_literal_limit_error(mesh, k1, k2))
        curvature.append(curvature_error(mesh, k1, k2))
    assert limit[1] < 0.8 * limit[0]
    assert curvature[1] <= curvature[0] + 1e-12
    assert curvature[1] > 0.5 * curvature[0]


def test_default_converges_on_a_jittered_saddle_with_a_boundary():
    errors = []
    for n in (11, 21):
        mesh = height_field("saddle", n, jitter=0.3)
        errors.append(curvature_error(mesh, *_run(mesh, "normal_cycle")))
    assert errors[1] < 0.8 * errors[0]


# --- invariances of the default -----------------------------------------------------------------


@pytest.mark.parametrize("estimator", SCALED_RING_ESTIMATORS + EDGE_BALL_ESTIMATORS)
@pytest.mark.parametrize("n_major", [48, pytest.param(80, marks=pytest.mark.slow)])
def test_default_scaled_by_7_3(estimator, n_major):
    mesh = torus(n_major, n_major // 2, diagonal="alternate")  # 1152: rings; 3200: a ball
    k1, k2 = _run(mesh, estimator)
    big = meshcurv.compute_curvatures(mesh.vertices * 7.3, mesh.faces, estimator=estimator)
    np.testing.assert_allclose(big.k1 * 7.3, k1, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(big.k2 * 7.3, k2, rtol=1e-10, atol=1e-12)
