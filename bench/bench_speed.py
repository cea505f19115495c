"""Speed of every pipeline stage and of ``compute_curvatures``, with 1 thread and with all threads.

Run ``python bench/bench_speed.py --out bench/results/speed.json`` (or everything at once with
``bench/run_all.py``). Each stage is timed in this one process, warm (after one untimed call), as
the median of several calls; mesh generation and each stage's inputs are prepared outside the
timed region. The thread counts alternate call by call, so load from other jobs on a shared
machine hits both alike.

Stages (what a row of the table times):

``adjacency``
    ``meshcurv.build_adjacency(F, n)``: face checks, vertex -> faces CSR, sorted one-rings,
    boundary / non-manifold flags.
``face geometry``
    face normals, areas, corner angles and cotangents.
``normals + areas``
    vertex normals twice (angle-weighted, reported; Max-weighted, fitted) and mixed areas.
``K``
    angle sums and the Gaussian curvature.
``H``
    cotangent Laplacian and the mean curvature.
``principal``
    the least-squares fit: k1, k2, dir1, dir2.
``flags``
    the per-vertex flags of the staged path (coincident neighbours, degenerate faces; the fans
    and orientation checks are part of the adjacency).
``curvature pass (fused)``
    what ``compute_curvatures`` runs instead of the four stages from ``face geometry`` to ``H``
    and ``flags``: one pass over the vertices
    (:func:`meshcurv.stages.pipeline.curvature_pass_kernel`).
``end to end``
    ``compute_curvatures(V, F)`` with the default estimator; ``estimator="lsq"`` the same with
    the one-ring least-squares fit named explicitly; ``K + H only`` is ``principal=False``;
    ``adjacency reused`` passes ``adjacency=``; ``reorder + call`` (shuffled meshes only) is
    ``meshcurv.reorder`` followed by the call on the reordered mesh and restoring ``H``.

The per-stage rows time the staged path (``MeshPipeline(fused=False)``), whose numbers are the
fused path's to the last bit.
"""

from __future__ import annotations

import argparse

import numba
from common import describe_case, machine_info, make_case, ms, repeats_for, time_calls, write_json

import meshcurv
from meshcurv.mesh.adjacency import adjacency_from_checked_faces
from meshcurv.stages.pipeline import MeshPipeline

PER_VERTEX_STAGES = ("normals + areas", "K", "H", "principal")


def _mesh(V, adj, fused=False, **cached):
    """A fresh ``MeshPipeline`` (staged path by default) with some stages already filled in."""
    mesh = MeshPipeline(V, adj.faces, adj, "angle", fused=fused)
    mesh.__dict__.update(cached)  # cached_property values live in the instance dict
    return mesh


def _reordered_call(V, F):
    """``meshcurv.reorder``, the call on the reordered mesh, and H back in the input's order."""
    r = meshcurv.reorder(V, F)
    c = meshcurv.compute_curvatures(r.vertices_out, r.faces_out)
    return r.restore(c.mean)


def stages(V, F, shuffled: bool = False):
    """``{name: (setup, run)}`` for every timed stage of the mesh ``(V, F)``."""
    n = V.shape[0]
    adj = meshcurv.build_adjacency(F, n)
    full = _mesh(V, adj)
    extra = {}
    if shuffled:
        extra["end to end, reorder + call"] = (None, lambda _: _reordered_call(V, F))
    geometry, normals, fit_normals = full.geometry, full.normals, full.fit_normals
    mixed_area = full.mixed_area
    return {
        "adjacency": (None, lambda _: meshcurv.build_adjacency(F, n)),
        "face geometry": (lambda: _mesh(V, adj), lambda m: m.geometry),
        "normals + areas": (
            lambda: _mesh(V, adj, geometry=geometry),
            lambda m: (m.normals, m.fit_normals, m.mixed_area),
        ),
        "K": (
            lambda: _mesh(V, adj, geometry=geometry, mixed_area=mixed_area),
            lambda m: m.gaussian,
        ),
        "H": (
            lambda: _mesh(V, adj, geometry=geometry, mixed_area=mixed_area, normals=normals),
            lambda m: m.mean,
        ),
        "principal": (
            lambda: _mesh(V, adj, geometry=geometry, normals=normals, fit_normals=fit_normals),
            lambda m: m.principal(),
        ),
        "flags": (
            lambda: _mesh(
                V,
                adjacency_from_checked_faces(adj.faces, n),
                geometry=geometry,
                mixed_area=mixed_area,
                normals=normals,
            ),
            lambda m: m.flags(),
        ),
        "curvature pass (fused)": (
            lambda: _mesh(V, adj, fused=True),
            lambda m: (m.curvature_pass, m.flags()),
        ),
        "end to end": (None, lambda _: meshcurv.compute_curvatures(V, F)),
        'end to end, estimator="lsq"': (
            None,
            lambda _: meshcurv.compute_curvatures(V, F, estimator="lsq"),
        ),
        "end to end, K + H only": (
            None,
            lambda _: meshcurv.compute_curvatures(V, F, principal=False),
        ),
        "end to end, adjacency reused": (
            None,
            lambda _: meshcurv.compute_curvatures(V, F, adjacency=adj),
        ),
        **extra,
    }


def bench_case(name: str, thread_counts, repeats: int | None = None, only=None) -> dict:
    """Time every stage of one mesh at each thread count (alternating call by call)."""
    mesh = make_case(name)
    V, F = mesh.vertices, mesh.faces
    reps = repeats or repeats_for(mesh.n_vertices)
    result = {
        "mesh": name,
        "description": describe_case(name),
        "n_vertices": mesh.n_vertices,
        "n_faces": mesh.n_faces,
        "stages": {},
    }
    for stage, (setup, run) in stages(V, F, shuffled="shuffled" in name).items():
        if only and stage not in only:
            continue
        per_thread = {nt: [] for nt in thread_counts}
        for nt in thread_counts:  # warm-up at every thread count
            numba.set_num_threads(nt)
            run(setup() if setup else None)
        for _ in range(reps):
            for nt in thread_counts:
                numba.set_num_threads(nt)
                per_thread[nt].append(time_calls(run, 1, setup=setup, warmup=0))
        result["stages"][stage] = {str(nt): _merge(samples) for nt, samples in per_thread.items()}
    numba.set_num_threads(max(thread_counts))
    return result


def _merge(samples: list[dict]) -> dict:
    walls = [s["all_s"][0] for s in samples]
    import numpy as np

    return {
        "median_s": float(np.median(walls)),
        "min_s": float(min(walls)),
        "repeats": len(walls),
        "cpu_per_wall": float(np.mean([s["cpu_per_wall"] for s in samples])),
        "all_s": walls,
    }


def per_vertex_sum(case: dict, threads: str, key: str = "median_s") -> float:
    """Sum of the per-vertex stages (normals + areas, K, H, principal) at one thread count.

    NaN when some of them were not timed (``--stages``).
    """
    if any(s not in case["stages"] for s in PER_VERTEX_STAGES):
        return float("nan")
    return sum(case["stages"][s][threads][key] for s in PER_VERTEX_STAGES)


def table(cases: list[dict], threads: list[int]) -> str:
    """Markdown: one row per mesh, one column per stage and thread count (median ms)."""
    from common import markdown_table

    names = list(dict.fromkeys(s for case in cases for s in case["stages"]))
    header = ["mesh", "vertices", "threads", *names]
    rows = []
    for case in cases:
        for nt in threads:
            row = [case["mesh"], f"{case['n_vertices']:,}", str(nt)]
            row += [
                ms(case["stages"][s][str(nt)]["median_s"]) if s in case["stages"] else "–"
                for s in names
            ]
            rows.append(row)
    return markdown_table(header, rows)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="write the results as JSON to this path")
    parser.add_argument(
        "--meshes",
        nargs="+",
        default=[
            "sphere-10k",
            "sphere-100k",
            "sphere-1M",
            "torus-10k",
            "torus-100k",
            "torus-1M",
            "torus-jitter-1M",
            "torus-shuffled-1M",
        ],
    )
    parser.add_argument("--repeats", type=int, help="calls per stage (default: by mesh size)")
    parser.add_argument("--stages", nargs="+", help="time only these stages (default: all)")
    args = parser.parse_args(argv)
    meshcurv.warmup()
    all_threads = numba.config.NUMBA_NUM_THREADS
    thread_counts = sorted({1, all_threads})
    cases = []
    for name in args.meshes:
        cases.append(bench_case(name, thread_counts, args.repeats, args.stages))
        print(f"{name}: end to end {ms(cases[-1]['stages']['end to end']['1']['median_s'])} ms")
    out = {"machine": machine_info(), "thread_counts": thread_counts, "cases": cases}
    print(table(cases, thread_counts))
    if args.out:
        write_json(args.out, out)
    return out


if __name__ == "__main__":
    main()
