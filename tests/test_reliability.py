"""Regressions of issue 19: answers that were wrong at some scale, and bad input that was
accepted or misreported. Each test failed before its fix."""

from __future__ import annotations

import numpy as np
import pytest

import stance2d as s2
import stance3d as s3

METHODS = ("shadow", "vertex-enumeration", "projection")
SQUARE = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
# the issue's stance: four tilted contacts on uneven ground
ISSUE_P = np.array([[-.4, -.3, 0], [.45, -.25, .05], [.4, .35, -.03], [-.35, .3, .08]])
ISSUE_N = [[.05, .02, 1], [-.1, .05, 1], [0, -.1, 1], [.1, -.1, 1]]


def _sections(st: s3.Stance) -> dict[str, s3.CrossSection]:
    return {m: s3.cross_section(st, method=m) for m in METHODS}


# ------------------------------------------------------------------ item 1: far from the origin


def test_vertex_enumeration_far_from_origin_is_the_shadow_section():
    """cdd's polygon 5e5 m out was 0.61 m off and its own check (tolerance scaled twice) let it
    through; solved centred on the stance it is the shadow's polygon, every vertex balanced."""
    st = s3.Stance.from_arrays(ISSUE_P + 5e5, ISSUE_N, 0.6)
    ve, sh = s3.cross_section(st, method="vertex-enumeration"), s3.cross_section(st)
    assert ve.status == sh.status == "polygon"
    assert ve.hausdorff(sh) <= 1e-9 * 5e5 * 1e-3  # 5e-7 m: rounding of coordinates at 5e5 m is 1e-10
    assert np.all(s3.is_feasible(st, ve.vertices))


@pytest.mark.parametrize("offset", [1e3, 5e5, 1e6, 1e9])
def test_polyhedral_methods_give_the_moved_section_wherever_the_stance_is(offset):
    """All three methods: the section of the moved stance is the section at the origin moved, to
    rounding of the coordinates (1e-15 relative) plus the methods' own 1e-9 m."""
    here = _sections(s3.Stance.from_arrays(ISSUE_P, ISSUE_N, 0.6))
    t = np.array([offset, -0.7 * offset, 0.3 * offset])
    there = _sections(s3.Stance.from_arrays(ISSUE_P + t, ISSUE_N, 0.6))
    for m in METHODS:
        assert there[m].status == "polygon", m
        d = there[m].hausdorff(here[m].translated(t[:2]))
        assert d <= 1e-9 + 1e-14 * offset, (m, d)


def test_projection_of_one_contact_at_1e20_is_a_point():
    """Bretl's projection built its outer polygon from half-planes offset by 1e20 m and called
    the point unbounded; shadow and vertex enumeration already gave the point."""
    st = s3.Stance.from_arrays([[1e20, 0.0, 0.0]], [[0.0, 0.0, 1.0]], 0.5)
    for m, R in _sections(st).items():
        assert R.status == "point", (m, R)
        assert np.allclose(R.vertices, [[1e20, 0.0]], rtol=1e-15, atol=0), m


# ------------------------------------------------------------------ item 4: mu up to MU_MAX


def test_mu_max_is_public_and_shared():
    assert s2.MU_MAX == s3.MU_MAX == s2.contact.MU_MAX == 1e4


@pytest.mark.parametrize("mu", [1e2, 1e3, 1e4])
def test_huge_mu_on_flat_contacts_is_the_support_square(mu):
    """mu = 1e9 gave "empty" for every method; every mu up to MU_MAX gives the support square
    (the normal lies in every cone), for every method and for the LP oracle."""
    st = s3.Stance.from_arrays(SQUARE, [[0.0, 0.0, 1.0]] * 4, mu)
    square = s3.support_polygon(st)
    for m, R in _sections(st).items():
        assert R.status == "polygon", (m, R)
        assert R.hausdorff(square) <= 1e-9, (m, R.vertices)
    assert s3.is_feasible(st, [0.5, 0.5, 0.0])
    assert not np.any(s3.is_feasible(st, [[1.01, 0.5, 0.0], [0.5, -0.01, 0.0]]))
    st2 = s2.Stance.from_arrays([[0.0, 0.0], [1.0, 0.0]], [[0.0, 1.0]] * 2, mu)
    strip = s2.feasible_strip(st2)
    assert np.allclose(strip.x_interval(), (0.0, 1.0), atol=1e-9)
    assert s2.is_feasible(st2, [0.5, 0.3]) and not s2.is_feasible(st2, [1.01, 0.3])


@pytest.mark.parametrize("build", [
    lambda: s3.Contact((0, 0, 0), (0, 0, 1), 1e9, name="contact 3"),
    lambda: s3.Stance.from_arrays(SQUARE, [[0, 0, 1]] * 4, [0.5, 0.5, 0.5, 1e9]),
    lambda: s3.Stance([((0, 0, 0), (0, 0, 1), 0.5)] * 3 + [((1, 0, 0), (0, 0, 1), 1e9)]),
    lambda: s2.Contact((0, 0), (0, 1), 1e9, name="contact 3"),
    lambda: s2.Stance.from_arrays(SQUARE[:, :2], [[0, 1]] * 4, [0.5, 0.5, 0.5, 1e9]),
    lambda: s2.Stance([((0, 0), (0, 1), 0.5)] * 3 + [((1, 0), (0, 1), 1e9)]),
])
def test_mu_beyond_mu_max_is_refused_by_name(build):
    with pytest.raises(s2.StanceError, match=r"contact 3: mu must be <= 10000 \(MU_MAX"):
        build()


def test_generators_flatter_than_mu_max_are_refused():
    """An explicit generator at 1e-9 rad above the tangent plane is mu = 1e9 in disguise."""
    g = [[1.0, 0.0, 1e-9], [-1.0, 0.0, 1e-9], [0.0, 1.0, 1e-9], [0.0, -1.0, 1e-9]]
    with pytest.raises(s2.StanceError, match=r"contact: generator 0 .* flatter than a cone of mu = 10000"):
        s3.Contact((0, 0, 0), (0, 0, 1), 0.5, g)


# ------------------------------------------------------------------ item 5: overflowing normals


def test_normals_whose_norm_overflows_are_normalised():
    """(1e200, 0, 1e200) squared to inf and normalised to the zero vector (an empty section)."""
    h = np.sqrt(0.5)
    assert np.allclose(s3.Contact((0, 0, 0), (1e200, 0, 1e200), 0.5).normal, [h, 0, h], rtol=1e-15)
    assert np.allclose(s2.Contact((0, 0), (1e200, 1e200), 0.5).normal, [h, h], rtol=1e-15)
    st2 = s2.Stance.from_arrays([[0.0, 0.0], [1.0, 0.0]], [[0.0, 1e300], [1e-300, 1e300]], 0.5)
    assert np.allclose(st2.normals, [[0, 1], [0, 1]], atol=1e-15)
    st3 = s3.Stance.from_arrays(SQUARE, [[0, 0, 1e250]] * 4, 0.5)
    assert np.allclose(st3.normals, [[0, 0, 1]] * 4) and s3.cross_section(st3).area == pytest.approx(1.0)
    c = s3.Contact((0, 0, 0), (0, 0, 1), 0.5, [[1e200, 0, 1e200], [-1e200, 0, 1e200], [0, 1e-200, 1e-200]])
    assert np.allclose(np.linalg.norm(c.generators, axis=1), 1.0)
    # a unit normal is still kept bit for bit (a stance rebuilt from its arrays is identical)
    n = np.array([0.6, 0.8])
    assert s2.Contact((0, 0), n).normal.tobytes() == n.tobytes()


def test_tiny_normals_are_still_zero():
    for build in (lambda: s3.Contact((0, 0, 0), (1e-13, 0, 0), 0.5),
                  lambda: s2.Stance.from_arrays([[0, 0]], [[1e-200, 0.0]], 0.5)):
        with pytest.raises(s2.StanceError, match="normal must be non-zero"):
            build()


# ------------------------------------------------------------------ bad input, accepted before


def test_generators_that_pull_are_refused():
    gens = [[0, 0, 1], [0, 0, -1], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]]
    with pytest.raises(s2.StanceError, match=r"contact 0: generator 1 .* pulls"):
        s3.Stance([((0, 0, 0), (0, 0, 1), .5, gens), ((1, 0, 0), (0, 0, 1), .5)])
    with pytest.raises(s2.StanceError, match=r"contact 1: generator 0 .* pulls"):
        s3.Stance.from_arrays(SQUARE[:2], [[0, 0, 1]] * 2, 0.5, [None, [[1.0, 0.0, 0.0]]])


POLY = s2.ConvexPolygon.from_points([[0, 0], [1, 0], [0, 1]])


def _regions():
    """One region of every polygon type that has ``contains(tol=)``."""
    st2 = s2.Stance([((0, 0), (0, 1), .5), ((1, 0), (0, 1), .5)])
    st3 = s3.Stance.from_arrays(SQUARE, [[0, 0, 1]] * 4, 0.5)
    return [POLY, s2.ConvexPolygon.plane(), s2.ConvexPolygon.empty(), s3.cross_section(st3),
            s3.support_polygon(st3), s2.robust_region(st2, s2.WrenchBox.symmetric(0.1, 0.01)),
            s2.feasible_strip(st2)]


@pytest.mark.parametrize("tol, what", [(np.nan, "finite"), (-1.0, ">= 0"), (np.inf, "finite"),
                                       ("a", "number")])
def test_contains_refuses_bad_tolerances(tol, what):
    for R in _regions():
        with pytest.raises(s2.StanceError, match=f"contains: tol must be (be )?.*{what}"):
            R.contains([0.5, 0.5], tol=tol)


@pytest.mark.parametrize("call, match", [
    (lambda: POLY.support([np.nan, 0]), "support: direction must be finite"),
    (lambda: POLY.support([1, 0, 0]), r"support: direction must have shape \(2,\)"),
    (lambda: POLY.translated([np.nan, 0]), "translated: offset must be finite"),
    (lambda: POLY.translated([1, 2, 3]), r"translated: offset must have shape \(2,\)"),
    (lambda: POLY.transformed(2 * np.eye(2)), "transformed: matrix must be orthogonal"),
    (lambda: POLY.transformed(np.eye(3)), r"transformed: matrix must have shape \(2, 2\)"),
    (lambda: POLY.transformed(np.eye(2), [np.inf, 0]), "transformed: offset must be finite"),
    (lambda: POLY.hausdorff("x"), "hausdorff: other must be a ConvexPolygon"),
    (lambda: POLY.intersection(None), "intersection: other must be a ConvexPolygon"),
    (lambda: s2.ConvexPolygon.from_halfplanes([[1, 0, 0]], [1]), r"normals must have shape \(m, 2\)"),
    (lambda: s2.ConvexPolygon.from_halfplanes([[1, 0]], [[1, 2]]), r"offsets must have shape \(m,\)"),
    (lambda: s2.ConvexPolygon.from_halfplanes([[1, 0]], [1], tol=np.nan), "halfplanes: tol must be finite"),
    (lambda: s2.ConvexPolygon.from_halfplanes("ab", [1]), "halfplanes: normals must be an array of numbers"),
])
def test_polygon_arguments_are_checked_by_name(call, match):
    with pytest.raises(s2.StanceError, match=match):
        call()


def test_reflection_keeps_the_boundary_counter_clockwise():
    R = POLY.transformed([[-1.0, 0.0], [0.0, 1.0]], (2.0, 0.0))
    v = R.vertices
    signed = 0.5 * np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
    assert signed == pytest.approx(0.5)
    assert R.contains([1.8, 0.1]) and not R.contains([2.2, 0.1])


FLAT = [[0, 0, 1]] * 4
STANCE2 = s2.Stance([((0, 0), (0, 1), .5), ((1, 0), (0, 1), .5)])
STANCE3 = s3.Stance.from_arrays(SQUARE, [[0, 0, 1]] * 4, 0.5)


@pytest.mark.parametrize("call, match", [
    (lambda: s2.hull_strip(STANCE2, tol=np.nan), "hull_strip: tol must be finite"),
    (lambda: s2.hull_strip(STANCE2, tol=-1), "hull_strip: tol must be >= 0"),
    (lambda: s2.balancing_forces(STANCE2, [[0.5, 0], [5, 0]]), r"balancing_forces: com must be one point"),
    (lambda: STANCE3.transformed(2 * np.eye(3)), "transformed: rotation must be orthogonal"),
    (lambda: STANCE3.transformed(np.diag([1.0, 1.0, -1.0])), r"transformed: rotation must be a rotation"),
    (lambda: STANCE3.transformed(np.eye(2)), r"transformed: rotation must have shape \(3, 3\)"),
    (lambda: STANCE3.transformed(None, [0, np.nan, 0]), "transformed: translation must be finite"),
    (lambda: STANCE2.transformed(np.nan), "transformed: rotation must be finite"),
    (lambda: STANCE2.transformed("x"), "transformed: rotation must be a number"),
    (lambda: s3.Stance(None), "contacts must be an iterable"),
    (lambda: s3.Stance(5), "contacts must be an iterable"),
    (lambda: s2.Stance(None), "contacts must be an iterable"),
    (lambda: s3.Stance.from_arrays(SQUARE, FLAT, .5, generators=5), "generators must be a sequence"),
    (lambda: s3.cross_sections(5), "cross_sections: stances must be a sequence"),
    (lambda: s3.Stance.from_arrays([[0, 0, 0], [1, 0]], FLAT[:2], .5), "positions must be an array"),
    (lambda: s3.Stance.from_arrays([["a", "b", "c"]], FLAT[:1], .5), "positions must be an array"),
    (lambda: s3.Stance.from_arrays(SQUARE, [[0, 0, 1], [0, 1]] * 2, .5), "normals must be an array"),
    (lambda: s3.Stance.from_arrays(SQUARE, FLAT, [[.5, .5]]), "mu must be"),
    (lambda: s3.Stance.from_arrays(np.zeros((0, 3)), np.zeros((0, 3)), .5), r"positions must have shape"),
    (lambda: s2.Stance.from_arrays([[0, 0], [1]], [[0, 1]] * 2, .5), "positions must be an array"),
])
def test_bad_arguments_are_refused_by_name(call, match):
    with pytest.raises(s2.StanceError, match=match):
        call()


# ------------------------------------------------------------------ found by tests/test_fuzz.py


@pytest.mark.parametrize("call, match", [
    (lambda: s3.is_feasible(STANCE3, [[np.nan], [0.0, 0.0]]), "com must be an array"),
    (lambda: s2.WrenchBox.symmetric(object(), 0.01), "kappa must be a number"),
    (lambda: s2.WrenchPolygon(object()), "vertices must be an array"),
    (lambda: STANCE2.subset(None), "subset: indices must be a sequence"),
    (lambda: STANCE2.subset(["x"]), "subset: indices must be integers"),
    (lambda: s2.feasible_strip(STANCE2).shifted(np.nan), "shifted: delta must be finite"),
    (lambda: s3.cross_section(STANCE3).to_world([np.nan, 0]), "points must be finite"),
    (lambda: s3.cross_section(STANCE3).to_world([0, 0], "up"), "to_world: height must be a number"),
    (lambda: s3.cross_section(STANCE3).from_world([[0, 0]]), r"points must have shape \(n, 3\)"),
    (lambda: s3.Stance.from_arrays(SQUARE[:1], FLAT[:2], 0.5), "normals must have the shape of positions"),
])
def test_fuzzed_arguments_are_refused_by_name(call, match):
    with pytest.raises(s2.StanceError, match=match):
        call()


def test_2d_strip_of_a_tiny_stance_is_exact():
    """Two frictionless contacts 1e-7 m apart: the LP strip was [-5e-8, 0] (HiGHS and the polish
    decided torques of 1e-7 with absolute tolerances); posed in units of the stance it is
    [-1e-7, 0], as the pairwise hull says."""
    st = s2.Stance.from_arrays([[0.0, 0.0], [-1e-7, 0.0]], [[0.0, 1.0]] * 2, 0.0)
    for strip in (s2.feasible_strip(st), s2.hull_strip(st)):
        lo, hi = strip.x_interval()
        assert lo == pytest.approx(-1e-7, rel=1e-9) and abs(hi) <= 1e-20, strip


def test_3d_methods_agree_on_a_tiny_stance():
    """A 3e-7 m stance: cdd's zero tests and the LP check (absolute, for metre-sized data) made
    vertex enumeration raise SolverError; in units of the stance every method gives the section
    of the same stance 1e7 times larger, scaled."""
    P = np.array([[-3e-07, -1e-07, 0.0], [-1e-07, -1e-07, 0.0], [-3e-07, -3e-07, -1e-07]])
    N = [[0.0, 0.5, 0.866], [0.9998, 0.0, 0.0175], [0.0, 0.0, 1.0]]
    small = {m: s3.cross_section(s3.Stance.from_arrays(P, N, 1.0), method=m, edges=4) for m in METHODS}
    big = s3.cross_section(s3.Stance.from_arrays(P * 1e7, N, 1.0), edges=4)
    for m, R in small.items():
        assert R.status == big.status, (m, R, big)
        scaled = s2.ConvexPolygon.from_halfplanes(R.normals, R.offsets * 1e7)
        assert scaled.hausdorff(big) <= 1e-9, (m, scaled.hausdorff(big))


@pytest.mark.parametrize("size", [1e-4, 1e4])
def test_oracles_decide_relative_to_the_stance(size):
    """A CoM 1e-7 of the stance's size outside its region: HiGHS' absolute 1e-10 accepted it
    for a 1e-4 m stance (1e-11 m of torque); with moments in units of the stance it is refused
    at every size, and a point as far inside is accepted."""
    st2 = s2.Stance.from_arrays(np.array([[0.0, 0.0], [1.0, 0.0]]) * size, [[0.0, 1.0]] * 2, 0.5)
    st3 = s3.Stance.from_arrays(SQUARE * size, FLAT, 0.5)
    for d, expect in ((1e-7, False), (-1e-7, True)):
        x = (1.0 + d) * size
        assert s2.is_feasible(st2, [x, 0.3 * size]) is expect, (d, size)
        assert s3.is_feasible(st3, [x, 0.5 * size]) is expect, (d, size)


@pytest.mark.parametrize("offset", [1e12, 1e50, 1e200])
def test_far_stances_keep_their_shape(offset):
    """A 1 m triangle of flat contacts 1e12 m out was called a segment (the rank test of
    ``dimension`` was relative to the coordinates, 1 m there); three contacts that rounding
    makes coincident at 1e50 m gave "empty" (their centroid, a sum of 24 quotients, was 1e34 m
    off) and a SolverError. Centred on the box of the contacts, every method gives the triangle
    (1e12) or the point (1e50, 1e200)."""
    tri = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]) + offset
    st = s3.Stance.from_arrays(tri, FLAT[:3], 0.5)
    for m, R in _sections(st).items():
        if offset == 1e12:
            assert R.status == "polygon" and R.area == pytest.approx(0.5, rel=1e-3), (m, R)
        else:
            assert R.status == "point" and np.array_equal(R.vertices, [[offset, offset]]), (m, R)


@pytest.mark.parametrize("build", [lambda: s2.Wrench((1e200, 1e200)),
                                   lambda: s3.Wrench3((0.0, 0.0, -1.5e154), (0.0, 0.0, 0.0))])
def test_forces_whose_norm_overflows_are_refused(build):
    with pytest.raises(s2.StanceError, match="wrench: force is too large"):
        build()
