"""The analysis in a meshcat viewer: the robot at its configuration on its terrain, with its
contacts, friction cones, CoM and plumb line, and the equilibrium region.

:func:`view` turns an :class:`~robots.analyse.Analysis` into a :class:`View`: a flat list of
:class:`ViewNode` meshes, each under one layer (:data:`LAYERS`, meshcat's tree folders, so each can
be switched off), and a camera. ``View.html()`` is one self-contained page -- meshcat's bundled
viewer JavaScript inlined and the scene as meshcat's own msgpack commands, decoded in order, no
server and no network -- with a panel of layer switches; ``View.show()`` sends the same commands
to a live meshcat server. Meshes are in their own frames with a world placement (the robot's
parts at Pinocchio's ``oMg``; the stance's meshes in world coordinates, identity placement).
World coordinates are metres, z up.
"""

from __future__ import annotations

import base64
import html as html_lib
import importlib.util
import math
import pathlib
from dataclasses import dataclass

import numpy as np
import trimesh

from stance3d import ExactSection

from .plot import COM_WORDS, box_polygon, com_verdict
from .scene import COM_RGBA, PRISM_RGBA, prism_mesh, prism_polygon, scene
from .visual import RobotDrawing, body_drawing, unique_names

LAYERS = ("robot", "terrain", "contacts", "cones", "com", "region")
SLICE_RGBA = (40, 90, 200, 150)  # the region at the CoM's height: more opaque than the prism
OUTER_RGBA = (40, 90, 200, 255)  # an exact region's outer bound, outlined at the CoM's height
FOV = 75.0  # degrees, vertical: meshcat's default camera


@dataclass(frozen=True, eq=False)
class ViewNode:
    """One mesh of the view: ``path`` ``"layer/name"`` (under meshcat's ``/meshcat``), ``mesh`` in
    its own frame (m), ``placement`` ``(4, 4)`` its world transform, ``rgba`` 0-255."""

    path: str
    mesh: trimesh.Trimesh
    placement: np.ndarray
    rgba: tuple[int, int, int, int]
    on_top: bool = False  # drawn over what is in front of it (the CoM, inside the robot's body)

    @property
    def layer(self) -> str:
        return self.path.split("/", 1)[0]

    def world_vertices(self) -> np.ndarray:
        """``(V, 3)`` the mesh's vertices in the world (m)."""
        T = self.placement
        return np.asarray(self.mesh.vertices) @ T[:3, :3].T + T[:3, 3]


@dataclass(frozen=True)
class Camera:
    """A perspective camera at ``position`` ``(3,)`` looking at ``target`` ``(3,)`` (world, m), z
    up, vertical field of view ``fov`` degrees, clipping planes ``near``/``far`` (m): three.js's
    ``PerspectiveCamera`` as meshcat's orbit controls place it."""

    position: tuple[float, float, float]
    target: tuple[float, float, float]
    fov: float = FOV
    near: float = 0.01
    far: float = 100.0

    def view_matrix(self) -> np.ndarray:
        """``(4, 4)`` world to camera coordinates (the camera looks along its -z, y up)."""
        eye, target = np.asarray(self.position, float), np.asarray(self.target, float)
        back = eye - target
        back /= np.linalg.norm(back)
        right = np.cross([0.0, 0.0, 1.0], back)
        right /= np.linalg.norm(right)
        up = np.cross(back, right)
        R = np.vstack([right, up, back])
        V = np.eye(4)
        V[:3, :3], V[:3, 3] = R, -R @ eye
        return V

    def projection_matrix(self, aspect: float) -> np.ndarray:
        """``(4, 4)`` OpenGL perspective projection for a width / height ``aspect``."""
        f = 1.0 / math.tan(math.radians(self.fov) / 2)
        n, fa = self.near, self.far
        return np.array([[f / aspect, 0, 0, 0], [0, f, 0, 0],
                         [0, 0, (fa + n) / (n - fa), 2 * fa * n / (n - fa)], [0, 0, -1, 0]])

    def project(self, points: np.ndarray, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates ``(n, 2)`` (x right, y down, from the top-left corner) of world
        ``points`` ``(n, 3)`` in a ``width`` x ``height`` canvas, and whether each is in front of
        the camera ``(n,)``."""
        p = np.column_stack([np.asarray(points, float), np.ones(len(points))])
        clip = p @ (self.projection_matrix(width / height) @ self.view_matrix()).T
        w = clip[:, 3]
        ndc = clip[:, :2] / np.where(np.abs(w) > 1e-12, w, 1e-12)[:, None]
        px = np.column_stack([(ndc[:, 0] + 1) / 2 * width, (1 - ndc[:, 1]) / 2 * height])
        return px, w > self.near


def _three(p) -> list[float]:
    """A world point (z up) in three.js's world of meshcat's viewer (y up): meshcat turns its scene
    by -90 degrees about x."""
    x, y, z = (float(v) for v in p)
    return [x, z, -y]


@dataclass(frozen=True, eq=False)
class View:
    """The analysis's 3D view: ``nodes`` (see :class:`ViewNode`), ``camera``, ``title`` (robot,
    terrain, mu, friction model, verdict), ``notes`` (what was drawn instead of what), ``robot``
    the :class:`~robots.visual.RobotDrawing` the robot layer came from."""

    title: str
    nodes: tuple[ViewNode, ...]
    camera: Camera
    notes: tuple[str, ...]
    robot: RobotDrawing

    @property
    def paths(self) -> tuple[str, ...]:
        return tuple(n.path for n in self.nodes)

    def layer(self, name: str) -> tuple[ViewNode, ...]:
        """The nodes of one layer (:data:`LAYERS`)."""
        return tuple(n for n in self.nodes if n.layer == name)

    def commands(self) -> list:
        """meshcat commands (``meshcat.commands.SetObject`` / ``SetTransform`` / ``SetProperty``)
        that build the scene under ``/meshcat`` and hide meshcat's grid and axes."""
        mg, (SetObject, SetProperty, SetTransform), Path = _meshcat()

        out = [SetProperty("visible", False, Path(("Grid",))), SetProperty("visible", False, Path(("Axes",)))]
        for node in self.nodes:
            r, g, b, a = node.rgba
            extra = {"depthWrite": False} if a < 255 else {}
            if node.on_top:  # in three.js's transparent pass, after every opaque mesh, untested
                extra = {"depthTest": False, "depthWrite": False}
            material = mg.MeshPhongMaterial(color=(r << 16) + (g << 8) + b, opacity=a / 255.0,
                                            transparent=a < 255 or node.on_top, **extra)
            geometry = mg.TriangularMeshGeometry(np.asarray(node.mesh.vertices, dtype=np.float32),
                                                 np.asarray(node.mesh.faces, dtype=np.uint32))
            path = Path(("meshcat", *node.path.split("/")))
            out.append(SetObject(geometry, material, path))
            out.append(SetTransform(np.asarray(node.placement, dtype=float), path))
        return out

    def html(self) -> str:
        """One self-contained HTML page of the view (see the module doc)."""
        import umsgpack

        from .page import page

        blobs = [base64.b64encode(umsgpack.packb(c.lower())).decode("ascii") for c in self.commands()]
        cam = self.camera
        data = {"commands": blobs, "layers": [name for name in LAYERS if self.layer(name)],
                "camera": {"position": _three(cam.position), "target": _three(cam.target), "fov": cam.fov,
                           "near": cam.near, "far": cam.far}}
        return page(self.title, self.notes, data, meshcat_javascript())

    def save(self, path: str | pathlib.Path) -> pathlib.Path:
        """Write :meth:`html` to ``path``; returns the path."""
        path = pathlib.Path(path)
        path.write_text(self.html(), encoding="utf-8")
        return path

    def show(self, vis=None):
        """Send the scene to a live meshcat viewer (``vis``, a ``meshcat.Visualizer``; by default
        a new one, which starts a local meshcat server) and return it. meshcat orbits about the
        world origin, so the camera keeps its direction and distance to the target, not its
        target."""
        _, (_, SetProperty, _), Path = _meshcat()
        import meshcat

        vis = meshcat.Visualizer() if vis is None else vis
        for command in self.commands():
            vis.window.send(command)
        offset = np.asarray(self.camera.position, float) - np.asarray(self.camera.target, float)
        camera = Path(("Cameras", "default", "rotated", "<object>"))
        vis.window.send(SetProperty("position", _three(offset), camera))
        return vis

    def _repr_html_(self) -> str:  # a notebook shows the page inline
        doc = html_lib.escape(self.html(), quote=True)
        return f'<iframe srcdoc="{doc}" style="width: 100%; height: 480px; border: none"></iframe>'

    def __repr__(self) -> str:
        counts = ", ".join(f"{name} {len(self.layer(name))}" for name in LAYERS if self.layer(name))
        return f"View({self.title!r}: {counts})"


def _meshcat():
    """meshcat's geometry module, its (SetObject, SetProperty, SetTransform) commands and Path."""
    import warnings

    with warnings.catch_warnings():  # meshcat 0.3.2 imports pyzmq's deprecated zmq.eventloop.ioloop
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat.geometry as mg
        from meshcat.commands import SetObject, SetProperty, SetTransform
        from meshcat.path import Path
    return mg, (SetObject, SetProperty, SetTransform), Path


def meshcat_javascript() -> str:
    """meshcat's bundled viewer (``meshcat/viewer/dist/main.min.js``, three.js r132 inside), read
    from the installed package without importing it (its import starts IPython and zmq)."""
    spec = importlib.util.find_spec("meshcat")
    if spec is None or not spec.submodule_search_locations:
        from .catalog import RobotError

        raise RobotError("the HTML view needs the meshcat package (pip install meshcat)")
    js = pathlib.Path(next(iter(spec.submodule_search_locations))) / "viewer" / "dist" / "main.min.js"
    return js.read_text(encoding="utf-8")


# ------------------------------------------------------------------------------------- building
def _safe(name: str) -> str:
    return str(name).replace("/", "_") or "unnamed"


def _colour(mesh: trimesh.Trimesh) -> tuple[int, int, int, int]:
    material = getattr(mesh.visual, "material", None)
    c = getattr(material, "baseColorFactor", None)
    return tuple(int(v) for v in c) if c is not None else (200, 200, 200, 255)


_STANCE_LAYERS = {"terrain": "terrain", "contact": "contacts", "cone": "cones", "com": "com",
                  "prism": "region"}


def stance_nodes(report, **style) -> list[ViewNode]:
    """The report's 3D scene (:func:`robots.scene.scene`: terrain, contacts, cones, CoM, prism)
    as view nodes, in world coordinates."""
    b = report.body
    sc = scene(b.terrain.mesh, b.stance, b.com, report.region, **style)
    out = []
    for name, mesh in sc.geometry.items():
        layer = _STANCE_LAYERS.get(name.split(" ", 1)[0])
        if layer is None:
            continue
        plain = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
        out.append(ViewNode(f"{layer}/{name}", plain, np.eye(4), _colour(mesh), on_top=name == "com"))
    return out


def plumb_nodes(report, verdict: int, foot_radius: float) -> list[ViewNode]:
    """The CoM's plumb line: a thin cylinder from the CoM straight down to the terrain under it
    (the lowest contact's height when it is off the terrain) and a disc where it lands."""
    b = report.body
    c = np.asarray(b.com, float)
    try:
        ground = float(b.terrain.height(c[:2]))
    except Exception:  # the CoM is beyond the terrain's edge
        ground = float(b.stance.positions[:, 2].min())
    rgba = COM_RGBA[verdict]
    out = []
    if c[2] - ground > 1e-6:
        line = trimesh.creation.cylinder(radius=foot_radius / 6, segment=[[c[0], c[1], ground], c],
                                         sections=12)
        out.append(ViewNode("com/plumb line", line, np.eye(4), rgba))
    disc = trimesh.creation.cylinder(radius=foot_radius, height=foot_radius / 10, sections=24)
    out.append(ViewNode("com/plumb foot", disc.apply_translation([c[0], c[1], ground]), np.eye(4), rgba))
    return out


def _outline(vertices: np.ndarray, z: float, radius: float) -> trimesh.Trimesh | None:
    v = np.asarray(vertices, float)
    if len(v) < 2:
        return None
    pts = np.column_stack([v, np.full(len(v), z)])
    bars = [trimesh.creation.cylinder(radius=radius, segment=[pts[i], pts[(i + 1) % len(pts)]], sections=8)
            for i in range(len(pts)) if np.linalg.norm(pts[i] - pts[(i + 1) % len(pts)]) > 1e-9]
    return trimesh.util.concatenate(bars) if bars else None


def slice_node(poly, z: float, foot_radius: float) -> ViewNode:
    """The region at the CoM's height ``z`` (m): a slab ``foot_radius / 10`` thick over ``poly``."""
    t = foot_radius / 20
    return ViewNode("region/at com height", prism_mesh(poly, z - t, z + t, foot_radius / 2), np.eye(4),
                    SLICE_RGBA)


def polygon_region_nodes(report, foot_radius: float, window) -> list[ViewNode]:
    """The region of a polygon or exact section at the CoM's height: a thin slab over the region
    (``inner`` for an exact section) and, for an exact section, an outline of ``outer``."""
    b = report.body
    z = float(b.com[2])
    region = report.region
    out = []
    poly = prism_polygon(region, window)
    if poly is not None:
        out.append(slice_node(poly, z, foot_radius))
    if isinstance(region, ExactSection) and not region.is_empty:
        outer = region.outer if region.outer.is_bounded else region.outer.intersection(box_polygon(window))
        ring = _outline(outer.vertices, z, foot_radius / 8)
        if ring is not None:
            out.append(ViewNode("region/outer bound at com height", ring, np.eye(4), OUTER_RGBA))
    return out


def polytope_nodes(region, com: np.ndarray, foot_radius: float) -> list[ViewNode]:
    """A 3D region (anything with ``to_trimesh()``, or ``outer.to_trimesh()`` as a robust region
    has) drawn whole, with its slice at the CoM's height (``slice(z)`` when it has one, else the
    mesh's section) as a thin slab."""
    body3d = region if hasattr(region, "to_trimesh") else region.outer
    mesh = body3d.to_trimesh()
    out = [ViewNode("region/polytope", trimesh.Trimesh(mesh.vertices, mesh.faces, process=False), np.eye(4),
                    PRISM_RGBA)]
    z = float(com[2])
    if hasattr(region, "slice"):
        poly = region.slice(z)
        pts = np.asarray(poly.vertices, float) if not poly.is_empty else np.zeros((0, 2))
    else:
        section = mesh.section(plane_origin=[0, 0, z], plane_normal=[0, 0, 1])
        pts = np.zeros((0, 2)) if section is None else np.asarray(section.vertices)[:, :2]
    if len(pts):
        from stance2d import ConvexPolygon

        out.append(slice_node(ConvexPolygon.from_points(pts), z, foot_radius))
    return out


def robot_nodes(drawing: RobotDrawing) -> list[ViewNode]:
    """One node per robot part, at its placement."""
    names = unique_names(_safe(part.name) for part in drawing.parts)
    return [ViewNode(f"robot/{name}", part.mesh, part.placement, part.rgba)
            for name, part in zip(names, drawing.parts, strict=True)]


def default_camera(nodes: list[ViewNode], azimuth: float = -50.0, elevation: float = 25.0,
                   fov: float = FOV) -> Camera:
    """A camera that frames every node but the terrain, from ``azimuth`` / ``elevation`` degrees
    (azimuth from +x towards +y), its bounding sphere filling the vertical field of view."""
    pts = [n.world_vertices() for n in nodes if n.layer != "terrain"] or [np.zeros((1, 3))]
    pts = np.vstack(pts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = (lo + hi) / 2
    radius = max(float(np.linalg.norm(hi - lo)) / 2, 0.05)
    dist = 1.1 * radius / math.sin(math.radians(fov) / 2)
    a, e = math.radians(azimuth), math.radians(elevation)
    eye = centre + dist * np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])
    return Camera(tuple(float(v) for v in eye), tuple(float(v) for v in centre), fov,
                  near=dist / 100, far=dist * 100)


def verdict_words(report) -> str:
    """``"balanced"``, ``"NOT balanced"``, ``"undecided"`` or ``"NOT balanced (empty region)"``."""
    if report.is_empty:
        return "NOT balanced (empty region)"
    return {True: "balanced", False: "NOT balanced", None: "undecided"}[report.inside]


def view(report, *, region=None, visual_model=None, collision_model=None, robot_rgba=None,
         camera: Camera | None = None, foot_radius: float = 0.02, cone_height: float = 0.1) -> View:
    """The 3D view of an :class:`~robots.analyse.Analysis` (see the module doc).

    ``region``: what to draw as the region, by default ``report.region`` (a polygon or exact
    section: its prism, and the region at the CoM's height); anything with ``to_trimesh()`` (a
    3D polyhedron) or ``outer.to_trimesh()`` (a robust region) is drawn as that polytope with its
    slice at the CoM's height. ``visual_model`` / ``collision_model``: the robot's Pinocchio
    geometry models, by default the catalog's for a catalog robot; without them the robot is
    drawn as its kinematic tree, and a note says so. ``robot_rgba`` one colour for every robot
    part (0-1 or 0-255), instead of each geometry's ``meshColor``. ``camera`` a :class:`Camera`
    (default: :func:`default_camera`). ``foot_radius`` / ``cone_height`` (m) as in
    :func:`robots.scene.scene`. Bad geometry never raises: the notes say what was drawn instead.
    """
    from .analyse import Analysis
    from .scene import default_scene_window

    if not isinstance(report, Analysis):
        from .catalog import RobotError

        raise RobotError(f"view needs a robots.Analysis (from robots.analyse), got {type(report).__name__}")
    b = report.body
    style = {"foot_radius": foot_radius, "cone_height": cone_height}
    nodes = [n for n in stance_nodes(report, **style) if region is None or n.layer != "region"]
    notes: list[str] = []
    suffix = ""
    window = default_scene_window(b.stance)
    if region is None:
        verdict = com_verdict(report.region, b.com)
        nodes += polygon_region_nodes(report, foot_radius, window)
    else:
        verdict = com_verdict(report.region, b.com)
        try:
            inside = np.asarray(region.contains(np.asarray(b.com, float)[None])).reshape(-1)[0]
            # polyhedral regions answer booleans, exact ones 1 / 0 / -1 (in, undecided, out)
            drawn = (1 if inside else -1) if inside.dtype == bool else int(np.sign(inside))
            extra = polytope_nodes(region, np.asarray(b.com, float), foot_radius)
        except Exception as exc:
            notes.append(f"the region could not be drawn ({exc.__class__.__name__}: {exc})")
        else:
            verdict = drawn
            ball = trimesh.creation.icosphere(subdivisions=2, radius=1.5 * foot_radius)
            nodes = [n for n in nodes if n.path != "com/com"]
            nodes.append(ViewNode("com/com", ball.apply_translation(b.com), np.eye(4), COM_RGBA[verdict],
                                  on_top=True))
            nodes += extra
            suffix = f"; the CoM is {COM_WORDS[verdict]} the region drawn"
    nodes += plumb_nodes(report, verdict, foot_radius)
    drawing = body_drawing(b, visual_model, collision_model, robot_rgba)
    nodes += robot_nodes(drawing)
    notes = list(drawing.notes) + notes
    title = f"{report.title}: {verdict_words(report)}{suffix}"
    cam = camera if camera is not None else default_camera(nodes)
    return View(title, tuple(nodes), cam, tuple(notes), drawing)


__all__ = ["FOV", "LAYERS", "Camera", "View", "ViewNode", "default_camera", "meshcat_javascript",
           "plumb_nodes", "polygon_region_nodes", "polytope_nodes", "robot_nodes", "slice_node",
           "stance_nodes", "verdict_words", "view"]
