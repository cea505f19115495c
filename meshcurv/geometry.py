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
adjacency ignores them (:mod:`meshcurv.topology`).
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import empty_bools, empty_floats, empty_vectors, kernel, parallel_kernel, prange

#: A face is degenerate when twice its area is at most this fraction of its longest edge squared
#: (for a sliver this is about the sine of its smallest angle).
DEGENERATE_FACE_RTOL = 1e-12
#: A face whose longest edge is shorter than this (absolute) length is degenerate as well, and its
#: corners count as coincident (angles pi/3). Below it the products of coordinate differences
#: (squared lengths, cross products) near the smallest normal float64 (~2e-308) lose their digits
#: to underflow, so area, angles and cotangents cannot be computed; above it every non-degenerate
#: face has twice its area above 1e-292, so no mixed area is subnormal and no K = defect / A
#: overflows. Only a tiny feature near the origin of a normal-sized mesh can be this small
#: (:data:`meshcurv._validate.MIN_EXTENT` rejects tiny meshes as a whole).
TINY_EDGE_LENGTH = 1e-140
TINY_EDGE_LENGTH_SQ = TINY_EDGE_LENGTH * TINY_EDGE_LENGTH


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
        dot0 = ab
        dot1 = aa - ab
        dot2 = bb - ab
        angles[f, 0] = math.atan2(twice_area, dot0)
        angles[f, 1] = math.atan2(twice_area, dot1)
        angles[f, 2] = math.atan2(twice_area, dot2)
        longest_sq = max(aa, bb, dd)
        tiny = longest_sq < TINY_EDGE_LENGTH_SQ  # corners coincide to float64 precision
        degenerate[f] = twice_area <= DEGENERATE_FACE_RTOL * longest_sq or tiny
        if degenerate[f]:  # no normal, no area, no cotangents
            for c in range(3):
                normals[f, c] = 0.0
                cots[f, c] = 0.0
            areas[f] = 0.0
            zero_a = ax == 0.0 and ay == 0.0 and az == 0.0  # p0 == p1
            zero_b = bx == 0.0 and by == 0.0 and bz == 0.0  # p0 == p2
            zero_d = dx == 0.0 and dy == 0.0 and dz == 0.0  # p1 == p2
            if (zero_a and zero_b) or tiny:
                angles[f, 0] = angles[f, 1] = angles[f, 2] = math.pi / 3.0
            elif zero_a:
                angles[f, 0] = angles[f, 1] = 0.5 * (math.pi - angles[f, 2])
            elif zero_b:
                angles[f, 0] = angles[f, 2] = 0.5 * (math.pi - angles[f, 1])
            elif zero_d:
                angles[f, 1] = angles[f, 2] = 0.5 * (math.pi - angles[f, 0])
            continue
        normals[f, 0] = cx / twice_area
        normals[f, 1] = cy / twice_area
        normals[f, 2] = cz / twice_area
        areas[f] = 0.5 * twice_area
        cots[f, 0] = dot0 / twice_area
        cots[f, 1] = dot1 / twice_area
        cots[f, 2] = dot2 / twice_area
    return normals, areas, angles, cots, degenerate


@parallel_kernel
def mean_edge_length_kernel(V, vv_indptr, vv_indices):
    """Mean length of the mesh edges (every edge is seen twice in the one-ring lists)."""
    n = vv_indptr.shape[0] - 1
    per_vertex = empty_floats(n)
    for v in prange(n):
        total = 0.0
        for p in range(vv_indptr[v], vv_indptr[v + 1]):
            w = vv_indices[p]
            dx = V[w, 0] - V[v, 0]
            dy = V[w, 1] - V[v, 1]
            dz = V[w, 2] - V[v, 2]
            total += math.sqrt(dx * dx + dy * dy + dz * dz)
        per_vertex[v] = total
    count = vv_indptr[n]
    return per_vertex.sum() / count if count > 0 else 0.0


@parallel_kernel
def touches_degenerate_face(degenerate, vf_indptr, vf_indices):
    """Flag each vertex that has at least one degenerate incident face."""
    n = vf_indptr.shape[0] - 1
    out = np.zeros(n, np.bool_)
    for v in prange(n):
        for p in range(vf_indptr[v], vf_indptr[v + 1]):
            if degenerate[vf_indices[p]]:
                out[v] = True
    return out
