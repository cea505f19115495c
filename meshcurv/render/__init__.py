"""Pictures of per-vertex fields: static PNG (matplotlib) and an interactive HTML view (plotly).

Both share the colour rules of :mod:`meshcurv.render.style` (undefined and excluded vertices,
categorical legends, robust limits) and the camera, depth and face-budget rules of
:mod:`meshcurv.render.view`. matplotlib and plotly are optional (``pip install
'meshcurv[plot]'`` / ``'meshcurv[html]'``) and imported only when a picture is drawn.

Functions
---------
:func:`.render_field`
    PNG of one field given as an array.
:func:`.render_curvatures`
    PNG of one field of a :class:`meshcurv.Curvatures` result, with the field rules.
:func:`.render_html`
    one self-contained HTML file with every field of a result, a field selector and hover.
"""

from __future__ import annotations

from .html import render_html
from .png import import_matplotlib, render_curvatures, render_field
from .style import FIELD_LABELS, SIGNED_FIELDS
from .view import UP_AXES, VIEWS

__all__ = [
    "FIELD_LABELS",
    "SIGNED_FIELDS",
    "UP_AXES",
    "VIEWS",
    "import_matplotlib",
    "render_curvatures",
    "render_field",
    "render_html",
]
