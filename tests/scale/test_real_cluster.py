"""A cluster started as on real machines: ``dask scheduler`` and two ``dask worker`` processes
from their command-line tools on loopback, one worker killed mid-run."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from meshcurv.reference.meshes import torus
from meshcurv.scale import batch

REPO = Path(__file__).resolve().parents[2]
pytestmark = [pytest.mark.slow, pytest.mark.timeout(600)]


def _dask_command():
    pytest.importorskip("distributed")
    exe = shutil.which("dask") or str(Path(sys.executable).with_name("dask"))
    if not Path(exe).exists():
        pytest.skip("the dask command-line tool is not installed")
    return exe


def _start(args, env, log):
    return subprocess.Popen(args, env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)  # fmt: skip


def _wait_for(predicate, seconds, what):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.1)
    pytest.fail(f"timed out waiting for {what}")


def test_scheduler_and_workers_from_their_commands_with_one_worker_killed(tmp_path):
    dask = _dask_command()
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")]),
    }
    env["NUMBA_NUM_THREADS"] = "1"
    inputs = tmp_path / "in"
    inputs.mkdir()
    paths = []
    for i in range(40):
        t = torus(160, 80, jitter=0.2, seed=i)
        p = inputs / f"t{i:02d}.npz"
        np.savez(p, vertices=t.vertices, faces=t.faces)
        paths.append(p)
    scheduler_file = tmp_path / "scheduler.json"
    log = open(tmp_path / "cluster.log", "w")  # noqa: SIM115 - closed below
    procs = [_start([dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                     "--scheduler-file", str(scheduler_file)], env, log)]  # fmt: skip
    try:
        _wait_for(scheduler_file.exists, 60, "the scheduler file")
        _wait_for(
            lambda: (
                "address" in scheduler_file.read_text() if scheduler_file.stat().st_size else False
            ),
            30,
            "the address",
        )
        address = json.loads(scheduler_file.read_text())["address"]
        for name in ("w1", "w2"):
            procs.append(_start([dask, "worker", "--scheduler-file", str(scheduler_file),
                                 "--nthreads", "1", "--nworkers", "1", "--no-dashboard",
                                 "--name", name], env, log))  # fmt: skip
        out = tmp_path / "out"
        run = subprocess.Popen(
            [sys.executable, "-m", "meshcurv", "compute", *map(str, paths), "-o", str(out),
             "--scheduler", address, "--format", "npz", "--no-progress"],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        summary = out / "summary.csv"

        def some_done():
            return summary.exists() and len(summary.read_text().splitlines()) >= 4

        _wait_for(some_done, 300, "the first files")
        finished_at_kill = len(summary.read_text().splitlines()) - 1
        os.killpg(procs[1].pid, signal.SIGKILL)  # worker w1 and its nanny, mid-run
        stdout, stderr = run.communicate(timeout=400)
        assert run.returncode == 0, stderr
        assert finished_at_kill < len(paths)
        rows = batch.read_summary(summary)
        assert sorted(r["path"] for r in rows) == sorted(map(str, paths))  # each file once
        assert all(r["status"] == "ok" for r in rows), [r["status"] for r in rows]
        assert not list(out.glob(".*.part"))
        serial = tmp_path / "serial"
        serial.mkdir()
        for p in paths[:3] + paths[-3:]:  # the same values as the serial command
            target = serial / (p.stem + ".npz")
            subprocess.run([sys.executable, "-m", "meshcurv", "compute", str(p), "-o", str(target)],
                           env=env, check=True, capture_output=True, timeout=120)  # fmt: skip
            a, b = np.load(target), np.load(out / (p.stem + ".npz"))
            assert sorted(a.files) == sorted(b.files)
            for key in a.files:
                np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    finally:
        for proc in procs[::-1]:
            try:
                os.killpg(proc.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        for proc in procs:
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
        log.close()
