"""One test per reported reading failure (hangs with a time bound), the weld, and the fallbacks."""

from __future__ import annotations

import re
import struct
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import meshcurv
from meshcurv.io import (
    MeshConversionWarning,
    MissingDependencyError,
    cells_to_triangles,
    mesh_arrays,
    read_mesh,
    read_mesh_info,
    weld,
)

pytest.importorskip("meshio")
CORPUS = Path(__file__).parents[1] / "data" / "corpus"


# ---------------------------------------------------------------------------------------------
# hangs


@pytest.mark.timeout(30)
@pytest.mark.parametrize(
    "name, text, match",
    [
        ("h.off", b"OFF\n", "counts line .* is missing"),
        ("h.ply", b"ply\nformat ascii 1.0\n", "no 'end_header'"),
        ("e.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n", "end_header"),
        ("c.off", b"OFF\n# only a comment\n", "counts line"),
        ("n.off", b"OFF\n3 1\n", "3 vertices but the file has only 0"),
    ],
)
def test_cut_off_headers_are_errors_not_hangs(tmp_path, name, text, match):
    path = tmp_path / name
    path.write_bytes(text)
    with pytest.raises(ValueError, match=match):
        read_mesh(path)


@pytest.mark.timeout(60)
@pytest.mark.parametrize("command", ["info", "compute"])
def test_cli_on_cut_off_headers_exits_with_one_error_line(tmp_path, capsys, command):
    from meshcurv.cli.main import main

    for name, text in (("h.off", b"OFF\n"), ("h.ply", b"ply\nformat ascii 1.0\n")):
        path = tmp_path / name
        path.write_bytes(text)
        args = [command, str(path)] + (
            ["-o", str(tmp_path / "out.npz")] if command == "compute" else []
        )
        assert main(args) == 2
        err = capsys.readouterr().err
        assert "meshcurv: error:" in err and "Traceback" not in err
        assert not (tmp_path / "out.npz").exists()


@pytest.mark.timeout(10)
@pytest.mark.parametrize(
    "flat",
    [[-1, 0, 1, 2], [-3, 0, 1, 2, 3, 0, 1, 2], [0, 0, 1, 2], [3, 0, 1], [4, 0, 1, 2, 3, 3, 0, 1]],
)
def test_malformed_pyvista_face_arrays_are_errors_not_hangs(flat):
    class PolyData:
        points = np.eye(4, 3)
        faces = np.array(flat)

    with pytest.raises(ValueError, match="malformed|not all triangles"):
        meshcurv.compute_curvatures(PolyData())
    with pytest.raises(ValueError, match="malformed|not all triangles"):
        mesh_arrays(PolyData())


# ---------------------------------------------------------------------------------------------
# silent data loss and crashes


def test_binary_ply_cut_at_a_face_record_names_both_counts():
    data = (CORPUS / "ply_binary_full_grid.ply").read_bytes()
    with pytest.raises(ValueError, match=r"announces 1600 faces but the file ends after 965"):
        read_mesh(CORPUS / "ply_binary_cut_at_face_record.ply")
    assert len(data) > (CORPUS / "ply_binary_cut_at_face_record.ply").stat().st_size


def test_binary_ply_cut_anywhere_without_plyfile_is_still_an_error(tmp_path, monkeypatch):
    """The readers without plyfile (meshcurv's own, then meshio) check the header's counts too."""
    monkeypatch.setitem(sys.modules, "plyfile", None)
    whole = (CORPUS / "ply_binary_full_grid.ply").read_bytes()
    V, F, info = read_mesh_info(CORPUS / "ply_binary_full_grid.ply")
    assert info.reader == "meshcurv ply reader" and F.shape == (1600, 3)
    for cut in (len(whole) - 13 * 635, len(whole) - 1, 200):
        path = tmp_path / f"cut{cut}.ply"
        path.write_bytes(whole[:cut])
        with pytest.raises(ValueError, match="announces|header|could not read"):
            read_mesh(path)
    with pytest.raises(ValueError, match="end_header"):
        read_mesh(CORPUS / "ply_cut_header.ply")


def test_plyfile_is_used_when_installed():
    pytest.importorskip("plyfile")
    *_, info = read_mesh_info(CORPUS / "ply_tristrips_binary.ply")
    assert info.reader.startswith("plyfile")


@pytest.mark.slow
@pytest.mark.timeout(60)
def test_every_cut_point_of_an_npz_is_one_clean_value_error(tmp_path):
    whole = (CORPUS / "npz_whole.npz").read_bytes()
    path = tmp_path / "m.npz"
    for cut in range(len(whole)):
        path.write_bytes(whole[:cut])
        with pytest.raises(ValueError, match=r"\.npz|empty"):
            read_mesh(path)
    for at in range(0, len(whole), 16):  # a zeroed block anywhere
        damaged = bytearray(whole)
        damaged[at : at + 16] = bytes(16)
        path.write_bytes(bytes(damaged))
        try:
            V, F = read_mesh(path)
        except ValueError:
            continue
        assert V.shape == (8, 3) and F.shape == (8, 3)


def test_meshio_objects_with_fractional_face_indices_are_rejected():
    class Mesh:
        points = np.eye(3)
        cells = [("triangle", np.array([[0.0, 1.0, 1.5]]))]

    with pytest.raises(TypeError, match="not whole numbers"):
        meshcurv.compute_curvatures(Mesh())
    import meshio

    real = meshio.Mesh(np.eye(3), [("triangle", np.array([[0.0, 1.0, 2.5]]))])
    with pytest.raises(TypeError, match="not whole numbers"):
        mesh_arrays(real)
    whole = meshio.Mesh(np.eye(3), [("triangle", np.array([[0.0, 1.0, 2.0]]))])
    np.testing.assert_array_equal(mesh_arrays(whole)[1], [[0, 1, 2]])


@pytest.mark.parametrize(
    "cells, error",
    [
        ([("triangle", np.array([0, 1, 2]))], ValueError),
        ([("triangle", [[0, 1, 2], [0, 1]])], ValueError),
        ([("quad", np.array([[0, 1, 2]]))], ValueError),
        ([("polygon", [[0, 1, 2], [[0, 1], [2, 3]]])], ValueError),
        ([("triangle", np.array([["a", "b", "c"]]))], TypeError),
        ([("triangle", np.array([[0, 1, np.nan]]))], TypeError),
    ],
)
def test_one_dimensional_and_ragged_cell_blocks_are_clean_errors(cells, error):
    with pytest.raises(error, match="triangle|quad|polygon"):
        cells_to_triangles(cells)


def test_ragged_polygon_blocks_are_fanned_in_order():
    with pytest.warns(MeshConversionWarning):
        F = cells_to_triangles([("polygon", [[0, 1, 2], [0, 2, 3, 4]])])
    np.testing.assert_array_equal(F, [[0, 1, 2], [0, 2, 3], [0, 3, 4]])


# ---------------------------------------------------------------------------------------------
# messages


def test_obj_index_zero_says_index_zero(tmp_path):
    path = tmp_path / "z.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n")
    with pytest.raises(ValueError) as info:
        read_mesh(path)
    msg = str(info.value)
    assert "index 0" in msg and "line 4" in msg and "-1" not in msg.split("(")[0]


def test_obj_relative_indices_resolve_against_the_vertices_above(tmp_path):
    path = tmp_path / "r.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 1 1 0\nf -3 -1 -2\n")
    V, F = read_mesh(path)
    np.testing.assert_array_equal(F, [[0, 1, 2], [1, 3, 2]])


def test_huge_indices_are_not_printed_in_full(tmp_path):
    for suffix, text in (
        (".obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 " + "9" * 300 + "\n"),
        (".off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 " + "9" * 300 + "\n"),
    ):
        path = tmp_path / f"big{suffix}"
        path.write_text(text)
        with pytest.raises(ValueError) as info:
            read_mesh(path)
        assert len(str(info.value)) < 300, str(info.value)


# ---------------------------------------------------------------------------------------------
# weld


def _stl_binary(path, facets):
    rec = np.zeros(len(facets), np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]))
    rec["v"] = facets
    path.write_bytes(b"x".ljust(80) + struct.pack("<I", len(facets)) + rec.tobytes())


def _stl_ascii(path, facets):
    out = ["solid t"]
    for tri in facets:
        out += ["facet normal 0 0 1", "outer loop"]
        out += ["vertex " + " ".join(repr(float(x)) for x in p) for p in tri]
        out += ["endloop", "endfacet"]
    path.write_text("\n".join(out + ["endsolid t"]) + "\n")


def test_weld_joins_stl_corners_a_rounding_error_apart(tmp_path):
    # a square of two facets whose shared corners differ by 3e-16 (as CAD exports write them)
    e = 3e-16
    facets = np.array(
        [[[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, e, 0], [1 + 2 * e, 1, 0], [0, 1, 0]]]
    )
    path = tmp_path / "cad.stl"
    _stl_ascii(path, facets)
    V0, F0 = read_mesh(path)
    assert V0.shape == (6, 3)  # exact join only: nothing joined
    np.testing.assert_array_equal(read_mesh(path, weld=0.0)[1], F0)  # the default is weld=0
    V, F, info = read_mesh_info(path, weld=1e-9)
    assert V.shape == (4, 3) and info.n_welded == 2 and info.n_file_vertices == 6
    np.testing.assert_array_equal(V, facets[0].tolist() + [[0, 1, 0]])  # first positions kept
    np.testing.assert_array_equal(F, [[0, 1, 2], [0, 2, 3]])
    assert info.weld == 1e-9 and info.weld_distance == pytest.approx(1e-9 * np.sqrt(2))
    # a tolerance below the gap joins nothing
    assert read_mesh_info(path, weld=1e-17)[2].n_welded == 0


def test_weld_works_for_every_format_and_keeps_order(tmp_path):
    path = tmp_path / "seam.obj"
    # a strip split at a seam: vertices 2 and 3 repeat 0 and 1 (within 1e-12)
    path.write_text(
        "v 0 0 0\nv 0 1 0\nv 1e-13 0 0\nv 0 1 1e-13\nv 1 0 0\nv 1 1 0\nv -1 0 0\nv -1 1 0\n"
        "f 3 5 6\nf 3 6 4\nf 7 1 2\nf 7 2 8\n"
    )
    V, F, info = read_mesh_info(path, weld=1e-9)
    assert info.n_welded == 2 and info.n_vertices == 6 and info.reader == "meshcurv obj reader"
    np.testing.assert_array_equal(
        V, [[0, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 0], [-1, 0, 0], [-1, 1, 0]]
    )
    np.testing.assert_array_equal(F, [[0, 2, 3], [0, 3, 1], [4, 0, 1], [4, 1, 5]])
    # without weld: the file's 8 vertices
    assert read_mesh(path)[0].shape == (8, 3)


def test_weld_removes_only_the_faces_it_collapses():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1e-12, 0, 0], [1, 1, 0]], float)
    F = np.array([[0, 1, 2], [0, 3, 2], [1, 4, 2], [2, 2, 4]])  # face 3 was degenerate already
    w = weld(V, F, 1e-9)
    assert w.n_merged == 1 and w.n_faces_removed == 1
    np.testing.assert_array_equal(w.faces, [[0, 1, 2], [1, 3, 2], [2, 2, 3]])
    # exact duplicates (and -0.0 / 0.0) join at any positive tolerance
    V2 = np.array([[0, 0, 0], [-0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    assert weld(V2, np.array([[0, 2, 3], [1, 3, 2]]), 1e-15).n_merged == 1
    # chains join transitively (single linkage)
    V3 = np.array([[0, 0, 0], [0.4, 0, 0], [0.8, 0, 0], [0, 10, 0]])
    assert weld(V3, np.array([[0, 1, 3], [1, 2, 3]]), 0.05).n_merged == 2


@pytest.mark.parametrize(
    "tol, error",
    [
        (-1e-9, ValueError),
        (1.0, ValueError),
        (float("nan"), ValueError),
        ("1e-9", TypeError),
        (True, TypeError),
    ],
)
def test_weld_tolerance_is_checked(tol, error):
    with pytest.raises(error, match="weld"):
        read_mesh(CORPUS / "stl_ascii.stl", weld=tol)


def test_weld_and_unwelded_stl_exclude_each_other():
    with pytest.raises(ValueError, match="weld_stl=False"):
        read_mesh(CORPUS / "stl_ascii.stl", weld=1e-9, weld_stl=False)


@pytest.mark.filterwarnings("ignore::meshcurv.io.MeshConversionWarning")
def test_weld_that_collapses_everything_is_an_error(tmp_path):
    with pytest.raises(ValueError, match="smaller tolerance"):
        read_mesh(CORPUS / "obj_polygons.obj", weld=0.9)


def test_weld_binary_stl_with_float32_rounding(tmp_path):
    a = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0]], np.float32)
    b = np.array([[0, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    b[0] = np.nextafter(np.float32(0), np.float32(1))  # 1.4e-45 from a's corner
    path = tmp_path / "f32.stl"
    _stl_binary(path, np.stack([a, b]))
    assert read_mesh(path)[0].shape == (5, 3)
    assert read_mesh(path, weld=1e-7)[0].shape == (4, 3)


# ---------------------------------------------------------------------------------------------
# which reader, and what happens without the optional packages


@pytest.mark.filterwarnings("ignore::meshcurv.io.MeshConversionWarning")
def test_read_mesh_info_names_the_reader_and_last_reader_follows(tmp_path):
    from meshcurv.io import read as read_module

    *_, info = read_mesh_info(CORPUS / "off_quads.off")
    assert info.reader == "meshcurv off reader" and read_module.last_reader == info.reader
    assert any("quad" in n for n in info.notes)
    with warnings.catch_warnings():
        warnings.simplefilter("error", MeshConversionWarning)
        with pytest.raises(MeshConversionWarning):
            read_mesh(CORPUS / "off_quads.off")


def test_own_readers_need_no_optional_package(tmp_path, monkeypatch):
    for mod in ("meshio", "plyfile", "trimesh"):
        monkeypatch.setitem(sys.modules, mod, None)
    for name in ("obj_vt_vn_counts_differ.obj", "off_comments.off", "npz_whole.npz"):  # no package
        V, F = read_mesh(CORPUS / name)
        assert V.shape == (8, 3)
    assert read_mesh(CORPUS / "ply_ascii_triangles.ply")[0].shape == (8, 3)
    assert read_mesh(CORPUS / "ply_binary_property_order.ply")[0].shape == (8, 3)
    with pytest.raises(MissingDependencyError, match=r"needs plyfile.*meshcurv\[io\]"):
        read_mesh(CORPUS / "ply_tristrips_binary.ply")
    for name in ("stl_ascii.stl", "stl_binary.stl"):
        assert read_mesh(CORPUS / name)[0].shape == (5, 3)
    vtk = tmp_path / "m.vtk"
    vtk.write_text("# vtk DataFile Version 4.2\n")
    with pytest.raises(MissingDependencyError, match="meshio"):
        read_mesh(vtk)


def test_gmsh_msh_files_are_read(tmp_path):
    import meshio

    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.5]])
    F = np.array([[0, 1, 2], [1, 3, 2]])
    path = tmp_path / "m.msh"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        meshio.write(path, meshio.Mesh(V, [("triangle", F)]), file_format="gmsh22", binary=False)
    V2, F2, info = read_mesh_info(path)
    np.testing.assert_array_equal(V2, V)
    np.testing.assert_array_equal(F2, F)
    assert info.reader.startswith("meshio")


@pytest.mark.filterwarnings("ignore::meshcurv.io.MeshConversionWarning")
@pytest.mark.parametrize(
    "name", ["obj_polygons.obj", "off_comments.off", "ply_tristrips_ascii.ply", "stl_binary.stl"]
)
def test_defaults_are_pinned(name):
    V, F = read_mesh(CORPUS / name)
    V2, F2 = read_mesh(CORPUS / name, weld=0.0, weld_stl=True)
    np.testing.assert_array_equal(V, V2)
    np.testing.assert_array_equal(F, F2)


def test_obj_line_continuations_and_comments_after_records(tmp_path):
    path = tmp_path / "c.obj"
    path.write_text("v 0 0 0 # origin\nv 1 \\\n 0 0\nv 0 1 0\nf 1 \\\n2 3 # the face\n")
    V, F = read_mesh(path)
    np.testing.assert_array_equal(V, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    np.testing.assert_array_equal(F, [[0, 1, 2]])


@pytest.mark.parametrize("end", ["\n", "\r\n"])
def test_ply_header_word_in_a_comment_and_no_final_newline(tmp_path, end):
    pytest.importorskip("plyfile")
    lines = [
        "ply",
        "format ascii 1.0",
        "comment the end_header line follows",
        "element vertex 3",
        "property float x",
        "property float y",
        "property float z",
        "element face 1",
        "property list uchar int vertex_indices",
        "end_header",
        "0 0 0",
        "1 0 0",
        "0 1 0",
        "3 0 1 2",
    ]
    path = tmp_path / "t.ply"
    path.write_bytes(end.join(lines).encode())  # the last number ends the file
    V, F = read_mesh(path)
    np.testing.assert_array_equal(F, [[0, 1, 2]])
    path.write_bytes(end.join(lines[:-1] + ["3 0 1"]).encode())
    with pytest.raises(ValueError, match="PLY|announces"):
        read_mesh(path)


def test_binary_stl_reader_gives_meshios_arrays(tmp_path):
    """Own binary STL reader: the arrays meshio gives (corners joined, first appearance)."""
    import meshio

    rng = np.random.default_rng(3)
    pool = rng.normal(size=(40, 3)).astype(np.float32)
    pool[0] = [0.0, 0.0, 0.0]
    pool[1] = [-0.0, 0.0, -0.0]  # joins with pool[0], as in meshio
    facets = pool[rng.integers(0, 40, size=(300, 3))]
    path = tmp_path / "r.stl"
    _stl_binary(path, facets)
    V, F, info = read_mesh_info(path)
    assert info.reader == "meshcurv binary stl reader"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = meshio.read(path)
    np.testing.assert_array_equal(V, m.points)
    np.testing.assert_array_equal(F, m.cells[0].data)
    with pytest.raises(ValueError, match="could not read|stl"):
        path.write_bytes(path.read_bytes()[:-7])  # no longer a binary size: read as ASCII
        read_mesh(path)


@pytest.mark.parametrize("suffix", [".obj", ".off"])
def test_a_byte_order_mark_does_not_hide_the_first_record(tmp_path, suffix):
    text = {
        ".obj": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        ".off": "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    }[suffix]
    path = tmp_path / f"bom{suffix}"
    path.write_bytes(b"\xef\xbb\xbf" + text.encode())
    V, F = read_mesh(path)
    assert V.shape == (3, 3) and F.tolist() == [[0, 1, 2]]


def test_ascii_stl_cut_anywhere_is_an_error_and_variants_read(tmp_path):
    whole = (CORPUS / "stl_ascii.stl").read_bytes()
    want = read_mesh(CORPUS / "stl_ascii.stl")
    path = tmp_path / "a.stl"
    for cut in range(0, len(whole) - len(b"endsolid test\n"), 5):
        path.write_bytes(whole[:cut])
        with pytest.raises(ValueError, match="STL|empty|facets"):
            read_mesh(path)
    # capitals, CRLF line ends, two solids in one file
    path.write_bytes(whole.upper().replace(b"\n", b"\r\n"))
    np.testing.assert_array_equal(read_mesh(path)[1], want[1])
    text = whole.decode()
    body = text[text.index("facet") : text.index("endsolid")]
    path.write_text("solid a\n" + body + "endsolid a\nsolid b\n" + body + "endsolid b\n")
    V, F = read_mesh(path)
    np.testing.assert_array_equal(V, want[0])
    np.testing.assert_array_equal(F, np.vstack([want[1], want[1]]))


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("collide", [False, True])
def test_exact_groups_match_numpy_unique(dtype, collide, monkeypatch):
    import importlib

    weld_module = importlib.import_module("meshcurv.io.welding")
    if collide:  # every hash equal: the coordinate sort must give the same groups
        monkeypatch.setattr(weld_module, "_HASH", (0, 0, 0))
    rng = np.random.default_rng(5)
    pool = rng.normal(size=(50, 3)).astype(dtype)
    pool[0], pool[1] = [0, 0, 0], [-0.0, 0, -0.0]
    P = pool[rng.integers(0, 50, size=2000)]
    group, first = weld_module.exact_groups(P)
    _, idx, inv = np.unique(P + dtype(0), axis=0, return_index=True, return_inverse=True)
    np.testing.assert_array_equal(np.sort(first), np.sort(idx))
    np.testing.assert_array_equal(first[group], idx[inv.ravel()])
    Q = P.copy()
    Q[[3, 7]] = np.nan  # NaN positions stay apart
    group, first = weld_module.exact_groups(Q)
    assert group[3] != group[7] and first[group[3]] == 3


def test_an_npz_holding_one_array_says_what_it_needs(tmp_path):
    path = tmp_path / "single.npz"
    with open(path, "wb") as fh:  # np.save to a file object: a .npy under an .npz name
        np.save(fh, np.zeros((3, 3)))
    with pytest.raises(ValueError, match=r"single\.npz holds a single array; an input \.npz needs"):
        read_mesh(path)


@pytest.mark.parametrize(
    ("name", "text", "detail"),
    [
        ("g.vtu", "<VTKFile type='UnstructuredGrid'><broken", "as vtu: "),
        (
            "g.vtk",
            "# vtk DataFile Version 4.2\nx\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n",
            "as vtk: ",
        ),
    ],
)
def test_files_meshio_cannot_parse_are_one_value_error(tmp_path, name, text, detail, capsys):
    pytest.importorskip("meshio")
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(ValueError, match=rf"^could not read .*{re.escape(name)} {detail}\S"):
        read_mesh(path)
    assert capsys.readouterr() == ("", "")  # meshio's own printing is swallowed
