"""The exact-cone section with force limits, certified by polyhedral cones on both sides.

A linear limit ``G f <= h`` (:mod:`stance3d.limits`) is the same set of forces whatever the
cones are, so with ``C_in ⊆ C ⊆ C_out`` (the inscribed and circumscribed polyhedral cones of
``N`` edges around each exact cone ``C``) the sections obey

    S(C_in, G, h)  ⊆  S(C, G, h)  ⊆  S(C_out, G, h):

the polyhedral sections with the same limits, each exact to rounding (the shadow simplex,
certified basis by basis), are a certified inner and outer bound. ``N`` doubles from 16 until
the Hausdorff distance of the two (the largest distance of an outer vertex from the inner set)
is at most ``tol``, or until ``MAX_EDGES`` (then ``converged`` is False and ``hausdorff_bound`` the
gap reached); the gap shrinks as ``O(1 / N^2)``. An unbounded outer section stops the refinement
at once (``hausdorff_bound`` inf, status "unbounded"). ``forces`` and ``modes`` are not computed
(NaN and "").

Why not the native barrier: its dual has four variables and one cone constraint per contact; a
limit row adds a sign-constrained dual variable per row that the compiled solver does not
carry. The bracket needs no new solver, and it is checked in the tests against an independent
SOCP (Clarabel) with the limits as linear constraints.
"""

from __future__ import annotations

import numbers

import numpy as np

from stance2d import ConvexPolygon
from stance2d.errors import StanceError

from ..contact import Stance
from ..limits import ForceLimits
from ..polyhedral.section import polyhedral_section
from ..problem import Wrench3, as_wrench3
from .section import WINDOW, ExactSection

MAX_EDGES = 1024
START_EDGES = 16


def _gap(inner: ConvexPolygon, outer: ConvexPolygon) -> float:
    """How far ``outer`` reaches beyond ``inner`` (``inner ⊆ outer``): their Hausdorff distance."""
    if outer.is_empty:
        return 0.0
    if inner.is_empty or not outer.is_bounded:
        return np.inf
    return float(np.max(np.atleast_1d(inner.distance(outer.vertices))))


def limited_exact_section(stance: Stance, wrench: Wrench3 | None, limits: ForceLimits,
                          tol: float = 1e-6, solver: str | None = None) -> ExactSection:
    """The exact-cone section with ``limits``, bracketed by polyhedral cones (module docstring)."""
    if solver not in (None, "native"):
        raise StanceError("cross_section: with force_limits the exact section is certified by polyhedral "
                          f"bracketing, not by a conic solver; solver={solver!r} does not apply")
    if isinstance(tol, bool) or not (isinstance(tol, numbers.Real) and np.isfinite(tol) and tol > 0):
        raise StanceError(f"cross_section: tol must be a positive number of metres, got {tol!r}")
    w = as_wrench3(wrench)
    plain = Stance.from_arrays(stance.positions, stance.normals, stance.mu)  # the exact cones' own edges
    edges = START_EDGES
    while True:
        inner = polyhedral_section(plain, edges, "inscribed", wrench=w, force_limits=limits)
        outer = polyhedral_section(plain, edges, "circumscribed", wrench=w, force_limits=limits)
        bound = _gap(inner, outer)
        if bound <= tol or edges >= MAX_EDGES or not outer.is_bounded:
            break  # an unbounded bracket is reported as such (more edges would not bound it)
        edges *= 2
    status = outer.status
    dirs = np.asarray(outer.normals, float).reshape(-1, 2)
    vals = np.asarray(outer.offsets, float).reshape(-1)
    pts = np.full((len(dirs), 2), np.nan)
    if not inner.is_empty and len(inner.vertices):
        pts = inner.vertices[np.argmax(dirs @ inner.vertices.T, axis=1)] if len(dirs) else pts
    k = len(stance)
    stats = {"solver": "polyhedral bracket", "edges": edges,
             "force_limits": inner.stats.get("force_limits", 0), "solves": 0,
             "rounds": int(np.log2(edges // START_EDGES)) + 1}
    for key in ("empty_reason", "empty_limit"):
        if key in outer.stats:
            stats[key] = outer.stats[key]
    return ExactSection(inner=inner, outer=outer, hausdorff_bound=bound, tol=float(tol), directions=dirs,
                        values=vals, points=pts, forces=np.full((len(dirs), k, 3), np.nan),
                        modes=np.full((len(dirs), k), "", dtype=object), rays=np.asarray(outer.rays, float),
                        status=status, converged=bool(bound <= tol), frame=outer.frame,
                        solver="polyhedral bracket", window=WINDOW, stats=stats)


__all__ = ["limited_exact_section"]
