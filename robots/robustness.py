"""A body's robust analysis against a wrench set: the 3D robust region (Theorem 2 in 3D), the
CoM's verdict and signed distance to it, the disturbance scale at the CoM and the highest robust
CoM. :func:`robots.analyse` calls :func:`robust_analysis` when given ``disturbance=``."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from stance3d import ConvexPolyhedron, RobustRegion3, WrenchSet, disturbance_scale, robust_region

from .catalog import RobotError


@dataclass(frozen=True, eq=False)
class RobustResult:
    """``region`` (:class:`stance3d.RobustRegion3`, N-scaled wrenches, metres), ``inside``
    (``None``: undecided between an exact region's bounds), ``margin`` (m, signed distance of the
    CoM to the region, positive inside; to ``inner`` for exact cones, ``-inf`` when empty),
    ``scale`` the disturbance scale at the CoM (lower bound for exact cones; ``inf`` when every
    scale is held, ``-inf`` when not even the nominal wrench is), ``max_height`` ``(point,
    height)`` of the highest robust CoM, ``seconds``."""

    region: RobustRegion3
    inside: bool | None
    margin: float
    scale: float
    scale_status: str
    max_height: tuple
    seconds: float


def signed_distance(P: ConvexPolyhedron, x: np.ndarray) -> float:
    """The signed distance (m) from ``x`` ``(3,)`` to ``P``: inside, the least facet slack
    ``(b - A x) / |A|`` (exact for a point of a convex set defined by those half-spaces); outside,
    minus the distance to the nearest point of ``P`` (non-negative least squares over its
    vertices, with a heavily weighted sum-to-one row, plus its rays; the combination is
    renormalised so the point is in ``P``, and the result is never closer than the largest
    half-space violation, a lower bound of the distance). ``-inf`` when empty, ``inf`` for all
    of space."""
    from scipy.optimize import nnls

    if P.is_empty:
        return -np.inf
    A, b = P.halfspaces
    if not len(A):
        return np.inf
    norms = np.linalg.norm(A, axis=1)
    slack = (b - A @ x) / norms
    if slack.min() >= 0:
        return float(slack.min())
    V, R = P.vertices, P.rays
    rho = 1e3 * max(1.0, float(np.abs(V).max()))
    M = np.vstack([np.hstack([V.T, R.T]), np.concatenate([rho * np.ones(len(V)), np.zeros(len(R))])])
    lam, _ = nnls(M, np.append(x, rho), maxiter=100 * M.shape[1])
    t, r = lam[:len(V)], lam[len(V):]
    y = (t / t.sum()) @ V + r @ R if t.sum() > 0 else V[0]
    return -max(float(np.linalg.norm(x - y)), float(-slack.min()))


def robust_analysis(body, W: WrenchSet, friction: str, edges: int | None,
                    tol: float | None = None) -> RobustResult:
    """The robust fields of :class:`robots.Analysis` for ``body`` against ``W`` (newtons)."""
    if not isinstance(W, WrenchSet):
        raise RobotError(f"disturbance must be a stance3d.WrenchSet (e.g. robots.limb_disturbance), "
                         f"got {type(W).__name__}")
    t0 = time.perf_counter()
    opts = {"edges": edges} if friction == "polyhedral" else ({} if tol is None else {"tol": tol})
    region = robust_region(body.stance, W, friction=friction, **opts)
    c = np.asarray(body.com, dtype=float)
    if region.inner is region.outer:
        inside = bool(region.contains(c))
    else:
        inside = {1: True, -1: False}.get(int(region.contains(c)))
    # inner is inside the true region, so its signed distance is a certified lower bound
    margin = signed_distance(region.inner, c)
    s = disturbance_scale(body.stance, c, W, friction=friction, **opts)  # falls back to the LP itself
    seconds = time.perf_counter() - t0
    return RobustResult(region, inside, float(margin), float(s.value), s.status, region.max_height(), seconds)


__all__ = ["RobustResult", "robust_analysis", "signed_distance"]
