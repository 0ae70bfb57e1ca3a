"""The cross-section with exact Coulomb cones ``||f_t|| <= mu f.n``, certified from both sides.

With quadratic cones the section of the equilibrium prism is a convex set with curved arcs
(where contacts slide) that the paper (section 6) leaves uncomputed. Here it is bracketed:

* ``inner`` is the convex hull of section points whose balancing forces were checked inside the
  cones and in equilibrium (to 1e-12 after a final projection) — a subset of the true section;
* ``outer`` is the intersection of half-planes ``c . x <= b . y + c . offset`` from dual points
  ``y`` checked strictly feasible (weak duality) — a superset;
* ``hausdorff_bound`` is the largest distance of an outer vertex from ``inner``, which bounds the
  Hausdorff distance of either to the true section (distance to a convex set is convex, so its
  maximum over ``outer`` is at a vertex).

Support directions are refined where the bounds differ most: every outer vertex farther than
``tol`` from ``inner`` asks for the direction from its nearest inner point, and all such
directions are solved together, warm-started from the bracketing solved directions (``u`` is
linear in ``(y, c)``, so a conic combination of feasible duals is feasible).

The support solves (``solver``) are ``"native"`` (:mod:`stance3d.exact.barrier`, a compiled barrier
method on the 4-variable dual) or ``"cvxpy"`` / ``"clarabel"`` (:mod:`stance3d.exact.socp`); whichever
solved, the certificates are checked here in the same way.

Unbounded sections are returned clipped to a square ``window`` about the contacts' centroid
(``rays`` then holds the certified recession directions found); empty ones are certified by a
empty intersection of certified half-planes (when no forces balance the wrench the dual
objective is unbounded below, so its half-planes recede past each other).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from stance2d import ConvexPolygon
from stance2d.errors import SolverError, StanceError
from stance2d.validate import points as as_points

from ..contact import Stance, tangent_frame
from ..polyhedral.section import polyhedral_section
from ..problem import Wrench3, _rows, as_stance, as_wrench3, section_frame
from . import barrier as kb
from . import plane as _plane

SOLVERS = ("native", "cvxpy", "clarabel")
# relative slack below which a force counts as on its cone boundary (sliding) or zero (broken);
# the solves end with a central-path slack of at most ~1e-5 of the force scale (see _t_final)
MODE_EPS = 1e-3
WINDOW = 100.0  # m: half-width of the square an unbounded section is clipped to
MAX_WINDOW = 1e6  # m: a bounded section longer than WINDOW grows the window up to this
MAX_ROUNDS = 80
STALL_ROUNDS = 15  # rounds without a 0.1% better bound before giving up
MAX_SOLVES = 60_000
ANGLE_TOL = 1e-13  # rad: directions closer than this are one direction


@dataclass(frozen=True)
class ExactData:
    """The exact-cone problem of a stance in the section frame (see :mod:`stance3d.exact.barrier`).

    ``B`` ``(k, 3, 4)``, ``E`` ``(k, 3, 2)``, ``b`` ``(4,)``, ``offset`` ``(2,)``; ``J`` ``(k, 3, 3)``
    maps local forces ``w_i`` to world forces ``J_i^T w_i`` (per unit ``|f|``); ``frame`` rows
    ``(u1, u2, a)``; ``scale`` is ``|f|``; ``centre`` the contacts' centroid in section
    coordinates."""

    B: np.ndarray
    E: np.ndarray
    b: np.ndarray
    offset: np.ndarray
    J: np.ndarray
    frame: np.ndarray
    scale: float
    centre: np.ndarray
    mu: np.ndarray
    unreachable: float = 0.0  # |component of b| that no contact force can produce


def exact_data(stance: Stance, wrench: Wrench3 | None = None) -> ExactData:
    """Build :class:`ExactData` with the compiled rows of :func:`stance3d.projection`, using
    the three world axes as "generators" of each contact (moments about the centroid)."""
    stance, w = as_stance(stance), as_wrench3(wrench)
    k = len(stance)
    fnorm = float(np.linalg.norm(w.force))
    frame = section_frame(w.force)
    pts = np.ascontiguousarray(np.repeat(stance.positions, 3, axis=0))
    g = np.ascontiguousarray(np.tile(np.eye(3), (k, 1)))
    A, b, L, off = _rows(pts, g, frame, w.torque / fnorm)
    t1, t2 = tangent_frame(stance.normals)
    mu = stance.mu[:, None]
    J = np.stack([stance.normals, mu * t1, mu * t2], axis=1)  # (k, 3, 3), rows
    A3 = A.reshape(4, k, 3).transpose(1, 2, 0)  # (k, 3 axes, 4)
    L3 = L.reshape(2, k, 3).transpose(1, 2, 0)
    B = np.ascontiguousarray(np.einsum("irx,ixp->irp", J, A3))
    E = np.ascontiguousarray(np.einsum("irx,ixp->irp", J, L3))
    centre = frame[:2] @ stance.positions.mean(axis=0)
    # Rotate the dual to the eigenvectors of sum B_i^T B_i and zero its null directions exactly
    # (one contact, two contacts without friction, ...): there b's component is rounding when
    # forces can balance the wrench, and the barrier would otherwise follow t b.y along a
    # direction that changes no cone -- or it is real, and the wrench cannot be balanced at all.
    lam, V = np.linalg.eigh(np.einsum("irp,irq->pq", B, B))
    B = np.ascontiguousarray(B @ V)
    b = V.T @ b
    null = lam <= 1e-24 * lam.max()  # rounding leaves ~1e-32 of the largest in a true null direction
    unreachable = float(np.abs(b[null]).max()) if null.any() else 0.0
    B[:, :, null] = 0.0
    b[null] = 0.0
    return ExactData(B, E, b, off, J, frame, fnorm, centre, stance.mu.copy(), unreachable)


Oracle = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple]


def native_oracle(data: ExactData, tol: float) -> Oracle:
    """Support solves by :func:`stance3d.exact.barrier.support_batch`, to a per-direction gap of
    ``tol / 10``."""
    t_final = _t_final(len(data.B), tol)
    # warm starts go straight to the final t: 13 Newton steps per solve instead of 22 when
    # staged from 1e5, and the few that stall there are caught by their gap and redone cold
    t_warm = t_final

    def oracle(C, Y0, warm):
        return kb.support_batch(data.B, data.E, data.b, data.offset, C, Y0, warm, t_final, t_warm)

    return oracle


def _t_final(k: int, tol: float) -> float:
    # central-path gap 2k/t = tol/10 per direction, and never looser than 1e-6 m so that the
    # forces' cone slacks are well below MODE_EPS
    return 20.0 * k / min(tol, 1e-6)


def _uniform(n: int) -> np.ndarray:
    a = 2.0 * np.pi * np.arange(n) / n
    return np.column_stack([np.cos(a), np.sin(a)])


def _warm_starts(C_old, Y_old, ok_old, C_new):
    """For each new direction, the conic combination of the duals of the two solved directions
    that bracket it (strictly feasible when theirs are)."""
    Y0 = np.zeros((len(C_new), 4))
    warm = np.zeros(len(C_new), dtype=np.bool_)
    idx = np.flatnonzero(ok_old)
    if len(idx) < 2:
        return Y0, warm
    ang = np.arctan2(C_old[idx, 1], C_old[idx, 0])
    order = idx[np.argsort(ang)]
    a_sorted = np.sort(ang)
    pos = np.searchsorted(a_sorted, np.arctan2(C_new[:, 1], C_new[:, 0]))
    i = order[(pos - 1) % len(order)]
    j = order[pos % len(order)]
    ca, cb = C_old[i], C_old[j]
    det = ca[:, 0] * cb[:, 1] - ca[:, 1] * cb[:, 0]
    good = det > 1e-12  # bracketing pair less than half a turn apart
    al = np.where(good, (C_new[:, 0] * cb[:, 1] - C_new[:, 1] * cb[:, 0]) / np.where(good, det, 1.0), -1.0)
    be = np.where(good, (ca[:, 0] * C_new[:, 1] - ca[:, 1] * C_new[:, 0]) / np.where(good, det, 1.0), -1.0)
    warm = good & (al > 0) & (be > 0)
    Y0[warm] = al[warm, None] * Y_old[i[warm]] + be[warm, None] * Y_old[j[warm]]
    return Y0, warm


@dataclass(frozen=True)
class _Supports:
    C: np.ndarray
    status: np.ndarray
    outer: np.ndarray
    P: np.ndarray
    W: np.ndarray
    Y: np.ndarray
    rays: np.ndarray
    steps: np.ndarray

    @classmethod
    def join(cls, a: _Supports | None, res: tuple, C: np.ndarray) -> _Supports:
        new = cls(C, *res)
        if a is None:
            return new
        return cls(*(np.concatenate([x, y]) for x, y in zip(a.__dict__.values(), new.__dict__.values(),
                                                             strict=True)))


def _swept(H: np.ndarray, R: np.ndarray, half: float) -> np.ndarray:
    """Points whose hull with ``H`` covers ``(hull(H) + cone(R)) ∩ window``: for each recession
    direction, the two vertices of H extreme across it, moved along it far past the window (the
    rest of the swept polygon's boundary lies beyond the window)."""
    if not len(R) or not len(H):
        return np.zeros((0, 2))
    across = np.column_stack([-R[:, 1], R[:, 0]])  # (r, 2)
    proj = H @ across.T  # (h, r)
    lo, hi = H[np.argmin(proj, axis=0)], H[np.argmax(proj, axis=0)]
    return np.vstack([lo, hi]) + 8.0 * half * np.vstack([R, R])


def _refine(data: ExactData, oracle: Oracle, tol: float, n0: int = 8,
            seed: Callable[[], np.ndarray] | None = None):
    """The adaptive loop (module docstring). Outer and inner are updated incrementally: the
    outer polygon is cut by the new half-planes only, the inner hull grows by the new points.
    ``seed()`` gives section points when no direction has a support point (every direction
    unbounded or on the edge of the recession cone's polar: a half-plane, a strip, the plane)."""
    C = _uniform(n0)
    res = oracle(C, np.zeros((n0, 4)), np.zeros(n0, np.bool_))
    S = _Supports.join(None, res, C)
    half = WINDOW
    relaxed = 0.0
    best, best_round = np.inf, 0
    square = _uniform(4)
    outer = _plane.box(data.centre, half)
    hull = np.zeros((0, 2))  # of the certified points
    rounds = 1
    new_C, new_outer, new_P = C, res[1], res[2]
    while True:
        outer = _plane.clip(outer, new_C, new_outer)
        if len(outer) == 0:
            # a point section's opposite half-planes coincide, and the clip may lose it to
            # rounding: empty only if the half-planes, each relaxed by 1e-12 of their scale,
            # still leave nothing (otherwise the relaxed set is the outer bound: larger, so safe)
            # A degenerate section (forces at cone apexes) also has duals ~1e8, which turn the
            # 1e-16 equation residual of a certified point into ~1e-8 of support: the pair is
            # then consistent only to that, and the half-planes are relaxed by the largest
            # violation any certified point shows (recorded in stats)
            ok = np.isfinite(S.outer)
            slack = 1e-12 * (1.0 + np.abs(S.outer[ok]).max() + np.abs(data.centre).max())
            pts = S.P[np.all(np.isfinite(S.P), axis=1)]
            if len(pts):
                slack = max(slack, float((pts @ S.C[ok].T - S.outer[ok]).max()) * 1.01)
            outer = _plane.clip(_plane.box(data.centre, half), S.C[ok], S.outer[ok] + slack)
            if len(outer) == 0:
                return (S, None, None, 0.0, rounds, "certified half-planes with an empty intersection",
                        (half, relaxed))
            S = dataclasses.replace(S, outer=np.where(np.isfinite(S.outer), S.outer + slack, S.outer))
            relaxed = slack
        while (not np.isfinite(S.rays).any() and half < MAX_WINDOW
               and np.abs(outer - data.centre).max() >= half * (1 - 1e-9)):
            # no recession direction yet the outer bound reaches the window: a bounded section
            # (or one not yet known to be unbounded) longer than the window, which grows
            half *= 10.0
            outer = _plane.clip(_plane.box(data.centre, half), S.C, S.outer)
        square_h = square @ data.centre + half
        pts = new_P[np.all(np.isfinite(new_P), axis=1)]
        if not len(hull) and not len(pts) and seed is not None:
            pts = seed()
            seed = None
        if len(pts):
            hull = _plane.hull(np.ascontiguousarray(np.vstack([hull, pts])))
        rays = S.rays[np.all(np.isfinite(S.rays), axis=1)]
        inner = hull
        if len(rays):
            inner = _plane.hull(np.ascontiguousarray(np.vstack([hull, _swept(hull, rays, half)])))
        if len(inner) >= 2:
            inner = _plane.hull(_plane.clip(inner, square, square_h))
        dist, dirs = _plane.distance(outer, inner)
        far = dist > tol
        old = np.sort(np.arctan2(S.C[:, 1], S.C[:, 0]))  # solved directions' angles
        if far.any():
            # the descent can stop at a local minimum (far from the true nearest edge), which
            # shows as a proposal that is solved already: those vertices get an exact scan
            idx = np.flatnonzero(far)
            stale = idx[_angular_gap(np.arctan2(dirs[idx, 1], dirs[idx, 0]), old) <= ANGLE_TOL]
            if len(stale):
                dist[stale], dirs[stale] = _plane.distance_scan(np.ascontiguousarray(outer[stale]), inner)
        bound = float(dist.max())
        if bound >= 0.999 * best and far.any():
            # no progress: the descent may be stuck on wrong edges for many vertices (its bounds
            # are upper bounds, but their proposals then miss), so every far vertex is scanned
            idx = np.flatnonzero(dist > tol)
            dist[idx], dirs[idx] = _plane.distance_scan(np.ascontiguousarray(outer[idx]), inner)
            bound = float(dist.max())
        if bound < 0.999 * best:
            best, best_round = bound, rounds
        # stop at tol, or when the bound has not improved for STALL_ROUNDS rounds (support gaps
        # that cannot close -- a reference solver's tolerance -- would double the directions each
        # round), or past MAX_SOLVES
        if (bound <= tol or rounds >= MAX_ROUNDS or rounds - best_round >= STALL_ROUNDS
                or len(S.C) >= MAX_SOLVES):
            return S, outer, inner, bound, rounds, None, (half, relaxed)
        far = (dist > tol) & np.isfinite(dist)
        new = [_proposals(S, old, outer[far], dirs[far]), _bisections(S)]
        if not np.any(S.status == kb.OK):
            new.append(_polar_directions(S.rays[np.all(np.isfinite(S.rays), axis=1)], n0))
        if not np.isfinite(bound) and not len(new[0]):
            new.append(_uniform(4 * n0 * rounds))
        new_C = _fresh(np.vstack(new), S.C)
        if not len(new_C):
            return S, outer, inner, bound, rounds, None, (half, relaxed)
        Y0, warm = _warm_starts(S.C, S.Y, S.status == kb.OK, new_C)
        res = oracle(new_C, Y0, warm)
        S = _Supports.join(S, res, new_C)
        new_outer, new_P = res[1], res[2]
        rounds += 1


def _polar_directions(R: np.ndarray, n: int) -> np.ndarray:
    """``n`` directions strictly inside the polar of the cone spanned by the recession
    directions ``R`` found so far (the only directions in which the section can be bounded),
    when they span less than a half-turn; none otherwise."""
    if not len(R):
        return np.zeros((0, 2))
    ang = np.sort(np.arctan2(R[:, 1], R[:, 0]))
    gaps = np.diff(np.append(ang, ang[0] + 2 * np.pi))
    j = int(np.argmax(gaps))
    if gaps[j] <= np.pi:
        return np.zeros((0, 2))
    lo = ang[j] + np.pi / 2  # polar sector [ray_hi + 90 deg, ray_lo - 90 deg]
    width = gaps[j] - np.pi
    a = lo + width * (np.arange(n) + 0.5) / n
    return np.column_stack([np.cos(a), np.sin(a)])


def _bisections(S: _Supports) -> np.ndarray:
    """Mid-directions between angular neighbours of which one has a half-plane and the other
    not (the edge of the polar of the recession cone), until they are ANGLE_TOL apart."""
    if np.all(S.status == kb.OK) or not np.any(S.status == kb.OK):
        return np.zeros((0, 2))
    ang = np.arctan2(S.C[:, 1], S.C[:, 0])
    order = np.argsort(ang)
    a = ang[order]
    ok = S.status[order] == kb.OK
    nxt = np.roll(np.arange(len(a)), -1)
    gap = (a[nxt] - a) % (2 * np.pi)
    pick = (ok != ok[nxt]) & (gap > ANGLE_TOL)
    mid = a[pick] + gap[pick] / 2
    return np.column_stack([np.cos(mid), np.sin(mid)])


def _angular_gap(ang: np.ndarray, old_sorted: np.ndarray) -> np.ndarray:
    """Angular distance of each angle to the nearest of the sorted angles ``old_sorted``."""
    pos = np.searchsorted(old_sorted, ang)
    d_lo = np.abs(ang - old_sorted[(pos - 1) % len(old_sorted)])
    d_hi = np.abs(old_sorted[pos % len(old_sorted)] - ang)
    return np.minimum(np.minimum(d_lo, d_hi), 2 * np.pi - np.maximum(d_lo, d_hi))


def _fresh(C: np.ndarray, C_old: np.ndarray) -> np.ndarray:
    """Unit directions of C not already solved (nor repeated), to ANGLE_TOL."""
    if not len(C):
        return C
    C = C / np.linalg.norm(C, axis=1, keepdims=True)
    ang = np.sort(np.arctan2(C[:, 1], C[:, 0]))
    keep = np.append(True, np.diff(ang) > ANGLE_TOL)
    ang = ang[keep]
    ang = ang[_angular_gap(ang, np.sort(np.arctan2(C_old[:, 1], C_old[:, 0]))) > ANGLE_TOL]
    return np.column_stack([np.cos(ang), np.sin(ang)])


def _proposals(S: _Supports, old: np.ndarray, V: np.ndarray, dirs: np.ndarray) -> np.ndarray:
    """New directions for the outer vertices ``V`` that are too far from inner (``old``: the
    sorted angles of the solved directions): the direction
    from the nearest inner point, or -- where that one is solved already (a vertex on the
    window of an unbounded section, whose nearest inner point lies on the window too) -- the
    bisectors between the half-plane through the vertex and its angular neighbours."""
    if not len(V):
        return dirs
    stale = _angular_gap(np.arctan2(dirs[:, 1], dirs[:, 0]), old) <= ANGLE_TOL
    ok = np.isfinite(S.outer)
    if not stale.any() or ok.sum() < 2:
        return dirs
    C, h = S.C[ok], S.outer[ok]
    order = np.argsort(np.arctan2(C[:, 1], C[:, 0]))
    rank = np.empty(len(order), dtype=int)
    rank[order] = np.arange(len(order))
    Vs = V[stale]
    step = max(1, 1_000_000 // len(C))
    j = np.concatenate([np.argmin(np.abs(Vs[lo:lo + step] @ C.T - h), axis=1)
                        for lo in range(0, len(Vs), step)])
    prev, nxt = order[(rank[j] - 1) % len(order)], order[(rank[j] + 1) % len(order)]
    extra = np.vstack([C[j] + C[prev], C[j] + C[nxt]])
    extra = extra[np.linalg.norm(extra, axis=1) > 1e-12]
    return np.vstack([dirs[~stale], extra])


def contact_modes(data: ExactData, W: np.ndarray) -> np.ndarray:
    """Contact modes ``(n, k)`` of local forces ``W`` ``(n, k, 3)``: ``"broken"`` (force below
    MODE_EPS of the largest), ``"sliding"`` (on the cone boundary to MODE_EPS; every acting
    frictionless contact) or ``"sticking"`` (strictly inside)."""
    wt = np.hypot(W[..., 1], W[..., 2])
    hi, lo = W[..., 0] + wt, W[..., 0] - wt
    top = hi.max(axis=1, keepdims=True)
    broken = hi <= MODE_EPS * top
    sliding = ~broken & ((lo <= MODE_EPS * hi) | (data.mu[None, :] == 0.0))
    return np.where(broken, "broken", np.where(sliding, "sliding", "sticking"))


@dataclass(frozen=True, repr=False)
class ExactSection:
    """The certified cross-section of the equilibrium prism with exact Coulomb cones.

    ``inner ⊆ true section ⊆ outer`` (stance2d polygons in the section frame, metres), with
    ``hausdorff_bound`` (<= ``tol`` when ``converged``) bounding the distance between them.
    Per support direction ``i`` (rows of ``directions`` ``(n, 2)``): ``values[i]`` the certified
    upper bound of ``directions[i] . x`` (``inf`` where the section is unbounded), ``points[i]``
    a certified section point (NaN where none), ``forces[i]`` ``(k, 3)`` its balancing world
    forces (newtons for the wrench given) and ``modes[i]`` ``(k,)`` the contact modes they
    imply. ``status`` is one of ``"empty"``, ``"point"``, ``"segment"``, ``"polygon"``,
    ``"unbounded"`` (then clipped to a square of half-width ``window`` about the contacts'
    centroid; ``rays`` are certified recession directions). ``stats``: solver, solves, Newton
    steps, rounds."""

    inner: ConvexPolygon
    outer: ConvexPolygon
    hausdorff_bound: float
    tol: float
    directions: np.ndarray
    values: np.ndarray
    points: np.ndarray
    forces: np.ndarray
    modes: np.ndarray
    rays: np.ndarray
    status: str
    converged: bool
    frame: np.ndarray
    solver: str
    window: float = WINDOW
    stats: dict = field(default_factory=dict)

    @property
    def is_empty(self) -> bool:
        return self.status == "empty"

    @property
    def area(self) -> float:
        """Area of the section to within the band between ``inner`` and ``outer``: their mean."""
        return 0.5 * (self.inner.area + self.outer.area)

    def contains(self, points: object) -> np.ndarray | int:
        """``1`` inside ``inner`` (certainly in the section), ``-1`` outside ``outer`` (certainly
        not), ``0`` undecided (in the band between them), for points ``(2,)`` or ``(n, 2)``."""
        p, single = as_points(points, 2)
        ins, out = np.zeros(len(p), bool), np.ones(len(p), bool)
        if not self.inner.is_empty:
            ins = np.atleast_1d(self.inner.contains(p, tol=0.0))
        if not self.is_empty:
            # outside a certified half-plane (not the window an unbounded section is clipped to)
            ok = np.isfinite(self.values)
            out = np.any(p @ self.directions[ok].T > self.values[ok], axis=1)
        r = np.where(ins, 1, np.where(out, -1, 0))
        return int(r[0]) if single else r

    def to_world(self, points: object, height: float = 0.0) -> np.ndarray:
        p, _ = as_points(points, 2)
        return p @ self.frame[:2] + height * self.frame[2]

    def from_world(self, points: object) -> np.ndarray:
        p, _ = as_points(points, 3)
        return p @ self.frame[:2].T

    def __repr__(self) -> str:
        return (f"ExactSection({self.status}, area≈{self.area:.6g} m², "
                f"hausdorff_bound={self.hausdorff_bound:.2e}, {self.stats.get('solves', 0)} solves, "
                f"solver={self.solver!r})")


def _check(tol: float, solver: str) -> None:
    if not (isinstance(tol, float | int) and np.isfinite(tol) and tol > 0):
        raise StanceError(f"cross_section: tol must be a positive number of metres, got {tol!r}")
    if tol < 1e-10:
        raise StanceError(f"cross_section: tol={tol!r} is below what double precision certifies (1e-10 m)")
    if solver not in SOLVERS:
        raise StanceError(f"cross_section: unknown solver {solver!r} (one of {', '.join(SOLVERS)})")


def exact_section(stance: Stance, wrench: Wrench3 | None = None, tol: float = 1e-6,
                  solver: str = "native") -> ExactSection:
    """The cross-section with exact cones, to a certified Hausdorff gap ``tol`` (m)."""
    stance = as_stance(stance)
    _check(tol, solver)
    data = exact_data(stance, wrench)
    if data.unreachable > 1e-12:
        shapes = ((2,), (), (), (2,), (len(stance), 3), (4,), (2,), ())
        S = _Supports(*(np.zeros((0, *shape)) for shape in shapes))
        stats = {"solver": solver, "solves": 0, "newton_steps": 0, "rounds": 0}
        return _result(data, S, None, None, 0.0, tol, solver, stats, "unreachable wrench component", WINDOW)
    if solver == "native":
        oracle = native_oracle(data, tol)
    else:
        from .socp import reference_oracle

        oracle = reference_oracle(data, tol, solver)
    S, outer, inner, bound, rounds, empty, (half, relaxed) = _refine(
        data, oracle, tol, seed=lambda: _inscribed_points(stance, wrench))
    stats = {"solver": solver, "solves": len(S.C), "newton_steps": int(S.steps.sum()), "rounds": rounds}
    if relaxed:
        stats["relaxed"] = relaxed
    return _result(data, S, outer, inner, bound, tol, solver, stats, empty, half)


def _inscribed_points(stance: Stance, wrench: Wrench3 | None) -> np.ndarray:
    """Points of the section with inscribed 16-edge cones (inside the exact ones, so their
    balancing forces are exact-cone forces): its vertices, or boundary anchors when it has none."""
    poly = polyhedral_section(stance, edges=16, wrench=wrench)
    if poly.is_empty:
        return np.zeros((0, 2))
    return np.asarray(poly.vertices if len(poly.vertices) else poly.anchors, dtype=float)


def _result(data, S, outer, inner, bound, tol, solver, stats, empty, half) -> ExactSection:
    k = len(data.B)
    has_p = np.all(np.isfinite(S.P), axis=1)
    forces = np.einsum("nir,irx->nix", S.W, data.J) * data.scale
    forces[~has_p] = np.nan
    modes = np.full((len(S.C), k), "", dtype=object)
    if has_p.any():
        modes[has_p] = contact_modes(data, S.W[has_p])
    rays = _extreme_rays(S.rays[np.all(np.isfinite(S.rays), axis=1)])
    common = dict(tol=tol, directions=S.C, values=S.outer, points=S.P, forces=forces, modes=modes,
                  rays=rays, frame=data.frame, solver=solver, stats=stats, window=half)
    if empty is not None:
        stats["empty_certificate"] = empty
        e = ConvexPolygon.empty()
        return ExactSection(e, e, 0.0, status="empty", converged=True, **common)
    if not np.isfinite(bound):
        raise SolverError(f"exact cross-section: no certified inner point after {stats['rounds']} rounds "
                          f"({solver}); the section may be empty or degenerate to within rounding")
    excess = _excess(inner, S)
    if excess > 0.0:
        # ill-conditioned sections (huge or degenerate ones, with duals ~1e8) certify points and
        # half-planes that agree only to |y| x residual: relax the half-planes until every
        # certified point satisfies them, and say so (stats["relaxed"])
        S = dataclasses.replace(S, outer=S.outer + 1.01 * excess)
        stats["relaxed"] = stats.get("relaxed", 0.0) + 1.01 * excess
        ok = np.isfinite(S.outer)
        outer = _plane.clip(_plane.box(data.centre, half), S.C[ok], S.outer[ok])
        bound = float(_plane.distance_scan(np.ascontiguousarray(outer), inner)[0].max())
        common.update(values=S.outer)
    outer_poly = _outer_polygon(data, S, _plane.hull(np.ascontiguousarray(outer)), half)
    status = "unbounded" if len(rays) else _shape(outer_poly, tol)
    # a point or segment section has its support points in clusters ~1e-8 m wide at its ends:
    # their hull's micro-edges would have normals wrong by rounding / edge length, so inner is
    # reduced to the certified points extreme along it (a subset, so still inside)
    if status in ("point", "segment") and len(inner) > 1:
        if status == "point":
            inner = inner[:1]
        elif len(inner) > 2:
            axis = inner[np.argmax(np.linalg.norm(inner - inner[0], axis=1))] - inner[0]
            t = inner @ axis
            inner = inner[[np.argmin(t), np.argmax(t)]]
        # the smaller inner set is farther from outer: the bound is measured again
        V = np.ascontiguousarray(outer_poly.vertices)
        bound = max(bound, float(_plane.distance_scan(V, np.ascontiguousarray(inner))[0].max()))
    inner_poly = ConvexPolygon.from_points(inner)  # a collinear hull (two contacts) is a segment
    return ExactSection(inner_poly, outer_poly, bound, status=status, converged=bound <= tol, **common)


def _excess(P: np.ndarray, S: _Supports) -> float:
    """Largest amount by which points ``P`` violate the certified half-planes (0 if none)."""
    ok = np.isfinite(S.outer)
    if not len(P) or not ok.any():
        return 0.0
    C, h = S.C[ok], S.outer[ok]
    step = max(1, 1_000_000 // len(C))
    return max(0.0, max(float((P[lo:lo + step] @ C.T - h).max()) for lo in range(0, len(P), step)))


def _outer_polygon(data: ExactData, S: _Supports, V: np.ndarray, half: float) -> ConvexPolygon:
    """The outer bound with the certified half-planes themselves as its half-plane form (and the
    window's when clipped), not normals recomputed from its vertices, which micro-edges between
    near-parallel half-planes would make inaccurate; vertices from the clipping (ccw)."""
    ok = np.isfinite(S.outer)
    N, h = S.C[ok], S.outer[ok]
    N = np.vstack([N, _uniform(4)])  # the window (redundant unless the outer bound reaches it)
    h = np.concatenate([h, _uniform(4) @ data.centre + half])
    if len(V) < 3:
        return ConvexPolygon.from_vertices(V)
    frozen = [np.ascontiguousarray(x, dtype=float) for x in (N, h, V, np.zeros((0, 2)), V)]
    for x in frozen:
        x.setflags(write=False)
    return ConvexPolygon(frozen[0], frozen[1], frozen[2], frozen[3], False, frozen[4])


def _shape(outer: ConvexPolygon, tol: float) -> str:
    """"point", "segment" or "polygon" to the tolerance: the true section lies in ``outer``, so
    an outer set of diameter <= 2 tol is a point, and one whose area fits a strip of width
    2 tol along its diameter is a segment (one or two contacts, Prop. 6.1)."""
    V = outer.vertices
    diameter = float(np.max(np.linalg.norm(V - V[np.argmax(np.linalg.norm(V - V[0], axis=1))], axis=1)))
    if diameter <= 2.0 * tol:
        return "point"
    return "segment" if outer.area <= 2.0 * tol * diameter else "polygon"


def _extreme_rays(R: np.ndarray) -> np.ndarray:
    """The two extreme directions of the cone spanned by unit directions R (all of them when
    they span more than a half-plane)."""
    if len(R) <= 2:
        return R
    ang = np.sort(np.arctan2(R[:, 1], R[:, 0]))
    gaps = np.diff(np.append(ang, ang[0] + 2 * np.pi))
    j = int(np.argmax(gaps))
    if gaps[j] < np.pi:
        return np.column_stack([np.cos(ang), np.sin(ang)])
    lo, hi = ang[(j + 1) % len(ang)], ang[j]
    return np.array([[np.cos(lo), np.sin(lo)], [np.cos(hi), np.sin(hi)]])
