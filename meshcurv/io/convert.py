"""Other libraries' mesh objects and meshio cell blocks -> ``(vertices, faces)`` arrays."""

from __future__ import annotations

import contextlib
import io
import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._validate import check_mesh

#: meshio cell types whose leading nodes are the corners of a triangle or a quad.
_TRIANGLE_TYPES = {"triangle": 3, "triangle6": 3, "triangle7": 3}
_QUAD_TYPES = {"quad": 4, "quad8": 4, "quad9": 4}
_VOLUME_TYPES = {"tetra", "tetra10", "hexahedron", "hexahedron20", "hexahedron27", "wedge",
                 "wedge15", "pyramid", "pyramid13"}  # fmt: skip


class MeshConversionWarning(UserWarning):
    """A mesh was changed while being read: cells triangulated, reduced or skipped."""


class MissingDependencyError(ImportError):
    """An optional dependency (an extra of meshcurv) is needed for this file."""


def require_meshio(what: str):
    """The meshio module, or :class:`MissingDependencyError` naming ``what`` without it."""
    try:
        import meshio
    except ImportError:
        raise MissingDependencyError(
            f"{what} needs the optional package meshio: pip install 'meshcurv[io]' "
            "(or use .npz files, which need only NumPy)"
        ) from None
    return meshio


@contextlib.contextmanager
def silenced(chatter: io.StringIO):
    """Run a third-party reader quietly: its prints into ``chatter``, no warnings, no FP errors."""
    with (
        warnings.catch_warnings(),
        np.errstate(all="ignore"),
        contextlib.redirect_stdout(chatter),
        contextlib.redirect_stderr(chatter),
    ):
        warnings.simplefilter("ignore")  # meshio's binary-STL size probe and the like
        yield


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


def _index_block(data: Any, source: str, ctype: str) -> np.ndarray:
    """A cell block's connectivity as int64, refusing fractional, non-numeric or NaN indices."""
    try:
        block = np.asarray(data)
    except (ValueError, TypeError):  # ragged nested lists
        block = np.asarray(list(data), dtype=object)
    if block.dtype == object:
        return block
    if block.dtype.kind == "f":
        whole = np.isfinite(block) & (block == np.round(block))
        if not whole.all():
            bad = block[~whole].ravel()[0]
            raise TypeError(
                f"{source}: {ctype} cells have indices that are not whole numbers (first "
                f"{bad!r}); vertex indices must be integers"
            )
    elif block.dtype.kind not in "iu":
        raise TypeError(
            f"{source}: {ctype} cells have dtype {block.dtype}; vertex indices must be integers"
        )
    return block.astype(np.int64, copy=False)


def _polygon_rows(block: np.ndarray, source: str, ctype: str) -> list[np.ndarray]:
    """Ragged polygon lists (or 1-D blocks) as a list of ``(1, p)`` int64 rows."""
    rows = []
    for k, cell in enumerate(block if block.ndim else [block]):
        row = _index_block(cell, source, ctype)
        if row.dtype == object or row.ndim != 1:
            raise ValueError(
                f"{source}: {ctype} cell {k} is not a flat list of vertex indices "
                f"(shape {row.shape}); pass one index list per polygon"
            )
        rows.append(row[None, :])
    return rows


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
        if no cell can be used as a surface triangle, or a triangle/quad block is not a 2-D
        array with enough columns.
    TypeError
        if cell indices are not whole numbers.

    Warns
    -----
    MeshConversionWarning
        when quads or polygons were triangulated, higher-order cells reduced to their corners,
        or cells skipped.
    """
    tris: list[np.ndarray] = []
    counts = {"quads": 0, "polygons": 0, "polygon_tris": 0, "higher": 0}
    skipped: dict[str, int] = {}
    for ctype, data in _cell_blocks(cells):
        base = ctype.lower()
        if base in _TRIANGLE_TYPES or base in _QUAD_TYPES:
            block = _index_block(data, source, ctype)
            corners = 3 if base in _TRIANGLE_TYPES else 4
            if block.size == 0:
                continue
            if block.dtype == object or block.ndim != 2 or block.shape[1] < corners:
                raise ValueError(
                    f"{source}: the {ctype} block must be a 2-D array with at least {corners} "
                    f"indices per cell; got shape {block.shape}"
                )
            if base not in ("triangle", "quad"):
                counts["higher"] += block.shape[0]
            if corners == 3:
                tris.append(block[:, :3])
            else:
                counts["quads"] += block.shape[0]
                tris.append(_fan(block[:, :4]))
        elif base == "polygon":
            block = _index_block(data, source, ctype)
            rows = [block] if block.dtype != object and block.ndim == 2 else None
            if rows is None:
                rows = _polygon_rows(block, source, ctype)
            for row in rows:
                if row.shape[0] == 0:
                    continue
                p = row.shape[1]
                if p >= 3:
                    if p == 4:
                        counts["quads"] += row.shape[0]
                    elif p > 4:
                        counts["polygons"] += row.shape[0]
                        counts["polygon_tris"] += row.shape[0] * (p - 2)
                    tris.append(_fan(row))
                else:
                    key = f"{p}-corner polygon"
                    skipped[key] = skipped.get(key, 0) + row.shape[0]
        else:
            n = len(data) if hasattr(data, "__len__") else 1
            if n:
                skipped[ctype] = skipped.get(ctype, 0) + n
    conversion_notes(source, **counts, skipped=skipped, have_triangles=bool(tris))
    return np.ascontiguousarray(np.concatenate(tris, axis=0), dtype=np.int64)


def conversion_notes(
    source: str,
    quads: int = 0,
    polygons: int = 0,
    polygon_tris: int = 0,
    higher: int = 0,
    skipped: Mapping[str, int] | None = None,
    have_triangles: bool = True,
) -> None:
    """Warn about what reading changed; raise if nothing usable as a surface was found.

    Raises
    ------
    ValueError
        if ``have_triangles`` is false (the message lists the cells that were found).

    Warns
    -----
    MeshConversionWarning
        one per kind of change (quads split, polygons fanned, higher-order cells reduced,
        cells skipped).
    """
    skipped = dict(skipped or {})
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
    hint = (
        " (volume cells: extract the boundary surface first)"
        if any(t.lower() in _VOLUME_TYPES for t in skipped)
        else ""
    )
    if skipped and have_triangles:
        listed = ", ".join(f"{n} {t}" for t, n in skipped.items())
        warnings.warn(
            f"{source}: skipped cells that are not surface triangles/polygons: {listed}{hint}",
            MeshConversionWarning,
            stacklevel=3,
        )
    if not have_triangles:
        found = ", ".join(f"{n} {t}" for t, n in skipped.items()) or "no cells at all"
        raise ValueError(
            f"{source} has no triangles, quads or polygons to compute curvature on "
            f"(found: {found}){' — extract the boundary surface first' if hint else ''}"
        )


def polygons_to_triangles(
    sizes: np.ndarray, flat: np.ndarray, source: str = "mesh", skipped=None
) -> np.ndarray:
    """Triangles from polygons given as corner counts and one flat index array, in order.

    Polygon ``k`` has ``sizes[k]`` corners ``flat[o_k : o_k + sizes[k]]``; it becomes the fan
    ``(c_0, c_i, c_{i+1})``, ``i = 1 .. sizes[k] - 2``, at its place in the list (a quad is split
    along its 0-2 diagonal). Every size must be at least 3.

    Warns
    -----
    MeshConversionWarning
        when quads or polygons were triangulated (or ``skipped`` names skipped records).
    """
    sizes = np.asarray(sizes, dtype=np.int64)
    flat = np.asarray(flat, dtype=np.int64)
    n_tris = sizes - 2
    total = int(n_tris.sum()) if sizes.size else 0
    starts = np.cumsum(sizes) - sizes
    if sizes.size and np.all(sizes == 3):
        F = flat.reshape(-1, 3)
    else:
        first = np.repeat(starts, n_tris)
        # i = 1 .. size-2 within each polygon
        local = np.arange(total) - np.repeat(np.cumsum(n_tris) - n_tris, n_tris) + 1
        F = np.column_stack([flat[first], flat[first + local], flat[first + local + 1]])
    conversion_notes(
        source,
        quads=int(np.count_nonzero(sizes == 4)),
        polygons=int(np.count_nonzero(sizes > 4)),
        polygon_tris=int(n_tris[sizes > 4].sum()),
        skipped=skipped,
        have_triangles=total > 0,
    )
    return np.ascontiguousarray(F, dtype=np.int64)


def points_as_3d(points: Any, source: str) -> np.ndarray:
    """A file's points as an array; 2-D points get z = 0 (with a warning), none is an error."""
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
    flat = _index_block(flat, "the PolyData", "faces")
    if flat.dtype == object:
        raise TypeError("the PolyData faces are not a flat integer array")
    flat = flat.ravel()
    if flat.size == 0:
        raise ValueError(
            "the PolyData has no faces (only points or lines?); a surface of triangles is needed"
        )
    if flat.size % 4 == 0 and np.all(flat[::4] == 3):
        return flat.reshape(-1, 4)[:, 1:]
    # walk the [size, i_1 .. i_size] records just far enough to name the sizes; every step
    # moves forward by at least 2 or stops, so a malformed array cannot loop
    pos, sizes = 0, set()
    while pos < flat.size and len(sizes) < 3:
        size = int(flat[pos])
        if size < 1 or pos + size >= flat.size:
            raise ValueError(
                f"the PolyData face array is malformed: the record at position {pos} claims "
                f"{size} corners but {flat.size - pos - 1} values follow (a VTK face array "
                "is [n, i_1 .. i_n, n, ...] with n >= 1)"
            )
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
      triangulated with a :class:`.MeshConversionWarning`, other cells are skipped with one;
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
        V = points_as_3d(mesh.points, name)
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
