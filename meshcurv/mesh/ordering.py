r"""Sparse factorisation of the mesh's symmetric positive definite systems, in a good order.

The heat method (:mod:`meshcurv.applications.geodesic`) and implicit curvature flow
(:mod:`meshcurv.applications.flow`) solve systems like ``(M - t L) x = b`` whose sparsity is the
mesh's edge graph. scipy's SuperLU orders such matrices poorly (its COLAMD fill on a 100k-vertex
sphere is about twice that of the ordering below, and the factorisation about five times slower), so
the vertices are first put in
*nested dissection* order (George 1973), computed from the vertex positions:

1. split the vertex set at the median of its longest bounding-box axis;
2. the vertices of the lower half with an edge into the upper half form the *separator*;
3. order the lower half (without the separator), then the upper half, recursively, and the
   separator last -- eliminating it last means no fill crosses between the halves.

Subsets of at most ``leaf`` vertices are kept in their given order. The matrix permuted that way
is factorised by SuperLU with the natural column order and diagonal pivots (the matrices are
symmetric positive definite, so no pivoting is needed).

References
----------
A. George, "Nested dissection of a regular finite element mesh", SIAM Journal on Numerical
Analysis 10(2), 1973. doi:10.1137/0710032
"""

from __future__ import annotations

import numpy as np
import scipy.sparse
import scipy.sparse.linalg

__all__ = ["SPDFactor", "nested_dissection_order"]


def nested_dissection_order(V, vv_indptr, vv_indices, leaf: int = 64) -> np.ndarray:
    """A fill-reducing vertex order by geometric nested dissection (see the module docstring).

    Parameters
    ----------
    V : (n, 3) float64
        Vertex positions (only used to split).
    vv_indptr, vv_indices : CSR vertex -> neighbours (the matrix's sparsity pattern).
    leaf : int, default 64
        Subsets this small are not split further.

    Returns
    -------
    (n,) int64
        A permutation of ``0 .. n - 1``.

    Examples
    --------
    >>> from meshcurv import build_adjacency
    >>> from meshcurv.reference.meshes import icosphere
    >>> s = icosphere(3)
    >>> adj = build_adjacency(s.faces, s.n_vertices)
    >>> p = nested_dissection_order(s.vertices, adj.vv_indptr, adj.vv_indices)
    >>> bool((np.sort(p) == np.arange(s.n_vertices)).all())
    True
    """
    V = np.asarray(V, dtype=np.float64)
    n = V.shape[0]
    upper = np.zeros(n, bool)  # scratch: the upper half of the subset being split
    out = []
    todo = [(np.arange(n, dtype=np.int64), False)]  # (subset, already final)
    while todo:
        subset, final = todo.pop()
        if final or subset.size <= leaf:
            out.append(subset)
            continue
        P = V[subset]
        axis = int(np.argmax(P.max(axis=0) - P.min(axis=0)))
        x = P[:, axis]
        high = x > np.median(x)
        if high.all() or not high.any():  # all on one point: nothing to split
            out.append(subset)
            continue
        lower = subset[~high]
        upper[subset[high]] = True
        # rows of the lower vertices in the CSR arrays, flattened
        starts = vv_indptr[lower]
        counts = vv_indptr[lower + 1] - starts
        row = np.repeat(np.arange(lower.size), counts)
        pos = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts - starts, counts)
        touches = np.zeros(lower.size, bool)
        np.logical_or.at(touches, row, upper[vv_indices[pos]])
        upper[subset[high]] = False
        # popped last-in first-out: lower half, then upper half, then the separator
        todo.append((lower[touches], True))
        todo.append((subset[high], False))
        todo.append((lower[~touches], False))
    return np.concatenate(out) if out else np.zeros(0, np.int64)


class SPDFactor:
    """SuperLU factorisation of a symmetric positive definite matrix in a given order.

    Parameters
    ----------
    A : (n, n) scipy.sparse matrix
    order : (n,) int64
        Elimination order (from :func:`nested_dissection_order`).

    Examples
    --------
    >>> A = scipy.sparse.csr_matrix([[4.0, 1.0], [1.0, 3.0]])
    >>> x = SPDFactor(A, np.array([1, 0])).solve(np.array([1.0, 2.0]))
    >>> np.allclose(A @ x, [1.0, 2.0])
    True
    """

    def __init__(self, A, order: np.ndarray):
        A = scipy.sparse.csr_matrix(A)
        self.order = np.asarray(order, dtype=np.int64)
        permuted = A[self.order][:, self.order].tocsc()
        self._lu = scipy.sparse.linalg.splu(
            permuted,
            permc_spec="NATURAL",
            diag_pivot_thresh=0.0,
            options={"SymmetricMode": True},
        )

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``A^{-1} b`` for ``b`` of shape ``(n,)`` or ``(n, k)``."""
        b = np.asarray(b, dtype=np.float64)
        x = np.empty_like(b)
        x[self.order] = self._lu.solve(np.ascontiguousarray(b[self.order]))
        return x
