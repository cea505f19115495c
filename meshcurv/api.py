"""The public API: :func:`meshcurv.compute_curvatures`, its result type and one function per stage.

This is the only module that converts and validates input. Every function takes ``vertices``
``(n, 3)`` and ``faces`` ``(m, 3)`` (any real / integer dtype, any memory layout; computed in
float64 / int64) and never modifies them. Pass ``adjacency=build_adjacency(faces, n)`` to reuse
the connectivity across many position sets of the same mesh.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING

import numpy as np

from . import estimators as _estimators
from ._jit import threads_for
from ._validate import check_faces, check_mesh, check_vertices
from .config import DEFAULT_FLAT_TOLERANCE
from .mesh import flags as _flags
from .mesh.adjacency import MeshAdjacency, adjacency_from_checked_faces
from .mesh.orientation import orient_faces, warn_about_orientation
from .mesh.topology import face_status_kernel
from .results import Curvatures, FaceGeometry
from .stages.geometry import face_geometry_kernel, mean_edge_length_kernel
from .stages.pipeline import MeshPipeline

if TYPE_CHECKING:
    import scipy.sparse


def compute_curvatures(
    vertices,
    faces=None,
    *,
    principal: bool = True,
    normal_weighting: str = "angle",
    fit_normal_weighting: str = "max",
    adjacency: MeshAdjacency | None = None,
    flat_tolerance: float = DEFAULT_FLAT_TOLERANCE,
    estimator: str = "jet",
    rings: int | None = None,
    radius: float | None = None,
    smooth_iterations: int = 0,
    neighbourhood: str = "euclidean",
    jet_degree: int | None = None,
    adapt_to_noise: bool = True,
) -> Curvatures:
    """Compute every per-vertex curvature quantity of a triangle mesh.

    The pipeline: adjacency (CSR) -> face normals, areas, angles, cotangents -> vertex normals,
    mixed areas, angle sums -> Gaussian curvature (angle defect / mixed area) -> mean curvature
    (cotangent Laplacian) -> principal curvatures and directions (``estimator``: by default a
    polynomial jet fit; ``"lsq"`` is the C++ module's normal-difference least squares). Each
    stage is one Numba kernel; see the stage modules for the formulas.

    Parameters
    ----------
    vertices : (n, 3) array_like of float, or a mesh object
        Vertex positions. With ``faces`` and ``adjacency`` both None, a mesh object of another
        library instead (trimesh, meshio, pyvista PolyData, ...; see
        :func:`meshcurv.io.mesh_arrays`), read without importing that library.
    faces : (m, 3) array_like of int
        Triangles, counter-clockwise seen from outside for outward normals and ``H > 0`` on a
        sphere. May be None when ``adjacency`` is given or ``vertices`` is a mesh object.
    principal : bool, default True
        Also compute ``k1, k2, dir1, dir2`` (the most expensive stage). With False those fields
        are None.
    normal_weighting : {"angle", "area", "uniform", "max"}, default "angle"
        Weights of the face normals in the vertex normals (``normals``, the sign of ``H``, the
        tangent frames of the fit).
    fit_normal_weighting : {"max", "angle", "area", "uniform"}, default "max"
        The normal field whose differences the ``"lsq"`` fit uses (Max's weights are exact on
        spheres; see :mod:`meshcurv.stages.principal`); the other estimators do not use it.
    adjacency : MeshAdjacency, optional
        Connectivity from :func:`meshcurv.build_adjacency`, reused instead of rebuilt.
    flat_tolerance : float, default 0.01
        For ``shape_class``: ``|k| * mean_edge_length`` at or below which a curvature is zero.
    estimator : str, default "jet"
        How ``k1, k2, dir1, dir2`` are estimated: one of :data:`.ESTIMATORS`:
        ``"jet"`` (polynomial height fit over the 3-ring, degree 4; exact zeros on planar
        patches, never across a crease), ``"quadric"`` (libigl's fit), ``"lsq"`` (the C++
        module's normal-difference least squares over the one-ring), ``"normal_cycle"``,
        ``"edge_tensor"``, ``"edge_tensor_literal"``, ``"normal_covariance"`` (unsigned
        magnitudes); see :mod:`meshcurv.estimators`.
    rings : int, optional
        Neighbourhood of the estimator as a k-ring (default: the estimator's own: 3 for
        ``"jet"``, 2 for ``"quadric"``, 1 for ``"lsq"``; for ``"normal_cycle"``,
        ``"edge_tensor"`` and ``"normal_covariance"`` a Euclidean ball of radius
        ``c h n^{1/4}`` (``h`` the mean edge length, ``n`` the vertex count; the edge tensors use
        the 2-ring below 2,604 vertices) and for ``"edge_tensor_literal"`` a k-ring, both
        growing with the mesh, :func:`.default_neighbourhood`). For noisy scans ``rings=5``.
    radius : float, optional
        Neighbourhood as a Euclidean ball of this radius instead (a length, like ``vertices``).
    smooth_iterations : int, default 0
        Steps of one-ring smoothing of the curvature tensors (:mod:`meshcurv.estimators.smoothing`).
    neighbourhood : {"euclidean", "geodesic"}, default "euclidean"
        How ``radius`` is measured; ``"geodesic"``: the geodesic ball
        (:func:`meshcurv.applications.geodesic.geodesic_ball`), for the estimators ``"lsq"``,
        ``"normal_cycle"``, ``"edge_tensor"`` and ``"normal_covariance"``.
    jet_degree : {2, 3, 4}, optional
        Degree of the ``"jet"`` estimator's height polynomial (default: 4 up to three rings or
        a radius of three mean edge lengths, else 2; :func:`.jet_degree`).
    adapt_to_noise : bool, default True
        With ``estimator="jet"`` and neither ``rings``, ``radius`` nor ``jet_degree`` given:
        sense the noise from the fit's residuals and, on a noisy mesh, choose the patch and
        degree that minimise the expected error (:mod:`meshcurv.estimators.adaptive`; clean
        meshes keep the 3-ring fit). False: always the fixed 3-ring degree-4 fit. Either way
        ``k_error`` is filled in.

    Returns
    -------
    Curvatures

    Raises
    ------
    ValueError, TypeError
        Invalid input, with a message naming the problem (shape, dtype, index range, NaN).

    Warns
    -----
    MeshOrientationWarning
        Once per call when some interior edge is traversed the same way by both of its faces
        (those vertices are flagged ``INCONSISTENT_ORIENTATION``); :func:`meshcurv.orient_faces`
        repairs the winding. Also once when a closed, consistently oriented component is
        inside out (negative signed volume, not inside another component), with the same fix.

    Notes
    -----
    Boundary vertices use ``K = (pi - angle_sum) / A``, which is not an estimate of the Gaussian
    curvature; they are flagged ``BOUNDARY``. Degenerate faces contribute no area, normal or
    cotangent weight (only their limit angles), faces with a repeated index and duplicate faces
    are ignored; vertices that end up without area or normal get NaN values and flags (see
    :mod:`meshcurv.mesh.flags`). A vertex whose ``flags`` are 0 has only finite values.

    Examples
    --------
    >>> import meshcurv
    >>> from meshcurv.reference.meshes import icosphere
    >>> sphere = icosphere(3, radius=2.0)
    >>> c = meshcurv.compute_curvatures(sphere.vertices, sphere.faces)
    >>> round(float(c.mean.mean()), 2), round(float(c.gaussian.mean()), 2)
    (0.5, 0.25)
    """
    if faces is None and adjacency is None:
        from .io import mesh_arrays

        vertices, faces = mesh_arrays(vertices)
    _estimators.check_estimator_options(estimator, rings, radius, smooth_iterations)
    with threads_for(_n_rows(vertices)):
        return _compute_curvatures(
            vertices, faces, principal, normal_weighting, fit_normal_weighting, adjacency,
            flat_tolerance, estimator, rings, radius, smooth_iterations, neighbourhood, jet_degree,
            adapt_to_noise,
        )  # fmt: skip


def _n_rows(vertices) -> int:
    """Number of vertices, for the choice of thread count (0 when it cannot be told cheaply)."""
    try:
        return len(vertices)
    except TypeError:
        return 0


def _threads_by_size(fn):
    """Run a stage function on one thread for small meshes (:func:`meshcurv._jit.threads_for`)."""

    @functools.wraps(fn)
    def call(vertices, *args, **kwargs):
        with threads_for(_n_rows(vertices)):
            return fn(vertices, *args, **kwargs)

    return call


def _compute_curvatures(
    vertices, faces, principal, normal_weighting, fit_normal_weighting, adjacency,
    flat_tolerance, estimator, rings, radius, smooth_iterations, neighbourhood, jet_degree,
    adapt_to_noise=True,
) -> Curvatures:  # fmt: skip
    fit = principal and estimator == "lsq"  # the only estimator that differentiates fit normals
    mesh = MeshPipeline(
        vertices, faces, adjacency, normal_weighting, fit_normal_weighting, fit_in_pass=fit
    )
    angle_defect, gaussian = mesh.gaussian
    mean_normal, mean = mesh.mean
    flags = mesh.flags()
    warn_about_orientation(mesh.V, mesh.adj, stacklevel=4)  # caller -> compute_curvatures -> here
    k1 = k2 = dir1 = dir2 = None
    details: dict = {}
    if principal:
        k1, k2, dir1, dir2, fallback = _estimators.principal_with_estimator(
            mesh, estimator, rings, radius, smooth_iterations, neighbourhood, jet_degree,
            adapt_to_noise, details,
        )  # fmt: skip
        flags[fallback] |= _flags.FIT_FALLBACK
    choice = details.get("choice", {})
    adj = mesh.adj
    return Curvatures(
        gaussian=gaussian,
        mean=mean,
        mean_normal=mean_normal,
        normals=mesh.normals,
        mixed_area=mesh.mixed_area,
        angle_sum=mesh.angle_sum,
        angle_defect=angle_defect,
        is_boundary=adj.is_boundary.copy(),
        flags=flags,
        k1=k1,
        k2=k2,
        dir1=dir1,
        dir2=dir2,
        mean_edge_length=mesh.mean_edge_length,
        flat_tolerance=float(flat_tolerance),
        k_error=details.get("k_error"),
        noise=float(choice.get("noise", float("nan"))),
        fit_radius=float(choice.get("radius", float("nan"))),
    )


# --- one public function per stage ------------------------------------------------------------


@_threads_by_size
def face_geometry(vertices, faces) -> FaceGeometry:
    """Unit normals, areas, corner angles and cotangents of every face (stage: geometry).

    Examples
    --------
    >>> g = face_geometry([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    >>> g.normals.tolist(), g.areas.tolist()
    ([[0.0, 0.0, 1.0]], [0.5])
    """
    V = check_vertices(vertices)
    F = check_faces(faces, V.shape[0])
    return FaceGeometry(*face_geometry_kernel(V, F))


@_threads_by_size
def vertex_normals(
    vertices,
    faces,
    *,
    normal_weighting: str = "angle",
    adjacency: MeshAdjacency | None = None,
) -> np.ndarray:
    """Unit vertex normals, ``(n, 3)``, weighted by angle, area, uniformly or by Max's weights.

    NaN rows where the normal is undefined (isolated vertex, only degenerate faces).
    """
    return MeshPipeline(vertices, faces, adjacency, normal_weighting, fused=False).normals


@_threads_by_size
def mixed_area(vertices, faces, *, adjacency: MeshAdjacency | None = None) -> np.ndarray:
    """Mixed Voronoi area of every vertex, ``(n,)`` (Meyer et al. 2003).

    See :mod:`meshcurv.stages.areas`.
    """
    return MeshPipeline(vertices, faces, adjacency, "angle", fused=False).mixed_area


@_threads_by_size
def angle_sum(vertices, faces, *, adjacency: MeshAdjacency | None = None) -> np.ndarray:
    """Sum of the corner angles at every vertex, ``(n,)`` (:mod:`meshcurv.stages.gaussian`)."""
    return MeshPipeline(vertices, faces, adjacency, "angle", fused=False).angle_sum


@_threads_by_size
def angle_defect(vertices, faces, *, adjacency: MeshAdjacency | None = None) -> np.ndarray:
    """Angle defect ``2 pi - angle_sum`` (``pi - angle_sum`` on the boundary): integrated K."""
    return MeshPipeline(vertices, faces, adjacency, "angle", fused=False).gaussian[0]


@_threads_by_size
def gaussian_curvature(vertices, faces, *, adjacency: MeshAdjacency | None = None) -> np.ndarray:
    """Gaussian curvature ``K = angle_defect / mixed_area``, ``(n,)``.

    See :mod:`meshcurv.stages.gaussian`.
    """
    return MeshPipeline(vertices, faces, adjacency, "angle", fused=False).gaussian[1]


@_threads_by_size
def mean_curvature(
    vertices,
    faces,
    *,
    normal_weighting: str = "angle",
    adjacency: MeshAdjacency | None = None,
) -> np.ndarray:
    """Mean curvature ``H = <-Delta p / (2 A), n>``, ``(n,)`` (:mod:`meshcurv.stages.mean`)."""
    return MeshPipeline(vertices, faces, adjacency, normal_weighting, fused=False).mean[1]


@_threads_by_size
def cotangent_laplacian(vertices, faces) -> scipy.sparse.csr_matrix:
    """The cotangent Laplacian as a sparse ``(n, n)`` matrix ``L`` with ``(L @ V)[i] = Delta p_i``.

    ``L[i, j] = w_ij = (cot alpha_ij + cot beta_ij) / 2`` off the diagonal and
    ``L[i, i] = -sum_j w_ij``; symmetric, rows sum to zero. Degenerate, repeated-index and
    duplicate faces add nothing.
    Divide by the mixed areas for the pointwise Laplace-Beltrami operator.
    """
    import scipy.sparse  # here: importing SciPy costs more than the rest of meshcurv

    V = check_vertices(vertices)
    F = check_faces(faces, V.shape[0])
    _, _, _, cots, _ = face_geometry_kernel(V, F)
    n = V.shape[0]
    # corner c's cotangent weighs the edge joining the other two corners
    rows = np.concatenate([F[:, 1], F[:, 2], F[:, 0]])
    cols = np.concatenate([F[:, 2], F[:, 0], F[:, 1]])
    repeated, duplicate_of = face_status_kernel(F, n)
    cots = np.where((repeated | (duplicate_of >= 0))[:, None], 0.0, cots)
    w = 0.5 * np.concatenate([cots[:, 0], cots[:, 1], cots[:, 2]])
    off = scipy.sparse.coo_matrix((w, (rows, cols)), shape=(n, n))
    off = off + off.T
    diagonal = -np.asarray(off.sum(axis=1)).ravel()
    return (off + scipy.sparse.diags(diagonal)).tocsr()


def mean_edge_length(vertices, faces, *, adjacency: MeshAdjacency | None = None) -> float:
    """Mean length of the mesh's edges, each counted once; 0 for a mesh without edges.

    The length scale of the mesh: ``Curvatures.mean_edge_length``, the unit of the CLI's
    ``--radius 2h`` and of the default ``normal_covariance`` ball. Faces that the adjacency
    ignores (a repeated vertex index, a duplicate) add no edge.

    Examples
    --------
    >>> mean_edge_length([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])  # doctest: +ELLIPSIS
    1.138...
    """
    V, F = check_mesh(vertices, faces)
    if adjacency is None:
        adjacency = adjacency_from_checked_faces(F, V.shape[0])
    return float(mean_edge_length_kernel(V, adjacency.vv_indptr, adjacency.vv_indices))


@_threads_by_size
def principal_curvatures(
    vertices,
    faces,
    *,
    estimator: str = "jet",
    rings: int | None = None,
    radius: float | None = None,
    smooth_iterations: int = 0,
    neighbourhood: str = "euclidean",
    jet_degree: int | None = None,
    normal_weighting: str = "angle",
    fit_normal_weighting: str = "max",
    adjacency: MeshAdjacency | None = None,
    _frame_angle: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Principal curvatures and directions ``(k1, k2, dir1, dir2)`` of the chosen estimator.

    The same values as the ``k1, k2, dir1, dir2`` of :func:`compute_curvatures` with the same
    options (see it for their meaning), without the other stages' outputs.
    ``_frame_angle`` (with ``estimator="lsq"`` only) rotates the
    tangent frame of the fit, a test hook: results do not depend on it beyond rounding.

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
    >>> s = icosphere(3, radius=2.0)
    >>> k1, k2, d1, d2 = principal_curvatures(s.vertices, s.faces)
    >>> round(float(k1.mean()), 3), round(float(k2.mean()), 3)
    (0.5, 0.5)
    """
    mesh = MeshPipeline(
        vertices, faces, adjacency, normal_weighting, fit_normal_weighting, fused=False
    )
    if _frame_angle:
        if estimator != "lsq":
            raise ValueError("_frame_angle applies to estimator='lsq' only")
        k1, k2, dir1, dir2, _ = mesh.principal(_frame_angle)
        return k1, k2, dir1, dir2
    k1, k2, dir1, dir2, _ = _estimators.principal_with_estimator(
        mesh, estimator, rings, radius, smooth_iterations, neighbourhood, jet_degree
    )
    return k1, k2, dir1, dir2


def warmup() -> None:
    """Compile every kernel now (a few seconds the first time, fast once Numba's cache is filled).

    Call it at program start-up so the first real call is not slowed down by compilation.
    """
    V = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, -1.0, 0.0]])
    F = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]])
    compute_curvatures(V, F)
    adjacency_from_checked_faces(F, 4).edges  # noqa: B018 - compiles the edge tables
    orient_faces(V, F)
