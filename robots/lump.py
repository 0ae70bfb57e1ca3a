"""A robot lumped into a variable-CoM body: its contacts on a terrain, its mass and its CoM.

The legs' motion moves the centre of mass; the paper's question is where it may be. So a robot
in a configuration ``q`` becomes the contacts its feet make (Pinocchio forward kinematics of the
foot frames and the collision geometry of :mod:`robots.catalog`), each with the terrain's normal
under it, plus the CoM and total mass (``pinocchio.centerOfMass``) to query the region with.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from stance3d import Stance

from . import terrain as terrains
from .catalog import FootShape, RobotEntry, RobotError, entry, foot_shapes, load, point_feet
from .catalog import reference_configurations as _references

GAP_TOL = 5e-3  # m: a foot farther than this from the terrain is reported as not touching
_PLACE_ITERS = 50
_SETTLE_ITERS = 50


@dataclass(frozen=True, eq=False)
class Body:
    """A robot standing on a terrain, lumped into contacts plus a CoM.

    ``stance`` the contacts (world, metres; inward normals = the terrain's; ``mu`` each),
    ``com`` ``(3,)`` metres, ``mass`` kg, ``contact_frames`` ``(k,)`` the foot frame of each contact
    and ``contact_names`` ``(k,)`` labels (``frame[j]`` for a foot with several corners),
    ``gaps`` ``(k,)`` the height of each foot's kinematic contact point above the terrain (m,
    negative: below the surface; the contact itself is the terrain point under it),
    ``q`` the configuration used (placed on the terrain when ``placed``), ``configuration`` where
    it came from (an SRDF name, ``"neutral"`` or ``"given"``), ``model`` the Pinocchio model."""

    name: str
    stance: Stance
    com: np.ndarray
    mass: float
    contact_frames: tuple[str, ...]
    contact_names: tuple[str, ...]
    gaps: np.ndarray
    q: np.ndarray
    configuration: str
    placed: bool
    terrain: terrains.Terrain
    model: object
    # the robot's Pinocchio geometry when it was loaded with it (robots.visual draws from them)
    visual_model: object = None
    collision_model: object = None
    lifted: tuple[str, ...] = ()  # foot frames dropped from the stance (lump(lift=...))

    @property
    def touching(self) -> np.ndarray:
        """``(k,)`` whether each contact is within ``GAP_TOL`` of the terrain."""
        return np.abs(self.gaps) <= GAP_TOL

    def __repr__(self) -> str:
        return (f"Body({self.name!r}, {len(self.stance)} contacts on {self.terrain.spec}, "
                f"mass={self.mass:.4g} kg, com={np.round(self.com, 4).tolist()})")


def _resolve(robot, contact_frames) -> tuple[str, object, object, RobotEntry | None, tuple[FootShape, ...]]:
    """(name, model, wrapper-or-None, catalog entry-or-None, foot shapes)."""
    if isinstance(robot, str):
        e = entry(robot)
        wrapper = load(robot)
        if contact_frames is None:
            return e.name, wrapper.model, wrapper, e, foot_shapes(wrapper, e)
        model = wrapper.model
    else:
        e = None
        wrapper = robot if hasattr(robot, "collision_model") else None
        model = robot.model if hasattr(robot, "model") else robot
        if not hasattr(model, "getFrameId") or not hasattr(model, "nq"):
            raise RobotError(f"robot must be a catalog name or a Pinocchio model, got {type(robot).__name__}")
        if contact_frames is None:
            raise RobotError("contact_frames: a model that is not in the catalog needs its contact "
                             "frame names")
    frames = _frames(model, contact_frames)
    name = e.name if e else str(getattr(model, "name", "") or "model")
    if wrapper is not None:
        custom = RobotEntry(name, "custom", frames, None, "collision")
        try:
            return name, model, wrapper, e, foot_shapes(wrapper, custom)
        except RobotError:
            pass  # frames without collision geometry: their origins are the contacts
    return name, model, wrapper, e, point_feet(frames)


def _frames(model, contact_frames) -> tuple[str, ...]:
    if isinstance(contact_frames, str):
        contact_frames = (contact_frames,)
    frames = tuple(contact_frames)
    if not frames:
        raise RobotError("contact_frames: at least one frame is needed")
    for f in frames:
        if not isinstance(f, str) or not model.existFrame(f):
            hint = [fr.name for fr in model.frames
                    if any(k in fr.name.lower() for k in ("foot", "sole", "ankle"))]
            raise RobotError(f"contact_frames: the model has no frame {f!r}"
                             + (f"; candidates: {', '.join(hint)}" if hint else ""))
    return frames


def _configuration(model, q, e: RobotEntry | None) -> tuple[np.ndarray, str]:
    import pinocchio as pin

    if q is None:
        refs = _references(model)
        name = e.reference if e is not None else ("standing" if "standing" in refs else None)
        if name is not None and name in refs:
            return refs[name], name
        q = np.array(pin.neutral(model), dtype=float)
        if e is not None and e.stand:
            for j in range(1, model.njoints):
                for suffix, angle in e.stand:
                    if model.names[j].endswith(suffix) and model.nqs[j] == 1:
                        q[model.idx_qs[j]] = angle
            return q, "stand"
        return q, "neutral"
    try:
        arr = np.asarray(q, dtype=float)
    except (TypeError, ValueError) as exc:
        raise RobotError(f"q must be {model.nq} numbers, got {q!r}") from exc
    if arr.shape != (model.nq,):
        raise RobotError(f"q must have shape ({model.nq},) for this model, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = np.flatnonzero(~np.isfinite(arr)).tolist()
        raise RobotError(f"q must be finite, got non-finite entries at {bad}")
    arr = arr.copy()
    if _free_flyer(model):
        n = np.linalg.norm(arr[3:7])
        if abs(n - 1.0) > 1e-6:
            raise RobotError(f"q[3:7] must be a unit quaternion (x, y, z, w), got norm {n:.6g}")
        arr[3:7] /= n
    return arr, "given"


def _free_flyer(model) -> bool:
    return model.njoints > 1 and model.joints[1].shortname() == "JointModelFreeFlyer"


def _contacts(model, data, shapes, q, ground) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World contact points, terrain normals and vertical gaps at configuration ``q``."""
    import pinocchio as pin

    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    places = [data.oMf[model.getFrameId(s.frame)] for s in shapes]
    origins = np.array([np.asarray(M.translation) for M in places])
    normals = np.repeat(ground.surface(origins).normals, [s.count for s in shapes], axis=0)
    # the contact point depends on the normal under it, which depends on the point: twice suffices
    # on piecewise-planar terrain (the second pass only changes the face near an edge)
    for _ in range(2):
        pts = _points(shapes, places, normals)
        surf = ground.surface(pts)
        normals = surf.normals
    pts = _points(shapes, places, normals)
    surf = ground.surface(pts)
    return pts, surf.normals, pts[:, 2] - surf.points[:, 2]


def _points(shapes, places, normals) -> np.ndarray:
    out, i = [], 0
    for s, M in zip(shapes, places, strict=True):
        out.append(s.contacts(M, normals[i:i + s.count]))
        i += s.count
    return np.vstack(out)


def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation taking unit ``a`` to unit ``b`` (``a . b > -1``)."""
    v, c = np.cross(a, b), float(a @ b)
    K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + K + K @ K / (1.0 + c)


def _moved(q: np.ndarray, R: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``q`` with its free-flyer base moved by the world rigid motion ``x -> R x + t``."""
    import pinocchio as pin

    out = q.copy()
    M = pin.SE3(R, t) * pin.XYZQUATToSE3(q[:7])
    out[:7] = pin.SE3ToXYZQUAT(M)
    return out


def _place(model, data, shapes, q, ground, tilt: bool = True) -> np.ndarray:
    """Move the base rigidly so that the feet rest on the terrain, then settle the legs.

    The base is tilted (about the feet's centroid; ``tilt``) from vertical to the mean terrain
    normal under the feet -- iterated to a fixed point, since the normal under the moved feet
    changes the tilt on curved terrain (exact after one step on a plane) -- and lowered until
    the lowest contact touches. When the feet do not fit one plane to ``GAP_TOL`` (stairs, a
    trough, a humanoid's soles on a slope) the legs must settle the rest (:func:`_settle`):
    lowering to the lowest, the middle and the highest contact are tried, and the one whose
    settled feet end nearest the terrain wins (bent legs reach both ways; straight ones only
    shorten)."""
    pts, _, _ = _contacts(model, data, shapes, q, ground)
    pivot = pts.mean(axis=0)
    up = np.array([0.0, 0.0, 1.0])
    n_bar, tilted = up, q
    for _ in range(_PLACE_ITERS):
        R = _rotation_between(up, n_bar)
        tilted = _moved(q, R, pivot - R @ pivot)
        _, normals, gaps = _contacts(model, data, shapes, tilted, ground)
        new = normals.mean(axis=0) if tilt else up
        new /= np.linalg.norm(new)
        if np.linalg.norm(new - n_bar) <= 1e-13:
            break
        n_bar = new
    drops = [gaps.min()]
    if np.ptp(gaps) > GAP_TOL:
        drops += [0.5 * (gaps.min() + gaps.max()), gaps.max()]
    best, worst = q, np.inf
    for drop in drops:
        settled = _settle(model, data, shapes, _moved(tilted, np.eye(3), np.array([0.0, 0.0, -drop])), ground)
        miss = float(np.max(np.abs(_contacts(model, data, shapes, settled, ground)[2])))
        if miss < worst - 1e-12:
            best, worst = settled, miss
    return best


def _settle(model, data, shapes, q, ground) -> np.ndarray:
    """Bend the legs (the base stays) until the feet rest on the terrain (an SRDF pose leaves
    them up to a few millimetres off, a sole a milliradian tilted): damped least squares
    (Gauss-Newton) on the foot frames' Jacobians.
    A one-contact foot moves straight down or up by its gap; a foot with several contacts (a
    sole, in its frame's xy plane) also turns its frame's z axis onto the mean terrain normal
    under it and moves by its contacts' mean gap. Joint limits are respected; a foot that cannot
    reach, or a sole that cannot lie flat on curved ground, keeps the gaps :class:`Body` reports."""
    import pinocchio as pin

    counts = np.array([s.count for s in shapes])
    owner = np.repeat(np.arange(len(shapes)), counts)
    fids = [model.getFrameId(s.frame) for s in shapes]
    free = 6 if _free_flyer(model) else 0
    first = 7 if free else 0  # the first joint coordinate in q (the base is 7 numbers, 6 velocities)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit

    def errors(q):
        _, normals, gaps = _contacts(model, data, shapes, q, ground)
        out = []
        for i, fid in enumerate(fids):
            mine = owner == i
            e = np.zeros(6 if counts[i] > 1 else 3)
            e[2] = -gaps[mine].mean()
            if counts[i] > 1:
                n = normals[mine].mean(axis=0)
                z = np.asarray(data.oMf[fid].rotation)[:, 2]
                R = _rotation_between(z, n / np.linalg.norm(n))
                e[3:] = pin.log3(R)
            out.append(e)
        return np.concatenate(out), gaps

    e, _ = errors(q)
    for _ in range(_SETTLE_ITERS):
        if np.max(np.abs(e)) <= 1e-11:
            break
        pts, _, _ = _contacts(model, data, shapes, q, ground)
        pin.computeJointJacobians(model, data, q)
        rows = []
        for i, fid in enumerate(fids):
            J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:, free:]
            if counts[i] > 1:
                rows.append(J)
            else:  # the contact point, not the frame origin: it turns with the foot
                r = pts[owner == i][0] - np.asarray(data.oMf[fid].translation)
                rows.append(J[:3] - np.cross(r[:, None], J[3:], axis=0))
        J = np.vstack(rows)
        # a joint at a limit is frozen, so that the feet it cannot serve do not stall the others
        if model.nq - first == model.nv - free:  # one coordinate per joint velocity
            qj = q[first:]
            J[:, (qj <= lo[first:] + 1e-12) | (qj >= hi[first:] - 1e-12)] = 0.0
        dv = np.zeros(model.nv)
        dv[free:] = J.T @ np.linalg.solve(J @ J.T + 1e-10 * np.eye(len(J)), e)
        q_new = pin.integrate(model, q, dv)
        q_new[first:] = np.clip(q_new[first:], lo[first:], hi[first:])
        e_new, _ = errors(q_new)
        if np.linalg.norm(e_new) >= np.linalg.norm(e):
            break  # at a joint limit, out of reach, or as flat as a sole gets on curved ground
        q, e = q_new, e_new
    return q


def lifted_frames(name, model, shapes, lift, e) -> tuple[str, ...]:
    """The foot frames ``lift`` names: limb names (:func:`robots.limbs.limb_feet`, catalog
    robots) or contact frame names; a :class:`RobotError` listing the valid names otherwise."""
    if lift is None:
        return ()
    items = [lift] if isinstance(lift, str) else list(lift)
    frames = [s.frame for s in shapes]
    feet: dict[str, tuple[str, ...]] = {}
    if e is not None:
        from .limbs import feet_table

        feet = feet_table(e.name, model)
    out = []
    for item in items:
        if item in feet:
            out += [f for f in feet[item] if f in frames]
        elif item in frames:
            out.append(item)
        else:
            raise RobotError(f"lift: {name} has no limb or contact frame {item!r}; valid: "
                             f"{', '.join([*feet, *frames])}")
    out = tuple(dict.fromkeys(out))
    if len(out) == len(frames):
        raise RobotError(f"lift: {', '.join(items)} would lift every foot of {name}; at least one must stand")
    return out


def lump(robot, q=None, terrain=None, mu=0.6, contact_frames=None, place: bool | None = None,
         tilt: bool | None = None, lift=None) -> Body:
    """Lump a robot standing on a terrain into a :class:`Body`.

    ``robot``: a catalog name (:data:`robots.catalog.NAMES`), a Pinocchio ``Model`` or an
    example-robot-data ``RobotWrapper``. ``q``: ``(nq,)`` configuration; ``None`` takes the
    catalog's SRDF reference configuration (or the neutral one). ``terrain``: a
    :class:`robots.terrain.Terrain` or a spec string (``"slope:20"``); ``None`` is flat ground
    under the feet. ``mu``: friction coefficient, scalar or per contact. ``contact_frames``: frame
    names, overriding the catalog's feet (contacts at their collision spheres or meshes if any,
    else at the frame origins). ``place``: move the free-flyer base so the feet rest on the
    terrain (default: when ``q`` is ``None``). ``tilt``: placing tilts the base onto the mean
    terrain normal (a quadruped's body parallel to a slope) or keeps it upright with the feet
    turned onto the terrain by the ankles (a humanoid); default: upright for the catalog's
    humanoids, tilted otherwise. ``lift``: limb names (``"LF"``, ``"leg_left"``; see
    :func:`robots.limbs.limbs`) or contact frame names whose feet are dropped from the stance:
    a quadruped lifting one leg stands on the other three (placement uses the standing feet).
    """
    import pinocchio as pin

    name, model, wrapper, e, shapes = _resolve(robot, contact_frames)
    lifted = lifted_frames(name, model, shapes, lift, e)
    shapes = tuple(s for s in shapes if s.frame not in lifted)
    q0, configuration = _configuration(model, q, e)
    place = q is None if place is None else bool(place)
    if place and not _free_flyer(model):
        raise RobotError(f"{name}: its root joint is not a free flyer, so it cannot be placed; "
                         "pass place=False")
    data = model.createData()
    if terrain is None and not place:
        pts, _, _ = _contacts(model, data, shapes, q0, terrains.flat())
        # forward kinematics' rounding (6.9e-17 for a foot at 0) is no height: the spec "flat:H"
        # names the terrain in tables and file names
        h = float(pts[:, 2].min())
        ground = terrains.flat(0.0 if abs(h) < 1e-12 else h)
    else:
        ground = terrains.parse(terrain)
    tilt = (e is None or e.kind != "humanoid") if tilt is None else bool(tilt)
    q1 = _place(model, data, shapes, q0, ground, tilt) if place else q0
    feet, normals, gaps = _contacts(model, data, shapes, q1, ground)
    # a foot rests on the terrain, not a fraction of a millimetre above or inside it (an SRDF pose
    # is not exact to that): the contact is the surface point under the foot, and the gap says
    # how far the kinematic foot point was from it
    pts = feet - gaps[:, None] * np.array([0.0, 0.0, 1.0])
    k = len(pts)
    mus = np.asarray(mu, dtype=float) if not isinstance(mu, str) else np.array(np.nan)
    if mus.ndim > 1 or (mus.ndim == 1 and len(mus) != k):
        raise RobotError(f"mu must be a number or {k} numbers (one per contact), got shape {mus.shape}")
    if not np.all(np.isfinite(mus)) or np.any(mus < 0):
        raise RobotError(f"mu must be finite and >= 0, got {mu!r}")
    com = np.array(pin.centerOfMass(model, data, q1), dtype=float)
    frames = tuple(s.frame for s in shapes for _ in range(s.count))
    names = tuple(s.frame if s.count == 1 else f"{s.frame}[{j}]" for s in shapes for j in range(s.count))
    stance = Stance.from_arrays(pts, normals, np.broadcast_to(mus, (k,)))
    for a in (com, gaps, q1):
        a.setflags(write=False)
    return Body(name, stance, com, float(data.mass[0]), frames, names, gaps, q1, configuration, place,
                ground, model, getattr(wrapper, "visual_model", None),
                getattr(wrapper, "collision_model", None), lifted)


__all__ = ["GAP_TOL", "Body", "lifted_frames", "lump"]
