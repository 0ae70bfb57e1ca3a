"""A sampled joint trajectory checked sample by sample against the body's fixed stance.

For each sample ``t`` (full configuration ``q_t``, velocity ``v_t``, acceleration ``a_t``) the
CoM is Pinocchio's ``centerOfMass(q_t)`` and the wrench the contacts must hold is the exact
``m g - dh_G/dt`` (:func:`robots.limbs.motion_wrench`, torque about that CoM). The sample holds
when the stance's polyhedral cones balance that wrench with the CoM there; its margin is the
CoM's signed distance (m) to the cross-section of that wrench (the prism along its force,
:func:`stance3d.cross_section` under that wrench; all samples in one compiled batch). Under
gravity alone that is exactly :func:`robots.analyse`'s verdict and margin.

``qd`` and ``qdd`` default to finite differences on the configuration manifold
(``pinocchio.difference``): central differences inside, one-sided at the ends, for any
increasing sample times.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from stance2d.frozen import readonly
from stance3d import margin_bounds
from stance3d.polyhedral.section import wrench_sections

from .catalog import RobotError
from .limbs import motion_wrench
from .lump import Body


@dataclass(frozen=True, eq=False)
class MotionCheck:
    """``times`` ``(T,)`` s, ``com`` ``(T, 3)`` m, ``wrench`` ``(T, 6)`` N and N m (force, torque
    about the CoM, world), ``held`` ``(T,)``, ``margin`` ``(T,)`` m (positive inside),
    ``first_failure`` the first sample index that is not held (``None``: all hold),
    ``sections`` the per-sample cross-sections, ``qd`` and ``qdd`` ``(T, nv)`` used."""

    times: np.ndarray
    com: np.ndarray
    wrench: np.ndarray
    held: np.ndarray
    margin: np.ndarray
    first_failure: int | None
    sections: tuple
    qd: np.ndarray
    qdd: np.ndarray

    def __post_init__(self) -> None:
        # a result is a value: private read-only copies (``times`` may be the caller's array)
        for name in ("times", "com", "wrench", "margin", "qd", "qdd"):
            object.__setattr__(self, name, readonly(getattr(self, name)))
        object.__setattr__(self, "held", readonly(self.held, dtype=bool))

    def __repr__(self) -> str:
        state = "all held" if self.first_failure is None else f"first failure at sample {self.first_failure}"
        return f"MotionCheck({len(self.times)} samples, {state}, min margin {self.margin.min():.4g} m)"


def _array(value, shape: tuple, field: str) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise RobotError(f"check_motion: {field} must be numbers of shape {shape}") from None
    if arr.shape != shape:
        raise RobotError(f"check_motion: {field} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise RobotError(f"check_motion: {field} must be finite")
    return arr


def _derivative(model, times: np.ndarray, q: np.ndarray | None, x: np.ndarray | None) -> np.ndarray:
    """Finite-difference rate of configurations ``q`` (tangent vectors) or of vectors ``x``."""
    import pinocchio as pin

    T = len(times)
    if q is not None:
        def diff(i, j):
            return np.asarray(pin.difference(model, q[i], q[j]))
    else:
        def diff(i, j):
            return x[j] - x[i]
    out = np.zeros((T, model.nv))
    if T == 1:
        return out
    for t in range(T):
        i, j = max(t - 1, 0), min(t + 1, T - 1)
        out[t] = diff(i, j) / (times[j] - times[i])
    return out


def check_motion(body: Body, times, q, qd=None, qdd=None, edges: int = 8) -> MotionCheck:
    """Check a sampled trajectory ``q`` ``(T, nq)`` (full configurations) at ``times`` ``(T,)``
    (s, increasing) against ``body``'s stance (module docstring); ``qd``, ``qdd`` ``(T, nv)``
    or finite differences; polyhedral cones of ``edges`` edges."""
    import pinocchio as pin

    if not isinstance(body, Body):
        raise RobotError(f"check_motion needs a robots.Body (from robots.lump), got {type(body).__name__}")
    model = body.model
    t = np.atleast_1d(np.asarray(times, dtype=float)) if np.ndim(times) <= 1 else None
    if t is None or t.ndim != 1 or len(t) == 0:
        raise RobotError(f"check_motion: times must be a 1D array of sample times, "
                         f"got shape {np.shape(times)}")
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise RobotError("check_motion: times must be finite and strictly increasing")
    T = len(t)
    Q = _array(q, (T, model.nq), "q")
    V = _derivative(model, t, Q, None) if qd is None else _array(qd, (T, model.nv), "qd")
    A = _derivative(model, t, None, V) if qdd is None else _array(qdd, (T, model.nv), "qdd")
    data = model.createData()
    com = np.array([np.asarray(pin.centerOfMass(model, data, Q[i]), dtype=float) for i in range(T)])
    wrench = np.array([motion_wrench(body, model, data, Q[i], V[i], A[i]) for i in range(T)])
    # wrench_sections holds unit-free geometry: scale forces and torques alike (same prism)
    w = wrench / np.linalg.norm(wrench[:, :3], axis=1, keepdims=True)
    sections = wrench_sections(body.stance, w[:, :3], w[:, 3:], edges)
    margin = np.empty(T)
    held = np.empty(T, dtype=bool)
    for i, s in enumerate(sections):
        p = s.from_world(com[i])[0]
        margin[i] = -np.inf if s.is_empty else float(margin_bounds(s, p)[0])
        held[i] = (not s.is_empty) and bool(s.contains(p))
    bad = np.flatnonzero(~held)
    return MotionCheck(t, com, wrench, held, margin, int(bad[0]) if len(bad) else None, tuple(sections), V, A)


__all__ = ["MotionCheck", "check_motion"]
