"""``meshcurv compute IN -o OUT.zarr --chunks N``: one mesh in pieces, a binary PLY mapped."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import meshcurv
from meshcurv.cli.main import main
from meshcurv.io.ply_rows import binary_ply_rows
from meshcurv.reference.meshes import torus
from meshcurv.scale.chunked import open_store


def _ply(tmp_path, name="t.ply", mesh=None):
    mesh = mesh or torus(40, 20, jitter=0.2, seed=3)
    path = tmp_path / name
    meshcurv.write_fields(path, mesh.vertices, mesh.faces, {})
    return path, mesh


def test_binary_ply_rows_map_the_file(tmp_path):
    path, mesh = _ply(tmp_path)
    V, F = binary_ply_rows(path)
    assert V.shape == (mesh.n_vertices, 3) and F.shape == (mesh.n_faces, 3)
    assert V.dtype == np.float64 and F.dtype == np.int64
    V_read, F_read = meshcurv.read_mesh(path)
    np.testing.assert_array_equal(V[:], V_read)
    np.testing.assert_array_equal(F[10:20], F_read[10:20])
    np.testing.assert_array_equal(np.asarray(F), F_read)


def test_binary_ply_rows_refuse_what_they_cannot_map(tmp_path):
    ascii_ply = tmp_path / "a.ply"
    ascii_ply.write_text(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
    )
    with pytest.raises(ValueError, match="ASCII"):
        binary_ply_rows(ascii_ply)
    quad = tmp_path / "q.ply"
    header = (
        "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n"
    )
    body = np.zeros((4, 3), "<f4").tobytes() + bytes([4]) + np.arange(4, dtype="<i4").tobytes()
    quad.write_bytes(header.encode() + body)
    with pytest.raises(ValueError, match="face 0 has 4 corners"):
        binary_ply_rows(quad)


def test_chunked_cli_equals_the_in_memory_call(tmp_path, capsys):
    path, mesh = _ply(tmp_path)
    out = tmp_path / "t.zarr"
    assert main(["compute", str(path), "-o", str(out), "--chunks", "3", "--no-progress"]) == 0
    assert "3 chunks" in capsys.readouterr().out
    stored = open_store(out)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        V, F = meshcurv.read_mesh(path)
        whole = meshcurv.compute_curvatures(V, F, adapt_to_noise=False)
    for name in ("gaussian", "mean", "k1", "k2", "dir1", "flags", "k_error"):
        np.testing.assert_array_equal(np.asarray(stored[name]), getattr(whole, name), name)
    # the output exists now: not replaced without --overwrite
    assert main(["compute", str(path), "-o", str(out), "--chunks", "2", "--no-progress"]) == 2
    assert "overwrite" in capsys.readouterr().err
    assert (
        main(
            ["compute", str(path), "-o", str(out), "--chunks", "2", "--no-progress", "--overwrite"]
        )
        == 0
    )


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--chunks", "0"], "--chunks must be 1 or more"),
        (["--chunks", "2", "-o", "x.ply"], "zarr store or a folder"),
        (["--chunks", "2"], "needs -o"),
    ],
)
def test_chunked_cli_errors(tmp_path, capsys, extra, message):
    path, _ = _ply(tmp_path)
    args = ["compute", str(path), *extra, "--no-progress"]
    if "-o" not in extra and "needs -o" not in message:
        args += ["-o", str(tmp_path / "o.zarr")]
    assert main(args) == 2
    assert message in capsys.readouterr().err


def test_a_non_ply_input_is_read_whole(tmp_path, capsys):
    mesh = torus(20, 10)
    path = tmp_path / "t.obj"
    path.write_text(
        "".join(f"v {x} {y} {z}\n" for x, y, z in mesh.vertices)
        + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in mesh.faces)
    )
    out = tmp_path / "o"
    assert main(["compute", str(path), "-o", str(out), "--chunks", "2", "--no-progress"]) == 0
    assert (out / "k1.npy").exists()
