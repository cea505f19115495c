"""The figures table of the performance docs, rendered from the bench's own JSON.

    python bench/report.py                      # bench/results/latest.json -> bench/figures.md

writes ``bench/figures.md`` (``docs/performance.md`` includes it), so the figures in the
docs are always those of the last ``bench/run_all.py`` run; ``run_all.py`` calls :func:`write`
itself. Nothing here measures anything.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parent
RESULTS = BENCH / "results"
FIGURES = BENCH / "figures.md"


def _fmt(value) -> str:
    if value is None:
        return "–"
    if isinstance(value, float):
        return f"{value:.3g}"
    return str(value)


def render(results: dict) -> str:
    """Markdown: machine line, then one row per figure (measured median and best)."""
    m = results["machine"]
    load = ", ".join(f"{x:.1f}" for x in m.get("load_average", []))
    end = ", ".join(f"{x:.1f}" for x in m.get("load_average_end", []))
    lines = [
        f"Measured on {m['cpu']}, {m['nproc']} cores, {m['date']}, commit "
        f"`{m['git']['commit'][:10]}`; load average {load} at the start"
        + (f" and {end} at the end" if end else "")
        + " (a shared machine: medians of repeated calls; ratios from the same run).",
        "",
        "| figure | median | best |",
        "|---|---|---|",
    ]
    for row in results.get("targets", []):
        lines.append(f"| {row['target']} | {_fmt(row['value'])} | {_fmt(row['best'])} |")
    speed = results.get("speed", {})
    cases = {c["mesh"]: c for c in speed.get("cases", [])}
    case = cases.get("torus-1M") or (speed.get("cases") or [None])[-1]
    if case:
        counts = [str(t) for t in speed["thread_counts"]]
        lines += [
            "",
            f"Where the time goes: {case['mesh']} ({case['n_vertices']:,} vertices), warm, "
            "median ms per stage (the per-stage rows are the staged path; the call runs the "
            "fused pass instead of face geometry to H and flags):",
            "",
            "| stage | " + " | ".join(f"{t} thread(s)" for t in counts) + " |",
            "|---|" + "---|" * len(counts),
        ]
        for stage, per in case["stages"].items():
            lines.append(
                f"| {stage} | " + " | ".join(f"{per[t]['median_s'] * 1e3:.0f}" for t in counts)
                + " |"
            )  # fmt: skip
    threads = results.get("threads")
    if threads:
        lines += [
            "",
            f"Default threads ({threads['default_threads']}) against one thread, with busy "
            "processes competing for the cores (median ms):",
            "",
            "| busy processes | vertices | default | 1 thread | ratio |",
            "|---|---|---|---|---|",
        ]
        for busy, run in threads["runs"].items():
            for x in run.values():
                if isinstance(x, dict):
                    lines.append(
                        f"| {busy} | {x['n_vertices']:,} | {x['default_median_s'] * 1e3:.2f} | "
                        f"{x['one_thread_median_s'] * 1e3:.2f} | {x['default_over_one']:.2f} |"
                    )
    return "\n".join(lines) + "\n"


def write(results: dict, path) -> Path:
    """Render ``results`` into ``path`` (Markdown) and return it."""
    path = Path(path)
    path.write_text(render(results))
    return path


def main(argv=None) -> str:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", nargs="?", default=str(RESULTS / "latest.json"))
    parser.add_argument("--out", default=str(FIGURES))
    args = parser.parse_args(argv)
    results = json.loads(Path(args.results).read_text())
    text = render(results)
    write(results, args.out)
    sys.stdout.write(text)
    return text


if __name__ == "__main__":
    main()
