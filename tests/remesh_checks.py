"""Checks of a remeshed mesh shared by the remeshing tests: manifold, angles, edge lengths."""

from __future__ import annotations

import numpy as np


def edge_face_counts(F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Undirected edges and how many faces each has; directed edges seen twice count as bad."""
    a = F.ravel()
    b = np.roll(F, -1, axis=1).ravel()
    n = int(F.max()) + 1
    directed = a * n + b
    _, directed_counts = np.unique(directed, return_counts=True)
    key = np.minimum(a, b) * n + np.maximum(a, b)
    edges, counts = np.unique(key, return_counts=True)
    return counts, directed_counts


def is_closed_oriented_manifold(V: np.ndarray, F: np.ndarray) -> bool:
    """Every edge has two faces, wound against each other; no face repeats a vertex."""
    counts, directed = edge_face_counts(F)
    repeated = (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 2] == F[:, 0])
    used = np.zeros(V.shape[0], bool)
    used[F.ravel()] = True
    return bool(np.all(counts == 2) and np.all(directed == 1) and not repeated.any() and used.all())


def euler_characteristic(V: np.ndarray, F: np.ndarray) -> int:
    counts, _ = edge_face_counts(F)
    return int(V.shape[0] - counts.shape[0] + F.shape[0])


def min_angles(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Smallest corner angle of every face, in degrees."""
    P = V[F]
    out = np.full(F.shape[0], 180.0)
    for i in range(3):
        u = P[:, (i + 1) % 3] - P[:, i]
        w = P[:, (i + 2) % 3] - P[:, i]
        c = np.einsum("ij,ij->i", u, w) / (np.linalg.norm(u, axis=1) * np.linalg.norm(w, axis=1))
        out = np.minimum(out, np.degrees(np.arccos(np.clip(c, -1, 1))))
    return out


def edge_lengths(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Undirected edges ``(k, 2)`` and their lengths."""
    e = np.sort(np.stack([F.ravel(), np.roll(F, -1, axis=1).ravel()], axis=1), axis=1)
    e = np.unique(e, axis=0)
    return e, np.linalg.norm(V[e[:, 0]] - V[e[:, 1]], axis=1)


def face_areas(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    return 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)


def point_segment_distance(X: np.ndarray, A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Distance of each point of ``X`` to the closest of the segments ``A[i] B[i]``."""
    out = np.full(X.shape[0], np.inf)
    for start in range(0, A.shape[0], 256):
        a, b = A[start : start + 256], B[start : start + 256]
        e = b - a
        t = np.einsum("pij,ij->pi", X[:, None] - a[None], e) / np.maximum(
            np.einsum("ij,ij->i", e, e), 1e-300
        )
        t = np.clip(t, 0, 1)
        d = np.linalg.norm(a[None] + t[..., None] * e[None] - X[:, None], axis=2)
        out = np.minimum(out, d.min(axis=1))
    return out


def point_triangle_distance(X: np.ndarray, V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Distance of each point of ``X`` to the surface ``(V, F)``, by brute force over faces."""
    out = np.full(X.shape[0], np.inf)
    for start in range(0, F.shape[0], 128):
        f = F[start : start + 128]
        A, B, C = V[f[:, 0]], V[f[:, 1]], V[f[:, 2]]
        u, v = B - A, C - A
        w = X[:, None] - A[None]
        uu, vv, uv = (u * u).sum(1), (v * v).sum(1), (u * v).sum(1)
        wu, wv = np.einsum("pij,ij->pi", w, u), np.einsum("pij,ij->pi", w, v)
        det = np.maximum(uu * vv - uv * uv, 1e-300)
        s = (vv * wu - uv * wv) / det
        t = (uu * wv - uv * wu) / det
        inside = (s >= 0) & (t >= 0) & (s + t <= 1)
        foot = A[None] + s[..., None] * u[None] + t[..., None] * v[None]
        d = np.where(inside, np.linalg.norm(foot - X[:, None], axis=2), np.inf)
        for P, Q in ((A, B), (B, C), (C, A)):
            e = Q - P
            tt = np.clip(
                np.einsum("pij,ij->pi", X[:, None] - P[None], e)
                / np.maximum((e * e).sum(1), 1e-300),
                0,
                1,
            )
            d = np.minimum(
                d, np.linalg.norm(P[None] + tt[..., None] * e[None] - X[:, None], axis=2)
            )
        out = np.minimum(out, d.min(axis=1))
    return out
