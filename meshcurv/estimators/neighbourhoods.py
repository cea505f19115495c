r"""Neighbourhoods of a vertex: k-rings, Euclidean balls, and the edges and faces they hold.

Every estimator of :mod:`meshcurv.estimators` looks at a patch of the mesh around each vertex.
This module gathers those patches once for all vertices, as CSR arrays (the items of vertex
``v`` are ``indices[indptr[v]:indptr[v + 1]]``), so the estimator kernels stay plain loops.

Vertex neighbourhoods
---------------------
``rings = k``
    The closed k-ring: ``v`` itself, then every vertex reachable over at most ``k`` mesh edges,
    in breadth-first order.
``radius = r``
    ``v`` and every vertex reachable from ``v`` over mesh edges *without leaving the Euclidean
    ball* ``|p - p_v| <= r`` (a breadth-first search that does not expand vertices outside the
    ball). This is the connected piece of the surface inside the ball, so a thin part of the
    mesh that enters the ball from elsewhere is not picked up.

Both are gathered with a breadth-first search over the one-ring CSR arrays and a *stamp* array
(``stamp[w] == v + 1`` means "``w`` is already in the neighbourhood of ``v``"), which replaces a
Python set and is never cleared: the stamp changes with ``v``.

Edge neighbourhoods (for the edge-based tensors)
------------------------------------------------
An edge carries curvature along its whole length, so an edge neighbourhood lists edges with a
*weight* ``w_e = |e \cap B| / |e|`` in ``[0, 1]``:

* ``rings = k``: the edges with an endpoint in the closed ``(k - 1)``-ring, ``w_e = 1``
  (``k = 1``: the edges at ``v``);
* ``radius = r``: the edges with an endpoint in the ball neighbourhood, ``w_e`` the fraction of
  the segment inside the ball ``|p - p_v| <= r`` (exact segment-sphere clipping). An edge whose
  two endpoints are both outside the ball is not considered even if it cuts the ball; that
  happens only when ``r`` is comparable to the edge length.

Face neighbourhoods
-------------------
The faces with a corner in the closed ``(k - 1)``-ring (``k = 1``: the faces at ``v``), or with a
corner in the ball neighbourhood.
"""

from __future__ import annotations

import heapq
import math

import numpy as np

from .._jit import kernel


@kernel
def _grown(out, size, needed):
    """``out`` itself, or a copy of its first ``size`` items in an array at least twice as big."""
    if needed <= out.shape[0]:
        return out
    grown = np.empty(max(needed, 2 * out.shape[0]), out.dtype)
    grown[:size] = out[:size]
    return grown


@kernel
def ring_neighbourhood(vv_indptr, vv_indices, rings):
    """Closed k-ring of every vertex, by breadth-first search with a stamp array.

    Parameters
    ----------
    vv_indptr, vv_indices : CSR vertex -> one-ring neighbours.
    rings : int
        ``k >= 0``; ``k = 0`` gives each vertex alone.

    Returns
    -------
    nb_indptr : (n + 1,) int64
    nb_indices : (nnz,) int64
        For each vertex: itself first, then its neighbours ring by ring (breadth-first order).
    inner_end : (n,) int64
        Position in ``nb_indices`` where the closed ``(k - 1)``-ring of each vertex ends: its
        members are ``nb_indices[nb_indptr[v]:inner_end[v]]`` (just ``v`` for ``k = 1``).
    """
    n = vv_indptr.shape[0] - 1
    stamp = np.zeros(n, np.int64)
    out = np.empty(4 * vv_indices.shape[0] + n + 16, np.int64)
    nb_indptr = np.zeros(n + 1, np.int64)
    inner_end = np.zeros(n, np.int64)
    size = 0
    for v in range(n):
        out = _grown(out, size, size + 1)
        out[size] = v
        size += 1
        stamp[v] = v + 1
        ring_start = size - 1
        ring_end = size
        inner_end[v] = ring_end
        for _ in range(rings):
            inner_end[v] = ring_end
            for q in range(ring_start, ring_end):
                u = out[q]
                out = _grown(out, size, size + vv_indptr[u + 1] - vv_indptr[u])
                for p in range(vv_indptr[u], vv_indptr[u + 1]):
                    w = vv_indices[p]
                    if stamp[w] != v + 1:
                        stamp[w] = v + 1
                        out[size] = w
                        size += 1
            ring_start = ring_end
            ring_end = size
        nb_indptr[v + 1] = size
    return nb_indptr, out[:size].copy(), inner_end


@kernel
def ball_neighbourhood(V, vv_indptr, vv_indices, radius):
    """Vertices connected to each vertex inside the Euclidean ball of the given radius.

    Breadth-first search from ``v`` over mesh edges that visits only vertices with
    ``|p_w - p_v| <= radius``.

    Parameters
    ----------
    V : (n, 3) float64
    vv_indptr, vv_indices : CSR vertex -> one-ring neighbours.
    radius : float
        Ball radius (in the units of ``V``).

    Returns
    -------
    nb_indptr : (n + 1,) int64
    nb_indices : (nnz,) int64
        For each vertex: itself first, then the reached vertices in breadth-first order.
    """
    n = vv_indptr.shape[0] - 1
    r2 = radius * radius
    stamp = np.zeros(n, np.int64)
    out = np.empty(4 * vv_indices.shape[0] + n + 16, np.int64)
    nb_indptr = np.zeros(n + 1, np.int64)
    size = 0
    for v in range(n):
        start = size
        out = _grown(out, size, size + 1)
        out[size] = v
        size += 1
        stamp[v] = v + 1
        q = start
        while q < size:
            u = out[q]
            q += 1
            # room for every neighbour of u at once: growing per item would touch the array's
            # reference count in the innermost loop
            out = _grown(out, size, size + vv_indptr[u + 1] - vv_indptr[u])
            for p in range(vv_indptr[u], vv_indptr[u + 1]):
                w = vv_indices[p]
                if stamp[w] == v + 1:
                    continue
                dx = V[w, 0] - V[v, 0]
                dy = V[w, 1] - V[v, 1]
                dz = V[w, 2] - V[v, 2]
                if dx * dx + dy * dy + dz * dz > r2:
                    continue
                stamp[w] = v + 1
                out[size] = w
                size += 1
        nb_indptr[v + 1] = size
    return nb_indptr, out[:size].copy()


@kernel
def segment_fraction_in_ball(ax, ay, az, bx, by, bz, cx, cy, cz, radius):
    r"""Fraction of the segment ``a b`` inside the ball ``|p - c| <= radius``.

    With ``p(s) = a + s (b - a)``, ``s`` in ``[0, 1]``, the segment is inside where
    ``|d|^2 s^2 + 2 (d . (a - c)) s + |a - c|^2 - r^2 <= 0`` (``d = b - a``); the fraction is the
    length of the root interval clipped to ``[0, 1]``.
    """
    dx, dy, dz = bx - ax, by - ay, bz - az
    ex, ey, ez = ax - cx, ay - cy, az - cz
    qa = dx * dx + dy * dy + dz * dz
    qb = dx * ex + dy * ey + dz * ez
    qc = ex * ex + ey * ey + ez * ez - radius * radius
    if qa <= 0.0:
        return 1.0 if qc <= 0.0 else 0.0
    disc = qb * qb - qa * qc
    if disc <= 0.0:
        return 0.0
    root = math.sqrt(disc)
    s0 = (-qb - root) / qa
    s1 = (-qb + root) / qa
    lo = max(s0, 0.0)
    hi = min(s1, 1.0)
    return hi - lo if hi > lo else 0.0


@kernel
def edge_neighbourhood(
    V, vv_indptr, vv_indices, vv_edge, edges, nb_indptr, nb_indices, inner_end, radius
):
    """Edges near each vertex, with the fraction of each edge that lies in the neighbourhood.

    Parameters
    ----------
    V : (n, 3) float64
    vv_indptr, vv_indices, vv_edge : one-ring CSR and the edge id of each entry.
    edges : (E, 2) int64
    nb_indptr, nb_indices : CSR vertex neighbourhoods whose members' edges are collected.
    inner_end : (n,) int64
        Only the first ``inner_end[v] - nb_indptr[v]`` members of each neighbourhood are used
        (the ``(k - 1)``-ring prefix of a k-ring in breadth-first order); pass ``nb_indptr[1:]``
        to use all members.
    radius : float
        ``> 0``: clip every edge at the ball of this radius around ``v``; ``<= 0``: weight 1.

    Returns
    -------
    ne_indptr : (n + 1,) int64
    ne_indices : (nnz,) int64
        Edge ids.
    ne_weight : (nnz,) float64
        ``|e ∩ B| / |e|``.
    """
    n = vv_indptr.shape[0] - 1
    n_edges = edges.shape[0]
    stamp = np.zeros(n_edges, np.int64)
    out = np.empty(2 * vv_indices.shape[0] + 16, np.int64)
    weight = np.empty(out.shape[0])
    ne_indptr = np.zeros(n + 1, np.int64)
    size = 0
    for v in range(n):
        for q in range(nb_indptr[v], inner_end[v]):
            u = nb_indices[q]
            out = _grown(out, size, size + vv_indptr[u + 1] - vv_indptr[u])
            weight = _grown(weight, size, out.shape[0])
            for p in range(vv_indptr[u], vv_indptr[u + 1]):
                e = vv_edge[p]
                if stamp[e] == v + 1:
                    continue
                stamp[e] = v + 1
                frac = 1.0
                if radius > 0.0:
                    a = edges[e, 0]
                    b = edges[e, 1]
                    frac = segment_fraction_in_ball(
                        V[a, 0], V[a, 1], V[a, 2], V[b, 0], V[b, 1], V[b, 2],
                        V[v, 0], V[v, 1], V[v, 2], radius,
                    )  # fmt: skip
                    if frac <= 0.0:
                        continue
                out[size] = e
                weight[size] = frac
                size += 1
        ne_indptr[v + 1] = size
    return ne_indptr, out[:size].copy(), weight[:size].copy()


@kernel
def face_neighbourhood(vf_indptr, vf_indices, n_faces, nb_indptr, nb_indices, inner_end):
    """Faces with a corner among the first members of each vertex neighbourhood.

    Parameters
    ----------
    vf_indptr, vf_indices : CSR vertex -> faces.
    n_faces : int
    nb_indptr, nb_indices : CSR vertex neighbourhoods.
    inner_end : (n,) int64
        As in :func:`edge_neighbourhood`.

    Returns
    -------
    nf_indptr : (n + 1,) int64
    nf_indices : (nnz,) int64
        Face ids.
    """
    n = vf_indptr.shape[0] - 1
    stamp = np.zeros(n_faces, np.int64)
    out = np.empty(2 * vf_indices.shape[0] + 16, np.int64)
    nf_indptr = np.zeros(n + 1, np.int64)
    size = 0
    for v in range(n):
        for q in range(nb_indptr[v], inner_end[v]):
            u = nb_indices[q]
            out = _grown(out, size, size + vf_indptr[u + 1] - vf_indptr[u])
            for p in range(vf_indptr[u], vf_indptr[u + 1]):
                f = vf_indices[p]
                if stamp[f] == v + 1:
                    continue
                stamp[f] = v + 1
                out[size] = f
                size += 1
        nf_indptr[v + 1] = size
    return nf_indptr, out[:size].copy()


@kernel
def patch_vertices(v, V, vv_indptr, vv_indices, rings, radius, vstamp, vbuf):
    """The vertices of the patch of ``v``, breadth first, into ``vbuf``; returns their count.

    The closed ``(rings - 1)``-ring of ``v`` (``radius <= 0``), or the vertices connected to
    ``v`` inside the ball ``|p - p_v| <= radius`` (``radius > 0``, as in
    :func:`ball_neighbourhood`). ``vstamp`` (one per vertex) is marked with ``v + 1`` and never
    cleared; ``vbuf`` must hold ``n`` items. Used by :func:`gather_edge_patch` and
    :func:`gather_face_patch`.
    """
    r2 = radius * radius
    vbuf[0] = v
    vstamp[v] = v + 1
    nv = 1
    if radius > 0.0:
        q = 0
        while q < nv:
            u = vbuf[q]
            q += 1
            for p in range(vv_indptr[u], vv_indptr[u + 1]):
                w = vv_indices[p]
                if vstamp[w] == v + 1:
                    continue
                dx = V[w, 0] - V[v, 0]
                dy = V[w, 1] - V[v, 1]
                dz = V[w, 2] - V[v, 2]
                if dx * dx + dy * dy + dz * dz > r2:
                    continue
                vstamp[w] = v + 1
                vbuf[nv] = w
                nv += 1
    else:
        level_start = 0
        for _ in range(rings - 1):
            level_end = nv
            for q in range(level_start, level_end):
                u = vbuf[q]
                for p in range(vv_indptr[u], vv_indptr[u + 1]):
                    w = vv_indices[p]
                    if vstamp[w] != v + 1:
                        vstamp[w] = v + 1
                        vbuf[nv] = w
                        nv += 1
            level_start = level_end
    return nv


@kernel
def gather_edge_patch(
    v, V, vv_indptr, vv_indices, vv_edge, edges, rings, radius, vstamp, estamp, vbuf, ebuf, wbuf
):
    """The edge neighbourhood of one vertex without a table (as in :func:`edge_neighbourhood`).

    The vertices are the closed ``(rings - 1)``-ring of ``v`` (``radius <= 0``) or the ball
    neighbourhood of :func:`ball_neighbourhood` (``radius > 0``), in breadth-first order; their
    edges are listed with the weight ``|e ∩ B| / |e|`` (1 without a ball), in the same order as
    :func:`edge_neighbourhood` lists them. ``vstamp`` / ``estamp`` (one per vertex / edge) are
    marked with ``v + 1`` and never cleared; ``vbuf`` must hold ``n`` items.

    Returns
    -------
    (ebuf, wbuf, count) : the edge and weight buffers (grown if needed) and the edge count.
    """
    nv = patch_vertices(v, V, vv_indptr, vv_indices, rings, radius, vstamp, vbuf)
    count = 0
    for q in range(nv):
        u = vbuf[q]
        ebuf = _grown(ebuf, count, count + vv_indptr[u + 1] - vv_indptr[u])
        wbuf = _grown(wbuf, count, ebuf.shape[0])
        for p in range(vv_indptr[u], vv_indptr[u + 1]):
            e = vv_edge[p]
            if estamp[e] == v + 1:
                continue
            estamp[e] = v + 1
            frac = 1.0
            if radius > 0.0:
                a = edges[e, 0]
                b = edges[e, 1]
                frac = segment_fraction_in_ball(
                    V[a, 0], V[a, 1], V[a, 2], V[b, 0], V[b, 1], V[b, 2],
                    V[v, 0], V[v, 1], V[v, 2], radius,
                )  # fmt: skip
                if frac <= 0.0:
                    continue
            ebuf[count] = e
            wbuf[count] = frac
            count += 1
    return ebuf, wbuf, count


@kernel
def gather_face_patch(
    v, V, vv_indptr, vv_indices, vf_indptr, vf_indices, rings, radius, vstamp, fstamp, vbuf, fbuf
):
    """The face neighbourhood of one vertex without a table (as in :func:`face_neighbourhood`).

    The vertices are the closed ``(rings - 1)``-ring of ``v`` (``radius <= 0``) or the ball
    neighbourhood of :func:`ball_neighbourhood` (``radius > 0``), in breadth-first order; their
    faces are listed once each, in the order :func:`face_neighbourhood` lists them. ``vstamp``
    / ``fstamp`` (one per vertex / face) are marked with ``v + 1`` and never cleared; ``vbuf``
    must hold ``n`` items.

    Returns
    -------
    (fbuf, count) : the face buffer (grown if needed) and the face count.
    """
    nv = patch_vertices(v, V, vv_indptr, vv_indices, rings, radius, vstamp, vbuf)
    count = 0
    for q in range(nv):
        u = vbuf[q]
        fbuf = _grown(fbuf, count, count + vf_indptr[u + 1] - vf_indptr[u])
        for p in range(vf_indptr[u], vf_indptr[u + 1]):
            f = vf_indices[p]
            if fstamp[f] == v + 1:
                continue
            fstamp[f] = v + 1
            fbuf[count] = f
            count += 1
    return fbuf, count


# --- geodesic balls (``neighbourhood="geodesic"``) ------------------------------------------


@kernel
def unfolded_distance(ax, ay, az, da, bx, by, bz, db, cx, cy, cz):
    """Distance at ``C`` from the virtual source of ``A`` (``d_A``) and ``B`` (``d_B``).

    The triangle is laid flat with ``A = (0, 0)``, ``B = (c, 0)``, ``C`` above the axis; the
    source sits below at distances ``d_A``, ``d_B``. Returns ``inf`` when no such source exists
    or the straight path from it to ``C`` misses the segment ``A B``.
    """
    ux, uy, uz = bx - ax, by - ay, bz - az
    c = math.sqrt(ux * ux + uy * uy + uz * uz)
    if not c > 0.0:
        return np.inf
    ux, uy, uz = ux / c, uy / c, uz / c
    wx, wy, wz = cx - ax, cy - ay, cz - az
    px = wx * ux + wy * uy + wz * uz  # C in the plane of the triangle
    qx, qy, qz = wx - px * ux, wy - px * uy, wz - px * uz
    py = math.sqrt(qx * qx + qy * qy + qz * qz)
    sx = (da * da - db * db + c * c) / (2.0 * c)
    h2 = da * da - sx * sx
    if h2 < 0.0 or not py > 0.0:
        return np.inf
    sy = -math.sqrt(h2)
    x0 = sx + (px - sx) * (-sy) / (py - sy)  # where the path crosses the line A B
    if x0 < 0.0 or x0 > c:
        return np.inf
    return math.sqrt((px - sx) ** 2 + (py - sy) ** 2)


@kernel
def geodesic_ball_neighbourhood(V, F, vf_indptr, vf_indices, radius):
    """Vertices within geodesic distance ``radius`` of each vertex (local Dijkstra per vertex).

    A vertex is reached along an edge (``d_u + |p_u - p_w|``) or across a face whose two other
    corners are settled (:func:`unfolded_distance`); the search stops at ``radius``.

    Parameters
    ----------
    V : (n, 3) float64
    F : (m, 3) int64
    vf_indptr, vf_indices : CSR vertex -> faces.
    radius : float

    Returns
    -------
    nb_indptr : (n + 1,) int64
    nb_indices : (nnz,) int64
        For each vertex: itself first, then the others in order of distance -- the format of
        :func:`ball_neighbourhood`.
    nb_distance : (nnz,) float64
        The distance of each member.
    """
    n = V.shape[0]
    stamp = np.zeros(n, np.int64)  # stamp[w] == v + 1: w has a tentative distance for v
    done = np.zeros(n, np.int64)  # done[w] == v + 1: w is settled for v
    dist = np.zeros(n)
    cap = 64 + 8 * n
    out = np.empty(cap, np.int64)
    out_d = np.empty(cap)
    nb_indptr = np.zeros(n + 1, np.int64)
    size = 0
    for v in range(n):
        heap = [(0.0, v)]
        stamp[v] = v + 1
        dist[v] = 0.0
        while len(heap) > 0:
            d, u = heapq.heappop(heap)
            if done[u] == v + 1 or d > dist[u]:
                continue
            if d > radius:
                break
            done[u] = v + 1
            if size == out.shape[0]:
                grown = np.empty(2 * size, np.int64)
                grown[:size] = out
                out = grown
                grown_d = np.empty(2 * size)
                grown_d[:size] = out_d
                out_d = grown_d
            out[size] = u
            out_d[size] = d
            size += 1
            for p in range(vf_indptr[u], vf_indptr[u + 1]):
                f = vf_indices[p]
                for c in range(3):
                    w = F[f, c]
                    if w == u or done[w] == v + 1:
                        continue
                    o = F[f, 0] + F[f, 1] + F[f, 2] - u - w
                    dx = V[w, 0] - V[u, 0]
                    dy = V[w, 1] - V[u, 1]
                    dz = V[w, 2] - V[u, 2]
                    cand = d + math.sqrt(dx * dx + dy * dy + dz * dz)
                    if o != u and o != w and done[o] == v + 1:
                        t = unfolded_distance(
                            V[u, 0], V[u, 1], V[u, 2], d, V[o, 0], V[o, 1], V[o, 2], dist[o],
                            V[w, 0], V[w, 1], V[w, 2],
                        )  # fmt: skip
                        cand = min(cand, t)
                    if stamp[w] != v + 1 or cand < dist[w]:
                        stamp[w] = v + 1
                        dist[w] = cand
                        heapq.heappush(heap, (cand, w))
        nb_indptr[v + 1] = size
    return nb_indptr, out[:size].copy(), out_d[:size].copy()
