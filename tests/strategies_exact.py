"""Helpers for the exact-cone tests: an independent SOCP distance oracle, polygon geometry in
O(n m) memory, stance generators and the structural checks of an ``ExactSection``.

The oracle shares no code with :mod:`stance3d` beyond reading a stance's positions, normals and
``mu``: it is written from the physics in world coordinates with cvxpy.
"""

from __future__ import annotations

import math
import warnings

import cvxpy as cp
import numpy as np
from hypothesis import strategies as st
from strategies3d import TOL, scale_of, unit_normal

import stance3d as s3
from stance2d import ConvexPolygon

EXACT_TOL = 1e-6  # m: the tolerance most tests ask of the exact section

# The oracle is asked for 1e-11 on gap and feasibility (Clarabel, metre- and newton-sized data);
# on a 1 m stance its distances agree with the certified bracket to ~1e-9 m (measured ~7e-10),
# and points 1e-6 m inside the region come back at <= 1e-12 m. 1e-8 m separates both cleanly.
ORACLE_TOL = 1e-8


# ---------------------------------------------------------------- the SOCP oracle


def _skew(p: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])


class SocpDistance:
    """The distance (m) from a CoM ``c`` (world, ``(3,)``) to the exact section, by one SOCP.

    World forces ``f_i`` (in units of ``|F|``) with ``||f_i - (n_i.f_i) n_i|| <= mu_i n_i.f_i``
    (``f_i = a n_i``, ``a >= 0`` when ``mu_i = 0``), ``sum f_i = -F/|F|`` and the torque about
    the origin along ``F`` balanced exactly; the torque residual across ``F``,
    ``r = sum p_i x f_i + c x F/|F| + tau/|F|``, is minimised. A CoM ``c'`` of the section with
    the same forces has ``(c - c') x F/|F| = r``, and ``c - c'`` may be taken across ``F`` (the
    section is a cylinder along ``F``), so ``min ||r||`` is the distance from ``c`` to the
    section; ``inf`` when no forces balance ``F`` at all (empty section). ``c`` is a DPP
    parameter: one problem per stance, re-solved per point."""

    def __init__(self, stance: s3.Stance, wrench: s3.Wrench3 | None = None):
        F = np.array([0.0, 0.0, -1.0]) if wrench is None else np.asarray(wrench.force, float)
        tau = np.zeros(3) if wrench is None else np.asarray(wrench.torque, float)
        mag = float(np.linalg.norm(F))
        Fh, tau = F / mag, tau / mag
        k = len(stance)
        f = cp.Variable((k, 3))
        self.c = cp.Parameter(3)
        cons = [cp.sum(f, axis=0) == -Fh]
        for i in range(k):
            n, mu = np.asarray(stance.normals[i], float), float(stance.mu[i])
            fn = n @ f[i]
            ft = f[i] - fn * n
            cons += [ft == 0, fn >= 0] if mu == 0.0 else [cp.SOC(mu * fn, ft)]
        M = sum(_skew(np.asarray(stance.positions[i], float)) @ f[i] for i in range(k))
        cons.append(Fh @ M + Fh @ tau == 0)
        r = M + _skew(Fh).T @ self.c + tau  # _skew(Fh).T @ c = c x Fh
        self.problem = cp.Problem(cp.Minimize(cp.norm(r)), cons)
        self.f = f

    def __call__(self, com: np.ndarray) -> float:
        self.c.value = np.asarray(com, dtype=float)
        # 1e-11 asked; Clarabel sometimes stalls short of it and says "inaccurate" (seen 3.5 m
        # from a section, value right to 1e-15 all the same), then looser tolerances are asked
        for tol in (1e-11, 1e-9, 1e-8):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # "solution may be inaccurate": retried
                self.problem.solve(solver=cp.CLARABEL, tol_gap_abs=tol, tol_gap_rel=tol, tol_feas=tol,
                                   tol_ktratio=1e-3 * math.sqrt(tol))
            status = self.problem.status
            if status in (cp.OPTIMAL, cp.INFEASIBLE):
                break
        assert status in (cp.OPTIMAL, cp.INFEASIBLE), status
        return math.inf if status == cp.INFEASIBLE else float(self.problem.value)

    def many(self, coms: np.ndarray) -> np.ndarray:
        return np.array([self(c) for c in np.atleast_2d(coms)])


# ---------------------------------------------------------------- geometry


_HULLS: dict = {}


def convex_hull(V: np.ndarray) -> np.ndarray:
    """Counter-clockwise hull of points ``(m, 2)`` (Andrew's monotone chain), dropping repeated
    and (exactly) collinear points, so that a polygon's vertex list with micro edges, a reflex
    micro turn or a repeated vertex still describes the set it spans. No tolerance: a vertex
    2.5e-9 m off a chord of 1e-8 m is a real corner. Memoised (tests ask for the same polygons
    many times)."""
    V = np.ascontiguousarray(np.atleast_2d(np.asarray(V, dtype=float)))
    key = (V.shape, V.tobytes())
    if key in _HULLS:
        return _HULLS[key]
    U = np.unique(V, axis=0)  # sorted by x, then y
    if len(U) > 2:

        def chain(points):
            out = []
            for p in points.tolist():
                while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1])
                                         - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0.0:
                    out.pop()
                out.append(p)
            return out

        lower, upper = chain(U), chain(U[::-1])
        U = np.array(lower[:-1] + upper[:-1])
    if len(_HULLS) > 256:
        _HULLS.clear()
    _HULLS[key] = U
    return U


def _segment_distance(P: np.ndarray, A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Row-wise distance from points ``P`` to segments ``[A, B]`` (all ``(n, 2)``)."""
    E = B - A
    L2 = np.einsum("ij,ij->i", E, E)
    t = np.clip(np.einsum("ij,ij->i", P - A, E) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
    return np.linalg.norm(P - A - t[:, None] * E, axis=1)


def dist_to_convex(P: np.ndarray, V: np.ndarray, chunk: int = 2048) -> np.ndarray:
    """Euclidean distance from points ``P`` ``(n, 2)`` to the convex hull of ``V`` ``(m, 2)`` (a
    point or segment when it is one). The nearest point of a convex polygon to an outside
    point lies on an edge whose half-plane that point violates, so only those (point, edge)
    pairs are measured: O(n m) flops in one product, O(n + pairs) memory
    (``ConvexPolygon.distance`` is O(n m^2), too much for bounds with 10^4 vertices)."""
    P = np.atleast_2d(np.asarray(P, dtype=float))
    if np.size(V) == 0:
        return np.full(len(P), np.inf)
    H = convex_hull(V)
    if len(H) == 1:
        return np.linalg.norm(P - H[0], axis=1)
    if len(H) == 2:
        return _segment_distance(P, np.broadcast_to(H[0], P.shape), np.broadcast_to(H[1], P.shape))
    E = np.roll(H, -1, axis=0) - H
    N = np.column_stack([E[:, 1], -E[:, 0]]) / np.linalg.norm(E, axis=1)[:, None]  # outward (ccw)
    c = np.einsum("ij,ij->i", N, H)
    out = np.zeros(len(P))
    for s in range(0, len(P), chunk):
        viol = P[s:s + chunk] @ N.T - c
        i, j = np.nonzero(viol > 0.0)
        if len(i):
            d = _segment_distance(P[s:s + chunk][i], H[j], H[(j + 1) % len(H)])
            best = np.full(len(viol), np.inf)
            np.minimum.at(best, i, d)
            out[s:s + chunk] = np.where(np.isfinite(best), best, 0.0)
    return out


_WIDTH_DIRS = np.column_stack([np.cos(np.pi * np.arange(64) / 64), np.sin(np.pi * np.arange(64) / 64)])


def diameter_bounds(V: np.ndarray) -> tuple[float, float]:
    """``(lo, hi)`` with ``lo <= diameter(V) <= hi``: the largest width over 64 directions, and
    that over cos(pi / 128) (the diameter's direction is within pi/128 of one of them). O(m),
    where the exact pairwise diameter costs O(m^2) memory on 10^4-vertex bounds."""
    proj = np.atleast_2d(V) @ _WIDTH_DIRS.T
    lo = float((proj.max(axis=0) - proj.min(axis=0)).max())
    return lo, lo / math.cos(math.pi / 128)


def points_of(R: ConvexPolygon) -> np.ndarray:
    return R.vertices if len(R.vertices) else R.anchors


def excess(R: ConvexPolygon, P: np.ndarray) -> float:
    """Largest distance (m) of the points ``P`` from the bounded polygon ``R`` (inf if empty)."""
    P = np.atleast_2d(P)
    if len(P) == 0:
        return 0.0
    if R.is_empty:
        return math.inf
    assert R.is_bounded
    return float(dist_to_convex(P, R.vertices).max())


def assert_subset(small: ConvexPolygon, big: ConvexPolygon, what: str, slack: float = 0.0) -> None:
    """``small ⊆ big`` to ``slack`` m plus TOL (1e-9 m, relative beyond 1 m) of rounding; both
    bounded (clip unbounded sets to a window first)."""
    if small.is_empty:
        return
    assert not big.is_empty, (what, small)
    eps = slack + TOL * scale_of(small, big)
    d = excess(big, points_of(small))
    assert d <= eps, (what, d, eps)


def hausdorff(a: ConvexPolygon, b: ConvexPolygon) -> float:
    """Hausdorff distance of two bounded polygons."""
    if a.is_empty or b.is_empty:
        return 0.0 if a.is_empty and b.is_empty else math.inf
    return max(excess(a, points_of(b)), excess(b, points_of(a)))


def window_of(E, stance: s3.Stance) -> ConvexPolygon | None:
    """The square an unbounded exact section is clipped to (half-width ``E.window`` about the
    contacts' centroid across the external force); ``None`` for any other section, which is
    documented whole (``inner ⊆ true ⊆ outer`` with nothing clipped)."""
    if E.status != "unbounded":
        return None
    c = E.frame[:2] @ stance.positions.mean(axis=0)
    w = E.window
    return ConvexPolygon.from_points(c + w * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=float))


def around(E, stance: s3.Stance, pad: float = 1.0) -> ConvexPolygon:
    """A square that holds ``E.outer`` (so ``E.inner ⊆ R`` iff ``E.inner ⊆ R ∩ square``): the
    window of an unbounded section, else the outer bound's box padded by ``pad`` m."""
    W = window_of(E, stance)
    if W is not None:
        return W
    lo, hi = points_of(E.outer).min(axis=0) - pad, points_of(E.outer).max(axis=0) + pad
    return ConvexPolygon.from_points([lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]])


def clipped(R: ConvexPolygon, window: ConvexPolygon | None) -> ConvexPolygon:
    """``R ∩ window`` (when there is a window: a bounded polygon may still reach past the window
    of an unbounded exact section; a near-unbounded inscribed section had vertices 150 m out)."""
    return R if R.is_empty or window is None else R.intersection(window)


# ---------------------------------------------------------------- structure of a result

STATUSES = ("empty", "point", "segment", "polygon", "unbounded")


def assert_polygon_sound(R: ConvexPolygon, what: str) -> None:
    """A bounded ConvexPolygon whose fields are finite, normals unit, vertices distinct, and
    vertices inside every half-plane of its own (``contains`` and ``distance`` use the
    half-planes, ``support`` and ``vertices`` the vertices: they must be one set).
    ``strategies3d.assert_well_formed`` without its O(n m^2) Hausdorff, too heavy for bounds
    with 10^4 vertices; vertices are checked against the half-planes in chunks."""
    for name in ("normals", "offsets", "vertices", "anchors"):
        arr = getattr(R, name)
        assert np.all(np.isfinite(arr)), (what, name, arr)
    if R.is_empty:
        return
    assert len(R.rays) == 0, what
    V = R.vertices
    assert len(V) and len(R.normals), (what, "a bounded polygon needs vertices and half-planes",
                                      V.shape, R.normals.shape)
    assert np.allclose(np.linalg.norm(R.normals, axis=1), 1.0, atol=1e-12), (what, R.normals)
    if len(V) > 1:
        assert np.linalg.norm(V - np.roll(V, -1, axis=0), axis=1).min() > 0.0, (what, "repeated vertex")
    eps = TOL * scale_of(R)
    for s in range(0, len(V), 1024):
        worst = (V[s:s + 1024] @ R.normals.T - R.offsets).max()
        assert worst <= eps, (what, "a vertex outside its own half-plane by", worst)


def assert_exact_well_formed(E, stance: s3.Stance, what: str = "") -> None:
    """Shapes and types, ``inner ⊆ outer``, the bound honest (every outer vertex within it of
    ``inner``) and ``converged`` consistent, certified points inside every certified half-plane."""
    k = len(stance)
    assert isinstance(E, s3.ExactSection), what
    assert E.status in STATUSES, (what, E.status)
    n = len(E.directions)
    assert E.directions.shape == (n, 2) and E.values.shape == (n,) and E.points.shape == (n, 2)
    assert E.forces.shape == (n, k, 3) and E.modes.shape == (n, k)
    if n:
        assert np.allclose(np.linalg.norm(E.directions, axis=1), 1.0, atol=1e-12), what
    assert not np.any(np.isnan(E.values)), what
    has_p = np.all(np.isfinite(E.points), axis=1)
    assert np.all(np.isnan(E.points[~has_p])), what
    assert np.all(np.isfinite(E.forces[has_p])) and np.all(np.isnan(E.forces[~has_p])), what
    assert set(E.modes[has_p].ravel()) <= {"sticking", "sliding", "broken"}, (what, E.modes)
    assert set(E.modes[~has_p].ravel()) <= {""}, what
    assert E.converged == (E.hausdorff_bound <= E.tol), what
    assert E.inner.is_bounded and E.outer.is_bounded, what
    assert_polygon_sound(E.inner, f"{what}: inner")
    assert_polygon_sound(E.outer, f"{what}: outer")
    if E.status == "empty":
        assert E.inner.is_empty and E.outer.is_empty and E.hausdorff_bound == 0.0, what
        assert not has_p.any(), (what, E.points[has_p])
        return
    assert not E.inner.is_empty and not E.outer.is_empty, what
    assert (E.status == "unbounded") == (len(E.rays) > 0), (what, E.status, E.rays)
    if len(E.rays):
        assert np.allclose(np.linalg.norm(E.rays, axis=1), 1.0, atol=1e-12), what
    if E.converged and E.status != "unbounded":
        # the kind of set, decided at the tolerance: a point has an outer bound of diameter
        # <= 2 tol; a segment or polygon is longer than that, so inner (tol from outer) is too
        lo, hi = diameter_bounds(points_of(E.outer))
        eps = TOL * scale_of(E.outer)
        if E.status == "point":
            assert lo <= 2 * E.tol + eps, (what, lo)
        else:
            assert E.inner.dimension >= 1, (what, E.status, E.inner)
        if E.status == "segment":
            assert E.outer.area <= 2 * E.tol * hi + eps, (what, E.outer.area, hi)
        if E.status == "polygon":
            assert E.inner.dimension == 2 and E.outer.area > 2 * E.tol * lo - eps, (what, E.inner)
    # inner ⊆ outer (both certified: rounding only) and the bound is an honest Hausdorff bound
    assert_subset(E.inner, E.outer, f"{what}: inner in outer")
    d = excess(E.inner, points_of(E.outer))
    assert d <= E.hausdorff_bound + TOL * scale_of(E.outer), (what, d, E.hausdorff_bound)
    # weak duality across directions: every certified point is under every certified half-plane
    fin = np.isfinite(E.values)
    P = E.points[has_p]
    scale = max(1.0, float(np.abs(P).max(initial=0.0)))
    gaps = E.directions[fin] @ P.T - E.values[fin, None]
    assert gaps.max(initial=-np.inf) <= TOL * scale, (what, gaps.max())
    # the certified points are section points, so within the bound of inner (inner is documented
    # as their hull, but a point or segment inner is reduced to two extreme points, and a3080a0's
    # hull drops a turn below 1e-12 rad even at a segment's end: 2e-8 m short seen)
    if E.status != "unbounded":
        assert excess(E.inner, P) <= E.hausdorff_bound + TOL * scale, what
    # the outer polygon lies under the certified half-planes
    V = points_of(E.outer)
    assert (E.directions[fin] @ V.T - E.values[fin, None]).max(initial=-np.inf) <= TOL * scale_of(E.outer)


# ---------------------------------------------------------------- stances


def code(stance: s3.Stance, wrench: s3.Wrench3 | None = None) -> str:
    """A copy-paste reproducer of a stance (and wrench), every float to the last bit."""
    def arr(a):
        return np.array2string(np.asarray(a), separator=", ", precision=17, floatmode="unique",
                               max_line_width=10**6, threshold=10**6)
    out = f"s3.Stance.from_arrays({arr(stance.positions)}, {arr(stance.normals)}, {arr(stance.mu)})"
    if wrench is not None:
        out += f"; s3.Wrench3(force={arr(wrench.force)}, torque={arr(wrench.torque)})"
    return out


def random_stance(seed: int, k_range=(4, 7), tilt_max: float = 40.0, mu_range=(0.3, 1.0)) -> s3.Stance:
    """A seeded uneven-terrain stance: points in a 1 m square, heights within 0.2 m, normals
    tilted up to ``tilt_max`` deg in any azimuth, mu uniform in ``mu_range``."""
    rng = np.random.default_rng(seed)
    k = int(rng.integers(*k_range))
    pos = np.column_stack([rng.uniform(-0.5, 0.5, (k, 2)), rng.uniform(-0.2, 0.2, k)])
    nor = np.array([unit_normal(t, a) for t, a in zip(rng.uniform(0, tilt_max, k), rng.uniform(-180, 180, k),
                                                      strict=True)])
    return s3.Stance.from_arrays(pos, nor, rng.uniform(*mu_range, k))


@st.composite
def flat_upright_stances(draw, min_k: int = 3, max_k: int = 6):
    """Contacts at one height on a 1 cm grid, projections at least 5 cm apart, normals tilted at
    most half the friction angle (so e_z is well inside every cone and every cone points up)."""
    k = draw(st.integers(min_k, max_k))
    z0 = draw(st.sampled_from([0.0, 0.1, -0.25]))
    cells = draw(st.lists(st.tuples(st.integers(-50, 50), st.integers(-50, 50)), min_size=k, max_size=k,
                          unique=True))
    xy = np.array(cells, dtype=float) / 100.0
    d = np.linalg.norm(xy[:, None] - xy[None], axis=2) + np.eye(k)
    if d.min() < 0.05:
        keep = [0]
        for i in range(1, k):
            if all(np.linalg.norm(xy[i] - xy[j]) >= 0.05 for j in keep):
                keep.append(i)
        xy = xy[keep]
    contacts = []
    for p in xy:
        mu = draw(st.one_of(st.sampled_from([0.25, 0.5, 1.0]), st.floats(0.2, 1.2)))
        tilt = draw(st.floats(0.0, 0.5 * math.degrees(math.atan(mu))))
        contacts.append(s3.Contact((p[0], p[1], z0), unit_normal(tilt, draw(st.floats(-180, 180))), mu))
    return s3.Stance(contacts)


def vertical_margin(stance: s3.Stance) -> np.ndarray:
    """Angle (rad) by which e_z is inside each exact cone (negative outside)."""
    tilt = np.arccos(np.clip(stance.normals[:, 2], -1.0, 1.0))
    return np.arctan(stance.mu) - tilt
