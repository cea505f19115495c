"""Turn what a caller of the drop-in functions passes into checked ``(V, F)`` arrays."""

from __future__ import annotations

import numpy as np

from .._validate import check_faces, check_vertices


def _renamed(exc: Exception, old: str, new: str) -> Exception:
    """``exc`` with its message starting ``new`` instead of ``old`` (the caller's own name)."""
    text = str(exc)
    if text.startswith(old):
        text = new + text[len(old) :]
    return type(exc)(text)


def checked_arrays(V, F, v_name: str = "V", f_name: str = "F") -> tuple[np.ndarray, np.ndarray]:
    """``(V, F)`` as float64 ``(n, 3)`` and int64 ``(m, 3)``; errors name ``v_name``/``f_name``."""
    try:
        V = check_vertices(V)
    except (TypeError, ValueError) as exc:
        raise _renamed(exc, "vertices", f"{v_name} (vertices)") from None
    try:
        F = check_faces(F, V.shape[0])
    except (TypeError, ValueError) as exc:
        raise _renamed(exc, "faces", f"{f_name} (faces)") from None
    return V, F


def check_radius(radius, name: str = "radius") -> float:
    """A finite, non-negative float, or a ValueError/TypeError naming ``name``."""
    if isinstance(radius, (bool, np.bool_)) or not isinstance(radius, (int, float, np.number)):
        raise TypeError(f"{name} must be a real number (a ball radius); got {radius!r}")
    value = float(radius)
    if not np.isfinite(value) or value < 0.0:
        raise ValueError(f"{name} must be finite and >= 0 (a ball radius); got {radius!r}")
    return value


def check_points(points) -> np.ndarray:
    """Query points as a C-contiguous float64 ``(k, 3)`` array, or an error naming ``points``."""
    try:
        P = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TypeError(
            f"points must be a (k, 3) array of coordinates; could not read it ({exc})"
        ) from None
    if P.ndim == 1 and P.shape[0] == 3:
        raise ValueError(
            "points must have shape (k, 3); got one point of shape (3,) — pass "
            "np.atleast_2d(point) or [point]"
        )
    if P.ndim != 2 or P.shape[1] != 3:
        raise ValueError(f"points must have shape (k, 3); got {P.shape}")
    if not np.isfinite(P).all():
        raise ValueError("points contain NaN or infinite coordinates; remove them first")
    return np.ascontiguousarray(P)


def mesh_arrays(mesh, library: str, vertices_attr: str) -> tuple[np.ndarray, np.ndarray]:
    """``(V, F)`` of a ``(V, F)`` tuple, a trimesh.Trimesh or a pyvista.PolyData (duck-typed)."""
    if isinstance(mesh, (tuple, list)):
        if len(mesh) != 2:
            raise TypeError(
                f"mesh must be a {library} mesh or a (V, F) pair of arrays; got a sequence of "
                f"{len(mesh)} items"
            )
        return checked_arrays(mesh[0], mesh[1], "mesh[0]", "mesh[1]")
    if vertices_attr == "points" and hasattr(mesh, "GetPolys") and hasattr(mesh, "points"):
        return _polydata_arrays(mesh)
    if vertices_attr == "points" and hasattr(mesh, "points") and hasattr(mesh, "faces"):
        if not getattr(mesh, "is_all_triangles", True):
            raise ValueError(
                "mesh has cells that are not triangles; triangulate it first (mesh.triangulate())"
            )
        faces = np.asarray(mesh.faces)
        if faces.size == 0:
            raise ValueError("mesh has no polygons (mesh.faces is empty); pass a triangle mesh")
        return checked_arrays(mesh.points, faces.reshape(-1, 4)[:, 1:], "mesh.points", "mesh.faces")
    if vertices_attr == "vertices" and hasattr(mesh, "vertices") and hasattr(mesh, "faces"):
        return checked_arrays(mesh.vertices, mesh.faces, "mesh.vertices", "mesh.faces")
    raise TypeError(
        f"mesh must be a {library} mesh (with .{vertices_attr} and .faces) or a (V, F) pair of "
        f"arrays; got {type(mesh).__name__}"
    )


def _polydata_arrays(mesh) -> tuple[np.ndarray, np.ndarray]:
    """``(V, F)`` of a pyvista/VTK PolyData, read from its cell arrays without copying.

    ``mesh.faces`` rebuilds the padded legacy connectivity on every access (0.1 s for two
    million triangles); the offsets and connectivity arrays are views.
    """
    from vtkmodules.util.numpy_support import vtk_to_numpy  # present wherever PolyData is

    polys = mesh.GetPolys()
    if mesh.GetNumberOfPolys() == 0:
        raise ValueError("mesh has no polygons (mesh.n_faces_strict == 0); pass a triangle mesh")
    offsets = vtk_to_numpy(polys.GetOffsetsArray())
    if offsets[-1] != 3 * (len(offsets) - 1) or (np.diff(offsets) != 3).any():
        raise ValueError(
            "mesh has polygons that are not triangles; triangulate it first (mesh.triangulate())"
        )
    faces = vtk_to_numpy(polys.GetConnectivityArray()).reshape(-1, 3)
    return checked_arrays(np.asarray(mesh.points), faces, "mesh.points", "mesh.faces")
