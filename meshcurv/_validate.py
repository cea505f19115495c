"""Input checks: turn what the caller passed into the arrays the kernels expect, or say why not.

:func:`check_mesh` is called by every public function before any kernel runs. Every error is a
``TypeError`` (wrong kind of value) or ``ValueError`` (right kind, wrong content) whose message
names the argument, the problem and the fix.

What comes out is C-contiguous, writable, native-endian float64 ``(n, 3)`` vertices and a
*fresh* int64 ``(m, 3)`` face array that shares no memory with the caller's input (vertices that
already are a writable C float64 array are used as they are: no kernel writes to them and no
result keeps them; this saves a copy of the largest input). So

* the caller's arrays are never modified, and later changes to them do not leak into a cached
  adjacency;
* read-only, non-contiguous, big-endian, float32 and int32 inputs all work, and every kernel is
  compiled for exactly one argument type (a read-only or non-contiguous array would make Numba
  compile, and cache, a second specialisation).
"""

from __future__ import annotations

import os

import numpy as np

from .config import MAX_ABS_COORDINATE, MIN_EXTENT


def _as_array(value, name: str) -> np.ndarray:
    if value is None:
        raise TypeError(f"{name} is None; pass a ({'n' if name == 'vertices' else 'm'}, 3) array")
    if isinstance(value, np.ndarray):
        return value
    try:
        return np.asarray(value)
    except (ValueError, TypeError) as exc:  # ragged nested lists
        raise ValueError(
            f"{name} could not be read as a rectangular array ({exc}); "
            f"pass a (k, 3) array or a list of equal-length rows"
            + ("; triangulate polygons first" if name == "faces" else "")
        ) from None


def _fresh(converted: np.ndarray, original) -> np.ndarray:
    """``converted`` itself when it is a new, owned, writable C array; otherwise a copy of it."""
    if (
        converted is original
        or not converted.flags.owndata
        or not converted.flags.writeable
        or not converted.flags.c_contiguous
    ):
        return np.array(converted, order="C", copy=True)
    return converted


def _check_kind(A: np.ndarray, name: str, what: str) -> None:
    """Reject object, complex, boolean and non-numeric dtypes with a TypeError."""
    if A.dtype == object:
        raise TypeError(
            f"{name} has dtype object (ragged rows or mixed types?); pass a numeric {what} "
            f"array, e.g. np.asarray({name}, dtype={'float' if name == 'vertices' else 'int'})"
            + ("; triangulate polygons first" if name == "faces" else "")
        )
    if A.dtype.kind == "c":
        raise TypeError(f"{name} has a complex dtype ({A.dtype}); pass real numbers")
    if A.dtype.kind == "b":
        raise TypeError(f"{name} has a boolean dtype; pass {what} numbers")
    if A.dtype.kind not in "fiu":
        if name == "faces":
            raise TypeError(
                f"faces must hold integer vertex indices; got dtype {A.dtype}; "
                "convert it with np.asarray(faces, dtype=np.int64)"
            )
        raise TypeError(
            f"{name} must hold real numbers (float or integer); got dtype {A.dtype}; "
            f"convert it with np.asarray({name}, dtype=float)"
        )


def check_vertices(vertices) -> np.ndarray:
    """Return ``vertices`` as a writable C-contiguous ``(n, 3)`` float64 array, or raise.

    The input itself is returned when it already is one (meshcurv never writes to it);
    anything else is converted into a new array.

    Raises
    ------
    TypeError
        None; object (ragged), complex, boolean or non-numeric dtype.
    ValueError
        No vertices; wrong shape; NaN or infinite coordinates; ``|coordinate|`` above
        :data:`MAX_ABS_COORDINATE`; a mesh smaller than :data:`MIN_EXTENT` across.
    """
    V = _as_array(vertices, "vertices")
    _check_kind(V, "vertices", "(n, 3) float")
    if V.size == 0:
        raise ValueError(
            f"vertices is empty (shape {V.shape}): a mesh needs vertex positions; "
            "pass an (n, 3) array with n >= 1"
        )
    if V.ndim != 2:
        hint = ""
        if V.ndim == 1 and V.size % 3 == 0:
            hint = "; a flat coordinate list can be reshaped with vertices.reshape(-1, 3)"
        elif V.ndim > 2:
            hint = "; pass one mesh at a time (one (n, 3) array per call)"
        raise ValueError(f"vertices must have shape (n, 3) (2-D); got {V.shape}{hint}")
    if V.shape[1] != 3:
        hint = ""
        if V.shape[1] == 2:
            hint = "; for planar points add a zero z column: np.column_stack([V, np.zeros(len(V))])"
        elif V.shape[1] == 4:
            hint = "; homogeneous coordinates? divide by the 4th column and drop it"
        raise ValueError(f"vertices must have shape (n, 3) (x, y, z columns); got {V.shape}{hint}")
    # Not copied when already a writable C float64 array: no kernel writes to the vertices and
    # nothing keeps them (faces are always copied: a MeshAdjacency keeps its faces). Read-only
    # arrays are copied, since Numba would compile a second specialisation for them.
    V = np.ascontiguousarray(V, dtype=np.float64)
    if not V.flags.writeable:
        V = V.copy()
    if not np.isfinite(V).all():  # whole-array reductions first: row-wise ones are slow
        bad = np.flatnonzero(~np.isfinite(V).all(axis=1))
        raise ValueError(
            f"vertices contain NaN or infinite coordinates in {bad.size} vertices "
            f"(first at index {bad[0]}: {V[bad[0]].tolist()}); remove or repair them "
            "(values too large for float64 also become infinite)"
        )
    largest = max(float(V.max()), -float(V.min()))
    if largest > MAX_ABS_COORDINATE:
        bad = np.flatnonzero(np.abs(V).max(axis=1) > MAX_ABS_COORDINATE)
        raise ValueError(
            f"vertices have coordinates up to {largest:.3g} in {bad.size} vertices (first "
            f"at index {bad[0]}); meshcurv accepts |coordinate| <= {MAX_ABS_COORDINATE:.0e} so "
            "that squared areas stay inside float64; divide the vertices by a scale s first "
            "(K scales by s^2, H and k by s)"
        )
    # coordinates of size x are spaced by ~2e-16 x, so only a mesh with all |x| tiny can be tiny
    if largest < 1e16 * MIN_EXTENT:
        extent = float((V.max(axis=0) - V.min(axis=0)).max())
        if 0.0 < extent < MIN_EXTENT:
            raise ValueError(
                f"vertices span only {extent:.3g}; meshcurv needs a mesh at least "
                f"{MIN_EXTENT:.0e} across (smaller squared lengths underflow float64); multiply "
                "the vertices by a scale s first (K scales by 1/s^2, H and k by 1/s)"
            )
    return V


def check_faces(faces, n_vertices: int) -> np.ndarray:
    """Return ``faces`` as a fresh C-contiguous ``(m, 3)`` int64 array of valid indices, or raise.

    Float arrays are accepted only when every value is a whole number.

    Raises
    ------
    TypeError
        None; object (ragged), complex, boolean or non-numeric dtype; float values that are not
        whole numbers (including NaN and inf).
    ValueError
        No faces; wrong shape (quads and polygons must be triangulated first); faces but no
        vertices; an index that is negative or not below ``n_vertices``.
    """
    F = _as_array(faces, "faces")
    _check_kind(F, "faces", "(m, 3) integer")
    if F.ndim == 2 and F.shape[0] > 0 and F.shape[1] == 0:
        raise ValueError(
            f"faces has {F.shape[0]} rows but no columns, so it references no vertices; "
            "pass an (m, 3) array of vertex indices"
        )
    if F.size == 0:
        raise ValueError(
            f"faces is empty (shape {F.shape}): a mesh needs at least one triangle; "
            "pass an (m, 3) array of vertex indices"
        )
    if F.ndim != 2:
        hint = ""
        if F.ndim == 1 and F.size % 3 == 0:
            hint = "; a flat index list can be reshaped with faces.reshape(-1, 3)"
        raise ValueError(f"faces must have shape (m, 3) (2-D); got {F.shape}{hint}")
    if F.shape[1] != 3:
        if F.shape[1] > 3:
            hint = f" — these are {F.shape[1]}-gons (quads/polygons): triangulate them first"
        elif F.shape[1] == 2:
            hint = " — these look like edges; pass triangles (three vertex indices per face)"
        else:
            hint = "; pass three vertex indices per face"
        raise ValueError(f"faces must have shape (m, 3); got {F.shape}{hint}")
    if n_vertices <= 0:
        raise ValueError(
            "faces reference vertices but there are no vertices; pass the vertex array the "
            "faces index into"
        )
    if F.dtype.kind == "f":
        whole = np.isfinite(F) & (F == np.round(F))
        if not whole.all():
            where = np.argwhere(~whole)[0]
            raise TypeError(
                f"faces has float values that are not whole numbers (first {F[tuple(where)]!r} "
                f"at face {where[0]}); pass integer vertex indices"
            )
    lo, hi = F.min(), F.max()  # in the input dtype: nothing overflows before the range check
    if lo < 0:
        where = np.argwhere(F < 0)[0]
        raise ValueError(
            f"faces contains a negative index {_index_text(lo)} (first at face {where[0]}); "
            f"vertex indices must be in [0, {n_vertices - 1}] (negative indices are not "
            "allowed, not even Python-style from the end)"
        )
    if hi >= n_vertices:
        where = np.argwhere(F >= n_vertices)[0]
        hint = ""
        if int(hi) == n_vertices and int(lo) >= 1:
            hint = "; the indices look 1-based (as in OBJ files): subtract 1"
        raise ValueError(
            f"faces contains index {_index_text(hi)} (first out-of-range at face {where[0]}) "
            f"but there are only {n_vertices} vertices; indices must be in "
            f"[0, {n_vertices - 1}]{hint}"
        )
    return _fresh(np.ascontiguousarray(F, dtype=np.int64), faces)


def _index_text(value) -> str:
    """An index for a message: integers exactly, huge floats as ``1e+300`` (not 301 digits)."""
    if isinstance(value, (int, np.integer)) or abs(float(value)) < 1e15:
        return str(int(value))
    return f"{float(value):.3g}"


def check_mesh(vertices, faces) -> tuple[np.ndarray, np.ndarray]:
    """The arrays every function here computes with: ``(V, F)``, float64 and int64, validated.

    Raises the same ``ValueError``/``TypeError`` as :func:`meshcurv.compute_curvatures` for a
    bad mesh (shape, dtype, index range, non-finite or out-of-range coordinates). ``V`` is the
    input itself when it already is a C-contiguous native float64 array; ``F`` is always a new
    array.

    Examples
    --------
    >>> V, F = check_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    >>> V.dtype, F.dtype
    (dtype('float64'), dtype('int64'))
    """
    V = check_vertices(vertices)
    F = check_faces(faces, V.shape[0])
    return V, F


def available_memory() -> int | None:
    """Bytes of memory this process could still allocate (Linux ``MemAvailable``), or None.

    Used to refuse, before any work, a request whose declared size cannot fit (a flow history,
    a compressed member of a file) rather than run until the system kills the process.
    """
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return None


def check_fits_in_memory(n_bytes: int, what: str, fix: str) -> None:
    """Raise ``MemoryError`` naming ``what`` and ``fix`` when ``n_bytes`` exceed the free memory."""
    free = available_memory()
    if free is not None and n_bytes > free:
        raise MemoryError(
            f"{what} needs {n_bytes / 2**30:.3g} GiB, more than the {free / 2**30:.3g} GiB of "
            f"memory available; {fix}"
        )
