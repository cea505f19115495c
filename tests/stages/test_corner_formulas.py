"""Per-corner formulas on scalene and obtuse triangles, where every corner differs.

Corner angles and cotangents, the Max (1999) normal weights and the mixed areas of Meyer et
al. (2003) are checked against closed forms and ``tests/naive.py`` on faces whose three corners
have different angles and edges of different lengths, in every rotation of the vertex order, so
that reading one corner's value for another's changes the result.
"""

from __future__ import annotations

import math

import naive  # tests/ is on sys.path
import numpy as np
import pytest

import meshcurv

# a scalene acute triangle (angles 0.93, 1.02, 1.19 rad) and one obtuse at the third corner
SCALENE = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.7, 1.6, 0.0]])
OBTUSE = np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [1.1, 0.5, 0.0]])
ROTATIONS = [[0, 1, 2], [1, 2, 0], [2, 0, 1]]


def _corner_angles(P):
    out = []
    for c in range(3):
        u, w = P[(c + 1) % 3] - P[c], P[(c + 2) % 3] - P[c]
        out.append(math.acos(np.dot(u, w) / np.linalg.norm(u) / np.linalg.norm(w)))
    return np.array(out)


@pytest.mark.parametrize("triangle", [SCALENE, OBTUSE], ids=["scalene", "obtuse"])
@pytest.mark.parametrize("order", ROTATIONS)
def test_corner_angles_and_cotangents(triangle, order):
    F = np.array([order])
    g = meshcurv.face_geometry(triangle, F)
    want = _corner_angles(triangle[order])
    assert len(set(np.round(want, 6))) == 3  # three different corners
    np.testing.assert_allclose(g.angles[0], want, rtol=1e-12)
    np.testing.assert_allclose(g.cots[0], 1.0 / np.tan(want), rtol=1e-10)
    assert g.angles[0].sum() == pytest.approx(math.pi, rel=1e-14)
    ref = naive.face_quantities(triangle, F)
    np.testing.assert_allclose(g.cots, ref["corner_cots"], rtol=1e-12)


@pytest.mark.parametrize("order", ROTATIONS)
def test_mixed_area_of_a_triangle_obtuse_at_each_corner(order):
    # Meyer et al. 2003, Fig. 4: the obtuse corner's vertex takes half the area, the others a
    # quarter each, whichever corner of the face it is
    F = np.array([order])
    c = meshcurv.compute_curvatures(OBTUSE, F, principal=False)
    area = 0.5 * 3.0 * 0.5
    np.testing.assert_allclose(c.mixed_area, [area / 4, area / 4, area / 2], rtol=1e-12)
    np.testing.assert_allclose(c.mixed_area, naive.mixed_areas(OBTUSE, F), rtol=1e-12)


def test_mixed_areas_of_a_fan_with_obtuse_corners_everywhere():
    rng = np.random.default_rng(3)
    angles = np.sort(rng.uniform(0, 2 * np.pi, 7))
    radii = rng.uniform(0.3, 2.0, 7)
    ring = np.column_stack([radii * np.cos(angles), radii * np.sin(angles), rng.normal(0, 0.1, 7)])
    V = np.vstack([[0.0, 0.0, 0.2], ring])
    F = np.array([[0, 1 + i, 1 + (i + 1) % 7] for i in range(7)])
    for order in ROTATIONS:  # the centre vertex at every corner position
        Fo = F[:, order]
        c = meshcurv.compute_curvatures(V, Fo, principal=False)
        np.testing.assert_allclose(c.mixed_area, naive.mixed_areas(V, Fo), rtol=1e-12)


def test_max_normal_weights_on_a_fan_of_unequal_edges():
    # Max 1999: sin(theta) / (|u| |w|); with |u| != |w| on every face, weighting one edge twice
    # turns the normal
    rng = np.random.default_rng(11)
    angles = np.linspace(0, 2 * np.pi, 6, endpoint=False) + rng.uniform(-0.3, 0.3, 6)
    radii = np.array([0.3, 1.8, 0.5, 2.2, 0.4, 1.5])
    ring = np.column_stack([radii * np.cos(angles), radii * np.sin(angles), radii**2 * 0.4])
    V = np.vstack([[0.0, 0.0, 0.0], ring])
    F = np.array([[0, 1 + i, 1 + (i + 1) % 6] for i in range(6)])
    c = meshcurv.compute_curvatures(V, F, normal_weighting="max", principal=False)
    want = naive.vertex_normals(V, F, weighting="max")
    np.testing.assert_allclose(c.normals[0], want[0], atol=1e-12)
    other = naive.vertex_normals(V, F, weighting="area")
    assert np.degrees(np.arccos(np.clip(want[0] @ other[0], -1, 1))) > 1.0  # the weights matter
