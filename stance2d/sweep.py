"""The appendix's line-sweep algorithm for the feasible strip (Lemma A.1).

In a frame whose ``t`` axis is ``-f_ext`` ("up") and whose ``s`` axis is the strip coordinate
``u = n . x``, each cone edge is a directed line ``t = t_j + a_j (s - s_j)`` through its
contact. Left-pointing edges form ``L1`` (``a_j < 0``), right-pointing ones ``L2``; the right
edge of ``R(w)`` passes through the rightmost intersection of an ``L1`` line with an ``L2`` line,
found by bisection between a sweep line ``l`` on a point of that set and a line ``l'`` known to
lie right of it (the separation test), pruning lines that can no longer meet to the right.
The left edge is the right edge of the mirrored stance. A general wrench only rotates the frame
and shifts the edges by ``tau_ext / |f_ext|``.

Edges exactly parallel to ``-f_ext`` (frictionless contacts on level ground) are vertical lines
that meet every line of the other list at their own ``s``; they are handled apart. Cones must be
strictly upward pointing (:class:`~stance2d.errors.NotUpwardError` otherwise).
"""

from __future__ import annotations

import numpy as np

from .contact import Stance, as_stance
from .graphical import check_upward
from .strip import FeasibleStrip
from .wrench import Wrench, as_wrench


def _crossings(ps, pt, gs, gt, j, others):
    """``s`` where line ``j`` meets each of ``others`` (exact two-line intersection)."""
    det = gs[j] * gt[others] - gt[j] * gs[others]
    rel_s, rel_t = ps[others] - ps[j], pt[others] - pt[j]
    lam = (rel_s * gt[others] - rel_t * gs[others]) / det
    return ps[j] + lam * gs[j]


def _right_edge(ps, pt, gs, gt, contact, tol):
    """Rightmost point of S (or of the vertical edges); returns ``(s, contacts, iterations)``
    or ``None`` when the wrench cannot be balanced."""
    vertical = np.abs(gs) <= tol * np.abs(gt)
    L1 = np.flatnonzero((gs < 0) & ~vertical)
    L2 = np.flatnonzero((gs > 0) & ~vertical)
    best = None
    if np.any(vertical):
        v = np.flatnonzero(vertical)
        k = v[np.argmax(ps[v])]
        best = (float(ps[k]), (int(contact[k]),), 0)
    if len(L1) == 0 or len(L2) == 0:
        if best is None:
            return None
        return best
    a = gt / np.where(vertical, 1.0, gs)
    b = pt - a * ps

    def height(lines, s):
        return pt[lines] + a[lines] * (s - ps[lines])

    # 1.1: a vertical line right of S
    num = b[L1].max() - b[L2].min()
    s_right = max(num / (a[L2].min() - a[L1].max()), num / (a[L2].max() - a[L1].min()))
    # 1.2: start on the crossing of the highest L1 and lowest L2 line along it
    j1 = L1[np.argmax(height(L1, s_right))]
    j2 = L2[np.argmin(height(L2, s_right))]
    s = float(_crossings(ps, pt, gs, gt, j2, np.array([j1]))[0])
    pair = (j1, j2)
    iterations = 0
    limit = 4 * (len(L1) + len(L2)) + 64
    while iterations < limit:
        iterations += 1
        sm = 0.5 * (s + s_right)  # 2.1
        if height(L2, sm).min() <= height(L1, sm).max():  # 2.2: separation fails at sm
            s_next = sm
        else:
            s_right, s_next = sm, s
        t1, t2 = height(L1, s_next).max(), height(L2, s_next).min()  # 2.3: prune
        L1 = L1[height(L1, s_next) > t2]
        L2 = L2[height(L2, s_next) < t1]
        if len(L1) == 0 or len(L2) == 0:  # 2.4
            break
        j2 = L2[np.argmin(height(L2, s_next))]  # 2.5
        cross_s = _crossings(ps, pt, gs, gt, j2, L1)  # 2.6
        k = int(np.argmax(cross_s))
        if cross_s[k] <= s:  # rounding: no progress means s is the rightmost point
            break
        s, pair = float(cross_s[k]), (L1[k], j2)
    found = (s, tuple(sorted({int(contact[pair[0]]), int(contact[pair[1]])})), iterations)
    if best is not None and best[0] > found[0]:
        return (best[0], best[1], iterations)
    return found


def line_sweep(stance: Stance, wrench: Wrench | None = None) -> FeasibleStrip:
    """The feasible strip ``R(w)`` by the appendix's line sweep, in practically ``O(k)``.

    The result's ``iterations`` counts the repeat-loop iterations of both edges, and
    ``extra["iterations"]`` gives them per edge as ``{"left": ..., "right": ...}``.
    """
    stance, w = as_stance(stance), as_wrench(wrench)
    mag = float(np.linalg.norm(w.force))
    d = np.asarray(w.force) / mag
    up = -d
    n = np.array([up[1], -up[0]])
    check_upward(stance, up)
    g = stance.generators
    p = stance.generator_points
    o = stance.positions.mean(axis=0)
    ps, pt = (p - o) @ n, (p - o) @ up
    gs, gt = g @ n, g @ up
    contact = np.repeat(np.arange(len(stance)), 2)
    tol = 1e-14
    right = _right_edge(ps, pt, gs, gt, contact, tol)
    left = _right_edge(-ps, pt, -gs, gt, contact, tol)
    if right is None or left is None:
        return FeasibleStrip.from_torques(w, 0.0, 0.0, empty=True, method="sweep")
    s_lo, s_hi = -left[0] + float(o @ n), right[0] + float(o @ n)
    return FeasibleStrip.from_torques(
        w, mag * s_lo, mag * s_hi, edge_contacts=(left[1], right[1]), method="sweep",
        iterations=left[2] + right[2], extra={"iterations": {"left": left[2], "right": right[2]}})
