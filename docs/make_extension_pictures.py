"""Draw the pictures of docs/geodesic.md, flow.md, multiscale.md, features.md and segment.md.

Run from the repository root: ``python docs/make_extension_pictures.py`` writes docs/_static/;
``--out DIR`` writes elsewhere and ``--quick`` draws the same pictures from small meshes, small
(what ``tests/test_docs.py`` runs, in seconds once the kernels are cached). Fields are drawn
with ``meshcurv.render.render_field`` (what ``meshcurv render`` calls); the flow picture is made
with the command line itself; the feature-line picture adds the lines with
``meshcurv.applications.features.draw_feature_lines``.
"""

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

import meshcurv
from meshcurv.applications.features import draw_feature_lines, ridges, valleys
from meshcurv.applications.geodesic import HeatGeodesics
from meshcurv.applications.multiscale import multiscale
from meshcurv.applications.segment import by_shape_class
from meshcurv.reference import meshes
from meshcurv.render import render_field
from meshcurv.render.view import camera

OUT = Path(__file__).resolve().parent / "_static"
SIZE = (900, 580)
QUICK = False  # --quick: small meshes and pictures
NAMES = ("geodesic", "flow", "multiscale", "features", "segment")


def _small(full, quick):
    """The mesh parameter of the site's picture, or of the quick run."""
    return quick if QUICK else full


def geodesic():
    """Heat-method distance on a torus."""
    t = meshes.torus(*_small((160, 80), (40, 20)))
    d = HeatGeodesics(t.vertices, t.faces).distance(0)
    render_field(
        t.vertices,
        t.faces,
        d,
        OUT / "geodesic.png",
        field="geodesic distance",
        title="heat-method distance from one vertex of a torus",
        views=("iso", "top"),
        size=_small(SIZE, (600, 400)),
        signed=False,
    )


def flow():
    """A noisy ellipsoid after five implicit steps, through the command line."""
    s = meshes.icosphere(_small(4, 2))
    rng = np.random.default_rng(0)
    V = s.vertices * (1 + 0.03 * rng.standard_normal((s.n_vertices, 1)))
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "noisy_sphere.npz"
        np.savez(src, vertices=V * np.array([1.5, 1.0, 1.0]), faces=s.faces)
        flowed = Path(tmp) / "flowed.npz"
        run = [sys.executable, "-m", "meshcurv"]
        subprocess.run(
            run + ["flow", str(src), "--time-step", "0.002", "--steps", "5", "-o", str(flowed)],
            check=True,
        )
        subprocess.run(
            run
            + [
                "render",
                str(flowed),
                "-o",
                str(OUT / "flow.png"),
                "--field",
                "mean",
                "--views",
                "iso",
                "front",
                "--size",
                _small("1000x640", "600x400"),
                "--title",
                "noisy ellipsoid after 5 implicit flow steps: H",
            ],
            check=True,
        )


def multiscale_picture():
    """A bumpy sphere's H at a fine and a coarse flow time."""
    s = meshes.icosphere(_small(5, 3))
    z = s.vertices[:, 2]
    V = s.vertices * (1 + 0.01 * np.cos(20 * z))[:, None]
    ms = multiscale(V, s.faces, scales=[0, 10], kind="flow")
    both = np.concatenate([ms.mean[0], ms.mean[1]])
    V2 = np.concatenate([V - [1.3, 0, 0], V + [1.3, 0, 0]])
    F2 = np.concatenate([s.faces, s.faces + s.n_vertices])
    render_field(
        V2,
        F2,
        both,
        OUT / "multiscale.png",
        field="mean",
        title="bumpy sphere: H at flow time 0 (left) and 10 h^2 (right)",
        views=("front",),
        size=_small(SIZE, (600, 400)),
    )


def features():
    """Ridges on the ellipsoid (3, 2, 1), drawn over a shaded mesh."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.collections import PolyCollection
    from matplotlib.figure import Figure

    e = meshes.ellipsoid(_small(5, 3), axes=(3.0, 2.0, 1.0))
    V, F = e.vertices, e.faces
    c = meshcurv.compute_curvatures(V, F, estimator="quadric")
    lines = [ridges(V, F, c), valleys(V, F, c)]
    w, h = _small(SIZE, (600, 400))
    fig = Figure(figsize=(w / 100, h / 100), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_axes([0, 0, 1, 0.92])
    right, up, toward = camera("iso", "z")
    centre = 0.5 * (V.min(0) + V.max(0))
    tri = V[F] - centre
    xy = np.stack([tri @ right, tri @ up], -1)
    fn = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    fn /= np.linalg.norm(fn, axis=1, keepdims=True)
    order = np.argsort((tri @ toward).mean(1))
    grey = (0.35 + 0.6 * np.abs(fn @ toward))[:, None] * np.array([0.85, 0.8, 0.7])
    ax.add_collection(PolyCollection(xy[order], facecolors=grey[order], edgecolors="none"))
    for fl in lines:
        draw_feature_lines(ax, fl, right, up, toward, centre, color="crimson", linewidth=1.5)
    ax.set_xlim(xy[..., 0].min(), xy[..., 0].max())
    ax.set_ylim(xy[..., 1].min(), xy[..., 1].max())
    ax.set_aspect("equal")
    ax.set_axis_off()
    fig.suptitle("ridges of k1 on the ellipsoid (3, 2, 1): the principal planes")
    fig.savefig(OUT / "features.png", dpi=100, pil_kwargs={"optimize": True})


def segment():
    """Capsule regions by shape class."""
    cp = meshes.capsule(_small(64, 24))
    c = meshcurv.compute_curvatures(cp.vertices, cp.faces)
    s = by_shape_class(c, cp.faces, min_region=20)
    render_field(
        cp.vertices,
        cp.faces,
        s.labels.astype(float),
        OUT / "segment.png",
        field="region",
        title="capsule: two elliptic caps and one parabolic band",
        views=("front", "iso"),
        size=_small(SIZE, (600, 400)),
        signed=False,
    )


def shrink(path: Path) -> None:
    """Store the picture with a 96-colour palette (about a third of the size)."""
    from PIL import Image

    with Image.open(path) as im:
        small = im.convert("RGB").quantize(colors=96, method=Image.Quantize.MEDIANCUT)
    small.save(path, optimize=True)


def main(argv=None) -> None:
    """Draw every picture into ``--out`` (default docs/_static) and print their sizes."""
    global OUT, QUICK
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=OUT, help="folder of the PNG files")
    parser.add_argument("--quick", action="store_true", help="small meshes and pictures")
    args = parser.parse_args(argv)
    OUT, QUICK = args.out, args.quick
    OUT.mkdir(parents=True, exist_ok=True)
    for draw in (geodesic, flow, multiscale_picture, features, segment):
        draw()
    for name in NAMES:
        shrink(OUT / f"{name}.png")
    for name in NAMES:
        print(f"{name}.png", (OUT / f"{name}.png").stat().st_size // 1024, "kB")


if __name__ == "__main__":
    main()
