"""Robust regions in 3D (issue 12): wrench sets, convex polyhedra, robust regions for
polyhedral and exact cones, disturbance scales and force margins.

Independent methods: the region's support values against one LP in which every vertex wrench
has its own contact forces and all share the CoM (Audren & Kheddar's robust stability polyhedron,
as stabilipy solves it); membership against the direct feasibility oracle at the point, one LP
(or SOCP) per vertex wrench; ConvexPolyhedron against scipy's Qhull half-space intersection;
the disturbance LP against the closed form from the contact wrench cone's facets; the planar
case against stance2d's Theorem 2 parallelogram.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection
from strategies3d import stances3d

import stance2d
import stance3d as s3
from stance2d import StanceError
from stance3d.exact.membership import is_feasible_exact

TOL = 1e-9  # LP-exact geometry (shadow vertices certified to 1e-9; in practice ~1e-13 m)
MARGIN = 1e-6  # oracle points at least this far from the boundary (HiGHS' 1e-7 tolerances)


def flat_stance(mu: float = 0.6) -> s3.Stance:
    pos = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.1], [1.0, 1.0, 0.0], [0.0, 1.0, 0.2]])
    return s3.Stance.from_arrays(pos, np.tile([0.0, 0.0, 1.0], (4, 1)), mu)


def box_set(p: float = 0.1, q: float = 0.05, weight: float = 1.0) -> s3.WrenchSet:
    return s3.WrenchSet.box(p=((-p, p), (-p, p)), q=((-q, q),) * 3, weight=weight)


def stabilipy_support(stance: s3.Stance, W: s3.WrenchSet, d: np.ndarray, edges: int = 8,
                      cone: str = "inscribed") -> float:
    """max d . c over CoMs c such that every vertex wrench (f_v, tau_v) has its own generator
    weights lambda_v >= 0 with sum lambda_v g = -f_v and sum lambda_v (r x g) + c x f_v = -tau_v
    (moments about the origin): one LP, no section, no polyhedron."""
    g, owner = stance.generators(edges, cone)
    g = g / np.linalg.norm(g, axis=1, keepdims=True)
    M = np.cross(stance.positions[owner], g)
    V = W.vertices / W.weight
    nv, m = len(V), len(g)
    A = np.zeros((6 * nv, 3 + nv * m))
    rhs = np.zeros(6 * nv)
    for v, w in enumerate(V):
        f, tau = w[:3], w[3:]
        rows = slice(6 * v, 6 * v + 6)
        A[rows, 3 + v * m: 3 + (v + 1) * m] = np.vstack([g.T, M.T])
        # c x f = -[f]x c
        A[6 * v + 3: 6 * v + 6, :3] = -np.array([[0, -f[2], f[1]], [f[2], 0, -f[0]], [-f[1], f[0], 0]])
        rhs[rows] = np.concatenate([-f, -tau])
    bounds = [(None, None)] * 3 + [(0, None)] * (nv * m)
    res = linprog(np.concatenate([-d, np.zeros(nv * m)]), A_eq=A, b_eq=rhs, bounds=bounds, method="highs",
                  options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10})
    if res.status == 3:
        return np.inf
    if res.status == 2:
        return -np.inf
    assert res.status == 0, res.message
    return float(-res.fun)


def held_everywhere(stance, com, W, edges=8, cone="inscribed") -> bool:
    return all(s3.is_feasible(stance, com, wrench=s3.Wrench3(v[:3], v[3:]), edges=edges, cone=cone)
               for v in W.vertices)


def slack(P: s3.ConvexPolyhedron, x: np.ndarray) -> np.ndarray:
    return np.max(np.atleast_2d(x) @ P.A.T - P.b, axis=1)


def inside_points(P: s3.ConvexPolyhedron, rng, n: int = 6) -> np.ndarray:
    """Convex combinations of the vertices, kept when at least MARGIN inside every half-space."""
    V = P.vertices
    lam = rng.dirichlet(np.ones(len(V)), size=4 * n)
    X = lam @ V
    return X[slack(P, X) < -MARGIN][:n]


def random_directions(rng, n: int) -> np.ndarray:
    D = rng.normal(size=(n, 3))
    return D / np.linalg.norm(D, axis=1, keepdims=True)


# ---------------------------------------------------------------- WrenchSet


def test_box_vertices_and_nominal():
    W = s3.WrenchSet.box(p=((-0.1, 0.2), (0.0, 0.0)), q=((0.0, 0.0), (-0.05, 0.05), (0.0, 0.0)), weight=2.0)
    assert len(W.vertices) == 4  # point intervals do not double the vertices
    assert np.allclose(W.nominal, [0, 0, -2, 0, 0, 0])
    # f = w(-p_x, -p_y, -1), tau = -w(q_x, q_y, q_z)
    assert any(np.allclose(v, [-0.4, 0, -2, 0, 0.1, 0]) for v in W.vertices)
    assert any(np.allclose(v, [0.2, 0, -2, 0, -0.1, 0]) for v in W.vertices)
    assert len(box_set().vertices) == 32


def test_zonotope_vertices_and_default_nominal():
    Z = s3.WrenchSet.zonotope([0, 0, -3, 0, 0, 0], [[0.1, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0.2, 0]])
    assert Z.is_zonotope and len(Z.vertices) == 4
    assert np.allclose(Z.nominal, [0, 0, -3, 0, 0, 0])
    W = s3.WrenchSet([[0, 0, -1, 0, 0, 0], [0.1, 0, -3, 0, 0, 0]])
    assert np.allclose(W.nominal, [0, 0, -2, 0, 0, 0])  # mean of -f_z


@pytest.mark.parametrize("build, field", [
    (lambda: s3.WrenchSet([[0, 0, 0, 1, 0, 0]]), "zero force"),
    (lambda: s3.WrenchSet([[0, 0, -1, np.nan, 0, 0]]), "finite"),
    (lambda: s3.WrenchSet([[0, 0, -1, 0, 0]]), "shape"),
    (lambda: s3.WrenchSet([[0, 0, 1, 0, 0, 0]]), "nominal"),
    (lambda: s3.WrenchSet.box(p=((0.1, -0.1), (0, 0))), "p_x"),
    (lambda: s3.WrenchSet.box(q=((0, 0), (0, 0), (0.2, 0.1))), "q_z"),
    (lambda: s3.WrenchSet.box(p=((0, 0),)), "p must have shape"),
    (lambda: s3.WrenchSet.box(weight=0.0), "weight"),
    (lambda: s3.WrenchSet.zonotope([0, 0, -1, 0, 0, 0], [[0, 0, 0, 1, 0]]), "generators"),
    (lambda: s3.WrenchSet.zonotope([0, 0, 0, 1, 0, 0], []), "center"),
    (lambda: s3.robust_region(flat_stance(), box_set(), friction="coulomb"), "friction"),
    (lambda: s3.robust_region(flat_stance(), box_set(), edges=2), "edges"),
    (lambda: s3.robust_region(flat_stance(), box_set(), tol=1e-6), "tol"),
    (lambda: s3.robust_region(flat_stance(), "box"), "WrenchSet"),
    (lambda: s3.robust_region("stance", box_set()), "stance"),
    (lambda: s3.disturbance_scale(flat_stance(), (0, 0), box_set()), "com"),
    (lambda: s3.force_margin(flat_stance(), (0.5, 0.5, np.inf)), "com"),
    (lambda: s3.ConvexPolyhedron.from_halfspaces(np.ones((3, 2)), np.ones(3)), "shape"),
])
def test_bad_input_names_the_field(build, field):
    with pytest.raises(StanceError, match=field):
        build()


# ---------------------------------------------------------------- ConvexPolyhedron


def test_polyhedron_against_qhull():
    rng = np.random.default_rng(3)
    for trial in range(5):
        n = 20 + 30 * trial
        A = rng.normal(size=(n, 3))
        A /= np.linalg.norm(A, axis=1, keepdims=True)
        b = rng.uniform(0.5, 1.5, n)
        c = rng.normal(size=3)
        b = b + A @ c  # around c
        P = s3.ConvexPolyhedron.from_halfspaces(A, b)
        Q = ConvexHull(HalfspaceIntersection(np.c_[A, -b], c).intersections)
        assert P.status == "polytope"
        assert math.isclose(P.volume, Q.volume, rel_tol=1e-9)
        assert len(P.vertices) == len(Q.vertices)
        assert float((P.A @ P.vertices.T - P.b[:, None]).max()) <= TOL
        for d in random_directions(rng, 10):
            assert math.isclose(P.support(d), float(np.max(Q.points @ d)), abs_tol=1e-9)
        box = (c - 10.0, c + 10.0)  # the fast path gives the same set
        Pb = s3.ConvexPolyhedron.from_halfspaces(A, b, box=box)
        assert math.isclose(Pb.volume, P.volume, rel_tol=1e-9)


def test_polyhedron_degenerate_statuses():
    cube = np.vstack([np.eye(3), -np.eye(3)])
    P = s3.ConvexPolyhedron.from_halfspaces(cube, [1, 1, 0.5, 1, 1, -0.5])  # z = 0.5 exactly
    assert P.status == "polygon" and len(P.vertices) == 4 and P.volume == 0.0
    assert P.slice(0.5).area == pytest.approx(4.0) and P.slice(0.6).is_empty
    P = s3.ConvexPolyhedron.from_halfspaces(cube, [1, 0, 0, 1, 0, 0])  # y = z = 0
    assert P.status == "segment" and len(P.vertices) == 2
    P = s3.ConvexPolyhedron.from_halfspaces(cube, [0, 0, 0, 0, 0, 0])
    assert P.status == "point" and np.allclose(P.vertices, 0)
    assert s3.ConvexPolyhedron.from_halfspaces(cube, [1, 1, 1, 1, 1, -1.5]).status == "empty"
    up = s3.ConvexPolyhedron.from_halfspaces(cube[[0, 1, 3, 4, 5]], [1, 1, 1, 1, 1])  # no top
    assert up.status == "unbounded" and up.max_height() == (None, np.inf)
    assert up.support((0, 0, 1)) == np.inf and up.support((0, 0, -1)) == pytest.approx(1.0)
    prism = s3.ConvexPolyhedron.from_halfspaces(cube[[0, 1, 3, 4]], [1, 1, 1, 1])  # along z
    assert prism.status == "unbounded" and prism.slice(7.0).area == pytest.approx(4.0)
    cone = s3.ConvexPolyhedron.from_halfspaces([[0, 0, -1], [1, 0, -1], [-1, 0, -1], [0, 1, -1], [0, -1, -1]],
                                               np.zeros(5))
    assert cone.status == "unbounded" and np.allclose(cone.vertices, 0)
    assert cone.contains((0.1, 0.1, 1.0)) and not cone.contains((0.1, 0.1, -1e-3))
    mesh = s3.ConvexPolyhedron.from_halfspaces(cube, np.ones(6)).to_trimesh()
    assert mesh.is_watertight and mesh.volume == pytest.approx(8.0)
    with pytest.raises(StanceError, match="bounded polytope"):
        prism.to_trimesh()


# ---------------------------------------------------------------- polyhedral robust regions


def test_gravity_gives_the_nominal_prism():
    for stance in (flat_stance(), flat_stance().transformed(s3.rotation_z(0.3), (2.0, -1.0, 0.5))):
        R = s3.robust_region(stance, None)
        section = s3.cross_section(stance)
        assert R.status == "unbounded" and R.inner is R.outer and R.hausdorff_bound == 0.0
        assert R.volume == np.inf
        for z in (-3.0, 0.0, 0.7, 25.0):
            assert R.slice(z).hausdorff(section) <= TOL
    # a tilted single wrench: its slice is the cross-section's prism cut by a horizontal plane
    w = s3.Wrench3((0.2, -0.1, -1.0), (0.01, 0.02, 0.0))
    R = s3.robust_region(flat_stance(), w)
    sec = s3.cross_section(flat_stance(), wrench=w)
    assert R.status == "unbounded"
    pts = sec.to_world(sec.vertices)
    a = sec.frame[2]
    z = 0.4
    world = pts + ((z - pts[:, 2]) / a[2])[:, None] * a  # along the force to height z
    assert R.slice(z).hausdorff(stance2d.ConvexPolygon.from_points(world[:, :2])) <= TOL


def test_box_region_is_bounded_with_a_highest_point():
    R = s3.robust_region(flat_stance(), box_set())
    assert R.status == "polytope" and R.unbalanced is None
    point, height = R.max_height()
    assert np.isfinite(height) and R.contains(point)
    top = stabilipy_support(flat_stance(), box_set(), np.array([0, 0, 1.0]))
    assert height == pytest.approx(top, abs=1e-9)
    # the top of the region holds every vertex wrench; a little above, one fails
    assert held_everywhere(flat_stance(), point - np.array([0, 0, 1e-5]), box_set())
    assert not held_everywhere(flat_stance(), point + np.array([0, 0, 1e-4]), box_set())


def test_support_matches_stabilipy_lp():
    rng = np.random.default_rng(7)
    stance, W = flat_stance(), box_set()
    R = s3.robust_region(stance, W)
    for d in random_directions(rng, 12):
        assert R.outer.support(d) == pytest.approx(stabilipy_support(stance, W, d), abs=1e-8)


@settings(max_examples=15, deadline=None)
@given(stances3d(min_k=3, max_k=5, tilt_max=30.0), st.floats(0.02, 0.3), st.floats(0.0, 0.1),
       st.integers(0, 2**31 - 1))
def test_random_stances_support_and_oracle(stance, p, q, seed):
    rng = np.random.default_rng(seed)
    W = box_set(p, q)
    R = s3.robust_region(stance, W, edges=4)
    Vv = R.outer.vertices
    # every vertex of the polyhedron satisfies every half-space, no NaN anywhere
    assert np.all(np.isfinite(Vv)) and np.all(np.isfinite(R.outer.A))
    if not R.is_empty:
        assert float(slack(R.outer, Vv).max()) <= TOL * max(1.0, float(np.abs(Vv).max()))
    for d in random_directions(rng, 3):
        ref = stabilipy_support(stance, W, d, edges=4)
        got = R.outer.support(d)
        if math.isinf(ref) or math.isinf(got):
            assert ref == got
        else:
            assert got == pytest.approx(ref, abs=1e-7 * max(1.0, abs(ref)))
    # membership: points inside and outside against the per-vertex oracle (always run by
    # test_membership_against_the_oracle below)
    if R.status == "polytope":
        X = inside_points(R.outer, rng, 3)
        for x in X:
            assert held_everywhere(stance, x, W, edges=4)
        c = Vv.mean(axis=0)
        far = Vv + (Vv - c) * 0.05 + 1e-3
        far = far[slack(R.outer, far) > MARGIN][:3]
        for x in far:
            assert not held_everywhere(stance, x, W, edges=4)


def test_interior_wrenches_are_held_inside():
    """The region of the vertices is the region of the set: random convex combinations of the
    vertex wrenches (interior wrenches) are held at random points inside, by the oracle."""
    rng = np.random.default_rng(11)
    stance, W = flat_stance(), box_set()
    R = s3.robust_region(stance, W)
    X = inside_points(R.outer, rng, 5)
    X = np.vstack([X, R.outer.vertices[:3] * (1 - 1e-7) + 1e-7 * R.outer.vertices.mean(axis=0)])
    assert len(X) >= 5
    for x in X:
        lam = rng.dirichlet(np.ones(len(W.vertices)))
        w = lam @ W.vertices
        assert s3.is_feasible(stance, x, wrench=s3.Wrench3(w[:3], w[3:]))


def test_monotone_and_inside_the_nominal_prism():
    stance = flat_stance()
    small, big = s3.robust_region(stance, box_set(0.05, 0.02)), s3.robust_region(stance, box_set(0.1, 0.05))
    assert np.all(small.contains(big.outer.vertices))
    assert small.volume > big.volume
    nominal = s3.robust_region(stance, None)
    assert np.all(nominal.contains(small.outer.vertices))
    assert small.max_height()[1] > big.max_height()[1]


def test_translation_and_rotation_invariance():
    stance, W = flat_stance(), box_set()
    R = s3.robust_region(stance, W)
    t = np.array([3.0, -2.0, 1.5])
    Rt = s3.robust_region(stance.transformed(None, t), W)
    Q = s3.rotation_z(0.7)
    Wr = s3.WrenchSet(np.hstack([W.vertices[:, :3] @ Q.T, W.vertices[:, 3:] @ Q.T]), nominal=W.nominal)
    Rr = s3.robust_region(stance.with_generators().transformed(Q), Wr)
    rng = np.random.default_rng(5)
    for d in random_directions(rng, 10):
        assert Rt.outer.support(d) == pytest.approx(R.outer.support(d) + d @ t, abs=1e-9)
        assert Rr.outer.support(Q @ d) == pytest.approx(R.outer.support(d), abs=1e-9)


def test_parallel_forces_give_a_prism():
    W = s3.WrenchSet([[0, 0, -1, 0.01, 0, 0], [0, 0, -1, -0.01, 0.02, 0], [0, 0, -2, 0, 0, 0.01]])
    R = s3.robust_region(flat_stance(), W)
    assert R.status == "unbounded"
    sec = [s3.cross_section(flat_stance(), wrench=s3.Wrench3(v[:3], v[3:])) for v in W.vertices]
    inter = sec[0].intersection(sec[1]).intersection(sec[2])
    assert R.slice(1.0).hausdorff(inter) <= TOL


def test_empty_region_names_an_unbalanced_wrench():
    W = s3.WrenchSet([[0, 0, -1, 0, 0, 0], [0, 0, 1, 0, 0, 0]], nominal=(0, 0, -1, 0, 0, 0))  # a pull up
    R = s3.robust_region(flat_stance(), W)
    assert R.status == "empty" and R.is_empty and R.unbalanced in (0, 1)
    assert np.all(W.vertices[R.unbalanced] == [0, 0, 1, 0, 0, 0])
    assert not np.any(R.contains(np.random.default_rng(0).normal(size=(5, 3))))
    # balanced one by one, but no CoM holds both: large opposite torques
    W = s3.WrenchSet([[0, 0, -1, 0, 0.9, 0], [0, 0, -1, 0, -0.9, 0]])
    R = s3.robust_region(flat_stance(), W)
    assert R.status == "empty" and R.unbalanced is None


def test_one_contact_is_a_point():
    stance = s3.Stance([s3.Contact((0.2, 0.3, 0.1), (0, 0, 1), 0.5)])
    R = s3.robust_region(stance, box_set(0.1, 0.0))
    assert R.status == "point"
    assert np.allclose(R.outer.vertices, [[0.2, 0.3, 0.1]], atol=1e-9)
    assert held_everywhere(stance, R.outer.vertices[0], box_set(0.1, 0.0))


def test_membership_against_the_oracle():
    """Deterministic stances, each asserted to give a polytope, so the check always runs."""
    rng = np.random.default_rng(21)
    checked = 0
    for trial in range(2):
        pos = rng.uniform(-0.5, 0.5, (4, 3)) * [1, 1, 0.2]
        nor = np.array([[0.1 * rng.normal(), 0.1 * rng.normal(), 1.0] for _ in range(4)])
        stance = s3.Stance.from_arrays(pos, nor, 0.7)
        W = box_set(0.08, 0.02)
        R = s3.robust_region(stance, W)
        assert R.status == "polytope", trial
        V = R.outer.vertices
        c = V.mean(axis=0)
        probe = np.vstack([inside_points(R.outer, rng, 2), c + (V[:3] - c) * 1.02, c + (V[:3] - c) * 0.98])
        probe = probe[np.abs(slack(R.outer, probe)) > MARGIN]
        for x in probe:
            assert bool(R.contains(x)) == held_everywhere(stance, x, W)
            checked += 1
    assert checked >= 10


# ---------------------------------------------------------------- margins


def test_disturbance_scale_lp_facets_and_region_agree():
    stance, W = flat_stance(), box_set()
    com = np.array([0.45, 0.55, 0.8])
    lp = s3.disturbance_scale(stance, com, W)
    fac = s3.disturbance_scale(stance, com, W, method="facets")
    assert lp.status == "held" and lp.value == pytest.approx(fac.value, abs=1e-9)
    s = lp.value
    assert 0 < s < np.inf
    # the CoM is on the boundary of the region of the scaled set
    assert s3.robust_region(stance, W.scaled(s * (1 - 1e-6))).contains(com)
    assert not s3.robust_region(stance, W.scaled(s * (1 + 1e-4))).contains(com)
    # a zonotope equal to the box, by facets without its vertices, and by its vertices
    Z = s3.WrenchSet.zonotope([0, 0, -1, 0, 0, 0], np.diag([0.1, 0.1, 0, 0.05, 0.05, 0.05])[[0, 1, 3, 4, 5]])
    assert s3.disturbance_scale(stance, com, Z).value == pytest.approx(s, abs=1e-9)
    assert s3.disturbance_scale(stance, com, Z, method="lp").value == pytest.approx(s, abs=1e-9)
    # outside the nominal prism: -inf, and the result says so
    out = s3.disturbance_scale(stance, (3.0, 3.0, 0.5), W)
    assert out.value == -np.inf and out.status == "nominal not held"
    # units: the scale does not depend on the weight
    assert s3.disturbance_scale(stance, com, box_set(weight=548.0)).value == pytest.approx(s, abs=1e-9)
    # exact cones: a certified bracket around the polyhedral values' limit
    ex = s3.disturbance_scale(stance, com, W, friction="exact", tol=1e-3)
    assert ex.lower <= ex.upper <= ex.lower + 1e-3 * max(1.0, ex.lower)
    assert ex.lower >= s - 1e-9  # inscribed 16 edges contain inscribed 8


def _max_along(stance, com, u, edges=8):
    """LP: the largest r with gravity + r u (through the CoM) held at com."""
    g, owner = stance.generators(edges, "inscribed")
    g = g / np.linalg.norm(g, axis=1, keepdims=True)
    G = np.vstack([g.T, np.cross(stance.positions[owner] - com, g).T])
    m = G.shape[1]
    # sum lambda (g, (r-c) x g) = -(-e_z + r u, 0)
    A = np.c_[G, np.concatenate([u, np.zeros(3)])]
    res = linprog(np.r_[np.zeros(m), -1.0], A_eq=A, b_eq=np.array([0, 0, 1.0, 0, 0, 0]),
                  bounds=[(0, None)] * (m + 1), method="highs")
    return np.inf if res.status == 3 else float(res.x[-1])


def test_force_margin_is_the_minimum_over_directions():
    stance = flat_stance()
    com = np.array([0.45, 0.55, 0.8])
    fm = s3.force_margin(stance, com)
    assert fm.status == "held" and 0 < fm.value < 1
    assert _max_along(stance, com, fm.direction) == pytest.approx(fm.value, abs=1e-9)
    for u in random_directions(np.random.default_rng(2), 30):
        assert _max_along(stance, com, u) >= fm.value - 1e-9
    assert s3.force_margin(stance, (3.0, 3.0, 0.2)).value == 0.0
    heavy = s3.force_margin(stance, com, wrench=s3.Wrench3((0, 0, -548.0)))
    assert heavy.value == pytest.approx(548.0 * fm.value, rel=1e-9)  # units of the wrench given


def two_soles() -> s3.Stance:
    """A humanoid's eight sole corners on flat ground (the case where cdd can report a numerical
    inconsistency)."""
    corners = np.array([[0.1, 0.05], [0.1, -0.05], [-0.1, 0.05], [-0.1, -0.05]])
    left, right = corners + np.array([0.02, 0.1]), corners - np.array([0.03, 0.1])
    pos = np.c_[np.vstack([left, right]), np.zeros(8)]
    return s3.Stance.from_arrays(pos, np.tile([0.0, 0.0, 1.0], (8, 1)), 0.6)


def test_force_margin_falls_back_to_exact_double_description(monkeypatch):
    """When floating-point cdd fails every attempt, the facets come from the exact integer double
    description: the same margins (the slivers it adds are redundant for the margin), and the
    same disturbance scale by facets; when that fails too, one SolverError lists every attempt."""
    from stance3d.polyhedral import dd, vertex

    stance, com = two_soles(), np.array([0.0, 0.01, 0.9])
    W = s3.WrenchSet.box(p=((-0.05, 0.05), (-0.05, 0.05)), q=((-0.02, 0.02),) * 3)
    fm, ds = s3.force_margin(stance, com), s3.disturbance_scale(stance, com, W, method="facets")
    assert fm.status == "held" and 0 < fm.value < 1 and ds.status == "held"
    calls = []

    def broken(W, exact, variant):
        calls.append(variant)
        raise stance2d.SolverError("Numerical inconsistency", "error", "cdd")

    monkeypatch.setattr(vertex, "_facets", broken)
    fallback = s3.force_margin(stance, com)
    assert calls == [0, 1, 2]  # every cdd attempt ran and failed before the exact one
    assert fallback.value == pytest.approx(fm.value, abs=1e-12)
    assert np.allclose(fallback.direction, fm.direction, atol=1e-9)
    assert s3.disturbance_scale(stance, com, W, method="facets").value == pytest.approx(ds.value, abs=1e-12)
    monkeypatch.setattr(dd, "facets", lambda W: None)
    with pytest.raises(stance2d.SolverError, match=r"cone_facets.*inconsistency.*not full-dimensional"):
        s3.force_margin(stance, com)


# hpp-centroidal-dynamics test_data/ (positions.dat, normals.dat, com.dat: Eigen binary matrices,
# read as inputs) for its testWithLoadedData case: mass 55.8836, mu 0.5, 4 generators per contact
HPP_POSITIONS = [
    [-0.7063474245027421, -0.06198334466697191, 0.10500265776381526],
    [-0.7063472905523731, -0.16198334466619915, 0.10500228815841565],
    [-0.8863472905327516, -0.1619835857670806, 0.1049996413498396],
    [-0.8863474244831206, -0.061983585767853365, 0.10500001095523921],
    [-0.743396852364416, 0.08941693428431682, 0.10543429943259852],
    [-0.7433970921685953, -0.010583065199715004, 0.10542414383677616],
    [-0.923397090748553, -0.010582635847966766, 0.10544674982875823],
    [-0.9233968509443737, 0.08941736363606506, 0.1054569054245806],
]
HPP_COM = [-0.8627637453900214, -0.00801979390773269, 0.7459539226134653]


def hpp_generators(normal, mu, count):
    """The 4-generator cone of that library's problem statement: tangents t1 = n x e_y (n x e_x
    if that vanishes), t2 = n x t1, generators n + mu (sin th t1 + cos th t2) normalised at
    th = pi/4 + 2 pi j / count."""
    n = np.asarray(normal, dtype=float)
    t1 = np.cross(n, [0.0, 1.0, 0.0])
    if np.linalg.norm(t1) < 1e-5:
        t1 = np.cross(n, [1.0, 0.0, 0.0])
    t2 = np.cross(n, t1)
    t1, t2 = t1 / np.linalg.norm(t1), t2 / np.linalg.norm(t2)
    th = np.pi / 4 + 2 * np.pi * np.arange(count) / count
    g = n + mu * (np.sin(th)[:, None] * t1 + np.cos(th)[:, None] * t2)
    return g / np.linalg.norm(g, axis=1, keepdims=True)


def test_hpp_robustness():
    """computeEquilibriumRobustness as we define its measure: the largest b0 such that the unit
    generator weights (newtons) balancing gravity at the CoM are all >= b0, times |(sum_j g_j) x
    g_0| (the distance from the sum of one contact's generators to its cone's edge). Expected
    17.1222 on the library's own case."""
    mass, mu, count = 55.8836, 0.5, 4
    gen = hpp_generators((0.0, 0.0, 1.0), mu, count)
    stance = s3.Stance.from_arrays(HPP_POSITIONS, np.tile([0.0, 0.0, 1.0], (8, 1)), mu, [gen] * 8)
    g, owner = stance.generators()
    r = stance.positions[owner]
    weight = mass * 9.81
    com = np.array(HPP_COM)
    A = np.vstack([g.T, np.cross(r - com, g).T])  # contact wrench about the CoM per unit weight
    m = len(g)
    res = linprog(np.r_[np.zeros(m), -1.0], A_eq=np.c_[A, np.zeros(6)], b_eq=[0, 0, weight, 0, 0, 0],
                  A_ub=np.c_[-np.eye(m), np.ones(m)], b_ub=np.zeros(m), bounds=[(None, None)] * (m + 1),
                  method="highs")
    assert res.status == 0
    robustness = res.x[-1] * np.linalg.norm(np.cross(gen.sum(axis=0), gen[0]))
    assert robustness == pytest.approx(17.1222, abs=1e-4)
    # the same CoM's force margin: the net extra force (N) the stance resists, by redistributing
    fm = s3.force_margin(stance, com, wrench=s3.Wrench3((0, 0, -weight)))
    assert fm.status == "held" and fm.value > 0


# ---------------------------------------------------------------- exact cones


def _cut_y0(P: s3.ConvexPolyhedron) -> stance2d.ConvexPolygon:
    """The section of a polyhedron by the plane y = 0, in (x, z)."""
    keep = np.abs(P.A[:, [0, 2]]).sum(axis=1) > 1e-12
    return stance2d.ConvexPolygon.from_halfplanes(P.A[keep][:, [0, 2]], P.b[keep])


def test_planar_exact_region_is_the_theorem_2_parallelogram():
    """Contacts and normals in the x-z plane, W in that plane: the region's section by y = 0 is
    stance2d's Theorem 2 parallelogram (2D (x, y) -> 3D (x, 0, z), 2D (p, q) -> p_x = p,
    q_y = -q), between the sections of inner and outer and within the certified bound."""
    rows = [(0.0, 0.0, 10.0, 0.5), (1.0, 0.3, -20.0, 0.6), (0.4, 0.8, 80.0, 0.4)]
    s2 = stance2d.Stance([stance2d.Contact((x, z), (math.sin(math.radians(t)), math.cos(math.radians(t))), mu)
                          for x, z, t, mu in rows])
    s3d = s3.Stance([s3.Contact((x, 0.0, z), (math.sin(math.radians(t)), 0.0, math.cos(math.radians(t))), mu)
                     for x, z, t, mu in rows])
    kappa, nu = (-0.15, 0.1), (-0.05, 0.08)
    R2 = stance2d.robust_region(s2, stance2d.WrenchBox(kappa, nu))
    W = s3.WrenchSet.box(p=(kappa, (0.0, 0.0)), q=((0.0, 0.0), (-nu[1], -nu[0]), (0.0, 0.0)))
    R = s3.robust_region(s3d, W, friction="exact", tol=1e-6)
    assert R.status == "polytope" and R.inner is not R.outer
    inner, outer = _cut_y0(R.inner), _cut_y0(R.outer)
    assert np.all(R2.contains(inner.vertices, tol=1e-9))  # inner ⊆ theorem 2
    assert np.all(outer.contains(R2.vertices, tol=1e-9))  # theorem 2 ⊆ outer
    assert outer.hausdorff(R2) <= R.hausdorff_bound + 1e-9
    assert inner.hausdorff(R2) <= R.hausdorff_bound + 1e-9
    assert R.hausdorff_bound <= 1e-5
    # polyhedral cones (an edge of each inscribed cone lies in the plane): the same parallelogram
    assert _cut_y0(s3.robust_region(s3d, W).outer).hausdorff(R2) <= TOL


def test_exact_region_bounds_and_oracles():
    stance = flat_stance(0.5)
    W = s3.WrenchSet.box(p=((-0.1, 0.1), (-0.1, 0.1)), q=((0, 0), (0, 0), (-0.03, 0.03)))
    R = s3.robust_region(stance, W, friction="exact", tol=1e-6)
    assert R.status == "polytope" and 0 < R.hausdorff_bound <= 1e-4
    rng = np.random.default_rng(4)
    for d in random_directions(rng, 20):  # inner ⊆ outer, and no farther apart than the bound
        hi, lo = R.outer.support(d), R.inner.support(d)
        assert lo <= hi + 1e-12 and hi - lo <= R.hausdorff_bound + 1e-12
    # inscribed cones: inside the true region (exact oracle), and within the bound of inner;
    # circumscribed cones: a region containing the true one
    ins = s3.robust_region(stance, W, edges=8)
    circ = s3.robust_region(stance, W, edges=8, cone="circumscribed")
    assert float(slack(R.inner, ins.outer.vertices).max()) <= R.hausdorff_bound + 1e-9
    # (circumscribed cones touch the exact ones along inscribed edges, so there the true region's
    # boundary is theirs and outer may stick out of it by up to the bound)
    assert float(slack(circ.outer, R.outer.vertices).max()) <= R.hausdorff_bound + 1e-9
    assert np.all(circ.contains(R.inner.vertices))
    for x in ins.outer.vertices[:4]:
        assert all(is_feasible_exact(stance, x, s3.Wrench3(v[:3], v[3:])) for v in W.vertices)
    # membership: +1 held by every vertex wrench (exact oracle), -1 not held by one of them
    V = R.outer.vertices
    c = V.mean(axis=0)
    probe = np.vstack([c + (V[:6] - c) * 0.97, c + (V[:6] - c) * 1.03])
    verdict = R.contains(probe)
    assert set(verdict.tolist()) == {1, -1}
    for x, r in zip(probe, verdict, strict=True):
        held = all(is_feasible_exact(stance, x, s3.Wrench3(v[:3], v[3:])) for v in W.vertices)
        assert held == (r == 1)
    assert R.max_height()[1] <= R.outer.max_height()[1] <= R.max_height()[1] + R.hausdorff_bound


@settings(max_examples=10, deadline=None)
@given(stances3d(min_k=3, max_k=5, tilt_max=25.0), st.floats(0.02, 0.2),
       st.tuples(st.floats(-5, 5), st.floats(-5, 5), st.floats(-2, 2)), st.floats(-math.pi, math.pi))
def test_properties_on_random_stances(stance, p, t, angle):
    """Monotone in W, inside the nominal prism, invariant under translation and under rotation
    about the vertical with W rotated too."""
    W, Wbig = box_set(p, p / 3), box_set(1.5 * p, p / 2)
    R, Rbig = s3.robust_region(stance, W, edges=4), s3.robust_region(stance, Wbig, edges=4)
    if not Rbig.is_empty:
        assert not R.is_empty
        big = max(1.0, float(np.abs(Rbig.outer.vertices).max()))
        assert float(slack(R.outer, Rbig.outer.vertices).max()) <= TOL * big
    if not R.is_empty:
        nominal = s3.robust_region(stance, None, edges=4)
        small = max(1.0, float(np.abs(R.outer.vertices).max()))
        assert float(slack(nominal.outer, R.outer.vertices).max()) <= 1e-8 * small
    Rt = s3.robust_region(stance.transformed(None, t), W, edges=4)
    Q = s3.rotation_z(angle)
    Wr = s3.WrenchSet(np.hstack([W.vertices[:, :3] @ Q.T, W.vertices[:, 3:] @ Q.T]), nominal=W.nominal)
    Rr = s3.robust_region(stance.with_generators(edges=4).transformed(Q), Wr, edges=4)
    assert Rt.status == R.status == Rr.status
    if R.is_empty:
        return
    rng = np.random.default_rng(0)
    size = max(1.0, float(np.abs(R.outer.vertices).max()) + 5.0)
    for d in random_directions(rng, 4):
        a, b, c = R.outer.support(d), Rt.outer.support(d), Rr.outer.support(Q @ d)
        if math.isinf(a):
            assert b == c == a
        else:
            assert b == pytest.approx(a + d @ np.asarray(t), abs=1e-8 * size)
            assert c == pytest.approx(a, abs=1e-8 * size)


def test_force_margin_exact_brackets():
    stance = flat_stance()
    com = np.array([0.45, 0.55, 0.8])
    ex = s3.force_margin(stance, com, friction="exact", tol=1e-3)
    poly = s3.force_margin(stance, com).value
    assert poly - 1e-9 <= ex.lower <= ex.upper  # inscribed 8 edges are inside inscribed 16, 32
    assert ex.upper - ex.lower <= 0.05 * ex.lower  # 32 edges: a bracket of a few per cent


def test_force_limits_shrink_the_region():
    """Limits on the contact forces (here: every normal force at most 0.45 of the weight) give a
    region inside the unlimited one; limits that never bind give the same region; membership of
    the limited region against one LP per vertex wrench with the limits."""
    stance, W = flat_stance(), box_set(0.05, 0.02)
    k = len(stance)
    G = np.zeros((k, 3 * k))
    for i in range(k):
        G[i, 3 * i + 2] = 1.0  # f_z of contact i (flat ground: the normal force)
    tight, loose = s3.ForceLimits(G, np.full(k, 0.45)), s3.ForceLimits(G, np.full(k, 100.0))
    R = s3.robust_region(stance, W)
    Rt = s3.robust_region(stance, W, force_limits=tight)
    Rl = s3.robust_region(stance, W, force_limits=loose)
    assert Rt.status == "polytope" and Rt.volume < R.volume
    assert np.all(R.contains(Rt.outer.vertices))
    for d in random_directions(np.random.default_rng(8), 8):
        assert Rl.outer.support(d) == pytest.approx(R.outer.support(d), abs=1e-9)
    # oracle with the limits: generator weights lambda >= 0 per vertex, f_z,i <= 0.45
    g, owner = stance.generators(8, "inscribed")
    g = g / np.linalg.norm(g, axis=1, keepdims=True)
    V = Rt.outer.vertices
    c = V.mean(axis=0)
    for x in np.vstack([c + (V[:3] - c) * 0.97, c + (V[:3] - c) * 1.03]):
        held = True
        for w in W.vertices:
            A = np.vstack([g.T, np.cross(stance.positions[owner] - x, g).T])
            Aub = np.zeros((k, len(g)))
            Aub[owner, np.arange(len(g))] = g[:, 2]
            res = linprog(np.zeros(len(g)), A_eq=A, b_eq=-w, A_ub=Aub, b_ub=np.full(k, 0.45),
                          bounds=(0, None), method="highs")
            held &= res.status == 0
        assert held == bool(Rt.contains(x))


def test_two_contacts_give_flat_regions():
    """Two contacts: with W in their vertical plane the region is a polygon in that plane (the 2D
    parallelogram); with sideways forces too, a segment on the contacts' line."""
    stance = s3.Stance([s3.Contact((0, 0, 0), (0, 0, 1), 0.5), s3.Contact((1, 0, 0), (0, 0, 1), 0.5)])
    W = s3.WrenchSet.box(p=((-0.1, 0.1), (0, 0)), q=((0, 0), (-0.02, 0.02), (0, 0)))
    R = s3.robust_region(stance, W)
    assert R.status == "polygon" and R.volume == 0.0
    assert np.allclose(R.outer.vertices[:, 1], 0.0, atol=1e-12)
    R2 = stance2d.robust_region(stance2d.Stance([stance2d.Contact((0, 0), (0, 1), 0.5),
                                                stance2d.Contact((1, 0), (0, 1), 0.5)]),
                                stance2d.WrenchBox((-0.1, 0.1), (-0.02, 0.02)))
    assert stance2d.ConvexPolygon.from_points(R.outer.vertices[:, [0, 2]]).hausdorff(R2) <= TOL
    c = R.outer.vertices.mean(axis=0)
    assert held_everywhere(stance, c, W)
    Wside = s3.WrenchSet.box(p=((-0.1, 0.1), (-0.1, 0.1)), q=((0, 0), (-0.02, 0.02), (0, 0)))
    S = s3.robust_region(stance, Wside)
    assert S.status == "segment" and len(S.outer.vertices) == 2
    assert held_everywhere(stance, S.outer.vertices.mean(axis=0), Wside)


def test_a_zonotope_without_generators_is_its_centre():
    """Was: a raw numpy reshape error from ``vertices`` (found by the limb-motion work, where a
    limb that does not move gives no generator)."""
    c = np.array([0.0, 0.0, -2.0, 0.1, 0.0, 0.0])
    W = s3.WrenchSet.zonotope(c, np.zeros((0, 6)))
    assert W.vertices.shape == (1, 6)
    assert np.array_equal(W.vertices[0], c)


def test_a_failed_facet_list_falls_back_to_the_vertex_lp(monkeypatch):
    """cdd's facet list can fail its own check (talos' eight coplanar sole corners, found by the
    limb-motion work): a zonotope's default method then falls back to the exact LP over its
    vertices and says so; an explicitly asked method still raises."""
    import stance3d.robust.margins as margins

    stance = flat_stance()
    com = np.array([0.45, 0.55, 0.8])
    Z = s3.WrenchSet.zonotope([0, 0, -1, 0, 0, 0], np.diag([0.1, 0.1, 0, 0.05, 0.05, 0.05])[[0, 1, 3, 4, 5]])
    expected = s3.disturbance_scale(stance, com, Z, method="lp").value

    def broken(*args, **kwargs):
        raise s3.SolverError("a generator violates a facet")

    monkeypatch.setattr(margins, "_scale_facets", broken)
    got = s3.disturbance_scale(stance, com, Z)
    assert got.method == "lp" and "fallback_reason" in got.stats
    assert got.value == pytest.approx(expected, abs=1e-12)
    with pytest.raises(s3.SolverError):
        s3.disturbance_scale(stance, com, Z, method="facets")


def test_a_section_with_no_certified_inner_point_gives_an_empty_inner_region():
    """Was: numpy's "zero-size array ... no identity" ValueError from the bounding box (found by
    review): exact cones at the edge of friction with a normal-force limit, bracketed by
    polyhedral cones (solver="polyhedral"), certify a vertex wrench's section only from outside.
    The inner region is then empty and the bound infinite. The native solver with a barrier term
    per limit row certifies it from both sides, as without the (non-binding) limits."""
    st = s3.Stance.from_arrays([[.3, .2, 0], [.3, -.2, 0], [-.3, .2, 0], [-.3, -.2, 0]], [[0, 0, 1]] * 4, 0.3)
    m, th = 0.3 - 1e-9, 0.3
    W = s3.WrenchSet([[-m * np.cos(th), -m * np.sin(th), -1, 0, 0, 0], [0, 0, -1, 0, 0, 0]])
    lim = s3.ForceLimits.normal(st, 10)
    R = s3.robust_region(st, W, friction="exact", force_limits=lim, solver="polyhedral")
    assert R.inner.is_empty and R.hausdorff_bound == np.inf and not R.outer.is_empty
    native = s3.robust_region(st, W, friction="exact", force_limits=lim)
    assert not native.inner.is_empty and native.hausdorff_bound <= 1e-6


def test_robust_results_are_read_only_values():
    """stats were plain dicts and a Margin's direction a writable array (found by review)."""
    stance, W = flat_stance(), box_set()
    R = s3.robust_region(stance, W)
    com = np.array([0.45, 0.55, 0.8])
    fm = s3.force_margin(stance, com)
    for mapping in (R.stats, R.outer.stats, fm.stats, s3.disturbance_scale(stance, com, W).stats):
        with pytest.raises(TypeError):
            mapping["x"] = 1
    with pytest.raises(ValueError):
        fm.direction[0] = 0.0
    assert fm == fm and hash(fm) == hash(fm)  # identity: compare margins by value
