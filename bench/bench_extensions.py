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
from meshcurv.features import ridges
from meshcurv.flow import implicit_step
from meshcurv.geodesic import HeatGeodesics, geodesic_ball
from meshcurv.multiscale import multiscale
from meshcurv.segment import by_shape_class

FREQUENCY = {"10k": 32, "100k": 100, "1M": 316}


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


def bench_size(name: str, repeats: int) -> dict:
    mesh = geodesic_sphere(FREQUENCY[name])
    V, F = mesh.vertices, mesh.faces
    n = V.shape[0]
    rows = {"n_vertices": n}
    print(f"\n== {name}: {n} vertices", flush=True)
    true = _great_circle(V, 0)
    warm = 1 if n < 500_000 else 0  # 1M: every call once, no warm-up (kernels are cached)

    # geodesic distance -----------------------------------------------------------------------
    out = {}
    t = time_calls(lambda _: HeatGeodesics(V, F).distance(0), repeats, warmup=warm)
    out["meshcurv_one_source_s"] = t["median_s"]
    solver = HeatGeodesics(V, F)
    t10 = time_calls(lambda _: [solver.distance(s) for s in range(10)], repeats, warmup=0)
    out["meshcurv_ten_more_sources_s"] = t10["median_s"]
    out["meshcurv_ten_sources_over_one"] = (t["median_s"] + t10["median_s"]) / t["median_s"]
    out["meshcurv_accuracy"] = _accuracy(solver.distance(0), true)
    try:
        import potpourri3d as pp3d
    except ImportError:
        out["potpourri3d"] = "not installed"
    else:
        tp = time_calls(
            lambda _: pp3d.MeshHeatMethodDistanceSolver(V, F).compute_distance(0),
            repeats,
            warmup=warm,
        )
        pp = pp3d.MeshHeatMethodDistanceSolver(V, F)
        tp10 = time_calls(lambda _: [pp.compute_distance(s) for s in range(10)], repeats, warmup=0)
        out["potpourri3d_one_source_s"] = tp["median_s"]
        out["potpourri3d_ten_more_sources_s"] = tp10["median_s"]
        out["potpourri3d_accuracy"] = _accuracy(pp.compute_distance(0), true)
        out["potpourri3d_over_meshcurv_one_source"] = tp["median_s"] / t["median_s"]
    rows["geodesic_heat"] = out
    print("geodesic heat", out, flush=True)

    h = float(np.mean(np.linalg.norm(V[F[:, 1]] - V[F[:, 0]], axis=1)))
    tb = time_calls(lambda _: geodesic_ball(V, F, 2.0 * h), max(1, repeats - 2), warmup=warm)
    rows["geodesic_ball_2h_s"] = tb["median_s"]
    print("geodesic ball (2h)", tb["median_s"], flush=True)

    # flow --------------------------------------------------------------------------------------
    out = {}
    tau = h * h
    out["meshcurv_implicit_step_s"] = time_calls(
        lambda _: implicit_step(V, F, tau), repeats, warmup=warm
    )["median_s"]
    try:
        import igl
        import scipy.sparse.linalg
    except ImportError:
        out["libigl"] = "not installed"
    else:

        def igl_step(_):
            L = igl.cotmatrix(V, F)
            M = igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_VORONOI)
            return scipy.sparse.linalg.spsolve((M - tau * L).tocsc(), M @ V)

        out["libigl_scipy_step_s"] = time_calls(igl_step, repeats, warmup=warm)["median_s"]
        out["libigl_over_meshcurv"] = out["libigl_scipy_step_s"] / out["meshcurv_implicit_step_s"]
        ours = implicit_step(V, F, tau)
        out["max_difference"] = float(np.abs(ours - igl_step(None)).max())
    rows["flow_step"] = out
    print("flow step", out, flush=True)

    # features, segmentation, multiscale ----------------------------------------------------------
    E = V * np.array([3.0, 2.0, 1.0])
    t0 = time.perf_counter()
    c = compute_curvatures(E, F, estimator="quadric")
    rows["quadric_curvatures_s"] = time.perf_counter() - t0
    rows["ridges_s"] = time_calls(lambda _: ridges(E, F, c), repeats, warmup=warm)["median_s"]
    ct = compute_curvatures(V, F)
    rows["segment_by_shape_class_s"] = time_calls(
        lambda _: by_shape_class(ct, F), repeats, warmup=warm
    )["median_s"]
    t0 = time.perf_counter()
    multiscale(V, F, scales=[0, 4])
    rows["multiscale_0_4_s"] = time.perf_counter() - t0
    print(
        {k: rows[k] for k in ("quadric_curvatures_s", "ridges_s", "segment_by_shape_class_s")},
        "multiscale",
        rows["multiscale_0_4_s"],
        flush=True,
    )
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", nargs="+", default=["100k", "1M"], choices=sorted(FREQUENCY))
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", default="bench/extensions.json", help="JSON output path")
    args = parser.parse_args(argv)
    result = {"machine": machine_info(), "sizes": {}}
    for name in args.sizes:
        result["sizes"][name] = bench_size(name, 1 if name == "1M" else args.repeats)
        write_json(args.out, result)  # after each size, so a long run keeps what it measured
    print(f"\nwrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
