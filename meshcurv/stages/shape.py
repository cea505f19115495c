r"""Descriptors derived from the principal curvatures: shape index, curvedness, shape class.

.. math::

    S = \frac{2}{\pi} \operatorname{atan2}(k_1 + k_2,\; k_1 - k_2) \in [-1, 1], \qquad
    C = \sqrt{\frac{k_1^2 + k_2^2}{2}}

(Koenderink and van Doorn 1992). With ``k1 >= k2`` and this library's sign convention (a sphere
with outward normals has ``k > 0``): ``S = +1`` a cap (convex umbilic), ``+1/2`` a ridge,
``0`` a symmetric saddle, ``-1/2`` a rut (valley), ``-1`` a cup. ``S`` is scale-free; ``C``
carries the size (units 1/length). Where ``k1 = k2 = 0`` the shape index is undefined; atan2
returns 0 there, and the shape class says ``PLANAR``.

The shape class follows the table of the curvature-theory article (below), with a tolerance
``tol`` below which a principal curvature counts as zero:

==========  ======================================
PLANAR      ``|k1| <= tol`` and ``|k2| <= tol``
PARABOLIC   exactly one of ``|k1|, |k2|`` is ``<= tol``
ELLIPTIC    both beyond ``tol``, same sign (K > 0)
HYPERBOLIC  both beyond ``tol``, opposite signs (K < 0)
==========  ======================================

References
----------
J. J. Koenderink, A. J. van Doorn, "Surface shape and curvature scales", Image and Vision
Computing 10(8), 1992. doi:10.1016/0262-8856(92)90076-F --
"Curvature on Surfaces: Theoretical Foundations for Discrete Curvature on Triangle Meshes" (the
curvature-theory article accompanying the btm-framework curvature module), table of local
surface types.
"""

from __future__ import annotations

import numpy as np

PLANAR = 0
PARABOLIC = 1
ELLIPTIC = 2
HYPERBOLIC = 3
#: The fit fell back; the class is unknown.
UNKNOWN = -1

SHAPE_CLASS_NAMES = {
    PLANAR: "planar",
    PARABOLIC: "parabolic",
    ELLIPTIC: "elliptic",
    HYPERBOLIC: "hyperbolic",
    UNKNOWN: "unknown",
}


def shape_index(k1: np.ndarray, k2: np.ndarray) -> np.ndarray:
    """Koenderink's shape index ``(2/pi) atan2(k1 + k2, k1 - k2)``, in ``[-1, 1]``."""
    return (2.0 / np.pi) * np.arctan2(k1 + k2, k1 - k2)


def curvedness(k1: np.ndarray, k2: np.ndarray) -> np.ndarray:
    """Koenderink's curvedness ``sqrt((k1^2 + k2^2) / 2)``."""
    return np.sqrt(0.5 * (k1 * k1 + k2 * k2))


def shape_class(k1: np.ndarray, k2: np.ndarray, tolerance: float) -> np.ndarray:
    """Classify each vertex as PLANAR, PARABOLIC, ELLIPTIC or HYPERBOLIC (UNKNOWN where NaN).

    Parameters
    ----------
    k1, k2 : (n,) float64
    tolerance : float
        Curvatures with ``|k| <= tolerance`` count as zero (units 1/length; the API derives it
        from the mean edge length, so it scales with the mesh).

    Returns
    -------
    (n,) int8
    """
    k1 = np.asarray(k1, dtype=np.float64)
    k2 = np.asarray(k2, dtype=np.float64)
    zero1 = np.abs(k1) <= tolerance
    zero2 = np.abs(k2) <= tolerance
    out = np.full(k1.shape, HYPERBOLIC, dtype=np.int8)
    out[(k1 * k2 > 0) & ~zero1 & ~zero2] = ELLIPTIC
    out[zero1 ^ zero2] = PARABOLIC
    out[zero1 & zero2] = PLANAR
    out[~(np.isfinite(k1) & np.isfinite(k2))] = UNKNOWN
    return out
