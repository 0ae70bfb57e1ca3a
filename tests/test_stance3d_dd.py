"""The exact integer double description (stance3d.polyhedral.dd) behind vertex enumeration's fallback:
its facets against floating-point cdd's and against their definition, and the section it gives
on exactly coplanar soles, where floating-point cdd fails, against the shadow simplex."""

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from strategies3d import TOL, assert_same_region, stances3d

import stance3d as s3
from stance3d.polyhedral import dd as _dd
from stance3d.polyhedral import vertex as V
from stance3d.problem import as_wrench3, projection


def _is_facet_set(W):
    """Checked exactly, in the integers (sympy for ranks): every ray h has w . h >= 0 for all
    generators, is tight on generators of rank d - 1 (a facet), and no two rays are equal."""
    rows = _dd.integer_rows(W)
    R = _dd.integer_facets(W)
    d = W.shape[1]
    M = sympy.Matrix(rows)
    for r in R:
        s = [sum(a * b for a, b in zip(row, r, strict=True)) for row in rows]
        assert min(s) >= 0
        tight = [i for i, v in enumerate(s) if v == 0]
        assert M.extract(tight, list(range(d))).rank() == d - 1
    assert len({tuple(r) for r in R}) == len(R)
    return R


@settings(max_examples=25, deadline=None)
@given(stances3d(min_k=2, max_k=4))
def test_facets_are_exactly_the_facets(stance):
    P = projection(stance, as_wrench3(None), 4, "inscribed")
    W, s = V._generators(P)
    if np.linalg.matrix_rank(W) < W.shape[1]:
        assert _dd.facets(W) is None
        return
    _is_facet_set(W)
    # and the section they cut is the shadow simplex's
    poly = V._section(_dd.facets(W), np.zeros((0, 6)), P.b, s, P.offset)
    if not poly.is_empty and poly.is_bounded and len(poly.vertices) >= 3:
        poly = V._by_supports(P, poly)
    shadow = s3.cross_section(stance, edges=4)
    assert_same_region(poly, shadow, "double description vs shadow", tol=TOL)


@pytest.mark.parametrize("seed", range(5))
def test_facets_agree_with_cdd_in_general_position(seed):
    rng = np.random.default_rng(seed)
    W = rng.standard_normal((20, 6))
    W[:, -1] = np.abs(W[:, -1]) + 0.5
    H = _dd.facets(W)
    ineq, eq = V._facets(W, False, 0)
    assert len(eq) == 0 and len(H) == len(ineq)
    dist = np.linalg.norm(H[:, None] - ineq[None], axis=2)
    assert dist.min(axis=1).max() <= 1e-12


def test_square_pyramid_by_hand():
    # the cone over a unit square at height 1 has the four facets x = +-z, y = +-z
    W = np.array([[1, 1, 1], [1, -1, 1], [-1, -1, 1], [-1, 1, 1]], float)
    H = _dd.facets(W)
    want = np.array([[1, 0, 1], [-1, 0, 1], [0, 1, 1], [0, -1, 1]]) / np.sqrt(2)
    assert sorted(map(tuple, np.round(H, 15))) == sorted(map(tuple, np.round(want, 15)))


def test_not_full_dimensional_is_none():
    assert _dd.facets(np.array([[1.0, 0, 0], [0, 1.0, 0]])) is None


def _soles(offset):
    """Two rectangular soles on flat ground whose front corners line up to ``offset`` metres --
    the configuration that defeats floating-point cdd."""
    x0, x1 = -0.11185915474548028, 0.083254541412452
    left = [(x0, 0.0295), (x1, 0.0295), (x1, 0.147), (x0, 0.147)]
    right = [(x0 + offset, -0.147), (x1 + offset, -0.147), (x1 + offset, -0.0299), (x0 + offset, -0.0299)]
    pos = np.array([(x, y, 0.0) for x, y in left + right])
    return s3.Stance.from_arrays(pos, np.tile([0, 0, 1.0], (8, 1)), 0.7)


@pytest.mark.parametrize("offset", [0.0, 5.7e-10, 1e-7, 1e-3])
def test_coplanar_soles_by_vertex_enumeration(offset):
    st_ = _soles(offset)
    r = s3.cross_section(st_, method="vertex-enumeration")
    assert_same_region(r, s3.cross_section(st_), "vertex enumeration vs shadow", tol=TOL)
    assert_same_region(r, s3.support_polygon(st_), "vertex enumeration vs support polygon", tol=TOL)


def test_a_cone_spanning_the_whole_space_has_no_facets():
    # +-e_i span R^3: no facet, an empty (0, 3) array (it was a numpy AxisError from the norm
    # of an empty 1-D array, reached by a collinear stance 1000 km away)
    from stance3d.polyhedral import dd

    W = np.vstack([np.eye(3), -np.eye(3)])
    assert dd.integer_facets(W) == []
    H = dd.facets(W)
    assert H.shape == (0, 3) and H.dtype == float
