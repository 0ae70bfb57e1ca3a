"""The cross-section of the equilibrium prism with polyhedral friction cones (section 6).

:func:`polyhedral_section` returns a :class:`CrossSection` (a :class:`stance2d.ConvexPolygon`
in the section frame of :mod:`stance3d.problem`; under gravity: world ``(x, y)``), computed by
one of

* ``"shadow"`` (default): the exact projection by the parametric simplex of
  :mod:`stance3d.polyhedral.shadow`, certified basis by basis;
* ``"vertex-enumeration"``: double description (cdd) of the 6D contact wrench cone, cut by the
  equilibrium plane (:mod:`stance3d.polyhedral.vertex`);
* ``"projection"``: Bretl & Lall's iterative inner/outer projection with LPs, to a certified
  Hausdorff tolerance (:mod:`stance3d.polyhedral.projection`).

:func:`polyhedral_sections` solves many stances in one compiled batch.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from stance2d import ConvexPolygon
from stance2d.errors import SolverError, StanceError

from ..contact import Stance
from ..problem import (
    Projection,
    Wrench3,
    _cone_kind,
    _rows_batch,
    as_stance,
    as_wrench3,
    projection,
    section_frame,
)
from .projection import bretl_projection
from .shadow import Shadow, shadow
from .vertex import vertex_enumeration

METHODS = ("shadow", "vertex-enumeration", "projection")


@dataclass(frozen=True, repr=False)
class CrossSection(ConvexPolygon):
    """A cross-section: the polygon, plus how it was obtained.

    ``frame`` rows ``(u1, u2, a)``: section coordinates ``(s, t)`` are the world point
    ``s u1 + t u2`` (plus any multiple of ``a``, the up direction ``-f / |f|``). ``method``,
    ``edges``, ``cone``; ``pivots`` (shadow) or ``lp_solves`` (projection) in ``stats``;
    ``certificate`` the worst primal/dual violation (shadow) or the certified Hausdorff gap
    (projection), in the units of the problem (forces normalised to ``|f| = 1``, metres).
    """

    frame: np.ndarray = field(default_factory=lambda: np.eye(3))
    method: str = "shadow"
    edges: int = 8
    cone: str = "inscribed"
    certificate: float = 0.0
    stats: dict = field(default_factory=dict)

    @property
    def status(self) -> str:
        """``"empty"``, ``"point"``, ``"segment"``, ``"polygon"`` (bounded, 2D) or ``"unbounded"``."""
        if self.is_empty:
            return "empty"
        if not self.is_bounded:
            return "unbounded"
        return ("point", "segment", "polygon")[self.dimension]

    @property
    def inner(self) -> CrossSection:
        """The region itself: polyhedral sections are exact, so both bounds are the section."""
        return self

    @property
    def outer(self) -> CrossSection:
        """The region itself (see :attr:`inner`)."""
        return self

    def to_world(self, points: object, height: float = 0.0) -> np.ndarray:
        """Section points ``(n, 2)`` as world points ``(n, 3)``, ``height`` metres along ``a``."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        return p[:, :1] * self.frame[0] + p[:, 1:2] * self.frame[1] + height * self.frame[2]

    def from_world(self, points: object) -> np.ndarray:
        """World points ``(n, 3)`` (e.g. CoM positions) in section coordinates ``(n, 2)``."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        return p @ self.frame[:2].T

    def __repr__(self) -> str:
        base = super().__repr__()
        return f"CrossSection[{self.method}, {self.status}]({base[base.index('(') + 1:]}"


def _wrap(poly: ConvexPolygon, frame, method, edges, cone, certificate, stats) -> CrossSection:
    return CrossSection(poly.normals, poly.offsets, poly.vertices, poly.rays, poly.is_empty, poly.anchors,
                        frame, method, edges, cone, float(certificate), stats)


_NO_RAYS = np.zeros((0, 2))
_NO_RAYS.setflags(write=False)


@njit(cache=True)
def _edge_lines(V):
    """Outward unit normals and offsets of the edges of a counter-clockwise polygon ``V``."""
    n = V.shape[0]
    N = np.empty((n, 2))
    off = np.empty(n)
    for i in range(n):
        j = (i + 1) % n
        ex, ey = V[j, 0] - V[i, 0], V[j, 1] - V[i, 1]
        h = np.hypot(ex, ey)
        N[i, 0], N[i, 1] = ey / h, -ex / h
        off[i] = N[i, 0] * V[i, 0] + N[i, 1] * V[i, 1]
    return N, off


@njit(cache=True)
def _extremes(V):
    """The two points of ``V`` farthest apart along its longest direction (one if they coincide)."""
    far, best = 0, -1.0
    for q in range(V.shape[0]):
        d = np.hypot(V[q, 0] - V[0, 0], V[q, 1] - V[0, 1])
        if d > best:
            far, best = q, d
    dx, dy = V[far, 0] - V[0, 0], V[far, 1] - V[0, 1]
    lo, hi, tlo, thi = 0, 0, np.inf, -np.inf
    for q in range(V.shape[0]):
        t = (V[q, 0] - V[0, 0]) * dx + (V[q, 1] - V[0, 1]) * dy
        if t < tlo:
            lo, tlo = q, t
        if t > thi:
            hi, thi = q, t
    if lo == hi or best <= 0.0:
        return V[:1].copy()
    out = np.empty((2, 2))
    out[0] = V[lo]
    out[1] = V[hi]
    return out


@njit(cache=True)
def _corners(V):
    """The corners of a counter-clockwise vertex list: vertices closer than 1e-9 of the set's
    size are merged, and vertices where the boundary turns by less than 1e-9 rad are dropped one
    at a time (flattest first), since a sliver's edge lines would bound it only to rounding along
    its length; such a corner is within 1e-9 of an edge length of the line through its
    neighbours. Fewer than three corners left: the segment between the extreme points."""
    n = V.shape[0]
    size = 0.0
    for q in range(n):
        size = max(size, np.hypot(V[q, 0] - V[0, 0], V[q, 1] - V[0, 1]))
    keep = np.ones(n, dtype=np.bool_)
    last = 0
    for q in range(1, n):
        if np.hypot(V[q, 0] - V[last, 0], V[q, 1] - V[last, 1]) <= 1e-9 * size:
            keep[q] = False
        else:
            last = q
    while True:
        idx = np.flatnonzero(keep)
        k = len(idx)
        if k < 3:
            return _extremes(V)
        worst, wq = np.inf, -1
        for q in range(k):
            a, b, c = idx[(q - 1) % k], idx[q], idx[(q + 1) % k]
            ix, iy = V[b, 0] - V[a, 0], V[b, 1] - V[a, 1]
            ox, oy = V[c, 0] - V[b, 0], V[c, 1] - V[b, 1]
            li, lo = np.hypot(ix, iy), np.hypot(ox, oy)
            if li <= 1e-9 * size or lo <= 1e-9 * size:
                turn = -1.0  # a closing vertex on top of the first one
            else:
                turn = (ix * oy - iy * ox) / (li * lo)
            if turn < worst:
                worst, wq = turn, q
        if worst > 1e-9:
            return V[idx]
        keep[idx[wq]] = False


@njit(cache=True)
def _outside(V, C, N, off):
    """How far the farthest certified vertex ``V`` lies outside the polygon of corners ``C``
    (edge lines ``N``, ``off``; a point or segment when ``C`` has one or two rows)."""
    worst = 0.0
    for q in range(V.shape[0]):
        if C.shape[0] >= 3:
            d = -np.inf
            for e in range(N.shape[0]):
                d = max(d, N[e, 0] * V[q, 0] + N[e, 1] * V[q, 1] - off[e])
        elif C.shape[0] == 2:
            ex, ey = C[1, 0] - C[0, 0], C[1, 1] - C[0, 1]
            t = ((V[q, 0] - C[0, 0]) * ex + (V[q, 1] - C[0, 1]) * ey) / (ex * ex + ey * ey)
            t = min(1.0, max(0.0, t))
            d = np.hypot(V[q, 0] - C[0, 0] - t * ex, V[q, 1] - C[0, 1] - t * ey)
        else:
            d = np.hypot(V[q, 0] - C[0, 0], V[q, 1] - C[0, 1])
        worst = max(worst, d)
    return worst


@njit(cache=True)
def _boundary(V):
    """Corners of a counter-clockwise vertex list, their edge lines when there are three or
    more, and how far the farthest input vertex lies outside the result (one compiled call: a
    section costs microseconds)."""
    C = _corners(V)
    if C.shape[0] < 3:
        N, off = np.empty((0, 2)), np.empty(0)
    else:
        N, off = _edge_lines(C)
    return C, N, off, _outside(V, C, N, off)


def _polygon_from_shadow(res: Shadow, offset: np.ndarray) -> ConvexPolygon:
    if res.status == "empty":
        return ConvexPolygon.empty()
    if res.status == "plane":
        return ConvexPolygon.plane()
    if res.status == "bounded":
        V, N, off, lost = _boundary(res.vertices + offset)  # already counter-clockwise
        size = 1.0 + float(np.abs(V).max())
        if lost > 1e-9 * size:  # simplifying the certified vertices must not lose any of them
            raise SolverError(f"shadow: the polygon's corners miss a certified vertex by {lost:.1e} m",
                              5, "shadow")
        if len(V) < 3:
            return ConvexPolygon._from_vertices(V)
        for arr in (V, N, off):
            arr.setflags(write=False)
        return ConvexPolygon(N, off, V, _NO_RAYS, False, V)
    return ConvexPolygon.from_halfplanes(res.normals, res.supports + res.normals @ offset)


def _check(method, edges, cone):
    if method not in METHODS:
        raise StanceError(f"cross_section: unknown method {method!r} (one of {', '.join(METHODS)})")
    if not (isinstance(edges, int | np.integer) and edges >= 3):
        raise StanceError(f"cross_section: edges must be an integer >= 3, got {edges!r}")
    if cone not in ("inscribed", "circumscribed"):
        raise StanceError(f"cross_section: cone must be 'inscribed' or 'circumscribed', got {cone!r}")


def polyhedral_section(stance: Stance, edges: int = 8, cone: str = "inscribed", method: str = "shadow",
                       wrench: Wrench3 | None = None, tol: float = 1e-9) -> CrossSection:
    """The set of CoM positions (across the external force) at which the contacts, with
    polyhedral cones of ``edges`` edges (``cone``: ``"inscribed"`` or ``"circumscribed"``),
    balance ``wrench`` (``None``: gravity), in metres in the section frame.

    ``method`` is ``"shadow"`` (exact), ``"vertex-enumeration"`` (exact) or ``"projection"``,
    whose certified Hausdorff tolerance is ``tol`` (m). Empty, point, segment, polygon and
    unbounded regions are all results."""
    stance, w = as_stance(stance), as_wrench3(wrench)
    _check(method, edges, cone)
    P = projection(stance, w, edges, cone)
    if method == "shadow":
        res = shadow(P.A[None], P.b[None], P.L[None])[0]
        if res.status == "failed":
            return _fallback(P, edges, cone, res)
        poly = _polygon_from_shadow(res, P.offset)
        return _wrap(poly, P.frame, method, edges, cone, res.certificate, {"pivots": res.pivots})
    if method == "vertex-enumeration":
        poly, stats = vertex_enumeration(P)
        return _wrap(poly, P.frame, method, edges, cone, 0.0, stats)
    poly, gap, stats = bretl_projection(P, tol)
    return _wrap(poly, P.frame, method, edges, cone, gap, stats)


def _fallback(P: Projection, edges: int, cone: str, res: Shadow) -> CrossSection:
    """A shadow result its certificate rejected (a near-singular basis on near-degenerate input,
    e.g. coplanar sole corners tilted by 1e-8): recompute by iterative projection to 1e-10 m and
    say so in ``method`` and ``stats``."""
    poly, gap, stats = bretl_projection(P, 1e-10)
    stats = dict(stats, requested="shadow", fallback_reason=res.reason)
    return _wrap(poly, P.frame, "projection", edges, cone, gap, stats)


def _batch_problems(stances: Sequence[Stance], w: Wrench3, edges: int, cone: str):
    """``A, b, L, offset`` for stances of one size without explicit generators, built by the
    compiled code of :func:`stance3d.problem.projection` in one call."""
    pos = np.array([s.positions for s in stances])  # (S, k, 3)
    nor = np.array([s.normals for s in stances])
    mu = np.array([s.mu for s in stances])
    scale, phase = _cone_kind(edges, cone)
    frame = section_frame(w.force)
    tau = w.torque / float(np.linalg.norm(w.force))
    A, b, L, offset = _rows_batch(pos, nor, mu, edges, scale, phase, frame, tau)
    return A, b, L, offset, frame


def polyhedral_sections(stances: Sequence[Stance], edges: int = 8, cone: str = "inscribed",
                        wrench: Wrench3 | None = None) -> list[CrossSection]:
    """:func:`polyhedral_section` (shadow method) for many stances in one call: stances of equal
    size are built and solved as one compiled batch."""
    stances = list(stances)
    for i, s in enumerate(stances):
        if not isinstance(s, Stance):
            raise StanceError(f"cross_sections: stance {i} must be a stance3d.Stance, got {type(s).__name__}")
    w = as_wrench3(wrench)
    _check("shadow", edges, cone)
    out: list[CrossSection | None] = [None] * len(stances)
    groups: dict[int, list[int]] = {}
    for i, s in enumerate(stances):
        if any(g is not None for g in s.explicit):
            out[i] = polyhedral_section(s, edges, cone, "shadow", w)
        else:
            groups.setdefault(len(s), []).append(i)
    for idx in groups.values():
        A, b, L, offset, frame = _batch_problems([stances[i] for i in idx], w, edges, cone)
        results = shadow(A, b, L)
        for i, res, off in zip(idx, results, offset, strict=True):
            if res.status == "failed":
                out[i] = polyhedral_section(stances[i], edges, cone, "shadow", w)
                continue
            out[i] = _wrap(_polygon_from_shadow(res, off), frame, "shadow", edges, cone, res.certificate,
                           {"pivots": res.pivots})
    return out  # type: ignore[return-value]


__all__ = ["METHODS", "CrossSection", "polyhedral_section", "polyhedral_sections"]
