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

from dataclasses import dataclass

import numpy as np

from ..contact import Stance, tangent_frame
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
    size = float(np.max(np.linalg.norm(stance.positions - centroid, axis=1)))
    return centroid, (size if size > 0.0 and np.isfinite(size) else 1.0)


def exact_data(stance: Stance, wrench: Wrench3 | None = None) -> ExactData:
    """Build :class:`ExactData` in units of :func:`length_scale` (module docstring)."""
    stance, w = as_stance(stance), as_wrench3(wrench)
    k = len(stance)
    fnorm = float(np.linalg.norm(w.force))
    frame = section_frame(w.force)
    centroid, L = length_scale(stance)
    scaled = (stance.positions - centroid) / L
    pts = np.ascontiguousarray(np.repeat(scaled, 3, axis=0))
    g = np.ascontiguousarray(np.tile(np.eye(3), (k, 1)))
    A, b, Lrows, off = _rows(pts, g, frame, w.torque / (fnorm * L))
    t1, t2 = tangent_frame(stance.normals)
    mu = stance.mu[:, None]
    J = np.stack([stance.normals, mu * t1, mu * t2], axis=1)  # (k, 3, 3), rows
    A3 = A.reshape(4, k, 3).transpose(1, 2, 0)  # (k, 3 axes, 4)
    L3 = Lrows.reshape(2, k, 3).transpose(1, 2, 0)
    B = np.ascontiguousarray(np.einsum("irx,ixp->irp", J, A3))
    E = np.ascontiguousarray(np.einsum("irx,ixp->irp", J, L3))
    centre = frame[:2] @ scaled.mean(axis=0)
    # Rotate the dual to the eigenvectors of sum B_i^T B_i and zero its null directions exactly
    # (one contact, two contacts without friction, ...): there b's component is rounding when
    # forces can balance the wrench, and the barrier would otherwise follow t b.y along a
    # direction that changes no cone -- or it is real, and the wrench cannot be balanced at all.
    lam, V = np.linalg.eigh(np.einsum("irp,irq->pq", B, B))
    B = np.ascontiguousarray(B @ V)
    b = V.T @ b
    null = lam <= 1e-24 * lam.max()  # rounding leaves ~1e-32 of the largest in a true null direction
    unreachable = float(np.abs(b[null]).max()) if null.any() else 0.0
    B[:, :, null] = 0.0
    b[null] = 0.0
    return ExactData(B, E, b, off, J, frame, fnorm, centre, stance.mu.copy(), frame[:2] @ centroid, L,
                     unreachable)


__all__ = ["ExactData", "exact_data", "length_scale"]
