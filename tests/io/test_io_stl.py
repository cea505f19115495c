"""meshcurv.io.stl: malformed ASCII and binary STL files are one clear ValueError."""

from __future__ import annotations

import re
import struct

import numpy as np
import pytest

from meshcurv import read_mesh
from meshcurv.io.stl import read_stl_binary


def _ascii(*corners: str) -> str:
    facet = "facet normal 0 0 1\nouter loop\n" + "".join(f"vertex {c}\n" for c in corners)
    return "solid s\n" + facet + "endloop\nendfacet\nendsolid s\n"


@pytest.mark.parametrize(
    ("corners", "message"),
    [
        (("0 0 0", "1 0", "0 1 0"), "facet 1 has a vertex line that is not 'vertex x y z' ('1 0')"),
        (("0 0 0", "1 0 0", "0 1 zero"), "facet 1 has a vertex line that is not 'vertex x y z' "),
        (("0 0 0", "1 0 0 0", "0 1 0"), "facet 1 has a vertex line that is not 'vertex x y z' ("),
        (("0 0 0", "1 nan 0", "0 1 0"), "a vertex coordinate is NaN"),
    ],
)
def test_bad_vertex_lines_name_the_facet(tmp_path, corners, message):
    path = tmp_path / "m.stl"
    path.write_text(_ascii(*corners))
    with pytest.raises(ValueError, match=re.escape(f"could not read m.stl as STL: {message}")):
        read_mesh(path)


def test_an_all_capitals_writer_is_read(tmp_path):
    path = tmp_path / "m.stl"
    path.write_text(_ascii("0 0 0", "1 0 0", "0 1 0").upper())
    V, F = read_mesh(path)
    np.testing.assert_array_equal(V, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    np.testing.assert_array_equal(F, [[0, 1, 2]])


def test_binary_stl_without_facets_and_ascii_given_to_the_binary_reader(tmp_path):
    empty = tmp_path / "e.stl"
    empty.write_bytes(b"\0" * 80 + struct.pack("<I", 0))
    for read in (read_mesh, read_stl_binary):
        with pytest.raises(ValueError, match=r"^e\.stl has no facets \(a binary STL with a count"):
            read(empty)
    text = tmp_path / "a.stl"
    text.write_text(_ascii("0 0 0", "1 0 0", "0 1 0"))
    with pytest.raises(ValueError, match=r"^a\.stl is not a binary STL \(its size does not match"):
        read_stl_binary(text)
