"""Reading mesh files: the file's vertices in the file's order, faces as triangles.

Which code reads which file (:data:`READERS`, first available entry wins):

==========  ===========================================================================
``.obj``    meshcurv's OBJ reader (:mod:`meshcurv.io.obj`)
``.off``    meshcurv's OFF reader (:mod:`meshcurv.io.off`)
``.ply``    plyfile, after meshcurv's bounded header check (:mod:`meshcurv.io.ply`); without
            plyfile, meshcurv's own reader for ASCII files and binary triangle meshes
            (:func:`meshcurv.io.ply_rows.read_ply_native`), then meshio for the rest
``.stl``    meshcurv's STL reader (:mod:`meshcurv.io.stl`), binary and ASCII
``.npz``    NumPy
others      meshio (VTK, VTU, Gmsh, Medit, ...)
==========  ===========================================================================

:func:`.read_mesh_info` also says which one read the file (``info.reader``).
"""

from __future__ import annotations

import functools
import io
import os
import stat
import warnings
import zipfile
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._validate import check_fits_in_memory, check_mesh
from .convert import (
    MeshConversionWarning,
    MissingDependencyError,
    cells_to_triangles,
    points_as_3d,
    require_meshio,
    silenced,
)
from .welding import check_tolerance, weld

#: Formats read by meshcurv's own code or plyfile rather than meshio.
NATIVE_FORMATS = ("obj", "off", "ply", "npz")

#: Name of the reader that read the last file in this process (None before the first read).
#: Convenience for interactive use; :func:`.read_mesh_info` returns it with the mesh.
last_reader: str | None = None


@dataclass(frozen=True)
class ReadInfo:
    """How a file was read: by which reader, and what reading changed.

    Attributes
    ----------
    path : str
    format : str
        ``"obj"``, ``"off"``, ``"ply"``, ``"npz"`` or a meshio format name (``"stl"``, ...).
    reader : str
        What parsed the data, e.g. ``"meshcurv obj reader"``, ``"plyfile 1.1"``,
        ``"meshio 5.3.5 (stl)"``, ``"numpy"``.
    n_file_vertices : int
        Vertices as read (for STL: after meshio's bit-exact join of facet corners).
    n_vertices, n_faces : int
        Of the returned mesh.
    weld : float
        The tolerance asked for (fraction of the bounding-box diagonal).
    weld_distance : float
        ``weld * diagonal``, the absolute joining distance (0 when ``weld`` is 0).
    n_welded : int
        Vertices joined into others by the weld (``n_file_vertices - n_vertices``).
    n_faces_removed : int
        Faces the weld collapsed (two corners joined), removed.
    notes : tuple of str
        The :class:`.MeshConversionWarning` messages of the read (triangulated polygons ...).
    """

    path: str
    format: str
    reader: str
    n_file_vertices: int
    n_vertices: int
    n_faces: int
    weld: float = 0.0
    weld_distance: float = 0.0
    n_welded: int = 0
    n_faces_removed: int = 0
    notes: tuple[str, ...] = ()


# --------------------------------------------------------------------------------------------
# The readers: each takes a Path and returns (V, F) or raises ValueError / MissingDependencyError


def _read_obj(path: Path):
    from .obj import read_obj

    return read_obj(path)


def _read_off(path: Path):
    from .off import read_off

    return read_off(path)


def _read_ply_plyfile(path: Path):
    try:
        import plyfile  # noqa: F401
    except ImportError:
        raise MissingDependencyError(
            f"reading {path.name} needs plyfile: pip install 'meshcurv[io]'"
        ) from None
    from .ply import read_ply

    return read_ply(path)


def _read_ply_native(path: Path):
    from .ply_rows import UnsupportedPlyLayout, read_ply_native

    try:
        return read_ply_native(path)
    except UnsupportedPlyLayout as exc:
        error = MissingDependencyError(
            f"reading {path.name} needs plyfile: pip install 'meshcurv[io]' (without it, "
            f"meshcurv reads ASCII PLY and binary triangle meshes; {exc})"
        )
        error.specific = True  # this message, not plyfile's shorter one, reaches the user
        raise error from None


def _read_ply_meshio(path: Path):
    from .ply import read_ply_meshio

    return read_ply_meshio(path)


def _read_stl(path: Path):
    from .stl import is_binary_stl, read_stl_ascii, read_stl_binary

    if is_binary_stl(path):
        return read_stl_binary(path), "meshcurv binary stl reader"
    return read_stl_ascii(path), "meshcurv ascii stl reader"


def check_regular_file(path: Path) -> None:
    """Refuse, before opening it, anything but a regular file (a FIFO would block forever).

    A named pipe, a character device (``/dev/urandom``), a socket or a block device is not a
    mesh file, whatever its name says; links are followed.
    """
    mode = path.stat().st_mode
    if not stat.S_ISREG(mode):
        kind = (
            "a named pipe (FIFO)" if stat.S_ISFIFO(mode)
            else "a character device" if stat.S_ISCHR(mode)
            else "a block device" if stat.S_ISBLK(mode)
            else "a socket" if stat.S_ISSOCK(mode)
            else "not a regular file"
        )  # fmt: skip
        raise ValueError(f"{path} is {kind}, not a mesh file; pass a regular file")


#: Largest ratio of uncompressed to compressed size accepted for a member of an ``.npz``: mesh
#: arrays (floats, indices) compress a few times at most; a zip bomb reaches ~1000.
NPZ_MAX_COMPRESSION_RATIO = 200


def check_npz_members(path: Path) -> None:
    """Bound what loading the archive will decompress, from its own directory.

    Each member's uncompressed size (as the zip directory declares it, which the decompression
    cannot exceed) must fit in memory, together, and no member may be compressed more than
    :data:`NPZ_MAX_COMPRESSION_RATIO` to one.
    """
    if not zipfile.is_zipfile(path):
        return  # a single .npy array or not an archive: np.load says which, reading its header
    try:
        with zipfile.ZipFile(path) as archive:
            members = archive.infolist()
    except (OSError, zipfile.BadZipFile, ValueError) as exc:
        raise ValueError(
            f"could not read {path} as .npz: not a NumPy archive ({type(exc).__name__})"
        ) from None
    for m in members:
        if m.compress_type != zipfile.ZIP_STORED and m.file_size > NPZ_MAX_COMPRESSION_RATIO * max(
            m.compress_size, 1
        ):
            raise ValueError(
                f"could not read {path} as .npz: member {m.filename!r} would expand "
                f"{m.file_size / max(m.compress_size, 1):.0f}-fold ({m.compress_size:,} -> "
                f"{m.file_size:,} bytes), far more than mesh arrays compress (a zip bomb?)"
            )
    check_fits_in_memory(
        sum(m.file_size for m in members), f"reading {path}", "it is larger than this machine"
    )


def _read_npz(path: Path):
    check_npz_members(path)
    try:
        data = np.load(path, allow_pickle=False)
    except (OSError, EOFError, ValueError, zipfile.BadZipFile, zlib.error) as exc:
        raise ValueError(
            f"could not read {path} as .npz: not a NumPy archive ({type(exc).__name__})"
        ) from None
    if not isinstance(data, np.lib.npyio.NpzFile):
        raise ValueError(f"{path} holds a single array; an input .npz needs 'vertices' "
                         "and 'faces' (np.savez(path, vertices=V, faces=F))")  # fmt: skip
    with data:
        missing = {"vertices", "faces"} - set(data.files)
        if missing:
            raise ValueError(
                f"{path} lacks the array(s) {sorted(missing)}; an input .npz needs "
                f"'vertices' (n, 3) and 'faces' (m, 3) (found: {sorted(data.files)})"
            )
        try:
            V, F = data["vertices"], data["faces"]
        except Exception as exc:  # noqa: BLE001 - a damaged member raises many kinds of errors
            raise ValueError(
                f"could not read {path} as .npz: a damaged archive member "
                f"({type(exc).__name__}: {' '.join(str(exc).split())[:120]})"
            ) from None
    for key, value in (("vertices", V), ("faces", F)):
        if not isinstance(value, np.ndarray):
            raise ValueError(f"could not read {path} as .npz: its '{key}' is not a NumPy array")
    if V.ndim == 2 and V.shape[0] == 0:
        raise ValueError(f"{path} is empty: it has no vertices")
    return V, F


def _meshio_version() -> str:
    meshio = require_meshio("reading this file")
    return f"meshio {getattr(meshio, '__version__', '')}".strip()


def _read_meshio(path: Path, fmt: str | None = None):
    meshio = require_meshio(f"reading {path.name}")
    # meshio.read prints a ReadError and calls sys.exit(1) on a file it cannot parse; its other
    # parsers raise all sorts of exceptions on malformed input. Turn both into one ValueError.
    chatter = io.StringIO()
    try:
        with silenced(chatter):
            mesh = meshio.read(path, file_format=fmt)
    except MemoryError:
        raise ValueError(
            f"could not read {path} as {fmt}: the file announces more data than fits in memory"
        ) from None
    except (Exception, SystemExit) as exc:
        lines = [ln.strip() for ln in chatter.getvalue().splitlines() if ln.strip()]
        detail = (lines[0] if lines and isinstance(exc, SystemExit) else str(exc)) or type(
            exc
        ).__name__
        detail = " ".join(detail.split())[:200]
        raise ValueError(f"could not read {path} as {fmt or path.suffix}: {detail}") from None
    V = points_as_3d(mesh.points, str(path))
    return V, cells_to_triangles(mesh.cells, str(path))


@functools.lru_cache(maxsize=1)
def _plyfile_version() -> str:
    """``"plyfile X.Y"``, looked up once per process (the metadata search costs ~10 ms)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return f"plyfile {version('plyfile')}"
    except PackageNotFoundError:  # pragma: no cover
        return "plyfile"


#: Per format, the readers tried in order: ``(name, function)``; the next one is tried only
#: when a reader's optional package is missing (never after a parse error: a file that one
#: reader rejects as malformed is not handed to a laxer one).
READERS: dict[str, list[tuple[Callable[[], str], Callable]]] = {
    "obj": [(lambda: "meshcurv obj reader", _read_obj)],
    "off": [(lambda: "meshcurv off reader", _read_off)],
    "ply": [
        (_plyfile_version, _read_ply_plyfile),
        (lambda: "meshcurv ply reader", _read_ply_native),
        (_meshio_version, _read_ply_meshio),
    ],
    "npz": [(lambda: "numpy", _read_npz)],
}


# --------------------------------------------------------------------------------------------
# Reading


def input_format(path: str | os.PathLike) -> str:
    """Name of the format of ``path``, chosen by the suffix.

    ``"obj"``, ``"off"``, ``"ply"``, ``"npz"``, or a meshio format name (``"ansys/gmsh"`` when
    meshio knows several formats for the suffix and tries each in turn).

    Raises
    ------
    ValueError
        for a suffix that no reader knows.
    MissingDependencyError
        for a format only meshio reads when meshio is not installed.
    """
    name = Path(path).name.lower()
    for fmt in (*NATIVE_FORMATS, "stl"):
        if name.endswith("." + fmt):
            return fmt
    meshio = require_meshio(f"reading {Path(path).name}")
    matches = [ext for ext in meshio.extension_to_filetypes if name.endswith(ext)]
    if not matches:
        suffix = Path(path).suffix or "(no suffix)"
        known = " ".join(sorted(set(meshio.extension_to_filetypes) | {".npz"}))
        raise ValueError(f"unknown mesh format {suffix!r} for {path}; known suffixes: {known}")
    types = meshio.extension_to_filetypes[max(matches, key=len)]
    # several formats share a suffix (.msh: ANSYS and Gmsh): meshio then tries each in turn
    return types[0] if len(types) == 1 else "/".join(types)


def _read_raw(path: Path, fmt: str) -> tuple[np.ndarray, np.ndarray, str]:
    if fmt == "stl":
        (V, F), name = _read_stl(path)
        return V, F, name
    chain = READERS.get(fmt)
    if chain is None:
        return (*_read_meshio(path, None if "/" in fmt else fmt), f"{_meshio_version()} ({fmt})")
    missing = None
    for name, reader in chain:
        try:
            V, F = reader(path)
        except MissingDependencyError as exc:
            if missing is None or getattr(exc, "specific", False):
                missing = exc
            continue
        return V, F, name()
    raise missing  # every reader of the chain lacks its package


def read_mesh_info(
    path: str | os.PathLike, *, weld: float = 0.0, weld_stl: bool = True
) -> tuple[np.ndarray, np.ndarray, ReadInfo]:
    r"""Read a triangle mesh like :func:`.read_mesh`, and say how it was read.

    Parameters
    ----------
    path, weld, weld_stl
        As for :func:`.read_mesh`.

    Returns
    -------
    vertices : (n, 3) float64 ndarray
    faces : (m, 3) int64 ndarray
    info : ReadInfo
        The reader used, the counts, what the weld joined and the conversion notes.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "quad.obj"
    >>> _ = p.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
    >>> import warnings
    >>> with warnings.catch_warnings(record=True):  # the quad is split: a MeshConversionWarning
    ...     V, F, info = read_mesh_info(p)
    >>> info.reader, F.tolist()
    ('meshcurv obj reader', [[0, 1, 2], [0, 2, 3]])
    >>> info.notes[0][:40]
    'quad.obj: triangulated 1 quad(s) into 2 '
    """
    global last_reader
    path = Path(path)
    tol = check_tolerance(weld)
    if not path.exists():
        raise FileNotFoundError(f"no such file: {path}")
    if path.is_dir():
        raise ValueError(f"{path} is a folder; pass a mesh file")
    check_regular_file(path)
    fmt = input_format(path)
    if fmt == "stl" and not weld_stl and tol > 0:
        raise ValueError(
            "weld_stl=False keeps every STL facet corner apart; it cannot be combined with "
            f"weld={weld!r} (drop one of the two)"
        )
    if fmt != "npz" and path.stat().st_size == 0:
        raise ValueError(f"{path} is empty (0 bytes)")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        V, F, reader = _read_raw(path, fmt)
    notes = []
    for w in caught:  # pass the warnings on, and keep the conversion notes
        if issubclass(w.category, MeshConversionWarning):
            notes.append(str(w.message))
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno, source=w.source)
    try:
        V, F = check_mesh(V, F)
    except (ValueError, TypeError) as exc:
        raise type(exc)(f"{path.name}: {exc}") from None
    n_file = V.shape[0]
    if fmt == "stl" and not weld_stl:
        V = V[F].reshape(-1, 3)
        F = np.arange(V.shape[0], dtype=np.int64).reshape(-1, 3)
        n_file = V.shape[0]
    welded = None
    if tol > 0:
        welded = _weld(V, F, tol, path)
        V, F = welded.vertices, welded.faces
    last_reader = reader
    info = ReadInfo(
        path=str(path),
        format=fmt,
        reader=reader,
        n_file_vertices=n_file,
        n_vertices=V.shape[0],
        n_faces=F.shape[0],
        weld=tol,
        weld_distance=welded.distance if welded else 0.0,
        n_welded=welded.n_merged if welded else 0,
        n_faces_removed=welded.n_faces_removed if welded else 0,
        notes=tuple(notes),
    )
    return V, F, info


def _weld(V, F, tol, path):
    result = weld(V, F, tol)
    if result.faces.shape[0] == 0:
        raise ValueError(
            f"{path}: weld={tol!r} ({result.distance:.3g} in the file's units) joins the "
            "corners of every face; use a smaller tolerance (e.g. 1e-9)"
        )
    return result


def read_mesh(
    path: str | os.PathLike, *, weld: float = 0.0, weld_stl: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Read a triangle mesh from a file, keeping the file's vertex order and count.

    Parameters
    ----------
    path : str or path-like
        An OBJ, OFF, PLY or ``.npz`` file (``vertices`` and ``faces`` arrays), or any other
        format meshio reads (STL, VTK, VTU, Gmsh, ...).
    weld : float
        ``0`` (default): vertices are the file's, none joined (STL: see ``weld_stl``).
        ``> 0``: also join vertices at most ``weld`` times the bounding-box diagonal apart
        (e.g. ``1e-9``), in any format; see :func:`meshcurv.io.weld` for the rules.
        :func:`.read_mesh_info` reports how many were joined.
    weld_stl : bool
        STL only. True (default): facet corners with bit-identical coordinates are one vertex,
        numbered in order of first appearance. False: every facet corner is its own vertex
        (``3 m`` vertices in file order), i.e. an unconnected triangle soup.

    Returns
    -------
    vertices : (n, 3) float64 ndarray
    faces : (m, 3) int64 ndarray

    Raises
    ------
    FileNotFoundError
        if ``path`` does not exist.
    ValueError
        for an unknown suffix, a malformed, truncated or cut-off file (the message says what
        and where), or a mesh without vertices or faces.
    TypeError
        for a ``weld`` that is not a number.
    MissingDependencyError
        if the format needs an optional package that is not installed.

    Warns
    -----
    MeshConversionWarning
        when quads/polygons were triangulated or unusable cells skipped.
    """
    V, F, _ = read_mesh_info(path, weld=weld, weld_stl=weld_stl)
    return V, F
