"""A direct membership oracle for exact Coulomb cones, independent of the section code.

:func:`is_feasible_exact` and :func:`exact_balancing_forces` answer membership for a given CoM
directly: Clarabel on the 6D equilibrium in world coordinates, written from the stance's
positions, normals and ``mu`` (not from :class:`stance3d.exact.data.ExactData`, nor through the
certifier or the reference solvers), so that they share no code with the section paths they
test.
"""

from __future__ import annotations

import clarabel
import numpy as np

from stance2d.errors import StanceError

from ..contact import Stance
from ..oracle import _com_points
from ..problem import Wrench3, as_stance, as_wrench3

# feasible iff the smallest common cone slack t* (forces per unit |f|, see _WorldSystem) is at
# most this (Clarabel solves to ~1e-10; a CoM nearer than ~1e-8 m to the boundary may go either
# way)
FEASIBLE_SLACK = 1e-9
# Clarabel's gap and feasibility tolerances for the membership solves
SOLVER_TOL = 1e-10


def _tangents(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """An orthonormal basis of the plane across the unit normal ``n`` (3,)."""
    helper = np.eye(3)[int(np.argmin(np.abs(n)))]
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def _skew(r: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


class _WorldSystem:
    """The equilibrium of one stance and wrench at a CoM ``p``, for Clarabel:

        min t   s.t.  sum_i f_i = -f / |f|,   sum_i (r_i - p) x f_i = -tau / |f|,
                      (mu_i n_i . f_i + t, t1_i . f_i, t2_i . f_i) in SOC(3)   (mu_i > 0),
                      n_i . f_i + t >= 0,  t1_i . f_i = t2_i . f_i = 0          (mu_i = 0),
                      t >= -1,

    over world forces ``f_i`` per unit ``|f|`` (torque ``tau`` about the CoM, as in
    :mod:`stance3d.oracle`). The CoM balances the wrench iff ``t* <= 0`` (``t`` caps at ``-1`` when
    forces can be strictly inside every cone): ``t`` is a common slack on every cone, so the
    problem is strictly feasible whenever the equations can be met and Clarabel ends at an
    optimum instead of at an infeasibility certificate."""

    def __init__(self, stance: Stance, wrench: Wrench3 | None):
        self.stance = as_stance(stance)
        w = as_wrench3(wrench)
        self.mag = float(np.linalg.norm(w.force))
        self.f = np.asarray(w.force, dtype=float) / self.mag
        self.tau = np.asarray(w.torque, dtype=float) / self.mag
        k = len(self.stance)
        self.k = k
        n_var = 3 * k + 1  # f_1 .. f_k, t
        self.q = np.zeros(n_var)
        self.q[-1] = 1.0
        zero_rows, cone_rows, cones_after = [], [], []
        for i in range(k):
            n = self.stance.normals[i]
            t1, t2 = _tangents(n)
            mu = float(self.stance.mu[i])
            sl = slice(3 * i, 3 * i + 3)
            if mu > 0.0:
                # s = -(A x) for rows A x + s = 0: s = (mu n.f + t, t1.f, t2.f)
                block = np.zeros((3, n_var))
                block[0, sl] = -mu * n
                block[0, -1] = -1.0
                block[1, sl] = -t1
                block[2, sl] = -t2
                cone_rows.append(block)
                cones_after.append(clarabel.SecondOrderConeT(3))
            else:
                block = np.zeros((1, n_var))
                block[0, sl] = -n
                block[0, -1] = -1.0
                cone_rows.append(block)
                cones_after.append(clarabel.NonnegativeConeT(1))
                tz = np.zeros((2, n_var))
                tz[0, sl] = t1
                tz[1, sl] = t2
                zero_rows.append(tz)
        cap = np.zeros((1, n_var))
        cap[0, -1] = -1.0  # t + 1 >= 0
        self._zero_extra = np.vstack(zero_rows) if zero_rows else np.zeros((0, n_var))
        self._cone_A = np.vstack([*cone_rows, cap])
        self._cone_b = np.concatenate([np.zeros(len(self._cone_A) - 1), [1.0]])
        self._cones_after = [*cones_after, clarabel.NonnegativeConeT(1)]
        self.settings = clarabel.DefaultSettings()
        self.settings.verbose = False
        for key in ("tol_gap_abs", "tol_gap_rel", "tol_feas", "tol_infeas_abs", "tol_infeas_rel"):
            setattr(self.settings, key, SOLVER_TOL)
        self.settings.tol_ktratio = 1e-8
        self.settings.max_iter = 200

    def solve(self, p: np.ndarray) -> tuple[float, np.ndarray | None]:
        """``(t*, forces (k, 3) per unit |f|)`` at CoM ``p`` (3,); ``(inf, None)`` when the
        equilibrium equations have no solution at all (or Clarabel fails)."""
        from scipy import sparse  # scipy imported on use: it would more than double `import stance3d`

        k = self.k
        eq = np.zeros((6, 3 * k + 1))
        for i in range(k):
            eq[0:3, 3 * i:3 * i + 3] = np.eye(3)
            eq[3:6, 3 * i:3 * i + 3] = _skew(self.stance.positions[i] - p)
        A = np.vstack([eq, self._zero_extra, self._cone_A])
        b = np.concatenate([-self.f, -self.tau, np.zeros(len(self._zero_extra)), self._cone_b])
        cones = [clarabel.ZeroConeT(6 + len(self._zero_extra)), *self._cones_after]
        P = sparse.csc_matrix((3 * k + 1, 3 * k + 1))
        S = clarabel.SolverStatus
        sol = clarabel.DefaultSolver(P, self.q, sparse.csc_matrix(A), b, cones, self.settings).solve()
        if sol.status not in (S.Solved, S.AlmostSolved):
            return np.inf, None
        x = np.array(sol.x)
        return float(x[-1]), x[:-1].reshape(k, 3)


def exact_balancing_forces(stance: Stance, com: object, wrench: Wrench3 | None = None) -> np.ndarray | None:
    """World contact forces ``(k, 3)`` (N, for the wrench given; ``None``: unit gravity) in the
    exact Coulomb cones ``||f_t|| <= mu f.n`` that balance ``wrench`` with the CoM at ``com``
    (one point: ``(3,)`` world, or ``(2,)`` meaning ``(x, y, 0)``), or ``None`` if there are none.
    The forces are the ones with the largest common cone slack, so they are strictly inside the
    cones when the CoM is strictly inside the region; within ``FEASIBLE_SLACK`` (per unit force)
    of the boundary they may be outside a cone by that much. Solved by Clarabel in world
    coordinates, independently of :mod:`stance3d.exact`'s section code."""
    system = _WorldSystem(stance, wrench)
    c, single = _com_points(com)
    if not single and len(c) != 1:
        raise StanceError(f"exact_balancing_forces: com must be one point, got {len(c)}")
    t, f = system.solve(c[0])
    return None if f is None or not t <= FEASIBLE_SLACK else f * system.mag


def is_feasible_exact(stance: Stance, com: object, wrench: Wrench3 | None = None) -> bool | np.ndarray:
    """Whether each CoM location balances ``wrench`` (``None``: unit gravity) with forces in the
    exact Coulomb cones: ``com`` ``(3,)``/``(n, 3)`` world points, or ``(2,)``/``(n, 2)`` meaning
    ``(x, y)`` at height 0. One Clarabel solve per point in world coordinates (no section frame,
    no :class:`stance3d.exact.data.ExactData`); decided to Clarabel's tolerance (``FEASIBLE_SLACK``
    per unit force), so use it on points at least ~1e-7 m from the region's boundary."""
    system = _WorldSystem(stance, wrench)
    c, single = _com_points(com)
    out = np.array([system.solve(p)[0] <= FEASIBLE_SLACK for p in c], dtype=bool)
    return bool(out[0]) if single else out


__all__ = ["FEASIBLE_SLACK", "exact_balancing_forces", "is_feasible_exact"]
