"""Wavefront OBJ reader: ``v`` records in file order, ``f`` records as triangles.

Only geometry is read: vertex positions (``v x y z [w]`` and ``v x y z r g b`` both give
``x y z``) and faces. A face corner may be written ``v``, ``v/vt``, ``v//vn`` or ``v/vt/vn``; only
``v`` is used, so texture and normal records (``vt``, ``vn``) may come in any number. Indices are
1-based, or relative when negative (``-1`` is the last vertex defined above the face). Index 0
does not exist in OBJ and is an error. Polygons are fanned from their first corner. Points
(``p``) and polylines (``l``) are skipped with a note; every other record (``o``, ``g``, ``s``,
``usemtl``, ``mtllib``, ``vp``, comments ...) is passed over.

The parse is one pass over the lines, so it ends on any input; numbers are converted with NumPy
in bulk and an error names the first bad line.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ._text import parse_rows, take_columns
from .convert import polygons_to_triangles

_CORNER_TAIL = re.compile(rb"/[^\s]*")


def _count_records(data: bytes, key: bytes) -> int:
    """Number of lines starting with ``key`` and a space or tab."""
    n = data.count(b"\n" + key + b" ") + data.count(b"\n" + key + b"\t")
    return n + (data.startswith(key + b" ") or data.startswith(key + b"\t"))


def _fail(path: Path, lineno: int, line: bytes, problem: str) -> ValueError:
    text = line.decode("latin-1").strip()
    if len(text) > 60:
        text = text[:57] + "..."
    return ValueError(f"{path.name} line {lineno}: {problem} ({text!r})")


def _bad_number_line(path, lines, linenos, kind, column_slice) -> ValueError:
    """Find the first record whose numbers do not parse (slow path, errors only)."""
    cast = float if kind == "v" else int
    for line, lineno in zip(lines, linenos, strict=True):
        fields = line.split()[column_slice]
        try:
            for tok in fields:
                value = cast(_CORNER_TAIL.sub(b"", tok) if kind == "f" else tok)
                if kind == "f" and abs(value) >= 2**62:
                    return _fail(path, lineno, line, "a vertex index too large for any mesh")
        except ValueError:
            what = (
                "a coordinate that is not a number"
                if kind == "v"
                else ("a vertex index that is not an integer")
            )
            return _fail(path, lineno, line, what)
    return ValueError(f"{path.name}: could not parse the {kind} records")


def read_obj(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read the vertices (file order and count) and triangles of an OBJ file.

    Returns
    -------
    vertices : (n, 3) float64 ndarray
    faces : (m, 3) int64 ndarray
        0-based; polygons fanned in place (see :func:`meshcurv.io.convert.polygons_to_triangles`).

    Raises
    ------
    ValueError
        naming the line, for a coordinate or index that is not a number, a face with fewer than
        3 corners, index 0, an index beyond the vertices, or a file with no vertices or faces.
    """
    path = Path(path)
    data = path.read_bytes()
    if b"\0" in data:
        raise ValueError(f"{path.name} is not an OBJ text file (it contains NUL bytes)")
    data = data.removeprefix(b"\xef\xbb\xbf")  # a UTF-8 byte-order mark
    data = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n").replace(b"\\\n", b" ")
    fast = _read_fast(data)
    if fast is not None:
        V, sizes, flat, skipped = fast
        return V, polygons_to_triangles(sizes, flat, path.name, skipped=skipped)
    return _read_slow(path, data)


def _read_fast(data: bytes):
    """The common case in bulk: every number parses, indices positive and in range.

    Returns None for anything else (comments after records, relative indices, any error), and
    :func:`_read_slow` then reads the file line by line and names the line of an error.
    """
    lines = data.split(b"\n")
    v_rows = [ln[2:] for ln in lines if ln.startswith((b"v ", b"v\t"))]
    f_rows = [ln[2:] for ln in lines if ln.startswith((b"f ", b"f\t"))]
    if not v_rows or not f_rows:
        return None
    parsed = parse_rows(v_rows, integer=False, sentinel=b" nan ")
    if parsed is None or parsed[2].min() < 3:
        return None
    V = take_columns(parsed[0], parsed[1], 0, 3)
    faces = b"\n".join(f_rows)
    if b"-" in faces:
        return None
    if b"/" in faces:
        faces = _CORNER_TAIL.sub(b"", faces)
    parsed = parse_rows(faces.split(b"\n"), integer=True, sentinel=b" 0 ")
    if parsed is None:
        return None
    values, _, sizes = parsed
    if sizes.min() < 3:
        return None
    flat = values[values != 0] - 1
    if flat.size and (flat.min() < 0 or flat.max() >= len(V)):
        return None
    skipped = {"line": _count_records(data, b"l"), "point": _count_records(data, b"p")}
    return V, sizes, flat, {k: n for k, n in skipped.items() if n}


def _read_slow(path: Path, data: bytes):
    """Line by line, with the line number of the first bad record in the error."""
    v_lines: list[bytes] = []
    v_nos: list[int] = []
    f_lines: list[bytes] = []
    f_nos: list[int] = []
    f_seen: list[int] = []  # vertices defined above each face (for relative indices)
    n_lines = n_points = 0
    for lineno, line in enumerate(data.split(b"\n"), 1):
        if len(line) < 2:
            continue
        head = line[:2]
        if head == b"v " or head == b"v\t":
            v_lines.append(line)
            v_nos.append(lineno)
        elif head == b"f " or head == b"f\t":
            f_lines.append(line.split(b"#", 1)[0])
            f_nos.append(lineno)
            f_seen.append(len(v_lines))
        elif head == b"l " or head == b"l\t":
            n_lines += 1
        elif head == b"p " or head == b"p\t":
            n_points += 1
    if not v_lines:
        raise ValueError(f"{path.name} has no vertex ('v') records: not an OBJ mesh?")
    # vertices: the three numbers after 'v' (a w coordinate or colours after them are ignored)
    try:
        rows = [ln.split(b"#", 1)[0].split()[1:4] for ln in v_lines]
        widths = set(map(len, rows))
        if widths != {3}:
            k = next(i for i, r in enumerate(rows) if len(r) != 3)
            raise _fail(path, v_nos[k], v_lines[k], "a vertex needs three coordinates")
        V = np.array(rows, dtype=np.bytes_).astype(np.float64)
    except ValueError as exc:
        if str(exc).startswith(path.name):
            raise
        raise _bad_number_line(path, v_lines, v_nos, "v", slice(1, 4)) from None
    if not f_lines:
        skipped = {"line": n_lines, "point": n_points}
        found = ", ".join(f"{n} {k} record(s)" for k, n in skipped.items() if n)
        raise ValueError(
            f"{path.name} has no triangles or polygons ('f' records), only {len(V)} vertices"
            + (f" and {found}" if found else "")
            + ": a surface is needed"
        )
    # faces: keep the part of each corner before the first '/'
    corners = [_CORNER_TAIL.sub(b"", ln).split()[1:] for ln in f_lines]
    sizes = np.fromiter(map(len, corners), dtype=np.int64, count=len(corners))
    if sizes.min() < 3:
        k = int(np.argmax(sizes < 3))
        raise _fail(path, f_nos[k], f_lines[k], f"a face needs at least 3 corners, got {sizes[k]}")
    try:
        flat = np.array([c for row in corners for c in row], dtype=np.bytes_).astype(np.int64)
    except (ValueError, OverflowError):
        raise _bad_number_line(path, f_lines, f_nos, "f", slice(1, None)) from None
    face_of = np.repeat(np.arange(len(sizes)), sizes)
    if (flat == 0).any():
        k = int(face_of[np.argmax(flat == 0)])
        raise _fail(
            path,
            f_nos[k],
            f_lines[k],
            "vertex index 0: OBJ indices start at 1 (negative indices count back from the "
            "last vertex defined above the face)",
        )
    neg = flat < 0
    if neg.any():
        seen = np.asarray(f_seen, dtype=np.int64)[face_of]
        below = neg & (-flat > seen)
        if below.any():
            j = int(np.argmax(below))
            k = int(face_of[j])
            raise _fail(
                path,
                f_nos[k],
                f_lines[k],
                f"relative vertex index {int(flat[j])} but only {int(seen[j])} vertices are "
                "defined above this face",
            )
        flat = np.where(neg, flat + seen, flat - 1)
    else:
        flat -= 1
    too_big = flat >= len(V)
    if too_big.any():
        j = int(np.argmax(too_big))
        k = int(face_of[j])
        raise _fail(
            path,
            f_nos[k],
            f_lines[k],
            f"vertex index {int(flat[j]) + 1} but the file has {len(V)} vertices "
            f"(indices 1 .. {len(V)}, or -1 .. -{len(V)})",
        )
    skipped = {k: n for k, n in (("line", n_lines), ("point", n_points)) if n}
    return V, polygons_to_triangles(sizes, flat, path.name, skipped=skipped)
