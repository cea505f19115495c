"""Time of writing every field of a result with ``write_fields``, per format, and file sizes.

For CSV the shortest round-tripping text (Python's ``repr`` of each double, what
``write_fields`` writes) is timed against ``numpy.savetxt`` with ``%.17g`` (17 significant digits,
which also round-trips but writes ``-0.037830000000000003`` for ``-0.03783``) on the same columns,
in alternation, in the same process. Reported: median wall and CPU time of each, the median of
the pairwise wall-time ratios, and the bytes written (CPU time is the steadier figure on a shared
machine). Run ``python bench/bench_write.py [--case torus-1M] [--repeats 3] [--out f.json]``.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
from common import machine_info, make_case, write_json

from meshcurv import compute_curvatures
from meshcurv.io import write_fields
from meshcurv.io.write import _columns


def _savetxt_17g(path: Path, V: np.ndarray, columns: dict) -> None:
    """CSV as ``numpy.savetxt`` with 17 significant digits (the same rows and header)."""
    names = ["vertex", "x", "y", "z", *columns]
    cols = [np.arange(V.shape[0]), V[:, 0], V[:, 1], V[:, 2], *columns.values()]
    fmts = ["%d" if c.dtype.kind in "biu" else "%.17g" for c in cols]
    table = np.column_stack([c.astype(np.float64) for c in cols])
    with open(path, "w", newline="") as fh:
        np.savetxt(fh, table, fmt=fmts, delimiter=",", header=",".join(names), comments="")


def _time(fn, repeats: int, cpu: list | None = None) -> list[float]:
    """Wall times of ``repeats`` calls; their process CPU times are appended to ``cpu``."""
    out = []
    for _ in range(repeats):
        c0 = time.process_time()
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
        if cpu is not None:
            cpu.append(time.process_time() - c0)
    return out


def main() -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default="torus-1M", help="benchmark mesh (default torus-1M)")
    parser.add_argument("--repeats", type=int, default=3, help="timed writes per format")
    parser.add_argument("--out", help="write the results as JSON to this path")
    args = parser.parse_args()
    mesh = make_case(args.case)
    V, F = mesh.vertices, mesh.faces
    c = compute_curvatures(V, F)
    results: dict = {"machine": machine_info(), "case": args.case, "n_vertices": len(V)}
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        csv_new, csv_old = folder / "new.csv", folder / "old.csv"
        columns = _columns(
            {k: np.asarray(v) for k, v in c.as_dict().items() if v is not None}
        )  # the columns write_fields writes for c.as_dict()
        new_t, old_t, new_cpu, old_cpu = [], [], [], []
        for _ in range(args.repeats):  # alternate, so drift hits both alike
            new_t += _time(lambda: write_fields(csv_new, V, F, c.as_dict()), 1, new_cpu)
            old_t += _time(lambda: _savetxt_17g(csv_old, V, columns), 1, old_cpu)
        results["csv"] = {
            "columns": 4 + len(columns),
            "shortest_repr_median_s": float(np.median(new_t)),
            "savetxt_17g_median_s": float(np.median(old_t)),
            "ratio_repr_over_savetxt": float(np.median(np.array(new_t) / np.array(old_t))),
            "shortest_repr_median_cpu_s": float(np.median(new_cpu)),
            "savetxt_17g_median_cpu_s": float(np.median(old_cpu)),
            "shortest_repr_bytes": csv_new.stat().st_size,
            "savetxt_17g_bytes": csv_old.stat().st_size,
            "all_s": {"shortest_repr": new_t, "savetxt_17g": old_t},
        }
        for fmt in ("vtp", "ply", "vtu", "npz"):
            path = folder / f"c.{fmt}"
            try:
                t = _time(lambda p=path: write_fields(p, V, F, c), args.repeats)
            except ImportError as exc:  # meshio missing
                results[fmt] = {"skipped": str(exc)}
                continue
            results[fmt] = {"median_s": float(np.median(t)), "bytes": path.stat().st_size}
    for key, value in results.items():
        if key != "machine":
            print(f"{key:>10}: {value}")
    if args.out:
        write_json(args.out, results)
    return results


if __name__ == "__main__":
    main()
