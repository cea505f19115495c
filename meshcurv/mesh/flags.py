"""Per-vertex flag bits: why a vertex's values are special, and how to read them.

Every result of :func:`meshcurv.compute_curvatures` carries ``flags``, an ``(n,)`` ``uint16``
array. A vertex whose flags are 0 has finite values for every computed quantity, from the plain
formulas. Bits combine: ``flags & BOUNDARY`` tests one condition, :func:`~meshcurv.describe_flags`
turns a value into words.

Two bits only inform (:data:`INFORMATIONAL_FLAGS`): ``DEGENERATE_FACE_NEARBY`` and
``DUPLICATE_FACE`` say that a face was left out of the sums, and the values are still the plain
formulas' estimates on the rest of the mesh. Every other bit (:data:`UNUSABLE_FLAGS`) means some
value of the vertex is NaN, or finite but not an estimate of the curvature there. Select the
vertices to trust with :func:`usable` (``flags != 0`` would also drop every vertex of a mesh that
has, say, a duplicate of each face):

>>> import numpy as np
>>> usable(np.array([0, DUPLICATE_FACE, BOUNDARY, BOUNDARY | DUPLICATE_FACE])).tolist()
[True, True, False, False]
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel

#: The vertex belongs to no usable face (none at all, or only faces that are ignored because they
#: repeat a vertex index or duplicate another face). Its normal, areas and curvatures are NaN.
ISOLATED = 1 << 0
#: The vertex lies on an edge that has exactly one face. K uses the boundary rule (pi - sum),
#: which is not an estimate of the Gaussian curvature; H and the fit see a one-sided ring.
BOUNDARY = 1 << 1
#: The vertex lies on an edge shared by three or more faces, or its faces form more than one
#: fan around it (a bow-tie). Values are computed with the plain formulas over all its faces.
NON_MANIFOLD = 1 << 2
#: At least one face at this vertex is degenerate: zero area relative to its edges (collinear or
#: coincident corners), or a repeated vertex index. A zero-area face with three distinct indices
#: keeps its place in the connectivity and adds its limit angles (0, 0, pi for collinear corners)
#: to the angle sums, but no area, no normal and no cotangent weight; a face with a repeated index
#: is ignored altogether (see :mod:`meshcurv.stages.geometry`).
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
#: :func:`meshcurv.orient_faces` repairs this when the surface is orientable.
INCONSISTENT_ORIENTATION = 1 << 7
#: A face at this vertex has the same three vertices as an earlier face (in either winding) and
#: is ignored by every stage; the values are those of the mesh with the duplicate removed.
DUPLICATE_FACE = 1 << 8
#: The vertex has a neighbour at the same position: an edge of length 0, or shorter than
#: ``config.TINY_EDGE_LENGTH`` (1e-140), below which squared lengths underflow float64. The faces
#: on that edge are degenerate; how the angle pi of each such face is shared between the two
#: coincident corners is arbitrary (half each), so K of the pair is right but not of each vertex.
ZERO_LENGTH_EDGE = 1 << 9

FLAG_NAMES: dict[int, str] = {
    ISOLATED: "ISOLATED",
    BOUNDARY: "BOUNDARY",
    NON_MANIFOLD: "NON_MANIFOLD",
    DEGENERATE_FACE_NEARBY: "DEGENERATE_FACE_NEARBY",
    ZERO_AREA: "ZERO_AREA",
    NORMAL_UNDEFINED: "NORMAL_UNDEFINED",
    FIT_FALLBACK: "FIT_FALLBACK",
    INCONSISTENT_ORIENTATION: "INCONSISTENT_ORIENTATION",
    DUPLICATE_FACE: "DUPLICATE_FACE",
    ZERO_LENGTH_EDGE: "ZERO_LENGTH_EDGE",
}

#: One line per flag: what it means for the values of the vertex.
FLAG_MEANINGS: dict[int, str] = {
    ISOLATED: "in no usable face: every value is NaN",
    BOUNDARY: "on a boundary edge: K uses pi - angle sum (not an estimate of K), one-sided ring",
    NON_MANIFOLD: "on a 3+-face edge or a bow-tie vertex: plain formulas, not estimates",
    DEGENERATE_FACE_NEARBY: "touches a zero-area or repeated-index face (which adds no area); "
    "values usable",
    ZERO_AREA: "mixed area is 0: K, H and the mean-curvature normal are NaN",
    NORMAL_UNDEFINED: "face normals cancel or are missing: normal, H, k1, k2 are NaN",
    FIT_FALLBACK: "principal fit not solvable: k1, k2 are NaN, dir1, dir2 the tangent frame",
    INCONSISTENT_ORIENTATION: "faces wound against a neighbour: signs unreliable "
    "(fix: meshcurv.orient_faces)",
    DUPLICATE_FACE: "a duplicate face here was ignored; values usable",
    ZERO_LENGTH_EDGE: "coincides with a neighbour: K of this vertex alone is not an estimate",
}

#: Flags after which some returned value of the vertex may be NaN.
NAN_FLAGS = ISOLATED | ZERO_AREA | NORMAL_UNDEFINED | FIT_FALLBACK

#: Flags that leave every value of the vertex a finite estimate by the plain formulas: a face at
#: the vertex was left out of the sums (zero-area or repeated-index face, duplicate face), and the
#: values are those of the mesh without it.
INFORMATIONAL_FLAGS = DEGENERATE_FACE_NEARBY | DUPLICATE_FACE

#: Flags after which some value of the vertex is NaN or is not an estimate of the curvature at the
#: vertex: NaN (ISOLATED, ZERO_AREA, NORMAL_UNDEFINED, FIT_FALLBACK), a different formula or an
#: ill-defined neighbourhood (BOUNDARY, NON_MANIFOLD, ZERO_LENGTH_EDGE), an unreliable sign
#: (INCONSISTENT_ORIENTATION).
UNUSABLE_FLAGS = (
    ISOLATED
    | BOUNDARY
    | NON_MANIFOLD
    | ZERO_AREA
    | NORMAL_UNDEFINED
    | FIT_FALLBACK
    | INCONSISTENT_ORIENTATION
    | ZERO_LENGTH_EDGE
)

FLAG_DTYPE = np.uint16


def describe_flags(value: int) -> str:
    """Return the names of the bits set in ``value``, joined by ``|`` ("OK" when none is set).

    ``value`` is one entry of a ``flags`` array: an integer from 0 to 65535 (``uint16``). Bits
    that this version does not define are shown as ``UNKNOWN(0x....)``.

    Raises
    ------
    TypeError
        for a value that is not an integer (a float, a string, an array).
    ValueError
        for a negative integer or one above 65535.

    Examples
    --------
    >>> describe_flags(BOUNDARY | FIT_FALLBACK)
    'BOUNDARY|FIT_FALLBACK'
    >>> describe_flags(0)
    'OK'
    >>> describe_flags(0x8002)
    'BOUNDARY|UNKNOWN(0x8000)'
    """
    value = _flag_value(value, "describe_flags")
    names = [name for bit, name in FLAG_NAMES.items() if value & bit]
    unknown = value & ~sum(FLAG_NAMES)
    if unknown:
        names.append(f"UNKNOWN(0x{unknown:04x})")
    return "|".join(names) if names else "OK"


def _flag_value(value, function: str) -> int:
    """``value`` as an int, checked to be one flag value (an integer 0..65535)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(
            f"{function} takes one flag value (an integer 0..65535, one entry of a flags "
            f"array); got {type(value).__name__} {value!r}"
        )
    value = int(value)
    limit = int(np.iinfo(FLAG_DTYPE).max)
    if not 0 <= value <= limit:
        raise ValueError(
            f"flag value {value} is outside 0..{limit}: flags are {np.dtype(FLAG_DTYPE).name} "
            "bit sets (a negative number is a sign-extended or wrongly typed value; pass "
            "int(flags[i]) of the uint16 flags array)"
        )
    return value


def explain_flags(value: int) -> str:
    """Return one line per bit set in ``value``: its name and what it means for the values.

    Raises the same ``TypeError`` / ``ValueError`` as :func:`~meshcurv.describe_flags`.

    Examples
    --------
    >>> print(explain_flags(ISOLATED | ZERO_AREA))
    ISOLATED: in no usable face: every value is NaN
    ZERO_AREA: mixed area is 0: K, H and the mean-curvature normal are NaN
    >>> explain_flags(0)
    'OK: every value is finite and computed by the plain formulas'
    """
    value = _flag_value(value, "explain_flags")
    lines = [f"{FLAG_NAMES[bit]}: {FLAG_MEANINGS[bit]}" for bit in FLAG_NAMES if value & bit]
    unknown = value & ~sum(FLAG_NAMES)
    if unknown:
        lines.append(f"UNKNOWN(0x{unknown:x}): bits not defined by this version of meshcurv")
    return (
        "\n".join(lines)
        if lines
        else "OK: every value is finite and computed by the plain formulas"
    )


def count_flags(flags: np.ndarray) -> dict[str, int]:
    """Count the vertices that carry each flag: ``{"BOUNDARY": 80, ...}`` (zero counts included)."""
    flags = np.asarray(flags)
    return {name: int(np.count_nonzero(flags & bit)) for bit, name in FLAG_NAMES.items()}


def usable(flags, allow: int = 0) -> np.ndarray:
    """Which vertices have values to trust: no flag set but the informational ones (and ``allow``).

    Parameters
    ----------
    flags : (n,) array_like of int, or int
        ``Curvatures.flags``.
    allow : int, default 0
        Further bits to accept, e.g. ``BOUNDARY`` to keep boundary vertices for ``H`` (their ``K``
        is the boundary turning, not a curvature).

    Returns
    -------
    (n,) bool
        True where every bit set is in :data:`INFORMATIONAL_FLAGS` or ``allow``. Bits this
        version of meshcurv does not define count as unusable.

    Examples
    --------
    >>> usable([0, DEGENERATE_FACE_NEARBY, ZERO_AREA, BOUNDARY], allow=BOUNDARY).tolist()
    [True, True, False, True]
    """
    if isinstance(allow, (bool, np.bool_)) or not isinstance(allow, (int, np.integer)):
        raise TypeError(f"allow must be an int of flag bits, e.g. flags.BOUNDARY; got {allow!r}")
    flags = np.asarray(flags)
    if flags.dtype.kind not in "iu":
        raise TypeError(f"flags must be an integer array (Curvatures.flags); got {flags.dtype}")
    return (flags.astype(np.int64) & ~(INFORMATIONAL_FLAGS | int(allow))) == 0


@kernel
def flags_at(
    is_isolated, is_boundary, on_nonmanifold_edge, fan_count, on_inconsistent_edge,
    near_degenerate_face, has_coincident_neighbour, mixed_area, nx, ny, nz,
):  # fmt: skip
    """The flag bits of one vertex from its connectivity checks and its values.

    Everything except ``DUPLICATE_FACE``, the ``DEGENERATE_FACE_NEARBY`` of ignored
    repeated-index faces (both set face by face, where there are such faces) and
    ``FIT_FALLBACK`` (set by the principal-curvature stage). The same bits as
    :func:`meshcurv.mesh.topology.vertex_flags` plus ``ZERO_AREA`` and ``NORMAL_UNDEFINED``.
    """
    bits = 0
    if is_isolated:
        bits |= ISOLATED
    if is_boundary:
        bits |= BOUNDARY
    if on_nonmanifold_edge or fan_count >= 2:
        bits |= NON_MANIFOLD
    if near_degenerate_face:
        bits |= DEGENERATE_FACE_NEARBY
    if has_coincident_neighbour:
        bits |= ZERO_LENGTH_EDGE
    if on_inconsistent_edge:
        bits |= INCONSISTENT_ORIENTATION
    if not mixed_area > 0.0:
        bits |= ZERO_AREA
    if not math.isfinite(nx + ny + nz):  # a unit normal, or NaN in all three
        bits |= NORMAL_UNDEFINED
    return bits
