r"""Reference-compatibility mode: the numbers of the original C++ per-vertex curvature module.

:func:`btm_curvatures` reproduces, step by step and quirk by quirk, what the C++ module
(btm-framework ``include/mesh/curvature.h`` with ``include/mesh/mesh_explicit.h``) computes, so
that users replacing it can check that they get *their* numbers before they switch to
:func:`meshcurv.compute_curvatures`. It is not a better estimator: where the reference departs
from the textbook formulas (Meyer et al. 2003), this module departs with it. The differences are
listed in the README section "Differences from the C++ reference".

Each kernel below states which quirk it reproduces and cites the item number of the behaviour
description shipped with the test data (``tests/data/btm/README.md``, "What the reference
computes"):

1. face normal, area, and corner angle by ``acos`` of a clamped cosine: :func:`btm_face_kernel`;
2. ``normalize()`` leaves vectors of length <= 1e-4 unchanged: :func:`btm_normalize`;
3. vertex normal = normalize(unweighted sum of face normals): :func:`btm_vertex_normals_kernel`;
4. its mixed-area formula and obtuse rule: :func:`btm_mixed_area_kernel`;
5. boundary = an edge with one recorded face, ``pi - angle_sum`` there:
   :func:`btm_edge_table_kernel`;
6. cotangents from normalised edge vectors, ``H < 0`` on a sphere:
   :func:`btm_cotangent`, :func:`btm_mean_curvature_kernel`;
7. tangent frame, normal equations, Gaussian elimination, fallbacks:
   :func:`btm_principal_kernel`, :func:`btm_solve_3x3`;
8. eigenvector special case, ordering of the pair by ``|k|``: :func:`btm_eigen_2x2`;
9. orientation: breadth-first from face 0, whole-mesh volume flip: :func:`btm_orient_kernel`;
10. NaN / inf on degenerate input exactly where the reference has them: no guards anywhere,
    divisions by :func:`ieee_divide`.

Reused from the default pipeline: the CSR adjacency (:mod:`meshcurv.mesh.adjacency`; its vertex ->
faces lists are in increasing face order and its one-ring lists in increasing vertex order,
exactly the reference's sorted ``incident_faces`` and ``neighbor_vertices``) and the angle sums
(:func:`meshcurv.stages.gaussian.angle_sum_kernel`, which adds the same angles in the same order).

Floating-point order
--------------------
Every sum is accumulated in the reference's order (faces and neighbours ascending, dot products
``x*x' + y*y' + z*z'`` from left to right, the ``b1`` row of the fit before the ``b2`` row) and
Numba does not fuse multiply-adds without ``fastmath``, so on the ten stored meshes every value
agrees with the reference to the last bit, near-umbilic principal curvatures included (item 8).
Only ``acos`` comes from the platform's maths library, which may differ by an ulp elsewhere.

Faces that name a vertex twice
------------------------------
The reference keeps them: the vertex becomes its own neighbour (which counts towards the three
neighbours the fit needs), its "self-edge" has one face and so makes it a boundary vertex, and
the face is recorded twice on its other edge. :func:`btm_edge_table_kernel` and
:func:`btm_principal_kernel` reproduce this; their values are NaN as in the reference. This
behaviour is read from the reference's source; no stored output has such a face.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._jit import kernel, parallel_kernel, prange
from .._validate import check_faces, check_vertices
from ..mesh.adjacency import MeshAdjacency, adjacency_from_checked_faces, find_in_row
from ..stages.gaussian import angle_sum_kernel

__all__ = [
    "BTM_EIGEN_OFFDIAGONAL_MIN",
    "BTM_MIN_NEIGHBOURS",
    "BTM_NORMALIZE_MIN_LENGTH",
    "BTM_PIVOT_MIN",
    "BTM_SIGN_GAUSS_THRESHOLD",
    "BtmCurvatures",
    "btm_curvatures",
    "btm_orient_faces",
]

#: ``normalize()`` leaves a vector unchanged when its length is at most this (absolute; item 2).
BTM_NORMALIZE_MIN_LENGTH = 1e-4
#: ``sign_gauss`` is 0 where ``|K|`` is below this (absolute).
BTM_SIGN_GAUSS_THRESHOLD = 0.02
#: The fit falls back to ``k = 0`` when a pivot of the elimination is below this (absolute; item 7).
BTM_PIVOT_MIN = 1e-12
#: The fit falls back to ``k = 0`` at vertices with fewer neighbours than this (item 7).
BTM_MIN_NEIGHBOURS = 3
#: Off-diagonal size at or below which the first eigenvector is taken as ``(1, 0)`` (item 8).
BTM_EIGEN_OFFDIAGONAL_MIN = 1e-12


# --- small scalar helpers ----------------------------------------------------------------------


@kernel
def ieee_divide(a, b):
    """``a / b`` with IEEE semantics: ``+-inf`` or NaN on division by zero, never an exception.

    Compiled, this is plain division (``error_model="numpy"``, see ``meshcurv._jit``). With
    ``NUMBA_DISABLE_JIT=1`` the ``np.float64`` makes Python follow the same rule instead of
    raising ``ZeroDivisionError``, so the reference's NaN/inf (item 10) come out either way.
    """
    return np.float64(a) / b


@kernel
def btm_normalize(x, y, z):
    r"""The reference's ``normalize()`` (item 2): ``v / |v|`` only when ``|v| > 1e-4``.

    .. math::

        \operatorname{normalize}(v) = \begin{cases} v \cdot (1 / \lVert v \rVert) &
        \lVert v \rVert > 10^{-4} \\ v & \text{otherwise (unchanged, not unit!)} \end{cases}

    The threshold is absolute, so on small or finely meshed surfaces face normals keep their raw
    cross-product length and vertex normals and tangent frames can be far from unit length. The
    reference multiplies by the reciprocal rather than dividing; so does this function, to the
    last bit.
    """
    length = math.sqrt(x * x + y * y + z * z)
    if length > BTM_NORMALIZE_MIN_LENGTH:
        inv = 1.0 / length
        return x * inv, y * inv, z * inv
    return x, y, z


@kernel
def btm_corner_angle(ux, uy, uz, vx, vy, vz):
    r"""Corner angle between edge vectors ``u`` and ``v`` as the reference computes it (item 1).

    .. math:: \theta = \arccos\!\left(\operatorname{clamp}\!\left(
        \frac{u \cdot v}{\lVert u \rVert \lVert v \rVert}, -1, 1\right)\right),

    0 when ``|u|`` or ``|v|`` is exactly 0. The clamp is ``max(-1, min(1, c))`` with C++
    ``std::min``/``std::max`` semantics, which turn a NaN cosine into 1 (angle 0).
    """
    lu = math.sqrt(ux * ux + uy * uy + uz * uz)
    lv = math.sqrt(vx * vx + vy * vy + vz * vz)
    if lu == 0.0 or lv == 0.0:
        return 0.0
    cosine = (ux * vx + uy * vy + uz * vz) / (lu * lv)
    cosine = cosine if cosine < 1.0 else 1.0  # std::min(1.0, c): NaN -> 1.0
    cosine = cosine if -1.0 < cosine else -1.0  # std::max(-1.0, c)
    return math.acos(cosine)


@kernel
def btm_eigen_2x2(a, b, c):
    r"""Eigen-pairs of ``[[a, b], [b, c]]`` as the reference's ``eigenSymmetric2x2`` (item 8).

    .. math::

        \lambda_{1,2} = \tfrac12\left(\operatorname{tr} \pm
        \sqrt{\max(\operatorname{tr}^2 - 4 \det, 0)}\right), \qquad
        v_1 \propto \begin{cases} (\lambda_1 - c,\ b) & |b| > 10^{-12} \\ (1, 0) & \text{otherwise}
        \end{cases}, \qquad v_2 = (-v_{1y}, v_{1x}).

    The quirk: for a (nearly) diagonal matrix ``v1 = (1, 0)`` even when ``c > a``, so then
    ``v1`` belongs to ``c = lambda_2``, not to ``lambda_1``: the directions come out swapped.
    Near umbilics the eigenvalues come from the square root of a tiny discriminant.

    Returns
    -------
    (l1, l2, v1x, v1y, v2x, v2y)
    """
    trace = a + c
    det = a * c - b * b
    disc = trace * trace - 4.0 * det
    if disc < 0.0:
        disc = 0.0
    root = math.sqrt(disc)
    l1 = 0.5 * (trace + root)
    l2 = 0.5 * (trace - root)
    if abs(b) > BTM_EIGEN_OFFDIAGONAL_MIN:
        v1x = l1 - c
        v1y = b
    else:
        v1x = 1.0
        v1y = 0.0
    norm = math.sqrt(v1x * v1x + v1y * v1y)
    if norm > 0.0:
        v1x /= norm
        v1y /= norm
    return l1, l2, v1x, v1y, -v1y, v1x


@kernel
def btm_solve_3x3(m00, m01, m02, m03, m10, m11, m12, m13, m20, m21, m22, m23):
    r"""Solve the 3x3 system ``[m_ij] x = m_i3`` as the reference does (item 7).

    Gaussian elimination with partial pivoting: for each column ``r`` take the row (``r`` or
    below) with the largest ``|m_rr|`` (the first one on ties), swap it up, divide the row by its
    pivot, eliminate below; then back-substitute. If a pivot is below ``BTM_PIVOT_MIN = 1e-12``
    (absolute, so it depends on the mesh scale) the system counts as degenerate.

    Rows are held in scalars (``m00 .. m23``) rather than an array so the per-vertex loop of
    :func:`btm_principal_kernel` allocates nothing.

    Returns
    -------
    (ok, x0, x1, x2) : ``ok`` is False when a pivot was too small (then ``x`` is 0).
    """
    # column 0: pivot among rows 0, 1, 2
    pivot = 0
    largest = abs(m00)
    if abs(m10) > largest:
        pivot, largest = 1, abs(m10)
    if abs(m20) > largest:
        pivot, largest = 2, abs(m20)
    if largest < BTM_PIVOT_MIN:
        return False, 0.0, 0.0, 0.0
    if pivot == 1:
        m00, m01, m02, m03, m10, m11, m12, m13 = m10, m11, m12, m13, m00, m01, m02, m03
    elif pivot == 2:
        m00, m01, m02, m03, m20, m21, m22, m23 = m20, m21, m22, m23, m00, m01, m02, m03
    d = m00
    m00, m01, m02, m03 = m00 / d, m01 / d, m02 / d, m03 / d
    f = m10
    m10, m11, m12, m13 = m10 - f * m00, m11 - f * m01, m12 - f * m02, m13 - f * m03
    f = m20
    m20, m21, m22, m23 = m20 - f * m00, m21 - f * m01, m22 - f * m02, m23 - f * m03

    # column 1: pivot among rows 1, 2
    largest = abs(m11)
    if abs(m21) > largest:
        largest = abs(m21)
        m10, m11, m12, m13, m20, m21, m22, m23 = m20, m21, m22, m23, m10, m11, m12, m13
    if largest < BTM_PIVOT_MIN:
        return False, 0.0, 0.0, 0.0
    d = m11
    m11, m12, m13 = m11 / d, m12 / d, m13 / d
    f = m21
    m21, m22, m23 = m21 - f * m11, m22 - f * m12, m23 - f * m13

    # column 2
    if abs(m22) < BTM_PIVOT_MIN:
        return False, 0.0, 0.0, 0.0
    d = m22
    m23 = m23 / d

    # back substitution (the diagonal is 1 now)
    m03 -= m02 * m23
    m13 -= m12 * m23
    m03 -= m01 * m13
    return True, m03, m13, m23


# --- per-step kernels --------------------------------------------------------------------------


@parallel_kernel
def btm_face_kernel(V, F):
    r"""Face normals, areas and corner angles as the reference computes them (items 1, 2).

    .. math::

        \mathbf{c} = (p_1 - p_0) \times (p_2 - p_0), \qquad
        \mathbf{n}_f = \operatorname{normalize}(\mathbf{c}), \qquad A_f = \tfrac12 \lVert
        \mathbf{c} \rVert,

    with the reference's ``normalize()`` (:func:`btm_normalize`): faces with
    ``|c| <= 1e-4`` keep the raw cross product (length ``2 A_f``) as their "normal". Corner
    angles by :func:`btm_corner_angle`; degenerate faces are not detected (a zero cross product
    gives a zero normal and area).

    Returns
    -------
    normals : (m, 3) float64
    areas : (m,) float64
    angles : (m, 3) float64
        ``angles[f, c]`` at vertex ``F[f, c]``.
    """
    m = F.shape[0]
    normals = np.empty((m, 3))
    areas = np.empty(m)
    angles = np.empty((m, 3))
    for f in prange(m):
        i0, i1, i2 = F[f, 0], F[f, 1], F[f, 2]
        ax, ay, az = V[i1, 0] - V[i0, 0], V[i1, 1] - V[i0, 1], V[i1, 2] - V[i0, 2]
        bx, by, bz = V[i2, 0] - V[i0, 0], V[i2, 1] - V[i0, 1], V[i2, 2] - V[i0, 2]
        cx, cy, cz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
        normals[f, 0], normals[f, 1], normals[f, 2] = btm_normalize(cx, cy, cz)
        areas[f] = math.sqrt(cx * cx + cy * cy + cz * cz) * 0.5
        # at p1: u = p2 - p1, v = p0 - p1; at p2: u = p0 - p2, v = p1 - p2
        dx, dy, dz = V[i2, 0] - V[i1, 0], V[i2, 1] - V[i1, 1], V[i2, 2] - V[i1, 2]
        angles[f, 0] = btm_corner_angle(ax, ay, az, bx, by, bz)
        angles[f, 1] = btm_corner_angle(dx, dy, dz, -ax, -ay, -az)
        angles[f, 2] = btm_corner_angle(-bx, -by, -bz, -dx, -dy, -dz)
    return normals, areas, angles


@parallel_kernel
def btm_vertex_normals_kernel(face_normals, vf_indptr, vf_indices):
    r"""Vertex normals as the reference computes them (item 3).

    .. math:: \mathbf{n}_v = \operatorname{normalize}\Big(\sum_{f \ni v} \mathbf{n}_f\Big)

    a plain, *unweighted* sum of the (possibly non-unit, item 2) face normals, faces in
    increasing order, each face once even if it names ``v`` twice. With the reference's
    ``normalize()`` a sum shorter than 1e-4 stays as it is, and a vanishing sum gives the zero
    vector (not NaN).

    Returns
    -------
    normals : (n, 3) float64
    """
    n = vf_indptr.shape[0] - 1
    normals = np.empty((n, 3))
    for v in prange(n):
        sx = 0.0
        sy = 0.0
        sz = 0.0
        for p in range(vf_indptr[v], vf_indptr[v + 1]):
            f = vf_indices[p]
            if p > vf_indptr[v] and vf_indices[p - 1] == f:
                continue  # the reference's incident-face list holds each face once
            sx += face_normals[f, 0]
            sy += face_normals[f, 1]
            sz += face_normals[f, 2]
        normals[v, 0], normals[v, 1], normals[v, 2] = btm_normalize(sx, sy, sz)
    return normals


@parallel_kernel
def btm_mixed_area_kernel(V, F, vf_indptr, vf_indices, vf_corner):
    r"""The reference's "voronoi_area" (item 4), which is *not* Meyer's mixed area.

    For vertex ``P`` in face ``(P, Q, R)`` (``Q``, ``R`` the next corners in the face's order,
    found from the first corner that is ``P``), with ``A = |PQ x PR| / 2``:

    .. math::

        A(P) \mathrel{+}= \begin{cases}
          \tfrac18 \left(\cot P\, |PR|^2 + \cot Q\, |PQ|^2\right)
            & \text{no angle of the face is obtuse} \\
          \tfrac14 A & \text{some angle is obtuse (whichever)}
        \end{cases}

    Meyer et al. (2003) use ``cot Q |PR|^2 + cot R |PQ|^2`` (each edge weighted by the cotangent
    of the angle *opposite* it) and ``A / 2`` at the obtuse corner, so that the parts of a face
    sum to its area. Here they do not: on typical meshes the areas come out about 1.25 times too
    large, which biases ``K`` and ``H`` by the same factor. "Obtuse" is a negative dot product of
    the edge vectors at a corner. ``|PR|^2`` is the square of the computed length, and a face
    with zero area gives ``0 / 0 = NaN`` (item 10), as in the reference.

    Returns
    -------
    mixed_area : (n,) float64
    """
    n = vf_indptr.shape[0] - 1
    mixed_area = np.empty(n)
    for i in prange(n):
        total = 0.0
        for p in range(vf_indptr[i], vf_indptr[i + 1]):
            f = vf_indices[p]
            if p > vf_indptr[i] and vf_indices[p - 1] == f:
                continue  # each face once, at its first corner that is i
            c = vf_corner[p]
            q = F[f, (c + 1) % 3]
            r = F[f, (c + 2) % 3]
            prx, pry, prz = V[r, 0] - V[i, 0], V[r, 1] - V[i, 1], V[r, 2] - V[i, 2]
            pqx, pqy, pqz = V[q, 0] - V[i, 0], V[q, 1] - V[i, 1], V[q, 2] - V[i, 2]
            qrx, qry, qrz = V[r, 0] - V[q, 0], V[r, 1] - V[q, 1], V[r, 2] - V[q, 2]
            # PQ x PR, and (-PQ) x QR (the cross product at Q)
            cpx, cpy, cpz = pqy * prz - pqz * pry, pqz * prx - pqx * prz, pqx * pry - pqy * prx
            cqx = (-pqy) * qrz - (-pqz) * qry
            cqy = (-pqz) * qrx - (-pqx) * qrz
            cqz = (-pqx) * qry - (-pqy) * qrx
            cross_p = math.sqrt(cpx * cpx + cpy * cpy + cpz * cpz)
            dot_p = pqx * prx + pqy * pry + pqz * prz  # at P: PQ . PR
            dot_q = (-pqx) * qrx + (-pqy) * qry + (-pqz) * qrz  # at Q: QP . QR
            dot_r = (-prx) * (-qrx) + (-pry) * (-qry) + (-prz) * (-qrz)  # at R: RP . RQ
            if dot_p < 0.0 or dot_q < 0.0 or dot_r < 0.0:
                total += 0.5 * cross_p / 4.0
            else:
                cot_p = ieee_divide(dot_p, cross_p)
                cot_q = ieee_divide(dot_q, math.sqrt(cqx * cqx + cqy * cqy + cqz * cqz))
                len_pr = math.sqrt(prx * prx + pry * pry + prz * prz)
                len_pq = math.sqrt(pqx * pqx + pqy * pqy + pqz * pqz)
                total += (cot_p * len_pr * len_pr + cot_q * len_pq * len_pq) / 8.0
        mixed_area[i] = total
    return mixed_area


@kernel
def _edge_slot(vv_indptr, vv_indices, a, b):
    """Slot of the undirected edge ``{a, b}`` in the tables of :func:`btm_edge_table_kernel`."""
    if a == b:
        return vv_indices.shape[0] + a  # the self-edge of a face that names a twice
    return find_in_row(vv_indptr, vv_indices, min(a, b), max(a, b))


@kernel
def btm_edge_table_kernel(F, vv_indptr, vv_indices):
    r"""The reference's edge table (its ``generate_edges``) and boundary flags (item 5, item 9).

    Every face adds itself to each of its three edges ``(F[f, c], F[f, c + 1])`` in face order;
    an edge records only its first **two** faces (so a non-manifold edge is never a boundary
    edge), a face that names a vertex twice is added twice to its other edge and once to its
    "self-edge". A vertex is on the boundary when it lies on an edge with a single face.

    Slot ``p < nnz`` is the edge of one-ring entry ``p`` (stored at the smaller end); slot
    ``nnz + v`` is the self-edge of vertex ``v``.

    Returns
    -------
    edge_faces : (nnz + n, 2) int64
        The first two faces of each edge, -1 where there is none.
    edge_count : (nnz + n,) int32
        Number of faces recorded, at most 2.
    is_boundary : (n,) bool
    has_self_edge : (n,) bool
        Some face names the vertex twice, so the reference counts it as its own neighbour.
    """
    n = vv_indptr.shape[0] - 1
    nnz = vv_indices.shape[0]
    edge_faces = np.full((nnz + n, 2), -1, np.int64)
    edge_count = np.zeros(nnz + n, np.int32)
    for f in range(F.shape[0]):
        for c in range(3):
            s = _edge_slot(vv_indptr, vv_indices, F[f, c], F[f, (c + 1) % 3])
            if edge_count[s] < 2:
                edge_faces[s, edge_count[s]] = f
                edge_count[s] += 1
    is_boundary = np.zeros(n, np.bool_)
    has_self_edge = np.zeros(n, np.bool_)
    for v in range(n):
        for p in range(vv_indptr[v], vv_indptr[v + 1]):
            if edge_count[p] == 1:  # only the smaller end's entry holds a count
                is_boundary[v] = True
                is_boundary[vv_indices[p]] = True
        if edge_count[nnz + v] > 0:
            has_self_edge[v] = True
            if edge_count[nnz + v] == 1:
                is_boundary[v] = True
    return edge_faces, edge_count, is_boundary, has_self_edge


@kernel
def btm_cotangent(pix, piy, piz, pjx, pjy, pjz, pkx, pky, pkz):
    r"""Cotangent of the angle at ``k`` in the triangle ``(i, j, k)``, the reference's way (item 6).

    .. math::

        e_1 = \operatorname{normalize}(p_k - p_i), \quad
        e_2 = \operatorname{normalize}(p_k - p_j), \qquad
        \cot = \frac{e_1 \cdot e_2}{\lVert e_1 \times e_2 \rVert / (\lVert e_1 \rVert
        \lVert e_2 \rVert)}

    with the reference's ``normalize()``: for edges shorter than 1e-4 the cosine is not
    normalised and the result is not the cotangent. Collinear points give ``+-inf``, coincident
    points NaN (item 10).
    """
    e1x, e1y, e1z = btm_normalize(pkx - pix, pky - piy, pkz - piz)
    e2x, e2y, e2z = btm_normalize(pkx - pjx, pky - pjy, pkz - pjz)
    cosine = e1x * e2x + e1y * e2y + e1z * e2z
    cx = e1y * e2z - e1z * e2y
    cy = e1z * e2x - e1x * e2z
    cz = e1x * e2y - e1y * e2x
    len1 = math.sqrt(e1x * e1x + e1y * e1y + e1z * e1z)
    len2 = math.sqrt(e2x * e2x + e2y * e2y + e2z * e2z)
    sine = ieee_divide(math.sqrt(cx * cx + cy * cy + cz * cz), len1 * len2)
    return ieee_divide(cosine, sine)


@parallel_kernel
def btm_mean_curvature_kernel(
    V, F, normals, mixed_area, vf_indptr, vf_indices, vv_indptr, vv_indices
):
    r"""The reference's mean curvature (item 6): **negative** on a sphere with outward normals.

    .. math::

        \Delta p_i = \sum_{j \in N(i)} w_{ij} (p_j - p_i), \qquad
        w_{ij} = \tfrac12 \sum_{f \ni i, j} \cot_f(k), \qquad
        H_i = \frac{\tfrac12\, \Delta p_i \cdot \mathbf{n}_i}{A_i}

    with ``k`` the third vertex of each face holding both ``i`` and ``j`` and the cotangent of
    :func:`btm_cotangent`. The default pipeline has ``H = -<Delta p, n> / (2 A)``, positive on a
    sphere. Like the reference, every weight is found by searching the faces of ``i`` for ``j``
    (faces ascending, then neighbours ascending): that fixes the order of the sums. A face that
    names a vertex twice adds no weight. ``A_i = 0`` gives NaN or inf.

    Returns
    -------
    mean : (n,) float64
    """
    n = vv_indptr.shape[0] - 1
    mean = np.empty(n)
    for i in prange(n):
        lx = 0.0
        ly = 0.0
        lz = 0.0
        for p in range(vv_indptr[i], vv_indptr[i + 1]):
            j = vv_indices[p]
            cot_sum = 0.0
            for q in range(vf_indptr[i], vf_indptr[i + 1]):
                f = vf_indices[q]
                if q > vf_indptr[i] and vf_indices[q - 1] == f:
                    continue
                a, b, c = F[f, 0], F[f, 1], F[f, 2]
                if a == b or b == c or a == c:
                    continue  # no third vertex
                if a != j and b != j and c != j:
                    continue
                k = a + b + c - i - j
                cot_sum += btm_cotangent(
                    V[i, 0], V[i, 1], V[i, 2], V[j, 0], V[j, 1], V[j, 2], V[k, 0], V[k, 1], V[k, 2]
                )
            weight = cot_sum / 2.0
            lx += weight * (V[j, 0] - V[i, 0])
            ly += weight * (V[j, 1] - V[i, 1])
            lz += weight * (V[j, 2] - V[i, 2])
        dot = lx * normals[i, 0] + ly * normals[i, 1] + lz * normals[i, 2]
        mean[i] = ieee_divide(0.5 * dot, mixed_area[i])
    return mean


@parallel_kernel
def btm_principal_kernel(V, normals, vv_indptr, vv_indices, has_self_edge):
    r"""The reference's principal curvatures and directions (items 7 and 8).

    Tangent frame (reference's choice, with its ``normalize()``):

    .. math::

        t_1 = \operatorname{normalize}\begin{cases} (-n_y, n_x, 0) & |n_x| > |n_z| \\
        (0, -n_z, n_y) & \text{otherwise} \end{cases}, \qquad
        t_2 = \operatorname{normalize}(n \times t_1).

    For each neighbour ``j`` (ascending): ``u, v = (p_j - p_i) . t1, t2`` and
    ``b1, b2 = (n_j - n_i) . t1, t2`` give the rows ``[u v 0] x = b1`` and ``[0 u v] x = b2``
    for ``x = (s11, s12, s22)``; ``A^T A x = A^T b`` is accumulated row by row (``b1`` row
    first, the order matters near umbilics) and solved by :func:`btm_solve_3x3`. The pair from
    :func:`btm_eigen_2x2` is mapped back to 3D (``d = x t1 + y t2``, normalised) and reordered
    so that ``|k_small| <= |k_large|`` -- by absolute value, not by value.

    Fallback: fewer than 3 neighbours (a vertex that a face names twice counts as its own
    neighbour) or a pivot below 1e-12 give ``k_small = k_large = 0`` and directions ``t1, t2``.
    Both thresholds are absolute. Products with the zero entries of the rows are left out: they
    only add exact zeros.

    Returns
    -------
    k_small, k_large : (n,) float64
    dir_small, dir_large : (n, 3) float64
    fallback : (n,) bool
    """
    n_vertices = vv_indptr.shape[0] - 1
    k_small = np.empty(n_vertices)
    k_large = np.empty(n_vertices)
    dir_small = np.empty((n_vertices, 3))
    dir_large = np.empty((n_vertices, 3))
    fallback = np.zeros(n_vertices, np.bool_)
    for i in prange(n_vertices):
        nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
        if abs(nx) > abs(nz):
            t1x, t1y, t1z = btm_normalize(-ny, nx, 0.0)
        else:
            t1x, t1y, t1z = btm_normalize(0.0, -nz, ny)
        t2x, t2y, t2z = btm_normalize(ny * t1z - nz * t1y, nz * t1x - nx * t1z, nx * t1y - ny * t1x)

        n_neighbours = vv_indptr[i + 1] - vv_indptr[i] + (1 if has_self_edge[i] else 0)
        ok = False
        s11 = s12 = s22 = 0.0
        if n_neighbours >= BTM_MIN_NEIGHBOURS:
            ata00 = ata01 = ata11 = ata12 = ata22 = 0.0
            atb0 = atb1 = atb2 = 0.0
            for p in range(vv_indptr[i], vv_indptr[i + 1]):
                j = vv_indices[p]
                dx, dy, dz = V[j, 0] - V[i, 0], V[j, 1] - V[i, 1], V[j, 2] - V[i, 2]
                u = dx * t1x + dy * t1y + dz * t1z
                v = dx * t2x + dy * t2y + dz * t2z
                ex, ey, ez = normals[j, 0] - nx, normals[j, 1] - ny, normals[j, 2] - nz
                b1 = ex * t1x + ey * t1y + ez * t1z
                b2 = ex * t2x + ey * t2y + ez * t2z
                # row [u, v, 0] x = b1
                ata00 += u * u
                ata01 += u * v
                ata11 += v * v
                atb0 += u * b1
                atb1 += v * b1
                # row [0, u, v] x = b2
                ata11 += u * u
                ata12 += u * v
                ata22 += v * v
                atb1 += u * b2
                atb2 += v * b2
            ok, s11, s12, s22 = btm_solve_3x3(
                ata00, ata01, 0.0, atb0, ata01, ata11, ata12, atb1, 0.0, ata12, ata22, atb2
            )
        if not ok:
            k_small[i] = 0.0
            k_large[i] = 0.0
            dir_small[i, 0], dir_small[i, 1], dir_small[i, 2] = t1x, t1y, t1z
            dir_large[i, 0], dir_large[i, 1], dir_large[i, 2] = t2x, t2y, t2z
            fallback[i] = True
            continue
        l1, l2, v1x, v1y, v2x, v2y = btm_eigen_2x2(s11, s12, s22)
        d1x, d1y, d1z = btm_normalize(
            t1x * v1x + t2x * v1y, t1y * v1x + t2y * v1y, t1z * v1x + t2z * v1y
        )
        d2x, d2y, d2z = btm_normalize(
            t1x * v2x + t2x * v2y, t1y * v2x + t2y * v2y, t1z * v2x + t2z * v2y
        )
        if abs(l1) > abs(l2):  # order by absolute value
            l1, l2 = l2, l1
            d1x, d1y, d1z, d2x, d2y, d2z = d2x, d2y, d2z, d1x, d1y, d1z
        k_small[i] = l1
        k_large[i] = l2
        dir_small[i, 0], dir_small[i, 1], dir_small[i, 2] = d1x, d1y, d1z
        dir_large[i, 0], dir_large[i, 1], dir_large[i, 2] = d2x, d2y, d2z
    return k_small, k_large, dir_small, dir_large, fallback


@kernel
def btm_orient_kernel(V, F, edge_faces, vv_indptr, vv_indices):
    r"""The reference's orientation pass (item 9) on a copy of ``F``.

    1. Breadth-first search from face 0 only, over the two faces each edge records
       (:func:`btm_edge_table_kernel`): a neighbour that runs through the shared edge in the
       *same* direction as the current face is flipped (corners 1 and 2 swapped). Faces that
       face 0 cannot reach (other components, faces beyond a non-manifold edge's first two)
       are left as they are.
    2. If the signed volume ``sum_f p0 . (p1 x p2) / 6`` about the origin is negative, every
       face is flipped. For open meshes this choice depends on where the origin is.

    Returns
    -------
    faces : (m, 3) int64
    flipped : bool
        Whether step 2 flipped the mesh.
    """
    m = F.shape[0]
    G = F.copy()
    visited = np.zeros(m, np.bool_)
    queue = np.empty(m, np.int64)
    head = 0
    tail = 1
    queue[0] = 0
    visited[0] = True
    while head < tail:
        f = queue[head]
        head += 1
        for e in range(3):
            a = G[f, e]
            b = G[f, (e + 1) % 3]
            s = _edge_slot(vv_indptr, vv_indices, a, b)
            for t in range(2):
                g = edge_faces[s, t]
                if g < 0 or g == f or visited[g]:
                    continue
                for k in range(3):
                    if G[g, k] == a and G[g, (k + 1) % 3] == b:  # same direction: flip
                        G[g, 1], G[g, 2] = G[g, 2], G[g, 1]
                        break
                visited[g] = True
                queue[tail] = g
                tail += 1
    volume = 0.0
    for f in range(m):
        p, q, r = G[f, 0], G[f, 1], G[f, 2]
        cx = V[q, 1] * V[r, 2] - V[q, 2] * V[r, 1]
        cy = V[q, 2] * V[r, 0] - V[q, 0] * V[r, 2]
        cz = V[q, 0] * V[r, 1] - V[q, 1] * V[r, 0]
        volume += (V[p, 0] * cx + V[p, 1] * cy + V[p, 2] * cz) / 6.0
    flipped = volume < 0.0
    if flipped:
        for f in range(m):
            G[f, 1], G[f, 2] = G[f, 2], G[f, 1]
    return G, flipped


# --- public API --------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class BtmCurvatures:
    """What the C++ reference module computes, per vertex, named as in its outputs.

    Attributes
    ----------
    faces : (m, 3) int64
        The faces the values were computed on (after the orientation pass if ``orient=True``).
    flipped : bool or None
        Whether the orientation pass flipped the whole mesh by its volume test (None without it).
    gaussian : (n,) float64
        ``K = (2 pi - angle_sum) / mixed_area`` (``pi - angle_sum`` on the boundary).
    mean : (n,) float64
        The reference's ``H``: **negative** on a sphere with outward normals.
    normal : (n, 3) float64
        Unweighted vertex normal (not unit where the sum is shorter than 1e-4).
    mixed_area : (n,) float64
        The reference's "voronoi_area" (about 1.25x Meyer's mixed area).
    angle_sum : (n,) float64
        Sum of incident corner angles.
    is_boundary : (n,) bool
        On an edge with a single recorded face.
    k_small, k_large : (n,) float64
        Principal curvatures ordered by absolute value, ``|k_small| <= |k_large|``; 0 where the
        fit fell back. Positive on a sphere with outward normals.
    dir_small, dir_large : (n, 3) float64
        The matching directions (the frame ``t1, t2`` where the fit fell back).
    sign_gauss : (n,) int8
        -1, 0, +1; 0 where ``|K| < 0.02`` (absolute) or ``K`` is NaN.
    fit_fallback : (n,) bool
        Where the fit fell back (fewer than 3 neighbours or a pivot below 1e-12).
    """

    faces: np.ndarray
    flipped: bool | None
    gaussian: np.ndarray
    mean: np.ndarray
    normal: np.ndarray
    mixed_area: np.ndarray
    angle_sum: np.ndarray
    is_boundary: np.ndarray
    k_small: np.ndarray
    k_large: np.ndarray
    dir_small: np.ndarray
    dir_large: np.ndarray
    sign_gauss: np.ndarray
    fit_fallback: np.ndarray

    def by_value(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The principal pair reordered by value, ``(k1, k2, dir1, dir2)`` with ``k1 >= k2``.

        This is the order of :func:`meshcurv.compute_curvatures` (whose sign convention for
        ``k`` the reference shares), for side-by-side comparisons.
        """
        swap = self.k_small > self.k_large
        k1 = np.where(swap, self.k_small, self.k_large)
        k2 = np.where(swap, self.k_large, self.k_small)
        dir1 = np.where(swap[:, None], self.dir_small, self.dir_large)
        dir2 = np.where(swap[:, None], self.dir_large, self.dir_small)
        return k1, k2, dir1, dir2


def _sign_gauss(gaussian: np.ndarray) -> np.ndarray:
    out = np.zeros(gaussian.shape, np.int8)
    large = np.abs(gaussian) >= BTM_SIGN_GAUSS_THRESHOLD  # False for NaN
    out[large & (gaussian > 0)] = 1
    out[large & (gaussian < 0)] = -1
    return out


def _checked(vertices, faces) -> tuple[np.ndarray, np.ndarray, MeshAdjacency]:
    V = check_vertices(vertices)
    F = check_faces(faces, V.shape[0])
    if F is faces:  # no conversion happened: keep our own copy
        F = F.copy()
    return V, F, adjacency_from_checked_faces(F, V.shape[0], ignore_unusable=False)


def btm_orient_faces(vertices, faces, *, return_flipped: bool = False):
    """Orient the faces exactly as the C++ reference does before computing curvature (item 9).

    Breadth-first from face 0 (flipping each neighbour that runs through a shared edge in the
    same direction), then a flip of every face if the signed volume about the origin is
    negative. Unlike :func:`meshcurv.orient_faces` this does not orient each connected component
    on its own: faces not reachable from face 0 keep their winding (and are flipped with the
    rest by the volume test), and the outcome for open meshes depends on the origin.

    Parameters
    ----------
    vertices : (n, 3) array_like of float
        Vertex positions (for the volume test).
    faces : (m, 3) array_like of int
        Triangles (not modified).
    return_flipped : bool, default False
        Also return whether the volume test flipped the mesh.

    Returns
    -------
    faces : (m, 3) int64
        A new array.
    flipped : bool
        Only with ``return_flipped=True``.

    Examples
    --------
    >>> btm_orient_faces([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
    ...                  [[0, 1, 2], [0, 2, 3], [0, 1, 3], [1, 2, 3]]).tolist()
    [[0, 2, 1], [0, 3, 2], [0, 1, 3], [1, 2, 3]]
    """
    V, F, adj = _checked(vertices, faces)
    edge_faces = btm_edge_table_kernel(F, adj.vv_indptr, adj.vv_indices)[0]
    oriented, flipped = btm_orient_kernel(V, F, edge_faces, adj.vv_indptr, adj.vv_indices)
    return (oriented, bool(flipped)) if return_flipped else oriented


def btm_curvatures(vertices, faces, *, orient: bool = False) -> BtmCurvatures:
    """Per-vertex curvature exactly as the C++ reference module computes it.

    Reproduces the reference's ``normalize()`` with its absolute 1e-4 threshold, unweighted
    vertex normals, its mixed-area formula and obtuse rule, its boundary angle defect, its sign
    of ``H``, its tangent frame, least-squares fit, Gaussian elimination and fallbacks, its
    eigenvector special case, its ordering of the principal pair by absolute value, and
    ``sign_gauss``. Degenerate input gives NaN/inf where the reference gives them. See the module
    docstring for the list; use :func:`meshcurv.compute_curvatures` for correct values.

    Parameters
    ----------
    vertices : (n, 3) array_like of float
        Vertex positions (not modified).
    faces : (m, 3) array_like of int
        Triangles (not modified).
    orient : bool, default False
        First run the reference's orientation pass (:func:`btm_orient_faces`) and compute on its
        result, as the reference application does.

    Returns
    -------
    BtmCurvatures

    Raises
    ------
    ValueError, TypeError
        Invalid input (see :func:`meshcurv.check_mesh`), or ``orient`` not a bool.

    Examples
    --------
    >>> import meshcurv
    >>> from meshcurv.reference.btm import btm_curvatures
    >>> from meshcurv.reference.meshes import icosphere
    >>> s = icosphere(3, radius=2.0)
    >>> b = btm_curvatures(s.vertices, s.faces)
    >>> round(float(b.mean.mean()), 2)      # reference sign: negative on a sphere
    -0.48
    >>> round(float(meshcurv.compute_curvatures(s.vertices, s.faces).mean.mean()), 2)
    0.5
    """
    if not isinstance(orient, (bool, np.bool_)):
        raise TypeError(f"orient must be True or False; got {orient!r}")
    V, F, adj = _checked(vertices, faces)
    edge_faces, _, is_boundary, has_self_edge = btm_edge_table_kernel(
        F, adj.vv_indptr, adj.vv_indices
    )
    flipped = None
    if orient:
        F, flipped = btm_orient_kernel(V, F, edge_faces, adj.vv_indptr, adj.vv_indices)
        flipped = bool(flipped)
        # corners change; edges do not
        adj = adjacency_from_checked_faces(F, V.shape[0], ignore_unusable=False)
    vf = adj.vf_indptr, adj.vf_indices, adj.vf_corner
    face_normals, _, angles = btm_face_kernel(V, F)
    normal = btm_vertex_normals_kernel(face_normals, adj.vf_indptr, adj.vf_indices)
    mixed_area = btm_mixed_area_kernel(V, F, *vf)
    # the reference adds the same corner angles in the same order (a face naming a vertex twice
    # has angle 0 at both of those corners, so counting it twice changes nothing)
    angle_sum = angle_sum_kernel(angles, np.zeros(F.shape[0], np.bool_), *vf)
    with np.errstate(divide="ignore", invalid="ignore"):
        gaussian = (np.where(is_boundary, np.pi, 2.0 * np.pi) - angle_sum) / mixed_area
    mean = btm_mean_curvature_kernel(
        V, F, normal, mixed_area, adj.vf_indptr, adj.vf_indices, adj.vv_indptr, adj.vv_indices
    )
    k_small, k_large, dir_small, dir_large, fallback = btm_principal_kernel(
        V, normal, adj.vv_indptr, adj.vv_indices, has_self_edge
    )
    return BtmCurvatures(
        faces=F,
        flipped=flipped,
        gaussian=gaussian,
        mean=mean,
        normal=normal,
        mixed_area=mixed_area,
        angle_sum=angle_sum,
        is_boundary=is_boundary,
        k_small=k_small,
        k_large=k_large,
        dir_small=dir_small,
        dir_large=dir_large,
        sign_gauss=_sign_gauss(gaussian),
        fit_fallback=fallback,
    )
