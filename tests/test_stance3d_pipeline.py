"""The compiled shadow pipeline (stance3d.polyhedral.pipeline) gives the general path's results
bit for bit: polygon, frame, certificate and stats, alone and in batches, with polyhedral and
explicit cones, force limits and a general wrench; what it does not take goes to the general
path."""

import dataclasses

import numpy as np
import pytest

import stance3d as s3
from stance3d.polyhedral import pipeline
from stance3d.polyhedral.section import CrossSection, _general_section


def _stances(seed: int, n: int):
    rng = np.random.default_rng(seed)
    out = []
    for t in range(n):
        k = 3 + t % 3
        pos = np.column_stack([rng.uniform(-0.4, 0.4, (k, 2)), rng.uniform(-0.05, 0.05, k)])
        nor = np.column_stack([rng.uniform(-0.3, 0.3, (k, 2)), np.ones(k)])
        mu = rng.uniform(0.3, 1.0)
        if t % 2:
            nor /= np.linalg.norm(nor, axis=1, keepdims=True)
            gens = [n + 0.6 * rng.normal(size=(5, 3)) * [1, 1, 0] for n in nor]
            out.append(s3.Stance.from_arrays(pos, nor, mu, gens))
        else:
            out.append(s3.Stance.from_arrays(pos, nor, mu))
    return out


def _limits(stance, rng):
    k = len(stance)
    G = rng.normal(size=(2 * k, 3 * k))
    return s3.ForceLimits(np.vstack([G, -G]), np.full(4 * k, rng.uniform(0.8, 3.0)))


def _same(fast, general):
    assert fast == general  # polygon, frame, method, edges, cone: exactly
    assert fast.certificate == general.certificate
    assert dict(fast.stats) == dict(general.stats)
    assert type(fast.stats) is type(general.stats)


WRENCHES = (s3.Wrench3(), s3.Wrench3(force=(0.4, -0.3, -2.0), torque=(0.05, -0.02, 0.01)))


@pytest.mark.parametrize("wrench", WRENCHES, ids=["gravity", "general"])
def test_fast_sections_are_the_general_paths(wrench):
    rng = np.random.default_rng(7)
    stances = _stances(11, 24)
    limits = [None if q % 3 == 0 else _limits(st, rng) for q, st in enumerate(stances)]
    taken = 0
    for edges in (4, 8):
        for st, lim in zip(stances, limits, strict=True):
            fast = pipeline.shadow_sections([st], wrench, edges, "inscribed", *_cone(edges), [lim])[0]
            general = _general_section(st, wrench, edges, "inscribed", "shadow", None, lim)
            if fast is None:  # left to the general path (an empty or unbounded section, ...)
                assert general.status in ("empty", "unbounded") or general.method != "shadow"
                continue
            taken += 1
            _same(fast, general)
            _same(s3.cross_section(st, edges=edges, wrench=wrench, force_limits=lim), general)
        batch = s3.cross_sections(stances, edges=edges, wrench=wrench, force_limits=limits)
        for st, lim, res in zip(stances, limits, batch, strict=True):
            _same(res, _general_section(st, wrench, edges, "inscribed", "shadow", None, lim))
    assert taken >= 30  # most sections really went through the pipeline


def _cone(edges):
    from stance3d.contact import cone_parameters

    return cone_parameters(edges, "inscribed")


def test_stances_the_pipeline_does_not_take_go_to_the_general_path():
    far = _stances(3, 1)[0]
    moved = s3.Stance.from_arrays(far.positions + 40.0, far.normals, far.mu)  # 40 m away
    mixed = s3.Stance.from_arrays(far.positions, far.normals, far.mu,
                                  [None, np.array([[0.1, 0.0, 1.0], [-0.1, 0.0, 1.0]]), None])
    assert pipeline.group_key(mixed, None) is None
    assert pipeline.shadow_sections([moved], s3.Wrench3(), 8, "inscribed", *_cone(8), [None]) == [None]
    for st in (moved, mixed):
        _same(s3.cross_section(st), _general_section(st, s3.Wrench3(), 8, "inscribed", "shadow", None,
                                                     None))


def test_the_direct_construction_sets_every_field():
    """:func:`pipeline._cross_section` sets CrossSection's fields by name: it must set them all
    (and nothing else), to the values the constructor would hold."""
    st = s3.Stance.from_arrays([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.tile([0, 0, 1.0], (3, 1)), 0.5)
    r = s3.cross_section(st)
    direct = pipeline._cross_section(r.polygon, r.frame, 8, "inscribed", r.certificate, dict(r.stats))
    assert set(vars(direct)) == {f.name for f in dataclasses.fields(CrossSection)}
    assert direct == r and direct.certificate == r.certificate and direct.stats == r.stats
    assert direct.method == "shadow" and not direct.frame.flags.writeable


def test_the_quick_checks_still_refuse_bad_input():
    """The cheaper checks of ForceLimits and the facade's direct route refuse what they refused,
    naming the field: -inf and NaN bounds (min propagates NaN), non-finite rows of G, and every
    polyhedral argument the options would have checked."""
    with pytest.raises(s3.StanceError, match=r"h\[0\] must be a number or \+inf, got -inf"):
        s3.ForceLimits(np.ones((2, 9)), [-np.inf, 1.0])
    with pytest.raises(s3.StanceError, match=r"h\[1\] must be a number or \+inf, got nan"):
        s3.ForceLimits(np.ones((2, 9)), [np.inf, np.nan])
    for bad in (np.inf, np.nan):
        G = np.ones((3, 9))
        G[2, 4] = bad
        with pytest.raises(s3.StanceError, match=r"G must be finite \(row 2 is not\)"):
            s3.ForceLimits(G, np.ones(3))
    one = s3.ForceLimits(np.ones(9), 2.0)  # a single row and a scalar bound
    assert one.G.shape == (1, 9) and one.h.tolist() == [2.0] and not one.h.flags.writeable
    assert s3.ForceLimits(np.ones((1, 9)), [np.inf]).h.tolist() == [np.inf]
    st = s3.Stance.from_arrays([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.tile([0, 0, 1.0], (3, 1)), 0.5)
    for kw, msg in (({"method": "simplex"}, "unknown method"), ({"cone": "outer"}, "cone must be"),
                    ({"edges": 2}, "edges must be"), ({"tol": 1e-6}, "tol does not apply"),
                    ({"solver": "native"}, "solver does not apply"),
                    ({"friction": "coulomb"}, "friction must"),
                    ({"wrench": (0, 0, -1)}, "wrench must be")):
        with pytest.raises(s3.StanceError, match=msg):
            s3.cross_section(st, **kw)
    with pytest.raises(s3.StanceError, match="stance"):
        s3.cross_section([[0, 0, 0]])


def test_a_row_no_force_makes_tight_is_dropped_on_both_paths():
    """A limit row without a positive weight on any cone edge, under a positive bound (here
    ``-n_0 . f_0 <= 1``: a contact's normal force is never negative), is never tight: both paths
    drop it (stance3d.limits.lift_rows' keep), so the section is the one without it, bit for
    bit, by every method."""
    rng = np.random.default_rng(5)
    st = _stances(11, 1)[0]
    base = _limits(st, rng)
    row = np.zeros(3 * len(st))
    row[:3] = -st.normals[0]
    lim = s3.ForceLimits(np.vstack([base.G, row]), np.append(base.h, 1.0))
    w = WRENCHES[0]
    fast = pipeline.shadow_sections([st], w, 8, "inscribed", *_cone(8), [lim])[0]
    assert fast is not None  # the pipeline took it
    without = _general_section(st, w, 8, "inscribed", "shadow", None, base)
    _same(fast, _general_section(st, w, 8, "inscribed", "shadow", None, lim))
    _same(fast, without)
    kept = fast.stats["force_limits"]
    assert kept == without.stats["force_limits"] <= len(base.h)
    for method in ("vertex-enumeration", "projection"):
        r = s3.cross_section(st, method=method, wrench=w, force_limits=lim)
        assert r.hausdorff(fast) <= 1e-9 and r.stats["force_limits"] == kept
