"""meshcurv: discrete curvature on triangle meshes, as Numba loops over CSR adjacency arrays.

>>> import meshcurv
>>> c = meshcurv.compute_curvatures(V, F)          # doctest: +SKIP
>>> c.gaussian, c.mean, c.k1, c.k2, c.dir1, c.dir2  # doctest: +SKIP
"""

from . import flags, shape
from ._validate import check_mesh
from .adjacency import MeshAdjacency, build_adjacency
from .api import (
    Curvatures,
    FaceGeometry,
    angle_defect,
    angle_sum,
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
from .flags import describe_flags, explain_flags
from .orientation import MeshOrientationWarning, Orientation, orient_faces
from .report import MeshReport, inspect_mesh

__version__ = "0.1.0"

__all__ = [
    "Curvatures",
    "FaceGeometry",
    "MeshAdjacency",
    "MeshOrientationWarning",
    "MeshReport",
    "Orientation",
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
    "mixed_area",
    "orient_faces",
    "principal_curvatures",
    "shape",
    "vertex_normals",
    "warmup",
]
