"""Which library reads which file correctly: meshio, trimesh, plyfile and meshcurv on the corpus.

Runs every reader on every file of tests/data/corpus/ (each reader in its own process, each file
with a 10 s alarm so that a reader that loops is recorded as ``hang`` instead of blocking) and
compares with cases.json:

* ``ok``: the file's vertices (order and count) and the expected triangles;
* ``ok*``: same vertices and the same number of triangles, another triangulation of polygons;
* ``wrong``: a mesh that differs (vertex count, order or faces);
* ``error``: an exception on a file that is valid;
* ``rejects``: an exception on a file that is broken (what it should do);
* ``silent``: a mesh from a broken file (cut off, index 0 ...);
* ``hang``: still running after 10 s.

Usage: ``python bench/bench_readers.py`` (prints a table, writes bench/readers.json);
``python bench/bench_readers.py --speed [--size 1M]`` times reading one large OBJ, OFF, binary
PLY and binary STL with each library (median of 3 runs; writes bench/readers_speed.json).
trimesh is run with ``process=False`` (no merging or reordering); plyfile gives only the raw
elements, turned into a mesh here the way meshcurv does it (faces fanned, tristrips expanded).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
CORPUS = REPO / "tests" / "data" / "corpus"

CHILD = r"""
import json, signal, sys, warnings
from pathlib import Path
import numpy as np
sys.path.insert(0, sys.argv[3])
warnings.simplefilter("ignore")
reader, corpus = sys.argv[1], Path(sys.argv[2])
cases = json.loads((corpus / "cases.json").read_text())

def alarm(*_):
    raise TimeoutError

signal.signal(signal.SIGALRM, alarm)

def read(path):
    if reader == "meshcurv":
        from meshcurv.io import read_mesh
        return read_mesh(path)
    if reader == "meshio":
        import meshio
        from meshcurv.io import cells_to_triangles
        m = meshio.read(path)
        return m.points, cells_to_triangles(m.cells)
    if reader == "trimesh":
        import trimesh
        m = trimesh.load(path, process=False, force="mesh")
        return m.vertices, m.faces
    if reader == "plyfile":
        import plyfile
        from meshcurv.io.convert import polygons_to_triangles
        from meshcurv.io.ply import strip_triangles
        d = plyfile.PlyData.read(str(path))
        v = d["vertex"].data
        V = np.column_stack([v["x"], v["y"], v["z"]])
        parts = []
        names = [e.name for e in d.elements]
        for el in ("face", "tristrips"):
            if el not in names:
                continue
            col = [p.name for p in d[el].properties if p.name in ("vertex_indices", "vertex_index")]
            rows = d[el].data[col[0]]
            if el == "face":
                sizes = [len(r) for r in rows]
                parts.append(polygons_to_triangles(sizes, np.concatenate(rows), "x"))
            else:
                parts.append(strip_triangles(np.concatenate(rows)))
        return V, np.concatenate(parts)
    raise SystemExit(f"unknown reader {reader}")

out = {}
for name, want in sorted(cases.items()):
    if reader == "plyfile" and not name.endswith(".ply"):
        continue
    if reader == "trimesh" and name.endswith(".npz"):
        continue
    signal.alarm(10)
    try:
        V, F = read(corpus / name)
        signal.alarm(0)
        V, F = np.asarray(V, float), np.asarray(F, np.int64)
        if "error" in want:
            out[name] = f"silent ({len(V)} v, {len(F)} f)"
        else:
            WV, WF = np.asarray(want["vertices"]), np.asarray(want["faces"])
            if V.shape == WV.shape and np.array_equal(V, WV):
                if F.shape == WF.shape and np.array_equal(F, WF):
                    out[name] = "ok"
                elif F.shape == WF.shape:
                    out[name] = "ok*"
                else:
                    out[name] = f"wrong ({len(F)} of {len(WF)} f)"
            else:
                out[name] = f"wrong ({len(V)} of {len(WV)} v)"
    except TimeoutError:
        out[name] = "hang"
    except BaseException as exc:
        signal.alarm(0)
        kind = "rejects" if "error" in want else "error"
        out[name] = f"{kind}: {type(exc).__name__}: {' '.join(str(exc).split())[:70]}"
print(json.dumps(out))
"""

READERS = ["meshcurv", "meshio", "trimesh", "plyfile"]


def speed(size: str) -> None:
    import statistics
    import tempfile
    import time
    import warnings

    import numpy as np

    sys.path.insert(0, str(REPO / "bench"))
    import meshio
    import trimesh
    from common import SIZES, geodesic_sphere

    from meshcurv.io import cells_to_triangles, read_mesh

    mesh = geodesic_sphere(SIZES[size]["frequency"])
    V, F = mesh.vertices, mesh.faces
    tmp = Path(tempfile.mkdtemp())
    files = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        obj = tmp / "big.obj"
        with open(obj, "w") as fh:
            np.savetxt(fh, V, fmt="v %.17g %.17g %.17g")
            np.savetxt(fh, F + 1, fmt="f %d %d %d")
        files["obj"] = obj
        off = tmp / "big.off"
        with open(off, "w") as fh:
            fh.write(f"OFF\n{len(V)} {len(F)} 0\n")
            np.savetxt(fh, V, fmt="%.17g %.17g %.17g")
            np.savetxt(fh, np.column_stack([np.full(len(F), 3), F]), fmt="%d %d %d %d")
        files["off"] = off
        files["ply"] = tmp / "big.ply"
        meshio.write(files["ply"], meshio.Mesh(V, [("triangle", F)]), binary=True)
        files["stl"] = tmp / "big.stl"
        meshio.write(files["stl"], meshio.Mesh(V, [("triangle", F)]), binary=True)

    def with_meshio(path):
        m = meshio.read(path)
        return m.points, cells_to_triangles(m.cells)

    def with_trimesh(path):
        m = trimesh.load(path, process=False, force="mesh")
        return m.vertices, m.faces

    readers = {"meshcurv": read_mesh, "meshio": with_meshio, "trimesh": with_trimesh}
    out = {"size": size, "n_vertices": int(len(V)), "n_faces": int(len(F)), "seconds": {}}
    print(f"reading a {len(V)}-vertex, {len(F)}-face mesh (median of 3 runs, seconds)")
    print(f"{'format':<8}" + "".join(f"{r:>12}" for r in readers))
    for fmt, path in files.items():
        row = {}
        for name, reader in readers.items():
            times = []
            for _ in range(3):
                t0 = time.perf_counter()
                try:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        reader(path)
                except Exception:  # noqa: BLE001 - a reader that fails on this file
                    times = None
                    break
                times.append(time.perf_counter() - t0)
            row[name] = statistics.median(times) if times else None
        out["seconds"][fmt] = row
        cells = "".join(f"{v:>12.2f}" if v is not None else f"{'fails':>12}" for v in row.values())
        print(f"{fmt:<8}{cells}")
    from meshcurv.io import weld

    soup_V, soup_F = V[F].reshape(-1, 3), np.arange(3 * len(F)).reshape(-1, 3)
    out["weld_seconds"] = {}
    for label, (WV, WF) in {"mesh": (V, F), "soup": (soup_V, soup_F)}.items():
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            result = weld(WV, WF, 1e-9)
            times.append(time.perf_counter() - t0)
        out["weld_seconds"][label] = statistics.median(times)
        print(
            f"weld(tol=1e-9) of the {label} ({len(WV)} vertices -> {len(result.vertices)}): "
            f"{statistics.median(times):.2f} s"
        )
    (REPO / "bench" / "readers_speed.json").write_text(json.dumps(out, indent=1) + "\n")


def main() -> None:
    if "--speed" in sys.argv:
        size = sys.argv[sys.argv.index("--size") + 1] if "--size" in sys.argv else "1M"
        speed(size)
        return
    results = {}
    for reader in READERS:
        proc = subprocess.run(
            [sys.executable, "-c", CHILD, reader, str(CORPUS), str(REPO)],
            capture_output=True,
            text=True,
            timeout=900,
        )
        if proc.returncode != 0:
            print(f"{reader}: failed to run: {proc.stderr.strip()[-300:]}")
            continue
        results[reader] = json.loads(proc.stdout.strip().splitlines()[-1])
    cases = json.loads((CORPUS / "cases.json").read_text())
    names = sorted(cases)
    width = max(map(len, names))
    print(f"{'file':<{width}}  " + "  ".join(f"{r:<12}" for r in results))
    for name in names:
        cells = [results[r].get(name, "-").split(":")[0][:12] for r in results]
        print(f"{name:<{width}}  " + "  ".join(f"{c:<12}" for c in cells))
    print()
    for r in results:
        good = sum(v.startswith(("ok", "rejects")) for v in results[r].values())
        print(f"{r}: {good} of {len(results[r])} files read correctly or rejected")
    (REPO / "bench" / "readers.json").write_text(json.dumps(results, indent=1) + "\n")


if __name__ == "__main__":
    main()
