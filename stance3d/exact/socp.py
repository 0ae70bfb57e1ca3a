"""Reference support solves for exact Coulomb cones, and a direct membership oracle.

:func:`reference_oracle` gives :func:`stance3d.exact.section.exact_section` the support solves of
``solver="cvxpy"`` (one parametrised DPP problem per stance, re-solved by Clarabel through
cvxpy) and ``solver="clarabel"`` (Clarabel's own Python API, one solver built per direction).
Both solve the primal of :mod:`stance3d.exact.barrier`,

    h(c) = max  c . sum_i E_i^T w_i   s.t.  sum_i B_i^T w_i = b,   w_i in Q = {w0 >= |(w1, w2)|},

and read the dual ``y`` (``u_i = B_i y - E_i c in Q``) off the equality constraint. Nothing the
solver reports is trusted as such: its answer is re-certified with the checks of
:mod:`stance3d.exact.barrier`, so that a solver tolerance never decides a side:

* outer: ``c . x <= b . y + c . offset`` only when ``_barrier.dual_margin(B, E, c, y) >
  DUAL_MARGIN`` (weak duality), the value from ``_barrier.certified_value`` raised by
  ``VALUE_SLACK``. A solver's ``y`` is feasible to its tolerance only (it misses the cones of
  sticking contacts, whose ``u_i`` sit at the apex, by ~1e-12): it is repaired with the smallest
  passing weight ``s`` of ``MIX_WEIGHTS``, along a lifting direction ``y + s |y| y_d`` (every
  ``B_i y_d`` strictly inside ``Q``; exists when no internal forces are possible) or towards a
  strictly feasible ``y1``, ``(1 - s) y + s y1``, with ``y1`` a conic combination of the solver's
  largest-margin duals of the two anchor directions bracketing ``c`` (``u`` is linear in
  ``(y, c)`` and ``Q`` convex), and phase I of :mod:`stance3d.exact.barrier` as the last resort; the
  lower value wins. The solver tolerances are tight (``_solver_tol``: 1e-10) because each
  repair costs in proportion.
* inner: the forces are projected on ``sum_i B_i^T w_i = b`` (``_barrier.project``) and kept when
  the residual is below ``EQUATION_TOL`` (and rounding cannot hide a larger one, see
  :meth:`_Certifier.checked`) and ``_barrier.cone_violation <= PRIMAL_TOL``; otherwise mixed
  (smallest passing weight) with a strictly interior equilibrium, the same solver's answer for
  ``c = 0`` (an interior-point method ends near the analytic centre when every feasible point is
  optimal), or else with the nearly unloaded contacts zeroed (``DEFLATE``).
* a primal-infeasibility certificate ``z`` (``B_i z in Q``, ``b . z < 0``) gives ``EMPTY`` with
  the half-plane of ``y + s z`` (``y`` strictly feasible, ``s`` large), kept only when its value
  is below ``-RUNAWAY`` and checked like any other half-plane; opposite ones then certify the
  empty section.
* a direction without a certified half-plane (the solver found the problem unbounded, or did
  not finish next to the edge of the recession cone's polar) gets the ray of largest gain,
  ``max c . sum_i E_i^T v_i`` over ``v_i in Q``, ``sum_i B_i^T v_i = 0``, ``sum_i v_i0 <= 1``,
  from the same solver (it lies on the recession cone's edge, which the inner bound near the
  window depends on; the solver's own certificate is any improving ray, and cvxpy keeps none).
  The ray is projected on ``sum_i B_i^T v_i = 0`` and checked in the cones (mixed with the ray
  problem's answer for ``c = 0`` if needed), and must gain along ``c``: then ``UNBOUNDED`` with
  the recession direction ``sum_i E_i^T v_i``.
* anything else (solver errors, no certificate) is ``UNDECIDED``: no half-plane, and a section
  point only when the forces certify.

:func:`is_feasible_exact` and :func:`exact_balancing_forces` answer membership for a given CoM
directly: Clarabel on the 6D equilibrium in world coordinates, written from the stance's
positions, normals and ``mu`` (not from :class:`stance3d.exact.section.ExactData`), so that they share no
code with the section paths they test.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable

import clarabel
import numpy as np
from scipy import sparse

from stance2d.errors import StanceError

from ..contact import Stance
from ..oracle import _com_points
from ..problem import Wrench3, as_stance, as_wrench3
from . import barrier as kb

REFERENCE_SOLVERS = ("cvxpy", "clarabel")
# weights tried, smallest first, when mixing an uncertified dual or primal with a strict point
MIX_WEIGHTS = (*(m * 10.0 ** e for e in range(-12, 0) for m in (1.0, 2.0, 5.0)), 1.0)
# a dual point this far below zero in b . y stands for an unbounded dual (as in _barrier)
RUNAWAY = kb.RUNAWAY
# Certified half-plane values are raised by this multiple of (1 + the magnitude of the terms of
# b . y + c . offset): the floating-point error of that sum and of b itself (rounded when
# exact_data builds it), so that a value is an upper bound in real arithmetic too. It also keeps
# the half-planes of a point or segment section (which a solver answers to ~1e-16) from an empty
# intersection by rounding when the refinement clips them.
VALUE_SLACK = 1e-12
# directions whose largest-margin duals anchor the repair of the solvers' duals
N_ANCHORS = 8
# a generous bound on the relative rounding of b - sum_i B_i^T w_i (see _Certifier.checked)
ROUNDING = 1e-15
# contacts carrying at most this fraction of the largest local force count as broken when a
# solver's forces or ray fail the cone check (they are zeroed and the rest re-projected)
DEFLATE = 1e-7
# ray certificates: the gain c . r must exceed this multiple of the magnitude of its terms
RAY_GAIN = 1e-12
# membership oracle: feasible iff the smallest common cone slack t* (forces per unit |f|, see
# _WorldSystem) is at most this (Clarabel solves to ~1e-10; a CoM nearer than ~1e-8 m to the
# boundary may go either way)
FEASIBLE_SLACK = 1e-9

Oracle = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple]


# --------------------------------------------------------------------------------------------
# certification shared by both solver paths


class _Certifier:
    """Certifies solver answers for one :class:`stance3d.exact.section.ExactData` with the checks of
    :mod:`stance3d.exact.barrier`. The solver path provides (each called only when a repair needs
    it, and then once): ``interior()`` its primal for ``c = 0`` (forces near the analytic centre),
    ``interior_ray()`` its answer to the ray problem with ``c = 0`` and ``anchor(c)`` its
    largest-margin dual for ``c`` (``max s: u_i(y) - s e0 in Q, s <= 1``), or ``None``."""

    def __init__(self, data, interior: Callable[[], np.ndarray | None],
                 interior_ray: Callable[[], np.ndarray | None],
                 anchor: Callable[[np.ndarray], np.ndarray | None]):
        self.B, self.E = data.B, data.E
        self.b, self.off = data.b, data.offset
        self.k = len(data.B)
        k = self.k
        # phase-I work arrays, laid out as in _barrier.support_batch
        self._p1 = (np.empty((k + 1, 3, 5)), np.empty((k + 1, 3)), np.empty(5), kb._work(k + 1, 5),
                    np.empty((k + 1, 3)))
        self._interior_fn = interior
        self._interior: np.ndarray | None = None
        self._interior_done = False
        self._ray_fn = interior_ray
        self._ray: np.ndarray | None = None
        self._ray_done = False
        self._lift: np.ndarray | None = None
        self._lift_done = False
        self._anchor_fn = anchor
        self._anchors: list | None = None
        self._anchor_dirs = np.zeros((0, 2))
        self.repairs = {"dual_mixed": 0, "dual_failed": 0, "primal_mixed": 0, "primal_deflated": 0,
                        "primal_failed": 0}

    # ---- dual side

    def value(self, c: np.ndarray, y: np.ndarray) -> float:
        """The half-plane value ``b . y + c . offset`` raised by ``VALUE_SLACK`` of its terms'
        magnitude (rounding in ``b`` and in the sum; see ``VALUE_SLACK``)."""
        terms = float(np.abs(self.b * y).sum() + np.abs(c * self.off).sum())
        return float(kb.certified_value(self.b, self.off, c, y)) + VALUE_SLACK * (1.0 + terms)

    def strict_dual(self, c: np.ndarray) -> tuple[np.ndarray | None, int]:
        """A strictly feasible dual point for ``c`` from phase I (``None`` when there is none)."""
        M5, g5, x5, W5, ray_w = self._p1
        st, steps = kb._phase1(self.B, self.E, c, M5, g5, x5, W5, ray_w)
        if st != kb.OK:
            return None, int(steps)
        return x5[:4].copy(), int(steps)

    def lift(self) -> np.ndarray | None:
        """A dual direction ``y_d`` with every ``B_i y_d`` strictly inside ``Q`` (the solver's
        largest-margin dual for ``c = 0``; there is one iff no internal forces are possible, i.e.
        the equilibrium forces are bounded), scaled to unit norm; ``None`` without one."""
        if not self._lift_done:
            self._lift_done = True
            zero = np.zeros(2)
            y = self._anchor_fn(zero)
            if y is not None and kb.dual_margin(self.B, self.E, zero, y) > kb.DUAL_MARGIN:
                self._lift = y / np.linalg.norm(y)
        return self._lift

    def anchored(self, c: np.ndarray) -> np.ndarray | None:
        """A strictly feasible dual for ``c`` from the solver's largest-margin duals ``y_j`` of
        ``N_ANCHORS`` uniform directions ``c_j`` (solved once, when first needed): for
        ``c = a c_j + b c_j+1`` (``a, b >= 0``) ``u(a y_j + b y_j+1, c) = a u(y_j, c_j) + b u(y_j+1,
        c_j+1)`` is strictly inside ``Q``, as ``u`` is linear in ``(y, c)``. ``None`` when either
        anchor has no strictly feasible dual (an unbounded section)."""
        if self._anchors is None:
            a = 2.0 * np.pi * np.arange(N_ANCHORS) / N_ANCHORS
            self._anchor_dirs = np.column_stack([np.cos(a), np.sin(a)])
            self._anchors = []
            for cj in self._anchor_dirs:
                y = self._anchor_fn(cj)
                ok = y is not None and kb.dual_margin(self.B, self.E, cj, y) > kb.DUAL_MARGIN
                self._anchors.append(y if ok else None)
        ang = math.atan2(c[1], c[0]) % (2.0 * np.pi)
        j = int(ang // (2.0 * np.pi / N_ANCHORS)) % N_ANCHORS
        j2 = (j + 1) % N_ANCHORS
        ya, yb = self._anchors[j], self._anchors[j2]
        if ya is None or yb is None:
            return None
        ab = np.linalg.solve(np.column_stack([self._anchor_dirs[j], self._anchor_dirs[j2]]), c)
        if not np.all(ab >= 0.0):
            return None
        return ab[0] * ya + ab[1] * yb

    def _mixed(self, c: np.ndarray, move) -> np.ndarray | None:
        """``move(th)`` for the smallest weight ``th`` of ``MIX_WEIGHTS`` found to certify for
        ``c`` (a bisection over the weights: the margin of a mixture grows with the weight on
        the strictly feasible side; the answer is checked whatever it is)."""
        ok = lambda v: kb.dual_margin(self.B, self.E, c, v) > kb.DUAL_MARGIN  # noqa: E731
        hi = len(MIX_WEIGHTS) - 1
        best = move(MIX_WEIGHTS[hi])
        if not ok(best):
            return None
        lo = -1  # MIX_WEIGHTS[lo] fails (or lo = -1), MIX_WEIGHTS[hi] passes
        while hi - lo > 1:
            mid = (lo + hi) // 2
            ym = move(MIX_WEIGHTS[mid])
            if ok(ym):
                hi, best = mid, ym
            else:
                lo = mid
        return best

    def dual(self, c: np.ndarray, candidates: list[np.ndarray]) -> tuple[np.ndarray | None, float]:
        """The certified dual point and half-plane value from the solver's ``candidates`` (4,)
        (the lowest value any of them certifies); ``(None, inf)`` if none does. A candidate
        ``y`` just outside the cones (a solver's dual is feasible to its tolerance only) is
        repaired with the smallest passing weight ``s`` of ``MIX_WEIGHTS``: along the lifting
        direction, ``y + s |y| y_d`` (``u_i`` grows by a multiple of ``B_i y_d``, strictly inside
        ``Q``), or towards the anchored strict dual ``y1``, ``(1 - s) y + s y1`` (``Q`` is convex);
        the lower value wins. Phase I of :mod:`stance3d.exact.barrier` gives ``y1`` when neither
        exists."""
        candidates = [y for y in candidates if y is not None and np.all(np.isfinite(y))]
        found = [y for y in candidates if kb.dual_margin(self.B, self.E, c, y) > kb.DUAL_MARGIN]
        if not found:
            for y in candidates:  # in order: the later ones are fallbacks (another sign convention)
                found = self._repaired(c, y)
                if found:
                    self.repairs["dual_mixed"] += 1
                    break
        if not found:
            self.repairs["dual_failed"] += 1
            return None, np.inf
        y = min(found, key=lambda v: self.value(c, v))
        return y, self.value(c, y)

    def _repaired(self, c: np.ndarray, y: np.ndarray) -> list[np.ndarray]:
        """Certified repairs of the uncertified dual ``y`` for ``c`` (see :meth:`dual`)."""
        out = []
        yd = self.lift()
        if yd is not None:
            scale = 1.0 + float(np.linalg.norm(y))
            out.append(self._mixed(c, lambda th: y + (th * scale) * yd))
        y1 = self.anchored(c)
        if y1 is not None:
            out.append(self._mixed(c, lambda th: (1.0 - th) * y + th * y1))
        out = [v for v in out if v is not None]
        if not out:
            y1, _ = self.strict_dual(c)
            if y1 is not None:
                out = [v for v in [self._mixed(c, lambda th: (1.0 - th) * y + th * y1)] if v is not None]
        return out

    def farkas(self, c: np.ndarray, candidates: list[np.ndarray]) -> tuple[np.ndarray | None, float]:
        """A certified half-plane below ``-RUNAWAY`` from a primal-infeasibility certificate
        ``z`` (``B_i z in Q``, ``b . z < 0``) among ``candidates``: ``y + s z`` for a strictly
        feasible ``y`` (or ``0``) and growing ``s``."""
        y1, _ = self.strict_dual(c)
        bases = [np.zeros(4)] if y1 is None else [y1, np.zeros(4)]
        for z in candidates:
            if z is None or not np.all(np.isfinite(z)):
                continue
            bz = float(self.b @ z)
            if not bz < 0.0:
                continue
            for y0 in bases:
                # s such that b . (y0 + s z) is about -10 RUNAWAY, then larger
                s0 = (10.0 * RUNAWAY + abs(float(self.b @ y0))) / -bz
                for s in s0 * 10.0 ** np.arange(0, 7):
                    y = y0 + s * z
                    if kb.dual_margin(self.B, self.E, c, y) > kb.DUAL_MARGIN and self.value(c, y) < -RUNAWAY:
                        return y, self.value(c, y)
        return None, np.inf

    # ---- primal side

    def interior(self) -> np.ndarray | None:
        if not self._interior_done:
            self._interior_done = True
            w = self._interior_fn()
            if w is not None:
                w = np.ascontiguousarray(np.asarray(w, dtype=float).reshape(self.k, 3)).copy()
                res = kb.project(self.B, self.b, w)
                if self.checked(w, self.b, res) and kb.cone_violation(self.B, w) < 0.0:
                    self._interior = w
        return self._interior

    def interior_ray(self) -> np.ndarray | None:
        """A recession ray of the forces strictly inside every cone (the solver's answer for
        the ray problem with ``c = 0``), scaled to ``max |v| = 1``; ``None`` without one."""
        if not self._ray_done:
            self._ray_done = True
            v = self._ray_fn()
            if v is not None:
                v = np.ascontiguousarray(np.asarray(v, dtype=float).reshape(self.k, 3)).copy()
                if np.all(np.isfinite(v)) and np.abs(v).max() > 0.0:
                    v /= np.abs(v).max()
                    res = kb.project(self.B, np.zeros(4), v)
                    if self.checked(v, np.zeros(4), res) and kb.cone_violation(self.B, v) < 0.0:
                        self._ray = v
        return self._ray

    def checked(self, w: np.ndarray, b: np.ndarray, res: float) -> bool:
        """Whether projected forces ``w`` (residual ``res`` from ``_barrier.project``) pass the
        checks of :mod:`stance3d.exact.barrier` -- equations to EQUATION_TOL, cones to PRIMAL_TOL --
        and are small enough for the equation check to mean something: it evaluates
        ``b - sum_i B_i^T w_i`` in floating point, whose rounding (``~1e-16`` of the terms'
        magnitude) must stay below ``EQUATION_TOL (1 + |b|)`` (a solver that runs off to
        ``|w| ~ 1e25`` near an unbounded direction would otherwise pass)."""
        if not (res <= kb.EQUATION_TOL and kb.cone_violation(self.B, w) <= kb.PRIMAL_TOL):
            return False
        terms = float(np.einsum("irp,ir->p", np.abs(self.B), np.abs(w)).max())
        return ROUNDING * terms <= kb.EQUATION_TOL * (1.0 + float(np.abs(b).sum()))

    def primal(self, w: np.ndarray | None) -> np.ndarray | None:
        """Certified local forces ``(k, 3)`` from the solver's ``w``, or ``None``."""
        if w is None:
            return None
        w0 = np.ascontiguousarray(np.asarray(w, dtype=float).reshape(self.k, 3))
        if not np.all(np.isfinite(w0)):
            return None
        w = w0.copy()
        res = kb.project(self.B, self.b, w)
        if self.checked(w, self.b, res):
            return w
        wi = self.interior()
        if wi is not None:
            for th in MIX_WEIGHTS:
                wm = np.ascontiguousarray((1.0 - th) * w + th * wi)
                res = kb.project(self.B, self.b, wm)
                if self.checked(wm, self.b, res):
                    self.repairs["primal_mixed"] += 1
                    return wm
        wd = self.deflated(np.asarray(w0, dtype=float), self.b)
        if wd is not None:
            self.repairs["primal_deflated"] += 1
            return wd
        self.repairs["primal_failed"] += 1
        return None

    def deflated(self, w: np.ndarray, b: np.ndarray) -> np.ndarray | None:
        """``w`` with the contacts that carry next to nothing (``|w_i| <= DEFLATE`` of the
        largest: broken contacts that a solver leaves at its tolerance, on either side of the
        cone's apex) set to zero and the rest projected on ``sum_i B_i^T w_i = b`` (the zeroed
        contacts left out of the projection, so they stay exactly at the apex); ``None`` unless
        that passes the checks."""
        size = np.abs(w).max(axis=1)
        off = size <= DEFLATE * size.max(initial=0.0)
        if not off.any() or off.all():
            return None
        w = w.copy()
        w[off] = 0.0
        Bm = self.B.copy()
        Bm[off] = 0.0
        res = kb.project(Bm, b, w)
        if self.checked(w, b, res):
            return w
        return None

    def ray(self, c: np.ndarray, v: np.ndarray | None) -> np.ndarray | None:
        """A certified unit recession direction (2,) of the section from a candidate primal ray
        ``v`` ``(k, 3)`` increasing along ``c`` (projected on ``sum_i B_i^T v_i = 0`` and checked
        in the cones, deflated if needed), or ``None``."""
        if v is None:
            return None
        v = np.ascontiguousarray(np.asarray(v, dtype=float).reshape(self.k, 3))
        if not np.all(np.isfinite(v)) or not np.abs(v).max(initial=0.0) > 0.0:
            return None
        v = v / np.abs(v).max()
        zero = np.zeros(4)
        vp = v.copy()
        res = kb.project(self.B, zero, vp)
        if not self.checked(vp, zero, res):
            vp = None
            vi = self.interior_ray()
            if vi is not None:
                for th in MIX_WEIGHTS:
                    vm = np.ascontiguousarray((1.0 - th) * v + th * vi)
                    res = kb.project(self.B, zero, vm)
                    if self.checked(vm, zero, res):
                        vp = vm
                        break
            if vp is None:
                vp = self.deflated(v, zero)
            if vp is None:
                return None
        terms = np.einsum("irj,j,ir->ir", self.E, c, vp)
        gain = float(terms.sum())
        if not (gain > 0.0 and gain > RAY_GAIN * float(np.abs(terms).sum())):
            return None
        r = kb.point_of(self.E, np.zeros(2), vp)
        nr = math.hypot(r[0], r[1])
        return r / nr if nr > 0.0 else None

    # ---- one direction into the output arrays

    def point(self, w: np.ndarray) -> np.ndarray:
        return kb.point_of(self.E, self.off, w)


class _Outputs:
    """The 7 arrays of :func:`stance3d.exact.barrier.support_batch` for ``D`` directions."""

    def __init__(self, D: int, k: int):
        self.status = np.full(D, kb.UNDECIDED, dtype=np.int64)
        self.outer = np.full(D, np.inf)
        self.P = np.full((D, 2), np.nan)
        self.W = np.zeros((D, k, 3))
        self.Y = np.zeros((D, 4))
        self.rays = np.full((D, 2), np.nan)
        self.steps = np.zeros(D, dtype=np.int64)

    def solved(self, cert: _Certifier, d: int, c: np.ndarray, ys: list, w) -> None:
        """Row ``d`` from an optimal (or inaccurate) answer: dual candidates ``ys``, forces ``w``."""
        y, val = cert.dual(c, ys)
        if y is not None:
            self.status[d] = kb.OK
            self.outer[d] = val
            self.Y[d] = y
        wc = cert.primal(w)
        if wc is not None:
            self.W[d] = wc
            self.P[d] = cert.point(wc)

    def infeasible(self, cert: _Certifier, d: int, c: np.ndarray, zs: list) -> None:
        y, val = cert.farkas(c, zs)
        if y is not None:
            self.status[d] = kb.EMPTY
            self.outer[d] = val
            self.Y[d] = y

    def unbounded(self, cert: _Certifier, d: int, c: np.ndarray, v) -> None:
        r = cert.ray(c, v)
        if r is not None:
            self.status[d] = kb.UNBOUNDED
            self.rays[d] = r

    def result(self) -> tuple:
        return self.status, self.outer, self.P, self.W, self.Y, self.rays, self.steps


def _stacked(data) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``Bt`` ``(m, 3k)`` (the active rows of ``sum_i B_i^T w_i``), ``Et`` ``(2, 3k)`` and the
    active dual components ``(m,)``, for ``w`` flattened contact by contact."""
    active = np.flatnonzero(np.any(data.B != 0.0, axis=(0, 1)))
    k = len(data.B)
    Bt = np.ascontiguousarray(data.B[:, :, active].transpose(2, 0, 1).reshape(len(active), 3 * k))
    Et = np.ascontiguousarray(data.E.transpose(2, 0, 1).reshape(2, 3 * k))
    return Bt, Et, active


def _solver_tol(tol: float) -> float:
    """Clarabel's gap and feasibility tolerances for a section tolerance ``tol`` (m): never
    looser than 1e-10, so that the duals' infeasibility (about this relative size; each costs a
    repair in proportion) and the per-direction gap stay far below ``tol``."""
    return max(min(1e-10, tol / 100.0), 1e-12)


def _settings(tol: float) -> dict:
    t = _solver_tol(tol)
    return {"tol_gap_abs": t, "tol_gap_rel": t, "tol_feas": t, "tol_infeas_abs": t, "tol_infeas_rel": t,
            "tol_ktratio": min(1e-6, t * 100.0), "max_iter": 200}


# --------------------------------------------------------------------------------------------
# Clarabel's own API


def _clarabel_oracle(data, tol: float) -> Oracle:
    """One :class:`clarabel.DefaultSolver` built and solved per direction on

        min -c . Et w   s.t.  Bt w + s0 = b (s0 = 0),   -w_i + s_i = 0 (s_i in SOC(3)),

    whose dual ``z = (z0, z_1 .. z_k)`` has ``z_i = B_i z0 - E_i c``: ``y = z0`` directly."""
    k = len(data.B)
    Bt, Et, active = _stacked(data)
    m = len(active)
    A = sparse.csc_matrix(np.vstack([Bt, -np.eye(3 * k)]))
    rhs = np.concatenate([data.b[active], np.zeros(3 * k)])
    cones = ([clarabel.ZeroConeT(m)] if m else []) + [clarabel.SecondOrderConeT(3)] * k
    P = sparse.csc_matrix((3 * k, 3 * k))
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    for key, val in _settings(tol).items():
        setattr(settings, key, val)
    S = clarabel.SolverStatus
    solved = (S.Solved, S.AlmostSolved, S.MaxIterations, S.MaxTime, S.InsufficientProgress, S.NumericalError)

    def solve(c: np.ndarray):
        return clarabel.DefaultSolver(P, -(Et.T @ c), A, rhs, cones, settings).solve()

    def y_of(z: np.ndarray) -> np.ndarray:
        y = np.zeros(4)
        y[active] = z[:m]
        return y

    def interior():
        sol = solve(np.zeros(2))
        return np.array(sol.x) if sol.status in (S.Solved, S.AlmostSolved) else None

    def interior_ray():
        # sum_i B_i^T v_i = 0, sum_i v_i0 = 1, v_i in Q, no objective: near the analytic centre
        norm = np.zeros((1, 3 * k))
        norm[0, 0::3] = 1.0
        Ar = sparse.csc_matrix(np.vstack([Bt, norm, -np.eye(3 * k)]))
        br = np.concatenate([np.zeros(m), [1.0], np.zeros(3 * k)])
        cr = [clarabel.ZeroConeT(m + 1)] + [clarabel.SecondOrderConeT(3)] * k
        sol = clarabel.DefaultSolver(P, np.zeros(3 * k), Ar, br, cr, settings).solve()
        return np.array(sol.x) if sol.status in (S.Solved, S.AlmostSolved) else None

    # the ray of largest gain: max c . Et v s.t. Bt v = 0, sum_i v_i0 <= 1, v_i in SOC(3)
    norm_row = np.zeros((1, 3 * k))
    norm_row[0, 0::3] = 1.0
    A_ray = sparse.csc_matrix(np.vstack([Bt, norm_row, -np.eye(3 * k)]))
    b_ray = np.concatenate([np.zeros(m), [1.0], np.zeros(3 * k)])
    cones_ray = ([clarabel.ZeroConeT(m)] if m else []) + [clarabel.NonnegativeConeT(1)] + \
        [clarabel.SecondOrderConeT(3)] * k

    def best_ray(c: np.ndarray):
        sol = clarabel.DefaultSolver(P, -(Et.T @ c), A_ray, b_ray, cones_ray, settings).solve()
        return sol, (np.array(sol.x) if sol.status in (S.Solved, S.AlmostSolved) else None)

    # largest-margin dual: x = (y_active, s), max s s.t. u_i - s e0 in SOC(3), s <= 1
    Am = np.zeros((3 * k + 1, m + 1))
    for i in range(k):
        Am[3 * i:3 * i + 3, :m] = -data.B[i][:, active]
        Am[3 * i, m] = 1.0
    Am[3 * k, m] = 1.0
    Am = sparse.csc_matrix(Am)
    qm = np.zeros(m + 1)
    qm[m] = -1.0
    cm = [clarabel.SecondOrderConeT(3)] * k + [clarabel.NonnegativeConeT(1)]
    Pm = sparse.csc_matrix((m + 1, m + 1))

    def anchor(c: np.ndarray):
        bm = np.concatenate([-(data.E @ c).reshape(3 * k), [1.0]])
        sol = clarabel.DefaultSolver(Pm, qm, Am, bm, cm, settings).solve()
        if sol.status not in (S.Solved, S.AlmostSolved):
            return None
        return y_of(np.array(sol.x))

    cert = _Certifier(data, interior, interior_ray, anchor)

    def oracle(C, Y0, warm):
        out = _Outputs(len(C), k)
        for d in range(len(C)):
            c = np.ascontiguousarray(C[d], dtype=float)
            sol = solve(c)
            out.steps[d] = sol.iterations
            x, z = np.array(sol.x), np.array(sol.z)
            if sol.status in (S.PrimalInfeasible, S.AlmostPrimalInfeasible):
                out.infeasible(cert, d, c, [y_of(z)])
            elif sol.status in solved and len(x) == 3 * k and len(z) == m + 3 * k:
                y = y_of(z)
                out.solved(cert, d, c, [y, -y], x)
            if out.status[d] == kb.UNDECIDED:
                # unbounded, or a direction next to the recession cone's polar that the solver
                # could not finish: the ray of largest gain (the solver's own certificate is any
                # improving ray; the best one lies on the cone's edge, which the inner bound near
                # the window depends on)
                sol_r, v = best_ray(c)
                out.steps[d] += sol_r.iterations
                out.unbounded(cert, d, c, v)
                if out.status[d] == kb.UNDECIDED and sol.status in (S.DualInfeasible, S.AlmostDualInfeasible):
                    out.unbounded(cert, d, c, x)
        return out.result()

    oracle.certifier = cert  # type: ignore[attr-defined]  (repair counters, for diagnostics)
    return oracle


# --------------------------------------------------------------------------------------------
# cvxpy (DPP, compiled once) + Clarabel


def _cvxpy_oracle(data, tol: float) -> Oracle:
    """One parametrised problem (parameter ``c``), compiled on the first solve and re-solved per
    direction; a second one (same parameter) for recession rays where the first is unbounded."""
    import cvxpy as cp

    k = len(data.B)
    Bt, Et, active = _stacked(data)
    m = len(active)
    c = cp.Parameter(2)
    w = cp.Variable(3 * k)
    socs = [cp.SOC(w[3 * i], w[3 * i + 1:3 * i + 3]) for i in range(k)]
    eq = Bt @ w == data.b[active]
    prob = cp.Problem(cp.Maximize(c @ (Et @ w)), ([eq] if m else []) + socs)
    assert prob.is_dcp(dpp=True)
    v = cp.Variable(3 * k)
    ray_cons = [cp.SOC(v[3 * i], v[3 * i + 1:3 * i + 3]) for i in range(k)]
    ray_cons.append(cp.sum(v[0::3]) <= 1.0)
    if m:
        ray_cons.append(Bt @ v == 0.0)
    ray_prob = cp.Problem(cp.Maximize(c @ (Et @ v)), ray_cons)
    assert ray_prob.is_dcp(dpp=True)
    opts = {"solver": cp.CLARABEL, "accept_unknown": True, **_settings(tol)}
    ok = (cp.OPTIMAL, cp.OPTIMAL_INACCURATE, cp.USER_LIMIT)

    def run(p) -> bool:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                p.solve(**opts)
        except cp.error.SolverError:
            return False
        return True

    def y_of(dual) -> np.ndarray | None:
        if dual is None or not m:
            return None if m else np.zeros(4)
        y = np.zeros(4)
        y[active] = np.asarray(dual, dtype=float).reshape(m)
        return y

    def interior():
        c.value = np.zeros(2)
        if run(prob) and prob.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) and w.value is not None:
            return np.array(w.value)
        return None

    def interior_ray():
        c.value = np.zeros(2)
        if run(ray_prob) and ray_prob.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) and v.value is not None:
            return np.array(v.value)
        return None

    # largest-margin dual (parameter c as well): max s s.t. u_i(y) - s e0 in Q, s <= 1
    ym, sm = cp.Variable(m), cp.Variable()
    margin_cons = [sm <= 1.0]
    for i in range(k):
        u = data.B[i][:, active] @ ym - data.E[i] @ c
        margin_cons.append(cp.SOC(u[0] - sm, u[1:]))
    margin_prob = cp.Problem(cp.Maximize(sm), margin_cons)
    assert margin_prob.is_dcp(dpp=True)

    def anchor(cd: np.ndarray):
        c.value = cd
        if run(margin_prob) and margin_prob.status in ok and ym.value is not None:
            y = np.zeros(4)
            y[active] = ym.value
            return y
        return None

    cert = _Certifier(data, interior, interior_ray, anchor)

    def oracle(C, Y0, warm):
        out = _Outputs(len(C), k)
        for d in range(len(C)):
            cd = np.ascontiguousarray(C[d], dtype=float)
            c.value = cd
            if run(prob):
                out.steps[d] = prob.solver_stats.num_iters or 0
                y = y_of(eq.dual_value) if m else np.zeros(4)
                if prob.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
                    out.infeasible(cert, d, cd, [] if y is None else [y, -y])
                elif prob.status in ok:
                    out.solved(cert, d, cd, [] if y is None else [y, -y],
                               None if w.value is None else np.array(w.value))
            if out.status[d] == kb.UNDECIDED and run(ray_prob):
                # unbounded (cvxpy keeps no certificate), or a direction next to the recession
                # cone's polar that the solver could not finish: the ray of largest gain
                out.steps[d] += ray_prob.solver_stats.num_iters or 0
                if ray_prob.status in ok and v.value is not None:
                    out.unbounded(cert, d, cd, np.array(v.value))
        return out.result()

    oracle.certifier = cert  # type: ignore[attr-defined]
    return oracle


def reference_oracle(data, tol: float, solver: str) -> Oracle:
    """Support solves for :func:`stance3d.exact.section.exact_section` by ``solver`` (``"cvxpy"``:
    a DPP problem re-solved by Clarabel through cvxpy; ``"clarabel"``: Clarabel's API, a solver
    per direction) for ``data`` (:class:`stance3d.exact.section.ExactData`) and section tolerance ``tol``
    (m). Returns ``oracle(C, Y0, warm)`` for unit directions ``C`` ``(D, 2)`` with the outputs of
    :func:`stance3d.exact.barrier.support_batch`: ``status`` ``(D,)`` int64 (``OK``, ``UNBOUNDED``,
    ``UNDECIDED``, ``EMPTY``), ``outer`` ``(D,)`` certified upper bounds of ``c . x`` (m; inf
    without a certificate), ``P`` ``(D, 2)`` certified section points (NaN without one), ``W``
    ``(D, k, 3)`` their local forces, ``Y`` ``(D, 4)`` the certified duals, ``rays`` ``(D, 2)``
    certified unit recession directions (NaN unless ``UNBOUNDED``), ``steps`` ``(D,)`` the
    solver's iterations for the direction. ``Y0`` and ``warm`` (warm starts) are ignored. The
    returned function carries ``.certifier`` (repair counters, for diagnostics)."""
    if solver not in REFERENCE_SOLVERS:
        raise StanceError(f"reference_oracle: unknown solver {solver!r} "
                          f"(one of {', '.join(REFERENCE_SOLVERS)})")
    return _cvxpy_oracle(data, tol) if solver == "cvxpy" else _clarabel_oracle(data, tol)


# --------------------------------------------------------------------------------------------
# the direct membership oracle, in world coordinates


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
        for key, val in _settings(1e-8).items():
            setattr(self.settings, key, val)

    def solve(self, p: np.ndarray) -> tuple[float, np.ndarray | None]:
        """``(t*, forces (k, 3) per unit |f|)`` at CoM ``p`` (3,); ``(inf, None)`` when the
        equilibrium equations have no solution at all (or Clarabel fails)."""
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
    coordinates, independently of :mod:`stance3d.exact.section`."""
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
    no :class:`stance3d.exact.section.ExactData`); decided to Clarabel's tolerance (``FEASIBLE_SLACK``
    per unit force), so use it on points at least ~1e-7 m from the region's boundary."""
    system = _WorldSystem(stance, wrench)
    c, single = _com_points(com)
    out = np.array([system.solve(p)[0] <= FEASIBLE_SLACK for p in c], dtype=bool)
    return bool(out[0]) if single else out


__all__ = ["exact_balancing_forces", "is_feasible_exact", "reference_oracle"]
