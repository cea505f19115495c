r"""Consistent, outward face orientation: :func:`.orient_faces`.

Two faces that share an edge are *consistently oriented* when they traverse the edge in opposite
directions (``a -> b`` in one, ``b -> a`` in the other); then their normals point to the same side
of the surface. :func:`.orient_faces` makes this true everywhere it can:

1. Faces are grouped into *components* by a breadth-first search that crosses only manifold edges
   (exactly two faces). Non-manifold edges (three or more faces) are never crossed, so the sheets
   that meet there, and the two sides of a bow-tie vertex, are oriented independently.
2. In each component the first face keeps its winding and every face reached through an edge is
   flipped when it traverses that edge in the same direction as the face it was reached from. If a
   face is reached twice with contradicting demands, the component is not orientable (a Möbius
   strip, a Klein bottle); its faces are still returned with the winding of the search, consistent
   except along a seam.
3. Each orientable *closed* component (every edge of its faces has exactly two faces) is then
   turned outward: its signed volume

   .. math::

       \mathcal{V} = \frac16 \sum_f (p_0 - r) \cdot \left((p_1 - r) \times (p_2 - r)\right)

   (``r`` the mean corner position of the component, which makes the sum exact to rounding however
   far the mesh is from the origin) must be positive. Where that does not decide (open or
   non-orientable components, or a volume that is zero to rounding, such as a flat double-sided
   sheet) the orientation that flips fewer faces is kept, so a mostly right mesh stays as it was.

Faces with a repeated vertex index are left as they are; a duplicate face is given the orientation
of the face it duplicates. The C++ reference searched from face 0 only and then flipped the whole
mesh by the volume sign, so every component but the first kept its errors.

References
----------
The signed volume of a closed triangle mesh as a sum of tetrahedra: C. Zhang, T. Chen, "Efficient
feature extraction for 2D/3D objects in mesh representation", ICIP 2001.
doi:10.1109/ICIP.2001.958278
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .._jit import kernel
from .._validate import check_mesh
from ..config import VOLUME_RTOL
from .adjacency import MeshAdjacency, adjacency_from_checked_faces


class MeshOrientationWarning(RuntimeWarning):
    """The faces of the mesh are not consistently oriented; see :func:`meshcurv.orient_faces`."""


@kernel
def orient_components_kernel(F, face_edges, edge_faces, edge_face_count, ignored):
    """Breadth-first search over faces through manifold edges, choosing a flip per face.

    Parameters
    ----------
    F : (m, 3) int64
    face_edges : (m, 3) int64
        Edge opposite each corner (-1 rows for ignored faces).
    edge_faces : (E, 2) int64
        The two faces of each manifold edge.
    edge_face_count : (E,) int32
    ignored : (m,) bool
        Faces not to visit.

    Returns
    -------
    component : (m,) int64
        Component of each face, numbered in order of the first face; -1 for ignored faces.
    flip : (m,) bool
        Whether the face must be reversed to agree with the first face of its component.
    conflict : (m,) bool
        ``conflict[c]`` (for ``c`` below the number of components): component ``c`` is not
        orientable.
    n_components : int
    """
    m = F.shape[0]
    component = np.full(m, -1, np.int64)
    flip = np.zeros(m, np.bool_)
    conflict = np.zeros(m, np.bool_)
    queue = np.empty(m, np.int64)
    n_components = 0
    for seed in range(m):
        if ignored[seed] or component[seed] >= 0:
            continue
        component[seed] = n_components
        head = 0
        tail = 1
        queue[0] = seed
        while head < tail:
            f = queue[head]
            head += 1
            for c in range(3):
                e = face_edges[f, c]
                if e < 0 or edge_face_count[e] != 2:
                    continue
                g = edge_faces[e, 1] if edge_faces[e, 0] == f else edge_faces[e, 0]
                a = F[f, (c + 1) % 3]  # f traverses a -> b as given
                d = 0
                while face_edges[g, d] != e:
                    d += 1
                same_direction = F[g, (d + 1) % 3] == a
                # after flipping f (or not), g must traverse the edge the other way
                need = same_direction != flip[f]
                if component[g] < 0:
                    component[g] = n_components
                    flip[g] = need
                    queue[tail] = g
                    tail += 1
                elif flip[g] != need:
                    conflict[n_components] = True
        n_components += 1
    return component, flip, conflict, n_components


@dataclass(frozen=True, eq=False)
class Orientation:
    """The result of :func:`.orient_faces`.

    Attributes
    ----------
    faces : (m, 3) int64
        The faces, each either as given or reversed (``[a, b, c] -> [a, c, b]``).
    flipped : (m,) bool
        Which faces were reversed.
    component : (m,) int64
        Component of each face (connected through manifold edges); -1 for faces with a repeated
        vertex index, which are left unchanged.
    component_orientable : (k,) bool
        Whether each component has a consistent orientation.
    component_closed : (k,) bool
        Every edge of the component's faces has exactly two faces.
    component_volume : (k,) float64
        Signed volume of each closed orientable component after orientation (positive means
        outward); NaN for the others.
    """

    faces: np.ndarray
    flipped: np.ndarray
    component: np.ndarray
    component_orientable: np.ndarray
    component_closed: np.ndarray
    component_volume: np.ndarray

    @property
    def orientable(self) -> bool:
        """True when every component could be oriented consistently."""
        return bool(self.component_orientable.all())

    @property
    def n_components(self) -> int:
        """Number of patches: faces connected through manifold edges (``MeshReport.n_patches``).

        Not :attr:`.MeshReport.n_components`, which joins faces through shared vertices: a
        non-manifold edge or a bow-tie vertex splits one such component into several patches.
        """
        return int(self.component_orientable.shape[0])

    @property
    def n_flipped(self) -> int:
        """Number of faces that were reversed."""
        return int(np.count_nonzero(self.flipped))


@kernel
def tetrahedron_volume(V, i, j, q, rx, ry, rz):
    r"""Signed volume of the tetrahedron of face ``(i, j, q)`` and the point ``r``.

    .. math:: \frac{1}{6} (p_i - r) \cdot ((p_j - r) \times (p_q - r))
    """
    ax, ay, az = V[i, 0] - rx, V[i, 1] - ry, V[i, 2] - rz
    bx, by, bz = V[j, 0] - rx, V[j, 1] - ry, V[j, 2] - rz
    cx, cy, cz = V[q, 0] - rx, V[q, 1] - ry, V[q, 2] - rz
    return (ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx)) / 6


@kernel
def signed_volume_kernel(V, F, label, k):
    """Signed volume of each labelled group of faces about the group's mean corner.

    Parameters
    ----------
    V : (n, 3) float64
    F : (m, 3) int64
    label : (m,) int64
        Group of each face, in ``[0, k)``.
    k : int

    Returns
    -------
    volume : (k,) float64
        ``sum_f (p0 - r) . ((p1 - r) x (p2 - r)) / 6`` with ``r`` the group's mean corner.
    magnitude : (k,) float64
        The same sum of absolute values (the scale for "volume is zero").
    """
    m = F.shape[0]
    ref = np.zeros((k, 3))
    corners = np.zeros(k)
    for f in range(m):
        g = label[f]
        for c in range(3):
            for d in range(3):
                ref[g, d] += V[F[f, c], d]
        corners[g] += 3.0
    for g in range(k):
        for d in range(3):
            ref[g, d] /= max(corners[g], 1.0)
    volume = np.zeros(k)
    magnitude = np.zeros(k)
    for f in range(m):
        g = label[f]
        part = tetrahedron_volume(V, F[f, 0], F[f, 1], F[f, 2], ref[g, 0], ref[g, 1], ref[g, 2])
        volume[g] += part
        magnitude[g] += abs(part)
    return volume, magnitude


def orient_faces(vertices, faces) -> Orientation:
    """Orient the faces consistently in every component, and outward where a component is closed.

    Parameters
    ----------
    vertices : (n, 3) array_like of float
        Vertex positions (used for the outward test; validated, not modified).
    faces : (m, 3) array_like of int
        Triangles (validated, not modified).

    Returns
    -------
    Orientation
        ``.faces`` to use instead of ``faces``, ``.flipped`` the reversed faces, ``.orientable``
        False when some component (a Möbius strip) has no consistent orientation.

    Notes
    -----
    See the module docstring :mod:`meshcurv.mesh.orientation` for the rules.

    Examples
    --------
    >>> import numpy as np
    >>> V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    >>> F = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]   # outward tetrahedron ...
    >>> F[3] = [1, 3, 2]                                   # ... with one face wound the wrong way
    >>> o = orient_faces(V, F)
    >>> o.flipped.tolist(), o.orientable, o.faces[3].tolist(), o.component_volume.round(4)
    ([False, False, False, True], True, [1, 2, 3], array([0.1667]))
    """
    V, F = check_mesh(vertices, faces)
    adj = adjacency_from_checked_faces(F, V.shape[0])
    return orient_adjacency(V, adj)


def orient_adjacency(V: np.ndarray, adj: MeshAdjacency) -> Orientation:
    """:func:`.orient_faces` for validated positions and a built adjacency."""
    F = adj.faces
    ignored = adj.face_ignored
    component, flip, conflict, k = orient_components_kernel(
        F, adj.face_edges, adj.edge_faces, adj.edge_face_count, ignored
    )
    orientable = ~conflict[:k]
    kept = np.flatnonzero(~ignored)
    label = component[kept]
    open_face = (adj.edge_face_count[adj.face_edges[kept]] != 2).any(axis=1)
    closed = np.bincount(label, weights=open_face, minlength=k) == 0

    oriented = F[kept].copy()
    swap = flip[kept]
    oriented[swap, 1], oriented[swap, 2] = F[kept][swap, 2], F[kept][swap, 1]
    volume, magnitude = signed_volume_kernel(V, oriented, label, k)
    decided = closed & orientable & (np.abs(volume) > VOLUME_RTOL * magnitude)
    n_faces = np.bincount(label, minlength=k)
    n_flips = np.bincount(label, weights=swap, minlength=k)
    invert = np.where(decided, volume < 0.0, n_flips > 0.5 * n_faces)
    flip[kept] = swap ^ invert[label]
    volume = np.where(closed & orientable, np.where(invert, -volume, volume), np.nan)

    duplicates = np.flatnonzero(adj.duplicate_of >= 0)
    if duplicates.size:
        original = adj.duplicate_of[duplicates]
        same_winding = np.zeros(duplicates.size, dtype=bool)
        for shift in range(3):  # a duplicate with the same winding is a rotation of its original
            same_winding |= (np.roll(F[duplicates], shift, axis=1) == F[original]).all(axis=1)
        flip[duplicates] = np.where(same_winding, flip[original], ~flip[original])
        component[duplicates] = component[original]

    out = F.copy()
    out[flip, 1], out[flip, 2] = F[flip, 2], F[flip, 1]
    return Orientation(
        faces=out,
        flipped=flip,
        component=component,
        component_orientable=orientable,
        component_closed=closed,
        component_volume=volume,
    )


@kernel
def _root(parent, v):
    while parent[v] != v:
        parent[v] = parent[parent[v]]  # path halving
        v = parent[v]
    return v


@kernel
def vertex_components_kernel(F, ignored, n):
    """Connected components of the vertices through the faces (union-find), numbered 0, 1, ...

    Parameters
    ----------
    F : (m, 3) int64
    ignored : (m,) bool
        Faces to leave out.
    n : int
        Number of vertices.

    Returns
    -------
    label : (n,) int64
        Component of each vertex, numbered in order of the smallest vertex index; -1 for
        vertices in no face that is kept (isolated).
    k : int
    """
    parent = np.arange(n)
    used = np.zeros(n, np.bool_)
    for f in range(F.shape[0]):
        if ignored[f]:
            continue
        a = _root(parent, F[f, 0])
        for c in range(3):
            used[F[f, c]] = True
            b = _root(parent, F[f, c])
            if a != b:
                if a < b:
                    parent[b] = a
                else:
                    parent[a] = b
                    a = b
    label = np.full(n, -1, np.int64)
    k = 0
    for v in range(n):
        if not used[v]:
            continue
        r = _root(parent, v)
        if label[r] < 0:
            label[r] = k
            k += 1
        label[v] = label[r]
    return label, k


@kernel
def component_volume_kernel(V, F, ignored, label, k):
    """Signed volume of each component's faces, about the component's first vertex.

    Like :func:`signed_volume_kernel` (any point of the component is an equally exact
    reference); one pass over the faces. Returns ``(volume, magnitude)``, each ``(k,)``.
    """
    ref = np.full(k, -1, np.int64)
    for v in range(label.shape[0]):
        if label[v] >= 0 and ref[label[v]] < 0:
            ref[label[v]] = v
    volume = np.zeros(k)
    magnitude = np.zeros(k)
    for f in range(F.shape[0]):
        if ignored[f]:
            continue
        i, j, q = F[f, 0], F[f, 1], F[f, 2]
        g = label[i]
        r = ref[g]
        part = tetrahedron_volume(V, i, j, q, V[r, 0], V[r, 1], V[r, 2])
        volume[g] += part
        magnitude[g] += abs(part)
    return volume, magnitude


def component_boxes(V: np.ndarray, label: np.ndarray, k: int):
    """Per-component bounding boxes ``(lo, hi)``, each ``(k, 3)`` (vertices labelled -1 skipped)."""
    lo = np.full((k, 3), np.inf)
    hi = np.full((k, 3), -np.inf)
    used = label >= 0
    np.minimum.at(lo, label[used], V[used])
    np.maximum.at(hi, label[used], V[used])
    return lo, hi


def enclosed_components(lo, hi, candidates: np.ndarray, outward: np.ndarray) -> np.ndarray:
    """Which ``candidates`` (bool, per component) lie inside the box of an ``outward`` component."""
    out = np.zeros(candidates.shape[0], dtype=bool)
    for c in np.flatnonzero(candidates):
        inside = (lo[outward] <= lo[c]).all(axis=1) & (hi[outward] >= hi[c]).all(axis=1)
        out[c] = bool(inside.any())
    return out


def inside_out_counts(V: np.ndarray, adj: MeshAdjacency) -> tuple[int, int, int]:
    """Closed components whose faces, as given, are inside out (negative signed volume).

    A component is a set of vertices connected through edges (:attr:`.MeshReport.n_components`).
    Its sign is meaningful when it is closed (every edge has two faces), manifold (no bow-tie)
    and consistently oriented: then a positive signed volume means the normals point outward.
    A negative component inside the bounding box of a positive one may be the wall of a cavity,
    whose normals rightly point into the cavity; it is counted apart.

    Returns
    -------
    inside_out : int
        Negative components not enclosed by a positive one.
    enclosed : int
        Negative components inside the bounding box of a positive one (a cavity, or inside out).
    judged : int
        Components whose sign is meaningful (closed, manifold, consistently oriented).
    """
    ignored = adj.face_ignored
    label, k = vertex_components_kernel(adj.faces, ignored, adj.n_vertices)
    if k == 0:
        return 0, 0, 0
    bad_vertex = adj.is_boundary | adj.on_nonmanifold_edge | adj.is_bowtie
    if adj.n_inconsistent_edges:
        bad_vertex = bad_vertex | adj.on_inconsistent_edge
    used = label >= 0
    judged = np.bincount(label[used], weights=bad_vertex[used], minlength=k) == 0
    if not judged.any():
        return 0, 0, 0
    volume, magnitude = component_volume_kernel(V, adj.faces, ignored, label, k)
    negative = judged & (volume < -VOLUME_RTOL * magnitude)
    if not negative.any():
        return 0, 0, int(judged.sum())
    outward = judged & (volume > VOLUME_RTOL * magnitude)
    lo, hi = component_boxes(V, label, k)
    enclosed = enclosed_components(lo, hi, negative, outward)
    return int((negative & ~enclosed).sum()), int(enclosed.sum()), int(judged.sum())


def warn_about_orientation(V: np.ndarray, adj: MeshAdjacency, stacklevel: int = 3) -> None:
    """:func:`warn_if_inconsistent`, then one warning when some closed component is inside out."""
    warn_if_inconsistent(adj, stacklevel + 1)
    bad, _, judged = inside_out_counts(V, adj)
    if bad:
        if bad == judged and not adj.is_boundary.any() and not adj.on_nonmanifold_edge.any():
            what = "the mesh is"
        else:
            plural = "s" if judged > 1 else ""
            what = f"{bad} of {judged} closed component{plural} {'is' if bad == 1 else 'are'}"
        warnings.warn(
            f"{what} inside out: the signed volume is negative, so the normals point inward "
            "and H, k1, k2 have the wrong sign (K is unaffected); fix the faces with "
            "meshcurv.orient_faces(V, F).faces",
            MeshOrientationWarning,
            stacklevel=stacklevel,
        )


def warn_if_inconsistent(adj: MeshAdjacency, stacklevel: int = 3) -> None:
    """Emit one :class:`MeshOrientationWarning` when some interior edge is wound inconsistently."""
    count = adj.n_inconsistent_edges
    if count:
        warnings.warn(
            f"faces are not consistently oriented: {count} interior "
            f"edge{'s are' if count > 1 else ' is'} traversed in the same direction by both "
            "faces on it (vertices flagged INCONSISTENT_ORIENTATION; signs of normals, H, k1, k2 "
            "are unreliable there); fix the faces with meshcurv.orient_faces(V, F).faces",
            MeshOrientationWarning,
            stacklevel=stacklevel,
        )
