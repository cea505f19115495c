r"""VTK's ``vtkCurvatures`` filter, as ``pyvista.PolyData.curvature(curv_type)`` returns it.

.. code-block:: python

    from meshcurv.like import vtk
    H = vtk.curvature(mesh, "mean")          # instead of: mesh.curvature("mean")
    K = vtk.curvature((V, F), "gaussian")

The formulas are those of ``vtkCurvatures.cxx``, with the operations in VTK 9.7's order (its
corner angles are ``atan2`` of cross and dot products, its areas half the length of the normal's
cross product), so that the mean, maximum and minimum agree with VTK 9.7.2 to the last bit and
the Gaussian curvature (computed with two ``acos`` per face, twice as fast) to 1e-12:

Gaussian
    :math:`K_v = 3\,(2\pi - \sum_f \theta_f(v)) / \sum_{f \ni v} A_f`: the angle defect over a
    *third of the total* area of the incident faces (not a Voronoi area); 0 where that area is 0.
    Boundary vertices get the same formula (so ``K`` is large there on an open mesh).
Mean
    every edge with exactly two faces ``f < g`` contributes
    :math:`h_e = 3\,|e|\,\varphi_e / (A_f + A_g)` to both its end points, :math:`\varphi_e` the
    signed angle between the two face normals (``atan2`` of the sine along the edge direction
    in ``f``'s winding and the cosine); :math:`H_v = \tfrac12 \cdot \text{mean of } h_e` over those
    edges at ``v``, 0 at a vertex with none. Positive on a sphere wound outwards.
Maximum, minimum
    :math:`H \pm \sqrt{H^2 - K}`, and ``H`` where :math:`H^2 < K` (VTK 9 assigns the mean
    curvature there; VTK 8 assigned 0).

References
----------
Kitware, The Visualization Toolkit (VTK), ``Filters/General/vtkCurvatures.cxx``,
https://vtk.org/doc/nightly/html/classvtkCurvatures.html (version 9.7).
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import (
    empty_floats,
    empty_ints,
    kernel,
    parallel_blocks,
    parallel_kernel,
    prange,
    threads_for,
)
from ._input import mesh_arrays
from ._search import vertex_faces
from ._triangle import corner_cross, cross, face_edges

__all__ = ["CURVATURE_KINDS", "curvature"]

#: The ``kind`` values, as pyvista spells them (any capitalisation is accepted).
CURVATURE_KINDS = ("mean", "gaussian", "maximum", "minimum")

_TWO_PI = 2.0 * math.pi


@kernel
def triangle_normal_area(V, a, b, c):
    r"""VTK's unit normal and area of the triangle ``(a, b, c)`` from one cross product.

    .. math:: m = (p_c - p_b) \times (p_a - p_b), \qquad n = m / |m|, \qquad A = |m| / 2

    (``n`` stays zero when ``m`` is zero).
    """
    nx, ny, nz = corner_cross(V, b, c, a)
    length = math.sqrt(nx * nx + ny * ny + nz * nz)
    if length != 0.0:
        return nx / length, ny / length, nz / length, 0.5 * length
    return nx, ny, nz, 0.5 * length


@kernel
def _unit(x, y, z):
    """``(x, y, z)`` divided by its length and the length (unchanged when it is 0)."""
    length = math.sqrt(x * x + y * y + z * z)
    if length != 0.0:
        return x / length, y / length, z / length, length
    return x, y, z, length


@kernel
def exterior_angle(ax, ay, az, bx, by, bz):
    r""":math:`\pi - \angle(a, b)`, with the angle of VTK's ``vtkMath::AngleBetweenVectors``.

    .. math:: \angle(a, b) = \operatorname{atan2}(|a \times b|, a \cdot b)
    """
    cx, cy, cz = cross(ax, ay, az, bx, by, bz)
    return math.pi - math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz), ax * bx + ay * by + az * bz)


@kernel
def _defect_and_area_start(n):
    r"""The sums of the Gaussian kernels before the first face: :math:`2\pi` and 0 per vertex."""
    K = empty_floats(n)
    dA = empty_floats(n)
    K[:] = _TWO_PI
    dA[:] = 0.0
    return K, dA


@kernel
def gaussian_kernel(V, F):
    r"""VTK's Gaussian curvature :math:`3 (2\pi - \sum\theta) / \sum A` (0 where the area sum is 0).

    With the edges :math:`e_0 = v_1 - v_0, e_1 = v_2 - v_1, e_2 = v_0 - v_2` around the face, the
    corner angle at :math:`v_0` is :math:`\pi - \angle(e_2, e_0)` (:func:`exterior_angle`), and
    likewise at :math:`v_1, v_2`; areas by :func:`triangle_normal_area`. These are the operations
    of VTK 9's ``vtkCurvatures``, in its order, so the values agree to the last bit.
    """
    K, dA = _defect_and_area_start(V.shape[0])
    for f in range(F.shape[0]):
        v0, v1, v2 = F[f, 0], F[f, 1], F[f, 2]
        e0x, e0y, e0z, e1x, e1y, e1z, e2x, e2y, e2z = face_edges(V, v0, v1, v2)
        A = triangle_normal_area(V, v0, v1, v2)[3]
        dA[v0] += A
        dA[v1] += A
        dA[v2] += A
        K[v0] -= exterior_angle(e2x, e2y, e2z, e0x, e0y, e0z)
        K[v1] -= exterior_angle(e0x, e0y, e0z, e1x, e1y, e1z)
        K[v2] -= exterior_angle(e1x, e1y, e1z, e2x, e2y, e2z)
    for v in range(K.shape[0]):
        K[v] = 3.0 * K[v] / dA[v] if dA[v] > 0.0 else 0.0
    return K


@kernel
def gaussian_fast_kernel(V, F):
    r"""The same Gaussian curvature with two ``acos`` per face instead of three ``atan2``.

    :math:`\theta_0 = \arccos(-e_2 \cdot e_0 / |e_2||e_0|)`, likewise :math:`\theta_1`,
    :math:`\theta_2 = \pi - \theta_0 - \theta_1`, and the area from the squared edge lengths
    :math:`p, q, r`: :math:`\tfrac14\sqrt{|4pq - (p + q - r)^2|}`. Agrees with
    :func:`gaussian_kernel` to rounding (1e-12 relative at a million vertices) in about half
    the time; ``curvature(mesh, "gaussian")`` uses it. The extremes use :func:`gaussian_kernel`:
    :math:`\sqrt{H^2 - K}` turns a last-bit difference of ``K`` into one of 1e-8 where
    :math:`H^2 \approx K`.
    """
    K, dA = _defect_and_area_start(V.shape[0])
    for f in range(F.shape[0]):
        v0, v1, v2 = F[f, 0], F[f, 1], F[f, 2]
        e0x, e0y, e0z, e1x, e1y, e1z, e2x, e2y, e2z = face_edges(V, v0, v1, v2)
        p = e0x * e0x + e0y * e0y + e0z * e0z
        q = e1x * e1x + e1y * e1y + e1z * e1z
        r = e2x * e2x + e2y * e2y + e2z * e2z
        cos0 = (e2x * e0x + e2y * e0y + e2z * e0z) / math.sqrt(r * p)
        cos1 = (e0x * e1x + e0y * e1y + e0z * e1z) / math.sqrt(p * q)
        angle0 = math.acos(-min(1.0, max(-1.0, cos0)))
        angle1 = math.acos(-min(1.0, max(-1.0, cos1)))
        A = 0.25 * math.sqrt(abs(4.0 * p * q - (p + q - r) * (p + q - r)))
        dA[v0] += A
        dA[v1] += A
        dA[v2] += A
        K[v0] -= angle0
        K[v1] -= angle1
        K[v2] -= math.pi - angle0 - angle1
    for v in range(K.shape[0]):
        K[v] = 3.0 * K[v] / dA[v] if dA[v] > 0.0 else 0.0
    return K


@kernel
def mean_kernel(V, F):
    """VTK's mean curvature (module docstring): edge terms over manifold edges, then averaged.

    An edge ``(v_l, v_r)`` of face ``f`` counts when exactly one other face ``g`` has both end
    points, and is computed once, from the face with the lower index; ``f``'s normal and area
    from its corners in the order ``(v_l, v_r, v_o)``, ``g``'s in its own order, as VTK does.
    """
    n = V.shape[0]
    vf_indptr, vf_faces = vertex_faces(F, n)
    H = empty_floats(n)
    count = empty_ints(n)
    H[:] = 0.0
    count[:] = 0
    for f in range(F.shape[0]):
        for c in range(3):
            vl = F[f, c]
            vr = F[f, (c + 1) % 3]
            vo = F[f, (c + 2) % 3]
            other = -1
            found = 0
            for p in range(vf_indptr[vl], vf_indptr[vl + 1]):
                g = vf_faces[p]
                if g == f or (p > vf_indptr[vl] and vf_faces[p - 1] == g):
                    continue
                if F[g, 0] == vr or F[g, 1] == vr or F[g, 2] == vr:
                    other = g
                    found += 1
            if found != 1 or other < f:
                continue
            nfx, nfy, nfz, Af = triangle_normal_area(V, vl, vr, vo)
            ex, ey, ez, length = _unit(
                V[vr, 0] - V[vl, 0], V[vr, 1] - V[vl, 1], V[vr, 2] - V[vl, 2]
            )
            nnx, nny, nnz, Ag = triangle_normal_area(V, F[other, 0], F[other, 1], F[other, 2])
            Af += Ag
            cs = nfx * nnx + nfy * nny + nfz * nnz
            tx, ty, tz = cross(nfx, nfy, nfz, nnx, nny, nnz)
            sn = tx * ex + ty * ey + tz * ez
            h = length * math.atan2(sn, cs) if (sn != 0.0 or cs != 0.0) else 0.0
            if Af != 0.0:
                h = h / Af * 3.0
            H[vl] += h
            H[vr] += h
            count[vl] += 1
            count[vr] += 1
    for v in range(n):
        H[v] = 0.5 * H[v] / count[v] if count[v] > 0 else 0.0
    return H


@kernel
def extreme_kernel(H, K, sign):
    r""":math:`H \pm \sqrt{H^2 - K}` (sign +1: maximum, -1: minimum); ``H`` if :math:`H^2 < K`."""
    out = empty_floats(H.shape[0])
    for v in range(H.shape[0]):
        tmp = H[v] * H[v] - K[v]
        out[v] = H[v] + sign * math.sqrt(tmp) if tmp >= 0.0 else H[v]
    return out


# --- the fast path: the per-face work in parallel, the sums in the teaching kernels' order ------
#
# Each teaching kernel above is one loop over faces that adds into per-vertex sums. The fast
# path splits it in two: the trigonometry of every face (or face corner) in a parallel loop into
# a table, then one serial loop that adds the table into the sums in the same face order, so the
# values are those of the teaching kernels bit for bit.


@parallel_kernel
def gaussian_face_terms(V, F):
    """Per face: the three corner angles' exterior terms and the area of :func:`gaussian_kernel`."""
    m = F.shape[0]
    T = np.empty((m, 4))
    for f in prange(m):
        v0, v1, v2 = F[f, 0], F[f, 1], F[f, 2]
        e0x, e0y, e0z, e1x, e1y, e1z, e2x, e2y, e2z = face_edges(V, v0, v1, v2)
        T[f, 0] = exterior_angle(e2x, e2y, e2z, e0x, e0y, e0z)
        T[f, 1] = exterior_angle(e0x, e0y, e0z, e1x, e1y, e1z)
        T[f, 2] = exterior_angle(e1x, e1y, e1z, e2x, e2y, e2z)
        T[f, 3] = triangle_normal_area(V, v0, v1, v2)[3]
    return T


@parallel_kernel
def gaussian_fast_face_terms(V, F):
    """Per face: the three corner angles and the area of :func:`gaussian_fast_kernel`."""
    m = F.shape[0]
    T = np.empty((m, 4))
    for f in prange(m):
        v0, v1, v2 = F[f, 0], F[f, 1], F[f, 2]
        e0x, e0y, e0z, e1x, e1y, e1z, e2x, e2y, e2z = face_edges(V, v0, v1, v2)
        p = e0x * e0x + e0y * e0y + e0z * e0z
        q = e1x * e1x + e1y * e1y + e1z * e1z
        r = e2x * e2x + e2y * e2y + e2z * e2z
        cos0 = (e2x * e0x + e2y * e0y + e2z * e0z) / math.sqrt(r * p)
        cos1 = (e0x * e1x + e0y * e1y + e0z * e1z) / math.sqrt(p * q)
        angle0 = math.acos(-min(1.0, max(-1.0, cos0)))
        angle1 = math.acos(-min(1.0, max(-1.0, cos1)))
        T[f, 0] = angle0
        T[f, 1] = angle1
        T[f, 2] = math.pi - angle0 - angle1
        T[f, 3] = 0.25 * math.sqrt(abs(4.0 * p * q - (p + q - r) * (p + q - r)))
    return T


@parallel_kernel
def gaussian_from_face_terms(F, T, n, n_blocks):
    """The sums of :func:`gaussian_kernel` / :func:`gaussian_fast_kernel` from a face table.

    ``n_blocks`` blocks of vertices in parallel; each block reads every face and adds only into
    its own vertices, so each vertex's sums are formed in face order, as the teaching kernels
    form them.
    """
    K, dA = _defect_and_area_start(n)
    block = (n + n_blocks - 1) // n_blocks
    for b in prange(n_blocks):
        lo, hi = b * block, min(n, (b + 1) * block)
        for f in range(F.shape[0]):
            for c in range(3):
                v = F[f, c]
                if lo <= v < hi:
                    dA[v] += T[f, 3]
            for c in range(3):
                v = F[f, c]
                if lo <= v < hi:
                    K[v] -= T[f, c]
        for v in range(lo, hi):
            K[v] = 3.0 * K[v] / dA[v] if dA[v] > 0.0 else 0.0
    return K


@parallel_kernel
def mean_edge_terms(V, F, vf_indptr, vf_faces):
    """Per face corner ``c``: the edge term ``h`` of :func:`mean_kernel` and whether it counts.

    The edge is ``(F[f, c], F[f, (c + 1) % 3])``; it counts in face ``f`` when exactly one
    other face has both end points and ``f`` is the lower of the two face ids.
    """
    m = F.shape[0]
    h_table = np.empty((m, 3))
    counts = np.empty((m, 3), np.bool_)
    for f in prange(m):
        for c in range(3):
            vl = F[f, c]
            vr = F[f, (c + 1) % 3]
            vo = F[f, (c + 2) % 3]
            other = -1
            found = 0
            for p in range(vf_indptr[vl], vf_indptr[vl + 1]):
                g = vf_faces[p]
                if g == f or (p > vf_indptr[vl] and vf_faces[p - 1] == g):
                    continue
                if F[g, 0] == vr or F[g, 1] == vr or F[g, 2] == vr:
                    other = g
                    found += 1
            counts[f, c] = found == 1 and other >= f
            h_table[f, c] = 0.0
            if not counts[f, c]:
                continue
            nfx, nfy, nfz, Af = triangle_normal_area(V, vl, vr, vo)
            ex, ey, ez, length = _unit(
                V[vr, 0] - V[vl, 0], V[vr, 1] - V[vl, 1], V[vr, 2] - V[vl, 2]
            )
            nnx, nny, nnz, Ag = triangle_normal_area(V, F[other, 0], F[other, 1], F[other, 2])
            Af += Ag
            cs = nfx * nnx + nfy * nny + nfz * nnz
            tx, ty, tz = cross(nfx, nfy, nfz, nnx, nny, nnz)
            sn = tx * ex + ty * ey + tz * ez
            h = length * math.atan2(sn, cs) if (sn != 0.0 or cs != 0.0) else 0.0
            if Af != 0.0:
                h = h / Af * 3.0
            h_table[f, c] = h
    return h_table, counts


@parallel_kernel
def mean_from_edge_terms(F, h_table, counts, n, n_blocks):
    """The sums of :func:`mean_kernel` from its edge table, in its face order.

    ``n_blocks`` blocks of vertices in parallel, as in :func:`gaussian_from_face_terms`.
    """
    H = empty_floats(n)
    count = empty_ints(n)
    H[:] = 0.0
    count[:] = 0
    block = (n + n_blocks - 1) // n_blocks
    for b in prange(n_blocks):
        lo, hi = b * block, min(n, (b + 1) * block)
        for f in range(F.shape[0]):
            for c in range(3):
                if counts[f, c]:
                    vl = F[f, c]
                    vr = F[f, (c + 1) % 3]
                    if lo <= vl < hi:
                        H[vl] += h_table[f, c]
                        count[vl] += 1
                    if lo <= vr < hi:
                        H[vr] += h_table[f, c]
                        count[vr] += 1
        for v in range(lo, hi):
            H[v] = 0.5 * H[v] / count[v] if count[v] > 0 else 0.0
    return H


def mean_fast(V, F) -> np.ndarray:
    """:func:`mean_kernel`'s values, its edge terms computed in parallel."""
    vf_indptr, vf_faces = vertex_faces(F, V.shape[0])
    h_table, counts = mean_edge_terms(V, F, vf_indptr, vf_faces)
    return mean_from_edge_terms(F, h_table, counts, V.shape[0], parallel_blocks())


def curvature(mesh, kind: str = "mean") -> np.ndarray:
    r"""VTK's per-point curvature of a triangle mesh, as ``pyvista.PolyData.curvature(kind)``.

    Parameters
    ----------
    mesh : pyvista.PolyData or (V, F)
        A triangle mesh (``mesh.points``, ``mesh.faces``; triangulate other polygons first) or
        a pair of arrays, ``V`` (n, 3) float and ``F`` (m, 3) int.
    kind : {"mean", "gaussian", "maximum", "minimum"}, default "mean"
        Any capitalisation, as in pyvista.

    Returns
    -------
    (n,) float64
        See the module docstring for the formulas.

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
    >>> from meshcurv.like import vtk
    >>> s = icosphere(4, radius=2.0)
    >>> H = vtk.curvature((s.vertices, s.faces), "mean")
    >>> round(float(np.median(H)), 3)   # 1 / radius (0.57 at the twelve valence-5 vertices)
    0.5
    """
    if not isinstance(kind, str):
        raise TypeError(f"kind must be one of {CURVATURE_KINDS} (a string); got {kind!r}")
    name = kind.lower()
    if name not in CURVATURE_KINDS:
        raise ValueError(f"kind must be one of {CURVATURE_KINDS}; got {kind!r}")
    V, F = mesh_arrays(mesh, "pyvista.PolyData", "points")
    n = V.shape[0]
    with threads_for(n):
        if name == "gaussian":
            return gaussian_from_face_terms(F, gaussian_fast_face_terms(V, F), n, parallel_blocks())
        H = mean_fast(V, F)
        if name == "mean":
            return H
        K = gaussian_from_face_terms(F, gaussian_face_terms(V, F), n, parallel_blocks())
    return extreme_kernel(H, K, 1.0 if name == "maximum" else -1.0)
