"""Shared arithmetic of the drop-ins' loops: edge vectors, lengths and cross products.

Each helper is the operations that its callers wrote out before, in the same order, so the
values do not change by a bit (Numba compiles the small helpers into their callers).
"""

from __future__ import annotations

import math

from .._jit import kernel


@kernel
def cross(ax, ay, az, bx, by, bz):
    r""":math:`a \times b`."""
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@kernel
def face_edges(V, a, b, c):
    """The edges around the triangle ``(a, b, c)``, nine numbers: ``x, y, z`` of each in turn.

    ``V[b] - V[a]``, ``V[c] - V[b]``, ``V[a] - V[c]``.
    """
    return (
        V[b, 0] - V[a, 0], V[b, 1] - V[a, 1], V[b, 2] - V[a, 2],
        V[c, 0] - V[b, 0], V[c, 1] - V[b, 1], V[c, 2] - V[b, 2],
        V[a, 0] - V[c, 0], V[a, 1] - V[c, 1], V[a, 2] - V[c, 2],
    )  # fmt: skip


@kernel
def corner_edges(V, k, i, j):
    """The two edges from the corner ``k``: ``V[i] - V[k]`` and ``V[j] - V[k]`` (six numbers)."""
    return (
        V[i, 0] - V[k, 0], V[i, 1] - V[k, 1], V[i, 2] - V[k, 2],
        V[j, 0] - V[k, 0], V[j, 1] - V[k, 1], V[j, 2] - V[k, 2],
    )  # fmt: skip


@kernel
def corner_cross(V, k, i, j):
    r""":math:`(V_i - V_k) \times (V_j - V_k)`, the cross product of the edges from ``k``."""
    ax, ay, az, bx, by, bz = corner_edges(V, k, i, j)
    return cross(ax, ay, az, bx, by, bz)


@kernel
def distance(V, a, b):
    """``|V[a] - V[b]|``, as the square root of the sum of the squared differences."""
    return math.sqrt((V[a, 0] - V[b, 0]) ** 2 + (V[a, 1] - V[b, 1]) ** 2 + (V[a, 2] - V[b, 2]) ** 2)
