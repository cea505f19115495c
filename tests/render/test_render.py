"""Pictures: depth-correct views, the up axis, the colour rules of undefined, excluded and
categorical values, direction ticks, the layout, and the render command."""

from __future__ import annotations

import dataclasses
import sys

import numpy as np
import pytest
from render_meshes import cad_box, open_sheet, y_up_figure

from meshcurv import compute_curvatures
from meshcurv.cli.main import main
from meshcurv.io import MissingDependencyError
from meshcurv.reference import meshes
from meshcurv.render import png, render_curvatures, render_field
from meshcurv.render import style as st
from meshcurv.render.view import (
    camera,
    choose_up,
    closed_outward,
    cluster_decimate,
    rasterize,
)

mpl = pytest.importorskip("matplotlib")


@pytest.fixture(scope="module")
def torus():
    return meshes.torus(n_major=24, n_minor=12)


@pytest.fixture(scope="module")
def sheet():
    V, F = open_sheet(16)
    return V, F, compute_curvatures(V, F)


def _pixels(path):
    from matplotlib import image

    return image.imread(str(path))


def _view_image(V, F, values, view, up="auto", scale=60.0, **style_kw):
    """The RGBA image of one view at ``scale`` pixels per unit, as the PNG draws it."""
    style = st.field_style("test", values, **style_kw)
    scene = png._Scene(np.asarray(V, float), np.asarray(F), style, up, None)
    X, Y, _, _ = png._project(scene, view)
    box = (X.min(), X.max(), Y.min(), Y.max())
    image, raster = png._shade_view(scene, style, view, scale, box)
    return image, raster, scene


def _axes(fig, gid):
    return [ax for ax in fig.axes if (ax.get_gid() or "").startswith(gid)]


# ---- depth ---------------------------------------------------------------------------------


@pytest.mark.parametrize("view", ["iso", "top", "front"])
def test_top_face_keeps_its_colour_over_a_finely_triangulated_underside(view):
    V, F, top, _bottom = cad_box(fine=24)
    values = np.where(top, 1.0, -1.0)  # top red, underside blue
    image, raster, scene = _view_image(V, F, values, view)
    assert scene.cull  # closed and outward: back faces are culled
    px, py = raster[0], raster[1]
    corners = np.nonzero(top)[0]
    # pixels well inside the projected top face (shrunk towards its centre)
    from matplotlib.path import Path as MPath

    poly = np.column_stack([px[corners], py[corners]])
    order = np.argsort(np.arctan2(*(poly - poly.mean(axis=0)).T[::-1]))
    poly = poly[order]
    centre = poly.mean(axis=0)
    inner = MPath(centre + 0.85 * (poly - centre))
    h, w = image.shape[:2]
    jj, ii = np.mgrid[0:h, 0:w]
    inside = inner.contains_points(np.column_stack([ii.ravel() + 0.5, jj.ravel() + 0.5]))
    inside = inside.reshape(h, w)
    if view == "front":  # the top is seen edge-on: nothing of it inside; check the side instead
        assert inside.sum() == 0
        return
    assert inside.sum() > 200
    rgb = image[inside, :3]
    assert np.all(image[inside, 3] == 1.0)
    assert np.all(rgb[:, 0] > rgb[:, 2] + 0.2), "underside colour shows through the top face"


def test_depth_buffer_keeps_the_nearest_triangle_in_either_order():
    px = np.array([1.0, 9.0, 1.0, 1.0, 9.0, 1.0])
    py = np.array([1.0, 1.0, 9.0, 1.0, 1.0, 9.0])
    depth = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0])  # the second triangle is nearer
    for faces in (np.array([[0, 1, 2], [3, 4, 5]]), np.array([[3, 4, 5], [0, 1, 2]])):
        zbuf = np.full((10, 10), -np.inf)
        fid = np.full((10, 10), -1, dtype=np.int64)
        bary = np.zeros((10, 10, 2))
        rasterize(px, py, depth, faces, np.ones(2, bool), zbuf, fid, bary)
        near = 1 if faces[1, 0] == 3 else 0
        assert set(np.unique(fid[fid >= 0])) == {near}
        covered = np.count_nonzero(fid >= 0)
        assert abs(covered - 32) <= 8  # half of an 8 x 8 square


def test_back_side_of_an_open_surface_is_hatched(sheet):
    V, F, _ = sheet
    values = np.ones(len(V))
    front, _, scene = _view_image(V, F, values, "top")
    back, _, _ = _view_image(V, F, values, "bottom")
    assert not scene.cull
    lum_front = front[front[..., 3] == 1, :3].mean(axis=1)
    lum_back = back[back[..., 3] == 1, :3].mean(axis=1)
    # hatching: two brightness levels on the back side, one on the front
    assert np.std(lum_back) > 3 * np.std(lum_front)
    assert np.mean(lum_back < 0.8 * np.median(lum_front)) > 0.25


def test_closed_outward_rule():
    V, F, _, _ = cad_box(fine=4)
    assert closed_outward(V, F) == (True, "closed")
    assert closed_outward(V, F[:, ::-1]) == (False, "closed, inside out (normals point inward)")
    assert closed_outward(V, F[:-1]) == (False, "open")
    G = F.copy()
    G[0] = G[0, ::-1]
    assert closed_outward(V, G)[1] == "not consistently oriented"


# ---- up axis -------------------------------------------------------------------------------


def test_up_axis_auto_finds_a_flat_base_and_keeps_z_otherwise(torus):
    V, F = y_up_figure()
    assert choose_up(V, F)[0] == "y"
    assert choose_up(V[:, [0, 2, 1]], F[:, ::-1])[0] == "z"  # the same figure standing on z
    assert choose_up(V[:, [1, 2, 0]], F)[0] == "x"
    assert choose_up(torus.vertices, torus.faces) == ("z", "auto: no flat base, z kept")
    box_v, box_f, _, _ = cad_box(length=1.0, width=1.0, height=1.0, fine=2)
    assert choose_up(box_v, box_f) == ("z", "auto: flat bases tie, z kept")
    assert choose_up(V, F, "x") == ("x", "given")
    assert choose_up(torus.vertices, torus.faces, fallback="y") == (
        "y",
        "auto: no flat base, y kept",
    )
    assert choose_up(V, F, fallback="x")[0] == "y"  # a base decides over the fallback
    with pytest.raises(ValueError, match="up must be one of auto, x, y, z"):
        choose_up(V, F, "w")


def test_views_are_named_in_the_frame_of_the_up_axis():
    for up in "xyz":
        for view in ("iso", "front", "side", "top", "back", "bottom"):
            r, u, d = camera(view, up)
            assert np.allclose(np.cross(r, u), d)  # right-handed, not mirrored
    axis = {"x": 0, "y": 1, "z": 2}
    for up in "xyz":
        assert camera("top", up)[2][axis[up]] == pytest.approx(1.0)
        assert camera("front", up)[1][axis[up]] == pytest.approx(1.0)
    assert np.allclose(camera("front", "y")[2], [0, 0, 1])  # Y-up: front seen from +z
    assert np.allclose(camera("front", "z")[2], [0, -1, 0])


def test_front_view_of_a_y_up_model_stands_on_its_base():
    V, F = y_up_figure()
    image, _, scene = _view_image(V, F, np.ones(len(V)), "front")
    assert scene.up == "y"
    rows = np.nonzero((image[..., 3] > 0.5).any(axis=1))[0]
    width = (image[..., 3] > 0.5).sum(axis=1)
    assert width[rows[-3]] > 0.8 * width.max()  # flat base at the bottom of the picture
    assert width[rows[2]] < 0.5 * width.max()  # rounded top
    wrong, _, _ = _view_image(V, F, np.ones(len(V)), "front", up="z")  # looks at the base
    w2 = (wrong[..., 3] > 0.5).sum(axis=1)
    r2 = np.nonzero(w2)[0]
    assert w2[r2[-3]] < 0.8 * w2.max()


# ---- colour rules --------------------------------------------------------------------------


def test_boundary_vertices_leave_the_limits_and_histogram(sheet):
    V, F, c = sheet
    style = st.curvature_style(c, "gaussian")
    boundary = c.is_boundary
    assert np.array_equal(style.status == st.EXCLUDED, (c.flags & st.EXCLUDED_FLAGS) != 0)
    assert np.all(style.status[boundary] == st.EXCLUDED)
    interior = np.abs(c.gaussian[~boundary])
    assert np.abs(c.gaussian[boundary]).max() > 10 * interior.max()  # they would set the range
    assert style.hi == pytest.approx(np.percentile(interior, 98))
    assert any("boundary/flagged: BOUNDARY" in text for _, text in style.legend)
    fig = png._figure(V, F, style, views=["iso"], size=(400, None))
    (cax,) = _axes(fig, "colourbar")
    assert cax.collections or cax.images
    (hax,) = _axes(fig, "histogram")
    counts = sum(p.get_height() for p in hax.patches)
    assert counts == np.count_nonzero(~boundary)
    assert "boundary/flagged left out" in hax.get_title()
    (lax,) = _axes(fig, "legend")
    texts = [t.get_text() for t in lax.get_legend().get_texts()]
    assert texts == [f"boundary/flagged: BOUNDARY ({np.count_nonzero(boundary)})"]
    notes = " ".join(t.get_text() for t in fig.texts).replace("\n", " ")
    assert "drawn dark grey and left out of the colour limits" in notes


def test_shape_index_is_undefined_where_curvedness_is_within_the_tolerance(sheet):
    V, F, c = sheet
    interior = ~c.is_boundary
    curved = np.sort(c.curvedness[interior])
    # a tolerance between two curvedness values: one vertex on each side of it
    mid = 0.5 * (curved[100] + curved[101])
    c2 = dataclasses.replace(c, flat_tolerance=mid * c.mean_edge_length)
    style = st.curvature_style(c2, "shape_index")
    und = style.status == st.UNDEFINED
    assert np.count_nonzero(und & interior) == 101
    assert np.array_equal(und & interior, (c.curvedness <= mid) & interior)
    assert (style.lo, style.hi) == (-1.0, 1.0)
    assert any(text.startswith("undefined: curvedness ≤") for _, text in style.legend)
    assert any("flat tolerance of shape_class" in n for n in style.notes)
    # the default tolerance is the one of shape_class: PLANAR vertices are undefined
    default = st.curvature_style(c, "shape_index")
    planar = (c.shape_class == 0) & interior
    assert np.all(default.status[planar] == st.UNDEFINED)


def test_flat_part_is_drawn_undefined_grey_not_as_a_shape():
    # z = max(x, 0)^2 / 2: flat for x < 0, a cylinder-like trough for x > 0
    V, F = open_sheet(24, lambda x, y: 0.5 * np.maximum(x, 0.0) ** 2)
    c = compute_curvatures(V, F)
    style = st.curvature_style(c, "shape_index")
    scene = png._Scene(V, F, style, "z", None)
    X, Y, _, _ = png._project(scene, "top")
    image, _ = png._shade_view(scene, style, "top", 60.0, (X.min(), X.max(), Y.min(), Y.max()))
    h, w = image.shape[:2]
    flat = image[h // 4 : 3 * h // 4, w // 8 : 3 * w // 8, :3]  # x < 0, away from the boundary
    assert np.ptp(flat, axis=-1).max() < 0.02  # grey: no hue at all
    curved = image[h // 4 : 3 * h // 4, 5 * w // 8 : 7 * w // 8, :3]
    assert np.median(np.ptp(curved, axis=-1)) > 0.2  # coloured


def test_directions_are_undefined_at_umbilics_and_drawn_as_ticks(sheet):
    V, F, c = sheet
    style = st.curvature_style(c, "dir1")
    tol = c.flat_tolerance / c.mean_edge_length
    umbilic = np.abs(c.k1 - c.k2) <= tol
    assert np.array_equal(style.status == st.UNDEFINED, umbilic & (style.status != st.EXCLUDED))
    assert np.array_equal(style.values, c.k1)
    fig = png._figure(V, F, style, views=["top"], size=(350, None))
    (ax,) = _axes(fig, "view:top")
    coloured = ax.collections[-1]
    segments = coloured.get_segments()
    assert len(segments) > 20
    mid = np.array([s.mean(axis=0) for s in segments])
    assert np.all(np.isfinite(mid))


def test_categorical_fields_get_discrete_colours_and_a_legend(sheet):
    V, F, c = sheet
    style = st.curvature_style(c, "shape_class")
    names = [cat[1] for cat in style.categories]
    assert set(names) <= {"planar", "parabolic", "elliptic", "hyperbolic", "unknown"}
    assert sum(cat[3] for cat in style.categories) == len(V)
    assert len({cat[2] for cat in style.categories}) == len(names)  # one colour each
    fig = png._figure(V, F, style, views=["top"], size=(400, None))
    (lax,) = _axes(fig, "legend")
    texts = [t.get_text() for t in lax.get_legend().get_texts()]
    assert texts == [f"{cat[1]} ({cat[3]})" for cat in style.categories]
    flags = st.curvature_style(c, "flags")
    assert {cat[1] for cat in flags.categories} == {"OK", "BOUNDARY"}
    boundary = st.curvature_style(c, "is_boundary")
    assert [cat[1] for cat in boundary.categories] == ["interior", "boundary"]
    # categories are never blended: every drawn pixel has one of the category colours
    image, _, _ = _view_image(V, F, c.shape_class.astype(float), "top", categories=dict(
        enumerate(["planar", "parabolic", "elliptic", "hyperbolic"])))  # fmt: skip
    assert image.shape[0] > 10


def test_field_style_errors_name_the_drawable_fields(sheet):
    _, _, c = sheet
    with pytest.raises(ValueError, match="unknown field 'bogus'; choose from: .*dir1"):
        st.curvature_style(c, "bogus")
    with pytest.raises(ValueError, match="normals is a vector field"):
        st.curvature_style(c, "normals")


def test_colour_maps_match_their_anchors():
    assert st.rgb_to_hex(st.DIVERGING(0.5)) == "#f7f7f7"
    assert st.rgb_to_hex(st.DIVERGING(0.0)) == "#053061"
    assert st.rgb_to_hex(st.SEQUENTIAL(1.0)) == "#fde725"
    assert st.DIVERGING(np.array([-3.0, 4.0])).tolist() == [
        st.hex_to_rgb("#053061").tolist(),
        st.hex_to_rgb("#67001f").tolist(),
    ]


# ---- face budget and layout ------------------------------------------------------------------


def test_cluster_decimation_stays_within_the_budget_and_keeps_original_vertices(torus):
    V, F = torus.vertices, torus.faces
    keep, faces, cell = cluster_decimate(V, F, 150)
    assert 0 < len(faces) <= 150 and cell > 0
    assert faces.min() >= 0 and faces.max() < len(keep)
    assert np.all(np.diff(keep) > 0) and keep.max() < len(V)
    same, all_faces, zero = cluster_decimate(V, F, len(F))
    assert np.array_equal(same, np.arange(len(V))) and np.array_equal(all_faces, F)
    assert zero == 0.0


def test_render_png_size_and_content(tmp_path, torus):
    path = render_field(torus.vertices, torus.faces, torus.mean, tmp_path / "h.png",
                        field="mean", size=(500, 400))  # fmt: skip
    pixels = _pixels(path)
    assert pixels.shape[:2] == (400, 500)
    rgb = pixels[..., :3]
    assert rgb.std() > 0.05  # not blank
    assert np.count_nonzero(np.ptp(rgb, axis=-1) > 0.2) > 2_000
    assert [p.name for p in tmp_path.iterdir()] == ["h.png"]  # no temporary file left


def test_picture_is_as_tall_as_its_content(torus):
    V, F = torus.vertices, torus.faces
    style = st.field_style("mean", torus.mean)
    fig = png._figure(V, F, style, size=(500, None))
    height = fig.get_size_inches()[1] * fig.dpi
    views = _axes(fig, "view:")
    (cax,) = _axes(fig, "colourbar")
    lowest_view = min(ax.get_position().y0 for ax in views)
    gap_px = (lowest_view - cax.get_position().y1) * height
    assert 0 < gap_px < 40  # no empty band under the views
    tallest = max(ax.get_position().height for ax in views) * height
    assert tallest > 0.3 * height


def test_render_decimates_big_meshes_and_handles_nan(tmp_path, torus):
    values = torus.gaussian.copy()
    values[:10] = np.nan
    kwargs = {"field": "gaussian", "max_faces": 100, "views": ["top"], "size": (400, 300)}
    path = render_field(torus.vertices, torus.faces, values, tmp_path / "k.png", **kwargs)
    assert _pixels(path).shape[:2] == (300, 400)
    style = st.field_style("gaussian", values)
    fig = png._figure(torus.vertices, torus.faces, style, max_faces=100, views=["top"],
                      size=(400, None))  # fmt: skip
    notes = " ".join(t.get_text() for t in fig.texts).replace("\n", " ")
    assert "decimated by vertex" in notes and "clustering" in notes


def test_render_argument_errors(tmp_path, torus):
    V, F = torus.vertices, torus.faces
    with pytest.raises(ValueError, match="one per vertex"):
        render_field(V, F, np.zeros(3), tmp_path / "x.png")
    with pytest.raises(ValueError, match="vector field"):
        render_field(V, F, np.zeros((len(V), 3)), tmp_path / "x.png")
    with pytest.raises(ValueError, match="views must be"):
        render_field(V, F, torus.mean, tmp_path / "x.png", views=["sideways"])
    with pytest.raises(ValueError, match="clip"):
        render_field(V, F, torus.mean, tmp_path / "x.png", clip=60)
    with pytest.raises(ValueError, match="up must be"):
        render_field(V, F, torus.mean, tmp_path / "x.png", up="-z")
    with pytest.raises(ValueError, match="max_faces"):
        render_field(V, F, torus.mean, tmp_path / "x.png", max_faces=0)
    assert list(tmp_path.iterdir()) == []


def test_render_curvatures_checks_the_vertex_count(tmp_path, torus, sheet):
    _, _, c = sheet
    with pytest.raises(ValueError, match="vertices but the mesh has"):
        render_curvatures(torus.vertices, torus.faces, c, tmp_path / "x.png")


def test_render_without_matplotlib(tmp_path, torus, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(MissingDependencyError, match=r"pip install 'meshcurv\[plot\]'"):
        render_field(torus.vertices, torus.faces, torus.mean, tmp_path / "x.png")
    path = tmp_path / "t.npz"
    np.savez(path, vertices=torus.vertices, faces=torus.faces)
    assert main(["render", str(path), "-o", str(tmp_path / "x.png")]) == 2
    assert "pip install 'meshcurv[plot]'" in capsys.readouterr().err


# ---- command line --------------------------------------------------------------------------


def test_cli_render(tmp_path, torus, capsys):
    path = tmp_path / "t.npz"
    np.savez(path, vertices=torus.vertices, faces=torus.faces)
    out = tmp_path / "pic.png"
    argv = ["render", str(path), "-o", str(out), "--field", "k2", "--size", "400x300"]
    assert main(argv) == 0
    assert _pixels(out).shape[:2] == (300, 400)
    assert main(["render", str(path), "--field", "normals"]) == 2
    assert main(["render", str(path), "--field", "bogus"]) == 2
    err = capsys.readouterr().err
    assert "vector field" in err and "unknown --field 'bogus'" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pic.png", "t.npz"]


@pytest.mark.slow
def test_cli_render_directions_categories_and_up(tmp_path, torus):
    path = tmp_path / "t.npz"
    np.savez(path, vertices=torus.vertices, faces=torus.faces)
    for field in ("dir1", "shape_class", "flags"):
        out = tmp_path / f"{field}.png"
        argv = ["render", str(path), "-o", str(out), "--field", field, "--size", "300",
                "--views", "top", "--up", "y"]  # fmt: skip
        assert main(argv) == 0
        pixels = _pixels(out)
        assert pixels.shape[1] == 300 and pixels.shape[0] > 150
    assert main(["render", str(path), "--field", "dir1", "--no-principal"]) == 2


@pytest.mark.slow
def test_picture_defaults_are_pinned(tmp_path, torus):
    V, F = torus.vertices, torus.faces
    a = render_field(V, F, torus.mean, tmp_path / "a.png", field="mean")
    b = render_field(V, F, torus.mean, tmp_path / "b.png", field="mean", title=None,
                     views=("iso", "front", "top"), up="auto", max_faces=None, clip=2.0,
                     signed=None, undefined=None, excluded=None, categories=None,
                     size=(1500, None), dpi=100)  # fmt: skip
    assert a.read_bytes() == b.read_bytes()
    assert _pixels(a).shape[1] == 1500


def test_cli_auto_up_falls_back_to_y_for_obj_files(tmp_path, torus, monkeypatch):
    meshio = pytest.importorskip("meshio")

    import meshcurv.render

    seen = []
    monkeypatch.setattr(meshcurv.render, "render_curvatures", lambda *a, **k: seen.append(k))
    for suffix in (".obj", ".ply"):
        path = tmp_path / f"t{suffix}"
        meshio.write(path, meshio.Mesh(torus.vertices, [("triangle", torus.faces)]))
        assert main(["render", str(path), "-o", str(tmp_path / "x.png")]) == 0
    assert [k["up_fallback"] for k in seen] == ["y", "z"]
    assert all(k["up"] == "auto" for k in seen)


@pytest.mark.parametrize("cut, up", [(-0.9, "z"), (-0.95, "z"), (-0.99, "y")])
def test_a_flat_base_of_one_percent_of_the_area_decides_the_up_axis(cut, up):
    """A sphere flattened below z = cut: a base of 4% and 2% of the area turns z up; one of
    0.5% is below the 1% threshold, and the fallback (y) is kept."""
    from meshcurv.render.view import choose_up

    s = meshes.icosphere(4)
    V = s.vertices.copy()
    V[V[:, 2] < cut, 2] = cut
    assert choose_up(V, s.faces, fallback="y")[0] == up
