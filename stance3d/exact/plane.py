"""Compiled planar kernels of the exact-cone refinement: half-plane clipping, convex hull, and the
distance of points to a convex polygon. Kept separate from :class:`stance2d.ConvexPolygon`
because the refinement calls them every round on a few hundred points, where the general
polygon's Python-level bookkeeping would dominate; the final bounds are ordinary polygons."""

from __future__ import annotations

import math

import numpy as np

from stance2d.jit import kernel


@kernel(error_model="numpy")
def clip(V, C, h):
    """Vertices (ccw) of the convex polygon ``V`` cut by ``C_j . x <= h_j`` (rows with ``h_j = inf``
    are skipped). Two buffers are swapped between half-planes; one that cuts nothing costs one
    pass and no copy."""
    n = V.shape[0]
    cap = n + C.shape[0] + 1
    A = np.empty((cap, 2))
    Bf = np.empty((cap, 2))
    for q in range(n):  # entry by entry: see _lex_order on compile time
        A[q, 0] = V[q, 0]
        A[q, 1] = V[q, 1]
    for j in range(C.shape[0]):
        if n == 0:
            break
        if not math.isfinite(h[j]):
            continue
        c0, c1, hj = C[j, 0], C[j, 1], h[j]
        cuts = False
        for q in range(n):
            if c0 * A[q, 0] + c1 * A[q, 1] - hj > 0.0:
                cuts = True
                break
        if not cuts:
            continue
        m = 0
        for q in range(n):
            q2 = q + 1 if q + 1 < n else 0
            ax, ay = A[q, 0], A[q, 1]
            bx, by = A[q2, 0], A[q2, 1]
            fa = c0 * ax + c1 * ay - hj
            fb = c0 * bx + c1 * by - hj
            if fa <= 0.0:
                Bf[m, 0] = ax
                Bf[m, 1] = ay
                m += 1
            if (fa < 0.0 < fb) or (fb < 0.0 < fa):
                s = fa / (fa - fb)
                Bf[m, 0] = ax + s * (bx - ax)
                Bf[m, 1] = ay + s * (by - ay)
                m += 1
        A, Bf = Bf, A
        n = m
    return A[:n].copy()


@kernel(error_model="numpy")
def box(centre, radius):
    V = np.empty((4, 2))  # not np.array of nested lists: numba compiles list and array code for it
    V[0, 0], V[0, 1] = centre[0] - radius, centre[1] - radius
    V[1, 0], V[1, 1] = centre[0] + radius, centre[1] - radius
    V[2, 0], V[2, 1] = centre[0] + radius, centre[1] + radius
    V[3, 0], V[3, 1] = centre[0] - radius, centre[1] + radius
    return V


@kernel(error_model="numpy")
def _turns_left(o, a, q):
    """Whether the chain o -> a -> q keeps a: a left turn of more than 1e-12 rad, or any left
    turn that doubles back (a hairpin along a line whose x-ties rounding broke, e.g. a segment
    parallel to y at x = -0.331: a is an extreme point and must stay). Turns below 1e-12 rad
    going on cannot be told from rounding-level concavities, which would leave edges whose lines
    cut the polygon; dropping such a vertex only shrinks a hull by a sliver 1e-12 of an edge."""
    ax, ay = a[0] - o[0], a[1] - o[1]
    qx, qy = q[0] - o[0], q[1] - o[1]
    turn = ax * qy - ay * qx
    if turn <= 0.0:
        return False
    forward = ax * (q[0] - a[0]) + ay * (q[1] - a[1]) > 0.0
    return not forward or turn > 1e-12 * math.hypot(ax, ay) * math.hypot(qx, qy)


@kernel(error_model="numpy")
def _before(P, a, b):
    """Whether row ``a`` of ``P`` sorts strictly before row ``b``: by x, then by y, NaN last
    (numpy's sort order)."""
    xa, xb = P[a, 0], P[b, 0]
    if xa < xb or (xb != xb and xa == xa):
        return True
    if xb < xa or (xa != xa and xb == xb):
        return False
    ya, yb = P[a, 1], P[b, 1]
    return ya < yb or (yb != yb and ya == ya)


@kernel(error_model="numpy")
def _lex_order(P):
    """The stable lexicographic order (by x, then y) of the rows of ``P`` ``(n, 2)``, by a
    bottom-up merge sort: the same permutation as ``np.argsort(kind="mergesort")`` by y and
    then by x, without compiling numba's generic sort (and, like the array copies here done
    entry by entry, the shape-mismatch error message of a slice assignment), which together
    cost seconds of a fresh first call."""
    n = P.shape[0]
    idx = np.empty(n, dtype=np.int64)
    tmp = np.empty(n, dtype=np.int64)
    for i in range(n):
        idx[i] = i
    width = 1
    while width < n:
        for lo in range(0, n, 2 * width):
            mid = min(lo + width, n)
            hi = min(lo + 2 * width, n)
            i, j, o = lo, mid, lo
            while i < mid and j < hi:
                if _before(P, idx[j], idx[i]):  # ties keep the left (earlier) row: stable
                    tmp[o] = idx[j]
                    j += 1
                else:
                    tmp[o] = idx[i]
                    i += 1
                o += 1
            while i < mid:
                tmp[o] = idx[i]
                i += 1
                o += 1
            while j < hi:
                tmp[o] = idx[j]
                j += 1
                o += 1
        idx, tmp = tmp, idx
        width *= 2
    return idx


@kernel(error_model="numpy")
def argsort(x):
    """The stable ascending order of ``x`` ``(n,)``, NaN last (``np.argsort(x, kind="mergesort")``)
    by :func:`_lex_order` of the rows ``(x_i, 0)``: one compiled sort for every kernel here and in
    :mod:`stance3d.exact.placement` instead of numba's generic sorts (seconds of a first call)."""
    n = x.shape[0]
    P = np.empty((n, 2))
    for i in range(n):
        P[i, 0] = x[i]
        P[i, 1] = 0.0
    return _lex_order(P)


@kernel(error_model="numpy")
def search_left(a, x):
    """``np.searchsorted(a, x)`` (side "left") for sorted ``a`` ``(n,)``, NaN last: the first
    index ``i`` with ``not a[i] < x`` in that order, by bisection."""
    lo, hi = 0, a.shape[0]
    while lo < hi:
        mid = (lo + hi) >> 1
        v = a[mid]
        if v < x or (x != x and v == v):
            lo = mid + 1
        else:
            hi = mid
    return lo


@kernel(error_model="numpy")
def hull(P):
    """Convex hull (ccw, Andrew's monotone chain) of points ``P`` ``(n, 2)``; repeated and
    collinear points (turns below 1e-12 rad, see :func:`_turns_left`) are dropped."""
    n = P.shape[0]
    if n == 0:
        return P.copy()
    order = _lex_order(P)  # stable: by x, then y
    Q = np.empty((n, 2))
    Q[0, 0], Q[0, 1] = P[order[0], 0], P[order[0], 1]
    m = 1
    for q in range(1, n):
        sx, sy = P[order[q], 0], P[order[q], 1]
        if sx != Q[m - 1, 0] or sy != Q[m - 1, 1]:
            Q[m, 0], Q[m, 1] = sx, sy
            m += 1
    n = m
    if n < 3:
        return Q[:n].copy()
    H = np.empty((2 * n, 2))
    m = 0
    for q in range(n):
        while m >= 2 and not _turns_left(H[m - 2], H[m - 1], Q[q]):
            m -= 1
        H[m, 0], H[m, 1] = Q[q, 0], Q[q, 1]
        m += 1
    lo = m + 1
    for q in range(n - 2, -1, -1):
        while m >= lo and not _turns_left(H[m - 2], H[m - 1], Q[q]):
            m -= 1
        H[m, 0], H[m, 1] = Q[q, 0], Q[q, 1]
        m += 1
    return H[:max(m - 1, 1)].copy()


@kernel(error_model="numpy")
def _to_edge(v0, v1, H, e):
    nh = H.shape[0]
    f = e + 1 if e + 1 < nh else 0  # (e + 1) % nh without the modulo, entries without row views
    px, py = H[e, 0], H[e, 1]
    ex, ey = H[f, 0] - px, H[f, 1] - py
    l2 = ex * ex + ey * ey
    s = 0.0 if l2 == 0.0 else ((v0 - px) * ex + (v1 - py) * ey) / l2
    # min(1, max(0, s)) written out (with the builtins' result): numba compiles its builtin
    # min/max once per tuple type and top-level kernel on a first call
    s = s if s > 0.0 else 0.0
    s = s if s < 1.0 else 1.0
    cx, cy = px + s * ex, py + s * ey
    return math.hypot(v0 - cx, v1 - cy), cx, cy


@kernel(error_model="numpy")
def _nearest(v0, v1, cx, cy, H, e):
    """Whether ``(cx, cy)``, the nearest point of edge ``e`` of the convex polygon ``H`` (ccw) to
    ``v``, is the nearest point of the polygon: ``v - c`` in the polygon's normal cone at ``c``
    (the outward normal of the edge inside it, the cone of the two edges at a vertex), which
    for a convex polygon certifies the global minimum."""
    nh = H.shape[0]
    f = e + 1 if e + 1 < nh else 0  # the modulo by wrap tests, entries without row views
    px, py, qx, qy = H[e, 0], H[e, 1], H[f, 0], H[f, 1]
    dx, dy = v0 - cx, v1 - cy
    tx, ty = qx - px, qy - py
    l2 = tx * tx + ty * ty
    u = ((v0 - px) * tx + (v1 - py) * ty) / l2 if l2 > 0.0 else 0.0  # as in _to_edge
    at_p, at_q = u <= 0.0, u >= 1.0
    if not (at_p or at_q):
        return dx * ty - dy * tx > 0.0  # along the outward normal (ty, -tx) of the edge
    if at_p:
        r = e - 1 if e > 0 else nh - 1
        return dx * tx + dy * ty <= 0.0 and dx * (px - H[r, 0]) + dy * (py - H[r, 1]) >= 0.0
    w = f + 1 if f + 1 < nh else 0
    return dx * tx + dy * ty >= 0.0 and dx * (H[w, 0] - qx) + dy * (H[w, 1] - qy) <= 0.0


@kernel(error_model="numpy")
def distance(V, H):
    """Upper bounds of the distance of each row of ``V`` (vertices ccw around ``H``, none interior
    to it) to the convex polygon ``H`` (ccw; a point or a segment when it has one or two rows),
    and the unit direction from the chosen nearest point of ``H`` to it.

    The nearest edge is followed around by local descent from the previous vertex's (the
    nearest-point map of nested convex polygons turns monotonically), so a round costs
    O(len(V) + len(H)); any edge's distance bounds the true one from above, so a descent that
    stopped early errs on the safe side (more refinement, never a smaller certified gap)."""
    nv = V.shape[0]
    nh = H.shape[0]
    # np.empty, each row written below (np.zeros compiles one more implementation per shape)
    dist = np.empty(nv)
    dirs = np.empty((nv, 2))
    for a in range(nv):
        dist[a] = np.inf if nh == 0 else 0.0
        dirs[a, 0] = 0.0
        dirs[a, 1] = 0.0
    if nh == 0:
        return dist, dirs
    e = np.int64(0)  # not a literal, whose _to_edge call numba would compile separately
    best = np.inf
    for f in range(nh):
        dd, _, _ = _to_edge(V[0, 0], V[0, 1], H, f)
        if dd < best:
            best, e = dd, f
    for a in range(nv):
        v0, v1 = V[a, 0], V[a, 1]
        best, bx, by = _to_edge(v0, v1, H, e)
        for step in (1, -1):
            while True:
                f = e + step  # (e + step) % nh by wrap tests, without the modulo
                f = 0 if f == nh else (nh - 1 if f < 0 else f)
                dd, cx, cy = _to_edge(v0, v1, H, f)
                if dd < best:
                    best, bx, by, e = dd, cx, cy, f
                else:
                    break
        if nh >= 3 and not _nearest(v0, v1, bx, by, H, e):
            # the descent stopped at a local minimum (the distances to successive edges are
            # not unimodal past micro-edges): every edge is scanned for this vertex, and the
            # next one descends from the right edge again
            for f in range(nh):
                dd, cx, cy = _to_edge(v0, v1, H, f)
                if dd < best:
                    best, bx, by, e = dd, cx, cy, f
        # no inside test: V (the outer polygon's vertices) cannot be interior to H beyond
        # rounding, and the distance to H's boundary is an upper bound anyway
        if best > 0.0:
            dist[a] = best
            dirs[a, 0] = (v0 - bx) / best
            dirs[a, 1] = (v1 - by) / best
    return dist, dirs


@kernel(error_model="numpy")
def distance_scan(V, H):
    """:func:`distance` by scanning every edge of ``H`` for every row of ``V`` (exact nearest
    points; O(len(V) len(H)), for the few vertices the descent left above the tolerance)."""
    nv = V.shape[0]
    nh = H.shape[0]
    dist = np.empty(nv)
    dirs = np.empty((nv, 2))
    for a in range(nv):
        dist[a] = 0.0
        dirs[a, 0] = 0.0
        dirs[a, 1] = 0.0
        if nh == 0:
            dist[a] = np.inf
            continue
        best, bx, by = np.inf, 0.0, 0.0
        for f in range(nh):
            dd, cx, cy = _to_edge(V[a, 0], V[a, 1], H, f)
            if dd < best:
                best, bx, by = dd, cx, cy
        if best > 0.0:
            dist[a] = best
            dirs[a, 0] = (V[a, 0] - bx) / best
            dirs[a, 1] = (V[a, 1] - by) / best
    return dist, dirs


@kernel(error_model="numpy")
def support(V, C):
    """``max_v C_j . v`` over the vertices ``V`` ``(n, 2)`` (ccw around a convex polygon, or one or
    two points) for each row of ``C`` ``(m, 2)``: the directions are taken in angular order and
    the maximising vertex followed around (it turns monotonically with the direction), so the
    cost is O(n + m log m) rather than the O(n m) of a product; each maximum is confirmed against
    its two neighbours, and rows are scanned in full when the polygon has fewer than 3 vertices."""
    n, m = V.shape[0], C.shape[0]
    out = np.empty(m)
    for j in range(m):
        out[j] = -np.inf
    if n == 0 or m == 0:
        return out
    if n < 3:
        for j in range(m):
            for a in range(n):
                sa = C[j, 0] * V[a, 0] + C[j, 1] * V[a, 1]
                out[j] = sa if sa > out[j] else out[j]
        return out
    ang = np.empty(m)
    for j in range(m):
        ang[j] = math.atan2(C[j, 1], C[j, 0])
    order = argsort(ang)
    j0 = order[0]
    e = 0
    best = -np.inf
    for a in range(n):
        s = C[j0, 0] * V[a, 0] + C[j0, 1] * V[a, 1]
        if s > best:
            best, e = s, a
    for jj in range(m):
        j = order[jj]
        c0, c1 = C[j, 0], C[j, 1]
        cur = c0 * V[e, 0] + c1 * V[e, 1]
        steps = 0
        while steps < n:  # climb forward (ccw) while the next vertex is not lower
            f = e + 1 if e + 1 < n else 0
            s = c0 * V[f, 0] + c1 * V[f, 1]
            if s >= cur:
                e, cur = f, s
                steps += 1
            else:
                break
        b = e - 1 if e > 0 else n - 1
        sb = c0 * V[b, 0] + c1 * V[b, 1]
        cur = sb if sb > cur else cur
        out[j] = cur
    return out


@kernel(error_model="numpy")
def ring(P, same):
    """:func:`hull` of ``P`` with consecutive hull vertices within ``same`` (in both coordinates)
    of the last one kept merged into it, as :meth:`stance2d.ConvexPolygon.from_points` merges
    points a few ulps apart (whose edge normal would be rounding noise)."""
    H = hull(P)
    n = H.shape[0]
    if n < 2:
        return H
    keep = np.empty(n, dtype=np.bool_)
    keep[0] = True
    last = 0
    for a in range(1, n):
        if abs(H[a, 0] - H[last, 0]) <= same and abs(H[a, 1] - H[last, 1]) <= same:
            keep[a] = False
        else:
            keep[a] = True
            last = a
    # the ring closes: the last kept vertex may duplicate the first
    a = n - 1
    while a > 0 and not keep[a]:
        a -= 1
    if a > 0 and abs(H[a, 0] - H[0, 0]) <= same and abs(H[a, 1] - H[0, 1]) <= same:
        keep[a] = False
    m = 0
    for a in range(n):
        if keep[a]:
            m += 1
    out = np.empty((m, 2))  # not H[keep]: a boolean mask compiles numba's fancy indexing
    m = 0
    for a in range(n):
        if keep[a]:
            out[m, 0] = H[a, 0]
            out[m, 1] = H[a, 1]
            m += 1
    return out


@kernel(error_model="numpy")
def clip_arc(V, C, h):
    """:func:`clip` of a convex polygon ``V`` (ccw, 3 or more vertices) by half-planes taken in
    angular order (the refinement's new directions), in O(n + m) walks plus one copy per cut:
    a linear function is unimodal around a convex polygon, so the vertex of largest ``C_j . x``
    is found by climbing from the previous one (it turns with the normal), the vertices a
    half-plane cuts are the arc about it where ``C_j . x > h_j``, and the output -- the kept
    vertices in order from index 0 and the two crossing points -- is the one :func:`clip`
    computes from the same edges. Any order of half-planes is correct (the climb is longer);
    ``V`` must have 3 or more vertices (callers send fewer to :func:`clip`: calling it from here
    would compile it a second time inside this kernel)."""
    n = V.shape[0]
    cap = n + 2 * C.shape[0] + 1
    A = np.empty((cap, 2))
    Bf = np.empty((cap, 2))
    for q in range(n):  # entry by entry: see _lex_order on compile time
        A[q, 0] = V[q, 0]
        A[q, 1] = V[q, 1]
    e = 0
    for j in range(C.shape[0]):
        if n == 0:
            break
        if not math.isfinite(h[j]):
            continue
        c0, c1, hj = C[j, 0], C[j, 1], h[j]
        if e >= n:
            e = 0
        fe = c0 * A[e, 0] + c1 * A[e, 1] - hj
        for step in (1, n - 1):  # climb forward, then backward (across ties: repeated vertices)
            for _ in range(n):
                f = (e + step) % n
                ff = c0 * A[f, 0] + c1 * A[f, 1] - hj
                if ff >= fe:
                    e, fe = f, ff
                else:
                    break
        if not fe > 0.0:
            continue
        s, t, cnt = e, e, 1
        while cnt < n:
            q = (s - 1) % n
            if not c0 * A[q, 0] + c1 * A[q, 1] - hj > 0.0:
                break
            s, cnt = q, cnt + 1
        while cnt < n:
            q = (t + 1) % n
            if not c0 * A[q, 0] + c1 * A[q, 1] - hj > 0.0:
                break
            t, cnt = q, cnt + 1
        if cnt >= n:
            n = 0
            break
        sp, tn = (s - 1) % n, (t + 1) % n
        fsp = c0 * A[sp, 0] + c1 * A[sp, 1] - hj
        fs = c0 * A[s, 0] + c1 * A[s, 1] - hj
        ft = c0 * A[t, 0] + c1 * A[t, 1] - hj
        ftn = c0 * A[tn, 0] + c1 * A[tn, 1] - hj
        m = 0
        e_new = 0
        inside = s <= t  # the arc s..t does not wrap past index 0
        for q in range(n):
            cut_q = (s <= q <= t) if inside else (q >= s or q <= t)
            if not cut_q:
                Bf[m, 0] = A[q, 0]
                Bf[m, 1] = A[q, 1]
                m += 1
                if q == sp and fsp < 0.0:  # the edge into the arc crosses the line
                    u = fsp / (fsp - fs)
                    Bf[m, 0] = A[q, 0] + u * (A[s, 0] - A[q, 0])
                    Bf[m, 1] = A[q, 1] + u * (A[s, 1] - A[q, 1])
                    m += 1
            elif q == t:
                e_new = m
                if ftn < 0.0:  # the edge out of the arc crosses the line
                    u = ft / (ft - ftn)
                    Bf[m, 0] = A[t, 0] + u * (A[tn, 0] - A[t, 0])
                    Bf[m, 1] = A[t, 1] + u * (A[tn, 1] - A[t, 1])
                    m += 1
        A, Bf = Bf, A
        n = m
        e = e_new
    return A[:n].copy()
