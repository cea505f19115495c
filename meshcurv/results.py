"""The result types: :class:`Curvatures` (per vertex) and :class:`.FaceGeometry` (per face).

Frozen dataclasses of NumPy arrays; the derived descriptors (shape index, curvedness, shape
class) are computed on first access from ``k1`` and ``k2``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from functools import cached_property

import numpy as np

from .config import DEFAULT_FLAT_TOLERANCE
from .mesh import flags as _flags
from .stages import shape as _shape
from .stages.geometry import FaceGeometry

__all__ = ["Curvatures", "FaceGeometry"]


@dataclass(frozen=True, eq=False)
class Curvatures:
    """Per-vertex curvature of a triangle mesh, as returned by :func:`meshcurv.compute_curvatures`.

    Attributes
    ----------
    gaussian : (n,) float64
        Gaussian curvature ``K``: angle defect over mixed area.
    mean : (n,) float64
        Mean curvature ``H = <Hn, n>`` (sphere with outward winding: ``+1/r``).
    mean_normal : (n, 3) float64
        Mean-curvature normal ``Hn = -Delta p / (2 A)``.
    normals : (n, 3) float64
        Unit vertex normals (weighting as requested).
    mixed_area : (n,) float64
        Mixed Voronoi area (Meyer et al. 2003); they sum to the surface area.
    angle_sum : (n,) float64
        Sum of incident corner angles.
    angle_defect : (n,) float64
        ``2 pi - angle_sum`` (``pi - angle_sum`` on the boundary): the integrated ``K``.
    is_boundary : (n,) bool
        The vertex lies on an edge with exactly one face.
    flags : (n,) uint16
        Bit field of :mod:`meshcurv.mesh.flags`; 0 means every value of the vertex is finite and
        computed by the plain formulas.
    k1, k2 : (n,) float64 or None
        Principal curvatures, ``k1 >= k2`` (None when ``principal=False``).
    dir1, dir2 : (n, 3) float64 or None
        Unit principal directions, orthogonal to each other and to ``normals``.
    mean_edge_length : float
        Mean edge length of the mesh (the length scale for ``shape_class``).
    flat_tolerance : float
        ``|k| * mean_edge_length`` at or below which a curvature counts as zero in
        ``shape_class``. Where the mesh has no length scale (every edge of length 0, or
        ``mean_edge_length`` not known) only ``k = 0`` counts as zero: see :attr:`flat_curvature`.
    k_error : (n,) float64 or None
        Standard error of ``k1`` and ``k2`` (the RMS of the two) implied by the jet's residuals
        and sample geometry (:func:`meshcurv.estimators.adaptive.principal_errors`); None for
        the other estimators and for the jet with an explicit ``rings``, ``radius`` or
        ``jet_degree``.
        Calibrated on noisy meshes; on clean ones an order of magnitude.
    noise : float
        The noise the default jet sensed, over the mean edge length (NaN when not sensed; on a
        mesh whose fits leave almost no residual, the whole median residual: an upper bound).
    fit_radius : float
        The patch the default jet chose, as a ball radius in mean edge lengths (0: the 3-ring,
        the mesh is clean; NaN when not chosen).
    """

    gaussian: np.ndarray
    mean: np.ndarray
    mean_normal: np.ndarray
    normals: np.ndarray
    mixed_area: np.ndarray
    angle_sum: np.ndarray
    angle_defect: np.ndarray
    is_boundary: np.ndarray
    flags: np.ndarray
    k1: np.ndarray | None = None
    k2: np.ndarray | None = None
    dir1: np.ndarray | None = None
    dir2: np.ndarray | None = None
    mean_edge_length: float = field(default=float("nan"))
    flat_tolerance: float = DEFAULT_FLAT_TOLERANCE
    k_error: np.ndarray | None = None
    noise: float = float("nan")
    fit_radius: float = float("nan")

    @property
    def n_vertices(self) -> int:
        """Number of vertices."""
        return int(self.gaussian.shape[0])

    @property
    def usable(self) -> np.ndarray:
        """``(n,)`` bool: the vertices whose values to trust, :func:`meshcurv.mesh.flags.usable`.

        No flag set but the informational ``DEGENERATE_FACE_NEARBY`` and ``DUPLICATE_FACE``.
        """
        return _flags.usable(self.flags)

    def _principal(self) -> tuple[np.ndarray, np.ndarray]:
        if self.k1 is None or self.k2 is None:
            raise ValueError(
                "principal curvatures were not computed; call compute_curvatures(..., "
                "principal=True)"
            )
        return self.k1, self.k2

    @cached_property
    def gaussian_fit(self) -> np.ndarray:
        """``k1 * k2`` from the fit (compare with the angle-defect ``gaussian``)."""
        k1, k2 = self._principal()
        return k1 * k2

    @cached_property
    def mean_fit(self) -> np.ndarray:
        """``(k1 + k2) / 2`` from the fit (compare with the cotangent ``mean``)."""
        k1, k2 = self._principal()
        return 0.5 * (k1 + k2)

    @cached_property
    def shape_index(self) -> np.ndarray:
        """Koenderink's shape index in ``[-1, 1]`` (see :mod:`meshcurv.stages.shape`)."""
        return _shape.shape_index(*self._principal())

    @cached_property
    def curvedness(self) -> np.ndarray:
        """Koenderink's curvedness ``sqrt((k1^2 + k2^2) / 2)``."""
        return _shape.curvedness(*self._principal())

    @property
    def flat_curvature(self) -> float:
        """The curvature ``flat_tolerance / mean_edge_length`` at or below which ``|k|`` is zero.

        When ``mean_edge_length`` is 0 (every edge has length 0: all vertices at one point, or
        coordinates so large that their differences round to 0), negative or not finite, the
        mesh has no length scale; then the tolerance is 0 and only exact zeros count as flat
        (such vertices have NaN curvatures and class UNKNOWN anyway).

        Examples
        --------
        >>> import numpy as np
        >>> z = np.zeros(3)
        >>> Curvatures(*(z,) * 9, mean_edge_length=0.0).flat_curvature
        0.0
        """
        length = self.mean_edge_length
        if not (math.isfinite(length) and length > 0.0):
            return 0.0
        return self.flat_tolerance / length

    @cached_property
    def shape_class(self) -> np.ndarray:
        """``(n,)`` int8 codes of :mod:`~meshcurv.stages.shape` (PLANAR, PARABOLIC, ELLIPTIC, ...).

        A curvature counts as zero when ``|k| <= flat_curvature`` (``flat_tolerance /
        mean_edge_length``; 0 when the mesh has no length scale).
        """
        return _shape.shape_class(*self._principal(), self.flat_curvature)

    def as_dict(self) -> dict[str, np.ndarray]:
        """Every per-vertex array that was computed, by name (derived quantities included)."""
        out = {
            f.name: getattr(self, f.name)
            for f in fields(self)
            if isinstance(getattr(self, f.name), np.ndarray)
        }
        if self.k1 is not None:
            for name in ("gaussian_fit", "mean_fit", "shape_index", "curvedness", "shape_class"):
                out[name] = getattr(self, name)
        return out

    def describe_flags(self, vertex: int) -> str:
        """The flags of one vertex as text, e.g. ``'BOUNDARY|FIT_FALLBACK'``."""
        return _flags.describe_flags(self.flags[vertex])
