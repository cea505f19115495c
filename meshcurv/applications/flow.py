r"""Mean curvature flow: implicit (backward Euler), conformalized, and explicit steps.

Convention
----------
With this library's signs (outward normals, ``H = 1/r`` on a sphere, mean-curvature normal
``Hn = -Delta p / 2``) the flow is

.. math:: \frac{\partial p}{\partial t} = -2 H n = \Delta p ,

so a sphere of radius ``r0`` shrinks as ``r(t) = sqrt(r0^2 - 4 t)`` and vanishes at
``t = r0^2 / 4``. Discretely ``Delta p = M^{-1} L p`` with ``L`` the cotangent Laplacian
(:func:`meshcurv.cotangent_laplacian`) and ``M`` the diagonal of mixed Voronoi areas
(:func:`meshcurv.mixed_area`).

Steps
-----
implicit (Desbrun, Meyer, Schröder, Barr 1999)
    backward Euler, one sparse solve per step with ``L`` and ``M`` of the current mesh:
    ``(M - tau L) V' = M V``. Stable for any step ``tau``.
conformal (Kazhdan, Solomon, Ben-Chen 2012)
    the same solve with ``L`` of the *initial* mesh and ``M`` of the current one; this avoids
    the pinch-off singularities of the plain flow (it is a conformal map on genus 0 surfaces).
explicit (teaching)
    forward Euler on the definition, ``p' = p - 2 tau Hn``, with ``Hn`` from
    :func:`meshcurv.compute_curvatures`; only stable for ``tau`` of the order of ``h^2``
    (``h`` the edge length).

Boundary vertices move by the same formula (the natural, Neumann boundary of ``L``); a vertex
without area (isolated, or only degenerate faces) keeps its position.

References
----------
M. Desbrun, M. Meyer, P. Schröder, A. H. Barr, "Implicit Fairing of Irregular Meshes using
Diffusion and Curvature Flow", SIGGRAPH 1999. doi:10.1145/311535.311576

M. Kazhdan, J. Solomon, M. Ben-Chen, "Can Mean-Curvature Flow be Modified to be Non-singular?",
Computer Graphics Forum 31(5), 2012. doi:10.1111/j.1467-8659.2012.03179.x
"""

from __future__ import annotations

import math
import numbers

import numpy as np
import scipy.sparse

from .._validate import check_fits_in_memory, check_mesh
from ..api import compute_curvatures, cotangent_laplacian, mixed_area
from ..config import MAX_FLOW_STEPS
from ..mesh.adjacency import build_adjacency
from ..mesh.ordering import SPDFactor, nested_dissection_order

__all__ = ["METHODS", "explicit_step", "implicit_step", "mean_curvature_flow"]

#: ``method=`` values of :func:`mean_curvature_flow`.
METHODS = ("implicit", "conformal", "explicit")


def _check_step(time_step) -> float:
    if isinstance(time_step, bool) or not isinstance(time_step, numbers.Real):
        raise TypeError(f"time_step must be a positive number; got {time_step!r}")
    if not (math.isfinite(time_step) and time_step > 0):
        raise ValueError(f"time_step must be a positive finite number; got {time_step}")
    return float(time_step)


def _mass(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    area = mixed_area(V, F)
    return np.where(area > 0, area, 0.0)


def implicit_step(vertices, faces, time_step: float, laplacian=None) -> np.ndarray:
    r"""One backward Euler step ``(M - tau L) V' = M V`` of mean curvature flow.

    Parameters
    ----------
    vertices : (n, 3) array_like of float
    faces : (m, 3) array_like of int
    time_step : float
        ``tau > 0``.
    laplacian : scipy.sparse matrix, optional
        ``L`` to use instead of the cotangent Laplacian of ``vertices`` (the conformalized flow
        passes the initial mesh's).

    Returns
    -------
    (n, 3) float64
        The new positions.

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
    >>> s = icosphere(3)
    >>> V = implicit_step(s.vertices, s.faces, 0.01)
    >>> round(float(np.linalg.norm(V, axis=1).mean()), 3)  # r / (1 + 2 tau / r^2)
    0.98
    """
    V, F = check_mesh(vertices, faces)
    return _implicit_step(V, F, _check_step(time_step), laplacian, None)


def _order(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    adj = build_adjacency(F, V.shape[0])
    return nested_dissection_order(V, adj.vv_indptr, adj.vv_indices)


def _implicit_step(V, F, tau, laplacian, order):
    """:func:`implicit_step` on checked arrays, with a reusable elimination ``order``."""
    L = cotangent_laplacian(V, F) if laplacian is None else laplacian
    area = _mass(V, F)
    fixed = ~(area > 0)
    # a vertex without area keeps its position: its row becomes the identity
    diag = np.where(fixed, 1.0, area)
    A = scipy.sparse.diags(diag) - tau * scipy.sparse.diags(~fixed * 1.0) @ L
    if order is None:
        order = _order(V, F)
    # symmetric positive definite, except that the rows of fixed vertices are the identity
    # (their columns keep -tau L entries): diagonal pivots remain valid
    return SPDFactor(A, order).solve(diag[:, None] * V)


def explicit_step(vertices, faces, time_step: float) -> np.ndarray:
    r"""One forward Euler step ``p' = p - 2 tau Hn`` (``Hn``: the mean-curvature normal).

    ``Hn = -Delta p / 2`` from :func:`meshcurv.compute_curvatures` (``mean_normal``); vertices
    where it is NaN keep their position. Stable only for ``tau`` of the order of ``h^2 / 4``.

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
    >>> s = icosphere(3)
    >>> V = explicit_step(s.vertices, s.faces, 1e-4)
    >>> round(float(np.linalg.norm(V, axis=1).mean()), 4)  # r - 2 tau / r
    0.9998
    """
    V, F = check_mesh(vertices, faces)
    tau = _check_step(time_step)
    hn = compute_curvatures(V, F, principal=False).mean_normal
    hn = np.where(np.isfinite(hn), hn, 0.0)
    return V - 2.0 * tau * hn


def mean_curvature_flow(
    vertices,
    faces,
    time_step: float,
    steps: int,
    *,
    method: str = "implicit",
    history: bool = False,
    progress=None,
) -> np.ndarray:
    """Run ``steps`` steps of mean curvature flow ``dp/dt = -2 H n`` (see the module docstring).

    Parameters
    ----------
    vertices : (n, 3) array_like of float
    faces : (m, 3) array_like of int
        Counter-clockwise seen from outside (the flow itself does not depend on the winding).
    time_step : float
        ``tau > 0``; the flow reaches time ``steps * tau``.
    steps : int
        ``>= 0``.
    method : {"implicit", "conformal", "explicit"}, default "implicit"
        Backward Euler with the current ``L`` and ``M``; backward Euler with the initial ``L``
        (Kazhdan, Solomon, Ben-Chen 2012); forward Euler with ``Hn`` (teaching).
    history : bool, default False
        Return every state ``(steps + 1, n, 3)`` instead of the last ``(n, 3)``; refused with a
        ``MemoryError`` before the first step when those states do not fit in memory.
    progress : callable, optional
        Called as ``progress(done, steps)`` after each step (for a progress bar, or to stop by
        raising).

    Returns
    -------
    (n, 3) or (steps + 1, n, 3) float64

    Examples
    --------
    >>> from meshcurv.reference.meshes import icosphere
    >>> s = icosphere(3)
    >>> V = mean_curvature_flow(s.vertices, s.faces, 0.01, 10)  # t = 0.1
    >>> r = float(np.linalg.norm(V, axis=1).mean())
    >>> round(r, 2), round(float(np.sqrt(1 - 4 * 0.1)), 2)
    (0.78, 0.77)
    """
    V, F = check_mesh(vertices, faces)
    tau = _check_step(time_step)
    if isinstance(steps, bool) or not isinstance(steps, numbers.Integral) or steps < 0:
        raise ValueError(f"steps must be a non-negative integer; got {steps!r}")
    if steps > MAX_FLOW_STEPS:
        raise ValueError(
            f"steps must be at most {MAX_FLOW_STEPS:,}; got {steps:,} (for a long flow take a "
            "larger time_step: the implicit steps are stable at any step size)"
        )
    if progress is not None and not callable(progress):
        raise TypeError(f"progress must be callable as progress(done, steps); got {progress!r}")
    if history:
        check_fits_in_memory(
            (int(steps) + 1) * V.nbytes, f"history=True over {steps:,} steps",
            "ask for fewer steps or history=False (the last state only)",
        )  # fmt: skip
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}; got {method!r}")
    L0 = cotangent_laplacian(V, F) if method == "conformal" else None
    order = _order(V, F) if method != "explicit" and steps > 0 else None
    states = [V]
    for done in range(1, int(steps) + 1):
        if method == "explicit":
            V = explicit_step(V, F, tau)
        else:
            V = _implicit_step(V, F, tau, L0, order)
        if history:
            states.append(V)
        if progress is not None:
            progress(done, int(steps))
    return np.stack(states) if history else V
