"""The geodesic, flow, features and segment verbs of the command line."""

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from meshcurv.cli.main import main
from meshcurv.reference import meshes

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def sphere_npz(tmp_path):
    s = meshes.icosphere(2)
    path = tmp_path / "sphere.npz"
    np.savez(path, vertices=s.vertices, faces=s.faces)
    return path


def test_geodesic_verb(sphere_npz, capsys):
    assert main(["geodesic", str(sphere_npz), "--source", "0"]) == 0
    out = sphere_npz.with_name("sphere.geodesic.npz")
    with np.load(out) as z:
        d = z["distance"]
    assert d[0] == pytest.approx(0.0, abs=1e-12) and d.max() == pytest.approx(np.pi, rel=0.05)
    assert "wrote" in capsys.readouterr().out
    edges = sphere_npz.with_name("e.npz")
    assert (
        main(
            [
                "geodesic",
                str(sphere_npz),
                "-s",
                "0",
                "-s",
                "5",
                "--method",
                "edges",
                "-o",
                str(edges),
            ]
        )
        == 0
    )
    with np.load(edges) as z:
        assert z["distance"][5] == 0.0


def test_flow_verb(sphere_npz):
    out = sphere_npz.with_name("flowed.npz")
    assert (
        main(["flow", str(sphere_npz), "--time-step", "0.01", "--steps", "5", "-o", str(out)]) == 0
    )
    with np.load(out) as z:
        r = np.linalg.norm(z["vertices"], axis=1)
        assert r.max() < 1.0 and z["displacement"].min() > 0


def test_features_verb(tmp_path):
    e = meshes.ellipsoid(3)
    path = tmp_path / "ell.npz"
    np.savez(path, vertices=e.vertices, faces=e.faces)
    assert main(["features", str(path), "--threshold", "1.0"]) == 0
    root = ET.parse(tmp_path / "ell.features.vtp").getroot()
    assert int(root.find("PolyData/Piece").get("NumberOfLines")) > 0
    assert main(["features", str(path), "-o", str(tmp_path / "x.ply")]) == 2


def test_segment_verb(tmp_path, capsys):
    t = meshes.torus(40, 20)
    path = tmp_path / "torus.npz"
    np.savez(path, vertices=t.vertices, faces=t.faces)
    assert main(["segment", str(path), "--min-region", "50"]) == 0
    text = capsys.readouterr().out
    assert "elliptic" in text and "hyperbolic" in text
    with np.load(tmp_path / "torus.segment.npz") as z:
        assert set(np.unique(z["region"])) == {0, 1}
    assert main(["segment", str(path), "--by", "gaussian", "-o", str(tmp_path / "s.npz")]) == 0


def test_user_errors_are_one_line(sphere_npz, capsys):
    assert main(["geodesic", str(sphere_npz), "--source", "100000"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("meshcurv: error:") and "Traceback" not in err
    assert main(["flow", str(sphere_npz), "--time-step", "-1"]) == 2
    assert main(["flow", str(sphere_npz), "--time-step", "0.1", "-o", str(sphere_npz)]) == 2
    assert sphere_npz.exists()
    with np.load(sphere_npz) as z:
        assert set(z.files) == {"vertices", "faces"}  # the input is untouched


def test_verbs_listed_in_help():
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    r = subprocess.run(
        [sys.executable, "-m", "meshcurv", "--help"],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0
    for verb in ("geodesic", "flow", "features", "segment"):
        assert verb in r.stdout


def test_output_into_a_folder_and_conversion_notes(tmp_path, capsys):
    path = tmp_path / "square.obj"  # one quad: split into two triangles, with a note
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
    folder = tmp_path / "out"
    folder.mkdir()
    assert main(["geodesic", str(path), "-s", "0", "--method", "edges", "-o", str(folder)]) == 0
    out, err = capsys.readouterr()
    assert err.startswith("meshcurv: warning: square.obj: triangulated 1 quad(s) into 2 triangles")
    assert f"wrote {folder / 'square.geodesic.ply'}" in out
    assert (folder / "square.geodesic.ply").stat().st_size > 0


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["flow", "m.npz", "--time-step", "fast"], "expected a number; got 'fast'"),
        (["flow", "m.npz", "--time-step", "0"], "expected a positive number; got '0'"),
        (["geodesic", "m.npz", "-s", "first"], "expected a whole number; got 'first'"),
        (["geodesic", "m.npz", "-s", "-2"], "expected a number >= 0; got '-2'"),
    ],
)
def test_number_arguments_are_checked(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("meshcurv: error: ") and message in err and "Traceback" not in err


def test_python_dash_m_runs_the_command_line(monkeypatch, capsys):
    import runpy

    from meshcurv import __version__

    monkeypatch.setattr(sys, "argv", ["meshcurv", "--version"])
    with pytest.raises(SystemExit) as exit_info:
        runpy.run_module("meshcurv", run_name="__main__")
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.strip() == f"meshcurv {__version__}"
