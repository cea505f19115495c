"""Welding: merge vertices closer than a tolerance relative to the bounding-box diagonal.

STL files, triangle soups and meshes split at texture seams list one surface point as several
vertices, which makes every such vertex a boundary vertex. :func:`~meshcurv.io.weld` joins them:

1. vertices with bit-identical coordinates (``-0.0`` equals ``0.0``) are one group;
2. with ``tol > 0``, groups whose positions are at most ``tol * diagonal`` apart (Euclidean
   distance; ``diagonal`` is the length of the bounding-box diagonal) are joined, transitively
   (a chain of close vertices becomes one vertex: single linkage);
3. each group becomes the vertex of its lowest index, at that vertex's position (no averaging:
   the file's coordinates are kept), and the surviving vertices keep their relative order;
4. faces are renumbered; a face that the weld collapses (two of its corners joined) is removed.
   Faces that were already degenerate stay.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Welded(NamedTuple):
    """What :func:`~meshcurv.io.weld` returns: the mesh and what it changed."""

    vertices: np.ndarray
    faces: np.ndarray
    n_merged: int
    """Vertices removed (joined into another vertex)."""
    n_faces_removed: int
    """Faces removed because two of their corners were joined."""
    distance: float
    """The absolute joining distance ``tol * diagonal``."""


#: odd 64-bit multipliers of the coordinate hash in :func:`exact_groups`
_HASH = (0x9E3779B97F4A7C15, 0xC2B2AE3D27D4EB4F, 0x165667B19E3779F9)


def exact_groups(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Group points with identical coordinates (``-0.0`` equals ``0.0``; NaN is never joined).

    Returns ``(group, first)``: the group of every point, and the lowest point index of every
    group (groups are numbered in no particular order). One stable sort of a 64-bit hash of the
    coordinates' bit patterns, each group checked to hold one position only (if a hash collision
    ever joins two positions, the points are sorted by their coordinates instead); several times
    faster than ``np.unique(axis=0)``.
    """
    P = np.ascontiguousarray(points)
    P = P + P.dtype.type(0)  # -0.0 + 0.0 = 0.0: one bit pattern per value
    n = P.shape[0]
    bits = P.view(np.uint64 if P.dtype.itemsize == 8 else np.uint32).reshape(n, -1)
    key = np.zeros(n, dtype=np.uint64)
    for j, c in enumerate(_HASH):
        column = bits[:, j].astype(np.uint64)
        key ^= (column ^ (column >> np.uint64(29))) * np.uint64(c) + np.uint64(j)
    order = np.argsort(key, kind="stable")
    ordered = bits[order]
    starts = np.ones(n, dtype=bool)
    starts[1:] = key[order][1:] != key[order][:-1]
    if (~starts[1:] & (ordered[1:] != ordered[:-1]).any(axis=1)).any():  # a collision
        order = np.lexsort(bits.T[::-1])
        ordered = bits[order]
        starts[1:] = (ordered[1:] != ordered[:-1]).any(axis=1)
    starts |= np.isnan(P[order]).any(axis=1)  # a NaN position is a group of its own
    group = np.empty(n, dtype=np.int64)
    group[order] = np.cumsum(starts) - 1
    return group, order[starts]  # stable sort: a group's first member has its lowest index


def first_appearance(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Identical points joined, numbered in order of first appearance: ``(unique, index)``.

    ``unique[index[i]] == points[i]``; ``unique`` lists each position where it first occurs
    (this is how STL facet corners become vertices).
    """
    group, first = exact_groups(points)
    order = np.argsort(first, kind="stable")
    rank = np.empty(order.size, dtype=np.int64)
    rank[order] = np.arange(order.size)
    return np.asarray(points)[first[order]], rank[group]


def check_tolerance(tol: float) -> float:
    """``tol`` as a float in ``[0, 1)``, or a ValueError/TypeError saying what is wrong."""
    if isinstance(tol, bool) or not isinstance(tol, int | float | np.floating | np.integer):
        raise TypeError(
            f"weld must be a number (a fraction of the bounding-box diagonal), got {tol!r}"
        )
    tol = float(tol)
    if not (0.0 <= tol < 1.0):
        raise ValueError(
            f"weld must be in [0, 1) (a fraction of the bounding-box diagonal, e.g. 1e-9); "
            f"got {tol!r}"
        )
    return tol


def weld(vertices: np.ndarray, faces: np.ndarray, tol: float = 0.0) -> Welded:
    """Merge coincident and near-coincident vertices (see the module text for the rules).

    Parameters
    ----------
    vertices : (n, 3) float ndarray
    faces : (m, 3) int ndarray
    tol : float
        Joining distance as a fraction of the bounding-box diagonal, in ``[0, 1)``. ``0`` joins
        only bit-identical positions.

    Returns
    -------
    Welded
        ``(vertices, faces, n_merged, n_faces_removed, distance)``.

    Examples
    --------
    >>> import numpy as np
    >>> V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 1e-12], [1, 1, 0]], float)
    >>> F = np.array([[0, 1, 2], [3, 4, 2]])
    >>> w = weld(V, F, 1e-9)
    >>> w.n_merged, w.faces.tolist()
    (1, [[0, 1, 2], [1, 3, 2]])
    """
    tol = check_tolerance(tol)
    V = np.asarray(vertices, dtype=np.float64)
    F = np.asarray(faces, dtype=np.int64)
    n = V.shape[0]
    if n == 0:
        return Welded(V, F, 0, 0, 0.0)
    group, rep = exact_groups(V)  # 1. rep: lowest index of each group of identical positions
    diagonal = float(np.linalg.norm(V.max(axis=0) - V.min(axis=0)))
    distance = tol * diagonal
    if distance > 0.0 and rep.size > 1:
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components
        from scipy.spatial import cKDTree

        P = V[rep]
        pairs = cKDTree(P).query_pairs(distance, output_type="ndarray")
        if pairs.size:
            k = rep.size
            graph = coo_matrix(
                (np.ones(len(pairs), dtype=np.int8), (pairs[:, 0], pairs[:, 1])), shape=(k, k)
            )
            _, label = connected_components(graph, directed=False)
            low = np.full(label.max() + 1, n, dtype=np.int64)
            np.minimum.at(low, label, rep)
            rep = low[label]  # per exact group: lowest vertex index of its joined cluster
    target = rep[group]  # per vertex: the vertex it becomes
    keep = target == np.arange(n)
    new_index = np.cumsum(keep) - 1
    mapping = new_index[target]
    n_merged = int(n - keep.sum())
    if n_merged == 0:
        return Welded(V, F, 0, 0, distance)
    F2 = mapping[F]
    was_ok = (F[:, 0] != F[:, 1]) & (F[:, 1] != F[:, 2]) & (F[:, 0] != F[:, 2])
    now_ok = (F2[:, 0] != F2[:, 1]) & (F2[:, 1] != F2[:, 2]) & (F2[:, 0] != F2[:, 2])
    drop = was_ok & ~now_ok
    return Welded(
        np.ascontiguousarray(V[keep]),
        np.ascontiguousarray(F2[~drop]),
        n_merged,
        int(drop.sum()),
        distance,
    )
