"""Every verb that writes plans its output the same way: never an existing file without
--overwrite, never an input, never a link or a read-only file, always atomically."""

from __future__ import annotations

import os
import stat

import numpy as np
import pytest

from meshcurv.cli.main import main
from meshcurv.reference import meshes


@pytest.fixture
def mesh(tmp_path):
    t = meshes.torus(n_major=16, n_minor=8)
    path = tmp_path / "m.npz"
    np.savez(path, vertices=t.vertices, faces=t.faces)
    return path


def _picture_or_skip():
    pytest.importorskip("matplotlib")
    return ["--size", "200", "--views", "top"]


#: verb -> (arguments before -o, output name, extra arguments)
VERBS = {
    "compute": (["compute", "{in}"], "out.npz", ["-q", "mean"]),
    "render": (["render", "{in}"], "out.png", None),
    "geodesic": (["geodesic", "{in}", "-s", "0", "--method", "edges"], "out.npz", []),
    "flow": (["flow", "{in}", "--time-step", "0.01"], "out.npz", []),
    "features": (["features", "{in}"], "out.vtp", []),
    "segment": (["segment", "{in}"], "out.npz", []),
    "sample": (["sample", "torus", "-n", "8"], "out.npz", []),
}


def _argv(verb, mesh, out, *more):
    head, _, extra = VERBS[verb]
    if extra is None:
        extra = _picture_or_skip()
    return [a.replace("{in}", str(mesh)) for a in head] + ["-o", str(out), *extra, *more]


def _lines(err: str) -> list[str]:
    assert "Traceback" not in err
    return [ln for ln in err.splitlines() if ln.strip()]


@pytest.mark.parametrize("verb", sorted(VERBS))
def test_an_existing_output_is_kept_without_overwrite(verb, mesh, tmp_path, capsys):
    out = tmp_path / VERBS[verb][1]
    out.write_bytes(b"an earlier result")
    assert main(_argv(verb, mesh, out)) == 2
    (line,) = _lines(capsys.readouterr().err)
    assert line.startswith("meshcurv: error: ") and str(out) in line and "--overwrite" in line
    assert out.read_bytes() == b"an earlier result"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted({mesh.name, out.name})


@pytest.mark.parametrize("verb", sorted(VERBS))
def test_overwrite_replaces_it(verb, mesh, tmp_path, capsys):
    out = tmp_path / VERBS[verb][1]
    out.write_bytes(b"an earlier result")
    assert main(_argv(verb, mesh, out, "--overwrite")) == 0, capsys.readouterr().err
    assert out.read_bytes() != b"an earlier result" and out.stat().st_size > 100
    assert f"{out}" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted({mesh.name, out.name})


@pytest.mark.parametrize("verb", sorted(set(VERBS) - {"sample"}))
def test_the_input_is_never_the_output(verb, mesh, tmp_path, capsys):
    before = mesh.read_bytes()
    for out in (mesh, tmp_path / "sub" / ".." / mesh.name):
        (tmp_path / "sub").mkdir(exist_ok=True)
        head, _, extra = VERBS[verb]
        argv = [a.replace("{in}", str(mesh)) for a in head] + ["-o", str(out), "--overwrite"]
        assert main(argv + (extra or [])) == 2
        (line,) = _lines(capsys.readouterr().err)
        assert "never overwrites an input" in line or "writes" in line
    assert mesh.read_bytes() == before


def test_links_and_read_only_files_are_never_replaced(mesh, tmp_path, capsys):
    target = tmp_path / "elsewhere.npz"
    target.write_bytes(b"kept")
    link = tmp_path / "link.npz"
    link.symlink_to(target)
    argv = ["flow", str(mesh), "--time-step", "0.01", "--overwrite", "-o"]
    assert main([*argv, str(link)]) == 2
    assert "symbolic link" in capsys.readouterr().err and target.read_bytes() == b"kept"
    target.chmod(stat.S_IRUSR)
    try:
        assert main([*argv, str(target)]) == 2
        assert "read-only" in capsys.readouterr().err and target.read_bytes() == b"kept"
    finally:
        target.chmod(stat.S_IRUSR | stat.S_IWUSR)


def test_ctrl_c_while_writing_leaves_no_temporary(mesh, tmp_path, monkeypatch, capsys):
    out = tmp_path / "out.npz"
    out.write_bytes(b"an earlier result")

    def interrupted_savez(fh, **arrays):
        fh.write(b"half a file")
        raise KeyboardInterrupt

    monkeypatch.setattr(np, "savez", interrupted_savez)
    argv = ["segment", str(mesh), "-o", str(out), "--overwrite"]
    assert main(argv) == 130
    assert capsys.readouterr().err.strip().splitlines()[-1] == "meshcurv: interrupted"
    assert out.read_bytes() == b"an earlier result"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.npz", "out.npz"]


def test_a_folder_output_and_the_default_name(mesh, tmp_path, capsys):
    assert main(["geodesic", str(mesh), "-s", "0", "--method", "edges"]) == 0
    assert (tmp_path / "m.geodesic.npz").exists()
    assert main(["geodesic", str(mesh), "-s", "0", "--method", "edges"]) == 2
    assert "m.geodesic.npz exists; pass --overwrite" in capsys.readouterr().err
    folder = tmp_path / "out"
    assert main(["flow", str(mesh), "--time-step", "0.01", "-o", f"{folder}{os.sep}"]) == 2
    assert "does not exist" in capsys.readouterr().err  # a folder is not created for one file
    folder.mkdir()
    assert main(["flow", str(mesh), "--time-step", "0.01", "-o", str(folder)]) == 0
    assert (folder / "m.flow.ply").exists()


def test_an_unknown_output_suffix_names_the_formats(mesh, tmp_path, capsys):
    assert main(["flow", str(mesh), "--time-step", "0.01", "-o", str(tmp_path / "a.obj")]) == 2
    (line,) = _lines(capsys.readouterr().err)
    assert "flow writes .vtp .ply .vtu .vtk .npz .csv" in line and "a.obj" in line
    assert main(["render", str(mesh), "-o", str(tmp_path / "a.ply")]) == 2
    assert "render writes .png" in capsys.readouterr().err


def test_demo_refuses_to_replace_its_picture_and_saves_its_mesh(tmp_path, monkeypatch, capsys):
    import meshcurv.cli.demo as demo

    monkeypatch.setattr(demo, "demo_mesh", lambda name: meshes.torus(n_major=16, n_minor=8))
    monkeypatch.chdir(tmp_path)
    assert main(["demo", "--no-picture", "--save-mesh", "t.ply"]) == 0
    assert "wrote t.ply" in capsys.readouterr().out
    first = (tmp_path / "t.ply").read_bytes()
    assert main(["demo", "--no-picture", "--save-mesh", "t.ply"]) == 2
    assert "t.ply exists; pass --overwrite" in capsys.readouterr().err
    assert main(["demo", "--no-picture", "--save-mesh", "t.ply", "--overwrite"]) == 0
    assert (tmp_path / "t.ply").read_bytes() == first
    assert main(["demo", "--no-picture", "--save-mesh", "t.obj"]) == 2
    assert "--save-mesh writes .ply" in capsys.readouterr().err
    (tmp_path / "meshcurv_demo.png").write_bytes(b"old")
    assert main(["demo"]) == 0  # the default pictures of an earlier run are kept, and it says so
    assert "meshcurv_demo.png / meshcurv_demo.html exist and are kept" in capsys.readouterr().err
    assert (tmp_path / "meshcurv_demo.png").read_bytes() == b"old"
    assert main(["demo", "-o", "meshcurv_demo.png", "--html", "v.html"]) == 2  # names given
    assert "meshcurv_demo.png exists; pass --overwrite" in capsys.readouterr().err


@pytest.mark.parametrize("verb", ["compute", "render", "demo", "sample", "geodesic", "flow",
                                  "features", "segment", "remesh"])  # fmt: skip
def test_every_verb_that_writes_lists_its_formats_and_overwrite(verb, capsys):
    with pytest.raises(SystemExit):
        from meshcurv.cli.main import _parser

        _parser().parse_args([verb, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--overwrite" in text
    expected = {"render": ".png", "features": ".vtp", "demo": ".ply"}.get(verb, ".npz")
    assert expected in text


def test_main_help_says_what_each_format_needs(capsys):
    assert main(["--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert ".stl .obj .off .npz and ASCII or binary triangle .ply (nothing extra)" in text
    assert "other .ply (plyfile)" in text
    assert "(meshio)" in text


def test_temporaries_of_a_killed_run_are_removed_by_the_next_verb(mesh, tmp_path, capsys):
    stale = tmp_path / ".out.npz.meshcurv-999999999-0123abcd.part"  # no such process
    stale.write_bytes(b"half a file")
    argv = ["segment", str(mesh), "-o", str(tmp_path / "out.npz")]
    assert main(argv) == 0
    assert "removed 1 temporary file(s) left by an interrupted meshcurv run" in (
        capsys.readouterr().err
    )
    assert not stale.exists()


def test_a_second_plain_demo_keeps_the_first_pictures_and_says_so(tmp_path, monkeypatch, capsys):
    from meshcurv.cli.main import main

    monkeypatch.chdir(tmp_path)
    (tmp_path / "meshcurv_demo.png").write_bytes(b"first run")
    assert main(["demo", "--mesh", "sphere"]) == 0
    assert (tmp_path / "meshcurv_demo.png").read_bytes() == b"first run"
    assert "are kept (meshcurv demo --overwrite" in capsys.readouterr().err
    (tmp_path / "mine.png").write_bytes(b"mine")  # a name the user gave: the usual refusal
    assert main(["demo", "--mesh", "sphere", "-o", "mine.png"]) == 2
    assert (tmp_path / "mine.png").read_bytes() == b"mine"
