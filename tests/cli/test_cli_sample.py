"""``meshcurv sample``: analytic surfaces written as mesh files."""

from __future__ import annotations

import numpy as np
import pytest

from meshcurv import read_mesh
from meshcurv.cli.main import main
from meshcurv.cli.sample import make_sample, sample_names
from meshcurv.reference import meshes


def test_list_prints_every_surface(capsys):
    assert main(["sample", "--list"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in out] == list(sample_names())
    assert {"sphere", "torus", "ellipsoid", "cylinder", "capsule", "saddle", "bowl"} <= set(
        sample_names()
    )


@pytest.mark.parametrize("suffix", [".ply", ".vtp", ".npz"])
def test_writes_the_generator_s_mesh(suffix, tmp_path, capsys):
    out = tmp_path / f"t{suffix}"
    assert main(["sample", "torus", "-n", "12", "-o", str(out)]) == 0
    assert f"wrote {out}  (torus: 72 vertices, 144 faces)" in capsys.readouterr().out
    t = meshes.torus(n_major=12, n_minor=6)
    if suffix == ".vtp":
        pv = pytest.importorskip("pyvista")
        V = np.asarray(pv.read(out).points)
    else:
        V, F = read_mesh(out)
        np.testing.assert_array_equal(F, t.faces)
    np.testing.assert_allclose(V, t.vertices, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", sample_names())
def test_every_surface_at_a_small_resolution(name):
    V, F = make_sample(name, 2 if name in ("sphere", "ellipsoid", "two_spheres") else 8)
    assert V.shape[1] == 3 and F.shape[1] == 3 and F.max() < len(V)


def test_scale_noise_and_jitter(tmp_path):
    from meshcurv.api import mean_edge_length, vertex_normals

    V0, F = make_sample("sphere", 2)
    V2, _ = make_sample("sphere", 2, scale=2.0)
    np.testing.assert_allclose(V2, 2 * V0)
    V, _ = make_sample("sphere", 2, noise=0.1, seed=3)
    again, _ = make_sample("sphere", 2, noise=0.1, seed=3)
    np.testing.assert_array_equal(V, again)  # the seed fixes the noise
    moved = V - V0
    normals = vertex_normals(V0, F)
    along = np.einsum("ij,ij->i", moved, normals)
    np.testing.assert_allclose(np.linalg.norm(moved, axis=1), np.abs(along), atol=1e-12)
    h = mean_edge_length(V0, F)
    assert 0.05 * h < np.std(along) < 0.15 * h  # LEVEL x h x N(0, 1)
    J, _ = make_sample("saddle", 9, jitter=0.2, seed=1)
    S, _ = make_sample("saddle", 9)
    assert not np.array_equal(J, S) and J.shape == S.shape
    np.testing.assert_allclose(J[:, 2], (J[:, 0] ** 2 - J[:, 1] ** 2) / 2)  # still on the surface


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["sample", "cube", "-o", "x.ply"], "unknown surface 'cube'; choose from: sphere"),
        (["sample", "sphere", "--jitter", "0.1", "-o", "x.ply"], "--jitter applies to the grid"),
        (["sample", "torus", "--jitter", "0.7", "-o", "x.ply"], "jitter must be in [0, 0.5)"),
        (["sample", "-o", "x.ply"], "name a surface (meshcurv sample --list"),
        (["sample", "torus", "-o", "x.stl"], "sample writes .ply .vtp .npz .vtu .vtk"),
        (["sample", "torus", "--noise", "-1"], "expected a number >= 0"),
    ],
)
def test_errors_are_one_line(argv, message, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("meshcurv: error: ") and message in err and len(err.splitlines()) == 1
    assert not (tmp_path / "x.ply").exists()


def test_make_sample_names_the_surfaces():
    with pytest.raises(ValueError, match="unknown surface 'cube'; choose from: sphere"):
        make_sample("cube")


def test_default_name_is_beside(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["sample", "bowl", "-n", "5"]) == 0
    assert (tmp_path / "bowl.ply").exists()
