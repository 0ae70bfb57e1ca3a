"""The exact boundary of a 3-contact cross-section with quadratic cones, traced piece by piece.

The boundary of the exact section (:mod:`stance3d.silhouette` tabulates what each contact mode
draws) is made of four kinds of pieces, each computed from its own exact condition:

* **curved arcs** (two or three contacts sliding, none broken), followed by continuation in the
  support direction ``theta``: at each ``theta`` the mode's Lagrange system plus the direction
  condition is a square system, lambdified from sympy and solved by Newton from a tangent
  predictor. The sliding forces are written in *generator form* (:class:`_Mode`): on the
  polynomial form ``c_i = 0`` a multiplier grows like ``1 / |f_i|`` as a force vanishes and the
  Newton matrix becomes singular (condition 1e17) well before the corner -- arcs then stopped
  1e-4 m short of it; in generator form the system stays regular and the force's length simply
  reaches zero there. Mode changes (a multiplier reaching zero: the contact sticks; a sticking
  cone's slack reaching zero: it slides; a force's length reaching zero: a corner) are bisected
  in ``theta`` to ``EVENT_TOL`` and the arc goes on in the new mode. A step is accepted only if
  the two points are each extreme in their own direction against the other (support points of a
  convex set), the new one is inside every certified half-plane of the SOCP section, Newton lands
  near the tangent's prediction and the move is at most ``MAX_MOVE`` (so that the points sample
  the arc). Arcs are started from the certified SOCP section's support points;
* **contact-line edges** on the line through two contacts with the third broken: the 2-contact
  stance holds the CoM only on that line, and the edge's ends are the extreme positions along it
  for which some internal force keeps both forces in their cones. With ``f_b = 0`` the forces
  are affine in (position ``s``, internal force ``t``); at fixed ``s`` each cone admits an
  interval of ``t`` (the roots of a quadratic), so the ends are where the two intervals stop
  meeting, found by bisection on ``s``; an end where one contact holds alone is solved as a
  linear system. Such an edge is on the boundary when the broken contact's cone can only push
  the CoM to one side of that line (its moment about the axis through the other two contacts has
  one sign);
* **ruled pieces**: a cone is a ruled surface, so the set of balancing forces at one support
  direction can be a segment along which the sliding contacts keep fixed generators (one force
  shrinking to zero at a corner). Continuation stops at its first end (the next step would jump
  along it); the piece joins that end to the next piece's start, is checked to lie on the arc's
  supporting line, and its mode is read off the midpoint of its two end solutions (itself a
  solution: the balancing set is convex);
* **vertices**: a contact that holds the body alone (the vertical in its cone) at a support point.

The pieces are put in counter-clockwise order of their support directions; consecutive pieces
meet to ``CLOSE_TOL``. A join that is not on a supporting line raises ``RuntimeError`` (a piece
would be missing), rather than return a boundary with a chord in it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from types import MappingProxyType

import numpy as np

from stance2d.errors import StanceError

from ..contact import Stance
from ..problem import as_stance
from .system import BROKEN, SLIDING, STICKING, SilhouetteSystem, derive

EVENT_TOL = 1e-13  # rad: bisection of an event's theta
NEWTON_TOL = 1e-13  # residual of the square system (unit weight, metres)
STEP = np.radians(0.5)  # rad: the continuation step in theta
BREAK_TOL = 1e-9  # a force below this (per unit weight) is broken
MAX_STEPS = 20_000
# m: consecutive pieces meet to this (a corner, bisected to 1e-13 rad, moves up to ~100 m/rad)
CLOSE_TOL = 1e-11
MAX_MOVE = 0.02  # m: the largest step along an arc, so that its points sample it
SLIDE_TOL = 1e-9  # relative cone slack below which a contact slides (mode labels)


@dataclass(frozen=True, eq=False)
class Arc:
    """One piece of the exact boundary: ``mode`` (a contact mode per contact), ``kind``
    (``"curved"`` or ``"straight"``), ``points`` ``(n, 2)`` along it (CoM plane, metres),
    ``thetas`` ``(n,)`` their support directions (a straight piece has one), ``forces``
    ``(n, k, 3)`` per unit weight, ``params`` ``(n, 2 + r)`` the solution ``(x, y, u)`` of the
    silhouette system at each point, ``residual`` the largest residual of the mode's silhouette
    equations at ``params`` (:func:`silhouette_residual`). Arrays are read-only; equality is
    identity (``eq=False``)."""

    mode: tuple
    kind: str
    points: np.ndarray
    thetas: np.ndarray
    forces: np.ndarray
    params: np.ndarray
    residual: float = 0.0

    def __post_init__(self) -> None:
        for name in ("points", "thetas", "forces", "params"):
            a = np.array(getattr(self, name), dtype=float)
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    @property
    def start(self) -> np.ndarray:
        return self.points[0]

    @property
    def end(self) -> np.ndarray:
        return self.points[-1]

    @property
    def length(self) -> float:
        return float(np.sum(np.linalg.norm(np.diff(self.points, axis=0), axis=1)))


@dataclass(frozen=True, eq=False)
class ExactBoundary:
    """The boundary of the exact section as ``arcs`` in counter-clockwise order, the SOCP
    ``section`` it was seeded from and the sympy ``system``.

    Immutable: the lambdified system of every curved arc's mode (those the tracer built, and any
    missing one) is built at construction and kept in a read-only mapping, so
    :meth:`support_point` fills no cache. Equality is identity (``eq=False``): a boundary is a
    traced certificate with its own samples, and its arrays have no single-valued ``==``;
    ``hash`` is the identity hash."""

    arcs: tuple
    section: object
    system: SilhouetteSystem
    _modes: Mapping = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        modes = dict(self._modes)
        for a in self.arcs:
            if a.kind == "curved" and a.mode not in modes:
                A = next(iter(modes.values())).A if modes else _Affine(self.system)
                modes[a.mode] = _Mode(self.system, a.mode, A)
        object.__setattr__(self, "_modes", MappingProxyType(modes))

    @cached_property
    def points(self) -> np.ndarray:
        """The arcs' points in order, ``(n, 2)`` (each arc's end repeats as the next's start)."""
        P = np.vstack([a.points for a in self.arcs]) if self.arcs else np.zeros((0, 2))
        P.setflags(write=False)
        return P

    @cached_property
    def corners(self) -> np.ndarray:
        """Arc end points (mode changes), ``(m, 2)``."""
        P = np.array([a.end for a in self.arcs]) if self.arcs else np.zeros((0, 2))
        P.setflags(write=False)
        return P

    def support_point(self, theta: float) -> np.ndarray:
        """The exact boundary point with outward normal ``(cos theta, sin theta)``: by Newton on
        the silhouette system of the curved arc whose directions contain ``theta``, else the
        extreme piece end (a corner, whose normal cone holds ``theta``)."""
        for a in self.arcs:
            if a.kind != "curved":
                continue
            lo, hi = a.thetas[0], a.thetas[-1]
            t = lo + np.mod(theta - lo, 2 * np.pi)
            if t <= hi:
                M = self._modes[a.mode]
                j = int(np.argmin(np.abs(a.thetas - t)))
                z, ok = M.newton(M.seed(a.params[j], a.thetas[j]), a.thetas[j])
                # continuation from the nearest sample (at most MAX_MOVE away along the arc)
                for k in range(1, 5):
                    if not ok:
                        break
                    t_k = a.thetas[j] + (t - a.thetas[j]) * k / 4
                    dz = M.solve(z, t_k - (t - a.thetas[j]) / 4, -np.asarray(M.dth(z, t_k), float))
                    z, ok = M.newton(z + dz * (t - a.thetas[j]) / 4, t_k)
                if ok:
                    return z[:2]
        d = np.array([np.cos(theta), np.sin(theta)])
        P = self.points
        return P[int(np.argmax(P @ d))].copy()

    def __repr__(self) -> str:
        kinds = [f"{a.kind} {'/'.join(m[:2] for m in a.mode)}" for a in self.arcs]
        return f"ExactBoundary({len(self.arcs)} arcs: {', '.join(kinds)})"


class _Affine:
    """The forces of :func:`derive` as numbers: ``f_i(X) = F0[i] + G[i] @ X`` for
    ``X = (x, y, u)``, and the cone quadratics ``c_i = f_i^T Q_i f_i`` (the same polynomial as
    ``S.cones[i]``, evaluated in floats)."""

    def __init__(self, S: SilhouetteSystem):
        import sympy as sp

        X = S.variables
        zero = dict.fromkeys(X, 0)
        self.G = np.array([[[float(sp.diff(f, v)) for v in X] for f in F] for F in S.forces])
        self.F0 = np.array([[float(f.subs(zero)) for f in F] for F in S.forces])
        st = S.stance
        n = st.normals
        nn = np.sum(n * n, axis=1)
        self.n = n
        self.mu = st.mu
        self.Q = ((st.mu ** 2 + 1)[:, None, None] * n[:, :, None] * n[:, None, :]
                  - nn[:, None, None] * np.eye(3))

    def forces(self, X: np.ndarray) -> np.ndarray:
        """``(..., k, 3)`` for ``X`` ``(..., 2 + r)``."""
        return self.F0 + np.einsum("kjv,...v->...kj", self.G, X)

    def mode(self, X: np.ndarray) -> tuple:
        """The contact mode a solution implies: broken (force below ``BREAK_TOL``), sliding
        (cone slack below ``SLIDE_TOL`` of ``|n|^2 |f|^2``), else sticking."""
        F = self.forces(X)
        out = []
        for i, f in enumerate(F):
            ff = f @ f
            if np.sqrt(ff) <= BREAK_TOL:
                out.append(BROKEN)
            elif f @ self.Q[i] @ f <= SLIDE_TOL * (self.n[i] @ self.n[i]) * ff:
                out.append(SLIDING)
            else:
                out.append(STICKING)
        return tuple(out)


class _Mode:
    """The lambdified square system of one mode without broken contacts, in *generator form*.

    A sliding contact's force is written on its cone, ``f_i(X) = rho_i g_i(phi_i)`` with the
    generator ``g_i = n_i + mu_i |n_i| (cos phi_i t1_i + sin phi_i t2_i)``, and the Lagrange
    condition of the projection with the cone's normal along that generator,
    ``(cos theta, sin theta, 0...) + sum_S kappa_i G_i^T (g_i x g_i') = 0`` (``G_i`` the force's
    Jacobian in ``X = (x, y, u)``). Unknowns ``(X, (rho_i, phi_i, kappa_i) for i in S)``:
    ``5 + 3 s`` of them and as many equations. It is the Lagrange system of
    :meth:`SilhouetteSystem.lagrange` (``c_i = 0`` with ``kappa_i >= 0`` iff ``lambda_i >= 0``)
    in coordinates that stay regular as a force shrinks to zero: there ``lambda_i`` grows like
    ``1 / |f_i|`` against a cone gradient of size ``|f_i|``, while ``rho_i`` simply reaches zero
    at the corner. A frictionless sliding contact has ``f_i = rho_i n_i`` and two multipliers
    (``phi_i`` becomes the second one)."""

    def __init__(self, S: SilhouetteSystem, mode: tuple, A: _Affine):
        import sympy as sp

        from ..contact import tangent_frame
        from .system import _rational

        self.mode = mode
        self.A = A
        self.r = S.r
        self.sliding = [i for i, m in enumerate(mode) if m == SLIDING]
        self.sticking = [i for i, m in enumerate(mode) if m == STICKING]
        st = S.stance
        t1, t2 = tangent_frame(st.normals)
        self.t1, self.t2 = t1, t2
        th = sp.Symbol("theta")
        X = list(S.variables)
        extra, eqs = [], []
        stat = [sp.cos(th), sp.sin(th)] + [sp.Integer(0)] * S.r
        for i in self.sliding:
            rho, phi, kap = sp.symbols(f"rho{i} phi{i} kappa{i}")
            extra += [rho, phi, kap]
            n = sp.Matrix([_rational(v) for v in st.normals[i]])
            T1 = sp.Matrix([_rational(v) for v in t1[i]])
            T2 = sp.Matrix([_rational(v) for v in t2[i]])
            mu = _rational(st.mu[i])
            if st.mu[i] > 0:
                g = n + mu * (sp.cos(phi) * T1 + sp.sin(phi) * T2)
                nu = kap * g.cross(sp.diff(g, phi))
            else:  # the force is along the normal; the multiplier is any vector across it
                g = n
                nu = kap * T1 + phi * T2
            eqs += list(S.forces[i] - rho * g)
            for v in range(len(X)):
                stat[v] += sum(nu[j] * sp.diff(S.forces[i][j], X[v]) for j in range(3))
        eqs += stat
        unknowns = X + extra
        Jac = sp.Matrix(eqs).jacobian(unknowns)
        self.res = sp.lambdify([unknowns, th], eqs, "numpy")
        self.jac = sp.lambdify([unknowns, th], Jac, "numpy")
        self.dth = sp.lambdify([unknowns, th], [sp.diff(e, th) for e in eqs], "numpy")

    def seed(self, X: np.ndarray, theta: float) -> np.ndarray:
        """Unknowns at ``X = (x, y, u)``: each sliding force's length along ``n`` and its angle
        in the tangent plane, and the multipliers that best satisfy the stationarity rows (least
        squares, with ``rho`` and ``phi`` fixed)."""
        X = np.asarray(X, float)
        F = self.A.forces(X)
        z = np.concatenate([X, *(self.on_cone(i, F[i]) for i in self.sliding)])
        # the stationarity rows are linear in the multipliers: read their matrix off the Jacobian
        J = np.asarray(self.jac(z, theta), float)
        R = np.asarray(self.res(z, theta), float)
        m = 2 + self.r
        cols = [m + 3 * j + 2 for j in range(len(self.sliding))]
        if any(self.A.mu[i] == 0 for i in self.sliding):
            cols += [m + 3 * j + 1 for j, i in enumerate(self.sliding) if self.A.mu[i] == 0]
        rows = slice(3 * len(self.sliding), None)
        sol, *_ = np.linalg.lstsq(J[rows][:, cols], -R[rows], rcond=None)
        z[cols] += sol
        return z

    def on_cone(self, i: int, f: np.ndarray) -> list[float]:
        """``(rho, phi, 0)`` of contact ``i``'s force ``f`` in generator form (multiplier zero)."""
        n = self.A.n[i]
        return [float(f @ n) / float(n @ n), float(np.arctan2(f @ self.t2[i], f @ self.t1[i])), 0.0]

    def newton(self, z, theta, maxit=30):
        z = np.array(z, float)
        for _ in range(maxit):
            R = np.asarray(self.res(z, theta), float)
            if np.max(np.abs(R)) <= NEWTON_TOL:
                return z, True
            try:
                dz = np.linalg.solve(np.asarray(self.jac(z, theta), float), -R)
            except np.linalg.LinAlgError:
                return z, False
            if not np.all(np.isfinite(dz)):
                return z, False
            z = z + dz
        R = np.asarray(self.res(z, theta), float)
        return z, bool(np.max(np.abs(R)) <= 1e2 * NEWTON_TOL)

    def corner(self, z, theta, j: int, maxit: int = 20):
        """Newton on the system plus ``rho_j = 0`` in ``(z, theta)``: where the ``j``-th sliding
        contact's force vanishes along the arc. ``(z, theta)``, or ``(None, None)``."""
        m = 2 + self.r + 3 * j
        z = np.array(z, float)
        for _ in range(maxit):
            R = np.append(np.asarray(self.res(z, theta), float), z[m])
            if np.max(np.abs(R)) <= NEWTON_TOL:
                return z, theta
            J = np.asarray(self.jac(z, theta), float)
            Jt = np.asarray(self.dth(z, theta), float)
            row = np.zeros(len(z) + 1)
            row[m] = 1.0
            K = np.vstack([np.column_stack([J, Jt]), row])
            try:
                step = np.linalg.solve(K, -R)
            except np.linalg.LinAlgError:
                return None, None
            if not np.all(np.isfinite(step)) or abs(step[-1]) > 1e-6:
                return None, None
            z, theta = z + step[:-1], theta + step[-1]
        return None, None

    def solve(self, z, theta, rhs) -> np.ndarray:
        return np.linalg.solve(np.asarray(self.jac(z, theta), float), rhs)

    def signs(self, z) -> dict:
        """What must stay positive along the arc: ``("unslide", i)`` the multiplier of sliding
        contact ``i``, ``("break", i)`` its force's length, ``("slide", i)`` the cone slack of
        sticking contact ``i`` (relative to ``|n|^2 |f|^2``) and ``("break", i)`` its normal
        force."""
        A = self.A
        m = 2 + self.r
        out = {}
        for j, i in enumerate(self.sliding):
            if A.mu[i] > 0:
                out[("unslide", i)] = float(z[m + 3 * j + 2])
            out[("break", i)] = float(z[m + 3 * j])
        F = A.forces(z[:m])
        for i in self.sticking:
            ff = float(F[i] @ F[i])
            out[("slide", i)] = float(F[i] @ A.Q[i] @ F[i]) / max(float(A.n[i] @ A.n[i]) * ff, 1e-300)
            out[("break", i)] = float(A.n[i] @ F[i])
        return out

    def switch(self, z, new: _Mode) -> np.ndarray:
        """The unknowns of ``new`` (one contact more or less sliding) at the same ``X``: kept
        for contacts sliding in both, a new sliding contact's multiplier zero."""
        m = 2 + self.r
        old = {i: z[m + 3 * j:m + 3 * j + 3] for j, i in enumerate(self.sliding)}
        F = self.A.forces(z[:m])
        return np.concatenate([z[:m], *(old[i] if i in old else new.on_cone(i, F[i]) for i in new.sliding)])


def _step(M: _Mode, z, theta, t_new, section):
    """Newton at ``t_new`` from a tangent predictor at ``(z, theta)``; a result is accepted only
    if it stays on the branch of support points: the two points are each extreme in their own
    direction against the other, and the new one is inside every certified half-plane of the
    SOCP section; and Newton lands near the tangent's prediction (within a quarter of the
    predicted move): across a straight piece of the boundary -- a segment of solutions at one
    direction -- the point jumps along the segment however small the step, and that jump must end
    the arc instead of being taken as part of it."""
    try:
        dz = M.solve(z, theta, -np.asarray(M.dth(z, theta), float))
        if not np.all(np.isfinite(dz)):
            return z, False
    except np.linalg.LinAlgError:
        return z, False
    guess = z + dz * (t_new - theta)
    z_new, ok = M.newton(guess, t_new)
    if ok:
        predicted = np.linalg.norm(guess[:2] - z[:2])
        ok = (np.linalg.norm(z_new[:2] - guess[:2]) <= 0.25 * predicted + 1e-10
              and np.linalg.norm(z_new[:2] - z[:2]) <= MAX_MOVE)
    if ok:
        # support points of a convex set: p(theta) maximises d(theta) . p over the section, so
        # neither point may beat the other in its own direction (a critical point on another
        # branch of the silhouette variety does)
        p, q = z[:2], z_new[:2]
        d0 = np.array([np.cos(theta), np.sin(theta)])
        d1 = np.array([np.cos(t_new), np.sin(t_new)])
        slack = 1e-12 * (1.0 + np.linalg.norm(p))
        ok = d0 @ (q - p) <= slack and d1 @ (p - q) <= slack and section.contains(q) >= 0
    return z_new, ok


def _good(M: _Mode, z) -> tuple[bool, dict]:
    s = M.signs(z)
    return all(v >= 0 for v in s.values()), s


def _trace(M: _Mode, z, theta, direction, theta_stop, section):
    """Follow the arc of ``M.mode`` from ``z`` at ``theta`` in ``direction`` (+1 / -1) until
    ``theta_stop`` or an event. Returns ``(thetas, zs, end)`` with ``end = (kind, index)``:
    ``("stop", None)``, ``("unslide" | "slide" | "break", i)`` or ``("fail", None)`` (Newton does
    not continue: a singular system, a segment of solutions)."""
    ths, zs = [theta], [z]
    for _ in range(MAX_STEPS):
        if (theta_stop - theta) * direction <= 0:
            return ths, zs, ("stop", None)
        h = direction * min(STEP, abs(theta_stop - theta))
        z_new, ok = _step(M, z, theta, theta + h, section)
        while not ok and abs(h) > 1e-6:  # a sharp turn or a near branch: smaller steps
            h /= 4
            z_new, ok = _step(M, z, theta, theta + h, section)
        good, _ = _good(M, z_new) if ok else (False, None)
        if good:
            z, theta = z_new, theta + h
            ths.append(theta)
            zs.append(z)
            continue
        lo, hi, zlo = theta, theta + h, z  # bisect the event
        z_hi, ok_hi = z_new, ok
        while abs(hi - lo) > EVENT_TOL:
            mid = 0.5 * (lo + hi)
            zm, okm = _step(M, zlo, lo, mid, section)
            if okm and _good(M, zm)[0]:
                lo, zlo = mid, zm
            else:
                hi, z_hi, ok_hi = mid, zm, okm
        if lo != ths[-1]:
            ths.append(lo)
            zs.append(zlo)
        if not ok_hi:
            return ths, zs, ("fail", None)
        s = M.signs(z_hi)
        key = min(s, key=s.get)
        if key[0] == "break" and key[1] in M.sliding:
            # the corner itself: rho_b = 0 with theta as an unknown (bisection leaves rho_b at
            # |d rho / d theta| * EVENT_TOL, up to ~1e-10 where the force vanishes fast)
            z_c, t_c = M.corner(zlo, lo, M.sliding.index(key[1]))
            if z_c is not None:
                ths[-1], zs[-1] = t_c, z_c
        return ths, zs, key
    return ths, zs, ("stop", None)


def _chain(S, modes, mode, X, theta, section):
    """The arcs through the SOCP support point ``X = (x, y, u)`` at ``theta``: traced both ways
    with the mode changing at sticking / sliding events, until a contact breaks or the
    continuation stops. Returns ``(mode, thetas, zs)`` per arc in counter-clockwise order, or
    None when Newton does not take the seed onto the SOCP's point in a valid mode."""
    M0 = modes(mode)
    z0, ok = M0.newton(M0.seed(X, theta), theta)
    if not ok or np.linalg.norm(z0[:2] - X[:2]) > 1e-6 or not _good(M0, z0)[0]:
        return None
    out = {}
    for direction in (-1, +1):
        m, M, z, t = mode, M0, z0, theta
        pieces = []
        stop = theta + direction * 2 * np.pi
        while len(pieces) <= 64:
            ths, zs, end = _trace(M, z, t, direction, stop, section)
            if len(ths) > 1:
                pieces.append((m, np.array(ths), np.array(zs)))
            t, z = ths[-1], zs[-1]
            if end[0] not in ("unslide", "slide"):
                break
            new = list(m)
            new[end[1]] = STICKING if end[0] == "unslide" else SLIDING
            new = tuple(new)
            if new.count(SLIDING) < 2:
                break
            Mn = modes(new)
            z, ok = Mn.newton(M.switch(z, Mn), t)
            # the new mode must move on: a segment of solutions (a ruled piece) stops it at once
            if not ok or len(_trace(Mn, z, t, direction, t + direction * 1e-9, section)[0]) < 2:
                break
            m, M = new, Mn
        out[direction] = pieces
    return [(m, th[::-1], zs[::-1]) for m, th, zs in out[-1][::-1]] + out[+1]


def _interval(f: np.ndarray, ft: np.ndarray, Q: np.ndarray, n: np.ndarray):
    """The internal forces ``t`` with ``f + t ft`` in the cone ``{c = f^T Q f >= 0, n.f >= 0}``,
    for each row of ``f`` ``(m, 3)``: ``(lo, hi)`` (``lo > hi`` when there is none; infinite
    ends where the line runs inside the cone)."""
    a = ft @ Q @ ft
    b = 2 * f @ (Q @ ft)
    c = np.einsum("mi,ij,mj->m", f, Q, f)
    pn, pt = f @ n, ft @ n
    lo = np.full(len(f), np.inf)
    hi = np.full(len(f), -np.inf)
    scale = (ft @ ft) * (n @ n)
    if abs(a) <= 1e-14 * scale:  # the internal force along a generator: c is linear in t
        with np.errstate(divide="ignore", invalid="ignore"):
            r = -c / b
        lo = np.where(b > 0, r, -np.inf)
        hi = np.where(b < 0, r, np.inf)
    else:
        disc = b * b - 4 * a * c
        sq = np.sqrt(np.maximum(disc, 0.0))
        q = -0.5 * (b + np.copysign(sq, b))
        with np.errstate(divide="ignore", invalid="ignore"):
            r1, r2 = q / a, np.where(q != 0, c / np.where(q != 0, q, 1.0), q / a)
        r1, r2 = np.minimum(r1, r2), np.maximum(r1, r2)
        if a < 0:  # a bounded chord of one nappe, or nothing
            inside = (disc >= 0) & (pn + pt * 0.5 * (r1 + r2) >= 0)
            lo = np.where(inside, r1, np.inf)
            hi = np.where(inside, r2, -np.inf)
        elif pt > 0:  # a ray into the pushing nappe
            lo, hi = r2, np.full(len(f), np.inf)
        else:
            lo, hi = np.full(len(f), -np.inf), r1
    if pt != 0:  # n.f >= 0 (the chord or ray is in one nappe; this removes the other)
        bound = -pn / pt
        lo = np.where(pt > 0, np.maximum(lo, bound), lo)
        hi = np.where(pt < 0, np.minimum(hi, bound), hi)
    else:
        bad = pn < 0
        lo, hi = np.where(bad, np.inf, lo), np.where(bad, -np.inf, hi)
    return lo, hi


@dataclass(frozen=True)
class _Edge:
    b: int  # the broken contact
    normal: np.ndarray  # outward unit normal of the line through the other two (CoM plane)
    supporting: bool  # whether the line supports the section (the broken cone's moment has one sign)
    ends: np.ndarray  # (2, 2 + r): the solutions X at the segment's ends, counter-clockwise
    mid: np.ndarray  # (2 + r,): a solution half-way, with the internal force centred in its range


@dataclass(frozen=True, eq=False)
class _Line:
    """The solutions with ``f_b = 0`` of the 2-contact stance ``a, c``: ``X = X0 + s Ds + t Dt``
    with the CoM at ``xy_a + s g`` (``g`` the unit direction from ``a`` to ``c``, ``length``
    apart) and ``t`` the internal force between the two contacts."""

    a: int
    c: int
    b: int
    X0: np.ndarray
    Ds: np.ndarray
    Dt: np.ndarray
    g: np.ndarray
    origin: np.ndarray
    length: float

    def at(self, s: float, t: float) -> np.ndarray:
        return self.X0 + s * self.Ds + t * self.Dt


def _line(A: _Affine, stance: Stance, b: int) -> _Line | None:
    """The affine solution family with contact ``b`` broken, or None when ``f_b = 0`` does not
    put the CoM on the line through the other two (not a 2-contact stance there)."""
    a, c = [i for i in range(3) if i != b]
    xy = stance.positions[:, :2]
    L = xy[c] - xy[a]
    length = float(np.linalg.norm(L))
    if length == 0.0:
        return None
    g = L / length
    Gb = A.G[b]
    X0 = np.linalg.lstsq(Gb, -A.F0[b], rcond=None)[0]
    _, _, Vt = np.linalg.svd(Gb)
    Nul = Vt[3:].T  # (2 + r, 2): f_b = 0 on X0 + Nul z
    _, sv, Wt = np.linalg.svd(Nul[:2])
    Dt = Nul @ Wt[-1]  # moves no CoM: the internal force of the two contacts
    w = np.linalg.lstsq(Nul[:2], g, rcond=None)[0]
    Ds = Nul @ w  # moves the CoM by g per unit s
    X0 = X0 + Nul @ np.linalg.lstsq(Nul[:2], xy[a] - X0[:2], rcond=None)[0]
    if abs(sv[-1]) > 1e-9 * max(sv[0], 1.0) or np.linalg.norm(X0[:2] - xy[a]) > 1e-9 * max(length, 1.0):
        return None
    return _Line(a, c, b, X0, Ds, Dt, g, xy[a], length)


def _internal_range(A: _Affine, line: _Line, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The internal forces ``t`` keeping both forces in their cones at each CoM position ``s``
    ``(m,)`` along the line: ``(lo, hi)`` (``lo > hi`` where there is none)."""
    Xs = line.X0 + np.outer(s, line.Ds)
    lo, hi = -np.inf, np.inf
    for i in (line.a, line.c):
        li, hi_ = _interval(A.F0[i] + Xs @ A.G[i].T, A.G[i] @ line.Dt, A.Q[i], A.n[i])
        lo, hi = np.maximum(lo, li), np.minimum(hi, hi_)
    return lo, hi


def _feasible(A: _Affine, line: _Line, s: float) -> bool:
    lo, hi = _internal_range(A, line, np.array([s]))
    return bool(lo[0] <= hi[0])


def _bisect_end(A: _Affine, line: _Line, s_in: float, s_out: float) -> float:
    """The last feasible position between a feasible ``s_in`` and an infeasible ``s_out``."""
    for _ in range(200):
        mid = 0.5 * (s_in + s_out)
        if mid in (s_in, s_out):
            break
        if _feasible(A, line, mid):
            s_in = mid
        else:
            s_out = mid
    return s_in


def _one_contact_end(A: _Affine, line: _Line, X: np.ndarray, s_in: float, side: float) -> np.ndarray:
    """The end ``X`` found by bisection at ``s_in`` (moving outwards along ``side``), or the
    solution where one of the two contacts holds the body alone if that is at least as far: a
    linear system solved outright (beyond it the weak contact would have to pull), where the
    interval test near the apex, decided by a vanishing discriminant, can stop short of it."""
    for weak in (line.a, line.c):
        M = np.vstack([A.G[line.b], A.G[weak]])
        Xv = np.linalg.lstsq(M, -np.concatenate([A.F0[line.b], A.F0[weak]]), rcond=None)[0]
        o = line.c if weak == line.a else line.a
        fo = A.forces(Xv)[o]
        holds = fo @ A.n[o] > 0 and fo @ A.Q[o] @ fo >= -1e-12 * (fo @ fo)
        s_v = (Xv[:2] - line.origin) @ line.g
        if holds and (s_v - s_in) * side >= -1e-6:
            X = Xv
    return X


def _segment_ends(A: _Affine, line: _Line, section) -> np.ndarray | None:
    """The two extreme solutions ``(2, 2 + r)`` of the segment along the line, or None when the
    contacts hold the body nowhere on it or up to the bracket's end (unbounded along the line).
    The bracket is the outer polygon's extent along the line, and the contacts themselves."""
    span = (section.outer.vertices - line.origin) @ line.g
    s = np.linspace(min(span.min(), 0.0) - 1.0, max(span.max(), line.length) + 1.0, 2001)
    lo, hi = _internal_range(A, line, s)
    ok = lo <= hi
    if not ok.any():
        return None
    j0, j1 = np.flatnonzero(ok)[[0, -1]]
    ends = []
    for j, k in ((j0, j0 - 1), (j1, j1 + 1)):
        if not 0 <= k < len(s):
            return None  # feasible to the bracket's end: the section is unbounded along the line
        s_in = _bisect_end(A, line, s[j], s[k])
        lm, hm = _internal_range(A, line, np.array([s_in]))
        X = line.at(s_in, 0.5 * (lm[0] + hm[0]))
        ends.append(_one_contact_end(A, line, X, s_in, 1.0 if s[k] > s_in else -1.0))
    return np.array(ends)


def _segment_mid(A: _Affine, line: _Line, ends: np.ndarray) -> np.ndarray:
    """A solution half-way along the segment, the internal force centred in its range (any
    finite one where the range is unbounded)."""
    s_mid = 0.5 * (ends[0, :2] + ends[1, :2] - 2 * line.origin) @ line.g
    lm, hm = _internal_range(A, line, np.array([s_mid]))
    if np.isfinite(lm[0] + hm[0]):
        t = 0.5 * (lm[0] + hm[0])
    else:
        t = lm[0] + 1.0 if np.isfinite(lm[0]) else hm[0] - 1.0
    return line.at(s_mid, t)


def _supports_section(stance: Stance, line: _Line) -> bool:
    """Whether the line supports the section: the broken contact's cone can only push the CoM
    to one side of it (its moment about the axis through the other two contacts has one sign)."""
    P = stance.positions
    axis_m = np.cross(P[line.c] - P[line.a], P[line.b] - P[line.a])  # moment of f_b: f . axis_m
    nb = stance.normals[line.b] / np.linalg.norm(stance.normals[line.b])
    along = axis_m @ nb
    across = np.linalg.norm(axis_m - along * nb)
    return bool(abs(along) > stance.mu[line.b] * across)


def _edge(A: _Affine, stance: Stance, b: int, section) -> _Edge | None:
    """The 2-contact segment of the line through the two contacts other than ``b`` (``f_b = 0``):
    its extreme CoM positions, each with a balancing internal force, or None when the two
    contacts cannot hold the body anywhere on that line."""
    line = _line(A, stance, b)
    ends = None if line is None else _segment_ends(A, line, section)
    if ends is None:
        return None
    mid = _segment_mid(A, line, ends)
    # which side: the section's inner polygon lies on the other side of the outward normal
    nrm = np.array([-line.g[1], line.g[0]])
    if nrm @ (section.inner.vertices.mean(axis=0) - line.origin) > 0:
        nrm = -nrm
    if (ends[1, :2] - ends[0, :2]) @ np.array([-nrm[1], nrm[0]]) < 0:
        ends = ends[::-1]
    return _Edge(b, nrm, _supports_section(stance, line), ends, mid)


def _seed_modes(A: _Affine, X: np.ndarray) -> list[tuple]:
    """Curved modes to try at a SOCP support point, the one its forces suggest first: a contact
    slides when its cone slack is below 1e-3 of ``|n|^2 |f|^2`` or its force is below 1e-3 of
    the weight (the SOCP's 1e-3 mode threshold calls such a contact broken, but a curved arc can
    carry a small force; the generator form traces it through)."""
    F = A.forces(X)
    guess = []
    for i, f in enumerate(F):
        ff = float(f @ f)
        slack = float(f @ A.Q[i] @ f) / max(float(A.n[i] @ A.n[i]) * ff, 1e-300)
        guess.append(SLIDING if slack <= 1e-3 or np.sqrt(ff) <= 1e-3 else STICKING)
    candidates = [tuple(guess)] if guess.count(SLIDING) >= 2 else []
    for m in ((SLIDING,) * 3, (STICKING, SLIDING, SLIDING), (SLIDING, STICKING, SLIDING),
              (SLIDING, SLIDING, STICKING)):
        if m not in candidates:
            candidates.append(m)
    return candidates


def _piece(A: _Affine, mode: tuple, kind: str, thetas, X: np.ndarray) -> Arc:
    X = np.asarray(X, float)
    return Arc(tuple(mode), kind, X[:, :2].copy(), np.asarray(thetas, float), A.forces(X), X)


@dataclass(frozen=True, eq=False)
class _Seeds:
    """The certified SOCP support points in counter-clockwise order of their directions:
    ``theta`` ``(n,)``, points ``P`` ``(n, 2)``, world forces ``F`` ``(n, 3, 3)``."""

    theta: np.ndarray
    P: np.ndarray
    F: np.ndarray

    @classmethod
    def of(cls, section) -> _Seeds:
        ok = np.isfinite(section.points[:, 0])
        D, P, F = section.directions[ok], section.points[ok], section.forces[ok]
        th = np.mod(np.arctan2(D[:, 1], D[:, 0]), 2 * np.pi)
        order = np.argsort(th)
        return cls(th[order], P[order], F[order])


# A boundary piece as the tracer collects them: (start theta, end theta, [Arc, ...]).
_Item = tuple


def _edge_pieces(A: _Affine, stance: Stance, section) -> list[_Item]:
    """Contact-line edges: the 2-contact segments whose line supports the section."""
    items = []
    for e in (_edge(A, stance, b, section) for b in range(3)):
        if e is not None and e.supporting:
            t = float(np.mod(np.arctan2(e.normal[1], e.normal[0]), 2 * np.pi))
            X = np.array([e.ends[0], e.mid, e.ends[1]])
            items.append((t, t, [_piece(A, A.mode(e.mid), "straight", [t], X)]))
    return items


def _vertex_pieces(A: _Affine, seeds: _Seeds) -> list[_Item]:
    """Vertices: a contact that holds the body alone (the vertical in its cone) at a support
    point of the SOCP section."""
    items = []
    for i in range(3):
        others = [j for j in range(3) if j != i]
        G = np.vstack([A.G[j] for j in others])
        X = np.linalg.lstsq(G, -np.concatenate([A.F0[j] for j in others]), rcond=None)[0]
        f = A.forces(X)[i]
        near = np.linalg.norm(seeds.P - X[:2], axis=1) <= 1e-6
        if f @ A.n[i] > 0 and f @ A.Q[i] @ f >= -1e-12 * (f @ f) and near.any():
            t = float(np.angle(np.mean(np.exp(1j * seeds.theta[near]))))
            mode = tuple(BROKEN if j != i else A.mode(X)[i] for j in range(3))
            items.append((t, t, [_piece(A, mode, "vertex", [t], X[None, :])]))
    return items


def _curved_pieces(S: SilhouetteSystem, A: _Affine, modes, seeds: _Seeds, section,
                   items: list[_Item]) -> list[_Item]:
    """Curved arcs, traced from every SOCP support point that no piece found so far covers (in
    direction, or as a known corner or vertex), in the first mode whose chain starts there."""
    items = list(items)
    known = np.array([p for _, _, pieces in items for a in pieces for p in a.points]).reshape(-1, 2)
    for j in range(len(seeds.theta)):
        th, P, F = seeds.theta[j], seeds.P[j], seeds.F[j]
        if any(_within(th, a, b) for a, b, pieces in items if pieces[0].kind == "curved"):
            continue
        if len(known) and np.min(np.linalg.norm(known - P, axis=1)) <= 1e-7:
            continue  # a corner or a vertex, already exact
        f = F / F[:, 2].sum()
        X = np.concatenate([P, [f[i, k] for i, k in S.free]])
        for mode in _seed_modes(A, X):
            got = _chain(S, modes, mode, X, th, section)
            if got:
                arcs = [_piece(A, m, "curved", t, zs[:, :2 + S.r]) for m, t, zs in got]
                items.append((arcs[0].thetas[0], arcs[-1].thetas[-1], arcs))
                known = np.vstack([known, arcs[0].start, arcs[-1].end])
                break
    return items


def _ruled_piece(A: _Affine, pieces: list, t_end: float, nxt: _Item) -> Arc | None:
    """The ruled straight piece from the end of ``pieces`` (ending at direction ``t_end``) to
    the start of the next item ``nxt``, or None when they meet to ``CLOSE_TOL``: a face of the
    lifted convex set that is a segment, at one support direction, which must lie on the
    supporting line of the arc it leaves or joins (``RuntimeError`` otherwise: a piece would be
    missing)."""
    p, q = pieces[-1].params[-1], nxt[2][0].params[0]
    if np.linalg.norm(q[:2] - p[:2]) <= CLOSE_TOL:
        return None
    d = q[:2] - p[:2]
    ref = [t_end] if pieces[-1].kind == "curved" else []
    ref += [nxt[0]] if nxt[2][0].kind == "curved" else []
    off = max((abs(np.array([np.cos(r), np.sin(r)]) @ d) for r in ref), default=0.0)
    if off > 1e-10 * max(1.0, np.linalg.norm(d)) or not ref:
        raise RuntimeError(f"exact_boundary: a piece is missing between theta = {t_end:.9f} and "
                           f"{nxt[0]:.9f} (their end points are {np.linalg.norm(d):.3g} m apart, "
                           f"{off:.3g} m off the supporting line)")
    mid = 0.5 * (p + q)
    return _piece(A, A.mode(mid), "straight", [float(ref[0])], np.array([p, mid, q]))


def _closed(A: _Affine, items: list[_Item]) -> list[Arc]:
    """The pieces in counter-clockwise order of their support directions, with the ruled
    pieces that join consecutive ones where they do not meet."""
    items = sorted(items, key=lambda it: np.mod(it[0], 2 * np.pi))
    arcs = []
    for n, (_, t_end, pieces) in enumerate(items):
        arcs.extend(pieces)
        ruled = _ruled_piece(A, pieces, t_end, items[(n + 1) % len(items)])
        if ruled is not None:
            arcs.append(ruled)
    return arcs


def exact_boundary(stance: Stance, tol: float = 1e-8) -> ExactBoundary:
    """The boundary of the exact cross-section of a 3-contact stance as labelled arcs (module
    docstring), seeded from ``cross_section(stance, friction="exact", tol=tol)``; CoM-plane
    coordinates in metres, forces per unit weight. Sections that are empty, a point, a segment or
    unbounded have no closed boundary: ``arcs`` is empty."""
    from ..exact.section import exact_section

    stance = as_stance(stance)
    if len(stance) != 3:
        raise StanceError(f"exact_boundary traces 3-contact stances, got {len(stance)} contacts")
    section = exact_section(stance, tol=tol)
    S = derive(stance)
    if section.status != "polygon":
        return ExactBoundary((), section, S)
    A = _Affine(S)
    cache: dict = {}  # the modes' lambdified systems, built while tracing and kept in the result

    def modes(mode):
        if mode not in cache:
            cache[mode] = _Mode(S, mode, A)
        return cache[mode]

    seeds = _Seeds.of(section)
    items = _edge_pieces(A, stance, section) + _vertex_pieces(A, seeds)
    items = _curved_pieces(S, A, modes, seeds, section, items)
    if not items and np.max(np.ptp(seeds.P, axis=0), initial=0.0) <= 10 * tol:
        return ExactBoundary((), section, S)  # a point to the SOCP's tolerance: no closed boundary
    if not items:
        raise RuntimeError("exact_boundary: no curved arc could be traced and no contact line supports the "
                           "section")
    arcs = [_with_residual(S, a) for a in _merge(_closed(A, items)) if a.kind != "vertex"]
    return ExactBoundary(tuple(arcs), section, S, cache)


def _merge(arcs: list) -> list:
    """Drop zero-length pieces (coinciding events) and join neighbours of one mode and kind."""
    out = []
    for a in arcs:
        if np.max(np.linalg.norm(a.points - a.points[0], axis=1)) <= CLOSE_TOL and len(arcs) > 1:
            continue
        if out and out[-1].kind == a.kind == "curved" and out[-1].mode == a.mode:
            p = out[-1]
            out[-1] = Arc(a.mode, "curved", np.vstack([p.points, a.points[1:]]),
                          np.concatenate([p.thetas, a.thetas[1:]]), np.concatenate([p.forces, a.forces[1:]]),
                          np.vstack([p.params, a.params[1:]]))
            continue
        out.append(a)
    return out


def _within(t, a, b):
    t = a + np.mod(t - a, 2 * np.pi)
    return t <= b + 1e-12


def silhouette_residual(S: SilhouetteSystem, mode, params: np.ndarray) -> np.ndarray:
    """How far each row ``(x, y, u)`` of ``params`` is from the mode's silhouette variety: the
    largest over its equations (:meth:`SilhouetteSystem.silhouette`: the active cones, the
    broken forces' components and the maximal minors of their Jacobian in ``u``) of
    ``|e(X)| / |grad e(X)|``, the first-order distance to the equation's zero set (metres for the
    CoM, unit-weight force for ``u``). The expanded polynomials are evaluated in floats (their
    coefficients are O(1): :func:`derive` solves for the force components a pivoted QR picks),
    and in 50-digit mpmath at the points where that is not below 1e-13 (next to a cone's apex,
    where value and gradient both vanish); an equation whose value is exactly zero counts as
    satisfied."""
    import sympy as sp

    eqs = S.silhouette(mode)
    params = np.atleast_2d(np.asarray(params, float))
    if not eqs:
        return np.zeros(len(params))
    X = list(S.variables)
    cols = list(params.T)
    n = len(params)

    def evaluate(exprs):
        fn = sp.lambdify(X, exprs, "numpy")
        return np.array([np.broadcast_to(np.asarray(v, float), (n,)) for v in fn(*cols)])

    diffs = [sp.diff(e, v) for e in eqs for v in X]
    vals = np.abs(evaluate(eqs))  # (equations, points)
    gn = np.linalg.norm(evaluate(diffs).reshape(len(eqs), len(X), n), axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        dist = np.max(np.where(vals == 0, 0.0, vals / gn), axis=0)
    # next to a cone's apex value and gradient are both tiny and the float value is rounding:
    # re-evaluate those points exactly (50-digit mpmath at the given floats)
    redo = np.flatnonzero(~(dist <= 1e-13))
    if len(redo):
        import mpmath

        val = sp.lambdify([X], eqs, "mpmath")
        grad = sp.lambdify([X], diffs, "mpmath")
        with mpmath.workdps(50):
            for i in redo:
                p = [mpmath.mpf(float(v)) for v in params[i]]
                v, g = val(p), grad(p)
                worst = 0.0
                for q in range(len(eqs)):
                    vq = abs(mpmath.mpf(v[q]))
                    gq = mpmath.sqrt(sum(mpmath.mpf(x) ** 2 for x in g[q * len(X):(q + 1) * len(X)]))
                    if vq != 0:
                        worst = max(worst, float(vq / gq) if gq > 0 else float("inf"))
                dist[i] = worst
    return dist


def _with_residual(S: SilhouetteSystem, a: Arc) -> Arc:
    res = float(np.max(silhouette_residual(S, a.mode, a.params)))
    return Arc(a.mode, a.kind, a.points, a.thetas, a.forces, a.params, res)


__all__ = ["Arc", "ExactBoundary", "exact_boundary", "silhouette_residual"]
