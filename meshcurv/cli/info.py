"""``meshcurv info IN [--json]``: topology, defects, curvature statistics, Gauss-Bonnet."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from . import common
from .common import INPUT_FORMATS, Reporter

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


def _shape(c) -> dict | None:
    """Shape index and normalised curvedness (:func:`.shape_summary`); None without ``k1, k2``."""
    from ..applications.shape_analysis import shape_distribution, shape_summary

    if c.k1 is None:
        return None
    try:
        return shape_summary(shape_distribution(None, None, curvatures=c))
    except ValueError:  # no usable vertex
        return None


def jsonable(value):
    """``value`` as JSON data: arrays as lists, NumPy scalars as numbers, NaN and inf as None."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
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
    return jsonable(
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
            "shape": _shape(c),
            "gauss_bonnet": {
                "sum_angle_defects": total,
                "two_pi_chi": target,
                "difference": total - target,
                "euler_characteristic": report.euler_characteristic,
                "notes": notes,
            },
        }
    )


def weld_hint(report, args) -> str | None:
    """A hint to ``--weld`` when the mesh is open only along unwelded seams (a CAD STL)."""
    if getattr(args, "weld", None):
        return None
    if not (report.n_seam_edges or report.n_near_coincident_vertices or report.is_soup):
        return None
    return (
        "the surface is cut open along unwelded seams (vertices at the same or nearly the same "
        "position): rerun with --weld 1e-6 to join them"
    )


def run(args, reporter: Reporter) -> int:
    """Print the summary of one mesh (or its JSON)."""
    from ..report import inspect_mesh

    path = Path(args.input)
    V, F = common.read(path, reporter)
    report = inspect_mesh(V, F)
    c = common.compute(V, F, args)
    say = reporter.say
    if getattr(args, "json", False):
        say(json.dumps(_info_json(path, V, F, c, report), indent=2, allow_nan=False))
    else:
        lo, hi = V.min(axis=0), V.max(axis=0)
        say(f"{path}")
        box = f"{np.array2string(lo, precision=4)} .. {np.array2string(hi, precision=4)}"
        say(f"  bounding box    {box}")
        say(f"  surface area    {np.nansum(c.mixed_area):.6g}")
        for line in report.info_lines(c):
            say(line)
    hint = weld_hint(report, args)
    if hint:
        reporter.note(hint)
    return 0


def add_arguments(subparsers, parents) -> None:
    """Add ``info`` to the parser."""
    p = subparsers.add_parser(
        "info", parents=parents, help="summary: topology, defects, curvature stats",
        description="Print the topology, defects and curvature statistics of a mesh "
        f"({INPUT_FORMATS}). Writes no file.",
    )  # fmt: skip
    common.add_input(p)
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=run)
