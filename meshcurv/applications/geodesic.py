r"""Geodesic distance on a triangle mesh: the heat method, edge Dijkstra, and geodesic balls.

Heat method (Crane, Weischedel, Wardetzky 2013)
-----------------------------------------------
Three sparse steps, with ``L`` the cotangent Laplacian (:func:`meshcurv.cotangent_laplacian`,
``(L u)_i = 1/2 sum_j (cot a_ij + cot b_ij) (u_j - u_i)``) and ``M = diag(A_i)`` the mixed
Voronoi areas (:func:`meshcurv.mixed_area`):

.. math::

    (M - t L)\,u = \delta_\gamma, \qquad
    X = -\frac{\nabla u}{|\nabla u|}\ \text{(per face)}, \qquad
    L\,\phi = \nabla\cdot X

1. diffuse heat from the sources for a short time ``t = m h^2`` (``h`` the mean edge length,
   ``m = 1`` by default), one backward Euler step;
2. normalise its gradient in every face: ``grad u = 1/(2 A_f) sum_i u_i (N_f x e_i)``, ``e_i``
   the edge opposite corner ``i`` taken counter-clockwise;
3. find the function whose gradient is closest to ``X``: a Poisson equation whose right-hand side
   is the integrated divergence
   ``(div X)_i = 1/2 sum_f [cot theta_1 (e_1 . X_f) + cot theta_2 (e_2 . X_f)]`` (``e_1, e_2``
   the edges of face ``f`` leaving vertex ``i``, ``theta_1, theta_2`` the opposite angles);
   ``phi`` is shifted so that its smallest value on the sources is 0.

Both matrices depend only on the mesh, so :class:`HeatGeodesics` factorises them once (SuperLU
in nested-dissection order, :mod:`meshcurv.mesh.ordering`) and every further source costs two pairs
of triangular solves. On each connected component
``L`` is pinned at one vertex (its null space is the constants); components without a source get
``inf``. The boundary condition of the heat step is Neumann (the natural one of ``M - t L``);
``boundary="average"`` averages it with the Dirichlet solution (``u = 0`` on the boundary), as
the article recommends for meshes with boundary.

Edge Dijkstra
-------------
:func:`edge_distance` is the exact shortest path *along mesh edges* (scipy's Dijkstra); it
over-estimates the geodesic distance (by up to ~8% on a regular grid, more on a skewed one) but
is exact for the edge graph, cheap for small radii (``max_distance``) and needs no solve.

Geodesic balls
--------------
:func:`.geodesic_ball_neighbourhood` gathers, for every vertex ``v``, the vertices within geodesic
distance ``r`` -- the ``neighbourhood="geodesic"`` choice of the estimators' ``radius=``. It
runs a small Dijkstra from every vertex, where a vertex is reached either along an edge or across
a face whose other two corners are already settled, by unfolding the triangle into the plane and
measuring from the virtual source (Kimmel and Sethian 1998; Novotni and Klein 2002): with
``A, B`` at planar positions ``(0, 0), (c, 0)`` and distances ``d_A, d_B``, the virtual source is
``s = ((d_A^2 - d_B^2 + c^2) / 2c, -sqrt(d_A^2 - s_x^2))`` and ``d_C = |C - s|`` when the segment
``s C`` crosses ``A B``. That update is exact on a flat mesh and first-order accurate on a curved
one, and is much closer to the geodesic distance than edge paths.

References
----------
K. Crane, C. Weischedel, M. Wardetzky, "Geodesics in Heat: A New Approach to Computing Distance
Based on Heat Flow", ACM Transactions on Graphics 32(5), 2013. doi:10.1145/2516971.2516977

R. Kimmel, J. A. Sethian, "Computing geodesic paths on manifolds", PNAS 95(15), 1998.

M. Novotni, R. Klein, "Computing geodesic distances on triangular meshes", WSCG 2002.
"""

from __future__ import annotations

import math
import numbers

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph

from .._jit import kernel
from .._validate import check_mesh
from ..api import cotangent_laplacian, face_geometry, mean_edge_length, mixed_area
from ..config import SEPARATE_SOURCES_MAX
from ..estimators.neighbourhoods import geodesic_ball_neighbourhood
from ..mesh.adjacency import MeshAdjacency, build_adjacency
from ..mesh.ordering import SPDFactor, nested_dissection_order

__all__ = [
    "HeatGeodesics",
    "distance",
    "edge_distance",
    "geodesic_ball",
    "geodesic_ball_neighbourhood",
]

_BOUNDARY_CONDITIONS = ("neumann", "average")


def _suborder(order: np.ndarray, keep: np.ndarray, n: int) -> np.ndarray:
    """``order`` restricted to the vertices ``keep``, numbered as positions in ``keep``."""
    position = np.full(n, -1, np.int64)
    position[keep] = np.arange(keep.size)
    sub = position[order]
    return sub[sub >= 0]


# --- heat method kernels ---------------------------------------------------------------------


@kernel
def normalized_gradient_kernel(V, F, normals, areas, u):
    r"""``X_f = -grad u / |grad u|`` in every face (0 in degenerate or flat-``u`` faces).

    .. math:: \nabla u = \frac{1}{2 A_f} \sum_i u_i\, (N_f \times e_i)
    """
    m = F.shape[0]
    X = np.zeros((m, 3))
    for f in range(m):
        if not areas[f] > 0.0:
            continue
        nx, ny, nz = normals[f, 0], normals[f, 1], normals[f, 2]
        gx = gy = gz = 0.0
        for c in range(3):
            i = F[f, c]
            j = F[f, (c + 1) % 3]
            k = F[f, (c + 2) % 3]
            ex = V[k, 0] - V[j, 0]  # edge opposite corner c, counter-clockwise
            ey = V[k, 1] - V[j, 1]
            ez = V[k, 2] - V[j, 2]
            gx += u[i] * (ny * ez - nz * ey)
            gy += u[i] * (nz * ex - nx * ez)
            gz += u[i] * (nx * ey - ny * ex)
        big = max(abs(gx), abs(gy), abs(gz))  # u may be near 1e280: scale before squaring
        if not (big > 0.0 and math.isfinite(big)):
            continue
        gx, gy, gz = gx / big, gy / big, gz / big
        norm = math.sqrt(gx * gx + gy * gy + gz * gz)
        if norm > 0.0:
            X[f, 0] = -gx / norm
            X[f, 1] = -gy / norm
            X[f, 2] = -gz / norm
    return X


@kernel
def integrated_divergence_kernel(V, F, cots, X, n):
    r"""Integrated divergence of the face field ``X`` at every vertex.

    .. math:: (\nabla\cdot X)_i = \tfrac12 \sum_f \cot\theta_1\,(e_1\cdot X_f)
              + \cot\theta_2\,(e_2\cdot X_f)

    with ``e_1 = p_j - p_i``, ``e_2 = p_k - p_i`` and ``theta_1`` the angle at ``k`` (opposite
    ``e_1``), ``theta_2`` the angle at ``j``.
    """
    div = np.zeros(n)
    for f in range(F.shape[0]):
        for c in range(3):
            i = F[f, c]
            j = F[f, (c + 1) % 3]
            k = F[f, (c + 2) % 3]
            e1 = (V[j, 0] - V[i, 0]) * X[f, 0] + (V[j, 1] - V[i, 1]) * X[f, 1]
            e1 += (V[j, 2] - V[i, 2]) * X[f, 2]
            e2 = (V[k, 0] - V[i, 0]) * X[f, 0] + (V[k, 1] - V[i, 1]) * X[f, 1]
            e2 += (V[k, 2] - V[i, 2]) * X[f, 2]
            div[i] += 0.5 * (cots[f, (c + 2) % 3] * e1 + cots[f, (c + 1) % 3] * e2)
    return div


class HeatGeodesics:
    """Heat-method geodesic distance with both factorisations computed once for the mesh.

    Parameters
    ----------
    vertices : (n, 3) array_like of float
    faces : (m, 3) array_like of int
    time_factor : float, default 1.0
        ``m`` in the heat time ``t = m h^2`` (``h`` the mean edge length). Larger values give
        smoother, less accurate distances.
    boundary : {"neumann", "average"}, default "neumann"
        Boundary condition of the heat step on meshes with boundary: Neumann, or the mean of
        the Neumann and Dirichlet solutions (one more factorisation; better near the boundary).

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
    >>> s = icosphere(4)
    >>> heat = HeatGeodesics(s.vertices, s.faces)
    >>> d = heat.distance(0)
    >>> bool(abs(d.max() - np.pi) < 0.05)   # the antipode of a unit sphere is pi away
    True
    """

    def __init__(self, vertices, faces, *, time_factor: float = 1.0, boundary: str = "neumann"):
        V, F = check_mesh(vertices, faces)
        if isinstance(time_factor, bool) or not isinstance(time_factor, numbers.Real):
            raise TypeError(f"time_factor must be a positive number; got {time_factor!r}")
        if not (math.isfinite(time_factor) and time_factor > 0):
            raise ValueError(f"time_factor must be a positive finite number; got {time_factor}")
        if boundary not in _BOUNDARY_CONDITIONS:
            raise ValueError(f"boundary must be one of {_BOUNDARY_CONDITIONS}; got {boundary!r}")
        n = V.shape[0]
        self.vertices, self.faces, self.n_vertices = V, F, n
        adjacency = build_adjacency(F, n)
        self.mean_edge_length = mean_edge_length(V, F, adjacency=adjacency)
        self.time = float(time_factor) * self.mean_edge_length**2
        # computed on the mesh divided by the power of two nearest its mean edge length: the
        # steps see edges of length ~1 whatever the units (no overflow of the heat source or
        # of gradients at 1e15 or 1e-100), and distances scale exactly with the mesh
        self._unit = _length_unit(self.mean_edge_length)
        U = V / self._unit
        g = face_geometry(U, F)
        self._normals, self._areas, self._cots = g.normals, g.areas, g.cots
        self._unit_vertices = U
        L = cotangent_laplacian(U, F)
        area = mixed_area(U, F)
        lonely = ~(area > 0)  # isolated vertices: their own component, identity rows
        area = np.where(lonely, 1.0, area)
        self._source_scale = 1e280 * float(area.min()) if n else 1.0
        order = nested_dissection_order(U, adjacency.vv_indptr, adjacency.vv_indices)
        heat = (scipy.sparse.diags(area) - (self.time / self._unit**2) * L).tocsr()
        self._heat = SPDFactor(heat, order)
        self._dirichlet = None
        boundary_vertices = adjacency.is_boundary
        if boundary == "average" and boundary_vertices.any():
            inner = np.flatnonzero(~boundary_vertices)
            self._inner = inner
            self._dirichlet = SPDFactor(heat[inner][:, inner], _suborder(order, inner, n))
        # one pinned vertex per connected component makes -L positive definite
        n_comp, self.component = scipy.sparse.csgraph.connected_components(
            _edge_graph(F, n), directed=False
        )
        pinned = np.zeros(n, bool)
        pinned[np.unique(self.component, return_index=True)[1]] = True
        self._free = np.flatnonzero(~pinned)
        poisson = (-L)[self._free][:, self._free].tocsr()
        if lonely.any():
            poisson = poisson + scipy.sparse.diags(lonely[self._free].astype(float))
        self._poisson = SPDFactor(poisson, _suborder(order, self._free, n))

    def _check_sources(self, sources) -> np.ndarray:
        s = np.atleast_1d(np.asarray(sources))
        if s.ndim != 1 or s.size == 0 or s.dtype.kind not in "iu":
            raise ValueError(
                f"sources must be a vertex index or a non-empty 1-D array of them; got {sources!r}"
            )
        if s.min() < 0 or s.max() >= self.n_vertices:
            raise ValueError(
                f"sources must be vertex indices in [0, {self.n_vertices - 1}]; got "
                f"{int(s.min())}..{int(s.max())}"
            )
        return s.astype(np.int64)

    def heat(self, sources) -> np.ndarray:
        """Step 1: the heat ``u`` after time ``t`` from the sources (``(n,)`` float64).

        The heat falls by a factor of about 2.6 per ring of edges (for ``t = h^2``), so from a
        unit source it would underflow to 0 some 740 rings away (a 1M-vertex sphere is ~800
        rings across) and the direction of its gradient would be lost. Only that direction is
        used, so the sources are scaled to put ``u`` at the top of the float64 range
        (``u <= delta_s / A_s``, diagonal dominance): ``delta_s = 1e280 min(A)``, which gives
        about 1400 rings.
        """
        s = self._check_sources(sources)
        delta = np.zeros(self.n_vertices)
        delta[s] = self._source_scale
        u = self._heat.solve(delta)
        if self._dirichlet is not None:
            ud = np.zeros(self.n_vertices)
            ud[self._inner] = self._dirichlet.solve(delta[self._inner])
            u = 0.5 * (u + ud)
        return u

    def distance(self, sources) -> np.ndarray:
        """Geodesic distance of every vertex to the nearest source.

        Parameters
        ----------
        sources : int or (k,) array_like of int
            Source vertex indices.

        Returns
        -------
        (n,) float64
            0 at the sources, ``inf`` on components without a source, nowhere above the
            distance along the edges (:func:`edge_distance`, an upper bound of the geodesic
            distance).

        Notes
        -----
        Up to :data:`~meshcurv.config.SEPARATE_SOURCES_MAX` sources are solved one by one and
        the nearest taken (one heat and one Poisson solve each; the factorisations are
        shared): solved together, the heat of one source shifts the distance near another
        (icosphere of 2562 vertices, 3 and 7 sources: largest error 0.088 and 0.13 together,
        0.019 one by one). More sources are solved together, bounded by the edge paths.
        """
        s = np.unique(self._check_sources(sources))
        if 1 < s.size <= SEPARATE_SOURCES_MAX:
            nearest = np.min([self._heat_distance(s[i : i + 1]) for i in range(s.size)], axis=0)
        else:
            nearest = self._heat_distance(s)
        # no point is farther from the sources than along the edges (Dijkstra bounds the
        # geodesic distance from above); with many sources solved together the heat solution
        # is not 0 at every one of them, and the bound makes it 0 there
        along_edges = edge_distance(self._unit_vertices, self.faces, s)
        return np.minimum(nearest, along_edges) * self._unit

    def _heat_distance(self, s: np.ndarray) -> np.ndarray:
        """Steps 1-3 for the sources ``s`` together, in the mesh's length unit."""
        U, F = self._unit_vertices, self.faces
        X = normalized_gradient_kernel(U, F, self._normals, self._areas, self.heat(s))
        div = integrated_divergence_kernel(U, F, self._cots, X, self.n_vertices)
        phi = np.zeros(self.n_vertices)
        phi[self._free] = self._poisson.solve(-div[self._free])
        out = np.full(self.n_vertices, np.inf)
        comp = self.component
        for c in np.unique(comp[s]):
            members = comp == c
            out[members] = phi[members] - phi[s[comp[s] == c]].min()
        return out


def _length_unit(length: float) -> float:
    """The power of two nearest ``length`` (1 for 0, inf or NaN): dividing by it is exact."""
    if not (math.isfinite(length) and length > 0.0):
        return 1.0
    return math.ldexp(1.0, round(math.log2(length)))


def distance(vertices, faces, sources, *, time_factor: float = 1.0, boundary: str = "neumann"):
    """Heat-method geodesic distance to the nearest of ``sources`` (see :class:`HeatGeodesics`).

    For many source sets on one mesh build a :class:`HeatGeodesics` once and call its
    :meth:`~HeatGeodesics.distance`: the factorisations are the expensive part.

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
    >>> s = icosphere(3)
    >>> d = distance(s.vertices, s.faces, [0])
    >>> float(d[0])
    0.0
    """
    return HeatGeodesics(vertices, faces, time_factor=time_factor, boundary=boundary).distance(
        sources
    )


def _edge_graph(
    F: np.ndarray, n: int, weights: np.ndarray | None = None
) -> scipy.sparse.csr_matrix:
    rows = np.concatenate([F[:, 0], F[:, 1], F[:, 2]])
    cols = np.concatenate([F[:, 1], F[:, 2], F[:, 0]])
    w = np.ones(rows.size) if weights is None else weights
    g = scipy.sparse.coo_matrix((w, (rows, cols)), shape=(n, n)).tocsr()
    return g.maximum(g.T)


def edge_distance(vertices, faces, sources, *, max_distance: float = np.inf) -> np.ndarray:
    """Shortest-path distance along mesh edges to the nearest source (Dijkstra, exact on edges).

    Parameters
    ----------
    vertices : (n, 3) array_like of float
    faces : (m, 3) array_like of int
    sources : int or (k,) array_like of int
    max_distance : float, default inf
        Stop the search here (vertices further away get ``inf``): cheap for small radii.

    Returns
    -------
    (n,) float64
        An upper bound of the geodesic distance, exact for paths that follow edges.

    Examples
    --------
    >>> V = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    >>> edge_distance(V, [[0, 1, 2], [0, 2, 3]], 0).round(3).tolist()
    [0.0, 1.0, 1.414, 1.0]
    """
    V, F = check_mesh(vertices, faces)
    n = V.shape[0]
    s = np.atleast_1d(np.asarray(sources))
    if s.ndim != 1 or s.size == 0 or s.dtype.kind not in "iu" or s.min() < 0 or s.max() >= n:
        raise ValueError(f"sources must be vertex indices in [0, {n - 1}]; got {sources!r}")
    length = np.linalg.norm(V[np.roll(F, -1, axis=1)] - V[F], axis=2)  # edge c -> c+1
    # a zero-length edge would vanish from the sparse graph: give it the smallest positive length
    w = np.maximum(np.concatenate([length[:, 0], length[:, 1], length[:, 2]]), 1e-300)
    graph = _edge_graph(F, n, w)
    return scipy.sparse.csgraph.dijkstra(
        graph, directed=False, indices=s, min_only=True, limit=float(max_distance)
    )


def geodesic_ball(vertices, faces, radius: float, *, adjacency: MeshAdjacency | None = None):
    """Every vertex's geodesic ball of the given radius, as CSR arrays.

    Parameters
    ----------
    vertices : (n, 3) array_like of float
    faces : (m, 3) array_like of int
    radius : float
        Geodesic radius (units of ``vertices``).
    adjacency : MeshAdjacency, optional
        Reused connectivity.

    Returns
    -------
    indptr : (n + 1,) int64
    indices : (nnz,) int64
        Members of the ball of ``v``: ``indices[indptr[v]:indptr[v + 1]]``, ``v`` first.
    dist : (nnz,) float64
        Their geodesic distance to ``v`` (fast-marching-style unfolding; exact on flat meshes).

    Examples
    --------
    >>> V = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    >>> indptr, indices, dist = geodesic_ball(V, [[0, 1, 2], [0, 2, 3]], 1.2)
    >>> indices[indptr[0]:indptr[1]].tolist()
    [0, 1, 3]
    """
    V, F = check_mesh(vertices, faces)
    if isinstance(radius, bool) or not isinstance(radius, numbers.Real):
        raise TypeError(f"radius must be a positive number (a length); got {radius!r}")
    if not (math.isfinite(radius) and radius > 0):
        raise ValueError(f"radius must be a positive finite length; got {radius}")
    if adjacency is None:
        adjacency = build_adjacency(F, V.shape[0])
    return geodesic_ball_neighbourhood(
        V, adjacency.faces, adjacency.vf_indptr, adjacency.vf_indices, float(radius)
    )
