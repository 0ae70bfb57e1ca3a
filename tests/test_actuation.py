"""Force limits in the section (stance3d.ForceLimits) and joint-torque limits from Pinocchio
(robots.torque_limits), checked against LPs that assemble the torques independently here
(``pinocchio.computeFrameJacobian`` per contact frame, ``computeGeneralizedGravity``), against
each other (shadow, vertex enumeration, projection) and, for exact cones, against an SOCP."""

import itertools

import cvxpy as cp
import numpy as np
import pinocchio as pin
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog
from strategies3d import stances3d

import stance3d
from robots import RobotError, analyse, lump, torque_limits
from robots.actuation import actuated_joints, weight
from robots.cli import main as cli_main
from stance2d.errors import StanceError

# regions from exact LP geometry (shadow vertex, certified bases; cdd vertices checked by LPs)
LP_TOL = 1e-9
# a CoM this far inside or outside the region (m) is decided by HiGHS at 1e-10 tolerances
MARGIN = 1e-6


@pytest.fixture(scope="module")
def hyq():
    return lump("hyq")


@pytest.fixture(scope="module")
def anymal():
    return lump("anymal")


def _wrench(body):
    return stance3d.Wrench3(force=weight(body))


def _independent_torque_rows(body):
    """``(J_a^T per contact, g_a)``: the point Jacobians from computeFrameJacobian (not
    getFrameJacobian after computeJointJacobians, as robots.actuation does), shifted to the
    contact point with the frame's world rotation, and the gravity torques."""
    model, q = body.model, body.q
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    idx, _ = actuated_joints(model)
    Js = []
    for frame, p in zip(body.contact_frames, body.stance.positions, strict=True):
        fid = model.getFrameId(frame)
        J6 = pin.computeFrameJacobian(model, data, q, fid, pin.ReferenceFrame.LOCAL)  # body axes
        R, o = data.oMf[fid].rotation, data.oMf[fid].translation
        Jv, Jw = R @ J6[:3], R @ J6[3:]  # world axes, at the frame origin
        Js.append(Jv + np.cross(Jw.T, p - o).T)  # v_p = v + w x (p - o)
    g = pin.computeGeneralizedGravity(model, model.createData(), q)
    return np.array(Js)[:, :, idx], np.asarray(g)[idx]


def _direct_lp(body, tau_max, com_xy, edges=8, slack=0.0):
    """Is ``com_xy`` held: generator weights >= 0 at each contact, sum f = -weight, moments
    about the CoM zero, |g_a - sum J_a^T f| <= tau_max (+ slack); forces in newtons."""
    st = body.stance
    g, owner = st.generators(edges, "inscribed")
    J, ga = _independent_torque_rows(body)
    W = weight(body)
    c = np.array([com_xy[0], com_xy[1], body.com[2]])
    F = np.zeros((3, len(g)))
    M = np.zeros((3, len(g)))
    T = np.zeros((len(ga), len(g)))
    for j, (gj, i) in enumerate(zip(g, owner, strict=True)):
        F[:, j] = gj
        M[:, j] = np.cross(st.positions[i] - c, gj)
        T[:, j] = J[i].T @ gj  # J_a^T f contribution
    A_eq = np.vstack([F, M])
    b_eq = np.concatenate([-W, np.zeros(3)])
    tm = np.broadcast_to(tau_max, ga.shape) + slack
    ok = np.isfinite(tm)
    A_ub = np.vstack([-T[ok], T[ok]])
    b_ub = np.concatenate([tm[ok] - ga[ok], tm[ok] + ga[ok]])
    res = linprog(np.zeros(len(g)), A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=(0, None),
                  method="highs", options={"primal_feasibility_tolerance": 1e-10})
    assert res.status in (0, 2), res.message
    return res.status == 0


def _section(body, limit, method="shadow", edges=8, cone="inscribed"):
    return stance3d.cross_section(body.stance, edges=edges, cone=cone, method=method, wrench=_wrench(body),
                                  force_limits=torque_limits(body, limit))


def _inside(small, big, tol=LP_TOL):
    """Every vertex of ``small`` within ``tol`` of ``big``."""
    return small.is_empty or bool(np.all(big.distance(small.vertices) <= tol))


def test_infinite_limits_give_the_friction_region(hyq):
    free = stance3d.cross_section(hyq.stance)
    for limits in (torque_limits(hyq, np.inf), stance3d.ForceLimits.normal(hyq.stance, np.inf)):
        r = stance3d.cross_section(hyq.stance, wrench=_wrench(hyq), force_limits=limits)
        assert r.stats["force_limits"] == 0
        assert r.hausdorff(free) <= 1e-12
    # limits far beyond what the posture needs give the same region by another route (rows kept,
    # but those that no force of the cones makes tight: no positive weight on any cone edge)
    r = _section(hyq, 1e6)
    lim = torque_limits(hyq, 1e6)
    g, owner = hyq.stance.generators(8, "inscribed")
    weights = np.einsum("rjc,jc->rj", lim.G.reshape(len(lim.h), -1, 3)[:, owner], g)
    never = int(np.sum((weights.max(axis=1) <= 0) & (lim.h > 0)))
    assert 0 < never < 12  # (HyQ's knees: one of each pair)
    assert r.stats["force_limits"] == 24 - never and r.hausdorff(free) <= LP_TOL


@pytest.mark.parametrize("name,limit", [("hyq", 40.0), ("hyq", None), ("anymal", 20.0)])
def test_membership_matches_a_direct_lp_with_independent_torques(name, limit, hyq, anymal):
    body = {"hyq": hyq, "anymal": anymal}[name]
    region = _section(body, limit)
    assert region.status == "polygon"
    tau = np.asarray(body.model.effortLimit)[actuated_joints(body.model)[0]] if limit is None else limit
    free = stance3d.cross_section(body.stance)
    lo, hi = free.vertices.min(axis=0) - 0.05, free.vertices.max(axis=0) + 0.05
    rng = np.random.default_rng(3)
    pts = np.vstack([rng.uniform(lo, hi, size=(60, 2)), region.vertices * 0.999 + 0.001 * region.centroid])
    checked = 0
    for p in pts:
        inside = region.contains(p, tol=0.0)
        d = -_boundary_distance(region, p) if inside else float(region.distance(p))
        if abs(d) < MARGIN:
            continue
        assert _direct_lp(body, tau, p) == (d < 0), (p, d)
        checked += 1
    assert checked >= 40


def _boundary_distance(poly, p):
    return float(np.min(poly.offsets - poly.normals @ p))


def test_monotone_in_the_limits(hyq):
    regions = [_section(hyq, t) for t in (25.0, 40.0, 80.0, np.inf)]
    areas = [r.area for r in regions]
    assert all(a < b for a, b in itertools.pairwise(areas))
    for small, big in itertools.pairwise(regions):
        assert _inside(small, big)


def test_binding_labels_agree_with_the_lp(anymal):
    tau = 20.0
    report = analyse(anymal, friction="polyhedral", torque_limits=tau)
    region, free = report.region, report.friction_region
    V = region.vertices
    names = actuated_joints(anymal.model)[1]
    assert len(report.binding) == len(V)
    kinds = set()
    for i, label in enumerate(report.binding):
        a, b = V[i], V[(i + 1) % len(V)]
        e = b - a
        n = np.array([e[1], -e[0]]) / np.linalg.norm(e)
        mid = 0.5 * (a + b)
        out = mid + 1e-4 * n  # just outside the edge
        assert _direct_lp(anymal, tau, mid - 1e-4 * n) and not _direct_lp(anymal, tau, out)
        if label == "friction":
            kinds.add("friction")
            assert not free.contains(out, tol=0.0)  # friction alone stops the forces here
            continue
        kinds.add("joint")
        assert free.contains(out, tol=0.0)  # friction alone would allow it: a torque limit binds
        relaxed = np.full(len(names), tau)
        relaxed[names.index(label)] = 10 * tau
        assert _direct_lp(anymal, relaxed, out)  # freeing the named joint lets the CoM out
    assert kinds == {"friction", "joint"}


@pytest.mark.parametrize("limit", [40.0, None])
def test_three_methods_agree_with_limits(hyq, limit):
    shadow = _section(hyq, limit)
    for method in ("vertex-enumeration", "projection"):
        other = _section(hyq, limit, method=method)
        assert other.hausdorff(shadow) <= LP_TOL, method


def test_three_methods_agree_with_normal_force_limits():
    st = stance3d.Stance.from_arrays([[0, 0, 0], [1, 0, 0.1], [0.2, 1, 0], [1.1, 0.9, -0.1]],
                                     [[0, 0, 1], [0.1, 0, 1], [0, 0.2, 1], [0, 0, 1]], 0.6)
    free = stance3d.cross_section(st)
    for fmax in (0.6, 0.4, 0.3, [0.5, 0.3, 0.4, 0.35]):
        lim = stance3d.ForceLimits.normal(st, fmax)
        r = [stance3d.cross_section(st, method=m, force_limits=lim)
             for m in ("shadow", "vertex-enumeration", "projection")]
        assert r[0].status == "polygon" and r[0].area < free.area
        assert r[1].hausdorff(r[0]) <= LP_TOL and r[2].hausdorff(r[0]) <= LP_TOL
    # batch = one by one
    lim = stance3d.ForceLimits.normal(st, 0.4)
    one = stance3d.cross_section(st, force_limits=lim)
    batch = stance3d.cross_sections([st, st], force_limits=[lim, None])
    assert batch[0].hausdorff(one) <= 1e-12 and batch[1].hausdorff(free) <= 1e-12


def _socp_problem(body, tau, xy, objective):
    """Exact Coulomb cones on the world forces, the weight balanced with the CoM at ``(x, y,
    com_z)`` (``xy`` numbers or a cvxpy variable), ``|tau_a| <= tau`` (a scalar or one per joint)
    with the torques from the independent Jacobians; solved by Clarabel through cvxpy."""
    st = body.stance
    J, ga = _independent_torque_rows(body)
    W = weight(body)
    k = len(st)
    f = cp.Variable((k, 3))
    cons = []
    for i in range(k):
        n = st.normals[i]
        fn = f[i] @ n
        cons.append(cp.norm(f[i] - fn * n) <= st.mu[i] * fn)
    cons.append(cp.sum(f, axis=0) == -W)
    # moments about the CoM (x, y, z0): sum p_i x f_i + c x W = 0
    cz = body.com[2]
    mom = sum(cp.hstack([st.positions[i, 1] * f[i, 2] - st.positions[i, 2] * f[i, 1],
                         st.positions[i, 2] * f[i, 0] - st.positions[i, 0] * f[i, 2],
                         st.positions[i, 0] * f[i, 1] - st.positions[i, 1] * f[i, 0]]) for i in range(k))
    cw = cp.hstack([xy[1] * W[2] - cz * W[1], cz * W[0] - xy[0] * W[2], xy[0] * W[1] - xy[1] * W[0]])
    cons.append(mom + cw == 0)
    tq = ga - sum(J[i].T @ f[i] for i in range(k))
    tm = np.broadcast_to(np.asarray(tau, dtype=float), ga.shape)
    cons += [tq <= tm, tq >= -tm]
    prob = cp.Problem(objective, cons)
    prob.solve(solver=cp.CLARABEL)
    return prob


def _socp_support(body, tau, d):
    """max d . (x, y) over exact Coulomb cones with the torque limits."""
    c = cp.Variable(2)
    prob = _socp_problem(body, tau, c, cp.Maximize(d @ c))
    assert prob.status == "optimal"
    return prob.value


def _socp_held(body, tau, xy):
    """Is the CoM ``(x, y, com_z)`` held with exact Coulomb cones and the torque limits."""
    prob = _socp_problem(body, tau, np.asarray(xy, dtype=float), cp.Minimize(0))
    assert prob.status in ("optimal", "infeasible"), prob.status
    return prob.status == "optimal"


def test_exact_cones_are_bracketed_with_limits(hyq):
    tau = 40.0
    ex = stance3d.cross_section(hyq.stance, friction="exact", tol=1e-6, wrench=_wrench(hyq),
                                force_limits=torque_limits(hyq, tau))
    assert ex.solver == "native" and ex.converged and ex.hausdorff_bound <= 1e-6 and ex.status == "polygon"
    assert _inside(ex.inner, ex.outer)
    for edges in (64, 128):
        inscribed, circumscribed = _section(hyq, tau, edges=edges), _section(hyq, tau, edges=edges,
                                                                              cone="circumscribed")
        assert _inside(inscribed, ex.outer) and _inside(ex.inner, circumscribed)
        assert circumscribed.area >= ex.outer.area >= ex.inner.area >= inscribed.area
    # the certified points' forces: real, balancing the weight, within every torque limit as
    # assembled here from the independent Jacobians
    J, ga = _independent_torque_rows(hyq)
    ok = np.all(np.isfinite(ex.points), axis=1)
    assert ok.sum() >= 16 and not np.isnan(ex.forces[ok]).any()
    for F in ex.forces[ok]:
        assert np.allclose(F.sum(axis=0), -weight(hyq), atol=1e-6)
        tq = ga - np.einsum("ixa,ix->a", J, F)
        assert np.all(np.abs(tq) <= tau + 1e-6)
    for ang in np.linspace(0, 2 * np.pi, 6, endpoint=False):
        d = np.array([np.cos(ang), np.sin(ang)])
        h = _socp_support(hyq, tau, d)
        # the SOCP solver's own tolerance (~1e-8 relative) is the slack
        assert ex.inner.support(d) - 1e-6 <= h <= ex.outer.support(d) + 1e-6


def test_exact_analysis_labels_joints_from_the_multipliers(anymal):
    tau = 20.0
    report = analyse(anymal, friction="exact", torque_limits=tau)
    region, free = report.region, report.friction_region
    assert region.solver == "native" and region.converged
    V = region.inner.vertices
    names = actuated_joints(anymal.model)[1]
    assert len(report.binding) == len(V) and set(report.binding) <= set(names) | {"friction"}
    # edges spread around the boundary, checked by the SOCP: just outside, friction alone holds
    # the CoM where a joint is named (and freeing that joint does too), and does not where
    # "friction" is named
    step = max(1, len(V) // 24)
    friction_edges = [i for i, lab in enumerate(report.binding) if lab == "friction"]
    kinds, passed, tried = set(), 0, 0
    for i in sorted(set(range(0, len(V), step)) | set(friction_edges[:4])):
        label = report.binding[i]
        a, b = V[i], V[(i + 1) % len(V)]
        e = b - a
        n = np.array([e[1], -e[0]]) / np.linalg.norm(e)
        out = 0.5 * (a + b) + (region.hausdorff_bound + 1e-4) * n
        tried += 1
        if label == "friction":
            kinds.add("friction")
            passed += free.contains(out) == -1
            continue
        kinds.add("joint")
        relaxed = np.full(len(names), tau)
        relaxed[names.index(label)] = 10 * tau
        passed += free.contains(out) == 1 and _socp_held(anymal, relaxed, out)
    assert kinds == {"friction", "joint"} and tried >= 12
    # a label is that of the solved direction nearest the edge normal: at the switch between two
    # limits an edge may take its neighbour's label
    assert passed >= 0.8 * tried, (passed, tried)


def test_infeasible_limits_give_an_empty_region_naming_a_joint(hyq):
    r = _section(hyq, 20.0)
    names = actuated_joints(hyq.model)[1]
    assert r.status == "empty" and r.stats["empty_limit"] in names
    assert r.stats["empty_limit"] in r.stats["empty_reason"]
    for method in ("vertex-enumeration", "projection"):
        assert _section(hyq, 20.0, method=method).is_empty
    assert not _direct_lp(hyq, 20.0, hyq.com[:2])
    report = analyse(hyq, friction="polyhedral", torque_limits=20.0)
    assert report.is_empty and r.stats["empty_limit"] in report.summary
    ex = stance3d.cross_section(hyq.stance, friction="exact", wrench=_wrench(hyq),
                                force_limits=torque_limits(hyq, 20.0))
    assert ex.is_empty and ex.stats["empty_limit"] in names


@pytest.mark.parametrize("bad,field", [(-1.0, "limits"), (np.nan, "limits"), (np.ones(5), "shape"),
                                       ("x", "limits")])
def test_bad_torque_limits_name_the_field(hyq, bad, field):
    with pytest.raises(RobotError, match=field):
        torque_limits(hyq, bad)


def test_bad_force_limits_name_the_field():
    st = stance3d.Stance.from_arrays([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 1]] * 3, 0.5)
    with pytest.raises(StanceError, match="force_limits: G"):
        stance3d.ForceLimits(np.ones((2, 7)), np.ones(2))
    with pytest.raises(StanceError, match=r"force_limits: h\[1\]"):
        stance3d.ForceLimits(np.ones((2, 9)), [1.0, np.nan])
    with pytest.raises(StanceError, match="force_limits: h must have shape"):
        stance3d.ForceLimits(np.ones((2, 9)), np.ones(3))
    with pytest.raises(StanceError, match="fmax of contact 2"):
        stance3d.ForceLimits.normal(st, [1, 1, -1])
    with pytest.raises(StanceError, match="written for 2 contacts"):
        stance3d.cross_section(st, force_limits=stance3d.ForceLimits(np.ones((1, 6)), [1.0]))
    with pytest.raises(StanceError, match="force_limits must be"):
        stance3d.cross_section(st, force_limits=np.ones((1, 9)))


def test_cli_torque_flags(tmp_path, capsys):
    import json

    from robots.cli import _torque_option, build_parser

    assert cli_main(["analyse", "anymal", "--friction", "polyhedral", "--torque-limit", "20", "--json",
                     "--no-pictures", "--out", str(tmp_path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["torque_limited"] and "LF_KFE" in out["binding"]
    parse = build_parser().parse_args
    assert _torque_option(parse(["analyse", "anymal", "--torque-limits"])) is True
    assert _torque_option(parse(["analyse", "anymal"])) is None
    assert _torque_option(parse(["analyse", "anymal", "--torque-limit", "40"])) == 40.0
    with pytest.raises(StanceError, match="--torque-limit"):
        _torque_option(parse(["analyse", "anymal", "--torque-limit", "-3"]))


@settings(max_examples=10, deadline=None)
@given(stances3d(min_k=3, max_k=5), st.floats(0.2, 1.0))
def test_random_stances_with_normal_limits_agree_across_methods_and_with_an_lp(stance, fmax):
    lim = stance3d.ForceLimits.normal(stance, fmax)
    shadow = stance3d.cross_section(stance, force_limits=lim)
    free = stance3d.cross_section(stance)
    assert _inside(shadow, free) if free.is_bounded else True
    if shadow.is_empty or not shadow.is_bounded:
        assert shadow.is_empty or not free.is_bounded
        event("limited region empty or unbounded")
        return
    event("limited region bounded")
    for method in ("vertex-enumeration", "projection"):
        other = stance3d.cross_section(stance, method=method, force_limits=lim)
        assert other.hausdorff(shadow) <= LP_TOL * max(1.0, float(np.abs(shadow.vertices).max()))
    V = shadow.vertices
    if shadow.dimension < 2:
        # a point or a segment has no inside: its vertices are held, and points just off it
        # (across the segment and beyond its ends, or around the point) are not
        event("limited region a point or a segment")
        for v in V:
            assert _held_with_normal_limits(stance, v, fmax), v
        e = V[-1] - V[0]
        u = e / np.linalg.norm(e) if np.linalg.norm(e) > 1e-12 else np.array([1.0, 0.0])
        n = np.array([-u[1], u[0]])
        for off in (V[0] - 1e-5 * u, V[-1] + 1e-5 * u, V.mean(axis=0) + 1e-5 * n, V.mean(axis=0) - 1e-5 * n):
            assert not _held_with_normal_limits(stance, off, fmax), off
        return
    # a direct LP at points just inside and outside each edge (world forces, unit weight)
    for i in range(len(V)):
        a, b = V[i], V[(i + 1) % len(V)]
        e = b - a
        if np.linalg.norm(e) < 1e-4:
            continue
        n = np.array([e[1], -e[0]]) / np.linalg.norm(e)
        for sign in (-1.0, 1.0):
            held = _held_with_normal_limits(stance, 0.5 * (a + b) + sign * 1e-5 * n, fmax)
            assert held == (sign < 0), (i, sign)


def _held_with_normal_limits(stance, xy, fmax) -> bool:
    """One LP at the CoM ``(x, y, 0)``: 8-edge inscribed generator weights, world forces per
    unit weight, balancing gravity with every contact's normal force at most ``fmax``."""
    g, owner = stance.generators(8, "inscribed")
    g = g / np.linalg.norm(g, axis=1, keepdims=True)
    c = np.append(xy, 0.0)
    M = np.cross(stance.positions[owner] - c, g).T
    Nrow = np.zeros((len(stance), len(g)))
    Nrow[owner, np.arange(len(g))] = np.einsum("jx,jx->j", stance.normals[owner], g)
    res = linprog(np.zeros(len(g)), A_ub=Nrow, b_ub=np.full(len(stance), fmax),
                  A_eq=np.vstack([g.T, M]), b_eq=np.array([0, 0, 1.0, 0, 0, 0]), bounds=(0, None),
                  method="highs", options={"primal_feasibility_tolerance": 1e-10})
    return res.status == 0
