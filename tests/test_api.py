"""The public API functions: the error path of each argument, and odd inputs that simply work."""

import numpy as np
import pytest

import meshcurv
from meshcurv.reference import meshes

MESH = meshes.torus(10, 6)


@pytest.mark.parametrize(
    ("vertices", "faces", "error", "words"),
    [
        (np.zeros((4, 2)), [[0, 1, 2]], ValueError, "vertices must have shape"),
        (np.zeros(12), [[0, 1, 2]], ValueError, "vertices must have shape"),
        (np.zeros((0, 3)), [[0, 1, 2]], ValueError, "vertices is empty"),
        (np.eye(3), np.zeros((0, 3), int), ValueError, "faces is empty"),
        (np.eye(3), [[0, 1, 2, 0]], ValueError, "triangulate"),
        (np.eye(3), [0, 1, 2], ValueError, "faces must have shape"),
        (np.eye(3), [[0.0, 1.5, 2.0]], TypeError, "not whole numbers"),
        (np.eye(3), [[0, 1, 3]], ValueError, "out-of-range"),
        (np.eye(3), [[0, -1, 2]], ValueError, "negative index"),
        ([[0, 0, np.nan], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], ValueError, "NaN or infinite"),
        ([[0, 0, np.inf], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], ValueError, "first at index 0"),
        (np.eye(3).astype(complex), [[0, 1, 2]], TypeError, "complex"),
        (np.array([["a", "b", "c"]] * 3), [[0, 1, 2]], TypeError, "real numbers"),
        (np.eye(3), [["a", "b", "c"]], TypeError, "integer vertex indices"),
        (np.eye(3), np.array([[0, 1, 2], [0, 1]], dtype=object), TypeError, "dtype object"),
    ],
)
def test_bad_input_raises_with_a_clear_message(vertices, faces, error, words):
    with pytest.raises(error, match=words):
        meshcurv.compute_curvatures(vertices, faces)


def test_ragged_nested_list_is_reported():
    with pytest.raises((ValueError, TypeError), match="rectangular|dtype object"):
        meshcurv.compute_curvatures(np.eye(3), [[0, 1, 2], [0, 1]])


def test_inputs_are_never_modified():
    V = MESH.vertices.copy()
    F = MESH.faces.copy()
    meshcurv.compute_curvatures(V, F)
    np.testing.assert_array_equal(V, MESH.vertices)
    np.testing.assert_array_equal(F, MESH.faces)


def test_result_does_not_alias_the_input():
    F = MESH.faces.copy()
    adj = meshcurv.build_adjacency(F, MESH.n_vertices)
    F[0] = [0, 0, 0]
    assert not np.array_equal(adj.faces[0], [0, 0, 0])


@pytest.mark.parametrize(
    "convert",
    [
        lambda V, F: (V.astype(np.float32), F.astype(np.int32)),
        lambda V, F: (np.asfortranarray(V), np.asfortranarray(F)),
        lambda V, F: (V.astype(">f8"), F.astype(">i4")),
        lambda V, F: (V.tolist(), F.tolist()),
        lambda V, F: (V, F.astype(np.uint32)),
        lambda V, F: (V, F.astype(np.float64)),
    ],
)
def test_other_dtypes_and_layouts_just_work(convert):
    V, F = convert(MESH.vertices, MESH.faces)
    c = meshcurv.compute_curvatures(V, F)
    ref = meshcurv.compute_curvatures(np.asarray(V, dtype=np.float64), MESH.faces)
    np.testing.assert_allclose(c.mean, ref.mean, rtol=1e-12)
    assert c.gaussian.dtype == np.float64


def test_read_only_inputs_work():
    V = MESH.vertices.copy()
    F = MESH.faces.copy()
    V.setflags(write=False)
    F.setflags(write=False)
    c = meshcurv.compute_curvatures(V, F)
    assert np.isfinite(c.gaussian).all()


def test_stage_functions_agree_with_compute_curvatures():
    V, F = MESH.vertices, MESH.faces
    c = meshcurv.compute_curvatures(V, F)  # the same default estimator as principal_curvatures
    np.testing.assert_array_equal(meshcurv.gaussian_curvature(V, F), c.gaussian)
    np.testing.assert_array_equal(meshcurv.mean_curvature(V, F), c.mean)
    np.testing.assert_array_equal(meshcurv.mixed_area(V, F), c.mixed_area)
    np.testing.assert_array_equal(meshcurv.angle_sum(V, F), c.angle_sum)
    np.testing.assert_array_equal(meshcurv.angle_defect(V, F), c.angle_defect)
    np.testing.assert_array_equal(meshcurv.vertex_normals(V, F), c.normals)
    k1, k2, dir1, dir2 = meshcurv.principal_curvatures(V, F)
    np.testing.assert_array_equal(k1, c.k1)
    np.testing.assert_array_equal(dir2, c.dir2)


def test_flags_text():
    assert meshcurv.describe_flags(0) == "OK"
    assert meshcurv.describe_flags(meshcurv.mesh.flags.BOUNDARY | meshcurv.mesh.flags.ISOLATED) == (
        "ISOLATED|BOUNDARY"
    )
    assert "UNKNOWN" in meshcurv.describe_flags(1 << 15)
    counts = meshcurv.mesh.flags.count_flags(np.array([2, 2, 0], dtype=np.uint16))
    assert counts["BOUNDARY"] == 2 and counts["ISOLATED"] == 0


def test_warmup_runs():
    meshcurv.warmup()
