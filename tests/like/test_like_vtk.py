"""meshcurv.like.vtk: vtkCurvatures' formulas, against pyvista if installed, pinned always."""

from __future__ import annotations

import types

import numpy as np
import pytest
from meshes_for_like import like_meshes, relative

from meshcurv.like import vtk as lv
from meshcurv.like._search import vertex_faces
from meshcurv.reference.meshes import icosphere, torus

MESHES = like_meshes()
KINDS = ("mean", "gaussian", "maximum", "minimum")


@pytest.fixture(scope="module")
def pv():
    return pytest.importorskip("pyvista")


def polydata(pv, V, F):
    return pv.PolyData(V, np.hstack([np.full((len(F), 1), 3), F]).ravel())


def naive_vtk(V, F):
    """The four outputs from the formulas, written with NumPy and a dict of edges."""
    n = len(V)
    K = np.full(n, 2 * np.pi)
    area_sum = np.zeros(n)
    tri = V[F]
    areas = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    for f, (a, b, c) in enumerate(F):
        for p, q, r in ((a, b, c), (b, c, a), (c, a, b)):
            u, w = V[q] - V[p], V[r] - V[p]
            K[p] -= np.arccos(u @ w / np.linalg.norm(u) / np.linalg.norm(w))
            area_sum[p] += areas[f]
    K = np.where(area_sum > 0, 3 * K / np.where(area_sum > 0, area_sum, 1), 0.0)
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    faces_of = {}
    for f, tri_f in enumerate(F):
        for c in range(3):
            faces_of.setdefault(frozenset((tri_f[c], tri_f[(c + 1) % 3])), []).append((f, c))
    H = np.zeros(n)
    count = np.zeros(n)
    for users in faces_of.values():
        if len(users) != 2:
            continue
        (f, c), (g, _) = sorted(users)
        vl, vr = F[f, c], F[f, (c + 1) % 3]
        e = V[vr] - V[vl]
        angle = np.arctan2(np.cross(normals[f], normals[g]) @ e / np.linalg.norm(e),
                           normals[f] @ normals[g])  # fmt: skip
        h = 3 * np.linalg.norm(e) * angle / (areas[f] + areas[g])
        H[[vl, vr]] += h
        count[[vl, vr]] += 1
    H = np.where(count > 0, 0.5 * H / np.maximum(count, 1), 0.0)
    disc = H * H - K
    root = np.sqrt(np.maximum(disc, 0))
    kmax = np.where(disc >= 0, H + root, H)
    kmin = np.where(disc >= 0, H - root, H)
    return {"mean": H, "gaussian": K, "maximum": kmax, "minimum": kmin}


@pytest.mark.parametrize("name", sorted(MESHES))
def test_against_numpy_formulas(name):
    V, F = MESHES[name]
    expected = naive_vtk(V, F)
    for kind in KINDS:
        got = lv.curvature((V, F), kind)
        assert got.shape == (len(V),) and got.dtype == np.float64
        np.testing.assert_allclose(got, expected[kind], rtol=1e-9, atol=1e-9)


def messy_meshes():
    """The shared meshes, plus a larger jittered torus and one with a repeated-index face, a
    non-manifold edge (a third face on an edge) and an isolated vertex."""
    meshes = dict(MESHES)
    big = torus(64, 32, jitter=0.3, seed=5)
    meshes["torus_2048"] = (big.vertices, big.faces)
    V, F = MESHES["torus_jittered"]
    V = np.vstack([V, V[:1] + 0.1, [[9.0, 9.0, 9.0]]])
    extra = np.array([[F[0, 0], F[0, 1], len(V) - 2], [F[1, 0], F[1, 0], F[1, 2]]])
    meshes["messy"] = (V, np.vstack([F, extra]))
    return meshes


@pytest.mark.parametrize("name", sorted(messy_meshes()))
def test_fast_path_equals_the_teaching_kernels_bit_for_bit(name):
    """The parallel face tables plus ordered sums give the teaching kernels' values exactly,
    through curvature() (serial below the parallel threshold) and called directly (parallel)."""
    V, F = messy_meshes()[name]
    n = len(V)
    H = lv.mean_kernel(V, F)
    K_fast = lv.gaussian_fast_kernel(V, F)
    K = lv.gaussian_kernel(V, F)
    assert np.array_equal(lv.mean_fast(V, F), H)
    vf_indptr, vf_faces = vertex_faces(F, n)
    h_table, counts = lv.mean_edge_terms(V, F, vf_indptr, vf_faces)
    T = lv.gaussian_face_terms(V, F)
    T_fast = lv.gaussian_fast_face_terms(V, F)
    for blocks in (1, 2, 3, 7):  # blocks of vertices, each adding in face order
        assert np.array_equal(lv.mean_from_edge_terms(F, h_table, counts, n, blocks), H)
        assert np.array_equal(lv.gaussian_from_face_terms(F, T, n, blocks), K)
        assert np.array_equal(lv.gaussian_from_face_terms(F, T_fast, n, blocks), K_fast)
    assert np.array_equal(lv.curvature((V, F), "mean"), H)
    assert np.array_equal(lv.curvature((V, F), "gaussian"), K_fast)
    assert np.array_equal(lv.curvature((V, F), "maximum"), lv.extreme_kernel(H, K, 1.0))
    assert np.array_equal(lv.curvature((V, F), "minimum"), lv.extreme_kernel(H, K, -1.0))


def test_sphere_values_and_kind_spelling():
    s = icosphere(3, radius=2.0)
    mesh = (s.vertices, s.faces)
    H = lv.curvature(mesh, "Mean")
    assert abs(np.median(H) - 0.5) < 0.01 and np.abs(H - 0.5).max() < 0.08  # 0.57 at valence 5
    K = lv.curvature(mesh, "GAUSSIAN")
    assert abs(np.median(K) - 0.25) < 0.01
    kmax = lv.curvature(mesh, "maximum")
    kmin = lv.curvature(mesh, "minimum")
    assert (kmax >= kmin).all()
    flipped = lv.curvature((s.vertices, s.faces[:, ::-1]), "mean")
    np.testing.assert_allclose(flipped, -lv.curvature(mesh, "mean"), atol=1e-14)


def test_open_mesh_and_isolated_vertex():
    V, F = MESHES["saddle_open"]
    V2 = np.vstack([V, [[5.0, 5.0, 5.0]]])
    for kind in KINDS:
        assert lv.curvature((V2, F), kind)[-1] == 0.0
    # a face whose corners coincide: zero area and normal; VTK keeps going without NaN
    V3 = np.vstack([V, V[:1], V[:1]])
    F3 = np.vstack([F, [[0, len(V), len(V) + 1]]])
    for kind in KINDS:
        assert np.isfinite(lv.curvature((V3, F3), kind)).all()
    # an edge of length zero between two faces
    V4 = np.array([[0.0, 0, 0], [0, 0, 0], [1, 0, 0], [0, 1, 0]])
    assert np.isfinite(lv.curvature((V4, [[0, 1, 2], [1, 0, 3]]), "maximum")).all()


def test_duck_typed_polydata_without_vtk_arrays():
    m = torus(12, 6)
    faces = np.hstack([np.full((len(m.faces), 1), 3), m.faces]).ravel()
    mesh = types.SimpleNamespace(points=m.vertices, faces=faces, is_all_triangles=True)
    np.testing.assert_array_equal(
        lv.curvature(mesh, "mean"), lv.curvature((m.vertices, m.faces), "mean")
    )
    quads = types.SimpleNamespace(points=m.vertices, faces=faces, is_all_triangles=False)
    with pytest.raises(ValueError, match="not triangles; triangulate"):
        lv.curvature(quads, "mean")
    empty = types.SimpleNamespace(points=m.vertices, faces=np.zeros(0, int))
    with pytest.raises(ValueError, match="no polygons"):
        lv.curvature(empty, "mean")


def test_bad_arguments():
    V, F = MESHES["icosphere"]
    with pytest.raises(ValueError, match="kind must be one of"):
        lv.curvature((V, F), "principal")
    with pytest.raises(TypeError, match="kind must be one of"):
        lv.curvature((V, F), 2)
    with pytest.raises(TypeError, match=r"mesh must be a pyvista.PolyData .* or a \(V, F\)"):
        lv.curvature(V, "mean")


def test_matches_pyvista(pv):
    for name, (V, F) in MESHES.items():
        mesh = polydata(pv, V, F)
        for kind in KINDS:
            ours, theirs = lv.curvature(mesh, kind), mesh.curvature(kind)
            if kind == "gaussian":  # two acos per face instead of VTK's three atan2
                assert relative(ours, theirs) < 1e-11, name
            else:  # VTK's operations in its order: the same bits
                np.testing.assert_array_equal(ours, theirs)
            assert relative(lv.gaussian_kernel(V, F), mesh.curvature("gaussian")) == 0.0


def test_pyvista_quads_and_empty(pv):
    plane = pv.Plane(i_resolution=3, j_resolution=3)
    with pytest.raises(ValueError, match="not triangles; triangulate"):
        lv.curvature(plane, "mean")
    lv.curvature(plane.triangulate(), "mean")
    with pytest.raises(ValueError, match="no polygons"):
        lv.curvature(pv.PolyData(np.zeros((3, 3))), "mean")
