"""Peak memory per worker of ``meshcurv.scale.chunked`` against one whole-mesh call, large mesh.

A jittered torus of ``--vertices`` vertices (default 4,000,000; ``2000 x 2000``) is written to
``.npy`` files by a child process. Then, in the same run:

``in_memory``
    a fresh process loads the arrays and calls :func:`meshcurv.compute_curvatures` once; its
    peak resident memory (``VmHWM``) and the time of the call are recorded, and ``k1`` and
    ``flags`` are saved for the comparison below;
``chunked``
    :func:`meshcurv.scale.chunked.compute_curvatures` on a LocalCluster of ``--workers``
    single-threaded processes, each with a Dask memory limit of ``--memory-limit`` MB
    (default: half the in-memory peak, at least 450 MB, about what an idle worker needs; the
    nanny kills a worker that exceeds 95 % of it, and the run then fails), ``--chunks``
    chunks (default 16), reading the ``.npy`` files and writing a zarr store. Recorded: wall
    time, the peak resident memory of every worker process (``ru_maxrss``, its Python, Numba
    and Dask baseline included), the halo and submesh sizes, and whether ``k1`` and ``flags``
    equal the in-memory ones.

Run ``python bench/bench_chunked.py`` (full configuration) or e.g. ``--vertices 1000000`` for a
smaller one. Prints a summary and writes JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from common import REPO, machine_info, write_json

MAKE = r"""
import sys, numpy as np
from meshcurv.reference.meshes import torus
n = int(sys.argv[1])
t = torus(n_major=n, n_minor=n, jitter=0.2, seed=0)
np.save(sys.argv[2], t.vertices)
np.save(sys.argv[3], t.faces)
"""

WHOLE = r"""
import json, sys, time, numpy as np, meshcurv

def status(key):
    for line in open("/proc/self/status"):
        if line.startswith(key):
            return int(line.split()[1]) / 1024.0
    return float("nan")

meshcurv.warmup()
baseline = status("VmRSS")
V = np.load(sys.argv[1])
F = np.load(sys.argv[2])
t0 = time.perf_counter()
c = meshcurv.compute_curvatures(V, F)
seconds = time.perf_counter() - t0
peak = status("VmHWM")
np.save(sys.argv[3], c.k1)
np.save(sys.argv[4], c.flags)
print(json.dumps({"seconds": seconds, "peak_rss_mb": peak, "baseline_rss_mb": baseline,
                  "mean_edge_length": c.mean_edge_length}))
"""


def worker_peak_mb() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--vertices", type=int, default=4_000_000)
    parser.add_argument("--chunks", type=int, default=16)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--memory-limit", type=float, default=None, help="MB per worker")
    parser.add_argument("--threads", default="1", help="NUMBA_NUM_THREADS of the whole-mesh run")
    parser.add_argument("--out", default=str(REPO / "bench" / "results" / "chunked.json"))
    args = parser.parse_args()

    import distributed

    import meshcurv
    import meshcurv.scale.chunked
    from meshcurv.scale import batch

    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    side = int(round(args.vertices**0.5))
    with tempfile.TemporaryDirectory(prefix="meshcurv-bench-chunked-") as tmp:
        tmp = Path(tmp)
        V_path, F_path = tmp / "V.npy", tmp / "F.npy"
        subprocess.run([sys.executable, "-c", MAKE, str(side), V_path, F_path], env=env, check=True)
        n = side * side
        print(f"mesh: {n} vertices, {2 * n} faces", flush=True)
        whole_env = {**env, "NUMBA_NUM_THREADS": args.threads}
        k1_path, flags_path = tmp / "k1.npy", tmp / "flags.npy"
        proc = subprocess.run(
            [sys.executable, "-c", WHOLE, V_path, F_path, k1_path, flags_path],
            env=whole_env,
            check=True,
            capture_output=True,
            text=True,
        )
        whole = json.loads(proc.stdout.strip().splitlines()[-1])
        print(
            f"in memory: {whole['seconds']:.1f} s, peak {whole['peak_rss_mb']:.0f} MB "
            f"(baseline {whole['baseline_rss_mb']:.0f} MB)",
            flush=True,
        )
        # half the whole-mesh peak, but not below what an idle worker (Python, NumPy, Numba,
        # Dask) needs: for small meshes the limit then says nothing
        limit = args.memory_limit or max(0.5 * whole["peak_rss_mb"], 450.0)
        cluster = batch.local_cluster(args.workers, memory_limit=f"{limit:.0f}MB")
        client = distributed.Client(cluster)
        try:
            client.run(meshcurv.warmup)
            baseline = client.run(worker_peak_mb)
            stats: dict = {}
            t0 = time.perf_counter()
            store = meshcurv.scale.chunked.compute_curvatures(
                str(V_path),
                str(F_path),
                n_chunks=args.chunks,
                client=client,
                out=tmp / "result.zarr",
                stats=stats,
            )
            seconds = time.perf_counter() - t0
            peaks = client.run(worker_peak_mb)
        finally:
            client.close()
            cluster.close()
        k1 = np.load(k1_path, mmap_mode="r")
        flags = np.load(flags_path, mmap_mode="r")
        equal = True
        for start in range(0, n, 1 << 20):
            stop = min(n, start + (1 << 20))
            a, b = np.asarray(store["k1"][start:stop]), np.asarray(k1[start:stop])
            equal &= bool(np.array_equal(a, b, equal_nan=True))
            equal &= bool(np.array_equal(store["flags"][start:stop], flags[start:stop]))
        rel_mel = (
            abs(store.mean_edge_length - whole["mean_edge_length"]) / whole["mean_edge_length"]
        )
    chunked = {
        "workers": args.workers,
        "n_chunks": args.chunks,
        "memory_limit_mb": limit,
        "seconds": seconds,
        "worker_peak_rss_mb": sorted(peaks.values()),
        "worker_baseline_rss_mb": sorted(baseline.values()),
        "halo_vertices": stats["halo_vertices"],
        "max_submesh_vertices": stats["max_submesh_vertices"],
        "median_chunk_s": float(np.median(stats["chunk_seconds"])),
        "k1_and_flags_equal": equal,
        "mean_edge_length_rel_diff": rel_mel,
    }
    results = {
        "machine": machine_info(),
        "vertices": n,
        "faces": 2 * n,
        "in_memory": whole,
        "chunked": chunked,
        "worker_peak_over_in_memory_peak": max(peaks.values()) / whole["peak_rss_mb"],
    }
    print(
        f"chunked: {seconds:.1f} s on {args.workers} workers, {args.chunks} chunks, limit "
        f"{limit:.0f} MB; worker peaks {', '.join(f'{p:.0f}' for p in sorted(peaks.values()))} MB "
        f"(baseline {min(baseline.values()):.0f} MB); halo {stats['halo_vertices']} vertices; "
        f"largest submesh {stats['max_submesh_vertices']}; k1 and flags equal: {equal}; "
        f"mean edge length rel. diff {rel_mel:.1e}"
    )
    write_json(args.out, results)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
