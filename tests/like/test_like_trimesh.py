"""meshcurv.like.trimesh: the ball measures; against trimesh if installed, brute force always."""

from __future__ import annotations

import types

import numpy as np
import pytest
from meshes_for_like import like_meshes, relative

import meshcurv
from meshcurv.like import trimesh as lt
from meshcurv.reference.meshes import height_field, icosphere

MESHES = like_meshes()


def mean_edge(V, F) -> float:
    E = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    E = np.unique(E, axis=0)
    return float(np.linalg.norm(V[E[:, 0]] - V[E[:, 1]], axis=1).mean())


def brute_gaussian(V, F, X, r):
    D = lt.vertex_defects(V, F)
    d2 = ((X[:, None, :] - V[None, :, :]) ** 2).sum(axis=2)
    return np.where(d2 <= r * r, D[None, :], 0.0).sum(axis=1)


def brute_mean(V, F, X, r):
    """Every edge shared by two faces, dihedral angle from first principles, exact clipping."""
    edges = {}
    for f, tri in enumerate(F):
        for c in range(3):
            key = tuple(sorted((int(tri[c]), int(tri[(c + 1) % 3]))))
            edges.setdefault(key, []).append(f)
    out = np.zeros(len(X))
    for (a, b), faces in edges.items():
        if len(faces) != 2:
            continue
        f, g = sorted(faces)
        n = [np.cross(V[F[k, 1]] - V[F[k, 0]], V[F[k, 2]] - V[F[k, 0]]) for k in (f, g)]
        n = [v / np.linalg.norm(v) for v in n]
        angle = np.arccos(np.clip(n[0] @ n[1], -1, 1))
        u = [w for w in F[g] if w not in (a, b)][0]
        sign = 1.0 if (V[u] - V[a]) @ n[0] < 1e-8 else -1.0
        L = V[b] - V[a]
        o = V[a] - X  # (k, 3)
        lo = o @ L
        disc = lo**2 - (L @ L) * ((o * o).sum(axis=1) - r * r)
        root = np.sqrt(np.maximum(disc, 0.0))
        d1 = np.clip((-lo - root) / (L @ L), 0, 1)
        d2 = np.clip((-lo + root) / (L @ L), 0, 1)
        out += np.where(disc > 0, (d2 - d1) * np.linalg.norm(L), 0.0) * angle * sign / 2
    return out


@pytest.fixture(scope="module")
def trimesh():
    return pytest.importorskip("trimesh")


@pytest.mark.parametrize("name", sorted(MESHES))
def test_against_brute_force(name):
    V, F = MESHES[name]
    h = mean_edge(V, F)
    X = np.vstack([V[::9], V[:5] + 0.3 * h])
    for r in (0.0, 0.7 * h, 2 * h):
        K = lt.discrete_gaussian_curvature_measure((V, F), X, r)
        np.testing.assert_allclose(K, brute_gaussian(V, F, X, r), rtol=0, atol=1e-12)
    r = 2 * h
    H = lt.discrete_mean_curvature_measure((V, F), X, r)
    np.testing.assert_allclose(H, brute_mean(V, F, X, r), rtol=0, atol=1e-12)


def test_defects_and_gauss_bonnet():
    V, F = MESHES["icosphere"]
    np.testing.assert_allclose(lt.vertex_defects(V, F), meshcurv.angle_defect(V, F), atol=1e-13)
    K = lt.discrete_gaussian_curvature_measure((V, F), V, 0.0)
    np.testing.assert_allclose(K, meshcurv.angle_defect(V, F), atol=1e-13)
    whole = lt.discrete_gaussian_curvature_measure((V, F), [[0.0, 0.0, 0.0]], 1.5)
    assert whole[0] == pytest.approx(4 * np.pi, abs=1e-12)
    # a degenerate face adds no angles (trimesh zeroes faces with an angle below 1e-8)
    V2 = np.vstack([V, [[0, 0, 5.0], [1, 0, 5.0], [2, 0, 5.0]]])
    F2 = np.vstack([F, [[len(V), len(V) + 1, len(V) + 2]]])
    assert (lt.vertex_defects(V2, F2)[-3:] == 2 * np.pi).all()


def test_mean_measure_sphere_flat_and_sign():
    s = icosphere(4)
    r = 0.2
    H = lt.discrete_mean_curvature_measure((s.vertices, s.faces), s.vertices[::50], r)
    np.testing.assert_allclose(H / (np.pi * r**2), 1.0, atol=0.05)  # H = 1 on the unit sphere
    flipped = lt.discrete_mean_curvature_measure((s.vertices, s.faces[:, ::-1]), s.vertices[:3], r)
    assert (flipped < 0).all()  # concave seen from the normals
    m = height_field("bowl", 9)
    V = m.vertices.copy()
    V[:, 2] = 0.0
    assert np.abs(lt.discrete_mean_curvature_measure((V, m.faces), V, 0.5)).max() < 1e-7
    one = lt.discrete_mean_curvature_measure((V[:3], [[0, 1, 2]]), V[:3], 0.5)
    np.testing.assert_array_equal(one, 0.0)  # no edge with two faces


def test_face_repeating_a_vertex_makes_its_edge_non_manifold():
    V, F = MESHES["torus_jittered"]
    F2 = np.vstack([F, [[0, 0, 1]]])  # edge (0, 1) now appears four times: left out
    X = V[:6]
    H = lt.discrete_mean_curvature_measure((V, F2), X, 0.5)
    np.testing.assert_allclose(H, brute_mean(V, F2, X, 0.5), rtol=0, atol=1e-12)
    assert not np.allclose(H, lt.discrete_mean_curvature_measure((V, F), X, 0.5))


def test_duck_typed_mesh_and_return_shape():
    V, F = MESHES["torus_jittered"]
    mesh = types.SimpleNamespace(vertices=V, faces=F)
    X = V[:4]
    K = lt.discrete_gaussian_curvature_measure(mesh, X, 0.3)
    H = lt.discrete_mean_curvature_measure(mesh, X, 0.3)
    assert K.shape == H.shape == (4,) and K.dtype == H.dtype == np.float64
    np.testing.assert_array_equal(K, lt.discrete_gaussian_curvature_measure((V, F), X, 0.3))


def test_bad_arguments():
    V, F = MESHES["icosphere"]
    with pytest.raises(ValueError, match=r"points must have shape \(k, 3\); got one point"):
        lt.discrete_gaussian_curvature_measure((V, F), V[0], 0.1)
    with pytest.raises(ValueError, match=r"points must have shape \(k, 3\)"):
        lt.discrete_mean_curvature_measure((V, F), V[:, :2], 0.1)
    with pytest.raises(TypeError, match="points must be a"):
        lt.discrete_mean_curvature_measure((V, F), [[1, 2, "x"]], 0.1)
    with pytest.raises(ValueError, match="points contain NaN"):
        lt.discrete_mean_curvature_measure((V, F), [[np.nan, 0, 0]], 0.1)
    with pytest.raises(ValueError, match="radius must be finite and >= 0"):
        lt.discrete_gaussian_curvature_measure((V, F), V, -1.0)
    with pytest.raises(TypeError, match="radius must be a real number"):
        lt.discrete_gaussian_curvature_measure((V, F), V, "1")
    with pytest.raises(TypeError, match=r"mesh must be a trimesh.Trimesh .* or a \(V, F\)"):
        lt.discrete_gaussian_curvature_measure(np.zeros((3, 3)), V, 0.1)
    with pytest.raises(TypeError, match="sequence of 3 items"):
        lt.discrete_gaussian_curvature_measure((V, F, F), V, 0.1)
    with pytest.raises(ValueError, match=r"mesh\[1\] \(faces\) must have shape"):
        lt.discrete_gaussian_curvature_measure((V, F[:, :2]), V, 0.1)
    with pytest.raises(ValueError, match=r"mesh\[0\] \(vertices\) must have shape"):
        lt.discrete_gaussian_curvature_measure((V[:, :2], F), V, 0.1)


@pytest.mark.parametrize("name", sorted(MESHES))
def test_matches_trimesh(trimesh, name):
    from trimesh import curvature

    V, F = MESHES[name]
    mesh = trimesh.Trimesh(V, F, process=False)
    h = float(mesh.edges_unique_length.mean())
    rng = np.random.default_rng(4)
    X = np.vstack([V[::2], V[:20] + rng.normal(scale=h, size=(20, 3))])
    for r in (0.0, 0.5 * h, 2 * h, 5 * h):
        ours = lt.discrete_gaussian_curvature_measure(mesh, X, r)
        theirs = curvature.discrete_gaussian_curvature_measure(mesh, X, r)
        assert relative(ours, theirs) < 1e-12
        ours = lt.discrete_mean_curvature_measure(mesh, X, r)
        theirs = curvature.discrete_mean_curvature_measure(mesh, X, r)
        if r == 0.0:
            np.testing.assert_array_equal(ours, 0.0)
            continue
        assert relative(ours, theirs) < 1e-12


@pytest.mark.parametrize("corner", [0, 1, 2])
@pytest.mark.parametrize("far", [1e7, 1e9])
def test_a_face_with_a_needle_corner_gives_no_angles(corner, far):
    """A face whose angle at any one corner is below TOL_MERGE (1e-8) adds no angle to any of
    its vertices; at 1e7 the angle (1e-7) is above it and the face counts."""
    V = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, far, 0.0]])
    F = np.roll(np.array([[0, 1, 2]]), corner, axis=1)  # the needle corner at position corner
    D = lt.vertex_defects(V, F)
    if far > 1 / lt.TOL_MERGE:
        assert np.array_equal(D, np.full(3, 2 * np.pi))
    else:
        assert D[2] > 2 * np.pi - 1e-6 and D[0] < 2 * np.pi - 1.5 and D[1] < 2 * np.pi - 1.5
    try:
        import trimesh
    except ImportError:
        return
    assert np.allclose(trimesh.Trimesh(V, F, process=False).vertex_defects, D, rtol=0, atol=1e-12)
