"""Silhouettes of the exact cross-section (stance3d.silhouette) and its traced boundary
(stance3d.exact_boundary): degrees from the derived polynomials, exact eliminations, and the
traced arcs against the certified SOCP section and its contact modes."""

import numpy as np
import pytest
import sympy as sp
from hypothesis import assume, given, settings
from hypothesis import strategies as hst

import stance3d as s3
from stance3d import silhouette as sil
from stance3d.silhouette import system as sys_
from stance3d.silhouette.boundary import exact_boundary, silhouette_residual

try:
    import cvxpy as cp
except ImportError:  # pragma: no cover - cvxpy is a dependency
    cp = None

SSS = ("sliding",) * 3
SS_ = ("sliding", "sliding", "sticking")
S__ = ("sliding", "sticking", "sticking")
B__ = ("broken", "sticking", "sticking")


def bowl(seed: int, mu: float = 0.5) -> s3.Stance:
    """Three contacts on uneven ground around the origin, normals tilted 20-50 degrees inward
    (a bowl): sections with curved arcs where all three slide and straight edges."""
    rng = np.random.default_rng(seed)
    ang = np.array([0, 2 * np.pi / 3, 4 * np.pi / 3]) + rng.normal(scale=0.3, size=3)
    P = np.column_stack([np.cos(ang), np.sin(ang), rng.uniform(-0.2, 0.4, 3)])
    tilt = np.radians(rng.uniform(20, 50, 3))
    inward = -P[:, :2] / np.linalg.norm(P[:, :2], axis=1)[:, None]
    N = np.column_stack([np.sin(tilt)[:, None] * inward, np.cos(tilt)])
    return s3.Stance.from_arrays(P, N, mu)


@pytest.fixture(scope="module")
def system():
    return sil.derive(bowl(1))


def test_paper_degrees_come_out_of_the_polynomials(system):
    # section 6: "linear and quadratic polynomials of total degree 8", silhouettes "24"
    assert system.r == 3
    assert system.degrees(SSS) == {"equations": [2, 2, 2], "constraint": 8, "silhouette": 24}
    assert system.degrees(SS_)["constraint"] == 4 and system.degrees(SS_)["silhouette"] == 12
    assert system.degrees(S__)["constraint"] == 2 and system.degrees(S__)["silhouette"] == 2


def test_forces_balance_gravity_exactly(system):
    # the parametrisation solves the six equilibrium equations identically in (x, y, u)
    st = system.stance
    tot = sp.expand(sum((f for f in system.forces), sp.zeros(3, 1)))
    assert list(tot) == [0, 0, 1]
    P = [sp.Matrix([sys_._rational(v) for v in p]) for p in st.positions]
    M = sp.expand(sum((P[i].cross(system.forces[i]) for i in range(3)), sp.zeros(3, 1)))
    assert list(M) == [system.y, -system.x, 0]


def test_broken_contact_is_the_line_through_the_other_two(system):
    xy = system.stance.positions[:, :2]
    for b in range(3):
        mode = tuple("broken" if i == b else "sticking" for i in range(3))
        line = system.implicit(mode)
        assert sp.Poly(line, system.x, system.y).total_degree() == 1
        for i in range(3):
            if i != b:  # exact rational evaluation at the contacts: zero, not small
                val = line.subs({system.x: sys_._rational(xy[i, 0]), system.y: sys_._rational(xy[i, 1])})
                assert val == 0


def test_one_sliding_contact_is_the_broken_mode_in_disguise(system):
    # its eliminant is the square of the line through the two other contacts: the contact's
    # force must vanish, so it is not a boundary piece of its own
    one = sp.factor_list(system.implicit(S__))
    line = sp.factor_list(system.implicit(B__))
    assert len(one[1]) == 1 and one[1][0][1] == 2
    assert sp.simplify(one[1][0][0] / line[1][0][0]).is_number


def test_bad_mode_names_the_contact(system):
    with pytest.raises(s3.StanceError, match="contact 1"):
        system.equations(("sliding", "slipping", "broken"))
    with pytest.raises(s3.StanceError, match="3 contacts"):
        system.equations(("sliding",))


@pytest.fixture(scope="module", params=[1, 2, 3, 5])
def traced(request):
    return exact_boundary(bowl(request.param), tol=1e-8)


def test_traced_points_satisfy_their_silhouette(traced):
    assert traced.arcs
    for a in traced.arcs:
        # unit weight, metre-sized stance: the Newton residual is ~1e-14; the minors add a
        # few products of O(1) numbers
        assert a.residual <= 1e-10, (a.mode, a.residual)
        if a.kind == "curved":
            assert np.max(silhouette_residual(traced.system, a.mode, a.params)) <= 1e-10
            assert a.mode.count("sliding") >= 2 and "broken" not in a.mode
        elif "broken" in a.mode:  # an edge on the line through the two other contacts
            assert a.mode.count("broken") == 1
            xy = traced.system.stance.positions[:, :2]
            i, j = [c for c in range(3) if a.mode[c] != "broken"]
            t = (xy[j] - xy[i]) / np.linalg.norm(xy[j] - xy[i])
            assert np.max(np.abs((a.points - xy[i]) @ np.array([-t[1], t[0]]))) <= 1e-12
        else:  # a ruled piece: sliding contacts on fixed generators (the midpoint slides too)
            assert "sliding" in a.mode and len(a.points) == 3
        if a.kind == "straight":  # on its supporting line: one direction along it
            d = np.array([np.cos(a.thetas[0]), np.sin(a.thetas[0])])
            assert np.max(np.abs((a.points - a.start) @ d)) <= 1e-12


def test_traced_boundary_lies_between_the_certified_bounds(traced):
    sec = traced.section
    P = traced.points
    assert np.all(sec.contains(P) >= 0)  # never outside a certified half-plane
    assert np.max(sec.inner.distance(P)) <= sec.hausdorff_bound + 1e-12
    # closed: each arc starts where the previous one ends. A corner is where a force's length
    # reaches zero, bisected in theta to 1e-13 rad; the support point moves up to ~100 m/rad
    # on the nearly straight arcs of these stances, so 1e-11 m
    for a, b in zip(traced.arcs, traced.arcs[1:] + traced.arcs[:1], strict=True):
        assert np.linalg.norm(b.start - a.end) <= 1e-11


def test_exact_support_between_the_socp_bounds(traced):
    # at tol = 1e-8 the traced support in every SOCP direction lies between the certified
    # inner point's and the certified half-plane's values (to Newton's 1e-12)
    sec = traced.section
    ok = np.isfinite(sec.points[:, 0]) & np.isfinite(sec.values)
    idx = np.flatnonzero(ok)[:: max(1, ok.sum() // 60)]
    for j in idx:
        d = sec.directions[j]
        p = traced.support_point(np.arctan2(d[1], d[0]))
        h = float(d @ p)
        assert d @ sec.points[j] - 1e-12 <= h <= sec.values[j] + 1e-12


def test_modes_agree_with_the_socp_forces(traced):
    sec = traced.section
    ok = np.isfinite(sec.points[:, 0])
    th = np.mod(np.arctan2(sec.directions[ok, 1], sec.directions[ok, 0]), 2 * np.pi)
    modes = sec.modes[ok]
    agree = total = 0
    for a in traced.arcs:
        if a.kind != "curved":
            continue
        lo, hi = a.thetas[0], a.thetas[-1]
        t = lo + np.mod(th - lo, 2 * np.pi)
        # away from the arc's ends, where the SOCP's 1e-3 mode threshold blurs the change
        inside = (t > lo + 1e-2) & (t < hi - 1e-2)
        total += inside.sum()
        agree += sum(tuple(m) == a.mode for m in modes[inside])
    assert total > 0 and agree == total


def _equilibrium_errors(st: s3.Stance, arc) -> tuple[float, float]:
    """Direct oracle, independent of the sympy parametrisation: the arc's forces (per unit
    weight) against the net force and the torque about the CoM, and their cone violation."""
    F = arc.forces
    com = np.column_stack([arc.points, np.zeros(len(arc.points))])
    net = np.abs(F.sum(axis=1) - [0, 0, 1]).max()
    torque = np.abs(np.cross(st.positions[None] - com[:, None], F).sum(axis=1)).max()
    nf = np.einsum("nkj,kj->nk", F, st.normals)
    tang = np.linalg.norm(F - nf[..., None] * st.normals[None], axis=2)
    cone = np.max(tang - st.mu[None] * nf)
    return max(net, torque), cone


def test_traced_forces_balance_gravity_inside_the_cones(traced):
    # unit weight: 1e-12 is ~1e4 ulps of the O(1) forces, the Newton tolerance with margin
    st = traced.system.stance
    for a in traced.arcs:
        eq, cone = _equilibrium_errors(st, a)
        assert eq <= 1e-12 and cone <= 1e-12, (a.kind, a.mode, eq, cone)


def _socp_support(st: s3.Stance, theta: float) -> float:
    """max d . (x, y) over the exact equilibrium set, by cvxpy (an independent solver)."""
    f = cp.Variable((3, 3))
    c = cp.Variable(2)
    P, N, mu = st.positions, st.normals, st.mu
    cons = [cp.sum(f, axis=0) == np.array([0, 0, 1.0])]
    torque = sum(cp.hstack([P[i, 1] * f[i, 2] - P[i, 2] * f[i, 1], P[i, 2] * f[i, 0] - P[i, 0] * f[i, 2],
                            P[i, 0] * f[i, 1] - P[i, 1] * f[i, 0]]) for i in range(3))
    cons += [torque == cp.hstack([c[1], -c[0], 0.0])]
    for i in range(3):
        nf = N[i] @ f[i]
        cons += [cp.norm(f[i] - nf * N[i]) <= mu[i] * nf]
    d = np.array([np.cos(theta), np.sin(theta)])
    prob = cp.Problem(cp.Maximize(d @ c), cons)
    prob.solve(solver="CLARABEL", tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12)
    return float(prob.value)


@pytest.mark.skipif(cp is None, reason="cvxpy missing")
def test_ruled_piece_is_a_face_of_the_section():
    # bowl seed 3 has a 0.43 m straight piece with no broken contact: contacts 0 and 2 slide on
    # fixed generators of their (ruled) cones while contact 0's force shrinks to zero, contact 1
    # sticks. An independent SOCP in its direction reaches the same support value, and its
    # three points are equilibria inside the cones
    B = exact_boundary(bowl(3), tol=1e-8)
    ruled = [a for a in B.arcs if a.kind == "straight" and "broken" not in a.mode]
    assert ruled and max(a.length for a in ruled) > 0.1
    for a in ruled:
        t = float(a.thetas[0])
        d = np.array([np.cos(t), np.sin(t)])
        # Clarabel's gap tolerance 1e-12 on an O(1) objective; 1e-8 leaves room for its
        # termination on a problem whose optimal face is a segment
        assert abs(_socp_support(B.system.stance, t) - d @ a.start) <= 1e-8
        assert np.ptp(a.points @ d) <= 1e-12


def test_degenerate_sections_have_no_closed_boundary():
    # too steep for the friction: empty
    up = np.array([np.sin(np.radians(40)), 0, np.cos(np.radians(40))])
    P = [[1.0, 0, 0], [-0.5, 0.8, 0], [-0.5, -0.8, 0]]
    B = exact_boundary(s3.Stance.from_arrays(P, [up] * 3, 0.3))
    assert B.section.status == "empty" and B.arcs == ()
    # all three normals vertical and coplanar: the support triangle, three edges
    B = exact_boundary(s3.Stance.from_arrays(P, [[0, 0, 1.0]] * 3, 0.5))
    assert [a.kind for a in B.arcs] == ["straight"] * 3
    def cross(u, v):
        return u[0] * v[1] - u[1] * v[0]

    shoelace = 0.5 * sum(cross(a.start, a.end) for a in B.arcs)
    Q = np.array(P)[:, :2]
    assert abs(shoelace - 0.5 * abs(cross(Q[1] - Q[0], Q[2] - Q[0]))) <= 1e-12


def test_frictionless_contact_is_always_sliding():
    # mu = 0 at one contact: its force is along its normal (generator form with two multipliers)
    st = bowl(1)
    st = s3.Stance.from_arrays(st.positions, st.normals, [0.5, 0.0, 0.5])
    B = exact_boundary(st, tol=1e-8)
    assert B.section.status == "polygon" and B.arcs
    for a, b in zip(B.arcs, B.arcs[1:] + B.arcs[:1], strict=True):
        assert a.mode[1] in ("sliding", "broken")
        assert np.linalg.norm(b.start - a.end) <= 1e-11 and a.residual <= 1e-10
        eq, cone = _equilibrium_errors(st, a)
        assert eq <= 1e-12 and cone <= 1e-12


@hst.composite
def stances(draw):
    """Three contacts on a metre-sized patch, heights within 0.3 m, normals tilted up to 45
    degrees in any azimuth, mu in [0.2, 1]; triangles of area >= 0.05 m^2."""
    f = hst.floats
    xy = np.array([[draw(f(-1, 1)), draw(f(-1, 1))] for _ in range(3)])
    e1, e2 = xy[1] - xy[0], xy[2] - xy[0]
    area = 0.5 * abs(e1[0] * e2[1] - e1[1] * e2[0])
    assume(area >= 0.05)
    z = [draw(f(-0.3, 0.3)) for _ in range(3)]
    tilt = [np.radians(draw(f(0, 45))) for _ in range(3)]
    az = [draw(f(0, 2 * np.pi)) for _ in range(3)]
    N = [[np.sin(t) * np.cos(a), np.sin(t) * np.sin(a), np.cos(t)] for t, a in zip(tilt, az, strict=True)]
    mu = [draw(f(0.2, 1.0)) for _ in range(3)]
    return s3.Stance.from_arrays(np.column_stack([xy, z]), N, mu)


# 4 examples, every one a traced polygon (before: 6 drawn, the non-polygons returning early)
@settings(max_examples=4, deadline=None, derandomize=True)
@given(stances())
def test_random_stances_trace_between_the_certified_bounds(st):
    # only polygons have a closed boundary to check: other examples are rejected before the
    # costly trace (hypothesis fails the test as unsatisfiable if too few remain), and a polygon
    # must have been traced
    assume(s3.cross_section(st, friction="exact", tol=1e-8).status == "polygon")
    B = exact_boundary(st, tol=1e-8)
    sec = B.section
    assert sec.status == "polygon" and B.arcs, B
    for a, b in zip(B.arcs, B.arcs[1:] + B.arcs[:1], strict=True):
        assert np.linalg.norm(b.start - a.end) <= 1e-11  # as in the closure test above
        assert a.residual <= 1e-10
        eq, cone = _equilibrium_errors(st, a)
        assert eq <= 1e-12 and cone <= 1e-12
    ok = np.flatnonzero(np.isfinite(sec.points[:, 0]) & np.isfinite(sec.values))
    for j in ok[:: max(1, len(ok) // 40)]:
        d = sec.directions[j]
        h = float(d @ B.support_point(np.arctan2(d[1], d[0])))
        assert d @ sec.points[j] - 1e-12 <= h <= sec.values[j] + 1e-12


def test_symmetric_flat_stance_is_the_triangle():
    # by hand: three contacts at one height, 120 degrees apart on a unit circle, normals tilted
    # 20 degrees inward with mu = 0.5 (> tan 20): horizontal forces at equal heights produce no
    # moment about horizontal axes, so the CoM is a convex combination of the contacts, and each
    # contact can hold the body alone (its cone contains the vertical). The section is the
    # triangle of the contacts: three straight edges, each with the opposite contact broken.
    ang = np.radians([0, 120, 240])
    a = np.radians(20)
    P = np.column_stack([np.cos(ang), np.sin(ang), np.zeros(3)])
    N = np.column_stack([-np.sin(a) * np.cos(ang), -np.sin(a) * np.sin(ang), np.full(3, np.cos(a))])
    B = s3.exact_boundary(s3.Stance.from_arrays(P, N, 0.5))  # the public name (DESIGN.md)
    assert [arc.kind for arc in B.arcs] == ["straight"] * 3
    for arc in B.arcs:
        b = arc.mode.index("broken")
        ends = {tuple(np.round(p, 12)) for p in (arc.start, arc.end)}
        want = {tuple(np.round(P[i, :2], 12)) for i in range(3) if i != b}
        assert ends == want


def test_exact_boundary_needs_three_contacts():
    st = s3.Stance.from_arrays([[0.0, 0, 0], [1.0, 0, 0]], [[0, 0, 1]] * 2, 0.5)
    with pytest.raises(s3.StanceError, match="3-contact"):
        exact_boundary(st)
