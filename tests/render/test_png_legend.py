"""The legend of a categorical field stays inside the picture, however long its entries."""

from __future__ import annotations

import numpy as np
import pytest

from meshcurv.reference.meshes import icosphere
from meshcurv.render import png
from meshcurv.render import style as st

pytest.importorskip("matplotlib")

# full-size pictures: the rasterizer in plain Python (NUMBA_DISABLE_JIT=1) takes minutes
pytestmark = pytest.mark.slow


@pytest.mark.parametrize("width", [1500, 600])
def test_long_category_names_wrap_into_rows_inside_the_picture(width):
    # the legend of shape classes and flags was cut at the right edge ("NORMAL_UNDEFI...")
    s = icosphere(2)
    n = s.n_vertices
    codes = np.arange(n) % 7
    names = {i: f"NORMAL_UNDEFINED|FIT_FALLBACK|CATEGORY_{i}" for i in range(7)}
    style = st.field_style("flags", codes.astype(float), categories=names)
    fig = png._figure(s.vertices, s.faces, style, views=("iso",), size=(width, None))
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legend = next(ax for ax in fig.axes if ax.get_gid() == "legend").get_legend()
    box = legend.get_window_extent(renderer)
    assert box.x0 >= 0 and box.x1 <= fig.bbox.width + 0.5
    assert legend._ncols < 5  # wrapped into rows  # noqa: SLF001


def test_short_names_keep_one_row():
    s = icosphere(1)
    style = st.field_style("is_boundary", np.zeros(s.n_vertices), categories={0: "interior"})
    assert png._legend_grid(style, 1400, 12) == (1, 1)
    many = st.field_style("x", np.arange(s.n_vertices) % 4.0, categories={i: "a" for i in range(4)})
    assert png._legend_grid(many, 1400, 12) == (4, 1)
