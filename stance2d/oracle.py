"""Direct feasibility checks at a given centre of mass: the oracle every region is tested against.

These solve the equilibrium problem (eq. 1) itself for one CoM location, with no strip, hull or
sweep in between.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from ._validate import points as as_points
from .contact import Stance, cross
from .errors import SolverError
from .wrench import Wrench, WrenchPolygon, as_wrench


def balancing_forces(stance: Stance, com: object, wrench: Wrench | None = None) -> np.ndarray | None:
    """Contact forces ``(k, 2)`` in the cones that balance ``wrench`` with the CoM at ``com``,
    or ``None`` if there are none (eq. 1 solved as an LP feasibility problem)."""
    w = as_wrench(wrench)
    x, _ = as_points(com, 2, "com")
    g = stance.generators
    rel = stance.generator_points - x[0]
    mag = float(np.linalg.norm(w.force))
    A = np.vstack([g.T, cross(rel, g)[None, :]])
    b = -np.concatenate([w.force, [w.torque]]) / mag
    res = linprog(np.zeros(len(g)), A_eq=A, b_eq=b, bounds=(0, None), method="highs")
    if res.status == 2:
        return None
    if res.status != 0:
        raise SolverError(res.message, res.status, "HiGHS")
    coef = res.x.reshape(-1, 2) * mag
    return coef[:, :1] * stance.left + coef[:, 1:] * stance.right


def is_feasible(stance: Stance, com: object, wrench: Wrench | None = None) -> np.ndarray | bool:
    """Whether each CoM location ``(n, 2)`` (or one ``(2,)``) balances ``wrench``."""
    p, single = as_points(com, 2, "com")
    out = np.array([balancing_forces(stance, q, wrench) is not None for q in p])
    return bool(out[0]) if single else out


def is_robust(stance: Stance, com: object, W: WrenchPolygon) -> np.ndarray | bool:
    """Whether each CoM location balances every vertex wrench of ``W``."""
    p, single = as_points(com, 2, "com")
    out = np.ones(len(p), bool)
    for w in W.wrenches():
        out &= np.asarray(is_feasible(stance, p, w))
    return bool(out[0]) if single else out
