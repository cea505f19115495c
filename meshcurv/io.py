"""Mesh files in, per-vertex fields out, and arrays from other libraries' mesh objects.

Reading and writing go through `meshio <https://github.com/nschloe/meshio>`_ (the optional
``io`` extra: ``pip install "meshcurv[io]"``), so every format meshio knows (OBJ, PLY, OFF, STL,
VTK/VTU, Gmsh, ...) can be read without a hand-written parser here. Only ``.npz`` is handled
with NumPy alone, both ways, and ``.csv`` output needs nothing but NumPy.

What reading guarantees
-----------------------
* **Vertex order and count are the file's.** Nothing is merged, removed or reordered: vertex
  ``i`` of the result is the ``i``-th vertex record of the file, including duplicates and
  vertices that no face uses. Face order is the file's too (a triangulated polygon's triangles
  take its place in the list).
* **STL has no vertex records**, only three corner coordinates per facet. meshio joins corners
  whose coordinates are bit-for-bit equal (no tolerance) and numbers the joined vertices in the
  order in which they first appear in the facet list; this is what makes the facets a connected
  surface, so it is the default here. ``read_mesh(path, weld_stl=False)`` instead gives the raw
  facet corners: ``3 m`` vertices in file order, face ``f`` = ``(3f, 3f + 1, 3f + 2)`` (a
  triangle soup, in which every vertex is a boundary vertex).
* **Quads and polygons are triangulated** (quads along their 0-2 diagonal, polygons as a fan
  from their first corner), higher-order triangles and quads keep their corner nodes, and cells
  that are not surfaces (points, lines, tetrahedra, ...) are skipped. Each of these is reported
  with a :class:`MeshConversionWarning` saying how many cells were affected.

What writing produces
---------------------
:func:`write_fields` picks the format from the suffix:

========  ==============================================================================
``.ply``  binary PLY; every field is an extra ``vertex`` property (MeshLab, CloudCompare,
          Blender). Vectors are split into components: ``normals`` -> ``nx ny nz`` (the
          names those tools read as normals), any other ``name`` -> ``name_x name_y name_z``.
``.vtu``  VTK XML unstructured grid with point data (ParaView); vectors stay ``(n, 3)``.
``.vtk``  legacy VTK, the same content.
``.npz``  NumPy archive: ``vertices``, ``faces`` and one array per field, dtypes unchanged.
``.csv``  one row per vertex: ``vertex, x, y, z`` then the fields (vectors split as for PLY);
          booleans as 0/1, floats with 17 significant digits (exact round trip), NaN as ``nan``.
========  ==============================================================================

Booleans become ``uint8`` in PLY and VTK (neither has a boolean type). Every file is written to a
temporary file in the destination folder and renamed into place, so an interrupted run never
leaves a truncated file under the final name.
"""

from __future__ import annotations

import contextlib
import io
import os
import tempfile
import warnings
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ._validate import check_mesh

__all__ = [
    "OUTPUT_FORMATS",
    "MeshConversionWarning",
    "MissingDependencyError",
    "curvature_fields",
    "input_format",
    "mesh_arrays",
    "output_format",
    "read_mesh",
    "write_fields",
]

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

#: meshio cell types whose leading nodes are the corners of a triangle or a quad.
_TRIANGLE_TYPES = {"triangle": 3, "triangle6": 3, "triangle7": 3}
_QUAD_TYPES = {"quad": 4, "quad8": 4, "quad9": 4}
_VOLUME_TYPES = {"tetra", "tetra10", "hexahedron", "hexahedron20", "hexahedron27", "wedge",
                 "wedge15", "pyramid", "pyramid13"}  # fmt: skip


class MeshConversionWarning(UserWarning):
    """A mesh was changed while being read: cells triangulated, reduced or skipped."""


class MissingDependencyError(ImportError):
    """An optional dependency (an extra of meshcurv) is needed for this file."""


def _require_meshio(what: str):
    try:
        import meshio
    except ImportError:
        raise MissingDependencyError(
            f"{what} needs the optional package meshio: pip install 'meshcurv[io]' "
            "(or use .npz files, which need only NumPy)"
        ) from None
    return meshio


# --------------------------------------------------------------------------------------------
# Cells -> triangles
# --------------------------------------------------------------------------------------------


def _fan(cells: np.ndarray) -> np.ndarray:
    """Triangulate ``(k, p)`` polygons as fans from corner 0, keeping each polygon's place."""
    p = cells.shape[1]
    if p == 3:
        return cells
    idx = np.array([[0, i, i + 1] for i in range(1, p - 1)])  # (p - 2, 3)
    return cells[:, idx].reshape(-1, 3)


def _cell_blocks(cells: Any) -> list[tuple[str, Any]]:
    """``[(type, data), ...]`` from meshio CellBlocks, ``(type, data)`` pairs or a dict."""
    if isinstance(cells, Mapping):
        return [(str(k), v) for k, v in cells.items()]
    blocks = []
    for block in cells:
        if hasattr(block, "type") and hasattr(block, "data"):
            blocks.append((str(block.type), block.data))
        elif isinstance(block, tuple | list) and len(block) == 2:
            blocks.append((str(block[0]), block[1]))
        else:
            raise TypeError(
                f"cells contains {type(block).__name__!r}; expected meshio CellBlocks or "
                "(cell_type, array) pairs"
            )
    return blocks


def cells_to_triangles(cells: Any, source: str = "mesh") -> np.ndarray:
    """Turn meshio-style cells into an ``(m, 3)`` triangle array, in cell order.

    Parameters
    ----------
    cells : list of meshio CellBlock, list of (type, array) pairs, or dict {type: array}
        The cells of a mesh.
    source : str
        Name used in warnings and errors (a file name, or "mesh").

    Returns
    -------
    (m, 3) int64 ndarray

    Raises
    ------
    ValueError
        if no cell can be used as a surface triangle.

    Warns
    -----
    MeshConversionWarning
        when quads or polygons were triangulated, higher-order cells reduced to their corners,
        or cells skipped.
    """
    tris: list[np.ndarray] = []
    quads = polygons = polygon_tris = higher = 0
    skipped: dict[str, int] = {}
    for ctype, data in _cell_blocks(cells):
        base = ctype.lower()
        if base in _TRIANGLE_TYPES or base in _QUAD_TYPES or base == "polygon":
            rows = [np.asarray(data, dtype=np.int64)]
            if rows[0].dtype == object or rows[0].ndim != 2:  # ragged polygon lists
                rows = [np.asarray(r, dtype=np.int64)[None, :] for r in data]
            for block in rows:
                if block.shape[0] == 0:
                    continue
                if base in _TRIANGLE_TYPES:
                    higher += block.shape[0] if base != "triangle" else 0
                    tris.append(block[:, :3])
                elif base in _QUAD_TYPES:
                    higher += block.shape[0] if base != "quad" else 0
                    quads += block.shape[0]
                    tris.append(_fan(block[:, :4]))
                elif block.shape[1] >= 3:
                    if block.shape[1] == 4:
                        quads += block.shape[0]
                    elif block.shape[1] > 4:
                        polygons += block.shape[0]
                        polygon_tris += block.shape[0] * (block.shape[1] - 2)
                    tris.append(_fan(block))
                else:
                    skipped[f"{block.shape[1]}-corner polygon"] = (
                        skipped.get(f"{block.shape[1]}-corner polygon", 0) + block.shape[0]
                    )
        else:
            n = len(data)
            if n:
                skipped[ctype] = skipped.get(ctype, 0) + n
    if quads:
        warnings.warn(
            f"{source}: triangulated {quads} quad(s) into {2 * quads} triangles "
            "(split along the 0-2 diagonal)",
            MeshConversionWarning,
            stacklevel=3,
        )
    if polygons:
        warnings.warn(
            f"{source}: triangulated {polygons} polygon(s) with more than 4 corners into "
            f"{polygon_tris} triangles (fan from each polygon's first corner; exact for "
            "convex polygons)",
            MeshConversionWarning,
            stacklevel=3,
        )
    if higher:
        warnings.warn(
            f"{source}: {higher} higher-order cell(s) reduced to their corner nodes",
            MeshConversionWarning,
            stacklevel=3,
        )
    if skipped:
        listed = ", ".join(f"{n} {t}" for t, n in skipped.items())
        hint = (
            " (volume cells: extract the boundary surface first)"
            if any(t.lower() in _VOLUME_TYPES for t in skipped)
            else ""
        )
        if tris:
            warnings.warn(
                f"{source}: skipped cells that are not surface triangles/polygons: {listed}{hint}",
                MeshConversionWarning,
                stacklevel=3,
            )
    if not tris:
        found = ", ".join(f"{n} {t}" for t, n in skipped.items()) or "no cells at all"
        raise ValueError(
            f"{source} has no triangles, quads or polygons to compute curvature on "
            f"(found: {found}){' — extract the boundary surface first' if skipped and hint else ''}"
        )
    return np.ascontiguousarray(np.concatenate(tris, axis=0), dtype=np.int64)


def _points3(points: Any, source: str) -> np.ndarray:
    P = np.asarray(points)
    if P.ndim == 2 and P.shape[1] == 2:
        warnings.warn(f"{source}: points are 2-D; using z = 0", MeshConversionWarning, stacklevel=3)
        P = np.column_stack([P, np.zeros(P.shape[0], dtype=P.dtype)])
    if P.ndim == 2 and P.shape[0] == 0:
        raise ValueError(f"{source} is empty: it has no vertices")
    return P


# --------------------------------------------------------------------------------------------
# Duck-typed mesh objects
# --------------------------------------------------------------------------------------------


def _pyvista_faces(flat: Any) -> np.ndarray:
    """Triangles from a VTK flat face array ``[3, a, b, c, 3, d, e, f, ...]``."""
    flat = np.asarray(flat, dtype=np.int64).ravel()
    if flat.size == 0:
        raise ValueError(
            "the PolyData has no faces (only points or lines?); a surface of triangles is needed"
        )
    if flat.size % 4 == 0 and np.all(flat[::4] == 3):
        return flat.reshape(-1, 4)[:, 1:]
    pos, sizes = 0, set()
    while pos < flat.size and len(sizes) < 3:  # only walks far enough to name the sizes
        size = int(flat[pos])
        sizes.add(size)
        pos += size + 1
    raise ValueError(
        "the PolyData is not all triangles (it has faces with "
        f"{', '.join(str(s) for s in sorted(sizes))} corners); call mesh.triangulate() first"
    )


def mesh_arrays(mesh: Any) -> tuple[np.ndarray, np.ndarray]:
    """Extract ``(vertices, faces)`` from a mesh object of another library, without importing it.

    Recognised by their attributes (checked in this order):

    * ``vertices`` and ``faces`` — trimesh ``Trimesh`` (and anything shaped like it);
    * ``vertices`` and ``triangles`` — Open3D ``TriangleMesh``;
    * ``points`` and ``cells`` — meshio ``Mesh``: triangle cells are used, quads and polygons are
      triangulated with a :class:`MeshConversionWarning`, other cells are skipped with one;
    * ``points`` and ``faces`` — pyvista ``PolyData`` with the flat VTK face array
      ``[3, a, b, c, 3, ...]``; it must be all triangles (``mesh.triangulate()``).

    Parameters
    ----------
    mesh : object
        The mesh object.

    Returns
    -------
    vertices : (n, 3) float64 ndarray
    faces : (m, 3) int64 ndarray
        Validated copies; vertex order and count are the object's.

    Raises
    ------
    TypeError
        if ``mesh`` has none of these attribute pairs.
    ValueError
        if its faces cannot be used (no triangles, a non-triangulated PolyData, bad indices).
    """
    name = type(mesh).__name__
    if isinstance(mesh, np.ndarray | list | tuple):
        raise TypeError(
            f"got a {name} of vertices but no faces: pass both, compute_curvatures(vertices, "
            "faces), or a mesh object with vertices/faces, points/cells or points/faces"
        )
    if hasattr(mesh, "vertices") and hasattr(mesh, "faces"):
        V, F = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    elif hasattr(mesh, "vertices") and hasattr(mesh, "triangles"):
        V, F = np.asarray(mesh.vertices), np.asarray(mesh.triangles)
    elif hasattr(mesh, "points") and hasattr(mesh, "cells"):
        if isinstance(mesh.cells, np.ndarray):
            raise ValueError(
                f"{name} has a flat VTK cell array (a pyvista UnstructuredGrid?); convert it with "
                "mesh.extract_surface().triangulate() and pass that PolyData"
            )
        V = _points3(mesh.points, name)
        F = cells_to_triangles(mesh.cells, name)
    elif hasattr(mesh, "points") and hasattr(mesh, "faces"):
        V = np.asarray(mesh.points)
        F = _pyvista_faces(mesh.faces)
    else:
        raise TypeError(
            f"cannot get a triangle mesh from a {name}: expected an object with "
            "vertices/faces (trimesh), points/cells (meshio) or points/faces (pyvista), "
            "or pass the arrays: compute_curvatures(vertices, faces)"
        )
    return check_mesh(V, F)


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
