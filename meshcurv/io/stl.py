"""Binary STL reader: facets straight from the file, corners joined in order of first appearance.

A binary STL is an 80-byte header, a ``uint32`` facet count and 50 bytes per facet (normal,
three corners as float32, a ``uint16`` attribute). A file is taken as binary exactly when its
size is ``84 + 50 * count`` (a header may begin with ``solid``, as many CAD exports do); other
files are ASCII STL, read by meshio. Corners with identical coordinates become one vertex,
numbered in order of first appearance in the facet list (meshio's rule, so both readers give
the same arrays).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .weld import first_appearance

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
