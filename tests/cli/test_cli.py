"""The command line: commands, outputs, exit codes and one-line error messages.

Most tests call ``meshcurv.cli.main.main`` in-process (fast: the kernels compile once per session).
A few run ``python -m meshcurv`` in a subprocess, as a user would; those pay Numba's start-up
(compiled code is cached on disk by ``cache=True``, so only the very first run compiles).
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from meshcurv import compute_curvatures
from meshcurv.cli.common import quantity_names as _quantity_names
from meshcurv.cli.main import main
from meshcurv.io import curvature_fields
from meshcurv.reference import meshes

ROOT = Path(__file__).resolve().parents[2]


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
        "file dir": (["compute", str(npz), "-o", str(npz) + "/o.npz"], "not a folder"),
        "out fmt": (["compute", str(npz), "-o", str(tmp_path / "o.txt")], "unknown output format"),
        "quantity": (["compute", str(npz), "-q", "bogus"], "unknown quantity bogus"),
        "two to one": (["compute", str(npz), str(_copy(npz, tmp_path / "t2.npz")), "-o",
                        str(tmp_path / "o.npz")], "folder"),
        "twice": (["compute", str(npz), str(tmp_path / "." / "torus.npz")], "same file"),
    }  # fmt: skip
    for name, (argv, message) in cases.items():
        if name == "format":
            pytest.importorskip("meshio")
        assert main(argv) == 2, name
        line = _one_error_line(capsys.readouterr().err)
        assert message in line, (name, line)


def _copy(src, dst):
    dst.write_bytes(src.read_bytes())
    return dst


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


def _info(tmp_path, capsys, V, F, name="mesh.npz") -> str:
    path = tmp_path / name
    np.savez(path, vertices=V, faces=F)
    assert main(["info", str(path)]) == 0
    return capsys.readouterr().out


def _gauss_bonnet(out: str) -> tuple[float, float]:
    """The two numbers of the Gauss-Bonnet line: sum of angle defects and 2 pi chi."""
    line = out.split("Gauss-Bonnet")[1].splitlines()[1]
    total, target = re.match(r"\s*(\S+) vs (\S+)", line).groups()
    return float(total), float(target)


def test_info_reports_topology_stats_and_gauss_bonnet(npz, capsys):
    assert main(["info", str(npz)]) == 0
    out = capsys.readouterr().out
    expected = [
        "mesh: 128 vertices, 256 faces, 384 edges",
        "components            1",
        "boundary              0 loops",
        "genus                 1",
        "Euler characteristic  0",
        "orientation           consistent",
        "problems: none",
        "vertex flags    none",
        "curvature over 128 vertices with usable values",
        "Gauss-Bonnet",
        "chi = 0 over the usable faces",
        "p50",
    ]
    for text in expected:
        assert text in out, text
    assert "degenerate" not in out  # no caveat: zero-area faces contribute their limit angles
    rows = {ln.split()[0]: ln.split() for ln in out.splitlines() if ln.startswith("  K ")}
    rows |= {
        ln.split()[0]: ln.split()
        for ln in out.splitlines()
        if ln[:5] in ("  H  ", "  k1 ", "  k2 ")
    }
    assert set(rows) == {"K", "H", "k1", "k2"} and all(r[1] == "128" for r in rows.values())
    total, target = _gauss_bonnet(out)
    assert target == 0 and abs(total) < 1e-9


def test_info_gauss_bonnet_ignores_the_faces_meshcurv_ignores(tmp_path, capsys):
    """Duplicate and repeated-index faces are in neither the defects nor chi: still equal."""
    m = meshes.icosphere(subdivisions=1)
    V, F = m.vertices, m.faces
    a, b = F[0, 0], F[0, 1]
    messy = np.vstack([F, F[3:4], F[5:6, ::-1], [[a, a, b]]])
    out = _info(tmp_path, capsys, V, messy)
    assert "1 face with a repeated vertex index (ignored)" in out
    assert "2 duplicate faces (ignored)" in out
    assert "Euler characteristic  2" in out and "genus                 0" in out
    total, target = _gauss_bonnet(out)
    assert target == pytest.approx(4 * math.pi) and total == pytest.approx(target, abs=1e-9)
    # counting every input face (V - E + F with F = 83) would have given chi = 5
    assert "chi = 2 over the usable faces" in out


def test_info_gauss_bonnet_holds_on_open_meshes_and_with_degenerate_faces(tmp_path, capsys):
    # open meshes: the boundary defect pi - angle sum is the turning, no extra term needed
    for mesh, chi, loops in (
        (meshes.height_field("saddle", n=11, jitter=0.2), 1, 1),
        (meshes.height_field("bowl", n=9), 1, 1),
        (meshes.cylinder(n_around=16, n_along=6), 0, 2),
    ):
        out = _info(tmp_path, capsys, mesh.vertices, mesh.faces)
        assert (
            f"Euler characteristic  {chi}" in out and f"boundary              {loops} loop" in out
        )
        total, target = _gauss_bonnet(out)
        assert target == pytest.approx(2 * math.pi * chi)
        assert total == pytest.approx(target, abs=1e-9)
    # a zero-area face (a corner at the midpoint of an edge) and an isolated vertex
    V, F = mesh.vertices, mesh.faces
    mid = len(V)
    V = np.vstack([V, 0.5 * (V[F[0, 0]] + V[F[0, 1]]), [[9.0, 9.0, 9.0]]])
    F = np.vstack([F, [[F[0, 1], F[0, 0], mid]]])
    out = _info(tmp_path, capsys, V, F)
    assert "1 zero-area face" in out and "1 isolated vertex" in out
    assert "isolated vertices left out: 1" in out
    total, target = _gauss_bonnet(out)
    assert total == pytest.approx(target, abs=1e-9)


def test_info_open_inconsistent_and_several_components(tmp_path, capsys):
    # two triangles sharing an edge, wound the same way round the shared edge (inconsistent)
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]])
    path = tmp_path / "inconsistent.npz"
    np.savez(path, vertices=V, faces=np.array([[0, 1, 2], [1, 2, 3]]))
    assert main(["info", str(path)]) == 0
    out, err = capsys.readouterr()
    warning_lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(warning_lines) == 1 and warning_lines[0].startswith("meshcurv: warning: ")
    assert "orient" in warning_lines[0]
    assert "components            1" in out and "boundary              1 loop, 4 edges" in out
    assert "Euler characteristic  1" in out and "orientation           inconsistent" in out
    assert "1 inconsistently oriented edge" in out and "signs of H, k1, k2 are unreliable" in out
    out = _info(tmp_path, capsys, V, np.array([[0, 1, 2], [2, 1, 3]]))
    assert "orientation           consistent" in out and "genus                 0" in out
    # a closed tetrahedron plus a separate triangle and an isolated vertex
    V = np.vstack([np.eye(3), [[0, 0, 0]], [[5, 5, 5], [6, 5, 5], [5, 6, 5], [9, 9, 9]]])
    F = np.array([[0, 1, 2], [0, 3, 1], [1, 3, 2], [2, 3, 0], [4, 5, 6]])
    out = _info(tmp_path, capsys, V, F)
    assert "components            2" in out and "1 isolated vertex" in out
    assert "Euler characteristic  3" in out and "genus                 0" in out
    assert "boundary              1 loop" in out
    total, target = _gauss_bonnet(out)
    assert target == pytest.approx(6 * math.pi) and total == pytest.approx(target, abs=1e-9)


def test_info_reports_coincident_vertices(tmp_path, capsys):
    # an unwelded seam: the square split into two triangles that do not share vertices
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.0]])
    out = _info(tmp_path, capsys, V, np.array([[0, 1, 2], [3, 4, 5]]))
    assert "components            2" in out
    assert "4 vertices share a position" in out and "problems: none" not in out


# ---------------------------------------------------------------------------------------------
# compute --quantities follows meshcurv.Curvatures


def test_quantity_names_are_what_compute_writes():
    m = meshes.icosphere(subdivisions=1)
    for principal in (True, False):
        c = compute_curvatures(m.vertices, m.faces, principal=principal)
        assert _quantity_names(principal) == tuple(curvature_fields(c)), principal
        assert set(_quantity_names(principal)) == set(c.as_dict()), principal
    assert {"k1", "dir1", "shape_class"} <= set(_quantity_names(True)) - set(_quantity_names(False))


def test_compute_quantities_accepts_every_field_and_hints_at_principal(npz, tmp_path, capsys):
    names = _quantity_names(True)
    assert main(["compute", str(npz), "-o", str(tmp_path / "o.npz"), "-q", *names]) == 0
    with np.load(tmp_path / "o.npz") as data:
        assert set(names) <= set(data.files)
    capsys.readouterr()
    assert main(["compute", str(npz), "--no-principal", "-q", "k1"]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert "need principal curvatures" in line and "shape_class" not in line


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
    assert "genus                 1" in r.stdout
    r = _run("compute", "missing.stl", cwd=tmp_path)
    assert r.returncode == 2
    assert _one_error_line(r.stderr) == "meshcurv: error: no such file: missing.stl"


@pytest.mark.slow  # the full-size demo: half a minute as plain Python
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
    import meshcurv.cli.demo as cli

    monkeypatch.setattr(cli, "demo_mesh", _small_demo_mesh)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "meshio", None)
    monkeypatch.setitem(sys.modules, "plotly", None)
    monkeypatch.chdir(tmp_path)
    assert main(["demo", "--mesh", "sphere"]) == 0
    out = capsys.readouterr().out
    assert "no picture" in out and "pip install 'meshcurv[plot]'" in out
    assert "pip install 'meshcurv[html]'" in out
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------------------------------
# every exception that reaches the command line: one line, the right status


def _lines(err: str) -> list[str]:
    assert "Traceback" not in err
    return [ln for ln in err.splitlines() if ln.strip()]


def test_a_bug_is_one_internal_error_line_with_status_1(npz, tmp_path, monkeypatch, capsys):
    import meshcurv.api

    def broken(*args, **kwargs):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setattr(meshcurv.api, "compute_curvatures", broken)
    assert main(["compute", str(npz), "-o", str(tmp_path / "o.npz")]) == 1
    (line,) = _lines(capsys.readouterr().err)
    assert line.startswith("meshcurv: internal error: ZeroDivisionError: float division by zero")
    assert "bug" in line and "--verbose" in line
    assert main(["compute", str(npz), "-o", str(tmp_path / "o.npz"), "--verbose"]) == 1
    err = capsys.readouterr().err
    assert "Traceback" in err and err.rstrip().splitlines()[-1].startswith("meshcurv: internal")
    assert main(["info", str(npz)]) == 1
    assert _lines(capsys.readouterr().err)[0].startswith("meshcurv: internal error:")
    assert not (tmp_path / "o.npz").exists()


def test_a_batch_goes_on_past_a_bug_and_reports_the_worst_status(npz, tmp_path, monkeypatch,
                                                                 capsys):  # fmt: skip
    import meshcurv.api

    real = meshcurv.api.compute_curvatures
    calls = []

    def first_call_fails(*args, **kwargs):
        calls.append(1)
        if len(calls) == 1:
            raise RuntimeError("boom")
        return real(*args, **kwargs)

    other = _copy(npz, tmp_path / "other.npz")
    bad = _touch(tmp_path / "bad.npz", "not a zip")
    monkeypatch.setattr(meshcurv.api, "compute_curvatures", first_call_fails)
    argv = ["compute", str(npz), str(bad), str(other), "-o", str(tmp_path / "out") + "/"]
    assert main([*argv, "--format", "npz"]) == 1
    err = capsys.readouterr().err
    lines = _lines(err)
    assert lines[0].startswith(f"meshcurv: internal error: {npz}: RuntimeError: boom")
    assert lines[1].startswith(f"meshcurv: error: {bad}: could not read")
    assert "2 of 3 input files failed" in lines[2]
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["other.npz"]


def test_out_of_memory_is_a_user_error(npz, tmp_path, monkeypatch, capsys):
    import meshcurv.api

    def no_memory(*args, **kwargs):
        raise MemoryError()

    monkeypatch.setattr(meshcurv.api, "compute_curvatures", no_memory)
    assert main(["compute", str(npz), "-o", str(tmp_path / "o.npz")]) == 2
    (line,) = _lines(capsys.readouterr().err)
    assert line.startswith("meshcurv: error: out of memory")


def test_usage_errors_are_one_line_with_a_hint(capsys):
    cases = {
        ("render",): "the following arguments are required: IN (see meshcurv render --help)",
        ("compute",): "(see meshcurv compute --help)",
        ("frobnicate",): "invalid choice: 'frobnicate'",
        ("compute", "a.npz", "--rings", "0"): "--rings must be >= 1",
        ("compute", "a.npz", "--rings", "2", "--radius", "3h"): "not allowed with argument",
        ("compute", "a.npz", "--radius", "-1"): "--radius must be positive",
        ("compute", "a.npz", "--radius", "wide"): "--radius must be a length (0.02)",
        ("compute", "a.npz", "--estimator", "magic"): "invalid choice: 'magic'",
        ("compute", "a.npz", "--weld", "x"): "--weld must be a number",
        ("info", "a.npz", "--bogus"): "unrecognized arguments: --bogus",
        ("-v",): "no command given (see meshcurv --help)",
    }
    for argv, message in cases.items():
        assert main(list(argv)) == 2, argv
        out, err = capsys.readouterr()
        (line,) = _lines(err)
        assert line.startswith("meshcurv: error: ") and message in line, (argv, line)
        assert "usage:" not in out + err


def test_help_and_version_exit_0(capsys):
    assert main(["compute", "--help"]) == 0
    out = capsys.readouterr().out
    assert "--overwrite" in out and "--estimator" in out and ".vtp" in out
    assert main(["--version"]) == 0


def test_describe_flags_rejects_values_that_are_not_uint16():
    from meshcurv.mesh.flags import BOUNDARY, describe_flags

    with pytest.raises(ValueError, match=r"outside 0\.\.65535"):
        describe_flags(-1)
    with pytest.raises(ValueError, match=r"outside 0\.\.65535"):
        describe_flags(1 << 16)
    with pytest.raises(TypeError, match="integer"):
        describe_flags(2.0)
    assert describe_flags(np.uint16(0xFFFF)).endswith("UNKNOWN(0xfc00)")
    assert describe_flags(np.int64(BOUNDARY)) == "BOUNDARY"
    assert describe_flags(0x8002) == "BOUNDARY|UNKNOWN(0x8000)"


def test_huge_face_index_message_is_short(tmp_path, capsys):
    path = tmp_path / "huge.npz"
    np.savez(path, vertices=np.eye(3), faces=np.array([[0.0, 1.0, 1e300]]))
    assert main(["compute", str(path), "-o", str(tmp_path / "o.npz")]) == 2
    (line,) = _lines(capsys.readouterr().err)
    assert "index 1e+300" in line and len(line) < 200


# ---------------------------------------------------------------------------------------------
# options of the library on the command line


def _written(path) -> dict:
    with np.load(path) as data:
        return {k: data[k] for k in data.files}


def test_estimator_options_equal_the_library(npz, tmp_path, torus, capsys):
    from meshcurv.api import mean_edge_length as _mean_edge_length

    V, F = torus.vertices, torus.faces
    default = tmp_path / "default.npz"
    assert main(["compute", str(npz), "-o", str(default)]) == 0
    explicit = tmp_path / "explicit.npz"
    assert main(["compute", str(npz), "-o", str(explicit), "--estimator", "jet"]) == 0
    for name, value in _written(default).items():  # pinned default
        np.testing.assert_array_equal(_written(explicit)[name], value, err_msg=name)
    h = _mean_edge_length(V, F)
    lib = compute_curvatures(V, F)
    assert h == pytest.approx(lib.mean_edge_length, rel=1e-12)
    cases = [
        (["--estimator", "quadric", "--rings", "2"], {"estimator": "quadric", "rings": 2}),
        (["--estimator", "normal_cycle", "--radius", "2.5h"],
         {"estimator": "normal_cycle", "radius": 2.5 * h}),
        (["--radius", "0.7"], {"radius": 0.7}),
        (["--smooth", "2"], {"smooth_iterations": 2}),
    ]  # fmt: skip
    for k, (options, kwargs) in enumerate(cases):
        out = tmp_path / f"o{k}.npz"
        assert main(["compute", str(npz), "-o", str(out), *options]) == 0, options
        got = _written(out)
        want = compute_curvatures(V, F, **kwargs)
        for name in ("k1", "k2", "dir1"):
            np.testing.assert_array_equal(got[name], getattr(want, name), err_msg=str(options))
        assert not np.array_equal(got["k1"], _written(default)["k1"]), options
    capsys.readouterr()


def _cyclic_min(F):
    """Each face rotated to start at its smallest index: the same winding compares equal."""
    k = np.argmin(F, axis=1)
    return np.stack([F[np.arange(len(F)), (k + j) % 3] for j in range(3)], axis=1)


def test_orient_option_writes_the_oriented_faces(tmp_path, capsys):
    m = meshes.icosphere(subdivisions=2)
    F = m.faces.copy()
    F[:7] = F[:7, ::-1]
    path = tmp_path / "flipped.npz"
    np.savez(path, vertices=m.vertices, faces=F)
    assert main(["compute", str(path), "-o", str(tmp_path / "o.npz"), "--orient"]) == 0
    out, err = capsys.readouterr()
    assert "meshcurv: note: --orient reversed 7 of 320 faces" in err
    assert "warning" not in err
    got = _written(tmp_path / "o.npz")
    np.testing.assert_array_equal(_cyclic_min(got["faces"]), _cyclic_min(m.faces))
    assert np.all(got["mean"] > 0) and np.all(got["flags"] == 0)
    assert main(["compute", str(path), "-o", str(tmp_path / "p.npz")]) == 0
    (line,) = _lines(capsys.readouterr().err)  # without --orient: a one-line warning
    assert line.startswith("meshcurv: warning: ") and "orient" in line


def test_weld_joins_near_coincident_vertices_and_says_so(tmp_path, capsys):
    # the square as two triangles whose shared corners are 1e-12 apart: --weld joins them
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1 + 1e-12, 0, 0], [1, 1, 0], [0, 1e-12 + 1, 0]])
    path = tmp_path / "seam.npz"
    np.savez(path, vertices=V, faces=np.array([[0, 1, 2], [3, 4, 2 + 3]]))
    out = tmp_path / "o.npz"
    assert main(["compute", str(path), "-o", str(out), "--weld", "1e-9"]) == 0
    err = capsys.readouterr().err
    assert "joined 2 vertices" in err
    assert len(np.load(out)["vertices"]) == 4
    assert main(["compute", str(path), "-o", str(tmp_path / "p.npz")]) == 0  # default: no weld
    assert len(np.load(tmp_path / "p.npz")["vertices"]) == 6


def test_verbose_names_the_reader(npz, tmp_path, capsys):
    assert main(["compute", str(npz), "-o", str(tmp_path / "o.npz"), "--verbose"]) == 0
    assert "read by numpy" in capsys.readouterr().err


def test_compute_prints_one_summary_line_per_file(npz, tmp_path, capsys):
    assert main(["compute", str(npz), "-o", str(tmp_path / "o.vtp"), "-q", "mean", "flags"]) == 0
    (line,) = [ln for ln in capsys.readouterr().out.splitlines() if ln.strip()]
    assert line.startswith(f"{npz} -> {tmp_path / 'o.vtp'}  (128 vertices, 256 faces; 0 flagged;")
    assert "H median" in line and line.endswith("fields: mean flags)")


def test_info_json(npz, capsys):
    import json

    assert main(["info", str(npz), "--json"]) == 0
    out, err = capsys.readouterr()
    data = json.loads(out)
    assert data["n_vertices"] == 128 and data["n_faces"] == 256
    assert data["mesh"]["genus"] == 1 and data["mesh"]["problems"] == []
    assert data["mesh"]["component_faces"] == [256]
    assert data["vertex_flags"]["BOUNDARY"] == 0
    assert set(data["curvature"]) == {"K", "H", "k1", "k2"}
    assert data["curvature"]["H"]["n"] == 128
    assert data["curvature"]["K"]["min"] <= data["curvature"]["K"]["p50"]
    assert (
        data["gauss_bonnet"]["two_pi_chi"] == 0 and abs(data["gauss_bonnet"]["difference"]) < 1e-9
    )
    assert len(data["bounding_box"]["min"]) == 3
    shape = data["shape"]  # shape index and normalised curvedness (applications.shape_analysis)
    assert shape["n_vertices"] == 128 and shape["descriptor"].startswith("16x12:")
    assert -1 <= shape["shape_index"]["p5"] <= shape["shape_index"]["p95"] <= 1
    assert 0 < shape["normalised_curvedness"]["mean"]


# ---------------------------------------------------------------------------------------------
# signals: no temporary left, the usual exit status


def _grid_npz(path, n):
    x, y = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    V = np.column_stack([x.ravel(), y.ravel(), 0.1 * np.sin(3 * x.ravel()) * y.ravel()])
    idx = np.arange(n * n).reshape(n, n)
    a, b, c, d = (
        idx[:-1, :-1].ravel(),
        idx[:-1, 1:].ravel(),
        idx[1:, :-1].ravel(),
        idx[1:, 1:].ravel(),
    )
    F = np.concatenate([np.column_stack([a, b, d]), np.column_stack([a, d, c])])
    np.savez(path, vertices=V, faces=F)
    return path


def _start_and_wait_for_part(argv, cwd, out_dir, timeout=240):
    env = dict(os.environ, PYTHONPATH=str(ROOT), NUMBA_NUM_THREADS="1")
    proc = subprocess.Popen(
        [sys.executable, "-m", "meshcurv", *map(str, argv)],
        cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if list(out_dir.glob(".*.part")) or proc.poll() is not None:
            break
        time.sleep(0.02)
    return proc


@pytest.mark.slow
@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_sigterm_during_a_write_leaves_no_temporary_and_exits_143(tmp_path):
    import signal

    big = _grid_npz(tmp_path / "big.npz", 400)  # 160000 vertices: the CSV takes seconds
    out = tmp_path / "out"
    out.mkdir()
    argv = ["compute", big, "-o", out / "big.csv", "--no-principal"]
    proc = _start_and_wait_for_part(argv, tmp_path, out)
    assert proc.poll() is None, proc.communicate()
    time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert "terminated by SIGTERM" in err and "Traceback" not in err
    assert list(out.iterdir()) == []
    # SIGKILL cannot be handled: the temporary stays, and the next run into the folder removes it
    proc = _start_and_wait_for_part(argv, tmp_path, out)
    assert proc.poll() is None
    proc.kill()
    proc.communicate(timeout=60)
    (left,) = out.glob(".*.part")
    assert left.name.startswith(".big.csv.meshcurv-")
    r = _run("compute", big, "-o", out / "small.npz", "--no-principal", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "removed 1 temporary file(s)" in r.stderr
    assert sorted(p.name for p in out.iterdir()) == ["small.npz"]


def test_decoder_errors_of_a_damaged_file_are_user_errors(npz, tmp_path, monkeypatch, capsys):
    import zipfile

    import meshcurv.cli.common as cli

    def damaged(path, **kwargs):
        raise zipfile.BadZipFile("File is not a zip file")

    monkeypatch.setattr(cli, "read_mesh_info", damaged)
    assert main(["compute", str(npz), "-o", str(tmp_path / "o.npz")]) == 2
    (line,) = _lines(capsys.readouterr().err)
    assert line == (
        "meshcurv: error: the file is damaged or truncated (BadZipFile: File is not a zip file)"
    )


def test_conversion_warnings_are_one_line_each(tmp_path, capsys):
    pytest.importorskip("meshio")
    path = tmp_path / "quads.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nf 1 2 3 4\nf 2 5 6 3\n")
    assert main(["compute", str(path), "-o", str(tmp_path / "o.npz")]) == 0
    out, err = capsys.readouterr()
    (line,) = _lines(err)
    assert line.startswith("meshcurv: warning: ") and "triangulated" in line


# ---------------------------------------------------------------------------------------------
# less common paths, in-process on small meshes


def _block_import(monkeypatch, *names):
    for name in names:
        monkeypatch.setitem(sys.modules, name, None)  # "import name" raises ImportError


def test_several_files_without_tqdm_have_no_bar_but_every_line(npz, tmp_path, monkeypatch, capsys):
    _block_import(monkeypatch, "tqdm")
    other = _copy(npz, tmp_path / "other.npz")
    assert main(["compute", str(npz), str(other), "-o", str(tmp_path / "o") + "/", "--format",
                 "npz"]) == 0  # fmt: skip
    out = capsys.readouterr().out.splitlines()
    assert [line.split(" -> ")[0] for line in out] == [str(npz), str(other)]


def test_os_errors_are_one_line_with_the_file_name(npz, tmp_path, monkeypatch, capsys):
    import meshcurv.cli.compute as cli

    def disk_full(path, *args, **kwargs):
        raise OSError(28, "No space left on device", str(path))

    monkeypatch.setattr(cli, "write_fields", disk_full)
    assert main(["compute", str(npz), "-o", str(tmp_path / "o.npz")]) == 2
    (line,) = _lines(capsys.readouterr().err)
    assert line == f"meshcurv: error: No space left on device: {tmp_path / 'o.npz'}"

    def named(path, *args, **kwargs):  # the name is already in the message: not repeated
        raise OSError(5, f"Input/output error writing {path}", str(path))

    monkeypatch.setattr(cli, "write_fields", named)
    assert main(["compute", str(npz), "-o", str(tmp_path / "o.npz")]) == 2
    (line,) = _lines(capsys.readouterr().err)
    assert line == f"meshcurv: error: Input/output error writing {tmp_path / 'o.npz'}"


def test_no_weld_stl_keeps_every_facet_corner(tmp_path, capsys):
    s = meshes.icosphere(1)
    stl = tmp_path / "s.stl"
    facets = [
        "facet normal 0 0 0\nouter loop\n"
        + "".join(f"vertex {x!r} {y!r} {z!r}\n" for x, y, z in s.vertices[face].tolist())
        + "endloop\nendfacet\n"
        for face in s.faces
    ]
    stl.write_text("solid s\n" + "".join(facets) + "endsolid s\n")
    assert main(["info", str(stl), "--json", "--no-principal"]) == 0
    welded = _json_out(capsys)
    assert main(["info", str(stl), "--json", "--no-principal", "--no-weld-stl"]) == 0
    corners = _json_out(capsys)
    assert welded["n_vertices"] == s.vertices.shape[0]
    assert corners["n_vertices"] == 3 * s.faces.shape[0]
    assert "k1" not in corners["curvature"]  # --no-principal: no k1 statistics
    assert corners["shape"] is None
    out = tmp_path / "r.html"
    pytest.importorskip("plotly")
    assert main(["render", str(stl), "-o", str(out), "--no-weld-stl", "--title", "corners"]) == 0
    assert "corners" in out.read_text()


def _json_out(capsys) -> dict:
    import json

    return json.loads(capsys.readouterr().out)


def test_orient_on_a_non_orientable_strip_warns_in_one_line(tmp_path, capsys):
    from messy_cases import mobius

    V, F = mobius(12)
    path = tmp_path / "strip.npz"
    np.savez(path, vertices=V, faces=F)
    assert main(["compute", str(path), "-o", str(tmp_path / "o.npz"), "--orient"]) == 0
    err = _lines(capsys.readouterr().err)
    assert err[0].startswith("meshcurv: note: --orient reversed ")
    assert err[1] == (
        "meshcurv: warning: --orient: some component is not orientable (a Moebius-like strip); "
        "its faces cannot all agree, signs of H, k1, k2 stay unreliable there"
    )


def test_relative_radius_on_a_mesh_without_edge_length(tmp_path, capsys):
    from meshcurv.api import mean_edge_length as _mean_edge_length

    assert _mean_edge_length(np.zeros((3, 3)), np.array([[0, 0, 0]])) == 0.0  # no edges
    assert _mean_edge_length(np.eye(3), np.array([[0, 1, 2]])) == pytest.approx(math.sqrt(2))
    path = tmp_path / "flat.npz"  # three coincident corners: every edge has length 0
    np.savez(path, vertices=np.zeros((3, 3)), faces=np.array([[0, 1, 2]]))
    assert main(["compute", str(path), "-o", str(tmp_path / "o.npz"), "--radius", "2h"]) == 2
    (line,) = _lines(capsys.readouterr().err)
    assert line == (
        "meshcurv: error: --radius 2h: the mean edge length h of this mesh is 0; "
        "give an absolute radius instead"
    )
    assert not (tmp_path / "o.npz").exists()


def test_a_quantity_that_is_a_file_hints_at_the_argument_order(npz, tmp_path, capsys):
    other = _copy(npz, tmp_path / "other.npz")
    assert main(["compute", str(npz), "-q", "mean", str(other)]) == 2
    (line,) = _lines(capsys.readouterr().err)
    assert f"unknown quantity {other} (an input file? put --quantities after the input" in line


def test_info_of_a_mesh_without_usable_vertices(tmp_path, capsys):
    path = tmp_path / "tri.npz"  # one triangle: every vertex on the boundary
    np.savez(path, vertices=np.eye(3), faces=np.array([[0, 1, 2]]))
    assert main(["info", str(path), "--json"]) == 0
    data = _json_out(capsys)
    assert data["n_usable_vertices"] == 0
    assert data["curvature"] == {"K": None, "H": None, "k1": None, "k2": None}
    assert data["shape"] is None
    assert main(["info", str(path)]) == 0
    assert "surface area    0.866025" in capsys.readouterr().out


def test_json_values_are_plain_json():
    from meshcurv.cli.info import jsonable as _jsonable

    value = {1: (np.float32(1.5), np.int64(3)), "x": [float("nan"), -math.inf], "p": Path("a")}
    assert _jsonable(value) == {"1": [1.5, 3], "x": [None, None], "p": "a"}
    assert _jsonable(np.array([[1, 2]])) == [[1, 2]]


def test_size_and_count_arguments(capsys):
    import argparse

    from meshcurv.cli.common import read_options as _read_options
    from meshcurv.cli.render import parse_size as _parse_size

    assert _read_options(None) == {}  # no command-line options: read_mesh's defaults

    assert _parse_size("640") == (640, None)
    assert _parse_size("640x480") == (640, 480)
    for bad in ("wide", "1x2x3"):
        with pytest.raises(argparse.ArgumentTypeError, match="--size must look like 1500x1000"):
            _parse_size(bad)
    assert main(["render", "a.npz", "--size", "big"]) == 2
    assert "--size must look like 1500x1000 or 1500" in capsys.readouterr().err
    assert main(["compute", "a.npz", "--rings", "two"]) == 2
    assert "--rings must be an integer; got 'two'" in capsys.readouterr().err
    assert main(["compute", "a.npz", "--weld", "-1"]) == 2
    assert "--weld must be >= 0 and finite; got '-1'" in capsys.readouterr().err


def test_render_checks_before_computing(npz, tmp_path, capsys):
    assert main(["render", str(npz), "--field", "k1", "--no-principal"]) == 2
    (line,) = _lines(capsys.readouterr().err)
    assert line == "meshcurv: error: --field k1 needs principal curvatures: drop --no-principal"


def test_render_into_a_folder_and_to_html(npz, tmp_path, capsys):
    pytest.importorskip("matplotlib")
    pytest.importorskip("plotly")
    folder = tmp_path / "pictures"
    folder.mkdir()
    argv = ["render", str(npz), "-o", str(folder), "--size", "200", "--views", "top"]
    assert main(argv) == 0
    assert capsys.readouterr().out == f"wrote {folder / 'torus_mean.png'}\n"
    assert (folder / "torus_mean.png").stat().st_size > 1000
    html = tmp_path / "view.html"
    assert main(["render", str(npz), "-o", str(html), "--field", "k2", "--max-faces", "100"]) == 0
    assert "open it in a web browser; it needs no network" in capsys.readouterr().out
    text = html.read_text()
    assert "torus.npz (128 vertices, 256 faces)" in text and "k2" in text


def _small_demo_mesh(name):
    m = meshes.icosphere(1)
    if name == "torus":  # a mesh with exact values for only some quantities
        return type("Mesh", (), {"vertices": m.vertices, "faces": m.faces, "mean": m.mean})()
    return m


def test_demo_mesh_is_the_documented_torus():
    from meshcurv.cli.demo import demo_mesh as _demo_mesh

    t = _demo_mesh("torus")
    assert t.vertices.shape == (96 * 48, 3)
    assert np.ptp(t.vertices[:, 2]) == pytest.approx(2.0)  # minor radius 1
    assert np.max(np.linalg.norm(t.vertices[:, :2], axis=1)) == pytest.approx(4.0)  # 3 + 1
    s = _demo_mesh("sphere")
    assert s.vertices.shape == (2562, 3)  # 4 subdivisions of the icosahedron
    np.testing.assert_allclose(np.linalg.norm(s.vertices, axis=1), 1.0)


def test_demo_writes_a_picture_and_a_view_or_only_prints(tmp_path, monkeypatch, capsys):
    pytest.importorskip("matplotlib")
    pytest.importorskip("plotly")
    import meshcurv.cli.demo as cli
    import meshcurv.render

    real_render = meshcurv.render.render_curvatures

    def small_picture(*args, **kwargs):  # 300 pixels wide: fast as plain Python too
        return real_render(*args, size=(300, None), **kwargs)

    monkeypatch.setattr(meshcurv.render, "render_curvatures", small_picture)
    monkeypatch.setattr(cli, "demo_mesh", _small_demo_mesh)
    monkeypatch.chdir(tmp_path)
    assert main(["demo", "--mesh", "torus", "--no-picture"]) == 0
    out = capsys.readouterr().out
    assert "  mean " in out and "  gaussian " not in out  # only the quantities known exactly
    assert list(tmp_path.iterdir()) == []
    assert main([]) == 0  # no command: the demo, with both pictures
    out = capsys.readouterr().out
    assert out.startswith("meshcurv: no command given, running the demo (see meshcurv --help)")
    assert "wrote meshcurv_demo.png" in out and "wrote meshcurv_demo.html" in out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["meshcurv_demo.html", "meshcurv_demo.png"]


def test_a_parser_bug_is_an_internal_error(monkeypatch, capsys):
    import meshcurv.cli.main as cli

    def broken():
        raise AttributeError("no such option")

    monkeypatch.setattr(cli, "_parser", broken)
    assert main(["info", "a.npz"]) == 1
    (line,) = _lines(capsys.readouterr().err)
    assert line.startswith("meshcurv: internal error: AttributeError: no such option (this is a")


def test_ctrl_c_exits_130_with_one_line(npz, tmp_path, monkeypatch, capsys):
    import meshcurv.cli.common as cli

    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "compute", interrupted)
    assert main(["compute", str(npz), "-o", str(tmp_path / "o.npz")]) == 130
    assert capsys.readouterr().err == "meshcurv: interrupted\n"
    assert not (tmp_path / "o.npz").exists()


def test_a_closed_pipe_exits_0_quietly(npz, monkeypatch, capsys):
    """``meshcurv info X | head``: the reader stopped reading; nothing to report."""
    import meshcurv.cli.common as common
    import meshcurv.cli.main as cli

    redirected = []

    def closed(*args):
        raise BrokenPipeError(32, "Broken pipe")

    monkeypatch.setattr(common, "compute", closed)
    monkeypatch.setattr(cli.os, "dup2", lambda fd, to: redirected.append(to))
    monkeypatch.setattr(sys.stdout, "fileno", lambda: 1, raising=False)
    assert main(["info", str(npz)]) == 0
    assert redirected == [1]  # stdout now goes to /dev/null: no second error at exit
    assert capsys.readouterr().err == ""


def test_main_runs_outside_the_main_thread(npz, tmp_path):
    """Signal handlers can only be installed in the main thread; elsewhere main() still works."""
    import threading

    status = []
    thread = threading.Thread(
        target=lambda: status.append(main(["compute", str(npz), "-o", str(tmp_path / "o.npz")]))
    )
    thread.start()
    thread.join()
    assert status == [0] and (tmp_path / "o.npz").exists()


def test_platforms_without_sighup(npz, tmp_path, monkeypatch):
    import signal

    monkeypatch.delattr(signal, "SIGHUP", raising=False)
    assert main(["compute", str(npz), "-o", str(tmp_path / "o.npz")]) == 0
