"""Convex sets of external wrenches: the 3D wrench neighbourhoods of robust regions.

A :class:`WrenchSet` is the convex hull of its ``vertices``, rows ``(fx, fy, fz, tx, ty, tz)``:
a net external force through the CoM (gravity included) and a torque about the CoM, world
axes. Under one wrench the feasible CoM set is a prism along its force; the robust region of the
set is the intersection over its vertices (:func:`stance3d.robust_region`).

* :meth:`WrenchSet.box` carries stance2d's homogeneous coordinates (section 4.1 of the paper)
  to 3D: the vertex of ``(p, q)`` is ``f = w (-p_x, -p_y, -1)``, ``tau = -w (q_x, q_y, q_z)``, so
  ``(p, q) = 0`` is gravity; ``p`` tilts the force (``-p`` is its horizontal part per unit
  weight) and ``q`` is a torque per unit weight (a lever arm in metres). The 2D box
  ``[kappa1, kappa2] x [nu1, nu2]`` of the x-z plane is the 3D box with ``p_x`` in the kappa
  interval, ``p_y = 0`` and ``q_y`` in ``[-nu2, -nu1]`` (the 2D torque axis is -y).
* :meth:`WrenchSet.zonotope` is a sum of intervals ``center + sum_j t_j g_j``, ``|t_j| <= 1``
  (limb accelerations within bounds): it keeps ``center`` and ``generators``, so that
  :func:`stance3d.disturbance_scale` can decide it from the contact wrench cone's facets
  without its ``2^m`` vertices; ``vertices`` enumerates them when asked.

``nominal`` is the wrench the set is centred on (what :func:`stance3d.disturbance_scale` scales
about): pure gravity by default, its weight the mean of ``-f_z`` over the vertices.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from stance2d.errors import StanceError
from stance2d.validate import scalar, vector

from ..problem import Wrench3

MAX_GENERATORS = 16  # a zonotope's vertex list is enumerated only up to 2^16 sign patterns


def _rows(value: object, field: str, where: str) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise StanceError(f"{where}: {field} must be numbers, got {value!r}") from exc
    if arr.ndim == 1 and arr.shape == (6,):
        arr = arr[None]
    if arr.ndim != 2 or arr.shape[1] != 6 or len(arr) == 0:
        raise StanceError(f"{where}: {field} must have shape (n, 6) (force, torque), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(arr), axis=1))[0])
        raise StanceError(f"{where}: {field} must be finite (row {bad} is {arr[bad].tolist()})")
    return arr


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class WrenchSet:
    """The convex hull of wrenches (module docstring). ``vertices`` ``(n, 6)`` (as given, repeats
    removed; for a zonotope
    the ``2^m`` sign patterns, duplicates removed, enumerated on first use), ``nominal`` ``(6,)``,
    ``center`` ``(6,)`` and ``generators`` ``(m, 6)`` for a zonotope (``None`` otherwise)."""

    _vertices: np.ndarray | None
    nominal: np.ndarray
    center: np.ndarray | None = None
    generators: np.ndarray | None = None

    def __init__(self, wrenches: object, nominal: object = None, *, _zonotope: tuple | None = None):
        if _zonotope is not None:
            center, gens = _zonotope
            object.__setattr__(self, "_vertices", None)
            object.__setattr__(self, "center", _frozen(center))
            object.__setattr__(self, "generators", _frozen(gens))
            # a zonotope's vertices average to its centre
            mean_fz = float(center[2])
        else:
            V = _rows(wrenches, "wrenches", "wrench set")
            zero = np.linalg.norm(V[:, :3], axis=1) <= 1e-12 * max(1.0, float(np.abs(V).max()))
            if zero.any():
                raise StanceError(f"wrench set: wrenches row {int(np.flatnonzero(zero)[0])} has a zero force "
                                  "(the feasible CoM set is a prism along the force)")
            if len(V) > 1:  # repeated rows removed, the given order kept
                V = V[np.sort(np.unique(V, axis=0, return_index=True)[1])]
            object.__setattr__(self, "_vertices", _frozen(V))
            object.__setattr__(self, "center", None)
            object.__setattr__(self, "generators", None)
            mean_fz = float(V[:, 2].mean())
        if nominal is None:
            if not -mean_fz > 0:
                raise StanceError("wrench set: nominal must be given when the mean vertical force is not "
                                  f"downward (mean f_z = {mean_fz:.3g})")
            n = np.array([0.0, 0.0, mean_fz, 0.0, 0.0, 0.0])
        else:
            n = vector(nominal, 6, "nominal", "wrench set")
            if not np.linalg.norm(n[:3]) > 0:
                raise StanceError("wrench set: nominal must have a non-zero force")
        object.__setattr__(self, "nominal", _frozen(n))

    # ------------------------------------------------------------------ constructors
    @classmethod
    def box(cls, p: object = ((0.0, 0.0), (0.0, 0.0)), q: object = ((0.0, 0.0), (0.0, 0.0), (0.0, 0.0)),
            weight: float = 1.0) -> WrenchSet:
        """The box of homogeneous coordinates ``p = ((px0, px1), (py0, py1))`` and ``q = ((qx0,
        qx1), (qy0, qy1), (qz0, qz1))``: vertex wrenches ``f = w (-p_x, -p_y, -1)``, ``tau = -w
        (q_x, q_y, q_z)`` (up to 32, fewer when intervals are points). Its nominal is gravity
        of ``weight``."""
        w = scalar(weight, "weight", "wrench box")
        if not w > 0:
            raise StanceError(f"wrench box: weight must be > 0, got {w}")
        iv = []
        for name, spec, count in (("p", p, 2), ("q", q, 3)):
            try:
                arr = np.array(spec, dtype=float)
            except (TypeError, ValueError) as exc:
                raise StanceError(f"wrench box: {name} must be {count} (low, high) intervals, "
                                  f"got {spec!r}") from exc
            if arr.shape != (count, 2):
                raise StanceError(f"wrench box: {name} must have shape ({count}, 2) (low, high per axis), "
                                  f"got {arr.shape}")
            if not np.all(np.isfinite(arr)):
                raise StanceError(f"wrench box: {name} must be finite, got {arr.tolist()}")
            for axis, (lo, hi) in zip("xyz", arr, strict=False):
                if lo > hi:
                    raise StanceError(f"wrench box: {name}_{axis} must be (low, high), got ({lo}, {hi})")
                iv.append(sorted({float(lo), float(hi)}))
        rows = [(-w * px, -w * py, -w, -w * qx, -w * qy, -w * qz)
                for px, py, qx, qy, qz in itertools.product(*iv)]
        return cls(rows, nominal=(0.0, 0.0, -w, 0.0, 0.0, 0.0))

    @classmethod
    def zonotope(cls, center: object, generators: object, nominal: object = None) -> WrenchSet:
        """``{center + sum_j t_j generators[j] : |t_j| <= 1}``, ``center`` ``(6,)``,
        ``generators`` ``(m, 6)`` (``m = 0`` allowed: one wrench). ``nominal`` defaults to
        gravity of weight ``-center_z``."""
        c = vector(center, 6, "center", "wrench zonotope")
        G = np.asarray(generators, dtype=float)
        if G.size == 0:
            G = np.zeros((0, 6))
        if G.ndim != 2 or G.shape[1] != 6:
            raise StanceError(f"wrench zonotope: generators must have shape (m, 6), got {G.shape}")
        if not np.all(np.isfinite(G)):
            raise StanceError("wrench zonotope: generators must be finite")
        G = G[np.linalg.norm(G, axis=1) > 0]
        if not np.linalg.norm(c[:3]) > 0:
            raise StanceError("wrench zonotope: center must have a non-zero force")
        return cls(None, nominal, _zonotope=(c, G))

    @classmethod
    def single(cls, wrench: Wrench3 | None = None, weight: float = 1.0) -> WrenchSet:
        """One wrench (``None``: gravity of ``weight``)."""
        if wrench is None:
            return cls.box(weight=weight)
        return cls(np.concatenate([wrench.force, wrench.torque])[None])

    # ------------------------------------------------------------------ queries
    @property
    def is_zonotope(self) -> bool:
        return self.generators is not None

    @cached_property
    def vertices(self) -> np.ndarray:
        """``(n, 6)`` vertex wrenches (a zonotope's sign patterns, duplicates removed)."""
        if self._vertices is not None:
            return self._vertices
        m = len(self.generators)
        if m > MAX_GENERATORS:
            raise StanceError(f"wrench zonotope: {m} generators make 2^{m} vertices; at most "
                              f"{MAX_GENERATORS} are enumerated")
        # 2^m rows; m = 0 is the one empty sign pattern (the centre alone)
        signs = np.array(list(itertools.product((-1.0, 1.0), repeat=m)), dtype=float).reshape(2**m, m)
        V = self.center + signs @ self.generators
        V = np.unique(V, axis=0)
        zero = np.linalg.norm(V[:, :3], axis=1) <= 1e-12 * max(1.0, float(np.abs(V).max()))
        if zero.any():
            raise StanceError("wrench zonotope: a vertex has a zero force (the set reaches a pure torque)")
        return _frozen(V)

    @property
    def weight(self) -> float:
        """``|nominal force|``: the unit of the set's forces."""
        return float(np.linalg.norm(self.nominal[:3]))

    def scaled(self, s: float) -> WrenchSet:
        """``nominal + s (W - nominal)``, ``s >= 0``."""
        s = scalar(s, "s", "wrench set", minimum=0.0)
        if self.is_zonotope:
            return WrenchSet.zonotope(self.nominal + s * (self.center - self.nominal), s * self.generators,
                                      nominal=self.nominal)
        return WrenchSet(self.nominal + s * (self.vertices - self.nominal), nominal=self.nominal)

    def wrenches(self) -> list[Wrench3]:
        """The vertices as :class:`stance3d.Wrench3` values."""
        return [Wrench3(v[:3], v[3:]) for v in self.vertices]

    def __repr__(self) -> str:
        kind = (f"zonotope, {len(self.generators)} generators" if self.is_zonotope
                else f"{len(self.vertices)} vertices")
        return f"WrenchSet({kind}, weight={self.weight:.6g})"


def as_wrench_set(W: object, where: str = "W") -> WrenchSet:
    """``W`` itself, a :class:`Wrench3` as a one-wrench set, or ``None`` for unit gravity."""
    if W is None:
        return WrenchSet.box()
    if isinstance(W, WrenchSet):
        return W
    if isinstance(W, Wrench3):
        return WrenchSet.single(W)
    raise StanceError(f"{where} must be a stance3d.WrenchSet (or a Wrench3, or None), got {type(W).__name__}")
