"""Sanity tests of the example-mesh generators and of the naive reference implementation."""

from __future__ import annotations

import math

import naive
import numpy as np
import pytest

from meshcurv.reference import meshes as M


def signed_volume(V, F):
    P = V[F]
    return np.einsum("ij,ij->i", P[:, 0], np.cross(P[:, 1], P[:, 2])).sum() / 6.0


def face_normals(V, F):
    P = V[F]
    return np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])


def edge_face_counts(F):
    E = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    _, counts = np.unique(E, axis=0, return_counts=True)
    return counts


def check_frame(mesh, normal):
    """dir1, dir2 unit, orthogonal, tangent (orthogonal to the analytic normal)."""
    d1, d2 = mesh.dir1, mesh.dir2
    np.testing.assert_allclose(np.linalg.norm(d1, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(d2, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.einsum("ij,ij->i", d1, d2), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.einsum("ij,ij->i", d1, normal), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.einsum("ij,ij->i", d2, normal), 0.0, atol=1e-12)
    np.testing.assert_array_less(mesh.k2 - 1e-12, mesh.k1)
    np.testing.assert_allclose(mesh.gaussian, mesh.k1 * mesh.k2, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(mesh.mean, 0.5 * (mesh.k1 + mesh.k2), rtol=1e-12, atol=1e-12)


# --------------------------------------------------------------------------------------------
# generators


@pytest.mark.parametrize("s", [0, 1, 2, 3, 4])
def test_icosphere_counts_surface_orientation(s):
    r = 2.5
    m = M.icosphere(s, radius=r)
    assert m.n_vertices == 10 * 4**s + 2
    assert m.n_faces == 20 * 4**s
    assert m.vertices.dtype == np.float64 and m.faces.dtype == np.int64
    np.testing.assert_allclose(np.linalg.norm(m.vertices, axis=1), r, rtol=0, atol=1e-12)
    assert m.euler_characteristic() == 2
    assert np.all(edge_face_counts(m.faces) == 2)  # closed, midpoints shared
    assert np.unique(m.vertices.round(12), axis=0).shape[0] == m.n_vertices
    centroids = m.vertices[m.faces].mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", face_normals(m.vertices, m.faces), centroids) > 0)
    vol = signed_volume(m.vertices, m.faces)
    assert 0 < vol < 4 / 3 * math.pi * r**3
    np.testing.assert_allclose(m.gaussian, 1 / r**2)
    np.testing.assert_allclose(m.mean, 1 / r)
    np.testing.assert_allclose(m.k1, 1 / r)
    check_frame(m, m.vertices / r)
    assert m.interior.all()


def test_icosphere_arrays_matches_and_validates():
    V, F = M.icosphere_arrays(2, 1.0)
    m = M.icosphere(2)
    np.testing.assert_array_equal(V, m.vertices)
    np.testing.assert_array_equal(F, m.faces)
    with pytest.raises(ValueError):
        M.icosphere(-1)
    with pytest.raises(ValueError):
        M.icosphere(2, radius=0.0)


def torus_normal(V, R):
    phi = np.arctan2(V[:, 1], V[:, 0])
    theta = np.arctan2(V[:, 2], np.hypot(V[:, 0], V[:, 1]) - R)
    return np.stack(
        [np.cos(theta) * np.cos(phi), np.cos(theta) * np.sin(phi), np.sin(theta)], axis=1
    )


@pytest.mark.parametrize("diagonal", ["same", "alternate"])
@pytest.mark.parametrize("jitter", [0.0, 0.3])
def test_torus(diagonal, jitter):
    R, r = 3.0, 1.0
    m = M.torus(40, 20, R, r, diagonal=diagonal, jitter=jitter, seed=1)
    V, F = m.vertices, m.faces
    assert m.n_vertices == 800 and m.n_faces == 1600
    np.testing.assert_allclose(
        (np.hypot(V[:, 0], V[:, 1]) - R) ** 2 + V[:, 2] ** 2, r * r, atol=1e-12
    )
    assert m.euler_characteristic() == 0
    assert np.all(edge_face_counts(F) == 2)
    vol = signed_volume(V, F)
    assert 0 < vol < 2 * math.pi**2 * R * r * r
    n = torus_normal(V, R)
    assert np.all(np.einsum("ij,ij->i", face_normals(V, F), n[F].mean(axis=1)) > 0)
    check_frame(m, n)
    np.testing.assert_allclose(m.k1, 1 / r)
    # directions: dir1 around the tube, dir2 around the axis (horizontal)
    np.testing.assert_allclose(m.dir2[:, 2], 0.0, atol=1e-15)
    if jitter:
        assert not np.allclose(V, M.torus(40, 20, R, r, diagonal=diagonal).vertices)
        np.testing.assert_array_equal(V, M.torus(40, 20, R, r, diagonal, jitter, seed=1).vertices)


def test_torus_equators():
    R, r = 3.0, 1.0
    m = M.torus(40, 20, R, r)
    outer = 0  # phi = 0, theta = 0 -> (R + r, 0, 0)
    np.testing.assert_allclose(m.vertices[outer], [R + r, 0, 0], atol=1e-15)
    assert m.gaussian[outer] == pytest.approx(1 / (r * (R + r)))
    assert m.mean[outer] == pytest.approx((R + 2 * r) / (2 * r * (R + r)))
    assert m.k2[outer] == pytest.approx(1 / (R + r))
    inner = 10  # theta = pi -> (R - r, 0, 0)
    np.testing.assert_allclose(m.vertices[inner], [R - r, 0, 0], atol=1e-15)
    assert m.gaussian[inner] == pytest.approx(-1 / (r * (R - r)))
    assert m.k2[inner] == pytest.approx(-1 / (R - r))
    np.testing.assert_allclose(np.abs(m.dir1[outer]), [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(np.abs(m.dir2[outer]), [0, 1, 0], atol=1e-15)


def test_ellipsoid_closed_forms():
    a, b, c = 3.0, 2.0, 1.0
    m = M.ellipsoid(3, (a, b, c))
    V = m.vertices
    x, y, z = V.T
    np.testing.assert_allclose(x**2 / a**2 + y**2 / b**2 + z**2 / c**2, 1.0, atol=1e-12)
    assert m.euler_characteristic() == 2
    assert signed_volume(V, m.faces) > 0
    h2 = x**2 / a**4 + y**2 / b**4 + z**2 / c**4
    np.testing.assert_allclose(m.gaussian, 1 / (a * a * b * b * c * c * h2**2), rtol=1e-12)
    H = (a * a + b * b + c * c - (x * x + y * y + z * z)) / (2 * (a * b * c) ** 2 * h2**1.5)
    np.testing.assert_allclose(m.mean, H, rtol=1e-12)
    grad = V / np.array([a * a, b * b, c * c])
    n = grad / np.linalg.norm(grad, axis=1, keepdims=True)
    check_frame(m, n)
    assert np.all(m.k2 > 0)
    # eigen relation: P Hess P d / |grad g| = k d for the implicit g
    hess = np.diag([2 / a**2, 2 / b**2, 2 / c**2])
    glen = 2 * np.linalg.norm(grad, axis=1)
    for d, k in ((m.dir1, m.k1), (m.dir2, m.k2)):
        Sd = d @ hess / glen[:, None]
        Sd -= np.einsum("ij,ij->i", Sd, n)[:, None] * n
        np.testing.assert_allclose(Sd, k[:, None] * d, atol=1e-12)
    # the tips: at (a, 0, 0) the curvatures are a/b^2 (along y) and a/c^2 (along z)
    tip = np.argmax(x)
    assert m.k1[tip] == pytest.approx(a / c**2) and m.k2[tip] == pytest.approx(a / b**2)
    np.testing.assert_allclose(np.abs(m.dir1[tip]), [0, 0, 1], atol=1e-12)


@pytest.mark.parametrize("kind", ["saddle", "bowl"])
@pytest.mark.parametrize("jitter", [0.0, 0.4])
@pytest.mark.parametrize("diagonal", ["alternate", "same"])
def test_height_field(kind, jitter, diagonal):
    n = 11
    m = M.height_field(kind, n=n, extent=1.0, jitter=jitter, seed=3, diagonal=diagonal)
    V, F = m.vertices, m.faces
    assert m.n_vertices == n * n and m.n_faces == 2 * (n - 1) ** 2
    sy = 1.0 if kind == "bowl" else -1.0
    x, y, z = V.T
    np.testing.assert_allclose(z, 0.5 * (x * x + sy * y * y), atol=1e-12)
    assert np.all(face_normals(V, F)[:, 2] > 0)  # CCW seen from +z
    assert m.euler_characteristic() == 1
    assert m.interior.sum() == (n - 2) ** 2
    on_ring = ~m.interior
    assert np.all((np.abs(x[on_ring]) == 1.0) | (np.abs(y[on_ring]) == 1.0))
    normal = np.stack([-x, -sy * y, np.ones_like(x)], axis=1)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    check_frame(m, normal)
    # shape operator of g = z - f: S d = -(P Hess_f P d) / W
    W = np.sqrt(1 + x * x + y * y)
    hess = -np.diag([1.0, sy, 0.0])
    for d, k in ((m.dir1, m.k1), (m.dir2, m.k2)):
        Sd = d @ hess / W[:, None]
        Sd -= np.einsum("ij,ij->i", Sd, normal)[:, None] * normal
        np.testing.assert_allclose(Sd, k[:, None] * d, atol=1e-12)


def test_height_field_origin_values():
    bowl = M.height_field("bowl", n=21)
    c = 10 * 21 + 10
    np.testing.assert_allclose(bowl.vertices[c], 0.0, atol=1e-15)
    assert (bowl.k1[c], bowl.k2[c], bowl.mean[c], bowl.gaussian[c]) == (-1, -1, -1, 1)
    saddle = M.height_field("saddle", n=21)
    assert (saddle.k1[c], saddle.k2[c], saddle.mean[c], saddle.gaussian[c]) == (1, -1, 0, -1)
    np.testing.assert_allclose(np.abs(saddle.dir1[c]), [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(np.abs(saddle.dir2[c]), [1, 0, 0], atol=1e-15)


def test_cylinder():
    m = M.cylinder(30, 12, radius=2.0, length=4.0)
    V, F = m.vertices, m.faces
    assert m.n_vertices == 360 and m.n_faces == 2 * 30 * 11
    np.testing.assert_allclose(np.hypot(V[:, 0], V[:, 1]), 2.0, atol=1e-12)
    assert V[:, 2].min() == -2.0 and V[:, 2].max() == 2.0
    radial = V[F].mean(axis=1) * np.array([1, 1, 0])
    assert np.all(np.einsum("ij,ij->i", face_normals(V, F), radial) > 0)
    assert m.euler_characteristic() == 0
    assert m.interior.sum() == 30 * 10
    assert np.all(np.abs(V[~m.interior, 2]) == 2.0)
    np.testing.assert_allclose(m.mean, 0.25)
    np.testing.assert_allclose(m.gaussian, 0.0)
    check_frame(m, V * np.array([0.5, 0.5, 0.0]))


def test_two_spheres():
    m = M.two_spheres(2, radius=1.0, offset=3.0)
    assert m.n_vertices == 2 * 162 and m.euler_characteristic() == 4
    centre = np.where(m.vertices[:, :1] < 0, -1.5, 1.5) * np.array([1, 0, 0])
    np.testing.assert_allclose(np.linalg.norm(m.vertices - centre, axis=1), 1.0, atol=1e-12)
    one = M.icosphere(2)
    assert signed_volume(m.vertices, m.faces) == pytest.approx(
        2 * signed_volume(one.vertices, one.faces)
    )
    with pytest.raises(ValueError):
        M.two_spheres(offset=2.0)


def test_hexagon_fan():
    V, F = M.regular_hexagon_fan(radius=2.0, height=0.5)
    assert V.shape == (7, 3) and F.shape == (6, 3) and F.dtype == np.int64
    assert np.all(F[:, 0] == 0)
    assert V[0].tolist() == [0, 0, 0.5]
    np.testing.assert_allclose(np.linalg.norm(V[1:, :2], axis=1), 2.0)
    assert np.all(face_normals(V, F)[:, 2] > 0)
    r = naive.naive_curvatures(V, F)
    expected = 2 * math.asin(2.0 / (2 * math.sqrt(4.0 + 0.25)))
    np.testing.assert_allclose(r["corner_angles"][:, 0], expected, rtol=1e-14)
    V0, F0 = M.regular_hexagon_fan()
    r0 = naive.naive_curvatures(V0, F0)
    np.testing.assert_allclose(r0["corner_angles"], math.pi / 3, rtol=1e-14)
    assert r0["angle_sum"][0] == pytest.approx(2 * math.pi)
    assert r0["gaussian"][0] == pytest.approx(0.0, abs=1e-14)
    assert r0["is_boundary"].tolist() == [False] + [True] * 6
    np.testing.assert_allclose(r0["face_areas"], math.sqrt(3) / 4)
    assert r0["mixed_area"][0] == pytest.approx(6 * math.sqrt(3) / 4 / 3)  # equilateral: area/3
    np.testing.assert_allclose(r0["normals"][0], [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(r0["laplacian"][0], 0.0, atol=1e-14)


def test_scaled_and_with_vertices():
    m = M.torus(20, 10)
    s = m.scaled(2.0)
    np.testing.assert_allclose(s.vertices, 2 * m.vertices)
    np.testing.assert_allclose(s.k1, m.k1 / 2)
    np.testing.assert_allclose(s.gaussian, m.gaussian / 4)
    np.testing.assert_allclose(s.mean, m.mean / 2)
    assert s.params["scale"] == 2.0 and m.params.get("scale") is None
    with pytest.raises(ValueError):
        m.scaled(-1.0)
    w = m.with_vertices(m.vertices + 1e-3)
    assert w.k1 is m.k1
    with pytest.raises(ValueError):
        m.with_vertices(m.vertices[:-1])


@pytest.mark.parametrize("name", M.EXAMPLES)
def test_examples(name):
    m = M.example(name)
    assert m.vertices.shape == (m.n_vertices, 3)
    assert np.isfinite(m.vertices).all()
    assert m.faces.min() >= 0 and m.faces.max() < m.n_vertices
    assert np.isfinite(m.k1).all() and np.isfinite(m.dir1).all()


def test_example_unknown_and_kwargs():
    with pytest.raises(ValueError, match="unknown example"):
        M.example("klein_bottle")
    assert M.example("saddle", n=5).n_vertices == 25


def test_large_mesh_is_fast():
    import time

    t = time.perf_counter()
    m = M.torus(500, 500, jitter=0.2)
    assert m.n_vertices == 250_000
    assert time.perf_counter() - t < 2.0


# --------------------------------------------------------------------------------------------
# naive reference


@pytest.fixture(scope="module")
def sphere3():
    m = M.icosphere(3)
    return m, naive.naive_curvatures(m.vertices, m.faces)


def test_naive_sphere(sphere3):
    m, r = sphere3
    np.testing.assert_allclose(r["gaussian"], 1.0, rtol=0.05)
    np.testing.assert_allclose(r["mean"], 1.0, rtol=0.05)
    np.testing.assert_allclose(r["k1"], 1.0, rtol=0.05)
    np.testing.assert_allclose(r["k2"], 1.0, rtol=0.05)
    # Gauss-Bonnet holds exactly for the angle defect on a closed mesh
    assert r["angle_defect"].sum() == pytest.approx(4 * math.pi, abs=1e-9)
    assert not r["is_boundary"].any() and not r["degenerate"].any()
    np.testing.assert_allclose(r["mixed_area"].sum(), r["face_areas"].sum(), rtol=1e-12)
    assert np.all(np.einsum("ij,ij->i", r["normals"], m.vertices) > 0.999)
    for w in ("area", "uniform"):
        nw = naive.naive_curvatures(m.vertices, m.faces, weighting=w)["normals"]
        assert np.all(np.einsum("ij,ij->i", nw, m.vertices) > 0.999)


def test_naive_torus_signs_and_directions():
    m = M.torus(48, 24)
    r = naive.naive_curvatures(m.vertices, m.faces)
    outer = 0
    assert r["mean"][outer] > 0
    assert r["mean"][outer] == pytest.approx(m.mean[outer], rel=0.02)
    assert r["gaussian"][outer] == pytest.approx(m.gaussian[outer], rel=0.05)
    assert r["angle_defect"].sum() == pytest.approx(0.0, abs=1e-9)
    np.testing.assert_allclose(r["mean"], m.mean, atol=0.02)
    sep = np.abs(m.k1 - m.k2) > 0.5
    assert np.all(np.abs(np.einsum("ij,ij->i", r["dir1"], m.dir1))[sep] > 0.99)


def test_naive_cylinder_boundary():
    m = M.cylinder(40, 10)
    r = naive.naive_curvatures(m.vertices, m.faces)
    np.testing.assert_array_equal(r["is_boundary"], ~m.interior)
    i = m.interior
    np.testing.assert_allclose(r["mean"][i], 0.5, rtol=0.02)
    np.testing.assert_allclose(r["gaussian"][i], 0.0, atol=1e-9)
    np.testing.assert_allclose(r["k1"][i], 1.0, rtol=0.05)


def test_naive_degenerate_faces_contribute_nothing():
    V, F = M.regular_hexagon_fan()
    V = np.vstack([V, [0.5, 0.0, 0.0]])  # vertex 7 on the edge 0-1: zero-area face (0, 1, 7)
    base = naive.naive_curvatures(V[:7], F)
    F2 = np.vstack([F, [[0, 1, 7], [2, 2, 3]]])
    r = naive.naive_curvatures(V, F2)
    assert r["degenerate"].tolist() == [False] * 6 + [True, True]
    assert np.isnan(r["face_normals"][6:]).all() and (r["face_areas"][6:] == 0).all()
    for key in ("angle_sum", "mixed_area", "gaussian", "mean"):
        np.testing.assert_allclose(r[key][1:7], base[key][1:7], rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(r["laplacian"][:7], base["laplacian"], atol=1e-15)
    # the extra faces still count for the boundary test: edge 0-7 has one face
    assert r["is_boundary"][0] and r["is_boundary"][7]
    assert r["mixed_area"][7] == 0 and np.isnan(r["gaussian"][7])
    assert np.isnan(r["normals"][7]).all()
    assert np.isnan(r["k1"][7])  # no finite normal -> no fit


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: M.torus(8, 6, diagonal="zigzag"), "diagonal must be 'same' or 'alternate'"),
        (lambda: M.torus(8, 6, jitter=0.5), r"jitter must be in \[0, 0.5\) \(fraction of a cell"),
        (lambda: M.torus(2, 6), "n_major and n_minor must be >= 3"),
        (lambda: M.torus(8, 6, 1.0, 1.0), "need major_radius > minor_radius > 0; got R=1.0"),
        (lambda: M.ellipsoid(1, (3.0, 0.0, 1.0)), r"axes must be positive; got \(3.0, 0.0, 1.0\)"),
        (lambda: M.cylinder(2, 4), "need n_around >= 3 and n_along >= 2"),
        (lambda: M.cylinder(8, 4, radius=-1.0), "radius and length must be positive"),
        (lambda: M.capsule(2), "n_around must be >= 3; got 2"),
        (lambda: M.capsule(8, length=0.0), "radius and length must be positive"),
        (lambda: M.capsule(8, n_rings=2), "n_rings must be >= 3; got 2"),
        (lambda: M.height_field("ridge"), "kind must be one of"),
        (lambda: M.height_field(n=2), "n must be >= 3; got 2"),
        (lambda: M.height_field(extent=0.0), "extent must be positive; got 0.0"),
    ],
)
def test_generator_arguments_are_checked(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_example_mesh_checks_its_arrays():
    s = M.icosphere(1)
    n = s.vertices.shape[0]
    fields = {k: getattr(s, k) for k in ("gaussian", "mean", "k1", "k2", "dir1", "dir2")}
    good = dict(name="x", vertices=s.vertices, faces=s.faces, interior=s.interior, **fields)
    M.ExampleMesh(**good)
    with pytest.raises(ValueError, match=r"vertices must be \(n, 3\) and faces \(m, 3\)"):
        M.ExampleMesh(**{**good, "faces": s.faces[:, :2]})
    with pytest.raises(ValueError, match=rf"k2 must have shape \({n},\)"):
        M.ExampleMesh(**{**good, "k2": s.k2[:-1]})
    with pytest.raises(ValueError, match=rf"dir2 must have shape \({n}, 3\)"):
        M.ExampleMesh(**{**good, "dir2": s.dir2[:, :2]})
