"""The remesh verb of the command line."""

import numpy as np
import pytest

from meshcurv.cli.main import main
from meshcurv.reference import meshes


@pytest.fixture
def sphere_npz(tmp_path):
    s = meshes.icosphere(2)
    path = tmp_path / "sphere.npz"
    np.savez(path, vertices=s.vertices, faces=s.faces)
    return path


def _lines(err: str) -> list[str]:
    assert "Traceback" not in err
    return [ln for ln in err.splitlines() if ln.strip()]


def test_remesh_writes_the_mesh_and_its_target_lengths(sphere_npz, capsys):
    out = sphere_npz.with_name("r.npz")
    argv = ["remesh", str(sphere_npz), str(out), "--vertices", "600", "--iterations", "3"]
    assert main(argv) == 0
    with np.load(out) as z:
        V, F, t = z["vertices"], z["faces"], z["target_length"]
    assert V.shape[0] == pytest.approx(600, rel=0.15)
    assert V.shape[0] - F.shape[0] // 2 == 2 and t.shape == (V.shape[0],)
    text = capsys.readouterr().out
    assert "adaptive remesh (3 iterations" in text and f"wrote {out}" in text
    uniform = sphere_npz.with_name("u.ply")
    argv = ["remesh", str(sphere_npz), str(uniform), "--uniform", "--tolerance", "0.01"]
    assert main([*argv, "--iterations", "2"]) == 0
    assert "uniform remesh" in capsys.readouterr().out


def test_remesh_never_overwrites_without_the_flag(sphere_npz, capsys):
    out = sphere_npz.with_name("r.npz")
    out.write_bytes(b"old")
    argv = ["remesh", str(sphere_npz), str(out), "--iterations", "1"]
    assert main(argv) == 2
    (line,) = _lines(capsys.readouterr().err)
    assert "exists; pass --overwrite" in line
    assert out.read_bytes() == b"old"
    assert main([*argv, "--overwrite"]) == 0
    with np.load(out) as z:
        assert "target_length" in z.files
    assert main(["remesh", str(sphere_npz), str(sphere_npz), "--overwrite"]) == 2
    assert "input" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--vertices", "2"], "--vertices must be >= 4"),
        (["--tolerance", "-1"], "--tolerance"),
        (["--tolerance", "0.1", "--vertices", "50"], "not allowed with argument"),
        (["--feature-angle", "200"], "feature_angle must be in degrees"),
    ],
)
def test_remesh_bad_options_are_one_line(sphere_npz, capsys, extra, message):
    out = sphere_npz.with_name("r.npz")
    assert main(["remesh", str(sphere_npz), str(out), *extra]) == 2
    (line,) = _lines(capsys.readouterr().err)
    assert line.startswith("meshcurv") and message in line
    assert not out.exists()


def test_remesh_refuses_a_non_manifold_mesh(tmp_path, capsys):
    path = tmp_path / "fin.npz"
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]])
    np.savez(path, vertices=V, faces=np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]]))
    assert main(["remesh", str(path), str(tmp_path / "out.npz")]) == 2
    (line,) = _lines(capsys.readouterr().err)
    assert "faces must form an oriented manifold" in line
