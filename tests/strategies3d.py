"""Hypothesis strategies and shared assertions for the stance3d tests.

Stances are uneven terrains: contact points within about a metre, inward normals tilted up to
``TILT_MAX`` degrees from the vertical in any azimuth (so cone edges may point sideways or down,
and regions come out empty, degenerate, bounded and unbounded), friction coefficients in
``[0, MU_MAX]``. As in ``strategies.py``, coordinates and angles are drawn on grids (1 mm, whole
degrees) as well as as arbitrary floats, so exact degeneracies (equal heights, coincident
contacts, vertical normals, mu = 0) are common while general positions still appear.

mu is either exactly 0 or at least ``MU_MIN``: a cone of half-angle 1e-9 rad is a frictionless
contact to one method's tolerance and a cone to another's, which is not a meaningful comparison
(the philosophy of ``strategies.snapped``; see ``SNAP_DEG`` for angles and positions).
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

import stance3d as s3
from stance2d import ConvexPolygon

TILT_MAX = 80.0  # deg: steepest normal
MU_MAX = 1.2
MU_MIN = 0.05  # smallest non-zero mu
EDGES = (4, 8, 16)
CONES = ("inscribed", "circumscribed")

# LP-exact geometry: the shadow simplex recomputes each vertex from its basis and certifies it
# to 1e-9 of primal/dual violation on metre-sized data (in practice ~1e-14 m), the double
# description is exact arithmetic on the same data, and the iterative projection is asked for a
# certified 1e-10 m. 1e-9 m, relative beyond 1 m (rounding grows with the distance of a vertex
# from the origin), leaves orders of margin.
TOL = 1e-9
PROJECTION_TOL = 1e-10

# The oracle solves its LP with HiGHS' default feasibility tolerance (1e-7 on equations
# normalised by |f|, i.e. 1e-7 m of torque offset), so CoM points at least 1e-6 m from the
# boundary are classified without ambiguity.
ORACLE_MARGIN = 1e-6

# Tolerance-level degeneracies. Each method decides "this torque is zero" with its own
# tolerance (the shadow's certificate 1e-9, HiGHS 1e-7 / 1e-10, cdd its own), so data whose
# exact region hinges on a quantity of ~1e-10 (a frictionless normal 1e-6 rad out of the plane
# of the contacts, times a 1e-4 m lever arm) has no meaningful answer to compare. Inputs are
# therefore exact where they are special and clearly away from it otherwise: angles are whole
# degrees or floats at least SNAP_DEG from the multiples of 90 deg (the axes the grids favour),
# positions are on a 1 mm or a 0.1 mm grid, mu is 0 or at least MU_MIN. The smallest
# non-zero torque such data make is then ~ sin(SNAP_DEG)^2 * 1e-4 m ~ 1e-8 m, above the
# tolerances. Nearly degenerate data get their own tests (normals tilted by rounding).
SNAP_DEG = 0.5


# ---------------------------------------------------------------- scalars


def mus3(high: float = MU_MAX) -> st.SearchStrategy[float]:
    """``0`` exactly, a round value, or a float in ``[MU_MIN, high]``."""
    rounds = [m for m in (0.1, 0.25, 0.5, 0.6, 1.0) if m <= high]
    return st.one_of(st.just(0.0), st.sampled_from(rounds), st.floats(MU_MIN, high))


def snap_angle(v: float, within: float = SNAP_DEG) -> float:
    """``v`` (deg), moved onto the nearest multiple of 90 deg when within ``within`` of it."""
    near = 90.0 * round(v / 90.0)
    return near if abs(v - near) < within else v


def angles(lo: float, hi: float) -> st.SearchStrategy[float]:
    """Angles (deg) in ``[lo, hi]``: whole degrees, or floats kept ``SNAP_DEG`` away from the
    multiples of 90 deg (snapped onto them when closer)."""
    choices = [st.floats(lo, hi).map(snap_angle).filter(lambda v: lo <= v <= hi)]
    if math.ceil(lo) <= math.floor(hi):
        choices.append(st.integers(math.ceil(lo), math.floor(hi)).map(float))
    return st.one_of(*choices)


def coord(half: float) -> st.SearchStrategy[float]:
    """Metres in ``[-half, half]`` on a 1 mm grid or a 0.1 mm grid."""
    n = round(half * 1000)
    return st.one_of(st.integers(-n, n).map(lambda i: i / 1000.0),
                     st.floats(-half, half).map(lambda v: round(v, 4)))


xs3 = coord(0.5)
ys3 = coord(0.5)
zs3 = st.one_of(st.just(0.0), coord(0.3))


def unit_normal(tilt_deg: float, azimuth_deg: float) -> np.ndarray:
    """The unit vector tilted ``tilt_deg`` from +z towards the horizontal azimuth ``azimuth_deg``."""
    t, a = math.radians(tilt_deg), math.radians(azimuth_deg)
    return np.array([math.sin(t) * math.cos(a), math.sin(t) * math.sin(a), math.cos(t)])


def rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation by ``angle`` radians about the unit ``axis`` (Rodrigues)."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * K @ K


# ---------------------------------------------------------------- stances

friction_models = st.tuples(st.sampled_from(EDGES), st.sampled_from(CONES))


@st.composite
def contacts3d(draw, tilt_max: float = TILT_MAX, mu_max: float = MU_MAX) -> s3.Contact:
    """A contact at a random point with its normal tilted at most ``tilt_max`` deg."""
    n = unit_normal(draw(angles(0.0, tilt_max)), draw(angles(-180.0, 180.0)))
    return s3.Contact((draw(xs3), draw(ys3), draw(zs3)), n, draw(mus3(mu_max)))


@st.composite
def stances3d(draw, min_k: int = 3, max_k: int = 8, tilt_max: float = TILT_MAX,
              mu_max: float = MU_MAX) -> s3.Stance:
    """``min_k..max_k`` contacts on uneven terrain (see the module docstring)."""
    k = draw(st.integers(min_k, max_k))
    contacts = [draw(contacts3d(tilt_max, mu_max)) for _ in range(k)]
    if k >= 2 and draw(st.booleans()):
        # make a degeneracy likely: copy the height, or the whole position, of another contact
        i, j = draw(st.integers(0, k - 1)), draw(st.integers(0, k - 1))
        c = contacts[j]
        if draw(st.booleans()):
            pos = contacts[i].position.copy()
        else:
            pos = np.array([c.position[0], c.position[1], contacts[i].position[2]])
        contacts[j] = s3.Contact(pos, c.normal, c.mu)
    return s3.Stance(contacts)


few_contact_stances = stances3d(min_k=1, max_k=2)
any_stances = st.one_of(stances3d(), few_contact_stances)


@st.composite
def planar_rows(draw, min_k: int = 1, max_k: int = 6) -> list[tuple[float, float, float, float]]:
    """``[(x, z, tilt_deg, mu), ...]``: contacts and normals in the vertical x-z plane (tilt
    towards +x, as ``strategies.unit_from_tilt``)."""
    k = draw(st.integers(min_k, max_k))
    return [(draw(xs3), draw(zs3), draw(angles(-TILT_MAX, TILT_MAX)), draw(mus3())) for _ in range(k)]


# ---------------------------------------------------------------- wrenches

TILT_FORCE = 30.0  # deg: largest angle of the external force from straight down
Q_MAX = 0.1  # m: |torque| / |force| per axis


@st.composite
def wrenches3(draw, tilt_max: float = TILT_FORCE):
    """A force within ``tilt_max`` deg of straight down (any azimuth, 0.1..1000 N) and a torque
    of up to ``Q_MAX`` m times it about each axis (or none)."""
    mag = draw(st.one_of(st.just(1.0), st.floats(0.1, 1000.0)))
    f = -mag * unit_normal(draw(angles(0.0, tilt_max)), draw(angles(-180.0, 180.0)))
    if draw(st.booleans()):
        tau = np.zeros(3)
    else:
        # snapped like every other input: a torque of 1e-205 N m about the vertical is exactly
        # impossible for one point contact and balanced within any solver's tolerance
        tau = mag * np.array([draw(st.floats(-Q_MAX, Q_MAX).map(lambda v: 0.0 if abs(v) < 1e-6 else v))
                              for _ in range(3)])
    return s3.Wrench3(force=f, torque=tau)



# ---------------------------------------------------------------- regions


def scale_of(*regions: ConvexPolygon) -> float:
    """Size (m, at least 1) against which the tolerances of these regions are relative."""
    s = 1.0
    for R in regions:
        if not R.is_empty:
            pts = R.vertices if len(R.vertices) else R.anchors
            s = max(s, float(np.abs(pts).max(initial=0.0)))
    return s


def close(a: float, b: float, tol: float = TOL) -> bool:
    """``a`` and ``b`` agree to ``tol`` metres, relative beyond 1 m; infinities must match."""
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def assert_well_formed(R: ConvexPolygon, what: str = "") -> None:
    """No field of a region is NaN, and its two descriptions are one set: every vertex satisfies
    every half-plane, and the half-planes alone (``normals @ x <= offsets``) give back the same
    set, bounded exactly when the region is (``contains`` and ``distance`` use the half-planes,
    ``vertices`` and ``support`` the vertices)."""
    for name in ("normals", "offsets", "vertices", "rays", "anchors"):
        arr = getattr(R, name)
        assert np.all(np.isfinite(arr)), f"{what}: {name} not finite: {arr}"
    assert not math.isnan(R.area), what
    if R.is_empty:
        return
    if len(R.normals):
        assert np.allclose(np.linalg.norm(R.normals, axis=1), 1.0, atol=1e-12), what
    if len(R.rays):
        assert np.allclose(np.linalg.norm(R.rays, axis=1), 1.0, atol=1e-12), what
    eps = TOL * scale_of(R)
    if len(R.vertices):
        assert np.all(R.contains(R.vertices, tol=eps)), (what, R.vertices, R.normals, R.offsets)
    H = ConvexPolygon.from_halfplanes(R.normals, R.offsets)
    assert not H.is_empty and H.is_bounded == R.is_bounded, (what, R.vertices, R.normals, R.offsets)
    assert H.hausdorff(R) <= eps, (what, H.hausdorff(R), R.vertices, H.vertices)


def assert_same_region(a: ConvexPolygon, b: ConvexPolygon, what: str = "", tol: float = TOL) -> None:
    """Same emptiness and boundedness, Hausdorff distance within ``tol`` (relative beyond 1 m)."""
    assert a.is_empty == b.is_empty, (what, a, b)
    if a.is_empty:
        return
    assert a.is_bounded == b.is_bounded, (what, a, b)
    d = a.hausdorff(b)
    assert d <= tol * scale_of(a, b), (what, d, a.vertices, b.vertices, a.rays, b.rays)


# directions for support comparisons: an irrational offset keeps them off the axes, along which
# rays often lie (a direction within rounding of perpendicular to a ray is inf to one and finite
# to the other)
DIRECTIONS = np.stack([np.cos(2 * np.pi * (np.arange(48) + 0.3771) / 48),
                       np.sin(2 * np.pi * (np.arange(48) + 0.3771) / 48)], axis=1)


def assert_contains(big: ConvexPolygon, small: ConvexPolygon, what: str = "", tol: float = TOL) -> None:
    """``small ⊆ big``: the vertices (or boundary anchors) of ``small`` lie in ``big`` and its
    support values are no larger in every direction of ``DIRECTIONS`` (which covers the rays)."""
    if small.is_empty:
        return
    assert not big.is_empty, (what, small)
    eps = tol * scale_of(big, small)
    pts = small.vertices if len(small.vertices) else small.anchors
    assert np.all(big.contains(pts, tol=eps)), (what, pts, big.vertices, big.rays)
    for d in DIRECTIONS:
        hs, hb = small.support(d), big.support(d)
        assert hs <= hb + eps, (what, d, hs, hb)


def slack(R: ConvexPolygon, x: np.ndarray) -> np.ndarray:
    """Largest constraint violation (m) of each point; negative inside."""
    if len(R.normals) == 0:
        return np.full(len(x), -np.inf)
    return np.max(x @ R.normals.T - R.offsets, axis=1)


def inside_points(R: ConvexPolygon, rng: np.random.Generator, n: int = 8) -> np.ndarray:
    """Points of a non-empty region at least ``ORACLE_MARGIN`` (relative) inside its boundary:
    convex combinations of its vertices, pushed along its rays when unbounded. Empty for
    regions without interior."""
    v = R.vertices if len(R.vertices) else R.anchors[:1]
    pts = rng.dirichlet(np.ones(len(v)), size=n) @ v
    if len(R.rays):
        r = R.rays[rng.integers(0, len(R.rays), size=n)]
        pts = np.vstack([pts, pts + rng.uniform(0, 5, size=(n, 1)) * r])
    pts = pts[np.abs(pts).max(axis=1) < 1e3]
    scale = max(1.0, float(np.abs(pts).max(initial=0.0)))
    return pts[slack(R, pts) < -ORACLE_MARGIN * scale]


def outside_points(R: ConvexPolygon, rng: np.random.Generator, n: int = 8) -> np.ndarray:
    """Points violating a half-plane of the region by at least ``ORACLE_MARGIN`` (relative): just
    and far beyond its vertices (seen from an inner point), and random points in a 3 m box."""
    box = rng.uniform(-3, 3, size=(n, 2))
    if R.is_empty:
        return box
    v = R.vertices if len(R.vertices) else R.anchors
    c = v.mean(axis=0)
    if len(R.rays):
        c = c + R.rays.sum(axis=0)  # an inner point along the recession cone
    far = v[rng.integers(0, len(v), size=n)]
    beyond = c + (1.0 + 10.0 ** rng.uniform(-5, 0, size=(n, 1))) * (far - c)
    # and sideways off the vertices, which for points and segments is the only way out
    side = far + 10.0 ** rng.uniform(-5, 0, size=(n, 1)) * rng.normal(size=(n, 2))
    x = np.vstack([beyond, side, box])
    x = x[np.abs(x).max(axis=1) < 1e3]
    scale = max(1.0, float(np.abs(x).max(initial=0.0)))
    # clear of the boundary by the half-plane violation, not the distance: beyond a sharp vertex
    # (interior angle theta) a point at distance d violates the edges by only d sin(theta / 2),
    # which is what contains()'s tolerance and the oracle's torque residual measure
    return x[slack(R, x) > ORACLE_MARGIN * scale]


def vertical_in_cone(stance: s3.Stance, edges: int, cone: str) -> np.ndarray:
    """Signed margin (tangent-plane units) of ``e_z`` inside each contact's polyhedral cone:
    positive inside, negative outside, computed geometrically from the cone's cross-section
    at unit normal force (a polygon with vertices ``mu' (cos phi_j, sin phi_j)`` in ``(t1, t2)``)."""
    t1, t2 = s3.tangent_frame(stance.normals)
    gens = s3.cone_edges(stance.normals, stance.mu, edges, cone)
    out = []
    for i, n in enumerate(stance.normals):
        if n[2] <= 0:
            out.append(-np.inf)
            continue
        q = np.array([t1[i] @ [0, 0, 1], t2[i] @ [0, 0, 1]]) / n[2]  # e_z / n_z - n
        rim = gens[i] - n
        poly = ConvexPolygon.from_points(np.stack([rim @ t1[i], rim @ t2[i]], axis=1))
        if poly.dimension < 2:  # mu = 0: the cone is the normal's ray
            out.append(-float(np.linalg.norm(q)) if np.linalg.norm(q) > 0 else 0.0)
            continue
        out.append(-float(slack(poly, q[None])[0]) if poly.contains(q) else -float(poly.distance(q)))
    return np.array(out)


@st.composite
def upright_stances(draw, min_k: int = 1, max_k: int = 8, mu_max: float = MU_MAX,
                    same_height: bool = False) -> s3.Stance:
    """Contacts whose polyhedral cones (every model of ``EDGES``, both kinds) contain ``e_z``:
    each normal is tilted less than the cone's smallest radius ``atan(mu cos(pi/4))``.
    ``same_height``: all contacts at one height (flat ground)."""
    k = draw(st.integers(min_k, max_k))
    z0 = draw(zs3)
    contacts = []
    for _ in range(k):
        mu = draw(st.one_of(st.sampled_from([m for m in (0.25, 0.5, 0.6, 1.0) if m <= mu_max]),
                            st.floats(MU_MIN, mu_max)))
        tilt = snap_angle(draw(st.floats(0.0, 0.95 * math.degrees(math.atan(mu * math.cos(math.pi / 4))))))
        tilt = draw(st.one_of(st.just(0.0), st.just(tilt)))
        z = z0 if same_height else draw(zs3)
        contacts.append(s3.Contact((draw(xs3), draw(ys3), z), unit_normal(tilt, draw(angles(-180, 180))), mu))
    return s3.Stance(contacts)
