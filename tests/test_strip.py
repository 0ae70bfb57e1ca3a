"""Feasible equilibrium strips (Theorem 1): three methods, the oracle, and the strip's properties.

The LPs (``feasible_strip``), the closed-form pairwise hull (``hull_strip``, Prop. 2.1) and the
appendix's line sweep (``line_sweep``) are independent computations of the same strip; the oracle
(``is_feasible``) solves the equilibrium problem itself at a fixed centre of mass.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from strategies import (
    TOL,
    angles,
    assert_no_nan,
    assert_same_strip,
    close,
    general_stances,
    mus,
    stance_from,
    unit_from_tilt,
    upward_cases,
    upward_stances,
    wrenches,
    xs,
    ys,
)

import stance2d as s2
from stance2d.contact import cross, rotate

# Oracle margin: is_feasible solves with HiGHS' default feasibility tolerance (1e-7 on the
# normalised equations, i.e. 1e-7 m of torque offset), so points at least 1e-6 m from an edge
# are classified without ambiguity.
ORACLE_MARGIN = 1e-6


def strip_points(strip: s2.FeasibleStrip, rng: np.random.Generator, n: int = 6):
    """CoM points clearly inside and clearly outside ``strip`` (> ORACLE_MARGIN from its edges),
    spread along the strip direction."""
    inside, outside = [], []
    along = rng.uniform(-3.0, 3.0, size=n)

    def at(u, s):
        return u * strip.normal + s * strip.direction

    if strip.is_empty:
        outside = [at(u, s) for u, s in zip(rng.uniform(-5, 5, n), along, strict=True)]
        return np.zeros((0, 2)), np.array(outside)
    lo, hi = strip.lo, strip.hi
    # inside: keep away from both edges; an unbounded side is sampled out to 1e3 m
    a = lo if math.isfinite(lo) else (min(hi, 0.0) - 1e3 if math.isfinite(hi) else -1e3)
    b = hi if math.isfinite(hi) else (max(lo, 0.0) + 1e3 if math.isfinite(lo) else 1e3)
    if b - a > 4 * ORACLE_MARGIN * max(1.0, abs(a), abs(b)):
        m = 2 * ORACLE_MARGIN * max(1.0, abs(a), abs(b))
        for t, s in zip(rng.uniform(0.0, 1.0, n), along, strict=True):
            inside.append(at(a + m + t * (b - a - 2 * m), s))
        inside.append(at(a + 0.5 * (b - a), 0.0))
    if strip.is_line and strip.is_bounded:  # a line: its own points are feasible (LP tolerance)
        inside.append(at(lo, along[0]))
    for d, s in zip(10.0 ** rng.uniform(-5, 1, n), along, strict=True):
        if math.isfinite(lo):
            outside.append(at(lo - d * max(1.0, abs(lo)), s))
        if math.isfinite(hi):
            outside.append(at(hi + d * max(1.0, abs(hi)), s))
    return np.array(inside).reshape(-1, 2), np.array(outside).reshape(-1, 2)


# ------------------------------------------------------------------ three methods agree


@given(upward_stances())
def test_lp_hull_and_sweep_agree_under_gravity(stance):
    lp = s2.feasible_strip(stance)
    assert_same_strip(lp, s2.hull_strip(stance))
    assert_same_strip(lp, s2.line_sweep(stance))
    assert_same_strip(lp, s2.feasible_strip(stance, s2.Wrench.gravity(9.81 * 42.0)))
    assert lp.is_bounded or lp.is_empty  # upward cones: the force polytope is bounded


@given(upward_cases())
def test_lp_hull_and_sweep_agree_for_general_wrenches(case):
    stance, w = case
    lp = s2.feasible_strip(stance, w)
    assert_same_strip(lp, s2.hull_strip(stance, w))
    sw = s2.line_sweep(stance, w)
    assert_same_strip(lp, sw)
    assert sw.iterations >= 0
    if not sw.is_empty:  # (an empty result stops early and carries no per-edge counts)
        assert sw.iterations == sw.extra["iterations"]["left"] + sw.extra["iterations"]["right"]


@given(general_stances(), wrenches())
def test_lp_and_hull_agree_on_general_stances(stance, w):
    """Walls and ceilings: strips may be empty, bounded, half-planes or the whole plane."""
    lp = s2.feasible_strip(stance, w)
    hull = s2.hull_strip(stance, w)
    assert_same_strip(lp, hull)
    assert_no_nan(lp)
    assert_no_nan(hull)


# ------------------------------------------------------------------ the oracle


@settings(max_examples=100)
@given(st.one_of(general_stances(), upward_stances()), wrenches(), st.integers(0, 2**32 - 1))
def test_contains_agrees_with_the_oracle(stance, w, seed):
    strip = s2.feasible_strip(stance, w)
    inside, outside = strip_points(strip, np.random.default_rng(seed))
    if len(inside):
        assert np.all(strip.contains(inside))
        assert np.all(s2.is_feasible(stance, inside, w)), (strip.lo, strip.hi)
    assert not np.any(strip.contains(outside))
    assert not np.any(s2.is_feasible(stance, outside, w)), (strip.lo, strip.hi)


@settings(max_examples=100)
@given(st.one_of(general_stances(), upward_stances()), wrenches())
def test_balancing_forces_are_in_the_cones_and_balance(stance, w):
    strip = s2.feasible_strip(stance, w)
    assume(not strip.is_empty)
    u = next(v for v in (0.5 * (strip.lo + strip.hi), strip.lo + 1.0, strip.hi - 1.0, 0.0)
             if math.isfinite(v))
    x = u * strip.normal + 0.3 * strip.direction
    f = s2.balancing_forces(stance, x, w)
    assert f is not None and f.shape == (len(stance), 2)
    mag = float(np.linalg.norm(w.force))
    # HiGHS' default feasibility tolerance is 1e-7 on the equations normalised by |f_ext|;
    # 1e-6 |f_ext| (and 1e-6 |f_ext| m of torque per metre of lever) leaves a decade of margin
    scale = max(1.0, float(np.abs(f).max()) / mag)
    tol = 1e-6 * mag * scale
    # inside each cone: to the left of C_r and to the right of C_l
    assert np.all(cross(stance.right, f) >= -tol)
    assert np.all(cross(f, stance.left) >= -tol)
    assert np.allclose(f.sum(axis=0), -w.force, rtol=0.0, atol=tol)
    torque = float(np.sum(cross(stance.positions - x, f)))
    lever = max(1.0, float(np.abs(stance.positions - x).max()))
    assert torque == pytest.approx(-w.torque, abs=tol * lever)


@given(st.one_of(general_stances(), upward_stances()), wrenches())
def test_torque_interval_and_edges_are_consistent(stance, w):
    strip = s2.feasible_strip(stance, w)
    assert_no_nan(strip)
    if strip.is_empty:
        assert strip.lo == math.inf and strip.hi == -math.inf
        assert strip.edges() == [] and strip.polygon.is_empty
        assert not strip.is_line and not strip.is_bounded
        return
    f = w.force
    mag = float(np.linalg.norm(f))
    assert np.allclose(strip.direction, f / mag)
    assert np.allclose(strip.normal, [-strip.direction[1], strip.direction[0]])
    assert strip.lo <= strip.hi
    if not strip.is_bounded:
        assert not strip.is_line, (strip.lo, strip.hi)  # a half-plane or the plane is not a line
    # R = {x : tau_min <= tau(x) <= tau_max}, tau(x) = cross(x, f_ext) + tau_ext
    for u, tau in ((strip.lo, strip.tau_max), (strip.hi, strip.tau_min)):
        assert math.isinf(u) == math.isinf(tau)
        if math.isfinite(u):
            x = u * strip.normal + 0.7 * strip.direction
            assert float(cross(x, f)) + w.torque == pytest.approx(tau, abs=1e-9 * max(1.0, abs(tau)))
    assert len(strip.edges()) == int(math.isfinite(strip.lo)) + int(math.isfinite(strip.hi))
    for point, direction in strip.edges():
        assert strip.contains(point) and strip.contains(point + 5.0 * direction)
    # the polygon is the same set
    rng = np.random.default_rng(0)
    pts = rng.uniform(-3, 3, size=(200, 2))
    u = pts @ strip.normal
    clear = (np.abs(u - strip.lo) > 1e-9) & (np.abs(u - strip.hi) > 1e-9)
    assert np.array_equal(strip.polygon.contains(pts[clear], tol=0.0), strip.contains(pts[clear], tol=0.0))
    assert all(len(e) <= 2 for e in strip.edge_contacts)


# ------------------------------------------------------------------ invariances


@given(general_stances(), wrenches(), st.tuples(st.floats(-5, 5), st.floats(-5, 5)))
def test_translation_shifts_the_strip(stance, w, t):
    t = np.array(t)
    a = s2.feasible_strip(stance, w)
    moved = stance.transformed(0.0, t)
    for solve in (s2.feasible_strip, s2.hull_strip):
        b = solve(moved, w)
        assert_same_strip(a.shifted(float(a.normal @ t)), b, what="translated")


@given(general_stances(), wrenches(), st.floats(-math.pi, math.pi))
def test_rotating_stance_and_wrench_together_leaves_the_strip(stance, w, theta):
    a = s2.feasible_strip(stance, w)
    w2 = s2.Wrench(rotate(np.asarray(w.force), theta), w.torque)
    b = s2.feasible_strip(stance.transformed(theta), w2)
    assert a.is_empty == b.is_empty
    if not a.is_empty:
        assert np.allclose(b.normal, rotate(a.normal, theta), atol=1e-12)
        assert close(a.lo, b.lo) and close(a.hi, b.hi), (a.lo, b.lo, a.hi, b.hi)
    assert_same_strip(b, s2.hull_strip(stance.transformed(theta), w2))


@given(upward_cases())
def test_mirroring_the_stance_mirrors_the_strip(case):
    stance, w = case
    p, q = w.pq
    a = s2.feasible_strip(stance, w)
    # x -> -x maps the wrench (p, q) to (-p, -q) and the strip coordinate u to -u
    wm = s2.Wrench.from_pq(-p, -q)
    for solve in (s2.feasible_strip, s2.line_sweep):
        b = solve(stance.mirrored(), wm)
        assert a.is_empty == b.is_empty
        if not a.is_empty:
            assert close(a.lo, -b.hi) and close(a.hi, -b.lo), (a.lo, a.hi, b.lo, b.hi)


@given(general_stances(), wrenches(), st.floats(1e-3, 1e3))
def test_the_weight_does_not_matter(stance, w, c):
    a = s2.feasible_strip(stance, w)
    b = s2.feasible_strip(stance, s2.Wrench(c * np.asarray(w.force), c * w.torque))
    assert_same_strip(a, b, what=f"scaled by {c}")
    p, q = w.pq
    assert_same_strip(a, s2.feasible_strip(stance, s2.Wrench.from_pq(p, q, 1.0)), what="from_pq")


# ------------------------------------------------------------------ monotonicity


def contains_strip(big: s2.FeasibleStrip, small: s2.FeasibleStrip) -> bool:
    """``big`` contains ``small`` up to TOL (relative beyond 1 m), infinite edges included."""
    if small.is_empty:
        return True
    if big.is_empty:
        return False
    lo_ok = big.lo <= small.lo or close(big.lo, small.lo)
    hi_ok = big.hi >= small.hi or close(big.hi, small.hi)
    return lo_ok and hi_ok


@given(st.one_of(general_stances(), upward_stances()), wrenches(),
       st.lists(st.floats(0.0, 1.0), min_size=8, max_size=8))
def test_more_friction_never_shrinks_the_strip(stance, w, extra):
    mu = stance.mu + np.array(extra[:len(stance)])
    richer = s2.Stance.from_arrays(stance.positions, stance.normals, mu)
    small, big = s2.feasible_strip(stance, w), s2.feasible_strip(richer, w)
    assert contains_strip(big, small), ((small.lo, small.hi), (big.lo, big.hi))
    assert contains_strip(s2.hull_strip(richer, w), s2.hull_strip(stance, w))


@given(st.one_of(general_stances(max_k=7), upward_stances(max_k=7)), wrenches(), st.data())
def test_adding_a_contact_never_shrinks_the_strip(stance, w, data):
    k = len(stance)
    extra = data.draw(st.builds(s2.Contact, st.tuples(xs, ys),
                                angles(-180, 180).map(unit_from_tilt), mus()))
    at = data.draw(st.integers(0, k))
    contacts = list(stance)
    contacts.insert(at, extra)
    bigger = s2.Stance(contacts)
    assert contains_strip(s2.feasible_strip(bigger, w), s2.feasible_strip(stance, w))
    assert contains_strip(s2.hull_strip(bigger, w), s2.hull_strip(stance, w))


# ------------------------------------------------------------------ essential contacts (Cor. 2.2)


@given(upward_cases(min_k=1, max_k=8))
def test_essential_contacts_determine_the_strip(case):
    stance, w = case
    strip = s2.feasible_strip(stance, w)
    assume(not strip.is_empty)
    ess = s2.essential_contacts(stance, w)
    assert len(ess) <= 4
    assert list(ess) == sorted(set(ess)) and all(0 <= i < len(stance) for i in ess)
    assert set(ess) == set(strip.edge_contacts[0]) | set(strip.edge_contacts[1])
    reduced = s2.feasible_strip(stance.subset(ess), w)
    assert_same_strip(strip, reduced, what=f"essential {ess}")
    assert_same_strip(strip, s2.line_sweep(stance.subset(ess), w), what="essential, sweep")


@given(general_stances(), wrenches())
def test_essential_contacts_on_general_stances(stance, w):
    strip = s2.feasible_strip(stance, w)
    assume(not strip.is_empty and strip.is_bounded)
    ess = s2.essential_contacts(stance, w)
    assert 1 <= len(ess) <= 4
    assert_same_strip(strip, s2.feasible_strip(stance.subset(ess), w), what=f"essential {ess}")
    # each edge is realised by its own (at most two) contacts
    for u, contacts in zip((strip.lo, strip.hi), strip.edge_contacts, strict=True):
        assert 1 <= len(contacts) <= 2
        edge = s2.feasible_strip(stance.subset(contacts), w)
        assert edge.contains(u * strip.normal, tol=TOL * max(1.0, abs(u)))


# ------------------------------------------------------------------ special stances


@given(general_stances(min_k=1, max_k=1), wrenches())
def test_one_contact_gives_a_line_through_it_or_nothing(stance, w):
    up = -w.direction
    c = stance[0]
    gap = math.atan2(float(cross(c.normal, up)), float(c.normal @ up))
    margin = abs(gap) - math.atan(c.mu)
    assume(abs(margin) > 1e-6)  # not on a cone edge (each method's own tolerance decides there)
    strips = [s2.feasible_strip(stance, w), s2.hull_strip(stance, w)]
    for strip in strips:
        assert_no_nan(strip)
        if margin < 0:  # -f_ext inside the cone
            assert strip.is_line and strip.is_bounded
            u = float(c.position @ strip.normal) + w.torque / np.linalg.norm(w.force)
            assert close(strip.lo, u) and close(strip.hi, u)
            assert strip.contains(c.position + w.torque / np.linalg.norm(w.force) * strip.normal + 3 * up)
        else:
            assert strip.is_empty
    if margin < 0 and abs(gap) + math.atan(c.mu) < math.radians(89):  # an upward cone
        assert_same_strip(strips[0], s2.line_sweep(stance, w))


@given(st.lists(st.tuples(xs.map(lambda x: 2 * x), angles(-60, 60), mus(0.4)), min_size=2, max_size=6),
       angles(-30, 30), ys, wrenches(-0.2, 0.2))
def test_collinear_contacts(rows, slope_deg, y0, w):
    """Contacts on one straight (sloped) line, cones within 85 deg of up: methods and oracle agree."""
    d = np.array([math.cos(math.radians(slope_deg)), math.sin(math.radians(slope_deg))])
    contacts = []
    for t, tilt, mu in rows:  # 60 + atan(0.4) + atan(0.2) < 85 deg: upward for the sweep
        contacts.append(s2.Contact(np.array([0.0, y0]) + t * d, unit_from_tilt(tilt), mu))
    stance = s2.Stance(contacts)
    lp = s2.feasible_strip(stance, w)
    assert_same_strip(lp, s2.hull_strip(stance, w))
    assert_same_strip(lp, s2.line_sweep(stance, w))
    inside, outside = strip_points(lp, np.random.default_rng(7), n=3)
    if len(inside):
        assert np.all(s2.is_feasible(stance, inside, w))
    assert not np.any(s2.is_feasible(stance, outside, w))


@given(st.lists(st.tuples(xs, ys), min_size=1, max_size=8))
def test_frictionless_contacts_with_vertical_normals_give_the_support_interval(pos):
    stance = s2.Stance([s2.Contact(p, (0.0, 1.0), 0.0) for p in pos])
    x = np.array([p[0] for p in pos])
    for strip in (s2.feasible_strip(stance), s2.hull_strip(stance), s2.line_sweep(stance)):
        assert not strip.is_empty
        lo, hi = strip.x_interval()
        assert close(lo, float(x.min())) and close(hi, float(x.max())), (strip.method, lo, hi)
        assert strip.is_line == (x.min() == x.max())


def test_frictionless_flat_ground_two_feet():
    stance = stance_from([(-0.3, 0.0, 0.0, 0.0), (0.5, 0.0, 0.0, 0.0)])
    strip = s2.feasible_strip(stance)
    assert strip.x_interval() == pytest.approx((-0.3, 0.5), abs=1e-12)
    assert s2.is_feasible(stance, [0.49, 10.0]) and not s2.is_feasible(stance, [0.51, 10.0])


def test_wedged_between_walls_is_unbounded_both_ways():
    # frictional walls facing each other at different heights: squeezing resists any torque
    stance = stance_from([(-1.0, 0.0, 90.0, 0.5), (1.0, 0.3, -90.0, 0.5)])
    for strip in (s2.feasible_strip(stance), s2.hull_strip(stance)):
        assert not strip.is_empty and strip.lo == -math.inf and strip.hi == math.inf
        assert_no_nan(strip)
        assert not strip.is_bounded and strip.edges() == []
        assert not strip.is_line  # the whole plane
        assert strip.width == math.inf
        assert strip.edge_contacts == ((), ())
        assert strip.contains([[1e6, 3.0], [-1e6, -2.0]]).all()
        assert strip.polygon.area == math.inf and strip.polygon.dimension == 2
    far = np.array([[1e3, 0.0], [-1e3, 5.0], [50.0, -40.0], [-250.0, 100.0]])
    assert np.all(s2.is_feasible(stance, far))
    with pytest.raises(s2.NotUpwardError):
        s2.line_sweep(stance)


def test_frictionless_walls_and_floor_give_a_half_plane():
    # a floor contact holds the weight, frictionless walls at heights 0 and 0.3 squeeze with
    # torque 0.3 s >= 0 only: the contact torque T ranges over [0, inf), one edge is infinite
    stance = stance_from([(-1.0, 0.0, 90.0, 0.0), (1.0, 0.3, -90.0, 0.0), (0.2, -0.5, 0.0, 0.0)])
    lp, hull = s2.feasible_strip(stance), s2.hull_strip(stance)
    assert_same_strip(lp, hull)
    assert math.isfinite(lp.lo) != math.isfinite(lp.hi)
    u = lp.lo if math.isfinite(lp.lo) else lp.hi
    assert close(u, 0.2)  # the finite edge passes through the floor contact (s = 0)
    inf_side = 1.0 if math.isinf(lp.hi) else -1.0
    assert s2.is_feasible(stance, [0.2 + inf_side * 1e3, 7.0])
    assert s2.is_feasible(stance, [0.2 + inf_side * 1e-3, -3.0])
    assert not s2.is_feasible(stance, [0.2 - inf_side * 1e-3, 0.0])
    assert not lp.contains([0.2 - inf_side * 1e-3, 0.0])
    assert not lp.is_line and not hull.is_line and lp.width == math.inf
    assert lp.polygon.area == math.inf and not lp.polygon.is_bounded


@given(st.lists(st.tuples(xs, ys), min_size=1, max_size=8), st.floats(5.0, 80.0), st.data())
def test_cones_all_tilted_one_way_cannot_hold_the_weight(pos, tilt, data):
    """Every cone strictly right of the vertical (tilt > atan(mu)): no balance anywhere."""
    sign = data.draw(st.sampled_from([-1.0, 1.0]))
    mu = data.draw(st.one_of(st.just(0.0), st.floats(0.0, math.tan(math.radians(tilt - 1.0)))))
    stance = s2.Stance([s2.Contact(p, unit_from_tilt(sign * tilt), mu) for p in pos])
    strips = [s2.feasible_strip(stance), s2.hull_strip(stance)]
    if tilt + math.degrees(math.atan(mu)) < 89.0:  # upward cones: the sweep applies too
        strips.append(s2.line_sweep(stance))
    for strip in strips:
        assert strip.is_empty, strip.method
        assert_no_nan(strip)
        assert strip.x_interval() == (math.inf, -math.inf)
        assert not strip.contains([0.0, 0.0])
    pts = np.random.default_rng(3).uniform(-2, 2, size=(5, 2))
    assert not np.any(s2.is_feasible(stance, pts))
    assert s2.essential_contacts(stance) == ()


def test_x_interval():
    stance = stance_from([(-0.4, 0.1, 10.0, 0.3), (0.6, -0.2, -20.0, 0.5), (0.1, 0.0, 0.0, 0.2)])
    down = s2.feasible_strip(stance)
    assert down.x_interval() == (down.lo, down.hi)
    heavy = s2.feasible_strip(stance, s2.Wrench((0.0, -50.0), 5.0))  # torque shifts by 0.1 m
    assert heavy.x_interval() == pytest.approx((down.lo + 0.1, down.hi + 0.1), abs=1e-12)
    # an upward pull: normal (-1, 0), so x_interval flips the signs of (lo, hi)
    up = s2.feasible_strip(stance_from([(-0.4, 0.1, 170.0, 0.3), (0.6, -0.2, 200.0, 0.5)]),
                           s2.Wrench((0.0, 2.0), 0.0))
    assert not up.is_empty  # both cones contain straight down
    lo, hi = up.x_interval()
    assert up.normal @ [1.0, 0.0] == -1.0 and (lo, hi) == (-up.hi, -up.lo)
    assert lo < hi
    assert up.contains([[lo + 1e-6, 0.0], [hi - 1e-6, 1.0]]).all()
    assert not up.contains([[lo - 1e-6, 0.0], [hi + 1e-6, 0.0]]).any()
    hanging = stance_from([(-0.4, 0.1, 170.0, 0.3), (0.6, -0.2, 200.0, 0.5)])
    assert s2.is_feasible(hanging, [0.5 * (lo + hi), 0.0], s2.Wrench((0.0, 2.0), 0.0))
    assert not s2.is_feasible(hanging, [hi + 1e-3, 0.0], s2.Wrench((0.0, 2.0), 0.0))
    with pytest.raises(s2.StanceError, match="not vertical"):
        s2.feasible_strip(stance, s2.Wrench.from_pq(0.1, 0.0)).x_interval()


@pytest.mark.parametrize("bad", [0, 2, 4])
def test_sweep_names_the_contact_that_is_not_upward(bad):
    rows = [(-0.4, 0.0, 10.0, 0.3), (0.0, 0.1, -5.0, 0.2), (0.3, 0.0, 0.0, 0.1), (0.5, 0.2, 20.0, 0.4),
            (0.8, 0.0, 0.0, 0.0)]
    rows[bad] = (rows[bad][0], rows[bad][1], 60.0, 1.0)  # edge at 60 + 45 = 105 deg from up
    stance = stance_from(rows)
    with pytest.raises(s2.NotUpwardError, match=f"contact {bad}") as err:
        s2.line_sweep(stance)
    assert err.value.contact == bad
    assert isinstance(err.value, s2.StanceError)
    s2.feasible_strip(stance)  # the LP handles it


def test_sweep_refuses_a_horizontal_cone_edge_but_not_a_nearly_horizontal_one():
    stance = stance_from([(-0.4, 0.0, 0.0, 0.3), (0.4, 0.0, 45.0, 1.0)])  # edge exactly at 90 deg
    with pytest.raises(s2.NotUpwardError) as err:
        s2.line_sweep(stance)
    assert err.value.contact == 1
    ok = stance_from([(-0.4, 0.0, 0.0, 0.3), (0.4, 0.0, 44.0, 1.0)])
    assert_same_strip(s2.feasible_strip(ok), s2.line_sweep(ok))
    # relative to a tilted wrench the same cone may stop being upward
    with pytest.raises(s2.NotUpwardError):
        s2.line_sweep(ok, s2.Wrench.from_pq(-0.1, 0.0))


def test_paper_example_1_two_contacts_strip_spanned_by_cone_intersection():
    # two contacts on a v-shaped terrain whose cones meet above them: R = the vertical strip
    # spanned by C1 ∩ C2 (clipped to Π), computed here by the LP, sweep and hull alike
    stance = stance_from([(-0.5, 0.0, 30.0, 0.3), (0.5, 0.0, -30.0, 0.3)])
    strips = [f(stance) for f in (s2.feasible_strip, s2.hull_strip, s2.line_sweep)]
    for s in strips[1:]:
        assert_same_strip(strips[0], s)
    assert strips[0].is_bounded and strips[0].width > 0
    assert strips[0].lo >= -0.5 - TOL and strips[0].hi <= 0.5 + TOL


@pytest.mark.parametrize("theta", [0.0, 1e-10, 5e-10, 1e-9, 1e-6, 0.3, -1.2])
def test_rotated_frictionless_level_feet(theta):
    """Two frictionless feet on level ground, the whole scene (gravity included) rotated by
    theta: the strip is [-0.3, 0.4] in the rotated frame for every theta."""
    base = stance_from([(-0.3, 0.0, 0.0, 0.0), (0.4, 0.1, 0.0, 0.0)])
    stance = base.transformed(theta)
    w = s2.Wrench(rotate(np.array([0.0, -1.0]), theta), 0.0)
    mid = 0.05 * rotate(np.array([1.0, 0.0]), theta)
    assert s2.is_feasible(stance, mid, w)
    hull = s2.hull_strip(stance, w)
    assert close(hull.lo, -0.3) and close(hull.hi, 0.4)
    assert_same_strip(hull, s2.feasible_strip(stance, w), what=f"theta={theta}")
