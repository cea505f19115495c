"""Segmentation into connected regions of one shape class or curvature sign."""

import numpy as np
import pytest

import meshcurv
from meshcurv.applications.segment import (
    by_curvature_sign,
    by_shape_class,
    label_regions,
    segment_classes,
)
from meshcurv.reference.meshes import capsule, icosphere, torus
from meshcurv.stages import shape


@pytest.fixture(scope="module")
def torus_case():
    t = torus(60, 30)
    return t, meshcurv.compute_curvatures(t.vertices, t.faces)


def test_torus_one_elliptic_one_hyperbolic_band(torus_case):
    t, c = torus_case
    # the circles at +-84 degrees have |k2| = 0.034, below the flat tolerance 0.01 / h (h = 0.2):
    # parabolic rings of 60 vertices, merged into their neighbours by min_region
    s = by_shape_class(c, t.faces, min_region=61)
    assert s.n_regions == 2
    (e,) = s.regions_of("elliptic")
    (h,) = s.regions_of("hyperbolic")
    outer = (
        np.cos(np.arctan2(t.vertices[:, 2], np.hypot(t.vertices[:, 0], t.vertices[:, 1]) - 3.0)) > 0
    )
    np.testing.assert_array_equal(s.labels == e, outer)
    np.testing.assert_array_equal(s.labels == h, ~outer)
    assert s.region_area.sum() == pytest.approx(c.mixed_area.sum())
    assert s.region_mean_curvature[e] > s.region_mean_curvature[h] > 0


def test_torus_parabolic_circles_merged_by_min_region():
    t = torus(60, 40)  # theta = +-90 degrees sampled: two parabolic circles of 60 vertices
    c = meshcurv.compute_curvatures(t.vertices, t.faces)
    raw = by_shape_class(c, t.faces)
    assert len(raw.regions_of("parabolic")) >= 1
    s = by_shape_class(c, t.faces, min_region=61)  # one above the circles' size
    assert sorted(s.class_names[int(k)] for k in s.region_class) == ["elliptic", "hyperbolic"]
    kept = by_shape_class(c, t.faces, min_region=60)  # at the circles' size: they stay
    assert len(kept.regions_of("parabolic")) == len(raw.regions_of("parabolic"))


def test_capsule_two_caps_one_band():
    cp = capsule()
    c = meshcurv.compute_curvatures(cp.vertices, cp.faces)
    s = by_shape_class(c, cp.faces, min_region=20)
    caps = s.regions_of("elliptic")
    (band,) = s.regions_of("parabolic")
    assert len(caps) == 2 and s.n_regions == 3
    z = cp.vertices[:, 2]
    assert {np.sign(z[s.labels == r].mean()) for r in caps} == {-1.0, 1.0}
    np.testing.assert_allclose(s.region_area[band], 2 * np.pi * 2.0, rtol=0.1)  # 2 pi r L
    np.testing.assert_allclose(s.region_mean_curvature[band], 0.5, rtol=0.02)
    np.testing.assert_allclose(s.region_mean_curvature[caps], 1.0, rtol=0.05)


def test_capsule_generator_curvature():
    cp = capsule(n_around=32)
    assert cp.euler_characteristic() == 2
    p = cp.vertices[cp.faces]
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    volume = np.einsum("ij,ij->i", p[:, 0], normal).sum() / 6
    assert volume == pytest.approx(np.pi * 2.0 + 4 / 3 * np.pi, rel=0.03)  # outward winding
    np.testing.assert_allclose(np.linalg.norm(cp.dir1, axis=1), 1)
    with pytest.raises(ValueError, match="n_around"):
        capsule(n_around=2)


def test_sign_segmentation(torus_case):
    t, c = torus_case
    s = by_curvature_sign(c, t.faces)
    assert sorted(s.class_names[int(k)] for k in s.region_class) == ["negative", "positive"]
    m = by_curvature_sign(c, t.faces, quantity="mean")
    assert m.n_regions == 1 and m.class_names[int(m.region_class[0])] == "positive"
    sph = icosphere(2)
    cs = meshcurv.compute_curvatures(sph.vertices, sph.faces)
    assert by_curvature_sign(cs, sph.faces).n_regions == 1
    with pytest.raises(ValueError, match="quantity"):
        by_curvature_sign(c, t.faces, quantity="k1")


def test_label_regions_and_fields():
    F = np.array([[0, 1, 2], [1, 3, 2], [3, 4, 2]])
    s = segment_classes(F, [1, 1, 2, 1, 1])
    assert s.n_regions == 2
    np.testing.assert_array_equal(s.labels, [0, 0, 1, 0, 0])
    assert set(s.fields()) == {"region", "region_class"}
    assert "region" in s.table()
    adj = meshcurv.build_adjacency(F, 5)
    np.testing.assert_array_equal(
        label_regions(adj.vv_indptr, adj.vv_indices, np.zeros(5, np.int64)), 0
    )


def test_segmentation_written_as_vertex_field(tmp_path, torus_case):
    t, c = torus_case
    s = by_shape_class(c, t.faces)
    out = meshcurv.write_fields(tmp_path / "seg.npz", t.vertices, t.faces, s.fields())
    with np.load(out) as z:
        np.testing.assert_array_equal(z["region"], s.labels)


def test_default_pinned_and_bad_input(torus_case):
    t, c = torus_case
    a, b = by_shape_class(c, t.faces), by_shape_class(c, t.faces, min_region=0)
    np.testing.assert_array_equal(a.labels, b.labels)
    with pytest.raises(ValueError, match="min_region"):
        by_shape_class(c, t.faces, min_region=-1)
    with pytest.raises(TypeError, match="min_region"):
        by_shape_class(c, t.faces, min_region=2.5)
    with pytest.raises(ValueError, match="classes"):
        segment_classes(t.faces, np.zeros(t.n_vertices))
    with pytest.raises(ValueError, match="areas"):
        segment_classes(t.faces, np.zeros(t.n_vertices, int), areas=np.ones(3))
    assert shape.ELLIPTIC in a.region_class
