"""Compiled support solves for exact Coulomb cones with linear force limits: a log-barrier term
per limit row on the dual of :mod:`stance3d.exact.barrier`.

With the limits ``G f <= h`` (:mod:`stance3d.limits`) written in the local forces of
:mod:`stance3d.exact.data` as ``sum_i R_ji . w_i <= h_j`` (``R_ji = J_i G_j,i`` per unit ``|f|``,
each row scaled to unit largest entry, :func:`local_rows`), the support value ``h(c) + c .
offset`` of the limited section is

    primal   h(c) = max  c . sum_i E_i^T w_i   s.t.  sum_i B_i^T w_i = b,
                                                   sum_i R_ji . w_i <= h_j,   w_i in Q,
    dual            min  b . y + h . z         s.t.  u_i(y, z) = B_i y + sum_j z_j R_ji - E_i c in Q,
                                                   z >= 0                      ((y, z) in R^(4 + r)).

Weak duality: for feasible ``w`` and ``(y, z)``, ``c . sum E_i^T w_i = b . y + z . (sum R w) -
sum_i u_i . w_i <= b . y + h . z``, so a dual point with every ``u_i`` strictly inside ``Q`` and
``z >= 0`` certifies the half-plane ``c . x <= b . y + h . z + c . offset`` of the limited
section, and primal forces in the cones, in equilibrium and within every row give a point of
it. The multiplier ``z_j`` is the rate at which the support grows with ``h_j``: the rows with
``z_j > 0`` at a direction's optimum are the limits that bind there.

The sign constraint ``z_j >= 0`` is written as a degenerate cone ``(z_j, 0, 0) in Q``, whose
barrier ``-log z_j^2`` is the log-barrier term of the row: the stacked problem then has ``k + r``
cones over ``n = 4 + r`` variables and the Newton kernels of :mod:`stance3d.exact.barrier`
(``centre``, ``newton_primal``, ``project``, ``cone_violation``) solve it unchanged; the row's
"force" in the Newton primal is the row's slack ``h_j - sum_i R_ji . w_i``. The barrier parameter
is ``2 (k + r)``, so the central-path gap is ``2 (k + r) / t``. Certification re-checks every
answer as there: ``u_i`` in double-double (:func:`row_margin`), ``z`` exactly positive, the
value rounded up (:func:`row_value`); the forces projected on the equations and checked in the
cones and the rows (:func:`row_violation`). Phase I maximises a common margin ``s`` over the
cones and the multipliers (``u_i - s e0 in Q``, ``z_j >= s``) from ``z = 1``.

Sections that are unbounded with the limits are not solved here (:mod:`stance3d.exact.limited`
brackets them by polyhedral cones instead): phase I reports no strictly feasible dual as
UNDECIDED, with no ray.
"""

from __future__ import annotations

import math

import numpy as np

from stance2d.jit import kernel

from .barrier import (
    EMPTY,
    EQUATION_TOL,
    FINAL_DECREMENT,
    OK,
    PRIMAL_TOL,
    RUNAWAY,
    START_MARGIN,
    UNDECIDED,
    batch_outputs,
    centre,
    cone_violation,
    dd_add,
    dd_mul,
    fill_g,
    margins,
    newton_primal,
    point_of,
    project,
    two_prod,
    work_arrays,
)

# rows: sum_i R_ji . w_i - h_j <= ROW_TOL (1 + |h_j| + the magnitude of the terms) after the
# final projection (the cones' PRIMAL_TOL, for the rows)
ROW_TOL = 1e-12
# relative rounding of h (h / |F| / row size, computed in floating point) covered in the
# certified value of each half-plane
H_ROUNDING = 4.0 * np.finfo(float).eps


@kernel(error_model="numpy")
def stacked_matrix(B, R):
    """``M`` ``(k + r, 3, 4 + r)``: the contacts' ``[B_i | R_i^T]`` and one degenerate cone
    ``(z_j, 0, 0)`` per row (module docstring)."""
    k = B.shape[0]
    r = R.shape[0]
    n = 4 + r
    M = np.zeros((k + r, 3, n))
    for i in range(k):
        for a in range(3):
            for q in range(4):
                M[i, a, q] = B[i, a, q]
            for j in range(r):
                M[i, a, 4 + j] = R[j, i, a]
    for j in range(r):
        M[k + j, 0, 4 + j] = 1.0
    return M


@kernel(error_model="numpy")
def row_margin(B, E, R, c, x):
    """Certified margin of the dual point ``x = (y, z)`` for direction ``c``: ``-inf`` unless
    every ``z_j > 0``; else the smallest ``(u0^2 - |u_t|^2 - error bound) / |u|^2`` over the
    contacts, ``u_i = B_i y + sum_j z_j R_ji - E_i c`` in double-double (as
    :func:`stance3d.exact.barrier.dual_margin`). A certificate when positive."""
    k = B.shape[0]
    r = R.shape[0]
    for j in range(r):
        if not (x[4 + j] > 0.0):
            return -np.inf
    worst = np.inf
    hs = np.empty(3)
    ls = np.empty(3)
    for i in range(k):
        mag = 0.0
        for a in range(3):
            h, l = 0.0, 0.0
            for q in range(4):
                p, e = two_prod(B[i, a, q], x[q])
                h, l = dd_add(h, l, p)
                h, l = dd_add(h, l, e)
                mag = max(mag, abs(p))
            for j in range(r):
                p, e = two_prod(R[j, i, a], x[4 + j])
                h, l = dd_add(h, l, p)
                h, l = dd_add(h, l, e)
                mag = max(mag, abs(p))
            for q in range(2):
                p, e = two_prod(-E[i, a, q], c[q])
                h, l = dd_add(h, l, p)
                h, l = dd_add(h, l, e)
                mag = max(mag, abs(p))
            hs[a] = h
            ls[a] = l
        if not (hs[0] > 0.0):
            return -np.inf
        d, dl = dd_mul(hs[0], ls[0], hs[0], ls[0])
        for a in (1, 2):
            s, sl = dd_mul(hs[a], ls[a], hs[a], ls[a])
            d, dl = dd_add(d, dl, -s)
            d, dl = dd_add(d, dl, -sl)
        # each u within ~(n + 2) 2^-104 of its terms' largest magnitude times their count
        terms = 6.0 + r
        size = abs(hs[0]) + abs(hs[1]) + abs(hs[2])
        err = 2.0 * size * (terms * 1e-30 * mag) + 1e-29 * size * size + 1e-300
        m = (d + dl - err) / (size * size + 1e-300)
        if not (m > -np.inf):
            return -np.inf
        worst = min(worst, m)
    return worst


@kernel(error_model="numpy")
def row_value(b, hr, off, c, x):
    """``b . y + h . z + c . offset`` in double-double, raised by the rounding of ``h``
    (``H_ROUNDING`` of ``|h_j z_j|``) and rounded up: an upper bound of the certified
    half-plane's offset."""
    h, l = 0.0, 0.0
    slack = 0.0
    for q in range(4):
        p, e = two_prod(b[q], x[q])
        h, l = dd_add(h, l, p)
        h, l = dd_add(h, l, e)
    for j in range(hr.shape[0]):
        p, e = two_prod(hr[j], x[4 + j])
        h, l = dd_add(h, l, p)
        h, l = dd_add(h, l, e)
        slack += abs(p)
    for j in range(2):
        p, e = two_prod(c[j], off[j])
        h, l = dd_add(h, l, p)
        h, l = dd_add(h, l, e)
    v = (h + l) + H_ROUNDING * slack
    return np.nextafter(np.nextafter(v, np.inf), np.inf)


@kernel(error_model="numpy")
def row_violation(R, hr, w):
    """``max_j (sum_i R_ji . w_i - h_j) / (1 + |h_j| + magnitude of the terms)`` (``-inf`` for no
    rows; NaN gives inf)."""
    worst = -np.inf
    for j in range(R.shape[0]):
        s = -hr[j]
        mag = 1.0 + abs(hr[j])
        for i in range(R.shape[1]):
            for a in range(3):
                s += R[j, i, a] * w[i, a]
                mag += abs(R[j, i, a] * w[i, a])
        v = s / mag
        if v != v:
            return np.inf
        worst = max(worst, v)
    return worst


@kernel(error_model="numpy")
def _phase1(M, E, c, M5, g5, x5, W5, u):
    """Maximise the common margin ``s``: ``u_i(y, z) - s e0 in Q``, ``z_j - s >= 0``, ``s <= 1``,
    from ``y = 0``, ``z = 1``. Returns (status, steps): OK with ``x5[:n]`` strictly dual feasible
    as soon as ``s > 0``; UNDECIDED when the optimum is found below zero (no strictly feasible
    dual: an unbounded direction) or not decided."""
    K, _, n = M.shape
    k = E.shape[0]
    fill_g(E, c, g5)
    for i in range(K + 1):
        for a in range(3):
            for q in range(n + 1):
                M5[i, a, q] = 0.0
            if i >= k:
                g5[i, a] = 0.0
    for i in range(K):
        for a in range(3):
            for q in range(n):
                M5[i, a, q] = M[i, a, q]
        M5[i, 0, n] = -1.0
    M5[K, 0, n] = -1.0  # the cap u0 = 1 - s (see barrier._phase1)
    g5[K, 0] = -1.0
    for q in range(4):
        x5[q] = 0.0
    for q in range(4, n):
        x5[q] = 1.0
    s0 = np.inf
    for i in range(K):
        s = -g5[i, 0]
        t0, t1 = -g5[i, 1], -g5[i, 2]
        for q in range(n):
            s += M[i, 0, q] * x5[q]
            t0 += M[i, 1, q] * x5[q]
            t1 += M[i, 2, q] * x5[q]
        s0 = min(s0, s - math.hypot(t0, t1))
    x5[n] = min(s0, 1.0) - 1.0
    cost = np.zeros(n + 1)
    cost[n] = -1.0
    t = 1.0
    steps = 0
    at_t = 0
    stalled = 0
    size = 0.0
    while steps < 800 and t <= 1e14:
        # the cap as np.int64, as in the solve below: one compiled centre, not one per literal cap
        _, lam2, conv = centre(M5, g5, cost, x5, n + 1, t, np.int64(1), 1e-10, W5)
        steps += 1
        at_t += 1
        if x5[n] > 0.0 and margins(M, g5, x5, n, u) > START_MARGIN:
            return OK, steps
        grown = 0.0
        for q in range(n):
            grown = max(grown, abs(x5[q]))
        stalled = stalled + 1 if (lam2 >= 0.25 and grown > 1.5 * size) else 0
        size = grown
        if conv or at_t >= 40:
            if x5[n] + 2.0 * (K + 1) / t < 0.0 and t > 10.0:
                return UNDECIDED, steps  # certified: no strictly feasible dual
            t *= 10.0
            at_t = 0
        elif stalled >= 4:
            t *= 10.0
            stalled = 0
            at_t = 0
    return UNDECIDED, steps


@kernel(error_model="numpy")
def _solve_one(B, E, R, M, b, hr, cost, off, c, x, warm, t_final, ws, d, status, outer, P, Wf, X, steps):
    """One support direction into row ``d`` of the outputs (as ``barrier._solve_one``); returns
    whether both sides were certified within the path's gap."""
    g, g5, M5, x5, W5, W, out, outlo, w, wlo, wm, u = ws
    K, _, n = M.shape
    k = B.shape[0]
    if not warm:
        st, s1 = _phase1(M, E, c, M5, g5, x5, W5, u)
        steps[d] += s1
        status[d] = st
        if st != OK:
            return False
        for q in range(n):
            x[q] = x5[q]
        t = 1.0
    else:
        t = t_final
    for i in range(K):
        for a in range(3):
            g[i, a] = 0.0
    fill_g(E, c, g)
    have_lo = False
    while True:
        t = min(t, t_final)
        it, _, _ = centre(M, g, cost, x, n, t, np.int64(80), FINAL_DECREMENT if t >= t_final else 1e-2, W)
        steps[d] += it
        lin = 0.0
        for q in range(n):
            lin += cost[q] * x[q]
        if lin < -RUNAWAY:
            # b.y + h.z -> -inf along strictly feasible duals: no forces balance the wrench within
            # the limits; the half-plane is still a certificate (opposite ones leave nothing)
            status[d] = EMPTY
            for q in range(n):
                X[d, q] = x[q]
            if row_margin(B, E, R, c, x) > 0.0:
                outer[d] = row_value(b, hr, off, c, x)
                return True
            return False
        if t >= t_final:
            break
        if t * 1000.0 >= t_final and not have_lo:
            newton_primal(M, g, cost, x, n, t, W, outlo, False)
            for i in range(k):
                for a in range(3):
                    wlo[i, a] = outlo[i, a]
            project(B, b, wlo)
            have_lo = cone_violation(B, wlo) <= 0.0 and row_violation(R, hr, wlo) <= 0.0
        t *= 100.0
    status[d] = OK
    if row_margin(B, E, R, c, x) > 0.0:
        outer[d] = row_value(b, hr, off, c, x)
    for q in range(n):
        X[d, q] = x[q]
    newton_primal(M, g, cost, x, n, t, W, out, False)
    for i in range(k):
        for a in range(3):
            w[i, a] = out[i, a]
    res = project(B, b, w)
    v = max(cone_violation(B, w) / PRIMAL_TOL, row_violation(R, hr, w) / ROW_TOL)
    if v > 1.0 and have_lo:
        # pull towards the more interior primal of a lower t (both satisfy the equations)
        th = 1e-6
        while th <= 1.0:
            for i in range(k):
                for a in range(3):
                    wm[i, a] = (1.0 - th) * w[i, a] + th * wlo[i, a]
            vm = max(cone_violation(B, wm) / PRIMAL_TOL, row_violation(R, hr, wm) / ROW_TOL)
            if vm <= 1.0:
                for i in range(k):
                    for a in range(3):
                        w[i, a] = wm[i, a]
                v = vm
                break
            th *= 10.0
    if v <= 1.0 and res <= EQUATION_TOL:
        for i in range(k):
            for a in range(3):
                Wf[d, i, a] = w[i, a]
        p = point_of(E, off, w)
        P[d, 0] = p[0]
        P[d, 1] = p[1]
    if not (math.isfinite(outer[d]) and v <= 1.0 and res <= EQUATION_TOL):
        return False
    return outer[d] - (c[0] * P[d, 0] + c[1] * P[d, 1]) <= 20.0 * K / t_final


@kernel(error_model="numpy")
def row_support_batch(B, E, R, b, hr, off, C, X0, warm, t_final):
    """Certified support data of the limited section for directions ``C`` ``(D, 2)`` (unit).

    ``B``, ``E``, ``b``, ``off`` as :func:`stance3d.exact.barrier.support_batch`; ``R`` ``(r, k, 3)``
    and ``hr`` ``(r,)`` the rows ``sum_i R_ji . w_i <= hr_j``. ``X0`` ``(D, 4 + r)`` strictly
    dual-feasible starts where ``warm`` (else phase I; a warm start that does not certify both
    sides is redone cold). Returns ``status`` (D,) in {OK, UNDECIDED, EMPTY}; ``outer`` (D,)
    certified upper bounds of ``c . x`` (inf without one); ``P`` (D, 2) certified points (NaN
    without one); ``Wf`` (D, k, 3) their local forces; ``X`` (D, 4 + r) the dual points
    ``(y, z)``; ``rays`` (D, 2) all NaN (no rays here); ``steps`` (D,) Newton steps."""
    D = C.shape[0]
    k = B.shape[0]
    r = R.shape[0]
    n = 4 + r
    K = k + r
    M = stacked_matrix(B, R)
    cost = np.empty(n)
    for q in range(4):
        cost[q] = b[q]
    for j in range(r):
        cost[4 + j] = hr[j]
    status, outer, P, Wf, X, rays, steps = batch_outputs(D, k, n)
    ws = (np.zeros((K, 3)), np.zeros((K + 1, 3)), np.zeros((K + 1, 3, n + 1)), np.empty(n + 1),
          work_arrays(K + 1, n + 1), work_arrays(K, n), np.zeros((K, 3)), np.zeros((K, 3)), np.zeros((k, 3)),
          np.zeros((k, 3)), np.zeros((k, 3)), np.zeros((K, 3)))
    x = np.empty(n)
    for d in range(D):
        for q in range(n):
            x[q] = X0[d, q]
        done = _solve_one(B, E, R, M, b, hr, cost, off, C[d], x, warm[d], t_final, ws, d, status, outer, P,
                          Wf, X, steps)
        if warm[d] and not done:
            outer[d] = np.inf
            P[d, 0] = np.nan
            P[d, 1] = np.nan
            # cold: ``not warm[d]`` (False here) keeps the flag's type that of the first call (a
            # literal False would compile _solve_one a second time)
            _solve_one(B, E, R, M, b, hr, cost, off, C[d], x, not warm[d], t_final, ws, d, status, outer, P,
                       Wf, X, steps)
    return status, outer, P, Wf, X, rays, steps


__all__ = ["H_ROUNDING", "ROW_TOL", "row_margin", "row_support_batch", "row_value", "row_violation",
           "stacked_matrix"]
