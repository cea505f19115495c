"""STL reader: facets straight from the file, corners joined in order of first appearance.

A binary STL is an 80-byte header, a ``uint32`` facet count and 50 bytes per facet (normal,
three corners as float32, a ``uint16`` attribute). A file is taken as binary exactly when its
size is ``84 + 50 * count`` (a header may begin with ``solid``, as many CAD exports do). Any
other file must be ASCII STL: ``solid``, then ``facet normal .. / outer loop / vertex x y z``
(three times) ``/ endloop / endfacet`` blocks, ``endsolid``; the counts of ``vertex``,
``endloop`` and ``endfacet`` lines must agree and ``endsolid`` must follow the last facet, so a
file cut off is an error, not a shorter mesh. Corners with identical coordinates become one
vertex, numbered in order of first appearance in the facet list (meshio's rule: both give the
same arrays).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ._text import parse_rows, take_columns
from .welding import first_appearance

_VERTEX = re.compile(rb"\svertex[ \t]+([^\n]*)")
_FACET_NORMAL = re.compile(rb"facet\s+normal")

_FACET = np.dtype([("normal", "<f4", 3), ("corners", "<f4", (3, 3)), ("attribute", "<u2")])


def is_binary_stl(path: str | Path) -> bool:
    """True when the file's size matches the facet count in its binary header."""
    path = Path(path)
    size = path.stat().st_size
    if size < 84:
        return False
    with open(path, "rb") as fh:
        fh.seek(80)
        count = int(np.frombuffer(fh.read(4), dtype="<u4")[0])
    return size == 84 + 50 * count


def read_stl_binary(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (identical corners joined, first-appearance order) and faces of a binary STL.

    Raises
    ------
    ValueError
        if the file is not a binary STL (see :func:`is_binary_stl`) or has no facets.
    """
    path = Path(path)
    if not is_binary_stl(path):
        raise ValueError(f"{path.name} is not a binary STL (its size does not match its count)")
    facets = np.fromfile(path, dtype=_FACET, offset=84)
    if facets.size == 0:
        raise ValueError(f"{path.name} has no facets (a binary STL with a count of 0)")
    corners = np.ascontiguousarray(facets["corners"]).reshape(-1, 3)
    V, index = first_appearance(corners)
    return V.astype(np.float64), index.reshape(-1, 3)


def read_stl_ascii(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (identical corners joined, first-appearance order) and faces of an ASCII STL.

    Raises
    ------
    ValueError
        if the file is neither a complete binary nor an ASCII STL, a facet does not have three
        ``vertex`` lines, or a coordinate is not a number (the facet is named).
    """
    path = Path(path)
    name = path.name
    data = path.read_bytes().removeprefix(b"\xef\xbb\xbf")
    data = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    if not data.lstrip()[:5].lower() == b"solid" or b"\0" in data:
        size = len(data)
        count = int(np.frombuffer(data[80:84], "<u4")[0]) if size >= 84 else None
        expected = f"84 + 50 x {count} = {84 + 50 * count} bytes" if count is not None else "84"
        raise ValueError(
            f"could not read {name} as STL: not an ASCII STL (no 'solid' at the start), and "
            f"its size ({size} bytes) is not that of a binary STL ({expected}): file cut off?"
        )
    if b"facet" not in data[:4096] and b"FACET" in data[:4096]:
        data = data.lower()  # an all-capitals writer
    rows = _VERTEX.findall(data)
    n = data.count(b"endfacet")
    begun = len(_FACET_NORMAL.findall(data))
    if len(rows) != 3 * n or data.count(b"endloop") != n or begun != n:
        raise ValueError(
            f"could not read {name} as STL: {begun} facets begun, {n} ended, {len(rows)} vertex "
            "lines (each facet needs 'facet normal', 'outer loop', three vertex lines, "
            "'endloop', 'endfacet'; file cut off?)"
        )
    if n == 0:
        raise ValueError(f"could not read {name} as STL: it has no facets")
    if data.rfind(b"endsolid") < data.rfind(b"endfacet"):
        raise ValueError(
            f"could not read {name} as STL: it ends after facet {n} without 'endsolid' "
            "(file cut off?)"
        )
    parsed = parse_rows(rows, integer=False, sentinel=b" nan ")
    if parsed is None or (parsed[2] != 3).any():
        for k, row in enumerate(rows):
            fields = row.split()
            try:
                if len(fields) != 3:
                    raise ValueError
                [float(x) for x in fields]
            except ValueError:
                raise ValueError(
                    f"could not read {name} as STL: facet {k // 3 + 1} has a vertex line "
                    f"that is not 'vertex x y z' ({row[:60].decode('latin-1')!r})"
                ) from None
        raise ValueError(f"could not read {name} as STL: a vertex coordinate is NaN")
    corners = take_columns(parsed[0], parsed[1], 0, 3)
    V, index = first_appearance(corners)
    return V, index.reshape(-1, 3)
