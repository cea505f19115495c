"""Hand-made defects for the messy-mesh tests, and the "unchanged two rings away" check.

Every builder takes a clean mesh ``(V, F)`` and returns ``(V2, F2)`` with the defect added. The
vertices of the clean mesh keep their indices (new vertices are appended) and faces that are not
touched keep their relative order, so values of vertices far from the defect must be *exactly*
those of the clean mesh.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse

import meshcurv


def grid(n: int = 7, h: float = 1.0, z=None) -> tuple[np.ndarray, np.ndarray]:
    """``n x n`` grid over ``[0, (n-1) h]^2``, faces CCW seen from +z; ``z(x, y)`` lifts it."""
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    x, y = (i * h).ravel().astype(float), (j * h).ravel().astype(float)
    V = np.column_stack([x, y, np.zeros_like(x) if z is None else z(x, y)])
    idx = (i * n + j)[:-1, :-1].ravel()
    a, b, c, d = idx, idx + n, idx + n + 1, idx + 1  # (i,j), (i+1,j), (i+1,j+1), (i,j+1)
    F = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    return V, F


def mobius(n: int = 24, width: float = 0.4) -> tuple[np.ndarray, np.ndarray]:
    """A Möbius strip: ``n`` quads (two triangles each) around a circle, with a half twist."""
    t = 2.0 * np.pi * np.arange(n) / n
    V = []
    for s in (-width, width):
        V.append(
            np.column_stack(
                [
                    (1 + s * np.cos(t / 2)) * np.cos(t),
                    (1 + s * np.cos(t / 2)) * np.sin(t),
                    s * np.sin(t / 2),
                ]
            )
        )
    V = np.concatenate(V)  # vertex i: inner edge, n + i: outer edge
    F = []
    for i in range(n):
        a, b = i, n + i
        if i + 1 < n:
            c, d = i + 1, n + i + 1
        else:  # the half twist swaps the two sides
            c, d = n, 0
        F += [[a, c, b], [b, c, d]]
    return V, np.array(F)


def ring_order(F: np.ndarray, v: int) -> list[int]:
    """Neighbours of ``v`` in winding order, for a vertex with one closed fan."""
    nxt = {}
    for f in F:
        for c in range(3):
            if f[c] == v:
                nxt[int(f[(c + 1) % 3])] = int(f[(c + 2) % 3])
    start = min(nxt)
    ring = [start]
    while nxt[ring[-1]] != start:
        ring.append(nxt[ring[-1]])
    return ring


def face_around(F: np.ndarray, a: int, b: int) -> int:
    """Index of the face that traverses ``a -> b``."""
    for f, (p, q, r) in enumerate(F):
        if (p, q) == (a, b) or (q, r) == (a, b) or (r, p) == (a, b):
            return f
    raise KeyError((a, b))


def t_junction_sliver(V, F, a: int, b: int):
    """Split edge ``a -> b`` at its midpoint ``c`` on one side only; a zero-area sliver closes it.

    The face ``(a, b, x)`` becomes ``(a, c, x), (c, b, x)`` and the collinear face ``(a, b, c)``
    closes the crack, so the mesh stays closed (edge ``ab`` still has two faces).
    """
    f = face_around(F, a, b)
    row = list(F[f])
    k = row.index(a)
    x = row[(k + 2) % 3]
    c = V.shape[0]
    V2 = np.vstack([V, 0.5 * (V[a] + V[b])])
    F2 = np.delete(F, f, axis=0)
    F2 = np.vstack([F2, [[a, c, x], [c, b, x], [a, b, c]]])
    return V2, F2


def split_vertex(V, F, v: int):
    """Split a closed fan at ``v`` into ``v`` and a copy ``v2`` at the same position.

    The faces of the second half of the ring move to ``v2``, and two zero-area faces with the
    zero-length edge ``(v, v2)`` close the gap.
    """
    ring = ring_order(F, v)
    d = len(ring)
    half = d // 2
    v2 = V.shape[0]
    F2 = F.copy()
    for i in range(half, d):
        r, s = ring[i], ring[(i + 1) % d]
        f = face_around(F, r, s)
        F2[f] = np.where(F[f] == v, v2, F[f])
    closing = [[v, ring[half], v2], [v2, ring[0], v]]
    return np.vstack([V, V[v]]), np.vstack([F2, closing])


def two_spheres_glued_at_a_vertex(V1, F1):
    """A sphere and its mirror image, sharing the top vertex (a bow-tie).

    Returns the two spheres apart (the mirror's copy of the glue vertex last), the glued mesh
    (that copy removed) and the glue vertex.
    """
    n = V1.shape[0]
    top = int(np.argmax(V1[:, 2]))
    order = np.r_[np.delete(np.arange(n), top), top]  # the glue vertex of sphere 2 goes last
    mirror = V1[order] * [1, 1, -1] + [0, 0, 2 * V1[top, 2]]
    rank = np.empty(n, int)
    rank[order] = np.arange(n)
    F_mirror = rank[F1][:, ::-1] + n  # mirrored, so reverse the winding to stay outward
    V_two = np.vstack([V1, mirror])
    F_two = np.vstack([F1, F_mirror])  # two separate spheres touching at a point
    F_glued = np.where(F_two == 2 * n - 1, top, F_two)
    return V_two, F_two, V_two[:-1], F_glued, top


def _cyclic(face) -> tuple:
    """The face as a tuple rotated to start at its smallest index (winding kept)."""
    k = int(np.argmin(face))
    return tuple(int(x) for x in np.roll(face, -k))


def defect_vertices(F_clean: np.ndarray, F_messy: np.ndarray, n_messy: int) -> np.ndarray:
    """Vertices of faces that differ between the meshes (new, missing, rewound, repeated)."""
    clean = {_cyclic(f) for f in F_clean}
    messy = [_cyclic(f) for f in F_messy]
    seen: dict[tuple, int] = {}
    touched: set[int] = set()
    for key in messy:
        vertex_set = tuple(sorted(key))
        seen[vertex_set] = seen.get(vertex_set, 0) + 1
        if key not in clean or seen[vertex_set] > 1 or len(set(key)) < 3:
            touched.update(key)
    for key in clean - set(messy):
        touched.update(key)
    out = np.zeros(n_messy, dtype=bool)
    out[[v for v in touched if v < n_messy]] = True  # a vertex the messy mesh dropped is gone
    out[F_clean.max() + 1 :] = True
    return out


def far_from(mask: np.ndarray, F: np.ndarray, rings: int = 2) -> np.ndarray:
    """Vertices at graph distance >= ``rings`` from every vertex in ``mask``."""
    n = mask.shape[0]
    rows = np.concatenate([F[:, 0], F[:, 1], F[:, 2], F[:, 1], F[:, 2], F[:, 0]])
    cols = np.concatenate([F[:, 1], F[:, 2], F[:, 0], F[:, 0], F[:, 1], F[:, 2]])
    A = scipy.sparse.coo_matrix((np.ones(rows.size), (rows, cols)), shape=(n, n)).tocsr()
    near = mask.copy()
    for _ in range(rings - 1):
        near = near | (A @ near.astype(float) > 0)
    return ~near


def assert_unchanged_far_away(V, F, V2, F2, rings: int = 2, principal: bool = True):
    """Clean vertices ``rings`` rings away from the defect have the clean mesh's exact values.

    Returns the messy mesh's result and the mask of vertices that were compared.
    """
    # the one-ring normal-difference fit: its support is two rings (the default's is wider,
    # meshcurv.estimators.support_rings)
    clean = meshcurv.compute_curvatures(V, F, principal=principal, estimator="lsq")
    messy = meshcurv.compute_curvatures(V2, F2, principal=principal, estimator="lsq")
    n = min(V.shape[0], V2.shape[0])
    compare = far_from(defect_vertices(F, F2, V2.shape[0]), F2, rings)[:n]
    compare &= messy.flags[:n] == 0
    assert compare.sum() > 0, "the test mesh is too small to have vertices far from the defect"
    names = ["gaussian", "mean", "mixed_area", "angle_sum", "normals", "mean_normal"]
    if principal:
        names += ["k1", "k2", "dir1", "dir2"]
    for name in names:
        np.testing.assert_allclose(
            getattr(messy, name)[:n][compare],
            getattr(clean, name)[:n][compare],
            rtol=1e-12,
            atol=0,
            err_msg=name,
        )
    return messy, compare
