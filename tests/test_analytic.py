"""Curvature of sampled smooth surfaces against the exact values with error bounds.

Errors are relative RMS over the comparable vertices (``ExampleMesh.interior``). Measured values
at the time of writing are in the comments; bounds keep a margin above them.
"""

import numpy as np
import pytest
from conftest import angle_error_degrees, relative_rms

import meshcurv
from meshcurv.reference import meshes


def _errors(mesh, mask=None):
    c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces)
    mask = mesh.interior if mask is None else mask
    return c, {
        "K": relative_rms(c.gaussian, mesh.gaussian, mask),
        "H": relative_rms(c.mean, mesh.mean, mask),
        "k1": relative_rms(c.k1, mesh.k1, mask),
        "k2": relative_rms(c.k2, mesh.k2, mask),
    }


@pytest.mark.slow
def test_icosphere_10k():
    sphere = meshes.icosphere(5, radius=2.0)  # 10242 vertices
    c, err = _errors(sphere)
    assert err["K"] <= 1e-3  # measured 3.0e-4
    assert err["H"] <= 1e-3  # measured 5.4e-7
    # Max-weighted normal differences are exact on a sphere: every vertex within 2e-3
    assert np.max(np.abs(c.k1 * 2.0 - 1.0)) <= 2e-3
    assert np.max(np.abs(c.k2 * 2.0 - 1.0)) <= 2e-3
    assert not c.flags.any()


@pytest.mark.slow
def test_torus_120x60_same_diagonal():
    torus = meshes.torus(120, 60, diagonal="same")  # 7200 vertices
    c, err = _errors(torus)
    assert err["K"] <= 2e-3  # measured 8.8e-4
    assert err["H"] <= 1e-3  # measured 2.2e-4
    assert err["k1"] <= 1e-2  # measured 1.1e-3
    assert err["k2"] <= 1e-2  # measured 4.0e-3 (relative to the RMS of k2)
    separated = np.abs(torus.k1 - torus.k2) > 0.2
    for estimate, exact in ((c.dir1, torus.dir1), (c.dir2, torus.dir2)):
        angles = angle_error_degrees(estimate, exact, separated)
        assert np.median(angles) <= 1.0  # measured 0.04 / 0.01 degrees
        assert np.percentile(angles, 95) <= 5.0  # measured 0.05 / 0.03 degrees


def test_errors_shrink_under_refinement_sphere():
    _, coarse = _errors(meshes.icosphere(2, radius=2.0))
    _, fine = _errors(meshes.icosphere(3, radius=2.0))
    assert fine["K"] < 0.5 * coarse["K"]
    assert fine["H"] < 0.5 * coarse["H"]


def test_errors_shrink_under_refinement_torus():
    _, coarse = _errors(meshes.torus(30, 15))
    _, fine = _errors(meshes.torus(60, 30))
    for name in ("K", "H", "k1", "k2"):
        assert fine[name] < 0.5 * coarse[name], name


def test_ellipsoid():
    ell = meshes.ellipsoid(4, axes=(3.0, 2.0, 1.0))  # 2562 vertices, obtuse triangles
    c, err = _errors(ell)
    assert err["K"] <= 0.015  # measured 0.0071
    assert err["H"] <= 0.012  # measured 0.0064
    assert err["k1"] <= 0.04  # measured 0.029
    assert err["k2"] <= 0.02  # measured 0.0084
    assert np.all(c.gaussian > 0)


@pytest.mark.parametrize("kind", ["saddle", "bowl"])
def test_height_fields_interior(kind):
    # valence-6 grids ("same" diagonal): K and H converge at second order. (The checkerboard
    # "alternate" split has valence 4 and 8 vertices, where the angle defect does not converge
    # pointwise -- a known property of the estimator, about 5% error at every resolution.)
    errors = []
    for n in (21, 41):
        field = meshes.height_field(kind, n, diagonal="same")
        adj = meshcurv.build_adjacency(field.faces, field.n_vertices)
        # the fit at a vertex uses its neighbours' normals, which are one-sided on the boundary:
        # compare the fit two rings away from the boundary
        near_boundary = adj.is_boundary.copy()
        for v in np.flatnonzero(adj.is_boundary):
            near_boundary[adj.vv_indices[adj.vv_indptr[v] : adj.vv_indptr[v + 1]]] = True
        _, err = _errors(field)
        _, fit_err = _errors(field, mask=~near_boundary)
        errors.append((err, fit_err))
    (coarse, coarse_fit), (fine, fine_fit) = errors
    assert fine["K"] <= 2e-3 and fine["H"] <= 2e-3  # measured 1.0e-3/1.4e-3, 6e-4/6e-4
    assert fine["K"] < 0.5 * coarse["K"] and fine["H"] < 0.5 * coarse["H"]
    # two rings from the boundary: measured 1.6e-3 (saddle), 1.9e-3 / 2.0e-3 (bowl) at 41 x 41
    assert fine_fit["k1"] <= 4e-3 and fine_fit["k2"] <= 4e-3
    # second order: 6.4e-3 -> 1.6e-3 (saddle), 7.7e-3 -> 1.9e-3 (bowl)
    assert fine_fit["k1"] < 0.35 * coarse_fit["k1"] and fine_fit["k2"] < 0.35 * coarse_fit["k2"]


def test_cylinder_is_parabolic():
    cyl = meshes.cylinder(60, 30, radius=1.0)
    c = meshcurv.compute_curvatures(cyl.vertices, cyl.faces, estimator="lsq")  # k2 exactly 0
    inner = cyl.interior
    np.testing.assert_allclose(c.gaussian[inner], 0.0, atol=1e-9)
    assert relative_rms(c.mean, cyl.mean, inner) <= 2e-3
    assert relative_rms(c.k1, cyl.k1, inner) <= 2e-3
    np.testing.assert_allclose(c.k2[inner], 0.0, atol=1e-9)
    assert np.all(c.shape_class[inner] == meshcurv.stages.shape.PARABOLIC)
