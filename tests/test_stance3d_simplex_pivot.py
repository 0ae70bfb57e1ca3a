"""The shadow simplex's pivot (``stance3d.polyhedral.simplex``), on its tableau stored by rows (the
full update) or by columns (the condensed one), is bit for bit the row-by-row elimination it
replaced: a reference written here in plain Python floats (the same IEEE operations, one at a
time) on the row-major tableau, with exact zeros among the multipliers and signed zeros in the
tableau; and the helpers that replaced loops keep their values (the four-way maximum, the
row-by-row forward solve)."""

from __future__ import annotations

import numpy as np
import pytest

from stance3d.polyhedral import simplex


def _reference_pivot(T, X, D, basis, inb, r, j):
    """The previous kernel's elimination on the row-major tableau ``T`` ``(rows, n)`` (Python
    floats: each operation rounded once, as compiled code without contraction does)."""
    rows, n = T.shape
    n = n - rows
    piv = T[r, j]
    if 2 * rows <= n:
        for q in range(n):
            T[r, q] /= piv
        X[r] /= piv
        for i in range(rows):
            if i != r:
                f = T[i, j]
                if f != 0.0:
                    for q in range(n):
                        T[i, q] -= f * T[r, q]
                    X[i] -= f * X[r]
        for i in range(D.shape[0]):
            f = D[i, j]
            if f != 0.0:
                for q in range(n):
                    D[i, q] -= f * T[r, q]
    else:
        leave = basis[r]
        lv = leave < n
        idx = [q for q in range(n) if not inb[q] and q != j]
        for q in idx:
            T[r, q] /= piv
        X[r] /= piv
        if lv:
            T[r, leave] = 1.0 / piv
        for i in range(rows):
            if i != r:
                f = T[i, j]
                if f != 0.0:
                    for q in idx:
                        T[i, q] -= f * T[r, q]
                    X[i] -= f * X[r]
                    if lv:
                        T[i, leave] = 0.0 - f * T[r, leave]
                elif lv:
                    T[i, leave] = 0.0
        for i in range(D.shape[0]):
            f = D[i, j]
            if f != 0.0:
                for q in idx:
                    D[i, q] -= f * T[r, q]
                if lv:
                    D[i, leave] = 0.0 - f * T[r, leave]
            elif lv:
                D[i, leave] = 0.0
    inb[basis[r]] = False
    inb[j] = True
    basis[r] = j


def _bits(a):
    return np.ascontiguousarray(a).view(np.int64)  # (-0.0 and 0.0 differ here)


def _problem(rng, rows, m):
    """A random tableau of ``rows`` rows and ``m`` structural columns (plus the artificial ones),
    a basis of ``rows`` distinct columns, and an entering non-basic column ``j`` with a usable
    pivot on row ``r``; zeros (of both signs) scattered through it, its entering column included."""
    n = m + rows
    T = rng.normal(size=(rows, n))
    T[rng.random((rows, n)) < 0.3] = 0.0
    T[rng.random((rows, n)) < 0.1] = -0.0
    X = np.abs(rng.normal(size=rows))
    D = rng.normal(size=(3, n))
    D[rng.random((3, n)) < 0.3] = 0.0
    basis = rng.choice(n, size=rows, replace=False).astype(np.int64)
    inb = np.zeros(n, dtype=np.int64)
    inb[basis] = 1
    j = int(rng.choice(np.flatnonzero(inb[:m] == 0)))
    r = int(rng.integers(rows))
    T[r, j] = rng.choice([-1.0, 1.0]) * rng.uniform(0.5, 2.0)
    return T, X, D, basis, inb, r, j


@pytest.mark.parametrize("rows, m", [(4, 16), (4, 40), (24, 36), (28, 40), (7, 9)])
def test_column_pivot_is_the_row_elimination_bit_for_bit(rows, m):
    rng = np.random.default_rng(rows * 100 + m)
    full = 2 * rows <= m  # which update the shapes choose
    for _ in range(25):
        T, X, D, basis, inb, r, j = _problem(rng, rows, m)
        ref = [T.copy(), X.copy(), D.copy(), basis.copy(), inb.copy()]
        _reference_pivot(*ref, r, j)
        # the kernel's tableau as solve_batch stores it: by rows, T[row, column], when most
        # columns are non-basic (the full update), else by columns, T[column, row]
        Tc = T.copy() if full else np.ascontiguousarray(T.T)
        Xc, Dc, bc, ic = X.copy(), D.copy(), basis.copy(), inb.copy()
        idx = np.zeros(m + rows, dtype=np.int64)
        fz = np.zeros(rows)
        simplex._pivot(Tc, Xc, Dc, bc, ic, np.int64(r), np.int64(j), idx, fz)
        if not full:
            Tc = Tc.T
        # compare the entries the elimination defines: every structural column for the full
        # update; for the condensed one, the non-basic columns and the one that left (a basic
        # column is e_r by definition and never read, so neither update keeps it)
        if full:
            cols = np.arange(m)
        else:
            cols = np.flatnonzero(ref[4][:m] == 0)
            if basis[r] < m:
                cols = np.append(cols, basis[r])
        assert np.array_equal(_bits(Tc[:, cols]), _bits(ref[0][:, cols]))
        assert np.array_equal(_bits(Xc), _bits(ref[1]))
        assert np.array_equal(_bits(Dc[:, cols]), _bits(ref[2][:, cols]))
        assert np.array_equal(bc, ref[3]) and np.array_equal(ic, ref[4])


def test_absmax_is_the_single_running_maximum():
    rng = np.random.default_rng(5)
    for shape in [(1, 1), (3, 5), (24, 36), (2, 7), (4, 4), (0, 3)]:
        M = rng.normal(size=shape) * 10.0 ** rng.integers(-3, 4, size=shape)
        if M.size:
            M.flat[rng.integers(M.size)] = np.nan  # passed over, as max(s, nan) passes it
        for init in (1.0, 0.5, 1e6):
            want = init
            for v in M.ravel():
                want = max(want, abs(float(v)))
            assert simplex._absmax(M, init) == want


def test_forward_solve_keeps_the_column_elimination_order():
    """``_lu_solve``'s forward substitution, now row by row, gives the bits of the column-by-column
    elimination (the reference below, in Python floats) on factors with zero multipliers."""
    rng = np.random.default_rng(9)
    checked = 0
    for n in (1, 3, 10, 12):
        for _ in range(10):
            B = rng.normal(size=(n, n))
            B[rng.random((n, n)) < 0.3] = 0.0
            B += n * np.eye(n)  # (well conditioned)
            a, piv = np.zeros((n, n)), np.zeros(n, dtype=np.int64)
            assert simplex._lu(B, a, piv, n)
            v = rng.normal(size=n)
            x = simplex._lu_solve(a, piv, v, np.zeros(n), n)
            y = [float(t) for t in v]
            for c in range(n):
                p = int(piv[c])
                y[c], y[p] = y[p], y[c]
            for c in range(n):
                for i in range(c + 1, n):
                    f = float(a[i, c])
                    if f != 0.0:
                        y[i] -= f * y[c]
            for c in range(n - 1, -1, -1):
                acc = y[c]
                for q in range(c + 1, n):
                    acc -= float(a[c, q]) * y[q]
                y[c] = acc / float(a[c, c])
            assert np.array_equal(_bits(x), _bits(np.array(y)))
            checked += 1
    assert checked == 40
