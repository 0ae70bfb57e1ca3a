"""External wrenches and wrench neighbourhoods (sections 2.1 and 4.1).

A wrench ``(f_ext, tau_ext)`` acts on the body with ``tau_ext`` the torque about its centre of
mass. Neighbourhoods use the paper's homogeneous coordinates ``p = f_x / f_y`` and
``q = tau_ext / f_y`` with ``f_y < 0`` near gravity, so ``(p, q) = (0, 0)`` is the nominal
gravitational wrench and a wrench of coordinates ``(p, q)`` is ``f_ext = w (-p, -1)``,
``tau_ext = -w q`` for any weight ``w > 0`` (equilibrium is homogeneous in the wrench). ``q`` is
then the signed horizontal offset of the wrench's line of action from the centre of mass.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .errors import StanceError
from .frozen import Value
from .validate import array, scalar, vector


@dataclass(frozen=True, eq=False)
class Wrench(Value):
    """An external wrench: ``force`` (N, shape ``(2,)``, read-only) and ``torque`` (N m) about the
    CoM; compared by value (:mod:`stance2d.frozen`)."""

    force: np.ndarray
    torque: float = 0.0

    def __init__(self, force: Sequence[float] = (0.0, -1.0), torque: float = 0.0):
        f = vector(force, 2, "force", "wrench")
        if not np.any(f != 0):
            raise StanceError("wrench: force must be non-zero (a pure torque has no strip)")
        with np.errstate(over="ignore"):
            squared = float(f @ f)
        if not np.isfinite(squared):  # every solver squares it: beyond ~1e154 N it overflows
            raise StanceError(f"wrench: force is too large (its squared norm overflows), got {f.tolist()}")
        f.setflags(write=False)
        object.__setattr__(self, "force", f)
        object.__setattr__(self, "torque", scalar(torque, "torque", "wrench"))

    @classmethod
    def gravity(cls, weight: float = 1.0) -> Wrench:
        """The nominal gravitational wrench: force ``(0, -weight)``, no torque."""
        w = scalar(weight, "weight", "wrench")
        if not w > 0:
            raise StanceError(f"wrench: weight must be > 0, got {w}")
        return cls((0.0, -w), 0.0)

    @classmethod
    def from_pq(cls, p: float, q: float, weight: float = 1.0) -> Wrench:
        """The wrench of homogeneous coordinates ``(p, q)`` (section 4.1) and weight ``w``."""
        w = scalar(weight, "weight", "wrench")
        if not w > 0:
            raise StanceError(f"wrench: weight must be > 0, got {w}")
        return cls((-w * scalar(p, "p", "wrench"), -w), -w * scalar(q, "q", "wrench"))

    @property
    def pq(self) -> tuple[float, float]:
        """The homogeneous coordinates ``(p, q)``; an error when ``f_y = 0``."""
        fx, fy = self.force
        if fy == 0:
            raise StanceError("wrench: (p, q) needs a non-zero vertical force")
        return float(fx / fy), float(self.torque / fy)

    @property
    def direction(self) -> np.ndarray:
        """The unit direction of the force."""
        return self.force / np.linalg.norm(self.force)


def as_wrench(wrench: Wrench | None) -> Wrench:
    """``None`` is the nominal gravitational wrench."""
    if wrench is None:
        return Wrench((0.0, -1.0), 0.0)
    if not isinstance(wrench, Wrench):
        raise StanceError(f"wrench must be a Wrench or None, got {type(wrench).__name__}")
    return wrench


@dataclass(frozen=True, eq=False)
class WrenchPolygon(Value):
    """A convex wrench neighbourhood given by its vertices in the ``(p, q)`` plane.

    By Theorem 2 (and the remark after it) the robust region of a convex neighbourhood is the
    intersection of the strips of its vertices. ``vertices`` has shape ``(m, 2)``, ``m >= 1``.
    """

    vertices: np.ndarray

    def __init__(self, vertices: object):
        v = array(vertices, "vertices", "wrench polygon")
        if v.ndim != 2 or v.shape[1] != 2 or len(v) == 0:
            raise StanceError(f"wrench polygon: vertices must have shape (m, 2), got {v.shape}")
        if not np.all(np.isfinite(v)):
            raise StanceError("wrench polygon: vertices must be finite")
        v = v.copy()
        v.setflags(write=False)
        object.__setattr__(self, "vertices", v)

    def wrenches(self, weight: float = 1.0) -> list[Wrench]:
        """The wrench of each vertex."""
        return [Wrench.from_pq(p, q, weight) for p, q in self.vertices]


@dataclass(frozen=True, eq=False)
class WrenchBox(WrenchPolygon):
    """The rectangular neighbourhood ``[kappa1, kappa2] x [nu1, nu2]`` of section 4.1."""

    kappa: tuple[float, float] = (0.0, 0.0)
    nu: tuple[float, float] = (0.0, 0.0)

    def __init__(self, kappa: Sequence[float], nu: Sequence[float]):
        k = vector(kappa, 2, "kappa", "wrench box")
        n = vector(nu, 2, "nu", "wrench box")
        if k[0] > k[1]:
            raise StanceError(f"wrench box: kappa must be (low, high), got {k.tolist()}")
        if n[0] > n[1]:
            raise StanceError(f"wrench box: nu must be (low, high), got {n.tolist()}")
        object.__setattr__(self, "kappa", (float(k[0]), float(k[1])))
        object.__setattr__(self, "nu", (float(n[0]), float(n[1])))
        super().__init__([(k[0], n[0]), (k[1], n[0]), (k[1], n[1]), (k[0], n[1])])

    @classmethod
    def symmetric(cls, kappa: float, nu: float) -> WrenchBox:
        """``[-kappa, kappa] x [-nu, nu]`` as in Example 3."""
        k, n = scalar(kappa, "kappa", "wrench box"), scalar(nu, "nu", "wrench box")
        return cls((-k, k), (-n, n))


def as_wrench_polygon(W: object) -> WrenchPolygon:
    """``W`` itself, or a clear error when it is not a :class:`WrenchPolygon` (or ``WrenchBox``)."""
    if not isinstance(W, WrenchPolygon):
        raise StanceError(f"W must be a WrenchBox or WrenchPolygon, got {type(W).__name__}")
    return W
