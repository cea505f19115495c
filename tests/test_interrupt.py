"""Ctrl-C on the command line: ``meshcurv: interrupted`` and exit status 130, however it arrives."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np
import pytest

import meshcurv.cli.main as cli
from meshcurv.reference.meshes import icosphere, torus

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture
def sphere_file(tmp_path):
    sphere = icosphere(1)
    path = tmp_path / "sphere.npz"
    np.savez(path, vertices=sphere.vertices, faces=sphere.faces)
    return path


def _raising(exc):
    def compute(*args, **kwargs):
        raise exc

    return compute


def _numba_style_interrupt() -> SystemError:
    """What a compiled call returns when Ctrl-C arrives inside it: a SystemError caused by it."""
    try:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as interrupt:
            raise SystemError(
                "CPUDispatcher(<function kernel>) returned a result with an exception set"
            ) from interrupt
    except SystemError as exc:
        return exc


def _context_only_interrupt() -> RuntimeError:
    try:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt:
            raise RuntimeError("failed while handling it") from None
    except RuntimeError as exc:
        exc.__suppress_context__ = False
        return exc


@pytest.mark.parametrize("command", ["info", "compute"])  # main's handler; compute's per file
@pytest.mark.parametrize(
    "exc", [KeyboardInterrupt(), _numba_style_interrupt(), _context_only_interrupt()]
)
def test_an_interrupt_in_any_wrapping_exits_130(monkeypatch, capsys, sphere_file, exc, command):
    monkeypatch.setattr(cli.common, "compute", _raising(exc))
    out = sphere_file.with_name("out.npz")
    argv = (
        ["info", str(sphere_file)]
        if command == "info"
        else ["compute", str(sphere_file), "-o", str(out)]
    )
    assert cli.main(argv) == 130
    err = capsys.readouterr().err
    assert err.strip().splitlines()[-1] == "meshcurv: interrupted"
    assert "internal error" not in err


def test_other_errors_are_still_reported_as_errors(monkeypatch, capsys, sphere_file):
    exc = SystemError("returned a result with an exception set")
    exc.__cause__ = ValueError("not an interrupt")
    looped = RuntimeError("a cycle of causes")
    looped.__context__ = RuntimeError("inner")
    looped.__context__.__context__ = looped
    for error in (exc, looped):
        monkeypatch.setattr(cli.common, "compute", _raising(error))
        assert cli.main(["info", str(sphere_file)]) == 1
        err = capsys.readouterr().err
        assert "interrupted" not in err and "internal error" in err


def _threads(pid: int) -> int:
    try:
        return len(os.listdir(f"/proc/{pid}/task"))
    except OSError:
        return 0


@pytest.mark.skipif(
    bool(numba.config.DISABLE_JIT) or not sys.platform.startswith("linux"),
    reason="a parallel compiled kernel to interrupt; /proc to see its threads",
)
@pytest.mark.slow
def test_sigint_during_a_parallel_kernel(tmp_path):
    mesh = torus(1000, 600)  # 600k vertices: seconds of parallel kernels on two threads
    np.savez(tmp_path / "big.npz", vertices=mesh.vertices, faces=mesh.faces)
    # one thread for NumPy's BLAS, so that a second thread means OpenMP's team has started
    env = {**os.environ, "PYTHONPATH": str(REPO), "NUMBA_NUM_THREADS": "2"}
    env.update(
        {name: "1" for name in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS")}
    )
    process = subprocess.Popen(
        [sys.executable, "-m", "meshcurv", "compute", "big.npz", "-o", "out.npz"],
        cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 300
        while _threads(process.pid) < 2 and process.poll() is None:  # OpenMP threads started
            assert time.monotonic() < deadline, "the parallel kernels never started"
            time.sleep(0.05)
        time.sleep(0.2)
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    assert process.returncode == 130, err[-3000:]
    assert err.strip().splitlines()[-1] == "meshcurv: interrupted"
    assert not (tmp_path / "out.npz").exists()
