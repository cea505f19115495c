r"""Principal curvatures from a least-squares polynomial height function over a neighbourhood.

In the local frame ``(t1, t2, n)`` of vertex ``v`` (origin at ``p_v``), every neighbour ``j``
gives a sample ``(x_j, y_j, z_j) = ((p_j - p_v) . t1, (p_j - p_v) . t2, (p_j - p_v) . n)`` of a
height function, fitted in the least-squares sense by a polynomial without constant term (the
surface passes through ``p_v``):

* ``estimator="quadric"`` (order 2, five terms; libigl's ``principal_curvature``):

  .. math:: z = a x^2 + b x y + c y^2 + d x + e y ;

* ``estimator="jet"`` (the *osculating jet* of Cazals and Pouget 2005): all monomials
  ``x^i y^j`` with ``1 <= i + j <= 4`` (14 terms) over the 3-ring by default,

  .. math:: z = a x^2 + b x y + c y^2 + d x + e y + \sum_{3 \le i + j \le 4} c_{ij} x^i y^j ,

  with the degree chosen by :func:`.jet_degree` (4 for small
  neighbourhoods, 2 for the large ones asked for to average noise).

The linear terms let the fitted surface tilt away from the (estimated) vertex normal, so an
error of the vertex normal does not become a curvature error. The higher terms absorb the
higher-order part of the surface: a quadric's ``a, b, c`` pick up the cubic part of the surface
as an error proportional to the asymmetry of the neighbourhood (O(h) on irregular meshes) and
the quartic part as an O(h^2) error on any mesh (about ``(h/r)^2`` relative on a circle of
radius ``r`` sampled at spacing ``h`` over two rings); the degree-4 jet removes both, and its
error falls as ``h^3`` or faster. The jet needs more samples: with fewer than
:data:`.JET_MIN_NEIGHBOURS` neighbours for its degree, or a system that fails the conditioning
test, the vertex gets the next lower degree. The higher degree costs robustness to noise:
noise in the positions is amplified more by 14 coefficients than by 5 (``docs/estimators.md``).

The normal equations are read off the moments ``sum x^i y^j`` and ``sum z x^i y^j`` of the
samples (:func:`height_moments`; ``meshcurv.estimators._moments`` has the same sums written
out for degrees 4 and 2, the costliest step of the fits) and solved by Cholesky factorisation
(:func:`solve_augmented`).

:func:`jet_at` is the whole method at one vertex, in four steps, as a student would write it;
:func:`height_fit_tensor_kernel` runs the same steps over every vertex, in parallel blocks that
allocate their scratch arrays once (the tests check both give the same numbers).

Curvature of the fitted surface at the origin, from its fundamental forms (do Carmo, 3-3):

.. math::

    E = 1 + d^2,\ F = d e,\ G = 1 + e^2,\ W = \sqrt{1 + d^2 + e^2},\qquad
    L = -\frac{2a}{W},\ M = -\frac{b}{W},\ N = -\frac{2c}{W},

    K = \frac{L N - M^2}{E G - F^2},\qquad H = \frac{E N - 2 F M + G L}{2 (E G - F^2)},\qquad
    k_{1,2} = H \pm \sqrt{H^2 - K}

(computed as the eigenvalues of a symmetric matrix, :func:`graph_shape_operator`).

(The minus signs give the package's convention ``dn = S dp``: a sphere with outward normal,
whose height function bends *away* from ``n``, has ``k > 0``.) The shape operator of the fit
is carried from its own tangent plane to that of ``n`` by the smallest rotation
(:func:`graph_shape_operator`), so ``dir1, dir2`` are orthonormal in the plane of ``n``.

Neighbourhood, creases and planar patches
-----------------------------------------
The patch of ``v`` is gathered here, vertex by vertex, by a breadth-first search over the
one-ring CSR arrays (no neighbourhood table is stored): the closed ``k``-ring (``rings=k``), or
the vertices connected to ``v`` inside the ball ``|p - p_v| <= r`` (``radius=r``). The search
neither keeps nor expands a vertex whose normal is more than :data:`.CREASE_ANGLE_DEGREES` away
from ``n_v`` (or undefined), so the patch of a vertex on one side of a sharp crease contains no
point of the other side -- vertices *on* the crease lie on both sides and are kept. Hence:

* a vertex whose patch is planar gets ``k1 = k2 = 0`` to rounding, even beside a crease
  (its patch then contains the crease line but nothing beyond it);
* a vertex *on* a crease sharper than the crease angle has a normal between the two sides and
  keeps both: its estimate measures the crease itself, ``|k|`` of the order of the dihedral
  angle over the edge length (it grows under refinement, like the curvature of a rounded edge
  whose radius shrinks). They are the vertices with a dihedral angle above the crease angle
  at one of their edges;
* at a boundary vertex the patch is one-sided and the fit extrapolates; the estimate is that
  of the fitted polynomial (the vertex is flagged ``BOUNDARY``).

Coordinates are divided by the RMS neighbour distance and the conditioning test
(:data:`.QUADRIC_MIN_PIVOT`) is relative, so neither depends on the scale of the mesh. Fewer
than 5 neighbours, or a neighbourhood that does not determine the quadric, gives NaN
(``FIT_FALLBACK``).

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

from .._jit import empty_vectors, kernel, parallel_kernel, prange
from ..config import JET_MIN_NEIGHBOURS, QUADRIC_MIN_PIVOT
from ..stages.normals import tangent_frame
from ._moments import quadratic_moments, quartic_moments
from .tensor import transport_tensor


@kernel
def gather_patch(v, V, normals, vv_indptr, vv_indices, rings, radius, min_cos, stamp, patch):
    """Breadth-first patch of ``v``: ``v`` first, then the vertices it reaches.

    A vertex ``w`` is kept (and expanded) when it is at most ``rings`` edges from ``v``, inside
    the ball of ``radius`` around ``p_v`` (``radius <= 0``: no ball) and its normal satisfies
    ``n_w . n_v >= min_cos``. ``stamp`` (int64, one per vertex) marks visited vertices with
    ``v + 1`` and is never cleared.

    Returns
    -------
    count : the number of vertices written to ``patch`` (which must hold ``n`` items).
    """
    r2 = radius * radius
    nx, ny, nz = normals[v, 0], normals[v, 1], normals[v, 2]
    patch[0] = v
    stamp[v] = v + 1
    count = 1
    level_start = 0
    for _ in range(rings):
        level_end = count
        if level_start == level_end:
            break
        for q in range(level_start, level_end):
            u = patch[q]
            for p in range(vv_indptr[u], vv_indptr[u + 1]):
                w = vv_indices[p]
                if stamp[w] == v + 1:
                    continue
                stamp[w] = v + 1
                if radius > 0.0:
                    dx = V[w, 0] - V[v, 0]
                    dy = V[w, 1] - V[v, 1]
                    dz = V[w, 2] - V[v, 2]
                    if dx * dx + dy * dy + dz * dz > r2:
                        continue
                if not (normals[w, 0] * nx + normals[w, 1] * ny + normals[w, 2] * nz >= min_cos):
                    continue
                patch[count] = w
                count += 1
        level_start = level_end
    return count


@kernel
def solve_augmented(A, m):
    """Solve the symmetric positive definite ``m x m`` system with right-hand side ``A[:m, m]``.

    Cholesky factorisation ``A = L L^T`` in place (only the lower triangle of ``A`` is read),
    then forward and back substitution; the solution ends up in ``A[:m, m]``. Returns False
    when a pivot ``A_kk - sum_j L_kj^2`` is not above :data:`.QUADRIC_MIN_PIVOT` times ``A_kk``
    (the column is, to that tolerance, a combination of the earlier ones: the neighbourhood
    does not determine the polynomial). The test is relative to each diagonal entry, so it
    does not depend on the scale of the coordinates.
    """
    for k in range(m):
        diag = A[k, k]
        acc = diag
        for j in range(k):
            acc -= A[k, j] * A[k, j]
        if not acc > QUADRIC_MIN_PIVOT * diag:
            return False
        lkk = math.sqrt(acc)
        A[k, k] = lkk
        r = k + 1
        while r + 1 < m:  # rows r and r + 1 together: two independent sums keep the CPU busy
            acc0 = A[r, k]
            acc1 = A[r + 1, k]
            for j in range(k):
                acc0 -= A[r, j] * A[k, j]
                acc1 -= A[r + 1, j] * A[k, j]
            A[r, k] = acc0 / lkk
            A[r + 1, k] = acc1 / lkk
            r += 2
        if r < m:
            acc = A[r, k]
            for j in range(k):
                acc -= A[r, j] * A[k, j]
            A[r, k] = acc / lkk
    for k in range(m):  # L y = b
        acc = A[k, m]
        for j in range(k):
            acc -= A[k, j] * A[j, m]
        A[k, m] = acc / A[k, k]
    for k in range(m - 1, -1, -1):  # L^T x = y
        acc = A[k, m]
        for j in range(k + 1, m):
            acc -= A[j, k] * A[j, m]
        A[k, m] = acc / A[k, k]
    return True


@kernel
def basis_exponents(order, ex, ey):
    """Exponents ``(i, j)`` of the monomials ``x^i y^j`` of the fit, degree by degree.

    Degree 1 to ``order``, ``x`` powers decreasing: ``x, y, x^2, xy, y^2, x^3, ...``; returns
    the number of terms ``m = (order + 1)(order + 2) / 2 - 1`` (5, 9, 14).
    """
    return basis_exponents_from(1, order, ex, ey)


@kernel
def basis_exponents_from(first, order, ex, ey):
    """:func:`basis_exponents` from degree ``first``: 0 puts the constant ``1`` first."""
    r = 0
    for d in range(first, order + 1):
        for i in range(d, -1, -1):
            ex[r] = i
            ey[r] = d - i
            r += 1
    return r


@kernel
def height_moments(order, xs, ys, zs, count, mom, rhs, w, wx):
    """Moments ``mom[i, j] = sum x^i y^j`` (``i + j <= 2 order``), ``rhs[i, j] = sum z x^i y^j``.

    Column by column: ``w = x^i`` is multiplied by ``y`` once per ``j``, so every monomial costs
    one multiplication and one addition per sample; ``w`` and ``wx`` are scratch arrays of at
    least ``count`` items.
    """
    top = 2 * order
    for q in range(count):
        wx[q] = 1.0
    for i in range(top + 1):
        for q in range(count):
            w[q] = wx[q]
        for j in range(top + 1 - i):
            acc = 0.0
            for q in range(count):
                acc += w[q]
            mom[i, j] = acc
            if i + j <= order:
                acc = 0.0
                for q in range(count):
                    acc += zs[q] * w[q]
                rhs[i, j] = acc
            for q in range(count):
                w[q] *= ys[q]
        for q in range(count):
            wx[q] *= xs[q]


@kernel
def fit_height_polynomial(order, mom, rhs, ex, ey, A):
    """Least-squares coefficients of the height polynomial of degree ``order`` (2, 3 or 4).

    The normal equations ``A c = b`` are read off the moments of :func:`height_moments`
    (``A_rc = sum x^(i_r + i_c) y^(j_r + j_c)``, ``b_r = sum z x^(i_r) y^(j_r)``, built for the
    highest degree; a lower degree reads its top-left block) and solved by :func:`solve_augmented`.
    The coefficients, in the order of :func:`basis_exponents`, are left in ``A[:m, m]``; returns
    ``m``, or 0 if the system is ill-conditioned.
    """
    return fit_height_polynomial_from(1, order, mom, rhs, ex, ey, A)


@kernel
def fit_height_polynomial_from(first, order, mom, rhs, ex, ey, A):
    """:func:`fit_height_polynomial` with the monomials from degree ``first`` (0: a constant)."""
    m = basis_exponents_from(first, order, ex, ey)
    for r in range(m):  # the lower triangle: all that the factorisation reads
        for c in range(r + 1):
            A[r, c] = mom[ex[r] + ex[c], ey[r] + ey[c]]
        A[r, m] = rhs[ex[r], ey[r]]
    return m if solve_augmented(A, m) else 0


@kernel
def graph_shape_operator(qa, qb, qc, qd, qe):
    """Shape operator of ``z = a x^2 + b xy + c y^2 + d x + e y + ...`` at the origin.

    With the fundamental forms ``I = [[E, F], [F, G]]`` and ``II = [[L, M], [M, N]]`` of the
    graph (module docstring) and ``P = I^(-1/2)`` (closed form for a 2x2 matrix:
    ``I^(1/2) = (I + W Id) / sqrt(E + G + 2 W)``, ``W = sqrt(det I)``), the symmetric matrix
    ``S = P II P`` is the shape operator in the orthonormal tangent basis ``(f1, f2)`` of the
    fitted surface, ``f_j = sum_i P_ij X_i`` with ``X_x = (1, 0, d)``, ``X_y = (0, 1, e)``.
    That tangent plane is tilted by the fit's slope; the smallest rotation taking its normal
    ``(-d, -e, 1) / W`` to ``n`` (Rodrigues' formula) carries ``f1, f2`` to an orthonormal basis
    ``g1, g2`` of the plane of ``n``, and the tensor returned is ``S`` in that basis. Its
    eigenvalues are the principal curvatures of the fit exactly (no ``sqrt(H^2 - K)``, whose
    rounding near an umbilic is ``sqrt(eps) ~ 1e-8``), and flipping the normal flips it exactly.

    Returns ``(s11, s12, s22)`` in the frame ``(t1, t2)`` of ``n``.
    """
    E = 1.0 + qd * qd
    Fm = qd * qe
    G = 1.0 + qe * qe
    W = math.sqrt(E * G - Fm * Fm)
    L = -2.0 * qa / W
    M = -qb / W
    N = -2.0 * qc / W
    scale = 1.0 / (math.sqrt(E + G + 2.0 * W) * W)
    p11 = (G + W) * scale
    p12 = -Fm * scale
    p22 = (E + W) * scale
    # S = P II P (P symmetric)
    a11 = p11 * L + p12 * M
    a12 = p11 * M + p12 * N
    a21 = p12 * L + p22 * M
    a22 = p12 * M + p22 * N
    s11 = a11 * p11 + a12 * p12
    s12 = a11 * p12 + a12 * p22
    s22 = a21 * p12 + a22 * p22
    # orthonormal tangent vectors of the fit, f_j = P_1j X_x + P_2j X_y
    f1x, f1y, f1z = p11, p12, p11 * qd + p12 * qe
    f2x, f2y, f2z = p12, p22, p12 * qd + p22 * qe
    # rotation taking m = (-d, -e, 1) / W to (0, 0, 1): axis k = m x z, cosine c = 1 / W
    c = 1.0 / W
    kx = -qe / W
    ky = qd / W
    kf1 = kx * f1x + ky * f1y
    kf2 = kx * f2x + ky * f2y
    # R f = c f + k x f + (k . f) k / (1 + c), first two components (k_z = 0)
    g1x = c * f1x + ky * f1z + kf1 * kx / (1.0 + c)
    g1y = c * f1y - kx * f1z + kf1 * ky / (1.0 + c)
    g2x = c * f2x + ky * f2z + kf2 * kx / (1.0 + c)
    g2y = c * f2y - kx * f2z + kf2 * ky / (1.0 + c)
    t11 = s11 * g1x * g1x + 2.0 * s12 * g1x * g2x + s22 * g2x * g2x
    t12 = s11 * g1x * g1y + s12 * (g1x * g2y + g2x * g1y) + s22 * g2x * g2y
    t22 = s11 * g1y * g1y + 2.0 * s12 * g1y * g2y + s22 * g2y * g2y
    return t11, t12, t22


@kernel
def patch_coordinates(v, V, normals, patch, count, stride, xs, ys, zs):
    """Coordinates of the patch's neighbours in the frame of ``v``, divided by their RMS distance.

    ``(x_q, y_q, z_q) = ((p_j - p_v) . t1, (p_j - p_v) . t2, (p_j - p_v) . n) / rho`` for the
    neighbours ``j = patch[1:count:stride]`` (``stride > 1`` keeps every ``stride``-th vertex
    of the breadth-first order: a large ball thinned evenly), with ``rho`` the root mean square
    of ``|p_j - p_v|``: the fit then sees coordinates of order one whatever the scale of the
    mesh. Returns ``(rho, neighbours)``; ``rho = 0`` when every neighbour sits on ``p_v``
    (nothing to fit).
    """
    nx, ny, nz = normals[v, 0], normals[v, 1], normals[v, 2]
    px, py, pz = V[v, 0], V[v, 1], V[v, 2]
    neighbours = 0
    sq = 0.0
    for q in range(1, count, stride):
        j = patch[q]
        dx = V[j, 0] - px
        dy = V[j, 1] - py
        dz = V[j, 2] - pz
        xs[neighbours] = dx
        ys[neighbours] = dy
        zs[neighbours] = dz
        neighbours += 1
        sq += dx * dx + dy * dy + dz * dz
    if not sq > 0.0:
        return 0.0, neighbours
    rho = math.sqrt(sq / neighbours)
    t1x, t1y, t1z, t2x, t2y, t2z = tangent_frame(nx, ny, nz)
    for q in range(neighbours):
        dx = xs[q] / rho
        dy = ys[q] / rho
        dz = zs[q] / rho
        xs[q] = dx * t1x + dy * t1y + dz * t1z
        ys[q] = dx * t2x + dy * t2y + dz * t2z
        zs[q] = dx * nx + dy * ny + dz * nz
    return rho, neighbours


@kernel
def fit_statistics(m, o, xs, ys, zs, neighbours, rhs, ex, ey, A, linv, out):
    r"""Residual and covariance of the quadratic coefficients of a solved fit.

    After :func:`fit_height_polynomial` (``A[:m, :m]`` holds the Cholesky factor ``L`` of the
    normal matrix ``X^T X``, ``A[:m, m]`` the coefficients ``c``, ``rhs`` the sums ``X^T z``):

    .. math::

        \hat\sigma^2 = \frac{z^T z - c^T X^T z}{N - m},\qquad
        \operatorname{Cov}(c) = \hat\sigma^2 (X^T X)^{-1} = \hat\sigma^2 L^{-T} L^{-1},

    the textbook least-squares estimates (residuals independent, of equal variance). Only the
    columns ``o + 2, o + 3, o + 4`` of ``L^{-1}`` (the coefficients ``a, b, c`` of ``x^2, xy,
    y^2``; ``o = 1`` after a constant term) are needed: three forward substitutions into
    ``linv`` (3 x m scratch). Writes
    ``out = (sigma, C_aa, C_ab, C_ac, C_bb, C_bc, C_cc)`` in the fit's scaled coordinates
    (``sigma`` NaN without degrees of freedom left).
    """
    ss = 0.0
    for q in range(neighbours):
        ss += zs[q] * zs[q]
    for r in range(m):
        ss -= A[r, m] * rhs[ex[r], ey[r]]
    dof = neighbours - m
    if dof <= 0:
        for i in range(7):
            out[i] = np.nan
        return
    var = max(ss, 0.0) / dof
    out[0] = math.sqrt(var)
    for i in range(3):  # column col of L^{-1}: L y = e_col, y_k = 0 for k < col
        col = o + 2 + i
        for k in range(m):
            linv[i, k] = 0.0
        linv[i, col] = 1.0 / A[col, col]
        for k in range(col + 1, m):
            acc = 0.0
            for j in range(col, k):
                acc -= A[k, j] * linv[i, j]
            linv[i, k] = acc / A[k, k]
    slot = 1
    for i in range(3):
        for j in range(i, 3):
            acc = 0.0
            for k in range(m):
                acc += linv[i, k] * linv[j, k]
            out[slot] = var * acc
            slot += 1


@kernel
def fit_jet(order, xs, ys, zs, neighbours, mom, rhs, w, wx, ex, ey, A):
    """Least-squares jet of the highest degree up to ``order`` that the samples determine.

    The degree starts at ``order`` and is lowered while the patch has fewer than
    :data:`.JET_MIN_NEIGHBOURS` neighbours for it, then while the normal equations are singular
    (:func:`fit_height_polynomial`), down to 2. Returns the number of coefficients ``m`` of the
    fit that succeeded (they are in ``A[:m, m]``: ``d, e, a, b, c, ...`` for ``x, y, x^2, xy,
    y^2, ...``), or 0 when even the quadric is undetermined.
    """
    return fit_jet_from(1, order, xs, ys, zs, neighbours, mom, rhs, w, wx, ex, ey, A)


@kernel
def fit_jet_from(first, order, xs, ys, zs, neighbours, mom, rhs, w, wx, ex, ey, A):
    """:func:`fit_jet` with the monomials from degree ``first``.

    ``first = 0`` adds a constant term: the fitted surface need not pass through ``p_v``, so
    noise in the position of ``v`` itself is averaged with the others instead of bending the
    whole fit (an offset ``delta`` of the centre alone becomes a curvature error of about
    ``2 delta / rho^2`` in a fit through it). The coefficients are then ``z0, d, e, a, ...``
    and one more sample is needed per degree.
    """
    deg = order
    while deg > 2 and neighbours < JET_MIN_NEIGHBOURS[deg] + 1 - first:
        deg -= 1
    if deg == 4:
        quartic_moments(xs, ys, zs, neighbours, mom, rhs)
    elif deg == 2:
        quadratic_moments(xs, ys, zs, neighbours, mom, rhs)
    else:
        height_moments(deg, xs, ys, zs, neighbours, mom, rhs, w, wx)
    m = 0
    while m == 0 and deg >= 2:
        m = fit_height_polynomial_from(first, deg, mom, rhs, ex, ey, A)
        deg -= 1
    return m


@kernel
def jet_at(v, V, normals, vv_indptr, vv_indices, rings, radius, min_cos, order):
    """Curvature tensor ``(s11, s12, s22)`` of the jet at one vertex ``v`` (NaN if it fails).

    The whole method for one vertex, step by step (the module docstring has the formulas):

    1. the patch: ``v`` and the vertices within ``rings`` edges (and the ball of ``radius``)
       whose normal is within the crease angle of ``n_v`` (:func:`gather_patch`);
    2. their coordinates ``(x, y, z)`` in the frame ``(t1, t2, n_v)`` around ``p_v``, divided
       by their RMS distance ``rho`` (:func:`patch_coordinates`);
    3. the least-squares height polynomial ``z = d x + e y + a x^2 + b xy + c y^2 + ...`` of
       degree up to ``order`` (:func:`fit_jet`);
    4. its shape operator at the origin, from the fundamental forms of the graph, back in the
       frame of ``n_v`` (:func:`graph_shape_operator`; ``a, b, c`` scale as ``1 / rho``).

    This is the teaching form: it allocates its own scratch arrays (an ``n``-long visit stamp
    among them), so a loop over all vertices is quadratic. :func:`height_fit_tensor_kernel`
    runs the same steps over every vertex with scratch arrays allocated once per thread, and
    the tests check that both give the same numbers. :func:`jet_fit_at` is the same with the
    fit's residual and standard errors.
    """
    stats = np.empty(7)
    return jet_fit_at(
        v, V, normals, vv_indptr, vv_indices, rings, radius, min_cos, order, 1, 1, stats
    )


@kernel
def tensor_covariance(stats, rho):
    """``stats`` of :func:`fit_statistics` in place -> lengths and curvature units.

    ``sigma`` times ``rho`` (a length); the covariance of ``(a, b, c)`` in scaled coordinates
    -> that of the tensor ``(s11, s12, s22) ~ -(2a, b, 2c) / rho`` (the slope's factor ``1 / W``
    and the rotation to the frame of ``n_v`` are left out: both are ``1 + O(slope^2)``).
    """
    f = 1.0 / (rho * rho)
    stats[0] *= rho
    stats[1] *= 4.0 * f  # var s11
    stats[2] *= 2.0 * f  # cov s11 s12
    stats[3] *= 4.0 * f  # cov s11 s22
    stats[4] *= f  # var s12
    stats[5] *= 2.0 * f  # cov s12 s22
    stats[6] *= 4.0 * f  # var s22


@kernel
def jet_fit_at(
    v, V, normals, vv_indptr, vv_indices, rings, radius, min_cos, order, stride, first, stats
):
    """:func:`jet_at` with every ``stride``-th patch vertex, and the fit's statistics.

    ``first = 0`` fits a constant term too (:func:`fit_jet_from`); :func:`jet_at` is
    ``stride = 1, first = 1``.

    Returns the tensor and writes ``stats = (sigma, var s11, cov s11 s12, cov s11 s22,
    var s12, cov s12 s22, var s22)``: the RMS residual of the fit (a length) and the covariance
    of the tensor implied by it (:func:`fit_statistics`, :func:`tensor_covariance`); NaN where
    the fit fails or leaves no degree of freedom.
    """
    n = V.shape[0]
    nan = np.nan
    for i in range(7):
        stats[i] = nan
    if not (
        math.isfinite(normals[v, 0]) and math.isfinite(normals[v, 1])
        and math.isfinite(normals[v, 2])
    ):  # fmt: skip
        return nan, nan, nan
    stamp = np.zeros(n, np.int64)
    patch = np.empty(n, np.int64)
    count = gather_patch(v, V, normals, vv_indptr, vv_indices, rings, radius, min_cos, stamp, patch)
    if (count - 1 + stride - 1) // stride < JET_MIN_NEIGHBOURS[2] + 1 - first:
        return nan, nan, nan
    xs, ys, zs = np.empty(count), np.empty(count), np.empty(count)
    rho, neighbours = patch_coordinates(v, V, normals, patch, count, stride, xs, ys, zs)
    if rho == 0.0:
        return nan, nan, nan
    mom, rhs, A = np.zeros((9, 9)), np.zeros((5, 5)), np.zeros((15, 16))
    ex, ey = np.zeros(15, np.int64), np.zeros(15, np.int64)
    w, wx = np.empty(count), np.empty(count)
    m = fit_jet_from(first, order, xs, ys, zs, neighbours, mom, rhs, w, wx, ex, ey, A)
    if m == 0:
        return nan, nan, nan
    o = 1 - first
    fit_statistics(m, o, xs, ys, zs, neighbours, rhs, ex, ey, A, np.empty((3, 15)), stats)
    tensor_covariance(stats, rho)
    return graph_shape_operator(
        A[o + 2, m] / rho, A[o + 3, m] / rho, A[o + 4, m] / rho, A[o, m], A[o + 1, m]
    )


@kernel
def height_fit_block(
    V, normals, vv_indptr, vv_indices, rings, radius, min_cos, order, stride, first, vertices,
    start, stop, tensor, stats,
):  # fmt: skip
    """:func:`jet_fit_at` for ``v = vertices[i]``, ``start <= i < stop``, into row ``i``.

    One thread's share of :func:`height_fit_tensor_kernel`: the stamp array is not cleared
    between vertices (it marks with ``v + 1``), the sample arrays grow when a patch is larger
    than they are. ``stats`` has 7 columns, 2 (residual and ``rho``), 1 (the residual) or 0
    rows (none).
    """
    n = normals.shape[0]
    stamp = np.zeros(n, np.int64)
    patch = np.empty(n, np.int64)
    xs, ys, zs, w, wx = np.empty(64), np.empty(64), np.empty(64), np.empty(64), np.empty(64)
    mom, rhs, A = np.zeros((9, 9)), np.zeros((5, 5)), np.zeros((15, 16))
    ex, ey = np.zeros(15, np.int64), np.zeros(15, np.int64)
    linv, row = np.empty((3, 15)), np.empty(7)
    o = 1 - first
    want = stats.shape[1] if stats.shape[0] > 0 else 0
    for row_index in range(start, stop):
        v = vertices[row_index]
        tensor[row_index, 0] = tensor[row_index, 1] = tensor[row_index, 2] = np.nan
        for i in range(want):
            stats[row_index, i] = np.nan
        if not (
            math.isfinite(normals[v, 0]) and math.isfinite(normals[v, 1])
            and math.isfinite(normals[v, 2])
        ):  # fmt: skip
            continue
        count = gather_patch(
            v, V, normals, vv_indptr, vv_indices, rings, radius, min_cos, stamp, patch
        )
        if (count - 1 + stride - 1) // stride < JET_MIN_NEIGHBOURS[2] + 1 - first:
            continue
        if count > xs.shape[0]:  # rare: a big patch (large radius or many rings)
            xs, ys, zs = np.empty(2 * count), np.empty(2 * count), np.empty(2 * count)
            w, wx = np.empty(2 * count), np.empty(2 * count)
        rho, neighbours = patch_coordinates(v, V, normals, patch, count, stride, xs, ys, zs)
        if rho == 0.0:
            continue
        m = fit_jet_from(first, order, xs, ys, zs, neighbours, mom, rhs, w, wx, ex, ey, A)
        if m == 0:
            continue
        if want == 1 or want == 2:  # the residual alone: one pass over the samples
            ss = 0.0
            for q in range(neighbours):
                ss += zs[q] * zs[q]
            for r in range(m):
                ss -= A[r, m] * rhs[ex[r], ey[r]]
            if neighbours > m:
                stats[row_index, 0] = math.sqrt(max(ss, 0.0) / (neighbours - m)) * rho
            if want == 2:
                stats[row_index, 1] = rho
        elif want == 7:
            fit_statistics(m, o, xs, ys, zs, neighbours, rhs, ex, ey, A, linv, row)
            tensor_covariance(row, rho)
            for i in range(7):
                stats[row_index, i] = row[i]
        s11, s12, s22 = graph_shape_operator(
            A[o + 2, m] / rho, A[o + 3, m] / rho, A[o + 4, m] / rho, A[o, m], A[o + 1, m]
        )
        tensor[row_index, 0] = s11
        tensor[row_index, 1] = s12
        tensor[row_index, 2] = s22


@parallel_kernel
def height_fit_tensor_kernel(
    V, normals, vv_indptr, vv_indices, rings, radius, min_cos, order, n_chunks, stride=1,
    first=1, n_stats=0, vertices=None,
):  # fmt: skip
    """Fit a height polynomial around every vertex; return the curvature tensor of the fit.

    Parameters
    ----------
    V : (n, 3) float64
    normals : (n, 3) float64
        Unit vertex normals (the frames; also the crease test of :func:`gather_patch`).
    vv_indptr, vv_indices : CSR vertex -> one-ring neighbours.
    rings : int
        Ring count of the patch (with a radius: the search depth, use a large number).
    radius : float
        Ball radius; ``<= 0`` for a pure k-ring.
    min_cos : float
        ``cos`` of the crease angle (``-2``: no crease test).
    order : int
        Highest degree of the polynomial: 2 (quadric), 3 or 4 (jets); lowered per vertex
        where the patch has fewer than :data:`.JET_MIN_NEIGHBOURS` neighbours or the system is
        singular.
    n_chunks : int
        Blocks of vertices processed in parallel, each with its own stamp and scratch arrays.
    stride : int, default 1
        Fit every ``stride``-th vertex of the patch (in breadth-first order): a large ball
        thinned to the samples a fit needs.
    first : {1, 0}, default 1
        Lowest degree of the polynomial: 0 adds a constant term (:func:`fit_jet_from`).
    n_stats : {0, 1, 2, 7}, default 0
        Columns of ``stats``: 1 the RMS residual of each fit, 2 also the RMS distance ``rho``
        of its samples, 7 the residual and the covariance of the tensor (:func:`jet_fit_at`).
    vertices : (k,) int64, optional
        Fit only these vertices (row ``i`` of the results is ``vertices[i]``); default all.

    Returns
    -------
    tensor : (n, 3) float64
        ``(s11, s12, s22)`` in the frame ``(t1, t2)`` of each vertex normal; NaN rows where
        the fit fails.
    stats : (n, n_stats) float64
        The fit's statistics (``n_stats = 0``: an empty array).
    """
    if vertices is None:
        vertices = np.arange(normals.shape[0])
    n = vertices.shape[0]
    tensor = empty_vectors(n)
    stats = np.empty((n if n_stats else 0, max(n_stats, 1)))
    block = (n + n_chunks - 1) // n_chunks
    for chunk in prange(n_chunks):
        height_fit_block(
            V, normals, vv_indptr, vv_indices, rings, radius, min_cos, order, stride, first,
            vertices, chunk * block, min(n, (chunk + 1) * block), tensor, stats,
        )  # fmt: skip
    return tensor, stats


# --- one fit for a vertex and its neighbours: the fit's surface read off at each of them ---------


@kernel
def polynomial_derivatives(A, m, o, ex, ey, x, y):
    """``(f_x, f_y, f_xx, f_xy, f_yy)`` at ``(x, y)`` of the fitted ``f = sum A[r, m] x^i y^j``.

    ``ex, ey`` the exponents of the coefficients ``A[:m, m]`` (:func:`basis_exponents_from`;
    ``o = 1`` when the first is the constant, whose derivatives are 0).
    """
    fx = fy = fxx = fxy = fyy = 0.0
    for r in range(o, m):
        i, j, c = ex[r], ey[r], A[r, m]
        if i >= 1:
            fx += c * i * x ** (i - 1) * y**j
        if j >= 1:
            fy += c * j * x**i * y ** (j - 1)
        if i >= 2:
            fxx += c * i * (i - 1) * x ** (i - 2) * y**j
        if i >= 1 and j >= 1:
            fxy += c * i * j * x ** (i - 1) * y ** (j - 1)
        if j >= 2:
            fyy += c * j * (j - 1) * x**i * y ** (j - 2)
    return fx, fy, fxx, fxy, fyy


@kernel
def offset_shape_operator(A, m, o, ex, ey, rho, V, normals, centre, v):
    """The fit of ``centre`` read off at vertex ``v``: its tensor in the frame of ``n_v``.

    ``p_v`` in the centre's frame (scaled by ``rho``) gives the point ``(x, y)`` of the fitted
    graph; the shape operator there (:func:`graph_shape_operator` of the derivatives at that
    point, in the frame of ``n_centre``) is carried to the frame of ``n_v``
    (:func:`~meshcurv.estimators.tensor.transport_tensor`). At ``v = centre`` this is exactly
    the centre's own tensor.
    """
    if v == centre:
        return graph_shape_operator(
            A[o + 2, m] / rho, A[o + 3, m] / rho, A[o + 4, m] / rho, A[o, m], A[o + 1, m]
        )
    nx, ny, nz = normals[centre, 0], normals[centre, 1], normals[centre, 2]
    t1x, t1y, t1z, t2x, t2y, t2z = tangent_frame(nx, ny, nz)
    dx = (V[v, 0] - V[centre, 0]) / rho
    dy = (V[v, 1] - V[centre, 1]) / rho
    dz = (V[v, 2] - V[centre, 2]) / rho
    x = dx * t1x + dy * t1y + dz * t1z
    y = dx * t2x + dy * t2y + dz * t2z
    fx, fy, fxx, fxy, fyy = polynomial_derivatives(A, m, o, ex, ey, x, y)
    s11, s12, s22 = graph_shape_operator(0.5 * fxx / rho, fxy / rho, 0.5 * fyy / rho, fx, fy)
    return transport_tensor(s11, s12, s22, nx, ny, nz, normals[v, 0], normals[v, 1], normals[v, 2])


@kernel
def cover_by_centres(normals, vv_indptr, vv_indices, min_cos):
    """Fit centres and who reads which: ``owner[v]`` is the centre whose fit ``v`` uses.

    Greedy, in vertex order: a vertex not yet covered becomes a centre and covers its
    uncovered one-ring neighbours whose normal is within the crease angle of its own
    (``n_w . n_v >= min_cos``). Every vertex is a centre or adjacent to its centre; on a
    triangle mesh about one vertex in four to five is a centre. Depends on connectivity,
    vertex order and normals only (not on units or orientation).
    """
    n = normals.shape[0]
    owner = np.full(n, -1, np.int64)
    for v in range(n):
        if owner[v] >= 0:
            continue
        owner[v] = v
        nx, ny, nz = normals[v, 0], normals[v, 1], normals[v, 2]
        if not (math.isfinite(nx) and math.isfinite(ny) and math.isfinite(nz)):
            continue
        for p in range(vv_indptr[v], vv_indptr[v + 1]):
            w = vv_indices[p]
            if owner[w] < 0 and normals[w, 0] * nx + normals[w, 1] * ny + normals[w, 2] * nz >= (
                min_cos
            ):
                owner[w] = v
    return owner


@kernel
def jet_offset_at(
    v, centre, V, normals, vv_indptr, vv_indices, rings, radius, min_cos, order, stride, first
):
    """Teaching form of :func:`height_fit_cover_kernel` at one vertex.

    Fit at ``centre`` (:func:`jet_fit_at`, same patch rules), read off at ``v``
    (:func:`offset_shape_operator`).
    """
    nan = np.nan
    if not (
        math.isfinite(normals[centre, 0]) and math.isfinite(normals[centre, 1])
        and math.isfinite(normals[centre, 2])
    ):  # fmt: skip
        return nan, nan, nan
    n = V.shape[0]
    stamp = np.zeros(n, np.int64)
    patch = np.empty(n, np.int64)
    count = gather_patch(
        centre, V, normals, vv_indptr, vv_indices, rings, radius, min_cos, stamp, patch
    )
    if (count - 1 + stride - 1) // stride < JET_MIN_NEIGHBOURS[2] + 1 - first:
        return nan, nan, nan
    xs, ys, zs = np.empty(count), np.empty(count), np.empty(count)
    rho, neighbours = patch_coordinates(centre, V, normals, patch, count, stride, xs, ys, zs)
    if rho == 0.0:
        return nan, nan, nan
    mom, rhs, A = np.zeros((9, 9)), np.zeros((5, 5)), np.zeros((15, 16))
    ex, ey = np.zeros(15, np.int64), np.zeros(15, np.int64)
    w, wx = np.empty(count), np.empty(count)
    m = fit_jet_from(first, order, xs, ys, zs, neighbours, mom, rhs, w, wx, ex, ey, A)
    if m == 0:
        return nan, nan, nan
    return offset_shape_operator(A, m, 1 - first, ex, ey, rho, V, normals, centre, v)


@kernel
def cover_fit_block(
    V, normals, vv_indptr, vv_indices, rings, radius, min_cos, order, stride, first, centres,
    cover_indptr, cover_indices, start, stop, tensor, stats,
):  # fmt: skip
    """:func:`jet_offset_at` for the centres ``centres[start:stop]`` and the vertices they cover.

    One fit per centre (with the statistics of :func:`fit_statistics` in the centre's row of
    ``stats``); ``cover_indices[cover_indptr[i]:cover_indptr[i + 1]]`` are the vertices that
    read centre ``i``'s fit.
    """
    n = normals.shape[0]
    stamp = np.zeros(n, np.int64)
    patch = np.empty(n, np.int64)
    xs, ys, zs, w, wx = np.empty(64), np.empty(64), np.empty(64), np.empty(64), np.empty(64)
    mom, rhs, A = np.zeros((9, 9)), np.zeros((5, 5)), np.zeros((15, 16))
    ex, ey = np.zeros(15, np.int64), np.zeros(15, np.int64)
    linv, row = np.empty((3, 15)), np.empty(7)
    o = 1 - first
    for i in range(start, stop):
        centre = centres[i]
        for p in range(cover_indptr[i], cover_indptr[i + 1]):
            v = cover_indices[p]
            tensor[v, 0] = tensor[v, 1] = tensor[v, 2] = np.nan
            for k in range(7):
                stats[v, k] = np.nan
        if not (
            math.isfinite(normals[centre, 0]) and math.isfinite(normals[centre, 1])
            and math.isfinite(normals[centre, 2])
        ):  # fmt: skip
            continue
        count = gather_patch(
            centre, V, normals, vv_indptr, vv_indices, rings, radius, min_cos, stamp, patch
        )
        if (count - 1 + stride - 1) // stride < JET_MIN_NEIGHBOURS[2] + 1 - first:
            continue
        if count > xs.shape[0]:
            xs, ys, zs = np.empty(2 * count), np.empty(2 * count), np.empty(2 * count)
            w, wx = np.empty(2 * count), np.empty(2 * count)
        rho, neighbours = patch_coordinates(centre, V, normals, patch, count, stride, xs, ys, zs)
        if rho == 0.0:
            continue
        m = fit_jet_from(first, order, xs, ys, zs, neighbours, mom, rhs, w, wx, ex, ey, A)
        if m == 0:
            continue
        fit_statistics(m, o, xs, ys, zs, neighbours, rhs, ex, ey, A, linv, row)
        tensor_covariance(row, rho)
        for k in range(7):
            stats[centre, k] = row[k]
        for p in range(cover_indptr[i], cover_indptr[i + 1]):
            v = cover_indices[p]
            s11, s12, s22 = offset_shape_operator(A, m, o, ex, ey, rho, V, normals, centre, v)
            tensor[v, 0] = s11
            tensor[v, 1] = s12
            tensor[v, 2] = s22


@parallel_kernel
def height_fit_cover_kernel(
    V, normals, vv_indptr, vv_indices, rings, radius, min_cos, order, stride, first, centres,
    cover_indptr, cover_indices, n_chunks,
):  # fmt: skip
    """:func:`height_fit_tensor_kernel` with one fit per centre, read at the vertices it covers.

    The centres are those of :func:`cover_by_centres`: about a fifth of the fits for a large
    patch.

    Returns ``(tensor, stats)``: ``tensor`` ``(n, 3)`` for every covered vertex (NaN where its
    centre's fit fails), ``stats`` ``(n, 7)`` in the centres' rows (NaN elsewhere).
    """
    n = normals.shape[0]
    tensor = empty_vectors(n)
    stats = np.empty((n, 7))
    k = centres.shape[0]
    block = (k + n_chunks - 1) // n_chunks
    for chunk in prange(n_chunks):
        cover_fit_block(
            V, normals, vv_indptr, vv_indices, rings, radius, min_cos, order, stride, first,
            centres, cover_indptr, cover_indices, chunk * block, min(k, (chunk + 1) * block),
            tensor, stats,
        )  # fmt: skip
    return tensor, stats
