r"""Mean curvature by the cotangent Laplace-Beltrami operator.

.. math::

    \Delta p_i = \sum_{j \in N(i)} w_{ij}\,(p_j - p_i), \qquad
    w_{ij} = \tfrac12 (\cot\alpha_{ij} + \cot\beta_{ij}),

where ``alpha_ij`` and ``beta_ij`` are the angles opposite the edge ``ij`` in its two faces (one on
a boundary edge; every face on a non-manifold edge). The Laplacian of the embedding is twice the
mean-curvature normal, so

.. math::

    \mathbf{H}_i = -\frac{\Delta p_i}{2 A_{\text{mixed}}(i)}, \qquad
    H_i = \langle \mathbf{H}_i, \mathbf{n}_i \rangle.

With faces wound counter-clockwise seen from outside, a sphere of radius ``r`` has ``H = +1/r``
(``Delta p`` points inwards, the normal outwards). Reversing the winding flips ``n`` and so ``H``.

The weights are not found by searching the faces of each edge: every face adds its share
directly. For vertex ``i`` at corner ``c`` of face ``f`` with the next corners ``j``, ``k``, the
cotangent at ``k`` is opposite edge ``ij`` and the cotangent at ``j`` opposite edge ``ik``, so

.. math::

    \Delta p_i = \sum_{f \ni i}
        \tfrac12\left(\cot_k (p_j - p_i) + \cot_j (p_k - p_i)\right).

Degenerate faces (cotangents 0) add nothing. Where the mixed area is 0, ``Hn`` and ``H`` are NaN.

References
----------
U. Pinkall, K. Polthier, "Computing discrete minimal surfaces and their conjugates", Experimental
Mathematics 2(1), 1993. doi:10.1080/10586458.1993.10504266 -- M. Meyer, M. Desbrun, P. Schröder,
A. H. Barr, "Discrete Differential-Geometry Operators for Triangulated 2-Manifolds", 2003,
section 3.5. doi:10.1007/978-3-662-05105-4_2
"""

from __future__ import annotations

import numpy as np

from .._jit import empty_floats, empty_vectors, kernel, parallel_kernel, prange
from ..mesh.adjacency import corners_after


@kernel
def laplacian_part(V, i, j, k, cot_j, cot_k):
    """Share of face ``(i, j, k)`` in ``Delta p_i``.

    ``(cot_k (p_j - p_i) + cot_j (p_k - p_i)) / 2``;

    ``cot_j``, ``cot_k`` are the cotangents at ``j`` and ``k`` (opposite edges ``ik``, ``ij``).
    """
    cot_weight_ij = 0.5 * cot_k  # angle at k, opposite edge ij
    cot_weight_ik = 0.5 * cot_j  # angle at j, opposite edge ik
    return (
        cot_weight_ij * (V[j, 0] - V[i, 0]) + cot_weight_ik * (V[k, 0] - V[i, 0]),
        cot_weight_ij * (V[j, 1] - V[i, 1]) + cot_weight_ik * (V[k, 1] - V[i, 1]),
        cot_weight_ij * (V[j, 2] - V[i, 2]) + cot_weight_ik * (V[k, 2] - V[i, 2]),
    )


@kernel
def mean_curvature_at(lx, ly, lz, nx, ny, nz, mixed_area):
    """``Hn = -Delta p / (2 A)`` and ``H = <Hn, n>`` at one vertex (NaN where ``A`` is 0)."""
    scale = -0.5 / mixed_area if mixed_area > 0.0 else np.nan
    hx = scale * lx
    hy = scale * ly
    hz = scale * lz
    h = 0.0
    h += hx * nx
    h += hy * ny
    h += hz * nz
    return hx, hy, hz, h


@parallel_kernel
def cotangent_laplacian_kernel(V, F, cots, degenerate, vf_indptr, vf_indices, vf_corner):
    """The cotangent Laplacian of the positions, ``Delta p_i`` for every vertex.

    Returns
    -------
    laplacian : (n, 3) float64
    """
    n = vf_indptr.shape[0] - 1
    laplacian = empty_vectors(n)
    for i in prange(n):
        lx = 0.0
        ly = 0.0
        lz = 0.0
        for p in range(vf_indptr[i], vf_indptr[i + 1]):
            f = vf_indices[p]
            if degenerate[f]:
                continue
            cj, ck = corners_after(vf_corner[p])
            dx, dy, dz = laplacian_part(V, i, F[f, cj], F[f, ck], cots[f, cj], cots[f, ck])
            lx += dx
            ly += dy
            lz += dz
        laplacian[i, 0] = lx
        laplacian[i, 1] = ly
        laplacian[i, 2] = lz
    return laplacian


@parallel_kernel
def mean_curvature_kernel(laplacian, normals, mixed_area):
    """Mean-curvature normal ``Hn = -Delta p / (2 A)`` and scalar ``H = <Hn, n>``.

    Returns
    -------
    mean_normal : (n, 3) float64
        NaN where the mixed area is 0.
    mean : (n,) float64
        NaN where the mixed area is 0 or the normal is undefined.
    """
    n = laplacian.shape[0]
    mean_normal = empty_vectors(n)
    mean = empty_floats(n)
    for i in prange(n):
        hx, hy, hz, h = mean_curvature_at(
            laplacian[i, 0], laplacian[i, 1], laplacian[i, 2],
            normals[i, 0], normals[i, 1], normals[i, 2], mixed_area[i],
        )  # fmt: skip
        mean_normal[i, 0] = hx
        mean_normal[i, 1] = hy
        mean_normal[i, 2] = hz
        mean[i] = h
    return mean_normal, mean
