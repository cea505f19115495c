"""The pipeline: each stage of the curvature computation, in order, computed once per mesh."""

from __future__ import annotations

from functools import cached_property

import numpy as np

from . import flags as _flags
from ._validate import check_faces, check_vertices
from .adjacency import MeshAdjacency, adjacency_from_checked_faces
from .areas import mixed_area_kernel
from .gaussian import angle_sum_kernel, gaussian_curvature_kernel
from .geometry import face_geometry_kernel
from .mean import cotangent_laplacian_kernel, mean_curvature_kernel
from .normals import WEIGHTINGS, vertex_normals_kernel
from .principal import principal_curvature_kernel
from .results import FaceGeometry
from .topology import vertex_flags

__all__ = ["MeshPipeline"]


class MeshPipeline:
    """The curvature pipeline of one mesh: validated arrays plus each stage, computed once.

    Each stage is a cached attribute (or a method, where it takes options) that calls one kernel
    on the outputs of the stages before it, in this order:

    ====================  ===============================================  =======================
    stage                 what                                             kernel (module)
    ====================  ===============================================  =======================
    ``adj``               CSR vertex -> faces, sorted one-ring, edges      :mod:`meshcurv.adjacency`
    ``geometry``          face normals, areas, corner angles, cotangents   :mod:`meshcurv.geometry`
    ``normals``           weighted vertex normals                          :mod:`meshcurv.normals`
    ``fit_normals``       the normal field the principal fit differences   :mod:`meshcurv.normals`
    ``mixed_area``        mixed Voronoi areas (Meyer et al. 2003)          :mod:`meshcurv.areas`
    ``angle_sum``         sum of incident corner angles                    :mod:`meshcurv.gaussian`
    ``gaussian``          angle defect and ``K = defect / A``              :mod:`meshcurv.gaussian`
    ``laplacian``         cotangent Laplacian of the positions             :mod:`meshcurv.mean`
    ``mean``              ``Hn = -Delta p / 2A`` and ``H = <Hn, n>``       :mod:`meshcurv.mean`
    ``principal()``       normal-difference least squares: k1, k2, dirs    :mod:`meshcurv.principal`
    ``flags()``           per-vertex flag bits                             :mod:`meshcurv.topology`
    ====================  ===============================================  =======================

    :func:`meshcurv.compute_curvatures` drives it; the estimators of :mod:`meshcurv.estimators`
    read the stages they need from it.

    Parameters
    ----------
    vertices : (n, 3) array_like of float
        Vertex positions (validated and converted to float64).
    faces : (m, 3) array_like of int or None
        Triangles; may be None when ``adjacency`` is given.
    adjacency : MeshAdjacency or None
        Connectivity to reuse (must have been built from ``faces``).
    weighting : str, default "angle"
        Weights of the vertex normals (``normal_weighting`` of :func:`compute_curvatures`).
    fit_weighting : str, default "max"
        Weights of the normal field the fit differentiates.

    Examples
    --------
    >>> from meshcurv.meshes import icosphere
    >>> mesh = MeshPipeline(icosphere(2).vertices, icosphere(2).faces)
    >>> defect, K = mesh.gaussian
    >>> round(float(defect.sum()), 6)  # Gauss-Bonnet: 2 pi chi = 4 pi
    12.566371
    """

    def __init__(
        self,
        vertices,
        faces,
        adjacency: MeshAdjacency | None = None,
        weighting: str = "angle",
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
        """Face normals, areas, corner angles and cotangents (:mod:`meshcurv.geometry`)."""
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
        """Unit vertex normals with the ``weighting`` weights (:mod:`meshcurv.normals`)."""
        return self._normals(self.weighting)

    @cached_property
    def fit_normals(self) -> np.ndarray:
        """The normal field whose differences the principal fit uses (``fit_weighting``)."""
        if self.fit_weighting == self.weighting:
            return self.normals
        return self._normals(self.fit_weighting)

    @cached_property
    def mixed_area(self) -> np.ndarray:
        """Mixed Voronoi area of every vertex (:mod:`meshcurv.areas`)."""
        g = self.geometry
        return mixed_area_kernel(self.V, self.F, g.areas, g.cots, g.degenerate, *self._vf())

    @cached_property
    def angle_sum(self) -> np.ndarray:
        """Sum of the corner angles at every vertex (:mod:`meshcurv.gaussian`)."""
        g = self.geometry
        return angle_sum_kernel(g.angles, g.degenerate, *self._vf())

    @cached_property
    def gaussian(self) -> tuple[np.ndarray, np.ndarray]:
        """``(angle_defect, K)`` with ``K = defect / A`` (:mod:`meshcurv.gaussian`)."""
        adj = self.adj
        return gaussian_curvature_kernel(
            self.angle_sum, adj.is_boundary, adj.is_isolated, self.mixed_area
        )

    @cached_property
    def laplacian(self) -> np.ndarray:
        """``(n, 3)`` cotangent Laplacian of the positions, ``Delta p`` (:mod:`meshcurv.mean`)."""
        g = self.geometry
        return cotangent_laplacian_kernel(self.V, self.F, g.cots, g.degenerate, *self._vf())

    @cached_property
    def mean(self) -> tuple[np.ndarray, np.ndarray]:
        """``(Hn, H)``: mean-curvature normal and ``H = <Hn, n>`` (:mod:`meshcurv.mean`)."""
        return mean_curvature_kernel(self.laplacian, self.normals, self.mixed_area)

    def principal(self, frame_angle: float = 0.0):
        """``(k1, k2, dir1, dir2, fallback)`` of the normal-difference fit (``principal.py``)."""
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
        """Per-vertex flag bits (:mod:`meshcurv.flags`, :mod:`meshcurv.topology`)."""
        out = vertex_flags(self.adj, self.V, self.geometry.degenerate)
        out[~(self.mixed_area > 0)] |= _flags.ZERO_AREA
        n = self.normals  # column by column: 15x faster than np.isfinite(n).all(axis=1)
        finite = np.isfinite(n[:, 0]) & np.isfinite(n[:, 1]) & np.isfinite(n[:, 2])
        out[~finite] |= _flags.NORMAL_UNDEFINED
        return out
