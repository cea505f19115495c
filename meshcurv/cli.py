"""The ``meshcurv`` command line (also ``python -m meshcurv``).

Commands
--------
``meshcurv compute IN... [-o OUT] [--quantities ...]``
    per-vertex fields to ``.ply``, ``.vtu``, ``.vtk``, ``.npz`` or ``.csv`` (by the suffix).
``meshcurv info IN``
    topology, degenerate elements, curvature statistics and the Gauss-Bonnet check.
``meshcurv render IN -o picture.png --field mean``
    a picture of one field (needs matplotlib: ``pip install "meshcurv[plot]"``).
``meshcurv demo``
    everything on a built-in mesh with known curvature; also what ``meshcurv`` alone runs.

Errors a user can cause (missing file, unknown format, empty or broken mesh, unwritable output,
missing optional package) print one line ``meshcurv: error: ...`` and exit with status 2;
``--verbose`` adds the traceback. With several inputs, a bad file is reported and skipped, and
the exit status is 2 at the end. Anything else is a bug: traceback and status 1.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import math
import os
import sys
import time
import traceback
import warnings
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

import numpy as np

from .io import (
    OUTPUT_FORMATS,
    MeshConversionWarning,
    MissingDependencyError,
    curvature_fields,
    output_format,
    read_mesh,
    write_fields,
)

__all__ = ["main"]

#: Exceptions that mean "the user's input or environment is wrong", reported without traceback.
USER_ERRORS = (ValueError, TypeError, OSError, MissingDependencyError)


@functools.cache
def _quantity_names(principal: bool) -> tuple[str, ...]:
    """Names ``compute --quantities`` accepts: the fields of a :class:`meshcurv.Curvatures`.

    Read off a one-vertex placeholder result through :func:`meshcurv.io.curvature_fields` (what
    ``compute`` writes), so the list follows the dataclass: its array fields, the optional
    principal ones (annotated ``... | None``) only when ``principal``, and the derived properties.
    """
    from .api import Curvatures

    values = {}
    for f in dataclasses.fields(Curvatures):
        annotation = str(f.type)
        if "ndarray" not in annotation or (not principal and "None" in annotation):
            continue
        values[f.name] = np.zeros(1)  # only the names matter
    return tuple(curvature_fields(Curvatures(**values, mean_edge_length=1.0)))


def _principal_quantities() -> tuple[str, ...]:
    """Names that exist only with principal curvatures (k1, dir1, shape_index, ...)."""
    base = set(_quantity_names(False))
    return tuple(n for n in _quantity_names(True) if n not in base)


class _Reporter:
    """Prints messages, through tqdm's ``write`` while a progress bar is showing."""

    def __init__(self) -> None:
        self.bar = None

    def say(self, message: str, *, err: bool = False) -> None:
        stream = sys.stderr if err else sys.stdout
        if self.bar is not None:
            self.bar.write(message, file=stream)
        else:
            print(message, file=stream, flush=True)

    def error(self, exc: BaseException, verbose: bool, context: str = "") -> None:
        if verbose:
            text = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
            self.say(text.rstrip(), err=True)
        self.say(f"meshcurv: error: {context}{_describe(exc)}", err=True)

    def progress(self, items: Sequence, enabled: bool, desc: str) -> Iterable:
        """Iterate ``items`` with a tqdm bar on a terminal (or none, if tqdm is missing)."""
        if not enabled or len(items) < 2:
            return items
        try:
            from tqdm import tqdm
        except ImportError:  # optional: pip install "meshcurv[cli]"
            return items
        self.bar = tqdm(items, desc=desc, unit="file", file=sys.stderr, disable=None)
        return self.bar

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _describe(exc: BaseException) -> str:
    """One line for a user error: the message, without ``[Errno N]`` or a traceback."""
    if isinstance(exc, OSError) and exc.strerror:
        text = exc.strerror
        if exc.filename and str(exc.filename) not in text:
            text = f"{text}: {exc.filename}"
    else:
        text = str(exc) or type(exc).__name__
    return " ".join(text.split())


def _read(path: Path, reporter: _Reporter, weld_stl: bool = True):
    """Read a mesh and report the conversion notes (triangulated / skipped cells)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", MeshConversionWarning)
        V, F = read_mesh(path, weld_stl=weld_stl)
    for w in caught:
        if issubclass(w.category, MeshConversionWarning):
            reporter.say(f"meshcurv: note: {w.message}", err=True)
        else:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return V, F


def _compute(V, F, args):
    from .api import compute_curvatures

    return compute_curvatures(
        V, F, principal=not args.no_principal, normal_weighting=args.normal_weighting
    )


def _split_names(values: Sequence[str] | None) -> list[str] | None:
    if not values:
        return None
    return [n for v in values for n in v.replace(",", " ").split()]


# --------------------------------------------------------------------------------------------
# compute
# --------------------------------------------------------------------------------------------


def _check_quantities(names: list[str] | None, principal: bool) -> None:
    if names is None:
        return
    known = _quantity_names(principal)
    unknown = [n for n in names if n not in known]
    if not unknown:
        return
    hint = ""
    if any(Path(n).exists() for n in unknown):
        hint = " (an input file? put --quantities after the input files)"
    elif not principal and any(n in _principal_quantities() for n in unknown):
        hint = " (principal quantities need principal curvatures: drop --no-principal)"
    raise ValueError(
        f"unknown quantit{'y' if len(unknown) == 1 else 'ies'} {', '.join(unknown)}{hint}; "
        f"choose from: {' '.join(known)}"
    )


def _output_paths(inputs: list[Path], output: str | None, fmt: str | None) -> list[Path]:
    """Where each input's fields go; creates an output folder named with a trailing slash."""
    ext = "." + (fmt or "ply")
    if output is not None:
        out = Path(output)
        as_folder = output.endswith(("/", os.sep)) or out.is_dir()
        if not as_folder:
            if out.suffix.lower() not in OUTPUT_FORMATS:
                if len(inputs) > 1:
                    as_folder = True
                else:
                    output_format(out)  # raises with the list of formats
            elif len(inputs) > 1:
                raise ValueError(
                    f"-o {output} is one file but there are {len(inputs)} inputs; "
                    "pass a folder (e.g. -o outdir/)"
                )
            elif fmt is not None and out.suffix.lower() != ext:
                raise ValueError(
                    f"--format {fmt} contradicts the suffix of -o {output}; drop one of them"
                )
            else:
                return [out]
        if out.exists() and not out.is_dir():
            raise ValueError(f"-o {output} is a file, not a folder")
        out.mkdir(parents=True, exist_ok=True)
        folder = out
    else:
        folder = None
    stems = [p.stem for p in inputs]
    paths: list[Path] = []
    used: set[Path] = set()
    for p in inputs:
        base = p.stem if stems.count(p.stem) == 1 else p.name.replace(".", "_")
        if folder is None:  # beside the input, never over it
            base, where = p.stem + ".curvatures", p.parent
        else:
            where = folder
        target, k = where / (base + ext), 2
        while target.resolve() in used or target.resolve() == p.resolve():
            target, k = where / f"{base}_{k}{ext}", k + 1
        used.add(target.resolve())
        paths.append(target)
    return paths


def _cmd_compute(args, reporter: _Reporter) -> int:
    quantities = _split_names(args.quantities)
    _check_quantities(quantities, not args.no_principal)
    inputs = [Path(p) for p in args.inputs]
    outputs = _output_paths(inputs, args.output, args.format)
    failures = 0
    for inp, out in reporter.progress(
        list(zip(inputs, outputs, strict=True)), not args.no_progress, "compute"
    ):
        try:
            V, F = _read(inp, reporter, weld_stl=not args.no_weld_stl)
            c = _compute(V, F, args)
            fields = curvature_fields(c, quantities)
            write_fields(out, V, F, fields)
        except USER_ERRORS as exc:
            failures += 1
            reporter.error(exc, args.verbose, context=f"{inp}: " if len(inputs) > 1 else "")
            continue
        reporter.say(
            f"{inp} -> {out}  ({V.shape[0]} vertices, {F.shape[0]} faces, "
            f"fields: {' '.join(fields)})"
        )
    reporter.close()
    if failures:
        if len(inputs) > 1:
            reporter.say(
                f"meshcurv: {failures} of {len(inputs)} input files failed (see above)", err=True
            )
        return 2
    return 0


# --------------------------------------------------------------------------------------------
# info
# --------------------------------------------------------------------------------------------


def _stats_rows(c, interior: np.ndarray) -> list[str]:
    percentiles = (1, 5, 50, 95, 99)
    head = f"  {'':<14}{'n':>8}{'min':>11}" + "".join(f"{f'p{p}':>11}" for p in percentiles)
    rows = [head + f"{'max':>11}"]
    for name, label in (("gaussian", "K"), ("mean", "H"), ("k1", "k1"), ("k2", "k2")):
        values = getattr(c, name, None)
        if values is None:
            continue
        v = values[interior & np.isfinite(values)]
        if v.size == 0:
            rows.append(f"  {label:<14}{0:>8}   (no finite interior values)")
            continue
        q = np.percentile(v, (0, *percentiles, 100))
        rows.append(f"  {label:<14}{v.size:>8}" + "".join(f"{x:>11.4g}" for x in q))
    return rows


def _report_lines(report) -> list[str]:
    """``str(report)``, plus the vertices that share a position (not in ``report.problems``)."""
    lines = str(report).splitlines()
    k = report.n_coincident_vertices
    if k:
        at = next(i for i, line in enumerate(lines) if line.startswith("problems:"))
        lines[at] = "problems:"  # was "problems: none" if nothing else is wrong
        at += 1 + len(report.problems)
        lines.insert(at, f"  {k} vertices sharing a position (unwelded seams?)")
    return lines


def _gauss_bonnet_lines(c, report) -> list[str]:
    """Sum of angle defects against ``2 pi chi``, the same way for open and closed meshes.

    ``chi`` is :attr:`MeshReport.euler_characteristic`, over the usable faces (repeated-index and
    duplicate faces are ignored by the defects too); isolated vertices are in neither. On the
    boundary the defect is ``pi - angle sum``, the turning of the boundary, so no separate
    boundary term is needed.
    """
    from .flags import ISOLATED

    in_faces = (c.flags & ISOLATED) == 0
    total = float(np.sum(c.angle_defect[in_faces]))
    chi = report.euler_characteristic
    target = 2 * math.pi * chi
    notes = [f"chi = {chi} over the usable faces"]
    if report.n_isolated_vertices:
        notes.append(f"isolated vertices left out: {report.n_isolated_vertices}")
    if report.n_nonmanifold_vertices:  # pi - angle sum counts a bow-tie vertex's fans as one
        notes.append(f"not expected to match at {report.n_nonmanifold_vertices} bow-tie vertices")
    return [
        "Gauss-Bonnet    sum of angle defects = 2 pi chi  (defect pi - angle sum on the boundary)",
        f"  {total:.10g} vs {target:.10g}  (difference {total - target:.3g}; {'; '.join(notes)})",
    ]


def _cmd_info(args, reporter: _Reporter) -> int:
    from .flags import ISOLATED, count_flags
    from .report import inspect_mesh

    path = Path(args.input)
    V, F = _read(path, reporter, weld_stl=not args.no_weld_stl)
    report = inspect_mesh(V, F)
    c = _compute(V, F, args)
    say = reporter.say
    lo, hi = V.min(axis=0), V.max(axis=0)
    say(f"{path}")
    box = f"{np.array2string(lo, precision=4)} .. {np.array2string(hi, precision=4)}"
    say(f"  bounding box    {box}")
    say(f"  surface area    {np.nansum(c.mixed_area):.6g}")
    for line in _report_lines(report):
        say(line)
    flagged = {k: v for k, v in count_flags(c.flags).items() if v}
    say("vertex flags    " + (", ".join(f"{k} {v}" for k, v in flagged.items()) or "none"))
    if not report.consistently_oriented:
        say("  (inconsistent orientation: signs of H, k1, k2 are unreliable there)")
    interior = ~c.is_boundary & ((c.flags & ISOLATED) == 0)
    say(f"curvature over {int(np.count_nonzero(interior))} interior vertices (finite values)")
    for row in _stats_rows(c, interior):
        say(row)
    for line in _gauss_bonnet_lines(c, report):
        say(line)
    return 0


# --------------------------------------------------------------------------------------------
# render
# --------------------------------------------------------------------------------------------


def _parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--size must look like 1500x1000 (width x height in pixels); got {text!r}"
        ) from None
    return w, h


def _field_values(c, field: str) -> np.ndarray:
    fields = curvature_fields(c)
    if field not in fields:
        scalar = [k for k, v in fields.items() if v.ndim == 1]
        raise ValueError(f"unknown --field {field!r}; choose from: {' '.join(scalar)}")
    values = fields[field]
    if values.ndim != 1:
        raise ValueError(f"--field {field} is a vector field; pick a scalar field")
    return values


def _cmd_render(args, reporter: _Reporter) -> int:
    from .render import render_field

    if args.field in _principal_quantities() and args.no_principal:
        raise ValueError(f"--field {args.field} needs principal curvatures: drop --no-principal")
    path = Path(args.input)
    out = Path(args.output) if args.output else path.with_name(f"{path.stem}_{args.field}.png")
    if out.is_dir():
        out = out / f"{path.stem}_{args.field}.png"
    from .render import _import_matplotlib

    _import_matplotlib()  # fail before the computation if matplotlib is missing
    V, F = _read(path, reporter, weld_stl=not args.no_weld_stl)
    c = _compute(V, F, args)
    values = _field_values(c, args.field)
    title = args.title or f"{path.name}: {args.field} ({V.shape[0]} vertices, {F.shape[0]} faces)"
    render_field(
        V,
        F,
        values,
        out,
        field=args.field,
        title=title,
        views=args.views,
        max_faces=args.max_faces,
        clip=args.clip,
        size=args.size,
    )
    reporter.say(f"wrote {out}")
    return 0


# --------------------------------------------------------------------------------------------
# demo
# --------------------------------------------------------------------------------------------


def _demo_mesh(name: str):
    from . import meshes

    if name == "torus":
        return meshes.torus(n_major=96, n_minor=48, major_radius=3.0, minor_radius=1.0)
    return meshes.icosphere(subdivisions=4, radius=1.0)


def _cmd_demo(args, reporter: _Reporter) -> int:
    from .api import compute_curvatures
    from .report import inspect_mesh

    say = reporter.say
    mesh = _demo_mesh(args.mesh)
    V, F = mesh.vertices, mesh.faces
    say(f"meshcurv demo: {args.mesh} with {len(V)} vertices, {len(F)} faces")
    say("computing (the first run compiles the Numba kernels, later runs use the cache) ...")
    t0 = time.perf_counter()
    c = compute_curvatures(V, F)
    say(f"done in {time.perf_counter() - t0:.2f} s\n")
    interior = np.asarray(getattr(mesh, "interior", ~c.is_boundary), dtype=bool)
    say(f"  {'quantity':<10}{'analytic range':>24}{'max |error|':>14}{'rms error':>12}{'rel.':>9}")
    for name in ("gaussian", "mean", "k1", "k2"):
        exact = getattr(mesh, name, None)
        got = getattr(c, name, None)
        if exact is None or got is None:
            continue
        exact = np.broadcast_to(np.asarray(exact, dtype=np.float64), got.shape)
        ok = interior & np.isfinite(got) & np.isfinite(exact)
        err = got[ok] - exact[ok]
        scale = float(np.max(np.abs(exact[ok]))) if ok.any() else float("nan")
        rng = f"{exact[ok].min():.4g} .. {exact[ok].max():.4g}" if ok.any() else "-"
        max_err = float(np.max(np.abs(err))) if err.size else float("nan")
        rms = float(np.sqrt(np.mean(err**2))) if err.size else float("nan")
        say(f"  {name:<10}{rng:>24}{max_err:>14.3e}{rms:>12.3e}{max_err / scale:>9.2%}")
    gb = float(np.nansum(c.angle_defect))
    chi = inspect_mesh(V, F).euler_characteristic  # over the usable faces, as the defects are
    say(
        f"\n  Gauss-Bonnet: sum of angle defects {gb:.10g} vs 2 pi chi = {2 * math.pi * chi:.10g}"
        f" (chi = {chi})"
    )
    if args.no_picture:
        return 0
    try:
        from .render import _import_matplotlib, render_field

        _import_matplotlib()
    except MissingDependencyError:
        say(
            "\nno picture: matplotlib is not installed. Get it with "
            "pip install 'meshcurv[plot]', then run: meshcurv demo"
        )
        return 0
    out = Path(args.output)
    render_field(
        V, F, c.mean, out, field="mean", title=f"meshcurv demo: mean curvature H on a {args.mesh}"
    )
    say(f"\nwrote {out}  (meshcurv render FILE -o picture.png --field mean does this for a file)")
    return 0


# --------------------------------------------------------------------------------------------
# argument parsing
# --------------------------------------------------------------------------------------------


def _parser() -> argparse.ArgumentParser:
    from . import __version__

    common = argparse.ArgumentParser(add_help=False)
    common.add_argument(
        "-v", "--verbose", action="store_true", default=argparse.SUPPRESS,
        help="show the full traceback of errors",
    )  # fmt: skip
    mesh_opts = argparse.ArgumentParser(add_help=False)
    mesh_opts.add_argument(
        "--normal-weighting", choices=("angle", "area", "uniform"), default="angle",
        help="weights of face normals in the vertex normal (default: angle)",
    )  # fmt: skip
    mesh_opts.add_argument(
        "--no-principal", action="store_true",
        help="skip principal curvatures k1, k2, dir1, dir2 (faster)",
    )  # fmt: skip
    mesh_opts.add_argument(
        "--no-weld-stl", action="store_true",
        help="STL: keep every facet corner as its own vertex instead of joining identical ones",
    )  # fmt: skip

    parser = argparse.ArgumentParser(
        prog="meshcurv",
        description="Discrete curvature of triangle meshes. Without a command: run the demo.",
        epilog="Reading mesh files needs meshio (pip install 'meshcurv[io]'); pictures need "
        "matplotlib (pip install 'meshcurv[plot]'). .npz files need neither.",
    )
    parser.add_argument("--version", action="version", version=f"meshcurv {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="show tracebacks of errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser(
        "compute", parents=[common, mesh_opts], help="write per-vertex curvature fields",
        description="Compute per-vertex curvature and write it with the mesh. The format "
        "follows the suffix of -o: .ply (extra vertex properties), .vtu/.vtk (point data), "
        ".npz, .csv (one row per vertex).",
    )  # fmt: skip
    p.add_argument("inputs", nargs="+", metavar="IN", help="mesh file(s): .stl .obj .ply .off ...")
    p.add_argument(
        "-o", "--output", metavar="OUT",
        help="output file, or a folder (trailing /) for several inputs; default: beside each "
        "input as NAME.curvatures.ply",
    )  # fmt: skip
    p.add_argument(
        "-q", "--quantities", nargs="+", metavar="NAME",
        help="fields to write (default: all); names separated by spaces or commas: "
        + " ".join(_quantity_names(True)),
    )  # fmt: skip
    p.add_argument(
        "--format", choices=sorted(f.lstrip(".") for f in OUTPUT_FORMATS),
        help="output format when -o is a folder or not given (default: ply)",
    )  # fmt: skip
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_compute)

    p = sub.add_parser(
        "info", parents=[common, mesh_opts], help="summary: topology, defects, curvature stats",
    )  # fmt: skip
    p.add_argument("input", metavar="IN", help="mesh file")
    p.set_defaults(func=_cmd_info)

    p = sub.add_parser(
        "render", parents=[common, mesh_opts], help="draw the mesh coloured by a field (PNG)",
        description="Draw the mesh coloured by one field, in several views, with a colour bar "
        "(limits from robust percentiles) and a histogram. Needs matplotlib.",
    )  # fmt: skip
    p.add_argument("input", metavar="IN", help="mesh file")
    p.add_argument("-o", "--output", metavar="PNG", help="picture (default: IN_FIELD.png)")
    p.add_argument("-f", "--field", default="mean", help="scalar field to show (default: mean)")
    p.add_argument(
        "--views", nargs="+", default=["iso", "front", "top"],
        choices=("iso", "front", "side", "top", "back", "bottom"),
        help="one to four views (default: iso front top)",
    )  # fmt: skip
    p.add_argument(
        "--max-faces", type=int, default=200_000,
        help="draw a uniform random sample of this many faces above it (default: 200000)",
    )  # fmt: skip
    p.add_argument(
        "--clip", type=float, default=2.0,
        help="percent cut at each end for the colour limits (default: 2)",
    )  # fmt: skip
    p.add_argument("--size", type=_parse_size, default=(1500, 1000), help="WIDTHxHEIGHT pixels")
    p.add_argument("--title", help="heading of the picture")
    p.set_defaults(func=_cmd_render)

    p = sub.add_parser(
        "demo", parents=[common], help="run everything on a built-in mesh (the default)",
        description="Compute curvature on a built-in mesh, compare with the exact values and "
        "draw a picture (if matplotlib is installed).",
    )  # fmt: skip
    p.add_argument("--mesh", choices=("torus", "sphere"), default="torus")
    p.add_argument(
        "-o", "--output", default="meshcurv_demo.png", metavar="PNG",
        help="picture to write (default: meshcurv_demo.png)",
    )  # fmt: skip
    p.add_argument("--no-picture", action="store_true", help="only print the comparison")
    p.set_defaults(func=_cmd_demo)
    __import__("meshcurv.cli_tools").cli_tools.add_commands(sub, [common])
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status (0 ok, 2 user error, 1 bug).

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name (default: ``sys.argv[1:]``). Empty: run the demo.

    Returns
    -------
    int
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv:
        print("meshcurv: no command given, running the demo (see meshcurv --help)")
        argv = ["demo"]
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, usage errors (status 2)
        return int(exc.code or 0) if not isinstance(exc.code, str) else 2
    if args.command is None:
        parser.print_help()
        return 2
    reporter = _Reporter()
    func: Callable = args.func
    try:
        return int(func(args, reporter))
    except BrokenPipeError:  # e.g. meshcurv info part.stl | head
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except USER_ERRORS as exc:
        reporter.close()
        reporter.error(exc, args.verbose)
        return 2
    except KeyboardInterrupt:
        reporter.close()
        print("meshcurv: interrupted", file=sys.stderr)
        return 130
