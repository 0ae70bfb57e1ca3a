"""The cross-section of the equilibrium prism with polyhedral friction cones (section 6).

:func:`polyhedral_section` returns a :class:`CrossSection` (which holds a
:class:`stance2d.ConvexPolygon` in the section frame of :mod:`stance3d.problem`, under gravity
world ``(x, y)``, and answers its methods), computed by one of

* ``"shadow"`` (default): the exact projection by the parametric simplex of
  :mod:`stance3d.polyhedral.shadow`, certified basis by basis;
* ``"vertex-enumeration"``: double description (cdd) of the 6D contact wrench cone, cut by the
  equilibrium plane (:mod:`stance3d.polyhedral.vertex`);
* ``"projection"``: Bretl & Lall's iterative inner/outer projection with LPs, to a certified
  Hausdorff tolerance (:mod:`stance3d.polyhedral.projection`).

:func:`polyhedral_sections` solves many stances in one compiled batch. The shadow method's
common case (a bounded, certified section of a stance of ordinary size) runs from the stance's
arrays to the checked polygon in one compiled call, alone or for a batch
(:mod:`stance3d.polyhedral.pipeline`, the same arithmetic and bits as the general path, which
takes every other case).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from stance2d import ConvexPolygon
from stance2d.errors import SolverError, StanceError
from stance2d.frozen import Value, readonly, readonly_mapping
from stance2d.jit import kernel
from stance2d.units import is_ordinary, length_unit
from stance2d.validate import points as as_points
from stance2d.validate import scalar

from ..contact import Stance, cone_parameters
from ..limits import ForceLimits, as_limits, lifted
from ..problem import (
    Projection,
    Wrench3,
    _rows_wrenches,
    as_stance,
    as_wrench3,
    projection,
    unit_generators,
)
from .limited import blocking, vertex_enumeration_limited
from .projection import bretl_projection, halfplanes_polygon
from .shadow import Shadow, shadow
from .vertex import vertex_enumeration

METHODS = ("shadow", "vertex-enumeration", "projection")


# The polygon's public API, delegated explicitly by CrossSection (attributes, then methods).
POLYGON_ATTRIBUTES = ("normals", "offsets", "vertices", "rays", "anchors", "is_empty", "is_bounded",
                      "dimension", "area", "centroid", "status")
POLYGON_METHODS = ("contains", "support", "max_height", "distance", "hausdorff", "intersection",
                   "translated", "transformed")


@dataclass(frozen=True, repr=False, eq=False)
class CrossSection(Value):
    """A cross-section: its ``polygon`` (a :class:`stance2d.ConvexPolygon` in the section
    frame), plus how it was obtained.

    ``frame`` rows ``(u1, u2, a)``: section coordinates ``(s, t)`` are the world point
    ``s u1 + t u2`` (plus any multiple of ``a``, the up direction ``-f / |f|``). ``method``,
    ``edges``, ``cone``; ``pivots`` (shadow) or ``lp_solves`` (projection) in ``stats`` (a
    read-only mapping); ``certificate`` the worst primal/dual violation (shadow) or the certified
    Hausdorff gap (projection), in the units of the problem (forces normalised to ``|f| = 1``,
    metres).

    The polygon's public API is the section's own: ``vertices``, ``normals``, ``offsets``,
    ``rays``, ``anchors``, ``is_empty``, ``is_bounded``, ``dimension``, ``area``, ``centroid``,
    ``status``, ``contains``, ``support``, ``max_height``, ``distance``, ``hausdorff``,
    ``intersection``, ``translated``, ``transformed`` all go to :attr:`polygon` (the last four
    return plain polygons). As a :class:`stance3d.Region`, ``inner`` and ``outer`` are the
    section itself and ``hausdorff_bound`` is 0 for the exact methods (shadow, vertex
    enumeration) and the certified gap for projection, whose polygon is the outer
    approximation: it contains the true section, within that gap.

    Equality is by value (:mod:`stance2d.frozen`): polygon, frame, method, edges and cone;
    ``certificate`` and ``stats`` (how it was obtained) are not compared.
    """

    polygon: ConvexPolygon
    frame: np.ndarray = field(default_factory=lambda: np.eye(3))
    method: str = "shadow"
    edges: int = 8
    cone: str = "inscribed"
    certificate: float = field(default=0.0, compare=False)
    stats: Mapping = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.polygon, ConvexPolygon):
            raise StanceError(f"CrossSection: polygon must be a stance2d.ConvexPolygon, got "
                              f"{type(self.polygon).__name__}")
        frame = readonly(self.frame)
        if frame.shape != (3, 3):
            raise StanceError(f"CrossSection: frame must have shape (3, 3), got {frame.shape}")
        object.__setattr__(self, "frame", frame)
        object.__setattr__(self, "stats", readonly_mapping(self.stats))

    @property
    def inner(self) -> CrossSection:
        """The region itself: polyhedral sections are exact (projection: to ``hausdorff_bound``)."""
        return self

    @property
    def outer(self) -> CrossSection:
        """The region itself (see :attr:`inner`)."""
        return self

    @property
    def hausdorff_bound(self) -> float:
        """0 for the exact methods, the certified gap (m) for ``method="projection"``."""
        return float(self.certificate) if self.method == "projection" else 0.0

    def to_world(self, points: object, height: float = 0.0) -> np.ndarray:
        """Section points ``(n, 2)`` as world points ``(n, 3)``, ``height`` metres along ``a``."""
        p, _ = as_points(points, 2)
        height = scalar(height, "height", "to_world")
        return p[:, :1] * self.frame[0] + p[:, 1:2] * self.frame[1] + height * self.frame[2]

    def from_world(self, points: object) -> np.ndarray:
        """World points ``(n, 3)`` (e.g. CoM positions) in section coordinates ``(n, 2)``."""
        p, _ = as_points(points, 3)
        return p @ self.frame[:2].T

    def __repr__(self) -> str:
        base = repr(self.polygon)
        return f"CrossSection[{self.method}, {self.status}]({base[base.index('(') + 1:]}"


def _attribute(name: str) -> property:
    def get(self: CrossSection):
        return getattr(self.polygon, name)

    doc = getattr(getattr(ConvexPolygon, name, None), "__doc__", None) or ""  # fields have none
    return property(get, doc=f"``polygon.{name}``. {doc}".strip())


def _method(name: str):
    target = getattr(ConvexPolygon, name)

    @functools.wraps(target)
    def call(self: CrossSection, *args, **kwargs):
        return target(self.polygon, *args, **kwargs)

    return call


for _name in POLYGON_ATTRIBUTES:
    setattr(CrossSection, _name, _attribute(_name))
for _name in POLYGON_METHODS:
    setattr(CrossSection, _name, _method(_name))
del _name


def _wrap(poly: ConvexPolygon, frame, method, edges, cone, certificate, stats) -> CrossSection:
    return CrossSection(poly, frame, method, edges, cone, float(certificate), stats)


_NO_RAYS = np.zeros((0, 2))
_NO_RAYS.setflags(write=False)


@kernel()
def _corners(V, lo, hi, keep, idx):
    """The corners of the counter-clockwise vertex list ``V[lo:hi]``, as indices into ``V`` in
    ``idx[:k]`` (``k`` returned): vertices closer than 1e-9 of the set's size are merged, and
    vertices within 1e-9 of the set's size of the line through their neighbours (or on its
    outer side: turning clockwise) are dropped one at a time (flattest first), since a sliver's
    edge lines would bound it only to rounding along its length (a vertex turning back by more
    than a quarter turn, a sliver's end, is never flat). Fewer than three
    corners left: the two points farthest apart along the list's longest direction (``k = 2``),
    or its first vertex when they coincide (``k = 1``). ``keep`` is work space."""
    size = 0.0
    for q in range(lo, hi):
        size = max(size, np.hypot(V[q, 0] - V[lo, 0], V[q, 1] - V[lo, 1]))
    keep[lo] = True
    last = lo
    for q in range(lo + 1, hi):
        if np.hypot(V[q, 0] - V[last, 0], V[q, 1] - V[last, 1]) <= 1e-9 * size:
            keep[q] = False
        else:
            keep[q] = True
            last = q
    while True:
        k = 0
        for q in range(lo, hi):  # np.flatnonzero(keep) by hand: its generic kernel compiles for ~0.5 s
            if keep[q]:
                idx[k] = q
                k += 1
        if k < 3:
            break
        worst, wq = np.inf, -1
        for q in range(k):
            a, b, c = idx[(q - 1) % k], idx[q], idx[(q + 1) % k]
            ix, iy = V[b, 0] - V[a, 0], V[b, 1] - V[a, 1]
            ox, oy = V[c, 0] - V[b, 0], V[c, 1] - V[b, 1]
            li, lo_ = np.hypot(ix, iy), np.hypot(ox, oy)
            if li <= 1e-9 * size or lo_ <= 1e-9 * size:
                turn = -1.0  # a closing vertex on top of the first one
            elif ix * ox + iy * oy < 0.0:
                # turning back by more than a quarter turn: a sliver's end, never flat (its sine
                # is as small as a flat vertex's, and dropping it cut a 9 cm segment section of
                # collinear contacts to its last 2.5 mm)
                turn = np.inf
            else:
                # how far it lies off the line through its neighbours (signed: negative when it
                # turns clockwise), relative to the set's size: the sliver's vertices 60 um apart
                # turned by 4e-8 rad but lay 3e-11 of its size off that line, and its edge lines
                # left it unbounded when intersected again
                turn = (ix * oy - iy * ox) / (np.hypot(ix + ox, iy + oy) * size)
            if turn < worst:
                worst, wq = turn, q
        if worst > 1e-9:
            return k
        keep[idx[wq]] = False
    # the extremes of the whole list along its longest direction from the first vertex
    far, best = lo, -1.0
    for q in range(lo, hi):
        d = np.hypot(V[q, 0] - V[lo, 0], V[q, 1] - V[lo, 1])
        if d > best:
            far, best = q, d
    dx, dy = V[far, 0] - V[lo, 0], V[far, 1] - V[lo, 1]
    first, second, tlo, thi = lo, lo, np.inf, -np.inf
    for q in range(lo, hi):
        t = (V[q, 0] - V[lo, 0]) * dx + (V[q, 1] - V[lo, 1]) * dy
        if t < tlo:
            first, tlo = q, t
        if t > thi:
            second, thi = q, t
    if first == second or best <= 0.0:
        idx[0] = lo  # one point: idx may hold one slot only (a one-vertex list), so none past it
        return 1
    idx[0], idx[1] = first, second
    return 2


@kernel()
def _boundaries(V, starts, offsets):
    """The polygons of ``S`` counter-clockwise vertex lists at once (list ``s`` is
    ``V[starts[s]:starts[s + 1]]``), each moved by its ``offsets[s]`` last: the corners
    (:func:`_corners`), their outward unit edge normals and offsets when there are three or more,
    stacked (list ``s``'s are rows ``at[s]:at[s + 1]``), how far each list's farthest vertex lies
    outside its polygon (a point or segment for one or two corners), and each one's size (1 + its
    largest centred coordinate). One compiled call for a batch of sections instead of several
    numpy calls each, and two compiled functions rather than one per step (each costs a first
    call seconds of compiling)."""
    S = offsets.shape[0]
    total = starts[S]  # the rows of V in use (the pipeline passes its whole history array)
    Vo = np.zeros((total, 2))
    No = np.zeros((total, 2))
    oo = np.zeros(total)
    at = np.zeros(S + 1, dtype=np.int64)
    lost = np.zeros(S)
    size = np.zeros(S)
    idx = np.zeros(total, dtype=np.int64)
    keep = np.zeros(total, dtype=np.int64)  # 0/1 flags: no bool np.zeros to compile
    pos = 0
    for s in range(S):
        lo, hi = starts[s], starts[s + 1]
        n = _corners(V, lo, hi, keep, idx)
        big = 0.0
        for q in range(n):
            cx, cy = V[idx[q], 0], V[idx[q], 1]
            big = max(big, abs(cx), abs(cy))
            Vo[pos + q, 0] = cx + offsets[s, 0]
            Vo[pos + q, 1] = cy + offsets[s, 1]
            if n >= 3:  # the edge from this corner to the next one
                nx, ny = V[idx[(q + 1) % n], 0], V[idx[(q + 1) % n], 1]
                ex, ey = nx - cx, ny - cy
                h = np.hypot(ex, ey)
                No[pos + q, 0], No[pos + q, 1] = ey / h, -ex / h
                oo[pos + q] = No[pos + q, 0] * cx + No[pos + q, 1] * cy
        # how far the farthest input vertex lies outside the corners' polygon (centred)
        worst = 0.0
        c0, c1 = idx[0], idx[1 if n > 1 else 0]
        for q in range(lo, hi):
            if n >= 3:
                d = -np.inf
                for e in range(n):
                    d = max(d, No[pos + e, 0] * V[q, 0] + No[pos + e, 1] * V[q, 1] - oo[pos + e])
                if d > 0.0:
                    # outside: its distance to the boundary, which the largest excess over the
                    # edge lines underestimates along a sliver (a point far beyond its end lies
                    # off each nearly parallel edge line by their angle only)
                    d = np.inf
                    for e in range(n):
                        ax, ay = V[idx[e], 0], V[idx[e], 1]
                        ex, ey = V[idx[(e + 1) % n], 0] - ax, V[idx[(e + 1) % n], 1] - ay
                        t = ((V[q, 0] - ax) * ex + (V[q, 1] - ay) * ey) / max(ex * ex + ey * ey, 1e-300)
                        t = min(1.0, max(0.0, t))
                        d = min(d, np.hypot(V[q, 0] - ax - t * ex, V[q, 1] - ay - t * ey))
            elif n == 2:
                ex, ey = V[c1, 0] - V[c0, 0], V[c1, 1] - V[c0, 1]
                t = ((V[q, 0] - V[c0, 0]) * ex + (V[q, 1] - V[c0, 1]) * ey) / (ex * ex + ey * ey)
                t = min(1.0, max(0.0, t))
                d = np.hypot(V[q, 0] - V[c0, 0] - t * ex, V[q, 1] - V[c0, 1] - t * ey)
            else:
                d = np.hypot(V[q, 0] - V[c0, 0], V[q, 1] - V[c0, 1])
            worst = max(worst, d)
        if n >= 3:  # the offsets moved with the polygon
            for q in range(n):
                oo[pos + q] += No[pos + q, 0] * offsets[s, 0] + No[pos + q, 1] * offsets[s, 1]
        size[s] = 1.0 + big
        lost[s] = worst
        pos += n
        at[s + 1] = pos
    return Vo, No, oo, at, lost, size


def _polygons_from_shadows(results: Sequence[Shadow], offsets: np.ndarray) -> list[ConvexPolygon]:
    """:func:`_polygon_from_shadow` of a batch (``offsets`` ``(S, 2)``): the bounded ones' corners
    and half-planes by one :func:`_boundaries` call, then each polygon checked as it is built
    (:class:`ConvexPolygon`'s own check). A single section is the batch of one (the same bits)."""
    out: list[ConvexPolygon | None] = [None] * len(results)
    bounded = [i for i, r in enumerate(results) if r.status == "bounded"]
    for i, r in enumerate(results):
        if r.status == "empty":
            out[i] = ConvexPolygon.empty()
        elif r.status == "plane":
            out[i] = ConvexPolygon.plane()
        elif r.status != "bounded":
            # its half-planes intersected about its certified vertices, a ray's nearly
            # parallel lines made parallel
            out[i] = halfplanes_polygon(r.normals, r.supports, r.vertices, r.rays, offsets[i])
    if not bounded:
        return out  # type: ignore[return-value]
    # corners and half-planes are found in coordinates centred on the stance (the simplex's own)
    # and moved to the world last, so that tolerances relative to the section's size do not grow
    # with its distance from the origin
    counts = np.array([len(results[i].vertices) for i in bounded])
    starts = np.zeros(len(bounded) + 1, dtype=np.int64)
    np.cumsum(counts, out=starts[1:])
    V = np.concatenate([results[i].vertices for i in bounded])  # each already counter-clockwise
    Vo, No, oo, at, lost, size = _boundaries(V, starts, np.ascontiguousarray(offsets[bounded]))
    for arr in (Vo, No, oo):
        arr.setflags(write=False)  # fresh arrays: their rows become the polygons' own, not copied
    for q, i in enumerate(bounded):
        if lost[q] > 1e-9 * size[q]:  # simplifying the certified vertices must not lose any of them
            raise SolverError(f"the polygon's corners miss a certified vertex by {lost[q]:.1e} m",
                              5, "shadow")
        a, b = at[q], at[q + 1]
        if b - a < 3:
            out[i] = ConvexPolygon.from_vertices(Vo[a:b])
        else:
            out[i] = ConvexPolygon(No[a:b], oo[a:b], Vo[a:b], _NO_RAYS, False, Vo[a:b])  # checked
    return out  # type: ignore[return-value]


def _polygon_from_shadow(res: Shadow, offset: np.ndarray) -> ConvexPolygon:
    """The section's polygon from one shadow result (the batch of one of
    :func:`_polygons_from_shadows`)."""
    return _polygons_from_shadows([res], np.asarray(offset, dtype=float).reshape(1, 2))[0]


def _check(method, edges, cone):
    if method not in METHODS:
        raise StanceError(f"cross_section: unknown method {method!r} (one of {', '.join(METHODS)})")
    cone_parameters(edges, cone, "cross_section")


def polyhedral_section(stance: Stance, edges: int = 8, cone: str = "inscribed", method: str = "shadow",
                       wrench: Wrench3 | None = None, tol: float | None = None,
                       force_limits: ForceLimits | None = None) -> CrossSection:
    """The set of CoM positions (across the external force) at which the contacts, with
    polyhedral cones of ``edges`` edges (``cone``: ``"inscribed"`` or ``"circumscribed"``),
    balance ``wrench`` (``None``: gravity), in metres in the section frame.

    ``method`` is ``"shadow"`` (exact), ``"vertex-enumeration"`` (exact) or ``"projection"``,
    whose certified Hausdorff tolerance is ``tol`` (m, default 1e-9; the exact methods take no
    ``tol`` and refuse one). ``force_limits`` (a
    :class:`stance3d.ForceLimits`) also bounds the stacked contact forces, ``G f <= h`` in the
    wrench's units: all three methods handle it exactly (:mod:`stance3d.limits`), and an empty
    region then names the limit that empties it in ``stats["empty_reason"]``. Empty, point,
    segment, polygon and unbounded regions are all results. A stance outside 1/16 to 16 m
    across, or more than 16 m from the origin, is solved centred and in units of its size
    (:func:`stance2d.units.length_unit`, recorded as ``stats["length_unit"]``), so every
    tolerance is relative to the stance."""
    stance, w = as_stance(stance), as_wrench3(wrench)
    if method not in METHODS:
        _check(method, edges, cone)  # raises, naming it
    scale, phase = cone_parameters(edges, cone, "cross_section")  # (_check's test of both)
    if tol is not None and method != "projection":
        raise StanceError(f"cross_section: tol does not apply to method={method!r} (it is exact; only "
                          "'projection' takes a tolerance)")
    if method == "shadow":  # the common case in one compiled call (stance3d.polyhedral.pipeline)
        limits = as_limits(force_limits, stance)
        if pipeline.group_key(stance, limits) is not None:
            fast = pipeline.shadow_sections([stance], w, edges, cone, scale, phase, [limits])[0]
            if fast is not None:
                return fast
    return _general_section(stance, w, edges, cone, method, tol, force_limits)


def _general_section(stance: Stance, w: Wrench3, edges: int, cone: str, method: str, tol: float | None,
                     force_limits: ForceLimits | None) -> CrossSection:
    """:func:`polyhedral_section` of checked arguments by the general path: every method, any
    stance size, every outcome (what :mod:`stance3d.polyhedral.pipeline` leaves to it)."""
    centre, unit = length_unit(stance.positions)
    if not is_ordinary(centre, unit):
        # posed in units of the stance's size (see stance2d.units), then scaled and moved back
        moved = Stance.from_arrays((stance.positions - centre) / unit, stance.normals, stance.mu,
                                   list(stance.explicit))
        tol = tol / unit if isinstance(tol, float | int) and not isinstance(tol, bool) else tol
        # force limits bound forces only, which scaling the lengths leaves unchanged
        R = polyhedral_section(moved, edges, cone, method, Wrench3(w.force, w.torque / unit), tol,
                               force_limits)
        return _rescaled(R, unit, R.frame[:2] @ centre)
    P = projection(stance, w, edges, cone)
    limits = as_limits(force_limits, stance)
    if limits is not None:
        return _limited_section(stance, w, P, limits, edges, cone, method, 1e-9 if tol is None else tol)
    if method == "shadow":
        res = shadow(P.A[None], P.b[None], P.L[None])[0]
        if res.status == "failed":
            return _fallback(P, edges, cone, res)
        poly = _polygon_from_shadow(res, P.offset)
        return _wrap(poly, P.frame, method, edges, cone, res.certificate, {"pivots": res.pivots})
    if method == "vertex-enumeration":
        poly, stats = vertex_enumeration(P)
        return _wrap(poly, P.frame, method, edges, cone, 0.0, stats)
    poly, gap, stats = bretl_projection(P, 1e-9 if tol is None else tol)
    return _wrap(poly, P.frame, method, edges, cone, gap, stats)


def _rescaled(R: CrossSection, unit: float, shift: np.ndarray) -> CrossSection:
    """The section ``R`` of a stance in units of ``unit`` metres, in metres, moved by ``shift``
    (section coordinates): half-planes, vertices and anchors scale exactly (a power of two)."""
    if R.is_empty:
        return R
    try:
        poly = ConvexPolygon(R.normals, _ro(R.offsets * unit), _ro(R.vertices * unit), R.rays, False,
                             _ro(R.anchors * unit)).translated(shift)
    except StanceError as exc:
        # the scaling is exact, so the polygon's own check refuses what the method built (a
        # sliver 0.1 mm across 1e6 m out whose vertex list turns by -2e-9 rad): a solver failure
        # on an ill-conditioned section, not the caller's bad input
        raise SolverError(f"{R.method}: the section is ill-conditioned here; its polygon fails its own "
                          f"check ({exc})", "ill-conditioned", R.method) from exc
    certificate = R.certificate * unit if R.method == "projection" else R.certificate
    return _wrap(poly, R.frame, R.method, R.edges, R.cone, certificate, dict(R.stats, length_unit=unit))


def _ro(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def _limited_section(stance: Stance, w: Wrench3, P: Projection, limits: ForceLimits, edges: int, cone: str,
                     method: str, tol: float) -> CrossSection:
    """:func:`polyhedral_section` with force limits: the shadow simplex and the iterative
    projection on the lifted problem, vertex enumeration in force space."""
    fnorm = float(np.linalg.norm(w.force))
    lift = lifted(P, limits, fnorm)
    Q = lift.problem
    base = {"force_limits": len(lift.rows)}
    if lift.blocked >= 0:
        poly, cert, stats = ConvexPolygon.empty(), 0.0, {}
    elif method == "shadow":
        res = shadow(Q.A[None], Q.b[None], Q.L[None])[0]
        if res.status == "failed":
            poly, cert, stats = bretl_projection(Q, 1e-10)
            stats = dict(stats, requested="shadow", fallback_reason=res.reason)
            method = "projection"
        else:
            poly, cert, stats = _polygon_from_shadow(res, Q.offset), res.certificate, {"pivots": res.pivots}
    elif method == "vertex-enumeration":
        poly, stats = vertex_enumeration_limited(stance, w, P.generators, P.owner, limits, lift)
        cert = 0.0
    else:
        poly, cert, stats = bretl_projection(Q, tol)
    stats = dict(base, **stats)
    if poly.is_empty:
        name, excess = blocking(lift, limits, fnorm)
        stats["empty_limit"] = name
        stats["empty_reason"] = (
            "no balancing forces even without the limits (friction)" if name == "friction"
            else f"{name} must exceed its bound by at least {excess:.4g} for any balancing forces to exist")
    return _wrap(poly, P.frame, method, edges, cone, cert, stats)


def _fallback(P: Projection, edges: int, cone: str, res: Shadow) -> CrossSection:
    """A shadow result its certificate rejected (a near-singular basis on near-degenerate input,
    e.g. coplanar sole corners tilted by 1e-8): recompute by iterative projection to 1e-10 m and
    say so in ``method`` and ``stats``."""
    poly, gap, stats = bretl_projection(P, 1e-10)
    stats = dict(stats, requested="shadow", fallback_reason=res.reason)
    return _wrap(poly, P.frame, "projection", edges, cone, gap, stats)


def polyhedral_sections(stances: Sequence[Stance], edges: int = 8, cone: str = "inscribed",
                        wrench: Wrench3 | None = None,
                        force_limits: ForceLimits | Sequence[ForceLimits | None] | None = None
                        ) -> list[CrossSection]:
    """:func:`polyhedral_section` (shadow method) for many stances in one call: stances with the
    same number of contacts, of generators per contact (polyhedral or explicit cones) and of
    limit rows are built, lifted and solved as one compiled batch
    (:func:`stance3d.polyhedral.pipeline.shadow_sections`). ``force_limits``: one
    :class:`stance3d.ForceLimits` for every stance, or a sequence with one (or ``None``) per
    stance. A stance the batch does not take (extraordinary size, see :func:`length_unit`; a
    certificate that fails, the single path's fallback; a section empty or unbounded; contacts
    with unequal generator counts) is solved alone by the general path, so every result equals
    :func:`polyhedral_section`'s."""
    stances = list(stances)
    for i, s in enumerate(stances):
        if not isinstance(s, Stance):
            raise StanceError(f"cross_sections: stance {i} must be a stance3d.Stance, got {type(s).__name__}")
    w = as_wrench3(wrench)
    _check("shadow", edges, cone)
    if force_limits is None or isinstance(force_limits, ForceLimits):
        per = [force_limits] * len(stances)
    else:
        try:
            per = list(force_limits)
        except TypeError as exc:
            raise StanceError("cross_sections: force_limits must be a ForceLimits, a sequence of them, "
                              "or None") from exc
        if len(per) != len(stances):
            raise StanceError(f"cross_sections: force_limits has {len(per)} entries for "
                              f"{len(stances)} stances")
    per = [as_limits(lim, s, "cross_sections") for s, lim in zip(stances, per, strict=True)]
    out: list[CrossSection | None] = [None] * len(stances)
    groups: dict[tuple, list[int]] = {}
    for i, s in enumerate(stances):
        key = pipeline.group_key(s, per[i])
        if key is not None:
            groups.setdefault(key, []).append(i)
    scale, phase = cone_parameters(edges, cone)
    for idx in groups.values():
        solved = pipeline.shadow_sections([stances[i] for i in idx], w, edges, cone, scale, phase,
                                          [per[i] for i in idx])
        for i, res in zip(idx, solved, strict=True):
            out[i] = res
    for i, res in enumerate(out):
        if res is None:
            out[i] = _general_section(stances[i], w, edges, cone, "shadow", None, per[i])
    return out  # type: ignore[return-value]


def wrench_sections(stance: Stance, forces: np.ndarray, torques: np.ndarray, edges: int = 8,
                    cone: str = "inscribed") -> list[CrossSection]:
    """:func:`polyhedral_section` (shadow method) of one stance under each of ``n`` wrenches
    (``forces``, ``torques`` ``(n, 3)``, nonzero forces, torques about the CoM), built and solved
    as one compiled batch: the vertex wrenches of a robust region. A section whose certificate
    fails is recomputed alone (with the single path's fallback)."""
    stance = as_stance(stance)
    _check("shadow", edges, cone)
    # writable copies, the one array type the row kernels are compiled for
    F = np.array(forces, dtype=float).reshape(-1, 3)
    T = np.array(torques, dtype=float).reshape(-1, 3)
    g, owner = unit_generators(stance, edges, cone)
    points = np.ascontiguousarray(stance.positions[owner])
    A, b, L, offset, frames = _rows_wrenches(points, np.array(g), F, T)
    out = []
    results = shadow(A, b, L)
    solved = [v for v, res in enumerate(results) if res.status != "failed"]
    polys = dict(zip(solved, _polygons_from_shadows([results[v] for v in solved], offset[solved]),
                     strict=True))
    for v, res in enumerate(results):
        if res.status == "failed":
            out.append(polyhedral_section(stance, edges, cone, "shadow", Wrench3(F[v], T[v])))
            continue
        frame = frames[v]
        frame.setflags(write=False)
        out.append(_wrap(polys[v], frame, "shadow", edges, cone, res.certificate, {"pivots": res.pivots}))
    return out


__all__ = ["METHODS", "CrossSection", "polyhedral_section", "polyhedral_sections", "wrench_sections"]


from . import pipeline  # noqa: E402  (it uses this module's CrossSection and _boundaries)
