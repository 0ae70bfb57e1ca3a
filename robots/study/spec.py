"""A study spec: what to sample, with which friction models, read from TOML and checked.

A spec is a frozen :class:`Spec`. Its cases are the product, per stance group, of the group's
samples and the friction models, numbered ``0 .. n_cases - 1`` in the order
``(group, sample, friction)``, so that the models of one sample are neighbours (one chunk).
Every field is checked on reading, and a bad one raises :class:`SpecError` (a
:class:`stance2d.StanceError`) whose one-line message names the key (``stances[1].mu``).

The TOML layout (numbers are SI; angles in degrees; a range is ``[low, high]`` sampled
uniformly, or one number for a constant)::

    [study]
    name = "support_polygon"
    seed = 2026                  # the study's seed: case i draws from (seed, group, sample)
    chunk_size = 1000            # cases per Parquet file (optional, default 1000)

    [[stances]]                  # one or more groups
    name = "random"
    source = "random"            # random stances on rough sloped ground
    count = 90000                # samples
    k = [3, 6]                   # contacts (integers, inclusive)
    slope = [0, 40]              # deg: slope of the ground plane (random azimuth)
    roughness = [0, 0.03]        # m: amplitude of the bumps on it (wavelength 0.25 m)
    mu = [0.2, 1.0]
    half_width = 0.4             # m: feet (x, y) uniform in [-w, w]^2 (optional, default 0.4)

    [[stances]]
    name = "robots"
    source = "robots"            # catalog robots
    robots = "all"               # or a list of catalog names
    count = 5500                 # samples, robots taken in turn
    terrains = ["slope", "random", "trough"]   # drawn uniformly (optional; default all three)
    slope = [0, 30]              # deg, slope and trough angles
    roughness = [0, 0.03]        # m, amplitude of the "random" terrain
    mu = [0.3, 1.0]
    posture = 0.05               # rad: std of the joint perturbation of the standing posture

    [friction]
    models = ["polyhedral:16", "polyhedral:16:circumscribed", "exact:1e-6"]

    [checks]                     # optional
    conservative = true          # the conservative polygon of each case's friction model
                                 # (or a list of the models to compute it for)
    oracle_every = 20            # direct oracle on its vertices every n-th sample (0: never)
    support_directions = 0       # support values of the region in n directions (a list column)

Optional disturbance sets and force (joint-torque) limits, each a list of models. They are
*variants* of a (sample, friction model) case, not crossed with each other: every sample and
friction model has the gravity-only row, then one row per disturbance model that applies to the
sample's group, then one per force-limit model that applies to it, in that order (``(group,
sample, friction, variant)``, the variant fastest). Every row carries the gravity-only columns;
a disturbance row adds the robust ones, a limited row the limited ones. Without these tables a
spec's cases and rows are those it always had (the new columns empty), and so is its hash::

    [disturbance]                # the robust region of each case's stance (stance3d.robust_region)
    com_height = 0.5             # m: a random stance's CoM is this high above its contacts' mean
                                 # height (optional, default 0.5; robots use their own CoM)
    models = [
      # a box of homogeneous coordinates about gravity (stance3d.WrenchSet.box): p the horizontal
      # force per unit weight, q the torque per unit weight (m); each a number h for [-h, h] on
      # every axis, or [[lo, hi], [lo, hi]] (p: x, y) / [[lo, hi], [lo, hi], [lo, hi]] (q: x, y, z)
      {kind = "box", name = "push", p = 0.1, q = 0.02},
      # robots only: a limb's motion (robots.limb_disturbance), |qdd| <= qdd rad/s^2 and
      # |qd| <= qd rad/s on each of its joints; limb: a name or a list, the first name the robot
      # has is used ("auto", the default: a humanoid's arm_left, else the robot's first limb);
      # a limb that carries feet is lifted off the stance (robots.lump(lift=...)) for these rows
      {kind = "limbs", name = "swing", limb = "auto", qdd = 5.0, qd = 0.0},
    ]

    [torque_limits]              # the region with force limits (stance3d.cross_section(force_limits=))
    models = [
      "model",                   # robots only: the model's effortLimit (robots.torque_limits)
      "scale:0.5",               # robots only: 0.5 times effortLimit
      "nm:20",                   # robots only: 20 N m on every actuated joint
      "normal:0.6",              # any stance: each contact's normal force at most 0.6 weights
    ]

A model applies to the groups it can describe: ``limbs``, ``model``, ``scale`` and ``nm`` to
``source = "robots"`` groups only, the others to every group; a model that applies to no group
is a :class:`SpecError` (naming it), and so is a name listed twice. A box's torque is
per unit weight and its force scale is irrelevant: robust regions and disturbance scales are
invariant under scaling the whole wrench set. Disturbed rows compute the robust region with
friction only (as ``robots.analyse(disturbance=)`` does), limited rows the region under gravity
with the limits; their columns are listed in :mod:`robots.study.cases`.
"""

from __future__ import annotations

import hashlib
import json
import math
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

from stance2d.errors import StanceError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

SOURCES = ("random", "robots")
TERRAINS = ("slope", "random", "trough")
CONES = ("inscribed", "circumscribed")
DISTURBANCE_KINDS = ("box", "limbs")
LIMIT_KINDS = ("model", "scale", "nm", "normal")
LIMIT_FORMS = '"model", "scale:S", "nm:T" or "normal:F"'
ROBOT_ONLY = ("limbs", "model", "scale", "nm")
DEFAULT_CHUNK = 1000
DEFAULT_COM_HEIGHT = 0.5  # m above a random stance's contacts' mean height


class SpecError(StanceError):
    """A study spec that cannot be run; the message names the key."""


@dataclass(frozen=True)
class Range:
    """A uniform range ``[lo, hi]`` (``lo == hi``: a constant)."""

    lo: float
    hi: float

    def draw(self, rng) -> float:
        return self.lo if self.lo == self.hi else float(rng.uniform(self.lo, self.hi))


@dataclass(frozen=True)
class Friction:
    """One friction model: ``"exact"`` with ``tol`` (m), or ``"polyhedral"`` with ``edges`` and
    ``cone``. ``label`` is its text form (``"exact:1e-06"``, ``"polyhedral:16:inscribed"``)."""

    model: str
    edges: int = 0
    cone: str = ""
    tol: float = 0.0

    @property
    def label(self) -> str:
        return f"exact:{self.tol:g}" if self.model == "exact" else f"polyhedral:{self.edges}:{self.cone}"

    def section_options(self) -> dict:
        """The keyword arguments of :func:`stance3d.cross_section` for this model."""
        if self.model == "exact":
            return {"friction": "exact", "tol": self.tol}
        return {"friction": "polyhedral", "edges": self.edges, "cone": self.cone}


@dataclass(frozen=True)
class Disturbance:
    """One disturbance model: ``"none"`` (the gravity-only row), a ``"box"`` of homogeneous
    coordinates (``p`` the horizontal force per unit weight, ``q`` the torque per unit weight, m;
    intervals per axis) or a ``"limbs"`` motion (``limb`` names to choose from, ``()`` for auto;
    ``qdd`` rad/s^2, ``qd`` rad/s). ``label`` is ``""`` for none, else ``name``."""

    kind: str = "none"
    name: str = ""
    p: tuple = ((0.0, 0.0), (0.0, 0.0))
    q: tuple = ((0.0, 0.0), (0.0, 0.0), (0.0, 0.0))
    limb: tuple[str, ...] = ()
    qdd: float = 0.0
    qd: float = 0.0

    @property
    def label(self) -> str:
        return "" if self.kind == "none" else self.name

    def applies(self, source: str) -> bool:
        return self.kind not in ROBOT_ONLY or source == "robots"


@dataclass(frozen=True)
class Limits:
    """One force-limit model: ``"none"``, ``"model"`` (effortLimit), ``"scale"`` (``value`` times
    effortLimit), ``"nm"`` (``value`` N m per actuated joint) or ``"normal"`` (normal forces at most
    ``value`` weights). ``label`` is its text form (``""`` for none)."""

    kind: str = "none"
    value: float = 0.0

    @property
    def label(self) -> str:
        if self.kind in ("none", "model"):
            return "" if self.kind == "none" else "model"
        return f"{self.kind}:{self.value:g}"

    def applies(self, source: str) -> bool:
        return self.kind not in ROBOT_ONLY or source == "robots"


NO_DISTURBANCE = Disturbance()
NO_LIMITS = Limits()


@dataclass(frozen=True)
class Group:
    """One group of stances (see the module docstring for the fields)."""

    name: str
    source: str
    count: int
    mu: Range
    slope: Range
    roughness: Range
    k: tuple[int, int] = (4, 4)
    half_width: float = 0.4
    robots: tuple[str, ...] = ()
    terrains: tuple[str, ...] = TERRAINS
    posture: float = 0.0


@dataclass(frozen=True)
class Spec:
    """A checked study spec. ``cases`` counts every (sample, friction model) pair."""

    name: str
    seed: int
    chunk_size: int
    groups: tuple[Group, ...]
    frictions: tuple[Friction, ...]
    conservative: tuple[str, ...] = ()
    oracle_every: int = 0
    support_directions: int = 0
    disturbances: tuple[Disturbance, ...] = ()
    limits: tuple[Limits, ...] = ()
    com_height: float = DEFAULT_COM_HEIGHT

    def variants(self, group: int) -> tuple[tuple[int, int], ...]:
        """The ``(disturbance, limits)`` index pairs of a (sample, friction) of group ``group``,
        in case order; ``-1`` is none: ``(-1, -1)`` (gravity only), then ``(d, -1)`` per
        disturbance model and ``(-1, t)`` per limit model that applies to the group."""
        source = self.groups[group].source
        return ((-1, -1), *((d, -1) for d, m in enumerate(self.disturbances) if m.applies(source)),
                *((-1, t) for t, m in enumerate(self.limits) if m.applies(source)))

    def disturbance(self, d: int) -> Disturbance:
        return NO_DISTURBANCE if d < 0 else self.disturbances[d]

    def limit(self, t: int) -> Limits:
        return NO_LIMITS if t < 0 else self.limits[t]

    def per_sample(self, group: int) -> int:
        """Cases per sample of group ``group``: friction models times variants."""
        return len(self.frictions) * len(self.variants(group))

    @property
    def cases(self) -> int:
        return sum(g.count * self.per_sample(i) for i, g in enumerate(self.groups))

    @property
    def chunks(self) -> int:
        return -(-self.cases // self.chunk_size)

    def chunk_range(self, c: int) -> range:
        return range(c * self.chunk_size, min(self.cases, (c + 1) * self.chunk_size))

    def locate(self, index: int) -> tuple[int, int, int, int, int]:
        """``(group, sample, friction, disturbance, limits)`` indices of case ``index`` (``-1``:
        none, :meth:`variants`)."""
        if not 0 <= index < self.cases:
            raise SpecError(f"case {index} is not in 0..{self.cases - 1}")
        for g, group in enumerate(self.groups):
            variants = self.variants(g)
            per = len(self.frictions) * len(variants)
            n = group.count * per
            if index < n:
                sample, rest = divmod(index, per)
                f, v = divmod(rest, len(variants))
                return (g, sample, f, *variants[v])
            index -= n
        raise AssertionError("unreachable")

    def to_dict(self) -> dict:
        out = asdict(self)
        # a spec without disturbances and limits hashes as it did before they existed, so its
        # study folders still resume
        if not self.disturbances and not self.limits:
            for key in ("disturbances", "limits", "com_height"):
                out.pop(key)
        return out

    @property
    def hash(self) -> str:
        """SHA-256 of the checked spec (canonical JSON): equal for specs that mean the same."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()


# ------------------------------------------------------------------------ reading


def _take(table: dict, key: str, where: str, kinds: tuple, default=...):
    if key not in table:
        if default is ...:
            raise SpecError(f"{where}.{key}: missing")
        return default
    value = table[key]
    if isinstance(value, bool) and bool not in kinds:
        raise SpecError(f"{where}.{key}: expected {_kind_names(kinds)}, got {value!r}")
    if not isinstance(value, kinds):
        raise SpecError(f"{where}.{key}: expected {_kind_names(kinds)}, got {value!r}")
    return value


def _kind_names(kinds: tuple) -> str:
    names = {int: "an integer", float: "a number", str: "a string", list: "a list", bool: "true or false",
             dict: "a table"}
    return " or ".join(names[k] for k in kinds)


def _unknown(table: dict, allowed: set, where: str) -> None:
    extra = sorted(set(table) - allowed)
    if extra:
        raise SpecError(f"{where}.{extra[0]}: unknown key (expected one of {', '.join(sorted(allowed))})")


def _number(x, key: str) -> float:
    if isinstance(x, bool) or not isinstance(x, int | float):
        raise SpecError(f"{key}: expected a number, got {x!r}")
    x = float(x)
    if not math.isfinite(x):
        raise SpecError(f"{key}: must be finite, got {x}")
    return x


def _range(table: dict, key: str, where: str, low: float, high: float, default=...) -> Range:
    """A number or ``[lo, hi]`` within ``[low, high]``."""
    name = f"{where}.{key}"
    raw = _take(table, key, where, (int, float, list), default)
    if isinstance(raw, Range):
        return raw
    if isinstance(raw, list):
        if len(raw) != 2:
            raise SpecError(f"{name}: a range is [low, high], got {raw!r}")
        lo, hi = (_number(v, name) for v in raw)
    else:
        lo = hi = _number(raw, name)
    if lo > hi:
        raise SpecError(f"{name}: low {lo:g} is above high {hi:g}")
    if lo < low or hi > high:
        raise SpecError(f"{name}: must lie in [{low:g}, {high:g}], got [{lo:g}, {hi:g}]")
    return Range(lo, hi)


def _count(table: dict, key: str, where: str, minimum: int, default=...) -> int:
    v = _take(table, key, where, (int,), default)
    if v < minimum:
        raise SpecError(f"{where}.{key}: must be an integer >= {minimum}, got {v}")
    return int(v)


def parse_friction(text: object, where: str) -> Friction:
    """``"exact"``, ``"exact:TOL"``, ``"polyhedral"``, ``"polyhedral:N"`` or
    ``"polyhedral:N:inscribed|circumscribed"``."""
    if not isinstance(text, str):
        raise SpecError(f"{where}: expected a friction model string, got {text!r}")
    parts = text.strip().lower().split(":")
    if parts[0] == "exact" and len(parts) <= 2:
        try:
            tol = float(parts[1]) if len(parts) == 2 else 1e-6
        except ValueError:
            raise SpecError(f"{where}: exact:TOL needs a number, got {text!r}") from None
        if not (math.isfinite(tol) and tol > 0):
            raise SpecError(f"{where}: the exact tolerance must be > 0, got {text!r}")
        return Friction("exact", tol=tol)
    if parts[0] == "polyhedral" and len(parts) <= 3:
        edges = parts[1] if len(parts) >= 2 else "8"
        if not edges.isdigit() or int(edges) < 3:
            raise SpecError(f"{where}: the number of edges must be an integer >= 3, got {text!r}")
        cone = parts[2] if len(parts) == 3 else "inscribed"
        if cone not in CONES:
            raise SpecError(f"{where}: the cone must be inscribed or circumscribed, got {text!r}")
        return Friction("polyhedral", edges=int(edges), cone=cone)
    raise SpecError(f"{where}: expected exact[:TOL] or polyhedral[:N[:inscribed|circumscribed]], "
                    f"got {text!r}")


def _group(table: object, where: str) -> Group:
    if not isinstance(table, dict):
        raise SpecError(f"{where}: expected a table")
    source = _take(table, "source", where, (str,))
    if source not in SOURCES:
        raise SpecError(f"{where}.source: expected random or robots, got {source!r}")
    common = {"name", "source", "count", "mu", "slope", "roughness"}
    name = _take(table, "name", where, (str,), source)
    count = _count(table, "count", where, 1)
    mu = _range(table, "mu", where, 0.0, 10.0)
    if source == "random":
        _unknown(table, common | {"k", "half_width"}, where)
        slope = _range(table, "slope", where, 0.0, 89.0)
        rough = _range(table, "roughness", where, 0.0, 1.0, Range(0.0, 0.0))
        k = _range(table, "k", where, 1, 64)
        if k.lo != int(k.lo) or k.hi != int(k.hi):
            raise SpecError(f"{where}.k: contacts must be whole numbers, got [{k.lo:g}, {k.hi:g}]")
        hw = _range(table, "half_width", where, 1e-3, 100.0, Range(0.4, 0.4))
        if hw.lo != hw.hi:
            raise SpecError(f"{where}.half_width: must be one number (m)")
        return Group(name, source, count, mu, slope, rough, (int(k.lo), int(k.hi)), hw.lo)
    from ..catalog import NAMES

    _unknown(table, common | {"robots", "terrains", "posture"}, where)
    robots = _take(table, "robots", where, (str, list), "all")
    robots = list(NAMES) if robots == "all" else ([robots] if isinstance(robots, str) else robots)
    if not robots:
        raise SpecError(f"{where}.robots: the list is empty")
    for r in robots:
        if r not in NAMES:
            raise SpecError(f"{where}.robots: unknown robot {r!r} (the catalog has {', '.join(NAMES)})")
    terrains = _take(table, "terrains", where, (list,), list(TERRAINS))
    for t in terrains:
        if t not in TERRAINS:
            raise SpecError(f"{where}.terrains: unknown terrain {t!r} (expected {', '.join(TERRAINS)})")
    if not terrains:
        raise SpecError(f"{where}.terrains: the list is empty")
    slope = _range(table, "slope", where, 0.0, 60.0)
    rough = _range(table, "roughness", where, 0.0, 0.2, Range(0.0, 0.0))
    posture = _range(table, "posture", where, 0.0, 1.0, Range(0.0, 0.0))
    if posture.lo != posture.hi:
        raise SpecError(f"{where}.posture: must be one number (rad)")
    return Group(name, source, count, mu, slope, rough, robots=tuple(robots), terrains=tuple(terrains),
                 posture=posture.lo)


def _intervals(raw: object, axes: int, key: str) -> tuple:
    """A number ``h`` (``[-h, h]`` on every axis) or ``axes`` ``[lo, hi]`` pairs."""
    if isinstance(raw, bool):
        raise SpecError(f"{key}: expected a number or {axes} [low, high] pairs, got {raw!r}")
    if isinstance(raw, int | float):
        h = _number(raw, key)
        if h < 0:
            raise SpecError(f"{key}: a half-width must be >= 0, got {h:g}")
        return ((-h, h),) * axes
    if not isinstance(raw, list) or len(raw) != axes:
        raise SpecError(f"{key}: expected a number or {axes} [low, high] pairs, got {raw!r}")
    out = []
    for i, pair in enumerate(raw):
        if not isinstance(pair, list) or len(pair) != 2:
            raise SpecError(f"{key}[{i}]: expected [low, high], got {pair!r}")
        lo, hi = (_number(v, f"{key}[{i}]") for v in pair)
        if lo > hi:
            raise SpecError(f"{key}[{i}]: low {lo:g} is above high {hi:g}")
        out.append((lo, hi))
    return tuple(out)


def parse_disturbance(raw: object, where: str) -> Disturbance:
    """A table ``{kind = "box" | "limbs", name, ...}`` (module docstring)."""
    if not isinstance(raw, dict):
        raise SpecError(f"{where}: expected a table {{kind = \"box\" | \"limbs\", ...}}, got {raw!r}")
    kind = _take(raw, "kind", where, (str,))
    if kind not in DISTURBANCE_KINDS:
        raise SpecError(f"{where}.kind: expected box or limbs, got {kind!r}")
    name = _take(raw, "name", where, (str,), kind)
    if not name or name == "none":
        raise SpecError(f"{where}.name: must be a non-empty name other than 'none', got {name!r}")
    if kind == "box":
        _unknown(raw, {"kind", "name", "p", "q"}, where)
        p = _intervals(_take(raw, "p", where, (int, float, list), 0.0), 2, f"{where}.p")
        q = _intervals(_take(raw, "q", where, (int, float, list), 0.0), 3, f"{where}.q")
        return Disturbance("box", name, p=p, q=q)
    _unknown(raw, {"kind", "name", "limb", "qdd", "qd"}, where)
    limb = _take(raw, "limb", where, (str, list), "auto")
    limb = [limb] if isinstance(limb, str) else limb
    if not limb or not all(isinstance(x, str) and x for x in limb):
        raise SpecError(f"{where}.limb: expected a limb name or a list of them, got {limb!r}")
    if "auto" in limb and limb != ["auto"]:
        raise SpecError(f"{where}.limb: 'auto' stands alone, got {limb!r}")
    qdd = _range(raw, "qdd", where, 0.0, 1e6, Range(1.0, 1.0))
    qd = _range(raw, "qd", where, 0.0, 1e3, Range(0.0, 0.0))
    for key, r in (("qdd", qdd), ("qd", qd)):
        if r.lo != r.hi:
            raise SpecError(f"{where}.{key}: must be one number")
    if qdd.lo == 0 and qd.lo == 0:
        raise SpecError(f"{where}: qdd and qd are both 0 (no motion: the gravity-only row)")
    return Disturbance("limbs", name, limb=() if limb == ["auto"] else tuple(limb), qdd=qdd.lo, qd=qd.lo)


def parse_limits(raw: object, where: str) -> Limits:
    """``"model"``, ``"scale:S"``, ``"nm:T"`` or ``"normal:F"``."""
    if not isinstance(raw, str):
        raise SpecError(f"{where}: expected {LIMIT_FORMS}, got {raw!r}")
    kind, colon, rest = raw.strip().lower().partition(":")
    if kind == "model" and not colon:
        return Limits(kind)
    if kind in ("scale", "nm", "normal") and colon:
        try:
            value = float(rest)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and value > 0):
            raise SpecError(f"{where}: {kind}:VALUE needs a number > 0, got {raw!r}")
        return Limits(kind, value)
    raise SpecError(f"{where}: expected {LIMIT_FORMS}, got {raw!r}")


def _factor(data: dict, key: str, parse_one, groups: tuple[Group, ...], extra: set) -> tuple[tuple, dict]:
    """The model list of the optional table ``key`` (``()`` when absent), checked against the
    groups: every model applies to some group."""
    table = _take(data, key, "spec", (dict,), None)
    if table is None:
        return (), {}
    _unknown(table, {"models"} | extra, key)
    raw = _take(table, "models", key, (list,))
    if not raw:
        raise SpecError(f"{key}.models: at least one model is needed (leave the table out for none)")
    models = tuple(parse_one(m, f"{key}.models[{i}]") for i, m in enumerate(raw))
    labels = [m.label for m in models]
    if len(set(labels)) != len(labels):
        dup = next(lab for lab in labels if labels.count(lab) > 1)
        raise SpecError(f"{key}.models: {dup!r} is listed twice")
    for i, m in enumerate(models):
        if not any(m.applies(g.source) for g in groups):
            raise SpecError(f"{key}.models[{i}]: {m.label!r} applies to catalog robots only and no "
                            "[[stances]] group has source = \"robots\"")
    return models, table


def parse(data: dict) -> Spec:
    """Check a spec given as the dict TOML reads into."""
    _unknown(data, {"study", "stances", "friction", "checks", "disturbance", "torque_limits"}, "spec")
    study = _take(data, "study", "spec", (dict,))
    _unknown(study, {"name", "seed", "chunk_size"}, "study")
    name = _take(study, "name", "study", (str,))
    seed = _count(study, "seed", "study", 0)
    chunk = _count(study, "chunk_size", "study", 1, DEFAULT_CHUNK)
    raw = _take(data, "stances", "spec", (list,))
    if not raw:
        raise SpecError("stances: at least one [[stances]] group is needed")
    groups = tuple(_group(t, f"stances[{i}]") for i, t in enumerate(raw))
    names = [g.name for g in groups]
    if len(set(names)) != len(names):
        raise SpecError(f"stances: group names must differ, got {names}")
    fr = _take(data, "friction", "spec", (dict,))
    _unknown(fr, {"models"}, "friction")
    models = _take(fr, "models", "friction", (list,))
    if not models:
        raise SpecError("friction.models: at least one model is needed")
    frictions = tuple(parse_friction(m, f"friction.models[{i}]") for i, m in enumerate(models))
    if len({f.label for f in frictions}) != len(frictions):
        raise SpecError("friction.models: a model is listed twice")
    checks = _take(data, "checks", "spec", (dict,), {})
    _unknown(checks, {"conservative", "oracle_every", "support_directions"}, "checks")
    cons = _take(checks, "conservative", "checks", (bool, list), True)
    if isinstance(cons, bool):
        cons = [f.label for f in frictions] if cons else []
    else:
        labels = [f.label for f in frictions]
        cons = [parse_friction(m, f"checks.conservative[{i}]").label for i, m in enumerate(cons)]
        for i, c in enumerate(cons):
            if c not in labels:
                raise SpecError(f"checks.conservative[{i}]: {c} is not one of friction.models")
    disturbances, dtable = _factor(data, "disturbance", parse_disturbance, groups, {"com_height"})
    height = _range(dtable, "com_height", "disturbance", 0.0, 100.0,
                    Range(DEFAULT_COM_HEIGHT, DEFAULT_COM_HEIGHT))
    if height.lo != height.hi:
        raise SpecError("disturbance.com_height: must be one number (m)")
    limits, _ = _factor(data, "torque_limits", parse_limits, groups, set())
    return Spec(name, seed, chunk, groups, frictions, conservative=tuple(cons),
                oracle_every=_count(checks, "oracle_every", "checks", 0, 0),
                support_directions=_count(checks, "support_directions", "checks", 0, 0),
                disturbances=disturbances, limits=limits,
                com_height=height.lo)


def loads(text: str, where: str = "spec") -> Spec:
    """A :class:`Spec` from TOML text."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{where}: not valid TOML ({exc})") from None
    try:
        return parse(data)
    except SpecError as exc:
        raise SpecError(f"{where}: {exc}") from None


def load(path: str | Path) -> Spec:
    """A :class:`Spec` from a TOML file."""
    p = Path(path)
    if not p.is_file():
        raise SpecError(f"{path}: no such spec file")
    return loads(p.read_text(), str(path))


__all__ = ["NO_DISTURBANCE", "NO_LIMITS", "Disturbance", "Friction", "Group", "Limits", "Range", "Spec",
           "SpecError", "load", "loads", "parse", "parse_disturbance", "parse_friction", "parse_limits"]
