"""Certification of external solvers' answers for exact Coulomb cones, shared by every
reference solver (:mod:`stance3d.exact.reference`).

The reference solvers solve the primal of :mod:`stance3d.exact.barrier`,

    h(c) = max  c . sum_i E_i^T w_i   s.t.  sum_i B_i^T w_i = b,   w_i in Q = {w0 >= |(w1, w2)|},

and read the dual ``y`` (``u_i = B_i y - E_i c in Q``) off the equality constraint. Nothing the
solver reports is trusted as such: :class:`Certifier` re-checks its answer with the checks of
:mod:`stance3d.exact.barrier`, so that a solver tolerance never decides a side, and
:class:`Outputs` collects the checked rows in the layout of
:func:`stance3d.exact.barrier.support_batch`:

* outer: ``c . x <= b . y + c . offset`` only when ``barrier.dual_margin(B, E, c, y) >
  DUAL_MARGIN`` (weak duality), the value from ``barrier.certified_value`` raised by
  ``VALUE_SLACK``. A solver's ``y`` is feasible to its tolerance only (it misses the cones of
  sticking contacts, whose ``u_i`` sit at the apex, by ~1e-12): it is repaired with the smallest
  passing weight ``s`` of ``MIX_WEIGHTS``, along a lifting direction ``y + s |y| y_d`` (every
  ``B_i y_d`` strictly inside ``Q``; exists when no internal forces are possible) or towards a
  strictly feasible ``y1``, ``(1 - s) y + s y1``, with ``y1`` a conic combination of the solver's
  largest-margin duals of the two anchor directions bracketing ``c`` (``u`` is linear in
  ``(y, c)`` and ``Q`` convex), and phase I (``barrier.strict_dual``) as the last resort; the
  lower value wins.
* inner: the forces are projected on ``sum_i B_i^T w_i = b`` (``barrier.project``) and kept when
  the residual is below ``EQUATION_TOL`` (and rounding cannot hide a larger one, see
  :meth:`Certifier.checked`) and ``barrier.cone_violation <= PRIMAL_TOL``; otherwise mixed
  (smallest passing weight) with a strictly interior equilibrium, the same solver's answer for
  ``c = 0`` (an interior-point method ends near the analytic centre when every feasible point is
  optimal), or else with the nearly unloaded contacts zeroed (``DEFLATE``).
* a primal-infeasibility certificate ``z`` (``B_i z in Q``, ``b . z < 0``) gives ``EMPTY`` with
  the half-plane of ``y + s z`` (``y`` strictly feasible, ``s`` large), kept only when its value
  is below ``-RUNAWAY`` and checked like any other half-plane; opposite ones then certify the
  empty section.
* a direction without a certified half-plane gets the solver's ray of largest gain, projected
  on ``sum_i B_i^T v_i = 0`` and checked in the cones (mixed with the ray problem's answer for
  ``c = 0`` if needed); it must gain along ``c``: then ``UNBOUNDED`` with the recession direction
  ``sum_i E_i^T v_i``.
* anything else (solver errors, no certificate) is ``UNDECIDED``: no half-plane, and a section
  point only when the forces certify.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from . import barrier as kb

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
# a generous bound on the relative rounding of b - sum_i B_i^T w_i (see Certifier.checked)
ROUNDING = 1e-15
# contacts carrying at most this fraction of the largest local force count as broken when a
# solver's forces or ray fail the cone check (they are zeroed and the rest re-projected)
DEFLATE = 1e-7
# ray certificates: the gain c . r must exceed this multiple of the magnitude of its terms
RAY_GAIN = 1e-12


class Certifier:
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
        return kb.strict_dual(self.B, self.E, c)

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
        """Whether projected forces ``w`` (residual ``res`` from ``barrier.project``) pass the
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


class Outputs:
    """The 7 arrays of :func:`stance3d.exact.barrier.support_batch` for ``D`` directions."""

    def __init__(self, D: int, k: int):
        self.status = np.full(D, kb.UNDECIDED, dtype=np.int64)
        self.outer = np.full(D, np.inf)
        self.P = np.full((D, 2), np.nan)
        self.W = np.zeros((D, k, 3))
        self.Y = np.zeros((D, 4))
        self.rays = np.full((D, 2), np.nan)
        self.steps = np.zeros(D, dtype=np.int64)

    def solved(self, cert: Certifier, d: int, c: np.ndarray, ys: list, w) -> None:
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

    def infeasible(self, cert: Certifier, d: int, c: np.ndarray, zs: list) -> None:
        y, val = cert.farkas(c, zs)
        if y is not None:
            self.status[d] = kb.EMPTY
            self.outer[d] = val
            self.Y[d] = y

    def unbounded(self, cert: Certifier, d: int, c: np.ndarray, v) -> None:
        r = cert.ray(c, v)
        if r is not None:
            self.status[d] = kb.UNBOUNDED
            self.rays[d] = r

    def result(self) -> tuple:
        return self.status, self.outer, self.P, self.W, self.Y, self.rays, self.steps



__all__ = ["MIX_WEIGHTS", "VALUE_SLACK", "Certifier", "Outputs"]
