"""The reader corpus: one small file per layout that real files use, with the mesh it must give.

The files in tests/data/corpus/ are written by tests/data/corpus/make_corpus.py, which also
writes cases.json (expected vertices and faces, or the error a file must raise).
"""

from __future__ import annotations

import json
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from meshcurv.io import MeshConversionWarning, read_mesh, read_mesh_info

pytest.importorskip("meshio")
pytest.importorskip("plyfile")

CORPUS = Path(__file__).parents[1] / "data" / "corpus"
CASES = json.loads((CORPUS / "cases.json").read_text())


@pytest.mark.timeout(20)
@pytest.mark.parametrize("name", sorted(CASES))
def test_corpus_file(name):
    want = CASES[name]
    path = CORPUS / name
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshConversionWarning)
        if "error" in want:
            with pytest.raises(ValueError) as info:
                read_mesh(path)
            assert re.search(want["error"], str(info.value)), str(info.value)
            assert "\n" not in str(info.value)
            return
        V, F, info = read_mesh_info(path)
    np.testing.assert_array_equal(V, np.array(want["vertices"], dtype=float))
    np.testing.assert_array_equal(F, np.array(want["faces"], dtype=np.int64))
    assert V.dtype == np.float64 and F.dtype == np.int64
    assert info.n_vertices == info.n_file_vertices == len(want["vertices"])
    assert info.n_faces == len(want["faces"])


@pytest.mark.parametrize("name", sorted(n for n in CASES if n.endswith((".obj", ".off"))))
def test_line_by_line_path_gives_the_same_mesh_and_errors(name, monkeypatch):
    """OBJ and OFF records are parsed in bulk; anything unusual goes line by line. Both agree."""
    import meshcurv.io.obj as obj
    import meshcurv.io.off as off

    monkeypatch.setattr(obj, "parse_rows", lambda *a, **k: None)
    monkeypatch.setattr(off, "parse_rows", lambda *a, **k: None)
    test_corpus_file(name)


def test_corpus_is_what_the_script_writes(tmp_path, monkeypatch):
    """The committed files are exactly what make_corpus.py produces."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_corpus", CORPUS / "make_corpus.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    monkeypatch.setattr(module, "HERE", tmp_path)
    module.CASES.clear()
    module.main()
    for name in CASES:
        assert (tmp_path / name).read_bytes() == (CORPUS / name).read_bytes(), name
    assert json.loads((tmp_path / "cases.json").read_text()) == CASES


def test_every_reader_is_named(tmp_path):
    readers = {}
    for name in CASES:
        if "error" in CASES[name]:
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MeshConversionWarning)
            readers[Path(name).suffix] = read_mesh_info(CORPUS / name)[2].reader
            readers[name] = readers[Path(name).suffix]
    assert readers[".obj"] == "meshcurv obj reader"
    assert readers[".off"] == "meshcurv off reader"
    assert readers[".ply"].startswith("plyfile")
    assert readers["stl_ascii.stl"] == "meshcurv ascii stl reader"
    assert readers["stl_binary.stl"] == "meshcurv binary stl reader"
    assert readers["stl_binary_solid_header.stl"] == "meshcurv binary stl reader"
    assert readers[".npz"] == "numpy"
