"""3D scenes of a stance on its terrain with its equilibrium prism (trimesh, world metres, z up).

The scene holds the terrain, each contact as a sphere with its Coulomb cone (apex at the contact,
opening along the normal with half-angle ``atan(mu)``), the CoM as a sphere coloured by whether it
lies in the region (see :func:`robots.analyse.com_verdict`), and the equilibrium prism: the region of
horizontal CoM positions extruded vertically. Geometry is stored in world coordinates (every node
transform is the identity), so a mesh's vertices are where it is drawn -- except the robot's parts
(:func:`add_robot`), which keep their own frames and carry their placement ``oMg`` as the node
transform, as glTF viewers expect of an articulated model.
"""

from __future__ import annotations

import pathlib

import numpy as np
import trimesh
from trimesh.visual import TextureVisuals
from trimesh.visual.material import PBRMaterial

from stance2d import ConvexPolygon
from stance3d import Stance, tangent_frame

from .analyse import com_verdict
from .plot import Region, as_window, box_polygon, region_is_unbounded

# RGBA, 0-255; translucent ones are blended by glTF viewers (alphaMode BLEND)
TERRAIN_RGBA = (165, 165, 165, 255)
CONTACT_RGBA = (30, 90, 220, 255)
CONE_RGBA = (255, 140, 0, 90)
PRISM_RGBA = (70, 130, 230, 70)
ROBUST_RGBA = (240, 140, 30, 110)  # the robust polytope, apart from the prism
COM_RGBA = {1: (40, 170, 60, 255), 0: (255, 165, 0, 255), -1: (220, 40, 40, 255)}
MIN_CONE_MU = 0.01  # a frictionless contact's cone would have no volume: drawn as a needle instead


def paint(mesh: trimesh.Trimesh, rgba: tuple[int, int, int, int], name: str) -> trimesh.Trimesh:
    """Give ``mesh`` one PBR colour (translucent when alpha < 255), in place; returns it."""
    mesh.visual = TextureVisuals(material=PBRMaterial(
        name=name, baseColorFactor=list(rgba), alphaMode="BLEND" if rgba[3] < 255 else "OPAQUE",
        doubleSided=rgba[3] < 255, metallicFactor=0.0, roughnessFactor=0.8))
    # the creation helpers' metadata (shape, radius, ...) describes the primitive before it was moved
    mesh.metadata = {"name": name}
    return mesh


def cone_mesh(position: np.ndarray, normal: np.ndarray, mu: float, length: float,
              sections: int = 48) -> trimesh.Trimesh:
    """The friction cone ``{p + s (n + mu r) : s in [0, length], |r| <= 1, r.n = 0}`` as a closed
    mesh: apex exactly at ``position`` ``(3,)``, axis along the unit ``normal`` ``(3,)``,
    half-angle ``atan(mu)`` (``atan(MIN_CONE_MU)`` for a smaller ``mu``), base rim the
    ``sections`` points ``p + length (n + mu (cos t t1 + sin t t2))`` of the top view's footprint.
    """
    p, n = np.asarray(position, dtype=float), np.asarray(normal, dtype=float)
    t1, t2 = tangent_frame(n[None])
    t = 2.0 * np.pi * np.arange(sections) / sections
    # built here rather than by transforming trimesh.creation.cone, whose face cleaning drops a
    # thin cone's base (triangles below its area tolerance) and leaves it open
    rim = p + length * (n + max(mu, MIN_CONE_MU) * (np.outer(np.cos(t), t1[0]) + np.outer(np.sin(t), t2[0])))
    verts = np.vstack([p, p + length * n, rim])
    i = 2 + np.arange(sections)
    j = 2 + (np.arange(sections) + 1) % sections
    # the rim runs counter-clockwise about n: (apex, j, i) faces away from the axis, (centre, i, j)
    # along +n, out of the base
    faces = np.vstack([np.column_stack([np.zeros(sections, int), j, i]),
                       np.column_stack([np.ones(sections, int), i, j])])
    return trimesh.Trimesh(verts, faces, process=False)


def convex_prism(vertices: np.ndarray, z_low: float, z_high: float) -> trimesh.Trimesh:
    """The vertical prism over a convex polygon's counter-clockwise ``vertices`` ``(n, 2)``
    (``n >= 3``, m) between heights ``z_low < z_high`` (m): side quads and top/bottom fans,
    faces wound outward."""
    v = np.asarray(vertices, dtype=float)
    n = len(v)
    pts = np.vstack([np.column_stack([v, np.full(n, z_low)]), np.column_stack([v, np.full(n, z_high)])])
    i = np.arange(n)
    j = (i + 1) % n
    fan = np.arange(1, n - 1)
    faces = np.vstack([
        np.column_stack([np.zeros(n - 2, int), fan + 1, fan]),  # bottom, seen from below
        np.column_stack([np.full(n - 2, n), n + fan, n + fan + 1]),  # top, seen from above
        np.column_stack([i, j, n + j]),  # sides: a ccw edge's outward normal is to its right
        np.column_stack([i, n + j, n + i]),
    ])
    return trimesh.Trimesh(pts, faces, process=False)


def prism_polygon(region: Region, window: tuple[float, float, float, float]) -> ConvexPolygon | None:
    """The set to extrude: the region's ``inner`` set (certainly balanced; a polyhedral section is
    its own), clipped to ``window`` ``(xmin, xmax, ymin, ymax)`` (m) when unbounded; ``None`` when
    empty."""
    if region.is_empty:
        return None
    poly = region.inner
    if region_is_unbounded(region) or not poly.is_bounded:
        poly = poly.intersection(box_polygon(window))
    return None if poly.is_empty or not len(poly.vertices) else poly


def prism_mesh(poly: ConvexPolygon, z_low: float, z_high: float, width: float) -> trimesh.Trimesh:
    """The prism over a bounded convex set between ``z_low`` and ``z_high`` (m): a vertical
    cylinder of radius ``width / 2`` for a point, a box ``width`` thick along a segment."""
    v = np.asarray(poly.vertices, dtype=float)
    if poly.dimension == 0:
        return trimesh.creation.cylinder(radius=width / 2, segment=[[*v[0], z_low], [*v[0], z_high]])
    if poly.dimension == 1:
        ends = v[[0, np.argmax(np.linalg.norm(v - v[0], axis=1))]]
        along = (ends[1] - ends[0]) / np.linalg.norm(ends[1] - ends[0])
        side = width / 2 * np.array([-along[1], along[0]])
        v = np.array([ends[0] - side, ends[1] - side, ends[1] + side, ends[0] + side])
    return convex_prism(v, z_low, z_high)


def default_scene_window(stance: Stance, pad: float = 0.5) -> tuple[float, float, float, float]:
    """The contacts' horizontal bounding box padded by ``pad`` (m): ``(xmin, xmax, ymin, ymax)``."""
    lo, hi = stance.positions[:, :2].min(axis=0) - pad, stance.positions[:, :2].max(axis=0) + pad
    return (float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1]))


def prism_heights(stance: Stance, com: np.ndarray, height: float | None,
                  foot_radius: float) -> tuple[float, float]:
    """``(z_low, z_high)`` (m): from the lowest contact to 20% of the CoM's height above it past
    the CoM (``height`` overrides ``z_high``)."""
    z_low = float(stance.positions[:, 2].min())
    if height is None:
        z_high = max(com[2] + 0.2 * (com[2] - z_low), z_low + 2 * foot_radius)
    else:
        z_high = float(height)
        if not (np.isfinite(z_high) and z_high > z_low):
            raise ValueError(f"height {height!r} m must be above the lowest contact ({z_low:g} m)")
    return z_low, float(z_high)


def scene(terrain_mesh: trimesh.Trimesh | None, stance: Stance, com: object, region: Region, *,
          height: float | None = None, cone_height: float = 0.1, foot_radius: float = 0.02,
          window: tuple[float, float, float, float] | None = None) -> trimesh.Scene:
    """The stance's 3D scene with nodes ``"terrain"`` (if given; a grey copy), ``"contact i"``,
    ``"cone i"``, ``"com"`` (a sphere, green inside the region, red outside, orange undecided) and
    ``"prism"`` (unless the region is empty).

    ``com`` ``(3,)`` (m). ``height`` the prism's top (m, world z); ``cone_height`` the cones'
    length along the normal and ``foot_radius`` the contact spheres' radius (m); ``window``
    ``(xmin, xmax, ymin, ymax)`` (m) clips an unbounded region, by default
    :func:`default_scene_window`.
    """
    c = np.asarray(com, dtype=float).reshape(-1)
    if c.shape != (3,) or not np.all(np.isfinite(c)):
        raise ValueError(f"com must be a finite (3,) position in metres, got shape {c.shape}")
    for name, val in (("cone_height", cone_height), ("foot_radius", foot_radius)):
        if not (np.isfinite(val) and val > 0):
            raise ValueError(f"{name} must be a positive length in metres, got {val!r}")
    window = as_window(default_scene_window(stance) if window is None else window)
    out = trimesh.Scene()

    def add(mesh: trimesh.Trimesh, rgba: tuple[int, int, int, int], name: str) -> None:
        out.add_geometry(paint(mesh, rgba, name), node_name=name, geom_name=name)

    if terrain_mesh is not None:
        add(terrain_mesh.copy(), TERRAIN_RGBA, "terrain")
    for i, (p, n, mu) in enumerate(zip(stance.positions, stance.normals, stance.mu, strict=True)):
        add(trimesh.creation.icosphere(subdivisions=2, radius=foot_radius).apply_translation(p),
            CONTACT_RGBA, f"contact {i}")
        add(cone_mesh(p, n, float(mu), cone_height), CONE_RGBA, f"cone {i}")
    add(trimesh.creation.icosphere(subdivisions=2, radius=1.5 * foot_radius).apply_translation(c),
        COM_RGBA[com_verdict(region, c)], "com")
    poly = prism_polygon(region, window)
    if poly is not None:
        z_low, z_high = prism_heights(stance, c, height, foot_radius)
        add(prism_mesh(poly, z_low, z_high, width=foot_radius / 2), PRISM_RGBA, "prism")
    return out


def add_robot(out: trimesh.Scene, drawing) -> trimesh.Scene:
    """Add each part of a :class:`robots.visual.RobotDrawing` to ``out`` as node ``"robot NAME"``:
    its mesh in its own frame, its world placement ``(4, 4)`` as the node transform. Returns ``out``."""
    from .visual import unique_names

    names = unique_names(f"robot {part.name}" for part in drawing.parts)
    for name, part in zip(names, drawing.parts, strict=True):
        out.add_geometry(paint(part.mesh.copy(), part.rgba, name), node_name=name, geom_name=name,
                         transform=np.asarray(part.placement, dtype=float))
    return out


def export_glb(path: str | pathlib.Path, terrain_mesh: trimesh.Trimesh | None, stance: Stance, com: object,
               region: Region, robot=None, **kw) -> pathlib.Path:
    """:func:`scene` written as binary glTF (``.glb``), with the robot's parts when ``robot`` (a
    :class:`robots.visual.RobotDrawing`) is given, and node ``"robust region"`` when ``robust`` (a
    bounded :class:`stance3d.ConvexPolyhedron`) is; other ``kw`` go to :func:`scene`. Returns the path."""
    path = pathlib.Path(path)
    robust = kw.pop("robust", None)
    out = scene(terrain_mesh, stance, com, region, **kw)
    if robust is not None and robust.dimension == 3 and robust.is_bounded:
        out.add_geometry(paint(robust.to_trimesh(), ROBUST_RGBA, "robust region"), node_name="robust region",
                         geom_name="robust region")
    if robot is not None:
        add_robot(out, robot)
    out.export(file_obj=str(path), file_type="glb")
    return path
