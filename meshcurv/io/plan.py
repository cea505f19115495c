"""Where the outputs of a batch go, decided for every file before any file is read.

:func:`.plan_outputs` turns the inputs of ``meshcurv compute`` and its ``-o``/``--format`` options
into one target path per input and checks all of them at once, so that a batch either starts
with every output known to be safe or does not start at all:

* **An input is never a target.** Paths are compared as the files they name: after resolving
  ``..``, symbolic links (of the file and of its folders) and hard links, so ``./sub/../a.ply``,
  a link to ``a.ply`` and ``a.ply`` are the same file. An explicit ``-o`` that names an input is
  an error; a generated name that would hit an input (``x.ply`` and ``x_2.ply`` into ``./``,
  ``a.ply`` and ``a.curvatures.ply``) moves on to the next free name.
* **No two targets are the same file**, also when two folders are spelled differently.
* **An existing file is not replaced** unless ``overwrite`` is true; a symbolic link, a folder
  and a read-only file are never replaced (see :func:`meshcurv.io.check_writable_target`).
* **Generated names depend only on the inputs**, never on which files happen to exist, so a run
  repeated with ``--overwrite`` replaces the files of the first run instead of adding new ones.

Generated names: beside each input ``NAME.curvatures.EXT``; in an output folder ``NAME.EXT``.
Inputs whose names differ only in their suffix (``a.ply``, ``a.obj``) keep it in the name
(``a_ply.EXT``, ``a_obj.EXT``); a name already taken gets ``_2``, ``_3``, ...
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path

from .write import OUTPUT_FORMATS, check_writable_target, output_format, remove_stale_temporaries

__all__ = ["OutputPlanError", "plan_output", "plan_outputs", "sweep_temporaries"]

#: Added to the input's name for an output written beside it.
BESIDE_SUFFIX = ".curvatures"


class OutputPlanError(ValueError):
    """The outputs of a batch cannot all be written; nothing was read or written."""


def _file_identity(path: Path) -> tuple:
    """What makes two paths the same file: device and inode if it exists, else its real path."""
    try:
        st = os.stat(path)
    except OSError:
        return ("path", os.path.normcase(os.path.realpath(path)))
    return ("inode", st.st_dev, st.st_ino)


def _target_identity(path: Path) -> tuple:
    """As :func:`_file_identity`, without following a link in the last component."""
    if os.path.islink(path):
        real_parent = os.path.realpath(path.parent if str(path.parent) else ".")
        return ("path", os.path.normcase(os.path.join(real_parent, path.name)))
    if os.path.exists(path):
        return _file_identity(path)
    real_parent = os.path.realpath(path.parent if str(path.parent) else ".")
    return ("path", os.path.normcase(os.path.join(real_parent, path.name)))


def _output_folder(output: str, n_inputs: int, ext: str, fmt: str | None) -> Path | None:
    """The folder named by ``-o``, or None when ``-o`` names one file (checked here)."""
    out = Path(output)
    if output.endswith(("/", os.sep)) or out.is_dir():
        return out
    if out.suffix.lower() not in OUTPUT_FORMATS:
        if n_inputs > 1:
            return out
        output_format(out)  # raises with the list of formats
    if n_inputs > 1:
        raise OutputPlanError(
            f"-o {output} is one file but there are {n_inputs} inputs; "
            "pass a folder (e.g. -o outdir/)"
        )
    if fmt is not None and out.suffix.lower() != ext:
        raise OutputPlanError(
            f"--format {fmt} contradicts the suffix of -o {output}; drop one of them"
        )
    return None


def plan_outputs(
    inputs: Sequence[str | os.PathLike],
    output: str | os.PathLike | None = None,
    fmt: str | None = None,
    overwrite: bool = False,
    *,
    create_folder: bool = True,
) -> list[Path]:
    """Return the output path of each input, after checking that all of them may be written.

    Parameters
    ----------
    inputs : sequence of path-like
        The input mesh files, in order (they need not exist: reading reports missing files).
    output : path-like, optional
        ``-o``: one output file (one input only), or a folder (a trailing ``/``, an existing
        folder, or a name without an output suffix when there are several inputs). Default:
        beside each input as ``NAME.curvatures.EXT``.
    fmt : str, optional
        Output format (``"vtp"``, ``"ply"``, ...) for generated names; default ``"ply"``. With an
        explicit output file it must agree with the file's suffix.
    overwrite : bool, default False
        Allow replacing existing files (never an input, a link, a folder or a read-only file).
    create_folder : bool, default True
        Create the output folder (and its parents) once every check has passed.

    Returns
    -------
    list of pathlib.Path
        One target per input, in the order of ``inputs``.

    Raises
    ------
    OutputPlanError
        (a ValueError) naming the first problem and how many targets have one: an input given
        twice, an output that is an input, an existing output without ``overwrite``, a link or
        read-only output, a missing or unwritable folder, contradicting options.
    ValueError
        for an unknown output suffix or format.
    """
    paths = [Path(p) for p in inputs]
    if not paths:
        raise OutputPlanError("no input files given")
    ext = "." + (fmt or "ply").lower().lstrip(".")
    if ext not in OUTPUT_FORMATS:
        output_format("x" + ext)  # raises with the list of formats
    input_ids: dict[tuple, Path] = {}
    for p in paths:
        ident = _file_identity(p)
        if ident in input_ids:
            raise OutputPlanError(
                f"{p} and {input_ids[ident]} are the same file; give each input once"
            )
        input_ids[ident] = p

    folder = None if output is None else _output_folder(str(output), len(paths), ext, fmt)
    if output is not None and folder is None:  # one explicit file
        _refuse_input(Path(output), input_ids)
        targets = [Path(output)]
    else:
        if folder is not None and folder.exists() and not folder.is_dir():
            raise OutputPlanError(f"-o {output} is a file, not a folder")
        targets = _generated_names(paths, folder, ext, set(input_ids))

    problems: list[str] = []
    if folder is None or folder.exists():  # a folder still to be created holds no files
        problems = _target_problems(targets, overwrite)
    _raise_problems(problems)
    if folder is not None and create_folder:
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputPlanError(
                f"cannot create the output folder {folder}: {exc.strerror or exc}"
            ) from None
    return targets


def plan_output(
    target: str | os.PathLike,
    inputs: Sequence[str | os.PathLike] = (),
    *,
    overwrite: bool = False,
) -> Path:
    """Check the one output file of a command, of any format; return it as a Path.

    The checks of :func:`~meshcurv.io.plan_outputs` for an explicit ``-o FILE``, for commands whose
    output is not a curvature file (a picture, feature lines, a moved mesh, a generated mesh).

    Parameters
    ----------
    target : path-like
        The file to write.
    inputs : sequence of path-like
        The files the command reads: the target may be none of them (compared as files).
    overwrite : bool, default False
        Allow replacing an existing file (never an input, a link, a folder or a read-only file).

    Raises
    ------
    OutputPlanError
        (a ValueError) naming the problem.
    """
    target = Path(target)
    input_ids = {_file_identity(Path(p)): Path(p) for p in inputs}
    _refuse_input(target, input_ids)
    _raise_problems(_target_problems([target], overwrite))
    return target


def _refuse_input(target: Path, input_ids: dict[tuple, Path]) -> None:
    ident = _target_identity(target)
    if ident in input_ids:
        raise OutputPlanError(
            f"-o {target} is the input file {input_ids[ident]}; meshcurv never overwrites "
            "an input: name another output file"
        )


def _target_problems(targets: list[Path], overwrite: bool) -> list[str]:
    """What stops each target from being written, and folders that cannot be written into."""
    problems: list[str] = []
    for target in targets:
        try:
            check_writable_target(target, overwrite=overwrite)
        except OSError as exc:
            problems.append(str(exc))
    for parent in dict.fromkeys(t.parent for t in targets):
        where = parent if str(parent) else Path(".")
        if where.is_dir() and not os.access(where, os.W_OK | os.X_OK):
            problems.append(f"cannot write into the folder {where}: permission denied")
    return problems


def _raise_problems(problems: list[str]) -> None:
    if problems:
        more = (
            f" (and {len(problems) - 1} more output(s) with a problem)" if len(problems) > 1 else ""
        )
        raise OutputPlanError(problems[0] + more)


def _generated_names(
    inputs: list[Path], folder: Path | None, ext: str, taken: set[tuple]
) -> list[Path]:
    """Target names that hit neither an input nor one another (see the module docstring)."""
    wheres = [folder if folder is not None else p.parent for p in inputs]
    real = [os.path.normcase(os.path.realpath(w if str(w) else ".")) for w in wheres]
    stems: dict[tuple[str, str], int] = {}
    for r, p in zip(real, inputs, strict=True):
        stems[(r, p.stem)] = stems.get((r, p.stem), 0) + 1
    used = set(taken)
    targets = []
    for where, r, p in zip(wheres, real, inputs, strict=True):
        base = p.stem if stems[(r, p.stem)] == 1 else p.name.replace(".", "_")
        if folder is None:
            base += BESIDE_SUFFIX
        target, k = where / (base + ext), 2
        while _target_identity(target) in used:
            target, k = where / f"{base}_{k}{ext}", k + 1
        used.add(_target_identity(target))
        targets.append(target)
    return targets


def sweep_temporaries(targets: Iterable[str | os.PathLike]) -> list[Path]:
    """Remove stale temporaries of meshcurv in the folders of ``targets``; return them.

    See :func:`meshcurv.io.remove_stale_temporaries` for which files count as stale.
    """
    removed: list[Path] = []
    folders = dict.fromkeys(Path(t).parent for t in targets)
    for folder in folders:
        removed += remove_stale_temporaries(folder if str(folder) else ".")
    return removed
