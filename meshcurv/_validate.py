"""Input checks: turn what the caller passed into the arrays the kernels expect, or say why not.

:func:`check_mesh` is called by every public function before any kernel runs. It never modifies
the caller's arrays: conversions make new arrays, and the kernels only read their inputs.
"""

from __future__ import annotations

import numpy as np


def _as_array(value, name: str) -> np.ndarray:
    if isinstance(value, np.ndarray):
        return value
    try:
        return np.asarray(value)
    except (ValueError, TypeError) as exc:  # ragged nested lists
        raise ValueError(
            f"{name} could not be read as a rectangular array ({exc}); "
            f"pass a (k, 3) array or a list of equal-length rows"
        ) from None


def _kernel_ready(A: np.ndarray, dtype) -> np.ndarray:
    """C-contiguous, native-endian, writable ``dtype`` array (one Numba specialisation per kernel).

    Read-only arrays are copied: Numba compiles a separate specialisation for them.
    """
    A = np.ascontiguousarray(A, dtype=dtype)
    return A if A.flags.writeable else A.copy()


def check_vertices(vertices) -> np.ndarray:
    """Return ``vertices`` as a C-contiguous ``(n, 3)`` float64 array, or raise.

    Raises
    ------
    TypeError
        non-numeric, boolean, complex or object dtype.
    ValueError
        wrong shape, no vertices, NaN or infinite coordinates.
    """
    V = _as_array(vertices, "vertices")
    if V.dtype == object:
        raise TypeError(
            "vertices has dtype object (ragged or mixed rows?); pass a numeric (n, 3) array"
        )
    if V.dtype.kind == "c":
        raise TypeError("vertices are complex; pass real (n, 3) float coordinates")
    if V.dtype.kind not in "fiu":
        raise TypeError(f"vertices must be real numbers (float or int); got dtype {V.dtype}")
    if V.ndim != 2 or V.shape[1] != 3:
        raise ValueError(f"vertices must have shape (n, 3); got {V.shape}")
    if V.shape[0] == 0:
        raise ValueError("vertices is empty: a mesh needs at least 3 vertices")
    V = _kernel_ready(V, np.float64)
    if not np.isfinite(V).all():  # (the row-wise test below is 15x slower: only on failure)
        bad = np.flatnonzero(~np.isfinite(V).all(axis=1))
        raise ValueError(
            f"vertices contain NaN or infinite coordinates in {bad.size} vertices "
            f"(first at index {bad[0]}); remove or repair them"
        )
    return V


def check_faces(faces, n_vertices: int) -> np.ndarray:
    """Return ``faces`` as a C-contiguous ``(m, 3)`` int64 array of valid vertex indices, or raise.

    Float arrays are accepted only when every value is a whole number.

    Raises
    ------
    TypeError
        non-numeric, boolean, complex or object dtype; float indices that are not whole numbers.
    ValueError
        wrong shape (quads and polygons must be triangulated first), no faces, index out of range.
    """
    F = _as_array(faces, "faces")
    if F.dtype == object:
        raise TypeError(
            "faces has dtype object (ragged rows, e.g. mixed triangles and quads?); "
            "pass an integer (m, 3) array; triangulate polygons first"
        )
    if F.dtype.kind == "c" or F.dtype.kind not in "fiu":
        raise TypeError(f"faces must hold integer vertex indices; got dtype {F.dtype}")
    if F.ndim != 2 or F.shape[1] != 3:
        hint = " — triangulate quads/polygons first" if F.ndim == 2 and F.shape[1] > 3 else ""
        raise ValueError(f"faces must have shape (m, 3); got {F.shape}{hint}")
    if F.shape[0] == 0:
        raise ValueError("faces is empty: a mesh needs at least one triangle")
    if F.dtype.kind == "f":
        if not np.isfinite(F).all() or not np.array_equal(F, np.round(F)):
            raise TypeError(
                "faces has float values that are not whole numbers; pass integer vertex indices"
            )
    elif F.dtype.kind == "u" and F.dtype.itemsize == 8 and F.size and F.max() > 2**62:
        raise ValueError(f"faces has an index {F.max()} that is out of range")
    F = _kernel_ready(F, np.int64)
    lo, hi = int(F.min()), int(F.max())
    if lo < 0:
        where = np.argwhere(F < 0)[0]
        raise ValueError(
            f"faces contains a negative index {lo} (first at face {where[0]}); "
            f"vertex indices must be in [0, {n_vertices - 1}]"
        )
    if hi >= n_vertices:
        where = np.argwhere(F >= n_vertices)[0]
        raise ValueError(
            f"faces contains index {hi} (first out-of-range at face {where[0]}) but there are "
            f"only {n_vertices} vertices; indices must be in [0, {n_vertices - 1}] (0-based)"
        )
    return F


def check_mesh(vertices, faces) -> tuple[np.ndarray, np.ndarray]:
    """Validate a mesh and return ``(V, F)`` as float64 ``(n, 3)`` and int64 ``(m, 3)`` arrays.

    See :func:`check_vertices` and :func:`check_faces` for the errors raised.
    """
    V = check_vertices(vertices)
    F = check_faces(faces, V.shape[0])
    return V, F
