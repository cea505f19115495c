"""Fuzzing: random (often nonsense) arrays either raise ValueError/TypeError or give honest results.

"Honest" means: arrays of the right shapes, and NaN or inf only at vertices whose flags contain a
bit of ``flags.NAN_FLAGS``; never another exception, never a crash of the process.
"""

import warnings

import numpy as np
from conftest import JIT_DISABLED
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import meshcurv
from meshcurv.mesh import flags as fl

EXAMPLES = 40 if JIT_DISABLED else 200

# coordinates from a small set make coincident points, collinear triples and flat fans likely
SIMPLE = st.sampled_from([0.0, 1.0, -1.0, 0.5, 2.0])


def coordinates(dtype):
    dtype = np.dtype(dtype)
    return st.one_of(
        SIMPLE,
        st.floats(-10, 10, width=8 * dtype.itemsize),
        hnp.from_dtype(dtype, allow_nan=True, allow_infinity=True),
    )


@st.composite
def vertex_arrays(draw):
    n = draw(st.integers(0, 9) if draw(st.integers(0, 9)) == 0 else st.integers(1, 9))
    shape = draw(st.sampled_from([(n, 3)] * 8 + [(n, 2), (n, 4), (3 * n,), (n, 3, 1), (n, 0), ()]))
    dtype = draw(
        st.sampled_from(
            [np.float64] * 12
            + [np.float32, np.float16, np.int32, np.uint8, ">f8", np.bool_, np.complex128]
        )
    )
    if np.dtype(dtype).kind == "f":
        elements = coordinates(dtype) if draw(st.booleans()) else SIMPLE
        array = draw(hnp.arrays(dtype, shape, elements=elements))
    else:
        array = draw(hnp.arrays(dtype, shape))
    kind = draw(st.integers(0, 19))
    if kind == 0:
        return array.tolist()
    if kind == 1:
        return array.astype(object)
    return array


@st.composite
def face_arrays(draw, n):
    m = draw(st.integers(0, 14) if draw(st.integers(0, 9)) == 0 else st.integers(1, 14))
    shape = draw(st.sampled_from([(m, 3)] * 24 + [(m, 4), (3 * m,), (m, 2), (m, 0)]))
    dtype = draw(
        st.sampled_from(
            [np.int64] * 12 + [np.int32, np.uint16, np.float64, ">i4", np.bool_, np.complex64]
        )
    )
    hi = max(n - 1, 0)
    if draw(st.integers(0, 4)) == 0:
        elements = st.integers(-2, hi + 2)  # sometimes out of range
    else:
        elements = st.integers(0, hi)
    if np.dtype(dtype).kind in "iuf":
        if np.dtype(dtype).kind == "u":
            elements = st.integers(0, hi + 2)
        array = draw(hnp.arrays(dtype, shape, elements=elements))
        if np.dtype(dtype).kind == "f" and draw(st.booleans()):
            array = array + draw(st.sampled_from([0.0, 0.5, np.nan]))
    else:
        array = draw(hnp.arrays(dtype, shape))
    kind = draw(st.integers(0, 19))
    if kind == 0:
        return array.tolist()
    if kind == 1:  # ragged: mixed triangles and quads
        rows = array.reshape(-1).tolist()
        return [rows[i : i + 3 + (i % 2)] for i in range(0, len(rows), 3)]
    return array


def _n_rows(vertices):
    return np.asarray(vertices, dtype=object).shape[0] if len(np.shape(vertices)) else 0


def check_honest(c, n):
    assert c.flags.shape == (n,) and c.flags.dtype == fl.FLAG_DTYPE
    nan_allowed = (c.flags & fl.NAN_FLAGS) != 0
    for name in ("gaussian", "mean", "mixed_area", "angle_sum", "angle_defect", "k1", "k2"):
        values = getattr(c, name)
        assert values.shape == (n,), name
        bad = ~np.isfinite(values)
        assert not (bad & ~nan_allowed).any(), (name, values, c.flags)
    for name in ("normals", "mean_normal", "dir1", "dir2"):
        values = getattr(c, name)
        assert values.shape == (n, 3), name
        bad = ~np.isfinite(values).all(axis=1)
        assert not (bad & ~nan_allowed).any(), (name, values, c.flags)
    assert np.all(c.mixed_area[np.isfinite(c.mixed_area)] >= 0)
    assert np.all((c.k1 >= c.k2)[np.isfinite(c.k1)])


@settings(max_examples=EXAMPLES, deadline=None)
@given(data=st.data())
def test_random_input_raises_cleanly_or_returns_honest_values(data):
    vertices = data.draw(vertex_arrays(), label="vertices")
    n = _n_rows(vertices) if np.ndim(np.asarray(vertices, dtype=object)) >= 1 else 0
    faces = data.draw(face_arrays(max(n, 1)), label="faces")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", meshcurv.MeshOrientationWarning)
        try:
            c = meshcurv.compute_curvatures(vertices, faces)
        except (ValueError, TypeError):
            return
    check_honest(c, np.asarray(vertices).shape[0])
    o = meshcurv.orient_faces(vertices, faces)
    assert o.faces.shape == np.asarray(faces).shape and o.flipped.dtype == bool
    r = meshcurv.inspect_mesh(vertices, faces)
    assert r.n_vertices == np.asarray(vertices).shape[0]
    assert len(str(r)) > 0


@settings(max_examples=EXAMPLES, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(3, 12),
    m=st.integers(1, 24),
    grid=st.sampled_from([1, 2, 3, 0]),
)
def test_valid_index_soup_never_gives_unflagged_nan(seed, n, m, grid):
    # always-valid input, so the property is exercised on every example: random triangle soup
    # with coincident points (integer grids), collinear triples, repeats and duplicates
    rng = np.random.default_rng(seed)
    V = rng.integers(0, grid, (n, 3)).astype(float) if grid else rng.normal(size=(n, 3))
    F = rng.integers(0, n, (m, 3))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", meshcurv.MeshOrientationWarning)
        c = meshcurv.compute_curvatures(V, F)
    check_honest(c, n)
    o = meshcurv.orient_faces(V, F)
    again = meshcurv.build_adjacency(o.faces, n)
    r = meshcurv.inspect_mesh(V, F)
    if r.orientable:  # after orienting, no patch has an inconsistent edge left
        assert again.n_inconsistent_edges == 0
