"""Remeshing: meshcurv adaptive vs meshcurv uniform vs pymeshlab isotropic, at equal vertex count.

    python bench/bench_remesh.py --out bench/remesh.json
    python bench/bench_remesh.py --smoke --out /tmp/r.json     # tiny meshes, figures meaningless

For each model (a 4:1:1 and an 8:2:1 ellipsoid, the scanned bunny and the fandisk CAD part of
``tests/data/remesh/``) the three remeshers are run with 10 iterations and their target length
(or vertex count) adjusted until their vertex counts agree within 2 %. Each output is compared
with the input surface by the two-sided distance: points sampled uniformly on each surface
(area-weighted, fixed seed), and for each the exact distance to the closest triangle of the
other surface (candidates: the triangles with the nearest centroids, then a walk over
neighbouring triangles). Printed: RMS and 99.9th percentile of the pooled distances, % of
triangles with a minimum angle below 25 degrees, time; the ratios adaptive / uniform and
adaptive / pymeshlab; and the bounds of the chord-error model at equal vertex count,
``mean_A(k) / sqrt(mean_A(k^2))`` (RMS) and ``mean_A(k) / max k`` (maximum), area-weighted over
the input with ``k = max(|k1|, |k2|)`` (analytic on the ellipsoids, the default estimator on the
scan and the CAD part, crease vertices left out).

A last case times a uniform remesh of a 100k-vertex torus (R = 3, r = 1) to about 20k vertices
(each remesher's target length adjusted as above, the time of its last call reported)
with one Numba thread (``NUMBA_NUM_THREADS=1`` is set before Numba loads) against pymeshlab's
isotropic remeshing with 10 iterations. The load average is printed first; times taken on a
loaded machine are not comparable.
"""

from __future__ import annotations

import os

os.environ["NUMBA_NUM_THREADS"] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numba  # noqa: E402
import numpy as np  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from common import machine_info, write_json  # noqa: E402
from meshcurv.flags import usable  # noqa: E402

from meshcurv import compute_curvatures  # noqa: E402
from meshcurv.applications.remesh import crease_edges, remesh, uniform_length  # noqa: E402
from meshcurv.reference.meshes import ellipsoid, torus  # noqa: E402

DATA = ROOT / "tests" / "data" / "remesh"
# pymeshlab is the peer, not a dependency: without it the rows compare meshcurv with itself.
try:
    import pymeshlab  # noqa: F401

    HAVE_PYMESHLAB = True
except ImportError:
    HAVE_PYMESHLAB = False


@numba.njit(cache=True)
def _closest_sq(x, A, B, C):
    """Squared distance from ``x`` to triangle ``ABC`` (foot inside, else the closest edge)."""
    u, v, w = B - A, C - A, x - A
    uu, vv, uv = u @ u, v @ v, u @ v
    det = uu * vv - uv * uv
    if det > 0:
        s = (vv * (w @ u) - uv * (w @ v)) / det
        t = (uu * (w @ v) - uv * (w @ u)) / det
        if s >= 0 and t >= 0 and s + t <= 1:
            d = A + s * u + t * v - x
            return d @ d
    best = np.inf
    for P, Q in ((A, B), (B, C), (C, A)):
        e = Q - P
        ee = e @ e
        t = 0.0 if ee == 0 else min(1.0, max(0.0, ((x - P) @ e) / ee))
        d = P + t * e - x
        best = min(best, d @ d)
    return best


@numba.njit(cache=True)
def _distances(X, cand, V, F, vf_indptr, vf_indices):
    """Distance of each point to the surface ``(V, F)``: best candidate, then a walk."""
    out = np.empty(X.shape[0])
    for i in range(X.shape[0]):
        x = X[i]
        best, bd = -1, np.inf
        for f in cand[i]:
            d = _closest_sq(x, V[F[f, 0]], V[F[f, 1]], V[F[f, 2]])
            if d < bd:
                best, bd = f, d
        for _ in range(32):
            current = best
            for c in F[current]:
                for s in range(vf_indptr[c], vf_indptr[c + 1]):
                    f = vf_indices[s]
                    d = _closest_sq(x, V[F[f, 0]], V[F[f, 1]], V[F[f, 2]])
                    if d < bd:
                        best, bd = f, d
            if best == current:
                break
        out[i] = np.sqrt(bd)
    return out


def sample_surface(V, F, n, seed):
    """``n`` points uniformly distributed over the surface (area-weighted faces, fixed seed)."""
    rng = np.random.default_rng(seed)
    area = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)
    f = rng.choice(F.shape[0], size=n, p=area / area.sum())
    r1, r2 = rng.random(n), rng.random(n)
    s = np.sqrt(r1)
    a, b, c = 1 - s, s * (1 - r2), s * r2
    return a[:, None] * V[F[f, 0]] + b[:, None] * V[F[f, 1]] + c[:, None] * V[F[f, 2]]


def distance_to_surface(X, V, F, k=8):
    tree = cKDTree(V[F].mean(axis=1))
    _, cand = tree.query(X, k=min(k, F.shape[0]))
    cand = np.asarray(cand, np.int64).reshape(X.shape[0], -1)
    order = np.argsort(F.ravel(), kind="stable")
    indptr = np.zeros(V.shape[0] + 1, np.int64)
    np.cumsum(np.bincount(F.ravel(), minlength=V.shape[0]), out=indptr[1:])
    return _distances(X, cand, V, F.astype(np.int64), indptr, (order // 3).astype(np.int64))


def two_sided(V, F, W, G, n):
    """Pooled distances: samples of the output to the input and of the input to the output."""
    d1 = distance_to_surface(sample_surface(W, G, n, 1), V, F)
    d2 = distance_to_surface(sample_surface(V, F, n, 2), W, G)
    return np.concatenate([d1, d2])


def min_angles(V, F):
    P = V[F]
    out = np.full(F.shape[0], 180.0)
    for i in range(3):
        u, w = P[:, (i + 1) % 3] - P[:, i], P[:, (i + 2) % 3] - P[:, i]
        c = np.einsum("ij,ij->i", u, w) / np.maximum(
            np.linalg.norm(u, axis=1) * np.linalg.norm(w, axis=1), 1e-300
        )
        out = np.minimum(out, np.degrees(np.arccos(np.clip(c, -1, 1))))
    return out


def pymeshlab_remesh(V, F, length, feature_angle, iterations=10):
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(V, F.astype(np.int32)))
    ms.meshing_isotropic_explicit_remeshing(
        iterations=iterations, targetlen=pymeshlab.PureValue(length),
        featuredeg=179.0 if feature_angle is None else feature_angle,
    )  # fmt: skip
    m = ms.current_mesh()
    return m.vertex_matrix().astype(np.float64), m.face_matrix().astype(np.int64)


def matched(run, first, target, tries=6):
    """Call ``run(x)``, adjusting ``x`` until the vertex count is within 2 % of ``target``.

    ``x`` is a length (first scaled by sqrt(count / target)) or a count (scaled by target /
    count); once calls on both sides of ``target`` are known, the next ``x`` interpolates
    between the closest two in log-log. Returns the last output, its time, and the number of
    calls.
    """
    x, history = first, []
    while True:
        t0 = time.perf_counter()
        W, G, kind = run(x)
        seconds = time.perf_counter() - t0
        history.append((x, W.shape[0]))
        ratio = W.shape[0] / target
        if abs(ratio - 1) <= 0.02 or len(history) == tries:
            return W, G, seconds, len(history)
        below = [h for h in history if h[1] < target]
        above = [h for h in history if h[1] > target]
        if below and above:
            (x1, n1), (x2, n2) = max(below, key=lambda h: h[1]), min(above, key=lambda h: h[1])
            t = np.log(target / n1) / np.log(n2 / n1)
            x = float(np.exp(np.log(x1) + t * np.log(x2 / x1)))
        else:
            x = x * np.sqrt(ratio) if kind == "length" else x / ratio
        if kind == "count":
            x = int(round(x))


def bounds(V, F, exact_kappa, feature_angle):
    """Chord-error bounds of the ratios adaptive / uniform at equal vertex count."""
    area = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)
    A = np.bincount(F.ravel(), np.repeat(area / 3, 3), minlength=V.shape[0])
    if exact_kappa is None:
        c = compute_curvatures(V, F)
        kappa = np.maximum(np.abs(c.k1), np.abs(c.k2))
        ok = usable(c.flags) & np.isfinite(kappa)
        if feature_angle is not None:
            ok[crease_edges(V, F, feature_angle).ravel()] = False
    else:
        kappa, ok = exact_kappa, np.ones(V.shape[0], bool)
    A, kappa = A[ok], kappa[ok]
    mean = np.sum(A * kappa) / A.sum()
    return {
        "rms_bound": float(mean / np.sqrt(np.sum(A * kappa**2) / A.sum())),
        "max_bound": float(mean / kappa.max()),
    }


def models(smoke):
    s = 3 if smoke else 6
    e1, e2 = ellipsoid(s, (4.0, 1.0, 1.0)), ellipsoid(s, (8.0, 2.0, 1.0))
    out = [
        ("ellipsoid 4:1:1", e1.vertices, e1.faces, np.maximum(abs(e1.k1), abs(e1.k2)), 30.0),
        ("ellipsoid 8:2:1", e2.vertices, e2.faces, np.maximum(abs(e2.k1), abs(e2.k2)), 30.0),
    ]
    if smoke:
        return out
    for name, angle in (("bunny", None), ("fandisk", 30.0)):
        with np.load(DATA / f"{name}.npz") as z:
            V, F = z["vertices"].astype(np.float64), z["faces"].astype(np.int64)
        out.append((name, V, F, None, angle))
    return out


def compare(name, V, F, kappa, angle, target, samples):
    row = {"model": name, "input_vertices": int(V.shape[0]), "target_vertices": target}
    row.update(bounds(V, F, kappa, angle))
    L = uniform_length(V, F, target)
    runs = {
        "adaptive": lambda n: (*_rm(V, F, vertices_target=n, feature_angle=angle), "count"),
        "uniform": lambda x: (*_rm(V, F, target_length=x, feature_angle=angle), "length"),
        "pymeshlab": lambda x: (*pymeshlab_remesh(V, F, x, angle), "length"),
    }
    if not HAVE_PYMESHLAB:
        del runs["pymeshlab"]
    first = {"adaptive": target, "uniform": L, "pymeshlab": L}
    for method, run in runs.items():
        W, G, seconds, calls = matched(run, first[method], target)
        d = two_sided(V, F, W, G, samples)
        ma = min_angles(W, G)
        row[method] = {
            "vertices": int(W.shape[0]),
            "rms": float(np.sqrt(np.mean(d**2))),
            "p999": float(np.quantile(d, 0.999)),
            "max": float(d.max()),
            "pct_min_angle_below_25": float(100 * np.mean(ma < 25)),
            "min_angle": float(ma.min()),
            "seconds": seconds,
            "calls": calls,
        }
    a, u = row["adaptive"], row["uniform"]
    row["adaptive_over_uniform"] = {"rms": a["rms"] / u["rms"], "p999": a["p999"] / u["p999"]}
    if HAVE_PYMESHLAB:
        p = row["pymeshlab"]
        row["adaptive_over_pymeshlab"] = {
            "rms": a["rms"] / p["rms"],
            "p999": a["p999"] / p["p999"],
        }
    return row


def _rm(V, F, **kwargs):
    r = remesh(V, F, iterations=10, **kwargs)
    return r.vertices, r.faces


def torus_case(smoke):
    n_major, n_minor = (80, 40) if smoke else (400, 250)
    t = torus(n_major, n_minor, 3.0, 1.0)
    target = 640 if smoke else 20_000
    L = uniform_length(t.vertices, t.faces, target)
    V, F = t.vertices, t.faces
    mine, _, ours, _ = matched(lambda x: (*_rm(V, F, target_length=x), "length"), L, target)
    out = {
        "input_vertices": int(V.shape[0]),
        "meshcurv_vertices": int(mine.shape[0]),
        "meshcurv_seconds": ours,
        "threads": numba.get_num_threads(),
    }
    if HAVE_PYMESHLAB:
        theirs_W, _, theirs, _ = matched(
            lambda x: (*pymeshlab_remesh(V, F, x, 30.0), "length"), L, target
        )
        out["pymeshlab_vertices"] = int(theirs_W.shape[0])
        out["pymeshlab_seconds"] = theirs
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=str(Path(__file__).with_name("remesh.json")))
    parser.add_argument("--smoke", action="store_true", help="tiny meshes, one pass")
    parser.add_argument("--vertices", type=int, default=None, help="target vertex count")
    parser.add_argument("--samples", type=int, default=None, help="points per surface")
    args = parser.parse_args(argv)
    print(f"load average at start: {' '.join(f'{x:.2f}' for x in os.getloadavg())}", flush=True)
    target = args.vertices or (300 if args.smoke else 5000)
    samples = args.samples or (2000 if args.smoke else 200_000)
    for s in (2, 3 if args.smoke else 6):  # compile first: serial kernels, then the parallel ones
        e = ellipsoid(s)
        remesh(e.vertices, e.faces, vertices_target=200, iterations=1)
    rows = []
    for name, V, F, kappa, angle in models(args.smoke):
        row = compare(name, V, F, kappa, angle, target, samples)
        rows.append(row)
        print(f"\n{name}: {row['input_vertices']} vertices in, about {target} out", flush=True)
        print(f"  {'method':<10} {'verts':>6} {'RMS':>10} {'p99.9':>10} {'<25deg %':>9} {'s':>7}")
        for method in ("adaptive", "uniform", "pymeshlab"):
            if method not in row:
                continue
            m = row[method]
            print(
                f"  {method:<10} {m['vertices']:>6} {m['rms']:>10.3e} {m['p999']:>10.3e} "
                f"{m['pct_min_angle_below_25']:>9.3f} {m['seconds']:>7.2f}"
            )
        au = row["adaptive_over_uniform"]
        print(
            f"  adaptive/uniform: RMS {au['rms']:.3f} (bound {row['rms_bound']:.3f}), p99.9 "
            f"{au['p999']:.3f} (max bound {row['max_bound']:.3f})"
        )
        if "adaptive_over_pymeshlab" in row:
            ap = row["adaptive_over_pymeshlab"]
            print(f"  adaptive/pymeshlab: RMS {ap['rms']:.3f}, p99.9 {ap['p999']:.3f}", flush=True)
    tc = torus_case(args.smoke)
    theirs = (
        f", pymeshlab {tc['pymeshlab_seconds']:.2f} s ({tc['pymeshlab_vertices']} vertices)"
        if HAVE_PYMESHLAB
        else ", pymeshlab not installed"
    )
    print(
        f"\ntorus {tc['input_vertices']} -> ~{tc['meshcurv_vertices']} vertices, uniform, "
        f"{tc['threads']} thread: meshcurv {tc['meshcurv_seconds']:.2f} s{theirs}"
    )
    load = os.getloadavg()
    print(f"load average at end: {' '.join(f'{x:.2f}' for x in load)}")
    write_json(args.out, {"machine": machine_info(), "smoke": args.smoke, "models": rows,
                          "torus": tc, "load_average_end": list(load)})  # fmt: skip
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
