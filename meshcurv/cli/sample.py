"""``meshcurv sample NAME -o FILE``: a surface with known curvature, written as a mesh file.

The surfaces are those of :mod:`meshcurv.reference.meshes`; ``--resolution`` sets the main
count of each generator, ``--scale`` the size, ``--jitter`` moves the grid vertices within the
surface (generators on a parameter grid only) and ``--noise`` moves every vertex off it, along
its normal.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..io import write_fields
from . import common
from .common import Reporter

#: What ``sample`` and ``demo --save-mesh`` write: the mesh writers of meshcurv.io that keep the
#: faces (``.csv`` holds no faces; ``.vtu`` and ``.vtk`` need meshio).
MESH_SUFFIXES = (".ply", ".vtp", ".npz", ".vtu", ".vtk")


@dataclass(frozen=True)
class Surface:
    """One sampled surface: how ``--resolution`` maps to the generator, and its default."""

    make: Callable
    resolution: int
    what: str
    jitter: bool = False


def _surfaces() -> dict[str, Surface]:
    from ..reference import meshes as m

    return {
        "sphere": Surface(lambda n, **k: m.icosphere(subdivisions=n), 3,
                          "icosphere, n subdivisions"),
        "ellipsoid": Surface(lambda n, **k: m.ellipsoid(subdivisions=n), 3,
                             "ellipsoid with semi-axes 3 2 1, n subdivisions"),
        "two_spheres": Surface(lambda n, **k: m.two_spheres(subdivisions=n), 3,
                               "two disjoint icospheres, n subdivisions"),
        "torus": Surface(lambda n, **k: m.torus(n_major=n, n_minor=max(3, n // 2), **k), 48,
                         "torus with radii 3 and 1, n x n/2 grid", jitter=True),
        "cylinder": Surface(lambda n, **k: m.cylinder(n_around=n, n_along=max(2, n // 2)), 48,
                            "open cylinder of radius 1 and length 4, n around"),
        "capsule": Surface(lambda n, **k: m.capsule(n_around=n), 48,
                           "closed capsule (cylinder with hemispherical caps), n around"),
        "saddle": Surface(lambda n, **k: m.height_field("saddle", n=n, **k), 21,
                          "height field z = (x^2 - y^2)/2, n x n grid", jitter=True),
        "bowl": Surface(lambda n, **k: m.height_field("bowl", n=n, **k), 21,
                        "height field z = (x^2 + y^2)/2, n x n grid", jitter=True),
    }  # fmt: skip


def sample_names() -> tuple[str, ...]:
    """Names ``meshcurv sample`` accepts."""
    return tuple(_surfaces())


def with_noise(V: np.ndarray, F: np.ndarray, level: float, seed: int | None) -> np.ndarray:
    """Every vertex moved along its normal by ``level`` x mean edge length x N(0, 1)."""
    from ..api import mean_edge_length, vertex_normals

    if level == 0:
        return V
    rng = np.random.default_rng(seed)
    normals = np.nan_to_num(vertex_normals(V, F))
    h = mean_edge_length(V, F)
    return V + (level * h * rng.standard_normal(V.shape[0]))[:, None] * normals


def make_sample(name: str, resolution=None, scale=1.0, jitter=0.0, noise=0.0, seed=0):
    """``(vertices, faces)`` of the named surface with the options of ``meshcurv sample``."""
    surfaces = _surfaces()
    if name not in surfaces:
        raise ValueError(f"unknown surface {name!r}; choose from: {' '.join(surfaces)}")
    s = surfaces[name]
    if jitter and not s.jitter:
        with_jitter = " ".join(n for n, t in surfaces.items() if t.jitter)
        raise ValueError(f"--jitter applies to the grid surfaces ({with_jitter}), not to {name}")
    options = {"jitter": jitter, "seed": seed} if jitter else {}
    mesh = s.make(s.resolution if resolution is None else resolution, **options)
    if scale != 1.0:
        mesh = mesh.scaled(scale)
    return with_noise(mesh.vertices, mesh.faces, noise, seed), mesh.faces


def _list(reporter: Reporter) -> int:
    for name, s in _surfaces().items():
        jitter = "; --jitter" if s.jitter else ""
        reporter.say(f"{name:<12} {s.what} (default n = {s.resolution}{jitter})")
    return 0


def run(args, reporter: Reporter) -> int:
    """Write the named surface (or, with ``--list``, print the names)."""
    if args.list:
        return _list(reporter)
    if args.name is None:
        raise ValueError("name a surface (meshcurv sample --list shows them) and -o FILE")
    if args.name not in _surfaces():
        raise ValueError(f"unknown surface {args.name!r}; choose from: {' '.join(_surfaces())}")
    out = common.plan_output(args, reporter, f"{args.name}.ply", MESH_SUFFIXES, "sample")
    V, F = make_sample(args.name, args.resolution, args.scale, args.jitter, args.noise, args.seed)
    write_fields(out, V, F, {}, overwrite=args.overwrite)
    reporter.say(f"wrote {out}  ({args.name}: {V.shape[0]} vertices, {F.shape[0]} faces)")
    return 0


def add_arguments(subparsers, parents) -> None:
    """Add ``sample`` to the parser."""
    p = subparsers.add_parser(
        "sample", parents=parents, help="write a surface with known curvature as a mesh file",
        description="Write one of the analytic surfaces of meshcurv.reference.meshes as a mesh "
        f"file ({' '.join(MESH_SUFFIXES)}; .vtu and .vtk need meshio), optionally jittered "
        "within the surface or with noise along the normals. meshcurv sample --list shows "
        "the names.",
    )  # fmt: skip
    p.add_argument("name", nargs="?", metavar="NAME", help="surface (see --list)")
    p.add_argument("--list", action="store_true", help="print the surfaces and exit")
    common.add_output(p, "FILE", f"mesh file ({' '.join(MESH_SUFFIXES)}; default: NAME.ply)")
    common.add_overwrite(p)
    p.add_argument(
        "--resolution", "-n", type=common.parse_count("--resolution", 1), metavar="N",
        help="subdivisions (spheres, ellipsoid) or vertices around / along the grid (others); "
        "see --list for the defaults",
    )  # fmt: skip
    p.add_argument(
        "--scale", type=common.positive_float, default=1.0, metavar="S",
        help="scale the surface by S about the origin (default 1)",
    )  # fmt: skip
    p.add_argument(
        "--jitter", type=common.non_negative_float, default=0.0, metavar="FRACTION",
        help="move grid vertices within the surface by up to FRACTION of a grid step "
        "(torus, saddle, bowl)",
    )  # fmt: skip
    p.add_argument(
        "--noise", type=common.non_negative_float, default=0.0, metavar="LEVEL",
        help="move each vertex along its normal by LEVEL x mean edge length x N(0, 1)",
    )  # fmt: skip
    p.add_argument("--seed", type=int, default=0, help="seed of --jitter and --noise (default 0)")
    p.set_defaults(func=run)
