"""The ``meshcurv`` command line (also ``python -m meshcurv``).

The entry point :func:`main`, the top-level parser assembled from the verbs (one module each:
:mod:`~meshcurv.cli.compute`, :mod:`~meshcurv.cli.info`, :mod:`~meshcurv.cli.render`,
:mod:`~meshcurv.cli.demo`, :mod:`~meshcurv.cli.sample`, :mod:`~meshcurv.cli.tools` for geodesic,
flow, features and segment, and :mod:`~meshcurv.cli.remesh`; each with ``add_arguments`` and
``run``), the exit statuses and the signal handlers.

Outputs: every verb decides and checks its outputs before it reads anything
(:func:`meshcurv.io.plan_outputs`, :func:`meshcurv.io.plan_output`): an input is never
overwritten, an existing file only with ``--overwrite``, a symbolic link or read-only file never.
Files are written to a temporary ``.NAME.meshcurv-PID-XXXXXXXX.part`` and renamed when complete;
SIGTERM (and SIGHUP) remove the temporary and exit with 128 + the signal number; temporaries left
by a killed run are removed by the next run that writes into that folder.

Exit status: 0 success; 2 an error the user can fix (missing or broken file, unknown format,
empty mesh, refused output, missing optional package, out of memory, usage), printed as one line
``meshcurv: error: ...``; 1 a bug in meshcurv, printed as one ``meshcurv: internal error: ...``
line; 130 interrupted (Ctrl-C), 143 terminated (SIGTERM). ``--verbose`` adds the traceback. With
several inputs a failing file is reported and skipped, and the status at the end is the worst
one. Warnings print as one line ``meshcurv: warning: ...`` each.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import warnings
from collections.abc import Callable, Sequence

from ..io.write import ACTIVE_TEMPORARIES
from . import common, compute, demo, info, remesh, render, sample, tools
from .common import INPUT_FORMATS, Reporter, one_line
from .common import interrupted as _interrupted

__all__ = ["main"]

#: The verbs, in the order of ``meshcurv --help``; each has add_arguments() and run().
VERBS = (compute, info, render, demo, sample, tools, remesh)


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


def _parser() -> argparse.ArgumentParser:
    """The top-level parser, assembled from the verbs."""
    from .. import __version__

    verbose = common.verbose_parent()
    reading = common.reading_parent()
    curvature = common.curvature_parent()
    parser = _ArgumentParser(
        prog="meshcurv",
        description="Discrete curvature of triangle meshes. Without a command: run the demo.",
        epilog=f"Reading mesh files: {INPUT_FORMATS}; install both with pip install "
        "'meshcurv[io]'. Writing: .vtp .ply .npz .csv need nothing extra, .vtu .vtk meshio. "
        "Pictures need matplotlib ('meshcurv[plot]'), .html views plotly ('meshcurv[html]').",
    )
    parser.add_argument("--version", action="version", version=f"meshcurv {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="show tracebacks of errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    parents = {
        compute: [verbose, curvature], info: [verbose, curvature], render: [verbose, curvature],
        demo: [verbose], sample: [verbose], tools: [verbose, reading], remesh: [verbose, reading],
    }  # fmt: skip
    for verb in VERBS:
        verb.add_arguments(sub, parents[verb])
    return parser


def _silence_stdout() -> None:
    """Point standard output at the null device, so that the flush at exit raises nothing."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # no file descriptor (captured output)
        pass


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
            f"meshcurv: error: {one_line(exc)} (see {exc.prog} --help)",
            file=sys.stderr,
            flush=True,
        )
        return 2
    except Exception as exc:  # the parser itself failed: a bug
        return Reporter().error(exc, verbose)
    if args.command is None:
        print("meshcurv: error: no command given (see meshcurv --help)", file=sys.stderr)
        return 2
    reporter = Reporter(args)
    func: Callable = args.func
    from .._jit import notice_on_stderr

    notice_on_stderr(True)  # "compiling kernels on first use" when the cache is cold
    previous = _install_signal_handlers()
    try:
        with warnings.catch_warnings():  # Python's filters; only the printing changes
            warnings.showwarning = reporter.warning
            return int(func(args, reporter))
    except BrokenPipeError:  # e.g. meshcurv info part.stl | head: the reader has what it wants
        _silence_stdout()
        return 0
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
