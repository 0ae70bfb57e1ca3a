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

The problem is posed in units of the stance's size (:mod:`stance3d.exact.data`: positions
about the contacts' centroid divided by their largest distance ``L`` from it) and refined there
(:mod:`stance3d.exact.refine`) to the relative gap ``tol / L``, then scaled back: a stance
scaled by ``s`` has its section scaled by ``s`` at the same cost for the same relative gap.
Double precision certifies relative gaps down to ``5e-11`` (``MIN_RELATIVE_TOL``; the
certificates' own slacks are ~1e-12 of the scale): smaller ``tol / L`` are refused. Below about
``1e-8`` the cost grows steeply (curved arcs need ~``tol**-0.5`` directions).

The support solves (``solver``) are ``"native"`` (:mod:`stance3d.exact.barrier`, a compiled
barrier method on the 4-variable dual) or ``"cvxpy"`` / ``"clarabel"``
(:mod:`stance3d.exact.reference`, certified by :mod:`stance3d.exact.certify`); whichever
solved, the certificates are checked in the same way.

Unbounded sections are returned clipped to a square ``window`` about the contacts' centroid
(``rays`` then holds the certified recession directions found); empty ones are certified by an
empty intersection of certified half-planes (when no forces balance the wrench the dual
objective is unbounded below, so its half-planes recede past each other). Where the support
half-planes do not close the bracket (a section whose recession cone is a half-plane or a line,
whose few bounded directions have no strictly feasible dual), the half-planes of the
circumscribed polyhedral section (``CIRCUMSCRIBED_EDGES`` edges: its cones contain the exact
ones, so its section contains the exact section) cut the outer bound too.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import types
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from stance2d import ConvexPolygon
from stance2d.errors import SolverError, StanceError
from stance2d.validate import points as as_points

from ..contact import Stance
from ..polyhedral.section import polyhedral_section
from ..problem import Wrench3, as_stance
from . import barrier as kb
from . import plane as _plane
from .data import ExactData, exact_data, length_scale
from .refine import Refinement, Supports, refine, refinement, uniform

SOLVERS = ("native", "cvxpy", "clarabel")
# relative slack below which a force counts as on its cone boundary (sliding) or zero (broken);
# the solves end with a central-path slack of at most ~1e-5 of the force scale (see _t_final)
MODE_EPS = 1e-3
WINDOW = 100.0  # m: half-width of the square an unbounded section is clipped to
MAX_WINDOW = 1e6  # m: a bounded section longer than WINDOW grows the window up to this
# the smallest gap tol / L (L the stance's size) that double precision certifies: the
# certificates' own slacks are ~1e-12 of the problem's scale, and the barrier's central path
# (t ~ 20 k L / tol) and the reference solvers' tolerances stop helping below it
MIN_RELATIVE_TOL = 5e-11
# friction coefficient above which undecided directions are retried for rays with cones capped
# at it (with_narrower_rays); every mu up to it certifies its rays directly
RAY_MU = 100.0
# edges of the circumscribed polyhedral section whose half-planes cut an unconverged outer bound
CIRCUMSCRIBED_EDGES = 32
# relative slack added to those half-planes (the shadow method's vertices are certified to
# rounding, far below this)
POLYHEDRAL_SLACK = 1e-9


def native_oracle(data: ExactData, tol: float):
    """Support solves by :func:`stance3d.exact.barrier.support_multi` (one stance's call, as
    :func:`stance3d.exact.barrier.support_batch` makes it, with the stance's arrays stacked
    once rather than every round), to a per-direction gap of ``tol / 10`` (scaled units)."""
    # warm starts go straight to the final t: 13 Newton steps per solve instead of 22 when
    # staged from 1e5, and the few that stall there are caught by their gap and redone cold
    t = np.array([_t_final(len(data.B), tol)])
    one = [np.ascontiguousarray(x, dtype=float)[None] for x in (data.B, data.E, data.b, data.offset)]

    def oracle(C, Y0, warm):
        C, Y0 = np.ascontiguousarray(C, dtype=float), np.ascontiguousarray(Y0, dtype=float)
        return kb.support_multi(*one, np.zeros(len(C), dtype=np.int64), C, Y0,
                                np.ascontiguousarray(warm, dtype=np.bool_), t, t)

    return oracle


def with_narrower_rays(oracle, stance: Stance, wrench: Wrench3 | None, tol: float):
    """``oracle`` with its undecided directions retried for a recession ray on the stance with
    every ``mu`` capped at ``RAY_MU`` (when some ``mu`` exceeds it). Cones with a huge ``mu`` are
    near half-spaces whose dual cones ``n.z >= mu |z_t|`` are needles, and phase I then fails to
    certify rays of sections that are the whole plane (``mu = 1e4``, tilts of 60 degrees). The
    narrower cones lie inside the real ones, so their section does too and every recession
    direction they certify is one of the real section; only rays are taken from them (their
    half-planes would not bound the real section)."""
    mu = as_stance(stance).mu
    if not mu.max(initial=0.0) > RAY_MU:
        return oracle
    narrow = exact_data(Stance.from_arrays(stance.positions, stance.normals, np.minimum(mu, RAY_MU)), wrench)
    narrow_oracle = native_oracle(narrow, tol)

    def retried(C, Y0, warm):
        res = oracle(C, Y0, warm)
        undecided = np.flatnonzero(res[0] == kb.UNDECIDED)
        if len(undecided):
            n = len(undecided)
            r2 = narrow_oracle(np.ascontiguousarray(C[undecided]), np.zeros((n, 4)), np.zeros(n, np.bool_))
            got = r2[0] == kb.UNBOUNDED
            res[0][undecided[got]] = kb.UNBOUNDED
            res[5][undecided[got]] = r2[5][got]
            res[6][undecided] += r2[6]
        return res

    return retried


def _t_final(k: int, tol: float) -> float:
    # central-path gap 2k/t = tol/10 per direction, and never looser than 1e-6 (of the stance's
    # size) so that the forces' cone slacks are well below MODE_EPS
    return 20.0 * k / min(tol, 1e-6)


def contact_modes(data: ExactData, W: np.ndarray) -> np.ndarray:
    """Contact modes ``(n, k)`` of local forces ``W`` ``(n, k, 3)``: ``"broken"`` (force below
    MODE_EPS of the largest), ``"sliding"`` (on the cone boundary to MODE_EPS; every acting
    frictionless contact) or ``"sticking"`` (strictly inside)."""
    return _MODE_NAMES[_mode_codes(data, W)]


def _mode_codes(data: ExactData, W: np.ndarray) -> np.ndarray:
    """:func:`contact_modes` as indices into ``_MODE_NAMES`` (0 broken, 1 sliding, 2 sticking)."""
    w0, w1, w2 = W[..., 0], W[..., 1], W[..., 2]
    wt = np.sqrt(w1 * w1 + w2 * w2)
    hi, lo = w0 + wt, w0 - wt
    broken = hi <= MODE_EPS * hi.max(axis=1, keepdims=True)
    sliding = (lo <= MODE_EPS * hi) | (data.mu == 0.0)
    # 0 broken, else 1 sliding, else 2 sticking
    return 2 - (sliding | broken).view(np.int8) - broken.view(np.int8)


# the names picked by index from one object array: np.where over strings builds fixed-width
# string arrays first, several times the cost for a few hundred directions ("" for a direction
# without a certified point)
_MODE_NAMES = np.array(["broken", "sliding", "sticking", ""], dtype=object)


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, copy=True)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, repr=False, eq=False)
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
    centroid; ``rays`` are certified recession directions). ``stats`` (a read-only mapping):
    solver, solves, Newton steps, rounds, the stance's size ``length_scale`` (m) the problem was
    posed in, and how the bracket was obtained (``relaxed``, ``polyhedral_cuts``,
    ``empty_certificate``).

    The region interface (shared with :class:`stance3d.CrossSection`): :attr:`status`,
    :attr:`inner`, :attr:`outer`, :meth:`contains`, :attr:`area`, :attr:`is_empty` and
    :attr:`hausdorff_bound`.

    Immutable: every array is read-only and ``stats`` is a :class:`types.MappingProxyType`.
    Equality is identity (``eq=False``): two sections computed alike are still two
    certificates, with their own directions and bounds, and elementwise array comparison has
    no single truth value; ``hash`` is the object's identity hash, so sections can key a dict.
    """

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
    stats: types.MappingProxyType = dataclasses.field(default_factory=lambda: types.MappingProxyType({}))

    def __post_init__(self) -> None:
        for name in ("directions", "values", "points", "forces", "modes", "rays", "frame"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))
        object.__setattr__(self, "stats", types.MappingProxyType(dict(self.stats)))

    @property
    def is_empty(self) -> bool:
        """Whether the section is certified empty."""
        return self.status == "empty"

    @cached_property
    def area_bounds(self) -> tuple[float, float]:
        """``(inner.area, outer.area)``: the true area lies between them (m²; the outer area of
        an unbounded section is that of its clipped outer bound)."""
        return float(self.inner.area), float(self.outer.area)

    @cached_property
    def area(self) -> float:
        """Area of the section to within the band between ``inner`` and ``outer``: their mean
        (m²; :attr:`area_bounds` are the certified bounds)."""
        lo, hi = self.area_bounds
        return 0.5 * (lo + hi)

    def contains(self, points: object, tol: float = 0.0) -> np.ndarray | int:
        """``1`` within ``tol`` of ``inner`` (certainly in the section, up to ``tol``), ``-1``
        farther than ``tol`` outside a certified half-plane of ``outer`` (certainly not), ``0``
        undecided (in the band between them), for points ``(2,)`` or ``(n, 2)`` (m)."""
        if not (isinstance(tol, float | int) and not isinstance(tol, bool) and math.isfinite(tol)
                and tol >= 0):
            raise StanceError(f"contains: tol must be a finite number of metres >= 0, got {tol!r}")
        p, single = as_points(points, 2)
        ins, out = np.zeros(len(p), bool), np.ones(len(p), bool)
        if not self.inner.is_empty:
            ins = np.atleast_1d(self.inner.contains(p, tol=float(tol)))
        if not self.is_empty:
            # outside a certified half-plane (not the window an unbounded section is clipped to)
            ok = np.isfinite(self.values)
            out = np.any(p @ self.directions[ok].T > self.values[ok] + tol, axis=1)
        r = np.where(ins, 1, np.where(out, -1, 0))
        return int(r[0]) if single else r

    def to_world(self, points: object, height: float = 0.0) -> np.ndarray:
        """Section points ``(n, 2)`` as world points ``(n, 3)``, ``height`` metres along ``a``."""
        p, _ = as_points(points, 2)
        return p @ self.frame[:2] + height * self.frame[2]

    def from_world(self, points: object) -> np.ndarray:
        """World points ``(n, 3)`` in section coordinates ``(n, 2)``."""
        p, _ = as_points(points, 3)
        return p @ self.frame[:2].T

    def __repr__(self) -> str:
        return (f"ExactSection({self.status}, area≈{self.area:.6g} m², "
                f"hausdorff_bound={self.hausdorff_bound:.2e}, {self.stats.get('solves', 0)} solves, "
                f"solver={self.solver!r})")


def _check(tol: object, solver: object, length: float) -> None:
    if not (isinstance(tol, float | int) and not isinstance(tol, bool) and np.isfinite(tol) and tol > 0):
        raise StanceError(f"cross_section: tol must be a positive number of metres, got {tol!r}")
    if tol < MIN_RELATIVE_TOL * length:
        raise StanceError(f"cross_section: tol={tol!r} is below what double precision certifies "
                          f"({MIN_RELATIVE_TOL:g} of the stance's size {length:.6g} m, i.e. "
                          f"{MIN_RELATIVE_TOL * length:.3g} m)")
    if solver not in SOLVERS:
        raise StanceError(f"cross_section: unknown solver {solver!r} (one of {', '.join(SOLVERS)})")


def exact_section(stance: Stance, wrench: Wrench3 | None = None, tol: float = 1e-6,
                  solver: str = "native") -> ExactSection:
    """The cross-section with exact cones, to a certified Hausdorff gap ``tol`` (m).

    ``tol`` may be as small as ``5e-11 L`` (``L`` the contacts' largest distance from their
    centroid, :func:`stance3d.exact.data.length_scale`): the problem is solved in units of ``L``,
    so the cost depends on ``tol / L`` only, and smaller relative gaps are refused."""
    stance = as_stance(stance)
    scale = length_scale(stance)
    length = scale[1]
    _check(tol, solver, length)
    data = exact_data(stance, wrench, scale)
    stol = tol / length
    stats = {"solver": solver, "solves": 0, "newton_steps": 0, "rounds": 0, "length_scale": length}
    if data.unreachable > 1e-12:
        run = Refinement(Supports.none(len(stance)), None, None, 0.0, 0, WINDOW / length, 0.0, empty=True)
        return _result(data, run, tol, solver, {**stats, "empty_certificate": "unreachable wrench component"})
    if solver == "native":
        oracle = native_oracle(data, stol)
    else:
        from .reference import reference_oracle

        oracle = reference_oracle(data, stol, solver)
    oracle = with_narrower_rays(oracle, stance, wrench, stol)
    run = refine(data, oracle, stol, WINDOW / length, MAX_WINDOW / length,
                 seed=functools.partial(_seed_points, data, stance, wrench))
    return _finish(data, run, stance, wrench, tol, solver, stats)


def _finish(data: ExactData, run: Refinement, stance: Stance, wrench: Wrench3 | None, tol: float,
            solver: str, stats: dict) -> ExactSection:
    """The :class:`ExactSection` of a finished refinement: the statistics, the circumscribed
    polyhedral cut of an unconverged outer bound, and :func:`_result`."""
    stats.update(solves=len(run.S.C), newton_steps=int(run.S.steps.sum()), rounds=run.rounds)
    if run.empty:
        stats["empty_certificate"] = "certified half-planes with an empty intersection"
    elif run.bound > tol / data.length:
        run, cuts = _polyhedral_cut(data, run, stance, wrench)
        if cuts:
            stats["polyhedral_cuts"] = cuts
    if run.relaxed:
        stats["relaxed"] = run.relaxed * data.length
    return _result(data, run, tol, solver, stats)


def exact_sections(stances: Sequence[Stance], wrench: Wrench3 | None = None, tol: float = 1e-6,
                   solver: str = "native") -> list[ExactSection]:
    """:func:`exact_section` of each stance, the native solver's support solves of all stances
    done together: the refinements (:func:`stance3d.exact.refine.refinement`) advance in
    lockstep, and each round's new directions of every stance with the same number of contacts
    go to one compiled call (:func:`stance3d.exact.barrier.support_multi`). Every direction is
    solved and certified exactly as in :func:`exact_section`, so each result is the one a single
    call gives. Stances that a single call treats specially (a reference ``solver``, a ``mu``
    above ``RAY_MU``, an unreachable wrench component) are solved one by one."""
    stances = [as_stance(s) for s in stances]
    out: list[ExactSection | None] = [None] * len(stances)
    jobs: dict[int, list] = {}  # stance index -> [data, refinement generator, t_final, request]
    for i, st in enumerate(stances):
        scale = length_scale(st)
        length = scale[1]
        _check(tol, solver, length)
        native = solver == "native" and not st.mu.max(initial=0.0) > RAY_MU
        data = exact_data(st, wrench, scale) if native else None
        if data is None or data.unreachable > 1e-12:
            out[i] = exact_section(st, wrench, tol, solver)
            continue
        run = refinement(data, tol / length, WINDOW / length, MAX_WINDOW / length,
                         seed=functools.partial(_seed_points, data, st, wrench))
        jobs[i] = [data, run, _t_final(len(data.B), tol / length), next(run)]
    # each size's stances stacked once (a finished stance's rows stay, unused)
    sizes_of = sorted({len(job[0].B) for job in jobs.values()})
    stacks = {}
    for k in sizes_of:
        members = [i for i, job in jobs.items() if len(job[0].B) == k]
        datas = [jobs[i][0] for i in members]
        stacks[k] = ({i: r for r, i in enumerate(members)},
                     *(np.stack([getattr(d, f) for d in datas]) for f in ("B", "E", "b", "offset")),
                     np.array([jobs[i][2] for i in members]))
    while jobs:
        for k in sizes_of:
            row, B, E, b, off, t = stacks[k]
            group = [i for i in jobs if len(jobs[i][0].B) == k]
            if not group:
                continue
            reqs = [jobs[i][3] for i in group]
            sizes = [len(r[0]) for r in reqs]
            res = kb.support_multi(B, E, b, off, np.repeat(np.array([row[i] for i in group]), sizes),
                                   np.ascontiguousarray(np.vstack([r[0] for r in reqs])),
                                   np.ascontiguousarray(np.vstack([r[1] for r in reqs])),
                                   np.concatenate([r[2] for r in reqs]), t, t)
            ends = np.cumsum(sizes)
            for g, i in enumerate(group):
                part = tuple(x[ends[g] - sizes[g]:ends[g]] for x in res)
                try:
                    jobs[i][3] = jobs[i][1].send(part)
                except StopIteration as stop:
                    data = jobs.pop(i)[0]
                    stats = {"solver": solver, "solves": 0, "newton_steps": 0, "rounds": 0,
                             "length_scale": data.length}
                    out[i] = _finish(data, stop.value, stances[i], wrench, tol, solver, stats)
    return out  # type: ignore[return-value]


def _seed_points(data: ExactData, stance: Stance, wrench: Wrench3 | None) -> np.ndarray:
    """:func:`_inscribed_points` in the scaled units of ``data`` (the refinement's seed)."""
    return data.from_world(_inscribed_points(stance, wrench))


def _inscribed_points(stance: Stance, wrench: Wrench3 | None) -> np.ndarray:
    """Points of the section with inscribed 16-edge cones (inside the exact ones, so their
    balancing forces are exact-cone forces): its vertices, or boundary anchors when it has none."""
    poly = polyhedral_section(stance, edges=16, wrench=wrench)
    if poly.is_empty:
        return np.zeros((0, 2))
    return np.asarray(poly.vertices if len(poly.vertices) else poly.anchors, dtype=float)


def _polyhedral_cut(data: ExactData, run: Refinement, stance: Stance,
                    wrench: Wrench3 | None, force_limits=None) -> tuple[Refinement, int]:
    """``run`` with its outer bound cut by the half-planes of the circumscribed polyhedral
    section (with ``force_limits`` too when given: it contains the exact section with the same
    limits, :mod:`stance3d.exact.limited`), each relaxed by ``POLYHEDRAL_SLACK`` of the
    stance's size and its offset, appended to the supports as certified directions without a
    point; the bound measured again. Unchanged (and 0 cuts) when that section is empty or has no
    half-planes, or when they do not lower the bound."""
    if run.inner is None or not len(run.inner):
        return run, 0  # no certified point: nothing to measure a bound against
    try:
        poly = polyhedral_section(stance, edges=CIRCUMSCRIBED_EDGES, cone="circumscribed",
                                  wrench=wrench, force_limits=force_limits).outer
    except SolverError:
        return run, 0
    if poly.is_empty or not len(poly.normals):
        return run, 0
    N = np.asarray(poly.normals, dtype=float)
    h = (np.asarray(poly.offsets, dtype=float) - N @ data.origin) / data.length
    h = h + POLYHEDRAL_SLACK * (1.0 + np.abs(h) + np.abs(N @ data.origin) / data.length)
    outer = _plane.clip(np.ascontiguousarray(run.outer), np.ascontiguousarray(N), h)
    if len(outer) == 0:
        return run, 0  # rounding between two certificates: keep the support bracket
    bound = float(_plane.distance_scan(np.ascontiguousarray(outer), run.inner)[0].max())
    if not bound < run.bound:
        return run, 0
    n, k = len(N), len(data.B)
    extra = (np.zeros(n, np.int64) + kb.OK, h, np.full((n, 2), np.nan), np.zeros((n, k, 3)),
             np.zeros((n, run.S.Y.shape[1])),  # 4 dual components, or 4 + r with limit rows
             np.full((n, 2), np.nan), np.zeros(n, np.int64))
    S = Supports.join(run.S, extra, N)
    return dataclasses.replace(run, S=S, outer=outer, bound=bound, excess=None), n


def _result(data: ExactData, run: Refinement, tol: float, solver: str, stats: dict) -> ExactSection:
    """The :class:`ExactSection` of a refinement: status, degenerate inner sets and any
    relaxation decided in scaled units, then everything mapped to the world section frame."""
    S, L = run.S, data.length
    has_p = np.isfinite(S.P).all(axis=1)
    forces = _world_forces(data, S.W)
    codes = _mode_codes(data, S.W)  # rows without a point (zero forces) get "" below
    if not has_p.all():
        forces[~has_p] = np.nan
        codes[~has_p] = 3
    modes = _MODE_NAMES[codes]
    rays = _extreme_rays(S.rays[np.isfinite(S.rays[:, 0]) & np.isfinite(S.rays[:, 1])])

    def section(inner, outer, bound, status, converged, S, values):
        return ExactSection(inner, outer, bound * L, tol=tol, directions=S.C, values=values,
                            points=data.to_world(S.P), forces=forces, modes=modes, rays=rays, status=status,
                            converged=converged, frame=data.frame, solver=solver, stats=stats,
                            window=run.half * L)

    if run.empty:
        e = ConvexPolygon.empty()
        return section(e, e, 0.0, "empty", True, S, _world_values(data, S))
    stol = tol / L
    outer, inner, bound = run.outer, run.inner, run.bound
    if not np.isfinite(bound):
        raise SolverError(f"exact cross-section: no certified inner point after {stats['rounds']} rounds "
                          f"({solver}); the section may be empty or degenerate to within rounding")
    # measured by the compiled rounds, which know the half-planes' angular order
    excess = _excess(inner, S) if run.excess is None else run.excess
    if excess > 0.0:
        # ill-conditioned sections (huge or degenerate ones, with duals ~1e8) certify points and
        # half-planes that agree only to |y| x residual: relax the half-planes until every
        # certified point satisfies them, and say so (stats["relaxed"])
        S = dataclasses.replace(S, outer=S.outer + 1.01 * excess)
        stats["relaxed"] = stats.get("relaxed", 0.0) + 1.01 * excess * L
        ok = np.isfinite(S.outer)
        outer = _plane.clip(_plane.box(data.centre, run.half), S.C[ok], S.outer[ok])
        bound = float(_plane.distance_scan(np.ascontiguousarray(outer), inner)[0].max())
    outer = _plane.hull(np.ascontiguousarray(outer))
    status = "unbounded" if len(rays) else _shape(outer, stol)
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
        bound = max(bound, float(_plane.distance_scan(outer, np.ascontiguousarray(inner))[0].max()))
    values = _world_values(data, S)
    outer_poly = _outer_polygon(data, S, values, outer, run.half)
    inner_poly = _ring_polygon(data.to_world(inner))
    return section(inner_poly, outer_poly, bound, status, bound <= stol, S, values)


def _world_forces(data: ExactData, W: np.ndarray) -> np.ndarray:
    """World forces ``(n, k, 3)`` (N) of local forces ``W`` ``(n, k, 3)``: ``J_i^T w_i`` scaled by
    the wrench's size, one small matrix product per contact (an einsum over all is ~5x slower)."""
    F = np.empty(W.shape)
    for i in range(W.shape[1]):
        np.matmul(W[:, i, :], data.J[i], out=F[:, i, :])
    F *= data.scale
    return F


def _world_values(data: ExactData, S: Supports) -> np.ndarray:
    """The certified half-plane values in world units, rounded up: ``c . origin + L h'`` with
    the rounding of that sum (a few ulps of its terms) added, so each stays an upper bound."""
    shift = S.C @ data.origin
    with np.errstate(invalid="ignore"):
        v = shift + data.length * S.outer
        return v + 4.0 * np.finfo(float).eps * (np.abs(shift) + np.abs(v))


def _excess(P: np.ndarray, S: Supports) -> float:
    """Largest amount by which points ``P`` violate the certified half-planes (0 if none)."""
    ok = np.isfinite(S.outer)
    if not len(P) or not ok.any():
        return 0.0
    # P is a convex hull (ccw): its support function per direction, O(n + m log m)
    return max(0.0, float((_plane.support(np.ascontiguousarray(P), np.ascontiguousarray(S.C[ok]))
                           - S.outer[ok]).max()))


def _outer_polygon(data: ExactData, S: Supports, values: np.ndarray, V: np.ndarray,
                   half: float) -> ConvexPolygon:
    """The outer bound in world units with the certified half-planes themselves as its
    half-plane form (``values``: their world offsets; and the window's when clipped), not
    normals recomputed from its vertices, which micro-edges between near-parallel half-planes
    would make inaccurate; vertices from the clipping (ccw hull, scaled units ``V``)."""
    Vw = np.ascontiguousarray(data.to_world(V), dtype=float)
    if len(V) < 3 or not np.all(np.isfinite(Vw)):
        return ConvexPolygon.from_points(Vw)
    # the clipping's micro-edges between near-parallel half-planes can leave a vertex turning
    # back by rounding (~1e-8 rad): the hull V drops it, only ever enlarging this outer bound,
    # and keeps the remaining vertices on their certified lines. Vertices a few ulps apart
    # (whose edge normal would be noise) are merged as from_points merges them (_ring); the
    # polygon's own check below verifies the ring (_hull_polygon's if it refuses it)
    H = _ring(Vw)
    if len(H) < 3:
        return ConvexPolygon.from_points(Vw)
    ok = np.isfinite(S.outer)
    window = _WINDOW_DIRS
    N = np.vstack([S.C[ok], window])  # the window (redundant unless the outer bound reaches it)
    h = np.concatenate([values[ok], window @ data.origin + data.length * (window @ data.centre + half)])
    order = np.argsort(np.arctan2(N[:, 1], N[:, 0]), kind="stable")  # angular order: the polygon
    N, h = N[order], h[order]  # check then runs in O(n + m log m) (stance2d.polygon._numbers)
    frozen = [np.ascontiguousarray(x, dtype=float) for x in (N, h, H, np.zeros((0, 2)), H)]
    for x in frozen:
        x.setflags(write=False)
    try:
        return ConvexPolygon(frozen[0], frozen[1], frozen[2], frozen[3], False, frozen[4])
    except StanceError:
        H = _hull_polygon(Vw).vertices  # the hull from_points would give (rounding-level rings)
        if len(H) < 3:
            return ConvexPolygon.from_points(Vw)
        return ConvexPolygon(frozen[0], frozen[1], _readonly(H), frozen[3], False, _readonly(H))


_WINDOW_DIRS = uniform(4)
_WINDOW_DIRS.setflags(write=False)


def _ring(P: np.ndarray) -> np.ndarray:
    """The ccw convex ring ``P`` ``(n, 2)`` (m; a hull mapped to world units) with consecutive
    vertices within a few ulps of the coordinates merged, as :meth:`ConvexPolygon.from_points`
    merges them (by :func:`stance3d.exact.plane.ring`; ``P`` itself when no two are that close,
    the common case)."""
    same = 8 * np.finfo(float).eps * float(np.abs(P).max())
    d = np.abs(P[1:] - P[:-1])
    if len(P) >= 2 and (((d[:, 0] <= same) & (d[:, 1] <= same)).any() or np.abs(P[0] - P[-1]).max() <= same):
        return _plane.ring(np.ascontiguousarray(P), same)
    return P


def _ring_polygon(P: np.ndarray) -> ConvexPolygon:
    """The polygon of a ccw convex ring ``P`` (m; the inner hull mapped to world units) checked
    by :meth:`ConvexPolygon.from_vertices` after :func:`_ring`; :func:`_hull_polygon` (a hull
    again) if that check refuses it or it has fewer than 3 vertices."""
    P = np.ascontiguousarray(P, dtype=float)
    if len(P) >= 3 and np.all(np.isfinite(P)):
        H = _ring(P)
        if len(H) >= 3:
            try:
                return ConvexPolygon.from_vertices(H)
            except StanceError:
                pass
    return _hull_polygon(P)


def _hull_polygon(P: np.ndarray) -> ConvexPolygon:
    """:meth:`ConvexPolygon.from_points` of ``P`` ``(n, 2)`` (m) by the compiled hull of
    :mod:`stance3d.exact.plane` (the same monotone chain, turn test and merging of points a few
    ulps apart), checked as a ring by :meth:`ConvexPolygon.from_vertices`; ``from_points``
    itself (interpreted, ~2 us per point) only if that check refuses it or the hull is
    degenerate."""
    P = np.ascontiguousarray(P, dtype=float)
    if len(P) >= 3 and np.all(np.isfinite(P)):
        H = _plane.ring(P, 8 * np.finfo(float).eps * float(np.abs(P).max()))
        if len(H) >= 3:
            try:
                return ConvexPolygon.from_vertices(H)
            except StanceError:
                pass
    return ConvexPolygon.from_points(P)


def _shape(V: np.ndarray, tol: float) -> str:
    """"point", "segment" or "polygon" to the tolerance for the ccw outer vertices ``V``: the
    true section lies in the outer set, so one of diameter <= 2 tol is a point, and one whose
    area fits a strip of width 2 tol along its diameter is a segment (one or two contacts,
    Prop. 6.1)."""
    x, y = V[:, 0] - V[0, 0], V[:, 1] - V[0, 1]
    far = int(np.argmax(x * x + y * y))
    fx, fy = x - x[far], y - y[far]
    diameter = math.sqrt(float(np.max(fx * fx + fy * fy)))
    if diameter <= 2.0 * tol:
        return "point"
    # the shoelace sum about V[0] (its wrap-around terms vanish there)
    area = 0.5 * abs(float(np.dot(x[:-1], y[1:]) - np.dot(y[:-1], x[1:]))) if len(V) >= 3 else 0.0
    return "segment" if area <= 2.0 * tol * diameter else "polygon"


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


__all__ = ["MIN_RELATIVE_TOL", "SOLVERS", "ExactSection", "contact_modes", "exact_section", "exact_sections",
           "native_oracle"]
