"""meshcurv: discrete curvature on triangle meshes, as Numba loops over CSR adjacency arrays.

>>> import meshcurv
>>> c = meshcurv.compute_curvatures(V, F)          # doctest: +SKIP
>>> c.gaussian, c.mean, c.k1, c.k2, c.dir1, c.dir2  # doctest: +SKIP

The top level holds what a user calls; everything else is in the layers below it, read in this
order: :mod:`meshcurv.mesh` (connectivity), :mod:`meshcurv.stages` (the pipeline, one module per
stage), :mod:`meshcurv.estimators` (principal curvatures), :mod:`meshcurv.api`,
:mod:`meshcurv.reference`, :mod:`meshcurv.applications`, :mod:`meshcurv.render`,
:mod:`meshcurv.scale` and :mod:`meshcurv.cli`; :mod:`meshcurv.config` has every threshold.
``meshcurv.flags``, ``meshcurv.shape``, ``meshcurv.compat``, ``meshcurv.meshes``,
``meshcurv.geodesic`` ... name the modules of the first examples (:mod:`meshcurv._aliases`).
"""

from . import _aliases
from .api import (
    Curvatures,
    angle_defect,
    angle_sum,
    check_mesh,
    compute_curvatures,
    cotangent_laplacian,
    face_geometry,
    gaussian_curvature,
    mean_curvature,
    mean_edge_length,
    mixed_area,
    principal_curvatures,
    vertex_normals,
    warmup,
)
from .estimators import ESTIMATORS
from .io import MeshConversionWarning, read_mesh, write_fields
from .mesh import flags
from .mesh.adjacency import build_adjacency
from .mesh.flags import describe_flags, explain_flags
from .mesh.orientation import MeshOrientationWarning, orient_faces
from .mesh.reorder import reorder
from .report import inspect_mesh
from .stages import shape
from .stages.pipeline import MeshPipeline

__version__ = "0.1.0"

_aliases.install()


def __getattr__(name: str):
    """``meshcurv.compat``, ``meshcurv.meshes``, ... (:mod:`meshcurv._aliases`)."""
    return _aliases.resolve(name)


__all__ = [
    "ESTIMATORS",
    "Curvatures",
    "MeshConversionWarning",
    "MeshOrientationWarning",
    "MeshPipeline",
    "angle_defect",
    "angle_sum",
    "build_adjacency",
    "check_mesh",
    "compute_curvatures",
    "cotangent_laplacian",
    "describe_flags",
    "explain_flags",
    "face_geometry",
    "flags",
    "gaussian_curvature",
    "inspect_mesh",
    "mean_curvature",
    "mean_edge_length",
    "mixed_area",
    "orient_faces",
    "principal_curvatures",
    "read_mesh",
    "reorder",
    "shape",
    "vertex_normals",
    "warmup",
    "write_fields",
]
