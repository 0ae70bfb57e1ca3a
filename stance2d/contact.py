"""Planar contacts and stances (section 2.1).

A contact is a point ``x_i``, an inward unit normal ``n_i`` (the direction in which the contact
can push the body) and a friction coefficient ``mu >= 0``. Its Coulomb cone ``C_i`` is spanned by
the unit edges ``C_l`` (the normal rotated counter-clockwise by ``atan(mu)``) and ``C_r``
(clockwise), so ``C_i = {a C_l + b C_r : a, b >= 0}`` as in section 2.1.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .errors import StanceError
from .frozen import Value, readonly
from .validate import array, contact_list, instance, scalar, unit, unit_rows, vector

MU_MAX = 1e4
"""The largest friction coefficient accepted (2D and 3D). A cone of half-angle atan(mu) differs
from the whole half-plane (half-space) by ~1/mu rad, and beyond ~1e4 the unit generators'
normal components (~1/mu) fall to the level where the solvers' 1e-9 feasibility tolerances no
longer tell a cone from its tangent plane: a larger mu is refused rather than answered wrongly.
Friction that high is effectively a bonded contact."""
MU_WHY = " (MU_MAX: beyond it the cone is a half-space to the solvers' tolerance)"


def rotate(v: np.ndarray, angle: np.ndarray | float) -> np.ndarray:
    """Rotate 2-vectors ``v`` (shape ``(..., 2)``) counter-clockwise by ``angle`` radians."""
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Planar cross product ``a_x b_y - a_y b_x`` over the last axis."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def as_stance(stance: object) -> Stance:
    """``stance`` itself, or a clear error when it is not a :class:`Stance`."""
    return instance(stance, Stance, "stance", "Stance",
                    "build one with Stance([...]) or Stance.from_arrays(positions, normals, mu)")


@dataclass(frozen=True, eq=False)
class Contact(Value):
    """A frictional point contact in the plane.

    ``position`` in metres, ``normal`` inward (normalised on construction), ``mu`` dimensionless.
    An immutable value: ``==`` and ``hash`` compare the fields exactly (:mod:`stance2d.frozen`).
    """

    position: np.ndarray
    normal: np.ndarray
    mu: float = 0.0

    def __init__(self, position: Sequence[float], normal: Sequence[float], mu: float = 0.0,
                 *, name: str = "contact"):
        object.__setattr__(self, "position", readonly(vector(position, 2, "position", name)))
        object.__setattr__(self, "normal", readonly(unit(normal, 2, "normal", name)))
        object.__setattr__(self, "mu", scalar(mu, "mu", name, minimum=0.0, maximum=MU_MAX, why=MU_WHY))

    @property
    def edges(self) -> tuple[np.ndarray, np.ndarray]:
        """The cone edges ``(C_l, C_r)`` as unit vectors."""
        g = np.arctan(self.mu)
        return rotate(self.normal, g), rotate(self.normal, -g)


@dataclass(frozen=True, eq=False)
class Stance(Value):
    """``k`` planar contacts, stored as arrays for vectorised computation.

    Attributes: ``positions`` ``(k, 2)`` m, ``normals`` ``(k, 2)`` unit, ``mu`` ``(k,)``,
    ``left`` and ``right`` ``(k, 2)`` the unit cone edges ``C_l``, ``C_r`` (all read-only).
    An immutable value: ``==`` and ``hash`` compare the arrays exactly (:mod:`stance2d.frozen`).
    """

    positions: np.ndarray
    normals: np.ndarray
    mu: np.ndarray
    left: np.ndarray = field(repr=False)
    right: np.ndarray = field(repr=False)

    def __init__(self, contacts: Iterable[Contact | dict | tuple]):
        items = contact_list(contacts, Contact, "position, normal, mu")
        cls = type(self)
        cls._fill(self, np.array([c.position for c in items]), np.array([c.normal for c in items]),
                  np.array([c.mu for c in items]))

    @staticmethod
    def _fill(self: Stance, pos: np.ndarray, nor: np.ndarray, mu: np.ndarray) -> None:
        g = np.arctan(mu)
        for name, val in (("positions", pos), ("normals", nor), ("mu", mu),
                          ("left", rotate(nor, g)), ("right", rotate(nor, -g))):
            val = np.ascontiguousarray(val, dtype=float)
            val.setflags(write=False)
            object.__setattr__(self, name, val)

    @classmethod
    def from_arrays(cls, positions: object, normals: object, mu: object) -> Stance:
        """Build from ``(k, 2)`` positions, ``(k, 2)`` normals and ``(k,)`` (or scalar) mu.

        Validated row by row, vectorised: the error names the first offending contact.
        """
        pos, nor, mus = array(positions, "positions"), array(normals, "normals"), array(mu, "mu")
        if pos.ndim != 2 or pos.shape[1] != 2 or len(pos) == 0:
            raise StanceError(f"positions must have shape (k, 2) with k >= 1, got {pos.shape}")
        if nor.shape != pos.shape:
            raise StanceError(f"normals must have the shape of positions {pos.shape}, got {nor.shape}")
        if mus.ndim > 1 or (mus.ndim == 1 and len(mus) != len(pos)):
            raise StanceError(f"mu must be a scalar or have shape ({len(pos)},), got {mus.shape}")
        mus = np.broadcast_to(mus, (len(pos),)).copy()
        finite = np.all(np.isfinite(nor), axis=1)
        units, norms = unit_rows(np.where(finite[:, None], nor, 0.0))
        checks = (("position", ~np.all(np.isfinite(pos), axis=1), "must be finite"),
                  ("normal", ~finite, "must be finite"),
                  ("normal", ~(norms > 1e-12), "must be non-zero"),
                  ("mu", ~np.isfinite(mus), "must be finite"),
                  ("mu", mus < 0, "must be >= 0.0"),
                  ("mu", mus > MU_MAX, f"must be <= {MU_MAX:g}{MU_WHY}"))
        for fieldname, bad, what in checks:
            if np.any(bad):
                i = int(np.flatnonzero(bad)[0])
                value = {"position": pos, "normal": nor, "mu": mus}[fieldname][i]
                raise StanceError(f"contact {i}: {fieldname} {what}, got {np.asarray(value).tolist()}")
        self = object.__new__(cls)
        # normalised as ``validate.unit`` does: by the largest component first (no overflow),
        # rows already unit to rounding kept, so a stance rebuilt from its arrays is bit-identical
        cls._fill(self, pos, units, mus)
        return self

    def __len__(self) -> int:
        return len(self.positions)

    def __getitem__(self, i: int) -> Contact:
        return Contact(self.positions[i], self.normals[i], float(self.mu[i]))

    def __iter__(self):
        return (self[i] for i in range(len(self)))

    @cached_property
    def generators(self) -> np.ndarray:
        """The ``2k`` cone edges in the paper's column order ``C_1l, C_1r, ..., C_kl, C_kr``
        (read-only, computed once)."""
        return readonly(np.stack([self.left, self.right], axis=1).reshape(-1, 2))

    @cached_property
    def generator_points(self) -> np.ndarray:
        """The contact point of each generator, ``(2k, 2)`` (read-only, computed once)."""
        return readonly(np.repeat(self.positions, 2, axis=0))

    def subset(self, indices: Sequence[int]) -> Stance:
        """The stance made of the contacts ``indices`` (in that order)."""
        try:
            idx = list(indices)
        except TypeError as exc:
            raise StanceError(f"subset: indices must be a sequence of contact indices, got "
                              f"{type(indices).__name__}") from exc
        for i in idx:
            if not (isinstance(i, int | np.integer) and not isinstance(i, bool)):
                raise StanceError(f"subset: indices must be integers, got {i!r}")
            if not 0 <= i < len(self):
                raise StanceError(f"contact index {i} out of range for a {len(self)}-contact stance")
        return Stance(self[i] for i in idx)

    def transformed(self, rotation: float = 0.0, translation: Sequence[float] = (0.0, 0.0)) -> Stance:
        """The stance rotated by ``rotation`` radians about the origin, then translated."""
        rotation = scalar(rotation, "rotation", "transformed")
        t = vector(translation, 2, "translation", "transformed")
        return Stance.from_arrays(rotate(self.positions, rotation) + t,
                                  rotate(self.normals, rotation), self.mu)

    def mirrored(self) -> Stance:
        """The stance reflected through the vertical axis (x -> -x)."""
        flip = np.array([-1.0, 1.0])
        return Stance.from_arrays(self.positions * flip, self.normals * flip, self.mu)
