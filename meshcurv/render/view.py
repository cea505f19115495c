r"""Where the camera looks from, what it sees, and how many faces it draws.

Up axis
    Views are named in a frame whose vertical axis is the mesh's *up* axis: ``"z"`` (CAD, STL,
    the convention of most scanners), ``"y"`` (most OBJ models: Blender, Maya and OpenGL export
    Y-up) or ``"x"``. ``"auto"`` looks for a flat base: the area of faces that face ``-axis``
    (normal within 5 degrees) and lie within 0.5 % of the extent of the lowest point along that
    axis, and that fill at least a quarter of their bounding rectangle (a disc or a plate, not
    the thin lowest ring of a torus). An object modelled standing up rests on such a base (the
    cut bottom of a scan, the foot of a part). The axis with the largest base wins if its base is
    at least 1.5 times the next one and at least 1 % of the surface area; otherwise (no base, or
    a box whose faces tie) z is kept (y for OBJ files read by the command line). The picture
    states the axis and why.

Depth
    Each view is drawn by z-buffer scan conversion (:func:`rasterize`): every pixel shows the
    nearest face, so long faces of a hidden side never show through. For a closed, consistently
    oriented mesh with outward normals, faces turned away from the viewer are culled first (half
    the work). On other meshes both sides can be seen; pixels of the back side of a face are
    marked (hatched in the PNG), so the inside of an open surface is not mistaken for its
    outside.

Face budget
    Above a number of faces, the mesh is *decimated by vertex clustering*
    (:func:`cluster_decimate`): vertices are grouped in a uniform grid, each group is replaced by
    its member nearest to the group's mean (an original vertex, whose id and values are shown),
    faces are renumbered and the ones that collapse are dropped. Unlike a face sample this leaves
    no holes; values of the vertices that were not kept are not drawn.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel

__all__ = [
    "UP_AXES",
    "VIEWS",
    "camera",
    "choose_up",
    "closed_outward",
    "cluster_decimate",
    "rasterize",
]

#: View name -> (azimuth, elevation) in degrees of the direction from the mesh to the viewer, in
#: the frame (right, depth, up) of the up axis: "front" looks along +depth.
VIEWS: dict[str, tuple[float, float]] = {
    "iso": (-60.0, 30.0),
    "front": (-90.0, 0.0),
    "side": (0.0, 0.0),
    "top": (-90.0, 90.0),
    "back": (90.0, 0.0),
    "bottom": (-90.0, -90.0),
}

#: Up axis -> rows (right, depth, up) of world axes: a right-handed frame in which the viewer of
#: "front" stands at -depth. For Y-up that is the OpenGL convention (front view from +z).
UP_AXES: dict[str, np.ndarray] = {
    "z": np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]),
    "y": np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]]),
    "x": np.array([[0, 1.0, 0], [0, 0, 1.0], [1.0, 0, 0]]),
}


def _face_normals(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit face normals (zero rows for degenerate faces) and face areas."""
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    length = np.linalg.norm(n, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = np.where(length[:, None] > 0, n / length[:, None], 0.0)
    return unit, 0.5 * length


def choose_up(
    V: np.ndarray, F: np.ndarray, up: str = "auto", fallback: str = "z"
) -> tuple[str, str]:
    """Return the up axis (``"x"``, ``"y"`` or ``"z"``) and a short reason for the picture.

    Parameters
    ----------
    V : (n, 3) float64
    F : (m, 3) int
    up : {"auto", "x", "y", "z"}
    fallback : {"x", "y", "z"}
        What ``"auto"`` keeps when no base decides (the command line passes ``"y"`` for OBJ
        files, whose convention is Y-up).

    Returns
    -------
    (str, str)

    Examples
    --------
    >>> from meshcurv import meshes
    >>> V, F = meshes.icosphere_arrays(1)
    >>> choose_up(V, F)
    ('z', 'auto: no flat base, z kept')
    >>> choose_up(V, F, "y")
    ('y', 'given')
    """
    if up in ("x", "y", "z"):
        return up, "given"
    if up != "auto" or fallback not in ("x", "y", "z"):
        raise ValueError(f"up must be one of auto, x, y, z; got {up!r} (fallback {fallback!r})")
    normals, areas = _face_normals(V, F)
    total = float(areas.sum())
    if not total > 0:
        return fallback, f"auto: no area, {fallback} kept"
    centroids = V[F].mean(axis=1)
    lo, hi = V.min(axis=0), V.max(axis=0)
    extent = float(np.max(hi - lo))
    cos5 = math.cos(math.radians(5.0))
    base = np.zeros(3)
    for a in range(3):
        faces_down = normals[:, a] <= -cos5
        near_min = centroids[:, a] <= lo[a] + 0.005 * extent
        sel = faces_down & near_min
        if not sel.any():
            continue
        other = [c for c in range(3) if c != a]
        pts = V[F[sel]].reshape(-1, 3)[:, other]
        box = float(np.prod(pts.max(axis=0) - pts.min(axis=0)))
        area = float(areas[sel].sum())
        if box > 0 and area >= 0.25 * box:
            base[a] = area / total
    order = np.argsort(-base)
    best, second = order[0], order[1]
    name = "xyz"[best]
    if base[best] < 0.01:
        return fallback, f"auto: no flat base, {fallback} kept"
    if base[best] < 1.5 * base[second]:
        return fallback, f"auto: flat bases tie, {fallback} kept"
    return name, f"auto: flat base facing -{name} ({100 * base[best]:.0f} % of the area)"


def camera(view: str, up: str = "z") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit world vectors (right, up, towards the viewer) of the orthographic camera of a view.

    Examples
    --------
    >>> r, u, d = camera("front", "y")
    >>> r.round(6).tolist(), u.round(6).tolist(), d.round(6).tolist()
    ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-0.0, 0.0, 1.0])
    """
    azim, elev = VIEWS[view]
    a, e = np.radians(azim), np.radians(elev)
    d = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    d[np.abs(d) < 1e-12] = 0.0
    frame_up = np.array([0.0, 0.0, 1.0]) if abs(d[2]) < 0.99 else np.array([0.0, 1.0, 0.0])
    right = np.cross(frame_up, d)
    right /= np.linalg.norm(right)
    upv = np.cross(d, right)
    R = UP_AXES[up]  # rows: world coordinates of the frame axes
    return right @ R, upv @ R, d @ R


def closed_outward(V: np.ndarray, F: np.ndarray) -> tuple[bool, str]:
    """Whether back faces may be culled: closed, consistently oriented, positive volume.

    Every directed edge must occur once and its reverse once (each edge between exactly two
    faces wound oppositely), and the signed volume must be positive (normals outward).

    Returns
    -------
    (bool, str)
        The answer and a short description (``"open"``, ``"closed, inside out"`` ...).
    """
    good = (F[:, 0] != F[:, 1]) & (F[:, 1] != F[:, 2]) & (F[:, 0] != F[:, 2])
    F = F[good]
    if F.shape[0] == 0:
        return False, "no faces"
    n = np.int64(V.shape[0])
    a = F.reshape(-1).astype(np.int64)
    b = F[:, [1, 2, 0]].reshape(-1).astype(np.int64)
    directed = np.sort(a * n + b)
    if np.any(directed[1:] == directed[:-1]):
        return False, "not consistently oriented"
    reverse = np.sort(b * n + a)
    if not np.array_equal(directed, reverse):
        return False, "open"
    p0, p1, p2 = (V[F[:, k]] - V.mean(axis=0) for k in range(3))
    volume = float(np.einsum("ij,ij->i", p0, np.cross(p1, p2)).sum()) / 6.0
    if not volume > 0:
        return False, "closed, inside out (normals point inward)"
    return True, "closed"


def cluster_decimate(
    V: np.ndarray, F: np.ndarray, max_faces: int
) -> tuple[np.ndarray, np.ndarray, float]:
    """Decimate by vertex clustering until at most ``max_faces`` faces remain.

    Parameters
    ----------
    V : (n, 3) float64
    F : (m, 3) int
    max_faces : int

    Returns
    -------
    keep : (k,) int64
        Original ids of the kept vertices.
    faces : (f, 3) int64
        Faces over the kept vertices (indices into ``keep``), ``f <= max_faces``.
    cell : float
        Edge length of the grid cells (0 when nothing was decimated).

    Examples
    --------
    >>> from meshcurv import meshes
    >>> V, F = meshes.icosphere_arrays(4)
    >>> keep, faces, cell = cluster_decimate(V, F, 1000)
    >>> len(faces) <= 1000 < len(F), int(keep.max()) < len(V)
    (True, True)
    """
    F = np.asarray(F, dtype=np.int64)
    if F.shape[0] <= max_faces:
        used = _used_vertices(F, V.shape[0])
        remap = np.full(V.shape[0], -1, dtype=np.int64)
        remap[used] = np.arange(used.size)
        return used, remap[F], 0.0
    lo = V.min(axis=0)
    _, areas = _face_normals(V, F)
    cell = math.sqrt(max(float(areas.sum()), 1e-300) / (0.5 * max_faces))  # ~2 faces per cell
    faces = keep = None
    for _ in range(30):
        keep, faces = _cluster(V, F, lo, cell)
        if faces.shape[0] <= max_faces:
            break
        cell *= max(1.05, math.sqrt(faces.shape[0] / max_faces))
    return keep, faces, cell


def _used_vertices(F: np.ndarray, n: int) -> np.ndarray:
    return np.flatnonzero(np.bincount(F.reshape(-1), minlength=n))


def _cluster(V, F, lo, cell):
    ijk = np.floor((V - lo) / cell).astype(np.int64)
    dims = ijk.max(axis=0) + 1
    key = (ijk[:, 0] * dims[1] + ijk[:, 1]) * dims[2] + ijk[:, 2]
    used = _used_vertices(F, V.shape[0])
    _, cluster = np.unique(key[used], return_inverse=True)
    cluster = cluster.reshape(-1)
    k = int(cluster.max()) + 1
    mean = np.stack([np.bincount(cluster, V[used, c], k) for c in range(3)], axis=1)
    mean /= np.bincount(cluster, minlength=k)[:, None]
    dist = np.linalg.norm(V[used] - mean[cluster], axis=1)
    order = np.lexsort((dist, cluster))
    first = np.ones(order.size, dtype=bool)
    first[1:] = cluster[order][1:] != cluster[order][:-1]
    rep = used[order[first]]  # one original vertex per cluster, by cluster id
    vertex_cluster = np.full(V.shape[0], -1, dtype=np.int64)
    vertex_cluster[used] = cluster
    G = vertex_cluster[F]
    ok = (G[:, 0] != G[:, 1]) & (G[:, 1] != G[:, 2]) & (G[:, 0] != G[:, 2])
    G = G[ok]
    S = np.sort(G, axis=1)
    if k < 2**21:  # one int64 key per face: a 1-D unique instead of a row-wise one
        _, unique_rows = np.unique((S[:, 0] * k + S[:, 1]) * k + S[:, 2], return_index=True)
    else:
        _, unique_rows = np.unique(S, axis=0, return_index=True)
    G = G[np.sort(unique_rows)]
    kept = _used_vertices(G, k)
    order = np.argsort(rep[kept])  # kept vertices in the order of the input
    remap = np.full(k, -1, dtype=np.int64)
    remap[kept[order]] = np.arange(kept.size)
    return rep[kept[order]], remap[G]


@kernel
def rasterize(px, py, depth, faces, draw, zbuf, face_id, bary):  # pragma: no cover - njit
    r"""Z-buffer scan conversion of triangles into pixel arrays.

    For each face ``f`` with ``draw[f]`` and each pixel centre ``(i + 1/2, j + 1/2)`` inside its
    projected triangle, the barycentric coordinates are the edge functions over the doubled
    signed area,

    .. math:: w_0 = \frac{(x_1 - x)(y_2 - y) - (x_2 - x)(y_1 - y)}{2A}, \quad
              w_1 = \frac{(x_2 - x)(y_0 - y) - (x_0 - x)(y_2 - y)}{2A}, \quad
              w_2 = 1 - w_0 - w_1,

    and the pixel keeps the face if its interpolated depth ``w . d`` is nearer than what it holds
    (``depth`` grows towards the viewer).

    Parameters
    ----------
    px, py : (n,) float64
        Pixel coordinates of the vertices (x to the right, y down).
    depth : (n,) float64
        Distance towards the viewer.
    faces : (m, 3) int64
    draw : (m,) bool
        Faces to draw (culled faces False).
    zbuf : (h, w) float64
        Depth buffer, filled with -inf by the caller; updated in place.
    face_id : (h, w) int64
        Filled with -1 by the caller; the face seen at each pixel.
    bary : (h, w, 2) float64
        ``w_0, w_1`` of the seen face at each pixel.
    """
    h, w = zbuf.shape
    for f in range(faces.shape[0]):
        if not draw[f]:
            continue
        a, b, c = faces[f, 0], faces[f, 1], faces[f, 2]
        x0, y0, x1, y1, x2, y2 = px[a], py[a], px[b], py[b], px[c], py[c]
        area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
        if not abs(area) > 1e-12:
            continue  # seen edge-on
        i0 = max(int(math.floor(min(x0, x1, x2) - 0.5)), 0)
        i1 = min(int(math.ceil(max(x0, x1, x2) - 0.5)), w - 1)
        j0 = max(int(math.floor(min(y0, y1, y2) - 0.5)), 0)
        j1 = min(int(math.ceil(max(y0, y1, y2) - 0.5)), h - 1)
        d0, d1, d2 = depth[a], depth[b], depth[c]
        for j in range(j0, j1 + 1):
            y = j + 0.5
            for i in range(i0, i1 + 1):
                x = i + 0.5
                w0 = ((x1 - x) * (y2 - y) - (x2 - x) * (y1 - y)) / area
                w1 = ((x2 - x) * (y0 - y) - (x0 - x) * (y2 - y)) / area
                w2 = 1.0 - w0 - w1
                if w0 < -1e-9 or w1 < -1e-9 or w2 < -1e-9:
                    continue
                z = w0 * d0 + w1 * d1 + w2 * d2
                if z > zbuf[j, i]:
                    zbuf[j, i] = z
                    face_id[j, i] = f
                    bary[j, i, 0] = w0
                    bary[j, i, 1] = w1


@kernel
def shade_pixels(
    fid, bary, faces, values, status, vertex_rgb, interpolate, lo, hi, table, status_rgb,
    face_shade, face_back, stripe, ss, rgb, alpha,
):  # pragma: no cover - njit  # fmt: skip
    """Colour the pixels of a z-buffer and average ``ss x ss`` blocks into the output image.

    A sample inside face ``f`` with barycentric weights ``w`` takes, when ``interpolate``, the
    field interpolated over the corners whose ``status`` is 0 (usable), ``sum w_i v_i / sum w_i``,
    mapped through the evenly spaced colour ``table`` between ``lo`` and ``hi``; otherwise the
    ``vertex_rgb`` of its nearest corner. If the nearest corner has status 1 or 2 (undefined,
    excluded) the sample takes ``status_rgb[status]``. The colour is multiplied by the face's
    light ``face_shade[f]``, and by 0.55 on stripes of width ``stripe`` where ``face_back[f]``
    (the back side is seen). Empty samples are white with alpha 0.

    Parameters
    ----------
    fid : (H, W) int64
    bary : (H, W, 2) float64
    faces : (m, 3) int64
    values : (n,) float64
    status : (n,) int8
    vertex_rgb : (n, 3) float64
    interpolate : bool
    lo, hi : float
    table : (k, 3) float64
    status_rgb : (3, 3) float64
    face_shade : (m,) float64
    face_back : (m,) bool
    stripe, ss : int
    rgb : (H // ss, W // ss, 3) float64
        Output, zero-filled by the caller.
    alpha : (H // ss, W // ss) float64
        Output coverage, zero-filled by the caller.
    """
    H, W = fid.shape
    k = table.shape[0]
    inv = 1.0 / (ss * ss)
    for j in range(H):
        for i in range(W):
            f = fid[j, i]
            oj, oi = j // ss, i // ss
            if f < 0:
                for c in range(3):
                    rgb[oj, oi, c] += inv
                continue
            w0 = bary[j, i, 0]
            w1 = bary[j, i, 1]
            w2 = 1.0 - w0 - w1
            a, b, cc = faces[f, 0], faces[f, 1], faces[f, 2]
            near = a
            if w1 > w0 and w1 >= w2:
                near = b
            elif w2 > w0 and w2 > w1:
                near = cc
            s = status[near]
            r = g = bl = 0.0
            if s != 0:
                r, g, bl = status_rgb[s, 0], status_rgb[s, 1], status_rgb[s, 2]
            elif interpolate:
                num = 0.0
                den = 0.0
                if status[a] == 0:
                    num += w0 * values[a]
                    den += w0
                if status[b] == 0:
                    num += w1 * values[b]
                    den += w1
                if status[cc] == 0:
                    num += w2 * values[cc]
                    den += w2
                v = num / den if den > 0 else values[near]
                t = (v - lo) / (hi - lo)
                t = min(max(t, 0.0), 1.0) * (k - 1)
                q = min(int(t), k - 2)
                u = t - q
                r = (1.0 - u) * table[q, 0] + u * table[q + 1, 0]
                g = (1.0 - u) * table[q, 1] + u * table[q + 1, 1]
                bl = (1.0 - u) * table[q, 2] + u * table[q + 1, 2]
            else:
                r, g, bl = vertex_rgb[near, 0], vertex_rgb[near, 1], vertex_rgb[near, 2]
            light = face_shade[f]
            if face_back[f] and ((i + j) // stripe) % 2 == 0:
                light *= 0.55
            rgb[oj, oi, 0] += inv * light * r
            rgb[oj, oi, 1] += inv * light * g
            rgb[oj, oi, 2] += inv * light * bl
            alpha[oj, oi] += inv
