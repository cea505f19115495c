"""Sphinx configuration of the meshcurv documentation."""

import os
import re
import sys

sys.path.insert(0, os.path.abspath(".."))
# Import the kernels as the plain Python functions they are compiled from: autodoc then sees
# every kernel (a parallel kernel is otherwise a ParallelKernel object, not a function) with
# its own signature, and the build compiles nothing.
os.environ["NUMBA_DISABLE_JIT"] = "1"

project = "meshcurv"
author = "meshcurv developers"
copyright = "2026, meshcurv developers"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
myst_heading_anchors = 3

napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False
napoleon_use_ivar = True
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autosummary_generate = False
suppress_warnings = ["myst.header"]
nitpicky = True

html_theme = "alabaster"
html_static_path = ["_static"]
html_title = "meshcurv"

# Every cross-reference must resolve (sphinx -W). Parameter types of the numpydoc sections
# ("(n, 3) float64", "array_like of int", "optional", "default 0", ...) are turned into
# references by napoleon; the words of that vocabulary, and the classes of numpy, scipy and
# the optional libraries (no intersphinx: the build reads no network), are not documented here
# and are ignored. Names of meshcurv are never ignored.
napoleon_preprocess_types = False
nitpick_ignore_regex = [
    # numpy, scipy, the optional libraries and the standard library
    (
        r"py:(class|exc|data|func|obj)",
        r"(numpy|np|scipy|distributed|dask|zarr|pyvista|trimesh|meshio|matplotlib|plotly|igl|"
        r"vtk|tqdm|argparse|collections|os|pathlib|typing|io|concurrent|multiprocessing|"
        r"subprocess|threading|types)(\..*)?",
    ),
    # dtypes, containers and other words of numpydoc types
    (
        r"py:class",
        r"array_like|array|ndarray|float64|float32|int64|int32|int8|uint8|uint16|uint32|"
        r"optional|sequence|iterable|mapping|callable|path-like|text|code|Number|"
        r"(bool|int|float) (array_like|ndarray)|(str|int) to (array|str)|dict \{type: array\}|"
        r"hex colour|matplotlib (colour|Axes)|meshio CellBlock|scipy\.sparse matrix",
    ),
    (r"py:class", r"default( .*)?"),  # "default 0", 'default "angle"'
    (r"py:class", r"\{?\s*\"[^\"]*\"\s*\}?"),  # literal choices: {"angle", "uniform"}
    (r"py:class", r"\{?[0-9.]+\}?"),  # numbers: shapes (n, 3), choices {2, 4}
    # sizes in shapes: (n, 3), (3 m,), (nnz,), (n + 1,), (H // ss, W // ss, 4)
    (r"py:class", r"[A-Za-z]|[a-z]_[a-z]|nnz|[0-9] [a-z]|[a-z]+ \+ [a-z0-9]+|[A-Z] // ss|\."),
    # arrays described in words: "indptr, indices : CSR vertex -> faces."
    (
        r"py:class",
        r"CSR .*|the matrix's sparsity pattern|one-ring CSR and the edge id|faces per edge\.|"
        r"each entry\.|a mesh object|integer vertex indices|patches|pairs|same kinds",
    ),
]


def _no_inline_attribute_type(app, what, name, obj, options, lines):
    """Give a constant's first sentence back its text.

    napoleon reads the first line of an attribute's or a property's docstring, ``"Flags after
    which ...: ..."``, as ``type: description`` and makes the words before the colon a type (a
    cross-reference); meshcurv's constants and properties start with sentences, so the split is
    undone.
    """
    if what not in ("attribute", "data", "property") or not lines:
        return
    if not lines[-1].startswith(":type: "):
        return
    words = lines.pop()[len(":type: ") :]
    while lines and not lines[-1].strip():
        lines.pop()
    first = next((i for i, line in enumerate(lines) if line.strip()), None)
    if first is None:
        lines.append(words)
    else:
        lines[first] = f"{words}: {lines[first].lstrip()}"


#: words of numpydoc types that would match attributes of meshcurv by their name alone
_TYPE_WORDS = {"path": "path-like"}


def _type_words(app, what, name, obj, options, lines):
    """``napoleon_type_aliases`` for types napoleon leaves as written (no preprocessing)."""
    for i, line in enumerate(lines):
        m = re.match(r"(\s*:(?:type [^:]*|rtype):\s*)(.*)", line)
        if m:
            words = re.split(r"([^\w-]+)", m.group(2))
            lines[i] = m.group(1) + "".join(_TYPE_WORDS.get(w, w) for w in words)


def _module_sections_as_rubrics(app, what, name, obj, options, lines):
    """Give the titled parts of a module docstring (``Fallback``, ``Degenerate faces``) as rubrics.

    A module docstring is rendered on its API page and again, on "How it works", with
    ``:no-index:``; as sections its titles would be two labels of the same name.
    """
    if what != "module":
        return
    for i in range(len(lines) - 1):
        title, rule = lines[i].strip(), lines[i + 1].strip()
        if (
            title
            and re.fullmatch(r"([-=~^])\1{2,}", rule)
            and len(rule) >= len(title)
            and (i == 0 or not lines[i - 1].strip())
        ):
            lines[i], lines[i + 1] = f".. rubric:: {title}", ""


def setup(app):
    """Run the hook above after napoleon (priority 500)."""
    app.connect("autodoc-process-docstring", _no_inline_attribute_type, priority=600)
    app.connect("autodoc-process-docstring", _type_words, priority=600)
    app.connect("autodoc-process-docstring", _module_sections_as_rubrics, priority=600)
