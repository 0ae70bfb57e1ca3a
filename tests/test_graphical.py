"""The graphical five-strip construction (Lemmas 3.1, 3.2) and the pairwise hull (Prop. 2.1)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from strategies import (
    TOL,
    angles,
    assert_same_strip,
    close,
    general_stances,
    mus,
    stance_from,
    unit_from_tilt,
    up_angle,
    upward_cases,
    upward_stances,
    wrenches,
    xs,
    ys,
)

import stance2d as s2


def graphical(stance, w, i=0, j=1):
    return s2.pairwise_strip(stance, i, j, w, method="graphical")


def assert_matches_lp(stance, w, i=0, j=1):
    g = graphical(stance, w, i, j)
    lp = s2.feasible_strip(stance.subset([i, j]), w)
    assert_same_strip(lp, g.strip, what=f"pair ({i}, {j})")
    for method in ("lp", "hull"):
        assert_same_strip(lp, s2.pairwise_strip(stance, i, j, w, method=method).strip, what=method)
    return g


@given(upward_cases(min_k=2, max_k=2))
def test_graphical_matches_lp_for_two_upward_contacts(case):
    stance, w = case
    g = assert_matches_lp(stance, w)
    assert g.contacts == (0, 1) and g.method == "graphical"
    # Π is the strip between the contacts, moved by the torque offset
    u = stance.positions @ g.strip.normal + w.torque / np.linalg.norm(w.force)
    assert g.parts["Pi"] == pytest.approx((u.min(), u.max()), abs=1e-12)
    assert close(g.shift, w.torque / float(np.linalg.norm(w.force)))


@given(upward_cases(min_k=3, max_k=8), st.data())
def test_graphical_matches_lp_for_any_pair_of_a_stance(case, data):
    stance, w = case
    i, j = data.draw(st.lists(st.integers(0, len(stance) - 1), min_size=2, max_size=2, unique=True))
    assert_matches_lp(stance, w, i, j)


@st.composite
def two_contacts(draw, mu=None, level=False, vertical=False, coincident=False):
    w = draw(wrenches())
    a = up_angle(w.pq[0])
    reach = 90.0 - 5.0
    contacts = []
    for k in range(2):
        tilt = 0.0 if vertical else draw(angles(max(-75.0, a - reach), min(75.0, a + reach)))
        g_max = max(0.0, min(a + reach - tilt, tilt - a + reach))
        m = draw(mus(math.tan(math.radians(g_max)) * (1 - 1e-9))) if mu is None else mu
        if k == 1 and coincident:
            pos = contacts[0].position
        elif k == 1 and level:
            pos = (draw(xs), float(contacts[0].position[1]))
        else:
            pos = (draw(xs), draw(ys))
        contacts.append(s2.Contact(pos, unit_from_tilt(tilt), m))
    return s2.Stance(contacts), w


@given(two_contacts(mu=0.0))
def test_graphical_frictionless(case):
    assert_matches_lp(*case)


@given(two_contacts(level=True))
def test_graphical_contacts_at_equal_height(case):
    assert_matches_lp(*case)


@given(two_contacts(vertical=True))
def test_graphical_vertical_normals(case):
    """Vertical normals: under gravity the force lines are parallel and meet at infinity."""
    stance, w = case
    g = assert_matches_lp(stance, w)
    distinct = np.any(stance.positions[0] != stance.positions[1])
    if w.pq[0] == 0.0 and distinct:
        assert g.at_infinity
        assert g.parts["S++"] == (-math.inf, math.inf) and g.parts["S--"] == (-math.inf, math.inf)
        # without friction couples (frictionless, or both feet level) R = Π exactly
        if np.all(stance.mu == 0) or stance.positions[0, 1] == stance.positions[1, 1]:
            u = stance.positions[:, 0] + w.torque / np.linalg.norm(w.force)
            assert close(g.strip.lo, u.min()) and close(g.strip.hi, u.max())


def test_graphical_friction_couple_of_stacked_feet():
    # vertical normals, mu = 1, feet 1 mm apart on one vertical line: opposite friction forces
    # h, -h (|h| <= 1/2 for a unit weight) give a couple 1e-3 h, so R = [-5e-4, 5e-4]
    stance = stance_from([(0.0, 0.0, 0.0, 1.0), (0.0, 0.001, 0.0, 1.0)])
    g = assert_matches_lp(stance, None)
    assert close(g.strip.lo, -5e-4) and close(g.strip.hi, 5e-4)


@given(two_contacts(coincident=True))
def test_graphical_coincident_contacts(case):
    stance, w = case
    g = assert_matches_lp(stance, w)
    # one point of application: a line through it, or nothing
    assert g.strip.is_empty or g.strip.is_line


def test_graphical_keeps_the_line_of_a_single_supporting_contact():
    # a frictionless foot at the origin holds the weight alone (R = the line x = 0); the second,
    # frictionless contact at (1, 2) pushes along 30 deg and cannot help. Its line, traced
    # backwards, crosses the first foot's force line above the foot: C1 ∩ C2^- is the point
    # (0, 2 - sqrt(3)), so S+- = {0}, a point on the boundary of Π = [0, 1].
    stance = stance_from([(0.0, 0.0, 0.0, 0.0), (1.0, 2.0, 30.0, 0.0)])
    assert s2.is_feasible(stance, [0.0, 0.5]) and not s2.is_feasible(stance, [1e-3, 0.5])
    lp = s2.feasible_strip(stance)
    assert lp.is_line and close(lp.lo, 0.0)
    assert_same_strip(lp, s2.line_sweep(stance))
    assert_same_strip(lp, s2.hull_strip(stance))
    assert_same_strip(lp, graphical(stance, None).strip)


def test_graphical_frictionless_level_feet_under_gravity():
    stance = stance_from([(-0.3, 0.0, 0.0, 0.0), (0.5, 0.0, 0.0, 0.0)])
    g = assert_matches_lp(stance, None)
    assert g.at_infinity
    assert g.strip.x_interval() == pytest.approx((-0.3, 0.5), abs=1e-15)
    # a tilted wrench cannot be held by frictionless level feet
    assert graphical(stance, s2.Wrench.from_pq(0.1, 0.0)).strip.is_empty


# ------------------------------------------------------------------ Example 2


@given(angles(-40.0, 40.0), st.data())
def test_paper_example_2_contacts_on_a_common_segment(slope, data):
    """Two contacts on one straight terrain segment whose cones contain the vertical:
    S++ = S-- = R^2, S+- = S-+ = empty and R(w0) = Π."""
    gamma_min = abs(slope) + 1.0  # cone half-angle beyond the slope: the vertical is inside
    mu = data.draw(st.floats(math.tan(math.radians(gamma_min)), 1.2)) if gamma_min < 50.0 else 1.2
    assume(math.degrees(math.atan(mu)) + abs(slope) < 89.0)  # still upward for the lemma
    t = data.draw(st.lists(xs, min_size=2, max_size=2, unique=True))
    base = np.array([data.draw(xs), data.draw(ys)])
    d = np.array([math.cos(math.radians(slope)), math.sin(math.radians(slope))])
    normal = (-d[1], d[0])  # perpendicular to the segment, pointing up
    stance = s2.Stance([s2.Contact(base + s * d, normal, mu) for s in t])
    g = graphical(stance, None)
    assert g.at_infinity
    assert g.parts["S+-"] is None and g.parts["S-+"] is None
    assert g.parts["S++"] == (-math.inf, math.inf) and g.parts["S--"] == (-math.inf, math.inf)
    x = stance.positions[:, 0]
    assert g.parts["Pi"] == pytest.approx((x.min(), x.max()), abs=1e-12)
    assert close(g.strip.lo, x.min()) and close(g.strip.hi, x.max())
    assert_same_strip(s2.feasible_strip(stance), g.strip)
    # the cone intersections of the opposite-sign pairs are empty polygons
    assert g.polygons["S+-"].is_empty and g.polygons["S-+"].is_empty


# ------------------------------------------------------------------ the parts mean what they say


def sample_polygon(poly: s2.ConvexPolygon, rng: np.random.Generator, n: int = 8) -> np.ndarray:
    """Points of a (possibly unbounded) convex polygon: vertices, mixtures, points along rays."""
    if poly.is_empty:
        return np.zeros((0, 2))
    v = poly.vertices if len(poly.vertices) else poly.anchors[:1]
    pts = [v]
    wts = rng.dirichlet(np.ones(len(v)), size=n)
    base = wts @ v
    pts.append(base)
    if len(poly.rays):
        r = poly.rays[rng.integers(0, len(poly.rays), size=n)]
        pts.append(base + rng.uniform(0.0, 3.0, size=(n, 1)) * r)
    out = np.vstack(pts)
    # a vertex 1e4 m away (nearly parallel cone edges) carries rounding of ~1e-12 m itself
    return out[poly.contains(out, tol=1e-12 * max(1.0, float(np.abs(out).max())))]


@given(upward_cases(min_k=2, max_k=2), st.integers(0, 2**32 - 1))
def test_points_of_the_five_strips_balance_as_lemma_3_2_says(case, seed):
    """A concurrency point z in C1∩C2 (or C1^-∩C2^-) above Π, or in C1∩C2^- (or C1^-∩C2)
    outside Π, puts the CoM at z (plus the torque offset) in equilibrium: checked by the oracle."""
    stance, w = case
    assume(np.linalg.norm(stance.positions[0] - stance.positions[1]) > 1e-3)
    g = graphical(stance, w)
    rng = np.random.default_rng(seed)
    n = g.strip.normal
    lo, hi = g.parts["Pi"]
    checked = 0
    for name, inside_pi in (("S++", True), ("S--", True), ("S+-", False), ("S-+", False)):
        z = sample_polygon(g.polygons[name], rng)
        if len(z) == 0:
            assert g.parts[name] is None or g.at_infinity
            continue
        x = z + g.shift * n
        u = x @ n
        keep = (u > lo + 1e-6) & (u < hi - 1e-6) if inside_pi else (u < lo - 1e-6) | (u > hi + 1e-6)
        # away from the apexes, where the force directions are undefined
        keep &= np.min(np.linalg.norm(z[:, None] - stance.positions[None], axis=2), axis=1) > 1e-6
        keep &= np.abs(x).max(axis=1) < 1e4
        assert np.all(g.strip.contains(x[keep], tol=1e-9)), name
        assert np.all(s2.is_feasible(stance, x[keep], w)), name
        checked += int(np.count_nonzero(keep))
    # Lemma 3.2: a non-empty strip is the union of these parts, so one of them had points to check
    # (unless the strip is no wider than the margins the points keep from its edges)
    if not g.strip.is_empty and not g.at_infinity and g.strip.hi - g.strip.lo > 1e-4:
        assert checked > 0, "no point of the five strips was checked"
    elif g.strip.is_empty:
        assert checked == 0  # an empty strip has no parts


# ------------------------------------------------------------------ Prop. 2.1


def hull_of_pairs(stance, w, method):
    los, his, any_nonempty = [], [], False
    k = len(stance)
    for i, j in itertools.combinations(range(k), 2):
        s = s2.pairwise_strip(stance, i, j, w, method=method).strip
        if not s.is_empty:
            any_nonempty = True
            los.append(s.lo)
            his.append(s.hi)
    return any_nonempty, (min(los) if los else math.inf), (max(his) if his else -math.inf)


@given(upward_cases(min_k=2, max_k=8))
def test_prop_2_1_strip_is_the_hull_of_graphical_pairwise_strips(case):
    stance, w = case
    strip = s2.feasible_strip(stance, w)
    nonempty, lo, hi = hull_of_pairs(stance, w, "graphical")
    assert nonempty == (not strip.is_empty)
    if nonempty:
        assert close(strip.lo, lo) and close(strip.hi, hi), ((strip.lo, strip.hi), (lo, hi))


@given(general_stances(min_k=2, max_k=6), wrenches())
def test_prop_2_1_strip_is_the_hull_of_lp_pairwise_strips(stance, w):
    """Prop. 2.1 assumes a bounded force polytope; an infinite edge may need three contacts
    (three frictionless walls squeezing), so only finite edges are compared."""
    strip = s2.feasible_strip(stance, w)
    nonempty, lo, hi = hull_of_pairs(stance, w, "lp")
    assert nonempty == (not strip.is_empty)
    if nonempty:
        assert lo >= strip.lo - TOL * max(1.0, abs(lo)) and hi <= strip.hi + TOL * max(1.0, abs(hi))
        if math.isfinite(strip.lo):
            assert close(strip.lo, lo), (strip.lo, lo)
        if math.isfinite(strip.hi):
            assert close(strip.hi, hi), (strip.hi, hi)


def test_three_frictionless_contacts_squeeze_beyond_every_pair():
    # normals 120 deg apart sum to zero and their lines of action are not concurrent: the
    # internal forces (1, 1, 1) carry a torque, so the 3-contact strip is a half-plane while
    # each pair holds the body only on the floor contact's line (or not at all)
    stance = s2.Stance([s2.Contact((0.0, -0.5), (0.0, 1.0), 0.0),
                        s2.Contact((0.6, 0.3), unit_from_tilt(-120.0), 0.0),
                        s2.Contact((-0.5, 0.4), unit_from_tilt(120.0), 0.0)])
    strip = s2.feasible_strip(stance)
    assert_same_strip(strip, s2.hull_strip(stance))
    assert strip.lo == -math.inf and close(strip.hi, 0.0)  # internal torque -0.136 N m per N
    nonempty, lo, hi = hull_of_pairs(stance, None, "lp")
    assert nonempty and close(lo, 0.0) and close(hi, 0.0)
    assert np.all(s2.is_feasible(stance, [[-100.0, 0.0], [-1e3, 3.0], [-1e-3, 0.0]]))
    assert not s2.is_feasible(stance, [1e-3, 0.0])


# ------------------------------------------------------------------ errors


def test_graphical_needs_upward_cones_and_names_the_contact():
    stance = stance_from([(-0.4, 0.0, 0.0, 0.3), (0.0, 0.0, 10.0, 0.2), (0.4, 0.0, 80.0, 0.5)])
    with pytest.raises(s2.NotUpwardError, match="contact 2") as err:
        s2.pairwise_strip(stance, 0, 2)
    assert err.value.contact == 2
    with pytest.raises(s2.NotUpwardError) as err:
        s2.pairwise_strip(stance, 2, 1)
    assert err.value.contact == 2
    # the other methods handle it
    assert_same_strip(s2.pairwise_strip(stance, 0, 2, method="lp").strip,
                      s2.pairwise_strip(stance, 0, 2, method="hull").strip)
    # relative to a tilted wrench, an upward cone can stop being upward
    with pytest.raises(s2.NotUpwardError) as err:
        s2.pairwise_strip(stance, 0, 1, s2.Wrench.from_pq(-5.0, 0.0))
    assert err.value.contact in (0, 1)


def test_graphical_rejects_a_single_contact_pair():
    stance = stance_from([(-0.4, 0.0, 0.0, 0.3), (0.4, 0.0, 0.0, 0.3)])
    with pytest.raises(s2.StanceError, match="i != j"):
        s2.pairwise_strip(stance, 1, 1)
    # the LP and the hull accept i == j: the strip of one contact
    for method in ("lp", "hull"):
        s = s2.pairwise_strip(stance, 1, 1, method=method).strip
        assert s.is_line and close(s.lo, 0.4)
    with pytest.raises(s2.StanceError, match="unknown method"):
        s2.pairwise_strip(stance, 0, 1, method="sweep")


@given(upward_stances(min_k=2, max_k=2))
def test_graphical_is_symmetric_in_the_pair(stance):
    a, b = graphical(stance, None, 0, 1), graphical(stance, None, 1, 0)
    assert_same_strip(a.strip, b.strip)
    if a.parts.get("S+-") is not None or b.parts.get("S-+") is not None:
        assert a.parts["S+-"] == pytest.approx(b.parts["S-+"])
