r"""Curvature of meshes larger than one process's memory, chunk by chunk (optionally on Dask).

:func:`compute_curvatures` gives the same values as :func:`meshcurv.compute_curvatures` -- to the
last bit on every per-vertex field and flag; the mean edge length (a global sum) to rounding --
while no process ever holds more than one chunk of the mesh:

1. **Partition.** The vertices are sorted along a space-filling curve (Morton / Z-order of the
   positions quantized to 21 bits per axis) and cut into ``n_chunks`` runs of equal length, so
   every chunk is a spatially compact piece of the surface (:func:`partition_vertices`).
2. **Halo.** Each chunk takes its own vertices plus every vertex the estimator looks at from
   them (:func:`halo_support`: ``k`` rings for a k-ring neighbourhood, plus one ring per
   smoothing step, or the connected part of the Euclidean ball for ``radius=``), and then every
   face that touches that *core*, in the original face order. Every core vertex therefore has
   its complete star, which is all that normals, areas, angles, cotangents, flags and the
   neighbourhood searches read.
3. **Compute.** :func:`meshcurv.compute_curvatures` runs on the chunk's submesh, whose vertices
   are numbered in increasing global order (so one-ring lists, breadth-first neighbourhoods and
   sums visit the same vertices in the same order as in the whole mesh), and only the chunk's own
   vertices are kept. Workers read the arrays from ``.npy`` files block by block (no memory
   map, so a worker's resident memory stays bounded by its chunk) and write their rows to
   scratch files.
4. **Assemble.** Quantities of the whole mesh are reduced globally: the mean edge length (the
   length scale of ``shape_class``) is ``sum of one-ring edge lengths / number of one-ring
   entries`` over all chunks; the orientation warning is raised once if any vertex carries
   ``INCONSISTENT_ORIENTATION``. The rows are scattered back into vertex order, in memory
   (``out=None``) or block by block into a zarr group or a folder of ``.npy`` files, together
   with the derived fields (``shape_index``, ``curvedness``, ``shape_class``, ...).

Inputs may be NumPy arrays, memory maps of ``.npy`` files (``np.load(path, mmap_mode="r")``)
or paths to them, or any array that supports row slicing (zarr, dask, h5py). With a Dask
``client`` the chunks run on its workers: arrays that are not ``.npy`` files yet are first
written block by block to a scratch folder the workers can read.
"""

from __future__ import annotations

import dataclasses
import inspect
import json
import math
import os
import resource
import shutil
import tempfile
import time
import uuid
import warnings
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .._jit import threads_per_task
from ..mesh.reorder import morton_codes
from ._dask import completed_on_client, progress_bar

__all__ = [
    "CurvatureStore",
    "Support",
    "compute_curvatures",
    "halo_support",
    "pin_default_neighbourhood",
    "open_store",
    "partition_vertices",
]

#: Options whose effect on a vertex's values stays inside the vertex's own star: they need no
#: halo beyond the faces at the vertex.
LOCAL_OPTIONS = frozenset(
    {"principal", "normal_weighting", "fit_normal_weighting", "flat_tolerance"}
)
#: Options that set how far the principal-curvature estimate looks (see :func:`halo_support`).
SUPPORT_OPTIONS = frozenset(
    {"estimator", "rings", "radius", "smooth_iterations", "jet_degree", "adapt_to_noise"}
)

#: Rings the jet's fallback for an unsolvable fit reads (the 2-ring quadric,
#: :func:`meshcurv.estimators.fill_fit_fallbacks`): the halo of a jet covers at least these.
FIT_FALLBACK_RINGS = 2

#: Rows per block when reading inputs and writing outputs (about 6 MB of (n, 3) float64).
BLOCK_ROWS = 1 << 18


# --------------------------------------------------------------------------------------------
# the support of the estimators: how big a halo a chunk needs
# --------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Support:
    """The halo a chunk needs so that its own vertices get exactly the whole-mesh values.

    The *core* of a chunk is its own vertices grown by ``rings`` rings and then, if ``radius``
    is set, by everything connected to the core inside the Euclidean ball of that radius around
    a core vertex. The submesh of the chunk is every face with a corner in the core.

    Attributes
    ----------
    rings : int
        Rings of vertices around the own vertices whose stars must be complete.
    radius : float or None
        Ball radius (a length) grown after the rings, for ``radius=`` neighbourhoods.
    """

    rings: int
    radius: float | None = None


def _api_defaults() -> dict[str, Any]:
    """The defaults of :func:`meshcurv.compute_curvatures` (read from its signature)."""
    from ..api import compute_curvatures as whole

    return {
        name: p.default
        for name, p in inspect.signature(whole).parameters.items()
        if p.default is not inspect.Parameter.empty
    }


def _estimator_rings(estimator: str) -> int:
    """The documented k-ring of an estimator used when neither ``rings`` nor ``radius`` is given."""
    from .. import estimators

    table = getattr(estimators, "DEFAULT_RINGS", {})
    if estimator not in table:
        raise ValueError(
            f"the neighbourhood of estimator {estimator!r} is not documented in "
            "meshcurv.estimators.DEFAULT_RINGS, so the halo of a chunk cannot be sized; "
            "pass rings= or radius= explicitly"
        )
    return int(table[estimator])


def _check_known_options(options: Mapping[str, Any]) -> None:
    unknown = sorted(set(options) - LOCAL_OPTIONS - SUPPORT_OPTIONS)
    if unknown:
        raise ValueError(
            f"meshcurv.scale.chunked does not know how far option(s) {', '.join(unknown)} "
            "look around a vertex, so it cannot size the halo of a chunk; compute this mesh in "
            "one piece with meshcurv.compute_curvatures, or extend "
            "meshcurv.scale.chunked.halo_support"
        )


def _adaptive_jet(options: Mapping[str, Any]) -> bool:
    """The call would leave the jet's patch to the noise-adaptive choice."""
    opts = {**_api_defaults(), **options}
    return (
        bool(opts.get("principal", True))
        and opts.get("estimator") == "jet"
        and opts.get("rings") is None
        and opts.get("radius") is None
        and opts.get("jet_degree") is None
        and bool(opts.get("adapt_to_noise", True))
    )


def _default_grows_with_the_mesh(options: Mapping[str, Any]) -> bool:
    """No ``rings``/``radius`` for an estimator whose default neighbourhood grows with the mesh."""
    from ..estimators import DEFAULT_RINGS

    opts = {**_api_defaults(), **options}
    return (
        bool(opts.get("principal", True))
        and opts.get("rings") is None
        and opts.get("radius") is None
        and opts.get("estimator") not in DEFAULT_RINGS
    )


def pin_default_neighbourhood(
    options: Mapping[str, Any], n_vertices: int, mean_edge: float | None = None
) -> dict[str, Any]:
    """``options`` with a default neighbourhood that grows with the mesh written out.

    The edge tensors' and the normal covariance's default neighbourhoods depend on the
    whole mesh (its vertex count ``n_vertices`` and mean edge length ``mean_edge``, see
    :func:`.default_neighbourhood`); a chunk, a submesh, must get them from
    the whole mesh, as ``rings=`` or ``radius=``. Other options are returned unchanged.

    >>> pin_default_neighbourhood({"estimator": "edge_tensor_literal"}, 100_000)
    {'estimator': 'edge_tensor_literal', 'rings': 4}
    >>> pin_default_neighbourhood({"estimator": "normal_cycle"}, 100_000, 0.5)
    {'estimator': 'normal_cycle', 'radius': 2.49}
    >>> pin_default_neighbourhood({"estimator": "jet"}, 100_000)
    {'estimator': 'jet', 'adapt_to_noise': False}

    The default jet's noise-adaptive choice (:mod:`meshcurv.estimators.adaptive`) is made
    from the whole mesh and its cover follows the vertex order, neither of which a chunk has:
    chunks use the fixed 3-ring fit (``adapt_to_noise=False``, the default's own result on
    every clean mesh). For a noisy mesh, pass the neighbourhood explicitly (``radius=``).
    """
    from ..estimators import default_neighbourhood

    options = dict(options)
    if _adaptive_jet(options):
        return {**options, "adapt_to_noise": False}
    if not _default_grows_with_the_mesh(options):
        return options
    estimator = {**_api_defaults(), **options}["estimator"]
    rings, radius = default_neighbourhood(estimator, n_vertices, mean_edge)
    if radius is None:
        return {**options, "rings": rings}
    return {**options, "radius": radius}


def halo_support(options: Mapping[str, Any] | None = None) -> Support:
    """How far the values of a vertex look, for the options of a ``compute_curvatures`` call.

    This is the one place where the chunked computation decides its halo. Every stage before
    the principal curvatures reads only the star of a vertex (its faces and their corners).
    The principal-curvature estimators read, around a vertex,

    * ``rings=k`` (or the estimator's fixed default ring count, :data:`.DEFAULT_RINGS`;
      a default that grows with the mesh must be written out first,
      :func:`pin_default_neighbourhood`): the closed k-ring and the normals of its vertices,
      so the stars of the k-ring must be complete (edge and face neighbourhoods use the
      ``(k - 1)``-ring, inside);
    * ``radius=r``: the part of the mesh connected to the vertex inside the ball of radius
      ``r``, and the stars of its vertices;
    * ``smooth_iterations=s``: the tensors of the s-ring, so the neighbourhoods grow by ``s``
      rings first;
    * the jet, where a vertex's fit cannot be solved: the quadric over its 2-ring
      (:data:`FIT_FALLBACK_RINGS`, :func:`meshcurv.estimators.fill_fit_fallbacks`), so a jet's
      halo has at least 2 rings (plus ``s``) whatever its neighbourhood.

    Parameters
    ----------
    options : mapping, optional
        Keyword arguments of :func:`meshcurv.compute_curvatures` (missing ones take its
        defaults, read from its signature).

    Returns
    -------
    Support

    Raises
    ------
    ValueError
        For an option whose reach is not known here (rather than a silently wrong halo).

    Examples
    --------
    >>> halo_support({"estimator": "lsq", "rings": 2, "smooth_iterations": 1})
    Support(rings=3, radius=None)
    >>> halo_support({"radius": 0.5, "smooth_iterations": 2})
    Support(rings=4, radius=0.5)
    """
    options = dict(options or {})
    _check_known_options(options)
    if _default_grows_with_the_mesh(options):
        raise ValueError(
            f"the default neighbourhood of estimator={options.get('estimator')!r} grows with the "
            "mesh; write it out first with meshcurv.scale.chunked.pin_default_neighbourhood (or "
            "pass rings= or radius=)"
        )
    opts = {**_api_defaults(), **options}
    if not opts.get("principal", True):
        return Support(rings=0)
    smooth = int(opts.get("smooth_iterations") or 0)
    # a jet vertex whose fit fails takes the 2-ring quadric (meshcurv.estimators.fill_fit_fallbacks)
    fallback = FIT_FALLBACK_RINGS if opts.get("estimator") == "jet" else 0
    radius = opts.get("radius")
    if radius is not None:
        return Support(rings=max(smooth, fallback + smooth), radius=float(radius))
    rings = opts.get("rings")
    if rings is None:
        rings = _estimator_rings(opts.get("estimator", "lsq"))
    return Support(rings=max(int(rings), fallback) + smooth)


# --------------------------------------------------------------------------------------------
# reading row blocks of (n, 3) arrays: in memory, .npy files (no memory map), sliceable arrays
# --------------------------------------------------------------------------------------------


def _npy_header(path: str | os.PathLike) -> tuple[tuple[int, ...], np.dtype, bool, int]:
    with open(path, "rb") as fh:
        version = np.lib.format.read_magic(fh)
        if version == (1, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_1_0(fh)
        else:
            shape, fortran, dtype = np.lib.format.read_array_header_2_0(fh)
        return shape, dtype, fortran, fh.tell()


def _npy_path_of(array: Any) -> str | None:
    """The ``.npy`` file a memory map covers entirely (as ``np.load(..., mmap_mode=)`` gives)."""
    if not isinstance(array, np.memmap) or not getattr(array, "filename", None):
        return None
    if getattr(array, "mode", "c") == "c":  # copy-on-write: changes are not in the file
        return None
    try:
        shape, dtype, fortran, offset = _npy_header(array.filename)
    except (OSError, ValueError):
        return None
    whole = (
        tuple(shape) == array.shape
        and dtype == array.dtype
        and not fortran
        and array.offset == offset
        and array.flags.c_contiguous
    )
    return str(array.filename) if whole else None


class _Rows:
    """Row blocks of an ``(N, 3)`` array: in memory, in a ``.npy`` file, or any sliceable array.

    ``.npy`` files are read with ``np.fromfile`` at an offset rather than memory-mapped, so the
    resident memory of the reader stays the size of one block.
    """

    def __init__(self, source: Any, name: str):
        self.name = name
        self.path = None
        self.array = None
        npy = _npy_path_of(source)  # a memory map of a whole .npy file: read the file itself
        if npy is not None:
            source = npy
        if isinstance(source, (str, os.PathLike)):
            shape, dtype, fortran, offset = _npy_header(source)
            if fortran:
                self.array = np.load(source, mmap_mode="r")
            else:
                self.path, self.offset = os.fspath(source), offset
            self.shape, self.dtype = tuple(shape), np.dtype(dtype)
        else:
            if not hasattr(source, "shape") or not hasattr(source, "__getitem__"):
                source = np.asarray(source)
            self.array = source
            self.shape = tuple(int(s) for s in source.shape)
            self.dtype = np.dtype(source.dtype)
        if len(self.shape) != 2 or self.shape[1] != 3:
            raise ValueError(f"{name} must have shape (N, 3); got {self.shape}")

    def __len__(self) -> int:
        return self.shape[0]

    def read(self, start: int, stop: int) -> np.ndarray:
        """Rows ``start:stop`` as a NumPy array."""
        if self.path is None:
            return np.asarray(self.array[start:stop])
        with open(self.path, "rb") as fh:
            fh.seek(self.offset + start * 3 * self.dtype.itemsize)
            return np.fromfile(fh, self.dtype, count=3 * (stop - start)).reshape(-1, 3)

    def blocks(self, rows: int = BLOCK_ROWS) -> Iterable[tuple[int, np.ndarray]]:
        """``(start, block)`` pairs covering every row in order."""
        for start in range(0, len(self), rows):
            yield start, self.read(start, min(len(self), start + rows))

    def take(self, ids: np.ndarray, rows: int = BLOCK_ROWS) -> np.ndarray:
        """Rows at the increasing indices ``ids`` (reads only the blocks that hold some)."""
        if self.path is None and isinstance(self.array, np.ndarray):
            return np.asarray(self.array[ids])
        out = np.empty((ids.shape[0], 3), self.dtype)
        cuts = np.searchsorted(ids, np.arange(0, len(self) + rows, rows))
        for b in range(len(cuts) - 1):
            i0, i1 = cuts[b], cuts[b + 1]
            if i1 > i0:
                start = b * rows
                out[i0:i1] = self.read(start, min(len(self), start + rows))[ids[i0:i1] - start]
        return out

    def source(self) -> Any:
        """What a worker needs to read the same rows: the path, or the array itself."""
        return self.path if self.path is not None else self.array


def _check_inputs(V: _Rows, F: _Rows) -> None:
    """The checks of the whole-mesh call, one block at a time (messages name the index)."""
    if not (np.issubdtype(V.dtype, np.floating) or np.issubdtype(V.dtype, np.integer)):
        raise TypeError(f"vertices must hold real numbers; got dtype {V.dtype}")
    if not (np.issubdtype(F.dtype, np.integer) or np.issubdtype(F.dtype, np.floating)):
        raise TypeError(f"faces must hold integer vertex indices; got dtype {F.dtype}")
    n = len(V)
    if n == 0:
        raise ValueError("vertices is empty; pass an (n, 3) array with n >= 1")
    for start, block in V.blocks():
        bad = ~np.isfinite(block).all(axis=1)
        if bad.any():
            first = start + int(np.flatnonzero(bad)[0])
            raise ValueError(
                f"vertices contain NaN or infinite coordinates (first at index {first}); "
                "remove or repair them"
            )
    for start, block in F.blocks():
        if np.issubdtype(block.dtype, np.floating) and not np.all(block == np.round(block)):
            raise TypeError("faces must hold integer vertex indices; got non-integral values")
        bad = (block < 0) | (block >= n)
        if bad.any():
            row = int(np.flatnonzero(bad.any(axis=1))[0])
            raise ValueError(
                f"faces contains index {int(block[row][bad[row]][0])} (at face {start + row}) but "
                f"there are only {n} vertices; indices must be in [0, {n - 1}]"
            )


# --------------------------------------------------------------------------------------------
# partition along a space-filling curve
# --------------------------------------------------------------------------------------------


def partition_vertices(vertices: Any, n_chunks: int) -> list[np.ndarray]:
    """Cut the vertices into ``n_chunks`` spatially compact sets of (almost) equal size.

    Vertices are sorted by their Morton code in the bounding box (ties by index) and the sorted
    sequence is cut into equal runs.

    Parameters
    ----------
    vertices : (n, 3) array_like, ``.npy`` path or sliceable array
    n_chunks : int
        ``>= 1``; at most ``n`` chunks are made.

    Returns
    -------
    list of (n_c,) int64
        Vertex indices of each chunk, increasing; together a partition of ``range(n)``.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.linspace(0.0, 1.0, 8)
    >>> [p.tolist() for p in partition_vertices(np.column_stack([x, 0 * x, 0 * x]), 2)]
    [[0, 1, 2, 3], [4, 5, 6, 7]]
    """
    V = vertices if isinstance(vertices, _Rows) else _Rows(vertices, "vertices")
    n = len(V)
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for _, block in V.blocks():
        lo = np.minimum(lo, block.min(axis=0))
        hi = np.maximum(hi, block.max(axis=0))
    keys = np.empty(n, np.uint64)
    for start, block in V.blocks():
        keys[start : start + block.shape[0]] = morton_codes(block, lo, hi)
    order = np.argsort(keys, kind="stable")
    del keys
    n_chunks = max(1, min(int(n_chunks), n))
    bounds = np.linspace(0, n, n_chunks + 1).round().astype(np.int64)
    return [np.sort(order[bounds[c] : bounds[c + 1]]) for c in range(n_chunks)]


# --------------------------------------------------------------------------------------------
# one chunk (runs on a worker)
# --------------------------------------------------------------------------------------------


def _grow_one_ring(F: _Rows, mask: np.ndarray) -> np.ndarray:
    """``mask`` plus every corner of every face that has a corner in ``mask``."""
    grown = mask.copy()
    for _, block in F.blocks():
        block = block.astype(np.int64, copy=False)
        grown[block[_touches(mask, block)].ravel()] = True
    return grown


def _touches(mask: np.ndarray, block: np.ndarray) -> np.ndarray:
    """Faces of ``block`` with a corner in ``mask`` (three column lookups: faster than any())."""
    return mask[block[:, 0]] | mask[block[:, 1]] | mask[block[:, 2]]


def _core_mask(V: _Rows, F: _Rows, own: np.ndarray, support: Support) -> np.ndarray:
    """The own vertices grown by the support: rings, then the connected part of the balls."""
    mask = np.zeros(len(V), np.bool_)
    mask[own] = True
    for _ in range(support.rings):
        mask = _grow_one_ring(F, mask)
    if support.radius is not None:
        from scipy.spatial import cKDTree

        centres = cKDTree(V.take(np.flatnonzero(mask)).astype(np.float64))
        reach = support.radius * (1.0 + 1e-9)  # a superset of the kernel's |d|^2 <= r^2 test
        while True:
            candidates = np.flatnonzero(_grow_one_ring(F, mask) & ~mask)
            if candidates.size == 0:
                break
            dist, _ = centres.query(V.take(candidates).astype(np.float64), k=1)
            inside = candidates[dist <= reach]
            if inside.size == 0:
                break
            mask[inside] = True
    return mask


def _save_atomic(path: Path, array: np.ndarray) -> None:
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.part")
    with open(tmp, "wb") as fh:
        np.save(fh, array)
    os.replace(tmp, path)


def _peak_rss_mb() -> float:
    """Peak resident memory of this process so far, in MB (Linux: ru_maxrss is in kB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _compute_chunk(spec: dict) -> dict:
    """Compute one chunk; write its own rows to the scratch folder; return small metadata."""
    import meshcurv

    from .._jit import limit_threads

    t0 = time.perf_counter()
    V = _Rows(spec["vertices"], "vertices")
    F = _Rows(spec["faces"], "faces")
    scratch = Path(spec["scratch"])
    index = spec["index"]
    own = np.load(scratch / f"own{index:05d}.npy")
    core = _core_mask(V, F, own, spec["support"])
    face_ids, face_rows = [], []
    for start, block in F.blocks():
        block = block.astype(np.int64, copy=False)
        hit = np.flatnonzero(_touches(core, block))
        face_ids.append(hit + start)
        face_rows.append(block[hit])
    n_core = int(np.count_nonzero(core))
    del core
    F_sub = np.concatenate(face_rows) if face_rows else np.zeros((0, 3), np.int64)
    del face_rows, face_ids
    present = np.zeros(len(V), np.bool_)
    present[own] = True
    present[F_sub.ravel()] = True
    sub_ids = np.flatnonzero(present)  # increasing: local order = global order
    del present
    F_local = np.searchsorted(sub_ids, F_sub).reshape(-1, 3)
    del F_sub
    V_local = V.take(sub_ids)
    local_own = np.searchsorted(sub_ids, own)
    adj = meshcurv.build_adjacency(F_local, sub_ids.shape[0])
    with warnings.catch_warnings(record=True) as caught, limit_threads(spec.get("threads")):
        warnings.simplefilter("always")
        c = meshcurv.compute_curvatures(V_local, None, adjacency=adj, **spec["options"])
    # one-ring edge lengths of the own vertices: their stars are complete, so these are exactly
    # the terms of the whole mesh's mean edge length
    Vf = np.asarray(V_local, np.float64)
    starts, ends = adj.vv_indptr[local_own], adj.vv_indptr[local_own + 1]
    counts = ends - starts
    rows = np.repeat(local_own, counts)
    entries = np.repeat(starts - np.cumsum(counts) + counts, counts) + np.arange(counts.sum())
    lengths = np.linalg.norm(Vf[adj.vv_indices[entries]] - Vf[rows], axis=1)
    meta = {
        "index": index,
        "n_own": int(own.shape[0]),
        "n_core": n_core,
        "n_sub_vertices": int(sub_ids.shape[0]),
        "n_sub_faces": int(F_local.shape[0]),
        "edge_sum": float(lengths.sum()),
        "edge_count": int(counts.sum()),
        "fields": {},
        "scalars": {},
        "warnings": [
            (w.category, str(w.message))
            for w in caught
            if w.category is not meshcurv.MeshOrientationWarning
        ],
    }
    for f in dataclasses.fields(c):
        value = getattr(c, f.name)
        if isinstance(value, np.ndarray):
            part = np.ascontiguousarray(value[local_own])
            _save_atomic(scratch / f"c{index:05d}.{f.name}.npy", part)
            meta["fields"][f.name] = (part.dtype.str, part.shape[1:])
        elif value is None:
            meta["fields"][f.name] = None
        elif f.name != "mean_edge_length":
            meta["scalars"][f.name] = value
    meta["seconds"] = time.perf_counter() - t0
    meta["peak_rss_mb"] = _peak_rss_mb()
    meta["pid"] = os.getpid()
    return meta


# --------------------------------------------------------------------------------------------
# assembly: scatter the chunks' rows back into vertex order
# --------------------------------------------------------------------------------------------


def _curvatures_type():
    from ..results import Curvatures

    return Curvatures


def _gather_rows(scratch: Path, metas: list[dict], start: int, stop: int) -> dict:
    """Rows ``start:stop`` of every per-vertex field of the result, from the chunks' files."""
    out: dict[str, np.ndarray | None] = {}
    for name, spec in metas[0]["fields"].items():
        out[name] = None if spec is None else np.empty((stop - start, *spec[1]), spec[0])
    for meta in metas:
        i = meta["index"]
        own = np.load(scratch / f"own{i:05d}.npy", mmap_mode="r")
        i0, i1 = np.searchsorted(own, [start, stop])
        if i1 <= i0:
            continue
        at = np.asarray(own[i0:i1]) - start
        for name, array in out.items():
            if array is not None:
                array[at] = np.load(scratch / f"c{i:05d}.{name}.npy", mmap_mode="r")[i0:i1]
    return out


def _result(arrays: dict, mean_edge_length: float, scalars: dict):
    Curvatures = _curvatures_type()
    return Curvatures(**arrays, **scalars, mean_edge_length=mean_edge_length)


def _write_block(task: dict) -> int:
    """Gather rows ``start:stop``, add the derived fields and write them into the store."""
    scratch = Path(task["scratch"])
    arrays = _gather_rows(scratch, task["metas"], task["start"], task["stop"])
    c = _result(arrays, task["mean_edge_length"], task["scalars"])
    fields = _all_fields(c)
    start, stop = task["start"], task["stop"]
    if task["format"] == "zarr":
        import zarr

        group = zarr.open_group(task["path"], mode="r+")
        for name, value in fields.items():
            group[name][start:stop] = value
    else:
        for name, value in fields.items():
            target = np.load(Path(task["path"]) / f"{name}.npy", mmap_mode="r+")
            target[start:stop] = value
            target.flush()
            del target
    return stop - start


def _all_fields(c) -> dict[str, np.ndarray]:
    """Every per-vertex array of a result, derived ones included (what ``write_fields`` writes)."""
    from ..io import curvature_fields

    return curvature_fields(c)


# --------------------------------------------------------------------------------------------
# the result store
# --------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class CurvatureStore:
    """Per-vertex fields written to disk by :func:`compute_curvatures` with ``out=``.

    Attributes
    ----------
    path : pathlib.Path
        A zarr group (``*.zarr``) or a folder of ``NAME.npy`` files, with ``meshcurv.json``.
    format : {"zarr", "npy"}
    n_vertices : int
    fields : tuple of str
        Names of the stored arrays (every field of :meth:`meshcurv.Curvatures.as_dict` and the
        derived ones).
    mean_edge_length : float
    attrs : dict
        Everything else recorded: the scalars of the result, the options, chunk statistics.
    """

    path: Path
    format: str
    n_vertices: int
    fields: tuple[str, ...]
    mean_edge_length: float
    attrs: dict

    def __getitem__(self, name: str):
        """One stored field, opened lazily: a read-only memory map or a zarr array."""
        if name not in self.fields:
            raise KeyError(f"no field {name!r} in {self.path}; stored: {' '.join(self.fields)}")
        if self.format == "zarr":
            import zarr

            return zarr.open_group(str(self.path), mode="r")[name]
        return np.load(self.path / f"{name}.npy", mmap_mode="r")

    def load(self):
        """The whole result in memory, as a :class:`meshcurv.Curvatures`."""
        Curvatures = _curvatures_type()
        arrays = {}
        for f in dataclasses.fields(Curvatures):
            if f.name in self.fields:
                arrays[f.name] = np.asarray(self[f.name][:])
            elif f.name in self.attrs.get("none_fields", ()):
                arrays[f.name] = None
        return Curvatures(
            **arrays, **self.attrs.get("scalars", {}), mean_edge_length=self.mean_edge_length
        )


_ATTRS_FILE = "meshcurv.json"


def open_store(path: str | os.PathLike) -> CurvatureStore:
    """Open a result written by :func:`compute_curvatures` with ``out=path``."""
    path = Path(path)
    attrs_file = path / _ATTRS_FILE
    if not attrs_file.is_file():
        raise ValueError(f"{path} is not a meshcurv result store (no {_ATTRS_FILE} in it)")
    attrs = json.loads(attrs_file.read_text())
    return CurvatureStore(
        path=path,
        format=attrs["format"],
        n_vertices=int(attrs["n_vertices"]),
        fields=tuple(attrs["fields"]),
        mean_edge_length=float(attrs["mean_edge_length"]),
        attrs=attrs,
    )


def _store_format(out: Path) -> str:
    if out.suffix.lower() == ".zarr":
        try:
            import zarr  # noqa: F401
        except ImportError:
            from ..io import MissingDependencyError

            raise MissingDependencyError(
                f"writing {out.name} needs zarr: pip install 'meshcurv[dask]' (or give a folder "
                "name without .zarr for .npy files)"
            ) from None
        return "zarr"
    return "npy"


def _create_store(path: Path, fmt: str, n: int, example: dict, block: int) -> None:
    """Empty arrays for every field, shaped after ``example`` (one row of each)."""
    if fmt == "zarr":
        import zarr

        group = zarr.open_group(str(path), mode="w")
        create = getattr(group, "create_array", None) or group.zeros  # zarr 3 / zarr 2
        for name, value in example.items():
            tail = value.shape[1:]
            create(name=name, shape=(n, *tail), chunks=(block, *tail), dtype=value.dtype)
    else:
        path.mkdir()
        for name, value in example.items():
            np.lib.format.open_memmap(
                path / f"{name}.npy", mode="w+", dtype=value.dtype, shape=(n, *value.shape[1:])
            ).flush()


# --------------------------------------------------------------------------------------------
# the public entry point
# --------------------------------------------------------------------------------------------


def _validate_options(options: dict) -> None:
    """Let the whole-mesh call check the options on a tetrahedron (same messages, same rules)."""
    from ..api import compute_curvatures as whole

    if "adjacency" in options:
        raise TypeError(
            "adjacency= is not supported by meshcurv.scale.chunked (each chunk builds its own)"
        )
    _check_known_options(options)
    V = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, -1.0, 0.0]])
    F = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        whole(V, F, **options)


def _as_worker_source(rows: _Rows, scratch: Path, name: str) -> str:
    """A ``.npy`` path workers can read: the input's own file, or a block-wise copy."""
    if rows.path is not None:
        return rows.path
    target = scratch / f"{name}.npy"
    mm = np.lib.format.open_memmap(target, mode="w+", dtype=rows.dtype, shape=rows.shape)
    for start, block in rows.blocks():
        mm[start : start + block.shape[0]] = block
    mm.flush()
    del mm
    return str(target)


def _run(client, func, items: list, progress: bool, desc: str) -> list:
    """``[func(item) for item in items]``, on the Dask client if there is one."""
    if client is None:
        return [func(item) for item in progress_bar(items, len(items), progress, desc, "chunk")]
    results: list = [None] * len(items)
    completed = completed_on_client(client, func, items, desc)
    for i, future in progress_bar(completed, len(items), progress, desc, "chunk"):
        results[i] = future.result()
    return results


def _combined_mean_edge_length(metas: list[dict]) -> float:
    """The whole mesh's mean edge length from the chunks' sums over their own edges."""
    edge_count = sum(m["edge_count"] for m in metas)
    edge_sum = math.fsum(m["edge_sum"] for m in metas)
    return edge_sum / edge_count if edge_count > 0 else 0.0


def _jet_degree_needs_the_whole_mesh(options: Mapping[str, Any]) -> bool:
    """A jet over a radius whose degree is not given: it depends on the global edge length."""
    opts = {**_api_defaults(), **options}
    return (
        opts.get("principal", True)
        and opts.get("estimator") == "jet"
        and opts.get("radius") is not None
        and opts.get("jet_degree") is None
    )


def compute_curvatures(
    vertices: Any,
    faces: Any,
    *,
    n_chunks: int | None = None,
    client: Any = None,
    out: str | os.PathLike | None = None,
    overwrite: bool = False,
    scratch_dir: str | os.PathLike | None = None,
    progress: bool = False,
    stats: dict | None = None,
    threads: int | None = None,
    **options: Any,
):
    """Per-vertex curvature of a mesh, computed chunk by chunk (on Dask workers with ``client``).

    The values equal those of :func:`meshcurv.compute_curvatures` with the same ``options``:
    every per-vertex array bit for bit, the mean edge length to rounding (see the module
    documentation for how).

    Parameters
    ----------
    vertices : (n, 3) array_like, np.memmap, path to a ``.npy`` file, or zarr / dask array
    faces : (m, 3) same kinds, integer vertex indices
    n_chunks : int, optional
        Number of pieces (default: enough for about 250 000 vertices each, at least 1). Peak
        memory of a worker grows with ``n / n_chunks`` plus its halo.
    client : distributed.Client, optional
        Run the chunks on this Dask cluster (its workers must see ``scratch_dir`` and the input
        files). Default: one after another in this process.
    out : path, optional
        Write the result here instead of returning it in memory: ``NAME.zarr`` (a zarr group,
        needs zarr) or any other name (a folder of ``FIELD.npy`` files). Written block by block
        into a temporary name beside it and renamed into place when complete.
    overwrite : bool, default False
        Replace an existing ``out`` (otherwise that is an error).
    scratch_dir : path, optional
        Where the chunks' partial results go (default: beside ``out``, else the system's
        temporary folder); removed at the end.
    progress : bool, default False
        Show a progress bar over chunks (needs tqdm).
    stats : dict, optional
        Filled with statistics of the run: chunks, halo and submesh sizes, the peak resident
        memory of the processes that computed chunks (MB), seconds per chunk.
    threads : int, optional
        Numba threads per chunk (at most ``NUMBA_NUM_THREADS``). Default: 1 on a ``client``
        (its workers compute one chunk per worker thread), Numba's thread count in this process.
    **options
        Keyword arguments of :func:`meshcurv.compute_curvatures` (``principal``,
        ``normal_weighting``, ``estimator``, ``rings``, ``radius``, ``smooth_iterations``, ...).

    Returns
    -------
    meshcurv.Curvatures
        With ``out=None``.
    CurvatureStore
        With ``out``: the stored fields, opened lazily.

    Raises
    ------
    ValueError, TypeError
        Invalid input or options (the same checks as the whole-mesh call), an option whose
        reach :func:`halo_support` does not know, ``out`` that exists without ``overwrite``.

    Examples
    --------
    >>> import numpy as np, meshcurv, meshcurv.scale.chunked
    >>> from meshcurv.reference.meshes import torus
    >>> t = torus(n_major=16, n_minor=8)
    >>> c = meshcurv.scale.chunked.compute_curvatures(t.vertices, t.faces, n_chunks=4)
    >>> whole = meshcurv.compute_curvatures(t.vertices, t.faces)
    >>> bool(np.array_equal(c.k1, whole.k1) and np.array_equal(c.flags, whole.flags))
    True
    """
    V = _Rows(vertices, "vertices")
    F = _Rows(faces, "faces")
    _check_inputs(V, F)
    _validate_options(options)
    threads = threads_per_task(threads, client is not None)
    n = len(V)
    options, support, ball_default = _pin_what_the_mesh_size_sets(options, n)
    n_chunks = _checked_n_chunks(n_chunks, n)
    fmt = None
    if out is not None:
        out = Path(out)
        fmt = _prepare_out(out, overwrite, (V, F))
    base = Path(scratch_dir) if scratch_dir is not None else (out.parent if out else None)
    scratch = Path(tempfile.mkdtemp(prefix=".meshcurv-chunks-", dir=base))
    try:
        specs = _chunk_specs(V, F, n_chunks, client, scratch, support, options, threads)
        if ball_default or _jet_degree_needs_the_whole_mesh(options):
            options, specs = _pin_what_the_edge_length_sets(
                client, specs, options, support, n, ball_default
            )
        metas = _run(client, _compute_chunk, specs, progress, "chunks")
        mel = _combined_mean_edge_length(metas)
        scalars = metas[0]["scalars"]
        _warn_once_each(metas)
        chunk_stats = _chunk_stats(metas)
        if out is None:
            arrays = _gather_rows(scratch, metas, 0, n)
            result = _result(arrays, mel, scalars)
        else:
            result = _store(
                out, fmt, overwrite, scratch, metas, n, mel, scalars, chunk_stats, client
            )
            result.attrs["options"] = {k: _jsonable(v) for k, v in options.items()}
        _warn_orientation(result)
        if stats is not None:
            stats.update(chunk_stats)
        return result
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _pin_what_the_mesh_size_sets(options: dict, n: int) -> tuple[dict, Support, bool]:
    """Options with the default neighbourhood pinned for ``n`` vertices, and their halo.

    The third value says whether the default is a ball, which also needs the mean edge length
    (:func:`_pin_what_the_edge_length_sets`).
    """
    ball_default = _default_grows_with_the_mesh(options) and (
        pin_default_neighbourhood(options, n, 1.0).get("radius") is not None
    )
    if not ball_default:
        options = pin_default_neighbourhood(options, n)
    support = halo_support({**options, "principal": False} if ball_default else options)
    return options, support, ball_default


def _checked_n_chunks(n_chunks: Any, n: int) -> int:
    """``n_chunks``, by default one chunk per 250,000 vertices; a positive integer."""
    if n_chunks is None:
        n_chunks = max(1, math.ceil(n / 250_000))
    if isinstance(n_chunks, bool) or not isinstance(n_chunks, (int, np.integer)) or n_chunks < 1:
        raise ValueError(f"n_chunks must be a positive integer; got {n_chunks!r}")
    return n_chunks


def _prepare_out(out: Path, overwrite: bool, inputs: tuple[_Rows, ...]) -> str:
    """The store format of ``out``, after checking that it may be written; makes its folder."""
    fmt = _store_format(out)
    if out.exists() and not overwrite:
        raise ValueError(f"out={out} exists; pass overwrite=True to replace it")
    for rows in inputs:
        if rows.path is not None and Path(rows.path).resolve().is_relative_to(out.resolve()):
            raise ValueError(f"out={out} would overwrite the input {rows.path}")
    out.parent.mkdir(parents=True, exist_ok=True)
    return fmt


def _chunk_specs(
    V: _Rows, F: _Rows, n_chunks: int, client, scratch: Path, support, options, threads
) -> list[dict]:
    """Partition the vertices (each chunk's own vertices saved in ``scratch``): one task a chunk."""
    parts = partition_vertices(V, n_chunks)
    for i, own in enumerate(parts):
        np.save(scratch / f"own{i:05d}.npy", own)
    del parts
    if client is None:
        v_src, f_src = V.source(), F.source()
    else:
        v_src = _as_worker_source(V, scratch, "vertices")
        f_src = _as_worker_source(F, scratch, "faces")
    return [
        {
            "vertices": v_src,
            "faces": f_src,
            "scratch": str(scratch),
            "index": i,
            "support": support,
            "options": options,
            "threads": threads,
        }
        for i in range(min(n_chunks, len(V)))
    ]


def _pin_what_the_edge_length_sets(
    client, specs: list[dict], options: dict, support, n: int, ball_default: bool
) -> tuple[dict, list[dict]]:
    """Options and tasks with the default ball and the jet's degree pinned for the whole mesh.

    Both follow the mesh's mean edge length: a first pass without the principal stage gives the
    global value, which is then pinned.
    """
    pre = [{**s, "options": {**options, "principal": False}} for s in specs]
    pre_mel = _combined_mean_edge_length(_run(client, _compute_chunk, pre, False, "chunks"))
    if ball_default:
        options = pin_default_neighbourhood(options, n, pre_mel)
        support = halo_support(options)
    if _jet_degree_needs_the_whole_mesh(options):
        from ..estimators import jet_degree

        degree = jet_degree(options.get("rings"), options["radius"], pre_mel)
        options = {**options, "jet_degree": degree}
    return options, [{**s, "support": support, "options": options} for s in specs]


def _warn_once_each(metas: list[dict]) -> None:
    """Raise every warning of the chunks once, for the caller of :func:`compute_curvatures`."""
    seen = set()
    for meta in metas:
        for category, message in meta["warnings"]:
            if (category, message) not in seen:
                seen.add((category, message))
                warnings.warn(message, category, stacklevel=3)


def _chunk_stats(metas: list[dict]) -> dict:
    """What the chunks cost: their number, halo and submesh sizes, peak memory and times."""
    return {
        "n_chunks": len(metas),
        "halo_vertices": sum(m["n_core"] - m["n_own"] for m in metas),
        "submesh_vertices": sum(m["n_sub_vertices"] for m in metas),
        "max_submesh_vertices": max(m["n_sub_vertices"] for m in metas),
        "peak_rss_mb": max(m["peak_rss_mb"] for m in metas),
        "chunk_seconds": [m["seconds"] for m in metas],
    }


def _jsonable(value: Any) -> Any:
    if isinstance(value, (np.integer, np.floating, np.bool_)):
        return value.item()
    return value


def _warn_orientation(result) -> None:
    from ..mesh.flags import INCONSISTENT_ORIENTATION
    from ..mesh.orientation import MeshOrientationWarning

    flags = result["flags"] if isinstance(result, CurvatureStore) else result.flags
    bad = 0
    for start in range(0, flags.shape[0], BLOCK_ROWS):
        bad += int(
            np.count_nonzero(
                np.asarray(flags[start : start + BLOCK_ROWS]) & INCONSISTENT_ORIENTATION
            )
        )
    if bad:
        warnings.warn(
            "faces are not consistently oriented: some interior edges are traversed in the same "
            f"direction by both faces on them ({bad} vertices flagged INCONSISTENT_ORIENTATION; "
            "signs of normals, H, k1, k2 are unreliable there); fix the faces with "
            "meshcurv.orient_faces(V, F).faces",
            MeshOrientationWarning,
            stacklevel=3,
        )


def _store(out, fmt, overwrite, scratch, metas, n, mel, scalars, stats, client) -> CurvatureStore:
    block = max(1, min(BLOCK_ROWS, n))
    example = _all_fields(_result(_gather_rows(scratch, metas, 0, 1), mel, scalars))
    tmp = out.with_name(f".{out.name}.{uuid.uuid4().hex[:8]}.part")
    try:
        _create_store(tmp, fmt, n, example, block)
        tasks = [
            {
                "scratch": str(scratch),
                "metas": [{"index": m["index"], "fields": m["fields"]} for m in metas],
                "start": start,
                "stop": min(n, start + block),
                "mean_edge_length": mel,
                "scalars": scalars,
                "format": fmt,
                "path": str(tmp),
            }
            for start in range(0, n, block)
        ]
        _run(client, _write_block, tasks, False, "blocks")
        none_fields = [k for k, v in metas[0]["fields"].items() if v is None]
        attrs = {
            "format": fmt,
            "n_vertices": n,
            "fields": list(example),
            "none_fields": none_fields,
            "mean_edge_length": mel,
            "scalars": {k: _jsonable(v) for k, v in scalars.items()},
            "chunks": {k: v for k, v in stats.items() if k != "chunk_seconds"},
        }
        (tmp / _ATTRS_FILE).write_text(json.dumps(attrs, indent=1))
        if out.exists():
            if not overwrite:
                raise ValueError(f"out={out} appeared while computing; not replacing it")
            old = out.with_name(f".{out.name}.{uuid.uuid4().hex[:8]}.old")
            os.replace(out, old)
            os.replace(tmp, out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, out)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return open_store(out)
