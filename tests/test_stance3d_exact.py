"""3D cross-sections with exact Coulomb cones (``friction="exact"``): bracketing by the
polyhedral cones, the 1/N^2 convergence of the inscribed ones, an independent SOCP oracle,
invariances and monotonicity, degenerate stances, contact modes, balancing forces, errors.

An exact section is known only between its certified ``inner`` and ``outer`` polygons, so every
comparison picks its slack by which side is certified: ``inner ⊆ true`` and ``true ⊆ outer`` hold
exactly (up to rounding, ``TOL`` = 1e-9 m relative beyond 1 m), so containments of the form
``(subset of true) ⊆ outer`` and ``inner ⊆ (superset of true)`` need rounding only, while
statements about the true set itself (Hausdorff distances, a region *equal* to something) need
``hausdorff_bound`` (or the sum of two bounds when two exact sections are compared).
The polyhedral sections (``edges=N``) are LP-exact (certified to 1e-9 m, see strategies3d).
"""

from __future__ import annotations

import math
import signal

import numpy as np
import pytest
from hypothesis import Phase, assume, given, note, settings
from hypothesis import strategies as st
from strategies3d import (
    TOL,
    any_stances,
    contacts3d,
    inside_points,
    outside_points,
    scale_of,
    stances3d,
    unit_normal,
    upright_stances,
    wrenches3,
)
from strategies_exact import (
    EXACT_TOL,
    ORACLE_TOL,
    SocpDistance,
    around,
    assert_exact_well_formed,
    assert_polygon_sound,
    assert_subset,
    clipped,
    code,
    diameter_bounds,
    dist_to_convex,
    excess,
    flat_upright_stances,
    hausdorff,
    points_of,
    random_stance,
    vertical_margin,
    window_of,
)

import stance3d as s3
from stance2d import ConvexPolygon, StanceError

# No shrinking: an exact section costs up to ~1 s on hard stances and shrinking one failure ran
# for over five minutes; each test note()s a copy-paste reproducer of its example instead.
NO_SHRINK = (Phase.explicit, Phase.reuse, Phase.generate)


def exact(stance, tol=EXACT_TOL, **kw):
    return s3.cross_section(stance, friction="exact", tol=tol, **kw)


def poly(stance, edges, cone="inscribed", **kw):
    return s3.cross_section(stance, edges=edges, cone=cone, **kw)


def with_mu(stance, mu):
    return s3.Stance.from_arrays(stance.positions, stance.normals, mu)


def assert_bounded_converged(E, what=""):
    """A bounded non-empty section of a few contacts reaches its tolerance."""
    if E.status in ("point", "segment", "polygon"):
        assert E.converged, (what, E.status, E.hausdorff_bound, E.stats)


# ------------------------------------------------------------------ 1. bracketing

BRACKET_EDGES = (4, 8, 16, 32)


@settings(max_examples=50, phases=NO_SHRINK)
@given(stances3d(min_k=3, max_k=8))
def test_polyhedral_cones_bracket_the_exact_section(stance):
    """inscribed(N) ⊆ true ⊆ outer and inner ⊆ true ⊆ circumscribed(N) for every N: the
    containments need rounding only (each side is certified); statuses agree one way."""
    note(code(stance))
    E = exact(stance)
    assert_exact_well_formed(E, stance, "exact")
    assert_bounded_converged(E)
    W = window_of(E, stance)
    for N in BRACKET_EDGES:
        I, C = poly(stance, N), poly(stance, N, "circumscribed")
        what = f"N={N}: inscribed {I.status}, exact {E.status}, circumscribed {C.status}"
        if C.is_empty:
            assert E.is_empty, what
        if not I.is_empty:
            assert not E.is_empty, what
        if not I.is_bounded:
            assert E.status == "unbounded", what
        if E.status == "unbounded":
            assert not C.is_bounded, what
        if I.dimension == 2 and E.status != "unbounded":
            # an outer set with more area than a strip 2 tol wide along its diameter is a polygon
            diameter = diameter_bounds(points_of(E.outer))[1]
            if I.area > 4 * E.tol * diameter:
                assert E.status == "polygon", (what, I.area, diameter)
        if E.is_empty:
            continue
        assert_subset(clipped(I, W), E.outer, f"{what}: inscribed in outer")
        assert_subset(E.inner, clipped(C, around(E, stance)), f"{what}: inner in circumscribed")
        # the true section contains inscribed(N): so inner is within the bound of it
        assert_subset(clipped(I, W), E.inner, f"{what}: inscribed near inner", slack=E.hausdorff_bound)


@settings(max_examples=30, phases=NO_SHRINK)
@given(stances3d(min_k=3, max_k=6))
def test_exact_cones_of_scaled_friction_bracket_the_polyhedral_sections(stance):
    """The inscribed N-gon contains the exact cone of mu cos(pi/N) (its inscribed circle) and
    the circumscribed N-gon lies in the exact cone of mu / cos(pi/N) (its circumscribed circle),
    so exact(mu cos) ⊆ inscribed(N) ⊆ exact(mu) ⊆ circumscribed(N) ⊆ exact(mu / cos)."""
    note(code(stance))
    for N in (4, 8):
        c = math.cos(math.pi / N)
        lo, hi = exact(with_mu(stance, stance.mu * c)), exact(with_mu(stance, stance.mu / c))
        I, C = poly(stance, N), poly(stance, N, "circumscribed")
        if not lo.is_empty:
            assert not I.is_empty, N
            assert_subset(lo.inner, clipped(I, around(lo, stance)), f"N={N}: exact(mu cos) in inscribed")
        if not C.is_empty:
            assert not hi.is_empty, N
            W = window_of(hi, stance)
            assert_subset(clipped(C, W), hi.outer, f"N={N}: circumscribed in exact(mu/cos)")


# ------------------------------------------------------------------ 2. 1/N^2


CONVERGENCE_EDGES = np.array([8, 11, 16, 23, 32, 45, 64, 90, 128])


def _convergence_stances(count=6, tol=1e-7):
    """The first ``count`` seeds of ``random_stance`` whose exact section is a polygon that the
    inscribed 128-gon misses by at least 100 times its certified bound (flat-ground-like
    stances, whose section is the support polygon for every N, are skipped: no error to fit)."""
    out, seed = [], 0
    while len(out) < count:
        stance = random_stance(seed)
        seed += 1
        E = exact(stance, tol=tol)
        if E.status != "polygon" or not E.converged:
            continue
        if hausdorff(poly(stance, 128), E.inner) < 100 * E.hausdorff_bound:
            continue
        out.append((stance, E))
        assert seed < 40, "too few stances with a visible linearisation error"
    return out


def test_inscribed_sections_converge_like_inverse_square():
    """The regular N-gon inscribed in a circle of radius r misses it by r (1 - cos(pi/N)) ~
    r pi^2 / (2 N^2); by the sandwich exact(mu cos(pi/N)) ⊆ inscribed(N) ⊆ exact(mu) (test
    above) the section error is of that order wherever the section moves Lipschitz-continuously
    with mu (regular stances like these), and a sliding arc of the boundary sees the full gap
    once N is large, so d_H(inscribed(N), exact) = Theta(N^-2).

    The error at N = 8 is pre-asymptotic (a sliding arc may use force angles that miss the edge
    midpoints, 45 deg apart), so a log-log fit over N = 8..128 scatters: on 53 seeded stances
    it ranged over [-2.16, -1.61], mean -1.91. Per stance [-2.3, -1.6] and for the mean
    [-2.1, -1.8] reject 1/N (-1: a section off by a constant, or a square-root singularity) and
    1/N^3 alike. d_H is known to within the exact bound (1e-7 m, < 1 % of the smallest error
    fitted). Powers of two nest, so along them the error cannot grow."""
    slopes = []
    for stance, E in _convergence_stances():
        H = np.array([hausdorff(poly(stance, int(N)), E.inner) for N in CONVERGENCE_EDGES])
        b = E.hausdorff_bound
        assert np.all(H > 10 * b), H
        slope = np.polyfit(np.log(CONVERGENCE_EDGES), np.log(H), 1)[0]
        assert -2.3 <= slope <= -1.6, (slope, H)
        slopes.append(slope)
        nested = H[np.isin(CONVERGENCE_EDGES, [8, 16, 32, 64, 128])]
        assert np.all(np.diff(nested) <= 2 * b), nested
    assert -2.1 <= np.mean(slopes) <= -1.8, slopes


# ------------------------------------------------------------------ 3. the SOCP oracle


def _oracle_check(stance, E, rng, wrench=None):
    D = SocpDistance(stance, wrench)
    heights = lambda n: rng.uniform(-2.0, 2.0, size=n)  # noqa: E731 - the region is a cylinder
    if E.is_empty:
        x = rng.uniform(-2, 2, size=(3, 2))
        assert np.all(E.contains(x) == -1)
        assert np.all(np.isinf(D.many(E.to_world(x) + heights(3)[:, None] * E.frame[2]))), "oracle feasible"
        return
    inside = inside_points(E.inner, rng)
    outside = outside_points(E.outer, rng)
    box = np.vstack([points_of(E.outer).min(axis=0) - 0.5, points_of(E.outer).max(axis=0) + 0.5])
    reach = math.inf
    if E.status == "unbounded":
        # clipped to a window of half-width E.window: a point x within half of it of the centre
        # has every true point nearer than E.window / 2 inside the window, so
        # dist(x, true) >= min(dist(x, outer), E.window / 2)
        centre = E.frame[:2] @ stance.positions.mean(axis=0)
        reach = E.window / 2
        outside = outside[np.abs(outside - centre).max(axis=1, initial=0.0) < reach]
        box = np.clip(box, centre - reach, centre + reach)
    anywhere = rng.uniform(box[0], box[1], size=(6, 2))
    if len(inside):
        assert np.all(E.contains(inside) == 1), inside
    if len(outside):
        assert np.all(E.contains(outside) == -1), outside
    x = np.vstack([inside, outside, anywhere])
    d = D.many(E.to_world(x) + heights(len(x))[:, None] * E.frame[2])
    scale = np.maximum(1.0, np.abs(x).max(axis=1))
    d_in = dist_to_convex(x, E.inner.vertices)
    d_out = np.minimum(dist_to_convex(x, E.outer.vertices), reach)
    # the true distance is between the distances to outer and to inner
    assert np.all(d >= d_out - ORACLE_TOL * scale), (x, d, d_out)
    assert np.all(d <= d_in + ORACLE_TOL * scale), (x, d, d_in)
    ni = len(inside)
    assert np.all(d[:ni] <= ORACLE_TOL * scale[:ni]), d[:ni]
    assert np.all(d[ni:ni + len(outside)] > 0.5e-6), d[ni:ni + len(outside)]
    c = E.contains(x)
    assert np.all(d[c == 1] <= ORACLE_TOL * scale[c == 1]) and np.all(d[c == -1] > 0), (c, d)


@settings(max_examples=40, phases=NO_SHRINK)
@given(any_stances, st.integers(0, 2**32 - 1))
def test_inner_points_are_feasible_and_outer_complement_is_not(stance, seed):
    note(code(stance))
    E = exact(stance)
    assert_exact_well_formed(E, stance)
    _oracle_check(stance, E, np.random.default_rng(seed))


@settings(max_examples=20, phases=NO_SHRINK)
@given(stances3d(min_k=2, max_k=6), wrenches3(), st.integers(0, 2**32 - 1))
def test_the_oracle_agrees_under_a_general_wrench(stance, wrench, seed):
    note(code(stance, wrench))
    E = exact(stance, wrench=wrench)
    assert_exact_well_formed(E, stance)
    assert np.allclose(E.frame, s3.section_frame(wrench.force), atol=0.0)
    _oracle_check(stance, E, np.random.default_rng(seed), wrench)


# ------------------------------------------------------------------ 4. invariances


def assert_same_exact(a, b, what, transform=lambda R: R):
    """``transform(a)`` and ``b`` describe one true section: each inner inside the other's
    outer (rounding only) and the inners within the sum of the bounds."""
    assert_polygon_sound(a.inner, f"{what}: a.inner")
    assert_polygon_sound(b.inner, f"{what}: b.inner")
    assert a.is_empty == b.is_empty, (what, a, b)
    assert (a.status == "unbounded") == (b.status == "unbounded"), (what, a, b)
    if a.is_empty:
        return
    # unbounded sections are clipped to windows that the transforms here map onto each other
    ai, ao = transform(a.inner), transform(a.outer)
    assert_subset(ai, b.outer, f"{what}: a.inner in b.outer")
    assert_subset(b.inner, ao, f"{what}: b.inner in a.outer")
    h = hausdorff(ai, b.inner)
    assert h <= a.hausdorff_bound + b.hausdorff_bound + TOL * scale_of(ai, b.inner), (what, h)


@settings(max_examples=30, phases=NO_SHRINK)
@given(any_stances, st.tuples(st.floats(-5, 5), st.floats(-5, 5), st.floats(-5, 5)))
def test_translating_the_stance_translates_the_section(stance, t):
    note(code(stance))
    a, b = exact(stance), exact(stance.transformed(None, t))
    assert_same_exact(a, b, f"translated by {t}", lambda R: R.translated(np.array(t[:2])))


@settings(max_examples=30, phases=NO_SHRINK)
@given(any_stances, st.floats(-math.pi, math.pi))
def test_rotating_the_stance_about_the_vertical_rotates_the_section(stance, angle):
    """Exact cones are round: no need to freeze generators (unlike the polyhedral test)."""
    note(code(stance))
    Rz = s3.rotation_z(angle)
    a, b = exact(stance), exact(stance.transformed(Rz))
    if a.status == "unbounded":
        # the windows are axis-aligned squares, a rotated one is not the other's: compare the
        # vertices within 0.7 window of the centre, inside both squares
        assert b.status == "unbounded", (a, b)
        centre = b.frame[:2] @ stance.transformed(Rz).positions.mean(axis=0)
        rng = np.random.default_rng(0)
        ai = a.inner.vertices @ Rz[:2, :2].T
        ai = np.vstack([ai, rng.dirichlet(np.ones(len(ai)), 64) @ ai])
        bi = b.inner.vertices
        bi = np.vstack([bi, rng.dirichlet(np.ones(len(bi)), 64) @ bi])
        near = lambda P: P[np.linalg.norm(P - centre, axis=1) <= 0.7 * a.window]  # noqa: E731
        assert excess(b.outer, near(ai)) <= TOL * a.window, "rotated inner in outer"
        assert excess(a.outer.transformed(Rz[:2, :2]), near(bi)) <= TOL * a.window, "inner in rotated outer"
        return
    assert_same_exact(a, b, f"rotated by {angle}", lambda R: R.transformed(Rz[:2, :2]))


@settings(max_examples=30, phases=NO_SHRINK)
@given(stances3d(min_k=1, max_k=6), wrenches3(), st.floats(1e-3, 1e3))
def test_scaling_the_wrench_does_not_change_the_section(stance, wrench, scale):
    note(code(stance, wrench))
    a = exact(stance, wrench=wrench)
    big = s3.Wrench3(force=scale * wrench.force, torque=scale * wrench.torque)
    b = exact(stance, wrench=big)
    assert np.allclose(a.frame, b.frame, rtol=0, atol=1e-15)
    assert_same_exact(a, b, f"wrench scaled by {scale}")
    has_p = np.all(np.isfinite(b.points), axis=1)
    if has_p.any():  # forces are in newtons of the wrench given
        total = b.forces[has_p].sum(axis=1)
        assert np.allclose(total, -big.force, rtol=0, atol=1e-9 * np.linalg.norm(big.force))


@settings(max_examples=20, phases=NO_SHRINK)
@given(stances3d(min_k=1, max_k=6), st.floats(1e-3, 1e3))
def test_the_mass_does_not_matter(stance, mass):
    note(code(stance))
    a, b = exact(stance), exact(stance, wrench=s3.Wrench3(force=(0.0, 0.0, -9.81 * mass)))
    assert np.array_equal(b.frame, np.eye(3))
    assert_same_exact(a, b, f"mass {mass}")


@settings(max_examples=30, phases=NO_SHRINK)
@given(any_stances, st.floats(1.0, 3.0),
       st.lists(st.one_of(st.just(0.0), st.floats(0.05, 0.5)), min_size=8, max_size=8))
def test_more_friction_never_shrinks_the_section(stance, factor, extra):
    note(code(stance))
    small = exact(stance)
    # an empty section would check nothing: such examples are rejected (hypothesis fails the
    # test as unsatisfiable if too few remain)
    assume(not small.is_empty)
    big = exact(with_mu(stance, stance.mu * factor + np.array(extra[:len(stance)])))
    assert not big.is_empty
    assert_subset(small.inner, big.outer, "smaller mu inner in larger mu outer")
    if small.status == "unbounded":
        assert big.status == "unbounded"


@settings(max_examples=15, phases=NO_SHRINK)
@given(stances3d(min_k=3, max_k=6))
def test_every_tolerance_is_met_and_the_sections_agree(stance):
    """Asking for 1e-3, 1e-4 and 1e-6 m: each bounded result meets its tolerance and all three
    bracket one true section (each inner inside every outer; inners within the summed bounds)."""
    note(code(stance))
    sections = [exact(stance, tol=t) for t in (1e-3, 1e-4, 1e-6)]
    for E in sections:
        assert_exact_well_formed(E, stance, f"tol={E.tol}")
        assert_bounded_converged(E, f"tol={E.tol}")
    for i, a in enumerate(sections):
        for b in sections[i + 1:]:
            assert_same_exact(a, b, f"tol {a.tol} against {b.tol}")


# ------------------------------------------------------------------ 5. degenerate stances


@settings(max_examples=40, phases=NO_SHRINK)
@given(contacts3d())
def test_one_contact_is_a_point_or_empty(contact):
    """The one force must be e_z itself (sum f = e_z) and pass through the CoM: the section is
    the contact's projection when e_z is in its cone, else empty."""
    note(code(s3.Stance([contact])))
    stance = s3.Stance([contact])
    margin = float(vertical_margin(stance)[0])
    if contact.mu == 0.0:
        on = bool(np.array_equal(contact.normal, [0.0, 0.0, 1.0]))
    else:
        assume(abs(margin) > 1e-6)
        on = margin > 0
    E = exact(stance)
    assert_exact_well_formed(E, stance)
    if not on:
        assert E.status == "empty", (E, margin)
        return
    assert E.status == "point", (E, margin)
    p = contact.position[:2]
    assert excess(ConvexPolygon.from_points(p[None]), E.inner.vertices) <= TOL * scale_of(E.inner)
    assert excess(ConvexPolygon.from_points(p[None]), E.outer.vertices) <= E.hausdorff_bound + TOL
    assert_bounded_converged(E)
    has_p = np.all(np.isfinite(E.points), axis=1)
    assert np.allclose(E.forces[has_p, 0], [0.0, 0.0, 1.0], rtol=0, atol=1e-12)
    expected = "sliding" if contact.mu == 0.0 else "sticking"
    assert np.all(E.modes[has_p, 0] == expected), E.modes[has_p]


def _line_distance(P, a, b):
    u = (b - a) / np.linalg.norm(b - a)
    D = np.atleast_2d(P) - a
    return np.abs(D[:, 0] * u[1] - D[:, 1] * u[0])


@settings(max_examples=50, phases=NO_SHRINK)
@given(stances3d(min_k=2, max_k=2))
def test_two_contacts_give_a_section_on_the_line_through_them(stance):
    """Prop. 6.1: f1 + f2 = e_z with zero moment about the CoM c gives (p1 - p2) x f1 =
    (c - p2) x e_z; dotting with p1 - p2 puts c on the line through the contacts' projections
    (a point, segment, the whole line or ray, or empty; never a polygon)."""
    note(code(stance))
    a, b = stance.positions[0, :2], stance.positions[1, :2]
    assume(np.linalg.norm(a - b) >= 0.01)
    E = exact(stance)
    assert_exact_well_formed(E, stance)
    assert E.status in ("empty", "point", "segment", "unbounded"), E
    if E.is_empty:
        return
    assert_bounded_converged(E)
    assert _line_distance(E.inner.vertices, a, b).max() <= TOL * scale_of(E.inner), E.inner.vertices
    assert _line_distance(E.outer.vertices, a, b).max() <= E.hausdorff_bound + TOL * scale_of(E.outer)
    u = (b - a) / np.linalg.norm(b - a)
    for r in E.rays:
        assert abs(r[0] * u[1] - r[1] * u[0]) <= 1e-9, (r, u)
    W = window_of(E, stance)
    for N in (8, 32):
        assert_subset(clipped(poly(stance, N), W), E.outer, f"N={N}")
        C = poly(stance, N, "circumscribed")
        assert_subset(E.inner, clipped(C, around(E, stance)), f"N={N}")


@settings(max_examples=30, phases=NO_SHRINK)
@given(any_stances)
def test_frictionless_stances_equal_their_polyhedral_section(stance):
    """With mu = 0 every cone is its normal's ray, which every polyhedral model is too: the
    exact section is the LP one (inscribed(4) = circumscribed(4)) within the bound."""
    stance = with_mu(stance, 0.0)
    note(code(stance))
    E, P = exact(stance), poly(stance, 4)
    assert_exact_well_formed(E, stance)
    assert E.is_empty == P.is_empty, (E, P)
    if P.is_empty:
        return
    assert (E.status == "unbounded") == (not P.is_bounded), (E, P)
    assert_bounded_converged(E)
    Pw = clipped(P, window_of(E, stance))
    assert_subset(Pw, E.outer, "polyhedral in outer")
    assert_subset(E.inner, Pw, "inner in polyhedral")
    if E.status != "unbounded":
        assert hausdorff(E.inner, Pw) <= E.hausdorff_bound + TOL * scale_of(Pw)
    has_p = np.all(np.isfinite(E.points), axis=1)
    assert set(E.modes[has_p].ravel()) <= {"sliding", "broken"}


def test_mixed_frictionless_and_frictional_contacts():
    """Two frictionless feet in a V groove (normals tilted 30 deg towards each other) and two
    frictional contacts on slopes: friction matters (the polyhedral sections differ from each
    other), the models bracket the exact section, and every acting frictionless contact slides
    (the documented mode) while the frictional ones may stick."""
    stance = s3.Stance([s3.Contact((-0.3, 0, 0), unit_normal(30, 0), 0.0),
                        s3.Contact((0.3, 0, 0), unit_normal(30, 180), 0.0),
                        s3.Contact((0, 0.4, 0.1), unit_normal(35, -90), 0.5),
                        s3.Contact((0.2, -0.3, 0.05), unit_normal(20, 90), 0.4)])
    E = exact(stance)
    assert_exact_well_formed(E, stance)
    assert E.status == "polygon" and E.converged, E
    for N in BRACKET_EDGES:
        I, C = poly(stance, N), poly(stance, N, "circumscribed")
        assert_subset(I, E.outer, f"N={N}")
        assert_subset(E.inner, C, f"N={N}")
        assert C.area - I.area > 1e-5  # friction matters
    has_p = np.all(np.isfinite(E.points), axis=1)
    feet = E.modes[has_p, :2]
    assert np.all((feet == "sliding") | (feet == "broken")), feet
    assert np.any(feet == "sliding") and np.any(E.modes[has_p, 2:] == "sticking")


def test_a_contact_on_a_slope_steeper_than_its_friction_angle_is_empty():
    rng = np.random.default_rng(7)
    n = unit_normal(40.0, 30.0)  # 40 deg slope, friction angle atan(0.5) = 26.6 deg
    for stance in (s3.Stance([s3.Contact((0.1, 0.2, 0.0), n, 0.5)]),
                   # three feet on the same plane: their forces sum inside the same cone
                   s3.Stance([s3.Contact(p, n, 0.5) for p in ((0, 0, 0), (0.5, 0, -0.3), (0, 0.5, -0.1))])):
        E = exact(stance)
        assert_exact_well_formed(E, stance)
        assert E.status == "empty" and E.is_empty and E.area == 0.0, E
        assert np.all(E.contains(rng.uniform(-1, 1, (5, 2))) == -1)
        assert math.isinf(SocpDistance(stance)(np.zeros(3)))
        assert poly(stance, 8, "circumscribed").is_empty



@pytest.mark.parametrize("tilt", [0.0, 20.0])
def test_squeezing_between_walls_is_unbounded_along_the_line(tilt):
    """Two hands pressing on opposite walls (normals facing each other, tilted up by ``tilt``):
    the squeeze makes any vertical load share possible, so the section is the whole line
    through the contacts (y = 0)."""
    nl, nr = unit_normal(90.0 - tilt, 0.0), unit_normal(90.0 - tilt, 180.0)
    stance = s3.Stance([s3.Contact((-0.5, 0.0, 0.0), nl, 0.5), s3.Contact((0.5, 0.0, 0.0), nr, 0.5)])
    E = exact(stance)
    assert_exact_well_formed(E, stance)
    assert E.status == "unbounded", E
    assert len(E.rays) == 2 and np.allclose(np.sort(E.rays[:, 0]), [-1.0, 1.0], atol=1e-9), E.rays
    assert np.abs(E.inner.vertices[:, 1]).max() <= TOL * scale_of(E.inner)
    # the inner segment covers the window (half-width E.window about the centroid x = 0)
    assert E.inner.support((1.0, 0.0)) >= E.window - 1e-6 and E.inner.support((-1.0, 0.0)) >= E.window - 1e-6
    assert E.outer.support((0.0, 1.0)) <= E.hausdorff_bound + TOL
    D = SocpDistance(stance)
    assert D(np.array([50.0, 0.0, 0.3])) <= ORACLE_TOL * 50
    assert abs(D(np.array([3.0, 0.01, 0.0])) - 0.01) <= ORACLE_TOL
    assert not poly(stance, 8).is_bounded


@settings(max_examples=40, phases=NO_SHRINK)
@given(upright_stances(same_height=True))
def test_flat_ground_with_the_vertical_in_every_cone_is_the_support_polygon(stance):
    """On flat ground horizontal torques only see normal loads f_z >= 0 (every cone points up
    here), so the CoM is their weighted mean: inside the support polygon; and vertical forces
    reach all of it when e_z is in every cone. Equal within the bound, same dimension."""
    note(code(stance))
    S = s3.support_polygon(stance)
    E = exact(stance)
    assert_exact_well_formed(E, stance)
    assert_bounded_converged(E)
    expected = {0: {"point"}, 1: {"segment"}, 2: {"polygon"}}[S.dimension]
    if S.dimension == 2:  # the kind is decided at the tolerance: a sliver may be a segment
        diameter = diameter_bounds(S.vertices)[1]
        if S.area <= 4 * E.tol * diameter:
            expected = {"segment", "polygon"}
    assert E.status in expected, (E, S)
    assert_subset(S, E.outer, "support polygon in outer")
    assert_subset(E.inner, S, "inner in support polygon")
    assert hausdorff(E.inner, S) <= E.hausdorff_bound + TOL * scale_of(S)


# ------------------------------------------------------------------ 6. contact modes


def _world_modes(stance, forces):
    """``hi = f.n + |f_t| / mu`` and ``lo = f.n - |f_t| / mu`` from world forces (``(k, 3)``),
    independently of the library's local coordinates."""
    fn = np.einsum("ij,ij->i", forces, stance.normals)
    ft = np.linalg.norm(forces - fn[:, None] * stance.normals, axis=1)
    mu = stance.mu
    wt = np.where(mu > 0, ft / np.where(mu > 0, mu, 1.0), 0.0)
    return fn + wt, fn - wt


@settings(max_examples=40, phases=NO_SHRINK)
@given(any_stances)
def test_modes_match_the_forces(stance):
    """Documented modes: broken when hi <= 1e-3 of the largest, sliding when lo <= 1e-3 hi (or
    frictionless), sticking otherwise. Recomputed from the world forces; a factor 2 either side
    of each threshold is left to rounding."""
    note(code(stance))
    E = exact(stance)
    has_p = np.all(np.isfinite(E.points), axis=1)
    for f, modes in zip(E.forces[has_p], E.modes[has_p], strict=True):
        hi, lo = _world_modes(stance, f)
        top = hi.max()
        for i, m in enumerate(modes):
            if hi[i] <= 0.5e-3 * top:
                assert m == "broken", (i, modes, hi, lo)
                continue
            if hi[i] >= 2e-3 * top:
                assert m != "broken", (i, modes, hi, lo)
            if m == "broken":
                continue
            if stance.mu[i] == 0.0 or lo[i] <= 0.5e-3 * hi[i]:
                assert m == "sliding", (i, modes, hi, lo)
            elif lo[i] >= 2e-3 * hi[i]:
                assert m == "sticking", (i, modes, hi, lo)


@settings(max_examples=30, phases=NO_SHRINK)
@given(flat_upright_stances())
def test_flat_ground_support_vertices_load_one_contact(stance):
    """At a support-polygon vertex v_j (one contact there, the others' hull at least 1 cm away)
    only contact j can carry load: loads w on the others put the CoM w * (distance) >= w * 1 cm
    away from v_j, so a point within 1e-6 m of v_j leaves them <= 1e-4 of the weight (below the
    1e-3 "broken" threshold: each cone is tilted at most half its friction angle, hi <= 5 f_z),
    and contact j holds e_z, well inside its cone (sticking)."""
    note(code(stance))
    S = s3.support_polygon(stance)
    assume(S.dimension == 2)
    E = exact(stance)
    assert E.status == "polygon", E
    xy = stance.positions[:, :2]
    checked = 0
    for v in S.vertices:
        j = int(np.argmin(np.linalg.norm(xy - v, axis=1)))
        others = np.delete(xy, j, axis=0)
        if dist_to_convex(v, ConvexPolygon.from_points(others).vertices)[0] < 0.01:
            continue
        near = np.flatnonzero(np.linalg.norm(E.points - v, axis=1) <= 1e-6)
        for i in near:
            expected = np.full(len(stance), "broken", dtype=object)
            expected[j] = "sticking"
            assert list(E.modes[i]) == list(expected), (v, j, E.modes[i], E.forces[i])
            checked += 1
    assert checked, "no support point at a polygon vertex"


@settings(max_examples=40, phases=NO_SHRINK)
@given(stances3d(min_k=3, max_k=8))
def test_boundary_points_of_a_polygon_are_not_all_sticking(stance):
    """If every force were strictly inside its cone, a neighbourhood of them in the equilibrium
    subspace would be feasible and its image (2D for a polygon) a neighbourhood of the point: it
    could not be a support point. So each support point has a broken or sliding contact."""
    note(code(stance))
    E = exact(stance)
    assume(E.status == "polygon")
    has_p = np.all(np.isfinite(E.points), axis=1) & np.isfinite(E.values)
    for i in np.flatnonzero(has_p):
        assert np.any(E.modes[i] != "sticking"), (E.directions[i], E.points[i], E.modes[i], E.forces[i])


# ------------------------------------------------------------------ 7. forces


@settings(max_examples=40, phases=NO_SHRINK)
@given(any_stances, st.one_of(st.none(), wrenches3()), st.floats(-2.0, 2.0))
def test_forces_balance_the_wrench_inside_the_cones(stance, wrench, height):
    """``forces[i]`` (world, newtons of the wrench) balance it with the CoM at ``points[i]`` (at
    any height along the force) to 1e-9 of |F| (relative beyond 1 m), and lie in the cones:
    ``||f_t|| <= mu f.n (1 + 1e-12)`` per contact, plus 1e-12 of the largest normal force (the
    documented PRIMAL_TOL) and world-frame rounding."""
    note(code(stance, wrench))
    w = s3.Wrench3() if wrench is None else wrench
    E = exact(stance, wrench=wrench)
    has_p = np.all(np.isfinite(E.points), axis=1)
    F = np.asarray(w.force)
    mag = float(np.linalg.norm(F))
    for p, f in zip(E.points[has_p], E.forces[has_p], strict=True):
        c = E.to_world(p, height)[0]
        scale = max(1.0, float(np.abs(c).max()), float(np.abs(stance.positions).max()))
        force_res = f.sum(axis=0) + F
        moment_res = np.cross(stance.positions - c, f).sum(axis=0) + w.torque
        assert np.abs(force_res).max() <= 1e-9 * mag, force_res
        assert np.abs(moment_res).max() <= 1e-9 * mag * scale, moment_res
        fn = np.einsum("ij,ij->i", f, stance.normals)
        ft = np.linalg.norm(f - fn[:, None] * stance.normals, axis=1)
        top = max(fn.max(), 1e-300)
        assert np.all(fn >= -1e-12 * top), fn
        # ||f_t|| <= mu f.n (1 + 1e-12) per contact, plus the documented slack of 1e-12 of the
        # largest normal force (PRIMAL_TOL): a broken contact keeps rounding-level forces
        # (seen: f.n = -2.9e-15 N, |f_t| = 7.1e-15 N next to 1 N), which no relative bound of
        # its own covers; and 2e-15 of the largest force for the rounding of J^T w and of
        # f - (f.n) n on frictionless contacts (<= 4.3e-16 |f| measured)
        slack = stance.mu * 1e-12 * top + 2e-15 * np.linalg.norm(f, axis=1).max()
        assert np.all(ft <= stance.mu * fn * (1 + 1e-12) + slack), (ft, stance.mu * fn)
    # and E.from_world inverts E.to_world across the force
    if has_p.any():
        P = E.points[has_p]
        back = E.from_world(E.to_world(P, height))
        assert np.allclose(back, P, rtol=0, atol=1e-12 * max(1.0, np.abs(P).max()))


# ------------------------------------------------------------------ 8. errors

TRIPOD = s3.Stance([s3.Contact((0, 0, 0), (0, 0, 1), 0.5), s3.Contact((1, 0, 0), (0, 0, 1), 0.5),
                    s3.Contact((0, 1, 0), (0, 0, 1), 0.5)])


@pytest.mark.parametrize("tol", [0, 0.0, -1e-6, math.nan, math.inf, -math.inf, "1e-6", [1e-6]])
def test_a_tolerance_that_is_not_a_positive_number_is_refused(tol):
    with pytest.raises(StanceError, match="tol must be a positive number of metres"):
        s3.cross_section(TRIPOD, friction="exact", tol=tol)


@pytest.mark.parametrize("tol", [1e-12, 3e-11])  # TRIPOD: L = 0.745 m, so 3.7e-11 m is the limit
def test_a_tolerance_below_double_precision_is_refused(tol):
    with pytest.raises(StanceError, match="below what double precision certifies"):
        s3.cross_section(TRIPOD, friction="exact", tol=tol)


@pytest.mark.parametrize("solver", ["mosek", "", "NATIVE", 3])
def test_an_unknown_solver_is_refused(solver):
    with pytest.raises(StanceError, match="unknown solver"):
        s3.cross_section(TRIPOD, friction="exact", solver=solver)
    with pytest.raises(StanceError, match="unknown solver"):
        s3.exact.exact_section(TRIPOD, solver=solver)


def test_no_solver_is_refused_by_exact_section_and_the_default_for_cross_section():
    """``cross_section`` takes ``None`` for each model's default; ``exact_section`` has a real
    default and refuses ``None``."""
    assert s3.cross_section(TRIPOD, friction="exact", solver=None).solver == "native"
    with pytest.raises(StanceError, match="unknown solver"):
        s3.exact.exact_section(TRIPOD, solver=None)


def test_other_bad_inputs_are_refused_clearly():
    with pytest.raises(StanceError, match=r"stance must be a stance3d\.Stance"):
        s3.cross_section([(0, 0, 0)], friction="exact")
    with pytest.raises(StanceError, match=r"wrench must be a stance3d\.Wrench3"):
        s3.cross_section(TRIPOD, friction="exact", wrench=(0, 0, -1))
    with pytest.raises(StanceError, match="friction must be 'polyhedral' or 'exact'"):
        s3.cross_section(TRIPOD, friction="quadratic")


def test_default_tolerance_and_result_summary():
    E = s3.cross_section(TRIPOD, friction="exact")
    assert E.tol == 1e-6 and E.solver == "native" and E.converged
    assert E.status == "polygon" and abs(E.area - 0.5) <= E.hausdorff_bound * 4
    assert "ExactSection(polygon" in repr(E)
    assert E.contains([0.2, 0.2]) == 1 and E.contains([1.0, 1.0]) == -1
    assert isinstance(E.contains([0.2, 0.2]), int)
    assert E.contains(np.array([[0.2, 0.2], [2.0, 2.0]])).tolist() == [1, -1]


# ------------------------------------------------------------------ reference solvers


@pytest.mark.parametrize("solver", ["cvxpy", "clarabel"])
@settings(max_examples=8, phases=NO_SHRINK)
@given(stance=stances3d(min_k=2, max_k=5))
def test_reference_solvers_agree_with_the_native_one(solver, stance):
    note(code(stance))
    pytest.importorskip(solver)  # cvxpy / clarabel: the reference solvers' own packages
    a, b = exact(stance), exact(stance, solver=solver)
    assert b.solver == solver
    assert_exact_well_formed(b, stance, solver)
    assert_same_exact(a, b, solver)


# ------------------------------------------------------------------ regressions

# Stances that broke earlier versions of the exact section (a ZeroDivisionError in the kernel,
# "no certified inner point", an outer bound left at the whole window for a point section).
HARD_CASES = {
    "frictionless, tilted normals, point": (
        [[0.188, 0.004, 0.0], [-0.3873, 0.0, 0.0], [0.0, 0.0, 0.0]],
        [[0.0006090802009086856, 0.03489418134011367, 0.9993908270190958],
         [0.6764555666970249, -0.6606158059628665, 0.32556815445715676], [0.0, 0.0, 1.0]],
        [0.0, 0.0, 0.0]),
    "mostly frictionless, six contacts, point": (
        [[-0.475, 0.135, -0.0], [0.032, 0.391, -0.228], [0.5, -0.376, 0.0], [0.0421, -0.4674, -0.228],
         [0.5, -0.362, 0.0], [0.031, -0.0, 0.0]],
        [[0.10452448314406536, 0.0009121713452956539, 0.9945218953682733],
         [-0.14048432677478684, 0.7967262083790821, 0.5877852522924731],
         [0.602306542021259, 0.14865877984948953, 0.7843005779750862],
         [0.050811175844587504, 0.01254100176037541, 0.9986295347545738],
         [-0.12800321830631384, 0.16383664816495033, 0.9781476007338057], [0.0, -0.0, 1.0]],
        [0.0, 0.1, 0.0, 0.0, 0.0, 0.0]),
    "eight contacts, the whole plane": (
        [[0.203, -0.323, 0.0], [-0.419, 0.095, 0.1238], [-0.2948, -0.158, 0.3], [-0.455, 0.124, -0.241],
         [-0.419, 0.095, 0.1238], [-0.4335, -0.129, 0.108], [0.5, -0.5, 0.2515], [-0.002, -0.043, 0.0]],
        [[-0.800933750858116, -0.46241931666098984, 0.38035970122389756],
         [0.006065457372003835, 0.08694442892310222, 0.9961946980917455],
         [0.13917310096006544, 0.0, 0.9902680687415704],
         [-0.6402712074624564, -0.679430050581563, 0.3583679495453004], [0.0, 0.0, 1.0],
         [-0.8755315752190385, -0.3051464582193194, 0.37460659341591196],
         [0.44818790409206544, 0.0, 0.8939393730145023], [0.984807753012208, 0.0, 0.17364817766693064]],
        [0.25, 0.0, 0.0, 1.0, 0.289532051269832, 0.5241569623621262, 0.0, 0.5190513564409021]),
    "three frictionless contacts at one point": (
        [[0.0, 0.0, 0.0]] * 3, [[0, 0, 1.0], [0, 0, 1.0], [0.01745241, 0.0, 0.9998477]], [0.0, 0.0, 0.0]),
}


@pytest.mark.parametrize("name", sorted(HARD_CASES))
def test_hard_cases_are_bracketed_and_converge(name):
    stance = s3.Stance.from_arrays(*HARD_CASES[name])
    E = exact(stance)
    assert_exact_well_formed(E, stance, name)
    assert_bounded_converged(E, name)
    W = window_of(E, stance)
    for N in (4, 16):
        I, C = poly(stance, N), poly(stance, N, "circumscribed")
        assert C.is_empty <= E.is_empty and (not I.is_empty) <= (not E.is_empty), (N, I, E, C)
        assert (not I.is_bounded) <= (E.status == "unbounded"), (N, I, E)
        if not E.is_empty:
            assert_subset(clipped(I, W), E.outer, f"{name}: N={N}")
            assert_subset(E.inner, clipped(C, around(E, stance)), f"{name}: N={N}")


def test_a_small_but_real_lever_arm_is_not_an_unreachable_wrench():
    """A frictionless contact tilted 0.63 deg at the origin and a frictional one 1 mm away: the
    tilted one cannot act (its horizontal push would need a vertical torque that nothing else
    makes), so the section is the second contact's projection, the point (0.001, 0) --
    inscribed(4) and the SOCP oracle agree. Found by the bracketing test (with three more
    contacts at the origin)."""
    stance = s3.Stance([s3.Contact((0, 0, 0), (0.01080193, 0.00151811, 0.99994051), 0.0),
                        s3.Contact((0.001, 0, 0), (0, 0, 1), 0.1)])
    assert poly(stance, 4).status == "point"
    assert SocpDistance(stance)(np.array([0.001, 0.0, 0.0])) <= ORACLE_TOL
    E = exact(stance)
    assert E.status == "point", (E, E.stats)
    assert excess(ConvexPolygon.from_points([[0.001, 0.0]]), E.inner.vertices) <= TOL


def test_a_bounded_section_longer_than_the_window_is_not_clipped():
    """Two hands on opposite walls (normals tilted 80 deg), friction angles 12 and 7.99 deg: the
    first cone dips 2 deg below the horizontal and the second rises 2.01 deg above it, so the
    squeeze is bounded but huge (~1 / (tan 2.01 - tan 2) deg) and the section is the segment
    y = 0, x in [-0.42, 200.34] -- inscribed(16) and circumscribed(16) agree, and the SOCP oracle
    balances x = 150."""
    stance = s3.Stance([s3.Contact((-0.5, 0, 0), unit_normal(80, 0), math.tan(math.radians(12.0))),
                        s3.Contact((0.5, 0, 0), unit_normal(80, 180), math.tan(math.radians(7.99)))])
    I = poly(stance, 16)
    assert I.is_bounded and I.vertices[:, 0].max() > 200.0
    assert SocpDistance(stance)(np.array([150.0, 0.0, 0.0])) <= ORACLE_TOL * 150
    E = exact(stance)
    assert_subset(I, E.outer, "inscribed in outer")
    assert_exact_well_formed(E, stance)
    assert E.status == "segment" and E.converged, E


def _within(seconds, f, *args, **kwargs):
    """``f(*args, **kwargs)``, failing (not hanging the suite) when it runs past ``seconds``."""
    def alarm(signum, frame):
        raise TimeoutError(f"still running after {seconds} s")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(seconds)
    try:
        return f(*args, **kwargs)
    except SystemError as e:  # the alarm went off inside a compiled kernel
        raise TimeoutError(f"still running after {seconds} s") from e
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


# A segment parallel to y at x = -0.331 (no binary fraction) gets support points with x rounding
# noise; the planar hull once dropped its true ends as collinear, and the loop never closed.

def test_planar_hull_keeps_the_ends_of_a_segment_with_rounding_noise():
    from stance3d.exact import plane as _plane

    P = np.array([[-0.331, 0.0], [-0.33100000000000007, 0.2], [-0.331, 0.4], [-0.33099999999999996, 0.1]])
    H = _plane.hull(P)
    assert np.allclose(np.sort(H[:, 1])[[0, -1]], [0.0, 0.4], rtol=0, atol=1e-15), H


@pytest.mark.parametrize("x, dy, tilt, mu", [
    (-0.331, 0.4, 0.0, 0.5),
    (-0.331, 0.004, 4.0, 0.1),
    (0.25, 0.4, 0.0, 0.5),
    (0.0, 0.004, 4.0, 0.1),
])
def test_two_feet_side_by_side_give_their_segment_quickly(x, dy, tilt, mu):
    """Two feet on flat ground, dy apart along y at abscissa x, normals tilted ``tilt`` deg
    (inside the friction angle): the section is the segment between them, found in well
    under a second (1 round of 8 solves). Found by a random hunt of the two-contact test."""
    n = unit_normal(tilt, 0.0)
    stance = s3.Stance([s3.Contact((x, 0.0, 0.0), n, mu), s3.Contact((x, dy, 0.0), n, mu)])
    E = _within(5, exact, stance)
    assert_exact_well_formed(E, stance)
    assert E.status == "segment" and E.converged, (E, E.stats)
    S = s3.support_polygon(stance)
    assert_subset(S, E.outer, "feet segment in outer")
    assert hausdorff(E.inner, S) <= E.hausdorff_bound + TOL


# ------------------------------------------------------------------ batches (cross_sections)


def assert_identical_exact(a, b, what):
    """Two sections computed alike: the same certificates, to the bit."""
    for name in ("status", "converged", "hausdorff_bound"):
        assert getattr(a, name) == getattr(b, name), (what, name, a, b)
    for name in ("directions", "values", "points", "forces", "rays"):
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), (what, name)
    for name in ("inner", "outer"):
        assert np.array_equal(getattr(a, name).vertices, getattr(b, name).vertices), (what, name)
    for name in ("solves", "rounds", "newton_steps"):
        assert a.stats[name] == b.stats[name], (what, name, a.stats, b.stats)


@settings(max_examples=10, phases=NO_SHRINK)
@given(st.lists(any_stances, min_size=1, max_size=5), st.integers(0, 2**32 - 1))
def test_a_batch_gives_each_single_call_result_and_every_one_is_certified(stances, seed):
    """``cross_sections(friction="exact")`` solves every stance's directions of a round in one
    compiled call (``exact_sections``); each direction is solved and checked as in a single call,
    so each result is the single call's to the bit, and each is certified (well formed, the
    oracle finds its inner points feasible and its outer complement infeasible)."""
    note(code(stances[0]))
    batch = s3.cross_sections(stances, friction="exact", tol=EXACT_TOL)
    assert len(batch) == len(stances)
    rng = np.random.default_rng(seed)
    for i, (stance, E) in enumerate(zip(stances, batch, strict=True)):
        assert_identical_exact(E, exact(stance), f"stance {i}")
        assert_exact_well_formed(E, stance, f"stance {i}")
        assert_bounded_converged(E, f"stance {i}")
    _oracle_check(stances[0], batch[0], rng)


def test_a_batch_of_mixed_sizes_wrench_and_huge_friction_matches_single_calls():
    """Stances of 3 to 6 contacts (grouped by size into separate compiled calls), a general
    wrench, and a stance with mu above RAY_MU (solved one by one, as a single call retries its
    rays): every result is the single call's, converged and certified."""
    from stance3d.exact.section import RAY_MU, exact_sections

    stances = [random_stance(seed, k_range=(3, 7)) for seed in range(8)]
    huge = stances[0]
    stances.append(s3.Stance.from_arrays(huge.positions, huge.normals, np.full(len(huge), 2 * RAY_MU)))
    wrench = s3.Wrench3(force=(0.3, -0.2, -9.0), torque=(0.1, 0.2, -0.05))
    assert len({len(s) for s in stances}) >= 3, [len(s) for s in stances]
    batch = exact_sections(stances, wrench, tol=1e-6)
    assert len(batch) == len(stances)
    for i, (stance, E) in enumerate(zip(stances, batch, strict=True)):
        single = s3.cross_section(stance, friction="exact", tol=1e-6, wrench=wrench)
        assert_identical_exact(E, single, f"stance {i}")
        assert_exact_well_formed(E, stance, f"stance {i}")
        assert_bounded_converged(E, f"stance {i}")
    assert s3.cross_sections([], friction="exact") == []
