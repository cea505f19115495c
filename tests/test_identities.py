"""Exact identities of the discrete operators, and a hand-computed hexagon fan."""

import math

import numpy as np
import pytest

import meshcurv
from meshcurv.reference import meshes


@pytest.mark.parametrize(
    ("mesh", "chi"),
    [
        (meshes.icosphere(3), 2),
        (meshes.torus(40, 20, jitter=0.2), 0),
        (meshes.two_spheres(2), 4),
        (meshes.ellipsoid(3), 2),
    ],
)
def test_gauss_bonnet_closed(mesh, chi):
    c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, principal=False)
    assert abs(c.angle_defect.sum() - 2 * math.pi * chi) <= 1e-9
    # the integrated curvature is also K times area, summed
    assert abs(np.sum(c.gaussian * c.mixed_area) - 2 * math.pi * chi) <= 1e-9


@pytest.mark.parametrize(
    "mesh", [meshes.ellipsoid(3), meshes.torus(30, 12, jitter=0.3), meshes.height_field("bowl", 9)]
)
def test_mixed_areas_tile_the_surface(mesh):
    areas = meshcurv.face_geometry(mesh.vertices, mesh.faces).areas
    mixed = meshcurv.mixed_area(mesh.vertices, mesh.faces)
    assert np.all(mixed > 0)
    assert abs(mixed.sum() - areas.sum()) <= 1e-12 * areas.sum()


def test_laplacian_of_a_plane_is_zero():
    # a jittered planar grid, tilted out of the xy plane
    field = meshes.height_field("saddle", 9, jitter=0.3)
    V = field.vertices.copy()
    V[:, 2] = 0.3 * V[:, 0] - 0.2 * V[:, 1]
    c = meshcurv.compute_curvatures(V, field.faces)
    inner = ~c.is_boundary
    np.testing.assert_allclose(c.mean_normal[inner], 0.0, atol=1e-13)
    np.testing.assert_allclose(c.gaussian[inner], 0.0, atol=1e-12)
    np.testing.assert_allclose(c.k1[inner], 0.0, atol=1e-12)
    np.testing.assert_allclose(c.k2[inner], 0.0, atol=1e-12)
    assert np.all(c.shape_class[inner] == meshcurv.stages.shape.PLANAR)
    L = meshcurv.cotangent_laplacian(V, field.faces)
    np.testing.assert_allclose((L @ V)[inner], 0.0, atol=1e-13)


def test_cotangent_laplacian_matrix_matches_kernel():
    m = meshes.torus(20, 10, jitter=0.2)
    L = meshcurv.cotangent_laplacian(m.vertices, m.faces)
    assert abs(L - L.T).max() <= 1e-15
    np.testing.assert_allclose(np.asarray(L.sum(axis=1)).ravel(), 0.0, atol=1e-12)
    c = meshcurv.compute_curvatures(m.vertices, m.faces, principal=False)
    np.testing.assert_allclose(
        -(L @ m.vertices) / (2 * c.mixed_area[:, None]), c.mean_normal, rtol=1e-12, atol=1e-12
    )


@pytest.mark.parametrize("height", [0.0, 0.5])
def test_regular_hexagon_fan_by_hand(height):
    V, F = meshes.regular_hexagon_fan(radius=1.0, height=height)
    c = meshcurv.compute_curvatures(V, F)
    # centre: six congruent isosceles triangles with legs l = sqrt(1 + h^2) and base 1
    legs = math.sqrt(1.0 + height**2)
    apex = 2.0 * math.asin(0.5 / legs)
    assert c.angle_sum[0] == pytest.approx(6 * apex, abs=1e-14)
    assert c.angle_defect[0] == pytest.approx(2 * math.pi - 6 * apex, abs=1e-14)
    # the triangles are acute, so the centre's mixed area is its Voronoi area:
    # per face (l^2 cot(base angle)) / 8 twice, base angle b = (pi - apex) / 2
    base = (math.pi - apex) / 2.0
    voronoi = 6 * 2 * legs**2 / math.tan(base) / 8.0
    assert c.mixed_area[0] == pytest.approx(voronoi, rel=1e-13)
    assert c.gaussian[0] == pytest.approx((2 * math.pi - 6 * apex) / voronoi, rel=1e-12)
    # Laplacian at the centre: every spoke has weight cot(base) (two faces, 1/2 each)
    spoke = V[1:] - V[0]
    laplacian = (1.0 / math.tan(base)) * spoke.sum(axis=0)
    np.testing.assert_allclose(c.mean_normal[0], -laplacian / (2 * voronoi), atol=1e-14)
    np.testing.assert_allclose(c.normals[0], [0.0, 0.0, 1.0], atol=1e-15)
    # the fan is raised in the middle, a cap like the top of a sphere: H > 0 with the upward normal
    if height > 0:
        assert c.mean[0] > 0 and c.k2[0] > 0
        assert c.k1[0] == pytest.approx(c.k2[0], rel=1e-12)  # six-fold symmetry: umbilic
    else:
        assert c.mean[0] == pytest.approx(0.0, abs=1e-15)
    assert c.is_boundary[1:].all() and not c.is_boundary[0]
