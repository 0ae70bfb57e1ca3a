"""Special 3D stances with answers known from the statics: one and two contacts (Prop. 6.1),
collinear contacts, flat ground (the support polygon), slopes steeper than the friction angle,
squeezing between walls (unbounded), a humanoid's two soles, and stances in a vertical plane,
which must reproduce the 2D strip of ``stance2d``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from strategies3d import (
    CONES,
    EDGES,
    MU_MIN,
    ORACLE_MARGIN,
    PROJECTION_TOL,
    TOL,
    angles,
    assert_same_region,
    assert_well_formed,
    close,
    contacts3d,
    friction_models,
    mus3,
    planar_rows,
    scale_of,
    slack,
    unit_normal,
    upright_stances,
    vertical_in_cone,
    xs3,
    ys3,
    zs3,
)

import stance2d as s2
import stance3d as s3
from stance3d import oracle

METHODS = ("shadow", "vertex-enumeration", "projection")


def all_methods(stance, edges=8, cone="inscribed", wrench=None):
    return {m: s3.cross_section(stance, edges=edges, cone=cone, method=m, wrench=wrench,
                                tol=PROJECTION_TOL if m == "projection" else None) for m in METHODS}


def feasible(stance, points_xy, edges=8, cone="inscribed", height=0.0):
    """The oracle at world points ``(x, y, height)`` (gravity)."""
    p = np.atleast_2d(np.asarray(points_xy, dtype=float))
    world = np.column_stack([p, np.full(len(p), height)])
    return np.asarray(oracle.is_feasible(stance, world, edges=edges, cone=cone), dtype=bool)


def distance_to_line(points, origin, direction):
    d = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    rel = np.atleast_2d(points) - origin
    return np.abs(rel[:, 0] * d[1] - rel[:, 1] * d[0])


# ------------------------------------------------------------------ one contact


@settings(max_examples=60)
@given(contacts3d(), friction_models)
def test_one_contact_gives_its_own_point_or_nothing(contact, model):
    """A single force must be the weight itself, through the contact: the section is the
    contact's horizontal position if e_z is in its cone, and empty otherwise."""
    edges, cone = model
    stance = s3.Stance([contact])
    margin = float(vertical_in_cone(stance, edges, cone)[0])
    assume(abs(margin) > 1e-6 or margin == 0.0)  # on a cone facet each method's tolerance decides
    for m, R in all_methods(stance, edges, cone).items():
        assert_well_formed(R, m)
        if margin >= 0:
            assert R.status == "point", (m, R)
            assert np.allclose(R.vertices, contact.position[None, :2], rtol=0, atol=TOL), (m, R.vertices)
        else:
            assert R.status == "empty", (m, R)


# ------------------------------------------------------------------ two and more collinear contacts


@st.composite
def collinear_stances(draw, min_k=2, max_k=6):
    """Contacts on one straight line (not vertical: tilted at least 10 deg from it), any normals."""
    k = draw(st.integers(min_k, max_k))
    origin = np.array([draw(xs3), draw(ys3), draw(zs3)])
    d = unit_normal(draw(angles(10.0, 90.0)), draw(angles(-180.0, 180.0)))
    ts = [draw(st.one_of(st.integers(-600, 600).map(lambda i: i / 1000.0),
                         st.floats(-0.6, 0.6).map(lambda v: round(v, 4))))
          for _ in range(k)]
    contacts = [s3.Contact(origin + t * d, unit_normal(draw(angles(0.0, 80.0)), draw(angles(-180.0, 180.0))),
                           draw(mus3())) for t in ts]
    return s3.Stance(contacts), origin, d


@settings(max_examples=60)
@given(collinear_stances(), friction_models)
@example(case=(s3.Stance([s3.Contact((-1.0, 0.0, 0.0), (1.0, 0.0, 0.0), 0.5),
                          s3.Contact((1.0, 0.0, 0.3), (-1.0, 0.0, 0.0), 0.5)]),
               np.array([-1.0, 0.0, 0.0]), np.array([2.0, 0.0, 0.3]) / math.hypot(2.0, 0.3)),
         model=(8, "inscribed"))
def test_collinear_contacts_give_a_set_on_the_line_of_their_projections(case, model):
    """Prop. 6.1 (two contacts: a vertical strip in the plane through them): every contact force
    passes through the contacts' line, so the weight's moment about it must vanish and the CoM
    lies in the vertical plane through that line. The same holds for any number of contacts on
    one line."""
    stance, origin, d = case
    edges, cone = model
    R = all_methods(stance, edges, cone)
    for m, r in R.items():
        assert_well_formed(r, m)
        assert_same_region(R["shadow"], r, m)
        if r.is_empty:
            continue
        assert r.dimension <= 1, (m, r)
        pts = r.vertices if len(r.vertices) else r.anchors
        assert np.all(distance_to_line(pts, origin[:2], d[:2]) <= TOL * scale_of(r)), (m, pts)
        for ray in r.rays:  # an unbounded set extends along the line only
            assert abs(ray[0] * d[1] - ray[1] * d[0]) <= 1e-9 * np.linalg.norm(d[:2]), (m, ray)


# ------------------------------------------------------------------ flat ground: the support polygon


@settings(max_examples=60)
@given(st.lists(st.tuples(xs3, ys3, zs3), min_size=1, max_size=8), friction_models)
def test_frictionless_vertical_normals_give_the_support_polygon(points, model):
    """Vertical forces only: the CoM is a convex combination of the contacts' projections,
    whatever their heights."""
    edges, cone = model
    stance = s3.Stance([s3.Contact(p, (0.0, 0.0, 1.0), 0.0) for p in points])
    support = s3.support_polygon(stance)
    for m, R in all_methods(stance, edges, cone).items():
        assert_well_formed(R, m)
        assert_same_region(support, R, m)


@settings(max_examples=60)
@given(upright_stances(min_k=1, max_k=8, mu_max=0.8, same_height=True), friction_models)
def test_level_contacts_with_upward_cones_containing_the_vertical_give_the_support_polygon(stance, model):
    """Level contacts: moments about a point at their height come from the vertical force
    components only, so with upward cones (every edge has f_z > 0) the CoM is a convex
    combination of the contacts' projections; cones containing e_z reach all of them."""
    edges, cone = model
    g = s3.cone_edges(stance.normals, stance.mu, edges, cone)
    assume(np.all(g[:, :, 2] > 1e-9))
    assert np.all(vertical_in_cone(stance, edges, cone) > 0)
    support = s3.support_polygon(stance)
    for m, R in all_methods(stance, edges, cone).items():
        assert_well_formed(R, m)
        assert_same_region(support, R, m)


FOOT = np.array([[0.15, 0.05], [0.15, -0.05], [-0.07, -0.05], [-0.07, 0.05]])  # sole corners (m)


def soles(left, right, yaw_left=0.0, yaw_right=0.0, mu=0.6, heights=(0.0, 0.0)):
    """Two flat soles, four corner contacts each, at ``left`` and ``right`` (x, y)."""
    contacts = []
    for (cx, cy), yaw, z in ((left, yaw_left, heights[0]), (right, yaw_right, heights[1])):
        Rz = s3.rotation_z(yaw)[:2, :2]
        for corner in FOOT @ Rz.T:
            contacts.append(s3.Contact((cx + corner[0], cy + corner[1], z), (0.0, 0.0, 1.0), mu))
    return s3.Stance(contacts)


@pytest.mark.parametrize("cone", CONES)
@pytest.mark.parametrize("edges", EDGES)
@pytest.mark.parametrize("pose", [
    ((0.0, 0.1), (0.0, -0.1), 0.0, 0.0),
    ((0.2, 0.12), (-0.1, -0.1), 0.3, -0.2),  # mid-stride, toes out
    ((0.0, 0.1), (0.0, -0.1), math.pi / 2, math.pi / 2),  # corners on the axes: many ties
])
def test_humanoid_soles_on_flat_ground(pose, edges, cone):
    left, right, yl, yr = pose
    for mu in (0.0, 0.6):
        stance = soles(left, right, yl, yr, mu)
        support = s3.support_polygon(stance)
        assert support.area > 0.04  # two 0.22 x 0.1 soles and the gap between them
        R = all_methods(stance, edges, cone)
        for m, r in R.items():
            assert_well_formed(r, m)
            assert r.status == "polygon"
            assert_same_region(support, r, f"{m} mu={mu}")


@pytest.mark.parametrize("edges", EDGES)
def test_humanoid_with_one_sole_on_a_high_step(edges):
    """One sole raised 0.5 m, mu = 1: opposite friction forces at the two heights make a moment
    about a horizontal axis (as in 2D, where the strip exceeds the contacts once mu times the
    height difference beats their spacing), so CoM positions beyond the support polygon are
    balanced too; the region still contains the polygon (every cone contains e_z). Without
    friction it is the support polygon again."""
    stance = soles((0.0, 0.1), (0.25, -0.1), 0.1, -0.1, mu=1.0, heights=(0.0, 0.5))
    support = s3.support_polygon(stance)
    R = all_methods(stance, edges, "inscribed")
    for m, r in R.items():
        assert_well_formed(r, m)
        assert_same_region(R["shadow"], r, m)
        assert r.status == "polygon" and np.all(r.contains(support.vertices, tol=TOL))
    # 2 cm beyond each corner of the support polygon, seen from its centroid
    c = support.centroid
    away = support.vertices - c
    out = support.vertices + 0.02 * away / np.linalg.norm(away, axis=1)[:, None]
    assert not np.any(support.contains(out))
    out = out[np.abs(slack(R["shadow"], out)) > ORACLE_MARGIN]  # clear of the boundary
    inside = R["shadow"].contains(out)
    assert np.array_equal(feasible(stance, out, edges), inside)
    assert np.any(inside)
    flat = soles((0.0, 0.1), (0.25, -0.1), 0.1, -0.1, mu=0.0, heights=(0.0, 0.5))
    assert_same_region(support, s3.cross_section(flat, edges=edges), "frictionless")


# ------------------------------------------------------------------ slopes


@settings(max_examples=50)
@given(st.integers(1, 6), angles(10.0, 70.0), angles(-180.0, 180.0), st.floats(0.0, 0.9),
       st.lists(st.tuples(xs3, ys3), min_size=6, max_size=6), friction_models, st.integers(0, 2**32 - 1))
def test_a_slope_steeper_than_the_friction_angle_holds_nothing(k, slope, azimuth, frac, xy, model, seed):
    """All contacts on one plane tilted ``slope`` deg with mu below tan(slope) cos(pi/4) (so
    even the widest polyhedral model, the circumscribed square, misses e_z): the contact
    forces all lie in one cone without e_z, so no CoM balances."""
    edges, cone = model
    n = unit_normal(slope, azimuth)
    mu = frac * math.tan(math.radians(slope)) * math.cos(math.pi / 4)
    mu = 0.0 if mu < MU_MIN else mu
    # points on the plane n . p = 0
    pts = [(x, y, -(n[0] * x + n[1] * y) / n[2]) for x, y in xy[:k]]
    stance = s3.Stance([s3.Contact(p, n, mu) for p in pts])
    assert np.all(vertical_in_cone(stance, edges, cone) < 0)
    for m, R in all_methods(stance, edges, cone).items():
        assert R.is_empty and R.status == "empty", (m, R)
        assert R.area == 0.0 and not np.any(R.contains(np.zeros((3, 2))))
    rng = np.random.default_rng(seed)
    assert not np.any(feasible(stance, rng.uniform(-2, 2, size=(6, 2)), edges, cone))


# ------------------------------------------------------------------ squeezing: unbounded regions


@st.composite
def squeezes(draw):
    """Two wall contacts facing each other along a horizontal ``h`` at different heights (the
    inward normals are ``+h`` and ``-h``), and a floor contact to carry the weight."""
    h = unit_normal(90.0, draw(angles(-180.0, 180.0)))
    q = np.array([draw(xs3), draw(ys3), 0.0])
    half = draw(st.floats(0.1, 0.5))
    z1, z2 = draw(zs3), draw(zs3)
    assume(abs(z1 - z2) >= 0.01)
    walls_mu = draw(st.one_of(st.just(0.0), st.floats(MU_MIN, 1.0)))
    floor = np.array([draw(xs3), draw(ys3), -0.5])
    # off the walls' vertical plane: otherwise unequal squeezes balance through the floor's
    # friction too, and the region is more than the ray below
    assume(abs((floor - q) @ np.array([-h[1], h[0], 0.0])) >= 0.01)
    contacts = [s3.Contact(q - half * h + [0, 0, z1], h, walls_mu),
                s3.Contact(q + half * h + [0, 0, z2], -h, walls_mu),
                s3.Contact(floor, (0.0, 0.0, 1.0), draw(mus3()))]
    return s3.Stance(contacts), h, z1 - z2, walls_mu


@settings(max_examples=40)
@given(squeezes(), friction_models)
def test_squeezing_between_walls_gives_an_unbounded_region(case, model):
    """A squeeze s h at the lower-numbered wall and -s h at the other is a zero net force whose
    moment (z1 - z2) s (e_z x h) moves the CoM by -(z1 - z2) s h / (m g) for any s >= 0: the
    region is unbounded along -sign(z1 - z2) h. With frictionless walls the squeezes must be
    equal (the floor contact is off the walls' plane) and the floor force vertical, so the
    region is exactly the ray from the floor contact's projection along that direction."""
    (stance, h, dz, walls_mu), (edges, cone) = case, model
    ray = -math.copysign(1.0, dz) * h[:2]
    R = all_methods(stance, edges, cone)
    ref = R["shadow"]
    for m, r in R.items():
        assert_well_formed(r, m)
        assert_same_region(ref, r, m)
        assert r.status == "unbounded" and not r.is_bounded, (m, r)
        assert r.support(ray) == math.inf
        if walls_mu == 0.0:
            assert r.dimension == 1 and r.area == 0.0, (m, r)
            assert np.allclose(r.rays, ray[None], atol=1e-9), (m, r.rays)
    # the floor contact's point, then 1, 10 and 100 m along the ray: all in, all balanced
    start = stance.positions[2, :2]
    pts = start + np.array([0.0, 1.0, 10.0, 100.0])[:, None] * ray
    assert np.all(ref.contains(pts, tol=TOL * 100))
    assert np.all(feasible(stance, pts, edges, cone, height=3.0))
    if walls_mu == 0.0:  # and nothing off the line, nor behind the floor contact
        off = np.vstack([start + 10 * ray + 1e-3 * np.array([-ray[1], ray[0]]), start - 1e-3 * ray])
        assert not np.any(ref.contains(off))
        assert not np.any(feasible(stance, off, edges, cone))


def test_wedged_between_frictional_walls_is_unbounded_both_ways():
    """Walls at x = -+1, heights 0 and 0.3, mu = 0.5: the squeeze can tilt by up to atan(0.5),
    so its moment takes both signs (|dz| = 0.3 < 2 * 1 * 0.5) and the region is a strip along x
    (cf. test_strip.test_wedged_between_walls_is_unbounded_both_ways in 2D)."""
    stance = s3.Stance([s3.Contact((-1.0, 0.0, 0.0), (1.0, 0.0, 0.0), 0.5),
                        s3.Contact((1.0, 0.0, 0.3), (-1.0, 0.0, 0.0), 0.5)])
    R = all_methods(stance, 8, "inscribed")
    for m, r in R.items():
        assert_well_formed(r, m)
        assert_same_region(R["shadow"], r, m)
        assert r.support((1.0, 0.0)) == math.inf and r.support((-1.0, 0.0)) == math.inf
        assert math.isfinite(r.support((0.0, 1.0))) and math.isfinite(r.support((0.0, -1.0)))
    far = np.array([[1e3, 0.0], [-1e3, 0.0], [50.0, 0.0]])
    assert np.all(R["shadow"].contains(far, tol=1e-6))
    assert np.all(feasible(stance, far))


# ------------------------------------------------------------------ a stance in a vertical plane is 2D


def plane_stances(rows):
    pos3 = np.array([[x, 0.0, z] for x, z, _, _ in rows])
    nor3 = np.array([[math.sin(math.radians(t)), 0.0, math.cos(math.radians(t))] for _, _, t, _ in rows])
    mu = np.array([m for *_, m in rows])
    st3 = s3.Stance.from_arrays(pos3, nor3, mu)
    st2 = s2.Stance.from_arrays(pos3[:, [0, 2]], nor3[:, [0, 2]], mu)
    return st3, st2


@settings(max_examples=100)
@given(planar_rows(), friction_models, st.floats(-math.pi, math.pi))
def test_a_stance_in_a_vertical_plane_reproduces_the_2d_strip(rows, model, angle):
    """Contacts and normals in the x-z plane. Every polyhedral model of both kinds is symmetric
    under y -> -y and projects onto the plane as the 2D cone of half-angle atan(mu) (inscribed:
    an edge lies in the plane; circumscribed: the facet between the two edges at +-pi/N is
    tangent there). The in-plane force components then solve the 2D problem, and in-plane 2D
    forces are 3D forces with f_y = 0, so:

    * the region's x-extent is the 2D strip's x-interval, attained on y = 0;
    * the region is symmetric about y = 0;
    * it is not in general inside y = 0: friction across the plane at contacts of different
      heights balances sum f_y = 0 and sum x f_y = 0 yet leaves a moment sum z f_y about x;
      without friction (f_y = 0) it is.

    The same holds for the plane turned about the vertical, with the cones turned along."""
    edges, cone = model
    st3, st2 = plane_stances(rows)
    strip = s2.feasible_strip(st2)
    lo, hi = strip.x_interval()
    R = s3.cross_section(st3, edges=edges, cone=cone)
    assert_well_formed(R)
    assert R.is_empty == strip.is_empty, (R, lo, hi)
    if strip.is_empty:
        return
    assert close(R.support((1.0, 0.0)), hi), (R.support((1.0, 0.0)), hi)
    assert close(-R.support((-1.0, 0.0)), lo), (-R.support((-1.0, 0.0)), lo)
    on_axis = np.array([[v, 0.0] for v in (lo, hi) if math.isfinite(v)] or [[0.0, 0.0]])
    if not math.isfinite(lo) and not math.isfinite(hi):
        on_axis = np.array([[-1e3, 0.0], [0.0, 0.0], [1e3, 0.0]])
    eps = TOL * max(1.0, float(np.abs(on_axis).max()))
    assert np.all(R.contains(on_axis, tol=eps)), (R, on_axis)
    mirrored = R.transformed(np.diag([1.0, -1.0]))
    assert_same_region(R, mirrored, "mirror y")
    if np.all(st3.mu == 0.0):
        assert abs(R.support((0.0, 1.0))) <= eps and abs(R.support((0.0, -1.0))) <= eps
    # the plane turned about the vertical by `angle`, cones frozen and turned with it
    Rz = s3.rotation_z(angle)
    turned = s3.cross_section(st3.with_generators(edges, cone).transformed(Rz))
    u = Rz[:2, 0]
    assert close(turned.support(u), hi) and close(-turned.support(-u), lo), (turned, lo, hi)


def test_friction_across_a_vertical_plane_moves_the_region_off_it():
    """Three contacts in the x-z plane, two level ones and a higher one (cf. the docstring
    above): f_y = (s, s, -2s) at x = (-1, 1, 0), z = (0, 0, 1) has zero force and zero moment
    about z, and moment 2s about x, so the CoM reaches y != 0 although every contact is at y = 0."""
    stance = s3.Stance([s3.Contact((-1.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.5),
                        s3.Contact((1.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.5),
                        s3.Contact((0.0, 0.0, 1.0), (0.0, 0.0, 1.0), 0.5)])
    R = s3.cross_section(stance)
    top = R.support((0.0, 1.0))
    assert top > 0.1 and close(top, R.support((0.0, -1.0)))
    assert feasible(stance, [[0.0, 0.9 * top]]).all() and not feasible(stance, [[0.0, 1.1 * top]]).any()
    st2 = s2.Stance.from_arrays([[-1.0, 0.0], [1.0, 0.0], [0.0, 1.0]], [[0.0, 1.0]] * 3, 0.5)
    lo, hi = s2.feasible_strip(st2).x_interval()
    assert close(-R.support((-1.0, 0.0)), lo) and close(R.support((1.0, 0.0)), hi)


# ------------------------------------------------------------------ nearly vertical normals


@settings(max_examples=40)
@given(st.lists(st.tuples(xs3, ys3, zs3, st.floats(MU_MIN, 1.2), angles(-180, 180)), min_size=1, max_size=6),
       st.sampled_from([1e-12, 1e-10, 1e-9, 1e-8]), friction_models)
@example(rows=[(0.0, 0.0, 0.0, 0.0625, 0.0)], tilt=1e-10, model=(4, "inscribed"))
@example(rows=[(0.0, 0.0, 0.0, 0.5, 0.0), (0.023, 0.001, 0.0, 1.0, 0.0)], tilt=1e-9, model=(4, "inscribed"))
def test_a_normal_tilted_by_rounding_changes_nothing(rows, tilt, model):
    """Normals tilted by 1e-12..1e-8 rad from the vertical: a stance a hair away from level
    ground, which must give (to much less than a micron) the level ground's region and never
    raise. Frictional contacts only: a frictionless tilted normal is a genuine discontinuity
    (its force has a horizontal part nothing may cancel). The generic strategies snap such
    tilts to 0; this is the test that does not."""
    edges, cone = model
    level = s3.Stance([s3.Contact((x, y, z), (0.0, 0.0, 1.0), m) for x, y, z, m, _ in rows])
    tilted = s3.Stance([s3.Contact((x, y, z), unit_normal(math.degrees(tilt), a), m)
                        for x, y, z, m, a in rows])
    ref = s3.cross_section(level, edges=edges, cone=cone)
    R = s3.cross_section(tilted, edges=edges, cone=cone)
    assert_well_formed(R)
    assert R.is_empty == ref.is_empty
    if not ref.is_empty and ref.is_bounded and R.is_bounded:
        assert R.hausdorff(ref) <= 1e-6 * scale_of(ref, R)
