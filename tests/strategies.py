"""Hypothesis strategies and shared assertions for the stance2d tests.

Stances come in two families:

- ``upward_stances``: every cone edge makes at most ``90 - MARGIN_DEG`` degrees with the "up"
  direction ``-f_ext`` of every wrench the test will use, so the graphical construction and the
  line sweep (which need strictly upward cones) apply;
- ``general_stances``: normals in any direction (walls, ceilings, overhangs), for the methods
  that handle every stance (the LPs of Theorem 1 and the pairwise hull).

Coordinates are drawn either on a 1 mm grid or as arbitrary floats, and angles either in whole
degrees or as arbitrary floats, so that exact degeneracies (equal heights, coincident contacts,
collinear contacts, vertical normals, mu = 0) are common while general positions still appear.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

import stance2d as s2

# Angle (deg) kept between every cone edge and the horizontal line across "up": the sweep and
# the graphical construction refuse edges at 90 deg, and edges within a fraction of a degree of
# it make the two-line intersections ill conditioned (their crossing points fly off to ~1e3 m).
MARGIN_DEG = 5.0
TILT_DEG = 75.0  # largest tilt of a normal from the vertical in the upward family
MU_MAX = 1.2
P_MAX = 0.4  # |p| of the random wrenches: |angle of f_ext from the vertical| <= 21.8 deg
Q_MAX = 0.1  # |q| (m): torque offset of the random wrenches

# LP-exact geometry: HiGHS optima are polished to their two-generator basis (strip._polish), the
# hull and the sweep are closed-form two-line intersections, so the methods agree to ~1e-13 m on
# metre-sized stances. 1e-9 m leaves four orders of margin. Edges far from the origin carry
# rounding proportional to their distance, hence the relative part (see ``close``).
TOL = 1e-9


def close(a: float, b: float, tol: float = TOL) -> bool:
    """``a`` and ``b`` agree to ``tol`` metres, relative beyond 1 m; infinities must match."""
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def assert_same_strip(a: s2.FeasibleStrip, b: s2.FeasibleStrip, tol: float = TOL, what: str = "") -> None:
    """Same emptiness and the same ``lo``/``hi`` (to ``tol``), including infinite edges."""
    label = f"{what}: {a.method} vs {b.method}" if what else f"{a.method} vs {b.method}"
    assert a.is_empty == b.is_empty, (
        f"{label}: empty {a.is_empty} vs {b.is_empty} ({a.lo}, {a.hi}) vs ({b.lo}, {b.hi})")
    if a.is_empty:
        return
    assert np.allclose(a.normal, b.normal, atol=1e-15), label
    assert close(a.lo, b.lo, tol), f"{label}: lo {a.lo!r} vs {b.lo!r} (hi {a.hi!r} vs {b.hi!r})"
    assert close(a.hi, b.hi, tol), f"{label}: hi {a.hi!r} vs {b.hi!r} (lo {a.lo!r} vs {b.lo!r})"


def assert_no_nan(strip: s2.FeasibleStrip) -> None:
    """No field of a strip is NaN (infinities are allowed: they are results)."""
    for name in ("tau_min", "tau_max", "lo", "hi"):
        assert not math.isnan(getattr(strip, name)), f"{name} is NaN in {strip!r}"
    assert np.all(np.isfinite(strip.direction)) and np.all(np.isfinite(strip.normal))
    assert not math.isnan(strip.width)


def unit_from_tilt(deg: float) -> tuple[float, float]:
    """The unit vector tilted ``deg`` degrees from the vertical towards +x."""
    r = math.radians(deg)
    return (math.sin(r), math.cos(r))


def up_angle(p: float) -> float:
    """Angle (deg, towards +x from the vertical) of ``-f_ext`` for a wrench of coordinate ``p``:
    ``f_ext = w (-p, -1)`` so ``-f_ext`` is along ``(p, 1)``."""
    return math.degrees(math.atan(p))


# ---------------------------------------------------------------- scalars


def snapped(strategy: st.SearchStrategy[float], to: float = 0.0,
            within: float = 1e-6) -> st.SearchStrategy[float]:
    """Values within ``within`` of ``to`` become exactly ``to``.

    Each method decides degenerate cases with its own tolerance (HiGHS ~1e-10, the hull 1e-12,
    the sweep 1e-14): a frictionless level contact and a wrench with ``p = 1e-12`` is a line for
    the LP and empty for the sweep. Inputs that close to a degeneracy are not a meaningful
    comparison, so the strategies produce either the exact degenerate value or a clear margin.
    """
    return strategy.map(lambda v: to if abs(v - to) < within else v)


# Positions on a 1 mm grid (coincident, level and collinear contacts are common) or on a 1 um
# grid: two contacts 7e-12 m apart squeeze with a torque of 7e-12 N m per newton, which HiGHS
# rounds to zero while the closed-form hull does not; sub-micron feet are not a stance.
xs = st.one_of(st.integers(-500, 500).map(lambda i: i / 1000.0),
               st.floats(-0.5, 0.5).map(lambda v: round(v, 6)))
ys = st.one_of(st.just(0.0), st.integers(-300, 300).map(lambda i: i / 1000.0),
               st.floats(-0.3, 0.3).map(lambda v: round(v, 6)))


def mus(high: float = MU_MAX) -> st.SearchStrategy[float]:
    """Friction coefficients in ``[0, high]`` with exact zero and round values common."""
    high = min(high, MU_MAX)
    choices = [st.just(0.0), snapped(st.floats(0.0, high))]
    rounds = [m for m in (0.1, 0.25, 0.5, 1.0) if m <= high]
    if rounds:
        choices.append(st.sampled_from(rounds))
    return st.one_of(*choices)


def angles(lo: float, hi: float) -> st.SearchStrategy[float]:
    """Angles (deg) in ``[lo, hi]``, whole degrees or arbitrary floats."""
    choices = [snapped(st.floats(lo, hi))]
    if math.ceil(lo) <= math.floor(hi):
        choices.append(st.integers(math.ceil(lo), math.floor(hi)).map(float))
    return st.one_of(*choices)


# ---------------------------------------------------------------- stances


@st.composite
def upward_contacts(draw, up_lo: float = 0.0, up_hi: float = 0.0) -> s2.Contact:
    """A contact whose cone edges are within ``90 - MARGIN_DEG`` deg of every up direction with
    angle in ``[up_lo, up_hi]`` (deg), normal tilted at most ``TILT_DEG`` from the vertical."""
    reach = 90.0 - MARGIN_DEG
    a_lo, a_hi = max(-TILT_DEG, up_hi - reach), min(TILT_DEG, up_lo + reach)
    a = draw(angles(a_lo, a_hi))
    gamma_max = min(up_lo + reach - a, a - up_hi + reach)
    mu = draw(mus(math.tan(math.radians(max(0.0, gamma_max))) * (1 - 1e-9)))
    return s2.Contact((draw(xs), draw(ys)), unit_from_tilt(a), mu)


@st.composite
def upward_stances(draw, min_k: int = 1, max_k: int = 8, up_lo: float = 0.0,
                   up_hi: float = 0.0) -> s2.Stance:
    """``min_k..max_k`` upward contacts on uneven terrain (see ``upward_contacts``)."""
    k = draw(st.integers(min_k, max_k))
    contacts = [draw(upward_contacts(up_lo, up_hi)) for _ in range(k)]
    if k >= 2 and draw(st.booleans()):
        # make a degeneracy likely: copy the height, or the whole position, of another contact
        i, j = draw(st.integers(0, k - 1)), draw(st.integers(0, k - 1))
        c = contacts[j]
        pos = contacts[i].position.copy() if draw(st.booleans()) else (c.position[0], contacts[i].position[1])
        contacts[j] = s2.Contact(pos, c.normal, c.mu)
    return s2.Stance(contacts)


@st.composite
def general_contacts(draw) -> s2.Contact:
    """A contact with a normal in any direction (walls, ceilings) and any mu in [0, 1.2]."""
    a = draw(angles(-180.0, 180.0))
    return s2.Contact((draw(xs), draw(ys)), unit_from_tilt(a), draw(mus()))


@st.composite
def general_stances(draw, min_k: int = 1, max_k: int = 8) -> s2.Stance:
    k = draw(st.integers(min_k, max_k))
    return s2.Stance([draw(general_contacts()) for _ in range(k)])


# ---------------------------------------------------------------- wrenches

ps = st.one_of(st.just(0.0), snapped(st.floats(-P_MAX, P_MAX)))
qs = st.one_of(st.just(0.0), st.floats(-Q_MAX, Q_MAX))
weights = st.one_of(st.just(1.0), st.floats(0.1, 1000.0))


@st.composite
def wrenches(draw, p_lo: float = -P_MAX, p_hi: float = P_MAX) -> s2.Wrench:
    """A wrench near gravity: ``(p, q)`` with ``p`` in ``[p_lo, p_hi]``, ``|q| <= Q_MAX``."""
    p = draw(st.one_of(st.just(0.0), snapped(st.floats(p_lo, p_hi)))) if p_lo <= 0 <= p_hi else draw(
        st.floats(p_lo, p_hi))
    return s2.Wrench.from_pq(p, draw(qs), draw(weights))


@st.composite
def upward_cases(draw, min_k: int = 1, max_k: int = 8) -> tuple[s2.Stance, s2.Wrench]:
    """A random wrench near gravity and an upward stance for it."""
    w = draw(wrenches())
    a = up_angle(w.pq[0])
    return draw(upward_stances(min_k, max_k, a, a)), w


@st.composite
def wrench_boxes(draw, k_max: float = 0.3, n_max: float = 0.05, contain_origin: bool = True) -> s2.WrenchBox:
    """A box ``[k1, k2] x [n1, n2]`` (containing (0, 0) when ``contain_origin``)."""
    # snapped: a box edge at p = 1e-10 tilts f_ext by 1e-10 rad, a degeneracy each method
    # decides with its own tolerance (see ``snapped``)
    def k(lo, hi):
        return draw(snapped(st.floats(lo, hi)))
    if contain_origin:
        k1, k2 = -k(0, k_max), k(0, k_max)
        n1, n2 = -k(0, n_max), k(0, n_max)
    else:
        k1, k2 = sorted((k(-k_max, k_max), k(-k_max, k_max)))
        n1, n2 = sorted((k(-n_max, n_max), k(-n_max, n_max)))
    return s2.WrenchBox((k1, k2), (n1, n2))


def stance_from(rows) -> s2.Stance:
    """``[(x, y, tilt_deg, mu), ...]`` as a stance (normals by tilt from the vertical)."""
    return s2.Stance([s2.Contact((x, y), unit_from_tilt(t), m) for x, y, t, m in rows])
