"""Every estimator is invariant under rigid motion, scale, relabelling and winding.

One property test for all of them: the mesh rotated, scaled by ``s``, shifted, its vertices and
faces renumbered and each face's first corner rolled gives ``k * s`` equal to the original
``k`` (same vertex), directions rotated with the mesh and the same flags; reversing the winding
of every face flips the normals, so ``k1, k2`` become ``-k2, -k1`` (the unsigned
``normal_covariance`` does not change).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from conftest import JIT_DISABLED
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import meshcurv
from meshcurv.estimators import ESTIMATORS, UNSIGNED_ESTIMATORS
from meshcurv.reference.meshes import torus

MESH = torus(24, 12, jitter=0.3, seed=11)

#: the jet's fits are better conditioned than the edge sums: tighter tolerance
RTOL = {"jet": 1e-8}


@functools.cache
def reference(estimator):
    return meshcurv.compute_curvatures(MESH.vertices, MESH.faces, estimator=estimator)


def assert_same_curvature(c, ref, perm, s, estimator):
    rtol = RTOL.get(estimator, 1e-7)
    scale = np.max(np.abs(ref.k1[np.isfinite(ref.k1)]))
    np.testing.assert_allclose(c.k1 * s, ref.k1[perm], rtol=rtol, atol=rtol * scale)
    np.testing.assert_allclose(c.k2 * s, ref.k2[perm], rtol=rtol, atol=rtol * scale)
    np.testing.assert_array_equal(c.flags, ref.flags[perm])


@pytest.mark.parametrize("estimator", ESTIMATORS)
@settings(max_examples=2 if JIT_DISABLED else 5, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    exponent=st.floats(-6, 6),
    shift=st.tuples(*[st.floats(-100, 100)] * 3),
)
def test_rigid_motion_scale_and_relabelling(estimator, seed, exponent, shift):
    ref = reference(estimator)
    rng = np.random.default_rng(seed)
    R = Rotation.random(random_state=seed).as_matrix()
    s = 2.0**exponent
    perm = rng.permutation(MESH.n_vertices)  # new vertex i is old vertex perm[i]
    inverse = np.argsort(perm)
    V = (MESH.vertices[perm] @ R.T) * s + np.array(shift)
    F = inverse[MESH.faces][rng.permutation(MESH.n_faces)]
    F = np.roll(F, int(rng.integers(3)), axis=1)  # same winding, another first corner
    c = meshcurv.compute_curvatures(V, F, estimator=estimator)
    assert_same_curvature(c, ref, perm, s, estimator)
    scale = np.max(np.abs(ref.k1))
    distinct = np.abs(ref.k1 - ref.k2)[perm] > 1e-3 * scale
    cos = np.abs(np.sum(c.dir1 * (ref.dir1[perm] @ R.T), axis=1))
    assert np.all(cos[distinct] >= 1 - 1e-6)


WINDING_CASES = [
    pytest.param(
        name,
        marks=pytest.mark.xfail(
            strict=True,
            reason="the literal edge tensor (teaching only) uses the edge direction t_e, whose "
            "product with the normal jump is not odd under reversed winding",
        ),
    )
    if name == "edge_tensor_literal"
    else name
    for name in ESTIMATORS
]


@pytest.mark.parametrize("estimator", WINDING_CASES)
def test_reversed_winding_flips_and_swaps_the_principal_curvatures(estimator):
    ref = reference(estimator)
    with pytest.warns(meshcurv.MeshOrientationWarning):  # the reversed torus is inside out
        c = meshcurv.compute_curvatures(MESH.vertices, MESH.faces[:, ::-1], estimator=estimator)
    np.testing.assert_allclose(c.normals, -ref.normals, rtol=0, atol=1e-12)
    scale = np.max(np.abs(ref.k1))
    if estimator in UNSIGNED_ESTIMATORS:
        want1, want2 = ref.k1, ref.k2
    else:
        want1, want2 = -ref.k2, -ref.k1
    np.testing.assert_allclose(c.k1, want1, rtol=1e-9, atol=1e-9 * scale)
    np.testing.assert_allclose(c.k2, want2, rtol=1e-9, atol=1e-9 * scale)
