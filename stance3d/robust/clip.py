"""Convex polytopes in 3D cut by half-spaces, one plane at a time (compiled).

A bounded convex polytope is kept as its vertices and its faces (each a cyclic list of vertex
indices). Cutting it by ``a . x <= beta`` removes the vertices farther than ``eps`` beyond the
plane, puts a new vertex where an edge crosses it (computed once per edge, so the faces that
share the edge share the point), keeps each face's surviving cycle and adds the cap: the points
on the plane, in angular order around their centroid (the polytope's section by a plane is
convex). Vertices within ``eps`` of the plane count as on it, which is what lets flat results
(a polygon, a segment, a point: two opposite half-spaces with one offset) survive as their
faces instead of vanishing to rounding. Starting from a box known to contain the set, the
half-spaces of a robust region (a few hundred) cost microseconds each.
"""

from __future__ import annotations

import numpy as np

from stance2d.jit import kernel

from ..problem import _frame_of

OK, EMPTY, OVERFLOW = 0, 1, 2


@kernel()
def _cut(V, nV, F, deg, nF, a, beta, eps, V2, F2, deg2, d, new, ei, ej, ek, cyc, cap):
    """One cut: the new vertices in ``V2``, faces in ``F2`` / ``deg2``; returns
    ``(nV2, nF2, code)``."""
    dmax, dmin = -np.inf, np.inf
    for i in range(nV):
        d[i] = a[0] * V[i, 0] + a[1] * V[i, 1] + a[2] * V[i, 2] - beta
        dmax = max(dmax, d[i])
        dmin = min(dmin, d[i])
    if dmax <= eps:
        return -1, -1, OK  # nothing removed: the caller keeps the old arrays
    if dmin > eps:
        return 0, 0, EMPTY
    capV, capD = V2.shape[0], F2.shape[1]
    for i in range(nV):
        new[i] = -1
    n2 = 0
    for i in range(nV):
        if d[i] <= eps:
            if n2 >= capV:
                return 0, 0, OVERFLOW
            new[i] = n2
            V2[n2] = V[i]
            n2 += 1
    # edge -> cut point, shared by the faces of the edge
    ne = 0
    nf2 = 0
    for f in range(nF):
        m = deg[f]
        c = 0
        for q in range(m):
            i, j = F[f, q], F[f, (q + 1) % m]
            if d[i] <= eps:
                if c >= capD:
                    return 0, 0, OVERFLOW
                cyc[c] = new[i]
                c += 1
            if (d[i] < -eps and d[j] > eps) or (d[i] > eps and d[j] < -eps):
                lo, hi = min(i, j), max(i, j)
                k = -1
                for e in range(ne):
                    if ei[e] == lo and ej[e] == hi:
                        k = ek[e]
                        break
                if k < 0:
                    if n2 >= capV:
                        return 0, 0, OVERFLOW
                    t = d[lo] / (d[lo] - d[hi])
                    for r in range(3):
                        V2[n2, r] = V[lo, r] + t * (V[hi, r] - V[lo, r])
                    ei[ne], ej[ne], ek[ne] = lo, hi, n2
                    ne += 1
                    k = n2
                    n2 += 1
                if c >= capD:
                    return 0, 0, OVERFLOW
                cyc[c] = k
                c += 1
        if c > 0:
            if nf2 >= F2.shape[0]:
                return 0, 0, OVERFLOW
            for q in range(c):
                F2[nf2, q] = cyc[q]
            deg2[nf2] = c
            nf2 += 1
    # the cap: old vertices on the plane and the cut points, by angle about their centroid
    nc = 0
    for i in range(nV):
        if new[i] >= 0 and d[i] >= -eps:
            cap[nc] = new[i]
            nc += 1
    for e in range(ne):
        cap[nc] = ek[e]
        nc += 1
    if nc > 0:
        if nf2 >= F2.shape[0] or nc > capD:
            return 0, 0, OVERFLOW
        # a basis of the plane: the section frame across the force -a
        basis = _frame_of(-a)
        e1x, e1y, e1z = basis[0, 0], basis[0, 1], basis[0, 2]
        e2x, e2y, e2z = basis[1, 0], basis[1, 1], basis[1, 2]
        cx, cy, cz = 0.0, 0.0, 0.0
        for q in range(nc):
            cx += V2[cap[q], 0] / nc
            cy += V2[cap[q], 1] / nc
            cz += V2[cap[q], 2] / nc
        ang = np.empty(nc)
        for q in range(nc):
            px, py, pz = V2[cap[q], 0] - cx, V2[cap[q], 1] - cy, V2[cap[q], 2] - cz
            ang[q] = np.arctan2(px * e2x + py * e2y + pz * e2z, px * e1x + py * e1y + pz * e1z)
        order = np.argsort(ang)
        for q in range(nc):
            F2[nf2, q] = cap[order[q]]
        deg2[nf2] = nc
        nf2 += 1
    return n2, nf2, OK


@kernel()
def clip(lo, hi, A, b, eps, capV, capF, capD):
    """The box ``[lo, hi]`` (``(3,)`` each) cut by every half-space ``A x <= b`` (rows of ``A``
    unit). Returns ``(vertices (n, 3), faces (f, capD), degrees (f,), code)`` with ``code`` OK,
    EMPTY, or OVERFLOW (the capacities were too small: call again with larger ones)."""
    V = np.empty((capV, 3))
    d = np.empty(capV)
    new = np.empty(capV, np.int64)
    ei = np.empty(capV, np.int64)
    ej = np.empty(capV, np.int64)
    ek = np.empty(capV, np.int64)
    cyc = np.empty(capD, np.int64)
    cap = np.empty(capV, np.int64)
    F = np.zeros((capF, capD), np.int64)
    deg = np.zeros(capF, np.int64)
    V2 = np.empty((capV, 3))
    F2 = np.zeros((capF, capD), np.int64)
    deg2 = np.zeros(capF, np.int64)
    for i in range(8):
        V[i, 0] = hi[0] if (i & 1) else lo[0]
        V[i, 1] = hi[1] if (i & 2) else lo[1]
        V[i, 2] = hi[2] if (i & 4) else lo[2]
    box = np.array([[0, 2, 6, 4], [1, 5, 7, 3], [0, 4, 5, 1], [2, 3, 7, 6], [0, 1, 3, 2], [4, 6, 7, 5]])
    for f in range(6):
        for q in range(4):
            F[f, q] = box[f, q]
        deg[f] = 4
    nV, nF = 8, 6
    for h in range(A.shape[0]):
        n2, f2, code = _cut(V, nV, F, deg, nF, A[h], b[h], eps, V2, F2, deg2, d, new, ei, ej, ek, cyc, cap)
        if code != OK:
            return V[:0].copy(), F[:0].copy(), deg[:0].copy(), code
        if n2 < 0:
            continue
        V, V2 = V2, V
        F, F2 = F2, F
        deg, deg2 = deg2, deg
        nV, nF = n2, f2
    return V[:nV].copy(), F[:nF].copy(), deg[:nF].copy(), OK


@kernel()
def violations(A, b, X, tol):
    """For points ``X`` ``(n, 3)`` and half-spaces ``A x <= b``: the largest violation, and for
    each half-space whether some point is within ``tol`` of its plane (compiled: the vertex check
    of an exact-cone region is millions of products)."""
    worst = -np.inf
    tight = np.zeros(A.shape[0], np.bool_)
    for h in range(A.shape[0]):
        for i in range(X.shape[0]):
            r = A[h, 0] * X[i, 0] + A[h, 1] * X[i, 1] + A[h, 2] * X[i, 2] - b[h]
            if r > worst:
                worst = r
            if r >= -tol:
                tight[h] = True
    return worst, tight


@kernel()
def incidence(A, b, X, tol):
    """The points of ``X`` within ``tol`` of each plane ``A x = b``, as CSR ``(indptr, indices)``."""
    m, n = A.shape[0], X.shape[0]
    count = np.zeros(m + 1, np.int64)
    for h in range(m):
        for i in range(n):
            if abs(A[h, 0] * X[i, 0] + A[h, 1] * X[i, 1] + A[h, 2] * X[i, 2] - b[h]) <= tol:
                count[h + 1] += 1
    indptr = np.cumsum(count)
    indices = np.empty(indptr[-1], np.int64)
    fill = indptr[:-1].copy()
    for h in range(m):
        for i in range(n):
            if abs(A[h, 0] * X[i, 0] + A[h, 1] * X[i, 1] + A[h, 2] * X[i, 2] - b[h]) <= tol:
                indices[fill[h]] = i
                fill[h] += 1
    return indptr, indices


@kernel()
def most_violated(A, b, P, k):
    """For each point of ``P`` ``(n, 3)``, the ``k`` half-spaces ``A x <= b`` it violates most."""
    n, m = P.shape[0], A.shape[0]
    out = np.empty((n, k), np.int64)
    r = np.empty(m)
    for i in range(n):
        for h in range(m):
            r[h] = A[h, 0] * P[i, 0] + A[h, 1] * P[i, 1] + A[h, 2] * P[i, 2] - b[h]
        order = np.argsort(r)
        for q in range(k):
            out[i, q] = order[m - 1 - q]
    return out


@kernel()
def duplicates(X, tol):
    """Whether each row of ``X`` is within ``tol`` (every coordinate) of an earlier kept row."""
    n = X.shape[0]
    dup = np.zeros(n, np.bool_)
    for i in range(n):
        for j in range(i):
            if not dup[j] and abs(X[i, 0] - X[j, 0]) <= tol and abs(X[i, 1] - X[j, 1]) <= tol \
                    and abs(X[i, 2] - X[j, 2]) <= tol:
                dup[i] = True
                break
    return dup
