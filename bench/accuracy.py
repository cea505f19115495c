"""Accuracy of every principal-curvature estimator, side by side with libigl -> docs/accuracy.md.

Run from the repository root::

    PYTHONPATH=$PWD python bench/accuracy.py            # tables + 100k comparisons (minutes)
    PYTHONPATH=$PWD python bench/accuracy.py --quick    # the small-mesh tables only

Writes ``docs/accuracy.md`` (``--md``) and ``bench/accuracy.json`` (``--out``) and prints the
Markdown. Errors: RMS of ``k1 - k1_exact`` and ``k2 - k2_exact`` over the interior vertices,
divided by the RMS curvature ``sqrt(mean(k1^2 + k2^2) / 2)``; ``normal_covariance`` is compared
with the exact magnitudes ``|k|``. libigl (``igl.principal_curvature``, a quadric over a k-ring)
is measured in the same process when it is installed. Times: medians of interleaved repeated
calls on one thread (``numba.set_num_threads(1)``; libigl is single-threaded), compilation
excluded; the machine may be shared, so compare ratios within one run.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numba
import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "bench"))
sys.path.insert(0, str(REPO))

from common import machine_info, write_json  # noqa: E402

import meshcurv  # noqa: E402
from meshcurv.estimators import ESTIMATORS, default_neighbourhood  # noqa: E402
from meshcurv.reference.meshes import ellipsoid, height_field, icosphere, torus  # noqa: E402

try:
    import igl
except ImportError:  # libigl is optional: its rows are left out
    igl = None


def surfaces():
    """(label, coarse, fine) for every mesh type of the table."""
    return [
        ("regular torus", torus(48, 24), torus(96, 48)),
        ("alternating-diagonal torus", torus(48, 24, diagonal="alternate"),
         torus(96, 48, diagonal="alternate")),
        ("jittered torus (30%)", torus(48, 24, jitter=0.3, seed=1),
         torus(96, 48, jitter=0.3, seed=1)),
        ("icosphere", icosphere(3), icosphere(4)),
        ("ellipsoid (3, 2, 1)", ellipsoid(3), ellipsoid(4)),
        ("jittered saddle", height_field("saddle", 21, jitter=0.3),
         height_field("saddle", 41, jitter=0.3)),
        ("noisy torus (1% h)", noisy(torus(48, 24)), noisy(torus(96, 48))),
    ]  # fmt: skip


def noisy(mesh, level=0.01, seed=7):
    """The mesh with every vertex moved along its normal by ``level * h * N(0, 1)``."""
    c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, principal=False)
    z = np.random.default_rng(seed).standard_normal(mesh.n_vertices)
    V = mesh.vertices + (level * c.mean_edge_length * z)[:, None] * c.normals
    return replace(mesh, vertices=V)


def rel_errors(mesh, k1, k2, unsigned=False):
    a1, a2 = mesh.k1, mesh.k2
    if unsigned:
        big = np.abs(a1) >= np.abs(a2)
        a1 = np.where(big, np.abs(mesh.k1), np.abs(mesh.k2))
        a2 = np.where(big, np.abs(mesh.k2), np.abs(mesh.k1))
    inside = mesh.interior
    scale = np.sqrt(np.mean(a1[inside] ** 2 + a2[inside] ** 2) / 2)
    e1 = np.sqrt(np.nanmean((k1 - a1)[inside] ** 2)) / scale
    e2 = np.sqrt(np.nanmean((k2 - a2)[inside] ** 2)) / scale
    return float(e1), float(e2)


def ours(estimator, **options):
    def run(mesh):
        c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, estimator=estimator, **options)
        return c.k1, c.k2

    return run


def libigl(radius):
    def run(mesh):
        _, _, pv1, pv2, _ = igl.principal_curvature(mesh.vertices, mesh.faces, radius)
        return pv1, pv2

    return run


def methods():
    out = []
    for name in ESTIMATORS:
        label = f"`{name}`" + (" (default)" if name == "jet" else "")
        out.append((label, ours(name), name == "normal_covariance"))
    if igl is not None:
        out.append(("libigl `principal_curvature(V, F, 2)`", libigl(2), False))
        out.append(("libigl `principal_curvature(V, F)` (5-ring)", libigl(5), False))
    return out


def fmt(x):
    """Four decimals; two significant digits below 0.001 (the default reaches 1e-5)."""
    if not np.isfinite(x):
        return "–"
    return f"{x:.4f}" if x >= 1e-3 or x == 0.0 else f"{x:.1e}"


def accuracy_table(results):
    head = [
        "| estimator | surface | vertices | k1 coarse | k2 coarse | vertices | k1 fine "
        "| k2 fine | fine / coarse |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    rows = []
    for label, surface, n0, (a1, a2), n1, (b1, b2) in results:
        ratio = np.hypot(b1, b2) / np.hypot(a1, a2)
        rows.append(
            f"| {label} | {surface} | {n0} | {fmt(a1)} | {fmt(a2)} | {n1} | {fmt(b1)} "
            f"| {fmt(b2)} | {ratio:.2f} |"
        )
    return head + rows


def run_tables():
    results = []
    meshes = surfaces()
    for label, run, unsigned in methods():
        for surface, coarse, fine in meshes:
            ea = rel_errors(coarse, *run(coarse), unsigned)
            eb = rel_errors(fine, *run(fine), unsigned)
            results.append((label, surface, coarse.n_vertices, ea, fine.n_vertices, eb))
    return results


def interleaved_medians(calls: dict, repeats: int) -> dict:
    """Median CPU seconds of each call, run round-robin ``repeats`` times (after a warm-up).

    CPU time (``time.process_time``) of single-threaded calls is what the call costs, whatever
    else the machine is doing; wall-clock medians are kept in ``WALL`` for the JSON.
    """
    for fn in calls.values():
        fn()
    cpu = {name: [] for name in calls}
    wall = {name: [] for name in calls}
    for _ in range(repeats):
        for name, fn in calls.items():
            w0, t0 = time.perf_counter(), time.process_time()
            fn()
            cpu[name].append(time.process_time() - t0)
            wall[name].append(time.perf_counter() - w0)
    WALL.update({name: float(np.median(t)) for name, t in wall.items()})
    return {name: float(np.median(t)) for name, t in cpu.items()}


#: Wall-clock medians of the last :func:`interleaved_medians` calls.
WALL: dict = {}


def big_comparisons(repeats: int):
    """100k tori: the default next to libigl, jittered and noisy; every neighbourhood path."""
    out = {}
    jit = torus(448, 224, jitter=0.3, seed=1)
    h = meshcurv.compute_curvatures(jit.vertices, jit.faces, principal=False).mean_edge_length
    configs = {
        "default (`jet`, 3 rings)": ours("jet"),
        "`quadric` (2 rings)": ours("quadric"),
        "`lsq` (one ring)": ours("lsq"),
        "`normal_cycle`, radius 3h": ours("normal_cycle", radius=3 * h),
    }
    if igl is not None:
        configs["libigl `principal_curvature(V, F, 2)`"] = libigl(2)
    out["jittered"] = measure(jit, configs, repeats)
    clean = torus(448, 224)
    noise = noisy(clean)
    configs = {
        "default (adapts to noise)": ours("jet"),
        "`rings=5`": ours("jet", rings=5),
        "`adapt_to_noise=False` (3 rings)": ours("jet", adapt_to_noise=False),
    }
    if igl is not None:
        configs["libigl `principal_curvature(V, F, 5)`"] = libigl(5)
        configs["libigl `principal_curvature(V, F, 2)`"] = libigl(2)
    out["noisy"] = measure(noise, configs, repeats)
    # every rings= and radius= path against the default call (and the one-ring lsq) at 100k
    paths = {"default (`jet`, 3 rings)": ours("jet"), "`lsq` one ring": ours("lsq")}
    for name in ESTIMATORS:  # every estimator's own default neighbourhood
        if name not in ("jet", "lsq"):
            paths[f"`{name}`, its default ({default_label(name, clean.n_vertices)})"] = ours(name)
    for name in ESTIMATORS:
        if name == "edge_tensor_literal":
            continue
        paths[f"`{name}`, rings=3"] = ours(name, rings=3)
        paths[f"`{name}`, rings=5"] = ours(name, rings=5)
        paths[f"`{name}`, radius=3h"] = ours(name, radius=3 * h)
    t = interleaved_medians({k: (lambda f=f: f(clean)) for k, f in paths.items()}, repeats)
    out["paths"] = t
    out["h"] = h
    return out


def default_label(name, n_vertices):
    """The default neighbourhood of an estimator on a mesh of ``n_vertices``, in words."""
    rings, radius = default_neighbourhood(name, n_vertices, 1.0)
    if radius is None:
        return f"{rings} rings"
    return f"radius {radius:.1f}h"


def measure(mesh, configs, repeats):
    rows = {}
    times = interleaved_medians({k: (lambda f=f: f(mesh)) for k, f in configs.items()}, repeats)
    for name, run in configs.items():
        rows[name] = {"errors": rel_errors(mesh, *run(mesh)), "seconds": times[name]}
    return rows


def big_tables(big):
    lines = []
    for key, title in (
        ("jittered", "100k-vertex torus (448 x 224), vertices jittered 30% of the spacing"),
        ("noisy", "100k-vertex torus (448 x 224), normal noise 1% of the mean edge length"),
    ):
        rows = big[key]
        ref = next((v["seconds"] for k, v in rows.items() if k.startswith("libigl")), None)
        lines += [
            "",
            f"### {title}",
            "",
            "| method | k1 RMS rel. | k2 RMS rel. | CPU time (1 thread) | libigl time / time |",
            "|---|---:|---:|---:|---:|",
        ]
        for name, r in rows.items():
            speed = f"{ref / r['seconds']:.1f}" if ref else "–"
            lines.append(
                f"| {name} | {fmt(r['errors'][0])} | {fmt(r['errors'][1])} "
                f"| {r['seconds'] * 1e3:.0f} ms | {speed} |"
            )
    t = big["paths"]
    base = t["default (`jet`, 3 rings)"]
    lsq = t["`lsq` one ring"]
    lines += [
        "",
        "### Neighbourhood paths, 100k-vertex torus (448 x 224), 1 thread",
        "",
        f"Whole `compute_curvatures` call; h = {big['h']:.4f} is the mean edge length.",
        "",
        "| call | time | / default call | / one-ring `lsq` call |",
        "|---|---:|---:|---:|",
    ]
    for name, s in t.items():
        lines.append(f"| {name} | {s * 1e3:.0f} ms | {s / base:.2f} | {s / lsq:.2f} |")
    return lines


NOISE_OPTIONS = [
    ("default (adapts to noise)", "jet", {}),
    ("`adapt_to_noise=False` (`jet`, 3 rings)", "jet", {"adapt_to_noise": False}),
    ("`rings=5`", "jet", {"rings": 5}),
    ("`rings=5, smooth_iterations=2`", "jet", {"rings": 5, "smooth_iterations": 2}),
    ("`rings=8`", "jet", {"rings": 8}),
    ("`quadric` (2 rings)", "quadric", {}),
    ("`lsq` (one ring)", "lsq", {}),
    ("`lsq`, `smooth_iterations=3`", "lsq", {"smooth_iterations": 3}),
    ("`normal_cycle`, radius 3h", "normal_cycle", {"radius": 3.0}),
]


def noise_table(levels=(0.0, 0.001, 0.01, 0.05)):
    """RMS of the k1 and k2 errors on an 18k-vertex torus for several noise levels and knobs."""
    base = torus(192, 96)
    h = meshcurv.compute_curvatures(base.vertices, base.faces, principal=False).mean_edge_length
    head = [
        "| knobs | " + " | ".join(f"noise {x:.1%}" for x in levels) + " |",
        "|---|" + "---:|" * len(levels),
    ]
    rows = []
    for label, estimator, options in NOISE_OPTIONS:
        if "radius" in options:
            options = {"radius": options["radius"] * h}
        cells = []
        for level in levels:
            mesh = noisy(base, level) if level else base
            k1, k2 = ours(estimator, **options)(mesh)
            cells.append(fmt(float(np.sqrt(np.mean(np.square(rel_errors(mesh, k1, k2)))))))
        rows.append(f"| {label} | " + " | ".join(cells) + " |")
    return head + rows


def noisy_scans_section():
    """The tables of ``bench/accuracy_noise.py`` from its last run (``accuracy_noise.json``)."""
    path = REPO / "bench" / "accuracy_noise.json"
    if not path.exists():
        return []
    import json

    from accuracy_noise import markdown

    data = json.loads(path.read_text())
    return [
        "",
        "## Noisy scans: the default against fixed choices and the peers",
        "",
        "From `bench/accuracy_noise.py` (its last run, `bench/accuracy_noise.json`; load average "
        f"{data.get('load', float('nan')):.2f} at its start). Torus R = 3, r = 1, noise along "
        "the normal as a fraction of the mean edge length h (seed 7); cells: the worse of the "
        "k1 and k2 RMS relative errors; bold: the default where it is the best of its row. "
        "pymeshlab's scale-dependent quadric: the best of scales 3h, 6h and 12h. Then the "
        "calibration of `k_error`, the pointwise K and H against the textbook ones on clean "
        "meshes, and one-thread medians at 100k vertices with 1% noise (and clean).",
        "",
        markdown(data["rows"], data["calibration"], data["kh"], data["times"]),
    ]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small meshes only")
    parser.add_argument("--noise", action="store_true", help="only print the noise table")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--md", default=str(REPO / "docs" / "accuracy.md"))
    parser.add_argument("--out", default=str(REPO / "bench" / "accuracy.json"))
    args = parser.parse_args(argv)
    numba.set_num_threads(1)
    if args.noise:
        print("\n".join(noise_table()))
        return
    results = run_tables()
    lines = [
        "# Accuracy of the principal-curvature estimators",
        "",
        "Generated by `bench/accuracy.py` (do not edit by hand). Every estimator with its "
        "default neighbourhood, no smoothing, through `compute_curvatures`; libigl 2.6 "
        "`principal_curvature` measured in the same process.",
        "",
        "* Default neighbourhoods: `jet` 3 rings, `quadric` 2 rings, `lsq` one ring; "
        "`normal_cycle` and `edge_tensor` the ball of radius 0.28 h n^(1/4) for n vertices, h "
        "the mean edge length, and the 2-ring below 2,604 vertices (2 rings on the coarse "
        "meshes of this table, a ball of 2.3 h on the fine tori); `edge_tensor_literal` the "
        "k-ring with k = max(2, ceil(n^(1/4) / 4.5)) (2 rings here); `normal_covariance` the "
        "ball of radius 0.25 h n^(1/4) (1.1 h to 2.1 h here). `rings=1` gives the one-ring of "
        "the edge tensors and the normal covariance.",
        "* **k1 / k2**: RMS error over the interior vertices divided by the RMS curvature "
        "`sqrt(mean(k1² + k2²) / 2)`. `normal_covariance` is compared with the magnitudes `|k|`.",
        "* **fine / coarse**: ratio of the combined errors at 4x the vertices (below 1: the "
        "estimate converges; 0.25 is second order, 0.125 third order).",
        "* Noisy torus: every vertex moved along its normal by 1% of the mean edge length "
        "times N(0, 1) (seed 7).",
        "* `edge_tensor_literal` is the curvature-theory article's formula as written; it does not "
        "estimate curvature (listed for teaching).",
        "",
    ]
    lines += accuracy_table(results)
    lines += [
        "",
        "## Noise",
        "",
        "Torus 192 x 96 (R = 3, r = 1, 18,432 vertices); every vertex moved along its normal "
        "by the noise level times the mean edge length h times N(0, 1) (seed 7). Cells: RMS "
        "of the k1 and k2 relative errors.",
        "",
    ]
    lines += noise_table()
    big = None
    if not args.quick:
        big = big_comparisons(args.repeats)
        lines += ["", "## Large meshes, side by side with libigl", ""]
        lines += [
            "Times are medians of the CPU time (`time.process_time`) of interleaved calls, all "
            "on one thread, on a shared 2-core machine (wall-clock times, inflated by the other "
            "processes, are in `bench/accuracy.json`); compare the ratios, measured in the same "
            "run."
        ]
        lines += big_tables(big)
    lines += noisy_scans_section()
    info = machine_info()
    lines += [
        "",
        f"Machine: {info.get('cpu', '?')}; numba {numba.__version__}; "
        f"libigl {'installed' if igl is not None else 'not installed'}.",
    ]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.md:
        Path(args.md).parent.mkdir(parents=True, exist_ok=True)
        Path(args.md).write_text(text, encoding="utf-8")
    if args.out:
        write_json(
            args.out,
            {
                "machine": info,
                "tables": [
                    {"method": r[0], "surface": r[1], "coarse": r[3], "fine": r[5]} for r in results
                ],
                "large": big,
                "wall_seconds": WALL,
            },
        )


if __name__ == "__main__":
    main()
