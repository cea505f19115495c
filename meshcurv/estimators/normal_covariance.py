r"""Principal directions and unsigned curvature magnitudes from the covariance of face normals.

Over the faces ``f`` of a neighbourhood of ``v`` (the faces at ``v`` for ``rings=1``; by default
a ball that grows with the mesh, see below; :mod:`meshcurv.estimators.neighbourhoods`) with
areas ``A_f``, unit normals ``n_f`` and centroids ``c_f``,
the normal covariance of the curvature-theory article ("Curvature on Surfaces:
Theoretical Foundations for Discrete Curvature on Triangle Meshes", section 5 of its estimators) is

.. math::

    \bar n = \frac{\sum_f A_f n_f}{\sum_f A_f}, \qquad
    C_v = \sum_f A_f (n_f - \bar n) \otimes (n_f - \bar n), \qquad
    P_v C_v P_v,\quad P_v = I - n_v \otimes n_v .

What it measures
----------------
The normals spread most in the direction in which the surface bends most, *whatever the sign*
of the bending. To first order ``n_f - \bar n \approx S (c_f - \bar c)`` (``S`` the shape
operator, ``\bar c`` the area-weighted mean centroid), so in the tangent plane

.. math::

    C = P C_v P \approx S M S, \qquad M = \sum_f A_f\, P(c_f - \bar c) \otimes P(c_f - \bar c).

``C`` alone gives the directions (eigenvectors of ``S^2``) but its size depends on how far the
faces are from ``v``, and on anisotropic meshes its eigenvectors lean towards the direction of
larger spread ``M``. This estimator therefore returns the positive semi-definite solution
``Q`` of ``Q M Q = C``,

.. math::

    Q_v = M^{-1/2} \bigl(M^{1/2} C M^{1/2}\bigr)^{1/2} M^{-1/2},

computed in closed form with the 2x2 square root
``sqrt(A) = (A + sqrt(det A) I) / sqrt(tr A + 2 sqrt(det A))``. When ``n_f - \bar n = S (c_f -
\bar c)`` holds exactly, ``Q = |S|``, the matrix absolute value of the shape operator (same
eigenvectors, eigenvalues ``|k1|, |k2|``). So :mod:`meshcurv.estimators` reports

* ``k1 >= k2 >= 0``: the magnitudes ``|k|`` of the principal curvature of larger and of smaller
  absolute value -- **not** the signed ``k1 >= k2`` of the other estimators (on the saddle
  ``z = (x^2 - y^2) / 2`` both are ``1`` at the origin; inside a bowl both are positive although
  the signed curvatures are negative);
* ``dir1``: the direction of the larger ``|k|``, ``dir2 = n x dir1``.

The directions are meaningful where ``|k|`` differs clearly between the two directions; where
``|k1| = |k2|`` (umbilics, and saddles with ``k1 = -k2``) they are arbitrary. The face
centroids must span the tangent plane: with ``m11, m12, m22`` the entries of ``M``, the spread
``(m11 m22 - m12^2) / (m11 + m22)^2`` must exceed :data:`.COVARIANCE_MIN_SPREAD` (scale-free),
otherwise the vertex gets NaN (``FIT_FALLBACK``).

Default neighbourhood: a ball that grows with the mesh
------------------------------------------------------
``Q = |S|`` needs more than ``n_f - \bar n \approx S (c_f - \bar c)``: where the surface is a
saddle (``S`` indefinite) the positive solution of ``Q M Q = S M S`` is ``|S|`` only if ``M``
is isotropic (or shares the eigenvectors of ``S``); otherwise it is another matrix, whatever the
resolution. A k-ring is as anisotropic as the triangulation, so the k-ring estimate does not
converge on the saddle-shaped inner half of a torus (measured on tori of 1152 and 4608
vertices: one ring 0.28 -> 0.27 (RMS, relative), three rings 0.23 -> 0.23; on the jittered torus
0.45 -> 0.45). The faces of a Euclidean ball have ``M`` isotropic up to ``O(h / r)``, and the
bias of the first-order relation grows as ``r``, so with neither ``rings`` nor ``radius`` the
neighbourhood is the ball of radius ``r = 0.25 h n^{1/4}`` (``h`` the mean edge length, ``n``
the vertex count; :func:`.default_neighbourhood`), which grows in edges and
shrinks in length as ``sqrt(h L)`` with ``L ~ h sqrt(n)``: 1.5 h at 1152 vertices, 4.4 h at
100k. Measured on the same tori: regular 0.058 -> 0.029, alternating diagonals 0.060 ->
0.030, jittered 0.075 -> 0.039 (``docs/accuracy.md``). A ball keeps the same size in length
where the mesh is finer, so on meshes whose edge length varies much the one-ring
(``rings=1``) can be more accurate: on the ellipsoid (3, 2, 1) of ``docs/accuracy.md``, a
stretched icosphere whose edges are shortest near the ends of its long axis, where it is most
curved, the one-ring gives 0.036 -> 0.019, the default ball 0.16 -> 0.092. The faces of each
vertex's ball are gathered per vertex (:func:`normal_covariance_patch_kernel`, no
neighbourhood table): at 100k vertices the default call took 2.2 times the time of the jet's
default call (one thread).

References
----------
Principal component analysis of normals for curvature directions: J. Berkmann, T. Caelli,
"Computation of surface geometry and segmentation using covariance techniques", IEEE TPAMI 16(11),
1994. doi:10.1109/34.334391
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel, parallel_kernel, prange
from ..config import COVARIANCE_MIN_SPREAD
from ..stages.normals import tangent_frame
from .neighbourhoods import gather_face_patch


@kernel
def sqrt_psd_2x2(a11, a12, a22):
    """Square root of the symmetric positive semi-definite 2x2 matrix ``[[a11, a12], [a12, a22]]``.

    ``sqrt(A) = (A + s I) / t`` with ``s = sqrt(det A)``, ``t = sqrt(tr A + 2 s)``
    (Cayley-Hamilton);
    0 for the zero matrix. Small negative determinants from rounding are clipped to 0.
    """
    s = math.sqrt(max(a11 * a22 - a12 * a12, 0.0))
    t2 = a11 + a22 + 2.0 * s
    if not t2 > 0.0:
        return 0.0, 0.0, 0.0
    t = math.sqrt(t2)
    return (a11 + s) / t, a12 / t, (a22 + s) / t


@kernel
def face_centroids(V, F):
    """``(p_a + p_b + p_c) / 3`` of every face ``(a, b, c)``."""
    m = F.shape[0]
    out = np.empty((m, 3))
    for f in range(m):
        for d in range(3):
            out[f, d] = (V[F[f, 0], d] + V[F[f, 1], d] + V[F[f, 2], d]) / 3.0
    return out


@kernel
def sandwich_2x2(r11, r12, r22, c11, c12, c22):
    """``R C R`` of the symmetric 2x2 matrices ``R = [[r11, r12], [r12, r22]]`` and ``C``.

    Returns its entries ``(11, 12, 22)``.
    """
    x11 = r11 * (c11 * r11 + c12 * r12) + r12 * (c12 * r11 + c22 * r12)
    x12 = r11 * (c11 * r12 + c12 * r22) + r12 * (c12 * r12 + c22 * r22)
    x22 = r12 * (c11 * r12 + c12 * r22) + r22 * (c12 * r12 + c22 * r22)
    return x11, x12, x22


@kernel
def inverse_2x2(r11, r12, r22):
    """The inverse of the symmetric 2x2 matrix ``[[r11, r12], [r12, r22]]``: (11, 12, 22)."""
    det_r = r11 * r22 - r12 * r12
    return r22 / det_r, -r12 / det_r, r11 / det_r


@kernel
def first_usable_area(f_ids, start, stop, degenerate, areas):
    """The area of the first face of ``f_ids[start:stop]`` that is not degenerate; 0 if none."""
    for q in range(start, stop):
        f = f_ids[q]
        if not degenerate[f] and areas[f] > 0.0:
            return areas[f]
    return 0.0


@kernel
def tangent_moments(v, V, centroids, face_normals, areas, degenerate, f_ids, start, stop, a0, l0,
                    t1x, t1y, t1z, t2x, t2y, t2z):  # fmt: skip
    """Area-weighted central second moments in the tangent plane ``(t1, t2)`` at ``v``.

    Over the faces ``f_ids[start:stop]`` that are not degenerate: ``C`` of the tangential
    components of the face normals and ``M`` of the centroids taken from ``p_v``, with areas in
    units of ``a0`` and lengths in units of ``l0``. Returns ``(total, c11, c12, c22, m11, m12,
    m22)``, ``total`` the sum of the areas; the moments are 0 when ``total`` is not positive.
    """
    total = 0.0
    sum_nu = 0.0
    sum_nw = 0.0
    sum_cu = 0.0
    sum_cw = 0.0
    c11 = 0.0
    c12 = 0.0
    c22 = 0.0
    m11 = 0.0
    m12 = 0.0
    m22 = 0.0
    for q in range(start, stop):
        f = f_ids[q]
        if degenerate[f]:
            continue
        a = areas[f] / a0
        cx = (centroids[f, 0] - V[v, 0]) / l0
        cy = (centroids[f, 1] - V[v, 1]) / l0
        cz = (centroids[f, 2] - V[v, 2]) / l0
        fx, fy, fz = face_normals[f, 0], face_normals[f, 1], face_normals[f, 2]
        nu = fx * t1x + fy * t1y + fz * t1z
        nw = fx * t2x + fy * t2y + fz * t2z
        pu = cx * t1x + cy * t1y + cz * t1z
        pw = cx * t2x + cy * t2y + cz * t2z
        total += a
        sum_nu += a * nu
        sum_nw += a * nw
        sum_cu += a * pu
        sum_cw += a * pw
        c11 += a * nu * nu
        c12 += a * nu * nw
        c22 += a * nw * nw
        m11 += a * pu * pu
        m12 += a * pu * pw
        m22 += a * pw * pw
    if not total > 0.0:
        return total, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    # sum a (x - mean)(y - mean) = sum a x y - (sum a x)(sum a y) / sum a; the tangential
    # normal components and the centroids from p_v are small, so little cancels
    c11 -= sum_nu * sum_nu / total
    c12 -= sum_nu * sum_nw / total
    c22 -= sum_nw * sum_nw / total
    m11 -= sum_cu * sum_cu / total
    m12 -= sum_cu * sum_cw / total
    m22 -= sum_cw * sum_cw / total
    return total, c11, c12, c22, m11, m12, m22


@kernel
def normal_shape_tensor(c11, c12, c22, m11, m12, m22):
    """``Q = R^-1 (R C R)^(1/2) R^-1`` with ``R = M^(1/2)``: entries (11, 12, 22)."""
    r11, r12, r22 = sqrt_psd_2x2(m11, m12, m22)
    x11, x12, x22 = sandwich_2x2(r11, r12, r22, c11, c12, c22)
    y11, y12, y22 = sqrt_psd_2x2(x11, x12, x22)
    i11, i12, i22 = inverse_2x2(r11, r12, r22)
    return sandwich_2x2(i11, i12, i22, y11, y12, y22)


@kernel
def normal_covariance_at(v, V, centroids, face_normals, areas, degenerate, normals, f_ids, start,
                         stop, tensor):  # fmt: skip
    """``tensor[v] = Q_v`` from the faces ``f_ids[start:stop]`` (NaN where undefined)."""
    nx, ny, nz = normals[v, 0], normals[v, 1], normals[v, 2]
    tensor[v, 0] = np.nan
    tensor[v, 1] = np.nan
    tensor[v, 2] = np.nan
    if not (math.isfinite(nx) and math.isfinite(ny) and math.isfinite(nz)):
        return
    t1x, t1y, t1z, t2x, t2y, t2z = tangent_frame(nx, ny, nz)
    # units: areas in units of the first usable face's area a0, lengths in l0 = sqrt(a0). The
    # moments are then of order one whatever the mesh's scale (in the mesh's units C M C would
    # grow as scale^12 and overflow at 2^100, underflow at 2^-120), and the result, Q / l0,
    # scales exactly by powers of two.
    a0 = first_usable_area(f_ids, start, stop, degenerate, areas)
    if not a0 > 0.0:
        return
    l0 = math.sqrt(a0)
    total, c11, c12, c22, m11, m12, m22 = tangent_moments(
        v, V, centroids, face_normals, areas, degenerate, f_ids, start, stop, a0, l0,
        t1x, t1y, t1z, t2x, t2y, t2z,
    )  # fmt: skip
    if not total > 0.0:
        return
    trace = m11 + m22
    det = m11 * m22 - m12 * m12
    if not (trace > 0.0 and det / (trace * trace) > COVARIANCE_MIN_SPREAD):
        return
    q11, q12, q22 = normal_shape_tensor(c11, c12, c22, m11, m12, m22)
    tensor[v, 0] = q11 / l0
    tensor[v, 1] = q12 / l0
    tensor[v, 2] = q22 / l0


@parallel_kernel
def normal_covariance_tensor_kernel(
    V, F, face_normals, areas, degenerate, normals, nf_indptr, nf_indices
):
    """Unsigned curvature tensor ``Q_v`` (``Q M Q = P C_v P``) from the normal covariance.

    Parameters
    ----------
    V : (n, 3) float64
    F : (m, 3) int64
    face_normals : (m, 3) float64
    areas : (m,) float64
    degenerate : (m,) bool
    normals : (n, 3) float64
        Vertex normals (define ``P_v`` and the frame).
    nf_indptr, nf_indices : CSR vertex -> neighbourhood faces.

    Returns
    -------
    tensor : (n, 3) float64
        ``(q11, q12, q22)`` of ``Q_v`` in the frame ``(t1, t2)``; NaN where the normal is
        undefined or the face centroids do not span the tangent plane.
    """
    n = normals.shape[0]
    tensor = np.empty((n, 3))
    centroids = face_centroids(V, F)
    for v in prange(n):
        normal_covariance_at(
            v, V, centroids, face_normals, areas, degenerate, normals, nf_indices, nf_indptr[v],
            nf_indptr[v + 1], tensor,
        )  # fmt: skip
    return tensor


@kernel
def normal_covariance_block(V, centroids, face_normals, areas, degenerate, normals, vv_indptr,
                            vv_indices, vf_indptr, vf_indices, rings, radius, start, stop,
                            tensor):  # fmt: skip
    """Tensors of the vertices ``start <= v < stop``, each gathering its own faces."""
    n = normals.shape[0]
    vstamp = np.zeros(n, np.int64)
    fstamp = np.zeros(centroids.shape[0], np.int64)
    vbuf = np.empty(n, np.int64)
    fbuf = np.empty(64, np.int64)
    for v in range(start, stop):
        fbuf, count = gather_face_patch(
            v, V, vv_indptr, vv_indices, vf_indptr, vf_indices, rings, radius, vstamp, fstamp,
            vbuf, fbuf,
        )  # fmt: skip
        normal_covariance_at(
            v, V, centroids, face_normals, areas, degenerate, normals, fbuf, 0, count, tensor
        )


@parallel_kernel
def normal_covariance_patch_kernel(V, F, face_normals, areas, degenerate, normals, vv_indptr,
                                   vv_indices, vf_indptr, vf_indices, rings, radius,
                                   n_chunks):  # fmt: skip
    """:func:`normal_covariance_tensor_kernel` with per-vertex patches (no neighbourhood table).

    ``rings``/``radius`` as in :func:`~meshcurv.estimators.neighbourhoods.gather_face_patch`
    (``radius > 0``: the ball); ``n_chunks`` blocks of vertices run in parallel, each with its
    own stamp arrays. Same faces in the same order as the tables of
    :func:`~meshcurv.estimators.neighbourhoods.face_neighbourhood`, so the same values.
    """
    n = normals.shape[0]
    tensor = np.empty((n, 3))
    centroids = face_centroids(V, F)
    block = (n + n_chunks - 1) // n_chunks
    for chunk in prange(n_chunks):
        normal_covariance_block(
            V, centroids, face_normals, areas, degenerate, normals, vv_indptr, vv_indices,
            vf_indptr, vf_indices, rings, radius, chunk * block, min(n, (chunk + 1) * block),
            tensor,
        )  # fmt: skip
    return tensor
