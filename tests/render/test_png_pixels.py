"""What the PNG shows, read back from the file: the nearer surface, and each status's grey."""

from __future__ import annotations

import numpy as np
import pytest

from meshcurv.render import style as st
from meshcurv.render.view import camera

pytest.importorskip("matplotlib")

# full-size pictures: the rasterizer in plain Python (NUMBA_DISABLE_JIT=1) takes minutes
pytestmark = pytest.mark.slow


def square(centre, right, up, half, n=6):
    s = np.linspace(-half, half, n)
    a, b = np.meshgrid(s, s, indexing="ij")
    V = centre + a.reshape(-1, 1) * right + b.reshape(-1, 1) * up
    idx = (np.arange(n)[:, None] * n + np.arange(n))[:-1, :-1].ravel()
    F = np.vstack([np.column_stack([idx, idx + n, idx + n + 1]),
                   np.column_stack([idx, idx + n + 1, idx + 1])])  # fmt: skip
    return V, F


def count_near(image, rgb, tol=0.02):
    return int(np.count_nonzero(np.all(np.abs(image[..., :3] - rgb) < tol, axis=-1)))


@pytest.mark.parametrize("near_status", ["excluded", "undefined"])
def test_the_nearer_surface_is_drawn_in_its_own_grey(tmp_path, near_status):
    # a reversed depth test at the call site, or the two greys swapped, would show the other
    import matplotlib.image

    from meshcurv.render import render_field

    right, up, toward = camera("front", "z")
    Vn, Fn = square(0.5 * toward, right, up, 1.0)  # near and larger: hides the far one
    Vf, Ff = square(-0.5 * toward, right, up, 0.6)
    if np.dot(np.cross(Vn[Fn[0, 1]] - Vn[Fn[0, 0]], Vn[Fn[0, 2]] - Vn[Fn[0, 0]]), toward) < 0:
        Fn, Ff = Fn[:, ::-1], Ff[:, ::-1]  # both face the viewer
    V = np.vstack([Vn, Vf])
    F = np.vstack([Fn, Ff + len(Vn)])
    near = np.arange(len(V)) < len(Vn)
    kinds = {"excluded": near if near_status == "excluded" else ~near}
    kinds["undefined"] = ~kinds["excluded"]
    out = tmp_path / "p.png"
    render_field(V, F, np.linspace(0, 1, len(V)), out, views=("front",), up="z",
                 undefined=kinds["undefined"], excluded=kinds["excluded"])  # fmt: skip
    image = matplotlib.image.imread(out)
    seen = st.EXCLUDED_RGB if near_status == "excluded" else st.UNDEFINED_RGB
    hidden = st.UNDEFINED_RGB if near_status == "excluded" else st.EXCLUDED_RGB
    shades = np.linspace(0.55, 1.0, 46)  # the light of a face: 0.55 + 0.45 |n . light|
    visible = max(count_near(image, seen * s) for s in shades)
    behind = max(count_near(image, hidden * s) for s in shades[:-1])  # not the legend swatch
    assert visible > 2000
    assert behind < 0.02 * visible
