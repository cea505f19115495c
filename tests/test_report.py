"""inspect_mesh: counts of each defect, topology, and a readable summary; flag text helpers."""

import dataclasses

import messy_cases as mc
import numpy as np
import pytest

import meshcurv
from meshcurv.mesh import flags as fl
from meshcurv.reference import meshes

SPHERE = meshes.icosphere(2)


@pytest.mark.parametrize(
    ("mesh", "chi", "genus", "loops", "components", "closed"),
    [
        (SPHERE, 2, 0, 0, 1, True),
        (meshes.torus(12, 8), 0, 1, 0, 1, True),
        (meshes.two_spheres(1), 4, 0, 0, 2, True),
        (meshes.cylinder(12, 4), 0, 0, 2, 1, False),
        (meshes.height_field("saddle", n=6), 1, 0, 1, 1, False),
    ],
    ids=["sphere", "torus", "two spheres", "cylinder", "disk"],
)
def test_topology_of_clean_meshes(mesh, chi, genus, loops, components, closed):
    r = meshcurv.inspect_mesh(mesh.vertices, mesh.faces)
    assert r.euler_characteristic == chi == mesh.euler_characteristic()
    assert r.genus == genus
    assert r.n_boundary_loops == loops and r.n_components == components
    assert r.closed is closed and r.manifold and r.orientable and r.consistently_oriented
    assert r.problems == ()
    assert r.n_vertices == mesh.n_vertices and r.n_faces == mesh.n_faces
    assert r.n_edges == r.n_vertices + r.n_faces - chi
    text = str(r)
    assert f"Euler characteristic  {chi}" in text and "problems: none" in text
    assert f"genus                 {genus}" in text


def _messy_mesh():
    """A sphere with one of every defect, and the counts each must produce."""
    V, F = SPHERE.vertices, SPHERE.faces.copy()
    n = V.shape[0]
    F[5] = F[5, ::-1]  # 3 inconsistent edges
    V, F = mc.t_junction_sliver(V, F, int(F[100, 0]), int(F[100, 1]))  # 1 zero-area face
    V, F = mc.split_vertex(V, F, int(np.flatnonzero(np.bincount(F.ravel()) == 6)[-1]))
    F = np.vstack([F, F[[200]], [[3, 3, 4]]])  # a duplicate and a repeated index
    fin = V.shape[0]
    e = SPHERE.faces[250, :2]
    V = np.vstack([V, [[3.0, 3, 3]], [[9.0, 9, 9]], [[8.0, 8, 8]]])  # fin tip, two isolated
    F = np.vstack([F, [[e[0], e[1], fin]]])  # a non-manifold edge
    counts = dict(
        n_isolated_vertices=2,
        n_degenerate_faces=3,  # the sliver and the two faces on the zero-length edge
        n_repeated_index_faces=1,
        n_duplicate_faces=1,
        n_zero_length_edges=1,
        n_coincident_vertices=2,
        n_nonmanifold_edges=1,
        n_nonmanifold_vertices=0,
        n_inconsistent_edges=3,
        n_boundary_edges=2,
        n_boundary_loops=1,
        n_components=1,
    )
    assert n < fin
    return V, F, counts


def test_every_defect_is_counted():
    V, F, counts = _messy_mesh()
    r = meshcurv.inspect_mesh(V, F)
    for name, value in counts.items():
        assert getattr(r, name) == value, name
    assert not r.closed and not r.manifold and r.orientable and not r.consistently_oriented
    assert r.genus is None  # a non-manifold edge: no genus
    assert r.n_faces_to_flip == 1
    text = str(r)
    for phrase in (
        "2 isolated vertices",
        "3 zero-area faces",
        "1 face with a repeated vertex index (ignored)",
        "1 duplicate face (ignored)",
        "1 zero-length edge",
        "1 non-manifold edge",
        "3 inconsistently oriented edges",
        "orient_faces would flip 1 face)",
    ):
        assert phrase in text, phrase


def test_report_agrees_with_the_flags():
    V, F, _ = _messy_mesh()
    r = meshcurv.inspect_mesh(V, F)
    with pytest.warns(meshcurv.MeshOrientationWarning, match="3 interior edges"):
        c = meshcurv.compute_curvatures(V, F)
    counts = fl.count_flags(c.flags)
    assert counts["ISOLATED"] == r.n_isolated_vertices
    assert counts["BOUNDARY"] == r.n_boundary_vertices
    assert counts["INCONSISTENT_ORIENTATION"] == 3  # the flipped face's corners
    assert counts["ZERO_LENGTH_EDGE"] == 2 and counts["DUPLICATE_FACE"] == 3
    assert counts["NON_MANIFOLD"] == 2


def test_bowtie_and_several_components_are_listed():
    _, _, V, F, _ = mc.two_spheres_glued_at_a_vertex(SPHERE.vertices, SPHERE.faces)
    V = np.vstack([V, V + [10.0, 0, 0]])
    F = np.vstack([F, F + V.shape[0] // 2])
    r = meshcurv.inspect_mesh(V, F)
    assert r.n_nonmanifold_vertices == 2 and not r.manifold and r.genus is None
    assert r.n_components == 2 and r.component_genus.tolist() == [-1, -1]
    assert "2 bow-tie vertices" in str(r) and "components (vertices" in str(r)


def test_long_component_lists_are_cut_short():
    V, F = mc.grid(2)
    k = 12
    r = meshcurv.inspect_mesh(
        np.vstack([V + [3.0 * i, 0, 0] for i in range(k)]), np.vstack([F + 4 * i for i in range(k)])
    )
    assert r.n_components == k and r.genus == 0 and r.euler_characteristic == k
    assert "... and 4 more" in str(r)


def test_mobius_strip_report():
    V, F = mc.mobius(12)
    r = meshcurv.inspect_mesh(V, F)
    assert not r.orientable and r.n_boundary_loops == 1 and r.euler_characteristic == 0
    assert "no consistent orientation exists" in str(r)
    assert "not orientable" in " ".join(r.problems)


def test_report_is_frozen_and_does_not_modify_input():
    V, F = SPHERE.vertices.copy(), SPHERE.faces.copy()
    r = meshcurv.inspect_mesh(V, F)
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.n_faces = 3
    np.testing.assert_array_equal(F, SPHERE.faces)
    np.testing.assert_array_equal(V, SPHERE.vertices)


def test_explain_flags_text():
    text = meshcurv.explain_flags(fl.BOUNDARY | fl.INCONSISTENT_ORIENTATION)
    assert text.splitlines()[0].startswith("BOUNDARY: ")
    assert "orient_faces" in text.splitlines()[1]
    assert meshcurv.explain_flags(0).startswith("OK")
    assert "UNKNOWN(0x8000)" in meshcurv.explain_flags(1 << 15)
    assert set(fl.FLAG_MEANINGS) == set(fl.FLAG_NAMES)
    assert meshcurv.describe_flags(fl.DUPLICATE_FACE | fl.ZERO_LENGTH_EDGE) == (
        "DUPLICATE_FACE|ZERO_LENGTH_EDGE"
    )
