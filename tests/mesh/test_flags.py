"""flags.usable: which bits make values untrustworthy and which only inform."""

import numpy as np
import pytest

import meshcurv
from meshcurv.mesh import flags as fl


def test_every_flag_is_either_informational_or_unusable():
    every = sum(fl.FLAG_NAMES)
    assert fl.INFORMATIONAL_FLAGS & fl.UNUSABLE_FLAGS == 0
    assert fl.INFORMATIONAL_FLAGS | fl.UNUSABLE_FLAGS == every
    assert fl.NAN_FLAGS & fl.INFORMATIONAL_FLAGS == 0


@pytest.mark.parametrize("bit", list(fl.FLAG_NAMES))
def test_usable_bit_by_bit(bit):
    flags = np.array([0, bit, bit | fl.DUPLICATE_FACE], dtype=fl.FLAG_DTYPE)
    expected = bool(bit & fl.INFORMATIONAL_FLAGS)
    assert fl.usable(flags).tolist() == [True, expected, expected]
    assert fl.usable(flags, allow=bit).tolist() == [True, True, True]


def test_unknown_bits_are_unusable_and_bad_arguments_are_refused():
    assert fl.usable([1 << 15, 1 << 10]).tolist() == [False, False]
    assert fl.usable(np.uint16(0)) and not fl.usable(np.uint16(fl.BOUNDARY))
    with pytest.raises(TypeError, match="integer array"):
        fl.usable(np.array([0.0, 1.0]))
    with pytest.raises(TypeError, match="allow must be an int"):
        fl.usable([0], allow=True)
    with pytest.raises(TypeError, match="allow must be an int"):
        fl.usable([0], allow="BOUNDARY")


def test_usable_vertices_have_finite_values():
    from meshcurv.reference import meshes

    m = meshes.height_field("saddle", n=7)
    F = np.vstack([m.faces, m.faces[:3], [[0, 0, 1]]])
    c = meshcurv.compute_curvatures(m.vertices, F)
    ok = fl.usable(c.flags)
    np.testing.assert_array_equal(c.usable, ok)
    assert ok.any() and (c.flags[ok] != 0).any()  # some informational flags are kept
    for name in ("gaussian", "mean", "k1", "k2", "mixed_area"):
        assert np.isfinite(getattr(c, name)[ok]).all()


@pytest.mark.parametrize("bad", [-1, 1 << 16, -(1 << 40)])
def test_explain_flags_rejects_values_outside_uint16_like_describe_flags(bad):
    for function in (fl.explain_flags, fl.describe_flags):
        with pytest.raises(ValueError, match=r"outside 0\.\.65535"):
            function(bad)
    with pytest.raises(TypeError, match="explain_flags takes one flag value"):
        fl.explain_flags(2.0)
    with pytest.raises(TypeError, match="explain_flags takes one flag value"):
        fl.explain_flags(True)
    assert fl.explain_flags(np.uint16(0xFFFF)).endswith(
        "bits not defined by this version of meshcurv"
    )
    assert fl.explain_flags(np.int64(fl.BOUNDARY)).startswith("BOUNDARY: ")
