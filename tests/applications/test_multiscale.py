"""Multi-scale curvature: a bumpy sphere shows its bumps at fine scales and 1/r at coarse ones."""

import numpy as np
import pytest

from meshcurv.applications.multiscale import MultiscaleCurvatures, multiscale, select_scale
from meshcurv.reference.meshes import icosphere

EPS, OMEGA = 0.01, 12.0


@pytest.fixture(scope="module")
def bumpy():
    """r = 1 + eps cos(omega z) on the unit sphere, and its mean curvature to first order in eps:
    H = 1 - eps g - (eps / 2) Lap_S g, Lap_S g(z) = (1 - z^2) g'' - 2 z g' (Jacobi operator)."""
    s = icosphere(4)
    z = s.vertices[:, 2]
    g = np.cos(OMEGA * z)
    lap = -(1 - z**2) * OMEGA**2 * np.cos(OMEGA * z) + 2 * z * OMEGA * np.sin(OMEGA * z)
    return s.vertices * (1 + EPS * g)[:, None], s.faces, 1 - EPS * g - 0.5 * EPS * lap


@pytest.mark.slow
def test_bumpy_sphere_radius_scales(bumpy):
    V, F, H_bumps = bumpy
    ms = multiscale(V, F, scales=[0, 12])
    assert ms.k1.shape == (2, V.shape[0]) and ms.kind == "radius"
    fine, coarse = ms.mean
    assert np.corrcoef(fine, H_bumps)[0, 1] > 0.99  # the fine scale follows the bumps
    assert fine.std() == pytest.approx(H_bumps.std(), rel=0.2)
    assert np.abs(coarse - 1).max() < 0.03  # the coarse one sees the unit sphere
    assert np.abs(ms.gaussian[1] - 1).max() < 0.05
    np.testing.assert_allclose(ms.lengths, [0, 12 * ms.mean_edge_length])


@pytest.mark.slow
def test_bumpy_sphere_flow_scales_and_selection(bumpy):
    V, F, H_bumps = bumpy
    ms = multiscale(V, F, scales=[0, 1, 10, 100], kind="flow")
    assert np.corrcoef(ms.mean[0], H_bumps)[0, 1] > 0.99
    assert np.abs(ms.mean[-1] - 1).max() < 0.01  # area kept: the sphere's H = 1/r
    spread = ms.mean.std(axis=1)
    assert np.all(np.diff(spread) < 0)  # the bumps fade with the flow time
    index, value = select_scale(ms)
    np.testing.assert_array_equal(value, ms.mean[index, np.arange(V.shape[0])])
    assert np.mean(index == 3) > 0.5  # the plateau of a sphere with small bumps: the coarse end


def test_sphere_same_at_every_scale():
    s = icosphere(3, radius=2.0)
    for kind in ("radius", "flow"):
        ms = multiscale(s.vertices, s.faces, scales=[0, 2, 4], kind=kind)
        np.testing.assert_allclose(ms.mean, 0.5, rtol=0.02)
        np.testing.assert_allclose(ms.gaussian, 0.25, rtol=0.04)


def test_select_scale_plateau_and_nan():
    q = np.array([[5.0, np.nan], [1.0, 2.0], [1.01, 2.0], [3.0, 7.0]])
    ms = MultiscaleCurvatures(np.arange(4.0), np.arange(4.0), "radius", q, q, q, q * q, 1.0)
    index, value = select_scale(ms)
    assert index.tolist() == [2, 1] and value.tolist() == [1.01, 2.0]
    one = MultiscaleCurvatures(np.ones(1), np.ones(1), "radius", q[:1], q[:1], q[:1], q[:1], 1.0)
    assert select_scale(one)[0].tolist() == [0, 0]
    with pytest.raises(ValueError, match="quantity"):
        select_scale(ms, "shape_index")


def test_defaults_pinned_and_bad_input():
    s = icosphere(2)
    a = multiscale(s.vertices, s.faces)
    b = multiscale(s.vertices, s.faces, [0, 2, 4, 8], kind="radius", estimator="lsq", flow_steps=4)
    np.testing.assert_array_equal(a.mean, b.mean)
    for bad in ([], [-1.0], [np.nan], "1"):
        with pytest.raises(ValueError, match="scales"):
            multiscale(s.vertices, s.faces, bad)
    with pytest.raises(ValueError, match="kind"):
        multiscale(s.vertices, s.faces, [1], kind="time")
    with pytest.raises(ValueError, match="flow_steps"):
        multiscale(s.vertices, s.faces, [1], kind="flow", flow_steps=0)
