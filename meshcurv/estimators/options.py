"""The options of the estimators: names, default neighbourhoods and their checks.

What ``estimator=``, ``rings=``, ``radius=``, ``smooth_iterations=`` and ``neighbourhood=`` of
:func:`meshcurv.compute_curvatures` accept, and what each estimator uses when they are not given
(:func:`default_neighbourhood`); the numbers behind the defaults are in :mod:`meshcurv.config`.
"""

from __future__ import annotations

import math
import numbers

from ..config import (
    JET_HIGH_DEGREE_MAX_RINGS,
    MAX_RINGS,
    MAX_SMOOTH_ITERATIONS,
    RADIUS_SCALE,
    RING_SCALE_DIVISOR,
    SCALED_MIN_RINGS,
)

#: The estimator of ``compute_curvatures`` when none is named.
DEFAULT_ESTIMATOR = "jet"

#: The estimator names accepted by ``compute_curvatures(..., estimator=...)``.
ESTIMATORS = (
    "jet",
    "lsq",
    "normal_cycle",
    "edge_tensor",
    "edge_tensor_literal",
    "normal_covariance",
    "quadric",
)

#: Ring count used when neither ``rings`` nor ``radius`` is given, for the estimators whose
#: default neighbourhood is the same on every mesh.
DEFAULT_RINGS = {
    "lsq": 1,
    "quadric": 2,
    "jet": 3,
}

#: Estimators whose default neighbourhood grows with the mesh: the k-ring with
#: ``k = max(2, ceil(n ** 0.25 / RING_SCALE_DIVISOR))`` on a mesh of ``n`` vertices
#: (:func:`default_neighbourhood`).
SCALED_RING_ESTIMATORS = ("normal_cycle", "edge_tensor", "edge_tensor_literal")

#: Estimators whose default neighbourhood is a ball that grows with the mesh: radius
#: ``RADIUS_SCALE * h * n ** 0.25`` (``h`` the mean edge length; :func:`default_neighbourhood`).
SCALED_RADIUS_ESTIMATORS = ("normal_covariance",)

#: The edge-tensor estimators and their ``mode`` in :func:`.edge_tensor_patch_kernel`.
EDGE_MODES = {"normal_cycle": 0, "edge_tensor": 1, "edge_tensor_literal": 2}

#: Estimators whose ``k1, k2`` are unsigned magnitudes ``|k|`` (largest first).
UNSIGNED_ESTIMATORS = ("normal_covariance",)


def jet_degree(rings: int | None, radius: float | None, mean_edge: float = 0.0) -> int:
    """Degree of the jet's height polynomial for a neighbourhood: 4 for small ones, else 2.

    A patch of up to :data:`.JET_HIGH_DEGREE_MAX_RINGS` rings (or a ball of up to that many mean
    edge lengths ``mean_edge``) gets degree 4 (fewer terms where the patch has too few samples,
    see :data:`~meshcurv.config.JET_MIN_NEIGHBOURS`): on clean meshes its error
    falls as ``h^3``. Larger neighbourhoods are asked for to average noise, where the variance
    of the ten extra coefficients costs more than their bias saves (100k torus, 1% normal
    noise, 5 rings: RMS error 0.23 at degree 4, 0.086 at degree 2), so they get degree 2.

    >>> jet_degree(3, None), jet_degree(5, None), jet_degree(None, 2.0, 1.0)
    (4, 2, 4)
    """
    if radius is not None:
        small = mean_edge > 0.0 and radius <= JET_HIGH_DEGREE_MAX_RINGS * mean_edge
    else:
        small = rings is not None and rings <= JET_HIGH_DEGREE_MAX_RINGS
    return 4 if small else 2


def default_neighbourhood(
    estimator: str, n_vertices: int, mean_edge: float | None = None
) -> tuple[int | None, float | None]:
    r"""``(rings, radius)`` an estimator uses when neither is given, on a mesh of ``n_vertices``.

    Exactly one of the two is not None:

    * ``"jet"``, ``"quadric"``, ``"lsq"``: the fixed k-ring of :data:`.DEFAULT_RINGS`;
    * the edge tensors (:data:`.SCALED_RING_ESTIMATORS`): the k-ring with
      ``k = max(2, ceil(n^{1/4} / RING_SCALE_DIVISOR))``;
    * ``"normal_covariance"`` (:data:`.SCALED_RADIUS_ESTIMATORS`): the ball of radius
      ``RADIUS_SCALE * h * n^{1/4}``, ``h = mean_edge`` the mean edge length (the one ring
      where ``h`` is not a positive finite length).

    Why they grow: on irregular meshes (valence 4 and 8, jittered vertices) these estimators
    have an error of order one on a patch of fixed size in edges, whatever the resolution
    (the bound of Cohen-Steiner and Morvan 2003 for the normal cycle over a ball of radius
    ``r`` is ``O(h / r + r)``), so their patch must grow in edges while it shrinks in length:
    ``r ~ sqrt(h L)`` for a length ``L`` of the mesh. With ``L = h sqrt(n)`` (the side of a
    square of the mesh's area, up to a constant) that is ``r / h ~ n^{1/4}``. The constants are
    the measured best on 1k-5k-vertex meshes (``docs/accuracy.md``) whose 100k-vertex call stays
    within 2.3 times the jet's. A count of vertices, not a length, sets the rings, so the
    default is exactly the same for the mesh scaled, rotated or relabelled.

    The k-ring never has fewer than :data:`.SCALED_MIN_RINGS` = 2 rings: going from one ring to
    two at four times the vertices keeps the patch's size in length, which on regular
    (valence-6) meshes trades the one ring's small error for the larger bias of a two-ring patch
    of the same size (measured for ``"edge_tensor"`` on tori of 288 and 1152 vertices: 0.030 at
    one ring, 0.048 at two), so the error would grow at that step. From two rings on, every
    step of the rule shrinks the patch in length and the error falls.

    >>> default_neighbourhood("jet", 100_000)
    (3, None)
    >>> [default_neighbourhood("normal_cycle", n)[0] for n in (500, 10_000, 100_000, 10**6)]
    [2, 3, 4, 8]
    >>> default_neighbourhood("normal_covariance", 10_000, 0.01)
    (None, 0.025)
    """
    if estimator in DEFAULT_RINGS:
        return DEFAULT_RINGS[estimator], None
    size = max(int(n_vertices), 1) ** 0.25
    if estimator in SCALED_RING_ESTIMATORS:
        return max(SCALED_MIN_RINGS, math.ceil(size / RING_SCALE_DIVISOR)), None
    if estimator in SCALED_RADIUS_ESTIMATORS:
        if mean_edge is None or not (math.isfinite(mean_edge) and mean_edge > 0.0):
            return 1, None
        return None, RADIUS_SCALE * float(mean_edge) * size
    raise ValueError(f"estimator must be one of {ESTIMATORS}; got {estimator!r}")


def support_rings(
    estimator: str = DEFAULT_ESTIMATOR,
    rings: int | None = None,
    radius: float | None = None,
    smooth_iterations: int = 0,
    n_vertices: int | None = None,
) -> int | None:
    """How many rings around ``v`` hold every vertex whose position can change ``v``'s result.

    The halo a chunked computation needs so that ``k1, k2, dir1, dir2`` of its own vertices
    equal those of the whole mesh: with the vertices within ``support_rings(...)`` edges of the
    chunk (and the faces among them) the result is exact. None for a ``radius`` neighbourhood
    (its support is geometric: the ball of that radius, plus one ring for the normals).

    ===========================================  ===============================================
    estimator                                    support with ``rings = k`` (default ``k``)
    ===========================================  ===============================================
    ``jet``, ``quadric``, ``lsq``                ``k + 1``: the k-ring's positions, and the
                                                 vertex normals of the k-ring (each reads its
                                                 one-ring)
    ``normal_cycle``, ``edge_tensor[_literal]``  ``k``: edges at the ``(k - 1)``-ring and their
                                                 faces
    ``normal_covariance``                        ``k``: faces at the ``(k - 1)``-ring
    ===========================================  ===============================================

    ``smooth_iterations = s`` adds ``s`` (each step averages the one-ring's tensors).

    The default k-ring of the edge tensors grows with the mesh (:func:`default_neighbourhood`):
    without ``rings`` their support needs ``n_vertices``. The default of
    ``"normal_covariance"`` is a ball: None.

    >>> support_rings(), support_rings("lsq"), support_rings("normal_cycle", rings=2)
    (4, 2, 2)
    >>> support_rings("normal_cycle", n_vertices=100_000)
    4
    >>> support_rings("jet", radius=0.1) is None, support_rings("normal_covariance") is None
    (True, True)
    """
    estimator, rings, radius, smooth_iterations = check_estimator_options(
        estimator, rings, radius, smooth_iterations
    )
    if rings is None and radius is None:
        if estimator in SCALED_RING_ESTIMATORS and n_vertices is None:
            raise ValueError(
                f"the default k-ring of estimator={estimator!r} grows with the mesh; pass "
                "n_vertices= (the mesh's vertex count) or rings="
            )
        rings, radius = default_neighbourhood(estimator, n_vertices or 1, 1.0)
    if radius is not None:
        return None
    base = rings + 1 if estimator in ("jet", "quadric", "lsq") else rings
    return base + smooth_iterations


def check_estimator_options(estimator, rings, radius, smooth_iterations):
    """Validate the estimator keywords; return ``(estimator, rings, radius, smooth_iterations)``.

    ``rings`` is filled in from :data:`.DEFAULT_RINGS` when neither it nor ``radius`` is given
    and the estimator's default does not depend on the mesh; otherwise both stay None (see
    :func:`default_neighbourhood`). ``radius`` is returned as a float or None.
    """
    if not isinstance(estimator, str):
        raise TypeError(f"estimator must be a string, one of {ESTIMATORS}; got {estimator!r}")
    if estimator not in ESTIMATORS:
        raise ValueError(f"estimator must be one of {ESTIMATORS}; got {estimator!r}")
    if rings is not None and radius is not None:
        raise ValueError("give at most one of rings= and radius= (a k-ring or a ball)")
    if rings is not None:
        if isinstance(rings, bool) or not isinstance(rings, numbers.Integral):
            raise TypeError(f"rings must be a positive integer; got {rings!r}")
        rings = int(rings)
        if rings < 1:
            raise ValueError(f"rings must be >= 1; got {rings}")
        if rings > MAX_RINGS:  # a larger ring already covers any mesh; int64 could not hold it
            raise ValueError(f"rings must be at most {MAX_RINGS}; got {rings}")
    if radius is not None:
        if isinstance(radius, bool) or not isinstance(radius, numbers.Real):
            raise TypeError(f"radius must be a positive number (a length); got {radius!r}")
        radius = float(radius)
        if not (math.isfinite(radius) and radius > 0.0):
            raise ValueError(f"radius must be a positive finite length; got {radius}")
    if rings is None and radius is None and estimator in DEFAULT_RINGS:
        rings = DEFAULT_RINGS[estimator]
    if isinstance(smooth_iterations, bool) or not isinstance(smooth_iterations, numbers.Integral):
        raise TypeError(
            f"smooth_iterations must be a non-negative integer; got {smooth_iterations!r}"
        )
    smooth_iterations = int(smooth_iterations)
    if smooth_iterations < 0:
        raise ValueError(f"smooth_iterations must be >= 0; got {smooth_iterations}")
    if smooth_iterations > MAX_SMOOTH_ITERATIONS:  # each step is a pass over the mesh
        raise ValueError(
            f"smooth_iterations must be at most {MAX_SMOOTH_ITERATIONS}; got {smooth_iterations}"
        )
    return estimator, rings, radius, smooth_iterations


#: Values of the estimators' ``neighbourhood=`` option (how ``radius=`` is measured).
NEIGHBOURHOODS = ("euclidean", "geodesic")


def check_neighbourhood(neighbourhood, radius) -> str:
    """Validate ``neighbourhood=`` of the estimators; return it.

    ``"geodesic"`` only makes sense with ``radius=`` (a k-ring is the same either way).
    """
    if neighbourhood not in NEIGHBOURHOODS:
        raise ValueError(f"neighbourhood must be one of {NEIGHBOURHOODS}; got {neighbourhood!r}")
    if neighbourhood == "geodesic" and radius is None:
        raise ValueError(
            'neighbourhood="geodesic" measures radius= along the surface; give radius= too'
        )
    return neighbourhood
