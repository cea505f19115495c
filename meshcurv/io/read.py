"""Reading mesh files: the file's vertices in the file's order, faces as triangles."""

from __future__ import annotations

import contextlib
import io
import os
import warnings
from pathlib import Path

import numpy as np

from .._validate import check_mesh
from .convert import (
    _points3,
    _require_meshio,
    cells_to_triangles,
)

# --------------------------------------------------------------------------------------------
# Reading
# --------------------------------------------------------------------------------------------


def input_format(path: str | os.PathLike) -> str:
    """Name of the reader for ``path`` (``"npz"`` or a meshio format), chosen by the suffix.

    Raises
    ------
    ValueError
        for a suffix that neither NumPy nor meshio reads.
    MissingDependencyError
        for a mesh format when meshio is not installed.
    """
    name = Path(path).name.lower()
    if name.endswith(".npz"):
        return "npz"
    meshio = _require_meshio(f"reading {Path(path).name}")
    matches = [ext for ext in meshio.extension_to_filetypes if name.endswith(ext)]
    if not matches:
        suffix = Path(path).suffix or "(no suffix)"
        known = " ".join(sorted(set(meshio.extension_to_filetypes) | {".npz"}))
        raise ValueError(f"unknown mesh format {suffix!r} for {path}; known suffixes: {known}")
    return meshio.extension_to_filetypes[max(matches, key=len)][0]


def read_mesh(path: str | os.PathLike, *, weld_stl: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Read a triangle mesh from a file, keeping the file's vertex order and count.

    Parameters
    ----------
    path : str or path-like
        A mesh file in any format meshio reads (OBJ, PLY, OFF, STL, VTK, VTU, Gmsh, ...), or an
        ``.npz`` archive with arrays ``vertices`` and ``faces``.
    weld_stl : bool
        STL only. True (default): facet corners with bit-identical coordinates are one vertex,
        numbered in order of first appearance. False: every facet corner is its own vertex
        (``3 m`` vertices in file order), i.e. an unconnected triangle soup.

    Returns
    -------
    vertices : (n, 3) float64 ndarray
    faces : (m, 3) int64 ndarray

    Raises
    ------
    FileNotFoundError
        if ``path`` does not exist.
    ValueError
        for an unknown suffix, a file the reader rejects, or a mesh without vertices or triangles.
    MissingDependencyError
        if the format needs meshio and it is not installed.

    Warns
    -----
    MeshConversionWarning
        when quads/polygons were triangulated or unusable cells skipped.
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no such file: {path}")
    if path.is_dir():
        raise ValueError(f"{path} is a folder; pass a mesh file")
    fmt = input_format(path)
    if fmt == "npz":
        try:
            data = np.load(path, allow_pickle=False)
        except (OSError, EOFError, ValueError) as exc:
            raise ValueError(
                f"could not read {path} as .npz: not a NumPy archive ({type(exc).__name__})"
            ) from None
        if not isinstance(data, np.lib.npyio.NpzFile):
            raise ValueError(f"{path} holds a single array; an input .npz needs 'vertices' "
                             "and 'faces' (np.savez(path, vertices=V, faces=F))")  # fmt: skip
        with data:
            missing = {"vertices", "faces"} - set(data.files)
            if missing:
                raise ValueError(
                    f"{path} lacks the array(s) {sorted(missing)}; an input .npz needs "
                    f"'vertices' (n, 3) and 'faces' (m, 3) (found: {sorted(data.files)})"
                )
            V, F = data["vertices"], data["faces"]
        if V.ndim == 2 and V.shape[0] == 0:
            raise ValueError(f"{path} is empty: it has no vertices")
        return check_mesh(V, F)
    meshio = _require_meshio(f"reading {path.name}")
    if path.stat().st_size == 0:
        raise ValueError(f"{path} is empty (0 bytes)")
    # meshio.read prints a ReadError and calls sys.exit(1) on a file it cannot parse; its other
    # parsers raise all sorts of exceptions on malformed input. Turn both into one ValueError.
    chatter = io.StringIO()
    try:
        with (
            warnings.catch_warnings(),
            np.errstate(all="ignore"),
            contextlib.redirect_stdout(chatter),
            contextlib.redirect_stderr(chatter),
        ):
            warnings.simplefilter("ignore", RuntimeWarning)  # meshio's binary-STL size probe
            mesh = meshio.read(path, file_format=fmt)
    except (Exception, SystemExit) as exc:
        lines = [ln.strip() for ln in chatter.getvalue().splitlines() if ln.strip()]
        detail = (lines[0] if lines and isinstance(exc, SystemExit) else str(exc)) or type(
            exc
        ).__name__
        raise ValueError(f"could not read {path} as {fmt}: {detail}") from None
    V = _points3(mesh.points, str(path))
    F = cells_to_triangles(mesh.cells, str(path))
    if fmt == "stl" and not weld_stl:
        V = V[F].reshape(-1, 3)
        F = np.arange(V.shape[0], dtype=np.int64).reshape(-1, 3)
    return check_mesh(V, F)
