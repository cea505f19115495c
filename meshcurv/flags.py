"""Per-vertex flag bits: why a vertex's values are special, and how to read them.

Every result of :func:`meshcurv.compute_curvatures` carries ``flags``, an ``(n,)`` ``uint16``
array. A vertex whose flags are 0 has finite values for every computed quantity. Bits combine:
``flags & BOUNDARY`` tests one condition, :func:`describe_flags` turns a value into words.
"""

from __future__ import annotations

import numpy as np

#: The vertex belongs to no face. Its normal, areas and curvatures are NaN.
ISOLATED = 1 << 0
#: The vertex lies on an edge that has exactly one face. K uses the boundary rule (pi - sum),
#: which is not an estimate of the Gaussian curvature; H and the fit see a one-sided ring.
BOUNDARY = 1 << 1
#: The vertex lies on an edge shared by three or more faces, or its faces form more than one
#: fan around it (a bow-tie). Values are computed with the plain formulas over all its faces.
NON_MANIFOLD = 1 << 2
#: At least one face at this vertex is degenerate (zero area relative to its edges). Degenerate
#: faces contribute nothing: no angle, no area, no normal, no cotangent weight.
DEGENERATE_FACE_NEARBY = 1 << 3
#: The mixed area of the vertex is zero (all its faces are degenerate, or it is isolated), so
#: K, H and the mean-curvature normal are NaN.
ZERO_AREA = 1 << 4
#: The vertex normal is undefined (the weighted face normals cancel or there are none); the
#: normal is NaN and so are H and the principal curvatures.
NORMAL_UNDEFINED = 1 << 5
#: The principal-curvature fit could not be solved (fewer than two usable neighbours, or an
#: ill-conditioned system by a scale-free test): k1, k2 are NaN, dir1, dir2 are the frame t1, t2.
FIT_FALLBACK = 1 << 6
#: A face at this vertex is wound against a neighbouring face across a shared edge: the mesh is
#: not consistently oriented here, so signs of H, k1, k2 and normals are unreliable.
INCONSISTENT_ORIENTATION = 1 << 7

FLAG_NAMES: dict[int, str] = {
    ISOLATED: "ISOLATED",
    BOUNDARY: "BOUNDARY",
    NON_MANIFOLD: "NON_MANIFOLD",
    DEGENERATE_FACE_NEARBY: "DEGENERATE_FACE_NEARBY",
    ZERO_AREA: "ZERO_AREA",
    NORMAL_UNDEFINED: "NORMAL_UNDEFINED",
    FIT_FALLBACK: "FIT_FALLBACK",
    INCONSISTENT_ORIENTATION: "INCONSISTENT_ORIENTATION",
}

#: Flags after which some returned value of the vertex may be NaN.
NAN_FLAGS = ISOLATED | ZERO_AREA | NORMAL_UNDEFINED | FIT_FALLBACK

FLAG_DTYPE = np.uint16


def describe_flags(value: int) -> str:
    """Return the names of the bits set in ``value``, joined by ``|`` ("OK" when none is set).

    Examples
    --------
    >>> describe_flags(BOUNDARY | FIT_FALLBACK)
    'BOUNDARY|FIT_FALLBACK'
    >>> describe_flags(0)
    'OK'
    """
    value = int(value)
    names = [name for bit, name in FLAG_NAMES.items() if value & bit]
    unknown = value & ~sum(FLAG_NAMES)
    if unknown:
        names.append(f"UNKNOWN(0x{unknown:x})")
    return "|".join(names) if names else "OK"


def count_flags(flags: np.ndarray) -> dict[str, int]:
    """Count the vertices that carry each flag: ``{"BOUNDARY": 80, ...}`` (zero counts included)."""
    flags = np.asarray(flags)
    return {name: int(np.count_nonzero(flags & bit)) for bit, name in FLAG_NAMES.items()}
