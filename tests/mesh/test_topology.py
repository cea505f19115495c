"""Degenerate geometry and topology: one documented rule per case, and no poisoning of neighbours.

Each test builds a defect by hand on a clean mesh (``messy_cases``), checks the documented values
and flags, and checks that clean vertices two rings away have exactly the clean mesh's values.
"""

import math
import warnings

import messy_cases as mc
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import meshcurv
from meshcurv.mesh import flags as fl
from meshcurv.mesh.topology import face_status_kernel
from meshcurv.reference import meshes
from meshcurv.stages.geometry import face_geometry_kernel

SPHERE = meshes.icosphere(2)
V_S, F_S = SPHERE.vertices, SPHERE.faces
V_G, F_G = mc.grid(7)  # flat 7 x 7 grid, vertex (i, j) = 7 i + j
CENTRE = 24  # (3, 3)


def bits(c, v):
    return fl.describe_flags(c.flags[v])


def valence6_vertex(F):
    return int(np.flatnonzero(np.bincount(F.ravel()) == 6)[0])


# --- zero-area faces ----------------------------------------------------------------------------


def test_collinear_sliver_keeps_its_angles_so_k_is_zero_on_the_straight_edge():
    V2, F2 = mc.t_junction_sliver(V_G, F_G, CENTRE, CENTRE + 7)
    c = V2.shape[0] - 1  # the midpoint, on the straight edge of the sliver
    messy, compared = mc.assert_unchanged_far_away(V_G, F_G, V2, F2)
    assert compared.sum() >= 10
    for v in (CENTRE, CENTRE + 7, c):
        assert messy.flags[v] == fl.DEGENERATE_FACE_NEARBY
    # angle pi from the sliver + pi from the two faces on the other side: a flat point
    assert messy.angle_sum[c] == pytest.approx(2 * math.pi, abs=1e-14)
    assert messy.gaussian[c] == pytest.approx(0.0, abs=1e-12)
    assert messy.mean[c] == pytest.approx(0.0, abs=1e-12)
    assert messy.k1[c] == pytest.approx(0.0, abs=1e-12)
    assert messy.gaussian[CENTRE] == pytest.approx(0.0, abs=1e-12)
    g = meshcurv.face_geometry(V2, F2)
    assert g.degenerate.tolist() == [False] * (F2.shape[0] - 1) + [True]
    assert g.areas[-1] == 0 and (g.cots[-1] == 0).all() and (g.normals[-1] == 0).all()
    np.testing.assert_allclose(g.angles[-1], [0, 0, math.pi], atol=1e-15)


def test_slivers_keep_gauss_bonnet_exact_on_a_closed_mesh():
    V2, F2 = V_S, F_S
    for f in (0, 40, 200):  # three T-junction slivers on different edges
        a, b = int(F_S[f, 0]), int(F_S[f, 1])
        V2, F2 = mc.t_junction_sliver(V2, F2, a, b)
    V2, F2 = mc.split_vertex(V2, F2, valence6_vertex(F_S))  # and a zero-length edge
    messy = meshcurv.compute_curvatures(V2, F2)
    assert meshcurv.face_geometry(V2, F2).degenerate.sum() == 5
    # sum of angle defects = 2 pi chi = 4 pi; dropping the angles would add pi per sliver
    assert messy.angle_defect.sum() == pytest.approx(4 * math.pi, abs=1e-11)
    assert np.isfinite(messy.gaussian).all() and np.isfinite(messy.k1).all()
    assert not (messy.flags & fl.NAN_FLAGS).any()


def test_sliver_on_a_sphere_leaves_clean_vertices_two_rings_away_unchanged():
    a, b = int(F_S[7, 0]), int(F_S[7, 1])
    V2, F2 = mc.t_junction_sliver(V_S, F_S, a, b)
    messy, compared = mc.assert_unchanged_far_away(V_S, F_S, V2, F2)
    assert compared.sum() > 140
    # the midpoint of a chord lies on a polyhedral edge: zero angle defect, finite H
    assert messy.gaussian[-1] == pytest.approx(0.0, abs=1e-12)
    assert np.isfinite(messy.mean[-1]) and messy.flags[-1] == fl.DEGENERATE_FACE_NEARBY


def test_zero_length_edge_shares_the_undefined_angles_half_and_half():
    v = valence6_vertex(F_S)
    V2, F2 = mc.split_vertex(V_S, F_S, v)
    v2 = V2.shape[0] - 1
    messy, compared = mc.assert_unchanged_far_away(V_S, F_S, V2, F2)
    assert compared.sum() > 130
    want = fl.DEGENERATE_FACE_NEARBY | fl.ZERO_LENGTH_EDGE
    assert messy.flags[v] == want and messy.flags[v2] == want
    g = meshcurv.face_geometry(V2, F2)
    # the closing faces (v, r, v2): angle 0 at r, (pi - 0) / 2 at each end of the zero edge
    np.testing.assert_allclose(g.angles[-2], [math.pi / 2, 0, math.pi / 2])
    np.testing.assert_allclose(g.angles[-1], [math.pi / 2, 0, math.pi / 2])
    # the pair together carries the clean vertex's integrated curvature
    clean = meshcurv.compute_curvatures(V_S, F_S)
    assert messy.angle_defect[[v, v2]].sum() == pytest.approx(clean.angle_defect[v], abs=1e-14)
    assert np.isfinite(messy.gaussian[[v, v2]]).all()


def test_zero_length_edge_on_a_flat_grid_gives_zero_curvature_at_both_ends():
    V2, F2 = mc.split_vertex(V_G, F_G, CENTRE)
    messy, _ = mc.assert_unchanged_far_away(V_G, F_G, V2, F2)
    np.testing.assert_allclose(messy.gaussian[[CENTRE, -1]], 0.0, atol=1e-12)
    np.testing.assert_allclose(messy.mean[[CENTRE, -1]], 0.0, atol=1e-12)


def test_all_coincident_corners_get_a_third_of_pi_each():
    V = np.array([[0.0, 0, 0], [0, 0, 0], [0, 0, 0], [1, 0, 0], [0, 1, 0]])
    F = np.array([[0, 1, 2], [0, 3, 4]])
    g = meshcurv.face_geometry(V, F)
    np.testing.assert_allclose(g.angles[0], [math.pi / 3] * 3)
    assert g.degenerate.tolist() == [True, False]


def test_mesh_of_only_degenerate_faces_is_all_nan_and_all_flagged():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]])
    c = meshcurv.compute_curvatures(V, [[0, 1, 2]])
    assert np.isnan(c.gaussian).all() and np.isnan(c.mean).all() and np.isnan(c.k1).all()
    want = (
        fl.BOUNDARY
        | fl.DEGENERATE_FACE_NEARBY
        | fl.ZERO_AREA
        | fl.NORMAL_UNDEFINED
        | fl.FIT_FALLBACK
    )
    assert (c.flags == want).all()
    np.testing.assert_allclose(c.angle_sum, [0, math.pi, 0], atol=1e-15)


def test_degenerate_rule_is_relative_to_the_longest_edge():
    for scale in (1e-30, 1.0, 1e30):
        V = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, 1e-13, 0], [0.5, 1e-11, 0]]) * scale
        degenerate = face_geometry_kernel(V, np.array([[0, 1, 2], [0, 1, 3]]))[4]
        assert degenerate.tolist() == [True, False]


# --- faces that are ignored -----------------------------------------------------------------------


def test_face_with_a_repeated_index_is_ignored():
    far_a, far_b = 0, int(np.argmin(V_S @ V_S[0]))  # antipodal, not adjacent
    F2 = np.vstack([F_S[:100], [[far_a, far_a, far_b]], F_S[100:], [[5, 5, 5]]])
    clean = meshcurv.compute_curvatures(V_S, F_S)
    messy = meshcurv.compute_curvatures(V_S, F2)
    for name in ("gaussian", "mean", "k1", "k2", "normals", "mixed_area", "angle_sum"):
        np.testing.assert_array_equal(getattr(messy, name), getattr(clean, name), err_msg=name)
    expect = np.zeros(V_S.shape[0], dtype=np.uint16)
    expect[[far_a, far_b, 5]] = fl.DEGENERATE_FACE_NEARBY
    np.testing.assert_array_equal(messy.flags, expect)  # not BOUNDARY, not NON_MANIFOLD


def test_vertex_used_only_by_a_repeated_index_face_is_isolated():
    V = np.vstack([V_G, [[9.0, 9, 9]]])
    c = meshcurv.compute_curvatures(V, np.vstack([F_G, [[49, 49, 0]]]))
    assert c.flags[49] & fl.ISOLATED and c.flags[49] & fl.DEGENERATE_FACE_NEARBY
    assert np.isnan(c.gaussian[49])


@pytest.mark.parametrize("reverse", [False, True])
def test_duplicate_face_is_ignored_whatever_its_winding(reverse):
    dup = F_S[[10, 11]][:, ::-1] if reverse else np.roll(F_S[[10, 11]], 1, axis=1)
    F2 = np.vstack([F_S, dup])
    clean = meshcurv.compute_curvatures(V_S, F_S)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no orientation warning: the duplicate is not seen
        messy = meshcurv.compute_curvatures(V_S, F2)
    for name in ("gaussian", "mean", "k1", "normals", "mixed_area"):
        np.testing.assert_array_equal(getattr(messy, name), getattr(clean, name), err_msg=name)
    expect = np.zeros(V_S.shape[0], dtype=np.uint16)
    expect[F_S[[10, 11]].ravel()] = fl.DUPLICATE_FACE
    np.testing.assert_array_equal(messy.flags, expect)
    L = meshcurv.cotangent_laplacian(V_S, F2) - meshcurv.cotangent_laplacian(V_S, F_S)
    assert abs(L).max() == 0


# --- vertices -----------------------------------------------------------------------------------


def clean_defect(V, F):
    return meshcurv.compute_curvatures(V, F, principal=False).angle_defect


def test_isolated_vertices_are_nan_and_flagged_and_change_nothing_else():
    V2 = np.vstack([V_S, [[5.0, 5, 5], [0.0, 0, 0]]])
    messy, compared = mc.assert_unchanged_far_away(V_S, F_S, V2, F_S)
    assert compared.sum() == V_S.shape[0]
    want = fl.ISOLATED | fl.ZERO_AREA | fl.NORMAL_UNDEFINED | fl.FIT_FALLBACK
    assert messy.flags[-2:].tolist() == [want, want]
    for name in ("gaussian", "mean", "angle_defect", "k1", "k2"):
        assert np.isnan(getattr(messy, name)[-2:]).all(), name
    assert messy.mixed_area[-2:].tolist() == [0.0, 0.0]
    # no surface, no integrated curvature: Gauss-Bonnet still holds with nansum
    assert abs(np.nansum(messy.angle_defect) - np.sum(clean_defect(V_S, F_S))) <= 1e-12
    assert np.isnan(messy.normals[-2:]).all() and np.isnan(messy.mean_normal[-2:]).all()
    clean = meshcurv.compute_curvatures(V_S, F_S)
    assert messy.mean_edge_length == clean.mean_edge_length


def test_boundary_vertices_use_the_pi_rule_on_a_flat_grid():
    c = meshcurv.compute_curvatures(V_G, F_G)
    ij = np.argwhere(np.ones((7, 7), bool))
    border = (ij == 0).any(axis=1) | (ij == 6).any(axis=1)
    assert ((c.flags & fl.BOUNDARY) > 0).tolist() == border.tolist()
    assert (c.flags[~border] == 0).all()
    corners = [0, 6, 42, 48]
    edge = border.copy()
    edge[corners] = False
    np.testing.assert_allclose(c.gaussian[~border], 0.0, atol=1e-12)
    np.testing.assert_allclose(c.gaussian[edge], 0.0, atol=1e-12)  # straight boundary: pi - pi
    # a corner turns by pi/2: the boundary rule gives its geodesic turning over its area
    np.testing.assert_allclose(c.gaussian[corners], (math.pi / 2) / c.mixed_area[corners])
    np.testing.assert_allclose(c.mean, 0.0, atol=1e-12)
    assert np.isfinite(c.k1).all()


# --- non-manifold -------------------------------------------------------------------------------


def test_nonmanifold_fin_is_flagged_and_does_not_reach_two_rings_away():
    a, b = CENTRE, CENTRE + 1
    V2 = np.vstack([V_G, [[3.0, 3.5, 1.0]]])
    F2 = np.vstack([F_G, [[a, b, 49]]])
    messy, compared = mc.assert_unchanged_far_away(V_G, F_G, V2, F2)
    assert compared.sum() >= 10
    assert messy.flags[a] == fl.NON_MANIFOLD | fl.BOUNDARY
    assert messy.flags[b] == fl.NON_MANIFOLD | fl.BOUNDARY
    assert messy.flags[49] == fl.BOUNDARY
    assert np.isfinite(messy.gaussian).all() and np.isfinite(messy.mean).all()
    adj = meshcurv.build_adjacency(F2, 50)
    assert adj.edge_face_count.max() == 3 and not adj.is_bowtie.any()


def test_bowtie_vertex_is_found_by_its_fans_and_flagged():
    V_two, F_two, V_glued, F_glued, top = mc.two_spheres_glued_at_a_vertex(V_S, F_S)
    messy, compared = mc.assert_unchanged_far_away(V_two, F_two, V_glued, F_glued)
    assert compared.sum() > 280
    adj = meshcurv.build_adjacency(F_glued, V_glued.shape[0])
    assert adj.fan_count[top] == 2 and (np.delete(adj.fan_count, top) == 1).all()
    assert adj.edge_face_count.max() == 2  # no non-manifold edge: only the fans tell
    # the two fans face opposite ways, so their normals cancel: no normal, no fit, but a K
    assert messy.flags[top] == fl.NON_MANIFOLD | fl.NORMAL_UNDEFINED | fl.FIT_FALLBACK
    assert (np.delete(messy.flags, top) == 0).all()
    assert np.isfinite(messy.gaussian[top]) and np.isnan(messy.mean[top])


def test_bowtie_of_two_open_fans():
    # two triangles fans around vertex 0, one in z = 0 and one in z = 1 planes through 0
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, 0, 1], [0, -1, 1]])
    F = np.array([[0, 1, 2], [0, 2, 3], [0, 4, 5]])
    adj = meshcurv.build_adjacency(F, 6)
    assert adj.fan_count.tolist() == [2, 1, 1, 1, 1, 1]
    c = meshcurv.compute_curvatures(V, F)
    assert c.flags[0] & fl.NON_MANIFOLD and c.flags[0] & fl.BOUNDARY


# --- components and orientation ---------------------------------------------------------------


def test_components_do_not_see_each_other():
    n = V_S.shape[0]
    V2 = np.vstack([V_S, V_S * 0.5 + [4.0, 0, 0]])
    F2 = np.vstack([F_S, F_S + n])
    clean = meshcurv.compute_curvatures(V_S, F_S)
    both = meshcurv.compute_curvatures(V2, F2)
    for name in ("gaussian", "mean", "k1", "k2"):
        np.testing.assert_array_equal(getattr(both, name)[:n], getattr(clean, name))
    scale = {"gaussian": 4.0, "mean": 2.0, "k1": 2.0, "k2": 2.0}
    for name, s in scale.items():
        np.testing.assert_allclose(getattr(both, name)[n:], s * getattr(clean, name), rtol=1e-9)
    assert (both.flags == 0).all()


def test_flipped_face_is_flagged_warned_about_and_repaired_by_orient_faces():
    F2 = F_S.copy()
    F2[17] = F2[17, ::-1]
    with pytest.warns(meshcurv.MeshOrientationWarning, match=r"3 interior edges.*orient_faces"):
        messy, compared = mc.assert_unchanged_far_away(V_S, F_S, V_S, F2)
    assert compared.sum() > 140
    expect = np.zeros(V_S.shape[0], dtype=np.uint16)
    expect[F_S[17]] = fl.INCONSISTENT_ORIENTATION
    np.testing.assert_array_equal(messy.flags, expect)
    fixed = meshcurv.orient_faces(V_S, F2)
    assert fixed.flipped.tolist() == [f == 17 for f in range(F_S.shape[0])]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        repaired = meshcurv.compute_curvatures(V_S, fixed.faces)
    clean = meshcurv.compute_curvatures(V_S, F_S)
    np.testing.assert_allclose(repaired.mean, clean.mean, rtol=1e-12)
    np.testing.assert_allclose(repaired.k1, clean.k1, rtol=1e-10)


def test_one_warning_per_call_whatever_the_number_of_bad_edges():
    F2 = F_S.copy()
    F2[::7] = F2[::7, ::-1]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        meshcurv.compute_curvatures(V_S, F2)
    orientation = [w for w in caught if issubclass(w.category, meshcurv.MeshOrientationWarning)]
    assert len(orientation) == 1
    assert issubclass(meshcurv.MeshOrientationWarning, RuntimeWarning)
    assert orientation[0].filename == __file__  # points at the caller


def test_cancelling_face_normals_make_the_normal_undefined():
    # two faces folded onto each other around vertex 0 (vertex 3 = vertex 1 up to 1e-15)
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1 + 1e-15, 0, 0]])
    c = meshcurv.compute_curvatures(V, [[0, 1, 2], [0, 2, 3]])
    assert np.isnan(c.normals[0]).all() and c.flags[0] & fl.NORMAL_UNDEFINED
    assert np.isnan(c.mean[0]) and np.isnan(c.k1[0])


def test_adjacency_can_keep_every_face_for_the_reference_mode():
    F = np.vstack([F_G, [[0, 0, 1]], F_G[[3]]])
    raw = meshcurv.build_adjacency(F, 49, ignore_unusable=False)
    usable = meshcurv.build_adjacency(F, 49)
    assert raw.vf_indices.size == 3 * F.shape[0] and usable.vf_indices.size == 3 * F_G.shape[0]
    assert not raw.face_ignored.any() and usable.face_ignored.sum() == 2
    assert raw.fan_count[0] == 1 and raw.edge_face_count.max() == 3  # no crash, counts kept
    with pytest.raises(TypeError, match="ignore_unusable must be True or False"):
        meshcurv.build_adjacency(F, 49, ignore_unusable="yes")


def test_duplicates_are_found_around_a_high_valence_vertex():
    # 60 faces share their smallest vertex 0: the bucket is sorted by merge sort, not insertion
    ring = np.arange(1, 62)
    fan = np.column_stack([np.zeros(60, int), ring[:-1], ring[1:]])
    F = np.vstack([fan, fan[[40, 3]][:, ::-1], fan[[40]]])
    adj = meshcurv.build_adjacency(F, 62)
    assert adj.duplicate_of[60:].tolist() == [40, 3, 40]
    assert (adj.duplicate_of[:60] == -1).all() and adj.vf_indices.size == 180


def _duplicates_by_dict(F):
    """Reference: the earliest face with the same vertex set, by a dictionary."""
    first: dict = {}
    out = np.full(len(F), -1)
    for f, face in enumerate(F.tolist()):
        if len(set(face)) < 3:
            continue
        key = tuple(sorted(face))
        if key in first:
            out[f] = first[key]
        else:
            first[key] = f
    return out


@given(
    seed=st.integers(0, 2**32 - 1),
    n_faces=st.integers(1, 150),
    n_vertices=st.sampled_from([4, 6, 40]),
)
@settings(max_examples=60, deadline=None)
def test_face_status_equals_a_dictionary_of_vertex_sets(seed, n_faces, n_vertices):
    # few vertices: big buckets (the Shell sort past 32 faces), many duplicates in any winding
    rng = np.random.default_rng(seed)
    F = rng.integers(0, n_vertices, (n_faces, 3))
    F[rng.random(n_faces) < 0.7, 0] = 0  # most faces in vertex 0's bucket
    repeated, duplicate_of = face_status_kernel(F, n_vertices)
    np.testing.assert_array_equal(repeated, [len(set(f)) < 3 for f in F.tolist()])
    np.testing.assert_array_equal(duplicate_of, _duplicates_by_dict(F))
