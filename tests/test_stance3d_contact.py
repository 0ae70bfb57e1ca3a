"""3D contacts, stances and their polyhedral friction cones: the documented tangent frame, edges
on (inscribed) or tangent to (circumscribed) the exact Coulomb cone, nesting under refinement,
explicit generators, rigid motions."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies3d import EDGES, angles, contacts3d, friction_models, mus3, rotation, stances3d, unit_normal

import stance3d as s3
from stance2d import ConvexPolygon

any_normals = st.tuples(angles(0.0, 180.0), angles(-180.0, 180.0)).map(lambda ta: unit_normal(*ta))


# ------------------------------------------------------------------ tangent frame


@settings(max_examples=200)
@given(st.lists(any_normals, min_size=1, max_size=6))
def test_tangent_frame_is_orthonormal_right_handed_and_as_documented(normals):
    n = np.array(normals)
    t1, t2 = s3.tangent_frame(n)
    assert t1.shape == t2.shape == n.shape
    for a, b, c in zip(t1, t2, n, strict=True):
        F = np.array([a, b, c])
        assert np.allclose(F @ F.T, np.eye(3), rtol=0, atol=1e-12)
        assert np.allclose(np.cross(c, a), b, rtol=0, atol=1e-15)  # t2 = n x t1
        # t1: the unit projection of e_x on the tangent plane, or of e_y within ~25 deg of e_x
        ref = np.array([1.0, 0.0, 0.0]) if abs(c[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        proj = ref - (ref @ c) * c
        assert np.allclose(a, proj / np.linalg.norm(proj), rtol=0, atol=1e-12)


def test_tangent_frame_of_the_vertical_is_the_world_frame():
    t1, t2 = s3.tangent_frame(np.array([[0.0, 0.0, 1.0]]))
    assert np.array_equal(t1, [[1.0, 0.0, 0.0]]) and np.array_equal(t2, [[0.0, 1.0, 0.0]])


# ------------------------------------------------------------------ cone edges


@settings(max_examples=150)
@given(st.lists(st.tuples(any_normals, st.floats(0.0, 2.0)), min_size=1, max_size=5), st.sampled_from(EDGES))
def test_inscribed_edges_lie_on_the_exact_cone_at_the_documented_angles(rows, N):
    n = np.array([r[0] for r in rows])
    mu = np.array([r[1] for r in rows])
    g = s3.cone_edges(n, mu, N, "inscribed")
    assert g.shape == (len(n), N, 3)
    t1, t2 = s3.tangent_frame(n)
    phi = 2 * np.pi * np.arange(N) / N
    for i in range(len(n)):
        normal_part = g[i] @ n[i]
        assert np.allclose(normal_part, 1.0, atol=1e-12)
        tangential = g[i] - normal_part[:, None] * n[i]
        # on the Coulomb cone: |f_t| = mu f.n
        assert np.allclose(np.linalg.norm(tangential, axis=1), mu[i] * normal_part, rtol=0, atol=1e-12)
        assert np.allclose(tangential @ t1[i], mu[i] * np.cos(phi), atol=1e-12)
        assert np.allclose(tangential @ t2[i], mu[i] * np.sin(phi), atol=1e-12)


@settings(max_examples=150)
@given(any_normals, st.floats(0.05, 2.0), st.sampled_from(EDGES))
def test_circumscribed_facets_touch_the_exact_cone(normal, mu, N):
    """Edges at mu / cos(pi/N), angles (2j + 1) pi / N: the midpoint of consecutive edges (the
    point of each facet nearest the axis) is at mu, on the inscribed edge between them."""
    n = normal[None]
    g = s3.cone_edges(n, np.array([mu]), N, "circumscribed")[0]
    inner = s3.cone_edges(n, np.array([mu]), N, "inscribed")[0]
    radial = g - normal
    assert np.allclose(np.linalg.norm(radial, axis=1), mu / math.cos(math.pi / N), rtol=1e-12)
    mid = 0.5 * (g + np.roll(g, -1, axis=0))  # facet j: between edges j and j+1
    assert np.allclose(mid, np.roll(inner, -1, axis=0), rtol=0, atol=1e-12)


@settings(max_examples=100)
@given(st.lists(st.tuples(any_normals, mus3()), min_size=1, max_size=4))
def test_refining_nests_the_cones(rows):
    """The edge angles of N are among those of 2N (inscribed: same edges; circumscribed: the
    facets of 2N touch the exact cone at a superset of points)."""
    n = np.array([r[0] for r in rows])
    mu = np.array([r[1] for r in rows])
    for N in (4, 8):
        coarse = s3.cone_edges(n, mu, N, "inscribed")
        fine = s3.cone_edges(n, mu, 2 * N, "inscribed")
        assert np.allclose(coarse, fine[:, ::2], rtol=0, atol=1e-12)
        # every circumscribed(2N) edge is inside circumscribed(N): in the tangent plane at unit
        # normal force, inside the polygon of the coarse edges
        t1, t2 = s3.tangent_frame(n)
        for i in range(len(n)):
            if mu[i] == 0:
                continue
            big = s3.cone_edges(n[i:i + 1], mu[i:i + 1], N, "circumscribed")[0] - n[i]
            small = s3.cone_edges(n[i:i + 1], mu[i:i + 1], 2 * N, "circumscribed")[0] - n[i]
            P = ConvexPolygon.from_points(np.stack([big @ t1[i], big @ t2[i]], axis=1))
            q = np.stack([small @ t1[i], small @ t2[i]], axis=1)
            assert np.all(P.contains(q, tol=1e-12 * max(1.0, mu[i])))


def test_frictionless_cone_is_the_normal():
    n = np.array([[0.0, 0.6, 0.8]])
    for cone in ("inscribed", "circumscribed"):
        g = s3.cone_edges(n, np.array([0.0]), 8, cone)
        assert np.array_equal(g[0], np.tile(n[0], (8, 1)))


# ------------------------------------------------------------------ contacts and stances


@given(contacts3d())
def test_contact_fields_are_validated_floats(c):
    assert c.position.shape == (3,) and c.normal.shape == (3,)
    assert c.position.dtype == c.normal.dtype == np.float64
    assert math.isclose(float(np.linalg.norm(c.normal)), 1.0, rel_tol=1e-15)
    assert isinstance(c.mu, float) and c.mu >= 0
    assert c.generators is None


def test_contact_normalises_normal_and_generators():
    c = s3.Contact((0, 0, 0), (0.0, 0.0, 5.0), 0.5, generators=[[0.0, 1.0, 1.0], [3.0, 0.0, 4.0]])
    assert np.array_equal(c.normal, [0.0, 0.0, 1.0])
    assert np.allclose(c.generators, [[0.0, 2 ** -0.5, 2 ** -0.5], [0.6, 0.0, 0.8]], rtol=0, atol=1e-15)
    assert not c.generators.flags.writeable


@settings(max_examples=50)
@given(stances3d(min_k=1, max_k=8))
def test_stance_round_trips_through_contacts_dicts_and_arrays(stance):
    k = len(stance)
    assert stance.positions.shape == (k, 3) and stance.normals.shape == (k, 3) and stance.mu.shape == (k,)
    assert not stance.positions.flags.writeable and not stance.mu.flags.writeable
    contacts = list(stance)
    assert len(contacts) == k and all(isinstance(c, s3.Contact) for c in contacts)
    for a, b in zip(contacts, (stance[i] for i in range(k)), strict=True):
        assert np.array_equal(a.position, b.position) and np.array_equal(a.normal, b.normal) and a.mu == b.mu
    rebuilt = [s3.Stance(contacts),
               s3.Stance([(c.position, c.normal, c.mu) for c in contacts]),
               s3.Stance([dict(position=c.position, normal=c.normal, mu=c.mu) for c in contacts]),
               s3.Stance.from_arrays(stance.positions, stance.normals, stance.mu)]
    for r in rebuilt:
        assert np.array_equal(r.positions, stance.positions)
        assert np.allclose(r.normals, stance.normals, rtol=0, atol=1e-15)
        assert np.array_equal(r.mu, stance.mu)
        assert r.explicit == (None,) * k


def test_from_arrays_broadcasts_a_scalar_mu():
    st3 = s3.Stance.from_arrays(np.zeros((3, 3)), np.tile([0.0, 0.0, 1.0], (3, 1)), 0.4)
    assert np.array_equal(st3.mu, [0.4, 0.4, 0.4])


@settings(max_examples=60)
@given(stances3d(min_k=1, max_k=5), friction_models, st.data())
def test_explicit_generators_win_per_contact(stance, model, data):
    edges, cone = model
    g_all, owner = stance.generators(edges, cone)
    assert g_all.shape == (len(stance) * edges, 3)
    assert np.array_equal(owner, np.repeat(np.arange(len(stance)), edges))
    polyhedral = s3.cone_edges(stance.normals, stance.mu, edges, cone)
    assert np.array_equal(g_all.reshape(len(stance), edges, 3), polyhedral)
    # give one contact its own generators: they replace its cone and only its cone
    i = data.draw(st.integers(0, len(stance) - 1))
    mine = np.array([[0.0, 0.0, 1.0], [0.2, 0.0, 1.0], [0.0, 0.3, 1.0]])
    gens = [None] * len(stance)
    gens[i] = mine
    mixed = s3.Stance.from_arrays(stance.positions, stance.normals, stance.mu, gens)
    g, own = mixed.generators(edges, cone)
    assert np.allclose(g[own == i], mine / np.linalg.norm(mine, axis=1, keepdims=True), rtol=0, atol=1e-15)
    for j in range(len(stance)):
        if j != i:
            assert np.array_equal(g[own == j], g_all[owner == j])
    # with_generators freezes the polyhedral cones (normalised), keeping explicit ones
    frozen = mixed.with_generators(edges, cone)
    fg, fown = frozen.generators(4, "circumscribed")  # ignored now: every contact is explicit
    assert np.array_equal(fown, own)
    assert np.allclose(fg, g / np.linalg.norm(g, axis=1, keepdims=True), rtol=0, atol=1e-15)


@settings(max_examples=60)
@given(stances3d(min_k=1, max_k=6), st.tuples(st.floats(-5, 5), st.floats(-5, 5), st.floats(-5, 5)),
       any_normals, st.floats(-math.pi, math.pi), friction_models)
def test_transformed_moves_points_normals_and_explicit_generators(stance, t, axis, angle, model):
    edges, cone = model
    R = rotation(np.array(axis), angle)
    moved = stance.transformed(R, t)
    assert np.allclose(moved.positions, stance.positions @ R.T + np.array(t), rtol=0, atol=1e-12)
    assert np.allclose(moved.normals, stance.normals @ R.T, rtol=0, atol=1e-12)
    assert np.array_equal(moved.mu, stance.mu)
    # polyhedral cones are rebuilt in the new tangent frame ...
    g, _ = moved.generators(edges, cone)
    assert np.allclose(g.reshape(len(stance), edges, 3), s3.cone_edges(moved.normals, moved.mu, edges, cone),
                       rtol=0, atol=1e-15)
    # ... explicit ones turn with the stance
    frozen = stance.with_generators(edges, cone)
    fg, _ = frozen.generators()
    mg, _ = frozen.transformed(R, t).generators()
    assert np.allclose(mg, fg @ R.T, rtol=0, atol=1e-12)


@given(st.floats(-10, 10))
def test_rotation_z(angle):
    Rz = s3.rotation_z(angle)
    assert np.allclose(Rz @ Rz.T, np.eye(3), rtol=0, atol=1e-15) and math.isclose(np.linalg.det(Rz), 1.0)
    assert np.allclose(Rz @ [1.0, 0.0, 0.0], [math.cos(angle), math.sin(angle), 0.0], rtol=0, atol=1e-15)
    assert np.array_equal(Rz[2], [0.0, 0.0, 1.0])


def test_from_arrays_checks_all_contacts_at_once_to_the_same_bits():
    """:meth:`Stance.from_arrays` checks and normalises every contact in one vectorised pass:
    the same arrays, bit for bit, as building each :class:`Contact` (normals and generators of
    any scale, generators of unequal counts, ``None`` among them), read-only, and on bad input
    the per-contact error that names the contact and field."""
    import pytest

    from stance2d.errors import StanceError

    rng = np.random.default_rng(5)
    for trial in range(60):
        k = int(rng.integers(1, 7))
        pos = rng.standard_normal((k, 3)) * 10.0 ** rng.uniform(-3, 3)
        nor = rng.standard_normal((k, 3)) * 10.0 ** rng.uniform(-6, 6)
        nor[:, 2] = np.abs(nor[:, 2]) + 0.5 * np.abs(nor).max()
        mu = rng.uniform(0.0, 2.0, k)
        gens = None
        if trial % 2:
            m = [int(rng.integers(1, 5)) for _ in range(k)] if trial % 4 == 1 else [3] * k
            gens = [None if rng.random() < 0.2 else
                    (nor[i] / np.linalg.norm(nor[i]) + 0.2 * rng.standard_normal((m[i], 3)))
                    * 10.0 ** rng.uniform(-3, 3) for i in range(k)]
        fast = s3.Stance.from_arrays(pos, nor, mu, gens)
        slow = s3.Stance([s3.Contact(p, n, u, None if gens is None else gens[i], name=f"contact {i}")
                          for i, (p, n, u) in enumerate(zip(pos, nor, mu, strict=True))])
        for name in ("positions", "normals", "mu"):
            a, b = getattr(fast, name), getattr(slow, name)
            assert a.tobytes() == b.tobytes() and not a.flags.writeable, (trial, name)
        for a, b in zip(fast.explicit, slow.explicit, strict=True):
            assert (a is None) == (b is None)
            assert a is None or (a.tobytes() == b.tobytes() and not a.flags.writeable)
        assert fast == slow and hash(fast) == hash(slow)
    pos, nor = np.zeros((3, 3)), np.tile([0.0, 0.0, 1.0], (3, 1))
    bad_normal = nor.copy()
    bad_normal[2] = 0.0
    pull = [None, None, [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]]
    for args, words in (((pos, bad_normal, 0.5), ("contact 2", "normal")),
                        ((pos, nor, [0.5, -1.0, 0.5]), ("contact 1", "mu")),
                        ((pos, nor, 0.5, pull), ("contact 2", "generator 1", "pulls")),
                        ((np.where(np.eye(3, dtype=bool), np.nan, pos), nor, 0.5),
                         ("contact 0", "position"))):
        with pytest.raises(StanceError) as err:
            s3.Stance.from_arrays(*args)
        assert all(w in str(err.value) for w in words), str(err.value)
