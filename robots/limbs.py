"""The wrenches a robot's own moving limbs create: the disturbance set of a limb's motion.

The paper's mechanism must hold its posture against the wrenches its moving limbs generate.
With the base and every other joint still and the stance feet fixed, a limb whose joints ``J``
move with velocity ``qd`` and acceleration ``qdd`` changes the centroidal momentum ``h_G``
(linear momentum, angular momentum about the CoM; world axes) at the rate

    dh_G/dt = A_g(q)[:, J] qdd + dA_g(q, qd)[:, J] qd          (Pinocchio's centroidal map)

and the contacts must hold the net external wrench ``w = m g - dh_G/dt`` (gravity plus the
inertial wrench; force, torque about the CoM). :func:`limb_disturbance` bounds the set of those
wrenches over ``|qdd_j| <= qdd_j^max`` and ``|qd_j| <= qd_j^max`` by a zonotope
(:meth:`stance3d.WrenchSet.zonotope`):

* the acceleration part is exactly the zonotope ``-sum_j t_j qdd_j^max A_g[:, j]``, ``|t_j| <= 1``;
* the velocity part ``Q(qd) = dA_g(q, qd) qd`` is a quadratic form in ``qd``:
  ``Q(qd) = sum_{i,j} qd_i qd_j C_ij`` with the symmetric coefficients
  ``C_ij = (dA_g(q, e_i)[:, j] + dA_g(q, e_j)[:, i]) / 2`` (``dA_g`` is linear in its velocity
  argument). Each monomial ranges in an interval, ``qd_i^2`` in ``[0, b_i^2]`` and ``qd_i qd_j``
  in ``[-b_i b_j, b_i b_j]``, so ``Q`` lies in the zonotope of those intervals (sound: every
  motion's monomials are in their intervals), and that zonotope lies in its interval hull, a box
  in the six wrench axes: centre ``sum_i b_i^2 C_ii / 2`` and half-widths
  ``sum_i b_i^2 |C_ii| / 2 + sum_{i<j} 2 b_i b_j |C_ij|`` per axis. The box adds at most six
  generators (axes of zero width are dropped), keeping the vertex count at ``2^(|J| + 6)`` or
  fewer. The box is an outer bound: ``W`` contains every wrench such a motion creates, and
  somewhat more.

Limbs have names per catalog robot (:func:`limbs`): a quadruped's legs by their foot prefix
(``"LF"``, ``"FL"``, ``"lf"``, ...), a humanoid's ``"leg_left"``, ``"leg_right"``,
``"arm_left"``, ``"arm_right"`` and its torso / waist and head.
"""

from __future__ import annotations

import re

import numpy as np

from stance3d import WrenchSet

from .catalog import CATALOG, RobotError

# humanoid limbs: joint-name patterns (re.match) per catalog robot
_HUMANOID_LIMBS = {
    "talos": {"leg_left": r"leg_left_\d", "leg_right": r"leg_right_\d", "arm_left": r"arm_left_\d",
              "arm_right": r"arm_right_\d", "torso": r"torso_", "head": r"head_"},
    "g1": {"leg_left": r"left_(hip|knee|ankle)", "leg_right": r"right_(hip|knee|ankle)",
           "arm_left": r"left_(shoulder|elbow|wrist)", "arm_right": r"right_(shoulder|elbow|wrist)",
           "waist": r"waist_"},
}


def _joint_names(model) -> list[str]:
    """The model's one-degree-of-freedom joints (those a limb can move)."""
    return [model.names[j] for j in range(1, model.njoints) if model.nvs[j] == 1]


def limbs(body) -> dict[str, tuple[str, ...]]:
    """``{limb name: joint names}`` for a :class:`~robots.lump.Body` of a catalog robot (empty
    for other models: name the joints instead)."""
    return limb_table(body.name, body.model)


def limb_table(name: str, model) -> dict[str, tuple[str, ...]]:
    """:func:`limbs` of catalog robot ``name`` with Pinocchio ``model``."""
    names = _joint_names(model)
    entry = next((e for e in CATALOG if e.name == name), None)
    if entry is None:
        return {}
    if entry.kind == "quadruped":
        prefixes = [f.split("_")[0] for f in entry.feet]
        patterns = {p: re.escape(p) + "_" for p in prefixes}
    else:
        patterns = _HUMANOID_LIMBS.get(entry.name, {})
    out = {}
    for limb, pat in patterns.items():
        joints = tuple(n for n in names if re.match(pat, n))
        if joints:
            out[limb] = joints
    return out


def limb_feet(body) -> dict[str, tuple[str, ...]]:
    """``{limb name: the foot frames it carries}`` (the catalog's feet whose parent joint is one
    of the limb's joints)."""
    return feet_table(body.name, body.model)


def feet_table(name: str, model) -> dict[str, tuple[str, ...]]:
    """:func:`limb_feet` of catalog robot ``name`` with Pinocchio ``model``."""
    entry = next((e for e in CATALOG if e.name == name), None)
    if entry is None:
        return {}
    out = {}
    for limb, joints in limb_table(name, model).items():
        ids = {model.getJointId(j) for j in joints}
        feet = tuple(f for f in entry.feet if model.existFrame(f) and _ancestor(model, model.frames[
            model.getFrameId(f)].parentJoint, ids))
        if feet:
            out[limb] = feet
    return out


def _ancestor(model, joint: int, ids: set) -> bool:
    while joint > 0:
        if joint in ids:
            return True
        joint = model.parents[joint]
    return False


def limb_joints(body, limb=None, joints=None) -> tuple[str, ...]:
    """The joint names a limb name and/or explicit joint names stand for (a :class:`RobotError`
    listing the valid names when one is unknown)."""
    table = limbs(body)
    valid = _joint_names(body.model)
    out: list[str] = []
    if limb is None and joints is None:
        raise RobotError("limb_disturbance: give limb= (one of: "
                         f"{', '.join(table) or 'none for this model'}) or joints=")
    if limb is not None:
        for name in [limb] if isinstance(limb, str) else list(limb):
            if name not in table:
                raise RobotError(f"limb: {body.name} has no limb {name!r}; its limbs are: "
                                 f"{', '.join(table) or 'none (name joints= instead)'}")
            out += table[name]
    if joints is not None:
        for name in [joints] if isinstance(joints, str) else list(joints):
            if name not in valid:
                raise RobotError(f"joints: {body.name} has no one-axis joint {name!r}; its joints are: "
                                 f"{', '.join(valid)}")
            out.append(name)
    return tuple(dict.fromkeys(out))


def _bounds(value, n: int, field: str) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise RobotError(f"{field} must be a number or {n} numbers (one per joint), got {value!r}") from None
    if arr.ndim > 1 or (arr.ndim == 1 and len(arr) != n):
        raise RobotError(f"{field} must be a number or {n} numbers (one per joint), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise RobotError(f"{field} must be finite and >= 0, got {value!r}")
    return np.broadcast_to(arr, (n,)).astype(float)


def velocity_indices(model, joints) -> np.ndarray:
    """The velocity (``v``) indices of one-axis joints, by name."""
    return np.array([model.idx_vs[model.getJointId(j)] for j in joints], dtype=int)


def gravity_wrench(body) -> np.ndarray:
    """``(6,)`` the weight of ``body`` as a wrench through its CoM: ``m g`` (N), no torque."""
    g = np.asarray(body.model.gravity.linear, dtype=float)
    return np.concatenate([body.mass * g, np.zeros(3)])


def momentum_rate(model, data, q, v, a) -> np.ndarray:
    """``(6,)`` ``dh_G/dt`` (linear, angular about the CoM; world axes) by Pinocchio."""
    import pinocchio as pin

    pin.computeCentroidalMomentumTimeVariation(model, data, q, v, a)
    return np.concatenate([np.asarray(data.dhg.linear), np.asarray(data.dhg.angular)])


def centroidal_terms(body, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(A, C)``: ``A`` ``(6, n)`` the centroidal map's columns of the moving joints, ``C``
    ``(n, n, 6)`` the symmetric coefficients of the velocity part (module docstring), at the
    body's configuration."""
    import pinocchio as pin

    model = body.model
    data = model.createData()
    q = np.asarray(body.q, dtype=float)
    A = np.array(pin.computeCentroidalMap(model, data, q))[:, idx]
    n = len(idx)
    D = np.empty((n, 6, n))  # D[i] = dA_g(q, e_i)[:, idx]
    for i, k in enumerate(idx):
        e = np.zeros(model.nv)
        e[k] = 1.0
        D[i] = np.array(pin.computeCentroidalMapTimeVariation(model, data, q, e))[:, idx]
    C = 0.5 * (np.transpose(D, (0, 2, 1)) + np.transpose(D, (2, 0, 1)))  # C[i, j] = (D_i[:, j] + D_j[:, i])/2
    return A, C


def limb_disturbance(body, limb=None, joints=None, qdd=1.0, qd=0.0) -> WrenchSet:
    """The net external wrenches (N, N m; torque about the CoM, world axes) the contacts of
    ``body`` must hold while the named joints move within ``|qdd| <= qdd`` (rad/s^2) and
    ``|qd| <= qd`` (rad/s), scalars or one per joint, base and other joints still (module
    docstring). ``limb``: a limb name of :func:`limbs` (or several); ``joints``: joint names.
    Returns a :class:`stance3d.WrenchSet` zonotope whose nominal is the body's weight; its
    ``stats``-free fields are ``center`` and ``generators``."""
    names = limb_joints(body, limb, joints)
    n = len(names)
    a_max = _bounds(qdd, n, "qdd")
    v_max = _bounds(qd, n, "qd")
    idx = velocity_indices(body.model, names)
    A, C = centroidal_terms(body, idx)
    w0 = gravity_wrench(body)
    gens = [-(A * a_max).T]  # acceleration part: -A_g[:, j] qdd_j^max
    center = w0.copy()
    if np.any(v_max > 0):
        bb = np.outer(v_max, v_max)  # b_i b_j
        diag = np.einsum("iik->ik", C) * np.diag(bb)[:, None]  # b_i^2 C_ii, (n, 6)
        off = np.triu(np.ones((n, n), bool), 1)
        mid = 0.5 * diag.sum(axis=0)
        half = 0.5 * np.abs(diag).sum(axis=0) + 2.0 * (np.abs(C[off]) * bb[off][:, None]).sum(axis=0)
        center -= mid  # w = m g - Q: Q's box centre moves the wrench, its half-widths are symmetric
        gens.append(np.diag(half)[half > 0])
    G = np.vstack(gens)
    G = G[np.linalg.norm(G, axis=1) > 0]
    if not len(G):  # no motion: the one wrench (a zonotope without generators has no vertex list)
        return WrenchSet(center[None], nominal=w0)
    return WrenchSet.zonotope(center, G, nominal=w0)


def motion_wrench(body, model, data, q, v, a) -> np.ndarray:
    """``(6,)`` the exact wrench ``m g - dh_G/dt`` at one state (full ``q``, ``v``, ``a``)."""
    return gravity_wrench(body) - momentum_rate(model, data, q, v, a)


__all__ = ["centroidal_terms", "feet_table", "gravity_wrench", "limb_disturbance", "limb_feet", "limb_joints",
           "limb_table", "limbs", "momentum_rate", "motion_wrench", "velocity_indices"]
