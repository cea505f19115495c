r"""Choose how principal curvatures are estimated: one name per family of curvature tensors.

Every estimator produces, at each vertex ``v``, a symmetric 2x2 *curvature tensor* in the
tangent frame ``(t1, t2)`` of the vertex normal (:func:`meshcurv.stages.normals.tangent_frame`); its
eigenvalues are ``k1 >= k2`` and its eigenvectors, mapped to 3D as ``cos(phi) t1 + sin(phi) t2``,
the directions ``dir1`` and ``dir2 = n x dir1``. Optionally the tensors are smoothed over the
one-ring first (:mod:`meshcurv.estimators.smoothing`).

=========================  =================================================================
``estimator``              tensor (module)
=========================  =================================================================
``"jet"`` (default)        curvature of a least-squares polynomial height function of degree
                           up to 4 over the 3-ring (Cazals and Pouget 2005;
                           :mod:`meshcurv.estimators.quadric`)
``"quadric"``              the same with degree 2 over the 2-ring: libigl's
                           ``principal_curvature`` (:mod:`meshcurv.estimators.quadric`)
``"lsq"``                  least-squares fit of ``dn = S dp`` to the neighbours' normals: the
                           method of the C++ module (btm-framework
                           ``include/mesh/curvature.h``), the teaching path
                           (:mod:`meshcurv.stages.principal`)
``"normal_cycle"``         ``sum beta(e) |e ∩ B| e e^T / |B|``, eigenvalues swapped
                           (Cohen-Steiner and Morvan 2003; :mod:`meshcurv.estimators.edge_tensors`)
``"edge_tensor"``          ``sum |e ∩ B| sym(dn_e ⊗ d_e) / |B|``: normal jump across the edge
                           (:mod:`meshcurv.estimators.edge_tensors`)
``"edge_tensor_literal"``  the same with the edge direction ``t_e`` in place of ``d_e``, as
                           the theory article writes it; does not converge (teaching only)
``"normal_covariance"``    area-weighted covariance of face normals: ``|k|`` magnitudes and
                           directions, **unsigned** (:mod:`meshcurv.estimators.normal_covariance`)
=========================  =================================================================

Why the jet is the default: on clean meshes its error falls as ``h^3`` or faster (``h`` the
edge length) on regular, jittered, alternating-diagonal and geodesic meshes alike, where the
one-ring normal-difference fit (``"lsq"``) stays at a few percent on irregular meshes (the O(h)
error of vertex normals enters an O(h) signal) and the quadric falls only about as ``h^1.5`` on
irregular meshes; it reads only positions, so a vertex whose patch is planar gets the zero of
the plane (to rounding), and its patch never crosses a crease
(:data:`~meshcurv.estimators.quadric.CREASE_ANGLE_DEGREES`).
``docs/accuracy.md`` has the measurements. For noisy scans give more rings (``rings=5``): the
jet then uses degree 2, the lowest-variance fit (:func:`jet_degree`).

Neighbourhoods (:mod:`meshcurv.estimators.neighbourhoods`)
---------------------------------------------------------
``rings=k`` uses the k-ring; ``radius=r`` the part of the mesh connected to ``v`` inside the
Euclidean ball of radius ``r`` (in the units of the vertices; scale it with the mesh). At most
one of them may be given; with neither, the estimator's default (:func:`default_neighbourhood`):
a fixed ring count for the point fits (:data:`DEFAULT_RINGS`: ``jet`` 3, ``quadric`` 2,
``lsq`` 1), and a neighbourhood that grows with the mesh for the estimators that do not
converge on a patch of fixed size in edges: the edge tensors use the k-ring with
``k = max(2, ceil(n^{1/4} / 4.5))`` for ``n`` vertices (2 rings up to about 6,500 vertices,
4 at 100k), ``normal_covariance`` the ball of radius ``0.25 h n^{1/4}`` (``h`` the mean edge
length). ``rings=1`` gives their former one-ring. What "the k-ring" means per family:

* point fits (``jet``, ``quadric``, ``lsq``): the vertices of the closed k-ring;
* edge tensors: the edges with an endpoint in the closed ``(k - 1)``-ring (``k = 1``: the edges
  at ``v``), or, for a radius, the edges at the vertices in the ball, clipped at the ball;
* normal covariance: the faces with a corner in the closed ``(k - 1)``-ring, or in the ball.

Larger neighbourhoods average more samples (robust to noise) but blur detail smaller than the
neighbourhood (curvature varies inside it) -- see ``docs/estimators.md``.
:func:`support_rings` says how far from ``v`` the positions that affect its result can be.
"""

from __future__ import annotations

import math
import numbers

import numba
import numpy as np

from .._jit import empty_bools, empty_floats, empty_vectors, parallel_kernel, prange
from ..stages.geometry import mean_edge_length_kernel
from ..stages.normals import tangent_frame
from ..stages.principal import principal_curvature_kernel, symmetric_eigen_2x2
from .edge_tensors import (
    edge_bending_kernel,
    edge_tensor_patch_kernel,
    normal_cycle_tensor_kernel,
    normal_jump_tensor_kernel,
)
from .neighbourhoods import (
    ball_neighbourhood,
    edge_neighbourhood,
    face_neighbourhood,
    ring_neighbourhood,
)
from .normal_covariance import normal_covariance_patch_kernel, normal_covariance_tensor_kernel
from .quadric import CREASE_ANGLE_DEGREES, height_fit_tensor_kernel
from .smoothing import smooth_tensors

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

#: ``k = ceil(n ** 0.25 / RING_SCALE_DIVISOR)``: 2 rings up to 6.5k vertices, 4 at 100k, 8 at 1M.
RING_SCALE_DIVISOR = 4.5

#: Fewest rings of a default that grows with the mesh (see :func:`default_neighbourhood`).
SCALED_MIN_RINGS = 2

#: Estimators whose default neighbourhood is a ball that grows with the mesh: radius
#: ``RADIUS_SCALE * h * n ** 0.25`` (``h`` the mean edge length; :func:`default_neighbourhood`).
SCALED_RADIUS_ESTIMATORS = ("normal_covariance",)

#: ``radius = RADIUS_SCALE * h * n ** 0.25``: 1.5 h at 1k vertices, 4.4 h at 100k.
RADIUS_SCALE = 0.25

#: Largest accepted ``rings`` (Numba's int64 holds it; a ring that wide covers any mesh).
MAX_RINGS = 2**31 - 1

#: Largest accepted ``smooth_iterations`` (each step is one pass over the mesh; far more than
#: that are diffusion to a constant tensor).
MAX_SMOOTH_ITERATIONS = 10_000

#: Largest ring count (or radius in mean edge lengths) for which the jet uses degree 4.
JET_HIGH_DEGREE_MAX_RINGS = 3

#: The edge-tensor estimators and their ``mode`` in :func:`edge_tensor_patch_kernel`.
EDGE_MODES = {"normal_cycle": 0, "edge_tensor": 1, "edge_tensor_literal": 2}

#: Estimators whose ``k1, k2`` are unsigned magnitudes ``|k|`` (largest first).
UNSIGNED_ESTIMATORS = ("normal_covariance",)


def jet_degree(rings: int | None, radius: float | None, mean_edge: float = 0.0) -> int:
    """Degree of the jet's height polynomial for a neighbourhood: 4 for small ones, else 2.

    A patch of up to :data:`JET_HIGH_DEGREE_MAX_RINGS` rings (or a ball of up to that many mean
    edge lengths ``mean_edge``) gets degree 4 (fewer terms where the patch has too few samples,
    see :data:`~meshcurv.estimators.quadric.JET_MIN_NEIGHBOURS`): on clean meshes its error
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

    * ``"jet"``, ``"quadric"``, ``"lsq"``: the fixed k-ring of :data:`DEFAULT_RINGS`;
    * the edge tensors (:data:`SCALED_RING_ESTIMATORS`): the k-ring with
      ``k = max(2, ceil(n^{1/4} / RING_SCALE_DIVISOR))``;
    * ``"normal_covariance"`` (:data:`SCALED_RADIUS_ESTIMATORS`): the ball of radius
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

    The k-ring never has fewer than :data:`SCALED_MIN_RINGS` = 2 rings: going from one ring to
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

    =========================================  =================================================
    estimator                                  support with ``rings = k`` (default ``k``)
    =========================================  =================================================
    ``jet``, ``quadric``, ``lsq``              ``k + 1``: the k-ring's positions, and the vertex
                                               normals of the k-ring (each reads its one-ring)
    ``normal_cycle``, ``edge_tensor[_literal]``  ``k``: edges at the ``(k - 1)``-ring and their
                                               faces
    ``normal_covariance``                      ``k``: faces at the ``(k - 1)``-ring
    =========================================  =================================================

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

    ``rings`` is filled in from :data:`DEFAULT_RINGS` when neither it nor ``radius`` is given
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


@parallel_kernel
def tensor_principal_kernel(tensor, normals):
    """Eigen-decompose the per-vertex 2x2 tensors into ``k1 >= k2`` and unit 3D directions.

    Parameters
    ----------
    tensor : (n, 3) float64
        ``(s11, s12, s22)`` in the frame ``(t1, t2)`` of each vertex normal.
    normals : (n, 3) float64

    Returns
    -------
    k1, k2 : (n,) float64
        NaN where the tensor is undefined.
    dir1, dir2 : (n, 3) float64
        ``dir1 = cos(phi) t1 + sin(phi) t2``, ``dir2 = n x dir1``; the frame ``t1, t2`` where
        the tensor is undefined, NaN where the normal is.
    fallback : (n,) bool
        The tensor is undefined.
    """
    n = normals.shape[0]
    k1 = empty_floats(n)
    k2 = empty_floats(n)
    dir1 = empty_vectors(n)
    dir2 = empty_vectors(n)
    fallback = empty_bools(n)
    for v in prange(n):
        fallback[v] = False
        nx, ny, nz = normals[v, 0], normals[v, 1], normals[v, 2]
        if not (math.isfinite(nx) and math.isfinite(ny) and math.isfinite(nz)):
            k1[v] = np.nan
            k2[v] = np.nan
            dir1[v, :] = np.nan
            dir2[v, :] = np.nan
            fallback[v] = True
            continue
        t1x, t1y, t1z, t2x, t2y, t2z = tangent_frame(nx, ny, nz)
        s11, s12, s22 = tensor[v, 0], tensor[v, 1], tensor[v, 2]
        if not (math.isfinite(s11) and math.isfinite(s12) and math.isfinite(s22)):
            k1[v] = np.nan
            k2[v] = np.nan
            dir1[v, 0], dir1[v, 1], dir1[v, 2] = t1x, t1y, t1z
            dir2[v, 0], dir2[v, 1], dir2[v, 2] = t2x, t2y, t2z
            fallback[v] = True
            continue
        kmax, kmin, phi = symmetric_eigen_2x2(s11, s12, s22)
        k1[v] = kmax
        k2[v] = kmin
        cs = math.cos(phi)
        sn = math.sin(phi)
        d1x = cs * t1x + sn * t2x
        d1y = cs * t1y + sn * t2y
        d1z = cs * t1z + sn * t2z
        dir1[v, 0], dir1[v, 1], dir1[v, 2] = d1x, d1y, d1z
        dir2[v, 0] = ny * d1z - nz * d1y
        dir2[v, 1] = nz * d1x - nx * d1z
        dir2[v, 2] = nx * d1y - ny * d1x
    return k1, k2, dir1, dir2, fallback


@parallel_kernel
def principal_to_tensor_kernel(k1, k2, dir1, normals):
    """``k1 d1 d1^T + k2 d2 d2^T`` as ``(s11, s12, s22)`` in each vertex's frame (NaN kept)."""
    n = normals.shape[0]
    tensor = np.empty((n, 3))
    for v in prange(n):
        nx, ny, nz = normals[v, 0], normals[v, 1], normals[v, 2]
        if not (math.isfinite(nx) and math.isfinite(k1[v]) and math.isfinite(k2[v])):
            tensor[v, :] = np.nan
            continue
        t1x, t1y, t1z, t2x, t2y, t2z = tangent_frame(nx, ny, nz)
        cs = dir1[v, 0] * t1x + dir1[v, 1] * t1y + dir1[v, 2] * t1z
        sn = dir1[v, 0] * t2x + dir1[v, 1] * t2y + dir1[v, 2] * t2z
        tensor[v, 0] = k1[v] * cs * cs + k2[v] * sn * sn
        tensor[v, 1] = (k1[v] - k2[v]) * cs * sn
        tensor[v, 2] = k1[v] * sn * sn + k2[v] * cs * cs
    return tensor


def _vertex_neighbourhood(mesh, rings, radius, neighbourhood="euclidean"):
    """Closed k-ring or ball CSR ``(indptr, indices, inner_end)`` of every vertex."""
    adj = mesh.adj
    if radius is not None and neighbourhood == "geodesic":
        from ..applications.geodesic import geodesic_ball_neighbourhood

        indptr, indices, _ = geodesic_ball_neighbourhood(
            mesh.V, mesh.F, adj.vf_indptr, adj.vf_indices, radius
        )
        return indptr, indices, indptr[1:].copy()
    if radius is not None:
        indptr, indices = ball_neighbourhood(mesh.V, adj.vv_indptr, adj.vv_indices, radius)
        return indptr, indices, indptr[1:].copy()
    return ring_neighbourhood(adj.vv_indptr, adj.vv_indices, rings)


def curvature_tensors(
    mesh,
    estimator: str,
    rings: int | None,
    radius: float | None,
    neighbourhood="euclidean",
    degree: int | None = None,
):
    """Per-vertex curvature tensors ``(n, 3)`` of one estimator on a validated mesh.

    ``mesh`` is the API's stage cache (attributes ``V``, ``F``, ``adj``, ``geometry``,
    ``normals``); options must have passed :func:`check_estimator_options`.
    """
    adj = mesh.adj
    normals = mesh.normals
    geodesic = neighbourhood == "geodesic"
    if estimator in ("quadric", "jet"):  # positions and vertex normals only
        if geodesic:
            raise ValueError(
                f'neighbourhood="geodesic" is not available for estimator={estimator!r} (its '
                'patch grows inside the kernel); use it with "lsq", "normal_cycle", '
                '"edge_tensor" or "normal_covariance"'
            )
        if estimator == "quadric":
            degree = 2
        elif degree is None:
            h = 0.0
            if radius is not None:
                h = float(mean_edge_length_kernel(mesh.V, adj.vv_indptr, adj.vv_indices))
            degree = jet_degree(rings, radius, h)
        return height_fit_tensor_kernel(
            mesh.V, normals, adj.vv_indptr, adj.vv_indices,
            mesh.V.shape[0] if radius is not None else rings,
            0.0 if radius is None else radius,
            math.cos(math.radians(CREASE_ANGLE_DEGREES)),
            degree,
            max(1, min(mesh.V.shape[0], numba.get_num_threads())),
        )  # fmt: skip
    if estimator in EDGE_MODES and not geodesic:
        g = mesh.geometry
        beta, jump, edge_area = edge_bending_kernel(
            mesh.V, mesh.F, g.normals, g.areas, g.degenerate, adj.edges, adj.edge_faces,
            adj.edge_face_count,
        )  # fmt: skip
        return edge_tensor_patch_kernel(
            mesh.V, normals, adj.edges, beta, jump, edge_area, adj.vv_indptr, adj.vv_indices,
            adj.vv_edge, 1 if rings is None else rings, 0.0 if radius is None else radius,
            EDGE_MODES[estimator],
            max(1, min(mesh.V.shape[0], numba.get_num_threads())),
        )  # fmt: skip
    if estimator == "normal_covariance" and not geodesic:
        g = mesh.geometry
        return normal_covariance_patch_kernel(
            mesh.V, mesh.F, g.normals, g.areas, g.degenerate, normals, adj.vv_indptr,
            adj.vv_indices, adj.vf_indptr, adj.vf_indices, 1 if rings is None else rings,
            0.0 if radius is None else radius,
            max(1, min(mesh.V.shape[0], numba.get_num_threads())),
        )  # fmt: skip
    nb_indptr, nb_indices, inner_end = _vertex_neighbourhood(mesh, rings, radius, neighbourhood)
    if estimator == "lsq":
        k1, k2, dir1, _, _ = principal_curvature_kernel(
            mesh.V, normals, mesh.fit_normals, nb_indptr, nb_indices, 0.0
        )
        return principal_to_tensor_kernel(k1, k2, dir1, normals)
    g = mesh.geometry  # face normals, areas, degenerate faces
    if estimator == "normal_covariance":
        nf_indptr, nf_indices = face_neighbourhood(
            adj.vf_indptr, adj.vf_indices, mesh.F.shape[0], nb_indptr, nb_indices, inner_end
        )
        return normal_covariance_tensor_kernel(
            mesh.V, mesh.F, g.normals, g.areas, g.degenerate, normals, nf_indptr, nf_indices
        )
    # edge tensors over a geodesic ball: the edges at the ball's vertices, clipped at the radius
    beta, jump, edge_area = edge_bending_kernel(
        mesh.V, mesh.F, g.normals, g.areas, g.degenerate, adj.edges, adj.edge_faces,
        adj.edge_face_count,
    )  # fmt: skip
    ne = edge_neighbourhood(
        mesh.V, adj.vv_indptr, adj.vv_indices, adj.vv_edge, adj.edges,
        nb_indptr, nb_indices, inner_end, radius,
    )  # fmt: skip
    if estimator == "normal_cycle":
        return normal_cycle_tensor_kernel(mesh.V, normals, adj.edges, beta, edge_area, *ne)
    literal = estimator == "edge_tensor_literal"
    return normal_jump_tensor_kernel(mesh.V, normals, adj.edges, jump, edge_area, *ne, literal)


def principal_with_estimator(
    mesh,
    estimator: str = DEFAULT_ESTIMATOR,
    rings: int | None = None,
    radius: float | None = None,
    smooth_iterations: int = 0,
    neighbourhood: str = "euclidean",
    jet_degree: int | None = None,
):
    """``(k1, k2, dir1, dir2, fallback)`` of the chosen estimator on the API's stage cache.

    ``jet_degree`` (2, 3 or 4) fixes the degree of the jet's polynomial; None chooses it from
    the neighbourhood (:func:`jet_degree`).

    ``"lsq"`` with one ring and no smoothing calls :func:`principal_curvature_kernel` exactly as
    the C++ module's fit (``MeshPipeline.principal``).
    """
    estimator, rings, radius, smooth_iterations = check_estimator_options(
        estimator, rings, radius, smooth_iterations
    )
    from ..applications.geodesic import check_neighbourhood

    check_neighbourhood(neighbourhood, radius)  # "geodesic" needs an explicit radius
    if rings is None and radius is None:  # a default that grows with the mesh
        n = mesh.V.shape[0]
        h = mesh.mean_edge_length if estimator in SCALED_RADIUS_ESTIMATORS else None
        rings, radius = default_neighbourhood(estimator, n, h)
    if rings is not None:  # a ring wider than the mesh is the whole component: stop growing there
        rings = min(rings, max(1, mesh.V.shape[0]))
    if jet_degree is not None and (
        isinstance(jet_degree, bool)
        or not isinstance(jet_degree, int)
        or jet_degree not in (2, 3, 4)
    ):
        raise ValueError(f"jet_degree must be 2, 3, 4 or None; got {jet_degree!r}")
    adj = mesh.adj
    if estimator == "lsq" and rings == 1 and radius is None and smooth_iterations == 0:
        return mesh.principal()
    tensor = curvature_tensors(mesh, estimator, rings, radius, neighbourhood, jet_degree)
    if smooth_iterations:
        tensor = smooth_tensors(
            tensor, mesh.normals, mesh.mixed_area, adj.vv_indptr, adj.vv_indices, smooth_iterations
        )
    return tensor_principal_kernel(tensor, mesh.normals)


def estimate_principal(vertices, faces, **options):
    """Deprecated name of :func:`meshcurv.principal_curvatures` (same keywords, same values).

    Examples
    --------
    >>> import warnings
    >>> from meshcurv.reference.meshes import icosphere
    >>> s = icosphere(3, radius=2.0)
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore", DeprecationWarning)
    ...     k1, k2, d1, d2 = estimate_principal(s.vertices, s.faces, estimator="normal_cycle")
    >>> round(float(k1.mean()), 1), round(float(k2.mean()), 1)
    (0.5, 0.5)
    """
    import warnings

    from ..api import principal_curvatures

    warnings.warn(
        "meshcurv.estimate_principal is deprecated; use meshcurv.principal_curvatures",
        DeprecationWarning,
        stacklevel=2,
    )
    return principal_curvatures(vertices, faces, **options)
