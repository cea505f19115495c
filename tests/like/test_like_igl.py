"""meshcurv.like.igl: libigl's curvature calls, against libigl if installed, meshcurv always."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse
from meshes_for_like import like_meshes, relative

import meshcurv
from meshcurv.like import igl as li
from meshcurv.reference.meshes import height_field, icosphere, torus

MESHES = like_meshes()


@pytest.fixture(scope="module")
def igl():
    return pytest.importorskip("igl")


# --- without libigl: meshcurv's own quantities and pinned values ---------------------------------


@pytest.mark.parametrize("name", sorted(MESHES))
def test_gaussian_is_two_pi_minus_angle_sum(name):
    V, F = MESHES[name]
    K = li.gaussian_curvature(V, F)
    assert K.shape == (len(V),) and K.dtype == np.float64
    np.testing.assert_allclose(K, 2 * np.pi - meshcurv.angle_sum(V, F), rtol=0, atol=1e-13)
    # interior: meshcurv's angle defect; boundary: libigl keeps 2 pi, meshcurv uses pi
    c = meshcurv.compute_curvatures(V, F, principal=False)
    boundary = meshcurv.build_adjacency(F, len(V)).is_boundary
    np.testing.assert_allclose(K[~boundary], c.angle_defect[~boundary], atol=1e-13)
    np.testing.assert_allclose(K[boundary], c.angle_defect[boundary] + np.pi, atol=1e-13)


def test_gaussian_gauss_bonnet_and_isolated_vertex():
    V, F = MESHES["torus_jittered"]
    assert abs(li.gaussian_curvature(V, F).sum()) < 1e-10  # chi = 0
    V2 = np.vstack([V, [[9.0, 9.0, 9.0]]])
    assert li.gaussian_curvature(V2, F)[-1] == 2 * math.pi


@pytest.mark.parametrize("name", sorted(MESHES))
def test_cotmatrix_is_meshcurv_laplacian(name):
    V, F = MESHES[name]
    L = li.cotmatrix(V, F)
    assert isinstance(L, scipy.sparse.csc_matrix) and L.shape == (len(V), len(V))
    assert L.has_sorted_indices
    assert abs(L - meshcurv.cotangent_laplacian(V, F)).max() < 1e-13
    assert abs(L - L.T).max() < 1e-14
    np.testing.assert_allclose(np.asarray(L.sum(axis=1)).ravel(), 0.0, atol=1e-12)
    assert np.linalg.eigvalsh(L.toarray()).max() < 1e-10  # negative semi-definite


def test_cotmatrix_hand_computed_right_triangle():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    L = li.cotmatrix(V, [[0, 1, 2]]).toarray()
    # corner 0 is a right angle (cot 0), corners 1 and 2 are 45 degrees (cot 1)
    expected = np.array([[-1.0, 0.5, 0.5], [0.5, -0.5, 0.0], [0.5, 0.0, -0.5]])
    np.testing.assert_allclose(L, expected, atol=1e-15)


@pytest.mark.parametrize("name", sorted(MESHES))
def test_massmatrix_is_mixed_area(name):
    V, F = MESHES[name]
    M = li.massmatrix(V, F)
    assert isinstance(M, scipy.sparse.csc_matrix) and M.shape == (len(V), len(V))
    assert M.nnz == len(V)
    np.testing.assert_allclose(M.diagonal(), meshcurv.mixed_area(V, F), rtol=1e-13, atol=0)
    area = li.face_areas(V, F).sum()
    for kind in (
        li.MASSMATRIX_TYPE_BARYCENTRIC,
        li.MASSMATRIX_TYPE_FULL,
        li.MASSMATRIX_TYPE_DEFAULT,
    ):
        assert li.massmatrix(V, F, kind).sum() == pytest.approx(area, rel=1e-13)


def test_massmatrix_is_sized_by_the_largest_face_index():
    V, F = MESHES["icosphere"]
    V2 = np.vstack([V, np.ones((4, 3))])  # four vertices that no face uses, at the end
    for kind in (
        li.MASSMATRIX_TYPE_VORONOI,
        li.MASSMATRIX_TYPE_BARYCENTRIC,
        li.MASSMATRIX_TYPE_FULL,
    ):
        assert li.massmatrix(V2, F, kind).shape == (len(V), len(V))
    assert li.cotmatrix(V2, F).shape == (len(V2), len(V2))


def test_massmatrix_obtuse_rule_and_full_entries():
    V = np.array([[0.0, 0, 0], [2, 0, 0], [1, 0.2, 0]])  # obtuse at vertex 2, area 0.2
    M = li.massmatrix(V, [[0, 1, 2]]).diagonal()
    np.testing.assert_allclose(M, [0.05, 0.05, 0.1], atol=1e-15)
    full = li.massmatrix(V, [[0, 1, 2]], li.MASSMATRIX_TYPE_FULL).toarray()
    np.testing.assert_allclose(full, 0.2 / 12 * (np.ones((3, 3)) + np.eye(3)), atol=1e-15)
    bary = li.massmatrix(V, [[0, 1, 2]], li.MASSMATRIX_TYPE_BARYCENTRIC).diagonal()
    np.testing.assert_allclose(bary, 0.2 / 3, atol=1e-15)
    degenerate = li.massmatrix(np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]), [[0, 1, 2]])
    assert degenerate.sum() == 0.0


@pytest.mark.parametrize("use_ring", [True, False])
def test_principal_sphere_values_signs_and_order(use_ring):
    s = icosphere(2, radius=2.0)
    PD1, PD2, PV1, PV2, bad = li.principal_curvature(s.vertices, s.faces, 2, use_ring)
    assert bad == [] and isinstance(bad, list)
    assert PD1.shape == PD2.shape == (len(s.vertices), 3) and PV1.shape == (len(s.vertices),)
    assert (PV1 >= PV2).all()
    np.testing.assert_allclose(PV1, 0.5, rtol=0.12)  # 162 vertices: within 12%
    np.testing.assert_allclose(PV2, 0.5, rtol=0.12)
    np.testing.assert_allclose(np.linalg.norm(PD1, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.sum(PD1 * PD2, axis=1), 0.0, atol=1e-12)
    N = li.area_weighted_normals(s.vertices, s.faces)  # libigl's vertex normals
    np.testing.assert_allclose(np.sum(PD1 * N, axis=1), 0.0, atol=1e-12)  # tangent
    assert (np.sum(N * s.vertices, axis=1) > 0.99 * 2).all()  # outward


def test_principal_torus_against_exact_and_direction_sign():
    m = torus(60, 30)
    PD1, PD2, PV1, PV2, bad = li.principal_curvature(m.vertices, m.faces, 2)
    theta = np.arctan2(m.vertices[:, 2], np.hypot(m.vertices[:, 0], m.vertices[:, 1]) - 3.0)
    np.testing.assert_allclose(PV1, 1.0, atol=0.05)  # around the tube (measured 0.044)
    np.testing.assert_allclose(PV2, np.cos(theta) / (3 + np.cos(theta)), atol=0.015)
    # each direction is the eigenvector times the sign of its curvature: PD2 flips with PV2
    around = np.stack([-m.vertices[:, 1], m.vertices[:, 0], 0 * theta], axis=1)
    around /= np.linalg.norm(around, axis=1, keepdims=True)
    inner = np.abs(PV2) > 0.05
    assert np.abs(np.abs(np.sum(PD2 * around, axis=1)[inner]) - 1).max() < 1e-3


def test_principal_flat_patch_has_zero_directions():
    m = height_field("bowl", 7, extent=1.0)
    V = m.vertices.copy()
    V[:, 2] = 0.0
    PD1, PD2, PV1, PV2, bad = li.principal_curvature(V, m.faces, 2)
    assert np.abs(PV1).max() < 1e-12 and np.abs(PV2).max() < 1e-12
    interior = np.abs(PV1) == 0.0
    assert (PD1[interior] == 0).all()  # a zero curvature gives a zero direction, as in libigl


def test_principal_too_small_neighbourhood_is_bad():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    F = [[0, 1, 2], [0, 1, 3]]
    PD1, PD2, PV1, PV2, bad = li.principal_curvature(V, F, 2)
    assert bad == [0, 1, 2, 3]
    assert (PV1 == 0).all() and (PD1 == 0).all()


def test_principal_radius_below_two_is_raised_with_a_warning():
    s = icosphere(1)
    with pytest.warns(UserWarning, match="radius >= 2"):
        low = li.principal_curvature(s.vertices, s.faces, 1)
    two = li.principal_curvature(s.vertices, s.faces, 2)
    np.testing.assert_array_equal(low[2], two[2])


def test_eigen_2x2_matches_numpy_and_sorts():
    rng = np.random.default_rng(5)
    for _ in range(50):
        a, b, c = rng.normal(size=3)
        l0, l1, q00, q10, q01, q11 = li.symmetric_eigen_2x2(a, b, c)
        w, _ = np.linalg.eigh([[a, b], [b, c]])
        np.testing.assert_allclose([l0, l1], w, atol=1e-14)
        Q = np.array([[q00, q01], [q10, q11]])
        np.testing.assert_allclose(Q.T @ Q, np.eye(2), atol=1e-14)
        np.testing.assert_allclose(Q.T @ [[a, b], [b, c]] @ Q, np.diag([l0, l1]), atol=1e-13)
    assert li.symmetric_eigen_2x2(0.0, 0.0, 0.0) == (0.0, 0.0, 1.0, 0.0, 0.0, 1.0)
    assert li.symmetric_eigen_2x2(2.0, 0.0, 1.0)[:2] == (1.0, 2.0)  # diagonal, swapped
    l0, l1, *_ = li.symmetric_eigen_2x2(1.0, 0.5, 1.0)  # td == 0: shift by |e|
    assert (l0, l1) == pytest.approx((0.5, 1.5), abs=1e-15)
    assert li._givens(0.0, 2.0) == (0.0, -1.0) and li._givens(-3.0, 0.0) == (-1.0, 0.0)
    assert li._givens(1.0, -2.0)[1] > 0 and li._hypot(0.0, 0.0) == 0.0


def test_fit_quadric_exact_and_rank_deficient():
    rng = np.random.default_rng(2)
    uv = rng.uniform(-1, 1, size=(12, 2))
    coef = np.array([0.3, -0.2, 0.5, 0.1, -0.4])
    z = coef[0] * uv[:, 0] ** 2 + coef[1] * uv.prod(1) + coef[2] * uv[:, 1] ** 2
    z += coef[3] * uv[:, 0] + coef[4] * uv[:, 1]
    work = np.empty((12, 6))
    np.testing.assert_allclose(li.fit_quadric(np.column_stack([uv, z]), 12, work), coef, atol=1e-12)
    line = np.column_stack([uv[:, 0], 0 * uv[:, 0], uv[:, 0] ** 2])  # v = 0: rank 2
    sol = li.fit_quadric(line, 12, work)
    np.testing.assert_allclose(sol, [1, 0, 0, 0, 0], atol=1e-10)  # minimum-norm solution
    np.testing.assert_array_equal(li.fit_quadric(np.zeros((6, 3)), 6, work), 0.0)


def test_neighbourhoods_grow_their_buffers():
    m = torus(24, 12)  # 288 vertices: a 12-ring holds them all, more than the initial 256
    adj = meshcurv.build_adjacency(m.faces, len(m.vertices))
    stamp = np.full(len(m.vertices), -1, np.int64)
    small = np.empty(4, np.int64)
    assert li.k_ring(0, 3, adj.vv_indptr, adj.vv_indices, stamp, 0, small, small.copy()) == -1
    q = np.empty(len(m.vertices), np.int64)
    assert li.k_ring(0, 1, adj.vv_indptr, adj.vv_indices, stamp, 1, q, q.copy()) == 7
    V = m.vertices
    ex = np.empty(1, np.int64)
    ed = np.empty(1)
    assert li.ball(0, 10.0, 6, V, adj.vv_indptr, adj.vv_indices, stamp, 2, small, ex, ed) == -1
    assert li.ball(0, 1e-6, 6, V, adj.vv_indptr, adj.vv_indices, stamp, 3, q, ex, ed) == -1
    ex = np.empty(64, np.int64)
    ed = np.empty(64)
    assert li.ball(0, 1e-6, 6, V, adj.vv_indptr, adj.vv_indices, stamp, 4, q, ex, ed) == 6
    # big neighbourhoods through the public call (buffers start at 256 entries)
    PV1 = li.principal_curvature(m.vertices, m.faces, 12)[2]
    assert np.isfinite(PV1).all()
    PV1 = li.principal_curvature(m.vertices, m.faces, 12, False)[2]
    assert np.isfinite(PV1).all()


# --- argument checks -----------------------------------------------------------------------------


def test_bad_arguments_name_the_argument():
    V, F = MESHES["icosphere"]
    with pytest.raises(ValueError, match=r"V \(vertices\) must have shape \(n, 3\)"):
        li.gaussian_curvature(V[:, :2], F)
    with pytest.raises(ValueError, match=r"F \(faces\) must have shape \(m, 3\).*triangulate"):
        li.cotmatrix(V, np.zeros((3, 4), int))
    with pytest.raises(ValueError, match=r"F \(faces\) contains index"):
        li.massmatrix(V, F + len(V))
    with pytest.raises(TypeError, match="radius must be an integer"):
        li.principal_curvature(V, F, 2.5)
    with pytest.raises(TypeError, match="useKring must be True or False"):
        li.principal_curvature(V, F, 2, "yes")
    with pytest.raises(TypeError, match="type must be one of"):
        li.massmatrix(V, F, "voronoi")
    with pytest.raises(ValueError, match="type must be 0"):
        li.massmatrix(V, F, 7)


# --- against libigl ------------------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(MESHES) + ["unused_vertices"])
def test_matches_libigl(igl, name):
    if name == "unused_vertices":
        V, F = MESHES["torus_jittered"]
        V = np.vstack([np.full((2, 3), 7.0), V, np.full((3, 3), 9.0)])
        F = F + 2
    else:
        V, F = MESHES[name]
    assert li.massmatrix(V, F).shape == igl.massmatrix(V, F).shape
    assert li.cotmatrix(V, F).shape == igl.cotmatrix(V, F).shape
    assert relative(li.gaussian_curvature(V, F), igl.gaussian_curvature(V, F)) < 1e-12
    L = igl.cotmatrix(V, F)
    assert isinstance(li.cotmatrix(V, F), type(L))
    assert abs(li.cotmatrix(V, F) - L).max() / abs(L).max() < 1e-12
    for ours, theirs in [(li.MASSMATRIX_TYPE_VORONOI, igl.MASSMATRIX_TYPE_VORONOI),
                         (li.MASSMATRIX_TYPE_BARYCENTRIC, igl.MASSMATRIX_TYPE_BARYCENTRIC),
                         (li.MASSMATRIX_TYPE_FULL, igl.MASSMATRIX_TYPE_FULL)]:  # fmt: skip
        M = igl.massmatrix(V, F, theirs)
        assert abs(li.massmatrix(V, F, ours) - M).max() / abs(M).max() < 1e-12
        assert abs(li.massmatrix(V, F, theirs) - M).max() / abs(M).max() < 1e-12


@pytest.mark.parametrize("name", sorted(MESHES))
@pytest.mark.parametrize(("radius", "use_ring"), [(2, True), (3, True), (2, False), (3, False)])
def test_principal_matches_libigl(igl, name, radius, use_ring):
    V, F = MESHES[name]
    ours = li.principal_curvature(V, F, radius, use_ring)
    theirs = igl.principal_curvature(V, F, radius, use_ring)
    assert ours[4] == list(theirs[4])
    assert relative(ours[2], theirs[2]) < 1e-10
    assert relative(ours[3], theirs[3]) < 1e-10
    if name == "icosphere":
        return  # umbilic everywhere: the directions are rounding noise
    # directions: the same up to rounding, or (where Eigen's convergence test is decided by
    # rounding, about 0.2% of the vertices) both flipped
    for a, b in ((ours[0], theirs[0]), (ours[1], theirs[1])):
        same = np.abs(a - b).max(axis=1) < 1e-8
        flipped = np.abs(a + b).max(axis=1) < 1e-8
        assert (same | flipped).all()
        assert same.mean() > 0.98


@pytest.mark.parametrize("name", ["torus_jittered", "saddle_open", "torus_2048", "messy"])
def test_cotmatrix_fast_path_equals_the_teaching_kernel_bit_for_bit(name):
    """Parallel weights, the same scatter order and a parallel column merge: the arrays of
    cotmatrix_kernel exactly (also its inf/NaN entries of a repeated-index face)."""
    from test_like_vtk import messy_meshes

    V, F = messy_meshes()[name]
    teaching = li.cotmatrix_kernel(V, F)
    W = li.cot_weights(V, F)
    blocked = [li.merge_columns_parallel(*li.cot_columns(F, W, len(V), b)) for b in (1, 3, 7)]
    for got in (li.cotmatrix_fast(V, F), li.cotmatrix(V, F), *blocked):
        if isinstance(got, scipy.sparse.csc_matrix):
            got = (got.indptr, got.indices, got.data)
        for a, b in zip(got, teaching, strict=True):
            assert np.array_equal(a, b, equal_nan=True)


@pytest.mark.parametrize("name", ["torus_jittered", "saddle_open", "torus_2048", "messy"])
def test_gaussian_curvature_fast_path_equals_the_teaching_kernel_bit_for_bit(name):
    from test_like_vtk import messy_meshes

    V, F = messy_meshes()[name]
    teaching = li.angle_defect_kernel(V, F)
    A = li.corner_angles(V, F)
    for blocks in (1, 2, 3, 7):
        got = li.angle_defect_from_angles(F, A, len(V), blocks)
        assert np.array_equal(got, teaching, equal_nan=True)
    assert np.array_equal(li.gaussian_curvature(V, F), teaching, equal_nan=True)
