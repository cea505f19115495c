"""Speed and agreement of meshcurv.like's drop-ins against libigl, trimesh and pyvista (VTK).

For every drop-in: the median wall time of meshcurv's call and of the peer's on the same mesh,
their ratio, and the largest difference over the largest peer value. Jittered tori of about
100k vertices (libigl, trimesh) and 1M vertices (VTK), as the targets are stated; ``--smoke``
runs everything on a 1k-vertex torus in a few seconds (a check that the script works, not a
measurement). Peers that are not installed are skipped.

Run it on an idle machine, single-threaded for meshcurv, to compare with libigl/trimesh/VTK
(which are single-threaded here)::

    NUMBA_NUM_THREADS=1 python bench/bench_like.py --out bench/like.json

Results are printed as a table and, with ``--out``, written as JSON (machine and versions
included).
"""

from __future__ import annotations

import argparse
import importlib
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import machine_info, markdown_table, ms, time_calls, write_json  # noqa: E402

from meshcurv.like import igl as like_igl  # noqa: E402
from meshcurv.like import trimesh as like_trimesh  # noqa: E402
from meshcurv.like import vtk as like_vtk  # noqa: E402
from meshcurv.reference.meshes import torus  # noqa: E402


def _optional(name: str):
    try:
        return importlib.import_module(name)
    except ImportError:
        return None


def _mesh(n_vertices: int):
    a = int(round(math.sqrt(n_vertices / 2)))
    m = torus(2 * a, a, jitter=0.3, seed=1)
    return m.vertices, m.faces


def _difference(ours, theirs) -> float:
    """Largest ``|ours - theirs|`` over the largest ``|theirs|`` (sparse matrices too)."""
    if hasattr(theirs, "toarray") or hasattr(theirs, "tocsc"):
        theirs = theirs.tocsc()
        denominator = abs(theirs).max()
        return float(abs(ours - theirs).max() / denominator)
    ours = np.asarray(ours, dtype=float)
    theirs = np.asarray(theirs, dtype=float)
    return float(np.abs(ours - theirs).max() / max(np.abs(theirs).max(), 1e-300))


def _case(label, ours, theirs, repeats, peer_repeats, compare=_difference) -> dict:
    t_ours = time_calls(lambda _: ours(), repeats)
    t_peer = time_calls(lambda _: theirs(), peer_repeats)
    return {
        "case": label,
        "meshcurv_s": t_ours["median_s"],
        "peer_s": t_peer["median_s"],
        "ratio": t_peer["median_s"] / t_ours["median_s"],
        "difference": compare(ours(), theirs()),
    }


def _principal_difference(ours, theirs) -> float:
    """Largest relative difference of PV1 and PV2 (directions: see the sign fraction)."""
    return max(_difference(ours[2], theirs[2]), _difference(ours[3], theirs[3]))


def _sign_agreement(ours, theirs) -> float:
    same = np.abs(ours[0] - theirs[0]).max(axis=1) < 1e-8
    return float(same.mean())


def igl_cases(n: int, repeats: int) -> list[dict]:
    igl = _optional("igl")
    if igl is None:
        print("libigl not installed: skipped")
        return []
    V, F = _mesh(n)
    label = f"{len(V):,} vertices"
    cases = [
        _case(f"igl.gaussian_curvature, {label}", lambda: like_igl.gaussian_curvature(V, F),
              lambda: igl.gaussian_curvature(V, F), repeats, repeats),
        _case(f"igl.cotmatrix, {label}", lambda: like_igl.cotmatrix(V, F),
              lambda: igl.cotmatrix(V, F), repeats, repeats),
        _case(f"igl.massmatrix (Voronoi), {label}", lambda: like_igl.massmatrix(V, F),
              lambda: igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_VORONOI), repeats, repeats),
    ]  # fmt: skip
    for radius, ring in ((2, True), (5, True), (2, False)):
        ours = lambda r=radius, k=ring: like_igl.principal_curvature(V, F, r, k)  # noqa: E731
        theirs = lambda r=radius, k=ring: igl.principal_curvature(V, F, r, k)  # noqa: E731
        case = _case(
            f"igl.principal_curvature(radius={radius}, useKring={ring}), {label}", ours, theirs,
            repeats, max(1, repeats // 3), _principal_difference,
        )  # fmt: skip
        a, b = ours(), theirs()
        case["same_direction_signs"] = _sign_agreement(a, b)
        case["same_bad_vertices"] = a[4] == list(b[4])
        cases.append(case)
    return cases


def trimesh_cases(n: int, repeats: int) -> list[dict]:
    trimesh = _optional("trimesh")
    if trimesh is None:
        print("trimesh not installed: skipped")
        return []
    from trimesh import curvature

    V, F = _mesh(n)
    mesh = trimesh.Trimesh(V, F, process=False)
    h = float(mesh.edges_unique_length.mean())
    label = f"{len(V):,} points, radius 2h"
    cases = [
        _case(
            f"trimesh Gaussian measure, {label}",
            lambda: like_trimesh.discrete_gaussian_curvature_measure(mesh, V, 2 * h),
            lambda: curvature.discrete_gaussian_curvature_measure(mesh, V, 2 * h),
            repeats, 1,
        ),
        _case(
            f"trimesh mean measure, {label}",
            lambda: like_trimesh.discrete_mean_curvature_measure(mesh, V, 2 * h),
            lambda: curvature.discrete_mean_curvature_measure(mesh, V, 2 * h),
            repeats, 1,
        ),
    ]  # fmt: skip
    return cases


def vtk_cases(n: int, repeats: int) -> list[dict]:
    pv = _optional("pyvista")
    if pv is None:
        print("pyvista not installed: skipped")
        return []
    V, F = _mesh(n)
    mesh = pv.PolyData(V, np.hstack([np.full((len(F), 1), 3), F]).ravel())
    label = f"{len(V):,} vertices"
    return [
        _case(f"pyvista curvature('{kind}'), {label}", lambda k=kind: like_vtk.curvature(mesh, k),
              lambda k=kind: mesh.curvature(k), repeats, repeats)
        for kind in ("mean", "gaussian", "maximum", "minimum")
    ]  # fmt: skip


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--smoke", action="store_true", help="1k-vertex meshes, one repeat")
    parser.add_argument("--repeats", type=int, default=3, help="timed calls per case (median)")
    parser.add_argument("--out", help="write the results as JSON to this file")
    args = parser.parse_args(argv)
    small, large = (1_000, 1_000) if args.smoke else (100_000, 1_000_000)
    repeats = 1 if args.smoke else args.repeats
    # compile every kernel before anything is timed
    V, F = _mesh(200)
    like_igl.principal_curvature(V, F, 2)
    like_igl.principal_curvature(V, F, 2, False)
    rows = igl_cases(small, repeats) + trimesh_cases(small, repeats) + vtk_cases(large, repeats)
    table = [
        [r["case"], ms(r["meshcurv_s"]), ms(r["peer_s"]), f"{r['ratio']:.1f}x",
         f"{r['difference']:.1e}"]
        for r in rows
    ]  # fmt: skip
    print(markdown_table(["call", "meshcurv.like", "peer", "ratio", "max rel. difference"], table))
    for r in rows:
        if "same_direction_signs" in r:
            print(
                f"{r['case']}: directions identical (not flipped) at "
                f"{100 * r['same_direction_signs']:.2f}% of the vertices; bad vertices "
                f"{'identical' if r['same_bad_vertices'] else 'DIFFERENT'}"
            )
    if args.out:
        write_json(args.out, {"machine": machine_info(), "smoke": args.smoke, "cases": rows})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
