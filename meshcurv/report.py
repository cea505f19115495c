r"""What is wrong with a mesh, in numbers: :func:`.inspect_mesh` and its :class:`MeshReport`.

The report counts every defect that changes how meshcurv treats a vertex (see
:mod:`meshcurv.mesh.flags`) and the topology that explains them:

.. math::

    \chi = V - E + F, \qquad \chi_c = 2 - 2 g_c - b_c

per connected component ``c`` with ``b_c`` boundary loops, so the genus ``g_c`` of a component is
reported where the formula holds: the component is manifold (no edge with three or more faces, no
bow-tie vertex) and orientable. Isolated vertices and ignored faces (repeated index, duplicates)
are counted as problems but left out of ``V``, ``E``, ``F`` and the components.

Boundary loops are the connected pieces of the graph of boundary edges (edges with one face); two
loops that touch at a bow-tie vertex count as one.

Two kinds of "component" are counted, and both are named in the report:

* ``n_components``: vertices connected through edges (two triangles that share only a vertex
  are one component). Euler characteristic, genus, boundary loops and inside-out tests use these.
* ``n_patches``: faces connected through manifold edges (exactly two faces), the units that
  :func:`meshcurv.orient_faces` orients one by one (its ``Orientation.n_components``). Non-manifold
  edges and bow-tie vertices split a component into several patches.

Gauss-Bonnet
------------
With the angle defect ``2 pi - angle sum`` (``pi - angle sum`` at boundary vertices) the defects of
any mesh sum to exactly

.. math::

    \sum_v \delta_v = 2 \pi \chi + \pi \Big( \sum_{v \in \partial} (b_v / 2 - 1)
        - \sum_{e:\ f_e \ge 3} (f_e - 2) \Big)

(``b_v`` boundary edges at vertex ``v``, ``f_e`` faces on edge ``e``): counting ``2 pi V - pi F``
against ``2 pi (V - E + F)`` with ``3 F = sum_e f_e``. The correction is zero on a manifold mesh
(every boundary vertex has two boundary edges) and can be nonzero only at non-manifold edges and
bow-tie vertices; :attr:`MeshReport.gauss_bonnet_excess` is the bracket, and
:meth:`MeshReport.gauss_bonnet_lines` compares the sum with its exact value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from ._validate import check_mesh
from .config import NEAR_COINCIDENT_RTOL, TINY_EDGE_LENGTH_SQ
from .mesh import flags as _flags
from .mesh.adjacency import adjacency_from_checked_faces
from .mesh.orientation import (
    VOLUME_RTOL,
    component_boxes,
    component_volume_kernel,
    enclosed_components,
    orient_adjacency,
)
from .stages.geometry import face_geometry_kernel, mean_edge_length_kernel

#: Components listed one by one in ``str(report)`` (the rest are summarised).
MAX_COMPONENTS_SHOWN = 8


def _count(k: int, word: str, plural: str | None = None) -> str:
    """``"1 face"``, ``"3 faces"``."""
    return f"{k} {word if k == 1 else (plural or word + 's')}"


@dataclass(frozen=True, eq=False)
class MeshReport:
    """Counts of the defects and the topology of a triangle mesh (from :func:`.inspect_mesh`).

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
    n_reversed_duplicate_faces : int
        Those of the duplicates wound the other way round (a double-sided sheet).
    n_zero_length_edges : int
        Edges whose two vertices have the same position (closer than 1e-140, see
        ``config.TINY_EDGE_LENGTH``).
    n_coincident_vertices : int
        Vertices whose position is shared by another vertex (unwelded seams, zero-length edges).
    n_near_coincident_vertices : int
        Vertices closer than :data:`.NEAR_COINCIDENT_RTOL` times the bounding-box diagonal to a
        vertex at a different position (welding with a tolerance would merge them).
    n_seam_edges : int
        Boundary edges whose two end positions are those of another boundary edge: the mesh is
        cut open there (vertices duplicated at UV seams or per face), and welding closes it.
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
        Connected components of the usable faces (vertices connected through edges).
    n_patches : int
        Faces connected through manifold edges (what :func:`meshcurv.orient_faces` orients one by
        one, its ``n_components``); more than ``n_components`` at non-manifold edges and bow-ties.
    n_inside_out_components : int
        Closed, manifold, consistently oriented components with a negative signed volume (normals
        pointing inward) that do not lie inside another component.
    n_enclosed_negative_components : int
        Such negative components inside the bounding box of a positive closed component: the wall
        of a cavity (rightly negative) or inside out; the report cannot tell which.
    euler_characteristic : int
        ``V - E + F`` over the usable faces and the vertices they use.
    component_vertices, component_faces, component_euler, component_boundary_loops : (k,) int64
    component_closed, component_manifold, component_orientable : (k,) bool
    component_genus : (k,) int64
        Genus of each component, -1 where it is not meaningful.
    component_volume : (k,) float64
        Signed volume of each closed, manifold, consistently oriented component as given
        (positive: outward normals); NaN for the others.
    gauss_bonnet_excess : int
        The sum of the angle defects is ``2 pi chi + pi * gauss_bonnet_excess`` exactly (see the
        module docstring); nonzero only with non-manifold edges or bow-tie vertices.
    mean_edge_length, bounding_box_diagonal : float
    """

    n_vertices: int
    n_faces: int
    n_edges: int
    n_isolated_vertices: int
    n_degenerate_faces: int
    n_repeated_index_faces: int
    n_duplicate_faces: int
    n_reversed_duplicate_faces: int
    n_zero_length_edges: int
    n_coincident_vertices: int
    n_near_coincident_vertices: int
    n_seam_edges: int
    n_boundary_edges: int
    n_boundary_vertices: int
    n_boundary_loops: int
    n_nonmanifold_edges: int
    n_nonmanifold_vertices: int
    n_inconsistent_edges: int
    orientable: bool
    n_faces_to_flip: int
    n_components: int
    n_patches: int
    n_inside_out_components: int
    n_enclosed_negative_components: int
    euler_characteristic: int
    component_vertices: np.ndarray
    component_faces: np.ndarray
    component_euler: np.ndarray
    component_boundary_loops: np.ndarray
    component_closed: np.ndarray
    component_manifold: np.ndarray
    component_orientable: np.ndarray
    component_genus: np.ndarray
    component_volume: np.ndarray
    gauss_bonnet_excess: int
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
    def n_usable_faces(self) -> int:
        """Faces that are not ignored (no repeated index, not a duplicate)."""
        return self.n_faces - self.n_repeated_index_faces - self.n_duplicate_faces

    @property
    def is_soup(self) -> bool:
        """A triangle soup: two or more faces and no edge shared by two of them."""
        kept = self.n_usable_faces
        return kept >= 2 and self.n_boundary_edges == 3 * kept and self.n_edges == 3 * kept

    @property
    def inside_out(self) -> bool:
        """Some closed component has its normals pointing inward (negative signed volume)."""
        return self.n_inside_out_components > 0

    @property
    def problems(self) -> tuple[str, ...]:
        """One phrase per defect present, e.g. ``"2 isolated vertices"`` (empty when clean)."""
        out = []
        if self.is_soup:
            weld = self.n_coincident_vertices
            out.append(
                f"triangle soup: no two of the {self.n_usable_faces} faces share an edge"
                + (f" ({weld} vertices share a position: weld them)" if weld else "")
            )
        k = self.n_inside_out_components
        if k:
            judged = int(np.count_nonzero(np.isfinite(self.component_volume)))
            whole = k == judged == self.n_components
            out.append(
                ("inside out" if whole else f"{k} of {judged} closed components inside out")
                + " (negative signed volume: normals point inward, H, k1, k2 have the wrong "
                "sign; fix: meshcurv.orient_faces)"
            )
        if self.n_enclosed_negative_components:
            out.append(
                _count(self.n_enclosed_negative_components, "closed component")
                + " with negative signed volume inside another (a cavity, or inside out)"
            )
        reverse = self.n_reversed_duplicate_faces
        items = [
            (self.n_isolated_vertices, "isolated vertex", "isolated vertices"),
            (self.n_degenerate_faces, "zero-area face", "zero-area faces"),
            (
                self.n_repeated_index_faces,
                "face with a repeated vertex index (ignored)",
                "faces with a repeated vertex index (ignored)",
            ),
            (
                0 if self.is_double_sided else self.n_duplicate_faces,
                "duplicate face (ignored)" + (", with reversed winding" if reverse else ""),
                "duplicate faces (ignored)"
                + (f", {reverse} of them with reversed winding" if reverse else ""),
            ),
            (self.n_zero_length_edges, "zero-length edge", "zero-length edges"),
            (self.n_nonmanifold_edges, "non-manifold edge (3+ faces)", "non-manifold edges"),
            (self.n_nonmanifold_vertices, "bow-tie vertex", "bow-tie vertices"),
            (
                self.n_inconsistent_edges,
                "inconsistently oriented edge",
                "inconsistently oriented edges",
            ),
        ]
        for count, one, many in items:
            if count:
                out.append(f"{count} {one if count == 1 else many}")
        if self.is_double_sided:
            out.append(
                f"double-sided: each of the {self.n_usable_faces} faces has a twin with reversed "
                "winding (twins ignored)"
            )
        if not self.orientable:
            out.append("not orientable (no consistent orientation exists)")
        if self.n_coincident_vertices and not self.is_soup:
            out.append(
                f"{self.n_coincident_vertices} vertices sharing a position (unwelded; weld them)"
            )
        if self.n_seam_edges and not self.is_soup:
            every = self.n_seam_edges == self.n_boundary_edges
            out.append(
                (
                    "every boundary edge is on an unwelded seam"
                    if every
                    else f"{self.n_seam_edges} of {self.n_boundary_edges} boundary edges on "
                    "unwelded seams"
                )
                + " (another boundary edge has the same end positions; welding closes them)"
            )
        if self.n_near_coincident_vertices:
            out.append(
                f"{self.n_near_coincident_vertices} vertices within "
                f"{NEAR_COINCIDENT_RTOL:.0e} x the bounding-box diagonal of a vertex at another "
                "position (not welded: weld with a tolerance)"
            )
        return tuple(out)

    @property
    def is_double_sided(self) -> bool:
        """Every usable face has a twin wound the other way (a double-sided sheet)."""
        return 0 < self.n_usable_faces == self.n_reversed_duplicate_faces

    def lines(self) -> list[str]:
        """``str(report)`` as a list of lines (what ``meshcurv info`` prints for the mesh)."""
        return str(self).splitlines()

    def gauss_bonnet(self, curvatures) -> tuple[float, float, list[str]]:
        """``(sum of angle defects, its exact value, notes)``; see :meth:`gauss_bonnet_lines`."""
        in_faces = (np.asarray(curvatures.flags) & _flags.ISOLATED) == 0
        total = float(np.sum(curvatures.angle_defect[in_faces]))
        chi = self.euler_characteristic
        target = 2 * math.pi * chi
        notes = [f"chi = {chi} over the usable faces"]
        if self.n_isolated_vertices:
            notes.append(f"isolated vertices left out: {self.n_isolated_vertices}")
        if not self.manifold:
            excess = self.gauss_bonnet_excess
            target += math.pi * excess
            notes.append(
                f"{_count(self.n_nonmanifold_edges, 'non-manifold edge')} and "
                f"{_count(self.n_nonmanifold_vertices, 'bow-tie vertex', 'bow-tie vertices')} "
                f"change the sum by {excess} pi"
            )
        return total, target, notes

    def gauss_bonnet_lines(self, curvatures) -> list[str]:
        """Sum of the angle defects against its exact value, two lines of text.

        Parameters
        ----------
        curvatures : Curvatures
            From :func:`meshcurv.compute_curvatures` on the same mesh (``angle_defect``,
            ``flags``).

        Notes
        -----
        The target is ``2 pi chi`` plus, only where non-manifold edges or bow-tie vertices exist,
        the exact correction ``pi * gauss_bonnet_excess`` (module docstring); the note naming it
        appears exactly then. ``chi`` is over the usable faces; isolated vertices are in neither
        side. On the boundary the defect is ``pi - angle sum``, the turning of the boundary, so no
        separate boundary term is needed.
        """
        total, target, notes = self.gauss_bonnet(curvatures)
        head = "Gauss-Bonnet    sum of angle defects = 2 pi chi"
        if not self.manifold:
            head += " + pi x (non-manifold correction)"
        return [
            head + "  (defect pi - angle sum on the boundary)",
            f"  {total:.10g} vs {target:.10g}  (difference {total - target:.3g}; "
            + "; ".join(notes)
            + ")",
        ]

    def flag_lines(self, curvatures) -> list[str]:
        """How many vertices carry each flag, and at how many the values are usable.

        "Usable" is :func:`meshcurv.mesh.flags.usable`: no flag but the informational
        ``DEGENERATE_FACE_NEARBY`` and ``DUPLICATE_FACE``.
        """
        flags = np.asarray(curvatures.flags)
        counted = {k: v for k, v in _flags.count_flags(flags).items() if v}
        ok = int(np.count_nonzero(_flags.usable(flags)))
        text = ", ".join(f"{k} {v}" for k, v in counted.items()) or "none"
        lines = [
            f"vertex flags    {text}",
            f"  values usable at {ok} of {flags.shape[0]} vertices (meshcurv.mesh.flags.usable: no "
            "flag but DEGENERATE_FACE_NEARBY, DUPLICATE_FACE)",
        ]
        if not self.consistently_oriented:
            lines.append("  (inconsistent orientation: signs of H, k1, k2 are unreliable there)")
        if self.inside_out:
            lines.append(
                "  (inside out: H, k1, k2 have the wrong sign; fix: meshcurv.orient_faces)"
            )
        return lines

    def curvature_lines(self, curvatures) -> list[str]:
        """Percentiles of K, H, k1, k2 over the vertices whose values are usable."""
        selected = _flags.usable(curvatures.flags)
        percentiles = (1, 5, 50, 95, 99)
        head = f"  {'':<14}{'n':>8}{'min':>11}" + "".join(f"{f'p{p}':>11}" for p in percentiles)
        rows = [
            f"curvature over {int(np.count_nonzero(selected))} vertices with usable values",
            head + f"{'max':>11}",
        ]
        for name, label in (("gaussian", "K"), ("mean", "H"), ("k1", "k1"), ("k2", "k2")):
            values = getattr(curvatures, name, None)
            if values is None:
                continue
            v = values[selected & np.isfinite(values)]
            if v.size == 0:
                rows.append(f"  {label:<14}{0:>8}   (no usable values)")
                continue
            q = np.percentile(v, (0, *percentiles, 100))
            rows.append(f"  {label:<14}{v.size:>8}" + "".join(f"{x:>11.4g}" for x in q))
        return rows

    def info_lines(self, curvatures) -> list[str]:
        """Everything ``meshcurv info`` prints after the file name, bounding box and area."""
        return (
            self.lines()
            + self.flag_lines(curvatures)
            + self.curvature_lines(curvatures)
            + self.gauss_bonnet_lines(curvatures)
        )

    def __str__(self) -> str:
        def yes(flag: bool) -> str:
            return "yes" if flag else "no"

        genus = self.genus
        flips = _count(self.n_faces_to_flip, "face")
        if self.consistently_oriented and self.n_faces_to_flip == 0:
            orientation = "consistent"
        elif self.consistently_oriented:
            orientation = (
                "consistent, inside out" if self.inside_out else "consistent"
            ) + f" (orient_faces would flip {flips} to turn closed components outward)"
        elif self.orientable:
            orientation = f"inconsistent (orient_faces would flip {flips})"
        else:
            orientation = "inconsistent, and no consistent orientation exists"
        lines = [
            f"mesh: {self.n_vertices} vertices, {self.n_faces} faces, {self.n_edges} edges",
            f"  components            {self.n_components}"
            + (
                f" ({self.n_patches} patches: faces joined by manifold edges, as orient_faces "
                "orients them)"
                if self.n_patches != self.n_components
                else ""
            ),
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


def _topology(V: np.ndarray, F: np.ndarray, adj, orientation: bool = True) -> SimpleNamespace:
    """Components, boundary loops, orientability and genus per component (part of the report).

    ``V``, ``F`` validated, ``adj`` their adjacency. Returns the arrays :func:`.inspect_mesh`
    builds its report from; :func:`component_topology` is the short form. With
    ``orientation=False`` the orientation search (``orientation`` in the result) is skipped
    where it cannot change the genus: a mesh without inconsistently oriented edges is already
    consistently oriented, so each of its components is orientable.
    """
    n = V.shape[0]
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

    if orientation or adj.n_inconsistent_edges:
        orientation = orient_adjacency(V, adj)
        patch_orientable = orientation.component_orientable
        patch = orientation.component[kept]
        comp_orientable = (
            np.bincount(face_component, weights=~patch_orientable[patch], minlength=k) == 0
            if kept.size
            else np.zeros(0, dtype=bool)
        )
    else:
        orientation = None
        comp_orientable = np.ones(k if kept.size else 0, dtype=bool)
    comp_euler = comp_v - comp_e + comp_f
    genus_twice = 2 - comp_euler - comp_loops
    meaningful = comp_manifold & comp_orientable & (genus_twice >= 0) & (genus_twice % 2 == 0)
    comp_genus = np.where(meaningful, genus_twice // 2, -1)

    return SimpleNamespace(
        ignored=ignored, edges=edges, count=count, used=used, k=k,
        vertex_component=vertex_component, b_edges=b_edges, on_boundary=on_boundary,
        boundary=boundary, nonmanifold_edge=nonmanifold_edge, comp_open=comp_open,
        comp_manifold=comp_manifold, orientation=orientation, n_loops=n_loops, comp_v=comp_v,
        comp_f=comp_f, comp_euler=comp_euler, comp_loops=comp_loops,
        comp_orientable=comp_orientable, comp_genus=comp_genus,
    )  # fmt: skip


def component_topology(V: np.ndarray, F: np.ndarray, adj) -> tuple[int, np.ndarray, int]:
    """``(n_components, component_genus, n_boundary_loops)`` of validated arrays and adjacency.

    The same numbers as :func:`.inspect_mesh`'s fields of those names, without its defect checks
    (near-coincident vertices, seams, volumes ...), for callers that already hold the adjacency.

    Examples
    --------
    >>> from meshcurv import build_adjacency
    >>> from meshcurv.reference.meshes import torus
    >>> t = torus(12, 8)
    >>> k, genus, loops = component_topology(t.vertices, t.faces, build_adjacency(t.faces, 96))
    >>> k, genus.tolist(), loops
    (1, [1], 0)
    """
    t = _topology(V, F, adj, orientation=False)
    return t.k, t.comp_genus, t.n_loops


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
    >>> from meshcurv.reference.meshes import torus
    >>> report = inspect_mesh(torus(12, 8).vertices, torus(12, 8).faces)
    >>> report.euler_characteristic, report.genus, report.closed, report.problems
    (0, 1, True, ())
    """
    V, F = check_mesh(vertices, faces)
    n, m = V.shape[0], F.shape[0]
    adj = adjacency_from_checked_faces(F, n)
    degenerate = face_geometry_kernel(V, F)[4]
    t = _topology(V, F, adj)
    edges, count, used, k = t.edges, t.count, t.used, t.k
    orientation = t.orientation

    d = V[edges[:, 0]] - V[edges[:, 1]]
    zero_length = int(np.count_nonzero(np.einsum("ij,ij->i", d, d) < TINY_EDGE_LENGTH_SQ))
    order, same_as_next, position = _positions(V)
    coincident = _count_coincident(same_as_next, n)
    extent = V[used].max(axis=0) - V[used].min(axis=0) if used.any() else np.zeros(3)
    diagonal = float(np.linalg.norm(extent))
    near = _count_near_coincident(V, order, same_as_next, position, diagonal)
    seam = _count_seam_edges(position, t.b_edges)
    n_duplicates, reversed_duplicates = _count_duplicates(F, adj)
    judged, volume, negative, enclosed = _inside_out(V, F, adj, t)

    # Gauss-Bonnet: sum of defects = 2 pi chi + pi (sum_boundary (b_v/2 - 1) - sum_nm (f_e - 2))
    fan_excess = t.b_edges.shape[0] - int(np.count_nonzero(t.on_boundary))  # sum (b_v / 2 - 1)
    sheet_excess = int((count[t.nonmanifold_edge].astype(np.int64) - 2).sum())

    return MeshReport(
        n_vertices=n,
        n_faces=m,
        n_edges=int(edges.shape[0]),
        n_isolated_vertices=int(np.count_nonzero(adj.is_isolated)),
        n_degenerate_faces=int(np.count_nonzero(degenerate & ~t.ignored)),
        n_repeated_index_faces=int(np.count_nonzero(adj.face_repeated)),
        n_duplicate_faces=n_duplicates,
        n_reversed_duplicate_faces=reversed_duplicates,
        n_zero_length_edges=zero_length,
        n_coincident_vertices=coincident,
        n_near_coincident_vertices=near,
        n_seam_edges=seam,
        n_boundary_edges=int(np.count_nonzero(t.boundary)),
        n_boundary_vertices=int(np.count_nonzero(adj.is_boundary)),
        n_boundary_loops=t.n_loops,
        n_nonmanifold_edges=int(np.count_nonzero(t.nonmanifold_edge)),
        n_nonmanifold_vertices=int(np.count_nonzero(adj.is_bowtie)),
        n_inconsistent_edges=adj.n_inconsistent_edges,
        orientable=orientation.orientable,
        n_faces_to_flip=orientation.n_flipped,
        n_components=k,
        n_patches=orientation.n_components,
        n_inside_out_components=int(np.count_nonzero(negative & ~enclosed)),
        n_enclosed_negative_components=int(np.count_nonzero(enclosed)),
        euler_characteristic=int(t.comp_euler.sum()),
        component_vertices=t.comp_v,
        component_faces=t.comp_f,
        component_euler=t.comp_euler,
        component_boundary_loops=t.comp_loops,
        component_closed=~t.comp_open,
        component_manifold=t.comp_manifold,
        component_orientable=t.comp_orientable,
        component_genus=t.comp_genus,
        component_volume=np.where(judged, volume, np.nan),
        gauss_bonnet_excess=fan_excess - sheet_excess,
        mean_edge_length=float(mean_edge_length_kernel(V, adj.vv_indptr, adj.vv_indices)),
        bounding_box_diagonal=diagonal,
    )


def _positions(V: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices sorted by position, whether each sorted one equals the next, a position id each.

    Returns ``(order, same_as_next, position)``: ``position[v] == position[w]`` exactly when
    ``V[v] == V[w]``.
    """
    order = np.lexsort((V[:, 2], V[:, 1], V[:, 0]))
    same_as_next = (V[order[1:]] == V[order[:-1]]).all(axis=1)
    position = np.empty(V.shape[0], dtype=np.int64)  # same id for vertices at the same position
    position[order] = np.concatenate([[0], np.cumsum(~same_as_next)])
    return order, same_as_next, position


def _count_coincident(same_as_next: np.ndarray, n: int) -> int:
    """Vertices that share their position with another vertex."""
    shared_sorted = np.zeros(n, dtype=bool)
    shared_sorted[1:] |= same_as_next
    shared_sorted[:-1] |= same_as_next
    return int(np.count_nonzero(shared_sorted))


def _count_near_coincident(V, order, same_as_next, position, diagonal: float) -> int:
    """Vertices at distinct positions closer than the tolerance (relative to ``diagonal``)."""
    if not (diagonal > 0.0 and V.shape[0] > 1):
        return 0
    first = order[np.concatenate([[True], ~same_as_next])]  # one vertex per position
    import scipy.spatial  # here: importing SciPy costs more than the rest of meshcurv

    tree = scipy.spatial.cKDTree(V[first], balanced_tree=False, compact_nodes=False)
    pairs = tree.query_pairs(NEAR_COINCIDENT_RTOL * diagonal, output_type="ndarray")
    if not pairs.size:
        return 0
    close = np.zeros(first.size, dtype=bool)
    close[pairs.ravel()] = True
    return int(np.count_nonzero(np.isin(position, np.flatnonzero(close))))


def _count_seam_edges(position: np.ndarray, b_edges: np.ndarray) -> int:
    """Boundary edges whose end positions repeat among the boundary edges."""
    if not b_edges.size:
        return 0
    ends = np.sort(position[b_edges], axis=1)
    key = ends[:, 0] * (int(position.max()) + 1) + ends[:, 1]
    _, inverse, counts = np.unique(key, return_inverse=True, return_counts=True)
    return int(np.count_nonzero((counts[inverse] >= 2) & (ends[:, 0] != ends[:, 1])))


def _count_duplicates(F: np.ndarray, adj) -> tuple[int, int]:
    """Duplicate faces, and how many of them have the opposite winding of their original."""
    duplicates = np.flatnonzero(adj.duplicate_of >= 0)
    if not duplicates.size:
        return 0, 0
    original = adj.duplicate_of[duplicates]
    same_winding = np.zeros(duplicates.size, dtype=bool)
    for shift in range(3):
        same_winding |= (np.roll(F[duplicates], shift, axis=1) == F[original]).all(axis=1)
    return int(duplicates.size), int(np.count_nonzero(~same_winding))


def _inside_out(V: np.ndarray, F: np.ndarray, adj, t: SimpleNamespace):
    """Closed, manifold, consistent components with negative signed volume.

    Returns ``(judged, volume, negative, enclosed)`` per component: whether its volume is
    meaningful, the volume, whether it is negative, and whether such a component lies inside an
    outward one (a cavity, not inside out).
    """
    k, used, vertex_component = t.k, t.used, t.vertex_component
    weights = adj.on_inconsistent_edge[used]
    comp_consistent = np.bincount(vertex_component[used], weights=weights, minlength=k) == 0
    judged = ~t.comp_open & t.comp_manifold & comp_consistent
    if k:
        label = np.where(used, vertex_component, -1)
        volume, magnitude = component_volume_kernel(V, F, t.ignored, label, k)
    else:
        volume = magnitude = np.zeros(0)
    negative = judged & (volume < -VOLUME_RTOL * magnitude)
    enclosed = np.zeros(k, dtype=bool)
    if negative.any():
        lo, hi = component_boxes(V, label, k)
        outward = judged & (volume > VOLUME_RTOL * magnitude)
        enclosed = enclosed_components(lo, hi, negative, outward)
    return judged, volume, negative, enclosed
