"""Joint-torque limits as force limits on the contacts: the actuation-aware equilibrium region.

At the body's configuration ``q`` (held fixed) the static joint torques that contact forces
``f_i`` (the ground's force on the robot at contact point ``p_i``, world frame, newtons) demand
are

    tau = g_a(q) - sum_i J_{i,a}(q)^T f_i,

with ``J_i`` the ``3 x nv`` translational Jacobian of the point ``p_i`` (Pinocchio,
``LOCAL_WORLD_ALIGNED``: the foot frame's linear part plus its angular part times the lever
from the frame's origin to ``p_i``), the subscript ``a`` keeping the actuated joints' columns,
and ``g_a`` the actuated rows of the generalised gravity vector (the legs' own weight, which
jet-leg leaves out). ``|tau_a| <= tau_max_a`` is then linear in the stacked forces:

    -J_a^T f <= tau_max - g_a,    J_a^T f <= tau_max + g_a,

a :class:`stance3d.ForceLimits` in newtons (``robots.analyse`` passes the body's weight, mass
times the model's gravity, as the wrench, so the units match).

What the region means: the lumped body's CoM is the free variable of the section while ``q`` --
hence the contact points, the Jacobians and ``g_a`` -- stays fixed, and the total mass and the
weight it carries are the body's. A point of the region is a CoM position at which forces exist
in the cones, balancing the weight, with every joint within its limit *as if the legs stayed in
the posture ``q``* (the CoM displaced by moving the payload or the trunk's mass distribution,
not by bending the legs). This is the reading of Orsolino et al.'s "feasible region"
(jet-leg), which also fixes the legs' Jacobians while the CoM moves; here ``g_a(q)`` adds the
legs' own weight at that posture.
"""

from __future__ import annotations

import numpy as np

from stance3d import ForceLimits

from .catalog import RobotError
from .lump import Body


def actuated_joints(model) -> tuple[np.ndarray, tuple[str, ...]]:
    """Velocity indices ``(na,)`` of the actuated degrees of freedom (every joint but a free-flyer
    root) and their names (the joint's name, ``name[d]`` for a joint with several DoF)."""
    idx, names = [], []
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if joint.shortname() == "JointModelFreeFlyer":
            continue
        for d in range(joint.nv):
            idx.append(joint.idx_v + d)
            names.append(model.names[j] if joint.nv == 1 else f"{model.names[j]}[{d}]")
    return np.array(idx, dtype=int), tuple(names)


def contact_jacobians(body: Body) -> np.ndarray:
    """``(k, 3, nv)`` translational Jacobians of the contact points at ``body.q`` (world axes)."""
    import pinocchio as pin

    model = body.model
    data = model.createData()
    pin.computeJointJacobians(model, data, body.q)
    pin.updateFramePlacements(model, data)
    out = np.empty((len(body.stance), 3, model.nv))
    for i, (frame, p) in enumerate(zip(body.contact_frames, body.stance.positions, strict=True)):
        fid = model.getFrameId(frame)
        J = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        r = p - data.oMf[fid].translation  # lever from the frame's origin to the contact point
        skew = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
        out[i] = J[:3] - skew @ J[3:]  # v_p = v + w x r = v - r x w
    return out


def gravity_torques(body: Body) -> np.ndarray:
    """``(nv,)`` generalised gravity ``g(q)`` at ``body.q`` (N m / N)."""
    import pinocchio as pin

    model = body.model
    return np.array(pin.computeGeneralizedGravity(model, model.createData(), body.q))


def _limits(body: Body, limits: object, idx: np.ndarray, names: tuple[str, ...]) -> np.ndarray:
    if limits is None:
        tau = np.asarray(body.model.effortLimit, dtype=float)[idx]
        field = "the model's effortLimit"
    else:
        field = "limits"
        try:
            tau = np.asarray(limits, dtype=float)
        except (TypeError, ValueError) as exc:
            raise RobotError(f"torque_limits: limits must be a number or {len(idx)} numbers (N m), "
                             f"got {limits!r}") from exc
        if tau.ndim == 0:
            tau = np.full(len(idx), float(tau))
        elif tau.shape != (len(idx),):
            raise RobotError(f"torque_limits: limits must be a scalar or have shape ({len(idx)},) (one per "
                             f"actuated joint of {body.name}), got shape {tau.shape}")
    bad = np.flatnonzero(np.isnan(tau) | (tau < 0))
    if len(bad):
        j = int(bad[0])
        raise RobotError(f"torque_limits: {field} of joint {names[j]!r} must be >= 0 (N m; inf for none), "
                         f"got {tau[j]}")
    return tau


def torque_limits(body: Body, limits: object = None) -> ForceLimits:
    """``|tau_a| <= tau_max`` at ``body.q`` as :class:`stance3d.ForceLimits` on the stacked contact
    forces in newtons (module docstring: what is held fixed, and what the region then means).

    ``limits``: ``None`` for the model's ``effortLimit``, a scalar (N m, every actuated joint) or
    one value per actuated joint (:func:`actuated_joints` order); ``inf`` for no bound. Each row is
    named by its joint (two rows per joint: the upper and the lower bound)."""
    if not isinstance(body, Body):
        raise RobotError(f"torque_limits needs a robots.Body (from robots.lump), got {type(body).__name__}")
    idx, names = actuated_joints(body.model)
    tau = _limits(body, limits, idx, names)
    J = contact_jacobians(body)[:, :, idx]  # (k, 3, na)
    g = gravity_torques(body)[idx]
    Jt = J.transpose(2, 0, 1).reshape(len(idx), -1)  # row a: (J_1[:, a], J_2[:, a], ...) = J_a^T f
    G = np.vstack([-Jt, Jt])
    h = np.concatenate([tau - g, tau + g])
    return ForceLimits(G, h, names + names)


def weight(body: Body) -> np.ndarray:
    """The body's weight ``(3,)`` N: mass times the model's gravity vector."""
    return body.mass * np.asarray(body.model.gravity.linear, dtype=float)


__all__ = ["actuated_joints", "contact_jacobians", "gravity_torques", "torque_limits", "weight"]
