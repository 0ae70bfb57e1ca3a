"""ConvexPolygon: half-plane intersection, hulls, unbounded and degenerate sets, measures.

The half-plane intersection is checked against two independent constructions: a brute-force
membership grid and the enumeration of all pairwise intersections of the boundary lines.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from strategies import TOL, snapped

from stance2d import ConvexPolygon, StanceError

# Coordinates on a 1 cm grid (exact degeneracies: repeated and collinear points) or floats at
# least 1e-6 m from zero: points 1e-106 m apart are distinct for the hull but one vertex for the
# 1e-12-relative tolerance of from_halfplanes, which is not a meaningful comparison.
grid_coords = st.integers(-100, 100).map(lambda i: i / 100.0)
coords = st.one_of(grid_coords, snapped(st.floats(-1.0, 1.0)))
point_clouds = st.lists(st.tuples(coords, coords), min_size=1, max_size=20)
grid_clouds = st.lists(st.tuples(grid_coords, grid_coords), min_size=1, max_size=20)


@st.composite
def halfplane_sets(draw, bounded: bool = False, min_size: int = 1, max_size: int = 8):
    """Random half-planes ``N x <= c`` (non-unit normals); ``bounded`` adds the box |x|,|y| <= 2."""
    m = draw(st.integers(min_size, max_size))
    # angles on a 0.001 degree grid: normals are exactly parallel or >= 1.7e-5 rad apart. Lines
    # 1e-11 rad apart meet in a vertex that rounding of the offsets alone moves by 1e-16 / 1e-11
    # = 1e-5 m, an ill-conditioning no exact method removes and no 1e-9 comparison survives.
    ang = [draw(st.one_of(st.integers(0, 359).map(float), st.floats(0.0, 360.0).map(lambda a: round(a, 3))))
           for _ in range(m)]
    scale = [draw(st.floats(0.2, 5.0)) for _ in range(m)]
    N = np.array([[s * math.cos(math.radians(a)), s * math.sin(math.radians(a))]
                  for a, s in zip(ang, scale, strict=True)]).reshape(-1, 2)
    c = np.array([s * draw(snapped(st.floats(-0.5, 1.5))) for s in scale]).reshape(-1)
    if bounded:
        N = np.vstack([N, [[1, 0], [-1, 0], [0, 1], [0, -1]]])
        c = np.concatenate([c, [2, 2, 2, 2]])
    return N, c


def same_points(a: np.ndarray, b: np.ndarray, tol: float = TOL) -> bool:
    """Every point of ``a`` is within ``tol`` of one of ``b`` and vice versa."""
    if len(a) == 0 or len(b) == 0:
        return len(a) == len(b)
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    return bool(d.min(axis=1).max() <= tol and d.min(axis=0).max() <= tol)


def signed_area(v: np.ndarray) -> float:
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def pairwise_vertices(N: np.ndarray, c: np.ndarray, tol: float = 1e-10) -> np.ndarray:
    """Brute force: every intersection of two boundary lines that satisfies all constraints."""
    Nu = N / np.linalg.norm(N, axis=1, keepdims=True)
    cu = c / np.linalg.norm(N, axis=1)
    out = []
    for i, j in itertools.combinations(range(len(Nu)), 2):
        M = Nu[[i, j]]
        # nearly parallel lines still meet in a genuine vertex when both bound the set (lines
        # 1e-11 rad apart through one point are a real corner that from_halfplanes keeps)
        if abs(np.linalg.det(M)) < 1e-14:
            continue
        x = np.linalg.solve(M, cu[[i, j]])
        if np.all(Nu @ x <= cu + tol):
            out.append(x)
    return np.array(out).reshape(-1, 2)


# ------------------------------------------------------------------ round trips and brute force


@given(st.one_of(grid_clouds, point_clouds))
@example(pts=[(-1.0, 0.0), (-0.9999999999999999, 0.0)])  # one ulp apart: a point, both ways
@example(pts=[(0.0, 0.01), (-1.0, 0.0), (-0.9999999999999999, 0.0)])  # a triangle, not a 1-ulp edge
def test_from_points_round_trips_through_halfplanes(pts):
    P = ConvexPolygon.from_points(pts)
    Q = ConvexPolygon.from_halfplanes(P.normals, P.offsets)
    assert not P.is_empty and not Q.is_empty
    assert P.is_bounded and Q.is_bounded
    assert P.dimension == Q.dimension
    assert same_points(P.vertices, Q.vertices)
    # the hull contains every input point, and its vertices are input points (exactly: the
    # monotone chain only selects)
    arr = np.asarray(pts, float)
    assert np.all(P.contains(arr, tol=1e-12))
    assert np.linalg.norm(P.vertices[:, None] - arr[None], axis=2).min(axis=1).max() == 0.0
    if P.dimension == 2:
        assert signed_area(P.vertices) > 0  # counter-clockwise
        assert signed_area(Q.vertices) > 0
        assert math.isclose(P.area, Q.area, rel_tol=1e-12, abs_tol=1e-15)


@given(grid_clouds)
def test_round_trip_keeps_the_vertex_count_on_grid_points(pts):
    # on a 1 cm grid every hull vertex is a clear corner, so the count must survive exactly
    P = ConvexPolygon.from_points(pts)
    Q = ConvexPolygon.from_halfplanes(P.normals, P.offsets)
    assert len(P.vertices) == len(Q.vertices)


@given(halfplane_sets())
def test_halfplane_intersection_matches_a_membership_grid(hp):
    N, c = hp
    P = ConvexPolygon.from_halfplanes(N, c)
    g = np.linspace(-3.0, 3.0, 61)
    grid = np.array(np.meshgrid(g, g)).reshape(2, -1).T
    slack = grid @ N.T - c  # <= 0 inside each half-plane
    brute = np.all(slack <= 0, axis=1)
    # skip grid points within 1e-6 of a boundary line: membership there is decided by tolerance
    clear = np.min(np.abs(slack) / np.linalg.norm(N, axis=1), axis=1) > 1e-6
    assert np.array_equal(P.contains(grid[clear], tol=0.0), brute[clear])
    if P.is_empty:
        assert not brute.any()
    else:
        # the vertices satisfy every input constraint (to 1e-9 m, relative beyond 1 m: nearly
        # parallel lines meet in genuine vertices ~1e9 m away, whose rounding scales with them)
        size = max(1.0, np.abs(c).max(), np.abs(P.vertices).max(initial=0.0))
        assert np.all(P.vertices @ N.T <= c + TOL * np.linalg.norm(N, axis=1) * size)
        # and the kept half-planes describe the same set on the grid
        kept = (np.all(grid @ P.normals.T - P.offsets <= 0, axis=1) if len(P.normals)
                else np.ones(len(grid), bool))
        assert np.array_equal(kept[clear], brute[clear])


@given(halfplane_sets(bounded=True))
def test_halfplane_vertices_equal_feasible_pairwise_line_intersections(hp):
    N, c = hp
    P = ConvexPolygon.from_halfplanes(N, c)
    brute = pairwise_vertices(N, c)
    if P.is_empty:
        # empty up to the 1e-12 relative tolerance of from_halfplanes
        assert len(pairwise_vertices(N, c, tol=-1e-9)) == 0
        return
    assert P.is_bounded
    assert same_points(P.vertices, brute), (P.vertices, brute)
    if P.dimension == 2:
        assert signed_area(P.vertices) > 0


@given(halfplane_sets(bounded=True, min_size=0))
def test_bounded_intersection_area_matches_hull_of_its_vertices(hp):
    N, c = hp
    P = ConvexPolygon.from_halfplanes(N, c)
    if P.is_empty:
        return
    H = ConvexPolygon.from_points(P.vertices)
    assert math.isclose(P.area, H.area, rel_tol=1e-9, abs_tol=1e-12)
    assert same_points(P.vertices, H.vertices)


# ------------------------------------------------------------------ unbounded, degenerate, empty


def test_half_plane():
    P = ConvexPolygon.from_halfplanes([[0.0, -2.0]], [0.0])  # y >= 0, non-unit normal
    assert not P.is_empty and not P.is_bounded
    assert P.dimension == 2 and P.area == math.inf
    assert len(P.vertices) == 0
    assert P.contains([[1e6, 1e6], [-1e6, 0.0], [0.0, 0.0]]).all()
    assert not P.contains([0.0, -1e-6], tol=0.0)
    assert P.support((0.0, -1.0)) == pytest.approx(0.0, abs=1e-15)
    assert P.support((0.0, 1.0)) == math.inf and P.support((1.0, 0.0)) == math.inf
    assert P.max_height() == math.inf


def test_strip_and_zero_width_line():
    S = ConvexPolygon.from_halfplanes([[1.0, 0.0], [-1.0, 0.0]], [1.0, 1.0])  # |x| <= 1
    assert not S.is_bounded and S.dimension == 2 and S.area == math.inf
    assert S.contains([[1.0, 1e9], [-1.0, -1e9]]).all()
    assert not S.contains([1.1, 0.0])
    assert S.support((1.0, 0.0)) == pytest.approx(1.0)
    assert S.support((1.0, 1e-3)) == math.inf
    rays = S.rays
    assert np.allclose(np.abs(rays @ [0.0, 1.0]), 1.0) and np.allclose(rays @ [1.0, 0.0], 0.0, atol=1e-15)
    L = ConvexPolygon.from_halfplanes([[1.0, 0.0], [-1.0, 0.0]], [0.5, -0.5])  # x = 0.5
    assert not L.is_empty and not L.is_bounded
    assert L.dimension == 1 and L.area == 0.0
    assert L.contains([0.5, 123.0]) and not L.contains([0.5 + 1e-6, 0.0])


def test_wedge():
    W = ConvexPolygon.from_halfplanes([[1.0, -1.0], [-1.0, -1.0]], [0.0, 0.0])  # y >= |x|
    assert W.dimension == 2 and not W.is_bounded and W.area == math.inf
    assert np.allclose(W.vertices, [[0.0, 0.0]])
    # the recession cone is generated by the two edge rays (1, 1) and (-1, 1)
    r = W.rays
    for ray in ([1.0, 1.0], [-1.0, 1.0]):
        ray = np.array(ray) / math.sqrt(2)
        assert np.min(np.linalg.norm(r - ray, axis=1)) <= 1e-12
    assert np.all(r @ [0.0, 1.0] >= np.abs(r @ [1.0, 0.0]) - 1e-12)  # every ray inside the cone
    assert W.contains([[0.0, 5.0], [3.0, 3.0], [-3.0, 3.0]]).all()
    assert not W.contains([1.0, 0.5])
    assert W.distance([0.0, -1.0]) == pytest.approx(1.0, abs=1e-12)
    assert W.distance([3.0, 1.0]) == pytest.approx(math.sqrt(2), abs=1e-12)  # foot on the edge y = x
    assert W.support((0.0, -1.0)) == pytest.approx(0.0, abs=1e-15)


def test_whole_plane():
    for P in (ConvexPolygon.plane(), ConvexPolygon.from_halfplanes(np.zeros((0, 2)), np.zeros(0)),
              ConvexPolygon.from_halfplanes([[0.0, 0.0]], [1.0]),
              ConvexPolygon.from_halfplanes([[1.0, 0.0]], [np.inf])):
        assert not P.is_empty and not P.is_bounded
        assert P.dimension == 2 and P.area == math.inf
        assert P.contains([[1e12, -1e12], [0.0, 0.0]]).all()
        for u in ((1, 0), (0, 1), (-1, 0), (0, -1), (0.3, -0.7)):
            assert P.support(u) == math.inf


def test_point():
    for P in (ConvexPolygon.from_points([[0.25, -0.5]]),
              ConvexPolygon.from_points([[0.25, -0.5], [0.25, -0.5]]),
              ConvexPolygon.from_halfplanes([[1, 0], [-1, 0], [0, 1], [0, -1]], [0.25, -0.25, -0.5, 0.5])):
        assert P.dimension == 0 and P.is_bounded and P.area == 0.0
        assert np.allclose(P.vertices, [[0.25, -0.5]], atol=1e-15)
        assert P.contains([0.25, -0.5]) and not P.contains([0.25, -0.5 + 1e-6])
        assert np.allclose(P.centroid, [0.25, -0.5])


def test_segment():
    for P in (ConvexPolygon.from_points([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]),
              ConvexPolygon.from_halfplanes([[1, -1], [-1, 1], [1, 0], [-1, 0]], [0.0, 0.0, 2.0, 0.0])):
        assert P.dimension == 1 and P.is_bounded and P.area == 0.0
        assert same_points(P.vertices, np.array([[0.0, 0.0], [2.0, 2.0]]))
        assert P.contains([1.0, 1.0]) and not P.contains([1.0, 1.0 + 1e-6])
        assert not P.contains([2.0 + 1e-6, 2.0 + 1e-6])
        assert np.allclose(P.centroid, [1.0, 1.0])
        assert P.support((1.0, 1.0)) == pytest.approx(4.0)


@pytest.mark.parametrize("N, c", [
    ([[1.0, 0.0], [-1.0, 0.0]], [0.0, -1.0]),  # x <= 0 and x >= 1
    ([[1.0, 1.0], [-1.0, 0.0], [0.0, -1.0]], [-0.1, 0.0, 0.0]),  # x + y <= -0.1 in the first quadrant
    ([[0.0, 0.0]], [-1.0]),  # 0 <= -1
    ([[1.0, 0.0]], [-np.inf]),
])
def test_empty(N, c):
    P = ConvexPolygon.from_halfplanes(N, c)
    assert P.is_empty and P.is_bounded and P.dimension == -1
    assert P.area == 0.0 and len(P.vertices) == 0
    assert not P.contains([0.0, 0.0])
    assert not np.any(P.contains(np.random.default_rng(0).normal(size=(50, 2))))
    assert P.support((1.0, 0.0)) == -math.inf
    assert P.intersection(ConvexPolygon.plane()).is_empty
    assert ConvexPolygon.plane().intersection(P).is_empty
    assert P.hausdorff(ConvexPolygon.empty()) == 0.0
    assert P.hausdorff(ConvexPolygon.from_points([[0, 0]])) == math.inf


# ------------------------------------------------------------------ measures


def test_area_and_centroid_of_known_shapes():
    sq = ConvexPolygon.from_points([[0, 0], [2, 0], [2, 2], [0, 2], [1, 1], [1, 0]])
    assert sq.area == pytest.approx(4.0, rel=1e-15)
    assert np.allclose(sq.centroid, [1.0, 1.0], atol=1e-15)
    assert len(sq.vertices) == 4  # interior and collinear points dropped
    tri = ConvexPolygon.from_points([[0, 0], [3, 0], [0, 6]])
    assert tri.area == pytest.approx(9.0, rel=1e-15)
    assert np.allclose(tri.centroid, [1.0, 2.0], atol=1e-15)
    r = 0.7
    hexagon = ConvexPolygon.from_points([[r * math.cos(k * math.pi / 3) + 5,
                                          r * math.sin(k * math.pi / 3) - 3] for k in range(6)])
    assert hexagon.area == pytest.approx(3 * math.sqrt(3) / 2 * r**2, rel=1e-14)
    assert np.allclose(hexagon.centroid, [5.0, -3.0], atol=1e-14)
    # the same triangle from half-planes
    tri2 = ConvexPolygon.from_halfplanes([[0, -1], [-1, 0], [2, 1]], [0, 0, 6])
    assert tri2.area == pytest.approx(9.0, rel=1e-14)
    assert same_points(tri2.vertices, tri.vertices)
    # a regular polygon with many sides approaches the disc
    n = 720
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    disc = ConvexPolygon.from_points(np.column_stack([np.cos(t), np.sin(t)]))
    assert disc.area == pytest.approx(0.5 * n * math.sin(2 * math.pi / n), rel=1e-12)


@given(point_clouds, st.tuples(st.floats(-2, 2), st.floats(-2, 2)))
def test_hausdorff_of_translated_copy_is_translation_length(pts, t):
    P = ConvexPolygon.from_points(pts)
    t = np.array(t)
    moved = ConvexPolygon.from_points(np.asarray(pts, float) + t)
    # for convex sets d_H(P, P + t) = max_{|u|=1} |u . t| = |t|
    assert P.hausdorff(moved) == pytest.approx(np.linalg.norm(t), abs=1e-12)
    assert P.hausdorff(P.translated(t)) == pytest.approx(np.linalg.norm(t), abs=1e-12)
    assert P.hausdorff(P) == 0.0


def test_hausdorff_of_unbounded_sets():
    W = ConvexPolygon.from_halfplanes([[1.0, -1.0], [-1.0, -1.0]], [0.0, 0.0])  # y >= |x|
    # moving the wedge up by 1: the apex (0, 0) is 1 from the moved wedge (its nearest point is
    # the moved apex), the far edge points only 1/sqrt(2)
    assert W.hausdorff(W.translated((0.0, 1.0))) == pytest.approx(1.0, abs=TOL)
    # sideways by 1: everything is 1/sqrt(2) from the other wedge's nearer edge line
    assert W.hausdorff(W.translated((1.0, 0.0))) == pytest.approx(1 / math.sqrt(2), abs=TOL)
    S = ConvexPolygon.from_halfplanes([[1.0, 0.0], [-1.0, 0.0]], [1.0, 1.0])
    assert S.hausdorff(S.translated((0.0, 7.0))) == pytest.approx(0.0, abs=TOL)
    assert S.hausdorff(S.translated((0.3, 7.0))) == pytest.approx(0.3, abs=TOL)
    # different recession cones: infinitely far apart
    assert W.hausdorff(S) == math.inf
    assert W.hausdorff(ConvexPolygon.from_points([[0, 0]])) == math.inf


@given(halfplane_sets(), halfplane_sets())
def test_intersection_is_commutative_and_inside_both(a, b):
    A = ConvexPolygon.from_halfplanes(*a)
    B = ConvexPolygon.from_halfplanes(*b)
    AB, BA = A.intersection(B), B.intersection(A)
    assert AB.is_empty == BA.is_empty
    if AB.is_empty:
        return
    assert AB.is_bounded == BA.is_bounded
    assert AB.dimension == BA.dimension
    assert same_points(AB.vertices, BA.vertices)
    # distances are closed-form (vertices and feet of perpendiculars), bounded or not
    assert AB.hausdorff(BA) <= TOL
    assert np.all(A.contains(AB.vertices)) and np.all(B.contains(AB.vertices))
    g = np.linspace(-3.0, 3.0, 31)
    grid = np.array(np.meshgrid(g, g)).reshape(2, -1).T
    # grid points on a boundary line (x = 0, say) are decided by the tolerance, so use one:
    # 1e-9 m, far above the rounding of normals that differ by 1e-65
    assert np.array_equal(AB.contains(grid), BA.contains(grid))


@given(point_clouds, point_clouds)
def test_intersection_of_hulls_against_membership(p1, p2):
    A, B = ConvexPolygon.from_points(p1), ConvexPolygon.from_points(p2)
    AB = A.intersection(B)
    rng = np.random.default_rng(1)
    x = rng.uniform(-1.2, 1.2, size=(400, 2))
    inside = AB.contains(x, tol=0.0)
    # points clearly inside both are in the intersection; points clearly outside one are not
    sa = np.max(x @ A.normals.T - A.offsets, axis=1)
    sb = np.max(x @ B.normals.T - B.offsets, axis=1)
    deep = (sa < -1e-9) & (sb < -1e-9)
    far = (sa > 1e-9) | (sb > 1e-9)
    assert np.all(inside[deep])
    assert not np.any(inside[far])
    assert AB.is_empty or (np.all(A.contains(AB.vertices)) and np.all(B.contains(AB.vertices)))


def test_contains_support_and_distance_on_a_square():
    sq = ConvexPolygon.from_halfplanes([[1, 0], [-1, 0], [0, 1], [0, -1]], [1, 1, 1, 1])
    assert sq.area == pytest.approx(4.0)
    assert sq.support((1.0, 1.0)) == pytest.approx(2.0)
    assert sq.support((0.0, -3.0)) == pytest.approx(3.0)
    assert sq.distance([3.0, 0.0]) == pytest.approx(2.0)
    assert sq.distance([4.0, 5.0]) == pytest.approx(5.0)
    assert sq.distance([0.5, 0.5]) == 0.0
    assert sq.contains([1.0 + 5e-10, 0.0]) and not sq.contains([1.0 + 5e-10, 0.0], tol=0.0)
    single = sq.contains([0.0, 0.0])
    assert isinstance(single, bool)
    assert sq.contains([[0.0, 0.0], [2.0, 0.0]]).tolist() == [True, False]


def test_halfplane_input_errors():
    with pytest.raises(StanceError, match="normals"):
        ConvexPolygon.from_halfplanes([[1.0, 0.0], [0.0, 1.0]], [1.0])
    with pytest.raises(StanceError, match="finite"):
        ConvexPolygon.from_halfplanes([[np.nan, 0.0]], [1.0])
    with pytest.raises(StanceError, match="NaN"):
        ConvexPolygon.from_halfplanes([[1.0, 0.0]], [np.nan])
    with pytest.raises(StanceError):
        ConvexPolygon.from_points([[0.0, np.inf]])
    with pytest.raises(StanceError):
        ConvexPolygon.from_points([[0.0, 1.0, 2.0]])


@settings(max_examples=60)
@given(halfplane_sets(bounded=True), st.floats(0, 2 * math.pi), st.tuples(st.floats(-3, 3), st.floats(-3, 3)))
def test_rigid_motion_commutes_with_halfplane_intersection(hp, theta, t):
    N, c = hp
    R = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    t = np.array(t)
    P = ConvexPolygon.from_halfplanes(N, c)
    # x' = R x + t  <=>  (N R^T) x' <= c + N R^T t
    Q = ConvexPolygon.from_halfplanes(N @ R.T, c + (N @ R.T) @ t)
    assert P.is_empty == Q.is_empty
    if not P.is_empty:
        assert same_points(P.vertices @ R.T + t, Q.vertices, tol=TOL)
        assert same_points(P.transformed(R, t).vertices, Q.vertices, tol=TOL)


# ------------------------------------------------------------------ parallel constraints


@pytest.mark.parametrize("deg", [0.0, 1.0, 18.0, 45.0, 137.0, 200.0])
@pytest.mark.parametrize("scale", [1.0, 1.5, 0.2])
def test_parallel_halfplanes_keep_the_tighter_one(deg, scale):
    # n.x <= 0 and (scale n).x <= scale: the second is redundant, the set is n.x <= 0
    n = np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg))])
    P = ConvexPolygon.from_halfplanes([n, scale * n], [0.0, scale])
    assert not P.is_empty and not P.is_bounded and P.dimension == 2
    assert P.contains(-0.5 * n) and P.contains(np.zeros(2))
    assert not P.contains(0.5 * n), (P.normals, P.offsets, P.vertices)
    assert np.all(np.isfinite(P.vertices)) and np.abs(P.vertices).max(initial=0.0) < 1e3


@pytest.mark.parametrize("deg", [0.0, 1.0, 18.0, 45.0, 137.0, 200.0])
@pytest.mark.parametrize("scale", [1.0, 1.5, 0.2])
def test_duplicate_halfplane_adds_no_vertex(deg, scale):
    # the same half-plane given twice (with a rescaled normal) inside the box |x|, |y| <= 2
    n = np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg))])
    box_N, box_c = [[1, 0], [-1, 0], [0, 1], [0, -1]], [2.0, 2.0, 2.0, 2.0]
    once = ConvexPolygon.from_halfplanes(np.vstack([[n], box_N]), [0.3, *box_c])
    twice = ConvexPolygon.from_halfplanes(np.vstack([[n], [scale * n], box_N]), [0.3, 0.3 * scale, *box_c])
    assert same_points(once.vertices, twice.vertices), (once.vertices, twice.vertices)
    assert len(once.vertices) == len(twice.vertices)


def test_redundant_halfplane_does_not_change_distances():
    A = ConvexPolygon.from_halfplanes([[1.0, 0.0]], [0.0])  # x <= 0
    B = ConvexPolygon.from_halfplanes([[1.0, 0.0]], [1.0])  # x <= 1
    AB = A.intersection(B)
    assert np.array_equal(AB.contains([[0.0, 0.0], [0.5, 0.0], [-3.0, 9.0]]), [True, False, True])
    assert AB.distance([0.5, 0.0]) == pytest.approx(0.5, abs=TOL)
    assert AB.hausdorff(A) <= TOL  # the same set
    # a strip -0.3 <= x <= 0.35 with a redundant x <= 0.4: at distance 0 from itself
    S = ConvexPolygon.from_halfplanes([[1.0, 0.0], [-1.0, 0.0], [1.0, 0.0]], [0.4, 0.3, 0.35])
    assert S.hausdorff(S) <= TOL
    assert S.hausdorff(ConvexPolygon.from_halfplanes([[1.0, 0.0], [-1.0, 0.0]], [0.35, 0.3])) <= TOL


def test_distance_along_a_line_of_nearly_opposite_halfplanes_is_finite():
    # a line section of collinear contacts (tests/test_fuzz.py), 1000 m across, whose offsets
    # overlap by 1.7e-10 m (1.2e-12 of them): no foot on either line was inside the other to
    # 1e-12, and the distance from the polygon's own anchors was infinite
    N = np.array([[0.11993338883751392, -0.9927819409326248], [-0.11993338883751448, 0.9927819409326247]])
    anchors = np.array([[121.11111111105484, 151.0000000002108], [121.1111111110749, 151.0000000000448]])
    r = np.array([0.9927819409326247, 0.11993338883751432])
    line = ConvexPolygon(N, np.array([-135.38480709961016, 135.38480709944287]), np.zeros((0, 2)),
                         np.array([-r, r]), False, anchors)
    assert np.all(line.distance(anchors) <= 1e-9)
    assert line.distance(anchors[0] + 1e6 * r) <= 1e-9
    assert line.distance(anchors[0] + 2.0 * N[0]) == pytest.approx(2.0, abs=1e-9)
    # normals 1e-13 rad from opposite (a line to the intersection): 1e6 m along it their lines are
    # 1e-7 m apart, more than 1e-12 of the offsets (0), so again no foot was inside the other
    e = 1e-13
    L = ConvexPolygon.from_halfplanes([[0.0, 1.0], [np.sin(e), -np.cos(e)]], [0.0, 0.0])
    assert len(L.rays) == 2 and not len(L.vertices)
    for x in (1e3, 1e6, -1e6):
        assert L.distance([x, 0.0]) <= 1e-6  # within the lines' 1e-7 m divergence
        assert L.distance([x, -2.0]) == pytest.approx(2.0, abs=1e-6)
        assert L.distance([x, 1.0]) == pytest.approx(1.0, abs=1e-6)


def test_subnormal_segment_has_finite_half_planes():
    # found by hypothesis (tests/test_stance3d_margin.py): np.linalg.norm of a 5e-324 edge
    # underflowed to 0 and the half-planes came out NaN
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        P = ConvexPolygon.from_points(np.array([[0.0, 0.0], [5e-324, 0.0]]))
    assert np.all(np.isfinite(P.normals)) and np.all(np.isfinite(P.offsets))
    assert P.contains([2.5e-324, 0.0]) and not P.contains([0.0, 1.0])
