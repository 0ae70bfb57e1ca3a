"""A robot's own geometry at a configuration, as trimesh meshes placed in the world.

Each geometry object of a Pinocchio ``GeometryModel`` becomes one :class:`RobotPart`: its mesh in
the geometry's own frame (the triangles Pinocchio loaded, already scaled by ``meshScale``; a
primitive -- box, sphere, cylinder, capsule, cone, ellipsoid -- built to coal's conventions) and
its world placement ``oMg`` from ``pinocchio.updateGeometryPlacements``. The visual model is
preferred; without one the collision model is drawn, and without either the kinematic tree as
sticks between joint origins. A geometry that cannot be turned into a mesh (a mesh file that is
missing or unreadable) is drawn as a small axis cross at its placement. Every fallback leaves a
note in :attr:`RobotDrawing.notes`; drawing never raises on a bad model.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
import trimesh

STICK_RGBA = (90, 90, 200, 255)  # the kinematic tree of a model without geometry
MARKER_SIZE = 0.05  # m: the axis cross drawn for a geometry whose mesh could not be read


@dataclass(frozen=True, eq=False)
class RobotPart:
    """One geometry object: ``mesh`` in its own frame (m), ``placement`` ``(4, 4)`` its world
    transform (``oMg``), ``rgba`` 0-255, ``source`` ``"visual"``, ``"collision"``, ``"marker"``
    (its mesh could not be read) or ``"stick"`` (no geometry: a joint or a link of the tree)."""

    name: str
    mesh: trimesh.Trimesh
    placement: np.ndarray
    rgba: tuple[int, int, int, int]
    source: str

    def world_vertices(self) -> np.ndarray:
        """``(V, 3)`` the mesh's vertices in the world (m)."""
        T = self.placement
        return np.asarray(self.mesh.vertices) @ T[:3, :3].T + T[:3, 3]


@dataclass(frozen=True, eq=False)
class RobotDrawing:
    """The parts that draw a robot, which model they came from (``source``: ``"visual"``,
    ``"collision"`` or ``"frames"``) and ``notes`` saying what was drawn instead of what."""

    parts: tuple[RobotPart, ...]
    source: str
    notes: tuple[str, ...]


def rgba255(color) -> tuple[int, int, int, int]:
    """A colour given as 0-1 floats (Pinocchio's ``meshColor``) or 0-255 ints, as 0-255 RGBA."""
    c = np.asarray(color, dtype=float).reshape(-1)
    if c.shape == (3,):
        c = np.append(c, 1.0 if c.max() <= 1 else 255.0)
    if c.shape != (4,) or not np.all(np.isfinite(c)):
        raise ValueError(f"a colour is 3 or 4 numbers, got {color!r}")
    if c.max() <= 1.0:
        c = c * 255.0
    return tuple(int(v) for v in np.clip(np.round(c), 0, 255))


def _bvh_mesh(g) -> trimesh.Trimesh | None:
    n = int(g.num_tris)
    if n == 0 or int(g.num_vertices) == 0:
        return None
    verts = np.asarray(g.vertices(), dtype=float)
    faces = np.array([(t[0], t[1], t[2]) for t in map(g.tri_indices, range(n))], dtype=np.int64)
    return trimesh.Trimesh(verts, faces, process=False)


def primitive_mesh(g) -> trimesh.Trimesh | None:
    """A coal primitive as a mesh in its own frame (coal's conventions: centred, axis z), or
    ``None`` for another kind of geometry."""
    kind = type(g).__name__
    if kind == "Box":
        return trimesh.creation.box(extents=2.0 * np.asarray(g.halfSide, dtype=float))
    if kind == "Sphere":
        return trimesh.creation.icosphere(subdivisions=2, radius=float(g.radius))
    if kind == "Ellipsoid":
        return trimesh.creation.icosphere(subdivisions=2).apply_scale(np.asarray(g.radii, dtype=float))
    if kind == "Cylinder":
        return trimesh.creation.cylinder(radius=float(g.radius), height=2.0 * float(g.halfLength),
                                         sections=32)
    if kind == "Capsule":  # trimesh's height is the distance between the two caps' centres
        return trimesh.creation.capsule(height=2.0 * float(g.halfLength), radius=float(g.radius))
    if kind == "Cone":  # coal: base at z = -halfLength, apex at +halfLength; trimesh: base at 0
        h = 2.0 * float(g.halfLength)
        return trimesh.creation.cone(radius=float(g.radius), height=h).apply_translation([0, 0, -h / 2])
    if hasattr(g, "points") and hasattr(g, "num_points"):  # a convex hull
        return trimesh.convex.convex_hull(np.asarray(g.points(), dtype=float))
    return None


def _file_mesh(obj) -> trimesh.Trimesh | None:
    path = str(getattr(obj, "meshPath", "") or "")
    if not path:
        return None
    if not os.path.isfile(path):
        raise ValueError(f"{path}: no such mesh file")
    loaded = trimesh.load(path, force="mesh")
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        return None
    return loaded.apply_scale(np.asarray(obj.meshScale, dtype=float))


def geometry_mesh(obj) -> trimesh.Trimesh:
    """The mesh of one Pinocchio ``GeometryObject`` in its own frame (m): the triangles Pinocchio
    loaded (scaled), else the primitive, else the mesh file read by trimesh (scaled by
    ``meshScale``). Raises ``ValueError`` when none of these gives triangles."""
    g = obj.geometry
    mesh = None
    if hasattr(g, "tri_indices"):
        mesh = _bvh_mesh(g)
    if mesh is None:
        mesh = primitive_mesh(g)
    if mesh is None:
        try:
            mesh = _file_mesh(obj)
        except ValueError:
            raise
        except Exception as exc:  # trimesh raises many kinds for an unreadable file
            raise ValueError(f"{obj.meshPath}: {exc.__class__.__name__}: {exc}") from None
    if mesh is None:
        raise ValueError(f"no triangles in {type(g).__name__} {getattr(obj, 'meshPath', '')!r}")
    return mesh


def axis_marker(size: float = MARKER_SIZE) -> trimesh.Trimesh:
    """Three thin boxes along the frame's axes, ``size`` (m) long: a placement without a mesh."""
    w = size / 10
    bars = [trimesh.creation.box(extents=e).apply_translation(np.asarray(e) / 2 - w / 2)
            for e in ([size, w, w], [w, size, w], [w, w, size])]
    return trimesh.util.concatenate(bars)


def _placements(model, q, geometry_model) -> list[np.ndarray]:
    import pinocchio as pin

    for obj in geometry_model.geometryObjects:  # pinocchio reads oMi[parentJoint] unchecked
        if not 0 <= int(obj.parentJoint) < model.njoints:
            raise ValueError(f"geometry {obj.name!r} hangs on joint {obj.parentJoint}; the model has "
                             f"{model.njoints} joints")
    data = model.createData()
    gdata = geometry_model.createData()
    pin.forwardKinematics(model, data, np.asarray(q, dtype=float))
    pin.updateGeometryPlacements(model, data, geometry_model, gdata)
    return [np.array(M.homogeneous, dtype=float) for M in gdata.oMg]


def geometry_parts(model, q, geometry_model, source: str,
                   rgba=None) -> tuple[list[RobotPart], list[str]]:
    """One part per geometry object of ``geometry_model`` at configuration ``q`` ``(nq,)``, and the
    names of those drawn as an axis marker (mesh unreadable). ``rgba`` overrides ``meshColor``."""
    placements = _placements(model, q, geometry_model)
    parts, failed = [], []
    for obj, T in zip(geometry_model.geometryObjects, placements, strict=True):
        colour = rgba255(obj.meshColor if rgba is None else rgba)
        try:
            parts.append(RobotPart(obj.name, geometry_mesh(obj), T, colour, source))
        except ValueError:
            failed.append(obj.name)
            parts.append(RobotPart(obj.name, axis_marker(), T, colour, "marker"))
    return parts, failed


def stick_parts(model, q, rgba=STICK_RGBA) -> list[RobotPart]:
    """The kinematic tree at ``q``: a sphere at each joint origin, a cylinder from each joint to its
    parent's origin and, from a joint with no child joint, one to its farthest frame (a foot, a
    hand), in world coordinates (identity placements)."""
    import pinocchio as pin

    data = model.createData()
    pin.forwardKinematics(model, data, np.asarray(q, dtype=float))
    pin.updateFramePlacements(model, data)
    origins = np.array([np.asarray(M.translation) for M in data.oMi])
    reach = float(np.ptp(origins, axis=0).max()) if len(origins) > 1 else 0.0
    r = max(reach, 0.1) / 80
    colour = rgba255(rgba)
    parents = set(model.parents[1:])
    parts = []
    for j in range(1, model.njoints):
        parts.append(RobotPart(f"joint {model.names[j]}",
                               trimesh.creation.icosphere(subdivisions=1, radius=2 * r),
                               _translation(origins[j]), colour, "stick"))
        ends = [origins[model.parents[j]]] if model.parents[j] > 0 else []
        if j not in parents:  # a leaf joint: on to its farthest frame
            tips = [np.asarray(data.oMf[f].translation) for f in range(model.nframes)
                    if model.frames[f].parentJoint == j]
            if tips:
                ends.append(max(tips, key=lambda p: float(np.linalg.norm(p - origins[j]))))
        for k, a in enumerate(ends):
            if np.linalg.norm(origins[j] - a) > 1e-9:
                name = f"link {model.names[j]}" + (" tip" if k or model.parents[j] == 0 else "")
                stick = trimesh.creation.cylinder(radius=r, segment=[a, origins[j]], sections=12)
                parts.append(RobotPart(name, stick, np.eye(4), colour, "stick"))
    return parts


def unique_names(names) -> list[str]:
    """The names, a repeated one suffixed `` (2)``, `` (3)``, ... (scene nodes need unique names)."""
    seen: dict[str, int] = {}
    out = []
    for name in names:
        seen[name] = seen.get(name, 0) + 1
        out.append(name if seen[name] == 1 else f"{name} ({seen[name]})")
    return out


def _translation(p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def _usable(geometry_model) -> bool:
    return geometry_model is not None and int(getattr(geometry_model, "ngeoms", 0)) > 0


def robot_drawing(model, q, visual_model=None, collision_model=None, rgba=None) -> RobotDrawing:
    """The robot at configuration ``q`` ``(nq,)``: its visual model's parts, else its collision
    model's, else its kinematic tree (see the module doc). Never raises for a bad geometry model:
    what could not be drawn is said in the notes."""
    notes: list[str] = []
    for source, gm in (("visual", visual_model), ("collision", collision_model)):
        if not _usable(gm):
            if source == "visual":
                notes.append("no visual model")
            continue
        try:
            parts, failed = geometry_parts(model, q, gm, source, rgba)
        except Exception as exc:  # a geometry model that does not fit the model (joint indices, ...)
            notes.append(f"the {source} model could not be placed ({exc.__class__.__name__}: {exc})")
            continue
        if len(failed) == len(parts):
            notes.append(f"no mesh of the {source} model could be read")
            continue
        if failed:
            notes.append(f"{len(failed)} of {len(parts)} {source} meshes could not be read, drawn as "
                         f"axis markers: {', '.join(failed)}")
        if source == "collision":
            notes.append("the robot is drawn as its collision geometry")
        return RobotDrawing(tuple(parts), source, tuple(notes))
    notes.append("the robot is drawn as its kinematic tree (joints and links)")
    try:
        parts = stick_parts(model, q)
    except Exception as exc:
        notes.append(f"the kinematic tree could not be drawn ({exc.__class__.__name__}: {exc})")
        parts = []
    return RobotDrawing(tuple(parts), "frames", tuple(notes))


def same_structure(a, b) -> bool:
    """Whether two Pinocchio models have the same joints (names and configuration sizes)."""
    return a.nq == b.nq and a.njoints == b.njoints and list(a.names) == list(b.names)


def body_geometry(body) -> tuple[object | None, object | None, tuple[str, ...]]:
    """``(visual_model, collision_model, notes)`` for a :class:`~robots.lump.Body`: a catalog
    robot's geometry models are loaded again from example-robot-data (a :class:`Body` keeps only
    the kinematic model); another body has none."""
    from .catalog import NAMES, load

    if body.name not in NAMES:
        return None, None, (f"{body.name}: not a catalog robot, and no geometry model was given",)
    try:
        wrapper = load(body.name)
    except Exception as exc:
        why = f"{exc.__class__.__name__}: {exc}"
        return None, None, (f"{body.name}: its geometry could not be loaded ({why})",)
    if not same_structure(wrapper.model, body.model):
        return None, None, (f"{body.name}: the body's model is not the catalog's, so its geometry is "
                            "not used",)
    return wrapper.visual_model, wrapper.collision_model, ()


def body_drawing(body, visual_model=None, collision_model=None, rgba=None) -> RobotDrawing:
    """:func:`robot_drawing` of a body at its configuration; the geometry models default to the
    body's own (``visual_model`` / ``collision_model`` attributes, if it keeps them), else the
    catalog's (:func:`body_geometry`)."""
    notes: tuple[str, ...] = ()
    if visual_model is None and collision_model is None:
        visual_model = getattr(body, "visual_model", None)
        collision_model = getattr(body, "collision_model", None)
    if visual_model is None and collision_model is None:
        visual_model, collision_model, notes = body_geometry(body)
    d = robot_drawing(body.model, body.q, visual_model, collision_model, rgba)
    return RobotDrawing(d.parts, d.source, notes + d.notes)


__all__ = ["RobotDrawing", "RobotPart", "axis_marker", "body_drawing", "body_geometry", "geometry_mesh",
           "geometry_parts", "primitive_mesh", "rgba255", "robot_drawing", "same_structure", "stick_parts",
           "unique_names"]
