"""One study case: a pure function of (spec, case index) -- the spec carries the seed -- giving
one row of the study's table.

A case draws its stance and CoM from ``numpy.random.default_rng((seed, group, sample))``, so
the friction models of one sample see the same stance, and computes with the public API only:
the cross-section (:func:`stance3d.cross_section`), the support polygon, the CoM's margins
(:func:`stance3d.margin_bounds`, :func:`stance3d.polygon_margin`), the conservative polygon
(:func:`stance3d.conservative_polygon`) checked against the section and, every
``oracle_every``-th sample, against the direct oracles (:func:`stance3d.is_feasible`, and
:func:`stance3d.is_feasible_exact` for exact cones). Anything a case raises goes to
its row's ``error`` column (``status = "error"``, the numbers NaN) and the study goes on.

Columns (:data:`SCHEMA`; areas m², lengths m, angles degrees):

* ``case, group, sample, friction, robot, terrain, k, slope, roughness, mu``: what was drawn;
* ``status`` (empty / point / segment / polygon / unbounded / error), ``region_area`` and
  ``region_area_outer`` (equal for polyhedral cones; the certified inner and outer areas for
  exact ones; inf when unbounded), ``region_bounded``;
* ``sp_area`` the support polygon's area, ``sp_in_region`` the area of its part inside the
  region (the inner polygon for exact cones), ``sp_unsafe_fraction = 1 - sp_in_region / sp_area``
  (NaN when the support polygon has no area);
* ``com_x, com_y``, ``in_sp``, ``in_region`` (1 in, 0 undecided, -1 out), ``margin`` and
  ``margin_upper`` (the CoM's signed distance to the region's boundary: certified lower and upper
  bounds), ``margin_sp`` (to the support polygon's), ``unsafe`` (in the support polygon, out of
  the region), ``overcautious`` (out of the support polygon, in the region);
* ``cons_area``, ``cons_status``, ``cons_kept = cons_area / region_area``, ``cons_violation`` (m:
  the largest distance of a vertex of the conservative polygon outside the region; the outer
  polygon for exact cones), ``cons_oracle_points`` and ``cons_oracle_failures`` (vertices put to
  the direct oracle and rejected by it), ``margin_cons``;
* ``support``: the region's support values in ``support_directions`` directions
  ``2 pi (j + 1/2) / n`` (inner polygon for exact cones);
* ``disturbance`` and ``torque_limits``: the labels of the case's disturbance and force-limit
  models (``""``: none); ``com_z``: the CoM's height (a robot's own; a random stance's contacts'
  mean height plus the spec's ``disturbance.com_height``);
* with a disturbance (NaN / empty otherwise), the robust region of :func:`stance3d.robust_region`
  with the case's friction model (friction only): ``robust_status``, ``robust_contacts`` (the
  stance's contacts: fewer when a limb carrying feet is lifted), ``robust_volume`` (m³; the mean
  of the certified bounds' for exact cones), ``robust_area`` (its horizontal slice at the CoM's
  height, the inner bound), ``robust_in`` (1 in, 0 undecided, -1 out), ``robust_margin`` (the
  CoM's signed distance to the inner bound, m), ``robust_max_height`` (the highest robust CoM, m,
  world z), ``robust_hausdorff`` (the bounds' certified gap, m), ``disturbance_scale`` (the
  largest ``s`` with ``nominal + s (W - nominal)`` held at the CoM, :func:`stance3d.disturbance_scale`;
  the certified lower bound for exact cones) and its ``scale_status``, ``force_margin`` (the
  largest extra force through the CoM held under gravity, per unit weight,
  :func:`stance3d.force_margin`), ``seconds_robust``;
* with force limits (NaN / empty otherwise), the region under gravity with them
  (:func:`stance3d.cross_section` with ``force_limits``; joint torques by
  :func:`robots.torque_limits` at the sample's posture, or :meth:`stance3d.ForceLimits.normal`):
  ``limited_status``, ``limited_area`` and ``limited_area_outer`` (inner and outer for exact
  cones), ``limited_kept = limited_area / region_area``, ``limited_in`` (1 / 0 / -1),
  ``limited_margin`` and ``limited_margin_upper`` (certified bounds of the CoM's signed distance
  to its boundary), ``binding`` (the limit binding on the boundary edge nearest the CoM: a
  joint's name, a contact's normal force, or ``"friction"``; for an empty region the limit
  that empties it) and ``binding_joints`` (every limit binding somewhere on the boundary, sorted),
  ``seconds_limited``;
* ``notes``: failures of the optional quantities of a row whose main result stands (e.g.
  ``"force_margin: SolverError: ..."`` when cdd cannot list a cone's facets): that column is NaN,
  the rest of the row is valid (an exception anywhere else is the row's ``error``);
* ``seconds`` (the whole case), ``seconds_region`` (the cross-section), ``seconds_robust`` and
  ``seconds_limited``, the only columns that differ between runs; ``error``: empty, or the
  exception's type and message.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np
import pyarrow as pa

import stance3d as s3
from stance2d import ConvexPolygon

from .spec import Disturbance, Group, Limits, Spec

# the bumps of random ground: wavelength (m) of its two sinusoids
BUMP_WAVELENGTH = 0.25
# a CoM of a random stance is drawn uniformly in the support polygon's bounding box, grown by
# this fraction of its size on each side (at least MIN_PAD m), so that both verdicts occur
PAD = 0.25
MIN_PAD = 0.05
# a vertex of the conservative polygon this far (m) outside the region is a violation
VIOLATION_TOL = 1e-9
TIMING = ("seconds", "seconds_region", "seconds_robust", "seconds_limited")
# exact regions with force limits: their binding labels come from 32-edge inscribed cones' LPs
# (as robots.analyse does; the bracket's own cones have hundreds of edges)
BINDING_EDGES = 32

SCHEMA = pa.schema([
    ("case", pa.int64()), ("group", pa.string()), ("sample", pa.int64()), ("friction", pa.string()),
    ("disturbance", pa.string()), ("torque_limits", pa.string()),
    ("robot", pa.string()), ("terrain", pa.string()), ("k", pa.int32()), ("slope", pa.float64()),
    ("roughness", pa.float64()), ("mu", pa.float64()),
    ("status", pa.string()), ("region_area", pa.float64()), ("region_area_outer", pa.float64()),
    ("region_bounded", pa.bool_()), ("sp_area", pa.float64()), ("sp_in_region", pa.float64()),
    ("sp_unsafe_fraction", pa.float64()),
    ("com_x", pa.float64()), ("com_y", pa.float64()), ("in_sp", pa.bool_()), ("in_region", pa.int8()),
    ("margin", pa.float64()), ("margin_upper", pa.float64()), ("margin_sp", pa.float64()),
    ("unsafe", pa.bool_()), ("overcautious", pa.bool_()),
    ("cons_area", pa.float64()), ("cons_status", pa.string()), ("cons_kept", pa.float64()),
    ("cons_violation", pa.float64()), ("cons_oracle_points", pa.int32()),
    ("cons_oracle_failures", pa.int32()), ("margin_cons", pa.float64()),
    ("support", pa.list_(pa.float64())), ("com_z", pa.float64()),
    ("robust_status", pa.string()), ("robust_contacts", pa.int32()), ("robust_volume", pa.float64()),
    ("robust_area", pa.float64()), ("robust_in", pa.int8()), ("robust_margin", pa.float64()),
    ("robust_max_height", pa.float64()), ("robust_hausdorff", pa.float64()),
    ("disturbance_scale", pa.float64()), ("scale_status", pa.string()), ("force_margin", pa.float64()),
    ("limited_status", pa.string()), ("limited_area", pa.float64()), ("limited_area_outer", pa.float64()),
    ("limited_kept", pa.float64()), ("limited_in", pa.int8()), ("limited_margin", pa.float64()),
    ("limited_margin_upper", pa.float64()), ("binding", pa.string()),
    ("binding_joints", pa.list_(pa.string())),
    ("seconds", pa.float64()), ("seconds_region", pa.float64()), ("seconds_robust", pa.float64()),
    ("seconds_limited", pa.float64()), ("notes", pa.string()), ("error", pa.string()),
])
ROBUST_NONE = {"robust_status": "", "robust_contacts": 0, "robust_volume": math.nan, "robust_area": math.nan,
               "robust_in": 0, "robust_margin": math.nan, "robust_max_height": math.nan,
               "robust_hausdorff": math.nan, "disturbance_scale": math.nan, "scale_status": "",
               "force_margin": math.nan, "seconds_robust": math.nan}
LIMITED_NONE = {"limited_status": "", "limited_area": math.nan, "limited_area_outer": math.nan,
                "limited_kept": math.nan, "limited_in": 0, "limited_margin": math.nan,
                "limited_margin_upper": math.nan, "binding": "", "binding_joints": [],
                "seconds_limited": math.nan}
NAN = float("nan")


# ------------------------------------------------------------------------ stances


def rough_ground(rng: np.random.Generator, xy: np.ndarray, slope_deg: float, roughness: float):
    """Heights ``(n,)`` and unit normals ``(n, 3)`` of a plane of slope ``slope_deg`` (random
    azimuth) with two sinusoidal bumps of amplitude ``roughness / 2`` each (random directions
    and phases, wavelength :data:`BUMP_WAVELENGTH`) at the points ``xy`` ``(n, 2)``."""
    az = rng.uniform(0.0, 2 * np.pi)
    down = math.tan(math.radians(slope_deg)) * np.array([math.cos(az), math.sin(az)])
    ang = rng.uniform(0.0, 2 * np.pi, 2)
    dirs = np.stack([np.cos(ang), np.sin(ang)], axis=1) * (2 * np.pi / BUMP_WAVELENGTH)  # (2, 2)
    phase = rng.uniform(0.0, 2 * np.pi, 2)
    arg = xy @ dirs.T + phase  # (n, 2)
    z = xy @ down + 0.5 * roughness * np.sin(arg).sum(axis=1)
    grad = down + 0.5 * roughness * np.cos(arg) @ dirs
    n = np.column_stack([-grad, np.ones(len(xy))])
    return z, n / np.linalg.norm(n, axis=1, keepdims=True)


class Sample(NamedTuple):
    """One drawn sample: its stance, CoM ``(3,)`` (m), the drawn parameters (row fields) and, for
    a catalog robot, its :class:`robots.lump.Body` (``None`` for random stances)."""

    stance: s3.Stance
    com: np.ndarray
    drawn: dict
    body: object = None


def random_stance(rng: np.random.Generator, group: Group) -> tuple[s3.Stance, np.ndarray, dict]:
    """A random stance of ``group`` (source ``"random"``) and a CoM ``(2,)`` drawn around its
    support polygon; the dict holds what was drawn."""
    k = int(rng.integers(group.k[0], group.k[1] + 1))
    slope, rough, mu = group.slope.draw(rng), group.roughness.draw(rng), group.mu.draw(rng)
    w = group.half_width
    xy = rng.uniform(-w, w, (k, 2))
    z, normals = rough_ground(rng, xy, slope, rough)
    stance = s3.Stance.from_arrays(np.column_stack([xy, z]), normals, np.full(k, mu))
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    pad = np.maximum(PAD * (hi - lo), MIN_PAD)
    com = rng.uniform(lo - pad, hi + pad)
    return stance, com, {"k": k, "slope": slope, "roughness": rough, "mu": mu, "robot": "", "terrain": ""}


def robot_stance(rng: np.random.Generator, group: Group, sample: int) -> tuple[object, dict]:
    """A catalog robot (taken in turn by ``sample``) on a drawn terrain, its standing posture
    perturbed by ``group.posture`` rad per joint (then placed on the terrain again): its
    :class:`robots.lump.Body` (stance and CoM) and what was drawn."""
    from ..lump import lump

    robot = group.robots[sample % len(group.robots)]
    kind = group.terrains[int(rng.integers(len(group.terrains)))]
    slope, rough, mu = group.slope.draw(rng), group.roughness.draw(rng), group.mu.draw(rng)
    az = float(rng.uniform(0.0, 360.0))
    seed = int(rng.integers(0, 2**31 - 1))
    # each terrain uses one of the two drawn parameters; the row records 0 for the other
    if kind == "random":
        terrain, slope = f"random:{seed}:{rough!r}", 0.0
    else:
        terrain, rough = f"{kind}:{slope!r}:{az!r}", 0.0
    from ..terrain import parse as parse_terrain

    # one Terrain for both placements: building a mesh terrain costs as much as a placement
    ground = parse_terrain(terrain)
    body = lump(robot, terrain=ground, mu=mu)
    if group.posture > 0:
        model = body.model
        q = body.q.copy()
        first = 7 if model.nq - model.nv == 1 else 0  # free-flyer base: 7 numbers, not perturbed
        q[first:] += rng.normal(0.0, group.posture, model.nq - first)
        q[first:] = np.clip(q[first:], model.lowerPositionLimit[first:], model.upperPositionLimit[first:])
        body = lump(robot, q=q, terrain=ground, mu=mu, place=True)
    return body, {"k": len(body.stance), "slope": slope, "roughness": rough, "mu": mu, "robot": robot,
                  "terrain": terrain}


def draw(spec: Spec, group: int, sample: int) -> Sample:
    """The stance, CoM and drawn parameters of one sample (the same for every model of the case
    product). A random stance's CoM height is its contacts' mean height plus
    ``spec.com_height`` (no draw, so the other fields are what they were before heights)."""
    g = spec.groups[group]
    rng = np.random.default_rng((spec.seed, group, sample))
    if g.source == "random":
        stance, com, drawn = random_stance(rng, g)
        z = float(stance.positions[:, 2].mean()) + spec.com_height
        return Sample(stance, np.array([com[0], com[1], z]), drawn)
    body, drawn = robot_stance(rng, g, sample)
    return Sample(body.stance, np.array(body.com, dtype=float), drawn, body)


# ------------------------------------------------------------------------ one case


def _status(poly: ConvexPolygon) -> str:
    if poly.is_empty:
        return "empty"
    if not poly.is_bounded:
        return "unbounded"
    return ("point", "segment", "polygon")[poly.dimension]


def _outside(region: ConvexPolygon, poly: ConvexPolygon) -> float:
    """How far (m) the vertices (or anchors) of ``poly`` reach outside ``region``: 0 inside;
    ``inf`` for a nonempty ``poly`` and empty ``region`` or a ray of ``poly`` leaving it."""
    if poly.is_empty:
        return 0.0
    if region.is_empty:
        return math.inf
    pts = poly.vertices if len(poly.vertices) else poly.anchors
    d = float(np.max(np.atleast_1d(region.distance(pts)), initial=0.0))
    for r in poly.rays:  # a ray of poly must be a recession direction of region
        if region.is_bounded or (len(region.normals) and np.max(region.normals @ r) > 1e-9):
            return math.inf
    return d


def _area_ratio(a: float, b: float) -> float:
    if not (math.isfinite(a) and math.isfinite(b)) or b <= 0:
        return NAN
    return a / b


def _region(stance: s3.Stance, spec: Spec, f: int):
    t = time.perf_counter()
    region = s3.cross_section(stance, **spec.frictions[f].section_options())
    return region, time.perf_counter() - t


def _oracle(stance: s3.Stance, friction, pts: np.ndarray) -> int:
    """How many of the points the direct oracle of ``friction`` rejects."""
    if len(pts) == 0:
        return 0
    if friction.model == "exact":
        ok = s3.is_feasible_exact(stance, pts)
    else:
        ok = s3.is_feasible(stance, pts, edges=friction.edges, cone=friction.cone)
    return int(np.sum(~np.atleast_1d(ok)))


def run_case(spec: Spec, index: int, drawn_samples: dict | None = None) -> dict:
    """The row of case ``index`` (see the module docstring); never raises for a bad case.
    ``drawn_samples``: a dict in which the draws of samples are kept for the next cases of the
    same sample (the friction models of a sample are consecutive cases)."""
    t0 = time.perf_counter()
    g, sample, f, d, t = spec.locate(index)
    friction, dist, lim = spec.frictions[f], spec.disturbance(d), spec.limit(t)
    row = {"case": index, "group": spec.groups[g].name, "sample": sample, "friction": friction.label,
           "disturbance": dist.label, "torque_limits": lim.label,
           "robot": "", "terrain": "", "k": 0, "slope": NAN, "roughness": NAN, "mu": NAN}
    try:
        # the draw and the gravity-only measures of a (sample, friction model) are kept for its
        # next cases (the disturbance and limit models of one sample are consecutive); both
        # are pure functions of the spec and the indices, so the rows do not depend on chunking
        cache = {} if drawn_samples is None else drawn_samples
        # (a key is set only once its value is: a draw that raises raises again for each case)
        if cache.get("sample") != (g, sample):
            cache.clear()
            cache["draw"] = draw(spec, g, sample)
            cache["sample"] = (g, sample)
        drawn = cache["draw"]
        row.update(drawn.drawn)
        if cache.get("friction") != f:
            cache["measure"] = _measure(spec, f, drawn.stance, drawn.com[:2], sample)
            cache["friction"] = f
        base = cache["measure"]
        row.update({k: v for k, v in base.items() if not k.startswith("_")})
        row["com_z"] = float(drawn.com[2])
        notes: list[str] = []
        row.update(ROBUST_NONE if dist.kind == "none" else _robust(friction, dist, drawn, notes))
        row.update(LIMITED_NONE if lim.kind == "none"
                   else _limited(friction, lim, drawn, base["_inner_area"], notes))
        row["notes"] = "; ".join(notes)
        row["error"] = ""
    except Exception as exc:  # recorded, not raised: one bad case must not stop a study
        row.update(_failed(f"{type(exc).__name__}: {exc}".splitlines()[0][:500]))
    row["seconds"] = time.perf_counter() - t0
    return row


def _failed(message: str) -> dict:
    out = {name: None for name in SCHEMA.names}
    for field in SCHEMA:
        if pa.types.is_floating(field.type):
            out[field.name] = NAN
        elif pa.types.is_boolean(field.type):
            out[field.name] = False
        elif pa.types.is_integer(field.type):
            out[field.name] = 0
    for key in ("case", "group", "sample", "friction", "disturbance", "torque_limits", "robot", "terrain",
                "k", "slope", "roughness", "mu", "seconds"):
        out.pop(key)
    out.update(status="error", cons_status="", support=[], robust_status="", scale_status="",
               limited_status="", binding="", binding_joints=[], notes="", error=message)
    return out


def _measure(spec: Spec, f: int, stance: s3.Stance, com: np.ndarray, sample: int) -> dict:
    friction = spec.frictions[f]
    region, t_region = _region(stance, spec, f)
    exact = isinstance(region, s3.ExactSection)
    inner, outer = (region.inner, region.outer) if exact else (region, region)
    sp = s3.support_polygon(stance)
    sp_area = sp.area
    sp_in = sp.intersection(inner).area if not inner.is_empty else 0.0
    lo, hi = s3.margin_bounds(region, com)
    # exact: 1 / 0 / -1 (in, within the certified band, out); polyhedral: in or out
    in_region = int(region.contains(com)) if exact else (1 if region.contains(com) else -1)
    in_sp = bool(sp.contains(com))
    out = {
        "status": region.status, "region_area": inner.area, "region_area_outer": outer.area,
        "region_bounded": bool(outer.is_bounded), "sp_area": sp_area, "sp_in_region": sp_in,
        "sp_unsafe_fraction": 1.0 - sp_in / sp_area if sp_area > 0 else NAN,
        "com_x": float(com[0]), "com_y": float(com[1]), "in_sp": in_sp, "in_region": in_region,
        "margin": float(lo), "margin_upper": float(hi), "margin_sp": float(s3.polygon_margin(sp, com)),
        "unsafe": in_sp and in_region == -1, "overcautious": (not in_sp) and in_region == 1,
        "seconds_region": t_region, "_inner_area": inner.area,
    }
    if friction.label in spec.conservative:
        opts = {} if exact else {"edges": friction.edges, "cone": friction.cone}
        cons = s3.conservative_polygon(stance, friction=friction.model, **opts)
        pts = cons.vertices if len(cons.vertices) else cons.anchors
        checked = spec.oracle_every > 0 and sample % spec.oracle_every == 0 and not cons.is_empty
        out.update({
            "cons_area": cons.area, "cons_status": _status(cons),
            "cons_kept": _area_ratio(cons.area, inner.area),
            "cons_violation": _outside(outer, cons),
            "cons_oracle_points": len(pts) if checked else 0,
            "cons_oracle_failures": _oracle(stance, friction, pts) if checked else 0,
            "margin_cons": float(s3.polygon_margin(cons, com)),
        })
    else:
        out.update({"cons_area": NAN, "cons_status": "", "cons_kept": NAN, "cons_violation": NAN,
                    "cons_oracle_points": 0, "cons_oracle_failures": 0, "margin_cons": NAN})
    n = spec.support_directions
    if n:
        ang = 2 * np.pi * (np.arange(n) + 0.5) / n
        out["support"] = [float(inner.support(d)) if not inner.is_empty else -math.inf
                          for d in np.stack([np.cos(ang), np.sin(ang)], axis=1)]
    else:
        out["support"] = []
    return out


def _friction_options(friction) -> dict:
    """The friction keywords of :func:`stance3d.robust_region` and the margins."""
    if friction.model == "exact":
        return {"friction": "exact", "tol": friction.tol}
    return {"friction": "polyhedral", "edges": friction.edges, "cone": friction.cone}


def _verdict(region, point, exact: bool) -> int:
    """1 in, 0 undecided (between an exact region's bounds), -1 out."""
    if exact:
        return int(region.contains(point))
    return 1 if region.contains(point) else -1


def _limb(body, dist: Disturbance) -> str:
    """The limb of ``body`` that moves: the first of ``dist.limb`` it has (auto: a humanoid's
    ``arm_left``, else its first limb)."""
    from ..limbs import limbs

    table = limbs(body)
    wanted = dist.limb or (("arm_left",) if "arm_left" in table else tuple(table)[:1])
    for name in wanted:
        if name in table:
            return name
    raise ValueError(f"{body.name} has none of the limbs {', '.join(wanted) or '(none)'}; its limbs are "
                     f"{', '.join(table) or 'none'}")


def disturbance_set(dist: Disturbance, sample: Sample) -> tuple[s3.WrenchSet, s3.Stance]:
    """The wrench set of ``dist`` for ``sample`` and the stance that holds it: a box per unit
    weight on the sample's stance, or a limb's motion (N) on the robot's stance with that limb's
    feet lifted when it carries any (same posture, :func:`robots.lump` with ``lift``)."""
    if dist.kind == "box":
        return s3.WrenchSet.box(p=dist.p, q=dist.q), sample.stance
    from ..limbs import limb_disturbance, limb_feet
    from ..lump import lump

    body = sample.body
    limb = _limb(body, dist)
    if limb_feet(body).get(limb):
        body = lump(body.name, q=body.q, terrain=body.terrain, mu=sample.drawn["mu"], place=False,
                    lift=[limb])
    return limb_disturbance(body, limb=limb, qdd=dist.qdd, qd=dist.qd), body.stance


def _optional(notes: list[str], name: str, fn, fallback):
    """``fn()``, or ``fallback`` with a note naming ``name`` when it raises."""
    try:
        return fn()
    except Exception as exc:  # noted: the row's other columns stand
        notes.append(f"{name}: {type(exc).__name__}: {exc}".splitlines()[0][:300])
        return fallback


def _robust(friction, dist: Disturbance, sample: Sample, notes: list[str]) -> dict:
    """The robust columns (module docstring) of one case."""
    from ..robustness import signed_distance

    t = time.perf_counter()
    W, stance = disturbance_set(dist, sample)
    opts = _friction_options(friction)
    c = sample.com
    R = s3.robust_region(stance, W, **opts)
    exact = R.inner is not R.outer
    scale = _optional(notes, "disturbance_scale", lambda: s3.disturbance_scale(stance, c, W, **opts), None)
    force = _optional(notes, "force_margin", lambda: s3.force_margin(stance, c, **opts).value, NAN)
    top = R.max_height()[1]
    return {"robust_status": R.status, "robust_contacts": len(stance), "robust_volume": float(R.volume),
            "robust_area": float(R.slice(float(c[2]), bound="inner").area) if not R.is_empty else 0.0,
            "robust_in": -1 if R.is_empty else _verdict(R, c, exact),
            "robust_margin": float(signed_distance(R.inner, c)), "robust_max_height": float(top),
            "robust_hausdorff": float(R.hausdorff_bound),
            "disturbance_scale": NAN if scale is None else float(scale.value),
            "scale_status": "" if scale is None else str(scale.status), "force_margin": float(force),
            "seconds_robust": time.perf_counter() - t}


def force_limits(lim: Limits, sample: Sample) -> tuple[s3.ForceLimits, s3.Wrench3 | None]:
    """The :class:`stance3d.ForceLimits` of ``lim`` for ``sample`` and the wrench in their units:
    joint torques (N m, :func:`robots.torque_limits` at the sample's posture) with the body's
    weight in newtons, or normal forces per unit weight with unit gravity (``None``)."""
    if lim.kind == "normal":
        return s3.ForceLimits.normal(sample.stance, lim.value), None
    from ..actuation import actuated_joints, torque_limits, weight

    body = sample.body
    if lim.kind == "model":
        tau = None
    elif lim.kind == "nm":
        tau = lim.value
    else:
        idx, _ = actuated_joints(body.model)
        tau = lim.value * np.asarray(body.model.effortLimit, dtype=float)[idx]
    return torque_limits(body, tau), s3.Wrench3(force=weight(body))


def _edge_normals(V: np.ndarray) -> np.ndarray:
    """Outward unit normals of the edges ``V[i] -> V[i + 1]`` of a counter-clockwise polygon."""
    e = np.roll(V, -1, axis=0) - V
    n = np.column_stack([e[:, 1], -e[:, 0]])
    return n / np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]


def _limited(friction, lim: Limits, sample: Sample, region_area: float, notes: list[str]) -> dict:
    """The force-limited columns (module docstring) of one case."""
    t = time.perf_counter()
    limits, wrench = force_limits(lim, sample)
    stance, com = sample.stance, sample.com[:2]
    region = s3.cross_section(stance, wrench=wrench, force_limits=limits, **friction.section_options())
    exact = isinstance(region, s3.ExactSection)
    inner, outer = (region.inner, region.outer) if exact else (region, region)
    lo, hi = s3.margin_bounds(region, com)
    binding, joints = "", []
    V = np.asarray(inner.vertices, dtype=float)
    if region.is_empty:
        binding = str((getattr(region, "stats", None) or {}).get("empty_limit", ""))
    elif inner.is_bounded and len(V) >= 3:
        N = _edge_normals(V)
        edges = BINDING_EDGES if exact else friction.edges
        cone = "inscribed" if exact else friction.cone
        labels = _optional(notes, "binding", lambda: s3.binding_limits(stance, limits, N, wrench=wrench,
                                                                        edges=edges, cone=cone), None)
        if labels is not None:
            # the edge nearest the CoM in the support sense: least n . (V_i - c)
            binding = labels[int(np.argmin(np.einsum("ij,ij->i", N, V - com)))]
            joints = sorted(set(labels))
    return {"limited_status": region.status, "limited_area": float(inner.area),
            "limited_area_outer": float(outer.area), "limited_kept": _area_ratio(inner.area, region_area),
            "limited_in": -1 if region.is_empty else _verdict(region, com, exact),
            "limited_margin": float(lo), "limited_margin_upper": float(hi), "binding": binding,
            "binding_joints": joints, "seconds_limited": time.perf_counter() - t}


def run_chunk(spec: Spec, chunk: int) -> pa.Table:
    """The rows of chunk ``chunk`` as a table of :data:`SCHEMA`."""
    drawn: dict = {}
    rows = [run_case(spec, i, drawn) for i in spec.chunk_range(chunk)]
    return pa.Table.from_pylist(rows, schema=SCHEMA)


__all__ = ["SCHEMA", "TIMING", "Sample", "disturbance_set", "draw", "force_limits", "random_stance",
           "robot_stance", "rough_ground", "run_case", "run_chunk"]
