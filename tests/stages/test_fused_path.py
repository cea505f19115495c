"""The fused path (one pass per vertex) gives the staged path's numbers, bit for bit, everywhere.

``MeshPipeline(fused=True)`` (what ``compute_curvatures`` uses) and ``fused=False`` (one kernel
per stage over stored face geometry, what the stage functions use) call the same per-corner
functions in the same order, so every value must be identical, on clean and messy meshes, for
every normal weighting; the tolerance stated for the project is 1e-12 relative, this checks 0.
Also: the one-ring pass finds the same fans and orientation defects as the separate topology
kernel, and reordering a mesh changes values only by rounding.
"""

from __future__ import annotations

import numpy as np
import pytest
from messy_cases import (
    grid,
    mobius,
    split_vertex,
    t_junction_sliver,
    two_spheres_glued_at_a_vertex,
)

import meshcurv
from meshcurv.mesh.adjacency import build_adjacency
from meshcurv.mesh.topology import fans_and_orientation_kernel
from meshcurv.reference import meshes
from meshcurv.stages.pipeline import MeshPipeline


def _cases() -> dict:
    sphere = meshes.icosphere(2)
    V, F = sphere.vertices, sphere.faces
    n = V.shape[0]
    cases = {
        "icosphere": (V, F),
        "jittered torus": (
            meshes.torus(24, 12, diagonal="alternate", jitter=0.3, seed=1).vertices,
            meshes.torus(24, 12, diagonal="alternate", jitter=0.3, seed=1).faces,
        ),
        "grid (boundary)": grid(),
        "curved grid": grid(6, 0.5, z=lambda x, y: 0.3 * x * x - 0.2 * y * y),
        "mobius (non-orientable)": mobius(),
        "t-junction sliver": t_junction_sliver(V, F, *F[3, :2]),
        "split vertex (zero-length edge)": split_vertex(V, F, 5),
    }
    _, _, V_glued, F_glued, _ = two_spheres_glued_at_a_vertex(V, F)
    cases["bow-tie"] = (V_glued, F_glued)
    flipped = F.copy()
    flipped[::7] = flipped[::7, ::-1]
    cases["flipped faces"] = (V, flipped)
    cases["duplicate and repeated-index faces"] = (
        V,
        np.vstack([F, F[:4], F[5:7, ::-1], [[0, 0, 1], [2, 3, 3]]]),
    )
    coincident = V.copy()
    coincident[1] = coincident[0]
    cases["coincident vertices"] = (coincident, F)
    cases["isolated vertices"] = (np.vstack([V, [[5.0, 5, 5], [6, 6, 6]]]), F)
    fin = np.vstack([V, V[F[0, :2]].mean(axis=0) + [0.0, 0.0, 0.5]])
    cases["non-manifold fin"] = (fin, np.vstack([F, [[F[0, 0], F[0, 1], n]]]))
    cases["all degenerate"] = (np.zeros((4, 3)), np.array([[0, 1, 2], [1, 2, 3]]))
    collinear = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 1, 0]])
    cases["collinear face"] = (collinear, np.array([[0, 1, 2], [0, 2, 3]]))
    cases["tiny"] = (V * 1e-120, F)
    cases["huge"] = (V * 1e55, F)
    rng = np.random.default_rng(3)
    noisy = V + 0.05 * rng.standard_normal(V.shape)
    cases["noisy, shuffled faces"] = (noisy, F[rng.permutation(F.shape[0])])
    return cases


CASES = _cases()
WEIGHTINGS = [("angle", "max"), ("area", "area"), ("uniform", "angle"), ("max", "uniform")]


def _assert_identical(a, b, what):
    a = np.asarray(a)
    b = np.asarray(b)
    assert a.shape == b.shape and a.dtype == b.dtype, what
    assert np.array_equal(a, b, equal_nan=True), (what, np.flatnonzero(a != b)[:5])


@pytest.mark.filterwarnings("ignore::meshcurv.MeshOrientationWarning")
@pytest.mark.parametrize("name", list(CASES))
def test_fused_path_equals_staged_path(name):
    V, F = CASES[name]
    for weighting, fit_weighting in WEIGHTINGS:
        fused = MeshPipeline(V, F, None, weighting, fit_weighting, fused=True)
        staged = MeshPipeline(V, F, None, weighting, fit_weighting, fused=False)
        for attr in ("normals", "fit_normals", "mixed_area", "angle_sum"):
            _assert_identical(getattr(fused, attr), getattr(staged, attr), (name, attr))
        for attr in ("gaussian", "mean"):
            for a, b in zip(getattr(fused, attr), getattr(staged, attr), strict=True):
                _assert_identical(a, b, (name, attr))
        _assert_identical(fused.flags(), staged.flags(), (name, "flags"))
        assert fused.mean_edge_length == staged.mean_edge_length
        for a, b in zip(fused.principal(), staged.principal(), strict=True):
            _assert_identical(a, b, (name, "principal"))


@pytest.mark.filterwarnings("ignore::meshcurv.MeshOrientationWarning")
@pytest.mark.parametrize("name", list(CASES))
def test_compute_curvatures_equals_the_stage_functions(name):
    V, F = CASES[name]
    c = meshcurv.compute_curvatures(V, F)
    _assert_identical(c.mixed_area, meshcurv.mixed_area(V, F), "mixed_area")
    _assert_identical(c.angle_sum, meshcurv.angle_sum(V, F), "angle_sum")
    _assert_identical(c.gaussian, meshcurv.gaussian_curvature(V, F), "K")
    _assert_identical(c.mean, meshcurv.mean_curvature(V, F), "H")
    _assert_identical(c.normals, meshcurv.vertex_normals(V, F), "normals")
    k1, k2, dir1, dir2 = meshcurv.principal_curvatures(V, F)
    _assert_identical(c.k1, k1, "k1")
    _assert_identical(c.dir2, dir2, "dir2")


@pytest.mark.parametrize("name", list(CASES))
def test_one_ring_pass_finds_what_the_topology_kernel_finds(name):
    V, F = CASES[name]
    for ignore in (True, False):
        adj = build_adjacency(F, V.shape[0], ignore_unusable=ignore)
        fans, inconsistent, above = fans_and_orientation_kernel(
            adj.faces, adj.vf_indptr, adj.vf_indices, adj.vf_corner, adj.vv_indptr,
            adj.vv_indices, adj.vv_face_count,
        )  # fmt: skip
        _assert_identical(adj.fan_count, fans, (name, "fans"))
        _assert_identical(adj.on_inconsistent_edge, inconsistent, (name, "orientation"))
        assert adj.n_inconsistent_edges == int(above.sum())
        count = adj.vv_face_count
        rows = np.repeat(np.arange(adj.n_vertices), np.diff(adj.vv_indptr))
        boundary = np.bincount(rows[count == 1], minlength=adj.n_vertices) > 0
        nonmanifold = np.bincount(rows[count >= 3], minlength=adj.n_vertices) > 0
        _assert_identical(adj.is_boundary, boundary, (name, "boundary"))
        _assert_identical(adj.on_nonmanifold_edge, nonmanifold, (name, "non-manifold"))


def test_fused_pass_needs_no_face_geometry():
    sphere = meshes.icosphere(2)
    mesh = MeshPipeline(sphere.vertices, sphere.faces)
    mesh.mean  # noqa: B018
    mesh.flags()
    assert "geometry" not in vars(mesh) and "laplacian" not in vars(mesh)


@pytest.mark.parametrize("estimator", ["jet", "quadric", "lsq"])
@pytest.mark.parametrize("rings", [None, 2])
def test_point_fit_estimators_need_no_face_geometry(estimator, rings):
    from meshcurv.estimators import principal_with_estimator

    sphere = meshes.icosphere(2)
    mesh = MeshPipeline(sphere.vertices, sphere.faces)
    principal_with_estimator(mesh, estimator, rings=rings)
    assert "geometry" not in vars(mesh)


@pytest.mark.filterwarnings("ignore::meshcurv.MeshOrientationWarning")
@pytest.mark.parametrize(
    "name", ["jittered torus", "bow-tie", "duplicate and repeated-index faces"]
)
def test_reorder_changes_values_only_by_rounding(name):
    V, F = CASES[name]
    rng = np.random.default_rng(0)
    shuffle = rng.permutation(V.shape[0])
    V_shuffled = V[shuffle]
    F_shuffled = np.argsort(shuffle)[F][rng.permutation(F.shape[0])]
    r = meshcurv.reorder(V_shuffled, F_shuffled)
    assert np.array_equal(r.vertices_out, V_shuffled[r.vertex_order])
    assert sorted(r.vertex_order.tolist()) == list(range(V.shape[0]))
    assert np.array_equal(r.restore_faces(r.faces_out), np.argsort(r.vertex_order)[F_shuffled])
    first = r.faces_out.min(axis=1)
    assert np.all(np.diff(first) >= 0)  # faces sorted by their first vertex
    c = meshcurv.compute_curvatures(r.vertices_out, r.faces_out)
    ref = meshcurv.compute_curvatures(V_shuffled, F_shuffled)
    np.testing.assert_array_equal(r.restore(c.flags), ref.flags)
    finite = np.isfinite(ref.mean)
    np.testing.assert_allclose(r.restore(c.mean)[finite], ref.mean[finite], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(r.restore(c.mixed_area), ref.mixed_area, rtol=1e-12)


def test_morton_order_follows_space():
    from meshcurv.mesh.reorder import morton_codes

    points = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 1], [0.5, 0.5, 0.5]])
    codes = morton_codes(points)
    assert codes[0] == 0 and codes[3] == codes.max()
    assert codes[1] < codes[2]  # x is the lowest bit
    assert morton_codes(np.zeros((3, 3))).tolist() == [0, 0, 0]


@pytest.mark.filterwarnings("ignore::meshcurv.MeshOrientationWarning")
@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("fit_weighting", ["max", "area"])
def test_a_pass_without_the_fit_normals_gives_the_same_stages(name, fit_weighting):
    V, F = CASES[name]
    full = MeshPipeline(V, F, normal_weighting="angle", fit_normal_weighting=fit_weighting)
    lean = MeshPipeline(
        V, F, normal_weighting="angle", fit_normal_weighting=fit_weighting, fit_in_pass=False
    )
    for stage in ("normals", "mixed_area", "angle_sum"):
        _assert_identical(getattr(lean, stage), getattr(full, stage), (name, stage))
    _assert_identical(lean.gaussian[1], full.gaussian[1], (name, "K"))
    _assert_identical(lean.mean[1], full.mean[1], (name, "H"))
    _assert_identical(lean.flags(), full.flags(), (name, "flags"))
    assert lean.mean_edge_length == full.mean_edge_length
    # asked for anyway, the fit normals come from their own kernel, to the last bit
    _assert_identical(lean.fit_normals, full.fit_normals, (name, "fit_normals"))
