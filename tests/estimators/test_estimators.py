"""The curvature-tensor estimators of meshcurv.estimators on analytic surfaces, and their options.

Error bounds are the values measured with each estimator's default neighbourhood (see
``docs/accuracy.md``) with a margin of about 1.5x.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import angle_error_degrees

import meshcurv
from meshcurv import principal_curvatures
from meshcurv.reference.meshes import cylinder, ellipsoid, height_field, icosphere, torus
from meshcurv.stages.geometry import mean_edge_length_kernel


def _surfaces():
    return {
        "sphere": (icosphere(2), icosphere(3)),
        "torus": (torus(24, 12), torus(48, 24)),
        "jittered_torus": (torus(24, 12, jitter=0.3, seed=1), torus(48, 24, jitter=0.3, seed=1)),
        "ellipsoid": (ellipsoid(2), ellipsoid(3)),
        "saddle": (
            height_field("saddle", 11, diagonal="same"),
            height_field("saddle", 21, diagonal="same"),
        ),
    }


SURFACES = _surfaces()


def exact_principal(mesh, unsigned: bool):
    """Analytic ``k1, k2, dir1``; for unsigned estimators ordered by ``|k|``."""
    if not unsigned:
        return mesh.k1, mesh.k2, mesh.dir1
    big = np.abs(mesh.k1) >= np.abs(mesh.k2)
    a1 = np.where(big, np.abs(mesh.k1), np.abs(mesh.k2))
    a2 = np.where(big, np.abs(mesh.k2), np.abs(mesh.k1))
    return a1, a2, np.where(big[:, None], mesh.dir1, mesh.dir2)


def errors(mesh, k1, k2, dir1, unsigned=False):
    """RMS error of k1, k2 over the curvature scale; median and 95th pct direction error."""
    a1, a2, ad1 = exact_principal(mesh, unsigned)
    inside = mesh.interior
    scale = np.sqrt(np.mean(a1[inside] ** 2 + a2[inside] ** 2) / 2)
    e1 = np.sqrt(np.mean((k1 - a1)[inside] ** 2)) / scale
    e2 = np.sqrt(np.mean((k2 - a2)[inside] ** 2)) / scale
    distinct = inside & (np.abs(a1 - a2) > 0.2 * scale)
    if not distinct.any():
        return e1, e2, np.nan, np.nan
    angles = angle_error_degrees(dir1, ad1, distinct)
    return e1, e2, float(np.median(angles)), float(np.percentile(angles, 95))


# measured (coarse, fine) maxima of (e_k1, e_k2) and fine (median, p95) direction errors
BOUNDS = {
    ("lsq", "sphere"): (0.001, 0.001, None),
    ("lsq", "torus"): (0.06, 0.015, (0.4, 0.5)),
    ("lsq", "jittered_torus"): (0.13, 0.09, (2.5, 6.0)),
    ("lsq", "ellipsoid"): (0.38, 0.15, (1.0, 2.4)),
    ("lsq", "saddle"): (0.10, 0.065, (0.03, 0.6)),
    ("normal_cycle", "sphere"): (0.13, 0.045, None),
    ("normal_cycle", "torus"): (0.22, 0.067, (0.36, 0.47)),
    ("normal_cycle", "jittered_torus"): (0.24, 0.09, (2.7, 5.8)),
    ("normal_cycle", "ellipsoid"): (0.52, 0.17, (0.87, 2.6)),
    ("normal_cycle", "saddle"): (0.10, 0.036, (0.03, 0.6)),
    ("edge_tensor", "sphere"): (0.05, 0.026, None),
    ("edge_tensor", "torus"): (0.24, 0.061, (0.45, 0.47)),
    ("edge_tensor", "jittered_torus"): (0.26, 0.10, (2.8, 5.9)),
    ("edge_tensor", "ellipsoid"): (0.52, 0.18, (0.87, 2.4)),
    ("edge_tensor", "saddle"): (0.08, 0.032, (0.045, 0.6)),
    ("normal_covariance", "sphere"): (0.083, 0.015, None),
    ("normal_covariance", "torus"): (0.16, 0.071, (1.25, 14.2)),
    ("normal_covariance", "jittered_torus"): (0.17, 0.088, (3.3, 17.2)),
    ("normal_covariance", "ellipsoid"): (0.40, 0.24, (0.85, 3.3)),
    ("quadric", "sphere"): (0.14, 0.035, None),
    ("quadric", "torus"): (0.43, 0.10, (1.1, 1.4)),
    ("quadric", "jittered_torus"): (0.47, 0.12, (2.3, 5.3)),
    ("quadric", "ellipsoid"): (0.16, 0.065, (0.7, 2.0)),
    ("quadric", "saddle"): (0.065, 0.02, (0.07, 1.0)),
}


@pytest.mark.parametrize(("estimator", "surface"), sorted(BOUNDS))
def test_accuracy_on_analytic_surfaces(estimator, surface):
    coarse_bound, fine_bound, direction_bound = BOUNDS[(estimator, surface)]
    unsigned = estimator == "normal_covariance"
    measured = []
    for mesh in SURFACES[surface]:
        k1, k2, d1, d2 = principal_curvatures(mesh.vertices, mesh.faces, estimator=estimator)
        assert np.all(np.isfinite(k1[mesh.interior]) & np.isfinite(k2[mesh.interior]))
        finite = np.isfinite(k1)
        assert np.all(k1[finite] >= k2[finite])
        assert np.allclose(np.linalg.norm(d1, axis=1), 1.0)
        assert np.allclose(np.sum(d1 * d2, axis=1), 0.0, atol=1e-12)
        measured.append(errors(mesh, k1, k2, d1, unsigned))
    (c1, c2, _, _), (f1, f2, median, p95) = measured
    assert max(c1, c2) < coarse_bound
    assert max(f1, f2) < fine_bound
    if direction_bound is not None:
        assert median < direction_bound[0]
        assert p95 < direction_bound[1]
    if max(c1, c2) < 1e-12:  # exact at both resolutions (lsq with Max's normals on a sphere)
        assert max(f1, f2) < 1e-12
    else:  # errors decrease with refinement
        assert max(f1, f2) < max(c1, c2)


def _est(mesh, estimator, **options):
    k1, k2, d1, _ = principal_curvatures(mesh.vertices, mesh.faces, estimator=estimator, **options)
    return k1, k2, d1


def _edge_length(mesh):
    adj = meshcurv.build_adjacency(mesh.faces, mesh.n_vertices)
    return float(mean_edge_length_kernel(mesh.vertices, adj.vv_indptr, adj.vv_indices))


@pytest.mark.parametrize("estimator", ["normal_cycle", "edge_tensor"])
def test_edge_tensors_converge_on_irregular_meshes_with_a_larger_neighbourhood(estimator):
    # measured on the fine jittered torus: one-ring 0.17, smoothed 0.045, radius 1.5 h 0.076
    mesh = SURFACES["jittered_torus"][1]
    h = _edge_length(mesh)
    one_ring = max(errors(mesh, *_est(mesh, estimator, rings=1))[:2])
    smoothed = max(errors(mesh, *_est(mesh, estimator, rings=1, smooth_iterations=2))[:2])
    ball = max(errors(mesh, *_est(mesh, estimator, radius=1.5 * h))[:2])
    assert one_ring > 0.12
    assert smoothed < 0.07
    assert ball < 0.12


def test_one_ring_normal_cycle_is_biased_on_valence_4_8_grids():
    # the alternating-diagonal grid has valence 4 and 8; measured: one-ring 0.39 at both
    # resolutions, radius 2h 0.10 -> 0.044, two smoothing steps 0.065 -> 0.043
    coarse, fine = (height_field("saddle", n) for n in (11, 21))
    for mesh in (coarse, fine):
        assert max(errors(mesh, *_est(mesh, "normal_cycle", rings=1))[:2]) > 0.3
    ball = [
        max(errors(m, *_est(m, "normal_cycle", radius=2 * _edge_length(m)))[:2])
        for m in (coarse, fine)
    ]
    assert ball[1] < ball[0] < 0.15
    smoothed = _est(fine, "normal_cycle", rings=1, smooth_iterations=2)
    assert max(errors(fine, *smoothed)[:2]) < 0.065


def test_literal_edge_tensor_does_not_estimate_curvature():
    # the literal Delta n (x) t_e has trace Delta n . t_e ~ 0: H ~ 0 on a sphere at any resolution
    for mesh in SURFACES["sphere"]:
        k1, k2, _ = _est(mesh, "edge_tensor_literal")
        assert np.max(np.abs(k1 + k2)) < 0.05
        assert abs(np.mean(k1) - 1.0) > 0.9
    coarse, fine = SURFACES["torus"]
    e_coarse = max(errors(coarse, *_est(coarse, "edge_tensor_literal"))[:2])
    e_fine, _, median, _ = errors(fine, *_est(fine, "edge_tensor_literal"))
    assert e_coarse > 0.6 and e_fine > 0.6
    assert median > 40.0  # directions at 45 degrees: the symmetrised off-diagonal term


def test_normal_cycle_eigenvector_swap_on_a_cylinder():
    # edges along the axis carry the dihedral angle: T's large eigenvector is the axis, the
    # direction of *zero* curvature; the returned k1 = 1/r must point around the cylinder
    mesh = cylinder(24, 8, radius=2.0, length=3.0)
    k1, k2, d1 = _est(mesh, "normal_cycle", rings=1)
    inside = mesh.interior
    assert np.allclose(k1[inside], 0.5, rtol=0.02)
    assert np.allclose(k2[inside], 0.0, atol=1e-9)
    assert np.max(angle_error_degrees(d1, mesh.dir1, inside)) < 1e-6


def test_normal_covariance_is_unsigned():
    # inside the bowl z = (x^2 + y^2)/2 (upward normal) both signed curvatures are negative
    mesh = height_field("bowl", 21, diagonal="same")
    k1, k2, _ = _est(mesh, "normal_covariance")
    signed1, _, _ = _est(mesh, "lsq")
    centre = mesh.interior & (np.linalg.norm(mesh.vertices[:, :2], axis=1) < 0.5)
    assert np.all(signed1[centre] < 0)
    assert np.all(k2[centre] >= 0)
    # magnitudes within 25% (measured 1.1-1.2 for |k| = 0.9-0.95: anisotropic one-rings)
    assert np.allclose(k1[centre], np.abs(mesh.k2[centre]), rtol=0.25)
    assert np.allclose(k2[centre], np.abs(mesh.k1[centre]), rtol=0.25)


def test_normal_covariance_directions_on_the_torus_outside():
    # on the outer, convex half of the torus the larger |k| (1/r, around the tube) has dir1
    mesh = torus(48, 24)
    _, _, d1 = _est(mesh, "normal_covariance")
    outer = mesh.gaussian > 0.05
    angles = angle_error_degrees(d1, mesh.dir1, outer)
    assert np.median(angles) < 4.0
    assert np.percentile(angles, 95) < 8.0
