"""The default estimator (polynomial jets): pinned defaults, analytic bounds, planar patches and
creases, convergence of every estimator, support rings.

Reference figures of libigl 2.6 ``principal_curvature(V, F, 2)`` (a quadric over the 2-ring) were
measured on the same meshes when the bounds were set; the default must not be worse.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import meshcurv
from meshcurv import principal_curvatures
from meshcurv.config import CREASE_ANGLE_DEGREES, JET_HIGH_DEGREE_MAX_RINGS, JET_MIN_NEIGHBOURS
from meshcurv.estimators import (
    DEFAULT_ESTIMATOR,
    DEFAULT_RINGS,
    ESTIMATORS,
    jet_degree,
    support_rings,
)
from meshcurv.reference.meshes import ellipsoid, height_field, icosphere, torus


def rel_errors(mesh, k1, k2, unsigned=False):
    """RMS errors of k1 and k2 over the interior, divided by the RMS curvature."""
    a1, a2 = mesh.k1, mesh.k2
    if unsigned:
        big = np.abs(a1) >= np.abs(a2)
        a1, a2 = (
            np.where(big, np.abs(mesh.k1), np.abs(mesh.k2)),
            np.where(big, np.abs(mesh.k2), np.abs(mesh.k1)),
        )
    inside = mesh.interior
    scale = np.sqrt(np.mean(a1[inside] ** 2 + a2[inside] ** 2) / 2)
    e1 = np.sqrt(np.mean((k1 - a1)[inside] ** 2)) / scale
    e2 = np.sqrt(np.mean((k2 - a2)[inside] ** 2)) / scale
    return e1, e2


# --- pinned defaults --------------------------------------------------------------------------


def test_defaults_are_pinned():
    assert DEFAULT_ESTIMATOR == "jet"
    assert DEFAULT_RINGS["jet"] == 3
    assert JET_HIGH_DEGREE_MAX_RINGS == 3
    assert CREASE_ANGLE_DEGREES == 60.0
    assert JET_MIN_NEIGHBOURS == (0, 0, 5, 12, 20)
    assert [jet_degree(k, None) for k in (1, 2, 3, 4, 5)] == [4, 4, 4, 2, 2]
    assert jet_degree(None, 3.0, 1.0) == 4 and jet_degree(None, 3.01, 1.0) == 2


def test_explicit_arguments_equal_the_default_run():
    mesh = torus(24, 12, jitter=0.3, seed=3)
    default = meshcurv.compute_curvatures(mesh.vertices, mesh.faces)
    explicit = meshcurv.compute_curvatures(
        mesh.vertices, mesh.faces, estimator="jet", rings=3, radius=None, smooth_iterations=0
    )
    for name in ("k1", "k2", "dir1", "dir2", "flags"):
        np.testing.assert_array_equal(getattr(default, name), getattr(explicit, name))
    k1, k2, d1, d2 = principal_curvatures(mesh.vertices, mesh.faces)
    np.testing.assert_array_equal(k1, default.k1)
    np.testing.assert_array_equal(d2, default.dir2)


def test_the_cpp_configuration_is_one_argument_away():
    mesh = torus(24, 12, jitter=0.3, seed=3)
    c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, estimator="lsq")
    k1, k2, _, _ = meshcurv.principal_curvatures(mesh.vertices, mesh.faces, estimator="lsq")
    np.testing.assert_array_equal(c.k1, k1)
    np.testing.assert_array_equal(c.k2, k2)


# --- accuracy of the default, held to libigl's figures ----------------------------------------

# (mesh, bound on (e_k1, e_k2), libigl principal_curvature(V, F, 2) measured on the same mesh)
DEFAULT_BOUNDS = {
    "jittered torus": (lambda: torus(96, 48, jitter=0.3, seed=1), 0.004, (0.0212, 0.0095)),
    "alternating torus": (lambda: torus(96, 48, diagonal="alternate"), 0.0045, (0.0205, 0.0066)),
    "regular torus": (lambda: torus(96, 48), 0.0025, (0.0163, 0.0021)),
    "icosphere": (lambda: icosphere(4), 0.0004, (0.0055, 0.0046)),
    "ellipsoid": (lambda: ellipsoid(4), 0.0055, (0.0148, 0.0034)),
    "jittered saddle": (lambda: height_field("saddle", 41, jitter=0.3), 0.0003, (0.0099, 0.0101)),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(DEFAULT_BOUNDS))
def test_default_accuracy_bounds(name):
    make, bound, libigl = DEFAULT_BOUNDS[name]
    mesh = make()
    c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces)
    assert np.all(np.isfinite(c.k1[mesh.interior]))
    e1, e2 = rel_errors(mesh, c.k1, c.k2)
    assert max(e1, e2) <= bound
    # at least as accurate as libigl's 2-ring quadric in the RMS of both
    assert np.hypot(e1, e2) <= np.hypot(*libigl)


@pytest.mark.slow
def test_directions_of_the_default_on_a_jittered_torus():
    mesh = torus(96, 48, jitter=0.3, seed=1)
    c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces)
    cos = np.abs(np.sum(c.dir1 * mesh.dir1, axis=1))
    assert np.degrees(np.arccos(np.clip(np.median(cos), 0, 1))) < 0.5
    # right-handed frame (dir1, dir2, n)
    triple = np.einsum("ij,ij->i", np.cross(c.dir1, c.dir2), c.normals)
    np.testing.assert_allclose(triple, 1.0, atol=1e-12)


# --- planar patches, creases ------------------------------------------------------------------


def irregular_box(n=8, jitter=0.3, seed=0, rotation_seed=1):
    """Surface of the cube [-1, 1]^3, each face an irregular triangulation, randomly rotated.

    Each face is an ``n x n`` grid whose interior points are moved in the face plane by up to
    ``jitter`` cells and whose cells are split along a random diagonal; points on the cube's
    edges are shared by the faces. Returns ``(V, F, on_edge)``: ``on_edge`` marks the vertices
    on the cube's edges (the creases).
    """
    rng = np.random.default_rng(seed)
    sides = [  # origin, u, v with u x v outward
        ((-1, -1, 1), (2, 0, 0), (0, 2, 0)),
        ((-1, -1, -1), (0, 2, 0), (2, 0, 0)),
        ((1, -1, -1), (0, 2, 0), (0, 0, 2)),
        ((-1, -1, -1), (0, 0, 2), (0, 2, 0)),
        ((-1, 1, -1), (0, 0, 2), (2, 0, 0)),
        ((-1, -1, -1), (2, 0, 0), (0, 0, 2)),
    ]
    points, faces = [], []
    s, t = np.meshgrid(np.arange(n + 1) / n, np.arange(n + 1) / n, indexing="ij")
    s, t = s.ravel(), t.ravel()
    inner = (s > 0) & (s < 1) & (t > 0) & (t < 1)
    for o, u, v in sides:
        ss = s + inner * rng.uniform(-jitter, jitter, s.shape) / n
        tt = t + inner * rng.uniform(-jitter, jitter, t.shape) / n
        base = len(points) * (n + 1) ** 2
        points.append(np.asarray(o) + ss[:, None] * np.asarray(u) + tt[:, None] * np.asarray(v))
        for i in range(n):
            for j in range(n):
                a, b = base + i * (n + 1) + j, base + (i + 1) * (n + 1) + j
                c, d = b + 1, a + 1
                if rng.random() < 0.5:
                    faces += [(a, b, c), (a, c, d)]
                else:
                    faces += [(a, b, d), (b, c, d)]
    P = np.concatenate(points)
    key = np.round(P * 1e9).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    V = P[first]
    F = inverse.ravel()[np.asarray(faces)]
    on_edge = np.sum(np.isclose(np.abs(V), 1.0), axis=1) >= 2
    R = Rotation.random(random_state=rotation_seed).as_matrix()
    return V @ R.T, F, on_edge


def test_planar_patches_give_zero_on_an_irregular_box():
    V, F, on_edge = irregular_box()
    c = meshcurv.compute_curvatures(V, F)
    h = c.mean_edge_length
    flat = ~on_edge
    assert flat.sum() > 200
    assert np.max(np.abs(c.k1[flat])) * h < 1e-10
    assert np.max(np.abs(c.k2[flat])) * h < 1e-10
    # the C++ module's fit invents curvature beside the creases (why it is not the default)
    lsq = meshcurv.compute_curvatures(V, F, estimator="lsq")
    assert np.max(np.abs(lsq.k1[flat])) * h > 1e-3


def folded_sheet(bend_degrees, n=15):
    """A grid over [-1, 1]^2 folded along x = 0 so the two halves' normals differ by the bend."""
    half = np.radians(bend_degrees) / 2
    mesh = height_field("saddle", n, diagonal="alternate")
    V = mesh.vertices.copy()
    V[:, 2] = np.abs(V[:, 0]) * np.tan(half)
    return V, mesh.faces, mesh.interior


@pytest.mark.parametrize("bend", [CREASE_ANGLE_DEGREES + 10, CREASE_ANGLE_DEGREES - 10])
def test_crease_threshold_from_both_sides(bend):
    V, F, interior = folded_sheet(bend)
    c = meshcurv.compute_curvatures(V, F)
    h = c.mean_edge_length
    x = V[:, 0]
    step = 2.0 / 14
    next_to_crease = interior & np.isclose(np.abs(x), step)  # one ring from the fold line
    k = np.maximum(np.abs(c.k1), np.abs(c.k2))[next_to_crease]
    if bend > CREASE_ANGLE_DEGREES:  # the patch stops at the crease: exactly flat
        assert np.max(k) * h < 1e-10
    else:  # a gentle fold is part of the surface the patch samples
        assert np.min(k) * h > 1e-3
    # vertices on the fold measure the fold: large |k|, grows like 1 / h
    on_fold = interior & np.isclose(x, 0.0)
    assert np.min(np.abs(c.k1[on_fold]) + np.abs(c.k2[on_fold])) * h > 0.05


def test_crease_influence_stays_inside_the_stated_support():
    V, F, interior = folded_sheet(90.0)
    c = meshcurv.compute_curvatures(V, F, estimator="jet", rings=2)
    x = V[:, 0]
    step = 2.0 / 14
    far = interior & (np.abs(x) > 2.5 * step)  # more than two rings from the fold
    h = c.mean_edge_length
    assert np.max(np.abs(c.k1[far])) * h < 1e-10


def test_boundary_vertices_get_finite_one_sided_estimates():
    mesh = height_field("bowl", 21)
    c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces)
    edge = ~mesh.interior
    assert np.all(np.isfinite(c.k1[edge]))
    assert np.all(c.flags[edge] & meshcurv.mesh.flags.BOUNDARY)
    # one-sided fits of a quadratic surface by a polynomial of degree >= 2 stay close
    assert np.max(np.abs(c.k1[edge] - mesh.k1[edge])) < 0.05


# --- convergence of every estimator with its defaults -----------------------------------------

FAMILIES = {
    "regular": lambda k: torus(24 * k, 12 * k),
    "alternating": lambda k: torus(24 * k, 12 * k, diagonal="alternate"),
    "jittered": lambda k: torus(24 * k, 12 * k, jitter=0.3, seed=1),
    "icosphere": lambda k: icosphere({2: 3, 4: 4}[k]),
}


@pytest.mark.slow
@pytest.mark.parametrize("family", sorted(FAMILIES))
@pytest.mark.parametrize("estimator", ESTIMATORS)
def test_convergence_under_refinement(estimator, family):
    errors = []
    for k in (2, 4):  # 4x the vertices
        mesh = FAMILIES[family](k)
        k1, k2, _, _ = principal_curvatures(mesh.vertices, mesh.faces, estimator=estimator)
        errors.append(np.hypot(*rel_errors(mesh, k1, k2, estimator == "normal_covariance")))
    assert errors[1] <= errors[0] + 1e-12
    if estimator == "edge_tensor_literal":
        # it does not estimate curvature: it converges to (k1 - k2) / 2 and -(k1 - k2) / 2
        # (tests/test_edge_tensors.py), so its error against the curvature stays
        assert errors[1] > 0.5 * errors[0]


@pytest.mark.slow
def test_the_jet_converges_faster_than_the_quadric_on_jittered_meshes():
    rates = {}
    for estimator in ("jet", "quadric"):
        e = []
        for k in (2, 4):
            mesh = FAMILIES["jittered"](k)
            k1, k2, _, _ = principal_curvatures(mesh.vertices, mesh.faces, estimator=estimator)
            e.append(np.hypot(*rel_errors(mesh, k1, k2)))
        rates[estimator] = e[0] / e[1]
    assert rates["jet"] > 6.0 > rates["quadric"]


# --- support ----------------------------------------------------------------------------------


def test_support_rings_table():
    assert support_rings() == 4
    assert support_rings("jet", rings=5) == 6
    assert support_rings("lsq") == 2
    assert support_rings("quadric") == 3
    assert support_rings("normal_cycle", n_vertices=1000) == 2
    assert support_rings("edge_tensor", n_vertices=100_000) is None  # a ball from 2604 on
    assert support_rings("edge_tensor_literal", n_vertices=100_000) == 4
    assert support_rings("normal_covariance") is None  # a ball
    with pytest.raises(ValueError, match="n_vertices"):
        support_rings("normal_cycle")
    assert support_rings("normal_covariance", rings=3) == 3
    assert support_rings("edge_tensor", smooth_iterations=2, n_vertices=1000) == 4
    assert support_rings("normal_cycle", radius=0.5) is None
    with pytest.raises(ValueError, match="estimator"):
        support_rings("nope")


@pytest.mark.parametrize(
    ("estimator", "options"),
    [("jet", {}), ("lsq", {}), ("quadric", {}), ("normal_cycle", {}), ("edge_tensor", {})],
)
def test_moving_a_vertex_outside_the_support_changes_nothing(estimator, options):
    mesh = torus(24, 12, jitter=0.3, seed=5)
    V = mesh.vertices.copy()
    adj = meshcurv.build_adjacency(mesh.faces, mesh.n_vertices)
    k = support_rings(estimator, **options, n_vertices=mesh.n_vertices)
    # ring distance from vertex 0
    dist = np.full(mesh.n_vertices, -1)
    dist[0] = 0
    frontier = [0]
    for d in range(1, k + 2):
        nxt = []
        for u in frontier:
            for w in adj.vv_indices[adj.vv_indptr[u] : adj.vv_indptr[u + 1]]:
                if dist[w] < 0:
                    dist[w] = d
                    nxt.append(w)
        frontier = nxt
    before = principal_curvatures(V, mesh.faces, estimator=estimator, **options)[0][0]
    moved = V.copy()
    moved[dist == k + 1] *= 1.01  # just outside the support
    after = principal_curvatures(moved, mesh.faces, estimator=estimator, **options)[0][0]
    assert after == before
    inside = V.copy()
    # on its edge (point fits read ring k only through the crease test of the normals there)
    inside[dist == (k - 1 if estimator in ("jet", "quadric") else k)] *= 1.01
    assert principal_curvatures(inside, mesh.faces, estimator=estimator, **options)[0][0] != before


# --- invariances of the default (hypothesis) --------------------------------------------------


def test_jet_degree_pins_the_default_choice_and_is_checked():
    t = torus(24, 12)
    h = meshcurv.compute_curvatures(t.vertices, t.faces, principal=False).mean_edge_length
    for kwargs, degree in (({}, 4), ({"rings": 5}, 2), ({"radius": 2.5 * h}, 4)):
        default = meshcurv.compute_curvatures(t.vertices, t.faces, **kwargs)
        pinned = meshcurv.compute_curvatures(t.vertices, t.faces, jet_degree=degree, **kwargs)
        np.testing.assert_array_equal(default.k1, pinned.k1)
    for bad in (1, 5, 2.0, True):
        with pytest.raises(ValueError, match="jet_degree must be"):
            meshcurv.compute_curvatures(t.vertices, t.faces, jet_degree=bad)


def _jet_inputs(V, F, rings, radius):
    m = meshcurv.MeshPipeline(V, F)
    return m.V, m.normals, m.adj.vv_indptr, m.adj.vv_indices


@pytest.mark.parametrize(
    "name, rings, radius, order",
    [
        ("jittered torus", 3, 0.0, 4),
        ("jittered torus", 2, 0.0, 3),
        ("jittered torus", 5, 0.0, 2),
        ("ellipsoid ball", 10**6, 0.35, 4),
        ("open grid with a split vertex", 3, 0.0, 4),
        ("bent plate with a crease", 3, 0.0, 4),
    ],
)
def test_the_parallel_kernel_equals_the_per_vertex_teaching_function(name, rings, radius, order):
    """``height_fit_tensor_kernel`` (scratch per block) = ``jet_at`` (one vertex) everywhere."""
    import math

    from messy_cases import grid, split_vertex

    from meshcurv.estimators.jet import height_fit_tensor_kernel, jet_at

    if name == "jittered torus":
        t = torus(16, 8, jitter=0.3, seed=5)
        V, F = t.vertices, t.faces
    elif name == "ellipsoid ball":
        e = ellipsoid(2, axes=(1.0, 0.7, 0.5))
        V, F = e.vertices, e.faces
    elif name == "open grid with a split vertex":
        V, F = split_vertex(*grid(7, z=lambda x, y: 0.05 * x * y), 24)
    else:
        V, F = grid(9, z=lambda x, y: np.where(x > 4, 1.2 * (x - 4), 0.0))
    V, normals, indptr, indices = _jet_inputs(V, F, rings, radius)
    min_cos = math.cos(math.radians(CREASE_ANGLE_DEGREES))
    fast = height_fit_tensor_kernel(V, normals, indptr, indices, rings, radius, min_cos, order, 3)[
        0
    ]
    slow = np.array(
        [
            jet_at(v, V, normals, indptr, indices, rings, radius, min_cos, order)
            for v in range(len(V))
        ]
    )
    assert np.array_equal(np.isnan(fast), np.isnan(slow))
    ok = ~np.isnan(fast)
    assert ok.any()
    scale = np.abs(fast[ok]).max()
    np.testing.assert_allclose(fast[ok], slow[ok], rtol=1e-12, atol=1e-12 * scale)
