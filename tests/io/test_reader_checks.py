"""The readers' size, count and index checks from both sides, each pinned to its message."""

from __future__ import annotations

import struct

import numpy as np
import pytest

import meshcurv

PLY_HEADER = (
    b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
    b"property float y\nproperty float z\nelement face 1\n"
    b"property list uchar int vertex_indices\nend_header\n"
)
PLY_VERTICES = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
PLY_FACE = b"\x03" + struct.pack("<3i", 0, 1, 2)

STL = (
    b"solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
    b"   vertex 0 1 0\n  endloop\n endfacet\nendsolid t\n"
)


def _write(tmp_path, name, data):
    p = tmp_path / name
    p.write_bytes(data)
    return p


def _message(path, **kwargs):
    with pytest.raises(ValueError) as err:
        meshcurv.read_mesh(path, **kwargs)
    return str(err.value)


def test_a_binary_ply_of_exactly_the_announced_size_is_read(tmp_path):
    V, F = meshcurv.read_mesh(_write(tmp_path, "exact.ply", PLY_HEADER + PLY_VERTICES + PLY_FACE))
    np.testing.assert_array_equal(F, [[0, 1, 2]])
    np.testing.assert_array_equal(V[1], [1, 0, 0])


def test_a_binary_ply_one_vertex_byte_short_is_refused(tmp_path):
    header = PLY_HEADER.replace(b"element face 1\nproperty list uchar int vertex_indices\n", b"")
    p = _write(tmp_path, "short.ply", header + PLY_VERTICES[:-1])
    assert _message(p) == (
        "short.ply: the header announces 3 vertices but the file ends after 2 (file cut off?)"
    )


OFF = b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 %d\n"


def test_off_face_indices_from_both_sides_of_the_vertex_count(tmp_path):
    _, F = meshcurv.read_mesh(_write(tmp_path, "ok.off", OFF % 2))
    np.testing.assert_array_equal(F, [[0, 1, 2]])
    p = _write(tmp_path, "idx.off", OFF % 3)
    assert _message(p) == "idx.off line 6: vertex index 3 outside [0, 2] (OFF indices are 0-based)"


@pytest.mark.parametrize("counts", [b"3 -1 0", b"-3 1 0"])
def test_off_negative_counts_are_refused(tmp_path, counts):
    p = _write(tmp_path, "neg.off", b"OFF\n" + counts + b"\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    assert _message(p) == (
        "neg.off line 2: expected the counts 'n_vertices n_faces [n_edges]' after the OFF "
        f"keyword, got '{counts.decode()}'"
    )


def test_an_ascii_stl_facet_must_begin_with_facet_normal(tmp_path):
    assert meshcurv.read_mesh(_write(tmp_path, "ok.stl", STL))[1].shape == (1, 3)
    p = _write(tmp_path, "nofacet.stl", STL.replace(b"facet normal 0 0 1", b""))
    assert _message(p) == (
        "could not read nofacet.stl as STL: 0 facets begun, 1 ended, 3 vertex lines (each "
        "facet needs 'facet normal', 'outer loop', three vertex lines, 'endloop', 'endfacet'; "
        "file cut off?)"
    )


def test_weld_stl_false_with_and_without_a_weld_tolerance(tmp_path):
    p = _write(tmp_path, "t.stl", STL)
    for kwargs in ({}, {"weld": 0.0}):
        V, F = meshcurv.read_mesh(p, weld_stl=False, **kwargs)
        assert V.shape == (3, 3) and F.shape == (1, 3)
    assert _message(p, weld_stl=False, weld=1e-6) == (
        "weld_stl=False keeps every STL facet corner apart; it cannot be combined with "
        "weld=1e-06 (drop one of the two)"
    )
