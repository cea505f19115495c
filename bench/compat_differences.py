"""Measure how the C++ reference (meshcurv.reference.btm) differs from meshcurv's default pipeline.

Prints the two Markdown tables of the README section "Differences from the C++ reference":
one row per difference with its measured effect, and the accuracy of both against the analytic
curvature. Run from the repository root:

    PYTHONPATH=$PWD python bench/compat_differences.py [--time]

``--time`` also times both pipelines on a 100k-vertex torus (warm, best of 15).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import meshcurv
from meshcurv.reference import meshes
from meshcurv.reference.btm import btm_curvatures, btm_orient_faces


def rms(x) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def pct(mask) -> str:
    return f"{100.0 * np.count_nonzero(mask) / np.size(mask):.1f}%"


def obtuse_faces(V, F) -> np.ndarray:
    P = V[F]
    out = np.zeros(F.shape[0], bool)
    for c in range(3):
        u = P[:, (c + 1) % 3] - P[:, c]
        w = P[:, (c + 2) % 3] - P[:, c]
        out |= np.einsum("ij,ij->i", u, w) < 0
    return out


def angle_deg(a, b) -> np.ndarray:
    cos = np.einsum("ij,ij->i", a, b) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def measure(mesh: meshes.ExampleMesh) -> dict[str, str]:
    """One text cell per difference, plus the accuracy numbers."""
    V, F = mesh.vertices, mesh.faces
    ref = btm_curvatures(V, F)
    default = meshcurv.compute_curvatures(V, F)
    uniform = meshcurv.compute_curvatures(
        V, F, normal_weighting="uniform", fit_normal_weighting="uniform"
    )
    k1_ref, k2_ref, dir1_ref, _ = ref.by_value()
    cell: dict[str, str] = {}

    # normalize() threshold: harmless at unit scale, everything at 1/100 scale
    small = btm_curvatures(V * 0.01, F)
    small_lengths = np.linalg.norm(small.normal, axis=1)
    cell["normalize"] = (
        f"{pct(np.abs(np.linalg.norm(ref.normal, axis=1) - 1) > 1e-12)}; x0.01: "
        f"{pct(np.abs(small_lengths - 1) > 1e-12)} non-unit, {pct(small.fit_fallback)} k = 0"
    )
    angles = angle_deg(ref.normal, default.normals)
    cell["normals"] = f"{np.median(angles):.2f} / {angles.max():.2f} deg"
    ratio = ref.mixed_area / default.mixed_area
    cell["area"] = (
        f"{np.median(ratio):.3f} ({ratio.min():.2f}-{ratio.max():.2f}); "
        f"total {ref.mixed_area.sum() / default.mixed_area.sum():.3f}"
    )
    cell["obtuse"] = f"{pct(obtuse_faces(V, F))}"
    flipped = np.sign(ref.mean) == -np.sign(default.mean)
    cell["mean_sign"] = f"{pct(flipped)}"
    # the reference's <Laplace p, n> against the default cotangent Laplacian on the same normals
    lap_ref_n = 2.0 * ref.mean * ref.mixed_area
    lap_default_n = np.einsum("ij,ij->i", meshcurv.cotangent_laplacian(V, F) @ V, ref.normal)
    rel = np.abs(lap_ref_n - lap_default_n).max() / np.abs(lap_default_n).max()
    cell["cot"] = f"{rel:.0e}"
    k_diff = max(np.abs(k1_ref - uniform.k1).max(), np.abs(k2_ref - uniform.k2).max())
    cell["fit"] = f"{k_diff:.0e}"
    cell["fallback"] = (
        f"{np.count_nonzero(ref.fit_fallback)} / "
        f"{np.count_nonzero(default.flags & meshcurv.mesh.flags.FIT_FALLBACK)}"
    )
    gap = np.abs(k1_ref - k2_ref) > 1e-6 * np.abs(k1_ref).max()
    swapped = gap & (np.abs(np.einsum("ij,ij->i", dir1_ref, uniform.dir1)) < 0.5)
    cell["eigen"] = f"{pct(swapped)} ({np.count_nonzero(swapped)} v)"
    cell["order"] = f"{pct(ref.k_small > ref.k_large)}"
    scaled = btm_curvatures(V * 10.0, F)
    cell["sign_gauss"] = f"{pct(ref.sign_gauss == 0)}; x10: {pct(scaled.sign_gauss == 0)}"
    # a second copy wound inside-out, beside the first: face 0 cannot reach it
    shift = np.array([3.0 * np.ptp(V[:, 0]), 0.0, 0.0])
    V2 = np.concatenate([V, V + shift])
    F2 = np.concatenate([F, F[:, [0, 2, 1]] + V.shape[0]])
    oriented = btm_orient_faces(V2, F2)
    inverted = ~(oriented == np.concatenate([F, F + V.shape[0]])).all(axis=1)
    cell["orient"] = f"{pct(inverted)}"
    cell["degenerate"] = "-"
    cell["nonmanifold"] = "-"

    exact = mesh
    cell["acc_area"] = f"{np.median(ratio):.3f}"
    for key, ours_default, reference, truth in [
        ("K", default.gaussian, ref.gaussian, exact.gaussian),
        ("H", default.mean, -ref.mean, exact.mean),
        ("k1", default.k1, k1_ref, exact.k1),
        ("k2", default.k2, k2_ref, exact.k2),
    ]:
        cell[f"acc_{key}"] = (
            f"{rms(reference - truth):.4f} / {rms(ours_default - truth):.4f} "
            f"(rms {key} {rms(truth):.3f})"
        )
    return cell


ROWS = [
    (
        "normalize",
        "`normalize()` leaves vectors of length <= 1e-4 as they are (absolute threshold); "
        "meshcurv normalises at every scale",
        "non-unit reference normals, as given; scaled by 0.01: non-unit normals, fits giving k = 0",
    ),
    (
        "normals",
        "vertex normal = unweighted sum of face normals, also in the fit; meshcurv weights by "
        "corner angle, and the fit uses normals with Max's weights",
        "angle between the reference normal and meshcurv's angle-weighted one, median / max",
    ),
    (
        "area",
        "area term cot(P) PR^2 + cot(Q) PQ^2: cotangents paired with the wrong edges; "
        "meshcurv (Meyer et al. 2003) uses cot(Q) PR^2 + cot(R) PQ^2, areas tile the surface",
        "reference / Meyer area: median (range); total",
    ),
    (
        "obtuse",
        "obtuse face: area/4 at every corner; Meyer gives area/2 to the obtuse corner",
        "faces with an obtuse angle (effect included in row 3)",
    ),
    (
        "mean_sign",
        "H = +<Laplace p, n> / 2A (negative on a sphere); meshcurv H = -<Laplace p, n> / 2A",
        "vertices where the two H have opposite signs",
    ),
    (
        "cot",
        "cotangent from normalised edge vectors (not normalised below 1e-4); meshcurv "
        "u.v / norm(u x v)",
        "largest difference of <Laplace p, n>, relative (no effect at this scale)",
    ),
    (
        "fit",
        "frame t1 from (-ny, nx, 0) or (0, -nz, ny), Gaussian elimination; meshcurv: frame from "
        "the least-aligned axis, closed-form solve",
        "largest k difference against meshcurv's fit on unweighted normals (no effect)",
    ),
    (
        "fallback",
        "< 3 neighbours or pivot < 1e-12 (absolute): k = 0 and directions t1, t2; meshcurv: "
        "< 2 neighbours or a scale-free spread test, k = NaN and flag FIT_FALLBACK",
        "fallbacks, reference / meshcurv",
    ),
    (
        "eigen",
        "eigenvector (1, 0) when abs(s12) <= 1e-12 even if s22 > s11, so dir_small and "
        "dir_large are swapped there; meshcurv always pairs each k with its own direction",
        "vertices whose reference directions belong to the other curvature",
    ),
    (
        "order",
        "pair ordered by absolute value (k_small, k_large); meshcurv k1 >= k2 by value",
        "vertices with k_small > k_large (50% on the saddle)",
    ),
    (
        "sign_gauss",
        "sign_gauss = 0 where abs(K) < 0.02 (absolute, so scale-dependent); meshcurv "
        "shape_class uses a tolerance relative to the mean edge length",
        "vertices with sign 0; with the mesh scaled by 10",
    ),
    (
        "orient",
        "orientation pass: breadth-first from face 0 only, then the whole mesh flipped if its "
        "signed volume about the origin is negative; meshcurv never re-orients implicitly",
        "with an inside-out copy beside the mesh: faces left inverted",
    ),
    (
        "degenerate",
        "degenerate input: NaN areas, infinite cotangents, K = inf, k = 0; meshcurv skips "
        "degenerate faces and flags the vertices",
        "(none in these meshes; see `degenerate_test`)",
    ),
    (
        "nonmanifold",
        "an edge records its first two faces only: a non-manifold edge never makes a boundary; "
        "meshcurv counts every face and flags NON_MANIFOLD",
        "(none in these meshes)",
    ),
]


def print_tables(names, cells) -> None:
    print("| # | difference (reference; meshcurv) | measured | " + " | ".join(names) + " |")
    print("|" + "---|" * (3 + len(names)))
    for i, (key, difference, measured) in enumerate(ROWS, 1):
        effects = " | ".join(c[key] for c in cells)
        print(f"| {i} | {difference} | {measured} | {effects} |")
    print()
    print(
        "| RMS error against the analytic values: reference / meshcurv | "
        + " | ".join(names)
        + " |"
    )
    print("|" + "---|" * (1 + len(names)))
    print(
        "| median area ratio reference / Meyer | " + " | ".join(c["acc_area"] for c in cells) + " |"
    )
    for key in ("K", "H", "k1", "k2"):
        label = f"{key} (reference sign flipped)" if key == "H" else key
        print(f"| {label} | " + " | ".join(c[f"acc_{key}"] for c in cells) + " |")


def time_both(n_major=400, n_minor=250, repeats=15) -> None:
    mesh = meshes.torus(n_major, n_minor, diagonal="alternate", jitter=0.2)
    V, F = mesh.vertices, mesh.faces
    btm_curvatures(V, F)  # compile / load the cache
    meshcurv.compute_curvatures(V, F)
    for label, run in [
        ("btm_curvatures", lambda: btm_curvatures(V, F)),
        ("btm_curvatures(orient=True)", lambda: btm_curvatures(V, F, orient=True)),
        ("compute_curvatures", lambda: meshcurv.compute_curvatures(V, F)),
    ]:
        best = np.inf
        for _ in range(repeats):
            start = time.perf_counter()
            run()
            best = min(best, time.perf_counter() - start)
        print(f"{label:30s} {V.shape[0]} vertices: {best * 1e3:7.1f} ms (best of {repeats})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--time", action="store_true", help="also time both pipelines")
    args = parser.parse_args()
    examples = {
        "torus 40x20 (regular)": meshes.torus(40, 20, diagonal="alternate"),
        "torus 60x30 (jittered 0.2)": meshes.torus(60, 30, diagonal="alternate", jitter=0.2),
        "ellipsoid 3,2,1 (642 v)": meshes.ellipsoid(3, axes=(3.0, 2.0, 1.0)),
        "ellipsoid 3,2,1 (2562 v)": meshes.ellipsoid(4, axes=(3.0, 2.0, 1.0)),
    }
    with np.errstate(all="ignore"):
        cells = [measure(mesh) for mesh in examples.values()]
    print_tables(list(examples), cells)
    if args.time:
        print()
        time_both()


if __name__ == "__main__":
    main()
