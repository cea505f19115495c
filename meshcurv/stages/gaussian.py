r"""Gaussian curvature by the angle defect over the mixed area.

.. math::

    \Theta_v = \sum_{f \ni v} \theta_f(v), \qquad
    \delta_v = \begin{cases} 2\pi - \Theta_v & \text{interior vertex} \\
                              \pi - \Theta_v & \text{boundary vertex} \end{cases},
    \qquad K_v = \frac{\delta_v}{A_{\text{mixed}}(v)}.

The angle defect ``delta_v`` is the *integrated* Gaussian curvature around ``v``; on a closed mesh
``sum(delta) = 2 pi chi`` exactly (discrete Gauss-Bonnet). On a boundary vertex ``pi - sum`` is the
rule of the btm-framework module ``include/mesh/curvature.h``: it measures the geodesic turning
of the boundary, not the Gaussian curvature of the surface, so boundary values of ``K`` are not
estimates of K (they are flagged ``BOUNDARY``). Degenerate faces add their limit angles (0, 0, pi;
see :mod:`meshcurv.stages.geometry`) but no area, so Gauss-Bonnet stays exact on meshes with
slivers. Where the mixed area is 0, K is NaN.

References
----------
M. Meyer, M. Desbrun, P. Schröder, A. H. Barr, "Discrete Differential-Geometry Operators for
Triangulated 2-Manifolds", 2003, section 3.4. doi:10.1007/978-3-662-05105-4_2
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import empty_floats, kernel, parallel_kernel, prange


@parallel_kernel
def angle_sum_kernel(angles, degenerate, vf_indptr, vf_indices, vf_corner):
    """Sum of the corner angles at every vertex, ``Theta_v``, over all its usable faces.

    Degenerate faces are included with their limit angles (``degenerate`` is accepted for the
    uniform kernel signature and not needed).

    Returns
    -------
    angle_sum : (n,) float64
    """
    n = vf_indptr.shape[0] - 1
    angle_sum = empty_floats(n)
    for v in prange(n):
        total = 0.0
        for p in range(vf_indptr[v], vf_indptr[v + 1]):
            total += angles[vf_indices[p], vf_corner[p]]
        angle_sum[v] = total
    return angle_sum


@kernel
def gaussian_at(angle_sum, is_boundary, is_isolated, mixed_area):
    """``(delta_v, K_v)`` at one vertex: NaN for an isolated vertex, ``K`` NaN where ``A_v = 0``."""
    if is_isolated:
        return np.nan, np.nan
    full_angle = math.pi if is_boundary else 2.0 * math.pi
    angle_defect = full_angle - angle_sum
    if mixed_area > 0.0:
        return angle_defect, angle_defect / mixed_area
    return angle_defect, np.nan


@parallel_kernel
def gaussian_curvature_kernel(angle_sum, is_boundary, is_isolated, mixed_area):
    """Angle defect ``delta_v`` and Gaussian curvature ``K_v = delta_v / A_v`` (NaN if ``A_v = 0``).

    An isolated vertex (in no face) has no surface around it: its angle defect is NaN too, so
    ``nansum(angle_defect)`` still equals ``2 pi chi``.

    Returns
    -------
    angle_defect : (n,) float64
    gaussian : (n,) float64
    """
    n = angle_sum.shape[0]
    angle_defect = empty_floats(n)
    gaussian = empty_floats(n)
    for v in prange(n):
        angle_defect[v], gaussian[v] = gaussian_at(
            angle_sum[v], is_boundary[v], is_isolated[v], mixed_area[v]
        )
    return angle_defect, gaussian
