import naive  # tests/ is on sys.path
import numpy as np
import pytest

import meshcurv
from meshcurv.mesh.adjacency import build_adjacency
from meshcurv.reference import meshes


def test_small_fan_by_hand():
    # two triangles sharing edge 0-2, plus an isolated vertex 4
    adj = build_adjacency([[0, 1, 2], [0, 2, 3]], 5)
    rows = [adj.vv_indices[adj.vv_indptr[v] : adj.vv_indptr[v + 1]].tolist() for v in range(5)]
    assert rows == [[1, 2, 3], [0, 2], [0, 1, 3], [0, 2], []]
    faces_of = [adj.vf_indices[adj.vf_indptr[v] : adj.vf_indptr[v + 1]].tolist() for v in range(5)]
    assert faces_of == [[0, 1], [0], [0, 1], [1], []]
    assert adj.is_boundary.tolist() == [True, True, True, True, False]
    assert adj.is_isolated.tolist() == [False, False, False, False, True]
    assert adj.edges.tolist() == [[0, 1], [0, 2], [0, 3], [1, 2], [2, 3]]
    assert adj.edge_face_count.tolist() == [1, 2, 1, 1, 1]
    assert adj.edge_faces[1].tolist() == [0, 1]
    # face_edges[f, c] is the edge opposite corner c
    assert adj.face_edges.tolist() == [[3, 1, 0], [4, 2, 1]]


def test_corner_table_names_the_vertex():
    m = meshes.torus(12, 8)
    adj = build_adjacency(m.faces, m.n_vertices)
    v = np.repeat(np.arange(m.n_vertices), np.diff(adj.vf_indptr))
    assert np.array_equal(m.faces[adj.vf_indices, adj.vf_corner], v)


@pytest.mark.parametrize(
    "mesh", [meshes.torus(10, 6, jitter=0.2), meshes.height_field("saddle", 7)]
)
def test_one_ring_matches_naive(mesh):
    adj = build_adjacency(mesh.faces, mesh.n_vertices)
    rings = naive.one_rings(mesh.faces, mesh.n_vertices)
    for v in range(mesh.n_vertices):
        assert adj.vv_indices[adj.vv_indptr[v] : adj.vv_indptr[v + 1]].tolist() == rings[v]
    assert np.array_equal(adj.is_boundary, naive.boundary_vertices(mesh.faces, mesh.n_vertices))


def test_closed_mesh_edges_have_two_faces_and_euler_characteristic():
    m = meshes.icosphere(2)
    adj = build_adjacency(m.faces, m.n_vertices)
    assert (adj.edge_face_count == 2).all()
    assert m.n_vertices - adj.n_edges + adj.n_faces == 2
    assert not adj.is_boundary.any()


def test_nonmanifold_edge_is_counted():
    # three triangles on edge 0-1 (a "book" with three pages)
    adj = build_adjacency([[0, 1, 2], [1, 0, 3], [0, 1, 4]], 5)
    assert adj.edge_face_count[0] == 3
    assert adj.on_nonmanifold_edge.tolist() == [True, True, False, False, False]


def test_repeated_index_face_is_ignored():
    # a face naming vertex 0 twice is ignored (meshcurv.mesh.topology): edge 0-1 keeps one face,
    # so a stray [a, a, b] cannot turn a clean edge into a non-manifold or boundary edge
    adj = build_adjacency([[0, 0, 1], [0, 1, 2]], 3)
    e01 = adj.vv_face_count[adj.vv_indptr[0]]  # neighbour 1 of vertex 0
    assert e01 == 1
    assert adj.face_repeated.tolist() == [True, False]
    assert adj.vf_indices.tolist() == [1, 1, 1]
    assert adj.face_edges[0].tolist() == [-1, -1, -1]


def test_reuse_across_positions_matches_rebuild():
    m = meshes.torus(16, 8)
    adj = meshcurv.build_adjacency(m.faces, m.n_vertices)
    moved = m.vertices * np.array([1.0, 1.3, 0.7])
    a = meshcurv.compute_curvatures(moved, m.faces, adjacency=adj)
    b = meshcurv.compute_curvatures(moved, m.faces)
    np.testing.assert_array_equal(a.gaussian, b.gaussian)
    np.testing.assert_array_equal(a.k1, b.k1)
    c = meshcurv.compute_curvatures(moved, None, adjacency=adj)
    np.testing.assert_array_equal(c.mean, b.mean)


def test_adjacency_mismatch_is_rejected():
    m = meshes.torus(8, 6)
    adj = meshcurv.build_adjacency(m.faces, m.n_vertices)
    with pytest.raises(ValueError, match="adjacency was built for"):
        meshcurv.compute_curvatures(m.vertices[:-1], m.faces[:10], adjacency=adj)
    with pytest.raises(ValueError, match="faces differ"):
        meshcurv.compute_curvatures(m.vertices, m.faces[::-1], adjacency=adj)
    with pytest.raises(TypeError, match="MeshAdjacency"):
        meshcurv.compute_curvatures(m.vertices, m.faces, adjacency={"vv": 1})
    with pytest.raises(ValueError, match="n_vertices must be positive"):
        meshcurv.build_adjacency(m.faces, 0)


def _fin_mesh():
    """Two triangles sharing edge 0-1, a third on the same edge (a fin), and an open fan."""
    V = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0], [0.5, 0, 1], [3, 0, 0.0]])
    F = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    return V, F


def test_degree_is_the_one_ring_size():
    V, F = _fin_mesh()
    adj = build_adjacency(F, V.shape[0])
    np.testing.assert_array_equal(adj.degree, [4, 4, 2, 2, 2, 0])  # vertex 5 is isolated
    s = meshes.icosphere(1)
    adj = build_adjacency(s.faces, s.vertices.shape[0])
    assert set(adj.degree.tolist()) == {5, 6}  # the 12 icosahedron corners have 5


def test_edge_flags_kernel_agrees_with_the_adjacency():
    import dataclasses

    from meshcurv.mesh.adjacency import vertex_edge_flags

    V, F = _fin_mesh()
    adj = build_adjacency(F, V.shape[0])
    on_boundary, on_nonmanifold = vertex_edge_flags(adj.vv_indptr, adj.vv_face_count)
    np.testing.assert_array_equal(on_boundary, adj.is_boundary)
    np.testing.assert_array_equal(on_nonmanifold, adj.on_nonmanifold_edge)
    np.testing.assert_array_equal(on_nonmanifold, [True, True, False, False, False, False])
    # the fans and orientation, recomputed when the one-ring pass did not provide them
    fresh = dataclasses.replace(adj, ring_topology=None)
    np.testing.assert_array_equal(fresh.fan_count, adj.fan_count)
    np.testing.assert_array_equal(fresh.on_inconsistent_edge, adj.on_inconsistent_edge)
    assert fresh.n_inconsistent_edges == adj.n_inconsistent_edges


def test_morton_codes_interleave_x_y_z():
    """Bit i of x, y, z goes to bits 3i, 3i + 1, 3i + 2: the corners of the unit cube get the
    codes 0..7 in binary zyx order, and every point of a grid its own code."""
    from meshcurv.mesh.reorder import MORTON_BITS, morton_codes

    top = 2**MORTON_BITS - 1
    corners = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], float)
    box = (np.zeros(3), np.full(3, float(top)))
    assert morton_codes(corners, *box).tolist() == list(range(8))
    g = np.arange(8.0)
    grid = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    codes = morton_codes(grid, *box)
    assert np.unique(codes).size == grid.shape[0]
    assert int(morton_codes(np.array([[float(top)] * 3]), *box)[0]) == 2 ** (3 * MORTON_BITS) - 1
