"""PLY: a bounded header check of our own, the data read by plyfile (or meshio without it).

:func:`read_header` reads the header line by line up to ``end_header`` and never further than
:data:`MAX_HEADER_BYTES`, so a file whose header is cut off is an error, not an endless read.
It is run before any library sees the file. :func:`read_ply` then reads the elements with
`plyfile <https://github.com/dranjan/python-plyfile>`_, which parses every PLY layout (ASCII,
binary of either byte order, any scalar and list types, any extra properties and elements) and
stops at the end of the data, and turns them into a mesh:

* vertices: the ``x``, ``y``, ``z`` properties of the ``vertex`` element, in file order;
* faces: the ``vertex_indices`` (or ``vertex_index``) list of the ``face`` element, polygons
  fanned from their first corner, followed by the triangles of a ``tristrips`` element (strips
  separated by ``-1``; every second triangle of a strip is flipped to keep the strip's
  orientation; the zero-area link triangles that join strips are left out).

A file with fewer records than its header announces is an error naming both counts.
"""

from __future__ import annotations

import io
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .convert import (
    cells_to_triangles,
    conversion_notes,
    polygons_to_triangles,
    require_meshio,
    silenced,
)

#: Longest header :func:`read_header` reads before giving up (real headers are < 4 KB).
MAX_HEADER_BYTES = 1 << 20

_FORMATS = ("ascii", "binary_little_endian", "binary_big_endian")
_SCALARS = {
    "char",
    "uchar",
    "short",
    "ushort",
    "int",
    "uint",
    "float",
    "double",
    "int8",
    "uint8",
    "int16",
    "uint16",
    "int32",
    "uint32",
    "float32",
    "float64",
}
_INDEX_NAMES = ("vertex_indices", "vertex_index")
#: the line ``end_header`` and its line end (\n, \r\n or \r), not the word inside a comment
_END_HEADER = re.compile(rb"[\r\n](end_header)[ \t]*(\r\n|\n|\r|$)")
_SIZES = {
    "char": 1, "uchar": 1, "int8": 1, "uint8": 1, "short": 2, "ushort": 2, "int16": 2,
    "uint16": 2, "int": 4, "uint": 4, "int32": 4, "uint32": 4, "float": 4, "float32": 4,
    "double": 8, "float64": 8,
}  # fmt: skip


@dataclass
class PlyElement:
    """One ``element`` of a PLY header: its name, count and ``(property, type)`` list."""

    name: str
    count: int
    properties: list[tuple[str, str]] = field(default_factory=list)


@dataclass
class PlyHeader:
    """What a PLY header declares: the format, the elements, and the header's length in bytes."""

    format: str
    elements: list[PlyElement]
    length: int

    def element(self, name: str) -> PlyElement | None:
        """The element called ``name``, or None."""
        return next((e for e in self.elements if e.name == name), None)


def read_header(path: str | Path) -> PlyHeader:
    """Read and check a PLY header, reading at most :data:`MAX_HEADER_BYTES` bytes.

    Raises
    ------
    ValueError
        if the file does not start with ``ply``, the format line is missing or unknown, a line
        is not a ``comment``/``obj_info``/``element``/``property`` line, a count is not a
        non-negative integer, or the file ends (or the limit is reached) before ``end_header``.
    """
    path = Path(path)
    name = path.name
    with open(path, "rb") as fh:
        head = fh.read(MAX_HEADER_BYTES)
    if not head.startswith(b"ply") or head[3:4] not in (b"\n", b"\r", b" ", b"\t", b""):
        raise ValueError(f"{name} is not a PLY file (it does not start with 'ply')")
    found = _END_HEADER.search(head)
    end = found.start(1) if found else -1
    if end < 0:
        where = "1 MB" if len(head) == MAX_HEADER_BYTES else f"{len(head)} bytes"
        raise ValueError(
            f"{name}: the PLY header has no 'end_header' line within {where} "
            "(file cut off inside the header?)"
        )
    length = found.end()
    lines = head[:end].decode("latin-1").replace("\r", "\n").split("\n")
    fmt = None
    elements: list[PlyElement] = []
    for lineno, raw in enumerate(lines[1:], 2):
        words = raw.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue
        key = words[0]

        def bad(problem: str, lineno=lineno, raw=raw) -> ValueError:
            return ValueError(f"{name} header line {lineno}: {problem} ({raw.strip()[:60]!r})")

        if key == "format":
            if len(words) < 3 or words[1] not in _FORMATS:
                raise bad(f"unknown PLY format; expected one of {', '.join(_FORMATS)}")
            fmt = words[1]
        elif key == "element":
            if len(words) != 3 or not words[2].isdigit():
                raise bad("expected 'element NAME COUNT'")
            elements.append(PlyElement(words[1], int(words[2])))
        elif key == "property":
            if not elements:
                raise bad("a property before any element")
            if len(words) == 5 and words[1] == "list":
                if words[2] not in _SCALARS or words[3] not in _SCALARS:
                    raise bad("unknown list type")
                elements[-1].properties.append((words[4], f"list {words[2]} {words[3]}"))
            elif len(words) == 3 and words[1] in _SCALARS:
                elements[-1].properties.append((words[2], words[1]))
            else:
                raise bad("expected 'property TYPE NAME' or 'property list TYPE TYPE NAME'")
        else:
            raise bad("not a PLY header line")
    if fmt is None:
        raise ValueError(f"{name}: the PLY header has no 'format' line")
    header = PlyHeader(fmt, elements, length)
    _check_sizes(header, path.stat().st_size - length, name)
    return header


def _check_sizes(header: PlyHeader, have: int, name: str) -> None:
    """Refuse counts the file is too short to hold, before anything is allocated for them.

    A record takes at least its fixed-size properties (binary; a list at least its count) or
    two characters per property (ASCII: a digit and a separator).
    """
    need = 0
    for e in header.elements:
        if header.format == "ascii":
            per = 2 * len(e.properties)
        else:
            per = sum(_SIZES[t.split()[1] if t.startswith("list") else t] for _, t in e.properties)
        before = need
        need += per * e.count
        if need > have + (header.format == "ascii"):  # ASCII: the last number may end the file
            what = {"vertex": "vertices", "face": "faces"}.get(e.name, f"{e.name} records")
            fixed = header.format != "ascii" and not any(
                t.startswith("list") for _, t in e.properties
            )
            if fixed and per:
                raise ValueError(
                    f"{name}: the header announces {e.count} {what} but the file ends after "
                    f"{max(have - before, 0) // per} (file cut off?)"
                )
            raise ValueError(
                f"{name}: the header announces {e.count} {what}, more than the {have} bytes "
                "after the header can hold (file cut off, or a wrong count in the header?)"
            )


def _index_list_name(element: PlyElement) -> str | None:
    lists = [n for n, t in element.properties if t.startswith("list")]
    for n in _INDEX_NAMES:
        if n in lists:
            return n
    return lists[0] if len(lists) == 1 else None


def check_faces_declared(header: PlyHeader, name: str) -> None:
    """Refuse a header without vertex coordinates or without faces (a point cloud)."""
    faces, strips = header.element("face"), header.element("tristrips")
    if header.element("vertex") is None:
        raise ValueError(f"{name}: the PLY header declares no 'vertex' element")
    missing = {"x", "y", "z"} - {n for n, _ in header.element("vertex").properties}
    if missing:
        raise ValueError(
            f"{name}: the vertex element lacks the propert{'y' if len(missing) == 1 else 'ies'} "
            f"{', '.join(sorted(missing))}"
        )
    usable = [e for e in (faces, strips) if e is not None and e.count > 0]
    if not usable:
        raise ValueError(
            f"{name} has no faces (its header declares no 'face' or 'tristrips' element "
            "with records): a point cloud, not a surface"
        )
    for e in usable:
        if _index_list_name(e) is None:
            raise ValueError(
                f"{name}: the {e.name} element has no 'vertex_indices' list property "
                f"(properties: {', '.join(n for n, _ in e.properties)})"
            )


def strip_triangles(flat: np.ndarray) -> np.ndarray:
    """Triangles of triangle strips written as one index list with ``-1`` between strips.

    Triangle ``i`` of a strip ``s`` is ``(s_i, s_{i+1}, s_{i+2})`` for even ``i`` and
    ``(s_{i+1}, s_i, s_{i+2})`` for odd ``i`` (the strip keeps one orientation); triangles with
    a repeated corner (the links between strips) are dropped.
    """
    flat = np.asarray(flat, dtype=np.int64)
    tris = []
    cuts = np.flatnonzero(flat < 0)
    start = 0
    for stop in [*cuts.tolist(), flat.size]:
        s = flat[start:stop]
        start = stop + 1
        if s.size < 3:
            continue
        t = np.column_stack([s[:-2], s[1:-1], s[2:]])
        t[1::2, :2] = t[1::2, 1::-1]
        tris.append(t)
    if not tris:
        return np.zeros((0, 3), dtype=np.int64)
    T = np.concatenate(tris)
    keep = (T[:, 0] != T[:, 1]) & (T[:, 1] != T[:, 2]) & (T[:, 0] != T[:, 2])
    return T[keep]


def _list_rows(data, name: str) -> tuple[np.ndarray, np.ndarray]:
    """``(sizes, flat)`` of a plyfile list column (object array or fixed-length 2-D array)."""
    col = data[name]
    if col.dtype != object:
        rows = np.asarray(col)
        return np.full(rows.shape[0], rows.shape[1], dtype=np.int64), rows.reshape(-1)
    sizes = np.fromiter(map(len, col), dtype=np.int64, count=len(col))
    flat = np.concatenate(col) if len(col) else np.zeros(0)
    return sizes, flat


def _as_indices(values: np.ndarray, name: str, what: str) -> np.ndarray:
    values = np.asarray(values)
    if values.dtype.kind == "f":
        whole = np.isfinite(values) & (values == np.round(values))
        if not whole.all():
            raise ValueError(
                f"{name}: the {what} list holds a value that is not a vertex index "
                f"({values[~whole][0].item()!r})"
            )
    return values.astype(np.int64)


def read_ply(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read the vertices (file order and count) and triangles of a PLY file with plyfile.

    Raises
    ------
    ValueError
        for a header :func:`read_header` rejects, a file without vertex coordinates or faces,
        fewer records than the header announces (both counts named), or records that do not
        parse.
    ImportError
        if plyfile is not installed.
    """
    import plyfile

    path = Path(path)
    name = path.name
    header = read_header(path)
    check_faces_declared(header, name)
    known = {}
    face = header.element("face")
    if header.format != "ascii" and face is not None and face.count:
        lists = [n for n, t in face.properties if t.startswith("list")]
        n = _first_list_length(path, header, face) if len(lists) == 1 else None
        if n is not None and n >= 3:  # fast path: every face has n corners (plyfile checks)
            known = {"face": {lists[0]: n}}
    ply = None
    for attempt in ([known] if known else []) + [{}]:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                ply = plyfile.PlyData.read(str(path), known_list_len=attempt)
            break
        except plyfile.PlyElementParseError as exc:
            if attempt:
                continue  # polygons of other sizes: read again without the fast path
            if header.format == "ascii" and "expected end-of-line" in str(exc):
                return read_ascii_rows(path, header)  # rows longer than declared (MeshLab)
            raise _element_error(exc, name) from None
        except (plyfile.PlyParseError, ValueError, TypeError, OverflowError, MemoryError) as exc:
            raise ValueError(f"could not read {name} as PLY: {exc}") from None
    vertex = ply["vertex"].data
    V = np.column_stack([np.asarray(vertex[c], dtype=np.float64) for c in "xyz"])
    parts, polygons = [], None
    element_names = {e.name for e in ply.elements}
    if "face" in element_names and ply["face"].count:
        e = header.element("face")
        sizes, flat = _list_rows(ply["face"].data, _index_list_name(e))
        flat = _as_indices(flat, name, "face")
        if sizes.size and sizes.min() < 3:
            k = int(np.argmax(sizes < 3))
            raise ValueError(f"{name}: face {k} has {sizes[k]} corners; a face needs at least 3")
        polygons = polygons_to_triangles(sizes, flat, name)
        parts.append(polygons)
    if "tristrips" in element_names and ply["tristrips"].count:
        e = header.element("tristrips")
        _, flat = _list_rows(ply["tristrips"].data, _index_list_name(e))
        parts.append(strip_triangles(_as_indices(flat, name, "tristrips")))
    F = np.concatenate(parts) if parts else np.zeros((0, 3), dtype=np.int64)
    if F.shape[0] == 0:
        conversion_notes(name, have_triangles=False)
    return V, F


def _first_list_length(path: Path, header: PlyHeader, element: PlyElement) -> int | None:
    """Corner count of the first record of a binary ``element`` (None when it cannot be found).

    Found only when every element before it, and every property before its list, has a fixed
    size; used to let plyfile read all records at once when every face has that many corners.
    """
    offset = header.length
    for e in header.elements:
        if e is element:
            break
        if any(t.startswith("list") for _, t in e.properties):
            return None
        offset += e.count * sum(_SIZES[t] for _, t in e.properties)
    order = "<" if header.format == "binary_little_endian" else ">"
    for _, t in element.properties:
        if t.startswith("list"):
            code = {1: "u1", 2: "u2", 4: "u4"}[_SIZES[t.split()[1]]]
            with open(path, "rb") as fh:
                fh.seek(offset)
                raw = fh.read(_SIZES[t.split()[1]])
            if len(raw) < _SIZES[t.split()[1]]:
                return None
            return int(np.frombuffer(raw, dtype=order + code)[0])
        offset += _SIZES[t]
    return None


def _ascii_record(tokens: list[str], element: PlyElement, where: str):
    """The declared properties of one ASCII record: ``({name: value}, surplus tokens)``."""
    values, k = {}, 0
    try:
        for prop, kind in element.properties:
            if kind.startswith("list"):
                size = int(tokens[k])
                values[prop] = tokens[k + 1 : k + 1 + size]
                if len(values[prop]) < size:
                    raise IndexError
                k += 1 + size
            else:
                values[prop] = tokens[k]
                k += 1
    except (IndexError, ValueError):
        raise ValueError(f"{where}: fewer values than the header declares") from None
    return values, len(tokens) - k


def read_ascii_rows(path: Path, header: PlyHeader) -> tuple[np.ndarray, np.ndarray]:
    """Read an ASCII PLY whose rows carry values beyond the declared properties.

    In ASCII PLY every record is one line, so the declared properties are read from the start
    of each line and the rest is ignored (MeshLab writes such files, and MeshLab and trimesh
    read them). A :class:`~meshcurv.MeshConversionWarning` says how many rows had surplus
    values. Only the vertex coordinates and the face index lists are kept.
    """
    from .convert import MeshConversionWarning

    name = path.name
    with open(path, "rb") as fh:
        fh.seek(header.length)
        lines = (line.split() for line in fh.read().decode("latin-1").splitlines())
        lines = (t for t in lines if t)
        columns, surplus = {}, {}
        for element in header.elements:
            rows, extra = [], 0
            for r in range(element.count):
                tokens = next(lines, None)
                if tokens is None:
                    what = {"vertex": "vertices", "face": "faces"}.get(
                        element.name, f"{element.name} records"
                    )
                    raise ValueError(
                        f"{name}: the header announces {element.count} {what} but the file "
                        f"ends after {r} (file cut off?)"
                    )
                values, more = _ascii_record(tokens, element, f"{name}: {element.name} {r}")
                extra += more > 0
                rows.append(values)
            columns[element.name], surplus[element.name] = rows, extra
    try:
        V = np.array([[float(v[c]) for c in "xyz"] for v in columns.get("vertex", [])])
    except (KeyError, ValueError) as exc:
        raise ValueError(f"could not read {name} as PLY: vertex coordinates ({exc})") from None
    V = V.reshape(-1, 3)
    face = header.element("face")
    index = _index_list_name(face) if face is not None else None
    sizes = np.array([len(f[index]) for f in columns.get("face", [])], dtype=np.int64)
    try:
        flat = [float(i) for f in columns.get("face", []) for i in f[index]]
    except ValueError as exc:
        raise ValueError(f"could not read {name} as PLY: face indices ({exc})") from None
    flat = _as_indices(np.array(flat, dtype=np.float64), name, "face")
    if sizes.size and sizes.min() < 3:
        k = int(np.argmax(sizes < 3))
        raise ValueError(f"{name}: face {k} has {sizes[k]} corners; a face needs at least 3")
    F = polygons_to_triangles(sizes, flat, name) if sizes.size else np.zeros((0, 3), np.int64)
    for element, count in surplus.items():
        if count:
            warnings.warn(
                f"{name}: {count} row(s) of element '{element}' carry more values than the "
                "header declares; the surplus values were ignored",
                MeshConversionWarning,
                stacklevel=2,
            )
    return V, F


def _element_error(exc, name: str) -> ValueError:
    element = getattr(exc, "element", None)
    row = getattr(exc, "row", None)
    msg = str(getattr(exc, "message", exc))
    if element is not None and row is not None and "end-of-file" in msg:
        what = {"vertex": "vertices", "face": "faces"}.get(element.name, f"{element.name} records")
        return ValueError(
            f"{name}: the header announces {element.count} {what} but the file ends after "
            f"{row} (file cut off?)"
        )
    return ValueError(f"could not read {name} as PLY: {exc}")


def read_ply_meshio(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read a PLY file with meshio after :func:`read_header`, checking the header's counts.

    Used when plyfile is not installed. meshio does not read ``tristrips`` elements.
    """
    path = Path(path)
    name = path.name
    header = read_header(path)
    check_faces_declared(header, name)
    meshio = require_meshio(f"reading {name}")
    try:
        with silenced(io.StringIO()):
            mesh = meshio.read(path, file_format="ply")
    except (Exception, SystemExit) as exc:
        raise ValueError(f"could not read {name} as PLY: {exc or type(exc).__name__}") from None
    nv = header.element("vertex").count
    if len(mesh.points) != nv:
        raise ValueError(
            f"{name}: the header announces {nv} vertices but {len(mesh.points)} were read "
            "(file cut off?)"
        )
    face = header.element("face")
    n_cells = sum(len(b.data) for b in mesh.cells if b.type in ("triangle", "quad", "polygon"))
    if face is not None and n_cells != face.count:
        raise ValueError(
            f"{name}: the header announces {face.count} faces but {n_cells} were read "
            "(file cut off?)"
        )
    return np.asarray(mesh.points, dtype=np.float64)[:, :3], cells_to_triangles(mesh.cells, name)
