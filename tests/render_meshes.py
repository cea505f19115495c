"""Small meshes for the picture tests: a CAD-like box, an open sheet, a Y-up model."""

from __future__ import annotations

import numpy as np


def cad_box(length=2.0, width=1.0, height=0.5, fine=24):
    """Closed box, outward faces: a finely triangulated underside, fan-triangulated sides.

    The bottom is a ``fine x fine`` grid; each side is a fan of long thin triangles from one top
    corner to the bottom edge's vertices; the top is two triangles. Returns ``(V, F, top, bottom)``
    with boolean masks of the vertices on the top and the bottom face.
    """
    xs = np.linspace(0.0, length, fine + 1)
    ys = np.linspace(0.0, width, fine + 1)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    bottom = np.column_stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)])

    def b(i, j):
        return i * (fine + 1) + j

    n_b = len(bottom)
    top = np.array(
        [[0, 0, height], [length, 0, height], [length, width, height], [0, width, height]]
    )
    V = np.vstack([bottom, top])
    T00, T10, T11, T01 = n_b, n_b + 1, n_b + 2, n_b + 3
    F = []
    for i in range(fine):
        for j in range(fine):
            F += [(b(i, j), b(i + 1, j), b(i + 1, j + 1)), (b(i, j), b(i + 1, j + 1), b(i, j + 1))]
    F += [(T00, T10, T11), (T00, T11, T01)]
    sides = [
        ([b(i, 0) for i in range(fine + 1)], T10, T00),  # y = 0
        ([b(fine, j) for j in range(fine + 1)], T11, T10),  # x = L
        ([b(i, fine) for i in range(fine, -1, -1)], T01, T11),  # y = W
        ([b(0, j) for j in range(fine, -1, -1)], T00, T01),  # x = 0
    ]
    for edge, t_end, t_start in sides:
        for k in range(len(edge) - 1):
            F.append((t_start, edge[k], edge[k + 1]))
        F.append((t_start, edge[-1], t_end))
    F = np.array(F, dtype=np.int64)
    centre = V.mean(axis=0)
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    inward = np.einsum("ij,ij->i", n, V[F].mean(axis=1) - centre) < 0
    F[inward] = F[inward][:, ::-1]
    return V, F, V[:, 2] == height, V[:, 2] == 0.0


def open_sheet(n=24, height=None):
    """An open square sheet z = height(x, y) over [-1, 1]^2, normals up (default: a wavy
    z = 0.2 sin(2x) cos(2y))."""
    if height is None:

        def height(x, y):
            return 0.2 * np.sin(2 * x) * np.cos(2 * y)

    t = np.linspace(-1.0, 1.0, n + 1)
    gx, gy = np.meshgrid(t, t, indexing="ij")
    V = np.column_stack([gx.ravel(), gy.ravel(), height(gx.ravel(), gy.ravel())])
    F = []
    for i in range(n):
        for j in range(n):
            a, b, c, d = (
                i * (n + 1) + j,
                (i + 1) * (n + 1) + j,
                (i + 1) * (n + 1) + j + 1,
                i * (n + 1) + j + 1,
            )
            F += [(a, b, c), (a, c, d)]
    return V, np.array(F, dtype=np.int64)


def y_up_figure():
    """A "figure" standing on a flat base along +y (as most OBJ models): a capped cylinder
    (flat disc at y = 0) with a sphere-ish head above it. Vertices: cylinder + head."""
    from meshcurv.reference import meshes

    V, F = meshes.icosphere_arrays(3, radius=0.5)
    V = V.copy()
    # squash the lower half into a flat-bottomed dome: y below -0.2 is cut flat
    V[:, 1] = np.maximum(V[:, 1], -0.2)
    V[:, 1] -= V[:, 1].min()
    return V, F
