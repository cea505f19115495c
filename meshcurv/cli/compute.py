"""``meshcurv compute IN... [-o OUT] [--quantities ...] [--overwrite]``: curvature fields to files.

Every target of a run is decided and checked before the first file is read
(:func:`meshcurv.io.plan_outputs`); one summary line per file; with several inputs a failing
file is reported and skipped and the status is the worst one.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..io import OUTPUT_FORMATS, curvature_fields, plan_outputs, write_fields
from . import common
from .common import INPUT_FORMATS, Reporter, quantity_names

#: Said when most vertices are on a boundary: a CAD export whose facets do not share corners.
WELD_HINT = (
    "most vertices are on a boundary: the surface may be cut open along unwelded seams "
    "(corners at nearly the same position, common in CAD STL files); rerun with --weld 1e-6 "
    "to join them (meshcurv info shows the seams)"
)


def _unwelded(V: np.ndarray, is_boundary: np.ndarray) -> bool:
    """Most vertices on a boundary, and boundary vertices within 1e-6 diagonals of another."""
    if not 0 < len(V) <= 2 * np.count_nonzero(is_boundary):
        return False
    B = V[is_boundary]
    diagonal = float(np.linalg.norm(np.ptp(B, axis=0)))
    if not (np.isfinite(diagonal) and diagonal > 0):
        return False
    cells = np.floor(B / (1e-6 * diagonal))
    return len(np.unique(cells, axis=0)) < len(B)


def _split_names(values) -> list[str] | None:
    if not values:
        return None
    return [n for v in values for n in v.replace(",", " ").split()]


def _check_quantities(names: list[str] | None, principal: bool) -> None:
    if names is None:
        return
    known = quantity_names(principal)
    unknown = [n for n in names if n not in known]
    if not unknown:
        return
    hint = ""
    if any(Path(n).exists() for n in unknown):
        hint = " (an input file? put --quantities after the input files)"
    elif not principal and any(n in common.principal_quantities() for n in unknown):
        hint = " (principal quantities need principal curvatures: drop --no-principal)"
    raise ValueError(
        f"unknown quantit{'y' if len(unknown) == 1 else 'ies'} {', '.join(unknown)}{hint}; "
        f"choose from: {' '.join(known)}"
    )


def _summary(inp: Path, out: Path, V, F, c, fields, seconds: float) -> str:
    """The line ``compute`` prints for a file: sizes, flagged vertices, the range of H, time."""
    from ..mesh.flags import count_flags

    flagged = int(np.count_nonzero(c.flags))
    parts = [f"{V.shape[0]} vertices, {F.shape[0]} faces"]
    if flagged:
        top = sorted(((v, k) for k, v in count_flags(c.flags).items() if v), reverse=True)[:3]
        parts.append(f"{flagged} flagged ({', '.join(f'{k} {v}' for v, k in top)})")
    else:
        parts.append("0 flagged")
    usable = c.mean[(c.flags == 0) & np.isfinite(c.mean)]
    if usable.size:
        p1, p50, p99 = np.percentile(usable, (1, 50, 99))
        parts.append(f"H median {p50:.4g}, p1..p99 {p1:.4g}..{p99:.4g}")
    parts.append(f"{seconds:.2f} s")
    return f"{inp} -> {out}  ({'; '.join(parts)}; fields: {' '.join(fields)})"


def plan(args, reporter: Reporter) -> tuple[list[Path], list[Path], list | None]:
    """Everything ``compute`` checks before reading: options, quantities, every target.

    Returns the inputs, their targets (:func:`meshcurv.io.plan_outputs`) and the quantities;
    removes stale temporaries in the target folders (with a note).
    """
    quantities = _split_names(args.quantities)
    _check_quantities(quantities, not args.no_principal)
    common.read_options(args)  # --weld available? before anything is read
    inputs = [Path(p) for p in args.inputs]
    outputs = plan_outputs(inputs, args.output, args.format, overwrite=args.overwrite)
    common.sweep_note(reporter, outputs)
    return inputs, outputs, quantities


def compute_file(inp: Path, out: Path, args, reporter: Reporter, quantities) -> str:
    """Read, compute and write one file; return its summary line (exceptions propagate)."""
    t0 = time.perf_counter()
    V, F = common.read(inp, reporter)
    c = common.compute(V, F, args)
    if getattr(args, "weld", None) is None and _unwelded(V, c.is_boundary):
        reporter.note(WELD_HINT)
    fields = curvature_fields(c, quantities)
    write_fields(out, V, F, fields, overwrite=args.overwrite)
    return _summary(inp, out, V, F, c, fields, time.perf_counter() - t0)


def _rank(status: int) -> int:
    """Order of exit statuses by severity: 0 < 2 (user error) < 1 (bug)."""
    return {0: 0, 2: 1, 1: 2}.get(status, 3)


def _chunk_inputs(inp: Path, reporter: Reporter):
    """Vertices and faces of ``inp`` for a chunked run: a binary PLY mapped, else read whole."""
    if inp.suffix.lower() == ".ply":
        from ..io.ply_rows import binary_ply_rows

        try:
            return binary_ply_rows(inp)
        except ValueError as exc:
            reporter.note(f"{exc}; reading {inp.name} whole")
    return common.read(inp, reporter)


def run_chunks(args, reporter: Reporter) -> int:
    """``compute IN -o OUT.zarr --chunks N``: one mesh, in N pieces (:mod:`meshcurv.scale.chunked`).

    A binary PLY input is memory-mapped (:mod:`meshcurv.io.ply_rows`): this process reads it in
    row blocks and never holds the whole mesh. ``OUT`` is a zarr store (``.zarr``) or a folder of
    ``FIELD.npy`` files; ``--workers`` / ``--scheduler`` run the chunks on Dask.
    """
    from ..scale import batch, chunked

    if len(args.inputs) != 1:
        raise ValueError(f"--chunks takes one input file; got {len(args.inputs)}")
    if not args.output:
        raise ValueError("--chunks needs -o OUT (a .zarr store or a folder of .npy files)")
    if args.chunks < 1:
        raise ValueError(f"--chunks must be 1 or more; got {args.chunks}")
    if args.workers is not None and args.scheduler is not None:
        raise ValueError("give one of --workers N (a local cluster) and --scheduler ADDRESS")
    inp, out = Path(args.inputs[0]), Path(args.output)
    if out.suffix.lower() in {f".{f.lstrip('.')}" for f in OUTPUT_FORMATS}:
        raise ValueError(
            f"-o {out}: with --chunks the output is a .zarr store or a folder of .npy files"
        )
    if out.resolve() == inp.resolve():
        raise ValueError(f"-o {out} is the input; choose another name")
    options = batch._cli_options(args)
    if "relative_radius" in options:
        raise ValueError("--radius in mean edge lengths is not available with --chunks")
    t0 = time.perf_counter()
    V, F = _chunk_inputs(inp, reporter)
    client = cluster = None
    if args.scheduler is not None:
        client = batch.connect(args.scheduler)
    elif args.workers:
        cluster = batch.local_cluster(args.workers)
        client = batch._require_distributed().Client(cluster)
    stats: dict = {}
    try:
        chunked.compute_curvatures(
            V, F, n_chunks=args.chunks, client=client, out=out, overwrite=args.overwrite,
            progress=not args.no_progress, stats=stats, **options,
        )  # fmt: skip
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    n_chunks = stats.get("n_chunks", args.chunks)
    reporter.say(
        f"{inp} -> {out}  ({len(V)} vertices, {len(F)} faces in {n_chunks} chunks; "
        f"{time.perf_counter() - t0:.2f} s)"
    )
    return 0


def run(args, reporter: Reporter) -> int:
    """Compute every input; return the worst status."""
    if getattr(args, "chunks", None) is not None:
        return run_chunks(args, reporter)
    if args.workers is not None or args.scheduler is not None or args.force:
        from ..scale.batch import run_cli  # many files on Dask, with summary.csv and resume

        return run_cli(args, reporter)
    inputs, outputs, quantities = plan(args, reporter)
    status = 0
    failures = 0
    for inp, out in reporter.progress(
        list(zip(inputs, outputs, strict=True)), not args.no_progress, "compute"
    ):
        reporter.current = str(inp) if len(inputs) > 1 else None
        try:
            line = compute_file(inp, out, args, reporter, quantities)
        except Exception as exc:  # report, go on with the next file
            failures += 1
            context = f"{inp}: " if len(inputs) > 1 else ""
            status = max(status, reporter.error(exc, args.verbose, context=context), key=_rank)
            continue
        finally:
            reporter.current = None
        reporter.say(line)
    reporter.close()
    if failures and len(inputs) > 1:
        reporter.say(
            f"meshcurv: {failures} of {len(inputs)} input files failed (see above)", err=True
        )
    return status


def add_arguments(subparsers, parents) -> None:
    """Add ``compute`` to the parser (``parents``: the shared and the curvature options)."""
    p = subparsers.add_parser(
        "compute", parents=parents, help="write per-vertex curvature fields",
        description="Compute per-vertex curvature and write it with the mesh. Inputs: "
        f"{INPUT_FORMATS}. The format follows the suffix of -o: .vtp (VTK PolyData: ParaView, "
        "pyvista), .ply (extra vertex properties: MeshLab, CloudCompare, Blender), .vtu/.vtk "
        "(VTK grids, need meshio), .npz (NumPy), .csv (one row per vertex). Existing files are "
        "kept unless --overwrite is given; an input is never overwritten.",
    )  # fmt: skip
    p.add_argument("inputs", nargs="+", metavar="IN", help="mesh file(s): .stl .obj .ply .off ...")
    common.add_output(
        p, "OUT", "output file (.vtp .ply .vtu .vtk .npz .csv), or a folder (trailing /) for "
        "several inputs; default: beside each input as NAME.curvatures.ply",
    )  # fmt: skip
    p.add_argument(
        "-q", "--quantities", nargs="+", metavar="NAME",
        help="fields to write (default: all); names separated by spaces or commas: "
        + " ".join(quantity_names(True)),
    )  # fmt: skip
    p.add_argument(
        "--format", choices=sorted(f.lstrip(".") for f in OUTPUT_FORMATS),
        help="output format when -o is a folder or not given (default: ply; vtp for "
        "ParaView/pyvista)",
    )  # fmt: skip
    common.add_overwrite(p)
    common.add_no_progress(p)
    p.add_argument(
        "--workers", type=int, metavar="N",
        help="run the files on a local Dask cluster of N processes (0: in this process) "
        "(needs -o OUTDIR; writes OUTDIR/summary.csv, skips inputs whose output is up to date)",
    )  # fmt: skip
    p.add_argument(
        "--scheduler", metavar="ADDRESS",
        help="run the files on an existing Dask cluster, e.g. tcp://10.0.0.5:8786 (as --workers)",
    )  # fmt: skip
    p.add_argument(
        "--force", action="store_true", help="with --workers/--scheduler: recompute every input"
    )
    p.add_argument(
        "--chunks", type=int, metavar="N",
        help="one large mesh in N pieces (halos make every value equal to the whole-mesh "
        "call); -o OUT.zarr or OUT/ (a folder of FIELD.npy); a binary PLY input is memory-mapped",
    )  # fmt: skip
    p.set_defaults(func=run)
