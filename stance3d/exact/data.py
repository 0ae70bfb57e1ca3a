"""The exact-cone problem of a stance, posed in units of the stance's size.

Contact ``i`` has local forces ``w_i = (w0, w1, w2)`` with world force ``f_i = J_i^T w_i``,
``J_i = [n_i; mu_i t1_i; mu_i t2_i]``, so ``f_i`` is in its Coulomb cone iff ``w_i`` is in the
Lorentz cone ``Q`` (:mod:`stance3d.exact.barrier`). The rows are those of
:func:`stance3d.projection` with the three world axes as each contact's "generators".

Scale invariance: positions enter as ``(r_i - o) / L`` (``o`` the contacts' centroid, ``L``
their largest distance from it, :func:`length_scale`) and the torque as ``tau / L``, so the
forces are unchanged and a section point ``x'`` of the scaled problem is the world point
``origin + L x'`` (``origin`` the centroid across the force). A stance scaled by ``s`` then
poses the same numbers (to rounding), and costs the same at the same relative tolerance.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..contact import Stance
from ..problem import Wrench3, _rows, as_stance, as_wrench3, section_frame


@dataclass(frozen=True, eq=False)
class ExactData:
    """The exact-cone problem of a stance in the section frame, in units of ``length``.

    ``B`` ``(k, 3, 4)``, ``E`` ``(k, 3, 2)``, ``b`` ``(4,)``, ``offset`` ``(2,)`` (see
    :mod:`stance3d.exact.barrier`); ``J`` ``(k, 3, 3)`` maps local forces ``w_i`` to world forces
    ``J_i^T w_i`` (per unit ``|f|``); ``frame`` rows ``(u1, u2, a)``; ``scale`` is ``|f|``;
    ``centre`` the contacts' centroid in scaled section coordinates (about ``0``); ``origin``
    ``(2,)`` (m) and ``length`` ``L`` (m) map a scaled section point ``x'`` to the world section
    point ``origin + L x'``; ``unreachable`` the size of the component of ``b`` that no contact
    force can produce. Identity equality (``eq=False``): arrays have no useful ``==``."""

    B: np.ndarray
    E: np.ndarray
    b: np.ndarray
    offset: np.ndarray
    J: np.ndarray
    frame: np.ndarray
    scale: float
    centre: np.ndarray
    mu: np.ndarray
    origin: np.ndarray
    length: float
    unreachable: float = 0.0

    def to_world(self, x: np.ndarray) -> np.ndarray:
        """Scaled section points ``(..., 2)`` as world section points (m)."""
        return self.origin + self.length * np.asarray(x, dtype=float)

    def from_world(self, x: np.ndarray) -> np.ndarray:
        """World section points ``(..., 2)`` (m) in scaled units."""
        return (np.asarray(x, dtype=float) - self.origin) / self.length


def length_scale(stance: Stance) -> tuple[np.ndarray, float]:
    """The contacts' centroid ``(3,)`` and their largest distance from it ``L`` (m; 1 when the
    contacts coincide: one point has no size, and its section is that point or nothing)."""
    stance = as_stance(stance)
    centroid = stance.positions.mean(axis=0)
    d = stance.positions - centroid
    size = math.sqrt(float(np.max(np.einsum("ij,ij->i", d, d))))
    return centroid, (size if size > 0.0 and np.isfinite(size) else 1.0)


@functools.cache
def _axes(k: int) -> np.ndarray:
    """The three world axes as each of ``k`` contacts' generators ``(3 k, 3)`` (read-only)."""
    g = np.ascontiguousarray(np.tile(np.eye(3), (k, 1)))
    g.setflags(write=False)
    return g


def local_axes(normals: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """``J`` ``(k, 3, 3)``: rows ``n_i``, ``mu_i t1_i``, ``mu_i t2_i`` for unit normals ``(k, 3)``
    with ``(t1, t2)`` the documented tangent frame (:func:`stance3d.contact.tangent_frame`, by
    the same arithmetic on Python floats: numpy's per-call cost on these (k, 3) arrays, ~40 us
    there, is a few percent of a whole small section). ``t1`` is ``e_x`` (``e_y`` within ~25 deg
    of ``e_x``) less its normal component, normalised, and ``t2 = n x t1``."""
    rows = []
    for (n0, n1, n2), m in zip(normals.tolist(), mu.tolist(), strict=True):
        x = abs(n0) < 0.9
        d = n0 if x else n1  # ref . n (its other terms are exact zeros)
        a0, a1, a2 = (1.0 if x else 0.0) - d * n0, (0.0 if x else 1.0) - d * n1, -(d * n2)
        r = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
        a0, a1, a2 = a0 / r, a1 / r, a2 / r
        rows.append(((n0, n1, n2), (m * a0, m * a1, m * a2),
                     (m * (n1 * a2 - n2 * a1), m * (n2 * a0 - n0 * a2), m * (n0 * a1 - n1 * a0))))
    return np.array(rows).reshape(len(rows), 3, 3)


def exact_data(stance: Stance, wrench: Wrench3 | None = None,
               scale: tuple[np.ndarray, float] | None = None) -> ExactData:
    """Build :class:`ExactData` in units of :func:`length_scale` (module docstring; ``scale``:
    its value for ``stance`` when the caller has it already)."""
    stance, w = as_stance(stance), as_wrench3(wrench)
    k = len(stance)
    f = w.force
    fnorm = math.sqrt(float(f @ f))
    frame = section_frame(f)
    centroid, L = length_scale(stance) if scale is None else scale
    scaled = (stance.positions - centroid) / L
    A, b, Lrows, off = _rows(np.repeat(scaled, 3, axis=0), _axes(k), frame, w.torque / (fnorm * L))
    J = local_axes(stance.normals, stance.mu)
    # B_i = J_i A_i, E_i = J_i L_i with A_i (3 axes, 4) and L_i (3 axes, 2) contact i's columns
    B = np.matmul(J, A.reshape(4, k, 3).transpose(1, 2, 0))
    E = np.ascontiguousarray(np.matmul(J, Lrows.reshape(2, k, 3).transpose(1, 2, 0)))
    centre = frame[:2] @ scaled.mean(axis=0)
    # Rotate the dual to the eigenvectors of sum B_i^T B_i and zero its null directions exactly
    # (one contact, two contacts without friction, ...): there b's component is rounding when
    # forces can balance the wrench, and the barrier would otherwise follow t b.y along a
    # direction that changes no cone -- or it is real, and the wrench cannot be balanced at all.
    flat = B.reshape(3 * k, 4)
    lam, V = np.linalg.eigh(flat.T @ flat)
    B = np.ascontiguousarray((flat @ V).reshape(k, 3, 4))
    b = V.T @ b
    null = lam <= 1e-24 * lam.max()  # rounding leaves ~1e-32 of the largest in a true null direction
    unreachable = 0.0
    if null.any():
        unreachable = float(np.abs(b[null]).max())
        B[:, :, null] = 0.0
        b[null] = 0.0
    return ExactData(B, E, b, off, J, frame, fnorm, centre, stance.mu.copy(), frame[:2] @ centroid, L,
                     unreachable)


__all__ = ["ExactData", "exact_data", "length_scale"]
