"""Run every meshcurv benchmark, print the tables, write JSON and a Markdown report.

    python bench/run_all.py --out bench/results/latest.json --markdown bench/results.md

runs, in this order: start-up (fresh processes, cold and cached Numba cache), the plain-Python
reference (``NUMBA_DISABLE_JIT=1``), the speed of every stage with 1 thread and all threads,
peak memory at 1M vertices (fresh processes) and the peer libraries that are installed. It
takes about ten minutes on a 2-core machine; ``--quick`` (10k and 100k meshes only, fewer
repeats) takes about one. The JSON holds every measurement with the machine description,
package versions and the git commit; the Markdown report is what ``bench/results.md`` holds.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import bench_memory
import bench_peers
import bench_reference
import bench_speed
import bench_startup
from common import machine_info, markdown_table, ms, write_json

#: The C++ reference module (-O3) and the peers on this kind of 2-core machine, from the issue.
CPP = {
    "end_to_end_1M_s": 4.3,
    "adjacency_and_attributes_1M_s": 3.9,
    "curvature_loop_1M_s": 0.34,
    "end_to_end_100k_s": 0.36,
    "igl_principal_100k_s": 0.8,
    "vtk_per_quantity_100k_s": 0.05,
}

TARGETS = {
    "end_to_end_1M_1thread_s": 0.45,
    "thread_speedup_per_vertex": 1.6,
    "cached_start_s": 2.0,
    "cold_start_s": 30.0,
    "memory_ratio": 3.0,
    "scaling_1M_over_100k": 12.0,
}


def _stage(speed, mesh, stage, threads, key="median_s"):
    for case in speed["cases"]:
        if case["mesh"] == mesh:
            return case["stages"][stage][str(threads)][key]
    return None


def evaluate(results: dict) -> list[dict]:
    """Each target: the measured value, the limit, met or not (with the best-of figure)."""
    speed = results["speed"]
    all_threads = max(speed["thread_counts"])
    meshes = [c["mesh"] for c in speed["cases"]]
    rows = []

    def add(target, value, limit, better, best=None, note=""):
        ok = None if value is None else (value <= limit if better == "lower" else value >= limit)
        rows.append(
            {
                "target": target,
                "value": value,
                "best": best,
                "limit": limit,
                "met": ok,
                "note": note,
            }
        )

    for mesh in ("sphere-1M", "torus-1M"):
        if mesh in meshes:
            best = _stage(speed, mesh, "end to end", 1, "min_s")
            note = "speed phase (thread counts alternating)"
            for case in results.get("peers", {}).get("cases", []):
                if case["mesh"] == mesh:
                    again = case["meshcurv"]["everything"]["threads"]["1"]
                    best = min(best, again["min_s"])
                    note += f"; peers phase: median {again['median_s']:.3f} s"
            add(
                f"{mesh}: everything, warm, 1 thread (s)",
                _stage(speed, mesh, "end to end", 1),
                TARGETS["end_to_end_1M_1thread_s"],
                "lower",
                best=best,
                note=note,
            )
    for mesh in meshes:
        if mesh.endswith("1M") or (mesh.endswith("100k") and "sphere-1M" not in meshes):
            one = bench_speed.per_vertex_sum(
                next(c for c in speed["cases"] if c["mesh"] == mesh), "1"
            )
            many = bench_speed.per_vertex_sum(
                next(c for c in speed["cases"] if c["mesh"] == mesh), str(all_threads)
            )
            one_b = bench_speed.per_vertex_sum(
                next(c for c in speed["cases"] if c["mesh"] == mesh), "1", "min_s"
            )
            many_b = bench_speed.per_vertex_sum(
                next(c for c in speed["cases"] if c["mesh"] == mesh), str(all_threads), "min_s"
            )
            add(
                f"{mesh}: per-vertex stages, 1 thread / {all_threads} threads",
                one / many,
                TARGETS["thread_speedup_per_vertex"],
                "higher",
                best=one_b / many_b,
            )
    for kind in ("sphere", "torus"):
        if f"{kind}-1M" in meshes and f"{kind}-100k" in meshes:
            a = _stage(speed, f"{kind}-1M", "end to end", 1)
            b = _stage(speed, f"{kind}-100k", "end to end", 1)
            add(
                f"{kind}: end to end 1M / 100k (1 thread)",
                a / b,
                TARGETS["scaling_1M_over_100k"],
                "lower",
            )
    if "startup" in results:
        s = results["startup"]
        add(
            "fresh process, cached: import + first call, 10k (s)",
            s["cached"]["import_plus_first_call_s"],
            TARGETS["cached_start_s"],
            "lower",
            best=s["cached_best"]["import_plus_first_call_s"],
        )
        add(
            "fresh process, cold cache: import + first call, 10k (s)",
            s["cold"]["import_plus_first_call_s"],
            TARGETS["cold_start_s"],
            "lower",
        )
    if "memory" in results:
        for case in results["memory"]["cases"]:
            add(
                f"{case['mesh']}: peak memory / (input + output)",
                case["ratio"],
                TARGETS["memory_ratio"],
                "lower",
            )
    if "peers" in results:
        for case in results["peers"]["cases"]:
            if not case["mesh"].endswith("1M"):
                continue
            best_peer, best_time = None, None
            for peer, methods in case["peers"].items():
                entry = methods.get("K + H")
                if entry and "time" in entry:
                    if best_time is None or entry["time"]["median_s"] < best_time:
                        best_peer, best_time = peer, entry["time"]["median_s"]
            ours = case["meshcurv"]["everything"]["threads"]["1"]["median_s"]
            if best_time is not None:
                add(
                    f"{case['mesh']}: fastest peer's K + H / meshcurv everything (1 thread)",
                    best_time / ours,
                    1.0,
                    "higher",
                    note=f"fastest peer: {best_peer}",
                )
    return rows


def report(results: dict) -> str:
    """The Markdown report (bench/results.md)."""
    m = results["machine"]
    lines = [
        "# meshcurv benchmark results",
        "",
        f"Machine: {m['cpu']}, {m['nproc']} cores (`nproc`), {m['memory_gb']} GB; "
        f"{m['platform']}; Python {m['python']}, NumPy {m['numpy']}, Numba {m['numba']}, "
        f"SciPy {m['scipy']}. Commit `{m['git']['commit'][:10]}`"
        f"{' (with uncommitted changes)' if m['git']['dirty'] else ''}, {m['date']}. Load "
        f"average at the start {', '.join(f'{x:.1f}' for x in m['load_average'])} "
        "(the machine is shared: medians, and best-of figures where noted).",
        "",
        "Command: `python bench/run_all.py --out bench/results/latest.json --markdown "
        "bench/results.md`",
        "",
        "## Targets",
        "",
    ]
    rows = []
    for t in results["targets"]:
        value = "–" if t["value"] is None else f"{t['value']:.3g}"
        best = "" if t["best"] is None else f"{t['best']:.3g}"
        met = {True: "met", False: "**missed**", None: "–"}[t["met"]]
        rows.append([t["target"], value, best, t["limit"], met, t["note"]])
    lines.append(
        markdown_table(["target", "measured (median)", "best of", "limit", "", "note"], rows)
    )
    speed = results["speed"]
    threads = speed["thread_counts"]
    lines += ["", "## Speed, per stage (median ms, warm)", ""]
    lines.append(bench_speed.table(speed["cases"], threads))
    lines += ["", "Per-vertex stages (normals + areas, K, H, principal) and threads:", ""]
    rows = []
    for case in speed["cases"]:
        one = bench_speed.per_vertex_sum(case, "1")
        many = bench_speed.per_vertex_sum(case, str(max(threads)))
        e1 = case["stages"]["end to end"]["1"]["median_s"]
        en = case["stages"]["end to end"][str(max(threads))]["median_s"]
        rows.append(
            [case["mesh"], ms(one), ms(many), f"{one / many:.2f}", ms(e1), ms(en), f"{e1 / en:.2f}"]
        )
    lines.append(
        markdown_table(
            [
                "mesh",
                "per-vertex, 1 thr",
                f"per-vertex, {max(threads)} thr",
                "ratio",
                "end to end, 1 thr",
                f"end to end, {max(threads)} thr",
                "ratio",
            ],
            rows,
        )
    )
    cpp_rows = []
    for mesh, size in (("sphere-1M", "1M"), ("sphere-100k", "100k")):
        ours = _stage(speed, mesh, "end to end", 1)
        if ours:
            ref = CPP[f"end_to_end_{size}_s"]
            cpp_rows.append(
                [f"{mesh} end to end, 1 thread", f"{ref} s", ms(ours) + " ms", f"{ref / ours:.1f}x"]
            )
    ours = _stage(speed, "sphere-1M", "adjacency", 1)
    if ours:
        geom = _stage(speed, "sphere-1M", "face geometry", 1)
        cpp_rows.append(
            [
                "sphere-1M adjacency + face attributes",
                "3.9 s",
                ms(ours + geom) + " ms",
                f"{3.9 / (ours + geom):.1f}x",
            ]
        )
        pv = bench_speed.per_vertex_sum(
            next(c for c in speed["cases"] if c["mesh"] == "sphere-1M"), "1"
        )
        cpp_rows.append(
            [
                "sphere-1M curvature loop (per-vertex stages)",
                "0.34 s",
                ms(pv) + " ms",
                f"{0.34 / pv:.1f}x",
            ]
        )
    if cpp_rows:
        lines += ["", "## Against the C++ reference module (-O3, same kind of machine)", ""]
        lines.append(markdown_table(["", "C++", "meshcurv", "C++ / meshcurv"], cpp_rows))
    if "startup" in results:
        s = results["startup"]
        lines += ["", f"## Start-up (fresh process, {s['mesh']}, {s['n_vertices']:,} vertices)", ""]
        rows = []
        for label, key in (
            ("cold (empty Numba cache)", "cold"),
            ("cached (median)", "cached"),
            ("cached (best)", "cached_best"),
        ):
            r = s[key]
            rows.append(
                [
                    label,
                    f"{r['import_s']:.2f}",
                    f"{r['first_call_s']:.2f}",
                    f"{r['import_plus_first_call_s']:.2f}",
                    f"{r['process_wall_s']:.2f}",
                ]
            )
        lines.append(
            markdown_table(
                ["", "import s", "first call s", "import + first call s", "whole process s"], rows
            )
        )
    if "memory" in results:
        lines += ["", "## Peak memory of compute_curvatures (fresh process)", ""]
        rows = []
        mb = 2**20
        for c in results["memory"]["cases"]:
            rows.append(
                [
                    c["mesh"],
                    f"{c['baseline_rss'] / mb:.0f}",
                    f"{c['input_bytes'] / mb:.0f}",
                    f"{c['output_bytes'] / mb:.0f}",
                    f"{c['peak_over_baseline'] / mb:.0f}",
                    f"{c['working_set'] / mb:.0f}",
                    f"{c['ratio']:.2f}",
                    f"{c['first_call_s']:.2f}",
                ]
            )
        lines.append(
            markdown_table(
                [
                    "mesh",
                    "baseline MB (Python + Numba + meshcurv)",
                    "input MB",
                    "output MB",
                    "peak over baseline MB",
                    "temporaries MB",
                    "peak / (input + output)",
                    "that call, s (first in the process)",
                ],
                rows,
            )
        )
    if "reference" in results:
        r = results["reference"]
        lines += [
            "",
            "## Against the plain-Python reference "
            f"(NUMBA_DISABLE_JIT=1, {r['mesh']}, {r['n_vertices']:,} vertices)",
            "",
        ]
        rows = []
        top = str(max(int(k) for k in r["compiled"]))
        for stage, py in r["python"].items():
            rows.append(
                [
                    stage,
                    f"{py['median_s']:.3f}",
                    ms(r["compiled"]["1"][stage]["median_s"]),
                    f"{r['speedup']['1'][stage]:.0f}x",
                    f"{r['speedup'][top][stage]:.0f}x",
                ]
            )
        lines.append(
            markdown_table(
                [
                    "stage",
                    "Python s",
                    "compiled ms (1 thr)",
                    "speed-up 1 thr",
                    f"speed-up {top} thr",
                ],
                rows,
            )
        )
    if "peers" in results:
        p = results["peers"]
        versions = ", ".join(f"{k} {v}" for k, v in p["versions"].items() if v)
        lines += ["", "## Against peers (same meshes, same run)", "", f"Versions: {versions}."]
        for peer, why in p["missing"].items():
            lines.append(f"{peer}: {why}.")
        lines += [
            "",
            "Times are medians; ratios are peer time / meshcurv time for the same work (> 1: "
            "meshcurv faster); RMS errors are relative to the RMS of the analytic values. "
            "Conversions of each peer's output: see `bench/bench_peers.py`.",
            "",
        ]
        lines.append(bench_peers.table(p["cases"]))
    return "\n".join(lines) + "\n"


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="JSON output path")
    parser.add_argument("--markdown", help="also write the Markdown report here")
    parser.add_argument("--quick", action="store_true", help="10k and 100k meshes only")
    parser.add_argument(
        "--skip", nargs="*", default=[], choices=["startup", "reference", "memory", "peers"]
    )
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    results = {"machine": machine_info()}
    if args.quick:
        speed_meshes = [
            "sphere-10k",
            "sphere-100k",
            "torus-10k",
            "torus-100k",
            "torus-shuffled-100k",
        ]
        peer_meshes = ["sphere-10k", "torus-100k"]
        memory_meshes = ["torus-100k"]
    else:
        speed_meshes = None  # the defaults of bench_speed
        peer_meshes = None
        memory_meshes = None
    if "startup" not in args.skip:
        print("== start-up", flush=True)
        results["startup"] = bench_startup.main(["--cached-runs", "3" if args.quick else "5"])
    if "reference" not in args.skip:
        print("== plain-Python reference", flush=True)
        results["reference"] = bench_reference.main([])
    print("== speed", flush=True)
    argv_speed = ["--meshes", *speed_meshes] if speed_meshes else []
    if args.quick:
        argv_speed += ["--repeats", "5"]
    results["speed"] = bench_speed.main(argv_speed)
    if "memory" not in args.skip:
        print("== memory", flush=True)
        results["memory"] = bench_memory.main(["--meshes", *memory_meshes] if memory_meshes else [])
    if "peers" not in args.skip:
        print("== peers", flush=True)
        results["peers"] = bench_peers.main(["--meshes", *peer_meshes] if peer_meshes else [])
    results["targets"] = evaluate(results)
    results["cpp_reference"] = CPP
    results["target_limits"] = TARGETS
    results["machine"]["load_average_end"] = list(__import__("os").getloadavg())
    results["elapsed_s"] = time.perf_counter() - t0
    write_json(args.out, results)
    text = report(results)
    print(text)
    if args.markdown:
        Path(args.markdown).write_text(text)
    print(f"wrote {args.out}" + (f" and {args.markdown}" if args.markdown else ""), file=sys.stderr)
    return results


if __name__ == "__main__":
    main()
