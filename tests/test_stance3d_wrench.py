"""General external wrenches in 3D: the section frame across the force, the oracle at world
points, torques that shift the region, rotating stance and wrench together, and the oracle's
balancing forces themselves."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import nnls
from strategies3d import (
    PROJECTION_TOL,
    Q_MAX,
    any_stances,
    assert_same_region,
    assert_well_formed,
    friction_models,
    inside_points,
    outside_points,
    rotation,
    wrenches3,
)

import stance3d as s3
from stance3d import oracle

# components on a 1e-3 grid: a force 1e-8 rad off a plane of the contacts is a tolerance-level
# degeneracy (see strategies3d.SNAP_DEG), tested on its own in test_stance3d_regressions
unit_vectors = st.tuples(*[st.integers(-1000, 1000)] * 3).filter(
    lambda v: np.linalg.norm(v) > 100).map(lambda v: np.array(v, dtype=float) / np.linalg.norm(v))


def world_points(R, pts, rng):
    """Section points ``(n, 2)`` as world points at random heights along the section's axis."""
    return R.to_world(pts) + rng.uniform(-2.0, 2.0, size=(len(pts), 1)) * R.frame[2]


# ------------------------------------------------------------------ the frame


@settings(max_examples=100)
@given(unit_vectors, st.floats(1e-3, 1e3))
def test_section_frame_is_orthonormal_right_handed_and_across_the_force(direction, mag):
    f = mag * direction
    F = s3.section_frame(f)
    assert np.allclose(F @ F.T, np.eye(3), rtol=0, atol=1e-12)
    assert np.linalg.det(F) > 0  # (u1, u2, a) right-handed: u2 = a x u1
    assert np.allclose(F[2], -f / np.linalg.norm(f), rtol=0, atol=1e-15)
    pos = [[0.0, 0.0, 0.0], [0.3, 0.0, 0.1], [0.0, 0.4, -0.1]]
    stance = s3.Stance.from_arrays(pos, -np.tile(direction, (3, 1)), 0.5)
    R = s3.cross_section(stance, wrench=s3.Wrench3(force=f))
    assert np.array_equal(R.frame, F)
    # to_world / from_world: a section point at any height along the axis maps back to itself
    p = np.array([[0.3, -0.2], [1.5, 2.0]])
    for h in (0.0, -3.0, 7.5):
        w = R.to_world(p, height=h)
        assert np.allclose(w @ F[2], h, atol=1e-12)
        assert np.allclose(R.from_world(w), p, rtol=0, atol=1e-12)


def test_gravity_frame_is_the_world_frame():
    stance = s3.Stance.from_arrays([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0], [0.0, 0.4, 0.0]], [[0, 0, 1]] * 3, 0.5)
    for w in (None, s3.Wrench3(), s3.Wrench3.gravity(), s3.Wrench3(force=(0.0, 0.0, -500.0))):
        R = s3.cross_section(stance, wrench=w)
        assert np.array_equal(R.frame, np.eye(3))
        assert np.array_equal(R.to_world([[0.1, 0.2]], height=1.0), [[0.1, 0.2, 1.0]])


# ------------------------------------------------------------------ the oracle, methods


@settings(max_examples=80)
@given(any_stances, wrenches3(), friction_models, st.integers(0, 2**32 - 1))
def test_general_wrench_contains_agrees_with_the_oracle(stance, w, model, seed):
    edges, cone = model
    R = s3.cross_section(stance, edges=edges, cone=cone, wrench=w)
    assert_well_formed(R)
    assert np.allclose(R.frame[2], -w.force / np.linalg.norm(w.force), rtol=0, atol=1e-15)
    rng = np.random.default_rng(seed)
    inside = inside_points(R, rng) if not R.is_empty else np.zeros((0, 2))
    if len(inside):
        assert np.all(R.contains(inside))
        assert np.all(oracle.is_feasible(stance, world_points(R, inside, rng), w, edges, cone)), (R, inside)
    outside = outside_points(R, rng)
    assume(len(outside))
    assert not np.any(R.contains(outside))
    assert not np.any(oracle.is_feasible(stance, world_points(R, outside, rng), w, edges, cone)), (R, outside)


@settings(max_examples=40)
@given(any_stances, wrenches3(), friction_models)
def test_general_wrench_methods_agree(stance, w, model):
    edges, cone = model
    ref = s3.cross_section(stance, edges=edges, cone=cone, wrench=w)
    for m in ("vertex-enumeration", "projection"):
        R = s3.cross_section(stance, edges=edges, cone=cone, wrench=w, method=m,
                             tol=PROJECTION_TOL if m == "projection" else None)
        assert_well_formed(R, m)
        assert np.array_equal(R.frame, ref.frame)
        assert_same_region(ref, R, m)


# ------------------------------------------------------------------ invariances


@settings(max_examples=50)
@given(any_stances, friction_models, st.floats(0.1, 1000.0), st.floats(-Q_MAX, Q_MAX),
       st.floats(-Q_MAX, Q_MAX))
def test_a_horizontal_torque_under_gravity_shifts_the_region(stance, model, m, qx, qy):
    """Gravity f = (0, 0, -m), torque tau = m (qx, qy, 0) about the CoM: moment balance
    M + c x f + tau = 0 with c x f = m (-c_y, c_x, 0) gives c_x = -(M_y + tau_y) / m and
    c_y = (M_x + tau_x) / m (the z row does not involve c or tau): the gravity region shifted
    by (-qy, qx)."""
    edges, cone = model
    base = s3.cross_section(stance, edges=edges, cone=cone)
    w = s3.Wrench3(force=(0.0, 0.0, -m), torque=(m * qx, m * qy, 0.0))
    moved = s3.cross_section(stance, edges=edges, cone=cone, wrench=w)
    assert_same_region(base.translated((-qy, qx)), moved, f"torque {(qx, qy)}")


@settings(max_examples=40)
@given(any_stances, wrenches3(), friction_models, st.floats(1e-3, 1e3))
def test_only_the_ratios_of_the_wrench_matter(stance, w, model, c):
    edges, cone = model
    a = s3.cross_section(stance, edges=edges, cone=cone, wrench=w)
    b = s3.cross_section(stance, edges=edges, cone=cone, wrench=s3.Wrench3(c * w.force, c * w.torque))
    assert np.allclose(a.frame, b.frame, rtol=0, atol=1e-15)  # the direction, normalised
    assert_same_region(a, b, f"scaled by {c}")


@settings(max_examples=50)
@given(any_stances, wrenches3(), friction_models, unit_vectors, st.floats(-math.pi, math.pi))
def test_rotating_stance_and_wrench_together_rotates_the_region(stance, w, model, axis, angle):
    """Any rotation Q of the whole scene (cones frozen so they turn along): the CoM set is Q
    times the old one, so in section coordinates the region is mapped by the 2x2 matrix
    frame' Q frame^T, which must itself be orthogonal (both frames are across the force)."""
    edges, cone = model
    Q = rotation(axis, angle)
    frozen = stance.with_generators(edges, cone)
    a = s3.cross_section(frozen, wrench=w)
    b = s3.cross_section(frozen.transformed(Q), wrench=s3.Wrench3(Q @ w.force, Q @ w.torque))
    M = b.frame[:2] @ Q @ a.frame[:2].T
    assert np.allclose(M @ M.T, np.eye(2), rtol=0, atol=1e-12)
    assert_same_region(a.transformed(M), b, f"rotated about {axis} by {angle}")


# ------------------------------------------------------------------ the oracle's forces


@settings(max_examples=50)
@given(any_stances, st.one_of(st.none(), wrenches3()), friction_models, st.integers(0, 2**32 - 1))
def test_balancing_forces_are_in_the_cones_and_balance(stance, w, model, seed):
    edges, cone = model
    R = s3.cross_section(stance, edges=edges, cone=cone, wrench=w)
    assume(not R.is_empty)
    rng = np.random.default_rng(seed)
    pts = inside_points(R, rng, n=2)
    pts = pts if len(pts) else (R.vertices[:1] if len(R.vertices) else R.anchors[:1])
    com = world_points(R, pts[:1], rng)[0]
    F = oracle.balancing_forces(stance, com, w, edges, cone)
    assert F is not None and F.shape == (len(stance), 3) and np.all(np.isfinite(F))
    wr = w if w is not None else s3.Wrench3()
    mag = float(np.linalg.norm(wr.force))
    # HiGHS solves to 1e-10 on equations normalised by |f|; 1e-7 |f| leaves margin for the
    # conditioning of lever arms up to a few metres
    scale = mag * max(1.0, float(np.abs(F).max()) / mag)
    assert np.allclose(F.sum(axis=0), -wr.force, rtol=0, atol=1e-7 * scale)
    lever = max(1.0, float(np.abs(stance.positions - com).max()))
    moment = np.cross(stance.positions - com, F).sum(axis=0)
    assert np.allclose(moment, -wr.torque, rtol=0, atol=1e-7 * scale * lever)
    # each force a non-negative combination of its own contact's generators
    g, owner = stance.generators(edges, cone)
    for i in range(len(stance)):
        _, res = nnls(g[owner == i].T, F[i])
        assert res <= 1e-7 * scale, (i, F[i], res)
