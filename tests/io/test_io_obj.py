"""meshcurv.io.obj: malformed OBJ files are one ValueError naming the file, line and problem."""

from __future__ import annotations

import re

import pytest

from meshcurv import read_mesh

V3 = b"v 0 0 0\nv 1 0 0\nv 0 1 0\n"

CASES = {
    "NUL bytes": (b"v 0 0 0\n\0\0", "m.obj is not an OBJ text file (it contains NUL bytes)"),
    "no vertices": (b"# only a comment\nf 1 2 3\n", "m.obj has no vertex ('v') records"),
    "a vertex of two coordinates": (
        b"v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n",
        "m.obj line 2: a vertex needs three coordinates ('v 1 0')",
    ),
    "a coordinate that is a word": (
        b"v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n",
        "m.obj line 2: a coordinate that is not a number ('v 1 zero 0')",
    ),
    "a face index that is a word": (
        V3 + b"f 1 2 x\n",
        "m.obj line 4: a vertex index that is not an integer ('f 1 2 x')",
    ),
    "a fractional face index": (
        V3 + b"f 1 2 3.5\n",
        "m.obj line 4: a vertex index that is not an integer ('f 1 2 3.5')",
    ),
    "points only": (
        V3 + b"p 1\n",
        "m.obj has no triangles or polygons ('f' records), only 3 vertices and 1 point record(s)",
    ),
    "lines only": (
        V3 + b"l 1 2\n",
        "m.obj has no triangles or polygons ('f' records), only 3 vertices and 1 line record(s)",
    ),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_malformed_obj_files_are_one_clear_error(tmp_path, name):
    data, message = CASES[name]
    path = tmp_path / "m.obj"
    path.write_bytes(data)
    with pytest.raises(ValueError, match="^" + re.escape(message)):
        read_mesh(path)
