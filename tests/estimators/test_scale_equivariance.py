"""Exact scale equivariance over powers of two, 2^-150 to 2^150, for every estimator.

Multiplying the vertices by ``s = 2^e`` is exact in float64, and so must be the results: ``K s^2``,
``H s``, ``k1 s``, ``k2 s`` equal the unscaled values bit for bit, with the same flags (a vertex
whose value cannot follow would have to be flagged). ``torus(16, 8)`` scaled by 2^100 once gave
``k = 0`` with flags 0 from ``normal_covariance`` (its moments grew as ``s^12``).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from conftest import JIT_DISABLED
from hypothesis import given, settings
from hypothesis import strategies as st

import meshcurv
from meshcurv.reference.meshes import torus

MESH = torus(16, 8)


@functools.cache
def reference(estimator):
    return meshcurv.compute_curvatures(MESH.vertices, MESH.faces, estimator=estimator)


def assert_scales_exactly(estimator, exponent):
    s = 2.0**exponent
    ref = reference(estimator)
    c = meshcurv.compute_curvatures(MESH.vertices * s, MESH.faces, estimator=estimator)
    np.testing.assert_array_equal(c.flags, ref.flags)
    np.testing.assert_array_equal(c.gaussian * s * s, ref.gaussian)
    np.testing.assert_array_equal(c.mean * s, ref.mean)
    np.testing.assert_array_equal(c.k1 * s, ref.k1)
    np.testing.assert_array_equal(c.k2 * s, ref.k2)
    np.testing.assert_array_equal(c.dir1, ref.dir1)


@pytest.mark.parametrize("estimator", meshcurv.ESTIMATORS)
@pytest.mark.parametrize("exponent", [-150, -120, 100, 150])
def test_the_extremes(estimator, exponent):
    assert_scales_exactly(estimator, exponent)


@pytest.mark.parametrize("estimator", meshcurv.ESTIMATORS)
@settings(max_examples=2 if JIT_DISABLED else 6, deadline=None)
@given(exponent=st.integers(-150, 150))
def test_any_power_of_two(estimator, exponent):
    assert_scales_exactly(estimator, exponent)


def test_the_reported_case_gives_the_curvature_not_zero():
    t = torus(16, 8)
    ref = meshcurv.compute_curvatures(t.vertices, t.faces, estimator="normal_covariance")
    s = 2.0**100
    c = meshcurv.compute_curvatures(t.vertices * s, t.faces, estimator="normal_covariance")
    assert np.all(c.flags == 0)
    assert np.all(c.k1 * s > 0.5) and np.all(c.k2 * s > 0.1)
    np.testing.assert_array_equal(c.k1 * s, ref.k1)
