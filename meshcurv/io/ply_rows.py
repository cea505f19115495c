"""The vertex and triangle rows of a binary PLY file, read block by block from a memory map.

For meshes too large to load at once (:mod:`meshcurv.scale.chunked` reads its inputs in row
blocks): :func:`binary_ply_rows` maps the vertex and face records of a binary PLY file and
returns two array-like objects with ``shape``, ``dtype`` and slicing, so a block of rows costs
the memory of that block only. The file must be binary (either byte order), every element
before ``face`` must have fixed-size records, and every face must be a triangle (one list of
three indices; other fixed-size properties are skipped). A valid file of another layout raises
:class:`UnsupportedPlyLayout` (a ``ValueError``) that says so; read such files whole with
:func:`meshcurv.read_mesh`.

:func:`read_ply_native` reads a whole PLY file without plyfile: ASCII files (any polygons) and
binary triangle meshes (what meshcurv, MeshLab and most scanners write), so a base install
reads the files ``meshcurv sample`` and ``meshcurv compute`` write. Other layouts (binary
polygons, triangle strips) raise :class:`UnsupportedPlyLayout`; plyfile reads those.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .ply import check_faces_declared, read_ascii_rows, read_header

__all__ = ["PlyRows", "UnsupportedPlyLayout", "binary_ply_rows", "read_ply_native"]


class UnsupportedPlyLayout(ValueError):
    """A valid PLY file whose layout this module does not read (plyfile reads every layout)."""


_CODES = {
    "char": "i1", "uchar": "u1", "int8": "i1", "uint8": "u1", "short": "i2", "ushort": "u2",
    "int16": "i2", "uint16": "u2", "int": "i4", "uint": "u4", "int32": "i4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}  # fmt: skip

#: Rows per block when checking that every face is a triangle.
CHECK_ROWS = 1 << 20


class PlyRows:
    """``(count, 3)`` rows of a memory-mapped PLY element: vertex positions or triangle corners.

    Slicing (``rows[start:stop]``) returns a float64 (positions) or int64 (indices) array of
    that block; nothing else of the file is read.
    """

    def __init__(self, records: np.memmap, columns: tuple[str, ...], dtype, name: str):
        self._records = records
        self._columns = columns
        self.dtype = np.dtype(dtype)
        self.shape = (int(records.shape[0]), 3)
        self.name = name

    def __len__(self) -> int:
        return self.shape[0]

    def __getitem__(self, key) -> np.ndarray:
        block = self._records[key]
        if len(self._columns) == 1:  # the three indices of a face list
            return np.asarray(block[self._columns[0]], dtype=self.dtype).reshape(-1, 3)
        return np.column_stack([np.asarray(block[c], dtype=self.dtype) for c in self._columns])

    def __array__(self, dtype=None, copy=None):
        out = self[:]
        return out if dtype is None else out.astype(dtype)


def _record_dtype(properties, order: str, name: str, element: str) -> np.dtype:
    fields = []
    for prop, kind in properties:
        if kind.startswith("list"):
            _, count, item = kind.split()
            fields += [(f"{prop}__count", order + _CODES[count]), (prop, order + _CODES[item], 3)]
        else:
            fields.append((prop, order + _CODES[kind]))
    return np.dtype(fields)


def binary_ply_rows(path: str | Path) -> tuple[PlyRows, PlyRows]:
    """Memory-map the vertices and triangles of a binary PLY file (see the module docstring).

    Returns
    -------
    vertices : PlyRows
        ``(n, 3)`` float64 rows of ``x, y, z``.
    faces : PlyRows
        ``(m, 3)`` int64 rows of vertex indices.

    Raises
    ------
    ValueError
        for an ASCII file, an element with lists before the faces, a face element with other
        than one index list, a face that is not a triangle (its index named), or vertices
        without ``x, y, z``.
    """
    path = Path(path)
    name = path.name
    header = read_header(path)
    if header.format == "ascii":
        raise UnsupportedPlyLayout(
            f"{name} is an ASCII PLY file; only binary PLY files can be mapped"
        )
    order = "<" if header.format == "binary_little_endian" else ">"
    offset = header.length
    size = path.stat().st_size
    maps = {}
    for element in header.elements:
        lists = [p for p, kind in element.properties if kind.startswith("list")]
        if element.name == "face":
            if len(lists) != 1:
                raise UnsupportedPlyLayout(
                    f"{name}: the face element must have exactly one index list"
                )
        elif lists:
            raise UnsupportedPlyLayout(
                f"{name}: element {element.name!r} has list properties before the faces, so "
                "its records have no fixed size; read the file whole with meshcurv.read_mesh"
            )
        dtype = _record_dtype(element.properties, order, name, element.name)
        have = max(size - offset, 0) // dtype.itemsize
        if element.name in ("vertex", "face") and element.count > have:
            what = "vertices" if element.name == "vertex" else "faces"
            raise ValueError(
                f"{name}: the header announces {element.count} {what} but the file ends "
                f"after {have} (file cut off?)"
            )
        if element.name in ("vertex", "face") and element.count:
            maps[element.name] = np.memmap(
                path, dtype=dtype, mode="r", offset=offset, shape=(element.count,)
            )
        if element.name == "face":
            break
        offset += element.count * dtype.itemsize
    vertex = header.element("vertex")
    if vertex is None or not {"x", "y", "z"} <= {p for p, _ in vertex.properties}:
        raise ValueError(f"{name}: no vertex element with x, y, z")
    if "vertex" not in maps or "face" not in maps:
        raise UnsupportedPlyLayout(f"{name}: no vertices before the faces to map")
    face = header.element("face")
    index = next(p for p, kind in face.properties if kind.startswith("list"))
    counts = maps["face"][f"{index}__count"]
    for start in range(0, counts.shape[0], CHECK_ROWS):
        block = np.asarray(counts[start : start + CHECK_ROWS])
        bad = np.flatnonzero(block != 3)
        if bad.size:
            k, corners = start + int(bad[0]), int(block[bad[0]])
            if corners < 3:
                raise ValueError(f"{name}: face {k} has {corners} corners; a face needs at least 3")
            raise UnsupportedPlyLayout(
                f"{name}: face {k} has {corners} corners; only triangle meshes can be mapped "
                "(read the file whole with meshcurv.read_mesh)"
            )
    return (
        PlyRows(maps["vertex"], ("x", "y", "z"), np.float64, "vertices"),
        PlyRows(maps["face"], (index,), np.int64, "faces"),
    )


def read_ply_native(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read the vertices and triangles of an ASCII PLY file or a binary PLY triangle mesh.

    The same mesh as :func:`meshcurv.io.ply.read_ply` (plyfile) gives, with the same checks of
    the header and the counts, for the layouts it reads.

    Raises
    ------
    UnsupportedPlyLayout
        for triangle strips, and binary files with polygons, several lists in the face element
        or lists before it (plyfile reads them).
    ValueError
        for a malformed file: the header, the counts, a face of fewer than 3 corners.
    """
    path = Path(path)
    header = read_header(path)
    check_faces_declared(header, path.name)
    strips = header.element("tristrips")
    if strips is not None and strips.count:
        raise UnsupportedPlyLayout(f"{path.name} holds triangle strips")
    if header.format == "ascii":
        return read_ascii_rows(path, header)
    vertices, faces = binary_ply_rows(path)
    return vertices[:], faces[:]
