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
                           :mod:`meshcurv.estimators.jet`)
``"quadric"``              the same with degree 2 over the 2-ring: libigl's
                           ``principal_curvature`` (:mod:`meshcurv.estimators.jet`)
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
(:data:`~meshcurv.config.CREASE_ANGLE_DEGREES`).
``docs/accuracy.md`` has the measurements. For noisy scans give more rings (``rings=5``): the
jet then uses degree 2, the lowest-variance fit (:func:`.jet_degree`).

Neighbourhoods (:mod:`meshcurv.estimators.neighbourhoods`)
----------------------------------------------------------
``rings=k`` uses the k-ring; ``radius=r`` the part of the mesh connected to ``v`` inside the
Euclidean ball of radius ``r`` (in the units of the vertices; scale it with the mesh). At most
one of them may be given; with neither, the estimator's default (:func:`.default_neighbourhood`):
a fixed ring count for the point fits (:data:`.DEFAULT_RINGS`: ``jet`` 3, ``quadric`` 2,
``lsq`` 1), and a neighbourhood that grows with the mesh for the estimators that do not
converge on a patch of fixed size in edges: ``normal_cycle`` and ``edge_tensor`` use the
Euclidean ball of radius ``0.28 h n^{1/4}`` for ``n`` vertices (``h`` the mean edge length:
3.0 h at 12,800 vertices, 5.0 h at 100k) and the 2-ring below 2,604 vertices (where that ball
would be under two edges), ``normal_covariance`` the ball of radius ``0.25 h n^{1/4}``,
``edge_tensor_literal`` the k-ring with ``k = max(2, ceil(n^{1/4} / 4.5))``. ``rings=1`` gives
their former one-ring. What "the k-ring" means per family:

* point fits (``jet``, ``quadric``, ``lsq``): the vertices of the closed k-ring;
* edge tensors: the edges with an endpoint in the closed ``(k - 1)``-ring (``k = 1``: the edges
  at ``v``), or, for a radius, the edges at the vertices in the ball, clipped at the ball;
* normal covariance: the faces with a corner in the closed ``(k - 1)``-ring, or in the ball.

Larger neighbourhoods average more samples (robust to noise) but blur detail smaller than the
neighbourhood (curvature varies inside it) -- see ``docs/estimators.md``.
:func:`.support_rings` says how far from ``v`` the positions that affect its result can be.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..config import CREASE_ANGLE_DEGREES
from ..stages.geometry import mean_edge_length_kernel
from ..stages.principal import principal_curvature_kernel
from .adaptive import adaptive_jet_tensors, fixed_jet_tensors
from .edge_tensors import (
    edge_bending_kernel,
    edge_tensor_patch_kernel,
    normal_cycle_tensor_kernel,
    normal_jump_tensor_kernel,
)
from .jet import height_fit_tensor_kernel
from .neighbourhoods import (
    ball_neighbourhood,
    edge_neighbourhood,
    face_neighbourhood,
    geodesic_ball_neighbourhood,
    ring_neighbourhood,
)
from .normal_covariance import normal_covariance_patch_kernel, normal_covariance_tensor_kernel
from .options import (
    DEFAULT_ESTIMATOR,
    DEFAULT_RINGS,
    EDGE_BALL_ESTIMATORS,
    EDGE_MODES,
    ESTIMATORS,
    NEIGHBOURHOODS,
    RADIUS_SCALES,
    SCALED_RADIUS_ESTIMATORS,
    SCALED_RING_ESTIMATORS,
    UNSIGNED_ESTIMATORS,
    check_estimator_options,
    check_neighbourhood,
    default_neighbourhood,
    jet_degree,
    support_rings,
)
from .smoothing import smooth_tensors
from .tensor import principal_to_tensor_kernel, tensor_principal_kernel

__all__ = [
    "DEFAULT_ESTIMATOR",
    "DEFAULT_RINGS",
    "EDGE_BALL_ESTIMATORS",
    "ESTIMATORS",
    "NEIGHBOURHOODS",
    "RADIUS_SCALES",
    "SCALED_RADIUS_ESTIMATORS",
    "SCALED_RING_ESTIMATORS",
    "UNSIGNED_ESTIMATORS",
    "check_estimator_options",
    "check_neighbourhood",
    "curvature_tensors",
    "default_neighbourhood",
    "fill_fit_fallbacks",
    "jet_degree",
    "principal_with_estimator",
    "support_rings",
]


def _vertex_neighbourhood(mesh, rings, radius, neighbourhood="euclidean"):
    """Closed k-ring or ball CSR ``(indptr, indices, inner_end)`` of every vertex."""
    adj = mesh.adj
    if radius is not None and neighbourhood == "geodesic":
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
    ``normals``); options must have passed :func:`.check_estimator_options`.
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
        )[0]  # fmt: skip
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
    adapt_to_noise: bool = True,
    details: dict | None = None,
):
    """``(k1, k2, dir1, dir2, fallback)`` of the chosen estimator on the API's stage cache.

    ``jet_degree`` (2, 3 or 4) fixes the degree of the jet's polynomial; None chooses it from
    the neighbourhood (:func:`.jet_degree`). The jet with neither ``rings``, ``radius`` nor
    ``jet_degree`` given adapts its patch to the noise it senses
    (:mod:`meshcurv.estimators.adaptive`) unless ``adapt_to_noise`` is False; ``details`` (a
    dict, if given) receives ``k_error`` (and ``choice``, when the choice was made). Jet
    vertices whose fit is not solvable get the fallback of :func:`.fill_fit_fallbacks` and stay
    flagged in ``fallback``.

    ``"lsq"`` with one ring and no smoothing calls
    :func:`~meshcurv.stages.principal.principal_curvature_kernel` exactly as the C++ module's fit
    (``MeshPipeline.principal``).
    """
    default_jet = estimator == "jet" and rings is None and radius is None and jet_degree is None
    adapt = adapt_to_noise and default_jet
    estimator, rings, radius, smooth_iterations = check_estimator_options(
        estimator, rings, radius, smooth_iterations
    )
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
    if adapt:
        tensor, k_error, choice = adaptive_jet_tensors(mesh, rings)
        if details is not None:
            details.update(k_error=k_error, choice=choice)
    elif default_jet:  # the same fit, without the choice
        tensor, k_error = fixed_jet_tensors(mesh, rings)
        if details is not None:
            details.update(k_error=k_error)
    else:
        tensor = curvature_tensors(mesh, estimator, rings, radius, neighbourhood, jet_degree)
    unsolved = None
    if estimator == "jet":
        unsolved = fill_fit_fallbacks(mesh, tensor)
    if smooth_iterations:
        tensor = smooth_tensors(
            tensor, mesh.normals, mesh.mixed_area, adj.vv_indptr, adj.vv_indices, smooth_iterations
        )
    k1, k2, dir1, dir2, fallback = tensor_principal_kernel(tensor, mesh.normals)
    if unsolved is not None:
        fallback |= unsolved
    return k1, k2, dir1, dir2, fallback


def fill_fit_fallbacks(mesh, tensor):
    """Give the jet's unsolvable vertices the best lower-order estimate that works, in place.

    A fit fails where the patch has too few usable neighbours: most often a vertex whose normal
    is more than the crease angle from all its neighbours' (a fold of a badly jittered mesh).
    Such a vertex (finite normal, NaN tensor) gets, in this order, the first that is finite:
    the quadric over its 2-ring without the crease test, then the one-ring normal-difference
    fit (``"lsq"``). Returns the ``(n,)`` mask of the vertices whose own fit failed (they keep
    the ``FIT_FALLBACK`` flag); NaN remains only where every fallback fails too.
    """
    normal_ok = np.isfinite(mesh.normals).all(axis=1)
    unsolved = ~np.isfinite(tensor).all(axis=1) & normal_ok
    todo = np.flatnonzero(unsolved)
    if todo.size == 0:
        return unsolved
    adj = mesh.adj
    quadric, _ = height_fit_tensor_kernel(
        mesh.V, mesh.normals, adj.vv_indptr, adj.vv_indices, 2, 0.0, -2.0, 2, 1, 1, 1, 0,
        todo.astype(np.int64),
    )  # fmt: skip
    tensor[todo] = quadric
    todo = todo[~np.isfinite(quadric).all(axis=1)]
    if todo.size:
        k1, k2, dir1, _, _ = mesh.principal()
        lsq = principal_to_tensor_kernel(k1, k2, dir1, mesh.normals)
        tensor[todo] = lsq[todo]
    return unsolved
