"""The analysis a user installs stancelab for: a body's equilibrium region against its support
polygon, and how far its CoM is from losing balance.

Regions are used through the interface every stance3d region shares (``status``, ``inner``,
``outer``, ``contains``, ``area``, ``is_empty``, ``rays``), never by their class: a polyhedral
:class:`stance3d.CrossSection` is its own ``inner`` and ``outer``, an :class:`stance3d.ExactSection`
brackets the true set between them.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass

import numpy as np

from stance2d import ConvexPolygon
from stance3d import ForceLimits, Wrench3, binding_limits, cross_section, polygon_margin, support_polygon
from stance3d.exact.limited import exact_binding

from .catalog import RobotError
from .lump import GAP_TOL, Body

FRICTIONS = ("exact", "polyhedral")
DEFAULT_EDGES = 8  # polyhedral cones when no edge count is given (stance3d's default)
# m: a body none of whose contacts is this close to the terrain has its feet in the air, and is
# refused; between GAP_TOL and this, contacts are analysed at the terrain points under them (the
# table flags each, and the summary says when none touches)
REACH_TOL = 10 * GAP_TOL


# ---------------------------------------------------------------------------------- regions
def com_verdict(region, com: object) -> int:
    """``1`` if the CoM ``(2,)``/``(3,)`` is in the region, ``-1`` if not, ``0`` undecided (between
    an exact section's certified ``inner`` and ``outer``). ``region.contains`` gives booleans for
    polyhedral cones and 1 / 0 / -1 for exact ones (DESIGN.md); both read the same here."""
    c = np.asarray(com, dtype=float).reshape(-1)
    if c.shape not in ((2,), (3,)) or not np.all(np.isfinite(c)):
        raise ValueError(f"com must be a finite (2,) or (3,) position, got {np.asarray(com).shape}")
    r = region.contains(c[:2])
    if isinstance(r, bool | np.bool_):
        return 1 if r else -1
    return int(r)


def spans_plane(rays: object) -> bool:
    """Whether unit directions ``(r, 2)`` leave no angular gap of pi or more, so that a convex set
    with them as recession directions is the whole plane."""
    R = np.asarray(rays, dtype=float).reshape(-1, 2)
    if len(R) < 3:
        return False
    ang = np.sort(np.arctan2(R[:, 1], R[:, 0]))
    gaps = np.diff(np.append(ang, ang[0] + 2.0 * np.pi))
    return bool(gaps.max() < np.pi - 1e-9)


def is_whole_plane(region) -> bool:
    """An unbounded region whose recession directions span the plane (a convex set is then the
    plane itself: every horizontal CoM position is held)."""
    return region.status == "unbounded" and spans_plane(region.rays)


def unclipped(poly: ConvexPolygon) -> ConvexPolygon:
    """A superset of the set ``poly`` was clipped from by an axis-aligned window: ``poly``'s
    half-planes without the axis-aligned ones at its bounding box (where a window's edges lie; a
    true edge dropped with them only enlarges the set)."""
    V = np.asarray(poly.vertices, dtype=float).reshape(-1, 2)
    N, h = np.asarray(poly.normals, dtype=float), np.asarray(poly.offsets, dtype=float)
    axis = np.isclose(np.abs(N), 1.0, rtol=0, atol=1e-12).any(axis=1)
    extreme = np.isclose(h, np.max(V @ N.T, axis=0), rtol=0, atol=1e-9 * max(1.0, float(np.abs(V).max())))
    keep = ~(axis & extreme)
    return ConvexPolygon.from_halfplanes(N[keep], h[keep]) if keep.any() else ConvexPolygon.plane()


def region_margin_bounds(region, com: object) -> tuple[float, float]:
    """``(lower, upper)`` bounds (m) of the CoM's signed margin in the region, computed on its
    ``inner`` and ``outer`` sets (equal for polyhedral cones; signed distance is monotone under
    inclusion, so ``inner ⊆ region ⊆ outer`` brackets it).

    Unbounded regions are never measured against a clipping window: the whole plane has margin
    ``inf``, and an unbounded region given by a bounded, clipped ``outer`` (exact cones clip to a
    100 m square) takes its upper bound from :func:`unclipped` ``outer``. The lower bound from
    the clipped ``inner`` is valid as it is (a subset of the region)."""
    c = np.asarray(com, dtype=float).reshape(-1)[:2]
    if region.is_empty:
        return -math.inf, -math.inf
    if is_whole_plane(region):
        return math.inf, math.inf
    outer = region.outer
    if region.status == "unbounded" and outer.is_bounded:
        outer = unclipped(outer)
    return float(polygon_margin(region.inner, c)), float(polygon_margin(outer, c))


def _json_number(x, path: str, infinite: dict):
    """A finite float, or ``None`` with ``infinite[path]`` set to ``"inf"`` / ``"-inf"`` (JSON has no
    infinities)."""
    if x is None:
        return None
    x = float(x)
    if math.isfinite(x):
        return x
    infinite[path] = "inf" if x > 0 else "-inf"
    return None


def _direction_text(rays: np.ndarray) -> str:
    return ", ".join(f"({r[0]:.3f}, {r[1]:.3f})" for r in np.where(np.abs(rays) < 5e-4, 0.0, rays))


@dataclass(frozen=True, eq=False)
class Analysis:
    """The equilibrium region of ``body`` under gravity and its CoM's place in it.

    ``region`` an :class:`stance3d.ExactSection` (``friction="exact"``: certified ``inner`` and
    ``outer``) or a polyhedral :class:`stance3d.CrossSection` (``edges`` edges);
    ``support_polygon`` the classical rule; ``status`` ``"empty" | "point" | "segment" | "polygon"
    | "unbounded"``; ``rays`` ``(r, 2)`` the region's recession directions (unit, world x-y; empty
    when bounded); ``inside`` whether the CoM is in the region (``None``: within the exact bounds'
    band, undecided); ``margin`` the CoM's signed distance to the region's boundary (m, positive
    inside, ``-inf`` for an empty region, ``inf`` when the region is the whole plane; for exact
    cones the certified lower bound, ``margin_bounds`` both bounds); ``area`` and
    ``support_area`` m² (``area`` ``inf`` when unbounded, never a clipping window's), ``area_ratio``
    their ratio (``inf`` unbounded, ``None`` when the support polygon has no area); ``seconds`` the
    time the region took, ``first_seconds`` the first call's time in the process when it was
    timed separately (it includes numba's compilation of the kernels, or loading them from numba's
    cache, or, in a fresh install, running them interpreted while the background warm-up compiles
    them: :mod:`stance2d.jit`; a second call made before that warm-up is done is interpreted
    too).

    With ``torque_limits`` (:func:`analyse`): ``region`` is the region with actuation (friction
    and joint torques, :mod:`robots.actuation`), ``friction_region`` the friction-only one,
    ``force_limits`` the :class:`stance3d.ForceLimits` used, and ``binding`` per boundary edge of
    the region (edge ``i`` from vertex ``i`` to vertex ``i + 1``; of ``region.inner`` for exact
    cones, labelled by the torque rows' multipliers of the native solve nearest each edge's
    normal, :func:`stance3d.exact.limited.exact_binding`, or -- for an exact region bracketed by
    polyhedral cones, one unbounded with the limits -- by the LPs of 32-edge inscribed cones in
    those normals) the name of the joint whose torque limit binds there, ``"friction"``, or
    ``"unknown"`` where that LP failed."""

    body: Body
    friction: str
    edges: int | None
    region: object
    support_polygon: object
    status: str
    rays: np.ndarray
    inside: bool | None
    margin: float
    margin_bounds: tuple[float, float]
    area: float
    support_area: float
    area_ratio: float | None
    seconds: float
    first_seconds: float | None = None
    friction_region: object = None
    binding: tuple[str, ...] | None = None
    force_limits: ForceLimits | None = None
    # with analyse(disturbance=W): the robust analysis (robots.robustness), else None
    disturbance: object = None
    robust: object = None

    @property
    def robust_region(self):
        """The :class:`stance3d.RobustRegion3` of ``disturbance`` (``None`` without one)."""
        return None if self.robust is None else self.robust.region

    @property
    def robust_inside(self) -> bool | None:
        """Whether the CoM holds every wrench of ``disturbance`` (``None``: undecided, or no
        disturbance given)."""
        return None if self.robust is None else self.robust.inside

    @property
    def robust_margin(self) -> float | None:
        """Signed distance (m) of the CoM to the robust region, positive inside."""
        return None if self.robust is None else self.robust.margin

    @property
    def disturbance_scale(self) -> float | None:
        """The largest ``s``: the CoM holds ``nominal + s (W - nominal)`` (for limb disturbances at
        ``qd = 0``: the limbs may accelerate ``s`` times the given bounds here)."""
        return None if self.robust is None else self.robust.scale

    @property
    def max_robust_height(self) -> tuple | None:
        """``(point (3,), height)`` of the highest robust CoM (``(None, -inf)`` when empty)."""
        return None if self.robust is None else self.robust.max_height

    @property
    def robust_summary(self) -> str:
        """One sentence on the robust verdict, or ``""`` without a disturbance."""
        if self.robust is None:
            return ""
        height = self.robust.max_height[1]
        if self.robust_region.is_empty:
            return "Robust region empty: no CoM position holds every wrench of the disturbance."
        state = {True: "holds", False: "does NOT hold",
                 None: "may or may not hold (undecided)"}[self.robust_inside]
        s = self.disturbance_scale
        scale = ("any scale" if s == math.inf else "not even the nominal wrench" if s == -math.inf
                 else f"{s:.4g} times the disturbance")
        top = "unbounded" if not math.isfinite(height) else f"{height:.4f} m"
        return (f"The CoM {state} the disturbance (robust margin {self.robust_margin:.4g} m); "
                f"it holds {scale}; highest robust CoM {top}.")

    def robust_slice(self):
        """The robust region's horizontal slice at the CoM's height (a stance2d ConvexPolygon;
        ``None`` without a disturbance)."""
        return None if self.robust is None else self.robust_region.slice(float(self.body.com[2]))

    def _robust_dict(self, inf: dict) -> dict:
        R, W = self.robust.region, self.disturbance
        point, height = self.robust.max_height

        def num(x, name):
            return _json_number(x, f"robust.{name}", inf)

        return {"status": R.status, "inside": self.robust_inside, "margin": num(self.robust_margin, "margin"),
                "disturbance_scale": num(self.disturbance_scale, "disturbance_scale"),
                "scale_status": self.robust.scale_status, "max_height": num(height, "max_height"),
                "max_height_point": None if point is None else point.tolist(),
                "volume": num(R.volume, "volume"),
                "hausdorff_bound": num(R.hausdorff_bound, "hausdorff_bound"),
                "generators": len(W.generators) if W.is_zonotope else None,
                "wrenches": len(W.vertices), "weight": W.weight,
                "region_vertices": R.outer.vertices.tolist(), "seconds": self.robust.seconds,
                "summary": self.robust_summary}

    def _robust_lines(self) -> list[str]:
        R, W = self.robust_region, self.disturbance
        point, height = self.max_robust_height
        kind = (f"zonotope of {len(W.generators)} generators" if W.is_zonotope
                else f"{len(W.vertices)} wrenches")
        inside = {True: "yes", False: "NO", None: "undecided"}[self.robust_inside]
        s = self.disturbance_scale
        top = ("unbounded" if not math.isfinite(height) or point is None
               else f"{height:.4f} m at ({point[0]:.4f}, {point[1]:.4f})")
        return ["", f"robust region ({kind}): {R.status}",
                f"  volume          {R.volume:.6g} m³",
                f"  robust inside   {inside}",
                f"  robust margin   {self.robust_margin:.6g} m",
                f"  disturbance scale {s:.6g}"
                + ("" if self.robust.scale_status == "held" else f"  ({self.robust.scale_status})"),
                f"  highest robust CoM {top}",
                f"  time            {self.robust.seconds * 1e3:.1f} ms", "", self.robust_summary]

    @property
    def is_empty(self) -> bool:
        return self.status == "empty"

    @property
    def is_whole_plane(self) -> bool:
        """The region is the whole plane: no horizontal CoM position loses balance."""
        return is_whole_plane(self.region)

    @property
    def balanced(self) -> bool:
        """The CoM is certainly held (what ``stancelab analyse --check`` asks)."""
        return self.inside is True and not self.is_empty

    @property
    def summary(self) -> str:
        """One plain sentence: balanced or not, and why (and a warning first when no contact is
        within ``GAP_TOL`` of the terrain)."""
        if not np.any(self.body.touching):
            return (f"Warning: no contact is within {GAP_TOL * 1e3:g} mm of the terrain; the region is that "
                    f"of the terrain points under the feet. {self._verdict}")
        return self._verdict

    @property
    def _verdict(self) -> str:
        b = self.body
        where = f"{b.name} on {b.terrain.spec}"
        if self.is_empty:
            tilt = np.degrees(np.arccos(np.clip(b.stance.normals[:, 2], -1, 1)))
            angle = np.degrees(np.arctan(b.stance.mu))
            why = ""
            if np.all(tilt > angle):
                why = (f" (every contact's normal is tilted {tilt.min():.1f}° or more, steeper than its "
                       f"friction angle atan(mu) = {angle.max():.1f}°)")
            reason = _empty_reason(self.region)
            if reason:
                why = f" ({reason})"
            return f"The region is empty: no CoM position lets the contacts hold {where}{why}."
        if self.is_whole_plane:
            return (f"{where}: balanced; the region is the whole plane (unbounded in every direction), "
                    "so no horizontal CoM position loses balance.")
        if self.inside is None:
            return (f"{where}: the CoM is within {abs(self.margin):.2g} m of the region's boundary, "
                    "inside the exact bounds' band (undecided).")
        state = "balanced" if self.inside else "NOT balanced"
        rel = "inside" if self.inside else "outside"
        shape = " (the region is unbounded)" if self.status == "unbounded" else ""
        return f"{where}: {state}; the CoM is {abs(self.margin):.4g} m {rel} the region's boundary{shape}."

    def to_dict(self) -> dict:
        """Plain JSON-ready data: lists, strings, booleans and finite floats. JSON has no
        infinities, so an infinite value (an empty region's margin ``-inf``, an unbounded area
        ``inf``) is written as ``null`` and named in ``"infinite"``, ``{field: "inf" | "-inf"}``
        (``"margin_bounds.0"`` for an entry of a list); a ``null`` not named there means "not
        applicable" (e.g. ``area_ratio`` without a support polygon area, ``edges`` for exact
        cones). ``region_vertices`` are the certified inner set's, ``outer_vertices`` the outer
        bound's (both clipped to a window when the region is unbounded: ``region_rays`` are then its
        recession directions, and ``area`` is infinite)."""
        b, region, inf = self.body, self.region, {}
        out = {
            "robot": b.name, "terrain": b.terrain.spec, "mass": b.mass, "com": b.com.tolist(),
            "configuration": b.configuration, "placed": b.placed, "q": b.q.tolist(),
            "friction": self.friction, "edges": self.edges,
            "contacts": [{"name": n, "frame": f, "position": p.tolist(), "normal": nn.tolist(),
                          "mu": float(m), "gap": float(g)}
                         for n, f, p, nn, m, g in zip(b.contact_names, b.contact_frames, b.stance.positions,
                                                      b.stance.normals, b.stance.mu, b.gaps, strict=True)],
            "status": self.status, "whole_plane": self.is_whole_plane, "inside": self.inside,
            "balanced": self.balanced, "margin": _json_number(self.margin, "margin", inf),
            "margin_bounds": [_json_number(m, f"margin_bounds.{i}", inf)
                              for i, m in enumerate(self.margin_bounds)],
            "area": _json_number(self.area, "area", inf),
            "support_area": _json_number(self.support_area, "support_area", inf),
            "area_ratio": _json_number(self.area_ratio, "area_ratio", inf),
            "region_vertices": [] if region.is_empty else region.inner.vertices.tolist(),
            "region_rays": self.rays.tolist(),
            "outer_vertices": [] if region.is_empty else region.outer.vertices.tolist(),
            "support_polygon_vertices": self.support_polygon.vertices.tolist(),
            "hausdorff_bound": (0.0 if self.friction == "polyhedral"  # polyhedral sections are exact
                                else _json_number(region.hausdorff_bound, "hausdorff_bound", inf)),
            "seconds": self.seconds, "first_seconds": self.first_seconds, "summary": self.summary,
        }
        if self.friction == "exact":
            out["converged"] = bool(region.converged)
        if self.force_limits is not None:
            fr = self.friction_region
            out["torque_limited"] = True
            out["friction_region_vertices"] = [] if fr.is_empty else fr.inner.vertices.tolist()
            out["binding"] = list(self.binding or ())
            out["empty_reason"] = _empty_reason(region)
        if self.robust is not None:
            out["robust"] = self._robust_dict(inf)
        out["infinite"] = inf
        return out

    def to_json(self, indent: int | None = 2) -> str:
        """:meth:`to_dict` as JSON text (UTF-8 characters such as ° kept, not escaped)."""
        return json.dumps(self.to_dict(), indent=indent, ensure_ascii=False, allow_nan=False)

    def _region_lines(self) -> list[str]:
        if self.status != "unbounded":
            return [f"  area            {self.area:.6g} m²"]
        if self.is_whole_plane:
            return ["  area            unbounded: the whole plane"]
        return [f"  area            unbounded, along {_direction_text(self.rays)}"]

    def _margin_line(self) -> str:
        lo, hi = self.margin_bounds
        if self.is_whole_plane:
            return "  margin          inf (the region is the whole plane)"
        text = f"  margin          {self.margin:.6g} m"
        if hi != lo:
            text += f"  (bounds {lo:.6g} .. {hi:.6g})" if math.isfinite(hi) else "  (a lower bound)"
        return text

    def _time_line(self) -> str:
        text = f"  time            {self.seconds * 1e3:.1f} ms"
        if self.first_seconds is not None:
            # the first call compiled, loaded or interpreted the kernels (stance2d.jit); in a fresh
            # install the second may still be interpreted, so it is not called warm
            text += f" (the second call in this process; the first took {self.first_seconds * 1e3:.1f} ms)"
        return text

    def table(self) -> str:
        """The analysis as a small text table: contacts, then the region's figures."""
        b = self.body
        lines = [f"{b.name}  mass {b.mass:.3f} kg  terrain {b.terrain.spec}  configuration {b.configuration}",
                 "", f"{'contact':<26} {'x':>8} {'y':>8} {'z':>8}  {'normal':>22}  {'mu':>5} {'gap (m)':>9}"]
        for n, p, nn, m, g in zip(b.contact_names, b.stance.positions, b.stance.normals, b.stance.mu, b.gaps,
                                  strict=True):
            flag = "" if abs(g) <= GAP_TOL else "  <- not touching"
            nn = np.where(nn == 0, 0.0, nn)  # no "-0.000"
            lines.append(f"{n:<26} {p[0]:8.4f} {p[1]:8.4f} {p[2]:8.4f}  "
                         f"({nn[0]:6.3f},{nn[1]:6.3f},{nn[2]:6.3f})  {m:5.2f} {g:9.2e}{flag}")
        far = int(np.sum(np.abs(b.gaps) > GAP_TOL))
        if far:
            lines.append(f"note: {far} contact(s) more than {GAP_TOL * 1e3:g} mm from the terrain are "
                         "analysed at the terrain point under them")
        fr = "exact cones" if self.friction == "exact" else f"polyhedral cones, {self.edges} edges"
        if self.friction == "exact":
            fr += f", certified to {self.region.hausdorff_bound:.1e} m"
        inside = {True: "yes", False: "NO", None: "undecided"}[self.inside]
        if self.area_ratio is None:
            ratio = "n/a (support polygon has no area)"
        else:
            ratio = "inf (unbounded region)" if math.isinf(self.area_ratio) else f"{self.area_ratio:.4f}"
        lines += ["", f"region ({fr}): {self.status}", *self._region_lines(),
                  f"  support polygon {self.support_area:.6g} m²", f"  area ratio      {ratio}",
                  f"com               ({b.com[0]:.4f}, {b.com[1]:.4f}, {b.com[2]:.4f}) m",
                  f"  inside          {inside}", self._margin_line(), self._time_line()]
        if self.force_limits is not None:
            fr = self.friction_region
            lines += [f"  friction only   {fr.area:.6g} m² (joint torques cut it to "
                      f"{self.area / fr.area if fr.area > 0 else 0.0:.1%})",
                      f"  binding         {', '.join(_runs(self.binding or ())) or 'none'}"]
        lines += ["", self.summary]
        if self.robust is not None:
            lines += self._robust_lines()
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()

    @property
    def title(self) -> str:
        fr = "exact" if self.friction == "exact" else f"polyhedral {self.edges}"
        return f"{self.body.name} on {self.body.terrain.spec}, mu {self.body.stance.mu.max():g}, {fr} cones"

    def _drawing(self) -> dict:
        b = self.body
        return dict(stance=b.stance, com=b.com, region=self.region, support_polygon=self.support_polygon,
                    title=self.title, labels=list(b.contact_names), edges=self.edges, margin=self.margin,
                    uphill=True)

    def plot(self, ax=None, **style):
        """Top view (matplotlib axes): feet, cone footprints (``edges``-gons for polyhedral cones),
        region, support polygon, the CoM and its margin circle."""
        from .plot import top_view

        return top_view(**{**self._drawing(), **style}, ax=ax)

    def scene(self, **style):
        """3D ``trimesh.Scene``: terrain, feet, friction cones, CoM and the equilibrium prism."""
        from .scene import scene

        b = self.body
        return scene(b.terrain.mesh, b.stance, b.com, self.region, **style)

    def save_pictures(self, stem, robot=True) -> list:
        """Write ``STEM-top.png`` and ``STEM-scene.glb`` (the name's dots kept); returns their paths.
        ``robot``: put the robot's meshes in the ``.glb`` (``True``: the catalog's geometry, see
        :func:`robots.visual.body_drawing`; a :class:`robots.visual.RobotDrawing`; ``False``: none)."""
        from pathlib import Path

        from .plot import save_top_view
        from .scene import export_glb

        b, stem = self.body, Path(stem)
        if robot is True:
            from .visual import body_drawing

            robot = body_drawing(b)
        extra = {} if self.robust is None else {"robust": self.robust_slice()}
        png = save_top_view(stem.with_name(stem.name + "-top.png"), **self._drawing(), **extra)
        glb = export_glb(stem.with_name(stem.name + "-scene.glb"), b.terrain.mesh, b.stance, b.com,
                         self.region, robot=robot or None,
                         **({} if self.robust is None else {"robust": self.robust_region.outer}))
        return [Path(png), Path(glb)]

    def view(self, **options):
        """The 3D view (:func:`robots.view.view`): a :class:`robots.view.View` of the robot on its
        terrain with contacts, cones, CoM and region; ``.html()`` / ``.save(path)`` a
        self-contained page, ``.show()`` a live meshcat viewer, shown inline in a notebook. With a
        disturbance the region drawn is the robust polytope (``region=`` overrides it)."""
        from .view import view

        R = self.robust_region
        if R is not None and R.outer.is_bounded and not R.is_empty:
            options.setdefault("region", R)
        return view(self, **options)

    def __repr__(self) -> str:
        return (f"Analysis({self.body.name!r}, {self.friction}, {self.status}, inside={self.inside}, "
                f"margin={self.margin:.4g} m)")


BINDING_EDGES = 32  # polyhedral cones whose LPs label the binding joints of an exact region


def _empty_reason(region) -> str:
    stats = getattr(region, "stats", None) or {}
    return str(stats.get("empty_reason", ""))


def _runs(labels) -> list[str]:
    """Consecutive equal labels merged: ``["a", "a", "b"]`` -> ``["a (2 edges)", "b"]``."""
    out: list[list] = []
    for lab in labels:
        if out and out[-1][0] == lab:
            out[-1][1] += 1
        else:
            out.append([lab, 1])
    return [f"{lab} ({n} edges)" if n > 1 else lab for lab, n in out]


def _edge_normals(poly: ConvexPolygon) -> np.ndarray:
    """Outward unit normals of the edges ``V[i] -> V[i+1]`` of a counter-clockwise polygon."""
    V = np.asarray(poly.vertices, dtype=float)
    if len(V) < 2:
        return np.zeros((0, 2))
    e = np.roll(V, -1, axis=0) - V
    n = np.column_stack([e[:, 1], -e[:, 0]])
    return n / np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]


def parse_friction(spec: str) -> tuple[str, int | None]:
    """The command line's ``"exact"``, ``"polyhedral"`` or ``"polyhedral:N"`` -> ``(friction,
    edges)`` (``edges`` ``None`` for exact cones, 8 for a bare ``"polyhedral"``)."""
    s = str(spec).strip().lower()
    if s == "exact":
        return "exact", None
    if s == "polyhedral":
        return "polyhedral", DEFAULT_EDGES
    if s.startswith("polyhedral:"):
        tail = s.split(":", 1)[1]
        if tail.isdigit() and int(tail) >= 3:
            return "polyhedral", int(tail)
        raise RobotError(f"friction {spec!r}: the number of edges must be an integer >= 3, got {tail!r}")
    raise RobotError(f"friction {spec!r}: expected 'exact', 'polyhedral' or 'polyhedral:N'")


def analyse(body: Body, friction: str = "exact", edges: int | None = None, tol: float | None = None,
            method: str | None = None, torque_limits: object = None, disturbance=None) -> Analysis:
    """Region, support polygon, and the CoM's margin for a :class:`~robots.lump.Body`.

    ``friction``: ``"exact"`` (quadratic cones, certified to ``tol`` metres, default 1e-6) or
    ``"polyhedral"`` (``edges`` inscribed edges, default 8, by ``method``, default ``"shadow"``;
    ``tol`` is then the projection method's tolerance).
    The edge count is given once, as ``edges`` (``"polyhedral:N"`` is the command line's form and
    is refused here); an argument of the other friction model is refused
    (:func:`stance3d.cross_section`). A body none of whose contacts is within ``REACH_TOL`` (5 cm)
    of the terrain is refused: its region would describe feet in the air.
    ``torque_limits``: ``True`` (the model's ``effortLimit``), a scalar or per-joint array (N m),
    or ``None`` (friction only): the region then also keeps every actuated joint's static torque
    within its limit at ``body.q`` (:func:`robots.actuation.torque_limits`, which says what is
    held fixed), ``friction_region`` is the friction-only one and ``binding`` names the joint
    (or ``"friction"``) along each boundary edge.
    ``disturbance``: a :class:`stance3d.WrenchSet` in newtons (e.g. :func:`robots.limb_disturbance`):
    the analysis also gives the robust region, verdict, margin, disturbance scale and highest
    robust CoM (:mod:`robots.robustness`; friction only, whatever ``torque_limits``)."""
    if not isinstance(body, Body):
        raise RobotError(f"analyse needs a robots.Body (from robots.lump), got {type(body).__name__}")
    if isinstance(friction, str) and friction.strip().lower().startswith("polyhedral:"):
        raise RobotError(f"analyse: friction={friction!r}: give the edge count as edges=N, with "
                         "friction='polyhedral' (the 'polyhedral:N' form is the command line's)")
    if friction not in FRICTIONS:
        raise RobotError(f"analyse: friction must be 'exact' or 'polyhedral', got {friction!r}")
    if np.all(np.abs(body.gaps) > REACH_TOL):
        worst = float(np.min(np.abs(body.gaps)))
        hint = ("the terrain is out of the legs' reach even with the robot placed on it" if body.placed
                else "place the robot on the terrain (place=True, --place) or choose one its feet reach")
        raise RobotError(f"{body.name} on {body.terrain.spec}: no contact touches the terrain (the nearest "
                         f"is {worst:.3g} m from it, more than {REACH_TOL:g} m), so there is no stance to "
                         f"analyse; {hint}")
    limits = None
    if torque_limits is not None and torque_limits is not False:
        from .actuation import torque_limits as _torque_limits

        limits = _torque_limits(body, None if torque_limits is True else torque_limits)
    options = dict(friction=friction, edges=edges, method=method, tol=tol)
    t0 = time.perf_counter()
    region = cross_section(body.stance, **options)
    seconds = time.perf_counter() - t0
    friction_region, binding = None, None
    if limits is not None:
        from .actuation import weight

        friction_region = region
        wrench = Wrench3(force=weight(body))
        region = cross_section(body.stance, wrench=wrench, force_limits=limits, **options)
        # exact cones: labels from the limit rows' multipliers of the native solves (the row
        # with the largest multiplier at the solved direction nearest each inner edge's normal,
        # stance3d.exact.limited.exact_binding); a section bracketed by polyhedral cones instead
        # (unbounded with the limits) has none, and is labelled by the LPs of 32-edge inscribed
        # cones; polyhedral cones: the section's own LPs
        poly = region.inner
        binding = ()
        if not poly.is_empty and poly.is_bounded:
            normals = _edge_normals(poly)
            if friction == "exact" and "row_binding" in region.stats:
                binding = tuple(exact_binding(region, normals))
            else:
                ne = BINDING_EDGES if friction == "exact" else region.edges
                binding = tuple(binding_limits(body.stance, limits, normals, wrench=wrench, edges=ne,
                                               cone="inscribed"))
    sp = support_polygon(body.stance)
    lo, hi = region_margin_bounds(region, body.com)
    status = region.status
    inside = False if region.is_empty else {1: True, -1: False}.get(com_verdict(region, body.com))
    area = math.inf if status == "unbounded" else float(region.area)
    ratio = None if sp.area <= 0 else (math.inf if math.isinf(area) else area / sp.area)
    rays = np.asarray(region.rays, dtype=float).reshape(-1, 2)
    n = region.edges if friction == "polyhedral" else None
    robust = None
    if disturbance is not None:
        from .robustness import robust_analysis

        robust = robust_analysis(body, disturbance, friction, n, tol)
    return Analysis(body, friction, n, region, sp, status, rays, inside, lo, (lo, hi), area, float(sp.area),
                    ratio, seconds, friction_region=friction_region, binding=binding, force_limits=limits,
                    disturbance=disturbance, robust=robust)


__all__ = ["FRICTIONS", "Analysis", "analyse", "com_verdict", "is_whole_plane", "parse_friction",
           "region_margin_bounds", "spans_plane"]
