"""Bad input: a StanceError naming the contact and the field; results never carry NaN."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from strategies import assert_no_nan, general_stances, stance_from, wrenches

import stance2d as s2
import stance2d.lp
import stance2d.strip

GOOD = ((0.0, 0.0), (0.0, 1.0), 0.5)


def stance2():
    return stance_from([(-0.3, 0.0, 0.0, 0.5), (0.4, 0.1, 0.0, 0.5)])


# ------------------------------------------------------------------ contacts and stances


@pytest.mark.parametrize("bad, field, what", [
    (((np.nan, 0.0), (0.0, 1.0), 0.5), "position", "finite"),
    (((0.0, np.inf), (0.0, 1.0), 0.5), "position", "finite"),
    (((0.0, 0.0), (np.nan, 1.0), 0.5), "normal", "finite"),
    (((0.0, 0.0), (0.0, 0.0), 0.5), "normal", "non-zero"),
    (((0.0, 0.0), (1e-300, 0.0), 0.5), "normal", "non-zero"),
    (((0.0, 0.0), (0.0, 1.0), -0.1), "mu", ">= 0"),
    (((0.0, 0.0), (0.0, 1.0), np.nan), "mu", "finite"),
    (((0.0, 0.0), (0.0, 1.0), np.inf), "mu", "finite"),
    (((0.0, 0.0, 0.0), (0.0, 1.0), 0.5), "position", "shape"),
    (((0.0, 0.0), (1.0,), 0.5), "normal", "shape"),
    (((0.0, 0.0), (0.0, 1.0), "slippery"), "mu", "number"),
    (((0.0, 0.0), "up", 0.5), "normal", ""),
])
@pytest.mark.parametrize("at", [0, 2])
def test_bad_contact_names_the_contact_and_the_field(bad, field, what, at):
    rows = [GOOD, GOOD, GOOD]
    rows[at] = bad
    with pytest.raises(s2.StanceError, match=f"contact {at}") as err:
        s2.Stance(rows)
    assert field in str(err.value) and what in str(err.value)
    assert isinstance(err.value, ValueError)
    with pytest.raises(s2.StanceError, match=field):
        s2.Contact(*bad)
    # the same through dictionaries
    with pytest.raises(s2.StanceError, match=f"contact {at}"):
        s2.Stance([dict(position=p, normal=n, mu=m) for p, n, m in rows])


@pytest.mark.parametrize("bad", [
    ((0.0, 0.0),),  # too few fields
    5,
    None,
    dict(position=(0.0, 0.0), normal=(0.0, 1.0), friction=0.5),  # unknown field
    dict(position=(0.0, 0.0)),  # missing normal
])
def test_malformed_contact_entry_names_the_contact(bad):
    with pytest.raises(s2.StanceError, match="contact 1"):
        s2.Stance([GOOD, bad])


def test_empty_stance():
    with pytest.raises(s2.StanceError, match="at least one contact"):
        s2.Stance([])
    with pytest.raises(s2.StanceError):
        s2.Stance.from_arrays(np.zeros((0, 2)), np.zeros((0, 2)), 0.5)
    with pytest.raises(s2.StanceError):
        stance2().subset([])


def test_from_arrays_shapes_and_rows():
    P = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.1]])
    N = np.tile([0.0, 1.0], (3, 1))
    with pytest.raises(s2.StanceError, match="normals"):
        s2.Stance.from_arrays(P, N[:2], 0.5)
    with pytest.raises(s2.StanceError, match="positions"):
        s2.Stance.from_arrays(P[:, 0], N, 0.5)
    with pytest.raises(s2.StanceError, match="positions"):
        s2.Stance.from_arrays(np.zeros((3, 3)), np.zeros((3, 3)), 0.5)
    with pytest.raises(s2.StanceError, match="mu"):
        s2.Stance.from_arrays(P, N, [0.5, 0.5])
    with pytest.raises(s2.StanceError, match="mu"):
        s2.Stance.from_arrays(P, N, [[0.5, 0.5, 0.5]])
    with pytest.raises(s2.StanceError, match="contact 2: position"):
        s2.Stance.from_arrays(np.where([[0, 0], [0, 0], [1, 0]], np.nan, P), N, 0.5)
    with pytest.raises(s2.StanceError, match="contact 1: normal"):
        s2.Stance.from_arrays(P, np.where([[0, 0], [1, 1], [0, 0]], 0.0, N), 0.5)
    with pytest.raises(s2.StanceError, match="contact 1: mu"):
        s2.Stance.from_arrays(P, N, [0.5, -1.0, 0.5])
    with pytest.raises(s2.StanceError):
        s2.Stance.from_arrays([["a", "b"]], [[0.0, 1.0]], 0.5)
    # and the good case normalises the normals, like Contact does
    st = s2.Stance.from_arrays(P, 3.0 * N, 0.5)
    assert np.allclose(st.normals, N) and np.allclose(st.mu, 0.5)
    assert np.allclose(s2.Stance(list(st)).left, st.left)


def test_stance_methods_check_their_arguments():
    st = stance2()
    with pytest.raises(s2.StanceError, match="out of range"):
        st.subset([0, 2])
    with pytest.raises(s2.StanceError, match="out of range"):
        st.subset([-1])
    with pytest.raises(s2.StanceError, match="translation"):
        st.transformed(0.1, (np.nan, 0.0))
    with pytest.raises(s2.StanceError):
        st.transformed(0.1, (1.0, 2.0, 3.0))
    with pytest.raises(s2.StanceError):
        st.transformed(np.nan)


# ------------------------------------------------------------------ wrenches and neighbourhoods


def test_bad_wrenches():
    with pytest.raises(s2.StanceError, match="force must be non-zero"):
        s2.Wrench((0.0, 0.0), 1.0)
    with pytest.raises(s2.StanceError, match="force"):
        s2.Wrench((0.0, np.nan))
    with pytest.raises(s2.StanceError, match="force"):
        s2.Wrench((0.0, -1.0, 0.0))
    with pytest.raises(s2.StanceError, match="torque"):
        s2.Wrench((0.0, -1.0), np.inf)
    for w in (0.0, -1.0, np.nan):
        with pytest.raises(s2.StanceError, match="weight"):
            s2.Wrench.gravity(w)
        with pytest.raises(s2.StanceError, match="weight"):
            s2.Wrench.from_pq(0.0, 0.0, w)
    with pytest.raises(s2.StanceError, match="p "):
        s2.Wrench.from_pq(np.nan, 0.0)
    with pytest.raises(s2.StanceError, match="q "):
        s2.Wrench.from_pq(0.0, np.inf)
    with pytest.raises(s2.StanceError, match="vertical"):
        _ = s2.Wrench((1.0, 0.0)).pq
    with pytest.raises(s2.StanceError, match="wrench must be a Wrench"):
        s2.feasible_strip(stance2(), (0.0, -1.0))


@pytest.mark.parametrize("kappa, nu, field", [
    ((0.2, -0.1), (0.0, 0.0), "kappa"),
    ((0.0, 0.0), (0.1, -0.1), "nu"),
    ((0.0, np.nan), (0.0, 0.0), "kappa"),
    ((0.0, 0.0), (-np.inf, 0.0), "nu"),
    ((0.0, 0.1, 0.2), (0.0, 0.0), "kappa"),
    ((0.0, 0.1), 0.3, "nu"),
])
def test_bad_wrench_boxes(kappa, nu, field):
    with pytest.raises(s2.StanceError, match=f"wrench box: {field}"):
        s2.WrenchBox(kappa, nu)


def test_bad_symmetric_box_and_polygons():
    with pytest.raises(s2.StanceError, match="kappa"):
        s2.WrenchBox.symmetric(-0.1, 0.1)
    with pytest.raises(s2.StanceError, match="nu"):
        s2.WrenchBox.symmetric(0.1, -0.1)
    for bad in ([], [[0.0, 0.1, 0.2]], [0.1, 0.2], [[0.0, np.nan]]):
        with pytest.raises(s2.StanceError, match="wrench polygon"):
            s2.WrenchPolygon(bad)


# ------------------------------------------------------------------ functions check their inputs


def test_pairwise_strip_bad_indices():
    st = stance2()
    for i, j, name in ((-1, 1, "i"), (0, 2, "j"), (2, 0, "i"), (0.0, 1, "i"), (0, "1", "j"), (None, 1, "i")):
        with pytest.raises(s2.StanceError, match=f"{name}="):
            s2.pairwise_strip(st, i, j)
        with pytest.raises(s2.StanceError, match=f"{name}="):
            s2.pairwise_strip(st, i, j, method="lp")
    with pytest.raises(s2.StanceError, match="unknown method"):
        s2.pairwise_strip(st, 0, 1, method="magic")


@pytest.mark.parametrize("call", [
    lambda x: s2.feasible_strip(x),
    lambda x: s2.hull_strip(x),
    lambda x: s2.line_sweep(x),
    lambda x: s2.essential_contacts(x),
    lambda x: s2.pairwise_strip(x, 0, 1),
    lambda x: s2.robust_region(x, s2.WrenchBox.symmetric(0.1, 0.01)),
    lambda x: s2.is_feasible(x, [0.0, 0.0]),
    lambda x: s2.balancing_forces(x, [0.0, 0.0]),
    lambda x: s2.is_robust(x, [0.0, 0.0], s2.WrenchBox.symmetric(0.1, 0.01)),
], ids=["feasible_strip", "hull_strip", "line_sweep", "essential_contacts", "pairwise_strip",
        "robust_region", "is_feasible", "balancing_forces", "is_robust"])
def test_every_entry_point_rejects_a_non_stance(call):
    with pytest.raises(s2.StanceError, match=r"[Ss]tance"):
        call([((0.0, 0.0), (0.0, 1.0), 0.5), ((1.0, 0.0), (0.0, 1.0), 0.5)])


@pytest.mark.parametrize("call", [
    lambda st: s2.robust_region(st, (0.1, 0.01)),
    lambda st: s2.is_robust(st, [0.0, 0.0], (0.1, 0.01)),
    lambda st: s2.hull_strip(st, (0.0, -1.0)),
    lambda st: s2.line_sweep(st, (0.0, -1.0)),
    lambda st: s2.is_feasible(st, [0.0, 0.0], (0.0, -1.0)),
], ids=["robust_region", "is_robust", "hull_strip", "line_sweep", "is_feasible"])
def test_wrong_wrench_types_are_stance_errors(call):
    with pytest.raises(s2.StanceError):
        call(stance2())


def test_bad_points():
    st = stance2()
    strip = s2.feasible_strip(st)
    R = s2.robust_region(st, s2.WrenchBox.symmetric(0.1, 0.01))
    for bad in ([np.nan, 0.0], [0.0, 0.0, 0.0], [[0.0, np.inf]], "here"):
        for f in (strip.contains, R.contains, R.distance, lambda p: s2.is_feasible(st, p)):
            with pytest.raises(s2.StanceError):
                f(bad)
    with pytest.raises(s2.StanceError, match="unknown method"):
        s2.robust_region(st, s2.WrenchBox.symmetric(0.1, 0.01), method="graphical")


def test_solver_failure_is_a_solver_error_with_the_status(monkeypatch):
    class Failed:
        status, message, nit, x = 4, "numerical difficulties", 0, None

    monkeypatch.setattr(stance2d.lp, "linprog", lambda *a, **k: Failed())
    with pytest.raises(s2.SolverError) as err:
        s2.feasible_strip(stance2())
    assert err.value.status == 4 and err.value.solver == "HiGHS"
    assert "numerical difficulties" in str(err.value)
    assert not isinstance(err.value, s2.StanceError)  # not the user's fault


# ------------------------------------------------------------------ nothing returns NaN


@pytest.mark.parametrize("rows", [
    [(0.0, 0.0, 40.0, 0.0), (0.5, 0.1, 30.0, 0.2)],  # infeasible: empty
    [(-1.0, 0.0, 90.0, 0.5), (1.0, 0.3, -90.0, 0.5)],  # walls: the whole plane
    [(-1.0, 0.0, 90.0, 0.0), (1.0, 0.3, -90.0, 0.0), (0.2, -0.5, 0.0, 0.0)],  # a half-plane
    [(0.3, 0.0, 0.0, 0.0)],  # a line
    [(0.3, 0.0, 0.0, 0.0), (0.3, 0.0, 0.0, 0.0)],  # coincident contacts
    [(0.0, 0.0, 180.0, 1.0)],  # a ceiling: empty
])
def test_degenerate_strips_carry_no_nan(rows):
    st = stance_from(rows)
    for w in (None, s2.Wrench.from_pq(0.1, 0.02), s2.Wrench((3.0, 0.0), 1.0)):
        for strip in (s2.feasible_strip(st, w), s2.hull_strip(st, w)):
            assert_no_nan(strip)
            poly = strip.polygon
            assert not math.isnan(poly.area)
            assert not np.any(np.isnan(poly.vertices)) and not np.any(np.isnan(poly.rays))
            shifted = strip.shifted(0.25)
            assert_no_nan(shifted)
            for p in ([0.0, 0.0], [1e6, -1e6]):
                assert isinstance(strip.contains(p), bool)
        R = s2.robust_region(st, s2.WrenchBox.symmetric(0.1, 0.01))
        assert not math.isnan(R.area) and not math.isnan(R.max_height())
        assert not np.any(np.isnan(R.vertices))


@given(general_stances(), wrenches())
def test_random_strips_and_regions_carry_no_nan(stance, w):
    for strip in (s2.feasible_strip(stance, w), s2.hull_strip(stance, w)):
        assert_no_nan(strip)
        assert not math.isnan(strip.polygon.area)
    R = s2.robust_region(stance, s2.WrenchBox.symmetric(0.1, 0.02))
    assert not math.isnan(R.area) and not math.isnan(R.max_height())
    assert not np.any(np.isnan(R.vertices)) and not np.any(np.isnan(R.rays))
    if not R.is_empty and R.is_bounded:
        assert np.all(np.isfinite(R.centroid))


def test_solver_errors_name_their_solver_once():
    """``SolverError`` prefixes its solver's name, so a message that starts with it says it
    twice ("projection: projection: ..."): no raise in the packages does."""
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    pat = re.compile(r'SolverError\(\s*f?"(\w[\w .-]*): [^)]*?,\s*[^,()]*,\s*"([^"]+)"\)', re.S)
    # the pattern finds the doubled prefix it looks for (else the check below passes vacuously),
    # also across lines, and not a prefix naming another solver
    assert pat.search('SolverError(f"shadow: no {x} ray",\n    4, "shadow")').groups() == ("shadow", "shadow")
    assert pat.search('SolverError(f"projection: {res.message}", res.status, "HiGHS")').group(2) == "HiGHS"
    twice, raises = [], 0
    for pkg in ("stance2d", "stance3d", "robots"):
        for path in (root / pkg).rglob("*.py"):
            text = path.read_text()
            raises += text.count("SolverError(")
            twice += [f"{path.relative_to(root)}: {m.group(1)}" for m in pat.finditer(text)
                      if m.group(1) == m.group(2)]
    assert raises > 20
    assert not twice, twice
