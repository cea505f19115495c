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
    r = 0
    for d in range(1, order + 1):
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
    m = basis_exponents(order, ex, ey)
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
def patch_coordinates(v, V, normals, patch, count, xs, ys, zs):
    """Coordinates of the patch's neighbours in the frame of ``v``, divided by their RMS distance.

    ``(x_q, y_q, z_q) = ((p_j - p_v) . t1, (p_j - p_v) . t2, (p_j - p_v) . n) / rho`` for the
    neighbours ``j = patch[1:count]``, with ``rho`` the root mean square of ``|p_j - p_v|``:
    the fit then sees coordinates of order one whatever the scale of the mesh. Returns ``rho``;
    0 when every neighbour sits on ``p_v`` (nothing to fit).
    """
    nx, ny, nz = normals[v, 0], normals[v, 1], normals[v, 2]
    px, py, pz = V[v, 0], V[v, 1], V[v, 2]
    neighbours = count - 1
    sq = 0.0
    for q in range(1, count):
        j = patch[q]
        dx = V[j, 0] - px
        dy = V[j, 1] - py
        dz = V[j, 2] - pz
        xs[q - 1] = dx
        ys[q - 1] = dy
        zs[q - 1] = dz
        sq += dx * dx + dy * dy + dz * dz
    if not sq > 0.0:
        return 0.0
    rho = math.sqrt(sq / neighbours)
    t1x, t1y, t1z, t2x, t2y, t2z = tangent_frame(nx, ny, nz)
    for q in range(neighbours):
        dx = xs[q] / rho
        dy = ys[q] / rho
        dz = zs[q] / rho
        xs[q] = dx * t1x + dy * t1y + dz * t1z
        ys[q] = dx * t2x + dy * t2y + dz * t2z
        zs[q] = dx * nx + dy * ny + dz * nz
    return rho


@kernel
def fit_jet(order, xs, ys, zs, neighbours, mom, rhs, w, wx, ex, ey, A):
    """Least-squares jet of the highest degree up to ``order`` that the samples determine.

    The degree starts at ``order`` and is lowered while the patch has fewer than
    :data:`.JET_MIN_NEIGHBOURS` neighbours for it, then while the normal equations are singular
    (:func:`fit_height_polynomial`), down to 2. Returns the number of coefficients ``m`` of the
    fit that succeeded (they are in ``A[:m, m]``: ``d, e, a, b, c, ...`` for ``x, y, x^2, xy,
    y^2, ...``), or 0 when even the quadric is undetermined.
    """
    deg = order
    while deg > 2 and neighbours < JET_MIN_NEIGHBOURS[deg]:
        deg -= 1
    if deg == 4:
        quartic_moments(xs, ys, zs, neighbours, mom, rhs)
    elif deg == 2:
        quadratic_moments(xs, ys, zs, neighbours, mom, rhs)
    else:
        height_moments(deg, xs, ys, zs, neighbours, mom, rhs, w, wx)
    m = 0
    while m == 0 and deg >= 2:
        m = fit_height_polynomial(deg, mom, rhs, ex, ey, A)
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
    the tests check that both give the same numbers.
    """
    n = V.shape[0]
    nan = np.nan
    if not (
        math.isfinite(normals[v, 0]) and math.isfinite(normals[v, 1])
        and math.isfinite(normals[v, 2])
    ):  # fmt: skip
        return nan, nan, nan
    stamp = np.zeros(n, np.int64)
    patch = np.empty(n, np.int64)
    count = gather_patch(v, V, normals, vv_indptr, vv_indices, rings, radius, min_cos, stamp, patch)
    neighbours = count - 1
    if neighbours < JET_MIN_NEIGHBOURS[2]:
        return nan, nan, nan
    xs, ys, zs = np.empty(neighbours), np.empty(neighbours), np.empty(neighbours)
    rho = patch_coordinates(v, V, normals, patch, count, xs, ys, zs)
    if rho == 0.0:
        return nan, nan, nan
    mom, rhs, A = np.zeros((9, 9)), np.zeros((5, 5)), np.zeros((14, 15))
    ex, ey = np.zeros(14, np.int64), np.zeros(14, np.int64)
    w, wx = np.empty(neighbours), np.empty(neighbours)
    m = fit_jet(order, xs, ys, zs, neighbours, mom, rhs, w, wx, ex, ey, A)
    if m == 0:
        return nan, nan, nan
    return graph_shape_operator(A[2, m] / rho, A[3, m] / rho, A[4, m] / rho, A[0, m], A[1, m])


@kernel
def height_fit_block(
    V, normals, vv_indptr, vv_indices, rings, radius, min_cos, order, start, stop, tensor
):
    """:func:`jet_at` for the vertices ``start <= v < stop``, with scratch allocated once.

    One thread's share of :func:`height_fit_tensor_kernel`: the stamp array is not cleared
    between vertices (it marks with ``v + 1``), the sample arrays grow when a patch is larger
    than they are.
    """
    n = normals.shape[0]
    stamp = np.zeros(n, np.int64)
    patch = np.empty(n, np.int64)
    xs, ys, zs, w, wx = np.empty(64), np.empty(64), np.empty(64), np.empty(64), np.empty(64)
    mom, rhs, A = np.zeros((9, 9)), np.zeros((5, 5)), np.zeros((14, 15))
    ex, ey = np.zeros(14, np.int64), np.zeros(14, np.int64)
    for v in range(start, stop):
        tensor[v, 0] = tensor[v, 1] = tensor[v, 2] = np.nan  # unless the fit below succeeds
        if not (
            math.isfinite(normals[v, 0]) and math.isfinite(normals[v, 1])
            and math.isfinite(normals[v, 2])
        ):  # fmt: skip
            continue
        count = gather_patch(
            v, V, normals, vv_indptr, vv_indices, rings, radius, min_cos, stamp, patch
        )
        neighbours = count - 1
        if neighbours < JET_MIN_NEIGHBOURS[2]:
            continue
        if neighbours > xs.shape[0]:  # rare: a big patch (large radius or many rings)
            xs, ys, zs = (
                np.empty(2 * neighbours),
                np.empty(2 * neighbours),
                np.empty(2 * neighbours),
            )
            w, wx = np.empty(2 * neighbours), np.empty(2 * neighbours)
        rho = patch_coordinates(v, V, normals, patch, count, xs, ys, zs)
        if rho == 0.0:
            continue
        m = fit_jet(order, xs, ys, zs, neighbours, mom, rhs, w, wx, ex, ey, A)
        if m == 0:
            continue
        s11, s12, s22 = graph_shape_operator(
            A[2, m] / rho, A[3, m] / rho, A[4, m] / rho, A[0, m], A[1, m]
        )
        tensor[v, 0] = s11
        tensor[v, 1] = s12
        tensor[v, 2] = s22


@parallel_kernel
def height_fit_tensor_kernel(
    V, normals, vv_indptr, vv_indices, rings, radius, min_cos, order, n_chunks
):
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

    Returns
    -------
    tensor : (n, 3) float64
        ``(s11, s12, s22)`` in the frame ``(t1, t2)`` of each vertex normal; NaN rows where
        the fit fails.
    """
    n = normals.shape[0]
    tensor = empty_vectors(n)
    block = (n + n_chunks - 1) // n_chunks
    for chunk in prange(n_chunks):
        height_fit_block(
            V, normals, vv_indptr, vv_indices, rings, radius, min_cos, order,
            chunk * block, min(n, (chunk + 1) * block), tensor,
        )  # fmt: skip
    return tensor
