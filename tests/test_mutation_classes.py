"""Checks of the kinds a plausible one-line bug slips past: sizes pinned to their message,
defaults pinned in every mode that reads them, methods compared where they must differ."""

from __future__ import annotations

import inspect
import struct

import numpy as np
import pytest
import scipy.sparse

import meshcurv
from meshcurv.applications.flow import mean_curvature_flow
from meshcurv.applications.multiscale import multiscale
from meshcurv.reference.meshes import ellipsoid, torus


def test_ply_sizes_are_checked_over_all_elements_together(tmp_path):
    # each element alone fits in the bytes after the header; both together do not
    header = (
        b"ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty float x\n"
        b"property float y\nproperty float z\nelement face 10\n"
        b"property list uchar int vertex_indices\nend_header\n"
    )
    body = struct.pack("<30f", *range(30)) + b"\x03" * 5  # 120 + 5 bytes: faces need >= 10
    p = tmp_path / "short.ply"
    p.write_bytes(header + body)
    with pytest.raises(ValueError) as err:
        meshcurv.read_mesh(p)
    assert str(err.value) == (
        "short.ply: the header announces 10 faces, more than the 125 bytes after the header can "
        "hold (file cut off, or a wrong count in the header?)"
    )


def test_multiscale_flow_steps_default_is_pinned_for_the_flow_kind():
    assert inspect.signature(multiscale).parameters["flow_steps"].default == 4
    e = ellipsoid(2)
    default = multiscale(e.vertices, e.faces, (0.0, 2.0), kind="flow")
    four = multiscale(e.vertices, e.faces, (0.0, 2.0), kind="flow", flow_steps=4)
    two = multiscale(e.vertices, e.faces, (0.0, 2.0), kind="flow", flow_steps=2)
    np.testing.assert_array_equal(default.k1, four.k1)
    assert not np.array_equal(default.k1, two.k1)


def test_the_conformal_flow_keeps_the_initial_laplacian():
    # on a sphere the current and the initial Laplacian agree; on an ellipsoid they do not
    e = ellipsoid(2, axes=(2.0, 1.0, 0.7))
    tau = 0.05
    got = mean_curvature_flow(e.vertices, e.faces, tau, 2, method="conformal")
    implicit = mean_curvature_flow(e.vertices, e.faces, tau, 2, method="implicit")
    assert np.abs(got - implicit).max() > 1e-4
    L0 = meshcurv.cotangent_laplacian(e.vertices, e.faces)
    V = e.vertices
    for _ in range(2):  # (M - tau L0) V' = M V with the current mixed areas M
        M = scipy.sparse.diags(meshcurv.mixed_area(V, e.faces))
        V = scipy.sparse.linalg.spsolve((M - tau * L0).tocsc(), M @ V)
    np.testing.assert_allclose(got, V, rtol=1e-9, atol=1e-9)


def test_several_sources_on_different_components_each_get_zero():
    a, b = torus(16, 8), torus(12, 6)
    V = np.vstack([a.vertices, b.vertices + [20.0, 0.0, 0.0]])
    F = np.vstack([a.faces, b.faces + a.n_vertices])
    d = meshcurv.geodesic.distance(V, F, [0, 3, a.n_vertices + 5])
    assert d[0] == d[3] == d[a.n_vertices + 5] == 0.0
    assert np.all(np.isfinite(d))
