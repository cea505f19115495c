"""Where ``meshcurv compute`` writes: every target checked before any file is read.

Inputs are ``.npz`` files (no meshio needed). Each reproducer of a lost or replaced file has its
own test; the inputs' bytes are compared before and after every run.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from meshcurv.cli.main import main
from meshcurv.io import OutputPlanError, plan_outputs, remove_stale_temporaries
from meshcurv.io.write import STALE_AFTER, atomic_path
from meshcurv.reference import meshes

IS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0


@pytest.fixture(scope="module")
def mesh():
    return meshes.torus(n_major=12, n_minor=6)


def _npz(path: Path, mesh) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "wb") as fh:
        np.savez(fh, vertices=mesh.vertices, faces=mesh.faces)
    return path


def _snapshot(*paths: Path) -> dict:
    return {p: p.read_bytes() for p in paths}


def _unchanged(snapshot: dict) -> None:
    for path, data in snapshot.items():
        assert path.read_bytes() == data, f"{path} was modified"


def _error(capsys) -> str:
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("meshcurv: error: "), err
    return lines[0]


# ---------------------------------------------------------------------------------------------
# generated names never hit an input


def test_folder_output_skips_names_of_other_inputs(tmp_path, mesh, monkeypatch, capsys):
    """``compute x x_2 -o ./``: x's output must not be written over x_2 before it is read."""
    monkeypatch.chdir(tmp_path)
    x, x2 = _npz(tmp_path / "x.npz", mesh), _npz(tmp_path / "x_2.npz", mesh)
    before = _snapshot(x, x2)
    assert main(["compute", "x.npz", "x_2.npz", "-o", "./", "--format", "npz"]) == 0
    _unchanged(before)
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "x.npz", "x_2.npz", "x_2_2.npz", "x_3.npz",
    ]  # fmt: skip
    out = capsys.readouterr().out
    assert "x.npz -> x_3.npz" in out and "x_2.npz -> x_2_2.npz" in out


def test_beside_output_skips_an_input_of_that_name(tmp_path, mesh, capsys):
    """``compute a a.curvatures``: the first output name is the second input."""
    a = _npz(tmp_path / "a.npz", mesh)
    ac = _npz(tmp_path / "a.curvatures.npz", mesh)
    before = _snapshot(a, ac)
    assert main(["compute", str(a), str(ac), "--format", "npz"]) == 0
    _unchanged(before)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["a.curvatures.curvatures.npz", "a.curvatures.npz", "a.curvatures_2.npz",
                     "a.npz"]  # fmt: skip


def test_plan_outputs_names_depend_only_on_the_inputs(tmp_path, mesh):
    a = _npz(tmp_path / "a.npz", mesh)
    first = plan_outputs([a], fmt="npz")
    assert first == [tmp_path / "a.curvatures.npz"]
    first[0].write_bytes(b"old result")
    with pytest.raises(OutputPlanError, match="exists; pass --overwrite"):
        plan_outputs([a], fmt="npz")
    assert plan_outputs([a], fmt="npz", overwrite=True) == first  # the same name, replaced


def test_same_stems_in_one_folder_keep_their_suffix(tmp_path, mesh):
    a = _npz(tmp_path / "a.npz", mesh)
    sub = _npz(tmp_path / "sub" / "a.npz", mesh)
    out = plan_outputs([a, sub], str(tmp_path / "out") + "/", "vtp")
    assert [p.name for p in out] == ["a_npz.vtp", "a_npz_2.vtp"]
    assert (tmp_path / "out").is_dir()


def test_an_input_given_twice_is_an_error(tmp_path, mesh):
    a = _npz(tmp_path / "a.npz", mesh)
    (tmp_path / "sub").mkdir()
    with pytest.raises(OutputPlanError, match="same file"):
        plan_outputs([a, tmp_path / "sub" / ".." / "a.npz"])


# ---------------------------------------------------------------------------------------------
# an explicit -o that is an input


@pytest.mark.parametrize("spelling", ["plain", "dotdot", "symlink", "hardlink"])
def test_output_that_is_the_input_is_refused(tmp_path, mesh, capsys, spelling):
    a = _npz(tmp_path / "coloured.npz", mesh)
    (tmp_path / "sub").mkdir()
    target = {
        "plain": a,
        "dotdot": tmp_path / "sub" / ".." / "coloured.npz",
        "symlink": tmp_path / "link.npz",
        "hardlink": tmp_path / "hard.npz",
    }[spelling]
    if spelling == "symlink":
        target.symlink_to(a)
    if spelling == "hardlink":
        os.link(a, target)
    before = _snapshot(a)
    for extra in ([], ["--overwrite"]):
        assert main(["compute", str(a), "-o", str(target), *extra]) == 2
        line = _error(capsys)
        assert "never overwrites an input" in line or "symbolic link" in line, line
    _unchanged(before)
    if spelling == "symlink":
        assert target.is_symlink()


# ---------------------------------------------------------------------------------------------
# existing outputs


def test_existing_output_is_kept_without_overwrite(tmp_path, mesh, capsys):
    a = _npz(tmp_path / "a.npz", mesh)
    out = tmp_path / "a.csv"
    out.write_text("precious\n")
    assert main(["compute", str(a), "-o", str(out)]) == 2
    assert "exists; pass --overwrite" in _error(capsys)
    assert out.read_text() == "precious\n"
    os.chmod(out, 0o640)
    assert main(["compute", str(a), "-o", str(out), "--overwrite"]) == 0
    assert out.read_text().startswith("vertex,x,y,z,")
    assert out.stat().st_mode & 0o777 == 0o640  # the replaced file keeps its mode


def test_batch_does_not_start_when_any_target_is_taken(tmp_path, mesh, capsys):
    a, b = _npz(tmp_path / "a.npz", mesh), _npz(tmp_path / "b.npz", mesh)
    out = tmp_path / "out"
    out.mkdir()
    (out / "b.npz").write_bytes(b"keep")
    assert main(["compute", str(a), str(b), "-o", str(out), "--format", "npz"]) == 2
    assert "b.npz exists" in _error(capsys)
    assert sorted(p.name for p in out.iterdir()) == ["b.npz"]  # a was not computed either


def test_symlink_output_is_refused_even_with_overwrite(tmp_path, mesh, capsys):
    a = _npz(tmp_path / "a.npz", mesh)
    elsewhere = tmp_path / "elsewhere.csv"
    elsewhere.write_text("other data\n")
    link = tmp_path / "out.csv"
    link.symlink_to(elsewhere)
    for extra in ([], ["--overwrite"]):
        assert main(["compute", str(a), "-o", str(link), *extra]) == 2
        assert "symbolic link" in _error(capsys)
    assert link.is_symlink() and elsewhere.read_text() == "other data\n"


def test_read_only_output_is_refused_even_with_overwrite(tmp_path, mesh, capsys):
    a = _npz(tmp_path / "a.npz", mesh)
    out = tmp_path / "a.csv"
    out.write_text("protected\n")
    os.chmod(out, 0o444)
    for extra in ([], ["--overwrite"]):
        assert main(["compute", str(a), "-o", str(out), *extra]) == 2
        assert "read-only" in _error(capsys)
    assert out.read_text() == "protected\n" and out.stat().st_mode & 0o777 == 0o444


@pytest.mark.skipif(IS_ROOT, reason="root may write into any folder")
def test_unwritable_folder_is_reported_before_reading(tmp_path, mesh, capsys):
    a = _npz(tmp_path / "a.npz", mesh)
    locked = tmp_path / "locked"
    locked.mkdir()
    os.chmod(locked, 0o555)
    try:
        assert main(["compute", str(a), "-o", str(locked) + "/"]) == 2
        assert "permission denied" in _error(capsys)
    finally:
        os.chmod(locked, 0o755)


def test_no_clobber_write_keeps_a_file_that_appears_meanwhile(tmp_path):
    target = tmp_path / "late.csv"
    with pytest.raises(FileExistsError, match="appeared"):
        with atomic_path(target, overwrite=False) as tmp:
            tmp.write_text("new\n")
            target.write_text("written by someone else\n")
    assert target.read_text() == "written by someone else\n"
    assert [p.name for p in tmp_path.iterdir()] == ["late.csv"]


# ---------------------------------------------------------------------------------------------
# stale temporaries


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_stale_temporaries_are_removed_and_nothing_else(tmp_path, mesh, capsys):
    a = _npz(tmp_path / "a.npz", mesh)
    out = tmp_path / "out"
    out.mkdir()
    dead = out / f".a.npz.meshcurv-{_dead_pid()}-0123abcd.part"
    live_fresh = out / f".a.npz.meshcurv-{os.getppid()}-89abcdef.part"
    live_old = out / f".b.npz.meshcurv-{os.getppid()}-00000000.part"
    keep = [
        out / ".a.npz.0123abcd.part",  # another program's naming
        out / "notes.part",
        out / f".a.npz.meshcurv-{os.getppid()}-0123abcd.part.bak",
        out / f"a.npz.meshcurv-{_dead_pid()}-0123abcd.part",  # not hidden
    ]
    for p in [dead, live_fresh, live_old, *keep]:
        p.write_bytes(b"x" * 10)
    old = time.time() - STALE_AFTER - 5
    os.utime(live_old, (old, old))
    link = out / f".c.npz.meshcurv-{_dead_pid()}-fedcba98.part"
    link.symlink_to(a)
    assert main(["compute", str(a), "-o", str(out) + "/", "--format", "npz"]) == 0
    err = capsys.readouterr().err
    assert "removed 2 temporary file(s) left by an interrupted meshcurv run" in err
    assert not dead.exists() and not live_old.exists()
    assert live_fresh.exists() and link.is_symlink() and all(p.exists() for p in keep)
    assert a.exists()


def test_remove_stale_temporaries_ignores_the_running_process(tmp_path):
    mine = tmp_path / f".x.csv.meshcurv-{os.getpid()}-0123abcd.part"
    mine.write_bytes(b"")
    old = time.time() - 3600
    os.utime(mine, (old, old))
    assert remove_stale_temporaries(tmp_path) == []
    assert remove_stale_temporaries(tmp_path / "missing") == []
    assert mine.exists()


def test_plan_outputs_option_errors(tmp_path, mesh):
    a = _npz(tmp_path / "a.npz", mesh)
    b = _npz(tmp_path / "b.npz", mesh)
    with pytest.raises(OutputPlanError, match="contradicts"):
        plan_outputs([a], str(tmp_path / "o.csv"), "vtp")
    with pytest.raises(OutputPlanError, match="one file but there are 2 inputs"):
        plan_outputs([a, b], str(tmp_path / "o.csv"))
    with pytest.raises(ValueError, match="unknown output format"):
        plan_outputs([a], str(tmp_path / "o.txt"))
    with pytest.raises(ValueError, match="unknown output format"):
        plan_outputs([a], fmt="xyz")
    with pytest.raises(OutputPlanError, match="no input"):
        plan_outputs([])
    assert issubclass(OutputPlanError, ValueError)
    # a name without an output suffix is a folder when there are several inputs
    assert plan_outputs([a, b], str(tmp_path / "results"), "csv") == [
        tmp_path / "results" / "a.csv", tmp_path / "results" / "b.csv",
    ]  # fmt: skip
    assert plan_outputs([a], str(tmp_path / "o.VTP")) == [tmp_path / "o.VTP"]
