"""One voice: warnings and notes name the command-line fix and the file once, with and without
--workers; flow shows its progress; a closed pipe ends quietly; the documented commands run."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from meshcurv.cli.main import main
from meshcurv.reference import meshes

ROOT = Path(__file__).resolve().parents[2]
QUADS = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nf 1 2 3 4\nf 2 5 6 3\n"


def _warnings(err: str) -> list[str]:
    assert "Traceback" not in err
    return [ln for ln in err.splitlines() if ln.startswith("meshcurv: warning: ")]


def _inside_out(tmp_path) -> Path:
    s = meshes.icosphere(2)
    path = tmp_path / "inside_out.npz"
    np.savez(path, vertices=s.vertices, faces=s.faces[:, ::-1])
    return path


def test_orientation_warnings_name_the_flag(tmp_path, capsys):
    path = _inside_out(tmp_path)
    assert main(["compute", str(path), "-o", str(tmp_path / "o.npz"), "-q", "mean"]) == 0
    (line,) = _warnings(capsys.readouterr().err)
    assert "inside out" in line and line.endswith("rerun with --orient")
    assert "orient_faces" not in line


def test_batch_warnings_name_each_file_once(tmp_path, capsys):
    a, b = tmp_path / "a.obj", tmp_path / "b.obj"
    a.write_text(QUADS)
    b.write_text(QUADS)
    assert main(["compute", str(a), str(b), "-o", f"{tmp_path / 'out'}/", "--format", "npz"]) == 0
    lines = _warnings(capsys.readouterr().err)
    assert lines == [
        f"meshcurv: warning: {p}: triangulated 2 quad(s) into 4 triangles (split along the 0-2 "
        "diagonal)"
        for p in (a, b)
    ]


@pytest.mark.parametrize("extra", [[], ["--orient"]])
def test_warnings_are_the_same_with_workers(extra, tmp_path, capsys):
    a = tmp_path / "a.obj"
    a.write_text(QUADS)
    b = _inside_out(tmp_path)
    argv = ["compute", str(a), str(b), "--format", "npz", "-q", "mean", *extra]
    assert main([*argv, "-o", f"{tmp_path / 'plain'}/"]) == 0
    plain = sorted(_warnings(capsys.readouterr().err))
    assert main([*argv, "-o", f"{tmp_path / 'batch'}/", "--workers", "0", "--no-progress"]) == 0
    batch = sorted(_warnings(capsys.readouterr().err))
    assert plain == batch and len(plain) == (1 if extra else 2)


def _unwelded_stl(tmp_path) -> Path:
    s = meshes.capsule(12)
    rng = np.random.default_rng(0)
    facets = []
    for face in s.faces:
        corners = s.vertices[face] + rng.normal(0, 1e-8, (3, 3))
        facets.append(
            "facet normal 0 0 0\nouter loop\n"
            + "".join(f"vertex {x!r} {y!r} {z!r}\n" for x, y, z in corners.tolist())
            + "endloop\nendfacet\n"
        )
    path = tmp_path / "cad.stl"
    path.write_text("solid cad\n" + "".join(facets) + "endsolid cad\n")
    return path


def test_an_unwelded_stl_gets_a_hint_to_weld(tmp_path, capsys):
    stl = _unwelded_stl(tmp_path)
    assert main(["compute", str(stl), "-o", str(tmp_path / "o.npz"), "-q", "mean"]) == 0
    assert "rerun with --weld 1e-6" in capsys.readouterr().err
    assert main(["info", str(stl), "--no-principal"]) == 0
    assert "rerun with --weld 1e-6" in capsys.readouterr().err
    argv = ["compute", str(stl), "-o", str(tmp_path / "w.npz"), "-q", "mean", "--weld", "1e-6"]
    assert main(argv) == 0
    assert "rerun with --weld" not in capsys.readouterr().err
    assert main(["info", str(stl), "--no-principal", "--weld", "1e-6"]) == 0
    assert "rerun with --weld" not in capsys.readouterr().err


def test_a_clean_mesh_gets_no_weld_hint(tmp_path, capsys):
    path = tmp_path / "quads.obj"
    path.write_text(QUADS)  # every vertex on the boundary, none at the same position
    assert main(["compute", str(path), "-o", str(tmp_path / "o.npz")]) == 0
    assert "--weld" not in capsys.readouterr().err


def _sphere(tmp_path) -> Path:
    s = meshes.icosphere(1)
    path = tmp_path / "s.npz"
    np.savez(path, vertices=s.vertices, faces=s.faces)
    return path


def test_flow_prints_a_line_every_few_seconds_without_tqdm(tmp_path, monkeypatch, capsys):
    import meshcurv.cli.tools as tools

    monkeypatch.setitem(sys.modules, "tqdm", None)
    monkeypatch.setattr(tools, "PROGRESS_SECONDS", 0.0)
    argv = ["flow", str(_sphere(tmp_path)), "--time-step", "0.001", "--steps", "3"]
    assert main(argv) == 0
    err = capsys.readouterr().err.splitlines()
    assert err == [f"flow: step {k} of 3 ({k / 3:.0%})" for k in (1, 2, 3)]
    assert main([*argv, "--no-progress", "-o", str(tmp_path / "quiet.npz")]) == 0
    assert capsys.readouterr().err == ""


def test_flow_updates_a_tqdm_bar(tmp_path, monkeypatch):
    import types

    updates = []

    class Bar:
        def __init__(self, total, **kwargs):
            self.n, self.total, self.closed = 0, total, False

        def update(self, k):
            self.n += k
            updates.append(self.n)

        def close(self):
            updates.append("closed")

    monkeypatch.setitem(sys.modules, "tqdm", types.SimpleNamespace(tqdm=Bar))
    argv = ["flow", str(_sphere(tmp_path)), "--time-step", "0.001", "--steps", "4"]
    assert main(argv) == 0
    assert updates == [1, 2, 3, 4, "closed"]


def test_flow_refuses_a_huge_number_of_steps(tmp_path, capsys):
    from meshcurv.config import MAX_FLOW_STEPS

    path = _sphere(tmp_path)
    argv = ["flow", str(path), "--time-step", "0.001", "--steps", str(MAX_FLOW_STEPS + 1)]
    assert main(argv) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("meshcurv: error: steps must be at most 100,000")
    assert not path.with_name("s.flow.npz").exists()


def test_info_into_a_closed_pipe_exits_0_quietly(tmp_path):
    path = _sphere(tmp_path)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    p = subprocess.Popen(
        [sys.executable, "-m", "meshcurv", "info", str(path)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
    )
    p.stdout.close()  # as `| head -0` does: the first line written meets a closed pipe
    try:
        _, err = p.communicate(timeout=300)
    finally:
        p.kill()
    assert p.returncode == 0 and b"Error" not in err and b"Traceback" not in err


def _bash_snippets() -> list[str]:
    text = (ROOT / "docs" / "cli.md").read_text()
    lines = []
    for block in re.findall(r"```bash\n(.*?)```", text, flags=re.S):
        lines += [ln for ln in block.splitlines() if ln.strip() and not ln.startswith("#")]
    return lines


@pytest.mark.slow  # about 40 s as plain Python
def test_the_documented_commands_run_from_an_empty_folder(tmp_path, monkeypatch, capsys):
    pytest.importorskip("matplotlib")
    monkeypatch.chdir(tmp_path)
    lines = _bash_snippets()
    assert any(ln.startswith("meshcurv sample") for ln in lines)
    for line in lines:
        argv = shlex.split(line)
        assert argv[0] == "meshcurv", line
        assert main(argv[1:]) == 0, (line, capsys.readouterr().err)


def test_a_closed_pipe_without_a_file_descriptor(tmp_path, monkeypatch, capsys):
    import meshcurv.cli.common as common

    def closed(*args):
        raise BrokenPipeError(32, "Broken pipe")

    monkeypatch.setattr(common, "compute", closed)  # captured stdout has no fileno()
    assert main(["info", str(_sphere(tmp_path))]) == 0
    assert capsys.readouterr().err == ""
