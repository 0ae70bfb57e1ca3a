"""Compiled kernel of the shadow-vertex simplex (see :mod:`stance3d.polyhedral.shadow` for the method).

One problem at a time on a dense tableau ``B^-1 [sA | I]`` with 4 rows (plus one per force
limit), stored the way its pivots run along it: by rows, ``T[row, column]``, when most columns
are non-basic (friction only: a pivot updates 3 rows of 32 entries, each contiguous), by
columns, ``T[column, row]``, when most are basic (the lifted problems: a pivot updates the ~12
non-basic columns of 24-28 entries, each contiguous, where by rows it would gather each row's
non-basic entries one by one: a sixth of a quadruped's sweep). The shapes fix which (``2 rows <=
m``: by rows; a kernel tells by ``T.shape[0] == rows``); each entry sees the same operations
either way, so the results are the same bits. A batch is a loop over
problems inside the compiled code, so a stance costs microseconds, not the ~3 us of each numpy
call a Python-level pivot would need. Status codes: 0 bounded, 1 infeasible, 2 unbounded at
``theta = 0`` (the caller turns the problem and retries), 3 unbounded (two end rays), 4 the
iteration cap was hit (cycling; the caller raises).
"""

from __future__ import annotations

import numpy as np

from stance2d.jit import kernel

TWO_PI = 2.0 * np.pi
PIVOT_TOL = 1e-9  # smaller column entries never pivot: entries are O(1) (unit generators), and a
# 1e-11 pivot is usually a rounded zero that would leave a singular basis
COST_TOL = 1e-12  # reduced costs, relative to the problem scale
FEAS_TOL = 1e-9  # phase-1 infeasibility (forces normalised to |f| = 1)
# A basis optimal over a narrower arc of angles is a degenerate step (rounding of the breakpoint
# angles reaches ~1e-12 rad where reduced costs are small); dropping a true corner that sharp
# moves the polygon by less than 1e-9 of its edge length.
RANGE_TOL = 1e-9
WRAP = 1e-10  # an entering angle within this of a full turn is a crossing that just happened


@kernel()
def _pivot(T, X, D, basis, inb, r, j, idx, fz):
    # T is the tableau's flat storage (the module docstring): by rows when most columns are
    # non-basic (friction only: 4 rows, a row's 32 entries contiguous), by columns when most are
    # basic (the lifted problems: a column's 24-28 entries contiguous), so that either way the
    # elimination runs along contiguous memory
    rows = X.shape[0]
    full = T.shape[0] == rows  # stored by rows, (rows, columns); else (columns, rows)
    # only the structural columns: the artificial ones (B^-1) never enter and are never read
    # (the certificate solves from A afresh), so updating them would be a third of the work
    n = (T.shape[1] if full else T.shape[0]) - rows
    if full:  # (fixed by the shapes, so for the whole problem)
        R = T
        piv = R[r, j]
        for q in range(n):
            R[r, q] /= piv
        X[r] /= piv
        for i in range(rows):
            if i != r:
                f = R[i, j]
                if f != 0.0:
                    for q in range(n):
                        R[i, q] -= f * R[r, q]
                    X[i] -= f * X[r]
        for i in range(D.shape[0]):
            f = D[i, j]
            if f != 0.0:
                for q in range(n):
                    D[i, q] -= f * R[r, q]
    else:
        # most columns basic (a quadruped's lifted problem: 28 of 40): only the non-basic ones
        # and the one leaving are updated, a condensed tableau. A basic column is the unit
        # vector of its row, exactly (x / x = 1 and y - y * 1 = 0 in floating point), and never
        # read while basic, so it is not kept; the leaving column, e_r until now, gets the values
        # the full elimination would give it: 1 / piv on row r, 0 - f (1 / piv) on the others
        # (the same roundings), and likewise in the cost rows, whose entries are zero there.
        # Stored by columns, C[column, row]: each column is eliminated down its contiguous
        # entries (vectorised) with the multipliers of the other rows, saved before any column
        # changes (0 on row r, which is divided, not eliminated). A row whose multiplier is zero
        # is left as it is (its old entry selected, never 0 * p subtracted: that would turn a
        # -0.0 into +0.0), so every entry sees the operations of a row-by-row elimination that
        # skips such rows, in the same order: the same bits
        C = T
        piv = C[j, r]
        for i in range(rows):
            fz[i] = C[j, i]
        fz[r] = 0.0
        leave = basis[r]
        lv = leave < n  # (a leaving artificial's column is never read)
        nn = 0  # the non-basic columns but j, into the work array idx
        for q in range(n):
            if not inb[q] and q != j:
                idx[nn] = q
                nn += 1
        for e in range(nn):
            col = C[idx[e]]
            p = col[r] / piv
            col[r] = p
            for i in range(rows):
                v = col[i]
                f = fz[i]
                col[i] = v - f * p if f != 0.0 else v
        X[r] /= piv
        xr = X[r]
        for i in range(rows):
            f = fz[i]
            if f != 0.0:
                X[i] -= f * xr
        if lv:
            col = C[leave]
            p = 1.0 / piv
            for i in range(rows):
                f = fz[i]
                col[i] = 0.0 - f * p if f != 0.0 else 0.0
            col[r] = p
        for i in range(D.shape[0]):
            f = D[i, j]
            if f != 0.0:
                for e in range(nn):
                    q = idx[e]
                    D[i, q] -= f * C[q, r]
                if lv:
                    D[i, leave] = 0.0 - f * C[leave, r]
            elif lv:
                D[i, leave] = 0.0
    inb[basis[r]] = False
    inb[j] = True
    basis[r] = j


@kernel()
def _ratio(T, X, j, basis, bland):
    """Leaving row for entering column ``j`` (-1 when unbounded). Ties in the minimum ratio go to
    the largest pivot (the stablest) or, with ``bland``, to the smallest basic index (Bland's
    rule, which cannot cycle)."""
    best = np.inf
    r = -1
    rows = X.shape[0]
    full = T.shape[0] == rows  # (_pivot's storage)
    for i in range(rows):
        a = T[i, j] if full else T[j, i]
        if a > PIVOT_TOL:
            t = max(X[i], 0.0) / a
            if r < 0 or t < best - 1e-12 * (1.0 + best):
                best = t
                r = i
            elif t <= best + 1e-12 * (1.0 + best):
                if (basis[i] < basis[r]) if bland else (a > (T[r, j] if full else T[j, r])):
                    r = i
    return r


@kernel()
def _sweep(T, X, D, basis, inb, m, scale, sgn, bases, angles, idx, fz):
    """Turn the objective from theta = 0 (clockwise when ``sgn < 0``). Fills ``bases``/``angles``
    and returns (count, end angle or nan, ray x, ray y, pivots, ok)."""
    cap = bases.shape[0]
    for q in range(basis.shape[0]):  # one entry per row (4, plus one per force limit)
        bases[0, q] = basis[q]
    angles[0] = 0.0
    count = 1
    theta = 0.0
    pivots = 0
    c0, c1 = 1.0, 0.0  # the objective direction (cos theta, sin theta)
    for _ in range(4 * cap):
        # the upward zero of r_j(theta + delta) = a cos(delta) + b sin(delta), a = r_j(theta) <= 0,
        # is at delta = atan2(-a, b) in [0, pi]; a pseudo-angle of (b, -a) orders the candidates
        # without a trigonometric call per column
        best = np.inf
        jbest = -1
        for j in range(m):
            if inb[j]:
                continue
            d1 = D[1, j]
            d2 = sgn * D[2, j]
            if abs(d1) + abs(d2) <= COST_TOL * scale:
                continue
            a = c0 * d1 + c1 * d2
            bb_ = c0 * d2 - c1 * d1
            if a > -1e-12 * (abs(d1) + abs(d2)):
                # at zero (to rounding): entering now if rising, else just left (half a turn).
                # Entering now means moving along the face optimal at theta; the smallest such
                # index (Bland's rule) keeps those pivots from cycling
                key = 0.0 if bb_ > 0.0 else 2.0
            else:
                key = 1.0 - bb_ / (abs(bb_) - a)
            if key < best:
                best = key
                jbest = j
                if key == 0.0:
                    break
        if jbest < 0:
            return count, np.nan, 0.0, 0.0, pivots, True
        d1 = D[1, jbest]
        d2 = sgn * D[2, jbest]
        a = c0 * d1 + c1 * d2
        bb_ = c0 * d2 - c1 * d1
        if a > -1e-12 * (abs(d1) + abs(d2)):
            delta = 0.0 if bb_ > 0.0 else np.pi
        else:
            delta = np.arctan2(-a, bb_)
        if delta < 0.0:
            delta = 0.0
        best = delta
        if theta + best >= TWO_PI:
            return count, np.nan, 0.0, 0.0, pivots, True
        at = theta + best
        r = _ratio(T, X, jbest, basis, delta == 0.0)
        if r < 0:
            d1 = D[1, jbest]
            d2 = sgn * D[2, jbest]
            nrm = np.hypot(d1, d2)
            return count, at, d1 / nrm, d2 / nrm, pivots, True
        _pivot(T, X, D, basis, inb, r, jbest, idx, fz)
        pivots += 1
        theta = at
        c0, c1 = np.cos(at), np.sin(at)
        if count >= cap:
            return count, np.nan, 0.0, 0.0, pivots, False
        for q in range(basis.shape[0]):
            bases[count, q] = basis[q]
        angles[count] = at
        count += 1
    return count, np.nan, 0.0, 0.0, pivots, False


@kernel()
def _lu(M, a, piv, n):
    """Factor the leading ``n x n`` block of the small dense matrix ``M`` in place of the work
    array ``a`` by Gaussian elimination with partial pivoting, ``P M = L U`` (unit ``L`` below the
    diagonal, ``U`` on and above it, row ``c`` swapped with row ``piv[c]`` at step ``c``), so one
    factorisation serves the primal solve and the transposed (dual) solves of a basis. False for
    a singular matrix. (A block of whole work arrays, not a slice: a slice is another array type,
    which numba would compile every caller's helpers for again.)"""
    for i in range(n):
        for q in range(n):
            a[i, q] = M[i, q]
    for c in range(n):
        p = c
        for i in range(c + 1, n):
            if abs(a[i, c]) > abs(a[p, c]):
                p = i
        piv[c] = p
        if p != c:
            for q in range(n):
                a[c, q], a[p, q] = a[p, q], a[c, q]
        if a[c, c] == 0.0:  # singular basis: no answer, and the certificate will say so
            return False
        for i in range(c + 1, n):
            f = a[i, c] / a[c, c]
            a[i, c] = f
            if f != 0.0:
                for q in range(c + 1, n):
                    a[i, q] -= f * a[c, q]
    return True


@kernel()
def _lu_solve(a, piv, v, x, n):
    """``M x = v`` (the first ``n`` entries) from :func:`_lu`'s factors: the row swaps, then
    forward and backward substitution (each entry sees the same operations, in the same order, as
    when ``v`` is eliminated alongside ``M``: a multiplier travels with its row); ``x`` returned."""
    for i in range(n):
        x[i] = v[i]
    for c in range(n):
        p = piv[c]
        if p != c:
            x[c], x[p] = x[p], x[c]
    # forward, row by row: entry i takes its multiples of x[0], ..., x[i - 1] in that order (the
    # order of a column-by-column elimination, so the same bits), summed in a register rather
    # than through memory (a store-to-load chain per step: twice the time)
    for i in range(1, n):
        acc = x[i]
        for c in range(i):
            f = a[i, c]
            if f != 0.0:
                acc -= f * x[c]
        x[i] = acc
    for c in range(n - 1, -1, -1):
        acc = x[c]
        for q in range(c + 1, n):
            acc -= a[c, q] * x[q]
        x[c] = acc / a[c, c]
    return x


@kernel()
def _lu_solve_t(a, piv, v, w, y, z, n):
    """``M^T y = v`` and ``M^T z = w`` (the first ``n`` entries) from :func:`_lu`'s factors:
    ``M^T = U^T L^T P``, so a forward solve with ``U^T``, a backward one with ``L^T``, then the
    row swaps undone in reverse; each solution sees exactly the operations a solve of its own
    would (two right-hand sides in one pass: the certificate's two dual solves, whose chains of
    dependent subtractions interleave), into ``y`` and ``z`` (nothing returned: a tuple of two
    argument arrays boxed back to Python met a numba fault, 'descr is NULL', in a process that had
    loaded the certificate's kernels from the cache first)."""
    for i in range(n):
        acc = v[i]
        acd = w[i]
        for q in range(i):
            acc -= a[q, i] * y[q]
            acd -= a[q, i] * z[q]
        y[i] = acc / a[i, i]
        z[i] = acd / a[i, i]
    for i in range(n - 1, -1, -1):
        acc = y[i]
        acd = z[i]
        for q in range(i + 1, n):
            acc -= a[q, i] * y[q]
            acd -= a[q, i] * z[q]
        y[i] = acc
        z[i] = acd
    for c in range(n - 1, -1, -1):
        p = piv[c]
        if p != c:
            y[c], y[p] = y[p], y[c]
            z[c], z[p] = z[p], z[c]


@kernel()
def _unit_row(T, j, full, rows):
    """The row ``i`` where column ``j`` of the tableau ``T`` (stored by rows when ``full``, else
    by columns: :func:`_pivot`) is the unit vector ``e_i`` (one entry, exactly 1), else -1."""
    row = -1
    for i in range(rows):
        v = T[i, j] if full else T[j, i]
        if v != 0.0:
            if row >= 0 or v != 1.0:
                return -1
            row = i
    return row




@kernel()
def _absmax(M, init):
    """``max(init, max |M[i, j]|)`` of a 2D array (``init`` not NaN), by four running maxima: one
    chain of dependent compares costs ~3 ns an entry on its own (a lifted problem's 864 entries:
    ~3 us in a loop of nothing else; inside the tableau's loops, where other work overlaps it, a
    few tenths of a microsecond), four interleaved chains a quarter of that. A maximum is the same
    whatever the order, and a NaN entry is passed over as ``max(init, nan)`` passes it: the value
    of the single loop ``s = max(s, abs(M[i, j]))``."""
    s0 = init
    s1 = init
    s2 = init
    s3 = init
    n = M.shape[1]
    for i in range(M.shape[0]):
        j = 0
        while j + 4 <= n:
            v = abs(M[i, j])
            s0 = v if v > s0 else s0
            v = abs(M[i, j + 1])
            s1 = v if v > s1 else s1
            v = abs(M[i, j + 2])
            s2 = v if v > s2 else s2
            v = abs(M[i, j + 3])
            s3 = v if v > s3 else s3
            j += 4
        while j < n:
            v = abs(M[i, j])
            s0 = v if v > s0 else s0
            j += 1
    a = s1 if s1 > s0 else s0
    b = s3 if s3 > s2 else s2
    return b if b > a else a


@kernel()
def _tableau(A, b, L, T, X, D, basis, inb):
    """Phase 1's starting tableau in the work arrays (reused from problem to problem: every entry
    read later is written here): rows signed so that ``b >= 0``, one artificial column per row
    (the starting basis, but for rows with a cost-free unit column), cost rows ``D`` = (phase-1
    reduced costs, the two rows of ``L``). Returns the problem's scale (its largest entry, at
    least 1)."""
    rows, m = A.shape
    full = T.shape[0] == rows  # (_pivot's storage)
    scale = _absmax(L, _absmax(A, 1.0))
    for j in range(inb.shape[0]):
        inb[j] = False
    for i in range(rows):
        s = -1.0 if b[i] < 0 else 1.0
        if full:
            for j in range(m):
                T[i, j] = s * A[i, j]
            T[i, m + i] = 1.0
        else:
            for j in range(m):
                T[j, i] = s * A[i, j]
            T[m + i, i] = 1.0
        X[i] = abs(b[i])
        basis[i] = m + i
        inb[m + i] = True
    # a structural column that is a unit column e_i of the signed rows, with no cost in L (the
    # slack of a force limit whose bound is >= 0), starts in the basis of row i instead of its
    # artificial: the tableau B^-1 [sA | I] is the same (B = I either way), and phase 1 is
    # spared one pivot per such row (a quadruped's 24 torque rows: a third of all pivots)
    for j in range(m):
        if L[0, j] != 0.0 or L[1, j] != 0.0:
            continue
        row = _unit_row(T, j, full, rows)
        if row >= 0 and basis[row] >= m:
            inb[basis[row]] = False
            basis[row] = j
            inb[j] = True
    for j in range(m):
        acc = 0.0
        for i in range(rows):
            if basis[i] >= m:  # the phase-1 cost: the artificials still in the basis
                acc += T[i, j] if full else T[j, i]
        D[0, j] = -acc
        D[1, j] = L[0, j]
        D[2, j] = L[1, j]
    return scale


@kernel()
def _optimise(T, X, D, basis, inb, m, row, sign, scale, stuck_is_zero, idx, fz):
    """The simplex pivot loop shared by both phases: maximise ``sign * D[row]`` over the
    structural columns by Dantzig's rule (the most improving column), then by Bland's (the
    first one) once degenerate pivots may be cycling. A column whose ratio test finds no
    leaving row is unbounded; with ``stuck_is_zero`` (phase 1, where that can only be rounding:
    a column that cannot move cannot lower the infeasibility) its cost is zeroed and the loop
    goes on. Returns ``(status, pivots)``: 0 optimal, 1 unbounded, 2 iteration cap."""
    n = T.shape[0] + T.shape[1] - X.shape[0]  # (all columns, artificial ones too: the iteration cap's scale)
    pivots = 0
    for it in range(50 * n):
        jbest = -1
        dbest = COST_TOL * scale
        for j in range(m):
            if not inb[j] and sign * D[row, j] > dbest:
                dbest = sign * D[row, j]
                jbest = j
                if it >= 2 * n:
                    break
        if jbest < 0:
            return 0, pivots
        r = _ratio(T, X, jbest, basis, np.bool_(True))  # not a literal: see solve_batch
        if r < 0:
            if stuck_is_zero:
                D[row, jbest] = 0.0
                continue
            return 1, pivots
        _pivot(T, X, D, basis, inb, r, jbest, idx, fz)
        pivots += 1
    return 2, pivots


@kernel()
def solve_batch(A, b, L, fb, fa, bb, ba, fv, bv, fk, bk, info, ends):
    """Shadows of a batch of problems, ``A`` ``(S, 4, m)``, ``b`` ``(S, 4)``, ``L`` ``(S, 2, m)``
    (a single problem is the batch of one): the sweeps, whose bases :func:`certify_batch` then
    certifies. Fills, per problem ``s``, the forward (``fb[s]``, ``fa[s]``) and, when unbounded,
    backward (``bb[s]``, ``ba[s]``) histories of bases and angles, ``(cap, 4)`` and ``(cap,)``;
    ``info[s]`` = (status, forward count, backward count, pivots, 1 when the forward sweep ended
    on a ray), ``ends[s, :6]`` = (forward end angle, ray x, ray y, backward end angle, ray x, ray
    y). ``fv``, ``bv``, ``fk``, ``bk`` are :func:`certify_batch`'s (unused here: one argument
    list for both).

    One compiled function over the batch, its steps one call each (numba compiles, and LLVM
    optimises again, every callee into each caller, so a flat call tree is the cheapest first
    call). The backward sweep of an unbounded section starts from the optimal basis at theta = 0
    found again (the same arithmetic, so the same tableau), not from a copy of the tableau."""
    S, rows, m = A.shape
    n = m + rows
    full = 2 * rows <= m  # by rows, else by columns (_pivot)
    T = np.zeros((rows, n)) if full else np.zeros((n, rows))
    # the basic values and _pivot's multipliers (rows of one array: C vectors, one allocation)
    xw = np.zeros((2, rows))
    X, fz = xw[0], xw[1]
    D = np.zeros((3, n))
    basis = np.zeros(rows, dtype=np.int64)
    # 0/1 flags in an int64 array: a bool array would be one more np.zeros implementation to
    # compile (the sweeps' bases are int64 arrays anyway)
    # (and _pivot's work array idx beside them: one allocation, rows of a C array are C vectors)
    flags = np.zeros((2, n), dtype=np.int64)
    inb, idx = flags[0], flags[1]
    for s in range(S):
        pivots = 0
        for sweep in range(2):  # forward (counter-clockwise); backward (clockwise) when unbounded
            scale = _tableau(A[s], b[s], L[s], T, X, D, basis, inb)
            # phase 1: minimise the artificials
            # np.int64 / np.bool_: typed, not literal, arguments, so that one compiled _optimise
            # (and _ratio, _pivot) serves both phases: numba compiles a function again for every
            # literal argument value, seconds each on a fresh first call
            status, piv = _optimise(T, X, D, basis, inb, m, np.int64(0), -1.0, scale, np.bool_(True), idx, fz)
            if status == 2:
                info[s, 0] = 4
                break
            infeas = 0.0
            for i in range(rows):
                if basis[i] >= m:
                    infeas += X[i]
            if infeas > FEAS_TOL:
                info[s, 0] = 1
                info[s, 3] = piv
                break
            # artificials left at level zero leave where a structural column can replace them; a
            # row with no structural entry is a redundant equation and keeps its artificial
            # (inline: each compiled helper costs a first call a pipeline run)
            for r in range(rows):
                if basis[r] < m:
                    continue
                jbest = np.int64(-1)  # not a literal, whose call numba would compile separately
                big = 1e-9
                for j in range(m):
                    v = abs(T[r, j] if full else T[j, r])
                    if not inb[j] and v > big:
                        big = v
                        jbest = j
                if jbest >= 0:
                    _pivot(T, X, D, basis, inb, r, jbest, idx, fz)
            # phase 2 at theta = 0: maximise the first row of L
            status, piv2 = _optimise(T, X, D, basis, inb, m, np.int64(1), 1.0, scale, np.bool_(False), idx,
                                     fz)
            if status == 2:
                info[s, 0] = 4
                break
            if status == 1:
                info[s, 0] = 2
                info[s, 3] = piv + piv2
                break
            if sweep == 0:
                pivots = piv + piv2  # the backward sweep's phases repeat these pivots
                hb, ha, sgn = fb[s], fa[s], 1.0
            else:
                hb, ha, sgn = bb[s], ba[s], -1.0
            count, end, rx, ry, piv, ok = _sweep(T, X, D, basis, inb, m, scale, sgn, hb, ha, idx, fz)
            pivots += piv
            info[s, 1 + sweep] = count
            bounded = np.isnan(end)
            if not ok or (bounded and sweep == 1):
                # a sweep that left the bounded arc one way must leave it the other way
                info[s, 0] = 4
                break
            if bounded:
                info[s, 0] = 0
                info[s, 3] = pivots
                break
            ends[s, 3 * sweep], ends[s, 3 * sweep + 1], ends[s, 3 * sweep + 2] = end, rx, ry
            info[s, 4] = 1  # a forward sweep to certify, whatever the backward one does
            if sweep == 1:
                info[s, 0] = 3
                info[s, 3] = pivots


@kernel()
def certify_batch(A, b, L, fb, fa, bb, ba, fv, bv, fk, bk, info, ends):
    """Certify the sweeps :func:`solve_batch` recorded (same arguments): recompute by a fresh
    solve the vertex of each basis that is optimal over an arc of positive width (``fk[s]``,
    ``bk[s]``; vertex into ``fv[s]``, ``bv[s]``) and certify those bases: feasible, and dual
    feasible at both ends of their arc. Bases met at a single angle (degenerate pivots, or walks
    along an edge whose normal is that angle) are not needed: the certified ones already give
    every vertex and every edge's supporting line. The worst violation goes to ``ends[s, 6]``; a
    bounded section's certified vertices are then compacted (their count into ``info[s, 2]``).
    Certified: a bounded sweep (status 0), both sweeps of an unbounded one (3), and the forward
    sweep of one whose backward sweep failed (4 with ``info[s, 4]`` set).

    One LU factorisation per basis serves all its solves (of the block left once the basis's unit
    columns have solved for themselves): the dual of the objective
    ``c(theta) = cos(theta) L_0 + sgn sin(theta) L_1`` is ``y(theta) = cos(theta) y_0 + sgn
    sin(theta) y_1`` with ``B^T y_k = (L_k)_B``, and so are its reduced costs and its bound
    ``y . b``; two transposed solves and two passes over the columns give every sample.

    Its own compiled function, called after :func:`solve_batch`, rather than one that kernel
    calls: numba links (and LLVM optimises and emits again) a callee's code into every caller,
    and this is half of the simplex's code."""
    S, rows, m = A.shape
    # work arrays of the four array types the simplex allocates anyway (each np.zeros/np.empty/
    # np.full signature is one more numba implementation to compile on a first call); the
    # vectors are rows of three arrays (a row of a C array is a C vector, the same type), since
    # each allocation costs about as much as a small basis's solve
    fw = np.zeros((12, rows))
    rhs, cb0, cb1, x, y0, y1 = fw[0], fw[1], fw[2], fw[3], fw[4], fw[5]
    vr, xr, vr1, xr1 = fw[6], fw[7], fw[8], fw[9]
    acc_r, res_r = fw[10], fw[11]  # per-row sums of the sparse column passes; the residual
    iw = np.zeros((5, rows), dtype=np.int64)
    piv = iw[0]
    covered = iw[1]  # the stamp of the last basis whose unit columns cover the row
    ridx = iw[2]  # the uncovered rows
    cidx = iw[3]  # the basis positions of the other columns
    ccol = iw[4]  # ... and those columns (read by the block's gather and the sparse passes)
    mw = np.zeros((2, m))
    r0, r1 = mw[0], mw[1]
    sA = np.zeros((rows, m))
    lu = np.zeros((rows, rows))
    Mw = np.zeros((rows, rows))
    # the row of each unit column (see below), and sA by compressed columns: column j's non-zero
    # rows are nzrow[colptr[j]:colptr[j + 1]], in row order (a quadruped's torque row touches
    # one leg's forces: 10 of a column's 28 rows)
    unit_at = np.zeros(m + rows, dtype=np.int64)
    colptr = np.zeros(m + 1, dtype=np.int64)
    nzrow = np.zeros(rows * m, dtype=np.int64)
    tick = 0
    # the angle of the last sample and its cosine and sine (NaN: none yet)
    last_th, last_c, last_s = np.nan, 1.0, 0.0
    for s in range(S):
        status = info[s, 0]
        if not (status == 0 or status == 3 or (status == 4 and info[s, 4] == 1)):
            continue
        Ap, bp, Lp = A[s], b[s], L[s]
        scale = _absmax(Lp, _absmax(Ap, 1.0))  # as _tableau's
        for i in range(rows):
            cb0[i] = -1.0 if bp[i] < 0 else 1.0  # (the row signs, in a work vector set later)
            rhs[i] = abs(bp[i])
        # sA by compressed columns, and the row of each unit column of [sA | I] (a force limit's
        # slack, an artificial; one entry, exactly 1), else -1: a basis's unit columns solve for
        # themselves, so only the square block of its other columns and uncovered rows is
        # factorised (a quadruped with 24 torque rows: ~11 x 11, not 28 x 28); one pass builds
        # sA and its compressed columns
        nnz = 0
        for j in range(m):
            colptr[j] = nnz
            for i in range(rows):
                v = cb0[i] * Ap[i, j]
                sA[i, j] = v
                if v != 0.0:  # (NaN too: kept, as a dense product would keep it)
                    nzrow[nnz] = i
                    nnz += 1
            one = nnz - colptr[j] == 1 and sA[nzrow[nnz - 1], j] == 1.0
            unit_at[j] = nzrow[nnz - 1] if one else -1
        colptr[m] = nnz
        for i in range(rows):
            unit_at[m + i] = i
        for sweep in range(2 if status == 3 else 1):
            if sweep == 0:
                bases, angles, verts, keep, count, sgn = fb[s], fa[s], fv[s], fk[s], info[s, 1], 1.0
                last = TWO_PI if status == 0 else ends[s, 0]
            else:
                bases, angles, verts, keep, count, sgn = bb[s], ba[s], bv[s], bk[s], info[s, 2], -1.0
                last = ends[s, 3]
            worst = 0.0
            anywide = False
            for k in range(count):
                end = angles[k + 1] if k + 1 < count else last
                keep[k] = end - angles[k] > RANGE_TOL
                anywide = anywide or keep[k]
            if not anywide:
                keep[0] = True  # a sweep that turned unbounded where it started: its one optimal basis
            for k in range(count):
                if not keep[k]:
                    continue  # its vertex is never used
                # (a basis's rows covered by its unit columns are marked with a stamp of its own,
                # a count of the bases certified in this call, so that no loop clears the marks)
                tick += 1
                stamp = tick
                nc = 0
                singular = False
                for q in range(rows):
                    u = unit_at[bases[k, q]]
                    if u < 0:
                        cidx[nc] = q
                        ccol[nc] = bases[k, q]
                        nc += 1
                    elif covered[u] == stamp:
                        singular = True  # two unit columns on one row
                    else:
                        covered[u] = stamp
                # the basis's other columns (structural: an artificial is a unit column) are read
                # from sA, its unit columns never stored, only their rows: a quadruped's 28 x 28
                # basis is mostly slacks. Every sum below runs over a column's non-zero rows only,
                # in the dense loop's order: a skipped term is an exact zero (the operands are
                # finite, checked), which leaves a sum's value as it was
                nr = np.int64(0)  # not a literal 0: numba would compile the _lu calls for it too
                for i in range(rows):
                    # (and the two accumulators of the primal below set up in the same pass)
                    acc_r[i] = rhs[i]
                    res_r[i] = -rhs[i]
                    if covered[i] != stamp:
                        ridx[nr] = i
                        nr += 1
                if not singular and nr == nc:
                    for a in range(nr):
                        for c in range(nc):
                            Mw[a, c] = sA[ridx[a], ccol[c]]
                    singular = nr > 0 and not _lu(Mw, lu, piv, nr)
                else:
                    singular = True
                if not singular:
                    for a in range(nr):
                        vr[a] = rhs[ridx[a]]
                    if nr > 0:
                        _lu_solve(lu, piv, vr, xr, nr)
                    for c in range(nc):
                        if not np.isfinite(xr[c]):
                            singular = True  # (an overflowed solve certifies nothing)
                if singular:
                    verts[k, 0] = np.inf
                    verts[k, 1] = np.inf
                    worst = np.inf
                    continue
                # primal: the block for the other columns (solved above), then each unit column
                # from its own row
                for c in range(nc):
                    x[cidx[c]] = xr[c]
                    j = ccol[c]
                    for e in range(colptr[j], colptr[j + 1]):
                        i = nzrow[e]
                        if covered[i] == stamp:
                            acc_r[i] -= sA[i, j] * xr[c]
                # one pass over the basis positions, in their order: each unit column's value
                # from its row, the vertex L x, the primal bound -x, the residual B x - rhs as a
                # dense product would sum it (a unit column adds its x on its own row and an exact
                # zero elsewhere), the basic costs, and a unit column's dual (it fixes y_u)
                v0 = 0.0
                v1 = 0.0
                for q in range(rows):
                    j = bases[k, q]
                    u = unit_at[j]
                    if u >= 0:
                        x[q] = acc_r[u]
                    xq = x[q]
                    if j < m:
                        v0 += Lp[0, j] * xq
                        v1 += Lp[1, j] * xq
                        cb0[q] = Lp[0, j]
                        cb1[q] = Lp[1, j]
                    else:
                        cb0[q] = 0.0
                        cb1[q] = 0.0
                    worst = max(worst, -xq)
                    if u >= 0:
                        res_r[u] += xq
                        y0[u] = cb0[q]
                        y1[u] = cb1[q]
                    else:
                        for e in range(colptr[j], colptr[j + 1]):
                            i = nzrow[e]
                            res_r[i] += sA[i, j] * xq
                verts[k, 0] = v0
                verts[k, 1] = v1
                # dual: the block's transpose gives the duals of the uncovered rows
                for c in range(nc):  # (both objectives' duals in one pass)
                    acc = cb0[cidx[c]]
                    acd = cb1[cidx[c]]
                    j = ccol[c]
                    for e in range(colptr[j], colptr[j + 1]):
                        i = nzrow[e]
                        if covered[i] == stamp:
                            acc -= sA[i, j] * y0[i]
                            acd -= sA[i, j] * y1[i]
                    vr[c] = acc
                    vr1[c] = acd
                if nr > 0:
                    _lu_solve_t(lu, piv, vr, vr1, xr, xr1, nr)
                for a in range(nr):
                    y0[ridx[a]] = xr[a]
                    y1[ridx[a]] = xr1[a]
                    if not (np.isfinite(xr[a]) and np.isfinite(xr1[a])):
                        worst = np.inf  # (max() would pass over a NaN reduced cost)
                # one pass over the rows: the residual's bound, the rows with a non-zero dual (a
                # slack in the basis has none) and the dual bound y . b
                nz = 0
                yb0 = 0.0
                yb1 = 0.0
                for i in range(rows):
                    worst = max(worst, abs(res_r[i]))
                    if y0[i] != 0.0 or y1[i] != 0.0:
                        ridx[nz] = i
                        nz += 1
                    yb0 += y0[i] * rhs[i]
                    yb1 += y1[i] * rhs[i]
                for j in range(m):
                    u = unit_at[j]
                    if u >= 0:  # a unit column (a limit's slack): its one entry, the others exact zeros
                        r0[j] = Lp[0, j] - y0[u]
                        r1[j] = Lp[1, j] - y1[u]
                        continue
                    a0 = Lp[0, j]
                    a1 = Lp[1, j]
                    for e in range(nz):
                        i = ridx[e]
                        a0 -= y0[i] * sA[i, j]
                        a1 -= y1[i] * sA[i, j]
                    r0[j] = a0
                    r1[j] = a1
                # r_j(theta) = rho cos(theta - phi) is <= 0 on an arc of exactly half a turn, so being
                # <= 0 at samples less than half a turn apart means <= 0 between them: sample the arc
                # every quarter turn at most (an arc wider than half a turn is valid only for a point,
                # where every reduced cost vanishes)
                th0 = angles[k]
                th1 = angles[k + 1] if k + 1 < count else last
                pieces = max(1, int(np.ceil((th1 - th0) / (0.5 * np.pi))))
                for e in range(pieces + 1):
                    th = th0 + (th1 - th0) * e / pieces
                    # (an arc's last sample is most often the next basis's first: the same angle,
                    # whose cosine and sine are then not computed twice)
                    if th != last_th:
                        last_th = th
                        last_c = np.cos(th)
                        last_s = np.sin(th)
                    c0 = last_c
                    c1 = sgn * last_s
                    # (four running maxima, as _absmax: the same value as one)
                    w0 = worst
                    w1 = worst
                    w2 = worst
                    w3 = worst
                    j = 0
                    while j + 4 <= m:
                        v = c0 * r0[j] + c1 * r1[j]
                        w0 = v if v > w0 else w0
                        v = c0 * r0[j + 1] + c1 * r1[j + 1]
                        w1 = v if v > w1 else w1
                        v = c0 * r0[j + 2] + c1 * r1[j + 2]
                        w2 = v if v > w2 else w2
                        v = c0 * r0[j + 3] + c1 * r1[j + 3]
                        w3 = v if v > w3 else w3
                        j += 4
                    while j < m:
                        v = c0 * r0[j] + c1 * r1[j]
                        w0 = v if v > w0 else w0
                        j += 1
                    w0 = w1 if w1 > w0 else w0
                    w2 = w3 if w3 > w2 else w2
                    worst = w2 if w2 > w0 else w0
                    # weak duality bounds the support by y . b; it must equal the vertex's c . v, which a
                    # near-singular basis (huge y, tiny residual) can miss by |y| times that residual
                    worst = max(worst, abs(c0 * yb0 + c1 * yb1 - (c0 * v0 + c1 * v1)))
            ends[s, 6] = worst if sweep == 0 else max(ends[s, 6], worst)
        if status == 0:
            # the certified vertices of a bounded sweep to the front of fv[s], dropping repeats
            # and the return to the first one (closer than 1e-10 of the scale: noise normals)
            verts, keep, tol = fv[s], fk[s], 1e-10 * scale
            nv = 0
            for k in range(info[s, 1]):
                if not keep[k]:
                    continue
                if nv > 0:
                    vx, vy = verts[k, 0], verts[k, 1]
                    if abs(vx - verts[nv - 1, 0]) <= tol and abs(vy - verts[nv - 1, 1]) <= tol:
                        continue
                    if abs(vx - verts[0, 0]) <= tol and abs(vy - verts[0, 1]) <= tol:
                        continue
                verts[nv, 0] = verts[k, 0]
                verts[nv, 1] = verts[k, 1]
                nv += 1
            info[s, 2] = nv

