"""Neighbourhoods, smoothing, noise, invariance and input checks of meshcurv.estimators."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse
import scipy.sparse.csgraph
from hypothesis import given
from hypothesis import strategies as st

import meshcurv
from meshcurv import principal_curvatures
from meshcurv.estimators import ESTIMATORS, curvature_tensors
from meshcurv.estimators.neighbourhoods import (
    ball_neighbourhood,
    edge_neighbourhood,
    ring_neighbourhood,
    segment_fraction_in_ball,
)
from meshcurv.estimators.tensor import tensor_principal_kernel
from meshcurv.mesh import flags
from meshcurv.reference import meshes
from meshcurv.reference.meshes import icosphere, torus
from meshcurv.stages.geometry import mean_edge_length_kernel
from meshcurv.stages.pipeline import MeshPipeline

SMALL_TORUS = torus(16, 8, jitter=0.2, seed=3)


def _graph(mesh):
    adj = meshcurv.build_adjacency(mesh.faces, mesh.n_vertices)
    rows = np.repeat(np.arange(mesh.n_vertices), np.diff(adj.vv_indptr))
    A = scipy.sparse.csr_matrix(
        (np.ones(rows.size), (rows, adj.vv_indices)), shape=(mesh.n_vertices,) * 2
    )
    return adj, A


# --- neighbourhoods --------------------------------------------------------------------------


@pytest.mark.parametrize("rings", [1, 2, 3])
def test_ring_neighbourhood_matches_graph_distances(rings):
    mesh = SMALL_TORUS
    adj, A = _graph(mesh)
    hops = scipy.sparse.csgraph.shortest_path(A, unweighted=True)
    indptr, indices, inner_end = ring_neighbourhood(adj.vv_indptr, adj.vv_indices, rings)
    for v in range(mesh.n_vertices):
        members = indices[indptr[v] : indptr[v + 1]]
        assert members[0] == v
        assert sorted(members) == sorted(np.flatnonzero(hops[v] <= rings))
        inner = indices[indptr[v] : inner_end[v]]
        assert sorted(inner) == sorted(np.flatnonzero(hops[v] <= rings - 1))
        assert np.all(np.diff(hops[v, members]) >= 0)  # breadth-first order


def test_ball_neighbourhood_is_the_connected_part_inside_the_ball():
    mesh = SMALL_TORUS
    adj, A = _graph(mesh)
    V = mesh.vertices
    radius = 1.3
    indptr, indices = ball_neighbourhood(V, adj.vv_indptr, adj.vv_indices, radius)
    for v in range(0, mesh.n_vertices, 7):
        inside = np.linalg.norm(V - V[v], axis=1) <= radius
        sub = A[inside][:, inside]
        _, labels = scipy.sparse.csgraph.connected_components(sub, directed=False)
        ids = np.flatnonzero(inside)
        expected = ids[labels == labels[np.searchsorted(ids, v)]]
        members = indices[indptr[v] : indptr[v + 1]]
        assert members[0] == v
        assert sorted(members) == sorted(expected)


def test_segment_fraction_in_ball():
    # segment from (-2, 0, 0) to (2, 0, 0), unit ball at the origin: half of it inside
    assert segment_fraction_in_ball(-2, 0, 0, 2, 0, 0, 0, 0, 0, 1.0) == pytest.approx(0.5)
    assert segment_fraction_in_ball(0, 0, 0, 0.5, 0, 0, 0, 0, 0, 1.0) == pytest.approx(1.0)
    assert segment_fraction_in_ball(0, 2, 0, 1, 2, 0, 0, 0, 0, 1.0) == 0.0
    # from the centre to (0, 0, 4): a quarter inside
    assert segment_fraction_in_ball(0, 0, 0, 0, 0, 4, 0, 0, 0, 1.0) == pytest.approx(0.25)


def test_one_ring_edges_are_the_edges_at_the_vertex():
    mesh = SMALL_TORUS
    adj = meshcurv.build_adjacency(mesh.faces, mesh.n_vertices)
    nb = ring_neighbourhood(adj.vv_indptr, adj.vv_indices, 1)
    e_indptr, e_indices, e_weight = edge_neighbourhood(
        mesh.vertices, adj.vv_indptr, adj.vv_indices, adj.vv_edge, adj.edges, *nb, -1.0
    )
    assert np.all(e_weight == 1.0)
    for v in range(mesh.n_vertices):
        expected = np.flatnonzero((adj.edges == v).any(axis=1))
        assert sorted(e_indices[e_indptr[v] : e_indptr[v + 1]]) == list(expected)


# --- invariance ----------------------------------------------------------------------------


def _rotation(angles):
    a, b, c = angles
    Rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    Ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    Rx = np.array([[1, 0, 0], [0, np.cos(c), -np.sin(c)], [0, np.sin(c), np.cos(c)]])
    return Rz @ Ry @ Rx


OPTIONS = [dict(), dict(rings=2), dict(radius=1.8), dict(smooth_iterations=1)]  # h = 1.12


@given(
    estimator=st.sampled_from(ESTIMATORS),
    options=st.sampled_from(OPTIONS),
    angles=st.tuples(*(st.floats(-np.pi, np.pi) for _ in range(3))),
    log_scale=st.floats(-3.0, 3.0),
)
def test_rotation_and_scale_invariance(estimator, options, angles, log_scale):
    mesh = SMALL_TORUS
    s = float(np.exp(log_scale))
    R = _rotation(angles)
    k1, k2, d1, d2 = principal_curvatures(mesh.vertices, mesh.faces, estimator=estimator, **options)
    scaled = dict(options)
    if "radius" in scaled:
        scaled["radius"] = scaled["radius"] * s
    V = s * mesh.vertices @ R.T
    r1, r2, e1, e2 = principal_curvatures(V, mesh.faces, estimator=estimator, **scaled)
    assert np.all(np.isfinite(k1))
    assert np.allclose(s * r1, k1, rtol=1e-7, atol=1e-9 * np.max(np.abs(k1)))
    assert np.allclose(s * r2, k2, rtol=1e-7, atol=1e-9 * np.max(np.abs(k1)))
    distinct = np.abs(k1 - k2) > 1e-3 * np.max(np.abs(k1))
    cos1 = np.abs(np.sum(e1 * (d1 @ R.T), axis=1))
    assert np.allclose(cos1[distinct], 1.0, atol=1e-6)


# --- smoothing -----------------------------------------------------------------------------


def test_smoothing_keeps_a_sphere_exact_and_is_frame_transported():
    # the normal-cycle tensor of a regular-ish icosphere is ~ I / r; transported averaging of
    # isotropic tensors must stay isotropic with the same trace
    mesh = icosphere(2, radius=2.0)
    plain = principal_curvatures(mesh.vertices, mesh.faces, estimator="normal_cycle")
    smooth = principal_curvatures(
        mesh.vertices, mesh.faces, estimator="normal_cycle", smooth_iterations=3
    )
    assert abs(np.mean(smooth[0] + smooth[1]) - np.mean(plain[0] + plain[1])) < 0.01
    assert np.std(smooth[0] - smooth[1]) < np.std(plain[0] - plain[1])
    # an exactly constant field (lsq with Max normals is exact on a sphere) is a fixed point
    k1, k2, _, _ = principal_curvatures(
        mesh.vertices, mesh.faces, estimator="lsq", smooth_iterations=4
    )
    assert np.allclose(k1, 0.5, rtol=1e-10) and np.allclose(k2, 0.5, rtol=1e-10)


def test_smoothing_with_a_different_tensor_frame_is_the_same():
    # transport makes the result independent of the tangent frames: rotating the whole mesh
    # changes every frame non-uniformly, yet smoothed curvatures rotate along
    mesh = SMALL_TORUS
    R = _rotation((0.3, -1.1, 2.0))
    a = principal_curvatures(mesh.vertices, mesh.faces, estimator="quadric", smooth_iterations=2)
    b = principal_curvatures(
        mesh.vertices @ R.T, mesh.faces, estimator="quadric", smooth_iterations=2
    )
    assert np.allclose(a[0], b[0], rtol=1e-8) and np.allclose(a[1], b[1], rtol=1e-8)


# --- noise: neighbourhood size trades resolution for robustness ------------------------------


def _noisy_torus(noise, seed=7):
    mesh = torus(48, 24)
    m = MeshPipeline(mesh.vertices, mesh.faces, None, "angle")
    h = float(mean_edge_length_kernel(mesh.vertices, m.adj.vv_indptr, m.adj.vv_indices))
    z = np.random.default_rng(seed).standard_normal(mesh.n_vertices)
    return mesh, mesh.vertices + (noise * h * z)[:, None] * m.normals, h


def _rms(mesh, k1, k2):
    scale = np.sqrt(np.mean(mesh.k1**2 + mesh.k2**2) / 2)
    return float(np.sqrt(np.mean((k1 - mesh.k1) ** 2 + (k2 - mesh.k2) ** 2) / 2) / scale)


@pytest.mark.slow  # about 30 s as plain Python
@pytest.mark.parametrize("estimator", ["lsq", "normal_cycle", "edge_tensor", "quadric"])
def test_larger_neighbourhoods_trade_resolution_for_robustness(estimator):
    # measured (rings=1, rings=3, radius=2h): clean 0.005-0.01, 0.06-0.10, 0.02-0.11;
    # 5% noise: 0.14-0.73, 0.07-0.15, 0.04-0.20
    results = {}
    for noise in (0.0, 0.01, 0.05):
        mesh, V, h = _noisy_torus(noise)
        results[noise] = [
            _rms(mesh, *principal_curvatures(V, mesh.faces, estimator=estimator, **o)[:2])
            for o in (dict(rings=1), dict(rings=3), dict(radius=2 * h))
        ]
    clean, light, heavy = results[0.0], results[0.01], results[0.05]
    assert clean[0] < 0.015 and clean[0] < clean[1] and clean[0] < clean[2]  # resolution
    assert heavy[1] < 0.6 * heavy[0] and heavy[2] < 0.6 * heavy[0]  # robustness
    assert light[0] <= heavy[0]


@pytest.mark.parametrize("estimator", ["lsq", "normal_cycle", "quadric"])
def test_smoothing_reduces_noise(estimator):
    mesh, V, _ = _noisy_torus(0.05)
    rings = dict(rings=1)
    raw = _rms(mesh, *principal_curvatures(V, mesh.faces, estimator=estimator, **rings)[:2])
    smooth = _rms(
        mesh,
        *principal_curvatures(V, mesh.faces, estimator=estimator, smooth_iterations=3, **rings)[:2],
    )
    assert smooth < 0.4 * raw


# --- API -----------------------------------------------------------------------------------


def test_explicit_lsq_is_the_pipeline_fit_and_the_default_is_the_jet():
    mesh = SMALL_TORUS
    default = meshcurv.compute_curvatures(mesh.vertices, mesh.faces)
    jet = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, estimator="jet", rings=3)
    lsq = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, estimator="lsq")
    explicit = meshcurv.compute_curvatures(
        mesh.vertices, mesh.faces, estimator="lsq", rings=1, smooth_iterations=0
    )
    direct = MeshPipeline(mesh.vertices, mesh.faces, None, "angle").principal()
    for name, ref in zip(("k1", "k2", "dir1", "dir2"), direct[:4], strict=True):
        assert np.array_equal(getattr(lsq, name), ref)
        assert np.array_equal(getattr(explicit, name), ref)
        assert np.array_equal(getattr(default, name), getattr(jet, name))


def test_tensor_path_reproduces_the_lsq_fit():
    mesh = SMALL_TORUS
    m = MeshPipeline(mesh.vertices, mesh.faces, None, "angle")
    k1, k2, d1, _, _ = m.principal()
    t1, t2, e1, _, _ = tensor_principal_kernel(curvature_tensors(m, "lsq", 1, None), m.normals)
    assert np.allclose(t1, k1, rtol=1e-12) and np.allclose(t2, k2, rtol=1e-12)
    assert np.allclose(np.abs(np.sum(d1 * e1, axis=1)), 1.0)


@pytest.mark.parametrize("estimator", ESTIMATORS)
def test_compute_curvatures_accepts_every_estimator(estimator):
    mesh = SMALL_TORUS
    c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, estimator=estimator)
    assert np.all(np.isfinite(c.k1)) and np.all(c.k1 >= c.k2)
    assert np.allclose(np.sum(c.dir1 * c.normals, axis=1), 0.0, atol=1e-12)
    assert not np.any(c.flags & flags.FIT_FALLBACK)


def test_too_few_neighbours_fall_back_with_a_flag():
    # a tetrahedron: every vertex has 3 neighbours, the 5-term quadric is under-determined
    V = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, -1.0, 0.0]])
    F = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]])
    c = meshcurv.compute_curvatures(V, F, estimator="quadric")
    assert np.all(np.isnan(c.k1)) and np.all(c.flags & flags.FIT_FALLBACK)
    assert np.allclose(np.linalg.norm(c.dir1, axis=1), 1.0)


def test_inputs_are_not_modified():
    mesh = SMALL_TORUS
    V = mesh.vertices.copy()
    F = mesh.faces.copy()
    for estimator in ESTIMATORS:
        principal_curvatures(V, F, estimator=estimator, radius=1.0, smooth_iterations=1)
    assert np.array_equal(V, mesh.vertices) and np.array_equal(F, mesh.faces)


@pytest.mark.parametrize(
    ("options", "error", "message"),
    [
        (dict(estimator="normal-cycle"), ValueError, "estimator must be one of"),
        (dict(estimator=3), TypeError, "estimator must be a string"),
        (dict(rings=0), ValueError, "rings must be >= 1"),
        (dict(rings=1.5), TypeError, "rings must be a positive integer"),
        (dict(rings=True), TypeError, "rings must be a positive integer"),
        (dict(rings=2, radius=1.0), ValueError, "at most one of rings= and radius="),
        (dict(radius=-1.0), ValueError, "radius must be a positive finite length"),
        (dict(radius=float("nan")), ValueError, "radius must be a positive finite length"),
        (dict(radius="1"), TypeError, "radius must be a positive number"),
        (dict(smooth_iterations=-1), ValueError, "smooth_iterations must be >= 0"),
        (dict(smooth_iterations=1.0), TypeError, "smooth_iterations must be a non-negative"),
    ],
)
def test_bad_options_name_the_argument(options, error, message):
    mesh = SMALL_TORUS
    with pytest.raises(error, match=message):
        meshcurv.compute_curvatures(mesh.vertices, mesh.faces, **options)


def test_bad_estimator_is_rejected_even_without_the_principal_stage():
    mesh = meshes.torus(8, 6)
    with pytest.raises(ValueError, match="estimator must be one of"):
        meshcurv.compute_curvatures(mesh.vertices, mesh.faces, principal=False, estimator="bogus")


def test_huge_ring_counts_and_smoothing_steps_end_quickly_or_are_refused():
    s = meshes.icosphere(1)
    wide = meshcurv.compute_curvatures(s.vertices, s.faces, rings=2**31 - 1)  # clamped to n
    whole = meshcurv.compute_curvatures(s.vertices, s.faces, rings=len(s.vertices))
    np.testing.assert_array_equal(wide.k1, whole.k1)
    with pytest.raises(ValueError, match="smooth_iterations must be at most"):
        meshcurv.compute_curvatures(s.vertices, s.faces, smooth_iterations=10**30)
    meshcurv.compute_curvatures(s.vertices, s.faces, smooth_iterations=3)  # below: accepted
