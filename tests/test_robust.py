"""Robust equilibrium regions (Theorem 2): methods agree, nesting, oracle, the height bound."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from strategies import TOL, general_stances, snapped, stance_from, up_angle, upward_stances, wrench_boxes

import stance2d as s2


@st.composite
def robust_cases(draw, min_k=2, max_k=6, contain_origin=True):
    """A wrench box and a stance whose cones are upward for every wrench direction in it."""
    W = draw(wrench_boxes(contain_origin=contain_origin))
    stance = draw(upward_stances(min_k, max_k, up_angle(W.kappa[0]), up_angle(W.kappa[1])))
    return stance, W


def region_points(R: s2.ConvexPolygon, rng: np.random.Generator, n: int = 10) -> np.ndarray:
    """Boundary and interior points of a non-empty region (along its rays when unbounded)."""
    v = R.vertices if len(R.vertices) else R.anchors[:1]
    pts = [v, rng.dirichlet(np.ones(len(v)), size=n) @ v]
    if len(R.rays):
        r = R.rays[rng.integers(0, len(R.rays), size=n)]
        pts.append(pts[1] + rng.uniform(0, 5, size=(n, 1)) * r)
    return np.vstack(pts)


def slack(R: s2.ConvexPolygon, x: np.ndarray) -> np.ndarray:
    """Largest constraint violation (m) of each point; negative inside."""
    if len(R.normals) == 0:
        return np.full(len(x), -np.inf)
    return np.max(x @ R.normals.T - R.offsets, axis=1)


def assert_same_region(a: s2.ConvexPolygon, b: s2.ConvexPolygon, what: str = "") -> None:
    assert a.is_empty == b.is_empty, what
    if a.is_empty:
        return
    assert a.is_bounded == b.is_bounded, what
    # Hausdorff distances are closed-form (vertices, feet of perpendiculars), bounded or not;
    # vertices far from the origin carry rounding proportional to their distance
    tol = TOL * max(1.0, float(np.abs(a.vertices).max(initial=0.0)))
    assert a.hausdorff(b) <= tol, (what, a.vertices, b.vertices)


# ------------------------------------------------------------------ methods agree


@settings(max_examples=100)
@given(robust_cases())
def test_lp_sweep_and_hull_regions_agree(case):
    stance, W = case
    ref = s2.robust_region(stance, W, method="lp", shared=False)
    assert isinstance(ref, s2.RobustRegion) and len(ref.strips) == len(W.vertices)
    for method in ("lp", "sweep", "hull"):
        for shared in (True, False, None):
            R = s2.robust_region(stance, W, method=method, shared=shared)
            assert R.method == method
            assert_same_region(ref, R, f"{method} shared={shared}")


@settings(max_examples=100)
@given(general_stances(min_k=2, max_k=6), wrench_boxes())
def test_lp_and_hull_regions_agree_on_general_stances(stance, W):
    ref = s2.robust_region(stance, W, method="lp", shared=False)
    for shared in (True, False):
        hull = s2.robust_region(stance, W, method="hull", shared=shared)
        assert_same_region(ref, hull, f"hull {shared}")
        assert_same_region(ref, s2.robust_region(stance, W, method="lp", shared=shared), f"lp {shared}")


# ------------------------------------------------------------------ structure (Theorem 2)


@settings(max_examples=100)
@given(robust_cases())
def test_region_lies_in_the_nominal_strip_and_is_a_parallelogram(case):
    stance, W = case
    R = s2.robust_region(stance, W)
    nominal = s2.feasible_strip(stance)
    if nominal.is_empty:
        assert R.is_empty
    if R.is_empty:
        assert R.area == 0.0 and R.max_height() == -math.inf
        return
    pts = region_points(R, np.random.default_rng(0))
    assert np.all(nominal.contains(pts, tol=TOL * max(1.0, float(np.abs(pts).max()))))
    # the intersection of two strips (one per extreme p): a parallelogram, possibly degenerate
    if R.is_bounded:
        v = R.vertices
        assert len(v) <= 4
        if len(v) == 4:
            assert np.allclose(v[0] + v[2], v[1] + v[3], atol=TOL * max(1.0, float(np.abs(v).max())))


@settings(max_examples=60)
@given(robust_cases(), st.floats(0.0, 1.0), st.floats(0.0, 1.0))
def test_smaller_neighbourhood_gives_a_larger_region(case, a, b):
    stance, W = case
    k1, k2 = W.kappa
    n1, n2 = W.nu
    inner = s2.WrenchBox((a * k1, a * k2), (b * n1, b * n2))  # contains (0, 0), inside W
    big, small = s2.robust_region(stance, inner), s2.robust_region(stance, W)
    if small.is_empty:
        return
    assert not big.is_empty
    pts = region_points(small, np.random.default_rng(1))
    assert np.all(big.contains(pts, tol=TOL * max(1.0, float(np.abs(pts).max()))))
    assert big.area >= small.area - 1e-12


@settings(max_examples=60)
@given(robust_cases(), st.integers(0, 2**32 - 1))
def test_inside_points_balance_every_wrench_of_w(case, seed):
    stance, W = case
    R = s2.robust_region(stance, W)
    assume(not R.is_empty)
    rng = np.random.default_rng(seed)
    x = region_points(R, rng, n=6)
    scale = max(1.0, float(np.abs(x).max()))
    x = x[(slack(R, x) < -1e-6 * scale) & (np.abs(x).max(axis=1) < 1e3)]  # clear of the edges
    assume(len(x))
    assert np.all(R.contains(x))
    assert np.all(s2.is_robust(stance, x, W))
    # every wrench of W, not only its vertices (Theorem 2: convexity of W)
    k1, k2 = W.kappa
    n1, n2 = W.nu
    for p, q in zip(rng.uniform(k1, k2, 4), rng.uniform(n1, n2, 4), strict=True):
        w = s2.Wrench.from_pq(p, q, rng.uniform(0.5, 50.0))
        assert np.all(s2.is_feasible(stance, x, w)), (p, q)


@settings(max_examples=60)
@given(robust_cases(), st.integers(0, 2**32 - 1))
def test_outside_points_fail_is_robust(case, seed):
    stance, W = case
    R = s2.robust_region(stance, W)
    rng = np.random.default_rng(seed)
    if R.is_empty:
        x = rng.uniform(-1, 1, size=(8, 2))
    else:
        pts = region_points(R, rng, n=4)
        c = pts.mean(axis=0)
        x = np.vstack([c + (1.0 + 10.0 ** rng.uniform(-4, 0, size=(len(pts), 1))) * (pts - c),
                       rng.uniform(-3, 3, size=(8, 2))])
        scale = max(1.0, float(np.abs(x).max()))
        x = x[slack(R, x) > 1e-6 * scale]
    assume(len(x))
    assert not np.any(R.contains(x))
    assert not np.any(s2.is_robust(stance, x, W))


# ------------------------------------------------------------------ the height bound


def test_height_bound_of_two_level_feet_is_half_width_over_kappa():
    # feet at x = ±a with mu = 1: for |p| < 1 both cones contain -f_ext, so R(p) is the strip
    # through the feet parallel to f_ext = (-p, -1); W = [-k, k] x {0} cuts the diamond whose
    # top is where the lines x = -a + k y and x = a - k y meet: y = a / k
    a = 0.35
    stance = stance_from([(-a, 0.0, 0.0, 1.0), (a, 0.0, 0.0, 1.0)])
    heights = []
    for k in (0.05, 0.1, 0.2, 0.4):
        R = s2.robust_region(stance, s2.WrenchBox.symmetric(k, 0.0))
        assert R.is_bounded and len(R.vertices) == 4
        assert R.max_height() == pytest.approx(a / k, rel=1e-12)
        assert R.area == pytest.approx(2 * a * a / k, rel=1e-12)  # diagonals 2a and 2a/k
        heights.append(R.max_height())
    assert all(h1 > h2 for h1, h2 in itertools.pairwise(heights))


@settings(max_examples=60)
@given(robust_cases(), st.floats(0.05, 0.3), st.floats(1.1, 3.0))
def test_kappa_bounds_the_height_and_larger_kappa_lowers_it(case, k, grow):
    stance, W = case
    n1, n2 = W.nu
    R1 = s2.robust_region(stance, s2.WrenchBox((-k / grow, k / grow), (n1, n2)))
    R2 = s2.robust_region(stance, s2.WrenchBox((-k, k), (n1, n2)))
    if R1.is_empty:
        assert R2.is_empty
        return
    assert R1.is_bounded and math.isfinite(R1.max_height())
    if R2.is_empty:
        return
    assert R2.is_bounded and math.isfinite(R2.max_height())
    assert R2.max_height() <= R1.max_height() + TOL * max(1.0, abs(R1.max_height()))


def test_a_huge_neighbourhood_leaves_no_robust_posture():
    stance = stance_from([(-0.3, 0.0, 0.0, 0.5), (0.3, 0.1, 10.0, 0.5), (0.0, -0.05, -5.0, 0.3)])
    W = s2.WrenchBox.symmetric(0.1, 5.0)  # lines of action 5 m either side of the CoM
    for method in ("lp", "sweep", "hull"):
        R = s2.robust_region(stance, W, method=method)
        assert R.is_empty and R.area == 0.0 and R.max_height() == -math.inf
        assert not R.contains([0.0, 0.3])
    assert not s2.is_robust(stance, [0.0, 0.3], W)
    assert not s2.robust_region(stance, s2.WrenchBox.symmetric(0.1, 0.01)).is_empty


def test_equal_kappas_give_an_unbounded_region():
    stance = stance_from([(-0.3, 0.0, 0.0, 0.5), (0.3, 0.1, 10.0, 0.5)])
    for kappa in (0.0, 0.1, -0.2):
        W = s2.WrenchBox((kappa, kappa), (-0.02, 0.03))
        for method in ("lp", "sweep", "hull"):
            R = s2.robust_region(stance, W, method=method)
            assert not R.is_empty and not R.is_bounded
            assert R.max_height() == math.inf and R.area == math.inf
            d = s2.Wrench.from_pq(kappa, 0.0).direction
            assert np.allclose(np.abs(R.rays @ d), 1.0)  # it extends along f_ext only
            # all vertex strips share one normal: R is the strip [max lo, min hi]
            n = R.strips[0].normal
            lo, hi = max(s.lo for s in R.strips), min(s.hi for s in R.strips)
            assert lo < hi
            mid = 0.5 * (lo + hi) * n
            for t in (-50.0, 0.0, 50.0):
                assert R.contains(mid + t * d)
                assert s2.is_robust(stance, mid + t * d, W)
            assert not s2.is_robust(stance, (hi + 1e-3) * n + 50 * d, W)
            # the same region whichever way it is computed, and at distance 0 from itself
            assert R.hausdorff(R) <= TOL
            narrowed = s2.ConvexPolygon.from_halfplanes([n, -n], [hi, -lo])
            assert R.hausdorff(narrowed) <= TOL and narrowed.hausdorff(R) <= TOL


# ------------------------------------------------------------------ general neighbourhoods


@settings(max_examples=80)
@given(upward_stances(min_k=2, max_k=6, up_lo=up_angle(-0.3), up_hi=up_angle(0.3)),
       st.lists(st.tuples(snapped(st.floats(-0.3, 0.3)), snapped(st.floats(-0.05, 0.05))),
                min_size=1, max_size=5))
def test_wrench_polygon_is_the_intersection_of_its_vertex_strips(stance, pq):
    W = s2.WrenchPolygon(pq)
    R = s2.robust_region(stance, W)
    manual = s2.ConvexPolygon.plane()
    for (p, q), strip in zip(pq, R.strips, strict=True):
        mine = s2.feasible_strip(stance, s2.Wrench.from_pq(p, q))
        assert strip.is_empty == mine.is_empty
        if not mine.is_empty:
            assert math.isclose(strip.lo, mine.lo, abs_tol=TOL)
            assert math.isclose(strip.hi, mine.hi, abs_tol=TOL)
        manual = manual.intersection(mine.polygon)
    assert_same_region(manual, R, "manual")
    assert_same_region(R, s2.robust_region(stance, W, method="sweep"), "sweep")
    x = region_points(R, np.random.default_rng(2)) if not R.is_empty else np.zeros((0, 2))
    if len(x):
        for p, q in pq:
            w = s2.Wrench.from_pq(p, q)
            inside = slack(R, x) < -1e-6 * max(1.0, float(np.abs(x).max()))
            assert np.all(s2.is_feasible(stance, x[inside & (np.abs(x).max(axis=1) < 1e3)], w))


def test_triangle_neighbourhood():
    stance = stance_from([(-0.4, 0.0, 15.0, 0.6), (0.1, 0.12, -10.0, 0.5), (0.45, -0.05, -25.0, 0.4)])
    tri = s2.WrenchPolygon([(-0.2, -0.02), (0.25, -0.01), (0.0, 0.04)])
    R = s2.robust_region(stance, tri)
    manual = s2.ConvexPolygon.plane()
    for p, q in tri.vertices:
        manual = manual.intersection(s2.feasible_strip(stance, s2.Wrench.from_pq(p, q)).polygon)
    assert not R.is_empty and R.is_bounded
    assert R.hausdorff(manual) <= TOL
    # a box given as a polygon and as a WrenchBox is the same neighbourhood
    box = s2.WrenchBox((-0.2, 0.25), (-0.02, 0.04))
    as_polygon = s2.robust_region(stance, s2.WrenchPolygon(box.vertices))
    assert s2.robust_region(stance, box).hausdorff(as_polygon) <= TOL
    # the triangle lies in the box, so its region contains the box's
    Rb = s2.robust_region(stance, box)
    assert np.all(R.contains(Rb.vertices))


def test_the_nominal_wrench_alone_gives_the_nominal_strip():
    stance = stance_from([(-0.4, 0.0, 15.0, 0.6), (0.45, -0.05, -25.0, 0.4)])
    R = s2.robust_region(stance, s2.WrenchPolygon([(0.0, 0.0)]))
    strip = s2.feasible_strip(stance)
    assert R.hausdorff(strip.polygon) <= TOL
    assert not R.is_bounded
    R0 = s2.robust_region(stance, s2.WrenchBox((0.0, 0.0), (0.0, 0.0)))
    assert R0.hausdorff(strip.polygon) <= TOL
