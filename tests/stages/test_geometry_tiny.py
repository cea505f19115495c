"""Features below float64's reach: faces smaller than geometry.TINY_EDGE_LENGTH are degenerate
and flagged, so "flags 0 means finite values from the plain formulas" holds at every scale
that validation accepts; meshes without a length scale; argument checks of estimator options
and build_adjacency."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import meshcurv
from meshcurv.config import TINY_EDGE_LENGTH
from meshcurv.mesh import flags as fl
from meshcurv.reference import meshes

TET_V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
TET_F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
SPHERE = meshes.icosphere(1)
QUANTITIES = ("gaussian", "mean", "k1", "k2", "mixed_area", "angle_sum")


def _finite_where_flags_are_zero(c):
    zero = c.flags == 0
    for name in QUANTITIES:
        assert np.isfinite(getattr(c, name)[zero]).all(), name
    assert np.isfinite(c.normals[zero]).all() and np.isfinite(c.dir1[zero]).all()
    return zero


def test_tiny_tetrahedron_beside_a_unit_vertex_is_flagged_not_infinite():
    # the reported case: K was inf and H 30% off at vertices with flags 0
    V = np.vstack([TET_V * 1e-154, [[1.0, 1.0, 1.0]]])
    c = meshcurv.compute_curvatures(V, TET_F)
    assert (c.flags[:4] & fl.ZERO_AREA).all() and (c.flags[:4] & fl.ZERO_LENGTH_EDGE).all()
    assert not fl.usable(c.flags).any()
    _finite_where_flags_are_zero(c)
    # the angles of the tiny faces are those of coincident corners: Gauss-Bonnet still holds
    assert np.nansum(c.angle_defect[:4]) == pytest.approx(4 * np.pi)
    r = meshcurv.inspect_mesh(V, TET_F)
    assert r.n_degenerate_faces == 4 and r.n_zero_length_edges == 6


@pytest.mark.parametrize(("factor", "tiny"), [(1.01, False), (0.99, True)])
def test_tiny_edge_threshold_from_both_sides(factor, tiny):
    V, F = SPHERE.vertices, SPHERE.faces
    e = np.linalg.norm(V[F] - V[np.roll(F, 1, axis=1)], axis=2)
    longest = e.max(axis=1)
    # every edge just above, or every face's longest edge just below, the threshold
    s = factor * TINY_EDGE_LENGTH / (e.min() if not tiny else longest.max())
    # the one-ring fit: on this 42-vertex sphere the jet's 3-ring patches are near the limit of
    # its degree-4 system, whose degree choice moves with rounding under a non-power-of-2 scale
    c = meshcurv.compute_curvatures(np.vstack([V * s, [[1.0, 1, 1]]]), F, estimator="lsq")
    inner = c.flags[:-1]
    if tiny:
        assert (inner & fl.ZERO_AREA).all()
    else:
        assert (inner == 0).all()
        ref = meshcurv.compute_curvatures(V, F, estimator="lsq")
        np.testing.assert_allclose(c.gaussian[:-1] * s * s, ref.gaussian, rtol=1e-9)
        np.testing.assert_allclose(c.mean[:-1] * s, ref.mean, rtol=1e-9)
        np.testing.assert_allclose(c.k1[:-1] * s, ref.k1, rtol=1e-7)


@settings(max_examples=40, deadline=None)
@given(
    exponent=st.floats(min_value=-320.0, max_value=-100.0),
    seed=st.integers(0, 2**16),
    attach=st.booleans(),
)
def test_flags_zero_means_finite_and_right_at_tiny_scales(exponent, seed, attach):
    """A jittered small sphere at scale 10**exponent near the origin beside a unit-size vertex
    (isolated, or joined to the sphere by one face): wherever flags are 0 the values are finite
    and equal to the unit-size values rescaled."""
    rng = np.random.default_rng(seed)
    V = SPHERE.vertices * (1.0 + 0.05 * rng.standard_normal((SPHERE.n_vertices, 1)))
    s = 10.0**exponent
    F = SPHERE.faces
    far = V.shape[0]
    Fx = np.vstack([F, [[F[0, 0], F[0, 1], far]]]) if attach else F
    c = meshcurv.compute_curvatures(np.vstack([V * s, [[1.0, 1, 1]]]), Fx)
    zero = _finite_where_flags_are_zero(c)
    if not zero[:far].any():
        return
    ref = meshcurv.compute_curvatures(np.vstack([V, [[1.0, 1, 1]]]), Fx)
    if not attach:
        # only vertices at unchanged topology are comparable: the isolated vertex's mesh
        zero = zero[:far]
        np.testing.assert_allclose(c.gaussian[:far][zero] * s * s, ref.gaussian[:far][zero], 1e-8)
        np.testing.assert_allclose(c.mean[:far][zero] * s, ref.mean[:far][zero], rtol=1e-8)


@pytest.mark.parametrize(
    "V",
    [np.zeros((4, 3)), 1e17 + TET_V],  # all vertices equal; coordinates that round to one point
    ids=["all equal", "collapse at 1e17"],
)
def test_mesh_without_a_length_scale_has_shape_classes(V):
    c = meshcurv.compute_curvatures(V, TET_F)
    assert c.mean_edge_length == 0.0 and c.flat_curvature == 0.0
    assert (c.shape_class == meshcurv.stages.shape.UNKNOWN).all()
    assert set(c.as_dict()) >= {"shape_class", "curvedness", "gaussian"}
    assert not fl.usable(c.flags).any()


def test_flat_curvature_rule():
    c = meshcurv.compute_curvatures(SPHERE.vertices, SPHERE.faces, flat_tolerance=0.5)
    assert c.flat_curvature == 0.5 / c.mean_edge_length
    z = np.zeros(2)
    for length in (0.0, -1.0, float("nan"), float("inf")):
        k = np.array([0.0, 1e-100])
        d = meshcurv.Curvatures(*(z,) * 9, k1=k, k2=k, mean_edge_length=length)
        assert d.flat_curvature == 0.0
        assert d.shape_class.tolist() == [
            meshcurv.stages.shape.PLANAR,
            meshcurv.stages.shape.ELLIPTIC,
        ]


def test_rings_too_large_is_a_clear_error():
    V, F = SPHERE.vertices, SPHERE.faces
    with pytest.raises(ValueError, match="rings must be at most 2147483647; got 10000"):
        meshcurv.compute_curvatures(V, F, rings=10**30)
    with pytest.raises(ValueError, match="rings must be at most"):
        meshcurv.compute_curvatures(V, F, rings=2**31)


@pytest.mark.parametrize("n", [6.7, 12.0, True, "12", None])
def test_build_adjacency_refuses_non_integer_vertex_counts(n):
    with pytest.raises(TypeError, match="n_vertices must be an integer"):
        meshcurv.build_adjacency(SPHERE.faces, n)


def test_build_adjacency_accepts_numpy_integers():
    adj = meshcurv.build_adjacency(SPHERE.faces, np.int32(SPHERE.n_vertices))
    assert adj.n_vertices == SPHERE.n_vertices
