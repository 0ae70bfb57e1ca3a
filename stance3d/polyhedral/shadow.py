"""Exact 2D projection of ``{lambda >= 0 : A lambda = b}`` by a parametric (shadow-vertex) simplex.

The support function of the projection ``P = {L lambda}`` in the direction ``c(theta) = (cos
theta, sin theta)`` is the LP ``max c(theta)^T L lambda``. A basis optimal at ``theta`` stays
optimal while every non-basic reduced cost ``r_j(theta) = cos(theta) d1_j + sin(theta) d2_j``
(``d1``, ``d2`` the reduced costs of the two rows of ``L``) is ``<= 0``; the first one to turn
positive enters, a ratio test picks the leaving column, and the new basis is optimal from there
on. Turning ``theta`` once around visits every vertex of ``P``, one pivot per vertex (plus
degenerate pivots that change the basis at a fixed vertex). The reduced costs ``(d1_j, d2_j)``
are the projection of the edge direction of ``lambda_j``: when no column bounds the ratio test
that is a recession ray of ``P``.

The pivoting runs in a compiled kernel (:mod:`stance3d.polyhedral.simplex`), a batch of problems in one
call. Each vertex is then recomputed from its basis by a fresh solve and each basis is
certified optimal at both ends of its angular range (primal and dual feasibility, by a second
compiled kernel over all bases of the batch), so a returned polygon is exact to rounding or the
call raises :class:`~stance2d.errors.SolverError`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from stance2d import lp
from stance2d.errors import SolverError

from . import simplex as _simplex
from .projection import AMBIGUOUS, across_support, line_halfplanes

TWO_PI = 2.0 * np.pi
CERT_TOL = 1e-9  # primal and dual violations a certified basis may show (relative to scale)
_CODES = {0: "bounded", 1: "empty", 2: "unbounded_start", 3: "unbounded"}


@dataclass(frozen=True)
class Shadow:
    """One projected polygon: ``vertices`` ``(K, 2)`` counter-clockwise (repeats removed); for
    unbounded sections ``normals`` ``(E, 2)`` and ``supports`` ``(E,)`` of the supporting lines
    found at the breakpoints (empty for bounded ones) and ``rays`` ``(0 | 2, 2)`` (incoming,
    outgoing); ``status`` one of ``"empty"``, ``"bounded"``, ``"unbounded"``, ``"plane"`` or
    ``"failed"`` (numerical trouble the certificate caught, with the ``reason``: the caller must
    use another method);
    ``pivots`` the simplex pivots and ``certificate`` the worst primal or dual violation found
    when re-checking every basis."""

    status: str
    vertices: np.ndarray
    normals: np.ndarray
    supports: np.ndarray
    rays: np.ndarray
    pivots: int
    certificate: float
    reason: str = ""


def shadow(A: np.ndarray, b: np.ndarray, L: np.ndarray, wide: bool = True) -> list[Shadow]:
    """Project ``{lambda >= 0 : A_s lambda = b_s}`` by ``L_s`` for a batch of problems.

    ``A`` ``(S, 4, m)``, ``b`` ``(S, 4)``, ``L`` ``(S, 2, m)``. Returns one :class:`Shadow` per
    problem (before the caller's offset). ``wide=False`` (the support queries of
    :func:`_wide_cone` itself) returns a sweep whose end rays are opposite as it is, unbounded,
    instead of testing the normals across them.
    """
    A, b, L = _kernel_input(A), _kernel_input(b), _kernel_input(L)
    _, fa, _, ba, fv, bv, fk, bk, info, ends = _run(A, b, L)
    S = A.shape[0]
    scale = np.maximum(1.0, np.maximum(np.abs(A).max(axis=(1, 2)), np.abs(L).max(axis=(1, 2))))
    status = info[:, 0]
    worst = np.where(np.isfinite(ends[:, 6]), ends[:, 6], np.inf)
    failed = (status == 4) | ~(worst <= CERT_TOL * scale)
    nf, nb = info[:, 1], info[:, 2]
    z2, z0 = np.zeros((0, 2)), np.zeros(0)
    out = []
    for s in range(S):
        code = _CODES.get(int(status[s]), "failed")
        if failed[s]:
            why = ("hit the iteration cap (cycling?)" if status[s] == 4 else
                   f"a basis failed its optimality re-check (violation {worst[s]:.2e})")
            out.append(_failed(why, int(info[s, 3]), float(worst[s])))
        elif code == "bounded":
            # the kernel compacted the certified vertices to the front (count in info[s, 2])
            out.append(Shadow("bounded", fv[s, :nb[s]], z2, z0, z2, int(info[s, 3]), float(worst[s])))
        elif code == "empty":
            # phase 1's residual against a fixed tolerance can call a point section empty (two
            # contacts 0.1 m apart, one frictionless, whose only balancing forces are one vertex
            # of lambda): HiGHS, with its own tolerances, confirms it, or the caller falls back
            if lp.solve(np.zeros(A.shape[2]), A[s], b[s]).status == 2:
                out.append(_empty())
            else:
                out.append(_failed("phase 1 found no balancing forces but HiGHS does", int(info[s, 3]),
                                   np.inf))
        elif code == "unbounded_start":
            try:
                out.append(_unbounded_start(A[s], b[s], L[s]))
            except SolverError as exc:
                out.append(_failed(str(exc), int(info[s, 3]), np.inf))
        elif wide and _opposite_ends(ends[s]):
            # the sweeps stopped on opposite rays (a line's or a half-plane's), and lines at
            # the vertex found bound only one side: test the two normals across them
            try:
                out.append(_wide_cone(A[s], b[s], L[s], _end_angles(ends[s])))
            except SolverError as exc:
                out.append(_failed(str(exc), int(info[s, 3]), np.inf))
        elif wide and _nearly_opposite(_end_angles(ends[s])):
            out.append(_failed("the sweep's end rays are within 1e-6 rad of opposite but not 1e-9: a "
                               "wedge, a half-plane or a line, as rays leaning across it gain more or less "
                               "than 1e-9 of the scale (the projection's test)", int(info[s, 3]), np.inf))
        else:
            kf, kb = fk[s, :nf[s]], bk[s, :nb[s]]
            res = _finish("unbounded", fv[s, :nf[s]][kf], fa[s, :nf[s]][kf], bv[s, :nb[s]][kb],
                          ba[s, :nb[s]][kb], ends[s], int(info[s, 3]), worst[s], scale[s])
            bad = _not_recession(A[s], L[s], res.rays)
            out.append(res if bad is None else _failed(
                f"the sweep's end ray {bad.tolist()} is not a recession direction", res.pivots, np.inf))
    return out


def _end_angles(ends: np.ndarray) -> np.ndarray:
    """Angles of an unbounded sweep's two end rays (incoming, outgoing; as :func:`_finish`)."""
    return np.arctan2([-ends[5], ends[2]], [ends[4], ends[1]])


def _opposite_ends(ends: np.ndarray) -> bool:
    """Whether an unbounded sweep's end rays span half a turn (to 1e-9 rad, as
    :func:`_opposite_of_cone`): the section is a half-plane, a strip or a line, not a wedge."""
    return _opposite_of_cone(_end_angles(ends)) is None


def _nearly_opposite(ang: np.ndarray) -> bool:
    """Whether rays at angles ``ang`` span half a turn to within 1e-6 rad, but not to 1e-9 (the
    width :func:`_opposite_of_cone` calls half a turn). Such a cone is a wedge by the angles,
    but a line or half-plane by the rays' gain across it (at most 1e-9 of the scale, the rule
    of :func:`_unbounded_ray` and the projection's, for rays longer than 1e-3 of it): 0.1 mm
    contacts 1 km out (collinear to 1e-9 of their size) gave end rays 4.3e-9 rad from opposite,
    and the sweep a half-plane where the projection and the oracle find the line. The caller
    falls back to the projection, whose recession test decides."""
    if len(ang) == 0:
        return False
    a = np.sort(np.mod(ang, TWO_PI))
    width = TWO_PI - np.max(np.diff(np.append(a, a[0] + TWO_PI)))
    return bool(np.pi - 1e-6 <= width < np.pi - 1e-9)


def _not_recession(A: np.ndarray, L: np.ndarray, rays: np.ndarray) -> np.ndarray | None:
    """The first of an unbounded sweep's end rays that is not ``L d`` for any ``d >= 0`` with
    ``A d = 0`` (HiGHS, to its tolerances), or ``None``. The certificate checks the bases, not
    where the sweep stops: collinear contacts (a ray section) once ended the backward sweep 0.13
    rad early, on an edge direction that is no recession ray, and the section became a wedge
    the oracle refuses."""
    E = np.vstack([A, L])
    for r in rays:
        if lp.solve(np.zeros(A.shape[1]), E, np.concatenate([np.zeros(len(A)), r])).status != 0:
            return r
    return None


def _kernel_input(a: np.ndarray) -> np.ndarray:
    """``a`` as the one array type the kernel is compiled for: C-contiguous float64, read-only
    (a writable and a read-only array are two numba types, and each would compile the whole
    kernel once: the single path's problems are read-only, a batch's are fresh)."""
    a = np.ascontiguousarray(a, dtype=float)
    if a.flags.writeable:
        a = a.view()
        a.flags.writeable = False
    return a


def _run(A: np.ndarray, b: np.ndarray, L: np.ndarray) -> tuple[np.ndarray, ...]:
    """The compiled kernels on a batch (:func:`_kernel_input` arrays): the sweeps, then their
    certificates; the histories and results."""
    S, rows, m = A.shape
    cap = 8 * m + 16
    fb = np.zeros((S, cap, rows), dtype=np.int64)
    bb = np.zeros((S, cap, rows), dtype=np.int64)
    fa = np.zeros((S, cap))
    ba = np.zeros((S, cap))
    fv = np.zeros((S, cap, 2))
    bv = np.zeros((S, cap, 2))
    fk = np.zeros((S, cap), dtype=np.bool_)
    bk = np.zeros((S, cap), dtype=np.bool_)
    info = np.zeros((S, 5), dtype=np.int64)
    ends = np.zeros((S, 7))
    _simplex.solve_batch(A, b, L, fb, fa, bb, ba, fv, bv, fk, bk, info, ends)
    _simplex.certify_batch(A, b, L, fb, fa, bb, ba, fv, bv, fk, bk, info, ends)
    return fb, fa, bb, ba, fv, bv, fk, bk, info, ends


def _failed(why: str, pivots: int, cert: float) -> Shadow:
    z = np.zeros((0, 2))
    return Shadow("failed", z, z, np.zeros(0), z, pivots, cert, why)


def _empty() -> Shadow:
    z = np.zeros((0, 2))
    return Shadow("empty", z, z, np.zeros(0), z, 0, 0.0)


def _arc_lines(verts: np.ndarray, angles: np.ndarray, end: float,
               sign: float) -> tuple[np.ndarray, np.ndarray]:
    """Supporting lines of a sweep: each vertex is optimal over the arc from its angle to the
    next one (the last to ``end``), so every direction of that arc supports the section at it.
    Arcs are sampled every quarter turn at most: two lines half a turn apart or more (a ray, a
    strip) do not bound what lies between them. ``sign`` -1 for a clockwise (mirrored) sweep."""
    starts = angles
    stops = np.append(angles[1:], end)
    pieces = np.maximum(1, np.ceil((stops - starts) / (0.5 * np.pi)).astype(int))
    owner = np.repeat(np.arange(len(angles)), pieces + 1)
    frac = np.concatenate([np.arange(p + 1) / p for p in pieces])
    theta = starts[owner] + frac * (stops - starts)[owner]
    normals = np.stack([np.cos(theta), sign * np.sin(theta)], axis=1)
    return normals, np.einsum("kd,kd->k", normals, verts[owner])


def _finish(status, vf, angf, vb, angb, ends, pivots, cert, scale) -> Shadow:
    """An unbounded section from its forward and backward (mirrored) sweeps: the vertices in
    counter-clockwise order, the supporting lines of every vertex's arc and the two end rays."""
    nf, sf = _arc_lines(vf, angf, ends[0], 1.0)
    nb, sb = _arc_lines(vb, angb, ends[3], -1.0)
    normals, supports = np.vstack([nb, nf]), np.concatenate([sb, sf])
    verts = np.vstack([vb[::-1][:-1], vf])
    # both are the LP's edge directions, recession rays of the section; the backward one was
    # found in mirrored coordinates
    rays = np.array([[ends[4], -ends[5]], [ends[1], ends[2]]])
    keep = np.ones(len(verts), bool)
    keep[1:] = np.max(np.abs(np.diff(verts, axis=0)), axis=1) > 1e-13 * scale
    return Shadow(status, verts[keep], normals, supports, rays, pivots, float(cert))


def _unbounded_start(A, b, L) -> Shadow:
    """The LP is unbounded at theta = 0: look for a direction where it is not (inside the polar
    of the rays found so far) and sweep from there; when the rays span half a turn the section
    is a half-plane, a strip, a line or the plane."""
    rays: list[np.ndarray] = []
    theta = 0.0
    for _ in range(16):
        res = _rotated(A, b, L, theta)
        if res.status != "unbounded_start":
            return res
        if not len(res.rays):
            # unbounded at theta only by the rounding of a recession line across it: the sweep
            # cannot start there, and the caller falls back to the projection (its own 1e-9 rule)
            raise SolverError(f"the LP at {theta:.6f} rad is unbounded only to rounding (a recession "
                              "line across it): no direction to start the sweep from", 4, "shadow")
        rays.append(res.rays[0])
        ang = np.arctan2([r[1] for r in rays], [r[0] for r in rays])
        if _nearly_opposite(ang):
            raise SolverError("the rays found are within 1e-6 rad of opposite but not 1e-9 (see "
                              "_nearly_opposite): the projection decides", 4, "shadow")
        theta = _opposite_of_cone(ang)
        if theta is None:
            return _wide_cone(A, b, L, ang)
    raise SolverError("could not find a bounded direction", 4, "shadow")


def _unbounded_ray(A, b, L) -> np.ndarray | None:
    """A recession ray of the projection along which ``L[0] . lambda`` grows without bound:
    the LP ``max L[0] lambda`` is solved by HiGHS on the ray cone ``{A d = 0, d >= 0, sum d = 1}``.

    ``None`` when the best such ray gains at most 1e-9 of the problem's scale along ``L[0]``
    (the 1e-9 rule of :func:`_across_line`): the kernel found the LP unbounded only by the
    rounding of a recession line perpendicular to ``L[0]``. Normalised, that ray (4e-19 long
    for three collinear contacts 1 km away) pointed anywhere, and a line section became the
    half-plane on one side of it."""
    rows, m = A.shape
    res = lp.solve(-L[0], np.vstack([A, np.ones((1, m))]), np.append(np.zeros(rows), 1.0))
    if res.status != 0:
        raise SolverError(f"shadow: no recession ray found ({res.message})", res.status, "HiGHS")
    scale = max(1.0, float(np.abs(A).max(initial=0.0)), float(np.abs(L).max(initial=0.0)))
    gain = float(L[0] @ res.x)
    if AMBIGUOUS[0] * scale < gain < AMBIGUOUS[1] * scale:
        raise SolverError(f"the section's recession rays gain {gain / scale:.1e} of its scale across "
                          "a line, within a factor 3 of the 1e-9 rule that tells a line from a "
                          "half-plane, where HiGHS's tolerances decide: ill-conditioned (contacts "
                          "collinear only to about 1e-9 of their size?)", "ill-conditioned", "shadow")
    if gain <= 1e-9 * scale:
        return None
    ray = L @ res.x
    return ray / np.linalg.norm(ray)


def _rotated(A, b, L, theta):
    """Shadow of the problem seen in a frame turned by ``theta`` (so its theta = 0 is the
    world's ``theta``), mapped back to world coordinates; ``status="unbounded_start"`` with a
    world ray in ``rays[0]`` when the LP is unbounded there too, or with no ray when it is
    unbounded only to rounding (:func:`_unbounded_ray` returned ``None``)."""
    c, s = np.cos(theta), np.sin(theta)
    R = np.array([[c, s], [-s, c]])  # world -> rotated
    RL = R @ L
    S1 = _solve_raw(A, b, RL)
    if S1 == 2:
        ray = _unbounded_ray(A, b, RL)
        z = np.zeros((0, 2))
        rays = z if ray is None else (R.T @ ray)[None]
        return Shadow("unbounded_start", z, z, np.zeros(0), rays, 0, 0.0)
    res = shadow(A[None], b[None], RL[None], wide=False)[0]
    return Shadow(res.status, res.vertices @ R, res.normals @ R, res.supports, res.rays @ R,
                  res.pivots, res.certificate)


def _solve_raw(A, b, L) -> int:
    """The kernel's status code for one problem (the batch of one)."""
    info = _run(_kernel_input(A[None]), _kernel_input(b[None]), _kernel_input(L[None]))[8]
    return int(info[0, 0])


def _opposite_of_cone(ang: np.ndarray) -> float | None:
    """A direction strictly inside the polar of the cone spanned by rays at angles ``ang``, or
    ``None`` when they span half a turn or more."""
    if len(ang) == 0:
        return 0.0
    a = np.sort(np.mod(ang, TWO_PI))
    gaps = np.diff(np.append(a, a[0] + TWO_PI))
    g = int(np.argmax(gaps))
    width = TWO_PI - gaps[g]
    if width >= np.pi - 1e-9:
        return None
    mid = a[(g + 1) % len(a)] + width / 2
    return float(np.mod(mid + np.pi, TWO_PI))


def _across_line(A, b, L, n, ray) -> np.ndarray | None:
    """A point of the section maximising ``n . y``, when the LP in ``n`` was found unbounded
    only along the ray ``ray`` (unit) nearly perpendicular to ``n``; None when it is unbounded.

    A strip or line along ``r`` is unbounded in every direction not exactly perpendicular to
    it, and ``n`` is perpendicular only to the rounding of the rays' angles: a 1 cm stance 1 km
    from the origin gave rays 1e-13 rad off, so both normals of its line section came back
    unbounded, and the section was reported as the whole plane. As in the projection method
    (``projection._wide``), a ray within 1e-9 of perpendicular (its component along ``n``) is
    taken as that rounding, and the support is found by HiGHS, whose tolerances absorb it, then
    polished on its support; when HiGHS finds that LP unbounded too, by
    :func:`.projection.across_support` (the section's cut across ``ray``).

    Raises :class:`SolverError` when even that is unbounded (rays leaning more than 1e-9 rad
    towards ``n`` in combination: ill-conditioned)."""
    if abs(float(n @ ray)) > 1e-9:
        return None
    cost = n @ L
    res = lp.solve(-cost, A, b)
    if res.status == 0:
        return L @ lp.polish(A, b, cost, res.x)
    if res.status != 3:
        return None
    v = across_support(A, b, L, ray, n)
    if v is not None:
        return v
    raise SolverError(f"the section's recession cone is a line to {abs(float(n @ ray)):.1e} rad but "
                      "its LP across that line is unbounded: ill-conditioned (contacts collinear only to "
                      "rounding?)", "ill-conditioned", "shadow")


def _wide_cone(A, b, L, ang) -> Shadow:
    """The rays found span half a turn or more: the projection is a half-plane, a strip, a line
    or the plane. Test the two directions normal to the cone's boundary."""
    a = np.sort(np.mod(ang, TWO_PI))
    gaps = np.diff(np.append(a, a[0] + TWO_PI))
    g = int(np.argmax(gaps))
    start = a[(g + 1) % len(a)]
    normals, supports, verts = [], [], []
    for theta in (start - np.pi / 2, start + np.pi / 2):
        res = _rotated(A, b, L, theta)
        if res.status == "failed":
            return res
        n = np.array([np.cos(theta), np.sin(theta)])
        if res.status == "unbounded_start":
            # no ray: unbounded along n only to rounding, i.e. along the cone's own boundary ray
            # (perpendicular to n), which _across_line takes as such
            ray = res.rays[0] if len(res.rays) else np.array([np.cos(start), np.sin(start)])
            v = _across_line(A, b, L, n, ray)
            if v is None:
                continue
        else:
            v = res.vertices[int(np.argmax(res.vertices @ n))]
        normals.append(n)
        supports.append(float(n @ v))
        verts.append(v)
    z = np.zeros((0, 2))
    if not normals:
        return Shadow("plane", z, z, np.zeros(0), z, 0, 0.0)
    normals, supports = line_halfplanes(np.array(normals), np.array(supports),
                                        float(np.abs(np.array(verts)).max()))
    return Shadow("unbounded", np.array(verts), normals, supports, z, 0, 0.0)
