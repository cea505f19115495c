"""inspect_mesh and compute_curvatures tell the truth: inside-out components, soups, seams,
near-coincident vertices, double-sided sheets, patches against components, Gauss-Bonnet."""

import math
import warnings

import messy_cases as mc
import numpy as np
import pytest

import meshcurv
from meshcurv.config import NEAR_COINCIDENT_RTOL
from meshcurv.mesh import flags as fl
from meshcurv.reference import meshes

SPHERE = meshes.icosphere(2)
V0, F0 = SPHERE.vertices, SPHERE.faces


def _no_warning(V, F):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return meshcurv.compute_curvatures(V, F)


def _unweld(V, F, faces):
    """Give ``faces`` their own copies of their vertices (cut the mesh open around them)."""
    F = F.copy()
    used = np.unique(F[faces])
    new = np.arange(V.shape[0], V.shape[0] + used.size)
    remap = np.arange(V.shape[0])
    remap[used] = new
    F[faces] = remap[F[faces]]
    return np.vstack([V, V[used]]), F


# --- inside out --------------------------------------------------------------------------------


def test_inside_out_sphere_is_reported_warned_and_fixed():
    F = F0[:, ::-1]
    r = meshcurv.inspect_mesh(V0, F)
    assert r.inside_out and r.n_inside_out_components == 1 and r.consistently_oriented
    assert r.component_volume[0] < 0
    assert any(p.startswith("inside out") and "orient_faces" in p for p in r.problems)
    assert "orientation           consistent, inside out (orient_faces would flip 320" in str(r)
    with pytest.warns(meshcurv.MeshOrientationWarning, match="the mesh is inside out"):
        c = meshcurv.compute_curvatures(V0, F)
    assert (c.mean < 0).all()
    fixed = meshcurv.orient_faces(V0, F).faces
    c = _no_warning(V0, fixed)
    assert (c.mean > 0).all()
    r = meshcurv.inspect_mesh(V0, fixed)
    assert not r.inside_out and r.problems == () and r.component_volume[0] > 0


def test_one_inside_out_component_of_two():
    V = np.vstack([V0, V0 + [5.0, 0, 0]])
    F = np.vstack([F0, F0[:, ::-1] + V0.shape[0]])
    r = meshcurv.inspect_mesh(V, F)
    assert r.n_inside_out_components == 1 and r.n_components == 2
    assert "1 of 2 closed components inside out" in " ".join(r.problems)
    with pytest.warns(meshcurv.MeshOrientationWarning, match="1 of 2 closed components is"):
        meshcurv.compute_curvatures(V, F)


def test_a_cavity_is_not_called_inside_out():
    # a hollow ball: the inner wall faces the cavity (negative volume), rightly
    V = np.vstack([V0, 0.5 * V0])
    F = np.vstack([F0, F0[:, ::-1] + V0.shape[0]])
    _no_warning(V, F)
    r = meshcurv.inspect_mesh(V, F)
    assert r.n_inside_out_components == 0 and r.n_enclosed_negative_components == 1
    assert "1 closed component with negative signed volume inside another" in str(r)


def test_open_and_inconsistent_meshes_have_no_inside_out_sign():
    V, F = mc.grid(5)
    r = meshcurv.inspect_mesh(V, F[:, ::-1])
    assert not r.inside_out and np.isnan(r.component_volume).all()
    F = F0.copy()
    F[3] = F[3, ::-1]
    with pytest.warns(meshcurv.MeshOrientationWarning) as record:
        meshcurv.compute_curvatures(V0, F)
    assert len(record) == 1 and "not consistently oriented" in str(record[0].message)


# --- soups, seams, near-coincident vertices, double-sided sheets --------------------------------


def test_triangle_soup_is_named():
    V = V0[F0.ravel()]
    F = np.arange(V.shape[0]).reshape(-1, 3)
    r = meshcurv.inspect_mesh(V, F)
    assert r.is_soup and r.n_components == F.shape[0]
    assert r.problems[0].startswith(f"triangle soup: no two of the {F.shape[0]} faces share")
    assert "weld them" in r.problems[0]
    assert not meshcurv.inspect_mesh(*mc.grid(3)).is_soup


def test_uv_seam_split_is_named():
    # cut the sphere open along the faces with x > 0: every boundary edge has a twin
    V, F = _unweld(V0, F0, np.flatnonzero(V0[F0].mean(axis=1)[:, 0] > 0))
    r = meshcurv.inspect_mesh(V, F)
    assert r.n_boundary_edges > 0 and r.n_seam_edges == r.n_boundary_edges
    assert any(p.startswith("every boundary edge is on an unwelded seam") for p in r.problems)
    assert r.n_coincident_vertices > 0 and not r.is_soup
    # a real hole is not a seam
    r = meshcurv.inspect_mesh(V0, np.delete(F0, [0, 7], axis=0))
    assert r.n_boundary_edges == 6 and r.n_seam_edges == 0


@pytest.mark.parametrize(("factor", "near"), [(0.5, True), (2.0, False)])
def test_near_coincident_vertices_on_both_sides_of_the_tolerance(factor, near):
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [1, 0, 0], [0, 1, 0]])
    diagonal = math.sqrt(2.0)
    V[4, 1] += factor * NEAR_COINCIDENT_RTOL * diagonal  # the second triangle's copies moved
    F = np.array([[0, 1, 2], [4, 3, 5]])
    r = meshcurv.inspect_mesh(V, F)
    assert r.n_near_coincident_vertices == (2 if near else 0)
    assert r.n_coincident_vertices == 2  # vertex 5 is an exact copy of vertex 2
    assert any("within 1e-10 x the bounding-box diagonal" in p for p in r.problems) is near


def test_a_mesh_of_one_point_has_coincident_but_no_near_coincident_vertices():
    r = meshcurv.inspect_mesh(np.zeros((3, 3)), [[0, 1, 2]])
    assert r.bounding_box_diagonal == 0.0
    assert r.n_coincident_vertices == 3
    assert r.n_near_coincident_vertices == 0


def test_double_sided_sheet_is_named_and_its_values_are_usable():
    V, F = mc.grid(6, z=lambda x, y: 0.1 * x * x)
    F2 = np.vstack([F, F[:, ::-1]])
    r = meshcurv.inspect_mesh(V, F2)
    assert r.is_double_sided and r.n_reversed_duplicate_faces == F.shape[0]
    assert any(p.startswith("double-sided: each of the") for p in r.problems)
    c = meshcurv.compute_curvatures(V, F2)
    assert (c.flags & fl.DUPLICATE_FACE).all()  # a `flags == 0` filter would keep nothing
    interior = fl.usable(c.flags)
    np.testing.assert_array_equal(interior, ~c.is_boundary)
    c1 = meshcurv.compute_curvatures(V, F)
    np.testing.assert_array_equal(c.mean[interior], c1.mean[interior])
    # a single reversed duplicate is a duplicate, named with its winding
    r = meshcurv.inspect_mesh(V, np.vstack([F, F[:1, ::-1], F[1:2]]))
    assert not r.is_double_sided
    assert "2 duplicate faces (ignored), 1 of them with reversed winding" in r.problems


# --- components and patches -------------------------------------------------------------------


def test_patches_and_components_are_both_named():
    _, _, V, F, _ = mc.two_spheres_glued_at_a_vertex(V0, F0)
    r = meshcurv.inspect_mesh(V, F)
    o = meshcurv.orient_faces(V, F)
    assert r.n_components == 1 and r.n_patches == 2 == o.n_components
    assert "components            1 (2 patches" in str(r)
    r = meshcurv.inspect_mesh(V0, F0)
    assert r.n_patches == r.n_components == 1 and "patches" not in str(r)


def test_inconsistent_patches_count_as_one_component():
    # every face of a strip alternately reversed: one component, one patch, many flips
    V, F = mc.grid(6)
    F = F.copy()
    F[::2] = F[::2, ::-1]
    r = meshcurv.inspect_mesh(V, F)
    assert r.n_components == 1 and r.n_patches == meshcurv.orient_faces(V, F).n_components == 1


# --- Gauss-Bonnet -----------------------------------------------------------------------------


def _fin():
    e = F0[10, :2]
    return np.vstack([V0, [[3.0, 3, 3]]]), np.vstack([F0, [[e[0], e[1], V0.shape[0]]]])


def _boundary_bowtie():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]])
    return V, np.array([[0, 1, 2], [0, 3, 4]])


def _closed_bowtie():
    return mc.two_spheres_glued_at_a_vertex(V0, F0)[2:4]


def _three_sheets():
    # three triangles on one edge
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [0, -1, 0.5]])
    return V, np.array([[0, 1, 2], [0, 1, 3], [1, 0, 4]])


@pytest.mark.parametrize(
    ("make", "excess"),
    [
        (lambda: (V0, F0), 0),
        (lambda: mc.grid(5), 0),
        (lambda: (meshes.torus(12, 8).vertices, meshes.torus(12, 8).faces), 0),
        (_fin, -2),
        (_boundary_bowtie, 1),
        (_closed_bowtie, 0),
        (_three_sheets, 0),
    ],
    ids=["sphere", "disk", "torus", "fin", "boundary bow-tie", "closed bow-tie", "3 sheets"],
)
def test_gauss_bonnet_target_is_exact_and_the_note_fires_only_when_non_manifold(make, excess):
    V, F = make()
    r = meshcurv.inspect_mesh(V, F)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", meshcurv.MeshOrientationWarning)
        c = meshcurv.compute_curvatures(V, F)
    assert r.gauss_bonnet_excess == excess
    lines = r.gauss_bonnet_lines(c)
    total, target = (float(x) for x in lines[1].split("(")[0].split(" vs "))
    assert target == pytest.approx(2 * math.pi * r.euler_characteristic + math.pi * excess)
    assert total == pytest.approx(target, abs=1e-9)
    assert ("change the sum by" in lines[1]) is (not r.manifold)
    assert ("non-manifold correction" in lines[0]) is (not r.manifold)


def test_info_lines_use_the_usable_filter():
    V, F = mc.grid(6, z=lambda x, y: 0.1 * x * y)
    r = meshcurv.inspect_mesh(V, F)
    c = meshcurv.compute_curvatures(V, F)
    text = "\n".join(r.info_lines(c))
    k = int(fl.usable(c.flags).sum())
    assert k == 16 and f"values usable at {k} of 36 vertices" in text
    assert f"curvature over {k} vertices with usable values" in text
    assert text.startswith(str(r)) and "Gauss-Bonnet" in text and "BOUNDARY 20" in text
