"""Mesh files in, per-vertex fields out, and arrays from other libraries' mesh objects.

OBJ, OFF and STL are read by meshcurv's own parsers (:mod:`meshcurv.io.obj`,
:mod:`meshcurv.io.off`, :mod:`meshcurv.io.stl`), PLY by
`plyfile <https://github.com/dranjan/python-plyfile>`_ after a header check of our own
(:mod:`meshcurv.io.ply`), every other format (VTK/VTU, Gmsh, ...) by
`meshio <https://github.com/nschloe/meshio>`_ (the optional ``io`` extra installs both:
``pip install "meshcurv[io]"``); :func:`read_mesh_info` says which reader read a file, and
:func:`weld` joins near-coincident vertices (``read_mesh(path, weld=1e-9)``). ``.npz`` is handled
with NumPy alone, both ways, and ``.csv`` output needs nothing but NumPy.

What reading guarantees
-----------------------
* **Vertex order and count are the file's.** Nothing is merged, removed or reordered: vertex
  ``i`` of the result is the ``i``-th vertex record of the file, including duplicates and
  vertices that no face uses. Face order is the file's too (a triangulated polygon's triangles
  take its place in the list).
* **STL has no vertex records**, only three corner coordinates per facet. meshio joins corners
  whose coordinates are bit-for-bit equal (no tolerance) and numbers the joined vertices in the
  order in which they first appear in the facet list; this is what makes the facets a connected
  surface, so it is the default here. ``read_mesh(path, weld_stl=False)`` instead gives the raw
  facet corners: ``3 m`` vertices in file order, face ``f`` = ``(3f, 3f + 1, 3f + 2)`` (a
  triangle soup, in which every vertex is a boundary vertex).
* **Quads and polygons are triangulated** (quads along their 0-2 diagonal, polygons as a fan
  from their first corner), higher-order triangles and quads keep their corner nodes, and cells
  that are not surfaces (points, lines, tetrahedra, ...) are skipped. Each of these is reported
  with a :class:`.MeshConversionWarning` saying how many cells were affected.

What writing produces
---------------------
:func:`.write_fields` picks the format from the suffix:

========  ==============================================================================
``.vtp``  VTK XML PolyData (ParaView, pyvista, VTK): the triangles as a surface, every field as
          point data, vectors as 3-component arrays, ``normals`` marked as the point normals;
          binary (raw appended data), written with NumPy alone. The format to use for ParaView
          and pyvista.
``.ply``  binary PLY, written with NumPy alone; every field is an extra ``vertex`` property
          (MeshLab, CloudCompare, Blender). Vectors are split into components: ``normals`` ->
          ``nx ny nz`` (the names those tools read as normals), any other ``name`` ->
          ``name_x name_y name_z``. PLY has no 64-bit integers: such a field is stored as
          ``int32`` (or ``uint32``) when its values fit, and is an error otherwise.
``.vtu``  VTK XML unstructured grid with point data, uncompressed; vectors stay ``(n, 3)``
          (ParaView reads it as a volume grid, not a surface: prefer ``.vtp``).
``.vtk``  legacy VTK, the same content.
``.npz``  NumPy archive (``np.savez``, uncompressed): ``vertices``, ``faces`` and one array
          per field, dtypes unchanged.
``.csv``  one row per vertex: ``vertex, x, y, z`` then the fields (vectors split as for PLY);
          booleans as 0/1, floats as the shortest text that reads back to the same number
          (``-0.03783``, not ``-0.037830000000000003``), NaN as ``nan``.
========  ==============================================================================

Booleans become ``uint8`` in PLY and VTK (neither has a boolean type). Nothing is compressed:
on a 20,000-vertex mesh with every field, zlib made ``.npz`` 23% smaller and its write 30 times
slower (200 ms instead of 7 ms), and a batch then spent more time compressing than computing.
Field names must be printable, without white space, commas or quotes, and two fields may not
give the same column (``nx`` beside ``normals``). Every file is written to a temporary file in
the destination folder and renamed into place, so an interrupted run never leaves a truncated
file under the final name; :func:`plan_outputs` decides and checks the targets of a whole batch
before it starts.
"""

from .convert import (
    MeshConversionWarning,
    MissingDependencyError,
    cells_to_triangles,
    mesh_arrays,
)
from .plan import OutputPlanError, plan_output, plan_outputs, sweep_temporaries
from .read import ReadInfo, input_format, read_mesh, read_mesh_info
from .welding import Welded, weld
from .write import (
    OUTPUT_FORMATS,
    atomic_path,
    check_writable_target,
    curvature_fields,
    output_format,
    remove_stale_temporaries,
    write_fields,
)

__all__ = [
    "OUTPUT_FORMATS",
    "MeshConversionWarning",
    "MissingDependencyError",
    "OutputPlanError",
    "ReadInfo",
    "Welded",
    "atomic_path",
    "cells_to_triangles",
    "check_writable_target",
    "curvature_fields",
    "input_format",
    "mesh_arrays",
    "output_format",
    "plan_output",
    "plan_outputs",
    "read_mesh",
    "read_mesh_info",
    "remove_stale_temporaries",
    "sweep_temporaries",
    "weld",
    "write_fields",
]
