"""Curvature-adaptive remeshing: the sizing field and the remesher."""

from pathlib import Path

import numpy as np
import pytest
from remesh_checks import (
    edge_lengths,
    euler_characteristic,
    is_closed_oriented_manifold,
    min_angles,
    point_segment_distance,
    point_triangle_distance,
)

import meshcurv
from meshcurv.applications.remesh import (
    crease_edges,
    limit_gradation,
    predicted_vertex_count,
    remesh,
    sizing_field,
    uniform_length,
)
from meshcurv.reference.meshes import ellipsoid, icosphere, torus

DATA = Path(__file__).resolve().parents[1] / "data" / "remesh"


def load(name):
    with np.load(DATA / f"{name}.npz") as z:
        return z["vertices"].astype(np.float64), z["faces"].astype(np.int64)


# --- the sizing field --------------------------------------------------------------------------


def test_sizing_on_a_sphere_is_sqrt_8_eps_r():
    s = icosphere(3, radius=2.0)
    for eps in (1e-4, 1e-3):
        sizes = sizing_field(s.vertices, s.faces, eps, max_length=10.0, min_length=1e-6)
        np.testing.assert_allclose(sizes, np.sqrt(8 * eps * 2.0), rtol=0.03)


def test_sizing_clamps():
    s = icosphere(3)
    lo = sizing_field(s.vertices, s.faces, 1e-8, min_length=0.05)
    np.testing.assert_allclose(lo, 0.05)
    hi = sizing_field(s.vertices, s.faces, 10.0, max_length=0.3)
    np.testing.assert_allclose(hi, 0.3)


def test_sizing_monotone_in_tolerance():
    e = ellipsoid(3, (4.0, 1.0, 1.0))
    previous = None
    for eps in (1e-4, 1e-3, 1e-2):
        sizes = sizing_field(e.vertices, e.faces, eps)
        if previous is not None:
            assert np.all(sizes >= previous - 1e-15)
        previous = sizes


@pytest.mark.parametrize("g", [0.1, 0.5])
def test_gradation_limit_holds_on_every_edge(g):
    e = ellipsoid(3, (8.0, 2.0, 1.0))
    sizes = sizing_field(e.vertices, e.faces, 1e-4, gradation=g, min_length=1e-3)
    E, length = edge_lengths(e.vertices, e.faces)
    a, b = sizes[E[:, 0]], sizes[E[:, 1]]
    assert np.all(np.abs(a - b) <= g * length * (1 + 1e-12))
    raw = sizing_field(e.vertices, e.faces, 1e-4, gradation=1e9, min_length=1e-3)
    assert np.all(sizes <= raw + 1e-15)


def test_limit_gradation_kernel_lowers_neighbours_only():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]])
    indptr = np.array([0, 1, 3, 4])
    indices = np.array([1, 0, 2, 1])
    out = limit_gradation(V, indptr, indices, np.array([0.1, 5.0, 5.0]), 0.5)
    np.testing.assert_allclose(out, [0.1, 0.6, 1.1])


def test_limit_gradation_is_the_lipschitz_envelope_at_any_edge_length():
    """The largest field below the sizes with slope g along edges: min_j (s_j + g d(i, j)), d the
    shortest path along edges (Dijkstra), on a jittered mesh whose edges are far from length
    1 (where a length and its square would agree)."""
    import scipy.sparse
    import scipy.sparse.csgraph

    t = torus(16, 8, major_radius=0.6, minor_radius=0.2, jitter=0.3, seed=2)
    V = t.vertices
    adj = meshcurv.build_adjacency(t.faces, len(V))
    rows = np.repeat(np.arange(len(V)), np.diff(adj.vv_indptr))
    d = np.linalg.norm(V[rows] - V[adj.vv_indices], axis=1)
    assert d.max() < 0.5
    sizes = np.random.default_rng(1).uniform(0.05, 1.0, len(V))
    graph = scipy.sparse.csr_matrix((d, adj.vv_indices, adj.vv_indptr), shape=(len(V),) * 2)
    D = scipy.sparse.csgraph.dijkstra(graph, directed=False)
    for g in (0.3, 2.0):
        expected = np.min(sizes[:, None] + g * D, axis=0)
        got = limit_gradation(V, adj.vv_indptr, adj.vv_indices, sizes, g)
        np.testing.assert_allclose(got, expected, rtol=1e-12)


@pytest.mark.slow
def test_target_count_is_met_within_15_percent():
    e = ellipsoid(4, (4.0, 1.0, 1.0))
    sizes = sizing_field(e.vertices, e.faces, vertices_target=1500)
    assert predicted_vertex_count(e.vertices, e.faces, sizes) == pytest.approx(1500, rel=0.01)
    r = remesh(e.vertices, e.faces, vertices_target=1500)
    assert r.n_vertices == pytest.approx(1500, rel=0.15)
    u = remesh(e.vertices, e.faces, vertices_target=1500, uniform=True)
    assert u.n_vertices == pytest.approx(1500, rel=0.15)


# --- the remesher ------------------------------------------------------------------------------


def check_remesh(V, F, r, chi):
    W, G = r.vertices, r.faces
    assert is_closed_oriented_manifold(W, G)
    assert euler_characteristic(W, G) == chi
    angles = min_angles(W, G)
    assert np.all(angles > 1.0)
    assert np.mean(angles < 25) <= 0.01
    # vertices on the input surface (a few hundred of them: the check is brute force)
    sample = W[:: max(1, W.shape[0] // 300)]
    assert point_triangle_distance(sample, V, F).max() < 1e-9 * np.ptp(V)
    # orientation kept: the signed volume has the input's sign
    vol = np.einsum("ij,ij->i", W[G[:, 0]], np.cross(W[G[:, 1]], W[G[:, 2]])).sum()
    vol_in = np.einsum("ij,ij->i", V[F[:, 0]], np.cross(V[F[:, 1]], V[F[:, 2]])).sum()
    assert vol * vol_in > 0


def test_uniform_sphere_small():
    """The plain-Python pass runs this one: a small sphere, few iterations."""
    s = icosphere(1)
    r = remesh(s.vertices, s.faces, target_length=0.35, iterations=3)
    check_remesh(s.vertices, s.faces, r, 2)


@pytest.mark.slow
def test_uniform_sphere_edges_within_split_and_collapse_bounds():
    s = icosphere(3)
    r = remesh(s.vertices, s.faces, target_length=0.1)
    check_remesh(s.vertices, s.faces, r, 2)
    _, length = edge_lengths(r.vertices, r.faces)
    ratio = length / 0.1
    assert np.mean((ratio >= 0.8) & (ratio <= 4 / 3)) >= 0.95
    np.testing.assert_allclose(r.target_length, 0.1)


@pytest.mark.slow
def test_uniform_torus_keeps_genus_one():
    t = torus(60, 30)
    r = remesh(t.vertices, t.faces, target_length=0.15)
    check_remesh(t.vertices, t.faces, r, 0)


@pytest.mark.slow
def test_adaptive_edges_shorter_at_ellipsoid_tips():
    e = ellipsoid(4, (4.0, 1.0, 1.0))
    r = remesh(e.vertices, e.faces, vertices_target=2000)
    check_remesh(e.vertices, e.faces, r, 2)
    E, length = edge_lengths(r.vertices, r.faces)
    x = np.abs(r.vertices[E, 0].mean(axis=1))
    tips, middle = length[x > 3.6].mean(), length[x < 1.0].mean()
    # k = max(|k1|, |k2|) is 4 at the tip, 1 around the middle: lengths 1/2 at the tip point,
    # and less contrast over the caps |x| > 3.6 and through the gradation limit
    assert tips < 0.75 * middle
    _, l2 = edge_lengths(r.vertices, r.faces)
    t = 0.5 * (r.target_length[E[:, 0]] + r.target_length[E[:, 1]])
    assert np.mean((l2 / t >= 0.8) & (l2 / t <= 4 / 3)) >= 0.9


@pytest.mark.slow
def test_cad_part_creases_are_kept():
    V, F = load("fandisk")
    diagonal = np.linalg.norm(np.ptp(V, axis=0))
    E = crease_edges(V, F)
    for kwargs in ({"vertices_target": 5000}, {"vertices_target": 5000, "uniform": True}):
        r = remesh(V, F, **kwargs)
        check_remesh(V, F, r, 2)
        out = np.unique(crease_edges(r.vertices, r.faces))
        d = point_segment_distance(r.vertices[out], V[E[:, 0]], V[E[:, 1]])
        assert d.max() <= 1e-3 * diagonal
        on_line = np.flatnonzero(r.vertex_type >= 1)
        d = point_segment_distance(r.vertices[on_line], V[E[:, 0]], V[E[:, 1]])
        assert d.max() <= 1e-9 * diagonal


def test_crease_lines_of_a_coarse_torus_are_kept():
    """A torus of 8 segments around its tube has 45-degree creases along 8 circles: remeshed
    (also as plain Python: small), crease vertices slide along those lines and stay on them."""
    t = torus(24, 8)
    V, F = t.vertices, t.faces
    diagonal = np.linalg.norm(np.ptp(V, axis=0))
    E = crease_edges(V, F)
    assert len(E) == 24 * 8  # every edge along the tube's rings is a crease
    r = remesh(V, F, vertices_target=300, iterations=2)
    assert is_closed_oriented_manifold(r.vertices, r.faces)
    assert euler_characteristic(r.vertices, r.faces) == 0
    on_line = np.flatnonzero(r.vertex_type >= 1)
    assert on_line.size > 0
    d = point_segment_distance(r.vertices[on_line], V[E[:, 0]], V[E[:, 1]])
    assert d.max() <= 1e-9 * diagonal


@pytest.mark.slow
def test_scan_with_boundary():
    V, F = load("bunny")
    r = remesh(V, F, vertices_target=6000, feature_angle=None)
    W, G = r.vertices, r.faces
    assert np.mean(min_angles(W, G) < 25) <= 0.01
    assert euler_characteristic(W, G) == euler_characteristic(V, F)
    assert point_triangle_distance(W[::20], V, F).max() < 1e-9 * np.ptp(V)


def test_deterministic():
    s = icosphere(1)
    a = remesh(s.vertices, s.faces, target_length=0.4, iterations=2)
    b = remesh(s.vertices, s.faces, target_length=0.4, iterations=2)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.faces, b.faces)


def test_zero_iterations_is_the_input():
    s = icosphere(1)
    r = remesh(s.vertices, s.faces, target_length=0.4, iterations=0)
    np.testing.assert_array_equal(r.vertices, s.vertices)
    np.testing.assert_array_equal(r.faces, s.faces)


def test_uniform_length_formula():
    s = icosphere(3)
    area = 4 * np.pi
    L = uniform_length(s.vertices, s.faces, 1000)
    density = meshcurv.applications.remesh.VERTEX_DENSITY
    assert L == pytest.approx(np.sqrt(density * area / 1000), rel=0.01)


# --- bad input ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"tolerance": -1.0}, "tolerance must be a positive number"),
        ({"tolerance": 1e-3, "vertices_target": 100}, "at most one of tolerance"),
        ({"vertices_target": 2}, "vertices_target must be an integer >= 4"),
        ({"feature_angle": 200}, "feature_angle must be in degrees"),
        ({"iterations": -1}, "iterations must be a non-negative integer"),
        ({"sizes": [1.0, 2.0]}, r"sizes must have shape \(42,\)"),
        ({"target_length": 0.0}, "target_length must be a positive number"),
        ({"min_length": 2.0, "max_length": 1.0}, "min_length must not exceed max_length"),
    ],
)
def test_bad_arguments(kwargs, match):
    s = icosphere(1)
    with pytest.raises(ValueError, match=match):
        remesh(s.vertices, s.faces, **kwargs)


def test_sizing_needs_one_of_tolerance_and_count():
    s = icosphere(1)
    with pytest.raises(ValueError, match="exactly one of tolerance"):
        sizing_field(s.vertices, s.faces)


def test_non_manifold_edge_is_refused():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]])
    F = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    with pytest.raises(ValueError, match="faces must form an oriented manifold"):
        remesh(V, F, target_length=0.5)


def test_unreferenced_vertex_is_refused():
    s = icosphere(1)
    V = np.vstack([s.vertices, [[5.0, 5, 5]]])
    with pytest.raises(ValueError, match="vertices must all belong to a face"):
        remesh(V, s.faces, target_length=0.5)


def test_meshcurv_remesh_is_the_application_module():
    import meshcurv.remesh

    import meshcurv.applications.remesh as module

    assert meshcurv.remesh is module
    from meshcurv.remesh import sizing_field as f

    assert f is module.sizing_field


def test_closest_point_on_a_triangle_against_a_dense_sample():
    """closest_on_triangle: the barycentric point it returns is where it says, at the distance
    it says, and no point of a dense barycentric sample of the triangle is closer."""
    from meshcurv.applications.remesh_surface import closest_on_triangle

    rng = np.random.default_rng(4)
    A, B, C = np.array([0.0, 0.0, 0.0]), np.array([2.0, 0.0, 0.0]), np.array([0.5, 1.5, 0.3])
    k = 120
    i, j = np.meshgrid(np.arange(k + 1), np.arange(k + 1), indexing="ij")
    keep = i + j <= k
    s, t = i[keep] / k, j[keep] / k
    sample = A + s[:, None] * (B - A) + t[:, None] * (C - A)
    points = np.vstack([rng.normal(0.7, 1.5, (200, 3)),  # all around: each edge and corner
                        A + [[-1.0, -1.0, 0.0]], (B + C) / 2 + [[1.0, 1.0, 0.0]]])  # fmt: skip
    for x in points:
        u, v, w, d2 = closest_on_triangle(x[0], x[1], x[2], A, B, C)
        assert min(u, v, w) >= -1e-12 and abs(u + v + w - 1.0) < 1e-12
        foot = u * A + v * B + w * C
        assert np.sum((foot - x) ** 2) == pytest.approx(d2, rel=1e-9, abs=1e-12)
        assert d2 <= np.min(np.sum((sample - x) ** 2, axis=1)) + 1e-12
