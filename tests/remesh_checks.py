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
