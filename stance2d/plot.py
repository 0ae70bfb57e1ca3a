"""Matplotlib drawing of stances, cones, strips and robust regions (all on a given ``Axes``).

Unbounded sets are drawn clipped to the axes' current limits; the geometry itself is never
clipped.
"""

from __future__ import annotations

import numpy as np

from .contact import Stance
from .polygon import ConvexPolygon
from .strip import FeasibleStrip


def _view(ax) -> ConvexPolygon:
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    return ConvexPolygon.from_points([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])


def draw_polygon(ax, poly: ConvexPolygon, **style):
    """Fill a convex set (clipped to the view for display); returns the patch or ``None``."""
    from matplotlib.patches import Polygon as Patch

    shown = poly.intersection(_view(ax)) if not poly.is_bounded else poly
    if shown.is_empty or len(shown.vertices) == 0:
        return None
    v = shown.vertices
    if len(v) < 3:
        return ax.plot(v[:, 0], v[:, 1], color=style.get("edgecolor", style.get("color", "k")),
                       lw=2)[0]
    style.setdefault("alpha", 0.3)
    patch = Patch(v, closed=True, **style)
    ax.add_patch(patch)
    return patch


def draw_stance(ax, stance: Stance, cone_length: float = 0.3, essential=(), labels: bool = True,
                color: str = "k"):
    """Contacts as dots with their friction cones; ``essential`` contacts drawn in red."""
    for i, (p, cl, cr) in enumerate(zip(stance.positions, stance.left, stance.right, strict=True)):
        c = "tab:red" if i in essential else color
        tri = np.array([p, p + cone_length * cl, p + cone_length * cr])
        ax.fill(tri[:, 0], tri[:, 1], color=c, alpha=0.15, lw=0)
        for e in (cl, cr):
            ax.plot([p[0], p[0] + cone_length * e[0]], [p[1], p[1] + cone_length * e[1]], color=c,
                    lw=1)
        ax.plot(*p, "o", color=c, ms=5, zorder=5)
        if labels:
            ax.annotate(f"$x_{{{i + 1}}}$", p, textcoords="offset points", xytext=(4, -12),
                        fontsize=9)


def draw_strip(ax, strip: FeasibleStrip, **style):
    """Shade a feasible strip and draw its edge lines."""
    if strip.is_empty:
        return None
    style.setdefault("color", "tab:blue")
    style.setdefault("alpha", 0.2)
    patch = draw_polygon(ax, strip.polygon, facecolor=style["color"], alpha=style["alpha"],
                         edgecolor="none")
    view = _view(ax)
    for point, direction in strip.edges():
        far = 1e3 * max(1.0, np.abs(ax.get_xlim()).max(), np.abs(ax.get_ylim()).max())
        seg = ConvexPolygon.from_points([point - far * direction, point + far * direction])
        seg = seg.intersection(view)
        if not seg.is_empty and len(seg.vertices) >= 2:
            ax.plot(seg.vertices[:, 0], seg.vertices[:, 1], color=style["color"], lw=1.2)
    return patch


def setup(ax, xlim, ylim, title: str = ""):
    """Equal-aspect axes with limits and a title."""
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.2)
