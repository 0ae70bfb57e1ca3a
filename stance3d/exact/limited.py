"""The exact-cone section with force limits, certified from both sides by the native solver.

With limits ``G f <= h`` (:mod:`stance3d.limits`) the support solves of the exact section carry
a log-barrier term per limit row (:mod:`stance3d.exact.rows`): the dual gains a multiplier
``z_j >= 0`` per row, and a dual point with every cone's ``u_i`` strictly inside its cone and
``z >= 0`` certifies the half-plane ``c . x <= b . y + h . z + c . offset`` (weak duality), while
primal forces in the cones, in equilibrium and within every row (checked after a final
projection, to 1e-12 of their terms) are certified section points. The refinement of
:mod:`stance3d.exact.refine` then brackets the section as for friction alone: ``inner`` the hull
of certified points (with their world forces in ``forces``), ``outer`` the certified
half-planes, ``hausdorff_bound <= tol`` when ``converged``. Only the rows that some certified
point's forces would exceed enter the solves (:func:`active_refine`: coarse rounds from no rows,
then the final one, each checked against every row); ``stats["active_rows"]`` counts them.

Which limit binds: per solved direction the row with the largest multiplier (rows scaled to
unit largest entry, per unit weight) when it exceeds ``BIND_TOL`` -- the support would grow
with that row's bound -- else ``"friction"`` (``stats["row_binding"]``; the multipliers in
metres of support per unit of ``h`` are ``stats["row_multipliers"]`` ``(n, r)``, 0 for rows that
bound nothing); :func:`exact_binding` reads them for any directions (e.g. ``inner``'s edge
normals).

Empty sections: when no forces meet the limits the dual objective runs off to ``-inf`` along
strictly feasible duals, and opposite half-planes below ``-RUNAWAY`` certify the empty set (as
without limits); ``stats["empty_limit"]`` names the row with the largest multiplier in those
runaway duals (the limit the infeasibility certificate leans on most). A row that is zero on the
forces with a negative bound names itself without a solve.

Before solving, the circumscribed polyhedral section with the same limits (``PRECHECK_EDGES``
edges; its cones contain the exact ones, so its section contains the exact one) is computed:
unbounded there means the native solver may meet directions with no strictly feasible dual, and
empty there certifies emptiness should the native half-planes not close (the reason then names
the limit its elastic LP finds must be exceeded most,
:func:`stance3d.polyhedral.limited.blocking`). Unbounded sections
(and ``solver="polyhedral"``) are bracketed instead by the inscribed and circumscribed
polyhedral sections with the same limits (:func:`bracketed_section`): ``S(C_in, G, h) ⊆ S(C, G,
h) ⊆ S(C_out, G, h)``, ``N`` doubling from 16 to ``MAX_EDGES``; that bracket has no forces
(``forces`` NaN, ``modes`` "").
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from stance2d import ConvexPolygon
from stance2d.errors import StanceError

from ..contact import Stance
from ..limits import ZERO_ROW, ForceLimits
from ..polyhedral.section import polyhedral_section
from ..problem import Wrench3, as_wrench3
from . import barrier as kb
from .data import ExactData, exact_data, length_scale
from .refine import Refinement, Supports, refine
from .rows import ROW_TOL, row_support_batch
from .section import MAX_WINDOW, WINDOW, ExactSection, _check, _polyhedral_cut, _result, exact_section

MAX_EDGES = 1024
START_EDGES = 16
PRECHECK_EDGES = 16
# a row's multiplier (unit row, per unit weight, scaled lengths) above which the limit binds: a
# row that does not bind keeps a multiplier of ~2 / (t s_j) on the central path (s_j its slack),
# below 1e-6 at the final t for any slack above 1e-3 of the weight
BIND_TOL = 1e-4
# the gap (scaled units) of the rounds that find which limit rows bind (active_refine)
COARSE_TOL = 1e-3
SOLVERS = ("native", "polyhedral")


def _gap(inner: ConvexPolygon, outer: ConvexPolygon) -> float:
    """How far ``outer`` reaches beyond ``inner`` (``inner ⊆ outer``): their Hausdorff distance."""
    if outer.is_empty:
        return 0.0
    if inner.is_empty or not outer.is_bounded:
        return np.inf
    return float(np.max(np.atleast_1d(inner.distance(outer.vertices))))


def local_rows(data: ExactData,
               limits: ForceLimits) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]:
    """The limits in the local forces of ``data``: ``R`` ``(r, k, 3)``, ``hr`` ``(r,)`` with
    ``sum_i R_ji . w_i <= hr_j`` (``R_ji = J_i G_j,i / size_j``, ``hr_j = h_j / (|F| size_j)``, each
    row scaled to unit largest entry ``size_j``), ``keep`` ``(r,)`` the indices of the rows kept
    (finite bound, non-zero row), their ``size`` and ``blocked``: a row that is zero on the
    cones with a negative bound (it alone empties the section), or -1."""
    k = len(data.J)
    Gk = limits.G.reshape(len(limits.G), k, 3)
    Rl = np.einsum("iax,jix->jia", data.J, Gk)  # (r, k, 3): J_i G_j,i
    hl = limits.h / data.scale
    size = np.abs(Rl).reshape(len(Rl), -1).max(axis=1, initial=0.0)
    ref = np.abs(limits.G).max(axis=1, initial=0.0)
    zero = size <= ZERO_ROW * np.maximum(ref, 1e-300)
    blocked = np.flatnonzero(zero & (hl < 0))
    keep = np.flatnonzero(~zero & np.isfinite(hl))
    R = np.ascontiguousarray(Rl[keep] / size[keep, None, None])
    hr = np.ascontiguousarray(hl[keep] / size[keep])
    return R, hr, keep, size[keep], int(blocked[0]) if len(blocked) else -1


def row_oracle(data: ExactData, R: np.ndarray, hr: np.ndarray, tol: float):
    """Support solves by :func:`stance3d.exact.rows.row_support_batch` to a per-direction gap of
    ``tol / 10`` (scaled units): the central-path gap is ``2 (k + r) / t``."""
    n = 4 + len(R)
    t_final = 20.0 * (len(data.B) + len(R)) / min(tol, 1e-6)

    def oracle(C, Y0, warm):
        if Y0.shape[1] != n:  # the refinement's first call passes unwarmed zeros of the plain dual
            Y0, warm = np.zeros((len(C), n)), np.zeros(len(C), np.bool_)
        return row_support_batch(data.B, data.E, R, data.b, hr, data.offset, np.ascontiguousarray(C),
                                 np.ascontiguousarray(Y0), np.ascontiguousarray(warm), t_final)

    return oracle


def limited_exact_section(stance: Stance, wrench: Wrench3 | None, limits: ForceLimits,
                          tol: float = 1e-6, solver: str | None = None) -> ExactSection:
    """The exact-cone section with ``limits`` to a certified Hausdorff gap ``tol`` (m) (module
    docstring). ``solver``: ``"native"`` (default) or ``"polyhedral"`` (the bracket by polyhedral
    cones; the reference SOCP solvers do not take limits)."""
    solver = "native" if solver is None else solver
    if solver not in SOLVERS:
        raise StanceError(f"cross_section: with force_limits the exact section is solved by "
                          f"{' or '.join(map(repr, SOLVERS))}, not solver={solver!r}")
    if isinstance(tol, bool) or not (isinstance(tol, numbers.Real) and np.isfinite(tol) and tol > 0):
        raise StanceError(f"cross_section: tol must be a positive number of metres, got {tol!r}")
    w = as_wrench3(wrench)
    plain = Stance.from_arrays(stance.positions, stance.normals, stance.mu)  # the exact cones' own edges
    if solver == "polyhedral":
        return bracketed_section(plain, w, limits, tol)
    _, length = length_scale(stance)
    _check(tol, "native", length)
    data = exact_data(stance, w)
    R, hr, keep, size, blocked = local_rows(data, limits)
    stol = tol / length
    stats = {"solver": "native", "solves": 0, "newton_steps": 0, "rounds": 0, "length_scale": length,
             "force_limits": len(keep)}
    k = len(stance)

    def empty(why: dict) -> ExactSection:
        run = Refinement(Supports.none(k), None, None, 0.0, 0, WINDOW / length, 0.0, empty=True)
        return _result(data, run, tol, "native", {**stats, **why})

    if data.unreachable > 1e-12:
        return empty({"empty_certificate": "unreachable wrench component", "empty_limit": "friction",
                      "empty_reason": "no balancing forces even without the limits (friction)"})
    if not len(keep) and blocked < 0:
        return exact_section(stance, w, tol)  # no row bounds anything: the friction-only section itself
    if blocked >= 0:
        name = limits.names[blocked]
        return empty({"empty_certificate": f"{name}: a row no force meets", "empty_limit": name,
                      "empty_reason": f"{name} must exceed its bound by {-limits.h[blocked]:.4g} for any "
                                      "balancing forces to exist"})
    circ = polyhedral_section(plain, PRECHECK_EDGES, "circumscribed", wrench=w, force_limits=limits)
    if not circ.is_empty and not circ.is_bounded:
        return bracketed_section(plain, w, limits, tol)

    def seed() -> np.ndarray:
        # points of the inscribed section with the limits (inside the exact one), computed only
        # when no direction has a certified point yet
        ins = polyhedral_section(plain, PRECHECK_EDGES, "inscribed", wrench=w, force_limits=limits)
        return data.from_world(np.zeros((0, 2)) if ins.is_empty else np.asarray(ins.vertices, dtype=float))

    run, active, work = active_refine(data, R, hr, stol, seed)
    stats.update(solves=len(run.S.C), newton_steps=int(run.S.steps.sum()), rounds=run.rounds,
                 active_rows=len(active), **work)
    if not run.empty and run.bound > stol:
        # as without limits (exact_section): where the support half-planes do not close the
        # bracket, those of the circumscribed polyhedral section with the same limits cut it
        run, cuts = _polyhedral_cut(data, run, plain, w, limits)
        if cuts:
            stats["polyhedral_cuts"] = cuts
    Z = np.zeros((len(run.S.C), len(keep)))
    Z[:, active] = run.S.Y[:, 4:4 + len(active)]
    labels = _labels(Z, keep, limits)
    multipliers = np.zeros((len(run.S.C), len(limits.h)))
    multipliers[:, keep] = Z * (length / (data.scale * size))[None, :]
    multipliers.setflags(write=False)
    stats.update(row_binding=tuple(labels), row_multipliers=multipliers)
    if circ.is_empty and not run.empty:
        # the native half-planes did not close (rounding at a runaway dual): the circumscribed
        # section with the limits, which contains the exact one, certifies the emptiness
        return empty({"empty_certificate": f"the circumscribed polyhedral section with the limits "
                                           f"({PRECHECK_EDGES} edges) is empty",
                      **{key: circ.stats[key] for key in ("empty_limit", "empty_reason")
                         if key in circ.stats}})
    if run.empty:
        stats["empty_certificate"] = "certified half-planes with an empty intersection"
        ran = np.flatnonzero(run.S.status == kb.EMPTY)
        z = np.abs(Z[ran]).max(axis=0) if len(ran) and len(keep) else np.zeros(0)
        if len(z) and z.max() > 0.0:
            name = limits.names[keep[int(np.argmax(z))]]
            stats["empty_limit"] = name
            stats["empty_reason"] = (f"{name}: its multiplier is the largest in the certificate that no "
                                     "balancing forces meet the limits")
        else:
            stats.update(empty_limit="friction",
                         empty_reason="no balancing forces even without the limits (friction)")
    if run.relaxed:
        stats["relaxed"] = run.relaxed * length
    return _result(data, run, tol, "native", stats)


def _violated(R: np.ndarray, hr: np.ndarray, S: Supports) -> np.ndarray:
    """Indices of the rows ``(R, hr)`` that some certified point's forces in ``S`` exceed by more
    than ``ROW_TOL`` of the row's terms (as :func:`stance3d.exact.rows.row_violation`)."""
    ok = np.all(np.isfinite(S.P), axis=1)
    if not ok.any() or not len(R):
        return np.zeros(0, dtype=int)
    W = S.W[ok]
    terms = np.einsum("jia,dia->dj", R, W)
    mag = 1.0 + np.abs(hr)[None, :] + np.einsum("jia,dia->dj", np.abs(R), np.abs(W))
    return np.flatnonzero(((terms - hr[None, :]) / mag > ROW_TOL).any(axis=0))


def active_refine(data: ExactData, R: np.ndarray, hr: np.ndarray, tol: float,
                  seed) -> tuple[Refinement, np.ndarray, dict]:
    """The refinement with only the rows that matter: each row costs a variable and a barrier
    term in every Newton step, and most limit rows never bind (a joint's other sign, joints the
    posture loads lightly). A first round to ``tol`` with no rows is the answer when no certified
    point's forces exceed a row; otherwise rounds at the coarse gap ``COARSE_TOL`` (scaled
    units) add every row that a certified point's forces exceed, until none does; the final
    refinement to ``tol`` is checked the same way and redone with the rows its points exceed;
    rows whose multipliers stay below ``BIND_TOL`` in the last coarse round leave it first.
    Sound with any subset: a dual with ``z_j = 0`` on the rows left out certifies the full
    problem's half-plane (weak duality holds term by term), and every certified point of the
    returned refinement is checked against every row. A coarse round that is not bounded (no
    strictly feasible dual without the missing rows) switches to all rows. Returns the
    refinement, the active row indices (into ``R``; ``run.S.Y[:, 4:]`` are their multipliers)
    and the work of the rounds before the last (``stats``)."""
    active = np.zeros(0, dtype=int)
    work = {"active_rounds": 0, "active_solves": 0}
    coarse = max(tol, COARSE_TOL)
    final = False
    while True:
        # the first round, with no rows, is at the final gap: when no certified point exceeds a
        # row it is the answer (friction-only sections are cheap: often polygons), and a
        # section that stalls without the polyhedral cut is then solved once, not twice
        step = tol if final or not work["active_rounds"] else coarse
        Ra, ha = np.ascontiguousarray(R[active]), np.ascontiguousarray(hr[active])
        run = refine(data, row_oracle(data, Ra, ha, step), step, WINDOW / data.length,
                     MAX_WINDOW / data.length, seed=seed)
        bounded = run.empty or (np.isfinite(run.bound) and np.all(run.S.status != kb.UNDECIDED))
        new = np.setdiff1d(_violated(R, hr, run.S), active) if bounded else np.setdiff1d(np.arange(len(R)),
                                                                                          active)
        if not len(new) and (final or step == tol):
            return run, active, work
        work["active_rounds"] += 1
        work["active_solves"] += len(run.S.C)
        if not len(new):
            # the coarse set is complete: rows whose multiplier stayed below BIND_TOL in every
            # direction bind nowhere at the coarse gap and leave the final solves (the final
            # check puts any back that a certified point then exceeds)
            final = True
            Z = run.S.Y[:, 4:4 + len(active)]
            if len(Z) and not run.empty:
                active = active[np.abs(Z).max(axis=0) > BIND_TOL]
        active = np.union1d(active, new)


def _labels(Z: np.ndarray, keep: np.ndarray, limits: ForceLimits) -> list[str]:
    """Per solved direction the name of the row with the largest multiplier above ``BIND_TOL``,
    else ``"friction"`` (also for directions without a dual point, whose multipliers are zero:
    :func:`exact_binding` reads only directions with a certified point)."""
    if not len(keep):
        return ["friction"] * len(Z)
    j = np.argmax(Z, axis=1)
    top = Z[np.arange(len(Z)), j]
    return [limits.names[keep[a]] if z > BIND_TOL else "friction" for a, z in zip(j, top, strict=True)]


def exact_binding(section: ExactSection, directions: object) -> list[str]:
    """Which limit binds where ``section`` (from :func:`limited_exact_section` by the native
    solver) reaches farthest in each of ``directions`` ``(n, 2)``: the label of the solved
    direction nearest in angle that has a certified point (its largest row multiplier, module
    docstring), or ``"unknown"`` when the section has none."""
    D = np.atleast_2d(np.asarray(directions, dtype=float))
    if D.ndim != 2 or D.shape[1] != 2 or not np.all(np.isfinite(D)):
        raise StanceError(f"exact_binding: directions must be finite and have shape (n, 2), got {D.shape}")
    labels = section.stats.get("row_binding")
    if labels is None:
        raise StanceError("exact_binding: the section has no row multipliers (solved with force_limits by "
                          "the native solver?)")
    ok = np.all(np.isfinite(section.points), axis=1) & (np.arange(len(section.directions)) < len(labels))
    if not ok.any():
        return ["unknown"] * len(D)
    C = section.directions[ok]
    lab = [labels[i] for i in np.flatnonzero(ok)]
    cos = (D / np.maximum(np.linalg.norm(D, axis=1), 1e-300)[:, None]) @ C.T
    return [lab[int(i)] for i in np.argmax(cos, axis=1)]


def bracketed_section(plain: Stance, w: Wrench3, limits: ForceLimits, tol: float) -> ExactSection:
    """The section with ``limits`` bracketed by the inscribed and circumscribed polyhedral
    sections with the same limits, ``N`` edges doubling from 16 until their Hausdorff distance is
    at most ``tol`` or ``N`` reaches ``MAX_EDGES`` (then ``converged`` is False and
    ``hausdorff_bound`` the gap reached; it shrinks as ``O(1 / N^2)``); an unbounded outer
    section stops at once (``hausdorff_bound`` inf, status "unbounded"). ``forces`` NaN,
    ``modes`` ""."""
    edges = START_EDGES
    while True:
        inner = polyhedral_section(plain, edges, "inscribed", wrench=w, force_limits=limits)
        outer = polyhedral_section(plain, edges, "circumscribed", wrench=w, force_limits=limits)
        bound = _gap(inner, outer)
        if bound <= tol or edges >= MAX_EDGES or not outer.is_bounded:
            break  # an unbounded bracket is reported as such (more edges would not bound it)
        edges *= 2
    status = outer.status
    dirs = np.asarray(outer.normals, float).reshape(-1, 2)
    vals = np.asarray(outer.offsets, float).reshape(-1)
    pts = np.full((len(dirs), 2), np.nan)
    if not inner.is_empty and len(inner.vertices):
        pts = inner.vertices[np.argmax(dirs @ inner.vertices.T, axis=1)] if len(dirs) else pts
    k = len(plain)
    stats = {"solver": "polyhedral bracket", "edges": edges,
             "force_limits": inner.stats.get("force_limits", 0), "solves": 0,
             "rounds": int(math.log2(edges // START_EDGES)) + 1}
    for key in ("empty_reason", "empty_limit"):
        if key in outer.stats:
            stats[key] = outer.stats[key]
    return ExactSection(inner=inner, outer=outer, hausdorff_bound=bound, tol=float(tol), directions=dirs,
                        values=vals, points=pts, forces=np.full((len(dirs), k, 3), np.nan),
                        modes=np.full((len(dirs), k), "", dtype=object), rays=np.asarray(outer.rays, float),
                        status=status, converged=bool(bound <= tol), frame=outer.frame,
                        solver="polyhedral bracket", window=WINDOW, stats=stats)


__all__ = ["BIND_TOL", "bracketed_section", "exact_binding", "limited_exact_section", "local_rows",
           "row_oracle"]
