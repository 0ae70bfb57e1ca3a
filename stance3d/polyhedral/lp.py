"""HiGHS LPs over ``{x >= 0 : E x = e}`` with their optima recomputed from the basis support,
shared by the iterative projection and the vertex-enumeration check."""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

LP_OPTIONS = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}


def solve(cost: np.ndarray, E: np.ndarray, e: np.ndarray):
    """``linprog`` (HiGHS) of ``min cost . x`` over ``{x >= 0 : E x = e}`` at tight tolerances."""
    return linprog(cost, A_eq=E, b_eq=e, bounds=(0, None), method="highs", options=LP_OPTIONS)


def polish(E: np.ndarray, e: np.ndarray, cost: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The basic solution on the support of the LP optimum ``x``, solved directly: a vertex of
    ``{x >= 0 : E x = e}`` has at most ``rows`` non-zero weights, so this gives the optimum to
    rounding instead of to HiGHS' tolerances (as :func:`stance2d.strip._polish` does in 2D).
    ``x`` itself (clipped at 0) when that solve does not reproduce the optimum."""
    rows = E.shape[0]
    x = np.maximum(x, 0.0)
    top = float(x.max(initial=0.0))
    if top <= 0:
        return x
    nz = np.flatnonzero(x > 1e-12 * top)
    support = nz if len(nz) <= rows else np.argsort(-x)[:rows]
    sub = E[:, support]
    z, *_ = np.linalg.lstsq(sub, e, rcond=None)
    resid = float(np.abs(sub @ z - e).max(initial=0.0))
    if resid > 1e-12 * max(1.0, float(np.abs(e).max())) * max(1.0, float(np.abs(sub).max(initial=0))):
        return x
    if np.any(z < -1e-12 * max(1.0, float(np.abs(z).max()))):
        return x
    z = np.maximum(z, 0.0)
    if abs(float(cost[support] @ z) - float(cost @ x)) > 1e-7 * max(1.0, abs(float(cost @ x))):
        return x
    out = np.zeros_like(x)
    out[support] = z
    return out
