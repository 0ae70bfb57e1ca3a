"""Direct feasibility checks at a given centre of mass: the oracle the 3D cross-sections are
tested against.

For one CoM ``c`` this solves the 6D equilibrium itself, with the stance's cone generators
``g_j`` at contact points ``r_j`` and weights ``lambda_j >= 0``:

    sum lambda_j g_j + f = 0,    sum lambda_j (r_j - c) x g_j + tau = 0,

as an LP feasibility problem (HiGHS), with no projection, section frame or polygon in between
(it does not use :func:`stance3d.problem.projection`). Forces are divided by ``|f|``, and the
rows are written in an orthonormal frame whose third axis is ``-f / |f|``: HiGHS drops matrix
entries below 1e-9, which in world axes could be a real component of a slightly tilted cone.
"""

from __future__ import annotations

import numpy as np

from stance2d.errors import StanceError
from stance2d.lp import nonnegative_solution
from stance2d.validate import array
from stance2d.validate import points as as_points

from .contact import Stance
from .problem import Wrench3, as_stance, as_wrench3


def _frame(force: np.ndarray) -> np.ndarray:
    """Rows: an orthonormal frame ``(e1, e2, up)`` with ``up = -force / |force|``."""
    up = -force / np.linalg.norm(force)
    helper = np.eye(3)[int(np.argmin(np.abs(up)))]
    e1 = np.cross(up, helper)
    e1 /= np.linalg.norm(e1)
    return np.array([e1, np.cross(up, e1), up])


def _com_points(com: object) -> tuple[np.ndarray, bool]:
    """``com`` as world points ``(n, 3)``: ``(3,)``/``(n, 3)``, or ``(2,)``/``(n, 2)`` meaning
    ``(x, y)`` at height 0. The flag says whether one point was given."""
    dim = 2 if array(com, "com").shape[-1:] == (2,) else 3  # a ragged com is refused by name
    arr, single = as_points(com, dim, "com")
    if dim == 2:
        arr = np.hstack([arr, np.zeros((len(arr), 1))])
    return arr, single


class _System:
    """The equilibrium rows of one stance and wrench, for any CoM."""

    def __init__(self, stance: Stance, wrench: Wrench3 | None, edges: int, cone: str):
        self.stance, w = as_stance(stance), as_wrench3(wrench)
        g, owner = self.stance.generators(edges, cone)
        self.g = g / np.linalg.norm(g, axis=1, keepdims=True)
        self.owner = owner
        self.mag = float(np.linalg.norm(w.force))
        self.R = _frame(w.force)
        self.r = self.stance.positions[owner]
        self.force_rows = self.g @ self.R.T  # (m, 3) generators in the frame
        self.rhs = np.concatenate([-(self.R @ w.force), -(self.R @ w.torque)]) / self.mag  # (6,)

    def solve(self, c: np.ndarray) -> np.ndarray | None:
        # the region is a cylinder along the force: slide the CoM along it to the contacts' level
        # (same equations, since (c' - c) x f = 0), so that a CoM given at height 0 under a
        # stance 6e5 m up does not make every moment arm 6e5 m long
        up = self.R[2]
        c = c + float((self.r[0] - c) @ up) * up
        arm = self.r - c
        # moments in units of the problem's own size (the farthest contact from the CoM), so that
        # HiGHS' absolute tolerances are relative ones: a 1e-7 m stance is decided as a 1 m one
        size = float(np.abs(arm).max(initial=0.0)) or 1.0
        moment = np.cross(arm / size, self.g) @ self.R.T  # (m, 3) about the CoM, in the frame
        A = np.vstack([self.force_rows.T, moment.T])
        rhs = np.concatenate([self.rhs[:3], self.rhs[3:] / size])  # forces normalised to |f| = 1
        return nonnegative_solution(A, rhs)

    def forces(self, lam: np.ndarray) -> np.ndarray:
        out = np.zeros((len(self.stance), 3))
        np.add.at(out, self.owner, lam[:, None] * self.g)
        return out * self.mag


def balancing_forces(stance: Stance, com: object, wrench: Wrench3 | None = None, edges: int = 8,
                     cone: str = "inscribed") -> np.ndarray | None:
    """Contact forces ``(k, 3)`` (N, in the polyhedral cones of ``edges`` edges) that balance
    ``wrench`` (``None``: unit gravity) with the CoM at ``com`` (one point: ``(3,)`` world, or
    ``(2,)`` meaning ``(x, y, 0)``), or ``None`` if there are none."""
    system = _System(stance, wrench, edges, cone)
    c, single = _com_points(com)
    if not single and len(c) != 1:
        raise StanceError(f"balancing_forces: com must be one point, got {len(c)}")
    lam = system.solve(c[0])
    return None if lam is None else system.forces(lam)


def is_feasible(stance: Stance, com: object, wrench: Wrench3 | None = None, edges: int = 8,
                cone: str = "inscribed") -> bool | np.ndarray:
    """Whether each CoM location balances ``wrench``: ``com`` ``(3,)``/``(n, 3)`` world points,
    or ``(2,)``/``(n, 2)`` meaning ``(x, y)`` at height 0 (the region is a cylinder along the
    external force, so under gravity the height does not matter)."""
    system = _System(stance, wrench, edges, cone)
    c, single = _com_points(com)
    out = np.array([system.solve(p) is not None for p in c], dtype=bool)
    return bool(out[0]) if single else out


__all__ = ["balancing_forces", "is_feasible"]
