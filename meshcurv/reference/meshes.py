"""Generated example meshes with their analytic curvature, for tests, benchmarks and demos.

Every generator returns an :class:`ExampleMesh`: the triangle mesh ``(vertices, faces)`` together
with the exact curvature of the smooth surface it samples, evaluated at every vertex. All
generators are vectorised numpy (no per-vertex Python loops), so meshes with about a million
vertices take a second or two.

Conventions
-----------
* Faces are wound counter-clockwise seen from outside, so ``(p1 - p0) x (p2 - p0)`` points along
  the outward normal ``n``. Open height fields ``z = f(x, y)`` are wound counter-clockwise seen
  from ``+z`` (their normal points up).
* Shape operator ``S`` defined by ``dn = S dp``: the change of the unit normal along the surface.
  Its eigenvalues are the principal curvatures ``k1 >= k2`` with unit tangent eigenvectors
  ``dir1``, ``dir2`` (defined up to sign); ``H = (k1 + k2) / 2`` and ``K = k1 k2``. With this
  convention a sphere of radius ``r`` with the outward normal has ``k1 = k2 = H = 1/r`` and
  ``K = 1/r^2``, and the bowl ``z = (x^2 + y^2)/2`` with the upward normal has ``k1 = k2 = H = -1``
  and ``K = +1`` at the origin.
* At umbilic points (``k1 == k2``, e.g. everywhere on a sphere) the principal directions are not
  defined. The generators still return an orthonormal pair of tangent vectors there (the
  eigenvectors the numerical decomposition happens to produce), so ``dir1``/``dir2`` are never
  NaN for the meshes in this module; compare directions only where ``|k1 - k2|`` is large.

References
----------
.. [1] M. P. do Carmo, *Differential Geometry of Curves and Surfaces*, Prentice-Hall, 1976,
   Sec. 3-2 and 3-3 (shape operator, principal curvatures, Gaussian and mean curvature).
.. [2] R. Goldman, "Curvature formulas for implicit curves and surfaces", *Computer Aided
   Geometric Design* 22(7), 2005, pp. 632-658.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

__all__ = [
    "EXAMPLES",
    "ExampleMesh",
    "capsule",
    "cylinder",
    "ellipsoid",
    "example",
    "height_field",
    "icosphere",
    "icosphere_arrays",
    "regular_hexagon_fan",
    "torus",
    "two_spheres",
]


@dataclass(frozen=True, eq=False)
class ExampleMesh:
    """A triangle mesh sampled from a smooth surface, with the surface's curvature per vertex.

    Attributes
    ----------
    name : str
        Short name of the surface (``"sphere"``, ``"torus"``, ...).
    vertices : (n, 3) float64
        Vertex positions; every vertex lies on the smooth surface (to rounding).
    faces : (m, 3) int64
        Triangles, wound counter-clockwise seen from the side the normal points to.
    gaussian : (n,) float64
        Analytic Gaussian curvature ``K = k1 k2`` at each vertex.
    mean : (n,) float64
        Analytic mean curvature ``H = (k1 + k2) / 2`` (sign convention: module docstring).
    k1, k2 : (n,) float64
        Analytic principal curvatures, ``k1 >= k2``.
    dir1, dir2 : (n, 3) float64
        Unit tangent principal directions of ``k1`` and ``k2`` (defined up to sign; arbitrary
        but orthonormal at umbilics). NaN rows are allowed where a direction is undefined.
    interior : (n,) bool
        Vertices at which comparing a discrete estimate with the analytic values is meaningful:
        all vertices of closed meshes; open meshes exclude their boundary vertices.
    params : dict
        The generator's arguments.

    Notes
    -----
    The dataclass is frozen, but numpy arrays are mutable: treat the arrays as read-only.
    Equality is identity (``eq=False``), because element-wise array comparison has no single
    truth value.
    """

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    gaussian: np.ndarray
    mean: np.ndarray
    k1: np.ndarray
    k2: np.ndarray
    dir1: np.ndarray
    dir2: np.ndarray
    interior: np.ndarray
    params: dict = field(default_factory=dict)

    def __post_init__(self):
        n = self.vertices.shape[0]
        if self.vertices.shape != (n, 3) or self.faces.ndim != 2 or self.faces.shape[1] != 3:
            raise ValueError("vertices must be (n, 3) and faces (m, 3)")
        for name in ("gaussian", "mean", "k1", "k2", "interior"):
            if getattr(self, name).shape != (n,):
                raise ValueError(f"{name} must have shape ({n},)")
        for name in ("dir1", "dir2"):
            if getattr(self, name).shape != (n, 3):
                raise ValueError(f"{name} must have shape ({n}, 3)")

    @property
    def n_vertices(self) -> int:
        """Number of vertices ``n``."""
        return int(self.vertices.shape[0])

    @property
    def n_faces(self) -> int:
        """Number of triangles ``m``."""
        return int(self.faces.shape[0])

    def euler_characteristic(self) -> int:
        """Return ``V - E + F``, counting the unique undirected edges of the faces."""
        return self.n_vertices - _unique_edges(self.faces).shape[0] + self.n_faces

    def scaled(self, s: float) -> ExampleMesh:
        """Return the mesh scaled by ``s > 0`` about the origin, with the curvatures rescaled.

        Positions become ``s p``; ``k1, k2, H`` become ``k / s`` and ``K`` becomes ``K / s^2``;
        directions, faces and ``interior`` are unchanged. ``params["scale"]`` accumulates ``s``.

        Raises
        ------
        ValueError
            if ``s`` is not a positive finite number (a negative scale would reverse the
            orientation).
        """
        s = float(s)
        if not np.isfinite(s) or s <= 0.0:
            raise ValueError(f"scale must be a positive finite number; got {s}")
        params = dict(self.params)
        params["scale"] = params.get("scale", 1.0) * s
        return replace(
            self,
            vertices=self.vertices * s,
            gaussian=self.gaussian / (s * s),
            mean=self.mean / s,
            k1=self.k1 / s,
            k2=self.k2 / s,
            params=params,
        )

    def with_vertices(self, vertices) -> ExampleMesh:
        """Return a copy with new vertex positions and the *same* analytic fields.

        Useful for perturbation tests (noise, reordering of floating-point error): the analytic
        values remain those of the original vertices, so they are only a reference for small
        displacements.

        Parameters
        ----------
        vertices : (n, 3) array_like of float
            New positions, same number of vertices.
        """
        V = np.ascontiguousarray(vertices, dtype=np.float64)
        if V.shape != self.vertices.shape:
            raise ValueError(f"vertices must have shape {self.vertices.shape}; got {V.shape}")
        return replace(self, vertices=V)


# ---------------------------------------------------------------------------------------------
# helpers


def _normalize_rows(A: np.ndarray) -> np.ndarray:
    return A / np.linalg.norm(A, axis=1, keepdims=True)


def _unique_edges(F: np.ndarray) -> np.ndarray:
    """Return the unique undirected edges ``(E, 2)`` (smaller index first) of ``F``."""
    E = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    E = np.sort(E, axis=1)
    E = E[E[:, 0] != E[:, 1]]
    return np.unique(E, axis=0)


def _tangent_frame(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Orthonormal tangent frame ``(t1, t2)`` for unit normals ``n`` of shape ``(k, 3)``.

    ``t1 = normalize(n x e_a)`` with ``e_a`` the coordinate axis of smallest ``|n_a|`` (ties to
    the lowest index), ``t2 = n x t1``. This is the same frame as the reference fit uses.
    """
    a = np.argmin(np.abs(n), axis=1)
    e = np.zeros_like(n)
    e[np.arange(n.shape[0]), a] = 1.0
    t1 = _normalize_rows(np.cross(n, e))
    t2 = np.cross(n, t1)
    return t1, t2


def _principal_from_implicit(grad: np.ndarray, hess: np.ndarray):
    """Principal curvatures and directions of the level set ``g = 0`` with normal ``grad g``.

    With ``n = grad g / |grad g|`` one has ``dn = (I - n n^T) Hess(g) dp / |grad g|``, so in an
    orthonormal tangent frame ``T = [t1 t2]`` (see :func:`_tangent_frame`) the shape operator is
    the symmetric 2x2 matrix ``S = T^T Hess(g) T / |grad g| = [[p, q], [q, s]]`` ([2]_, Sec. 4).
    Its eigenvalues are ``(p + s)/2 +- sqrt(((p - s)/2)^2 + q^2)`` and the ``k1`` eigenvector
    makes the angle ``atan2(2 q, p - s) / 2`` with ``t1`` (``t1`` itself at umbilics).

    Parameters
    ----------
    grad : (k, 3) float64
        Gradient of ``g`` at the points (pointing to the side the normal should point to).
    hess : (k, 3, 3) or (3, 3) float64
        Hessian of ``g`` at the points.

    Returns
    -------
    k1, k2 : (k,) float64
    dir1, dir2 : (k, 3) float64
    """
    glen = np.linalg.norm(grad, axis=1)
    t1, t2 = _tangent_frame(grad / glen[:, None])

    def form(u, w):
        return np.einsum("ki,...ij,kj->k", u, hess, w) / glen

    p, q, s = form(t1, t1), form(t1, t2), form(t2, t2)
    # closed-form eigen-decomposition of the symmetric 2x2 matrix [[p, q], [q, s]]
    mid = 0.5 * (p + s)
    rad = np.hypot(0.5 * (p - s), q)
    ang = 0.5 * np.arctan2(2.0 * q, p - s)  # angle of the k1 eigenvector; 0 at umbilics
    c, sn = np.cos(ang)[:, None], np.sin(ang)[:, None]
    dir1 = _normalize_rows(c * t1 + sn * t2)
    dir2 = _normalize_rows(c * t2 - sn * t1)
    return mid + rad, mid - rad, dir1, dir2


def _grid_faces(
    n_u: int, n_v: int, periodic_u: bool, periodic_v: bool, diagonal: str
) -> np.ndarray:
    """Triangles of a ``n_u x n_v`` vertex grid indexed ``i * n_v + j``.

    Each cell with corners ``a = (i, j)``, ``b = (i+1, j)``, ``c = (i+1, j+1)``, ``d = (i, j+1)``
    gives two triangles wound like ``(a, b, c)``, i.e. counter-clockwise when ``u`` runs along
    the first and ``v`` along the second axis of a right-handed frame whose third axis is the
    normal. ``diagonal="same"`` splits every cell along ``a-c``; ``"alternate"`` uses ``b-d`` on
    the cells with ``i + j`` odd (a checkerboard).
    """
    if diagonal not in ("same", "alternate"):
        raise ValueError(f"diagonal must be 'same' or 'alternate'; got {diagonal!r}")
    cu = n_u if periodic_u else n_u - 1
    cv = n_v if periodic_v else n_v - 1
    i, j = np.meshgrid(np.arange(cu), np.arange(cv), indexing="ij")
    i, j = i.ravel(), j.ravel()
    i1 = (i + 1) % n_u
    j1 = (j + 1) % n_v
    a = i * n_v + j
    b = i1 * n_v + j
    c = i1 * n_v + j1
    d = i * n_v + j1
    flip = ((i + j) % 2 == 1) if diagonal == "alternate" else np.zeros(i.shape, dtype=bool)
    t1 = np.where(flip[:, None], np.stack([a, b, d], 1), np.stack([a, b, c], 1))
    t2 = np.where(flip[:, None], np.stack([b, c, d], 1), np.stack([a, c, d], 1))
    F = np.empty((2 * i.size, 3), dtype=np.int64)
    F[0::2] = t1
    F[1::2] = t2
    return F


def _rng_offsets(rng: np.random.Generator, shape, jitter: float) -> np.ndarray:
    return rng.uniform(-jitter, jitter, size=shape)


def _from_principal(name, vertices, faces, k1, k2, dir1, dir2, *, interior, params):
    """An :class:`ExampleMesh` whose ``K = k1 k2`` and ``H = (k1 + k2) / 2``."""
    return ExampleMesh(
        name=name,
        vertices=vertices,
        faces=faces,
        gaussian=k1 * k2,
        mean=0.5 * (k1 + k2),
        k1=k1,
        k2=k2,
        dir1=dir1,
        dir2=dir2,
        interior=interior,
        params=params,
    )


def _at_least(value, name: str, least: int) -> int:
    """``value`` as an integer, checked to be ``>= least``."""
    value = int(value)
    if value < least:
        raise ValueError(f"{name} must be >= {least}; got {value}")
    return value


def _positive(value, name: str) -> float:
    """``value`` as a float, checked to be ``> 0``."""
    value = float(value)
    if not value > 0.0:
        raise ValueError(f"{name} must be positive; got {value}")
    return value


def _check_jitter(jitter: float) -> float:
    jitter = float(jitter)
    if not (0.0 <= jitter < 0.5):
        raise ValueError(f"jitter must be in [0, 0.5) (fraction of a cell); got {jitter}")
    return jitter


# ---------------------------------------------------------------------------------------------
# sphere


def _icosahedron() -> tuple[np.ndarray, np.ndarray]:
    t = (1.0 + np.sqrt(5.0)) / 2.0
    V = np.array(
        [
            [-1, t, 0],
            [1, t, 0],
            [-1, -t, 0],
            [1, -t, 0],
            [0, -1, t],
            [0, 1, t],
            [0, -1, -t],
            [0, 1, -t],
            [t, 0, -1],
            [t, 0, 1],
            [-t, 0, -1],
            [-t, 0, 1],
        ],
        dtype=np.float64,
    )
    F = np.array(
        [
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ],
        dtype=np.int64,
    )
    # make the winding outward regardless of the table above
    P = V[F]
    out = np.einsum("ij,ij->i", np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]), P.sum(axis=1))
    F[out < 0] = F[out < 0][:, ::-1]
    return _normalize_rows(V), F


def icosphere_arrays(subdivisions: int = 5, radius: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and faces of a subdivided icosahedron projected on a sphere.

    Each level splits every triangle ``(a, b, c)`` into ``(a, ab, ca)``, ``(b, bc, ab)``,
    ``(c, ca, bc)``, ``(ab, bc, ca)``, where the edge midpoints are shared between the two faces
    of an edge (deduplicated with unique edge keys), then projects all vertices on the sphere.

    Parameters
    ----------
    subdivisions : int, default 5
        Number of levels ``s >= 0``.
    radius : float, default 1.0
        Sphere radius ``r > 0``; the sphere is centred at the origin.

    Returns
    -------
    V : (10 * 4**s + 2, 3) float64
        Vertices with ``|p| = r`` (to rounding). The 12 icosahedron vertices come first, then the
        midpoints of each level in the order of their sorted edge keys.
    F : (20 * 4**s, 3) int64
        Triangles wound counter-clockwise seen from outside.
    """
    subdivisions = _at_least(subdivisions, "subdivisions", 0)
    radius = _positive(radius, "radius")
    V, F = _icosahedron()
    for _ in range(subdivisions):
        n = V.shape[0]
        E = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])  # (3m, 2): ab, bc, ca
        lo = np.minimum(E[:, 0], E[:, 1])
        hi = np.maximum(E[:, 0], E[:, 1])
        keys, first, inverse = np.unique(lo * n + hi, return_index=True, return_inverse=True)
        mids = 0.5 * (V[lo[first]] + V[hi[first]])
        m = F.shape[0]
        ab = n + inverse[:m]
        bc = n + inverse[m : 2 * m]
        ca = n + inverse[2 * m :]
        a, b, c = F[:, 0], F[:, 1], F[:, 2]
        F = np.concatenate(
            [
                np.stack([a, ab, ca], 1),
                np.stack([b, bc, ab], 1),
                np.stack([c, ca, bc], 1),
                np.stack([ab, bc, ca], 1),
            ]
        ).astype(np.int64)
        V = _normalize_rows(np.concatenate([V, mids]))
    return np.ascontiguousarray(V * radius), np.ascontiguousarray(F)


def _sphere_fields(V: np.ndarray, center: np.ndarray, radius: float) -> dict:
    n = V.shape[0]
    k = np.full(n, 1.0 / radius)
    t1, t2 = _tangent_frame(_normalize_rows(V - center))
    return dict(
        gaussian=k * k,
        mean=k.copy(),
        k1=k,
        k2=k.copy(),
        dir1=t1,
        dir2=t2,
        interior=np.ones(n, dtype=bool),
    )


def icosphere(subdivisions: int = 5, radius: float = 1.0) -> ExampleMesh:
    """Sphere of radius ``r`` as a subdivided icosahedron (``10 * 4**s + 2`` vertices).

    Analytic values: ``k1 = k2 = H = 1/r``, ``K = 1/r^2`` everywhere. Every point is umbilic, so
    ``dir1, dir2`` are just an orthonormal tangent frame (see :func:`icosphere_arrays` for the
    construction; ``s = 5`` gives 10242 vertices).
    """
    V, F = icosphere_arrays(subdivisions, radius)
    return ExampleMesh(
        name="sphere",
        vertices=V,
        faces=F,
        params=dict(subdivisions=int(subdivisions), radius=float(radius)),
        **_sphere_fields(V, np.zeros(3), float(radius)),
    )


def two_spheres(subdivisions: int = 3, radius: float = 1.0, offset: float = 3.0) -> ExampleMesh:
    """Two disjoint icospheres in one mesh (two connected components, Euler characteristic 4).

    The spheres have radius ``r`` and centres ``(-offset/2, 0, 0)`` and ``(+offset/2, 0, 0)``;
    the second sphere's vertex indices follow the first's. Analytic values as for
    :func:`icosphere`.

    Raises
    ------
    ValueError
        if ``offset <= 2 r`` (the spheres would touch or overlap).
    """
    radius, offset = float(radius), float(offset)
    if not offset > 2.0 * radius:
        raise ValueError(f"offset must exceed 2 * radius = {2 * radius}; got {offset}")
    V0, F0 = icosphere_arrays(subdivisions, radius)
    c = np.array([0.5 * offset, 0.0, 0.0])
    V = np.concatenate([V0 - c, V0 + c])
    F = np.concatenate([F0, F0 + V0.shape[0]])
    centers = np.concatenate([np.tile(-c, (V0.shape[0], 1)), np.tile(c, (V0.shape[0], 1))])
    return ExampleMesh(
        name="two_spheres",
        vertices=V,
        faces=F,
        params=dict(subdivisions=int(subdivisions), radius=radius, offset=offset),
        **_sphere_fields(V, centers, radius),
    )


# ---------------------------------------------------------------------------------------------
# ellipsoid


def ellipsoid(subdivisions: int = 4, axes=(3.0, 2.0, 1.0)) -> ExampleMesh:
    r"""Ellipsoid ``x^2/a^2 + y^2/b^2 + z^2/c^2 = 1``: the unit icosphere scaled by the semi-axes.

    Scaling stretches the triangles, so with unequal axes many are obtuse (on purpose).

    Analytic values come from the implicit function ``g = x^2/a^2 + y^2/b^2 + z^2/c^2 - 1`` with
    the outward normal ``n = grad g / |grad g|``: the shape operator is the Hessian
    ``diag(2/a^2, 2/b^2, 2/c^2)`` restricted to the tangent plane and divided by ``|grad g|``;
    its eigen-decomposition gives ``k1 >= k2 > 0`` and ``dir1, dir2``; ``K = k1 k2``,
    ``H = (k1 + k2)/2``. The Gaussian curvature agrees with the closed form

    .. math:: K = \frac{1}{a^2 b^2 c^2 (x^2/a^4 + y^2/b^4 + z^2/c^4)^2}.

    For ``a > b > c`` there are four umbilics in the ``xz``-plane, where the directions are
    arbitrary.

    Parameters
    ----------
    subdivisions : int, default 4
        Icosphere levels (``10 * 4**s + 2`` vertices).
    axes : (3,) float, default (3.0, 2.0, 1.0)
        Semi-axes ``(a, b, c)``, all positive.
    """
    a, b, c = (float(x) for x in axes)
    if not (a > 0 and b > 0 and c > 0):
        raise ValueError(f"axes must be positive; got {axes}")
    U, F = icosphere_arrays(subdivisions, 1.0)
    inv2 = np.array([1.0 / a**2, 1.0 / b**2, 1.0 / c**2])
    V = U * np.array([a, b, c])
    grad = 2.0 * V * inv2
    hess = np.diag(2.0 * inv2)
    k1, k2, d1, d2 = _principal_from_implicit(grad, hess)
    return _from_principal(
        "ellipsoid", np.ascontiguousarray(V), F, k1, k2, d1, d2,
        interior=np.ones(V.shape[0], dtype=bool),
        params=dict(subdivisions=int(subdivisions), axes=(a, b, c)),
    )  # fmt: skip


# ---------------------------------------------------------------------------------------------
# torus and cylinder


def torus(
    n_major: int = 120,
    n_minor: int = 60,
    major_radius: float = 3.0,
    minor_radius: float = 1.0,
    diagonal: str = "same",
    jitter: float = 0.0,
    seed: int | None = 0,
) -> ExampleMesh:
    r"""Torus of revolution about the ``z``-axis on an ``n_major x n_minor`` parameter grid.

    Vertex ``(i, j)`` (index ``i * n_minor + j``) sits at ``phi = 2 pi i / n_major`` (around the
    axis) and ``theta = 2 pi j / n_minor`` (around the tube):

    .. math:: p = ((R + r\cos\theta)\cos\phi,\ (R + r\cos\theta)\sin\phi,\ r\sin\theta).

    Analytic values (outward normal ``n = (cos theta cos phi, cos theta sin phi, sin theta)``):
    ``k1 = 1/r`` along ``theta`` (around the tube), ``k2 = cos(theta)/(R + r cos theta)`` along
    ``phi`` (``k1 > k2`` because ``R > r``),

    .. math:: K = \frac{\cos\theta}{r (R + r\cos\theta)}, \qquad
              H = \frac{R + 2 r\cos\theta}{2 r (R + r\cos\theta)},

    with ``theta, phi`` recovered from the actual vertex positions (after jitter).

    Parameters
    ----------
    n_major, n_minor : int
        Number of vertices around the axis and around the tube (each >= 3).
    major_radius, minor_radius : float
        ``R > r > 0``.
    diagonal : {"same", "alternate"}
        Split every grid quad along the same diagonal, or alternate diagonals in a checkerboard.
    jitter : float, default 0.0
        Move each vertex in ``(phi, theta)`` by independent uniform offsets in
        ``[-jitter, jitter]`` times the cell size; must be in ``[0, 0.5)``. Vertices stay
        exactly on the torus.
    seed : int or None, default 0
        Seed of ``numpy.random.default_rng`` used for the jitter.
    """
    n_major, n_minor = int(n_major), int(n_minor)
    R, r = float(major_radius), float(minor_radius)
    if n_major < 3 or n_minor < 3:
        raise ValueError("n_major and n_minor must be >= 3")
    if not (R > r > 0):
        raise ValueError(f"need major_radius > minor_radius > 0; got R={R}, r={r}")
    jitter = _check_jitter(jitter)
    dphi, dtheta = 2 * np.pi / n_major, 2 * np.pi / n_minor
    phi, theta = np.meshgrid(np.arange(n_major) * dphi, np.arange(n_minor) * dtheta, indexing="ij")
    phi, theta = phi.ravel(), theta.ravel()
    if jitter > 0:
        rng = np.random.default_rng(seed)
        phi = phi + _rng_offsets(rng, phi.shape, jitter) * dphi
        theta = theta + _rng_offsets(rng, theta.shape, jitter) * dtheta
    rho = R + r * np.cos(theta)
    V = np.stack([rho * np.cos(phi), rho * np.sin(phi), r * np.sin(theta)], axis=1)
    F = _grid_faces(n_major, n_minor, True, True, diagonal)
    # angles from the positions actually stored
    phi = np.arctan2(V[:, 1], V[:, 0])
    theta = np.arctan2(V[:, 2], np.hypot(V[:, 0], V[:, 1]) - R)
    ct, st, cp, sp = np.cos(theta), np.sin(theta), np.cos(phi), np.sin(phi)
    rho = R + r * ct
    k1 = np.full(V.shape[0], 1.0 / r)
    k2 = ct / rho
    dir1 = np.stack([-st * cp, -st * sp, ct], axis=1)
    dir2 = np.stack([-sp, cp, np.zeros_like(sp)], axis=1)
    return ExampleMesh(
        name="torus",
        vertices=V,
        faces=F,
        gaussian=ct / (r * rho),
        mean=(R + 2 * r * ct) / (2 * r * rho),
        k1=k1,
        k2=k2,
        dir1=dir1,
        dir2=dir2,
        interior=np.ones(V.shape[0], dtype=bool),
        params=dict(
            n_major=n_major,
            n_minor=n_minor,
            major_radius=R,
            minor_radius=r,
            diagonal=diagonal,
            jitter=jitter,
            seed=seed,
        ),
    )


def cylinder(
    n_around: int = 60,
    n_along: int = 30,
    radius: float = 1.0,
    length: float = 4.0,
    diagonal: str = "same",
) -> ExampleMesh:
    """Open tube ``x^2 + y^2 = r^2``, ``-length/2 <= z <= length/2`` (no caps).

    Vertex ``(i, j)`` (index ``i * n_along + j``) is at angle ``phi = 2 pi i / n_around`` and
    height ``z = -length/2 + j * length / (n_along - 1)``. Faces are wound so that the normal
    points away from the axis. Analytic values: ``k1 = 1/r`` around (``dir1 = (-sin phi,
    cos phi, 0)``), ``k2 = 0`` along the axis (``dir2 = (0, 0, 1)``), ``H = 1/(2r)``, ``K = 0``.
    ``interior`` excludes the two boundary rings (``j = 0`` and ``j = n_along - 1``).

    Parameters
    ----------
    n_around : int, default 60
        Vertices around the axis (>= 3).
    n_along : int, default 30
        Rings of vertices along the axis (>= 2).
    radius, length : float
        Positive.
    diagonal : {"same", "alternate"}
        Quad split, as in :func:`torus`.
    """
    n_around, n_along = int(n_around), int(n_along)
    r, L = float(radius), float(length)
    if n_around < 3 or n_along < 2:
        raise ValueError("need n_around >= 3 and n_along >= 2")
    if not (r > 0 and L > 0):
        raise ValueError("radius and length must be positive")
    phi, z = np.meshgrid(
        np.arange(n_around) * (2 * np.pi / n_around),
        np.linspace(-0.5 * L, 0.5 * L, n_along),
        indexing="ij",
    )
    phi, z = phi.ravel(), z.ravel()
    cp, sp = np.cos(phi), np.sin(phi)
    V = np.stack([r * cp, r * sp, z], axis=1)
    F = _grid_faces(n_around, n_along, True, False, diagonal)
    n = V.shape[0]
    j = np.tile(np.arange(n_along), n_around)
    return ExampleMesh(
        name="cylinder",
        vertices=V,
        faces=F,
        gaussian=np.zeros(n),
        mean=np.full(n, 0.5 / r),
        k1=np.full(n, 1.0 / r),
        k2=np.zeros(n),
        dir1=np.stack([-sp, cp, np.zeros(n)], axis=1),
        dir2=np.tile([0.0, 0.0, 1.0], (n, 1)),
        interior=(j > 0) & (j < n_along - 1),
        params=dict(n_around=n_around, n_along=n_along, radius=r, length=L, diagonal=diagonal),
    )


def capsule(
    n_around: int = 48, radius: float = 1.0, length: float = 2.0, n_rings: int | None = None
) -> ExampleMesh:
    r"""Closed capsule: a cylinder of radius ``r`` and length ``L`` with two hemispherical caps.

    The axis is ``z``; the tube spans ``-L/2 <= z <= L/2``, the caps reach ``z = +-(L/2 + r)``.
    Vertex rings are spaced evenly in arc length along the meridian, every other ring turned by
    half a cell (nearly equilateral triangles), with one vertex at each pole. Analytic values:
    on the caps ``k1 = k2 = 1/r`` (``K = 1/r^2``, ``H = 1/r``), on the tube ``k1 = 1/r`` around
    and ``k2 = 0`` along the axis (``K = 0``, ``H = 1/(2r)``); rings on the seams
    ``z = +-L/2`` take the tube's values (the curvature jumps there: the surface is only
    C^1). ``dir1`` points around the axis, ``dir2 = n x dir1`` along the meridian.

    Parameters
    ----------
    n_around : int, default 48
        Vertices per ring (>= 3).
    radius, length : float
        Positive.
    n_rings : int, optional
        Rings between the poles (default: the number that makes the meridian spacing about
        ``sqrt(3)/2`` times the spacing around).
    """
    n_around = int(n_around)
    r, L = float(radius), float(length)
    if n_around < 3:
        raise ValueError(f"n_around must be >= 3; got {n_around}")
    if not (r > 0 and L > 0):
        raise ValueError("radius and length must be positive")
    total = np.pi * r + L  # meridian length, pole to pole
    if n_rings is None:
        n_rings = max(3, int(round(total / (2 * np.pi * r / n_around * np.sqrt(3) / 2))) - 1)
    n_rings = _at_least(n_rings, "n_rings", 3)
    s = np.arange(1, n_rings + 1) * total / (n_rings + 1)  # arc length from the south pole
    quarter = 0.5 * np.pi * r
    south, north = s < quarter, s > quarter + L
    alpha = np.where(south, s / r, np.where(north, (total - s) / r, 0.5 * np.pi))
    rho = r * np.sin(alpha)
    z = np.where(
        south,
        -0.5 * L - r * np.cos(alpha),
        np.where(north, 0.5 * L + r * np.cos(alpha), s - quarter - 0.5 * L),
    )
    k, i = np.meshgrid(np.arange(n_rings), np.arange(n_around), indexing="ij")
    phi = 2 * np.pi * (i + 0.5 * (k % 2)) / n_around
    ring_V = np.stack([rho[k] * np.cos(phi), rho[k] * np.sin(phi), z[k]], -1).reshape(-1, 3)
    V = np.concatenate([[[0.0, 0.0, -0.5 * L - r]], ring_V, [[0.0, 0.0, 0.5 * L + r]]])
    top = V.shape[0] - 1
    kk, ii = (
        a.ravel() for a in np.meshgrid(np.arange(n_rings - 1), np.arange(n_around), indexing="ij")
    )
    a = 1 + kk * n_around + ii
    b = 1 + kk * n_around + (ii + 1) % n_around
    c, d = a + n_around, b + n_around
    even = (kk % 2 == 0)[:, None]
    t1 = np.where(even, np.stack([a, b, c], 1), np.stack([a, b, d], 1))
    t2 = np.where(even, np.stack([b, d, c], 1), np.stack([a, d, c], 1))
    ring0 = 1 + np.arange(n_around)
    last = 1 + (n_rings - 1) * n_around + np.arange(n_around)
    fan_s = np.stack([np.zeros(n_around, np.int64), np.roll(ring0, -1), ring0], 1)
    fan_n = np.stack([np.full(n_around, top), last, np.roll(last, -1)], 1)
    F = np.concatenate([fan_s, t1, t2, fan_n]).astype(np.int64)
    n = V.shape[0]
    cap = np.concatenate([[True], (south | north)[k.ravel()], [True]])
    around = np.stack(
        [-np.sin(np.arctan2(V[:, 1], V[:, 0])), np.cos(np.arctan2(V[:, 1], V[:, 0])), np.zeros(n)],
        1,
    )
    normal = V - np.stack([np.zeros(n), np.zeros(n), np.clip(V[:, 2], -0.5 * L, 0.5 * L)], 1)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    k1 = np.full(n, 1.0 / r)
    k2 = np.where(cap, 1.0 / r, 0.0)
    return _from_principal(
        "capsule", V, F, k1, k2, around, np.cross(normal, around),
        interior=np.ones(n, dtype=bool),
        params=dict(n_around=n_around, radius=r, length=L, n_rings=n_rings),
    )  # fmt: skip


# ---------------------------------------------------------------------------------------------
# height fields

_HEIGHT_KINDS = ("saddle", "bowl")


def height_field(
    kind: str = "saddle",
    n: int = 21,
    extent: float = 1.0,
    jitter: float = 0.0,
    seed: int | None = 0,
    diagonal: str = "alternate",
) -> ExampleMesh:
    r"""Open height field ``z = f(x, y)`` on an ``n x n`` grid over ``[-extent, extent]^2``.

    ``kind="saddle"``: ``f = (x^2 - y^2)/2``; ``kind="bowl"``: ``f = (x^2 + y^2)/2``. Vertex
    ``(i, j)`` (index ``i * n + j``) has ``x = -extent + i h``, ``y = -extent + j h`` with
    ``h = 2 extent / (n - 1)``. Faces are counter-clockwise seen from ``+z``, so the normal is
    ``n = (-f_x, -f_y, 1) / W`` with ``W = sqrt(1 + f_x^2 + f_y^2)``, and

    .. math:: K = \frac{f_{xx} f_{yy} - f_{xy}^2}{W^4}, \qquad
              H = -\frac{(1 + f_y^2) f_{xx} - 2 f_x f_y f_{xy} + (1 + f_x^2) f_{yy}}{2 W^3},

    ``k1, k2 = H +- sqrt(H^2 - K)``; ``dir1, dir2`` are the eigenvectors of the shape operator of
    ``g = z - f(x, y)`` (whose gradient is the upward normal direction). The bowl has
    ``k1 = k2 = H = -1``, ``K = 1`` at the origin (an umbilic); the saddle has ``k1 = 1``,
    ``k2 = -1``, ``H = 0``, ``K = -1`` there, with ``dir1 = +-(0, 1, 0)`` (along ``y``, where the
    surface bends down, away from the upward normal) and ``dir2 = +-(1, 0, 0)``.

    Parameters
    ----------
    kind : {"saddle", "bowl"}
    n : int, default 21
        Vertices per side (>= 3).
    extent : float, default 1.0
        Half-width of the square domain.
    jitter : float, default 0.0
        Move each *interior* vertex in ``x`` and ``y`` by independent uniform offsets in
        ``[-jitter, jitter] h``; must be in ``[0, 0.5)``. ``z`` is recomputed, so vertices stay
        exactly on the surface; the boundary stays on the square.
    seed : int or None, default 0
        Seed of ``numpy.random.default_rng`` for the jitter.
    diagonal : {"alternate", "same"}
        Quad split, as in :func:`torus`.

    Notes
    -----
    ``interior`` is False on the outer ring of the grid (the mesh boundary).
    """
    if kind not in _HEIGHT_KINDS:
        raise ValueError(f"kind must be one of {_HEIGHT_KINDS}; got {kind!r}")
    n = _at_least(n, "n", 3)
    extent = _positive(extent, "extent")
    jitter = _check_jitter(jitter)
    h = 2 * extent / (n - 1)
    ii, jj = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    ii, jj = ii.ravel(), jj.ravel()
    x = -extent + ii * h
    y = -extent + jj * h
    interior = (ii > 0) & (ii < n - 1) & (jj > 0) & (jj < n - 1)
    if jitter > 0:
        rng = np.random.default_rng(seed)
        k = int(interior.sum())
        x[interior] += _rng_offsets(rng, k, jitter) * h
        y[interior] += _rng_offsets(rng, k, jitter) * h
    sy = 1.0 if kind == "bowl" else -1.0
    z = 0.5 * (x * x + sy * y * y)
    fx, fy = x, sy * y
    fxx, fyy, fxy = 1.0, sy, 0.0
    W2 = 1.0 + fx * fx + fy * fy
    W = np.sqrt(W2)
    K = (fxx * fyy - fxy * fxy) / (W2 * W2)
    H = -((1 + fy * fy) * fxx - 2 * fx * fy * fxy + (1 + fx * fx) * fyy) / (2 * W2 * W)
    disc = np.sqrt(np.maximum(H * H - K, 0.0))
    V = np.stack([x, y, z], axis=1)
    grad = np.stack([-fx, -fy, np.ones_like(fx)], axis=1)
    hess = -np.array([[fxx, fxy, 0.0], [fxy, fyy, 0.0], [0.0, 0.0, 0.0]])
    _, _, d1, d2 = _principal_from_implicit(grad, hess)
    return ExampleMesh(
        name=kind,
        vertices=V,
        faces=_grid_faces(n, n, False, False, diagonal),
        gaussian=K,
        mean=H,
        k1=H + disc,
        k2=H - disc,
        dir1=d1,
        dir2=d2,
        interior=interior,
        params=dict(kind=kind, n=n, extent=extent, jitter=jitter, seed=seed, diagonal=diagonal),
    )


# ---------------------------------------------------------------------------------------------
# small hand-checkable mesh


def regular_hexagon_fan(radius: float = 1.0, height: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Six equilateral-based triangles around a centre vertex (7 vertices, 6 faces).

    Vertex 0 is the centre ``(0, 0, height)``; vertex ``k = 1..6`` is
    ``(radius cos((k-1) pi/3), radius sin((k-1) pi/3), 0)``. Faces ``(0, k, k % 6 + 1)`` are
    counter-clockwise seen from ``+z``. With ``height = 0`` every corner angle is ``pi/3``, the
    centre has angle sum ``2 pi`` (zero angle defect) and each face has area
    ``sqrt(3)/4 radius^2``. With ``height = h`` the centre's corner angles are
    ``2 asin(radius / (2 sqrt(radius^2 + h^2)))`` each.

    Returns
    -------
    V : (7, 3) float64
    F : (6, 3) int64
    """
    ang = np.arange(6) * (np.pi / 3)
    V = np.zeros((7, 3))
    V[0, 2] = float(height)
    V[1:, 0] = radius * np.cos(ang)
    V[1:, 1] = radius * np.sin(ang)
    k = np.arange(1, 7)
    F = np.stack([np.zeros(6, dtype=np.int64), k, k % 6 + 1], axis=1).astype(np.int64)
    return V, F


# ---------------------------------------------------------------------------------------------
# named defaults

EXAMPLES: tuple[str, ...] = (
    "sphere",
    "torus",
    "ellipsoid",
    "saddle",
    "bowl",
    "cylinder",
    "two_spheres",
)

_FACTORIES = {
    "sphere": icosphere,
    "torus": torus,
    "ellipsoid": ellipsoid,
    "saddle": lambda **kw: height_field("saddle", **kw),
    "bowl": lambda **kw: height_field("bowl", **kw),
    "cylinder": cylinder,
    "two_spheres": two_spheres,
}


def example(name: str, **kwargs) -> ExampleMesh:
    """Return the named example mesh with its default parameters (overridable by keyword).

    Parameters
    ----------
    name : str
        One of :data:`EXAMPLES`: ``"sphere"`` (:func:`icosphere`, 10242 vertices), ``"torus"``
        (:func:`torus`, 7200), ``"ellipsoid"`` (:func:`ellipsoid`, 2562), ``"saddle"`` and
        ``"bowl"`` (:func:`height_field`, 441), ``"cylinder"`` (:func:`cylinder`, 1800),
        ``"two_spheres"`` (:func:`two_spheres`, 1284).
    **kwargs
        Passed to the generator, e.g. ``example("torus", jitter=0.2)``.
    """
    try:
        factory = _FACTORIES[name]
    except KeyError:
        raise ValueError(f"unknown example {name!r}; choose one of {EXAMPLES}") from None
    return factory(**kwargs)
