r"""Face geometry: unit normals, areas, corner angles and corner cotangents of every triangle.

One cross product per face gives everything: for the face ``(p0, p1, p2)``

.. math::

    \mathbf{c} = (p_1 - p_0) \times (p_2 - p_0), \qquad 2A = \lVert \mathbf{c} \rVert,
    \qquad \mathbf{n} = \mathbf{c} / 2A,

and at every corner, with ``u`` and ``w`` the two edge vectors leaving it,
``|u x w| = 2A``, so

.. math::

    \theta = \operatorname{atan2}(2A,\; u \cdot w), \qquad
    \cot\theta = \frac{u \cdot w}{2A}.

``atan2`` stays accurate for angles near 0 and pi, where ``acos`` of a cosine loses half the digits.

Degenerate faces
----------------
A face is *degenerate* when ``2A <= DEGENERATE_FACE_RTOL * (longest edge)^2`` (collinear vertices,
a zero-length edge, a repeated vertex index). The test is relative, so scaling the mesh never
changes it. A face whose longest edge is below ``TINY_EDGE_LENGTH`` (1e-140, absolute) is
degenerate too, with its corners taken as coincident: its squared lengths would underflow float64.
A degenerate face gets normal 0, area 0 and cotangents 0: it contributes no area, no
normal and no cotangent weight, so it cannot make its neighbours' values infinite.

It does contribute its corner angles, which always add up to pi: for collinear corners these are
the ``atan2`` values (0, 0 and pi at the corner between the other two), the limit of a flattening
triangle. Keeping them keeps the discrete Gauss-Bonnet theorem exact (the angle defects of a closed
mesh sum to ``2 pi chi`` with or without degenerate faces) and gives ``K = 0`` at a vertex that lies
on the straight edge of a flat sliver (dropping the angle pi would give ``K = pi / A`` there).
Where an edge has length exactly 0 the two angles at its ends are undefined (``atan2(0, 0)``);
they share what the third angle leaves, ``(pi - theta) / 2`` each (``pi / 3`` each when all three
corners coincide). Faces with a repeated vertex index never reach this module's consumers: the
adjacency ignores them (:mod:`meshcurv.mesh.topology`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._jit import empty_bools, empty_floats, empty_vectors, kernel, parallel_kernel, prange
from ..config import DEGENERATE_FACE_RTOL, TINY_EDGE_LENGTH_SQ


@kernel
def norm3(x, y, z):
    """``sqrt(x^2 + y^2 + z^2)`` without under- or overflow of the squares.

    The vector is divided by its largest component first, so the result is accurate whenever it
    is representable (a cross product is a length squared: squaring it again would underflow for
    edges below ~1e-77 and overflow above ~1e77).
    """
    big = max(abs(x), abs(y), abs(z))
    if not big > 0.0 or big == math.inf:
        return big  # 0, inf or NaN
    x /= big
    y /= big
    z /= big
    return big * math.sqrt(x * x + y * y + z * z)


@kernel
def face_frame(V, F, f):
    """The one cross product of face ``f`` and the dot products at its corners.

    Returns
    -------
    (cx, cy, cz, twice_area, dot0, dot1, dot2, degenerate)
        ``c = (p1 - p0) x (p2 - p0)``, ``2A = |c|``, ``dot_i = u . w`` at corner ``i`` (``u``,
        ``w`` the edges leaving it) and whether the face is degenerate
        (``2A <= DEGENERATE_FACE_RTOL * longest^2``, or longest edge below
        ``TINY_EDGE_LENGTH``).
    """
    i0, i1, i2 = F[f, 0], F[f, 1], F[f, 2]
    # a = p1 - p0, b = p2 - p0, d = p2 - p1
    ax, ay, az = V[i1, 0] - V[i0, 0], V[i1, 1] - V[i0, 1], V[i1, 2] - V[i0, 2]
    bx, by, bz = V[i2, 0] - V[i0, 0], V[i2, 1] - V[i0, 1], V[i2, 2] - V[i0, 2]
    dx, dy, dz = bx - ax, by - ay, bz - az
    cx, cy, cz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
    twice_area = norm3(cx, cy, cz)
    aa = ax * ax + ay * ay + az * az
    bb = bx * bx + by * by + bz * bz
    dd = dx * dx + dy * dy + dz * dz
    ab = ax * bx + ay * by + az * bz
    # corner dot products: at p0 (p1-p0).(p2-p0); at p1 (p2-p1).(p0-p1); at p2 (p0-p2).(p1-p2)
    longest_sq = max(aa, bb, dd)
    tiny = longest_sq < TINY_EDGE_LENGTH_SQ  # corners coincide to float64 precision
    degenerate = twice_area <= DEGENERATE_FACE_RTOL * longest_sq or tiny
    return cx, cy, cz, twice_area, ab, aa - ab, bb - ab, degenerate


@kernel
def degenerate_face_angles(V, F, f, twice_area, dot0, dot1, dot2):
    """The three corner angles of a degenerate face: ``atan2`` values, shared where undefined.

    At both ends of an edge of length exactly 0 the angle is ``(pi - theta) / 2``, with
    ``theta`` the third angle (``pi / 3`` each when all three corners coincide, or when the
    longest edge is below ``TINY_EDGE_LENGTH``).
    """
    theta0 = math.atan2(twice_area, dot0)
    theta1 = math.atan2(twice_area, dot1)
    theta2 = math.atan2(twice_area, dot2)
    i0, i1, i2 = F[f, 0], F[f, 1], F[f, 2]
    ax, ay, az = V[i1, 0] - V[i0, 0], V[i1, 1] - V[i0, 1], V[i1, 2] - V[i0, 2]
    bx, by, bz = V[i2, 0] - V[i0, 0], V[i2, 1] - V[i0, 1], V[i2, 2] - V[i0, 2]
    zero_a = ax == 0.0 and ay == 0.0 and az == 0.0  # p0 == p1
    zero_b = bx == 0.0 and by == 0.0 and bz == 0.0  # p0 == p2
    zero_d = bx - ax == 0.0 and by - ay == 0.0 and bz - az == 0.0  # p1 == p2 (as rounded)
    dx, dy, dz = bx - ax, by - ay, bz - az
    longest_sq = max(ax * ax + ay * ay + az * az, bx * bx + by * by + bz * bz)
    tiny = max(longest_sq, dx * dx + dy * dy + dz * dz) < TINY_EDGE_LENGTH_SQ
    if (zero_a and zero_b) or tiny:  # all corners coincide (to float64 precision)
        theta0 = theta1 = theta2 = math.pi / 3.0
    elif zero_a:
        theta0 = theta1 = 0.5 * (math.pi - theta2)
    elif zero_b:
        theta0 = theta2 = 0.5 * (math.pi - theta1)
    elif zero_d:
        theta1 = theta2 = 0.5 * (math.pi - theta0)
    return theta0, theta1, theta2


@kernel
def corner_angle(V, F, f, c, twice_area, dot0, dot1, dot2, degenerate):
    """Interior angle at corner ``c`` of face ``f``: ``atan2(2A, u . w)`` (module docstring)."""
    if degenerate:
        theta0, theta1, theta2 = degenerate_face_angles(V, F, f, twice_area, dot0, dot1, dot2)
        return theta0 if c == 0 else (theta1 if c == 1 else theta2)
    return math.atan2(twice_area, dot0 if c == 0 else (dot1 if c == 1 else dot2))


@parallel_kernel
def face_geometry_kernel(V, F):
    """Per-face unit normal, area, corner angles and corner cotangents.

    Parameters
    ----------
    V : (n, 3) float64
        Vertex positions.
    F : (m, 3) int64
        Triangles; corner ``c`` of face ``f`` is vertex ``F[f, c]``.

    Returns
    -------
    normals : (m, 3) float64
        ``c / |c|`` with ``c = (p1 - p0) x (p2 - p0)``; 0 for degenerate faces.
    areas : (m,) float64
        ``|c| / 2``; 0 for degenerate faces.
    angles : (m, 3) float64
        Interior angle at each corner, ``atan2(|c|, u . w)``; at both ends of an edge of length
        exactly 0, ``(pi - theta) / 2`` with ``theta`` the third angle, so they sum to pi.
    cots : (m, 3) float64
        Cotangent at each corner, ``u . w / |c|``; 0 for degenerate faces.
    degenerate : (m,) bool
        ``|c| <= DEGENERATE_FACE_RTOL * (longest edge)^2``.
    """
    m = F.shape[0]
    normals = empty_vectors(m)
    areas = empty_floats(m)
    angles = empty_vectors(m)
    cots = empty_vectors(m)
    degenerate = empty_bools(m)
    for f in prange(m):
        cx, cy, cz, twice_area, dot0, dot1, dot2, is_degenerate = face_frame(V, F, f)
        degenerate[f] = is_degenerate
        if is_degenerate:  # no normal, no area, no cotangents; limit angles
            theta0, theta1, theta2 = degenerate_face_angles(V, F, f, twice_area, dot0, dot1, dot2)
            angles[f, 0], angles[f, 1], angles[f, 2] = theta0, theta1, theta2
            for c in range(3):
                normals[f, c] = 0.0
                cots[f, c] = 0.0
            areas[f] = 0.0
            continue
        angles[f, 0] = math.atan2(twice_area, dot0)
        angles[f, 1] = math.atan2(twice_area, dot1)
        angles[f, 2] = math.atan2(twice_area, dot2)
        normals[f, 0] = cx / twice_area
        normals[f, 1] = cy / twice_area
        normals[f, 2] = cz / twice_area
        areas[f] = 0.5 * twice_area
        cots[f, 0] = dot0 / twice_area
        cots[f, 1] = dot1 / twice_area
        cots[f, 2] = dot2 / twice_area
    return normals, areas, angles, cots, degenerate


@kernel
def edge_length_sum_at(V, vv_indptr, vv_indices, v):
    """Sum of the lengths of the edges at ``v``, and whether one of them has length 0.

    "Length 0" is to float64 precision: below ``TINY_EDGE_LENGTH`` (as
    :func:`meshcurv.mesh.topology.coincident_neighbour_kernel`).
    """
    total = 0.0
    coincident = False
    for p in range(vv_indptr[v], vv_indptr[v + 1]):
        w = vv_indices[p]
        dx = V[w, 0] - V[v, 0]
        dy = V[w, 1] - V[v, 1]
        dz = V[w, 2] - V[v, 2]
        sq = dx * dx + dy * dy + dz * dz
        if sq < TINY_EDGE_LENGTH_SQ:
            coincident = True
        total += math.sqrt(sq)
    return total, coincident


@kernel
def mean_of_edge_lengths(per_vertex, count):
    """``sum(per_vertex) / count`` (every edge is seen twice in the one-ring lists), or 0."""
    return per_vertex.sum() / count if count > 0 else 0.0


@parallel_kernel
def mean_edge_length_kernel(V, vv_indptr, vv_indices):
    """Mean length of the mesh edges (every edge is seen twice in the one-ring lists)."""
    n = vv_indptr.shape[0] - 1
    per_vertex = empty_floats(n)
    for v in prange(n):
        per_vertex[v], _ = edge_length_sum_at(V, vv_indptr, vv_indices, v)
    return mean_of_edge_lengths(per_vertex, vv_indptr[n])


@dataclass(frozen=True, eq=False)
class FaceGeometry:
    """Per-face quantities (see :mod:`meshcurv.stages.geometry`).

    Attributes
    ----------
    normals : (m, 3) float64
        Unit face normals (0 for degenerate faces).
    areas : (m,) float64
        Face areas (0 for degenerate faces).
    angles : (m, 3) float64
        Corner angles in radians; ``angles[f, c]`` is at vertex ``faces[f, c]``.
    cots : (m, 3) float64
        Corner cotangents (0 for degenerate faces).
    degenerate : (m,) bool
        Zero area relative to the longest edge (``geometry.DEGENERATE_FACE_RTOL``).
    """

    normals: np.ndarray
    areas: np.ndarray
    angles: np.ndarray
    cots: np.ndarray
    degenerate: np.ndarray
