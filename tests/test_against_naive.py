"""The kernels against tests/naive.py, a slow loop-over-faces reference written from formulas."""

import naive  # tests/ is on sys.path
import numpy as np
import pytest

import meshcurv
from meshcurv.reference import meshes

MESHES = {
    "ellipsoid_obtuse": meshes.ellipsoid(2),
    "jittered_torus": meshes.torus(16, 10, jitter=0.3),
    "saddle_open": meshes.height_field("saddle", 7, jitter=0.3),
    "two_spheres": meshes.two_spheres(1),
}


@pytest.fixture(scope="module", params=sorted(MESHES))
def pair(request):
    mesh = MESHES[request.param]
    return (
        mesh,
        meshcurv.compute_curvatures(mesh.vertices, mesh.faces, estimator="lsq"),
        naive.naive_curvatures(mesh.vertices, mesh.faces),
    )


def test_the_meshes_have_obtuse_triangles():
    mesh = MESHES["ellipsoid_obtuse"]
    g = meshcurv.face_geometry(mesh.vertices, mesh.faces)
    assert (g.cots < 0).any()


def test_face_geometry(pair):
    mesh, _, ref = pair
    g = meshcurv.face_geometry(mesh.vertices, mesh.faces)
    np.testing.assert_allclose(g.normals, ref["face_normals"], rtol=0, atol=1e-13)
    np.testing.assert_allclose(g.areas, ref["face_areas"], rtol=1e-12)
    np.testing.assert_allclose(g.angles, ref["corner_angles"], rtol=1e-12)
    np.testing.assert_allclose(g.cots, ref["corner_cots"], rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize(
    "name",
    ["angle_sum", "mixed_area", "angle_defect", "gaussian", "normals", "mean_normal", "mean"],
)
def test_vertex_quantities(pair, name):
    _, c, ref = pair
    got, want = getattr(c, name), ref[name]
    scale = np.max(np.abs(want))
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * scale)


def test_boundary(pair):
    _, c, ref = pair
    np.testing.assert_array_equal(c.is_boundary, ref["is_boundary"])


def test_principal_fit(pair):
    _, c, ref = pair
    scale = np.max(np.abs(ref["k1"]))
    np.testing.assert_allclose(c.k1, ref["k1"], rtol=1e-10, atol=1e-10 * scale)
    np.testing.assert_allclose(c.k2, ref["k2"], rtol=1e-10, atol=1e-10 * scale)
    separated = np.abs(ref["k1"] - ref["k2"]) > 1e-6 * scale
    for d, r in ((c.dir1, ref["dir1"]), (c.dir2, ref["dir2"])):
        cos = np.abs(np.sum(d[separated] * r[separated], axis=1))
        assert np.all(cos >= 1 - 1e-10)


@pytest.mark.parametrize("weighting", ["angle", "area", "uniform", "max"])
def test_normal_weightings(weighting):
    mesh = MESHES["jittered_torus"]
    got = meshcurv.vertex_normals(mesh.vertices, mesh.faces, normal_weighting=weighting)
    want = naive.vertex_normals(mesh.vertices, mesh.faces, weighting)
    np.testing.assert_allclose(got, want, atol=1e-14)


def test_fit_with_angle_normals_matches_naive():
    mesh = MESHES["ellipsoid_obtuse"]
    k1, k2, _, _ = meshcurv.principal_curvatures(
        mesh.vertices, mesh.faces, estimator="lsq", fit_normal_weighting="angle"
    )
    ref = naive.naive_curvatures(mesh.vertices, mesh.faces, fit_weighting="angle")
    np.testing.assert_allclose(k1, ref["k1"], rtol=1e-10)
    np.testing.assert_allclose(k2, ref["k2"], rtol=1e-10)
