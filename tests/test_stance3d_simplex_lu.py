"""The shadow certificate's one-factorisation solves (``stance3d.polyhedral.simplex``): the LU with
partial pivoting serves ``B x = v`` and ``B^T y = v`` (two right-hand sides at once), checked
against numpy's LAPACK solve on random bases of the certificate's sizes (4 rows friction only,
up to 28 with torque limits) with the unit columns a basis of slacks has, and a singular basis
is refused."""

from __future__ import annotations

import numpy as np
import pytest

from stance3d.polyhedral import simplex


def _basis(rng, n):
    """A random ``n x n`` basis: dense generator columns and some unit (slack) columns."""
    B = rng.normal(size=(n, n))
    k = n // 2
    for q, i in zip(rng.choice(n, size=k, replace=False), rng.choice(n, size=k, replace=False), strict=True):
        B[:, q] = 0.0
        B[i, q] = 1.0  # distinct rows, as the slacks of distinct limit rows
    return B


@pytest.mark.parametrize("n", [1, 4, 12, 28])
def test_lu_solves_match_lapack(n):
    rng = np.random.default_rng(n)
    checked = 0
    for _ in range(20):
        B = _basis(rng, n)
        if np.linalg.cond(B) > 1e8:
            continue  # a rare ill-conditioned draw: the bound below would be vacuous
        v = rng.normal(size=n)
        a, piv = np.zeros((n, n)), np.zeros(n, dtype=np.int64)
        assert simplex._lu(B, a, piv, n)
        x = simplex._lu_solve(a, piv, v, np.zeros(n), n)
        w = rng.normal(size=n)
        y, z, y1, z1 = (np.zeros(n) for _ in range(4))
        simplex._lu_solve_t(a, piv, v, w, y, z, n)  # (into y and z)
        simplex._lu_solve_t(a, piv, v, v, y1, z1, n)
        assert np.array_equal(z1, y1)
        assert np.array_equal(y1, y)  # each right-hand side solved as if alone
        # backward-stable solves: relative error below cond(B) * eps, with margin
        tol = 1e-12 * np.linalg.cond(B)
        assert np.linalg.norm(x - np.linalg.solve(B, v)) <= tol * np.linalg.norm(x)
        assert np.linalg.norm(y - np.linalg.solve(B.T, v)) <= tol * np.linalg.norm(y)
        assert np.linalg.norm(z - np.linalg.solve(B.T, w)) <= tol * np.linalg.norm(z)
        checked += 1
    assert checked >= 5  # the comparison ran


def test_lu_refuses_singular_basis():
    B = np.eye(5)
    B[:, 3] = B[:, 1]  # the same unit column twice
    assert not simplex._lu(B, np.zeros((5, 5)), np.zeros(5, dtype=np.int64), 5)


def test_lu_factors_the_leading_block():
    """The certificate factors the leading ``n x n`` block of its ``rows x rows`` work arrays (the
    block left once a basis's unit columns have solved for themselves): the rest is not read."""
    rng = np.random.default_rng(3)
    n, rows = 3, 7
    M = rng.normal(size=(rows, rows))
    a, piv = np.full((rows, rows), np.nan), np.zeros(rows, dtype=np.int64)
    assert simplex._lu(M, a, piv, n)
    v = np.append(rng.normal(size=n), np.full(rows - n, np.nan))
    x = simplex._lu_solve(a, piv, v, np.full(rows, np.nan), n)
    y, z = np.full(rows, np.nan), np.full(rows, np.nan)
    simplex._lu_solve_t(a, piv, v, -v, y, z, n)
    assert np.allclose(M[:n, :n] @ x[:n], v[:n], rtol=0, atol=1e-12)
    assert np.allclose(M[:n, :n].T @ y[:n], v[:n], rtol=0, atol=1e-12)
    assert np.array_equal(z[:n], -y[:n])
    # beyond the block: untouched
    assert np.isnan(x[n:]).all() and np.isnan(y[n:]).all() and np.isnan(z[n:]).all()
