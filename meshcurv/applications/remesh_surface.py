r"""Smoothing and projection of the remesher: vertices slide over the input surface.

Tangential smoothing (Botsch and Kobbelt, "A remeshing approach to multiresolution modeling",
2004) moves a free vertex ``p`` towards the area-weighted centroid ``q`` of its faces,
``q = sum_f A_f c_f / sum_f A_f``, in the tangent plane only:

.. math:: p' = q + n n^T (p - q),

with ``n`` the area-weighted vertex normal. A crease vertex moves to the midpoint of its two
crease neighbours; a corner stays.

Each vertex then goes to the closest point of the input surface: a free vertex to the closest
point of the input triangles, found by a walk from the input face it was on last (each step
looks at the faces around the three corners of the best face so far and stops when none is
closer); a crease vertex to the closest point of the input crease edges, by the same walk along
the crease polylines. The target edge length of the vertex is the input's per-vertex sizing
field interpolated at that point (barycentric in the face, linear along the edge).
"""

from __future__ import annotations

import numpy as np

from .._jit import kernel, parallel_kernel, prange
from .remesh_ops import face_normal, nxt, prv, ring_halfedges

#: Most steps of one closest-point walk.
MAX_WALK = 64

#: Most faces around a vertex that smoothing moves it for (more: it stays).
SMOOTH_RING = 256


@kernel
def closest_on_segment(x0, x1, x2, A, B):
    """Closest point ``A + t (B - A)`` of segment ``AB`` to ``x``: ``(t, squared distance)``."""
    e0, e1, e2 = B[0] - A[0], B[1] - A[1], B[2] - A[2]
    ee = e0 * e0 + e1 * e1 + e2 * e2
    t = 0.0
    if ee > 0.0:
        t = ((x0 - A[0]) * e0 + (x1 - A[1]) * e1 + (x2 - A[2]) * e2) / ee
        t = min(1.0, max(0.0, t))
    d0, d1, d2 = A[0] + t * e0 - x0, A[1] + t * e1 - x1, A[2] + t * e2 - x2
    return t, d0 * d0 + d1 * d1 + d2 * d2


@kernel
def closest_on_triangle(x0, x1, x2, A, B, C):
    """Closest point of triangle ``ABC`` to ``x``: barycentric ``(u, v, w)`` and squared distance.

    Inside the triangle's prism the foot of the perpendicular; otherwise the closest of the
    closest points of the three edges.
    """
    u0, u1, u2 = B[0] - A[0], B[1] - A[1], B[2] - A[2]
    v0, v1, v2 = C[0] - A[0], C[1] - A[1], C[2] - A[2]
    w0, w1, w2 = x0 - A[0], x1 - A[1], x2 - A[2]
    uu, uv, vv = (
        u0 * u0 + u1 * u1 + u2 * u2,
        u0 * v0 + u1 * v1 + u2 * v2,
        v0 * v0 + v1 * v1 + v2 * v2,
    )
    wu, wv = w0 * u0 + w1 * u1 + w2 * u2, w0 * v0 + w1 * v1 + w2 * v2
    det = uu * vv - uv * uv
    if det > 0.0:
        s = (vv * wu - uv * wv) / det
        t = (uu * wv - uv * wu) / det
        if s >= 0.0 and t >= 0.0 and s + t <= 1.0:
            d0 = A[0] + s * u0 + t * v0 - x0
            d1 = A[1] + s * u1 + t * v1 - x1
            d2 = A[2] + s * u2 + t * v2 - x2
            return 1.0 - s - t, s, t, d0 * d0 + d1 * d1 + d2 * d2
    tab, dab = closest_on_segment(x0, x1, x2, A, B)
    tbc, dbc = closest_on_segment(x0, x1, x2, B, C)
    tca, dca = closest_on_segment(x0, x1, x2, C, A)
    if dab <= dbc and dab <= dca:
        return 1.0 - tab, tab, 0.0, dab
    if dbc <= dca:
        return 0.0, 1.0 - tbc, tbc, dbc
    return tca, 0.0, 1.0 - tca, dca


@kernel
def walk_to_closest_face(x0, x1, x2, V, F, vf_indptr, vf_indices, start):
    """Input face closest to ``x``, by a walk from ``start``; its barycentrics and distance."""
    best = start
    bu, bv, bw, bd = closest_on_triangle(x0, x1, x2, V[F[start, 0]], V[F[start, 1]], V[F[start, 2]])
    for _ in range(MAX_WALK):
        current = best
        for i in range(3):
            c = F[current, i]
            for s in range(vf_indptr[c], vf_indptr[c + 1]):
                f = vf_indices[s]
                u, v, w, d = closest_on_triangle(x0, x1, x2, V[F[f, 0]], V[F[f, 1]], V[F[f, 2]])
                if d < bd:
                    best, bu, bv, bw, bd = f, u, v, w, d
        if best == current:
            break
    return best, bu, bv, bw, bd


@kernel
def walk_to_closest_crease(x0, x1, x2, V, E, ve_indptr, ve_indices, corner, start):
    """Input crease edge closest to ``x`` found by walking from ``start``; its parameter.

    The walk does not pass through an input corner (``corner[i]``): a crease vertex stays on its
    own crease line.
    """
    best = start
    bt, bd = closest_on_segment(x0, x1, x2, V[E[start, 0]], V[E[start, 1]])
    for _ in range(MAX_WALK):
        current = best
        for i in range(2):
            c = E[current, i]
            if corner[c]:
                continue
            for s in range(ve_indptr[c], ve_indptr[c + 1]):
                e = ve_indices[s]
                t, d = closest_on_segment(x0, x1, x2, V[E[e, 0]], V[E[e, 1]])
                if d < bd:
                    best, bt, bd = e, t, d
        if best == current:
            break
    return best, bt


@parallel_kernel
def project_to_input(Q, P, T, VTYPE, HFACE, HEDGE, n_vertices, V, F, S, vf, E, EF, ve, corner):
    """Move each vertex from ``Q`` to the closest input point into ``P``, with its target length.

    ``vf = (indptr, indices)`` is the input's vertex -> face table, ``E`` the input crease edges
    with a face ``EF`` of each and ``ve`` their vertex -> edge table, ``corner`` the input's
    corners, ``S`` the input sizing.
    """
    for v in prange(n_vertices):
        t = VTYPE[v]
        if t < 0 or t == 2:
            continue
        if t == 1:
            x0, x1, x2 = Q[v, 0], Q[v, 1], Q[v, 2]
            e, s = walk_to_closest_crease(x0, x1, x2, V, E, ve[0], ve[1], corner, HEDGE[v])
            i, j = E[e, 0], E[e, 1]
            for k in range(3):
                P[v, k] = (1.0 - s) * V[i, k] + s * V[j, k]
            T[v] = (1.0 - s) * S[i] + s * S[j]
            HEDGE[v] = e
            HFACE[v] = EF[e]
            continue
        f, a, b, c, _ = walk_to_closest_face(
            Q[v, 0], Q[v, 1], Q[v, 2], V, F, vf[0], vf[1], HFACE[v]
        )
        for k in range(3):
            P[v, k] = a * V[F[f, 0], k] + b * V[F[f, 1], k] + c * V[F[f, 2], k]
        T[v] = a * S[F[f, 0]] + b * S[F[f, 1]] + c * S[F[f, 2]]
        HFACE[v] = f


@kernel
def crease_midpoint(P, FV, OPP, FEAT, ring, count, v, out):
    """Midpoint of the two crease neighbours of ``v`` into ``out``; False unless there are two."""
    found = 0
    for i in range(count):
        e = ring[i]
        ends = (FV[nxt(e)], FV[prv(e)] if OPP[prv(e)] < 0 else -1)
        marks = (FEAT[e], OPP[prv(e)] < 0 and FEAT[prv(e)])
        for j in range(2):
            if marks[j] and ends[j] >= 0:
                found += 1
                if found <= 2:
                    for k in range(3):
                        out[k] += 0.5 * P[ends[j], k]
    return found == 2


@parallel_kernel
def tangential_smoothing(P, Q, FV, OPP, FEAT, VHE, VTYPE, n_vertices):
    """Positions after one step of tangential smoothing into ``Q`` (see the module docstring)."""
    for v in prange(n_vertices):
        ring = np.empty(SMOOTH_RING, np.int64)
        for k in range(3):
            Q[v, k] = P[v, k]
        t = VTYPE[v]
        if t < 0 or t == 2:
            continue
        count = ring_halfedges(OPP, VHE, v, ring)
        if count < 0:
            continue
        if t == 1:
            mid = np.zeros(3)
            if crease_midpoint(P, FV, OPP, FEAT, ring, count, v, mid):
                for k in range(3):
                    Q[v, k] = mid[k]
            continue
        area, q0, q1, q2, n0, n1, n2 = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        for i in range(count):
            e = ring[i]
            a, b, c = FV[e], FV[nxt(e)], FV[prv(e)]
            m0, m1, m2 = face_normal(P, a, b, c)
            w = 0.5 * np.sqrt(m0 * m0 + m1 * m1 + m2 * m2)
            area += w
            q0 += w * (P[a, 0] + P[b, 0] + P[c, 0]) / 3.0
            q1 += w * (P[a, 1] + P[b, 1] + P[c, 1]) / 3.0
            q2 += w * (P[a, 2] + P[b, 2] + P[c, 2]) / 3.0
            n0, n1, n2 = n0 + m0, n1 + m1, n2 + m2
        norm = np.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
        if not (area > 0.0 and norm > 0.0):
            continue
        q0, q1, q2 = q0 / area, q1 / area, q2 / area
        n0, n1, n2 = n0 / norm, n1 / norm, n2 / norm
        along = n0 * (P[v, 0] - q0) + n1 * (P[v, 1] - q1) + n2 * (P[v, 2] - q2)
        Q[v, 0], Q[v, 1], Q[v, 2] = q0 + along * n0, q1 + along * n1, q2 + along * n2


@parallel_kernel
def keep_unfolded(P_old, P, FV, OPP, VHE, VTYPE, n_vertices, out):
    """``P[v]`` where moving ``v`` alone there turns none of its faces over, else ``P_old[v]``.

    A face turns over when its normal after the move makes an angle of more than about 84
    degrees with the normal before (cosine below 0.1), or vanishes.
    """
    for v in prange(n_vertices):
        ring = np.empty(SMOOTH_RING, np.int64)
        keep = VTYPE[v] >= 0
        count = ring_halfedges(OPP, VHE, v, ring) if keep else 0
        keep = keep and count >= 0
        for i in range(max(count, 0)):
            e = ring[i]
            b, c = FV[nxt(e)], FV[prv(e)]
            n0, n1, n2 = face_normal(P_old, v, b, c)
            u0, u1, u2 = P_old[b, 0] - P[v, 0], P_old[b, 1] - P[v, 1], P_old[b, 2] - P[v, 2]
            w0, w1, w2 = P_old[c, 0] - P[v, 0], P_old[c, 1] - P[v, 1], P_old[c, 2] - P[v, 2]
            m0, m1, m2 = u1 * w2 - u2 * w1, u2 * w0 - u0 * w2, u0 * w1 - u1 * w0
            dot = n0 * m0 + n1 * m1 + n2 * m2
            size = np.sqrt((n0 * n0 + n1 * n1 + n2 * n2) * (m0 * m0 + m1 * m1 + m2 * m2))
            keep = keep and dot > 0.1 * size
        for k in range(3):
            out[v, k] = P[v, k] if keep else P_old[v, k]
