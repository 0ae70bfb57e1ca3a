"""Direct feasibility checks at a given centre of mass: the oracle every region is tested against.

These solve the equilibrium problem (eq. 1) itself for one CoM location, with no strip, hull or
sweep in between.
"""

from __future__ import annotations

import numpy as np

from .contact import Stance, as_stance, cross
from .errors import StanceError
from .lp import nonnegative_solution
from .validate import points as as_points
from .wrench import Wrench, WrenchPolygon, as_wrench, as_wrench_polygon


def balancing_forces(stance: Stance, com: object, wrench: Wrench | None = None) -> np.ndarray | None:
    """Contact forces ``(k, 2)`` in the cones that balance ``wrench`` with the CoM at ``com``,
    or ``None`` if there are none (eq. 1 solved as an LP feasibility problem)."""
    stance, w = as_stance(stance), as_wrench(wrench)
    x, _ = as_points(com, 2, "com")
    if len(x) != 1:
        raise StanceError(f"balancing_forces: com must be one point of shape (2,), got shape "
                          f"{np.shape(com)} (is_feasible takes many)")
    g = stance.generators
    rel = stance.generator_points - x[0]
    mag = float(np.linalg.norm(w.force))
    d = w.force / mag
    # force balance along and across f_ext: HiGHS drops coefficients below 1e-9, which in world
    # axes can be a real component of a slightly tilted scene (see strip.torque_range)
    # torques in units of the problem's own size (the farthest contact from the CoM), so that
    # HiGHS' absolute tolerances are relative ones: a 1e-7 m stance is decided as a 1 m one
    size = float(np.abs(rel).max(initial=0.0)) or 1.0
    A = np.vstack([g @ d, g @ np.array([-d[1], d[0]]), cross(rel / size, g)])
    b = np.array([-1.0, 0.0, -w.torque / mag / size])
    sol = nonnegative_solution(A, b)
    if sol is None:
        return None
    coef = sol.reshape(-1, 2) * mag
    return coef[:, :1] * stance.left + coef[:, 1:] * stance.right


def is_feasible(stance: Stance, com: object, wrench: Wrench | None = None) -> np.ndarray | bool:
    """Whether each CoM location ``(n, 2)`` (or one ``(2,)``) balances ``wrench``."""
    stance, w = as_stance(stance), as_wrench(wrench)
    p, single = as_points(com, 2, "com")
    out = np.array([balancing_forces(stance, q, w) is not None for q in p])
    return bool(out[0]) if single else out


def is_robust(stance: Stance, com: object, W: WrenchPolygon) -> np.ndarray | bool:
    """Whether each CoM location balances every vertex wrench of ``W``."""
    stance, W = as_stance(stance), as_wrench_polygon(W)
    p, single = as_points(com, 2, "com")
    out = np.ones(len(p), bool)
    for w in W.wrenches():
        out &= np.asarray(is_feasible(stance, p, w))
    return bool(out[0]) if single else out
