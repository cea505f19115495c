"""The package works where Numba's defaults do not: no writable cache, a thread-unsafe layer.

Each case runs in a fresh interpreter (the cache directory and the threading layer are chosen at
import), with the repository on ``PYTHONPATH``.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np
import pytest

REPO = Path(__file__).resolve().parent.parent

pytestmark = pytest.mark.skipif(
    bool(numba.config.DISABLE_JIT), reason="caching and threading layers need compiled kernels"
)


def _run(code: str, tmp_path: Path, timeout: float = 300, **env) -> subprocess.CompletedProcess:
    full_env = {**os.environ, "PYTHONPATH": str(REPO), "TMPDIR": str(tmp_path), **env}
    return subprocess.run(
        [sys.executable, "-c", code],
        env=full_env,
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=tmp_path,
    )


SMALL_CALL = """
import meshcurv
from meshcurv.reference.meshes import icosphere
s = icosphere(1)
g = meshcurv.face_geometry(s.vertices, s.faces)
print(round(float(g.areas.sum()), 6))
"""


def _small_call_area() -> float:
    import meshcurv
    from meshcurv.reference.meshes import icosphere

    s = icosphere(1)
    return round(float(meshcurv.face_geometry(s.vertices, s.faces).areas.sum()), 6)


@pytest.mark.slow
def test_no_cache_locator_falls_back_to_a_private_temporary_directory(tmp_path):
    # no writable user cache folder (an unwritable HOME) and NUMBA_CACHE_DIR empty
    result = _run(
        SMALL_CALL, tmp_path, NUMBA_CACHE_DIR="", XDG_CACHE_HOME="", HOME="/proc/nonexistent"
    )
    assert result.returncode == 0, result.stderr
    notes = [line for line in result.stderr.splitlines() if line.startswith("meshcurv: note:")]
    assert len(notes) == 1, result.stderr
    assert "caching compiled kernels in" in notes[0]
    assert "Traceback" not in result.stderr
    private = tmp_path / f"meshcurv-numba-{os.getuid()}"
    assert private.is_dir() and not private.stat().st_mode & 0o022
    assert any(private.rglob("*.nbi"))  # the kernels really were cached there
    assert float(result.stdout) == pytest.approx(_small_call_area(), abs=1e-6)


@pytest.mark.slow
def test_no_cache_at_all_compiles_without_cache(tmp_path):
    # no locator can work, not even with a cache directory: compile without caching
    result = _run(SMALL_CALL, tmp_path, NUMBA_CACHE_LOCATOR_CLASSES="IPythonCacheLocator")
    assert result.returncode == 0, result.stderr
    notes = [line for line in result.stderr.splitlines() if line.startswith("meshcurv: note:")]
    assert notes == [notes[0]] and "without a cache" in notes[0], result.stderr
    assert float(result.stdout) == pytest.approx(_small_call_area(), abs=1e-6)


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root can write anywhere")
@pytest.mark.slow
def test_read_only_install_and_home(tmp_path):
    import shutil

    install = tmp_path / "site"
    shutil.copytree(
        REPO / "meshcurv", install / "meshcurv", ignore=shutil.ignore_patterns("__pycache__")
    )
    home = tmp_path / "home"
    home.mkdir()
    for path in [install, home, *install.rglob("*")]:
        path.chmod(0o555 if path.is_dir() else 0o444)
    try:
        env = {**os.environ, "PYTHONPATH": str(install), "HOME": str(home), "TMPDIR": str(tmp_path)}
        env.pop("NUMBA_CACHE_DIR", None)
        env.pop("XDG_CACHE_HOME", None)
        result = subprocess.run(
            [sys.executable, "-c", SMALL_CALL], env=env, capture_output=True, text=True,
            timeout=300, cwd=tmp_path,
        )  # fmt: skip
    finally:
        for path in [install, home, *install.rglob("*")]:
            path.chmod(0o755 if path.is_dir() else 0o644)
    assert result.returncode == 0, result.stderr
    assert "meshcurv: note:" in result.stderr


CONCURRENT_CALLS = """
import threading
import numba
import numpy as np
import meshcurv
from meshcurv.reference.meshes import torus

mesh = torus(220, 100)  # above the serial threshold: the parallel kernels run
expected = meshcurv.compute_curvatures(mesh.vertices, mesh.faces)
errors = []

def work():
    try:
        for _ in range(2):
            c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces)
            assert np.array_equal(c.mean, expected.mean, equal_nan=True)
            assert np.array_equal(c.k1, expected.k1, equal_nan=True)
    except BaseException as exc:  # noqa: BLE001 - reported below
        errors.append(repr(exc))

threads = [threading.Thread(target=work) for _ in range(4)]
for t in threads:
    t.start()
for t in threads:
    t.join()
print(numba.threading_layer(), len(errors), errors)
"""


def test_workqueue_layer_with_concurrent_calls_does_not_abort(tmp_path):
    result = _run(
        CONCURRENT_CALLS, tmp_path, NUMBA_THREADING_LAYER="workqueue", NUMBA_NUM_THREADS="2"
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.split()[:2] == ["workqueue", "0"], result.stdout


def test_default_layer_never_picks_workqueue_silently_unsafe():
    from meshcurv import _jit

    # the prediction agrees with what Numba chose in this process
    meshcurv_layer_is_workqueue = _jit._will_use_workqueue()
    numba.get_num_threads()  # launches the threads
    assert meshcurv_layer_is_workqueue == (numba.threading_layer() == "workqueue")
    assert _jit.SERIALISE_PARALLEL == meshcurv_layer_is_workqueue


def test_small_meshes_run_the_serial_compilation(monkeypatch):
    import meshcurv
    from meshcurv import _jit
    from meshcurv.reference.meshes import icosphere, torus
    from meshcurv.stages.pipeline import curvature_pass_kernel

    seen = []
    original = _jit.threads_for

    def spy(n):
        seen.append(n)
        return original(n)

    monkeypatch.setattr("meshcurv.api.threads_for", spy)
    small = icosphere(2)
    meshcurv.compute_curvatures(small.vertices, small.faces)
    meshcurv.mean_curvature(small.vertices, small.faces)
    assert seen == [small.n_vertices, small.n_vertices]
    assert isinstance(curvature_pass_kernel, _jit.ParallelKernel)
    assert curvature_pass_kernel.serial.signatures  # the small call ran the serial code
    serial_before = len(curvature_pass_kernel.serial.signatures)
    with original(_jit.SERIAL_BELOW):
        assert not getattr(_jit._calling_thread, "serial", False)
    with original(_jit.SERIAL_BELOW - 1):
        assert _jit._calling_thread.serial
    assert not getattr(_jit._calling_thread, "serial", False)
    large = torus(160, 130)  # above the threshold: the parallel compilation
    assert large.n_vertices >= _jit.SERIAL_BELOW
    c = meshcurv.compute_curvatures(large.vertices, large.faces, principal=False)
    assert curvature_pass_kernel.parallel.signatures
    assert len(curvature_pass_kernel.serial.signatures) == serial_before
    # both compilations give the same numbers
    with original(0):
        serial = meshcurv.compute_curvatures(large.vertices, large.faces, principal=False)
    np.testing.assert_array_equal(serial.mean, c.mean)
    np.testing.assert_array_equal(serial.flags, c.flags)
