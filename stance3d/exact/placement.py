"""Compiled placement of new support directions for the exact-cone refinement
(:mod:`stance3d.exact.refine`): the curvature-aware splits of an arc's interval, the removal of
directions already solved, and the warm starts from the bracketing solved directions.

Each is the numpy formulation it replaces written as one loop: the refinement calls them every
round on a few hundred directions, where a few dozen small numpy calls (each a few
microseconds) cost more than the support solves themselves. Angles are in radians from
``atan2``; intervals are between consecutive sorted angles, cyclically.
"""

from __future__ import annotations

import math

import numpy as np

from stance2d.jit import kernel

from .plane import argsort, search_left

TWO_PI = 2.0 * math.pi


@kernel(error_model="numpy")
def splits(a, P, ex, ap, dist, tol, margin, max_split, held):
    """New angles (and the gap predicted next to each) for the far outer vertices on arcs.

    ``a`` ``(n,)`` sorted angles of the solved directions with a certified half-plane and point,
    ``P`` ``(n, 2)`` their points, ``ex`` ``(n,)`` the gap predicted for their intervals when they
    were placed (inf: none); ``ap`` ``(f,)`` the proposal angles of the far vertices and ``dist``
    their gaps. A vertex's interval (the sorted pair bracketing its proposal), of turn ``w``, is
    cut into ``m = min(ceil(sqrt(dist / (margin tol))), max_split)`` pieces (one more when that
    puts a split point on the proposal, which is solved anyway and stands in for it) when the
    gap behaves as on an arc: within a factor ``held`` of the prediction of the interval's newer
    end, or -- a neighbouring interval turning with a radius within a factor 2 of its chord /
    turn ``R`` -- within a factor 2 of that circle's ``R w^2 / 4``. One split per interval, for
    its largest gap; ``m >= 3`` and ``0 < w < pi`` only."""
    n, f = a.shape[0], ap.shape[0]
    w = np.empty(n)
    R = np.empty(n)
    for j in range(n):
        j2 = j + 1 if j + 1 < n else 0
        w[j] = (a[j2] - a[j]) % TWO_PI
        chord = math.hypot(P[j2, 0] - P[j, 0], P[j2, 1] - P[j, 1])
        R[j] = chord / w[j] if w[j] > 0.0 else np.inf
    neg = np.empty(f)
    for i in range(f):
        neg[i] = -dist[i]
    order = argsort(neg)
    used = np.empty(n, dtype=np.bool_)
    for j in range(n):
        used[j] = False
    cap = 0
    pick_lo = np.empty(f, dtype=np.int64)
    pick_v = np.empty(f, dtype=np.int64)
    pick_m = np.empty(f, dtype=np.int64)
    np_ = 0
    for oi in range(f):
        i = order[oi]
        if not (dist[i] > 0.0):
            continue
        hi = search_left(a, ap[i]) % n
        lo = (hi - 1) % n
        width = w[lo]
        if used[lo] or not (0.0 < width < math.pi):
            continue
        m0 = math.ceil(math.sqrt(dist[i] / (margin * tol)))
        if m0 < 3:
            continue
        pred = min(ex[lo], ex[hi])
        ok = math.isfinite(pred) and pred > 0.0 and abs(math.log(dist[i] / pred)) < math.log(held)
        if not ok:
            Rm = R[lo]
            Rp, Rn = R[(lo - 1) % n], R[hi]
            near = (0.5 * Rm <= Rp <= 2.0 * Rm) or (0.5 * Rm <= Rn <= 2.0 * Rm)
            circ = Rm * width * width / 4.0
            ok = near and circ > 0.0 and math.isfinite(circ) and abs(math.log(dist[i] / circ)) < math.log(2.0)
        if not ok:
            continue
        used[lo] = True
        m = min(m0, max_split)
        frac = ((ap[i] - a[lo]) % TWO_PI) / width
        if abs(frac * m - round(frac * m)) >= 0.25 and m < max_split:
            m += 1
        pick_lo[np_] = lo
        pick_v[np_] = i
        pick_m[np_] = m
        np_ += 1
        cap += m - 1
    ang = np.empty(cap)
    pred_out = np.empty(cap)
    c = 0
    for p in range(np_):
        lo, i, m = pick_lo[p], pick_v[p], pick_m[p]
        width = w[lo]
        frac = ((ap[i] - a[lo]) % TWO_PI) / width
        j = round(frac * m)
        on = 1 <= j <= m - 1 and abs(frac * m - j) < 0.25
        for q in range(1, m):
            if on and q == j:
                continue  # the proposal takes its place
            ang[c] = a[lo] + width * q / m
            pred_out[c] = dist[i] / (m * m)
            c += 1
    return ang[:c].copy(), pred_out[:c].copy()


@kernel(error_model="numpy")
def _gap_to(old, x):
    """Angular distance of ``x`` to the nearest of the sorted angles ``old`` (inf if none)."""
    n = old.shape[0]
    if n == 0:
        return np.inf
    pos = search_left(old, x)
    d_lo = abs(x - old[(pos - 1) % n])
    d_hi = abs(old[pos % n] - x)
    return min(min(d_lo, d_hi), TWO_PI - max(d_lo, d_hi))


@kernel(error_model="numpy")
def fresh(C, old, angle_tol):
    """Rows of the directions ``C`` ``(m, 2)`` (any length) neither repeated nor already solved
    (``old``: sorted angles of the solved ones), to ``angle_tol``: their angles, sorted, and the
    indices of the rows they come from (the first of each repeated group)."""
    m = C.shape[0]
    ang = np.empty(m)
    for i in range(m):
        ang[i] = math.atan2(C[i, 1], C[i, 0])
    order = argsort(ang)
    keep = np.empty(m, dtype=np.int64)
    out = np.empty(m)
    c = 0
    prev = -np.inf
    for q in range(m):
        i = order[q]
        x = ang[i]
        repeated = q > 0 and not (x - prev > angle_tol)
        prev = x
        if repeated:
            continue
        if _gap_to(old, x) > angle_tol:
            keep[c] = i
            out[c] = x
            c += 1
    return out[:c].copy(), keep[:c].copy()


@kernel(error_model="numpy")
def warm_starts(C_old, Y_old, ok_old, C_new):
    """For each new direction, the conic combination ``al y_i + be y_j`` (``al, be > 0``) of the
    duals of the two solved directions with ``ok_old`` that bracket it, less than half a turn
    apart (strictly feasible when theirs are, as ``u`` is linear in ``(y, c)``); returns
    ``(Y0, warm)``, zeros and ``False`` where there is no such pair."""
    m, r = C_new.shape[0], Y_old.shape[1]
    Y0 = np.empty((m, r))
    warm = np.empty(m, dtype=np.bool_)
    for d in range(m):
        warm[d] = False
        for q in range(r):
            Y0[d, q] = 0.0
    nok = 0
    for i in range(ok_old.shape[0]):
        if ok_old[i]:
            nok += 1
    if nok < 2:
        return Y0, warm
    idx = np.empty(nok, dtype=np.int64)
    ang = np.empty(nok)
    c = 0
    for i in range(ok_old.shape[0]):
        if ok_old[i]:
            idx[c] = i
            ang[c] = math.atan2(C_old[i, 1], C_old[i, 0])
            c += 1
    o = argsort(ang)
    a_sorted = np.empty(nok)
    srt = np.empty(nok, dtype=np.int64)
    for c in range(nok):  # entry by entry: fancy indexing compiles more of numba's array code
        a_sorted[c] = ang[o[c]]
        srt[c] = idx[o[c]]
    for d in range(m):
        pos = search_left(a_sorted, math.atan2(C_new[d, 1], C_new[d, 0]))
        i = srt[(pos - 1) % nok]
        j = srt[pos % nok]
        det = C_old[i, 0] * C_old[j, 1] - C_old[i, 1] * C_old[j, 0]
        if not det > 1e-12:
            continue
        al = (C_new[d, 0] * C_old[j, 1] - C_new[d, 1] * C_old[j, 0]) / det
        be = (C_old[i, 0] * C_new[d, 1] - C_old[i, 1] * C_new[d, 0]) / det
        if al > 0.0 and be > 0.0:
            warm[d] = True
            for q in range(r):
                Y0[d, q] = al * Y_old[i, q] + be * Y_old[j, q]
    return Y0, warm
