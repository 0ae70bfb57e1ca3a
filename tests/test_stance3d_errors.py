"""Bad 3D input: a StanceError (a ValueError) whose message names the contact and the field, or
the argument; results never carry NaN."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies3d import any_stances, assert_well_formed, friction_models, wrenches3

import stance2d as s2
import stance3d as s3
from stance3d import oracle

GOOD = ((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.5)

def good_stance():
    return s3.Stance([((-0.3, 0.0, 0.0), (0.0, 0.0, 1.0), 0.5), ((0.3, 0.1, 0.0), (0.0, 0.0, 1.0), 0.5),
                      ((0.0, 0.4, 0.1), (0.1, 0.0, 1.0), 0.5)])


# ------------------------------------------------------------------ contacts and stances


@pytest.mark.parametrize("bad, field, what", [
    (((np.nan, 0.0, 0.0), (0.0, 0.0, 1.0), 0.5), "position", "finite"),
    (((0.0, np.inf, 0.0), (0.0, 0.0, 1.0), 0.5), "position", "finite"),
    (((0.0, 0.0), (0.0, 0.0, 1.0), 0.5), "position", "shape"),
    (((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.5), "normal", "non-zero"),
    (((0.0, 0.0, 0.0), (1e-300, 0.0, 0.0), 0.5), "normal", "non-zero"),
    (((0.0, 0.0, 0.0), (0.0, np.nan, 1.0), 0.5), "normal", "finite"),
    (((0.0, 0.0, 0.0), (0.0, 1.0), 0.5), "normal", "shape"),
    (((0.0, 0.0, 0.0), "up", 0.5), "normal", ""),
    (((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), -0.1), "mu", ">= 0"),
    (((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), np.nan), "mu", "finite"),
    (((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), np.inf), "mu", "finite"),
    (((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), "slippery"), "mu", "number"),
    (((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.5, [0.0, 0.0, 1.0]), "generators", "shape"),
    (((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.5, [[0.0, 1.0], [1.0, 0.0]]), "generators", "shape"),
    (((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.5, np.zeros((0, 3))), "generators", "shape"),
    (((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.5, [[0.0, 0.0, np.nan]]), "generators", "finite"),
    (((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.5, [[0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]), "generators", "non-zero"),
])
@pytest.mark.parametrize("at", [0, 2])
def test_bad_contact_names_the_contact_and_the_field(bad, field, what, at):
    rows = [GOOD, GOOD, GOOD]
    rows[at] = bad
    with pytest.raises(s3.StanceError, match=f"contact {at}") as err:
        s3.Stance(rows)
    assert field in str(err.value) and what in str(err.value), str(err.value)
    assert isinstance(err.value, ValueError) and isinstance(err.value, s2.StanceError)
    with pytest.raises(s3.StanceError, match=field):
        s3.Contact(*bad)
    keys = ("position", "normal", "mu", "generators")
    with pytest.raises(s3.StanceError, match=f"contact {at}"):
        s3.Stance([dict(zip(keys, r, strict=False)) for r in rows])


@pytest.mark.parametrize("at", [0, 1, 2])
def test_from_arrays_names_the_bad_row(at):
    P = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.1]])
    N = np.tile([0.0, 0.0, 1.0], (3, 1))
    mu = np.array([0.5, 0.5, 0.5])
    bad_p = P.copy()
    bad_p[at, 1] = np.nan
    with pytest.raises(s3.StanceError, match=f"contact {at}: position"):
        s3.Stance.from_arrays(bad_p, N, mu)
    bad_n = N.copy()
    bad_n[at] = 0.0
    with pytest.raises(s3.StanceError, match=f"contact {at}: normal"):
        s3.Stance.from_arrays(P, bad_n, mu)
    bad_mu = mu.copy()
    bad_mu[at] = -1.0
    with pytest.raises(s3.StanceError, match=f"contact {at}: mu"):
        s3.Stance.from_arrays(P, N, bad_mu)
    gens = [None, None, None]
    gens[at] = np.ones((2, 2))
    with pytest.raises(s3.StanceError, match=f"contact {at}: generators"):
        s3.Stance.from_arrays(P, N, mu, gens)


@pytest.mark.parametrize("args, match", [
    ((np.zeros((3, 2)), np.zeros((3, 2)), 0.5), "positions"),
    ((np.zeros(3), np.zeros(3), 0.5), "positions"),
    ((np.zeros((3, 3)), np.tile([0.0, 0.0, 1.0], (2, 1)), 0.5), "normals"),
    ((np.zeros((3, 3)), np.tile([0.0, 0.0, 1.0], (3, 1)), [0.5, 0.5]), "mu"),
    ((np.zeros((2, 3)), np.tile([0.0, 0.0, 1.0], (2, 1)), 0.5, [None]), "generators"),
])
def test_from_arrays_shapes(args, match):
    with pytest.raises(s3.StanceError, match=match):
        s3.Stance.from_arrays(*args)


@pytest.mark.parametrize("bad", [5, None, "contact", ((0.0, 0.0, 0.0),),
                                 dict(position=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), friction=0.5),
                                 dict(position=(0.0, 0.0, 0.0))])
def test_malformed_contact_entry_names_the_contact(bad):
    with pytest.raises(s3.StanceError, match="contact 1"):
        s3.Stance([GOOD, bad])


def test_empty_stance():
    with pytest.raises(s3.StanceError, match="at least one contact"):
        s3.Stance([])
    with pytest.raises(s3.StanceError):
        s3.Stance.from_arrays(np.zeros((0, 3)), np.zeros((0, 3)), 0.5)


# ------------------------------------------------------------------ cross_section arguments


@pytest.mark.parametrize("stance", [
    [GOOD, GOOD, GOOD],
    np.zeros((3, 3)),
    None,
    s2.Stance([((0.0, 0.0), (0.0, 1.0), 0.5)]),
])
def test_cross_section_needs_a_3d_stance(stance):
    with pytest.raises(s3.StanceError, match=r"stance3d\.Stance"):
        s3.cross_section(stance)
    with pytest.raises(s3.StanceError, match=r"stance3d\.Stance"):
        s3.support_polygon(stance)
    with pytest.raises(s3.StanceError, match="stance 1"):
        s3.cross_sections([good_stance(), stance])


@pytest.mark.parametrize("kwargs, match", [
    (dict(edges=2), "edges"),
    (dict(edges=0), "edges"),
    (dict(edges=-8), "edges"),
    (dict(edges=3.5), "edges"),
    (dict(edges=8.0), "edges"),
    (dict(edges="8"), "edges"),
    (dict(cone="inner"), "cone"),
    (dict(cone="Inscribed"), "cone"),
    (dict(method="simplex"), "method"),
    (dict(friction="exact", solver="mosek"), "solver"),
    (dict(friction="exact", tol=-1.0), "tol"),
    (dict(friction="coulomb"), "friction"),
    # an argument of the other friction model is refused, never silently ignored
    (dict(friction="exact", method="bogus"), "method"),
    (dict(friction="exact", edges=-5), "edges"),
    (dict(friction="exact", cone="x"), "cone"),
    (dict(solver="bogus"), "solver"),
    (dict(solver="native"), "solver"),
    (dict(wrench=s2.Wrench((0.0, -1.0), 0.0)), "Wrench3"),
    (dict(wrench=(0.0, 0.0, -1.0)), "Wrench3"),
])
def test_bad_cross_section_arguments_are_named(kwargs, match):
    """Each bad or inapplicable argument raises a StanceError naming it."""
    with pytest.raises(s3.StanceError, match=match) as err:
        s3.cross_section(good_stance(), **kwargs)
    assert isinstance(err.value, ValueError)
    if "method" not in kwargs:
        with pytest.raises(s3.StanceError, match=match):
            s3.cross_sections([good_stance(), good_stance()], **kwargs)


def test_numpy_integer_edges_are_accepted():
    a = s3.cross_section(good_stance(), edges=np.int64(8))
    b = s3.cross_section(good_stance(), edges=8)
    assert np.array_equal(a.vertices, b.vertices)


@pytest.mark.parametrize("force, torque, match", [
    ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), "force"),
    ((0.0, 0.0, np.nan), (0.0, 0.0, 0.0), "force"),
    ((0.0, -1.0), (0.0, 0.0, 0.0), "force"),
    ((0.0, 0.0, -1.0), (np.inf, 0.0, 0.0), "torque"),
    ((0.0, 0.0, -1.0), 0.0, "torque"),
])
def test_bad_wrench(force, torque, match):
    with pytest.raises(s3.StanceError, match=match):
        s3.Wrench3(force=force, torque=torque)


def test_bad_cone_edges_arguments():
    n = np.array([[0.0, 0.0, 1.0]])
    with pytest.raises(s3.StanceError, match="edges"):
        s3.cone_edges(n, np.array([0.5]), 2)
    with pytest.raises(s3.StanceError, match="cone"):
        s3.cone_edges(n, np.array([0.5]), 8, "outer")


@pytest.mark.parametrize("points", [[[np.nan, 0.0]], [[0.0, 0.0, 0.0]], "here"])
def test_contains_rejects_bad_points(points):
    R = s3.cross_section(good_stance())
    with pytest.raises(s2.StanceError):
        R.contains(points)


# ------------------------------------------------------------------ oracle arguments


@pytest.mark.parametrize("com", [[np.nan, 0.0, 0.0], [0.0], [[0.0, 0.0, 0.0, 0.0]], "centre"])
def test_oracle_rejects_bad_com(com):
    with pytest.raises(s3.StanceError, match="com"):
        oracle.is_feasible(good_stance(), com)
    with pytest.raises(s3.StanceError, match="com"):
        oracle.balancing_forces(good_stance(), com)


def test_oracle_rejects_a_2d_stance_and_bad_models():
    with pytest.raises(s3.StanceError, match=r"stance3d\.Stance"):
        oracle.is_feasible(s2.Stance([((0.0, 0.0), (0.0, 1.0), 0.5)]), [0.0, 0.0, 0.0])
    with pytest.raises(s3.StanceError, match="edges"):
        oracle.is_feasible(good_stance(), [0.0, 0.0, 0.0], edges=2)
    with pytest.raises(s3.StanceError, match="cone"):
        oracle.is_feasible(good_stance(), [0.0, 0.0, 0.0], cone="outer")


# ------------------------------------------------------------------ nothing is NaN


@settings(max_examples=100)
@given(any_stances, friction_models, st.one_of(st.none(), wrenches3()))
def test_no_result_carries_nan(stance, model, w):
    """Every region, whatever its kind, is well formed: finite arrays, unit normals, the same set
    by its vertices and by its half-planes; areas, supports and distances are numbers."""
    edges, cone = model
    R = s3.cross_section(stance, edges=edges, cone=cone, wrench=w)
    assert_well_formed(R)
    assert R.status in ("empty", "point", "segment", "polygon", "unbounded")
    for d in ((1.0, 0.0), (0.0, -1.0), (0.6, 0.8)):
        assert not np.isnan(R.support(d))
    assert not np.any(np.isnan(R.distance(np.array([[0.0, 0.0], [3.0, -2.0]]))))
    assert np.isfinite(R.certificate)
    sp = s3.support_polygon(stance)
    assert_well_formed(sp)


def test_none_means_the_default():
    """None is each argument's default, so a wrapper can pass its own None through."""
    a = s3.cross_section(good_stance(), edges=None, cone=None, method=None, tol=None)
    b = s3.cross_section(good_stance(), edges=8, cone="inscribed", method="shadow")
    assert np.array_equal(a.vertices, b.vertices)
