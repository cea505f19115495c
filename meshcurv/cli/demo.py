"""``meshcurv demo``: everything on a built-in mesh with known curvature (``meshcurv`` alone)."""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

from ..io import MissingDependencyError, write_fields
from . import common
from .common import MESH_OUTPUTS, Reporter
from .sample import MESH_SUFFIXES


def demo_mesh(name: str):
    """The demo's torus or sphere."""
    from ..reference import meshes

    if name == "torus":
        return meshes.torus(n_major=96, n_minor=48, major_radius=3.0, minor_radius=1.0)
    return meshes.icosphere(subdivisions=4, radius=1.0)


def _comparison(mesh, c, say) -> None:
    """The table of errors against the exact values, and the Gauss-Bonnet check."""
    from ..report import inspect_mesh

    V, F = mesh.vertices, mesh.faces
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


def _pictures(args, mesh, c, out: Path, html_out: Path, say) -> None:
    """The picture (matplotlib) and the interactive view (plotly), each if installed."""
    V, F = mesh.vertices, mesh.faces
    title = f"meshcurv demo: mean curvature H on a {args.mesh}"
    try:
        common.require_matplotlib()
    except MissingDependencyError:
        say(
            "\nno picture: matplotlib is not installed. Get it with "
            "pip install 'meshcurv[plot]', then run: meshcurv demo"
        )
    else:
        from ..render import render_curvatures

        render_curvatures(V, F, c, out, field="mean", title=title)
        say(f"\nwrote {out}  (meshcurv render FILE -o picture.png does this for a file)")
    try:
        common.require_plotly()
    except MissingDependencyError:
        say(
            "no interactive view: plotly is not installed. Get it with "
            "pip install 'meshcurv[html]', then run: meshcurv demo"
        )
        return
    from ..render import render_html

    render_html(V, F, c, html_out, field="mean", title=f"meshcurv demo: a {args.mesh}")
    say(
        f"wrote {html_out}  (open it in a web browser: rotate, hover, choose the field; "
        "meshcurv render FILE -o view.html does this for a file)"
    )


#: The picture of a plain ``meshcurv demo`` (and of ``python -m meshcurv`` without arguments).
DEFAULT_PICTURE = "meshcurv_demo.png"


def _plan(args) -> tuple[Path | None, Path | None, Path | None]:
    """The mesh, picture and view the demo writes, each checked (None: not written)."""
    from ..io import plan_output

    overwrite = args.overwrite
    mesh = None
    if args.save_mesh:
        mesh = Path(args.save_mesh)
        if mesh.suffix.lower() not in MESH_SUFFIXES:
            raise ValueError(
                f"--save-mesh writes {' '.join(MESH_SUFFIXES)}; got {mesh} "
                f"({mesh.suffix or 'no suffix'})"
            )
        plan_output(mesh, overwrite=overwrite)
    if args.no_picture:
        return mesh, None, None
    out = Path(args.output)
    html_out = Path(args.html) if args.html else out.with_suffix(".html")
    default_names = args.output == DEFAULT_PICTURE and not args.html
    if default_names and not overwrite and (out.exists() or html_out.exists()):
        print(
            f"meshcurv: note: {out} / {html_out} exist and are kept (meshcurv demo --overwrite "
            "draws them again)",
            file=sys.stderr,
        )  # a second plain run of the demo keeps the first one's pictures, and says so
        return mesh, None, None
    for target in (out, html_out):
        plan_output(target, [mesh] if mesh else [], overwrite=overwrite)
    return mesh, out, html_out


def run(args, reporter: Reporter) -> int:
    """Compute on the built-in mesh, compare with the exact values, draw it."""
    from ..api import compute_curvatures

    say = reporter.say
    mesh_out, out, html_out = _plan(args)
    mesh = demo_mesh(args.mesh)
    V, F = mesh.vertices, mesh.faces
    say(f"meshcurv demo: {args.mesh} with {len(V)} vertices, {len(F)} faces")
    if mesh_out is not None:
        write_fields(mesh_out, V, F, {}, overwrite=args.overwrite)
        say(f"wrote {mesh_out}  (the mesh: meshcurv compute {mesh_out} works on it)")
    say("computing (the first run compiles the Numba kernels, later runs use the cache) ...")
    t0 = time.perf_counter()
    c = compute_curvatures(V, F)
    say(f"done in {time.perf_counter() - t0:.2f} s\n")
    _comparison(mesh, c, say)
    if out is not None:
        _pictures(args, mesh, c, out, html_out, say)
    return 0


def add_arguments(subparsers, parents) -> None:
    """Add ``demo`` to the parser."""
    p = subparsers.add_parser(
        "demo", parents=parents, help="run everything on a built-in mesh (the default)",
        description="Compute curvature on a built-in mesh, compare with the exact values, "
        "draw a picture (.png; if matplotlib is installed) and write an interactive HTML view "
        f"(if plotly is installed). --save-mesh writes the mesh ({MESH_OUTPUTS}).",
        formatter_class=argparse.HelpFormatter,
    )  # fmt: skip
    p.add_argument("--mesh", choices=("torus", "sphere"), default="torus")
    common.add_output(
        p, "PNG", "picture to write (default: meshcurv_demo.png)", default=DEFAULT_PICTURE
    )
    p.add_argument(
        "--html", metavar="HTML",
        help="interactive view to write (default: the picture's name with .html)",
    )  # fmt: skip
    p.add_argument(
        "--save-mesh", metavar="FILE",
        help=f"also write the demo's mesh ({' '.join(MESH_SUFFIXES)})",
    )  # fmt: skip
    p.add_argument("--no-picture", action="store_true", help="only print the comparison")
    common.add_overwrite(p)
    p.set_defaults(func=run)
