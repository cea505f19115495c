"""Ridges and valleys: ellipsoid ridges on the principal planes, torus crests on the equators."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

import meshcurv
from meshcurv.applications.features import (
    FeatureLines,
    draw_feature_lines,
    extremal_lines,
    ridges,
    valleys,
    vertex_gradient,
    write_vtp,
)
from meshcurv.reference.meshes import ellipsoid, icosphere, torus

AXES = np.array([3.0, 2.0, 1.0])


@pytest.fixture(scope="module")
def ell():
    e = ellipsoid(4, axes=tuple(AXES))
    return e, meshcurv.compute_curvatures(e.vertices, e.faces, estimator="quadric")


def midpoints(lines):
    return 0.5 * (lines.points[lines.segments[:, 0]] + lines.points[lines.segments[:, 1]])


def test_ellipsoid_ridges_lie_on_the_principal_planes(ell):
    e, c = ell
    lines = ridges(e.vertices, e.faces, c)
    assert lines.n_segments > 60
    off = np.min(np.abs(midpoints(lines)) / AXES, axis=1)
    assert off.max() < 1e-9
    # the sharpest ridge, where the thin c-axis bends the surface most: the z = 0 ellipse
    sharp = ridges(e.vertices, e.faces, c, threshold=2.5)
    assert sharp.n_segments > 20
    np.testing.assert_allclose(sharp.points[:, 2], 0.0, atol=1e-9)
    assert (sharp.strength >= 2.5).all()


@pytest.mark.slow
def test_default_curvatures_are_the_quadric_fit(ell):
    e, c = ell
    a = ridges(e.vertices, e.faces)
    b = ridges(e.vertices, e.faces, c)
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.segments, b.segments)


def test_threshold_from_both_sides(ell):
    e, c = ell
    lines = ridges(e.vertices, e.faces, c)
    s = np.sort(lines.strength)[len(lines.strength) // 2]
    above = ridges(e.vertices, e.faces, c, threshold=s)
    below = ridges(e.vertices, e.faces, c, threshold=np.nextafter(s, np.inf))
    assert above.n_segments == np.count_nonzero(lines.strength >= s)
    assert below.n_segments == np.count_nonzero(lines.strength > s)
    assert above.n_segments > below.n_segments


@pytest.mark.slow
def test_valleys_of_the_inside_out_ellipsoid_are_its_ridges(ell):
    e, c = ell
    inside_out = e.faces[:, ::-1]
    v = valleys(e.vertices, inside_out)
    r = ridges(e.vertices, e.faces, c)
    assert v.kind == "valley" and r.kind == "ridge"
    assert np.min(np.abs(midpoints(v)) / AXES, axis=1).max() < 1e-9
    # the same lines up to rounding ties at a few edges (near the umbilics)
    assert abs(v.n_segments - r.n_segments) <= 0.1 * r.n_segments
    assert valleys(e.vertices, e.faces, c).n_segments == 0  # a convex surface has no valleys


def half_turned_torus(n_major=120, n_minor=60, R=3.0, r=1.0):
    """The torus generator's grid with the tube angle turned by half a step: no vertex lies on
    the equators, which cross the middle of the edges (by symmetry, exactly at z = 0)."""
    t = torus(n_major, n_minor, R, r)
    phi, j = np.divmod(np.arange(t.n_vertices), n_minor)
    phi = 2 * np.pi * phi / n_major
    theta = 2 * np.pi * (j + 0.5) / n_minor
    rho = R + r * np.cos(theta)
    V = np.stack([rho * np.cos(phi), rho * np.sin(phi), r * np.sin(theta)], axis=1)
    return V, t.faces


@pytest.mark.parametrize(
    "n_major, n_minor", [(40, 20), pytest.param(120, 60, marks=pytest.mark.slow)]
)
def test_torus_crests_on_outer_and_inner_equators(n_major, n_minor):
    V, F = half_turned_torus(n_major, n_minor)
    c = meshcurv.compute_curvatures(V, F)
    outer = extremal_lines(V, F, c.mean, c.dir1, kind="max")
    inner = extremal_lines(V, F, c.mean, c.dir1, kind="min")
    for lines, rho in ((outer, 4.0), (inner, 2.0)):
        assert lines.n_segments >= n_major
        np.testing.assert_allclose(lines.points[:, 2], 0.0, atol=1e-9)
        # the points are on edges (chords), inside the tube and inside the circle
        chord = (1 - np.cos(np.pi / n_minor)) + rho * (1 - np.cos(np.pi / n_major))
        np.testing.assert_allclose(
            np.hypot(lines.points[:, 0], lines.points[:, 1]), rho, atol=chord
        )
        (loop,) = lines.polylines()  # one closed circle
        assert loop[0][0] == loop[0][-1] and len(loop[0]) == lines.n_segments + 1
        chains = [loop]
        total = sum(w for _, w in chains)  # integral of |H| along the whole circle
        h = (3.0 + 2.0 * (1 if rho > 3 else -1)) / (2 * (3.0 + (1 if rho > 3 else -1)))
        assert total == pytest.approx(2 * np.pi * rho * abs(h), rel=30 / n_minor**2)


def test_vertex_gradient_of_a_linear_function():
    s = icosphere(3)
    g = vertex_gradient(s.vertices, s.faces, s.vertices[:, 2])
    n = s.vertices
    exact = np.array([0.0, 0.0, 1.0]) - n[:, 2:3] * n
    assert np.abs(g - exact).max() < 0.02
    normals = meshcurv.vertex_normals(s.vertices, s.faces)
    assert np.abs(np.einsum("ij,ij->i", g, normals)).max() < 1e-12  # tangent


def test_write_vtp(tmp_path, ell):
    e, c = ell
    r = ridges(e.vertices, e.faces, c)
    out = write_vtp(tmp_path / "lines.vtp", r, r)
    root = ET.parse(out).getroot()
    piece = root.find("PolyData/Piece")
    assert int(piece.get("NumberOfLines")) == 2 * r.n_segments
    assert int(piece.get("NumberOfPoints")) == 2 * r.points.shape[0]
    arrays = {a.get("Name"): a.text.split() for a in piece.iter("DataArray") if a.get("Name")}
    assert len(arrays["strength"]) == 2 * r.n_segments
    np.testing.assert_array_equal(
        np.array(arrays["connectivity"], int)[: 2 * r.n_segments], r.segments.ravel()
    )
    vtk = pytest.importorskip("vtk")
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(str(out))
    reader.Update()
    assert reader.GetOutput().GetNumberOfLines() == 2 * r.n_segments
    with pytest.raises(ValueError, match=".vtp"):
        write_vtp(tmp_path / "lines.vtk", r)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lines.vtp"]


def test_draw_feature_lines_hides_the_back():
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    pts = np.array([[0, 0, 1.0], [1, 0, 1], [0, 0, -1], [1, 0, -1]])
    fl = FeatureLines(
        pts, np.array([[0, 1], [2, 3]]), np.ones(2), np.array([[0, 0, 1.0], [0, 0, -1]]), "ridge"
    )
    ax = Figure().add_subplot()
    coll = draw_feature_lines(ax, fl, [1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0])
    assert len(coll.get_segments()) == 1


def test_bad_arguments(ell):
    e, c = ell
    V, F = e.vertices, e.faces
    with pytest.raises(ValueError, match="values"):
        extremal_lines(V, F, c.k1[:-1], c.dir1)
    with pytest.raises(ValueError, match="directions"):
        extremal_lines(V, F, c.k1, c.dir1[:, :2])
    with pytest.raises(ValueError, match="kind"):
        extremal_lines(V, F, c.k1, c.dir1, kind="saddle")
    with pytest.raises(ValueError, match="threshold"):
        ridges(V, F, c, threshold=float("nan"))
    c0 = meshcurv.compute_curvatures(V, F, principal=False)
    with pytest.raises(ValueError, match="principal"):
        ridges(V, F, c0)


def test_a_face_crossed_three_times_joins_the_crossings_at_their_mean():
    from meshcurv.reference.meshes import regular_hexagon_fan

    V, F = regular_hexagon_fan()
    values = np.array([2.0, -0.9, 1.0, 0.5, -0.2, 1.1, -1.5])
    angles = np.array([1.5, 0.8, 0.5, 2.2, 2.7, 2.1, 1.2])  # a direction field with a turn
    directions = np.column_stack([np.cos(angles), np.sin(angles), np.zeros(7)])
    lines = extremal_lines(V, F, values, directions, kind="max", threshold=0.0)
    ends, count = np.unique(lines.segments, return_counts=True)
    (centre,) = ends[count == 3]
    at = (lines.segments == centre).any(axis=1)
    others = lines.segments[at][lines.segments[at] != centre]
    np.testing.assert_allclose(lines.points[centre], lines.points[others].mean(axis=0))
    assert (lines.normals[at] == lines.normals[at][0]).all()  # the three lie in one face


def test_vertex_gradient_skips_degenerate_faces_and_undefined_values():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [1, 2, 0], [5, 5, 5.0]])
    F = np.array([[0, 1, 2], [1, 3, 2], [1, 3, 4], [0, 0, 1]])  # (1, 3, 4): collinear; last: a
    x = V[:, 0].copy()  # repeated corner; vertex 5 isolated
    g = vertex_gradient(V, F, x)
    np.testing.assert_allclose(g[:4], np.tile([1.0, 0.0, 0.0], (4, 1)), atol=1e-12)
    assert np.isnan(g[4]).all() and np.isnan(g[5]).all()  # only zero-area faces, no faces
    x[3] = np.nan
    g = vertex_gradient(V, F, x)  # face (1, 3, 2) has an undefined corner: left out
    np.testing.assert_allclose(g[[0, 1, 2]], np.tile([1.0, 0.0, 0.0], (3, 1)), atol=1e-12)
    assert np.isnan(g[3]).all()
    with pytest.raises(ValueError, match=r"values must have shape \(6,\); got \(5,\)"):
        vertex_gradient(V, F, x[:5])


def test_allowed_mask_shape_is_checked(ell):
    e, c = ell
    with pytest.raises(ValueError, match=r"allowed must have shape \(\d+,\); got \(3,\)"):
        extremal_lines(e.vertices, e.faces, c.k1, c.dir1, allowed=np.ones(3, bool))
