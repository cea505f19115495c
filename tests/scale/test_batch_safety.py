"""The batch path never replaces a file it did not make, and a killed run loses nothing."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from meshcurv.reference.meshes import torus
from meshcurv.scale import batch

REPO = Path(__file__).resolve().parents[2]


def inputs(folder, count=3, n_major=24, n_minor=12):
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for i in range(count):
        t = torus(n_major=n_major, n_minor=n_minor, jitter=0.2, seed=i)
        p = folder / f"t{i}.npz"
        np.savez(p, vertices=t.vertices, faces=t.faces)
        paths.append(p)
    return paths


def test_a_foreign_older_output_is_kept_and_its_input_fails(tmp_path):
    # a foreign out/t0.npz older than its input was once overwritten
    src = inputs(tmp_path / "in")
    out = tmp_path / "out"
    out.mkdir()
    foreign = out / "t0.npz"
    foreign.write_bytes(b"precious-a")
    os.utime(foreign, (1, 1))
    rows = batch.compute_files(src, out, format="npz")
    assert rows[0]["status"].startswith("failed: ") and "--overwrite" in rows[0]["status"]
    assert foreign.read_bytes() == b"precious-a"
    assert [r["status"] for r in rows[1:]] == ["ok", "ok"]
    again = batch.compute_files(src, out, format="npz", overwrite=True)
    assert again[0]["status"] == "ok" and foreign.read_bytes() != b"precious-a"


def test_a_foreign_newer_output_is_not_skipped(tmp_path):
    # a newer out/t1.npz holding "precious-b" was once reported "skipped" with empty statistics
    src = inputs(tmp_path / "in")
    out = tmp_path / "out"
    out.mkdir()
    (out / "t1.npz").write_bytes(b"precious-b")
    rows = batch.compute_files(src, out, format="npz")
    assert rows[1]["status"].startswith("failed: ")
    assert (out / "t1.npz").read_bytes() == b"precious-b"


def test_a_truncated_output_is_not_trusted(tmp_path):
    src = inputs(tmp_path / "in", count=2)
    out = tmp_path / "out"
    batch.compute_files(src, out, format="npz")
    data = (out / "t0.npz").read_bytes()
    (out / "t0.npz").write_bytes(data[: len(data) // 2])
    rows = batch.compute_files(src, out, format="npz")
    assert rows[0]["status"].startswith("failed: ") and rows[1]["status"] == "skipped"
    assert batch.compute_files(src, out, format="npz", overwrite=True)[0]["status"] == "ok"


def test_other_options_recompute_the_outputs(tmp_path):
    src = inputs(tmp_path / "in", count=2)
    out = tmp_path / "out"
    first = batch.compute_files(src, out, format="npz")
    assert [r["status"] for r in batch.compute_files(src, out, format="npz")] == ["skipped"] * 2
    other = batch.compute_files(src, out, format="npz", estimator="lsq")
    assert [r["status"] for r in other] == ["ok"] * 2
    assert other[0]["options"] != first[0]["options"]
    assert other[0]["output_bytes"] == (out / "t0.npz").stat().st_size


def test_a_killed_run_keeps_the_rows_of_its_finished_files(tmp_path, monkeypatch):
    # after kill -9 and a resume, the files finished before the kill once lost every statistic
    src = inputs(tmp_path / "in", count=3)
    out = tmp_path / "out"
    real = batch.process_file

    def dies_on_the_third(task):
        if task["path"].endswith("t2.npz"):
            raise SystemExit(137)  # the process goes away: no clean-up of the batch runs after
        return real(task)

    monkeypatch.setattr(batch, "process_file", dies_on_the_third)
    with pytest.raises(SystemExit):
        batch.compute_files(src, out, format="npz")
    journal = batch.read_summary(out / "summary.csv")
    assert [r["status"] for r in journal] == ["ok", "ok"]
    monkeypatch.setattr(batch, "process_file", real)
    rows = batch.compute_files(src, out, format="npz")
    assert [r["status"] for r in rows] == ["skipped", "skipped", "ok"]
    assert rows[0]["vertices"] == journal[0]["vertices"] and rows[0]["K_p50"] is not None


class FakeFuture:
    def __init__(self, key, value=None, error=None):
        self.key, self.value, self.error = key, value, error

    def result(self):
        if self.error is not None:
            raise self.error
        return self.value

    def release(self):
        pass


class KilledWorker(Exception):
    pass


def test_a_file_beside_a_worker_killer_is_computed_again_alone(monkeypatch, tmp_path):
    # one worker killed by a memory bomb once got an innocent file of the same worker failed
    distributed = pytest.importorskip("distributed")
    tasks = [{"path": "bomb", "output": "b"}, {"path": "innocent", "output": "i"}]

    class Client:
        submitted = []

        def map(self, fn, tasks, key, pure=True):
            return [FakeFuture(k, error=KilledWorker("died")) for k in key]

        def submit(self, fn, task, key):
            self.submitted.append(task["path"])
            if task["path"] == "bomb":
                return FakeFuture(key, error=KilledWorker("died again"))
            return FakeFuture(key, value={**batch._empty_row(task["path"], "i", "ok")})

    monkeypatch.setattr(distributed, "as_completed", lambda futures: iter(futures))
    rows = {r["path"]: r["status"] for r in batch._run(Client(), tasks, False)}
    assert rows["innocent"] == "ok"
    assert rows["bomb"].startswith("failed: worker processes died")
    assert Client.submitted == ["bomb", "innocent"]


@pytest.mark.timeout(60)
def test_a_scheduler_that_never_answers_times_out(monkeypatch):
    # a port that accepts TCP but never answers once blocked the client for 330 s
    pytest.importorskip("distributed")
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(4)
    accepted = []
    stop = threading.Event()

    def accept():
        server.settimeout(0.2)
        while not stop.is_set():
            try:
                accepted.append(server.accept()[0])  # and never answer
            except OSError:
                pass

    thread = threading.Thread(target=accept, daemon=True)
    thread.start()
    try:
        t0 = time.monotonic()
        with pytest.raises((TimeoutError, OSError), match="127.0.0.1"):
            batch.connect(f"tcp://127.0.0.1:{server.getsockname()[1]}", timeout=2.0)
        assert time.monotonic() - t0 < 15
    finally:
        stop.set()
        thread.join(2)
        for conn in accepted:
            conn.close()
        server.close()


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_sigterm_leaves_no_partial_file_and_a_summary(tmp_path):
    # SIGTERM once printed "no partial output left" but left a .part file and no summary
    src = inputs(tmp_path / "in", count=12, n_major=200, n_minor=100)
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "meshcurv", "compute", *map(str, src), "-o", str(out),
         "--workers", "0", "--format", "npz", "--no-progress"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
    )  # fmt: skip
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and proc.poll() is None:
        rows = (
            (out / "summary.csv").read_text().splitlines() if (out / "summary.csv").exists() else []
        )
        if len(rows) >= 2:  # header and one finished file
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert "terminated by SIGTERM" in err
    assert not list(out.glob(".*.part")) and not list(out.glob("*.part"))
    rows = batch.read_summary(out / "summary.csv")
    assert rows and all(r["status"] == "ok" for r in rows)
    for r in rows:
        assert Path(r["output"]).stat().st_size == r["output_bytes"]


def test_an_interrupt_wrapped_by_numba_stops_the_batch():
    inner = batch.Terminated(signal.SIGTERM)
    wrapped = SystemError("returned a result with an exception set")
    wrapped.__cause__ = inner
    assert batch.stopping(wrapped) is inner
    assert batch.stopping(ValueError("bad file")) is None
    loop = ValueError("a")
    loop.__context__ = loop
    assert batch.stopping(loop) is None


def test_warm_kernels_runs_the_batch_options_on_both_kernel_kinds(monkeypatch):
    import numba

    monkeypatch.setattr(numba.config, "DISABLE_JIT", True)
    assert batch.warm_kernels({}, threads=None) == 0.0  # plain Python: nothing to load
    monkeypatch.undo()
    if numba.config.DISABLE_JIT:
        pytest.skip("the kernels run as plain Python here")
    assert batch.warm_kernels({"estimator": "lsq"}, threads=1) >= 0.0
    assert batch.warm_kernels({}, threads=None) >= 0.0
