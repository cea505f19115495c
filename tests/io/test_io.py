"""Reading meshes (vertex order kept), writing fields (round trips), duck-typed mesh objects."""

from __future__ import annotations

import os
import warnings

import numpy as np
import pytest

import meshcurv
from meshcurv.io import (
    MeshConversionWarning,
    MissingDependencyError,
    cells_to_triangles,
    curvature_fields,
    mesh_arrays,
    read_mesh,
    write_fields,
)
from meshcurv.reference import meshes

# ---------------------------------------------------------------------------------------------
# fixtures


@pytest.fixture(scope="module")
def torus():
    return meshes.torus(n_major=16, n_minor=8)


@pytest.fixture(scope="module")
def result(torus):
    return meshcurv.compute_curvatures(torus.vertices, torus.faces)


# Vertices listed in a scrambled order, with two pairs of duplicate positions (0/5 and 2/6) that
# faces use separately, and one vertex (7) that no face uses: a reader that merges, reorders or
# drops vertices changes these arrays.
DUP_V = np.array(
    [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.5],
        [2.0, 0.5, 0.25],
        [0.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [9.0, 9.0, 9.0],
    ]
)
DUP_F = np.array([[3, 0, 2], [1, 2, 0], [5, 1, 4], [4, 6, 5]])


def _xyz(p):
    return " ".join(repr(float(x)) for x in p)


def _write_obj(path, V, F):
    lines = [f"v {_xyz(p)}" for p in V] + [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in F]
    path.write_text("\n".join(lines) + "\n")


def _write_off(path, V, F):
    lines = ["OFF", f"{len(V)} {len(F)} 0"]
    lines += [_xyz(p) for p in V] + [f"3 {a} {b} {c}" for a, b, c in F]
    path.write_text("\n".join(lines) + "\n")


def _write_ply(path, V, F):
    head = [
        "ply",
        "format ascii 1.0",
        f"element vertex {len(V)}",
        "property double x",
        "property double y",
        "property double z",
        f"element face {len(F)}",
        "property list uchar int vertex_indices",
        "end_header",
    ]
    body = [_xyz(p) for p in V] + [f"3 {a} {b} {c}" for a, b, c in F]
    path.write_text("\n".join(head + body) + "\n")


def _write_stl(path, facets):
    out = ["solid test"]
    for tri in facets:
        out += ["facet normal 0 0 0", " outer loop"]
        out += [f"  vertex {_xyz(p)}" for p in tri]
        out += [" endloop", "endfacet"]
    out.append("endsolid test")
    path.write_text("\n".join(out) + "\n")


# ---------------------------------------------------------------------------------------------
# reading keeps the file's vertices


@pytest.mark.parametrize("suffix", [".obj", ".off", ".ply"])
def test_vertex_order_and_duplicates_are_kept(tmp_path, suffix):
    pytest.importorskip("meshio")
    path = tmp_path / f"dup{suffix}"
    {".obj": _write_obj, ".off": _write_off, ".ply": _write_ply}[suffix](path, DUP_V, DUP_F)
    V, F = read_mesh(path)
    assert V.dtype == np.float64 and F.dtype == np.int64
    np.testing.assert_array_equal(V, DUP_V)
    np.testing.assert_array_equal(F, DUP_F)


def test_stl_welds_identical_corners_in_order_of_first_appearance(tmp_path):
    pytest.importorskip("meshio")
    a, b, c, d = [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.25]
    facets = [[c, a, b], [a, c, d], [d, c, [0.5, 2.0, 0.0]]]
    path = tmp_path / "two.stl"
    _write_stl(path, facets)
    V, F = read_mesh(path)
    np.testing.assert_array_equal(V, [c, a, b, d, [0.5, 2.0, 0.0]])
    np.testing.assert_array_equal(F, [[0, 1, 2], [1, 0, 3], [3, 0, 4]])
    # the raw facet corners, in file order
    V2, F2 = read_mesh(path, weld_stl=False)
    np.testing.assert_array_equal(V2, np.array(facets).reshape(-1, 3))
    np.testing.assert_array_equal(F2, np.arange(9).reshape(3, 3))


def test_quads_and_polygons_are_triangulated_in_place_with_a_note(tmp_path):
    pytest.importorskip("meshio")
    path = tmp_path / "poly.obj"
    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [3, 1, 0], [2, 2, 0.0]])
    lines = [f"v {x} {y} {z}" for x, y, z in V]
    lines += ["f 1 2 3 4", "f 2 5 3", "f 2 5 6 7 3"]
    path.write_text("\n".join(lines) + "\n")
    with pytest.warns(MeshConversionWarning) as record:
        V2, F = read_mesh(path)
    messages = " ".join(str(w.message) for w in record)
    assert "1 quad(s) into 2 triangles" in messages
    assert "1 polygon(s)" in messages and "3 triangles" in messages
    np.testing.assert_array_equal(V2, V)
    np.testing.assert_array_equal(
        F, [[0, 1, 2], [0, 2, 3], [1, 4, 2], [1, 4, 5], [1, 5, 6], [1, 6, 2]]
    )


def test_cells_that_are_not_surfaces_are_reported_or_rejected():
    tris = np.array([[0, 1, 2]])
    with pytest.warns(MeshConversionWarning, match=r"skipped .*4 line.*2 tetra"):
        F = cells_to_triangles([("triangle", tris), ("line", np.zeros((4, 2), int)),
                                ("tetra", np.zeros((2, 4), int))])  # fmt: skip
    np.testing.assert_array_equal(F, tris)
    with pytest.raises(ValueError, match=r"no triangles.*2 tetra.*boundary surface"):
        cells_to_triangles({"tetra": np.zeros((2, 4), int)})
    with pytest.warns(MeshConversionWarning, match="higher-order"):
        F = cells_to_triangles([("triangle6", np.array([[0, 1, 2, 3, 4, 5]]))])
    np.testing.assert_array_equal(F, tris)


def test_npz_input_needs_no_meshio(tmp_path, monkeypatch):
    monkeypatch.setitem(__import__("sys").modules, "meshio", None)
    path = tmp_path / "m.npz"
    np.savez(path, vertices=DUP_V, faces=DUP_F)
    V, F = read_mesh(path)
    np.testing.assert_array_equal(V, DUP_V)
    np.testing.assert_array_equal(F, DUP_F)
    with pytest.raises(MissingDependencyError, match=r"pip install 'meshcurv\[io\]'"):
        read_mesh(_touch(tmp_path / "m.vtk", "# vtk DataFile Version 4.2\n"))
    with pytest.raises(MissingDependencyError, match="meshio"):
        write_fields(tmp_path / "o.vtu", DUP_V, DUP_F, {})
    write_fields(tmp_path / "o.ply", DUP_V, DUP_F, {"a": np.arange(len(DUP_V))})  # NumPy alone
    V, F = read_mesh(tmp_path / "o.ply")
    np.testing.assert_array_equal(V, DUP_V)


def _touch(path, text=""):
    path.write_text(text)
    return path


def test_read_errors(tmp_path):
    pytest.importorskip("meshio")
    with pytest.raises(FileNotFoundError, match="no such file"):
        read_mesh(tmp_path / "missing.stl")
    with pytest.raises(ValueError, match=r"unknown mesh format '\.xyz'"):
        read_mesh(_touch(tmp_path / "a.xyz", "1 2 3\n"))
    with pytest.raises(ValueError, match="empty"):
        read_mesh(_touch(tmp_path / "e.stl"))
    with pytest.raises(ValueError, match="no triangles"):
        read_mesh(_touch(tmp_path / "pts.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"))
    with pytest.raises(ValueError, match="could not read"):
        read_mesh(_touch(tmp_path / "bad.off", "not an off file\n"))
    np.savez(tmp_path / "nofaces.npz", vertices=DUP_V)
    with pytest.raises(ValueError, match=r"lacks the array\(s\) \['faces'\]"):
        read_mesh(tmp_path / "nofaces.npz")
    with pytest.raises(ValueError, match="is a folder"):
        read_mesh(tmp_path)


# ---------------------------------------------------------------------------------------------
# writing: round trips


def _assert_same(got, want):
    got = np.asarray(got)
    want = np.asarray(want)
    if want.dtype == bool:
        want = want.astype(np.uint8)
        got = got.astype(np.uint8)
    np.testing.assert_array_equal(got, want)


def test_round_trip_npz(tmp_path, torus, result):
    path = write_fields(tmp_path / "c.npz", torus.vertices, torus.faces, result)
    with np.load(path) as data:
        np.testing.assert_array_equal(data["vertices"], torus.vertices)
        np.testing.assert_array_equal(data["faces"], torus.faces)
        for name, arr in result.as_dict().items():
            assert data[name].dtype == arr.dtype, name
            np.testing.assert_array_equal(data[name], arr)


def test_round_trip_csv(tmp_path, torus, result):
    quantities = ["gaussian", "mean", "k1", "k2", "normals", "is_boundary", "flags"]
    path = write_fields(tmp_path / "c.csv", torus.vertices, torus.faces, result,
                        quantities=quantities)  # fmt: skip
    table = np.genfromtxt(path, delimiter=",", names=True)
    assert table.shape == (torus.n_vertices,)
    np.testing.assert_array_equal(table["vertex"], np.arange(torus.n_vertices))
    for j, axis in enumerate("xyz"):
        np.testing.assert_array_equal(table[axis], torus.vertices[:, j])
        np.testing.assert_array_equal(table["n" + axis], result.normals[:, j])
    for name in ("gaussian", "mean", "k1", "k2", "is_boundary", "flags"):
        _assert_same(table[name], getattr(result, name))
    header = path.read_text().splitlines()[0].split(",")
    assert header[:4] == ["vertex", "x", "y", "z"]


def test_round_trip_ply(tmp_path, torus, result):
    plyfile = pytest.importorskip("plyfile")
    path = write_fields(tmp_path / "c.ply", torus.vertices, torus.faces, result)
    ply = plyfile.PlyData.read(str(path))
    vertex = ply["vertex"].data
    for j, axis in enumerate("xyz"):
        np.testing.assert_array_equal(vertex[axis], torus.vertices[:, j])
        np.testing.assert_array_equal(vertex["n" + axis], result.normals[:, j])
        np.testing.assert_array_equal(vertex[f"dir1_{axis}"], result.dir1[:, j])
    for name, arr in result.as_dict().items():
        if arr.ndim == 1:
            _assert_same(vertex[name], arr)
    faces = np.vstack(ply["face"].data["vertex_indices"])
    np.testing.assert_array_equal(faces, torus.faces)


def test_ply_records_equal_meshio_records(tmp_path, torus, result):
    """The same bytes after the header as meshio's PLY writer, and the same properties."""
    meshio = pytest.importorskip("meshio")
    from meshcurv.io.write import _columns

    path = write_fields(tmp_path / "c.ply", torus.vertices, torus.faces, result)
    ref = tmp_path / "ref.ply"
    cells = [("triangle", torus.faces.astype(np.int32))]
    meshio.write(ref, meshio.Mesh(torus.vertices, cells, point_data=_columns(result.as_dict())))

    def split(p):
        data = p.read_bytes()
        end = data.index(b"end_header\n") + len(b"end_header\n")
        lines = [x for x in data[:end].split(b"\n") if not x.startswith(b"comment")]
        return lines, data[end:]

    (ours, body), (theirs, ref_body) = split(path), split(ref)
    assert ours == theirs
    assert body == ref_body


def test_ply_field_dtypes(tmp_path, torus):
    plyfile = pytest.importorskip("plyfile")
    n = torus.n_vertices
    fields = {
        "half": np.linspace(0, 1, n).astype(np.float16),
        "single": np.linspace(0, 1, n).astype(np.float32),
        "small": np.arange(n, dtype=np.int16),
        "label": np.arange(n, dtype=np.int64) - 5,  # fits int32
        "big_unsigned": np.full(n, 2**32 - 1, np.uint64),  # fits uint32 only
        "yes": np.arange(n) % 2 == 0,
    }
    path = write_fields(tmp_path / "d.ply", torus.vertices, torus.faces, fields)
    vertex = plyfile.PlyData.read(str(path))["vertex"].data
    expect = {"half": "f4", "single": "f4", "small": "i2", "label": "i4", "big_unsigned": "u4"}
    for name, code in {**expect, "yes": "u1"}.items():
        assert vertex.dtype[name].str[1:] == code, name
        np.testing.assert_array_equal(vertex[name], fields[name].astype(vertex.dtype[name]))
    np.testing.assert_array_equal(vertex["label"], fields["label"])
    np.testing.assert_array_equal(vertex["big_unsigned"], fields["big_unsigned"])
    with pytest.raises(ValueError, match=r"field 'wide' holds integers beyond 32 bits.*\.npz"):
        write_fields(tmp_path / "e.ply", torus.vertices, torus.faces, {"wide": np.full(n, 2**40)})
    assert not (tmp_path / "e.ply").exists() and sorted(os.listdir(tmp_path)) == ["d.ply"]


@pytest.mark.parametrize("suffix", [".vtu", ".vtk"])
def test_round_trip_vtk(tmp_path, torus, result, suffix):
    meshio = pytest.importorskip("meshio")
    path = write_fields(tmp_path / f"c{suffix}", torus.vertices, torus.faces, result)
    mesh = meshio.read(path)
    np.testing.assert_array_equal(mesh.points, torus.vertices)
    np.testing.assert_array_equal(mesh.get_cells_type("triangle"), torus.faces)
    for name, arr in result.as_dict().items():
        assert mesh.point_data[name].shape == arr.shape, name
        _assert_same(mesh.point_data[name], arr)


def test_nan_values_survive_csv_and_npz(tmp_path):
    V, F = DUP_V, DUP_F
    fields = {"k": np.array([np.nan, 1.5, -np.inf, 0, 1e-300, 2, 3, np.nan])}
    write_fields(tmp_path / "n.csv", V, F, fields)
    table = np.genfromtxt(tmp_path / "n.csv", delimiter=",", names=True)
    np.testing.assert_array_equal(table["k"], fields["k"])


def test_write_errors(tmp_path, torus):
    V, F = torus.vertices, torus.faces
    good = {"mean": np.zeros(len(V))}
    with pytest.raises(ValueError, match=r"unknown output format '\.txt'.*\.ply"):
        write_fields(tmp_path / "a.txt", V, F, good)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        write_fields(tmp_path / "no" / "a.npz", V, F, good)
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        write_fields(tmp_path / "a.npz", V, F, {"mean": np.zeros(3)})
    with pytest.raises(ValueError, match="unknown quantity bogus; available: mean"):
        write_fields(tmp_path / "a.npz", V, F, good, quantities=["bogus"])
    with pytest.raises(ValueError, match="clash"):
        write_fields(tmp_path / "a.csv", V, F, {"x": np.zeros(len(V))})
    assert list(tmp_path.iterdir()) == []


def test_writes_are_atomic(tmp_path, torus, monkeypatch):
    V, F = torus.vertices, torus.faces
    target = tmp_path / "c.npz"
    target.write_bytes(b"previous content")

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(np, "savez", broken)
    with pytest.raises(OSError, match="No space"):
        write_fields(target, V, F, {"mean": np.zeros(len(V))})
    assert target.read_bytes() == b"previous content"
    assert [p.name for p in tmp_path.iterdir()] == ["c.npz"]  # no temporary file left
    monkeypatch.undo()
    write_fields(target, V, F, {"mean": np.zeros(len(V))})
    assert oct(target.stat().st_mode & 0o777) == oct(0o666 & ~_umask())


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_curvature_fields_selects_in_order(result):
    fields = curvature_fields(result, ["k2", "mean"])
    assert list(fields) == ["k2", "mean"]
    assert "shape_index" in curvature_fields(result)
    with pytest.raises(TypeError, match="dict of arrays"):
        curvature_fields(42)


# ---------------------------------------------------------------------------------------------
# duck-typed mesh objects (stand-ins; the real packages only where installed)


class TrimeshLike:
    def __init__(self, V, F):
        self.vertices, self.faces = V, F


class Open3DLike:
    def __init__(self, V, F):
        self.vertices, self.triangles = list(map(tuple, V)), list(map(tuple, F))


class CellBlockLike:
    def __init__(self, type, data):
        self.type, self.data = type, data


class MeshioLike:
    def __init__(self, points, cells):
        self.points, self.cells = points, cells


class PolyDataLike:
    def __init__(self, points, faces):
        self.points, self.faces = points, faces


def test_mesh_arrays_trimesh_and_open3d_like():
    for obj in (TrimeshLike(DUP_V, DUP_F), Open3DLike(DUP_V, DUP_F)):
        V, F = mesh_arrays(obj)
        np.testing.assert_array_equal(V, DUP_V)
        np.testing.assert_array_equal(F, DUP_F)


def test_mesh_arrays_meshio_like():
    quad = np.array([[0, 1, 2, 3]])
    cells = [CellBlockLike("triangle", DUP_F), CellBlockLike("quad", quad),
             CellBlockLike("vertex", np.array([[7]]))]  # fmt: skip
    with pytest.warns(MeshConversionWarning) as record:
        V, F = mesh_arrays(MeshioLike(DUP_V, cells))
    assert any("quad" in str(w.message) for w in record)
    assert any("1 vertex" in str(w.message) for w in record)
    np.testing.assert_array_equal(F, np.vstack([DUP_F, [[0, 1, 2], [0, 2, 3]]]))
    V, F = mesh_arrays(MeshioLike(DUP_V, {"triangle": DUP_F}))  # old meshio: a dict
    np.testing.assert_array_equal(F, DUP_F)
    with pytest.warns(MeshConversionWarning, match="2-D"):
        V, F = mesh_arrays(MeshioLike(DUP_V[:, :2], [("triangle", DUP_F)]))
    np.testing.assert_array_equal(V[:, 2], 0.0)


def test_mesh_arrays_pyvista_like():
    flat = np.column_stack([np.full(len(DUP_F), 3), DUP_F]).ravel()
    V, F = mesh_arrays(PolyDataLike(DUP_V, flat))
    np.testing.assert_array_equal(F, DUP_F)
    mixed = np.concatenate([[4, 0, 1, 2, 3], flat])
    with pytest.raises(ValueError, match=r"not all triangles.*3, 4 corners.*triangulate\(\)"):
        mesh_arrays(PolyDataLike(DUP_V, mixed))
    with pytest.raises(ValueError, match="no faces"):
        mesh_arrays(PolyDataLike(DUP_V, np.array([], int)))


def test_mesh_arrays_rejects_other_objects():
    with pytest.raises(TypeError, match="vertices/faces.*points/cells.*points/faces"):
        mesh_arrays(object())
    with pytest.raises(TypeError, match="no faces"):
        mesh_arrays(DUP_V)
    with pytest.raises(ValueError, match="UnstructuredGrid"):
        mesh_arrays(MeshioLike(DUP_V, np.array([3, 0, 1, 2])))
    with pytest.raises(ValueError, match="only 8 vertices"):
        mesh_arrays(TrimeshLike(DUP_V, DUP_F + 5))


def test_compute_curvatures_accepts_mesh_objects(torus):
    want = meshcurv.compute_curvatures(torus.vertices, torus.faces)
    flat = np.column_stack([np.full(torus.n_faces, 3), torus.faces]).ravel()
    for obj in (
        TrimeshLike(torus.vertices, torus.faces),
        MeshioLike(torus.vertices, [CellBlockLike("triangle", torus.faces)]),
        PolyDataLike(torus.vertices, flat),
    ):
        got = meshcurv.compute_curvatures(obj)
        np.testing.assert_array_equal(got.mean, want.mean)
        np.testing.assert_array_equal(got.k1, want.k1)


def test_real_meshio_mesh(torus):
    meshio = pytest.importorskip("meshio")
    mesh = meshio.Mesh(torus.vertices, [("triangle", torus.faces)])
    V, F = mesh_arrays(mesh)
    np.testing.assert_array_equal(V, torus.vertices)
    np.testing.assert_array_equal(F, torus.faces)


def test_real_trimesh(torus):
    trimesh = pytest.importorskip("trimesh")
    mesh = trimesh.Trimesh(torus.vertices, torus.faces, process=False)
    V, F = mesh_arrays(mesh)
    np.testing.assert_array_equal(V, torus.vertices)
    np.testing.assert_array_equal(F, torus.faces)


def test_real_pyvista(torus):
    pv = pytest.importorskip("pyvista")
    flat = np.column_stack([np.full(torus.n_faces, 3), torus.faces]).ravel()
    V, F = mesh_arrays(pv.PolyData(torus.vertices, flat))
    np.testing.assert_array_equal(F, torus.faces)


def test_no_warnings_for_plain_triangle_files(tmp_path):
    pytest.importorskip("meshio")
    path = tmp_path / "t.obj"
    _write_obj(path, DUP_V, DUP_F)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        read_mesh(path)
