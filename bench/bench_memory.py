"""Peak resident memory of ``compute_curvatures`` on a 1M-vertex mesh, in a fresh process.

The child imports meshcurv and warms it up on a tiny mesh, records its resident set (``VmRSS``),
loads the mesh, resets the kernel's peak counter (``echo 5 > /proc/self/clear_refs`` resets
``VmHWM`` to the current RSS) and calls ``compute_curvatures`` once. Reported:

``peak_over_baseline``
    ``VmHWM`` after the call minus ``VmRSS`` before loading the mesh: everything the call needed,
    the input arrays and the returned arrays included.
``ratio``
    ``peak_over_baseline / (input bytes + output bytes)``: 1.0 would mean no memory beyond the
    arrays the caller holds anyway.
``working_set``
    ``peak_over_baseline`` minus the input and output arrays: temporaries (adjacency, face
    geometry, intermediate fields) at their peak.
``first_call_s``
    the time of that call: the first large call of a process, which also pays for the process
    getting its memory from the system (on a virtual machine, first use of guest memory can be
    slow), so it is longer than the warm figures of ``bench_speed.py``.

Where ``clear_refs`` is not available the child falls back to ``ru_maxrss`` (the peak of the
whole process, warm-up included, which can only overstate the figure).
Run ``python bench/bench_memory.py``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from common import REPO, make_case, write_json

CHILD = r"""
import json, resource, sys, time
import numpy as np

def status(key):
    for line in open("/proc/self/status"):
        if line.startswith(key + ":"):
            return int(line.split()[1]) * 1024
    return None

import meshcurv
meshcurv.warmup()
base = status("VmRSS")
data = np.load(sys.argv[1])
V, F = data["vertices"], data["faces"]
loaded = status("VmRSS")
try:
    with open("/proc/self/clear_refs", "w") as fh:
        fh.write("5")
    method = "VmHWM after clear_refs"
except OSError:
    method = "ru_maxrss"
t0 = time.perf_counter()
c = meshcurv.compute_curvatures(V, F)
call_s = time.perf_counter() - t0
peak = status("VmHWM") if method.startswith("VmHWM") else resource.getrusage(
    resource.RUSAGE_SELF).ru_maxrss * 1024
out_bytes = sum(v.nbytes for v in vars(c).values() if isinstance(v, np.ndarray))
print(json.dumps({"baseline_rss": base, "loaded_rss": loaded, "peak_rss": peak,
                  "input_bytes": V.nbytes + F.nbytes, "output_bytes": out_bytes,
                  "method": method, "threads": __import__("numba").get_num_threads(),
                  "first_call_s": call_s}))
"""


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="write the results as JSON to this path")
    parser.add_argument("--meshes", nargs="+", default=["sphere-1M", "torus-1M"])
    args = parser.parse_args(argv)
    results = []
    with tempfile.TemporaryDirectory(prefix="meshcurv-bench-") as tmp:
        for name in args.meshes:
            mesh = make_case(name)
            mesh_file = Path(tmp) / f"{name}.npz"
            np.savez(mesh_file, vertices=mesh.vertices, faces=mesh.faces)
            proc = subprocess.run(
                [sys.executable, "-c", CHILD, str(mesh_file)],
                env=dict(os.environ, PYTHONPATH=str(REPO)),
                capture_output=True,
                text=True,
                check=True,
                cwd=str(REPO),
            )
            r = json.loads(proc.stdout.strip().splitlines()[-1])
            r["mesh"] = name
            r["n_vertices"] = mesh.n_vertices
            r["peak_over_baseline"] = r["peak_rss"] - r["baseline_rss"]
            arrays = r["input_bytes"] + r["output_bytes"]
            r["ratio"] = r["peak_over_baseline"] / arrays
            r["working_set"] = r["peak_over_baseline"] - arrays
            results.append(r)
            mb = 2**20
            print(
                f"{name}: peak {r['peak_over_baseline'] / mb:.0f} MB over the baseline "
                f"({r['baseline_rss'] / mb:.0f} MB after import + warm-up); input "
                f"{r['input_bytes'] / mb:.0f} MB + output {r['output_bytes'] / mb:.0f} MB; "
                f"ratio {r['ratio']:.2f}"
            )
    result = {"cases": results}
    if args.out:
        write_json(args.out, result)
    return result


if __name__ == "__main__":
    main()
