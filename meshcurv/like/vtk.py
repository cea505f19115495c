r"""VTK's ``vtkCurvatures`` filter, as ``pyvista.PolyData.curvature(curv_type)`` returns it.

.. code-block:: python

    from meshcurv.like import vtk
    H = vtk.curvature(mesh, "mean")          # instead of: mesh.curvature("mean")
    K = vtk.curvature((V, F), "gaussian")

The formulas are those of ``vtkCurvatures.cxx`` (VTK 9), computed by meshcurv's loops:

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
VTK, ``Filters/General/vtkCurvatures.cxx`` (Kitware, 2000-2024), the class ``vtkCurvatures``
written by P. Tonin and refined by G. Sharp; https://vtk.org/doc/nightly/html/classvtkCurvatures.html

E. Goldfeather, V. Interrante, "A Novel Cubic-Order Algorithm for Approximating Principal
Direction Vectors", ACM Transactions on Graphics 23(1), 2004 (the curvature definitions
``vtkCurvatures`` cites).
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import empty_floats, empty_ints, empty_vectors, kernel
from ._input import mesh_arrays
from ._search import vertex_faces

__all__ = ["CURVATURE_KINDS", "curvature"]

#: The ``kind`` values, as pyvista spells them (any capitalisation is accepted).
CURVATURE_KINDS = ("mean", "gaussian", "maximum", "minimum")

_TWO_PI = 2.0 * math.pi


@kernel
def triangle_area(V, a, b, c):
    r"""VTK's triangle area from the squared side lengths ``p, q, r``.

    .. math:: A = \tfrac14 \sqrt{|4pq - (p + q - r)^2|}
    """
    p = (V[a, 0] - V[b, 0]) ** 2 + (V[a, 1] - V[b, 1]) ** 2 + (V[a, 2] - V[b, 2]) ** 2
    q = (V[b, 0] - V[c, 0]) ** 2 + (V[b, 1] - V[c, 1]) ** 2 + (V[b, 2] - V[c, 2]) ** 2
    r = (V[c, 0] - V[a, 0]) ** 2 + (V[c, 1] - V[a, 1]) ** 2 + (V[c, 2] - V[a, 2]) ** 2
    return 0.25 * math.sqrt(abs(4.0 * p * q - (p + q - r) * (p + q - r)))


@kernel
def _unit(x, y, z):
    """``(x, y, z)`` divided by its length and the length (unchanged when it is 0)."""
    length = math.sqrt(x * x + y * y + z * z)
    if length != 0.0:
        return x / length, y / length, z / length, length
    return x, y, z, length


@kernel
def triangle_normal(V, a, b, c):
    """VTK's triangle normal: ``(c - b) x (a - b)``, normalised (zero stays zero)."""
    ax = V[c, 0] - V[b, 0]
    ay = V[c, 1] - V[b, 1]
    az = V[c, 2] - V[b, 2]
    bx = V[a, 0] - V[b, 0]
    by = V[a, 1] - V[b, 1]
    bz = V[a, 2] - V[b, 2]
    nx, ny, nz, _ = _unit(ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx)
    return nx, ny, nz


@kernel
def gaussian_kernel(V, F):
    r"""VTK's Gaussian curvature :math:`3 (2\pi - \sum\theta) / \sum A` (0 where the area sum is 0).

    With the edges :math:`e_0 = v_1 - v_0, e_1 = v_2 - v_1, e_2 = v_0 - v_2`, the corner angles are
    :math:`\theta_0 = \arccos(-e_2 \cdot e_0 / |e_2||e_0|)`, likewise :math:`\theta_1`, and
    :math:`\theta_2 = \pi - \theta_0 - \theta_1` (VTK takes a third ``acos``; the two agree to
    rounding). The area is :func:`triangle_area`'s formula on the same squared lengths.
    """
    n = V.shape[0]
    K = empty_floats(n)
    dA = empty_floats(n)
    K[:] = _TWO_PI
    dA[:] = 0.0
    for f in range(F.shape[0]):
        v0, v1, v2 = F[f, 0], F[f, 1], F[f, 2]
        e0x, e0y, e0z = V[v1, 0] - V[v0, 0], V[v1, 1] - V[v0, 1], V[v1, 2] - V[v0, 2]
        e1x, e1y, e1z = V[v2, 0] - V[v1, 0], V[v2, 1] - V[v1, 1], V[v2, 2] - V[v1, 2]
        e2x, e2y, e2z = V[v0, 0] - V[v2, 0], V[v0, 1] - V[v2, 1], V[v0, 2] - V[v2, 2]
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
    for v in range(n):
        K[v] = 3.0 * K[v] / dA[v] if dA[v] > 0.0 else 0.0
    return K


@kernel
def face_normals_areas(V, F):
    """VTK's unit normal (:func:`triangle_normal`) and area (:func:`triangle_area`) of each face."""
    m = F.shape[0]
    N = empty_vectors(m)
    A = empty_floats(m)
    for f in range(m):
        N[f, 0], N[f, 1], N[f, 2] = triangle_normal(V, F[f, 0], F[f, 1], F[f, 2])
        A[f] = triangle_area(V, F[f, 0], F[f, 1], F[f, 2])
    return N, A


@kernel
def mean_kernel(V, F):
    """VTK's mean curvature (module docstring): edge terms over manifold edges, then averaged.

    An edge ``(v_l, v_r)`` of face ``f`` counts when exactly one other face ``g`` has both end
    points, and is computed once, from the face with the lower index.
    """
    n = V.shape[0]
    vf_indptr, vf_faces = vertex_faces(F, n)
    N, A = face_normals_areas(V, F)
    H = empty_floats(n)
    count = empty_ints(n)
    H[:] = 0.0
    count[:] = 0
    for f in range(F.shape[0]):
        for c in range(3):
            vl = F[f, c]
            vr = F[f, (c + 1) % 3]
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
            ex, ey, ez, length = _unit(
                V[vr, 0] - V[vl, 0], V[vr, 1] - V[vl, 1], V[vr, 2] - V[vl, 2]
            )
            Af = A[f] + A[other]
            cs = N[f, 0] * N[other, 0] + N[f, 1] * N[other, 1] + N[f, 2] * N[other, 2]
            tx = N[f, 1] * N[other, 2] - N[f, 2] * N[other, 1]
            ty = N[f, 2] * N[other, 0] - N[f, 0] * N[other, 2]
            tz = N[f, 0] * N[other, 1] - N[f, 1] * N[other, 0]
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
    >>> from meshcurv.meshes import icosphere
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
    if name == "gaussian":
        return gaussian_kernel(V, F)
    H = mean_kernel(V, F)
    if name == "mean":
        return H
    return extreme_kernel(H, gaussian_kernel(V, F), 1.0 if name == "maximum" else -1.0)
