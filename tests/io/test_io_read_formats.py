"""Random valid OBJ, OFF and PLY files, written in the layouts writers use, read back exactly."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from meshcurv.io import MeshConversionWarning, read_mesh_info

SETTINGS = settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


@st.composite
def polygon_meshes(draw):
    n = draw(st.integers(3, 12))
    V = np.array(
        draw(
            st.lists(
                st.tuples(*[st.floats(-1e3, 1e3, allow_subnormal=False)] * 3),
                min_size=n,
                max_size=n,
            )
        )
    )
    cells = draw(
        st.lists(st.lists(st.integers(0, n - 1), min_size=3, max_size=6), min_size=1, max_size=8)
    )
    return V, cells


def _fan(cells):
    return [[c[0], c[i], c[i + 1]] for c in cells for i in range(1, len(c) - 1)]


def _read(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshConversionWarning)
        return read_mesh_info(path)


def _check(path, V, cells, reader):
    V2, F2, info = _read(path)
    np.testing.assert_array_equal(V2, V)
    np.testing.assert_array_equal(F2, np.array(_fan(cells), dtype=np.int64).reshape(-1, 3))
    assert info.reader == reader


@SETTINGS
@given(
    mesh=polygon_meshes(),
    style=st.integers(0, 7),
    sep=st.sampled_from([" ", "  ", "\t"]),
    relative=st.booleans(),
    comments=st.booleans(),
)
def test_obj(tmp_path, mesh, style, sep, relative, comments):
    V, cells = mesh
    n = len(V)
    lines = ["# obj" if comments else "o x"]
    lines += [
        f"v{sep}" + sep.join(repr(float(x)) for x in p) + (" 1" if style & 4 else "") for p in V
    ]
    lines += ["vt 0 0", "vt 1 0", "vn 0 0 1"]
    for c in cells:
        idx = [i - n if relative else i + 1 for i in c]
        corner = ["{}", "{}/1", "{}//1", "{}/2/1"][style % 4]
        lines.append(
            "f" + sep + sep.join(corner.format(i) for i in idx) + (" # face" if comments else "")
        )
    path = tmp_path / "m.obj"
    path.write_text("\n".join(lines) + "\n")
    _check(path, V, cells, "meshcurv obj reader")


@SETTINGS
@given(
    mesh=polygon_meshes(),
    colours=st.booleans(),
    comments=st.booleans(),
    sep=st.sampled_from([" ", "  ", "\t"]),
)
def test_off(tmp_path, mesh, colours, comments, sep):
    V, cells = mesh
    lines = [
        "COFF" if colours else "OFF",
        f"{len(V)} {len(cells)} 0" + (" # n" if comments else ""),
    ]
    lines += [sep.join(repr(float(x)) for x in p) + (" 1 0 0 1" if colours else "") for p in V]
    lines += [
        sep.join(str(i) for i in [len(c), *c])
        + (" 255 0 0" if colours else "")
        + (" # f" if comments else "")
        for c in cells
    ]
    path = tmp_path / "m.off"
    path.write_text("\n".join(lines) + "\n")
    _check(path, V, cells, "meshcurv off reader")


@SETTINGS
@given(
    mesh=polygon_meshes(),
    fmt=st.sampled_from(["ascii", "binary_little_endian", "binary_big_endian"]),
    count=st.sampled_from(["u1", "i4", "u2"]),
    index=st.sampled_from(["int", "uint", "float", "int16"]),
)
def test_ply(tmp_path, mesh, fmt, count, index):
    pytest.importorskip("plyfile")
    import plyfile

    V, cells = mesh
    vertex = np.array([tuple(p) for p in V], dtype=[("x", "f8"), ("y", "f8"), ("z", "f8")])
    code = {"int": "i4", "uint": "u4", "float": "f4", "int16": "i2"}[index]
    face = np.empty(len(cells), dtype=[("vertex_indices", object)])
    face["vertex_indices"] = [np.array(c, dtype=code) for c in cells]
    data = plyfile.PlyData(
        [
            plyfile.PlyElement.describe(vertex, "vertex"),
            plyfile.PlyElement.describe(
                face,
                "face",
                len_types={"vertex_indices": count},
                val_types={"vertex_indices": code},
            ),
        ],
        text=fmt == "ascii",
        byte_order={"binary_big_endian": ">"}.get(fmt, "<"),
    )
    path = tmp_path / "m.ply"
    data.write(str(path))
    _check(path, V, cells, _read(path)[2].reader)
    assert _read(path)[2].reader.startswith("plyfile")
