r"""Principal curvatures from a least-squares quadric height function over a neighbourhood.

In the local frame ``(t1, t2, n)`` of vertex ``v`` (origin at ``p_v``), every neighbour ``j``
(the 2-ring by default, see :mod:`meshcurv.estimators.neighbourhoods`) gives a sample
``(x_j, y_j, z_j) = ((p_j - p_v) . t1, (p_j - p_v) . t2, (p_j - p_v) . n)`` of a height function,
fitted in the least-squares sense by

.. math::

    z = h(x, y) = a x^2 + b x y + c y^2 + d x + e y .

The linear terms let the fitted surface tilt away from the (estimated) vertex normal; there is
no constant term, so the surface passes through ``p_v``. The curvature of the graph of ``h``
at the origin follows from its fundamental forms (do Carmo, section 3-3):

.. math::

    E = 1 + d^2,\ F = d e,\ G = 1 + e^2,\ W = \sqrt{1 + d^2 + e^2},\qquad
    L = -\frac{2a}{W},\ M = -\frac{b}{W},\ N = -\frac{2c}{W},

    K = \frac{L N - M^2}{E G - F^2},\qquad H = \frac{E N - 2 F M + G L}{2 (E G - F^2)},\qquad
    k_{1,2} = H \pm \sqrt{H^2 - K} .

(The minus signs give the package's convention ``dn = S dp``: a sphere with outward normal,
whose height function bends *away* from ``n``, has ``k > 0``.) The principal direction of
``k1`` solves ``(II - k_1 I) x = 0`` in the parameter plane; it is returned projected on the
tangent plane of ``v``, and ``dir2 = n x dir1``.

The 5x5 normal equations are solved by Gaussian elimination with partial pivoting on
coordinates divided by the RMS neighbour distance, so the conditioning test
(:data:`QUADRIC_MIN_PIVOT`) does not depend on the scale of the mesh. Fewer than 5 neighbours,
or a neighbourhood that does not determine the quadric, gives NaN (``FIT_FALLBACK``).

This is the estimator of libigl's ``principal_curvature`` (which fits the same five-term
quadric over a k-ring, by default a larger one).

References
----------
F. Cazals, M. Pouget, "Estimating differential quantities using polynomial fitting of
osculating jets", Computer Aided Geometric Design 22(2), 2005, pp. 121-146.
doi:10.1016/j.cagd.2004.09.004 -- D. Panozzo, E. Puppo, L. Rocca, "Efficient multi-scale
curvature and crease estimation", GraVisMa 2010 (the quadric fit used by libigl).
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import parallel_kernel, prange
from ..normals import tangent_frame

#: Smallest pivot, relative to the largest diagonal entry of the scaled normal equations, for
#: which the quadric fit is trusted.
QUADRIC_MIN_PIVOT = 1e-10


@parallel_kernel
def quadric_tensor_kernel(V, normals, nb_indptr, nb_indices, n_chunks):
    """Fit ``z = a x^2 + b x y + c y^2 + d x + e y`` around every vertex; return its curvature.

    Parameters
    ----------
    V : (n, 3) float64
    normals : (n, 3) float64
    nb_indptr, nb_indices : CSR vertex -> neighbourhood vertices (the vertex itself is skipped).
    n_chunks : int
        Number of blocks of vertices processed in parallel; each block owns one 5x6 scratch
        matrix for the normal equations.

    Returns
    -------
    tensor : (n, 3) float64
        The shape operator of the fitted surface as ``(s11, s12, s22)`` in the frame
        ``(t1, t2)`` of ``v``: ``k1 d1 d1^T + k2 d2 d2^T`` with ``d1`` the unit projected
        direction of ``k1`` and ``d2`` perpendicular to it. NaN rows where the fit fails.
    """
    n = normals.shape[0]
    tensor = np.full((n, 3), np.nan)
    scratch = np.zeros((n_chunks, 5, 6))
    block = (n + n_chunks - 1) // n_chunks
    for chunk in prange(n_chunks):
        A = scratch[chunk]
        for v in range(chunk * block, min(n, (chunk + 1) * block)):
            nx, ny, nz = normals[v, 0], normals[v, 1], normals[v, 2]
            if not (math.isfinite(nx) and math.isfinite(ny) and math.isfinite(nz)):
                continue
            t1x, t1y, t1z, t2x, t2y, t2z = tangent_frame(nx, ny, nz)
            count = 0
            sq = 0.0
            for q in range(nb_indptr[v], nb_indptr[v + 1]):
                j = nb_indices[q]
                if j == v:
                    continue
                dx = V[j, 0] - V[v, 0]
                dy = V[j, 1] - V[v, 1]
                dz = V[j, 2] - V[v, 2]
                sq += dx * dx + dy * dy + dz * dz
                count += 1
            if count < 5 or not sq > 0.0:
                continue
            rho = math.sqrt(sq / count)
            for r in range(5):
                for c in range(6):
                    A[r, c] = 0.0
            for q in range(nb_indptr[v], nb_indptr[v + 1]):
                j = nb_indices[q]
                if j == v:
                    continue
                dx = (V[j, 0] - V[v, 0]) / rho
                dy = (V[j, 1] - V[v, 1]) / rho
                dz = (V[j, 2] - V[v, 2]) / rho
                x = dx * t1x + dy * t1y + dz * t1z
                y = dx * t2x + dy * t2y + dz * t2z
                z = dx * nx + dy * ny + dz * nz
                b0 = x * x
                b1 = x * y
                b2 = y * y
                for r in range(5):
                    br = b0 if r == 0 else b1 if r == 1 else b2 if r == 2 else x if r == 3 else y
                    A[r, 0] += br * b0
                    A[r, 1] += br * b1
                    A[r, 2] += br * b2
                    A[r, 3] += br * x
                    A[r, 4] += br * y
                    A[r, 5] += br * z
            # Gaussian elimination with partial pivoting on the augmented 5x6 matrix
            largest = 0.0
            for r in range(5):
                largest = max(largest, abs(A[r, r]))
            ok = largest > 0.0
            for k in range(5):
                if not ok:
                    break
                piv = k
                for r in range(k + 1, 5):
                    if abs(A[r, k]) > abs(A[piv, k]):
                        piv = r
                if not abs(A[piv, k]) > QUADRIC_MIN_PIVOT * largest:
                    ok = False
                    break
                if piv != k:
                    for c in range(k, 6):
                        tmp = A[k, c]
                        A[k, c] = A[piv, c]
                        A[piv, c] = tmp
                for r in range(k + 1, 5):
                    factor = A[r, k] / A[k, k]
                    for c in range(k, 6):
                        A[r, c] -= factor * A[k, c]
            if not ok:
                continue
            for k in range(4, -1, -1):
                acc = A[k, 5]
                for c in range(k + 1, 5):
                    acc -= A[k, c] * A[c, 5]
                A[k, 5] = acc / A[k, k]
            # back to unscaled coordinates: z/rho = a (x/rho)^2 + ... -> a / rho, d unchanged
            qa = A[0, 5] / rho
            qb = A[1, 5] / rho
            qc = A[2, 5] / rho
            qd = A[3, 5]
            qe = A[4, 5]
            E = 1.0 + qd * qd
            Fm = qd * qe
            G = 1.0 + qe * qe
            det_i = E * G - Fm * Fm
            W = math.sqrt(det_i)
            L = -2.0 * qa / W
            M = -qb / W
            N = -2.0 * qc / W
            K = (L * N - M * M) / det_i
            H = (E * N - 2.0 * Fm * M + G * L) / (2.0 * det_i)
            root = math.sqrt(max(H * H - K, 0.0))
            k1 = H + root
            k2 = H - root
            # direction of k1 in the parameter plane: a row of (II - k1 I) rotated by 90 degrees
            ux = M - k1 * Fm
            uy = -(L - k1 * E)
            vx = N - k1 * G
            vy = -(M - k1 * Fm)
            if ux * ux + uy * uy >= vx * vx + vy * vy:
                px, py = ux, uy
            else:
                px, py = vx, vy
            norm = math.hypot(px, py)
            if norm > 0.0:
                cs = px / norm
                sn = py / norm
            else:  # umbilic: any direction
                cs = 1.0
                sn = 0.0
            tensor[v, 0] = k1 * cs * cs + k2 * sn * sn
            tensor[v, 1] = (k1 - k2) * cs * sn
            tensor[v, 2] = k1 * sn * sn + k2 * cs * cs
    return tensor
