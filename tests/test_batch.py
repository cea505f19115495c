"""meshcurv.batch and ``meshcurv compute --workers/--scheduler``: summary, resume, faults.

The cluster tests share one LocalCluster of two worker processes (module scope, no dashboard
port); they are skipped when dask.distributed is not installed.
"""

from __future__ import annotations

import os
import signal
import threading
import time
import warnings

import numpy as np
import pytest

import meshcurv
import meshcurv.chunked as chunked
from meshcurv import batch
from meshcurv.cli import main
from meshcurv.meshes import height_field, icosphere, torus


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
    flipped = (t.vertices, np.vstack([t.faces[:5, ::-1], t.faces[5:]]))  # non-orientable winding
    return {"two components": two, "sphere with a hole": holed, "isolated vertex": lone,
            "inconsistent winding": flipped}  # fmt: skip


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
    from meshcurv.batch import output_paths

    inputs = [tmp_path / "x.ply", tmp_path / "x_2.ply"]
    targets = output_paths(inputs, tmp_path, "ply")
    assert {t.resolve() for t in targets}.isdisjoint({p.resolve() for p in inputs})
    assert len({t.resolve() for t in targets}) == 2
