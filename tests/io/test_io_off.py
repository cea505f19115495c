"""meshcurv.io.off: every malformed OFF file is one ValueError naming the file, line and fix."""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest

from meshcurv import read_mesh
from meshcurv.io import MeshConversionWarning

V3 = b"0 0 0\n1 0 0\n0 1 0\n"

CASES = {
    "NUL bytes": (b"OFF\n3 1 0\n\0\0\0", "m.off is not an OFF text file (it contains NUL bytes)"),
    "only a comment": (b"# nothing here\n\n", "m.off is empty (no OFF header)"),
    "4-D": (b"4OFF\n3 1 0\n", "m.off: 4OFF (4-D or n-D positions) is not supported"),
    "n-D": (b"nOFF\n3\n3 1 0\n", "m.off: nOFF (4-D or n-D positions) is not supported"),
    "binary": (
        b"OFF BINARY\n",
        "m.off: binary OFF is not supported; save it as text OFF, PLY or OBJ",
    ),
    "keyword only": (
        b"OFF\n",
        "m.off: the header ends after the OFF keyword: the counts line 'n_vertices n_faces "
        "n_edges' is missing (file cut off?)",
    ),
    "one count": (
        b"OFF\n3\n",
        "m.off line 2: expected the counts 'n_vertices n_faces [n_edges]' after the OFF "
        "keyword, got '3'",
    ),
    "negative count": (
        b"OFF\n-1 1 0\n",
        "m.off line 2: expected the counts 'n_vertices n_faces [n_edges]' after the OFF "
        "keyword, got '-1 1 0'",
    ),
    "no vertices": (b"OFF\n0 0 0\n", "m.off has no vertices (the header announces 0)"),
    "no faces": (
        b"OFF\n3 0 0\n" + V3,
        "m.off has 3 vertices but no faces (the header announces 0)",
    ),
    "vertex lines cut off": (
        b"OFF\n3 1 0\n0 0 0\n",
        "m.off: the header announces 3 vertices but the file has only 1 vertex lines",
    ),
    "face lines cut off": (
        b"OFF\n3 2 0\n" + V3 + b"3 0 1 2\n",
        "m.off: the header announces 2 faces but the file has only 1 face lines",
    ),
    "a face of two corners": (
        b"OFF\n3 2 0\n" + V3 + b"3 0 1 2\n2 0 1\n",
        "m.off line 7: a face needs 'n i_1 .. i_n' with n >= 3, got '2 0 1'",
    ),
    "a vertex of two coordinates": (
        b"OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n",
        "m.off line 4: expected a vertex 'x y z', got '1 0'",
    ),
    "a vertex that is not a number": (
        b"OFF\n3 1 0\n# a comment line is still counted\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n",
        "m.off line 5: expected a vertex 'x y z', got '1 x 0'",
    ),
    "a face index that is a word": (
        b"OFF\n3 1 0\n" + V3 + b"3 0 1 x\n",
        "m.off line 6: expected a face 'n i_1 .. i_n' of integers, got '3 0 1 x'",
    ),
    "a face index beyond 64 bits": (
        b"OFF\n3 1 0\n" + V3 + b"3 0 1 99999999999999999999\n",
        "m.off line 6: expected a face 'n i_1 .. i_n' of integers, got '3 0 1 9999",
    ),
    "an index outside the vertices": (
        b"OFF\n3 2 0\n" + V3 + b"3 0 1 2\n3 0 1 5\n",
        "m.off line 7: vertex index 5 outside [0, 2] (OFF indices are 0-based)",
    ),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_malformed_off_files_are_one_clear_error(tmp_path, name):
    data, message = CASES[name]
    path = tmp_path / "m.off"
    path.write_bytes(data)
    with pytest.raises(ValueError, match="^" + re.escape(message)):
        read_mesh(path)


def test_counts_on_the_keyword_line_and_faces_of_mixed_sizes(tmp_path):
    path = tmp_path / "m.off"
    path.write_bytes(b"OFF 4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n4 0 1 3 2\n")
    with pytest.warns(MeshConversionWarning, match="triangulated 1 quad"):
        V, F = read_mesh(path)
    np.testing.assert_array_equal(V, [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]])
    np.testing.assert_array_equal(F, [[0, 1, 2], [0, 1, 3], [0, 3, 2]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        path.write_bytes(b"OFF\r\n3 1 0\r\n" + V3.replace(b"\n", b"\r\n") + b"3 2 1 0\r\n")
        V, F = read_mesh(path)  # Windows line ends
    np.testing.assert_array_equal(F, [[2, 1, 0]])
