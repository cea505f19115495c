"""The package's imports go down its layers, and no module imports itself back.

Layers, lowest first (a module may import its own layer and the ones below):
``_jit, _validate, config`` -> ``io`` -> ``mesh`` -> ``stages`` -> ``estimators`` ->
``results, api, report`` -> ``reference`` -> the package's ``__init__`` -> ``applications`` ->
``render`` -> ``scale`` -> ``cli``. Every ``import`` counts, also those inside functions.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "meshcurv"

LAYERS = (
    ("meshcurv._jit", "meshcurv._validate", "meshcurv.config"),
    ("meshcurv.io",),
    ("meshcurv.mesh",),
    ("meshcurv.stages",),
    ("meshcurv.estimators",),
    ("meshcurv.results", "meshcurv.api", "meshcurv.report"),
    ("meshcurv.reference",),
    ("meshcurv", "meshcurv._aliases"),
    ("meshcurv.applications",),
    ("meshcurv.like",),
    ("meshcurv.render",),
    ("meshcurv.scale",),
    ("meshcurv.cli", "meshcurv.__main__"),
)


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def import_graph() -> dict[str, set[str]]:
    """Module -> the package's modules it imports (``from x import name`` counts ``x.name``
    when that is a module, else ``x``)."""
    paths = {module_name(p): p for p in PACKAGE.rglob("*.py")}
    graph = {}
    for name, path in paths.items():
        is_package = path.name == "__init__.py"
        deps = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = name.split(".") if is_package else name.split(".")[:-1]
                    base = base[: len(base) - node.level + 1]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                for alias in node.names:
                    full = f"{target}.{alias.name}"
                    deps.add(full if full in paths else target)
            elif isinstance(node, ast.Import):
                deps.update(alias.name for alias in node.names)
        graph[name] = {d for d in deps if d in paths and d != name}
    return graph


def layer(name: str) -> int:
    best, rank = -1, None
    for i, group in enumerate(LAYERS):
        for prefix in group:
            if (name == prefix or name.startswith(prefix + ".")) and len(prefix) > best:
                best, rank = len(prefix), i
    assert rank is not None, f"{name} is in no layer: add it to LAYERS"
    return rank


def test_every_import_goes_down_the_layers():
    graph = import_graph()
    upward = [
        f"{src} (layer {layer(src)}) imports {dst} (layer {layer(dst)})"
        for src, deps in sorted(graph.items())
        for dst in sorted(deps)
        if layer(dst) > layer(src)
    ]
    assert not upward, "\n".join(upward)


def test_no_import_cycle():
    graph = import_graph()
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node):
        state[node] = 1
        stack.append(node)
        for dep in sorted(graph[node]):
            if state.get(dep) == 1:
                cycle = stack[stack.index(dep) :] + [dep]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if dep not in state:
                visit(dep)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node)


def test_the_checks_see_an_upward_import_and_a_cycle(monkeypatch):
    """The two checks above fail on a graph that breaks their rule."""
    assert layer("meshcurv.stages.normals") > layer("meshcurv.mesh.adjacency")
    assert layer("meshcurv.cli.main") > layer("meshcurv.scale.batch")
    assert layer("meshcurv.estimators") > layer("meshcurv.stages.principal")
    bad = {"meshcurv.mesh.a": {"meshcurv.stages.b"}, "meshcurv.stages.b": {"meshcurv.mesh.a"}}
    monkeypatch.setitem(globals(), "import_graph", lambda: bad)
    with pytest.raises(AssertionError, match="imports meshcurv.stages.b"):
        test_every_import_goes_down_the_layers()
    with pytest.raises(pytest.fail.Exception, match="import cycle"):
        test_no_import_cycle()
