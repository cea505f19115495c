"""An interactive view in one self-contained HTML file: rotate, zoom, hover, choose the field.

The file embeds plotly.js from the plotly Python package (the optional ``html`` extra), the mesh
and every drawable field of the result, so it opens offline in any browser and can be mailed or
archived as it is. A selector switches the field; hovering shows the vertex id (its index in the
input mesh) and the values of every field there. The colours are those of the PNG
(:mod:`meshcurv.render.style`): the same maps, limits, undefined and excluded greys and category
colours, computed here in Python and stored per vertex. ``dir1``/``dir2`` add ticks along the
direction on a sample of vertices, coloured by ``k1``/``k2``.

Face budget: above ``max_faces`` faces the mesh is decimated by vertex clustering
(:func:`meshcurv.render.view.cluster_decimate`); every drawn vertex is an original vertex with
its own id and values. The page says so.
"""

from __future__ import annotations

import base64
import dataclasses
import html as _html
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from .._validate import check_mesh
from ..io import MissingDependencyError, atomic_path
from . import style as _style
from .view import camera, choose_up, closed_outward, cluster_decimate

__all__ = ["DEFAULT_HTML_FACES", "render_html"]

#: Default face budget of the HTML view (WebGL draws this many easily; the file stays < 30 MB).
DEFAULT_HTML_FACES = 200_000
_MAX_TICKS = 4000


def plotly_js() -> str:
    """The plotly.js source (:class:`~meshcurv.io.MissingDependencyError` without plotly)."""
    try:
        import plotly  # noqa: F401
        from plotly.offline import get_plotlyjs
    except ImportError:
        raise MissingDependencyError(
            "the HTML view needs the optional package plotly: pip install 'meshcurv[html]'"
        ) from None
    return get_plotlyjs()


def _b64(array: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(array).tobytes()).decode("ascii")


def _ticks(V: np.ndarray, style, faces: np.ndarray) -> dict | None:
    """Tick segments along the style's directions at a fixed-seed sample of usable vertices."""
    ok = np.nonzero(style.status == _style.VALUE)[0]
    if ok.size == 0:
        return None
    rng = np.random.default_rng(0)
    chosen = np.sort(rng.permutation(ok)[:_MAX_TICKS])
    area = (
        0.5
        * np.linalg.norm(
            np.cross(V[faces[:, 1]] - V[faces[:, 0]], V[faces[:, 2]] - V[faces[:, 0]]), axis=1
        ).sum()
    )
    half = 0.35 * np.sqrt(area / chosen.size)
    d = style.directions[chosen]
    p = V[chosen]
    seg = np.full((chosen.size, 3, 3), np.nan)
    seg[:, 0] = p - half * d
    seg[:, 1] = p + half * d
    values = np.repeat(style.values[chosen], 3)
    return {
        "xyz": _b64(seg.reshape(-1, 3).astype(np.float32)),
        "values": _b64(values.astype(np.float32)),
    }


def _field_payload(style, keep: np.ndarray, V: np.ndarray, faces: np.ndarray) -> dict:
    sub_values = style.values[keep]
    sub_status = style.status[keep]
    sub = dataclasses.replace(
        style,
        values=sub_values,
        status=sub_status,
        directions=None if style.directions is None else style.directions[keep],
    )
    rgb = np.round(255 * np.clip(sub.vertex_rgb(), 0, 1)).astype(np.uint8)
    out: dict[str, Any] = {
        "name": style.name,
        "label": style.label,
        "kind": style.kind,
        "colours": _b64(rgb),
        "values": _b64(sub_values.astype(np.float32)),
        "status": _b64(sub_status.astype(np.uint8)),
        "legend": [list(x) for x in style.legend],
        "notes": list(style.notes),
    }
    if style.kind == "categorical":
        out["categories"] = [[float(c), n, col, cnt] for c, n, col, cnt in style.categories]
    else:
        out["lo"], out["hi"] = float(style.lo), float(style.hi)
        out["limit_text"] = style.limit_text
        out["anchors"] = list(style.cmap.anchors)
    if style.kind == "directions":
        out["ticks"] = _ticks(V, sub, faces)
        out["tick_label"] = {"dir1": "k1", "dir2": "k2"}.get(style.name, "value")
    return out


def script_json(data) -> str:
    r"""``data`` as JSON that is safe inside ``<script>``: no ``<``, ``>`` or ``&`` unescaped.

    In a script element ``<!--``, ``<script`` and ``</script`` change how the page is parsed
    (a title holding ``<!--<script>`` left the page blank); ``\u003c`` and its kin are the
    same characters to JSON.

    >>> script_json({"title": "<!--<script>"})
    '{"title":"\\u003c!--\\u003cscript\\u003e"}'
    """
    return (
        json.dumps(data, separators=(",", ":"))
        .replace("<", "\\u003c")
        .replace(">", "\\u003e")
        .replace("&", "\\u0026")
    )


#: Distance of the camera from the centre of the scene box, in box diagonals.
EYE_DISTANCE = 1.25


def render_html(
    vertices: Any,
    faces: Any,
    curvatures: Any,
    path: str | os.PathLike,
    *,
    field: str = "mean",
    fields: list[str] | None = None,
    title: str | None = None,
    up: str = "auto",
    up_fallback: str = "z",
    max_faces: int = DEFAULT_HTML_FACES,
    clip: float = 2.0,
) -> Path:
    """Write one self-contained HTML file with an interactive 3-D view of the fields of a result.

    Parameters
    ----------
    vertices, faces : array_like
        The mesh the result was computed on.
    curvatures : meshcurv.Curvatures
    path : str or path-like
        Output ``.html`` file. Written atomically.
    field : str
        The field shown first.
    fields : list of str, optional
        Fields offered by the selector (default: every drawable field of the result).
    title : str, optional
        Heading of the page.
    up : {"auto", "x", "y", "z"}
        The vertical axis of the view (see :mod:`meshcurv.render.view`).
    up_fallback : {"x", "y", "z"}
        The axis ``"auto"`` keeps when the mesh has no flat base.
    max_faces : int
        Face budget: above it the mesh is decimated by vertex clustering (stated on the page).
    clip : float
        Percent of usable values cut at each end for the colour limits.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ValueError
        for an unknown field, ``max_faces < 1`` or a bad ``clip``/``up``.
    MissingDependencyError
        if plotly is not installed.
    """
    V, F = check_mesh(vertices, faces)
    if not 0 <= clip < 50:
        raise ValueError(f"clip must be a percentage in [0, 50); got {clip}")
    if int(max_faces) < 1:
        raise ValueError(f"max_faces must be at least 1; got {max_faces}")
    drawable = _style.drawable_fields(curvatures)
    names = list(drawable if fields is None else fields)
    if field not in names:
        names.insert(0, field)
    names.insert(0, names.pop(names.index(field)))  # the first field is shown first
    styles = [_style.curvature_style(curvatures, name, clip=clip) for name in names]
    if styles[0].values.shape[0] != V.shape[0]:
        raise ValueError(
            f"curvatures has {styles[0].values.shape[0]} vertices but the mesh has {V.shape[0]}"
        )
    plotly_source = plotly_js()
    up_axis, up_reason = choose_up(V, F, up, up_fallback)
    cull, topology = closed_outward(V, F)
    keep, sub_faces, cell = cluster_decimate(V, F, int(max_faces))
    Vk = V[keep]
    notes = [f"up axis {up_axis} ({up_reason})"]
    if cell > 0:
        notes.append(
            f"drawn: {len(sub_faces):,} of {len(F):,} faces, decimated by vertex clustering "
            f"(grid cell {cell:.3g}) to stay within {int(max_faces):,} faces; each drawn vertex "
            "is an original vertex with its own id and values, the others are not drawn"
        )
    if not cull:
        notes.append(f"{topology} surface: both sides of a face look alike in this view")
    centre = 0.5 * (Vk.min(axis=0) + Vk.max(axis=0))
    # The scene box in proportion to the mesh, its longest side 1, and the eye at 1.25 times
    # the box's diagonal: the whole mesh in the frame, filling most of it, whatever its shape
    # (plotly's "data" mode sizes the box by the geometric mean of the sides, which puts the
    # ends of a long mesh outside the frame and leaves a round one small).
    extent = np.ptp(Vk, axis=0) if Vk.shape[0] else np.ones(3)
    longest = float(extent.max())
    aspect = np.maximum(extent / longest, 1e-3) if 0.0 < longest < np.inf else np.ones(3)
    eye = camera("iso", up_axis)[2] * (EYE_DISTANCE * float(np.linalg.norm(aspect)))
    data = {
        "title": title or f"{V.shape[0]:,} vertices, {F.shape[0]:,} faces",
        "positions": _b64((Vk - centre).astype(np.float32)),
        "faces": _b64(sub_faces.astype(np.uint32)),
        "ids": _b64(keep.astype(np.uint32)),
        "up": {k: float(v) for k, v in zip("xyz", np.eye(3)["xyz".index(up_axis)], strict=True)},
        "eye": {k: float(v) for k, v in zip("xyz", eye, strict=True)},
        "aspect": {k: float(v) for k, v in zip("xyz", aspect, strict=True)},
        "colours": {
            "undefined": _style.rgb_to_hex(_style.UNDEFINED_RGB),
            "excluded": _style.rgb_to_hex(_style.EXCLUDED_RGB),
        },  # fmt: skip
        "notes": notes,
        "fields": [_field_payload(s, keep, Vk, sub_faces) for s in styles],
    }
    payload = script_json(data)
    options = "\n".join(
        f'<option value="{i}"{" selected" if i == 0 else ""}>{_html.escape(s.name)} — '
        f"{_html.escape(s.label)}</option>"
        for i, s in enumerate(styles)
    )
    head, rest = _PAGE.split("@PLOTLY@")
    middle, tail = rest.split("@DATA@")
    title_html = _html.escape(data["title"])
    head = head.replace("@TITLE@", title_html)
    middle = middle.replace("@TITLE@", title_html).replace("@OPTIONS@", options)
    tail = tail.replace("@VIEWER@", _VIEWER_JS)
    path = Path(path)
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            for part in (head, plotly_source, middle, payload, tail):
                fh.write(part)
    return path


_PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="generator" content="meshcurv">
<title>meshcurv: @TITLE@</title>
<script type="text/javascript">@PLOTLY@</script>
<style>
body { font-family: system-ui, sans-serif; margin: 0; color: #222; }
#bar { padding: 6px 12px; display: flex; gap: 16px; align-items: center; flex-wrap: wrap; }
#plot { width: 100%; height: 72vh; }
#legend { padding: 4px 12px; font-size: 13px; }
#legend .ramp { height: 14px; width: 420px; border: 1px solid #888; display: inline-block;
  vertical-align: middle; }
#legend .sw { display: inline-block; width: 14px; height: 14px; border: 1px solid #666;
  vertical-align: middle; margin: 0 4px 0 12px; }
#notes { padding: 0 12px 8px; font-size: 12px; color: #555; }
#info { font-size: 12px; color: #333; white-space: pre; font-family: monospace; }
</style></head>
<body>
<div id="bar"><strong>meshcurv: @TITLE@</strong>
<label>field <select id="field">
@OPTIONS@
</select></label></div>
<div id="plot"></div>
<div id="legend"></div>
<div id="notes"></div>
<script type="application/json" id="meshcurv-data">@DATA@</script>
<script type="text/javascript">@VIEWER@</script>
</body></html>
"""

_VIEWER_JS = r"""
(function () {
  const D = JSON.parse(document.getElementById("meshcurv-data").textContent);
  function decode(s, T) {
    const bin = atob(s), u = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) u[i] = bin.charCodeAt(i);
    return new T(u.buffer);
  }
  const P = decode(D.positions, Float32Array), FC = decode(D.faces, Uint32Array);
  const ids = decode(D.ids, Uint32Array), n = ids.length, m = FC.length / 3;
  const x = new Array(n), y = new Array(n), z = new Array(n);
  for (let v = 0; v < n; v++) { x[v] = P[3 * v]; y[v] = P[3 * v + 1]; z[v] = P[3 * v + 2]; }
  const fi = new Array(m), fj = new Array(m), fk = new Array(m);
  for (let f = 0; f < m; f++) { fi[f] = FC[3 * f]; fj[f] = FC[3 * f + 1]; fk[f] = FC[3 * f + 2]; }
  const fields = D.fields.map(function (f) {
    return Object.assign({}, f, {
      rgb: decode(f.colours, Uint8Array), vals: decode(f.values, Float32Array),
      st: decode(f.status, Uint8Array)
    });
  });
  function fmt(f, v) {
    const val = f.vals[v];
    let s;
    if (f.kind === "categorical") {
      const c = f.categories.find(function (c) { return c[0] === val; });
      s = c ? c[1] : String(val);
    } else s = Number.isFinite(val) ? val.toPrecision(4) : "NaN";
    if (f.st[v] === 1) s += " (undefined)";
    if (f.st[v] === 2) s += " (boundary/flagged: not in the limits)";
    return s;
  }
  const text = new Array(n);
  for (let v = 0; v < n; v++) {
    const lines = ["vertex " + ids[v]];
    for (const f of fields) lines.push(f.name + " = " + fmt(f, v));
    text[v] = lines.join("<br>");
  }
  function vertexColours(f) {
    const out = new Array(n);
    for (let v = 0; v < n; v++)
      out[v] = "rgb(" + f.rgb[3 * v] + "," + f.rgb[3 * v + 1] + "," + f.rgb[3 * v + 2] + ")";
    return out;
  }
  function scale(anchors) {
    return anchors.map(function (c, i) { return [i / (anchors.length - 1), c]; });
  }
  function tickTrace(f) {
    const t = { type: "scatter3d", mode: "lines", x: [], y: [], z: [], hoverinfo: "skip",
                showlegend: false, visible: false, line: { width: 4 } };
    if (f && f.ticks) {
      const p = decode(f.ticks.xyz, Float32Array), val = decode(f.ticks.values, Float32Array);
      const k = val.length;
      t.x = new Array(k); t.y = new Array(k); t.z = new Array(k);
      for (let i = 0; i < k; i++) {
        t.x[i] = Number.isNaN(p[3 * i]) ? null : p[3 * i];
        t.y[i] = Number.isNaN(p[3 * i + 1]) ? null : p[3 * i + 1];
        t.z[i] = Number.isNaN(p[3 * i + 2]) ? null : p[3 * i + 2];
      }
      t.line = { width: 4, color: Array.from(val), colorscale: scale(f.anchors),
                 cmin: f.lo, cmax: f.hi };
      t.visible = true;
    }
    return t;
  }
  const esc = function (s) {
    return String(s).replace(/[&<>"]/g, function (c) {
      return { "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c];
    });
  };
  function legend(f) {
    let h = "";
    if (f.kind === "categorical") {
      h += "<b>" + esc(f.label) + "</b>";
      for (const c of f.categories)
        h += '<span class="sw" style="background:' + c[2] + '"></span>' + esc(c[1]) +
             " (" + c[3] + ")";
    } else {
      const label = f.kind === "directions" ? f.tick_label + " (tick colour)" : f.label;
      h += "<b>" + esc(label) + "</b> " + f.lo.toPrecision(3) + ' <span class="ramp" ' +
           'style="background:linear-gradient(to right,' + f.anchors.join(",") + ')"></span> ' +
           f.hi.toPrecision(3) + " &nbsp;(" + esc(f.limit_text) + ")";
    }
    for (const e of f.legend)
      h += '<span class="sw" style="background:' + e[0] + '"></span>' + esc(e[1]);
    document.getElementById("legend").innerHTML = h;
    document.getElementById("notes").innerHTML =
      D.notes.concat(f.notes).map(esc).join("<br>");
  }
  const first = fields[0];
  const mesh = {
    type: "mesh3d", x: x, y: y, z: z, i: fi, j: fj, k: fk, vertexcolor: vertexColours(first),
    text: text, hovertemplate: "%{text}<extra></extra>", flatshading: false,
    lighting: { ambient: 0.55, diffuse: 0.6, specular: 0.05, roughness: 0.9, fresnel: 0.05 },
    lightposition: { x: 1e5, y: 1e5, z: 1e5 }
  };
  const axis = { showbackground: false, showgrid: false, zeroline: false, showticklabels: false,
                 title: { text: "" } };
  const layout = {
    margin: { l: 0, r: 0, t: 0, b: 0 },
    scene: { aspectmode: "manual", aspectratio: D.aspect, xaxis: axis, yaxis: axis, zaxis: axis,
             camera: { up: D.up, eye: D.eye } },
    uirevision: "keep"
  };
  Plotly.newPlot("plot", [mesh, tickTrace(first)], layout,
                 { responsive: true, displaylogo: false });
  legend(first);
  document.getElementById("field").addEventListener("change", function (e) {
    const f = fields[Number(e.target.value)];
    Plotly.restyle("plot", { vertexcolor: [vertexColours(f)] }, [0]);
    Plotly.deleteTraces("plot", 1);
    Plotly.addTraces("plot", tickTrace(f));
    legend(f);
  });
})();
"""
