"""Geodesics, flow, feature lines, segmentation and multi-scale curvature at 100k and 1M vertices.

Rows (each timed in this process, in the same run as its peer):

geodesic heat
    ``HeatGeodesics(V, F)`` (both factorisations) plus one ``distance``, and ten distances from
    one factorised solver, against potpourri3d's ``MeshHeatMethodDistanceSolver`` (built, then
    ``compute_distance``). Accuracy of both: max and mean error against the great-circle
    distance, relative to ``pi r``.
geodesic ball
    ``geodesic_ball`` of radius 2 mean edge lengths (every vertex's ball), no peer.
flow
    one implicit mean-curvature-flow step (``implicit_step``: L, M of the current mesh, one
    sparse solve) against the same step written with libigl's ``cotmatrix`` and ``massmatrix``
    (Voronoi) and scipy's ``spsolve`` (libigl's own mean-curvature-flow tutorial does this).
features, segment, multiscale
    ``ridges`` (+ the quadric curvatures it needs, timed apart), ``by_shape_class`` and
    ``multiscale(scales=[0, 4])``; no peer has them.

Meshes: the geodesic spheres of ``bench/common.py`` (100,002 and 998,562 vertices), unit radius;
the feature row uses the same sphere scaled to an ellipsoid (3, 2, 1). Times are medians of
``--repeats`` calls (default 3; 1 at 1M). Run ``python bench/bench_extensions.py [--sizes 100k 1M]
[--out bench/extensions.json]``.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from common import geodesic_sphere, machine_info, time_calls, write_json

from meshcurv import compute_curvatures
from meshcurv.applications.features import ridges
from meshcurv.applications.flow import implicit_step
from meshcurv.applications.geodesic import HeatGeodesics, geodesic_ball
from meshcurv.applications.multiscale import multiscale
from meshcurv.applications.segment import by_shape_class

FREQUENCY = {"1k": 10, "10k": 32, "100k": 100, "1M": 316}


def _great_circle(V, src):
    u = V / np.linalg.norm(V, axis=1, keepdims=True)
    return np.arccos(np.clip(u @ u[src], -1.0, 1.0))


def _accuracy(d, true):
    err = np.abs(d - true)
    far = true > 0
    return {
        "max_error_over_pi": float(err.max() / np.pi),
        "mean_relative_error": float(np.mean(err[far] / true[far])),
    }


RESULT: dict = {}
OUT_PATH = ""


def _save(size: str, key: str, value) -> None:
    """Record one measurement and rewrite the JSON file, so a long run keeps what it measured."""
    RESULT["sizes"].setdefault(size, {})[key] = value
    write_json(OUT_PATH, RESULT)
    print(size, key, value, flush=True)


def _timed(build, repeats: int, warm: int):
    """``(median seconds, last result)`` of ``build()``; at 1M one call, no warm-up."""
    box = {}
    t = time_calls(lambda _: box.update(value=build()), repeats, warmup=warm)
    return t["median_s"], box["value"]


def bench_size(name: str, repeats: int) -> None:
    mesh = geodesic_sphere(FREQUENCY[name])
    V, F = mesh.vertices, mesh.faces
    n = V.shape[0]
    print(f"\n== {name}: {n} vertices", flush=True)
    _save(name, "n_vertices", n)
    true = _great_circle(V, 0)
    warm = 1 if n < 500_000 else 0  # 1M: every call once, no warm-up (kernels are cached)

    # geodesic distance: a timed build + first distance, then ten more from the same solver
    def ours():
        solver = HeatGeodesics(V, F)
        return solver, solver.distance(0)

    out = {}
    out["meshcurv_one_source_s"], (solver, d) = _timed(ours, repeats, warm)
    out["meshcurv_accuracy"] = _accuracy(d, true)
    _save(name, "geodesic_heat", out)
    t10 = time_calls(lambda _: [solver.distance(s) for s in range(10)], repeats, warmup=0)
    out["meshcurv_ten_more_sources_s"] = t10["median_s"]
    out["meshcurv_ten_sources_over_one"] = (out["meshcurv_one_source_s"] + t10["median_s"]) / out[
        "meshcurv_one_source_s"
    ]
    solver = None  # free the factors before the peer runs
    _save(name, "geodesic_heat", out)
    try:
        import potpourri3d as pp3d
    except ImportError:
        out["potpourri3d"] = "not installed"
    else:

        def peer():
            pp = pp3d.MeshHeatMethodDistanceSolver(V, F)
            return pp, pp.compute_distance(0)

        out["potpourri3d_one_source_s"], (pp, d) = _timed(peer, repeats, warm)
        out["potpourri3d_accuracy"] = _accuracy(d, true)
        out["potpourri3d_over_meshcurv_one_source"] = (
            out["potpourri3d_one_source_s"] / out["meshcurv_one_source_s"]
        )
        _save(name, "geodesic_heat", out)
        tp10 = time_calls(lambda _: [pp.compute_distance(s) for s in range(10)], repeats, warmup=0)
        out["potpourri3d_ten_more_sources_s"] = tp10["median_s"]
        pp = None
    _save(name, "geodesic_heat", out)

    h = float(np.mean(np.linalg.norm(V[F[:, 1]] - V[F[:, 0]], axis=1)))
    t, _ = _timed(lambda: geodesic_ball(V, F, 2.0 * h), max(1, repeats - 2), warm)
    _save(name, "geodesic_ball_2h_s", t)

    # one implicit flow step ----------------------------------------------------------------------
    tau = h * h
    out = {}
    out["meshcurv_implicit_step_s"], ours_step = _timed(
        lambda: implicit_step(V, F, tau), repeats, warm
    )
    _save(name, "flow_step", out)
    try:
        import igl
        import scipy.sparse.linalg
    except ImportError:
        out["libigl"] = "not installed"
    else:

        def igl_step():
            L = igl.cotmatrix(V, F)
            M = igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_VORONOI)
            return scipy.sparse.linalg.spsolve((M - tau * L).tocsc(), M @ V)

        out["libigl_scipy_step_s"], igl_result = _timed(igl_step, repeats, warm)
        out["libigl_over_meshcurv"] = out["libigl_scipy_step_s"] / out["meshcurv_implicit_step_s"]
        out["max_difference"] = float(np.abs(ours_step - igl_result).max())
    _save(name, "flow_step", out)

    # features, segmentation, multiscale (no peer) ------------------------------------------------
    E = V * np.array([3.0, 2.0, 1.0])
    t0 = time.perf_counter()
    c = compute_curvatures(E, F, estimator="quadric")
    _save(name, "quadric_curvatures_s", time.perf_counter() - t0)
    _save(name, "ridges_s", _timed(lambda: ridges(E, F, c), repeats, warm)[0])
    ct = compute_curvatures(V, F)
    _save(name, "segment_by_shape_class_s", _timed(lambda: by_shape_class(ct, F), repeats, warm)[0])
    t0 = time.perf_counter()
    multiscale(V, F, scales=[0, 4])
    _save(name, "multiscale_0_4_s", time.perf_counter() - t0)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", nargs="+", default=["100k", "1M"], choices=sorted(FREQUENCY))
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", default="bench/extensions.json", help="JSON output path")
    args = parser.parse_args(argv)
    global OUT_PATH
    OUT_PATH = args.out
    RESULT.update(machine=machine_info(), sizes={})
    for name in args.sizes:
        bench_size(name, 1 if name == "1M" else args.repeats)
    print(f"\nwrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
