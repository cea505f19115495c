"""Command-line verbs built on the curvature stages: geodesic, flow, features, segment.

``meshcurv geodesic IN --source 0 [-o OUT]``
    geodesic distance from the source vertices (heat method, or ``--method edges``), written as
    the vertex field ``distance``.
``meshcurv flow IN --time-step 0.001 --steps 10 [-o OUT]``
    the mesh after mean curvature flow, with the field ``displacement`` (distance moved).
``meshcurv features IN [-o lines.vtp] [--threshold T]``
    ridge and valley lines as VTK PolyData lines (``.vtp``).
``meshcurv segment IN [-o OUT] [--by shape_class] [--min-region N]``
    connected regions of one shape class or curvature sign, as the vertex fields ``region`` and
    ``region_class``; prints the region table.

Mesh outputs follow the suffix of ``-o`` like ``meshcurv compute`` (``.ply``, ``.vtu``,
``.vtk``, ``.npz``, ``.csv``); the default is ``NAME.<verb>.ply`` beside the input (``.npz``
for ``.npz`` inputs). An output is never the input file.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

__all__ = ["add_commands"]


def _output(args, suffix_name: str, default_suffix: str | None = None) -> Path:
    src = Path(args.input)
    if args.output:
        out = Path(args.output)
        if out.is_dir():
            out = out / f"{src.stem}.{suffix_name}{default_suffix or '.ply'}"
    else:
        suffix = default_suffix or (".npz" if src.suffix.lower() == ".npz" else ".ply")
        out = src.with_name(f"{src.stem}.{suffix_name}{suffix}")
    if out.exists() and out.resolve() == src.resolve():
        raise ValueError(f"output {out} is the input file; choose another -o")
    return out


def _read(args, reporter):
    import warnings

    from ..io import MeshConversionWarning, read_mesh

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", MeshConversionWarning)
        V, F = read_mesh(args.input)
    for w in caught:
        if issubclass(w.category, MeshConversionWarning):
            reporter.say(f"meshcurv: note: {w.message}", err=True)
    return V, F


def _cmd_geodesic(args, reporter) -> int:
    import numpy as np

    from ..applications.geodesic import HeatGeodesics, edge_distance
    from ..io import write_fields

    out = _output(args, "geodesic")
    V, F = _read(args, reporter)
    sources = np.array(args.source, dtype=np.int64)
    t0 = time.perf_counter()
    if args.method == "heat":
        d = HeatGeodesics(V, F, time_factor=args.time_factor).distance(sources)
    else:
        d = edge_distance(V, F, sources, max_distance=args.max_distance)
    seconds = time.perf_counter() - t0
    write_fields(out, V, F, {"distance": d})
    finite = d[np.isfinite(d)]
    reporter.say(
        f"distance from {sources.size} source(s) on {V.shape[0]} vertices ({args.method}, "
        f"{seconds:.2f} s): max {finite.max():.6g}; {d.size - finite.size} unreached"
    )
    reporter.say(f"wrote {out}")
    return 0


def _cmd_flow(args, reporter) -> int:
    import numpy as np

    from ..applications.flow import mean_curvature_flow
    from ..io import write_fields

    out = _output(args, "flow")
    V, F = _read(args, reporter)
    t0 = time.perf_counter()
    W = mean_curvature_flow(V, F, args.time_step, args.steps, method=args.method)
    seconds = time.perf_counter() - t0
    moved = np.linalg.norm(W - V, axis=1)
    write_fields(out, W, F, {"displacement": moved})
    reporter.say(
        f"{args.method} mean curvature flow to t = {args.time_step * args.steps:.6g} "
        f"({args.steps} steps, {seconds:.2f} s): vertices moved up to {moved.max():.6g}"
    )
    reporter.say(f"wrote {out}")
    return 0


def _cmd_features(args, reporter) -> int:
    from ..api import compute_curvatures
    from ..applications.features import ridges, valleys, write_vtp

    out = _output(args, "features", ".vtp")
    if out.suffix.lower() != ".vtp":
        raise ValueError(f"feature lines are written as .vtp; got -o {out.name}")
    V, F = _read(args, reporter)
    c = compute_curvatures(V, F, estimator=args.estimator)
    lines = []
    if "ridges" in args.kind:
        lines.append(ridges(V, F, c, threshold=args.threshold))
    if "valleys" in args.kind:
        lines.append(valleys(V, F, c, threshold=args.threshold))
    write_vtp(out, *lines)
    for fl in lines:
        reporter.say(f"{fl.kind}s: {fl.n_segments} segments in {len(fl.polylines())} lines")
    reporter.say(f"wrote {out}")
    return 0


def _cmd_segment(args, reporter) -> int:
    from ..api import compute_curvatures
    from ..applications.segment import by_curvature_sign, by_shape_class
    from ..io import write_fields

    out = _output(args, "segment")
    V, F = _read(args, reporter)
    c = compute_curvatures(V, F)
    if args.by == "shape_class":
        s = by_shape_class(c, F, min_region=args.min_region)
    else:
        s = by_curvature_sign(c, F, quantity=args.by, min_region=args.min_region)
    write_fields(out, V, F, s.fields())
    reporter.say(s.table())
    reporter.say(f"wrote {out}")
    return 0


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number; got {text!r}") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"expected a positive number; got {text!r}")
    return value


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number; got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0; got {text!r}")
    return value


def add_commands(subparsers, common_parents) -> None:
    """Add the ``geodesic``, ``flow``, ``features`` and ``segment`` verbs to the CLI parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``parser.add_subparsers()``.
    common_parents : list of argparse.ArgumentParser
        Parents every verb shares (e.g. the one holding ``--verbose``).
    """
    parents = list(common_parents)
    out_help = "output file (format by suffix: .ply .vtu .vtk .npz .csv); default NAME.{}.ply"

    p = subparsers.add_parser(
        "geodesic",
        parents=parents,
        help="geodesic distance from source vertices (heat method)",
        description="Geodesic distance from the source vertices by the heat method (Crane et "
        "al. 2013), or along mesh edges (Dijkstra), written as the vertex field 'distance'.",
    )
    p.add_argument("input", metavar="IN", help="mesh file")
    p.add_argument(
        "-s", "--source", type=_count, action="append", required=True, metavar="VERTEX",
        help="source vertex index (repeat for several)",
    )  # fmt: skip
    p.add_argument("-o", "--output", metavar="OUT", help=out_help.format("geodesic"))
    p.add_argument("--method", choices=("heat", "edges"), default="heat")
    p.add_argument(
        "--time-factor", type=_positive_float, default=1.0,
        help="heat time t = FACTOR * h^2 (default 1)",
    )  # fmt: skip
    p.add_argument(
        "--max-distance", type=_positive_float, default=float("inf"),
        help="--method edges: stop the search at this distance",
    )  # fmt: skip
    p.set_defaults(func=_cmd_geodesic)

    p = subparsers.add_parser(
        "flow",
        parents=parents,
        help="smooth the mesh by mean curvature flow",
        description="Mean curvature flow dp/dt = -2 H n (a sphere shrinks as sqrt(r0^2 - 4t)); "
        "writes the moved mesh with the field 'displacement'.",
    )
    p.add_argument("input", metavar="IN", help="mesh file")
    p.add_argument("-o", "--output", metavar="OUT", help=out_help.format("flow"))
    p.add_argument("--time-step", type=_positive_float, required=True, help="step tau")
    p.add_argument("--steps", type=_count, default=1, help="number of steps (default 1)")
    p.add_argument(
        "--method", choices=("implicit", "conformal", "explicit"), default="implicit",
        help="backward Euler (default), conformalized (initial Laplacian), or forward Euler",
    )  # fmt: skip
    p.set_defaults(func=_cmd_flow)

    p = subparsers.add_parser(
        "features",
        parents=parents,
        help="ridge and valley lines (.vtp)",
        description="Ridges (maxima of k1 along its direction) and valleys (minima of k2), "
        "Ohtake et al. 2004, written as VTK PolyData lines with the strength per segment.",
    )
    p.add_argument("input", metavar="IN", help="mesh file")
    p.add_argument("-o", "--output", metavar="VTP", help="lines file (default NAME.features.vtp)")
    p.add_argument(
        "--threshold", type=float, default=0.0,
        help="keep segments whose mean |k| is at least this (1/length; default 0)",
    )  # fmt: skip
    p.add_argument(
        "--kind", nargs="+", choices=("ridges", "valleys"), default=["ridges", "valleys"]
    )
    p.add_argument(
        "--estimator", default="quadric",
        help="principal-curvature estimator (default quadric: smooth enough to differentiate)",
    )  # fmt: skip
    p.set_defaults(func=_cmd_features)

    p = subparsers.add_parser(
        "segment",
        parents=parents,
        help="regions of one shape class or curvature sign",
        description="Connected regions of vertices of one shape class (or sign of K or H), "
        "written as the vertex fields 'region' and 'region_class'; prints the region table.",
    )
    p.add_argument("input", metavar="IN", help="mesh file")
    p.add_argument("-o", "--output", metavar="OUT", help=out_help.format("segment"))
    p.add_argument(
        "--by", choices=("shape_class", "gaussian", "mean"), default="shape_class",
        help="classify by shape class (default) or by the sign of K or H",
    )  # fmt: skip
    p.add_argument(
        "--min-region", type=_count, default=0,
        help="merge regions with fewer vertices into a neighbour (default 0)",
    )  # fmt: skip
    p.set_defaults(func=_cmd_segment)
