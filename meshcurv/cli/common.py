"""What every verb of the command line shares.

The reporter (messages, warnings, errors in one line each), reading a mesh with the run's
options (``--weld``, ``--no-weld-stl``, ``--orient``) and its notes, the option parsers and the
parent parsers holding the common options, and the output planner every verb that writes a
file uses (:func:`plan_output`).
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import math
import re
import sys
import traceback
import warnings
import zipfile
import zlib
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from ..io import (
    MissingDependencyError,
    curvature_fields,
    read_mesh_info,
    sweep_temporaries,
)
from ..io import plan_output as plan_single_output

#: Exceptions that mean "the user's input or environment is wrong", reported without traceback.
USER_ERRORS = (ValueError, TypeError, OSError, MissingDependencyError)

#: Exceptions of the standard library's decoders that only a damaged file raises.
CORRUPT_FILE_ERRORS = (EOFError, zipfile.BadZipFile, zlib.error)

#: Where to report bugs (printed with an internal error).
BUG_HINT = "this is a bug in meshcurv: please report it with the command and its --verbose output"

#: Output suffixes of the mesh writers (:func:`meshcurv.write_fields`), as help text.
MESH_OUTPUTS = ".vtp .ply .vtu .vtk .npz .csv (.vtu and .vtk need meshio)"

#: What reading each input format needs, as help text.
INPUT_FORMATS = (
    ".stl .obj .off .npz and ASCII or binary triangle .ply (nothing extra), other .ply "
    "(plyfile), .vtk .vtu .msh ... (meshio)"
)

#: The library's advice in Python, and the same for the command line.
_PYTHON_FIXES = (
    (
        re.compile(r"fix the faces with meshcurv\.orient_faces\(V, F\)\.faces"),
        "rerun with --orient",
    ),
    (re.compile(r"fix: meshcurv\.orient_faces"), "fix: rerun with --orient"),
)


def one_line(text: object) -> str:
    """``text`` with every run of white space (newlines too) as one space."""
    return " ".join(str(text).split())


def interrupted(exc: BaseException) -> bool:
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


def cli_advice(message: str) -> str:
    """A library message with its Python fix replaced by the command-line option."""
    for pattern, replacement in _PYTHON_FIXES:
        message = pattern.sub(replacement, message)
    return message


class Reporter:
    """Prints messages (through tqdm's ``write`` while a progress bar is showing).

    Also carries the options of the run (``args``) and the file being processed (``current``),
    which prefix the warnings of a batch.
    """

    def __init__(self, args=None) -> None:
        self.bar = None
        self.args = args
        self.current: str | None = None

    def say(self, message: str, *, err: bool = False) -> None:
        """Print ``message`` on standard output (standard error with ``err``)."""
        stream = sys.stderr if err else sys.stdout
        if self.bar is not None:
            self.bar.write(message, file=stream)
        else:
            print(message, file=stream, flush=True)

    def _named(self, message: str) -> str:
        """``message`` with the file being processed in front, once.

        The readers start their messages with the file's name (``a.obj: triangulated ...``);
        in a batch that name becomes the path given, so the file is named once, as given.
        """
        if not self.current:
            return message
        for prefix in (f"{self.current}: ", f"{Path(self.current).name}: "):
            if message.startswith(prefix):
                message = message[len(prefix) :]
                break
        return f"{self.current}: {message}"

    def note(self, message: str) -> None:
        """Print ``meshcurv: note: ...`` on standard error."""
        self.say(f"meshcurv: note: {self._named(one_line(message))}", err=True)

    def warning(self, message, category=None, filename=None, lineno=None, file=None, line=None):
        """A ``warnings.showwarning`` replacement: one line, no source line, CLI advice."""
        self.say(f"meshcurv: warning: {self._named(cli_advice(one_line(message)))}", err=True)

    def error(self, exc: BaseException, verbose: bool, context: str = "") -> int:
        """Report ``exc`` in one line (after the traceback with ``verbose``); return the status.

        An exception caused by Ctrl-C (see :func:`interrupted`) is not reported: it is raised
        as the KeyboardInterrupt it is, for :func:`meshcurv.cli.main.main` to exit with 130.
        """
        if interrupted(exc):
            raise KeyboardInterrupt from exc
        if verbose:
            text = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
            self.say(text.rstrip(), err=True)
        status, kind, message = error_line(exc)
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
        """Close the progress bar, if one is showing."""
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
    return one_line(text)


def error_line(exc: BaseException) -> tuple[int, str, str]:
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
        detail = one_line(exc) or type(exc).__name__
        return 2, "error", f"the file is damaged or truncated ({type(exc).__name__}: {detail})"
    detail = one_line(exc)
    detail = f"{type(exc).__name__}: {detail}" if detail else type(exc).__name__
    return 1, "internal error", f"{detail} ({BUG_HINT})"


# --------------------------------------------------------------------------------------------
# reading and computing
# --------------------------------------------------------------------------------------------


def read_options(args) -> dict:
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


def read(path: Path, reporter: Reporter):
    """Read a mesh with the run's reading options; apply ``--orient``.

    Warnings (conversion notes, orientation) reach the terminal through the run's warning hook,
    one line each.
    """
    args = reporter.args
    V, F, info = read_mesh_info(path, **read_options(args))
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


def estimator_options(V, F, args) -> dict:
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


def compute(V, F, args):
    """:func:`meshcurv.compute_curvatures` with the options of the run."""
    from ..api import compute_curvatures

    return compute_curvatures(
        V,
        F,
        principal=not args.no_principal,
        normal_weighting=args.normal_weighting,
        **estimator_options(V, F, args),
    )


@functools.cache
def quantity_names(principal: bool) -> tuple[str, ...]:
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


def principal_quantities() -> tuple[str, ...]:
    """Names that exist only with principal curvatures (k1, dir1, shape_index, ...)."""
    base = set(quantity_names(False))
    return tuple(n for n in quantity_names(True) if n not in base)


# --------------------------------------------------------------------------------------------
# outputs
# --------------------------------------------------------------------------------------------


def plan_output(
    args, reporter: Reporter, default_name: str, suffixes: Sequence[str], what: str
) -> Path:
    """The one output file of a verb, checked before anything is read.

    ``-o FILE``; ``-o FOLDER`` (a trailing ``/`` or an existing folder): ``default_name`` in
    it; without ``-o``: ``default_name`` beside the input (in the current folder for verbs
    without an input). The suffix must be one of ``suffixes`` (``what`` names the verb in the
    message). The checks are those of ``meshcurv compute`` (:func:`meshcurv.io.plan_output`):
    never an input, an existing file only with ``--overwrite``, never a link, a folder or a
    read-only file. Removes stale temporaries in the target's folder (with a note).
    """
    inputs = [Path(args.input)] if getattr(args, "input", None) else []
    output = getattr(args, "output", None)
    if output is None:
        target = inputs[0].with_name(default_name) if inputs else Path(default_name)
    elif str(output).endswith(("/", "\\")) or Path(output).is_dir():
        target = Path(output) / default_name
    else:
        target = Path(output)
    if target.suffix.lower() not in suffixes:
        raise ValueError(
            f"{what} writes {' '.join(suffixes)}; got -o {target} ({target.suffix or 'no suffix'})"
        )
    plan_single_output(target, inputs, overwrite=getattr(args, "overwrite", False))
    sweep_note(reporter, [target])
    return target


def sweep_note(reporter: Reporter, targets: Sequence[Path]) -> None:
    """Remove stale temporaries in the folders of ``targets``; say so in one note."""
    removed = sweep_temporaries(targets)
    if removed:
        names = ", ".join(p.name for p in removed[:3]) + (" ..." if len(removed) > 3 else "")
        reporter.note(
            f"removed {len(removed)} temporary file(s) left by an interrupted meshcurv run: {names}"
        )


# --------------------------------------------------------------------------------------------
# option parsers and the shared options
# --------------------------------------------------------------------------------------------


def parse_radius(text: str) -> tuple[float, bool]:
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


def parse_count(name: str, minimum: int):
    """A parser of whole numbers ``>= minimum`` for the option ``name``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be an integer; got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{name} must be >= {minimum}; got {value}")
        return value

    return parse


def parse_tolerance(text: str) -> float:
    """``--weld``: a finite tolerance ``>= 0`` relative to the bounding box."""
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


def _number(text: str, convert, accept, kind: str, expected: str):
    """``convert(text)`` if it converts and ``accept`` takes it; else an argparse error."""
    try:
        value = convert(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {kind}; got {text!r}") from None
    if not accept(value):
        raise argparse.ArgumentTypeError(f"expected {expected}; got {text!r}")
    return value


def positive_float(text: str) -> float:
    """A finite number ``> 0``."""
    return _number(
        text, float, lambda v: v > 0 and math.isfinite(v), "a number", "a positive number"
    )


def non_negative_float(text: str) -> float:
    """A finite number ``>= 0``."""
    return _number(text, float, lambda v: v >= 0 and math.isfinite(v), "a number", "a number >= 0")


def count(text: str) -> int:
    """A whole number ``>= 0``."""
    return _number(text, int, lambda v: v >= 0, "a whole number", "a number >= 0")


def add_input(parser: argparse.ArgumentParser) -> None:
    """``IN``, the mesh file of a verb that reads one."""
    parser.add_argument("input", metavar="IN", help="mesh file")


def add_output(
    parser: argparse.ArgumentParser, metavar: str, help: str, default: str | None = None
) -> None:
    """``-o/--output``, on every verb that writes: ``help`` names what it writes and the default."""
    parser.add_argument("-o", "--output", default=default, metavar=metavar, help=help)


def add_no_progress(parser: argparse.ArgumentParser, help: str = "no progress bar") -> None:
    """``--no-progress``, on the verbs that show progress."""
    parser.add_argument("--no-progress", action="store_true", help=help)


def add_overwrite(parser: argparse.ArgumentParser) -> None:
    """``--overwrite``, the same on every verb that writes."""
    parser.add_argument(
        "--overwrite", action="store_true",
        help="replace output files that exist (never an input, a link or a read-only file)",
    )  # fmt: skip


def verbose_parent() -> argparse.ArgumentParser:
    """The parent parser of every verb: ``-v/--verbose``."""
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument(
        "-v", "--verbose", action="store_true", default=argparse.SUPPRESS,
        help="show the full traceback of errors",
    )  # fmt: skip
    return common


def reading_parent() -> argparse.ArgumentParser:
    """The options of reading a mesh: ``--weld``, ``--no-weld-stl``, ``--orient``."""
    p = argparse.ArgumentParser(add_help=False)
    p.add_argument(
        "--no-weld-stl", action="store_true",
        help="STL: keep every facet corner as its own vertex instead of joining identical ones",
    )  # fmt: skip
    p.add_argument(
        "--weld", type=parse_tolerance, metavar="TOL",
        help="join vertices closer than TOL times the bounding-box diagonal (any format; "
        "default: exact duplicates of STL corners only)",
    )  # fmt: skip
    p.add_argument(
        "--orient", action="store_true",
        help="orient the faces consistently (outward on closed parts) before computing",
    )  # fmt: skip
    return p


def curvature_parent() -> argparse.ArgumentParser:
    """The options of the computation (``compute``, ``info``, ``render``), with reading's."""
    from ..estimators import ESTIMATORS

    p = argparse.ArgumentParser(add_help=False, parents=[reading_parent()])
    p.add_argument(
        "--normal-weighting", choices=("angle", "area", "uniform"), default="angle",
        help="weights of face normals in the vertex normal (default: angle)",
    )  # fmt: skip
    p.add_argument(
        "--no-principal", action="store_true",
        help="skip principal curvatures k1, k2, dir1, dir2 (faster)",
    )  # fmt: skip
    p.add_argument(
        "--estimator", choices=ESTIMATORS, default=None,
        help="principal-curvature estimator (default: jet; lsq: the C++ module's fit)",
    )  # fmt: skip
    hood = p.add_mutually_exclusive_group()
    hood.add_argument(
        "--rings", type=parse_count("--rings", 1), metavar="K",
        help="neighbourhood of the estimator: K rings of neighbours (default: the estimator's)",
    )  # fmt: skip
    hood.add_argument(
        "--radius", type=parse_radius, metavar="R",
        help="neighbourhood as a ball instead: R in mean edge lengths with a trailing h (3h), "
        "or a length in the mesh's units (0.02)",
    )  # fmt: skip
    p.add_argument(
        "--smooth", type=parse_count("--smooth", 0), default=0, metavar="N",
        help="N steps of one-ring smoothing of the curvature tensors (default: 0)",
    )  # fmt: skip
    return p


# --------------------------------------------------------------------------------------------
# optional packages of the pictures (the one place that names the render layer's checks)
# --------------------------------------------------------------------------------------------


def require_matplotlib() -> None:
    """Raise :class:`meshcurv.io.MissingDependencyError` unless matplotlib can be imported."""
    from ..render import import_matplotlib

    import_matplotlib()


def require_plotly() -> None:
    """Raise :class:`meshcurv.io.MissingDependencyError` unless plotly.js can be embedded."""
    from ..render.html import plotly_js

    plotly_js()
