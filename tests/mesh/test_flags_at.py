"""``flags_at``, the bits of one vertex, called directly at the edges of each test."""

from __future__ import annotations

import math

from meshcurv.mesh import flags as F
from meshcurv.mesh.flags import flags_at


def _bits(mixed_area=1.0, normal=(0.0, 0.0, 1.0), **checks):
    args = dict(
        is_isolated=False, is_boundary=False, on_nonmanifold_edge=False, fan_count=1,
        on_inconsistent_edge=False, near_degenerate_face=False, has_coincident_neighbour=False,
    )  # fmt: skip
    args.update(checks)
    return flags_at(*args.values(), mixed_area, *normal)


def test_a_plain_vertex_has_no_flag():
    assert _bits() == 0


def test_zero_negative_and_nan_mixed_areas_are_flagged():
    for area in (0.0, -0.0, -1.0, math.nan):
        assert _bits(mixed_area=area) & F.ZERO_AREA, area
    assert not _bits(mixed_area=5e-324) & F.ZERO_AREA  # the smallest positive area is an area


def test_an_undefined_normal_is_flagged():
    assert _bits(normal=(math.nan, math.nan, math.nan)) & F.NORMAL_UNDEFINED
    assert not _bits(normal=(1.0, 0.0, 0.0)) & F.NORMAL_UNDEFINED


def test_two_fans_are_non_manifold():
    assert _bits(fan_count=2) & F.NON_MANIFOLD
    assert not _bits(fan_count=1) & F.NON_MANIFOLD
