"""``meshcurv remesh IN OUT``: a curvature-adaptive (or uniform) isotropic remesh of one mesh.

``meshcurv remesh in.ply out.ply [--tolerance E | --vertices N] [--uniform]
[--feature-angle 30] [--iterations 10] [--overwrite]``

The output is planned like every verb's (:func:`meshcurv.cli.common.plan_output`): never an
input, an existing file only with ``--overwrite``, written to a temporary and renamed. It
carries the vertex field ``target_length`` (the sizing field at the new vertices).
"""

from __future__ import annotations

import time
from pathlib import Path

from ..io import OUTPUT_FORMATS, write_fields
from . import common
from .common import MESH_OUTPUTS, Reporter


def run(args, reporter: Reporter) -> int:
    """Remesh the input and write the new mesh."""
    from ..applications.remesh import remesh

    out = common.plan_output(args, reporter, "remeshed.ply", tuple(OUTPUT_FORMATS), "remesh")
    V, F = common.read(Path(args.input), reporter)
    t0 = time.perf_counter()
    r = remesh(
        V, F, tolerance=args.tolerance, vertices_target=args.vertices, uniform=args.uniform,
        feature_angle=args.feature_angle, iterations=args.iterations,
    )  # fmt: skip
    seconds = time.perf_counter() - t0
    write_fields(
        out, r.vertices, r.faces, {"target_length": r.target_length}, overwrite=args.overwrite
    )
    kind = "uniform" if args.uniform else "adaptive"
    reporter.say(
        f"{kind} remesh ({args.iterations} iterations, {seconds:.2f} s): {V.shape[0]} -> "
        f"{r.n_vertices} vertices, {r.faces.shape[0]} faces"
    )
    reporter.say(f"wrote {out}")
    return 0


def add_arguments(subparsers, parents) -> None:
    """Add ``remesh`` to the parser."""
    p = subparsers.add_parser(
        "remesh",
        parents=parents,
        help="isotropic remesh, finer where the curvature is larger",
        description="Isotropic remeshing (Botsch and Kobbelt 2004) with target edge lengths "
        "sqrt(8 E / |k|max) that keep the chord error below E, or sized for a vertex count; "
        "creases (dihedral angle above --feature-angle) and boundaries are kept. Writes the "
        "mesh with the vertex field 'target_length'.",
    )
    common.add_input(p)
    p.add_argument("output", metavar="OUT", help=f"output mesh file ({MESH_OUTPUTS})")
    common.add_overwrite(p)
    size = p.add_mutually_exclusive_group()
    size.add_argument(
        "--tolerance", type=common.positive_float, metavar="E",
        help="chord error to keep below (length units of the input)",
    )  # fmt: skip
    size.add_argument(
        "--vertices", type=common.parse_count("--vertices", 4), metavar="N",
        help="vertex count to aim at (default: that of the input)",
    )  # fmt: skip
    p.add_argument(
        "--uniform", action="store_true", help="one edge length everywhere (no curvature)"
    )
    p.add_argument(
        "--feature-angle", type=common.positive_float, default=30.0, metavar="DEGREES",
        help="keep edges whose faces meet at more than this dihedral angle (default 30)",
    )  # fmt: skip
    p.add_argument(
        "--iterations", type=common.count, default=10,
        help="rounds of split, collapse, flip, smooth, project (default 10)",
    )  # fmt: skip
    p.set_defaults(func=run)
