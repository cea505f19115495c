"""The ``meshcurv`` command line (also ``python -m meshcurv``).

Commands
--------
``meshcurv compute IN... [-o OUT] [--quantities ...] [--overwrite]``
    per-vertex fields to ``.vtp``, ``.ply``, ``.vtu``, ``.vtk``, ``.npz`` or ``.csv`` (by the
    suffix); one summary line per file.
``meshcurv info IN [--json]``
    topology, degenerate elements, curvature statistics and the Gauss-Bonnet check.
``meshcurv render IN -o picture.png --field mean``
    a picture of one field (needs matplotlib: ``pip install "meshcurv[plot]"``); with
    ``-o view.html`` an interactive view of every field (needs plotly: ``"meshcurv[html]"``).
``meshcurv demo``
    everything on a built-in mesh with known curvature; also what ``meshcurv`` alone runs.

Outputs: every target of a ``compute`` run is decided and checked before the first file is read
(:func:`meshcurv.io.plan_outputs`): an input is never overwritten, an existing file only with
``--overwrite``, a symbolic link or read-only file never. Files are written to a temporary
``.NAME.meshcurv-PID-XXXXXXXX.part`` and renamed when complete; SIGTERM (and SIGHUP) remove the
temporary and exit with 128 + the signal number; temporaries left by a killed run are removed by
the next run that writes into that folder.

Exit status: 0 success; 2 an error the user can fix (missing or broken file, unknown format,
empty mesh, refused output, missing optional package, out of memory, usage), printed as one line
``meshcurv: error: ...``; 1 a bug in meshcurv, printed as one ``meshcurv: internal error: ...``
line; 130 interrupted (Ctrl-C), 143 terminated (SIGTERM). ``--verbose`` adds the traceback. With
several inputs a failing file is reported and skipped, and the status at the end is the worst
one. Warnings print as one line ``meshcurv: warning: ...`` each.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import json
import math
import os
import signal
import sys
import time
import traceback
import warnings
import zipfile
import zlib
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

import numpy as np

from ..io import (
    OUTPUT_FORMATS,
    MissingDependencyError,
    curvature_fields,
    plan_outputs,
    read_mesh_info,
    sweep_temporaries,
    write_fields,
)
from ..io.write import ACTIVE_TEMPORARIES

__all__ = ["main"]

#: Exceptions that mean "the user's input or environment is wrong", reported without traceback.
USER_ERRORS = (ValueError, TypeError, OSError, MissingDependencyError)

#: Exceptions of the standard library's decoders that only a damaged file raises.
CORRUPT_FILE_ERRORS = (EOFError, zipfile.BadZipFile, zlib.error)

#: Where to report bugs (printed with an internal error).
BUG_HINT = "this is a bug in meshcurv: please report it with the command and its --verbose output"


@functools.cache
def _quantity_names(principal: bool) -> tuple[str, ...]:
    """Names ``compute --quantities`` accepts: the fields of a :class:`meshcurv.Curvatures`.

    Read off a one-vertex placeholder result through :func:`meshcurv.io.curvature_fields` (what
    ``compute`` writes), so the list follows the dataclass: its array fields, the optional
    principal ones (annotated ``... | None``) only when ``principal``, and the derived properties.
    """
    from ..api import Curvatures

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


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


def _interrupted(exc: BaseException) -> bool:
    """Whether ``exc`` is, or was caused by, a KeyboardInterrupt.

    Ctrl-C inside a compiled kernel can reach Python as a SystemError ("... returned a result
    with an exception set") whose ``__cause__`` is the KeyboardInterrupt.
    """
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


class _Reporter:
    """Prints messages (through tqdm's ``write`` while a progress bar is showing).

    Also carries the options of the run (``args``) and the file being processed (``current``),
    which prefix the warnings of a batch.
    """

    def __init__(self, args=None) -> None:
        self.bar = None
        self.args = args
        self.current: str | None = None

    def say(self, message: str, *, err: bool = False) -> None:
        stream = sys.stderr if err else sys.stdout
        if self.bar is not None:
            self.bar.write(message, file=stream)
        else:
            print(message, file=stream, flush=True)

    def _where(self) -> str:
        return f"{self.current}: " if self.current else ""

    def note(self, message: str) -> None:
        self.say(f"meshcurv: note: {self._where()}{_one_line(message)}", err=True)

    def warning(self, message, category=None, filename=None, lineno=None, file=None, line=None):
        """A ``warnings.showwarning`` replacement: one line, no source line."""
        self.say(f"meshcurv: warning: {self._where()}{_one_line(message)}", err=True)

    def error(self, exc: BaseException, verbose: bool, context: str = "") -> int:
        """Report ``exc`` in one line (after the traceback with ``verbose``); return the status.

        An exception caused by Ctrl-C (see :func:`_interrupted`) is not reported: it is raised
        as the KeyboardInterrupt it is, for :func:`main` to exit with status 130.
        """
        if _interrupted(exc):
            raise KeyboardInterrupt from exc
        if verbose:
            text = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
            self.say(text.rstrip(), err=True)
        status, kind, message = _error_line(exc)
        self.say(f"meshcurv: {kind}: {context}{message}", err=True)
        return status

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
    return _one_line(text)


def _error_line(exc: BaseException) -> tuple[int, str, str]:
    """The exit status, the kind (``error`` or ``internal error``) and the message of ``exc``."""
    if isinstance(exc, MemoryError):
        return (
            2,
            "error",
            (
                "out of memory: the mesh needs more memory than is free (close other programs, "
                "use --no-principal or -q to compute less, or split the mesh)"
            ),
        )
    if isinstance(exc, USER_ERRORS):
        return 2, "error", _describe(exc)
    if isinstance(exc, CORRUPT_FILE_ERRORS):
        detail = _one_line(exc) or type(exc).__name__
        return 2, "error", f"the file is damaged or truncated ({type(exc).__name__}: {detail})"
    detail = _one_line(exc)
    detail = f"{type(exc).__name__}: {detail}" if detail else type(exc).__name__
    return 1, "internal error", f"{detail} ({BUG_HINT})"


def _read_options(args) -> dict:
    """Keywords of :func:`meshcurv.read_mesh` from ``--weld`` and ``--no-weld-stl``."""
    options: dict = {}
    if args is None:
        return options
    if getattr(args, "no_weld_stl", False):
        options["weld_stl"] = False
    weld = getattr(args, "weld", None)
    if weld is not None:
        options["weld"] = weld
    return options


def _read(path: Path, reporter: _Reporter, weld_stl: bool = True):
    """Read a mesh with the run's reading options; apply ``--orient``.

    Warnings (conversion notes, orientation) reach the terminal through the run's warning hook,
    one line each.
    """
    args = reporter.args
    options = _read_options(args)
    if not weld_stl:
        options["weld_stl"] = False
    V, F, info = read_mesh_info(path, **options)
    if getattr(args, "verbose", False):
        reporter.note(f"read by {info.reader} ({info.n_vertices} vertices, {info.n_faces} faces)")
    if info.n_welded or info.n_faces_removed:
        reporter.note(
            f"--weld {info.weld:g} (distance {info.weld_distance:.3g}) joined {info.n_welded} "
            f"vertices and removed {info.n_faces_removed} collapsed faces"
        )
    if getattr(args, "orient", False):
        from ..mesh.orientation import orient_faces

        o = orient_faces(V, F)
        n_flipped = int(np.count_nonzero(o.flipped))
        reporter.note(f"--orient reversed {n_flipped} of {len(F)} faces")
        if not o.orientable:
            warnings.warn(
                "--orient: some component is not orientable (a Moebius-like strip); its faces "
                "cannot all agree, signs of H, k1, k2 stay unreliable there",
                UserWarning,
                stacklevel=2,
            )
        F = o.faces
    return V, F


def _estimator_options(V, F, args) -> dict:
    """Keywords of :func:`meshcurv.compute_curvatures` from the estimator options."""
    options: dict = {}
    if getattr(args, "estimator", None) is not None:
        options["estimator"] = args.estimator
    if getattr(args, "rings", None) is not None:
        options["rings"] = args.rings
    radius = getattr(args, "radius", None)
    if radius is not None:
        value, in_edge_lengths = radius
        if in_edge_lengths:
            from ..api import mean_edge_length

            h = mean_edge_length(V, F)
            if not (math.isfinite(h) and h > 0):
                raise ValueError(
                    f"--radius {value:g}h: the mean edge length h of this mesh is {h:g}; "
                    "give an absolute radius instead"
                )
            value *= h
        options["radius"] = value
    if getattr(args, "smooth", None):
        options["smooth_iterations"] = args.smooth
    return options


def _compute(V, F, args):
    from ..api import compute_curvatures

    return compute_curvatures(
        V,
        F,
        principal=not args.no_principal,
        normal_weighting=args.normal_weighting,
        **_estimator_options(V, F, args),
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


def _plan_compute(args, reporter: _Reporter) -> tuple[list[Path], list[Path], list | None]:
    """Everything ``compute`` checks before reading: options, quantities, every target.

    Returns the inputs, their targets (:func:`meshcurv.io.plan_outputs`) and the quantities;
    removes stale temporaries in the target folders (with a note). A batch runner calls this
    once, then :func:`_compute_file` per pair.
    """
    quantities = _split_names(args.quantities)
    _check_quantities(quantities, not args.no_principal)
    _read_options(args)  # --weld available? before anything is read
    inputs = [Path(p) for p in args.inputs]
    outputs = plan_outputs(inputs, args.output, args.format, overwrite=args.overwrite)
    removed = sweep_temporaries(outputs)
    if removed:
        names = ", ".join(p.name for p in removed[:3]) + (" ..." if len(removed) > 3 else "")
        reporter.note(
            f"removed {len(removed)} temporary file(s) left by an interrupted meshcurv run: {names}"
        )
    return inputs, outputs, quantities


def _compute_file(inp: Path, out: Path, args, reporter: _Reporter, quantities) -> str:
    """Read, compute and write one file; return its summary line (exceptions propagate)."""
    t0 = time.perf_counter()
    V, F = _read(inp, reporter)
    c = _compute(V, F, args)
    fields = curvature_fields(c, quantities)
    write_fields(out, V, F, fields, overwrite=args.overwrite)
    return _summary(inp, out, V, F, c, fields, time.perf_counter() - t0)


def _cmd_compute(args, reporter: _Reporter) -> int:
    if args.workers is not None or args.scheduler is not None or args.force:
        from ..scale.batch import run_cli  # many files on Dask, with summary.csv and resume

        return run_cli(args, reporter)
    inputs, outputs, quantities = _plan_compute(args, reporter)
    status = 0
    failures = 0
    for inp, out in reporter.progress(
        list(zip(inputs, outputs, strict=True)), not args.no_progress, "compute"
    ):
        reporter.current = str(inp) if len(inputs) > 1 else None
        try:
            line = _compute_file(inp, out, args, reporter, quantities)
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


def _rank(status: int) -> int:
    """Order of exit statuses by severity: 0 < 2 (user error) < 1 (bug)."""
    return {0: 0, 2: 1, 1: 2}.get(status, 3)


# --------------------------------------------------------------------------------------------
# info
# --------------------------------------------------------------------------------------------

_PERCENTILES = (1, 5, 50, 95, 99)
_STAT_FIELDS = (("gaussian", "K"), ("mean", "H"), ("k1", "k1"), ("k2", "k2"))


def _stats(c, selected: np.ndarray) -> dict[str, dict | None]:
    """Per quantity: count, min, percentiles, max of the finite selected values (None if none)."""
    out: dict[str, dict | None] = {}
    for name, label in _STAT_FIELDS:
        values = getattr(c, name, None)
        if values is None:
            continue
        v = values[selected & np.isfinite(values)]
        if v.size == 0:
            out[label] = None
            continue
        q = np.percentile(v, (0, *_PERCENTILES, 100))
        keys = ["min", *(f"p{p}" for p in _PERCENTILES), "max"]
        out[label] = {"n": int(v.size), **{k: float(x) for k, x in zip(keys, q, strict=True)}}
    return out


def _jsonable(value):
    """``value`` as JSON data: arrays as lists, NumPy scalars as numbers, NaN and inf as None."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return str(value)


def _report_dict(report) -> dict:
    """Every field and property of a :class:`meshcurv.report.MeshReport`."""
    out = {f.name: getattr(report, f.name) for f in dataclasses.fields(report)}
    for name in dir(type(report)):
        if not name.startswith("_") and isinstance(getattr(type(report), name), property):
            out[name] = getattr(report, name)
    return out


def _info_json(path, V, F, c, report) -> dict:
    from ..mesh.flags import count_flags, usable

    usable = usable(c.flags)
    total, target, notes = report.gauss_bonnet(c)
    return _jsonable(
        {
            "file": str(path),
            "n_vertices": int(V.shape[0]),
            "n_faces": int(F.shape[0]),
            "bounding_box": {"min": V.min(axis=0), "max": V.max(axis=0)},
            "surface_area": float(np.nansum(c.mixed_area)),
            "mesh": _report_dict(report),
            "vertex_flags": count_flags(c.flags),
            "n_usable_vertices": int(np.count_nonzero(usable)),
            "curvature": _stats(c, usable),
            "gauss_bonnet": {
                "sum_angle_defects": total,
                "two_pi_chi": target,
                "difference": total - target,
                "euler_characteristic": report.euler_characteristic,
                "notes": notes,
            },
        }
    )


def _cmd_info(args, reporter: _Reporter) -> int:
    from ..report import inspect_mesh

    path = Path(args.input)
    V, F = _read(path, reporter)
    report = inspect_mesh(V, F)
    c = _compute(V, F, args)
    say = reporter.say
    if getattr(args, "json", False):
        say(json.dumps(_info_json(path, V, F, c, report), indent=2, allow_nan=False))
        return 0
    lo, hi = V.min(axis=0), V.max(axis=0)
    say(f"{path}")
    box = f"{np.array2string(lo, precision=4)} .. {np.array2string(hi, precision=4)}"
    say(f"  bounding box    {box}")
    say(f"  surface area    {np.nansum(c.mixed_area):.6g}")
    for line in report.info_lines(c):
        say(line)
    return 0


# --------------------------------------------------------------------------------------------
# render
# --------------------------------------------------------------------------------------------


def _parse_size(text: str) -> tuple[int, int | None]:
    try:
        parts = [int(x) for x in text.lower().split("x")]
        if len(parts) == 1:
            return parts[0], None
        w, h = parts
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--size must look like 1500x1000 or 1500 (width x height in pixels; width alone: "
            f"as tall as the content); got {text!r}"
        ) from None
    return w, h


def _field_values(c, field: str) -> np.ndarray:
    """Check that ``field`` can be drawn (a scalar, a category, or dir1/dir2 as ticks)."""
    from ..render.style import drawable_fields

    fields = curvature_fields(c)
    drawable = drawable_fields(c)
    if field not in fields:
        raise ValueError(f"unknown --field {field!r}; choose from: {' '.join(drawable)}")
    if field not in drawable:
        raise ValueError(
            f"--field {field} is a vector field; pick a scalar field or dir1/dir2 (ticks): "
            + " ".join(drawable)
        )
    return fields[field]


def _cmd_render(args, reporter: _Reporter) -> int:
    if args.field in _principal_quantities() and args.no_principal:
        raise ValueError(f"--field {args.field} needs principal curvatures: drop --no-principal")
    path = Path(args.input)
    out = Path(args.output) if args.output else path.with_name(f"{path.stem}_{args.field}.png")
    if out.is_dir():
        out = out / f"{path.stem}_{args.field}.png"
    html = out.suffix.lower() in (".html", ".htm")
    if html:
        from ..render.html import DEFAULT_HTML_FACES, plotly_js

        plotly_js()  # fail before the computation if plotly is missing
    else:
        from ..render import import_matplotlib

        import_matplotlib()  # fail before the computation if matplotlib is missing
    V, F = _read(path, reporter, weld_stl=not args.no_weld_stl)
    c = _compute(V, F, args)
    _field_values(c, args.field)
    up_fallback = "y" if path.suffix.lower() == ".obj" else "z"  # the usual axis of the format
    if html:
        from ..render import render_html

        max_faces = DEFAULT_HTML_FACES if args.max_faces is None else args.max_faces
        title = args.title or f"{path.name} ({V.shape[0]:,} vertices, {F.shape[0]:,} faces)"
        render_html(V, F, c, out, field=args.field, title=title, up=args.up,
                    up_fallback=up_fallback, max_faces=max_faces, clip=args.clip)  # fmt: skip
        reporter.say(f"wrote {out}  (open it in a web browser; it needs no network)")
        return 0
    from ..render import render_curvatures

    title = args.title or f"{path.name}: {args.field} ({V.shape[0]} vertices, {F.shape[0]} faces)"
    render_curvatures(
        V,
        F,
        c,
        out,
        field=args.field,
        title=title,
        views=args.views,
        up=args.up,
        up_fallback=up_fallback,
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
    from ..reference import meshes

    if name == "torus":
        return meshes.torus(n_major=96, n_minor=48, major_radius=3.0, minor_radius=1.0)
    return meshes.icosphere(subdivisions=4, radius=1.0)


def _cmd_demo(args, reporter: _Reporter) -> int:
    from ..api import compute_curvatures
    from ..report import inspect_mesh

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
    out = Path(args.output)
    html_out = Path(args.html) if args.html else out.with_suffix(".html")
    title = f"meshcurv demo: mean curvature H on a {args.mesh}"
    try:
        from ..render import import_matplotlib, render_curvatures

        import_matplotlib()
    except MissingDependencyError:
        say(
            "\nno picture: matplotlib is not installed. Get it with "
            "pip install 'meshcurv[plot]', then run: meshcurv demo"
        )
    else:
        render_curvatures(V, F, c, out, field="mean", title=title)
        say(f"\nwrote {out}  (meshcurv render FILE -o picture.png does this for a file)")
    try:
        from ..render.html import plotly_js, render_html

        plotly_js()
    except MissingDependencyError:
        say(
            "no interactive view: plotly is not installed. Get it with "
            "pip install 'meshcurv[html]', then run: meshcurv demo"
        )
        return 0
    render_html(V, F, c, html_out, field="mean", title=f"meshcurv demo: a {args.mesh}")
    say(
        f"wrote {html_out}  (open it in a web browser: rotate, hover, choose the field; "
        "meshcurv render FILE -o view.html does this for a file)"
    )
    return 0


# --------------------------------------------------------------------------------------------
# argument parsing
# --------------------------------------------------------------------------------------------


class _UsageError(Exception):
    """A command line that argparse rejects; reported as one ``meshcurv: error:`` line."""

    def __init__(self, message: str, prog: str) -> None:
        super().__init__(message)
        self.prog = prog


class _ArgumentParser(argparse.ArgumentParser):
    """argparse, raising :class:`_UsageError` instead of printing the usage and exiting."""

    def error(self, message: str):  # noqa: D102
        head, sep, rest = message.partition(": ")
        if head.startswith("argument ") and sep:  # "argument --rings: --rings must be >= 1"
            names = head[len("argument ") :].split("/")
            if any(name in rest for name in names):
                message = rest
        raise _UsageError(message, self.prog)


def _parse_radius(text: str) -> tuple[float, bool]:
    """``--radius``: ``3h`` (3 mean edge lengths) or ``0.02`` (a length in the mesh's units)."""
    t = text.strip().lower()
    relative = t.endswith("h")
    try:
        value = float(t[:-1] if relative else t)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--radius must be a length (0.02) or a multiple of the mean edge length (3h); "
            f"got {text!r}"
        ) from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"--radius must be positive and finite; got {text!r}")
    return value, relative


def _parse_count(name: str, minimum: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be an integer; got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{name} must be >= {minimum}; got {value}")
        return value

    return parse


def _parse_tolerance(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--weld must be a number (a tolerance relative to the bounding box, e.g. 1e-6); "
            f"got {text!r}"
        ) from None
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"--weld must be >= 0 and finite; got {text!r}")
    return value


def _parser() -> argparse.ArgumentParser:
    from .. import __version__
    from ..estimators import ESTIMATORS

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
    mesh_opts.add_argument(
        "--weld", type=_parse_tolerance, metavar="TOL",
        help="join vertices closer than TOL times the bounding-box diagonal (any format; "
        "default: exact duplicates of STL corners only)",
    )  # fmt: skip
    mesh_opts.add_argument(
        "--orient", action="store_true",
        help="orient the faces consistently (outward on closed parts) before computing",
    )  # fmt: skip
    mesh_opts.add_argument(
        "--estimator", choices=ESTIMATORS, default=None,
        help="principal-curvature estimator (default: jet; lsq: the C++ module's fit)",
    )  # fmt: skip
    hood = mesh_opts.add_mutually_exclusive_group()
    hood.add_argument(
        "--rings", type=_parse_count("--rings", 1), metavar="K",
        help="neighbourhood of the estimator: K rings of neighbours (default: the estimator's)",
    )  # fmt: skip
    hood.add_argument(
        "--radius", type=_parse_radius, metavar="R",
        help="neighbourhood as a ball instead: R in mean edge lengths with a trailing h (3h), "
        "or a length in the mesh's units (0.02)",
    )  # fmt: skip
    mesh_opts.add_argument(
        "--smooth", type=_parse_count("--smooth", 0), default=0, metavar="N",
        help="N steps of one-ring smoothing of the curvature tensors (default: 0)",
    )  # fmt: skip

    parser = _ArgumentParser(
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
        "follows the suffix of -o: .vtp (VTK PolyData: ParaView, pyvista), .ply (extra vertex "
        "properties: MeshLab, CloudCompare, Blender), .vtu/.vtk (VTK grids), .npz (NumPy), "
        ".csv (one row per vertex). Existing files are kept unless --overwrite is given; an "
        "input is never overwritten.",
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
        help="output format when -o is a folder or not given (default: ply; vtp for "
        "ParaView/pyvista)",
    )  # fmt: skip
    p.add_argument(
        "--overwrite", action="store_true",
        help="replace output files that exist (never an input, a link or a read-only file)",
    )  # fmt: skip
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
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
    p.set_defaults(func=_cmd_compute)

    p = sub.add_parser(
        "info", parents=[common, mesh_opts], help="summary: topology, defects, curvature stats",
    )  # fmt: skip
    p.add_argument("input", metavar="IN", help="mesh file")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=_cmd_info)

    p = sub.add_parser(
        "render", parents=[common, mesh_opts],
        help="draw the mesh coloured by a field (PNG, or an interactive .html view)",
        description="Draw the mesh coloured by one field, in several depth-correct views, with a "
        "colour bar (limits from robust percentiles of the usable vertices) and a histogram "
        "(needs matplotlib); or, with -o NAME.html, write one self-contained interactive view "
        "with every field, a field selector and hover (needs plotly). Boundary and flagged "
        "vertices are drawn dark grey and left out of the limits; undefined values (shape index "
        "on flat parts, directions at umbilics) grey.",
    )  # fmt: skip
    p.add_argument("input", metavar="IN", help="mesh file")
    p.add_argument(
        "-o", "--output", metavar="OUT",
        help="picture (.png, or .html for the interactive view; default: IN_FIELD.png)",
    )  # fmt: skip
    p.add_argument(
        "-f", "--field", default="mean",
        help="field to show (default: mean): a scalar, shape_class/flags/is_boundary "
        "(categories), or dir1/dir2 (direction ticks)",
    )  # fmt: skip
    p.add_argument(
        "--up", choices=("auto", "x", "y", "z"), default="auto",
        help="vertical axis of the mesh, which names the views (default: auto: the axis of a "
        "flat base if there is one, else y for .obj files, z for others)",
    )  # fmt: skip
    p.add_argument(
        "--views", nargs="+", default=["iso", "front", "top"],
        choices=("iso", "front", "side", "top", "back", "bottom"),
        help="one to four views (default: iso front top)",
    )  # fmt: skip
    p.add_argument(
        "--max-faces", type=int, default=None,
        help="face budget: above it the mesh is decimated by vertex clustering (default: "
        "every face for PNG, 200000 for HTML)",
    )  # fmt: skip
    p.add_argument(
        "--clip", type=float, default=2.0,
        help="percent cut at each end for the colour limits (default: 2)",
    )  # fmt: skip
    p.add_argument(
        "--size", type=_parse_size, default=(1500, None),
        help="WIDTHxHEIGHT or WIDTH pixels (default: 1500 wide, as tall as the content)",
    )  # fmt: skip
    p.add_argument("--title", help="heading of the picture")
    p.set_defaults(func=_cmd_render)

    p = sub.add_parser(
        "demo", parents=[common], help="run everything on a built-in mesh (the default)",
        description="Compute curvature on a built-in mesh, compare with the exact values, "
        "draw a picture (if matplotlib is installed) and write an interactive HTML view (if "
        "plotly is installed).",
    )  # fmt: skip
    p.add_argument("--mesh", choices=("torus", "sphere"), default="torus")
    p.add_argument(
        "-o", "--output", default="meshcurv_demo.png", metavar="PNG",
        help="picture to write (default: meshcurv_demo.png)",
    )  # fmt: skip
    p.add_argument(
        "--html", metavar="HTML",
        help="interactive view to write (default: the picture's name with .html)",
    )  # fmt: skip
    p.add_argument("--no-picture", action="store_true", help="only print the comparison")
    p.set_defaults(func=_cmd_demo)
    from .tools import add_commands  # geodesic, flow, features, segment

    add_commands(sub, [common])
    return parser


def _on_signal(signum, frame) -> None:  # pragma: no cover - runs in a killed process
    """SIGTERM/SIGHUP: remove the temporaries being written, exit with 128 + signum."""
    for tmp in list(ACTIVE_TEMPORARIES):
        try:
            os.unlink(tmp)
        except OSError:
            pass
    try:
        name = signal.Signals(signum).name
        sys.stderr.write(f"meshcurv: terminated by {name}; no partial output left\n")
        sys.stderr.flush()
        sys.stdout.flush()
    except Exception:
        pass
    os._exit(128 + signum)


def _install_signal_handlers() -> dict:
    """Handle SIGTERM and SIGHUP (main thread only); return the previous handlers."""
    previous = {}
    for name in ("SIGTERM", "SIGHUP"):
        signum = getattr(signal, name, None)
        if signum is None:
            continue
        try:
            previous[signum] = signal.signal(signum, _on_signal)
        except (ValueError, OSError):  # not the main thread, or not allowed here
            pass
    return previous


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
    verbose = "-v" in argv or "--verbose" in argv
    try:
        parser = _parser()
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version
        return int(exc.code or 0) if not isinstance(exc.code, str) else 2
    except _UsageError as exc:
        print(
            f"meshcurv: error: {_one_line(exc)} (see {exc.prog} --help)",
            file=sys.stderr,
            flush=True,
        )
        return 2
    except Exception as exc:  # the parser itself failed: a bug
        return _Reporter().error(exc, verbose)
    if args.command is None:
        print("meshcurv: error: no command given (see meshcurv --help)", file=sys.stderr)
        return 2
    reporter = _Reporter(args)
    func: Callable = args.func
    from .._jit import notice_on_stderr

    notice_on_stderr(True)  # "compiling kernels on first use" when the cache is cold
    previous = _install_signal_handlers()
    try:
        with warnings.catch_warnings():  # Python's filters; only the printing changes
            warnings.showwarning = reporter.warning
            return int(func(args, reporter))
    except BrokenPipeError:  # e.g. meshcurv info part.stl | head
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except KeyboardInterrupt:
        reporter.close()
        print("meshcurv: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        reporter.close()
        if _interrupted(exc):  # Ctrl-C inside a compiled kernel, wrapped by Numba
            print("meshcurv: interrupted", file=sys.stderr)
            return 130
        return reporter.error(exc, args.verbose)
    finally:
        notice_on_stderr(False)
        for signum, handler in previous.items():
            try:
                signal.signal(signum, handler)
            except (ValueError, OSError, TypeError):
                pass
