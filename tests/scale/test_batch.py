"""meshcurv.scale.batch and ``meshcurv compute --workers/--scheduler``: summary, resume, faults.

The cluster tests share one LocalCluster of two worker processes (module scope, no dashboard
port); they are skipped when dask.distributed is not installed.
"""

from __future__ import annotations

import os
import signal
import threading
import time
import warnings

import messy_cases as mc
import numpy as np
import pytest

import meshcurv
import meshcurv.scale.chunked as chunked
from meshcurv.cli.main import main
from meshcurv.reference.meshes import height_field, icosphere, torus
from meshcurv.scale import batch


def write_meshes(folder, count=3, n_major=24, n_minor=12):
    """``count`` jittered tori and one open saddle as .npz files; returns their paths."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for i in range(count):
        t = torus(n_major=n_major, n_minor=n_minor, jitter=0.2, seed=i)
        p = folder / f"torus{i}.npz"
        np.savez(p, vertices=t.vertices, faces=t.faces)
        paths.append(p)
    h = height_field("saddle", n=9)
    p = folder / "saddle.npz"
    np.savez(p, vertices=h.vertices, faces=h.faces)
    paths.append(p)
    return paths


def bad_file(folder):
    p = folder / "broken.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    return p


def by_path(rows):
    return {r["path"]: r for r in rows}


# --- in this process (no Dask needed) -------------------------------------------------------


def test_summary_rows_match_the_mesh(tmp_path):
    inputs = write_meshes(tmp_path / "in")
    bad = bad_file(tmp_path / "in")
    rows = batch.compute_files([*inputs, bad], tmp_path / "out", format="npz")
    assert [r["path"] for r in rows] == [str(p) for p in [*inputs, bad]]
    assert list(rows[0]) == list(batch.SUMMARY_COLUMNS)
    saddle = by_path(rows)[str(inputs[-1])]
    V, F = meshcurv.read_mesh(inputs[-1])
    c = meshcurv.compute_curvatures(V, F)
    report = meshcurv.inspect_mesh(V, F)
    assert saddle["status"] == "ok"
    assert (saddle["vertices"], saddle["faces"]) == (V.shape[0], F.shape[0])
    assert (saddle["components"], saddle["genus"], saddle["boundary_loops"]) == (1, 0, 1)
    assert saddle["n_boundary"] == int(np.count_nonzero(c.is_boundary))
    assert saddle["flagged_vertices"] == int(np.count_nonzero(c.flags))
    interior = ~c.is_boundary
    assert saddle["K_p50"] == pytest.approx(float(np.percentile(c.gaussian[interior], 50)))
    assert saddle["k2_p5"] == pytest.approx(float(np.percentile(c.k2[interior], 5)))
    assert report.n_boundary_loops == 1
    from meshcurv.applications.shape_analysis import shape_descriptor, shape_distribution

    dist = shape_distribution(V, F, curvatures=c)
    assert saddle["shape_index_mean"] == pytest.approx(dist.mean()[0])
    assert saddle["curvedness_mean"] == pytest.approx(dist.mean()[1])
    assert saddle["shape_descriptor"] == shape_descriptor(dist).to_text()
    tor = by_path(rows)[str(inputs[0])]
    assert (tor["genus"], tor["boundary_loops"], tor["n_boundary"]) == (1, 0, 0)
    out = np.load(tor["output"])
    assert out["k1"].shape == (tor["vertices"],)
    failed = by_path(rows)[str(bad)]
    assert failed["status"].startswith("failed: ") and "\n" not in failed["status"]
    assert "index" in failed["status"]
    assert failed["vertices"] is None
    assert not os.path.exists(failed["output"])
    # the files: csv round trip, and parquet with the same table
    again = batch.read_summary(tmp_path / "out" / "summary.csv")
    assert [r["status"] for r in again] == [r["status"] for r in rows]
    assert again[0]["K_p95"] == pytest.approx(rows[0]["K_p95"], rel=1e-15)
    assert again[0]["shape_descriptor"] == rows[0]["shape_descriptor"]
    assert again[0]["curvedness_mean"] == rows[0]["curvedness_mean"]
    pq = pytest.importorskip("pyarrow.parquet")
    table = pq.read_table(tmp_path / "out" / "summary.parquet").to_pylist()
    assert [r["path"] for r in table] == [r["path"] for r in rows]
    assert table[0]["vertices"] == rows[0]["vertices"]


def messy_topologies():
    """Meshes whose components, genus and boundary loops the summary must count."""
    s = icosphere(1)
    t = torus(12, 6)
    h = height_field("saddle", n=6)
    two = (
        np.vstack([s.vertices, t.vertices + 5.0]),
        np.vstack([s.faces, t.faces + len(s.vertices)]),
    )
    holed = (s.vertices, s.faces[3:])  # a sphere with a hole
    bowtie_V = np.vstack([h.vertices, h.vertices[:1] * 0 + [9.0, 9.0, 9.0]])
    lone = (bowtie_V, h.faces)  # an isolated vertex
    flipped = (t.vertices, np.vstack([t.faces[:5, ::-1], t.faces[5:]]))  # inconsistent winding
    return {"two components": two, "sphere with a hole": holed, "isolated vertex": lone,
            "inconsistent winding": flipped, "Moebius strip": mc.mobius()}  # fmt: skip


@pytest.mark.filterwarnings("ignore::meshcurv.MeshOrientationWarning")
@pytest.mark.parametrize("name", list(messy_topologies()))
def test_summary_topology_equals_the_mesh_report(tmp_path, name):
    V, F = messy_topologies()[name]
    path = tmp_path / "mesh.npz"
    np.savez(path, vertices=V, faces=F)
    row = batch.process_file(
        {"path": str(path), "output": str(tmp_path / "out.npz"), "options": {}}
    )
    report = meshcurv.inspect_mesh(V, F)
    genus = np.asarray(report.component_genus)
    assert row["status"] == "ok"
    assert (row["vertices"], row["faces"]) == (report.n_vertices, report.n_faces)
    assert row["components"] == report.n_components
    assert row["boundary_loops"] == report.n_boundary_loops
    assert row["genus"] == (int(genus.sum()) if np.all(genus >= 0) else None)


def test_resume_skips_up_to_date_outputs(tmp_path):
    inputs = write_meshes(tmp_path / "in", count=2)
    out = tmp_path / "out"
    first = batch.compute_files(inputs, out, format="npz")
    stamps = {r["output"]: os.stat(r["output"]).st_mtime_ns for r in first}
    second = batch.compute_files(inputs, out, format="npz")
    assert [r["status"] for r in second] == ["skipped"] * len(inputs)
    assert {r["output"]: os.stat(r["output"]).st_mtime_ns for r in second} == stamps
    assert second[0]["vertices"] == first[0]["vertices"]  # carried over from the summary
    assert second[0]["K_p50"] == first[0]["K_p50"]
    later = time.time() + 5
    os.utime(inputs[0], (later, later))  # the input changed after its output was written
    third = batch.compute_files(inputs, out, format="npz")
    assert [r["status"] for r in third] == ["ok"] + ["skipped"] * (len(inputs) - 1)
    forced = batch.compute_files(inputs, out, format="npz", force=True)
    assert [r["status"] for r in forced] == ["ok"] * len(inputs)


def test_output_names_never_an_input(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    names = batch.output_paths([a / "x.stl", b / "x.obj", a / "y.ply"], tmp_path, "npz")
    assert [p.name for p in names] == ["x_stl.npz", "x_obj.npz", "y.npz"]
    inp = tmp_path / "m.npz"
    assert batch.output_paths([inp], tmp_path, "npz") == [tmp_path / "m_2.npz"]


def test_cli_workers_0_runs_in_this_process(tmp_path, capsys):
    inputs = [str(p) for p in write_meshes(tmp_path / "in", count=1)]
    out = tmp_path / "o"
    args = ["compute", *inputs, "-o", str(out), "--workers", "0", "--format", "npz"]
    assert main(args) == 0
    assert "2 files: 2 computed, 0 up to date (skipped), 0 failed" in capsys.readouterr().out
    assert [r["status"] for r in batch.read_summary(out / "summary.csv")] == ["ok", "ok"]
    assert main(args) == 0
    assert "2 up to date (skipped)" in capsys.readouterr().out
    assert main([*args, "--force"]) == 0
    assert "2 computed" in capsys.readouterr().out


def test_options_reach_compute(tmp_path):
    inputs = write_meshes(tmp_path / "in", count=1)[:1]
    rows = batch.compute_files(
        inputs, tmp_path / "out", format="npz", principal=False, quantities=["mean"]
    )
    assert rows[0]["k1_p50"] is None
    assert set(np.load(rows[0]["output"]).files) == {"vertices", "faces", "mean"}
    with pytest.raises(ValueError, match="format"):
        batch.compute_files(inputs, tmp_path / "out", format="xyz")


def test_cli_batch_arguments_are_checked(tmp_path, capsys):
    inputs = [str(p) for p in write_meshes(tmp_path / "in", count=1)]
    assert main(["compute", *inputs, "-o", str(tmp_path / "o"), "--force"]) == 2
    assert "--force applies" in capsys.readouterr().err
    assert main(["compute", *inputs, "--workers", "2"]) == 2
    assert "-o OUTDIR" in capsys.readouterr().err
    assert main(["compute", *inputs, "-o", str(tmp_path / "o"), "--workers", "-1"]) == 2
    assert "0 (this process) or more" in capsys.readouterr().err
    both = ["--workers", "1", "--scheduler", "tcp://127.0.0.1:1"]
    assert main(["compute", *inputs, "-o", str(tmp_path / "o"), *both]) == 2
    assert "one of" in capsys.readouterr().err


# --- on a LocalCluster of two processes -----------------------------------------------------


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    cluster = batch.local_cluster(2)
    c = distributed.Client(cluster)
    c.run(meshcurv.warmup)  # load the compiled kernels in each worker once
    yield c
    c.close()
    cluster.close()


ENVIRONMENT_NUMBA_THREADS = os.environ.get("NUMBA_NUM_THREADS")  # before any cluster starts


def _threads_in_task(n):
    import numba

    from meshcurv._jit import limit_threads

    with limit_threads(n):
        inside = numba.get_num_threads()
    return inside, numba.get_num_threads()


@pytest.mark.slow
def test_cluster_tasks_run_one_numba_thread(tmp_path, client):
    """Each file's task sets its own thread count (its worker's Numba has read the environment
    before ``env=`` applied), and the cluster leaves this process's environment alone."""

    assert os.environ.get("NUMBA_NUM_THREADS") == ENVIRONMENT_NUMBA_THREADS
    inside, after = client.submit(_threads_in_task, 1, pure=False).result()
    assert inside == 1
    assert after >= 1
    rows = batch.compute_files(write_meshes(tmp_path / "in", count=1), tmp_path / "o", client)
    assert {r["status"] for r in rows} == {"ok"}  # Numba compiles and runs in the workers


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "2"])
def test_threads_must_be_a_positive_integer(tmp_path, bad):
    with pytest.raises(ValueError, match="threads must be a positive integer"):
        batch.compute_files([], tmp_path / "out", threads=bad)


def test_threads_apply_to_each_file_and_are_restored(tmp_path, monkeypatch):
    import numba

    seen = []
    real = meshcurv.compute_curvatures

    def spy(*args, **kwargs):
        if "adjacency" in kwargs:  # a file's call (the option check calls it on a tetrahedron)
            seen.append(numba.get_num_threads())
        return real(*args, **kwargs)

    monkeypatch.setattr(meshcurv, "compute_curvatures", spy)
    inputs = write_meshes(tmp_path / "in", count=1, n_major=8, n_minor=6)
    before = numba.get_num_threads()
    rows = batch.compute_files(inputs, tmp_path / "out", format="npz", threads=1)
    assert {r["status"] for r in rows} == {"ok"} and numba.get_num_threads() == before
    batch.compute_files(inputs, tmp_path / "out2", format="npz")
    one = before if numba.config.DISABLE_JIT else 1
    assert seen == [one] * len(inputs) + [before] * len(inputs)


@pytest.mark.slow
def test_cluster_rows_equal_serial_rows(tmp_path, client):
    inputs = [*write_meshes(tmp_path / "in"), bad_file(tmp_path / "in")]
    serial = batch.compute_files(inputs, tmp_path / "serial", format="npz")
    spread = batch.compute_files(inputs, tmp_path / "dask", client, format="npz")
    for a, b in zip(serial, spread, strict=True):
        for column in batch.SUMMARY_COLUMNS:
            if column not in ("seconds", "output"):
                assert a[column] == b[column], column
    for a, b in zip(serial, spread, strict=True):
        if a["status"] == "ok":
            x, y = np.load(a["output"]), np.load(b["output"])
            for name in x.files:
                np.testing.assert_array_equal(x[name], y[name])


@pytest.mark.slow
def test_cli_on_an_existing_scheduler(tmp_path, client, capsys):
    inputs = [str(p) for p in [*write_meshes(tmp_path / "in", count=2), bad_file(tmp_path / "in")]]
    out = tmp_path / "out"
    args = ["compute", *inputs, "-o", str(out), "--format", "npz", "--no-progress"]
    assert main([*args, "--scheduler", client.scheduler.address]) == 2
    text = capsys.readouterr()
    assert "broken.obj" in text.err and "Traceback" not in text.err
    assert "4 files: 3 computed, 0 up to date (skipped), 1 failed" in text.out
    rows = batch.read_summary(out / "summary.csv")
    assert [r["status"] for r in rows][:3] == ["ok"] * 3
    assert main([*args, "--scheduler", client.scheduler.address]) == 2  # the bad file again
    assert "3 up to date (skipped), 1 failed" in capsys.readouterr().out
    assert main([*args[:-3], "--scheduler", client.scheduler.address, "--force"]) == 2
    assert "3 computed" in capsys.readouterr().out


@pytest.mark.slow
def test_killed_worker_file_is_retried(tmp_path, client):
    """SIGKILL a worker in the middle of a batch: no partial output, every file done once."""
    inputs = write_meshes(tmp_path / "in", count=4, n_major=120, n_minor=60)
    out = tmp_path / "out"
    pids = client.run(os.getpid)
    killed = []

    def kill_one_busy_worker():
        deadline = time.time() + 60
        while time.time() < deadline and not killed:
            busy = [w for w, keys in client.processing().items() if keys and w in pids]
            if busy and len(list(out.glob("*.npz"))) >= 1:
                os.kill(pids[busy[0]], signal.SIGKILL)
                killed.append(busy[0])
            time.sleep(0.02)

    killer = threading.Thread(target=kill_one_busy_worker)
    killer.start()
    rows = batch.compute_files(inputs, out, client, format="npz")
    killer.join()
    assert killed, "no worker was busy to kill"
    assert [r["status"] for r in rows] == ["ok"] * len(inputs)
    assert len(batch.read_summary(out / "summary.csv")) == len(inputs)
    for row in rows:
        with np.load(row["output"]) as data:
            assert data["k1"].shape == (row["vertices"],)
    assert not list(out.glob(".*"))  # no temporary file left
    client.wait_for_workers(2, timeout=60)
    assert set(client.run(os.getpid).values()) != set(pids.values())  # one was restarted


@pytest.mark.slow
def test_chunked_on_the_cluster_equals_whole_mesh(tmp_path, client):
    s = icosphere(3)
    h = height_field("bowl", n=15, jitter=0.2, seed=3)
    V = np.vstack([s.vertices, h.vertices + [3.0, 0.0, 0.0]])
    F = np.vstack([s.faces, h.faces + s.vertices.shape[0]])
    np.save(tmp_path / "V.npy", V)
    for options in ({}, {"estimator": "quadric", "rings": 3}, {"radius": 0.3}):
        whole = meshcurv.compute_curvatures(V, F, **options)
        parts = chunked.compute_curvatures(
            np.load(tmp_path / "V.npy", mmap_mode="r"), F, n_chunks=5, client=client, **options
        )
        for name, value in whole.as_dict().items():
            np.testing.assert_array_equal(parts.as_dict()[name], value, err_msg=name)
    pytest.importorskip("zarr")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        store = chunked.compute_curvatures(V, F, n_chunks=4, client=client, out=tmp_path / "r.zarr")
    whole = meshcurv.compute_curvatures(V, F)  # the store was computed with the default options
    np.testing.assert_array_equal(store["shape_class"][:], whole.shape_class)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["V.npy", "r.zarr"]


def test_output_paths_never_name_any_input(tmp_path):
    from meshcurv.scale.batch import output_paths

    inputs = [tmp_path / "x.ply", tmp_path / "x_2.ply"]
    targets = output_paths(inputs, tmp_path, "ply")
    assert {t.resolve() for t in targets}.isdisjoint({p.resolve() for p in inputs})
    assert len({t.resolve() for t in targets}) == 2


# --- failures, options and the client code paths, on small meshes (fast in plain Python) ----


def _block_import(monkeypatch, *names):
    import builtins

    real_import = builtins.__import__

    def blocked(name, *args, **kwargs):
        if name.split(".")[0] in names:
            raise ImportError(f"No module named {name!r}")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", blocked)


def test_failed_rows_say_why_in_one_line(tmp_path, monkeypatch):
    inputs = write_meshes(tmp_path / "in", count=1, n_major=8, n_minor=6)
    missing = tmp_path / "in" / "missing.npz"
    original = meshcurv.compute_curvatures

    def buggy(V, F, **options):
        if V.shape[0] == 48:  # the torus, not the saddle or the tetrahedron of the option check
            raise RuntimeError("something\n  went wrong")
        return original(V, F, **options)

    monkeypatch.setattr(meshcurv, "compute_curvatures", buggy)
    rows = batch.compute_files([*inputs, missing], tmp_path / "out", format="npz")
    status = [r["status"] for r in rows]
    assert status == [
        "failed: RuntimeError: something went wrong",  # not a user error: the type is named
        "ok",
        f"failed: no such file: {missing}",
    ]
    assert not (tmp_path / "out" / "torus0.npz").exists()
    monkeypatch.setattr(meshcurv, "compute_curvatures", original)

    def disk_full(path, *args, **kwargs):
        raise OSError(28, "No space left on device", str(path))

    monkeypatch.setattr(meshcurv, "write_fields", disk_full)
    rows = batch.compute_files(inputs[:1], tmp_path / "full", format="npz")
    assert (
        rows[0]["status"] == f"failed: No space left on device: {tmp_path / 'full' / 'torus0.npz'}"
    )


def test_stray_temporaries_of_a_killed_writer_are_removed(tmp_path):
    inputs = write_meshes(tmp_path / "in", count=1, n_major=8, n_minor=6)[:1]
    out = tmp_path / "out"
    out.mkdir()
    stray = out / ".torus0.npz.meshcurv-123-abcdef12.part"
    stray.write_bytes(b"half a file")
    other = out / "notes.part"
    other.write_text("not ours")
    rows = batch.compute_files(inputs, out, format="npz")
    assert rows[0]["status"] == "ok"
    assert not stray.exists() and other.exists()
    assert {p.name for p in out.iterdir()} - {"summary.parquet"} == {
        "notes.part", "summary.csv", "torus0.npz"
    }  # fmt: skip


def test_summary_without_pyarrow_is_csv_only(tmp_path, monkeypatch):
    inputs = write_meshes(tmp_path / "in", count=1, n_major=8, n_minor=6)[:1]
    _block_import(monkeypatch, "pyarrow")
    rows = batch.compute_files(inputs, tmp_path / "out", format="npz")
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["summary.csv", "torus0.npz"]
    assert (
        batch.read_summary(tmp_path / "out" / "summary.csv")[0]["vertices"] == rows[0]["vertices"]
    )


def test_progress_without_tqdm_still_computes(tmp_path, monkeypatch):
    inputs = write_meshes(tmp_path / "in", count=1, n_major=8, n_minor=6)
    _block_import(monkeypatch, "tqdm")
    rows = batch.compute_files(inputs, tmp_path / "out", format="npz", progress=True)
    assert [r["status"] for r in rows] == ["ok", "ok"]


def test_out_dir_that_is_a_file_is_refused(tmp_path):
    inputs = write_meshes(tmp_path / "in", count=1, n_major=8, n_minor=6)
    target = tmp_path / "taken"
    target.write_text("mine")
    with pytest.raises(ValueError, match="taken is a file, not a folder"):
        batch.compute_files(inputs, target, format="npz")
    assert target.read_text() == "mine"
    assert main(["compute", *map(str, inputs), "-o", str(target), "--workers", "0"]) == 2
    assert target.read_text() == "mine"


def test_up_to_date_is_false_when_a_file_is_missing(tmp_path):
    there = tmp_path / "a.npz"
    there.write_bytes(b"")
    assert batch._up_to_date(there, there)
    assert not batch._up_to_date(there, tmp_path / "gone.npz")


@pytest.mark.parametrize(
    "options",
    [
        ["--estimator", "lsq", "--rings", "2", "--smooth", "1"],
        ["--radius", "2.5h", "--no-principal"],
        ["--radius", "0.9", "--normal-weighting", "area"],
        ["--orient", "--weld", "1e-3"],
    ],
    ids=["rings-smooth", "radius-h", "radius", "orient-weld"],
)
def test_cli_options_with_workers_equal_the_single_file_command(tmp_path, options, capsys):
    """``--workers 0`` writes exactly what ``compute`` writes file by file, for every option."""
    t = torus(n_major=8, n_minor=6, jitter=0.2, seed=4)
    F = t.faces.copy()
    F[3] = F[3, ::-1]  # one flipped face, for --orient
    V = np.vstack([t.vertices, t.vertices[:1] + 1e-6])  # a near-duplicate vertex, for --weld
    F = np.vstack([F, [[48, int(F[0, 1]), int(F[0, 2])]]])
    inp = tmp_path / "m.npz"
    np.savez(inp, vertices=V, faces=F)
    batch_argv = ["compute", str(inp), "-o", str(tmp_path / "b"), "--workers", "0"]
    assert main([*batch_argv, "--format", "npz", *options]) == 0
    assert main(["compute", str(inp), "-o", str(tmp_path / "single.npz"), *options]) == 0
    capsys.readouterr()
    single, batched = np.load(tmp_path / "single.npz"), np.load(tmp_path / "b" / "m.npz")
    assert batched.files == single.files
    for name in single.files:
        np.testing.assert_array_equal(batched[name], single[name], err_msg=name)


def test_relative_radius_is_in_edge_lengths_of_each_mesh(tmp_path):
    small = torus(n_major=8, n_minor=6)
    big = torus(n_major=8, n_minor=6, major_radius=30.0, minor_radius=10.0)  # 10 times larger
    paths = []
    for name, m in (("small", small), ("big", big)):
        paths.append(tmp_path / f"{name}.npz")
        np.savez(paths[-1], vertices=m.vertices, faces=m.faces)
    rows = batch.compute_files(
        paths, tmp_path / "out", format="npz", estimator="lsq", relative_radius=2.0
    )
    assert [r["status"] for r in rows] == ["ok", "ok"]
    k_small = np.load(tmp_path / "out" / "small.npz")["k1"]
    k_big = np.load(tmp_path / "out" / "big.npz")["k1"]
    np.testing.assert_allclose(k_big * 10.0, k_small, rtol=1e-9)  # same neighbourhoods
    with pytest.raises(ValueError, match="radius= .* or relative_radius= .*not both"):
        batch.compute_files(paths, tmp_path / "out", radius=1.0, relative_radius=2.0)
    one = tmp_path / "point.npz"  # no edges: no mean edge length
    np.savez(one, vertices=np.zeros((3, 3)), faces=np.array([[0, 1, 2]]))
    (row,) = batch.compute_files([one], tmp_path / "out2", format="npz", relative_radius=2.0)
    assert row["status"] == (
        "failed: relative_radius 2: the mean edge length h of this mesh is 0; "
        "give an absolute radius instead"
    )


def test_cli_reports_failed_files_and_exits_2(tmp_path, capsys):
    inputs = [*write_meshes(tmp_path / "in", count=1, n_major=8, n_minor=6)[:1]]
    bad = bad_file(tmp_path / "in")
    out = tmp_path / "o"
    argv = ["compute", str(inputs[0]), str(bad), "-o", str(out), "--workers", "0"]
    assert main([*argv, "--format", "npz", "--no-progress"]) == 2
    text = capsys.readouterr()
    assert f"meshcurv: error: {bad}: " in text.err and "Traceback" not in text.err
    assert "2 files: 1 computed, 0 up to date (skipped), 1 failed" in text.out


def test_missing_dask_is_named(tmp_path, monkeypatch, capsys):
    inputs = write_meshes(tmp_path / "in", count=1, n_major=8, n_minor=6)
    _block_import(monkeypatch, "distributed")
    with pytest.raises(meshcurv.io.MissingDependencyError, match=r"pip install 'meshcurv\[dask\]'"):
        batch.local_cluster(2)
    argv = ["compute", *map(str, inputs), "-o", str(tmp_path / "o"), "--workers", "2"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("meshcurv: error: --workers and --scheduler need Dask")
    assert not (tmp_path / "o").exists() or not list((tmp_path / "o").iterdir())


def test_local_cluster_asks_for_single_threaded_quiet_workers(monkeypatch):
    distributed = pytest.importorskip("distributed")
    import dask

    seen = {}

    def fake_cluster(**settings):
        seen.update(settings)
        seen["profile"] = dask.config.get("distributed.worker.profile.enabled")
        seen["trim"] = dask.config.get("distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_")
        return "cluster"

    monkeypatch.setattr(distributed, "LocalCluster", fake_cluster)
    assert batch.local_cluster(3, env={"OMP_NUM_THREADS": "1"}, memory_limit="1GB") == "cluster"
    assert seen.pop("silence_logs") > 0
    assert seen == {
        "n_workers": 3,
        "threads_per_worker": 1,
        "processes": True,
        "dashboard_address": ":0",
        "env": {"OMP_NUM_THREADS": "1"},
        "memory_limit": "1GB",
        "profile": False,
        "trim": None,
    }


def test_files_on_a_client_equal_files_in_this_process(tmp_path, inprocess_client):
    inputs = [*write_meshes(tmp_path / "in", count=1, n_major=8, n_minor=6), bad_file(tmp_path)]
    serial = batch.compute_files(inputs, tmp_path / "serial", format="npz")
    spread = batch.compute_files(inputs, tmp_path / "dask", inprocess_client, format="npz")
    for a, b in zip(serial, spread, strict=True):
        assert {k: v for k, v in a.items() if k not in ("seconds", "output")} == {
            k: v for k, v in b.items() if k not in ("seconds", "output")
        }


def test_tasks_that_fail_on_the_cluster_are_failed_rows(tmp_path, inprocess_client, monkeypatch):
    inputs = write_meshes(tmp_path / "in", count=2, n_major=8, n_minor=6)

    class KilledWorker(Exception):  # what distributed raises after a file killed its workers
        pass

    original = batch.process_file

    def flaky(task):
        if task["path"].endswith("torus0.npz"):
            raise KilledWorker("attempted to run task 3 times")
        if task["path"].endswith("torus1.npz"):
            raise RuntimeError("lost the connection")
        return original(task)

    monkeypatch.setattr(batch, "process_file", flaky)
    rows = batch.compute_files(inputs, tmp_path / "out", inprocess_client, format="npz")
    assert [r["status"] for r in rows] == [
        "failed: worker processes died while computing this file (out of memory?)",
        "failed: RuntimeError: lost the connection",
        "ok",
    ]


def test_cli_on_a_scheduler_address_and_on_a_local_cluster(
    tmp_path, inprocess_client, monkeypatch, capsys
):
    inputs = [str(p) for p in write_meshes(tmp_path / "in", count=1, n_major=8, n_minor=6)]
    address = inprocess_client.scheduler.address
    argv = ["compute", *inputs, "--format", "npz", "--no-progress"]
    assert main([*argv, "-o", str(tmp_path / "a"), "--scheduler", address]) == 0
    assert "2 files: 2 computed" in capsys.readouterr().out
    made = []

    class Cluster:  # local_cluster(N) stand-in: the in-process cluster, closed like a real one
        def __init__(self, n):
            made.append(n)
            self.scheduler_address = address
            self.closed = False

        def close(self):
            self.closed = True

    distributed = batch._require_distributed()
    real_client = distributed.Client
    real_compute = batch.compute_files
    threads = []

    def compute_files(*args, **kwargs):
        threads.append(kwargs.get("threads"))
        return real_compute(*args, **kwargs)

    monkeypatch.setattr(batch, "local_cluster", Cluster)
    monkeypatch.setattr(batch, "compute_files", compute_files)
    monkeypatch.setattr(distributed, "Client", lambda c: _Borrowed(real_client, c))
    assert main([*argv, "-o", str(tmp_path / "b"), "--workers", "2"]) == 0
    assert made == [2] and threads == [batch._local_threads(2)]
    assert "2 files: 2 computed" in capsys.readouterr().out
    assert inprocess_client.status == "running"  # only the borrowed client was closed
    for name in ("torus0.npz", "saddle.npz"):
        a, b = np.load(tmp_path / "a" / name), np.load(tmp_path / "b" / name)
        np.testing.assert_array_equal(a["k1"], b["k1"])


class _Borrowed:
    """A client of an existing in-process cluster that ``close`` does not shut down."""

    def __init__(self, client_type, cluster):
        self.client = client_type(cluster.scheduler_address)
        self.cluster = cluster

    def __getattr__(self, name):
        return getattr(self.client, name)

    def close(self):
        self.client.close()


def test_local_workers_share_out_the_cores():
    import numba

    n = numba.config.NUMBA_NUM_THREADS
    assert batch._local_threads(1) == n
    assert batch._local_threads(2) == max(1, n // 2)
    assert batch._local_threads(10 * n) == 1
