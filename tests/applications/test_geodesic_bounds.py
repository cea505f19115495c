"""Heat geodesics at any scale, with several sources, and on several components."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import JIT_DISABLED
from hypothesis import given, settings
from hypothesis import strategies as st

from meshcurv.applications.geodesic import HeatGeodesics, distance, edge_distance
from meshcurv.config import SEPARATE_SOURCES_MAX
from meshcurv.reference.meshes import icosphere, torus

SPHERE = icosphere(3)
D0 = distance(SPHERE.vertices, SPHERE.faces, [0])


@pytest.mark.parametrize("scale", [1e15, 1e20, 1e40, 1e59, 1e-20, 1e-100])
def test_large_and_small_coordinates_keep_the_distance(scale):
    # a scale of 1e15 once gave max d/s 2.11, 1e20 ... 1e59 gave 0 (the heat source overflowed)
    d = distance(SPHERE.vertices * scale, SPHERE.faces, [0])
    assert np.all(np.isfinite(d))
    np.testing.assert_allclose(d / scale, D0, rtol=1e-9, atol=1e-9)
    assert abs(d.max() / scale - np.pi) < 0.1


@settings(max_examples=2 if JIT_DISABLED else 8, deadline=None)
@given(exponent=st.integers(-150, 150))
def test_powers_of_two_scale_the_distance_exactly(exponent):
    s = 2.0**exponent
    d = distance(SPHERE.vertices * s, SPHERE.faces, [0])
    np.testing.assert_array_equal(d / s, D0)


@pytest.mark.parametrize("sources", [[0, 100, 500], [3, 7, 40, 200, 600], list(range(0, 640, 16))])
def test_several_sources_are_exact_there_and_below_the_edge_paths(sources):
    # three sources once gave 0.009 and 0.033 at two of them and up to 16% above Dijkstra
    d = distance(SPHERE.vertices, SPHERE.faces, sources)
    along_edges = edge_distance(SPHERE.vertices, SPHERE.faces, sources)
    assert np.all(d[sources] == 0.0)
    assert np.all(d <= along_edges)
    assert np.all(d >= 0.0)
    if len(sources) <= SEPARATE_SOURCES_MAX:  # solved one by one: the nearest source's distance
        each = np.min([distance(SPHERE.vertices, SPHERE.faces, [s]) for s in sources], axis=0)
        np.testing.assert_allclose(d, np.minimum(each, along_edges), rtol=1e-12, atol=1e-12)


def test_sources_on_different_components_are_each_zero():
    a = icosphere(2)
    b = torus(16, 8)
    V = np.vstack([a.vertices, b.vertices + [10.0, 0.0, 0.0]])
    F = np.vstack([a.faces, b.faces + a.n_vertices])
    sources = [5, a.n_vertices + 17]
    heat = HeatGeodesics(V, F)
    d = heat.distance(sources)
    assert np.all(d[sources] == 0.0)
    np.testing.assert_allclose(d[: a.n_vertices], heat.distance([5])[: a.n_vertices])
    np.testing.assert_allclose(
        d[a.n_vertices :], heat.distance([a.n_vertices + 17])[a.n_vertices :]
    )
    assert np.isinf(heat.distance([5])[a.n_vertices :]).all()


def test_many_sources_on_two_components_each_measured_from_its_own():
    """More sources than are solved one by one: one joint solve, shifted per component, so
    one component's distances do not depend on the sources of the other."""
    a = icosphere(3)
    b = icosphere(3, radius=2.0)
    V = np.vstack([a.vertices, b.vertices + [10.0, 0.0, 0.0]])
    F = np.vstack([a.faces, b.faces + a.n_vertices])
    heat = HeatGeodesics(V, F)
    n = a.n_vertices
    many = list(range(0, 2 * SEPARATE_SOURCES_MAX + 2, 2))  # on a, more than solved one by one
    others = list(range(1, 2 * SEPARATE_SOURCES_MAX + 3, 2))
    d1 = heat.distance(many + [n + 3])
    d2 = heat.distance(others + [n + 3])  # other sources on a, the same on b
    d3 = heat.distance(many + [n + 7])  # the same on a, another on b
    np.testing.assert_allclose(d1[n:], d2[n:], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(d1[:n], d3[:n], rtol=1e-9, atol=1e-12)
    assert d1[n + 3] == 0.0 and d1[n:].max() > 1.0  # b is measured from its own source


def test_many_sources_joint_solve_equals_each_component_alone():
    """Two equal spheres: the joint solve equals each sphere computed on its own."""
    a = icosphere(3)
    V = np.vstack([a.vertices, a.vertices + [10.0, 0.0, 0.0]])
    F = np.vstack([a.faces, a.faces + a.n_vertices])
    n = a.n_vertices
    many = list(range(0, 2 * SEPARATE_SOURCES_MAX + 2, 2))
    joint = HeatGeodesics(V, F).distance(many + [n + 3])
    alone = HeatGeodesics(a.vertices, a.faces)
    np.testing.assert_allclose(joint[:n], alone.distance(many), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(joint[n:], alone.distance([3]), rtol=1e-9, atol=1e-12)
