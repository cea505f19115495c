"""ASCII PLY rows with more values than the header declares (as MeshLab writes them)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import meshcurv
from meshcurv.io import MeshConversionWarning

pytest.importorskip("plyfile")

HEADER = """ply
format ascii 1.0
comment written with extra per-face values the header does not declare
element vertex 4
property float x
property float y
property float z
element face 2
property list uchar int vertex_indices
end_header
"""


def test_surplus_values_are_ignored_with_a_warning(tmp_path):
    # "could not read ... element 'face': row 0: expected end-of-line" once
    p = tmp_path / "meshlab.ply"
    p.write_text(HEADER + "0 0 0\n1 0 0\n1 1 0\n0 1 0 0.5\n3 0 1 2 7 7 7\n3 0 2 3 1.0 0.25\n")
    with pytest.warns(MeshConversionWarning, match="2 row.*'face'.*surplus") as caught:
        V, F = meshcurv.read_mesh(p)
    assert any("1 row(s) of element 'vertex'" in str(w.message) for w in caught)
    np.testing.assert_array_equal(V, [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    np.testing.assert_array_equal(F, [[0, 1, 2], [0, 2, 3]])


def test_rows_are_still_read_without_surplus(tmp_path):
    p = tmp_path / "plain.ply"
    p.write_text(HEADER + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        V, F = meshcurv.read_mesh(p)
    assert F.shape == (2, 3)


@pytest.mark.parametrize(
    "body, message",
    [
        ("0 0 0\n1 0 0\n1 1 0\n0 1 0 9\n3 0 1 2 5\n", "file ends after 1"),
        ("0 0 0\n1 0 0\n1 1 0\n0 1 0 9\n3 0 1 2 5\n4 0 2\n", "fewer values"),
    ],
)
def test_short_rows_and_cut_files_are_errors(tmp_path, body, message):
    p = tmp_path / "bad.ply"
    p.write_text(HEADER + body)
    with pytest.raises(ValueError, match=message):
        meshcurv.read_mesh(p)
