"""meshcurv._validate: input errors raise before any kernel runs; odd valid inputs are kept."""

import numpy as np
import pytest

import meshcurv
from meshcurv._validate import check_faces
from meshcurv.config import MAX_ABS_COORDINATE
from meshcurv.mesh.topology import fans_and_orientation_kernel
from meshcurv.reference import meshes
from meshcurv.stages.geometry import face_geometry_kernel

MESH = meshes.icosphere(1)
TRI_V = np.eye(3)
TRI_F = [[0, 1, 2]]

ENTRY_POINTS = {
    "compute_curvatures": meshcurv.compute_curvatures,
    "orient_faces": meshcurv.orient_faces,
    "inspect_mesh": meshcurv.inspect_mesh,
    "mean_curvature": meshcurv.mean_curvature,
    "cotangent_laplacian": meshcurv.cotangent_laplacian,
}

RAGGED = [[0, 1, 2], [0, 1, 2, 3]]

CASES = {
    # vertices: dimensions and columns
    "vertices 1-D": (np.zeros(9), TRI_F, ValueError, ["vertices", r"\(n, 3\)", "reshape"]),
    "vertices 3-D": (np.zeros((2, 3, 3)), TRI_F, ValueError, ["vertices", "one mesh at a time"]),
    "vertices 2 columns": (np.zeros((3, 2)), TRI_F, ValueError, ["vertices", "z column"]),
    "vertices 4 columns": (np.zeros((3, 4)), TRI_F, ValueError, ["vertices", "homogeneous"]),
    "vertices 5 columns": (np.zeros((3, 5)), TRI_F, ValueError, ["vertices", r"\(n, 3\)"]),
    # vertices: dtypes
    "vertices strings": (np.full((3, 3), "a"), TRI_F, TypeError, ["vertices", "real numbers"]),
    "vertices bool": (np.ones((3, 3), bool), TRI_F, TypeError, ["vertices", "boolean"]),
    "vertices complex": (TRI_V.astype(complex), TRI_F, TypeError, ["vertices", "complex"]),
    "vertices object": (TRI_V.astype(object), TRI_F, TypeError, ["vertices", "dtype object"]),
    "vertices ragged": ([[0, 0, 0], [1, 0]], TRI_F, ValueError, ["vertices", "rectangular"]),
    "vertices None": (None, TRI_F, TypeError, ["vertices is None"]),
    # vertices: content
    "vertices empty": (np.zeros((0, 3)), TRI_F, ValueError, ["vertices is empty"]),
    "vertices empty list": ([], TRI_F, ValueError, ["vertices is empty"]),
    "vertices NaN": (
        [[0, 0, 0], [1, 0, np.nan], [0, 1, np.nan], [0, 0, 1]],
        TRI_F,
        ValueError,
        ["NaN or infinite", "in 2 vertices", "first at index 1"],
    ),
    "vertices inf": (
        [[0, 0, 0], [1, 0, 0], [0, -np.inf, 0]],
        TRI_F,
        ValueError,
        ["NaN or infinite", "in 1 vertices", "first at index 2"],
    ),
    "vertices too large": (
        TRI_V * 10 * MAX_ABS_COORDINATE,
        TRI_F,
        ValueError,
        ["vertices", "coordinates up to", "divide"],
    ),
    "vertices too small": (TRI_V * 1e-140, TRI_F, ValueError, ["span only", "multiply"]),
    # faces: dimensions and columns
    "faces 1-D": (TRI_V, [0, 1, 2], ValueError, ["faces", r"\(m, 3\)", "reshape"]),
    "faces 3-D": (TRI_V, np.zeros((1, 1, 3), int), ValueError, ["faces", r"\(m, 3\)"]),
    "faces quads": (np.zeros((4, 3)), [[0, 1, 2, 3]], ValueError, ["quads", "triangulate"]),
    "faces pentagons": (np.zeros((5, 3)), [[0, 1, 2, 3, 4]], ValueError, ["5-gons", "triangulate"]),
    "faces edges": (TRI_V, [[0, 1], [1, 2]], ValueError, ["faces", "edges"]),
    "faces one column": (TRI_V, [[0], [1]], ValueError, ["faces", "three vertex indices"]),
    "faces no columns": (TRI_V, np.zeros((2, 0), int), ValueError, ["references no vertices"]),
    # faces: dtypes
    "faces strings": (TRI_V, [["a", "b", "c"]], TypeError, ["faces", "integer vertex indices"]),
    "faces bool": (TRI_V, np.ones((1, 3), bool), TypeError, ["faces", "boolean"]),
    "faces complex": (TRI_V, np.array(TRI_F, complex), TypeError, ["faces", "complex"]),
    "faces object": (TRI_V, np.array(TRI_F, object), TypeError, ["faces", "dtype object"]),
    "faces ragged": (np.zeros((4, 3)), RAGGED, ValueError, ["faces", "rectangular", "triangulate"]),
    "faces ragged object": (
        np.zeros((4, 3)),
        np.array(RAGGED, dtype=object),
        TypeError,
        ["faces", "dtype object", "triangulate"],
    ),
    "faces None": (TRI_V, None, (TypeError, ValueError), ["faces is None|no faces"]),
    "faces fractional": (TRI_V, [[0.0, 1.5, 2.0]], TypeError, ["not whole numbers", "1.5"]),
    "faces float NaN": (TRI_V, [[0.0, np.nan, 2.0]], TypeError, ["not whole numbers", "face 0"]),
    # faces: content
    "faces empty": (TRI_V, np.zeros((0, 3), int), ValueError, ["faces is empty"]),
    "faces empty list": (TRI_V, [], ValueError, ["faces is empty"]),
    "faces out of range": (
        TRI_V,
        [[0, 1, 2], [0, 1, 3]],
        ValueError,
        ["index 3", "face 1", "only 3 vertices"],
    ),
    "faces one-based": (TRI_V, [[1, 2, 3]], ValueError, ["1-based", "subtract 1"]),
    "faces negative": (TRI_V, [[0, 1, 2], [0, -1, 2]], ValueError, ["negative index -1", "face 1"]),
    "faces huge float": (TRI_V, [[0.0, 1.0, 1e30]], ValueError, ["out-of-range", "only 3"]),
    "faces huge uint64": (
        TRI_V,
        np.array([[0, 1, 2**63 + 5]], dtype=np.uint64),
        ValueError,
        ["out-of-range"],
    ),
}


@pytest.mark.parametrize("entry", sorted(ENTRY_POINTS))
@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_input_raises_naming_argument_problem_and_fix(case, entry):
    vertices, faces, error, words = CASES[case]
    with pytest.raises(error) as info:
        ENTRY_POINTS[entry](vertices, faces)
    for word in words:
        assert info.match(word), (case, str(info.value))


def test_all_vertices_at_one_point_is_not_too_small_but_flagged():
    c = meshcurv.compute_curvatures(np.zeros((3, 3)), TRI_F)
    assert (c.flags & meshcurv.mesh.flags.ZERO_AREA).all() and np.isnan(c.gaussian).all()


def test_faces_without_vertices_are_rejected():
    with pytest.raises(ValueError, match="no vertices"):
        check_faces(TRI_F, 0)


def test_errors_are_raised_before_any_kernel_runs(monkeypatch):
    import meshcurv.api as api

    def boom(*args):
        raise AssertionError("a kernel ran on invalid input")

    monkeypatch.setattr(api, "face_geometry_kernel", boom)
    monkeypatch.setattr(api, "adjacency_from_checked_faces", boom)
    for vertices, faces, error, _ in CASES.values():
        with pytest.raises(error):
            api.compute_curvatures(vertices, faces)


def _odd_layouts(V, F):
    wide = np.zeros((V.shape[0], 6))
    wide[:, ::2] = V  # a strided view: not contiguous
    read_only_V, read_only_F = V.copy(), F.copy()
    read_only_V.setflags(write=False)
    read_only_F.setflags(write=False)
    return {
        "strided": (wide[:, ::2], np.asfortranarray(F)),
        "read-only": (read_only_V, read_only_F),
        "big-endian": (V.astype(">f8"), F.astype(">i8")),
        "float32/int32": (V.astype(np.float32), F.astype(np.int32)),
        "uint16 faces": (V, F.astype(np.uint16)),
        "whole floats": (V, F.astype(np.float32)),
        "lists": (V.tolist(), F.tolist()),
        "tuples": (tuple(map(tuple, V.tolist())), tuple(map(tuple, F.tolist()))),
    }


@pytest.mark.parametrize("layout", sorted(_odd_layouts(MESH.vertices, MESH.faces)))
def test_odd_layouts_and_dtypes_simply_work(layout):
    V, F = _odd_layouts(MESH.vertices, MESH.faces)[layout]
    c = meshcurv.compute_curvatures(V, F)
    ref = meshcurv.compute_curvatures(np.asarray(V, dtype=np.float64), MESH.faces)
    np.testing.assert_allclose(c.mean, ref.mean, rtol=1e-6 if "32" in layout else 1e-15)
    np.testing.assert_array_equal(c.flags, ref.flags)
    assert meshcurv.orient_faces(V, F).n_flipped == 0
    assert meshcurv.inspect_mesh(V, F).genus == 0


@pytest.mark.skipif(
    not hasattr(face_geometry_kernel, "signatures"), reason="kernels are plain Python"
)
def test_odd_inputs_compile_no_second_specialisation():
    meshcurv.compute_curvatures(MESH.vertices, MESH.faces)
    meshcurv.inspect_mesh(MESH.vertices, MESH.faces)
    before = (
        list(face_geometry_kernel.signatures),
        list(fans_and_orientation_kernel.signatures),
    )
    for V, F in _odd_layouts(MESH.vertices, MESH.faces).values():
        meshcurv.compute_curvatures(V, F)
        meshcurv.inspect_mesh(V, F)
        meshcurv.orient_faces(V, F)
    after = (
        list(face_geometry_kernel.signatures),
        list(fans_and_orientation_kernel.signatures),
    )
    assert after == before


def test_validated_arrays_are_fresh_writable_native():
    V0 = MESH.vertices.copy()
    F0 = MESH.faces.copy()
    V0.setflags(write=False)
    for V_in, F_in in [(V0, F0), (V0.astype(">f8"), F0.astype(">i4"))]:
        V, F = meshcurv.check_mesh(V_in, F_in)
        for out, given, dtype in ((V, V_in, np.float64), (F, F_in, np.int64)):
            assert out.dtype == dtype and out.dtype.isnative
            assert out.flags.c_contiguous and out.flags.writeable and out.flags.owndata
            assert not np.shares_memory(out, given)


def test_inputs_are_never_modified_and_results_do_not_alias_them():
    V = MESH.vertices.copy()
    F = MESH.faces.copy()
    F[[1, 4]] = F[[1, 4]][:, ::-1]  # give orient_faces something to do
    V_copy, F_copy = V.copy(), F.copy()
    with pytest.warns(meshcurv.MeshOrientationWarning):
        c = meshcurv.compute_curvatures(V, F)
    o = meshcurv.orient_faces(V, F)
    meshcurv.inspect_mesh(V, F)
    adj = meshcurv.build_adjacency(F, V.shape[0])
    np.testing.assert_array_equal(V, V_copy)
    np.testing.assert_array_equal(F, F_copy)
    assert o.n_flipped == 2
    for out in (o.faces, adj.faces, c.normals):
        assert not np.shares_memory(out, F) and not np.shares_memory(out, V)
    F[0] = [0, 0, 0]  # a later change by the caller does not leak into the adjacency
    assert not np.array_equal(adj.faces[0], [0, 0, 0])


def test_vertices_already_in_kernel_form_are_not_copied_and_stay_untouched():
    V = MESH.vertices.copy()
    V_before = V.copy()
    V_checked, F_checked = meshcurv.check_mesh(V, MESH.faces)
    assert V_checked is V  # no copy of the largest input
    assert not np.shares_memory(F_checked, MESH.faces)  # faces are always copied
    c = meshcurv.compute_curvatures(V, MESH.faces)
    np.testing.assert_array_equal(V, V_before)
    assert not any(np.shares_memory(a, V) for a in c.as_dict().values())
