"""Combinatorial defects of a triangle mesh: unusable faces, bow-tie vertices, flipped faces.

These kernels only look at the face indices (the last one also at positions) and are built into
:class:`meshcurv.mesh.adjacency.MeshAdjacency`, so they are computed once per connectivity.

Unusable faces
--------------
A face that names a vertex twice (``[a, a, b]``) has no area and no well-defined edges, and a
face with the same three vertices as an earlier face (in either winding) is a duplicate. Both are
*ignored*: they are left out of the vertex -> face lists, so no stage sees them, no edge counts
them (a stray ``[a, a, b]`` would otherwise turn edge ``ab`` into a boundary or non-manifold edge
and change ``K`` at ``a`` and ``b``), and the values are those of the mesh without them.

Fans (bow-tie vertices)
-----------------------
The faces around a vertex ``v`` form *fans*: two faces are in the same fan when they share an
edge ``(v, w)``. A manifold vertex has one fan (closed inside, open on the boundary); a vertex with
two or more is a bow-tie (non-manifold vertex), e.g. two cones touching at their tips.

Orientation
-----------
An interior edge ``(v, w)`` (exactly two faces) is *consistently oriented* when one face
traverses it ``v -> w`` and the other ``w -> v``; when both traverse it the same way one of the two
faces is flipped relative to the other. Edges with three or more faces have no such test.
"""

from __future__ import annotations

import numpy as np

from .._jit import kernel, parallel_kernel, prange
from ..config import TINY_EDGE_LENGTH_SQ
from . import flags as _flags


@kernel
def _sort_pairs(key, face, start, size):
    """Sort ``(key, face)`` pairs of ``[start, start + size)`` in place, by key, then by face.

    Insertion sort for the usual few faces of a bucket; beyond 32 it becomes a Shell sort
    (gaps ..., 40, 13, 4, 1) so that a vertex with thousands of faces (the centre of a fan)
    does not cost quadratic time. Faces are distinct, so the order is total: equal keys end up
    in increasing face order, as a stable sort of faces listed in increasing order would leave
    them.
    """
    gap = 1
    while size > 32 and gap < size // 3:
        gap = 3 * gap + 1
    while gap > 0:
        for t in range(start + gap, start + size):
            k = key[t]
            f = face[t]
            u = t
            while u >= start + gap and (
                key[u - gap] > k or (key[u - gap] == k and face[u - gap] > f)
            ):
                key[u] = key[u - gap]
                face[u] = face[u - gap]
                u -= gap
            key[u] = k
            face[u] = f
        gap //= 3


@kernel
def face_status_kernel(F, n_vertices):
    """Faces with a repeated vertex index, and faces that duplicate an earlier face.

    Faces are bucketed by their smallest vertex (a counting sort), and each bucket is sorted by
    the key ``middle * n + largest``, then by face (``_sort_pairs``), so equal vertex sets
    are adjacent, earliest first.

    Parameters
    ----------
    F : (m, 3) int64
    n_vertices : int

    Returns
    -------
    repeated : (m,) bool
        The face names some vertex twice (or three times).
    duplicate_of : (m,) int64
        For a face whose vertex set equals that of an earlier face, the earliest such face;
        -1 otherwise (and for the earliest face itself).
    """
    m = F.shape[0]
    repeated = np.zeros(m, np.bool_)
    duplicate_of = np.full(m, -1, np.int64)
    start = np.zeros(n_vertices + 1, np.int64)
    for f in range(m):
        a, b, c = F[f, 0], F[f, 1], F[f, 2]
        if a == b or b == c or a == c:
            repeated[f] = True
        else:
            start[min(a, b, c) + 1] += 1
    for v in range(n_vertices):
        start[v + 1] += start[v]
    bucket = np.empty(start[n_vertices], np.int64)
    key = np.empty(start[n_vertices], np.int64)
    cursor = start[:-1].copy()
    for f in range(m):
        if repeated[f]:
            continue
        a, b, c = F[f, 0], F[f, 1], F[f, 2]
        lo = min(a, b, c)
        hi = max(a, b, c)
        slot = cursor[lo]
        bucket[slot] = f
        key[slot] = (a + b + c - lo - hi) * n_vertices + hi
        cursor[lo] = slot + 1
    for v in range(n_vertices):
        s0 = start[v]
        s1 = start[v + 1]
        if s1 - s0 < 2:
            continue
        _sort_pairs(key, bucket, s0, s1 - s0)
        first = s0
        for t in range(s0 + 1, s1):
            if key[t] == key[first]:
                duplicate_of[bucket[t]] = bucket[first]
            else:
                first = t
    return repeated, duplicate_of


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
def find_root(parent, p):
    """Root of ``p`` in a union-find forest, compressing the path."""
    root = p
    while parent[root] != root:
        root = parent[root]
    while parent[p] != root:
        nxt = parent[p]
        parent[p] = root
        p = nxt
    return root


@parallel_kernel
def fans_and_orientation_kernel(
    F, vf_indptr, vf_indices, vf_corner, vv_indptr, vv_indices, vv_face_count
):
    """Number of fans at every vertex and the edges whose two faces agree in direction.

    For vertex ``v`` at corner ``c`` of face ``f``, the face leaves ``v`` towards
    ``j = F[f, c + 1]`` and arrives from ``k = F[f, c + 2]``. Per one-ring slot ``w`` the kernel
    counts departures ``v -> w`` and arrivals ``w -> v``; an edge with two faces is inconsistent
    when either count is 2. The fans of ``v`` are the connected components of its *link*, the
    graph on its neighbours with one edge ``j - k`` per face: a union-find over the ring slots
    joins ``j`` and ``k`` for every face, and the fans are the remaining roots. All scratch space
    is the slice of ``v`` in global arrays, so iteration ``v`` writes only its own entries.

    Parameters
    ----------
    F : (m, 3) int64
    vf_indptr, vf_indices, vf_corner : CSR vertex -> usable faces.
    vv_indptr, vv_indices, vv_face_count : CSR vertex -> sorted one-ring, faces per edge.

    Returns
    -------
    fan_count : (n,) int64
        0 for an isolated vertex, 1 for a manifold vertex, 2+ for a bow-tie.
    on_inconsistent_edge : (n,) bool
    inconsistent_edges_above : (n,) int64
        Inconsistent edges ``(v, w)`` with ``w > v`` (their sum counts each edge once).
    """
    n = vf_indptr.shape[0] - 1
    nnz = vv_indices.shape[0]
    fan_count = np.zeros(n, np.int64)
    on_inconsistent = np.zeros(n, np.bool_)
    above = np.zeros(n, np.int64)
    parent = np.empty(nnz, np.int64)
    departures = np.zeros(nnz, np.int32)
    arrivals = np.zeros(nnz, np.int32)
    for v in prange(n):
        r0 = vv_indptr[v]
        r1 = vv_indptr[v + 1]
        for s in range(r0, r1):
            parent[s] = s
        components = r1 - r0
        for p in range(vf_indptr[v], vf_indptr[v + 1]):
            f = vf_indices[p]
            c = vf_corner[p]
            j = F[f, (c + 1) % 3]
            k = F[f, (c + 2) % 3]
            if j == v or k == v or j == k:
                continue  # a repeated index: only in an adjacency built with every face
            sj = find_in_row(vv_indptr, vv_indices, v, j)
            sk = find_in_row(vv_indptr, vv_indices, v, k)
            departures[sj] += 1
            arrivals[sk] += 1
            rj = find_root(parent, sj)
            rk = find_root(parent, sk)
            if rj != rk:
                parent[max(rj, rk)] = min(rj, rk)
                components -= 1
        fan_count[v] = components
        for s in range(r0, r1):
            if vv_face_count[s] == 2 and (departures[s] >= 2 or arrivals[s] >= 2):
                on_inconsistent[v] = True
                if vv_indices[s] > v:
                    above[v] += 1
    return fan_count, on_inconsistent, above


@parallel_kernel
def touches_degenerate_face(degenerate, vf_indptr, vf_indices):
    """Flag each vertex that has at least one degenerate incident face."""
    n = vf_indptr.shape[0] - 1
    out = np.zeros(n, np.bool_)
    for v in prange(n):
        for p in range(vf_indptr[v], vf_indptr[v + 1]):
            if degenerate[vf_indices[p]]:
                out[v] = True
    return out


@parallel_kernel
def coincident_neighbour_kernel(V, vv_indptr, vv_indices):
    """Flag each vertex that has a one-ring neighbour at the same position.

    The same to float64 precision: closer than ``config.TINY_EDGE_LENGTH`` (1e-140), below which
    squared lengths underflow; exactly equal positions are the usual case.
    """
    n = vv_indptr.shape[0] - 1
    out = np.zeros(n, np.bool_)
    for v in prange(n):
        for p in range(vv_indptr[v], vv_indptr[v + 1]):
            w = vv_indices[p]
            dx, dy, dz = V[w, 0] - V[v, 0], V[w, 1] - V[v, 1], V[w, 2] - V[v, 2]
            if dx * dx + dy * dy + dz * dz < TINY_EDGE_LENGTH_SQ:
                out[v] = True
    return out


def vertex_flags(adj, V: np.ndarray, degenerate: np.ndarray) -> np.ndarray:
    """The flags that follow from connectivity and exact coincidences (no curvature needed).

    ``ISOLATED``, ``BOUNDARY``, ``NON_MANIFOLD`` (edges with 3+ faces and bow-tie vertices),
    ``DEGENERATE_FACE_NEARBY`` (zero-area faces and ignored repeated-index faces),
    ``DUPLICATE_FACE``, ``ZERO_LENGTH_EDGE`` and ``INCONSISTENT_ORIENTATION``.

    Parameters
    ----------
    adj : MeshAdjacency
    V : (n, 3) float64
    degenerate : (m,) bool
        Zero-area faces (``geometry.face_geometry_kernel``).

    Returns
    -------
    (n,) uint16
    """
    out = np.zeros(adj.n_vertices, dtype=_flags.FLAG_DTYPE)
    out[adj.is_isolated] |= _flags.ISOLATED
    out[adj.is_boundary] |= _flags.BOUNDARY
    out[adj.on_nonmanifold_edge | adj.is_bowtie] |= _flags.NON_MANIFOLD
    if degenerate.any():
        near = touches_degenerate_face(degenerate, adj.vf_indptr, adj.vf_indices)
        out[near] |= _flags.DEGENERATE_FACE_NEARBY
    if adj.face_repeated.any():
        out[adj.faces[adj.face_repeated].ravel()] |= _flags.DEGENERATE_FACE_NEARBY
    duplicate = adj.duplicate_of >= 0
    if duplicate.any():
        out[adj.faces[duplicate].ravel()] |= _flags.DUPLICATE_FACE
    out[coincident_neighbour_kernel(V, adj.vv_indptr, adj.vv_indices)] |= _flags.ZERO_LENGTH_EDGE
    if adj.n_inconsistent_edges:
        out[adj.on_inconsistent_edge] |= _flags.INCONSISTENT_ORIENTATION
    return out
