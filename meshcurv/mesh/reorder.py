"""Vertex and face order for locality: renumber a mesh along a space-filling curve.

Every stage reads, for each vertex, the positions of its neighbours. When neighbours have nearby
indices those reads hit the cache; when the vertex order is random (a mesh assembled from parts,
shuffled for learning, written by a tool that hashes vertices) nearly every read misses, and the
whole computation gets several times slower. Numbering the vertices along a *Morton curve*
(Z-order: sort by the interleaved bits of the quantised coordinates) puts vertices that are
close in space close in memory, and sorting the faces by their smallest new vertex index does
the same for the faces. This is an O(n log n) sort of integer keys, a small fraction of one
``compute_curvatures`` call.

Values computed on the reordered mesh belong to ``vertices[order.vertices]``; put them back into
the caller's order with :meth:`.restore`. They equal the values of the original mesh
up to rounding (sums over a vertex's faces are taken in another order), and the flags are the
same.

References
----------
G. M. Morton, "A computer oriented geodetic data base and a new technique in file sequencing",
IBM technical report, 1966.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._jit import empty_ints, kernel
from .._validate import check_faces, check_vertices

__all__ = ["Reordering", "reorder", "morton_codes"]

#: Bits per coordinate of the Morton key (3 x 21 = 63 bits fit an unsigned 64-bit integer).
MORTON_BITS = 21


def _spread_bits(x: np.ndarray) -> np.ndarray:
    """Two zero bits after each of the 21 low bits of ``x``: ``b2b1b0 -> b200b100b0`` (uint64)."""
    x = x.astype(np.uint64) & np.uint64(0x1FFFFF)
    x = (x | (x << np.uint64(32))) & np.uint64(0x1F00000000FFFF)
    x = (x | (x << np.uint64(16))) & np.uint64(0x1F0000FF0000FF)
    x = (x | (x << np.uint64(8))) & np.uint64(0x100F00F00F00F00F)
    x = (x | (x << np.uint64(4))) & np.uint64(0x10C30C30C30C30C3)
    x = (x | (x << np.uint64(2))) & np.uint64(0x1249249249249249)
    return x


def morton_codes(
    points: np.ndarray, lo: np.ndarray | None = None, hi: np.ndarray | None = None
) -> np.ndarray:
    """Morton (Z-order) key of each point: its coordinates quantised to 21 bits, interleaved.

    Without a box, the points' own bounding box is mapped to ``[0, 2^21 - 1]`` on every axis
    with one common scale, so the curve does not depend on the aspect ratio of the box. With a
    box ``[lo, hi]`` (points read block by block, keyed in the box of all of them) every axis is
    mapped to ``[0, 2^21 - 1]`` on its own; an axis with ``hi == lo`` maps to 0.
    """
    points = np.asarray(points, np.float64)
    if lo is None:
        lo = points.min(axis=0)
        extent = float((points.max(axis=0) - lo).max())
        scale = (2**MORTON_BITS - 1) / extent if extent > 0.0 else 0.0
    else:
        scale = (2**MORTON_BITS - 1) / np.where(hi > lo, hi - lo, 1.0)
    q = np.clip(((points - lo) * scale).astype(np.int64), 0, None)
    return (
        _spread_bits(q[:, 0])
        | (_spread_bits(q[:, 1]) << np.uint64(1))
        | (_spread_bits(q[:, 2]) << np.uint64(2))
    )


@dataclass(frozen=True)
class Reordering:
    """A renumbered mesh and the permutations that made it.

    Attributes
    ----------
    vertices_out : (n, 3) float64
        ``vertices[vertex_order]``.
    faces_out : (m, 3) int64
        ``faces[face_order]`` with every index renumbered.
    vertex_order : (n,) int64
        New vertex ``i`` is old vertex ``vertex_order[i]``.
    face_order : (m,) int64
        New face ``f`` is old face ``face_order[f]``.
    """

    vertices_out: np.ndarray
    faces_out: np.ndarray
    vertex_order: np.ndarray
    face_order: np.ndarray

    def restore(self, values: np.ndarray) -> np.ndarray:
        """Per-vertex ``values`` of the reordered mesh, in the original vertex order (a copy)."""
        values = np.asarray(values)
        out = np.empty_like(values)
        out[self.vertex_order] = values
        return out

    def restore_faces(self, values: np.ndarray) -> np.ndarray:
        """Per-face ``values`` of the reordered mesh, in the original face order (a copy)."""
        values = np.asarray(values)
        out = np.empty_like(values)
        out[self.face_order] = values
        return out


@kernel
def renumber_and_sort_faces(F, new_index):
    """Faces renumbered by ``new_index`` and sorted by their smallest new index (counting sort).

    Returns
    -------
    faces_out : (m, 3) int64
    face_order : (m,) int64
        New face ``f`` is old face ``face_order[f]``; faces with the same smallest index keep
        their relative order.
    """
    m = F.shape[0]
    n = new_index.shape[0]
    cursor = np.zeros(n + 1, np.int64)
    for f in range(m):
        cursor[min(new_index[F[f, 0]], new_index[F[f, 1]], new_index[F[f, 2]]) + 1] += 1
    for v in range(n):
        cursor[v + 1] += cursor[v]
    face_order = empty_ints(m)
    faces_out = np.empty((m, 3), np.int64)
    for f in range(m):
        a, b, c = new_index[F[f, 0]], new_index[F[f, 1]], new_index[F[f, 2]]
        slot = cursor[min(a, b, c)]
        cursor[min(a, b, c)] = slot + 1
        face_order[slot] = f
        faces_out[slot, 0] = a
        faces_out[slot, 1] = b
        faces_out[slot, 2] = c
    return faces_out, face_order


def reorder(vertices, faces) -> Reordering:
    """Renumber vertices along a Morton curve and sort faces by their first vertex.

    Parameters
    ----------
    vertices : (n, 3) array_like of float
    faces : (m, 3) array_like of int

    Returns
    -------
    Reordering
        The renumbered arrays (``vertices_out``, ``faces_out``) and the permutations, with
        :meth:`.restore` to map per-vertex results back.

    Examples
    --------
    >>> import numpy as np, meshcurv
    >>> from meshcurv.reference.meshes import torus
    >>> t = torus(40, 20)
    >>> rng = np.random.default_rng(0)
    >>> shuffle = rng.permutation(t.n_vertices)
    >>> V = t.vertices[shuffle]
    >>> F = np.argsort(shuffle)[t.faces]
    >>> r = meshcurv.reorder(V, F)
    >>> c = meshcurv.compute_curvatures(r.vertices_out, r.faces_out)
    >>> H = r.restore(c.mean)  # in the order of V
    >>> bool(np.allclose(H, meshcurv.compute_curvatures(V, F).mean, rtol=1e-9))
    True
    """
    V = check_vertices(vertices)
    F = check_faces(faces, V.shape[0])
    n = V.shape[0]
    vertex_order = np.argsort(morton_codes(V)).astype(np.int64, copy=False)
    new_index = np.empty(n, np.int64)
    new_index[vertex_order] = np.arange(n)
    faces_out, face_order = renumber_and_sort_faces(F, new_index)
    return Reordering(
        vertices_out=V[vertex_order], faces_out=faces_out, vertex_order=vertex_order,
        face_order=face_order,
    )  # fmt: skip
