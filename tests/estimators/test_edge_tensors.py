"""The edge-based tensors (normal cycle, normal jump, literal normal jump): default neighbourhood.

Their default k-ring grows with the mesh (``meshcurv.estimators.default_neighbourhood``), so
that their error falls under refinement on regular, alternating-diagonal, jittered and geodesic
meshes alike; ``rings=1`` is the one-ring they used before.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import CONVERGENCE_FAMILIES, convergence_meshes, curvature_error

import meshcurv
from meshcurv.config import RING_SCALE_DIVISOR, SCALED_MIN_RINGS
from meshcurv.estimators import (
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
    assert default_neighbourhood("normal_cycle", int(threshold))[0] == SCALED_MIN_RINGS
    assert default_neighbourhood("normal_cycle", int(threshold) + 1)[0] == 3
    sizes = np.unique(np.geomspace(1, 10**8, 2000).astype(np.int64))
    counts = np.array([default_neighbourhood("edge_tensor", int(n))[0] for n in sizes])
    assert np.all(np.diff(counts) >= 0)
    # at 4x the vertices (h halves) the patch k h always shrinks in length: k(4n) < 2 k(n)
    finer = np.array([default_neighbourhood("edge_tensor", 4 * int(n))[0] for n in sizes])
    assert np.all(finer < 2 * counts)
    assert np.all(finer >= counts)


@pytest.mark.parametrize(
    ("n_major", "rings"), [(24, 2), pytest.param(120, 3, marks=pytest.mark.slow)]
)
@pytest.mark.parametrize("estimator", SCALED_RING_ESTIMATORS)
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


@pytest.mark.parametrize("estimator", SCALED_RING_ESTIMATORS)
def test_default_scaled_by_7_3(estimator):
    mesh = torus(48, 24, diagonal="alternate")
    k1, k2 = _run(mesh, estimator)
    big = meshcurv.compute_curvatures(mesh.vertices * 7.3, mesh.faces, estimator=estimator)
    np.testing.assert_allclose(big.k1 * 7.3, k1, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(big.k2 * 7.3, k2, rtol=1e-10, atol=1e-12)
