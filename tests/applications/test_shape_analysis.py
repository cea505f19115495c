"""Shape-index / curvedness distributions, their descriptor and the distance between descriptors."""

from __future__ import annotations

import functools
import itertools

import numpy as np
import pytest
from conftest import JIT_DISABLED
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import meshcurv
from meshcurv.applications.shape_analysis import (
    ShapeDescriptor,
    descriptor_distance,
    shape_descriptor,
    shape_distribution,
    shape_distributions_by_component,
    shape_summary,
)
from meshcurv.reference.meshes import height_field, icosphere, icosphere_arrays, torus, two_spheres


def rounded_box(level: int, half=(1.0, 1.0, 1.0), rho: float = 0.3):
    """The icosphere's vertices moved along their rays onto a box with edges rounded by ``rho``."""
    U, F = icosphere_arrays(level, 1.0)
    inner = np.asarray(half) - rho
    lo, hi = np.zeros(len(U)), np.full(len(U), 10.0)
    for _ in range(60):  # bisection on the distance to the inner box along each ray
        t = 0.5 * (lo + hi)
        outside = np.linalg.norm(np.maximum(np.abs(U * t[:, None]) - inner, 0), axis=1) > rho
        hi, lo = np.where(outside, t, hi), np.where(outside, lo, t)
    return U * (0.5 * (lo + hi))[:, None], F


def scaled_icosphere(level, axes):
    U, F = icosphere_arrays(level, 1.0)
    return U * np.asarray(axes), F


def shape_family():
    """Seven shapes, each at three resolutions (a different mesh at each)."""
    levels = (3, 4, 5)
    return {
        "sphere": [scaled_icosphere(k, (1, 1, 1)) for k in levels],
        "ellipsoid 3:2:1": [scaled_icosphere(k, (3, 2, 1)) for k in levels],
        "ellipsoid 2:2:1": [scaled_icosphere(k, (2, 2, 1)) for k in levels],
        "torus R/r = 3": [(t.vertices, t.faces) for t in (torus(2 * n, n) for n in (20, 32, 48))],
        "torus R/r = 1.5": [
            (t.vertices, t.faces) for t in (torus(3 * n // 2, n, 1.5, 1.0) for n in (24, 36, 56))
        ],
        "rounded box": [rounded_box(k) for k in levels],
        "saddle patch": [
            (h.vertices, h.faces) for h in (height_field("saddle", n) for n in (25, 41, 61))
        ],
    }


def moved(V, F, seed):
    """Normal noise of 1% of the mean edge length, a rotation, a scale and a translation."""
    rng = np.random.default_rng(seed)
    c = meshcurv.compute_curvatures(V, F, principal=False)
    V = V + (0.01 * c.mean_edge_length * rng.standard_normal(len(V)))[:, None] * c.normals
    R = Rotation.random(random_state=seed).as_matrix()
    scale = float(np.exp(rng.uniform(-2.0, 2.0)))
    return scale * V @ R.T + rng.uniform(-10, 10, 3), F


@pytest.mark.slow
def test_each_shape_is_nearer_to_itself_than_to_any_other():
    descriptors = {}
    for name, meshes in shape_family().items():
        for i, (V, F) in enumerate(meshes):
            V, F = moved(V, F, seed=100 * i + len(name))
            descriptors[name, i] = shape_descriptor(shape_distribution(V, F))
    names = sorted({name for name, _ in descriptors})
    for name in names:
        own = [k for k in descriptors if k[0] == name]
        others = [k for k in descriptors if k[0] != name]
        within = max(descriptor_distance(descriptors[a], descriptors[b])
                     for a, b in itertools.combinations(own, 2))  # fmt: skip
        between = min(descriptor_distance(descriptors[a], descriptors[b])
                      for a in own for b in others)  # fmt: skip
        # measured: the smallest ratio is 2.1 (ellipsoid 2:2:1 against 3:2:1)
        assert between > 1.5 * within, (name, within, between)


@functools.cache
def _small():
    t = torus(24, 12)
    return t.vertices, t.faces, shape_descriptor(shape_distribution(t.vertices, t.faces))


@settings(max_examples=2 if JIT_DISABLED else 5, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    log_scale=st.floats(-6.0, 6.0),
    shift=st.tuples(*[st.floats(-100.0, 100.0)] * 3),
)
def test_rigid_motion_and_scale_leave_the_descriptor(seed, log_scale, shift):
    V, F, d0 = _small()
    R = Rotation.random(random_state=seed).as_matrix()
    V2 = np.exp(log_scale) * V @ R.T + np.asarray(shift)
    dist = shape_distribution(V2, F)
    d = shape_descriptor(dist)
    assert descriptor_distance(d, d0) < 1e-6
    np.testing.assert_allclose(d.histogram, d0.histogram, atol=1e-7)
    assert dist.weights.sum() == pytest.approx(1.0)


def test_sphere_has_shape_index_one_and_normalised_curvedness_one():
    s = icosphere(3, radius=7.0)
    dist = shape_distribution(s.vertices, s.faces)
    mean_s, mean_c = dist.mean()
    assert mean_s == pytest.approx(1.0, abs=1e-3)
    assert mean_c == pytest.approx(1.0, rel=0.01)
    assert dist.length == pytest.approx(7.0, rel=0.01)
    d = shape_descriptor(dist, smoothing=0)
    assert d.histogram.sum() == pytest.approx(1.0)
    assert d.histogram[-1].sum() == pytest.approx(1.0)  # every vertex in the S = 1 row


def test_flat_vertices_spread_over_the_shape_index_bins():
    h = height_field("saddle", 9)
    V = h.vertices.copy()
    V[:, 2] = 0.0  # a plane: k1 = k2 = 0 at every interior vertex
    d = shape_descriptor(shape_distribution(V, h.faces), bins=(8, 6), smoothing=0)
    np.testing.assert_allclose(d.histogram[:, 0], 1.0 / 8)
    assert d.histogram[:, 1:].sum() == 0.0


def test_distance_is_a_total_variation():
    V, F, d = _small()
    s = icosphere(2)
    e = shape_descriptor(shape_distribution(s.vertices, s.faces))
    assert descriptor_distance(d, d) == 0.0
    assert 0.0 < descriptor_distance(d, e) <= 1.0
    assert descriptor_distance(d, e) == pytest.approx(descriptor_distance(e, d))


def test_components_each_have_their_own_length():
    s = two_spheres(3, radius=1.0, offset=3.0)
    V = s.vertices.copy()
    second = np.arange(V.shape[0]) >= V.shape[0] // 2
    V[second] *= 4.0  # the second sphere four times larger, further away
    parts = shape_distributions_by_component(V, s.faces)
    assert len(parts) == 2
    for part in parts:
        assert part.mean()[1] == pytest.approx(1.0, rel=0.02)
    assert parts[1].length == pytest.approx(4.0 * parts[0].length, rel=1e-6)
    whole = shape_distribution(V, s.faces)
    assert whole.n_vertices == parts[0].n_vertices + parts[1].n_vertices


def test_summary_and_text():
    V, F, d = _small()
    summary = shape_summary(shape_distribution(V, F))
    assert set(summary) >= {"shape_index", "normalised_curvedness", "descriptor"}
    assert summary["shape_index"]["p5"] <= summary["shape_index"]["p50"]
    assert summary["shape_index"]["p50"] <= summary["shape_index"]["p95"]
    head, values = summary["descriptor"].split(":")
    assert head == "16x12" and len(values.split()) == 16 * 12
    assert sum(int(v) for v in values.split()) == pytest.approx(10_000, abs=200)


def test_curvatures_can_be_passed_in():
    V, F, d = _small()
    c = meshcurv.compute_curvatures(V, F)
    assert descriptor_distance(shape_descriptor(shape_distribution(V, F, curvatures=c)), d) == 0


def test_bad_input():
    V, F, d = _small()
    c = meshcurv.compute_curvatures(V, F, principal=False)
    with pytest.raises(ValueError, match="principal=True"):
        shape_distribution(V, F, curvatures=c)
    with pytest.raises(ValueError, match="not both"):
        shape_distribution(V, F, curvatures=c, rings=2)
    with pytest.raises(TypeError, match="Curvatures"):
        shape_distribution(V, F, curvatures="c")
    with pytest.raises(TypeError, match="ShapeDistribution"):
        shape_descriptor(d)
    dist = shape_distribution(V, F)
    with pytest.raises(ValueError, match="bins"):
        shape_descriptor(dist, bins=(1, 4))
    with pytest.raises(TypeError, match="bins"):
        shape_descriptor(dist, bins="many")
    with pytest.raises(ValueError, match="smoothing"):
        shape_descriptor(dist, smoothing=-1.0)
    with pytest.raises(TypeError, match="smoothing"):
        shape_descriptor(dist, smoothing="wide")
    with pytest.raises(ValueError, match="same bins"):
        descriptor_distance(d, shape_descriptor(dist, bins=8))
    with pytest.raises(TypeError, match="ShapeDescriptor"):
        descriptor_distance(d, d.histogram)
    with pytest.raises(ValueError, match="faces are needed"):
        shape_distributions_by_component(V, None, curvatures=meshcurv.compute_curvatures(V, F))


def test_no_usable_vertex():
    V = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    F = np.array([[0, 1, 2]])  # every vertex on the boundary: none usable
    with pytest.raises(ValueError, match="no usable vertex"):
        shape_distribution(V, F)
    with pytest.raises(ValueError, match="no usable vertex"):
        shape_distributions_by_component(V, F)


def test_descriptor_text_round_numbers():
    d = ShapeDescriptor(np.eye(2) / 2, np.linspace(-1, 1, 3), np.linspace(-3, 3, 3), 0.0)
    assert d.to_text() == "2x2:5000 0 0 5000"


def test_alias_is_the_module():
    import meshcurv.shape_analysis

    import meshcurv.applications.shape_analysis as module

    assert meshcurv.shape_analysis is module
    from meshcurv.shape_analysis import shape_descriptor as f

    assert f is shape_descriptor


def test_descriptor_text_round_trip():
    V, F, d = _small()
    back = ShapeDescriptor.from_text(d.to_text())
    assert back.histogram.shape == d.histogram.shape
    assert descriptor_distance(back, d) < 2e-3  # values rounded to 1/10000
    np.testing.assert_array_equal(back.log_curvedness_edges, d.log_curvedness_edges)
    for bad in ("", "16x12", "16x12:1 2", "axb:1", "2x2:1 1 1 -1", "2x2:0 0 0 0", "1x4:1 1 1 1"):
        with pytest.raises(ValueError, match="shape descriptor text"):
            ShapeDescriptor.from_text(bad)
