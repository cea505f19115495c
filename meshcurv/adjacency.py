"""Adjacency: which faces meet at each vertex, which vertices are its neighbours, which edges exist.

This is the port of the C++ module's ``build_adjacency``, rebuilt as compressed sparse row (CSR)
arrays so that every later stage is a plain loop. Everything is built in O(V + F) time with a
counting sort; the neighbour lists are kept sorted with an insertion sort of each (short) list.

CSR in one sentence: the items that belong to vertex ``v`` are ``indices[indptr[v]:indptr[v + 1]]``.

Faces that repeat a vertex index or duplicate an earlier face are *ignored* (see
:mod:`meshcurv.topology`): they are left out of every list here, so no later stage sees them.
Face ids stay those of the input, and ``face_edges`` has -1 rows for ignored faces.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ._jit import kernel, parallel_kernel, prange
from ._validate import check_faces
from .topology import face_status_kernel, fans_and_orientation_kernel


@kernel
def vertex_face_csr(F, n_vertices):
    """Vertex -> incident faces, by a counting sort of the ``3 m`` face corners.

    Parameters
    ----------
    F : (m, 3) int64
        Triangles.
    n_vertices : int
        Number of vertices ``n``.

    Returns
    -------
    vf_indptr : (n + 1,) int64
    vf_indices : (3 m,) int64
        Face ids; the faces of vertex ``v`` are listed in increasing face order.
    vf_corner : (3 m,) int8
        For each entry, which corner (0, 1, 2) of the face the vertex is, so that the face's
        other two vertices are ``F[f, (c + 1) % 3]`` and ``F[f, (c + 2) % 3]`` (in winding order).
    """
    m = F.shape[0]
    vf_indptr = np.zeros(n_vertices + 1, np.int64)
    for f in range(m):
        for c in range(3):
            vf_indptr[F[f, c] + 1] += 1
    for v in range(n_vertices):
        vf_indptr[v + 1] += vf_indptr[v]
    cursor = vf_indptr[:-1].copy()  # next free slot of each vertex
    vf_indices = np.empty(3 * m, np.int64)
    vf_corner = np.empty(3 * m, np.int8)
    for f in range(m):
        for c in range(3):
            v = F[f, c]
            slot = cursor[v]
            vf_indices[slot] = f
            vf_corner[slot] = c
            cursor[v] = slot + 1
    return vf_indptr, vf_indices, vf_corner


@kernel
def _insert_neighbour(ring, ring_count, start, size, w):
    """Insert ``w`` into the sorted list ``ring[start:start + size]`` or count it once more.

    ``ring_count`` holds, for each listed neighbour, how many faces contain the edge. Returns the
    new size of the list.
    """
    slot = start + size
    while slot > start and ring[slot - 1] > w:
        slot -= 1
    if slot > start and ring[slot - 1] == w:
        ring_count[slot - 1] += 1
        return size
    for s in range(start + size, slot, -1):  # shift the larger neighbours up by one
        ring[s] = ring[s - 1]
        ring_count[s] = ring_count[s - 1]
    ring[slot] = w
    ring_count[slot] = 1
    return size + 1


@parallel_kernel
def _one_ring_scratch(F, vf_indptr, vf_indices, vf_corner):
    """Sorted unique neighbours of every vertex, each in a slot of twice its face count."""
    n = vf_indptr.shape[0] - 1
    ring = np.empty(2 * vf_indices.shape[0], np.int64)
    ring_count = np.empty(2 * vf_indices.shape[0], np.int32)
    degree = np.zeros(n, np.int64)
    for v in prange(n):
        start = 2 * vf_indptr[v]
        size = 0
        for p in range(vf_indptr[v], vf_indptr[v + 1]):
            f = vf_indices[p]
            if p > vf_indptr[v] and vf_indices[p - 1] == f:
                continue  # a face that names v twice is counted once
            c = vf_corner[p]
            j = F[f, (c + 1) % 3]
            k = F[f, (c + 2) % 3]
            if j != v:
                size = _insert_neighbour(ring, ring_count, start, size, j)
            if k != v and k != j:
                size = _insert_neighbour(ring, ring_count, start, size, k)
        degree[v] = size
    return ring, ring_count, degree


@kernel
def one_ring_csr(F, vf_indptr, vf_indices, vf_corner):
    """Vertex -> sorted unique one-ring neighbours, with the number of faces on each edge.

    Returns
    -------
    vv_indptr : (n + 1,) int64
    vv_indices : (nnz,) int64
        Neighbours of each vertex in increasing order.
    vv_face_count : (nnz,) int32
        For entry ``(v, w)``: how many faces contain both ``v`` and ``w``; 1 on a boundary edge,
        2 on an interior edge, 3 or more on a non-manifold edge.
    """
    ring, ring_count, degree = _one_ring_scratch(F, vf_indptr, vf_indices, vf_corner)
    n = degree.shape[0]
    vv_indptr = np.zeros(n + 1, np.int64)
    for v in range(n):
        vv_indptr[v + 1] = vv_indptr[v] + degree[v]
    vv_indices = np.empty(vv_indptr[n], np.int64)
    vv_face_count = np.empty(vv_indptr[n], np.int32)
    for v in range(n):
        start = 2 * vf_indptr[v]
        for s in range(degree[v]):
            vv_indices[vv_indptr[v] + s] = ring[start + s]
            vv_face_count[vv_indptr[v] + s] = ring_count[start + s]
    return vv_indptr, vv_indices, vv_face_count


@parallel_kernel
def vertex_edge_flags(vv_indptr, vv_face_count):
    """Flag each vertex on a boundary edge (1 face) and on a non-manifold edge (3+ faces)."""
    n = vv_indptr.shape[0] - 1
    on_boundary = np.zeros(n, np.bool_)
    on_nonmanifold = np.zeros(n, np.bool_)
    for v in prange(n):
        for p in range(vv_indptr[v], vv_indptr[v + 1]):
            if vv_face_count[p] == 1:
                on_boundary[v] = True
            elif vv_face_count[p] >= 3:
                on_nonmanifold[v] = True
    return on_boundary, on_nonmanifold


@kernel
def find_in_row(indptr, indices, v, w):
    """Position of ``w`` in the sorted row ``v`` of a CSR array, or -1 (binary search)."""
    lo = indptr[v]
    hi = indptr[v + 1]
    while lo < hi:
        mid = (lo + hi) // 2
        if indices[mid] < w:
            lo = mid + 1
        else:
            hi = mid
    if lo < indptr[v + 1] and indices[lo] == w:
        return lo
    return -1


@kernel
def edge_tables(F, vv_indptr, vv_indices, vv_face_count):
    """Number the undirected edges and link them to the one-ring entries and to the faces.

    Edge ``e`` joins ``edges[e, 0] < edges[e, 1]``; edges are numbered in lexicographic order.

    Returns
    -------
    edges : (E, 2) int64
    edge_face_count : (E,) int32
    vv_edge : (nnz,) int64
        Edge id of every one-ring entry ``(v, vv_indices[p])``.
    face_edges : (m, 3) int64
        ``face_edges[f, c]`` is the edge opposite corner ``c``, joining ``F[f, c + 1]`` and
        ``F[f, c + 2]``; -1 when those two indices are equal.
    edge_faces : (E, 2) int64
        The first two faces (in face order) holding each edge; -1 where there is none.
    """
    n = vv_indptr.shape[0] - 1
    n_edges = 0
    for v in range(n):
        for p in range(vv_indptr[v], vv_indptr[v + 1]):
            if vv_indices[p] > v:
                n_edges += 1
    edges = np.empty((n_edges, 2), np.int64)
    edge_face_count = np.empty(n_edges, np.int32)
    vv_edge = np.empty(vv_indices.shape[0], np.int64)
    e = 0
    for v in range(n):
        for p in range(vv_indptr[v], vv_indptr[v + 1]):
            w = vv_indices[p]
            if w > v:
                edges[e, 0] = v
                edges[e, 1] = w
                edge_face_count[e] = vv_face_count[p]
                vv_edge[p] = e
                e += 1
    for v in range(n):
        for p in range(vv_indptr[v], vv_indptr[v + 1]):
            w = vv_indices[p]
            if w < v:
                vv_edge[p] = vv_edge[find_in_row(vv_indptr, vv_indices, w, v)]
    m = F.shape[0]
    face_edges = np.full((m, 3), -1, np.int64)
    edge_faces = np.full((n_edges, 2), -1, np.int64)
    for f in range(m):
        for c in range(3):
            a = F[f, (c + 1) % 3]
            b = F[f, (c + 2) % 3]
            if a == b:
                continue
            lo, hi = min(a, b), max(a, b)
            e = vv_edge[find_in_row(vv_indptr, vv_indices, lo, hi)]
            face_edges[f, c] = e
            if edge_faces[e, 0] == -1:
                edge_faces[e, 0] = f
            elif edge_faces[e, 1] == -1 and edge_faces[e, 0] != f:
                edge_faces[e, 1] = f
    return edges, edge_face_count, vv_edge, face_edges, edge_faces


@dataclass(frozen=True, eq=False)
class MeshAdjacency:
    """The connectivity of a triangle mesh, independent of vertex positions.

    Build it once with :func:`build_adjacency` and pass it to
    :func:`meshcurv.compute_curvatures` for every new set of positions (animation frames,
    deformations, optimisation steps) to skip the rebuild.

    Attributes
    ----------
    n_vertices : int
    faces : (m, 3) int64
        The validated faces this adjacency describes.
    vf_indptr, vf_indices : CSR vertex -> incident faces (see :func:`vertex_face_csr`).
    vf_corner : (3 m,) int8
        Corner of the face at which the vertex sits.
    vv_indptr, vv_indices : CSR vertex -> sorted unique one-ring neighbours.
    vv_face_count : (nnz,) int32
        Faces on each one-ring edge (1 boundary, 2 interior, 3+ non-manifold).
    is_boundary : (n,) bool
        The vertex lies on an edge with exactly one face.
    on_nonmanifold_edge : (n,) bool
        The vertex lies on an edge with three or more faces.
    is_isolated : (n,) bool
        The vertex belongs to no usable face.
    face_repeated : (m,) bool
        The face names a vertex twice; it is ignored.
    duplicate_of : (m,) int64
        The earlier face with the same three vertices, or -1; faces with one are ignored.

    The edge tables (``edges``, ``edge_face_count``, ``vv_edge``, ``face_edges``, ``edge_faces``;
    see :func:`edge_tables`) are computed on first access.
    """

    n_vertices: int
    faces: np.ndarray
    vf_indptr: np.ndarray
    vf_indices: np.ndarray
    vf_corner: np.ndarray
    vv_indptr: np.ndarray
    vv_indices: np.ndarray
    vv_face_count: np.ndarray
    is_boundary: np.ndarray
    on_nonmanifold_edge: np.ndarray
    is_isolated: np.ndarray
    face_repeated: np.ndarray
    duplicate_of: np.ndarray

    @property
    def face_ignored(self) -> np.ndarray:
        """``(m,)`` bool: faces left out of the connectivity (repeated index or duplicate)."""
        return self.face_repeated | (self.duplicate_of >= 0)

    @cached_property
    def _fans_orientation(self):
        return fans_and_orientation_kernel(
            self.faces,
            self.vf_indptr,
            self.vf_indices,
            self.vf_corner,
            self.vv_indptr,
            self.vv_indices,
            self.vv_face_count,
        )

    @property
    def fan_count(self) -> np.ndarray:
        """``(n,)`` int64 edge-connected fans of faces around each vertex (2+: a bow-tie)."""
        return self._fans_orientation[0]

    @property
    def is_bowtie(self) -> np.ndarray:
        """``(n,)`` bool: the faces around the vertex form more than one fan."""
        return self.fan_count >= 2

    @property
    def on_inconsistent_edge(self) -> np.ndarray:
        """``(n,)`` bool: the vertex is on an edge whose two faces traverse it the same way."""
        return self._fans_orientation[1]

    @cached_property
    def n_inconsistent_edges(self) -> int:
        """Number of interior edges whose two faces traverse them in the same direction."""
        return int(self._fans_orientation[2].sum())

    @property
    def n_faces(self) -> int:
        """Number of faces ``m``."""
        return int(self.faces.shape[0])

    @property
    def degree(self) -> np.ndarray:
        """Number of one-ring neighbours of each vertex, ``(n,)`` int64."""
        return np.diff(self.vv_indptr)

    @cached_property
    def _edge_tables(self):
        ignored = self.face_ignored
        if not ignored.any():
            return edge_tables(self.faces, self.vv_indptr, self.vv_indices, self.vv_face_count)
        kept = np.flatnonzero(~ignored)
        edges, count, vv_edge, kept_face_edges, kept_edge_faces = edge_tables(
            np.ascontiguousarray(self.faces[kept]), self.vv_indptr, self.vv_indices,
            self.vv_face_count,
        )  # fmt: skip
        face_edges = np.full((self.n_faces, 3), -1, np.int64)
        face_edges[kept] = kept_face_edges
        edge_faces = np.where(kept_edge_faces >= 0, kept[np.maximum(kept_edge_faces, 0)], -1)
        return edges, count, vv_edge, face_edges, edge_faces

    @property
    def edges(self) -> np.ndarray:
        """``(E, 2)`` int64 undirected edges, ``edges[:, 0] < edges[:, 1]``, sorted."""
        return self._edge_tables[0]

    @property
    def edge_face_count(self) -> np.ndarray:
        """``(E,)`` int32 number of faces on each edge."""
        return self._edge_tables[1]

    @property
    def vv_edge(self) -> np.ndarray:
        """``(nnz,)`` int64 edge id of each one-ring entry."""
        return self._edge_tables[2]

    @property
    def face_edges(self) -> np.ndarray:
        """``(m, 3)`` int64 edge opposite each corner (-1 for a repeated index)."""
        return self._edge_tables[3]

    @property
    def edge_faces(self) -> np.ndarray:
        """``(E, 2)`` int64 first two faces of each edge (-1 where none)."""
        return self._edge_tables[4]

    @property
    def n_edges(self) -> int:
        """Number of undirected edges ``E``."""
        return int(self.edges.shape[0])


def build_adjacency(faces, n_vertices: int, *, ignore_unusable: bool = True) -> MeshAdjacency:
    """Build the CSR connectivity of a triangle mesh (the C++ ``build_adjacency``).

    Parameters
    ----------
    faces : (m, 3) array_like of int
        Triangles as vertex indices (validated; not modified).
    n_vertices : int
        Number of vertices; vertices that no face uses are *isolated*.
    ignore_unusable : bool, default True
        Leave faces that repeat a vertex index or duplicate an earlier face out of every list
        (:mod:`meshcurv.topology`). False lists every face, as the C++ reference does
        (:mod:`meshcurv.compat` needs that); ``face_repeated`` and ``duplicate_of`` then mark
        nothing.

    Returns
    -------
    MeshAdjacency

    Examples
    --------
    >>> adj = build_adjacency([[0, 1, 2], [0, 2, 3]], 4)
    >>> adj.vv_indices[adj.vv_indptr[0]:adj.vv_indptr[1]].tolist()
    [1, 2, 3]
    >>> adj.is_boundary.tolist()
    [True, True, True, True]
    """
    n_vertices = int(n_vertices)
    if n_vertices <= 0:
        raise ValueError(f"n_vertices must be positive; got {n_vertices}")
    if not isinstance(ignore_unusable, (bool, np.bool_)):
        raise TypeError(f"ignore_unusable must be True or False; got {ignore_unusable!r}")
    F = check_faces(faces, n_vertices)
    return adjacency_from_checked_faces(
        F if F is not faces else F.copy(), n_vertices, ignore_unusable=ignore_unusable
    )


def adjacency_from_checked_faces(
    F: np.ndarray, n_vertices: int, *, ignore_unusable: bool = True
) -> MeshAdjacency:
    """Build the adjacency of faces already validated as C-contiguous int64 (kept, not copied).

    See :func:`build_adjacency` for ``ignore_unusable``.
    """
    if ignore_unusable:
        repeated, duplicate_of = face_status_kernel(F, n_vertices)
    else:
        repeated = np.zeros(F.shape[0], dtype=np.bool_)
        duplicate_of = np.full(F.shape[0], -1, dtype=np.int64)
    ignored = repeated | (duplicate_of >= 0)
    if ignored.any():  # list the usable faces only, under their input ids
        kept = np.flatnonzero(~ignored)
        vf_indptr, vf_local, vf_corner = vertex_face_csr(np.ascontiguousarray(F[kept]), n_vertices)
        vf_indices = kept[vf_local]
    else:
        vf_indptr, vf_indices, vf_corner = vertex_face_csr(F, n_vertices)
    vv_indptr, vv_indices, vv_face_count = one_ring_csr(F, vf_indptr, vf_indices, vf_corner)
    is_boundary, on_nonmanifold = vertex_edge_flags(vv_indptr, vv_face_count)
    return MeshAdjacency(
        n_vertices=n_vertices,
        faces=F,
        vf_indptr=vf_indptr,
        vf_indices=vf_indices,
        vf_corner=vf_corner,
        vv_indptr=vv_indptr,
        vv_indices=vv_indices,
        vv_face_count=vv_face_count,
        is_boundary=is_boundary,
        on_nonmanifold_edge=on_nonmanifold,
        is_isolated=np.diff(vf_indptr) == 0,
        face_repeated=repeated,
        duplicate_of=duplicate_of,
    )
