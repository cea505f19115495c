"""Writing fields: VTK PolyData, shortest-repr CSV, field names that read back, safe targets."""

from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from meshcurv import compute_curvatures
from meshcurv.io import check_writable_target, write_fields
from meshcurv.reference import meshes


@pytest.fixture(scope="module")
def torus():
    return meshes.torus(n_major=16, n_minor=8)


@pytest.fixture(scope="module")
def result(torus):
    return compute_curvatures(torus.vertices, torus.faces)


def _read_vtp(path):
    """Parse a raw-appended .vtp with NumPy alone: ``(points, faces, point_data)``."""
    data = path.read_bytes()
    start = data.index(b'<AppendedData encoding="raw">')
    head = data[:start].decode() + "</VTKFile>"
    blob = data[data.index(b"_", start) + 1 :]
    root = ET.fromstring(head)
    assert root.get("type") == "PolyData" and root.get("header_type") == "UInt64"
    types = {"Float64": "<f8", "Float32": "<f4", "Int64": "<i8", "UInt8": "<u1", "UInt16": "<u2",
             "Int32": "<i4", "Int8": "<i1"}  # fmt: skip

    def array(el):
        off = int(el.get("offset"))
        nbytes = int(np.frombuffer(blob, "<u8", 1, off)[0])
        arr = np.frombuffer(
            blob, types[el.get("type")], nbytes // np.dtype(types[el.get("type")]).itemsize, off + 8
        )
        k = int(el.get("NumberOfComponents", "1"))
        return arr.reshape(-1, k) if k > 1 else arr

    piece = root.find("PolyData/Piece")
    points = array(piece.find("Points/DataArray"))
    polys = {el.get("Name"): array(el) for el in piece.find("Polys")}
    assert np.array_equal(polys["offsets"], np.arange(3, 3 * len(polys["offsets"]) + 1, 3))
    fields = {el.get("Name"): array(el) for el in piece.find("PointData")}
    assert int(piece.get("NumberOfPoints")) == len(points)
    return points, polys["connectivity"].reshape(-1, 3), fields, piece.find("PointData")


def test_vtp_holds_the_surface_and_every_field(tmp_path, torus, result):
    path = write_fields(tmp_path / "c.vtp", torus.vertices, torus.faces, result)
    points, faces, fields, point_data = _read_vtp(path)
    np.testing.assert_array_equal(points, torus.vertices)
    np.testing.assert_array_equal(faces, torus.faces)
    expected = {k: np.asarray(v) for k, v in result.as_dict().items()}
    for name, want in expected.items():
        got = fields[name]
        assert got.shape == want.shape, name
        np.testing.assert_array_equal(got, want.astype(got.dtype), err_msg=name)
    assert fields["is_boundary"].dtype == np.uint8 and fields["flags"].dtype == np.uint16
    assert point_data.get("Normals") == "normals"


def test_vtp_reads_in_pyvista_as_a_surface_with_its_fields(tmp_path, torus, result):
    pv = pytest.importorskip("pyvista")
    path = write_fields(tmp_path / "c.vtp", torus.vertices, torus.faces, result)
    mesh = pv.read(path)
    assert isinstance(mesh, pv.PolyData) and mesh.is_all_triangles
    assert mesh.n_points == torus.n_vertices and mesh.n_cells == len(torus.faces)
    np.testing.assert_array_equal(mesh.faces.reshape(-1, 4)[:, 1:], torus.faces)
    for name in ("gaussian", "mean", "k1", "k2", "flags", "shape_class"):
        np.testing.assert_array_equal(mesh.point_data[name], np.asarray(getattr(result, name)))
    assert mesh.point_data["dir1"].shape == (torus.n_vertices, 3)
    np.testing.assert_array_equal(mesh.point_data["normals"], result.normals)


def test_vtp_reads_in_vtk(tmp_path, torus, result):
    vtk = pytest.importorskip("vtk")
    path = write_fields(
        tmp_path / "c.vtp", torus.vertices, torus.faces, result, quantities=["mean", "normals"]
    )
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    poly = reader.GetOutput()
    assert poly.GetNumberOfPolys() == len(torus.faces)
    assert poly.GetPointData().GetNormals().GetName() == "normals"
    mean = poly.GetPointData().GetArray("mean")
    assert [mean.GetValue(i) for i in range(3)] == result.mean[:3].tolist()


def test_vtp_keeps_odd_but_valid_names_and_dtypes(tmp_path):
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    F = np.array([[0, 1, 2]])
    fields = {"a<&>b": np.array([1, 2, 3], np.int8), "f32": np.array([0.1, 0.2, 0.3], np.float32),
              "vec2": np.ones((3, 2))}  # fmt: skip
    _, _, got, _ = _read_vtp(write_fields(tmp_path / "o.vtp", V, F, fields))
    assert set(got) == set(fields)
    for name, want in fields.items():
        np.testing.assert_array_equal(got[name], want)


# ---------------------------------------------------------------------------------------------
# CSV


def test_csv_floats_are_the_shortest_text_that_reads_back(tmp_path, rng):
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    F = np.array([[0, 1, 2]])
    fields = {"k": np.array([-0.03783, 0.1, 1e300]), "n": np.array([np.nan, -np.inf, -0.0]),
              "f32": np.array([0.1, 1 / 3, 2.5], np.float32)}  # fmt: skip
    path = write_fields(tmp_path / "o.csv", V, F, fields)
    lines = path.read_text().splitlines()
    assert lines[0] == "vertex,x,y,z,k,n,f32"
    assert lines[1:] == ["0,0.0,0.0,0.0,-0.03783,nan,0.1", "1,1.0,0.0,0.0,0.1,-inf,0.33333334",
                         "2,0.0,1.0,0.0,1e+300,-0.0,2.5"]  # fmt: skip
    # random doubles over many magnitudes read back exactly
    x = rng.standard_normal(5000) * 10.0 ** rng.integers(-300, 300, 5000)
    Vr = np.zeros((5000, 3))
    Fr = np.array([[0, 1, 2]])
    write_fields(tmp_path / "r.csv", Vr, Fr, {"v": x, "flag": np.arange(5000) % 7 == 0})
    table = np.genfromtxt(tmp_path / "r.csv", delimiter=",", names=True)
    np.testing.assert_array_equal(table["v"], x)
    np.testing.assert_array_equal(table["flag"], np.arange(5000) % 7 == 0)


def test_csv_of_many_rows_is_written_in_chunks(tmp_path, monkeypatch):
    import meshcurv.io.write as write

    monkeypatch.setattr(write, "_CSV_CHUNK", 7)
    n = 50
    V = np.column_stack([np.arange(n) / 3.0, np.zeros(n), np.zeros(n)])
    F = np.array([[0, 1, 2]])
    write_fields(tmp_path / "o.csv", V, F, {"m": np.arange(n) * 0.1})
    lines = (tmp_path / "o.csv").read_text().splitlines()
    assert (
        len(lines) == n + 1 and lines[-1] == f"{n - 1},{(n - 1) / 3.0!r},0.0,0.0,{(n - 1) * 0.1!r}"
    )


# ---------------------------------------------------------------------------------------------
# field names


@pytest.mark.parametrize("suffix", [".csv", ".ply", ".vtp", ".npz", ".vtu"])
@pytest.mark.parametrize("name", ["a,b", "a b", "a\nb", "tab\there", "", "quote'", 'dq"'])
def test_field_names_that_would_not_read_back_are_rejected(tmp_path, name, suffix):
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    with pytest.raises(ValueError, match="cannot be written: names must be"):
        write_fields(tmp_path / f"o{suffix}", V, [[0, 1, 2]], {name: np.zeros(3)})
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("suffix", [".csv", ".ply"])
def test_columns_that_collide_after_splitting_vectors_are_rejected(tmp_path, suffix):
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    fields = {"normals": np.ones((3, 3)), "nx": np.zeros(3)}
    with pytest.raises(ValueError, match=r"'normals' and 'nx' both give a column named 'nx'"):
        write_fields(tmp_path / f"o{suffix}", V, [[0, 1, 2]], fields)
    with pytest.raises(ValueError, match="'d_y'"):
        write_fields(
            tmp_path / f"o{suffix}", V, [[0, 1, 2]], {"d_y": np.zeros(3), "d": np.ones((3, 3))}
        )
    assert list(tmp_path.iterdir()) == []
    # in formats that keep vectors whole, the same names are fine
    write_fields(tmp_path / "o.vtp", V, [[0, 1, 2]], fields)


# ---------------------------------------------------------------------------------------------
# targets


def test_write_fields_never_replaces_a_link_or_a_read_only_file(tmp_path):
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    good = {"m": np.zeros(3)}
    other = tmp_path / "other.csv"
    other.write_text("other\n")
    link = tmp_path / "link.csv"
    link.symlink_to(other)
    with pytest.raises(FileExistsError, match="symbolic link"):
        write_fields(link, V, [[0, 1, 2]], good)
    assert link.is_symlink() and other.read_text() == "other\n"
    locked = tmp_path / "locked.csv"
    locked.write_text("locked\n")
    os.chmod(locked, 0o444)
    with pytest.raises(PermissionError, match="read-only"):
        write_fields(locked, V, [[0, 1, 2]], good)
    assert locked.read_text() == "locked\n"
    with pytest.raises(FileExistsError, match="exists"):
        write_fields(other, V, [[0, 1, 2]], good, overwrite=False)
    write_fields(other, V, [[0, 1, 2]], good)  # the library default replaces a plain file
    assert other.read_text().startswith("vertex,")
    with pytest.raises(IsADirectoryError):
        check_writable_target(tmp_path)
    leftovers = [p.name for p in tmp_path.iterdir() if re.match(r"\..*\.part$", p.name)]
    assert leftovers == []


# ---------------------------------------------------------------------------------------------
# dtypes VTK lacks, column names, bad fields


TRIANGLE = (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]]), np.array([[0, 1, 2]]))


def test_vtp_converts_half_and_long_double_floats(tmp_path):
    fields = {
        "half": np.array([0.5, 1.5, -2.0], np.float16),
        "long": np.array([1.0, 2.0, 3.0], np.longdouble),
    }
    _, _, got, point_data = _read_vtp(write_fields(tmp_path / "o.vtp", *TRIANGLE, fields))
    types = {el.get("Name"): el.get("type") for el in point_data}
    assert types["half"] == "Float32"  # VTK has no 16-bit float
    if np.dtype(np.longdouble).itemsize > 8:
        assert types["long"] == "Float64"  # nor an 80/128-bit one
    np.testing.assert_array_equal(got["half"], [0.5, 1.5, -2.0])
    np.testing.assert_array_equal(got["long"], [1.0, 2.0, 3.0])


def test_csv_columns_of_vectors_that_are_not_3d(tmp_path):
    uv = np.array([[0.0, 1.0], [2.0, 3.0], [4.0, 5.0]])
    text = write_fields(tmp_path / "o.csv", *TRIANGLE, {"uv": uv}).read_text().splitlines()
    assert text[0] == "vertex,x,y,z,uv_0,uv_1"
    assert text[2] == "1,1.0,0.0,0.0,2.0,3.0"


def test_fields_of_text_are_rejected(tmp_path):
    with pytest.raises(TypeError, match=r"field 'label' has dtype <U1; use numbers or booleans"):
        write_fields(tmp_path / "o.npz", *TRIANGLE, {"label": np.array(["a", "b", "c"])})
    assert not list(tmp_path.iterdir())


def test_a_name_too_long_for_the_temporary_is_a_clear_error(tmp_path):
    """The temporary's name is longer than the target's: the message names the target."""
    path = tmp_path / ("m" * 240 + ".npz")  # a valid name; its temporary is not
    with pytest.raises(OSError, match=r"cannot write .*mmmm\.npz: File name too long"):
        write_fields(path, *TRIANGLE, {"a": np.zeros(3)})
    assert not list(tmp_path.iterdir())


def test_without_hard_links_no_clobber_still_refuses_an_existing_file(tmp_path, monkeypatch):
    from meshcurv.io.write import atomic_path

    def no_links(src, dst):
        raise OSError(1, "Operation not permitted")  # FAT, some network shares

    monkeypatch.setattr(os, "link", no_links)
    target = tmp_path / "o.txt"
    with atomic_path(target, overwrite=False) as tmp:
        tmp.write_text("new")
    assert target.read_text() == "new"
    with pytest.raises(FileExistsError, match=r"late\.txt exists; pass --overwrite to replace it"):
        with atomic_path(tmp_path / "late.txt", overwrite=False) as tmp:
            tmp.write_text("mine")
            (tmp_path / "late.txt").write_text("theirs")  # appears while writing
    assert (tmp_path / "late.txt").read_text() == "theirs"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["late.txt", "o.txt"]


def test_stale_temporaries_of_unknown_processes(tmp_path):
    from meshcurv.io.write import STALE_AFTER, remove_stale_temporaries

    huge = tmp_path / ".a.npz.meshcurv-9999999999-0123abcd.part"  # a pid no kernel gives out
    zero = tmp_path / ".b.npz.meshcurv-0-0123abcd.part"  # never a real writer
    for p in (huge, zero):
        p.write_bytes(b"x")
    now = huge.stat().st_mtime
    assert remove_stale_temporaries(tmp_path, now=now) == [zero]  # cannot tell: kept while fresh
    assert remove_stale_temporaries(tmp_path, now=now + STALE_AFTER + 1) == [huge]
    assert remove_stale_temporaries(tmp_path / "missing") == []
