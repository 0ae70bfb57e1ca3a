"""The graphical five-strip construction of a 2-contact strip (Lemmas 3.1 and 3.2).

For two upward-pointing contacts and a wrench ``w``, with ``C_i^-`` the reflection of the cone
``C_i`` through its apex, let ``S^{++}, S^{+-}, S^{-+}, S^{--}`` be the strips parallel to
``f_ext`` spanned by the polygons ``C_1 ∩ C_2``, ``C_1 ∩ C_2^-``, ``C_1^- ∩ C_2``,
``C_1^- ∩ C_2^-`` and ``Π`` the strip between the contacts, all shifted by the wrench's torque
offset. Then (eq. 5 and Lemma 3.2)

    R(w) = ((S^{++} ∪ S^{--}) ∩ Π) ∪ ((S^{+-} ∪ S^{-+}) ∩ closure(complement Π)).

Three cases the lemma's concurrency argument leaves implicit are made explicit here: when the
three force lines meet at infinity (both cones contain ``-f_ext``, e.g. frictionless flat
ground) every line parallel to ``f_ext`` passes through the meeting point, so ``S^{++}`` is the
whole plane; where the CoM's line of action passes through a contact the lemma's force
directions are undefined and a direct test at that apex decides (the other force is zero or
along the line joining the contacts); and when the two contacts coincide the forces act at
one point, whose cone is the sum ``C_1 + C_2``.

Everything is measured in the strip coordinate ``u = n . x`` of :mod:`stance2d.strip`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .contact import Stance, as_stance, cross
from .errors import NotUpwardError, StanceError
from .polygon import ConvexPolygon
from .strip import FeasibleStrip, feasible_strip
from .wrench import Wrench, as_wrench

Interval = tuple[float, float]


def check_upward(stance: Stance, up: np.ndarray, indices=None, tol: float = 1e-12) -> None:
    """Raise :class:`NotUpwardError` unless every cone edge has a positive component along
    ``up`` (the paper's upward-pointing assumption, made strict: a horizontal edge lets two
    contacts squeeze the body with unbounded torque, which only the LP handles)."""
    idx = np.arange(len(stance)) if indices is None else np.asarray(indices, dtype=int)
    lo = np.minimum(stance.left[idx] @ up, stance.right[idx] @ up)
    bad = np.flatnonzero(lo <= tol)
    if len(bad):
        i = int(idx[bad[0]])
        angle = np.degrees(np.arccos(np.clip(lo[bad[0]], -1, 1)))
        raise NotUpwardError(
            f"contact {i}: cone is not upward pointing relative to -f_ext (an edge makes "
            f"{angle:.1f} deg with it); the graphical construction and the line sweep need "
            "upward cones, use feasible_strip", i)


def cone_polygon(apex: np.ndarray, left: np.ndarray, right: np.ndarray, normal: np.ndarray,
                 sign: float = 1.0) -> ConvexPolygon:
    """The cone ``apex + sign * {a C_l + b C_r}`` as a (closed, unbounded) convex polygon."""
    # reflection through the apex is a rotation by pi: C_l stays counter-clockwise of C_r
    cl, cr, nn = sign * left, sign * right, sign * normal
    N = np.array([[cr[1], -cr[0]], [-cl[1], cl[0]], -nn])
    return ConvexPolygon.from_halfplanes(N, N @ apex)


def _holds(g: np.ndarray, up: np.ndarray, tol: float) -> bool:
    """Whether ``up`` lies in the conic hull of the vectors ``g`` ``(m, 2)``: the nearest
    generator on each side of ``up`` must be less than half a turn apart (or one on it)."""
    ang = np.arctan2(cross(g, up), g @ up)  # signed angle of each generator from up
    if np.any(np.abs(ang) <= tol):
        return True
    left, right = ang[ang > 0], ang[ang < 0]
    return bool(len(left) and len(right) and left.min() - right.max() < np.pi - tol)


def _span(poly: ConvexPolygon, n: np.ndarray) -> Interval | None:
    if poly.is_empty:
        return None
    return (-poly.support(-n), poly.support(n))


def _cut(intervals: list[Interval], lo: float, hi: float, inside: bool, tol: float) -> list[Interval]:
    """Intersect closed intervals with ``[lo, hi]`` (``inside``) or with the closure of its
    complement; a piece that only touches the cut at a point is dropped."""
    out = []
    for a, b in intervals:
        if inside:
            s, e = max(a, lo), min(b, hi)
            # a piece that only touches Π at an end point adds nothing: that point is the
            # apex of a cone (z = x_i), where the lemma's force directions are undefined and
            # _apex_balances decides
            if s < e - tol or (b - a <= tol and lo + tol < a < hi - tol):
                out.append((s, max(s, e)))
        else:
            if hi - lo <= tol:  # Π is a line: its complement's closure is everything
                out.append((a, b))
                continue
            if a < lo - tol:
                out.append((a, min(b, lo)))
            if b > hi + tol:
                out.append((max(a, hi), b))
    return out


def _union(intervals: list[Interval], tol: float) -> list[Interval]:
    merged: list[list[float]] = []
    for a, b in sorted(intervals):
        if merged and a <= merged[-1][1] + tol:
            merged[-1][1] = max(merged[-1][1], b)
        else:
            merged.append([a, b])
    return [(a, b) for a, b in merged]


@dataclass(frozen=True)
class PairwiseStrip:
    """A 2-contact strip with its construction.

    ``strip`` is the result; for ``method="graphical"`` ``parts`` maps ``"S++"``, ``"S+-"``,
    ``"S-+"``, ``"S--"`` and ``"Pi"`` to their intervals in ``u = strip.normal . x`` (``None``
    when empty) and ``polygons`` maps the first four to the cone intersections (unbounded ones
    included) that span them, unshifted by the torque offset ``shift`` (m).
    """

    strip: FeasibleStrip
    contacts: tuple[int, int]
    method: str
    parts: dict | None = None
    polygons: dict | None = None
    shift: float = 0.0
    at_infinity: bool = False


def _apex_balances(stance: Stance, k: int, m: int, up: np.ndarray, tol: float) -> bool:
    """With the CoM's line of action through contact ``k``, the torque about ``x_k`` forces
    ``f_m`` onto the line ``x_k x_m`` (or to zero) while ``f_k`` is free in ``C_k``: balanced iff
    ``-f_ext`` lies in ``C_k`` plus the directions of that line inside ``C_m``."""
    g = [stance.left[k], stance.right[k]]
    e = stance.positions[k] - stance.positions[m]
    e = e / np.linalg.norm(e)
    for v in (e, -e):
        inside = cross(stance.right[m], v) >= -tol and cross(v, stance.left[m]) >= -tol
        if inside and v @ stance.normals[m] > 0:
            g.append(v)
    return _holds(np.array(g), up, tol)


def _graphical(stance: Stance, i: int, j: int, w: Wrench) -> PairwiseStrip:
    mag = float(np.linalg.norm(w.force))
    d = np.asarray(w.force) / mag
    n = np.array([-d[1], d[0]])
    up = -d
    check_upward(stance, up, (i, j))
    pts = stance.positions[[i, j]]
    scale = max(1.0, float(np.abs(pts).max()))
    tol = 1e-12 * scale
    shift = w.torque / mag
    u1, u2 = float(pts[0] @ n), float(pts[1] @ n)
    pi = (min(u1, u2) + shift, max(u1, u2) + shift)

    def strip_from(interval: Interval | None, **kw) -> FeasibleStrip:
        if interval is None:
            return FeasibleStrip.from_torques(w, 0.0, 0.0, empty=True, method="graphical", **kw)
        lo, hi = interval
        return FeasibleStrip.from_torques(w, lo * mag - w.torque, hi * mag - w.torque,
                                          method="graphical", **kw)

    if np.linalg.norm(pts[0] - pts[1]) <= tol:
        # one point, cone C_i + C_j: balanced iff up lies in the conic hull of the four edges
        g = np.array([stance.left[i], stance.right[i], stance.left[j], stance.right[j]])
        inside = _holds(g, up, tol)
        return PairwiseStrip(strip_from((u1 + shift, u1 + shift) if inside else None),
                             (i, j), "graphical", {"Pi": pi}, {}, shift)

    polys, parts = {}, {}
    for name, s1, s2 in (("S++", 1, 1), ("S+-", 1, -1), ("S-+", -1, 1), ("S--", -1, -1)):
        a = cone_polygon(pts[0], stance.left[i], stance.right[i], stance.normals[i], s1)
        b = cone_polygon(pts[1], stance.left[j], stance.right[j], stance.normals[j], s2)
        polys[name] = a.intersection(b)
        span = _span(polys[name], n)
        parts[name] = None if span is None else (span[0] + shift, span[1] + shift)

    def contains_up(k: int) -> bool:
        return cross(stance.right[k], up) >= -tol and cross(up, stance.left[k]) >= -tol

    at_inf = contains_up(i) and contains_up(j)
    if at_inf:  # the force lines meet at infinity along f_ext: every parallel line reaches it
        parts["S++"] = parts["S--"] = (-np.inf, np.inf)
    parts["Pi"] = pi
    same = [p for p in (parts["S++"], parts["S--"]) if p is not None]
    cross_ = [p for p in (parts["S+-"], parts["S-+"]) if p is not None]
    pieces = _cut(same, *pi, inside=True, tol=tol) + _cut(cross_, *pi, inside=False, tol=tol)
    # the lemma's force directions are undefined where the CoM's line of action passes through
    # a contact (an end of Π): there the apex test decides
    pieces += [(u + shift, u + shift) for k, m, u in ((i, j, u1), (j, i, u2))
               if _apex_balances(stance, k, m, up, tol)]
    merged = _union(pieces, tol)
    if not merged:
        return PairwiseStrip(strip_from(None), (i, j), "graphical", parts, polys, shift, at_inf)
    hull = (merged[0][0], merged[-1][1])
    res = strip_from(hull, extra={"components": len(merged)})
    return PairwiseStrip(res, (i, j), "graphical", parts, polys, shift, at_inf)


def pairwise_strip(stance: Stance, i: int, j: int, wrench: Wrench | None = None,
                   method: str = "graphical") -> PairwiseStrip:
    """The strip ``R_ij(w)`` of contacts ``i`` and ``j`` alone.

    ``method="graphical"``: Lemmas 3.1/3.2 (upward-pointing cones, ``i != j``); ``"lp"``: the
    LPs of Theorem 1 on the two contacts; ``"hull"``: the closed-form pair enumeration.
    """
    stance, w = as_stance(stance), as_wrench(wrench)
    k = len(stance)
    for name, idx in (("i", i), ("j", j)):
        if not (isinstance(idx, int | np.integer) and 0 <= idx < k):
            raise StanceError(f"pairwise_strip: {name}={idx!r} is not a contact index (0..{k - 1})")
    if method == "graphical":
        if i == j:
            raise StanceError("pairwise_strip: the graphical construction needs two contacts (i != j)")
        return _graphical(stance, int(i), int(j), w)
    sub = stance.subset([i, j] if i != j else [i])
    if method == "lp":
        return PairwiseStrip(feasible_strip(sub, w), (int(i), int(j)), "lp")
    if method == "hull":
        from .hull import hull_strip

        return PairwiseStrip(hull_strip(sub, w), (int(i), int(j)), "hull")
    raise StanceError(f"pairwise_strip: unknown method {method!r} (graphical, lp, hull)")
