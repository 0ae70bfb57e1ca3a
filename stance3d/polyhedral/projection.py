"""The cross-section by Bretl & Lall's iterative projection: one LP per support direction.

The section ``S = {L lam + offset : lam >= 0, A lam = b}`` has the support function ``h(c) =
max c . y``, one LP (HiGHS) per direction ``c``. Every optimum ``y(c)`` is a point of ``S`` and
every value gives a supporting half-plane ``c . y <= h(c)``, so after a set of directions

    inner = conv{y(c_i)} (+ the recession cone)  ⊆  S  ⊆  outer = ∩ {c_i . y <= h(c_i)}.

Between two consecutive directions the outer set has one vertex over the inner edge
``[y_i, y_{i+1}]``; its distance to that edge bounds the Hausdorff distance of ``inner`` and
``outer`` there. The pair with the largest such gap is refined by the LP in the edge's outward
normal, until every gap is at most ``tol``: the returned ``gap`` is that certified bound, and the
true section is within ``gap`` of the returned polygon (it lies between the two).

Each LP optimum is recomputed from its support (a vertex of ``{lam >= 0 : A lam = b}`` has at
most four non-zero weights) by a direct solve, as in :func:`stance2d.lp.polish`, so the
points and support values are exact to rounding rather than to HiGHS' tolerances.

Unbounded sections: the recession cone ``K`` of ``S`` is the cone over the bounded polygon
``Q = {L d : A d = 0, d >= 0, sum d = 1}``. Its extreme rays are found by gift wrapping with
LPs over ``Q`` (each step lands on a vertex of ``Q``, so the rays are exact); the LP for ``h(c)``
is bounded exactly for ``c`` in the polar cone ``K°``, and the loop above runs over the sector of
directions ``K°``, its two ends giving the unbounded edges. When ``K`` is not pointed the section
is a half-plane, a strip (``K`` a line) or the plane, given by at most two LPs.

Returned polygon: the *outer* one, ``∩ {c_i . y <= h(c_i)}``, which contains ``S`` and is
within ``gap`` of it. Its normals are the query directions themselves, exact; a polygon built
from the inner points would take its edge normals from differences of nearby vertices, which
are noise for an edge of 1e-12 m and can then cut the polygon far from that edge.
"""

from __future__ import annotations

import numpy as np

from stance2d import ConvexPolygon
from stance2d.errors import SolverError, StanceError
from stance2d.lp import polish, solve

from ..problem import Projection

MAX_LPS = 5000
TWO_PI = 2.0 * np.pi
ANGLE_TOL = 1e-12  # rad: rays closer than this to half a turn apart count as opposite
REL_FLOOR = 1e-12  # far from the origin the loop stops at this gap relative to the coordinates
# a recession ray's gain across a line (per unit weight, relative to the scale) between these is
# neither clearly the rounding of a line (<= 1e-9, the rule) nor clearly a ray: HiGHS's optima of
# that LP differed by a factor 3.6 (3.9e-10 and 1.4e-9 for one direction of 0.1 mm contacts 1 km
# out), so the shadow and the projection raise (that spread on each side of the rule, empirical)
AMBIGUOUS = (1e-9 / 3, 3e-9)


class _Solver:
    """LPs over ``{x >= 0 : E x = e}`` mapped by ``M``, counting solves."""

    def __init__(self, P: Projection):
        self.P = P
        self.solves = 0
        m = P.A.shape[1]
        self.scale = max(P.scale, float(np.abs(P.L).max(initial=0.0)))
        self.section = (np.asarray(P.A, float), np.asarray(P.b, float), np.asarray(P.L, float))
        self.rays = (np.vstack([P.A, np.ones((1, m))]), np.append(np.zeros(len(P.b)), 1.0),
                     np.asarray(P.L, float))

    def support(self, which: tuple, c: np.ndarray) -> tuple[str, np.ndarray | None, float]:
        """``(status, point, value)`` of ``max c . (M x)``: status ``"optimal"``, ``"empty"`` or
        ``"unbounded"``; the point ``M x`` and value are polished."""
        E, e, M = which
        cost = c @ M
        self.solves += 1
        if self.solves > MAX_LPS:
            raise SolverError(f"more than {MAX_LPS} LPs without reaching the tolerance",
                              "iteration limit", "projection")
        res = solve(-cost, E, e)
        if res.status == 2 and res.message and "unbounded" in res.message.lower():
            probe = solve(np.zeros_like(cost), E, e)
            self.solves += 1
            if probe.status == 0:
                return "unbounded", None, np.inf
        if res.status == 2:
            return "empty", None, -np.inf
        if res.status == 3:
            return "unbounded", None, np.inf
        if res.status != 0:
            raise SolverError(f"projection: {res.message}", res.status, "HiGHS")
        x = polish(E, e, cost, res.x)
        y = M @ x
        return "optimal", y, float(c @ y)


def _outer(angles: list[float], values: list[float], offset: np.ndarray, points: list[np.ndarray],
           rays: tuple[np.ndarray, ...] = ()) -> ConvexPolygon:
    """The outer polygon ``∩ {c(phi_i) . z <= h_i + c(phi_i) . offset}`` (see
    :func:`halfplanes_polygon`)."""
    normals = np.array([_unit(a) for a in angles])
    ray_ends = np.array(rays, float).reshape(-1, 2)
    return halfplanes_polygon(normals, np.array(values), np.array(points), ray_ends, offset)


def halfplanes_polygon(normals: np.ndarray, offsets: np.ndarray, points: np.ndarray, rays: np.ndarray,
                       offset: np.ndarray) -> ConvexPolygon:
    """``{z : normals . (z - offset) <= offsets}`` of a section whose points ``(k, 2)`` (support
    points, at least its vertices when it has any) and recession rays ``(0 | 2, 2)`` (its cone's
    two ends) were found, intersected in coordinates centred on the point nearest the stance
    (when the cone is pointed) and moved last.

    Centred: the intersection's tolerance is relative to the offsets, and a ray section's two
    nearly opposite lines through a point 0.5 m from the stance's centre have offsets of 1e-12
    that disagree by their angle times that distance, which it took for a gap (empty).

    Two rays within 1e-9 rad of each other are one ray (the rounding of collinear contacts'
    coordinates: 1e-12 rad for a 0.1 mm stance 1 m from the origin, solved in units of its
    size), as in :func:`_wide`: every normal within 1e-9 of perpendicular to it is made exactly
    perpendicular, turned about a point of its line, so that the lines of a ray or
    half-strip are exactly parallel instead of a wedge 1e-12 rad wide or a gap."""
    N, c = np.array(normals, float).reshape(-1, 2), np.array(offsets, float).reshape(-1)
    # a pointed cone's apex region (the point nearest the stance); otherwise the stance's centre
    # itself: the LPs of a line's normals return any point of it, far along it, and the
    # intersection anchors a line where the centre projects onto it
    pointed = len(rays) == 2 and len(points)
    centre = points[np.argmin(np.abs(points).max(axis=1))] if pointed else np.zeros(2)
    c = c - N @ centre
    if pointed:
        u = rays / np.linalg.norm(rays, axis=1)[:, None]
        cross, dot = u[0, 0] * u[1, 1] - u[0, 1] * u[1, 0], float(u[0] @ u[1])
        if dot > 0 and abs(cross) <= 1e-9:
            rho = (u[0] + u[1]) / np.linalg.norm(u[0] + u[1])
            n = np.array([-rho[1], rho[0]])
            q = points - centre
            for i in np.flatnonzero(np.abs(N @ rho) <= 1e-9):
                # turned about the point of its line nearest the section's foot (the points
                # lowest along the ray): points found far along the ray (the projection's LPs
                # return any point of the unbounded edge) lie off it by the rounding's angle
                on = np.abs(q @ N[i] - c[i]) <= 1e-9 * max(1.0, float(np.abs(q).max()))
                pin = q[on][np.argmin(q[on] @ rho)] if np.any(on) else q[np.argmin(q @ rho)]
                m = np.sign(N[i] @ n) * n
                c[i] = c[i] + (m - N[i]) @ pin
                N[i] = m
    if len(N) == 2:  # a line's two sides, found by separate LPs (as in _wide)
        N, c = line_halfplanes(N, c, max(1.0, float(np.abs(points - centre).max(initial=0.0))))
    return ConvexPolygon.from_halfplanes(N, c).translated(centre + offset)


def _unit(theta: float) -> np.ndarray:
    return np.array([np.cos(theta), np.sin(theta)])


def _angle(v: np.ndarray) -> float:
    return float(np.arctan2(v[1], v[0]))


def _pair_gap(phi0: float, p0: np.ndarray, phi1: float, p1: np.ndarray) -> tuple[float, float]:
    """Distance from the outer vertex (lines ``c(phi0) . y = c(phi0) . p0`` and ``c(phi1) . y =
    c(phi1) . p1``, ``0 < phi1 - phi0 < pi``) to the segment ``[p0, p1]``, and the angle of the
    segment's outward normal (the next direction to query).

    With ``alpha``, ``beta`` the angles between the edge normal and the two directions, the
    triangle over the edge has sides ``|e| sin(beta) / sin(alpha + beta)`` (at ``p0``) and
    ``|e| sin(alpha) / sin(alpha + beta)`` and height ``|e| sin(alpha) sin(beta) /
    sin(alpha + beta)``: no line intersection, so nearly parallel directions are harmless.
    """
    edge = p1 - p0
    length = float(np.hypot(edge[0], edge[1]))
    mid = phi0 + 0.5 * (phi1 - phi0)
    if length == 0.0:
        return 0.0, mid
    psi = _angle(np.array([edge[1], -edge[0]]))  # outward normal of a counter-clockwise edge
    psi = phi0 + np.mod(psi - phi0 + np.pi / 2, TWO_PI) - np.pi / 2  # nearest to the pair's range
    alpha = min(max(psi - phi0, 0.0), phi1 - phi0)
    beta = phi1 - phi0 - alpha
    if alpha == 0.0 or beta == 0.0:
        return 0.0, mid
    s = np.sin(alpha + beta)
    if alpha > np.pi / 2:
        gap = length * np.sin(beta) / s
    elif beta > np.pi / 2:
        gap = length * np.sin(alpha) / s
    else:
        gap = length * np.sin(alpha) * np.sin(beta) / s
    return float(gap), float(psi)


def _refine(solver: _Solver, phis: list[float], closed: bool, tol: float) -> tuple[list, list, list, float]:
    """Bretl & Lall's loop over the directions ``phis`` (increasing; ``closed``: the full turn).

    Returns the directions, points and support values (sorted by angle) and the certified gap.
    """
    angles, points, values = [], [], []
    for phi in phis:
        status, y, val = solver.support(solver.section, _unit(phi))
        if status != "optimal":
            raise SolverError(f"the LP at {phi:.6f} rad is {status}, but the recession "
                              "cone says it is bounded", status, "projection")
        angles.append(phi)
        points.append(y)
        values.append(val)
    gaps: list[tuple[float, float, float]] = []

    def pair(i: int) -> tuple[float, float, float]:
        """(gap, next direction, the gap's target: tol, or rounding level far from the origin)."""
        j = (i + 1) % len(angles)
        a1 = angles[j] + (TWO_PI if j == 0 else 0.0)
        target = max(tol, REL_FLOOR * float(max(np.abs(points[i]).max(), np.abs(points[j]).max())))
        return (*_pair_gap(angles[i], points[i], a1, points[j]), target)

    npairs = len(angles) if closed else len(angles) - 1
    gaps = [pair(i) for i in range(npairs)]
    while gaps:
        i = int(np.argmax([g - t for g, _, t in gaps]))
        if gaps[i][0] <= gaps[i][2]:
            break
        psi = gaps[i][1]
        status, y, val = solver.support(solver.section, _unit(psi))
        if status != "optimal":
            raise SolverError(f"the LP at {psi:.6f} rad is {status} inside the bounded "
                              "sector", status, "projection")
        if closed and i == len(angles) - 1 and psi >= TWO_PI:
            # the pair that wraps around: a direction past 2 pi goes to the front
            angles.insert(0, psi - TWO_PI)
            points.insert(0, y)
            values.insert(0, val)
            gaps.insert(0, pair(0))
            gaps[-1] = pair(len(angles) - 1)
            continue
        angles.insert(i + 1, psi)
        points.insert(i + 1, y)
        values.insert(i + 1, val)
        gaps[i] = pair(i)
        gaps.insert(i + 1, pair(i + 1))
    gap = max((g for g, _, _ in gaps), default=0.0)
    return angles, points, values, gap


def _recession(solver: _Solver) -> tuple[str, list[np.ndarray]]:
    """The recession cone ``K`` of the section: ``("zero", [])``, ``("pointed", [r_cw, r_ccw])``
    (a ray when both are equal) or ``("wide", rays)`` (not pointed: rays found so far)."""
    zero = 1e-12 * solver.scale
    status, _, _ = solver.support(solver.rays, np.zeros(2))
    if status == "empty":
        return "zero", []
    best, r0 = zero, None
    for d in ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)):
        _, q, val = solver.support(solver.rays, np.array(d))
        if val > best:
            best, r0 = val, q
    if r0 is None:
        return "zero", []
    found = [r0]
    ends = []
    span = 0.0
    for turn in (1.0, -1.0):  # counter-clockwise, then clockwise
        r = r0
        while True:
            c = turn * np.array([-r[1], r[0]]) / np.hypot(r[0], r[1])
            _, q, val = solver.support(solver.rays, c)
            if val <= zero:
                break
            step = float(np.mod(turn * (_angle(q) - _angle(r)), TWO_PI))
            span += step
            found.append(q)
            r = q
            if span >= np.pi - ANGLE_TOL:
                return "wide", found
        ends.append(r)
    r_ccw, r_cw = ends
    # the wraps leave Q inside the wedge, except (for a wedge of zero width) its opposite ray
    w = r_ccw / np.linalg.norm(r_ccw) + r_cw / np.linalg.norm(r_cw)
    if np.linalg.norm(w) > 0:
        _, q, val = solver.support(solver.rays, -w / np.linalg.norm(w))
        if val > zero:
            found.append(q)
            return "wide", found
    return "pointed", [r_cw, r_ccw]


def _wide(solver: _Solver, rays: list[np.ndarray], offset: np.ndarray) -> tuple[ConvexPolygon, dict]:
    """A section whose recession cone is not pointed: the plane, a half-plane or a strip. Its
    normals are perpendicular to the extreme found ray (after the largest angular gap)."""
    ang = np.sort(np.mod([_angle(r) for r in rays], TWO_PI))
    gaps = np.diff(np.append(ang, ang[0] + TWO_PI))
    start = ang[(int(np.argmax(gaps)) + 1) % len(ang)]
    zero = 1e-12 * solver.scale
    normals, offsets, points = [], [], []
    for theta in (start - np.pi / 2, start + np.pi / 2):
        u = _unit(theta)
        _, q, val = solver.support(solver.rays, u)
        # unbounded along u, unless the ray is within 1e-9 of perpendicular to it: a strip or
        # line along r is unbounded in every direction not exactly perpendicular to r, and u is
        # perpendicular only to the rounding of the rays' angles (a 1 cm stance 1 km away: 1e-13
        # rad), which would make the line a half-plane (shadow._across_line does the same);
        # nor when the best ray gains at most 1e-9 of the scale along u (per unit weight, as
        # shadow._unbounded_ray): a ray 3e-11 long in a unit problem (0.1 mm contacts 1e6 m
        # out, moved back) is the rounding of the line's, whatever its direction
        gain = val / max(float(np.linalg.norm(q)), solver.scale)
        if AMBIGUOUS[0] < gain < AMBIGUOUS[1]:
            raise SolverError(f"the section's recession rays gain {gain:.1e} of its scale across a line, "
                              "within a factor 3 of the 1e-9 rule that tells a line from a half-plane, "
                              "where HiGHS's tolerances decide: ill-conditioned (contacts collinear only to "
                              "about 1e-9 of their size?)", "ill-conditioned", "projection")
        if val > zero and gain > 1e-9:
            continue
        status, y, h = solver.support(solver.section, u)
        if status == "unbounded":
            y = across_support(*solver.section, _unit(start), u)
            solver.solves += 3
            status, h = ("unbounded", np.inf) if y is None else ("optimal", float(u @ y))
        if status == "unbounded":
            tilt = val / np.linalg.norm(q)
            raise SolverError(f"the section's recession cone is a line to {tilt:.1e} "
                              "rad but its LP across that line is unbounded: ill-conditioned (contacts "
                              "collinear only to rounding?)", "ill-conditioned", "projection")
        if status == "optimal":
            normals.append(u)
            offsets.append(h + u @ offset)
            points.append(y + offset)
    if not normals:
        return ConvexPolygon.plane(), {"recession": "plane", "directions": 0}
    kind = "half-plane" if len(normals) == 1 else "line"
    size = max([1.0] + [float(np.abs(y).max()) for y in points])
    N, c = line_halfplanes(np.array(normals), np.array(offsets), size)
    return ConvexPolygon.from_halfplanes(N, c), {"recession": kind, "directions": len(normals)}


def line_halfplanes(normals: np.ndarray, offsets: np.ndarray, size: float) -> tuple[np.ndarray, np.ndarray]:
    """The two half-planes ``normals . y <= offsets`` ``(2, 2)``, ``(2,)`` found across a
    recession line (opposite normals to rounding) as one exact line when their offsets
    overlap, or leave a strip between them, of at most 1e-12 of ``size`` (the points'
    magnitude, at least 1): then the second normal is exactly minus the first and the offsets
    are exactly opposite (their mean line), which stay so when the line is moved.

    The two supports come from separate LPs, whose optima (any point of the line, HiGHS's
    polished far along it) lie on it only to rounding: a 1 m line section gave offsets
    overlapping by 3.7e-13 m, an empty strip within the intersection's tolerance, which
    scaled by 1000 is beyond it; a 1e6 m stance's line, a strip 1.9e-16 wide in units of its
    size, overlapped by 7.5e-11 m once moved back to the world (its normals opposite only to
    rounding), beyond the intersection's tolerance of its 1e-10 m offsets. A wider overlap or
    strip is left as it is (the intersection finds the former empty)."""
    N, c = np.array(normals, float), np.array(offsets, float)
    if len(N) != 2 or float(N[0] @ N[1]) > -1.0 + 1e-12:
        return N, c
    if abs(c[0] + c[1]) > 1e-12 * max(1.0, size):
        return N, c
    mid = 0.5 * (c[0] - c[1])
    return np.array([N[0], -N[0]]), np.array([mid, -mid])


def across_support(A: np.ndarray, b: np.ndarray, L: np.ndarray, r: np.ndarray,
                   u: np.ndarray) -> np.ndarray | None:
    """A point (``(2,)``, before the offset) maximising ``u . y`` over the section ``{L lam :
    lam >= 0, A lam = b}`` of a strip or line along ``r`` (unit, perpendicular to ``u``), whose
    LP in ``u`` HiGHS found unbounded although its rays are within 1e-9 rad of perpendicular
    to ``u`` (a recession ray 1e-13 along ``u``: 0.1 mm contacts 1 km away); ``None`` if the
    section is empty or the LPs fail.

    The LP is solved on the section's cut by the line through one of its points across ``r``
    (one row more: bounded for a strip or a line). When even that is unbounded, the rays are
    nearly opposite and both lean 1e-10 rad towards ``u`` (contacts collinear only to the
    rounding of their coordinates), so that together they span ``u``: each unit of weight is
    then charged 1e-9 of the problem's scale, the 1e-9 rule of the rays' test as a cost, which
    moves the optimum by at most that per unit of force (forces are normalised to ``|f| = 1``)
    and leaves only the rays leaning more than 1e-9 unbounded. The optimum is polished on its
    support."""
    start = solve(np.zeros(A.shape[1]), A, b)
    if start.status != 0:
        return None
    E, e = np.vstack([A, r @ L]), np.append(b, r @ (L @ start.x))
    cost = u @ L
    res = solve(-cost, E, e)
    if res.status == 3 or (res.status == 2 and "unbounded" in (res.message or "").lower()):
        charge = 1e-9 * max(1.0, float(np.abs(L).max(initial=0.0)))
        res = solve(charge - cost, E, e)
    if res.status != 0:
        return None
    return L @ polish(E, e, cost, res.x)


def bretl_projection(P: Projection, tol: float = 1e-9) -> tuple[ConvexPolygon, float, dict]:
    """The section of ``P`` to a certified Hausdorff tolerance ``tol`` (m), by LPs (module
    docstring). Returns ``(polygon, gap, stats)``: the outer polygon (offset included, it
    contains the section), the certified gap (m) between it and the inner one, and
    ``stats`` with ``lp_solves``, ``directions`` and ``recession`` (the recession cone's kind:
    ``"zero"``, ``"ray"``, ``"wedge"``, ``"half-plane"``, ``"line"`` or ``"plane"``).

    Where vertices lie more than ``tol / 1e-12`` metres from the origin, rounding makes ``tol``
    unreachable there and the loop stops at 1e-12 relative to the coordinates; the returned gap
    is always what was certified."""
    if not (isinstance(tol, float | int) and not isinstance(tol, bool) and np.isfinite(tol) and tol > 0):
        raise StanceError(f"projection: tol must be a positive number of metres, got {tol!r}")
    poly, gap, stats = _centred(P, float(tol))
    # built in coordinates centred on the stance and moved to the world last: half-planes offset
    # by 1e20 m would lose every digit of a small section in the intersection
    return poly.translated(np.asarray(P.offset, float)), gap, stats


def _centred(P: Projection, tol: float) -> tuple[ConvexPolygon, float, dict]:
    """:func:`bretl_projection` in coordinates centred on the stance (``P.offset`` left out)."""
    solver = _Solver(P)
    tol = max(tol, 64 * np.finfo(float).eps * solver.scale)
    offset = np.zeros(2)
    status, _, _ = solver.support(solver.section, np.zeros(2))
    if status == "empty":
        return ConvexPolygon.empty(), 0.0, {"lp_solves": solver.solves, "directions": 0,
                                            "recession": "zero"}
    kind, rays = _recession(solver)
    if kind == "wide":
        poly, stats = _wide(solver, rays, offset)
        stats["lp_solves"] = solver.solves
        return poly, 0.0, stats
    if kind == "zero":
        phis = [0.0, np.pi / 2, np.pi, 1.5 * np.pi]
        angles, points, values, gap = _refine(solver, phis, True, tol)
        stats = {"lp_solves": solver.solves, "directions": len(angles), "recession": "zero"}
        return _outer(angles, values, offset, points), gap, stats
    r_cw, r_ccw = rays
    lo = _angle(r_ccw) + np.pi / 2
    hi = lo + np.mod(_angle(r_cw) - np.pi / 2 - lo, TWO_PI)  # pi minus the wedge's opening
    pieces = max(2, int(np.ceil((hi - lo) / (np.pi / 2) - 1e-9)))
    phis = list(lo + (hi - lo) * np.arange(pieces + 1) / pieces)
    angles, points, values, gap = _refine(solver, phis, False, tol)
    poly = _outer(angles, values, offset, points, (r_cw, r_ccw))
    same = np.allclose(r_cw / np.linalg.norm(r_cw), r_ccw / np.linalg.norm(r_ccw), atol=1e-12)
    return poly, gap, {"lp_solves": solver.solves, "directions": len(angles),
                       "recession": "ray" if same else "wedge"}
