"""The Gaussian and mean curvature stages against their formulas, on scalene triangles.

Each stage kernel is called directly with values chosen so that every term differs: a swapped
corner or a weakened test changes the result.
"""

from __future__ import annotations

import math

import numpy as np
from naive import cotan_laplacian, mixed_areas

import meshcurv
from meshcurv.reference.meshes import torus
from meshcurv.stages.gaussian import gaussian_at, gaussian_curvature_kernel
from meshcurv.stages.mean import laplacian_part


def test_gaussian_is_the_angle_defect_over_the_area():
    delta, K = gaussian_at(5.0, False, False, 0.25)
    assert delta == 2.0 * math.pi - 5.0
    assert K == (2.0 * math.pi - 5.0) / 0.25
    delta, K = gaussian_at(2.5, True, False, 0.5)
    assert delta == math.pi - 2.5 and K == (math.pi - 2.5) / 0.5


def test_gaussian_is_nan_where_the_mixed_area_is_zero():
    delta, K = gaussian_at(5.0, False, False, 0.0)
    assert delta == 2.0 * math.pi - 5.0 and math.isnan(K)
    delta, K = gaussian_at(2.0 * math.pi, False, False, 0.0)  # 0 / 0 as well
    assert delta == 0.0 and math.isnan(K)
    assert all(math.isnan(x) for x in gaussian_at(5.0, False, True, 1.0))  # isolated
    defect, K = gaussian_curvature_kernel(
        np.array([5.0, 5.0, 6.0]), np.zeros(3, bool), np.zeros(3, bool), np.array([0.5, 0.0, 1.0])
    )
    assert np.isnan(K[1]) and np.isfinite(K[[0, 2]]).all()
    assert np.array_equal(defect, 2.0 * np.pi - np.array([5.0, 5.0, 6.0]))


def test_laplacian_part_weights_each_edge_by_the_opposite_cotangent():
    V = np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [1.0, 2.0, 0.5]])
    cot_j, cot_k = 0.3, 1.7  # at j (opposite edge ik) and at k (opposite edge ij)
    part = np.array(laplacian_part(V, 0, 1, 2, cot_j, cot_k))
    expected = 0.5 * (cot_k * (V[1] - V[0]) + cot_j * (V[2] - V[0]))
    np.testing.assert_allclose(part, expected, rtol=1e-15)


def test_mean_curvature_normal_equals_the_naive_cotangent_laplacian():
    t = torus(16, 8, jitter=0.3, seed=4)  # scalene, obtuse triangles
    c = meshcurv.compute_curvatures(t.vertices, t.faces, principal=False)
    lap = cotan_laplacian(t.vertices, t.faces)
    area = mixed_areas(t.vertices, t.faces)
    np.testing.assert_allclose(c.mean_normal, -lap / (2.0 * area[:, None]), rtol=1e-9, atol=1e-12)
