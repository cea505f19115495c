"""Object File Format (OFF) reader: the header's vertices and faces, polygons fanned in place.

Accepted: the keywords ``OFF``, ``COFF``, ``NOFF``, ``CNOFF``, ``STOFF``, ``STCOFF`` ... (extra
per-vertex columns such as colours, normals and texture coordinates follow ``x y z`` and are
ignored), the counts ``n_vertices n_faces [n_edges]`` on the keyword line or the next one,
``#`` comments anywhere (whole lines or after the numbers), blank lines, and faces with any
number of corners followed by an optional colour. One vertex or face per line, as every OFF
writer does. The header's counts are checked: a file with fewer vertex or face lines than
announced is an error naming both numbers, not a partial mesh.

Binary OFF and the ``4OFF`` / ``nOFF`` variants (4-D or n-D positions) are refused with a clear
message. The parse is a single pass over the lines, so it ends on any input.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ._text import parse_rows, take_columns
from .convert import polygons_to_triangles

_KEYWORD = re.compile(rb"^(ST)?C?N?(4|n)?OFF$")


def _strip(line: bytes, has_comments: bool) -> bytes:
    return (line.split(b"#", 1)[0] if has_comments else line).strip()


def _records(data: bytes) -> list[bytes]:
    """Non-empty lines with comments removed."""
    lines = data.split(b"\n")
    if b"#" in data:
        lines = [ln.split(b"#", 1)[0] for ln in lines]
    return [ln for ln in lines if ln and not ln.isspace()]


class _LineNumbers:
    """1-based file line number of each record, worked out only when an error needs one."""

    def __init__(self, data: bytes):
        self.data = data
        self.numbers: list[int] | None = None

    def __getitem__(self, k: int) -> int:
        if self.numbers is None:
            has = b"#" in self.data
            self.numbers = [i for i, ln in enumerate(self.data.split(b"\n"), 1) if _strip(ln, has)]
        return self.numbers[k]


def read_off(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read the vertices (file order and count) and triangles of an OFF file.

    Returns
    -------
    vertices : (n, 3) float64 ndarray
    faces : (m, 3) int64 ndarray
        polygons fanned from their first corner, in place.

    Raises
    ------
    ValueError
        for a missing or unknown keyword, missing or malformed counts, fewer vertex/face lines
        than the header announces, a record that does not parse (the message names the line),
        a face with fewer than 3 corners or an index outside ``[0, n_vertices - 1]``.
    """
    path = Path(path)
    name = path.name
    data = path.read_bytes().replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    data = data.removeprefix(b"\xef\xbb\xbf")  # a UTF-8 byte-order mark
    if b"\0" in data[:4096] and b"BINARY" not in data[:64]:
        raise ValueError(f"{name} is not an OFF text file (it contains NUL bytes)")
    lines, numbers = _records(data), _LineNumbers(data)
    if not lines:
        raise ValueError(f"{name} is empty (no OFF header)")
    first = lines[0].split()
    keyword = first[0]
    if not _KEYWORD.match(keyword):
        raise ValueError(
            f"could not read {name} as OFF: it does not start with the OFF keyword "
            f"(found {keyword[:20].decode('latin-1')!r})"
        )
    if b"4" in keyword or keyword.startswith(b"n") or b"nOFF" in keyword:
        raise ValueError(f"{name}: {keyword.decode()} (4-D or n-D positions) is not supported")
    if len(first) > 1 and first[1] == b"BINARY":
        raise ValueError(f"{name}: binary OFF is not supported; save it as text OFF, PLY or OBJ")
    counts, body = first[1:], 1
    if not counts:
        if len(lines) < 2:
            raise ValueError(
                f"{name}: the header ends after the OFF keyword: the counts line "
                "'n_vertices n_faces n_edges' is missing (file cut off?)"
            )
        counts, body = lines[1].split(), 2
    try:
        if len(counts) < 2:
            raise ValueError
        nv, nf = int(counts[0]), int(counts[1])
        if nv < 0 or nf < 0:
            raise ValueError
    except ValueError:
        raise ValueError(
            f"{name} line {numbers[body - 1]}: expected the counts 'n_vertices n_faces "
            f"[n_edges]' after the OFF keyword, got {b' '.join(counts)[:60].decode('latin-1')!r}"
        ) from None
    vrows = _announced_lines(lines, body, nv, name, "vertices", "vertex")
    if nv == 0:
        raise ValueError(f"{name} has no vertices (the header announces 0)")
    parsed = parse_rows(vrows, integer=False, sentinel=b" nan ")
    if parsed is not None and parsed[2].min() >= 3:
        V = take_columns(parsed[0], parsed[1], 0, 3)
    else:
        V = _vertices_slow(name, vrows, numbers, body)
    frows = _announced_lines(lines, body + nv, nf, name, "faces", "face")
    if nf == 0:
        raise ValueError(f"{name} has {nv} vertices but no faces (the header announces 0)")
    fast = _faces_fast(frows, nv)
    if fast is not None:
        return V, polygons_to_triangles(*fast, name)
    return V, _faces_slow(name, frows, numbers, body + nv, nv)


def _faces_fast(frows: list[bytes], nv: int):
    """``(sizes, flat)`` of valid face records parsed in bulk, or None (then row by row)."""
    parsed = parse_rows(frows, integer=True, sentinel=b" -1 ")
    if parsed is None:
        return None
    values, starts, widths = parsed
    sizes = values[starts]
    if sizes.min() < 3 or (widths < sizes + 1).any() or sizes.max() >= 2**31:
        return None
    if (sizes == sizes[0]).all():
        flat = take_columns(values, starts, 1, int(sizes[0])).reshape(-1)
    else:
        total = int(sizes.sum())
        local = np.arange(total) - np.repeat(np.cumsum(sizes) - sizes, sizes)
        flat = values[np.repeat(starts + 1, sizes) + local]
    if flat.min() < 0 or flat.max() >= nv:
        return None
    return sizes, flat


def _vertices_slow(name, vrows, numbers, body):
    """Vertices row by row, naming the line of the first bad one."""
    try:
        split = [r.split()[:3] for r in vrows]
        if min(map(len, split)) < 3:
            raise ValueError
        V = np.array(split, dtype=np.bytes_).astype(np.float64)
    except ValueError:
        for k, r in enumerate(vrows):
            try:
                [float(x) for x in r.split()[:3]]
                if len(r.split()) < 3:
                    raise ValueError
            except ValueError:
                raise ValueError(
                    f"{name} line {numbers[body + k]}: expected a vertex 'x y z', got "
                    f"{r[:60].decode('latin-1')!r}"
                ) from None
        raise
    return V


def _faces_slow(name, frows, numbers, fbase, nv):
    """Faces row by row, naming the line of the first bad one."""
    try:
        split = [r.split() for r in frows]
        sizes = np.array([s[0] for s in split], dtype=np.bytes_).astype(np.int64)
        short = (sizes < 3) | (np.fromiter(map(len, split), np.int64, len(split)) < sizes + 1)
        if short.any():
            k = int(np.argmax(short))
            raise ValueError(
                f"{name} line {numbers[fbase + k]}: a face needs 'n i_1 .. i_n' with n >= 3, got "
                f"{frows[k][:60].decode('latin-1')!r}"
            )
        flat = np.array(
            [i for s, n in zip(split, sizes.tolist(), strict=True) for i in s[1 : n + 1]],
            dtype=np.bytes_,
        ).astype(np.int64)
    except (ValueError, OverflowError) as exc:
        if str(exc).startswith(f"{name} line"):
            raise
        for k, s in enumerate(split):
            try:
                n = int(s[0])
                [int(i) for i in s[1 : n + 1]]
                if any(abs(int(i)) >= 2**62 for i in s[: n + 1]):
                    raise ValueError
            except ValueError:
                raise ValueError(
                    f"{name} line {numbers[fbase + k]}: expected a face 'n i_1 .. i_n' of "
                    f"integers, got {frows[k][:60].decode('latin-1')!r}"
                ) from None
        raise ValueError(f"{name}: could not parse the face records") from None
    bad = (flat < 0) | (flat >= nv)
    if bad.any():
        j = int(np.argmax(bad))
        k = int(np.searchsorted(np.cumsum(sizes), j, side="right"))
        raise ValueError(
            f"{name} line {numbers[fbase + k]}: vertex index {int(flat[j])} outside "
            f"[0, {nv - 1}] (OFF indices are 0-based)"
        )
    return polygons_to_triangles(sizes, flat, name)


def _announced_lines(lines: list, start: int, count: int, name: str, what: str, kind: str):
    """The ``count`` lines from ``start`` the header announces; an error if the file is shorter."""
    rows = lines[start : start + count]
    if len(rows) < count:
        raise ValueError(
            f"{name}: the header announces {count} {what} but the file has only {len(rows)} "
            f"{kind} lines (file cut off?)"
        )
    return rows
