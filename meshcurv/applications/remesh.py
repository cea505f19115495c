r"""Curvature-adaptive remeshing: isotropic triangles sized to keep the chord error bounded.

Sizing field
------------
An edge of length :math:`\ell` on a curve of curvature :math:`\kappa` stands off the curve by
the sagitta :math:`\kappa \ell^2 / 8` at its midpoint (to leading order), so edges no longer than

.. math:: \ell = \sqrt{8 \varepsilon / \kappa}, \qquad \kappa = \max(|k_1|, |k_2|),

keep the chord error below :math:`\varepsilon` in every direction (:func:`sizing_field`, with
the principal curvatures of :func:`meshcurv.compute_curvatures`). The lengths are clamped to
``[min_length, max_length]`` and then limited so that neighbouring targets differ by at most
``gradation`` per unit of distance (a Lipschitz limit, :func:`limit_gradation`):

.. math:: \ell_j \le \ell_i + g \, |p_i - p_j| \quad \text{for every edge } (i, j).

Vertices whose curvature cannot be trusted (not :func:`meshcurv.mesh.flags.usable`) and
vertices on a crease (where the curvature of a smooth fit says nothing about the faces on
either side) start at ``max_length`` and take their size from their neighbours through the
same limit.

Instead of :math:`\varepsilon`, a vertex count ``N`` can be asked for: :math:`\varepsilon` is
found by bisection so that the predicted count (:func:`predicted_vertex_count`)

.. math:: N \approx c \sum_i A_i / \ell_i^2, \qquad c = \text{VERTEX_DENSITY},

matches; ``A_i`` is a third of the area of the faces of vertex ``i``. For equilateral triangles
``c = 2 / \sqrt 3`` (two triangles of area :math:`\sqrt 3 \ell^2 / 4` per vertex);
:data:`VERTEX_DENSITY` is that constant scaled by the count the remesher produced on spheres,
ellipsoids and tori.

Remeshing
---------
:func:`remesh` is the remesher of Botsch and Kobbelt, "A remeshing approach to multiresolution
modeling", Symposium on Geometry Processing 2004, with per-vertex target lengths. Each of
``iterations`` rounds

1. splits every edge longer than ``4/3`` of the mean target of its ends at its midpoint;
2. collapses every edge shorter than ``4/5`` of it, unless that would make an edge longer than
   ``4/3``, fold a face, break the manifold (the link condition) or move a crease, a corner or
   the boundary;
3. flips edges to bring the valences towards 6 (4 on the boundary), then flips the edges
   opposite an angle above 120 degrees where that widens the smallest angle;
4. moves each vertex by tangential smoothing (area-weighted,
   :mod:`~meshcurv.applications.remesh_surface`);
5. projects each vertex to the closest point of the input surface, and sets its target length
   to the input's sizing field interpolated there.

Input edges whose faces meet at a dihedral angle above ``feature_angle`` (and boundary edges)
are creases: they are split along the crease only, never flipped, and a crease vertex is only
collapsed along its crease and is smoothed and projected along the input crease polylines.
Vertices with other than two crease edges, or where the crease turns by more than
``feature_angle``, are corners and stay where they are. Uniform remeshing is the same with one
target length everywhere. The local operations are the kernels of
:mod:`~meshcurv.applications.remesh_ops`.
"""

from __future__ import annotations

import heapq
import math
import numbers
from dataclasses import dataclass

import numpy as np

from .._jit import kernel
from .._validate import check_mesh
from ..api import compute_curvatures
from ..mesh.adjacency import vertex_face_csr
from ..mesh.flags import usable
from . import remesh_ops as ops
from .remesh_surface import keep_unfolded, project_to_input, tangential_smoothing

__all__ = [
    "DEFAULT_GRADATION",
    "VERTEX_DENSITY",
    "Remeshed",
    "crease_edges",
    "limit_gradation",
    "predicted_vertex_count",
    "remesh",
    "sizing_field",
    "uniform_length",
]

#: Default Lipschitz constant of the sizing field (target length change per unit of distance).
DEFAULT_GRADATION = 0.5

#: ``c`` of the predicted count ``N = c sum_i A_i / l_i^2``: ``2 / sqrt(3)`` times the ratio of
#: the vertex counts the remesher made to that of equilateral triangles of the target length.
VERTEX_DENSITY = 2.0 / math.sqrt(3.0) * 0.97

#: Default ``min_length`` and ``max_length``: these multiples of the input's mean edge length
#: and of its bounding-box diagonal.
MIN_LENGTH_OF_MEAN_EDGE = 0.1
MAX_LENGTH_OF_DIAGONAL = 0.05


# --- creases and the sizing field --------------------------------------------------------------


def _face_normals(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    return n / np.where(norm > 0, norm, 1.0)


def _corner_table(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``FV`` and ``OPP`` of an oriented manifold mesh; a ValueError for any other."""
    FV = np.ascontiguousarray(F.ravel())
    OPP, twice = ops.opposite_table(FV, F.shape[0])
    if twice >= 0:
        a, b = int(FV[twice]), int(FV[ops.nxt(twice)])
        raise ValueError(
            f"faces must form an oriented manifold; the edge ({a}, {b}) has more than two faces "
            "or two faces wound against each other (orient and split non-manifold edges first, "
            "e.g. with meshcurv.mesh.orientation)"
        )
    return FV, OPP


def _crease_halfedges(V, F, FV, OPP, feature_angle: float | None) -> np.ndarray:
    if feature_angle is None:
        return OPP < 0
    normals = _face_normals(V, F)
    h = np.arange(FV.shape[0])
    inner = OPP >= 0
    cos = np.einsum("ij,ij->i", normals[h // 3], normals[np.where(inner, OPP, h) // 3])
    return ~inner | (cos < math.cos(math.radians(feature_angle)))


def crease_edges(vertices, faces, feature_angle: float | None = 30.0) -> np.ndarray:
    """Edges whose two faces meet at a dihedral angle above ``feature_angle``, and boundary edges.

    Parameters
    ----------
    vertices : (n, 3) array_like of float
    faces : (m, 3) array_like of int
        An oriented manifold triangle mesh.
    feature_angle : float, default 30.0
        Degrees between the two face normals above which an edge is a crease.

    Returns
    -------
    (k, 2) int64
        Vertex pairs, each edge once.

    Examples
    --------
    >>> V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 1]]
    >>> crease_edges(V, [[0, 1, 2], [2, 1, 3]], 30.0).shape  # the four boundary edges and the fold
    (5, 2)
    """
    V, F = check_mesh(vertices, faces)
    feature_angle = _check_angle(feature_angle)
    FV, OPP = _corner_table(V, F)
    return _undirected(FV, OPP, _crease_halfedges(V, F, FV, OPP, feature_angle))


def _undirected(FV, OPP, mask) -> np.ndarray:
    h = np.flatnonzero(mask & ((OPP < 0) | (np.arange(FV.shape[0]) < OPP)))
    nxt = h - h % 3 + (h % 3 + 1) % 3
    return np.stack([FV[h], FV[nxt]], axis=1).astype(np.int64)


@kernel
def limit_gradation(V, vv_indptr, vv_indices, sizes, gradation):
    r"""Largest field ``<= sizes`` with :math:`\ell_j \le \ell_i + g |p_i - p_j|` on every edge.

    A Dijkstra pass from the smallest size: each vertex, taken in increasing order of its final
    size, lowers its neighbours to ``l_i + g |p_i - p_j|``.
    """
    out = sizes.copy()
    n = out.shape[0]
    heap = [(out[i], i) for i in range(n)]
    heapq.heapify(heap)
    while len(heap) > 0:
        size, i = heapq.heappop(heap)
        if size > out[i]:
            continue
        for s in range(vv_indptr[i], vv_indptr[i + 1]):
            j = vv_indices[s]
            d = 0.0
            for k in range(3):
                d += (V[i, k] - V[j, k]) ** 2
            bound = size + gradation * np.sqrt(d)
            if bound < out[j]:
                out[j] = bound
                heapq.heappush(heap, (bound, j))
    return out


def _vertex_graph(F: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Vertex -> neighbour CSR from the faces' edges (both directions)."""
    a = np.concatenate([F[:, 0], F[:, 1], F[:, 2], F[:, 1], F[:, 2], F[:, 0]])
    b = np.concatenate([F[:, 1], F[:, 2], F[:, 0], F[:, 0], F[:, 1], F[:, 2]])
    key = np.unique(a * n + b)
    a, b = key // n, key % n
    indptr = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(a, minlength=n), out=indptr[1:])
    return indptr, np.ascontiguousarray(b)


def _vertex_areas(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    area = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)
    return np.bincount(F.ravel(), np.repeat(area / 3.0, 3), minlength=V.shape[0])


def predicted_vertex_count(vertices, faces, sizes) -> float:
    r"""Vertices a remesh with per-vertex target lengths ``sizes`` is expected to have.

    .. math:: N = c \sum_i A_i / \ell_i^2

    with ``A_i`` a third of the area of the faces of vertex ``i`` and ``c`` =
    :data:`VERTEX_DENSITY`.
    """
    V, F = check_mesh(vertices, faces)
    sizes = _check_sizes(sizes, V.shape[0])
    return float(VERTEX_DENSITY * np.sum(_vertex_areas(V, F) / sizes**2))


def _default_lengths(V, F, min_length, max_length) -> tuple[float, float]:
    edges = np.linalg.norm(V[F] - V[np.roll(F, 1, axis=1)], axis=2)
    diagonal = float(np.linalg.norm(V.max(axis=0) - V.min(axis=0)))
    lo = MIN_LENGTH_OF_MEAN_EDGE * float(edges.mean()) if min_length is None else min_length
    hi = MAX_LENGTH_OF_DIAGONAL * diagonal if max_length is None else max_length
    lo = _positive(lo, "min_length")
    hi = _positive(hi, "max_length")
    if lo > hi:
        raise ValueError(
            f"min_length must not exceed max_length; got {lo:g} > {hi:g} (lower min_length or "
            "raise max_length)"
        )
    return lo, hi


def sizing_field(
    vertices,
    faces,
    tolerance: float | None = None,
    *,
    vertices_target: int | None = None,
    min_length: float | None = None,
    max_length: float | None = None,
    gradation: float = DEFAULT_GRADATION,
    feature_angle: float | None = 30.0,
    curvatures=None,
) -> np.ndarray:
    r"""Per-vertex target edge length keeping the chord error below ``tolerance``.

    :math:`\ell = \sqrt{8 \varepsilon / \kappa}` with :math:`\kappa = \max(|k_1|, |k_2|)`,
    clamped and gradation-limited (module docstring, "Sizing field").

    Parameters
    ----------
    vertices : (n, 3) array_like of float
    faces : (m, 3) array_like of int
    tolerance : float, optional
        Chord error :math:`\varepsilon` (length units). Exactly one of ``tolerance`` and
        ``vertices_target``.
    vertices_target : int, optional
        Vertex count to size for: :math:`\varepsilon` is chosen by bisection so that
        :func:`predicted_vertex_count` matches it (as close as the clamps allow).
    min_length, max_length : float, optional
        Clamps of the target length; by default a tenth of the mean edge length of the input
        and a twentieth of its bounding-box diagonal.
    gradation : float, default :data:`DEFAULT_GRADATION`
        Largest change of the target length per unit of distance between neighbours.
    feature_angle : float or None, default 30.0
        Crease vertices (see :func:`crease_edges`) take their size from their neighbours (None:
        no creases but the boundary).
    curvatures : Curvatures, optional
        Result of :func:`meshcurv.compute_curvatures` for this mesh (computed when None).

    Returns
    -------
    (n,) float64
        Target edge length of every vertex.

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
    >>> s = icosphere(3, radius=2.0)
    >>> sizes = sizing_field(s.vertices, s.faces, 1e-3, max_length=1.0)
    >>> bool(np.allclose(sizes, np.sqrt(8 * 1e-3 * 2.0), rtol=0.05))
    True
    """
    V, F = check_mesh(vertices, faces)
    if (tolerance is None) == (vertices_target is None):
        raise ValueError(
            "give exactly one of tolerance (the chord error) and vertices_target (a vertex count)"
        )
    gradation = _non_negative(gradation, "gradation")
    feature_angle = _check_angle(feature_angle)
    lo, hi = _default_lengths(V, F, min_length, max_length)
    if curvatures is None:
        curvatures = compute_curvatures(V, F)
    if curvatures.k1 is None or curvatures.k1.shape[0] != V.shape[0]:
        raise ValueError(
            "curvatures must be the principal curvatures of this mesh "
            "(meshcurv.compute_curvatures(vertices, faces))"
        )
    kappa = np.maximum(np.abs(curvatures.k1), np.abs(curvatures.k2))
    FV, OPP = _corner_table(V, F)
    creases = _undirected(FV, OPP, _crease_halfedges(V, F, FV, OPP, feature_angle))
    unknown = ~usable(curvatures.flags) | ~np.isfinite(kappa)
    unknown[creases.ravel()] = True
    graph = _vertex_graph(F, V.shape[0])

    def field(eps: float) -> np.ndarray:
        with np.errstate(divide="ignore"):
            raw = np.sqrt(8.0 * eps / kappa)
        raw = np.clip(np.where(unknown, hi, raw), lo, hi)
        return limit_gradation(V, graph[0], graph[1], raw, float(gradation))

    if tolerance is not None:
        return field(_positive(tolerance, "tolerance"))
    target = _count(vertices_target, "vertices_target")
    areas = _vertex_areas(V, F)
    lo_eps, hi_eps = math.log(1e-16 * hi), math.log(1e4 * hi)
    for _ in range(48):
        mid = 0.5 * (lo_eps + hi_eps)
        if VERTEX_DENSITY * np.sum(areas / field(math.exp(mid)) ** 2) > target:
            lo_eps = mid
        else:
            hi_eps = mid
    return field(math.exp(hi_eps))


def uniform_length(vertices, faces, vertices_target: int) -> float:
    r"""The one target length that gives ``vertices_target`` vertices: ``sqrt(c A / N)``."""
    V, F = check_mesh(vertices, faces)
    target = _count(vertices_target, "vertices_target")
    return math.sqrt(VERTEX_DENSITY * float(_vertex_areas(V, F).sum()) / target)


# --- checks ------------------------------------------------------------------------------------


def _positive(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not value > 0:
        raise ValueError(f"{name} must be a positive number; got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite; got {value!r}")
    return float(value)


def _non_negative(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not value >= 0:
        raise ValueError(f"{name} must be a number >= 0; got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite; got {value!r}")
    return float(value)


def _count(value, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 4:
        raise ValueError(f"{name} must be an integer >= 4; got {value!r}")
    return int(value)


def _check_angle(value) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not 0 < value < 180:
        raise ValueError(f"feature_angle must be in degrees, between 0 and 180; got {value!r}")
    return float(value)


def _check_sizes(sizes, n: int) -> np.ndarray:
    sizes = np.asarray(sizes, dtype=np.float64)
    if sizes.shape != (n,):
        raise ValueError(f"sizes must have shape ({n},), one length per vertex; got {sizes.shape}")
    if not (np.all(np.isfinite(sizes)) and np.all(sizes > 0)):
        raise ValueError("sizes must be finite and positive (a target edge length per vertex)")
    return sizes


# --- the remesher ------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Remeshed:
    """The result of :func:`remesh`.

    Attributes
    ----------
    vertices : (n, 3) float64
    faces : (m, 3) int64
        The new mesh, wound as the input.
    target_length : (n,) float64
        Target edge length at each new vertex (the sizing field interpolated there).
    vertex_type : (n,) int8
        0 for a free vertex, 1 for a vertex on a crease or boundary line, 2 for a corner.
    """

    vertices: np.ndarray
    faces: np.ndarray
    target_length: np.ndarray
    vertex_type: np.ndarray

    @property
    def n_vertices(self) -> int:
        """Number of vertices."""
        return int(self.vertices.shape[0])


class _Surface:
    """The input: positions, faces, sizing, vertex -> face table, creases and their tables."""

    def __init__(self, V, F, S, FV, OPP, feat):
        self.V, self.F, self.S = V, F, S
        indptr, indices, _ = vertex_face_csr(F, V.shape[0])
        self.vf = (indptr, indices)
        h = np.flatnonzero(feat & ((OPP < 0) | (np.arange(FV.shape[0]) < OPP)))
        self.E = np.stack([FV[h], FV[h - h % 3 + (h % 3 + 1) % 3]], axis=1).astype(np.int64)
        self.EF = (h // 3).astype(np.int64)
        if self.E.shape[0] == 0:  # no crease: a dummy edge that no vertex uses
            self.E = np.zeros((1, 2), np.int64)
            self.EF = np.zeros(1, np.int64)
        ends = self.E.ravel()
        order = np.argsort(ends, kind="stable")
        ve_indptr = np.zeros(V.shape[0] + 1, np.int64)
        np.cumsum(np.bincount(ends, minlength=V.shape[0]), out=ve_indptr[1:])
        self.ve = (ve_indptr, (order // 2).astype(np.int64))
        self.first_face = indices[indptr[:-1]]
        self.first_edge = np.where(
            ve_indptr[1:] > ve_indptr[:-1], self.ve[1][np.minimum(ve_indptr[:-1], ends.size - 1)], 0
        )


def _vertex_types(V, surface: _Surface, feature_angle: float) -> np.ndarray:
    """0 free, 1 on a crease line, 2 corner (not two crease edges, or a sharp turn)."""
    n = V.shape[0]
    E = surface.E if surface.E.shape[0] and np.any(surface.E[0] != surface.E[0, ::-1]) else None
    if E is None:
        return np.zeros(n, np.int8)
    count = np.bincount(E.ravel(), minlength=n)
    vtype = np.where(count == 0, 0, np.where(count == 2, 1, 2)).astype(np.int8)
    indptr, edges = surface.ve
    line = np.flatnonzero(count == 2)
    e1, e2 = edges[indptr[line]], edges[indptr[line] + 1]
    o1 = np.where(E[e1, 0] == line, E[e1, 1], E[e1, 0])
    o2 = np.where(E[e2, 0] == line, E[e2, 1], E[e2, 0])
    d1, d2 = V[line] - V[o1], V[o2] - V[line]
    cos = np.einsum("ij,ij->i", d1, d2) / np.maximum(
        np.linalg.norm(d1, axis=1) * np.linalg.norm(d2, axis=1), 1e-300
    )
    turn = 30.0 if feature_angle is None else feature_angle
    vtype[line[cos < math.cos(math.radians(turn))]] = 2
    return vtype


class _Mesh:
    """The corner table being remeshed, with room to grow (see ``remesh_ops``)."""

    NAMES = ("P", "T", "VHE", "VTYPE", "HFACE", "HEDGE")
    FACE_NAMES = ("FV", "OPP", "FEAT")

    def __init__(self, V, S, FV, OPP, feat, vtype, surface: _Surface):
        n = V.shape[0]
        self.P, self.T = V.copy(), S.copy()
        self.FV, self.OPP, self.FEAT = FV.copy(), OPP.copy(), feat.copy()
        self.VTYPE, self.HFACE, self.HEDGE = vtype.copy(), surface.first_face.copy(), None
        self.HEDGE = surface.first_edge.astype(np.int64)
        self.VHE = np.full(n, -1, np.int64)
        order = np.argsort(FV, kind="stable")
        self.VHE[FV[order]] = order  # any half-edge leaving each vertex, then the boundary one
        for v in range(n):
            ops.settle_vhe(self.FV, self.OPP, self.VHE, v, self.VHE[v])
        self.counts = np.array([n, FV.shape[0] // 3], np.int64)

    def grow(self) -> None:
        """Double the room for vertices and faces."""
        for name in self.NAMES:
            a = getattr(self, name)
            bigger = np.zeros((2 * a.shape[0] + 16,) + a.shape[1:], a.dtype)
            bigger[: a.shape[0]] = a
            setattr(self, name, bigger)
        for name in self.FACE_NAMES:
            a = getattr(self, name)
            bigger = np.zeros(2 * a.shape[0] + 48, a.dtype)
            bigger[: a.shape[0]] = a
            setattr(self, name, bigger)

    def compact(self) -> None:
        """Drop the removed faces and vertices, renumbering the rest (exactly sized arrays)."""
        nv, nf = (int(c) for c in self.counts)
        face_alive = self.FV[0 : 3 * nf : 3] >= 0
        vertex_alive = self.VTYPE[:nv] >= 0
        new_face = np.cumsum(face_alive) - 1
        new_vertex = np.cumsum(vertex_alive) - 1
        keep_h = np.repeat(face_alive, 3)

        def renumber(h):
            return np.where(h >= 0, 3 * new_face[h // 3] + h % 3, -1)

        self.FV = new_vertex[self.FV[: 3 * nf][keep_h]]
        self.OPP = renumber(self.OPP[: 3 * nf][keep_h])
        self.FEAT = self.FEAT[: 3 * nf][keep_h]
        for name in self.NAMES:
            setattr(self, name, getattr(self, name)[:nv][vertex_alive])
        self.VHE = renumber(self.VHE)
        self.counts = np.array([vertex_alive.sum(), face_alive.sum()], np.int64)


def _round(mesh: _Mesh, surface: _Surface, stamp: np.ndarray) -> None:
    """One round: split, collapse, flip, smooth, project (module docstring, "Remeshing")."""
    while True:
        _, full = ops.split_long_edges(
            mesh.P, mesh.T, mesh.FV, mesh.OPP, mesh.FEAT, mesh.VHE, mesh.VTYPE, mesh.HFACE,
            mesh.HEDGE, mesh.counts,
        )  # fmt: skip
        if not full:
            break
        mesh.grow()
    mesh.compact()
    if stamp.shape[0] < mesh.counts[0] + 1:
        stamp = np.zeros(2 * mesh.counts[0] + 1, np.int64)
    ops.collapse_short_edges(
        mesh.P, mesh.T, mesh.FV, mesh.OPP, mesh.FEAT, mesh.VHE, mesh.VTYPE, mesh.counts[1], stamp
    )
    mesh.compact()
    ops.flip_to_valence(mesh.P, mesh.FV, mesh.OPP, mesh.FEAT, mesh.VHE, *mesh.counts)
    ops.flip_obtuse(mesh.P, mesh.FV, mesh.OPP, mesh.FEAT, mesh.VHE, mesh.counts[1])
    Q = np.empty_like(mesh.P)
    tangential_smoothing(
        mesh.P, Q, mesh.FV, mesh.OPP, mesh.FEAT, mesh.VHE, mesh.VTYPE, mesh.counts[0]
    )
    before = mesh.P.copy()
    project_to_input(
        Q, mesh.P, mesh.T, mesh.VTYPE, mesh.HFACE, mesh.HEDGE, mesh.counts[0], surface.V,
        surface.F, surface.S, surface.vf, surface.E, surface.EF, surface.ve, surface.corner,
    )  # fmt: skip
    keep_unfolded(before, mesh.P, mesh.FV, mesh.OPP, mesh.VHE, mesh.VTYPE, mesh.counts[0], Q)
    mesh.P = Q
    return stamp


def remesh(
    vertices,
    faces,
    *,
    tolerance: float | None = None,
    vertices_target: int | None = None,
    uniform: bool = False,
    target_length: float | None = None,
    sizes=None,
    feature_angle: float | None = 30.0,
    iterations: int = 10,
    gradation: float = DEFAULT_GRADATION,
    min_length: float | None = None,
    max_length: float | None = None,
) -> Remeshed:
    r"""Remesh an oriented manifold into isotropic triangles of curvature-adapted size.

    Parameters
    ----------
    vertices : (n, 3) array_like of float
    faces : (m, 3) array_like of int
        An oriented manifold triangle mesh (every edge with one or two faces, wound alike).
    tolerance : float, optional
        Chord error the sizing field keeps below (:func:`sizing_field`).
    vertices_target : int, optional
        Vertex count to aim at instead (default, with neither given: the input's count).
    uniform : bool, default False
        One target length everywhere: ``target_length``, else the one of ``vertices_target``
        (:func:`uniform_length`), else :math:`\sqrt{8 \varepsilon / \max \kappa}` for a
        ``tolerance``, else the input's mean edge length.
    target_length : float, optional
        The length of a uniform remesh (implies ``uniform``).
    sizes : (n,) array_like of float, optional
        A target length per input vertex, used as given (overrides the other size options).
    feature_angle : float or None, default 30.0
        Dihedral angle (degrees) above which an input edge is a crease and kept; None for no
        creases but the boundary (for scans, whose noise makes sharp dihedral angles here and
        there).
    iterations : int, default 10
        Rounds of split, collapse, flip, smooth, project.
    gradation, min_length, max_length : float, optional
        Passed to :func:`sizing_field`.

    Returns
    -------
    Remeshed

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
    >>> s = icosphere(2)
    >>> r = remesh(s.vertices, s.faces, target_length=0.4, iterations=3)
    >>> r.n_vertices - r.faces.shape[0] // 2  # Euler characteristic of a sphere
    2
    """
    V, F = check_mesh(vertices, faces)
    feature_angle = _check_angle(feature_angle)
    if isinstance(iterations, bool) or not isinstance(iterations, numbers.Integral):
        raise ValueError(f"iterations must be a non-negative integer; got {iterations!r}")
    if iterations < 0:
        raise ValueError(f"iterations must be a non-negative integer; got {iterations!r}")
    used = np.zeros(V.shape[0], bool)
    used[F.ravel()] = True
    if not used.all():
        raise ValueError(
            f"vertices must all belong to a face; {int((~used).sum())} do not (drop them first)"
        )
    S = _sizes(V, F, tolerance, vertices_target, uniform, target_length, sizes, feature_angle,
               gradation, min_length, max_length)  # fmt: skip
    FV, OPP = _corner_table(V, F)
    feat = _crease_halfedges(V, F, FV, OPP, feature_angle)
    surface = _Surface(V, F, S, FV, OPP, feat)
    vtype = _vertex_types(V, surface, feature_angle)
    surface.corner = vtype == 2
    mesh = _Mesh(V, S, FV, OPP, feat, vtype, surface)
    stamp = np.zeros(2 * V.shape[0] + 1, np.int64)
    for _ in range(int(iterations)):
        stamp = _round(mesh, surface, stamp)
    mesh.compact()
    return Remeshed(
        vertices=np.ascontiguousarray(mesh.P),
        faces=mesh.FV.reshape(-1, 3).copy(),
        target_length=mesh.T.copy(),
        vertex_type=mesh.VTYPE.astype(np.int8),
    )


def _sizes(V, F, tolerance, vertices_target, uniform, target_length, sizes, feature_angle,
           gradation, min_length, max_length) -> np.ndarray:  # fmt: skip
    """The input's per-vertex target lengths for the options of :func:`remesh`."""
    n = V.shape[0]
    if sizes is not None:
        return _check_sizes(sizes, n)
    if tolerance is not None and vertices_target is not None:
        raise ValueError("give at most one of tolerance and vertices_target")
    if target_length is not None:
        return np.full(n, _positive(target_length, "target_length"))
    if uniform:
        if vertices_target is not None:
            return np.full(n, uniform_length(V, F, vertices_target))
        if tolerance is None:
            edges = np.linalg.norm(V[F] - V[np.roll(F, 1, axis=1)], axis=2)
            return np.full(n, float(edges.mean()))
        lo, hi = _default_lengths(V, F, min_length, max_length)
        c = compute_curvatures(V, F)
        kappa = np.maximum(np.abs(c.k1), np.abs(c.k2))[usable(c.flags)]
        top = float(kappa.max()) if kappa.size else 0.0
        eps = _positive(tolerance, "tolerance")
        length = math.sqrt(8.0 * eps / top) if top > 0 else hi
        return np.full(n, min(max(length, lo), hi))
    if tolerance is None and vertices_target is None:
        vertices_target = n
    return sizing_field(
        V, F, tolerance, vertices_target=vertices_target, min_length=min_length,
        max_length=max_length, gradation=gradation, feature_angle=feature_angle,
    )  # fmt: skip
