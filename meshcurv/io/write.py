"""Writing per-vertex fields with the mesh: PLY, VTU/VTK, NPZ, CSV; atomically."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .._validate import check_mesh
from .convert import _require_meshio

#: Output suffix -> format name understood by :func:`write_fields`.
OUTPUT_FORMATS: dict[str, str] = {
    ".ply": "ply",
    ".vtu": "vtu",
    ".vtk": "vtk",
    ".npz": "npz",
    ".csv": "csv",
}

#: Fields of :class:`meshcurv.Curvatures` that are properties rather than stored arrays.
_DERIVED_FIELDS = ("shape_index", "curvedness", "shape_class")


# --------------------------------------------------------------------------------------------
# Writing
# --------------------------------------------------------------------------------------------


def output_format(path: str | os.PathLike) -> str:
    """Name of the writer for ``path`` by its suffix: one of ``ply vtu vtk npz csv``.

    Raises
    ------
    ValueError
        for any other suffix.
    """
    suffix = Path(path).suffix.lower()
    if suffix not in OUTPUT_FORMATS:
        raise ValueError(
            f"unknown output format {suffix or '(no suffix)'!r} for {path}; "
            f"use one of {' '.join(OUTPUT_FORMATS)}"
        )
    return OUTPUT_FORMATS[suffix]


def curvature_fields(curvatures: Any, quantities: Iterable[str] | None = None) -> dict:
    """Per-vertex arrays of a result, by name, optionally restricted to ``quantities``.

    Parameters
    ----------
    curvatures : meshcurv.Curvatures or mapping of str to array
        A result of :func:`meshcurv.compute_curvatures` (its ``as_dict()`` plus the derived
        ``shape_index``, ``curvedness``, ``shape_class`` when principal curvatures exist), or a
        plain dict of arrays.
    quantities : iterable of str, optional
        Names to keep, in this order. Default: all.

    Returns
    -------
    dict of str to ndarray

    Raises
    ------
    ValueError
        for a name that is not available (the message lists those that are).
    """
    if isinstance(curvatures, Mapping):
        fields = dict(curvatures)
    elif hasattr(curvatures, "as_dict"):
        fields = dict(curvatures.as_dict())
        for name in _DERIVED_FIELDS:
            if name not in fields:
                try:
                    value = getattr(curvatures, name, None)
                except (TypeError, ValueError, AttributeError):  # e.g. principal=False
                    value = None
                if value is not None:
                    fields[name] = value
    else:
        raise TypeError(
            f"fields must be a meshcurv.Curvatures or a dict of arrays; got "
            f"{type(curvatures).__name__}"
        )
    fields = {k: np.asarray(v) for k, v in fields.items() if v is not None}
    if quantities is None:
        return fields
    wanted = list(quantities)
    unknown = [q for q in wanted if q not in fields]
    if unknown:
        raise ValueError(
            f"unknown quantit{'y' if len(unknown) == 1 else 'ies'} {', '.join(unknown)}; "
            f"available: {' '.join(fields)}"
        )
    return {q: fields[q] for q in wanted}


def _column_names(name: str, width: int) -> list[str]:
    if width == 3 and name == "normals":
        return ["nx", "ny", "nz"]
    if width == 3:
        return [f"{name}_{c}" for c in "xyz"]
    return [f"{name}_{i}" for i in range(width)]


def _columns(fields: Mapping[str, np.ndarray], bool_to=np.uint8) -> dict[str, np.ndarray]:
    """Split ``(n, k)`` fields into ``k`` 1-D columns; convert booleans to ``bool_to``."""
    out: dict[str, np.ndarray] = {}
    for name, arr in fields.items():
        if arr.dtype == bool and bool_to is not None:
            arr = arr.astype(bool_to)
        if arr.ndim == 1:
            out[name] = np.ascontiguousarray(arr)
        else:
            for j, col in enumerate(_column_names(name, arr.shape[1])):
                out[col] = np.ascontiguousarray(arr[:, j])
    return out


def _check_fields(fields: Mapping[str, np.ndarray], n: int) -> None:
    for name, arr in fields.items():
        if arr.ndim not in (1, 2) or arr.shape[0] != n:
            raise ValueError(
                f"field {name!r} has shape {arr.shape}; per-vertex fields must have shape "
                f"({n},) or ({n}, k) for the {n} vertices"
            )
        if arr.dtype.kind not in "biuf":
            raise TypeError(f"field {name!r} has dtype {arr.dtype}; use numbers or booleans")


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike):
    """Yield a temporary path beside ``path``; rename it to ``path`` if the block succeeds.

    The temporary file is removed when the block raises (or is interrupted), so ``path`` is
    either the complete new file or untouched.

    Raises
    ------
    FileNotFoundError
        if the destination folder does not exist.
    """
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise FileNotFoundError(
            f"cannot write {path}: the folder {parent} does not exist (create it first)"
        )
    if path.is_dir():
        raise IsADirectoryError(f"cannot write {path}: it is a folder; name a file")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=parent)
    except OSError as exc:
        raise type(exc)(exc.errno, f"cannot write {path}: {exc.strerror}") from None
    os.close(fd)
    try:
        yield Path(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600 files; give the usual mode
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _write_csv(tmp: Path, V: np.ndarray, columns: Mapping[str, np.ndarray]) -> None:
    names = ["vertex", "x", "y", "z", *columns]
    cols = [np.arange(V.shape[0]), V[:, 0], V[:, 1], V[:, 2], *columns.values()]
    fmts = ["%d" if c.dtype.kind in "biu" else "%.17g" for c in cols]
    table = np.column_stack([c.astype(np.float64) for c in cols])  # ints < 2**53 stay exact
    with open(tmp, "w", newline="") as fh:
        np.savetxt(fh, table, fmt=fmts, delimiter=",", header=",".join(names), comments="")


def write_fields(
    path: str | os.PathLike,
    vertices: Any,
    faces: Any,
    fields: Any,
    *,
    quantities: Iterable[str] | None = None,
) -> Path:
    """Write a mesh with per-vertex fields; the format follows the suffix of ``path``.

    Parameters
    ----------
    path : str or path-like
        Output file ending in ``.ply``, ``.vtu``, ``.vtk``, ``.npz`` or ``.csv`` (see the module
        documentation for what each contains). Written atomically.
    vertices : (n, 3) array_like
    faces : (m, 3) array_like of int
    fields : meshcurv.Curvatures or mapping of str to array
        Per-vertex arrays of shape ``(n,)`` or ``(n, k)``.
    quantities : iterable of str, optional
        Names of the fields to write (default: all).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ValueError
        for an unknown suffix or quantity, or fields whose length is not the vertex count.
    FileNotFoundError, PermissionError
        if the destination cannot be written.
    MissingDependencyError
        for ``.ply``, ``.vtu``, ``.vtk`` when meshio is not installed.
    """
    path = Path(path)
    fmt = output_format(path)
    V, F = check_mesh(vertices, faces)
    selected = curvature_fields(fields, quantities)
    _check_fields(selected, V.shape[0])
    clash = {"vertices", "faces"} & set(selected) if fmt == "npz" else set()
    clash |= {"x", "y", "z", "vertex"} & set(_columns(selected)) if fmt in ("csv", "ply") else set()
    if clash:
        raise ValueError(f"field name(s) {sorted(clash)} clash with the mesh's own columns")
    meshio = _require_meshio(f"writing {path.name}") if fmt in ("ply", "vtu", "vtk") else None
    with atomic_path(path) as tmp:
        if fmt == "npz":
            with open(tmp, "wb") as fh:  # a file object: np.savez would append ".npz" to a name
                np.savez_compressed(fh, vertices=V, faces=F, **selected)
        elif fmt == "csv":
            _write_csv(tmp, V, _columns(selected))
        else:
            point_data = _columns(selected) if fmt == "ply" else {
                k: (v.astype(np.uint8) if v.dtype == bool else v) for k, v in selected.items()
            }  # fmt: skip
            cells = [("triangle", F.astype(np.int32) if fmt == "ply" else F)]
            mesh = meshio.Mesh(V, cells, point_data=point_data)
            meshio.write(tmp, mesh, file_format=fmt)
    return path
