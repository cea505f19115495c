"""Adjacency: which faces meet at each vertex, which vertices are its neighbours, which edges exist.

This is the port of the C++ module's ``build_adjacency``, rebuilt as compressed sparse row (CSR)
arrays so that every later stage is a plain loop. Everything is built in O(V + F) time with a
counting sort; each (short) neighbour list is sorted on its own.

CSR in one sentence: the items that belong to vertex ``v`` are ``indices[indptr[v]:indptr[v + 1]]``.

Faces that repeat a vertex index or duplicate an earlier face are *ignored* (see
:mod:`meshcurv.mesh.topology`): they are left out of every list here, so no later stage sees them.
Face ids stay those of the input, and ``face_edges`` has -1 rows for ignored faces.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numba
import numpy as np

from .._jit import (
    empty_bools,
    empty_int8s,
    empty_int32s,
    empty_ints,
    kernel,
    parallel_kernel,
    prange,
)  # fmt: skip
from .._validate import check_faces
from .topology import face_status_kernel, fans_and_orientation_kernel, find_in_row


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
    vf_indptr = empty_ints(n_vertices + 1)
    vf_indptr[:] = 0
    for f in range(m):
        for c in range(3):
            vf_indptr[F[f, c] + 1] += 1
    for v in range(n_vertices):
        vf_indptr[v + 1] += vf_indptr[v]
    vf_indices = empty_ints(3 * m)
    vf_corner = empty_int8s(3 * m)
    # vf_indptr[v] serves as the write cursor of vertex v: each write advances it, so afterwards
    # it points at the end of v's list, the start of v + 1's; one shift restores the pointers.
    for f in range(m):
        for c in range(3):
            v = F[f, c]
            slot = vf_indptr[v]
            vf_indices[slot] = f
            vf_corner[slot] = c
            vf_indptr[v] = slot + 1
    for v in range(n_vertices, 0, -1):
        vf_indptr[v] = vf_indptr[v - 1]
    vf_indptr[0] = 0
    return vf_indptr, vf_indices, vf_corner


@kernel
def corners_after(c):
    """The corners after corner ``c`` in winding order: ``(c + 1) % 3, (c + 2) % 3``.

    A three-way branch instead of two integer divisions (the kernels look this up for every
    incident face of every vertex).
    """
    if c == 0:
        return 1, 2
    if c == 1:
        return 2, 0
    return 0, 1


@kernel
def other_vertices(F, f, c):
    """The vertices after corner ``c`` of face ``f`` in winding order.

    Same as ``F[f, (c + 1) % 3], F[f, (c + 2) % 3]``, without the two integer divisions.
    """
    if c == 0:
        return F[f, 1], F[f, 2]
    if c == 1:
        return F[f, 2], F[f, 0]
    return F[f, 0], F[f, 1]


@kernel
def _sort_short(a, start, size):
    """Sort ``a[start:start + size]`` in place: insertion sort, as rings are short.

    Beyond 32 entries it becomes a Shell sort (gaps ..., 40, 13, 4, 1), so that a vertex with
    thousands of faces (the centre of a fan) does not cost quadratic time.
    """
    gap = 1
    while size > 32 and gap < size // 3:
        gap = 3 * gap + 1
    while gap > 0:
        for s in range(start + gap, start + size):
            x = a[s]
            t = s
            while t >= start + gap and a[t - gap] > x:
                a[t] = a[t - gap]
                t -= gap
            a[t] = x
        gap //= 3


#: Sort keys of the one-ring gather: ``4 w + kind``, so that the entries of neighbour ``w`` sort
#: together, and ``kind`` says how the face passes ``v``: it leaves ``v`` towards ``w`` ...
_DEPARTURE = 0
#: ... it arrives at ``v`` from ``w``, or it names a vertex twice (not used to judge orientation).
_ARRIVAL = 1
_UNJUDGED = 2


@kernel
def _sorted_ring(F, vf_indptr, vf_indices, vf_corner, v, ring, count, start):
    """Sorted unique neighbours of ``v`` into ``ring[start:start + size]``, with edge checks.

    The two other vertices ``j, k`` of every incident face (the face leaves ``v`` towards ``j``
    and arrives from ``k``) are collected from ``ring[start]`` on (room for two per face is
    needed) as keys ``4 w + kind``, sorted, and the entries of each neighbour merged:
    ``count[start + s]`` says how many faces hold the edge ``(v, ring[start + s])``. A face that
    names ``v`` twice is counted once, and never makes ``v`` its own neighbour. While merging,
    an edge with exactly two faces is *inconsistent* when both leave ``v`` towards ``w`` or both
    arrive from it (see :mod:`meshcurv.mesh.topology`).

    Returns
    -------
    (size, on_boundary, on_nonmanifold, on_inconsistent, inconsistent_above)
        ``inconsistent_above`` counts the inconsistent edges ``(v, w)`` with ``w > v``.
    """
    size = 0
    for p in range(vf_indptr[v], vf_indptr[v + 1]):
        f = vf_indices[p]
        if p > vf_indptr[v] and vf_indices[p - 1] == f:
            continue  # a face that names v twice is counted once
        j, k = other_vertices(F, f, vf_corner[p])
        judged = j != v and k != v and j != k
        if j != v:
            ring[start + size] = 4 * j + (_DEPARTURE if judged else _UNJUDGED)
            size += 1
        if k != v and k != j:
            ring[start + size] = 4 * k + (_ARRIVAL if judged else _UNJUDGED)
            size += 1
    _sort_short(ring, start, size)
    unique = 0
    departures = 0
    arrivals = 0
    on_boundary = False
    on_nonmanifold = False
    on_inconsistent = False
    above = 0
    for s in range(size + 1):
        key = ring[start + s] if s < size else -4
        w = key >> 2
        if s < size and unique > 0 and ring[start + unique - 1] == w:
            count[start + unique - 1] += 1
        else:
            if unique > 0:  # the previous neighbour is complete: check its edge
                faces_on_edge = count[start + unique - 1]
                if faces_on_edge == 1:
                    on_boundary = True
                elif faces_on_edge >= 3:
                    on_nonmanifold = True
                elif departures >= 2 or arrivals >= 2:
                    on_inconsistent = True
                    if ring[start + unique - 1] > v:
                        above += 1
            if s == size:
                break
            ring[start + unique] = w
            count[start + unique] = 1
            unique += 1
            departures = 0
            arrivals = 0
        kind = key & 3
        if kind == _DEPARTURE:
            departures += 1
        elif kind == _ARRIVAL:
            arrivals += 1
    return unique, on_boundary, on_nonmanifold, on_inconsistent, above


@kernel
def _find_in_slot(ring, start, size, w):
    """Position of ``w`` in the sorted ``ring[start:start + size]``, where it is present.

    A linear scan for the usual short ring (no mispredicted halvings), a binary search beyond.
    """
    if size <= 16:
        s = start
        while ring[s] != w:
            s += 1
        return s
    lo = start
    hi = start + size
    while lo < hi:
        mid = (lo + hi) // 2
        if ring[mid] < w:
            lo = mid + 1
        else:
            hi = mid
    return lo


@kernel
def _fan_count(F, vf_indptr, vf_indices, vf_corner, v, ring, start, size, parent):
    """Number of fans of faces around ``v`` (see :mod:`meshcurv.mesh.topology`), on its sorted ring.

    The fans are the connected components of the *link* of ``v``, the graph on its neighbours
    with one edge ``j - k`` per face: a union-find over the ring slots (``parent[:size]`` is its
    scratch space, ``parent[s]`` for slot ``start + s``) joins ``j`` and ``k`` for every face;
    the fans are the remaining roots.
    """
    for s in range(size):
        parent[s] = s
    components = size
    for p in range(vf_indptr[v], vf_indptr[v + 1]):
        j, k = other_vertices(F, vf_indices[p], vf_corner[p])
        if j == v or k == v or j == k:
            continue  # a repeated index: only in an adjacency built with every face
        rj = _find_in_slot(ring, start, size, j) - start
        while parent[rj] != rj:
            rj = parent[rj]
        rk = _find_in_slot(ring, start, size, k) - start
        while parent[rk] != rk:
            rk = parent[rk]
        if rj != rk:
            if rj < rk:
                parent[rk] = rj
            else:
                parent[rj] = rk
            components -= 1
    return components


@parallel_kernel
def one_ring_csr(F, vf_indptr, vf_indices, vf_corner, n_blocks):
    """Vertex -> sorted unique one-ring neighbours, and every check that needs only the ring.

    Each vertex's ring is gathered, sorted and merged in its own slot of scratch arrays with
    room for two neighbours per incident face (``_sorted_ring``, which also finds boundary,
    non-manifold and inconsistently oriented edges while merging), its fans are counted on the
    sorted slot (``_fan_count``), and the rings are packed into CSR. ``n_blocks`` blocks
    of vertices are processed in parallel by the fan count, each with its own scratch.

    Returns
    -------
    vv_indptr : (n + 1,) int64
    vv_indices : (nnz,) int64
        Neighbours of each vertex in increasing order.
    vv_face_count : (nnz,) int32
        For entry ``(v, w)``: how many faces contain both ``v`` and ``w``; 1 on a boundary edge,
        2 on an interior edge, 3 or more on a non-manifold edge.
    on_boundary, on_nonmanifold : (n,) bool
        The vertex is on an edge with one face / with three or more faces.
    fan_count : (n,) int64
        Fans of faces around the vertex: 0 isolated, 1 manifold, 2+ a bow-tie.
    on_inconsistent_edge : (n,) bool
        The vertex is on an edge whose two faces traverse it in the same direction.
    inconsistent_edges_above : (n,) int64
        Such edges ``(v, w)`` with ``w > v`` (their sum counts each edge once).
    """
    n = vf_indptr.shape[0] - 1
    ring = empty_ints(2 * vf_indices.shape[0])
    ring_count = empty_int32s(2 * vf_indices.shape[0])
    degree = empty_ints(n)
    on_boundary = empty_bools(n)
    on_nonmanifold = empty_bools(n)
    on_inconsistent = empty_bools(n)
    above = empty_ints(n)
    fan_count = empty_ints(n)
    for v in prange(n):
        start = 2 * vf_indptr[v]
        size, boundary, nonmanifold, inconsistent, n_above = _sorted_ring(
            F, vf_indptr, vf_indices, vf_corner, v, ring, ring_count, start
        )
        degree[v] = size
        on_boundary[v] = boundary
        on_nonmanifold[v] = nonmanifold
        on_inconsistent[v] = inconsistent
        above[v] = n_above
    # the fans in a loop of their own: in the loop above, the larger body compiled to code
    # twice as slow as the two loops together (measured at 1M vertices). Each block of vertices
    # has its own union-find scratch, as long as the largest ring.
    width = 1
    for v in range(n):
        width = max(width, degree[v])
    block = (n + n_blocks - 1) // n_blocks
    for b in prange(n_blocks):
        parent = np.empty(width, np.int64)
        for v in range(b * block, min(n, (b + 1) * block)):
            start = 2 * vf_indptr[v]
            fan_count[v] = _fan_count(
                F, vf_indptr, vf_indices, vf_corner, v, ring, start, degree[v], parent
            )
    vv_indptr = empty_ints(n + 1)
    vv_indptr[0] = 0
    for v in range(n):
        vv_indptr[v + 1] = vv_indptr[v] + degree[v]
    vv_indices = empty_ints(vv_indptr[n])
    vv_face_count = empty_int32s(vv_indptr[n])
    for v in prange(n):
        start = 2 * vf_indptr[v]
        for s in range(degree[v]):
            vv_indices[vv_indptr[v] + s] = ring[start + s]
            vv_face_count[vv_indptr[v] + s] = ring_count[start + s]
    return (
        vv_indptr, vv_indices, vv_face_count, on_boundary, on_nonmanifold, fan_count,
        on_inconsistent, above,
    )  # fmt: skip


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

    Build it once with :func:`.build_adjacency` and pass it to
    :func:`meshcurv.compute_curvatures` for every new set of positions (animation frames,
    deformations, optimisation steps) to skip the rebuild. The edge tables (``edges``,
    ``edge_face_count``, ``vv_edge``, ``face_edges``, ``edge_faces``; see :func:`edge_tables`)
    are computed on first access.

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
    #: ``(fan_count, on_inconsistent_edge, inconsistent_edges_above)`` when the builder found
    #: them in its one-ring pass (:func:`one_ring_csr`); None: computed on first use.
    ring_topology: tuple | None = None

    @property
    def face_ignored(self) -> np.ndarray:
        """``(m,)`` bool: faces left out of the connectivity (repeated index or duplicate)."""
        return self.face_repeated | (self.duplicate_of >= 0)

    @cached_property
    def _fans_orientation(self):
        if self.ring_topology is not None:
            return self.ring_topology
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
        (:mod:`meshcurv.mesh.topology`). False lists every face, as the C++ reference does
        (:mod:`meshcurv.reference.btm` needs that); ``face_repeated`` and ``duplicate_of`` then mark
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
    if isinstance(n_vertices, (bool, np.bool_)) or not isinstance(n_vertices, (int, np.integer)):
        raise TypeError(
            f"n_vertices must be an integer (the number of vertex rows, len(vertices)); got "
            f"{n_vertices!r}"
        )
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

    See :func:`.build_adjacency` for ``ignore_unusable``.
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
    blocks = max(1, numba.get_num_threads())
    ring = one_ring_csr(F, vf_indptr, vf_indices, vf_corner, blocks)
    (vv_indptr, vv_indices, vv_face_count, is_boundary, on_nonmanifold, fan_count,
     on_inconsistent, above) = ring  # fmt: skip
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
        ring_topology=(fan_count, on_inconsistent, above),
    )
