"""meshcurv against the libraries users have today: speed on the same meshes, and accuracy.

Every peer that is installed (``pip install ".[bench]"``) is timed in this process on the same
meshes as meshcurv, in the same run; peers that are missing are reported as such. A call whose
time, extrapolated linearly from the previous mesh size, would exceed ``--cap`` seconds (60) is
skipped and reported as too slow. Next to each time is the RMS error of what the peer computes
against the analytic curvature of the surface, so speed is never bought with accuracy.

What is timed, and how each peer's output is converted to meshcurv's conventions (H = +1/r on a
sphere with outward normals, K = 1/r^2, k1 >= k2; every peer below already follows that sign on
the test meshes, which was checked on a sphere and a torus):

libigl (``igl``)
    K: ``gaussian_curvature`` (the angle defect, integrated) divided by the diagonal of
    ``massmatrix(..., MASSMATRIX_TYPE_VORONOI)``. H: ``cotmatrix`` L, the same mass matrix M
    and ``per_vertex_normals`` n: ``H = <-(L V) / (2 M_ii), n>`` (L V is the Laplacian of the
    positions, -2 H n A). ``K + H`` does both with one mass matrix. Principal:
    ``principal_curvature(V, F)`` with its defaults (quadric fit on a 5-ring); ``PV1, PV2`` are
    k1, k2.
trimesh
    K: ``Trimesh(V, F, process=False).vertex_defects`` (angle defect) divided by the barycentric
    vertex area (a third of the incident face areas). H:
    ``curvature.discrete_mean_curvature_measure(mesh, V, r)`` integrates H over a ball of radius
    r; it is divided by pi r^2 (the area of a small disc) with r = 2 mean edge lengths.
VTK (``pyvista.PolyData.curvature``)
    ``"gaussian"``, ``"mean"``, ``"maximum"``, ``"minimum"`` as returned (vtkCurvatures; k1, k2
    come from K and H, without directions). The PolyData is built outside the timed region.
pymeshlab
    ``compute_scalar_by_discrete_curvature_per_vertex`` with ``"Gaussian Curvature"`` /
    ``"Mean Curvature"`` (Meyer et al. 2003, like meshcurv), read from the vertex quality. The
    MeshSet is built outside the timed region.

meshcurv's times for the same work: K -> ``gaussian_curvature``, H -> ``mean_curvature``,
K + H -> ``compute_curvatures(principal=False)``, principal -> ``compute_curvatures`` (which also
returns K, H and everything else). Ratios are peer time / meshcurv time (> 1: meshcurv faster),
against meshcurv with 1 thread and with all threads. ``cpu/wall`` shows whether a peer used
more than one core. Run ``python bench/bench_peers.py``.
"""

from __future__ import annotations

import argparse
import importlib
import warnings
from functools import partial

import numba
import numpy as np
from common import describe_case, machine_info, make_case, ms, rms_error, time_calls, write_json

import meshcurv

# --- peers: each method maps (V, F) -> setup state -> {quantity: array} --------------------------


def _igl():
    import igl

    def mass(V, F):
        return igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_VORONOI).diagonal()

    def gaussian(V, F, M=None):
        return igl.gaussian_curvature(V, F) / (mass(V, F) if M is None else M)

    def mean(V, F, M=None):
        M = mass(V, F) if M is None else M
        HN = -(igl.cotmatrix(V, F) @ V) / (2.0 * M[:, None])
        return np.einsum("ij,ij->i", HN, igl.per_vertex_normals(V, F))

    def both(V, F):
        M = mass(V, F)
        return {"K": gaussian(V, F, M), "H": mean(V, F, M)}

    def principal(V, F):
        _, _, pv1, pv2, _ = igl.principal_curvature(V, F)
        return {"k1": pv1, "k2": pv2}

    return {
        "K": lambda V, F: {"K": gaussian(V, F)},
        "H": lambda V, F: {"H": mean(V, F)},
        "K + H": both,
        "principal": principal,
    }, None


def _trimesh():
    import trimesh

    def gaussian(V, F):
        mesh = trimesh.Trimesh(V, F, process=False)
        area = np.bincount(F.ravel(), np.repeat(mesh.area_faces / 3.0, 3), minlength=len(V))
        return {"K": mesh.vertex_defects / area}

    def mean(V, F):
        mesh = trimesh.Trimesh(V, F, process=False)
        r = 2.0 * mesh.edges_unique_length.mean()
        measure = trimesh.curvature.discrete_mean_curvature_measure(mesh, V, r)
        return {"H": measure / (np.pi * r * r)}

    return {"K": gaussian, "H": mean}, None


def _vtk():
    import pyvista as pv

    def polydata(V, F):
        cells = np.hstack([np.full((F.shape[0], 1), 3, np.int64), F]).ravel()
        return pv.PolyData(V, cells)

    def run(*quantities):
        names = {"K": "gaussian", "H": "mean", "k1": "maximum", "k2": "minimum"}

        def method(pd):
            return {q: np.asarray(pd.curvature(names[q])) for q in quantities}

        return method

    return {
        "K": run("K"),
        "H": run("H"),
        "K + H": run("K", "H"),
        "k1, k2 (from K, H)": run("k1", "k2"),
    }, polydata


def _pymeshlab():
    import pymeshlab

    def meshset(V, F):
        ms_ = pymeshlab.MeshSet()
        ms_.add_mesh(pymeshlab.Mesh(V, F))
        return ms_

    def run(*quantities):
        names = {"K": "Gaussian Curvature", "H": "Mean Curvature"}

        def method(ms_):
            out = {}
            for q in quantities:
                ms_.compute_scalar_by_discrete_curvature_per_vertex(curvaturetype=names[q])
                out[q] = np.array(ms_.current_mesh().vertex_scalar_array())
            return out

        return method

    return {"K": run("K"), "H": run("H"), "K + H": run("K", "H")}, meshset


PEERS = {
    "libigl": ("igl", _igl),
    "trimesh": ("trimesh", _trimesh),
    "VTK (pyvista)": ("pyvista", _vtk),
    "pymeshlab": ("pymeshlab", _pymeshlab),
}

#: which meshcurv call does the same work as a peer method
MESHCURV_EQUIVALENT = {
    "K": "K",
    "H": "H",
    "K + H": "K + H",
    "principal": "everything",
    "k1, k2 (from K, H)": "everything",
}


def peer_version(module: str) -> str | None:
    """Installed version of a peer, or None."""
    try:
        from importlib.metadata import version

        dist = {"igl": "libigl", "pyvista": "pyvista"}.get(module, module)
        return version(dist)
    except Exception:  # noqa: BLE001 - any failure means "not installed"
        return None


def load_peers() -> tuple[dict, dict]:
    """``{peer: (methods, setup)}`` for the installed peers, and the reasons for the others."""
    available, missing = {}, {}
    for peer, (module, factory) in PEERS.items():
        try:
            importlib.import_module(module)
            available[peer] = factory()
        except Exception as exc:  # noqa: BLE001 - ImportError, or a broken binary wheel
            missing[peer] = f"not available: {type(exc).__name__}: {exc}"
    return available, missing


# --- meshcurv's own numbers -----------------------------------------------------------------------


def meshcurv_methods():
    """The meshcurv calls compared with the peers."""

    def everything(V, F):
        c = meshcurv.compute_curvatures(V, F)
        return {"K": c.gaussian, "H": c.mean, "k1": c.k1, "k2": c.k2}

    def both(V, F):
        c = meshcurv.compute_curvatures(V, F, principal=False)
        return {"K": c.gaussian, "H": c.mean}

    return {
        "K": lambda V, F: {"K": meshcurv.gaussian_curvature(V, F)},
        "H": lambda V, F: {"H": meshcurv.mean_curvature(V, F)},
        "K + H": both,
        "everything": everything,
    }


def _repeats(seconds: float) -> int:
    return 7 if seconds < 0.5 else 3 if seconds < 10 else 1


def accuracy(out: dict, mesh) -> dict:
    """Relative RMS error of each returned quantity against the analytic values."""
    exact = {"K": mesh.gaussian, "H": mesh.mean, "k1": mesh.k1, "k2": mesh.k2}
    return {q: rms_error(v, exact[q], mesh.interior) for q, v in out.items()}


def _measure(call) -> dict:
    """Time ``call()``: once, then (if that was short) the median of more calls."""
    first = time_calls(lambda _: call(), 1, warmup=0)
    reps = _repeats(first["median_s"])
    return time_calls(lambda _: call(), reps, warmup=0) if reps > 1 else first


def bench_mesh(name: str, peers: dict, history: dict, cap: float) -> dict:
    """Every peer method and the meshcurv equivalents on one mesh."""
    mesh = make_case(name)
    V, F = mesh.vertices, mesh.faces
    n = mesh.n_vertices
    result = {
        "mesh": name,
        "description": describe_case(name),
        "n_vertices": n,
        "meshcurv": {},
        "peers": {},
    }
    thread_counts = sorted({1, numba.config.NUMBA_NUM_THREADS})
    for method, fn in meshcurv_methods().items():
        call = partial(fn, V, F)
        entry = {"error": accuracy(call(), mesh), "threads": {}}
        for nt in thread_counts:
            numba.set_num_threads(nt)
            call()  # warm-up at this thread count
            entry["threads"][str(nt)] = _measure(call)
        result["meshcurv"][method] = entry
    numba.set_num_threads(max(thread_counts))
    for peer, (methods, setup) in peers.items():
        result["peers"][peer] = {}
        for method, fn in methods.items():
            key = (peer, method)
            if key in history:
                previous_n, previous_s = history[key]
                estimate = previous_s * n / previous_n
                if estimate > cap:
                    result["peers"][peer][method] = {
                        "skipped": f"too slow (about {estimate:.0f} s estimated from "
                        f"{previous_s:.1f} s at {previous_n:,} vertices; cap {cap:.0f} s)"
                    }
                    continue
            call = partial(fn, setup(V, F)) if setup else partial(fn, V, F)
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    timing = _measure(call)
                    out = call()
            except Exception as exc:  # noqa: BLE001 - report a peer's failure, keep going
                result["peers"][peer][method] = {"skipped": f"failed: {type(exc).__name__}: {exc}"}
                continue
            history[key] = (n, timing["median_s"])
            same = result["meshcurv"][MESHCURV_EQUIVALENT[method]]["threads"]
            result["peers"][peer][method] = {
                "time": timing,
                "error": accuracy(out, mesh),
                "meshcurv_equivalent": MESHCURV_EQUIVALENT[method],
                "ratio": {nt: timing["median_s"] / same[nt]["median_s"] for nt in same},
            }
    return result


def table(results: list[dict]) -> str:
    """Markdown: per mesh, meshcurv's rows then every peer method."""
    from common import markdown_table

    header = [
        "mesh",
        "tool",
        "computes",
        "time ms",
        "cpu/wall",
        "peer / meshcurv (1 thr)",
        "peer / meshcurv (all)",
        "RMS error K",
        "H",
        "k1",
        "k2",
    ]

    def errors(err):
        return [
            f"{100 * err[q]['relative']:.3g} %" if q in err else "" for q in ("K", "H", "k1", "k2")
        ]

    rows = []
    for r in results:
        for method, entry in r["meshcurv"].items():
            t1 = entry["threads"]["1"]
            tall = entry["threads"][max(entry["threads"], key=int)]
            rows.append(
                [
                    r["mesh"],
                    "**meshcurv**",
                    method,
                    f"{ms(t1['median_s'])} / {ms(tall['median_s'])} (1 / all thr)",
                    f"{t1['cpu_per_wall']:.1f}",
                    "",
                    "",
                    *errors(entry["error"]),
                ]
            )
        for peer, methods in r["peers"].items():
            for method, entry in methods.items():
                if "skipped" in entry:
                    rows.append(
                        [r["mesh"], peer, method, f"skipped: {entry['skipped']}"] + [""] * 7
                    )
                    continue
                ratios = entry["ratio"]
                rows.append(
                    [
                        r["mesh"],
                        peer,
                        method,
                        ms(entry["time"]["median_s"]),
                        f"{entry['time']['cpu_per_wall']:.1f}",
                        f"{ratios['1']:.1f}",
                        f"{ratios[max(ratios, key=int)]:.1f}",
                        *errors(entry["error"]),
                    ]
                )
    return markdown_table(header, rows)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="write the results as JSON to this path")
    parser.add_argument(
        "--meshes",
        nargs="+",
        default=["sphere-10k", "sphere-100k", "sphere-1M", "torus-10k", "torus-100k", "torus-1M"],
    )
    parser.add_argument("--cap", type=float, default=60.0, help="skip calls estimated longer (s)")
    args = parser.parse_args(argv)
    meshcurv.warmup()
    peers, missing = load_peers()
    history: dict = {}
    results = []
    for name in args.meshes:
        results.append(bench_mesh(name, peers, history, args.cap))
        print(f"{name} done")
    versions = {peer: peer_version(module) for peer, (module, _) in PEERS.items()}
    out = {"machine": machine_info(), "versions": versions, "missing": missing, "cases": results}
    print(table(results))
    for peer, why in missing.items():
        print(f"{peer}: {why}")
    if args.out:
        write_json(args.out, out)
    return out


if __name__ == "__main__":
    main()
