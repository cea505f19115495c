"""Pictures of a per-vertex field on a mesh, drawn with matplotlib (the optional ``plot`` extra).

matplotlib is imported only inside :func:`render_field`, so ``import meshcurv`` never needs it.
The mesh is projected orthographically for each view and its faces are drawn back to front as
flat polygons (painter's algorithm) with matplotlib's 2-D ``PolyCollection`` and the Agg
renderer, which is much faster than ``mplot3d`` and needs no display. Each face is coloured by
the mean of its three vertex values and lightly shaded by a head light so the shape reads.

Colour limits come from robust percentiles (stated on the colour bar): for a signed field the
limits are ``±`` the ``100 - clip`` percentile of ``|value|``, with a diverging map centred on 0;
otherwise the ``clip`` and ``100 - clip`` percentiles with a sequential map. Values outside are
drawn in the end colours. Above ``max_faces`` faces, a uniform random sample of faces (fixed
seed) is drawn and the picture says so.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ._validate import check_mesh
from .io import MissingDependencyError, atomic_path

__all__ = ["FIELD_LABELS", "SIGNED_FIELDS", "VIEWS", "render_field"]

#: View name -> (azimuth, elevation) in degrees of the direction from the mesh to the viewer.
VIEWS: dict[str, tuple[float, float]] = {
    "iso": (-60.0, 30.0),
    "front": (-90.0, 0.0),
    "side": (0.0, 0.0),
    "top": (-90.0, 90.0),
    "back": (90.0, 0.0),
    "bottom": (-90.0, -90.0),
}

#: Fields drawn with a diverging colour map centred on zero.
SIGNED_FIELDS = frozenset({"gaussian", "mean", "k1", "k2", "shape_index", "angle_defect"})

FIELD_LABELS: dict[str, str] = {
    "gaussian": "Gaussian curvature K",
    "mean": "mean curvature H",
    "k1": "max. principal curvature k1",
    "k2": "min. principal curvature k2",
    "shape_index": "shape index",
    "curvedness": "curvedness",
    "mixed_area": "mixed area",
    "angle_sum": "angle sum",
    "angle_defect": "angle defect",
    "shape_class": "shape class",
    "flags": "flags",
}


def _import_matplotlib():
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise MissingDependencyError(
            "rendering needs the optional package matplotlib: pip install 'meshcurv[plot]'"
        ) from None
    from matplotlib import colormaps
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.collections import PolyCollection
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure

    return Figure, FigureCanvasAgg, PolyCollection, Normalize, colormaps


def _camera(azim: float, elev: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the unit vectors (right, up, towards the viewer) of an orthographic camera."""
    a, e = np.radians(azim), np.radians(elev)
    d = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    world_up = np.array([0.0, 0.0, 1.0]) if abs(d[2]) < 0.99 else np.array([0.0, 1.0, 0.0])
    right = np.cross(world_up, d)
    right /= np.linalg.norm(right)
    up = np.cross(d, right)
    return right, up, d


def _limits(values: np.ndarray, signed: bool, clip: float) -> tuple[float, float, str]:
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return -1.0, 1.0, "no finite values"
    if signed:
        a = float(np.percentile(np.abs(finite), 100.0 - clip))
        if not a > 0:
            a = float(np.max(np.abs(finite))) or 1.0
        return -a, a, f"limits ±{a:.3g} = {100 - clip:g}th percentile of |value|"
    lo, hi = (float(x) for x in np.percentile(finite, [clip, 100.0 - clip]))
    if not hi > lo:
        lo, hi = lo - 0.5, hi + 0.5
    return lo, hi, f"limits {lo:.3g} … {hi:.3g} = {clip:g}th … {100 - clip:g}th percentiles"


def render_field(
    vertices: Any,
    faces: Any,
    values: Any,
    path: str | os.PathLike,
    *,
    field: str = "",
    title: str | None = None,
    views: Sequence[str] = ("iso", "front", "top"),
    max_faces: int = 200_000,
    clip: float = 2.0,
    signed: bool | None = None,
    size: tuple[int, int] = (1500, 1000),
    dpi: int = 100,
    seed: int = 0,
) -> Path:
    """Draw the mesh coloured by a per-vertex field, with a histogram, and save it as PNG.

    Parameters
    ----------
    vertices : (n, 3) array_like
    faces : (m, 3) array_like of int
    values : (n,) array_like
        The per-vertex field; NaN vertices are drawn grey and left out of the histogram.
    path : str or path-like
        Output picture (any format matplotlib writes, by suffix; PNG recommended). Atomic.
    field : str
        Name of the field (``"mean"``, ``"gaussian"``, ...), for the labels and the default of
        ``signed``.
    title : str, optional
        Heading of the picture.
    views : sequence of str
        One to four names from :data:`VIEWS`.
    max_faces : int
        Above this many faces a uniform random sample of this size is drawn (noted on the picture).
    clip : float
        Percent of values cut at each end for the colour limits (0 <= clip < 50).
    signed : bool, optional
        Diverging colour map centred on 0. Default: True for the fields in
        :data:`SIGNED_FIELDS` and for any field with values of both signs.
    size : (int, int)
        Width and height of the picture in pixels.
    dpi : int
        Resolution used to lay out text; the pixel size is ``size`` whatever ``dpi`` is.
    seed : int
        Seed of the face sample.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ValueError
        for a wrong shape of ``values``, an unknown view, or bad ``clip``/``size``/``max_faces``.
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
    views = list(views)
    unknown = [v for v in views if v not in VIEWS]
    if unknown or not 1 <= len(views) <= 4:
        raise ValueError(
            f"views must be 1 to 4 names from {', '.join(VIEWS)}; got {', '.join(views) or 'none'}"
        )
    if not 0 <= clip < 50:
        raise ValueError(f"clip must be a percentage in [0, 50); got {clip}")
    if int(max_faces) < 1:
        raise ValueError(f"max_faces must be at least 1; got {max_faces}")
    width, height = (int(s) for s in size)
    if width < 200 or height < 200:
        raise ValueError(f"size must be at least 200 x 200 pixels; got {width} x {height}")
    Figure, FigureCanvasAgg, PolyCollection, Normalize, colormaps = _import_matplotlib()

    finite = np.isfinite(values)
    if signed is None:
        fin = values[finite]
        signed = field in SIGNED_FIELDS or bool(fin.size and fin.min() < 0 < fin.max())
    lo, hi, limit_text = _limits(values, signed, clip)
    cmap = colormaps["RdBu_r" if signed else "viridis"].with_extremes(bad="0.6")
    norm = Normalize(lo, hi)

    m = F.shape[0]
    sampled = m > max_faces
    if sampled:
        keep = np.sort(np.random.default_rng(seed).choice(m, int(max_faces), replace=False))
        F = F[keep]
    corner_values = values[F]
    with np.errstate(invalid="ignore"):
        face_values = np.where(np.isfinite(corner_values), corner_values, 0.0).sum(axis=1)
        face_values /= np.isfinite(corner_values).sum(axis=1)  # NaN when no corner is finite
    base_rgba = cmap(norm(np.ma.masked_invalid(face_values)))
    tri = V[F]  # (m, 3, 3)
    fn = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    with np.errstate(invalid="ignore", divide="ignore"):
        fn /= np.linalg.norm(fn, axis=1, keepdims=True)
    fn = np.nan_to_num(fn)
    centre = 0.5 * (V.min(axis=0) + V.max(axis=0))

    fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
    small = int(np.clip(width / 150, 7, 10))  # text size (points) that fits the picture width
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(
        3, len(views), height_ratios=[4.0, 0.1, 1.3], hspace=0.6, wspace=0.05,
        left=0.06, right=0.97, top=0.93, bottom=0.07,
    )  # fmt: skip
    # thicker same-colour outlines close most of the gaps that a face sample leaves
    linewidth = 0.2 if not sampled else 0.2 + 1.6 * (1.0 - max_faces / m)
    label = FIELD_LABELS.get(field, field or "value")
    for j, name in enumerate(views):
        ax = fig.add_subplot(grid[0, j])
        right, up, toward = _camera(*VIEWS[name])
        rel = tri - centre
        xy = np.stack([rel @ right, rel @ up], axis=-1)  # (m, 3, 2)
        order = np.argsort((rel @ toward).mean(axis=1), kind="stable")  # far to near
        light = toward + 0.4 * up - 0.3 * right
        light /= np.linalg.norm(light)
        shade = 0.55 + 0.45 * np.abs(fn @ light)
        rgba = base_rgba.copy()
        rgba[:, :3] *= shade[:, None]
        coll = PolyCollection(
            xy[order], facecolors=rgba[order], edgecolors=rgba[order], linewidths=linewidth
        )
        ax.add_collection(coll)
        pts = xy.reshape(-1, 2)
        ax.set_xlim(pts[:, 0].min(), pts[:, 0].max())
        ax.set_ylim(pts[:, 1].min(), pts[:, 1].max())
        ax.set_aspect("equal")
        ax.margins(0.03)
        ax.set_axis_off()
        ax.set_title(f"{name} view", fontsize=small + 1)

    from matplotlib.cm import ScalarMappable

    cax = fig.add_subplot(grid[1, :])
    bar = fig.colorbar(
        ScalarMappable(norm=norm, cmap=cmap), cax=cax, orientation="horizontal", extend="both"
    )
    n_low = int(np.count_nonzero(values[finite] < lo))
    n_high = int(np.count_nonzero(values[finite] > hi))
    bar.set_label(
        f"{label}   ({limit_text}; {n_low} below, {n_high} above)", fontsize=small, labelpad=2
    )

    hax = fig.add_subplot(grid[2, :])
    fin = values[finite]
    if fin.size:
        span = hi - lo
        edges = np.linspace(lo - 0.25 * span, hi + 0.25 * span, 81)
        counts, _ = np.histogram(np.clip(fin, edges[0], edges[-1]), bins=edges)
        mids = 0.5 * (edges[:-1] + edges[1:])
        hax.bar(mids, counts, width=np.diff(edges), color=cmap(norm(mids)), edgecolor="none")
        for x in (lo, hi):
            hax.axvline(x, color="0.3", lw=0.8, ls="--")
        if signed:
            hax.axvline(0.0, color="0.1", lw=0.8)
        q = np.percentile(fin, [0, 50, 100])
        hax.set_title(
            f"{fin.size} finite values: min {q[0]:.3g}, median {q[1]:.3g}, max {q[2]:.3g} "
            "(end bins hold all beyond)",
            fontsize=small,
        )
    else:
        hax.text(0.5, 0.5, "no finite values", ha="center", va="center", transform=hax.transAxes)
    hax.set_ylabel("vertices", fontsize=small)
    hax.tick_params(labelsize=small - 1)
    cax.tick_params(labelsize=small - 1)

    heading = title or f"{label} on {V.shape[0]} vertices, {m} faces"
    fig.suptitle(heading, fontsize=small + 3)
    n_nan = int(np.count_nonzero(~finite))
    notes = []
    if sampled:
        notes.append(
            f"drawn: a uniform random sample of {len(F):,} of {m:,} faces (max_faces); "
            "gaps are faces not drawn"
        )
    if n_nan:
        notes.append(f"{n_nan} vertices without a value (NaN) drawn grey")
    if notes:
        fig.text(0.01, 0.005, "; ".join(notes), fontsize=small, color="firebrick", va="bottom")

    path = Path(path)
    suffix = path.suffix.lstrip(".").lower() or "png"
    with atomic_path(path) as tmp:
        extra = {"pil_kwargs": {"optimize": True}} if suffix == "png" else {}
        fig.savefig(tmp, format=suffix, dpi=dpi, **extra)
    return path
