"""``meshcurv render IN [-o OUT] [--field NAME]``: a picture of one field, or an HTML view."""

from __future__ import annotations

import argparse
from pathlib import Path

from . import common
from .common import INPUT_FORMATS, Reporter

#: Suffixes of the pictures (matplotlib) and of the interactive view (plotly).
PICTURE_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg")
HTML_SUFFIXES = (".html", ".htm")


def parse_size(text: str) -> tuple[int, int | None]:
    """``--size``: ``1500x1000`` or ``1500`` (width only)."""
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


def _html(args, path: Path, out: Path, V, F, c, up_fallback: str, reporter: Reporter) -> None:
    from ..render import render_html
    from ..render.html import DEFAULT_HTML_FACES

    max_faces = DEFAULT_HTML_FACES if args.max_faces is None else args.max_faces
    title = args.title or f"{path.name} ({V.shape[0]:,} vertices, {F.shape[0]:,} faces)"
    render_html(V, F, c, out, field=args.field, title=title, up=args.up,
                up_fallback=up_fallback, max_faces=max_faces, clip=args.clip)  # fmt: skip
    reporter.say(f"wrote {out}  (open it in a web browser; it needs no network)")


def _picture(args, path: Path, out: Path, V, F, c, up_fallback: str, reporter: Reporter) -> None:
    from ..render import render_curvatures

    title = args.title or f"{path.name}: {args.field} ({V.shape[0]} vertices, {F.shape[0]} faces)"
    render_curvatures(V, F, c, out, field=args.field, title=title, views=args.views, up=args.up,
                      up_fallback=up_fallback, max_faces=args.max_faces, clip=args.clip,
                      size=args.size)  # fmt: skip
    reporter.say(f"wrote {out}")


def run(args, reporter: Reporter) -> int:
    """Draw one field of one mesh."""
    if args.field in common.principal_quantities() and args.no_principal:
        raise ValueError(f"--field {args.field} needs principal curvatures: drop --no-principal")
    path = Path(args.input)
    out = common.plan_output(
        args, reporter, f"{path.stem}_{args.field}.png", PICTURE_SUFFIXES + HTML_SUFFIXES,
        "render",
    )  # fmt: skip
    html = out.suffix.lower() in HTML_SUFFIXES
    if html:  # fail before the computation if the package is missing
        common.require_plotly()
    else:
        common.require_matplotlib()
    V, F = common.read(path, reporter)
    c = common.compute(V, F, args)
    from ..render.style import drawable_values

    drawable_values(c, args.field, option="--field")  # unknown or vector field: fail here
    up_fallback = "y" if path.suffix.lower() == ".obj" else "z"  # the usual axis of the format
    (_html if html else _picture)(args, path, out, V, F, c, up_fallback, reporter)
    return 0


def add_arguments(subparsers, parents) -> None:
    """Add ``render`` to the parser."""
    p = subparsers.add_parser(
        "render", parents=parents,
        help="draw the mesh coloured by a field (PNG, or an interactive .html view)",
        description="Draw the mesh coloured by one field, in several depth-correct views, with a "
        "colour bar (limits from robust percentiles of the usable vertices) and a histogram "
        "(.png .pdf .svg .jpg; needs matplotlib); or, with -o NAME.html, write one "
        "self-contained interactive view with every field, a field selector and hover (needs "
        "plotly). Boundary and flagged vertices are drawn dark grey and left out of the limits; "
        f"undefined values (shape index on flat parts, directions at umbilics) grey. Inputs: "
        f"{INPUT_FORMATS}.",
    )  # fmt: skip
    common.add_input(p)
    common.add_output(
        p, "OUT", "picture (.png .pdf .svg .jpg), or .html for the interactive view; default: "
        "IN_FIELD.png beside the input",
    )  # fmt: skip
    common.add_overwrite(p)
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
        "--size", type=parse_size, default=(1500, None),
        help="WIDTHxHEIGHT or WIDTH pixels (default: 1500 wide, as tall as the content)",
    )  # fmt: skip
    p.add_argument("--title", help="heading of the picture")
    p.set_defaults(func=run)
