"""Geodesic distance: heat method against great circles, edge Dijkstra, geodesic balls."""

import numpy as np
import pytest
import scipy.sparse.linalg

import meshcurv
from meshcurv.applications import geodesic
from meshcurv.applications.geodesic import HeatGeodesics, edge_distance, geodesic_ball
from meshcurv.reference.meshes import height_field, icosphere, two_spheres


def triangulated_cylinder(n_around, n_rings, radius=1.0):
    """Open cylinder with every other ring turned by half a cell: near-equilateral triangles."""
    dz = (2 * np.pi * radius / n_around) * np.sqrt(3) / 2
    j, i = np.meshgrid(np.arange(n_rings), np.arange(n_around), indexing="ij")
    phi = 2 * np.pi * (i + 0.5 * (j % 2)) / n_around
    z = (j - (n_rings - 1) / 2) * dz
    V = np.stack([radius * np.cos(phi), radius * np.sin(phi), z], -1).reshape(-1, 3)
    jj, ii = (
        a.ravel() for a in np.meshgrid(np.arange(n_rings - 1), np.arange(n_around), indexing="ij")
    )
    a, b = jj * n_around + ii, jj * n_around + (ii + 1) % n_around
    c, d = a + n_around, b + n_around
    even = (jj % 2 == 0)[:, None]
    t1 = np.where(even, np.stack([a, b, c], 1), np.stack([a, b, d], 1))
    t2 = np.where(even, np.stack([b, d, c], 1), np.stack([a, d, c], 1))
    return V, np.concatenate([t1, t2])


def cylinder_distance(V, src, radius=1.0):
    phi = np.arctan2(V[:, 1], V[:, 0])
    dphi = np.abs(np.angle(np.exp(1j * (phi - phi[src]))))
    return np.hypot(radius * dphi, V[:, 2] - V[src, 2])


def great_circle(V, src, radius=1.0):
    u = V / np.linalg.norm(V, axis=1, keepdims=True)
    return radius * np.arccos(np.clip(u @ u[src], -1.0, 1.0))


def check_within_one_percent(d, true):
    err = np.abs(d - true)
    far = true > 0
    assert err.max() < 0.01 * true.max()  # worst vertex: 1% of the largest distance
    assert np.mean(err[far] / true[far]) < 0.01  # mean relative error 1%


def test_heat_sphere_small():
    s = icosphere(4, radius=2.0)
    d = HeatGeodesics(s.vertices, s.faces).distance(7)
    true = great_circle(s.vertices, 7, 2.0)
    assert d[7] == pytest.approx(0.0, abs=1e-12)
    assert np.abs(d - true).max() < 0.03 * true.max()


@pytest.mark.slow
def test_heat_sphere_40k_within_one_percent():
    s = icosphere(6)  # 40962 vertices
    check_within_one_percent(
        HeatGeodesics(s.vertices, s.faces).distance(0), great_circle(s.vertices, 0)
    )


@pytest.mark.slow
def test_heat_cylinder_40k_within_one_percent():
    V, F = triangulated_cylinder(220, 186)  # 40920 vertices
    src = 93 * 220
    check_within_one_percent(HeatGeodesics(V, F).distance(src), cylinder_distance(V, src))


def test_heat_cylinder_small_and_average_boundary():
    V, F = triangulated_cylinder(60, 50)
    src = 25 * 60
    true = cylinder_distance(V, src)
    for boundary in ("neumann", "average"):
        d = HeatGeodesics(V, F, boundary=boundary).distance(src)
        assert np.abs(d - true).max() < 0.03 * true.max()


def test_factorisations_are_reused(monkeypatch):
    calls = []
    real = scipy.sparse.linalg.splu
    monkeypatch.setattr(
        scipy.sparse.linalg, "splu", lambda *a, **k: calls.append(1) or real(*a, **k)
    )
    s = icosphere(3)
    heat = HeatGeodesics(s.vertices, s.faces)
    assert len(calls) == 2  # heat step and Poisson step
    for v in range(10):
        heat.distance(v)
    assert len(calls) == 2


def test_function_equals_class_and_default_pinned():
    s = icosphere(3)
    d = geodesic.distance(s.vertices, s.faces, [3])
    np.testing.assert_array_equal(d, HeatGeodesics(s.vertices, s.faces).distance(3))
    explicit = geodesic.distance(s.vertices, s.faces, [3], time_factor=1.0, boundary="neumann")
    np.testing.assert_array_equal(d, explicit)


def test_several_sources_is_distance_to_nearest():
    s = icosphere(4)
    heat = HeatGeodesics(s.vertices, s.faces)
    both = heat.distance([0, 100])
    nearest = np.minimum(great_circle(s.vertices, 0), great_circle(s.vertices, 100))
    assert np.abs(both - nearest).max() < 0.03 * np.pi  # worst on the kink between the two
    assert np.abs(both - nearest).mean() < 0.02


def test_component_without_source_is_inf():
    m = two_spheres(2)
    d = HeatGeodesics(m.vertices, m.faces).distance(0)
    half = m.n_vertices // 2
    assert np.isfinite(d[:half]).all() and np.isinf(d[half:]).all()


def test_isolated_vertex_gets_inf():
    s = icosphere(2)
    V = np.vstack([s.vertices, [[5.0, 5.0, 5.0]]])
    d = HeatGeodesics(V, s.faces).distance(0)
    assert np.isinf(d[-1]) and np.isfinite(d[:-1]).all()


@pytest.mark.parametrize(
    "sources, match",
    [([], "non-empty"), ([0.5], "vertex index"), ([-1], r"\[0, "), ([10**6], r"\[0, ")],
)
def test_bad_sources(sources, match):
    s = icosphere(1)
    with pytest.raises(ValueError, match=match):
        HeatGeodesics(s.vertices, s.faces).distance(sources)


def test_bad_options():
    s = icosphere(1)
    with pytest.raises(ValueError, match="time_factor"):
        HeatGeodesics(s.vertices, s.faces, time_factor=0.0)
    with pytest.raises(TypeError, match="time_factor"):
        HeatGeodesics(s.vertices, s.faces, time_factor="1")
    with pytest.raises(ValueError, match="boundary"):
        HeatGeodesics(s.vertices, s.faces, boundary="dirichlet")


def test_edge_distance_exact_on_edges_and_limited():
    V = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    F = [[0, 1, 2], [0, 2, 3]]
    np.testing.assert_allclose(edge_distance(V, F, 1), [1, 0, 1, 2])  # 1 -> 3 has no edge
    np.testing.assert_allclose(edge_distance(V, F, 0), [0, 1, np.sqrt(2), 1])
    d = edge_distance(V, F, 1, max_distance=1.2)
    assert np.isinf(d[3]) and d[0] == 1.0
    with pytest.raises(ValueError, match="sources"):
        edge_distance(V, F, 4)


def test_edge_distance_bounds_geodesic_from_above():
    h = height_field("bowl", n=15, jitter=0.3)
    V = h.vertices.copy()
    V[:, 2] = 0.0  # a plane: the geodesic distance of the mesh is the straight line
    d = edge_distance(V, h.faces, 0)
    true = np.linalg.norm(V - V[0], axis=1)
    assert (d >= true - 1e-12).all() and (d <= 1.5 * true + 1e-12).all()


def test_geodesic_ball_is_exact_on_a_flat_grid():
    h = height_field("bowl", n=21)
    V = h.vertices.copy()
    V[:, 2] = 0.0
    indptr, indices, dist = geodesic_ball(V, h.faces, 0.35)
    owner = np.repeat(np.arange(len(V)), np.diff(indptr))
    np.testing.assert_allclose(dist, np.linalg.norm(V[indices] - V[owner], axis=1), atol=1e-12)
    assert (indices[indptr[:-1]] == np.arange(len(V))).all()  # each vertex first
    # the same members as the Euclidean ball (a plane: the two agree)
    for v in (0, 220, 300):
        e = np.flatnonzero(np.linalg.norm(V - V[v], axis=1) <= 0.35)
        assert set(indices[indptr[v] : indptr[v + 1]]) == set(e)


def test_geodesic_ball_on_a_sphere():
    s = icosphere(3)
    r = 0.45
    indptr, indices, dist = geodesic_ball(s.vertices, s.faces, r)
    owner = np.repeat(np.arange(s.n_vertices), np.diff(indptr))
    u = s.vertices
    true = np.arccos(np.clip(np.sum(u[indices] * u[owner], axis=1), -1, 1))
    assert np.abs(dist - true).max() < 0.02 * r
    assert dist.max() <= r
    # every vertex clearly inside the geodesic disc is a member
    for v in (0, 300, 600):
        inside = np.flatnonzero(np.arccos(np.clip(u @ u[v], -1, 1)) < 0.97 * r)
        assert set(inside) <= set(indices[indptr[v] : indptr[v + 1]])


def test_geodesic_ball_bad_radius():
    s = icosphere(1)
    with pytest.raises(ValueError, match="radius"):
        geodesic_ball(s.vertices, s.faces, -1.0)
    with pytest.raises(TypeError, match="radius"):
        geodesic_ball(s.vertices, s.faces, "1")


def test_estimator_geodesic_neighbourhood():
    s = icosphere(3, radius=2.0)
    h = 2.0 * 0.12
    c = meshcurv.compute_curvatures(
        s.vertices, s.faces, estimator="normal_cycle", radius=2.5 * h, neighbourhood="geodesic"
    )
    np.testing.assert_allclose(c.k1, 0.5, rtol=0.05)
    np.testing.assert_allclose(c.k2, 0.5, rtol=0.05)
    k = meshcurv.principal_curvatures(
        s.vertices, s.faces, estimator="lsq", radius=2.5 * h, neighbourhood="geodesic"
    )
    np.testing.assert_allclose(k[0], 0.5, rtol=0.05)


def test_estimator_neighbourhood_default_pinned_and_checked():
    s = icosphere(3)
    a = meshcurv.principal_curvatures(s.vertices, s.faces, radius=0.2)
    b = meshcurv.principal_curvatures(s.vertices, s.faces, radius=0.2, neighbourhood="euclidean")
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    with pytest.raises(ValueError, match="neighbourhood must be"):
        meshcurv.principal_curvatures(s.vertices, s.faces, radius=0.2, neighbourhood="ball")
    with pytest.raises(ValueError, match="give radius"):
        meshcurv.principal_curvatures(s.vertices, s.faces, neighbourhood="geodesic")


def test_nested_dissection_order_and_factor():
    import scipy.sparse

    from meshcurv.mesh.ordering import SPDFactor, nested_dissection_order

    s = icosphere(3)
    adj = meshcurv.build_adjacency(s.faces, s.n_vertices)
    order = nested_dissection_order(s.vertices, adj.vv_indptr, adj.vv_indices, leaf=16)
    np.testing.assert_array_equal(np.sort(order), np.arange(s.n_vertices))
    L = meshcurv.cotangent_laplacian(s.vertices, s.faces)
    A = scipy.sparse.diags(meshcurv.mixed_area(s.vertices, s.faces)) - 0.01 * L
    b = np.random.default_rng(0).standard_normal((s.n_vertices, 3))
    x = SPDFactor(A, order).solve(b)
    np.testing.assert_allclose(A @ x, b, atol=1e-10)
    # all vertices on one point: nothing to split, still a permutation
    same = nested_dissection_order(np.zeros((200, 3)), adj.vv_indptr[:201], adj.vv_indices)
    np.testing.assert_array_equal(np.sort(same), np.arange(200))


def flat_strip(nx, ny=4):
    x, y = np.meshgrid(np.arange(nx, dtype=float), np.arange(ny, dtype=float), indexing="ij")
    V = np.stack([x.ravel(), y.ravel(), np.zeros(nx * ny)], 1)
    i, j = (a.ravel() for a in np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), indexing="ij"))
    a, b = i * ny + j, (i + 1) * ny + j
    return V, np.concatenate([np.stack([a, b, b + 1], 1), np.stack([a, b + 1, a + 1], 1)])


def test_heat_reaches_far_vertices():
    """Regression: from a unit source the heat underflowed to 0 some 740 rings away (a
    1M-vertex sphere is ~800 rings across), and the distance was lost beyond."""
    V, F = flat_strip(1200)
    heat = HeatGeodesics(V, F)
    assert (heat.heat(0) > 0).all()
    d = heat.distance(0)
    true = np.linalg.norm(V - V[0], axis=1)
    assert np.abs(d - true).max() < 1.0  # 1 edge length over 1200


def test_geodesic_neighbourhood_is_refused_by_the_patch_estimators():
    s = icosphere(2)
    for estimator in ("jet", "quadric"):
        with pytest.raises(ValueError, match="not available for estimator"):
            meshcurv.compute_curvatures(
                s.vertices, s.faces, estimator=estimator, radius=0.3, neighbourhood="geodesic"
            )
