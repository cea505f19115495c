"""Run every meshcurv benchmark, print the tables, write JSON and a Markdown report.

    python bench/run_all.py --out bench/results/latest.json --markdown report.md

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
import bench_threads
import report as figures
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
    "end_to_end_1M_1thread_s": 0.35,
    "end_to_end_1M_all_threads_s": 0.20,
    "vtk_over_meshcurv": 1.8,
    "cpp_over_meshcurv": 12.0,
    "threads_busy_default_over_one": 2.0,
    "shuffled_reordered_over_ordered": 1.5,
    "cold_start_s": 10.0,
    "cached_start_s": 1.0,
    "memory_ratio": 2.5,
}


def _stage(speed, mesh, stage, threads, key="median_s"):
    for case in speed["cases"]:
        if case["mesh"] == mesh and stage in case["stages"]:
            return case["stages"][stage][str(threads)][key]
    return None


def evaluate(results: dict) -> list[dict]:
    """Each figure of the speed goals: measured (median, and best where useful), limit, met."""
    speed = results["speed"]
    all_threads = max(speed["thread_counts"])
    rows = []

    def add(target, value, limit, better, best=None, note=""):
        ok = None if value is None else (value <= limit if better == "lower" else value >= limit)
        rows.append(
            {"target": target, "value": value, "best": best, "limit": limit, "met": ok,
             "better": better, "note": note}
        )  # fmt: skip

    for stage, label in (("end to end", "default call"), ('end to end, estimator="lsq"', "lsq")):
        for threads, limit in ((1, "end_to_end_1M_1thread_s"), (all_threads, None)):
            value = _stage(speed, "torus-1M", stage, threads)
            if value is None:
                continue
            add(
                f"torus-1M, everything ({label}), warm, {threads} thread(s) (s)",
                value,
                TARGETS[limit or "end_to_end_1M_all_threads_s"],
                "lower",
                best=_stage(speed, "torus-1M", stage, threads, "min_s"),
            )
    ordered = _stage(speed, "torus-1M", "end to end", 1)
    reordered = _stage(speed, "torus-shuffled-1M", "end to end, reorder + call", 1)
    shuffled = _stage(speed, "torus-shuffled-1M", "end to end", 1)
    if ordered and reordered:
        add(
            "shuffled 1M torus with meshcurv.reorder / ordered (1 thread)",
            reordered / ordered,
            TARGETS["shuffled_reordered_over_ordered"],
            "lower",
            note=f"without reorder: {shuffled / ordered:.2f}" if shuffled else "",
        )
    if "threads" in results:
        t = results["threads"]
        for busy, run in t["runs"].items():
            worst = max(run[k]["default_over_one"] for k in run if isinstance(run[k], dict))
            add(
                f"default threads / 1 thread, {busy} busy process(es), worst of 256 / 3.5k / 100k",
                worst,
                TARGETS["threads_busy_default_over_one"],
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
            ours = case["meshcurv"]["everything"]["threads"]["1"]["median_s"]
            vtk = case["peers"].get("vtk", {}).get("K + H", {})
            if "time" in vtk:
                add(
                    f"{case['mesh']}: VTK K + H / meshcurv everything (1 thread, same run)",
                    vtk["time"]["median_s"] / ours,
                    TARGETS["vtk_over_meshcurv"],
                    "higher",
                )
            add(
                f"{case['mesh']}: C++ reference (4.3 s, not run here) / meshcurv everything",
                CPP["end_to_end_1M_s"] / ours,
                TARGETS["cpp_over_meshcurv"],
                "higher",
                note="no C++ build of the reference module on this machine: its figure from "
                "an earlier measurement on this kind of machine",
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
    parser.add_argument("--out", help="JSON output path (required unless --smoke)")
    parser.add_argument(
        "--smoke", action="store_true",
        help="run every benchmark once on tiny meshes, writing nothing here (bench/smoke.py)",
    )  # fmt: skip
    parser.add_argument("--markdown", help="also write the Markdown report here")
    parser.add_argument("--quick", action="store_true", help="10k and 100k meshes only")
    parser.add_argument("--meshes", nargs="+", help="speed meshes (default: bench_speed's)")
    parser.add_argument("--peer-meshes", nargs="+", help="peer meshes (default: bench_peers')")
    parser.add_argument("--repeats", type=int, help="calls per stage in the speed phase")
    parser.add_argument("--stages", nargs="+", help="speed stages to time (default: all)")
    parser.add_argument(
        "--skip", nargs="*", default=[], choices=["startup", "reference", "memory", "peers"]
    )
    args = parser.parse_args(argv)
    if args.smoke:
        import smoke

        sys.exit(smoke.main())
    if not args.out:
        parser.error("--out is required (or --smoke)")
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
    speed_meshes = args.meshes or speed_meshes
    peer_meshes = args.peer_meshes or peer_meshes
    print("== speed", flush=True)
    argv_speed = ["--meshes", *speed_meshes] if speed_meshes else []
    if args.quick or args.repeats:
        argv_speed += ["--repeats", str(args.repeats or 5)]
    if args.stages:
        argv_speed += ["--stages", *args.stages]
    results["speed"] = bench_speed.main(argv_speed)
    if "threads" not in args.skip:
        print("== threads with busy competitors", flush=True)
        results["threads"] = bench_threads.main(["--budget", "1" if args.quick else "3"])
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
    figures.write(results, figures.FIGURES)
    print(f"wrote {args.out}" + (f" and {args.markdown}" if args.markdown else ""), file=sys.stderr)
    return results


if __name__ == "__main__":
    main()
