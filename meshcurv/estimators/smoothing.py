r"""Smoothing of per-vertex curvature tensors over the one-ring, with parallel transport.

Each vertex ``v`` stores its curvature tensor as ``(s11, s12, s22)`` in its own tangent frame
``(t1, t2)`` (:func:`meshcurv.stages.normals.tangent_frame` of the vertex normal ``n_v``). Tensors
of different vertices live in different tangent planes, so before averaging, the tensor ``S_j`` of
a neighbour is carried to ``v`` by the smallest rotation ``R`` that takes ``n_j`` to ``n_v``
(Rodrigues' formula). Its components in the frame of ``v`` are

.. math::

    (S_j')_{ab} = (R^{\mathsf T} t_a)^{\mathsf T}\, S_j\, (R^{\mathsf T} t_b), \qquad
    R^{\mathsf T} x = c\,x + k \times x + \frac{(k \cdot x)}{1 + c} k,\quad
    k = n_v \times n_j,\ c = n_v \cdot n_j,

and one smoothing step replaces every tensor by the weighted mean

.. math::

    S_v \leftarrow \frac{\sum_{j \in \{v\} \cup N(v)} A_j\, S_j'}{\sum_j A_j}

with ``A_j`` the mixed area (an area-weighted Jacobi step; all vertices are updated from the
previous step's values). Neighbours whose normals are more than 90 degrees from ``n_v``, or
whose tensor is undefined, are left out. Because whole tensors are averaged (not eigenvalues and
directions separately), the 180-degree ambiguity of principal directions never matters.

References
----------
P. Alliez, D. Cohen-Steiner, O. Devillers, B. Lévy, M. Desbrun, "Anisotropic polygonal
remeshing", ACM TOG 22(3), 2003 (smoothing of the curvature tensor field).
doi:10.1145/882262.882296
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import parallel_kernel, prange
from ..stages.normals import tangent_frame


@parallel_kernel
def smooth_tensor_step(tensor, normals, weights, vv_indptr, vv_indices):
    """One area-weighted, transported averaging step of the tensors over the closed one-ring.

    Parameters
    ----------
    tensor : (n, 3) float64
        ``(s11, s12, s22)`` in each vertex's frame; NaN rows are undefined.
    normals : (n, 3) float64
    weights : (n,) float64
        Non-negative weight of each vertex (the mixed area).
    vv_indptr, vv_indices : CSR vertex -> one-ring neighbours.

    Returns
    -------
    smoothed : (n, 3) float64
        NaN rows stay NaN.
    """
    n = normals.shape[0]
    out = np.empty((n, 3))
    for v in prange(n):
        out[v, 0] = tensor[v, 0]
        out[v, 1] = tensor[v, 1]
        out[v, 2] = tensor[v, 2]
        nx, ny, nz = normals[v, 0], normals[v, 1], normals[v, 2]
        if not (math.isfinite(tensor[v, 0]) and math.isfinite(nx)):
            continue
        t1x, t1y, t1z, t2x, t2y, t2z = tangent_frame(nx, ny, nz)
        wv = weights[v]
        a11 = wv * tensor[v, 0]
        a12 = wv * tensor[v, 1]
        a22 = wv * tensor[v, 2]
        total = wv
        for p in range(vv_indptr[v], vv_indptr[v + 1]):
            j = vv_indices[p]
            mx, my, mz = normals[j, 0], normals[j, 1], normals[j, 2]
            if not (math.isfinite(tensor[j, 0]) and math.isfinite(mx)):
                continue
            c = nx * mx + ny * my + nz * mz
            if not c > 0.0:
                continue
            kx = ny * mz - nz * my
            ky = nz * mx - nx * mz
            kz = nx * my - ny * mx
            # R^T t1 and R^T t2: rotate v's frame into j's tangent plane
            kt = (kx * t1x + ky * t1y + kz * t1z) / (1.0 + c)
            ax = c * t1x + (ky * t1z - kz * t1y) + kt * kx
            ay = c * t1y + (kz * t1x - kx * t1z) + kt * ky
            az = c * t1z + (kx * t1y - ky * t1x) + kt * kz
            kt = (kx * t2x + ky * t2y + kz * t2z) / (1.0 + c)
            bx = c * t2x + (ky * t2z - kz * t2y) + kt * kx
            by = c * t2y + (kz * t2x - kx * t2z) + kt * ky
            bz = c * t2z + (kx * t2y - ky * t2x) + kt * kz
            u1x, u1y, u1z, u2x, u2y, u2z = tangent_frame(mx, my, mz)
            a1 = ax * u1x + ay * u1y + az * u1z
            a2 = ax * u2x + ay * u2y + az * u2z
            b1 = bx * u1x + by * u1y + bz * u1z
            b2 = bx * u2x + by * u2y + bz * u2z
            s11, s12, s22 = tensor[j, 0], tensor[j, 1], tensor[j, 2]
            wj = weights[j]
            a11 += wj * (s11 * a1 * a1 + 2.0 * s12 * a1 * a2 + s22 * a2 * a2)
            a12 += wj * (s11 * a1 * b1 + s12 * (a1 * b2 + a2 * b1) + s22 * a2 * b2)
            a22 += wj * (s11 * b1 * b1 + 2.0 * s12 * b1 * b2 + s22 * b2 * b2)
            total += wj
        if total > 0.0:
            out[v, 0] = a11 / total
            out[v, 1] = a12 / total
            out[v, 2] = a22 / total
    return out


def smooth_tensors(tensor, normals, weights, vv_indptr, vv_indices, iterations: int):
    """Apply :func:`smooth_tensor_step` ``iterations`` times (the input is not modified)."""
    for _ in range(int(iterations)):
        tensor = smooth_tensor_step(tensor, normals, weights, vv_indptr, vv_indices)
    return tensor
