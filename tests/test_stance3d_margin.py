"""stance3d.margin: the CoM's signed distance to a region's boundary, against a brute-force
distance to the boundary segments and against the regions' inclusions."""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from strategies3d import stances3d

import stance3d as s3
from stance2d import ConvexPolygon

# the margin is a min of a few dot products or the polygon distance: rounding of metre-sized data
TOL = 1e-12


def _brute(V, p):
    """Distance from p to the closed polygon boundary through vertices V (counter-clockwise),
    and whether p is strictly inside: every edge's cross product positive."""
    a, b = V, np.roll(V, -1, axis=0)
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.einsum("ij,ij->i", ab, ab), 0, 1)
    d = np.linalg.norm(p - (a + t[:, None] * ab), axis=1).min()
    cross = ab[:, 0] * (p[1] - a[:, 1]) - ab[:, 1] * (p[0] - a[:, 0])
    return d, bool(np.all(cross > 0))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.floats(-2, 2), st.floats(-2, 2)), min_size=3, max_size=12),
       st.tuples(st.floats(-3, 3), st.floats(-3, 3)))
def test_polygon_margin_is_the_signed_boundary_distance(pts, p):
    poly = ConvexPolygon.from_points(np.array(pts))
    if poly.dimension < 2 or poly.area < 1e-6:
        return
    p = np.array(p)
    d, inside = _brute(poly.vertices, p)
    m = s3.polygon_margin(poly, p)
    assert abs(abs(m) - d) <= TOL * max(1.0, d)
    if abs(m) > TOL:
        assert (m > 0) == inside


def test_degenerate_and_trivial_regions():
    seg = ConvexPolygon.from_points([[0, 0], [1, 0]])
    np.testing.assert_array_equal(s3.polygon_margin(seg, [[0.5, 0], [0.5, 1]]), [0.0, -1.0])
    assert s3.polygon_margin(ConvexPolygon.empty(), [0, 0]) == -np.inf
    assert s3.polygon_margin(ConvexPolygon.plane(), [0, 0]) == np.inf
    half = ConvexPolygon.from_halfplanes([[0.0, 1.0]], [1.0])  # y <= 1
    np.testing.assert_allclose(s3.polygon_margin(half, [[5, -2], [5, 3]]), [3.0, -2.0])


# three feet on a 50 degree slope with mu = 0.5 (friction angle 26.6 degrees): an empty section,
# which the drawn stances (all non-empty) never give
_STEEP = s3.Stance.from_arrays(np.array([[0.0, 0, 0], [0.4, 0, 0], [0.2, 0.3, 0]]),
                               np.tile([np.sin(np.radians(50)), 0.0, np.cos(np.radians(50))], (3, 1)), 0.5)


@settings(max_examples=20, deadline=None)
@given(stances3d(min_k=3, max_k=5, tilt_max=40.0))
@example(_STEEP)
def test_exact_margin_brackets(stance):
    exact = s3.cross_section(stance, friction="exact", tol=1e-6)
    ins = s3.cross_section(stance, edges=16)
    circ = s3.cross_section(stance, edges=16, cone="circumscribed")
    rng = np.random.default_rng(0)
    c = np.asarray(stance.positions[:, :2].mean(axis=0)) + rng.normal(scale=0.3, size=(16, 2))
    lo, hi = s3.margin_bounds(exact, c)
    if exact.is_empty:  # checked too, not skipped: no margin anywhere, and the inscribed cones' section
        assert np.all(lo == -np.inf) and np.all(hi == -np.inf)  # (a subset) is empty as well
        assert ins.is_empty
        return
    # the brackets below hold whether or not the refinement reached tol (hausdorff_bound is measured)
    assert np.all(lo <= hi + TOL)
    # inner ⊆ exact ⊆ outer, at most hausdorff_bound apart; inscribed ⊆ exact ⊆ circumscribed
    assert np.all(hi - lo <= exact.hausdorff_bound + 1e-9)
    assert np.all(s3.polygon_margin(ins, c) <= hi + 1e-9)
    assert np.all(s3.polygon_margin(circ, c) >= lo - 1e-9)
    # the scalar API is the lower bound
    assert s3.margin(stance, c[0], friction="exact", tol=1e-6) == pytest.approx(lo[0], abs=1e-9)
    assert s3.margin(stance, np.r_[c[0], 7.0], edges=16) == pytest.approx(s3.polygon_margin(ins, c[0]),
                                                                          abs=TOL)
