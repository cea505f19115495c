r"""Segmentation by curvature: connected regions of vertices that share a class.

Each vertex gets a class -- its shape class (:mod:`meshcurv.stages.shape`: planar, parabolic,
elliptic, hyperbolic) or the sign of a curvature -- and a *region* is a connected set of vertices of
one class, connected through mesh edges (the one-ring CSR graph of
:func:`meshcurv.build_adjacency`). Regions are found with one breadth-first search per region
(:func:`label_regions`).

``min_region`` removes speckle: a region with fewer vertices is merged into the neighbouring
region it shares the most edges with (and takes its class), smallest first, until every region
has at least ``min_region`` vertices or has no neighbour.

The result is a :class:`Segmentation`: the per-vertex ``labels`` (a vertex field for
:func:`meshcurv.write_fields`) and a region table with the class, vertex count, area (sum of
mixed areas) and area-weighted mean curvature of each region.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

from .._jit import kernel
from .._validate import check_faces
from ..mesh.adjacency import build_adjacency
from ..stages import shape as _shape

__all__ = [
    "SIGN_NAMES",
    "Segmentation",
    "by_curvature_sign",
    "by_shape_class",
    "label_regions",
    "segment_classes",
]

#: Class names of :func:`by_curvature_sign`.
SIGN_NAMES = {1: "positive", 0: "zero", -1: "negative", -2: "unknown"}


@kernel
def label_regions(vv_indptr, vv_indices, classes):
    """Connected regions of equal ``classes``: breadth-first search over the one-ring CSR graph.

    Returns
    -------
    (n,) int64
        Region id of every vertex, numbered ``0, 1, ...`` in order of each region's smallest
        vertex.
    """
    n = vv_indptr.shape[0] - 1
    labels = np.full(n, -1, np.int64)
    queue = np.empty(n, np.int64)
    region = 0
    for seed in range(n):
        if labels[seed] >= 0:
            continue
        labels[seed] = region
        queue[0] = seed
        head, tail = 0, 1
        while head < tail:
            u = queue[head]
            head += 1
            for p in range(vv_indptr[u], vv_indptr[u + 1]):
                w = vv_indices[p]
                if labels[w] < 0 and classes[w] == classes[seed]:
                    labels[w] = region
                    queue[tail] = w
                    tail += 1
        region += 1
    return labels


@dataclass(frozen=True, eq=False)
class Segmentation:
    """Connected regions of a per-vertex classification.

    Attributes
    ----------
    labels : (n,) int64
        Region of every vertex (``0 .. n_regions - 1``).
    classes : (n,) int64
        Class of every vertex after merging small regions.
    region_class : (k,) int64
        Class of each region.
    region_size : (k,) int64
        Vertices per region.
    region_area : (k,) float64
        Sum of the mixed areas of its vertices.
    region_mean_curvature : (k,) float64
        Area-weighted mean of ``H`` over the region (NaN values left out).
    class_names : dict
        Class code -> name.
    """

    labels: np.ndarray
    classes: np.ndarray
    region_class: np.ndarray
    region_size: np.ndarray
    region_area: np.ndarray
    region_mean_curvature: np.ndarray
    class_names: dict

    @property
    def n_regions(self) -> int:
        """Number of regions ``k``."""
        return int(self.region_class.shape[0])

    def regions_of(self, name: str) -> np.ndarray:
        """Ids of the regions whose class is called ``name`` (e.g. ``"elliptic"``)."""
        codes = [c for c, n in self.class_names.items() if n == name]
        return np.flatnonzero(np.isin(self.region_class, codes))

    def table(self) -> str:
        """The region table as text, one line per region."""
        lines = [f"{'region':>6} {'class':>10} {'vertices':>9} {'area':>12} {'mean H':>12}"]
        for r in range(self.n_regions):
            lines.append(
                f"{r:6d} {self.class_names.get(int(self.region_class[r]), '?'):>10} "
                f"{self.region_size[r]:9d} {self.region_area[r]:12.6g} "
                f"{self.region_mean_curvature[r]:12.6g}"
            )
        return "\n".join(lines)

    def fields(self) -> dict[str, np.ndarray]:
        """Vertex fields ``region`` and ``region_class`` for :func:`meshcurv.write_fields`."""
        return {"region": self.labels, "region_class": self.classes}


def _merge_small(vv_indptr, vv_indices, classes, min_region):
    """Merge regions below ``min_region`` vertices into their most-connected neighbour."""
    classes = classes.copy()
    src = np.repeat(np.arange(vv_indptr.shape[0] - 1), np.diff(vv_indptr))
    dst = vv_indices
    for _ in range(1000):  # each pass removes at least the smallest small region
        labels = label_regions(vv_indptr, vv_indices, classes)
        size = np.bincount(labels)
        small = np.flatnonzero(size < min_region)
        between = labels[src] != labels[dst]
        a, b = labels[src][between], labels[dst][between]
        has_neighbour = np.isin(small, a)
        small = small[has_neighbour]
        if small.size == 0:
            return labels, classes
        r = small[np.argmin(size[small])]  # the smallest first: its neighbours may be small too
        mine = a == r
        counts = np.bincount(b[mine])
        target = int(np.argmax(counts))
        classes[labels == r] = classes[np.flatnonzero(labels == target)[0]]
    return label_regions(vv_indptr, vv_indices, classes), classes


def segment_classes(
    faces, classes, *, areas=None, mean=None, min_region: int = 0, class_names=None
) -> Segmentation:
    """Connected regions of any per-vertex class array (the engine of the ``by_*`` functions).

    Parameters
    ----------
    faces : (m, 3) array_like of int
    classes : (n,) array_like of int
        One class code per vertex.
    areas : (n,) array_like, optional
        Vertex areas for the region table (default: 1 per vertex).
    mean : (n,) array_like, optional
        Mean curvature for the region table (default: NaN).
    min_region : int, default 0
        Regions with fewer vertices are merged into a neighbour.
    class_names : dict, optional
        Code -> name, kept in the result.

    Examples
    --------
    >>> F = [[0, 1, 2], [1, 3, 2]]
    >>> s = segment_classes(F, [0, 0, 0, 1])
    >>> s.labels.tolist(), s.region_class.tolist()
    ([0, 0, 0, 1], [0, 1])
    >>> segment_classes(F, [0, 0, 0, 1], min_region=2).labels.tolist()
    [0, 0, 0, 0]
    """
    classes = np.asarray(classes)
    if classes.ndim != 1 or classes.dtype.kind not in "iub":
        raise ValueError(
            f"classes must be a 1-D integer array; got {classes.dtype} {classes.shape}"
        )
    n = classes.shape[0]
    F = check_faces(faces, n)
    if isinstance(min_region, bool) or not isinstance(min_region, numbers.Integral):
        raise TypeError(f"min_region must be a non-negative integer (vertices); got {min_region!r}")
    if min_region < 0:
        raise ValueError(f"min_region must be >= 0; got {min_region}")
    areas = np.ones(n) if areas is None else np.asarray(areas, dtype=np.float64)
    mean = np.full(n, np.nan) if mean is None else np.asarray(mean, dtype=np.float64)
    for name, a in (("areas", areas), ("mean", mean)):
        if a.shape != (n,):
            raise ValueError(f"{name} must have shape ({n},), one value per vertex; got {a.shape}")
    adj = build_adjacency(F, n)
    classes = classes.astype(np.int64)
    if min_region > 1:
        labels, classes = _merge_small(adj.vv_indptr, adj.vv_indices, classes, int(min_region))
    else:
        labels = label_regions(adj.vv_indptr, adj.vv_indices, classes)
    k = int(labels.max()) + 1 if n else 0
    first = np.full(k, n, np.int64)
    np.minimum.at(first, labels, np.arange(n))
    area = np.where(np.isfinite(areas), areas, 0.0)
    ok = np.isfinite(mean)
    weight = np.bincount(labels, weights=np.where(ok, area, 0.0), minlength=k)
    with np.errstate(invalid="ignore", divide="ignore"):
        region_mean = (
            np.bincount(labels, weights=np.where(ok, area * mean, 0.0), minlength=k) / weight
        )
    return Segmentation(
        labels=labels,
        classes=classes,
        region_class=classes[first] if k else np.zeros(0, np.int64),
        region_size=np.bincount(labels, minlength=k),
        region_area=np.bincount(labels, weights=area, minlength=k),
        region_mean_curvature=region_mean,
        class_names=dict(class_names or {}),
    )


def by_shape_class(c, faces, *, min_region: int = 0) -> Segmentation:
    """Regions of one shape class (planar, parabolic, elliptic, hyperbolic).

    Parameters
    ----------
    c : meshcurv.Curvatures
        From :func:`meshcurv.compute_curvatures` (with principal curvatures); its
        ``shape_class`` (tolerance ``flat_tolerance / mean_edge_length``) is used.
    faces : (m, 3) array_like of int
        The faces ``c`` was computed on (the curvature result holds no connectivity).
    min_region : int, default 0
        Merge regions with fewer vertices into their most-connected neighbour.

    Returns
    -------
    Segmentation
        ``class_names`` from :data:`meshcurv.stages.shape.SHAPE_CLASS_NAMES`.

    Examples
    --------
    >>> import meshcurv
    >>> from meshcurv.reference.meshes import torus
    >>> t = torus(60, 30)
    >>> c = meshcurv.compute_curvatures(t.vertices, t.faces)
    >>> s = by_shape_class(c, t.faces, min_region=200)
    >>> sorted(s.class_names[int(k)] for k in s.region_class)
    ['elliptic', 'hyperbolic']
    """
    return _segment_result(c, faces, c.shape_class, min_region, _shape.SHAPE_CLASS_NAMES)


def _segment_result(c, faces, classes, min_region: int, class_names: dict) -> Segmentation:
    """:func:`segment_classes` of per-vertex ``classes``, weighted by the areas of result ``c``."""
    return segment_classes(
        faces,
        classes.astype(np.int64),
        areas=c.mixed_area,
        mean=c.mean,
        min_region=min_region,
        class_names=class_names,
    )


def by_curvature_sign(c, faces, *, quantity: str = "gaussian", min_region: int = 0) -> Segmentation:
    """Regions where a curvature is positive, zero or negative.

    Parameters
    ----------
    c : meshcurv.Curvatures
    faces : (m, 3) array_like of int
    quantity : {"gaussian", "mean"}, default "gaussian"
        ``K`` (angle defect over area) or ``H``. A value counts as zero when
        ``|H| <= tol`` or ``|K| <= tol^2``, ``tol = flat_tolerance / mean_edge_length`` (the
        tolerance of ``shape_class``).
    min_region : int, default 0

    Returns
    -------
    Segmentation
        Classes ``1`` positive, ``0`` zero, ``-1`` negative, ``-2`` NaN (:data:`SIGN_NAMES`).
    """
    if quantity not in ("gaussian", "mean"):
        raise ValueError(f"quantity must be 'gaussian' or 'mean'; got {quantity!r}")
    tol = c.flat_tolerance / c.mean_edge_length
    values = c.gaussian if quantity == "gaussian" else c.mean
    if quantity == "gaussian":
        tol = tol * tol
    classes = np.where(values > tol, 1, np.where(values < -tol, -1, 0))
    classes[~np.isfinite(values)] = -2
    return _segment_result(c, faces, classes, min_region, SIGN_NAMES)
