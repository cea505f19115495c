"""Static pictures of a field: several depth-correct views, a colour bar or legend, a histogram.

Each view is scan-converted with a z-buffer (:func:`meshcurv.render.view.rasterize`) at twice
the output resolution and averaged down (smooth edges). A pixel of a continuous field shows the
field interpolated linearly over the face from its usable corners; a pixel whose nearest corner is
undefined or excluded shows that status's grey, and a categorical field shows the category of the
nearest corner (categories are never blended). Faces are lit by a head light (flat shading, so
facets stay visible); back sides of faces, seen on open or inconsistently wound meshes, are
hatched. matplotlib (the optional ``plot`` extra) only lays out the images, text, colour bar and
histogram; it is imported when a picture is drawn, never by ``import meshcurv``.

The picture is as tall as its content: the views fill the width at one common scale, and the
colour bar, histogram and notes follow directly below them.
"""

from __future__ import annotations

import os
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._validate import check_mesh
from ..io import MissingDependencyError, atomic_path
from . import style as _style
from .view import (
    VIEWS,
    camera,
    choose_up,
    closed_outward,
    cluster_decimate,
    rasterize,
    shade_pixels,
)

__all__ = ["render_curvatures", "render_field"]

_SUPERSAMPLE = 2


def import_matplotlib():
    """Matplotlib's Figure and Agg canvas classes (:class:`~meshcurv.io.MissingDependencyError`)."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise MissingDependencyError(
            "rendering needs the optional package matplotlib: pip install 'meshcurv[plot]'"
        ) from None
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    return Figure, FigureCanvasAgg


def _check_views(views: Sequence[str]) -> list[str]:
    views = list(views)
    unknown = [v for v in views if v not in VIEWS]
    if unknown or not 1 <= len(views) <= 4:
        raise ValueError(
            f"views must be 1 to 4 names from {', '.join(VIEWS)}; got {', '.join(views) or 'none'}"
        )
    return views


class _Scene:
    """The mesh as drawn: up axis, optional decimation, culling rule, face normals."""

    def __init__(self, V, F, style, up: str, max_faces: int | None, up_fallback: str = "z"):
        self.up, self.up_reason = choose_up(V, F, up, up_fallback)
        self.cull, self.topology = closed_outward(V, F)
        self.m_original = F.shape[0]
        budget = F.shape[0] if max_faces is None else int(max_faces)
        keep, faces, self.cell = cluster_decimate(V, F, budget)
        self.decimated = faces.shape[0] < F.shape[0] and self.cell > 0
        self.keep = keep
        self.V = V[keep]
        self.F = faces
        self.values = style.values[keep]
        self.status = style.status[keep]
        self.directions = None if style.directions is None else style.directions[keep]
        if style.kind != "continuous":  # categories and the surface under ticks: fixed colours
            self.vertex_rgb = style.vertex_rgb()[keep]
        n = np.cross(
            self.V[faces[:, 1]] - self.V[faces[:, 0]], self.V[faces[:, 2]] - self.V[faces[:, 0]]
        )
        length = np.linalg.norm(n, axis=1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            self.normals = np.where(length > 0, n / length, 0.0)

    def notes(self) -> list[str]:
        out = [f"up axis {self.up} ({self.up_reason}; --up x|y|z to change)"]
        if self.cull:
            out.append("closed surface: faces turned away from the viewer are culled")
        else:
            out.append(f"{self.topology} surface: hatched pixels show the back side of faces")
        if self.decimated:
            out.append(
                f"drawn: {len(self.F):,} of {self.m_original:,} faces, decimated by vertex "
                f"clustering (grid cell {self.cell:.3g}); each drawn vertex is an original one"
            )
        return out


def _project(scene: _Scene, view: str):
    right, up, toward = camera(view, scene.up)
    centre = 0.5 * (scene.V.min(axis=0) + scene.V.max(axis=0))
    rel = scene.V - centre
    return rel @ right, rel @ up, rel @ toward, (right, up, toward)


def _shade_view(scene: _Scene, style, view: str, scale: float, box):
    """RGBA image of one view (final resolution) and the z-buffer data used for ticks."""
    X, Y, Z, (right, up, toward) = _project(scene, view)
    xmin, xmax, ymin, ymax = box
    ss = _SUPERSAMPLE
    w = max(int(np.ceil((xmax - xmin) * scale)), 1)
    h = max(int(np.ceil((ymax - ymin) * scale)), 1)
    px = (X - xmin) * scale * ss
    py = (ymax - Y) * scale * ss
    facing = scene.normals @ toward
    draw = facing > 0 if scene.cull else np.ones(len(scene.F), dtype=bool)
    zbuf = np.full((h * ss, w * ss), -np.inf)
    fid = np.full((h * ss, w * ss), -1, dtype=np.int64)
    bary = np.zeros((h * ss, w * ss, 2))
    rasterize(px, py, Z, scene.F, draw, zbuf, fid, bary)

    light = toward + 0.4 * up - 0.3 * right
    light /= np.linalg.norm(light)
    face_shade = 0.55 + 0.45 * np.abs(scene.normals @ light)
    if style.kind == "continuous":
        table, vertex_rgb = style.cmap.table, np.zeros((1, 3))
    else:
        table, vertex_rgb = np.zeros((2, 3)), scene.vertex_rgb
    status_rgb = np.array([[0.0, 0.0, 0.0], _style.UNDEFINED_RGB, _style.EXCLUDED_RGB])
    rgb = np.zeros((h, w, 3))
    alpha = np.zeros((h, w))
    shade_pixels(
        fid, bary, scene.F, scene.values, scene.status, vertex_rgb, style.kind == "continuous",
        float(style.lo), float(style.hi), table, status_rgb, face_shade, facing < 0, 3 * ss, ss,
        rgb, alpha,
    )  # fmt: skip
    image = np.concatenate([rgb, alpha[..., None]], axis=2)
    return image, (px / ss, py / ss, Z, zbuf, scale, right, up)


def _ticks(scene: _Scene, style, raster, shape):
    """Segments (k, 2, 2) in pixel coordinates and their colouring values, visible vertices."""
    px, py, Z, zbuf, scale, right, up = raster
    h, w = shape
    ss = _SUPERSAMPLE
    ok = scene.status == _style.VALUE
    i = np.clip((px * ss).astype(np.int64), 0, w * ss - 1)
    j = np.clip((py * ss).astype(np.int64), 0, h * ss - 1)
    finite = np.isfinite(zbuf)
    depth_range = float(np.ptp(zbuf[finite])) if finite.any() else 1.0
    tol = 0.01 * depth_range + 3.0 / scale
    visible = ok & (zbuf[j, i] - Z <= tol)
    g = max(8.0, max(w, h) / 45.0)  # one tick per g x g pixel cell
    cells = (py // g).astype(np.int64) * (int(w // g) + 2) + (px // g).astype(np.int64)
    centre_dist = np.hypot(px % g - g / 2, py % g - g / 2)
    idx = np.nonzero(visible)[0]
    if idx.size == 0:
        return np.zeros((0, 2, 2)), np.zeros(0)
    order = idx[np.lexsort((centre_dist[idx], cells[idx]))]
    first = np.ones(order.size, dtype=bool)
    first[1:] = cells[order][1:] != cells[order][:-1]
    chosen = order[first]
    half = 0.42 * g / scale  # world length of half a tick
    d = scene.directions[chosen]
    dx, dy = (d @ right) * half * scale, -(d @ up) * half * scale
    p = np.stack([px[chosen], py[chosen]], axis=1)
    delta = np.stack([dx, dy], axis=1)
    return np.stack([p - delta, p + delta], axis=1), scene.values[chosen]


def render_curvatures(
    vertices: Any,
    faces: Any,
    curvatures: Any,
    path: str | os.PathLike,
    *,
    field: str = "mean",
    clip: float = 2.0,
    **kwargs: Any,
) -> Path:
    """Draw one field of a :class:`meshcurv.Curvatures` result, with the rules of the fields.

    The shape index is undefined grey where the curvedness is at or below the flat tolerance of
    ``shape_class``; ``dir1``/``dir2`` are drawn as ticks coloured by ``k1``/``k2`` (undefined at
    umbilics); boundary and flagged vertices are dark grey and left out of the limits and the
    histogram; ``shape_class``, ``flags`` and ``is_boundary`` get a legend of categories (see
    :mod:`meshcurv.render.style`).

    Parameters
    ----------
    vertices, faces : array_like
        The mesh the result was computed on.
    curvatures : meshcurv.Curvatures
    path : str or path-like
        Output picture (PNG recommended; any format matplotlib writes, by suffix). Atomic.
    field : str
        A scalar field, ``shape_class``/``flags``/``is_boundary``, or ``dir1``/``dir2``.
    clip : float
        Percent of usable values cut at each end for the colour limits.
    **kwargs
        ``title``, ``views``, ``up``, ``up_fallback``, ``max_faces``, ``size``, ``dpi`` of
        :func:`render_field`.

    Returns
    -------
    pathlib.Path
    """
    V, F = check_mesh(vertices, faces)
    _check_clip(clip)
    style = _style.curvature_style(curvatures, field, clip=clip)
    if style.values.shape[0] != V.shape[0]:
        raise ValueError(
            f"curvatures has {style.values.shape[0]} vertices but the mesh has {V.shape[0]}"
        )
    return _draw(V, F, style, path, **kwargs)


def _check_clip(clip: float) -> None:
    if not 0 <= clip < 50:
        raise ValueError(f"clip must be a percentage in [0, 50); got {clip}")


def render_field(
    vertices: Any,
    faces: Any,
    values: Any,
    path: str | os.PathLike,
    *,
    field: str = "",
    title: str | None = None,
    views: Sequence[str] = ("iso", "front", "top"),
    up: str = "auto",
    up_fallback: str = "z",
    max_faces: int | None = None,
    clip: float = 2.0,
    signed: bool | None = None,
    undefined: Any = None,
    excluded: Any = None,
    categories: dict[int, str] | None = None,
    size: tuple[int, int | None] = (1500, None),
    dpi: int = 100,
) -> Path:
    """Draw the mesh coloured by a per-vertex field, with a histogram, and save it as PNG.

    Parameters
    ----------
    vertices : (n, 3) array_like
    faces : (m, 3) array_like of int
    values : (n,) array_like
        The per-vertex field (category codes when ``categories`` is given). NaN vertices are
        drawn "undefined" grey and left out of the limits and the histogram.
    path : str or path-like
        Output picture (any format matplotlib writes, by suffix; PNG recommended). Atomic.
    field : str
        Name of the field (``"mean"``, ``"gaussian"``, ...), for the labels and the default of
        ``signed``.
    title : str, optional
        Heading of the picture.
    views : sequence of str
        One to four names from :data:`meshcurv.render.view.VIEWS`.
    up : {"auto", "x", "y", "z"}
        The mesh's vertical axis, which names the views (see :mod:`meshcurv.render.view`).
    up_fallback : {"x", "y", "z"}
        The axis ``"auto"`` keeps when the mesh has no flat base.
    max_faces : int, optional
        Face budget: above it the mesh is decimated by vertex clustering (noted on the picture).
        Default: draw every face (the z-buffer's cost is linear in the faces).
    clip : float
        Percent of usable values cut at each end for the colour limits (0 <= clip < 50).
    signed : bool, optional
        Diverging colour map centred on 0. Default: True for the fields in
        :data:`meshcurv.render.style.SIGNED_FIELDS` and for any field with values of both signs.
    undefined : (n,) bool array_like, optional
        Vertices where the field is undefined: drawn grey, out of the limits and histogram.
    excluded : (n,) bool array_like, optional
        Vertices whose values are not estimates (boundary, flagged): dark grey, out of the limits
        and histogram.
    categories : dict of int to str, optional
        Draw ``values`` as category codes with these names (discrete colours and a legend).
    size : (int, int or None)
        Width and height in pixels; height None (the default) makes the picture as tall as its
        content.
    dpi : int
        Resolution used to lay out text; the pixel size is ``size`` whatever ``dpi`` is.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ValueError
        for a wrong shape of ``values``, an unknown view or up axis, or bad
        ``clip``/``size``/``max_faces``.
    MissingDependencyError
        if matplotlib is not installed.
    """
    V, F = check_mesh(vertices, faces)
    values = np.asarray(values, dtype=np.float64)
    if values.shape != (V.shape[0],):
        raise ValueError(
            f"values must have shape ({V.shape[0]},), one per vertex; got {values.shape}"
            + ("; pick one component of a vector field" if values.ndim == 2 else "")
        )
    _check_clip(clip)
    style = _style.field_style(
        field, values, clip=clip, signed=signed, undefined=undefined, excluded=excluded,
        categories=categories,
        undefined_reason="no value (NaN)" if undefined is None else "undefined",
        excluded_reason="excluded (not an estimate)",
    )  # fmt: skip
    return _draw(V, F, style, path, title=title, views=views, up=up, up_fallback=up_fallback,
                 max_faces=max_faces, size=size, dpi=dpi)  # fmt: skip


def _draw(V, F, style, path, *, dpi=100, **kwargs) -> Path:
    fig = _figure(V, F, style, dpi=dpi, **kwargs)
    path = Path(path)
    suffix = path.suffix.lstrip(".").lower() or "png"
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=suffix, dpi=dpi)
    return path


def _figure(
    V, F, style, *, title=None, views=("iso", "front", "top"), up="auto", up_fallback="z",
    max_faces=None, size=(1500, None), dpi=100,
):  # fmt: skip
    """Lay out the picture; return the matplotlib figure (not saved)."""
    views, width, height = _check_figure_options(views, max_faces, size, up)
    Figure, FigureCanvasAgg = import_matplotlib()
    from matplotlib.colors import LinearSegmentedColormap

    scene = _Scene(V, F, style, up, max_faces, up_fallback)
    lay = _layout(scene, style, views, width, height, dpi)
    fig = Figure(figsize=(width / dpi, lay.height / dpi), dpi=dpi)
    FigureCanvasAgg(fig)
    heading = title or f"{style.label} on {V.shape[0]} vertices, {F.shape[0]} faces"
    # parse_math=False: a "$" in a file name is a dollar sign, not TeX
    fig.text(0.5, 1 - 0.55 * lay.title_h / lay.height, heading, ha="center", va="center",
             fontsize=lay.small + 3, parse_math=False)  # fmt: skip
    cmap_mpl = None
    if style.cmap is not None:
        cmap_mpl = LinearSegmentedColormap.from_list(style.cmap.name, style.cmap.table)
    _draw_views(fig, lay, scene, style, views)
    if style.kind == "categorical":
        _draw_category_legend(fig, lay, style)
    else:
        _draw_colour_bar(fig, lay, style, cmap_mpl)
    top = lay.title_h + lay.view_title_h + lay.views_h + lay.legend_h + 1.3 * lay.line
    hax = lay.axes(fig, 0.07 * width, top, 0.9 * width, lay.hist_h - 3.0 * lay.line)
    hax.set_gid("histogram")
    _histogram(hax, style, cmap_mpl, lay.small)
    wrapped = []
    for t in lay.notes:
        wrapped.extend(textwrap.wrap(t, int(width / (lay.small * 0.62))))
    fig.text(0.01, 0.3 * lay.line / lay.height, "\n".join(wrapped), fontsize=lay.small,
             color="0.25", va="bottom", ha="left", linespacing=1.3, parse_math=False)  # fmt: skip
    return fig


def _check_figure_options(views, max_faces, size, up) -> tuple[list[str], int, int | None]:
    """The views, width and height (None: as tall as the content) of a picture, checked."""
    views = _check_views(views)
    if max_faces is not None and int(max_faces) < 1:
        raise ValueError(f"max_faces must be at least 1; got {max_faces}")
    width, height = size
    width = int(width)
    height = None if height is None else int(height)
    if width < 200 or (height is not None and height < 200):
        raise ValueError(f"size must be at least 200 x 200 pixels; got {width} x {height}")
    if up not in ("auto", "x", "y", "z"):
        raise ValueError(f"up must be one of auto, x, y, z; got {up!r}")
    return views, width, height


@dataclass(frozen=True)
class _Layout:
    """Where the parts of a picture go, in pixels from the top left; text sizes in points."""

    width: int
    height: int
    small: float  # text size (points)
    line: float  # pixels per text line
    boxes: list  # (xmin, xmax, ymin, ymax) of each view, in world units
    ext_x: np.ndarray  # width of each view, in world units
    margin: float
    gap: float  # between two views
    scale: float  # pixels per world unit, common to all views
    title_h: float
    view_title_h: float
    legend_h: float
    views_h: float
    hist_h: float
    notes: list
    legend_columns: int = 5

    def axes(self, fig, x0, top, w, h):
        """New axes in the pixel box ``(left, top, width, height)``."""
        return fig.add_axes(
            [x0 / self.width, 1 - (top + h) / self.height, w / self.width, h / self.height]
        )


def _layout(scene: _Scene, style, views: list[str], width: int, height: int | None, dpi) -> _Layout:
    """Sizes of the title, views, legend, histogram and notes; the common scale of the views."""
    small = float(np.clip(width / 150, 7, 10))  # points
    line = small * dpi / 72.0 * 1.45  # pixels per text line
    boxes = []
    for name in views:
        X, Y, _, _ = _project(scene, name)
        boxes.append((X.min(), X.max(), Y.min(), Y.max()))
    ext_x = np.array([max(b[1] - b[0], 1e-300) for b in boxes])
    ext_y = max(max(b[3] - b[2], 1e-300) for b in boxes)
    margin, gap = 0.02 * width, 0.03 * width
    s_width = (width - 2 * margin - gap * (len(views) - 1)) / ext_x.sum()
    notes = scene.notes() + style.notes
    note_lines = sum(len(textwrap.wrap(t, int(width / (small * 0.62)))) for t in notes)
    title_h = 2.4 * line
    view_title_h = 1.5 * line
    legend_columns, legend_rows = _legend_grid(style, width - 2 * margin, small * dpi / 72.0)
    legend_h = (2.9 + 1.3 * legend_rows) * line
    notes_h = (note_lines + 0.6) * line
    hist_min = max(7.5 * line, 0.13 * width)
    fixed = title_h + view_title_h + legend_h + notes_h
    if height is None:
        scale = s_width
        if scale * ext_y > 0.75 * width:
            scale = 0.75 * width / ext_y
        views_h = scale * ext_y
        hist_h = hist_min
        height = int(np.ceil(fixed + views_h + hist_h))
    else:
        scale = min(s_width, max(height - fixed - hist_min, 20.0) / ext_y)
        views_h = scale * ext_y
        hist_h = height - fixed - views_h
    return _Layout(width, height, small, line, boxes, ext_x, margin, gap, scale, title_h,
                   view_title_h, legend_h, views_h, hist_h, notes, legend_columns)  # fmt: skip


def _legend_labels(style) -> list[str]:
    """The texts of the legend's entries, in order (categories, then the grey statuses)."""
    labels = [f"{n} ({count})" for _code, n, _c, count in style.categories or ()]
    return labels + [t for _c, t in style.legend]


def _legend_grid(style, width_px: float, font_px: float) -> tuple[int, int]:
    """Columns and rows of the legend so that its longest entry fits the width (up to 5).

    An entry is about 0.62 em per character plus 3 em for the patch and the gaps (DejaVu Sans,
    matplotlib's default font): five columns of "NORMAL_UNDEFINED (12)" do not fit a 1500-pixel
    picture, so they wrap into more rows instead of running off the right edge.
    """
    labels = _legend_labels(style) if style.kind == "categorical" else [t for _c, t in style.legend]
    if not labels:
        return 1, 1
    entry = (0.62 * max(len(t) for t in labels) + 3.0) * font_px
    columns = int(max(1, min(5, len(labels), width_px // max(entry, 1.0))))
    return columns, -(-len(labels) // columns)


def _draw_views(fig, lay: _Layout, scene: _Scene, style, views: list[str]) -> None:
    """The shaded views side by side, each under its name (with ticks for a direction field)."""
    row_w = lay.scale * lay.ext_x.sum() + lay.gap * (len(views) - 1)
    x = 0.5 * (lay.width - row_w)
    top = lay.title_h + lay.view_title_h
    for name, box, ex in zip(views, lay.boxes, lay.ext_x, strict=True):
        image, raster = _shade_view(scene, style, name, lay.scale, box)
        h_img, w_img = image.shape[:2]
        ax = lay.axes(fig, x, top + 0.5 * (lay.views_h - h_img), w_img, h_img)
        ax.set_gid(f"view:{name}")
        ax.imshow(image, extent=(0, w_img, h_img, 0), interpolation="nearest")
        ax.set_xlim(0, w_img)
        ax.set_ylim(h_img, 0)
        ax.set_axis_off()
        fig.text((x + 0.5 * w_img) / lay.width, 1 - (top - 0.3 * lay.line) / lay.height,
                 f"{name} view", ha="center", va="bottom", fontsize=lay.small + 1)  # fmt: skip
        if style.kind == "directions":
            segs, tick_values = _ticks(scene, style, raster, (h_img, w_img))
            from matplotlib.collections import LineCollection

            colours = style.value_rgb(tick_values)
            ax.add_collection(LineCollection(segs, colors="0.1", linewidths=2.4))
            ax.add_collection(LineCollection(segs, colors=colours, linewidths=1.3))
        x += lay.scale * ex + lay.gap


def _legend_handles(style) -> list:
    """Patches of the style's legend (the grey statuses)."""
    from matplotlib.patches import Patch

    return [Patch(facecolor=c, edgecolor="0.4", label=t) for c, t in style.legend]


def _draw_category_legend(fig, lay: _Layout, style) -> None:
    """One patch per category with its vertex count, then the grey statuses, below the views."""
    from matplotlib.patches import Patch

    top = lay.title_h + lay.view_title_h + lay.views_h + 0.3 * lay.line
    handles = [
        Patch(facecolor=c, edgecolor="0.4", label=f"{n} ({count})")
        for _code, n, c, count in style.categories
    ] + _legend_handles(style)
    lax = lay.axes(fig, lay.margin, top, lay.width - 2 * lay.margin, lay.legend_h - 0.6 * lay.line)
    lax.set_gid("legend")
    lax.set_axis_off()
    lax.legend(handles=handles, loc="center", ncol=lay.legend_columns, frameon=False,
               fontsize=lay.small, title=style.label, title_fontsize=lay.small)  # fmt: skip


def _draw_colour_bar(fig, lay: _Layout, style, cmap_mpl) -> None:
    """The colour bar with its limits and how many values lie beyond them; the grey legend."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    width, small, line, margin = lay.width, lay.small, lay.line, lay.margin
    top = lay.title_h + lay.view_title_h + lay.views_h + 0.3 * line
    handles = _legend_handles(style)
    bar_w = 0.58 * width if handles else width - 2 * margin
    cax = lay.axes(fig, margin, top + 0.3 * line, bar_w, 0.9 * line)
    cax.set_gid("colourbar")
    norm = Normalize(style.lo, style.hi)
    usable = style.usable_values()
    usable = usable[np.isfinite(usable)]
    bar = fig.colorbar(ScalarMappable(norm=norm, cmap=cmap_mpl), cax=cax,
                       orientation="horizontal",
                       extend="neither" if style.bounded else "both")  # fmt: skip
    n_low = int(np.count_nonzero(usable < style.lo))
    n_high = int(np.count_nonzero(usable > style.hi))
    bar_label = FIELD_BAR.get(style.name, style.label)
    bar.set_label(f"{bar_label}   ({style.limit_text}; {n_low} below, {n_high} above)",
                  fontsize=small, labelpad=2)  # fmt: skip
    cax.tick_params(labelsize=small - 1)
    if handles:
        left = margin + bar_w + 0.02 * width
        lax = lay.axes(
            fig, left, top, width - bar_w - 0.02 * width - margin, lay.legend_h - 0.6 * line
        )
        lax.set_gid("legend")
        lax.set_axis_off()
        lax.legend(handles=handles, loc="center left", frameon=False, fontsize=small)


FIELD_BAR = {"dir1": "k1 (tick colour)", "dir2": "k2 (tick colour)"}


def _histogram(hax, style, cmap_mpl, small: float) -> None:
    n_excl = int(np.count_nonzero(style.status == _style.EXCLUDED))
    n_und = int(np.count_nonzero(style.status == _style.UNDEFINED))
    left_out = []
    if n_excl:
        ex = style.values[(style.status == _style.EXCLUDED) & np.isfinite(style.values)]
        rng = f", range {ex.min():.3g} … {ex.max():.3g}" if ex.size else ""
        left_out.append(f"{n_excl} boundary/flagged left out{rng}")
    if n_und:
        left_out.append(f"{n_und} undefined left out")
    tail = ("; " + "; ".join(left_out)) if left_out else ""
    if style.kind == "categorical":
        names = [c[1] for c in style.categories]
        counts = [c[3] for c in style.categories]
        xs = np.arange(len(names))
        hax.bar(xs, counts, color=[c[2] for c in style.categories], edgecolor="0.4")
        hax.set_xticks(xs, names, fontsize=small - 1, rotation=15 if len(names) > 4 else 0)
        hax.set_title(f"vertices per category{tail}", fontsize=small)
    else:
        fin = style.usable_values()
        fin = fin[np.isfinite(fin)]
        if fin.size:
            lo, hi = style.lo, style.hi
            span = 0.0 if style.bounded else hi - lo
            edges = np.linspace(lo - 0.25 * span, hi + 0.25 * span, 81)
            counts, _ = np.histogram(np.clip(fin, edges[0], edges[-1]), bins=edges)
            mids = 0.5 * (edges[:-1] + edges[1:])
            hax.bar(mids, counts, width=np.diff(edges), color=style.value_rgb(mids),
                    edgecolor="none")  # fmt: skip
            for xv in (lo, hi):
                hax.axvline(xv, color="0.3", lw=0.8, ls="--")
            if style.signed:
                hax.axvline(0.0, color="0.1", lw=0.8)
            q = np.percentile(fin, [0, 50, 100])
            beyond = "" if style.bounded else " (end bins hold all beyond)"
            hax.set_title(
                f"{fin.size} usable values: min {q[0]:.3g}, median {q[1]:.3g}, max {q[2]:.3g}"
                f"{beyond}{tail}",
                fontsize=small,
            )
        else:
            hax.text(0.5, 0.5, f"no usable values{tail}", ha="center", va="center",
                     transform=hax.transAxes)  # fmt: skip
    hax.set_ylabel("vertices", fontsize=small)
    hax.tick_params(labelsize=small - 1)
