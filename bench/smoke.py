"""Every benchmark once on tiny meshes: each script must run to its end (``run_all.py --smoke``).

The figures mean nothing at this size; this only keeps the scripts working. Every output goes
to a temporary folder, so nothing under ``bench/`` or ``docs/`` is rewritten. Benchmarks of
peer libraries that are not installed skip those peers, as they do in a real run.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


#: Each benchmark with tiny-mesh arguments; ``OUT`` is replaced by the temporary folder.
SMOKE = {
    "speed": "bench_speed.py --meshes torus-1k --repeats 1 --out OUT/s.json",
    "startup": "bench_startup.py --mesh sphere-1k --cached-runs 1 --out OUT/st.json",
    "memory": "bench_memory.py --meshes sphere-1k --out OUT/m.json",
    "reference": "bench_reference.py --mesh sphere-1k --python-repeats 1 --out OUT/r.json",
    "peers": "bench_peers.py --meshes torus-1k --out OUT/p.json",
    "threads": "bench_threads.py --budget 0.05 --busy 0 --out OUT/t.json",
    "write": "bench_write.py --case torus-1k --repeats 1 --out OUT/w.json",
    "batch": "bench_batch.py --files 3 --vertices 1000 --workers 1 --out OUT/b.json",
    "chunked": "bench_chunked.py --vertices 4000 --chunks 2 --workers 1 --out OUT/c.json",
    "extensions": "bench_extensions.py --sizes 1k --repeats 1 --out OUT/e.json",
    "accuracy": "accuracy.py --quick --repeats 1 --md OUT/a.md --out OUT/a.json",
    "compat": "compat_differences.py",
    "like": "bench_like.py --smoke --out OUT/l.json",
    "remesh": "bench_remesh.py --smoke --out OUT/rm.json",
}


def main(argv=None) -> int:
    """Run every benchmark on tiny meshes; return 1 if any of them failed."""
    env = {
        **os.environ,
        "PYTHONPATH": str(HERE.parent) + os.pathsep + os.environ.get("PYTHONPATH", ""),
    }
    failed = []
    with tempfile.TemporaryDirectory(prefix="meshcurv-bench-smoke-") as out:
        for name, line in SMOKE.items():
            argv_ = line.replace("OUT", out).split()
            t0 = time.perf_counter()
            proc = subprocess.run(
                [sys.executable, *argv_], cwd=HERE, env=env, capture_output=True, text=True,
                timeout=600,
            )  # fmt: skip
            status = "ok" if proc.returncode == 0 else f"FAILED (exit {proc.returncode})"
            print(
                f"bench smoke: {name:<11} {status}  {time.perf_counter() - t0:6.1f} s", flush=True
            )
            if proc.returncode:
                failed.append(name)
                print(proc.stdout[-2000:], proc.stderr[-4000:], sep="\n", file=sys.stderr)
    print(f"bench smoke: {len(SMOKE) - len(failed)} of {len(SMOKE)} benchmarks ran to the end")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
