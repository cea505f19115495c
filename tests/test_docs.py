"""The documentation's examples run as written, and the script of its pictures runs.

Every ```python block of README.md and docs/*.md runs, page by page in the order of the page, in
one namespace per page (a block may use the names of the blocks before it) and in a fresh
temporary folder. ```bash and ```console blocks run there too, with ``bash -e`` (a leading
``$ `` prompt is removed), after the page's earlier blocks, with ``python`` and ``meshcurv`` on
the ``PATH`` meaning this interpreter and its ``python -m meshcurv``.

A block that uses ``if __name__ == "__main__":`` (Dask's worker processes import the main
module) runs as a script in a subprocess. HTML comments on the lines just before a fence
change how it runs:

``<!-- skip-snippet: reason -->``
    the block does not run (installation, the whole test suite, a cluster at an address);
``<!-- snippet-files: part.stl scans/a.stl -->``
    an example mesh (a torus) is written to each path before the block runs, for shell examples
    that read the user's files.

A page whose blocks take long (clusters, pictures, large meshes in plain Python) is marked
``slow``: the suite's plain-Python pass (``NUMBA_DISABLE_JIT=1 -m "not slow"``) leaves it out.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
SHELL = ("bash", "console", "sh", "shell")

#: pages whose examples take more than a few seconds (or start clusters): compiled pass only
SLOW_PAGES = {
    "README.md",
    "scaling.md",
    "pictures.md",
    "getting-started.md",
    "multiscale.md",
    "flow.md",
    "remesh.md",
    "shape-analysis.md",
}

#: pages whose examples another test runs
TESTED_ELSEWHERE = {
    "coming-from.md": "tests/like/test_like_docs.py",
    "cli.md": "tests/cli/test_cli_messages.py",  # every command line of it, from an empty folder
}

_FENCE = re.compile(r"^```(?P<lang>[\w{}-]*)[^\n]*\n(?P<code>.*?)^```[ \t]*$", re.M | re.S)
_MARKER = re.compile(r"<!--\s*(?P<kind>skip-snippet|snippet-files)\s*:?\s*(?P<arg>.*?)\s*-->")


@dataclass
class Snippet:
    page: Path
    line: int
    lang: str
    code: str
    skip: str | None = None
    files: list[str] = field(default_factory=list)

    @property
    def where(self) -> str:
        return f"{self.page.relative_to(ROOT)}:{self.line}"


def snippets(page: Path) -> list[Snippet]:
    """The python and shell blocks of a page, with the markers on the lines before each."""
    text = page.read_text(encoding="utf-8")
    found = []
    for m in _FENCE.finditer(text):
        lang = m.group("lang")
        if lang != "python" and lang not in SHELL:
            continue
        line = text.count("\n", 0, m.start()) + 1
        s = Snippet(page, line, lang, m.group("code"))
        before = text[: m.start()].rstrip("\n").split("\n")
        while before and before[-1].strip().startswith("<!--"):  # the comments just above
            marker = _MARKER.fullmatch(before.pop().strip())
            if marker and marker["kind"] == "skip-snippet":
                s.skip = marker["arg"]
            elif marker:
                s.files += marker["arg"].split()
        found.append(s)
    return found


ALL = {page.name: snippets(page) for page in PAGES}
RUNNABLE = [
    name
    for name, found in ALL.items()
    if any(s.skip is None for s in found) and name not in TESTED_ELSEWHERE
]


def write_example_mesh(path: Path) -> None:
    """A torus in the format of the suffix (ASCII STL and OBJ written here, others by meshcurv)."""
    import meshcurv
    from meshcurv.reference.meshes import torus

    t = torus(40, 20)
    V, F = t.vertices, t.faces
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".obj":
        lines = [f"v {x:.17g} {y:.17g} {z:.17g}" for x, y, z in V]
        lines += [f"f {a} {b} {c}" for a, b, c in F + 1]
        path.write_text("\n".join(lines) + "\n")
    elif path.suffix == ".stl":
        lines = ["solid torus"]
        for tri in V[F]:
            n = np.cross(tri[1] - tri[0], tri[2] - tri[0])
            lines += [f"facet normal {n[0]:.17g} {n[1]:.17g} {n[2]:.17g}", "outer loop"]
            lines += [f"vertex {x:.17g} {y:.17g} {z:.17g}" for x, y, z in tri]
            lines += ["endloop", "endfacet"]
        path.write_text("\n".join(lines + ["endsolid torus"]) + "\n")
    else:
        meshcurv.write_fields(path, V, F, {})


def shell_env(tmp_path: Path) -> dict[str, str]:
    """``python`` and ``meshcurv`` on the PATH: this interpreter, and its ``-m meshcurv``."""
    bin_dir = tmp_path / ".snippet-bin"
    bin_dir.mkdir(exist_ok=True)
    for name, args in (("python", ""), ("meshcurv", " -m meshcurv")):
        launcher = bin_dir / name  # a script, not a link: a venv's python finds its venv
        launcher.write_text(f'#!/bin/sh\nexec "{sys.executable}"{args} "$@"\n')
        launcher.chmod(0o755)
    env = dict(os.environ)
    env["PATH"] = f"{bin_dir}{os.pathsep}{env.get('PATH', '')}"
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    env["MPLBACKEND"] = "Agg"
    return env


def run_snippet(s: Snippet, namespace: dict, tmp_path: Path, env: dict[str, str]) -> None:
    for name in s.files:
        write_example_mesh(tmp_path / name)
    if s.lang in SHELL:
        code = "\n".join(line[2:] if line.startswith("$ ") else line for line in s.code.split("\n"))
        run = subprocess.run(
            ["bash", "-e", "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True
        )
        assert run.returncode == 0, f"{s.where} failed:\n{run.stdout}\n{run.stderr}"
    elif 'if __name__ == "__main__":' in s.code:
        script = tmp_path / f"snippet_{s.line}.py"
        script.write_text(s.code)
        run = subprocess.run(
            [sys.executable, script.name], cwd=tmp_path, env=env, capture_output=True, text=True
        )
        assert run.returncode == 0, f"{s.where} failed:\n{run.stdout}\n{run.stderr}"
    else:
        exec(compile(s.code, s.where, "exec"), namespace)


def test_collector_finds_the_examples():
    assert sum(len(found) for found in ALL.values()) >= 30
    assert {"README.md", "getting-started.md", "scaling.md", "teaching.md"} <= set(RUNNABLE)
    assert not (set(SLOW_PAGES) | set(TESTED_ELSEWHERE)) - set(ALL)
    for found in ALL.values():
        for s in found:
            assert s.skip is None or s.skip, f"{s.where}: skip-snippet needs a reason"


@pytest.mark.parametrize(
    "page",
    [
        pytest.param(name, marks=pytest.mark.slow) if name in SLOW_PAGES else name
        for name in RUNNABLE
    ],
)
def test_page_examples_run(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    env = shell_env(tmp_path)
    namespace = {"__name__": f"docs_{Path(page).stem}"}
    for s in ALL[page]:
        if s.skip is None:
            run_snippet(s, namespace, tmp_path, env)


@pytest.mark.slow
def test_extension_pictures_script(tmp_path):
    out = tmp_path / "pictures"
    run = subprocess.run(
        [
            sys.executable,
            str(ROOT / "docs" / "make_extension_pictures.py"),
            "--quick",
            "--out",
            out,
        ],
        cwd=tmp_path,
        env=shell_env(tmp_path),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    for name in ("geodesic", "flow", "multiscale", "features", "segment"):
        png = out / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
