"""The linear programs every region is computed or checked with, over ``{x >= 0 : A x = b}``
(HiGHS): one set of solver options, the feasibility oracle's solve, and the polish that
recomputes an optimum from its basis. Shared by the 2D strips and oracle and by the 3D
projection, vertex-enumeration check and oracle.
"""

from __future__ import annotations

from types import MappingProxyType

import numpy as np

from .errors import SolverError

# HiGHS' default feasibility tolerances are 1e-7: at that level a CoM 1e-7 m outside a region
# can be called balanced, far above the 1e-9 m to which regions are certified.
LP_OPTIONS = MappingProxyType({"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10})
# Residual, relative to a unit right-hand side, under which the NNLS fallback calls a system
# solvable: the order of the tolerances above, so both paths draw a region's boundary alike.
NNLS_TOL = 1e-9


def linprog(*args, **kwargs):
    """``scipy.optimize.linprog``, imported on the first LP: scipy.optimize takes ~0.4 s to
    import, more than half of ``import stance3d``, and most sections solve no LP."""
    from scipy.optimize import linprog as highs

    return highs(*args, **kwargs)


def nnls(*args, **kwargs):
    """``scipy.optimize.nnls``, imported on first use (see :func:`linprog`)."""
    from scipy.optimize import nnls as active_set

    return active_set(*args, **kwargs)


def solve(cost: np.ndarray, A: np.ndarray, b: np.ndarray):
    """``scipy.optimize.linprog`` (HiGHS) of ``min cost . x`` over ``{x >= 0 : A x = b}`` with
    :data:`LP_OPTIONS`; the ``OptimizeResult`` as HiGHS returns it."""
    return linprog(cost, A_eq=A, b_eq=b, bounds=(0, None), method="highs", options=dict(LP_OPTIONS))


def nonnegative_solution(A: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """Some ``x >= 0`` with ``A x = b``, or ``None`` (HiGHS, with NNLS where HiGHS gives up):
    the feasibility question of the 2D and 3D oracles."""
    res = solve(np.zeros(A.shape[1]), A, b)
    if res.status == 0:
        return res.x
    if res.status == 2:
        return None
    # HiGHS gives up (status 4, model status unknown) on nearly parallel generators; the
    # active-set NNLS answers the same question, min |A x - b| over x >= 0, without pivoting rules
    try:
        x, residual = nnls(A, b, maxiter=50 * A.shape[1])
    except RuntimeError as exc:
        raise SolverError(f"{res.message}; NNLS fallback: {exc}", res.status, "HiGHS") from exc
    return x if residual <= NNLS_TOL else None


def polish(A: np.ndarray, b: np.ndarray, cost: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The LP optimum ``x`` recomputed on its support: a vertex of ``{x >= 0 : A x = b}`` has at
    most ``rows`` non-zero weights (two in the plane: the proof of Prop. 2.1), so solving for
    them directly gives the optimum to rounding instead of to HiGHS' tolerances.

    Supports tried: the non-zero weights (the ``rows`` largest when there are more), then ever
    fewer of the largest; the first whose non-negative solution reproduces ``cost . x`` (to
    1e-7 relative) wins. ``x`` itself (clipped at 0) when none does."""
    rows = A.shape[0]
    x = np.maximum(x, 0.0)
    top = float(x.max(initial=0.0))
    if top <= 0:
        return x
    value = float(cost @ x)
    order = np.argsort(-x, kind="stable")
    nz = int(np.count_nonzero(x > 1e-12 * top))
    scale_b = max(1.0, float(np.abs(b).max(initial=0.0)))
    for size in range(min(rows, max(nz, 1)), 0, -1):
        support = order[:size]
        sub = A[:, support]
        z, *_ = np.linalg.lstsq(sub, b, rcond=None)
        if np.abs(sub @ z - b).max() > 1e-12 * scale_b * max(1.0, float(np.abs(sub).max(initial=0.0))):
            continue
        if np.any(z < -1e-12 * max(1.0, float(np.abs(z).max()))):
            continue
        z = np.maximum(z, 0.0)
        if abs(float(cost[support] @ z) - value) > 1e-7 * max(1.0, abs(value)):
            continue
        out = np.zeros_like(x)
        out[support] = z
        return out
    return x
