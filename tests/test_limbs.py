"""robots.limb_disturbance, the robust analysis of real robots, lump(lift=) and check_motion,
each checked against Pinocchio's centroidal dynamics computed independently and the direct
feasibility oracle (stance3d.is_feasible)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")
pytest.importorskip("example_robot_data")

import robots  # noqa: E402
import stance3d  # noqa: E402
from robots.cli import main  # noqa: E402
from robots.limbs import limb_joints  # noqa: E402


@pytest.fixture(scope="module")
def talos():
    return robots.lump("talos")


@pytest.fixture(scope="module")
def slope3():
    """anymal on three feet on a 20 degree slope."""
    return robots.lump("anymal", terrain="slope:20", lift=["LF"])


@pytest.fixture(scope="module")
def anymal3():
    """anymal on three feet, its LF leg free to swing."""
    return robots.lump("anymal", lift=["LF"])


def _rate(body, joints, v, a) -> np.ndarray:
    """m g - dh_G/dt, independently: Pinocchio's centroidal momentum time variation."""
    model = body.model
    data = model.createData()
    V, A = np.zeros(model.nv), np.zeros(model.nv)
    for j, vj, aj in zip(joints, v, a, strict=True):
        k = model.idx_vs[model.getJointId(j)]
        V[k], A[k] = vj, aj
    pin.computeCentroidalMomentumTimeVariation(model, data, body.q, V, A)
    g = body.mass * np.asarray(model.gravity.linear)
    return np.concatenate([g, np.zeros(3)]) - np.concatenate([data.dhg.linear, data.dhg.angular])


def _in_zonotope(W, w, tol=1e-9) -> bool:
    from scipy.optimize import linprog

    G = W.generators
    res = linprog(np.zeros(len(G)), A_eq=G.T, b_eq=w - W.center, bounds=(-1 - tol, 1 + tol), method="highs")
    return res.status == 0


@pytest.mark.parametrize("which, limb, qdd", [("talos", "arm_left", 5.0),
                                              ("anymal3", "LF", (5.0, 10.0, 20.0))])
def test_vertices_are_momentum_rates_at_the_corners(which, limb, qdd, request):
    body = request.getfixturevalue(which)
    W = robots.limb_disturbance(body, limb=limb, qdd=qdd)
    joints = limb_joints(body, limb)
    bound = np.broadcast_to(np.asarray(qdd, float), (len(joints),))
    corners = np.array([_rate(body, joints, np.zeros(len(joints)), s * bound)
                        for s in itertools.product((-1.0, 1.0), repeat=len(joints))])
    V = W.vertices
    assert len(V) == len(corners) == 2 ** len(joints)
    scale = np.abs(corners).max()
    # each corner is a vertex and each vertex a corner, to 1e-9 relative
    d = np.linalg.norm(corners[:, None] - V[None], axis=2)
    assert d.min(axis=1).max() <= 1e-9 * scale
    assert d.min(axis=0).max() <= 1e-9 * scale
    assert np.allclose(W.nominal, [0, 0, -body.mass * 9.81, 0, 0, 0], rtol=1e-12)


def test_sampled_motions_with_velocity_are_inside(anymal3):
    joints = limb_joints(anymal3, "LF")
    qdd, qd = np.array([8.0, 15.0, 20.0]), np.array([3.0, 4.0, 6.0])
    W = robots.limb_disturbance(anymal3, limb="LF", qdd=qdd, qd=qd)
    W_acc = robots.limb_disturbance(anymal3, limb="LF", qdd=qdd)
    rng = np.random.default_rng(7)
    outside_acc_only = 0
    for k in range(60):
        # corners of the velocity box too: the quadratic term is largest there
        v = qd * (rng.choice((-1.0, 1.0), 3) if k % 2 else rng.uniform(-1, 1, 3))
        a = qdd * rng.uniform(-1, 1, 3)
        w = _rate(anymal3, joints, v, a)
        assert _in_zonotope(W, w), (v, a)
        outside_acc_only += not _in_zonotope(W_acc, w)
    assert outside_acc_only > 0  # the velocity part matters, so the check above has teeth


def test_no_motion_is_the_nominal_analysis(talos):
    W = robots.limb_disturbance(talos, limb="arm_left", qdd=0.0, qd=0.0)
    assert len(W.vertices) == 1 and np.allclose(W.vertices[0], W.nominal, atol=0)
    plain = robots.analyse(talos, friction="polyhedral")
    r = robots.analyse(talos, friction="polyhedral", disturbance=W)
    assert r.robust_region.status == "unbounded"
    assert r.robust_inside == plain.inside == r.inside
    assert r.robust_margin == pytest.approx(plain.margin, abs=1e-9)
    assert r.disturbance_scale == np.inf
    assert r.max_robust_height[1] == np.inf
    assert r.margin == plain.margin and r.status == plain.status


def test_disturbance_scale_against_the_direct_lp(slope3):
    body = slope3
    W = robots.limb_disturbance(body, limb="LF", qdd=(10.0, 20.0, 30.0), qd=2.0)
    r = robots.analyse(body, friction="polyhedral", disturbance=W)
    s = r.disturbance_scale
    assert r.robust.scale_status == "held" and 0 < s < np.inf

    def held(scale):
        return all(stance3d.is_feasible(body.stance, body.com, stance3d.Wrench3(w[:3], w[3:]))
                   for w in W.scaled(scale).vertices)

    assert held(0.99 * s)
    assert not held(1.01 * s)
    assert r.robust_inside == (s >= 1.0)


def test_robust_fields_in_table_json_and_pictures(talos, tmp_path):
    W = robots.limb_disturbance(talos, limb="arm_left", qdd=5.0)
    r = robots.analyse(talos, friction="polyhedral", disturbance=W)
    R = r.robust_region
    assert R.status == "polytope" and r.robust_inside is True
    # the robust region sits inside the nominal prism; the CoM's margin shrinks
    assert 0 < r.robust_margin <= r.margin + 1e-12
    point, height = r.max_robust_height
    assert R.contains(point) and height == pytest.approx(R.outer.support((0, 0, 1)), abs=1e-12)
    d = r.to_dict()["robust"]
    assert d["inside"] is True and d["disturbance_scale"] == pytest.approx(r.disturbance_scale)
    assert "robust margin" in r.table() and "highest robust CoM" in r.table()
    png, glb = r.save_pictures(tmp_path / "t", robot=False)
    import trimesh

    assert "robust region" in trimesh.load(glb).geometry
    assert png.stat().st_size > 0
    assert "region/polytope" in [n.path for n in r.view().nodes]  # the 3D view draws the robust polytope


def test_signed_margin_outside_is_a_distance(talos):
    from robots.robustness import signed_distance

    W = robots.limb_disturbance(talos, limb="arm_left", qdd=5.0)
    P = robots.analyse(talos, friction="polyhedral", disturbance=W).robust_region.outer
    top, _ = P.max_height()
    x = top + np.array([0.0, 0.0, 0.5])
    d = signed_distance(P, x)
    # the nearest point of P is no farther than the highest vertex; and not closer than the plane bound
    assert -0.5 - 1e-12 <= d < 0
    A, b = P.halfspaces
    assert -d >= float(((A @ x - b) / np.linalg.norm(A, axis=1)).max()) - 1e-12


def test_lift_drops_a_foot(anymal3):
    assert len(anymal3.stance) == 3 and "LF_FOOT" not in anymal3.contact_frames
    assert anymal3.lifted == ("LF_FOOT",)
    assert anymal3.visual_model is not None and anymal3.collision_model is not None
    from robots.catalog import entry, foot_shapes, load
    from robots.lump import lifted_frames  # the name resolution alone, without loading the robot again

    wrapper = load("anymal")
    shapes = foot_shapes(wrapper, entry("anymal"))
    assert lifted_frames("anymal", wrapper.model, shapes, "LF_FOOT", entry("anymal")) == ("LF_FOOT",)
    with pytest.raises(robots.RobotError, match=r"lift.*'XX'.*LF, LH"):
        lifted_frames("anymal", wrapper.model, shapes, "XX", entry("anymal"))
    with pytest.raises(robots.RobotError, match="every foot"):
        lifted_frames("anymal", wrapper.model, shapes, ["LF", "LH", "RF", "RH"], entry("anymal"))


def test_check_motion_at_rest_is_the_static_verdict(talos, anymal3):
    for body in (talos, anymal3):
        plain = robots.analyse(body, friction="polyhedral")
        times = np.linspace(0.0, 1.0, 4)
        c = robots.check_motion(body, times, np.tile(body.q, (4, 1)))
        assert np.all(c.held == plain.inside)
        assert np.allclose(c.margin, plain.margin, atol=1e-9)
        assert np.allclose(c.com, body.com, atol=1e-12)
        assert np.allclose(c.wrench, [[0, 0, -body.mass * 9.81, 0, 0, 0]] * 4, atol=1e-9)
        assert c.first_failure is (None if plain.inside else 0)
        # a value: private read-only copies (times was the caller's own array)
        assert c.times is not times and not c.times.flags.writeable
        for name in ("com", "wrench", "held", "margin", "qd", "qdd"):
            assert not getattr(c, name).flags.writeable, name


def test_an_unsafe_motion_fails_where_the_oracle_fails(slope3):
    body = slope3
    joints = limb_joints(body, "LF")
    model = body.model
    iq = [model.idx_qs[model.getJointId(j)] for j in joints]
    iv = [model.idx_vs[model.getJointId(j)] for j in joints]
    amp, om = np.array([0.3, 0.6, 0.9]), 2 * np.pi * 2.5
    times = np.linspace(0.0, 0.4, 81)
    Q = np.tile(body.q, (len(times), 1))
    V = np.zeros((len(times), model.nv))
    A = np.zeros((len(times), model.nv))
    ph = om * times[:, None]
    Q[:, iq] += amp * np.sin(ph)
    V[:, iv] = amp * om * np.cos(ph)
    A[:, iv] = -amp * om ** 2 * np.sin(ph)
    W = robots.limb_disturbance(body, limb="LF", qdd=amp * om ** 2, qd=amp * om)
    r = robots.analyse(body, friction="polyhedral", disturbance=W)
    assert r.robust_inside is False  # the analysis calls the motion unsafe
    c = robots.check_motion(body, times, Q, V, A)
    assert c.first_failure is not None and c.held[0]
    i = c.first_failure
    w = c.wrench[i]
    assert not stance3d.is_feasible(body.stance, c.com[i], stance3d.Wrench3(w[:3], w[3:]))
    # and every verdict agrees with the oracle
    for k in range(0, len(times), 8):
        w = c.wrench[k]
        assert c.held[k] == stance3d.is_feasible(body.stance, c.com[k], stance3d.Wrench3(w[:3], w[3:]))
    # finite differences land close to the analytic rates
    fd = robots.check_motion(body, times, Q)
    assert np.abs(fd.qd[5:-5] - V[5:-5]).max() < 0.05 * np.abs(V).max()


@pytest.mark.parametrize("kwargs, field", [
    ({"limb": "wing"}, "limb"), ({"joints": ["nope"]}, "joints"), ({"limb": "LF", "qdd": -1.0}, "qdd"),
    ({"limb": "LF", "qd": np.nan}, "qd"), ({"limb": "LF", "qdd": [1.0, 2.0]}, "qdd"), ({}, "limb")])
def test_bad_limb_input(anymal3, kwargs, field):
    with pytest.raises(robots.RobotError, match=field) as e:
        robots.limb_disturbance(anymal3, **kwargs)
    assert "\n" not in str(e.value)


def test_bad_trajectory(anymal3):
    q = np.tile(anymal3.q, (3, 1))
    with pytest.raises(robots.RobotError, match="q must have shape"):
        robots.check_motion(anymal3, [0, 1, 2], q[:, :-1])
    with pytest.raises(robots.RobotError, match="times"):
        robots.check_motion(anymal3, [0, 0, 1], q)
    with pytest.raises(robots.RobotError, match="qdd must have shape"):
        robots.check_motion(anymal3, [0, 1, 2], q, qd=np.zeros((3, 18)), qdd=np.zeros((2, 18)))


@pytest.mark.parametrize("argv, word", [
    (["--move", "wing"], "limb"), (["--move", "LF", "--qd", "inf"], "--qd"), (["--lift", "ZZ"], "lift")])
def test_cli_bad_input(argv, word, capsys):
    assert main(["analyse", "anymal", "--friction", "polyhedral", "--no-pictures", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("stancelab: error:") and word in err and "\n" not in err


def test_cli_robust_verdict(capsys):
    assert main(["analyse", "anymal", "--move", "LF", "--lift", "LF", "--qdd", "10", "--qd", "1",
                 "--friction", "polyhedral", "--no-pictures", "--json"]) == 0
    import json

    d = json.loads(capsys.readouterr().out)["robust"]
    body = robots.lump("anymal", lift=["LF"])
    r = robots.analyse(body, friction="polyhedral",
                       disturbance=robots.limb_disturbance(body, limb="LF", qdd=10.0, qd=1.0))
    assert d["inside"] == r.robust_inside and d["disturbance_scale"] == pytest.approx(r.disturbance_scale)
    assert d["max_height"] == pytest.approx(r.max_robust_height[1])
