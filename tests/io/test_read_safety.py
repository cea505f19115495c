"""Readers refuse what is not a mesh file before reading it, and bound what they decompress."""

from __future__ import annotations

import os
import zipfile

import numpy as np
import pytest

import meshcurv
from meshcurv import _validate
from meshcurv.io import read as read_module
from meshcurv.io.read import NPZ_MAX_COMPRESSION_RATIO
from meshcurv.reference.meshes import icosphere

pytestmark = pytest.mark.timeout(60)


@pytest.mark.parametrize("name", ["mesh.npz", "mesh.ply", "mesh.stl", "mesh.obj"])
def test_a_fifo_is_refused_without_blocking(tmp_path, name):
    # a FIFO named *.npz once blocked forever; other suffixes called it "empty (0 bytes)"
    fifo = tmp_path / name
    os.mkfifo(fifo)
    with pytest.raises(ValueError, match="named pipe"):
        meshcurv.read_mesh(fifo)


def test_a_character_device_is_refused():
    with pytest.raises(ValueError, match="character device"):
        meshcurv.read_mesh("/dev/urandom")


def _write_member(path, name, data, compress):
    with zipfile.ZipFile(path, "a", compression=compress) as z:
        with z.open(name, "w") as f:
            np.lib.format.write_array(f, data, allow_pickle=False)


def test_a_zip_bomb_is_refused_before_it_is_decompressed(tmp_path):
    s = icosphere(1)
    bomb = tmp_path / "bomb.npz"
    _write_member(bomb, "faces.npy", s.faces, zipfile.ZIP_DEFLATED)
    _write_member(bomb, "vertices.npy", np.zeros((300_000, 3)), zipfile.ZIP_DEFLATED)
    with zipfile.ZipFile(bomb) as z:
        info = z.getinfo("vertices.npy")
    assert info.file_size > NPZ_MAX_COMPRESSION_RATIO * info.compress_size  # the case itself
    with pytest.raises(ValueError, match="would expand"):
        meshcurv.read_mesh(bomb)


def test_compressed_mesh_arrays_are_read(tmp_path):
    s = icosphere(3)
    p = tmp_path / "ok.npz"
    np.savez_compressed(p, vertices=s.vertices, faces=s.faces)
    V, F = meshcurv.read_mesh(p)
    np.testing.assert_array_equal(F, s.faces)


def test_an_archive_larger_than_memory_is_refused(tmp_path, monkeypatch):
    s = icosphere(2)
    p = tmp_path / "big.npz"
    np.savez(p, vertices=s.vertices, faces=s.faces)
    monkeypatch.setattr(_validate, "available_memory", lambda: 1000)
    with pytest.raises(MemoryError, match="GiB of memory available"):
        read_module.check_npz_members(p)
    monkeypatch.setattr(_validate, "available_memory", lambda: 10**12)
    read_module.check_npz_members(p)  # fits: no error


def test_available_memory_is_a_positive_count():
    free = _validate.available_memory()
    assert free is None or free > 0
