"""PLY without plyfile: meshcurv's own reader for ASCII files and binary triangle meshes.

plyfile and meshio are hidden (``sys.modules[name] = None`` makes their import fail), as in a
base install: the files ``meshcurv sample`` and ``meshcurv compute`` write read back, every
corpus file it reads gives the corpus' mesh or error, and the layouts it does not read say
that plyfile is needed and why.
"""

from __future__ import annotations

import json
import re
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from meshcurv.cli.main import main
from meshcurv.io import MeshConversionWarning, MissingDependencyError, read_mesh, read_mesh_info
from meshcurv.io.ply_rows import UnsupportedPlyLayout, read_ply_native
from meshcurv.reference.meshes import torus

CORPUS = Path(__file__).parents[1] / "data" / "corpus"
CASES = {n: c for n, c in json.loads((CORPUS / "cases.json").read_text()).items()
         if n.endswith(".ply")}  # fmt: skip
#: Valid layouts read by plyfile only: binary polygons, two face lists, triangle strips.
NEEDS_PLYFILE = {
    "ply_binary_big_endian_polygons.ply": "face 0 has 5 corners",
    "ply_binary_extra_properties.ply": "exactly one index list",
    "ply_tristrips_ascii.ply": "triangle strips",
    "ply_tristrips_binary.ply": "triangle strips",
}


@pytest.fixture
def base_install(monkeypatch):
    """No plyfile and no meshio."""
    monkeypatch.setitem(sys.modules, "plyfile", None)
    monkeypatch.setitem(sys.modules, "meshio", None)


@pytest.mark.timeout(20)
@pytest.mark.parametrize("name", sorted(CASES))
def test_corpus_without_plyfile(name, base_install):
    want = CASES[name]
    path = CORPUS / name
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshConversionWarning)
        if name in NEEDS_PLYFILE:
            with pytest.raises(MissingDependencyError) as info:
                read_mesh(path)
            message = str(info.value)
            assert "needs plyfile" in message and "meshcurv[io]" in message
            assert NEEDS_PLYFILE[name] in message
            return
        if "error" in want:
            with pytest.raises(ValueError) as info:
                read_mesh(path)
            assert re.search(want["error"], str(info.value)), str(info.value)
            return
        V, F, info = read_mesh_info(path)
    assert info.reader == "meshcurv ply reader"
    np.testing.assert_array_equal(V, np.array(want["vertices"], dtype=float))
    np.testing.assert_array_equal(F, np.array(want["faces"], dtype=np.int64))
    assert V.dtype == np.float64 and F.dtype == np.int64


@pytest.mark.parametrize("name", sorted(set(CASES) - set(NEEDS_PLYFILE)))
def test_native_reader_equals_plyfile(name):
    """Where both read a file they give the same arrays, and refuse the same files."""
    pytest.importorskip("plyfile")
    from meshcurv.io.ply import read_ply

    path = CORPUS / name
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshConversionWarning)
        try:
            theirs = read_ply(path)
        except ValueError:
            with pytest.raises(ValueError):
                read_ply_native(path)
            return
        mine = read_ply_native(path)
    for a, b in zip(mine, theirs, strict=True):
        assert a.dtype == b.dtype.newbyteorder("=") or a.dtype == np.float64
        np.testing.assert_array_equal(a, b)


def test_sample_then_compute_then_read_back_without_plyfile(tmp_path, base_install, capsys):
    """The first commands of the README, as PLY files, in a base install."""
    sample, out = tmp_path / "torus.ply", tmp_path / "torus_curvature.ply"
    assert main(["sample", "torus", "-o", str(sample)]) == 0
    assert main(["compute", str(sample), "-o", str(out)]) == 0, capsys.readouterr().err
    V, F, info = read_mesh_info(out)  # the output, with its curvature columns, reads too
    V0, F0 = read_mesh(sample)
    assert info.reader == "meshcurv ply reader"
    assert V.shape == (1152, 3) and np.array_equal(V, V0) and np.array_equal(F, F0)


def test_binary_faces_of_fewer_than_three_corners_are_an_error(tmp_path):
    t = torus(8, 4)
    header = (
        "ply\nformat binary_little_endian 1.0\n"
        f"element vertex {len(t.vertices)}\nproperty double x\nproperty double y\n"
        "property double z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
    )
    face = np.dtype([("n", "u1"), ("i", "<i4", 3)])
    faces = np.zeros(2, face)
    faces["n"] = [3, 2]
    faces["i"] = [[0, 1, 2], [0, 1, 0]]
    path = tmp_path / "short.ply"
    path.write_bytes(header.encode() + t.vertices.astype("<f8").tobytes() + faces.tobytes())
    with pytest.raises(ValueError, match="face 1 has 2 corners; a face needs at least 3") as info:
        read_ply_native(path)
    assert not isinstance(info.value, UnsupportedPlyLayout)
    faces["n"] = [3, 4]  # a quad: valid, but only plyfile reads binary polygons
    path.write_bytes(header.encode() + t.vertices.astype("<f8").tobytes() + faces.tobytes())
    with pytest.raises(UnsupportedPlyLayout, match="face 1 has 4 corners"):
        read_ply_native(path)


@pytest.mark.parametrize("value, ok", [("2.0", True), ("2.5", False), ("nan", False)])
def test_ascii_float_indices_must_be_whole_numbers(tmp_path, value, ok):
    """An ASCII face list of float type: whole numbers are indices, anything else an error."""
    path = tmp_path / "float_faces.ply"
    path.write_text(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar float vertex_indices\n"
        f"end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 {value}\n"
    )
    if ok:
        assert read_ply_native(path)[1].tolist() == [[0, 1, 2]]
    else:
        with pytest.raises(ValueError, match="not a vertex index"):
            read_ply_native(path)
