"""Scale: no absolute tolerance, so V -> s V gives K / s^2, H / s, k / s and the same flags."""

import warnings

import messy_cases as mc
import numpy as np
import pytest

import meshcurv
from meshcurv.reference import meshes

# 1e-6 and 1e6, a power of two (exact scaling), and the ends of the accepted range
# (validation: extent >= 1e-130, |coordinate| <= 1e60)
SCALES = [1e-6, 1e6, 2.0**-40, 1e-125, 1e55]


def _messy_torus():
    """A jittered torus with a sliver, a zero-length edge, a fin, a hole and an isolated vertex."""
    t = meshes.torus(16, 8, jitter=0.15, seed=11)
    V, F = t.vertices, t.faces
    V, F = mc.t_junction_sliver(V, F, int(F[30, 0]), int(F[30, 1]))
    V, F = mc.split_vertex(V, F, 60)
    F = np.delete(F, [100, 101], axis=0)  # a hole: boundary vertices
    fin = V.shape[0]
    V = np.vstack([V, V[F[200, :2]].mean(axis=0) + [0, 0, 0.7], [[5.0, 5, 5]]])
    F = np.vstack([F, [[F[200, 0], F[200, 1], fin]], F[[7]], [[3, 3, 9]]])
    F[150] = F[150, ::-1]
    return V, F


def _relative_error(a, b):
    """Largest difference where both are finite, relative to the largest value (NaN where NaN)."""
    finite = np.isfinite(a) & np.isfinite(b)
    assert (finite == (np.isfinite(a) & np.isfinite(b))).all()
    np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
    return np.abs(a[finite] - b[finite]).max() / np.abs(b[finite]).max()


@pytest.mark.parametrize("s", SCALES)
def test_scaled_mesh_gives_scaled_curvature_and_the_same_flags(s):
    V, F = _messy_torus()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", meshcurv.MeshOrientationWarning)
        ref = meshcurv.compute_curvatures(V, F)
        big = meshcurv.compute_curvatures(V * s, F)
    np.testing.assert_array_equal(big.flags, ref.flags)
    assert (ref.flags != 0).sum() >= 15 and (ref.flags == 0).sum() > 80
    for name, power in [("gaussian", 2), ("mean", 1), ("k1", 1), ("k2", 1), ("mixed_area", -2)]:
        err = _relative_error(getattr(big, name) * s**power, getattr(ref, name))
        assert err <= 1e-9, (name, err)
    assert _relative_error(big.angle_sum, ref.angle_sum) <= 1e-12
    clean = ref.flags == 0
    np.testing.assert_allclose(np.abs((big.dir1 * ref.dir1).sum(axis=1))[clean], 1.0, atol=1e-6)
    assert big.mean_edge_length == pytest.approx(s * ref.mean_edge_length, rel=1e-12)
    np.testing.assert_array_equal(big.shape_class, ref.shape_class)


@pytest.mark.parametrize("s", [1e-6, 1e6])
def test_report_and_orientation_do_not_depend_on_scale(s):
    V, F = _messy_torus()
    r1, r2 = meshcurv.inspect_mesh(V, F), meshcurv.inspect_mesh(V * s, F)
    for name in ("n_degenerate_faces", "n_zero_length_edges", "n_inconsistent_edges", "genus"):
        assert getattr(r1, name) == getattr(r2, name), name
    np.testing.assert_array_equal(
        meshcurv.orient_faces(V, F).flipped, meshcurv.orient_faces(V * s, F).flipped
    )
