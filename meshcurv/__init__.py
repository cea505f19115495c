"""meshcurv: discrete curvature on triangle meshes, as Numba loops over CSR adjacency arrays.

>>> import meshcurv
>>> c = meshcurv.compute_curvatures(V, F)          # doctest: +SKIP
>>> c.gaussian, c.mean, c.k1, c.k2, c.dir1, c.dir2  # doctest: +SKIP
"""

from . import _aliases
from .api import (
    Curvatures,
    FaceGeometry,
    angle_defect,
    angle_sum,
    check_mesh,
    compute_curvatures,
    cotangent_laplacian,
    face_geometry,
    gaussian_curvature,
    mean_curvature,
    mixed_area,
    principal_curvatures,
    vertex_normals,
    warmup,
)
from .estimators import ESTIMATORS
from .io import MeshConversionWarning, mesh_arrays, read_mesh, write_fields
from .mesh import flags
from .mesh.adjacency import MeshAdjacency, build_adjacency
from .mesh.flags import describe_flags, explain_flags
from .mesh.orientation import MeshOrientationWarning, Orientation, orient_faces
from .mesh.reorder import Reordering, reorder
from .reference.btm import BtmCurvatures, btm_curvatures, btm_orient_faces
from .report import MeshReport, inspect_mesh
from .stages import shape
from .stages.pipeline import MeshPipeline

__version__ = "0.1.0"

_aliases.install()


def __getattr__(name: str):
    """``meshcurv.compat``, ``meshcurv.meshes``, ... (:mod:`meshcurv._aliases`)."""
    return _aliases.resolve(name)


__all__ = [
    "BtmCurvatures",
    "ESTIMATORS",
    "Curvatures",
    "FaceGeometry",
    "MeshAdjacency",
    "MeshPipeline",
    "MeshConversionWarning",
    "MeshOrientationWarning",
    "MeshReport",
    "Orientation",
    "Reordering",
    "angle_defect",
    "angle_sum",
    "btm_curvatures",
    "btm_orient_faces",
    "build_adjacency",
    "check_mesh",
    "compat",
    "compute_curvatures",
    "cotangent_laplacian",
    "describe_flags",
    "explain_flags",
    "face_geometry",
    "flags",
    "gaussian_curvature",
    "inspect_mesh",
    "mean_curvature",
    "mesh_arrays",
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
