"""Default threads against one thread while other processes keep the cores busy.

For each competitor count (0, 1 and as many busy-loop processes as there are cores) a fresh
process is started *while* the competitors run, as a user's program would be, and it times
``compute_curvatures`` on meshes of about 256, 3.5k and 100k vertices, alternating call by call
between the default thread count and one thread (``numba.set_num_threads``). Reported per mesh:
the medians and ``default / one thread`` (1 or less: threads never hurt).

Run ``python bench/bench_threads.py --out bench/results/threads.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

from common import REPO, machine_info, markdown_table, write_json

#: Torus grids with about 256, 3.5k and 100k vertices.
MESHES = {"256": (16, 16), "3.5k": (70, 50), "100k": (316, 316)}

CHILD = r"""
import json, sys, time
import numba, numpy as np
import meshcurv
from meshcurv.reference.meshes import torus

grids = json.loads(sys.argv[1])
budget = float(sys.argv[2])
default = numba.get_num_threads()
out = {"default_threads": default}
for name, (a, b) in grids.items():
    m = torus(a, b)
    V, F = m.vertices, m.faces
    for nt in (default, 1):
        numba.set_num_threads(nt)
        meshcurv.compute_curvatures(V, F)
    times = {default: [], 1: []}
    start = time.perf_counter()
    while len(times[1]) < 5 or (time.perf_counter() - start < budget and len(times[1]) < 200):
        for nt in (default, 1):
            numba.set_num_threads(nt)
            t0 = time.perf_counter()
            meshcurv.compute_curvatures(V, F)
            times[nt].append(time.perf_counter() - t0)
    numba.set_num_threads(default)
    out[name] = {
        "n_vertices": int(V.shape[0]),
        "default_median_s": float(np.median(times[default])),
        "one_thread_median_s": float(np.median(times[1])),
        "default_max_s": float(np.max(times[default])),
        "calls": len(times[1]),
    }
print(json.dumps(out))
"""

BUSY = "while True: pass"


def run(busy: int, budget: float) -> dict:
    """Start ``busy`` busy-loop processes, then the timing child; stop the busy loops."""
    loops = [subprocess.Popen([sys.executable, "-c", BUSY]) for _ in range(busy)]
    try:
        time.sleep(0.5 if busy else 0.0)
        proc = subprocess.run(
            [sys.executable, "-c", CHILD, json.dumps(MESHES), str(budget)],
            env=dict(os.environ, PYTHONPATH=str(REPO)),
            capture_output=True,
            text=True,
            check=True,
            cwd=str(REPO),
        )
    finally:
        for p in loops:
            p.kill()
            p.wait()
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    for name in MESHES:
        r = result[name]
        r["default_over_one"] = r["default_median_s"] / r["one_thread_median_s"]
    return result


def table(results: dict) -> str:
    """Markdown: per competitor count and mesh, medians and the ratio."""
    rows = []
    for busy, r in results["runs"].items():
        for name in MESHES:
            x = r[name]
            rows.append(
                [
                    busy,
                    f"{x['n_vertices']:,}",
                    f"{x['default_median_s'] * 1e3:.2f}",
                    f"{x['one_thread_median_s'] * 1e3:.2f}",
                    f"{x['default_over_one']:.2f}",
                    f"{x['default_max_s'] * 1e3:.1f}",
                ]
            )
    return markdown_table(
        [
            "busy processes",
            "vertices",
            f"default ({results['default_threads']} thr) ms",
            "1 thread ms",
            "default / 1 thread",
            "slowest default call ms",
        ],
        rows,
    )


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="write the results as JSON to this path")
    parser.add_argument("--budget", type=float, default=3.0, help="seconds of calls per mesh")
    parser.add_argument("--busy", type=int, nargs="+", help="competitor counts (default 0 1 cores)")
    args = parser.parse_args(argv)
    cores = os.cpu_count() or 2
    counts = args.busy if args.busy else sorted({0, 1, cores})
    runs = {}
    for busy in counts:
        runs[str(busy)] = run(busy, args.budget)
        print(f"busy {busy}: " + ", ".join(
            f"{k} {runs[str(busy)][k]['default_over_one']:.2f}x" for k in MESHES
        ), flush=True)  # fmt: skip
    out = {
        "machine": machine_info(),
        "default_threads": next(iter(runs.values()))["default_threads"],
        "runs": runs,
        "worst_default_over_one": max(
            r[k]["default_over_one"] for r in runs.values() for k in MESHES
        ),
    }
    print(table(out))
    if args.out:
        write_json(args.out, out)
    return out


if __name__ == "__main__":
    main()
