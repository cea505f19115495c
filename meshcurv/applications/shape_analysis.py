r"""Shape analysis: area-weighted distributions of shape index and curvedness, and a descriptor.

At every usable vertex (:func:`meshcurv.mesh.flags.usable`) the principal curvatures give
Koenderink's shape index ``S`` and curvedness ``C`` (:mod:`meshcurv.stages.shape`). The
*distribution* of a mesh (:func:`shape_distribution`) is the set of pairs ``(S, C L)`` weighted
by the vertices' mixed areas (Meyer et al. 2003), where

.. math:: L = \sqrt{A / (4\pi)}

is the radius of the sphere with the surface's area ``A`` (the sum of the usable vertices'
mixed areas). ``C L`` has no unit: it is 1 everywhere on a sphere of any size, and it does not
change when the mesh is scaled, rotated or translated. :func:`shape_distributions_by_component`
gives one distribution per connected component, each with its own ``A`` and ``L``.

The *descriptor* (:func:`shape_descriptor`) is a 2D histogram of the distribution over ``S``
(``[-1, 1]``) and ``ln(C L)`` (:data:`LOG_CURVEDNESS_RANGE`), area-weighted and normalised to
sum 1. Values of ``ln(C L)`` outside the range go to the first or last row; a *flat* vertex
(``C L`` below the range, where the shape index means nothing: ``S`` of ``k1 = k2 = 0`` is 0 by
convention, and on a nearly flat patch it is set by rounding or noise) is spread evenly over the
shape-index bins of the first row. The histogram is then smoothed with a Gaussian of
``smoothing`` bins (mirrored at the edges, so no weight is lost), which makes it change
continuously when a vertex moves across a bin edge: remeshing and noise move the samples a
little, and the smoothed histogram moves a little.

:func:`descriptor_distance` is half the L1 distance between two descriptors (the total
variation of the two distributions): 0 for the same histogram, 1 for histograms without common
support. It is invariant under rigid motion and uniform scaling of either mesh (the descriptor
is), and changes little under remeshing at other resolutions.

References
----------
J. J. Koenderink, A. J. van Doorn, "Surface shape and curvature scales", Image and Vision
Computing 10(8), 1992. -- M. Meyer, M. Desbrun, P. Schröder, A. H. Barr, "Discrete
Differential-Geometry Operators for Triangulated 2-Manifolds", 2003.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np
import scipy.ndimage
import scipy.sparse
import scipy.sparse.csgraph

from ..api import compute_curvatures
from ..mesh.flags import usable as _usable
from ..results import Curvatures
from ..stages import shape as _shape

__all__ = [
    "DEFAULT_BINS",
    "DEFAULT_SMOOTHING",
    "LOG_CURVEDNESS_RANGE",
    "ShapeDescriptor",
    "ShapeDistribution",
    "descriptor_distance",
    "shape_descriptor",
    "shape_distribution",
    "shape_distributions_by_component",
    "shape_summary",
]

#: Bins of the descriptor: (shape index, log normalised curvedness).
DEFAULT_BINS = (16, 12)

#: Standard deviation of the Gaussian that smooths the descriptor, in bins.
DEFAULT_SMOOTHING = 1.0

#: Range of ``ln(C L)`` of the descriptor's rows: ``C L`` from 0.05 to 20.
LOG_CURVEDNESS_RANGE = (-3.0, 3.0)

#: Percentiles of :func:`shape_summary`.
SUMMARY_PERCENTILES = (5, 50, 95)


@dataclass(frozen=True, eq=False)
class ShapeDistribution:
    """Area-weighted shape index and normalised curvedness of the usable vertices of a surface.

    Attributes
    ----------
    vertices : (m,) int64
        Indices of the usable vertices (in the mesh's numbering).
    shape_index : (m,) float64
        Koenderink's shape index ``S`` in ``[-1, 1]``.
    curvedness : (m,) float64
        Normalised curvedness ``C L`` (no unit).
    weights : (m,) float64
        Mixed areas divided by their sum (they sum to 1).
    area : float
        ``A``, the sum of the usable vertices' mixed areas.
    length : float
        ``L = sqrt(A / (4 pi))``, the length ``C`` is multiplied with.
    """

    vertices: np.ndarray
    shape_index: np.ndarray
    curvedness: np.ndarray
    weights: np.ndarray
    area: float
    length: float

    @property
    def n_vertices(self) -> int:
        """Number of usable vertices in the distribution."""
        return int(self.vertices.shape[0])

    def mean(self) -> tuple[float, float]:
        """Area-weighted means ``(mean S, mean C L)``.

        Summed elementwise, not with ``np.dot``: a BLAS call leaves OpenBLAS's threads spinning
        for a while, and they take the cores from the next Numba kernel (measured: the batch
        path's per-file time from 82-94 to 58-62 ms on 2 cores without them).
        """
        return (
            float(np.sum(self.weights * self.shape_index)),
            float(np.sum(self.weights * self.curvedness)),
        )

    def percentiles(self, q) -> tuple[np.ndarray, np.ndarray]:
        """Area-weighted percentiles ``q`` (0-100) of ``S`` and of ``C L``.

        The ``p``-th percentile is the smallest value at which the cumulative weight reaches
        ``p / 100``.
        """
        q = np.asarray(q, dtype=np.float64)
        return (
            _weighted_percentiles(self.shape_index, self.weights, q),
            _weighted_percentiles(self.curvedness, self.weights, q),
        )


def _weighted_percentiles(values, weights, q):
    order = np.argsort(values, kind="stable")
    cum = np.cumsum(weights[order])
    cum /= cum[-1]
    idx = np.searchsorted(cum, np.clip(q / 100.0, 0.0, 1.0) - 1e-12, side="left")
    return values[order][np.minimum(idx, values.shape[0] - 1)]


def _curvatures(vertices, faces, curvatures, options) -> tuple[np.ndarray, Curvatures]:
    if curvatures is not None:
        if not isinstance(curvatures, Curvatures):
            raise TypeError(
                "curvatures must be the Curvatures of compute_curvatures(vertices, faces); got "
                f"{type(curvatures).__name__}"
            )
        if options:
            raise ValueError("give either curvatures= or compute_curvatures options, not both")
        c = curvatures
    else:
        c = compute_curvatures(vertices, faces, **options)
    if c.k1 is None or c.k2 is None:
        raise ValueError(
            "the shape index needs principal curvatures; compute them with principal=True"
        )
    return np.asarray(c.flags), c


def _distribution(c: Curvatures, selected: np.ndarray) -> ShapeDistribution:
    """The distribution of the ``selected`` usable vertices with finite values, own length."""
    k1, k2, area = c.k1, c.k2, c.mixed_area
    keep = selected & np.isfinite(k1) & np.isfinite(k2) & np.isfinite(area) & (area > 0)
    idx = np.flatnonzero(keep).astype(np.int64)
    if idx.size == 0:
        raise ValueError(
            "the surface has no usable vertex with finite principal curvatures and positive "
            "area (see Curvatures.flags); check the mesh with meshcurv.inspect_mesh"
        )
    w = area[idx]
    total = float(w.sum())
    length = math.sqrt(total / (4.0 * math.pi))
    return ShapeDistribution(
        vertices=idx,
        shape_index=_shape.shape_index(k1[idx], k2[idx]),
        curvedness=_shape.curvedness(k1[idx], k2[idx]) * length,
        weights=w / total,
        area=total,
        length=length,
    )


def shape_distribution(
    vertices, faces=None, *, curvatures: Curvatures | None = None, **options
) -> ShapeDistribution:
    """The area-weighted distribution of shape index and normalised curvedness of a mesh.

    Parameters
    ----------
    vertices : (n, 3) float64
        Vertex positions (or a mesh object, as :func:`meshcurv.compute_curvatures` accepts).
    faces : (m, 3) int
        Triangles.
    curvatures : Curvatures, optional
        The result of :func:`meshcurv.compute_curvatures` for this mesh, used instead of
        computing it (then no other option may be given).
    **options
        Passed to :func:`meshcurv.compute_curvatures` (``estimator``, ``rings``, ...).

    Returns
    -------
    ShapeDistribution
        Over the usable vertices with finite ``k1, k2`` and positive mixed area.

    Raises
    ------
    ValueError
        When no vertex qualifies, or the curvatures have no ``k1, k2``.
    """
    flags, c = _curvatures(vertices, faces, curvatures, options)
    return _distribution(c, _usable(flags))


def _components(faces: np.ndarray, n: int) -> np.ndarray:
    """Connected component of every vertex through the faces' edges (scipy's labelling)."""
    F = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    rows = F[:, [0, 1, 2]].ravel()
    cols = F[:, [1, 2, 0]].ravel()
    graph = scipy.sparse.coo_matrix((np.ones(rows.shape[0]), (rows, cols)), shape=(n, n))
    _, labels = scipy.sparse.csgraph.connected_components(graph, directed=False)
    return labels


def shape_distributions_by_component(
    vertices, faces, *, curvatures: Curvatures | None = None, **options
) -> list[ShapeDistribution]:
    """One :class:`ShapeDistribution` per connected component with usable vertices.

    Components are connected through the faces' edges; each distribution has its own area
    ``A`` and length ``L``, so a small sphere and a large one beside it both have ``C L = 1``.
    The list is ordered by each component's smallest vertex index; components without a
    usable vertex are left out.

    Parameters
    ----------
    vertices : (n, 3) float64
    faces : (m, 3) int
    curvatures : Curvatures, optional
        As in :func:`shape_distribution`.
    **options
        Passed to :func:`meshcurv.compute_curvatures`.

    Returns
    -------
    list of ShapeDistribution
    """
    flags, c = _curvatures(vertices, faces, curvatures, options)
    if faces is None:
        raise ValueError("faces are needed to find the connected components")
    labels = _components(faces, c.n_vertices)
    ok = _usable(flags) & np.isfinite(c.k1) & np.isfinite(c.k2) & (c.mixed_area > 0)
    out = []
    for label in np.unique(labels[ok]):
        # components in order of their smallest vertex: np.unique sorts labels, and scipy
        # numbers components in order of their smallest vertex
        out.append(_distribution(c, ok & (labels == label)))
    if not out:
        raise ValueError(
            "the surface has no usable vertex with finite principal curvatures and positive "
            "area (see Curvatures.flags)"
        )
    return out


@dataclass(frozen=True, eq=False)
class ShapeDescriptor:
    """A smoothed, area-weighted 2D histogram over shape index and ``ln`` normalised curvedness.

    Attributes
    ----------
    histogram : (s, c) float64
        Non-negative, sums to 1. Rows follow ``S`` (from -1 to 1), columns ``ln(C L)``; ``s``
        and ``c`` are the numbers of bins.
    shape_index_edges : (s + 1,) float64
    log_curvedness_edges : (c + 1,) float64
    smoothing : float
        Standard deviation of the smoothing Gaussian, in bins.
    """

    histogram: np.ndarray
    shape_index_edges: np.ndarray
    log_curvedness_edges: np.ndarray
    smoothing: float

    def to_text(self) -> str:
        """The histogram as text: ``"16x12:"`` and the values in 1/10000, row by row.

        >>> d = ShapeDescriptor(np.full((2, 2), 0.25), np.linspace(-1, 1, 3),
        ...                     np.linspace(-3, 3, 3), 1.0)
        >>> d.to_text()
        '2x2:2500 2500 2500 2500'
        """
        b0, b1 = self.histogram.shape
        values = np.rint(self.histogram.ravel() * 1e4).astype(np.int64)
        return f"{b0}x{b1}:" + " ".join(str(v) for v in values)

    @classmethod
    def from_text(cls, text: str, smoothing: float = DEFAULT_SMOOTHING) -> ShapeDescriptor:
        """The descriptor of :meth:`to_text` (the ``shape_descriptor`` column of a batch summary).

        The values are renormalised to sum 1 (they were rounded to 1/10000); the bin edges are
        those of :func:`shape_descriptor` (:data:`LOG_CURVEDNESS_RANGE`). ``smoothing`` is
        recorded as given: the text does not hold it.

        >>> d = ShapeDescriptor.from_text("2x2:5000 0 0 5000")
        >>> d.histogram.tolist(), d.log_curvedness_edges.tolist()
        ([[0.5, 0.0], [0.0, 0.5]], [-3.0, 0.0, 3.0])
        """
        try:
            head, body = str(text).split(":")
            b0, b1 = (int(x) for x in head.split("x"))
            values = np.array([int(v) for v in body.split()], dtype=np.float64)
        except ValueError:
            raise ValueError(
                f"not a shape descriptor text ('16x12:' and 192 integers); got {str(text)[:40]!r}"
            ) from None
        if b0 < 2 or b1 < 2 or values.size != b0 * b1 or (values < 0).any() or values.sum() <= 0:
            raise ValueError(
                f"shape descriptor text {head!r} needs {b0 * b1} non-negative values, not all 0; "
                f"got {values.size}"
            )
        lo, hi = LOG_CURVEDNESS_RANGE
        return cls(
            (values / values.sum()).reshape(b0, b1),
            np.linspace(-1.0, 1.0, b0 + 1),
            np.linspace(lo, hi, b1 + 1),
            float(smoothing),
        )


def _check_bins(bins) -> tuple[int, int]:
    if isinstance(bins, numbers.Integral) and not isinstance(bins, bool):
        bins = (bins, bins)
    try:
        b0, b1 = bins
    except (TypeError, ValueError):
        raise TypeError(f"bins must be an int or a pair of ints; got {bins!r}") from None
    for b in (b0, b1):
        if isinstance(b, bool) or not isinstance(b, numbers.Integral) or b < 2:
            raise ValueError(f"bins must be integers >= 2; got {bins!r}")
    return int(b0), int(b1)


def shape_descriptor(
    distribution: ShapeDistribution,
    *,
    bins=DEFAULT_BINS,
    smoothing: float = DEFAULT_SMOOTHING,
) -> ShapeDescriptor:
    r"""The descriptor of a distribution: a smoothed 2D histogram summing to 1.

    Parameters
    ----------
    distribution : ShapeDistribution
        From :func:`shape_distribution` or :func:`shape_distributions_by_component`.
    bins : int or (int, int), default (16, 12)
        Bins over ``S`` in ``[-1, 1]`` and over ``ln(C L)`` in :data:`LOG_CURVEDNESS_RANGE`.
    smoothing : float, default 1.0
        Standard deviation of the Gaussian filter in bins (0: none), mirrored at the edges.

    Returns
    -------
    ShapeDescriptor

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
    >>> s = icosphere(3, radius=5.0)
    >>> dist = shape_distribution(s.vertices, s.faces)
    >>> [round(x, 2) for x in dist.mean()]  # a sphere: S = 1, C L = 1
    [1.0, 1.0]
    >>> d = shape_descriptor(dist, smoothing=0)
    >>> d.histogram.shape, round(float(d.histogram[-1].sum()), 6)  # all in the S = 1 row
    ((16, 12), 1.0)
    """
    if not isinstance(distribution, ShapeDistribution):
        raise TypeError(
            "distribution must be a ShapeDistribution (from shape_distribution); got "
            f"{type(distribution).__name__}"
        )
    b0, b1 = _check_bins(bins)
    if isinstance(smoothing, bool) or not isinstance(smoothing, numbers.Real):
        raise TypeError(f"smoothing must be a number of bins; got {smoothing!r}")
    smoothing = float(smoothing)
    if not (math.isfinite(smoothing) and smoothing >= 0.0):
        raise ValueError(f"smoothing must be a finite number >= 0; got {smoothing}")
    lo, hi = LOG_CURVEDNESS_RANGE
    s_edges = np.linspace(-1.0, 1.0, b0 + 1)
    c_edges = np.linspace(lo, hi, b1 + 1)
    w = distribution.weights
    with np.errstate(divide="ignore"):
        logc = np.log(distribution.curvedness)
    flat = ~(logc >= lo)  # below the range (or C = 0): the shape index means nothing
    si = np.clip(((distribution.shape_index + 1.0) * 0.5 * b0).astype(np.int64), 0, b0 - 1)
    ci = np.clip(((logc - lo) / (hi - lo) * b1), 0, b1 - 1).astype(np.int64)
    hist = np.zeros((b0, b1))
    np.add.at(hist, (si[~flat], ci[~flat]), w[~flat])
    hist[:, 0] += w[flat].sum() / b0
    if smoothing > 0.0:
        hist = scipy.ndimage.gaussian_filter(hist, smoothing, mode="reflect")
    hist = np.maximum(hist, 0.0)
    hist /= hist.sum()
    return ShapeDescriptor(hist, s_edges, c_edges, smoothing)


def descriptor_distance(a: ShapeDescriptor, b: ShapeDescriptor) -> float:
    r"""Half the L1 distance of two descriptors, ``sum |a - b| / 2``, in ``[0, 1]``.

    Parameters
    ----------
    a, b : ShapeDescriptor
        With the same bins (the same ``bins=`` of :func:`shape_descriptor`).

    Returns
    -------
    float
        0 for equal histograms, 1 for histograms without common support.
    """
    for name, d in (("a", a), ("b", b)):
        if not isinstance(d, ShapeDescriptor):
            raise TypeError(
                f"{name} must be a ShapeDescriptor (from shape_descriptor); got {type(d).__name__}"
            )
    if a.histogram.shape != b.histogram.shape or not (
        np.array_equal(a.log_curvedness_edges, b.log_curvedness_edges)
    ):
        raise ValueError(
            f"descriptors with different bins ({a.histogram.shape} and {b.histogram.shape}) "
            "cannot be compared; make both with the same bins="
        )
    return float(0.5 * np.abs(a.histogram - b.histogram).sum())


def shape_summary(distribution: ShapeDistribution, descriptor: ShapeDescriptor | None = None):
    """A small dict: area-weighted means and percentiles of ``S`` and ``C L``, the descriptor.

    What ``meshcurv info --json`` prints under ``"shape"``. The descriptor (made with the
    defaults when not given) is the text of :meth:`ShapeDescriptor.to_text`.
    """
    if descriptor is None:
        descriptor = shape_descriptor(distribution)
    mean_s, mean_c = distribution.mean()
    ps, pc = distribution.percentiles(SUMMARY_PERCENTILES)
    return {
        "n_vertices": distribution.n_vertices,
        "area": distribution.area,
        "length": distribution.length,
        "shape_index": {
            "mean": mean_s,
            **{f"p{p}": float(x) for p, x in zip(SUMMARY_PERCENTILES, ps, strict=True)},
        },
        "normalised_curvedness": {
            "mean": mean_c,
            **{f"p{p}": float(x) for p, x in zip(SUMMARY_PERCENTILES, pc, strict=True)},
        },
        "descriptor": descriptor.to_text(),
    }
