"""Robust equilibrium regions for wrench neighbourhoods (Theorem 2).

``R(W)`` is the set of CoM locations at which every wrench of ``W`` can be balanced. For a
convex ``W`` it is the intersection of the strips of its vertices (Theorem 2 and the remark
after it): for the box ``[kappa1, kappa2] x [nu1, nu2]`` a parallelogram, bounded whenever
``kappa1 < kappa2``, which is why robustness caps the height of the centre of mass.

By homogeneity the strip of ``(p, q)`` is the strip of ``(p, 0)`` moved by
``-q / sqrt(1 + p^2)`` along its normal, so the paper's faster variant needs one strip per
distinct ``p`` (two sweeps for a box) and shifts their edges by the extreme ``q``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .contact import Stance, as_stance
from .errors import StanceError
from .polygon import ConvexPolygon
from .strip import FeasibleStrip, feasible_strip
from .wrench import Wrench, WrenchBox, WrenchPolygon, as_wrench_polygon


@dataclass(frozen=True, repr=False, eq=False)  # value equality: ConvexPolygon's
class RobustRegion(ConvexPolygon):
    """A :class:`ConvexPolygon` that also keeps the strips it was cut from (``strips``, one per
    vertex of ``W``, in the order of ``W.vertices``) and the ``method`` used."""

    strips: tuple = ()
    method: str = "lp"


def _strip_solver(method: str):
    if method == "lp":
        return feasible_strip
    if method == "sweep":
        from .sweep import line_sweep

        return line_sweep
    if method == "hull":
        from .hull import hull_strip

        return hull_strip
    raise StanceError(f"robust_region: unknown method {method!r} (lp, sweep, hull)")


def vertex_strips(stance: Stance, W: WrenchPolygon, method: str = "lp",
                  shared: bool = True) -> tuple[FeasibleStrip, ...]:
    """The feasible strip of every vertex of ``W``.

    With ``shared`` (the paper's variant) one strip is computed per distinct ``p`` at ``q = 0``
    and moved for each vertex; otherwise every vertex gets its own computation.
    """
    solve = _strip_solver(method)
    out = []
    cache: dict[float, FeasibleStrip] = {}
    for p, q in W.vertices:
        if not shared:
            out.append(solve(stance, Wrench.from_pq(p, q)))
            continue
        if p not in cache:
            cache[p] = solve(stance, Wrench.from_pq(p, 0.0))
        base = cache[p]
        out.append(base.shifted(-q / np.hypot(1.0, p)) if not base.is_empty else base)
    return tuple(out)


def robust_region(stance: Stance, W: WrenchPolygon, method: str = "lp",
                  shared: bool | None = None) -> RobustRegion:
    """Theorem 2: the robust equilibrium region of the neighbourhood ``W``.

    ``W`` is a :class:`WrenchBox` (the parallelogram of the theorem) or any convex
    :class:`WrenchPolygon` in ``(p, q)``. ``method`` picks the strip solver (``"lp"``, the
    theorem's LPs; ``"sweep"``, the line sweep; ``"hull"``, the pairwise hull); ``shared``
    (default: on for ``"sweep"``) uses one strip per distinct ``p``, as in the paper's faster
    variant. An empty result means ``W`` is too large for any CoM location.
    """
    stance, W = as_stance(stance), as_wrench_polygon(W)
    strips = vertex_strips(stance, W, method, shared=(method == "sweep") if shared is None else shared)
    region = ConvexPolygon.plane()
    for s in strips:
        region = region.intersection(s.polygon)
        if region.is_empty:
            break
    return RobustRegion(region.normals, region.offsets, region.vertices, region.rays,
                        region.is_empty, region.anchors, strips=strips, method=method)


def box(kappa: float, nu: float) -> WrenchBox:
    """Shorthand for the symmetric box ``[-kappa, kappa] x [-nu, nu]`` of Example 3."""
    return WrenchBox.symmetric(kappa, nu)
