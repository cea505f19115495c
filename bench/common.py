"""Shared helpers of the meshcurv benchmarks: meshes, timing, machine description, output.

Every benchmark script imports this module (run them from the repository root, e.g.
``python bench/run_all.py``; the scripts put the repository on ``sys.path`` themselves). Nothing
here touches the network; optional peer libraries are imported only by ``bench_peers.py``.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from meshcurv.reference import meshes  # noqa: E402
from meshcurv.reference.meshes import ExampleMesh  # noqa: E402

# --- meshes -------------------------------------------------------------------------------------

#: Frequencies of the geodesic spheres and grid sizes of the tori: about 10k, 100k and 1M vertices.
SIZES = {
    "1k": {"frequency": 10, "grid": (32, 32)},  # for bench/run_all.py --smoke
    "10k": {"frequency": 32, "grid": (100, 100)},
    "100k": {"frequency": 100, "grid": (316, 316)},
    "1M": {"frequency": 316, "grid": (1000, 1000)},
}


def geodesic_sphere(frequency: int, radius: float = 1.0) -> ExampleMesh:
    """Icosahedron with every face split into ``frequency**2`` triangles, projected on a sphere.

    ``meshcurv.reference.meshes.icosphere`` halves edges, so it only has ``10 * 4**s + 2`` vertices
    (164k, 655k, 2.6M); this class-I geodesic sphere has ``10 f**2 + 2`` vertices, so the bench
    gets 10,242 (f = 32, the same count as ``icosphere(5)``), 100,002 (f = 100) and 998,562
    (f = 316). The points of face ``(A, B, C)`` are ``A + (i (B - A) + j (C - A)) / f``; points
    on shared edges are merged by their exact barycentric key; vertices are numbered and faces
    listed face by face, row by row (a cache-friendly order, like a generator's). Faces are
    wound outwards.
    """
    f = int(frequency)
    V0, F0 = meshes.icosphere_arrays(0)
    i, j = np.meshgrid(np.arange(f + 1), np.arange(f + 1), indexing="ij")
    keep = i + j <= f
    i, j = i[keep], j[keep]  # (p,) lattice points of one face
    local = -np.ones((f + 1, f + 1), np.int64)
    local[i, j] = np.arange(i.size)
    # triangles of one face in lattice numbering: upright (i, j), (i+1, j), (i, j+1) ...
    ui, uj = np.nonzero(np.add.outer(np.arange(f + 1), np.arange(f + 1)) < f)
    up = np.stack([local[ui, uj], local[ui + 1, uj], local[ui, uj + 1]], 1)
    # ... and inverted (i+1, j), (i+1, j+1), (i, j+1)
    di, dj = np.nonzero(np.add.outer(np.arange(f + 1), np.arange(f + 1)) < f - 1)
    down = np.stack([local[di + 1, dj], local[di + 1, dj + 1], local[di, dj + 1]], 1)
    # row by row, each upright triangle followed by the inverted one next to it (faces that
    # share vertices stay close in the face list, as a mesh generator would write them)
    row_major = np.argsort(np.concatenate([2 * (ui * (f + 1) + uj), 2 * (di * (f + 1) + dj) + 1]))
    tri = np.concatenate([up, down])[row_major]
    n_face_points = i.size
    # barycentric weights (f - i - j, i, j) on the corners (A, B, C) of each icosahedron face
    corners = F0[:, None, :].repeat(n_face_points, 1)  # (20, p, 3)
    weights = np.stack([f - i - j, i, j], 1)[None].repeat(20, 0)  # (20, p, 3)
    sentinel = np.where(weights == 0, 12, corners)  # zero weights do not name a corner
    order = np.argsort(sentinel, axis=2, kind="stable")
    cid = np.take_along_axis(sentinel, order, 2).reshape(-1, 3)
    w = np.take_along_axis(weights, order, 2).reshape(-1, 3)
    base = 13 * (f + 1)
    key = ((cid[:, 0] * (f + 1) + w[:, 0]) * base + cid[:, 1] * (f + 1) + w[:, 1]) * base + (
        cid[:, 2] * (f + 1) + w[:, 2]
    )
    _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    rank = np.empty(first.size, np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(first.size)  # first appearance order
    point_to_vertex = rank[inverse.ravel()]
    P = (weights[..., :, None] * V0[corners]).sum(2).reshape(-1, 3) / f
    V = np.empty((first.size, 3))
    V[point_to_vertex] = P
    V *= radius / np.linalg.norm(V, axis=1, keepdims=True)
    F = (point_to_vertex.reshape(20, n_face_points)[:, tri]).reshape(-1, 3)
    # orient outwards (the icosahedron table is outward; keep it so whatever happens above)
    P0, P1, P2 = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    inward = np.einsum("ij,ij->i", np.cross(P1 - P0, P2 - P0), P0 + P1 + P2) < 0
    F[inward] = F[inward][:, ::-1]
    n = V.shape[0]
    normal = V / radius
    axis = np.where(np.abs(normal[:, [0]]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    d1 = np.cross(normal, axis)
    d1 /= np.linalg.norm(d1, axis=1, keepdims=True)
    k = np.full(n, 1.0 / radius)
    return ExampleMesh(
        name="sphere",
        vertices=np.ascontiguousarray(V),
        faces=np.ascontiguousarray(F, dtype=np.int64),
        gaussian=k * k,
        mean=k.copy(),
        k1=k.copy(),
        k2=k.copy(),
        dir1=d1,
        dir2=np.cross(normal, d1),
        interior=np.ones(n, bool),
        params={"frequency": f, "radius": float(radius)},
    )


def shuffled(mesh: ExampleMesh, seed: int = 0) -> ExampleMesh:
    """The same surface with vertices and faces in random order (fields permuted alike)."""
    rng = np.random.default_rng(seed)
    perm = rng.permutation(mesh.n_vertices)  # new vertex i is old vertex perm[i]
    new_index = np.empty_like(perm)
    new_index[perm] = np.arange(perm.size)
    F = new_index[mesh.faces][rng.permutation(mesh.n_faces)]
    fields = {
        name: getattr(mesh, name)[perm]
        for name in ("vertices", "gaussian", "mean", "k1", "k2", "dir1", "dir2", "interior")
    }
    return replace(
        mesh, faces=np.ascontiguousarray(F), params={**mesh.params, "shuffled": seed}, **fields
    )


def make_case(name: str) -> ExampleMesh:
    """Build one benchmark mesh by name: ``sphere-1M``, ``torus-100k``, ``torus-jitter-1M``, ..."""
    parts = name.split("-")
    size = parts[-1]
    kind = "-".join(parts[:-1])
    if kind == "sphere":
        return geodesic_sphere(SIZES[size]["frequency"])
    n_major, n_minor = SIZES[size]["grid"]
    if kind == "torus":
        return meshes.torus(n_major, n_minor)
    if kind == "torus-jitter":
        return meshes.torus(n_major, n_minor, diagonal="alternate", jitter=0.3, seed=0)
    if kind == "torus-shuffled":
        return shuffled(meshes.torus(n_major, n_minor))
    if kind == "sphere-shuffled":
        return shuffled(geodesic_sphere(SIZES[size]["frequency"]))
    raise ValueError(f"unknown bench mesh {name!r}")


def describe_case(name: str) -> str:
    """One line saying what the mesh is."""
    kind, size = name.rsplit("-", 1)
    f = SIZES[size]["frequency"]
    a, b = SIZES[size]["grid"]
    return {
        "sphere": f"geodesic sphere, frequency {f}",
        "sphere-shuffled": f"geodesic sphere, frequency {f}, vertices and faces shuffled",
        "torus": f"torus {a} x {b}, R = 3, r = 1",
        "torus-jitter": f"torus {a} x {b}, alternating diagonals, jitter 0.3",
        "torus-shuffled": f"torus {a} x {b}, vertices and faces shuffled",
    }[kind]


# --- timing -------------------------------------------------------------------------------------


def time_calls(run, repeats: int, setup=None, warmup: int = 1) -> dict:
    """Median and minimum wall time of ``run(setup())`` over ``repeats`` calls after ``warmup``.

    ``setup`` (optional) prepares each call outside the timed region. Also returns the CPU time
    of the process over the timed calls divided by their wall time (about the number of busy
    threads; less than the thread count when other jobs share the cores).
    """
    for _ in range(warmup):
        run(setup() if setup else None)
    walls = []
    cpu = 0.0
    for _ in range(repeats):
        state = setup() if setup else None
        c0 = time.process_time()
        t0 = time.perf_counter()
        run(state)
        walls.append(time.perf_counter() - t0)
        cpu += time.process_time() - c0
    return {
        "median_s": float(np.median(walls)),
        "min_s": float(min(walls)),
        "repeats": repeats,
        "cpu_per_wall": float(cpu / sum(walls)) if sum(walls) > 0 else float("nan"),
        "all_s": [float(x) for x in walls],
    }


def repeats_for(n_vertices: int, base: int = 7) -> int:
    """More repeats for small meshes, where a call is short and noise relatively larger."""
    if n_vertices <= 20_000:
        return 4 * base
    if n_vertices <= 200_000:
        return 2 * base
    return base


def rms_error(estimate, exact, mask=None) -> dict:
    """RMS of ``estimate - exact`` over ``mask`` (finite estimates only), absolute and relative.

    ``relative`` divides by the RMS of the exact values, so it is scale-free (0.01 = 1 %).
    """
    estimate = np.asarray(estimate, float)
    exact = np.asarray(exact, float)
    mask = np.ones(exact.shape, bool) if mask is None else np.asarray(mask, bool)
    ok = mask & np.isfinite(estimate)
    d = estimate[ok] - exact[ok]
    rms = float(np.sqrt(np.mean(d * d))) if d.size else float("nan")
    scale = float(np.sqrt(np.mean(exact[mask] ** 2)))
    return {
        "rms": rms,
        "relative": rms / scale if scale > 0 else float("nan"),
        "non_finite": int(np.count_nonzero(mask & ~np.isfinite(estimate))),
    }


# --- machine and provenance ---------------------------------------------------------------------


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _mem_total_gb() -> float:
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal"):
                return round(int(line.split()[1]) / 2**20, 1)
    except OSError:
        pass
    return float("nan")


def git_commit() -> dict:
    """The repository's commit and whether the working tree had changes."""

    def git(*args):
        return subprocess.run(
            ["git", "-C", str(REPO), *args], capture_output=True, text=True, check=False
        ).stdout.strip()

    return {"commit": git("rev-parse", "HEAD"), "dirty": bool(git("status", "--porcelain"))}


def machine_info() -> dict:
    """Machine, versions and provenance for the JSON output."""
    import numba
    import scipy

    import meshcurv

    return {
        "date": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
        "cpu": _cpu_model(),
        "nproc": os.cpu_count(),
        "memory_gb": _mem_total_gb(),
        "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
        "platform": platform.platform(),
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "numba": numba.__version__,
        "scipy": scipy.__version__,
        "meshcurv": getattr(meshcurv, "__version__", "?"),
        "numba_threads_available": numba.config.NUMBA_NUM_THREADS,
        "git": git_commit(),
    }


# --- output ---------------------------------------------------------------------------------------


def write_json(path, data) -> None:
    """Write ``data`` as indented JSON, creating the folder."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=1, default=float) + "\n")


def markdown_table(header: list[str], rows: list[list]) -> str:
    """A GitHub Markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def ms(seconds) -> str:
    """Seconds as a short millisecond string."""
    if seconds is None or not np.isfinite(seconds):
        return "–"
    value = seconds * 1e3
    return f"{value:.0f}" if value >= 100 else f"{value:.1f}" if value >= 1 else f"{value:.2f}"
