"""Small meshes shared by the drop-in tests: closed, jittered, irregular and open."""

from __future__ import annotations

import numpy as np

from meshcurv.reference.meshes import ellipsoid, height_field, icosphere, torus


def like_meshes() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Name -> (V, F): a jittered torus, an icosphere, an ellipsoid, an open jittered saddle."""
    meshes = {
        "torus_jittered": torus(24, 12, jitter=0.3, seed=1),
        "icosphere": icosphere(2),
        "ellipsoid": ellipsoid(2),
        "saddle_open": height_field("saddle", 11, jitter=0.25, seed=3),
    }
    return {name: (m.vertices, m.faces) for name, m in meshes.items()}


def relative(a, b) -> float:
    """Largest ``|a - b|`` over the largest ``|b|``."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))
