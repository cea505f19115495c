"""Shared loops of the drop-ins: vertex -> faces lists and a uniform grid for ball queries."""

from __future__ import annotations

import math

import numpy as np

from .._jit import empty_ints, kernel


@kernel
def vertex_faces(F, n):
    """CSR vertex -> faces (a face once per corner it has at the vertex, in increasing order)."""
    indptr = np.zeros(n + 1, np.int64)
    for f in range(F.shape[0]):
        for c in range(3):
            indptr[F[f, c] + 1] += 1
    for v in range(n):
        indptr[v + 1] += indptr[v]
    fill = indptr[:-1].copy()
    faces = empty_ints(indptr[n])
    for f in range(F.shape[0]):
        for c in range(3):
            v = F[f, c]
            faces[fill[v]] = f
            fill[v] += 1
    return indptr, faces


@kernel
def grid_dims(lo, hi, cell):
    """Cells per axis of a grid of cubes of side ``cell`` from ``lo`` to ``hi`` (at least 1)."""
    dims = np.empty(3, np.int64)
    for d in range(3):
        dims[d] = max(1, int(math.floor((hi[d] - lo[d]) / cell)) + 1)
    return dims


@kernel
def cell_of(x, lo, cell, dims, d):
    """Index along axis ``d`` of the cell holding coordinate ``x`` (clamped into the grid)."""
    i = int(math.floor((x - lo[d]) / cell))
    return min(max(i, 0), dims[d] - 1)


@kernel
def build_grid(P, lo, cell, dims):
    """Bucket the points ``P`` into the grid: CSR ``(cell_start, members)`` by cell index."""
    n_cells = dims[0] * dims[1] * dims[2]
    start = np.zeros(n_cells + 1, np.int64)
    key = np.empty(P.shape[0], np.int64)
    for p in range(P.shape[0]):
        ix = cell_of(P[p, 0], lo, cell, dims, 0)
        iy = cell_of(P[p, 1], lo, cell, dims, 1)
        iz = cell_of(P[p, 2], lo, cell, dims, 2)
        key[p] = (ix * dims[1] + iy) * dims[2] + iz
        start[key[p] + 1] += 1
    for c in range(n_cells):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    members = np.empty(P.shape[0], np.int64)
    for p in range(P.shape[0]):
        members[fill[key[p]]] = p
        fill[key[p]] += 1
    return start, members


def grid_for(P: np.ndarray, reach: float) -> tuple[np.ndarray, float, np.ndarray]:
    """Origin, cell side and cells per axis for ball queries of radius ``reach`` among ``P``.

    The cell side is ``reach``, but never so small that the grid has more than about
    ``8 len(P)`` cells.
    """
    lo = P.min(axis=0)
    hi = P.max(axis=0)
    extent = hi - lo
    volume_cell = float(np.prod(np.maximum(extent, 1e-300))) / (8.0 * max(len(P), 1))
    floor = volume_cell ** (1.0 / 3.0)
    cell = max(float(reach), floor, float(extent.max()) * 1e-9, 1e-300)
    return lo, cell, grid_dims(lo, hi, cell)
