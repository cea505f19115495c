r"""libigl's curvature calls, with libigl's signatures, return types, order and signs.

.. code-block:: python

    from meshcurv.like import igl          # instead of: import igl
    K = igl.gaussian_curvature(V, F)
    PD1, PD2, PV1, PV2, bad = igl.principal_curvature(V, F, radius=5)
    L = igl.cotmatrix(V, F)
    M = igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_VORONOI)

What each function computes is what libigl 2.6 (the ``libigl`` wheel, module ``igl``)
computes, read from its ``principal_curvature.cpp``, ``gaussian_curvature.cpp``,
``cotmatrix_entries.cpp`` and ``massmatrix_intrinsic.cpp``; the loops are meshcurv's own.

* ``gaussian_curvature``: the angle defect :math:`2\pi - \sum_f \theta_f(v)`, *not* divided by an
  area, and :math:`2\pi - \sum` at boundary vertices too (meshcurv's
  :func:`meshcurv.angle_defect` uses :math:`\pi - \sum` there); :math:`2\pi` at a vertex in no face.
* ``cotmatrix``: :math:`L_{ij} = \tfrac12(\cot\alpha_{ij} + \cot\beta_{ij})`,
  :math:`L_{ii} = -\sum_j L_{ij}` (negative semi-definite), a ``scipy.sparse.csc_matrix``.
* ``massmatrix``: the diagonal Voronoi mass of Meyer et al. (2003) with its obtuse-triangle
  rule (half the area to the obtuse corner, a quarter to each other corner), ``csc_matrix``.
* ``principal_curvature``: the quadric fit of Panozzo, Puppo and Rocca (2010) as libigl runs it,
  step by step (:func:`principal_at`).

References
----------
A. Jacobson, D. Panozzo et al., "libigl: A simple C++ geometry processing library", 2018,
https://libigl.github.io/ (version 2.6).

D. Panozzo, E. Puppo, L. Rocca, "Efficient Multi-scale Curvature and Crease Estimation",
Proceedings of Computer Graphics, Visualization, Computer Vision and Image Processing, 2010.

M. Meyer, M. Desbrun, P. Schröder, A. H. Barr, "Discrete Differential-Geometry Operators for
Triangulated 2-Manifolds", Visualization and Mathematics III, 2003, section 3.3.
doi:10.1007/978-3-662-05105-4_2
"""

from __future__ import annotations

import math
import warnings

import numba
import numpy as np
import scipy.sparse

from .. import build_adjacency
from .._jit import (
    empty_floats,
    empty_ints,
    kernel,
    parallel_blocks,
    parallel_kernel,
    prange,
    threads_for,
)
from ._input import checked_arrays
from ._triangle import corner_cross, corner_edges, cross, distance, face_edges

__all__ = [
    "MASSMATRIX_TYPE_BARYCENTRIC",
    "MASSMATRIX_TYPE_DEFAULT",
    "MASSMATRIX_TYPE_FULL",
    "MASSMATRIX_TYPE_VORONOI",
    "cotmatrix",
    "gaussian_curvature",
    "massmatrix",
    "principal_curvature",
]

#: libigl's mass-matrix types (the integer values of ``igl.MassMatrixType``).
MASSMATRIX_TYPE_BARYCENTRIC = 0
MASSMATRIX_TYPE_VORONOI = 1
MASSMATRIX_TYPE_FULL = 2
MASSMATRIX_TYPE_DEFAULT = 3  # Voronoi for triangles, as in libigl

#: ``principal_curvature`` needs at least this many neighbourhood vertices (the vertex included).
MIN_NEIGHBOURHOOD = 6

_TWO_PI = 2.0 * math.pi


# --- Gaussian curvature ---------------------------------------------------------------------------


@kernel
def angle_defect_kernel(V, F):
    r"""Libigl's Gaussian curvature, :math:`K_v = 2\pi - \sum_{f \ni v} \theta_f(v)` at each vertex.

    Serial: each face subtracts its three corner angles from its three vertices. With the edges
    :math:`e_0 = q - p, e_1 = r - q, e_2 = p - r`, the angle at ``p`` is
    :math:`\operatorname{atan2}(|e_0 \times e_2|, -e_0 \cdot e_2)`, likewise at ``q``, and the
    angle at ``r`` is :math:`\pi` minus those two (one cross product, two ``atan2`` per face).
    """
    K = np.full(V.shape[0], _TWO_PI)
    for f in range(F.shape[0]):
        p, q, r = F[f, 0], F[f, 1], F[f, 2]
        e0x, e0y, e0z, e1x, e1y, e1z, e2x, e2y, e2z = face_edges(V, p, q, r)
        cx, cy, cz = cross(e0x, e0y, e0z, e2x, e2y, e2z)
        twice_area = math.sqrt(cx * cx + cy * cy + cz * cz)
        angle_p = math.atan2(twice_area, -(e0x * e2x + e0y * e2y + e0z * e2z))
        angle_q = math.atan2(twice_area, -(e0x * e1x + e0y * e1y + e0z * e1z))
        K[p] -= angle_p
        K[q] -= angle_q
        K[r] -= math.pi - angle_p - angle_q
    return K


@parallel_kernel
def corner_angles(V, F):
    """``(m, 3)``: the corner angles of every face, as :func:`angle_defect_kernel` computes them."""
    m = F.shape[0]
    A = np.empty((m, 3))
    for f in prange(m):
        p, q, r = F[f, 0], F[f, 1], F[f, 2]
        e0x, e0y, e0z, e1x, e1y, e1z, e2x, e2y, e2z = face_edges(V, p, q, r)
        cx, cy, cz = cross(e0x, e0y, e0z, e2x, e2y, e2z)
        twice_area = math.sqrt(cx * cx + cy * cy + cz * cz)
        angle_p = math.atan2(twice_area, -(e0x * e2x + e0y * e2y + e0z * e2z))
        angle_q = math.atan2(twice_area, -(e0x * e1x + e0y * e1y + e0z * e1z))
        A[f, 0] = angle_p
        A[f, 1] = angle_q
        A[f, 2] = math.pi - angle_p - angle_q
    return A


@parallel_kernel
def angle_defect_from_angles(F, A, n, n_blocks):
    """:func:`angle_defect_kernel`'s sums from the angle table, in its face order.

    ``n_blocks`` blocks of vertices in parallel; each block reads every face and subtracts
    only from its own vertices, so every vertex's sum is formed in face order, bit for bit.
    """
    K = np.full(n, _TWO_PI)
    block = (n + n_blocks - 1) // n_blocks
    for b in prange(n_blocks):
        lo, hi = b * block, min(n, (b + 1) * block)
        for f in range(F.shape[0]):
            for c in range(3):
                v = F[f, c]
                if lo <= v < hi:
                    K[v] -= A[f, c]
    return K


def gaussian_curvature(V, F) -> np.ndarray:
    r"""Discrete Gaussian curvature as libigl computes it: the angle defect, not divided by area.

    .. math:: K_v = 2\pi - \sum_{f \ni v} \theta_f(v)

    at every vertex, boundary vertices included (libigl does not switch to :math:`\pi - \sum`
    there); a vertex in no face gets :math:`2\pi`. Divide by a vertex area (e.g.
    ``massmatrix(V, F).diagonal()``) for a pointwise curvature; on a closed mesh
    ``K.sum() == 2 pi chi``.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.

    Returns
    -------
    K : (n,) float64

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
    >>> from meshcurv.like import igl
    >>> s = icosphere(2)
    >>> round(float(igl.gaussian_curvature(s.vertices, s.faces).sum() / (4 * np.pi)), 12)
    1.0
    """
    V, F = checked_arrays(V, F)
    with threads_for(V.shape[0]):
        return angle_defect_from_angles(F, corner_angles(V, F), V.shape[0], parallel_blocks())


# --- sparse matrices ------------------------------------------------------------------------------


@kernel
def merge_columns(indptr, indices, data):
    """Sort each column's rows and add up repeated rows, compacting the arrays in place.

    ``indptr`` is updated; returns the number of stored entries.
    """
    n = indptr.shape[0] - 1
    nnz = 0
    start = indptr[0]
    for j in range(n):
        stop = indptr[j + 1]
        for a in range(start + 1, stop):  # insertion sort: a column holds a dozen or so entries
            r = indices[a]
            v = data[a]
            b = a - 1
            while b >= start and indices[b] > r:
                indices[b + 1] = indices[b]
                data[b + 1] = data[b]
                b -= 1
            indices[b + 1] = r
            data[b + 1] = v
        a = start
        while a < stop:
            r = indices[a]
            total = 0.0
            while a < stop and indices[a] == r:
                total += data[a]
                a += 1
            indices[nnz] = r
            data[nnz] = total
            nnz += 1
        start = stop
        indptr[j + 1] = nnz
    return nnz


@kernel
def triplets_to_csc(rows, cols, vals, n):
    """CSC arrays (sorted rows, repeated entries added) of the ``(row, col, value)`` triplets."""
    indptr = np.zeros(n + 1, np.int64)
    for t in range(cols.shape[0]):
        indptr[cols[t] + 1] += 1
    for j in range(n):
        indptr[j + 1] += indptr[j]
    fill = indptr[:-1].copy()
    indices = np.empty(rows.shape[0], np.int64)
    data = np.empty(rows.shape[0], np.float64)
    for t in range(cols.shape[0]):
        slot = fill[cols[t]]
        indices[slot] = rows[t]
        data[slot] = vals[t]
        fill[cols[t]] += 1
    nnz = merge_columns(indptr, indices, data)
    return indptr, indices[:nnz].copy(), data[:nnz].copy()


@kernel
def cotmatrix_kernel(V, F):
    r"""Libigl's cotangent matrix as CSC arrays ``(indptr, indices, data)``.

    For the corner ``k`` opposite the edge ``ij`` of a face,
    :math:`w = \tfrac12 \cot\theta_k = \tfrac12 (a \cdot b) / |a \times b|` (``a, b`` the edges
    from ``k``) is added to ``(i, j)`` and ``(j, i)`` and subtracted from ``(i, i)`` and ``(j, j)``.
    A face of zero area gives inf or NaN entries, as in libigl.
    """
    n = V.shape[0]
    m = F.shape[0]
    indptr = np.zeros(n + 1, np.int64)
    for f in range(m):
        for c in range(3):
            indptr[F[f, c] + 1] += 2
    has_diagonal = indptr[1:] > 0
    for j in range(n):
        indptr[j + 1] += indptr[j] + (1 if has_diagonal[j] else 0)
    fill = indptr[:-1].copy()
    indices = empty_ints(indptr[n])
    data = empty_floats(indptr[n])
    diagonal = np.zeros(n)
    for f in range(m):
        for c in range(3):
            k = F[f, c]
            i = F[f, (c + 1) % 3]
            j = F[f, (c + 2) % 3]
            ax, ay, az, bx, by, bz = corner_edges(V, k, i, j)
            cx, cy, cz = cross(ax, ay, az, bx, by, bz)
            w = 0.5 * (ax * bx + ay * by + az * bz) / math.sqrt(cx * cx + cy * cy + cz * cz)
            indices[fill[j]] = i
            data[fill[j]] = w
            fill[j] += 1
            indices[fill[i]] = j
            data[fill[i]] = w
            fill[i] += 1
            diagonal[i] -= w
            diagonal[j] -= w
    for j in range(n):
        if has_diagonal[j]:
            indices[fill[j]] = j
            data[fill[j]] = diagonal[j]
    nnz = merge_columns(indptr, indices, data)
    return indptr, indices[:nnz], data[:nnz]


# --- the fast path of cotmatrix: the cotangents and the columns in parallel ---------------------
#
# cotmatrix_kernel is the teaching version: one loop over face corners that writes each weight
# into its two columns. The fast path computes the weights of all faces in a parallel loop,
# scatters them in the same order (so every column holds the same entries in the same order),
# and sorts and merges the columns in parallel: the values are those of cotmatrix_kernel bit
# for bit.


@parallel_kernel
def cot_weights(V, F):
    r"""``(m, 3)``: :math:`\tfrac12 \cot` of each corner's angle, as :func:`cotmatrix_kernel`."""
    m = F.shape[0]
    W = np.empty((m, 3))
    for f in prange(m):
        for c in range(3):
            k = F[f, c]
            i = F[f, (c + 1) % 3]
            j = F[f, (c + 2) % 3]
            ax, ay, az, bx, by, bz = corner_edges(V, k, i, j)
            cx, cy, cz = cross(ax, ay, az, bx, by, bz)
            W[f, c] = 0.5 * (ax * bx + ay * by + az * bz) / math.sqrt(cx * cx + cy * cy + cz * cz)
    return W


@parallel_kernel
def cot_columns(F, W, n, n_blocks):
    """The unsorted columns of :func:`cotmatrix_kernel` from the weights, in its order.

    ``n_blocks`` blocks of columns in parallel; each block reads every face and writes only
    its own columns, so every column holds its entries in the teaching kernel's order.
    """
    m = F.shape[0]
    indptr = np.zeros(n + 1, np.int64)
    for f in range(m):
        for c in range(3):
            indptr[F[f, c] + 1] += 2
    has_diagonal = indptr[1:] > 0
    for j in range(n):
        indptr[j + 1] += indptr[j] + (1 if has_diagonal[j] else 0)
    fill = indptr[:-1].copy()
    indices = empty_ints(indptr[n])
    data = empty_floats(indptr[n])
    diagonal = np.zeros(n)
    block = (n + n_blocks - 1) // n_blocks
    for b in prange(n_blocks):
        lo, hi = b * block, min(n, (b + 1) * block)
        for f in range(m):
            for c in range(3):
                i = F[f, (c + 1) % 3]
                j = F[f, (c + 2) % 3]
                w = W[f, c]
                if lo <= j < hi:
                    indices[fill[j]] = i
                    data[fill[j]] = w
                    fill[j] += 1
                if lo <= i < hi:
                    indices[fill[i]] = j
                    data[fill[i]] = w
                    fill[i] += 1
                    diagonal[i] -= w
                if lo <= j < hi:
                    diagonal[j] -= w
        for j in range(lo, hi):
            if has_diagonal[j]:
                indices[fill[j]] = j
                data[fill[j]] = diagonal[j]
    return indptr, indices, data


@parallel_kernel
def merge_columns_parallel(indptr, indices, data):
    """:func:`merge_columns` with the columns sorted and merged in parallel, then packed."""
    n = indptr.shape[0] - 1
    size = np.empty(n, np.int64)
    for j in prange(n):
        start = indptr[j]
        stop = indptr[j + 1]
        for a in range(start + 1, stop):  # the insertion sort of merge_columns
            r = indices[a]
            v = data[a]
            b = a - 1
            while b >= start and indices[b] > r:
                indices[b + 1] = indices[b]
                data[b + 1] = data[b]
                b -= 1
            indices[b + 1] = r
            data[b + 1] = v
        a = start
        out = start
        while a < stop:
            r = indices[a]
            total = 0.0
            while a < stop and indices[a] == r:
                total += data[a]
                a += 1
            indices[out] = r
            data[out] = total
            out += 1
        size[j] = out - start
    packed_ptr = np.empty(n + 1, np.int64)
    packed_ptr[0] = 0
    for j in range(n):
        packed_ptr[j + 1] = packed_ptr[j] + size[j]
    packed_indices = empty_ints(packed_ptr[n])
    packed_data = empty_floats(packed_ptr[n])
    for j in prange(n):
        for s in range(size[j]):
            packed_indices[packed_ptr[j] + s] = indices[indptr[j] + s]
            packed_data[packed_ptr[j] + s] = data[indptr[j] + s]
    return packed_ptr, packed_indices, packed_data


def cotmatrix_fast(V, F):
    """:func:`cotmatrix_kernel`'s arrays, the weights and the column sort in parallel."""
    indptr, indices, data = cot_columns(F, cot_weights(V, F), V.shape[0], parallel_blocks())
    return merge_columns_parallel(indptr, indices, data)


def cotmatrix(V, F) -> scipy.sparse.csc_matrix:
    r"""Libigl's cotangent Laplacian: negative semi-definite, :math:`(\cot\alpha+\cot\beta)/2`.

    .. math::

        L_{ij} = \tfrac12 (\cot\alpha_{ij} + \cot\beta_{ij}) \quad (i \ne j), \qquad
        L_{ii} = -\sum_{j \ne i} L_{ij},

    with :math:`\alpha_{ij}, \beta_{ij}` the angles opposite the edge ``ij`` (one on a boundary
    edge). ``L @ V`` is twice the area-weighted mean-curvature normal, pointing *inwards* on a
    sphere; meshcurv's :func:`meshcurv.cotangent_laplacian` returns the same matrix.

    Parameters
    ----------
    V : (n, 3) array_like of float
    F : (m, 3) array_like of int

    Returns
    -------
    L : (n, n) scipy.sparse.csc_matrix of float64
        Sorted indices; an entry for every edge and for the diagonal of every vertex in a face.

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
    >>> from meshcurv.like import igl
    >>> s = icosphere(2)
    >>> L = igl.cotmatrix(s.vertices, s.faces)
    >>> bool(abs(L.sum(axis=1)).max() < 1e-12)
    True
    """
    V, F = checked_arrays(V, F)
    with threads_for(V.shape[0]):
        indptr, indices, data = cotmatrix_fast(V, F)
    return scipy.sparse.csc_matrix((data, indices, indptr), shape=(V.shape[0], V.shape[0]))


@kernel
def voronoi_mass_kernel(V, F):
    r"""Meyer et al.'s mixed Voronoi area of every vertex, libigl's Voronoi mass.

    .. math::

        M_p \mathrel{+}= \begin{cases}
          \tfrac18 (|pr|^2 \cot q + |pq|^2 \cot r) & \text{no obtuse corner} \\
          \tfrac12 A & \text{the corner at } p \text{ is obtuse} \\
          \tfrac14 A & \text{another corner is obtuse,}
        \end{cases}

    a corner being obtuse when its cosine is negative. Faces of zero area add nothing.
    """
    M = np.zeros(V.shape[0])
    for f in range(F.shape[0]):
        p, q, r = F[f, 0], F[f, 1], F[f, 2]
        e0x, e0y, e0z, e1x, e1y, e1z, e2x, e2y, e2z = face_edges(V, p, q, r)  # pq, qr, rp
        cx, cy, cz = cross(e0x, e0y, e0z, e2x, e2y, e2z)
        twice_area = math.sqrt(cx * cx + cy * cy + cz * cz)
        if not twice_area > 0.0:
            continue
        area = 0.5 * twice_area
        dot_p = -(e0x * e2x + e0y * e2y + e0z * e2z)
        dot_q = -(e0x * e1x + e0y * e1y + e0z * e1z)
        dot_r = -(e1x * e2x + e1y * e2y + e1z * e2z)
        if dot_p < 0.0:
            M[p] += 0.5 * area
            M[q] += 0.25 * area
            M[r] += 0.25 * area
        elif dot_q < 0.0:
            M[p] += 0.25 * area
            M[q] += 0.5 * area
            M[r] += 0.25 * area
        elif dot_r < 0.0:
            M[p] += 0.25 * area
            M[q] += 0.25 * area
            M[r] += 0.5 * area
        else:  # cot = dot / (2 A); |pr|^2 cot q + |pq|^2 cot r, and so on
            pq = e0x * e0x + e0y * e0y + e0z * e0z
            qr = e1x * e1x + e1y * e1y + e1z * e1z
            rp = e2x * e2x + e2y * e2y + e2z * e2z
            scale = 1.0 / (8.0 * twice_area)
            M[p] += (rp * dot_q + pq * dot_r) * scale
            M[q] += (pq * dot_r + qr * dot_p) * scale
            M[r] += (qr * dot_p + rp * dot_q) * scale
    return M


@kernel
def face_areas(V, F):
    """Area of every face, ``|(q - p) x (r - p)| / 2``."""
    A = np.empty(F.shape[0])
    for f in range(F.shape[0]):
        p, q, r = F[f, 0], F[f, 1], F[f, 2]
        cx, cy, cz = corner_cross(V, p, q, r)
        A[f] = 0.5 * math.sqrt(cx * cx + cy * cy + cz * cz)
    return A


def _mass_type(type) -> int:
    value = getattr(type, "value", type)
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(
            "type must be one of MASSMATRIX_TYPE_BARYCENTRIC, MASSMATRIX_TYPE_VORONOI, "
            f"MASSMATRIX_TYPE_FULL, MASSMATRIX_TYPE_DEFAULT (or igl's own); got {type!r}"
        )
    if int(value) not in (0, 1, 2, 3):
        raise ValueError(
            f"type must be 0 (barycentric), 1 (Voronoi), 2 (full) or 3 (default = Voronoi); "
            f"got {int(value)}"
        )
    return int(value)


def massmatrix(V, F, type=MASSMATRIX_TYPE_VORONOI) -> scipy.sparse.csc_matrix:
    r"""Libigl's mass matrix; by default the diagonal Voronoi (mixed-area) mass.

    ``MASSMATRIX_TYPE_VORONOI`` (and ``DEFAULT``): :math:`M_{ii}` is the mixed Voronoi area of
    Meyer et al. (2003, section 3.3) (:func:`voronoi_mass_kernel`), the same as
    :func:`meshcurv.mixed_area`. ``BARYCENTRIC``: a third of each incident face's area.
    ``FULL``: the linear finite-element mass, :math:`A/6` on the diagonal and :math:`A/12` off it,
    per face. libigl's own enum values (``igl.MASSMATRIX_TYPE_VORONOI``) are accepted too.

    Parameters
    ----------
    V : (n, 3) array_like of float
    F : (m, 3) array_like of int
    type : int, default MASSMATRIX_TYPE_VORONOI

    Returns
    -------
    M : (k, k) scipy.sparse.csc_matrix of float64
        ``k = F.max() + 1``, as in libigl: vertices after the last one that a face uses have no
        row (``cotmatrix`` and ``gaussian_curvature`` have one per vertex).

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
    >>> from meshcurv.like import igl
    >>> s = icosphere(3)
    >>> M = igl.massmatrix(s.vertices, s.faces)
    >>> round(float(M.sum()), 3)   # the area of the polyhedron, a little below 4 pi
    12.506
    """
    kind = _mass_type(type)
    V, F = checked_arrays(V, F)
    n = int(F.max()) + 1  # libigl sizes the mass matrix by the largest index in F
    if kind in (MASSMATRIX_TYPE_VORONOI, MASSMATRIX_TYPE_DEFAULT):
        diag = voronoi_mass_kernel(V, F)[:n]
    elif kind == MASSMATRIX_TYPE_BARYCENTRIC:
        diag = np.bincount(F.ravel(), np.repeat(face_areas(V, F) / 3.0, 3), minlength=n)
    else:
        A = face_areas(V, F)
        rows = np.concatenate([F[:, [0, 1, 2, 0, 1, 1, 2, 2, 0]].ravel()])
        cols = np.concatenate([F[:, [0, 1, 2, 1, 0, 2, 1, 0, 2]].ravel()])
        w = np.repeat(A[:, None] * np.array([[1 / 6] * 3 + [1 / 12] * 6]), 1, axis=0).ravel()
        indptr, indices, data = triplets_to_csc(rows, cols, w, n)
        return scipy.sparse.csc_matrix((data, indices, indptr), shape=(n, n))
    return scipy.sparse.csc_matrix(
        (diag, np.arange(n, dtype=np.int64), np.arange(n + 1, dtype=np.int64)), shape=(n, n)
    )


# --- principal curvature: libigl's quadric fit ---------------------------------------------------


@kernel
def area_weighted_normals(V, F):
    """Libigl's default vertex normals: normalise(sum of the faces' ``(q - p) x (r - p)``)."""
    N = np.zeros((V.shape[0], 3))
    for f in range(F.shape[0]):
        p, q, r = F[f, 0], F[f, 1], F[f, 2]
        cx, cy, cz = corner_cross(V, p, q, r)
        for v in (p, q, r):
            N[v, 0] += cx
            N[v, 1] += cy
            N[v, 2] += cz
    for v in range(V.shape[0]):
        length = math.sqrt(N[v, 0] ** 2 + N[v, 1] ** 2 + N[v, 2] ** 2)
        if length > 0.0:
            N[v, 0] /= length
            N[v, 1] /= length
            N[v, 2] /= length
    return N


@kernel
def mean_half_edge_length(V, F):
    """Mean of ``|p_{c+1} - p_c|`` over the three edges of every face (shared edges twice)."""
    total = 0.0
    for f in range(F.shape[0]):
        for c in range(3):
            a = F[f, c]
            b = F[f, (c + 1) % 3]
            total += distance(V, a, b)
    return total / (3 * F.shape[0])


@kernel
def k_ring(v, rings, vv_indptr, vv_indices, stamp, mark, queue, depth):
    """The vertices within ``rings`` edges of ``v``, in breadth-first order (``v`` first).

    Neighbours are visited in increasing index order; ``stamp[w] == mark`` marks ``w`` as seen
    (``mark`` must be new for every search). Returns the number of vertices written to
    ``queue``, or -1 if ``queue`` (and ``depth``, of the same length) is too short.
    """
    capacity = queue.shape[0]
    queue[0] = v
    depth[0] = 0
    stamp[v] = mark
    head = 0
    size = 1
    while head < size:
        w = queue[head]
        d = depth[head]
        head += 1
        if d < rings:
            for p in range(vv_indptr[w], vv_indptr[w + 1]):
                u = vv_indices[p]
                if stamp[u] != mark:
                    if size == capacity:
                        return -1
                    stamp[u] = mark
                    queue[size] = u
                    depth[size] = d + 1
                    size += 1
    return size


@kernel
def ball(v, radius, min_count, V, vv_indptr, vv_indices, stamp, mark, queue, extra, extra_dist):
    """Libigl's sphere neighbourhood of ``v``: connected vertices closer than ``radius``.

    Breadth-first from ``v`` through vertices at distance ``< radius`` from ``v``. While fewer
    than ``min_count`` vertices have been taken, the farther ones met are kept as candidates;
    if the ball ends with fewer than ``min_count``, the nearest candidates are added one by one
    (each added vertex offering its unseen neighbours as new candidates) until there are
    ``min_count``. Returns the number of vertices written to ``queue``, or -1 if ``queue`` or
    ``extra`` (and ``extra_dist``, as long as ``extra``) is too short.
    """
    capacity = queue.shape[0]
    extra_capacity = extra.shape[0]
    queue[0] = v
    stamp[v] = mark
    head = 0
    size = 1
    n_extra = 0
    while head < size:
        w = queue[head]
        head += 1
        for p in range(vv_indptr[w], vv_indptr[w + 1]):
            u = vv_indices[p]
            if stamp[u] == mark:
                continue
            stamp[u] = mark
            dist = distance(V, v, u)
            if dist < radius:
                if size == capacity:
                    return -1
                queue[size] = u
                size += 1
            elif head < min_count:
                if n_extra == extra_capacity:
                    return -1
                extra[n_extra] = u
                extra_dist[n_extra] = dist
                n_extra += 1
    while n_extra > 0 and size < min_count:
        best = 0
        for e in range(1, n_extra):
            if extra_dist[e] < extra_dist[best]:
                best = e
        w = extra[best]
        n_extra -= 1
        extra[best] = extra[n_extra]
        extra_dist[best] = extra_dist[n_extra]
        if size == capacity:
            return -1
        queue[size] = w
        size += 1
        for p in range(vv_indptr[w], vv_indptr[w + 1]):
            u = vv_indices[p]
            if stamp[u] != mark:
                if n_extra == extra_capacity:
                    return -1
                stamp[u] = mark
                extra[n_extra] = u
                extra_dist[n_extra] = distance(V, v, u)
                n_extra += 1
    return size


@kernel
def _hypot(x, y):
    """``hypot(|x|, |y|)`` as Eigen computes it: ``p sqrt(1 + (q/p)^2)``, ``p = max``."""
    x = abs(x)
    y = abs(y)
    p = max(x, y)
    if p == 0.0:
        return 0.0
    q = min(x, y) / p
    return p * math.sqrt(1.0 + q * q)


@kernel
def _givens(p, q):
    """Eigen's real Givens rotation ``(c, s)`` that zeroes ``q`` against ``p``."""
    if q == 0.0:
        return (-1.0 if p < 0.0 else 1.0), 0.0
    if p == 0.0:
        return 0.0, (1.0 if q < 0.0 else -1.0)
    if abs(p) > abs(q):
        t = q / p
        u = math.sqrt(1.0 + t * t)
        if p < 0.0:
            u = -u
        c = 1.0 / u
        return c, -t * c
    t = p / q
    u = math.sqrt(1.0 + t * t)
    if q < 0.0:
        u = -u
    s = -1.0 / u
    return -t * s, s


@kernel
def symmetric_eigen_2x2(a00, a10, a11):
    """Eigenvalues (ascending) and eigenvectors of a symmetric 2x2 matrix, as Eigen finds them.

    Eigen's ``SelfAdjointEigenSolver`` on a 2x2 matrix: scale by the largest ``|entry|`` of the
    lower triangle, implicit symmetric QR steps with the Wilkinson shift until the off-diagonal
    entry is negligible, sort ascending. Reproducing its steps reproduces the *signs* of its
    eigenvectors, which libigl's principal directions inherit.

    Returns
    -------
    l0, l1, q00, q10, q01, q11 : float
        Eigenvalues ``l0 <= l1`` and the eigenvector matrix (columns ``(q00, q10)``, ``(q01,
        q11)``).
    """
    scale = max(abs(a00), abs(a10), abs(a11))
    if scale == 0.0:
        scale = 1.0
    d0 = a00 / scale
    d1 = a11 / scale
    e = a10 / scale
    q00, q10, q01, q11 = 1.0, 0.0, 0.0, 1.0
    tiny = 2.2250738585072014e-308
    precision_inv = 1.0 / 2.220446049250313e-16
    for _ in range(60):
        if abs(e) < tiny:
            e = 0.0
        else:
            scaled = precision_inv * e
            if scaled * scaled <= abs(d0) + abs(d1):
                e = 0.0
        if e == 0.0:
            break
        td = (d0 - d1) * 0.5
        mu = d1
        if td == 0.0:
            mu -= abs(e)
        else:  # e * e cannot underflow here: the matrix is scaled to entries of at most 1
            h = _hypot(td, e)
            mu -= e * e / (td + (h if td > 0.0 else -h))
        c, s = _givens(d0 - mu, e)
        sdk = s * d0 + c * e
        dkp1 = s * e + c * d1
        d0 = c * (c * d0 - s * e) - s * (c * e - s * d1)
        d1 = s * sdk + c * dkp1
        e = c * sdk - s * dkp1
        # Q = Q G: columns x, y -> c x - s y, s x + c y
        q00, q01 = c * q00 - s * q01, s * q00 + c * q01
        q10, q11 = c * q10 - s * q11, s * q10 + c * q11
    if d1 < d0:
        d0, d1 = d1, d0
        q00, q01 = q01, q00
        q10, q11 = q11, q10
    return d0 * scale, d1 * scale, q00, q10, q01, q11


@kernel
def _normalized(x, y, z):
    """``(x, y, z)`` divided by its length; unchanged when the length is 0 (as in Eigen)."""
    sq = x * x + y * y + z * z
    if sq > 0.0:
        length = math.sqrt(sq)
        return x / length, y / length, z / length
    return x, y, z


@kernel
def fit_quadric(points, count, work):
    r"""Least-squares :math:`z = a u^2 + b uv + c v^2 + d u + e v` through ``points[:count]``.

    Householder QR of the ``count x 5`` system in coordinates divided by the largest
    ``|u|, |v|`` (so that the five columns have comparable size); its error grows with the
    condition number, not with its square as the normal equations' would. When a diagonal entry
    of ``R`` is below ``1e-10`` times the largest (the points hardly determine the quadric),
    the minimum-norm least-squares solution of the unscaled system with the singular-value
    cut-off of libigl's ``JacobiSVD`` (5 machine epsilons relative) is used instead.
    ``work`` is scratch of at least ``(count, 6)``.
    """
    s = 0.0
    for t in range(count):
        s = max(s, abs(points[t, 0]), abs(points[t, 1]))
    if s == 0.0:
        s = 1.0
    for t in range(count):
        u = points[t, 0] / s
        v = points[t, 1] / s
        work[t, 0] = u * u
        work[t, 1] = u * v
        work[t, 2] = v * v
        work[t, 3] = u
        work[t, 4] = v
        work[t, 5] = points[t, 2] / s
    largest = 0.0
    smallest = np.inf
    for k in range(5):
        norm = 0.0
        for t in range(k, count):
            norm += work[t, k] * work[t, k]
        norm = math.sqrt(norm)
        alpha = -norm if work[k, k] > 0.0 else norm
        work[k, k] -= alpha  # the Householder vector is work[k:, k]
        vv = 0.0
        for t in range(k, count):
            vv += work[t, k] * work[t, k]
        if vv > 0.0:
            for j in range(k + 1, 6):
                dot = 0.0
                for t in range(k, count):
                    dot += work[t, k] * work[t, j]
                factor = 2.0 * dot / vv
                for t in range(k, count):
                    work[t, j] -= factor * work[t, k]
        work[k, k] = alpha
        largest = max(largest, abs(alpha))
        smallest = min(smallest, abs(alpha))
    if smallest > 1e-10 * largest:
        sol = np.empty(5)
        for a in range(4, -1, -1):
            acc = work[a, 5]
            for b in range(a + 1, 5):
                acc -= work[a, b] * sol[b]
            sol[a] = acc / work[a, a]
        return sol[0] / s, sol[1] / s, sol[2] / s, sol[3], sol[4]
    A = np.empty((count, 5))
    z = np.empty(count)
    for t in range(count):
        u = points[t, 0]
        v = points[t, 1]
        A[t, 0] = u * u
        A[t, 1] = u * v
        A[t, 2] = v * v
        A[t, 3] = u
        A[t, 4] = v
        z[t] = points[t, 2]
    sol = np.linalg.lstsq(A, z, 5 * 2.220446049250313e-16)[0]
    return sol[0], sol[1], sol[2], sol[3], sol[4]


@kernel
def principal_at(i, V, hood, count, normals, vv_indptr, vv_indices, points, work, out1, out2):
    r"""Libigl's principal curvatures at vertex ``i`` from its neighbourhood ``hood[:count]``.

    1. Keep only the vertices whose normal makes an acute angle with ``n_i`` if at least six
       remain and some were dropped.
    2. Frame: ``x`` = the first (lowest-index) neighbour projected onto the tangent plane of
       ``n_i``, ``y = n_i x x``; the neighbourhood in local coordinates ``(u, v, w)``.
    3. Fit :math:`w = a u^2 + b uv + c v^2 + d u + e v` (:func:`fit_quadric`).
    4. With :math:`E = 1 + d^2, F = de, G = 1 + e^2`, :math:`\nu_3 = 1/\sqrt{1 + d^2 + e^2}`,
       :math:`L = 2a\nu_3, M = b\nu_3, N = 2c\nu_3`, the symmetric matrix

       .. math:: S = \frac{1}{EG - F^2}
                 \begin{pmatrix} LG - MF & ME - LF \\ ME - LF & NE - MF \end{pmatrix}

       (libigl's symmetrised Weingarten map); the curvatures are minus its eigenvalues
       (:func:`symmetric_eigen_2x2`), the larger first, each direction the eigenvector in
       ``(x, y)`` multiplied by its curvature and normalised (so it flips with the sign of the
       curvature and is zero where the curvature is 0).

    Returns ``(k_max, k_min)`` and writes the directions into ``out1``, ``out2``;
    ``points`` and ``work`` (as many rows as ``points``, 6 columns) are scratch arrays.
    """
    nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
    kept = 0
    for t in range(count):
        w = hood[t]
        if normals[w, 0] * nx + normals[w, 1] * ny + normals[w, 2] * nz > 0.0:
            kept += 1
    if kept >= 6 and kept < count:
        k = 0
        for t in range(count):
            w = hood[t]
            if normals[w, 0] * nx + normals[w, 1] * ny + normals[w, 2] * nz > 0.0:
                hood[k] = w
                k += 1
        count = kept
    nx, ny, nz = _normalized(nx, ny, nz)
    first = vv_indices[vv_indptr[i]]
    px = V[first, 0] - V[i, 0]
    py = V[first, 1] - V[i, 1]
    pz = V[first, 2] - V[i, 2]
    along = px * nx + py * ny + pz * nz
    xx, xy, xz = _normalized(px - nx * along, py - ny * along, pz - nz * along)
    yx, yy, yz = _normalized(ny * xz - nz * xy, nz * xx - nx * xz, nx * xy - ny * xx)
    for t in range(count):
        w = hood[t]
        dx = V[w, 0] - V[i, 0]
        dy = V[w, 1] - V[i, 1]
        dz = V[w, 2] - V[i, 2]
        points[t, 0] = dx * xx + dy * xy + dz * xz
        points[t, 1] = dx * yx + dy * yy + dz * yz
        points[t, 2] = dx * nx + dy * ny + dz * nz
    a, b, c, d, e = fit_quadric(points, count, work)
    E = 1.0 + d * d
    Fc = d * e
    G = 1.0 + e * e
    n3 = 1.0 / math.sqrt(d * d + e * e + 1.0)
    L = 2.0 * a * n3
    M = b * n3
    N = 2.0 * c * n3
    det = E * G - Fc * Fc
    s00 = (L * G - M * Fc) / det
    s10 = (M * E - L * Fc) / det
    s11 = (N * E - M * Fc) / det
    l0, l1, q00, q10, q01, q11 = symmetric_eigen_2x2(s00, s10, s11)
    k0 = -l0
    k1 = -l1
    g0 = _normalized(xx * q00 + yx * q10, xy * q00 + yy * q10, xz * q00 + yz * q10)
    g1 = _normalized(xx * q01 + yx * q11, xy * q01 + yy * q11, xz * q01 + yz * q11)
    d0 = _normalized(g0[0] * k0, g0[1] * k0, g0[2] * k0)
    d1 = _normalized(g1[0] * k1, g1[1] * k1, g1[2] * k1)
    if k0 > k1:
        big, small, kbig, ksmall = d0, d1, k0, k1
    else:
        big, small, kbig, ksmall = d1, d0, k1, k0
    for r in range(3):
        out1[r] = big[r]
        out2[r] = small[r]
    return kbig, ksmall


@parallel_kernel
def principal_curvature_kernel(V, normals, vv_indptr, vv_indices, use_ring, rings, radius, blocks):
    """Libigl's ``principal_curvature`` at every vertex (see :func:`principal_at`).

    The vertices are split into ``blocks`` contiguous blocks; each block owns its scratch
    arrays (``stamp`` marks the vertices seen by the current search).

    Returns
    -------
    PD1, PD2 : (n, 3) float64
    PV1, PV2 : (n,) float64
    bad : (n,) bool
        Fewer than six vertices in the neighbourhood, or non-orthogonal directions.
    """
    n = V.shape[0]
    PD1 = np.zeros((n, 3))
    PD2 = np.zeros((n, 3))
    PV1 = np.zeros(n)
    PV2 = np.zeros(n)
    bad = np.zeros(n, np.bool_)
    size = (n + blocks - 1) // blocks
    for blk in prange(blocks):
        stamp = np.full(n, -1, np.int64)
        queue = np.empty(256, np.int64)
        depth = np.empty(256, np.int64)
        extra = np.empty(64, np.int64)
        extra_dist = np.empty(64, np.float64)
        points = np.empty((256, 3))
        out1 = np.empty(3)
        out2 = np.empty(3)
        work = np.empty((256, 6))
        mark = -1
        for i in range(blk * size, min(n, (blk + 1) * size)):
            count = -1
            while count < 0:  # a longer buffer and a new search when the neighbourhood overflows
                mark += 1
                if use_ring:
                    count = k_ring(i, rings, vv_indptr, vv_indices, stamp, mark, queue, depth)
                else:
                    count = ball(
                        i, radius, MIN_NEIGHBOURHOOD, V, vv_indptr, vv_indices, stamp, mark,
                        queue, extra, extra_dist,
                    )  # fmt: skip
                if count < 0:
                    queue = np.empty(2 * queue.shape[0], np.int64)
                    depth = np.empty(queue.shape[0], np.int64)
                    extra = np.empty(2 * extra.shape[0], np.int64)
                    extra_dist = np.empty(extra.shape[0], np.float64)
            if count < MIN_NEIGHBOURHOOD:
                bad[i] = True
                continue
            if points.shape[0] < count:
                points = np.empty((2 * count, 3))
                work = np.empty((2 * count, 6))
            k_big, k_small = principal_at(
                i, V, queue, count, normals, vv_indptr, vv_indices, points, work, out1, out2
            )
            if (
                np.isnan(out1[0]) or np.isnan(out1[1]) or np.isnan(out1[2])
                or np.isnan(out2[0]) or np.isnan(out2[1]) or np.isnan(out2[2])
            ):  # fmt: skip
                out1[:] = 0.0
                out2[:] = 0.0
            PV1[i] = k_big
            PV2[i] = k_small
            if out1[0] * out2[0] + out1[1] * out2[1] + out1[2] * out2[2] > 1e-5:
                bad[i] = True
                continue
            for r in range(3):
                PD1[i, r] = out1[r]
                PD2[i, r] = out2[r]
    return PD1, PD2, PV1, PV2, bad


def principal_curvature(
    V, F, radius: int = 5, useKring: bool = True
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[int]]:
    r"""Libigl's principal curvatures: a quadric fitted over a k-ring or a ball around each vertex.

    Reproduces ``igl.principal_curvature`` of libigl 2.6 step by step (:func:`principal_at`):
    the neighbourhood is the ``radius``-ring (``useKring=True``) or the vertices connected to
    ``v`` within ``radius`` times the mean edge length (``useKring=False``, at least six,
    nearest first); normals are libigl's area-weighted vertex normals; the fit and the 2x2
    eigen-decomposition follow libigl's, including the signs of the directions. ``radius < 2``
    is raised to 2 (with a warning), as libigl does.

    Parameters
    ----------
    V : (n, 3) array_like of float
    F : (m, 3) array_like of int
    radius : int, default 5
        Rings (``useKring``) or multiples of the mean edge length (ball).
    useKring : bool, default True

    Returns
    -------
    PD1 : (n, 3) float64
        Direction of the larger curvature, unit length, multiplied by the sign of ``PV1``
        (zero where ``PV1 == 0`` and at bad vertices).
    PD2 : (n, 3) float64
        Direction of the smaller curvature, likewise signed by ``PV2``.
    PV1 : (n,) float64
        Larger principal curvature, ``PV1 >= PV2``; positive on a sphere wound outwards.
    PV2 : (n,) float64
        Smaller principal curvature.
    bad : list of int
        Vertices with fewer than six neighbourhood vertices (``PV1 = PV2 = 0`` there).

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
    >>> from meshcurv.like import igl
    >>> s = icosphere(3, radius=2.0)
    >>> PD1, PD2, PV1, PV2, bad = igl.principal_curvature(s.vertices, s.faces, 2)
    >>> bool(np.allclose(PV1, 0.5, atol=0.02)), bad
    (True, [])
    """
    if isinstance(radius, (bool, np.bool_)) or not isinstance(radius, (int, np.integer)):
        raise TypeError(f"radius must be an integer (rings, or mean edge lengths); got {radius!r}")
    if not isinstance(useKring, (bool, np.bool_)):
        raise TypeError(f"useKring must be True or False; got {useKring!r}")
    if radius < 2:
        warnings.warn(
            f"principal_curvature needs radius >= 2; got {radius}, using 2 (as libigl does)",
            UserWarning,
            stacklevel=2,
        )
        radius = 2
    V, F = checked_arrays(V, F)
    n = V.shape[0]
    adjacency = build_adjacency(F, n, ignore_unusable=False)
    normals = area_weighted_normals(V, F)
    scaled = float(radius) * mean_half_edge_length(V, F)
    blocks = 1 if n < 20_000 else min(n, 8 * max(1, numba.get_num_threads()))
    with threads_for(n):
        PD1, PD2, PV1, PV2, bad = principal_curvature_kernel(
            V, normals, adjacency.vv_indptr, adjacency.vv_indices, bool(useKring), int(radius),
            scaled, blocks,
        )  # fmt: skip
    return PD1, PD2, PV1, PV2, np.flatnonzero(bad).tolist()
