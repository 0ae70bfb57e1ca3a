"""The exact boundary of a cross-section with quadratic cones, traced arc by arc.

**Work in progress (issue 5), not exported from stance3d.** The continuation follows the
three-sliding arcs of most 3-contact "bowl" stances to 1e-12 and reproduces straight-edged
sections exactly, but it is not yet right near corners where a contact breaks. What is missing
(found on bowl seed 1, see the skipped tests in tests/test_stance3d_silhouette.py): a cone is a
ruled surface, so next to such a corner the boundary can have a *straight* piece at one support
direction along which the breaking contact slides on a fixed generator ray while its force
shrinks to zero (another contact sticking). At that direction the mode's square system has a
segment of solutions (singular Jacobian); the tracer jumps across it, and its corner solve
assumes both other contacts slide (mode broken-sliding-sliding), which is wrong when one sticks
(the corner is then ``f_b = 0``, one cone equation and the criticality condition). Until those
pieces are handled, arcs can end ~1e-4 m early or restart on another branch of the silhouette
variety.

:func:`exact_boundary` starts from the certified SOCP section's support points and their contact
modes, and follows each curved arc by continuation in the support direction ``theta``: at each
``theta`` the Lagrange form of the mode's silhouette (:mod:`stance3d.silhouette`, lambdified)
plus the direction condition ``sum_S lam_i grad_(x,y) c_i + (cos theta, sin theta) = 0`` is a
square system in ``(x, y, u, lam)``, solved by Newton from the previous point. An arc ends where
its mode changes: a sliding contact's multiplier reaches zero (it sticks), a sticking contact's
cone slack reaches zero (it slides) -- the arc goes on in the new mode -- or a contact's force
reaches zero (it breaks): a corner, where a straight edge on the line through the other two
contacts begins. Events are located by bisection in ``theta`` to ``EVENT_TOL``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from stance2d.errors import StanceError

from .contact import Stance
from .problem import as_stance
from .silhouette import BROKEN, SLIDING, STICKING, SilhouetteSystem, derive

EVENT_TOL = 1e-13  # rad: bisection of an event's theta
NEWTON_TOL = 1e-13  # residual of the square system (unit weight, metres)
STEP = np.radians(0.5)  # rad: the continuation step in theta
BREAK_TOL = 1e-7  # a force below this (per unit weight) is a breaking contact
MAX_STEPS = 20_000
JUMP = 50.0  # m per radian of support direction: a larger move is a jump to another branch
FADING = 1e-3  # per unit weight: a contact force this small is about to break


@dataclass(frozen=True, eq=False)
class Arc:
    """One piece of the exact boundary: ``mode`` (a contact mode per contact), ``kind``
    (``"curved"`` or ``"straight"``), ``points`` ``(n, 2)`` along it (CoM plane, metres),
    ``thetas`` ``(n,)`` their support directions (a straight edge has one), ``forces``
    ``(n, k, 3)`` per unit weight, ``params`` ``(n, 2 + r)`` the solution ``(x, y, u)`` of the
    silhouette system at each point, ``residual`` the largest silhouette residual there (for a
    straight edge: its end points' distance to the line through the two unbroken contacts)."""

    mode: tuple
    kind: str
    points: np.ndarray
    thetas: np.ndarray
    forces: np.ndarray
    params: np.ndarray
    residual: float = 0.0

    @property
    def start(self) -> np.ndarray:
        return self.points[0]

    @property
    def end(self) -> np.ndarray:
        return self.points[-1]


@dataclass(frozen=True, eq=False)
class ExactBoundary:
    """The boundary of the exact section as ``arcs`` in counter-clockwise order, the SOCP
    ``section`` it was seeded from and the sympy ``system``."""

    arcs: tuple
    section: object
    system: SilhouetteSystem
    _modes: dict = field(default_factory=dict, repr=False)

    @property
    def points(self) -> np.ndarray:
        return np.vstack([a.points for a in self.arcs]) if self.arcs else np.zeros((0, 2))

    @property
    def corners(self) -> np.ndarray:
        """Arc end points (mode changes), ``(m, 2)``."""
        return np.array([a.end for a in self.arcs])

    def support_point(self, theta: float) -> np.ndarray:
        """The exact boundary point with outward normal ``(cos theta, sin theta)``: by Newton on
        the silhouette system of the curved arc whose directions contain ``theta``, else the end
        point of a straight edge or vertex between arcs (the support set there)."""
        S = self.system
        for a in self.arcs:
            if a.kind != "curved":
                continue
            lo, hi = a.thetas[0], a.thetas[-1]
            t = lo + np.mod(theta - lo, 2 * np.pi)
            if t <= hi:
                if a.mode not in self._modes:
                    self._modes[a.mode] = _Mode(S, a.mode)
                M = self._modes[a.mode]
                j = int(np.argmin(np.abs(a.thetas - t)))
                z0 = _seed(S, M, a.params[j][:2], None, t, X=a.params[j])
                z, ok = M.newton(z0, t)
                if ok:
                    return z[:2]
        d = np.array([np.cos(theta), np.sin(theta)])
        P = self.points
        return P[int(np.argmax(P @ d))]


class _Mode:
    """The lambdified square system of one mode (no broken contacts)."""

    def __init__(self, S: SilhouetteSystem, mode: tuple):
        import sympy as sp

        self.mode = mode
        self.sliding = [i for i, m in enumerate(mode) if m == SLIDING]
        th = sp.Symbol("theta")
        unknowns, eqs = S.lagrange(mode)
        lam = unknowns[2 + S.r:]
        dxy = [sum(l_ * sp.diff(S.cones[i], v) for l_, i in zip(lam, self.sliding, strict=True))
               for v in (S.x, S.y)]
        eqs = [*eqs, dxy[0] + sp.cos(th), dxy[1] + sp.sin(th)]
        Jac = sp.Matrix(eqs).jacobian(list(unknowns))
        self.n = len(unknowns)
        self.res = sp.lambdify([list(unknowns), th], eqs, "numpy")
        self.jac = sp.lambdify([list(unknowns), th], Jac, "numpy")
        self.dth = sp.lambdify([list(unknowns), th], [sp.diff(e, th) for e in eqs], "numpy")
        X = [S.x, S.y, *S.u]
        self.cones = sp.lambdify([X], list(S.cones), "numpy")
        self.pushes = sp.lambdify([X], list(S.pushes), "numpy")
        self.forces = sp.lambdify([X], [list(f) for f in S.forces], "numpy")
        self.r = S.r

    def newton(self, z, theta, maxit=30):
        z = np.array(z, float)
        for _ in range(maxit):
            R = np.asarray(self.res(z, theta), float)
            if np.max(np.abs(R)) <= NEWTON_TOL:
                return z, True
            J = np.asarray(self.jac(z, theta), float)
            try:
                dz = np.linalg.solve(J, -R)
            except np.linalg.LinAlgError:
                return z, False
            z = z + dz
        R = np.asarray(self.res(z, theta), float)
        return z, bool(np.max(np.abs(R)) <= 1e3 * NEWTON_TOL)

    def events(self, z):
        """Values that must stay positive along the arc: multipliers of sliding contacts,
        cone slacks of sticking ones (scaled by the squared force), normal forces."""
        X = z[:2 + self.r]
        lam = z[2 + self.r:]
        c = np.asarray(self.cones(X), float)
        push = np.asarray(self.pushes(X), float)
        F = np.asarray(self.forces(X), float)
        scale = np.maximum(np.sum(F ** 2, axis=1), 1e-300)
        stick = [i for i, m in enumerate(self.mode) if m == STICKING]
        return {"lam": lam, "slack": c[stick] / scale[stick], "stick": stick, "push": push, "F": F}


def _seed(S: SilhouetteSystem, M: _Mode, point, force, theta, X=None):
    """Unknowns at a SOCP support point: (x, y), u from the forces (per unit weight) -- or the
    given ``X = (x, y, u)`` -- and multipliers by least squares."""
    import sympy as sp

    if X is None:
        f = np.asarray(force, float)
        f = f / f[:, 2].sum()
        u = np.array([f[i, j] for i, j in S.free])
        X = np.concatenate([point, u])
    grads = []
    for i in M.sliding:
        g = [float(sp.diff(S.cones[i], v).subs(dict(zip(S.variables, X, strict=True)))) for v in S.variables]
        grads.append(g)
    G = np.array(grads).T  # (2 + r, s)
    rhs = np.concatenate([-np.array([np.cos(theta), np.sin(theta)]), np.zeros(S.r)])
    lam, *_ = np.linalg.lstsq(G, rhs, rcond=None)
    return np.concatenate([X, lam])


def _step(M: _Mode, z, theta, t_new, section):
    """Newton at ``t_new`` from a tangent predictor at ``(z, theta)``; a result is accepted only
    if it stays on the branch: a jump of at most ``JUMP`` m per radian and no point outside a
    certified half-plane of the SOCP section (another branch of the silhouette variety)."""
    try:
        J = np.asarray(M.jac(z, theta), float)
        dz = np.linalg.solve(J, -np.asarray(M.dth(z, theta), float))
        guess = z + dz * (t_new - theta)
    except np.linalg.LinAlgError:
        guess = z
    z_new, ok = M.newton(guess, t_new)
    if ok:
        jump = np.linalg.norm(z_new[:2] - z[:2])
        ok = jump <= JUMP * abs(t_new - theta) + 1e-9 and section.contains(z_new[:2]) >= 0
    return z_new, ok


def _trace(S, modes_cache, mode, z, theta, direction, theta_stop, section=None):
    """Follow the arc of ``mode`` from ``z`` at ``theta`` in ``direction`` (+1/-1) until an
    event or ``theta_stop``. Returns (arcs list, end info)."""
    arcs = []
    pts, ths, fs, xs = [], [], [], []
    M = modes_cache(mode)
    z, ok = M.newton(z, theta)
    if not ok:
        return arcs, ("fail", theta, z, mode)
    pts.append(z[:2].copy())
    ths.append(theta)
    fs.append(M.events(z)["F"])
    xs.append(z[:2 + S.r].copy())
    last_event = None
    for _ in range(MAX_STEPS):
        if (theta_stop - theta) * direction <= 0:
            break
        h = direction * min(STEP, abs(theta_stop - theta))
        t_new = theta + h
        z_new, ok = _step(M, z, theta, t_new, section)
        while not ok and abs(h) > 1e-6:  # a sharp turn or a near branch: smaller steps
            h /= 4
            t_new = theta + h
            z_new, ok = _step(M, z, theta, t_new, section)
        ev = M.events(z_new) if ok else None
        bad = (not ok) or _crossed(M, ev)
        if not bad:
            z, theta = z_new, t_new
            pts.append(z[:2].copy())
            ths.append(theta)
            fs.append(ev["F"])
            xs.append(z[:2 + S.r].copy())
            continue
        # bisect the event
        lo, hi, zlo = theta, t_new, z
        while abs(hi - lo) > EVENT_TOL:
            mid = 0.5 * (lo + hi)
            zm, okm = _step(M, zlo, lo, mid, section)
            evm = M.events(zm) if okm else None
            badm = (not okm) or _crossed(M, evm)
            if badm:
                hi = mid
            else:
                lo, zlo = mid, zm
        z, theta = zlo, lo
        ev = M.events(z)
        # which event?
        lam, slack, push = ev["lam"], ev["slack"], ev["push"]
        scores = {}
        for j, i in enumerate(M.sliding):
            scores[("unslide", i)] = lam[j] / max(np.max(np.abs(lam)), 1e-300)
            scores[("break", i)] = push[i]
        for j, i in enumerate(ev["stick"]):
            scores[("slide", i)] = slack[j]
        kind, idx = min(scores, key=scores.get)
        if np.any(push < FADING):
            kind, idx = "break", int(np.argmin(push))
        stuck = last_event is not None and abs(theta - last_event) <= 1e3 * EVENT_TOL
        last_event = theta
        if kind == "break" or stuck:
            if kind != "break":
                idx = int(np.argmin(push))
            X = _corner(S, modes_cache, z[:2 + S.r], idx)
            pts.append(X[:2].copy())
            ths.append(theta)
            fs.append(np.asarray(M.forces(X), float))
            xs.append(X)
            arcs.append(_arc(mode, pts, ths, fs, xs))
            return arcs, ("corner", theta, X, mode, idx)
        pts.append(z[:2].copy())
        ths.append(theta)
        fs.append(ev["F"])
        xs.append(z[:2 + S.r].copy())
        arcs.append(_arc(mode, pts, ths, fs, xs))
        new = list(mode)
        new[idx] = STICKING if kind == "unslide" else SLIDING
        new = tuple(new)
        if new.count(SLIDING) < 2:
            return arcs, ("corner", theta, z, mode, idx)
        Mn = modes_cache(new)
        X = z[:2 + S.r]
        lam_old = dict(zip(M.sliding, z[2 + S.r:], strict=True))
        lam_new = [lam_old.get(i, 0.0) for i in Mn.sliding]
        z = np.concatenate([X, lam_new])
        mode, M = new, Mn
        pts, ths, fs, xs = [z[:2].copy()], [theta], [ev["F"]], [z[:2 + S.r].copy()]
    if len(pts) > 1:
        arcs.append(_arc(mode, pts, ths, fs, xs))
    return arcs, ("stop", theta, z, mode)


def _crossed(M: _Mode, ev: dict) -> bool:
    """Whether an event function changed sign. A contact whose force is vanishing (below
    ``FADING`` of the weight) is about to break: the multiplier of its cone, whose gradient
    vanishes at the apex, and its slack carry no information then, so only the break counts."""
    push = ev["push"]
    fading = push < FADING
    lam_bad = any(lv < 0 and not fading[i] for lv, i in zip(ev["lam"], M.sliding, strict=True))
    slack_bad = any(sv < 0 and not fading[i] for sv, i in zip(ev["slack"], ev["stick"], strict=True))
    return lam_bad or slack_bad or bool(np.any(push < BREAK_TOL))


def _arc(mode, pts, ths, fs, xs) -> Arc:
    return Arc(tuple(mode), "curved", np.array(pts), np.array(ths), np.array(fs), np.array(xs))


def _corner(S: SilhouetteSystem, modes_cache, X0: np.ndarray, b: int) -> np.ndarray:
    """The corner where contact ``b`` breaks: ``f_b = 0`` and the other two contacts on their
    cone surfaces, five equations in ``(x, y, u)``, by Newton from ``X0`` (near it)."""
    key = ("corner", b)
    fn = modes_cache(key)
    X = np.array(X0, float)
    for _ in range(40):
        R = np.asarray(fn[0](X), float)
        if np.max(np.abs(R)) <= NEWTON_TOL:
            break
        X = X + np.linalg.lstsq(np.asarray(fn[1](X), float), -R, rcond=None)[0]
    return X


def exact_boundary(stance: Stance, tol: float = 1e-8) -> ExactBoundary:
    """The boundary of the exact cross-section of a 3-contact stance as labelled arcs (module
    docstring), seeded from ``cross_section(stance, friction="exact", tol=tol)``."""
    from .section import cross_section

    stance = as_stance(stance)
    if len(stance) != 3:
        raise StanceError(f"exact_boundary traces 3-contact stances, got {len(stance)} contacts")
    section = cross_section(stance, friction="exact", tol=tol)
    S = derive(stance)
    if section.status != "polygon":  # empty, a point, a segment or unbounded: no closed boundary
        return ExactBoundary((), section, S)
    cache = {}

    def modes_cache(mode):
        if mode not in cache:
            cache[mode] = _corner_system(S, mode[1]) if mode[0] == "corner" else _Mode(S, mode)
        return cache[mode]

    ok = np.isfinite(section.points[:, 0])
    D, P, F, Mo = section.directions[ok], section.points[ok], section.forces[ok], section.modes[ok]
    th = np.mod(np.arctan2(D[:, 1], D[:, 0]), 2 * np.pi)
    order = np.argsort(th)
    th, P, F, Mo = th[order], P[order], F[order], Mo[order]
    curved = np.array([(BROKEN not in m) and (list(m).count(SLIDING) >= 2) for m in Mo])
    chains = []
    covered = []
    for j in np.flatnonzero(curved):
        if any(_within(th[j], a, b) for a, b in covered):
            continue
        mode = tuple(Mo[j])
        z0 = _seed(S, modes_cache(mode), P[j], F[j], th[j])
        back, end_b = _trace(S, modes_cache, mode, z0, th[j], -1, th[j] - 2 * np.pi, section)
        fwd, end_f = _trace(S, modes_cache, mode, z0, th[j], +1, th[j] + 2 * np.pi, section)
        if end_b[0] == "fail" or end_f[0] == "fail":
            continue
        pieces = [_reverse(a) for a in back[::-1]] + fwd
        pieces = [p for p in pieces if len(p.points) >= 2]
        if not pieces:
            continue
        a0, a1 = pieces[0].thetas[0], pieces[-1].thetas[-1]
        covered.append((a0, a1))
        chains.append((a0, pieces, end_b, end_f))
    # the contacts that hold the body alone are vertices (two contacts broken): exact points
    items = [(np.mod(c[0], 2 * np.pi), "chain", c[1]) for c in chains]
    seen = set()
    for j in range(len(th)):
        if list(Mo[j]).count(BROKEN) == 2:
            i = next(i for i in range(3) if Mo[j][i] != BROKEN)
            if i not in seen:
                seen.add(i)
                items.append((th[j], "vertex", i))
    items.sort(key=lambda it: it[0])
    ends = []  # per item: (first point, last point, first params, last params, forces...)
    for _, kind, obj in items:
        if kind == "chain":
            ends.append((obj[0].start, obj[-1].end, obj, None))
        else:
            p = stance.positions[obj, :2]
            ends.append((p, p, None, obj))
    arcs = []
    for n, (_, kind, obj) in enumerate(items):
        if kind == "chain":
            arcs.extend(obj)
        a_end = ends[n][1]
        b_start = ends[(n + 1) % len(ends)][0]
        if len(items) > 1 and np.linalg.norm(b_start - a_end) > 1e-12:
            arcs.append(_straight(stance, a_end, b_start, items[n][0]))
    arcs = [_with_residual(S, a) if a.kind == "curved" else a for a in _merge(arcs)]
    return ExactBoundary(tuple(arcs), section, S)


def _straight(stance: Stance, p: np.ndarray, q: np.ndarray, theta: float) -> Arc:
    """A straight edge from ``p`` to ``q``: on the line through two contacts' horizontal
    positions, the third broken. ``residual``: the endpoints' distance to that line."""
    xy = stance.positions[:, :2]
    best, b_best = np.inf, 0
    for b in range(3):
        a, c = [i for i in range(3) if i != b]
        t = xy[c] - xy[a]
        nrm = np.array([-t[1], t[0]]) / np.linalg.norm(t)
        dist = max(abs((p - xy[a]) @ nrm), abs((q - xy[a]) @ nrm))
        if dist < best:
            best, b_best = dist, b
    mode = tuple(BROKEN if i == b_best else STICKING for i in range(3))
    return Arc(mode, "straight", np.array([p, q]), np.array([theta]), np.zeros((0, 3, 3)), np.zeros((0, 5)),
               float(best))


def _corner_system(S: SilhouetteSystem, b: int):
    import sympy as sp

    mode = tuple(BROKEN if i == b else SLIDING for i in range(S.k))
    eqs = S.equations(mode)
    X = list(S.variables)
    return (sp.lambdify([X], eqs, "numpy"), sp.lambdify([X], sp.Matrix(eqs).jacobian(X), "numpy"))


def _merge(arcs: list) -> list:
    """Drop zero-length pieces (coinciding events) and join neighbours of one mode."""
    out = []
    for a in arcs:
        if a.kind == "curved" and np.max(np.linalg.norm(a.points - a.points[0], axis=1)) <= 1e-12:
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
    lo, hi = min(a, b), max(a, b)
    t = lo + np.mod(t - lo, 2 * np.pi)
    return t <= hi + 1e-12


def _reverse(a: Arc) -> Arc:
    return Arc(a.mode, a.kind, a.points[::-1], a.thetas[::-1], a.forces[::-1], a.params[::-1], a.residual)


def silhouette_residual(S: SilhouetteSystem, mode, params: np.ndarray) -> np.ndarray:
    """The largest absolute value of the mode's silhouette equations (active equations and the
    maximal minors of their Jacobian in ``u``) at each row ``(x, y, u)`` of ``params``; for a
    straight edge (a broken contact), its three force components."""
    import sympy as sp

    eqs = S.equations(mode) if BROKEN in mode else S.silhouette(mode)
    fn = sp.lambdify([list(S.variables)], eqs, "numpy")
    return np.array([np.max(np.abs(np.asarray(fn(X), float))) for X in params])


def _with_residual(S: SilhouetteSystem, a: Arc) -> Arc:
    res = float(np.max(silhouette_residual(S, a.mode, a.params)))
    return Arc(a.mode, a.kind, a.points, a.thetas, a.forces, a.params, res)


__all__ = ["Arc", "ExactBoundary", "exact_boundary", "silhouette_residual"]
