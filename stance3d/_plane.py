"""Compiled planar kernels of the exact-cone refinement: half-plane clipping, convex hull, and the
distance of points to a convex polygon. Kept separate from :class:`stance2d.ConvexPolygon`
because the refinement calls them every round on a few hundred points, where the general
polygon's Python-level bookkeeping would dominate; the final bounds are ordinary polygons."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def clip(V, C, h):
    """Vertices (ccw) of the convex polygon ``V`` cut by ``C_j . x <= h_j`` (rows with ``h_j = inf``
    are skipped)."""
    for j in range(C.shape[0]):
        if not np.isfinite(h[j]):
            continue
        n = V.shape[0]
        if n == 0:
            break
        out = np.empty((n + 1, 2))
        m = 0
        for q in range(n):
            a = V[q]
            bq = V[(q + 1) % n]
            fa = C[j, 0] * a[0] + C[j, 1] * a[1] - h[j]
            fb = C[j, 0] * bq[0] + C[j, 1] * bq[1] - h[j]
            if fa <= 0.0:
                out[m] = a
                m += 1
            if (fa < 0.0 < fb) or (fb < 0.0 < fa):
                s = fa / (fa - fb)
                out[m, 0] = a[0] + s * (bq[0] - a[0])
                out[m, 1] = a[1] + s * (bq[1] - a[1])
                m += 1
        V = out[:m].copy()
    return V


@njit(cache=True)
def box(centre, radius):
    return np.array([[centre[0] - radius, centre[1] - radius], [centre[0] + radius, centre[1] - radius],
                     [centre[0] + radius, centre[1] + radius], [centre[0] - radius, centre[1] + radius]])


@njit(cache=True)
def hull(P):
    """Convex hull (ccw, Andrew's monotone chain) of points ``P`` ``(n, 2)``; collinear points
    are dropped."""
    n = P.shape[0]
    if n == 0:
        return P.copy()
    i1 = np.argsort(P[:, 1], kind="mergesort")
    P1 = P[i1]
    Q = P1[np.argsort(P1[:, 0], kind="mergesort")]  # stable: by x, then y
    if n < 3:
        if n == 2 and Q[0, 0] == Q[1, 0] and Q[0, 1] == Q[1, 1]:
            return Q[:1].copy()
        return Q.copy()
    H = np.empty((2 * n, 2))
    m = 0
    for q in range(n):
        while m >= 2 and ((H[m - 1, 0] - H[m - 2, 0]) * (Q[q, 1] - H[m - 2, 1])
                          - (H[m - 1, 1] - H[m - 2, 1]) * (Q[q, 0] - H[m - 2, 0])) <= 0.0:
            m -= 1
        H[m] = Q[q]
        m += 1
    lo = m + 1
    for q in range(n - 2, -1, -1):
        while m >= lo and ((H[m - 1, 0] - H[m - 2, 0]) * (Q[q, 1] - H[m - 2, 1])
                           - (H[m - 1, 1] - H[m - 2, 1]) * (Q[q, 0] - H[m - 2, 0])) <= 0.0:
            m -= 1
        H[m] = Q[q]
        m += 1
    return H[:max(m - 1, 1)].copy()


@njit(cache=True)
def distance(V, H):
    """Distance of each row of ``V`` to the convex polygon ``H`` (ccw; a point or a segment when
    it has one or two rows) and the unit direction from the nearest point of ``H`` to it (zero
    inside)."""
    nv = V.shape[0]
    nh = H.shape[0]
    dist = np.zeros(nv)
    dirs = np.zeros((nv, 2))
    for a in range(nv):
        if nh == 0:
            dist[a] = np.inf
            continue
        inside = nh >= 3
        best = np.inf
        bx, by = 0.0, 0.0
        for e in range(nh):
            p = H[e]
            q = H[(e + 1) % nh]
            ex, ey = q[0] - p[0], q[1] - p[1]
            if nh >= 3 and (ex * (V[a, 1] - p[1]) - ey * (V[a, 0] - p[0])) < 0.0:
                inside = False
            l2 = ex * ex + ey * ey
            s = 0.0 if l2 == 0.0 else ((V[a, 0] - p[0]) * ex + (V[a, 1] - p[1]) * ey) / l2
            s = min(1.0, max(0.0, s))
            cx, cy = p[0] + s * ex, p[1] + s * ey
            dd = math.hypot(V[a, 0] - cx, V[a, 1] - cy)
            if dd < best:
                best, bx, by = dd, cx, cy
        if not inside and best > 0.0:
            dist[a] = best
            dirs[a, 0] = (V[a, 0] - bx) / best
            dirs[a, 1] = (V[a, 1] - by) / best
    return dist, dirs
