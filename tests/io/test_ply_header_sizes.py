"""The size check of PLY headers at its edge: a body of exactly the announced size is whole."""

from __future__ import annotations

import numpy as np
import pytest

from meshcurv.io.ply import read_header

HEADER = (
    "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
    "property float y\nproperty float z\nend_header\n"
)


def test_a_body_of_exactly_the_announced_size_is_accepted(tmp_path):
    path = tmp_path / "points.ply"
    path.write_bytes(HEADER.encode() + np.zeros(9, "<f4").tobytes())  # 36 bytes: 3 vertices
    header = read_header(path)
    assert header.element("vertex").count == 3


def test_one_byte_short_is_refused(tmp_path):
    path = tmp_path / "points.ply"
    path.write_bytes(HEADER.encode() + np.zeros(9, "<f4").tobytes()[:-1])
    with pytest.raises(ValueError, match="announces 3 vertices but the file ends after 2"):
        read_header(path)
