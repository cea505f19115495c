"""Curvature of many mesh files: one task per file, on a Dask cluster or in this process.

:func:`compute_files` reads each mesh, computes its curvature with
:func:`meshcurv.compute_curvatures`, writes the fields with :func:`meshcurv.write_fields` and
returns one summary row per input; ``meshcurv compute IN... -o OUTDIR --workers N`` (a local
cluster of N processes) or ``--scheduler ADDRESS`` (an existing cluster) runs it from the shell.

* **Tasks carry file paths**, never arrays: a worker reads its file, writes its output and sends
  back one small row, so neither the scheduler nor this process ever holds mesh data.
* **Summary.** Every run writes ``OUTDIR/summary.csv`` (and ``summary.parquet`` when pyarrow is
  installed): path, status (``ok``, ``failed: <reason>``, ``skipped``), vertices, faces,
  components, genus, boundary loops, flagged-vertex counts, percentiles of K, H, k1, k2 over the
  interior vertices, the area-weighted mean shape index and normalised curvedness and the shape
  descriptor (:mod:`meshcurv.applications.shape_analysis`), wall time, output path. A bad file
  is a failed row, never a stopped batch.
* **Resume.** The summary is written row by row as files finish (flushed, so a killed run
  loses no finished file) and records, for each output, its size and a fingerprint of the
  options that made it. An input is skipped only when the summary recorded its output as
  complete (status ``ok``, same size, same options) and the output is newer than the input;
  its row is carried over. ``force=True`` recomputes everything.
* **Never a foreign file.** An existing output that the summary did not record as complete
  (another program's file, a truncated or edited one) is not replaced without
  ``overwrite=True``: its input gets a failed row saying so, and the file is left as it is.
* **Faults.** A worker process that dies in the middle of a file leaves at most a temporary
  ``.NAME.*.part`` file, which is removed; Dask runs the file again on another worker. The files
  of workers that died are run again one at a time at the end, so a file that kills workers
  fails alone and another file that was on the same worker is computed.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import os
import sys
import time
import uuid
import warnings
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ._dask import completed_on_client, progress_bar

__all__ = ["SUMMARY_COLUMNS", "compute_files", "output_paths", "read_summary"]

#: Percentiles of K, H, k1, k2 in the summary (over interior vertices with finite values).
PERCENTILES = (5, 50, 95)
_CURVATURES = (("gaussian", "K"), ("mean", "H"), ("k1", "k1"), ("k2", "k2"))


def _flag_columns() -> list[str]:
    from ..mesh.flags import FLAG_NAMES

    return [f"n_{name.lower()}" for name in FLAG_NAMES.values()]


#: Shape analysis (:mod:`meshcurv.applications.shape_analysis`): area-weighted means of the shape
#: index and the normalised curvedness over the usable vertices, and the descriptor as text
#: (:meth:`.ShapeDescriptor.to_text`).
_SHAPE_COLUMNS = ("shape_index_mean", "curvedness_mean", "shape_descriptor")

#: Columns of ``summary.csv``, in order.
SUMMARY_COLUMNS: tuple[str, ...] = (
    "path",
    "status",
    "vertices",
    "faces",
    "components",
    "genus",
    "boundary_loops",
    "flagged_vertices",
    *_flag_columns(),
    *(f"{label}_p{p}" for _, label in _CURVATURES for p in PERCENTILES),
    *_SHAPE_COLUMNS,
    "seconds",
    "output",
    "output_bytes",
    "options",
)
_INT_COLUMNS = {
    "vertices", "faces", "components", "genus", "boundary_loops", "flagged_vertices",
    "output_bytes",
}  # fmt: skip
_INT_COLUMNS |= set(_flag_columns())
_FLOAT_COLUMNS = {f"{label}_p{p}" for _, label in _CURVATURES for p in PERCENTILES} | {
    "seconds", "shape_index_mean", "curvedness_mean",
}  # fmt: skip


# --------------------------------------------------------------------------------------------
# where outputs go
# --------------------------------------------------------------------------------------------


def output_paths(inputs: Sequence[str | os.PathLike], out_dir: str | os.PathLike, fmt: str = "ply"):
    """``OUTDIR/STEM.FMT`` for each input; inputs sharing a stem keep their suffix in the name.

    A name that would be one of the inputs (or another input's target) takes the next free
    ``_2``, ``_3``, ... suffix, so no input is ever written over.

    Examples
    --------
    >>> [p.name for p in output_paths(["a/x.stl", "b/x.obj", "c/y.ply"], "out", "npz")]
    ['x_stl.npz', 'x_obj.npz', 'y.npz']
    """
    out_dir = Path(out_dir)
    inputs = [Path(p) for p in inputs]
    stems = [p.stem for p in inputs]
    ext = "." + fmt.lstrip(".")
    used = {p.resolve() for p in inputs}  # a target never names any input
    paths = []
    for p in inputs:
        base = p.stem if stems.count(p.stem) == 1 else p.name.replace(".", "_")
        target, k = out_dir / (base + ext), 2
        while target.resolve() in used:
            target, k = out_dir / f"{base}_{k}{ext}", k + 1
        used.add(target.resolve())
        paths.append(target)
    return paths


# --------------------------------------------------------------------------------------------
# one file (runs on a worker)
# --------------------------------------------------------------------------------------------


def _one_line(exc: BaseException) -> str:
    if isinstance(exc, OSError) and exc.strerror:
        text = exc.strerror + (f": {exc.filename}" if exc.filename else "")
    else:
        text = str(exc) or type(exc).__name__
    from ..io import MissingDependencyError

    if not isinstance(exc, (ValueError, TypeError, OSError, MissingDependencyError)):
        text = f"{type(exc).__name__}: {text}"
    return " ".join(text.split())


def _empty_row(path: str, output: str, status: str) -> dict:
    row: dict[str, Any] = dict.fromkeys(SUMMARY_COLUMNS)
    row.update(path=path, status=status, output=output)
    return row


def _stats(row: dict, c, n_faces: int, topology: tuple) -> None:
    """Fill the summary row of one mesh from its curvatures and its component topology."""
    from ..mesh.flags import FLAG_NAMES, ISOLATED

    n_components, component_genus, n_boundary_loops = topology
    row["vertices"] = int(c.gaussian.shape[0])
    row["faces"] = int(n_faces)
    row["components"] = int(n_components)
    genus = np.asarray(component_genus)
    row["genus"] = int(genus.sum()) if genus.size and np.all(genus >= 0) else None
    row["boundary_loops"] = int(n_boundary_loops)
    row["flagged_vertices"] = int(np.count_nonzero(c.flags))
    for bit, name in FLAG_NAMES.items():
        row[f"n_{name.lower()}"] = int(np.count_nonzero(c.flags & bit))
    interior = ~c.is_boundary & ((c.flags & ISOLATED) == 0)
    for attr, label in _CURVATURES:
        values = getattr(c, attr, None)
        v = None if values is None else values[interior & np.isfinite(values)]
        q = np.percentile(v, PERCENTILES) if v is not None and v.size else [None] * 3
        for p, x in zip(PERCENTILES, q, strict=True):
            row[f"{label}_p{p}"] = None if x is None else float(x)
    _shape_stats(row, c)


def _shape_stats(row: dict, c) -> None:
    """The shape-analysis columns (None without ``k1, k2`` or without a usable vertex)."""
    from ..applications.shape_analysis import shape_descriptor, shape_distribution

    if c.k1 is None:
        return
    try:
        dist = shape_distribution(None, None, curvatures=c)
    except ValueError:
        return
    row["shape_index_mean"], row["curvedness_mean"] = dist.mean()
    row["shape_descriptor"] = shape_descriptor(dist).to_text()


def _with_radius(options: dict, relative_radius: float | None, V, F) -> dict:
    """``options`` with ``radius`` = ``relative_radius`` times this mesh's mean edge length."""
    if relative_radius is None:
        return options
    from ..api import mean_edge_length

    h = mean_edge_length(V, F)
    if not (math.isfinite(h) and h > 0):
        raise ValueError(
            f"relative_radius {relative_radius:g}: the mean edge length h of this mesh is {h:g}; "
            "give an absolute radius instead"
        )
    return {**options, "radius": relative_radius * h}


def warm_kernels(options: dict, threads: int | None = None) -> float:
    """Load (or compile) the kernels a batch's files will use; the seconds it took.

    Run once on every worker when a batch starts (``client.run``), so that a worker's first
    file costs what its later files cost: one call on a small mesh (the serial kernels) and one
    on a mesh of ``meshcurv._jit.SERIAL_BELOW`` vertices (the parallel ones), with the
    batch's options. Nothing to load when the kernels run as plain Python
    (``NUMBA_DISABLE_JIT=1``): then it returns 0 at once.
    """
    import warnings

    import numba

    if numba.config.DISABLE_JIT:
        return 0.0
    import meshcurv
    from meshcurv._jit import SERIAL_BELOW, limit_threads
    from meshcurv.reference.meshes import torus

    t0 = time.perf_counter()
    side = int(math.ceil(math.sqrt(SERIAL_BELOW / 2)))
    with warnings.catch_warnings(), limit_threads(threads):
        warnings.simplefilter("ignore")
        for mesh in (torus(12, 6), torus(2 * side, side)):
            meshcurv.compute_curvatures(mesh.vertices, mesh.faces, **options)
    return time.perf_counter() - t0


def stopping(exc: BaseException) -> BaseException | None:
    """The interrupt (Ctrl-C, :class:`Terminated`) behind ``exc``, or None.

    Numba reports an exception raised by a signal handler during a compiled kernel as a
    ``SystemError`` whose cause is that exception; the chain is followed (loops stop it).
    """
    seen = set()
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        if not isinstance(exc, Exception):
            return exc
        exc = exc.__cause__ or exc.__context__
    return None


def process_file(task: dict) -> dict:
    """Read, compute, write one file; return its summary row (never raises for a bad file)."""
    import meshcurv
    from meshcurv._jit import limit_threads
    from meshcurv._validate import check_mesh
    from meshcurv.io import curvature_fields
    from meshcurv.mesh.adjacency import adjacency_from_checked_faces
    from meshcurv.report import component_topology

    t0 = time.perf_counter()
    row = _empty_row(task["path"], task["output"], "ok")
    caught: list = []
    try:
        with warnings.catch_warnings(record=True) as caught, limit_threads(task.get("threads")):
            warnings.simplefilter("always")  # conversion and orientation notes: row["warnings"]
            V, F = meshcurv.read_mesh(
                task["path"], weld=task.get("weld") or 0.0, weld_stl=task.get("weld_stl", True)
            )
            if task.get("orient"):
                F = meshcurv.orient_faces(V, F).faces
            V, F = check_mesh(V, F)
            adj = adjacency_from_checked_faces(F, V.shape[0])  # one adjacency for both uses
            options = _with_radius(task["options"], task.get("relative_radius"), V, F)
            c = meshcurv.compute_curvatures(V, F, adjacency=adj, **options)
        topology = component_topology(V, F, adj)
        fields = curvature_fields(c, task.get("quantities"))
        meshcurv.write_fields(task["output"], V, F, fields, overwrite=True)
        _stats(row, c, F.shape[0], topology)
        row["output_bytes"] = os.path.getsize(task["output"])
        row["options"] = task.get("fingerprint")
    except Exception as exc:  # a bad file is a failed row, never a stopped batch
        stop = stopping(exc)
        if stop is not None:  # Ctrl-C or SIGTERM inside a compiled kernel: stop the batch
            raise stop from None
        row = _empty_row(task["path"], task["output"], f"failed: {_one_line(exc)}")
    row["seconds"] = time.perf_counter() - t0
    row["warnings"] = [(w.category, str(w.message)) for w in caught]  # see _warn_again
    return row


# --------------------------------------------------------------------------------------------
# the summary
# --------------------------------------------------------------------------------------------


def _parse(column: str, text: str):
    if text == "":
        return None
    if column in _INT_COLUMNS:
        return int(text)
    if column in _FLOAT_COLUMNS:
        return float(text)
    return text


def read_summary(path: str | os.PathLike) -> list[dict]:
    """The rows of a ``summary.csv`` written by :func:`compute_files` (numbers as numbers)."""
    with open(path, newline="") as fh:
        return [{k: _parse(k, v) for k, v in r.items()} for r in csv.DictReader(fh)]


def _format(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    return str(value)


def _write_csv(target: Path, rows: list[dict]) -> None:
    from ..io import atomic_path

    with atomic_path(target) as tmp:
        with open(tmp, "w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(SUMMARY_COLUMNS)
            for row in rows:
                writer.writerow([_format(row.get(c)) for c in SUMMARY_COLUMNS])


class SummaryJournal:
    """``summary.csv`` written as the batch goes, so a killed run loses no finished row.

    The known rows (skipped, refused) first, then one row per file as it finishes, each
    flushed to the operating system.
    """

    def __init__(self, out_dir: os.PathLike, known: list[dict]):
        self.path = Path(out_dir) / "summary.csv"
        _write_csv(self.path, known)
        self._fh = open(self.path, "a", newline="")  # noqa: SIM115 - closed in close()
        self._writer = csv.writer(self._fh)

    def add(self, row: dict) -> None:
        """Append one finished file's row and flush it."""
        self._writer.writerow([_format(row.get(c)) for c in SUMMARY_COLUMNS])
        self._fh.flush()

    def close(self) -> None:
        """Close the file (the rows already written stay)."""
        self._fh.close()


def _write_summary(out_dir: Path, rows: list[dict]) -> list[Path]:
    written = []
    target = out_dir / "summary.csv"
    _write_csv(target, rows)
    written.append(target)
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return written
    types = {
        c: pa.int64() if c in _INT_COLUMNS else pa.float64() if c in _FLOAT_COLUMNS else pa.string()
        for c in SUMMARY_COLUMNS
    }
    table = pa.table(
        {c: pa.array([r.get(c) for r in rows], type=types[c]) for c in SUMMARY_COLUMNS}
    )
    from ..io import atomic_path

    target = out_dir / "summary.parquet"
    with atomic_path(target) as tmp:
        pq.write_table(table, tmp)
    written.append(target)
    return written


def _previous_rows(out_dir: Path) -> dict[tuple[str, str], dict]:
    """The rows of an earlier run whose output it recorded as complete (size and options)."""
    try:
        rows = read_summary(out_dir / "summary.csv")
    except (OSError, ValueError, KeyError, csv.Error):
        return {}
    return {
        (r["path"], r["output"]): r
        for r in rows
        if r.get("status") in ("ok", "skipped") and r.get("output_bytes") is not None
    }


def _up_to_date(inp: Path, out: Path) -> bool:
    try:
        return out.stat().st_mtime >= inp.stat().st_mtime
    except OSError:
        return False


def _recorded(row: dict | None, out: Path) -> bool:
    """The output is the file the summary recorded as complete (it exists with that size)."""
    if row is None:
        return False
    try:
        return out.is_file() and out.stat().st_size == row["output_bytes"]
    except OSError:
        return False


def fingerprint(settings: dict) -> str:
    """A short hash of everything that decides an output's content, for the summary.

    The options of :func:`meshcurv.compute_curvatures`, the quantities, the format, the
    reading options and meshcurv's version: a resumed run trusts an output only when it was
    made with the same.
    """
    from .. import __version__

    text = json.dumps({**settings, "version": __version__}, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _plan(inp: Path, out: Path, previous: dict, stamp: str, force: bool, overwrite: bool):
    """``"skip"``, ``"compute"`` or the reason why the existing output must not be replaced."""
    row = previous.get((str(inp), str(out)))
    ours = _recorded(row, out)
    if ours and not force and row.get("options") == stamp and _up_to_date(inp, out):
        return "skip"
    if out.exists() and not ours and not overwrite:
        return (
            f"{out} exists and is not an output this batch recorded as complete; pass "
            "--overwrite (overwrite=True) to replace it"
        )
    return "compute"


def _remove_partial(out: Path) -> None:
    """Temporary files a killed writer left for this output (``.NAME.*.part``, see io)."""
    for stray in out.parent.glob(f".{out.name}.*.part"):
        try:
            stray.unlink()
        except OSError:
            pass


# --------------------------------------------------------------------------------------------
# the batch
# --------------------------------------------------------------------------------------------


def _progress(iterable, total: int, enabled: bool):
    """A bar over the files on stderr, when there are two or more."""
    return progress_bar(iterable, total, enabled and total >= 2, "compute", "file", file=sys.stderr)


def _warn_again(row: dict, several: bool) -> dict:
    """Issue the warnings a task recorded (in a worker, maybe) here; return the row without them.

    With several files each message starts with the file's path, once (the readers' messages
    start with the file's name, which the path replaces).
    """
    for category, message in row.pop("warnings", ()):
        if several:
            path = str(row["path"])
            for prefix in (f"{path}: ", f"{Path(path).name}: "):
                if message.startswith(prefix):
                    message = message[len(prefix) :]
                    break
            message = f"{path}: {message}"
        warnings.warn(message, category, stacklevel=2)
    return row


def _run(client, tasks: list[dict], progress: bool) -> Iterable[dict]:
    """Yield the row of every task as it completes.

    Files whose worker died too often (``KilledWorker``) are run again at the end, one at a
    time: perhaps they were only beside the file that kills workers, which then fails alone.
    """
    several = len(tasks) > 1
    if client is None:
        for task in _progress(tasks, len(tasks), progress):
            yield _warn_again(process_file(task), several)
        return
    killed = []
    completed = completed_on_client(client, process_file, tasks, "file")
    for i, future in _progress(completed, len(tasks), progress):
        try:
            row = future.result()
        except Exception as exc:  # the worker died on this file too often (KilledWorker), ...
            if type(exc).__name__ == "KilledWorker":
                killed.append(tasks[i])
                continue
            yield _empty_row(tasks[i]["path"], tasks[i]["output"], f"failed: {_one_line(exc)}")
        else:
            yield _warn_again(row, several)
        finally:
            future.release()
    for task in killed:
        future = client.submit(process_file, task, key=f"meshcurv-retry-{uuid.uuid4().hex}")
        try:
            row = future.result()
        except Exception as exc:
            reason = _one_line(exc)
            if type(exc).__name__ == "KilledWorker":
                reason = "worker processes died while computing this file (out of memory?)"
            yield _empty_row(task["path"], task["output"], f"failed: {reason}")
        else:
            yield _warn_again(row, several)
        finally:
            future.release()


def _check_options(options: dict, quantities) -> None:
    """Options and quantity names, checked once on a tetrahedron (the messages of the API)."""
    import meshcurv
    from meshcurv.io import curvature_fields

    V = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, -1.0, 0.0]])
    F = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        curvature_fields(meshcurv.compute_curvatures(V, F, **options), quantities)


def compute_files(
    paths: Iterable[str | os.PathLike],
    out_dir: str | os.PathLike,
    client: Any = None,
    *,
    format: str = "ply",  # noqa: A002 - the CLI's --format
    quantities: Sequence[str] | None = None,
    force: bool = False,
    overwrite: bool = False,
    weld_stl: bool = True,
    weld: float = 0.0,
    orient: bool = False,
    progress: bool = False,
    relative_radius: float | None = None,
    threads: int | None = None,
    **options: Any,
) -> list[dict]:
    """Compute and write the curvature of every file; write and return the summary.

    Parameters
    ----------
    paths : iterable of path
        Mesh files (any format :func:`meshcurv.read_mesh` reads).
    out_dir : path
        Folder for the outputs (``STEM.FORMAT``, see :func:`output_paths`) and
        ``summary.csv`` / ``summary.parquet``; created if missing.
    client : distributed.Client, optional
        Run the files on this Dask cluster (the workers must see the paths). Default: one after
        another in this process.
    format : {"ply", "vtu", "vtk", "npz", "csv"}, default "ply"
        Output format (see :func:`meshcurv.write_fields`).
    quantities : sequence of str, optional
        Fields to write (default: all).
    force : bool, default False
        Recompute inputs whose output is already up to date (otherwise they are skipped).
    overwrite : bool, default False
        Replace existing outputs that the summary did not record as complete (otherwise their
        inputs get a failed row and the files are kept).
    weld_stl, weld : bool, float
        Passed to :func:`meshcurv.read_mesh` (``weld``: join vertices closer than this times
        the bounding-box diagonal; default 0: none).
    orient : bool, default False
        Orient the faces consistently (:func:`meshcurv.orient_faces`) before computing.
    progress : bool, default False
        One progress bar over the files (needs tqdm).
    relative_radius : float, optional
        Neighbourhood radius in mean edge lengths of each mesh: ``radius`` is this times the
        mesh's mean edge length (what ``meshcurv compute --radius 3h`` means). Not with
        ``radius``.
    threads : int, optional
        Numba threads per file (at most ``NUMBA_NUM_THREADS``). Default: 1 on a ``client``
        (its workers run one file per worker thread, so the cores are already shared out),
        Numba's thread count in this process.
    **options
        Keyword arguments of :func:`meshcurv.compute_curvatures`.

    Returns
    -------
    list of dict
        One row per input, in input order, with the keys :data:`SUMMARY_COLUMNS`; ``status`` is
        ``"ok"``, ``"skipped"`` or ``"failed: <one-line reason>"``.

    Examples
    --------
    >>> rows = compute_files(["a.stl", "b.stl"], "out/", format="npz")  # doctest: +SKIP
    >>> [r["status"] for r in rows]  # doctest: +SKIP
    ['ok', 'failed: not a triangle mesh: ...']
    """
    from .._jit import threads_per_task
    from ..io import OUTPUT_FORMATS

    if "." + str(format).lstrip(".") not in OUTPUT_FORMATS:
        raise ValueError(
            f"format must be one of {' '.join(sorted(f.lstrip('.') for f in OUTPUT_FORMATS))}; "
            f"got {format!r}"
        )
    if relative_radius is not None:
        if options.get("radius") is not None:
            raise ValueError(
                "give radius= (a length) or relative_radius= (in edge lengths), not both"
            )
        _check_options({**options, "radius": relative_radius}, quantities)
    else:
        _check_options(options, quantities)
    threads = threads_per_task(threads, client is not None)
    inputs = [Path(p) for p in paths]
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise ValueError(f"{out_dir} is a file, not a folder")
    out_dir.mkdir(parents=True, exist_ok=True)
    outputs = output_paths(inputs, out_dir, format)
    previous = _previous_rows(out_dir)
    settings = {
        "options": dict(options),
        "quantities": list(quantities) if quantities else None,
        "weld_stl": weld_stl,
        "weld": weld,
        "orient": orient,
        "relative_radius": relative_radius,
    }
    stamp = fingerprint({**settings, "format": str(format).lstrip(".")})
    rows: list[dict | None] = [None] * len(inputs)
    tasks, where = [], {}
    for i, (inp, out) in enumerate(zip(inputs, outputs, strict=True)):
        decision = _plan(inp, out, previous, stamp, force, overwrite)
        if decision == "skip":
            rows[i] = {**previous[(str(inp), str(out))], "status": "skipped"}
        elif decision != "compute":
            rows[i] = _empty_row(str(inp), str(out), f"failed: {decision}")
        else:
            where[(str(inp), str(out))] = i
            tasks.append(
                {"path": str(inp), "output": str(out), **settings, "threads": threads,
                 "fingerprint": stamp}
            )  # fmt: skip
    if client is not None and tasks:
        radius = {"radius": 1.0} if relative_radius is not None else {}
        client.run(warm_kernels, {**options, **radius}, threads)  # every worker, once
    journal = SummaryJournal(out_dir, [r for r in rows if r is not None])
    try:
        for row in _run(client, tasks, progress):
            rows[where[(row["path"], row["output"])]] = row
            journal.add(row)
    finally:
        journal.close()
        for out in outputs:
            _remove_partial(out)
    done = [r for r in rows if r is not None]
    _write_summary(out_dir, done)  # the final one, in input order
    return done


# --------------------------------------------------------------------------------------------
# the command line: meshcurv compute IN... -o OUTDIR --workers N | --scheduler ADDRESS
# --------------------------------------------------------------------------------------------


def _require_distributed():
    try:
        import distributed
    except ImportError:
        from ..io import MissingDependencyError

        raise MissingDependencyError(
            "--workers and --scheduler need Dask: pip install 'meshcurv[dask]'"
        ) from None
    return distributed


#: Seconds to wait for a scheduler to accept the connection *and* answer (a port that accepts
#: TCP but never answers would otherwise hold the client for minutes).
SCHEDULER_TIMEOUT = 10.0


def connect(address: str, timeout: float = SCHEDULER_TIMEOUT):
    """A :class:`distributed.Client` of the scheduler at ``address``, or a clear error.

    The connection is made in a helper thread that is given ``timeout`` seconds for the TCP
    connection, Dask's handshake and a first answer to ``scheduler_info()``; a scheduler that
    does not answer in time gives ``TimeoutError`` naming the address.
    """
    import threading

    distributed = _require_distributed()
    result: dict = {}

    def attempt():
        try:
            client = distributed.Client(address, timeout=f"{timeout}s")
            client.scheduler_info()
            result["client"] = client
        except Exception as exc:  # noqa: BLE001 - reported below, in the caller's thread
            result["error"] = exc

    worker = threading.Thread(target=attempt, name="meshcurv-connect", daemon=True)
    worker.start()
    worker.join(timeout + 2.0)
    if "client" in result:
        return result["client"]
    if "error" in result:
        raise OSError(
            f"could not connect to the scheduler at {address}: {_one_line(result['error'])}"
        )
    raise TimeoutError(
        f"the scheduler at {address} did not answer within {timeout:g} s (is it a Dask "
        "scheduler, and does it run?)"
    )


def local_cluster(n_workers: int, **kwargs: Any):
    """A :class:`distributed.LocalCluster` of ``n_workers`` single-threaded processes.

    Each file's task runs on one Numba thread (``threads=1`` of :func:`compute_files`, its
    default with a client), so N workers use N cores; ``meshcurv compute --workers N`` gives
    each file ``NUMBA_NUM_THREADS // N`` threads instead (at least 1: one worker on two cores
    uses both). The dashboard (if bokeh is installed) gets a free port, not 8787.

    The thread count is set by the task, not by ``NUMBA_NUM_THREADS`` in ``env=``: a worker
    process imports meshcurv, and with it Numba, while it starts, before Dask applies ``env=``,
    so Numba has read the variable already (two workers on two cores then ran four threads:
    104 ms per 20k-vertex file instead of 81 ms), and a later change of it makes Numba refuse
    to compile.
    """
    import logging

    import dask

    distributed = _require_distributed()
    env = dict(kwargs.pop("env", {}))
    settings = {
        "n_workers": n_workers,
        "threads_per_worker": 1,
        "processes": True,
        "dashboard_address": ":0",
        "silence_logs": logging.ERROR,
        "env": env,
        **kwargs,
    }
    quiet = {
        # the statistical profiler samples the task thread's stack every 10 ms (GIL traffic)
        "distributed.worker.profile.enabled": False,
        # Dask sets MALLOC_TRIM_THRESHOLD_ in workers, which turns off glibc's adaptive mmap
        # threshold: every large NumPy temporary is then fresh, zero-filled pages
        "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
    }
    with dask.config.set(quiet):
        return distributed.LocalCluster(**settings)


def _local_threads(n_workers: int) -> int:
    """Numba threads per file for ``n_workers`` local workers: the cores shared out, at least 1.

    ``NUMBA_NUM_THREADS // n_workers`` (every core by default): one worker on two cores runs each
    file on both, as the serial command does, two workers one each.
    """
    import numba

    return max(1, int(numba.config.NUMBA_NUM_THREADS) // max(1, int(n_workers)))


def _cli_options(args) -> dict:
    """Keywords of :func:`compute_files` from the estimator options of ``meshcurv compute``."""
    options = {"principal": not args.no_principal, "normal_weighting": args.normal_weighting}
    for name in ("estimator", "rings", "fit_normal_weighting"):
        value = getattr(args, name, None)  # estimator options, where the CLI has them
        if value is not None:
            options[name] = value
    radius = getattr(args, "radius", None)  # (value, in mean edge lengths?) from --radius
    if radius is not None:
        value, in_edge_lengths = radius
        options["relative_radius" if in_edge_lengths else "radius"] = value
    if getattr(args, "smooth", None):
        options["smooth_iterations"] = args.smooth
    return options


class Terminated(BaseException):
    """SIGTERM or SIGHUP during a batch: unwinds it so that its clean-up runs (not an error)."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _raise_terminated(signum, frame) -> None:
    raise Terminated(signum)


def _trap_termination() -> dict:
    """SIGTERM and SIGHUP raise :class:`Terminated` (main thread only); the previous handlers."""
    import signal
    import threading

    previous = {}
    if threading.current_thread() is not threading.main_thread():
        return previous
    for name in ("SIGTERM", "SIGHUP"):
        signum = getattr(signal, name, None)
        if signum is not None:
            previous[signum] = signal.signal(signum, _raise_terminated)
    return previous


def _restore_handlers(previous: dict) -> None:
    import signal

    for signum, handler in previous.items():
        signal.signal(signum, handler)


def run_cli(args, reporter) -> int:
    """``meshcurv compute`` with ``--workers`` or ``--scheduler``; SIGTERM leaves a clean folder.

    A SIGTERM or SIGHUP stops the batch after its clean-up: the cluster is closed, no
    temporary file is left, and ``summary.csv`` lists every file finished before the signal.
    """
    import signal

    previous = _trap_termination()
    try:
        return _run_cli(args, reporter)
    except Terminated as stop:
        name = signal.Signals(stop.signum).name
        reporter.say(
            f"meshcurv: terminated by {name}; the files finished before it are in "
            f"{Path(args.output) / 'summary.csv'}, no partial output left",
            err=True,
        )
        raise SystemExit(128 + stop.signum) from None
    finally:
        _restore_handlers(previous)


def _run_cli(args, reporter) -> int:
    workers, scheduler = args.workers, args.scheduler
    if workers is None and scheduler is None:
        raise ValueError(
            "--force applies to runs with --workers N (0: in this process) or --scheduler ADDRESS"
        )
    if workers is not None and scheduler is not None:
        raise ValueError("give one of --workers N (a local cluster) and --scheduler ADDRESS")
    if workers is not None and workers < 0:
        raise ValueError(f"--workers must be 0 (this process) or more; got {workers}")
    if not args.output:
        raise ValueError("--workers and --scheduler need -o OUTDIR (a folder for the outputs)")
    out_dir = Path(args.output)
    if out_dir.exists() and not out_dir.is_dir():
        raise ValueError(f"-o {args.output} is a file, not a folder")
    quantities = [n for v in args.quantities or () for n in v.replace(",", " ").split()] or None
    t0 = time.perf_counter()
    client = cluster = None
    threads = None
    if scheduler is not None:
        client = connect(scheduler)
    elif workers > 0:
        cluster = local_cluster(workers)
        client = _require_distributed().Client(cluster)
        threads = _local_threads(workers)
    try:
        rows = compute_files(
            args.inputs,
            out_dir,
            client,
            format=args.format or "ply",
            quantities=quantities,
            force=args.force,
            overwrite=getattr(args, "overwrite", False),
            weld_stl=not args.no_weld_stl,
            weld=args.weld or 0.0,
            orient=args.orient,
            progress=not args.no_progress,
            threads=threads,
            **_cli_options(args),
        )
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
        # the workers are gone: no writer is left, remove what a killed one left behind
        for out in output_paths(args.inputs, out_dir, args.format or "ply"):
            _remove_partial(out)
    counts = {"ok": 0, "skipped": 0, "failed": 0}
    for row in rows:
        kind = row["status"].split(":")[0]
        counts[kind] = counts.get(kind, 0) + 1
        if kind == "failed":
            reporter.say(f"meshcurv: error: {row['path']}: {row['status'][8:]}", err=True)
    reporter.say(
        f"{len(rows)} files: {counts['ok']} computed, {counts['skipped']} up to date (skipped), "
        f"{counts['failed']} failed in {time.perf_counter() - t0:.1f} s; "
        f"summary: {out_dir / 'summary.csv'}"
    )
    return 2 if counts["failed"] else 0
