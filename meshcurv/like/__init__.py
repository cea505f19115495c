"""Drop-in replacements for the curvature calls of libigl, trimesh and VTK.

Each module mirrors one library: the same function names, signatures, return types, order and
signs, and the same numbers (to rounding), computed by meshcurv's Numba loops:

* :mod:`meshcurv.like.igl`: ``gaussian_curvature``, ``principal_curvature``, ``cotmatrix``,
  ``massmatrix`` as libigl 2.6 (Python bindings ``igl``) computes them;
* :mod:`meshcurv.like.trimesh`: ``discrete_gaussian_curvature_measure`` and
  ``discrete_mean_curvature_measure`` as ``trimesh.curvature`` defines them;
* :mod:`meshcurv.like.vtk`: ``curvature(mesh, kind)``, the four outputs of VTK's
  ``vtkCurvatures`` filter as ``pyvista.PolyData.curvature`` returns them.

None of the three libraries is needed: every function also takes plain ``(V, F)`` arrays.
The quantities differ from meshcurv's own (:func:`meshcurv.compute_curvatures`); the page
"Coming from libigl, trimesh or VTK" of the documentation lists how.
"""

from __future__ import annotations

from . import igl, trimesh, vtk

__all__ = ["igl", "trimesh", "vtk"]
