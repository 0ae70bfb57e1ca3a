"""Feasible equilibrium strips (Theorem 1).

For contacts ``x_i`` with forces ``f_i`` in their cones and an external wrench
``w = (f_ext, tau_ext)``, equilibrium (eq. 1) is ``sum f_i = -f_ext`` and
``sum cross(x_i - x, f_i) = -tau_ext``. With ``T = sum cross(x_i, f_i)`` the contact torque
about the origin, the second equation reads ``tau(x) = cross(x, f_ext) + tau_ext = -T``, so the
feasible region is ``R(w) = {x : tau_min <= tau(x) <= tau_max}`` with ``[tau_min, tau_max]`` the
range of ``-T`` over the force polytope ``{f >= 0 : G_f f = -f_ext}`` (eq. 2 and the LPs 4).

In coordinates, with ``d = f_ext / |f_ext|`` and the unit normal ``n = (-d_y, d_x)`` (``n = (1, 0)``
for gravity, so the strip coordinate is plain ``x``), ``tau(x) = -|f_ext| n.x + tau_ext`` and
``R(w) = {x : lo <= n.x <= hi}`` with ``lo = (tau_ext - tau_max)/|f_ext|`` and
``hi = (tau_ext - tau_min)/|f_ext|``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from . import lp
from .contact import Stance, as_stance, cross
from .errors import SolverError, StanceError
from .frozen import Value, readonly, readonly_mapping
from .polygon import ConvexPolygon
from .units import length_unit
from .validate import points as as_points
from .validate import scalar, tolerance
from .wrench import Wrench, as_wrench


@dataclass(frozen=True, eq=False)
class FeasibleStrip(Value):
    """The feasible equilibrium region of one wrench: a strip parallel to ``f_ext``.

    Attributes
    ----------
    wrench:
        the external wrench.
    direction, normal:
        unit vectors along ``f_ext`` and across the strip (``normal = J direction``).
    tau_min, tau_max:
        the paper's torque interval (N m, eq. 4); ``-inf``/``inf`` when the contacts can resist
        unbounded torque (internal squeezing forces), ``nan``-free.
    lo, hi:
        the strip in the coordinate ``u = normal . x`` (m): ``lo <= u <= hi``.
    is_empty:
        no centre-of-mass location balances the wrench (the LP is infeasible).
    edge_contacts:
        for the ``lo`` and ``hi`` edges, the contacts whose forces realise it (at most two each;
        Corollary 2.2); empty tuples for an infinite edge.
    method, iterations:
        how it was computed, and the number of solver iterations or sweep steps.
    extra:
        a read-only mapping of method-specific details.

    Arrays are read-only; ``==`` and ``hash`` compare the fields by value except ``extra``
    (:mod:`stance2d.frozen`).
    """

    wrench: Wrench
    direction: np.ndarray
    normal: np.ndarray
    tau_min: float
    tau_max: float
    lo: float
    hi: float
    is_empty: bool
    edge_contacts: tuple[tuple[int, ...], tuple[int, ...]] = ((), ())
    method: str = "lp"
    iterations: int = 0
    extra: Mapping = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "direction", readonly(self.direction))
        object.__setattr__(self, "normal", readonly(self.normal))
        object.__setattr__(self, "extra", readonly_mapping(self.extra))

    @classmethod
    def from_torques(cls, wrench: Wrench, t_min: float, t_max: float, *, empty: bool = False,
                     edge_contacts=((), ()), method: str = "lp", iterations: int = 0,
                     extra: dict | None = None) -> FeasibleStrip:
        """Build from the range ``[t_min, t_max]`` of the contact torque ``T`` about the origin."""
        f = np.asarray(wrench.force, dtype=float)
        mag = float(np.linalg.norm(f))
        d = f / mag
        n = np.array([-d[1], d[0]])
        if empty:
            t_min, t_max = np.inf, -np.inf
            lo, hi = np.inf, -np.inf
        else:
            lo = (wrench.torque + t_min) / mag
            hi = (wrench.torque + t_max) / mag
        return cls(wrench, d, n, float(-t_max), float(-t_min), float(lo), float(hi), bool(empty),
                   tuple(tuple(int(i) for i in e) for e in edge_contacts), method, int(iterations),
                   dict(extra or {}))

    @property
    def width(self) -> float:
        """``hi - lo`` in metres (0 for a line, ``inf`` if unbounded, ``-inf`` if empty)."""
        return self.hi - self.lo if not self.is_empty else -np.inf

    @property
    def is_line(self) -> bool:
        """The strip has degenerated to a line parallel to ``f_ext`` (section 2.2's remark)."""
        return self.is_bounded and self.width <= 1e-12 * max(1.0, abs(self.lo))

    @property
    def is_bounded(self) -> bool:
        """Both edges are finite lines."""
        return (not self.is_empty) and np.isfinite(self.lo) and np.isfinite(self.hi)

    def contains(self, points: object, tol: float = 1e-9) -> np.ndarray | bool:
        """Whether CoM locations ``(n, 2)`` (or one ``(2,)``) lie in the strip, within ``tol`` m."""
        p, single = as_points(points, 2)
        tol = tolerance(tol, "tol", "contains")
        if self.is_empty:
            out = np.zeros(len(p), bool)
        else:
            u = p @ self.normal
            out = (u >= self.lo - tol) & (u <= self.hi + tol)
        return bool(out[0]) if single else out

    def x_interval(self) -> tuple[float, float]:
        """For a vertical strip (``f_ext`` vertical), the ``x`` range ``(x_min, x_max)``."""
        if abs(self.direction[0]) > 1e-12:
            raise StanceError("x_interval: the strip is not vertical (the force is not vertical)")
        if self.is_empty:
            return (np.inf, -np.inf)
        if self.normal[0] > 0:
            return (self.lo, self.hi)
        return (-self.hi, -self.lo)

    def edges(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """The finite edge lines as ``(point, direction)`` pairs (``lo`` edge first)."""
        return [(u * self.normal, self.direction.copy())
                for u in (self.lo, self.hi) if np.isfinite(u) and not self.is_empty]

    @property
    def polygon(self) -> ConvexPolygon:
        """The strip as a :class:`ConvexPolygon` (for intersections)."""
        if self.is_empty:
            return ConvexPolygon.empty()
        return ConvexPolygon.from_halfplanes([self.normal, -self.normal], [self.hi, -self.lo])

    def shifted(self, delta: float) -> FeasibleStrip:
        """The strip moved by ``delta`` metres along ``normal``."""
        delta = scalar(delta, "delta", "shifted")
        if self.is_empty:
            return self
        mag = float(np.linalg.norm(self.wrench.force))
        return FeasibleStrip(self.wrench, self.direction, self.normal,
                             self.tau_min - delta * mag, self.tau_max - delta * mag,
                             self.lo + delta, self.hi + delta, False, self.edge_contacts,
                             self.method, self.iterations, self.extra)


def wrench_matrix(stance: Stance) -> tuple[np.ndarray, np.ndarray]:
    """``G_f`` (``(2, 2k)``, the generators as columns) and the torque row ``c`` with
    ``c_a = cross(x_a, g_a)`` so that ``T = c . f`` (so ``c = -G_tau`` of eq. 2)."""
    g = stance.generators
    return g.T.copy(), cross(stance.generator_points, g)


def _linprog(cost: np.ndarray, A: np.ndarray, b: np.ndarray):
    res = lp.solve(cost, A, b)
    if res.status not in (0, 2, 3):
        raise SolverError(res.message, res.status, "HiGHS")
    return res


def torque_range(stance: Stance, force: np.ndarray) -> tuple[float, float, tuple, tuple, int, bool]:
    """Range of the contact torque ``T`` about the origin over the force polytope for ``f_ext``.

    Returns ``(t_min, t_max, support_min, support_max, iterations, empty)``; supports are
    generator indices. Solved about the contacts' centroid for conditioning.
    """
    A, _ = wrench_matrix(stance)
    mag = float(np.linalg.norm(force))
    b = -np.asarray(force, dtype=float) / mag
    # Force balance in the frame (d, n) of f_ext: HiGHS drops coefficients below 1e-9, which
    # in world axes can be a real component of a slightly tilted scene; in this frame a tiny
    # entry is a generator within 1e-9 rad of parallel to f_ext, where dropping it is harmless.
    frame = np.array([-b, [b[1], -b[0]]])
    A, b = frame @ A, np.array([-1.0, 0.0])
    o, unit = length_unit(stance.positions)  # torques in units of the stance's size (units.py)
    c = cross((stance.generator_points - o) / unit, stance.generators)
    shift = float(cross(o, -np.asarray(force, dtype=float) / mag))  # T_origin = T_o + o x sum f
    out = []
    iters = 0
    for sign in (1.0, -1.0):
        res = _linprog(sign * c, A, b)
        iters += int(getattr(res, "nit", 0) or 0)
        if res.status == 2:
            if res.message and "unbounded" in res.message.lower():
                probe = _linprog(np.zeros_like(c), A, b)
                if probe.status == 0:
                    out.append((-sign * np.inf, ()))
                    continue
            return np.inf, -np.inf, (), (), iters, True
        if res.status == 3:
            out.append((-sign * np.inf, ()))
            continue
        # the optimum from its basis (at most two generators, Prop. 2.1): the LP value to
        # machine precision instead of the solver's tolerance
        x = lp.polish(A, b, c, res.x)
        out.append((float(c @ x), tuple(int(i) for i in np.flatnonzero(x > 1e-9 * max(1.0, x.max())))))
    (t_min, s_min), (t_max, s_max) = out
    return (mag * (unit * t_min + shift), mag * (unit * t_max + shift), s_min, s_max, iters, False)


def feasible_strip(stance: Stance, wrench: Wrench | None = None) -> FeasibleStrip:
    """Theorem 1: the feasible equilibrium strip ``R(w)`` by the two LPs (4), solved with HiGHS.

    ``wrench=None`` is nominal gravity. Works for every stance (one contact, collinear contacts,
    cones pointing anywhere); an infeasible LP gives an empty strip and an unbounded one an
    infinite edge.
    """
    stance = as_stance(stance)
    w = as_wrench(wrench)
    t_min, t_max, s_min, s_max, iters, empty = torque_range(stance, w.force)
    to_contacts = [tuple(sorted({i // 2 for i in s})) for s in (s_min, s_max)]
    return FeasibleStrip.from_torques(w, t_min, t_max, empty=empty,
                                      edge_contacts=tuple(to_contacts), method="lp",
                                      iterations=iters)


def essential_contacts(stance: Stance, wrench: Wrench | None = None) -> tuple[int, ...]:
    """Corollary 2.2: the (at most four) contacts whose pairwise strips give both edges of
    ``R(w)``; every other contact can be removed without changing the strip."""
    strip = feasible_strip(stance, wrench)
    return tuple(sorted(set(strip.edge_contacts[0]) | set(strip.edge_contacts[1])))
