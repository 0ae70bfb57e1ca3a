"""Immutable results compare and hash by value (stance2d.frozen), hold no writable array or
mapping, survive pickling as they were, and compute derived values once."""

import pickle
from types import MappingProxyType

import numpy as np
import pytest

import stance2d as s2
import stance3d as s3
from stance2d import ConvexPolygon


def square(shift=0.0):
    return ConvexPolygon.from_points([[0, 0], [1, 0], [1, 1], [0, 1]]).translated([shift, 0.0])


def stance3():
    return s3.Stance.from_arrays(
        [[0, 0, 0], [1, 0, 0.1], [0, 1, 0]], [[0, 0, 1], [0.1, 0, 1], [0, 0.2, 1]], 0.5
    )


def pairs():
    """(a, a built again, something different) for every value type."""
    st2 = s2.Stance.from_arrays([[0, 0], [1, 0]], [[0, 1], [0, 1]], 0.5)
    gens = [None, [[0, 0, 1], [0.3, 0, 1], [0, 0.3, 1]], None]
    st3g = s3.Stance.from_arrays(stance3().positions, stance3().normals, 0.5, gens)
    return [
        (square(), square(), square(0.5)),
        (ConvexPolygon.empty(), ConvexPolygon.empty(), ConvexPolygon.plane()),
        (s2.Contact((0, 0), (0, 1), 0.5), s2.Contact((0, 0), (0, 1), 0.5), s2.Contact((0, 0), (0, 1), 0.6)),
        (
            st2,
            s2.Stance.from_arrays([[0, 0], [1, 0]], [[0, 1], [0, 1]], 0.5),
            st2.mirrored().transformed(0.1),
        ),
        (
            s3.Contact((0, 0, 0), (0, 0, 1), 0.5),
            s3.Contact((0, 0, 0), (0, 0, 1), 0.5),
            s3.Contact((0, 0, 0), (0, 0, 1), 0.5, [[0, 0, 1]]),
        ),
        (st3g, s3.Stance.from_arrays(stance3().positions, stance3().normals, 0.5, gens), stance3()),
        (s2.Wrench((0.1, -1), 0.2), s2.Wrench((0.1, -1), 0.2), s2.Wrench((0.1, -1), 0.3)),
        (
            s2.WrenchBox.symmetric(0.1, 0.2),
            s2.WrenchBox.symmetric(0.1, 0.2),
            s2.WrenchBox.symmetric(0.1, 0.3),
        ),
        (s3.Wrench3((0, 0.1, -1)), s3.Wrench3((0, 0.1, -1)), s3.Wrench3((0, 0.2, -1))),
        (s2.feasible_strip(st2), s2.feasible_strip(st2), s2.feasible_strip(st2, s2.Wrench((0.1, -1)))),
        (s3.cross_section(stance3()), s3.cross_section(stance3()), s3.cross_section(stance3(), edges=4)),
        (s3.projection(stance3()), s3.projection(stance3()), s3.projection(stance3(), edges=4)),
    ]


@pytest.mark.parametrize("a, same, other", pairs(), ids=lambda v: type(v).__name__)
def test_values_compare_and_hash_by_value(a, same, other):
    assert a is not same
    assert a == same and not (a != same)
    assert hash(a) == hash(same)
    assert a != other and not (a == other)
    assert len({a, same, other}) == 2
    assert a != "something else"


def test_minus_zero_equals_zero_and_hashes_alike():
    a = s2.Contact((0.0, 0.0), (0, 1), 0.5)
    b = s2.Contact((-0.0, 0.0), (0, 1), 0.5)
    assert np.signbit(b.position[0]) and a == b and hash(a) == hash(b)


def test_equality_ignores_how_a_section_was_obtained():
    a = s3.cross_section(stance3())
    b = s3.CrossSection(a.polygon, a.frame, a.method, a.edges, a.cone, certificate=1.0, stats={"pivots": -1})
    assert a == b and hash(a) == hash(b)


@pytest.mark.parametrize("a, same, other", pairs(), ids=lambda v: type(v).__name__)
def test_pickled_values_come_back_equal_and_read_only(a, same, other):
    b = pickle.loads(pickle.dumps(a))
    assert b == a and hash(b) == hash(a)
    for v in vars(b).values():
        if isinstance(v, np.ndarray):
            assert not v.flags.writeable
        if isinstance(v, dict):
            raise AssertionError("a plain dict came back from pickling")


def test_no_writable_array_or_mapping_in_results():
    st2 = s2.Stance.from_arrays([[0, 0], [1, 0]], [[0, 1], [0, 1]], 0.5)
    strip = s2.feasible_strip(st2)
    sweep = s2.line_sweep(st2)
    section = s3.cross_section(stance3())
    w = s3.Wrench3((0, 0.1, -1), (0, 0, 0.1))
    arrays = [
        strip.direction,
        strip.normal,
        w.force,
        w.torque,
        st2.generators,
        st2.generator_points,
        section.frame,
        section.vertices,
        section.normals,
        section.polygon.centroid,
        s2.Contact((0, 0), (0, 1)).position,
        s3.Contact((0, 0, 0), (0, 0, 1)).normal,
    ]
    for a in arrays:
        assert not a.flags.writeable
        with pytest.raises(ValueError):
            a[0] = 1.0
    for mapping in (strip.extra, sweep.extra, sweep.extra["iterations"], section.stats):
        assert isinstance(mapping, MappingProxyType)
        with pytest.raises(TypeError):
            mapping["new"] = 1
    with pytest.raises(AttributeError):
        section.stats = {}  # frozen


def test_direct_construction_keeps_a_private_copy():
    P = square()
    V, N, c = P.vertices.copy(), P.normals.copy(), P.offsets.copy()
    Q = ConvexPolygon(N, c, V, np.zeros((0, 2)), False, V)
    V[0] = 9.0  # the caller's array, not the polygon's
    assert Q == P and not Q.vertices.flags.writeable


def test_derived_values_are_computed_once(monkeypatch):
    P = ConvexPolygon.from_points(np.random.default_rng(0).normal(size=(20, 2)))
    area, dim, status = P.area, P.dimension, P.status
    section = s3.cross_section(stance3())
    a = section.area

    def boom(*a, **k):
        raise AssertionError("recomputed")

    monkeypatch.setattr(np.linalg, "matrix_rank", boom)
    monkeypatch.setattr(np, "roll", boom)
    monkeypatch.setattr(np, "dot", boom)
    assert (P.area, P.dimension, P.status) == (area, dim, status)
    assert section.area == a and section.polygon.__dict__["area"] == a


def test_a_friction_comparison_holds_read_only_arrays():
    """compare_friction's arrays were writable (the one result type left so)."""
    st = s3.Stance.from_arrays([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 1]] * 3, 0.5)
    fc = s3.compare_friction(st, edges=(4, 8))
    assert fc.edges.dtype.kind == "i" and fc.edges.tolist() == [4, 8]
    for name in ("edges", "inscribed_area_ratio", "circumscribed_area_ratio", "inscribed_hausdorff",
                 "circumscribed_hausdorff"):
        with pytest.raises(ValueError):
            getattr(fc, name)[0] = 0
    assert fc == fc and hash(fc) == hash(fc)  # identity, like the ExactSection it holds
