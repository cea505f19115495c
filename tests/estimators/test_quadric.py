"""Kernels of the polynomial height fits (``meshcurv.estimators.jet``): moments, solve, degree.

The estimator-level tests (accuracy, creases, convergence, invariances) are in
``tests/test_jet.py``; these check the small kernels against plain NumPy.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from meshcurv.config import QUADRIC_MIN_PIVOT
from meshcurv.estimators._moments import quadratic_moments, quartic_moments
from meshcurv.estimators.jet import (
    basis_exponents,
    fit_height_polynomial,
    height_moments,
    solve_augmented,
)


def numpy_moments(order, x, y, z):
    top = 2 * order
    mom = np.zeros((9, 9))
    rhs = np.zeros((5, 5))
    for i in range(top + 1):
        for j in range(top + 1 - i):
            mom[i, j] = np.sum(x**i * y**j)
    for i in range(order + 1):
        for j in range(order + 1 - i):
            rhs[i, j] = np.sum(z * x**i * y**j)
    return mom, rhs


def samples(seed, count):
    rng = np.random.default_rng(seed)
    xs, ys, zs = (np.zeros(max(count, 1) + 3) for _ in range(3))
    xs[:count], ys[:count], zs[:count] = rng.uniform(-2, 2, (3, count))
    return xs, ys, zs


@pytest.mark.parametrize("order", [2, 3, 4])
@given(seed=st.integers(0, 2**32 - 1), count=st.integers(0, 70))
@settings(max_examples=25, deadline=None)
def test_height_moments_are_the_sums_of_monomials(order, seed, count):
    xs, ys, zs = samples(seed, count)
    mom = np.full((9, 9), np.nan)
    rhs = np.full((5, 5), np.nan)
    w, wx = np.empty(len(xs)), np.empty(len(xs))
    height_moments(order, xs, ys, zs, count, mom, rhs, w, wx)
    want_mom, want_rhs = numpy_moments(order, xs[:count], ys[:count], zs[:count])
    for i in range(2 * order + 1):
        for j in range(2 * order + 1 - i):
            assert mom[i, j] == pytest.approx(want_mom[i, j], rel=1e-12, abs=1e-12)
    for i in range(order + 1):
        for j in range(order + 1 - i):
            assert rhs[i, j] == pytest.approx(want_rhs[i, j], rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("order", [2, 4])
@given(seed=st.integers(0, 2**32 - 1), count=st.integers(0, 70))
@settings(max_examples=50, deadline=None)
def test_written_out_moments_equal_the_generic_moments(order, seed, count):
    xs, ys, zs = samples(seed, count)
    generic = np.zeros((9, 9)), np.zeros((5, 5))
    written = np.zeros((9, 9)), np.zeros((5, 5))
    height_moments(order, xs, ys, zs, count, *generic, np.empty(len(xs)), np.empty(len(xs)))
    (quadratic_moments if order == 2 else quartic_moments)(xs, ys, zs, count, *written)
    used = np.add.outer(np.arange(9), np.arange(9)) <= 2 * order
    used_rhs = np.add.outer(np.arange(5), np.arange(5)) <= order
    np.testing.assert_allclose(written[0][used], generic[0][used], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(written[1][used_rhs], generic[1][used_rhs], rtol=1e-12, atol=1e-12)
    assert written[0][0, 0] == count


@given(seed=st.integers(0, 2**32 - 1), m=st.integers(1, 14))
@settings(max_examples=50, deadline=None)
def test_solve_augmented_matches_numpy_and_reads_only_the_lower_triangle(seed, m):
    rng = np.random.default_rng(seed)
    X = rng.standard_normal((m + 10, m))
    M = X.T @ X
    b = rng.standard_normal(m)
    A = np.zeros((14, 15))
    A[:m, :m] = np.tril(M) + np.triu(np.full((m, m), np.nan), 1)  # the upper part is never read
    A[:m, m] = b
    assert solve_augmented(A, m)
    np.testing.assert_allclose(A[:m, m], np.linalg.solve(M, b), rtol=1e-8, atol=1e-10)


def test_solve_augmented_refuses_a_dependent_column_from_both_sides_of_the_threshold():
    # column 2 = column 0 + column 1 + eps * e: the pivot of column 2 is about eps^2 relative
    rng = np.random.default_rng(3)
    base = rng.standard_normal((12, 2))
    for eps, solvable in ((1e-3, True), (1e-7, False)):
        X = np.column_stack([base, base.sum(axis=1) + eps * rng.standard_normal(12)])
        M = X.T @ X
        A = np.zeros((14, 15))
        A[:3, :3] = M
        A[:3, 3] = 1.0
        pivot = np.linalg.cholesky(M)[2, 2] ** 2 / M[2, 2]
        assert (pivot > QUADRIC_MIN_PIVOT) == solvable
        assert solve_augmented(A, 3) == solvable


def test_a_quartic_height_field_is_fitted_exactly():
    # z = 0.3 x^2 - 0.2 xy + 0.1 y^2 + 0.05 x - 0.04 y + x^3 y - 0.5 y^4 on scattered samples
    rng = np.random.default_rng(5)
    x, y = rng.uniform(-1, 1, (2, 40))
    z = 0.3 * x**2 - 0.2 * x * y + 0.1 * y**2 + 0.05 * x - 0.04 * y + x**3 * y - 0.5 * y**4
    xs, ys, zs = (np.concatenate([a, np.zeros(4)]) for a in (x, y, z))
    mom, rhs = np.zeros((9, 9)), np.zeros((5, 5))
    quartic_moments(xs, ys, zs, 40, mom, rhs)
    ex, ey = np.zeros(14, np.int64), np.zeros(14, np.int64)
    A = np.zeros((14, 15))
    assert fit_height_polynomial(4, mom, rhs, ex, ey, A) == 14
    coef = dict(zip(zip(ex.tolist(), ey.tolist(), strict=True), A[:14, 14].tolist(), strict=True))
    want = {(1, 0): 0.05, (0, 1): -0.04, (2, 0): 0.3, (1, 1): -0.2, (0, 2): 0.1, (3, 1): 1.0}
    want[(0, 4)] = -0.5
    for key, value in coef.items():
        assert value == pytest.approx(want.get(key, 0.0), abs=1e-10)
    assert basis_exponents(2, ex, ey) == 5 and basis_exponents(3, ex, ey) == 9
