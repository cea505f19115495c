"""orient_faces: consistent orientation in every component, outward where closed."""

import messy_cases as mc
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import meshcurv
from meshcurv.reference import meshes

SPHERE = meshes.icosphere(2)
TORUS = meshes.torus(16, 8, jitter=0.1, seed=3)


def same_orientation(A, B):
    """Row-wise: ``A[f]`` is a cyclic rotation of ``B[f]``."""
    return np.any([(np.roll(A, k, axis=1) == B).all(axis=1) for k in range(3)], axis=0)


def flip_rows(F, mask):
    out = F.copy()
    out[mask] = out[mask][:, ::-1]
    return out


@pytest.mark.parametrize("mesh", [SPHERE, TORUS], ids=["sphere", "torus"])
@given(seed=st.integers(0, 2**32 - 1), fraction=st.sampled_from([0.05, 0.5, 0.9, 1.0]))
def test_random_flips_of_a_closed_mesh_are_undone_outward(mesh, seed, fraction):
    rng = np.random.default_rng(seed)
    flips = rng.random(mesh.n_faces) < fraction
    o = meshcurv.orient_faces(mesh.vertices, flip_rows(mesh.faces, flips))
    assert same_orientation(o.faces, mesh.faces).all()
    np.testing.assert_array_equal(o.flipped, flips)
    assert o.orientable and o.n_components == 1 and o.component_closed.tolist() == [True]
    assert o.component_volume[0] > 0


def test_each_component_is_oriented_on_its_own():
    # the C++ reference searched from face 0 only: a second component kept its errors
    two = meshes.two_spheres(2)
    n_half = two.n_faces // 2
    rng = np.random.default_rng(7)
    flips = np.r_[rng.random(n_half) < 0.3, np.ones(n_half, bool)]  # second one inside out
    o = meshcurv.orient_faces(two.vertices, flip_rows(two.faces, flips))
    assert same_orientation(o.faces, two.faces).all()
    assert o.n_components == 2 and o.orientable
    assert (o.component_volume > 0).all()
    assert np.unique(o.component[:n_half]).size == 1 and o.component[0] != o.component[-1]


def test_open_component_keeps_its_majority_orientation():
    V, F = mc.grid(6)
    flips = np.zeros(F.shape[0], bool)
    flips[[3, 9, 20]] = True
    o = meshcurv.orient_faces(V, flip_rows(F, flips))
    np.testing.assert_array_equal(o.flipped, flips)
    assert o.component_closed.tolist() == [False] and np.isnan(o.component_volume[0])
    # flipping everything but three faces: the three are flipped instead (fewest flips)
    o = meshcurv.orient_faces(V, flip_rows(F, ~flips))
    np.testing.assert_array_equal(o.flipped, flips)


def test_mobius_strip_has_no_consistent_orientation():
    V, F = mc.mobius(24)
    o = meshcurv.orient_faces(V, F)
    assert not o.orientable
    assert o.component_orientable.tolist() == [False]
    assert np.isnan(o.component_volume[0])
    adj = meshcurv.build_adjacency(o.faces, V.shape[0])
    assert adj.n_inconsistent_edges >= 1  # a seam remains wherever it is put
    report = meshcurv.inspect_mesh(V, F)
    assert not report.orientable and report.genus is None


def test_nonmanifold_edges_are_not_crossed():
    # a book with three pages on edge 0-1: three components, each left as it is
    V = np.array([[0.0, 0, 0], [0, 0, 1], [1, 0, 0], [-1, 0.1, 0], [0, 1, 0]])
    F = np.array([[0, 1, 2], [1, 0, 3], [1, 0, 4]])
    o = meshcurv.orient_faces(V, F)
    assert o.n_components == 3 and o.n_flipped == 0 and o.orientable


def test_bowtie_spheres_are_both_turned_outward():
    _, _, V, F, _ = mc.two_spheres_glued_at_a_vertex(SPHERE.vertices, SPHERE.faces)
    half = F.shape[0] // 2
    flips = np.r_[np.zeros(half, bool), np.ones(F.shape[0] - half, bool)]
    o = meshcurv.orient_faces(V, flip_rows(F, flips))
    np.testing.assert_array_equal(o.flipped, flips)
    assert o.n_components == 2 and (o.component_volume > 0).all()


def test_duplicates_follow_their_original_and_repeated_index_faces_are_left_alone():
    F = SPHERE.faces
    messy = np.vstack([flip_rows(F, np.arange(F.shape[0]) == 4), F[[4]], F[[9]][:, ::-1]])
    messy = np.vstack([messy, [[1, 1, 2]]])
    o = meshcurv.orient_faces(SPHERE.vertices, messy)
    m = F.shape[0]
    assert same_orientation(o.faces[:m], F).all()
    assert same_orientation(o.faces[m : m + 2], F[[4, 9]]).all()
    assert o.flipped[m:].tolist() == [False, True, False]
    assert o.faces[-1].tolist() == [1, 1, 2] and o.component[-1] == -1
    assert o.component[m] == o.component[4]


def test_far_from_the_origin_the_volume_sign_is_still_right():
    V = SPHERE.vertices * 1e-3 + 1e6  # tiny sphere far away: naive volume sums cancel badly
    o = meshcurv.orient_faces(V, SPHERE.faces[:, ::-1])
    assert o.flipped.all() and o.component_volume[0] > 0


def test_flat_double_sided_sheet_keeps_the_majority():
    V, F = mc.grid(4)
    both = np.vstack([F, F[:, ::-1] + 0])  # duplicates: ignored, so this is just the sheet
    o = meshcurv.orient_faces(V, both)
    assert o.n_components == 1 and not o.flipped[: F.shape[0]].any()
    assert o.flipped[F.shape[0] :].all()  # the reversed copies follow their originals


def test_orient_faces_does_not_modify_its_input():
    F = flip_rows(SPHERE.faces, np.arange(SPHERE.n_faces) % 3 == 0)
    F_copy = F.copy()
    V = SPHERE.vertices.copy()
    o = meshcurv.orient_faces(V, F)
    np.testing.assert_array_equal(F, F_copy)
    np.testing.assert_array_equal(V, SPHERE.vertices)
    assert o.n_flipped > 0 and not np.shares_memory(o.faces, F)
