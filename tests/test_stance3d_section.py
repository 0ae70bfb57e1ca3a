"""3D cross-sections with polyhedral cones: three methods agree, the oracle, nesting of the cone
models, invariances and monotonicity, and the batch entry point.

The shadow-vertex simplex, the double description (vertex enumeration) and Bretl & Lall's
iterative projection are independent computations of the same polygon; the oracle
(``stance3d.oracle.is_feasible``) solves the equilibrium LP itself at a fixed centre of mass.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from strategies3d import (
    CONES,
    EDGES,
    PROJECTION_TOL,
    any_stances,
    assert_contains,
    assert_same_region,
    assert_well_formed,
    contacts3d,
    few_contact_stances,
    friction_models,
    inside_points,
    outside_points,
    scale_of,
    stances3d,
    upright_stances,
    vertical_in_cone,
)

import stance3d as s3
from stance3d import oracle


def oracle_feasible(stance, R, points, edges, cone, rng, wrench=None) -> np.ndarray:
    """The oracle's verdict at section points ``(n, 2)`` of ``R``, placed at random heights
    along the section's axis (the region is a cylinder: the height must not matter)."""
    world = R.to_world(points) + rng.uniform(-2.0, 2.0, size=(len(points), 1)) * R.frame[2]
    return np.asarray(oracle.is_feasible(stance, world, wrench=wrench, edges=edges, cone=cone), dtype=bool)


# ------------------------------------------------------------------ three methods agree


@settings(max_examples=100)
@given(any_stances, friction_models)
def test_shadow_vertex_enumeration_and_projection_agree(stance, model):
    edges, cone = model
    shadow = s3.cross_section(stance, edges=edges, cone=cone)
    assert isinstance(shadow, s3.CrossSection)
    assert (shadow.method, shadow.edges, shadow.cone) == ("shadow", edges, cone)
    assert_well_formed(shadow, "shadow")
    assert shadow.status in ("empty", "point", "segment", "polygon", "unbounded")
    assert math.isfinite(shadow.certificate) and shadow.certificate <= 1e-9 * scale_of(shadow)
    enum = s3.cross_section(stance, edges=edges, cone=cone, method="vertex-enumeration")
    proj = s3.cross_section(stance, edges=edges, cone=cone, method="projection", tol=PROJECTION_TOL)
    for R, name in ((enum, "vertex-enumeration"), (proj, "projection")):
        assert R.method == name
        assert_well_formed(R, name)
        assert_same_region(shadow, R, name)
        assert np.array_equal(R.frame, shadow.frame)
    assert proj.certificate <= PROJECTION_TOL * scale_of(proj)
    # the two exact methods agree on the kind of set too (a polygon thinner than rounding may be
    # a segment to one of them: dimension is decided with a rank tolerance)
    assert enum.status == shadow.status or {enum.status, shadow.status} <= {"segment", "polygon"}


# ------------------------------------------------------------------ the oracle


@settings(max_examples=100)
@given(any_stances, friction_models, st.integers(0, 2**32 - 1))
def test_contains_agrees_with_the_oracle(stance, model, seed):
    edges, cone = model
    R = s3.cross_section(stance, edges=edges, cone=cone)
    rng = np.random.default_rng(seed)
    inside = inside_points(R, rng) if not R.is_empty else np.zeros((0, 2))
    if len(inside):
        assert np.all(R.contains(inside))
        assert np.all(oracle_feasible(stance, R, inside, edges, cone, rng)), (R, inside)
    # vertices are feasible to rounding: exactly balanced, far inside HiGHS' tolerance
    v = R.vertices[np.abs(R.vertices).max(axis=1, initial=0.0) < 1e3] if not R.is_empty else R.vertices
    if len(v):
        assert np.all(oracle_feasible(stance, R, v, edges, cone, rng)), (R, v)
    outside = outside_points(R, rng)
    assume(len(outside))
    assert not np.any(R.contains(outside))
    assert not np.any(oracle_feasible(stance, R, outside, edges, cone, rng)), (R, outside)


# ------------------------------------------------------------------ cone models nest


def regions_by_model(stance):
    return {(e, c): s3.cross_section(stance, edges=e, cone=c) for e in EDGES for c in CONES}


@settings(max_examples=50)
@given(any_stances)
def test_inscribed_and_circumscribed_cones_nest_under_refinement(stance):
    """inscribed(4) ⊆ inscribed(8) ⊆ inscribed(16) ⊆ exact ⊆ circumscribed(16) ⊆ (8) ⊆ (4)."""
    R = regions_by_model(stance)
    chain = [(4, "inscribed"), (8, "inscribed"), (16, "inscribed"),
             (16, "circumscribed"), (8, "circumscribed"), (4, "circumscribed")]
    for i, small in enumerate(chain):
        for big in chain[i + 1:]:
            assert_contains(R[big], R[small], f"{small} in {big}")
    for n in EDGES:
        assert R[(n, "circumscribed")].area >= R[(n, "inscribed")].area - 1e-12


@settings(max_examples=40)
@given(any_stances, friction_models, friction_models)
def test_explicit_generators_equal_to_the_polyhedral_ones_give_the_same_region(stance, model, other):
    edges, cone = model
    R = s3.cross_section(stance, edges=edges, cone=cone)
    frozen = stance.with_generators(edges, cone)
    assert all(g is not None and len(g) == edges for g in frozen.explicit)
    # explicit generators win over edges and cone
    E = s3.cross_section(frozen, edges=other[0], cone=other[1])
    assert_same_region(R, E, "explicit")
    assert E.status == R.status


# ------------------------------------------------------------------ invariances


@settings(max_examples=50)
@given(any_stances, friction_models,
       st.tuples(st.floats(-5, 5), st.floats(-5, 5), st.floats(-5, 5)))
def test_translating_the_stance_translates_the_region(stance, model, t):
    edges, cone = model
    a = s3.cross_section(stance, edges=edges, cone=cone)
    b = s3.cross_section(stance.transformed(None, t), edges=edges, cone=cone)
    assert_same_region(a.translated(np.array(t[:2])), b, f"translated by {t}")


@settings(max_examples=50)
@given(any_stances, friction_models, st.floats(-math.pi, math.pi))
def test_rotating_the_stance_about_the_vertical_rotates_the_region(stance, model, angle):
    edges, cone = model
    frozen = stance.with_generators(edges, cone)  # the cones turn with the contacts
    Rz = s3.rotation_z(angle)
    a = s3.cross_section(frozen)
    b = s3.cross_section(frozen.transformed(Rz))
    assert_same_region(a.transformed(Rz[:2, :2]), b, f"rotated by {angle}")


@settings(max_examples=40)
@given(any_stances, friction_models, st.lists(st.floats(1e-3, 1e3), min_size=1, max_size=3))
def test_the_mass_does_not_matter(stance, model, masses):
    edges, cone = model
    ref = s3.cross_section(stance, edges=edges, cone=cone)
    for m in masses:
        R = s3.cross_section(stance, edges=edges, cone=cone, wrench=s3.Wrench3(force=(0.0, 0.0, -9.81 * m)))
        assert np.allclose(R.frame, np.eye(3), atol=0.0)  # gravity: section coordinates are (x, y)
        assert_same_region(ref, R, f"mass {m}")


@settings(max_examples=50)
@given(stances3d(min_k=1, max_k=7), friction_models, contacts3d(), st.data())
def test_adding_a_contact_never_shrinks_the_region(stance, model, extra, data):
    edges, cone = model
    contacts = list(stance)
    contacts.insert(data.draw(st.integers(0, len(contacts))), extra)
    small = s3.cross_section(stance, edges=edges, cone=cone)
    big = s3.cross_section(s3.Stance(contacts), edges=edges, cone=cone)
    assert_contains(big, small, "added a contact")


@settings(max_examples=50)
@given(any_stances, friction_models,
       st.lists(st.one_of(st.just(0.0), st.floats(0.05, 1.0)), min_size=8, max_size=8))
def test_more_friction_never_shrinks_the_region(stance, model, extra):
    edges, cone = model
    mu = stance.mu + np.array(extra[:len(stance)])
    richer = s3.Stance.from_arrays(stance.positions, stance.normals, mu)
    small = s3.cross_section(stance, edges=edges, cone=cone)
    big = s3.cross_section(richer, edges=edges, cone=cone)
    assert_contains(big, small, "more friction")


@settings(max_examples=40)
@given(upright_stances(), friction_models)
def test_cones_containing_the_vertical_contain_the_support_polygon(stance, model):
    """Paper, Prop. 6.1 remark: when every cone contains e_z, vertical forces alone balance the
    weight anywhere over the hull of the contacts, so the region contains the support polygon."""
    edges, cone = model
    assume(np.all(vertical_in_cone(stance, edges, cone) > 1e-9))
    R = s3.cross_section(stance, edges=edges, cone=cone)
    assert_contains(R, s3.support_polygon(stance), "support polygon")


@settings(max_examples=60)
@given(stances3d(min_k=1, max_k=8, tilt_max=45.0, mu_max=0.8), friction_models)
def test_upward_cones_give_a_bounded_region(stance, model):
    """A recession direction of the region needs contact forces summing to zero; when every cone
    edge points up (f_z > 0) there are none, so the region is bounded or empty. (Cones that
    merely share a horizontal direction do not make it unbounded: squeezing needs opposite
    directions, see test_stance3d_special.test_squeezing_between_walls...)"""
    edges, cone = model
    g = s3.cone_edges(stance.normals, stance.mu, edges, cone)
    assume(np.all(g[:, :, 2] > 1e-6))
    for method in ("shadow", "vertex-enumeration"):
        R = s3.cross_section(stance, edges=edges, cone=cone, method=method)
        assert R.is_bounded and len(R.rays) == 0, (method, R)
        assert R.area < math.inf


# ------------------------------------------------------------------ batch


@st.composite
def mixed_lists(draw):
    """A list of stances of different sizes, some with explicit generators, some repeated."""
    out = []
    for _ in range(draw(st.integers(1, 7))):
        s = draw(st.one_of(stances3d(), few_contact_stances))
        if draw(st.integers(0, 3)) == 0:
            s = s.with_generators(draw(st.sampled_from(EDGES)), draw(st.sampled_from(CONES)))
        out.append(s)
    if draw(st.booleans()):
        out.append(out[0])
    return out


@settings(max_examples=40)
@given(mixed_lists(), friction_models)
def test_batch_equals_one_by_one(stances, model):
    edges, cone = model
    batch = s3.cross_sections(stances, edges=edges, cone=cone)
    assert isinstance(batch, list) and len(batch) == len(stances)
    for i, (s, R) in enumerate(zip(stances, batch, strict=True)):
        one = s3.cross_section(s, edges=edges, cone=cone)
        assert isinstance(R, s3.CrossSection)
        assert (R.method, R.edges, R.cone, R.status) == (one.method, one.edges, one.cone, one.status), i
        for name in ("vertices", "rays", "normals", "offsets", "anchors", "frame"):
            assert np.array_equal(getattr(R, name), getattr(one, name)), (i, name)
        assert R.is_empty == one.is_empty
    assert s3.cross_sections([]) == []


def _batch_mix():
    """Stances of 3, 4 and 5 contacts: polyhedral cones, explicit generators of two counts, a
    mix of both, one far from the origin (solved alone, scaled), with and without force limits
    (one with an unbounded row, one tight enough to empty the section)."""
    rng = np.random.default_rng(7)
    out = []
    for q in range(14):
        k = (3, 4, 4, 5)[q % 4] if q != 13 else 5
        pos = np.column_stack([rng.uniform(-0.5, 0.5, (k, 2)), rng.uniform(-0.05, 0.05, k)])
        nor = np.column_stack([rng.uniform(-0.2, 0.2, (k, 2)), np.ones(k)])
        mu = rng.uniform(0.4, 0.9)
        gens = None
        if q % 3 == 1:
            gens = list(s3.Stance.from_arrays(pos, nor, mu).with_generators(4 + 2 * (q % 2)).explicit)
        elif q % 3 == 2 and k == 4:
            n6 = s3.Stance.from_arrays(pos, nor, mu).with_generators(6).explicit
            gens = [n6[0], None, n6[2], None]  # explicit and polyhedral contacts in one stance
        if q == 12:
            pos = pos * 100.0 + 500.0  # extraordinary: centred and scaled by the single path
        out.append(s3.Stance.from_arrays(pos, nor, mu, gens))
    limits = []
    for q, stn in enumerate(out):
        if q % 5 == 4:
            limits.append(None)
        elif q == 7:
            limits.append(s3.ForceLimits.normal(stn, 0.01))  # far below the weight: empty
        else:
            fmax = np.full(len(stn), 0.5)
            fmax[0] = np.inf if q % 2 else 0.6  # an unbounded row is dropped from the lifted problem
            limits.append(s3.ForceLimits.normal(stn, fmax))
    return out, limits


def _assert_same_section(R, one, i):
    assert (R.method, R.edges, R.cone, R.status) == (one.method, one.edges, one.cone, one.status), i
    for name in ("vertices", "rays", "normals", "offsets", "anchors", "frame"):
        a, b = getattr(R, name), getattr(one, name)
        assert a.shape == b.shape and np.allclose(a, b, rtol=0, atol=1e-12), (i, name)
    assert dict(R.stats) == dict(one.stats), i


def test_batch_with_limits_and_explicit_generators_equals_one_by_one(monkeypatch):
    """The compiled batch with force limits and with explicit generators (grouped by stance
    size, generator counts and limit rows) gives each stance's single-call section to 1e-12,
    its stats, the empty reason a limit gives and the scaled path of a far stance included;
    the limited and the explicit problems really go to the kernel several at a time."""
    import stance3d.polyhedral.pipeline as pipeline

    real, sizes = pipeline._sections, []

    def spy(pos, nor, mu, gens, edges, scale, phase, force, tau, G, h, fnorm):
        sizes.append((len(pos), G.shape[1], gens.shape[1]))  # stances, limit rows, explicit generators
        return real(pos, nor, mu, gens, edges, scale, phase, force, tau, G, h, fnorm)

    monkeypatch.setattr(pipeline, "_sections", spy)
    stances, limits = _batch_mix()
    for edges in (4, 8):
        sizes.clear()
        batch = s3.cross_sections(stances, edges=edges, force_limits=limits)
        assert any(S > 1 and rows > 0 for S, rows, _ in sizes)  # limited problems batched
        sizes.clear()
        plain = s3.cross_sections(stances, edges=edges)
        assert any(S > 1 and m == 5 * 6 for S, _, m in sizes)  # two 5-contact stances, 6 explicit each
        assert len(batch) == len(plain) == len(stances)
        for i, (stn, lim) in enumerate(zip(stances, limits, strict=True)):
            _assert_same_section(batch[i], s3.cross_section(stn, edges=edges, force_limits=lim), i)
            _assert_same_section(plain[i], s3.cross_section(stn, edges=edges), i)
        assert batch[7].is_empty and "contact" in batch[7].stats["empty_reason"]
        assert sum(bool(not R.is_empty and R.stats.get("force_limits")) for R in batch) >= 8
        assert any(R.area < P.area - 1e-6 for R, P in zip(batch, plain, strict=True) if not R.is_empty)


def test_batch_recomputes_a_failed_certificate_alone(monkeypatch):
    """A stance whose shadow certificate fails in the batch (forced here for every problem with
    its column count) is recomputed by the single path, whose fallback (iterative projection)
    it then reports, as a single call does; the others stay batched."""
    import stance3d.polyhedral.pipeline as pipeline
    import stance3d.polyhedral.section as section
    from stance3d.polyhedral.shadow import _failed

    real, real_batch = section.shadow, pipeline._sections
    calls = []

    def failing(A, b, L):
        return [_failed("forced by the test", r.pivots, np.inf) if A.shape[2] == 40 else r
                for r in real(A, b, L)]

    def failing_batch(pos, nor, mu, gens, edges, scale, phase, force, tau, G, h, fnorm):
        calls.append(len(pos))
        out = real_batch(pos, nor, mu, gens, edges, scale, phase, force, tau, G, h, fnorm)
        if pos.shape[1] * edges == 40 and gens.shape[1] == 0 and G.shape[1] == 0:
            out[0][:, 0] = 1  # the certificate "failed": the general path takes these stances
        return out

    monkeypatch.setattr(section, "shadow", failing)
    monkeypatch.setattr(pipeline, "_sections", failing_batch)
    stances, limits = _batch_mix()
    limits[3] = None  # 5 contacts, polyhedral cones
    five = [i for i, stn in enumerate(stances) if len(stn) == 5 and limits[i] is None
            and all(g is None for g in stn.explicit)]
    assert five  # a 5-contact stance with 8-edge cones and no limits: 40 columns, no other has
    batch = s3.cross_sections(stances, edges=8, force_limits=limits)
    assert max(calls) > 1  # some groups were solved as batches
    for i, (stn, lim) in enumerate(zip(stances, limits, strict=True)):
        one = s3.cross_section(stn, edges=8, force_limits=lim)
        _assert_same_section(batch[i], one, i)
        if i in five:
            assert batch[i].method == "projection"
            assert batch[i].stats["fallback_reason"] == "forced by the test"
        else:
            assert batch[i].method == "shadow"
