r"""Curvature at several scales, and the choice of a scale per vertex.

A discrete curvature estimate always has a scale: the patch it looks at. Small patches follow
every bump (and the noise); large ones see the overall shape. :func:`multiscale` computes
``k1, k2, H = (k1 + k2) / 2, K = k1 k2`` at each of a list of scales, in one of two ways:

``kind="radius"`` (default)
    the principal-curvature estimator on the ball of radius ``s h`` around each vertex
    (``h`` the mean edge length; :func:`meshcurv.compute_curvatures` with ``radius=``), i.e.
    the same fit over a larger neighbourhood. Scale ``0`` means the estimator's own default
    neighbourhood.
``kind="flow"``
    the one-ring estimate on the mesh smoothed by mean curvature flow for the time
    ``t = s h^2`` (:func:`meshcurv.applications.flow.mean_curvature_flow`, implicit steps), rescaled
    about its centroid to its initial area after the flow, so that the sphere keeps ``H = 1/r``. A
    bump of wavelength ``lambda`` is damped by about ``exp(-(2 pi / lambda)^2 t)``.

:func:`select_scale` then picks, per vertex, the scale at which the estimate changes least from
its neighbouring scales (a plateau of the scale-space curve), in the spirit of scale selection in
scale-space theory (Lindeberg 1998).

References
----------
T. Lindeberg, "Feature detection with automatic scale selection", International Journal of
Computer Vision 30(2), 1998. doi:10.1023/A:1008045108935

M. Pauly, R. Keiser, M. Gross, "Multi-scale feature extraction on point-sampled surfaces",
Computer Graphics Forum 22(3), 2003. doi:10.1111/1467-8659.00675
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._validate import check_mesh
from ..api import compute_curvatures
from ..mesh.adjacency import build_adjacency

__all__ = ["KINDS", "MultiscaleCurvatures", "multiscale", "select_scale"]

#: ``kind=`` values of :func:`multiscale`.
KINDS = ("radius", "flow")

QUANTITIES = ("k1", "k2", "mean", "gaussian")


@dataclass(frozen=True, eq=False)
class MultiscaleCurvatures:
    """Per-vertex curvature at several scales.

    Attributes
    ----------
    scales : (s,) float64
        The scales as given (edge lengths for ``"radius"``, ``h^2`` units of time for ``"flow"``).
    lengths : (s,) float64
        The same in the units of the mesh: the radius ``s h``, or the flow time ``s h^2``.
    kind : str
        ``"radius"`` or ``"flow"``.
    k1, k2, mean, gaussian : (s, n) float64
        Row ``i`` holds the estimate at ``scales[i]``; ``mean = (k1 + k2) / 2``,
        ``gaussian = k1 k2``.
    mean_edge_length : float
    """

    scales: np.ndarray
    lengths: np.ndarray
    kind: str
    k1: np.ndarray
    k2: np.ndarray
    mean: np.ndarray
    gaussian: np.ndarray
    mean_edge_length: float

    @property
    def n_scales(self) -> int:
        """Number of scales ``s``."""
        return int(self.scales.shape[0])


def _check_scales(scales) -> np.ndarray:
    s = np.asarray(scales, dtype=np.float64).ravel() if not isinstance(scales, str) else None
    if s is None or s.size == 0 or not np.isfinite(s).all() or (s < 0).any():
        raise ValueError(
            f"scales must be a non-empty list of non-negative finite numbers; got {scales!r}"
        )
    return s


def multiscale(
    vertices,
    faces,
    scales: Sequence[float] = (0.0, 2.0, 4.0, 8.0),
    *,
    kind: str = "radius",
    estimator: str = "lsq",
    flow_steps: int = 4,
) -> MultiscaleCurvatures:
    """Principal, mean and Gaussian curvature of every vertex at each scale.

    Parameters
    ----------
    vertices : (n, 3) array_like of float
    faces : (m, 3) array_like of int
    scales : sequence of float, default (0, 2, 4, 8)
        ``kind="radius"``: neighbourhood radii in mean edge lengths (0: the estimator's default
        k-ring); below about 1.5 some vertices have too few neighbours in the ball and get NaN
        (as :func:`meshcurv.compute_curvatures` with that ``radius``). ``kind="flow"``: flow
        times in units of the squared mean edge length (0: the mesh itself).
    kind : {"radius", "flow"}, default "radius"
    estimator : str, default "lsq"
        The principal-curvature estimator (:data:`.ESTIMATORS`).
    flow_steps : int, default 4
        Implicit steps per flow time (``kind="flow"``).

    Returns
    -------
    MultiscaleCurvatures

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
    >>> s = icosphere(3, radius=2.0)
    >>> ms = multiscale(s.vertices, s.faces, scales=[2, 4])
    >>> np.round(ms.mean.mean(axis=1), 2).tolist()
    [0.5, 0.5]
    """
    V, F = check_mesh(vertices, faces)
    s = _check_scales(scales)
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}; got {kind!r}")
    if isinstance(flow_steps, bool) or not isinstance(flow_steps, int) or flow_steps < 1:
        raise ValueError(f"flow_steps must be a positive integer; got {flow_steps!r}")
    adjacency = build_adjacency(F, V.shape[0])
    e = adjacency.edges
    h = float(np.linalg.norm(V[e[:, 1]] - V[e[:, 0]], axis=1).mean()) if e.shape[0] else 1.0
    rows = {q: [] for q in QUANTITIES}
    lengths = s * h if kind == "radius" else s * h * h
    for length in lengths:
        if kind == "radius":
            radius = float(length) if length > 0 else None
            c = compute_curvatures(V, F, adjacency=adjacency, estimator=estimator, radius=radius)
        else:
            W = V
            if length > 0:
                from .flow import mean_curvature_flow

                W = mean_curvature_flow(V, F, float(length) / flow_steps, flow_steps)
                W = _rescaled_to_area(W, F, _area(V, F))
            c = compute_curvatures(W, F, adjacency=adjacency, estimator=estimator)
        rows["k1"].append(c.k1)
        rows["k2"].append(c.k2)
        rows["mean"].append(0.5 * (c.k1 + c.k2))
        rows["gaussian"].append(c.k1 * c.k2)
    return MultiscaleCurvatures(
        scales=s,
        lengths=np.asarray(lengths, dtype=np.float64),
        kind=kind,
        mean_edge_length=h,
        **{q: np.stack(v) for q, v in rows.items()},
    )


def _area(V: np.ndarray, F: np.ndarray) -> float:
    p = V[F]
    return 0.5 * float(np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum())


def _rescaled_to_area(W: np.ndarray, F: np.ndarray, area: float) -> np.ndarray:
    now = _area(W, F)
    if not (now > 0 and math.isfinite(now)):
        return W
    centre = W.mean(axis=0)
    return centre + (W - centre) * math.sqrt(area / now)


def select_scale(ms: MultiscaleCurvatures, quantity: str = "mean") -> tuple[np.ndarray, np.ndarray]:
    r"""Per vertex, the scale where the estimate is most stable, and the estimate there.

    The instability of scale ``i`` is the mean absolute change to its neighbouring scales,

    .. math:: u_i = \tfrac12 (|q_i - q_{i-1}| + |q_{i+1} - q_i|)

    (one-sided at the first and last scale, and next to a NaN estimate); the chosen scale
    minimises ``u_i``, ties going to the smaller scale. NaN estimates are never chosen while a
    finite one exists.

    Parameters
    ----------
    ms : MultiscaleCurvatures
    quantity : {"mean", "gaussian", "k1", "k2"}, default "mean"

    Returns
    -------
    index : (n,) int64
        Row of ``ms.scales`` chosen for each vertex.
    value : (n,) float64
        ``quantity`` at that scale.

    Examples
    --------
    >>> q = np.array([[5.0], [1.0], [1.01], [3.0]])
    >>> ms = MultiscaleCurvatures(np.arange(4.0), np.arange(4.0), "radius", q, q, q, q * q, 1.0)
    >>> index, value = select_scale(ms)
    >>> index.tolist(), value.tolist()
    ([2], [1.01])
    """
    if quantity not in QUANTITIES:
        raise ValueError(f"quantity must be one of {QUANTITIES}; got {quantity!r}")
    q = getattr(ms, quantity)
    if q.shape[0] == 1:
        return np.zeros(q.shape[1], np.int64), q[0].copy()
    d = np.abs(np.diff(q, axis=0))  # (s - 1, n); NaN next to a NaN estimate
    pad = np.full((1, q.shape[1]), np.nan)
    both = np.stack([np.concatenate([pad, d]), np.concatenate([d, pad])])  # left, right
    count = np.isfinite(both).sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(count > 0, np.nansum(both, axis=0) / count, np.inf)
    u[~np.isfinite(q)] = np.inf
    index = np.argmin(u, axis=0)
    return index.astype(np.int64), q[index, np.arange(q.shape[1])]
