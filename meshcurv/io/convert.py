"""Other libraries' mesh objects and meshio cell blocks -> ``(vertices, faces)`` arrays."""

from __future__ import annotations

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
