"""Speed-up over the slow reference: the same kernels as plain Python (``NUMBA_DISABLE_JIT=1``).

With ``NUMBA_DISABLE_JIT=1`` every ``@njit`` kernel runs as the Python loop it is written as
(``prange`` becomes ``range``) -- the literal reference implementation of each formula. A child
process times every stage and ``compute_curvatures`` that way on a 10k-vertex mesh (about a
second per call); this process times the compiled kernels on the same mesh, warm, with 1 thread
and with all threads. Run ``python bench/bench_reference.py``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

import numba
from bench_speed import stages
from common import REPO, make_case, ms, time_calls, write_json

import meshcurv

CHILD = r"""
import json, sys
sys.path.insert(0, sys.argv[1])
from bench_speed import stages
from common import make_case, time_calls
mesh = make_case(sys.argv[2])
out = {}
for name, (setup, run) in stages(mesh.vertices, mesh.faces).items():
    out[name] = time_calls(run, int(sys.argv[3]), setup=setup, warmup=0)
print(json.dumps(out))
"""


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="write the results as JSON to this path")
    parser.add_argument("--mesh", default="sphere-10k")
    parser.add_argument("--python-repeats", type=int, default=3)
    args = parser.parse_args(argv)
    env = dict(os.environ, NUMBA_DISABLE_JIT="1", PYTHONPATH=str(REPO))
    proc = subprocess.run(
        [sys.executable, "-c", CHILD, str(REPO / "bench"), args.mesh, str(args.python_repeats)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
        cwd=str(REPO),
    )
    python = json.loads(proc.stdout.strip().splitlines()[-1])
    meshcurv.warmup()
    mesh = make_case(args.mesh)
    thread_counts = sorted({1, numba.config.NUMBA_NUM_THREADS})
    compiled = {}
    for nt in thread_counts:
        numba.set_num_threads(nt)
        compiled[str(nt)] = {
            name: time_calls(run, 21, setup=setup)
            for name, (setup, run) in stages(mesh.vertices, mesh.faces).items()
        }
    numba.set_num_threads(max(thread_counts))
    speedup = {
        str(nt): {
            name: python[name]["median_s"] / compiled[str(nt)][name]["median_s"] for name in python
        }
        for nt in thread_counts
    }
    for name in python:
        print(
            f"{name:30s} python {python[name]['median_s']:8.3f} s  compiled (1 thread) "
            f"{ms(compiled['1'][name]['median_s']):>6s} ms  speed-up {speedup['1'][name]:7.0f}x"
        )
    result = {
        "mesh": args.mesh,
        "n_vertices": mesh.n_vertices,
        "python": python,
        "compiled": compiled,
        "speedup": speedup,
    }
    if args.out:
        write_json(args.out, result)
    return result


if __name__ == "__main__":
    main()
