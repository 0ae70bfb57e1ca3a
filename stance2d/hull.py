"""The pairwise hull (Proposition 2.1): ``R(w) = conv{R_ij(w)}``, computed in closed form.

Every vertex of the force polytope ``{f >= 0 : G_f f = -f_ext}`` uses at most two cone edges
(proof of Prop. 2.1), so the torque range is the range over all pairs of edges ``(a, b)``, from
one or two contacts, that balance ``f_ext`` with non-negative weights, which is what the pairwise
strips ``R_ij`` are made of. This is an ``O(k^2)`` enumeration, vectorised in blocks, with no LP.

Prop. 2.1 assumes a bounded polytope. When the cone edges positively span a line or the plane
(a body squeezed between walls) internal forces can add unbounded torque; the extreme rays of
the recession cone ``{r >= 0 : G_f r = 0}`` use two opposite edges or three edges that
positively span the plane, and their torque signs decide which edges go to infinity.
"""

from __future__ import annotations

import numpy as np

from .contact import Stance, as_stance, cross
from .strip import FeasibleStrip
from .validate import tolerance
from .wrench import Wrench, as_wrench

_BLOCK = 2048


def _pair_extremes(g: np.ndarray, c: np.ndarray, b: np.ndarray, tol: float):
    """Min and max of ``alpha c_a + beta c_b`` over pairs with ``alpha g_a + beta g_b = b``."""
    m = len(g)
    best_min, best_max = (np.inf, ()), (-np.inf, ())
    # single edges along b
    along = np.abs(cross(g, b)) <= tol
    along &= g @ b > 0
    if np.any(along):
        idx = np.flatnonzero(along)
        val = c[idx] * (np.linalg.norm(b) / (g[idx] @ b))
        best_min = min(best_min, (float(val.min()), (int(idx[val.argmin()]),)))
        best_max = max(best_max, (float(val.max()), (int(idx[val.argmax()]),)))
    cb = cross(g, b)  # cross(g_a, b)
    block = max(1, _BLOCK // max(1, m // 1024))  # keep each block near 2M pairs
    for start in range(0, m, block):
        a = np.arange(start, min(m, start + block))
        cols = np.arange(start, m)  # only pairs a < b
        det = cross(g[a][:, None, :], g[cols][None, :, :])  # cross(g_a, g_b)
        # pairs with |det| <= tol are masked out below, whatever their quotients (0, inf, nan)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            alpha = -cb[cols][None, :] / det  # cross(b, g_b) / det
            beta = cb[a][:, None] / det  # cross(g_a, b) / det
        ok = (np.abs(det) > tol) & (alpha >= -tol) & (beta >= -tol)
        ok &= a[:, None] < cols[None, :]
        if not np.any(ok):
            continue
        with np.errstate(invalid="ignore"):
            val = np.where(ok, np.maximum(alpha, 0) * c[a][:, None]
                           + np.maximum(beta, 0) * c[cols][None, :], np.nan)
        i_min = np.nanargmin(val)
        i_max = np.nanargmax(val)
        r, s = divmod(int(i_min), len(cols))
        best_min = min(best_min, (float(val.flat[i_min]), (int(a[r]), int(cols[s]))))
        r, s = divmod(int(i_max), len(cols))
        best_max = max(best_max, (float(val.flat[i_max]), (int(a[r]), int(cols[s]))))
    return best_min, best_max


def _recession_signs(g: np.ndarray, c: np.ndarray, tol: float) -> tuple[bool, bool]:
    """Whether internal forces can make the torque arbitrarily negative / positive."""
    ang = np.sort(np.mod(np.arctan2(g[:, 1], g[:, 0]), 2 * np.pi))
    gaps = np.diff(np.append(ang, ang[0] + 2 * np.pi))
    if gaps.max() > np.pi + 1e-12:
        return False, False  # all edges in an open half-plane: the polytope is bounded
    m = len(g)
    vals = []
    # two opposite edges
    dots = g @ g.T
    opp = (np.abs(cross(g[:, None, :], g[None, :, :])) <= tol) & (dots < 0)
    ii, jj = np.nonzero(np.triu(opp, 1))
    vals.append(c[ii] / np.linalg.norm(g[ii], axis=1) + c[jj] / np.linalg.norm(g[jj], axis=1))
    # three edges with 0 in the interior of their triangle: weights from the cross products
    for a in range(m):
        b = np.arange(a + 1, m)
        if len(b) < 2:
            continue
        B, C = np.meshgrid(b, b, indexing="ij")
        keep = B < C
        B, C = B[keep], C[keep]
        wa = cross(g[B], g[C])
        wb = cross(g[C], g[a][None, :])
        wc = cross(g[a][None, :], g[B])
        pos = (wa > tol) & (wb > tol) & (wc > tol)
        neg = (wa < -tol) & (wb < -tol) & (wc < -tol)
        sel = pos | neg
        if np.any(sel):
            s = np.where(pos[sel], 1.0, -1.0)
            w = np.stack([wa[sel], wb[sel], wc[sel]]) * s
            vals.append((w[0] * c[a] + w[1] * c[B[sel]] + w[2] * c[C[sel]]) / w.sum(axis=0))
    v = np.concatenate(vals) if vals else np.zeros(0)
    scale = max(1.0, float(np.abs(c).max()))
    return bool(np.any(v < -tol * scale)), bool(np.any(v > tol * scale))


def hull_strip(stance: Stance, wrench: Wrench | None = None, tol: float = 1e-12) -> FeasibleStrip:
    """``R(w)`` as the convex hull of all pairwise strips (Prop. 2.1), without an LP."""
    stance, w = as_stance(stance), as_wrench(wrench)
    tol = tolerance(tol, "tol", "hull_strip")
    mag = float(np.linalg.norm(w.force))
    b = -np.asarray(w.force) / mag
    o = stance.positions.mean(axis=0)
    g = stance.generators
    c = cross(stance.generator_points - o, g)
    (t_min, s_min), (t_max, s_max) = _pair_extremes(g, c, b, tol)
    if not np.isfinite(t_min):
        return FeasibleStrip.from_torques(w, 0.0, 0.0, empty=True, method="pairwise-hull")
    down, up = _recession_signs(g, c, tol)
    shift = float(cross(o, b))
    t_min = -np.inf if down else mag * (t_min + shift)
    t_max = np.inf if up else mag * (t_max + shift)
    edges = (() if down else tuple(sorted({i // 2 for i in s_min})),
             () if up else tuple(sorted({i // 2 for i in s_max})))
    return FeasibleStrip.from_torques(w, t_min, t_max, edge_contacts=edges,
                                      method="pairwise-hull")
