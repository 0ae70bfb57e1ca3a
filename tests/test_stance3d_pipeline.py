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
    """:func:`pipeline._cross_section` sets CrossSection's fields by name: it must know them all."""
    assert tuple(f.name for f in dataclasses.fields(CrossSection)) == pipeline._FIELDS
