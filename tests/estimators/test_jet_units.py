"""Single steps of the fits, called directly: the crease test at its threshold, handedness."""

from __future__ import annotations

import math

import numpy as np

import meshcurv
from meshcurv.estimators.jet import gather_patch
from meshcurv.reference.meshes import torus


def _two_vertex_patch(n_w, min_cos):
    V = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    normals = np.array([[0.0, 0.0, 1.0], n_w])
    indptr = np.array([0, 1, 2], np.int64)
    indices = np.array([1, 0], np.int64)
    stamp = np.zeros(2, np.int64)
    patch = np.empty(2, np.int64)
    return gather_patch(0, V, normals, indptr, indices, 1, 0.0, min_cos, stamp, patch)


def test_a_neighbour_exactly_at_the_crease_angle_is_kept():
    n_w = [math.sqrt(3.0) / 2.0, 0.0, 0.5]  # n_v . n_w = 0.5 exactly
    assert _two_vertex_patch(n_w, 0.5) == 2
    assert _two_vertex_patch(n_w, math.nextafter(0.5, 1.0)) == 1


def test_dir2_is_n_cross_dir1_for_the_one_ring_fit():
    t = torus(24, 12, jitter=0.3, seed=2)
    c = meshcurv.compute_curvatures(t.vertices, t.faces, estimator="lsq")
    ok = c.usable
    np.testing.assert_allclose(c.dir2[ok], np.cross(c.normals[ok], c.dir1[ok]), rtol=0, atol=1e-12)


def test_principal_to_tensor_and_back():
    from meshcurv.estimators.tensor import principal_to_tensor_kernel, tensor_principal_kernel
    from meshcurv.stages.normals import tangent_frame

    rng = np.random.default_rng(3)
    n = rng.normal(size=(50, 3))
    n /= np.linalg.norm(n, axis=1)[:, None]
    k2 = rng.normal(size=50)
    k1 = k2 + rng.uniform(0.1, 2.0, size=50)
    phi = rng.uniform(0.1, 1.4, size=50)  # away from the frame's axes
    frames = np.array([tangent_frame(*v) for v in n])
    dir1 = np.cos(phi)[:, None] * frames[:, :3] + np.sin(phi)[:, None] * frames[:, 3:]
    tensor = principal_to_tensor_kernel(k1, k2, dir1, n)
    b1, b2, d1, _, _ = tensor_principal_kernel(tensor, n)
    np.testing.assert_allclose(b1, k1, rtol=1e-12)
    np.testing.assert_allclose(b2, k2, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(np.abs(np.sum(d1 * dir1, axis=1)), 1.0, rtol=1e-12)


def test_the_degree_threshold_from_both_sides():
    """Exactly ``JET_MIN_NEIGHBOURS[d]`` samples keep degree ``d``; one fewer lowers it."""
    from meshcurv.config import JET_MIN_NEIGHBOURS
    from meshcurv.estimators.jet import fit_jet, fit_jet_from

    rng = np.random.default_rng(5)
    for degree, terms, lower in ((4, 14, 9), (3, 9, 5)):
        for first, extra in ((1, 0), (0, 1)):  # a constant term needs one sample more
            need = JET_MIN_NEIGHBOURS[degree] + extra
            for count, expected in ((need, terms), (need - 1, lower)):
                xs, ys = rng.uniform(-1, 1, count), rng.uniform(-1, 1, count)
                zs = 0.3 * xs**2 - 0.2 * ys**2
                scratch = np.empty(count), np.empty(count)
                A = np.zeros((15, 16))
                ex, ey = np.zeros(15, np.int64), np.zeros(15, np.int64)
                mom, rhs = np.zeros((9, 9)), np.zeros((5, 5))
                if first == 1:
                    m = fit_jet(degree, xs, ys, zs, count, mom, rhs, *scratch, ex, ey, A)
                else:
                    m = fit_jet_from(0, degree, xs, ys, zs, count, mom, rhs, *scratch, ex, ey, A)
                assert m == expected + (1 - first), (degree, first, count)
