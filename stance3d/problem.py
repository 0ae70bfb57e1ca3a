"""The cross-section of the equilibrium prism as the 2D projection of a polytope (section 6).

With cone generators ``g_j`` (unit, at contact points ``r_j``) and weights ``lambda_j >= 0`` the
contact force is ``F = sum lambda_j g_j`` and its moment about the origin ``M = sum lambda_j
r_j x g_j``. An external force ``f`` through the CoM ``c`` with torque ``tau`` about ``c`` is
balanced when ``F + f = 0`` and ``M + c x f + tau = 0``.

Only the component of ``c`` across ``f`` matters (a CoM moved along ``f`` keeps ``c x f``), so
the feasible CoM set is a cylinder along ``f``. With ``a = -f / |f|`` ("up") and the frame

    u1 = unit projection of e_x across a (of e_y when a is within ~25 deg of e_x), u2 = a x u1,

and ``c = s u1 + t u2 + h a``, ``c x f = |f| (s u2 - t u1)``, so equilibrium reads

    sum lambda_j g_j = a,   a . (M + tau') = 0,   (s, t) = (-(M + tau') . u2, (M + tau') . u1)

with everything divided by ``|f|`` (``tau' = tau / |f|``): a polytope in ``lambda`` (4 equations,
``m`` unknowns) and a linear map to the plane. Under gravity ``a = e_z``, ``(u1, u2) = (e_x,
e_y)`` and ``(s, t) = (x, y)``, the design's ``(-M_y, M_x) / mg``.

Generators and moments are taken about the contacts' centroid ``o`` (for conditioning: the
torque rows then scale with the stance's size, not its distance from the origin) and the
section is shifted back by ``o``'s component across ``f``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from stance2d._validate import vector
from stance2d.errors import StanceError

from .contact import Stance, cross3


def as_stance(stance: object) -> Stance:
    """``stance`` itself, or a clear error when it is not a :class:`stance3d.Stance`."""
    if not isinstance(stance, Stance):
        raise StanceError(f"stance must be a stance3d.Stance, got {type(stance).__name__}; build one with "
                          "stance3d.Stance([...]) or stance3d.Stance.from_arrays(positions, normals, mu)")
    return stance


@dataclass(frozen=True)
class Wrench3:
    """An external wrench on the body: ``force`` ``(3,)`` N through the CoM, ``torque`` ``(3,)``
    N m about the CoM. Only directions and ratios matter for the region."""

    force: np.ndarray
    torque: np.ndarray

    def __init__(self, force: object = (0.0, 0.0, -1.0), torque: object = (0.0, 0.0, 0.0)):
        f = vector(force, 3, "force", "wrench")
        if not np.linalg.norm(f) > 0:
            raise StanceError("wrench: force must be non-zero (the region is a cylinder along it)")
        object.__setattr__(self, "force", f)
        object.__setattr__(self, "torque", vector(torque, 3, "torque", "wrench"))

    @classmethod
    def gravity(cls) -> Wrench3:
        return cls()


def as_wrench3(wrench: object) -> Wrench3:
    if wrench is None:
        return Wrench3()
    if not isinstance(wrench, Wrench3):
        raise StanceError(f"wrench must be a stance3d.Wrench3 or None, got {type(wrench).__name__}")
    return wrench


def section_frame(force: np.ndarray) -> np.ndarray:
    """Rows ``(u1, u2, a)``: the orthonormal frame of the section across ``force`` ``(3,)``."""
    a = -np.asarray(force, dtype=float)
    a = a / np.linalg.norm(a)
    ref = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u1 = ref - (ref @ a) * a
    u1 /= np.linalg.norm(u1)
    return np.array([u1, cross3(a, u1), a])


@dataclass(frozen=True)
class Projection:
    """``{lambda >= 0 : A lambda = b}`` projected by ``lambda -> L lambda + offset``.

    ``A`` ``(4, m)``, ``b`` ``(4,)``, ``L`` ``(2, m)``, ``offset`` ``(2,)`` m; ``frame`` rows
    ``(u1, u2, a)``; ``generators`` ``(m, 3)`` unit and ``owner`` ``(m,)`` the contact of each.
    """

    A: np.ndarray
    b: np.ndarray
    L: np.ndarray
    offset: np.ndarray
    frame: np.ndarray
    generators: np.ndarray
    owner: np.ndarray

    @property
    def scale(self) -> float:
        """Size of the torque rows (m): tolerances on the section are relative to it."""
        return max(1.0, float(np.abs(self.A[3]).max(initial=0.0)))


def generator_set(stance: Stance, edges: int = 8, cone: str = "inscribed") -> tuple[np.ndarray, np.ndarray]:
    """Unit cone generators ``(m, 3)`` of the stance and their contacts ``(m,)``."""
    g, owner = stance.generators(edges, cone)
    return g / np.linalg.norm(g, axis=1, keepdims=True), owner


def projection(stance: Stance, wrench: Wrench3 | None = None, edges: int = 8,
               cone: str = "inscribed") -> Projection:
    """The polytope and map whose image is the cross-section (module docstring)."""
    stance, w = as_stance(stance), as_wrench3(wrench)
    g, owner = generator_set(stance, edges, cone)
    frame = section_frame(w.force)
    u1, u2, a = frame
    mag = float(np.linalg.norm(w.force))
    o = stance.positions.mean(axis=0)
    moment = cross3(stance.positions[owner] - o, g)  # (m, 3) about the centroid
    tau = w.torque / mag
    A = np.vstack([g.T, (moment @ a)[None, :]])
    b = np.concatenate([a, [-(tau @ a)]])
    L = np.vstack([-(moment @ u2), moment @ u1])
    offset = np.array([-(tau @ u2) + o @ u1, tau @ u1 + o @ u2])
    for arr in (A, b, L, offset, frame, g, owner):
        arr.setflags(write=False)
    return Projection(A, b, L, offset, frame, g, owner)
