"""robots.lump and robots.analyse on every catalog robot, checked against Pinocchio computed
independently here (geometry placements, not frame placements; the CoM summed over the bodies'
inertias, not ``centerOfMass``)."""

import example_robot_data
import numpy as np
import pinocchio as pin
import pytest

import stance3d
from robots import NAMES, RobotError, analyse, lump
from robots.catalog import CATALOG, entry

# forward kinematics and the CoM are a few products of 4x4 matrices on metre-sized numbers:
# rounding is ~1e-15 m, so 1e-12 m is tight and still safe
FK_TOL = 1e-12
# regions from the exact LP geometry (shadow vertex) agree to rounding of the certified vertices
LP_TOL = 1e-9


@pytest.fixture(scope="module")
def flat_bodies():
    return {name: lump(name) for name in NAMES}


@pytest.fixture(scope="module")
def wrappers():
    return {name: example_robot_data.load(name) for name in NAMES}


def _expected_contacts(robot, name, q, normals):
    """Contact points from the collision geometry's world placements (oMg), independently of
    robots.catalog's frame-relative transforms."""
    model, cm = robot.model, robot.collision_model
    data, gdata = model.createData(), cm.createData()
    pin.forwardKinematics(model, data, q)
    pin.updateGeometryPlacements(model, data, cm, gdata)
    pin.updateFramePlacements(model, data)
    out, i = [], 0
    for frame in entry(name).feet:
        fid = model.getFrameId(frame)
        if entry(name).foot == "sole":
            joint = model.frames[fid].parentJoint
            gid = next(g for g, o in enumerate(cm.geometryObjects) if o.parentJoint == joint
                       and hasattr(o.geometry, "vertices"))
            oMg = gdata.oMg[gid]
            v = np.asarray(cm.geometryObjects[gid].geometry.vertices()) @ oMg.rotation.T + oMg.translation
            oMf = data.oMf[fid]
            local = (v - oMf.translation) @ oMf.rotation  # in the sole frame
            bottom = local[local[:, 2] <= local[:, 2].min() + 1e-3]
            lo, hi, z = bottom[:, :2].min(0), bottom[:, :2].max(0), bottom[:, 2].min()
            corners = np.array([[lo[0], lo[1], z], [hi[0], lo[1], z], [hi[0], hi[1], z], [lo[0], hi[1], z]])
            out.append(corners @ oMf.rotation.T + oMf.translation)
            i += 4
            continue
        objs = [(g, o) for g, o in enumerate(cm.geometryObjects) if o.parentFrame == fid]
        spheres = [(g, o) for g, o in objs if type(o.geometry).__name__ == "Sphere"]
        if spheres:
            for g, o in spheres:
                out.append(gdata.oMg[g].translation - o.geometry.radius * normals[i])
                i += 1
        else:
            v = np.vstack([np.asarray(o.geometry.vertices()) @ gdata.oMg[g].rotation.T
                           + gdata.oMg[g].translation for g, o in objs])
            out.append(v[np.argmin(v @ normals[i])])
            i += 1
    return np.vstack(out)


def _com_by_bodies(model, q):
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    m = np.array([model.inertias[j].mass for j in range(model.njoints)])
    c = np.array([data.oMi[j].act(model.inertias[j].lever) for j in range(model.njoints)])
    return (m[:, None] * c).sum(0) / m.sum(), m.sum()


@pytest.mark.parametrize("name", NAMES)
def test_contacts_com_and_mass_equal_pinocchio(name, flat_bodies, wrappers):
    body, robot = flat_bodies[name], wrappers[name]
    expected = _expected_contacts(robot, name, body.q, body.stance.normals)
    # the contacts are the terrain points under the kinematic foot points, the gaps their heights
    np.testing.assert_allclose(body.stance.positions[:, :2], expected[:, :2], atol=FK_TOL, rtol=0)
    np.testing.assert_allclose(body.stance.positions[:, 2] + body.gaps, expected[:, 2], atol=FK_TOL, rtol=0)
    np.testing.assert_allclose(body.stance.positions[:, 2], 0.0, atol=FK_TOL)  # on the flat ground
    com, mass = _com_by_bodies(robot.model, body.q)
    np.testing.assert_allclose(body.com, com, atol=FK_TOL, rtol=0)
    assert body.mass == pytest.approx(mass, rel=1e-14)
    assert len(body.contact_frames) == len(body.stance) == len(body.contact_names) == len(body.gaps)
    assert set(body.contact_frames) == set(entry(name).feet)


@pytest.mark.parametrize("name", NAMES)
def test_flat_ground_placement(name, flat_bodies, wrappers):
    body = flat_bodies[name]
    # placed and settled: every contact on z = 0
    assert np.max(np.abs(body.gaps)) < 1e-9, body.gaps
    np.testing.assert_array_equal(body.stance.normals, np.tile([0.0, 0.0, 1.0], (len(body.stance), 1)))
    e = entry(name)
    if e.reference is not None:  # the reference configuration, its legs settled by < 0.01 rad
        ref = dict((r.key(), np.array(r.data())) for r in wrappers[name].model.referenceConfigurations)
        np.testing.assert_allclose(body.q[7:], ref[e.reference][7:], atol=1e-2)
        assert body.configuration == e.reference


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("friction", ["polyhedral", "exact"])
def test_flat_ground_region_is_support_polygon_and_holds_the_com(name, friction, flat_bodies):
    body = flat_bodies[name]
    rep = analyse(body, friction=friction)
    sp = stance3d.support_polygon(body.stance)
    assert rep.inside is True and rep.margin > 0
    if friction == "exact":
        bound = rep.region.hausdorff_bound
        assert rep.region.converged
        assert rep.region.inner.hausdorff(sp) <= bound + LP_TOL
        assert rep.region.outer.hausdorff(sp) <= bound + LP_TOL
        lo, hi = rep.margin_bounds
        assert lo <= stance3d.polygon_margin(sp, body.com[:2]) + LP_TOL <= hi + 2 * LP_TOL
    else:
        assert rep.region.hausdorff(sp) <= LP_TOL
        assert rep.margin == pytest.approx(stance3d.polygon_margin(sp, body.com[:2]), abs=LP_TOL)
        assert rep.area_ratio == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("name", ["solo12", "anymal", "talos", "g1"])
@pytest.mark.parametrize("friction", ["polyhedral", "exact"])
def test_slope_steeper_than_friction_angle_is_empty(name, friction):
    mu = 0.5  # friction angle 26.6 degrees
    body = lump(name, terrain="slope:30", mu=mu)
    rep = analyse(body, friction=friction)
    assert rep.status == "empty" and rep.is_empty
    assert rep.inside is False and rep.margin == -np.inf
    assert "empty" in rep.summary and "friction angle" in rep.summary
    assert "empty" in rep.table()


def test_slope_placement_is_a_rigid_motion_of_the_flat_one(flat_bodies):
    flat = flat_bodies["anymal"]
    body = lump("anymal", terrain="slope:20:30")
    n = np.array([-np.sin(np.radians(20)) * np.cos(np.radians(30)),
                  -np.sin(np.radians(20)) * np.sin(np.radians(30)), np.cos(np.radians(20))])
    np.testing.assert_allclose(body.stance.normals, np.tile(n, (4, 1)), atol=1e-12)
    # every foot rests on the slope (the standing pose's feet are coplanar to rounding)
    assert np.max(np.abs(body.gaps)) < 1e-9
    # distances between contacts and CoM are those of the flat placement
    P0 = np.vstack([flat.stance.positions, flat.com])
    P1 = np.vstack([body.stance.positions, body.com])
    d0 = np.linalg.norm(P0[:, None] - P0[None], axis=2)
    d1 = np.linalg.norm(P1[:, None] - P1[None], axis=2)
    np.testing.assert_allclose(d1, d0, atol=1e-9)


@pytest.mark.parametrize("name", ["talos", "g1"])
@pytest.mark.parametrize("terrain", ["flat", "slope:15:60"])
def test_humanoid_sole_corners_same_region_by_every_method(name, terrain):
    body = lump(name, terrain=terrain, mu=0.7)
    st = body.stance
    shadow = stance3d.cross_section(st, method="shadow")
    for method in ("vertex-enumeration", "projection"):
        other = stance3d.cross_section(st, method=method)
        assert other.hausdorff(shadow) <= LP_TOL, method
    inscribed = shadow
    circumscribed = stance3d.cross_section(st, cone="circumscribed")
    exact = stance3d.cross_section(st, friction="exact", tol=1e-8)
    assert exact.converged
    # inscribed ⊆ exact ⊆ circumscribed, through the certified bounds
    assert np.all(exact.contains(inscribed.vertices) >= 0)
    assert np.all(circumscribed.contains(exact.inner.vertices, tol=LP_TOL))
    if terrain == "flat":
        sp = stance3d.support_polygon(st)
        assert shadow.hausdorff(sp) <= LP_TOL
        assert exact.inner.hausdorff(sp) <= exact.hausdorff_bound + LP_TOL


def test_custom_model_with_frames_is_point_contacts():
    robot = example_robot_data.load("solo12")
    frames = ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")
    q = robot.q0.copy()
    body = lump(robot.model, q=q, contact_frames=frames)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    want = np.array([data.oMf[robot.model.getFrameId(f)].translation for f in frames])
    np.testing.assert_allclose(body.stance.positions[:, :2], want[:, :2], atol=FK_TOL)
    np.testing.assert_allclose(body.stance.positions[:, 2] + body.gaps, want[:, 2], atol=FK_TOL)
    assert body.placed is False and body.configuration == "given"
    # terrain None with a given q: flat ground under the lowest contact
    assert body.gaps.min() == pytest.approx(0.0, abs=FK_TOL)


def test_catalog_entries_cover_the_issue():
    assert set(NAMES) >= {"solo12", "anymal", "anymal_c", "hyq", "go1", "go2", "a1", "b1", "laikago",
                          "talos", "g1"}
    humanoids = [e for e in CATALOG if e.kind == "humanoid"]
    assert {e.name for e in humanoids} == {"talos", "g1"}


def test_humanoid_soles_have_four_corners_each(flat_bodies):
    for name in ("talos", "g1"):
        body = flat_bodies[name]
        assert len(body.stance) == 8
        for f in entry(name).feet:
            idx = [i for i, c in enumerate(body.contact_frames) if c == f]
            assert len(idx) == 4
            assert np.ptp(body.stance.positions[idx, 2]) < 1e-9  # a flat sole on flat ground


@pytest.mark.parametrize("kwargs, words", [
    (dict(robot="spot"), ["unknown robot", "solo12"]),
    (dict(robot="solo12", q=np.zeros(5)), ["q", "(19,)"]),
    (dict(robot="solo12", q=np.full(19, np.nan)), ["q", "finite"]),
    (dict(robot="solo12", q=np.r_[np.zeros(3), 0, 0, 0, 2.0, np.zeros(12)]), ["quaternion"]),
    (dict(robot="solo12", contact_frames=["FL_FOOT", "NOPE"]), ["NOPE"]),
    (dict(robot="solo12", mu=-1.0), ["mu"]),
    (dict(robot="solo12", mu=[0.5, 0.5]), ["mu", "4"]),
    (dict(robot="solo12", terrain="cliff:3"), ["cliff"]),
])
def test_bad_input_names_the_field(kwargs, words):
    robot = kwargs.pop("robot")
    with pytest.raises(RobotError if "terrain" not in kwargs else ValueError) as err:
        lump(robot, **kwargs)
    msg = str(err.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg


def test_model_not_in_catalog_needs_frames():
    robot = example_robot_data.load("solo12")
    with pytest.raises(RobotError, match="contact_frames"):
        lump(robot.model)
    with pytest.raises(RobotError, match="Pinocchio model"):
        lump(42)


@pytest.mark.parametrize("name, spec", [(n, s) for n in ("solo12", "anymal", "go2", "hyq")
                                         for s in ("stairs:0.05:0.3", "trough:20")]
                         + [("talos", "trough:20"), ("talos", "slope:10:45")])
def test_legs_settle_on_uneven_terrain(name, spec, wrappers):
    body = lump(name, terrain=spec)
    model = wrappers[name].model
    # every foot reaches the terrain (Gauss-Newton on the legs converges to rounding)
    assert np.max(np.abs(body.gaps)) < 1e-9, body.gaps
    assert np.all(body.q[7:] >= model.lowerPositionLimit[7:])
    assert np.all(body.q[7:] <= model.upperPositionLimit[7:])
    # and the contacts are still the robot's own kinematics at that configuration
    expected = _expected_contacts(wrappers[name], name, body.q, body.stance.normals)
    np.testing.assert_allclose(body.stance.positions, expected, atol=1e-9)
    com, _ = _com_by_bodies(model, body.q)
    np.testing.assert_allclose(body.com, com, atol=FK_TOL)
    # the terrain's normals under the feet
    under = body.terrain.normal(body.stance.positions[:, :2])
    np.testing.assert_allclose(body.stance.normals, under, atol=1e-12)


def test_stairs_put_the_feet_on_different_treads():
    body = lump("anymal", terrain="stairs:0.1:0.25")
    z = np.sort(body.stance.positions[:, 2])
    np.testing.assert_allclose(z, [-0.1, -0.1, 0.1, 0.1], atol=1e-9)


def test_a_foot_out_of_reach_keeps_its_gap(wrappers):
    # a 0.6 m step is beyond go2's legs: the front feet stay inside the step (negative gaps,
    # not touching), the hind ones still settle onto their tread
    body = lump("go2", terrain="stairs:0.6:0.3")
    model = wrappers["go2"].model
    front = [i for i, f in enumerate(body.contact_frames) if f.startswith("F")]
    hind = [i for i, f in enumerate(body.contact_frames) if f.startswith("R")]
    assert np.max(np.abs(body.gaps[hind])) < 1e-9
    assert np.all(body.gaps[front] < -0.05) and not np.any(body.touching[front])
    assert np.all(body.q[7:] >= model.lowerPositionLimit[7:])
    assert np.all(body.q[7:] <= model.upperPositionLimit[7:])
    text = analyse(body, friction="polyhedral").table()
    assert "not touching" in text and "analysed at the terrain point under them" in text


def test_humanoid_stays_upright_on_a_slope(flat_bodies):
    # a humanoid on a slope keeps its torso upright and turns its soles onto the slope with its
    # ankles (tilting it rigidly by 20 degrees would throw its CoM 0.3 m downhill)
    flat = flat_bodies["talos"]
    body = lump("talos", terrain="slope:20")
    np.testing.assert_allclose(body.q[3:7], flat.q[3:7], atol=1e-12)  # base orientation
    assert np.max(np.abs(body.gaps)) < 1e-9
    slope_normal = body.terrain.normal([0.0, 0.0])
    np.testing.assert_allclose(body.stance.normals, np.tile(slope_normal, (8, 1)), atol=1e-12)
    assert analyse(body, friction="exact").inside is True
    tilted = lump("talos", terrain="slope:20", tilt=True)
    assert analyse(tilted, friction="polyhedral").inside is False
