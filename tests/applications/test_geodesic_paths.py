"""Heat geodesics on several components and many sources, the edge-path bound, the length unit."""

from __future__ import annotations

import numpy as np
import pytest

from meshcurv.applications.geodesic import HeatGeodesics, _length_unit, edge_distance
from meshcurv.config import SEPARATE_SOURCES_MAX
from meshcurv.reference.meshes import icosphere, two_spheres


@pytest.fixture(scope="module")
def spheres():
    m = two_spheres(2)
    return m.vertices, m.faces, HeatGeodesics(m.vertices, m.faces)


def test_each_component_is_measured_from_its_own_sources(spheres):
    # more sources than are solved one by one: one joint solve, each component shifted by its
    # own sources' potential
    V, F, h = spheres
    half = V.shape[0] // 2
    first = np.arange(0, 2 * SEPARATE_SOURCES_MAX, 2)  # on the first sphere only
    b = half + 7
    joint = h.distance(np.append(first, b))
    alone = h.distance(np.array([b]))
    np.testing.assert_allclose(joint[half:], alone[half:], rtol=1e-6, atol=1e-9)
    assert np.all(np.isinf(alone[:half]))


def test_exactly_the_most_separate_sources_are_solved_one_by_one():
    m = icosphere(2)
    h = HeatGeodesics(m.vertices, m.faces)
    for k, separate in ((SEPARATE_SOURCES_MAX, True), (SEPARATE_SOURCES_MAX + 1, False)):
        s = np.arange(0, 3 * k, 3)
        nearest = np.min([h.distance(np.array([i])) for i in s], axis=0)
        assert np.allclose(h.distance(s), nearest, rtol=1e-12, atol=1e-12) == separate


def test_the_distance_never_exceeds_the_edge_path():
    m = icosphere(1)
    h = HeatGeodesics(m.vertices, m.faces, time_factor=30.0)
    d = h.distance(np.array([0]))
    along = edge_distance(m.vertices, m.faces, np.array([0]))
    assert np.all(d <= along)
    assert np.any(d == along) and np.any(d[1:] < along[1:])


@pytest.mark.parametrize(
    ("length", "unit"),
    [(1.0, 1.0), (3.0, 4.0), (2.8, 2.0), (0.7, 0.5), (0.72, 1.0), (0.0, 1.0),
     (np.inf, 1.0), (np.nan, 1.0)],
)  # fmt: skip
def test_the_length_unit_is_the_power_of_two_nearest_in_log_scale(length, unit):
    assert _length_unit(length) == unit
