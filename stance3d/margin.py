"""How far a centre of mass is from losing balance: its signed distance to a region's boundary.

The margin is positive inside the region (the distance the CoM can move in any horizontal
direction and stay balanced), negative outside (minus the distance to the region), ``-inf`` for
an empty region and ``+inf`` inside the whole plane. Signed distance is monotone under
inclusion, so a region's certified ``inner ⊆ region ⊆ outer`` (:class:`stance3d.Region`) brackets
its margin between the margins of ``inner`` and ``outer``.
"""

from __future__ import annotations

import numpy as np

from stance2d import ConvexPolygon
from stance2d.errors import StanceError
from stance2d.validate import points as as_points

from .contact import Stance
from .limits import ForceLimits
from .problem import Wrench3
from .region import Region
from .section import _section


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


def margin_bounds(region: Region, points: object) -> tuple:
    """``(lower, upper)`` bounds of the signed margin of points ``(n, 2)`` (or one ``(2,)``) in
    any 2D :class:`~stance3d.Region`: the margins in its certified ``inner`` and ``outer`` sets
    (equal for a polygon or a polyhedral section; at most ``hausdorff_bound`` apart for an
    :class:`ExactSection`)."""
    return polygon_margin(region.inner, points), polygon_margin(region.outer, points)


def margin(stance: Stance, com: object, friction: str = "polyhedral", edges: int | None = None,
           cone: str | None = None, method: str | None = None, wrench: Wrench3 | None = None,
           tol: float | None = None, solver: str | None = None,
           force_limits: ForceLimits | None = None) -> float:
    """Signed margin (m) of one CoM in the stance's cross-section (for exact cones its certified
    lower bound): ``com`` ``(3,)`` a world point (mapped into the section frame; under gravity
    only ``x, y`` matter), or ``(2,)`` section coordinates (world ``x, y`` under gravity).

    The section arguments are :func:`stance3d.cross_section`'s (``None``: each default), and an
    argument that does not apply to ``friction`` raises :class:`StanceError` naming it."""
    region = _section("margin", stance, friction, wrench,
                      dict(edges=edges, cone=cone, method=method, tol=tol, solver=solver,
                           force_limits=force_limits))
    c = np.asarray(_com(com))
    point = region.from_world(c)[0] if len(c) == 3 else c
    lower, _ = margin_bounds(region, point)
    return float(lower)


def _com(com: object) -> np.ndarray:
    """``com`` as one point ``(2,)`` or ``(3,)``, or an error naming ``com``."""
    try:
        c = np.asarray(com, dtype=float)
    except (TypeError, ValueError) as exc:
        raise StanceError(f"margin: com must be 2 or 3 numbers, got {com!r}") from exc
    if c.shape not in ((2,), (3,)):
        raise StanceError(f"margin: com must have shape (2,) or (3,), got {c.shape}")
    if not np.all(np.isfinite(c)):
        raise StanceError(f"margin: com must be finite, got {c.tolist()}")
    return c


__all__ = ["margin", "margin_bounds", "polygon_margin"]
