"""The options of the estimators: names, default neighbourhoods and their checks.

What ``estimator=``, ``rings=``, ``radius=``, ``smooth_iterations=`` and ``neighbourhood=`` of
:func:`meshcurv.compute_curvatures` accept, and what each estimator uses when they are not given
(:func:`default_neighbourhood`); the numbers behind the defaults are in :mod:`meshcurv.config`.
"""

from __future__ import annotations

import math
import numbers

from ..config import (
    EDGE_MIN_BALL,
    EDGE_RADIUS_SCALE,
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

#: Estimators whose default neighbourhood is a k-ring that grows with the mesh: the k-ring with
#: ``k = max(2, ceil(n ** 0.25 / RING_SCALE_DIVISOR))`` on a mesh of ``n`` vertices
#: (:func:`default_neighbourhood`).
SCALED_RING_ESTIMATORS = ("edge_tensor_literal",)

#: Estimators whose default neighbourhood is a ball that grows with the mesh, and the constant
#: ``c`` of its radius ``c * h * n ** 0.25`` (``h`` the mean edge length;
#: :func:`default_neighbourhood`).
RADIUS_SCALES = {
    "normal_cycle": EDGE_RADIUS_SCALE,
    "edge_tensor": EDGE_RADIUS_SCALE,
    "normal_covariance": RADIUS_SCALE,
}

#: Estimators whose default neighbourhood is a ball that grows with the mesh
#: (:data:`RADIUS_SCALES`).
SCALED_RADIUS_ESTIMATORS = tuple(RADIUS_SCALES)

#: Estimators whose default is the :data:`~meshcurv.config.SCALED_MIN_RINGS`-ring on small
#: meshes and the ball beyond (:data:`~meshcurv.config.EDGE_MIN_BALL`).
EDGE_BALL_ESTIMATORS = ("normal_cycle", "edge_tensor")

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
    * ``"normal_cycle"``, ``"edge_tensor"`` and ``"normal_covariance"``
      (:data:`.SCALED_RADIUS_ESTIMATORS`): the Euclidean ball of radius ``c h n^{1/4}``,
      ``h = mean_edge`` the mean edge length, ``c`` from :data:`.RADIUS_SCALES` (0.28 for the
      edge tensors, :data:`~meshcurv.config.EDGE_RADIUS_SCALE`; 0.25 for the normal covariance);
      where ``h`` is not a positive finite length (or not given), the one ring for the normal
      covariance and the 2-ring for the edge tensors. The edge tensors use the 2-ring also while
      ``c n^{1/4}`` is below :data:`~meshcurv.config.EDGE_MIN_BALL` = 2 (``n < 2,603``);
    * ``"edge_tensor_literal"`` (:data:`.SCALED_RING_ESTIMATORS`): the k-ring with
      ``k = max(2, ceil(n^{1/4} / RING_SCALE_DIVISOR))``.

    Why they grow: on irregular meshes (valence 4 and 8, jittered vertices) these estimators
    have an error of order one on a patch of fixed size in edges, whatever the resolution
    (the bound of Cohen-Steiner and Morvan 2003, "Restricted Delaunay triangulations and normal
    cycle", for the normal cycle over a ball of radius ``r`` is ``O(h / r + r)``), so their
    patch must grow in edges while it shrinks in length: ``r ~ sqrt(h L)`` for a length ``L``
    of the mesh. With ``L = h sqrt(n)`` (the side of a square of the mesh's area, up to a
    constant) that is ``r / h ~ n^{1/4}``. The radius is a multiple of the mean edge length
    set by a count of vertices, so the default scales with the mesh and is the same for the
    mesh rotated or relabelled.

    Why a ball for the edge tensors: on the alternating-diagonal torus (valence 4 and 8) the
    k-ring is not round, and no ring count reaches 5% at 12,800 vertices (the best, 5 and 6
    rings, 6.5% for ``"normal_cycle"`` and 8.4% for ``"edge_tensor"``); the ball of ``3.0 h``
    gives 2.4-2.6%, and 1.3-1.6% at 51,200 vertices (``4.2 h``). Its cost: on meshes where a
    small ring is already accurate (regular grids, the icosphere-based ellipsoid, whose
    curvature varies 27-fold) the ball is larger in length than they need, and their error
    falls more slowly than with rings (``docs/accuracy.md``); and at 100k vertices the ball of
    5.0 h holds more edges than the 4-ring, so the call took 2.8-3.6 times as long (one thread).

    Never fewer than :data:`.SCALED_MIN_RINGS` = 2 rings: going from one ring to two at four
    times the vertices keeps the patch's size in length, which on regular (valence-6) meshes
    trades the one ring's small error for the larger bias of a two-ring patch of the same size
    (measured for ``"edge_tensor"`` on tori of 288 and 1152 vertices: 0.030 at one ring, 0.048
    at two), so the error would grow at that step.

    >>> default_neighbourhood("jet", 100_000)
    (3, None)
    >>> [round(default_neighbourhood("normal_cycle", n, 1.0)[1], 2) for n in (12_800, 100_000)]
    [2.98, 4.98]
    >>> [default_neighbourhood("edge_tensor_literal", n)[0] for n in (500, 10_000, 10**6)]
    [2, 3, 8]
    >>> default_neighbourhood("normal_covariance", 10_000, 0.01)
    (None, 0.025)
    >>> default_neighbourhood("edge_tensor", 2_000, 1.0)  # a small mesh: the 2-ring
    (2, None)
    >>> default_neighbourhood("edge_tensor", 10_000)  # no length known
    (2, None)
    """
    if estimator in DEFAULT_RINGS:
        return DEFAULT_RINGS[estimator], None
    size = max(int(n_vertices), 1) ** 0.25
    if estimator in SCALED_RING_ESTIMATORS:
        return max(SCALED_MIN_RINGS, math.ceil(size / RING_SCALE_DIVISOR)), None
    if estimator in RADIUS_SCALES:
        ratio = RADIUS_SCALES[estimator] * size  # the radius in mean edge lengths
        small = estimator in EDGE_BALL_ESTIMATORS and ratio < EDGE_MIN_BALL
        if small or mean_edge is None or not (math.isfinite(mean_edge) and mean_edge > 0.0):
            return (SCALED_MIN_RINGS if estimator in EDGE_BALL_ESTIMATORS else 1), None
        return None, ratio * float(mean_edge)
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

    The default neighbourhoods of the edge tensors grow with the mesh
    (:func:`default_neighbourhood`): without ``rings`` their support needs ``n_vertices``; it is
    None where the default is a ball (``"normal_cycle"`` and ``"edge_tensor"`` from 2,603
    vertices on, ``"normal_covariance"`` always).

    >>> support_rings(), support_rings("lsq"), support_rings("normal_cycle", rings=2)
    (4, 2, 2)
    >>> support_rings("edge_tensor_literal", n_vertices=100_000)
    4
    >>> support_rings("normal_cycle", n_vertices=1_000)
    2
    >>> support_rings("edge_tensor", n_vertices=100_000) is None
    True
    >>> support_rings("jet", radius=0.1) is None, support_rings("normal_covariance") is None
    (True, True)
    """
    estimator, rings, radius, smooth_iterations = check_estimator_options(
        estimator, rings, radius, smooth_iterations
    )
    if rings is None and radius is None:
        if estimator in SCALED_RING_ESTIMATORS + EDGE_BALL_ESTIMATORS and n_vertices is None:
            raise ValueError(
                f"the default neighbourhood of estimator={estimator!r} grows with the mesh; "
                "pass n_vertices= (the mesh's vertex count) or rings="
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
