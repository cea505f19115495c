r"""The default jet, adapted to noise: sense it from the fit's residuals, then choose the patch.

A fixed patch cannot be right for clean meshes and for scans at once. On a clean mesh the
degree-4 jet over the 3-ring is accurate to ``O(h^3)`` or better; but noise of standard deviation
``sigma`` in the positions becomes a curvature error of about ``sigma / rho^2`` (``rho`` the patch
size, a few edges), which on a 100k-vertex torus with ``sigma = 0.5%`` of an edge is already a
third of the curvature -- and it grows as the mesh is refined at the same relative noise. A
larger patch averages the noise (its standard error falls as ``rho^-3`` for a ball of radius
``rho`` sampled at spacing ``h``) but adds bias (the polynomial no longer describes the surface
across the patch). The choice, in three steps:

1. **Sense.** A fit's RMS residual is noise and truncation (what the polynomial leaves out)
   together; truncation grows with the patch as a power of its size, noise does not. Cubic
   fits over the 2-ring and the 3-ring at a sample of vertices separate the two
   (``_sense``). The mesh is *noisy* when the noise, over the mean edge length ``h``,
   exceeds :data:`~meshcurv.config.NOISE_MIN_RATIO` and dominates the residual of the default
   patch, on a mesh fine enough for its curvature (:data:`~meshcurv.config.NOISE_MAX_KAPPA_H`).
   Clean meshes -- coarse ones included, whose residuals are large but are truncation -- keep
   the default fit: same result, about the same cost (the sample's fits and the residual, one
   more sum per vertex).
2. **Choose.** On a noisy mesh, every candidate patch of
   :data:`~meshcurv.config.NOISE_CANDIDATES` -- degree ``d`` in {3, 4} and a ball of radius
   ``u h``, thinned to at most :data:`~meshcurv.config.NOISE_MAX_SAMPLES` vertices, *with a
   constant term* (:func:`~.jet.fit_jet_from`: the surface need not pass through the noisy
   ``p_v``) -- is fitted at a sample of :data:`~meshcurv.config.NOISE_SAMPLE_VERTICES` vertices.
   Its expected squared error is the variance the fit itself reports (:func:`~.jet.fit_statistics`:
   ``sigma^2 (X^T X)^{-1}``, exact for independent noise) plus the square of the modelled bias
   ``B_d kappa^{p_d + 1} (u h)^{p_d}`` (:data:`~meshcurv.config.NOISE_BIAS`; ``p_3 = 2``: the
   quartic part of the surface, ``p_4 = 4``: the sextic part; ``kappa`` the noise-corrected RMS
   curvature). Of the candidates whose expected error is within
   :data:`~meshcurv.config.NOISE_ERROR_SLACK` of the smallest, the smallest ball wins (the
   error is flat near its minimum; the cost grows with the ball).
3. **Fit** with it: one fit per *centre* (a greedy cover of the mesh by one-rings,
   :func:`~.jet.cover_by_centres`: about one vertex in five), read off at the centre and at
   each vertex it covers (the curvature of the fitted surface at that vertex's point,
   :func:`~.jet.offset_shape_operator`). The patch is many edges wide, so the surface it fits
   describes the one-ring as well as the centre; the noise averaged is the same.

Every quantity in the rule is a ratio of lengths (``sigma / h``, ``kappa h``, ``u``) or comes
from the mesh's own vertex order (the sample and the thinning), so the choice does not depend
on units or orientation.

The per-vertex standard error ``k_error`` is the RMS over ``k1, k2`` of
``sqrt(g^T C g + bias^2)``: ``C`` the covariance of the tensor from the fit and ``g`` the
derivative of each eigenvalue with respect to the tensor (its eigenvector's
``(cos^2, 2 cos sin, sin^2)``). It is calibrated where the residuals are noise: on tori with
0.5--2% noise the true RMS error is within a few percent of the RMS of ``k_error``. On clean
meshes the residuals are the polynomial's truncation, not independent noise, and ``k_error``
is only its order of magnitude.

The sample, the thinning and the cover follow the vertex order, so on a noisy mesh a
relabelling of the vertices changes the values by about their standard error (on clean meshes
the result does not depend on the order).

Limits: the bias model's constants were measured on tori and ellipsoids (curvature varying on
the scale of the curvature radius); a surface whose curvature varies much faster than that
(fine relief on a large smooth shape) gets a patch that is too large there. The choice is one
per mesh (the median residual), so a scan with clean and noisy parts gets the noisy choice
everywhere.

References
----------
F. Cazals, M. Pouget, "Estimating differential quantities using polynomial fitting of
osculating jets", CAGD 22(2), 2005 (jet degree against the number of samples). N. J. Mitra,
A. Nguyen, "Estimating surface normals in noisy point cloud data", SoCG 2003 (the neighbourhood
size that balances noise and curvature). E. Kalogerakis, P. Simari, D. Nowrouzezahrai,
K. Singh, "Robust statistical estimation of curvature on discretized surfaces", SGP 2007.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..config import (
    CREASE_ANGLE_DEGREES,
    NOISE_BIAS,
    NOISE_CANDIDATES,
    NOISE_ERROR_SLACK,
    NOISE_GATE_VERTICES,
    NOISE_MAX_KAPPA_H,
    NOISE_MAX_SAMPLES,
    NOISE_MIN_RATIO,
    NOISE_SAMPLE_VERTICES,
)
from .jet import cover_by_centres, height_fit_cover_kernel, height_fit_tensor_kernel

__all__ = [
    "NoiseChoice",
    "adaptive_jet_tensors",
    "clean_errors",
    "fixed_jet_tensors",
    "principal_errors",
]


class NoiseChoice(dict):
    """What the adaptive jet sensed and chose.

    Keys: ``noise`` (``sigma / h``), ``degree``, ``radius`` (in mean edge lengths; 0 for the
    default 3-ring), ``stride`` and ``noisy``.
    """


def principal_errors(tensor: np.ndarray, stats: np.ndarray, bias: float) -> np.ndarray:
    """``(n,)`` standard error of ``k1, k2`` (RMS of the two) from the fit's tensor covariance.

    ``tensor`` ``(n, 3)`` and ``stats`` ``(n, 7)`` as returned by
    :func:`~.jet.height_fit_tensor_kernel` with ``n_stats=7``; ``bias`` (a curvature) is added
    in quadrature.
    """
    s11, s12, s22 = tensor[:, 0], tensor[:, 1], tensor[:, 2]
    phi = 0.5 * np.arctan2(2.0 * s12, s11 - s22)  # eigenvector angle of the larger eigenvalue
    c, s = np.cos(phi), np.sin(phi)
    v11, c1112, c1122, v12, c1222, v22 = (stats[:, i] for i in range(1, 7))

    def variance(a, b, d):  # g = (a, b, d) on (s11, s12, s22)
        return (
            a * a * v11 + b * b * v12 + d * d * v22
            + 2.0 * (a * b * c1112 + a * d * c1122 + b * d * c1222)
        )  # fmt: skip

    var1 = variance(c * c, 2.0 * c * s, s * s)
    var2 = variance(s * s, -2.0 * c * s, c * c)
    return np.sqrt(0.5 * (np.maximum(var1, 0.0) + np.maximum(var2, 0.0)) + bias * bias)


def _fit(mesh, rings, radius, degree, stride, first, n_stats, vertices=None):
    n = mesh.V.shape[0] if vertices is None else vertices.shape[0]
    return height_fit_tensor_kernel(
        mesh.V, mesh.normals, mesh.adj.vv_indptr, mesh.adj.vv_indices, rings, radius,
        math.cos(math.radians(CREASE_ANGLE_DEGREES)), degree,
        max(1, min(n, numba.get_num_threads())), stride, first, n_stats, vertices,
    )  # fmt: skip


def _rms_curvature(tensor: np.ndarray) -> float:
    """``sqrt(mean((k1^2 + k2^2) / 2))`` over the finite rows: ``|S|_F^2 / 2`` per vertex."""
    sq = 0.5 * (tensor[:, 0] ** 2 + 2.0 * tensor[:, 1] ** 2 + tensor[:, 2] ** 2)
    sq = sq[np.isfinite(sq)]
    return float(np.sqrt(sq.mean())) if sq.size else 0.0


def _stride(u: float, h: float, mesh) -> int:
    """Thinning of a ball of radius ``u h`` to about :data:`.NOISE_MAX_SAMPLES` vertices.

    The expected vertex count of the ball is its area over the mean area per vertex.
    """
    area_per_vertex = float(mesh.mixed_area[np.isfinite(mesh.mixed_area)].mean())
    expected = math.pi * (u * h) ** 2 / max(area_per_vertex, 1e-300)
    return max(1, round(expected / NOISE_MAX_SAMPLES))


def adaptive_jet_tensors(mesh, rings: int = 3):
    """Curvature tensors of the noise-adaptive jet, their standard errors and the choice made.

    Returns ``(tensor, k_error, choice)``: ``tensor`` ``(n, 3)`` as every estimator's,
    ``k_error`` ``(n,)`` (:func:`principal_errors`), ``choice`` a :class:`NoiseChoice`.
    """
    h = float(mesh.mean_edge_length)
    n = mesh.V.shape[0]
    sample = np.arange(0, n, max(1, n // NOISE_SAMPLE_VERTICES), dtype=np.int64)
    choice = NoiseChoice(noise=float("nan"), degree=4, radius=0.0, stride=1, noisy=False)
    if math.isfinite(h) and h > 0.0:
        noise, kappa, trials = _sense(mesh, rings, h, sample)
        choice["noise"] = noise
        if trials:
            return _refit(mesh, h, kappa, trials, choice)
    return (*fixed_jet_tensors(mesh, rings), choice)


def fixed_jet_tensors(mesh, rings: int = 3):
    """The default fit without the noise choice: ``(tensor, k_error)`` (:func:`clean_errors`)."""
    tensor, stats = _fit(mesh, rings, 0.0, 4, 1, 1, 2)
    return tensor, clean_errors(tensor, stats)


def clean_errors(tensor: np.ndarray, stats: np.ndarray) -> np.ndarray:
    """``k_error`` of the default fit on a clean mesh: an order of magnitude.

    ``sqrt((Q sigma / rho^2)^2 + bias^2)`` with ``sigma``, ``rho`` the residual and RMS sample
    distance of each fit (``stats``, 2 columns), ``Q = 4`` (the median ratio of the covariance
    standard error to ``sigma / rho^2`` for the 3-ring degree-4 fit) and the bias model
    ``B kappa (kappa rho)^4`` with the vertex's own RMS curvature ``kappa``. Where the residual
    is the polynomial's truncation rather than noise, this is its size, not a calibrated
    standard error. Every term is the vertex's own, so a submesh that contains a vertex's
    patch gives it the same value.
    """
    kappa = np.sqrt(0.5 * (tensor[:, 0] ** 2 + 2.0 * tensor[:, 1] ** 2 + tensor[:, 2] ** 2))
    rho = stats[:, 1]
    bias = NOISE_BIAS[4] * kappa * (kappa * rho) ** 4
    se = 4.0 * stats[:, 0] / rho**2
    return np.sqrt(se * se + bias * bias)


def _sense(mesh, rings, h, sample):
    """``(noise, kappa, trials)`` from fits at the sample; ``trials`` empty on a clean mesh.

    First the default fit at :data:`.NOISE_GATE_VERTICES` of the sample: where its median
    residual (noise and truncation together) is already at most half of
    :data:`.NOISE_MIN_RATIO` of an edge (half: a margin for the median over so few vertices),
    the mesh is clean and nothing else is fitted. The residual of a fit is noise plus
    truncation: ``r^2 = sigma^2 + t^2``. Truncation grows
    with the patch as ``rho^4`` (degree 3: the quartic part the fit leaves out), noise does
    not; from the degree-3 fits over the 2-ring and over the ``rings``-ring (medians over the
    sample of ``r^2`` and ``rho``), ``t_2^2 = (r_3^2 - r_2^2) / (q - 1)`` with
    ``q = (rho_3 / rho_2)^8`` and ``sigma^2 = r_2^2 - t_2^2``. The mesh is noisy when
    ``sigma / h`` exceeds :data:`.NOISE_MIN_RATIO`, noise dominates the residual of the
    default patch (``sigma^2 > q t_2^2``) and the mesh resolves its curvature
    (``kappa h < NOISE_MAX_KAPPA_H``, :data:`.NOISE_MAX_KAPPA_H`: on coarser meshes the rings
    wrap around the shape, the power law fails, and no larger patch could help anyway).
    """
    gate = sample[:: max(1, sample.size // NOISE_GATE_VERTICES)]
    _, st0 = _fit(mesh, rings, 0.0, 4, 1, 1, 1, gate)  # the default fit's residual: noise and more
    r0 = st0[np.isfinite(st0[:, 0]), 0]
    if r0.size and not float(np.median(r0)) / h > 0.5 * NOISE_MIN_RATIO:
        return float(np.median(r0)) / h, 0.0, []  # not even the whole residual is noise-sized
    t2, st2 = _fit(mesh, 2, 0.0, 3, 1, 1, 2, sample)
    t3, st3 = _fit(mesh, rings, 0.0, 3, 1, 1, 2, sample)
    ok = np.isfinite(st2).all(axis=1) & np.isfinite(st3).all(axis=1)
    if not ok.any():
        return float("nan"), 0.0, []
    r2, r3 = np.median(st2[ok, 0] ** 2), np.median(st3[ok, 0] ** 2)
    q = (np.median(st3[ok, 1]) / np.median(st2[ok, 1])) ** 8
    truncation = max(r3 - r2, 0.0) / max(q - 1.0, 1e-12)
    sigma2 = max(r2 - truncation, 0.0)
    noise = math.sqrt(sigma2) / h
    kappa = _rms_curvature(t3)
    if not (noise > NOISE_MIN_RATIO and sigma2 > q * truncation and kappa * h < NOISE_MAX_KAPPA_H):
        return noise, kappa, []
    trials = []
    for degree, u in NOISE_CANDIDATES:
        stride = _stride(u, h, mesh)
        t, st = _fit(mesh, mesh.V.shape[0], u * h, degree, stride, 0, 7, sample)
        se = principal_errors(t, st, 0.0)
        ok = np.isfinite(se)
        if ok.sum() < max(8, sample.size // 2):
            continue
        k2 = 0.5 * (t[ok, 0] ** 2 + 2.0 * t[ok, 1] ** 2 + t[ok, 2] ** 2)
        trials.append((degree, u, stride, float(np.mean(se[ok] ** 2)), float(np.mean(k2))))
    return noise, kappa, trials


def _refit(mesh, h, kappa, trials, choice):
    """Fit every vertex with the candidate of the smallest expected error (module docstring)."""
    # noise-corrected RMS curvature: mean k^2 of the fit minus its variance (smallest patch)
    smallest = min(trials, key=lambda r: (r[1], -r[0]))
    kappa = math.sqrt(max(smallest[4] - smallest[3], 0.0))

    def bias(degree, u):  # B kappa^(p+1) (u h)^p, written without overflowing powers
        p = 2 if degree == 3 else 4
        return NOISE_BIAS[degree] * kappa * (kappa * u * h) ** p

    def expected(r):  # in units of 1 / h^2
        return r[3] * h * h + (bias(r[0], r[1]) * h) ** 2

    best = min(expected(r) for r in trials)  # then the cheapest patch nearly as good
    within = [r for r in trials if expected(r) <= NOISE_ERROR_SLACK**2 * best]
    degree, u, stride, _, _ = min(within, key=lambda r: (r[1], r[0]))
    tensor, k_error = _cover_fit(mesh, u * h, degree, stride, bias(degree, u))
    choice.update(degree=degree, radius=u, stride=stride, noisy=True)
    return tensor, k_error, choice


def _cover_fit(mesh, radius, degree, stride, bias):
    """Every vertex's tensor from its centre's fit (:func:`~.jet.height_fit_cover_kernel`)."""
    n = mesh.V.shape[0]
    adj = mesh.adj
    min_cos = math.cos(math.radians(CREASE_ANGLE_DEGREES))
    owner = cover_by_centres(mesh.normals, adj.vv_indptr, adj.vv_indices, min_cos)
    centres = np.flatnonzero(owner == np.arange(n))
    slot = np.searchsorted(centres, owner)  # owner's position among the centres
    order = np.argsort(slot, kind="stable")
    cover_indptr = np.zeros(centres.size + 1, np.int64)
    np.cumsum(np.bincount(slot, minlength=centres.size), out=cover_indptr[1:])
    tensor, stats = height_fit_cover_kernel(
        mesh.V, mesh.normals, adj.vv_indptr, adj.vv_indices, n, radius, min_cos, degree,
        stride, 0, centres, cover_indptr, order.astype(np.int64),
        max(1, min(centres.size, numba.get_num_threads())),
    )  # fmt: skip
    errors = principal_errors(tensor[centres], stats[centres], bias)
    return tensor, errors[slot]
