"""The legged robots of example-robot-data: contact frames, standing configurations, foot shapes.

Each :class:`RobotEntry` names the robot's foot frames and the SRDF reference configuration it
stands in; the foot *geometry* is not typed in here but read from the robot's collision model
when it is loaded (:func:`foot_shapes`):

* ``"collision"`` feet: the collision geometries attached to the foot frame. A sphere gives one
  contact at its lowest point along the terrain normal (centre minus radius times normal);
  several spheres (g1's four sole corners) give one contact each; a mesh (solo12, go2) gives one
  contact at its support point along minus the normal.
* ``"sole"`` feet (talos): the frame is the centre of a flat sole; the four contacts are the
  corners of the bounding rectangle of the ankle link's collision mesh's bottom face, in the
  sole frame.

The models come from the ``example-robot-data-loaders`` package (module ``example_robot_data``);
the robot files ship with ``example-robot-data``. Nothing is downloaded.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from stance2d.errors import StanceError


class RobotError(StanceError):
    """A robot name, model, frame or configuration that cannot be used."""


@dataclass(frozen=True)
class RobotEntry:
    """One catalog robot: ``feet`` the contact frames, ``reference`` the SRDF reference
    configuration it stands in (``None``: the neutral configuration, placed on the terrain),
    ``foot`` how contacts are read from the collision model (``"collision"`` or ``"sole"``),
    ``stand`` the joint angles (rad, by joint-name suffix) of a standing pose for a robot
    without an SRDF one, applied to the neutral configuration."""

    name: str
    kind: str
    feet: tuple[str, ...]
    reference: str | None
    foot: str = "collision"
    note: str = ""
    stand: tuple[tuple[str, float], ...] = ()

    @property
    def configuration(self) -> str:
        """The configuration label a body of this robot gets from ``robots.lump`` without ``q``
        (``Body.configuration``): the SRDF reference's name, ``"stand"`` (the ``stand`` joint angles
        applied to the neutral configuration) or ``"neutral"``; the body is then placed."""
        if self.reference is not None:
            return self.reference
        return "stand" if self.stand else "neutral"


def _quadruped(name: str, prefix: tuple[str, ...], suffix: str, reference: str | None = "standing",
               note: str = "") -> RobotEntry:
    return RobotEntry(name, "quadruped", tuple(p + suffix for p in prefix), reference, "collision", note)


_FLRR = ("FL", "FR", "RL", "RR")
_ANYMAL = ("LF", "LH", "RF", "RH")

CATALOG: tuple[RobotEntry, ...] = (
    _quadruped("solo12", ("FL", "FR", "HL", "HR"), "_FOOT", note="foot meshes: contact at the support point"),
    _quadruped("anymal", _ANYMAL, "_FOOT"),
    _quadruped("anymal_c", _ANYMAL, "_FOOT"),
    _quadruped("hyq", ("lf", "lh", "rf", "rh"), "_foot"),
    _quadruped("go1", _FLRR, "_foot"),
    _quadruped("go2", _FLRR, "_foot", note="foot meshes: contact at the support point"),
    _quadruped("a1", _FLRR, "_foot"),
    _quadruped("b1", _FLRR, "_foot"),
    # no SRDF pose ships with laikago or g1, and their neutral configurations stand on straight
    # (singular) legs, laikago's knees even outside their limits: the stand poses are the usual
    # defaults of the vendor's walking controllers
    RobotEntry("laikago", "quadruped", tuple(p + "_foot" for p in _FLRR), None, "collision",
               "no SRDF pose: thighs 0.67 rad, calves -1.3 rad",
               (("_thigh_joint", 0.67), ("_calf_joint", -1.3))),
    RobotEntry("talos", "humanoid", ("left_sole_link", "right_sole_link"), "half_sitting", "sole",
               "four sole corners per foot from the ankle link's collision mesh"),
    RobotEntry("g1", "humanoid", ("left_ankle_roll_link", "right_ankle_roll_link"), None, "collision",
               "no SRDF pose: hips -0.1, knees 0.3, ankles -0.2 rad; four sole-corner spheres per foot",
               (("_hip_pitch_joint", -0.1), ("_knee_joint", 0.3), ("_ankle_pitch_joint", -0.2))),
)

NAMES: tuple[str, ...] = tuple(e.name for e in CATALOG)


def entry(name: str) -> RobotEntry:
    """The catalog entry of ``name`` (a :class:`RobotError` listing the names if unknown)."""
    for e in CATALOG:
        if e.name == name:
            return e
    raise RobotError(f"unknown robot {name!r}; the catalog has: {', '.join(NAMES)}")


@functools.cache
def load(name: str):
    """The example-robot-data ``RobotWrapper`` of catalog robot ``name`` (model, collision model, q0).

    Parsing a URDF and its meshes takes 0.1 to 10 s, and :func:`robots.lump` is pure given the
    model, so each process loads a robot once (a study lumps the same robots thousands of
    times); the wrapper is shared and must not be modified (lumping only reads it and makes its
    own ``Data``)."""
    entry(name)
    import example_robot_data

    return example_robot_data.load(name)


def reference_configurations(model) -> dict[str, np.ndarray]:
    """The SRDF reference configurations a Pinocchio model carries, ``{name: q (nq,)}``."""
    return {e.key(): np.array(e.data(), dtype=float) for e in model.referenceConfigurations}


@dataclass(frozen=True)
class FootShape:
    """The contact geometry of one foot frame, in that frame's coordinates (metres).

    ``kind`` ``"spheres"``: ``points`` ``(m, 3)`` centres and ``radii`` ``(m,)``, one contact each;
    ``"mesh"``: ``points`` ``(V, 3)`` vertices, one contact at the support point along minus the
    normal; ``"corners"``: ``points`` ``(4, 3)`` sole corners, one contact each (radius 0);
    ``"point"``: the frame origin (a model without collision geometry)."""

    frame: str
    kind: str
    points: np.ndarray
    radii: np.ndarray

    @property
    def count(self) -> int:
        return 1 if self.kind == "mesh" else len(self.points)

    def contacts(self, placement, normals: np.ndarray) -> np.ndarray:
        """World contact points ``(count, 3)`` for the frame's world placement (a pinocchio SE3)
        and the terrain's unit normals ``(count, 3)`` under them."""
        R, t = np.asarray(placement.rotation), np.asarray(placement.translation)
        world = self.points @ R.T + t
        if self.kind == "mesh":
            return world[np.argmin(world @ normals[0])][None]
        return world - self.radii[:, None] * normals


def _in_frame(model, frame_id: int, geom) -> np.ndarray:
    """Transform from a collision geometry's placement to the frame's coordinates (4x4)."""
    X = model.frames[frame_id].placement.inverse() * geom.placement
    return np.asarray(X.homogeneous)


def _vertices(model, frame_id: int, geoms) -> np.ndarray:
    """The meshes' vertices ``(V, 3)`` in the frame's coordinates."""
    parts = []
    for g in geoms:
        T = _in_frame(model, frame_id, g)
        v = np.asarray(g.geometry.vertices(), dtype=float)  # already scaled (meshScale) by pinocchio
        parts.append(v @ T[:3, :3].T + T[:3, 3])
    return np.vstack(parts)


def foot_shapes(robot, entry_: RobotEntry) -> tuple[FootShape, ...]:
    """Read each foot's contact geometry from ``robot.collision_model`` (see the module doc)."""
    model, cm = robot.model, robot.collision_model
    shapes = []
    for frame in entry_.feet:
        fid = model.getFrameId(frame)
        if entry_.foot == "sole":
            # the sole frame sits on the sole; the foot's collision mesh hangs on the same joint
            joint = model.frames[fid].parentJoint
            meshes = [g for g in cm.geometryObjects
                      if g.parentJoint == joint and hasattr(g.geometry, "vertices")]
            if not meshes:
                raise RobotError(f"{entry_.name}: no collision mesh on the joint of {frame}")
            v = _vertices(model, fid, meshes[:1])
            bottom = v[v[:, 2] <= v[:, 2].min() + 1e-3]
            (x0, y0), (x1, y1) = bottom[:, :2].min(0), bottom[:, :2].max(0)
            z = float(bottom[:, 2].min())
            pts = np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]])
            shapes.append(FootShape(frame, "corners", pts, np.zeros(4)))
            continue
        geoms = [g for g in cm.geometryObjects if g.parentFrame == fid]
        spheres = [g for g in geoms if type(g.geometry).__name__ == "Sphere"]
        meshes = [g for g in geoms if hasattr(g.geometry, "vertices")]
        if spheres:
            centres = np.array([_in_frame(model, fid, g)[:3, 3] for g in spheres])
            radii = np.array([float(g.geometry.radius) for g in spheres])
            shapes.append(FootShape(frame, "spheres", centres, radii))
        elif meshes:
            v = _vertices(model, fid, meshes)
            shapes.append(FootShape(frame, "mesh", v, np.zeros(len(v))))
        else:
            raise RobotError(f"{entry_.name}: no sphere or mesh collision geometry on {frame}")
    return tuple(shapes)


def point_feet(frames: tuple[str, ...]) -> tuple[FootShape, ...]:
    """Feet that are the frames' origins (a model without collision geometry)."""
    return tuple(FootShape(f, "point", np.zeros((1, 3)), np.zeros(1)) for f in frames)


__all__ = ["CATALOG", "NAMES", "FootShape", "RobotEntry", "RobotError", "entry", "foot_shapes", "load",
           "point_feet", "reference_configurations"]
