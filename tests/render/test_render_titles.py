"""Titles and file names are drawn as text, whatever characters they hold."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from meshcurv import compute_curvatures
from meshcurv.reference.meshes import icosphere

S = icosphere(2)


@pytest.mark.parametrize("title", ["<!--<script>", "a </script> b", "x & y > z"])
def test_html_title_cannot_end_or_comment_out_the_script(tmp_path, title):
    # a title holding "<!--<script>" once left the page blank
    pytest.importorskip("plotly")
    from meshcurv.render import render_html

    c = compute_curvatures(S.vertices, S.faces)
    out = tmp_path / "view.html"
    render_html(S.vertices, S.faces, c, out, title=title)
    page = out.read_text(encoding="utf-8")
    scripts = re.findall(r"<script[^>]*>(.*?)</script>", page, flags=re.S)
    assert all("<!--" not in s and "<script" not in s for s in scripts)
    escaped = json.dumps(title).replace("<", "\\u003c").replace(">", "\\u003e")
    assert escaped.replace("&", "\\u0026") in page  # the title, as JSON that parses to it


@pytest.mark.slow  # a full-size picture: minutes in plain Python
@pytest.mark.parametrize("title", ["a $5 and $6.ply", "$\\frac{", "100% $x^2$"])
def test_png_title_with_dollars_is_drawn_as_written(tmp_path, title):
    # "a $5 and $6.ply" was once drawn as TeX ("a 5*and*6"), and some names raised
    pytest.importorskip("matplotlib")
    from meshcurv.render import render_curvatures

    out = tmp_path / "p.png"
    c = compute_curvatures(S.vertices, S.faces)
    render_curvatures(S.vertices, S.faces, c, out, title=title)
    assert out.stat().st_size > 1000
    assert np.frombuffer(out.read_bytes()[:8], np.uint8).tolist() == [
        137,
        80,
        78,
        71,
        13,
        10,
        26,
        10,
    ]
