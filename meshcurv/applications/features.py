r"""Feature lines: ridges and valleys as polylines (Ohtake, Belyaev, Seidel 2004).

A *ridge* is where the larger principal curvature ``k1`` has a maximum along its own curvature
direction ``t1``, on the part of the surface where it dominates (``k1 > |k2|``); a *valley* is
where ``k2`` has a minimum along ``t2``, where ``k2 < -|k1|``. With the extremality coefficient

.. math:: e = \nabla k \cdot t

a ridge crosses a mesh edge ``(i, j)`` where ``e`` changes sign and decreases along ``t``. The
steps, each a short loop:

1. ``grad k`` per face (``1/(2A) sum_i k_i N x e_i``), averaged to the vertices with the face
   areas and projected onto the tangent plane (:func:`vertex_gradient`); ``e = grad k . t``.
2. On every edge, turn ``t_j`` to agree with ``t_i`` (a direction is only defined up to sign;
   ``e_j`` turns with it). The edge holds a zero crossing if ``e_i e_j < 0`` and the extremum is
   a maximum: ``e_i ((p_j - p_i) . (t_i + t_j)) > 0`` (``e > 0`` behind, ``e < 0`` ahead); for a
   minimum, ``< 0``. The point is ``p_i + e_i / (e_i - e_j) (p_j - p_i)``.
3. In every face with two crossed edges, join the two points by a segment; with three, join each
   to their mean.

Each segment has a *strength*, the mean of ``|k|`` at its two points (interpolated like the
points), and ``threshold`` keeps the segments with strength ``>= threshold`` -- Ohtake et al.
threshold the integral of ``|k|`` along a whole line; the per-segment value is the local part
of it (:meth:`FeatureLines.polylines` gives the lines and their integrals).

:func:`write_vtp` writes the lines as VTK XML PolyData (``.vtp``, ASCII, with the strength as
cell data) for ParaView; :func:`draw_feature_lines` draws them onto a matplotlib axes with the
orthographic projection of :mod:`meshcurv.render`.

References
----------
Y. Ohtake, A. Belyaev, H.-P. Seidel, "Ridge-valley lines on meshes via implicit surface
fitting", ACM Transactions on Graphics 23(3) (SIGGRAPH), 2004. doi:10.1145/1015706.1015768

S. Yoshizawa, A. Belyaev, H.-P. Seidel, "Fast and robust detection of crest lines on meshes",
ACM Symposium on Solid and Physical Modeling, 2005. doi:10.1145/1060244.1060270
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._jit import kernel
from .._validate import check_mesh
from ..api import face_geometry, vertex_normals
from ..io import atomic_path
from ..mesh.adjacency import build_adjacency

__all__ = [
    "DEFAULT_ESTIMATOR",
    "FeatureLines",
    "draw_feature_lines",
    "extremal_lines",
    "ridges",
    "valleys",
    "vertex_gradient",
    "write_vtp",
]


@kernel
def vertex_gradient_kernel(V, F, face_normals, face_areas, values, normals):
    r"""Area-weighted mean of the face gradients of ``values``, projected on the tangent plane.

    .. math:: \nabla k_f = \frac{1}{2 A_f} \sum_i k_i\,(N_f \times e_i), \qquad
              \nabla k_v = P_v \frac{\sum_{f \ni v} A_f \nabla k_f}{\sum_{f \ni v} A_f}
    """
    n = V.shape[0]
    grad = np.zeros((n, 3))
    weight = np.zeros(n)
    for f in range(F.shape[0]):
        area = face_areas[f]
        if not area > 0.0:
            continue
        nx, ny, nz = face_normals[f, 0], face_normals[f, 1], face_normals[f, 2]
        gx = gy = gz = 0.0
        ok = True
        for c in range(3):
            i = F[f, c]
            j = F[f, (c + 1) % 3]
            k = F[f, (c + 2) % 3]
            if not math.isfinite(values[i]):
                ok = False
            ex, ey, ez = V[k, 0] - V[j, 0], V[k, 1] - V[j, 1], V[k, 2] - V[j, 2]
            gx += values[i] * (ny * ez - nz * ey)
            gy += values[i] * (nz * ex - nx * ez)
            gz += values[i] * (nx * ey - ny * ex)
        if not ok:
            continue
        for c in range(3):  # A_f * grad_f = (1/2) sum ...
            i = F[f, c]
            grad[i, 0] += 0.5 * gx
            grad[i, 1] += 0.5 * gy
            grad[i, 2] += 0.5 * gz
            weight[i] += area
    for v in range(n):
        if not weight[v] > 0.0:
            grad[v, :] = np.nan
            continue
        gx, gy, gz = grad[v, 0] / weight[v], grad[v, 1] / weight[v], grad[v, 2] / weight[v]
        d = gx * normals[v, 0] + gy * normals[v, 1] + gz * normals[v, 2]
        grad[v, 0] = gx - d * normals[v, 0]
        grad[v, 1] = gy - d * normals[v, 1]
        grad[v, 2] = gz - d * normals[v, 2]
    return grad


def vertex_gradient(vertices, faces, values) -> np.ndarray:
    """Tangential gradient ``(n, 3)`` of a per-vertex field (see :func:`vertex_gradient_kernel`).

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
    >>> s = icosphere(3)
    >>> g = vertex_gradient(s.vertices, s.faces, s.vertices[:, 2])  # grad z = e_z - n_z n
    >>> bool(np.abs(g[0] - ([0, 0, 1] - s.vertices[0, 2] * s.vertices[0])).max() < 0.01)
    True
    """
    V, F = check_mesh(vertices, faces)
    values = np.asarray(values, dtype=np.float64)
    if values.shape != (V.shape[0],):
        raise ValueError(f"values must have shape ({V.shape[0]},); got {values.shape}")
    g = face_geometry(V, F)
    normals = vertex_normals(V, F)
    return vertex_gradient_kernel(V, F, g.normals, g.areas, values, normals)


@kernel
def edge_crossings_kernel(V, edges, values, e, directions, allowed, sign):
    """Zero crossing of ``e`` on every edge where ``sign * k`` has a maximum along ``t``.

    Returns ``(crossed (E,) bool, points (E, 3), strength (E,))``; ``strength`` is ``|k|``
    interpolated at the point.
    """
    n_edges = edges.shape[0]
    crossed = np.zeros(n_edges, np.bool_)
    points = np.zeros((n_edges, 3))
    strength = np.zeros(n_edges)
    for q in range(n_edges):
        i, j = edges[q, 0], edges[q, 1]
        if not (allowed[i] and allowed[j]):
            continue
        ti0, ti1, ti2 = directions[i, 0], directions[i, 1], directions[i, 2]
        tj0, tj1, tj2 = directions[j, 0], directions[j, 1], directions[j, 2]
        ei, ej = e[i], e[j]
        if ti0 * tj0 + ti1 * tj1 + ti2 * tj2 < 0.0:  # t_j -> -t_j, and e_j with it
            tj0, tj1, tj2, ej = -tj0, -tj1, -tj2, -ej
        if not (ei * ej < 0.0):  # also False for NaN
            continue
        dx, dy, dz = V[j, 0] - V[i, 0], V[j, 1] - V[i, 1], V[j, 2] - V[i, 2]
        ahead = dx * (ti0 + tj0) + dy * (ti1 + tj1) + dz * (ti2 + tj2)
        if not (sign * ei * ahead > 0.0):
            continue
        lam = ei / (ei - ej)
        crossed[q] = True
        points[q, 0] = V[i, 0] + lam * dx
        points[q, 1] = V[i, 1] + lam * dy
        points[q, 2] = V[i, 2] + lam * dz
        strength[q] = abs((1.0 - lam) * values[i] + lam * values[j])
    return crossed, points, strength


@kernel
def face_segments_kernel(face_edges, crossed, edge_point, face_normals, n_points):
    """Join the crossings inside each face: two -> one segment, three -> three to their mean.

    Returns ``(segments (s, 2), segment_face (s,), centre_faces (c,))``; point ids of the face
    centres are ``n_points + 0, 1, ...`` in the order of ``centre_faces``.
    """
    m = face_edges.shape[0]
    segments = np.empty((3 * m, 2), np.int64)
    segment_face = np.empty(3 * m, np.int64)
    centre_faces = np.empty(m, np.int64)
    s = 0
    n_centres = 0
    for f in range(m):
        ids = np.empty(3, np.int64)
        k = 0
        for c in range(3):
            q = face_edges[f, c]
            if q >= 0 and crossed[q]:
                ids[k] = edge_point[q]
                k += 1
        if k == 2:
            segments[s, 0], segments[s, 1] = ids[0], ids[1]
            segment_face[s] = f
            s += 1
        elif k == 3:
            centre = n_points + n_centres
            centre_faces[n_centres] = f
            n_centres += 1
            for c in range(3):
                segments[s, 0], segments[s, 1] = ids[c], centre
                segment_face[s] = f
                s += 1
    return segments[:s].copy(), segment_face[:s].copy(), centre_faces[:n_centres].copy()


@dataclass(frozen=True, eq=False)
class FeatureLines:
    """Feature lines as points joined by segments.

    Attributes
    ----------
    points : (p, 3) float64
        On mesh edges (and at the centres of faces crossed three times).
    segments : (s, 2) int64
        Point indices; each segment lies in one face.
    strength : (s,) float64
        Mean ``|k|`` at the two ends.
    normals : (s, 3) float64
        Unit normal of the face holding each segment (for hidden-line culling).
    kind : str
        ``"ridge"``, ``"valley"`` or ``"max"``/``"min"`` for :func:`extremal_lines`.
    """

    points: np.ndarray
    segments: np.ndarray
    strength: np.ndarray
    normals: np.ndarray
    kind: str

    @property
    def n_segments(self) -> int:
        """Number of segments."""
        return int(self.segments.shape[0])

    def polylines(self) -> list[tuple[np.ndarray, float]]:
        """Connected lines as ``(point ids in order, integral of strength along the line)``.

        A line is a chain of segments through points used by exactly two segments; it ends at
        a point used once or three times. Closed loops start at their smallest point id.
        """
        seg = self.segments
        if seg.shape[0] == 0:
            return []
        n = self.points.shape[0]
        uses = [[] for _ in range(n)]
        for s, (a, b) in enumerate(seg):
            uses[a].append(s)
            uses[b].append(s)
        length = np.linalg.norm(self.points[seg[:, 1]] - self.points[seg[:, 0]], axis=1)
        seen = np.zeros(seg.shape[0], bool)
        lines = []
        starts = [p for p in range(n) if len(uses[p]) not in (0, 2)]
        starts += [p for p in range(n) if len(uses[p]) == 2]  # then closed loops
        for p0 in starts:
            for s0 in uses[p0]:
                if seen[s0]:
                    continue
                chain, total, p, s = [p0], 0.0, p0, s0
                while True:
                    seen[s] = True
                    total += float(length[s] * self.strength[s])
                    p = int(seg[s, 1] if seg[s, 0] == p else seg[s, 0])
                    chain.append(p)
                    nxt = [t for t in uses[p] if not seen[t]]
                    if len(uses[p]) != 2 or not nxt:
                        break
                    s = nxt[0]
                lines.append((np.array(chain, np.int64), total))
        return lines


def extremal_lines(
    vertices,
    faces,
    values,
    directions,
    *,
    kind: str = "max",
    allowed=None,
    threshold: float = 0.0,
    adjacency=None,
) -> FeatureLines:
    """Lines where ``values`` has a maximum (or minimum) along the direction field ``directions``.

    The engine of :func:`ridges` and :func:`valleys` (see the module docstring), open to other
    pairs: e.g. on a torus, where ``k1`` is constant and there are no ridges, the extrema of the
    mean curvature along ``dir1`` (around the tube) are the outer and inner equators.

    Parameters
    ----------
    vertices : (n, 3) array_like of float
    faces : (m, 3) array_like of int
    values : (n,) array_like of float
    directions : (n, 3) array_like of float
        Unit tangent directions (sign irrelevant).
    kind : {"max", "min"}, default "max"
    allowed : (n,) bool array_like, optional
        Only edges with both ends allowed can hold a crossing (default: all).
    threshold : float, default 0.0
        Keep the segments with strength ``>= threshold``.
    adjacency : MeshAdjacency, optional

    Returns
    -------
    FeatureLines
    """
    V, F = check_mesh(vertices, faces)
    n = V.shape[0]
    values = np.ascontiguousarray(values, dtype=np.float64)
    directions = np.ascontiguousarray(directions, dtype=np.float64)
    if values.shape != (n,):
        raise ValueError(f"values must have shape ({n},); got {values.shape}")
    if directions.shape != (n, 3):
        raise ValueError(f"directions must have shape ({n}, 3); got {directions.shape}")
    if kind not in ("max", "min"):
        raise ValueError(f"kind must be 'max' or 'min'; got {kind!r}")
    if not (isinstance(threshold, (int, float)) and math.isfinite(threshold)):
        raise ValueError(f"threshold must be a finite number; got {threshold!r}")
    allowed = np.ones(n, bool) if allowed is None else np.asarray(allowed, dtype=bool)
    if allowed.shape != (n,):
        raise ValueError(f"allowed must have shape ({n},); got {allowed.shape}")
    adj = build_adjacency(F, n) if adjacency is None else adjacency
    e = np.einsum("ij,ij->i", vertex_gradient(V, F, values), directions)
    sign = 1.0 if kind == "max" else -1.0
    crossed, edge_points, edge_strength = edge_crossings_kernel(
        V, adj.edges, values, e, directions, allowed, sign
    )
    ids = np.flatnonzero(crossed)
    edge_point = np.full(crossed.shape[0], -1, np.int64)
    edge_point[ids] = np.arange(ids.size)
    g = face_geometry(V, F)
    segments, seg_face, centre_faces = face_segments_kernel(
        adj.face_edges, crossed, edge_point, g.normals, ids.size
    )
    point_strength = edge_strength[ids]
    points = edge_points[ids]
    if centre_faces.size:
        corner_points = edge_point[adj.face_edges[centre_faces]]
        points = np.concatenate([points, points[corner_points].mean(axis=1)])
        point_strength = np.concatenate([point_strength, point_strength[corner_points].mean(1)])
    # a line through a vertex crosses several of its edges at (almost) the vertex itself: merge
    # points closer than 1e-9 of the mesh size, and drop the segments that collapse or repeat
    scale = float(np.ptp(V, axis=0).max()) if n else 1.0
    key = np.round(points / (1e-9 * scale if scale > 0 else 1.0))
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    segments = inverse[segments]
    points, point_strength = points[first], point_strength[first]
    pair = np.sort(segments, axis=1)
    _, once = np.unique(pair, axis=0, return_index=True)
    once = np.sort(once[pair[once, 0] != pair[once, 1]])
    segments, seg_face = segments[once], seg_face[once]
    strength = 0.5 * (point_strength[segments[:, 0]] + point_strength[segments[:, 1]])
    keep = strength >= threshold
    segments, strength, seg_face = segments[keep], strength[keep], seg_face[keep]
    used = np.unique(segments)
    renumber = np.full(points.shape[0], -1, np.int64)
    renumber[used] = np.arange(used.size)
    return FeatureLines(
        points=points[used],
        segments=renumber[segments].reshape(-1, 2),
        strength=strength,
        normals=g.normals[seg_face],
        kind=kind,
    )


#: Estimator used when no curvatures are passed: the derivative of a curvature amplifies noise,
#: and the quadric fit (a smooth local surface, like the implicit fit of Ohtake et al.) puts the
#: ridges of an ellipsoid exactly on its principal planes, where the one-ring normal fit wanders
#: by up to two edge lengths.
DEFAULT_ESTIMATOR = "quadric"


def _principal(c, vertices, faces):
    if c is None:
        from ..api import compute_curvatures

        c = compute_curvatures(vertices, faces, estimator=DEFAULT_ESTIMATOR)
    if c.k1 is None:
        raise ValueError(
            "feature lines need principal curvatures: compute_curvatures(principal=True)"
        )
    return c


def ridges(vertices, faces, curvatures=None, *, threshold: float = 0.0) -> FeatureLines:
    """Ridge lines: maxima of ``k1`` along ``dir1`` where ``k1 > |k2|``.

    Parameters
    ----------
    vertices : (n, 3) array_like of float
    faces : (m, 3) array_like of int
    curvatures : meshcurv.Curvatures, optional
        Reused result of :func:`meshcurv.compute_curvatures` (default: computed here with
        ``estimator="quadric"``, :data:`DEFAULT_ESTIMATOR`).
    threshold : float, default 0.0
        Keep segments whose mean ``k1`` is at least this (units 1/length).

    Examples
    --------
    >>> from meshcurv.reference.meshes import ellipsoid
    >>> e = ellipsoid(4, axes=(3.0, 2.0, 1.0))
    >>> lines = ridges(e.vertices, e.faces, threshold=2.5)
    >>> bool(np.abs(lines.points[:, 2]).max() < 1e-9)  # the sharpest ridge: the z = 0 ellipse
    True
    """
    c = _principal(curvatures, vertices, faces)
    allowed = c.k1 > np.abs(c.k2)
    lines = extremal_lines(
        vertices, faces, c.k1, c.dir1, kind="max", allowed=allowed, threshold=threshold
    )
    return FeatureLines(lines.points, lines.segments, lines.strength, lines.normals, "ridge")


def valleys(vertices, faces, curvatures=None, *, threshold: float = 0.0) -> FeatureLines:
    """Valley lines: minima of ``k2`` along ``dir2`` where ``k2 < -|k1|`` (strength ``|k2|``)."""
    c = _principal(curvatures, vertices, faces)
    allowed = c.k2 < -np.abs(c.k1)
    lines = extremal_lines(
        vertices, faces, c.k2, c.dir2, kind="min", allowed=allowed, threshold=threshold
    )
    return FeatureLines(lines.points, lines.segments, lines.strength, lines.normals, "valley")


# --- output ----------------------------------------------------------------------------------


def _ascii(a: np.ndarray, fmt: str) -> str:
    return " ".join(fmt % x for x in np.asarray(a).ravel())


def write_vtp(path: str | os.PathLike, *lines: FeatureLines) -> Path:
    """Write feature lines as VTK XML PolyData lines (``.vtp``, ASCII), atomically.

    Every segment is one two-point line cell with cell data ``strength`` (float64) and ``kind``
    (0 ridge / max, 1 valley / min); several :class:`FeatureLines` go into one file.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> seg, one = np.array([[0, 1]]), np.ones(1)
    >>> fl = FeatureLines(np.zeros((2, 3)), seg, one, np.zeros((1, 3)), "ridge")
    >>> p = write_vtp(pathlib.Path(tempfile.mkdtemp()) / "lines.vtp", fl)
    >>> "<PolyData>" in p.read_text()
    True
    """
    path = Path(path)
    if path.suffix.lower() != ".vtp":
        raise ValueError(f"feature lines are written as .vtp; got {path.name!r}")
    pts, segs, strength, kinds = [], [], [], []
    offset = 0
    for fl in lines:
        pts.append(fl.points)
        segs.append(fl.segments + offset)
        strength.append(fl.strength)
        kinds.append(np.full(fl.n_segments, 0 if fl.kind in ("ridge", "max") else 1, np.int32))
        offset += fl.points.shape[0]
    P = np.concatenate(pts) if pts else np.zeros((0, 3))
    S = np.concatenate(segs) if segs else np.zeros((0, 2), np.int64)
    W = np.concatenate(strength) if strength else np.zeros(0)
    K = np.concatenate(kinds) if kinds else np.zeros(0, np.int32)
    text = f"""<?xml version="1.0"?>
<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">
  <PolyData>
    <Piece NumberOfPoints="{P.shape[0]}" NumberOfVerts="0" NumberOfLines="{S.shape[0]}" NumberOfStrips="0" NumberOfPolys="0">
      <Points>
        <DataArray type="Float64" NumberOfComponents="3" format="ascii">{_ascii(P, "%.17g")}</DataArray>
      </Points>
      <Lines>
        <DataArray type="Int64" Name="connectivity" format="ascii">{_ascii(S, "%d")}</DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii">{_ascii(2 * np.arange(1, S.shape[0] + 1), "%d")}</DataArray>
      </Lines>
      <CellData Scalars="strength">
        <DataArray type="Float64" Name="strength" format="ascii">{_ascii(W, "%.17g")}</DataArray>
        <DataArray type="Int32" Name="kind" format="ascii">{_ascii(K, "%d")}</DataArray>
      </CellData>
    </Piece>
  </PolyData>
</VTKFile>
"""  # noqa: E501
    with atomic_path(path) as tmp:
        Path(tmp).write_text(text)
    return path


def draw_feature_lines(
    ax, lines: FeatureLines, right, up, toward, centre, *, color=None, linewidth: float = 1.2
):
    """Draw feature lines onto a matplotlib axes, projected as :mod:`meshcurv.render` projects.

    A point ``p`` goes to ``((p - centre) . right, (p - centre) . up)``; segments whose face
    normal points away from the viewer (``normal . toward <= 0``) are hidden.

    Parameters
    ----------
    ax : matplotlib Axes
    lines : FeatureLines
    right, up, toward : (3,) array_like
        The camera axes (:func:`meshcurv.render.view.camera`).
    centre : (3,) array_like
        The point projected to the origin (render uses the bounding-box centre).
    color : matplotlib colour, optional
        Default: black for ridges, navy for valleys.
    linewidth : float, default 1.2

    Returns
    -------
    matplotlib.collections.LineCollection
    """
    from matplotlib.collections import LineCollection

    right, up, toward, centre = (
        np.asarray(x, dtype=np.float64) for x in (right, up, toward, centre)
    )
    visible = lines.normals @ toward > 0
    seg = lines.points[lines.segments[visible]] - centre  # (s, 2, 3)
    xy = np.stack([seg @ right, seg @ up], axis=-1)
    if color is None:
        color = "k" if lines.kind in ("ridge", "max") else "navy"
    coll = LineCollection(xy, colors=color, linewidths=linewidth, zorder=3)
    ax.add_collection(coll)
    return coll
