"""The command line: commands, outputs, exit codes and one-line error messages.

Most tests call ``meshcurv.cli.main`` in-process (fast: the kernels compile once per session).
A few run ``python -m meshcurv`` in a subprocess, as a user would; those pay Numba's start-up
(compiled code is cached on disk by ``cache=True``, so only the very first run compiles).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from meshcurv import meshes
from meshcurv.cli import main, mesh_summary

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def torus():
    return meshes.torus(n_major=16, n_minor=8)


@pytest.fixture
def npz(tmp_path, torus):
    path = tmp_path / "torus.npz"
    np.savez(path, vertices=torus.vertices, faces=torus.faces)
    return path


@pytest.fixture
def obj(tmp_path, torus):
    pytest.importorskip("meshio")
    path = tmp_path / "torus.obj"
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in torus.vertices.tolist()]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in torus.faces.tolist()]
    path.write_text("\n".join(lines) + "\n")
    return path


def _run(*args, cwd):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run(
        [sys.executable, "-m", "meshcurv", *map(str, args)],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )


def _one_error_line(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert "Traceback" not in err
    assert len(lines) == 1, err
    assert lines[0].startswith("meshcurv: error: ")
    return lines[0]


# ---------------------------------------------------------------------------------------------
# compute


def test_compute_default_output_and_quantities(npz, capsys):
    pytest.importorskip("meshio")
    assert main(["compute", str(npz), "-q", "mean,gaussian", "k1"]) == 0
    out = npz.with_name("torus.curvatures.ply")
    assert out.exists()
    assert "fields: mean gaussian k1" in capsys.readouterr().out


def test_compute_npz_and_csv_outputs(tmp_path, npz, torus):
    assert main(["compute", str(npz), "-o", str(tmp_path / "o.npz"), "--no-principal"]) == 0
    with np.load(tmp_path / "o.npz") as data:
        assert "k1" not in data.files
        np.testing.assert_array_equal(data["vertices"], torus.vertices)
    assert main(["compute", str(npz), "-o", str(tmp_path / "o.csv"), "-q", "mean"]) == 0
    table = np.genfromtxt(tmp_path / "o.csv", delimiter=",", names=True)
    assert table.dtype.names == ("vertex", "x", "y", "z", "mean")


def test_compute_several_files_into_a_folder_continues_past_bad_ones(tmp_path, npz, capsys):
    other = tmp_path / "sub" / "torus.npz"  # same stem: names must not collide
    other.parent.mkdir()
    other.write_bytes(npz.read_bytes())
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    status = main(["compute", str(npz), str(bad), str(other), "-o", str(tmp_path / "out") + "/",
                   "--format", "npz"])  # fmt: skip
    assert status == 2
    written = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert written == ["torus_npz.npz", "torus_npz_2.npz"]
    err = capsys.readouterr().err
    assert f"{bad}: could not read" in err
    assert "1 of 3 input files failed" in err


def test_compute_error_cases_exit_2_with_one_line(tmp_path, npz, capsys):
    cases = {
        "missing": (["compute", str(tmp_path / "missing.stl")], "no such file"),
        "format": (["compute", str(_touch(tmp_path / "a.xyz"))], "unknown mesh format '.xyz'"),
        "empty": (["compute", str(_npz_empty(tmp_path))], "empty"),
        "no dir": (["compute", str(npz), "-o", str(tmp_path / "no" / "o.npz")], "does not exist"),
        "file dir": (["compute", str(npz), "-o", str(npz) + "/o.npz"], "does not exist"),
        "out fmt": (["compute", str(npz), "-o", str(tmp_path / "o.txt")], "unknown output format"),
        "quantity": (["compute", str(npz), "-q", "bogus"], "unknown quantity bogus"),
        "two to one": (["compute", str(npz), str(npz), "-o", str(tmp_path / "o.npz")], "folder"),
    }
    for name, (argv, message) in cases.items():
        if name == "format":
            pytest.importorskip("meshio")
        assert main(argv) == 2, name
        line = _one_error_line(capsys.readouterr().err)
        assert message in line, (name, line)


def _touch(path, text="x"):
    path.write_text(text)
    return path


def _npz_empty(tmp_path):
    path = tmp_path / "empty.npz"
    np.savez(path, vertices=np.zeros((0, 3)), faces=np.zeros((0, 3), int))
    return path


def test_verbose_shows_the_traceback(tmp_path, capsys):
    assert main(["compute", str(tmp_path / "missing.npz"), "--verbose"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" in err and err.rstrip().endswith(
        "no such file: " + str(tmp_path / "missing.npz")
    )


def test_usage_errors_exit_2(capsys):
    assert main(["frobnicate"]) == 2
    assert main(["compute"]) == 2
    assert main(["--version"]) == 0
    capsys.readouterr()


# ---------------------------------------------------------------------------------------------
# info


def test_info_reports_topology_stats_and_gauss_bonnet(npz, capsys):
    assert main(["info", str(npz)]) == 0
    out = capsys.readouterr().out
    expected = [
        "vertices        128",
        "components      1",
        "boundary loops  0",
        "genus           1",
        "Euler char.     0",
        "orientation     consistent",
        "Gauss-Bonnet",
        "p50",
    ]
    for text in expected:
        assert text in out, text


def test_mesh_summary_open_and_inconsistent_meshes():
    # two triangles sharing an edge, wound the same way round the shared edge (inconsistent)
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]])
    s = mesh_summary(V, np.array([[0, 1, 2], [1, 2, 3]]))
    assert s["components"] == 1 and s["boundary_loops"] == 1 and s["euler"] == 1
    assert not s["oriented"] and s["inconsistent_edges"] == 1 and s["genus"] is None
    s = mesh_summary(V, np.array([[0, 1, 2], [2, 1, 3]]))
    assert s["oriented"] and s["genus"] == 0 and s["boundary_edges"] == 4
    # a closed tetrahedron plus a separate triangle and an isolated vertex
    V = np.vstack([np.eye(3), [[0, 0, 0]], [[5, 5, 5], [6, 5, 5], [5, 6, 5], [9, 9, 9]]])
    F = np.array([[0, 1, 2], [0, 3, 1], [1, 3, 2], [2, 3, 0], [4, 5, 6]])
    s = mesh_summary(V, F)
    assert s["components"] == 2 and s["isolated_vertices"] == 1
    assert s["euler"] == 3 and s["boundary_loops"] == 1 and s["genus"] == 0


# ---------------------------------------------------------------------------------------------
# subprocess: as a user runs it


def test_subprocess_compute_info_and_errors(tmp_path, obj):
    bad = _touch(tmp_path / "bad.stl", "solid broken\nfacet normal 0 0 0\n")
    r = _run("compute", obj, bad, "-o", "out/", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert (tmp_path / "out" / "torus.ply").exists()
    assert "bad.stl: could not read" in r.stderr and "Traceback" not in r.stderr
    r = _run("info", obj, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "genus           1" in r.stdout
    r = _run("compute", "missing.stl", cwd=tmp_path)
    assert r.returncode == 2
    assert _one_error_line(r.stderr) == "meshcurv: error: no such file: missing.stl"


def test_subprocess_no_arguments_runs_the_demo(tmp_path):
    r = _run(cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "running the demo" in r.stdout
    assert "gaussian" in r.stdout and "Gauss-Bonnet" in r.stdout
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        assert "pip install 'meshcurv[plot]'" in r.stdout
    else:
        assert (tmp_path / "meshcurv_demo.png").stat().st_size > 10_000


def test_demo_without_matplotlib_or_meshio_says_how_to_get_a_picture(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "meshio", None)
    monkeypatch.chdir(tmp_path)
    assert main(["demo", "--mesh", "sphere"]) == 0
    out = capsys.readouterr().out
    assert "no picture" in out and "pip install 'meshcurv[plot]'" in out
    assert list(tmp_path.iterdir()) == []
