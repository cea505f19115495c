"""meshcurv.scale.chunked: chunk by chunk equals the whole-mesh call on every field and flag."""

from __future__ import annotations

import dataclasses
import functools
import inspect
import warnings

import numpy as np
import pytest
from messy_cases import split_vertex, t_junction_sliver

import meshcurv
import meshcurv.scale.chunked as chunked
from meshcurv.mesh import flags as F_
from meshcurv.reference.meshes import height_field, icosphere, torus


def messy_mesh(seed: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Three components and every kind of defect, with vertices and faces in random order.

    A jittered torus with a zero-area sliver, a split vertex (zero-length edge), a duplicate
    face, a repeated-index face, a flipped face and a fin (an edge with three faces); an open
    jittered saddle (boundary); a small sphere wound inwards; one isolated vertex.
    """
    t = torus(n_major=20, n_minor=10, jitter=0.2, seed=1)
    V, F = t.vertices, t.faces.copy()
    V, F = t_junction_sliver(V, F, int(F[0, 0]), int(F[0, 1]))
    V, F = split_vertex(V, F, 55)
    F = np.vstack([F, F[5], [[F[6, 0], F[6, 0], F[6, 1]]]])
    F[10] = F[10, ::-1]
    fin = V.shape[0]
    V = np.vstack([V, V[F[20, 0]] + [0.0, 0.0, 0.3]])
    F = np.vstack([F, [[F[20, 0], F[20, 1], fin]]])
    h = height_field("saddle", n=12, jitter=0.2, seed=2)
    F = np.vstack([F, h.faces + V.shape[0]])
    V = np.vstack([V, h.vertices + [0.0, 0.0, 5.0]])
    s = icosphere(1, radius=0.5)
    F = np.vstack([F, s.faces[:, ::-1] + V.shape[0]])
    V = np.vstack([V, s.vertices + [6.0, 0.0, 0.0]])
    V = np.vstack([V, [[9.0, 9.0, 9.0]]])  # isolated
    rng = np.random.default_rng(seed)
    perm = rng.permutation(V.shape[0])  # index order unrelated to position
    rank = np.empty_like(perm)
    rank[perm] = np.arange(perm.size)
    return V[perm], rank[F][rng.permutation(F.shape[0])]


@pytest.fixture(scope="module")
def mesh():
    return messy_mesh()


def whole_and_chunked(V, F, n_chunks=5, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", meshcurv.MeshOrientationWarning)
        whole = meshcurv.compute_curvatures(V, F, **options)
        parts = chunked.compute_curvatures(V, F, n_chunks=n_chunks, **options)
    return whole, parts


def assert_same(whole, parts):
    """Every per-vertex field (derived ones included) bit for bit, scalars to 1e-12."""
    a, b = whole.as_dict(), parts.as_dict()
    assert list(a) == list(b)
    for name in a:
        assert a[name].dtype == b[name].dtype, name
        np.testing.assert_array_equal(b[name], a[name], err_msg=name)
    for f in dataclasses.fields(whole):
        x, y = getattr(whole, f.name), getattr(parts, f.name)
        if f.name in ("noise", "fit_radius"):  # chunks do not sense noise: the fixed fit
            assert np.isnan(y), f.name
            assert not whole.fit_radius > 0.0  # the whole mesh is clean: the same values
            continue
        if isinstance(x, np.ndarray) or x is None:
            assert (x is None) == (y is None), f.name
        else:
            assert y == pytest.approx(x, rel=1e-12, abs=0.0), f.name


def test_messy_mesh_has_every_defect(mesh):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", meshcurv.MeshOrientationWarning)
        c = meshcurv.compute_curvatures(*mesh)
    for bit in (
        F_.ISOLATED,
        F_.BOUNDARY,
        F_.NON_MANIFOLD,
        F_.DEGENERATE_FACE_NEARBY,
        F_.INCONSISTENT_ORIENTATION,
        F_.DUPLICATE_FACE,
        F_.ZERO_LENGTH_EDGE,
    ):
        assert np.any(c.flags & bit), F_.describe_flags(bit)
    assert meshcurv.inspect_mesh(*mesh).n_components == 3  # isolated vertex apart


def test_default_call_equals_whole_mesh(mesh):
    """No options at all: whatever the default estimator is, the halo must cover it."""
    assert_same(*whole_and_chunked(*mesh))


NEIGHBOURHOODS = [{}, {"rings": 2}, {"radius": "1.6 mean edges"}]


def _resolve(options, V, F):
    if options.get("radius") == "1.6 mean edges":
        mel = meshcurv.inspect_mesh(V, F).mean_edge_length
        return {**options, "radius": 1.6 * mel}
    return options


@pytest.mark.slow
@pytest.mark.parametrize("estimator", meshcurv.ESTIMATORS)
@pytest.mark.parametrize("neighbourhood", NEIGHBOURHOODS, ids=["default", "rings2", "radius"])
def test_every_estimator_and_neighbourhood(mesh, estimator, neighbourhood):
    options = _resolve({"estimator": estimator, **neighbourhood}, *mesh)
    assert_same(*whole_and_chunked(*mesh, **options))


@pytest.mark.slow
@pytest.mark.parametrize("estimator", ["normal_cycle", "normal_covariance"])
def test_default_neighbourhood_that_grows_with_the_mesh(estimator):
    # 7200 vertices: the normal cycle's default is a ball of 2.6 mean edges, the normal
    # covariance's of 2.3; a chunk (a submesh) must use the whole mesh's, not its own
    t = torus(120, 60, jitter=0.3, seed=3)
    scale = meshcurv.estimators.RADIUS_SCALES[estimator]
    assert meshcurv.estimators.default_neighbourhood(estimator, t.n_vertices, 1.0) == (
        None,
        scale * t.n_vertices**0.25,
    )
    whole, parts = whole_and_chunked(t.vertices, t.faces, n_chunks=3, estimator=estimator)
    if estimator == "normal_covariance":  # faces in or out of the ball: the same faces
        assert_same(whole, parts)
        return
    # the chunks' mean edge length, and so the radius, agrees to rounding; the normal cycle
    # clips every edge at the ball, so its tensors follow the radius to rounding too
    assert parts.mean_edge_length == pytest.approx(whole.mean_edge_length, rel=1e-13)
    a, b = whole.as_dict(), parts.as_dict()
    assert list(a) == list(b)
    for name in a:
        np.testing.assert_allclose(b[name], a[name], rtol=1e-11, atol=1e-12, err_msg=name)
    np.testing.assert_array_equal(parts.flags, whole.flags)


@pytest.mark.slow
@pytest.mark.parametrize(
    "options",
    [
        {"smooth_iterations": 2},
        {"estimator": "quadric", "rings": 3, "smooth_iterations": 1},
        {"radius": "1.6 mean edges", "smooth_iterations": 1},
        {"principal": False},
        {"normal_weighting": "area", "fit_normal_weighting": "angle", "flat_tolerance": 0.1},
    ],
    ids=["smooth2", "quadric3-smooth1", "radius-smooth1", "no-principal", "weightings"],
)
def test_other_options(mesh, options):
    assert_same(*whole_and_chunked(*mesh, **_resolve(options, *mesh)))


def test_small_mesh_many_chunks():
    """More chunks than is sensible (a few vertices each), on a mesh with a boundary."""
    h = height_field("saddle", n=7, jitter=0.3, seed=5)
    assert_same(*whole_and_chunked(h.vertices, h.faces, n_chunks=12))
    assert_same(*whole_and_chunked(h.vertices, h.faces, n_chunks=100))  # more than vertices


def test_one_chunk_is_the_whole_mesh(mesh):
    assert_same(*whole_and_chunked(*mesh, n_chunks=1))


# --- the halo ---------------------------------------------------------------------------------


def test_halo_support_of_options():
    defaults = inspect.signature(meshcurv.compute_curvatures).parameters
    default_estimator = defaults["estimator"].default
    default_rings = meshcurv.estimators.DEFAULT_RINGS[default_estimator]
    assert chunked.halo_support({}) == chunked.Support(rings=default_rings)
    assert chunked.halo_support({"estimator": default_estimator}) == chunked.halo_support({})
    for name in meshcurv.ESTIMATORS:
        assert chunked.halo_support({"estimator": name, "rings": 3}) == chunked.Support(rings=3)
        if name in meshcurv.estimators.DEFAULT_RINGS:
            rings = meshcurv.estimators.DEFAULT_RINGS[name]
            assert chunked.halo_support({"estimator": name}) == chunked.Support(rings=rings)
            continue
        # a default that grows with the mesh is written out on the whole mesh first
        with pytest.raises(ValueError, match="pin_default_neighbourhood"):
            chunked.halo_support({"estimator": name})
        pinned = chunked.pin_default_neighbourhood({"estimator": name}, 100_000, 0.01)
        rings, radius = meshcurv.estimators.default_neighbourhood(name, 100_000, 0.01)
        if radius is None:
            assert pinned == {"estimator": name, "rings": rings}
            assert chunked.halo_support(pinned) == chunked.Support(rings=rings)
        else:
            assert pinned == {"estimator": name, "radius": radius}
            assert chunked.halo_support(pinned) == chunked.Support(rings=0, radius=radius)
    assert chunked.halo_support({"rings": 2, "smooth_iterations": 2}).rings == 4
    # the jet's fallback reads the 2-ring: a jet's halo has 2 rings at least
    assert chunked.halo_support({"radius": 0.25}) == chunked.Support(rings=2, radius=0.25)
    assert chunked.halo_support({"rings": 1}) == chunked.Support(rings=2)
    assert chunked.halo_support({"rings": 1, "smooth_iterations": 1}) == chunked.Support(rings=3)
    assert chunked.halo_support({"estimator": "lsq", "radius": 0.25}) == chunked.Support(
        rings=0, radius=0.25
    )
    assert chunked.halo_support({"principal": False}) == chunked.Support(rings=0)


def test_halo_support_refuses_unknown_options():
    with pytest.raises(ValueError, match="does not know how far option"):
        chunked.halo_support({"neighbourhood_scale": 2.0})


@pytest.mark.slow
def test_halo_one_ring_short_would_be_wrong(mesh, monkeypatch):
    """The halo is needed: one ring less than the support changes some values."""
    V, F = mesh
    whole, _ = whole_and_chunked(V, F, estimator="lsq", rings=2)
    monkeypatch.setattr(chunked, "halo_support", lambda options: chunked.Support(rings=1))
    _, short = whole_and_chunked(V, F, estimator="lsq", rings=2)
    assert not np.array_equal(short.k1, whole.k1, equal_nan=True)


def test_partition_is_spatially_compact():
    t = torus(n_major=60, n_minor=30)
    parts = chunked.partition_vertices(t.vertices, 8)
    assert len(parts) == 8
    every = np.concatenate(parts)
    assert np.array_equal(np.sort(every), np.arange(t.vertices.shape[0]))
    assert max(p.size for p in parts) - min(p.size for p in parts) <= 1
    label = np.empty(t.vertices.shape[0], int)
    for c, p in enumerate(parts):
        assert np.all(np.diff(p) > 0)
        label[p] = c
    edges = np.concatenate([t.faces[:, [0, 1]], t.faces[:, [1, 2]], t.faces[:, [2, 0]]])
    cut = np.mean(label[edges[:, 0]] != label[edges[:, 1]])
    shuffled = np.random.default_rng(0).permutation(label)
    cut_random = np.mean(shuffled[edges[:, 0]] != shuffled[edges[:, 1]])
    assert cut < 0.25 * cut_random  # compact pieces: few edges between chunks


# --- inputs and outputs -----------------------------------------------------------------------


@pytest.mark.slow
def test_inputs_as_npy_memmap_and_sliceable_arrays(tmp_path, mesh):
    V, F = mesh
    whole, _ = whole_and_chunked(V, F)
    np.save(tmp_path / "V.npy", V.astype(np.float32))
    np.save(tmp_path / "F.npy", F.astype(np.int32))
    whole32, _ = whole_and_chunked(V.astype(np.float32), F.astype(np.int32))
    warnings.simplefilter("ignore", meshcurv.MeshOrientationWarning)
    by_path = chunked.compute_curvatures(
        str(tmp_path / "V.npy"), tmp_path / "F.npy", n_chunks=3, principal=False
    )
    maps = chunked.compute_curvatures(
        np.load(tmp_path / "V.npy", mmap_mode="r"),
        np.load(tmp_path / "F.npy", mmap_mode="r"),
        n_chunks=3,
        principal=False,
    )
    plain = meshcurv.compute_curvatures(V.astype(np.float32), F, principal=False)
    assert_same(plain, by_path)
    assert_same(plain, maps)

    class Sliceable:  # the protocol zarr, dask and h5py arrays share
        def __init__(self, a):
            self.a, self.shape, self.dtype = a, a.shape, a.dtype

        def __getitem__(self, key):
            return self.a[key]

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", meshcurv.MeshOrientationWarning)
        sliced = chunked.compute_curvatures(Sliceable(V), Sliceable(F), n_chunks=4)
    assert_same(whole, sliced)
    assert whole32.k1.dtype == np.float64


@pytest.mark.slow
@pytest.mark.parametrize("suffix", [".zarr", "_npy"])
def test_store_holds_every_field(tmp_path, mesh, suffix):
    if suffix == ".zarr":
        pytest.importorskip("zarr")
    V, F = mesh
    whole, _ = whole_and_chunked(V, F)
    out = tmp_path / f"result{suffix}"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", meshcurv.MeshOrientationWarning)
        store = chunked.compute_curvatures(V, F, n_chunks=4, out=out)
    assert isinstance(store, chunked.CurvatureStore)
    assert store.format == ("zarr" if suffix == ".zarr" else "npy")
    expected = meshcurv.io.curvature_fields(whole)
    assert set(store.fields) == set(expected)
    for name, value in expected.items():
        np.testing.assert_array_equal(np.asarray(store[name][:]), value, err_msg=name)
    assert_same(whole, store.load())
    assert_same(whole, chunked.open_store(out).load())
    assert not [p for p in tmp_path.iterdir() if p.name != out.name]  # no scratch left
    with pytest.raises(ValueError, match="exists"):
        chunked.compute_curvatures(V, F, out=out)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", meshcurv.MeshOrientationWarning)
        again = chunked.compute_curvatures(V, F, n_chunks=2, out=out, overwrite=True)
    assert_same(whole, again.load())


def test_bad_inputs_are_reported():
    V, F = torus(n_major=8, n_minor=6).vertices, torus(n_major=8, n_minor=6).faces
    bad = V.copy()
    bad[7, 1] = np.nan
    with pytest.raises(ValueError, match="NaN or infinite.*index 7"):
        chunked.compute_curvatures(bad, F)
    with pytest.raises(ValueError, match="index 48 .*only 48 vertices"):
        chunked.compute_curvatures(V, np.where(F == 3, 48, F))
    with pytest.raises(ValueError, match="shape"):
        chunked.compute_curvatures(V[:, :2], F)
    with pytest.raises(ValueError, match="estimator"):
        chunked.compute_curvatures(V, F, estimator="nope")
    with pytest.raises(ValueError, match="n_chunks"):
        chunked.compute_curvatures(V, F, n_chunks=0)
    with pytest.raises(TypeError, match="adjacency"):
        chunked.compute_curvatures(V, F, adjacency=meshcurv.build_adjacency(F, 48))


def test_orientation_warning_once(mesh):
    with pytest.warns(meshcurv.MeshOrientationWarning) as record:
        chunked.compute_curvatures(*mesh, n_chunks=4, principal=False)
    assert len([w for w in record if w.category is meshcurv.MeshOrientationWarning]) == 1
    t = torus(n_major=12, n_minor=8)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        chunked.compute_curvatures(t.vertices, t.faces, n_chunks=3)


def test_stats_report_the_chunks(mesh):
    stats = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", meshcurv.MeshOrientationWarning)
        chunked.compute_curvatures(*mesh, n_chunks=4, stats=stats)
    assert stats["n_chunks"] == 4
    assert stats["halo_vertices"] > 0
    assert stats["max_submesh_vertices"] < mesh[0].shape[0]
    assert len(stats["chunk_seconds"]) == 4


# --- small meshes through every input kind, store and option (fast in plain Python) ---------


@pytest.fixture(scope="module")
def small():
    """An open jittered saddle: boundary vertices, 49 vertices, some chunks far from others."""
    h = height_field("saddle", n=7, jitter=0.3, seed=5)
    return h.vertices, h.faces


def test_default_number_of_chunks_is_one_for_a_small_mesh(small):
    stats = {}
    c = chunked.compute_curvatures(*small, stats=stats)
    assert stats["n_chunks"] == 1 and stats["halo_vertices"] == 0
    assert_same(meshcurv.compute_curvatures(*small), c)


def test_npy_paths_fortran_files_version_2_headers_and_lists(tmp_path, small):
    V, F = small
    whole = meshcurv.compute_curvatures(V, F, principal=False)
    np.save(tmp_path / "V.npy", V)
    np.save(tmp_path / "F.npy", F)
    by_path = chunked.compute_curvatures(
        str(tmp_path / "V.npy"), tmp_path / "F.npy", n_chunks=3, principal=False
    )
    assert_same(whole, by_path)
    # a Fortran-ordered file (memory-mapped, not read at an offset) and a version 2.0 header
    np.save(tmp_path / "VF.npy", np.asfortranarray(V))
    with open(tmp_path / "F2.npy", "wb") as fh:
        np.lib.format.write_array(fh, F, version=(2, 0))
    assert np.lib.format.read_magic(open(tmp_path / "F2.npy", "rb")) == (2, 0)
    other = chunked.compute_curvatures(
        tmp_path / "VF.npy", tmp_path / "F2.npy", n_chunks=2, principal=False
    )
    assert_same(whole, other)
    # nested lists (no .shape): converted once
    listed = chunked.compute_curvatures(V.tolist(), F.tolist(), n_chunks=2, principal=False)
    assert_same(whole, listed)


def test_memory_maps_of_whole_npy_files_are_read_from_the_file(tmp_path, small):
    """No copy for the workers, no memory map in them: the file itself is read block by block."""
    V, F = small
    np.save(tmp_path / "V.npy", V)
    mm = np.load(tmp_path / "V.npy", mmap_mode="r")
    assert chunked._Rows(mm, "vertices").path == str(tmp_path / "V.npy")
    assert chunked._Rows(np.load(tmp_path / "V.npy", mmap_mode="r+"), "v").path is not None
    for view in (mm[1:], mm[::-1]):  # part of the file, or not in its order: the view itself
        assert chunked._Rows(view, "vertices").path is None
    raw = np.memmap(tmp_path / "V.bin", dtype=V.dtype, mode="w+", shape=V.shape)
    raw[:] = V  # a memory map of a raw file (no .npy header): read through the map
    assert chunked._Rows(raw, "vertices").path is None
    assert_same(
        meshcurv.compute_curvatures(V, F, principal=False),
        chunked.compute_curvatures(raw, F, n_chunks=2, principal=False),
    )
    private = np.load(tmp_path / "V.npy", mmap_mode="c")
    private[0] += 1.0  # copy-on-write: the change is not in the file
    assert chunked._Rows(private, "vertices").path is None
    moved = chunked.compute_curvatures(private, F, n_chunks=2, principal=False)
    expected = meshcurv.compute_curvatures(np.asarray(private), F, principal=False)
    assert_same(expected, moved)
    assert_same(
        meshcurv.compute_curvatures(V, F, principal=False),
        chunked.compute_curvatures(mm, F, n_chunks=2, principal=False),
    )


def test_sliceable_inputs_are_only_sliced(small):
    """A zarr/dask/h5py-like array is read by row slices only (no fancy indexing)."""
    V, F = small

    class Sliceable:
        def __init__(self, a):
            self.a, self.shape, self.dtype = a, a.shape, a.dtype
            self.reads = []

        def __getitem__(self, key):
            self.reads.append(key)
            return self.a[key]

    sv, sf = Sliceable(V), Sliceable(F)
    c = chunked.compute_curvatures(sv, sf, n_chunks=3)
    assert_same(meshcurv.compute_curvatures(V, F), c)
    assert sv.reads and all(isinstance(k, slice) for k in sv.reads)
    assert sf.reads and all(isinstance(k, slice) for k in sf.reads)


def test_input_dtypes_and_values_are_checked_like_the_whole_mesh_call(small):
    V, F = small
    with pytest.raises(TypeError, match="vertices must hold real numbers; got dtype <U"):
        chunked.compute_curvatures(V.astype(str), F)
    with pytest.raises(TypeError, match="faces must hold integer vertex indices; got dtype <U"):
        chunked.compute_curvatures(V, F.astype(str))
    with pytest.raises(ValueError, match="vertices is empty"):
        chunked.compute_curvatures(np.zeros((0, 3)), np.zeros((0, 3), int))
    with pytest.raises(TypeError, match="non-integral values"):
        chunked.compute_curvatures(V, F + 0.5)
    # integral floats are indices, as in the whole-mesh call
    c = chunked.compute_curvatures(V, F.astype(np.float64), n_chunks=2, principal=False)
    assert_same(meshcurv.compute_curvatures(V, F, principal=False), c)
    with pytest.raises(ValueError, match="n_chunks must be a positive integer; got True"):
        chunked.compute_curvatures(V, F, n_chunks=True)


def test_radius_neighbourhood_grows_the_halo_through_the_ball(small):
    V, F = small
    mel = meshcurv.inspect_mesh(V, F).mean_edge_length
    options = {"estimator": "lsq", "radius": 1.7 * mel}
    assert chunked.halo_support(options) == chunked.Support(rings=0, radius=1.7 * mel)
    stats = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", meshcurv.MeshOrientationWarning)
        parts = chunked.compute_curvatures(V, F, n_chunks=4, stats=stats, **options)
    assert_same(meshcurv.compute_curvatures(V, F, **options), parts)
    assert stats["halo_vertices"] > 0
    # a ball wider than the mesh: every chunk's core is the whole (connected) mesh
    wide = {"estimator": "lsq", "radius": 100.0}
    parts = chunked.compute_curvatures(V, F, n_chunks=2, stats=stats, **wide)
    assert_same(meshcurv.compute_curvatures(V, F, **wide), parts)
    assert stats["halo_vertices"] == V.shape[0]  # each of the 2 chunks sees the other's vertices


def test_jet_over_a_radius_takes_its_degree_from_the_whole_mesh(small):
    """The jet's degree for a radius follows the global mean edge length (a first pass)."""
    V, F = small
    mel = meshcurv.inspect_mesh(V, F).mean_edge_length
    assert chunked._jet_degree_needs_the_whole_mesh({"estimator": "jet", "radius": 2.5 * mel})
    assert not chunked._jet_degree_needs_the_whole_mesh(
        {"estimator": "jet", "radius": 2.5 * mel, "jet_degree": 2}
    )
    whole, parts = whole_and_chunked(V, F, n_chunks=4, estimator="jet", radius=2.5 * mel)
    assert_same(whole, parts)


@pytest.mark.parametrize("suffix", ["_npy", ".zarr"])
def test_store_of_a_small_mesh(tmp_path, small, suffix):
    if suffix == ".zarr":
        pytest.importorskip("zarr")
    V, F = small
    whole = meshcurv.compute_curvatures(V, F, principal=False)
    out = tmp_path / "sub" / f"result{suffix}"  # the parent folder is created
    store = chunked.compute_curvatures(
        V, F, n_chunks=3, out=out, principal=False, flat_tolerance=np.float64(0.25)
    )
    assert store.format == ("zarr" if suffix == ".zarr" else "npy")
    assert store.n_vertices == V.shape[0]
    assert store.attrs["options"] == {"principal": False, "flat_tolerance": 0.25}
    assert "k1" in store.attrs["none_fields"]
    expected = meshcurv.compute_curvatures(V, F, principal=False, flat_tolerance=0.25)
    assert_same(expected, store.load())
    assert store.mean_edge_length == pytest.approx(whole.mean_edge_length, rel=1e-12)
    with pytest.raises(KeyError, match="no field 'k1' in .*stored: "):
        store["k1"]
    assert sorted(p.name for p in out.parent.iterdir()) == [out.name]  # no scratch, no .part
    with pytest.raises(ValueError, match=r"out=.*result.* exists; pass overwrite=True"):
        chunked.compute_curvatures(V, F, out=out)
    again = chunked.compute_curvatures(V, F, n_chunks=2, out=out, overwrite=True)
    assert_same(meshcurv.compute_curvatures(V, F), chunked.open_store(out).load())
    assert again.fields == chunked.open_store(out).fields
    assert sorted(p.name for p in out.parent.iterdir()) == [out.name]


def test_store_refuses_to_overwrite_its_inputs_and_unknown_folders(tmp_path, small):
    V, F = small
    folder = tmp_path / "data"
    folder.mkdir()
    np.save(folder / "V.npy", V)
    with pytest.raises(ValueError, match=r"out=.*data would overwrite the input .*V\.npy"):
        chunked.compute_curvatures(folder / "V.npy", F, out=folder, overwrite=True)
    assert np.array_equal(np.load(folder / "V.npy"), V)
    with pytest.raises(ValueError, match="is not a meshcurv result store"):
        chunked.open_store(folder)


def test_store_that_appears_while_computing_is_kept(tmp_path, small, monkeypatch):
    """Another process creates ``out`` during the run: it is not replaced, nothing is left."""
    V, F = small
    out = tmp_path / "result"
    original = chunked._create_store

    def create_and_race(path, *args):
        original(path, *args)
        out.mkdir()
        (out / "theirs.txt").write_text("keep")

    monkeypatch.setattr(chunked, "_create_store", create_and_race)
    with pytest.raises(ValueError, match="appeared while computing; not replacing it"):
        chunked.compute_curvatures(V, F, n_chunks=2, out=out, principal=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result"]
    assert [p.name for p in out.iterdir()] == ["theirs.txt"]


def test_store_without_zarr_says_how_to_get_it(tmp_path, small, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_zarr(name, *args, **kwargs):
        if name == "zarr":
            raise ImportError("No module named 'zarr'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_zarr)
    with pytest.raises(meshcurv.io.MissingDependencyError, match=r"needs zarr: pip install"):
        chunked.compute_curvatures(*small, out=tmp_path / "r.zarr")
    assert not list(tmp_path.iterdir())


def test_warnings_of_the_chunks_reach_the_caller_once(small, monkeypatch):
    V, F = small
    original = meshcurv.compute_curvatures

    def noisy(*args, **kwargs):
        warnings.warn("a note from the estimator", RuntimeWarning, stacklevel=2)
        return original(*args, **kwargs)

    monkeypatch.setattr(meshcurv, "compute_curvatures", noisy)
    with pytest.warns(RuntimeWarning, match="a note from the estimator") as record:
        chunked.compute_curvatures(V, F, n_chunks=3, principal=False)
    assert len([w for w in record if w.category is RuntimeWarning]) == 1


def test_progress_bar_over_chunks(small, monkeypatch):
    tqdm = pytest.importorskip("tqdm")
    bars = []

    def bar(iterable, **kwargs):  # tqdm hides itself off a terminal: record what it was asked
        bars.append(kwargs)
        return iterable

    monkeypatch.setattr(tqdm, "tqdm", bar)
    c = chunked.compute_curvatures(*small, n_chunks=3, principal=False, progress=True)
    assert_same(meshcurv.compute_curvatures(*small, principal=False), c)
    assert bars == [{"total": 3, "desc": "chunks", "unit": "chunk", "disable": None}]


def test_progress_without_tqdm_is_no_bar(small, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_tqdm(name, *args, **kwargs):
        if name == "tqdm":
            raise ImportError("No module named 'tqdm'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_tqdm)
    c = chunked.compute_curvatures(*small, n_chunks=2, principal=False, progress=True)
    assert_same(meshcurv.compute_curvatures(*small, principal=False), c)


def test_chunks_on_a_client_read_copies_of_in_memory_inputs(tmp_path, small, inprocess_client):
    V, F = small
    scratch = tmp_path / "scratch"
    scratch.mkdir()
    store = chunked.compute_curvatures(
        V, F, n_chunks=3, client=inprocess_client, out=tmp_path / "r", scratch_dir=scratch
    )
    assert_same(meshcurv.compute_curvatures(V, F), store.load())
    assert not list(scratch.iterdir())  # the copies of V and F are removed with the scratch
    np.save(tmp_path / "V.npy", V)
    by_path = chunked.compute_curvatures(
        tmp_path / "V.npy", F, n_chunks=2, client=inprocess_client, principal=False
    )
    assert_same(meshcurv.compute_curvatures(V, F, principal=False), by_path)


def test_threads_per_chunk_give_the_same_values(monkeypatch):
    """``threads=1`` (the default on a client) is applied around each chunk's call."""
    import numba

    t = torus(24, 12, jitter=0.2, seed=3)
    seen = []
    real = meshcurv.compute_curvatures

    @functools.wraps(real)  # the chunks read the defaults from the signature
    def spy(*args, **kwargs):
        if "adjacency" in kwargs:  # a chunk's call (the option check calls it on a tetrahedron)
            seen.append(numba.get_num_threads())
        return real(*args, **kwargs)

    default = chunked.compute_curvatures(t.vertices, t.faces, n_chunks=3)
    monkeypatch.setattr(meshcurv, "compute_curvatures", spy)
    one = chunked.compute_curvatures(t.vertices, t.faces, n_chunks=3, threads=1)
    assert seen == [numba.get_num_threads() if numba.config.DISABLE_JIT else 1] * 3
    for f in dataclasses.fields(default):
        a, b = getattr(default, f.name), getattr(one, f.name)
        if isinstance(a, np.ndarray):
            np.testing.assert_array_equal(a, b, err_msg=f.name)


@pytest.mark.parametrize("bad", [0, -2, 2.0, False])
def test_threads_must_be_a_positive_integer(bad):
    t = torus(8, 6)
    with pytest.raises(ValueError, match=r"threads must be a positive integer.*got"):
        chunked.compute_curvatures(t.vertices, t.faces, n_chunks=2, threads=bad)
