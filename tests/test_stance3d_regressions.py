"""Minimal reproducers of the bugs the 3D suite found, one test each (the hypothesis tests find
them again, but not on every run). Those still open are ``xfail(strict=True)``: when one is
fixed, its test passes, pytest reports the XPASS as a failure, and the marker goes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from strategies3d import TOL, assert_contains, assert_same_region, assert_well_formed

import stance3d as s3
from stance2d import ConvexPolygon

METHODS = ("shadow", "vertex-enumeration", "projection")
FOOT = [(0.15, 0.05), (0.15, -0.05), (-0.07, -0.05), (-0.07, 0.05)]


def section(stance, method="shadow", **kw):
    return s3.cross_section(stance, method=method, tol=1e-10 if method == "projection" else None, **kw)


# ------------------------------------------------------------------ fixed (kept as guards)


@pytest.mark.parametrize("method", METHODS)
def test_two_soles_on_flat_ground_contain_their_centre(method):
    """Was: the shadow's vertex list went round past its start, and the polygon built from it
    as if convex was the line x = 0.15: contains((0, 0)) was False."""
    stance = s3.Stance([s3.Contact((x, y + dy, 0.0), (0.0, 0.0, 1.0), 0.6)
                        for dy in (0.1, -0.1) for x, y in FOOT])
    R = section(stance, method, edges=8)
    assert_well_formed(R, method)
    assert R.contains([0.0, 0.0])
    assert_same_region(s3.support_polygon(stance), R, method)


@pytest.mark.parametrize("method", METHODS)
def test_two_level_contacts_give_a_bounded_segment(method):
    """Was: three collinear shadow vertices, whose edge normals were only +-x, so the region's
    half-planes were the whole line x = 0 and contains((0, 5)) was True."""
    stance = s3.Stance.from_arrays([[0.0, 0.0, 0.0], [0.0, 0.001, 0.0]], [[0.0, 0.0, 1.0]] * 2, 0.25)
    R = section(stance, method, edges=4, cone="circumscribed")
    assert_well_formed(R, method)
    assert not R.contains([0.0, 5.0])
    assert_same_region(s3.support_polygon(stance), R, method)


@pytest.mark.parametrize("method", METHODS)
def test_two_contacts_at_different_heights(method):
    """Was: the projection method returned y in [0, 4.5e-4] instead of [0, 1e-3]."""
    stance = s3.Stance.from_arrays([[0.0, 0.0, 0.0], [0.0, 0.001, 0.001]], [[0.0, 0.0, 1.0]] * 2, 0.1)
    R = section(stance, method, edges=4, cone="circumscribed")
    assert_well_formed(R, method)
    assert abs(R.support((0.0, 1.0)) - 0.001) <= TOL and abs(R.support((0.0, -1.0))) <= TOL


def test_hull_of_points_collinear_to_rounding_keeps_both_ends():
    """Was: the rounding-tolerant monotone chain popped an extreme point of points collinear to
    rounding when the x-sort did not follow the line (x differing by 1 ulp)."""
    P = [(0.15000000000000002, -0.15000000000000002), (0.15, -2.2551405187698492e-17),
         (0.15, 0.14999999999999997)]
    H = ConvexPolygon.from_points(P)
    assert np.all(H.contains(P, tol=1e-15)), H.vertices
    assert math.isclose(H.support((0.0, 1.0)), 0.15, abs_tol=1e-15)


def test_hausdorff_of_a_line_and_itself_tilted_by_rounding():
    """Was: inf. A recession cone that is a line (two opposite rays) got its start angle by argmax
    over two equal gaps, so the shadow's and the double description's line did not match."""
    a = ConvexPolygon.from_halfplanes([[0.0, 1.0], [0.0, -1.0]], [0.0, 0.0])
    eps = 2.220446049250313e-16
    b = ConvexPolygon.from_halfplanes([[eps, 1.0], [-eps, -1.0]], [0.0, 0.0])
    assert a.hausdorff(b) <= 1e-15 and b.hausdorff(a) <= 1e-15


def test_one_contact_tilted_by_rounding_is_a_point():
    """Was: SolverError, a basis failing its optimality re-check (violation 1.6e-9)."""
    n = (math.sin(1e-10), 0.0, math.cos(1e-10))
    R = section(s3.Stance([s3.Contact((0.0, 0.0, 0.0), n, 0.0625)]), edges=4)
    assert R.status == "point" and np.allclose(R.vertices, [[0.0, 0.0]], rtol=0, atol=TOL)


def test_three_contacts_one_tilted_by_rounding():
    """Was: SolverError, a basis failing its optimality re-check (violation 1.3e-3)."""
    P = [[-0.001, 0.0, 0.0], [0.278, 0.001, 0.0], [0.0, 0.0, 0.0]]
    N = [[0.0, 0.0, 1.0], [1.0402973e-09, 0.0, 1.0], [0.0, 0.0, 1.0]]
    mu = [0.25, 0.5, 0.25]
    level = section(s3.Stance.from_arrays(P, [[0.0, 0.0, 1.0]] * 3, mu), edges=4)
    R = section(s3.Stance.from_arrays(P, N, mu), edges=4)
    assert_well_formed(R)
    assert R.hausdorff(level) <= 1e-6


def test_near_duplicate_shadow_vertices_do_not_cut_the_region():
    """Was: two shadow vertices 2.6e-13 m apart were both kept and the polygon took an edge normal
    from them: a half-plane through (0.499, 0.085) cut the region, so contains() rejected the
    vertices' centroid, which the oracle balances."""
    P = [[0.499, 0.085, -0.221], [0.056, 0.384, 0.404], [-0.316, -0.175, 0.176]]
    N = [[-0.3552363114565105, -0.13581232698035248, 2.491432755276205],
         [-0.08086010706647505, -0.31891534581899156, 2.2251392188064325],
         [0.6128523746024898, 0.09218386674377474, 2.6900663368508697]]
    stance = s3.Stance.from_arrays(P, N, [0.5, 0.1, 0.25])
    R = section(stance, edges=4, cone="circumscribed")
    assert_well_formed(R)
    assert R.contains(R.vertices.mean(axis=0))
    assert_same_region(R, section(stance, "vertex-enumeration", edges=4, cone="circumscribed"))


def test_normals_along_a_nearly_horizontal_force_do_not_divide_by_zero():
    """Was: ZeroDivisionError from the compiled kernel (every cone along -f, f 1e-8 off the
    horizontal plane)."""
    d = np.array([0.6, 0.8, 1e-8])
    d /= np.linalg.norm(d)
    pos = [[0.0, 0.0, 0.0], [0.3, 0.0, 0.1], [0.0, 0.4, -0.1]]
    stance = s3.Stance.from_arrays(pos, -np.tile(d, (3, 1)), 0.5)
    w = s3.Wrench3(force=d)
    R = section(stance, wrench=w)
    assert_well_formed(R)
    for m in METHODS[1:]:
        assert_same_region(R, section(stance, m, wrench=w), m)
    # every cone contains -f, so forces along -f alone balance it anywhere over the contacts'
    # triangle seen along f
    assert_contains(R, ConvexPolygon.from_points(R.from_world(stance.positions)))


def test_batch_is_bit_identical_to_one_by_one():
    """Was: a vertex 1 ulp away (0.001 vs 0.0009999999999999998): the batch built its problems
    with other numpy reductions."""
    stance = s3.Stance.from_arrays([[0.0, 0.0, 0.0], [0.0, -0.004, 0.0], [0.0, 0.001, 0.0]],
                                   [[0.0, 0.0, 1.0]] * 3, 0.0)
    batch = s3.cross_sections([stance], edges=4)[0]
    one = s3.cross_section(stance, edges=4)
    assert np.array_equal(batch.vertices, one.vertices), (batch.vertices.tolist(), one.vertices.tolist())


# ------------------------------------------------------------------ open


def test_five_level_contacts_do_not_make_the_shadow_cycle():
    P = [[0.442, -0.253, 0.0], [0.103, -0.487, 0.0], [-0.156, -0.314, 0.0], [0.434, 0.312, 0.0],
         [0.368, -0.009, 0.0]]
    stance = s3.Stance.from_arrays(P, [[0.0, 0.0, 1.0]] * 5, [0.1, 0.5, 0.25, 0.25, 0.5])
    R = section(stance, edges=8)
    assert_same_region(s3.support_polygon(stance), R, "shadow")



def test_two_contacts_tilted_by_rounding_give_a_bounded_segment():
    n = (math.sin(1e-9), 0.0, math.cos(1e-9))
    stance = s3.Stance([s3.Contact((0.0, 0.0, 0.0), n, 0.5), s3.Contact((0.023, 0.001, 0.0), n, 1.0)])
    R = section(stance, edges=4)
    assert_well_formed(R)
    assert not R.contains([1.15, 0.05])


def test_frictionless_squeeze_is_a_ray_not_a_line():
    """Frictionless walls facing each other along y at different heights, a floor contact off
    their plane: the region is the ray from the floor contact along +y. The shadow's backward
    sweep met one vertex optimal over half a turn, and the supporting lines at the two ends of
    that arc (+-x) alone made the whole line x = 0.01."""
    pos = [[0.0, -0.5, 0.0], [0.0, 0.5, 0.01], [0.01, 0.0, -0.5]]
    nor = [[0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]
    stance = s3.Stance.from_arrays(pos, nor, 0.0)
    for method in ("shadow", "vertex-enumeration", "projection"):
        R = s3.cross_section(stance, edges=4, method=method)
        assert R.status == "unbounded" and np.allclose(R.rays, [[0.0, 1.0]], atol=1e-12), (method, R.rays)
        assert R.contains([0.01, 5.0]) and not R.contains([0.01, -1e-3]), method
    assert s3.is_feasible(stance, [0.01, 5.0], edges=4) and not s3.is_feasible(stance, [0.01, -1e-3], edges=4)


def test_corners_of_a_one_vertex_list_write_inside_their_work_space():
    """A point section's vertex list has one row, so ``_corners``' index work space has one slot:
    it once wrote the second extreme past it (compiled code does not check, so it wrote into
    whatever followed; the kernel run by CPython raised IndexError). The kernel's Python function
    is run here, where an index past the end is an error."""
    from stance3d.polyhedral import section

    V = np.array([[0.25, -0.5]])
    idx, keep = np.full(1, -1, dtype=np.int64), np.zeros(1, dtype=np.int64)
    assert section._corners.py_func(V, 0, 1, keep, idx) == 1
    assert idx[0] == 0
    V2 = np.array([[0.25, -0.5], [0.25, -0.5]])  # two coincident vertices: one corner as well
    idx2, keep2 = np.full(2, -1, dtype=np.int64), np.zeros(2, dtype=np.int64)
    assert section._corners.py_func(V2, 0, 2, keep2, idx2) == 1 and idx2[0] == 0


def test_corners_of_a_sliver_keep_both_ends():
    """The shadow's certified vertices of a 9 cm segment section (collinear contacts 1e6 m out,
    moved back: a sliver 1e-11 m wide). Its far end turns back by nearly half a turn, whose sine
    is as small as a flat vertex's, and was dropped as flat (2.5 mm of the segment kept); its
    vertices 60 um apart at the other end turn by 4e-8 rad but lie 3e-11 of its size off their
    neighbours' line, and kept as corners they left a sliver whose edge lines, intersected
    again, are unbounded. The corners are the segment's two ends."""
    from stance3d.polyhedral import section

    V = np.array([[-0.1259614858300664, -0.14939821767603856], [-0.17238470157223326, -0.07118973706374633],
                  [-0.17362480163947847, -0.0691005594803855], [-0.17365530944383373, -0.06904916345470734]])
    idx, keep = np.full(4, -1, dtype=np.int64), np.zeros(4, dtype=np.int64)
    k = section._corners.py_func(V, 0, 4, keep, idx)
    assert k == 2 and sorted(idx[:2].tolist()) == [0, 3]
    poly = section._polygon_from_shadow(
        section.Shadow("bounded", V, np.zeros((0, 2)), np.zeros(0), np.zeros((0, 2)), 0, 0.0), np.zeros(2))
    size = 0.0934  # m, the segment's length: the dropped vertices lie within 1e-9 of it
    assert poly.status == "segment" and poly.distance(V).max() <= 1e-9 * size
    again = ConvexPolygon.from_halfplanes(poly.normals, poly.offsets)
    assert again.is_bounded and again.hausdorff(poly) <= 1e-9 * size
