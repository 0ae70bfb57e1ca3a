"""Regressions of issues 16 and 19 on the exact-cone side: the module layout (one job per
module, the membership oracle independent), immutable results with documented equality, the
region interface, a refused ``contains`` tolerance, scale invariance, squeezing walls and huge
friction coefficients. Each test failed before its fix.
"""

from __future__ import annotations

import ast
import dataclasses
import importlib
import math
import pathlib
import types

import numpy as np
import pytest
from strategies3d import TOL
from strategies_exact import assert_subset, hausdorff, random_stance

import stance3d as s3
from stance2d import ConvexPolygon, StanceError
from stance3d.exact import refine as refine_mod
from stance3d.exact.data import exact_data
from stance3d.exact.membership import is_feasible_exact

EXACT = pathlib.Path(s3.__file__).parent / "exact"
TRIPOD = s3.Stance.from_arrays([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 1]] * 3, 0.5)
# the 3-contact stance of issue 19, item 2
P19 = np.array([[.38196, -.12207, -.07513], [.25305, -.39723, -.08965], [-.16889, -.21577, .02122]])
N19 = [[.15166, .24091, .95863], [.40826, .39331, .82379], [.0782, .34294, .9361]]


def _imports(module: str) -> list[tuple[str, list[str]]]:
    tree = ast.parse((EXACT / f"{module}.py").read_text())
    return [(n.module or "", [a.name for a in n.names]) for n in ast.walk(tree)
            if isinstance(n, ast.ImportFrom)]


# ------------------------------------------------------------------ layout (issue 16)


def test_the_exact_package_has_one_module_per_job():
    for name in ("data", "barrier", "certify", "refine", "reference", "membership", "section", "plane"):
        importlib.import_module(f"stance3d.exact.{name}")
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("stance3d.exact.socp")
    assert s3.is_feasible_exact is importlib.import_module("stance3d.exact.membership").is_feasible_exact
    membership = importlib.import_module("stance3d.exact.membership")
    assert s3.exact_balancing_forces is membership.exact_balancing_forces


def test_the_membership_oracle_shares_nothing_with_the_section_code():
    """It reads the stance directly: no import of the section's data, barrier, certifier,
    reference solvers, refinement or section."""
    section_code = ("data", "barrier", "certify", "reference", "refine", "section")
    for module, _ in _imports("membership"):
        assert module.split(".")[-1] not in section_code, module


def test_no_exact_module_reaches_into_the_barriers_private_state():
    for path in EXACT.glob("*.py"):
        if path.stem == "barrier":
            continue
        tree = ast.parse(path.read_text())
        private = [n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)
                   and isinstance(n.value, ast.Name) and n.value.id == "kb" and n.attr.startswith("_")]
        assert not private, (path.name, private)
        for module, names in _imports(path.stem):
            if module.endswith("barrier"):
                assert not [x for x in names if x.startswith("_")], (path.name, names)


def test_the_refinement_returns_a_frozen_named_result():
    data = exact_data(TRIPOD)
    from stance3d.exact.section import native_oracle

    run = refine_mod.refine(data, native_oracle(data, 1e-6), 1e-6, 100.0, 1e6)
    assert isinstance(run, refine_mod.Refinement)
    assert run.bound <= 1e-6 and not run.empty and run.rounds >= 1 and len(run.S.C) == len(run.S.outer)
    with pytest.raises(dataclasses.FrozenInstanceError):
        run.bound = 0.0  # type: ignore[misc]
    br = refine_mod.Bracket(run.S, run.outer, run.inner, run.inner, 100.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        br.half = 1.0  # type: ignore[misc]


def test_the_boundary_piece_finders_are_separate():
    """The symmetric triangle (straight edges only) through the edge finder alone."""
    from stance3d.silhouette import boundary as bd

    ang = np.radians([0, 120, 240])
    a = np.radians(20)
    P = np.column_stack([np.cos(ang), np.sin(ang), np.zeros(3)])
    N = np.column_stack([-np.sin(a) * np.cos(ang), -np.sin(a) * np.sin(ang), np.full(3, np.cos(a))])
    st = s3.Stance.from_arrays(P, N, 0.5)
    B = s3.exact_boundary(st)
    A = bd._Affine(B.system)
    items = bd._edge_pieces(A, st, B.section)
    assert len(items) == 3 and all(p[2][0].kind == "straight" for p in items)
    arcs = bd._closed(A, items)
    assert [x.kind for x in arcs] == ["straight"] * 3
    for x, y in zip(arcs, B.arcs, strict=True):
        assert np.array_equal(x.points, y.points)


# ------------------------------------------------------------------ immutable results (issue 16)


def test_an_exact_section_is_immutable_with_identity_equality():
    E = s3.cross_section(TRIPOD, friction="exact")
    for name in ("points", "modes", "values", "directions", "forces", "rays", "frame"):
        arr = getattr(E, name)
        assert not arr.flags.writeable, name
        with pytest.raises(ValueError):
            arr[...] = arr
    assert isinstance(E.stats, types.MappingProxyType)
    with pytest.raises(TypeError):
        E.stats["solves"] = 0  # type: ignore[index]
    with pytest.raises(dataclasses.FrozenInstanceError):
        E.tol = 1.0  # type: ignore[misc]
    F = s3.cross_section(TRIPOD, friction="exact")
    assert E == E and E != F and not (E == F)  # identity, as documented; no exception
    assert hash(E) == hash(E) and len({E: 1, F: 2}) == 2


def test_an_exact_boundary_fills_no_cache_and_has_identity_equality():
    st = s3.Stance.from_arrays(P19, N19, 0.6)
    B = s3.exact_boundary(st)
    modes = B._modes
    assert isinstance(modes, types.MappingProxyType)
    before = dict(modes)
    for theta in np.linspace(0, 2 * np.pi, 7):
        B.support_point(theta)
    assert B._modes is modes and dict(B._modes) == before
    assert all(a.mode in modes for a in B.arcs if a.kind == "curved")
    assert not B.points.flags.writeable and not B.arcs[0].points.flags.writeable
    assert B == B and hash(B) == hash(B)
    S = B.system
    assert not hasattr(S, "_cache")
    d = S.degrees(("sliding",) * 3)
    d["constraint"] = -1  # a caller's copy: the next call is unaffected
    assert S.degrees(("sliding",) * 3)["constraint"] == 8
    assert S == S and hash(S) == hash(S)


# ------------------------------------------------------------------ the region interface (issue 16)


def test_an_exact_section_has_the_region_interface():
    E = s3.cross_section(TRIPOD, friction="exact")
    assert E.status == "polygon" and not E.is_empty
    assert isinstance(E.inner, ConvexPolygon) and isinstance(E.outer, ConvexPolygon)
    assert E.area_bounds == (E.inner.area, E.outer.area)
    assert E.inner.area <= 0.5 <= E.outer.area and E.area == 0.5 * sum(E.area_bounds)
    assert E.contains([0.2, 0.2]) == 1 and E.hausdorff_bound <= E.tol
    lo, hi = s3.margin_bounds(E, [0.2, 0.2])
    assert lo == s3.polygon_margin(E.inner, [0.2, 0.2]) and hi == s3.polygon_margin(E.outer, [0.2, 0.2])
    assert 0.0 <= hi - lo <= E.hausdorff_bound + 1e-12


@pytest.mark.parametrize("tol", [math.nan, -1e-9, -math.inf, math.inf, "0.1", None, True])
def test_contains_refuses_a_bad_tolerance(tol):
    E = s3.cross_section(TRIPOD, friction="exact")
    with pytest.raises(StanceError, match="tol"):
        E.contains([0.2, 0.2], tol=tol)


def test_contains_with_a_tolerance_widens_both_sides():
    E = s3.cross_section(TRIPOD, friction="exact")
    p = np.array([0.5 + 1e-3, 0.5 + 1e-3])  # just outside the hypotenuse x + y <= 1
    assert E.contains(p) == -1 and E.contains(p, tol=1e-2) == 1


# ------------------------------------------------------------------ scale invariance (issue 19.2)


@pytest.mark.parametrize(("scale", "tol"), [(1e-3, 1e-10), (1e3, 1e-4)])
def test_scaling_a_stance_scales_its_section_at_the_same_cost(scale, tol):
    """The stance of issue 19 at tol 1e-7 against the same stance scaled by ``scale`` at the same
    relative tol: converged, the scaled section within the two bounds, a similar solve count
    (before: 118 s, 66,648 solves, converged=False at scale 1e-3)."""
    base = s3.cross_section(s3.Stance.from_arrays(P19, N19, 0.6), friction="exact", tol=1e-7)
    E = s3.cross_section(s3.Stance.from_arrays(P19 * scale, N19, 0.6), friction="exact", tol=tol)
    assert base.converged and E.converged, (base, E)
    assert E.status == base.status == "polygon"
    inner = ConvexPolygon.from_points(base.inner.vertices * scale)
    outer = ConvexPolygon.from_points(base.outer.vertices * scale)
    assert_subset(inner, E.outer, "scaled base inner in the scaled section's outer", slack=1e-12 * scale)
    assert_subset(E.inner, outer, "scaled section's inner in the scaled base outer", slack=1e-12 * scale)
    assert hausdorff(inner, E.inner) <= (base.hausdorff_bound * scale + E.hausdorff_bound) * (1 + 1e-6)
    assert 0.5 <= E.stats["solves"] / base.stats["solves"] <= 2.0, (E.stats, base.stats)
    assert E.stats["length_scale"] == pytest.approx(base.stats["length_scale"] * scale, rel=1e-12)


def test_the_tolerance_is_checked_relative_to_the_stance_size():
    tiny = s3.Stance.from_arrays(P19 * 1e-4, N19, 0.6)  # L = 3.3e-5 m
    E = s3.cross_section(tiny, friction="exact", tol=1e-12)  # 3e-8 of its size (refused before)
    assert E.converged and E.hausdorff_bound <= 1e-12
    with pytest.raises(StanceError, match="below what double precision certifies"):
        s3.cross_section(s3.Stance.from_arrays(P19 * 1e3, N19, 0.6), friction="exact", tol=1e-8)


# ------------------------------------------------------------------ squeezing walls (issue 19.3)


def test_squeezing_walls_have_the_line_as_outer_bound():
    """Hands at height 1 m on facing vertical walls: the section is the line y = 0. Before,
    the outer bound was the whole 200 m window (bound 100 m); the circumscribed polyhedral
    section's half-planes (which contain the exact section) now cut it to the line."""
    st = s3.Stance.from_arrays([[-.5, 0, 1], [.5, 0, 1]], [[1, 0, 0], [-1, 0, 0]], .5)
    E = s3.cross_section(st, friction="exact")
    poly = s3.cross_section(st, edges=16, cone="circumscribed")
    assert E.status == poly.status == "unbounded" and E.converged, E
    assert E.hausdorff_bound <= E.tol and E.stats["polyhedral_cuts"] > 0
    assert np.allclose(np.sort(E.rays[:, 0]), [-1.0, 1.0], atol=1e-9)
    assert max(E.outer.support((0.0, 1.0)), E.outer.support((0.0, -1.0))) <= E.hausdorff_bound + TOL
    assert E.inner.support((1.0, 0.0)) >= E.window - 1e-6 and E.inner.support((-1.0, 0.0)) >= E.window - 1e-6
    # sound on both sides, by the independent oracle
    assert E.contains([3.0, 1e-4]) == -1 and not s3.is_feasible_exact(st, [3.0, 1e-4, 0.0])
    assert E.contains([3.0, 0.0], tol=1e-9) == 1 and s3.is_feasible_exact(st, [3.0, 0.0, 0.0])


# ------------------------------------------------------------------ huge friction (issue 19.4)


@pytest.mark.parametrize("mu", [1e2, 1e3, 1e4])
def test_flat_contacts_with_huge_friction_give_the_support_polygon(mu):
    square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    E = s3.cross_section(s3.Stance.from_arrays(square, [[0, 0, 1]] * 4, mu), friction="exact")
    want = ConvexPolygon.from_points(square[:, :2])
    assert E.status == "polygon" and E.converged, E
    assert_subset(E.inner, want, f"mu={mu}: inner in the square")
    assert_subset(want, E.outer, f"mu={mu}: square in outer")
    assert hausdorff(E.inner, want) <= E.hausdorff_bound + TOL


@pytest.mark.parametrize("seed", [6, 9, 0])
def test_uneven_stances_with_mu_1e4_converge_and_are_bracketed(seed):
    """mu = 1e4 (the largest accepted) on uneven stances tilted to 60 degrees, whose sections
    are unbounded: before, seeds 6 and 9 ended with bounds of 130-140 m (phase I could not
    certify the rays of cones that are near half-spaces). Now converged, the section of
    mu = 1e3 inside it (more friction never shrinks it), its inner set inside the circumscribed
    16-edge section and the inscribed one's points not outside it."""
    st0 = random_stance(seed, k_range=(2, 6), tilt_max=60.0)
    st = s3.Stance.from_arrays(st0.positions, st0.normals, 1e4)
    E = s3.cross_section(st, friction="exact")
    assert E.converged and not E.inner.is_empty, E
    smaller = s3.cross_section(s3.Stance.from_arrays(st0.positions, st0.normals, 1e3), friction="exact")
    assert not smaller.inner.is_empty
    assert np.all(E.contains(smaller.inner.vertices, tol=1e-9) >= 0)
    circ = s3.cross_section(st, edges=16, cone="circumscribed")
    assert np.all(circ.contains(E.inner.vertices, tol=1e-9))
    ins = s3.cross_section(st, edges=16)
    pts = ins.vertices if len(ins.vertices) else ins.anchors
    assert len(pts) and np.all(E.contains(pts, tol=1e-9) >= 0)


def test_outer_bound_with_a_vertex_turning_back_by_rounding_is_its_hull():
    """Was: StanceError from the checked ConvexPolygon construction ("the turn at vertex 114 is
    -7.6e-09 rad"): the clipping's micro-edges left a vertex dented inward by rounding. This is
    the stance hypothesis drew in the suite (test_exact_cones_of_scaled_friction_bracket_...)."""
    P = [[-0.324, 0.006, 0.0], [0.495, 0.4297, 0.1436], [-0.309, -0.013, 0.001], [0.05, -0.354, 0.172]]
    N = [[0.1403831809675789, -0.3907291298336995, 0.9097380444945808], [0.0, -0.0, 1.0],
         [-0.40565039736000347, 0.10869369638197707, 0.9075425254435705],
         [-0.4271357226968512, -0.09861205166413226, 0.898794046299167]]
    mu = np.array([0.0, 0.09821998248356417, 0.0, 0.0])
    for N_edges in (4, 8):
        c = math.cos(math.pi / N_edges)
        for scale in (c, 1.0 / c):
            E = s3.cross_section(s3.Stance.from_arrays(P, N, mu * scale), friction="exact", tol=1e-6)
            if not E.is_empty:
                assert E.inner.hausdorff(E.outer) <= E.hausdorff_bound + 1e-12
                assert np.all(E.outer.contains(E.inner.vertices, tol=1e-9))


def test_the_arc_clip_is_the_full_clip():
    """``plane.clip_arc`` (which follows the cut vertex around a convex polygon) gives the
    vertices of ``plane.clip`` (which tests every vertex against every half-plane) to the bit,
    for half-planes in angular order (as the refinement sends them) or not, cutting nothing,
    through vertices, by rounding-level offsets, or everything; polygons with repeated vertices
    (made by earlier cuts) included."""
    from stance3d.exact import plane

    rng = np.random.default_rng(11)
    kinds = set()
    for _ in range(600):
        a = np.sort(rng.uniform(-np.pi, np.pi, rng.integers(3, 60)))
        r = rng.uniform(0.5, 3, len(a))[:, None]
        V = plane.hull(np.ascontiguousarray(np.c_[np.cos(a), np.sin(a)] * r))
        if len(V) < 3:
            continue
        b = rng.uniform(-np.pi, np.pi, rng.integers(1, 150))
        if rng.random() < 0.7:
            b = np.sort(b)
        C = np.ascontiguousarray(np.c_[np.cos(b), np.sin(b)])
        depth = rng.uniform(-0.2, 0.5, len(b)) * rng.choice([1.0, 1e-3, 1e-15, 0.0], len(b))
        h = np.max(C @ V.T, axis=1) - depth
        if rng.random() < 0.05:
            h[:] = -5.0
        full, arc = plane.clip(V, C, h), plane.clip_arc(V, C, h)
        assert full.shape == arc.shape and np.array_equal(full, arc)
        same = len(full) == len(V) and np.array_equal(full, V)
        kinds.add("empty" if not len(full) else "same" if same else "cut")
    assert kinds == {"empty", "cut", "same"}


def test_the_descent_distance_is_the_exact_distance_past_micro_edges():
    """``plane.distance`` (a descent from the previous vertex's edge, restarted by a scan where
    its nearest point is not certified by the normal cone) equals ``plane.distance_scan`` (every
    edge) on random nested polygons whose inner one has clusters of vertices ~1e-8 apart (as
    clusters of support points make), with the outer one just outside: there the distances to
    successive edges are not unimodal and a plain descent stopped at a local minimum (in 4 of
    these 400 cases before the restart)."""
    from stance3d.exact import plane

    rng = np.random.default_rng(5)
    for _ in range(400):
        a = np.sort(rng.uniform(-np.pi, np.pi, rng.integers(3, 60)))
        r = rng.uniform(0.5, 1.5)
        H = np.c_[np.cos(a), np.sin(a)] * r
        H = plane.hull(np.ascontiguousarray(np.vstack([H + rng.normal(0, 1e-8, H.shape) for _ in range(3)])))
        b = np.sort(rng.uniform(-np.pi, np.pi, rng.integers(3, 200)))
        V = plane.hull(np.ascontiguousarray(np.c_[np.cos(b), np.sin(b)] * r * (1 + rng.uniform(1e-6, 1e-2))))
        d, _ = plane.distance(V, H)
        e, _ = plane.distance_scan(V, H)
        np.testing.assert_allclose(d, e, rtol=1e-9, atol=1e-15)


def test_a_squeeze_between_coincident_contacts_is_not_a_ray():
    """Two contacts at one point whose cones oppose each other can squeeze with no net force and
    no torque about any CoM: a primal direction with exactly zero gain, which rounding in its
    projection made ~1e-10 positive and the ray test (gain above 1e-12 of its terms) took for a
    recession direction, so the section became unbounded in every direction. It is a point:
    inside the inscribed 8-gon section (which contains it, its cones being larger), as every
    polyhedral method finds, and the exact membership oracle holds at it."""
    P = [[0.302, 0.027, -0.0552], [0.302, 0.027, -0.0552], [0.2733, 0.5, 0.247], [0.4079, -0.5, -0.094]]
    N = [[0.6425006865450612, 0.7391124914192472, 0.20225131103940538],
         [-0.18536957578422822, -0.7547144928928124, 0.6293203910498375],
         [0.5721792329799458, 0.0400106696225707, 0.8191520442889918],
         [-0.5838180817877833, -0.7437484952462049, 0.32556815445715676]]
    mu = np.array([1.0, 1.0688778291858916, 0.1, 0.8036234301969712])
    inscribed = [s3.cross_section(s3.Stance.from_arrays(P, N, mu), edges=8, method=m)
                 for m in ("shadow", "vertex-enumeration", "projection")]
    assert all(p.dimension == 0 for p in inscribed)
    stance = s3.Stance.from_arrays(P, N, mu * math.cos(math.pi / 8))
    ex = s3.cross_section(stance, friction="exact", tol=1e-7)
    assert ex.status != "unbounded" and not np.isfinite(ex.rays).any()
    assert not ex.inner.is_empty
    assert_subset(ex.inner, inscribed[1], "exact inner in the inscribed section")
    for p in ex.inner.vertices:
        assert is_feasible_exact(stance, np.append(p, 0.0))


def test_the_dual_margin_certifies_exactly_the_duals_inside_the_cones():
    """``barrier.dual_margin`` decides most cones in plain double with a rounding bound and the
    close ones in double-double (issue 17): against exact rational arithmetic, a positive margin
    must mean every ``u_i = B_i y - E_i c`` strictly inside its cone, and every dual whose cones
    all have a relative margin above 1e-9 must be certified. The duals are the solver's own
    (central-path points near the cones' boundaries, where the support solves end) moved along
    random directions by 1e-17 .. 1e-3 of their size, and the floats around where such a line
    leaves the cones (found by bisection on the exact margin), so that they straddle the
    boundary down to rounding."""
    from fractions import Fraction

    from stance3d.exact import barrier as kb

    feet = [[0.35, 0.25, 0.2], [0.35, -0.25, 0.1], [-0.35, 0.25, 0.0], [-0.35, -0.25, 0.05]]
    normals = [[-0.47, -0.17, 0.87], [-0.43, 0.25, 0.87], [0.22, -0.13, 0.97], [0.09, 0.15, 0.98]]
    data = exact_data(s3.Stance.from_arrays(feet, normals, 0.4))
    rng = np.random.default_rng(17)
    C = refine_mod.uniform(12)
    t = 20.0 * 4 / 1e-7
    status, _, _, _, Y, _, _ = kb.support_batch(data.B, data.E, data.b, data.offset, C, np.zeros((12, 4)),
                                                np.zeros(12, np.bool_), t, t)
    assert (status == kb.OK).all()

    def dyadic(x):
        """A float as an exact (integer, exponent) pair."""
        m, e = math.frexp(float(x))
        return int(m * 2.0**53), e - 53

    def exact_sum(terms):
        """The exact sum of dyadic (integer, exponent) terms."""
        low = min(e for _, e in terms)
        return sum(m << (e - low) for m, e in terms), low

    Bd = [[[dyadic(v) for v in row] for row in Bi] for Bi in data.B]
    Ed = [[[dyadic(-v) for v in row] for row in Ei] for Ei in data.E]

    def exact(c, y):
        """The smallest relative cone margin d / |u|_1^2 of y in exact arithmetic (signed; -1
        where u0 <= 0)."""
        cd, yd = [dyadic(v) for v in c], [dyadic(v) for v in y]
        worst = np.inf
        for Bi, Ei in zip(Bd, Ed, strict=True):
            u = [exact_sum([(Bi[r][q][0] * yd[q][0], Bi[r][q][1] + yd[q][1]) for q in range(4)]
                           + [(Ei[r][j][0] * cd[j][0], Ei[r][j][1] + cd[j][1]) for j in range(2)])
                 for r in range(3)]
            d, e = exact_sum([(u[0][0] ** 2, 2 * u[0][1]), (-u[1][0] ** 2, 2 * u[1][1]),
                              (-u[2][0] ** 2, 2 * u[2][1])])
            size = sum(Fraction(abs(m)) * Fraction(2) ** e1 for m, e1 in u)
            worst = min(worst, float(Fraction(d) * Fraction(2) ** e / size**2) if u[0][0] > 0 else -1.0)
        return worst

    seen = {"certified": 0, "refused": 0, "required": 0, "outside within 1e-12": 0}
    for c, y0 in zip(C, Y, strict=True):
        c = np.ascontiguousarray(c)
        duals = [y0 + s * np.abs(y0).max() * rng.standard_normal(4) for s in 10.0 ** rng.uniform(-17, -3, 20)]
        for _ in range(2):  # the floats around the exit of a line from the cones
            v = rng.standard_normal(4) * np.abs(y0).max()
            lo, hi = 0.0, 1.0
            while exact(c, y0 + hi * v) > 0.0 and hi < 1e6:
                hi *= 2.0
            if not hi < 1e6:  # a line inside the cones' recession cone: none to cross
                continue
            for _ in range(64):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if exact(c, y0 + mid * v) > 0.0 else (lo, mid)
            duals += [y0 + s * v for s in np.linspace(lo - 4e-15 * lo, hi + 4e-15 * hi, 12)]
        for y in duals:
            rel = exact(c, y)
            certified = kb.dual_margin(data.B, data.E, c, y) > kb.DUAL_MARGIN
            if certified:
                assert rel > 0.0, (c, y, rel)  # sound: never a dual outside a cone
            if rel > 1e-9:
                seen["required"] += 1
                assert certified, (c, y, rel)  # and not needlessly strict
            seen["certified" if certified else "refused"] += 1
            seen["outside within 1e-12"] += -1e-12 < rel <= 0.0
    # the sample does reach both sides of the boundary, down to rounding
    assert min(seen.values()) >= 20, seen
