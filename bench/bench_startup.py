"""Start-up cost: a fresh process doing ``import meshcurv`` and the first ``compute_curvatures``.

Measured on a 10k-vertex mesh (the geodesic sphere, frequency 32), in new Python processes:

``cold``
    with ``NUMBA_CACHE_DIR`` pointing at a new, empty folder: every kernel is compiled.
``cached``
    the same folder again, now filled by the cold run: kernels are loaded from Numba's cache
    (the normal case for every run after the first).

Inside the child, ``import meshcurv`` and the first call are timed separately (NumPy is already
imported to load the mesh; that is not counted). The whole child process, interpreter start
included, is timed from outside as well. Run ``python bench/bench_startup.py``.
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
from common import REPO, make_case, write_json

CHILD = r"""
import json, sys, time
import numpy as np
data = np.load(sys.argv[1])
V, F = data["vertices"], data["faces"]
t0 = time.perf_counter()
import meshcurv
t1 = time.perf_counter()
c = meshcurv.compute_curvatures(V, F)
t2 = time.perf_counter()
c = meshcurv.compute_curvatures(V, F)
t3 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "first_call_s": t2 - t1, "second_call_s": t3 - t2}))
"""


def run_child(mesh_file: Path, cache_dir: Path) -> dict:
    """One fresh process; returns its own timings plus the wall time of the whole process."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir), PYTHONPATH=str(REPO))
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-c", CHILD, str(mesh_file)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
        cwd=str(REPO),
    )
    wall = time.perf_counter() - t0
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    out["import_plus_first_call_s"] = out["import_s"] + out["first_call_s"]
    out["process_wall_s"] = wall
    return out


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="write the results as JSON to this path")
    parser.add_argument("--mesh", default="sphere-10k")
    parser.add_argument("--cached-runs", type=int, default=5)
    args = parser.parse_args(argv)
    mesh = make_case(args.mesh)
    with tempfile.TemporaryDirectory(prefix="meshcurv-bench-") as tmp:
        mesh_file = Path(tmp) / "mesh.npz"
        np.savez(mesh_file, vertices=mesh.vertices, faces=mesh.faces)
        cache = Path(tmp) / "numba-cache"
        cache.mkdir()
        cold = run_child(mesh_file, cache)
        cached = [run_child(mesh_file, cache) for _ in range(args.cached_runs)]
    keys = cold.keys()
    result = {
        "mesh": args.mesh,
        "n_vertices": mesh.n_vertices,
        "cold": cold,
        "cached": {k: float(np.median([c[k] for c in cached])) for k in keys},
        "cached_best": {k: float(min(c[k] for c in cached)) for k in keys},
        "cached_runs": args.cached_runs,
    }
    for label in ("cold", "cached"):
        r = result[label]
        print(
            f"{label:7s} import {r['import_s']:.2f} s + first call {r['first_call_s']:.2f} s "
            f"= {r['import_plus_first_call_s']:.2f} s (whole process {r['process_wall_s']:.2f} s)"
        )
    if args.out:
        write_json(args.out, result)
    return result


if __name__ == "__main__":
    main()
