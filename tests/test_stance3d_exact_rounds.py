"""The compiled refinement rounds of exact sections (issue 17, :mod:`stance3d.exact.rounds`):
each compiled piece against the kernel or formula it stands in for, the compiled rounds against
the interpreted ones on the same oracle, and the hand-over to the interpreted rounds where a
round is not bounded and certified."""

from __future__ import annotations

import numpy as np
import pytest
from strategies_exact import hausdorff, random_stance

import stance3d as s3
from stance2d import ConvexPolygon
from stance3d.contact import tangent_frame
from stance3d.exact import plane, refine, rounds
from stance3d.exact.data import exact_data, local_axes
from stance3d.exact.section import native_oracle


def _polygon(rng, n):
    a = np.sort(rng.uniform(0.0, 2 * np.pi, n))
    return np.ascontiguousarray(plane.hull(rng.uniform(0.5, 1.5) * np.column_stack([np.cos(a), np.sin(a)])))


def test_the_linked_list_clip_is_clip_arc():
    """The same vertices in the same cyclic order as plane.clip_arc, for cuts in angular order
    (deep, shallow, none, skipped infinite ones, emptying ones), from any start row."""
    rng = np.random.default_rng(17)
    cases = emptied = 0
    for trial in range(600):
        V = _polygon(rng, int(rng.integers(3, 30)))
        if len(V) < 3:
            continue
        m = int(rng.integers(1, 50))
        ang = np.sort(rng.uniform(-np.pi, np.pi, m))
        C = np.ascontiguousarray(np.vstack([np.ones((3, 2)), np.column_stack([np.cos(ang), np.sin(ang)])]))
        h = np.concatenate([np.full(3, -9.0), rng.uniform(-0.4 if trial % 3 == 0 else 0.3, 1.3, m)])
        h[3 + int(rng.integers(0, m))] = np.inf
        want = plane.clip_arc(V, np.ascontiguousarray(C[3:]), np.ascontiguousarray(h[3:]))
        got = rounds._clip(V, C, h, 3, 3 + m)  # rows 0..2 (which would empty it) are not used
        assert len(got) == len(want), trial
        cases += 1
        if not len(want):
            emptied += 1
            continue
        starts = np.flatnonzero((got == want[0]).all(axis=1))
        assert any(np.array_equal(np.roll(got, -s, axis=0), want) for s in starts), trial
    assert cases > 500 and 0 < emptied < cases


def test_the_compiled_excess_is_the_support_functions():
    """rounds._excess (half-planes in angular order, the maximiser followed around) equals the
    largest violation by plane.support's values, for hulls of 1, 2 and more vertices."""
    rng = np.random.default_rng(3)
    for trial in range(300):
        H = _polygon(rng, int(rng.integers(1, 40)))
        m = int(rng.integers(1, 60))
        ang = rng.uniform(-np.pi, np.pi, m)
        C = np.ascontiguousarray(np.column_stack([np.cos(ang), np.sin(ang)]))
        h = rng.uniform(0.4, 1.6, m)
        h[rng.integers(0, m)] = np.inf
        idx = np.argsort(ang, kind="stable").astype(np.int64)
        ok = np.isfinite(h)
        want = max(0.0, float((plane.support(H, np.ascontiguousarray(C[ok])) - h[ok]).max(initial=-np.inf)))
        assert rounds._excess(H, C, h, idx, m) == want, trial


def test_the_local_axes_are_the_documented_tangent_frame():
    rng = np.random.default_rng(5)
    for k in (1, 3, 4, 8):
        n = rng.normal(size=(k, 3))
        n[0] = (0.97, 0.1, 0.2)  # within 25 deg of e_x: t1 from e_y
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        mu = rng.uniform(0.0, 2.0, k)
        mu[-1] = 0.0
        t1, t2 = tangent_frame(n)
        assert np.array_equal(local_axes(n, mu), np.stack([n, mu[:, None] * t1, mu[:, None] * t2], axis=1))


def _both(stance, tol, monkeypatch):
    """The native refinement of ``stance`` with compiled rounds and with interpreted ones, and
    the codes the compiled rounds returned."""
    codes = []
    advance = rounds.advance

    def spy(*args):
        out = advance(*args)
        codes.append(int(out[0]))
        return out

    monkeypatch.setattr(rounds, "advance", spy)
    data = exact_data(stance)
    stol = tol / data.length
    runs = [refine.refine(data, native_oracle(data, stol), stol, 100.0 / data.length, 1e6 / data.length,
                          compiled=flag) for flag in (True, False)]
    return runs, codes


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_compiled_rounds_refine_as_the_interpreted_ones(seed, monkeypatch):
    """On random bounded stances every round runs compiled (no hand-over), and the refinement
    matches the interpreted one: the same solves and rounds, bounds below tol equal to rounding,
    and inner polygons within the bounds of each other (the directions differ only by the
    rounding of the compiled cos / sin)."""
    stance = random_stance(seed, k_range=(3, 7))
    (a, b), codes = _both(stance, 1e-6, monkeypatch)
    assert codes and codes[-1] == rounds.DONE and rounds.FALLBACK not in codes, codes
    assert len(codes) == a.rounds
    assert len(a.S.C) == len(b.S.C) and a.rounds == b.rounds
    assert a.bound <= 1e-6 / exact_data(stance).length and abs(a.bound - b.bound) <= 1e-12
    assert a.excess is not None and b.excess is None
    L = exact_data(stance).length
    A, B = (ConvexPolygon.from_points(run.inner * L) for run in (a, b))
    assert hausdorff(A, B) <= (a.bound + b.bound) * L + 1e-12


def test_a_round_that_is_not_bounded_hands_over_to_the_interpreted_rounds(monkeypatch):
    """An unbounded section (hands squeezing two facing walls, and a foot): its first round has
    recession rays, the compiled round hands over at once, and the refinement is the
    interpreted one to the bit."""
    stance = s3.Stance.from_arrays([[0.5, 0, 1.0], [-0.5, 0, 1.0], [0, 0.3, 0]],
                                   [[-1, 0, 0], [1, 0, 0], [0, 0, 1]], 0.8)
    (a, b), codes = _both(stance, 1e-6, monkeypatch)
    assert codes == [rounds.FALLBACK], codes
    assert np.isfinite(a.S.rays).any()
    assert len(a.S.C) == len(b.S.C) and a.bound == b.bound
    assert np.array_equal(a.S.C, b.S.C) and np.array_equal(a.S.outer, b.S.outer, equal_nan=True)
    E = s3.cross_section(stance, friction="exact", tol=1e-6)
    assert E.status == "unbounded" and len(E.rays)


def test_a_hand_over_in_a_later_round_carries_the_state_on(monkeypatch):
    """Two contacts at tol 1e-9 (a sliver whose bound stalls): compiled rounds, then a round that
    needs the interpreted steps (an exact scan of the gap); the interpreted rounds carry on from
    the state the compiled ones left, and the refinement is the interpreted one's (same solves,
    rounds and bound)."""
    stance = random_stance(11, k_range=(2, 4), tilt_max=70.0, mu_range=(0.05, 1.5))
    assert len(stance) == 2
    (a, b), codes = _both(stance, 1e-9, monkeypatch)
    assert rounds.FALLBACK in codes and codes.index(rounds.FALLBACK) >= 1, codes
    assert codes[:codes.index(rounds.FALLBACK)] == [rounds.CONTINUE] * codes.index(rounds.FALLBACK)
    assert len(a.S.C) == len(b.S.C) and a.rounds == b.rounds and a.bound == b.bound
    assert a.excess is None  # measured by the interpreted result, as for any hand-over
