"""The jet's own decisions: the crease test from both sides, the degree per patch size, its
directions on a quick mesh."""

from __future__ import annotations

import math

import numpy as np
import pytest

import meshcurv
from meshcurv.config import CREASE_ANGLE_DEGREES, JET_MIN_NEIGHBOURS
from meshcurv.estimators.jet import jet_at
from meshcurv.reference.meshes import ellipsoid


def thin_plate(n=9, thickness=0.05):
    """A closed plate: an ``n x n`` grid on top (z = thickness), one below, sides between."""
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    xy = np.column_stack([i.ravel(), j.ravel()]).astype(float)
    top = np.column_stack([xy, np.full(len(xy), thickness)])
    bottom = np.column_stack([xy, np.zeros(len(xy))])
    V = np.vstack([top, bottom])
    idx = (i * n + j)[:-1, :-1].ravel()
    a, b, c, d = idx, idx + n, idx + n + 1, idx + 1
    F = [np.column_stack([a, b, c]), np.column_stack([a, c, d])]  # top, counter-clockwise up
    m = n * n
    F += [np.column_stack([a + m, c + m, b + m]), np.column_stack([a + m, d + m, c + m])]
    ring = [(0, k) for k in range(n - 1)] + [(k, n - 1) for k in range(n - 1)]
    ring += [(n - 1, k) for k in range(n - 1, 0, -1)] + [(k, 0) for k in range(n - 1, 0, -1)]
    loop = [p * n + q for p, q in ring]
    sides = []
    for s in range(len(loop)):
        u, w = loop[s], loop[(s + 1) % len(loop)]
        sides += [(u, u + m, w + m), (u, w + m, w)]
    F.append(np.array(sides))
    F = np.vstack(F).astype(np.int64)
    return V, meshcurv.orient_faces(V, F).faces


def test_a_patch_never_reaches_the_far_side_of_a_thin_plate():
    # the crease test must compare n_w . n_v itself: top and bottom are 180 degrees apart, so
    # a test on |n_w . n_v| would take the bottom into the top vertices' patches
    V, F = thin_plate()
    c = meshcurv.compute_curvatures(V, F)
    assert meshcurv.check_mesh(V, F) is not None
    top_interior = [(p * 9 + q) for p in range(2, 7) for q in range(2, 7)]
    assert np.all(np.abs(c.k1[top_interior]) < 1e-9)
    assert np.all(np.abs(c.k2[top_interior]) < 1e-9)
    near_rim = [1 * 9 + q for q in range(2, 7)]  # one ring from the rim: the rim is in the patch
    assert np.all(np.abs(c.k1[near_rim]) < 1e-9) and np.all(np.abs(c.k2[near_rim]) < 1e-9)


@pytest.mark.parametrize("bend", [CREASE_ANGLE_DEGREES - 5, CREASE_ANGLE_DEGREES + 5])
def test_the_crease_angle_from_both_sides_on_a_folded_sheet(bend):
    n = 9
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    x, y = i.ravel().astype(float), j.ravel().astype(float)
    t = math.tan(math.radians(bend))
    z = np.where(x > 4, (x - 4) * t, 0.0)
    V = np.column_stack([x, y, z])
    idx = (i * n + j)[:-1, :-1].ravel()
    F = np.vstack([np.column_stack([idx, idx + n, idx + n + 1]),
                   np.column_stack([idx, idx + n + 1, idx + 1])])  # fmt: skip
    c = meshcurv.compute_curvatures(V, F)
    v = 2 * n + 4  # two rings before the fold, on the flat side
    flat = abs(c.k1[v]) < 1e-9 and abs(c.k2[v]) < 1e-9
    # within the crease angle the patch crosses the fold and sees it; beyond it, it does not
    assert flat == (bend > CREASE_ANGLE_DEGREES)


def test_the_degree_follows_the_patch_size():
    # valence-6 grid: 6 neighbours in the 1-ring (degree 2), 18 in the 2-ring (degree 3 of the
    # asked 4: fewer than JET_MIN_NEIGHBOURS[4] = 20), 36 in the 3-ring (degree 4)
    assert JET_MIN_NEIGHBOURS[2] <= 6 < JET_MIN_NEIGHBOURS[3] <= 18 < JET_MIN_NEIGHBOURS[4] <= 36
    n = 15
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    x, y = (i.ravel() - 7) / 7.0, (j.ravel() - 7) / 7.0
    V = np.column_stack([x, y, 0.3 * x**2 - 0.2 * y**2 + 0.4 * x**3 - 0.3 * x * y**2 + x**2 * y**2])
    idx = (i * n + j)[:-1, :-1].ravel()
    F = np.vstack([np.column_stack([idx, idx + n, idx + n + 1]),
                   np.column_stack([idx, idx + n + 1, idx + 1])])  # fmt: skip
    m = meshcurv.MeshPipeline(V, F)
    args = (m.V, m.normals, m.adj.vv_indptr, m.adj.vv_indices)
    v = 7 * 15 + 7
    cos = math.cos(math.radians(CREASE_ANGLE_DEGREES))

    def fit(rings, order):
        return np.array(jet_at(v, *args, rings, 0.0, cos, order))

    np.testing.assert_array_equal(fit(1, 4), fit(1, 2))
    np.testing.assert_array_equal(fit(2, 4), fit(2, 3))
    assert not np.array_equal(fit(2, 3), fit(2, 2))
    assert not np.array_equal(fit(3, 4), fit(3, 3))


def test_default_directions_and_their_handedness_on_a_small_ellipsoid():
    e = ellipsoid(3, axes=(3.0, 2.0, 1.0))
    c = meshcurv.compute_curvatures(e.vertices, e.faces)
    ok = e.interior & (np.abs(e.k1 - e.k2) > 0.05 * np.abs(e.k1))
    cos = np.abs(np.sum(c.dir1[ok] * e.dir1[ok], axis=1))
    assert np.median(cos) > 0.99
    np.testing.assert_allclose(np.cross(c.normals, c.dir1), c.dir2, atol=1e-12)  # dir2 = n x dir1
    assert np.all(c.k1 >= c.k2)
