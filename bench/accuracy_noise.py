"""Noisy tori: the default (noise-adaptive) jet against every fixed choice and the peers' fits.

Run from the repository root, with nothing else running (the times are one-thread medians)::

    PYTHONPATH=$PWD python bench/accuracy_noise.py            # 18k and 100k tori (minutes)
    PYTHONPATH=$PWD python bench/accuracy_noise.py --quick    # the 18k torus only, no pymeshlab

Torus R = 3, r = 1; every vertex moved along its normal by ``level * h * N(0, 1)`` (``h`` the
mean edge length, seed 7). Cells: RMS relative error of k1 and of k2 (the worse of the two),
as ``bench/accuracy.py`` defines it. Peers: libigl ``principal_curvature`` (2- and 5-ring),
pymeshlab's APSS curvature (filter scale 8) and its scale-dependent quadric (the best of
scales 3h, 6h, 12h); each pymeshlab call gives one of k1, k2, so each is run twice. Also: the
calibration of ``k_error`` (the share of vertices whose true error is at most twice the
estimate, and the ratio of the RMS true error to the RMS estimate), pointwise K and H against
the textbook ones on clean meshes, and the times at 100k with 1% noise. Writes
``bench/accuracy_noise.json`` and prints Markdown.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numba
import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "bench"))
sys.path.insert(0, str(REPO))

from accuracy import noisy, rel_errors  # noqa: E402
from common import machine_info, write_json  # noqa: E402

import meshcurv  # noqa: E402
from meshcurv.reference.meshes import ellipsoid, height_field, icosphere, torus  # noqa: E402

try:
    import igl
except ImportError:
    igl = None
try:
    import pymeshlab
except ImportError:
    pymeshlab = None

LEVELS = (0.0, 0.005, 0.01, 0.02)
SIZES = {"18,432": (192, 96), "100,352": (448, 224)}


def ours(**options):
    def run(mesh):
        c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces, **options)
        return c.k1, c.k2

    return run


def libigl(radius):
    def run(mesh):
        _, _, k1, k2, _ = igl.principal_curvature(mesh.vertices, mesh.faces, radius)
        return k1, k2

    return run


def _pymeshlab_pair(mesh, call):
    values = []
    for which in (0, 1):
        ms = pymeshlab.MeshSet()
        ms.add_mesh(pymeshlab.Mesh(mesh.vertices, mesh.faces))
        call(ms, which)
        values.append(np.array(ms.current_mesh().vertex_scalar_array()))
    return np.maximum(*values), np.minimum(*values)


def apss(scale):
    def run(mesh):
        return _pymeshlab_pair(
            mesh,
            lambda ms, w: ms.compute_curvature_and_color_apss_per_vertex(
                filterscale=scale, curvaturetype=("K1", "K2")[w]
            ),
        )

    return run


def scale_dependent_quadric(mesh, h):
    """The best of scales 3h, 6h, 12h (each pymeshlab call gives one field)."""
    best = None
    for factor in (3, 6, 12):
        k1, k2 = _pymeshlab_pair(
            mesh,
            lambda ms, w, s=factor * h: ms.compute_curvature_principal_directions_per_vertex(
                method="Scale Dependent Quadric Fitting",
                curvcolormethod=("Max Curvature", "Min Curvature")[w],
                scale=pymeshlab.PureValue(s),
                autoclean=False,
            ),
        )
        err = max(rel_errors(mesh, k1, k2))
        best = err if best is None else min(best, err)
    return best


def methods(quick):
    out = [
        ("default", ours()),
        ("fixed jet (`adapt_to_noise=False`)", ours(adapt_to_noise=False)),
        ("`quadric`", ours(estimator="quadric")),
        ("`lsq`", ours(estimator="lsq")),
        ("`rings=5, smooth_iterations=2`", ours(rings=5, smooth_iterations=2)),
    ]
    if igl is not None:
        out += [("libigl r2", libigl(2)), ("libigl r5", libigl(5))]
    if pymeshlab is not None and not quick:
        out.append(("pymeshlab APSS, scale 8", apss(8.0)))
    return out


def noise_rows(quick):
    rows, calibration = [], []
    sizes = {"18,432": SIZES["18,432"]} if quick else SIZES
    for label, grid in sizes.items():
        base = torus(*grid)
        h = meshcurv.compute_curvatures(base.vertices, base.faces, principal=False)
        h = h.mean_edge_length
        for level in LEVELS:
            mesh = noisy(base, level) if level else base
            cells = {}
            for name, run in methods(quick):
                cells[name] = max(rel_errors(mesh, *run(mesh)))
            if pymeshlab is not None and not quick:
                cells["pymeshlab scale-dependent quadric, best of 3h/6h/12h"] = (
                    scale_dependent_quadric(mesh, h)
                )
            rows.append({"vertices": label, "noise": level, "errors": cells})
            c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces)
            e = np.sqrt(((c.k1 - mesh.k1) ** 2 + (c.k2 - mesh.k2) ** 2) / 2)
            calibration.append(
                {
                    "vertices": label,
                    "noise": level,
                    "within_2x": float(np.mean(e <= 2.0 * c.k_error)),
                    "rms_ratio": float(np.sqrt(np.mean(e**2) / np.mean(c.k_error**2))),
                    "fit_radius": c.fit_radius,
                    "sensed_noise": c.noise,
                }
            )
            print(rows[-1], calibration[-1], flush=True)
    return rows, calibration


def kh_rows():
    """Textbook K, H against the fit's k1 k2, (k1 + k2) / 2 (RMS relative error)."""
    cases = [
        ("regular torus, 100k", torus(448, 224)),
        ("alternating-diagonal torus, 100k", torus(448, 224, diagonal="alternate")),
        ("jittered torus (30%), 100k", torus(448, 224, jitter=0.3, seed=1)),
        ("icosphere, 40k", icosphere(6)),
        ("ellipsoid (3, 2, 1), 41k", ellipsoid(6)),
        ("jittered saddle, 40k", height_field("saddle", 201, jitter=0.3)),
    ]
    out = []
    for label, mesh in cases:
        c = meshcurv.compute_curvatures(mesh.vertices, mesh.faces)
        inside = mesh.interior & c.usable
        K, H = mesh.k1 * mesh.k2, 0.5 * (mesh.k1 + mesh.k2)

        def rel(a, b, inside=inside):
            return float(np.sqrt(np.mean((a - b)[inside] ** 2) / np.mean(b[inside] ** 2)))

        curved = inside & (np.abs(H) > 0.1 * np.sqrt(np.mean(H[inside] ** 2)))
        out.append(
            {
                "mesh": label,
                "K angle defect": rel(c.gaussian, K),
                "K = k1 k2 (gaussian_fit)": rel(c.gaussian_fit, K),
                "H cotangent": rel(c.mean, H),
                "H = (k1 + k2) / 2 (mean_fit)": rel(c.mean_fit, H),
                "sign(H) != sign(mean_fit), curved vertices": float(
                    np.mean(np.sign(c.mean[curved]) != np.sign(c.mean_fit[curved]))
                ),
            }
        )
        print(out[-1], flush=True)
    return out


def timing(repeats=5):
    """One-thread medians at 100k, 1% noise, interleaved."""
    mesh = noisy(torus(448, 224), 0.01)
    calls = {
        "default": lambda: meshcurv.compute_curvatures(mesh.vertices, mesh.faces),
        "fixed jet": lambda: meshcurv.compute_curvatures(
            mesh.vertices, mesh.faces, adapt_to_noise=False
        ),
        "rings=5, smooth_iterations=2": lambda: meshcurv.compute_curvatures(
            mesh.vertices, mesh.faces, rings=5, smooth_iterations=2
        ),
    }
    if igl is not None:
        calls["libigl r5"] = lambda: igl.principal_curvature(mesh.vertices, mesh.faces, 5)
    for call in calls.values():
        call()
    times = {name: [] for name in calls}
    for _ in range(repeats):
        for name, call in calls.items():
            t = time.perf_counter()
            call()
            times[name].append(time.perf_counter() - t)
    clean = torus(448, 224)
    clean_calls = {
        "default, clean": lambda: meshcurv.compute_curvatures(clean.vertices, clean.faces),
        "fixed jet, clean": lambda: meshcurv.compute_curvatures(
            clean.vertices, clean.faces, adapt_to_noise=False
        ),
    }
    for call in clean_calls.values():
        call()
    for name in clean_calls:
        times[name] = []
    for _ in range(repeats):
        for name, call in clean_calls.items():
            t = time.perf_counter()
            call()
            times[name].append(time.perf_counter() - t)
    return {name: float(np.median(v)) for name, v in times.items()}


def markdown(rows, calibration, kh, times):
    names = list(rows[0]["errors"])
    lines = [
        "| vertices | noise | " + " | ".join(names) + " |",
        "|---:|---:|" + "---:|" * len(names),
    ]
    for r in rows:
        best_other = min(v for k, v in r["errors"].items() if k != "default")
        cells = []
        for k in names:
            v = r["errors"][k]
            text = f"{v:.4f}" if v >= 1e-3 else f"{v:.1e}"
            cells.append(f"**{text}**" if k == "default" and v <= best_other else text)
        lines.append(f"| {r['vertices']} | {r['noise']:.1%} h | " + " | ".join(cells) + " |")
    lines += [
        "",
        "| vertices | noise | sensed noise / h | patch radius / h | true error <= 2 k_error "
        "| RMS true error / RMS k_error |",
        "|---:|---:|---:|---:|---:|---:|",
    ]
    for c in calibration:
        lines.append(
            f"| {c['vertices']} | {c['noise']:.1%} | {c['sensed_noise']:.2e} | "
            f"{c['fit_radius']:g} | {c['within_2x']:.0%} | {c['rms_ratio']:.2f} |"
        )
    if kh:
        keys = [k for k in kh[0] if k != "mesh"]
        lines += ["", "| mesh | " + " | ".join(keys) + " |", "|---|" + "---:|" * len(keys)]
        for r in kh:
            lines.append(f"| {r['mesh']} | " + " | ".join(f"{r[k]:.2g}" for k in keys) + " |")
    if times:
        lines += ["", "| call, 100k torus, 1 thread | median s |", "|---|---:|"]
        lines += [f"| {k} | {v:.3f} |" for k, v in times.items()]
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="18k torus only, no pymeshlab")
    parser.add_argument("--out", default=str(REPO / "bench" / "accuracy_noise.json"))
    args = parser.parse_args(argv)
    numba.set_num_threads(1)
    load = os.getloadavg()[0]
    print(f"load average at start: {load:.2f}")
    times = {} if args.quick else timing()
    rows, calibration = noise_rows(args.quick)
    kh = [] if args.quick else kh_rows()
    print(markdown(rows, calibration, kh, times))
    if not args.quick:
        write_json(
            args.out,
            {
                "machine": machine_info(),
                "load": load,
                "rows": rows,
                "calibration": calibration,
                "kh": kh,
                "times": times,
            },
        )


if __name__ == "__main__":
    main()
