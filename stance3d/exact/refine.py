"""The adaptive refinement of an exact section's certified bracket (scaled units).

Support directions are refined where the bounds differ most: every outer vertex farther than
``tol`` from ``inner`` asks for the direction from its nearest inner point, and all such
directions are solved together, warm-started from the bracketing solved directions (``u`` is
linear in ``(y, c)``, so a conic combination of feasible duals is feasible). ``outer`` is the
intersection of the certified half-planes (clipped to a square window), ``inner`` the hull of
the certified points (and, for an unbounded section, the certified points swept along the
certified recession directions to the window); the gap is the largest distance of an outer
vertex from ``inner``.

One round is a sequence of small steps on a frozen :class:`Bracket`: :func:`cut` (the outer
polygon by the new half-planes, relaxed when rounding empties a point section),
:func:`grow_window` (a bounded section longer than the window), :func:`grow_inner` (the new
points), :func:`gap` (the bound, with exact scans where the local descent is stale) and
:func:`next_directions`; :func:`refine` runs rounds until the bound is below ``tol``, stalls or a
limit is reached.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from . import barrier as kb
from . import plane as _plane
from .data import ExactData

MAX_ROUNDS = 80
STALL_ROUNDS = 15  # rounds without a 0.1% better bound before giving up
MAX_SOLVES = 60_000
ANGLE_TOL = 1e-13  # rad: directions closer than this are one direction

Oracle = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple]


def uniform(n: int) -> np.ndarray:
    """``n`` unit directions ``(n, 2)`` at equal angles from ``(1, 0)``."""
    a = 2.0 * np.pi * np.arange(n) / n
    return np.column_stack([np.cos(a), np.sin(a)])


@dataclass(frozen=True, eq=False)
class Supports:
    """The solved directions ``C`` ``(n, 2)`` and the oracle's outputs for them (the arrays of
    :func:`stance3d.exact.barrier.support_batch`, in scaled units)."""

    C: np.ndarray
    status: np.ndarray
    outer: np.ndarray
    P: np.ndarray
    W: np.ndarray
    Y: np.ndarray
    rays: np.ndarray
    steps: np.ndarray

    @classmethod
    def join(cls, a: Supports | None, res: tuple, C: np.ndarray) -> Supports:
        new = cls(C, *res)
        if a is None:
            return new
        return cls(*(np.concatenate([getattr(a, f.name), getattr(new, f.name)])
                     for f in dataclasses.fields(cls)))

    @classmethod
    def none(cls, k: int) -> Supports:
        shapes = ((2,), (), (), (2,), (k, 3), (4,), (2,), ())
        return cls(*(np.zeros((0, *shape)) for shape in shapes))


@dataclass(frozen=True, eq=False)
class Bracket:
    """The state of the refinement: the supports solved so far ``S``, the outer polygon's
    vertices ``outer`` ``(m, 2)``, the certified points' hull ``hull`` and ``inner`` (the hull
    with the swept rays, clipped to the window), the window's half-width ``half``, the slack
    ``relaxed`` the half-planes were relaxed by (0 if not), the best bound so far and its round,
    the round count and whether the seed points were used."""

    S: Supports
    outer: np.ndarray
    hull: np.ndarray
    inner: np.ndarray
    half: float
    relaxed: float = 0.0
    best: float = np.inf
    best_round: int = 0
    rounds: int = 1
    seeded: bool = False


@dataclass(frozen=True, eq=False)
class Refinement:
    """What :func:`refine` ends with: the supports ``S``, the outer and inner vertices (scaled
    units; ``None`` when ``empty``), the certified ``bound`` on their gap, the ``rounds``, the
    window's half-width ``half``, the half-planes' relaxation ``relaxed`` and whether the
    certified half-planes have an empty intersection (``empty``)."""

    S: Supports
    outer: np.ndarray | None
    inner: np.ndarray | None
    bound: float
    rounds: int
    half: float
    relaxed: float
    empty: bool = False


def cut(data: ExactData, br: Bracket, C: np.ndarray, h: np.ndarray) -> Bracket | None:
    """``br`` with its outer polygon cut by the new half-planes ``C x <= h``; ``None`` when the
    certified half-planes leave nothing even after relaxing (:func:`relax_empty`)."""
    outer = _plane.clip(br.outer, C, h)
    if len(outer):
        return dataclasses.replace(br, outer=outer)
    return relax_empty(data, br)


def relax_empty(data: ExactData, br: Bracket) -> Bracket | None:
    """A point section's opposite half-planes coincide, and the clip may lose it to rounding:
    empty only if the half-planes, each relaxed by 1e-12 of their scale, still leave nothing
    (otherwise the relaxed set is the outer bound: larger, so safe). A degenerate section
    (forces at cone apexes) also has duals ~1e8, which turn the 1e-16 equation residual of a
    certified point into ~1e-8 of support: the pair is then consistent only to that, and the
    half-planes are relaxed by the largest violation any certified point shows."""
    S = br.S
    ok = np.isfinite(S.outer)
    slack = 1e-12 * (1.0 + np.abs(S.outer[ok]).max() + np.abs(data.centre).max())
    pts = S.P[np.all(np.isfinite(S.P), axis=1)]
    if len(pts):
        slack = max(slack, float((pts @ S.C[ok].T - S.outer[ok]).max()) * 1.01)
    outer = _plane.clip(_plane.box(data.centre, br.half), S.C[ok], S.outer[ok] + slack)
    if len(outer) == 0:
        return None
    S = dataclasses.replace(S, outer=np.where(np.isfinite(S.outer), S.outer + slack, S.outer))
    return dataclasses.replace(br, S=S, outer=outer, relaxed=slack)


def grow_window(data: ExactData, br: Bracket, max_half: float) -> Bracket:
    """No recession direction yet the outer bound reaches the window: a bounded section (or
    one not yet known to be unbounded) longer than the window, which grows tenfold (up to
    ``max_half``)."""
    half, outer = br.half, br.outer
    while (not np.isfinite(br.S.rays).any() and half < max_half
           and np.abs(outer - data.centre).max() >= half * (1 - 1e-9)):
        half *= 10.0
        outer = _plane.clip(_plane.box(data.centre, half), br.S.C, br.S.outer)
    return dataclasses.replace(br, half=half, outer=outer)


def swept(H: np.ndarray, R: np.ndarray, half: float) -> np.ndarray:
    """Points whose hull with ``H`` covers ``(hull(H) + cone(R)) ∩ window``: for each recession
    direction, the two vertices of H extreme across it, moved along it far past the window (the
    rest of the swept polygon's boundary lies beyond the window)."""
    if not len(R) or not len(H):
        return np.zeros((0, 2))
    across = np.column_stack([-R[:, 1], R[:, 0]])  # (r, 2)
    proj = H @ across.T  # (h, r)
    lo, hi = H[np.argmin(proj, axis=0)], H[np.argmax(proj, axis=0)]
    return np.vstack([lo, hi]) + 8.0 * half * np.vstack([R, R])


def grow_inner(data: ExactData, br: Bracket, P: np.ndarray, seed: Callable[[], np.ndarray] | None) -> Bracket:
    """``br`` with the certified points ``P`` ``(n, 2)`` (NaN rows: none) added to the hull, and
    ``inner`` rebuilt: the hull swept along the certified rays, clipped to the window.
    ``seed()`` gives section points once, when no direction has a support point yet (every
    direction unbounded or on the edge of the recession cone's polar)."""
    hull, seeded = br.hull, br.seeded
    pts = P[np.all(np.isfinite(P), axis=1)]
    if not len(hull) and not len(pts) and seed is not None and not seeded:
        pts, seeded = seed(), True
    if len(pts):
        hull = _plane.hull(np.ascontiguousarray(np.vstack([hull, pts])))
    rays = br.S.rays[np.all(np.isfinite(br.S.rays), axis=1)]
    inner = hull
    if len(rays):
        inner = _plane.hull(np.ascontiguousarray(np.vstack([hull, swept(hull, rays, br.half)])))
    if len(inner) >= 2:
        square = uniform(4)
        inner = _plane.hull(_plane.clip(inner, square, square @ data.centre + br.half))
    return dataclasses.replace(br, hull=hull, inner=inner, seeded=seeded)


def gap(br: Bracket, tol: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Per outer vertex its distance to ``inner`` (an upper bound) and the direction from its
    nearest inner point, and the largest distance. The local descent can stop at a local
    minimum, which shows as a proposal that is solved already (those vertices are scanned
    exactly), and it may be stuck on wrong edges for many vertices when the bound makes no
    progress (then every far vertex is scanned)."""
    dist, dirs = _plane.distance(br.outer, br.inner)
    far = dist > tol
    if far.any():
        idx = np.flatnonzero(far)
        stale = idx[_angular_gap(np.arctan2(dirs[idx, 1], dirs[idx, 0]), _solved_angles(br.S)) <= ANGLE_TOL]
        if len(stale):
            dist[stale], dirs[stale] = _plane.distance_scan(np.ascontiguousarray(br.outer[stale]), br.inner)
    bound = float(dist.max())
    if bound >= 0.999 * br.best and far.any():
        idx = np.flatnonzero(dist > tol)
        dist[idx], dirs[idx] = _plane.distance_scan(np.ascontiguousarray(br.outer[idx]), br.inner)
        bound = float(dist.max())
    return dist, dirs, bound


def next_directions(br: Bracket, dist: np.ndarray, dirs: np.ndarray, bound: float, tol: float,
                    n0: int) -> np.ndarray:
    """The new unit directions to solve: the proposals of the far outer vertices, bisections
    at the edge of the recession cone's polar, directions in the polar when nothing is bounded
    yet, and a finer uniform set when the bound is still infinite; none already solved."""
    S = br.S
    far = (dist > tol) & np.isfinite(dist)
    new = [_proposals(S, _solved_angles(S), br.outer[far], dirs[far]), _bisections(S)]
    if not np.any(S.status == kb.OK):
        new.append(_polar_directions(S.rays[np.all(np.isfinite(S.rays), axis=1)], n0))
    if not np.isfinite(bound) and not len(new[0]):
        new.append(uniform(4 * n0 * br.rounds))
    return _fresh(np.vstack(new), S.C)


def solve(br: Bracket, oracle: Oracle, C: np.ndarray) -> tuple[Bracket, tuple]:
    """``br`` with the directions ``C`` solved (warm-started from the bracketing solved
    directions), and the oracle's outputs for them."""
    Y0, warm = _warm_starts(br.S.C, br.S.Y, br.S.status == kb.OK, C)
    res = oracle(C, Y0, warm)
    return dataclasses.replace(br, S=Supports.join(br.S, res, C), rounds=br.rounds + 1), res


def refine(data: ExactData, oracle: Oracle, tol: float, window: float, max_window: float, n0: int = 8,
           seed: Callable[[], np.ndarray] | None = None) -> Refinement:
    """The adaptive loop (module docstring) to a gap of ``tol``, in the scaled units of
    ``data``; ``window`` the initial half-width of the square an unbounded section is clipped
    to, ``max_window`` the largest a bounded one grows it to. It stops at ``tol``, when the
    bound has not improved by 0.1% for ``STALL_ROUNDS`` rounds (support gaps that cannot close
    -- a reference solver's tolerance -- would double the directions each round), after
    ``MAX_ROUNDS`` rounds or past ``MAX_SOLVES`` directions."""
    C = uniform(n0)
    res = oracle(C, np.zeros((n0, 4)), np.zeros(n0, np.bool_))
    S = Supports.join(None, res, C)
    br = Bracket(S, _plane.box(data.centre, window), np.zeros((0, 2)), np.zeros((0, 2)), window)
    while True:
        cut_br = cut(data, br, C, res[1])
        if cut_br is None:
            return Refinement(br.S, None, None, 0.0, br.rounds, br.half, br.relaxed, empty=True)
        br = grow_inner(data, grow_window(data, cut_br, max_window), res[2], seed)
        dist, dirs, bound = gap(br, tol)
        if bound < 0.999 * br.best:
            br = dataclasses.replace(br, best=bound, best_round=br.rounds)
        done = Refinement(br.S, br.outer, br.inner, bound, br.rounds, br.half, br.relaxed)
        if (bound <= tol or br.rounds >= MAX_ROUNDS or br.rounds - br.best_round >= STALL_ROUNDS
                or len(br.S.C) >= MAX_SOLVES):
            return done
        C = next_directions(br, dist, dirs, bound, tol, n0)
        if not len(C):
            return done
        br, res = solve(br, oracle, C)


def _solved_angles(S: Supports) -> np.ndarray:
    return np.sort(np.arctan2(S.C[:, 1], S.C[:, 0]))


def _warm_starts(C_old, Y_old, ok_old, C_new):
    """For each new direction, the conic combination of the duals of the two solved directions
    that bracket it (strictly feasible when theirs are)."""
    Y0 = np.zeros((len(C_new), Y_old.shape[1]))  # 4, or 4 + r with limit rows (exact.rows)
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


def _bisections(S: Supports) -> np.ndarray:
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


def _proposals(S: Supports, old: np.ndarray, V: np.ndarray, dirs: np.ndarray) -> np.ndarray:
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


__all__ = ["Bracket", "Refinement", "Supports", "refine", "uniform"]
