"""The interactive HTML view: one self-contained file, every field, the face budget, and a check
in a real (headless) browser that the mesh is drawn and the selector lists the fields."""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

from meshcurv import compute_curvatures
from meshcurv.cli.main import main
from meshcurv.io import MissingDependencyError
from meshcurv.reference import meshes
from meshcurv.render import render_html
from meshcurv.render import style as st

pytest.importorskip("plotly")

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "chrome")


@pytest.fixture(scope="module")
def torus():
    m = meshes.torus(n_major=24, n_minor=12)
    return m.vertices, m.faces, compute_curvatures(m.vertices, m.faces)


def _data(path) -> dict:
    text = path.read_text(encoding="utf-8")
    match = re.search(r'<script type="application/json" id="meshcurv-data">(.*?)</script>', text,
                      re.S)  # fmt: skip
    return json.loads(match.group(1))


def _decode(s, dtype):
    return np.frombuffer(base64.b64decode(s), dtype=dtype)


def test_html_is_self_contained_and_offers_every_field(tmp_path, torus):
    V, F, c = torus
    path = render_html(V, F, c, tmp_path / "view.html", field="k1")
    text = path.read_text(encoding="utf-8")
    assert not re.search(r"<script[^>]+src=", text)  # nothing fetched at view time
    assert not re.search(r"<link[^>]+href=", text)
    assert "Plotly.newPlot" in text and len(text) > 1_000_000  # plotly.js embedded
    data = _data(path)
    names = [f["name"] for f in data["fields"]]
    assert names[0] == "k1"  # the chosen field first
    assert sorted(names) == sorted(st.drawable_fields(c))
    assert {"dir1", "dir2", "shape_class", "flags", "is_boundary"} <= set(names)
    options = re.findall(r'<option value="(\d+)"', text)
    assert options == [str(i) for i in range(len(names))]
    assert np.array_equal(_decode(data["ids"], np.uint32), np.arange(len(V)))
    assert _decode(data["faces"], np.uint32).size == F.size
    assert [p.name for p in tmp_path.iterdir()] == ["view.html"]


def test_html_colours_are_those_of_the_png_rules(tmp_path, torus):
    V, F, c = torus
    data = _data(render_html(V, F, c, tmp_path / "view.html"))
    by_name = {f["name"]: f for f in data["fields"]}
    for name in ("mean", "shape_index", "shape_class"):
        rgb = _decode(by_name[name]["colours"], np.uint8).reshape(-1, 3)
        expected = np.round(255 * st.curvature_style(c, name).vertex_rgb()).astype(np.uint8)
        assert np.array_equal(rgb, expected)
    assert by_name["dir1"]["ticks"] is not None
    assert by_name["shape_class"]["categories"]


def test_html_face_budget_decimates_and_says_so(tmp_path, torus):
    V, F, c = torus
    data = _data(render_html(V, F, c, tmp_path / "v.html", max_faces=200))
    faces = _decode(data["faces"], np.uint32).reshape(-1, 3)
    ids = _decode(data["ids"], np.uint32)
    assert 0 < len(faces) <= 200 and faces.max() < len(ids) and ids.max() < len(V)
    assert any("decimated by vertex clustering" in n for n in data["notes"])
    # values shown are the original vertices' values
    mean = next(f for f in data["fields"] if f["name"] == "mean")
    assert np.allclose(_decode(mean["values"], np.float32), c.mean[ids].astype(np.float32))


def test_html_errors(tmp_path, torus, monkeypatch):
    V, F, c = torus
    with pytest.raises(ValueError, match="unknown field 'bogus'"):
        render_html(V, F, c, tmp_path / "v.html", field="bogus")
    with pytest.raises(ValueError, match="max_faces"):
        render_html(V, F, c, tmp_path / "v.html", max_faces=0)
    monkeypatch.setitem(sys.modules, "plotly", None)
    monkeypatch.setitem(sys.modules, "plotly.offline", None)
    with pytest.raises(MissingDependencyError, match=r"pip install 'meshcurv\[html\]'"):
        render_html(V, F, c, tmp_path / "v.html")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_cli_render_html_and_demo_write_both(tmp_path, monkeypatch, capsys):
    m = meshes.torus(n_major=24, n_minor=12)
    path = tmp_path / "t.npz"
    np.savez(path, vertices=m.vertices, faces=m.faces)
    out = tmp_path / "view.html"
    assert main(["render", str(path), "-o", str(out), "--field", "gaussian", "--up", "z"]) == 0
    assert "open it in a web browser" in capsys.readouterr().out
    assert _data(out)["fields"][0]["name"] == "gaussian"
    monkeypatch.chdir(tmp_path)
    assert main(["demo", "--mesh", "sphere", "-o", "demo.png"]) == 0
    said = capsys.readouterr().out
    assert "wrote demo.png" in said and "wrote demo.html" in said
    assert (tmp_path / "demo.png").stat().st_size > 10_000
    assert (tmp_path / "demo.html").stat().st_size > 1_000_000


def _browser() -> str | None:
    for name in BROWSERS:
        found = shutil.which(name)
        if found:
            return found
    return None


@pytest.mark.slow
def test_html_view_draws_the_mesh_in_a_headless_browser(tmp_path, torus):
    V, F, c = torus
    page = render_html(V, F, c, tmp_path / "view.html", field="gaussian")
    pixels, dom = _screenshot(_browser_or_skip(), page, tmp_path)
    # the selector lists every field, and plotly built its WebGL scene
    options = re.findall(r'<option value="\d+"[^>]*>([^<]+?) —', dom)
    assert sorted(options) == sorted(st.drawable_fields(c))
    assert "gl-container" in dom and "<canvas" in dom
    assert "Gaussian curvature K" in dom  # the legend was written by the page's script
    plot = pixels[60:550]  # the plot area, below the selector
    coloured = np.ptp(plot, axis=-1) > 0.15  # blue/red of the diverging map, not grey/white
    assert coloured.mean() > 0.03, "the mesh was not drawn"
    blue = (plot[..., 2] > plot[..., 0] + 0.15) & coloured
    red = (plot[..., 0] > plot[..., 2] + 0.15) & coloured
    assert blue.sum() > 500 and red.sum() > 500  # K < 0 inside, K > 0 outside the torus


def _browser_or_skip() -> str:
    browser = _browser()
    if browser is None:
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail("CI: no chromium found; .ci/run installs it with apt-get install chromium")
        pytest.skip("no chromium on this machine (apt-get install chromium)")
    return browser


def _screenshot(browser, page, tmp_path):
    """``(pixels, dom)``: the page at 900 x 700 in a headless browser, RGB in [0, 1]."""
    flags = [
        "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--virtual-time-budget=4000", "--window-size=900,700",
    ]  # fmt: skip
    shot = tmp_path / "shot.png"
    run = subprocess.run(
        [browser, *flags, f"--user-data-dir={tmp_path / 'profile'}", f"--screenshot={shot}",
         "--dump-dom", page.as_uri()],
        capture_output=True, text=True, timeout=90,
    )  # fmt: skip
    assert shot.exists(), run.stderr[-2000:]
    from matplotlib import image

    return image.imread(str(shot))[..., :3], run.stdout


@pytest.mark.slow
@pytest.mark.parametrize("up, axes", [("y", (1.0, 3.0, 0.6)), ("z", (0.6, 1.0, 3.0))])
def test_a_long_mesh_fits_the_frame_upright(tmp_path, up, axes):
    """A mesh three times longer along its up axis is drawn whole, upright and large: its
    pixels keep a margin from the plot's edges (plotly's "data" box put its ends outside)."""
    m = meshes.ellipsoid(3, axes)
    c = compute_curvatures(m.vertices, m.faces)
    page = render_html(m.vertices, m.faces, c, tmp_path / "view.html", up=up)
    pixels, _ = _screenshot(_browser_or_skip(), page, tmp_path)
    plot = pixels[:530]  # above the legend's colour ramp; the plot starts below the selector
    coloured = np.ptp(plot, axis=-1) > 0.15
    rows = np.flatnonzero(coloured.any(axis=1))
    cols = np.flatnonzero(coloured.any(axis=0))
    assert rows.size and rows[0] >= 40 and rows[-1] <= 520  # inside the plot, with a margin
    height, width = rows[-1] - rows[0], cols[-1] - cols[0]
    assert height >= 0.4 * 490  # large: at least 40% of the plot's height
    assert height > 1.5 * width  # upright: the long (up) axis drawn vertically


def test_the_scene_box_follows_the_mesh(tmp_path):
    m = meshes.ellipsoid(2, (1.0, 3.0, 0.6))
    c = compute_curvatures(m.vertices, m.faces)
    data = _data(render_html(m.vertices, m.faces, c, tmp_path / "view.html", up="y"))
    aspect = np.array([data["aspect"][k] for k in "xyz"])
    assert np.allclose(aspect, np.array([1.0, 3.0, 0.6]) / 3.0, rtol=0.02)
    eye = np.array([data["eye"][k] for k in "xyz"])
    assert np.linalg.norm(eye) == pytest.approx(1.25 * np.linalg.norm(aspect))
    assert [data["up"][k] for k in "xyz"] == [0.0, 1.0, 0.0]


def test_html_defaults_are_pinned(tmp_path, torus):
    V, F, c = torus
    a = render_html(V, F, c, tmp_path / "a.html")
    b = render_html(V, F, c, tmp_path / "b.html", field="mean", fields=None, title=None,
                    up="auto", max_faces=200_000, clip=2.0)  # fmt: skip
    assert a.read_bytes() == b.read_bytes()
