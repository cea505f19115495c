r"""The local operations of the remesher on a corner table: split, collapse, flip, relocate.

The mesh is a corner table with capacity: face ``f`` owns the corners (half-edges)
``3 f, 3 f + 1, 3 f + 2``; ``FV[h]`` is the vertex at corner ``h``, and half-edge ``h`` runs from
``FV[h]`` to ``FV[next(h)]`` with ``next(h) = 3 (h // 3) + (h % 3 + 1) % 3``. ``OPP[h]`` is the
half-edge of the neighbouring face that runs the other way (``-1`` on the boundary) and
``FEAT[h]`` marks an edge that must stay (a crease or the boundary; set on both half-edges).
``VHE[v]`` is one half-edge leaving ``v``, the one without an opposite when ``v`` is on the
boundary, so that turning around ``v`` by ``h -> OPP[prev(h)]`` from ``VHE[v]`` meets every
face of ``v`` once. ``VTYPE[v]`` is ``0`` for a free vertex, ``1`` for a vertex on a crease or
boundary line (it moves along the line only), ``2`` for a corner (never moved nor removed) and
``-1`` for a removed vertex; a removed face has ``FV[3 f] = -1``.

The capacity (rows of the arrays) is grown between passes by the caller; a pass that runs out of
room stops and says so, and is called again with larger arrays. Removed faces and vertices are
dropped by :func:`meshcurv.applications.remesh` between passes, never inside one.

The passes are those of Botsch and Kobbelt, "A remeshing approach to multiresolution modeling",
Symposium on Geometry Processing 2004: split the edges longer than ``4/3`` of their target
length, collapse those shorter than ``4/5`` (not when that would make an edge longer than
``4/3``, fold a face, or break the manifold, a boundary or a crease), and flip edges towards
valence 6 (4 on the boundary).
"""

from __future__ import annotations

import numpy as np

from .._jit import kernel

#: Split above this multiple of the target length.
LONG = 4.0 / 3.0

#: Collapse below this multiple of the target length.
SHORT = 4.0 / 5.0

#: Most faces around one vertex that a ring walk visits (a guard against a broken table).
MAX_RING = 4096


@kernel
def nxt(h):
    """The next half-edge of the face of ``h``."""
    return h - h % 3 + (h % 3 + 1) % 3


@kernel
def prv(h):
    """The previous half-edge of the face of ``h``."""
    return h - h % 3 + (h % 3 + 2) % 3


@kernel
def opposite_table(FV, n_faces):
    """``OPP`` of the corner table, and the first half-edge found twice (``-1`` when none).

    A directed edge ``(a, b)`` that occurs twice means an edge with more than two faces or two
    faces wound against each other: the caller refuses such a mesh.
    """
    m = 3 * n_faces
    n = 0
    for h in range(m):
        n = max(n, FV[h] + 1)
    keys = np.empty(m, np.int64)
    for h in range(m):
        keys[h] = FV[h] * n + FV[nxt(h)]
    order = np.argsort(keys, kind="mergesort")
    sorted_keys = keys[order]
    opp = np.full(m, -1, np.int64)
    twice = -1
    for i in range(1, m):
        if sorted_keys[i] == sorted_keys[i - 1] and twice < 0:
            twice = order[i]
    for h in range(m):
        want = FV[nxt(h)] * n + FV[h]
        i = np.searchsorted(sorted_keys, want)
        if i < m and sorted_keys[i] == want:
            opp[h] = order[i]
    return opp, twice


@kernel
def settle_vhe(FV, OPP, VHE, v, h):
    """Set ``VHE[v]`` from ``h``, a half-edge leaving ``v``: turn to the boundary one if any."""
    start = h
    for _ in range(MAX_RING):
        t = OPP[h]
        if t < 0:
            break
        h2 = nxt(t)
        if h2 == start:
            break
        h = h2
    VHE[v] = h


@kernel
def leaving_vertex(FV, v, f):
    """The half-edge of face ``f`` that leaves ``v`` (``-1`` if ``v`` is not a corner of it)."""
    for i in range(3):
        if FV[3 * f + i] == v:
            return 3 * f + i
    return -1


@kernel
def ring_vertices(FV, OPP, VHE, v, out):
    """The neighbours of ``v`` into ``out``; returns how many (``-1`` when ``out`` is too short)."""
    h = VHE[v]
    start = h
    count = 0
    for _ in range(MAX_RING):
        if count >= out.shape[0] - 1:
            return -1
        out[count] = FV[nxt(h)]
        count += 1
        p = prv(h)
        t = OPP[p]
        if t < 0:
            out[count] = FV[p]
            count += 1
            break
        if t == start:
            break
        h = t
    return count


@kernel
def ring_halfedges(OPP, VHE, v, out):
    """The half-edges leaving ``v`` into ``out``; returns how many (``-1`` if too many)."""
    h = VHE[v]
    start = h
    count = 0
    for _ in range(MAX_RING):
        if count >= out.shape[0]:
            return -1
        out[count] = h
        count += 1
        t = OPP[prv(h)]
        if t < 0 or t == start:
            break
        h = t
    return count


@kernel
def face_normal(P, a, b, c):
    """Un-normalised normal ``(p_b - p_a) x (p_c - p_a)`` (twice the area times the unit normal)."""
    u0, u1, u2 = P[b, 0] - P[a, 0], P[b, 1] - P[a, 1], P[b, 2] - P[a, 2]
    w0, w1, w2 = P[c, 0] - P[a, 0], P[c, 1] - P[a, 1], P[c, 2] - P[a, 2]
    return u1 * w2 - u2 * w1, u2 * w0 - u0 * w2, u0 * w1 - u1 * w0


@kernel
def distance(P, a, b):
    """``|p_a - p_b|``."""
    d0, d1, d2 = P[a, 0] - P[b, 0], P[a, 1] - P[b, 1], P[a, 2] - P[b, 2]
    return np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


@kernel
def relink(OPP, h, t):
    """Make ``h`` and ``t`` opposite half-edges (either may be ``-1``)."""
    if h >= 0:
        OPP[h] = t
    if t >= 0:
        OPP[t] = h


@kernel
def set_face(FV, f, a, b, c):
    """Corners of face ``f``: ``a, b, c``."""
    FV[3 * f] = a
    FV[3 * f + 1] = b
    FV[3 * f + 2] = c


@kernel
def split_edge(FV, OPP, FEAT, VHE, VTYPE, h, m, f2, g2):
    """Split the edge of half-edge ``h`` at the new vertex ``m``, adding faces ``f2`` (and ``g2``).

    Face ``(a, b, c)`` of ``h`` becomes ``(a, m, c)`` and ``(m, b, c)``; the face ``(b, a, d)``
    across, if any, becomes ``(m, a, d)`` and ``(b, m, d)``. The old faces keep their corner
    slots, so ``h`` is then ``(a, m)`` and every other old half-edge keeps its edge but
    ``next(h)`` and ``prev(OPP[h])``, which become the new edges ``(m, c)`` and ``(d, m)``. ``m`` is
    a crease vertex when the edge is a crease.
    """
    n, p = nxt(h), prv(h)
    a, b, c = FV[h], FV[n], FV[p]
    o = OPP[h]
    feat = FEAT[h]
    o_n, f_n = OPP[n], FEAT[n]
    FV[n] = m
    set_face(FV, f2, m, b, c)
    relink(OPP, n, 3 * f2 + 2)
    relink(OPP, 3 * f2 + 1, o_n)
    FEAT[n] = False
    FEAT[3 * f2], FEAT[3 * f2 + 1], FEAT[3 * f2 + 2] = feat, f_n, False
    VTYPE[m] = 1 if feat else 0
    d = -1
    if o < 0:
        OPP[3 * f2] = -1
    else:
        op = prv(o)
        d = FV[op]
        o_op, f_op = OPP[op], FEAT[op]
        FV[o] = m
        set_face(FV, g2, b, m, d)
        relink(OPP, op, 3 * g2 + 1)
        relink(OPP, 3 * g2 + 2, o_op)
        relink(OPP, 3 * f2, 3 * g2)
        FEAT[op] = False
        FEAT[3 * g2], FEAT[3 * g2 + 1], FEAT[3 * g2 + 2] = feat, False, f_op
    settle_vhe(FV, OPP, VHE, m, 3 * f2)
    settle_vhe(FV, OPP, VHE, a, h)
    settle_vhe(FV, OPP, VHE, b, 3 * f2 + 1)
    settle_vhe(FV, OPP, VHE, c, p)
    if d >= 0:
        settle_vhe(FV, OPP, VHE, d, op)


@kernel
def split_long_edges(P, T, FV, OPP, FEAT, VHE, VTYPE, HFACE, HEDGE, counts):
    """Split every edge longer than ``LONG`` times the mean target of its ends, at its midpoint.

    ``counts = [n_vertices, n_faces]`` is updated. Returns the number of splits and whether the
    pass stopped for want of room (call again with larger arrays: the pass resumes).
    """
    vcap, fcap = P.shape[0], FV.shape[0] // 3
    splits = 0
    h = 0
    while h < 3 * counts[1]:
        o = OPP[h]
        if FV[h - h % 3] < 0 or o > h:  # each edge from its later half-edge: see split_edge
            h += 1
            continue
        a, b = FV[h], FV[nxt(h)]
        if distance(P, a, b) <= LONG * 0.5 * (T[a] + T[b]):
            h += 1
            continue
        if counts[0] + 1 > vcap or counts[1] + 2 > fcap:
            return splits, True
        m = counts[0]
        for k in range(3):
            P[m, k] = 0.5 * (P[a, k] + P[b, k])
        T[m] = 0.5 * (T[a] + T[b])
        HFACE[m] = HFACE[a]
        HEDGE[m] = HEDGE[a] if VTYPE[a] == 1 else HEDGE[b]
        split_edge(FV, OPP, FEAT, VHE, VTYPE, h, m, counts[1], counts[1] + 1)
        counts[0] += 1
        counts[1] += 1 if o < 0 else 2
        splits += 1
    return splits, False


@kernel
def is_boundary_vertex(OPP, VHE, v):
    """Whether ``v`` is on the boundary (its ``VHE`` has no opposite)."""
    return OPP[VHE[v]] < 0


@kernel
def corner_position(P, v, r, k, q):
    """Position of ``v`` after ``r`` and ``k`` have moved to ``q``."""
    if v == r or v == k:
        return q[0], q[1], q[2]
    return P[v, 0], P[v, 1], P[v, 2]


@kernel
def collapse_keeps_shape(P, T, FV, OPP, VHE, h, r, k, q, ring):
    """Whether merging ``r`` and ``k`` (the ends of ``h``) at ``q`` keeps every face and edge.

    No remaining face of either vertex may turn its normal by more than 90 degrees or become
    degenerate, and no edge from ``q`` may be longer than ``LONG`` times its mean target.
    """
    f, o = h // 3, OPP[h]
    g = o // 3 if o >= 0 else -1
    for v in (r, k):
        count = ring_halfedges(OPP, VHE, v, ring)
        if count < 0:
            return False
        for i in range(count):
            e = ring[i]
            ff = e // 3
            if ff == f or ff == g:
                continue
            x, y = FV[nxt(e)], FV[prv(e)]
            t = 0.5 * (T[k] + T[x])
            d0, d1, d2 = P[x, 0] - q[0], P[x, 1] - q[1], P[x, 2] - q[2]
            if d0 * d0 + d1 * d1 + d2 * d2 > (LONG * t) ** 2:
                return False
            n0, n1, n2 = face_normal(P, v, x, y)
            x0, x1, x2 = P[x, 0] - q[0], P[x, 1] - q[1], P[x, 2] - q[2]
            y0, y1, y2 = P[y, 0] - q[0], P[y, 1] - q[1], P[y, 2] - q[2]
            m0, m1, m2 = x1 * y2 - x2 * y1, x2 * y0 - x0 * y2, x0 * y1 - x1 * y0
            dot = n0 * m0 + n1 * m1 + n2 * m2
            size = np.sqrt((n0 * n0 + n1 * n1 + n2 * n2) * (m0 * m0 + m1 * m1 + m2 * m2))
            if not dot > 0.1 * size:
                return False
    return True


@kernel
def collapse_keeps_topology(FV, OPP, VHE, h, r, k, stamp, mark, ring):
    """Whether merging the ends of ``h`` keeps a manifold (the link condition) and its boundary.

    The two ends may share no neighbour but the opposite corners of the one or two faces of the
    edge; an inner edge between two boundary vertices, and a face with two boundary edges, stay.
    """
    o = OPP[h]
    if o < 0:
        if OPP[nxt(h)] < 0 or OPP[prv(h)] < 0:
            return False
        expected = 1
    else:
        if is_boundary_vertex(OPP, VHE, r) and is_boundary_vertex(OPP, VHE, k):
            return False
        if OPP[nxt(h)] < 0 and OPP[prv(h)] < 0:
            return False
        if OPP[nxt(o)] < 0 and OPP[prv(o)] < 0:
            return False
        expected = 2
    count = ring_vertices(FV, OPP, VHE, r, ring)
    if count < 0:
        return False
    for i in range(count):
        stamp[ring[i]] = mark
    count = ring_vertices(FV, OPP, VHE, k, ring)
    if count < 0:
        return False
    common = 0
    for i in range(count):
        if stamp[ring[i]] == mark:
            common += 1
    return common == expected


@kernel
def glue(OPP, FEAT, x, y):
    """Make ``x`` and ``y`` opposites; the merged edge is a crease if either was."""
    feat = (x >= 0 and FEAT[x]) or (y >= 0 and FEAT[y])
    relink(OPP, x, y)
    if x >= 0:
        FEAT[x] = feat
    if y >= 0:
        FEAT[y] = feat


@kernel
def collapse_edge(P, FV, OPP, FEAT, VHE, VTYPE, h, r, k, q, ring):
    """Merge ``r`` into ``k`` (the ends of ``h``) at ``q``; the one or two faces of the edge go."""
    count = ring_halfedges(OPP, VHE, r, ring)
    o = OPP[h]
    n, p = nxt(h), prv(h)
    c = FV[p]
    cand = np.full(8, -1, np.int64)
    cand[0], cand[1] = OPP[n], OPP[p]
    glue(OPP, FEAT, OPP[n], OPP[p])
    d = -1
    if o >= 0:
        on, op = nxt(o), prv(o)
        d = FV[op]
        cand[2], cand[3] = OPP[on], OPP[op]
        glue(OPP, FEAT, OPP[on], OPP[op])
    for i in range(count):
        FV[ring[i]] = k
    for i in range(3):
        FV[h - h % 3 + i] = -1
        if o >= 0:
            FV[o - o % 3 + i] = -1
    for i in range(4):
        if cand[i] >= 0:
            cand[4 + i] = nxt(cand[i])
    VTYPE[r] = -1
    for k2 in range(3):
        P[k, k2] = q[k2]
    for v in (k, c, d):
        if v < 0:
            continue
        for i in range(8):
            e = cand[i]
            if e >= 0 and FV[e] == v:
                settle_vhe(FV, OPP, VHE, v, e)
                break


@kernel
def collapse_choice(VTYPE, FEAT, h, a, b):
    """Which end of ``h`` may go: ``a``, ``b``, or ``-1`` for neither (the lower type goes first).

    A free vertex may go; a crease vertex only along its crease; a corner never.
    """
    ta, tb = VTYPE[a], VTYPE[b]
    a_ok = ta == 0 or (ta == 1 and FEAT[h])
    b_ok = tb == 0 or (tb == 1 and FEAT[h])
    if a_ok and (not b_ok or ta <= tb):
        return a
    if b_ok:
        return b
    return -1


@kernel
def collapse_short_edges(P, T, FV, OPP, FEAT, VHE, VTYPE, n_faces, stamp):
    """Collapse every edge shorter than ``SHORT`` times the mean target of its ends, if allowed.

    Two free vertices meet at their midpoint, otherwise at the vertex that stays. Returns the
    number of collapses; removed faces and vertices are marked, not dropped.
    """
    ring = np.empty(MAX_RING, np.int64)
    q = np.empty(3)
    collapses = 0
    for h in range(3 * n_faces):
        o = OPP[h]
        if FV[h - h % 3] < 0 or (0 <= o < h):
            continue
        a, b = FV[h], FV[nxt(h)]
        if distance(P, a, b) >= SHORT * 0.5 * (T[a] + T[b]):
            continue
        r = collapse_choice(VTYPE, FEAT, h, a, b)
        if r < 0:
            continue
        k = b if r == a else a
        for i in range(3):
            q[i] = 0.5 * (P[a, i] + P[b, i]) if VTYPE[k] == 0 else P[k, i]
        stamp[0] += 1
        if not collapse_keeps_topology(FV, OPP, VHE, h, r, k, stamp[1:], stamp[0], ring):
            continue
        if not collapse_keeps_shape(P, T, FV, OPP, VHE, h, r, k, q, ring):
            continue
        collapse_edge(P, FV, OPP, FEAT, VHE, VTYPE, h, r, k, q, ring)
        collapses += 1
    return collapses


@kernel
def valence_deviation(VAL, BND, a, b, c, d, da, db, dc, dd):
    """Sum of squared differences from valence 6 (4 on the boundary), valences changed by ``d*``."""
    total = 0.0
    for v, dv in ((a, da), (b, db), (c, dc), (d, dd)):
        target = 4 if BND[v] else 6
        total += (VAL[v] + dv - target) ** 2
    return total


@kernel
def flip_keeps_shape(P, a, b, c, d):
    """Whether faces ``(a, d, c)``, ``(d, b, c)`` replace ``(a, b, c)``, ``(b, a, d)`` unfolded."""
    f0, f1, f2 = face_normal(P, a, b, c)
    g0, g1, g2 = face_normal(P, b, a, d)
    s0, s1, s2 = f0 + g0, f1 + g1, f2 + g2
    n0, n1, n2 = face_normal(P, a, d, c)
    m0, m1, m2 = face_normal(P, d, b, c)
    if not n0 * m0 + n1 * m1 + n2 * m2 > 0:
        return False
    if not (n0 * s0 + n1 * s1 + n2 * s2 > 0 and m0 * s0 + m1 * s1 + m2 * s2 > 0):
        return False
    return f0 * g0 + f1 * g1 + f2 * g2 > 0


@kernel
def flip_edge(FV, OPP, FEAT, VHE, h):
    """Replace the diagonal ``(a, b)`` of the faces of ``h`` by ``(c, d)``."""
    o = OPP[h]
    f, g = h // 3, o // 3
    n, p, on, op = nxt(h), prv(h), nxt(o), prv(o)
    a, b, c, d = FV[h], FV[n], FV[p], FV[op]
    x_p, x_on, x_op, x_n = OPP[p], OPP[on], OPP[op], OPP[n]
    e_p, e_on, e_op, e_n = FEAT[p], FEAT[on], FEAT[op], FEAT[n]
    set_face(FV, f, c, a, d)
    set_face(FV, g, d, b, c)
    relink(OPP, 3 * f, x_p)
    relink(OPP, 3 * f + 1, x_on)
    relink(OPP, 3 * f + 2, 3 * g + 2)
    relink(OPP, 3 * g, x_op)
    relink(OPP, 3 * g + 1, x_n)
    FEAT[3 * f], FEAT[3 * f + 1], FEAT[3 * f + 2] = e_p, e_on, False
    FEAT[3 * g], FEAT[3 * g + 1], FEAT[3 * g + 2] = e_op, e_n, False
    settle_vhe(FV, OPP, VHE, a, 3 * f + 1)
    settle_vhe(FV, OPP, VHE, b, 3 * g + 1)
    settle_vhe(FV, OPP, VHE, c, 3 * f)
    settle_vhe(FV, OPP, VHE, d, 3 * g)


@kernel
def flip_to_valence(P, FV, OPP, FEAT, VHE, n_vertices, n_faces):
    """Flip each inner non-crease edge whose flip brings the four valences closer to 6 (4).

    Returns the number of flips.
    """
    VAL = np.zeros(n_vertices, np.int64)
    BND = np.zeros(n_vertices, np.bool_)
    for h in range(3 * n_faces):
        if FV[h - h % 3] < 0:
            continue
        VAL[FV[h]] += 1
        if OPP[h] < 0:
            VAL[FV[nxt(h)]] += 1
            BND[FV[h]] = True
    ring = np.empty(MAX_RING, np.int64)
    flips = 0
    for h in range(3 * n_faces):
        o = OPP[h]
        if o < h or FV[h - h % 3] < 0 or FEAT[h]:
            continue
        a, b, c, d = FV[h], FV[nxt(h)], FV[prv(h)], FV[prv(o)]
        before = valence_deviation(VAL, BND, a, b, c, d, 0, 0, 0, 0)
        after = valence_deviation(VAL, BND, a, b, c, d, -1, -1, 1, 1)
        if after >= before or c == d or VAL[a] <= 3 or VAL[b] <= 3:
            continue
        count = ring_vertices(FV, OPP, VHE, c, ring)
        linked = count < 0
        for i in range(max(count, 0)):
            linked = linked or ring[i] == d
        if linked or not flip_keeps_shape(P, a, b, c, d):
            continue
        flip_edge(FV, OPP, FEAT, VHE, h)
        VAL[a] -= 1
        VAL[b] -= 1
        VAL[c] += 1
        VAL[d] += 1
        flips += 1
    return flips


@kernel
def corner_cosine(P, v, a, b):
    """Cosine of the angle at ``v`` of the triangle ``(v, a, b)`` (1 when degenerate)."""
    u0, u1, u2 = P[a, 0] - P[v, 0], P[a, 1] - P[v, 1], P[a, 2] - P[v, 2]
    w0, w1, w2 = P[b, 0] - P[v, 0], P[b, 1] - P[v, 1], P[b, 2] - P[v, 2]
    size = np.sqrt((u0 * u0 + u1 * u1 + u2 * u2) * (w0 * w0 + w1 * w1 + w2 * w2))
    if not size > 0.0:
        return 1.0
    return (u0 * w0 + u1 * w1 + u2 * w2) / size


@kernel
def largest_cosine(P, a, b, c):
    """Cosine of the smallest angle of triangle ``(a, b, c)``."""
    return max(corner_cosine(P, a, b, c), corner_cosine(P, b, c, a), corner_cosine(P, c, a, b))


@kernel
def flip_obtuse(P, FV, OPP, FEAT, VHE, n_faces):
    """Flip each inner non-crease edge opposite an angle above 120 degrees if that widens.

    Flipped when the smallest angle of its two faces grows (the valence flips leave such
    slivers along creases). Returns the number of flips.
    """
    ring = np.empty(MAX_RING, np.int64)
    flips = 0
    for h in range(3 * n_faces):
        o = OPP[h]
        if o < h or FV[h - h % 3] < 0 or FEAT[h]:
            continue
        a, b, c, d = FV[h], FV[nxt(h)], FV[prv(h)], FV[prv(o)]
        if min(corner_cosine(P, c, a, b), corner_cosine(P, d, b, a)) > -0.5 or c == d:
            continue
        before = max(largest_cosine(P, a, b, c), largest_cosine(P, b, a, d))
        after = max(largest_cosine(P, a, d, c), largest_cosine(P, d, b, c))
        if after >= before:
            continue
        count = ring_vertices(FV, OPP, VHE, c, ring)
        linked = count < 0
        for i in range(max(count, 0)):
            linked = linked or ring[i] == d
        if linked or not flip_keeps_shape(P, a, b, c, d):
            continue
        flip_edge(FV, OPP, FEAT, VHE, h)
        flips += 1
    return flips
