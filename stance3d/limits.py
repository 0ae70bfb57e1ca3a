"""Linear limits ``G f <= h`` on the stacked contact forces, and the section problem they lift.

``f = (f1x, f1y, f1z, f2x, ...)`` stacks the contact forces in world axes, in the units of the
wrench given to stance3d (a unit weight when none is given; newtons where :mod:`robots` passes
the body's weight). Joint-torque bounds (:func:`robots.torque_limits`), normal-force bounds
(:meth:`ForceLimits.normal`) and any other polyhedral force constraint take this form.

In the section problem of :mod:`stance3d.problem` the force of contact ``i`` is ``|F| sum_{j in
i} lambda_j g_j`` (``|F|`` the external force's norm, since the projection divides by it), so
``G f <= h`` reads ``G_lambda lambda <= h / |F|`` with ``G_lambda[:, j] = G[:, 3i:3i+3] g_j``.
With a slack column per row, ``G_lambda lambda + s = h / |F|``, ``s >= 0``, the polytope keeps
the standard form ``{x >= 0 : A x = b}`` the three polyhedral methods take (:func:`lifted`):
the shadow simplex and the iterative projection then handle the limits exactly, with no change
to either; the section is no longer the slice of a cone, so vertex enumeration takes another
route (:mod:`stance3d.polyhedral.limited`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from stance2d.errors import StanceError

from .contact import Stance
from .problem import Projection, as_stance

ZERO_ROW = 1e-12  # a row of G_lambda this small (relative to the row of G) bounds nothing
# ... and neither does a row with no positive weight and a positive bound: every lambda >= 0 keeps
# G_lambda lambda <= 0 < h / |F|, so the row is never tight (a torque that the cones' forces
# can only push one way, e.g. a quadruped's knee: half of its two rows)


@functools.lru_cache(maxsize=64)
def _row_names(r: int) -> tuple[str, ...]:
    """The default labels of ``r`` limit rows (an immutable tuple, shared)."""
    return tuple(f"row {i}" for i in range(r))


@dataclass(frozen=True, eq=False)  # arrays inside: identity, not elementwise ==
class ForceLimits:
    """``G f <= h`` on the stacked contact forces ``f`` ``(3k,)`` (module docstring).

    ``G`` ``(r, 3k)`` finite, ``h`` ``(r,)`` (``+inf``: a row that bounds nothing; NaN and
    ``-inf`` are errors), ``names`` ``(r,)`` a label per row (e.g. the joint whose torque it
    bounds), used to say which limit binds or makes a region empty."""

    G: np.ndarray
    h: np.ndarray
    names: tuple[str, ...]

    def __init__(self, G: object, h: object, names: object = None):
        try:
            Ga = np.array(G, dtype=float)
            ha = np.array(h, dtype=float)
        except (TypeError, ValueError) as exc:
            raise StanceError(f"force_limits: G and h must be numbers ({exc})") from exc
        if Ga.ndim == 1 and Ga.size and Ga.size % 3 == 0:
            Ga = Ga[None]
        if Ga.ndim != 2 or Ga.shape[1] == 0 or Ga.shape[1] % 3:
            raise StanceError(f"force_limits: G must have shape (r, 3k) for k contacts, got {Ga.shape}")
        if ha.ndim == 0:
            ha = ha.reshape(1)  # (np.atleast_1d's wrapper costs more than this test)
        if ha.shape != (len(Ga),):
            raise StanceError(f"force_limits: h must have shape ({len(Ga)},) (one bound per row of G), "
                              f"got {ha.shape}")
        # (ndarray methods, and one test each: numpy's function wrappers cost more than the
        # arithmetic of a quadruped's 24 rows, and a trajectory builds one limit per configuration)
        if not math.isfinite(Ga.sum()) and not np.isfinite(Ga).all():  # (a finite sum: all finite)
            bad = int(np.flatnonzero(~np.all(np.isfinite(Ga), axis=1))[0])
            raise StanceError(f"force_limits: G must be finite (row {bad} is not)")
        if not ha.min(initial=math.inf) > -math.inf:  # (NaN propagates through min and fails, as -inf)
            bad = int(np.flatnonzero(np.isnan(ha) | (ha == -np.inf))[0])
            raise StanceError(f"force_limits: h[{bad}] must be a number or +inf, got {ha[bad]}")
        labels = _row_names(len(Ga)) if names is None else tuple(str(n) for n in names)
        if len(labels) != len(Ga):
            raise StanceError(f"force_limits: names must have {len(Ga)} entries (one per row), "
                              f"got {len(labels)}")
        for arr in (Ga, ha):
            arr.setflags(write=False)
        self.__dict__.update(G=Ga, h=ha, names=labels)  # (frozen: one update, not three setattrs)

    @property
    def contacts(self) -> int:
        """The number of contacts ``k`` the rows are written for."""
        return self.G.shape[1] // 3

    @classmethod
    def normal(cls, stance: Stance, fmax: object) -> ForceLimits:
        """``n_i . f_i <= fmax_i``: each contact's normal force at most ``fmax`` (a scalar or
        ``(k,)``, in the wrench's units; ``inf`` for no bound)."""
        stance = as_stance(stance)
        k = len(stance)
        try:
            fm = np.broadcast_to(np.asarray(fmax, dtype=float), (k,)).copy()
        except (TypeError, ValueError) as exc:
            raise StanceError(f"force_limits: fmax must be a number or {k} numbers, got {fmax!r}") from exc
        if np.any(np.isnan(fm)) or np.any(fm < 0):
            bad = int(np.flatnonzero(np.isnan(fm) | (fm < 0))[0])
            raise StanceError(f"force_limits: fmax of contact {bad} must be >= 0, got {fm[bad]}")
        G = np.zeros((k, 3 * k))
        for i in range(k):
            G[i, 3 * i:3 * i + 3] = stance.normals[i]
        return cls(G, fm, [f"contact {i} normal force" for i in range(k)])

    def stacked(self, forces: object) -> np.ndarray:
        """``G f - h`` ``(r,)`` for forces ``(k, 3)`` (positive: the row is violated)."""
        f = np.asarray(forces, dtype=float).reshape(-1)
        return self.G @ f - self.h

    def check(self, stance: Stance, where: str = "cross_section") -> None:
        if self.contacts != len(stance):
            raise StanceError(f"{where}: force_limits are written for {self.contacts} contacts "
                              f"(G has {self.G.shape[1]} columns), the stance has {len(stance)}")


def as_limits(limits: object, stance: Stance, where: str = "cross_section") -> ForceLimits | None:
    """``limits`` checked against ``stance`` (``None`` passes through)."""
    if limits is None:
        return None
    if not isinstance(limits, ForceLimits):
        raise StanceError(f"{where}: force_limits must be a stance3d.ForceLimits or None, got "
                          f"{type(limits).__name__}")
    limits.check(stance, where)
    return limits


@dataclass(frozen=True, eq=False)
class Lifted:
    """The section problem with limits: ``problem`` the lifted :class:`Projection` (its last
    ``len(rows)`` columns are slacks; their ``generators`` rows are zero and ``owner`` -1),
    ``rows`` the indices of the limits kept (finite ``h``, a non-zero row, and a positive weight
    or ``h <= 0``: the others are never tight, :data:`ZERO_ROW`), ``G`` ``(r, m)``
    and ``h`` ``(r,)`` those rows in weights (scaled to unit max entry), and ``blocked`` the
    index of a limit with a zero row and a negative bound (it alone makes the region empty),
    or -1; ``size`` ``(r,)`` the factor each kept row was divided by (so a slack ``s_i`` is
    ``s_i size_i |F|`` in the units of ``h``)."""

    problem: Projection
    rows: np.ndarray
    G: np.ndarray
    h: np.ndarray
    blocked: int
    size: np.ndarray


def lifted(P: Projection, limits: ForceLimits, fnorm: float) -> Lifted:
    """``P`` with the rows ``G_lambda lambda + s = h / |F|`` appended (module docstring);
    ``fnorm`` is ``|F|``, the norm of the external force the projection divided by."""
    g, owner = np.asarray(P.generators), np.asarray(P.owner)
    parts = lift_rows(g[None], owner, limits.G[None], limits.h[None], fnorm)
    return lifted_of(P, parts, 0)


def lift_rows(g: np.ndarray, owner: np.ndarray, G: np.ndarray, h: np.ndarray,
              fnorm: float) -> tuple[np.ndarray, ...]:
    """The limit rows in weights for ``S`` problems at once (:func:`lifted` is the batch of one,
    so a batch and a single section share the arithmetic): generators ``g`` ``(S, m, 3)`` of
    contacts ``owner`` ``(m,)`` (shared), limits ``G`` ``(S, r, 3k)``, ``h`` ``(S, r)``. Returns
    ``G_lambda`` ``(S, r, m)``, ``h / |F|`` ``(S, r)``, each row's size ``(S, r)`` (its largest
    entry), ``zero`` ``(S, r)`` (a row that bounds nothing) and ``keep`` ``(S, r)`` (finite bound,
    a non-zero row, and not a row without positive weights under a positive bound, which no
    lambda >= 0 makes tight)."""
    S, r = G.shape[:2]
    blocks = G.reshape(S, r, -1, 3)[:, :, owner, :]  # (S, r, m, 3)
    gs = g[:, None]
    # written out in the order einsum sums three terms (x, z, then y), so that the compiled
    # lifting of stance3d.polyhedral.pipeline, which must give the same bits, can follow it
    Gl = (blocks[..., 0] * gs[..., 0] + blocks[..., 2] * gs[..., 2]) + blocks[..., 1] * gs[..., 1]
    hl = h / fnorm
    size = np.abs(Gl).max(axis=2, initial=0.0)
    ref = np.abs(G).max(axis=2, initial=0.0)
    zero = size <= ZERO_ROW * np.maximum(ref, 1e-300)
    slack = (Gl.max(axis=2, initial=0.0) <= 0.0) & (hl > 0.0)
    keep = ~zero & ~slack & np.isfinite(hl)
    return Gl, hl, size, zero, keep


def lifted_arrays(A: np.ndarray, b: np.ndarray, L: np.ndarray, Gl: np.ndarray, hl: np.ndarray,
                  size: np.ndarray, keep: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The lifted ``A`` ``(S, 4 + r', m + r')``, ``b``, ``L`` of ``S`` problems ``A`` ``(S, 4, m)``,
    ``b`` ``(S, 4)``, ``L`` ``(S, 2, m)`` that keep the same ``r'`` rows (``keep`` ``(r,)``)."""
    S, rows, m = A.shape
    Gk = Gl[:, keep] / size[:, keep, None]
    hk = hl[:, keep] / size[:, keep]
    r = Gk.shape[1]
    out = np.zeros((S, rows + r, m + r))
    out[:, :rows, :m] = A
    out[:, rows:, :m] = Gk
    out[:, rows:, m:] = np.eye(r)
    return out, np.concatenate([b, hk], axis=1), np.concatenate([L, np.zeros((S, 2, r))], axis=2)


def lifted_of(P: Projection, parts: tuple[np.ndarray, ...], s: int) -> Lifted:
    """Problem ``s`` of :func:`lift_rows`'s batch ``parts`` as a :class:`Lifted` of ``P``."""
    Gl, hl, size, zero, keep = (a[s] for a in parts)
    g, owner = np.asarray(P.generators), np.asarray(P.owner)
    blocked = np.flatnonzero(zero & (hl < 0))
    rows = np.flatnonzero(keep)
    r = len(rows)
    A, b, L = (a[0] for a in lifted_arrays(np.asarray(P.A)[None], np.asarray(P.b)[None],
                                           np.asarray(P.L)[None], Gl[None], hl[None], size[None], keep))
    Gk, hk = A[len(P.b):, :len(g)], b[len(P.b):]
    gens = np.vstack([g, np.zeros((r, 3))])
    own = np.concatenate([owner, np.full(r, -1)])
    for arr in (A, b, L, gens, own, Gk, hk):
        arr.setflags(write=False)
    Q = Projection(A, b, L, P.offset, P.frame, gens, own)
    return Lifted(Q, rows, Gk, hk, int(blocked[0]) if len(blocked) else -1, size[rows])


__all__ = ["ForceLimits", "Lifted", "as_limits", "lift_rows", "lifted", "lifted_arrays", "lifted_of"]
