r"""Vertex normals and the local tangent frame (t1, t2, n) at each vertex.

The vertex normal is a weighted average of the unit normals of the incident faces,

.. math::

    \mathbf{n}_v = \frac{\sum_{f \ni v} w_f\, \mathbf{n}_f}
                         {\lVert \sum_{f \ni v} w_f\, \mathbf{n}_f \rVert},

with ``w_f`` the corner angle of ``f`` at ``v`` (``"angle"``, the default: Thürmer and Wüthrich
1998, the weighting of the btm-framework curvature-module article), the face area (``"area"``),
1 (``"uniform"``), or
``sin(theta) / (|u| |w|)`` with ``u, w`` the two edges of ``f`` leaving ``v`` (``"max"``: Max 1999;
exact for any mesh whose vertices lie on a sphere, which is why the principal fit uses it).
Degenerate faces are skipped. Where the sum vanishes (an isolated vertex, all faces degenerate,
or normals that cancel) the normal is NaN and the vertex is flagged ``NORMAL_UNDEFINED``. "Vanishes"
is relative: ``|sum w_f n_f| <= NORMAL_CANCEL_RTOL * sum w_f``, so a direction that is only rounding
noise left over from opposite face normals (a folded or wrongly wound fan) is not reported, and the
test does not depend on the mesh scale.

References
----------
G. Thürmer, C. A. Wüthrich, "Computing vertex normals from polygonal facets", Journal of Graphics
Tools 3(1), 1998. doi:10.1080/10867651.1998.10487487 --
N. Max, "Weights for computing vertex normals from facet normals", Journal of Graphics Tools 4(2),
1999. doi:10.1080/10867651.1999.10487501
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import empty_vectors, kernel, parallel_kernel, prange
from ..config import NORMAL_CANCEL_RTOL
from ..mesh.adjacency import other_vertices
from .geometry import norm3

#: Codes for the ``weighting`` argument of :func:`vertex_normals_kernel`.
WEIGHTINGS = {"angle": 0, "area": 1, "uniform": 2, "max": 3}


@kernel
def normal_weight(weighting, theta, area, V, v, j, k):
    """Weight of face ``(v, j, k)`` (corner angle ``theta`` at ``v``, area) in the normal of ``v``.

    ``weighting``: 0 angle ``theta``, 1 area, 2 uniform 1, 3 Max ``sin(theta) / (|u| |w|)``
    ``= 2 area / (|u|^2 |w|^2)`` with ``u = p_j - p_v``, ``w = p_k - p_v``.
    """
    if weighting == 0:
        return theta
    if weighting == 1:
        return area
    if weighting == 2:
        return 1.0
    uu = 0.0
    ww = 0.0
    for d in range(3):
        uu += (V[j, d] - V[v, d]) ** 2
        ww += (V[k, d] - V[v, d]) ** 2
    return 2.0 * area / uu / ww  # no length^4 product: it under/overflows


@kernel
def unit_normal(sx, sy, sz, total_weight):
    """``s / |s|``, or NaN where the weighted sum vanishes (``|s| <= NORMAL_CANCEL_RTOL sum w``)."""
    length = norm3(sx, sy, sz)
    if length > NORMAL_CANCEL_RTOL * total_weight and length < math.inf:
        return sx / length, sy / length, sz / length
    return np.nan, np.nan, np.nan


@parallel_kernel
def vertex_normals_kernel(
    V, F, face_normals, areas, angles, degenerate, vf_indptr, vf_indices, vf_corner, weighting
):
    """Weighted average of incident face normals, normalised (NaN where it vanishes).

    Parameters
    ----------
    V : (n, 3) float64
    F : (m, 3) int64
    face_normals : (m, 3) float64
    areas : (m,) float64
    angles : (m, 3) float64
        Corner angles.
    degenerate : (m,) bool
    vf_indptr, vf_indices, vf_corner : CSR vertex -> faces (see ``adjacency.vertex_face_csr``).
    weighting : int
        0 angle, 1 area, 2 uniform, 3 max (see :data:`WEIGHTINGS`).

    Returns
    -------
    normals : (n, 3) float64
    """
    n = vf_indptr.shape[0] - 1
    normals = empty_vectors(n)
    for v in prange(n):
        sx = 0.0
        sy = 0.0
        sz = 0.0
        total_weight = 0.0
        for p in range(vf_indptr[v], vf_indptr[v + 1]):
            f = vf_indices[p]
            if degenerate[f]:
                continue
            j, k = other_vertices(F, f, vf_corner[p])
            w = normal_weight(weighting, angles[f, vf_corner[p]], areas[f], V, v, j, k)
            sx += w * face_normals[f, 0]
            sy += w * face_normals[f, 1]
            sz += w * face_normals[f, 2]
            total_weight += w
        normals[v, 0], normals[v, 1], normals[v, 2] = unit_normal(sx, sy, sz, total_weight)
    return normals


@kernel
def tangent_frame(nx, ny, nz):
    """An orthonormal tangent basis ``t1, t2`` with ``(t1, t2, n)`` right-handed.

    ``t1 = normalize(n x e_a)`` where ``e_a`` is the coordinate axis least aligned with ``n``
    (smallest ``|n_a|``, ties to the lower index), so the cross product never nearly vanishes;
    ``t2 = n x t1``.

    Returns
    -------
    (t1x, t1y, t1z, t2x, t2y, t2z) : six floats
    """
    ax, ay, az = abs(nx), abs(ny), abs(nz)
    if ax <= ay and ax <= az:  # e_x: n x e_x = (0, nz, -ny)
        t1x, t1y, t1z = 0.0, nz, -ny
    elif ay <= az:  # e_y: n x e_y = (-nz, 0, nx)
        t1x, t1y, t1z = -nz, 0.0, nx
    else:  # e_z: n x e_z = (ny, -nx, 0)
        t1x, t1y, t1z = ny, -nx, 0.0
    length = math.sqrt(t1x * t1x + t1y * t1y + t1z * t1z)
    t1x /= length
    t1y /= length
    t1z /= length
    t2x = ny * t1z - nz * t1y
    t2y = nz * t1x - nx * t1z
    t2z = nx * t1y - ny * t1x
    return t1x, t1y, t1z, t2x, t2y, t2z
