r"""Mixed Voronoi areas: the area of the surface that "belongs" to each vertex.

For vertex ``P`` in the triangle ``(P, Q, R)`` (``Q``, ``R`` the next corners in winding order),
Meyer, Desbrun, Schröder and Barr (2003, section 3.3 and Fig. 4) add

.. math::

    A_{\text{mixed}}(P) \mathrel{+}= \begin{cases}
      \tfrac18 \left( |PR|^2 \cot Q + |PQ|^2 \cot R \right)
        & \text{no angle of the triangle is obtuse (Voronoi region)} \\
      \tfrac12 \operatorname{area} & \text{the angle at } P \text{ is obtuse} \\
      \tfrac14 \operatorname{area} & \text{another angle is obtuse.}
    \end{cases}

The three parts of a triangle always add up to its area, so the mixed areas tile the surface:
``sum(mixed_area) == total area``. An angle is obtuse when its cosine is negative (strictly more
than 90 degrees). Degenerate faces add nothing; an isolated vertex has mixed area 0.

References
----------
M. Meyer, M. Desbrun, P. Schröder, A. H. Barr, "Discrete Differential-Geometry Operators for
Triangulated 2-Manifolds", Visualization and Mathematics III, 2003, pp. 35-57.
doi:10.1007/978-3-662-05105-4_2
"""

from __future__ import annotations

from .._jit import empty_floats, kernel, parallel_kernel, prange
from ..mesh.adjacency import corners_after


@kernel
def mixed_area_part(V, p, q, r, area, cot_p, cot_q, cot_r):
    """The share of vertex ``P`` in the triangle ``(P, Q, R)`` of area ``area`` (formula above).

    ``p, q, r`` are vertex indices, ``cot_*`` the cotangents of the triangle's corners; a
    negative cotangent marks an obtuse corner.
    """
    if cot_p < 0.0:
        return 0.5 * area
    if cot_q < 0.0 or cot_r < 0.0:
        return 0.25 * area
    pr_sq = 0.0
    pq_sq = 0.0
    for d in range(3):
        pr_sq += (V[r, d] - V[p, d]) ** 2
        pq_sq += (V[q, d] - V[p, d]) ** 2
    return (pr_sq * cot_q + pq_sq * cot_r) / 8.0


@parallel_kernel
def mixed_area_kernel(V, F, areas, cots, degenerate, vf_indptr, vf_indices, vf_corner):
    """Mixed Voronoi area of every vertex (Meyer et al. 2003, Fig. 4).

    Parameters
    ----------
    V : (n, 3) float64
    F : (m, 3) int64
    areas : (m,) float64
    cots : (m, 3) float64
        Corner cotangents; a negative cotangent marks an obtuse corner.
    degenerate : (m,) bool
    vf_indptr, vf_indices, vf_corner : CSR vertex -> faces.

    Returns
    -------
    mixed_area : (n,) float64
    """
    n = vf_indptr.shape[0] - 1
    mixed_area = empty_floats(n)
    for i in prange(n):
        total = 0.0
        for p in range(vf_indptr[i], vf_indptr[i + 1]):
            f = vf_indices[p]
            if degenerate[f]:
                continue
            c = vf_corner[p]
            cq, cr = corners_after(c)  # corners Q and R, after P
            total += mixed_area_part(
                V, i, F[f, cq], F[f, cr], areas[f], cots[f, c], cots[f, cq], cots[f, cr]
            )
        mixed_area[i] = total
    return mixed_area
