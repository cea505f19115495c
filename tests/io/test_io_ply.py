"""meshcurv.io.ply: malformed PLY headers and records are one ValueError naming the problem."""

from __future__ import annotations

import re
import struct

import numpy as np
import pytest

from meshcurv import read_mesh

V3 = b"0 0 0\n1 0 0\n0 1 0\n"
VERTEX = b"element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
FACE = b"element face 1\nproperty list uchar int vertex_indices\n"


def _ascii(header: bytes) -> bytes:
    return b"ply\nformat ascii 1.0\n" + header + b"end_header\n"


HEADER_LINE = "m.ply header line {}: {}"

CASES = {
    "not PLY": (b"plx\n", "m.ply is not a PLY file (it does not start with 'ply')"),
    "no end_header": (
        b"ply\nformat ascii 1.0\nelement vertex 3\n",
        "m.ply: the PLY header has no 'end_header' line within 38 bytes (file cut off inside",
    ),
    "unknown format": (
        _ascii(b"format weird 1.0\n"),
        HEADER_LINE.format(3, "unknown PLY format; expected one of ascii, binary_little_endian"),
    ),
    "count is a word": (
        _ascii(b"element vertex three\n"),
        HEADER_LINE.format(3, "expected 'element NAME COUNT' ('element vertex three')"),
    ),
    "property first": (
        _ascii(b"property float x\n"),
        HEADER_LINE.format(3, "a property before any element ('property float x')"),
    ),
    "unknown list type": (
        _ascii(b"element face 1\nproperty list uchar cplx vertex_indices\n"),
        HEADER_LINE.format(4, "unknown list type"),
    ),
    "property without name": (
        _ascii(b"element vertex 3\nproperty float\n"),
        HEADER_LINE.format(4, "expected 'property TYPE NAME' or 'property list TYPE TYPE NAME'"),
    ),
    "unknown header line": (
        _ascii(b"elephant 3\n"),
        HEADER_LINE.format(3, "not a PLY header line ('elephant 3')"),
    ),
    "no format line": (
        b"ply\nelement vertex 0\nend_header\n",
        "m.ply: the PLY header has no 'format' line",
    ),
    "no vertex element": (
        _ascii(FACE) + b"3 0 1 2\n",
        "m.ply: the PLY header declares no 'vertex' element",
    ),
    "no z": (
        _ascii(b"element vertex 3\nproperty float x\nproperty float y\n" + FACE)
        + b"0 0\n1 0\n0 1\n3 0 1 2\n",
        "m.ply: the vertex element lacks the property z",
    ),
    "point cloud": (
        _ascii(VERTEX) + V3,
        "m.ply has no faces (its header declares no 'face' or 'tristrips' element with "
        "records): a point cloud, not a surface",
    ),
    "faces without index list": (
        _ascii(VERTEX + b"element face 1\nproperty int a\n") + V3 + b"3\n",
        "m.ply: the face element has no 'vertex_indices' list property (properties: a)",
    ),
    "face of two corners": (
        _ascii(VERTEX + FACE) + V3 + b"2 0 1\n",
        "m.ply: face 0 has 2 corners; a face needs at least 3",
    ),
    "fractional index": (
        _ascii(VERTEX + b"element face 1\nproperty list uchar float vertex_indices\n")
        + V3
        + b"3 0 1 2.5\n",
        "m.ply: the face list holds a value that is not a vertex index (2.5)",
    ),
    "only strip links": (
        _ascii(VERTEX + b"element tristrips 1\nproperty list int int vertex_indices\n")
        + V3
        + b"2 0 1\n",
        "m.ply has no triangles, quads or polygons to compute curvature on",
    ),
    "record that does not parse": (
        _ascii(VERTEX + FACE) + b"0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n",
        "could not read m.ply as PLY: element 'vertex': row 1: property 'y'",
    ),
    "ASCII counts too large for the file": (
        _ascii(VERTEX.replace(b"vertex 3", b"vertex 300") + FACE) + V3,
        "m.ply: the header announces 300 vertices, more than the 18 bytes after the header can "
        "hold (file cut off, or a wrong count in the header?)",
    ),
}

BINARY = (
    b"ply\nformat binary_little_endian 1.0\n"
    + VERTEX
    + b"element face 2\nproperty list uchar int vertex_indices\nend_header\n"
)
POINTS = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
CASES["binary cut inside the faces"] = (
    BINARY + POINTS + struct.pack("<B3i", 3, 0, 1, 2) + b"\x03\x00",
    "m.ply: the header announces 2 faces but the file ends after 1 (file cut off?)",
)


@pytest.mark.parametrize("name", sorted(CASES))
def test_malformed_ply_files_are_one_clear_error(tmp_path, name):
    data, message = CASES[name]
    path = tmp_path / "m.ply"
    path.write_bytes(data)
    with pytest.raises(ValueError, match="^" + re.escape(message)):
        read_mesh(path)


def _read(tmp_path, data: bytes):
    path = tmp_path / "m.ply"
    path.write_bytes(data)
    return read_mesh(path)


def test_triangle_strips_and_an_unnamed_index_list(tmp_path):
    strips = b"element tristrips 1\nproperty list int int vertex_indices\n"
    V, F = _read(tmp_path, _ascii(VERTEX + strips) + V3 + b"4 0 1 2 -1\n")
    np.testing.assert_array_equal(F, [[0, 1, 2]])
    corners = b"element face 1\nproperty list uchar int corners\n"  # the only list: the indices
    V, F = _read(tmp_path, _ascii(VERTEX + corners) + V3 + b"3 2 1 0\n")
    np.testing.assert_array_equal(F, [[2, 1, 0]])


def test_binary_layouts_that_skip_the_fast_path(tmp_path):
    """A list in the vertex element, or a property before the face list: read all the same."""
    listed = (
        b"ply\nformat binary_little_endian 1.0\n" + VERTEX + b"property list uchar float extra\n"
        + FACE + b"end_header\n"
        + b"".join(struct.pack("<3fB", *p, 0) for p in [(0, 0, 0), (1, 0, 0), (0, 1, 0)])
        + struct.pack("<B3i", 3, 0, 1, 2)
    )  # fmt: skip
    V, F = _read(tmp_path, listed)
    np.testing.assert_array_equal(V, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    np.testing.assert_array_equal(F, [[0, 1, 2]])
    flagged = (
        b"ply\nformat binary_big_endian 1.0\n" + VERTEX
        + b"element face 1\nproperty uchar flag\nproperty list uchar int vertex_indices\n"
        + b"end_header\n" + struct.pack(">9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
        + struct.pack(">BB3i", 7, 3, 0, 1, 2)
    )  # fmt: skip
    V, F = _read(tmp_path, flagged)
    np.testing.assert_array_equal(F, [[0, 1, 2]])
    mixed = (
        BINARY.replace(b"vertex 3", b"vertex 4") + POINTS + struct.pack("<3f", 1, 1, 0)
        + struct.pack("<B3i", 3, 0, 1, 2) + struct.pack("<B4i", 4, 0, 1, 3, 2)
    )  # fmt: skip
    with pytest.warns(UserWarning, match="triangulated 1 quad"):
        V, F = _read(tmp_path, mixed)  # a triangle first, then a quad: the slow path
    np.testing.assert_array_equal(F, [[0, 1, 2], [0, 1, 3], [0, 3, 2]])
