"""The public API: :func:`compute_curvatures`, its result type and one function per stage.

This is the only module that converts and validates input. Every function takes ``vertices``
``(n, 3)`` and ``faces`` ``(m, 3)`` (any real / integer dtype, any memory layout; computed in
float64 / int64) and never modifies them. Pass ``adjacency=build_adjacency(faces, n)`` to reuse
the connectivity across many position sets of the same mesh.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from functools import cached_property

import numpy as np
import scipy.sparse

from . import estimators as _estimators
from . import flags as _flags
from . import shape as _shape
from ._validate import check_faces, check_vertices
from .adjacency import MeshAdjacency, adjacency_from_checked_faces
from .areas import mixed_area_kernel
from .gaussian import angle_sum_kernel, gaussian_curvature_kernel
from .geometry import face_geometry_kernel, mean_edge_length_kernel
from .mean import cotangent_laplacian_kernel, mean_curvature_kernel
from .normals import WEIGHTINGS, vertex_normals_kernel
from .orientation import orient_faces, warn_if_inconsistent
from .principal import principal_curvature_kernel
from .topology import face_status_kernel, vertex_flags


@dataclass(frozen=True, eq=False)
class FaceGeometry:
    """Per-face quantities (see :mod:`meshcurv.geometry`).

    Attributes
    ----------
    normals : (m, 3) float64
        Unit face normals (0 for degenerate faces).
    areas : (m,) float64
        Face areas (0 for degenerate faces).
    angles : (m, 3) float64
        Corner angles in radians; ``angles[f, c]`` is at vertex ``faces[f, c]``.
    cots : (m, 3) float64
        Corner cotangents (0 for degenerate faces).
    degenerate : (m,) bool
        Zero area relative to the longest edge (``geometry.DEGENERATE_FACE_RTOL``).
    """

    normals: np.ndarray
    areas: np.ndarray
    angles: np.ndarray
    cots: np.ndarray
    degenerate: np.ndarray


@dataclass(frozen=True, eq=False)
class Curvatures:
    """Per-vertex curvature of a triangle mesh, as returned by :func:`compute_curvatures`.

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
        Bit field of :mod:`meshcurv.flags`; 0 means every value of the vertex is finite and
        computed by the plain formulas.
    k1, k2 : (n,) float64 or None
        Principal curvatures, ``k1 >= k2`` (None when ``principal=False``).
    dir1, dir2 : (n, 3) float64 or None
        Unit principal directions, orthogonal to each other and to ``normals``.
    mean_edge_length : float
        Mean edge length of the mesh (the length scale for ``shape_class``).
    flat_tolerance : float
        ``|k| * mean_edge_length`` at or below which a curvature counts as zero in
        ``shape_class``.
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
    flat_tolerance: float = _shape.DEFAULT_FLAT_TOLERANCE

    @property
    def n_vertices(self) -> int:
        """Number of vertices."""
        return int(self.gaussian.shape[0])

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
        """Koenderink's shape index in ``[-1, 1]`` (see :mod:`meshcurv.shape`)."""
        return _shape.shape_index(*self._principal())

    @cached_property
    def curvedness(self) -> np.ndarray:
        """Koenderink's curvedness ``sqrt((k1^2 + k2^2) / 2)``."""
        return _shape.curvedness(*self._principal())

    @cached_property
    def shape_class(self) -> np.ndarray:
        """``(n,)`` int8 class codes of :mod:`meshcurv.shape` (PLANAR, PARABOLIC, ELLIPTIC, ...).

        A curvature counts as zero when ``|k| <= flat_tolerance / mean_edge_length``.
        """
        tolerance = self.flat_tolerance / self.mean_edge_length
        return _shape.shape_class(*self._principal(), tolerance)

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


class _Mesh:
    """Validated arrays plus each pipeline stage, computed once on first use."""

    def __init__(
        self,
        vertices,
        faces,
        adjacency: MeshAdjacency | None,
        weighting: str,
        fit_weighting: str = "max",
    ):
        self.V = check_vertices(vertices)
        if adjacency is None:
            self.F = check_faces(faces, self.V.shape[0])
            if self.F is faces:  # no conversion happened: keep our own copy
                self.F = self.F.copy()
            self.adj = adjacency_from_checked_faces(self.F, self.V.shape[0])
        else:
            if not isinstance(adjacency, MeshAdjacency):
                raise TypeError(
                    "adjacency must be a MeshAdjacency from meshcurv.build_adjacency; "
                    f"got {type(adjacency).__name__}"
                )
            if adjacency.n_vertices != self.V.shape[0]:
                raise ValueError(
                    f"adjacency was built for {adjacency.n_vertices} vertices but vertices has "
                    f"{self.V.shape[0]} rows"
                )
            if faces is not None and faces is not adjacency.faces:
                F = check_faces(faces, self.V.shape[0])
                if not np.array_equal(F, adjacency.faces):
                    raise ValueError(
                        "faces differ from the faces the adjacency was built from; rebuild it "
                        "with meshcurv.build_adjacency(faces, n_vertices)"
                    )
            self.adj = adjacency
            self.F = adjacency.faces
        for name, value in (
            ("normal_weighting", weighting),
            ("fit_normal_weighting", fit_weighting),
        ):
            if value not in WEIGHTINGS:
                raise ValueError(f"{name} must be one of {sorted(WEIGHTINGS)}; got {value!r}")
        self.weighting = weighting
        self.fit_weighting = fit_weighting

    @cached_property
    def geometry(self) -> FaceGeometry:
        return FaceGeometry(*face_geometry_kernel(self.V, self.F))

    def _vf(self):
        adj = self.adj
        return adj.vf_indptr, adj.vf_indices, adj.vf_corner

    def _normals(self, weighting: str) -> np.ndarray:
        g = self.geometry
        return vertex_normals_kernel(
            self.V,
            self.F,
            g.normals,
            g.areas,
            g.angles,
            g.degenerate,
            *self._vf(),
            WEIGHTINGS[weighting],
        )

    @cached_property
    def normals(self) -> np.ndarray:
        return self._normals(self.weighting)

    @cached_property
    def fit_normals(self) -> np.ndarray:
        if self.fit_weighting == self.weighting:
            return self.normals
        return self._normals(self.fit_weighting)

    @cached_property
    def mixed_area(self) -> np.ndarray:
        g = self.geometry
        return mixed_area_kernel(self.V, self.F, g.areas, g.cots, g.degenerate, *self._vf())

    @cached_property
    def angle_sum(self) -> np.ndarray:
        g = self.geometry
        return angle_sum_kernel(g.angles, g.degenerate, *self._vf())

    @cached_property
    def gaussian(self) -> tuple[np.ndarray, np.ndarray]:
        adj = self.adj
        return gaussian_curvature_kernel(
            self.angle_sum, adj.is_boundary, adj.is_isolated, self.mixed_area
        )

    @cached_property
    def laplacian(self) -> np.ndarray:
        g = self.geometry
        return cotangent_laplacian_kernel(self.V, self.F, g.cots, g.degenerate, *self._vf())

    @cached_property
    def mean(self) -> tuple[np.ndarray, np.ndarray]:
        return mean_curvature_kernel(self.laplacian, self.normals, self.mixed_area)

    def principal(self, frame_angle: float = 0.0):
        adj = self.adj
        return principal_curvature_kernel(
            self.V,
            self.normals,
            self.fit_normals,
            adj.vv_indptr,
            adj.vv_indices,
            float(frame_angle),
        )

    def flags(self) -> np.ndarray:
        out = vertex_flags(self.adj, self.V, self.geometry.degenerate)
        out[~(self.mixed_area > 0)] |= _flags.ZERO_AREA
        n = self.normals  # column by column: 15x faster than np.isfinite(n).all(axis=1)
        finite = np.isfinite(n[:, 0]) & np.isfinite(n[:, 1]) & np.isfinite(n[:, 2])
        out[~finite] |= _flags.NORMAL_UNDEFINED
        return out


def compute_curvatures(
    vertices,
    faces=None,
    *,
    principal: bool = True,
    normal_weighting: str = "angle",
    fit_normal_weighting: str = "max",
    adjacency: MeshAdjacency | None = None,
    flat_tolerance: float = _shape.DEFAULT_FLAT_TOLERANCE,
    estimator: str = "lsq",
    rings: int | None = None,
    radius: float | None = None,
    smooth_iterations: int = 0,
    neighbourhood: str = "euclidean",
) -> Curvatures:
    """Compute every per-vertex curvature quantity of a triangle mesh.

    The pipeline: adjacency (CSR) -> face normals, areas, angles, cotangents -> vertex normals,
    mixed areas, angle sums -> Gaussian curvature (angle defect / mixed area) -> mean curvature
    (cotangent Laplacian) -> principal curvatures and directions (normal-difference least
    squares). Each stage is one Numba kernel; see the stage modules for the formulas.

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
        The normal field whose differences the principal-curvature fit uses (Max's weights are
        exact on spheres; see :mod:`meshcurv.principal`).
    adjacency : MeshAdjacency, optional
        Connectivity from :func:`meshcurv.build_adjacency`, reused instead of rebuilt.
    flat_tolerance : float, default 0.01
        For ``shape_class``: ``|k| * mean_edge_length`` at or below which a curvature is zero.
    estimator : str, default "lsq"
        How ``k1, k2, dir1, dir2`` are estimated: one of :data:`meshcurv.estimators.ESTIMATORS`
        (``"lsq"``, ``"normal_cycle"``, ``"edge_tensor"``, ``"edge_tensor_literal"``,
        ``"normal_covariance"`` -- unsigned magnitudes --, ``"quadric"``); see
        :mod:`meshcurv.estimators`.
    rings : int, optional
        Neighbourhood of the estimator as a k-ring (default: the estimator's own, 1 or 2).
    radius : float, optional
        Neighbourhood as a Euclidean ball of this radius instead (a length, like ``vertices``).
    smooth_iterations : int, default 0
        Steps of one-ring smoothing of the curvature tensors (:mod:`meshcurv.smoothing`).
    neighbourhood : {"euclidean", "geodesic"}, default "euclidean"
        How ``radius`` is measured; ``"geodesic"``: the geodesic ball
        (:func:`meshcurv.geodesic.geodesic_ball`).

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
        repairs the winding.

    Notes
    -----
    Boundary vertices use ``K = (pi - angle_sum) / A``, which is not an estimate of the Gaussian
    curvature; they are flagged ``BOUNDARY``. Degenerate faces contribute no area, normal or
    cotangent weight (only their limit angles), faces with a repeated index and duplicate faces
    are ignored; vertices that end up without area or normal get NaN values and flags (see
    :mod:`meshcurv.flags`). A vertex whose ``flags`` are 0 has only finite values.

    Examples
    --------
    >>> import meshcurv
    >>> from meshcurv.meshes import icosphere
    >>> sphere = icosphere(3, radius=2.0)
    >>> c = meshcurv.compute_curvatures(sphere.vertices, sphere.faces)
    >>> round(float(c.mean.mean()), 2), round(float(c.gaussian.mean()), 2)
    (0.5, 0.25)
    """
    if faces is None and adjacency is None:
        from .io import mesh_arrays

        vertices, faces = mesh_arrays(vertices)
    _estimators.check_estimator_options(estimator, rings, radius, smooth_iterations)
    mesh = _Mesh(vertices, faces, adjacency, normal_weighting, fit_normal_weighting)
    angle_defect, gaussian = mesh.gaussian
    mean_normal, mean = mesh.mean
    flags = mesh.flags()
    warn_if_inconsistent(mesh.adj)
    k1 = k2 = dir1 = dir2 = None
    if principal:
        k1, k2, dir1, dir2, fallback = _estimators.principal_with_estimator(
            mesh, estimator, rings, radius, smooth_iterations, neighbourhood
        )
        flags[fallback] |= _flags.FIT_FALLBACK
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
        mean_edge_length=float(mean_edge_length_kernel(mesh.V, adj.vv_indptr, adj.vv_indices)),
        flat_tolerance=float(flat_tolerance),
    )


# --- one public function per stage ------------------------------------------------------------


def face_geometry(vertices, faces) -> FaceGeometry:
    """Unit normals, areas, corner angles and cotangents of every face (:mod:`meshcurv.geometry`).

    Examples
    --------
    >>> g = face_geometry([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    >>> g.normals.tolist(), g.areas.tolist()
    ([[0.0, 0.0, 1.0]], [0.5])
    """
    V = check_vertices(vertices)
    F = check_faces(faces, V.shape[0])
    return FaceGeometry(*face_geometry_kernel(V, F))


def vertex_normals(
    vertices, faces, *, weighting: str = "angle", adjacency: MeshAdjacency | None = None
) -> np.ndarray:
    """Unit vertex normals, ``(n, 3)``, weighted by angle, area, uniformly or by Max's weights.

    NaN rows where the normal is undefined (isolated vertex, only degenerate faces).
    """
    return _Mesh(vertices, faces, adjacency, weighting).normals


def mixed_area(vertices, faces, *, adjacency: MeshAdjacency | None = None) -> np.ndarray:
    """Mixed Voronoi area of every vertex, ``(n,)`` (Meyer et al. 2003; :mod:`.areas`)."""
    return _Mesh(vertices, faces, adjacency, "angle").mixed_area


def angle_sum(vertices, faces, *, adjacency: MeshAdjacency | None = None) -> np.ndarray:
    """Sum of the corner angles at every vertex, ``(n,)`` (:mod:`.gaussian`)."""
    return _Mesh(vertices, faces, adjacency, "angle").angle_sum


def angle_defect(vertices, faces, *, adjacency: MeshAdjacency | None = None) -> np.ndarray:
    """Angle defect ``2 pi - angle_sum`` (``pi - angle_sum`` on the boundary): integrated K."""
    return _Mesh(vertices, faces, adjacency, "angle").gaussian[0]


def gaussian_curvature(vertices, faces, *, adjacency: MeshAdjacency | None = None) -> np.ndarray:
    """Gaussian curvature ``K = angle_defect / mixed_area``, ``(n,)`` (:mod:`.gaussian`)."""
    return _Mesh(vertices, faces, adjacency, "angle").gaussian[1]


def mean_curvature(
    vertices, faces, *, weighting: str = "angle", adjacency: MeshAdjacency | None = None
) -> np.ndarray:
    """Mean curvature ``H = <-Delta p / (2 A), n>``, ``(n,)`` (:mod:`.mean`)."""
    return _Mesh(vertices, faces, adjacency, weighting).mean[1]


def cotangent_laplacian(vertices, faces) -> scipy.sparse.csr_matrix:
    """The cotangent Laplacian as a sparse ``(n, n)`` matrix ``L`` with ``(L @ V)[i] = Delta p_i``.

    ``L[i, j] = w_ij = (cot alpha_ij + cot beta_ij) / 2`` off the diagonal and
    ``L[i, i] = -sum_j w_ij``; symmetric, rows sum to zero. Degenerate, repeated-index and
    duplicate faces add nothing.
    Divide by the mixed areas for the pointwise Laplace-Beltrami operator.
    """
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


def principal_curvatures(
    vertices,
    faces,
    *,
    weighting: str = "angle",
    fit_weighting: str = "max",
    adjacency: MeshAdjacency | None = None,
    frame_angle: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Principal curvatures and directions ``(k1, k2, dir1, dir2)`` (:mod:`.principal`).

    ``frame_angle`` rotates the tangent frame used by the fit; results do not depend on it
    beyond rounding (it exists so that this can be tested).
    """
    mesh = _Mesh(vertices, faces, adjacency, weighting, fit_weighting)
    k1, k2, dir1, dir2, _ = mesh.principal(frame_angle)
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
