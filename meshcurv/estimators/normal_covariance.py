r"""Principal directions and unsigned curvature magnitudes from the covariance of face normals.

Over the faces ``f`` of a neighbourhood of ``v`` (the faces at ``v`` for ``rings=1``; see
:mod:`meshcurv.estimators.neighbourhoods`) with areas ``A_f``, unit normals ``n_f`` and
centroids ``c_f``,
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
``(m11 m22 - m12^2) / (m11 + m22)^2`` must exceed :data:`COVARIANCE_MIN_SPREAD` (scale-free),
otherwise the vertex gets NaN (``FIT_FALLBACK``).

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
from ..normals import tangent_frame

#: Smallest normalised spread ``det M / (tr M)^2`` of the face centroids for which the estimate is
#: trusted (the isotropic maximum is 0.25).
COVARIANCE_MIN_SPREAD = 1e-8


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
    for v in prange(n):
        nx, ny, nz = normals[v, 0], normals[v, 1], normals[v, 2]
        tensor[v, 0] = np.nan
        tensor[v, 1] = np.nan
        tensor[v, 2] = np.nan
        if not (math.isfinite(nx) and math.isfinite(ny) and math.isfinite(nz)):
            continue
        t1x, t1y, t1z, t2x, t2y, t2z = tangent_frame(nx, ny, nz)
        total = 0.0
        # area-weighted means of the normal and of the centroid, in the tangent plane (u, w)
        mean_nu = 0.0
        mean_nw = 0.0
        mean_cu = 0.0
        mean_cw = 0.0
        for q in range(nf_indptr[v], nf_indptr[v + 1]):
            f = nf_indices[q]
            if degenerate[f]:
                continue
            a = areas[f]
            cx = (V[F[f, 0], 0] + V[F[f, 1], 0] + V[F[f, 2], 0]) / 3.0 - V[v, 0]
            cy = (V[F[f, 0], 1] + V[F[f, 1], 1] + V[F[f, 2], 1]) / 3.0 - V[v, 1]
            cz = (V[F[f, 0], 2] + V[F[f, 1], 2] + V[F[f, 2], 2]) / 3.0 - V[v, 2]
            fx, fy, fz = face_normals[f, 0], face_normals[f, 1], face_normals[f, 2]
            total += a
            mean_nu += a * (fx * t1x + fy * t1y + fz * t1z)
            mean_nw += a * (fx * t2x + fy * t2y + fz * t2z)
            mean_cu += a * (cx * t1x + cy * t1y + cz * t1z)
            mean_cw += a * (cx * t2x + cy * t2y + cz * t2z)
        if not total > 0.0:
            continue
        mean_nu /= total
        mean_nw /= total
        mean_cu /= total
        mean_cw /= total
        c11 = 0.0
        c12 = 0.0
        c22 = 0.0
        m11 = 0.0
        m12 = 0.0
        m22 = 0.0
        for q in range(nf_indptr[v], nf_indptr[v + 1]):
            f = nf_indices[q]
            if degenerate[f]:
                continue
            a = areas[f]
            cx = (V[F[f, 0], 0] + V[F[f, 1], 0] + V[F[f, 2], 0]) / 3.0 - V[v, 0]
            cy = (V[F[f, 0], 1] + V[F[f, 1], 1] + V[F[f, 2], 1]) / 3.0 - V[v, 1]
            cz = (V[F[f, 0], 2] + V[F[f, 1], 2] + V[F[f, 2], 2]) / 3.0 - V[v, 2]
            fx, fy, fz = face_normals[f, 0], face_normals[f, 1], face_normals[f, 2]
            du = fx * t1x + fy * t1y + fz * t1z - mean_nu
            dw = fx * t2x + fy * t2y + fz * t2z - mean_nw
            pu = cx * t1x + cy * t1y + cz * t1z - mean_cu
            pw = cx * t2x + cy * t2y + cz * t2z - mean_cw
            c11 += a * du * du
            c12 += a * du * dw
            c22 += a * dw * dw
            m11 += a * pu * pu
            m12 += a * pu * pw
            m22 += a * pw * pw
        trace = m11 + m22
        det = m11 * m22 - m12 * m12
        if not (trace > 0.0 and det / (trace * trace) > COVARIANCE_MIN_SPREAD):
            continue
        # R = M^(1/2), X = R C R, Y = X^(1/2), Q = R^-1 Y R^-1
        r11, r12, r22 = sqrt_psd_2x2(m11, m12, m22)
        x11 = r11 * (c11 * r11 + c12 * r12) + r12 * (c12 * r11 + c22 * r12)
        x12 = r11 * (c11 * r12 + c12 * r22) + r12 * (c12 * r12 + c22 * r22)
        x22 = r12 * (c11 * r12 + c12 * r22) + r22 * (c12 * r12 + c22 * r22)
        y11, y12, y22 = sqrt_psd_2x2(x11, x12, x22)
        det_r = r11 * r22 - r12 * r12
        i11 = r22 / det_r
        i12 = -r12 / det_r
        i22 = r11 / det_r
        tensor[v, 0] = i11 * (y11 * i11 + y12 * i12) + i12 * (y12 * i11 + y22 * i12)
        tensor[v, 1] = i11 * (y11 * i12 + y12 * i22) + i12 * (y12 * i12 + y22 * i22)
        tensor[v, 2] = i12 * (y11 * i12 + y12 * i22) + i22 * (y12 * i12 + y22 * i22)
    return tensor
