"""The pipeline: each stage of the curvature computation, in order, computed once per mesh.

Two ways through the same formulas:

* the **fused path** (what :func:`meshcurv.compute_curvatures` uses): after the adjacency, one
  pass over the vertices, :func:`.curvature_pass_kernel`, visits each vertex's faces once and
  calls, per face, the per-corner functions of every stage (corner angle, mixed-area share,
  cotangent-Laplacian share, normal weight), then per vertex ``K``, ``H``, the normals and the
  flags. No per-face array is stored, so it reads the positions once and writes only results;
* the **staged path** (``MeshPipeline(..., fused=False)``, the standalone stage functions of
  :mod:`meshcurv.api`): one kernel per stage over stored per-face geometry, each easy to run
  and inspect on its own.

Both call the same small functions in the same order, so they give the same numbers to the last
bit (a test checks this on every test mesh).
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from .._jit import empty_floats, empty_vectors, parallel_kernel, prange
from .._validate import check_faces, check_vertices
from ..mesh import flags as _flags
from ..mesh.adjacency import MeshAdjacency, adjacency_from_checked_faces, corners_after
from ..mesh.topology import vertex_flags
from .areas import mixed_area_kernel, mixed_area_part
from .gaussian import angle_sum_kernel, gaussian_at, gaussian_curvature_kernel
from .geometry import (
    FaceGeometry,
    corner_angle,
    edge_length_sum_at,
    face_frame,
    face_geometry_kernel,
    mean_edge_length_kernel,
    mean_of_edge_lengths,
)  # fmt: skip
from .mean import (
    cotangent_laplacian_kernel,
    laplacian_part,
    mean_curvature_at,
    mean_curvature_kernel,
)
from .normals import WEIGHTINGS, normal_weight, unit_normal, vertex_normals_kernel
from .principal import principal_curvature_kernel

__all__ = ["MeshPipeline", "curvature_pass_kernel"]


@parallel_kernel
def curvature_pass_kernel(
    V, F, vf_indptr, vf_indices, vf_corner, vv_indptr, vv_indices,
    is_boundary, on_nonmanifold_edge, is_isolated, fan_count, on_inconsistent_edge,
    weighting, fit_weighting,
):  # fmt: skip
    """Every per-vertex stage in one pass: angle sums, mixed areas, normals, ``K``, ``H``, flags.

    For vertex ``v`` and each incident face ``f`` (``v`` at corner ``c``, then ``q``, ``r`` in
    winding order) the face's cross product and corner dot products
    (:func:`~meshcurv.stages.geometry.face_frame`) give

    * the corner angle ``theta = atan2(2A, u . w)``
      (:func:`~meshcurv.stages.geometry.corner_angle`), summed into ``Theta_v`` (degenerate
      faces too, with their limit angles);
    * and, for non-degenerate faces, with ``cot_i = dot_i / 2A``: Meyer's mixed-area share
      (:func:`~meshcurv.stages.areas.mixed_area_part`), the cotangent-Laplacian share
      (:func:`~meshcurv.stages.mean.laplacian_part`) and the weighted face normal
      ``w_f c / 2A`` of the reported and of the fitted normal field
      (:func:`~meshcurv.stages.normals.normal_weight`);

    then, per vertex: the unit normals (:func:`~meshcurv.stages.normals.unit_normal`),
    ``delta_v`` and ``K`` (:func:`~meshcurv.stages.gaussian.gaussian_at`), ``Hn`` and ``H``
    (:func:`~meshcurv.stages.mean.mean_curvature_at`), the edge lengths and coincident
    neighbours over the one-ring (:func:`~meshcurv.stages.geometry.edge_length_sum_at`) and the
    flag bits (:func:`meshcurv.mesh.flags.flags_at`).

    Returns
    -------
    normals, fit_normals : (n, 3) float64
        ``fit_normals`` is ``normals`` itself when ``fit_weighting == weighting``.
    mixed_area, angle_sum, angle_defect, gaussian : (n,) float64
    mean_normal : (n, 3) float64
    mean : (n,) float64
    flags : (n,) uint16
    mean_edge_length : float
    """
    n = vf_indptr.shape[0] - 1
    normals = empty_vectors(n)
    fit_normals = normals if fit_weighting == weighting else empty_vectors(n)
    mixed_area = empty_floats(n)
    angle_sum = empty_floats(n)
    angle_defect = empty_floats(n)
    gaussian = empty_floats(n)
    mean_normal = empty_vectors(n)
    mean = empty_floats(n)
    edge_sum = empty_floats(n)
    flags = np.empty(n, np.uint16)
    for v in prange(n):
        theta_sum = 0.0
        area = 0.0
        lx, ly, lz = 0.0, 0.0, 0.0
        sx, sy, sz, sw = 0.0, 0.0, 0.0, 0.0  # weighted face normals, reported field
        fx, fy, fz, fw = 0.0, 0.0, 0.0, 0.0  # weighted face normals, fitted field
        near_degenerate = False
        for p in range(vf_indptr[v], vf_indptr[v + 1]):
            f = vf_indices[p]
            c = vf_corner[p]
            cx, cy, cz, twice_area, dot0, dot1, dot2, degenerate = face_frame(V, F, f)
            theta = corner_angle(V, F, f, c, twice_area, dot0, dot1, dot2, degenerate)
            theta_sum += theta
            if degenerate:  # its limit angle only: no area, no normal, no cotangent weight
                near_degenerate = True
                continue
            cq, cr = corners_after(c)
            q = F[f, cq]
            r = F[f, cr]
            cot0 = dot0 / twice_area
            cot1 = dot1 / twice_area
            cot2 = dot2 / twice_area
            cot_p = cot0 if c == 0 else (cot1 if c == 1 else cot2)
            cot_q = cot0 if cq == 0 else (cot1 if cq == 1 else cot2)
            cot_r = cot0 if cr == 0 else (cot1 if cr == 1 else cot2)
            face_area = 0.5 * twice_area
            area += mixed_area_part(V, v, q, r, face_area, cot_p, cot_q, cot_r)
            dx, dy, dz = laplacian_part(V, v, q, r, cot_q, cot_r)
            lx += dx
            ly += dy
            lz += dz
            nfx = cx / twice_area
            nfy = cy / twice_area
            nfz = cz / twice_area
            w = normal_weight(weighting, theta, face_area, V, v, q, r)
            sx += w * nfx
            sy += w * nfy
            sz += w * nfz
            sw += w
            if fit_weighting != weighting:
                w = normal_weight(fit_weighting, theta, face_area, V, v, q, r)
                fx += w * nfx
                fy += w * nfy
                fz += w * nfz
                fw += w
        nx, ny, nz = unit_normal(sx, sy, sz, sw)
        normals[v, 0], normals[v, 1], normals[v, 2] = nx, ny, nz
        if fit_weighting != weighting:
            fit_normals[v, 0], fit_normals[v, 1], fit_normals[v, 2] = unit_normal(fx, fy, fz, fw)
        mixed_area[v] = area
        angle_sum[v] = theta_sum
        angle_defect[v], gaussian[v] = gaussian_at(theta_sum, is_boundary[v], is_isolated[v], area)
        hx, hy, hz, h = mean_curvature_at(lx, ly, lz, nx, ny, nz, area)
        mean_normal[v, 0], mean_normal[v, 1], mean_normal[v, 2] = hx, hy, hz
        mean[v] = h
        edge_sum[v], coincident = edge_length_sum_at(V, vv_indptr, vv_indices, v)
        flags[v] = _flags.flags_at(
            is_isolated[v], is_boundary[v], on_nonmanifold_edge[v], fan_count[v],
            on_inconsistent_edge[v], near_degenerate, coincident, area, nx, ny, nz,
        )  # fmt: skip
    return (
        normals, fit_normals, mixed_area, angle_sum, angle_defect, gaussian, mean_normal, mean,
        flags, mean_of_edge_lengths(edge_sum, vv_indptr[n]),
    )  # fmt: skip


class MeshPipeline:
    """The curvature pipeline of one mesh: validated arrays plus each stage, computed once.

    Each stage is a cached attribute (or a method, where it takes options) that calls one kernel
    on the outputs of the stages before it, in this order (with ``fused=True``, the default, the
    per-vertex stages from ``normals`` to ``mean`` and ``flags()`` all come from one pass,
    ``curvature_pass``; ``geometry`` and ``laplacian`` are then computed only if asked for):

    ====================  =======================================  =================================
    stage                 what                                     module
    ====================  =======================================  =================================
    ``adj``               CSR vertex -> faces, one-ring, edges     :mod:`~meshcurv.mesh.adjacency`
    ``geometry``          face normals, areas, angles, cotangents  :mod:`~meshcurv.stages.geometry`
    ``normals``           weighted vertex normals                  :mod:`~meshcurv.stages.normals`
    ``fit_normals``       the normals the fit differences          :mod:`~meshcurv.stages.normals`
    ``mixed_area``        mixed Voronoi areas (Meyer et al. 2003)  :mod:`~meshcurv.stages.areas`
    ``angle_sum``         sum of incident corner angles            :mod:`~meshcurv.stages.gaussian`
    ``gaussian``          angle defect and ``K = defect / A``      :mod:`~meshcurv.stages.gaussian`
    ``laplacian``         cotangent Laplacian of the positions     :mod:`~meshcurv.stages.mean`
    ``mean``              ``Hn = -Delta p / 2A``, ``H = <Hn, n>``  :mod:`~meshcurv.stages.mean`
    ``principal()``       normal-difference fit: k1, k2, dirs      :mod:`~meshcurv.stages.principal`
    ``flags()``           per-vertex flag bits                     :mod:`~meshcurv.mesh.topology`
    ``mean_edge_length``  mean edge length (for ``shape_class``)   :mod:`~meshcurv.stages.geometry`
    ====================  =======================================  =================================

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
    normal_weighting : str, default "angle"
        Weights of the vertex normals (``normal_weighting`` of :func:`meshcurv.compute_curvatures`).
    fit_normal_weighting : str, default "max"
        Weights of the normal field the fit differentiates.
    fused : bool, default True
        Compute the per-vertex stages (``normals``, ``fit_normals``, ``mixed_area``,
        ``angle_sum``, ``gaussian``, ``mean``, ``flags()``, ``mean_edge_length``) together in one
        pass (:func:`.curvature_pass_kernel`); False runs one kernel per stage over the stored
        ``geometry``. The numbers are the same either way.
    fit_in_pass : bool, default True
        With ``fused``, compute ``fit_normals`` in the pass too. False leaves them out of it
        (about a tenth of the pass when ``fit_normal_weighting`` differs from
        ``normal_weighting``) for a caller that will not need them; they are then computed by
        their own kernel if asked for.

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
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
        normal_weighting: str = "angle",
        fit_normal_weighting: str = "max",
        fused: bool = True,
        fit_in_pass: bool = True,
    ):
        self.fused = bool(fused)
        self.fit_in_pass = bool(fit_in_pass)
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
            ("normal_weighting", normal_weighting),
            ("fit_normal_weighting", fit_normal_weighting),
        ):
            if value not in WEIGHTINGS:
                raise ValueError(f"{name} must be one of {sorted(WEIGHTINGS)}; got {value!r}")
        self.normal_weighting = normal_weighting
        self.fit_normal_weighting = fit_normal_weighting

    @cached_property
    def curvature_pass(self) -> tuple:
        """The fused path: every per-vertex stage at once (:func:`.curvature_pass_kernel`)."""
        adj = self.adj
        return curvature_pass_kernel(
            self.V, self.F, adj.vf_indptr, adj.vf_indices, adj.vf_corner, adj.vv_indptr,
            adj.vv_indices, adj.is_boundary, adj.on_nonmanifold_edge, adj.is_isolated,
            adj.fan_count, adj.on_inconsistent_edge, WEIGHTINGS[self.normal_weighting],
            WEIGHTINGS[self.fit_normal_weighting if self.fit_in_pass else self.normal_weighting],
        )  # fmt: skip

    @cached_property
    def geometry(self) -> FaceGeometry:
        """Face normals, areas, corner angles and cotangents (:mod:`meshcurv.stages.geometry`)."""
        return FaceGeometry(*face_geometry_kernel(self.V, self.F))

    def _vf(self):
        adj = self.adj
        return adj.vf_indptr, adj.vf_indices, adj.vf_corner

    def _normals(self, normal_weighting: str) -> np.ndarray:
        g = self.geometry
        return vertex_normals_kernel(
            self.V,
            self.F,
            g.normals,
            g.areas,
            g.angles,
            g.degenerate,
            *self._vf(),
            WEIGHTINGS[normal_weighting],
        )

    @cached_property
    def normals(self) -> np.ndarray:
        """Unit vertex normals, ``normal_weighting`` weights (:mod:`~meshcurv.stages.normals`)."""
        if self.fused:
            return self.curvature_pass[0]
        return self._normals(self.normal_weighting)

    @cached_property
    def fit_normals(self) -> np.ndarray:
        """The normal field whose differences the principal fit uses (``fit_normal_weighting``)."""
        if self.fused and self.fit_in_pass:
            return self.curvature_pass[1]
        if self.fit_normal_weighting == self.normal_weighting:
            return self.normals
        return self._normals(self.fit_normal_weighting)

    @cached_property
    def mixed_area(self) -> np.ndarray:
        """Mixed Voronoi area of every vertex (:mod:`meshcurv.stages.areas`)."""
        if self.fused:
            return self.curvature_pass[2]
        g = self.geometry
        return mixed_area_kernel(self.V, self.F, g.areas, g.cots, g.degenerate, *self._vf())

    @cached_property
    def angle_sum(self) -> np.ndarray:
        """Sum of the corner angles at every vertex (:mod:`meshcurv.stages.gaussian`)."""
        if self.fused:
            return self.curvature_pass[3]
        g = self.geometry
        return angle_sum_kernel(g.angles, g.degenerate, *self._vf())

    @cached_property
    def gaussian(self) -> tuple[np.ndarray, np.ndarray]:
        """``(angle_defect, K)`` with ``K = defect / A`` (:mod:`meshcurv.stages.gaussian`)."""
        if self.fused:
            return self.curvature_pass[4], self.curvature_pass[5]
        adj = self.adj
        return gaussian_curvature_kernel(
            self.angle_sum, adj.is_boundary, adj.is_isolated, self.mixed_area
        )

    @cached_property
    def laplacian(self) -> np.ndarray:
        """``(n, 3)`` cotangent Laplacian ``Delta p`` (:mod:`~meshcurv.stages.mean`)."""
        g = self.geometry
        return cotangent_laplacian_kernel(self.V, self.F, g.cots, g.degenerate, *self._vf())

    @cached_property
    def mean(self) -> tuple[np.ndarray, np.ndarray]:
        """``(Hn, H)``: mean-curvature normal and ``H = <Hn, n>`` (:mod:`meshcurv.stages.mean`)."""
        if self.fused:
            return self.curvature_pass[6], self.curvature_pass[7]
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

    @cached_property
    def mean_edge_length(self) -> float:
        """Mean length of the mesh edges (:mod:`meshcurv.stages.geometry`)."""
        if self.fused:
            return float(self.curvature_pass[9])
        adj = self.adj
        return float(mean_edge_length_kernel(self.V, adj.vv_indptr, adj.vv_indices))

    def flags(self) -> np.ndarray:
        """Per-vertex flag bits, a new array (:mod:`~meshcurv.mesh.topology`)."""
        if self.fused:
            out = self.curvature_pass[8].copy()
            adj = self.adj
            if adj.face_repeated.any():  # ignored faces: not in the connectivity the pass reads
                out[adj.faces[adj.face_repeated].ravel()] |= _flags.DEGENERATE_FACE_NEARBY
            duplicate = adj.duplicate_of >= 0
            if duplicate.any():
                out[adj.faces[duplicate].ravel()] |= _flags.DUPLICATE_FACE
            return out
        out = vertex_flags(self.adj, self.V, self.geometry.degenerate)
        out[~(self.mixed_area > 0)] |= _flags.ZERO_AREA
        n = self.normals  # column by column: 15x faster than np.isfinite(n).all(axis=1)
        finite = np.isfinite(n[:, 0]) & np.isfinite(n[:, 1]) & np.isfinite(n[:, 2])
        out[~finite] |= _flags.NORMAL_UNDEFINED
        return out
