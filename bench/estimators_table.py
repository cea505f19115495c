"""Accuracy and speed of every curvature estimator on analytic surfaces -> estimators_table.md.

Run from the repository root::

    PYTHONPATH=$PWD python bench/estimators_table.py > bench/estimators_table.md

Errors: RMS of ``k1 - k1_exact`` and ``k2 - k2_exact`` over the interior vertices, divided by the
RMS curvature scale ``sqrt(mean(k1^2 + k2^2) / 2)``; direction error: angle between ``dir1`` and
the exact direction (median and 95th percentile), where ``|k1 - k2|`` exceeds 0.2 of the scale.
``normal_covariance`` is compared with the exact *magnitudes* ``|k|`` (larger first). Time: best
of three calls of ``principal_curvatures`` after a warm-up (compilation excluded), on whatever
machine ran the script.
"""

from __future__ import annotations

import functools
import platform
import sys
import time

import numba
import numpy as np

import meshcurv
from meshcurv import principal_curvatures
from meshcurv.estimators import ESTIMATORS
from meshcurv.reference.meshes import ellipsoid, height_field, icosphere, torus
from meshcurv.stages.geometry import mean_edge_length_kernel


def exact(mesh, unsigned):
    if not unsigned:
        return mesh.k1, mesh.k2, mesh.dir1
    big = np.abs(mesh.k1) >= np.abs(mesh.k2)
    a1 = np.where(big, np.abs(mesh.k1), np.abs(mesh.k2))
    a2 = np.where(big, np.abs(mesh.k2), np.abs(mesh.k1))
    return a1, a2, np.where(big[:, None], mesh.dir1, mesh.dir2)


def errors(mesh, k1, k2, d1, unsigned):
    a1, a2, ad1 = exact(mesh, unsigned)
    inside = mesh.interior
    scale = np.sqrt(np.mean(a1[inside] ** 2 + a2[inside] ** 2) / 2)
    e1 = np.sqrt(np.nanmean((k1 - a1)[inside] ** 2)) / scale
    e2 = np.sqrt(np.nanmean((k2 - a2)[inside] ** 2)) / scale
    distinct = inside & (np.abs(a1 - a2) > 0.2 * scale)
    if not distinct.any():
        return e1, e2, np.nan, np.nan
    cos = np.abs(np.sum(d1[distinct] * ad1[distinct], axis=1))
    angles = np.degrees(np.arccos(np.clip(cos, 0.0, 1.0)))
    return e1, e2, float(np.median(angles)), float(np.percentile(angles, 95))


def timed(fn, repeat=7):
    fn()
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def surfaces():
    return [
        ("sphere", "icosphere s=3", icosphere(3)),
        ("sphere", "icosphere s=4", icosphere(4)),
        ("torus", "torus 48x24", torus(48, 24)),
        ("torus", "torus 96x48", torus(96, 48)),
        ("jittered torus", "torus 48x24 j=0.3", torus(48, 24, jitter=0.3, seed=1)),
        ("jittered torus", "torus 96x48 j=0.3", torus(96, 48, jitter=0.3, seed=1)),
        ("ellipsoid", "ellipsoid (3,2,1) s=3", ellipsoid(3)),
        ("ellipsoid", "ellipsoid (3,2,1) s=4", ellipsoid(4)),
        ("saddle", "saddle 21x21", height_field("saddle", 21, diagonal="same")),
        ("saddle", "saddle 41x41", height_field("saddle", 41, diagonal="same")),
        ("saddle 4-8", "saddle 21x21 alt", height_field("saddle", 21)),
        ("saddle 4-8", "saddle 41x41 alt", height_field("saddle", 41)),
    ]


def fmt(x, digits=3):
    return "–" if not np.isfinite(x) else f"{x:.{digits}f}"


def accuracy_table():
    rows = []
    meshes = surfaces()
    for estimator in ESTIMATORS:  # "jet", the default, first
        for _, label, mesh in meshes:
            run = functools.partial(
                principal_curvatures, mesh.vertices, mesh.faces, estimator=estimator
            )
            seconds = timed(run)
            k1, k2, d1, _ = run()
            e1, e2, med, p95 = errors(mesh, k1, k2, d1, estimator == "normal_covariance")
            rows.append(
                f"| `{estimator}` | {label} | {mesh.n_vertices} | {fmt(e1)} | {fmt(e2)} "
                f"| {fmt(med, 2)} | {fmt(p95, 2)} | {seconds * 1e3:.1f} |"
            )
    head = [
        "| estimator | surface | vertices | k1 RMS rel. | k2 RMS rel. | dir1 median ° "
        "| dir1 95% ° | time ms |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    return head + rows


def noise_table():
    mesh = torus(96, 48)
    base = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, principal=False)
    adj = meshcurv.build_adjacency(mesh.faces, mesh.n_vertices)
    h = float(mean_edge_length_kernel(mesh.vertices, adj.vv_indptr, adj.vv_indices))
    z = np.random.default_rng(7).standard_normal(mesh.n_vertices)
    options = [
        ("rings=1", dict(rings=1)),
        ("rings=2", dict(rings=2)),
        ("rings=3", dict(rings=3)),
        ("radius=2h", dict(radius=2 * h)),
        ("radius=3h", dict(radius=3 * h)),
        ("rings=1, smooth=3", dict(rings=1, smooth_iterations=3)),
    ]
    head = [
        "| estimator | noise (× mean edge) | " + " | ".join(name for name, _ in options) + " |",
        "|---|---:|" + "---:|" * len(options),
    ]
    rows = []
    for estimator in ("jet", "lsq", "normal_cycle", "edge_tensor", "quadric", "normal_covariance"):
        for noise in (0.0, 0.01, 0.05):
            V = mesh.vertices + (noise * h * z)[:, None] * base.normals
            cells = []
            for _, opt in options:
                k1, k2, d1, _ = principal_curvatures(V, mesh.faces, estimator=estimator, **opt)
                e1, e2, _, _ = errors(mesh, k1, k2, d1, estimator == "normal_covariance")
                cells.append(fmt(np.sqrt((e1**2 + e2**2) / 2)))
            rows.append(f"| `{estimator}` | {noise:.0%} | " + " | ".join(cells) + " |")
    return h, head + rows


def main():
    out = [
        "# Curvature estimators: accuracy and time",
        "",
        "Generated by `bench/estimators_table.py` (do not edit by hand). Each estimator with its "
        "default neighbourhood (three rings for `jet`, two for `quadric`, one for the others), "
        "no smoothing.",
        "",
        "* **k1/k2 RMS rel.**: RMS error over interior vertices divided by the RMS curvature "
        "`sqrt(mean(k1² + k2²)/2)`.",
        "* **dir1**: angle to the exact direction of `k1`, where `|k1 - k2|` > 0.2 × scale "
        "(– where the surface is umbilic everywhere).",
        "* `normal_covariance` returns unsigned magnitudes: it is compared with `|k|` (larger "
        "first) and the direction of the larger `|k|`.",
        "* `edge_tensor_literal` is the curvature-theory article's formula as written "
        "(Δn ⊗ t_e): it does not estimate curvature and is listed for teaching.",
        "* *saddle 4-8*: alternating diagonals, vertices of valence 4 and 8.",
        "* Time: best of seven calls of `principal_curvatures` (adjacency, normals and the "
        "estimator; compilation excluded) on a shared machine, so only the order of magnitude "
        "is meaningful; "
        f"{platform.processor() or platform.machine()}, {numba.get_num_threads()} threads, "
        f"Python {sys.version.split()[0]}, numba {numba.__version__}.",
        "",
    ]
    out += accuracy_table()
    h, noise = noise_table()
    out += [
        "",
        "## Noise: neighbourhood size trades resolution for robustness",
        "",
        f"Torus 96×48 (R = 3, r = 1, 4608 vertices, mean edge h = {h:.3f}); every vertex moved "
        "along its normal by `noise × h × N(0, 1)` (seed 7). Cells: RMS of the k1 and k2 relative "
        "errors.",
        "",
    ]
    out += noise
    print("\n".join(out))


if __name__ == "__main__":
    main()
