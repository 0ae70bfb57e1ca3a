"""Top views of a 3D stance and its equilibrium region (matplotlib, world ``(x, y)`` in metres).

A *region* is the set of horizontal CoM positions at which the contacts can hold the body, used
through the interface every stance3d region has (``status``, ``inner``, ``outer``, ``contains``,
``area``, ``is_empty``, ``rays``): a polyhedral :class:`stance3d.CrossSection` is its own ``inner``
and ``outer``; an :class:`stance3d.ExactSection`'s ``inner`` and ``outer`` bracket the true set.
Under gravity the section frame is the world's ``(x, y)``, so region coordinates are world
coordinates. The helpers that classify a region and a CoM are shared with :mod:`robots.scene`.
"""

from __future__ import annotations

import pathlib

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from stance2d import ConvexPolygon
from stance2d.plot import draw_polygon
from stance3d import Stance, tangent_frame

from .analyse import com_verdict

# any stance3d region: status, inner, outer, contains, area, is_empty, rays (see robots.analyse)
Region = object

COM_COLOURS = {1: "tab:green", 0: "tab:orange", -1: "tab:red"}
COM_WORDS = {1: "inside", 0: "undecided", -1: "outside"}
REGION_COLOUR = "tab:blue"
CONE_COLOUR = "tab:brown"


# ---------------------------------------------------------------------------------- classification
ROBUST_COLOUR = "tab:orange"  # the robust slice, apart from the region's colour


def com_xy(com: object) -> np.ndarray:
    """The horizontal position ``(2,)`` (m) of a CoM given as ``(2,)`` or ``(3,)``."""
    c = np.asarray(com, dtype=float).reshape(-1)
    if c.shape not in ((2,), (3,)) or not np.all(np.isfinite(c)):
        raise ValueError(f"com must be a finite (2,) or (3,) position, got {np.asarray(com).shape}")
    return c[:2]


def region_is_unbounded(region: Region) -> bool:
    """Whether the region is unbounded (its ``inner`` and ``outer`` may then be bounded sets
    clipped to a window, not the region's true extent)."""
    return region.status == "unbounded"


def has_band(region: Region) -> bool:
    """Whether the region brackets an uncertain set between distinct ``inner`` and ``outer``
    bounds (exact cones); a polyhedral section is its own ``inner`` and ``outer``."""
    return region.inner is not region.outer


def as_window(window: object) -> tuple[float, float, float, float]:
    """A checked view rectangle ``(xmin, xmax, ymin, ymax)`` (m)."""
    w = np.asarray(window, dtype=float).reshape(-1)
    if w.shape != (4,) or not (np.all(np.isfinite(w)) and w[0] < w[1] and w[2] < w[3]):
        raise ValueError(f"window must be finite (xmin, xmax, ymin, ymax) with min < max, got {window!r}")
    return (float(w[0]), float(w[1]), float(w[2]), float(w[3]))


def box_polygon(window: object) -> ConvexPolygon:
    """The rectangle ``(xmin, xmax, ymin, ymax)`` (m) as a polygon."""
    x0, x1, y0, y1 = as_window(window)
    return ConvexPolygon.from_points([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])


# ---------------------------------------------------------------------------------- geometry
def cone_footprints(stance: Stance, cone_height: float, samples: int = 64) -> np.ndarray:
    """Horizontal projections ``(k, samples + 1, 2)`` (m, closed) of the rims
    ``p + h (n + mu (cos t t1 + sin t t2))`` of the friction cones of height ``h``."""
    t1, t2 = tangent_frame(stance.normals)
    t = 2.0 * np.pi * np.arange(samples) / samples
    radial = np.cos(t)[None, :, None] * t1[:, None, :] + np.sin(t)[None, :, None] * t2[:, None, :]
    rim = stance.positions[:, None, :2] + cone_height * (
        stance.normals[:, None, :2] + stance.mu[:, None, None] * radial[..., :2])
    # the first point repeated exactly (sin 2 pi is not 0): a closed curve
    return np.concatenate([rim, rim[:, :1]], axis=1)


def cone_polygons(stance: Stance, cone_height: float, edges: int) -> list[np.ndarray]:
    """Horizontal projections (m, closed, one ``(m_i + 1, 2)`` array per contact) of the polyhedral
    cones' rims ``p + h g`` over their ``edges`` generators ``g = n + mu (cos t t1 + sin t t2)``
    (:meth:`stance3d.Stance.generators`; a contact's explicit generators, scaled to unit height along
    its normal, win)."""
    g, owner = stance.generators(edges)
    out = []
    for i in range(len(stance)):
        gi = g[owner == i]
        gi = gi / (gi @ stance.normals[i])[:, None]  # unit height along the normal, as the rims
        rim = stance.positions[i, :2] + cone_height * gi[:, :2]
        out.append(np.vstack([rim, rim[:1]]))
    return out


def uphill_direction(stance: Stance) -> tuple[np.ndarray, float] | None:
    """The horizontal unit direction ``(2,)`` in which the ground rises under the contacts (minus the
    horizontal part of their mean normal) and that mean normal's tilt in degrees; ``None`` when
    the mean normal is vertical to within 0.01 degree (flat ground, or a trough's walls cancelling)."""
    n = stance.normals.mean(axis=0)
    horizontal = float(np.linalg.norm(n[:2]))
    tilt = float(np.degrees(np.arctan2(horizontal, n[2])))
    if tilt < 0.01:
        return None
    return -n[:2] / horizontal, tilt


def cone_axes(stance: Stance, cone_height: float) -> np.ndarray:
    """Horizontal projections ``(k, 2, 2)`` (m) of the segments from each contact to
    ``p + h n``: a tilted normal shows as a line, a vertical one as a dot."""
    ends = np.stack([stance.positions, stance.positions + cone_height * stance.normals], axis=1)
    return ends[..., :2]


def _region_outline(region: Region) -> np.ndarray:
    """The region's finite vertices ``(n, 2)`` (of its outer bound)."""
    if region.is_empty:
        return np.zeros((0, 2))
    return np.asarray(region.outer.vertices, dtype=float).reshape(-1, 2)


def default_window(stance: Stance, com: object, region: Region, support_polygon: ConvexPolygon | None,
                   cone_height: float = 0.1, pad: float = 0.15) -> tuple[float, float, float, float]:
    """The view ``(xmin, xmax, ymin, ymax)`` (m): the bounding box of the contacts, their cone
    footprints, the CoM, the support polygon and the region's vertices, padded by ``pad`` of
    its larger side (at least 3 cm).

    An unbounded region contributes only the finite vertices near the rest (within one box size,
    at least 1 m): an exact section is clipped to a 100 m square and a wedge's apex may be far
    away, and neither should shrink the stance to a dot.
    """
    base = [stance.positions[:, :2], com_xy(com)[None], cone_footprints(stance, cone_height).reshape(-1, 2)]
    if support_polygon is not None and not support_polygon.is_empty:
        base.append(np.asarray(support_polygon.vertices, dtype=float).reshape(-1, 2))
    pts = np.vstack(base)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    verts = _region_outline(region)
    if region_is_unbounded(region) and len(verts):
        reach = max(1.0, float(np.max(hi - lo)))
        near = np.all((verts >= lo - reach) & (verts <= hi + reach), axis=1)
        verts = verts[near]
    if len(verts):
        lo, hi = np.minimum(lo, verts.min(axis=0)), np.maximum(hi, verts.max(axis=0))
    margin = pad * max(float(np.max(hi - lo)), 0.2)
    return (float(lo[0] - margin), float(hi[0] + margin), float(lo[1] - margin), float(hi[1] + margin))


# ---------------------------------------------------------------------------------- drawing
def _draw_set(ax: Axes, poly: ConvexPolygon, *, alpha: float, label: str, gid: str):
    """One convex set: a marker for a point, a thick line for a segment, otherwise a fill
    (clipped to the view by :func:`stance2d.plot.draw_polygon` when unbounded). Returns the
    artist or ``None`` (empty, or unbounded and outside the view)."""
    if poly.is_empty:
        return None
    if poly.is_bounded and poly.dimension == 0:
        v = poly.vertices
        art = ax.plot(v[:, 0], v[:, 1], "D", color=REGION_COLOUR, ms=8, alpha=max(alpha, 0.6))[0]
    elif poly.is_bounded and poly.dimension == 1:
        v = poly.vertices
        art = ax.plot(v[:, 0], v[:, 1], "-", color=REGION_COLOUR, lw=5, alpha=max(alpha, 0.6),
                      solid_capstyle="round")[0]
    else:
        art = draw_polygon(ax, poly, facecolor=REGION_COLOUR, edgecolor=REGION_COLOUR, alpha=alpha)
        if art is None:
            return None
    art.set_label(label)
    art.set_gid(gid)
    return art


def draw_region(ax: Axes, region: Region) -> list:
    """The region on ``ax`` (limits already set); one with an uncertified band (exact cones) as a
    light ``outer`` fill under a stronger ``inner`` one, so the band shows. Returns the artists."""
    status = region.status
    if status == "empty":
        # an empty line keeps the verdict in the legend
        return [ax.plot([], [], ls="none", label="region empty", gid="region empty")[0]]
    if has_band(region):
        band = f"inner, certified (band {region.hausdorff_bound:.1e} m)"
        arts = [_draw_set(ax, region.outer, alpha=0.15, label=f"outer bound ({status})", gid="region outer"),
                _draw_set(ax, region.inner, alpha=0.45, label=band, gid="region inner")]
    else:
        arts = [_draw_set(ax, region, alpha=0.35, label=f"region ({status})", gid="region")]
    return [a for a in arts if a is not None]


def draw_robust_slice(ax: Axes, poly: ConvexPolygon):
    """A robust region's slice at the CoM's height: hatched, or a marker in the legend when empty."""
    if poly.is_empty:
        return ax.plot([], [], ls="none", label="robust region at CoM height: empty", gid="robust")[0]
    art = _draw_set(ax, poly, alpha=0.3, label="robust region at CoM height", gid="robust")
    if art is not None:
        art.set_color(ROBUST_COLOUR)
        if hasattr(art, "set_hatch"):
            art.set_hatch("//")
    return art


def draw_support_polygon(ax: Axes, poly: ConvexPolygon | None):
    """The support polygon's dashed outline (a cross for a single point); ``None`` if empty."""
    if poly is None or poly.is_empty:
        return None
    v = np.asarray(poly.vertices, dtype=float)
    loop = np.vstack([v, v[:1]]) if len(v) > 2 else v
    return ax.plot(loop[:, 0], loop[:, 1], "--", color="k", lw=1.2, marker="x" if len(v) == 1 else None,
                   label="support polygon", gid="support polygon")[0]


def draw_contacts(ax: Axes, stance: Stance, cone_height: float, labels: list[str] | None,
                  edges: int | None = None) -> list:
    """Contacts as dots, optional text labels, and the cone footprints and axes (one legend
    entry for all cones): ellipses for exact cones (``edges`` ``None``), ``edges``-gons for
    polyhedral ones."""
    if edges is None:
        rims, kind = list(cone_footprints(stance, cone_height)), "friction cones"
    else:
        rims, kind = cone_polygons(stance, cone_height, edges), f"friction cones, {edges} edges"
    axes = cone_axes(stance, cone_height)
    arts = []
    for i, (rim, axis) in enumerate(zip(rims, axes, strict=True)):
        arts.append(ax.plot(rim[:, 0], rim[:, 1], "-", color=CONE_COLOUR, lw=0.8, gid=f"cone {i}",
                            label=f"{kind} (h = {cone_height:g} m)" if i == 0 else "_nolegend_")[0])
        arts.append(ax.plot(axis[:, 0], axis[:, 1], "-", color=CONE_COLOUR, lw=0.8, gid=f"cone axis {i}",
                            label="_nolegend_")[0])
    p = stance.positions
    arts.append(ax.plot(p[:, 0], p[:, 1], "o", color="k", ms=4, zorder=5, label="contacts",
                        gid="contacts")[0])
    for i, name in enumerate(labels or ()):
        arts.append(ax.annotate(name, p[i, :2], textcoords="offset points", xytext=(4, 4), fontsize=7,
                                gid=f"label {i}"))
    return arts


def draw_com(ax: Axes, region: Region, com: object):
    """The CoM as a star: green inside the region, red outside, orange undecided."""
    verdict = com_verdict(region, com)
    c = com_xy(com)
    return ax.plot([c[0]], [c[1]], "*", color=COM_COLOURS[verdict], mec="k", mew=0.6, ms=15, zorder=6,
                   label=f"CoM ({COM_WORDS[verdict]})", gid="com")[0]


def draw_margin(ax: Axes, com: object, margin: float):
    """A dotted circle of radius ``|margin|`` (m) about the CoM: inside the region, the disc the CoM
    can move in and stay balanced; outside, the distance to the region. ``None`` when the margin
    is 0 or infinite (an empty region, or the whole plane)."""
    if not (np.isfinite(margin) and margin != 0):
        return None
    c, r = com_xy(com), abs(float(margin))
    t = np.linspace(0.0, 2.0 * np.pi, 129)
    word = "margin" if margin > 0 else "distance to the region"
    return ax.plot(c[0] + r * np.cos(t), c[1] + r * np.sin(t), ":", color="k", lw=1.0,
                   label=f"CoM {word} {r:.3g} m", gid="margin")[0]


def draw_uphill(ax: Axes, stance: Stance):
    """An arrow in the view's lower left corner pointing uphill (see :func:`uphill_direction`),
    labelled with the mean normal's tilt; ``None`` on level ground."""
    up = uphill_direction(stance)
    if up is None:
        return None
    d, tilt = up
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    size = 0.15 * min(x1 - x0, y1 - y0)
    # the arrow in a box of side `size` near the lower left corner, its label on the tail's far side
    tail = np.array([x0, y0]) + 0.12 * np.array([x1 - x0, y1 - y0]) + size * (1 - d) / 2
    ha = "right" if d[0] > 0.3 else "left" if d[0] < -0.3 else "center"
    va = "top" if d[1] > 0.3 else "bottom" if d[1] < -0.3 else "center"
    return ax.annotate(f"uphill\n{tilt:.1f}°", xy=tuple(tail + size * d), xytext=tuple(tail), fontsize=7,
                       ha=ha, va=va, gid="uphill", arrowprops=dict(arrowstyle="-|>", color="k", lw=1.2,
                                                                   shrinkA=1, shrinkB=0))


def top_view(stance: Stance, com: object, region: Region, support_polygon: ConvexPolygon | None, *,
             ax: Axes | None = None, title: str = "", cone_height: float = 0.1,
             labels: list[str] | None = None,
             window: tuple[float, float, float, float] | None = None, edges: int | None = None,
             margin: float | None = None, uphill: bool = False,
             robust: ConvexPolygon | None = None) -> Axes:
    """Draw the top view (x right, y up, equal aspect, metres) of a stance, its CoM ``(2,)`` or
    ``(3,)`` (m), its region and support polygon on ``ax`` (a new figure when ``None``).

    ``labels``: ``k`` strings, one per contact (e.g. foot frame names). ``window``:
    ``(xmin, xmax, ymin, ymax)`` (m), by default :func:`default_window`. ``edges``: the cones are
    polyhedral with that many edges (drawn as polygons; ``None``: exact, ellipses). ``margin``
    (m): draw the CoM's margin circle (:func:`draw_margin`). ``uphill``: draw an arrow up the
    ground's mean slope (:func:`draw_uphill`). The legend is outside the axes, so it hides nothing.
    Artists carry gids (``"region"``, ``"region outer"``, ``"region inner"``, ``"region empty"``,
    ``"support polygon"``, ``"contacts"``, ``"cone i"``, ``"cone axis i"``, ``"com"``, ``"margin"``,
    ``"uphill"``, ``"robust"``) so they can be found again. ``robust``: a robust region's slice
    at the CoM's height (world ``(x, y)``), drawn hatched.
    """
    if labels is not None and len(labels) != len(stance):
        raise ValueError(f"labels: {len(labels)} given for {len(stance)} contacts")
    if not (np.isfinite(cone_height) and cone_height > 0):
        raise ValueError(f"cone_height must be a positive length in metres, got {cone_height!r}")
    if ax is None:
        ax = Figure(figsize=(6.4, 6.4)).add_subplot()
    if window is None:
        window = default_window(stance, com, region, support_polygon, cone_height)
    x0, x1, y0, y1 = as_window(window)
    # limits first: draw_polygon clips unbounded sets to the current view
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(alpha=0.2)
    draw_region(ax, region)
    draw_support_polygon(ax, support_polygon)
    if robust is not None:
        draw_robust_slice(ax, robust)
    draw_contacts(ax, stance, cone_height, labels, edges)
    draw_com(ax, region, com)
    if margin is not None:
        draw_margin(ax, com, margin)
    if uphill:
        draw_uphill(ax, stance)
    if region.is_empty:
        title = f"{title} (region empty)" if title else "region empty"
    ax.set_title(title, fontsize=10)
    # beside the axes, not over them: a legend placed "best" inside still covered the CoM
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, fontsize=7, framealpha=0.85)
    return ax


def save_top_view(path: str | pathlib.Path, stance: Stance, com: object, region: Region,
                  support_polygon: ConvexPolygon | None, *, dpi: float = 150,
                  figsize: tuple[float, float] = (6.4, 6.4), **kw) -> pathlib.Path:
    """:func:`top_view` saved as a PNG at ``dpi``; ``kw`` go to :func:`top_view`. Returns the path.
    The PNG carries no matplotlib version, so the same picture gives the same bytes."""
    path = pathlib.Path(path)
    # a bare Figure is never registered with pyplot, so nothing is left open after saving
    fig = Figure(figsize=figsize)
    top_view(stance, com, region, support_polygon, ax=fig.add_subplot(), **kw)
    fig.savefig(path, dpi=dpi, format="png", bbox_inches="tight", metadata={"Software": None})
    return path
