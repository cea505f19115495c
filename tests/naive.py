"""Slow, obviously-correct reference implementation of meshcurv's discrete curvatures.

Plain Python loops over faces and vertices with lists, dicts and small numpy vectors. It imports
nothing from meshcurv, so that the Numba kernels can be checked against an independent
implementation of the same definitions (to about 1e-12).

Definitions
-----------
Face ``f = (i0, i1, i2)``: ``cross = (p1 - p0) x (p2 - p0)``, ``twice_area = |cross|``. The face
is *degenerate* when ``twice_area <= 1e-12 * (longest edge)^2`` (this includes zero-length edges
and repeated indices). A non-degenerate face has ``area = twice_area / 2`` and unit normal
``cross / twice_area``; at each corner with edge vectors ``u``, ``w`` to the other two vertices,
``angle = atan2(twice_area, u.w)`` and ``cot = u.w / twice_area``. Degenerate faces contribute
nothing to any per-vertex sum; their entries in the per-face outputs are
``face_areas = 0``, ``face_normals = corner_angles = corner_cots = NaN``.

References
----------
.. [1] M. Meyer, M. Desbrun, P. Schroeder, A. H. Barr, "Discrete differential-geometry operators
   for triangulated 2-manifolds", *Visualization and Mathematics III*, 2003, pp. 35-57.
"""

from __future__ import annotations

import math

import numpy as np

DEGENERATE_TOL = 1e-12


def _norm(x: np.ndarray) -> float:
    return math.sqrt(float(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]))


def _nan3() -> np.ndarray:
    return np.full(3, np.nan)


def face_quantities(V, F) -> dict:
    """Per-face normals, areas, corner angles and cotangents, and the degenerate mask."""
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    m = len(F)
    normals = np.full((m, 3), np.nan)
    areas = np.zeros(m)
    angles = np.full((m, 3), np.nan)
    cots = np.full((m, 3), np.nan)
    degenerate = np.zeros(m, dtype=bool)
    for f in range(m):
        i0, i1, i2 = (int(i) for i in F[f])
        p = [V[i0], V[i1], V[i2]]
        cross = np.cross(p[1] - p[0], p[2] - p[0])
        twice_area = _norm(cross)
        longest = max(_norm(p[1] - p[0]), _norm(p[2] - p[1]), _norm(p[0] - p[2]))
        if twice_area <= DEGENERATE_TOL * longest * longest:
            degenerate[f] = True
            continue
        areas[f] = twice_area / 2.0
        normals[f] = cross / twice_area
        for c in range(3):
            u = p[(c + 1) % 3] - p[c]
            w = p[(c + 2) % 3] - p[c]
            dot = float(np.dot(u, w))
            angles[f, c] = math.atan2(twice_area, dot)
            cots[f, c] = dot / twice_area
    return dict(
        face_normals=normals,
        face_areas=areas,
        corner_angles=angles,
        corner_cots=cots,
        degenerate=degenerate,
    )


def edge_face_counts(F) -> dict:
    """Map each undirected edge ``(a, b)``, ``a < b``, to the number of faces containing both.

    Every face counts, degenerate or not; a face that names a vertex twice contributes each of
    its distinct vertex pairs once.
    """
    counts: dict[tuple[int, int], int] = {}
    for face in np.asarray(F, dtype=np.int64):
        verts = sorted({int(i) for i in face})
        for x in range(len(verts)):
            for y in range(x + 1, len(verts)):
                key = (verts[x], verts[y])
                counts[key] = counts.get(key, 0) + 1
    return counts


def boundary_vertices(F, n: int) -> np.ndarray:
    """``(n,)`` bool: the vertex lies on an edge that belongs to exactly one face."""
    is_boundary = np.zeros(n, dtype=bool)
    for (a, b), count in edge_face_counts(F).items():
        if count == 1:
            is_boundary[a] = True
            is_boundary[b] = True
    return is_boundary


def one_rings(F, n: int) -> list[list[int]]:
    """Sorted unique neighbours of each vertex (over all faces, degenerate or not)."""
    rings: list[set[int]] = [set() for _ in range(n)]
    for face in np.asarray(F, dtype=np.int64):
        for a in face:
            for b in face:
                if a != b:
                    rings[int(a)].add(int(b))
    return [sorted(r) for r in rings]


def vertex_normals(V, F, weighting: str = "angle", faces: dict | None = None) -> np.ndarray:
    """Unit vertex normals: normalized sum of face normals weighted by angle, area, 1 or Max.

    NaN rows where the weighted sum is the zero vector or the vertex has no non-degenerate face.
    """
    if weighting not in ("angle", "area", "uniform", "max"):
        raise ValueError(f"unknown weighting {weighting!r}")
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    fq = face_quantities(V, F) if faces is None else faces
    sums = [np.zeros(3) for _ in range(len(V))]
    for f in range(len(F)):
        if fq["degenerate"][f]:
            continue
        for c in range(3):
            v = int(F[f, c])
            if weighting == "angle":
                weight = fq["corner_angles"][f, c]
            elif weighting == "area":
                weight = fq["face_areas"][f]
            elif weighting == "max":  # Max 1999: sin(angle) / (|u| |w|)
                u = V[int(F[f, (c + 1) % 3])] - V[v]
                w = V[int(F[f, (c + 2) % 3])] - V[v]
                weight = 2.0 * fq["face_areas"][f] / (np.dot(u, u) * np.dot(w, w))
            else:
                weight = 1.0
            sums[v] = sums[v] + weight * fq["face_normals"][f]
    out = np.full((len(V), 3), np.nan)
    for v in range(len(V)):
        length = _norm(sums[v])
        if length > 0.0:
            out[v] = sums[v] / length
    return out


def mixed_areas(V, F, faces: dict | None = None) -> np.ndarray:
    """Mixed Voronoi/barycentric area per vertex (Meyer et al. [1]_, Sec. 3.3, Fig. 4).

    For vertex ``P`` of a non-degenerate face ``(P, Q, R)``: if no angle is obtuse (all corner
    dot products ``>= 0``) add ``(|PR|^2 cot Q + |PQ|^2 cot R) / 8``; else add ``area / 2`` if the
    angle at ``P`` is obtuse and ``area / 4`` otherwise.
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    fq = face_quantities(V, F) if faces is None else faces
    area = [0.0] * len(V)
    for f in range(len(F)):
        if fq["degenerate"][f]:
            continue
        ids = [int(i) for i in F[f]]
        cots = fq["corner_cots"][f]
        obtuse = []
        for c in range(3):
            u = V[ids[(c + 1) % 3]] - V[ids[c]]
            w = V[ids[(c + 2) % 3]] - V[ids[c]]
            obtuse.append(float(np.dot(u, w)) < 0.0)  # strictly obtuse corner
        for c in range(3):
            P, Q, R = ids[c], ids[(c + 1) % 3], ids[(c + 2) % 3]
            if not any(obtuse):
                pr2 = float(np.dot(V[R] - V[P], V[R] - V[P]))
                pq2 = float(np.dot(V[Q] - V[P], V[Q] - V[P]))
                area[P] += (pr2 * cots[(c + 1) % 3] + pq2 * cots[(c + 2) % 3]) / 8.0
            elif obtuse[c]:
                area[P] += fq["face_areas"][f] / 2.0
            else:
                area[P] += fq["face_areas"][f] / 4.0
    return np.array(area)


def angle_sums(V, F, faces: dict | None = None) -> np.ndarray:
    """Sum of the corner angles at each vertex over its non-degenerate faces."""
    fq = face_quantities(V, F) if faces is None else faces
    F = np.asarray(F, dtype=np.int64)
    total = [0.0] * len(V)
    for f in range(len(F)):
        if fq["degenerate"][f]:
            continue
        for c in range(3):
            total[int(F[f, c])] += fq["corner_angles"][f, c]
    return np.array(total)


def cotan_laplacian(V, F, faces: dict | None = None) -> np.ndarray:
    """``Lp[i] = sum_f 0.5 cot(k) (p_j - p_i) + 0.5 cot(j) (p_k - p_i)`` over faces ``(i, j, k)``.

    ``cot(k)`` is the cotangent of the face's angle at ``k`` (opposite the edge ``i-j``).
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    fq = face_quantities(V, F) if faces is None else faces
    L = [np.zeros(3) for _ in range(len(V))]
    for f in range(len(F)):
        if fq["degenerate"][f]:
            continue
        for c in range(3):
            i, j, k = int(F[f, c]), int(F[f, (c + 1) % 3]), int(F[f, (c + 2) % 3])
            cot_j = fq["corner_cots"][f, (c + 1) % 3]
            cot_k = fq["corner_cots"][f, (c + 2) % 3]
            L[i] = L[i] + 0.5 * cot_k * (V[j] - V[i]) + 0.5 * cot_j * (V[k] - V[i])
    return np.array(L).reshape(len(V), 3)


def tangent_frame(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Frame ``t1 = normalize(n x e_a)``, ``t2 = n x t1``; ``a = argmin |n_a|`` (lowest on ties)."""
    a = 0
    for b in (1, 2):
        if abs(n[b]) < abs(n[a]):
            a = b
    e = np.zeros(3)
    e[a] = 1.0
    t1 = np.cross(n, e)
    t1 = t1 / _norm(t1)
    return t1, np.cross(n, t1)


def principal_fit(V, F, normals: np.ndarray, fit_normals: np.ndarray | None = None) -> dict:
    """Principal curvatures by a least-squares fit of the shape operator to normal differences.

    At vertex ``i`` with unit normal ``n`` and frame ``(t1, t2)`` (:func:`tangent_frame`), each
    one-ring neighbour ``j`` (ascending index) with a finite normal gives ``d = p_j - p_i``,
    ``dn = n_j - n_i`` and the two equations ``s11 u + s12 v = b1``, ``s12 u + s22 v = b2`` with
    ``u, v = d.t1, d.t2`` and ``b1, b2 = dn.t1, dn.t2`` (``dn = S dp``). ``numpy.linalg.lstsq``
    solves for ``(s11, s12, s22)``; ``numpy.linalg.eigh`` of ``S`` gives ``k1 >= k2`` and the
    directions ``x t1 + y t2``. With fewer than two usable neighbours (or a non-finite normal at
    ``i``): ``k1 = k2 = NaN`` and ``dir1, dir2 = t1, t2``. ``fit_normals`` (default: ``normals``)
    is the normal field whose differences ``dn`` are fitted; ``normals`` gives the frame.
    """
    if fit_normals is None:
        fit_normals = normals
    V = np.asarray(V, dtype=np.float64)
    n_vert = len(V)
    rings = one_rings(F, n_vert)
    k1 = np.full(n_vert, np.nan)
    k2 = np.full(n_vert, np.nan)
    dir1 = np.full((n_vert, 3), np.nan)
    dir2 = np.full((n_vert, 3), np.nan)
    T1 = np.full((n_vert, 3), np.nan)
    T2 = np.full((n_vert, 3), np.nan)
    for i in range(n_vert):
        n = normals[i]
        if not (np.all(np.isfinite(n)) and np.all(np.isfinite(fit_normals[i]))):
            continue
        t1, t2 = tangent_frame(n)
        T1[i], T2[i] = t1, t2
        rows, rhs = [], []
        for j in rings[i]:
            if not np.all(np.isfinite(fit_normals[j])):
                continue
            d = V[j] - V[i]
            dn = fit_normals[j] - fit_normals[i]
            u, v = float(np.dot(d, t1)), float(np.dot(d, t2))
            rows.append([u, v, 0.0])
            rhs.append(float(np.dot(dn, t1)))
            rows.append([0.0, u, v])
            rhs.append(float(np.dot(dn, t2)))
        if len(rows) < 4:
            dir1[i], dir2[i] = t1, t2
            continue
        x = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)[0]
        S = np.array([[x[0], x[1]], [x[1], x[2]]])
        w, Q = np.linalg.eigh(S)
        k1[i], k2[i] = w[1], w[0]
        d1 = Q[0, 1] * t1 + Q[1, 1] * t2
        d2 = Q[0, 0] * t1 + Q[1, 0] * t2
        dir1[i] = d1 / _norm(d1)
        dir2[i] = d2 / _norm(d2)
    return dict(k1=k1, k2=k2, dir1=dir1, dir2=dir2, t1=T1, t2=T2)


def naive_curvatures(V, F, weighting: str = "angle", fit_weighting: str = "max") -> dict:
    """All reference quantities of a mesh.

    Parameters
    ----------
    V : (n, 3) array_like of float
    F : (m, 3) array_like of int
    weighting : {"angle", "area", "uniform", "max"}
        Face-normal weighting of ``normals``: they give ``mean = mean_normal . n`` and the fit's
        tangent frame.
    fit_weighting : {"angle", "area", "uniform", "max"}
        Weighting of the normal field whose differences the principal fit uses.

    Returns
    -------
    dict
        ``face_normals (m, 3)``, ``face_areas (m,)``, ``corner_angles (m, 3)``,
        ``corner_cots (m, 3)``, ``degenerate (m,)``, ``angle_sum (n,)``, ``is_boundary (n,)``,
        ``normals (n, 3)``, ``mixed_area (n,)``, ``angle_defect (n,)`` (``2 pi - sum``, or
        ``pi - sum`` on boundary vertices), ``gaussian (n,)`` (``defect / mixed_area``, NaN where
        the area is 0), ``laplacian (n, 3)``, ``mean_normal (n, 3)`` (``-Lp / (2 A)``),
        ``mean (n,)``, ``k1, k2 (n,)``, ``dir1, dir2 (n, 3)``, and the fit frame ``t1, t2``.
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    n = len(V)
    fq = face_quantities(V, F)
    out = dict(fq)
    out["angle_sum"] = angle_sums(V, F, fq)
    out["is_boundary"] = boundary_vertices(F, n)
    angle_normals = vertex_normals(V, F, "angle", fq)
    normals = angle_normals if weighting == "angle" else vertex_normals(V, F, weighting, fq)
    out["normals"] = normals
    area = mixed_areas(V, F, fq)
    out["mixed_area"] = area
    defect = np.where(out["is_boundary"], math.pi, 2.0 * math.pi) - out["angle_sum"]
    out["angle_defect"] = defect
    gaussian = np.full(n, np.nan)
    mean_normal = np.full((n, 3), np.nan)
    mean = np.full(n, np.nan)
    lap = cotan_laplacian(V, F, fq)
    for v in range(n):
        if area[v] != 0.0:
            gaussian[v] = defect[v] / area[v]
            mean_normal[v] = -lap[v] / (2.0 * area[v])
            mean[v] = float(np.dot(mean_normal[v], normals[v]))
    out["gaussian"] = gaussian
    out["laplacian"] = lap
    out["mean_normal"] = mean_normal
    out["mean"] = mean
    fit_normals = vertex_normals(V, F, fit_weighting, fq)
    out["fit_normals"] = fit_normals
    out.update(principal_fit(V, F, normals, fit_normals))
    return out
