"""How every quantity must transform when a known mesh is moved, scaled, relabelled or flipped."""

import warnings

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import meshcurv
from meshcurv.reference import meshes

BASES = {
    "torus": meshes.torus(14, 8, jitter=0.25),
    "ellipsoid": meshes.ellipsoid(2),
    "saddle": meshes.height_field("saddle", 7, jitter=0.25),
}
REFERENCE = {name: meshcurv.compute_curvatures(m.vertices, m.faces) for name, m in BASES.items()}
SCALARS = ("gaussian", "mean", "mixed_area", "angle_sum", "angle_defect", "k1", "k2")

base_names = st.sampled_from(sorted(BASES))
seeds = st.integers(0, 2**32 - 1)


def _close(a, b, scale=None, rtol=1e-9):
    scale = np.max(np.abs(b)) if scale is None else scale
    np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * scale)


def _same_direction_up_to_sign(a, b, where):
    cos = np.abs(np.sum(a[where] * b[where], axis=1))
    assert np.all(cos >= 1 - 1e-8)


def _separated(c):
    return np.abs(c.k1 - c.k2) > 1e-3 * np.max(np.abs(c.k1))


@given(name=base_names, seed=seeds, shift=st.tuples(*[st.floats(-10, 10)] * 3))
def test_rigid_motion(name, seed, shift):
    mesh, ref = BASES[name], REFERENCE[name]
    R = Rotation.random(random_state=seed).as_matrix()
    c = meshcurv.compute_curvatures(mesh.vertices @ R.T + np.array(shift), mesh.faces)
    for q in SCALARS:
        _close(getattr(c, q), getattr(ref, q), rtol=1e-8)
    _close(c.normals, ref.normals @ R.T, scale=1.0)
    _close(c.mean_normal, ref.mean_normal @ R.T, scale=np.max(np.abs(ref.mean_normal)))
    _same_direction_up_to_sign(c.dir1, ref.dir1 @ R.T, _separated(ref))
    _same_direction_up_to_sign(c.dir2, ref.dir2 @ R.T, _separated(ref))
    np.testing.assert_array_equal(c.flags, ref.flags)


@given(name=base_names, exponent=st.floats(-4, 4))
def test_scaling(name, exponent):
    mesh, ref = BASES[name], REFERENCE[name]
    s = 10.0**exponent
    c = meshcurv.compute_curvatures(mesh.vertices * s, mesh.faces)
    _close(c.gaussian, ref.gaussian / s**2)
    _close(c.mean, ref.mean / s)
    _close(c.k1, ref.k1 / s)
    _close(c.k2, ref.k2 / s)
    _close(c.mixed_area, ref.mixed_area * s**2)
    _close(c.angle_sum, ref.angle_sum)
    _close(c.shape_index, ref.shape_index, scale=1.0, rtol=1e-7)
    np.testing.assert_array_equal(c.flags, ref.flags)
    np.testing.assert_array_equal(c.shape_class, ref.shape_class)


@given(name=base_names, seed=seeds)
def test_relabelling_permutes_the_output(name, seed):
    mesh, ref = BASES[name], REFERENCE[name]
    rng = np.random.default_rng(seed)
    perm = rng.permutation(mesh.n_vertices)  # new vertex k is old vertex perm[k]
    inverse = np.argsort(perm)
    faces = inverse[mesh.faces][rng.permutation(mesh.n_faces)]
    faces = np.roll(faces, rng.integers(3), axis=1)  # rotate the corners of every face
    c = meshcurv.compute_curvatures(mesh.vertices[perm], faces)
    for q in SCALARS:
        _close(getattr(c, q), getattr(ref, q)[perm], rtol=1e-10)
    _close(c.normals, ref.normals[perm], scale=1.0, rtol=1e-12)
    _same_direction_up_to_sign(c.dir1, ref.dir1[perm], _separated(ref)[perm])


@given(name=base_names)
def test_reversed_winding(name):
    mesh, ref = BASES[name], REFERENCE[name]
    with warnings.catch_warnings():  # closed bases are inside out now, and warned about
        warnings.simplefilter("ignore", meshcurv.MeshOrientationWarning)
        c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces[:, ::-1])
    _close(c.gaussian, ref.gaussian, rtol=1e-12)
    _close(c.mixed_area, ref.mixed_area, rtol=1e-12)
    _close(c.mean, -ref.mean, rtol=1e-12)
    _close(c.normals, -ref.normals, scale=1.0, rtol=1e-12)
    # the shape operator changes sign: k1 and k2 swap roles and signs
    _close(c.k1, -ref.k2, rtol=1e-10)
    _close(c.k2, -ref.k1, rtol=1e-10)
    _same_direction_up_to_sign(c.dir1, ref.dir2, _separated(ref))
    _close(c.shape_index, -ref.shape_index, scale=1.0, rtol=1e-8)


@given(name=base_names, frame_angle=st.floats(-np.pi, np.pi))
def test_choice_of_tangent_frame_does_not_matter(name, frame_angle):
    mesh, ref = BASES[name], REFERENCE[name]
    ref = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, estimator="lsq")
    k1, k2, dir1, _ = meshcurv.principal_curvatures(
        mesh.vertices, mesh.faces, _frame_angle=frame_angle, estimator="lsq"
    )
    _close(k1, ref.k1, rtol=1e-10)
    _close(k2, ref.k2, rtol=1e-10)
    _same_direction_up_to_sign(dir1, ref.dir1, _separated(ref))


@given(name=base_names)
def test_directions_are_an_orthonormal_tangent_frame(name):
    c = REFERENCE[name]
    for d in (c.dir1, c.dir2):
        np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0, atol=1e-12)
        np.testing.assert_allclose(np.sum(d * c.normals, axis=1), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.sum(c.dir1 * c.dir2, axis=1), 0.0, atol=1e-12)
    assert np.all(c.k1 >= c.k2)
