"""The adaptive refinement of an exact section's certified bracket (scaled units).

Support directions are refined where the bounds differ most: every outer vertex farther than
``tol`` from ``inner`` asks for the direction from its nearest inner point, and all such
directions are solved together, warm-started from the bracketing solved directions (``u`` is
linear in ``(y, c)``, so a conic combination of feasible duals is feasible). ``outer`` is the
intersection of the certified half-planes (clipped to a square window), ``inner`` the hull of
the certified points (and, for an unbounded section, the certified points swept along the
certified recession directions to the window); the gap is the largest distance of an outer
vertex from ``inner``. On a curved arc the proposal bisects the interval of the two solved
directions around the vertex, and once that quadratic model has held for a step (or the
neighbouring intervals turn with the same radius) the interval is cut at once into the
``ceil(sqrt(gap / tol))`` pieces the circle needs (:func:`_splits`, at most ``MAX_SPLIT`` per
round); each vertex's interval stops as soon as its gap is below ``tol``.

One round is a sequence of small steps on a frozen :class:`Bracket`: :func:`cut` (the outer
polygon by the new half-planes, relaxed when rounding empties a point section),
:func:`grow_window` (a bounded section longer than the window), :func:`grow_inner` (the new
points), :func:`gap` (the bound, with exact scans where the local descent is stale) and
:func:`next_directions`; :func:`refine` runs rounds until the bound is below ``tol``, stalls or a
limit is reached. :func:`refinement` is the same loop as a generator (it yields each round's
directions and is sent the oracle's answers), which :func:`stance3d.exact.section.exact_sections`
drives for many stances at once. While every direction is bounded and certified (the common
case) a round's steps run in one compiled call (:func:`stance3d.exact.rounds.advance`, on the
supports kept in growing buffers, :class:`_Store`); the first round that is not is handed, with
the state before it, to the interpreted steps above, which finish the refinement.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Generator
from dataclasses import dataclass

import numpy as np

from . import barrier as kb
from . import placement as _placement
from . import plane as _plane
from . import rounds as _rounds_kernel
from .data import ExactData

MAX_ROUNDS = 80
STALL_ROUNDS = 15  # rounds without a 0.1% better bound before giving up
MAX_SOLVES = 60_000
ANGLE_TOL = 1e-13  # rad: directions closer than this are one direction
# Curvature-aware splitting (:func:`_splits`): an outer vertex at gap g between two solved
# directions an angle da apart, on an arc of radius R, has g ~ R da^2 / 4, so m equal pieces leave
# g / m^2. The interval is cut into m = ceil(sqrt(g / (SPLIT_MARGIN tol))) pieces (the margin
# absorbs curvature varying over the interval), at most MAX_SPLIT per round: far from converged the
# local circle is a poor model (a corner, a flat edge) and bisection-like steps are cheaper.
SPLIT_MARGIN = 1.0
MAX_SPLIT = 8
HELD = 4.0  # the previous step's prediction held: the gap is within this factor of it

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
    # per solved direction, the gap its adjacent intervals were predicted to have (inf: none):
    # a bisection of a vertex at gap g predicts g / 4, a split into m pieces g / m^2
    expect: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))


@dataclass(frozen=True, eq=False)
class Refinement:
    """What :func:`refine` ends with: the supports ``S``, the outer and inner vertices (scaled
    units; ``None`` when ``empty``), the certified ``bound`` on their gap, the ``rounds``, the
    window's half-width ``half``, the half-planes' relaxation ``relaxed`` and whether the
    certified half-planes have an empty intersection (``empty``); ``excess``, when the
    compiled rounds measured it, the largest violation of the certified half-planes by the
    inner vertices (``None``: not measured)."""

    S: Supports
    outer: np.ndarray | None
    inner: np.ndarray | None
    bound: float
    rounds: int
    half: float
    relaxed: float
    empty: bool = False
    excess: float | None = None


def cut(data: ExactData, br: Bracket, C: np.ndarray, h: np.ndarray) -> Bracket | None:
    """``br`` with its outer polygon cut by the new half-planes ``C x <= h``; ``None`` when the
    certified half-planes leave nothing even after relaxing (:func:`relax_empty`). The new
    directions come in angular order, which :func:`stance3d.exact.plane.clip_arc` follows."""
    outer = (_plane.clip_arc if len(br.outer) >= 3 else _plane.clip)(br.outer, C, h)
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
    # the clip to the window cuts nothing (and the hull of a hull is itself) well inside it
    if len(inner) >= 2 and not np.abs(inner - data.centre).max() < 0.5 * br.half:
        square = uniform(4)
        inner = _plane.hull(_plane.clip(inner, square, square @ data.centre + br.half))
    return dataclasses.replace(br, hull=hull, inner=inner, seeded=seeded)


def gap(br: Bracket, tol: float, old: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, float]:
    """Per outer vertex its distance to ``inner`` (an upper bound) and the direction from its
    nearest inner point, and the largest distance. The local descent can stop at a local
    minimum, which shows as a proposal that is solved already (those vertices are scanned
    exactly), and it may be stuck on wrong edges for many vertices when the bound makes no
    progress (then every far vertex is scanned). ``old``: the sorted solved angles
    (:func:`_solved_angles`), if known."""
    dist, dirs = _plane.distance(br.outer, br.inner)
    far = dist > tol
    if far.any():
        idx = np.flatnonzero(far)
        old = _solved_angles(br.S) if old is None else old
        stale = idx[_angular_gap(np.arctan2(dirs[idx, 1], dirs[idx, 0]), old) <= ANGLE_TOL]
        if len(stale):
            dist[stale], dirs[stale] = _plane.distance_scan(np.ascontiguousarray(br.outer[stale]), br.inner)
    bound = float(dist.max())
    if bound >= 0.999 * br.best and far.any():
        idx = np.flatnonzero(dist > tol)
        dist[idx], dirs[idx] = _plane.distance_scan(np.ascontiguousarray(br.outer[idx]), br.inner)
        bound = float(dist.max())
    return dist, dirs, bound


def next_directions(br: Bracket, dist: np.ndarray, dirs: np.ndarray, bound: float, tol: float,
                    n0: int, old: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The new unit directions to solve: the proposals of the far outer vertices (and the
    splits of those on curved arcs, :func:`_splits`), bisections at the edge of the recession
    cone's polar, directions in the polar when nothing is bounded yet, and a finer uniform set
    when the bound is still infinite; none already solved. With each, the gap predicted for its
    intervals (``Bracket.expect``). ``old``: the sorted solved angles, if known."""
    S = br.S
    far = (dist > tol) & np.isfinite(dist)
    old = _solved_angles(S) if old is None else old
    props, pexp = _proposals(S, old, br.outer[far], dirs[far], dist[far])
    splits, sexp = _splits(S, br.expect, dirs[far], dist[far], tol)
    new = [props, _bisections(S), splits]
    exp = [pexp, np.full(len(new[1]), np.inf), sexp]
    if not np.any(S.status == kb.OK):
        new.append(_polar_directions(S.rays[np.all(np.isfinite(S.rays), axis=1)], n0))
    if not np.isfinite(bound) and not len(new[0]):
        new.append(uniform(4 * n0 * br.rounds))
    exp += [np.full(len(x), np.inf) for x in new[3:]]
    C, keep = _fresh(np.vstack(new), old)
    return C, np.concatenate(exp)[keep]


def solve(br: Bracket, oracle: Oracle, C: np.ndarray,
          expect: np.ndarray | None = None) -> tuple[Bracket, tuple]:
    """``br`` with the directions ``C`` solved (warm-started from the bracketing solved
    directions), and the oracle's outputs for them."""
    Y0, warm = _warm_starts(br.S.C, br.S.Y, br.S.status == kb.OK, C)
    return joined(br, C, expect, oracle(C, Y0, warm))


def joined(br: Bracket, C: np.ndarray, expect: np.ndarray | None, res: tuple) -> tuple[Bracket, tuple]:
    """``br`` with the oracle's outputs ``res`` for the new directions ``C`` appended."""
    expect = np.full(len(C), np.inf) if expect is None else expect
    return dataclasses.replace(br, S=Supports.join(br.S, res, C), rounds=br.rounds + 1,
                               expect=np.concatenate([br.expect, expect])), res


def refine(data: ExactData, oracle: Oracle, tol: float, window: float, max_window: float, n0: int = 8,
           seed: Callable[[], np.ndarray] | None = None, compiled: bool = True) -> Refinement:
    """The adaptive loop (module docstring) to a gap of ``tol``, in the scaled units of
    ``data``; ``window`` the initial half-width of the square an unbounded section is clipped
    to, ``max_window`` the largest a bounded one grows it to. It stops at ``tol``, when the
    bound has not improved by 0.1% for ``STALL_ROUNDS`` rounds (support gaps that cannot close
    -- a reference solver's tolerance -- would double the directions each round), after
    ``MAX_ROUNDS`` rounds or past ``MAX_SOLVES`` directions. :func:`refinement` is the same loop
    as a generator, for callers that solve many stances' directions together. ``compiled``:
    whether the rounds that can run compiled do (:func:`refinement`; the same steps)."""
    run = refinement(data, tol, window, max_window, n0, seed, compiled)
    request = next(run)
    try:
        while True:
            request = run.send(oracle(*request))
    except StopIteration as stop:
        return stop.value


def refinement(data: ExactData, tol: float, window: float, max_window: float, n0: int = 8,
               seed: Callable[[], np.ndarray] | None = None,
               compiled: bool = True) -> Generator[tuple, tuple, Refinement]:
    """:func:`refine` as a generator: it yields the oracle's arguments ``(C, Y0, warm)`` for
    each round, is sent the oracle's outputs, and returns the :class:`Refinement`. The rounds
    run compiled (:func:`stance3d.exact.rounds.advance`) while every direction is bounded and
    certified, and interpreted from the first round that is not (the same steps either way;
    ``compiled=False``: every round interpreted)."""
    C = uniform(n0)
    res = yield C, np.zeros((n0, 4)), np.zeros(n0, np.bool_)
    if compiled:
        state = yield from _compiled_rounds(data, C, res, tol, window, max_window)
        if isinstance(state, Refinement):
            return state
        br, C, res = state
    else:
        br = Bracket(Supports.join(None, res, C), _plane.box(data.centre, window), np.zeros((0, 2)),
                     np.zeros((0, 2)), window, expect=np.full(n0, np.inf))
    return (yield from _rounds(data, br, C, res, tol, max_window, n0, seed))


def _rounds(data: ExactData, br: Bracket, C: np.ndarray, res: tuple, tol: float, max_window: float, n0: int,
            seed: Callable[[], np.ndarray] | None) -> Generator[tuple, tuple, Refinement]:
    """The interpreted rounds from ``br``, whose supports end with the directions ``C`` just
    solved (the oracle's outputs ``res``): cut, window, inner bound, gap, stopping rules, the
    next directions and their solves, until a stopping rule."""
    while True:
        cut_br = cut(data, br, C, res[1])
        if cut_br is None:
            return Refinement(br.S, None, None, 0.0, br.rounds, br.half, br.relaxed, empty=True)
        br = grow_inner(data, grow_window(data, cut_br, max_window), res[2], seed)
        old = _solved_angles(br.S)  # the round's solved directions, sorted once
        dist, dirs, bound = gap(br, tol, old)
        if bound < 0.999 * br.best:
            br = dataclasses.replace(br, best=bound, best_round=br.rounds)
        done = Refinement(br.S, br.outer, br.inner, bound, br.rounds, br.half, br.relaxed)
        if (bound <= tol or br.rounds >= MAX_ROUNDS or br.rounds - br.best_round >= STALL_ROUNDS
                or len(br.S.C) >= MAX_SOLVES):
            return done
        C, expect = next_directions(br, dist, dirs, bound, tol, n0, old)
        if not len(C):
            return done
        Y0, warm = _warm_starts(br.S.C, br.S.Y, br.S.status == kb.OK, C)
        br, res = joined(br, C, expect, (yield C, Y0, warm))


class _Store:
    """The support arrays of a refinement in buffers with room to grow (rows ``0 .. n - 1``
    used; the fields of :class:`Supports`, then the predicted gaps ``expect``), and the sorted
    angles of the solved directions with their rows (kept by :func:`stance3d.exact.rounds.advance`)."""

    DTYPES = (float, np.int64, float, float, float, float, float, np.int64)

    def __init__(self, C: np.ndarray, res: tuple):
        cap = max(1024, 4 * len(C))  # most sections need fewer rows: one allocation
        self.arrays = [np.empty((cap, *np.shape(x)[1:]), dtype=t)
                       for x, t in zip((C, *res), self.DTYPES, strict=True)]
        self.expect = np.empty(cap)
        self.ang = np.empty(cap)
        self.idx = np.empty(cap, dtype=np.int64)
        self.n = 0

    def put(self, C: np.ndarray, res: tuple, expect: np.ndarray) -> None:
        """Append the directions ``C`` with the oracle's outputs ``res`` and predicted gaps."""
        n, m = self.n, len(C)
        if n + m > len(self.expect):
            cap = max(2 * len(self.expect), n + m)
            grow = lambda a: np.concatenate([a[:n], np.empty((cap - n, *a.shape[1:]), a.dtype)])  # noqa: E731
            self.arrays = [grow(a) for a in self.arrays]
            self.expect, self.ang, self.idx = grow(self.expect), grow(self.ang), grow(self.idx)
        for a, x in zip(self.arrays, (C, *res), strict=True):
            a[n:n + m] = x
        self.expect[n:n + m] = expect
        self.n = n + m

    def supports(self) -> Supports:
        return Supports(*(a[:self.n] for a in self.arrays))


def _compiled_rounds(data: ExactData, C: np.ndarray, res: tuple, tol: float, window: float,
                     max_window: float) -> Generator[tuple, tuple, Refinement | tuple]:
    """The rounds by :func:`stance3d.exact.rounds.advance` from the first solves ``C`` (outputs
    ``res``): a :class:`Refinement` when they reach a stopping rule, else (the first round that
    is not bounded and certified) the :class:`Bracket` before that round with the directions
    just solved and their outputs, for :func:`_rounds` to carry on from."""
    store = _Store(C, res)
    store.put(C, res, np.full(len(C), np.inf))
    outer, hull = _plane.box(data.centre, window), np.zeros((0, 2))
    best, best_round, rounds, n = np.inf, 0, 1, 0
    A = store.arrays
    while True:
        code, V, H, bound, best_, best_round_, excess, C_new, expect, Y0, warm = _rounds_kernel.advance(
            A[0], A[2], A[3], A[5], A[1], store.expect, store.ang, store.idx, n, store.n - n, outer, hull,
            data.centre, window, max_window, tol, best, best_round, rounds, MAX_ROUNDS, STALL_ROUNDS,
            MAX_SOLVES, ANGLE_TOL, SPLIT_MARGIN, MAX_SPLIT, HELD)
        if code == _rounds_kernel.FALLBACK:
            S = store.supports()
            return Bracket(S, outer, hull, hull, window, best=best, best_round=best_round, rounds=rounds,
                           expect=store.expect[:store.n]), C, res
        if code == _rounds_kernel.DONE:
            return Refinement(store.supports(), V, H, bound, rounds, window, 0.0, excess=excess)
        outer, hull, best, best_round = V, H, best_, best_round_
        C, n = C_new, store.n
        res = yield C, Y0, warm
        store.put(C, res, expect)
        A = store.arrays
        rounds += 1


def _solved_angles(S: Supports) -> np.ndarray:
    """The angles of the solved directions, sorted."""
    return np.sort(np.arctan2(S.C[:, 1], S.C[:, 0]))


def _warm_starts(C_old, Y_old, ok_old, C_new):
    """For each new direction, the conic combination of the duals of the two solved directions
    that bracket it (strictly feasible when theirs are; :func:`stance3d.exact.placement.warm_starts`)."""
    return _placement.warm_starts(*(np.ascontiguousarray(x, dtype=float) for x in (C_old, Y_old)),
                                  np.ascontiguousarray(ok_old, dtype=np.bool_),
                                  np.ascontiguousarray(C_new, dtype=float))


def _splits(S: Supports, expect: np.ndarray, dirs: np.ndarray, dist: np.ndarray,
            tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Extra directions for far outer vertices on curved arcs, and the gap each predicts
    (:func:`stance3d.exact.placement.splits`): the solved directions with both a certified
    half-plane and a certified point that bracket a vertex's proposal ``dirs`` (gap ``dist``)
    cut their interval into ``m`` equal pieces (module constants ``SPLIT_MARGIN``,
    ``MAX_SPLIT``), where the gap behaves as on an arc: within a factor ``HELD`` of what the
    interval's newer end predicted (``expect``; a flat edge closes at once instead), or a
    neighbouring interval turns with a similar radius and the gap is that circle's."""
    both = np.isfinite(S.outer) & np.all(np.isfinite(S.P), axis=1)
    if len(dirs) == 0 or both.sum() < 3:
        return np.zeros((0, 2)), np.zeros(0)
    a = np.arctan2(S.C[both, 1], S.C[both, 0])
    order = np.argsort(a)
    ang, pred = _placement.splits(a[order], np.ascontiguousarray(S.P[both][order]), expect[both][order],
                                  np.arctan2(dirs[:, 1], dirs[:, 0]), np.ascontiguousarray(dist, dtype=float),
                                  float(tol), SPLIT_MARGIN, MAX_SPLIT, HELD)
    return np.column_stack([np.cos(ang), np.sin(ang)]), pred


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


def _fresh(C: np.ndarray, old: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit directions of C not already solved (``old``: the sorted solved angles) nor repeated,
    to ANGLE_TOL, and the indices of the rows of C they come from
    (:func:`stance3d.exact.placement.fresh`)."""
    if not len(C):
        return C, np.zeros(0, dtype=int)
    ang, keep = _placement.fresh(np.ascontiguousarray(C, dtype=float), old, ANGLE_TOL)
    return np.column_stack([np.cos(ang), np.sin(ang)]), keep


def _proposals(S: Supports, old: np.ndarray, V: np.ndarray, dirs: np.ndarray,
               dist: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """New directions for the outer vertices ``V`` that are too far from inner (``old``: the
    sorted angles of the solved directions): the direction
    from the nearest inner point, or -- where that one is solved already (a vertex on the
    window of an unbounded section, whose nearest inner point lies on the window too) -- the
    bisectors between the half-plane through the vertex and its angular neighbours. With each,
    the gap predicted next to it: a quarter of its vertex's gap ``dist`` (a bisection of an
    arc), ``inf`` for the bisectors."""
    if not len(V):
        return dirs, dist / 4
    stale = _angular_gap(np.arctan2(dirs[:, 1], dirs[:, 0]), old) <= ANGLE_TOL
    ok = np.isfinite(S.outer)
    if not stale.any() or ok.sum() < 2:
        return dirs, dist / 4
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
    return np.vstack([dirs[~stale], extra]), np.concatenate([dist[~stale] / 4, np.full(len(extra), np.inf)])


__all__ = ["Bracket", "Refinement", "Supports", "refine", "uniform"]
