"""Which vertices a picture greys out, and the caption's words."""

from __future__ import annotations

import dataclasses

import numpy as np

from meshcurv import compute_curvatures
from meshcurv.mesh import flags as fl
from meshcurv.reference.meshes import icosphere
from meshcurv.render import style as st


def test_a_failed_principal_fit_greys_only_the_principal_fields():
    # vertices whose principal fit failed were grey even when the field drawn was H
    s = icosphere(2)
    c = compute_curvatures(s.vertices, s.faces)
    flags = c.flags.copy()
    flags[:5] |= fl.FIT_FALLBACK
    c = dataclasses.replace(c, flags=flags)
    for name in ("mean", "gaussian", "angle_defect"):
        assert np.all(st.curvature_style(c, name).status[:5] == st.VALUE), name
    for name in ("k1", "k2", "shape_index", "curvedness", "gaussian_fit", "mean_fit"):
        assert np.all(st.curvature_style(c, name).status[:5] == st.EXCLUDED), name
    boundary = c.flags.copy()
    boundary[:5] |= fl.BOUNDARY  # still excluded from every curvature field
    c2 = dataclasses.replace(c, flags=boundary)
    assert np.all(st.curvature_style(c2, "mean").status[:5] == st.EXCLUDED)


def test_the_caption_says_2nd_and_98th():
    s = icosphere(2)
    c = compute_curvatures(s.vertices, s.faces * 1)
    text = st.curvature_style(c, "curvedness").limit_text
    assert "2nd … 98th percentiles" in text and "2th" not in text
    assert st.ordinal(1) == "1st" and st.ordinal(13) == "13th" and st.ordinal(2.5) == "2.5th"
