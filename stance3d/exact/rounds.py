"""One compiled round of the exact-cone refinement (:mod:`stance3d.exact.refine`), for the
common case: every direction solved so far has a certified half-plane (``OK``), the section is
bounded inside the window and has a certified point.

:func:`advance` does, for the directions just solved, what the interpreted steps of a round do
-- :func:`~stance3d.exact.refine.cut` (by :func:`stance3d.exact.plane.clip_arc`),
:func:`~stance3d.exact.refine.grow_inner`, :func:`~stance3d.exact.refine.gap`, the bound's
book-keeping and stopping rules of :func:`~stance3d.exact.refine.refinement`,
:func:`~stance3d.exact.refine.next_directions` and the warm starts -- with the same kernels
(:mod:`stance3d.exact.plane`, :mod:`stance3d.exact.placement`) on the same arrays, in one call:
interpreted, those are some forty numpy and kernel calls on arrays of a few hundred rows a
round, which cost about as much as the support solves themselves.

Anything outside that case is left to the interpreted round, which then carries on from the
same state (``FALLBACK``, before anything was changed): a direction that is not ``OK`` (rays,
an empty or undecided direction), an outer polygon of fewer than 3 vertices, a cut that leaves
nothing (rounding, :func:`~stance3d.exact.refine.relax_empty`), an outer bound that reaches the
window (:func:`~stance3d.exact.refine.grow_window`) or an inner one near it, no certified point
yet (the seed), and the exact scans of :func:`~stance3d.exact.refine.gap` (a proposal already
solved, or a bound that made no progress). None of these happen on the benchmark's bounded
stances; each is one interpreted round where it does.
"""

from __future__ import annotations

import math

import numpy as np

from stance2d.jit import kernel

from . import placement as _placement
from . import plane as _plane

CONTINUE, DONE, FALLBACK = 0, 1, 2
OK = 0  # stance3d.exact.barrier.OK (every oracle's status codes)


@kernel(error_model="numpy")
def _merge_angles(C, ang, idx, n, m):
    """Insert rows ``n .. n + m - 1`` of the directions ``C`` into ``ang`` / ``idx`` (the sorted
    angles of rows ``0 .. n - 1`` and their row indices), in place."""
    new = np.empty(m)
    for q in range(m):
        new[q] = math.atan2(C[n + q, 1], C[n + q, 0])
    order = _plane.argsort(new)  # np.argsort(kind="mergesort")'s order, without numba's generic sort
    i, j, o = n - 1, m - 1, n + m - 1  # merge from the back: the old ones move up
    while j >= 0:
        if i >= 0 and ang[i] > new[order[j]]:
            ang[o] = ang[i]
            idx[o] = idx[i]
            i -= 1
        else:
            ang[o] = new[order[j]]
            idx[o] = n + order[j]
            j -= 1
        o -= 1


@kernel(error_model="numpy")
def _clip(V, C, h, lo, hi):
    """:func:`stance3d.exact.plane.clip_arc` of the convex polygon ``V`` (ccw, 3 or more
    vertices) by the half-planes ``C_j . x <= h_j``, ``j = lo .. hi - 1`` (in angular order),
    on a circular doubly linked list of vertices instead of arrays: each cut splices out the
    arc of vertices it removes and links in its two crossing points, so a round costs
    O(n + m) instead of a copy of the polygon per cut (the hundreds of cuts of a round on a
    polygon of hundreds of vertices). The same climbs, arcs and crossing points as
    ``clip_arc`` (the vertices it returns, from another start); empty when a cut leaves
    nothing."""
    n = V.shape[0]
    cap = n + 2 * (hi - lo)
    X = np.empty((cap, 2))
    nxt = np.empty(cap, dtype=np.int64)
    prv = np.empty(cap, dtype=np.int64)
    for q in range(n):
        X[q, 0] = V[q, 0]
        X[q, 1] = V[q, 1]
        nxt[q] = q + 1 if q + 1 < n else 0
        prv[q] = q - 1 if q > 0 else n - 1
    used, live, e = n, n, 0
    for j in range(lo, hi):
        if not math.isfinite(h[j]):
            continue
        c0, c1, hj = C[j, 0], C[j, 1], h[j]
        fe = c0 * X[e, 0] + c1 * X[e, 1] - hj
        for forward in (True, False):  # climb forward, then backward (across ties: repeated vertices)
            for _ in range(live):
                f = nxt[e] if forward else prv[e]
                ff = c0 * X[f, 0] + c1 * X[f, 1] - hj
                if ff >= fe:
                    e, fe = f, ff
                else:
                    break
        if not fe > 0.0:
            continue
        s, t, cnt = e, e, 1
        while cnt < live:
            q = prv[s]
            if not c0 * X[q, 0] + c1 * X[q, 1] - hj > 0.0:
                break
            s, cnt = q, cnt + 1
        while cnt < live:
            q = nxt[t]
            if not c0 * X[q, 0] + c1 * X[q, 1] - hj > 0.0:
                break
            t, cnt = q, cnt + 1
        if cnt >= live:
            return np.empty((0, 2))
        sp, tn = prv[s], nxt[t]
        fsp = c0 * X[sp, 0] + c1 * X[sp, 1] - hj
        fs = c0 * X[s, 0] + c1 * X[s, 1] - hj
        ft = c0 * X[t, 0] + c1 * X[t, 1] - hj
        ftn = c0 * X[tn, 0] + c1 * X[tn, 1] - hj
        last = sp
        if fsp < 0.0:  # the edge into the arc crosses the line
            u = fsp / (fsp - fs)
            X[used, 0] = X[sp, 0] + u * (X[s, 0] - X[sp, 0])
            X[used, 1] = X[sp, 1] + u * (X[s, 1] - X[sp, 1])
            nxt[last], prv[used] = used, last
            last, used, live = used, used + 1, live + 1
        e = tn
        if ftn < 0.0:  # the edge out of the arc crosses the line
            u = ft / (ft - ftn)
            X[used, 0] = X[t, 0] + u * (X[tn, 0] - X[t, 0])
            X[used, 1] = X[t, 1] + u * (X[tn, 1] - X[t, 1])
            nxt[last], prv[used] = used, last
            e = last = used
            used, live = used + 1, live + 1
        nxt[last], prv[tn] = tn, last
        live -= cnt
    out = np.empty((live, 2))
    q = e
    for a in range(live):
        out[a, 0] = X[q, 0]
        out[a, 1] = X[q, 1]
        q = nxt[q]
    return out


@kernel(error_model="numpy")
def _excess(H, C, h, idx, nm):
    """``max(0, max_j (max_v C_j . v - h_j))`` over the inner vertices ``H`` (ccw) and the solved
    directions ``C_j`` with a finite ``h_j`` (rows ``idx[:nm]``, in angular order): how far
    certified points lie outside certified half-planes (rounding in ill-conditioned sections,
    which :func:`stance3d.exact.section._result` relaxes the half-planes by). The vertex
    maximising ``C_j . v`` turns with ``C_j``, so it is followed around ccw and confirmed
    against the one behind it, as :func:`stance3d.exact.plane.support` does after sorting; with
    fewer than 3 vertices every one is tried."""
    n = H.shape[0]
    worst = 0.0
    e = -1
    for q in range(nm):
        r = idx[q]
        if not math.isfinite(h[r]):
            continue
        c0, c1 = C[r, 0], C[r, 1]
        if n < 3 or e < 0:
            best = -np.inf
            for a in range(n):
                s = c0 * H[a, 0] + c1 * H[a, 1]
                if s > best:
                    best, e = s, a
            worst = max(worst, best - h[r])
            continue
        cur = c0 * H[e, 0] + c1 * H[e, 1]
        for _ in range(n):  # climb forward (ccw) while the next vertex is not lower
            f = e + 1 if e + 1 < n else 0
            s = c0 * H[f, 0] + c1 * H[f, 1]
            if s >= cur:
                e, cur = f, s
            else:
                break
        b = e - 1 if e > 0 else n - 1
        cur = max(cur, c0 * H[b, 0] + c1 * H[b, 1])
        worst = max(worst, cur - h[r])
    return worst


@kernel(error_model="numpy")
def advance(C, h, P, Y, status, expect, ang, idx, n, m, outer, hull, centre, half, max_half, tol, best,
            best_round, rounds, max_rounds, stall_rounds, max_solves, angle_tol, margin, max_split, held):
    """One round after the solves of rows ``n .. n + m - 1`` of the support arrays (directions
    ``C`` ``(cap, 2)``, half-plane values ``h``, points ``P``, duals ``Y``, ``status``, the
    predicted gaps ``expect``; rows past ``n + m`` unused), with ``ang`` / ``idx`` the sorted
    angles of rows ``0 .. n - 1`` and their rows (merged with the new ones here), ``outer`` and
    ``hull`` the outer and inner vertices before the round, ``best`` / ``best_round`` the best
    bound so far and its round, ``rounds`` the round count; the remaining arguments are the
    module constants of :mod:`stance3d.exact.refine`.

    Returns ``(code, outer, inner, bound, best, best_round, excess, C_new, expect_new, Y0,
    warm)``: ``CONTINUE`` with the next directions (sorted by angle), their predicted gaps and
    warm starts; ``DONE`` (the bound is below ``tol``, or a stopping rule, or no new direction)
    with the largest violation of the certified half-planes by the inner vertices
    (:func:`_excess`); ``FALLBACK`` (module docstring) with nothing changed but ``ang`` /
    ``idx``."""
    nm = n + m
    none2 = np.empty((0, 2))  # np.empty only: each np.zeros/np.full variant compiles on a first call
    none1 = np.empty(0)
    nowarm = np.empty(0, dtype=np.bool_)
    noY = np.empty((0, Y.shape[1]))
    giveup = (FALLBACK, outer, hull, np.inf, best, best_round, 0.0, none2, none1, noY, nowarm)
    for d in range(n, nm):
        if status[d] != OK:
            return giveup
    if outer.shape[0] < 3:
        return giveup
    V = _clip(outer, C, h, n, nm)
    nv = V.shape[0]
    if nv == 0:
        return giveup
    if half < max_half:
        reach = 0.0
        for a in range(nv):
            reach = max(reach, abs(V[a, 0] - centre[0]), abs(V[a, 1] - centre[1]))
        if reach >= half * (1 - 1e-9):
            return giveup
    # the inner bound: the hull of the certified points
    fresh_pts = 0
    for d in range(n, nm):
        if math.isfinite(P[d, 0]) and math.isfinite(P[d, 1]):
            fresh_pts += 1
    H = hull
    if fresh_pts:
        nh = hull.shape[0]
        Q = np.empty((nh + fresh_pts, 2))
        for a in range(nh):
            Q[a, 0] = hull[a, 0]
            Q[a, 1] = hull[a, 1]
        c = nh
        for d in range(n, nm):
            if math.isfinite(P[d, 0]) and math.isfinite(P[d, 1]):
                Q[c, 0] = P[d, 0]
                Q[c, 1] = P[d, 1]
                c += 1
        H = _plane.hull(Q)
    if H.shape[0] == 0:
        return giveup
    if H.shape[0] >= 2:
        reach = 0.0
        for a in range(H.shape[0]):
            reach = max(reach, abs(H[a, 0] - centre[0]), abs(H[a, 1] - centre[1]))
        if not reach < 0.5 * half:
            return giveup
    _merge_angles(C, ang, idx, n, m)
    old = ang[:nm]
    # the gap
    dist, dirs = _plane.distance(V, H)
    bound = 0.0
    nfar = 0
    for a in range(nv):
        bound = max(bound, dist[a])
        if dist[a] > tol:
            nfar += 1
            if _placement._gap_to(old, math.atan2(dirs[a, 1], dirs[a, 0])) <= angle_tol:
                return giveup  # a stale descent: the exact scan
    if nfar and bound >= 0.999 * best:
        return giveup  # no progress: every far vertex is scanned
    if bound < 0.999 * best:
        best, best_round = bound, rounds
    if bound <= tol or rounds >= max_rounds or rounds - best_round >= stall_rounds or nm >= max_solves:
        return (DONE, V, H, bound, best, best_round, _excess(H, C, h, idx, nm), none2, none1, noY, nowarm)
    # the next directions: the far vertices' proposals, then the splits of those on arcs
    far = np.empty(nfar, dtype=np.int64)
    c = 0
    for a in range(nv):
        if dist[a] > tol:
            far[c] = a
            c += 1
    nboth = 0
    for q in range(nm):
        r = idx[q]
        if math.isfinite(h[r]) and math.isfinite(P[r, 0]) and math.isfinite(P[r, 1]):
            nboth += 1
    sa, spred = none1, none1
    ap = np.empty(nfar)
    fd = np.empty(nfar)
    for c in range(nfar):
        ap[c] = math.atan2(dirs[far[c], 1], dirs[far[c], 0])
        fd[c] = dist[far[c]]
    if nboth >= 3:
        a_s = np.empty(nboth)
        P_s = np.empty((nboth, 2))
        e_s = np.empty(nboth)
        c = 0
        for q in range(nm):
            r = idx[q]
            if math.isfinite(h[r]) and math.isfinite(P[r, 0]) and math.isfinite(P[r, 1]):
                a_s[c] = ang[q]
                P_s[c, 0] = P[r, 0]
                P_s[c, 1] = P[r, 1]
                e_s[c] = expect[r]
                c += 1
        sa, spred = _placement.splits(a_s, P_s, e_s, ap, fd, tol, margin, max_split, held)
    ns = sa.shape[0]
    cand = np.empty((nfar + ns, 2))
    cexp = np.empty(nfar + ns)
    for c in range(nfar):
        cand[c, 0] = dirs[far[c], 0]
        cand[c, 1] = dirs[far[c], 1]
        cexp[c] = fd[c] / 4
    for c in range(ns):
        cand[nfar + c, 0] = math.cos(sa[c])
        cand[nfar + c, 1] = math.sin(sa[c])
        cexp[nfar + c] = spred[c]
    na, keep = _placement.fresh(cand, old, angle_tol)
    q = na.shape[0]
    if q == 0:
        return (DONE, V, H, bound, best, best_round, _excess(H, C, h, idx, nm), none2, none1, noY, nowarm)
    Cn = np.empty((q, 2))
    En = np.empty(q)
    for c in range(q):
        Cn[c, 0] = math.cos(na[c])
        Cn[c, 1] = math.sin(na[c])
        En[c] = cexp[keep[c]]
    ok = np.empty(nm, dtype=np.bool_)
    for d in range(nm):
        ok[d] = status[d] == OK
    Y0, warm = _placement.warm_starts(C[:nm], Y[:nm], ok, Cn)
    return (CONTINUE, V, H, bound, best, best_round, 0.0, Cn, En, Y0, warm)


__all__ = ["CONTINUE", "DONE", "FALLBACK", "advance"]
