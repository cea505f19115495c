r"""What is wrong with a mesh, in numbers: :func:`inspect_mesh` and its :class:`MeshReport`.

The report counts every defect that changes how meshcurv treats a vertex (see
:mod:`meshcurv.flags`) and the topology that explains them:

.. math::

    \chi = V - E + F, \qquad \chi_c = 2 - 2 g_c - b_c

per connected component ``c`` with ``b_c`` boundary loops, so the genus ``g_c`` of a component is
reported where the formula holds: the component is manifold (no edge with three or more faces, no
bow-tie vertex) and orientable. Isolated vertices and ignored faces (repeated index, duplicates)
are counted as problems but left out of ``V``, ``E``, ``F`` and the components.

Boundary loops are the connected pieces of the graph of boundary edges (edges with one face); two
loops that touch at a bow-tie vertex count as one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import check_mesh
from .adjacency import adjacency_from_checked_faces
from .geometry import face_geometry_kernel, mean_edge_length_kernel
from .orientation import orient_adjacency

#: Components listed one by one in ``str(report)`` (the rest are summarised).
MAX_COMPONENTS_SHOWN = 8


def _count(k: int, word: str, plural: str | None = None) -> str:
    """``"1 face"``, ``"3 faces"``."""
    return f"{k} {word if k == 1 else (plural or word + 's')}"


@dataclass(frozen=True, eq=False)
class MeshReport:
    """Counts of the defects and the topology of a triangle mesh (from :func:`inspect_mesh`).

    Attributes
    ----------
    n_vertices, n_faces : int
        As given (every row of the input).
    n_edges : int
        Undirected edges of the usable faces.
    n_isolated_vertices : int
        Vertices in no usable face.
    n_degenerate_faces : int
        Faces with three distinct vertices but zero area relative to their longest edge.
    n_repeated_index_faces : int
        Faces that name a vertex twice (ignored).
    n_duplicate_faces : int
        Faces with the same vertices as an earlier face (ignored).
    n_zero_length_edges : int
        Edges whose two vertices have exactly the same position.
    n_coincident_vertices : int
        Vertices whose position is shared by another vertex (unwelded seams, zero-length edges).
    n_boundary_edges, n_boundary_vertices, n_boundary_loops : int
    n_nonmanifold_edges : int
        Edges with three or more faces.
    n_nonmanifold_vertices : int
        Bow-tie vertices: their faces form two or more fans.
    n_inconsistent_edges : int
        Interior edges whose two faces traverse them in the same direction.
    orientable : bool
        Every face patch (faces connected through manifold edges) can be oriented consistently.
    n_faces_to_flip : int
        How many faces :func:`meshcurv.orient_faces` reverses.
    n_components : int
        Connected components of the usable faces (through shared vertices).
    euler_characteristic : int
        ``V - E + F`` over the usable faces and the vertices they use.
    component_vertices, component_faces, component_euler, component_boundary_loops : (k,) int64
    component_closed, component_manifold, component_orientable : (k,) bool
    component_genus : (k,) int64
        Genus of each component, -1 where it is not meaningful.
    mean_edge_length, bounding_box_diagonal : float
    """

    n_vertices: int
    n_faces: int
    n_edges: int
    n_isolated_vertices: int
    n_degenerate_faces: int
    n_repeated_index_faces: int
    n_duplicate_faces: int
    n_zero_length_edges: int
    n_coincident_vertices: int
    n_boundary_edges: int
    n_boundary_vertices: int
    n_boundary_loops: int
    n_nonmanifold_edges: int
    n_nonmanifold_vertices: int
    n_inconsistent_edges: int
    orientable: bool
    n_faces_to_flip: int
    n_components: int
    euler_characteristic: int
    component_vertices: np.ndarray
    component_faces: np.ndarray
    component_euler: np.ndarray
    component_boundary_loops: np.ndarray
    component_closed: np.ndarray
    component_manifold: np.ndarray
    component_orientable: np.ndarray
    component_genus: np.ndarray
    mean_edge_length: float
    bounding_box_diagonal: float

    @property
    def closed(self) -> bool:
        """No boundary edge and no non-manifold edge (watertight)."""
        return self.n_boundary_edges == 0 and self.n_nonmanifold_edges == 0

    @property
    def manifold(self) -> bool:
        """No edge with three or more faces and no bow-tie vertex."""
        return self.n_nonmanifold_edges == 0 and self.n_nonmanifold_vertices == 0

    @property
    def consistently_oriented(self) -> bool:
        """Every interior edge is traversed in opposite directions by its two faces."""
        return self.n_inconsistent_edges == 0

    @property
    def genus(self) -> int | None:
        """Total genus (sum over components), or None when some component has no genus."""
        if self.n_components == 0 or (self.component_genus < 0).any():
            return None
        return int(self.component_genus.sum())

    @property
    def problems(self) -> tuple[str, ...]:
        """One phrase per defect present, e.g. ``"2 isolated vertices"`` (empty when clean)."""
        items = [
            (self.n_isolated_vertices, "isolated vertex", "isolated vertices"),
            (self.n_degenerate_faces, "zero-area face", "zero-area faces"),
            (
                self.n_repeated_index_faces,
                "face with a repeated vertex index (ignored)",
                "faces with a repeated vertex index (ignored)",
            ),
            (self.n_duplicate_faces, "duplicate face (ignored)", "duplicate faces (ignored)"),
            (self.n_zero_length_edges, "zero-length edge", "zero-length edges"),
            (self.n_nonmanifold_edges, "non-manifold edge (3+ faces)", "non-manifold edges"),
            (self.n_nonmanifold_vertices, "bow-tie vertex", "bow-tie vertices"),
            (
                self.n_inconsistent_edges,
                "inconsistently oriented edge",
                "inconsistently oriented edges",
            ),
        ]
        out = [f"{count} {one if count == 1 else many}" for count, one, many in items if count]
        if not self.orientable:
            out.append("not orientable (no consistent orientation exists)")
        return tuple(out)

    def __str__(self) -> str:
        def yes(flag: bool) -> str:
            return "yes" if flag else "no"

        genus = self.genus
        if self.consistently_oriented:
            orientation = "consistent"
        elif self.orientable:
            flips = _count(self.n_faces_to_flip, "face")
            orientation = f"inconsistent (orient_faces would flip {flips})"
        else:
            orientation = "inconsistent, and no consistent orientation exists"
        lines = [
            f"mesh: {self.n_vertices} vertices, {self.n_faces} faces, {self.n_edges} edges",
            f"  components            {self.n_components}",
            f"  Euler characteristic  {self.euler_characteristic}",
            f"  genus                 {'n/a' if genus is None else genus}",
            f"  closed                {yes(self.closed)}",
            f"  manifold              {yes(self.manifold)}",
            f"  orientation           {orientation}",
            f"  boundary              {_count(self.n_boundary_loops, 'loop')}, "
            f"{_count(self.n_boundary_edges, 'edge')}, "
            f"{_count(self.n_boundary_vertices, 'vertex', 'vertices')}",
            f"  mean edge length      {self.mean_edge_length:.6g}",
            f"  bounding box diagonal {self.bounding_box_diagonal:.6g}",
        ]
        problems = self.problems
        lines.append("problems:" + (" none" if not problems else ""))
        lines.extend(f"  {p}" for p in problems)
        if self.n_components > 1:
            lines.append("components (vertices, faces, Euler, boundary loops, genus):")
            for c in range(min(self.n_components, MAX_COMPONENTS_SHOWN)):
                g = self.component_genus[c]
                lines.append(
                    f"  {c}: {self.component_vertices[c]} v, {self.component_faces[c]} f, "
                    f"chi {self.component_euler[c]}, "
                    f"{_count(int(self.component_boundary_loops[c]), 'loop')}, "
                    f"genus {'n/a' if g < 0 else g}"
                    + ("" if self.component_closed[c] else ", open")
                )
            if self.n_components > MAX_COMPONENTS_SHOWN:
                lines.append(f"  ... and {self.n_components - MAX_COMPONENTS_SHOWN} more")
        return "\n".join(lines)


def _components(n: int, pairs: np.ndarray, used: np.ndarray) -> tuple[int, np.ndarray]:
    """Connected components of the graph ``pairs`` over the vertices in ``used`` (-1 elsewhere)."""
    import scipy.sparse  # here: importing SciPy costs more than the rest of meshcurv
    import scipy.sparse.csgraph

    graph = scipy.sparse.coo_matrix(
        (np.ones(pairs.shape[0], dtype=np.int8), (pairs[:, 0], pairs[:, 1])), shape=(n, n)
    )
    _, labels = scipy.sparse.csgraph.connected_components(graph, directed=False)
    present = np.zeros(int(labels.max()) + 1, dtype=bool)
    present[labels[used]] = True
    renumber = np.cumsum(present) - 1  # components of used vertices, numbered 0, 1, ...
    out = np.where(used, renumber[labels], -1)
    return int(present.sum()), out


def inspect_mesh(vertices, faces) -> MeshReport:
    """Count the defects of a triangle mesh and describe its topology.

    Parameters
    ----------
    vertices : (n, 3) array_like of float
    faces : (m, 3) array_like of int
        Validated like :func:`meshcurv.compute_curvatures` (the same errors); not modified.

    Returns
    -------
    MeshReport
        ``print(report)`` gives a readable summary; the fields give the numbers.

    Examples
    --------
    >>> from meshcurv.meshes import torus
    >>> report = inspect_mesh(torus(12, 8).vertices, torus(12, 8).faces)
    >>> report.euler_characteristic, report.genus, report.closed, report.problems
    (0, 1, True, ())
    """
    V, F = check_mesh(vertices, faces)
    n, m = V.shape[0], F.shape[0]
    adj = adjacency_from_checked_faces(F, n)
    degenerate = face_geometry_kernel(V, F)[4]
    ignored = adj.face_ignored
    kept = np.flatnonzero(~ignored)
    edges, count = adj.edges, adj.edge_face_count
    used = ~adj.is_isolated

    k, vertex_component = _components(n, edges, used)
    face_component = vertex_component[F[kept, 0]]
    edge_component = vertex_component[edges[:, 0]]
    comp_v = np.bincount(vertex_component[used], minlength=k)
    comp_f = np.bincount(face_component, minlength=k)
    comp_e = np.bincount(edge_component, minlength=k)
    boundary = count == 1
    nonmanifold_edge = count >= 3
    b_edges = edges[boundary]
    on_boundary = np.zeros(n, dtype=bool)
    on_boundary[b_edges.ravel()] = True
    n_loops, loop_of_vertex = _components(n, b_edges, on_boundary)
    comp_loops = np.zeros(k, dtype=np.int64)
    if n_loops:
        first_vertex = np.full(n_loops, -1, dtype=np.int64)
        first_vertex[loop_of_vertex[on_boundary]] = np.flatnonzero(on_boundary)
        comp_loops = np.bincount(vertex_component[first_vertex], minlength=k)
    comp_open = np.bincount(edge_component, weights=boundary | nonmanifold_edge, minlength=k) > 0
    bad_vertex = adj.is_bowtie | adj.on_nonmanifold_edge
    comp_manifold = np.bincount(vertex_component[used], weights=bad_vertex[used], minlength=k) == 0

    orientation = orient_adjacency(V, adj)
    patch_orientable = orientation.component_orientable
    patch = orientation.component[kept]
    comp_orientable = (
        np.bincount(face_component, weights=~patch_orientable[patch], minlength=k) == 0
        if kept.size
        else np.zeros(0, dtype=bool)
    )
    comp_euler = comp_v - comp_e + comp_f
    genus_twice = 2 - comp_euler - comp_loops
    meaningful = comp_manifold & comp_orientable & (genus_twice >= 0) & (genus_twice % 2 == 0)
    comp_genus = np.where(meaningful, genus_twice // 2, -1)

    zero_length = int(np.count_nonzero((V[edges[:, 0]] == V[edges[:, 1]]).all(axis=1)))
    order = np.lexsort((V[:, 2], V[:, 1], V[:, 0]))
    same_as_next = (V[order[1:]] == V[order[:-1]]).all(axis=1)
    shared = np.zeros(n, dtype=bool)
    shared[1:] |= same_as_next
    shared[:-1] |= same_as_next
    coincident = int(np.count_nonzero(shared))
    extent = V[used].max(axis=0) - V[used].min(axis=0) if used.any() else np.zeros(3)

    return MeshReport(
        n_vertices=n,
        n_faces=m,
        n_edges=int(edges.shape[0]),
        n_isolated_vertices=int(np.count_nonzero(adj.is_isolated)),
        n_degenerate_faces=int(np.count_nonzero(degenerate & ~ignored)),
        n_repeated_index_faces=int(np.count_nonzero(adj.face_repeated)),
        n_duplicate_faces=int(np.count_nonzero(adj.duplicate_of >= 0)),
        n_zero_length_edges=zero_length,
        n_coincident_vertices=coincident,
        n_boundary_edges=int(np.count_nonzero(boundary)),
        n_boundary_vertices=int(np.count_nonzero(adj.is_boundary)),
        n_boundary_loops=n_loops,
        n_nonmanifold_edges=int(np.count_nonzero(nonmanifold_edge)),
        n_nonmanifold_vertices=int(np.count_nonzero(adj.is_bowtie)),
        n_inconsistent_edges=adj.n_inconsistent_edges,
        orientable=orientation.orientable,
        n_faces_to_flip=orientation.n_flipped,
        n_components=k,
        euler_characteristic=int(comp_euler.sum()),
        component_vertices=comp_v,
        component_faces=comp_f,
        component_euler=comp_euler,
        component_boundary_loops=comp_loops,
        component_closed=~comp_open,
        component_manifold=comp_manifold,
        component_orientable=comp_orientable,
        component_genus=comp_genus,
        mean_edge_length=float(mean_edge_length_kernel(V, adj.vv_indptr, adj.vv_indices)),
        bounding_box_diagonal=float(np.linalg.norm(extent)),
    )
