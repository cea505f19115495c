"""Colour rules shared by the PNG and the HTML view: which value a vertex shows, and in what colour.

Every vertex of a drawn field has one *status*:

``VALUE``
    coloured by the field's map (continuous fields) or its category colour (categorical fields);
    only these vertices set the colour limits and fill the histogram.
``UNDEFINED``
    the field has no meaning there (:data:`UNDEFINED_RGB`, mid grey): the shape index where the
    curvedness is at or below the flat tolerance of :attr:`meshcurv.Curvatures.shape_class`
    (``flat_tolerance / mean_edge_length``; ``atan2`` returns an arbitrary angle of a zero
    vector there), a principal direction where ``|k1 - k2|`` is at or below it (an umbilic: every
    tangent direction is principal), or a NaN value.
``EXCLUDED``
    the value is not an estimate of the field (:data:`EXCLUDED_RGB`, dark grey): vertices with a
    flag in :data:`EXCLUDED_FLAGS` (boundary vertices, whose ``K`` is the geodesic turning of
    the boundary; non-manifold, coincident or wrongly wound neighbourhoods; NaN values). Left out
    of the limits and the histogram, so one boundary vertex does not decide the colour range.

Continuous fields use a diverging blue-white-red map centred on 0 (signed fields) or viridis,
with limits from robust percentiles of the ``VALUE`` vertices (the shape index: its full range
``[-1, 1]``). Categorical fields (``shape_class``, ``flags``, ``is_boundary``) get one colour
per category and a legend with counts. The two maps are tabulated here (ColorBrewer RdBu and
matplotlib's viridis, sampled) so both outputs colour identically without matplotlib.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..mesh import flags as _flags
from ..stages.shape import SHAPE_CLASS_NAMES

__all__ = [
    "DIRECTION_FIELDS",
    "EXCLUDED",
    "EXCLUDED_FLAGS",
    "FIELD_LABELS",
    "FieldStyle",
    "SIGNED_FIELDS",
    "UNDEFINED",
    "VALUE",
    "curvature_style",
    "drawable_fields",
    "drawable_values",
    "field_style",
]

VALUE, UNDEFINED, EXCLUDED = 0, 1, 2

UNDEFINED_RGB = np.array([0.62, 0.62, 0.62])
EXCLUDED_RGB = np.array([0.22, 0.22, 0.24])

#: Flags after which a vertex's curvature is not an estimate of the surface's curvature: every
#: bit but the informational ones (:data:`meshcurv.mesh.flags.UNUSABLE_FLAGS`, the complement of
#: :func:`meshcurv.mesh.flags.usable`).
EXCLUDED_FLAGS = _flags.UNUSABLE_FLAGS

#: Fields drawn with a diverging colour map centred on zero.
SIGNED_FIELDS = frozenset(
    {"gaussian", "mean", "k1", "k2", "shape_index", "angle_defect", "gaussian_fit", "mean_fit"}
)
#: Curvature fields: vertices with :data:`EXCLUDED_FLAGS` are excluded. Other continuous fields
#: (areas, angle sums) exclude only vertices whose values may be NaN.
_CURVATURE_FIELDS = SIGNED_FIELDS | {"curvedness", "dir1", "dir2"}
#: Fields computed from the principal curvatures: only they are undefined where the principal
#: fit failed (``FIT_FALLBACK``); ``K``, ``H`` and the angle defect are finite there.
PRINCIPAL_FIELDS = frozenset(
    {"k1", "k2", "dir1", "dir2", "shape_index", "curvedness", "gaussian_fit", "mean_fit"}
)
#: Vector fields drawn as direction ticks, and the scalar field that colours the ticks.
DIRECTION_FIELDS = {"dir1": "k1", "dir2": "k2"}
_CATEGORICAL_FIELDS = ("shape_class", "flags", "is_boundary")

FIELD_LABELS: dict[str, str] = {
    "gaussian": "Gaussian curvature K",
    "mean": "mean curvature H",
    "k1": "max. principal curvature k1",
    "k2": "min. principal curvature k2",
    "gaussian_fit": "k1 k2 (fit)",
    "mean_fit": "(k1 + k2) / 2 (fit)",
    "shape_index": "shape index",
    "curvedness": "curvedness",
    "mixed_area": "mixed area",
    "angle_sum": "angle sum",
    "angle_defect": "angle defect",
    "shape_class": "shape class",
    "flags": "flags",
    "is_boundary": "boundary",
    "dir1": "direction of k1 (ticks coloured by k1)",
    "dir2": "direction of k2 (ticks coloured by k2)",
}

# ColorBrewer RdBu (11 classes), reversed: blue (low) -> white -> red (high).
_RDBU_R = [
    "#053061", "#2166ac", "#4393c3", "#92c5de", "#d1e5f0", "#f7f7f7",
    "#fddbc7", "#f4a582", "#d6604d", "#b2182b", "#67001f",
]  # fmt: skip
# matplotlib's viridis at 9 evenly spaced points.
_VIRIDIS = [
    "#440154", "#472d7b", "#3b528b", "#2c728e", "#21918c",
    "#28ae80", "#5ec962", "#addc30", "#fde725",
]  # fmt: skip
_CATEGORY_COLOURS = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
    "#8c564b", "#e377c2", "#bcbd22", "#17becf", "#7f7f7f",
]  # fmt: skip
_SHAPE_CLASS_COLOURS = {
    0: "#e9dfc4",  # planar: sand
    1: "#2ca02c",  # parabolic: green
    2: "#d62728",  # elliptic: red
    3: "#1f77b4",  # hyperbolic: blue
}
_MAX_CATEGORIES = 9  # flag combinations beyond the 9 most frequent are drawn as "other"


def hex_to_rgb(colour: str) -> np.ndarray:
    """``"#rrggbb"`` -> float RGB in ``[0, 1]``."""
    colour = colour.lstrip("#")
    return np.array([int(colour[i : i + 2], 16) / 255.0 for i in (0, 2, 4)])


def rgb_to_hex(rgb: Any) -> str:
    """Float RGB in ``[0, 1]`` -> ``"#rrggbb"``."""
    r, g, b = (int(round(255 * float(np.clip(x, 0.0, 1.0)))) for x in rgb)
    return f"#{r:02x}{g:02x}{b:02x}"


@dataclass(frozen=True)
class ColourMap:
    """A continuous map given by evenly spaced anchor colours, linearly interpolated."""

    name: str
    anchors: tuple[str, ...]

    @property
    def table(self) -> np.ndarray:
        """``(k, 3)`` anchor colours."""
        return np.array([hex_to_rgb(c) for c in self.anchors])

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """Colours ``(..., 3)`` for positions ``t`` in ``[0, 1]`` (clipped; NaN -> 0.5)."""
        t = np.nan_to_num(np.asarray(t, dtype=np.float64), nan=0.5)
        table = self.table
        stops = np.linspace(0.0, 1.0, len(table))
        return np.stack([np.interp(t, stops, table[:, c]) for c in range(3)], axis=-1)


DIVERGING = ColourMap("RdBu_r", tuple(_RDBU_R))
SEQUENTIAL = ColourMap("viridis", tuple(_VIRIDIS))


@dataclass
class FieldStyle:
    """How one per-vertex field is drawn: its kind, statuses, limits, categories and notes.

    Attributes
    ----------
    name, label : str
        Field name (``"mean"``) and axis label (``"mean curvature H"``).
    kind : str
        ``"continuous"``, ``"categorical"`` or ``"directions"`` (ticks along a unit tangent
        field, coloured by ``values``).
    values : (n,) float64
        The colouring values (category codes for categorical fields; ``k1`` for ``dir1``).
    status : (n,) int8
        :data:`VALUE`, :data:`UNDEFINED` or :data:`EXCLUDED` per vertex.
    cmap : ColourMap or None
        Continuous map (None for categorical fields).
    lo, hi : float
        Colour limits (continuous) or NaN.
    limit_text : str
        How the limits were chosen, for the colour bar.
    categories : list of (code, name, hex colour, count)
        Categorical fields only.
    legend : list of (hex colour, text)
        Status entries (undefined, excluded) with counts, only those that occur.
    notes : list of str
        One sentence per rule that changed the picture.
    directions : (n, 3) float64 or None
        The tangent field of a ``"directions"`` style.
    """

    name: str
    label: str
    kind: str
    values: np.ndarray
    status: np.ndarray
    cmap: ColourMap | None = None
    lo: float = float("nan")
    hi: float = float("nan")
    limit_text: str = ""
    categories: list = field(default_factory=list)
    legend: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    directions: np.ndarray | None = None
    bounded: bool = False  # the limits are the field's whole range (no values beyond)

    @property
    def signed(self) -> bool:
        """Whether the map is the diverging one."""
        return self.cmap is DIVERGING

    def value_rgb(self, values: np.ndarray) -> np.ndarray:
        """Colours of arbitrary values under this style's map or categories (no status)."""
        values = np.asarray(values, dtype=np.float64)
        if self.kind == "categorical":
            out = np.tile(UNDEFINED_RGB, values.shape + (1,))
            for code, _name, colour, _count in self.categories:
                out[values == code] = hex_to_rgb(colour)
            return out
        span = self.hi - self.lo
        return self.cmap((values - self.lo) / span)

    def vertex_rgb(self) -> np.ndarray:
        """``(n, 3)`` colour of each vertex: its value's colour, or the status colour."""
        if self.kind == "directions":
            out = np.tile(np.array([0.93, 0.93, 0.91]), (self.values.shape[0], 1))
        else:
            out = self.value_rgb(self.values)
        out[self.status == UNDEFINED] = UNDEFINED_RGB
        out[self.status == EXCLUDED] = EXCLUDED_RGB
        return out

    def usable_values(self) -> np.ndarray:
        """Values of the :data:`VALUE` vertices (what sets limits and fills the histogram)."""
        return self.values[self.status == VALUE]


def ordinal(x: float) -> str:
    """``1st``, ``2nd``, ``3rd``, ``4th``, ``11th``, ``22nd``, ``2.5th`` (English ordinals).

    >>> [ordinal(x) for x in (1, 2, 3, 4, 11, 12, 13, 21, 22, 98, 2.5)]
    ['1st', '2nd', '3rd', '4th', '11th', '12th', '13th', '21st', '22nd', '98th', '2.5th']
    """
    text = f"{x:g}"
    if float(x) != int(x) or 10 <= int(x) % 100 <= 20:
        return text + "th"
    return text + {1: "st", 2: "nd", 3: "rd"}.get(int(x) % 10, "th")


def _robust_limits(values: np.ndarray, signed: bool, clip: float) -> tuple[float, float, str]:
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return -1.0, 1.0, "no usable values"
    if signed:
        a = float(np.percentile(np.abs(finite), 100.0 - clip))
        if not a > 0:
            a = float(np.max(np.abs(finite))) or 1.0
        return -a, a, f"limits ±{a:.3g} = {ordinal(100 - clip)} percentile of |value|"
    lo, hi = (float(x) for x in np.percentile(finite, [clip, 100.0 - clip]))
    if not hi > lo:
        lo, hi = lo - 0.5, hi + 0.5
    return (
        lo,
        hi,
        f"limits {lo:.3g} … {hi:.3g} = {ordinal(clip)} … {ordinal(100 - clip)} percentiles",
    )


def _flag_words(bits: int) -> str:
    return "|".join(n for b, n in _flags.FLAG_NAMES.items() if bits & b) or "OK"


def field_style(
    name: str,
    values: Any,
    *,
    clip: float = 2.0,
    signed: bool | None = None,
    undefined: Any = None,
    undefined_reason: str = "undefined",
    excluded: Any = None,
    excluded_reason: str = "excluded",
    categories: dict[int, str] | None = None,
    directions: Any = None,
    limits: tuple[float, float] | None = None,
) -> FieldStyle:
    """Build the :class:`FieldStyle` of a field given as arrays.

    Parameters
    ----------
    name : str
        Field name, for labels and the default of ``signed``.
    values : (n,) array_like
        The field (category codes when ``categories`` is given; the tick colouring values when
        ``directions`` is given).
    clip : float
        Percent of the usable values cut at each end for the colour limits.
    signed : bool, optional
        Diverging map centred on 0. Default: the fields of :data:`SIGNED_FIELDS` and any field
        whose usable values have both signs.
    undefined, excluded : (n,) bool array_like, optional
        Vertices where the field is undefined / not an estimate (see the module text).
    undefined_reason, excluded_reason : str
        Legend text of the two statuses.
    categories : dict of int to str, optional
        Draw as a categorical field with these names per code.
    directions : (n, 3) array_like, optional
        Tangent vectors to draw as ticks.
    limits : (float, float), optional
        Fixed colour limits instead of percentiles.

    Returns
    -------
    FieldStyle
    """
    values = np.asarray(values, dtype=np.float64)
    n = values.shape[0]
    status = np.zeros(n, dtype=np.int8)
    nan = ~np.isfinite(values)
    undefined = np.zeros(n, bool) if undefined is None else np.asarray(undefined, bool)
    excluded = np.zeros(n, bool) if excluded is None else np.asarray(excluded, bool)
    status[undefined | (nan & (categories is None))] = UNDEFINED
    status[excluded] = EXCLUDED
    label = FIELD_LABELS.get(name, name or "value")
    legend, notes = [], []
    n_und = int(np.count_nonzero(status == UNDEFINED))
    n_exc = int(np.count_nonzero(status == EXCLUDED))
    if n_und:
        legend.append((rgb_to_hex(UNDEFINED_RGB), f"{undefined_reason} ({n_und})"))
    if n_exc:
        legend.append((rgb_to_hex(EXCLUDED_RGB), f"{excluded_reason} ({n_exc})"))
        notes.append(
            f"{n_exc} vertices ({excluded_reason}) are drawn dark grey and left out of the "
            "colour limits and the histogram"
        )
    if categories is not None:
        codes = values.copy()
        present, counts = np.unique(codes[np.isfinite(codes)], return_counts=True)
        order = np.argsort(-counts, kind="stable")
        cats = []
        known = dict(categories)
        palette = iter(_CATEGORY_COLOURS)
        for rank, idx in enumerate(order):
            code = int(present[idx])
            if rank >= _MAX_CATEGORIES and len(order) > _MAX_CATEGORIES + 1:
                break
            colour = known_colour(name, code, palette)
            cats.append((code, known.get(code, str(code)), colour, int(counts[idx])))
        shown = {c[0] for c in cats}
        rest = np.isfinite(codes) & ~np.isin(codes, list(shown))
        if rest.any():
            codes[rest] = -(2**40)  # one "other" category
            cats.append((-(2**40), "other", "#7f7f7f", int(np.count_nonzero(rest))))
        cats.sort(key=lambda c: c[0] if c[0] != -(2**40) else 2**41)
        style = FieldStyle(name, label, "categorical", codes, status, categories=cats)
        style.legend, style.notes = legend, notes
        return style
    usable = values[status == VALUE]
    if signed is None:
        fin = usable[np.isfinite(usable)]
        signed = name in SIGNED_FIELDS or bool(fin.size and fin.min() < 0 < fin.max())
    if limits is not None:
        lo, hi = (float(x) for x in limits)
        limit_text = f"limits {lo:g} … {hi:g} (the full range)"
    else:
        lo, hi, limit_text = _robust_limits(usable, signed, clip)
    kind = "directions" if directions is not None else "continuous"
    dirs = None if directions is None else np.asarray(directions, dtype=np.float64)
    style = FieldStyle(
        name, label, kind, values, status, DIVERGING if signed else SEQUENTIAL, lo, hi,
        limit_text, legend=legend, notes=notes, directions=dirs, bounded=limits is not None,
    )  # fmt: skip
    return style


def known_colour(name: str, code: int, palette) -> str:
    """Fixed colours for shape classes and boundary; the palette in order otherwise."""
    if name == "shape_class" and code in _SHAPE_CLASS_COLOURS:
        return _SHAPE_CLASS_COLOURS[code]
    if name == "is_boundary":
        return "#d9d9d9" if code == 0 else "#ff7f0e"
    if name == "flags" and code == 0:
        return "#d9d9d9"
    return next(palette, "#7f7f7f")


def drawable_fields(curvatures: Any) -> list[str]:
    """Names of the fields of a result that can be drawn (scalars, categories, directions)."""
    from ..io import curvature_fields

    out = []
    for name, arr in curvature_fields(curvatures).items():
        if np.asarray(arr).ndim == 1 or name in DIRECTION_FIELDS:
            out.append(name)
    return out


def drawable_values(curvatures: Any, name: str, *, option: str | None = None) -> np.ndarray:
    """The values of the field ``name``, which must be drawable (:func:`drawable_fields`).

    Raises
    ------
    ValueError
        for an unknown name or a vector field that cannot be drawn (the message lists the
        fields that can, and names ``option``, the command-line option that chose the field,
        if given).
    """
    from ..io import curvature_fields

    fields = curvature_fields(curvatures)
    drawable = drawable_fields(curvatures)
    choices = " ".join(drawable)
    if name not in fields:
        raise ValueError(f"unknown {option or 'field'} {name!r}; choose from: {choices}")
    if name in drawable:
        return fields[name]
    if option:
        raise ValueError(
            f"{option} {name} is a vector field; pick a scalar field or dir1/dir2 (ticks): "
            + choices
        )
    raise ValueError(
        f"{name} is a vector field, which cannot be drawn as colours; pick a scalar field "
        f"or dir1/dir2 (ticks): {choices}"
    )


def curvature_style(curvatures: Any, name: str, *, clip: float = 2.0) -> FieldStyle:
    """The :class:`FieldStyle` of one field of a :class:`meshcurv.Curvatures` result.

    Applies the rules of the module text: undefined shape index and directions (with the
    tolerance of ``shape_class``), excluded boundary and flagged vertices, categorical maps for
    ``shape_class``, ``flags`` and ``is_boundary``, and ticks for ``dir1``/``dir2``.

    Raises
    ------
    ValueError
        for an unknown name or a vector field that cannot be drawn (the message lists the
        fields that can).
    """
    field = drawable_values(curvatures, name)
    flags = np.asarray(curvatures.flags)
    tol = float(curvatures.flat_tolerance) / float(curvatures.mean_edge_length)
    tol_note = (
        f"undefined where {{}} ≤ {tol:.3g}: the flat tolerance of shape_class "
        f"({curvatures.flat_tolerance:g} / mean edge length)"
    )
    if name in _CATEGORICAL_FIELDS:
        if name == "shape_class":
            cats = dict(SHAPE_CLASS_NAMES)
        elif name == "is_boundary":
            cats = {0: "interior", 1: "boundary"}
        else:
            cats = {int(v): _flag_words(int(v)) for v in np.unique(flags)}
        return field_style(name, np.asarray(field).astype(np.float64), categories=cats)
    excl_bits = EXCLUDED_FLAGS if name in _CURVATURE_FIELDS else _flags.NAN_FLAGS
    if name not in PRINCIPAL_FIELDS:  # a failed principal fit leaves K and H as they are
        excl_bits &= ~_flags.FIT_FALLBACK
    excluded = (flags & excl_bits) != 0
    present = int(np.bitwise_or.reduce(flags[excluded])) if excluded.any() else 0
    exc_reason = "boundary/flagged: " + _flag_words(present & excl_bits) if present else ""
    exc_reason = exc_reason.replace("|", ", ")
    undefined = None
    und_reason = "no value (NaN)"
    extra_note = ""
    kwargs: dict[str, Any] = {}
    if name == "shape_index":
        undefined = np.asarray(curvatures.curvedness) <= tol
        und_reason = f"undefined: curvedness ≤ {tol:.3g}"
        extra_note = tol_note.format("the curvedness")
        kwargs["limits"] = (-1.0, 1.0)
    if name in DIRECTION_FIELDS:
        k1, k2 = np.asarray(curvatures.k1), np.asarray(curvatures.k2)
        undefined = np.abs(k1 - k2) <= tol
        und_reason = f"undefined: |k1 - k2| ≤ {tol:.3g} (umbilic)"
        extra_note = tol_note.format("|k1 - k2|")
        kwargs["directions"] = field
        values = np.asarray(getattr(curvatures, DIRECTION_FIELDS[name]), dtype=np.float64)
        kwargs["signed"] = True
    else:
        values = field
    style = field_style(
        name, values, clip=clip, undefined=undefined, undefined_reason=und_reason,
        excluded=excluded, excluded_reason=exc_reason, **kwargs,
    )  # fmt: skip
    if extra_note and np.any(style.status == UNDEFINED):
        style.notes.append(extra_note + "; drawn grey, left out of the limits and the histogram")
    return style
