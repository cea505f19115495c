"""Every application scales exactly with the mesh under powers of two, 2^-150 to 2^150.

Positions and lengths scale by ``s``, curvatures by ``1 / s``, flow times by ``s^2``; labels and
counts do not change. Exactly: multiplying by a power of two is exact in float64.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import JIT_DISABLED
from hypothesis import given, settings
from hypothesis import strategies as st

import meshcurv
from meshcurv.applications.features import ridges, valleys
from meshcurv.applications.flow import METHODS, mean_curvature_flow
from meshcurv.applications.multiscale import multiscale
from meshcurv.applications.segment import by_curvature_sign, by_shape_class
from meshcurv.reference.meshes import ellipsoid

E = ellipsoid(2)
EXPONENTS = st.integers(-150, 150)


@pytest.mark.parametrize("method", METHODS)
@settings(max_examples=2 if JIT_DISABLED else 4, deadline=None)
@given(exponent=EXPONENTS)
def test_flow(method, exponent):
    s = 2.0**exponent
    ref = mean_curvature_flow(E.vertices, E.faces, 0.01, 2, method=method)
    got = mean_curvature_flow(E.vertices * s, E.faces, 0.01 * s * s, 2, method=method)
    np.testing.assert_array_equal(got / s, ref)


@settings(max_examples=2 if JIT_DISABLED else 4, deadline=None)
@given(exponent=EXPONENTS)
def test_ridges_valleys_and_segments(exponent):
    s = 2.0**exponent
    for lines in (ridges, valleys):
        ref, got = lines(E.vertices, E.faces), lines(E.vertices * s, E.faces)
        np.testing.assert_array_equal(got.points / s, ref.points)
        np.testing.assert_array_equal(got.segments, ref.segments)
        np.testing.assert_array_equal(got.strength * s, ref.strength)
    c = meshcurv.compute_curvatures(E.vertices, E.faces)
    c2 = meshcurv.compute_curvatures(E.vertices * s, E.faces)
    for segment in (by_shape_class, by_curvature_sign):
        np.testing.assert_array_equal(segment(c2, E.faces).labels, segment(c, E.faces).labels)


@pytest.mark.parametrize("kind", ["radius", "flow"])
@settings(max_examples=2 if JIT_DISABLED else 3, deadline=None)
@given(exponent=EXPONENTS)
def test_multiscale(kind, exponent):
    s = 2.0**exponent
    ref = multiscale(E.vertices, E.faces, (0.0, 2.0), kind=kind)
    got = multiscale(E.vertices * s, E.faces, (0.0, 2.0), kind=kind)
    np.testing.assert_array_equal(got.k1 * s, ref.k1)
    np.testing.assert_array_equal(got.k2 * s, ref.k2)
