r"""trimesh's ball curvature measures, ``trimesh.curvature.discrete_*_curvature_measure``.

.. code-block:: python

    from meshcurv.like import trimesh as tc   # instead of: from trimesh import curvature as tc
    K = tc.discrete_gaussian_curvature_measure(mesh, points, radius)
    H = tc.discrete_mean_curvature_measure(mesh, points, radius)

Both are *integrals* over the ball :math:`B(x, r)` (Cohen-Steiner and Morvan 2003), not
pointwise curvatures; ``mesh`` is a ``trimesh.Trimesh`` or a ``(V, F)`` pair, and trimesh is not
needed. The definitions are those of trimesh's ``curvature.py`` (version 4 and 5):

Gaussian measure
    :math:`\sum_{v:\ |p_v - x| \le r} \delta_v`, with trimesh's vertex defect
    :math:`\delta_v = 2\pi - \sum_f \theta_f(v)` (boundary vertices included; the three angles
    of a face with an angle below ``1e-8`` count as 0).
Mean measure
    :math:`\tfrac12 \sum_e |e \cap B(x, r)|\, \varphi_e\, s_e` over the edges shared by exactly
    two faces: :math:`\varphi_e \in [0, \pi]` the angle between the two unit face normals,
    :math:`s_e = +1` where the edge is convex (the far vertex of the second face lies less than
    ``1e-8`` above the plane of the first, with the faces in increasing index order) and
    :math:`-1` otherwise.

Both run over a uniform grid of cubes (vertices, and edge midpoints searched ``r`` plus half the
longest edge around each point), one point per loop iteration.

References
----------
D. Cohen-Steiner, J.-M. Morvan, "Restricted Delaunay triangulations and normal cycle",
Proceedings of the 19th Symposium on Computational Geometry, 2003, pp. 312-321.
doi:10.1145/777792.777839

M. Dawson-Haggerty et al., trimesh, https://trimesh.org (``trimesh/curvature.py``).
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import empty_floats, kernel, parallel_kernel, prange, threads_for
from ._input import check_points, check_radius, mesh_arrays
from ._search import build_grid, cell_of, grid_for, vertex_faces

__all__ = [
    "TOL_MERGE",
    "discrete_gaussian_curvature_measure",
    "discrete_mean_curvature_measure",
    "vertex_defects",
]

#: trimesh's ``tol.merge``: angles below it zero a face's angles; projections below it are convex.
TOL_MERGE = 1e-8
#: trimesh's ``tol.zero``: a face whose cross product is not longer than this has normal 0.
TOL_ZERO = 1e-13


@kernel
def _unit(x, y, z):
    """``(x, y, z) / |(x, y, z)|`` (multiplied by the reciprocal length, as trimesh does)."""
    length = math.sqrt(x * x + y * y + z * z)
    inverse = 1.0 / length if length > TOL_ZERO else length
    return x * inverse, y * inverse, z * inverse


@kernel
def vertex_defects_kernel(V, F):
    r"""Trimesh's vertex defects :math:`2\pi - \sum_f \theta_f(v)`.

    The angles are ``acos`` of the unit edge directions at corners 0 and 1, and
    :math:`\pi` minus those two at corner 2; a face with an angle below :data:`TOL_MERGE`
    contributes no angles.
    """
    D = np.full(V.shape[0], 2.0 * math.pi)
    for f in range(F.shape[0]):
        a, b, c = F[f, 0], F[f, 1], F[f, 2]
        ux, uy, uz = _unit(V[b, 0] - V[a, 0], V[b, 1] - V[a, 1], V[b, 2] - V[a, 2])
        vx, vy, vz = _unit(V[c, 0] - V[a, 0], V[c, 1] - V[a, 1], V[c, 2] - V[a, 2])
        wx, wy, wz = _unit(V[c, 0] - V[b, 0], V[c, 1] - V[b, 1], V[c, 2] - V[b, 2])
        angle0 = math.acos(min(1.0, max(-1.0, ux * vx + uy * vy + uz * vz)))
        angle1 = math.acos(min(1.0, max(-1.0, -ux * wx - uy * wy - uz * wz)))
        angle2 = math.pi - angle0 - angle1
        if angle0 < TOL_MERGE or angle1 < TOL_MERGE or angle2 < TOL_MERGE:
            continue
        D[a] -= angle0
        D[b] -= angle1
        D[c] -= angle2
    return D


def vertex_defects(V, F) -> np.ndarray:
    r"""Trimesh's ``mesh.vertex_defects``: :math:`2\pi` minus the angle sum at every vertex.

    Parameters
    ----------
    V : (n, 3) array_like of float
    F : (m, 3) array_like of int

    Returns
    -------
    (n,) float64
    """
    V, F = mesh_arrays((V, F), "trimesh.Trimesh", "vertices")
    return vertex_defects_kernel(V, F)


@parallel_kernel
def ball_sum_kernel(P, values, X, radius, lo, cell, dims, start):
    r""":math:`\sum_{p:\ |P_p - x| \le r} \text{values}_p` for every query point ``x`` in ``X``.

    ``P`` and ``values`` are in grid order: cell ``c`` holds the rows ``start[c]:start[c + 1]``.
    """
    out = empty_floats(X.shape[0])
    r2 = radius * radius
    reach = int(math.ceil(radius / cell))
    for q in prange(X.shape[0]):
        x0, x1, x2 = X[q, 0], X[q, 1], X[q, 2]
        i0 = cell_of(x0, lo, cell, dims, 0)
        j0 = cell_of(x1, lo, cell, dims, 1)
        k0 = cell_of(x2, lo, cell, dims, 2)
        total = 0.0
        for i in range(max(i0 - reach, 0), min(i0 + reach, dims[0] - 1) + 1):
            for j in range(max(j0 - reach, 0), min(j0 + reach, dims[1] - 1) + 1):
                base = (i * dims[1] + j) * dims[2]
                for k in range(max(k0 - reach, 0), min(k0 + reach, dims[2] - 1) + 1):
                    for t in range(start[base + k], start[base + k + 1]):
                        d0 = P[t, 0] - x0
                        d1 = P[t, 1] - x1
                        d2 = P[t, 2] - x2
                        if d0 * d0 + d1 * d1 + d2 * d2 <= r2:
                            total += values[t]
        out[q] = total
    return out


def discrete_gaussian_curvature_measure(mesh, points, radius: float) -> np.ndarray:
    r"""Gaussian curvature measure of the ball around each point: the sum of the vertex defects.

    .. math:: \Phi_K(x) = \sum_{v:\ |p_v - x| \le r} \Big(2\pi - \sum_{f \ni v}\theta_f(v)\Big)

    as ``trimesh.curvature.discrete_gaussian_curvature_measure`` (a closed ball, so
    ``radius=0`` with ``points=V`` returns the defects themselves).

    Parameters
    ----------
    mesh : trimesh.Trimesh or (V, F)
    points : (k, 3) array_like of float
        Ball centres.
    radius : float
        Ball radius, ``>= 0``.

    Returns
    -------
    (k,) float64

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
    >>> from meshcurv.like import trimesh as tc
    >>> s = icosphere(3)
    >>> K = tc.discrete_gaussian_curvature_measure((s.vertices, s.faces), [[0, 0, 0]], 2.0)
    >>> round(float(K[0] / (4 * np.pi)), 12)   # the whole sphere: Gauss-Bonnet
    1.0
    """
    V, F = mesh_arrays(mesh, "trimesh.Trimesh", "vertices")
    X = check_points(points)
    r = check_radius(radius)
    defects = vertex_defects_kernel(V, F)
    lo, cell, dims = grid_for(V, r)
    start, members = build_grid(V, lo, cell, dims)
    with threads_for(X.shape[0]):
        return ball_sum_kernel(V[members], defects[members], X, r, lo, cell, dims, start)


@kernel
def adjacent_face_pairs(F, n):
    """Trimesh's face adjacency: the edges with exactly two faces.

    Returns
    -------
    ends : (e, 2) int64
        The edge's vertices, smaller index first (trimesh's ``face_adjacency_edges``).
    pairs : (e, 2) int64
        The two faces, smaller index first (``face_adjacency``).
    far : (e,) int64
        The vertex of the second face off the edge (``face_adjacency_unshared[:, 1]``).
    """
    m = F.shape[0]
    vf_indptr, vf_faces = vertex_faces(F, n)
    # each pair is recorded once, from its first face: at most 3 m / 2 of them
    ends = np.empty((3 * m // 2 + 1, 2), np.int64)
    pairs = np.empty((3 * m // 2 + 1, 2), np.int64)
    far = np.empty(3 * m // 2 + 1, np.int64)
    e = 0
    for f in range(m):
        for c in range(3):
            a = min(F[f, c], F[f, (c + 1) % 3])
            b = max(F[f, c], F[f, (c + 1) % 3])
            if a == b:
                continue
            other = -1
            found = 0
            for p in range(vf_indptr[a], vf_indptr[a + 1]):
                g = vf_faces[p]
                if p > vf_indptr[a] and vf_faces[p - 1] == g:
                    continue
                if F[g, 0] == b or F[g, 1] == b or F[g, 2] == b:
                    found += 1
                    if g != f:
                        other = g
            if found != 2 or other < f:
                continue
            u = F[other, 0]
            if u == a or u == b:
                u = F[other, 1]
                if u == a or u == b:
                    u = F[other, 2]
            ends[e, 0] = a
            ends[e, 1] = b
            pairs[e, 0] = f
            pairs[e, 1] = other
            far[e] = u
            e += 1
    return ends[:e], pairs[:e], far[:e]


def _rowdot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise dot products, summed as trimesh sums them (``np.dot(a * b, ones)``)."""
    return np.dot(a * b, np.ones(a.shape[1]))


def signed_edge_angles(V: np.ndarray, F: np.ndarray, pairs, ends, far) -> np.ndarray:
    r"""``angle * sign`` of every adjacent face pair, in NumPy operations ordered as trimesh's.

    Unit normals :math:`(p_1 - p_0) \times (p_2 - p_1)` over their length (0 where the length is
    at most ``1e-13``), :math:`\varphi = |\arccos(\mathrm{clip}(n_f \cdot n_g))|`, sign ``+1``
    where :math:`(p_u - p_a) \cdot n_f <` :data:`TOL_MERGE`. Between two coplanar faces the angle
    is pure rounding (up to ``2e-8``: :math:`\arccos(1 - \epsilon)`), so it is computed with the
    same operations as trimesh to give the same values there.
    """
    p0, p1, p2 = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    crosses = np.cross(p1 - p0, p2 - p1)
    norm = np.sqrt(_rowdot(crosses, crosses))
    valid = norm > TOL_ZERO
    normals = np.zeros_like(crosses)
    normals[valid] = crosses[valid] * (norm[valid] ** -1).reshape(-1, 1)
    first = normals[pairs[:, 0]]
    angles = np.abs(np.arccos(np.clip(_rowdot(first, normals[pairs[:, 1]]), -1.0, 1.0)))
    convex = _rowdot(V[far] - V[ends[:, 0]], first) < TOL_MERGE
    return np.where(convex, angles, -angles)


@kernel
def segment_in_ball(s0, s1, s2, e0, e1, e2, x0, x1, x2, radius):
    r"""Length of the segment from ``s`` to ``e`` inside the ball ``B(x, radius)``.

    With :math:`L = e - s`, :math:`o = s - x`, the roots of :math:`|o + dL|^2 = r^2` clipped to
    :math:`[0, 1]`: :math:`(d_2 - d_1)|L|`, 0 when the discriminant is not positive.
    """
    lx, ly, lz = e0 - s0, e1 - s1, e2 - s2
    ox, oy, oz = s0 - x0, s1 - x1, s2 - x2
    ll = lx * lx + ly * ly + lz * lz
    lo = lx * ox + ly * oy + lz * oz
    oo = ox * ox + oy * oy + oz * oz
    disc = lo * lo - ll * (oo - radius * radius)
    if not disc > 0.0:
        return 0.0
    root = math.sqrt(disc)
    d1 = min(max((-lo - root) / ll, 0.0), 1.0)
    d2 = min(max((-lo + root) / ll, 0.0), 1.0)
    return (d2 - d1) * math.sqrt(ll)


@parallel_kernel
def mean_measure_kernel(S, E, weight, M, R, X, radius, half, lo, cell, dims, start):
    r""":math:`\tfrac12 \sum_e |e \cap B(x, r)|\, w_e` for every query point ``x`` in ``X``.

    Edges (from ``S[e]`` to ``E[e]``, weight ``weight[e]``, midpoint ``M[e]``, half-length
    ``R[e]``) are in grid order by midpoint; an edge can meet the ball only if its midpoint is
    within ``radius + R[e]`` of ``x`` (``half``, the largest ``R``, sets the cells searched).
    """
    out = empty_floats(X.shape[0])
    reach = int(math.ceil((radius + half) / cell))
    for q in prange(X.shape[0]):
        x0, x1, x2 = X[q, 0], X[q, 1], X[q, 2]
        i0 = cell_of(x0, lo, cell, dims, 0)
        j0 = cell_of(x1, lo, cell, dims, 1)
        k0 = cell_of(x2, lo, cell, dims, 2)
        total = 0.0
        for i in range(max(i0 - reach, 0), min(i0 + reach, dims[0] - 1) + 1):
            for j in range(max(j0 - reach, 0), min(j0 + reach, dims[1] - 1) + 1):
                base = (i * dims[1] + j) * dims[2]
                for k in range(max(k0 - reach, 0), min(k0 + reach, dims[2] - 1) + 1):
                    for t in range(start[base + k], start[base + k + 1]):
                        m0 = M[t, 0] - x0
                        m1 = M[t, 1] - x1
                        m2 = M[t, 2] - x2
                        if m0 * m0 + m1 * m1 + m2 * m2 > (radius + R[t]) ** 2:
                            continue
                        length = segment_in_ball(
                            S[t, 0], S[t, 1], S[t, 2], E[t, 0], E[t, 1], E[t, 2],
                            x0, x1, x2, radius,
                        )  # fmt: skip
                        if length != 0.0:
                            total += length * weight[t]
        out[q] = total / 2.0
    return out


def discrete_mean_curvature_measure(mesh, points, radius: float) -> np.ndarray:
    r"""Mean curvature measure of the ball around each point: edge length in the ball x angle.

    .. math:: \Phi_H(x) = \tfrac12 \sum_{e} |e \cap B(x, r)|\; \varphi_e\, s_e

    over the edges with exactly two faces (module docstring), as
    ``trimesh.curvature.discrete_mean_curvature_measure``. For a small ball on a smooth
    surface, :math:`\Phi_H \approx H \pi r^2`.

    Parameters
    ----------
    mesh : trimesh.Trimesh or (V, F)
    points : (k, 3) array_like of float
        Ball centres.
    radius : float
        Ball radius, ``>= 0``.

    Returns
    -------
    (k,) float64

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
    >>> from meshcurv.like import trimesh as tc
    >>> s = icosphere(4)
    >>> H = tc.discrete_mean_curvature_measure((s.vertices, s.faces), s.vertices[:1], 0.2)
    >>> bool(abs(H[0] / (np.pi * 0.2**2) - 1.0) < 0.05)
    True
    """
    V, F = mesh_arrays(mesh, "trimesh.Trimesh", "vertices")
    X = check_points(points)
    r = check_radius(radius)
    ends, pairs, far = adjacent_face_pairs(F, V.shape[0])
    if ends.shape[0] == 0:
        return np.zeros(X.shape[0])
    weight = signed_edge_angles(V, F, pairs, ends, far)
    mid = 0.5 * (V[ends[:, 0]] + V[ends[:, 1]])
    halves = 0.5 * np.sqrt(((V[ends[:, 0]] - V[ends[:, 1]]) ** 2).sum(axis=1))
    half = float(halves.max())
    # cubes of half the search reach: 5 x 5 x 5 of them cover less surface than 3 x 3 x 3 of
    # the full reach (0.69 times), and the midpoint test rejects most edges cheaply
    lo, cell, dims = grid_for(mid, 0.5 * (r + half))
    start, members = build_grid(mid, lo, cell, dims)
    ends = ends[members]
    with threads_for(X.shape[0]):
        return mean_measure_kernel(
            V[ends[:, 0]], V[ends[:, 1]], weight[members], mid[members], halves[members], X, r,
            half, lo, cell, dims, start,
        )  # fmt: skip
