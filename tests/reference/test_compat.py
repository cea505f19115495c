"""meshcurv.reference.btm reproduces the C++ reference module's outputs stored in tests/data/btm.

The data and what the reference computes are described in tests/data/btm/README.md (the
provenance note: outputs of the original C++ module on generated meshes).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import meshcurv
from meshcurv.reference import meshes
from meshcurv.reference.btm import (
    BTM_SIGN_GAUSS_THRESHOLD,
    BtmCurvatures,
    btm_curvatures,
    btm_edge_table_kernel,
    btm_eigen_2x2,
    btm_normalize,
    btm_orient_faces,
    btm_solve_3x3,
    ieee_divide,
)

DATA = Path(__file__).parents[1] / "data" / "btm"
INDEX = json.loads((DATA / "index.json").read_text())
NAMES = sorted(INDEX)
REGULAR = [name for name in NAMES if name != "degenerate_test"]
SCALAR_FIELDS = ["gaussian", "mean", "mixed_area", "angle_sum", "k_small", "k_large"]
VALUE_FIELDS = [*SCALAR_FIELDS, "normal"]


def load(name: str) -> dict[str, np.ndarray]:
    with np.load(DATA / f"{name}.npz") as npz:
        return {key: npz[key] for key in npz.files}


def assert_matches(actual, expected, field):
    """Agreement to 1e-9 relative or 1e-12 absolute, elementwise."""
    actual = np.asarray(actual)
    err = np.abs(actual - expected)
    ok = (err <= 1e-12) | (err <= 1e-9 * np.abs(expected))
    assert ok.all(), (
        f"{field}: {np.count_nonzero(~ok)} of {ok.size} values differ, worst "
        f"{err[~ok].max():.3e} at {np.argwhere(~ok)[0].tolist()}"
    )


def assert_directions_match(ours, ref, where, field):
    """Parallel (up to sign) at the vertices ``where``, whatever their lengths."""
    dot = np.abs(np.einsum("ij,ij->i", ours, ref))
    scale = np.linalg.norm(ours, axis=1) * np.linalg.norm(ref, axis=1)
    ok = dot[where] >= (1.0 - 1e-9) * scale[where]
    assert ok.all(), f"{field}: {np.count_nonzero(~ok)} directions differ"


def well_separated(ref) -> np.ndarray:
    """Where the principal directions are defined: |k_large - k_small| > 1e-6 max|k|."""
    k_small, k_large = ref["k_small"], ref["k_large"]
    k_max = np.nanmax(np.abs(np.concatenate([k_small, k_large])))
    return np.abs(k_large - k_small) > 1e-6 * k_max


@pytest.fixture(scope="module")
def results() -> dict[str, tuple[dict, BtmCurvatures]]:
    out = {}
    for name in NAMES:
        ref = load(name)
        with np.errstate(all="ignore"):
            out[name] = ref, btm_curvatures(ref["vertices"], ref["faces"])
    return out


# --- the reference's numbers ---------------------------------------------------------------------


@pytest.mark.parametrize("name", REGULAR)
@pytest.mark.parametrize("field", VALUE_FIELDS)
def test_values_match_reference(results, name, field):
    ref, ours = results[name]
    assert np.isfinite(ref[field]).all()  # these meshes have no degenerate values
    assert_matches(getattr(ours, field), ref[field], field)


@pytest.mark.parametrize("name", REGULAR)
def test_directions_match_reference_up_to_sign(results, name):
    ref, ours = results[name]
    separated = well_separated(ref)
    for field in ("dir_small", "dir_large"):
        assert_directions_match(getattr(ours, field), ref[field], separated, field)


@pytest.mark.parametrize("name", NAMES)
def test_directions_match_even_where_the_pair_is_ill_defined(results, name):
    # same frame, same sums, same special cases: even at umbilics and fallbacks the
    # directions are the reference's
    ref, ours = results[name]
    everywhere = np.ones(ref["vertices"].shape[0], bool)
    for field in ("dir_small", "dir_large"):
        assert_directions_match(getattr(ours, field), ref[field], everywhere, field)
        assert_matches(
            np.linalg.norm(getattr(ours, field), axis=1), np.linalg.norm(ref[field], axis=1), field
        )


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("field", ["is_boundary", "sign_gauss"])
def test_flags_match_reference_exactly(results, name, field):
    ref, ours = results[name]
    actual = getattr(ours, field)
    assert actual.dtype == ref[field].dtype
    np.testing.assert_array_equal(actual, ref[field])


@pytest.mark.parametrize("field", [*VALUE_FIELDS, "dir_small", "dir_large"])
def test_degenerate_input_matches_reference_including_nan_and_inf(results, field):
    ref, ours = results["degenerate_test"]
    expected = ref[field]
    actual = getattr(ours, field)
    np.testing.assert_array_equal(np.isnan(actual), np.isnan(expected))
    np.testing.assert_array_equal(np.isposinf(actual), np.isposinf(expected))
    np.testing.assert_array_equal(np.isneginf(actual), np.isneginf(expected))
    finite = np.isfinite(expected)
    assert_matches(actual[finite], expected[finite], field)


def test_degenerate_probe_really_has_nan_and_inf(results):
    ref, _ = results["degenerate_test"]
    assert np.isnan(ref["mixed_area"]).any() and np.isinf(ref["gaussian"]).any()
    assert np.isnan(ref["mean"]).any()


def test_the_pair_is_ordered_by_absolute_value_not_by_value(results):
    ref, ours = results["saddle_21_jitter"]
    assert (np.abs(ours.k_small) <= np.abs(ours.k_large)).all()
    # on a saddle (k1 > 0 > k2) either one can be the smaller in size
    assert (ours.k_small > ours.k_large).sum() > 100 and (ours.k_small < ours.k_large).sum() > 100
    k1, k2, dir1, dir2 = ours.by_value()
    assert (k1 >= k2).all()
    np.testing.assert_array_equal(np.maximum(ours.k_small, ours.k_large), k1)
    swapped = ours.k_small > ours.k_large
    np.testing.assert_array_equal(dir1[swapped], ours.dir_small[swapped])
    np.testing.assert_array_equal(dir1[~swapped], ours.dir_large[~swapped])
    np.testing.assert_array_equal(dir2[swapped], ours.dir_large[swapped])


def test_tiny_sphere_shows_the_absolute_thresholds(results):
    ref, ours = results["tiny_sphere"]
    # normalize() left the normals and frames at their raw length (about 1e-5)...
    lengths = np.linalg.norm(ours.normal, axis=1)
    assert lengths.max() < 1e-4
    assert np.linalg.norm(ours.dir_small, axis=1).max() < 1e-4
    # ...so every fit falls back (pivot < 1e-12) and gives k = 0, as in the reference
    assert ours.fit_fallback.all()
    assert (ours.k_small == 0).all() and (ref["k_large"] == 0).all()
    # while the default pipeline, free of absolute thresholds, sees a sphere of radius 0.01
    default = meshcurv.compute_curvatures(ref["vertices"], ref["faces"])
    np.testing.assert_allclose(default.k1, 100.0, rtol=0.05)
    np.testing.assert_allclose(default.k2, 100.0, rtol=0.05)


def test_sign_gauss_threshold():
    gaussian = np.array([0.5, -0.5, 0.019, -0.019, 0.02, -0.02, 0.0, np.nan, np.inf, -np.inf])
    from meshcurv.reference.btm import _sign_gauss

    np.testing.assert_array_equal(_sign_gauss(gaussian), [1, -1, 0, 0, 1, -1, 0, 0, 1, -1])
    assert BTM_SIGN_GAUSS_THRESHOLD == 0.02


# --- the orientation pass ------------------------------------------------------------------------


@pytest.mark.parametrize("name", NAMES)
def test_orientation_pass_reproduces_reference_faces(name):
    ref = load(name)
    faces, flipped = btm_orient_faces(ref["vertices"], ref["faces_input"], return_flipped=True)
    np.testing.assert_array_equal(faces, ref["faces"])
    assert flipped == bool(INDEX[name]["flipped_by_volume_test"][0])
    assert isinstance(btm_orient_faces(ref["vertices"], ref["faces_input"]), np.ndarray)


@pytest.mark.parametrize("name", ["saddle_21_jitter", "degenerate_test", "two_components"])
def test_orient_option_computes_on_the_oriented_faces(results, name):
    ref, on_oriented = results[name]
    with np.errstate(all="ignore"):
        ours = btm_curvatures(ref["vertices"], ref["faces_input"], orient=True)
    np.testing.assert_array_equal(ours.faces, ref["faces"])
    assert ours.flipped == bool(INDEX[name]["flipped_by_volume_test"][0])
    assert on_oriented.flipped is None
    for field in [*VALUE_FIELDS, "dir_small", "dir_large", "is_boundary", "sign_gauss"]:
        np.testing.assert_array_equal(getattr(ours, field), getattr(on_oriented, field))


def consistently_oriented(F) -> bool:
    """Every edge with two faces is run through in opposite directions."""
    directed = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    as_set = {tuple(e) for e in directed.tolist()}
    return len(as_set) == directed.shape[0]  # no directed edge twice


def signed_volume(V, F):
    P = V[F]
    return np.einsum("ij,ij->i", P[:, 0], np.cross(P[:, 1], P[:, 2])).sum() / 6.0


SPHERE = meshes.icosphere(1)
TWO = meshes.two_spheres(1, offset=3.0)


@given(st.lists(st.booleans(), min_size=SPHERE.faces.shape[0], max_size=SPHERE.faces.shape[0]))
def test_orientation_repairs_random_flips_of_a_closed_mesh(flip):
    F = SPHERE.faces.copy()
    F[flip] = F[flip][:, [0, 2, 1]]
    np.testing.assert_array_equal(btm_orient_faces(SPHERE.vertices, F), SPHERE.faces)


@given(st.lists(st.booleans(), min_size=TWO.faces.shape[0], max_size=TWO.faces.shape[0]))
def test_orientation_leaves_components_face_0_cannot_reach(flip):
    F = TWO.faces.copy()
    F[flip] = F[flip][:, [0, 2, 1]]
    oriented = btm_orient_faces(TWO.vertices, F)
    first = TWO.faces.shape[0] // 2  # faces of the first sphere, which holds face 0
    assert consistently_oriented(oriented[:first])
    # the second sphere keeps its (random) windings, up to the one global flip
    second_kept = np.array_equal(oriented[first:], F[first:])
    second_flipped = np.array_equal(oriented[first:], F[first:][:, [0, 2, 1]])
    assert second_kept or second_flipped
    globally_flipped = second_flipped and not second_kept
    assert signed_volume(TWO.vertices, oriented) >= 0 or not globally_flipped


def test_orientation_volume_test_depends_on_the_origin():
    bowl = meshes.height_field("bowl", n=7)
    F = bowl.faces
    # z = (x^2 + y^2)/2 wound with the normal up: p . n = (z - x z_x - y z_y) / W < 0, so the
    # signed volume about the origin is negative and the reference flips the normal down...
    np.testing.assert_array_equal(btm_orient_faces(bowl.vertices, F), F[:, [0, 2, 1]])
    # ...but with the origin 10 below the bowl p . n > 0 and the same mesh keeps its winding
    np.testing.assert_array_equal(btm_orient_faces(bowl.vertices + [0.0, 0.0, 10.0], F), F)


# --- faces that name a vertex twice (reproduced from the reference's source) ---------------------


def test_face_naming_a_vertex_twice():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [3, 3, 3]])
    F = np.array([[0, 1, 2], [1, 3, 2], [4, 4, 3]])
    adj = meshcurv.build_adjacency(F, 5, ignore_unusable=False)  # the reference keeps it
    _, counts, is_boundary, has_self_edge = btm_edge_table_kernel(F, adj.vv_indptr, adj.vv_indices)
    np.testing.assert_array_equal(has_self_edge, [False, False, False, False, True])
    # edge {3, 4} records face 2 twice, so it is not a boundary edge; the self-edge {4, 4} is
    p34 = adj.vv_indptr[3] + list(adj.vv_indices[adj.vv_indptr[3] : adj.vv_indptr[4]]).index(4)
    assert counts[p34] == 2
    np.testing.assert_array_equal(is_boundary, [True, True, True, True, True])
    with np.errstate(all="ignore"):
        b = btm_curvatures(V, F)
    assert np.isnan(b.mixed_area[4]) and np.isnan(b.mixed_area[3])
    assert b.angle_sum[4] == 0.0
    # vertex 4 has one neighbour plus itself: fewer than 3, so the fit falls back
    assert b.fit_fallback[4] and b.k_small[4] == 0.0
    np.testing.assert_allclose(b.mixed_area[:3], btm_curvatures(V, F[:2]).mixed_area[:3])


# --- small kernels -------------------------------------------------------------------------------


def test_normalize_leaves_short_vectors_unchanged():
    assert btm_normalize(3.0, 4.0, 0.0) == (0.6000000000000001, 0.8, 0.0)  # times 1/5
    assert btm_normalize(3e-5, 4e-5, 0.0) == (3e-5, 4e-5, 0.0)  # length 5e-5 <= 1e-4
    assert btm_normalize(1e-4, 0.0, 0.0) == (1e-4, 0.0, 0.0)  # exactly at the threshold
    assert btm_normalize(0.0, 0.0, 0.0) == (0.0, 0.0, 0.0)


def test_eigen_special_case_swaps_directions_of_a_diagonal_matrix():
    l1, l2, v1x, v1y, v2x, v2y = btm_eigen_2x2(1.0, 0.0, 3.0)
    assert (l1, l2) == (3.0, 1.0)
    assert (v1x, v1y) == (1.0, 0.0)  # belongs to 1.0, not to l1 = 3.0
    assert (v2x, v2y) == (-0.0, 1.0)
    l1, l2, v1x, v1y, _, _ = btm_eigen_2x2(1.0, 0.5, 3.0)
    assert np.allclose(np.array([[1.0, 0.5], [0.5, 3.0]]) @ [v1x, v1y], l1 * np.array([v1x, v1y]))


@pytest.mark.parametrize(
    "A",
    [
        [[1e-3, 2.0, 0.0], [3.0, 1.0, 1.0], [0.0, 1.0, 4.0]],  # column 0 pivot in row 1
        [[1.0, 0.0, 0.0], [2.0, 1.0, 0.0], [5.0, 1.0, 1.0]],  # column 0 pivot in row 2
        [[4.0, 1.0, 0.0], [2.0, 0.5, 1.0], [0.0, 3.0, 1.0]],  # column 1: rows 1 and 2 swap
        [[2.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 2.0]],  # no swap (the fit's shape)
    ],
)
def test_solve_3x3_is_gaussian_elimination_with_partial_pivoting(A):
    A = np.array(A)
    b = np.array([1.0, 2.0, 3.0])
    ok, *x = btm_solve_3x3(*np.column_stack([A, b]).ravel())
    assert ok
    np.testing.assert_allclose(x, np.linalg.solve(A, b), rtol=1e-13, atol=1e-14)


@pytest.mark.parametrize(
    "A",
    [
        np.eye(3) * 1e-13,  # column 0 pivot too small
        [[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, 1.0]],  # column 1 pivot is 0
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1e-13]],  # only the last pivot is small
    ],
)
def test_solve_3x3_gives_up_on_a_small_pivot(A):
    A = np.array(A)
    ok, *x = btm_solve_3x3(*np.column_stack([A, [1.0, 2.0, 3.0]]).ravel())
    assert not ok and x == [0.0, 0.0, 0.0]


def test_ieee_divide():
    with np.errstate(all="ignore"):
        assert ieee_divide(1.0, 0.0) == np.inf
        assert ieee_divide(-1.0, 0.0) == -np.inf
        assert np.isnan(ieee_divide(0.0, 0.0))
    assert ieee_divide(1.0, 4.0) == 0.25


# --- the default pipeline differs where it should ------------------------------------------------


def rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


def test_default_pipeline_differs_from_reference_and_is_closer_to_the_truth(results):
    ref, ours = results["ellipsoid_s3"]
    truth = meshes.ellipsoid(3, axes=(3.0, 2.0, 1.0))
    np.testing.assert_allclose(truth.vertices, ref["vertices"], atol=1e-12)
    default = meshcurv.compute_curvatures(ref["vertices"], ref["faces"])
    assert not np.allclose(default.mixed_area, ref["mixed_area"], rtol=1e-3)
    assert not np.allclose(default.gaussian, ref["gaussian"], rtol=1e-3)
    assert not np.allclose(default.mean, -ref["mean"], rtol=1e-3)
    assert not np.allclose(default.normals, ref["normal"], rtol=1e-6)
    # K and H: the formulas differ (areas, normals) and the default is far closer
    assert rms(default.gaussian - truth.gaussian) < 0.1 * rms(ref["gaussian"] - truth.gaussian)
    # (the reference's H has the opposite sign)
    assert rms(default.mean - truth.mean) < 0.1 * rms(-ref["mean"] - truth.mean)
    # k1, k2: the same normal-difference fit, on different normals (the reference's unweighted,
    # the default's Max-weighted): different values, neither uniformly closer on this mesh
    k1_ref, k2_ref, _, _ = ours.by_value()
    assert not np.allclose(default.k1, k1_ref, rtol=1e-3)
    assert not np.allclose(default.k2, k2_ref, rtol=1e-3)
    # with unweighted normals the default fit gives the reference's pair (ordered by value)
    uniform = meshcurv.compute_curvatures(
        ref["vertices"],
        ref["faces"],
        normal_weighting="uniform",
        fit_normal_weighting="uniform",
        estimator="lsq",
    )
    np.testing.assert_allclose(uniform.k1, k1_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(uniform.k2, k2_ref, rtol=0, atol=1e-12)
    # Meyer's mixed areas tile the surface; the reference's are about 1.25x too large
    ratio = np.median(ref["mixed_area"] / default.mixed_area)
    assert 1.1 < ratio < 1.4


# --- input handling ------------------------------------------------------------------------------


def test_inputs_are_not_modified_and_any_dtype_works(results):
    ref, expected = results["two_components"]
    V = ref["vertices"].astype(np.float32)
    F = ref["faces"].astype(np.int32)
    V0, F0 = V.copy(), F.copy()
    got = btm_curvatures(V, F, orient=True)
    btm_orient_faces(V, F)
    np.testing.assert_array_equal(V, V0)
    np.testing.assert_array_equal(F, F0)
    assert got.faces.dtype == np.int64 and got.gaussian.dtype == np.float64
    # float32 positions are different positions: close to, not equal to, the float64 results
    np.testing.assert_allclose(got.mixed_area, expected.mixed_area, rtol=1e-5)
    F64 = ref["faces"].copy()
    out = btm_curvatures(ref["vertices"], F64)
    assert out.faces is not F64
    np.testing.assert_array_equal(F64, ref["faces"])


def test_bad_input_raises():
    V = np.zeros((3, 3))
    with pytest.raises(TypeError, match="orient must be True or False"):
        btm_curvatures(V, [[0, 1, 2]], orient="yes")
    with pytest.raises(ValueError, match="faces must have shape"):
        btm_curvatures(V, [[0, 1, 2, 0]])
    with pytest.raises(ValueError, match="vertices must have shape"):
        btm_orient_faces(np.zeros((3, 2)), [[0, 1, 2]])
    with pytest.raises(ValueError, match="index 3"):
        btm_orient_faces(V, [[0, 1, 3]])


def test_orient_faces_refuses_faces_first():
    V = SPHERE.vertices
    F = SPHERE.faces[:, [0, 2, 1]]
    with pytest.raises(TypeError, match="faces"):
        btm_orient_faces(F, V)


@pytest.mark.skipif(
    os.environ.get("NUMBA_DISABLE_JIT", "0") == "1", reason="the whole suite runs without the JIT"
)
def test_runs_and_matches_with_the_jit_disabled():
    # covers the kernels as plain Python (where ieee_divide keeps the NaN/inf of item 10)
    script = (
        "import numpy as np, sys\n"
        "from meshcurv.reference.btm import btm_curvatures\n"
        "for name in ('degenerate_test', 'bowl_21'):\n"
        f"    d = np.load(r'{DATA}/' + name + '.npz')\n"
        "    with np.errstate(all='ignore'):\n"
        "        b = btm_curvatures(d['vertices'], d['faces_input'], orient=True)\n"
        "    for k in ('gaussian', 'mean', 'mixed_area', 'angle_sum', 'k_small', 'k_large',\n"
        "              'normal', 'dir_small', 'dir_large', 'sign_gauss', 'is_boundary'):\n"
        "        x, r = getattr(b, k), d[k]\n"
        "        same = np.isclose(x, r, rtol=1e-9, atol=1e-12, equal_nan=True) | (x == r)\n"
        "        if not same.all():\n"
        "            sys.exit(f'{name} {k} differs')\n"
    )
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    env["PYTHONPATH"] = os.pathsep.join(
        [str(Path(meshcurv.__file__).parents[1]), env.get("PYTHONPATH", "")]
    )
    done = subprocess.run(
        [sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr + done.stdout


def test_eigen_special_case_swaps_directions_on_the_regular_torus(results):
    # at vertices where the fitted s12 vanishes the reference pairs k_large with the wrong
    # direction (item 8); the default pipeline does not
    ref, ours = results["torus_40x20"]
    truth = meshes.torus(40, 20, diagonal="alternate")
    np.testing.assert_allclose(truth.vertices, ref["vertices"], atol=1e-12)
    wrong = np.abs(np.einsum("ij,ij->i", ours.dir_large, truth.dir1)) < 0.5
    assert 0.3 < wrong.mean() < 0.4
    default = meshcurv.compute_curvatures(ref["vertices"], ref["faces"])
    assert (np.abs(np.einsum("ij,ij->i", default.dir1, truth.dir1)) > 0.9).all()
