"""The estimators' option limits from both sides, each pinned to its message."""

from __future__ import annotations

import pytest

from meshcurv.config import MAX_SMOOTH_ITERATIONS
from meshcurv.estimators.options import check_estimator_options


def test_rings_from_both_sides_of_one():
    assert check_estimator_options("jet", 1, None, 0)[1] == 1
    with pytest.raises(ValueError) as err:
        check_estimator_options("jet", 0, None, 0)
    assert str(err.value) == "rings must be >= 1; got 0"


def test_smooth_iterations_from_both_sides_of_the_maximum():
    top = MAX_SMOOTH_ITERATIONS
    assert check_estimator_options("jet", None, None, top)[3] == top
    with pytest.raises(ValueError) as err:
        check_estimator_options("jet", None, None, top + 1)
    assert str(err.value) == f"smooth_iterations must be at most {top}; got {top + 1}"
    assert check_estimator_options("jet", None, None, 0)[3] == 0
    with pytest.raises(ValueError) as err:
        check_estimator_options("jet", None, None, -1)
    assert str(err.value) == "smooth_iterations must be >= 0; got -1"
