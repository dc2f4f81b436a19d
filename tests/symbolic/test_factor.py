"""The slack factor A = L Lᵀ (symbolic/factor.py), shared by the running and roll programs,
against numpy's Cholesky factor on random matrices."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from mountopt.symbolic.factor import psd_factor, slack_factor


@pytest.mark.parametrize("kind", [ca.SX, ca.MX])
def test_rows_vanish_exactly_at_the_cholesky_factor_and_not_elsewhere(kind):
    rng = np.random.default_rng(5)
    for n in (1, 2, 3, 6):
        symbol = kind.sym("A", n, n)
        factor = slack_factor(symbol)
        rows = ca.Function("rows", [symbol, factor.variables], [factor.rows])
        rows_i, cols_i = factor.tril
        assert len(rows_i) == n * (n + 1) // 2 and np.all(rows_i >= cols_i)
        for _ in range(20):
            b = rng.normal(size=(n, n))
            a = b @ b.T + 0.1 * np.eye(n)
            lower = np.linalg.cholesky(a)
            # L Lᵀ − A on the lower triangle: round-off of entries of order |A| ≤ ~10
            assert np.abs(np.array(rows(a, lower[factor.tril]))).max() <= 1e-13
            np.testing.assert_allclose(factor.start(a), lower[factor.tril], rtol=0, atol=1e-9)
            if n > 1:  # Lᵀ L is not A here, so rows written as A − Lᵀ L fail the check above
                assert np.abs((lower.T @ lower - a)[factor.tril]).max() > 1e-6


def test_bounds_keep_the_diagonal_non_negative_only():
    factor = slack_factor(ca.SX.sym("A", 3, 3))
    rows, cols = factor.tril
    np.testing.assert_array_equal(factor.lower_bounds == 0.0, rows == cols)
    assert np.all(np.isneginf(factor.lower_bounds[rows != cols]))
    assert np.all(np.isposinf(factor.upper_bounds))


def test_the_start_of_an_indefinite_slack_is_its_projection():
    """Eigenvalues below the floor are raised to it: L Lᵀ = V max(Λ, floor) Vᵀ."""
    rng = np.random.default_rng(6)
    for _ in range(50):
        q, _ = np.linalg.qr(rng.normal(size=(4, 4)))
        values = rng.uniform(-2.0, 2.0, 4)
        a = (q * values) @ q.T
        lower = psd_factor(a, floor=1e-6)
        expected = (q * np.maximum(values, 1e-6)) @ q.T
        np.testing.assert_allclose(lower @ lower.T, expected, rtol=0, atol=1e-12)
