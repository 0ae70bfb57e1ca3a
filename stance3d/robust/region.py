"""Robust equilibrium regions in 3D: the CoM positions at which the contacts hold every wrench
of a wrench set (the 3D counterpart of Theorem 2, the first open problem of the paper's
conclusion).

Under one wrench ``w = (f, tau)`` the CoM ``c`` enters equilibrium only through ``c x f``, so the
feasible set is a prism along ``f`` over the cross-section of :func:`stance3d.cross_section`:
``{c : (c . u1, c . u2) in section}`` for the section frame ``(u1, u2, a)``. Each edge
half-plane ``n . (s, t) <= o`` of the section lifts to the half-space ``(n1 u1 + n2 u2) . c <= o``,
and the robust region of ``W``'s vertices is the intersection of those half-spaces.

**Why the vertices suffice.** Fix ``c``. Contact forces ``lambda`` (generator weights, ``>= 0``)
hold ``w`` at ``c`` when ``G_c lambda = -w``, linear in ``w`` (``G_c`` the contact wrench matrix
about ``c``). If ``lambda_v`` holds the vertex ``w_v`` for every ``v``, a convex combination
``w = sum t_v w_v`` is held by ``sum t_v lambda_v >= 0``. So ``c`` holds all of ``W`` exactly when
it holds every vertex: the region of ``W`` is the region of its vertices. The same argument
holds for exact cones (convex, closed under sums and positive scaling).

Once two forces of ``W`` are not parallel, the intersection of two prisms with different axes
is bounded: the region is a convex polytope with a highest CoM, the 3D form of the paper's
insight that robustness caps the CoM height. All forces parallel leave a prism (status
``"unbounded"``, rays along the force).

Polyhedral cones: the sections come from the certified shadow simplex (one compiled batch for
all vertex wrenches), so the region is exact (``inner is outer``, ``hausdorff_bound`` 0). Exact
cones: each vertex section is bracketed by :func:`stance3d.cross_section` (``friction="exact"``);
``inner`` intersects the prisms of the certified inner polygons (inside the true prisms, so
inside the true region) and ``outer`` those of the certified half-planes (containing the true
prisms, unclipped even when a section is unbounded). ``hausdorff_bound`` is the largest distance
from an ``outer`` vertex to ``inner``: distance to a convex set is convex, so its maximum over
``outer`` is at a vertex, and it bounds the Hausdorff distance of either bound to the true region.
Each distance is measured to a point of ``inner`` (a convex combination of its vertices), so the
bound is an upper bound whatever the accuracy of that projection. It can exceed ``tol``: a
section error of ``tol`` moves a prism face by ``tol``, and two faces meeting at a sharp angle
move their edge by ``tol / sin(angle / 2)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from stance2d import ConvexPolygon
from stance2d.errors import StanceError
from stance2d.frozen import readonly_mapping
from stance2d.validate import points as as_points

from ..contact import cross3
from ..problem import Wrench3, as_stance
from .polyhedron import ConvexPolyhedron
from .wrenchset import WrenchSet, as_wrench_set

FRICTIONS = ("polyhedral", "exact")
PARALLEL = 1e-12  # |a_v x a_0| below which two forces are one direction (unit vectors)


@dataclass(frozen=True, repr=False, eq=False)
class RobustRegion3:
    """The robust region of a :class:`WrenchSet` (module docstring).

    ``inner ⊆ region ⊆ outer`` (:class:`ConvexPolyhedron`, metres, world axes; the same object
    for polyhedral cones), ``hausdorff_bound`` (m, sound), ``status`` (``"empty"``, ``"point"``,
    ``"segment"``, ``"polygon"``, ``"polytope"``, ``"unbounded"``), ``unbalanced`` the index (in
    ``W.vertices``) of a vertex wrench that no CoM balances (``None`` if every one is balanced
    somewhere; the region may still be empty when the prisms miss each other), ``sections`` the
    per-vertex cross-sections, ``W``, ``friction`` and ``stats``."""

    inner: ConvexPolyhedron
    outer: ConvexPolyhedron
    hausdorff_bound: float
    friction: str
    W: WrenchSet
    sections: tuple
    unbalanced: int | None = None
    tol: float = 0.0
    stats: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "stats", readonly_mapping(self.stats))  # a result is a value

    @property
    def status(self) -> str:
        return self.outer.status

    @property
    def is_empty(self) -> bool:
        return self.outer.is_empty

    @property
    def volume(self) -> float:
        """m^3: exact for polyhedral cones; the mean of the bounds' volumes for exact ones."""
        if self.inner is self.outer:
            return self.outer.volume
        return 0.5 * (self.inner.volume + self.outer.volume)

    def contains(self, points: object) -> np.ndarray | bool | int:
        """Points ``(n, 3)`` or one ``(3,)``: booleans (within 1e-9 m) for polyhedral cones;
        for exact ones ``1`` in ``inner``, ``-1`` outside ``outer``, ``0`` between."""
        p, single = as_points(points, 3)
        if self.inner is self.outer:
            out = np.atleast_1d(self.outer.contains(p))
            return bool(out[0]) if single else out
        ins = np.atleast_1d(self.inner.contains(p, tol=0.0))
        inside_outer = np.atleast_1d(self.outer.contains(p, tol=0.0))
        r = np.where(ins, 1, np.where(inside_outer, 0, -1))
        return int(r[0]) if single else r

    def max_height(self) -> tuple[np.ndarray | None, float]:
        """``(point, height)`` of the highest robust CoM (for exact cones a certified point, the
        highest of ``inner``; ``outer.max_height()`` bounds it from above)."""
        return self.inner.max_height()

    def slice(self, z: float, bound: str = "outer") -> ConvexPolygon:
        """The horizontal section at height ``z`` in world ``(x, y)`` (for exact cones of the
        ``"inner"`` or ``"outer"`` bound)."""
        if bound not in ("inner", "outer"):
            raise StanceError(f"slice: bound must be 'inner' or 'outer', got {bound!r}")
        return (self.inner if bound == "inner" else self.outer).slice(z)

    def __repr__(self) -> str:
        return (f"RobustRegion3[{self.friction}, {self.status}]({len(self.W.vertices)} wrenches, "
                f"volume={self.volume:.6g}, hausdorff_bound={self.hausdorff_bound:.2e})")


def _box(sections: list, frames: np.ndarray, origin: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """A box that strictly contains the intersection of the prisms of bounded sections, about
    ``origin``: with ``x = c - origin`` in two prisms of radii ``r0``, ``r1`` about axes ``a0``,
    ``a1`` at angle ``theta``, ``x = alpha a0 + beta a1 + gamma n`` has ``|beta| sin(theta) <= r0``,
    ``|alpha| sin(theta) <= r1`` and ``|gamma| <= min(r0, r1)``."""
    a = frames[:, 2]
    cross = np.linalg.norm(cross3(a[0][None], a), axis=1)
    j = int(np.argmax(cross))
    sin = float(cross[j])
    if sin <= PARALLEL:
        return None
    r = []
    for v in (0, j):
        o = frames[v][:2] @ origin
        r.append(float(np.max(np.linalg.norm(sections[v].vertices - o, axis=1))))
    half = 1.5 * ((r[0] + r[1]) / sin + min(r)) + 1e-6 * (1.0 + float(np.abs(origin).max()))
    return origin - half, origin + half


def _intersect(A: np.ndarray, b: np.ndarray, frames: np.ndarray, bounded: bool, sections: list,
               origin: np.ndarray) -> ConvexPolyhedron:
    a = frames[:, 2]
    if np.all(np.linalg.norm(cross3(a[0][None], a), axis=1) <= PARALLEL):
        # all forces along one line: a prism over the intersection of the sections (in frame 0)
        poly = ConvexPolygon.from_halfplanes(A @ frames[0][:2].T, b)
        return ConvexPolyhedron.prism(poly, frames[0])
    box = _box(sections, frames, origin) if bounded else None
    return ConvexPolyhedron.from_halfspaces(A, b, box=box)


def _check(friction, edges, cone, tol, solver) -> None:
    if friction not in FRICTIONS:
        raise StanceError(f"robust_region: friction must be 'polyhedral' or 'exact', got {friction!r}")
    if friction == "polyhedral":
        if tol is not None or solver is not None:
            raise StanceError("robust_region: tol and solver apply to friction='exact' only "
                              "(polyhedral regions are exact)")
        if not (isinstance(edges, int | np.integer) and edges >= 3):
            raise StanceError(f"robust_region: edges must be an integer >= 3, got {edges!r}")
        if cone not in ("inscribed", "circumscribed"):
            raise StanceError(f"robust_region: cone must be 'inscribed' or 'circumscribed', got {cone!r}")
    elif edges is not None or cone is not None:
        raise StanceError("robust_region: edges and cone apply to friction='polyhedral' only")


def robust_region(stance, W: WrenchSet | Wrench3 | None = None, friction: str = "polyhedral",
                  edges: int | None = None, cone: str | None = None, tol: float | None = None,
                  solver: str | None = None, force_limits=None) -> RobustRegion3:
    """The robust equilibrium region of ``stance`` for the wrench set ``W`` (module docstring):
    every CoM position (m, world) at which the contacts hold every wrench of ``W``.

    ``friction="polyhedral"``: cones of ``edges`` (default 8) edges, ``cone`` ``"inscribed"``
    (default) or ``"circumscribed"``; exact. ``friction="exact"``: certified bounds, each vertex
    section to ``tol`` (default 1e-6 m) by ``solver`` (see :func:`stance3d.cross_section`).
    ``W`` ``None`` is unit gravity (the nominal prism). ``force_limits`` (a
    :class:`stance3d.ForceLimits`, in the units of ``W``'s wrenches) also bounds the contact
    forces under every vertex wrench; each vertex section then comes from
    :func:`stance3d.cross_section` with those limits (one by one, not batched). The vertex
    argument still holds: the limited force set is convex. Empty, point, segment, polygon,
    polytope and unbounded regions are all results."""
    stance = as_stance(stance)
    W = as_wrench_set(W)
    if friction == "polyhedral":
        edges = 8 if edges is None else edges
        cone = "inscribed" if cone is None else cone
    _check(friction, edges, cone, tol, solver)
    V = W.vertices
    origin = stance.positions.mean(axis=0)
    if friction == "polyhedral":
        from ..polyhedral.section import wrench_sections
        from ..section import cross_section

        if force_limits is None:
            sections = wrench_sections(stance, V[:, :3], V[:, 3:], edges, cone)
        else:
            sections = [cross_section(stance, edges=edges, cone=cone, wrench=Wrench3(v[:3], v[3:]),
                                      force_limits=force_limits) for v in V]
        stats = {"edges": edges, "cone": cone, "sections": len(sections),
                 "force_limits": force_limits is not None}
        empty = [i for i, s in enumerate(sections) if s.is_empty]
        frames = np.array([s.frame for s in sections])
        if empty:
            P = ConvexPolyhedron.empty()
            return RobustRegion3(P, P, 0.0, friction, W, tuple(sections), empty[0], 0.0, stats)
        A = np.vstack([s.normals @ f[:2] for s, f in zip(sections, frames, strict=True)])
        b = np.concatenate([s.offsets for s in sections])
        P = _intersect(A, b, frames, all(s.is_bounded for s in sections), sections, origin)
        stats["method"] = P.stats.get("method")
        return RobustRegion3(P, P, 0.0, friction, W, tuple(sections), None, 0.0, stats)
    return _exact_region(stance, W, 1e-6 if tol is None else tol, solver, origin, force_limits)


def _exact_region(stance, W: WrenchSet, tol: float, solver: str | None, origin: np.ndarray,
                  force_limits) -> RobustRegion3:
    from ..section import cross_section

    V = W.vertices
    sections = [cross_section(stance, friction="exact", wrench=Wrench3(v[:3], v[3:]), tol=tol, solver=solver,
                              force_limits=force_limits) for v in V]
    solver = "native" if solver is None else solver
    frames = np.array([s.frame for s in sections])
    stats = {"tol": tol, "solver": solver, "sections": len(sections),
             "solves": int(sum(s.stats.get("solves", 0) for s in sections))}
    empty = [i for i, s in enumerate(sections) if s.is_empty]
    if empty:
        P = ConvexPolyhedron.empty()
        return RobustRegion3(P, P, 0.0, "exact", W, tuple(sections), empty[0], tol, stats)
    # outer: the certified half-planes themselves (never the window an unbounded section is
    # clipped to); inner: the certified inner polygons
    Ao, bo, Ai, bi = [], [], [], []
    for s, f in zip(sections, frames, strict=True):
        ok = np.isfinite(s.values)
        Ao.append(s.directions[ok] @ f[:2])
        bo.append(s.values[ok])
        Ai.append(s.inner.normals @ f[:2])
        bi.append(s.inner.offsets)
    bounded = all(s.status != "unbounded" for s in sections)
    outer = _intersect(np.vstack(Ao), np.concatenate(bo), frames, bounded,
                       [s.outer for s in sections], origin)
    inner_secs = [s.inner for s in sections]
    if any(sec.is_empty for sec in inner_secs):
        # a section certified only from outside (near the friction limit) has no certified
        # inner point: the inner region is empty, and the bound says how little is known
        inner = ConvexPolyhedron.empty()
    else:
        inner = _intersect(np.vstack(Ai), np.concatenate(bi), frames, True, inner_secs, origin)
    bound = _hausdorff(outer, inner)
    return RobustRegion3(inner, outer, bound, "exact", W, tuple(sections), None, tol, stats)


def _hausdorff(outer: ConvexPolyhedron, inner: ConvexPolyhedron) -> float:
    """Largest distance from a vertex of ``outer`` to a point of ``inner`` near it (an upper
    bound of the distance to ``inner``, so of the Hausdorff distance of the bounds). Prisms along
    one line (rays only along it) compare their sections, which lie in one plane across it."""
    if outer.is_empty:
        return 0.0
    if inner.is_empty:
        return np.inf
    prisms = outer.stats.get("method") == "prism" and inner.stats.get("method") == "prism"
    if not outer.is_bounded and not (prisms and len(outer.rays) == 2 and len(inner.rays) == 2):
        return np.inf
    return float(np.max(distance_upper(outer.vertices, inner)))


def distance_upper(points: np.ndarray, inner: ConvexPolyhedron, near: int = 12) -> np.ndarray:
    """For each point ``(n, 3)``, the distance to a point of ``inner`` (bounded) chosen near it:
    non-negative least squares, with a heavily weighted sum-to-one row, over candidate vertices
    (the ``near`` nearest ones and those on the four half-spaces the point violates most: the
    nearest point of a convex polytope to an outside point lies on a face whose plane the point
    violates), renormalised to a convex combination. Whatever the solver's accuracy that point is
    in ``inner``, so the distance is an upper bound of the distance to ``inner``."""
    from scipy.optimize import nnls
    from scipy.spatial import cKDTree

    from .clip import incidence, most_violated

    V, A, b = inner.vertices, inner.A, inner.b
    P = np.ascontiguousarray(points, dtype=float)
    k = min(near, len(V))
    _, idx = cKDTree(V).query(points, k=k)
    idx = np.asarray(idx).reshape(len(points), k)
    scale = max(1.0, float(np.abs(V).max()))
    rho = 1e3 * scale
    out = np.empty(len(points))
    indptr, indices = incidence(A, b, V, 1e-9 * scale)
    top = most_violated(A, b, P, min(4, len(A)))
    for i, x in enumerate(P):
        on = [indices[indptr[h]:indptr[h + 1]] for h in top[i]]
        cand = np.union1d(idx[i], np.concatenate(on))
        Vi = V[cand]
        lam, _ = nnls(np.vstack([Vi.T, rho * np.ones(len(cand))]), np.append(x, rho), maxiter=50 * len(cand))
        s = lam.sum()
        y = (lam / s) @ Vi if s > 0 else V[idx[i, 0]]
        out[i] = min(float(np.linalg.norm(x - y)), float(np.linalg.norm(x - V[idx[i, 0]])))
    return out
