r"""Curvature tensors built from the edges: normal cycles and normal-jump tensors.

On a triangle mesh the normal is constant on each face and jumps across the edges, so all of
the bending sits on the edges. Both estimators here add up, edge by edge, how much the normal
turns across the edge and in which direction, over a neighbourhood ``B`` of the vertex (see
:mod:`meshcurv.estimators.neighbourhoods`: the edges at ``v`` for ``rings=1``, clipped at a ball for
``radius=r``; the default grows with the mesh, see below), and divide by the area of ``B``.

Per-edge quantities
-------------------
For an interior edge ``e = (a, b)`` with its two faces ``f+`` (wound ``a -> b``, on the left of
``a -> b`` seen from outside) and ``f-`` (wound ``b -> a``), unit face normals ``n+``, ``n-`` and
unit edge vector ``\bar e = (p_b - p_a) / |p_b - p_a|``:

.. math::

    \beta(e) = \operatorname{atan2}\bigl((n_+ \times n_-)\cdot \bar e,\; n_+ \cdot n_-\bigr)
    \quad\text{(signed dihedral angle, > 0 on a convex edge)}, \qquad
    \Delta n_e = n_+ - n_-,

and the *edge area* ``A_e = (A(f+) + A(f-)) / 3`` (each face gives a third of its area to each
of its edges, so the edge areas tile the surface). The area of a neighbourhood is
``|B| = sum_e w_e A_e`` with ``w_e = |e ∩ B| / |e|``. For the one-ring this is twice the
barycentric area of ``v``. Boundary and non-manifold edges (not exactly two faces) and edges
next to a degenerate face are skipped.

Normal cycle (Cohen-Steiner and Morvan 2003)
--------------------------------------------

.. math::

    T_v = \frac{1}{|B|} \sum_{e} \beta(e)\, |e \cap B|\; P\bar e\, (P\bar e)^{\mathsf T},

with ``P`` the projection on the tangent plane of ``v``. Along a sharp edge the surface bends
*across* the edge, not along it: the eigenvector of the larger eigenvalue of ``T_v`` is the
direction of *minimal* curvature and vice versa. In 2D the swap is ``S_v = tr(T_v) I - T_v``,
which has the same eigenvectors with the eigenvalues exchanged; it is what is returned. The
same ``S_v`` is the sum with the *binormal* ``b = n \times \bar e`` in place of ``\bar e``
(``\bar e \bar e^T + b b^T = P`` for a tangent ``\bar e``), which is how the curvature-theory
article writes it ("Tensor from Edge-Based Normal Cycles").

Normal-jump tensor (the curvature-theory article's "area-weighted curvature tensor")
------------------------------------------------------------------------------------
As written in the article,

.. math::

    S_v^{\text{literal}} = \frac{1}{2 A_v} \sum_{e} \ell_e\, \operatorname{sym}
    (\Delta n_e \otimes t_e), \qquad t_e = \bar e .

This does **not** estimate the shape operator: the normal jumps *across* the edge, so
``\Delta n_e`` is (to first order) perpendicular to ``t_e`` and the symmetrised product has
trace ``\Delta n_e \cdot t_e \approx 0`` -- it returns ``H \approx 0`` on a sphere. It is kept as
``estimator="edge_tensor_literal"`` for teaching. The corrected form pairs the jump with the
direction in which it happens, the unit in-plane normal of the edge ``d_e = P(n_v \times
t_e) / |P(n_v \times t_e)|`` (pointing from ``f-`` to ``f+``):

.. math::

    S_v = \frac{1}{|B|} \sum_{e} |e \cap B|\, \operatorname{sym}(P\Delta n_e \otimes d_e),

where ``|B|`` (twice the barycentric area for the one-ring) plays the role of the article's
``2 A_v``. Since ``\Delta n_e \approx 2 \sin(\beta/2)\, d_e`` this is the binormal form of the
normal cycle with ``2 \sin(\beta / 2)`` in place of ``\beta``.

Default neighbourhood: a ball that grows with the mesh
------------------------------------------------------
On a regular (valence-6) mesh the one-ring tensors converge (their error falls as ``h^2``), but
on the meshes people have they do not: on a grid split along alternating diagonals (valence 4
and 8) the one-ring is lopsided and the estimate is off by about 55% (RMS, relative) at every
resolution, on a jittered mesh by about 19%. The error of the normal cycle over a ball of
radius ``r`` is ``O(h / r + r)`` (Cohen-Steiner and Morvan 2003): the first term, the patch's
boundary cutting the mesh, only falls if the patch grows in edges; the second, the surface
turning inside the patch, only if it shrinks in length. So with neither ``rings`` nor
``radius`` the patch of ``"normal_cycle"`` and ``"edge_tensor"`` is the Euclidean ball of
radius ``r = 0.28 h n^{1/4}`` on a mesh of ``n`` vertices with mean edge length ``h``
(:func:`.default_neighbourhood`): ``r`` grows like ``sqrt(h L)`` (``L ~ h sqrt(n)`` a length
of the mesh), which balances the two terms. That is 3.0 h at 12,800 vertices, 5.0 h at 100k,
8.9 h at 1M; below 2,604 vertices, where the ball would be under two edges wide, the 2-ring.
A ball rather than a k-ring: on the alternating-diagonal grid a k-ring is not round, and at
12,800 vertices no ring count brings the error under 6.5%, where the ball of 3.0 h gives
2.4-2.6%. Measured on tori of 3,200 to 204,800 vertices and ellipsoids (``docs/accuracy.md``).
``"edge_tensor_literal"`` keeps the k-ring with ``k = max(2, ceil(n^{1/4} / 4.5))``.
``rings=1`` is the one-ring; ``rings=k`` or ``radius=r`` any other patch.

References
----------
D. Cohen-Steiner, J.-M. Morvan, "Restricted Delaunay triangulations and normal cycle",
Proc. 19th ACM Symposium on Computational Geometry (SoCG), 2003, pp. 312-321.
doi:10.1145/777792.777839 --
P. Alliez, D. Cohen-Steiner, O. Devillers, B. Lévy, M. Desbrun, "Anisotropic polygonal
remeshing", ACM TOG 22(3), 2003 (the normal-cycle tensor over a ball, with edges clipped).
doi:10.1145/882262.882296
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel, parallel_kernel, prange
from ..stages.normals import tangent_frame
from .neighbourhoods import gather_edge_patch


@parallel_kernel
def edge_bending_kernel(V, F, face_normals, areas, degenerate, edges, edge_faces, edge_face_count):
    """Signed dihedral angle, normal jump and edge area of every edge.

    Parameters
    ----------
    V : (n, 3) float64
    F : (m, 3) int64
    face_normals : (m, 3) float64
    areas : (m,) float64
    degenerate : (m,) bool
    edges : (E, 2) int64
        ``edges[e] = (a, b)``.
    edge_faces : (E, 2) int64
    edge_face_count : (E,) int32

    Returns
    -------
    beta : (E,) float64
        Signed dihedral angle ``atan2((n+ x n-) . e, n+ . n-)``, positive on convex edges; NaN
        for edges without exactly two non-degenerate faces.
    jump : (E, 3) float64
        ``n+ - n-`` with ``f+`` the face wound ``a -> b``; NaN where ``beta`` is NaN.
    edge_area : (E,) float64
        ``(A(f+) + A(f-)) / 3``; 0 where ``beta`` is NaN.
    """
    n_edges = edges.shape[0]
    beta = np.empty(n_edges)
    jump = np.empty((n_edges, 3))
    edge_area = np.zeros(n_edges)
    for e in prange(n_edges):
        f0 = edge_faces[e, 0]
        f1 = edge_faces[e, 1]
        if edge_face_count[e] != 2 or f1 < 0 or degenerate[f0] or degenerate[f1]:
            beta[e] = np.nan
            jump[e, 0] = np.nan
            jump[e, 1] = np.nan
            jump[e, 2] = np.nan
            continue
        a = edges[e, 0]
        b = edges[e, 1]
        # is f0 wound a -> b?
        forward = False
        for c in range(3):
            if F[f0, c] == a and F[f0, (c + 1) % 3] == b:
                forward = True
        fp = f0 if forward else f1
        fm = f1 if forward else f0
        px, py, pz = face_normals[fp, 0], face_normals[fp, 1], face_normals[fp, 2]
        mx, my, mz = face_normals[fm, 0], face_normals[fm, 1], face_normals[fm, 2]
        ex = V[b, 0] - V[a, 0]
        ey = V[b, 1] - V[a, 1]
        ez = V[b, 2] - V[a, 2]
        length = math.sqrt(ex * ex + ey * ey + ez * ez)
        # (n+ x n-) . e / |e|
        cross_dot = (py * mz - pz * my) * ex + (pz * mx - px * mz) * ey + (px * my - py * mx) * ez
        beta[e] = math.atan2(cross_dot / length, mx * px + my * py + mz * pz)
        jump[e, 0] = px - mx
        jump[e, 1] = py - my
        jump[e, 2] = pz - mz
        edge_area[e] = (areas[f0] + areas[f1]) / 3.0
    return beta, jump, edge_area


@kernel
def normal_cycle_at(v, V, normals, edges, beta, edge_area, e_ids, e_weight, start, stop, tensor):
    """``tensor[v] = S_v`` of the normal cycle over the edges ``e_ids[start:stop]`` (weights)."""
    nx, ny, nz = normals[v, 0], normals[v, 1], normals[v, 2]
    t11 = 0.0
    t12 = 0.0
    t22 = 0.0
    area = 0.0
    if math.isfinite(nx) and math.isfinite(ny) and math.isfinite(nz):
        t1x, t1y, t1z, t2x, t2y, t2z = tangent_frame(nx, ny, nz)
        for q in range(start, stop):
            e = e_ids[q]
            angle = beta[e]
            if not math.isfinite(angle):
                continue
            a = edges[e, 0]
            b = edges[e, 1]
            ex = V[b, 0] - V[a, 0]
            ey = V[b, 1] - V[a, 1]
            ez = V[b, 2] - V[a, 2]
            length = math.sqrt(ex * ex + ey * ey + ez * ez)
            u = (ex * t1x + ey * t1y + ez * t1z) / length
            w = (ex * t2x + ey * t2y + ez * t2z) / length
            c = angle * length * e_weight[q]
            t11 += c * u * u
            t12 += c * u * w
            t22 += c * w * w
            area += e_weight[q] * edge_area[e]
    if area > 0.0:
        # S = tr(T) I - T: the eigenvalue of the edge direction belongs to the binormal
        tensor[v, 0] = t22 / area
        tensor[v, 1] = -t12 / area
        tensor[v, 2] = t11 / area
    else:
        tensor[v, 0] = np.nan
        tensor[v, 1] = np.nan
        tensor[v, 2] = np.nan


@kernel
def normal_jump_at(v, V, normals, edges, jump, edge_area, e_ids, e_weight, start, stop, literal,
                   tensor):  # fmt: skip
    """``tensor[v]`` of the normal-jump tensor over the edges ``e_ids[start:stop]``."""
    nx, ny, nz = normals[v, 0], normals[v, 1], normals[v, 2]
    m11 = 0.0
    m12 = 0.0
    m21 = 0.0
    m22 = 0.0
    area = 0.0
    if math.isfinite(nx) and math.isfinite(ny) and math.isfinite(nz):
        t1x, t1y, t1z, t2x, t2y, t2z = tangent_frame(nx, ny, nz)
        for q in range(start, stop):
            e = e_ids[q]
            jx, jy, jz = jump[e, 0], jump[e, 1], jump[e, 2]
            if not math.isfinite(jx):
                continue
            a = edges[e, 0]
            b = edges[e, 1]
            ex = V[b, 0] - V[a, 0]
            ey = V[b, 1] - V[a, 1]
            ez = V[b, 2] - V[a, 2]
            length = math.sqrt(ex * ex + ey * ey + ez * ez)
            tu = (ex * t1x + ey * t1y + ez * t1z) / length
            tw = (ex * t2x + ey * t2y + ez * t2z) / length
            if literal:
                du = tu
                dw = tw
            else:
                # n x (tu t1 + tw t2) = tu t2 - tw t1, normalised in the plane
                planar = math.sqrt(tu * tu + tw * tw)
                if not planar > 0.0:
                    continue
                du = -tw / planar
                dw = tu / planar
            gu = jx * t1x + jy * t1y + jz * t1z
            gw = jx * t2x + jy * t2y + jz * t2z
            c = length * e_weight[q]
            m11 += c * gu * du
            m12 += c * gu * dw
            m21 += c * gw * du
            m22 += c * gw * dw
            area += e_weight[q] * edge_area[e]
    if area > 0.0:
        tensor[v, 0] = m11 / area
        tensor[v, 1] = 0.5 * (m12 + m21) / area
        tensor[v, 2] = m22 / area
    else:
        tensor[v, 0] = np.nan
        tensor[v, 1] = np.nan
        tensor[v, 2] = np.nan


@kernel
def edge_tensor_block(V, normals, edges, beta, jump, edge_area, vv_indptr, vv_indices, vv_edge,
                      rings, radius, mode, start, stop, tensor):  # fmt: skip
    """Tensors of the vertices ``start <= v < stop``, each gathering its own edge patch."""
    n = normals.shape[0]
    vstamp = np.zeros(n, np.int64)
    estamp = np.zeros(edges.shape[0], np.int64)
    vbuf = np.empty(n, np.int64)
    ebuf = np.empty(64, np.int64)
    wbuf = np.empty(64)
    for v in range(start, stop):
        ebuf, wbuf, count = gather_edge_patch(
            v, V, vv_indptr, vv_indices, vv_edge, edges, rings, radius, vstamp, estamp, vbuf,
            ebuf, wbuf,
        )  # fmt: skip
        if mode == 0:
            normal_cycle_at(v, V, normals, edges, beta, edge_area, ebuf, wbuf, 0, count, tensor)
        else:
            normal_jump_at(
                v, V, normals, edges, jump, edge_area, ebuf, wbuf, 0, count, mode == 2, tensor
            )


@parallel_kernel
def edge_tensor_patch_kernel(V, normals, edges, beta, jump, edge_area, vv_indptr, vv_indices,
                             vv_edge, rings, radius, mode, n_chunks):  # fmt: skip
    """Edge tensors of every vertex with per-vertex patches (no neighbourhood table).

    ``mode``: 0 normal cycle, 1 normal jump, 2 literal normal jump. ``rings``/``radius`` as in
    :func:`meshcurv.estimators.neighbourhoods.gather_edge_patch`; ``n_chunks`` blocks of
    vertices run in parallel, each with its own stamp arrays. Same values as
    :func:`normal_cycle_tensor_kernel` / :func:`normal_jump_tensor_kernel` on the tables of
    :func:`~meshcurv.estimators.neighbourhoods.edge_neighbourhood` (same edges, same order).
    """
    n = normals.shape[0]
    tensor = np.empty((n, 3))
    block = (n + n_chunks - 1) // n_chunks
    for chunk in prange(n_chunks):
        edge_tensor_block(
            V, normals, edges, beta, jump, edge_area, vv_indptr, vv_indices, vv_edge, rings,
            radius, mode, chunk * block, min(n, (chunk + 1) * block), tensor,
        )  # fmt: skip
    return tensor


@parallel_kernel
def normal_cycle_tensor_kernel(
    V, normals, edges, beta, edge_area, ne_indptr, ne_indices, ne_weight
):
    """Normal-cycle curvature tensor of every vertex, eigenvalues swapped to the shape operator.

    Computes ``T_v = (1/|B|) sum_e beta(e) |e ∩ B| (P e)(P e)^T`` in the tangent frame of
    :func:`meshcurv.stages.normals.tangent_frame` and returns ``S_v = tr(T_v) I - T_v`` (see the
    module docstring for why the swap is needed).

    Parameters
    ----------
    V : (n, 3) float64
    normals : (n, 3) float64
    edges : (E, 2) int64
    beta, edge_area : (E,) float64
        From :func:`edge_bending_kernel`.
    ne_indptr, ne_indices, ne_weight : CSR vertex -> edges with ``|e ∩ B| / |e|``.

    Returns
    -------
    tensor : (n, 3) float64
        ``(s11, s12, s22)`` of ``S_v`` in the frame ``(t1, t2)`` of ``v``; NaN where the
        normal is undefined or ``|B| = 0``.
    """
    n = normals.shape[0]
    tensor = np.empty((n, 3))
    for v in prange(n):
        normal_cycle_at(
            v, V, normals, edges, beta, edge_area, ne_indices, ne_weight, ne_indptr[v],
            ne_indptr[v + 1], tensor,
        )  # fmt: skip
    return tensor


@parallel_kernel
def normal_jump_tensor_kernel(
    V, normals, edges, jump, edge_area, ne_indptr, ne_indices, ne_weight, literal
):
    """Normal-jump curvature tensor ``(1/|B|) sum_e |e ∩ B| sym(P dn_e ⊗ d_e)`` of every vertex.

    Parameters
    ----------
    V : (n, 3) float64
    normals : (n, 3) float64
    edges : (E, 2) int64
    jump : (E, 3) float64
        ``n+ - n-`` from :func:`edge_bending_kernel`.
    edge_area : (E,) float64
    ne_indptr, ne_indices, ne_weight : CSR vertex -> edges with ``|e ∩ B| / |e|``.
    literal : bool
        True: pair the jump with the edge direction ``t_e`` as the curvature-theory article
        writes it (does not converge; for teaching). False: with the in-plane edge normal ``d_e``.

    Returns
    -------
    tensor : (n, 3) float64
        ``(s11, s12, s22)`` in the frame ``(t1, t2)`` of ``v``; NaN where undefined.
    """
    n = normals.shape[0]
    tensor = np.empty((n, 3))
    for v in prange(n):
        normal_jump_at(
            v, V, normals, edges, jump, edge_area, ne_indices, ne_weight, ne_indptr[v],
            ne_indptr[v + 1], literal, tensor,
        )  # fmt: skip
    return tensor
