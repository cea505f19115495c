"""Pictures: the PNG exists, has the requested size, is not blank; big meshes are sampled."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from meshcurv import meshes
from meshcurv.cli import main
from meshcurv.io import MissingDependencyError
from meshcurv.render import render_field


@pytest.fixture(scope="module")
def torus():
    return meshes.torus(n_major=24, n_minor=12)


def _pixels(path):
    image = pytest.importorskip("matplotlib.image")
    return image.imread(str(path))


def test_render_png_size_and_content(tmp_path, torus):
    pytest.importorskip("matplotlib")
    path = render_field(torus.vertices, torus.faces, torus.mean, tmp_path / "h.png",
                        field="mean", size=(900, 600))  # fmt: skip
    pixels = _pixels(path)
    assert pixels.shape[:2] == (600, 900)
    rgb = pixels[..., :3]
    assert rgb.std() > 0.05  # not blank
    # the diverging map puts colour (not just grey/black text) into the picture
    assert np.count_nonzero(np.ptp(rgb, axis=-1) > 0.2) > 5_000
    assert [p.name for p in tmp_path.iterdir()] == ["h.png"]  # no temporary file left


def test_render_samples_big_meshes_and_handles_nan(tmp_path, torus):
    pytest.importorskip("matplotlib")
    values = torus.gaussian.copy()
    values[:10] = np.nan
    kwargs = {"field": "gaussian", "max_faces": 100, "views": ["top"], "size": (400, 300)}
    path = render_field(torus.vertices, torus.faces, values, tmp_path / "k.png", **kwargs)
    assert _pixels(path).shape[:2] == (300, 400)


def test_render_argument_errors(tmp_path, torus):
    pytest.importorskip("matplotlib")
    V, F = torus.vertices, torus.faces
    with pytest.raises(ValueError, match="one per vertex"):
        render_field(V, F, np.zeros(3), tmp_path / "x.png")
    with pytest.raises(ValueError, match="vector field"):
        render_field(V, F, np.zeros((len(V), 3)), tmp_path / "x.png")
    with pytest.raises(ValueError, match="views must be"):
        render_field(V, F, torus.mean, tmp_path / "x.png", views=["sideways"])
    with pytest.raises(ValueError, match="clip"):
        render_field(V, F, torus.mean, tmp_path / "x.png", clip=60)
    assert list(tmp_path.iterdir()) == []


def test_render_without_matplotlib(tmp_path, torus, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(MissingDependencyError, match=r"pip install 'meshcurv\[plot\]'"):
        render_field(torus.vertices, torus.faces, torus.mean, tmp_path / "x.png")
    path = tmp_path / "t.npz"
    np.savez(path, vertices=torus.vertices, faces=torus.faces)
    assert main(["render", str(path), "-o", str(tmp_path / "x.png")]) == 2
    assert "pip install 'meshcurv[plot]'" in capsys.readouterr().err


def test_cli_render(tmp_path, torus, capsys):
    pytest.importorskip("matplotlib")
    path = tmp_path / "t.npz"
    np.savez(path, vertices=torus.vertices, faces=torus.faces)
    out = tmp_path / "pic.png"
    argv = ["render", str(path), "-o", str(out), "--field", "k2", "--size", "640x480"]
    assert main(argv) == 0
    assert _pixels(out).shape[:2] == (480, 640)
    assert main(["render", str(path), "--field", "normals"]) == 2
    assert main(["render", str(path), "--field", "bogus"]) == 2
    err = capsys.readouterr().err
    assert "vector field" in err and "unknown --field 'bogus'" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pic.png", "t.npz"]
