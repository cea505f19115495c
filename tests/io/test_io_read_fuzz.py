"""Every reader, fed random bytes and random cuts of valid files: a clean error or a mesh, quickly.

Each read runs in a long-lived worker process; the test waits at most ``LIMIT`` seconds for an
answer, so a reader that loops (in Python or in C) fails the test instead of blocking it. The
worker is restarted after a timeout.
"""

from __future__ import annotations

import json
import os
import select
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

pytest.importorskip("meshio")
pytest.importorskip("plyfile")
# the readers are plain Python and NumPy: one pass (the JIT one) is enough; select() needs POSIX
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(sys.platform == "win32", reason="select() on pipes needs POSIX"),
]

REPO = Path(__file__).resolve().parents[2]
CORPUS = Path(__file__).parents[1] / "data" / "corpus"
CASES = json.loads((CORPUS / "cases.json").read_text())
LIMIT = 30.0  # seconds per read (a read of these small files takes milliseconds)

#: The only exception types a reader may raise on a bad file.
CLEAN = {"ValueError", "TypeError", "MissingDependencyError"}

WORKER = r"""
import json, sys, warnings
warnings.simplefilter("ignore")
from meshcurv.io import read_mesh
import meshio, plyfile  # imported up front, so that the first read is not slower than the rest
print("ready", flush=True)
for line in sys.stdin:
    path = line.rstrip("\n")
    try:
        V, F = read_mesh(path)
        out = {"ok": [int(V.shape[0]), int(F.shape[0])]}
    except BaseException as exc:
        out = {"error": type(exc).__name__, "message": str(exc)}
    print(json.dumps(out), flush=True)
"""


class Worker:
    def __init__(self):
        self.proc = None

    def start(self):
        env = dict(os.environ, PYTHONPATH=str(REPO), NUMBA_NUM_THREADS="1")
        self.proc = subprocess.Popen(
            [sys.executable, "-c", WORKER],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            env=env,
        )
        assert self._line(300) == "ready"

    def _line(self, timeout):
        ready, _, _ = select.select([self.proc.stdout], [], [], timeout)
        if not ready:
            return None
        return self.proc.stdout.readline().strip()

    def read(self, path: Path) -> dict:
        if self.proc is None or self.proc.poll() is not None:
            self.start()
        self.proc.stdin.write(f"{path}\n")
        self.proc.stdin.flush()
        line = self._line(LIMIT)
        if line is None:
            self.stop()
            return {"hang": True}
        return json.loads(line)

    def stop(self):
        if self.proc is not None:
            self.proc.kill()
            self.proc.wait()
            self.proc = None


@pytest.fixture(scope="module")
def worker():
    w = Worker()
    w.start()
    yield w
    w.stop()


def _valid_files() -> dict[str, list[tuple[str, bytes, tuple[int, int]]]]:
    """Valid files per suffix: (name, bytes, (n_vertices, n_faces))."""
    out: dict[str, list] = {}
    for name, want in sorted(CASES.items()):
        if "error" in want:
            continue
        data = (CORPUS / name).read_bytes()
        if len(data) > 4000:
            continue
        counts = (len(want["vertices"]), len(want["faces"]))
        out.setdefault(Path(name).suffix, []).append((name, data, counts))
    return out


VALID = _valid_files()


def _meshio_files(tmp: Path) -> None:
    """VTK, VTU and Gmsh seed files written by meshio."""
    import meshio

    V = np.array(CASES["off_triangles.off"]["vertices"])
    F = np.array(CASES["off_triangles.off"]["faces"])
    mesh = meshio.Mesh(V, [("triangle", F)])
    for suffix, kw in (
        (".vtk", {"binary": False}),
        (".vtu", {"binary": False}),
        (".msh", {"file_format": "gmsh22", "binary": False}),
    ):
        path = tmp / f"seed{suffix}"
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            meshio.write(path, mesh, **kw)
        VALID.setdefault(suffix, []).append((path.name, path.read_bytes(), (len(V), len(F))))


PREFIXES = {
    ".obj": [b"", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n", b"f "],
    ".off": [b"", b"OFF\n", b"OFF\n3 1 0\n", b"COFF 4 2 0\n"],
    ".ply": [
        b"",
        b"ply\n",
        b"ply\nformat ascii 1.0\n",
        b"ply\nformat binary_little_endian 1.0\n"
        b"element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
        b"element face 1\nproperty list uchar int vertex_indices\nend_header\n",
    ],
    ".stl": [b"", b"solid x\n", b"\0" * 80 + b"\x02\0\0\0"],
    ".npz": [b"", b"PK\x03\x04"],
    ".vtk": [b"", b"# vtk DataFile Version 4.2\n"],
    ".vtu": [b"", b'<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid">'],
    ".msh": [b"", b"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n"],
}


def _check(result: dict, what: str) -> None:
    assert "hang" not in result, f"{what}: no answer within {LIMIT} s"
    if "error" in result:
        assert result["error"] in CLEAN, f"{what}: {result['error']}: {result['message']}"
        assert result["message"].strip(), f"{what}: empty message"


@pytest.fixture(scope="module")
def seeds(tmp_path_factory):
    _meshio_files(tmp_path_factory.mktemp("seeds"))
    return VALID


# MESHCURV_FUZZ_EXAMPLES=5000 runs a longer, randomised search (the default is quick and fixed)
_LONG = int(os.environ.get("MESHCURV_FUZZ_EXAMPLES", "0"))
_SETTINGS = settings(
    max_examples=_LONG or 60,
    deadline=None,
    derandomize=not _LONG,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


@_SETTINGS
@given(
    suffix=st.sampled_from(sorted(PREFIXES)), prefix=st.integers(0, 3), body=st.binary(max_size=300)
)
def test_random_bytes(worker, seeds, tmp_path, suffix, prefix, body):
    options = PREFIXES[suffix]
    path = tmp_path / f"random{suffix}"
    path.write_bytes(options[prefix % len(options)] + body)
    _check(worker.read(path), f"{suffix} random bytes")


@_SETTINGS
@given(data=st.data())
def test_random_cuts_and_flips_of_valid_files(worker, seeds, tmp_path, data):
    suffix = data.draw(st.sampled_from(sorted(seeds)))
    name, whole, counts = data.draw(st.sampled_from(seeds[suffix]))
    cut = data.draw(st.integers(0, len(whole)))
    blob = bytearray(whole[:cut])
    flips = data.draw(st.lists(st.integers(0, max(cut - 1, 0)), max_size=2)) if cut else []
    for i in flips:
        blob[i] = data.draw(st.integers(0, 255))
    path = tmp_path / f"cut{suffix}"
    path.write_bytes(bytes(blob))
    result = worker.read(path)
    what = f"{name} cut at {cut} of {len(whole)}, flips {flips}"
    _check(result, what)
    if "ok" in result and not flips and suffix in (".ply", ".off", ".npz"):
        # formats whose header states the counts: a cut file gives all of them or an error
        assert tuple(result["ok"]) == counts, what


def test_every_cut_point_of_a_binary_ply_is_an_error_or_the_whole_mesh(worker, tmp_path):
    name = "ply_binary_extra_properties.ply"
    whole = (CORPUS / name).read_bytes()
    want = (len(CASES[name]["vertices"]), len(CASES[name]["faces"]))
    for cut in range(0, len(whole), 7):
        path = tmp_path / f"c{cut}.ply"
        path.write_bytes(whole[:cut])
        result = worker.read(path)
        _check(result, f"{name} cut at {cut}")
        assert "error" in result or tuple(result["ok"]) == want, cut
