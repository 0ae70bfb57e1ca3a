"""Exact Coulomb cones with force limits ``G f <= h`` by the native barrier solver (a log-barrier
term per limit row, :mod:`stance3d.exact.rows`), checked against what it must agree with and
does not use: the inscribed and circumscribed polyhedral sections with the same limits (LP-exact
shadow simplex; they bracket the exact section), a direct SOCP (cvxpy + Clarabel) on the world
forces with the rows as given, the friction-only exact section, monotonicity in the limits,
and the forces the certified points come with (checked here in world axes: cones, equilibrium,
rows).

Slacks: containments of a subset of the true section in ``outer``, or of ``inner`` in a superset,
need rounding only (``TOL`` 1e-9 m); the SOCP decides points ``ORACLE_MARGIN`` away from the
bracket (its own tolerances are ~1e-8)."""

from __future__ import annotations

import itertools

import cvxpy as cp
import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st
from strategies3d import stances3d

import stance3d as s3
from stance3d.exact.limited import exact_binding

TOL = 1e-9
ORACLE_MARGIN = 1e-5
EDGES = (64, 128)


def _stance() -> s3.Stance:
    """Four contacts on uneven ground, two of them tilted."""
    pos = np.array([[0.0, 0.0, 0.0], [1.0, 0.1, 0.1], [0.9, 1.0, -0.05], [-0.1, 0.8, 0.2]])
    nrm = np.array([[0.0, 0.0, 1.0], [0.2, 0.0, 1.0], [0.0, -0.15, 1.0], [0.0, 0.0, 1.0]])
    return s3.Stance.from_arrays(pos, nrm / np.linalg.norm(nrm, axis=1)[:, None], [0.6, 0.5, 0.7, 0.4])


def _inside(small, big, tol=TOL) -> bool:
    return small.is_empty or bool(np.all(np.atleast_1d(big.distance(small.vertices)) <= tol))


def _held(stance: s3.Stance, limits: s3.ForceLimits, xy) -> bool:
    """A direct SOCP: world forces in the exact cones, balancing unit gravity with the CoM at
    ``(x, y, 0)``, with ``G f <= h`` as given (cvxpy + Clarabel)."""
    k = len(stance)
    f = cp.Variable((k, 3))
    cons = []
    for i in range(k):
        n = stance.normals[i]
        fn = f[i] @ n
        cons.append(cp.norm(f[i] - fn * n) <= stance.mu[i] * fn)
    weight = np.array([0.0, 0.0, -1.0])
    cons.append(cp.sum(f, axis=0) + weight == 0)
    com = np.array([xy[0], xy[1], 0.0])
    cons.append(sum(cp.hstack([stance.positions[i, 1] * f[i, 2] - stance.positions[i, 2] * f[i, 1],
                               stance.positions[i, 2] * f[i, 0] - stance.positions[i, 0] * f[i, 2],
                               stance.positions[i, 0] * f[i, 1] - stance.positions[i, 1] * f[i, 0]])
                    for i in range(k)) + np.cross(com, weight) == 0)
    rows = np.isfinite(limits.h)
    if rows.any():
        cons.append(limits.G[rows] @ cp.reshape(f, (3 * k,), order="C") <= limits.h[rows])
    prob = cp.Problem(cp.Minimize(0), cons)
    prob.solve(solver=cp.CLARABEL)
    assert prob.status in ("optimal", "infeasible"), prob.status
    return prob.status == "optimal"


def _check_forces(stance: s3.Stance, limits: s3.ForceLimits, ex) -> int:
    """Every certified point's world forces: in the cones, balancing unit gravity at the point,
    within the rows (to 1e-9 of the weight). Returns how many were checked."""
    ok = np.all(np.isfinite(ex.points), axis=1)
    assert ok.any() and not np.isnan(ex.forces[ok]).any()
    for p, F in zip(ex.points[ok], ex.forces[ok], strict=True):
        fn = np.einsum("ix,ix->i", F, stance.normals)
        ft = np.linalg.norm(F - fn[:, None] * stance.normals, axis=1)
        assert np.all(ft <= stance.mu * fn + 1e-9)
        assert np.allclose(F.sum(axis=0), [0.0, 0.0, 1.0], atol=1e-9)
        com = np.array([p[0], p[1], 0.0])
        moment = np.cross(stance.positions, F).sum(axis=0) + np.cross(com, [0.0, 0.0, -1.0])
        assert np.abs(moment).max() <= 1e-9
        assert np.all(limits.stacked(F) <= 1e-9)
    return int(ok.sum())


@pytest.fixture(scope="module")
def limited():
    st_ = _stance()
    lim = s3.ForceLimits.normal(st_, 0.4)
    return st_, lim, s3.cross_section(st_, friction="exact", tol=1e-6, force_limits=lim)


def test_native_limited_section_is_certified_with_real_forces(limited):
    st_, lim, ex = limited
    assert ex.solver == "native" and ex.converged and ex.hausdorff_bound <= 1e-6 and ex.status == "polygon"
    assert _inside(ex.inner, ex.outer)
    assert _check_forces(st_, lim, ex) >= 8
    assert ex.stats["force_limits"] == 4
    free = s3.cross_section(st_, friction="exact", tol=1e-6)
    assert ex.outer.area < free.inner.area  # the limits cut the region


@pytest.mark.parametrize("edges", EDGES)
def test_native_limited_section_lies_between_the_polyhedral_brackets(limited, edges):
    st_, lim, ex = limited
    inscribed = s3.cross_section(st_, edges=edges, force_limits=lim)
    circumscribed = s3.cross_section(st_, edges=edges, cone="circumscribed", force_limits=lim)
    assert _inside(inscribed, ex.outer) and _inside(ex.inner, circumscribed)
    assert inscribed.area <= ex.inner.area <= ex.outer.area <= circumscribed.area


def test_native_limited_section_agrees_with_a_direct_socp(limited):
    st_, lim, ex = limited
    rng = np.random.default_rng(3)
    lo, hi = ex.outer.vertices.min(axis=0) - 0.05, ex.outer.vertices.max(axis=0) + 0.05
    decided = 0
    for p in rng.uniform(lo, hi, size=(30, 2)):
        d_in = float(np.atleast_1d(ex.inner.distance(p))[0])
        d_out = float(np.atleast_1d(ex.outer.distance(p))[0])
        inside_inner = ex.contains(p) == 1 and _depth(ex.inner, p) > ORACLE_MARGIN
        if inside_inner:
            assert _held(st_, lim, p)
            decided += 1
        elif d_out > ORACLE_MARGIN:
            assert not _held(st_, lim, p)
            decided += 1
        else:
            assert d_in <= ex.hausdorff_bound + ORACLE_MARGIN or d_out <= ORACLE_MARGIN
    assert decided >= 22


def _depth(poly, p) -> float:
    """How far ``p`` lies inside ``poly`` (its distance to the nearest edge line)."""
    return float(np.min(poly.offsets - poly.normals @ p))


def test_infinite_limits_give_exactly_the_friction_only_section():
    st_ = _stance()
    free = s3.cross_section(st_, friction="exact", tol=1e-6)
    for lim in (s3.ForceLimits.normal(st_, np.inf), s3.ForceLimits(np.ones((2, 12)), [np.inf, np.inf])):
        ex = s3.cross_section(st_, friction="exact", tol=1e-6, force_limits=lim)
        assert ex.solver == free.solver == "native"
        assert np.array_equal(ex.outer.vertices, free.outer.vertices)
        assert np.array_equal(ex.inner.vertices, free.inner.vertices)
        assert ex.hausdorff_bound == free.hausdorff_bound
    # limits far beyond what the stance needs: rows kept, the same section to the two bounds
    far = s3.cross_section(st_, friction="exact", tol=1e-6, force_limits=s3.ForceLimits.normal(st_, 1e3))
    assert far.stats["force_limits"] == 4 and set(far.stats["row_binding"]) == {"friction"}
    assert _inside(far.inner, free.outer) and _inside(free.inner, far.outer)
    assert abs(far.area - free.area) <= 2e-6 * (far.outer.area + free.outer.area)


def test_monotone_in_the_limits():
    st_ = _stance()
    sections = [s3.cross_section(st_, friction="exact", tol=1e-6, force_limits=s3.ForceLimits.normal(st_, f))
                for f in (0.33, 0.4, 0.6)]
    for small, big in itertools.pairwise(sections):
        assert _inside(small.inner, big.outer)
        assert small.inner.area <= big.outer.area and small.outer.area < big.outer.area


def test_infeasible_limits_give_an_empty_section_naming_the_row():
    st_ = _stance()
    # the normal forces cannot carry the weight with at most 0.2 each (sum of n_z < 1)
    ex = s3.cross_section(st_, friction="exact", force_limits=s3.ForceLimits.normal(st_, 0.2))
    assert ex.is_empty and ex.inner.is_empty and ex.outer.is_empty
    name = ex.stats["empty_limit"]
    assert name.startswith("contact ") and name in ex.stats["empty_reason"]
    assert ex.stats["empty_certificate"] == "certified half-planes with an empty intersection"
    # one row that no force in the cones meets (contact 0 pulling on the ground) names itself
    G = np.zeros((1, 12))
    G[0, :3] = st_.normals[0]
    ex = s3.cross_section(st_, friction="exact", force_limits=s3.ForceLimits(G, [-0.1], ["pull"]))
    assert ex.is_empty and ex.stats["empty_limit"] == "pull" and "pull" in ex.stats["empty_reason"]
    # a row that is zero on the forces with a negative bound: empty without a solve
    void = s3.ForceLimits(np.zeros((1, 12)), [-1.0], ["void"])
    ex = s3.cross_section(st_, friction="exact", force_limits=void)
    assert ex.is_empty and ex.stats["empty_limit"] == "void"


def test_binding_labels_are_rows_that_are_tight_at_the_support_points(limited):
    st_, lim, ex = limited
    labels = ex.stats["row_binding"]
    assert len(labels) == len(ex.directions)
    ok = np.all(np.isfinite(ex.points), axis=1)
    names = list(lim.names)
    checked = 0
    for i in np.flatnonzero(ok):
        slack = -lim.stacked(ex.forces[i])  # >= 0
        if labels[i] == "friction":
            continue
        # the labelled row's bound is (nearly) reached by the certified forces at the support point
        assert slack[names.index(labels[i])] <= 1e-4
        checked += 1
    assert checked >= 4 and {"friction"} != set(labels)
    # the edges of the polyhedral 64-edge section with the same limits mostly agree
    poly = s3.cross_section(st_, edges=64, force_limits=lim)
    V = poly.vertices
    e = np.roll(V, -1, axis=0) - V
    normals = np.column_stack([e[:, 1], -e[:, 0]])
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    ours = exact_binding(ex, normals)
    theirs = s3.binding_limits(st_, lim, normals, edges=64)
    agree = np.mean([a == b for a, b in zip(ours, theirs, strict=True)])
    assert agree >= 0.8, (agree, list(zip(ours, theirs, strict=True)))


@settings(max_examples=25, deadline=None, derandomize=True)
@given(stances3d(min_k=3, max_k=5), st.floats(0.2, 1.0))
def test_random_stances_with_normal_limits_are_bracketed(stance, fmax):
    lim = s3.ForceLimits.normal(stance, fmax)
    inscribed = s3.cross_section(stance, edges=64, force_limits=lim)
    circumscribed = s3.cross_section(stance, edges=64, cone="circumscribed", force_limits=lim)
    ex = s3.cross_section(stance, friction="exact", tol=1e-5, force_limits=lim)
    if circumscribed.is_empty:
        assert ex.is_empty
        event("empty")
        return
    if ex.is_empty:
        assert inscribed.is_empty
        event("empty between the brackets")
        return
    event(f"{ex.status} by {ex.solver}")
    assert _inside(inscribed, ex.outer, 1e-8) and _inside(ex.inner, circumscribed, 1e-8)
    if ex.solver == "native":
        assert ex.converged and ex.hausdorff_bound <= 1e-5
        assert not np.isnan(ex.forces[np.all(np.isfinite(ex.points), axis=1)]).any()


def test_native_and_polyhedral_bracket_agree(limited):
    st_, lim, ex = limited
    br = s3.cross_section(st_, friction="exact", tol=1e-5, force_limits=lim, solver="polyhedral")
    assert br.solver == "polyhedral bracket" and br.converged and np.isnan(br.forces).all()
    assert _inside(ex.inner, br.outer) and _inside(br.inner, ex.outer)
    assert abs(ex.area - br.area) <= 2e-5 * (ex.outer.area + br.outer.area)


def test_unbounded_with_the_limits_falls_back_to_the_polyhedral_bracket():
    # a chimney: two pairs of opposite wall contacts squeeze without bound, and one row on a
    # vertical force does not bound the squeeze
    pos = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 1.0], [-1.0, 0.5, 1.0], [1.0, 0.5, 0.0]])
    nrm = np.array([[1.0, 0, 0], [-1.0, 0, 0], [1.0, 0, 0], [-1.0, 0, 0]])
    st_ = s3.Stance.from_arrays(pos, nrm, [1.2] * 4)
    G = np.zeros((1, 12))
    G[0, 2] = 1.0
    ex = s3.cross_section(st_, friction="exact", tol=1e-4, force_limits=s3.ForceLimits(G, [10.0], ["lift"]))
    assert ex.status == "unbounded" and ex.solver == "polyhedral bracket" and not ex.converged
    assert s3.cross_section(st_, friction="exact", tol=1e-4).status == "unbounded"
