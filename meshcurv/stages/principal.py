r"""Principal curvatures and directions by a least-squares fit of the shape operator.

At vertex ``i`` with unit normal ``n`` and tangent frame ``(t1, t2)`` (see
:func:`meshcurv.stages.normals.tangent_frame`), every one-ring neighbour ``j`` gives a sample of how
the normal field ``m`` changes along the surface:

.. math::

    u = (p_j - p_i)\cdot t_1,\quad v = (p_j - p_i)\cdot t_2,\qquad
    b_1 = (m_j - m_i)\cdot t_1,\quad b_2 = (m_j - m_i)\cdot t_2 .

The frame comes from the vertex normals ``n`` the result reports (angle-weighted by default),
so the directions are tangent to them. The fitted field ``m`` is by default the Max-weighted
normal field (:mod:`meshcurv.stages.normals`): its error, not the fit, limits the accuracy, and
Max's weights are exact on a sphere (``m_j - m_i = (p_j - p_i) / r``), where the angle-weighted
field leaves errors of a few percent at irregular vertices. Measured RMS error of ``k1, k2``
relative to the curvature scale, angle vs Max field: icosphere (10k vertices) 0.7% vs 1e-14; regular
torus (120 x 60) 0.17% vs 0.15%; jittered torus 5.3% vs 3.5%; but ellipsoid (3, 2, 1) with its
stretched triangles 1.1% vs 2.0% for ``k1`` (``fit_normal_weighting`` selects the field).

On irregular meshes the one-ring fit does not converge: the O(h) error of the vertex normals
enters differences of normals that are themselves O(h). On tori with vertices jittered by 30% of
the spacing (``docs/accuracy.md``) its error is 0.068 at 1152 vertices, 0.067 at 4608 and 0.066
at 18,432: it does not grow under refinement, but it stalls at about 6.6%. The one-ring stays
the default of ``estimator="lsq"`` all the same: it is the C++ module's method, which
:mod:`meshcurv.reference.btm` reproduces exactly; the default estimator (the jet) and the quadric
converge on such meshes.

The shape operator ``S = [[s11, s12], [s12, s22]]`` is the symmetric 2x2 map with
``Delta n ~ S Delta p``; each neighbour gives two equations in ``x = (s11, s12, s22)``:

.. math::

    \begin{bmatrix} u & v & 0 \\ 0 & u & v \end{bmatrix} x = \begin{bmatrix} b_1 \\ b_2
    \end{bmatrix}.

Summing ``A^T A`` and ``A^T b`` over the neighbours gives the 3x3 normal equations

.. math::

    \begin{bmatrix} S_{uu} & S_{uv} & 0 \\ S_{uv} & S_{uu} + S_{vv} & S_{uv} \\
    0 & S_{uv} & S_{vv} \end{bmatrix} x =
    \begin{bmatrix} \sum u b_1 \\ \sum (v b_1 + u b_2) \\ \sum v b_2 \end{bmatrix},

(``S_uu = sum u^2`` and so on), whose determinant is ``(S_uu + S_vv)(S_uu S_vv - S_uv^2)``.
Both sides are first divided by ``S_uu + S_vv``, which leaves the solution unchanged and makes
the system dimensionless (its determinant is then the spread below, whatever the mesh scale, so
it can neither underflow on tiny meshes nor overflow on huge ones). They are solved in closed
form (the adjugate, exact for this 3x3 system). The eigenvalues
of ``S`` are the
principal curvatures ``k1 >= k2`` and its eigenvectors, mapped back to 3D as ``x t1 + y t2``, the
principal directions. With outward normals ``n_j - n_i`` points the same way as ``p_j - p_i`` on a
sphere, so ``k > 0`` there, the same sign convention as ``H``.

The symmetric 2x2 eigenproblem is solved in closed form:

.. math::

    k_{1,2} = \frac{s_{11}+s_{22}}{2} \pm \rho, \qquad
    \rho = \sqrt{\left(\frac{s_{11}-s_{22}}{2}\right)^2 + s_{12}^2},\qquad
    \phi = \tfrac12 \operatorname{atan2}(2 s_{12},\, s_{11}-s_{22}),

``dir1 = cos(phi) t1 + sin(phi) t2`` and ``dir2 = n x dir1``. ``cos phi`` and ``sin phi`` come
from ``cos 2 phi = (s11 - s22) / (2 rho)`` and ``sin 2 phi = s12 / rho`` by the half-angle
formulas (no trigonometric calls; see :func:`symmetric_eigen_2x2_vector`).

Fallback
--------
Neighbours whose normal is undefined (NaN) are skipped. The fit needs the neighbour offsets to
span the tangent plane: with ``a, b, c = S_uu, S_uv, S_vv`` divided by ``S_uu + S_vv``, the
*spread* ``a c - b^2`` (0 when all offsets are collinear, 1/4 when they are isotropic) must exceed
:data:`.FIT_MIN_SPREAD`. This test is scale-free: scaling the mesh never changes which vertices
fall back. A vertex with fewer than two usable neighbours, a small spread, or an undefined normal
gets ``k1 = k2 = NaN`` and ``dir1, dir2 = t1, t2`` and is flagged ``FIT_FALLBACK``.

At boundary vertices the ring is one-sided; the fit is still well posed and is used as is.

References
----------
S. Rusinkiewicz, "Estimating curvatures and their derivatives on triangle meshes", 3DPVT 2004
(the normal-difference fit of the second fundamental form). doi:10.1109/TDPVT.2004.1335277 --
J. Goldfeather, V. Interrante, "A novel cubic-order algorithm for approximating principal
direction vectors", ACM TOG 23(1), 2004. doi:10.1145/966131.966133
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import empty_bools, empty_floats, empty_vectors, kernel, parallel_kernel, prange
from ..config import FIT_MIN_SPREAD
from .normals import tangent_frame


@kernel
def symmetric_eigen_2x2(s11, s12, s22):
    """Eigenvalues ``k1 >= k2`` of ``[[s11, s12], [s12, s22]]`` and the angle of ``k1``'s vector.

    Returns
    -------
    (k1, k2, phi) : the eigenvector of ``k1`` is ``(cos phi, sin phi)``.
    """
    half_trace = 0.5 * (s11 + s22)
    radius = math.hypot(0.5 * (s11 - s22), s12)
    phi = 0.5 * math.atan2(2.0 * s12, s11 - s22)
    return half_trace + radius, half_trace - radius, phi


@kernel
def symmetric_eigen_2x2_vector(s11, s12, s22):
    """As :func:`symmetric_eigen_2x2`, but ``cos phi, sin phi`` instead of ``phi`` (no trig calls).

    The eigenvector is ``(cos phi, sin phi)`` with ``phi = atan2(2 s12, s11 - s22) / 2`` in
    ``(-pi/2, pi/2]``, so ``cos phi >= 0``. With ``rho`` the radius below, ``cos 2 phi = dx / rho``
    (``dx = (s11 - s22) / 2``) and the half-angle formulas give

    * ``dx >= 0``: ``cos phi = sqrt((rho + dx) / (2 rho))``, ``sin phi = s12 / (2 rho cos phi)``;
    * ``dx < 0``: ``sin phi = ±sqrt((rho - dx) / (2 rho))`` (sign of ``s12``),
      ``cos phi = s12 / (2 rho sin phi)``;

    each branch takes the square root where there is no cancellation, so both values are accurate
    to a few ulps (they agree with ``cos``/``sin`` of the angle to about 1e-16). A multiple of
    the identity (``rho = 0``) gets ``phi = 0``.

    Returns
    -------
    (k1, k2, cos_phi, sin_phi)
    """
    half_trace = 0.5 * (s11 + s22)
    dx = 0.5 * (s11 - s22)
    radius = math.hypot(dx, s12)
    if radius == 0.0:
        return half_trace, half_trace, 1.0, 0.0
    if dx >= 0.0:
        cos_phi = math.sqrt((radius + dx) / (2.0 * radius))
        sin_phi = s12 / (2.0 * radius * cos_phi)
    else:
        sin_phi = math.copysign(math.sqrt((radius - dx) / (2.0 * radius)), s12)
        cos_phi = s12 / (2.0 * radius * sin_phi)
    return half_trace + radius, half_trace - radius, cos_phi, sin_phi


@kernel
def rotated_frame(nx, ny, nz, cos_f, sin_f):
    """The tangent frame of ``n`` (:func:`.tangent_frame`) turned by the angle ``f`` about ``n``."""
    a1x, a1y, a1z, a2x, a2y, a2z = tangent_frame(nx, ny, nz)
    t1x = cos_f * a1x + sin_f * a2x
    t1y = cos_f * a1y + sin_f * a2y
    t1z = cos_f * a1z + sin_f * a2z
    t2x = -sin_f * a1x + cos_f * a2x
    t2y = -sin_f * a1y + cos_f * a2y
    t2z = -sin_f * a1z + cos_f * a2z
    return t1x, t1y, t1z, t2x, t2y, t2z


@kernel
def normal_difference_sums(i, V, fit_normals, vv_indptr, vv_indices, t1x, t1y, t1z, t2x, t2y, t2z):
    """Sums of the normal equations of ``dn = S dp`` over the one-ring of ``i``.

    Each neighbour ``j`` with a finite normal gives ``(u, v) = (dp . t1, dp . t2)`` and
    ``(b1, b2) = (dn . t1, dn . t2)``; returns ``S_uu, S_uv, S_vv`` (the moments of ``u, v``),
    ``r1 = sum u b1``, ``r2 = sum (v b1 + u b2)``, ``r3 = sum v b2`` and the number of usable
    neighbours.
    """
    mx, my, mz = fit_normals[i, 0], fit_normals[i, 1], fit_normals[i, 2]
    s_uu = 0.0
    s_uv = 0.0
    s_vv = 0.0
    r1 = 0.0
    r2 = 0.0
    r3 = 0.0
    usable = 0
    for p in range(vv_indptr[i], vv_indptr[i + 1]):
        j = vv_indices[p]
        dnx = fit_normals[j, 0] - mx
        dny = fit_normals[j, 1] - my
        dnz = fit_normals[j, 2] - mz
        if not math.isfinite(dnx + dny + dnz):
            continue
        dpx = V[j, 0] - V[i, 0]
        dpy = V[j, 1] - V[i, 1]
        dpz = V[j, 2] - V[i, 2]
        u = dpx * t1x + dpy * t1y + dpz * t1z
        v = dpx * t2x + dpy * t2y + dpz * t2z
        b1 = dnx * t1x + dny * t1y + dnz * t1z
        b2 = dnx * t2x + dny * t2y + dnz * t2z
        s_uu += u * u
        s_uv += u * v
        s_vv += v * v
        r1 += u * b1
        r2 += v * b1 + u * b2
        r3 += v * b2
        usable += 1
    return s_uu, s_uv, s_vv, r1, r2, r3, usable


@kernel
def solve_shape_operator(s_uu, s_uv, s_vv, r1, r2, r3, usable):
    """``(ok, s11, s12, s22)``: the symmetric ``S`` of least squares, or ``ok = False``.

    The normal equations ``M x = r`` with ``M = [[S_uu, S_uv, 0], [S_uv, S_uu + S_vv, S_uv],
    [0, S_uv, S_vv]]`` are divided by ``S_uu + S_vv`` first (same solution, dimensionless sums,
    so the determinant is the spread, ~1, and never under- or overflows whatever the mesh's
    scale) and solved as ``x = adj(M) r / det(M)``. Not ok with fewer than 2 usable neighbours
    or a spread below :data:`.FIT_MIN_SPREAD` (the neighbours nearly on a line).
    """
    scale = s_uu + s_vv
    if scale > 0.0:
        s_uu /= scale
        s_uv /= scale
        s_vv /= scale
        r1 /= scale
        r2 /= scale
        r3 /= scale
    spread = s_uu * s_vv - s_uv * s_uv
    if usable < 2 or not scale > 0.0 or not spread > FIT_MIN_SPREAD:
        return False, 0.0, 0.0, 0.0
    trace = s_uu + s_vv  # 1 up to rounding
    det = trace * spread
    c00 = trace * s_vv - s_uv * s_uv
    c01 = -s_uv * s_vv
    c02 = s_uv * s_uv
    c11 = s_uu * s_vv
    c12 = -s_uu * s_uv
    c22 = trace * s_uu - s_uv * s_uv
    s11 = (c00 * r1 + c01 * r2 + c02 * r3) / det
    s12 = (c01 * r1 + c11 * r2 + c12 * r3) / det
    s22 = (c02 * r1 + c12 * r2 + c22 * r3) / det
    return True, s11, s12, s22


@parallel_kernel
def principal_curvature_kernel(V, normals, fit_normals, vv_indptr, vv_indices, frame_angle):
    """Normal-difference least-squares fit of the shape operator at every vertex.

    Per vertex, as the C++ module's loop: the tangent frame (:func:`rotated_frame`), the sums of
    the normal equations over the one-ring (:func:`normal_difference_sums`), their solution
    (:func:`solve_shape_operator`) and its eigen-decomposition
    (:func:`symmetric_eigen_2x2_vector`), the directions mapped to 3D with ``dir2 = n x dir1``.

    Parameters
    ----------
    V : (n, 3) float64
    normals : (n, 3) float64
        Unit vertex normals that define the tangent frames (NaN rows for undefined normals).
    fit_normals : (n, 3) float64
        Unit normal field whose differences are fitted (may be ``normals`` itself).
    vv_indptr, vv_indices : CSR vertex -> one-ring neighbours.
    frame_angle : float
        Rotate the tangent frame ``(t1, t2)`` by this angle (radians) about ``n`` before fitting;
        0 in normal use. The results must not depend on it (a test checks this).

    Returns
    -------
    k1, k2 : (n,) float64
        Principal curvatures, ``k1 >= k2``; NaN where the fit falls back.
    dir1, dir2 : (n, 3) float64
        Unit principal directions, orthogonal to each other and to ``n``.
    fallback : (n,) bool
    """
    n_vertices = vv_indptr.shape[0] - 1
    k1 = empty_floats(n_vertices)
    k2 = empty_floats(n_vertices)
    dir1 = empty_vectors(n_vertices)
    dir2 = empty_vectors(n_vertices)
    fallback = empty_bools(n_vertices)
    cos_f = math.cos(frame_angle)
    sin_f = math.sin(frame_angle)
    for i in prange(n_vertices):
        nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
        mx, my, mz = fit_normals[i, 0], fit_normals[i, 1], fit_normals[i, 2]
        if not (math.isfinite(nx + ny + nz) and math.isfinite(mx + my + mz)):
            k1[i] = k2[i] = np.nan
            dir1[i, :] = np.nan
            dir2[i, :] = np.nan
            fallback[i] = True
            continue
        t1x, t1y, t1z, t2x, t2y, t2z = rotated_frame(nx, ny, nz, cos_f, sin_f)
        sums = normal_difference_sums(
            i, V, fit_normals, vv_indptr, vv_indices, t1x, t1y, t1z, t2x, t2y, t2z
        )
        ok, s11, s12, s22 = solve_shape_operator(*sums)
        if not ok:
            k1[i] = k2[i] = np.nan
            dir1[i, 0], dir1[i, 1], dir1[i, 2] = t1x, t1y, t1z
            dir2[i, 0], dir2[i, 1], dir2[i, 2] = t2x, t2y, t2z
            fallback[i] = True
            continue
        k1[i], k2[i], cos_phi, sin_phi = symmetric_eigen_2x2_vector(s11, s12, s22)
        fallback[i] = False
        d1x = cos_phi * t1x + sin_phi * t2x
        d1y = cos_phi * t1y + sin_phi * t2y
        d1z = cos_phi * t1z + sin_phi * t2z
        dir1[i, 0], dir1[i, 1], dir1[i, 2] = d1x, d1y, d1z
        dir2[i, 0] = ny * d1z - nz * d1y  # n x dir1
        dir2[i, 1] = nz * d1x - nx * d1z
        dir2[i, 2] = nx * d1y - ny * d1x
    return k1, k2, dir1, dir2, fallback
