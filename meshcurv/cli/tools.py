"""The verbs built on curvature: ``geodesic``, ``flow``, ``features``, ``segment``.

``meshcurv geodesic IN --source 0 [-o OUT]``
    geodesic distance from the source vertices (heat method, or ``--method edges``), written as
    the vertex field ``distance``.
``meshcurv flow IN --time-step 0.001 --steps 10 [-o OUT]``
    the mesh after mean curvature flow, with the field ``displacement`` (distance moved);
    progress on standard error.
``meshcurv features IN [-o lines.vtp] [--threshold T]``
    ridge and valley lines as VTK PolyData lines (``.vtp``).
``meshcurv segment IN [-o OUT] [--by shape_class] [--min-region N]``
    connected regions of one shape class or curvature sign, as the vertex fields ``region`` and
    ``region_class``; prints the region table.

Mesh outputs follow the suffix of ``-o`` like ``meshcurv compute`` (``.vtp``, ``.ply``,
``.vtu``, ``.vtk``, ``.npz``, ``.csv``); the default is ``NAME.<verb>.ply`` beside the input
(``.npz`` for ``.npz`` inputs). Outputs are planned as for every verb
(:func:`meshcurv.cli.common.plan_output`): never an input, an existing file only with
``--overwrite``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from ..io import OUTPUT_FORMATS, write_fields
from . import common
from .common import MESH_OUTPUTS, Reporter

#: Seconds between two progress lines of ``flow`` when tqdm is not installed.
PROGRESS_SECONDS = 5.0


def _mesh_output(args, reporter: Reporter, verb: str) -> Path:
    src = Path(args.input)
    suffix = ".npz" if src.suffix.lower() == ".npz" and args.output is None else ".ply"
    return common.plan_output(
        args, reporter, f"{src.stem}.{verb}{suffix}", tuple(OUTPUT_FORMATS), verb
    )


def run_geodesic(args, reporter: Reporter) -> int:
    """Distance from the source vertices."""
    from ..applications.geodesic import HeatGeodesics, edge_distance

    out = _mesh_output(args, reporter, "geodesic")
    V, F = common.read(Path(args.input), reporter)
    sources = np.array(args.source, dtype=np.int64)
    t0 = time.perf_counter()
    if args.method == "heat":
        d = HeatGeodesics(V, F, time_factor=args.time_factor).distance(sources)
    else:
        d = edge_distance(V, F, sources, max_distance=args.max_distance)
    seconds = time.perf_counter() - t0
    write_fields(out, V, F, {"distance": d}, overwrite=args.overwrite)
    finite = d[np.isfinite(d)]
    reporter.say(
        f"distance from {sources.size} source(s) on {V.shape[0]} vertices ({args.method}, "
        f"{seconds:.2f} s): max {finite.max():.6g}; {d.size - finite.size} unreached"
    )
    reporter.say(f"wrote {out}")
    return 0


class FlowProgress:
    """``progress(done, steps)`` of the flow: a tqdm bar, or a line every few seconds.

    tqdm shows its bar only on a terminal; without tqdm a line ``flow: step 40 of 100`` goes
    to standard error every :data:`PROGRESS_SECONDS` seconds (none for a run shorter than that).
    """

    def __init__(self, steps: int, enabled: bool) -> None:
        self.bar = None
        self.enabled = enabled and steps > 1
        self.last = time.monotonic()
        if not self.enabled:
            return
        try:
            from tqdm import tqdm
        except ImportError:  # optional: pip install "meshcurv[cli]"
            return
        self.bar = tqdm(total=steps, desc="flow", unit="step", file=sys.stderr, disable=None)

    def __call__(self, done: int, steps: int) -> None:
        """Called by the flow after each step."""
        if self.bar is not None:
            self.bar.update(done - self.bar.n)
        elif self.enabled and time.monotonic() - self.last >= PROGRESS_SECONDS:
            self.last = time.monotonic()
            print(f"flow: step {done} of {steps} ({done / steps:.0%})", file=sys.stderr, flush=True)

    def close(self) -> None:
        """Close the bar, if one is showing."""
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def run_flow(args, reporter: Reporter) -> int:
    """The mesh after mean curvature flow."""
    from ..applications.flow import mean_curvature_flow

    out = _mesh_output(args, reporter, "flow")
    V, F = common.read(Path(args.input), reporter)
    t0 = time.perf_counter()
    progress = FlowProgress(args.steps, not args.no_progress)
    try:
        W = mean_curvature_flow(
            V, F, args.time_step, args.steps, method=args.method, progress=progress
        )
    finally:
        progress.close()
    seconds = time.perf_counter() - t0
    moved = np.linalg.norm(W - V, axis=1)
    write_fields(out, W, F, {"displacement": moved}, overwrite=args.overwrite)
    reporter.say(
        f"{args.method} mean curvature flow to t = {args.time_step * args.steps:.6g} "
        f"({args.steps} steps, {seconds:.2f} s): vertices moved up to {moved.max():.6g}"
    )
    reporter.say(f"wrote {out}")
    return 0


def run_features(args, reporter: Reporter) -> int:
    """Ridge and valley lines."""
    from ..api import compute_curvatures
    from ..applications.features import ridges, valleys, write_vtp

    src = Path(args.input)
    out = common.plan_output(args, reporter, f"{src.stem}.features.vtp", (".vtp",), "features")
    V, F = common.read(src, reporter)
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


def run_segment(args, reporter: Reporter) -> int:
    """Regions of one shape class or curvature sign."""
    from ..api import compute_curvatures
    from ..applications.segment import by_curvature_sign, by_shape_class

    out = _mesh_output(args, reporter, "segment")
    V, F = common.read(Path(args.input), reporter)
    c = compute_curvatures(V, F)
    if args.by == "shape_class":
        s = by_shape_class(c, F, min_region=args.min_region)
    else:
        s = by_curvature_sign(c, F, quantity=args.by, min_region=args.min_region)
    write_fields(out, V, F, s.fields(), overwrite=args.overwrite)
    reporter.say(s.table())
    reporter.say(f"wrote {out}")
    return 0


def _mesh_out_help(verb: str) -> str:
    return (
        f"output file or folder (format by suffix: {MESH_OUTPUTS}); default: NAME.{verb}.ply "
        "beside the input (.npz for .npz inputs)"
    )


def _option(*flags: str, **kwargs) -> tuple[tuple[str, ...], dict]:
    """One option of a verb: the arguments of ``add_argument``."""
    return flags, kwargs


#: Every verb: (name, help, description, help of -o, run, its own options).
VERB_TABLE = (
    (
        "geodesic",
        "geodesic distance from source vertices (heat method)",
        "Geodesic distance from the source vertices by the heat method (Crane et al. 2013), "
        "or along mesh edges (Dijkstra), written as the vertex field 'distance'.",
        _mesh_out_help("geodesic"),
        run_geodesic,
        (
            _option(
                "-s",
                "--source",
                type=common.count,
                action="append",
                required=True,
                metavar="VERTEX",
                help="source vertex index (repeat for several)",
            ),  # fmt: skip
            _option("--method", choices=("heat", "edges"), default="heat"),
            _option(
                "--time-factor",
                type=common.positive_float,
                default=1.0,
                help="heat time t = FACTOR * h^2 (default 1)",
            ),  # fmt: skip
            _option(
                "--max-distance",
                type=common.positive_float,
                default=float("inf"),
                help="--method edges: stop the search at this distance",
            ),  # fmt: skip
        ),
    ),
    (
        "flow",
        "smooth the mesh by mean curvature flow",
        "Mean curvature flow dp/dt = -2 H n (a sphere shrinks as sqrt(r0^2 - 4t)); writes "
        "the moved mesh with the field 'displacement'. Progress goes to standard error.",
        _mesh_out_help("flow"),
        run_flow,
        (
            _option("--time-step", type=common.positive_float, required=True, help="step tau"),
            _option(
                "--steps",
                type=common.count,
                default=1,
                help="number of steps (default 1; at most 100,000: take a larger --time-step "
                "instead)",
            ),  # fmt: skip
            _option(
                "--method",
                choices=("implicit", "conformal", "explicit"),
                default="implicit",
                help="backward Euler (default), conformalized (initial Laplacian), or forward "
                "Euler",
            ),  # fmt: skip
            _option("--no-progress", action="store_true", help="no progress on standard error"),
        ),
    ),
    (
        "features",
        "ridge and valley lines (.vtp)",
        "Ridges (maxima of k1 along its direction) and valleys (minima of k2), Ohtake et "
        "al. 2004, written as VTK PolyData lines (.vtp) with the strength per segment.",
        "lines file or folder (.vtp; default NAME.features.vtp beside the input)",
        run_features,
        (
            _option(
                "--threshold",
                type=float,
                default=0.0,
                help="keep segments whose mean |k| is at least this (1/length; default 0)",
            ),  # fmt: skip
            _option(
                "--kind",
                nargs="+",
                choices=("ridges", "valleys"),
                default=["ridges", "valleys"],
            ),  # fmt: skip
            _option(
                "--estimator",
                default="quadric",
                help="principal-curvature estimator (default quadric: smooth enough to "
                "differentiate)",
            ),  # fmt: skip
        ),
    ),
    (
        "segment",
        "regions of one shape class or curvature sign",
        "Connected regions of vertices of one shape class (or sign of K or H), written as "
        "the vertex fields 'region' and 'region_class'; prints the region table.",
        _mesh_out_help("segment"),
        run_segment,
        (
            _option(
                "--by",
                choices=("shape_class", "gaussian", "mean"),
                default="shape_class",
                help="classify by shape class (default) or by the sign of K or H",
            ),  # fmt: skip
            _option(
                "--min-region",
                type=common.count,
                default=0,
                help="merge regions with fewer vertices into a neighbour (default 0)",
            ),  # fmt: skip
        ),
    ),
)


def add_arguments(subparsers, parents) -> None:
    """Add ``geodesic``, ``flow``, ``features`` and ``segment`` to the parser.

    Each reads one mesh and writes one file: ``IN``, ``-o``, ``--overwrite``, then the options
    of its row of :data:`VERB_TABLE`. ``parents``: the shared options and those of reading a
    mesh.
    """
    for name, help, description, out_help, run, options in VERB_TABLE:
        p = subparsers.add_parser(name, parents=parents, help=help, description=description)
        common.add_input(p)
        common.add_output(p, "OUT", out_help)
        common.add_overwrite(p)
        for flags, kwargs in options:
            p.add_argument(*flags, **kwargs)
        p.set_defaults(func=run)
