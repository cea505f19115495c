"""From a curvature tensor to principal curvatures and directions, and back.

Every estimator ends in a symmetric 2x2 tensor ``(s11, s12, s22)`` in the tangent frame
``(t1, t2)`` of the vertex normal (:func:`meshcurv.stages.normals.tangent_frame`). Its
eigenvalues are ``k1 >= k2`` (:func:`meshcurv.stages.principal.symmetric_eigen_2x2`) and the
eigenvector of ``k1``, ``(cos phi, sin phi)`` in that frame, is ``dir1``; ``dir2 = n x dir1``.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import empty_bools, empty_floats, empty_vectors, kernel, parallel_kernel, prange
from ..stages.normals import tangent_frame
from ..stages.principal import symmetric_eigen_2x2


@parallel_kernel
def tensor_principal_kernel(tensor, normals):
    """Eigen-decompose the per-vertex 2x2 tensors into ``k1 >= k2`` and unit 3D directions.

    Parameters
    ----------
    tensor : (n, 3) float64
        ``(s11, s12, s22)`` in the frame ``(t1, t2)`` of each vertex normal.
    normals : (n, 3) float64

    Returns
    -------
    k1, k2 : (n,) float64
        NaN where the tensor is undefined.
    dir1, dir2 : (n, 3) float64
        ``dir1 = cos(phi) t1 + sin(phi) t2``, ``dir2 = n x dir1``; the frame ``t1, t2`` where
        the tensor is undefined, NaN where the normal is.
    fallback : (n,) bool
        The tensor is undefined.
    """
    n = normals.shape[0]
    k1 = empty_floats(n)
    k2 = empty_floats(n)
    dir1 = empty_vectors(n)
    dir2 = empty_vectors(n)
    fallback = empty_bools(n)
    for v in prange(n):
        fallback[v] = False
        nx, ny, nz = normals[v, 0], normals[v, 1], normals[v, 2]
        if not (math.isfinite(nx) and math.isfinite(ny) and math.isfinite(nz)):
            k1[v] = np.nan
            k2[v] = np.nan
            dir1[v, :] = np.nan
            dir2[v, :] = np.nan
            fallback[v] = True
            continue
        t1x, t1y, t1z, t2x, t2y, t2z = tangent_frame(nx, ny, nz)
        s11, s12, s22 = tensor[v, 0], tensor[v, 1], tensor[v, 2]
        if not (math.isfinite(s11) and math.isfinite(s12) and math.isfinite(s22)):
            k1[v] = np.nan
            k2[v] = np.nan
            dir1[v, 0], dir1[v, 1], dir1[v, 2] = t1x, t1y, t1z
            dir2[v, 0], dir2[v, 1], dir2[v, 2] = t2x, t2y, t2z
            fallback[v] = True
            continue
        kmax, kmin, phi = symmetric_eigen_2x2(s11, s12, s22)
        k1[v] = kmax
        k2[v] = kmin
        cs = math.cos(phi)
        sn = math.sin(phi)
        d1x = cs * t1x + sn * t2x
        d1y = cs * t1y + sn * t2y
        d1z = cs * t1z + sn * t2z
        dir1[v, 0], dir1[v, 1], dir1[v, 2] = d1x, d1y, d1z
        dir2[v, 0] = ny * d1z - nz * d1y
        dir2[v, 1] = nz * d1x - nx * d1z
        dir2[v, 2] = nx * d1y - ny * d1x
    return k1, k2, dir1, dir2, fallback


@parallel_kernel
def principal_to_tensor_kernel(k1, k2, dir1, normals):
    """``k1 d1 d1^T + k2 d2 d2^T`` as ``(s11, s12, s22)`` in each vertex's frame (NaN kept)."""
    n = normals.shape[0]
    tensor = np.empty((n, 3))
    for v in prange(n):
        nx, ny, nz = normals[v, 0], normals[v, 1], normals[v, 2]
        if not (math.isfinite(nx) and math.isfinite(k1[v]) and math.isfinite(k2[v])):
            tensor[v, :] = np.nan
            continue
        t1x, t1y, t1z, t2x, t2y, t2z = tangent_frame(nx, ny, nz)
        cs = dir1[v, 0] * t1x + dir1[v, 1] * t1y + dir1[v, 2] * t1z
        sn = dir1[v, 0] * t2x + dir1[v, 1] * t2y + dir1[v, 2] * t2z
        tensor[v, 0] = k1[v] * cs * cs + k2[v] * sn * sn
        tensor[v, 1] = (k1[v] - k2[v]) * cs * sn
        tensor[v, 2] = k1[v] * sn * sn + k2[v] * cs * cs
    return tensor


@kernel
def transport_tensor(s11, s12, s22, mx, my, mz, nx, ny, nz):
    """A tangent tensor in the frame of unit normal ``m``, carried to the frame of ``n``.

    The smallest rotation ``R`` taking ``m`` to ``n`` (Rodrigues' formula; the same transport as
    :func:`meshcurv.estimators.smoothing.smooth_tensor_step`): the components in the frame
    ``(t1, t2)`` of ``n`` are ``(R^T t_a)^T S (R^T t_b)``. Requires ``m . n > -1``.
    """
    t1x, t1y, t1z, t2x, t2y, t2z = tangent_frame(nx, ny, nz)
    c = nx * mx + ny * my + nz * mz
    kx = ny * mz - nz * my
    ky = nz * mx - nx * mz
    kz = nx * my - ny * mx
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
    return (
        s11 * a1 * a1 + 2.0 * s12 * a1 * a2 + s22 * a2 * a2,
        s11 * a1 * b1 + s12 * (a1 * b2 + a2 * b1) + s22 * a2 * b2,
        s11 * b1 * b1 + 2.0 * s12 * b1 * b2 + s22 * b2 * b2,
    )
