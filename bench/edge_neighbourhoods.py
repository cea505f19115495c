"""Default neighbourhoods of the edge tensors: the former k-ring rule against the ball rule.

Run from the repository root::

    PYTHONPATH=$PWD python bench/edge_neighbourhoods.py              # up to 204,800 vertices
    PYTHONPATH=$PWD python bench/edge_neighbourhoods.py --levels 3   # up to 51,200

Prints the Markdown table of ``docs/accuracy.md`` (section "Default neighbourhoods of the edge
tensors") and the time of both defaults on the 100k-vertex torus (448 x 224). Errors as in
``bench/accuracy.py`` (:func:`accuracy.rel_errors`): RMS of ``k1 - k1_exact`` and
``k2 - k2_exact`` over the interior vertices over the RMS curvature. Times: medians of three
calls on one thread, compilation excluded; the machine may be shared, so compare the two
numbers of one run only.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numba
import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "bench"))
sys.path.insert(0, str(REPO))

from accuracy import fmt, rel_errors  # noqa: E402

import meshcurv  # noqa: E402
from meshcurv.estimators import default_neighbourhood  # noqa: E402
from meshcurv.reference.meshes import ellipsoid, torus  # noqa: E402

#: (n_major, n_minor) of the tori per level; the ellipsoid has icosphere subdivision 4 + level
GRIDS = [(80, 40), (160, 80), (320, 160), (640, 320)]
ESTIMATORS = ("normal_cycle", "edge_tensor")


def former_rings(n: int) -> int:
    """The former default: the k-ring with ``k = max(2, ceil(n^(1/4) / 4.5))``."""
    return max(2, math.ceil(n**0.25 / 4.5))


def meshes(level: int):
    nm, nn = GRIDS[level]
    return [
        ("regular torus", torus(nm, nn)),
        ("alternating-diagonal torus", torus(nm, nn, diagonal="alternate")),
        ("jittered torus (30%)", torus(nm, nn, jitter=0.3, seed=1)),
        ("ellipsoid (3, 2, 1)", ellipsoid(4 + level)),
    ]


def errors(mesh, estimator, **options):
    c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, estimator=estimator, **options)
    return rel_errors(mesh, c.k1, c.k2)


def new_label(n: int, h: float) -> str:
    rings, radius = default_neighbourhood("normal_cycle", n, h)
    return f"{rings} rings" if radius is None else f"ball {radius / h:.1f} h"


def table(levels: int) -> list[str]:
    lines = [
        "| surface | vertices | estimator | former default | k1 | k2 | new default | k1 | k2 |",
        "|---|---:|---|---|---:|---:|---|---:|---:|",
    ]
    for level in range(levels):
        for surface, mesh in meshes(level):
            n = mesh.n_vertices
            h = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, principal=False)
            h = h.mean_edge_length
            for estimator in ESTIMATORS:
                old = errors(mesh, estimator, rings=former_rings(n))
                new = errors(mesh, estimator)
                lines.append(
                    f"| {surface} | {n} | `{estimator}` | {former_rings(n)} rings "
                    f"| {fmt(old[0])} | {fmt(old[1])} | {new_label(n, h)} "
                    f"| {fmt(new[0])} | {fmt(new[1])} |"
                )
            print(lines[-1], file=sys.stderr, flush=True)
    return lines


def median_seconds(fn, repeats=3) -> float:
    fn()
    out = []
    for _ in range(repeats):
        t0 = time.process_time()
        fn()
        out.append(time.process_time() - t0)
    return float(np.median(out))


def timing() -> list[str]:
    mesh = torus(448, 224, jitter=0.3, seed=1)
    n = mesh.n_vertices
    lines = [
        "",
        "| call, 100k-vertex jittered torus (448 x 224), 1 thread | CPU time |",
        "|---|---:|",
    ]
    calls = {"`jet` default (3 rings)": dict(estimator="jet")}
    for estimator in ESTIMATORS:
        calls[f"`{estimator}`, former default ({former_rings(n)} rings)"] = dict(
            estimator=estimator, rings=former_rings(n)
        )
        calls[f"`{estimator}`, new default"] = dict(estimator=estimator)
    for name, options in calls.items():
        seconds = median_seconds(
            lambda o=options: meshcurv.compute_curvatures(mesh.vertices, mesh.faces, **o)
        )
        lines.append(f"| {name} | {seconds * 1e3:.0f} ms |")
    return lines


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", type=int, default=4, help="sizes: 3.2k x 4^level, up to 4")
    parser.add_argument("--no-timing", action="store_true")
    args = parser.parse_args(argv)
    numba.set_num_threads(1)
    lines = table(min(args.levels, len(GRIDS)))
    if not args.no_timing:
        lines += timing()
    print("\n".join(lines))


if __name__ == "__main__":
    main()
