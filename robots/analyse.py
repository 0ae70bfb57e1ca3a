"""The analysis a user installs stancelab for: a body's equilibrium region against its support
polygon, and how far its CoM is from losing balance."""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass

import numpy as np

from stance2d import ConvexPolygon
from stance3d import ExactSection, cross_section, margin_bounds, support_polygon

from .catalog import RobotError
from .lump import GAP_TOL, Body


@dataclass(frozen=True, eq=False)
class Analysis:
    """The equilibrium region of ``body`` under gravity and its CoM's place in it.

    ``region`` an :class:`stance3d.ExactSection` (``friction="exact"``: certified ``inner`` and
    ``outer``) or a polyhedral :class:`stance3d.CrossSection`; ``support_polygon`` the classical
    rule; ``status`` ``"empty" | "point" | "segment" | "polygon" | "unbounded"``; ``inside`` whether
    the CoM is in the region (``None``: within the exact bounds' band, undecided); ``margin`` the
    CoM's signed distance to the region's boundary (m, positive inside; for exact cones the
    certified lower bound, ``margin_bounds`` both bounds); ``area`` and ``support_area`` m²,
    ``area_ratio`` their ratio (``inf`` unbounded, ``None`` when the support polygon has no
    area); ``seconds`` the time the region took."""

    body: Body
    friction: str
    edges: int | None
    region: ConvexPolygon | ExactSection
    support_polygon: ConvexPolygon
    status: str
    inside: bool | None
    margin: float
    margin_bounds: tuple[float, float]
    area: float
    support_area: float
    area_ratio: float | None
    seconds: float

    @property
    def is_empty(self) -> bool:
        return self.status == "empty"

    @property
    def summary(self) -> str:
        """One plain sentence: balanced or not, and why."""
        b = self.body
        where = f"{b.name} on {b.terrain.spec}"
        if self.is_empty:
            tilt = np.degrees(np.arccos(np.clip(b.stance.normals[:, 2], -1, 1)))
            angle = np.degrees(np.arctan(b.stance.mu))
            why = ""
            if np.all(tilt > angle):
                why = (f" (every contact's normal is tilted {tilt.min():.1f}° or more, steeper than its "
                       f"friction angle atan(mu) = {angle.max():.1f}°)")
            return f"The region is empty: no CoM position lets the contacts hold {where}{why}."
        if self.inside is None:
            return (f"{where}: the CoM is within {abs(self.margin):.2g} m of the region's boundary, "
                    "inside the exact bounds' band (undecided).")
        state = "balanced" if self.inside else "NOT balanced"
        rel = "inside" if self.inside else "outside"
        return (f"{where}: {state}; the CoM is {abs(self.margin):.4g} m {rel} the region's boundary.")

    def to_dict(self) -> dict:
        """Plain JSON-ready data (lists and floats; infinities as strings)."""
        b = self.body

        def num(x):
            if x is None:
                return None
            x = float(x)
            return x if math.isfinite(x) else ("inf" if x > 0 else "-inf")

        region = self.region
        poly = region.inner if isinstance(region, ExactSection) else region
        out = {
            "robot": b.name, "terrain": b.terrain.spec, "mass": b.mass, "com": b.com.tolist(),
            "configuration": b.configuration, "friction": self.friction, "edges": self.edges,
            "contacts": [{"name": n, "frame": f, "position": p.tolist(), "normal": nn.tolist(),
                          "mu": float(m), "gap": float(g)}
                         for n, f, p, nn, m, g in zip(b.contact_names, b.contact_frames, b.stance.positions,
                                                      b.stance.normals, b.stance.mu, b.gaps, strict=True)],
            "status": self.status, "inside": self.inside, "margin": num(self.margin),
            "margin_bounds": [num(m) for m in self.margin_bounds], "area": num(self.area),
            "support_area": num(self.support_area), "area_ratio": num(self.area_ratio),
            "region_vertices": poly.vertices.tolist(), "region_rays": poly.rays.tolist(),
            "support_polygon_vertices": self.support_polygon.vertices.tolist(),
            "seconds": self.seconds, "summary": self.summary,
        }
        if isinstance(region, ExactSection):
            out["outer_vertices"] = region.outer.vertices.tolist()
            out["hausdorff_bound"] = num(region.hausdorff_bound)
            out["converged"] = bool(region.converged)
        return out

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent)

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
        if isinstance(self.region, ExactSection):
            fr += f", certified to {self.region.hausdorff_bound:.1e} m"
        inside = {True: "yes", False: "NO", None: "undecided"}[self.inside]
        ratio = "n/a (support polygon has no area)" if self.area_ratio is None else f"{self.area_ratio:.4f}"
        lo, hi = self.margin_bounds
        lines += ["", f"region ({fr}): {self.status}",
                  f"  area            {self.area:.6g} m²", f"  support polygon {self.support_area:.6g} m²",
                  f"  area ratio      {ratio}",
                  f"com               ({b.com[0]:.4f}, {b.com[1]:.4f}, {b.com[2]:.4f}) m",
                  f"  inside          {inside}",
                  f"  margin          {self.margin:.6g} m"
                  + (f"  (bounds {lo:.6g} .. {hi:.6g})" if hi != lo else ""),
                  f"  time            {self.seconds * 1e3:.1f} ms", "", self.summary]
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()

    @property
    def title(self) -> str:
        fr = "exact" if self.friction == "exact" else f"polyhedral {self.edges}"
        return f"{self.body.name} on {self.body.terrain.spec}, mu {self.body.stance.mu.max():g}, {fr} cones"

    def plot(self, ax=None, **style):
        """Top view (matplotlib axes): feet, cone footprints, region, support polygon, CoM."""
        from .plot import top_view

        b = self.body
        return top_view(b.stance, b.com, self.region, self.support_polygon, ax=ax, title=self.title,
                        labels=list(b.contact_names), **style)

    def scene(self, **style):
        """3D ``trimesh.Scene``: terrain, feet, friction cones, CoM and the equilibrium prism."""
        from .scene import scene

        b = self.body
        return scene(b.terrain.mesh, b.stance, b.com, self.region, **style)

    def save_pictures(self, stem, robot=True) -> list:
        """Write ``STEM-top.png`` and ``STEM-scene.glb``; returns their paths. ``robot``: put the
        robot's meshes in the ``.glb`` (``True``: the catalog's geometry, see
        :func:`robots.visual.body_drawing`; a :class:`robots.visual.RobotDrawing`; ``False``: none)."""
        from pathlib import Path

        from .plot import save_top_view
        from .scene import export_glb

        b, stem = self.body, Path(stem)
        png = save_top_view(stem.with_name(stem.name + "-top.png"), b.stance, b.com, self.region,
                            self.support_polygon, title=self.title, labels=list(b.contact_names))
        if robot is True:
            from .visual import body_drawing

            robot = body_drawing(b)
        glb = export_glb(stem.with_name(stem.name + "-scene.glb"), b.terrain.mesh, b.stance, b.com,
                         self.region, robot=robot or None)
        return [Path(png), Path(glb)]

    def view(self, **options):
        """The 3D view (:func:`robots.view.view`): a :class:`robots.view.View` of the robot on its
        terrain with contacts, cones, CoM and region; ``.html()`` / ``.save(path)`` a
        self-contained page, ``.show()`` a live meshcat viewer, shown inline in a notebook."""
        from .view import view

        return view(self, **options)

    def __repr__(self) -> str:
        return (f"Analysis({self.body.name!r}, {self.friction}, {self.status}, inside={self.inside}, "
                f"margin={self.margin:.4g} m)")


def parse_friction(spec: str) -> tuple[str, int | None]:
    """``"exact"``, ``"polyhedral"`` or ``"polyhedral:N"`` -> (friction, edges)."""
    s = str(spec).strip().lower()
    if s == "exact":
        return "exact", None
    if s == "polyhedral":
        return "polyhedral", 8
    if s.startswith("polyhedral:"):
        tail = s.split(":", 1)[1]
        if tail.isdigit() and int(tail) >= 3:
            return "polyhedral", int(tail)
        raise RobotError(f"friction {spec!r}: the number of edges must be an integer >= 3, got {tail!r}")
    raise RobotError(f"friction {spec!r}: expected 'exact', 'polyhedral' or 'polyhedral:N'")


def analyse(body: Body, friction: str = "exact", edges: int = 8, tol: float = 1e-6,
            method: str = "shadow") -> Analysis:
    """Region, support polygon, and the CoM's margin for a :class:`~robots.lump.Body`.

    ``friction``: ``"exact"`` (quadratic cones, certified to ``tol`` metres) or ``"polyhedral"``
    (``edges`` inscribed edges; ``"polyhedral:N"`` also accepted), by ``method``."""
    if not isinstance(body, Body):
        raise RobotError(f"analyse needs a robots.Body (from robots.lump), got {type(body).__name__}")
    kind, n = parse_friction(friction)
    if kind == "polyhedral" and ":" not in str(friction):
        n = edges
    t0 = time.perf_counter()
    if kind == "exact":
        region = cross_section(body.stance, friction="exact", tol=tol)
        status = region.status
    else:
        region = cross_section(body.stance, friction="polyhedral", edges=n, method=method)
        status = region.status
    seconds = time.perf_counter() - t0
    sp = support_polygon(body.stance)
    c = body.com[:2]
    lo, hi = margin_bounds(region, c)
    if isinstance(region, ExactSection):
        code = region.contains(c)
        inside = {1: True, -1: False}.get(int(code))
        area = region.area
    else:
        inside = bool(region.contains(c))
        area = region.area
    inside = False if status == "empty" else inside
    ratio = None if sp.area <= 0 else (math.inf if not math.isfinite(area) else area / sp.area)
    return Analysis(body, kind, n, region, sp, status, inside, float(lo), (float(lo), float(hi)),
                    float(area), float(sp.area), ratio, seconds)


__all__ = ["Analysis", "analyse", "parse_friction"]
