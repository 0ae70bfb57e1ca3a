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
section is shifted back by ``o``'s component across ``f``. The rows are built by compiled loops:
for a small stance numpy's per-call overhead would cost more than the whole simplex.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from stance2d.errors import StanceError
from stance2d.frozen import Value
from stance2d.jit import kernel
from stance2d.validate import instance, vector

from .contact import Stance, cone_parameters


def as_stance(stance: object) -> Stance:
    """``stance`` itself, or a clear error when it is not a :class:`stance3d.Stance`."""
    return instance(stance, Stance, "stance", "stance3d.Stance", "build one with stance3d.Stance([...]) "
                    "or stance3d.Stance.from_arrays(positions, normals, mu)")


_NO_TORQUE = (0.0, 0.0, 0.0)  # the default (by identity: its array is built once)
_ZERO_TORQUE = np.zeros(3)
_ZERO_TORQUE.setflags(write=False)


def _vector3(value: object, field: str) -> np.ndarray:
    """:func:`stance2d.validate.vector` of length 3 for a wrench, as a read-only copy (the
    check that fails repeated by ``vector`` for its message)."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.shape != (3,):
        vector(value, 3, field, "wrench")  # raises, naming the field
    x, y, z = arr.tolist()  # type: ignore[union-attr]  # (Python floats: cheaper than np.isfinite)
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        vector(value, 3, field, "wrench")  # raises, naming the field
    arr.setflags(write=False)  # type: ignore[union-attr]
    return arr  # type: ignore[return-value]


@dataclass(frozen=True, eq=False)
class Wrench3(Value):
    """An external wrench on the body: ``force`` ``(3,)`` N through the CoM, ``torque`` ``(3,)``
    N m about the CoM (read-only, compared by value). Only directions and ratios matter for the
    region."""

    force: np.ndarray
    torque: np.ndarray

    def __init__(self, force: object = (0.0, 0.0, -1.0), torque: object = _NO_TORQUE):
        f = _vector3(force, "force")
        x, y, z = f.tolist()
        if x == 0.0 and y == 0.0 and z == 0.0:
            raise StanceError("wrench: force must be non-zero (the region is a cylinder along it)")
        # (Python floats: a product overflows to inf without numpy's warning machinery, and the
        # check costs a fraction of a microsecond, paid by every wrench a trajectory builds)
        if not math.isfinite(x * x + y * y + z * z):  # every solver squares it: beyond ~1e154 N
            raise StanceError(f"wrench: force is too large (its squared norm overflows), got {f.tolist()}")
        object.__setattr__(self, "force", f)
        object.__setattr__(self, "torque", _ZERO_TORQUE if torque is _NO_TORQUE
                           else _vector3(torque, "torque"))

    @classmethod
    def gravity(cls) -> Wrench3:
        return cls()


_GRAVITY = Wrench3()  # immutable; built once because validating it costs more than a small section


def as_wrench3(wrench: object) -> Wrench3:
    if wrench is None:
        return _GRAVITY
    if not isinstance(wrench, Wrench3):
        raise StanceError(f"wrench must be a stance3d.Wrench3 or None, got {type(wrench).__name__}")
    return wrench


def section_frame(force: np.ndarray) -> np.ndarray:
    """Rows ``(u1, u2, a)``: the orthonormal frame of the section across ``force`` ``(3,)``."""
    fx, fy, fz = (float(v) for v in force)
    nrm = math.sqrt(fx * fx + fy * fy + fz * fz)
    a = (-fx / nrm, -fy / nrm, -fz / nrm)
    ref = (1.0, 0.0, 0.0) if abs(a[0]) < 0.9 else (0.0, 1.0, 0.0)
    d = ref[0] * a[0] + ref[1] * a[1] + ref[2] * a[2]
    u = (ref[0] - d * a[0], ref[1] - d * a[1], ref[2] - d * a[2])
    nu = math.sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
    u1 = (u[0] / nu, u[1] / nu, u[2] / nu)
    u2 = (a[1] * u1[2] - a[2] * u1[1], a[2] * u1[0] - a[0] * u1[2], a[0] * u1[1] - a[1] * u1[0])
    return np.array([u1, u2, a])


@dataclass(frozen=True, eq=False)
class Projection(Value):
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


@kernel()
def _polyhedral(normals, mu, edges, scale, phase):
    """:func:`stance3d.contact.cone_edges`, normalised, compiled (same tangent frame and phase)."""
    k = normals.shape[0]
    g = np.empty((k * edges, 3))
    for i in range(k):
        n0, n1, n2 = normals[i, 0], normals[i, 1], normals[i, 2]
        r0, r1 = (1.0, 0.0) if abs(n0) < 0.9 else (0.0, 1.0)
        d = r0 * n0 + r1 * n1
        t0, t1, t2 = r0 - d * n0, r1 - d * n1, -d * n2
        nt = np.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
        t0, t1, t2 = t0 / nt, t1 / nt, t2 / nt
        s0, s1, s2 = n1 * t2 - n2 * t1, n2 * t0 - n0 * t2, n0 * t1 - n1 * t0
        for j in range(edges):
            phi = phase + 2.0 * np.pi * j / edges
            c, sn = np.cos(phi), np.sin(phi)
            rad = scale * mu[i]
            x = n0 + rad * (c * t0 + sn * s0)
            y = n1 + rad * (c * t1 + sn * s1)
            z = n2 + rad * (c * t2 + sn * s2)
            ng = np.sqrt(x * x + y * y + z * z)
            g[i * edges + j, 0] = x / ng
            g[i * edges + j, 1] = y / ng
            g[i * edges + j, 2] = z / ng
    return g


@kernel()
def _rows(points, g, frame, tau):
    """``A``, ``b``, ``L``, ``offset`` for generators ``g`` ``(m, 3)`` at ``points`` ``(m, 3)``,
    moments about the points' centroid ``o`` and ``tau`` the torque over ``|f|``."""
    m = g.shape[0]
    o = np.zeros(3)
    for j in range(m):
        for q in range(3):
            o[q] += points[j, q] / m
    A = np.empty((4, m))
    L = np.empty((2, m))
    for j in range(m):
        r0, r1, r2 = points[j, 0] - o[0], points[j, 1] - o[1], points[j, 2] - o[2]
        x0 = r1 * g[j, 2] - r2 * g[j, 1]
        x1 = r2 * g[j, 0] - r0 * g[j, 2]
        x2 = r0 * g[j, 1] - r1 * g[j, 0]
        for q in range(3):
            A[q, j] = g[j, q]
        A[3, j] = x0 * frame[2, 0] + x1 * frame[2, 1] + x2 * frame[2, 2]
        L[0, j] = -(x0 * frame[1, 0] + x1 * frame[1, 1] + x2 * frame[1, 2])
        L[1, j] = x0 * frame[0, 0] + x1 * frame[0, 1] + x2 * frame[0, 2]
    b = np.empty(4)
    for q in range(3):
        b[q] = frame[2, q]
    ta = tau[0] * frame[2, 0] + tau[1] * frame[2, 1] + tau[2] * frame[2, 2]
    b[3] = -ta
    off = np.empty(2)
    t1 = tau[0] * frame[0, 0] + tau[1] * frame[0, 1] + tau[2] * frame[0, 2]
    t2 = tau[0] * frame[1, 0] + tau[1] * frame[1, 1] + tau[2] * frame[1, 2]
    off[0] = -t2 + o[0] * frame[0, 0] + o[1] * frame[0, 1] + o[2] * frame[0, 2]
    off[1] = t1 + o[0] * frame[1, 0] + o[1] * frame[1, 1] + o[2] * frame[1, 2]
    return A, b, L, off


@kernel()
def _frame_of(f):
    """:func:`section_frame` compiled, by the same arithmetic (same bits)."""
    fx, fy, fz = f[0], f[1], f[2]
    nrm = math.sqrt(fx * fx + fy * fy + fz * fz)
    a0, a1, a2 = -fx / nrm, -fy / nrm, -fz / nrm
    if abs(a0) < 0.9:
        r0, r1, r2 = 1.0, 0.0, 0.0
    else:
        r0, r1, r2 = 0.0, 1.0, 0.0
    d = r0 * a0 + r1 * a1 + r2 * a2
    u0, u1, u2 = r0 - d * a0, r1 - d * a1, r2 - d * a2
    nu = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
    u0, u1, u2 = u0 / nu, u1 / nu, u2 / nu
    out = np.empty((3, 3))
    out[0, 0], out[0, 1], out[0, 2] = u0, u1, u2
    out[1, 0], out[1, 1], out[1, 2] = a1 * u2 - a2 * u1, a2 * u0 - a0 * u2, a0 * u1 - a1 * u0
    out[2, 0], out[2, 1], out[2, 2] = a0, a1, a2
    return out


@kernel()
def _rows_wrenches(points, g, forces, torques):
    """:func:`projection`'s rows for one stance (generators ``g`` at ``points``) under each of
    ``n`` wrenches ``(forces, torques)`` ``(n, 3)``: ``A`` ``(n, 4, m)``, ``b`` ``(n, 4)``, ``L``
    ``(n, 2, m)``, ``offset`` ``(n, 2)`` and ``frames`` ``(n, 3, 3)``, by the compiled arithmetic
    of the single-wrench path (same bits)."""
    n, m = forces.shape[0], g.shape[0]
    A = np.empty((n, 4, m))
    b = np.empty((n, 4))
    L = np.empty((n, 2, m))
    off = np.empty((n, 2))
    frames = np.empty((n, 3, 3))
    for v in range(n):
        f = forces[v]
        frame = _frame_of(f)
        mag = math.sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2])
        tau = torques[v] / mag
        A[v], b[v], L[v], off[v] = _rows(points, g, frame, tau)
        frames[v] = frame
    return A, b, L, off, frames


def unit_generators(stance: Stance, edges: int, cone: str) -> tuple[np.ndarray, np.ndarray]:
    """Unit cone generators ``(m, 3)`` and their contacts ``(m,)`` (read-only): compiled for
    polyhedral cones (the arithmetic every section shares), :func:`generator_set` when some are
    explicit. Cached on the (immutable) stance per ``(edges, cone)``: a trajectory or a batch
    asks for the same cones again, and building them costs more than a small section."""
    cache = stance.__dict__.setdefault("_unit_generators", {})  # derived, not a field
    key = (int(edges), str(cone))
    hit = cache.get(key)
    if hit is not None:
        return hit
    if all(g is None for g in stance.explicit):
        scale, phase = cone_parameters(edges, cone)
        # writable copies: the batch kernels call _polyhedral and _rows with fresh arrays, and a
        # read-only argument would be another numba type (the kernel compiled twice)
        g = _polyhedral(np.array(stance.normals), np.array(stance.mu, dtype=float), edges, scale, phase)
        owner = np.repeat(np.arange(len(stance)), edges)
    else:
        g, owner = generator_set(stance, edges, cone)
        g = np.ascontiguousarray(g)
    for arr in (g, owner):
        arr.setflags(write=False)
    cache[key] = (g, owner)
    return g, owner


def projection(stance: Stance, wrench: Wrench3 | None = None, edges: int = 8,
               cone: str = "inscribed") -> Projection:
    """The polytope and map whose image is the cross-section (module docstring).

    Moments are taken about the centroid of the generators' points (the contacts' centroid
    when every contact has the same number of generators)."""
    stance, w = as_stance(stance), as_wrench3(wrench)
    g, owner = unit_generators(stance, edges, cone)
    frame = section_frame(w.force)
    tau = w.torque / math.hypot(*w.force)
    points = np.ascontiguousarray(stance.positions[owner])
    A, b, L, offset = _rows(points, np.array(g), frame, tau)  # writable (see unit_generators)
    for arr in (A, b, L, offset, frame, g, owner):
        arr.setflags(write=False)
    return Projection(A, b, L, offset, frame, g, owner)

