"""Fuzzing the public API of stance2d and stance3d (issue 19): nothing but a certified answer or a
named refusal, at any scale.

Three families of examples:

* **invalid arguments**: every argument of every public function, one at a time, gets NaN, inf,
  wrong shapes and types and out-of-range numbers (``BAD``) while the others stay valid. The
  call must either succeed with no NaN anywhere in its result (a bad-looking value can be a
  valid one: -1 is a fine coordinate) or raise :class:`StanceError` whose message names the
  argument (or :class:`SolverError`). Anything else (a TypeError, numpy's own ValueError) fails.
* **degenerate stances**: coincident and collinear contacts, 1 and 30 contacts, walls, tilted
  coplanar soles, near-horizontal, horizontal and downward normals, mu from 0 to ``MU_MAX``,
  sizes from 1e-4 to 1e6 m and offsets to 1e6 m. The three polyhedral methods must agree, the
  section of a translated stance must be the section translated, the section of a scaled stance
  the section scaled, and the LP oracle must agree with the region inside and outside; in 2D the
  LPs of Theorem 1, the pairwise hull, the sweep and the graphical construction must agree.
* **exact cones**: a few small stances, moved far away: the certified bounds nest with the
  polyhedral sections.

Tolerances are relative: ``TOL`` (1e-9, the methods' own certified accuracy) of the problem's
size (its extent about its own centre, at least 1 m) plus ``ROUNDING`` (1e-13) of its distance
from the origin, the rounding of the coordinates themselves.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections import Counter

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, example, given, settings
from hypothesis import strategies as st
from strategies import assert_same_strip
from strategies import wrench_boxes as wrench_boxes2
from strategies3d import assert_well_formed, unit_normal

import stance2d as s2
import stance3d as s3
from stance2d import MU_MAX, ConvexPolygon, SolverError, StanceError

TOL = 1e-9
ROUNDING = 1e-13
# derandomized like the rest of the suite; no shrinking: a failure is reported as drawn, since
# shrinking these examples (each a dozen sections) can take minutes
FUZZ = settings(deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow],
                phases=[Phase.explicit, Phase.generate])
METHODS = ("shadow", "vertex-enumeration", "projection")
# how often each check ran, so that the last test can assert that none was silently skipped
RAN: Counter = Counter()

# ------------------------------------------------------------------ no NaN anywhere


def assert_no_nan(obj: object, where: str = "result", depth: int = 0) -> None:
    """No float in ``obj`` (arrays, numbers, polygons, strips, tuples, dataclasses) is NaN.
    ``ExactSection.points`` is NaN by design where a direction has no certified point."""
    if depth > 4 or obj is None or isinstance(obj, str | bool | int):
        return
    if isinstance(obj, float | np.floating):
        assert not math.isnan(obj), where
    elif isinstance(obj, np.ndarray):
        if obj.dtype.kind in "fc":
            assert not np.any(np.isnan(obj)), where
    elif isinstance(obj, dict):
        for k, v in obj.items():
            assert_no_nan(v, f"{where}[{k!r}]", depth + 1)
    elif isinstance(obj, list | tuple):
        for i, v in enumerate(obj):
            assert_no_nan(v, f"{where}[{i}]", depth + 1)
    elif dataclasses.is_dataclass(obj):
        for f in dataclasses.fields(obj):
            if isinstance(obj, s3.ExactSection) and f.name in ("points", "forces", "modes"):
                continue
            assert_no_nan(getattr(obj, f.name), f"{where}.{f.name}", depth + 1)
    if isinstance(obj, ConvexPolygon):
        assert not math.isnan(obj.area), f"{where}.area"


# ------------------------------------------------------------------ invalid arguments

BAD = st.one_of(
    st.sampled_from([np.nan, np.inf, -np.inf, None, "x", "", [], {}, (), -1.0, 0.0, -1e300, 1e300,
                     1e9, True, 3 + 1j, [np.nan, 0.0], [0.0, np.inf], [np.nan, 0.0, 0.0],
                     [1.0, 2.0, 3.0, 4.0],
                     [[1.0, 2.0], [3.0]], [["a", "b"]], np.zeros((2, 2, 2)), np.full((2, 2), np.nan),
                     np.eye(3) * 2, object()]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=4),
    st.lists(st.lists(st.floats(-1e3, 1e3) | st.just(np.nan), min_size=1, max_size=4),
             min_size=1, max_size=3),
    st.text(max_size=3),
)

SQ = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]]
UP3 = [[0.0, 0.0, 1.0]] * 4
ST3 = s3.Stance.from_arrays(SQ, UP3, 0.5)
ST2 = s2.Stance([((0.0, 0.0), (0.0, 1.0), 0.5), ((1.0, 0.1), (0.1, 1.0), 0.4),
                 ((0.4, 0.3), (-0.2, 1.0), 0.6)])
POLY = ConvexPolygon.from_points([[0.0, 0.0], [1.0, 0.0], [0.3, 0.8]])
STRIP = s2.feasible_strip(ST2)
BOX = s2.WrenchBox.symmetric(0.1, 0.01)
SECTION = s3.cross_section(ST3)
SMALL3 = s3.Stance([((0, 0, 0), (0, 0, 1), 0.5), ((0.4, 0, 0), (0, 0, 1), 0.5),
                    ((0, 0.4, 0), (0, 0, 1), 0.5)])

# (what, call with the bad value, a regex the message must contain)
TARGETS = [
    # 2D contacts and stances
    ("Contact.position", lambda v: s2.Contact(v, (0, 1), 0.5), r"position"),
    ("Contact.normal", lambda v: s2.Contact((0, 0), v, 0.5), r"normal"),
    ("Contact.mu", lambda v: s2.Contact((0, 0), (0, 1), v), r"mu"),
    ("Stance.contacts", lambda v: s2.Stance(v), r"contact"),
    ("Stance.contact", lambda v: s2.Stance([((0, 0), (0, 1), 0.5), v]), r"contact 1"),
    ("Stance.from_arrays.positions", lambda v: s2.Stance.from_arrays(v, [[0, 1]] * 2, 0.5), r"position"),
    ("Stance.from_arrays.normals", lambda v: s2.Stance.from_arrays([[0, 0], [1, 0]], v, 0.5), r"normal"),
    ("Stance.from_arrays.mu", lambda v: s2.Stance.from_arrays([[0, 0], [1, 0]], [[0, 1]] * 2, v), r"mu"),
    ("Stance.transformed.rotation", lambda v: ST2.transformed(v), r"rotation"),
    ("Stance.transformed.translation", lambda v: ST2.transformed(0.1, v), r"translation"),
    ("Stance.subset", lambda v: ST2.subset(v), r"indices|index|contact"),
    # wrenches
    ("Wrench.force", lambda v: s2.Wrench(v, 0.0), r"force"),
    ("Wrench.torque", lambda v: s2.Wrench((0, -1), v), r"torque"),
    ("Wrench.gravity", lambda v: s2.Wrench.gravity(v), r"weight"),
    ("Wrench.from_pq.p", lambda v: s2.Wrench.from_pq(v, 0.0), r"\bp\b"),
    ("Wrench.from_pq.q", lambda v: s2.Wrench.from_pq(0.0, v), r"\bq\b"),
    ("Wrench.from_pq.weight", lambda v: s2.Wrench.from_pq(0.0, 0.0, v), r"weight"),
    ("WrenchBox.kappa", lambda v: s2.WrenchBox(v, (-0.01, 0.01)), r"kappa"),
    ("WrenchBox.nu", lambda v: s2.WrenchBox((-0.1, 0.1), v), r"\bnu\b"),
    ("WrenchBox.symmetric.kappa", lambda v: s2.WrenchBox.symmetric(v, 0.01), r"kappa"),
    ("WrenchPolygon.vertices", lambda v: s2.WrenchPolygon(v), r"vertices"),
    # 2D strips and regions
    ("feasible_strip.stance", lambda v: s2.feasible_strip(v), r"stance"),
    ("feasible_strip.wrench", lambda v: s2.feasible_strip(ST2, v), r"wrench"),
    ("essential_contacts.stance", lambda v: s2.essential_contacts(v), r"stance"),
    ("essential_contacts.wrench", lambda v: s2.essential_contacts(ST2, v), r"wrench"),
    ("hull_strip.stance", lambda v: s2.hull_strip(v), r"stance"),
    ("hull_strip.wrench", lambda v: s2.hull_strip(ST2, v), r"wrench"),
    ("hull_strip.tol", lambda v: s2.hull_strip(ST2, None, v), r"tol"),
    ("line_sweep.stance", lambda v: s2.line_sweep(v), r"stance"),
    ("line_sweep.wrench", lambda v: s2.line_sweep(ST2, v), r"wrench"),
    ("pairwise_strip.i", lambda v: s2.pairwise_strip(ST2, v, 1), r"\bi\b"),
    ("pairwise_strip.j", lambda v: s2.pairwise_strip(ST2, 0, v), r"\bj\b"),
    ("pairwise_strip.wrench", lambda v: s2.pairwise_strip(ST2, 0, 1, v), r"wrench"),
    ("pairwise_strip.method", lambda v: s2.pairwise_strip(ST2, 0, 1, None, v), r"method"),
    ("robust_region.stance", lambda v: s2.robust_region(v, BOX), r"stance"),
    ("robust_region.W", lambda v: s2.robust_region(ST2, v), r"\bW\b"),
    ("robust_region.method", lambda v: s2.robust_region(ST2, BOX, v), r"method"),
    ("is_feasible.com", lambda v: s2.is_feasible(ST2, v), r"com"),
    ("is_feasible.wrench", lambda v: s2.is_feasible(ST2, (0.4, 0.2), v), r"wrench"),
    ("balancing_forces.com", lambda v: s2.balancing_forces(ST2, v), r"com"),
    ("balancing_forces.stance", lambda v: s2.balancing_forces(v, (0.4, 0.2)), r"stance"),
    ("is_robust.com", lambda v: s2.is_robust(ST2, v, BOX), r"com"),
    ("is_robust.W", lambda v: s2.is_robust(ST2, (0.4, 0.2), v), r"\bW\b"),
    ("FeasibleStrip.contains.points", lambda v: STRIP.contains(v), r"points"),
    ("FeasibleStrip.contains.tol", lambda v: STRIP.contains((0.4, 0.2), v), r"tol"),
    ("FeasibleStrip.shifted", lambda v: STRIP.shifted(v), r"delta"),
    # polygons
    ("ConvexPolygon.from_points", lambda v: ConvexPolygon.from_points(v), r"points"),
    ("ConvexPolygon.from_halfplanes.normals", lambda v: ConvexPolygon.from_halfplanes(v, [1.0, 1.0]),
     r"normals"),
    ("ConvexPolygon.from_halfplanes.offsets",
     lambda v: ConvexPolygon.from_halfplanes([[1, 0], [0, 1], [-1, -1]], v), r"offsets"),
    ("ConvexPolygon.from_halfplanes.tol",
     lambda v: ConvexPolygon.from_halfplanes([[1, 0], [0, 1], [-1, -1]], [1, 1, 0], v), r"tol"),
    ("ConvexPolygon.contains.points", lambda v: POLY.contains(v), r"points"),
    ("ConvexPolygon.contains.tol", lambda v: POLY.contains((0.3, 0.3), v), r"tol"),
    ("ConvexPolygon.distance", lambda v: POLY.distance(v), r"points"),
    ("ConvexPolygon.support", lambda v: POLY.support(v), r"direction"),
    ("ConvexPolygon.hausdorff", lambda v: POLY.hausdorff(v), r"other"),
    ("ConvexPolygon.intersection", lambda v: POLY.intersection(v), r"other"),
    ("ConvexPolygon.translated", lambda v: POLY.translated(v), r"offset"),
    ("ConvexPolygon.transformed.matrix", lambda v: POLY.transformed(v), r"matrix"),
    ("ConvexPolygon.transformed.offset", lambda v: POLY.transformed(np.eye(2), v), r"offset"),
    # 3D contacts and stances
    ("s3.Contact.position", lambda v: s3.Contact(v, (0, 0, 1), 0.5), r"position"),
    ("s3.Contact.normal", lambda v: s3.Contact((0, 0, 0), v, 0.5), r"normal"),
    ("s3.Contact.mu", lambda v: s3.Contact((0, 0, 0), (0, 0, 1), v), r"mu"),
    ("s3.Contact.generators", lambda v: s3.Contact((0, 0, 0), (0, 0, 1), 0.5, v), r"generator"),
    ("s3.Stance.contacts", lambda v: s3.Stance(v), r"contact"),
    ("s3.Stance.contact", lambda v: s3.Stance([((0, 0, 0), (0, 0, 1), 0.5), v]), r"contact 1"),
    ("s3.Stance.from_arrays.positions", lambda v: s3.Stance.from_arrays(v, UP3, 0.5), r"position"),
    ("s3.Stance.from_arrays.normals", lambda v: s3.Stance.from_arrays(SQ, v, 0.5), r"normal"),
    ("s3.Stance.from_arrays.mu", lambda v: s3.Stance.from_arrays(SQ, UP3, v), r"mu"),
    ("s3.Stance.from_arrays.generators", lambda v: s3.Stance.from_arrays(SQ, UP3, 0.5, v), r"generator"),
    ("s3.Stance.transformed.rotation", lambda v: ST3.transformed(v), r"rotation"),
    ("s3.Stance.transformed.translation", lambda v: ST3.transformed(None, v), r"translation"),
    ("s3.Stance.generators.edges", lambda v: ST3.generators(v), r"edges"),
    ("s3.Stance.generators.cone", lambda v: ST3.generators(8, v), r"cone"),
    ("s3.Wrench3.force", lambda v: s3.Wrench3(v), r"force"),
    ("s3.Wrench3.torque", lambda v: s3.Wrench3((0, 0, -1), v), r"torque"),
    # 3D sections and friends
    ("cross_section.stance", lambda v: s3.cross_section(v), r"stance"),
    ("cross_section.friction", lambda v: s3.cross_section(ST3, friction=v), r"friction"),
    ("cross_section.edges", lambda v: s3.cross_section(ST3, edges=v), r"edges"),
    ("cross_section.cone", lambda v: s3.cross_section(ST3, cone=v), r"cone"),
    ("cross_section.method", lambda v: s3.cross_section(ST3, method=v), r"method"),
    ("cross_section.wrench", lambda v: s3.cross_section(ST3, wrench=v), r"wrench"),
    ("cross_section.tol", lambda v: s3.cross_section(ST3, method="projection", tol=v), r"tol"),
    ("cross_section.vertex.edges", lambda v: s3.cross_section(ST3, method="vertex-enumeration", edges=v),
     r"edges"),
    ("cross_section.exact.solver", lambda v: s3.cross_section(SMALL3, friction="exact", solver=v, tol=1e-3),
     r"solver"),
    ("cross_sections.stances", lambda v: s3.cross_sections(v), r"stance"),
    ("cross_sections.stance", lambda v: s3.cross_sections([ST3, v]), r"stance"),
    ("cross_sections.edges", lambda v: s3.cross_sections([ST3], edges=v), r"edges"),
    ("cross_sections.wrench", lambda v: s3.cross_sections([ST3], wrench=v), r"wrench"),
    ("CrossSection.to_world.points", lambda v: SECTION.to_world(v), r"points"),
    ("CrossSection.to_world.height", lambda v: SECTION.to_world((0.5, 0.5), v), r"height"),
    ("CrossSection.from_world", lambda v: SECTION.from_world(v), r"points"),
    ("support_polygon.stance", lambda v: s3.support_polygon(v), r"stance"),
    ("margin.stance", lambda v: s3.margin(v, (0.5, 0.5)), r"stance"),
    ("margin.com", lambda v: s3.margin(ST3, v), r"com"),
    ("margin.friction", lambda v: s3.margin(ST3, (0.5, 0.5), friction=v), r"friction"),
    ("polygon_margin.points", lambda v: s3.polygon_margin(POLY, v), r"points"),
    ("is_feasible3.stance", lambda v: s3.is_feasible(v, (0.5, 0.5)), r"stance"),
    ("is_feasible3.com", lambda v: s3.is_feasible(ST3, v), r"com"),
    ("is_feasible3.wrench", lambda v: s3.is_feasible(ST3, (0.5, 0.5), v), r"wrench"),
    ("is_feasible3.edges", lambda v: s3.is_feasible(ST3, (0.5, 0.5), None, v), r"edges"),
    ("is_feasible3.cone", lambda v: s3.is_feasible(ST3, (0.5, 0.5), None, 8, v), r"cone"),
    ("balancing_forces3.com", lambda v: s3.balancing_forces(ST3, v), r"com"),
    ("balancing_forces3.wrench", lambda v: s3.balancing_forces(ST3, (0.5, 0.5), v), r"wrench"),
    ("compare_friction.stance", lambda v: s3.compare_friction(v), r"stance"),
    ("compare_friction.edges", lambda v: s3.compare_friction(SMALL3, v, tol=1e-3), r"edges"),
    ("compare_friction.tol", lambda v: s3.compare_friction(SMALL3, (4,), tol=v), r"tol"),
]
# calls whose bad value, when it happens to be valid, starts an exact-cone computation: only
# the values below (cheap to refuse or small tolerances that converge fast) are tried
EXPENSIVE = {"cross_section.exact.solver", "compare_friction.edges", "compare_friction.tol"}
CHEAP_BAD = st.sampled_from([np.nan, np.inf, -1.0, 0.0, None, "x", [], [3, np.nan], [[4]], object()])


def _check_call(what: str, call, pattern: str, value: object) -> None:
    try:
        result = call(value)
    except StanceError as exc:
        assert re.search(pattern, str(exc)), f"{what}({value!r}): the message names no argument: {exc}"
        RAN["bad: refused"] += 1
        return
    except SolverError:
        return
    assert_no_nan(result, f"{what}({value!r})")
    RAN["bad: accepted"] += 1


@settings(FUZZ, max_examples=500)
@given(target=st.sampled_from([t for t in TARGETS if t[0] not in EXPENSIVE]), value=BAD)
def test_every_bad_argument_is_refused_by_name(target, value):
    _check_call(*target, value)


@settings(FUZZ, max_examples=12)
@given(target=st.sampled_from([t for t in TARGETS if t[0] in EXPENSIVE]), value=CHEAP_BAD)
def test_bad_arguments_of_exact_calls_are_refused_by_name(target, value):
    _check_call(*target, value)


def test_every_target_is_fuzzed_with_nan():
    """Every row of the table, once, with NaN and with a wrong type: the sampled test above
    covers values, this one makes sure no target is skipped."""
    for what, call, pattern in TARGETS:
        for value in (np.nan, object()):
            _check_call(what, call, pattern, value)


# ------------------------------------------------------------------ degenerate 3D stances

SIZES = (1e-4, 1e-2, 1.0, 1e2, 1e4, 1e6)
OFFSETS = (0.0, 1.0, 1e3, 1e6)
MUS = st.one_of(st.sampled_from([0.0, 0.05, 0.3, 0.6, 1.2, 10.0, 1e3, MU_MAX]), st.floats(0.05, 2.0))
# tilts from the vertical (deg): upright, steep, near-horizontal, horizontal (walls), downward
TILTS = st.one_of(st.sampled_from([0.0, 10.0, 30.0, 60.0, 85.0, 89.0, 90.0, 100.0, 135.0, 180.0]),
                  st.floats(0.0, 180.0).map(lambda v: round(v, 1)))
AZIMUTHS = st.one_of(st.sampled_from([0.0, 90.0, 180.0, -90.0]), st.integers(-180, 180).map(float))
KINDS = ("random", "coincident", "collinear", "sole", "two soles", "walls", "single", "many")


@st.composite
def unit_stances3(draw, kinds: tuple[str, ...] = KINDS) -> tuple[str, np.ndarray, np.ndarray, np.ndarray]:
    """A degenerate stance of size about 1 m: kind, positions ``(k, 3)``, normals, mu."""
    kind = draw(st.sampled_from(kinds))
    coord = st.integers(-500, 500).map(lambda i: i / 1000.0)

    def point():
        return [draw(coord), draw(coord), draw(st.one_of(st.just(0.0), coord))]

    def normal():
        return unit_normal(draw(TILTS), draw(AZIMUTHS))

    if kind in ("sole", "two soles"):
        soles = 1 if kind == "sole" else 2
        pos, nor = [], []
        for _ in range(soles):
            n = unit_normal(draw(st.sampled_from([0.0, 5.0, 20.0, 45.0])), draw(AZIMUTHS))
            t1 = np.cross(n, [0.0, 1.0, 0.0] if abs(n[0]) > 0.9 else [1.0, 0.0, 0.0])
            t1 /= np.linalg.norm(t1)
            t2 = np.cross(n, t1)
            c = np.array(point())
            a, b = draw(st.sampled_from([0.1, 0.2])), draw(st.sampled_from([0.05, 0.1]))
            for sa, sb in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
                pos.append(c + sa * a * t1 + sb * b * t2)
                nor.append(n)
        pos, nor = np.array(pos), np.array(nor)
    elif kind == "walls":
        x = draw(st.sampled_from([0.3, 0.5]))
        pos = [[-x, 0.0, 0.5], [x, 0.0, 0.5]]
        nor = [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]
        for _ in range(draw(st.integers(0, 2))):
            pos.append(point())
            nor.append(normal())
        pos, nor = np.array(pos), np.array(nor)
    else:
        k = {"single": 1, "many": 30}.get(kind) or draw(st.integers(2, 5))
        if kind == "coincident":
            pos = np.tile(point(), (k, 1))
        elif kind == "collinear":
            a, b = np.array(point()), np.array(point())
            pos = a + np.array([draw(st.integers(-3, 3)) / 3.0 for _ in range(k)])[:, None] * (b - a)
        else:
            pos = np.array([point() for _ in range(k)])
        nor = np.array([normal() for _ in range(k)])
    mu = np.array([draw(MUS) for _ in range(len(pos))])
    if draw(st.booleans()):
        mu[:] = mu[0]
    return kind, pos, nor, mu


def _size(R: ConvexPolygon, centre: np.ndarray) -> float:
    if R.is_empty:
        return 0.0
    pts = R.vertices if len(R.vertices) else R.anchors
    return float(np.abs(pts - centre).max(initial=0.0))


def _tol(stance_pos: np.ndarray, frame_centre: np.ndarray, *regions: ConvexPolygon) -> float:
    """``TOL`` of the problem's size plus ``ROUNDING`` of its distance from the origin."""
    size = max([1.0, float(np.abs(stance_pos - stance_pos.mean(axis=0)).max())]
               + [_size(R, frame_centre) for R in regions])
    return TOL * size + ROUNDING * float(np.abs(stance_pos).max())


def assert_same(a: ConvexPolygon, b: ConvexPolygon, tol: float, what: str) -> None:
    assert a.is_empty == b.is_empty, (what, a, b)
    if a.is_empty:
        return
    assert a.is_bounded == b.is_bounded, (what, a, b)
    d = a.hausdorff(b)
    assert d <= tol, (what, d, tol, a, b)


def _sections(stance: s3.Stance, methods=METHODS, edges: int = 4) -> dict:
    out = {}
    for m in methods:
        try:
            out[m] = s3.cross_section(stance, method=m, edges=edges)
        except SolverError as exc:  # a named solver failure is an allowed answer, never wrong
            out[m] = exc
    return out


def _scaled(R: ConvexPolygon, c: float) -> ConvexPolygon:
    if R.is_empty:
        return R
    return ConvexPolygon.from_halfplanes(R.normals, R.offsets * c)


_LINE = np.array([[0.0, 0.0, 0.0], [0.3, 0.1, 0.0], [-0.6, -0.2, 0.0]])
_SPREAD = _LINE + np.array([[0.0, 0.0, 0.0], [0.0, 0.3, 0.1], [0.2, -0.4, 0.0]])
_TILTED = np.array([unit_normal(a, b) for a, b in ((10.0, 0.0), (30.0, 120.0), (60.0, -120.0))])
# a line section 1 km away, whose normals the rays' rounding left 1e-13 rad off perpendicular: the
# shadow once found both unbounded and called the line the plane (the suite's draw, rebuilt)
_FAR_LINE = np.array([-0.464, -0.34, 0.32]) + np.array([0.0, 1 / 3, 2 / 3])[:, None] * np.array(
    [0.086, 0.469, -0.32])
_FAR_LINE_NORMALS = np.array([unit_normal(a, b) for a, b in ((10.0, 0.0), (123.9, 90.0), (85.0, 55.0))])


# contacts collinear to the rounding of 1 m (a 0.1 mm line 1 m away, solved in units of its size):
# the section is a ray, whose two lines the shadow and the projection found 7e-12 rad from
# opposite, with offsets of 1e-12 that the half-plane intersection took for a gap (empty)
_RAY_A, _RAY_B = np.array([0.052, 0.0, 0.0]), np.array([0.138, -0.191, 0.0])
_RAY = _RAY_A + np.array([1 / 3, -1 / 3, -1 / 3, -1.0])[:, None] * (_RAY_B - _RAY_A)
_RAY_NORMALS = np.array([unit_normal(a, b) for a, b in ((2.0, -90.0), (135.0, -16.0), (151.6, 176.0),
                                                        (151.6, -90.0))])
_PAIR = np.array([[-0.11, 0.006, 0.0], [-0.11, 0.006, 0.0]]) + np.array([0.0, -1.0])[:, None] * (
    np.array([0.2, 0.499, -0.499]) - np.array([-0.11, 0.006, 0.0]))
_PAIR_NORMALS = np.array([unit_normal(135.7, 0.0), unit_normal(90.5, 90.0)])

# three contacts on a line, 1000 km long: the simplex swept from a supporting line at its vertex
# to opposite rays and reported the half-plane behind that line, not the line
_KM_A, _KM_B = np.array([-0.368, 0.296, 0.0]), np.array([-0.368, -0.061, 0.0])
_KM_LINE = _KM_A + np.array([-1.0, -1 / 3, 0.0])[:, None] * (_KM_B - _KM_A)
_KM_NORMALS = np.array([unit_normal(a, b) for a, b in ((0.0, -180.0), (85.0, 180.0), (68.4, 43.0))])

# a line section 1 km away whose recession ray HiGHS found 1e-13 along a normal: the projection's
# LP in that normal came back unbounded and it reported the half-plane (the oracle: the line)
_HALF_A, _HALF_B = np.array([-0.169, -0.049, -0.066]), np.array([-0.646, -0.04, -0.132])
_HALF = _HALF_A + np.array([-2 / 3, -1.0, 1.0])[:, None] * (_HALF_B - _HALF_A)
_HALF_NORMALS = np.array([unit_normal(a, b) for a, b in ((135.0, 180.0), (1.1, -58.0), (0.0, -180.0))])

# contacts 1e6 m out moved back, collinear only to 1.5e-10 m: scaled by 10, the recession rays lean
# 7e-11 rad towards one side (a line by the 1e-9 rule and by the oracle, which refuses points 1e-7 m
# off it), and the shadow and the projection reported the half-plane their LPs found unbounded
_MM_A, _MM_B = np.array([-0.318, 0.42, 0.297]), np.array([0.238, 0.047, 0.0])
_MM_LINE = _MM_A + np.array([-2 / 3, 1 / 3, 1.0])[:, None] * (_MM_B - _MM_A)
_MM_NORMALS = np.array([unit_normal(a, b) for a, b in ((0.1, 0.0), (60.0, 148.0), (100.0, 128.0))])

# three collinear contacts 1 cm long 1 m away: the simplex's backward sweep stopped 0.13 rad early
# on an edge direction that is no recession ray, and the ray section became a wedge the oracle
# refuses (its end rays are now checked, and a failed check falls back to the projection)
_WEDGE_A, _WEDGE_B = np.array([0.037, -0.436, 0.0]), np.array([-0.097, 0.001, 0.0])
_WEDGE = _WEDGE_A + np.array([-2 / 3, 1.0, -2 / 3])[:, None] * (_WEDGE_B - _WEDGE_A)
_WEDGE_NORMALS = np.array([unit_normal(a, b) for a, b in ((179.0, 108.0), (0.0, -180.0), (85.0, -125.0))])

# five collinear contacts 0.1 mm long 1e6 m out (a segment to rounding): vertex enumeration's sliver
# polygon turned by -2.4e-9 rad at a vertex and the rescaling's checked constructor raised a
# StanceError (the caller's bad input) for it; now a named SolverError (ill-conditioned)
_SLIVER_A, _SLIVER_B = np.array([0.156, -0.436, 0.0]), np.array([-0.446, 0.151, 0.0])
_SLIVER = _SLIVER_A + np.array([0.0, -1.0, -2 / 3, 1.0, 2 / 3])[:, None] * (_SLIVER_B - _SLIVER_A)
_SLIVER_NORMALS = np.array([unit_normal(a, b) for a, b in
                            ((0.0, -180.0), (10.0, 90.0), (10.0, 0.0), (10.0, 0.0), (0.0, -180.0))])

# three contacts on a 1 m line 1 km away (moved back: collinear to 1e-13 m), cones of mu 1000: the
# shadow's LP across the line was unbounded only by rounding, its ray cone's best point 4e-19 long,
# which normalised pointed anywhere (a noise ray), and the line became a half-plane
_NOISE_A, _NOISE_B = np.array([0.088, 0.147, -0.131]), np.array([-0.21, 0.111, 0.088])
_NOISE = _NOISE_A + np.array([-2 / 3, -2 / 3, 0.0])[:, None] * (_NOISE_B - _NOISE_A)
_NOISE_NORMALS = np.array([unit_normal(a, b) for a, b in ((0.0, 0.0), (10.0, 3.0), (1.0, 0.0))])

# the same line with other normals: the shadow's two supports across the line came from separate
# LPs and overlapped by 3.7e-13 m (a line within the intersection's 1e-12 tolerance), an empty
# strip once the section is scaled by 1000 (the suite's scaling check re-intersects its lines)
_OVERLAP_A = np.array([0.436, 0.147, -0.131])
_OVERLAP = _OVERLAP_A + np.array([-2 / 3, 1 / 3, 0.0])[:, None] * (_NOISE_B - _OVERLAP_A)
_OVERLAP_NORMALS = np.array([unit_normal(a, b) for a, b in ((1.0, -4.0), (10.0, -90.0), (1.0, -124.0))])

# and again: the 1000 m stance's line (solved in units of 256 m) had offsets overlapping by 1.7e-10
# m, beyond ConvexPolygon.distance's 1e-12 of its 135 m offsets, so no foot on either line was in
# the set and the distance from its own anchors was infinite
_FAR_FEET = _NOISE_A + np.array([-2 / 3, 1 / 3, 0.0])[:, None] * (_NOISE_B - _NOISE_A)
_FAR_FEET_NORMALS = np.array([unit_normal(a, b) for a, b in ((0.0, 0.0), (10.0, 3.0), (1.0, -124.0))])

# four contacts 0.1 mm apart 1e6 m out (moved back: collinear to 1e-10 m): the projection's ray LP
# across the line found a ray 3e-11 long in the unit problem, whose direction is noise, and the
# line became a half-plane (the oracle refuses points off the line on either side)
_TINY_A, _TINY_B = np.array([0.107, -0.042, -0.465]), np.array([0.439, 0.38, -0.224])
_TINY = _TINY_A + np.array([1 / 3, -2 / 3, 0.0, -2 / 3])[:, None] * (_TINY_B - _TINY_A)
_TINY_NORMALS = np.array([unit_normal(a, b) for a, b in ((20.0, 90.0), (90.0, 90.0), (135.0, 0.0),
                                                         (0.6, -159.0))])

# five contacts 0.1 mm apart 1 km out (moved back: collinear to 1e-9 of their size): HiGHS found the
# LPs of the line's normals unbounded, cdd's line failed vertex enumeration's check, and the exact
# double description of the rounded input, the whole plane, passed it in its place
_PLANE_A, _PLANE_B = np.array([-0.196, -0.292, 0.0]), np.array([0.177, -0.287, 0.0])
_PLANE = _PLANE_A + np.array([2 / 3, -2 / 3, 1.0, 1.0, -2 / 3])[:, None] * (_PLANE_B - _PLANE_A)
_PLANE_NORMALS = np.array([unit_normal(a, b) for a, b in ((52.1, -90.0), (169.3, -118.0), (0.0, 180.0),
                                                          (135.0, -90.0), (85.0, 90.0))])
_PLANE_MU = np.array([1e3, 0.3730196703104454, 0.05, 1.7621282408660186, 1e3])

# five collinear contacts 1 m long 1e6 m out (moved back: collinear to 1e-10 m): a 9 cm segment
# section, a sliver 1e-11 m wide to the shadow, whose corners dropped its far end (a sliver's end
# turns back, with a sine as small as a flat vertex's) and kept 2.5 mm of it; then its vertices
# 60 um apart, 3e-11 of its size off their neighbours' line, left a sliver whose edge lines
# intersected again are unbounded
_SEG_A, _SEG_B = np.array([-0.274, 0.1, -0.337]), np.array([-0.052, -0.274, -0.337])
_SEG = _SEG_A + np.array([2 / 3, 2 / 3, -2 / 3, 0.0, 0.0])[:, None] * (_SEG_B - _SEG_A)
_SEG_NORMALS = np.array([unit_normal(a, b) for a, b in ((30.0, 3.0), (2.3, 175.0), (85.0, 97.0),
                                                        (52.2, 175.0), (88.1, 97.0))])

# four contacts 0.1 mm apart 1 km out (collinear to 1e-9 of their size): the shadow's rays were
# 4.3e-9 rad from opposite, a wedge by its angles (the sweep then a half-plane), a line by their
# gain across it (5e-10 of the scale), the projection's test; the shadow now defers to it
_EDGE_A, _EDGE_B = np.array([0.165, 0.151, -0.002]), np.array([0.349, 0.5, 0.0])
_EDGE = _EDGE_A + np.array([-1 / 3, -2 / 3, -2 / 3, 2 / 3])[:, None] * (_EDGE_B - _EDGE_A)
_EDGE_NORMALS = np.array([unit_normal(a, b) for a, b in ((122.8, 180.0), (177.7, -22.0), (85.0, -24.0),
                                                         (90.0, 90.0))])

# three contacts on a line 1000 km long at the origin: the line section, a strip 1.9e-16 wide in
# units of its size, was moved back to the world with normals opposite only to rounding, and its
# offsets (1e-10 m: the line passes near the origin) overlapped by 7.5e-11 m, which intersecting
# its half-planes again calls empty
_MEGA_A = np.array([0.128, -0.029, 0.336])
_MEGA = _MEGA_A + np.array([0.0, 0.0, -2 / 3, 0.0])[:, None] * (np.array([0.0, 0.0, 0.336]) - _MEGA_A)
_MEGA_NORMALS = np.array([unit_normal(a, b) for a, b in ((0.0, 180.0), (0.0, 180.0), (79.5, 180.0),
                                                         (85.5, 90.0))])


@settings(FUZZ, max_examples=50)
@example(case=("collinear", _LINE, np.tile([0.0, 0.0, 1.0], (3, 1)), np.zeros(3)), size=1e-4, offset=1e3,
         direction=(1.0, 0.0, 0.0), factor=1e3)  # a segment, tiny and away
@example(case=("random", _SPREAD, _TILTED, np.full(3, MU_MAX)),
         size=1e6, offset=1e6, direction=(0.48, 0.64, 0.6), factor=1e-3)  # mu = MU_MAX, huge
@example(case=("walls", np.array([[-0.5, 0.0, 0.5], [0.5, 0.0, 0.5], [0.1, 0.2, 0.0]]),
               np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]), np.array([0.5, 0.5, 0.0])),
         size=1e2, offset=1e3, direction=(1.0, 0.0, 0.0), factor=10.0)  # squeezed between walls
@example(case=("collinear", _FAR_LINE, _FAR_LINE_NORMALS, np.full(3, 1.538318374)), size=1e-2, offset=1e3,
         direction=(1.0, 0.0, 0.0), factor=10.0)  # a line, not the plane
@example(case=("collinear", _RAY, _RAY_NORMALS, np.full(4, 0.34919698702431334)), size=1e-4, offset=1.0,
         direction=(1.0, 0.0, 0.0), factor=0.1)  # a ray, not empty
@example(case=("collinear", _PAIR, _PAIR_NORMALS, np.full(2, 1e4)), size=1e-4, offset=1.0,
         direction=(1.0, 0.0, 0.0), factor=10.0)  # two contacts' ray, not empty
@example(case=("collinear", _KM_LINE, _KM_NORMALS, np.array([1.406024798442364, 1.406024798442364, 1 / 3])),
         size=1e6, offset=0.0, direction=(1.0, 0.0, 0.0), factor=0.1)  # a line, not a half-plane
@example(case=("collinear", _HALF, _HALF_NORMALS, np.array([1.1221430763604334, 1e4, 0.0])), size=1e-4,
         offset=1e3, direction=(0.48, 0.64, 0.6), factor=10.0)  # a line, not a half-plane
@example(case=("collinear", _MM_LINE, _MM_NORMALS, np.full(3, 1e4)), size=1.0, offset=1e6,
         direction=(0.48, 0.64, 0.6), factor=10.0)  # a line to rounding, not a half-plane
@example(case=("collinear", _WEDGE, _WEDGE_NORMALS, np.array([1000.0, 1.2, 0.12910338025794205])),
         size=1e-2, offset=1.0, direction=(1.0, 0.0, 0.0), factor=10.0)  # a ray, not a wedge
@example(case=("collinear", _SLIVER, _SLIVER_NORMALS, np.array([0.05, 0.0, 0.05, 0.05, 0.05])), size=1e-4,
         offset=1e6, direction=(0.48, 0.64, 0.6), factor=10.0)  # a SolverError, not a StanceError
@example(case=("walls", np.array([[-0.5, 0.0, 0.5], [0.5, 0.0, 0.5]]),
               np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]), np.full(2, 0.7614145728618145)), size=1e6,
         offset=1.0, direction=(0.6, -0.8, 0.0), factor=1e-3)  # walls 1000 km apart: a line anchored by them
@example(case=("collinear", _NOISE, _NOISE_NORMALS, np.full(3, 1000.0)), size=1.0, offset=1e3,
         direction=(0.6, -0.8, 0.0), factor=1e3)  # a line, not a half-plane (a noise ray)
@example(case=("collinear", _OVERLAP, _OVERLAP_NORMALS, np.full(3, 1000.0)), size=1.0, offset=1e3,
         direction=(0.6, -0.8, 0.0), factor=1e3)  # a line, also scaled by 1000
@example(case=("collinear", _TINY, _TINY_NORMALS, np.array([0.5651722863477128, 1e4, 1.2, 1e4])), size=1e-4,
         offset=1e6, direction=(1.0, 0.0, 0.0), factor=10.0)  # a line, not a half-plane (projection)
@example(case=("collinear", _PLANE, _PLANE_NORMALS, _PLANE_MU), size=1e-4, offset=1e3,
         direction=(0.6, -0.8, 0.0), factor=10.0)  # a line, not the plane (vertex enumeration)
@example(case=("collinear", _SEG, _SEG_NORMALS, np.full(5, 0.25)), size=1.0, offset=1e6,
         direction=(0.6, -0.8, 0.0), factor=1e-3)  # the whole segment, as a segment
@example(case=("collinear", _EDGE, _EDGE_NORMALS, np.full(4, 0.896696657015516)), size=1e-4, offset=1e3,
         direction=(0.48, 0.64, 0.6), factor=10.0)  # a line, not a half-plane (nearly opposite rays)
@example(case=("random", np.array([[0.25, 0.449, 0.0], [0.002, 0.449, 0.325]]),
               np.array([unit_normal(89.0, -90.0), unit_normal(60.0, 0.0)]), np.array([0.0, 1e4])), size=1e-4,
         offset=1.0, direction=(0.48, 0.64, 0.6), factor=1e3)  # a point, not empty (phase 1's tolerance)
@example(case=("collinear", _MEGA, _MEGA_NORMALS, np.full(4, 1e3)), size=1e6, offset=0.0,
         direction=(1.0, 0.0, 0.0), factor=1e-3)  # a line that stays one moved to the world
@example(case=("collinear", _FAR_FEET, _FAR_FEET_NORMALS, np.full(3, 1000.0)), size=1.0, offset=1e3,
         direction=(0.6, -0.8, 0.0), factor=1e3)  # a finite distance along a line
@given(case=unit_stances3(), size=st.sampled_from(SIZES), offset=st.sampled_from(OFFSETS),
       direction=st.sampled_from([(1.0, 0.0, 0.0), (0.6, -0.8, 0.0), (0.48, 0.64, 0.6)]),
       factor=st.sampled_from([1e-3, 0.1, 10.0, 1e3]))
def test_degenerate_stances_polyhedral(case, size, offset, direction, factor):
    """All three methods agree on a degenerate stance anywhere; moving the stance moves its
    section and scaling it scales its section; the oracle agrees inside and outside."""
    _check_polyhedral(case, size, offset, direction, factor)


def test_collinear_only_to_the_rule_is_an_ill_conditioned_error():
    """Five contacts 0.1 mm apart 1 km out (a draw of the collinear fuzz, moved there: collinear to
    about 1e-9 of their size). Their recession rays gain 4e-10 to 3e-9 of the scale across their
    line, at the 1e-9 rule that tells a line from a half-plane, where HiGHS's optima of one LP
    differed by a factor 3.6: the shadow reported the plane, the projection a half-plane (and
    vertex enumeration failed its check). Every method now raises a named SolverError."""
    a, b = np.array([0.414, 0.14, 0.308]), np.array([0.5, 0.236, 0.195])
    pos = a + np.array([-1.0, -1.0, -1.0, -2 / 3, 0.0])[:, None] * (b - a)
    nor = np.array([unit_normal(t, z) for t, z in ((100.0, -54.0), (85.0, -98.0), (132.5, -90.0),
                                                   (100.0, 90.0), (33.6, 90.0))])
    shift = 1e3 * np.array([0.48, 0.64, 0.6])
    stance = s3.Stance.from_arrays((pos * 1e-4 + shift) - shift + shift, nor, [1.5, 0.05, 1e4, 1e4, 1.2])
    found = _sections(stance)
    assert all(isinstance(R, SolverError) for R in found.values()), found
    for m in ("shadow", "projection"):
        assert "ill-conditioned" in str(found[m]), (m, found[m])

@pytest.mark.parametrize("kind", KINDS)
@settings(FUZZ, max_examples=3)
@given(data=st.data(), size=st.sampled_from(SIZES), offset=st.sampled_from(OFFSETS),
       direction=st.sampled_from([(1.0, 0.0, 0.0), (0.48, 0.64, 0.6)]), factor=st.sampled_from([1e-3, 1e3]))
def test_every_kind_of_degenerate_stance(kind, data, size, offset, direction, factor):
    """The checks of :func:`test_degenerate_stances_polyhedral` on every kind of stance, so that
    none depends on what the random draw favours."""
    _check_polyhedral(data.draw(unit_stances3((kind,))), size, offset, direction, factor)


def _check_polyhedral(case, size, offset, direction, factor):
    kind, pos, nor, mu = case
    RAN["3d: examples"] += 1
    RAN[f"3d: kind {kind}"] += 1
    t = offset * np.array(direction)
    # the base stance is the moved one moved back, exactly: moving it rounds its coordinates,
    # which changes a degenerate stance (collinear to 1e-17 is not collinear to 1e-10)
    pos = (pos * size + t) - t
    base = s3.Stance.from_arrays(pos, nor, mu)
    moved = s3.Stance.from_arrays(pos + t, nor, mu)
    here = _sections(base, ("shadow",))["shadow"]
    there = _sections(moved)
    done = {m: R for m, R in there.items() if not isinstance(R, SolverError)}
    assert done, f"{kind}: every method failed: {there}"
    for m, R in done.items():
        assert_no_nan(R, m)
        if offset <= 1.0:
            # far away, a zero-width section's half-planes are consistent only to the rounding of
            # the coordinates, which ``from_halfplanes`` cannot tell from a gap (see the sliver)
            assert_well_formed(R, f"{kind} {m}")
    tol = _tol(pos + t, t[:2], *done.values())
    ref_name = next(iter(done))
    ref = done[ref_name]
    for m, R in done.items():
        assert_same(ref, R, tol, f"{kind}, size {size}, offset {offset}: {ref_name} vs {m}")
    RAN["3d: methods compared"] += len(done) == len(METHODS)
    RAN[f"3d: status {ref.status}"] += 1
    if not isinstance(here, SolverError):
        assert_same(here.translated(t[:2]), ref, tol, f"{kind}: translated by {t}")
        RAN["3d: translated"] += 1
        if size * factor <= 1e6 and size * factor >= 1e-4:
            big = _sections(s3.Stance.from_arrays(pos * factor, nor, mu), ("shadow",))["shadow"]
            if not isinstance(big, SolverError):
                tol_c = _tol(pos * factor, np.zeros(2), big) + factor * _tol(pos, np.zeros(2), here)
                assert_same(_scaled(here, factor), big, tol_c, f"{kind}: scaled by {factor}")
                RAN["3d: scaled"] += 1
    if ref.status == "polygon":
        c = ref.centroid
        extent = max(1e-300, _size(ref, c))
        if s3.polygon_margin(ref, c) > 1e-4 * extent:
            assert s3.is_feasible(moved, c, edges=4), f"{kind}: oracle refuses the centroid {c} of {ref}"
            RAN["3d: oracle inside"] += 1
            v = ref.vertices[np.argmax(np.linalg.norm(ref.vertices - c, axis=1))]
            out = c + 1.01 * (v - c)
            if np.max(ref.normals @ out - ref.offsets) > 1e-6 * max(extent, 1e-9 * np.abs(out).max()):
                assert not s3.is_feasible(moved, out, edges=4), f"{kind}: oracle accepts {out} outside {ref}"
                RAN["3d: oracle outside"] += 1


@settings(FUZZ, max_examples=6)
@given(case=unit_stances3(), offset=st.sampled_from(OFFSETS))
def test_degenerate_stances_batch(case, offset):
    """``cross_sections`` (the compiled batch) gives each stance's own section."""
    kind, pos, nor, mu = case
    stances = [s3.Stance.from_arrays(pos + offset * np.array([1.0, 0.5, 0.0]) * i, nor, mu) for i in range(3)]
    batch = s3.cross_sections(stances, edges=4)
    for i, (st_i, R) in enumerate(zip(stances, batch, strict=True)):
        one = s3.cross_section(st_i, edges=4)
        assert_same(one, R, _tol(st_i.positions, st_i.positions.mean(axis=0)[:2], one), f"{kind} {i}")


def test_sliver_far_away_is_rebuilt_from_its_halfplanes():
    """Three contacts 6e-5 m apart and 1e6 m out are collinear only to the rounding of their
    coordinates (1e-10 m): the section is a sliver 1e-10 m thick, and ``from_halfplanes`` of its
    own half-planes gives it back in either order (it was empty in one before the merge of the
    core's polygon work)."""
    far = _LINE * 1e-4 + 1e6 * np.array([0.6, -0.8, 0.0])
    st = s3.Stance.from_arrays(far, np.tile([0.0, 0.0, 1.0], (3, 1)), 0.0)
    R = s3.cross_section(st, edges=4)
    for order in (slice(None), slice(None, None, -1)):
        H = ConvexPolygon.from_halfplanes(R.normals[order], R.offsets[order])
        assert not H.is_empty and H.hausdorff(R) <= 1e-9 * 1e6, order


# ------------------------------------------------------------------ degenerate 2D stances

TILTS2 = st.one_of(st.sampled_from([0.0, 20.0, -45.0, 80.0, 89.0, 90.0, -90.0, 120.0, 180.0]),
                   st.floats(-180.0, 180.0).map(lambda v: round(v, 1)))


@st.composite
def stances2(draw) -> tuple[str, np.ndarray, np.ndarray, np.ndarray]:
    kind = draw(st.sampled_from(("random", "coincident", "collinear", "walls", "single", "many")))
    coord = st.integers(-500, 500).map(lambda i: i / 1000.0)
    k = {"single": 1, "many": 30, "walls": 2}.get(kind) or draw(st.integers(2, 5))
    if kind == "coincident":
        pos = np.tile([draw(coord), draw(coord)], (k, 1))
    elif kind == "collinear":
        pos = np.array([[draw(coord), 0.0] for _ in range(k)])
    else:
        pos = np.array([[draw(coord), draw(coord)] for _ in range(k)])
    tilts = [draw(TILTS2) for _ in range(k)]
    if kind == "walls":
        pos, tilts = np.array([[-0.4, 0.5], [0.4, 0.5]]), [90.0, -90.0]
    nor = np.array([[math.sin(math.radians(a)), math.cos(math.radians(a))] for a in tilts])
    mu = np.array([draw(MUS) for _ in range(k)])
    return kind, pos, nor, mu


def _strip_tol(pos: np.ndarray, *strips: s2.FeasibleStrip) -> float:
    size = max([1.0, float(np.abs(pos - pos.mean(axis=0)).max())]
               + [abs(v) for s in strips if not s.is_empty for v in (s.lo, s.hi) if math.isfinite(v)])
    return TOL * size + ROUNDING * float(np.abs(pos).max())


def _moved_strip(s: s2.FeasibleStrip, t: np.ndarray, c: float) -> tuple[float, float]:
    return c * s.lo + float(t @ s.normal), c * s.hi + float(t @ s.normal)


@settings(FUZZ, max_examples=60)
@example(case=("random", np.array([[-0.3, 0.0], [0.4, 0.1], [0.0, 0.2]]),
               np.array([[0.0, 1.0], [-0.2, 0.98], [0.6, 0.8]]), np.array([0.5, 0.3, MU_MAX])),
         size=1e-4, offset=1e6, factor=1e3, box=s2.WrenchBox.symmetric(0.1, 0.02))  # bounded, tiny, far
@given(case=stances2(), size=st.sampled_from(SIZES), offset=st.sampled_from(OFFSETS),
       factor=st.sampled_from([1e-3, 10.0, 1e3]), box=wrench_boxes2())
def test_degenerate_stances_2d(case, size, offset, factor, box):
    """Theorem 1's LPs, the pairwise hull, the sweep and the graphical pair agree; essential
    contacts give the same strip; moving and scaling the stance moves and scales the strip; the
    robust region is the same by LPs and by hulls; the oracle agrees at the strip's middle."""
    kind, pos, nor, mu = case
    RAN["2d: examples"] += 1
    t = offset * np.array([0.8, -0.6])
    pos = (pos * size + t) - t  # exactly the moved stance moved back (as in the 3D test)
    stance = s2.Stance.from_arrays(pos + t, nor, mu)
    lp = s2.feasible_strip(stance)
    assert_no_nan(lp, "lp")
    tol = _strip_tol(pos + t, lp)
    hull = s2.hull_strip(stance)
    assert_same_strip(lp, hull, tol / max(1.0, abs(lp.lo) if lp.is_bounded else 1.0), kind)
    for other in ("sweep", "graphical"):
        try:
            s = s2.line_sweep(stance) if other == "sweep" else (
                s2.pairwise_strip(stance, 0, 1).strip if len(stance) == 2 else None)
        except StanceError as exc:  # NotUpwardError: the method does not apply, and says so
            assert "contact" in str(exc)
            continue
        if s is not None:
            assert_same_strip(lp, s, tol / max(1.0, abs(lp.lo) if lp.is_bounded else 1.0), f"{kind} {other}")
            RAN[f"2d: {other}"] += 1
    ess = s2.essential_contacts(stance)
    if lp.is_bounded and ess:  # Corollary 2.2 names the contacts of finite edges only
        assert_same_strip(lp, s2.feasible_strip(stance.subset(ess)),
                          tol / max(1.0, abs(lp.lo) if lp.is_bounded else 1.0), f"{kind} essential")
        RAN["2d: essential"] += 1
    # moved and scaled: the strip of the base stance, moved by t and scaled by factor
    if 1e-4 <= size * factor <= 1e6:
        base = s2.feasible_strip(s2.Stance.from_arrays(pos, nor, mu))
        big = s2.feasible_strip(s2.Stance.from_arrays(pos * factor, nor, mu))
        assert base.is_empty == lp.is_empty == big.is_empty, kind
        if not base.is_empty:
            for got, (lo, hi), scale in ((lp, _moved_strip(base, t, 1.0), 1.0),
                                         (big, _moved_strip(base, 0 * t, factor), factor)):
                tl = _strip_tol(pos * scale + (t if got is lp else 0), got) + scale * _strip_tol(pos, base)
                for a, b in ((got.lo, lo), (got.hi, hi)):
                    assert (math.isinf(a) and a == b) or abs(a - b) <= tl, (kind, a, b, tl)
            RAN["2d: moved and scaled"] += 1
    R_lp = s2.robust_region(stance, box)
    R_hull = s2.robust_region(stance, box, method="hull")
    assert_no_nan(R_lp, "robust")
    assert_same(R_lp, R_hull, 10 * tol, f"{kind} robust lp vs hull")
    if lp.is_bounded and lp.width > 1e-3 * size:
        mid = pos.mean(axis=0) + t
        mid = mid + ((lp.lo + lp.hi) / 2 - mid @ lp.normal) * lp.normal
        assert s2.is_feasible(stance, mid), (kind, mid, lp)
        RAN["2d: oracle"] += 1


# ------------------------------------------------------------------ exact cones, few and small


@settings(FUZZ, max_examples=4)
@given(offset=st.sampled_from([0.0, 1e3, 1e6]), mu=st.sampled_from([0.3, 0.8, 10.0]),
       tilt=st.sampled_from([0.0, 15.0]))
def test_exact_sections_nest_with_polyhedral_ones_anywhere(offset, mu, tilt):
    """inner ⊆ outer, the inscribed polyhedral section ⊆ outer and inner ⊆ the circumscribed one,
    for a small stance moved up to 1e6 m away."""
    t = offset * np.array([0.6, 0.8, 0.0])
    pos = np.array([[0.0, 0.0, 0.0], [0.5, 0.05, 0.02], [0.1, 0.45, -0.03]]) + t
    nor = [unit_normal(tilt, 0.0), unit_normal(tilt, 120.0), unit_normal(tilt, -120.0)]
    stance = s3.Stance.from_arrays(pos, nor, mu)
    E = s3.cross_section(stance, friction="exact", tol=1e-5)
    RAN["exact: examples"] += 1
    assert_no_nan(E, "exact")
    ins = s3.cross_section(stance, edges=8)
    circ = s3.cross_section(stance, edges=8, cone="circumscribed")
    slack = 1e-9 + ROUNDING * offset
    for small, big, what in ((E.inner, E.outer, "inner in outer"), (ins, E.outer, "inscribed in outer"),
                             (E.inner, circ, "inner in circumscribed")):
        if small.is_empty:
            continue
        pts = small.vertices if len(small.vertices) else small.anchors
        assert np.all(big.contains(pts, tol=slack + 1e-9 * _size(big, t[:2]))), (what, offset, E)
        RAN["exact: nested"] += 1


# ------------------------------------------------------------------ the table covers the API


@pytest.mark.parametrize("module, exported", [(s2, s2.__all__), (s3, s3.__all__)])
def test_every_public_callable_of_the_brief_is_in_the_table(module, exported):
    """The fuzzed names: every public function and constructor of the brief has a row."""
    fuzzed = {what.removeprefix("s3.").split(".")[0] for what, _, _ in TARGETS}
    fuzzed |= {name[:-1] for name in fuzzed if name.endswith("3")}
    brief = {"Contact", "Stance", "Wrench", "WrenchBox", "WrenchPolygon", "feasible_strip", "hull_strip",
             "essential_contacts", "line_sweep", "pairwise_strip", "robust_region", "is_feasible",
             "balancing_forces", "is_robust", "ConvexPolygon", "FeasibleStrip", "cross_section",
             "cross_sections", "support_polygon", "margin", "compare_friction", "polygon_margin", "Wrench3"}
    missing = {n for n in brief if n in exported} - fuzzed
    assert not missing, missing


def test_the_fuzzed_checks_ran():
    """Each check above ran on some example (run after them, as pytest runs a file in order):
    a strategy that stopped producing, say, bounded polygons would otherwise pass silently."""
    groups = {
        "bad": ("refused", "accepted"),
        "3d": ("methods compared", "translated", "scaled", "oracle inside", "oracle outside",
               "status empty", "status point", "status segment", "status polygon", "status unbounded",
               *(f"kind {k}" for k in KINDS)),
        "2d": ("sweep", "graphical", "essential", "moved and scaled", "oracle"),
        "exact": ("nested",),
    }
    ran = [g for g in groups if RAN[f"{g}: examples"] or (g == "bad" and RAN["bad: refused"])]
    if not ran:
        pytest.skip("run with the fuzz tests above (pytest -k selected none of them)")
    missing = [f"{g}: {c}" for g in ran for c in groups[g] if not RAN[f"{g}: {c}"]]
    assert not missing, (missing, dict(RAN))
