"""Compiled support solves for exact Coulomb cones: a log-barrier method on the small dual.

Contact ``i`` in local coordinates ``w_i = (w0, w1, w2)`` has world force ``f_i = J_i^T w_i`` with
``J_i = [n_i; mu_i t1_i; mu_i t2_i]``, so ``f_i`` is in its Coulomb cone iff ``w_i`` is in the
Lorentz cone ``Q = {w0 >= |(w1, w2)|}`` (``mu_i = 0`` gives ``f_i = w0 n_i``, the ray, with no
``1 / mu``). With ``B_i`` ``(3, 4)`` and ``E_i`` ``(3, 2)`` from :mod:`stance3d.exact.section` the support
value of the section in direction ``c`` is ``h(c) + c . offset`` where

    primal   h(c) = max  c . sum_i E_i^T w_i   s.t.  sum_i B_i^T w_i = b,   w_i in Q,
    dual            min  b . y                 s.t.  u_i(y) = B_i y - E_i c in Q   (y in R^4)

(``Q`` is self-dual). Any ``y`` with every ``u_i`` strictly inside ``Q`` bounds ``h(c)`` from above
(weak duality); any ``w`` inside the cones with ``sum B_i^T w_i = b`` gives a point of the section.
Both are re-checked here in floating point with margins, so a side is never decided by a solver
tolerance. The barrier ``t b.y - sum_i log(u0^2 - |u_t|^2)`` has parameter 2 per cone: at its
minimiser the gap is ``2k / t``.

Everything is allocation-free per Newton step (work arrays are made once per batch); ``n`` is 4
for a support solve and 5 for phase I (a common margin ``s``: ``u_i - s e0 in Q``).
"""

from __future__ import annotations

import math

import numpy as np

from stance2d.jit import kernel

# A dual point certifies a half-plane when dual_margin(...) > DUAL_MARGIN: u = B y - E c and
# u0^2 - |u_t|^2 are evaluated in double-double arithmetic and must stay positive after
# subtracting a bound on that evaluation's error. (Degenerate sections -- a point or a segment,
# whose forces sit at cone apexes -- have no dual optimum: the duals grow to 1e8 and u is a
# difference of such numbers, far below what plain double precision could certify.)
DUAL_MARGIN = 0.0
# plain-double margin (u0 - |u_t|) / (1 + magnitude of the terms) at which phase I stops
START_MARGIN = 1e-13
# primal cones: |w_t| - w0 <= PRIMAL_TOL * max_j w0_j after the final projection
PRIMAL_TOL = 1e-12
# equilibrium: |sum B_i^T w_i - b| <= EQUATION_TOL (1 + |b|) after it
EQUATION_TOL = 1e-12

OK, UNBOUNDED, UNDECIDED, EMPTY = 0, 1, 2, 3
# (the kernels write min/max of two floats as conditional expressions, with the builtins' result
# -- min(a, b) is b if b < a else a -- but without compiling numba's builtin min/max implementation
# for each tuple type on a first call)
# internal: phase I stopped where a primal ray may certify the direction unbounded; the batch's
# wrapper resumes it in a kernel of its own (_phase1_rays) and never returns it
RAY = 4
# how a direction's solve starts (_support_kernel): phase I, a warm dual start at t_warm, or a
# strictly feasible dual from a resumed phase I at t = 1
COLD, WARM, STARTED = 0, 1, 2
# m: a dual objective this far below zero means it is unbounded (no forces balance the wrench);
# the half-plane is kept, and opposite ones (h(c) + h(-c) >= 0 for any non-empty set) then
# certify emptiness
RUNAWAY = 1e6
# Newton decrement^2 at which the last stage stops: the certificates do not need centring, and
# off-centre the gap grows by ~sqrt(2k) lambda / t only. At lambda^2 = 0.1 (inside Newton's
# quadratic region, lambda < 0.38) that is 11% of the central 2k / t at k = 4 (whose gaps are
# tol / 10), and the Newton primal stays well inside the cones (it is inside for lambda < 1):
# 16% fewer Newton steps than at 1e-4 on bench_3d_exact's k = 4 stances, with the same
# directions and bounds
FINAL_DECREMENT = 1e-1
# Newton steps a warm start gets at the final t before it is restarted staged from
# WARM_RESTART * t_final (see _support_kernel)
WARM_STEPS = 25
WARM_RESTART = 1e-4


@kernel(error_model="numpy")
def _fill_g(E, c, g):
    for i in range(E.shape[0]):
        for r in range(3):
            g[i, r] = E[i, r, 0] * c[0] + E[i, r, 1] * c[1]


@kernel(error_model="numpy")
def _margins(M, g, x, n, u):
    """``u_i = M_i x - g_i`` (first ``n`` columns of M); the smallest scaled cone margin."""
    worst = np.inf
    for i in range(M.shape[0]):
        mag = 0.0
        for r in range(3):
            s = -g[i, r]
            a = abs(g[i, r])
            for q in range(n):
                s += M[i, r, q] * x[q]
                a += abs(M[i, r, q] * x[q])
            u[i, r] = s
            mag += a
        m = (u[i, 0] - math.hypot(u[i, 1], u[i, 2])) / (1.0 + mag)
        if m < worst:
            worst = m
    return worst


@kernel(error_model="numpy")
def _value(M, g, cost, x, n, t, u):
    """Barrier objective at x, filling u (inf outside the open cones)."""
    f = 0.0
    for q in range(n):
        f += t * cost[q] * x[q]
    for i in range(M.shape[0]):
        for r in range(3):
            s = -g[i, r]
            for q in range(n):
                s += M[i, r, q] * x[q]
            u[i, r] = s
        d = u[i, 0] * u[i, 0] - u[i, 1] * u[i, 1] - u[i, 2] * u[i, 2]
        if u[i, 0] <= 0.0 or d <= 0.0:
            return np.inf
        f -= math.log(d)
    return f


@kernel(error_model="numpy")
def _derivatives(M, g, cost, x, n, t, u, grad, H, G, jb, build):
    """Gradient and Hessian of the barrier objective at x (u already filled). The Hessian of
    cone i is ``M_i^T (-2 R / d + 4 (Ru)(Ru)^T / d^2) M_i``: ``G_i = M_i^T R M_i`` ``(k, n, n)``
    (upper triangle) does not depend on x and is built when ``build`` (once per
    :func:`_centre`), and ``jb`` ``(n,)`` holds ``M_i^T R u`` -- the same products and sums as
    forming every entry from M (the same rounding), in a third of the work."""
    k = M.shape[0]
    if build:
        for i in range(k):
            for p in range(n):
                a0, a1, a2 = M[i, 0, p], M[i, 1, p], M[i, 2, p]
                for q in range(p, n):
                    G[i, p, q] = a0 * M[i, 0, q] - a1 * M[i, 1, q] - a2 * M[i, 2, q]
    for p in range(n):
        grad[p] = t * cost[p]
        for q in range(n):
            H[p, q] = 0.0
    for i in range(k):
        d = u[i, 0] * u[i, 0] - u[i, 1] * u[i, 1] - u[i, 2] * u[i, 2]
        j0, j1, j2 = u[i, 0], -u[i, 1], -u[i, 2]  # R u
        s2 = 2.0 / d
        s4 = 4.0 / (d * d)
        for p in range(n):
            ap = M[i, 0, p] * j0 + M[i, 1, p] * j1 + M[i, 2, p] * j2
            jb[p] = ap
            grad[p] -= s2 * ap
        for p in range(n):
            for q in range(p, n):
                H[p, q] += -s2 * G[i, p, q] + s4 * jb[p] * jb[q]
    for p in range(n):
        for q in range(p):
            H[p, q] = H[q, p]


@kernel(error_model="numpy")
def _solve_spd(H, rhs, n, L, out):
    """Solve ``H out = rhs`` by Cholesky with a relative ridge (singular for one or two contacts,
    whose dual has directions that change no u); grows the ridge 100-fold (up to 30 times) while
    a pivot fails."""
    tr = 0.0
    for p in range(n):
        tr += H[p, p]
    ridge = 1e-14 * tr + 1e-300
    ok = False
    for tries in range(31):
        if tries > 0:
            ridge *= 100.0
        ok = True
        for p in range(n):
            for q in range(p + 1):
                s = H[p, q]
                for r in range(q):
                    s -= L[p, r] * L[q, r]
                if p == q:
                    s += ridge
                    if s <= 0.0:
                        ok = False
                        break
                    L[p, p] = math.sqrt(s)
                else:
                    L[p, q] = s / L[q, q]
            if not ok:
                break
        if ok:
            break
    if not ok:
        return False
    for p in range(n):
        s = rhs[p]
        for r in range(p):
            s -= L[p, r] * out[r]
        out[p] = s / L[p, p]
    for p in range(n - 1, -1, -1):
        s = out[p]
        for r in range(p + 1, n):
            s -= L[r, p] * out[r]
        out[p] = s / L[p, p]
    return True


@kernel(error_model="numpy")
def _centre(M, g, cost, x, n, t, maxit, tol, W):
    """Damped Newton on the barrier objective from a strictly feasible x (updated in place).
    ``W`` is the work tuple. Returns (steps, lambda^2, converged)."""
    u, un, grad, H, L, dx, xn, G = W
    f0 = _value(M, g, cost, x, n, t, u)
    for it in range(1, maxit + 1):
        _derivatives(M, g, cost, x, n, t, u, grad, H, G, xn, it == 1)  # xn: scratch until the line search
        for p in range(n):
            grad[p] = -grad[p]
        if not _solve_spd(H, grad, n, L, dx):
            return it, np.inf, False
        lam2 = 0.0
        for p in range(n):
            lam2 += grad[p] * dx[p]
        if lam2 < tol:
            return it, lam2, True
        alpha = 1.0
        while True:
            for p in range(n):
                xn[p] = x[p] + alpha * dx[p]
            fn = _value(M, g, cost, xn, n, t, un)
            if fn <= f0 - 0.25 * alpha * lam2:
                break
            alpha *= 0.5
            if alpha < 1e-12:
                return it, lam2, False
        for p in range(n):
            x[p] = xn[p]
        for i in range(M.shape[0]):
            for r in range(3):
                u[i, r] = un[i, r]
        f0 = fn
        lin = 0.0
        for p in range(n):
            lin += cost[p] * x[p]
        if lin < -RUNAWAY:
            return it, lam2, False
    return maxit, lam2, False


@kernel(error_model="numpy")
def _work(k, n):
    return (np.empty((k, 3)), np.empty((k, 3)), np.empty(n), np.empty((n, n)), np.empty((n, n)),
            np.empty(n), np.empty(n), np.empty((k, n, n)))


@kernel(error_model="numpy")
def _phase1_start(B, E, c, M5, g, x5, state, fresh):
    """Set up phase I for direction ``c``: the stacked ``M5`` ``(k + 1, 3, 5)`` and ``g``, and when
    ``fresh`` the start ``x5`` (y = 0 and the margin s of y = 0) and the loop ``state`` (see
    :func:`_phase1_run`)."""
    k = B.shape[0]
    _fill_g(E, c, g)
    s0 = np.inf
    for i in range(k):
        for r in range(3):
            for q in range(4):
                M5[i, r, q] = B[i, r, q]
            M5[i, r, 4] = 0.0
        M5[i, 0, 4] = -1.0
        m = -g[i, 0] - math.hypot(g[i, 1], g[i, 2])
        s0 = m if m < s0 else s0
    # one more "cone" u0 = 1 - s caps s: without it, directions along which every u_i grows
    # (a contact with no lever arm) make the margin unbounded and Newton runs off to 1e13
    for r in range(3):
        for q in range(5):
            M5[k, r, q] = 0.0
        g[k, r] = 0.0
    M5[k, 0, 4] = -1.0
    g[k, 0] = -1.0
    if not fresh:
        return
    for q in range(4):
        x5[q] = 0.0
    x5[4] = (1.0 if 1.0 < s0 else s0) - 1.0
    state[0] = 1.0  # t
    for q in range(1, 5):
        state[q] = 0.0  # steps, steps at this t, stalled steps, size of y


@kernel(error_model="numpy")
def _phase1_run(B, M5, g, x5, W5, cost5, state):
    """Maximise the common margin s: ``u_i(y) - s e0 in Q``, from ``x5`` and the loop ``state``
    ``(t, steps, steps at t, stalled steps, size of y)`` (updated). Returns OK with ``x5[:4]``
    strictly dual feasible as soon as s > 0; UNDECIDED after 800 steps or past t = 1e14 (margin
    ~ 0: a boundary direction); RAY when the optimum is certified negative (below s + 2(k+1)/t
    < 0), where a primal ray may certify the direction unbounded (:func:`_phase1_rays`, which
    resumes from the state: a kernel of its own, so that the batches that never meet one do
    not compile it)."""
    k = B.shape[0]
    t, steps, size = state[0], np.int64(state[1]), state[4]
    at_t, stalled = np.int64(state[2]), np.int64(state[3])
    u = W5[0]
    status = UNDECIDED
    while steps < 800 and t <= 1e14:
        # single Newton steps, checking s after each: s > 0 is all that is needed. Without a
        # centre (a dual direction along which every cone's u grows, which makes every
        # direction strictly feasible) the steps double y forever at a fixed t, so t grows after
        # a few steps that run away like that (or after 40 steps at one t)
        # numba compiles a function once per literal argument value: n = 5 (and 4 in the support
        # solves) stays literal, its loops unrolled (~30% faster solves), while iteration caps,
        # rows and work sizes pass as np.int64 so that each of those compiles once (seconds of a
        # fresh first call)
        _, lam2, conv = _centre(M5, g, cost5, x5, 5, t, np.int64(1), 1e-10, W5)
        steps += 1
        at_t += 1
        if x5[4] > 0.0 and _margins(B, g, x5, 4, u) > START_MARGIN:
            status = OK
            break
        grown = 0.0
        for q in range(4):
            v = abs(x5[q])
            grown = v if v > grown else grown
        stalled = stalled + 1 if (lam2 >= 0.25 and grown > 1.5 * size) else 0
        size = grown
        if conv or at_t >= 40:
            # the optimum is below s + 2(k+1)/t; a primal ray certifies it negative
            if x5[4] + 2.0 * (k + 1) / t < 0.0 and t > 10.0:
                status = RAY
                break
            t *= 10.0
            at_t = 0
        elif stalled >= 4:
            t *= 10.0
            stalled = 0
            at_t = 0
    state[0], state[1], state[2], state[3], state[4] = t, steps, at_t, stalled, size
    return status


@kernel(error_model="numpy")
def _phase1(B, E, c, M5, g, x5, W5, ray_w, cost5, state, fresh):
    """Phase I with its ray certificates, from the start (``fresh``) or from ``x5`` and
    ``state`` where :func:`_phase1_run` stopped with RAY. Returns (status, steps): OK with
    ``x5[:4]`` strictly dual feasible; UNBOUNDED when the optimum is certified negative by a
    primal ray (``ray_w``: ``w_i in Q``, ``sum B_i^T w_i = 0``, ``c . sum E_i^T w_i > 0``, a
    recession direction of the section); UNDECIDED otherwise (margin ~ 0: a boundary
    direction). ``steps``: phase I's Newton steps in all."""
    _phase1_start(B, E, c, M5, g, x5, state, fresh)
    status = _phase1_run(B, M5, g, x5, W5, cost5, state) if fresh else RAY
    extra = 0
    while status == RAY:
        t = state[0]
        if _phase1_ray(B, E, c, M5, g, x5, t, W5, ray_w):
            extra = _sharpen_ray(B, E, c, M5, g, x5, t, W5, ray_w)
            status = UNBOUNDED
            break
        state[0] = 10.0 * t  # no ray: on to the next t, as when the optimum is not certified
        state[2] = 0.0
        status = _phase1_run(B, M5, g, x5, W5, cost5, state)
    return status, np.int64(state[1]) + extra


@kernel(error_model="numpy")
def _phase1_rays(B, E, sid, C, X5, S5):
    """:func:`_phase1` resumed for the directions ``C`` ``(n, 2)`` (stances ``sid``) where the
    support batch stopped with RAY, from their ``x5`` and loop states ``X5``, ``S5`` ``(n, 5)``.
    Returns their status, dual starts ``(n, 4)`` (where OK), phase-I steps, and unit recession
    directions ``(n, 2)`` (NaN unless UNBOUNDED)."""
    n = C.shape[0]
    k = B.shape[1]
    M5, g5, x5 = np.empty((k + 1, 3, 5)), np.empty((k + 1, 3)), np.empty(5)
    W5, ray_w, cost5, state = _work(k + 1, np.int64(5)), np.empty((k + 1, 3)), np.zeros(5), np.empty(5)
    cost5[4] = -1.0
    status = np.empty(n, dtype=np.int64)
    Y = np.zeros((n, 4))
    steps = np.empty(n, dtype=np.int64)
    rays = np.full((n, 2), np.nan)
    for j in range(n):
        s = sid[j]
        for q in range(5):
            x5[q] = X5[j, q]
            state[q] = S5[j, q]
        st, n1 = _phase1(B[s], E[s], C[j], M5, g5, x5, W5, ray_w, cost5, state, False)
        status[j] = st
        steps[j] = n1
        if st == OK:
            for q in range(4):
                Y[j, q] = x5[q]
        elif st == UNBOUNDED:
            r = point_of(E[s], np.zeros(2), ray_w[:k])
            nr = math.hypot(r[0], r[1])
            if nr > 0.0:
                rays[j, 0] = r[0] / nr
                rays[j, 1] = r[1] / nr
    return status, Y, steps, rays


@kernel(error_model="numpy")
def _sharpen_ray(B, E, c, M5, g, x5, t, W5, ray_w):
    """Follow the phase-I path to t = 1e13 so that the certified ray approaches the maximiser
    of c . ray (near the edge of the recession cone's polar that is the recession cone's extreme
    ray, which the gap at the window edge depends on); keeps the last ray that certifies."""
    cost = np.zeros(5)
    cost[4] = -1.0
    keep = ray_w.copy()
    steps = 0
    while t < 1e13:
        t *= 10.0
        it, _, conv = _centre(M5, g, cost, x5, 5, t, np.int64(60), 1e-10, W5)
        steps += it
        if not conv or not _phase1_ray(B, E, c, M5, g, x5, t, W5, ray_w):
            break
        # entry by entry: a slice assignment from an array compiles numba's shape-mismatch
        # error message (string formatting, seconds of a fresh first call)
        for i in range(keep.shape[0]):
            for r in range(3):
                keep[i, r] = ray_w[i, r]
    for i in range(keep.shape[0]):
        for r in range(3):
            ray_w[i, r] = keep[i, r]
    return steps


@kernel(error_model="numpy")
def _newton_primal(M, g, cost, x, n, t, W, out, current):
    """Primal of one Newton step at x: ``w_i = -(grad_i + H_i M_i dx) / t`` per cone. The Newton
    equation makes ``sum M_i^T w_i = cost`` to rounding, and ``w_i`` lies inside Q when the
    decrement is below 1 (Dikin ellipsoid), so only a rounding-level projection remains.
    ``current``: ``W`` holds ``u`` and the Newton step ``dx`` at x already (a :func:`_centre`
    that returned converged at x computed them last), which are then used as they are."""
    u, _, grad, H, L, dx, xn, G = W
    k = M.shape[0]
    if not current:
        _margins(M, g, x, n, u)
        # (not current: a bool variable, so that this call shares _centre's compiled _derivatives;
        # a literal True would compile another)
        _derivatives(M, g, cost, x, n, t, u, grad, H, G, xn, not current)
        for p in range(n):
            grad[p] = -grad[p]
        _solve_spd(H, grad, n, L, dx)
    for i in range(k):
        d = u[i, 0] * u[i, 0] - u[i, 1] * u[i, 1] - u[i, 2] * u[i, 2]
        j0, j1, j2 = u[i, 0], -u[i, 1], -u[i, 2]
        du0 = du1 = du2 = 0.0
        for q in range(n):
            du0 += M[i, 0, q] * dx[q]
            du1 += M[i, 1, q] * dx[q]
            du2 += M[i, 2, q] * dx[q]
        # H_u du = -2 R du / d + 4 (Ru) (Ru . du) / d^2 ; grad_u = -2 Ru / d
        rr = (j0 * du0 + j1 * du1 + j2 * du2) * 4.0 / (d * d)
        out[i, 0] = -(-2.0 * j0 / d - 2.0 * du0 / d + rr * j0) / t
        out[i, 1] = -(-2.0 * j1 / d + 2.0 * du1 / d + rr * j1) / t
        out[i, 2] = -(-2.0 * j2 / d + 2.0 * du2 / d + rr * j2) / t


@kernel(error_model="numpy")
def _phase1_ray(B, E, c, M5, g, x5, t, W5, ray_w):
    """A certified primal ray from the phase-I centre: Newton primal, projected on
    ``sum B_i^T w_i = 0``, checked inside the cones and increasing along c."""
    cost = np.zeros(5)
    cost[4] = -1.0
    _newton_primal(M5, g, cost, x5, 5, t, W5, ray_w, False)
    zero = np.zeros(4)
    rw = ray_w[:B.shape[0]]
    if project(B, zero, rw) > EQUATION_TOL or cone_violation(B, rw) > PRIMAL_TOL:
        return False
    gain = 0.0
    scale = 0.0
    for i in range(B.shape[0]):
        for r in range(3):
            gain += g[i, r] * ray_w[i, r]
            scale += abs(g[i, r] * ray_w[i, r])
    # a margin of 1e-9 of the gain's terms, not 1e-12: a squeeze between coincident contacts
    # (opposed cones at one point: no net force, no torque about any CoM) has exactly zero gain,
    # which rounding in the projection (residual EQUATION_TOL absolute, on forces of any size)
    # made ~1e-10 positive, a false recession direction (tests/test_stance3d_exact_regressions.py)
    return gain > 1e-9 * scale and gain > 0.0


@kernel(error_model="numpy")
def project(B, b, w):
    """Minimal-norm correction of ``w`` ``(k, 3)`` onto ``sum_i B_i^T w_i = b`` (in place, two
    passes of iterative refinement); returns the remaining residual, relative to ``1 + |b|``.
    Zero rows of ``B_i`` (the tangential part of a frictionless contact) and the dual's zeroed
    null columns are left alone."""
    k = B.shape[0]
    r = np.empty(4)
    G = np.empty((4, 4))
    L = np.empty((4, 4))
    lam = np.empty(4)
    nb = 1.0
    for p in range(4):
        nb += abs(b[p])
        for q in range(4):
            G[p, q] = 0.0
    for i in range(k):
        for p in range(4):
            for q in range(p + 1):  # the lower triangle: all that _solve_spd reads
                for j in range(3):
                    G[p, q] += B[i, j, p] * B[i, j, q]
    res = np.inf
    for _ in range(3):
        for p in range(4):
            r[p] = b[p]
        for i in range(k):
            for p in range(4):
                for j in range(3):
                    r[p] -= B[i, j, p] * w[i, j]
        res = 0.0
        for p in range(4):
            v = abs(r[p])
            res = v if v > res else res
        # the residual is itself computed with rounding ~1e-16 of the terms' magnitude: forces
        # 1e10 times the wrench (a point 1e10 m away, from a solver's near-unbounded answer)
        # make a small computed residual meaningless, so they do not count as balanced
        mag = 0.0
        for i in range(k):
            for j in range(3):
                for p in range(4):
                    mag += abs(B[i, j, p] * w[i, j])
        if mag > 1e10 * nb:
            return np.inf
        res /= nb
        if res <= 1e-15:
            break
        _solve_spd(G, r, 4, L, lam)
        for i in range(k):
            for j in range(3):
                s = 0.0
                for p in range(4):
                    s += B[i, j, p] * lam[p]
                w[i, j] += s
    return res


@kernel(error_model="numpy")
def cone_violation(B, w):
    """``max_i (|w_t| - w0) / max_j |w0_j|`` over contacts (tangents of frictionless contacts do
    not act and are ignored)."""
    k = w.shape[0]
    scale = 1e-300
    for i in range(k):
        v = abs(w[i, 0])
        scale = v if v > scale else scale
    worst = -np.inf
    for i in range(k):
        act = 0.0
        for p in range(4):
            act += abs(B[i, 1, p]) + abs(B[i, 2, p])
        wt = math.hypot(w[i, 1], w[i, 2]) if act > 0.0 else 0.0
        v = (wt - w[i, 0]) / scale
        if v != v:
            return np.inf
        worst = v if v > worst else worst
    return worst


@kernel(error_model="numpy")
def _two_sum(a, b):
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


@kernel(error_model="numpy")
def _two_prod(a, b):
    # Dekker's product without FMA: exact a * b = p + e
    p = a * b
    f = 134217729.0  # 2^27 + 1
    t = f * a
    ah = t - (t - a)
    al = a - ah
    t = f * b
    bh = t - (t - b)
    bl = b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


@kernel(error_model="numpy")
def _dd_add(h, l, x):
    """(h, l) + x in double-double."""
    s, e = _two_sum(h, x)
    e += l
    return _two_sum(s, e)


@kernel(error_model="numpy")
def _dd_mul(h1, l1, h2, l2):
    p, e = _two_prod(h1, h2)
    e += h1 * l2 + l1 * h2
    return _two_sum(p, e)


@kernel(error_model="numpy")
def _dd_u(B, E, c, y, i, r):
    """u_i[r] = B_i[r] . y - E_i[r] . c in double-double, and the magnitude of its terms."""
    h, l, mag = 0.0, 0.0, 0.0
    for q in range(4):
        p, e = _two_prod(B[i, r, q], y[q])
        h, l = _dd_add(h, l, p)
        h, l = _dd_add(h, l, e)
        mag += abs(p)
    for j in range(2):
        p, e = _two_prod(-E[i, r, j], c[j])
        h, l = _dd_add(h, l, p)
        h, l = _dd_add(h, l, e)
        mag += abs(p)
    return h, l, mag


@kernel(error_model="numpy")
def dual_margin(B, E, c, y):
    """Certified cone margin of the dual point ``y`` for direction ``c``: ``min_i`` of a lower
    bound of ``(u0^2 - |u_t|^2) / |u|^2`` (``|u|`` the 1-norm) from u in plain double with a
    rounding bound where that decides it clearly, else from u in double-double less an error
    bound; a certificate when positive (> DUAL_MARGIN), NaN-safe (NaN gives -inf)."""
    worst = np.inf
    for i in range(B.shape[0]):
        # first in plain double, with a bound on its rounding: each u_r is a sum of 6 products,
        # within gamma_6 < 6.7e-16 of the sum of their magnitudes (1e-300: underflow). Where u0's
        # lower bound clearly exceeds |u_t|'s upper one (and that bound is under 1e-3 of u0), u
        # is strictly inside Q and the double-double test below would pass too (its error bound
        # is ~1e-29 of the terms): a positive lower bound of the cone's margin is taken instead
        # (callers only compare the margin with DUAL_MARGIN = 0). Anything closer is decided in
        # double-double, as are NaNs (every comparison below fails on them).
        f0 = f1 = f2 = 0.0
        a0 = a1 = a2 = 0.0
        for q in range(4):
            p0, p1, p2 = B[i, 0, q] * y[q], B[i, 1, q] * y[q], B[i, 2, q] * y[q]
            f0 += p0
            f1 += p1
            f2 += p2
            a0 += abs(p0)
            a1 += abs(p1)
            a2 += abs(p2)
        for j in range(2):
            p0, p1, p2 = E[i, 0, j] * c[j], E[i, 1, j] * c[j], E[i, 2, j] * c[j]
            f0 -= p0
            f1 -= p1
            f2 -= p2
            a0 += abs(p0)
            a1 += abs(p1)
            a2 += abs(p2)
        e0 = 1e-15 * a0 + 1e-300
        lo = (f0 - e0) * (1.0 - 1e-15)
        hi = math.hypot(abs(f1) + 1e-15 * a1 + 1e-300, abs(f2) + 1e-15 * a2 + 1e-300) * (1.0 + 1e-15)
        if e0 <= 1e-3 * f0 and lo > 1e-100 and lo > hi * (1.0 + 1e-9):
            size = abs(f0) + abs(f1) + abs(f2)
            m = (lo - hi) * (lo + hi) * (1.0 - 1e-12) / (size * size * (1.0 + 1e-12))
            worst = m if m < worst else worst
            continue
        h0, l0, m0 = _dd_u(B, E, c, y, i, np.int64(0))
        h1, l1, m1 = _dd_u(B, E, c, y, i, np.int64(1))
        h2, l2, m2 = _dd_u(B, E, c, y, i, np.int64(2))
        if not (h0 > 0.0):
            return -np.inf
        a, al = _dd_mul(h0, l0, h0, l0)
        b1, bl1 = _dd_mul(h1, l1, h1, l1)
        b2, bl2 = _dd_mul(h2, l2, h2, l2)
        d, dl = _dd_add(a, al, -b1)
        d, dl = _dd_add(d, dl, -bl1)
        d, dl = _dd_add(d, dl, -b2)
        d, dl = _dd_add(d, dl, -bl2)
        # each u is within ~16 * 2^-104 of its terms' magnitude; the squares and sums add
        # relative 2^-100 of u's size
        mag = m1 if m1 > m0 else m0
        mag = m2 if m2 > mag else mag
        size = abs(h0) + abs(h1) + abs(h2)
        err = 2.0 * size * (1e-29 * mag) + 1e-29 * size * size + 1e-300
        m = (d + dl - err) / (size * size + 1e-300)
        if not (m > -np.inf):
            return -np.inf
        worst = m if m < worst else worst
    return worst


@kernel(error_model="numpy")
def certified_value(b, off, c, y):
    """``b . y + c . offset`` in double-double, rounded up to a float (an upper bound of the
    exact value of the certified half-plane's offset)."""
    h, l = 0.0, 0.0
    for q in range(4):
        p, e = _two_prod(b[q], y[q])
        h, l = _dd_add(h, l, p)
        h, l = _dd_add(h, l, e)
    for j in range(2):
        p, e = _two_prod(c[j], off[j])
        h, l = _dd_add(h, l, p)
        h, l = _dd_add(h, l, e)
    v = h + l
    return np.nextafter(np.nextafter(v, np.inf), np.inf)


@kernel(error_model="numpy")
def point_of(E, off, w):
    p = np.empty(2)
    for j in range(2):
        s = off[j]
        for i in range(E.shape[0]):
            for r in range(3):
                s += E[i, r, j] * w[i, r]
        p[j] = s
    return p


def support_batch(B, E, b, off, C, Y0, warm, t_final, t_warm):
    """Certified support data of the section for directions ``C`` ``(D, 2)`` (unit).

    ``Y0`` ``(D, 4)`` strictly dual-feasible starts where ``warm`` (else phase I; a warm start
    that does not certify both sides is redone cold). Returns ``status`` (D,) in {OK, UNBOUNDED,
    UNDECIDED, EMPTY}; ``outer`` (D,) certified upper bounds of ``c . x`` over the section (inf
    without a certificate); ``P`` (D, 2) certified points of the section (NaN without one);
    ``Wf`` (D, k, 3) their forces in local coordinates; ``Y`` (D, 4) the dual points; ``rays``
    (D, 2) recession directions found where UNBOUNDED; ``steps`` (D,) Newton steps.

    One stance's call of :func:`support_multi` (the same steps and checks): one compiled top
    level for single sections and batches, so a process that uses both compiles the Newton core
    into one kernel, not two."""
    C = np.ascontiguousarray(C, dtype=float)
    one = [np.ascontiguousarray(x, dtype=float)[None] for x in (B, E, b, off)]
    return support_multi(*one, np.zeros(len(C), dtype=np.int64), C, np.ascontiguousarray(Y0, dtype=float),
                         np.ascontiguousarray(warm, dtype=np.bool_), np.array([t_final], dtype=float),
                         np.array([t_warm], dtype=float))


def support_multi(B, E, b, off, sid, C, Y0, warm, t_final, t_warm):
    """:func:`support_batch` for the directions of many stances with the same number of contacts
    in one call: ``B`` ``(S, k, 3, 4)``, ``E`` ``(S, k, 3, 2)``, ``b`` ``(S, 4)``, ``off`` ``(S, 2)``,
    ``t_final`` and ``t_warm`` ``(S,)`` per stance, ``sid`` ``(D,)`` the stance of each direction.
    Each direction is solved exactly as :func:`support_batch` solves it (same steps, same
    checks), so a batch gives the single calls' answers.

    The compiled batch (:func:`_support_kernel`) has no ray certificates: directions whose phase
    I stops where one may apply (RAY, only unbounded sections and the edges of their recession
    cone's polar) are resumed by :func:`_phase1_rays` and, when that finds a strictly feasible
    dual, solved by the batch from it. Each kernel compiles on its first call, so processes
    that never meet an unbounded direction never compile the ray code."""
    res = _support_kernel(B, E, b, off, sid, C, Y0, warm, t_final, t_warm, False)
    status, outer, P, Wf, Y, rays, steps, S1 = res
    pend = np.flatnonzero(status == RAY)
    if len(pend):
        st, Ys, s1, r1 = _phase1_rays(B, E, sid[pend], C[pend], np.ascontiguousarray(S1[pend, :5]),
                                      np.ascontiguousarray(S1[pend, 5:]))
        status[pend], steps[pend], rays[pend] = st, steps[pend] + s1, r1
        go = pend[st == OK]
        if len(go):
            cold = np.zeros(len(go), dtype=np.bool_)
            res = _support_kernel(B, E, b, off, sid[go], C[go], Ys[st == OK], cold, t_final, t_warm, True)
            status[go], outer[go], P[go], Y[go] = res[0], res[1], res[2], res[4]
            # forces are written with a certified point only (a failed warm attempt's stay, as
            # when the cold solve runs on in the same row)
            cert = np.isfinite(res[2][:, 0])
            Wf[go[cert]] = res[3][cert]
            steps[go] += res[6]
    return status, outer, P, Wf, Y, rays, steps


@kernel(error_model="numpy")
def _outputs(D, k, n):
    """The support batches' outputs for ``D`` directions, ``k`` contacts and ``n`` dual
    components, as nothing solved yet: status OK, ``outer`` inf, ``P`` and ``rays`` NaN, ``Wf``
    ``(D, k, 3)`` and ``Y`` ``(D, n)`` zero, ``steps`` 0. np.empty filled here: each of numba's
    np.zeros / np.full / dtype variants is one more implementation compiled on a first call."""
    status = np.empty(D, dtype=np.int64)
    steps = np.empty(D, dtype=np.int64)
    outer = np.empty(D)
    P = np.empty((D, 2))
    rays = np.empty((D, 2))
    Y = np.empty((D, n))
    Wf = np.empty((D, k, 3))
    for d in range(D):
        status[d] = OK
        steps[d] = 0
        outer[d] = np.inf
        for j in range(2):
            P[d, j] = np.nan
            rays[d, j] = np.nan
        for q in range(n):
            Y[d, q] = 0.0
        for i in range(k):
            for r in range(3):
                Wf[d, i, r] = 0.0
    return status, outer, P, Wf, Y, rays, steps


@kernel(error_model="numpy")
def _support_kernel(B, E, b, off, sid, C, Y0, warm, t_final, t_warm, started):
    """:func:`support_multi` without the ray certificates: a cold start whose phase I stops with
    RAY leaves its phase-I point and loop state in ``S1[d]`` (``x5``, then the state);
    ``started``: every ``Y0`` comes from a resumed phase I (t = 1, no retry).

    The solve of one direction is written out in the loop (not a function of its own): numba
    optimises and emits a callee's code once more in every caller, seconds of a first call."""
    D = C.shape[0]
    k = B.shape[1]
    status, outer, P, Wf, Y, rays, steps = _outputs(D, k, np.int64(4))
    S1 = np.empty((D, 10))
    cost5 = np.empty(5)
    for q in range(4):
        cost5[q] = 0.0
    cost5[4] = -1.0
    g, g5, M5 = np.empty((k, 3)), np.empty((k + 1, 3)), np.empty((k + 1, 3, 5))
    x5, state = np.empty(5), np.empty(5)
    W5, W4 = _work(k + 1, np.int64(5)), _work(k, np.int64(4))
    w, wlo, wm = np.empty((k, 3)), np.empty((k, 3)), np.empty((k, 3))
    y = np.empty(4)
    first = STARTED if started else COLD
    for d in range(D):
        s = sid[d]
        Bs, Es, bs, offs, c, t_fin = B[s], E[s], b[s], off[s], C[d], t_final[s]
        for q in range(4):
            y[q] = Y0[d, q]
        start = WARM if warm[d] else first
        while True:  # at most twice: a warm start that does not certify both sides is redone cold
            done = False
            ready = True  # a strictly feasible dual y to start from
            warm_d = start == WARM
            t = t_warm[s]
            if not warm_d:
                if start == COLD:
                    _phase1_start(Bs, Es, c, M5, g5, x5, state, True)
                    st = _phase1_run(Bs, M5, g5, x5, W5, cost5, state)
                    status[d] = st
                    if st == RAY:  # its steps are counted where it is resumed
                        for q in range(5):
                            S1[d, q] = x5[q]
                            S1[d, 5 + q] = state[q]
                    else:
                        steps[d] += np.int64(state[1])
                    ready = st == OK
                    if ready:
                        for q in range(4):
                            y[q] = x5[q]
                if ready:
                    status[d] = OK
                t = 1.0
            if ready:
                _fill_g(Es, c, g)
                have_lo = False
                # a warm start far from the final central point (a wide bracketing pair, a corner
                # between them) can take 80 damped steps at t_final and fail; after WARM_STEPS it
                # is restarted from the same point at t_final * WARM_RESTART and staged up instead
                # (14% fewer steps in all on bench_3d_exact's k = 4 stances at 1e-6)
                restart = warm_d and t_warm[s] >= t_fin
                if restart:
                    for q in range(4):
                        Y[d, q] = y[q]  # the start, kept in the output row until the restart or the end
                empty = False
                conv = False  # whether the last _centre converged (W4 then holds its last step)
                while True:
                    t = t_fin if t_fin < t else t
                    cap = np.int64(WARM_STEPS if restart else 80)  # not a literal: see _phase1_run
                    tol = FINAL_DECREMENT if t >= t_fin else 1e-2
                    it, _, conv = _centre(Bs, g, bs, y, 4, t, cap, tol, W4)
                    steps[d] += it
                    if restart and not conv and it >= cap:
                        restart = False
                        for q in range(4):
                            y[q] = Y[d, q]
                        t = t_fin * WARM_RESTART
                        continue
                    restart = False
                    if bs[0] * y[0] + bs[1] * y[1] + bs[2] * y[2] + bs[3] * y[3] < -RUNAWAY:
                        # b.y -> -inf along strictly feasible duals: no forces balance the wrench.
                        # The half-plane is still a certificate, and opposite ones below -RUNAWAY
                        # leave nothing; if rounding let y run off the cones, it is not a proof
                        # (redone cold if warm)
                        status[d] = EMPTY
                        empty = True
                        for q in range(4):
                            Y[d, q] = y[q]
                        if dual_margin(Bs, Es, c, y) > DUAL_MARGIN:
                            outer[d] = certified_value(bs, offs, c, y)
                            done = True
                        break
                    if t >= t_fin:
                        break
                    if t * 1000.0 >= t_fin and not have_lo:
                        _newton_primal(Bs, g, bs, y, 4, t, W4, wlo, conv)
                        project(Bs, bs, wlo)
                        have_lo = cone_violation(Bs, wlo) <= 0.0
                    t *= 100.0
                if not empty:
                    status[d] = OK
                    if dual_margin(Bs, Es, c, y) > DUAL_MARGIN:
                        outer[d] = certified_value(bs, offs, c, y)
                    for q in range(4):
                        Y[d, q] = y[q]
                    _newton_primal(Bs, g, bs, y, 4, t, W4, w, conv)
                    res = project(Bs, bs, w)
                    v = cone_violation(Bs, w)
                    if v > PRIMAL_TOL and have_lo:
                        # pull towards the more interior primal of a lower t (both satisfy the
                        # equations)
                        th = 1e-6
                        while th <= 1.0:
                            for i in range(k):
                                for r in range(3):
                                    wm[i, r] = (1.0 - th) * w[i, r] + th * wlo[i, r]
                            if cone_violation(Bs, wm) <= PRIMAL_TOL:
                                for i in range(k):
                                    for r in range(3):
                                        w[i, r] = wm[i, r]
                                v = cone_violation(Bs, w)
                                break
                            th *= 10.0
                    if v <= PRIMAL_TOL and res <= EQUATION_TOL:
                        for i in range(k):
                            for r in range(3):
                                Wf[d, i, r] = w[i, r]
                        p = point_of(Es, offs, w)
                        P[d, 0] = p[0]
                        P[d, 1] = p[1]
                        # a warm start that stalled off the central path leaves valid but loose
                        # bounds: ask for the gap the path would give (10 x 2k / t_final), else
                        # it is redone cold
                        done = (math.isfinite(outer[d])
                                and outer[d] - (c[0] * P[d, 0] + c[1] * P[d, 1]) <= 20.0 * k / t_fin)
            if warm_d and not done:
                outer[d] = np.inf
                P[d, 0] = np.nan
                P[d, 1] = np.nan
                start = first
                continue
            break
    return status, outer, P, Wf, Y, rays, steps, S1


def strict_dual(B: np.ndarray, E: np.ndarray, c: np.ndarray) -> tuple[np.ndarray | None, int]:
    """A strictly feasible dual point ``y`` ``(4,)`` for direction ``c`` ``(2,)`` (every
    ``u_i(y) = B_i y - E_i c`` strictly inside ``Q``) by phase I, and its Newton steps; ``None``
    when phase I finds none (an unbounded direction, or one on the edge of the recession cone's
    polar). For callers outside the compiled batch (the reference solvers' repairs)."""
    k = B.shape[0]
    M5, g5, x5 = np.empty((k + 1, 3, 5)), np.empty((k + 1, 3)), np.empty(5)
    W5, ray_w = _work(k + 1, np.int64(5)), np.empty((k + 1, 3))
    cost5 = np.zeros(5)
    cost5[4] = -1.0
    st, steps = _phase1(np.ascontiguousarray(B, dtype=float), np.ascontiguousarray(E, dtype=float),
                        np.ascontiguousarray(c, dtype=float), M5, g5, x5, W5, ray_w, cost5, np.empty(5), True)
    return (x5[:4].copy() if st == OK else None), int(steps)


# Public names of the Newton and double-double kernels for the support solver with force-limit
# rows (stance3d.exact.rows), which stacks each row as a degenerate cone and reuses them as they are.
centre, newton_primal, margins, fill_g, work_arrays = _centre, _newton_primal, _margins, _fill_g, _work
batch_outputs = _outputs
two_prod, dd_add, dd_mul = _two_prod, _dd_add, _dd_mul
