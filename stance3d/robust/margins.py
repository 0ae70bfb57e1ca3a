"""Margins at a given CoM: how much larger the disturbances may be, and how large an extra force
the contacts hold.

Both rest on the contact wrench cone at the CoM ``c``: with cone generators ``g_j`` at contact
points ``r_j``, the wrenches (force, torque about ``c``) that the contacts can exert are
``K_c = {sum lambda_j (g_j, (r_j - c) x g_j) : lambda >= 0}``, and an external wrench ``w`` is held
at ``c`` exactly when ``-w`` is in ``K_c``.

* :func:`disturbance_scale`: the largest ``s >= 0`` with ``nominal + s (W - nominal)`` held at
  ``c``. For a wrench set given by vertices it is one LP (HiGHS): every vertex wrench has its own
  generator weights, all at the same ``c``, and ``s`` is maximised (by convexity, holding the
  vertices holds the set). For a zonotope ``center + sum t_j g_j`` it comes from the facets ``h``
  of ``K_c`` (``h . k >= 0`` on the cone, by double description) without the ``2^m`` vertices:
  the worst wrench of the set against ``h`` is ``h . (n + s (center - n)) - s sum |h . g_j|``, so
  ``s <= -h . n / (h . (center - n) + sum_j |h . g_j|)`` over the facets where the denominator is
  positive. It is ``-inf`` when not even the nominal wrench is held (``status`` says so) and
  ``inf`` when every scale is held.
* :func:`force_margin`: the radius ``r`` of the largest ball of extra forces through the CoM
  (no torque about it) added to the nominal wrench that the contacts all hold, in the units of the
  nominal force (per unit weight by default). For a facet ``h = (h_f, h_t)`` the worst extra
  force ``delta`` is along ``h_f``, so ``r = min over facets of (-h . n) / |h_f|``; 0 where the
  nominal wrench is not held.

Exact cones: the same quantities with inscribed and circumscribed polyhedral cones of ``edges``
edges bracket the exact value (``inscribed ⊆ exact ⊆ circumscribed``, and both margins grow with
the cones); the edges are doubled until the bracket is ``tol`` wide, or up to 256 edges by LP and 32 by
facets (``stats['width']`` is the bracket reached).

hpp-centroidal-dynamics' ``computeEquilibriumRobustness`` measures something else: the largest
``b0`` such that the generator weights balancing gravity at ``c`` can all be at least ``b0``,
scaled by ``|(sum_j g_j) x g_0|`` (the distance from the sum of one contact's unit generators to
its cone's edge). That is a per-contact margin: every contact force can move by that much in any
direction and stay in its cone, while the net wrench is fixed. :func:`force_margin` instead lets
the contact forces redistribute and asks how large a net force the whole stance resists. See
``tests/test_stance3d_robust.py::test_hpp_robustness`` for its number on its own test case.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from stance2d.errors import SolverError, StanceError
from stance2d.frozen import readonly, readonly_mapping
from stance2d.validate import vector

from ..contact import Stance, cross3
from ..problem import Wrench3, as_stance
from .wrenchset import MAX_GENERATORS, WrenchSet, as_wrench_set

HELD_TOL = 1e-9  # (unit rows, forces per unit weight) slack below which the nominal counts as held
MAX_EDGES = 256  # exact cones by LP brackets
MAX_FACET_EDGES = 32  # by facets: cdd's facet count grows fast (2577 at 4 x 32 edges, 10366 at 4 x 64)


@dataclass(frozen=True, eq=False)
class Margin:
    """A margin and how it was obtained: ``value`` (the polyhedral value, or for exact cones the
    certified lower bound), ``lower`` and ``upper`` (equal for polyhedral cones), ``status``
    (``"held"``, ``"unbounded"`` when every scale is held, ``"nominal not held"``), ``method``,
    ``direction`` (``force_margin``: the unit extra force that binds) and ``stats``."""

    value: float
    lower: float
    upper: float
    status: str
    method: str
    direction: np.ndarray | None = None
    stats: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        # a result is a value: read-only parts, identity equality (compare ``value`` instead)
        if self.direction is not None:
            object.__setattr__(self, "direction", readonly(self.direction))
        object.__setattr__(self, "stats", readonly_mapping(self.stats))

    def __float__(self) -> float:
        return float(self.value)


def _com(com: object) -> np.ndarray:
    return vector(com, 3, "com")


def _wrench_rows(stance: Stance, com: np.ndarray, edges: int, cone: str, scale: float):
    """Unit generator directions as wrench columns about ``com``: ``(6, m)``, torque rows divided
    by the length ``scale`` (m) so both halves are O(1)."""
    g, owner = stance.generators(edges, cone)
    g = g / np.linalg.norm(g, axis=1, keepdims=True)
    mom = cross3(stance.positions[owner] - com, g) / scale
    return np.vstack([g.T, mom.T])


def _length(stance: Stance, com: np.ndarray) -> float:
    return max(1.0, float(np.max(np.linalg.norm(stance.positions - com, axis=1))))


def _scale_lp(stance: Stance, com: np.ndarray, W: WrenchSet, edges: int,
              cone: str) -> tuple[float, str, dict]:
    """The LP of the module docstring: per-vertex weights ``lambda_v >= 0`` and ``s >= 0`` with
    ``G lambda_v + s (w_v - n) = -n`` for every vertex ``v``."""
    from scipy.optimize import linprog
    from scipy.sparse import block_diag, csr_matrix, hstack

    ell = _length(stance, com)
    G = _wrench_rows(stance, com, edges, cone, ell)
    wt = W.weight
    n = W.nominal / wt
    n = np.concatenate([n[:3], n[3:] / ell])
    V = W.vertices / wt
    V = np.hstack([V[:, :3], V[:, 3:] / ell])
    D = (V - n).reshape(-1)  # (6 nv,)
    nv, m = len(V), G.shape[1]
    A = hstack([block_diag([csr_matrix(G)] * nv), csr_matrix(D[:, None])]).tocsr()
    rhs = np.tile(-n, nv)
    cost = np.zeros(nv * m + 1)
    cost[-1] = -1.0
    res = linprog(cost, A_eq=A, b_eq=rhs, bounds=(0, None), method="highs",
                  options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10})
    stats = {"lp_variables": nv * m + 1, "lp_rows": 6 * nv}
    if res.status == 2:
        return -np.inf, "nominal not held", stats
    if res.status == 3:
        return np.inf, "unbounded", stats
    if res.status != 0:
        raise SolverError(f"disturbance_scale: LP failed ({res.message})", res.status, "HiGHS")
    return float(res.x[-1]), "held", stats


def cone_facets(stance: Stance, com: object, edges: int = 8, cone: str = "inscribed"):
    """Facets of the contact wrench cone about ``com``: ``(H, E, scale)`` with ``H`` ``(r, 6)``
    unit rows (``H k >= 0`` on the cone), ``E`` ``(e, 6)`` its equalities (``E k = 0``), for
    wrenches ``k = (force, torque / scale)`` (``scale`` in metres), by double description: cdd in
    floating point (as given, then rotated and reordered), and when both attempts fail or fail
    their check (a humanoid's eight nearly coplanar sole corners can make cdd report a
    "numerical inconsistency") the exact integer double description of
    :mod:`stance3d.polyhedral.dd`, which is exact for the floats given (slower: ~0.3 s and a
    thousand sliver facets on TALOS's soles, against cdd's 3 ms)."""
    from ..polyhedral import dd
    from ..polyhedral.vertex import _facets

    stance = as_stance(stance)
    c = _com(com)
    ell = _length(stance, c)
    G = _wrench_rows(stance, c, edges, cone, ell).T
    G = G / np.linalg.norm(G, axis=1, keepdims=True)
    G = np.unique(np.round(G, 15), axis=0)
    problems = []
    for variant in (0, 1, 2, "dd"):
        try:
            if variant == "dd":
                H = dd.facets(G)
                if H is None:  # not full-dimensional: it has equalities, which dd does not list
                    problems.append("exact double description: the cone is not full-dimensional")
                    continue
                E = np.zeros((0, G.shape[1]))
            else:
                H, E = _facets(G, False, variant)
        except SolverError as exc:
            problems.append(str(exc))
            continue
        # a facet list cdd got wrong would cut off a generator: check every one
        if len(H) and float((G @ H.T).min()) < -1e-9:
            problems.append(f"{variant}: a generator violates a facet")
            continue
        if len(E) and float(np.abs(G @ E.T).max()) > 1e-9:
            problems.append(f"{variant}: a generator violates an equality")
            continue
        return H, E, ell
    raise SolverError("cone_facets: no double description passed its check (" + "; ".join(problems) + ")",
                      "check", "cdd")


def _scale_facets(stance, com, W: WrenchSet, edges, cone) -> tuple[float, str, dict]:
    H, E, ell = cone_facets(stance, com, edges, cone)
    wt = W.weight

    def k(w):  # an external wrench -> the contact wrench that holds it, in the cone's units
        w = np.asarray(w, dtype=float) / wt
        return -np.concatenate([w[..., :3], w[..., 3:] / ell], axis=-1)

    n = k(W.nominal)
    if W.is_zonotope:
        dc, Gz = k(W.center) - n, -k(W.generators) if len(W.generators) else np.zeros((0, 6))
        spread_H = np.abs(H @ Gz.T).sum(axis=1) if len(Gz) else np.zeros(len(H))
        spread_E = np.abs(E @ Gz.T).sum(axis=1) if len(Gz) else np.zeros(len(E))
        # worst member against facet h: h.(n + s dc) - s spread >= 0
        num, den = H @ n, -(H @ dc) + spread_H
        e_num, e_den = E @ n, np.abs(E @ dc) + spread_E
    else:
        D = k(W.vertices) - n  # (nv, 6)
        num = np.repeat((H @ n)[:, None], len(D), axis=1).ravel()
        den = -(H @ D.T).ravel()
        e_num, e_den = E @ n, np.abs(E @ D.T).max(axis=1) if len(E) else np.zeros(0)
    stats = {"facets": len(H), "equalities": len(E)}
    if (len(num) and num.min() < -HELD_TOL) or (len(e_num) and np.abs(e_num).max() > HELD_TOL):
        return -np.inf, "nominal not held", stats
    s = np.inf
    if len(E) and e_den.max() > HELD_TOL:
        s = 0.0
    pos = den > 1e-14
    if pos.any():
        s = min(s, float(np.min(np.maximum(num[pos], 0.0) / den[pos])))
    return s, ("unbounded" if s == np.inf else "held"), stats


def _bracket(fn, friction: str, edges, cone, tol, max_edges: int = MAX_EDGES):
    """``fn(edges, cone) -> (value, status, stats)``: polyhedral once; exact by inscribed and
    circumscribed cones, edges doubled until the bracket is ``tol`` wide."""
    if friction == "polyhedral":
        v, status, stats = fn(edges, cone)
        return v, v, v, status, dict(stats, edges=edges, cone=cone)
    if friction != "exact":
        raise StanceError(f"friction must be 'polyhedral' or 'exact', got {friction!r}")
    N = 16 if edges is None else edges
    while True:
        lo, st_lo, stats = fn(N, "inscribed")
        hi, st_hi, _ = fn(N, "circumscribed")
        width = hi - lo if np.isfinite(hi) and np.isfinite(lo) else (0.0 if lo == hi else np.inf)
        if width <= tol * max(1.0, abs(lo) if np.isfinite(lo) else 1.0) or 2 * N > max_edges:
            status = st_lo if st_lo == st_hi else f"{st_lo} (inscribed) / {st_hi} (circumscribed)"
            return lo, lo, hi, status, dict(stats, edges=N, width=width)
        N *= 2


def _check(friction, edges, cone, tol):
    if friction == "polyhedral":
        if tol is not None:
            raise StanceError("tol applies to friction='exact' only (polyhedral margins are exact)")
        if not (isinstance(edges, int | np.integer) and edges >= 3):
            raise StanceError(f"edges must be an integer >= 3, got {edges!r}")
        if cone not in ("inscribed", "circumscribed"):
            raise StanceError(f"cone must be 'inscribed' or 'circumscribed', got {cone!r}")
    elif friction == "exact":
        if cone is not None:
            raise StanceError("cone applies to friction='polyhedral' only")
        if tol is not None and not (np.isfinite(tol) and tol > 0):
            raise StanceError(f"tol must be a positive number, got {tol!r}")
    else:
        raise StanceError(f"friction must be 'polyhedral' or 'exact', got {friction!r}")


def disturbance_scale(stance: Stance, com: object, W: WrenchSet | None, friction: str = "polyhedral",
                      edges: int | None = None, cone: str | None = None, tol: float | None = None,
                      method: str | None = None) -> Margin:
    """The largest ``s >= 0`` such that the contacts hold every wrench of ``nominal + s (W -
    nominal)`` with the CoM at ``com`` ``(3,)`` (module docstring). ``method``: ``"lp"``
    (default for vertex sets) or ``"facets"`` (default, and the only one without enumerating
    vertices, for zonotopes). Exact cones: ``lower``/``upper`` bracket the true scale within
    ``tol`` (default 1e-6, relative beyond 1)."""
    stance = as_stance(stance)
    c = _com(com)
    W = as_wrench_set(W)
    if friction == "polyhedral":
        edges = 8 if edges is None else edges
        cone = "inscribed" if cone is None else cone
    _check(friction, edges, cone, tol)
    asked = method
    method = ("facets" if W.is_zonotope else "lp") if method is None else method
    if method not in ("lp", "facets"):
        raise StanceError(f"disturbance_scale: method must be 'lp' or 'facets', got {method!r}")

    def run(method):
        solve = _scale_lp if method == "lp" else _scale_facets
        return _bracket(lambda N, k: solve(stance, c, W, N, k), friction, edges, cone,
                        1e-6 if tol is None else tol, MAX_EDGES if method == "lp" else MAX_FACET_EDGES)

    try:
        value, lo, hi, status, stats = run(method)
    except SolverError as exc:
        # cdd's facet list can fail its own check (many coplanar sole corners, e.g. a humanoid's
        # eight): the LP over the vertices is exact too, so a default choice falls back to it
        if asked is not None or method != "facets" or len(W.generators) > MAX_GENERATORS:
            raise
        method = "lp"
        value, lo, hi, status, stats = run(method)
        stats = dict(stats, fallback_reason=str(exc))
    return Margin(value, lo, hi, status, method, None, stats)


def force_margin(stance: Stance, com: object, wrench: Wrench3 | None = None, friction: str = "polyhedral",
                 edges: int | None = None, cone: str | None = None, tol: float | None = None) -> Margin:
    """The radius of the largest ball of extra forces through the CoM ``com`` ``(3,)`` that the
    contacts hold on top of ``wrench`` (``None``: unit gravity), in its force units: per unit
    weight by default (module docstring); 0 where ``wrench`` itself is not held. ``direction``
    is the unit extra force that binds."""
    stance = as_stance(stance)
    c = _com(com)
    w0 = WrenchSet.single(wrench)
    if friction == "polyhedral":
        edges = 8 if edges is None else edges
        cone = "inscribed" if cone is None else cone
    _check(friction, edges, cone, tol)
    worst: dict = {}

    def solve(N, k):
        H, E, ell = cone_facets(stance, c, N, k)
        n = -np.concatenate([w0.nominal[:3], w0.nominal[3:] / ell])
        stats = {"facets": len(H), "equalities": len(E)}
        tol = HELD_TOL * w0.weight
        if (len(H) and (H @ n).min() < -tol) or (len(E) and np.abs(E @ n).max() > tol):
            return 0.0, "nominal not held", stats
        hf = np.linalg.norm(H[:, :3], axis=1)
        if len(E) and np.linalg.norm(E[:, :3], axis=1).max() > 1e-12:
            worst[N, k] = E[np.argmax(np.linalg.norm(E[:, :3], axis=1)), :3]
            return 0.0, "held", stats
        use = hf > 1e-12
        if not use.any():
            return np.inf, "unbounded", stats
        r = (H[use] @ n) / hf[use]
        j = int(np.argmin(r))
        worst[N, k] = H[use][j, :3] / hf[use][j]
        return float(r[j]), "held", stats

    value, lo, hi, status, stats = _bracket(solve, friction, edges, cone, 1e-6 if tol is None else tol,
                                            MAX_FACET_EDGES)
    key = (stats["edges"], stats.get("cone", "inscribed"))
    d = worst.get(key)
    return Margin(value, lo, hi, status, "facets", None if d is None else d / np.linalg.norm(d), stats)
