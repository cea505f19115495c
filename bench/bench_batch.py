"""Files per second of ``meshcurv compute`` over many meshes: serial CLI against Dask workers.

Writes ``--files`` jittered tori of about ``--vertices`` vertices each, then times, in the same
run and the same way (a fresh output folder each time, wall time of the whole command,
start-up included):

``serial``
    ``python -m meshcurv compute IN... -o OUT/`` (one process, Numba's default threads);
``serial_1_thread``
    the same with ``NUMBA_NUM_THREADS=1``;
``workers_0``
    ``python -m meshcurv compute IN... -o OUT/ --workers 0``: the batch path in one process
    (the same per-file work as with workers: it also inspects each mesh for ``summary.csv``);
``workers_N``
    ``python -m meshcurv compute IN... -o OUT/ --workers N`` (a LocalCluster of N single-threaded
    processes, started and stopped by the command).

Scheduler overhead per file: with the Python API on an already running LocalCluster,
``(wall time - sum of per-file task seconds / N) / files`` -- the time per file that is not
spent reading, computing and writing (task submission, result transfer, summary).

Run ``python bench/bench_batch.py`` (the full configuration: 200 files of ~20k vertices; use
``--files``/``--vertices`` for a smaller one; ``--api-only`` for the running-cluster part alone).
Prints a table and writes JSON.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from common import REPO, machine_info, write_json


def make_inputs(folder: Path, files: int, vertices: int, fmt: str) -> list[Path]:
    from meshcurv import write_fields
    from meshcurv.reference.meshes import torus

    n_minor = max(3, int(round((vertices / 2) ** 0.5)))
    n_major = max(3, int(round(vertices / n_minor)))
    paths = []
    for i in range(files):
        t = torus(n_major=n_major, n_minor=n_minor, jitter=0.2, seed=i)
        p = folder / f"mesh{i:04d}.{fmt}"
        if fmt == "npz":
            np.savez(p, vertices=t.vertices, faces=t.faces)
        else:
            write_fields(p, t.vertices, t.faces, {})
        paths.append(p)
    return paths


def run_cli(inputs: list[Path], out: Path, extra: list[str], env: dict) -> float:
    cmd = [sys.executable, "-m", "meshcurv", "compute", *map(str, inputs), "-o", f"{out}/"]
    cmd += ["--no-progress", *extra]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    seconds = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd[:6])} ... failed:\n{proc.stderr[-2000:]}")
    return seconds


def scheduler_overhead(inputs: list[Path], folder: Path, workers: int, fmt: str) -> dict:
    import distributed

    import meshcurv
    from meshcurv.scale import batch

    cluster = batch.local_cluster(workers)
    client = distributed.Client(cluster)
    try:
        client.run(meshcurv.warmup)
        batch.compute_files(inputs[: 2 * workers], folder / "warm", client, format=fmt)
        t0 = time.perf_counter()
        rows = batch.compute_files(inputs, folder / f"api{workers}", client, format=fmt)
        wall = time.perf_counter() - t0
    finally:
        client.close()
        cluster.close()
    busy = sum(r["seconds"] for r in rows)
    return {
        "workers": workers,
        "wall_s": wall,
        "task_seconds_sum": busy,
        "files_per_s": len(rows) / wall,
        "overhead_per_file_ms": 1e3 * (wall - busy / workers) / len(rows),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--files", type=int, default=200)
    parser.add_argument("--vertices", type=int, default=20_000)
    parser.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    parser.add_argument("--repeats", type=int, default=1, help="runs per configuration (median)")
    parser.add_argument("--input-format", default="ply", choices=("ply", "npz"))
    parser.add_argument("--format", default="ply", help="output format (--format of the CLI)")
    parser.add_argument("--api-only", action="store_true", help="only the running-cluster part")
    parser.add_argument("--out", default=str(REPO / "bench" / "results" / "batch.json"))
    args = parser.parse_args()
    worker_counts = [int(w) for w in args.workers.split(",") if w]

    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    with tempfile.TemporaryDirectory(prefix="meshcurv-bench-batch-") as tmp:
        folder = Path(tmp)
        (folder / "in").mkdir()
        t0 = time.perf_counter()
        inputs = make_inputs(folder / "in", args.files, args.vertices, args.input_format)
        print(f"wrote {len(inputs)} inputs in {time.perf_counter() - t0:.1f} s", flush=True)
        fmt = ["--format", args.format]
        one_thread = {**env, "NUMBA_NUM_THREADS": "1"}
        configs = [("serial", fmt, env), ("serial_1_thread", fmt, one_thread)]
        configs.append(("workers_0", [*fmt, "--workers", "0"], env))  # summary, no Dask
        configs += [(f"workers_{w}", [*fmt, "--workers", str(w)], env) for w in worker_counts]
        if args.api_only:
            configs = []
        run_cli(inputs[:2], folder / "warm", fmt, env)  # fill Numba's cache
        times: dict[str, list[float]] = {name: [] for name, _, _ in configs}
        for r in range(args.repeats if configs else 0):
            for name, extra, e in configs:  # interleaved, so load changes hit every config
                seconds = run_cli(inputs, folder / f"{name}_{r}", extra, e)
                times[name].append(seconds)
                print(f"{name:>16}: {seconds:7.1f} s  {len(inputs) / seconds:6.2f} files/s")
        overhead = [scheduler_overhead(inputs, folder, w, args.format) for w in worker_counts]
    median = {k: statistics.median(v) for k, v in times.items()}
    results = {
        "machine": machine_info(),
        "files": args.files,
        "vertices_per_file": args.vertices,
        "input_format": args.input_format,
        "output_format": args.format,
        "seconds": times,
        "median_seconds": median,
        "files_per_s": {k: args.files / v for k, v in median.items()},
        "speedup_vs_serial": {k: median["serial"] / v for k, v in median.items()},
        "scheduler_overhead": overhead,
    }
    print(f"\n{'configuration':>16} {'files/s':>8} {'vs serial':>10}")
    for k in median:
        print(f"{k:>16} {results['files_per_s'][k]:8.2f} {results['speedup_vs_serial'][k]:9.2f}x")
    for o in overhead:
        print(
            f"API on a running cluster, {o['workers']} worker(s): {o['files_per_s']:.2f} files/s, "
            f"scheduler overhead {o['overhead_per_file_ms']:.1f} ms per file"
        )
    write_json(args.out, results)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
