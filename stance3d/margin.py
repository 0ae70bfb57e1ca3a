"""How far a centre of mass is from losing balance: its signed distance to a region's boundary.

The margin is positive inside the region (the distance the CoM can move in any horizontal
direction and stay balanced), negative outside (minus the distance to the region), ``-inf`` for
an empty region and ``+inf`` inside the whole plane. Signed distance is monotone under
inclusion, so an :class:`ExactSection`'s certified ``inner ⊆ section ⊆ outer`` brackets the exact
margin between the margins of ``inner`` and ``outer``.
"""

from __future__ import annotations

import numpy as np

from stance2d import ConvexPolygon
from stance2d.validate import points as as_points

from .contact import Stance
from .exact.section import ExactSection
from .section import cross_section


def polygon_margin(region: ConvexPolygon, points: object) -> np.ndarray | float:
    """Signed margin of points ``(n, 2)`` (or one ``(2,)``) in a convex polygon, metres.

    Inside, the distance to the boundary of a convex set is the smallest distance to one of its
    edge lines (each line bounds the set, and the nearest boundary point is on one of them);
    outside it is minus :meth:`ConvexPolygon.distance`. Sets without interior (points,
    segments) have margin 0 on them."""
    p, single = as_points(points, 2)
    if region.is_empty:
        out = np.full(len(p), -np.inf)
    elif len(region.normals) == 0:
        out = np.full(len(p), np.inf)
    else:
        depth = np.min(region.offsets - p @ region.normals.T, axis=1)
        # depth > 0 is strictly inside every half-plane, impossible for a set without interior
        # (a segment's two opposite half-planes share their offset)
        inside = depth > 0
        out = np.where(inside, depth, 0.0)
        if not np.all(inside):  # the distance (the costly part) only for the points outside
            out[~inside] = 0.0 - np.atleast_1d(region.distance(p[~inside])).astype(float)
    return float(out[0]) if single else out


def margin_bounds(region: ConvexPolygon | ExactSection, points: object) -> tuple:
    """``(lower, upper)`` bounds of the signed margin (equal for a polygon; from ``inner`` and
    ``outer`` for an :class:`ExactSection`, at most its ``hausdorff_bound`` apart)."""
    if isinstance(region, ExactSection):
        return polygon_margin(region.inner, points), polygon_margin(region.outer, points)
    m = polygon_margin(region, points)
    return m, m


def margin(stance: Stance, com: object, friction: str = "polyhedral", **section) -> float:
    """Signed margin of a CoM ``(2,)`` or ``(3,)`` (only ``x, y`` matter under gravity) in the
    stance's cross-section; for exact cones its certified lower bound. ``section`` goes to
    :func:`stance3d.cross_section` (``edges``, ``cone``, ``method``, ``tol``, ``solver``)."""
    c = np.asarray(com, dtype=float).ravel()
    region = cross_section(stance, friction=friction, **section)
    lower, _ = margin_bounds(region, c[:2])
    return float(lower)


__all__ = ["margin", "margin_bounds", "polygon_margin"]
