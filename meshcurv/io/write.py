"""Writing per-vertex fields with the mesh: VTP, PLY, VTU/VTK, NPZ, CSV; atomically.

Every file is written to a temporary file ``.NAME.meshcurv-PID-XXXXXXXX.part`` in the destination
folder and renamed into place when complete, so the final name only ever holds a complete file.
The temporaries of the running process are listed in :data:`ACTIVE_TEMPORARIES` (the command
line removes them when it is terminated by a signal), and :func:`.remove_stale_temporaries`
deletes those left behind by a process that was killed.
"""

from __future__ import annotations

import contextlib
import os
import re
import secrets
import stat
import time
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np

from .._validate import check_mesh
from .convert import require_meshio

#: Output suffix -> format name understood by :func:`.write_fields`.
OUTPUT_FORMATS: dict[str, str] = {
    ".vtp": "vtp",
    ".ply": "ply",
    ".vtu": "vtu",
    ".vtk": "vtk",
    ".npz": "npz",
    ".csv": "csv",
}

#: Fields of :class:`meshcurv.Curvatures` that are properties rather than stored arrays.
_DERIVED_FIELDS = ("shape_index", "curvedness", "shape_class")


# --------------------------------------------------------------------------------------------
# Writing
# --------------------------------------------------------------------------------------------


def output_format(path: str | os.PathLike) -> str:
    """Name of the writer for ``path`` by its suffix: one of ``vtp ply vtu vtk npz csv``.

    Raises
    ------
    ValueError
        for any other suffix.
    """
    suffix = Path(path).suffix.lower()
    if suffix not in OUTPUT_FORMATS:
        raise ValueError(
            f"unknown output format {suffix or '(no suffix)'!r} for {path}; "
            f"use one of {' '.join(OUTPUT_FORMATS)}"
        )
    return OUTPUT_FORMATS[suffix]


def curvature_fields(curvatures: Any, quantities: Iterable[str] | None = None) -> dict:
    """Per-vertex arrays of a result, by name, optionally restricted to ``quantities``.

    Parameters
    ----------
    curvatures : meshcurv.Curvatures or mapping of str to array
        A result of :func:`meshcurv.compute_curvatures` (its ``as_dict()`` plus the derived
        ``shape_index``, ``curvedness``, ``shape_class`` when principal curvatures exist), or a
        plain dict of arrays.
    quantities : iterable of str, optional
        Names to keep, in this order. Default: all.

    Returns
    -------
    dict of str to ndarray

    Raises
    ------
    ValueError
        for a name that is not available (the message lists those that are).
    """
    if isinstance(curvatures, Mapping):
        fields = dict(curvatures)
    elif hasattr(curvatures, "as_dict"):
        fields = dict(curvatures.as_dict())
        for name in _DERIVED_FIELDS:
            if name not in fields:
                try:
                    value = getattr(curvatures, name, None)
                except (TypeError, ValueError, AttributeError):  # e.g. principal=False
                    value = None
                if value is not None:
                    fields[name] = value
    else:
        raise TypeError(
            f"fields must be a meshcurv.Curvatures or a dict of arrays; got "
            f"{type(curvatures).__name__}"
        )
    fields = {k: np.asarray(v) for k, v in fields.items() if v is not None}
    if quantities is None:
        return fields
    wanted = list(quantities)
    unknown = [q for q in wanted if q not in fields]
    if unknown:
        raise ValueError(
            f"unknown quantit{'y' if len(unknown) == 1 else 'ies'} {', '.join(unknown)}; "
            f"available: {' '.join(fields)}"
        )
    return {q: fields[q] for q in wanted}


# --------------------------------------------------------------------------------------------
# Field names and columns
# --------------------------------------------------------------------------------------------

#: A field name: printable, without white space, commas or quotes (PLY headers are split at
#: white space, CSV rows at commas; VTK and NumPy take any such name too).
_NAME_PATTERN = re.compile(r"[^\s,\"']+")


def _column_names(name: str, width: int) -> list[str]:
    if width == 3 and name == "normals":
        return ["nx", "ny", "nz"]
    if width == 3:
        return [f"{name}_{c}" for c in "xyz"]
    return [f"{name}_{i}" for i in range(width)]


def _columns(fields: Mapping[str, np.ndarray], bool_to=np.uint8) -> dict[str, np.ndarray]:
    """Split ``(n, k)`` fields into ``k`` 1-D columns; convert booleans to ``bool_to``.

    Raises
    ------
    ValueError
        when two columns get the same name (a field ``nx`` beside ``normals``, ``a_x`` beside a
        vector ``a``).
    """
    out: dict[str, np.ndarray] = {}
    origin: dict[str, str] = {}
    for name, arr in fields.items():
        if arr.dtype == bool and bool_to is not None:
            arr = arr.astype(bool_to)
        if arr.ndim == 1:
            parts = [(name, arr)]
        else:
            parts = [(c, arr[:, j]) for j, c in enumerate(_column_names(name, arr.shape[1]))]
        for col, values in parts:
            if col in out:
                first, second = origin[col], name
                raise ValueError(
                    f"fields {first!r} and {second!r} both give a column named {col!r} "
                    "(vectors are split into name_x name_y name_z, normals into nx ny nz); "
                    "rename one of them"
                )
            out[col] = np.ascontiguousarray(values)
            origin[col] = name
    return out


def _check_fields(fields: Mapping[str, np.ndarray], n: int) -> None:
    for name, arr in fields.items():
        if not isinstance(name, str) or not _NAME_PATTERN.fullmatch(name) or not name.isprintable():
            raise ValueError(
                f"field name {name!r} cannot be written: names must be non-empty and printable, "
                "without spaces, tabs, newlines, commas or quotes (files with such names do not "
                "read back); rename it, e.g. with underscores"
            )
        if arr.ndim not in (1, 2) or arr.shape[0] != n:
            raise ValueError(
                f"field {name!r} has shape {arr.shape}; per-vertex fields must have shape "
                f"({n},) or ({n}, k) for the {n} vertices"
            )
        if arr.dtype.kind not in "biuf":
            raise TypeError(f"field {name!r} has dtype {arr.dtype}; use numbers or booleans")


# --------------------------------------------------------------------------------------------
# Temporaries and the atomic rename
# --------------------------------------------------------------------------------------------

#: Temporary files the running process is writing (removed by the command line on SIGTERM).
ACTIVE_TEMPORARIES: set[str] = set()

#: Name of a temporary: ``.`` + final name + ``.meshcurv-`` + pid + ``-`` + 8 random characters.
_TEMPORARY = re.compile(r"\.(?P<name>.+)\.meshcurv-(?P<pid>[0-9]{1,10})-[0-9a-f]{8}\.part")

#: A temporary whose process is alive is left alone unless it is older than this (seconds): a
#: writer changes its file continuously, so one untouched for this long belongs to a process that
#: was killed (its pid since reused) or to another machine sharing the folder.
STALE_AFTER = 60.0


def _temporary_name(name: str) -> str:
    return f".{name}.meshcurv-{os.getpid()}-{secrets.token_hex(4)}.part"


def _pid_alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError, OverflowError):
        return True  # exists (another user's) or cannot tell: keep the file
    return True


def remove_stale_temporaries(folder: str | os.PathLike, *, now: float | None = None) -> list[Path]:
    """Delete temporaries of interrupted meshcurv writes in ``folder``; return what was removed.

    Only files named as meshcurv names its temporaries (``.NAME.meshcurv-PID-XXXXXXXX.part``,
    regular files, owned by the current user) are considered, and of those only the ones whose
    process no longer exists, or that nobody has written to for :data:`.STALE_AFTER` seconds.
    Files of the running process are never touched. Errors (a folder that cannot be listed, a
    file removed meanwhile) are ignored: this is housekeeping.
    """
    now = time.time() if now is None else now
    removed: list[Path] = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    uid = os.getuid() if hasattr(os, "getuid") else None
    for entry in entries:
        match = _TEMPORARY.fullmatch(entry.name)
        if match is None:
            continue
        pid = int(match["pid"])
        try:
            st = entry.stat(follow_symlinks=False)
        except OSError:
            continue
        if not stat.S_ISREG(st.st_mode) or (uid is not None and st.st_uid != uid):
            continue
        if entry.path in ACTIVE_TEMPORARIES or pid == os.getpid():
            continue
        if _pid_alive(pid) and now - st.st_mtime < STALE_AFTER:
            continue
        try:
            os.unlink(entry.path)
        except OSError:
            continue
        removed.append(Path(entry.path))
    return removed


def check_writable_target(path: str | os.PathLike, *, overwrite: bool = True) -> None:
    """Raise if ``path`` is not a place a new file may be put.

    Refused always: a folder, a symbolic link (replacing it would break the link, writing through
    it would change a file elsewhere), an existing file without write permission (its protection
    is taken as the owner's intent). Refused unless ``overwrite``: any existing file.

    Raises
    ------
    FileNotFoundError, FileExistsError, IsADirectoryError, PermissionError
    """
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        what = "is a file, not a folder" if parent.exists() else "does not exist (create it first)"
        raise FileNotFoundError(f"cannot write {path}: the folder {parent} {what}")
    if path.is_symlink():
        raise FileExistsError(
            f"cannot write {path}: it is a symbolic link (to {os.readlink(path)}); meshcurv "
            "neither replaces links nor writes through them: name the file itself or remove "
            "the link"
        )
    if path.is_dir():
        raise IsADirectoryError(f"cannot write {path}: it is a folder; name a file")
    if path.exists():
        if not os.access(path, os.W_OK) or not os.stat(path).st_mode & stat.S_IWUSR:
            raise PermissionError(
                f"cannot write {path}: the file is read-only; meshcurv does not replace "
                "write-protected files (chmod u+w it, or choose another name)"
            )
        if not overwrite:
            raise FileExistsError(
                f"{path} exists; pass --overwrite (overwrite=True) to replace it, or choose "
                "another name"
            )


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, *, overwrite: bool = True):
    """Yield a temporary path beside ``path``; move it to ``path`` if the block succeeds.

    The temporary is removed when the block raises (or is interrupted), so ``path`` is either
    the complete new file or untouched. An existing file keeps its permission bits. With
    ``overwrite=False`` the final step fails if ``path`` appeared meanwhile (the new file is
    linked into place, which never replaces a file).

    Raises
    ------
    FileNotFoundError
        if the destination folder does not exist.
    FileExistsError, IsADirectoryError, PermissionError
        see :func:`.check_writable_target`.
    """
    path = Path(path)
    check_writable_target(path, overwrite=overwrite)
    parent = path.parent if str(path.parent) else Path(".")
    tmp = str(parent / _temporary_name(path.name))
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)  # mode follows the umask
    except OSError as exc:
        raise type(exc)(exc.errno, f"cannot write {path}: {exc.strerror}") from None
    os.close(fd)
    ACTIVE_TEMPORARIES.add(tmp)
    try:
        yield Path(tmp)
        try:
            os.chmod(tmp, stat.S_IMODE(os.stat(path).st_mode))
        except FileNotFoundError:
            pass
        if overwrite:
            os.replace(tmp, path)
        else:
            _move_no_clobber(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    finally:
        ACTIVE_TEMPORARIES.discard(tmp)


def _move_no_clobber(tmp: str, path: Path) -> None:
    """Rename ``tmp`` to ``path`` unless ``path`` exists (hard link + unlink: atomic)."""
    try:
        os.link(tmp, path)
    except FileExistsError:
        raise FileExistsError(
            f"{path} appeared while meshcurv was writing it; kept it (pass --overwrite to "
            "replace it)"
        ) from None
    except OSError:  # no hard links on this file system (FAT, some network shares)
        if os.path.lexists(path):
            raise FileExistsError(f"{path} exists; pass --overwrite to replace it") from None
        os.replace(tmp, path)
        return
    os.unlink(tmp)


# --------------------------------------------------------------------------------------------
# Formats written without meshio
# --------------------------------------------------------------------------------------------

#: Rows of CSV formatted at a time (bounds the text held in memory to some tens of MB).
_CSV_CHUNK = 16384


def _csv_text(col: np.ndarray) -> list[str]:
    """Each value as text: integers as such, floats as the shortest string that reads back."""
    if col.dtype.kind in "biu":
        return list(map(str, col.tolist()))
    if col.dtype == np.float64:
        return list(map(repr, col.tolist()))  # Python's shortest round-tripping repr
    return [str(v) for v in col]  # float16/32: NumPy's shortest repr of that precision


def _write_csv(tmp: Path, V: np.ndarray, columns: Mapping[str, np.ndarray]) -> None:
    names = ["vertex", "x", "y", "z", *columns]
    cols = [np.arange(V.shape[0]), V[:, 0], V[:, 1], V[:, 2], *columns.values()]
    with open(tmp, "w", newline="") as fh:
        fh.write(",".join(names) + "\n")
        for lo in range(0, V.shape[0], _CSV_CHUNK):
            texts = [_csv_text(c[lo : lo + _CSV_CHUNK]) for c in cols]
            fh.write("\n".join(map(",".join, zip(*texts, strict=True))))
            fh.write("\n")


#: NumPy dtype -> PLY property type (the names meshio and plyfile write).
_PLY_TYPES = {
    "i1": "int8",
    "u1": "uint8",
    "i2": "int16",
    "u2": "uint16",
    "i4": "int32",
    "u4": "uint32",
    "f4": "float",
    "f8": "double",
}


def _ply_column(name: str, col: np.ndarray) -> np.ndarray:
    """``col`` in a type PLY has: 64-bit integers as 32-bit ones if every value fits."""
    if col.dtype == np.float16:
        return col.astype(np.float32)
    if col.dtype.kind == "f" and col.dtype.itemsize > 8:
        return col.astype(np.float64)
    if col.dtype.kind in "iu" and col.dtype.itemsize == 8:
        for narrow in (np.int32, np.uint32):
            info = np.iinfo(narrow)
            if col.size == 0 or (col.min() >= info.min and col.max() <= info.max):
                return col.astype(narrow)
        raise ValueError(
            f"field {name!r} holds integers beyond 32 bits, which PLY cannot store; "
            "write .npz, .vtp or .vtu, or convert the field to float"
        )
    return col


def _write_ply(tmp: Path, V: np.ndarray, F: np.ndarray, columns: Mapping[str, np.ndarray]) -> None:
    """Binary little-endian PLY, the header and records that meshio writes.

    One ``vertex`` record per vertex (x, y, z, then the columns), then one ``face`` record per
    triangle (a uint8 count 3 and three int32 indices). The records are packed into one
    structured array per element and written in one call each. ``columns`` are already in PLY
    types (:func:`_ply_column`).
    """
    cols = {"x": V[:, 0], "y": V[:, 1], "z": V[:, 2], **columns}
    vertex = np.dtype([(k, v.dtype.newbyteorder("<")) for k, v in cols.items()])
    records = np.empty(V.shape[0], vertex)
    for k, v in cols.items():
        records[k] = v
    face = np.dtype([("n", "u1"), ("i", "<i4", (3,))])
    triangles = np.empty(F.shape[0], face)
    triangles["n"] = 3
    triangles["i"] = F
    header = ["ply", "format binary_little_endian 1.0", "comment written by meshcurv"]
    header.append(f"element vertex {V.shape[0]}")
    header += [f"property {_PLY_TYPES[v.dtype.str[1:]]} {k}" for k, v in cols.items()]
    header.append(f"element face {F.shape[0]}")
    header += ["property list uint8 int32 vertex_indices", "end_header", ""]
    with open(tmp, "wb") as fh:
        fh.write("\n".join(header).encode("ascii"))
        fh.write(memoryview(records).cast("B"))
        fh.write(memoryview(triangles).cast("B"))


#: NumPy dtype -> VTK XML type name.
_VTK_TYPES = {
    "i1": "Int8",
    "u1": "UInt8",
    "i2": "Int16",
    "u2": "UInt16",
    "i4": "Int32",
    "u4": "UInt32",
    "i8": "Int64",
    "u8": "UInt64",
    "f4": "Float32",
    "f8": "Float64",
}


def _vtk_array(arr: np.ndarray) -> np.ndarray:
    if arr.dtype == bool:
        arr = arr.astype(np.uint8)
    if arr.dtype == np.float16:
        arr = arr.astype(np.float32)
    if arr.dtype.kind == "f" and arr.dtype.itemsize > 8:  # long double: VTK has no such type
        arr = arr.astype(np.float64)
    return np.ascontiguousarray(arr, dtype=arr.dtype.newbyteorder("<"))


def _write_vtp(tmp: Path, V: np.ndarray, F: np.ndarray, fields: Mapping[str, np.ndarray]) -> None:
    """VTK XML PolyData: the triangles as polys, every field as point data, raw appended data.

    Each appended block is a UInt64 byte count followed by the little-endian values; vectors
    keep their ``k`` components. ``normals`` is marked as the point normals (ParaView and
    pyvista shade with it).
    """
    n, m = V.shape[0], F.shape[0]
    blocks: list[np.ndarray] = []
    xml: list[str] = []
    offset = 0

    def data_array(arr: np.ndarray, name: str | None) -> str:
        nonlocal offset
        arr = _vtk_array(arr)
        components = 1 if arr.ndim == 1 else arr.shape[1]
        blocks.append(arr)
        attrs = f'type="{_VTK_TYPES[arr.dtype.str[1:]]}"'
        if name is not None:
            attrs += f" Name={quoteattr(name)}"
        tag = (
            f'<DataArray {attrs} NumberOfComponents="{components}" format="appended" '
            f'offset="{offset}"/>'
        )
        offset += 8 + arr.nbytes
        return tag

    roles = ' Normals="normals"' if "normals" in fields and fields["normals"].ndim == 2 else ""
    xml.append(f"      <PointData{roles}>")
    for name, arr in fields.items():
        xml.append("        " + data_array(arr, name))
    xml.append("      </PointData>")
    xml.append("      <Points>")
    xml.append("        " + data_array(V.astype(np.float64), "Points"))
    xml.append("      </Points>")
    xml.append("      <Polys>")
    xml.append("        " + data_array(F.astype(np.int64).ravel(), "connectivity"))
    xml.append("        " + data_array(np.arange(3, 3 * m + 1, 3, dtype=np.int64), "offsets"))
    xml.append("      </Polys>")
    header = (
        '<?xml version="1.0"?>\n'
        '<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" '
        'header_type="UInt64">\n'
        "  <PolyData>\n"
        f'    <Piece NumberOfPoints="{n}" NumberOfVerts="0" NumberOfLines="0" '
        f'NumberOfStrips="0" NumberOfPolys="{m}">\n' + "\n".join(xml) + "\n"
        "    </Piece>\n"
        "  </PolyData>\n"
        '  <AppendedData encoding="raw">\n   _'
    )
    with open(tmp, "wb") as fh:
        fh.write(header.encode("utf-8"))
        for arr in blocks:
            fh.write(np.uint64(arr.nbytes).astype("<u8").tobytes())
            fh.write(memoryview(arr).cast("B"))
        fh.write(b"\n  </AppendedData>\n</VTKFile>\n")


def write_fields(
    path: str | os.PathLike,
    vertices: Any,
    faces: Any,
    fields: Any,
    *,
    quantities: Iterable[str] | None = None,
    overwrite: bool = True,
) -> Path:
    """Write a mesh with per-vertex fields; the format follows the suffix of ``path``.

    Parameters
    ----------
    path : str or path-like
        Output file ending in ``.vtp``, ``.ply``, ``.vtu``, ``.vtk``, ``.npz`` or ``.csv`` (see
        :mod:`meshcurv.io` for what each contains). Written atomically.
    vertices : (n, 3) array_like
    faces : (m, 3) array_like of int
    fields : meshcurv.Curvatures or mapping of str to array
        Per-vertex arrays of shape ``(n,)`` or ``(n, k)``. Names must be printable, without
        white space, commas or quotes.
    quantities : iterable of str, optional
        Names of the fields to write (default: all).
    overwrite : bool, default True
        Replace an existing file at ``path``. With False, an existing file is an error (also
        one that appears while the new file is being written). Symbolic links and read-only
        files are never replaced.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ValueError
        for an unknown suffix or quantity, fields whose length is not the vertex count, a field
        name that cannot be written, or two fields that give the same column name.
    FileNotFoundError, FileExistsError, PermissionError, IsADirectoryError
        if the destination cannot be written (see :func:`.check_writable_target`).
    MissingDependencyError
        for ``.vtu`` and ``.vtk`` when meshio is not installed.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from meshcurv import compute_curvatures, meshes
    >>> m = meshes.icosphere(subdivisions=1)
    >>> c = compute_curvatures(m.vertices, m.faces)
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "sphere.vtp"
    >>> write_fields(out, m.vertices, m.faces, c, quantities=["mean", "normals"]).name
    'sphere.vtp'
    """
    path = Path(path)
    fmt = output_format(path)
    V, F = check_mesh(vertices, faces)
    selected = curvature_fields(fields, quantities)
    _check_fields(selected, V.shape[0])
    if fmt == "npz":
        clash = {"vertices", "faces"} & set(selected)
    elif fmt in ("csv", "ply"):
        columns = _columns(selected)
        clash = {"x", "y", "z", "vertex"} & set(columns)
        if fmt == "ply":  # PLY's types, checked before any file is made
            columns = {k: _ply_column(k, v) for k, v in columns.items()}
    else:
        clash = set()
    if clash:
        raise ValueError(
            f"field name(s) {sorted(clash)} clash with the mesh's own "
            f"{'arrays' if fmt == 'npz' else 'columns'}; rename them"
        )
    meshio = require_meshio(f"writing {path.name}") if fmt in ("vtu", "vtk") else None
    check_writable_target(path, overwrite=overwrite)
    with atomic_path(path, overwrite=overwrite) as tmp:
        if fmt == "npz":
            with open(tmp, "wb") as fh:  # a file object: np.savez would append ".npz" to a name
                np.savez(fh, vertices=V, faces=F, **selected)
        elif fmt == "csv":
            _write_csv(tmp, V, columns)
        elif fmt == "vtp":
            _write_vtp(tmp, V, F, selected)
        elif fmt == "ply":
            _write_ply(tmp, V, F, columns)
        else:
            point_data = {
                k: (v.astype(np.uint8) if v.dtype == bool else v) for k, v in selected.items()
            }
            cells = [("triangle", F)]
            mesh = meshio.Mesh(V, cells, point_data=point_data)
            # uncompressed VTU: zlib took 30 times as long as the rest of the write
            options = {"compression": None} if fmt == "vtu" else {}
            meshio.write(tmp, mesh, file_format=fmt, **options)
    return path
