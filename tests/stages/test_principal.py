"""The principal-curvature stage: fallbacks, derived descriptors, options."""

import math

import numpy as np
import pytest

import meshcurv
from meshcurv.mesh import flags
from meshcurv.reference import meshes
from meshcurv.stages import shape
from meshcurv.stages.principal import symmetric_eigen_2x2, symmetric_eigen_2x2_vector


@pytest.mark.parametrize(
    ("s11", "s12", "s22"),
    [(1.0, 0.0, 2.0), (2.0, 0.0, 1.0), (0.3, -0.7, 0.1), (1.0, 1e-17, 1.0), (-1.0, 0.5, -1.0)],
)
def test_symmetric_eigen_2x2(s11, s12, s22):
    k1, k2, phi = symmetric_eigen_2x2(s11, s12, s22)
    w, _ = np.linalg.eigh([[s11, s12], [s12, s22]])
    assert k1 == pytest.approx(w[1], abs=1e-15) and k2 == pytest.approx(w[0], abs=1e-15)
    v = np.array([math.cos(phi), math.sin(phi)])
    # no special case swaps the vectors when s12 is (nearly) zero and s22 > s11
    np.testing.assert_allclose(np.array([[s11, s12], [s12, s22]]) @ v, k1 * v, atol=1e-14)


@pytest.mark.parametrize(
    ("s11", "s12", "s22"),
    [
        (1.0, 0.0, 2.0),
        (2.0, 0.0, 1.0),
        (0.3, -0.7, 0.1),
        (0.1, 0.7, 0.3),
        (0.1, -0.7, 0.3),
        (1.0, 1e-17, 1.0),
        (-1.0, 0.5, -1.0),
        (1.0, 0.0, 1.0),
    ],
)
def test_symmetric_eigen_2x2_vector(s11, s12, s22):
    k1, k2, cos_phi, sin_phi = symmetric_eigen_2x2_vector(s11, s12, s22)
    w, _ = np.linalg.eigh([[s11, s12], [s12, s22]])
    assert k1 == pytest.approx(w[1], abs=1e-15) and k2 == pytest.approx(w[0], abs=1e-15)
    # the half-angle formulas give cos and sin of phi = atan2(2 s12, s11 - s22) / 2
    phi = 0.5 * math.atan2(2.0 * s12, s11 - s22)
    assert cos_phi == pytest.approx(math.cos(phi), abs=1e-15)
    assert sin_phi == pytest.approx(math.sin(phi), abs=1e-15)
    v = np.array([cos_phi, sin_phi])
    # no special case swaps the vectors when s12 is (nearly) zero and s22 > s11
    np.testing.assert_allclose(np.array([[s11, s12], [s12, s22]]) @ v, k1 * v, atol=1e-14)


def test_single_triangle_falls_back_and_is_flagged():
    c = meshcurv.compute_curvatures([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], estimator="lsq")
    # each vertex has two neighbours that do span the plane: the fit is solvable and flat
    np.testing.assert_allclose(c.k1, 0.0, atol=1e-15)
    assert not (c.flags & flags.FIT_FALLBACK).any()
    assert (c.flags & flags.BOUNDARY).all()


def test_nearly_collinear_ring_falls_back():
    # a sliver: at every vertex the two neighbour offsets are nearly parallel (angle 1e-5 rad),
    # so the three equations for s11, s12, s22 are nearly dependent
    sliver = meshcurv.compute_curvatures(
        [[0, 0, 0], [1, 0, 0], [1, 1e-5, 0]], [[0, 1, 2]], estimator="lsq"
    )
    assert np.all(sliver.flags & flags.FIT_FALLBACK)
    assert np.all(np.isnan(sliver.k1))
    # the same vertex in a fat triangle is fine
    fat = meshcurv.compute_curvatures(
        [[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, 1, 2]], estimator="lsq"
    )
    assert not np.any(fat.flags & flags.FIT_FALLBACK)


# vertex 4 belongs only to a sliver whose other two vertices are 1e-5 apart: it falls back
SLIVER_FAN = (
    np.array([[0, 0, 0], [1, 0, 0], [1, 1e-5, 0], [0.5, -1, 0.1], [2, 0.5, 0.2]]),
    np.array([[0, 1, 2], [0, 3, 1], [1, 4, 2]]),
)


def test_fallback_rule_is_scale_free():
    V, F = SLIVER_FAN
    reference = meshcurv.compute_curvatures(V, F, estimator="lsq").flags
    assert (reference & flags.FIT_FALLBACK).any() and not (reference & flags.FIT_FALLBACK).all()
    for s in (1e-6, 1e-3, 1e3, 1e6):
        np.testing.assert_array_equal(
            meshcurv.compute_curvatures(V * s, F, estimator="lsq").flags, reference
        )


def test_fallback_values_are_documented():
    c = meshcurv.compute_curvatures(*SLIVER_FAN, estimator="lsq")
    fb = (c.flags & flags.FIT_FALLBACK) != 0
    assert np.all(np.isnan(c.k1[fb])) and np.all(np.isnan(c.k2[fb]))
    assert np.all(np.isfinite(c.k1[~fb]))
    np.testing.assert_allclose(np.linalg.norm(c.dir1[fb], axis=1), 1.0)
    np.testing.assert_allclose(np.sum(c.dir1[fb] * c.normals[fb], axis=1), 0.0, atol=1e-12)
    assert np.all(c.shape_class[fb] == shape.UNKNOWN)


def test_principal_false_skips_the_stage():
    m = meshes.torus(12, 8)
    c = meshcurv.compute_curvatures(m.vertices, m.faces, principal=False)
    assert c.k1 is None and c.dir2 is None
    assert "k1" not in c.as_dict() and "gaussian" in c.as_dict()
    with pytest.raises(ValueError, match="principal=True"):
        _ = c.shape_index


def test_derived_quantities_on_a_sphere_and_torus():
    sphere = meshes.icosphere(3, radius=2.0)
    c = meshcurv.compute_curvatures(sphere.vertices, sphere.faces, estimator="lsq")
    np.testing.assert_allclose(c.gaussian_fit, 0.25, rtol=1e-9)
    np.testing.assert_allclose(c.mean_fit, 0.5, rtol=1e-9)
    np.testing.assert_allclose(c.shape_index, 1.0, atol=1e-6)
    np.testing.assert_allclose(c.curvedness, 0.5, rtol=1e-9)
    assert np.all(c.shape_class == shape.ELLIPTIC)
    with pytest.warns(meshcurv.MeshOrientationWarning, match="inside out"):
        inside_out = meshcurv.compute_curvatures(
            sphere.vertices, sphere.faces[:, ::-1], estimator="lsq"
        )
    np.testing.assert_allclose(inside_out.shape_index, -1.0, atol=1e-6)

    torus = meshes.torus(60, 30)
    t = meshcurv.compute_curvatures(torus.vertices, torus.faces, estimator="lsq")
    outer = torus.gaussian > 0.05
    inner = torus.gaussian < -0.05
    assert np.all(t.shape_class[outer] == shape.ELLIPTIC)
    assert np.all(t.shape_class[inner] == shape.HYPERBOLIC)
    expected_si = (2 / np.pi) * np.arctan2(torus.k1 + torus.k2, torus.k1 - torus.k2)
    assert np.sqrt(np.mean((t.shape_index - expected_si) ** 2)) < 0.01
    top = np.abs(torus.gaussian) < 1e-3  # the top and bottom circles: k2 = 0
    assert np.all(t.shape_class[top] == shape.PARABOLIC)


def test_shape_class_codes_and_tolerance():
    k1 = np.array([0.0, 1.0, 1.0, 1.0, np.nan])
    k2 = np.array([0.0, 0.0, 0.5, -0.5, 0.0])
    got = shape.shape_class(k1, k2, tolerance=0.1)
    assert got.tolist() == [shape.PLANAR, shape.PARABOLIC, shape.ELLIPTIC, shape.HYPERBOLIC, -1]
    assert [shape.SHAPE_CLASS_NAMES[g] for g in got] == [
        "planar",
        "parabolic",
        "elliptic",
        "hyperbolic",
        "unknown",
    ]


def test_bad_weighting_names():
    m = meshes.torus(8, 6)
    with pytest.raises(ValueError, match="normal_weighting must be one of"):
        meshcurv.compute_curvatures(m.vertices, m.faces, normal_weighting="cosine")
    with pytest.raises(ValueError, match="fit_normal_weighting must be one of"):
        meshcurv.compute_curvatures(m.vertices, m.faces, fit_normal_weighting="x")
