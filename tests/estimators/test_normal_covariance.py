"""The normal-covariance estimator: its default ball, convergence, and the per-vertex patches.

Its default neighbourhood is the ball of radius ``RADIUS_SCALE * h * n^(1/4)``
(``meshcurv.estimators.default_neighbourhood``); ``rings=1`` is the one-ring it used before.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import CONVERGENCE_FAMILIES, convergence_meshes, curvature_error

import meshcurv
from meshcurv.config import RADIUS_SCALE
from meshcurv.estimators import curvature_tensors, default_neighbourhood
from meshcurv.estimators.neighbourhoods import (
    ball_neighbourhood,
    face_neighbourhood,
    ring_neighbourhood,
)
from meshcurv.estimators.normal_covariance import normal_covariance_tensor_kernel
from meshcurv.reference.meshes import height_field, torus
from meshcurv.stages.pipeline import MeshPipeline


def _run(mesh, **options):
    c = meshcurv.compute_curvatures(
        mesh.vertices, mesh.faces, estimator="normal_covariance", **options
    )
    return c.k1, c.k2


def _errors(family, levels, **options):
    out = []
    for level in levels:
        mesh = convergence_meshes(family, level)
        out.append(curvature_error(mesh, *_run(mesh, **options), unsigned=True))
    return out


def test_default_is_a_ball_that_grows_with_the_mesh():
    assert default_neighbourhood("normal_covariance", 10_000, 0.02) == (
        None,
        RADIUS_SCALE * 0.02 * 10.0,
    )
    # radius in mean edge lengths: 0.25 n^(1/4)
    assert default_neighbourhood("normal_covariance", 100_000, 1.0)[1] == pytest.approx(4.45, 1e-3)
    # no usable edge length (every edge of zero length): the one ring
    for h in (0.0, float("nan"), float("inf"), None):
        assert default_neighbourhood("normal_covariance", 1000, h) == (1, None)


def test_default_equals_the_explicit_radius():
    mesh = torus(48, 24, jitter=0.3, seed=2)
    h = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, principal=False).mean_edge_length
    radius = RADIUS_SCALE * h * mesh.n_vertices**0.25
    default = _run(mesh)
    explicit = _run(mesh, radius=radius)
    np.testing.assert_array_equal(default[0], explicit[0])
    np.testing.assert_array_equal(default[1], explicit[1])
    one_ring = _run(mesh, rings=1)  # the former default, one argument away
    assert not np.array_equal(default[0], one_ring[0])


@pytest.mark.parametrize("family", CONVERGENCE_FAMILIES)
def test_default_converges(family):
    # measured (levels 0, 1): regular 0.22 -> 0.082, alternating 0.20 -> 0.10, jittered
    # 0.25 -> 0.11, icosphere 0.073 -> 0.012
    coarse, fine = _errors(family, (0, 1))
    assert fine < 0.7 * coarse


@pytest.mark.slow
@pytest.mark.parametrize("family", CONVERGENCE_FAMILIES)
def test_default_converges_on_finer_meshes(family):
    # measured (levels 1, 2): ratios 0.33-0.56
    coarse, fine = _errors(family, (1, 2))
    assert fine < 0.7 * coarse


@pytest.mark.slow
def test_rings_do_not_converge_where_the_surface_is_a_saddle():
    # why the default is a ball: on the inner, saddle-shaped half of a regular torus the k-rings
    # are anisotropic, and Q M Q = S M S then has a solution other than |S| (measured: the
    # 3-ring stays at 0.23 at every resolution, the default ball falls 0.058 -> 0.029)
    rings = [curvature_error(m, *_run(m, rings=3), unsigned=True) for m in _tori()]
    ball = [curvature_error(m, *_run(m), unsigned=True) for m in _tori()]
    assert rings[1] > 0.9 * rings[0] > 0.18
    assert ball[1] < 0.6 * ball[0] < 0.05


def _tori():
    return torus(48, 24), torus(96, 48)


def test_default_converges_on_a_jittered_saddle_with_a_boundary():
    errors = []
    for n in (11, 21):
        mesh = height_field("saddle", n, jitter=0.3)
        errors.append(curvature_error(mesh, *_run(mesh), unsigned=True))
    assert errors[1] < 0.8 * errors[0]


# --- per-vertex patches equal the neighbourhood tables ------------------------------------------


@pytest.mark.parametrize(("rings", "radius"), [(1, None), (3, None), (None, 0.45), (None, 1.1)])
def test_patches_equal_the_tables(rings, radius):
    mesh = torus(24, 12, jitter=0.3, seed=4)
    p = MeshPipeline(mesh.vertices, mesh.faces)
    adj, g = p.adj, p.geometry
    if radius is None:
        ip, ix, inner = ring_neighbourhood(adj.vv_indptr, adj.vv_indices, rings)
    else:
        ip, ix = ball_neighbourhood(p.V, adj.vv_indptr, adj.vv_indices, radius)
        inner = ip[1:].copy()
    fp, fx = face_neighbourhood(adj.vf_indptr, adj.vf_indices, p.F.shape[0], ip, ix, inner)
    table = normal_covariance_tensor_kernel(
        p.V, p.F, g.normals, g.areas, g.degenerate, p.normals, fp, fx
    )
    patches = curvature_tensors(p, "normal_covariance", rings, radius)
    np.testing.assert_array_equal(patches, table)


# --- invariances of the default -----------------------------------------------------------------


def test_default_scaled_by_7_3():
    mesh = torus(48, 24, diagonal="alternate")
    k1, k2 = _run(mesh)
    big = meshcurv.compute_curvatures(
        mesh.vertices * 7.3, mesh.faces, estimator="normal_covariance"
    )
    np.testing.assert_allclose(big.k1 * 7.3, k1, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(big.k2 * 7.3, k2, rtol=1e-10, atol=1e-12)


def test_geodesic_neighbourhood_still_needs_an_explicit_radius():
    mesh = torus(16, 8)
    with pytest.raises(ValueError, match="give radius="):
        _run(mesh, neighbourhood="geodesic")
