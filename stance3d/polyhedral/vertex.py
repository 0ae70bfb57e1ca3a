"""The cross-section by double description (cdd) of the 6D contact wrench cone.

The columns ``w_j = (A_j; L_j)`` of :class:`~stance3d.problem.Projection` (a cone edge's force
and moment, in the section frame) generate the contact wrench cone ``C`` in ``R^6``. A section
point ``y`` (before the offset) is feasible when ``(b, y)`` is in ``C``, so with ``C``'s facets
``h . w >= 0`` (and its equalities ``h . w = 0`` when ``C`` is not full-dimensional) the section
is the set of half-planes ``-h_y . y <= h_b . b``. cdd's V->H conversion gives the facets.

Conditioning: the moment rows are divided by the largest moment entry (a metre-sized stance
then has entries of order one) and every generator is normalised; facets are normalised before
they are split into their ``b`` and ``y`` parts. Rows without a ``y`` part decide emptiness.
The hundreds of facets cut the plane in mostly redundant, nearly parallel lines; cdd's
canonicalisation keeps the few that bound the polygon (and any line a vertex of the result
violates is put back) before :meth:`ConvexPolygon.from_halfplanes` assembles it.

Everything is solved and checked in coordinates centred on the stance (the projection's moments
are about the contacts' centroid, whose component across the force is ``P.offset``), and the
polygon is moved to the world at the end: a stance 5e5 m from the origin then has the same
conditioning, the same tolerances and the same answer (moved) as one at the origin, where
half-planes offset by 5e5 m would lose eight digits to the intersection.

cdd works in floating point (``pycddlib-standalone`` has no exact arithmetic) and is known to
return wrong polygons *without any error* on nearly degenerate stances (two soles whose corner
contacts are nearly, but not exactly, coplanar; docs/notes/3d-reference-libraries.md §3.3).
Every result is therefore verified by two LPs (HiGHS), each one block-diagonal problem with a
block per item, so the check costs two solver calls rather than one per vertex:

* the polygon lies in the section: every vertex (or boundary anchor) is balanced, ``A lam = b``
  and ``L lam + offset`` within 1e-9 m of it, and every ray is a recession direction,
  ``A d = 0``, ``L d`` the ray;
* the section lies in the polygon: its support in each edge normal (optima recomputed from
  their support, exact to rounding) is at most the edge's offset plus 1e-9 m;

(1e-9 m, relative to the stance's size beyond 1 m), or, for an empty polygon, the LP finds no
balancing force. Together these bound the Hausdorff distance to the true section. On a
failure the conversion is redone once: with exact rational arithmetic when the installed cdd
offers it (``cdd.gmp``, full pycddlib), otherwise in floating point on a rotated and reordered
copy of the generators. If that answer fails the check too, the facets are computed exactly by
the integer double description of :mod:`stance3d.polyhedral.dd` (exact coplanar soles, whose corners line
up to 1e-10 m, defeat floating-point cdd), and when their nearly parallel lines still do not
assemble into the section to 1e-9 m, the vertices are taken as the LP optima in the enumerated
polygon's edge normals and vertex bisectors (``stats["vertices_by_lp"]``). Only if that fails
too is :class:`~stance2d.errors.SolverError` raised (use ``method="shadow"`` or
``method="projection"`` for such stances). Support values
in eight directions, as in the reference notes, are not enough: they let cdd errors of 5e-8 m
through on tilted soles.
"""

from __future__ import annotations

from dataclasses import replace
from fractions import Fraction

import numpy as np

from stance2d import ConvexPolygon
from stance2d.errors import SolverError
from stance2d.lp import polish, solve

from ..problem import Projection
from . import dd as _dd
from .projection import across_support

ZERO_Y = 1e-10  # |h_y| (of a unit facet row) below which a facet does not involve y
EMPTY_TOL = 1e-9  # a y-free facet violated by more than this (unit row) makes the section empty
CHECK_TOL = 1e-9  # m, relative to the stance's size beyond 1 m: how far cdd's polygon may be off


def _import_cdd():
    try:
        import cdd
    except ImportError as exc:  # pragma: no cover - a declared dependency
        raise SolverError("method='vertex-enumeration' needs pycddlib: pip install pycddlib-standalone",
                          "missing", "cdd") from exc
    return cdd


def _exact_cdd():
    """The exact-arithmetic cdd module (``cdd.gmp`` of full pycddlib), or ``None``."""
    try:
        import cdd.gmp as gmp  # type: ignore[import-not-found]
    except ImportError:
        return None
    return gmp


def _generators(P: Projection) -> tuple[np.ndarray, float]:
    """Unit generator rows ``(m', 6)`` (duplicates removed) and the moment scale ``s``: the
    rows are ``(A_j[:3], A_j[3] / s, L_j / s)`` normalised."""
    W = np.vstack([P.A, P.L]).T.copy()  # (m, 6)
    s = max(float(np.abs(W[:, 3:]).max(initial=0.0)), 1e-300)
    W[:, 3:] /= s
    norms = np.linalg.norm(W, axis=1)
    W = W[norms > 0] / norms[norms > 0, None]
    W = np.unique(W, axis=0)
    return W, s


def _facets(W: np.ndarray, exact: bool, variant: int) -> tuple[np.ndarray, np.ndarray]:
    """Facet rows ``(r, 6)`` (``h . w >= 0``) and equality rows ``(e, 6)`` (``h . w = 0``) of
    the cone spanned by the rows of ``W``, by cdd. ``variant`` > 0 rotates the input by a
    fixed random orthogonal matrix and reorders it (a second floating-point attempt)."""
    cdd = _import_cdd()
    Q = np.eye(W.shape[1])
    if variant:
        rng = np.random.default_rng(variant)
        Q, _ = np.linalg.qr(rng.standard_normal((W.shape[1], W.shape[1])))
        W = W[rng.permutation(len(W))]
    V = W @ Q  # rows in the rotated coordinates x' = Q^T x, so h' = Q^T h
    rows = np.vstack([np.concatenate([[1.0], np.zeros(V.shape[1])]),  # the apex, a vertex
                      np.hstack([np.zeros((len(V), 1)), V])])
    try:
        if exact:
            gmp = _exact_cdd()
            arr = [[Fraction(x) for x in row] for row in rows.tolist()]
            mat = gmp.matrix_from_array(arr, rep_type=cdd.RepType.GENERATOR)  # enums live in cdd
            H = gmp.copy_inequalities(gmp.polyhedron_from_matrix(mat))
        else:
            mat = cdd.matrix_from_array(rows, rep_type=cdd.RepType.GENERATOR)
            order = cdd.RowOrderType.LEX_MIN if variant else None
            H = cdd.copy_inequalities(cdd.polyhedron_from_matrix(mat, order))
    except (RuntimeError, MemoryError) as exc:
        raise SolverError(f"vertex enumeration: cdd failed: {exc}", "error", "cdd") from exc
    arr = np.array([[float(x) for x in row] for row in H.array], dtype=float).reshape(-1, V.shape[1] + 1)
    lin = np.zeros(len(arr), bool)
    lin[list(H.lin_set)] = True
    # columns 1: are h' with 0 <= h'_0 + h' . x'; the cone's rows have h'_0 = 0 (the apex), and
    # the row (1, 0, ..., 0) (1 >= 0) has no direction part
    h = arr[:, 1:] @ Q.T
    norms = np.linalg.norm(h, axis=1)
    keep = norms > 1e-12
    h = h[keep] / norms[keep, None]
    lin = lin[keep]
    return h[~lin], h[lin]


def _section(ineq: np.ndarray, eq: np.ndarray, bvec: np.ndarray, s: float,
             offset: np.ndarray) -> ConvexPolygon:
    """The section ``{z : (b', (z - offset) / s) in C}`` from ``C``'s unit facet rows (scaled
    coordinates ``b' = (b[:3], b[3] / s)``)."""
    bs = np.concatenate([bvec[:3], [bvec[3] / s]])
    # equalities: h_b . b' + h_y . y' = 0 with y' = y / s; their y part has rank 0, 1 or 2
    point = None
    eq_normals, eq_offsets = np.zeros((0, 2)), np.zeros(0)
    if len(eq):
        Ey, eb = eq[:, 4:], -(eq[:, :4] @ bs)  # Ey y' = eb
        U, sv, Vt = np.linalg.svd(Ey, full_matrices=False)
        rank = int(np.sum(sv > ZERO_Y * max(1.0, sv.max(initial=0.0))))
        yp = Vt[:rank].T @ ((U[:, :rank].T @ eb) / sv[:rank])  # least-squares y'
        if np.max(np.abs(Ey @ yp - eb)) > EMPTY_TOL:
            return ConvexPolygon.empty()
        if rank == 2:
            point = yp
        elif rank == 1:
            n = Vt[0]
            c = float(n @ yp)
            eq_normals, eq_offsets = np.array([n, -n]), np.array([c, -c])
    if len(ineq):
        hy, hb = ineq[:, 4:], ineq[:, :4] @ bs
        free = np.linalg.norm(hy, axis=1) <= ZERO_Y
        if np.any(hb[free] < -EMPTY_TOL):
            return ConvexPolygon.empty()
        normals, offsets = -hy[~free], hb[~free]  # normals . y' <= offsets
    else:
        normals, offsets = np.zeros((0, 2)), np.zeros(0)
    if point is not None:
        if len(normals) and np.any(normals @ point - offsets > EMPTY_TOL):
            return ConvexPolygon.empty()
        return ConvexPolygon.from_points((s * point + offset)[None])
    N = np.vstack([normals, eq_normals])
    c = np.concatenate([offsets, eq_offsets])
    if len(N) == 0:
        return ConvexPolygon.plane()
    # y = s y': N . y <= s c; then z = y + offset
    return _polygon(N, s * c + N @ offset)


def _polygon(N: np.ndarray, c: np.ndarray) -> ConvexPolygon:
    """``{z : N z <= c}`` from the few half-planes that matter.

    The cone's hundreds of facets cut the plane in nearly parallel lines, which the half-plane
    intersection of :class:`ConvexPolygon` does not always assemble into the right vertex list
    (``_consistent`` in the check catches that). cdd's canonicalisation removes the redundant
    ones first, but with its floating-point tolerance it also drops lines that cut the polygon
    by ~1e-8 m: every line that a vertex (or ray) of the result violates is put back.
    """
    full = ConvexPolygon.from_halfplanes
    if len(N) <= 3:
        return full(N, c)
    keep_N, keep_c = _irredundant(N, c)
    unit = np.linalg.norm(N, axis=1)
    Nu, cu = N / unit[:, None], c / unit
    tol = 1e-12 * max(1.0, float(np.abs(cu).max()))
    for _ in range(8):
        poly = full(keep_N, keep_c)
        if poly.is_empty:
            return full(N, c)
        pts = poly.vertices if len(poly.vertices) else poly.anchors
        bad = np.max(Nu @ pts.T, axis=1) - cu > tol
        if len(poly.rays):
            bad |= np.max(Nu @ poly.rays.T, axis=1) > 1e-12
        if not np.any(bad):
            return poly
        keep_N, keep_c = np.vstack([keep_N, N[bad]]), np.concatenate([keep_c, c[bad]])
    return full(N, c)


def _irredundant(normals: np.ndarray, offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The half-planes ``normals . y <= offsets`` without the redundant ones (cdd's LP-based
    canonicalisation); implicit equalities come back as pairs of opposite half-planes."""
    if len(normals) <= 3:
        return normals, offsets
    cdd = _import_cdd()
    mat = cdd.matrix_from_array(np.column_stack([offsets, -normals]), rep_type=cdd.RepType.INEQUALITY)
    try:
        cdd.matrix_canonicalize(mat)
    except (RuntimeError, MemoryError):
        return normals, offsets
    arr = np.array([[float(x) for x in row] for row in mat.array], dtype=float).reshape(-1, 3)
    lin = sorted(mat.lin_set)
    N, c = -arr[:, 1:], arr[:, 0]
    return np.vstack([N, -N[lin]]), np.concatenate([c, -c[lin]])


def _consistent(poly: ConvexPolygon, tol: float) -> bool:
    """Whether every half-plane of a bounded polygon touches its vertex list (to ``tol``)."""
    if poly.is_empty or not poly.is_bounded or len(poly.vertices) < 3:
        return True
    reach = np.max(poly.normals @ poly.vertices.T, axis=1)
    return bool(np.all(reach >= poly.offsets - tol))


def _check_tol(P: Projection, poly: ConvexPolygon) -> float:
    """``CHECK_TOL`` scaled once, by the size of the centred problem: the stance's moment arms
    or the polygon's extent (centred coordinates), whichever is larger, and at least 1 m."""
    size = max(P.scale, float(np.abs(P.L).max(initial=0.0)))
    if not poly.is_empty:
        pts = poly.vertices if len(poly.vertices) else poly.anchors
        size = max(size, float(np.abs(pts).max(initial=0.0)))
    return CHECK_TOL * size


def _verify(P: Projection, poly: ConvexPolygon) -> str | None:
    """Why ``poly`` is not the section of ``P`` to 1e-9 m (module docstring), or ``None``."""
    A, b, L = (np.asarray(x, float) for x in (P.A, P.b, P.L))
    rows, m = A.shape
    tol = _check_tol(P, poly)
    if not _consistent(poly, tol):
        return "the polygon assembled from cdd's half-planes has half-planes its vertices do not touch"
    if poly.is_empty:
        res = solve(np.zeros(m), A, b)
        if res.status == 2:
            return None
        if res.status == 0:
            return "cdd's polygon is empty but the LP finds balancing forces"
        raise SolverError(f"vertex enumeration check: {res.message}", res.status, "HiGHS")
    # 1. vertices (anchors) balanced and rays recession directions, to within an L1 slack
    pts = poly.vertices if len(poly.vertices) else poly.anchors
    items = [(b, p - P.offset) for p in pts] + [(np.zeros(rows), r) for r in poly.rays]
    from scipy import sparse  # scipy imported on use: it would more than double `import stance3d`

    block = sparse.bmat([[A, None, None], [L, sparse.eye(2), -sparse.eye(2)]])
    E = sparse.block_diag([block] * len(items), format="csr")
    rhs = np.concatenate([np.concatenate(it) for it in items])
    cost = np.tile(np.concatenate([np.zeros(m), np.ones(4)]), len(items))
    res = solve(cost, E, rhs)
    if res.status != 0:
        raise SolverError(f"vertex enumeration check: {res.message}", res.status, "HiGHS")
    slack = res.x.reshape(len(items), m + 4)[:, m:].sum(axis=1)
    worst = int(np.argmax(slack))
    limit = np.concatenate([np.full(len(pts), tol), np.full(len(poly.rays), CHECK_TOL)])
    if slack[worst] > limit[worst]:
        what = f"vertex {pts[worst].tolist()}" if worst < len(pts) else f"ray {poly.rays[worst - len(pts)]}"
        return f"cdd's {what} is {slack[worst]:.3g} m from the section (L1)"
    noise = _rounding_ray(P, poly.rays)
    if noise is not None:
        return (f"cdd's ray {noise.tolist()} is a recession direction only to rounding (no ray of the "
                "section gains more than 1e-9 of its scale along it)")
    # 2. the section's support in every edge normal within the edge's offset
    n = len(poly.normals)
    if n == 0:
        return None
    pts, res = _support_points(P, poly.normals)
    if pts is None and res.status in (2, 3) and len(poly.rays):
        pts = _supports_across(P, poly)
    if pts is None and res.status in (2, 3):
        kind = "unbounded" if res.status == 3 or "unbounded" in (res.message or "").lower() else "infeasible"
        return f"the section's support LP over cdd's edge normals is {kind}"
    if pts is None:
        raise SolverError(f"vertex enumeration check: {res.message}", res.status, "HiGHS")
    h = np.einsum("ij,ij->i", poly.normals, pts)
    excess = h - poly.offsets
    worst = int(np.argmax(excess))
    if excess[worst] > tol:
        return (f"the section reaches {excess[worst]:.3g} m (limit {tol:.3g} m) beyond cdd's edge "
                f"with normal {poly.normals[worst].tolist()}")
    return None


def _supports_across(P: Projection, poly: ConvexPolygon) -> np.ndarray | None:
    """The section's support points ``(n, 2)`` in an unbounded polygon's edge normals, one LP
    each, when the block LP over all of them was unbounded; ``None`` if one is unbounded
    although no ray of the polygon is within 1e-9 of perpendicular to its normal.

    A strip or line along ``r`` is unbounded in every direction not exactly perpendicular to
    ``r``, and its normals are perpendicular only to rounding: HiGHS found the LPs of a line's
    two normals unbounded (contacts 0.1 mm long 1 km out, moved back), cdd's line failed its
    check, and the exact double description's answer for the rounded input, the plane, took
    its place. As in the other methods, such a normal's support is found on the section's cut
    across the ray (:func:`.projection.across_support`)."""
    A, b, L = (np.asarray(x, float) for x in (P.A, P.b, P.L))
    out = []
    for u in poly.normals:
        cost = u @ L
        res = solve(-cost, A, b)
        if res.status == 0:
            out.append(L @ polish(A, b, cost, res.x) + P.offset)
            continue
        along = [r for r in poly.rays if abs(float(u @ r)) <= 1e-9]
        y = across_support(A, b, L, along[0], u) if along and res.status in (2, 3) else None
        if y is None:
            return None
        out.append(y + P.offset)
    return np.array(out)


def _rounding_ray(P: Projection, rays: np.ndarray) -> np.ndarray | None:
    """The first of ``rays`` along which no recession direction of the section, per unit of
    weight (``{L d : A d = 0, d >= 0, sum d = 1}``), gains more than 1e-9 of the problem's scale
    (the 1e-9 rule of the shadow's and the projection's recession tests), or ``None``.

    The L1 check above lets such a ray through: contacts collinear to 1e-9 of their size (0.1 mm
    long 1 km out, moved back) have two nearly opposite rays leaning 1e-9 rad to one side, and
    with unbounded weights they sum to any direction on that side, which cdd's facets (whose
    parts in y are below its tolerance) turned into the plane or a half-plane, where the other
    methods and the oracle find a line."""
    if not len(rays):
        return None
    A, L = np.asarray(P.A, float), np.asarray(P.L, float)
    rows, m = A.shape
    scale = max(P.scale, float(np.abs(L).max(initial=0.0)))
    E, e = np.vstack([A, np.ones((1, m))]), np.append(np.zeros(rows), 1.0)
    for r in rays:
        res = solve(-(r @ L), E, e)
        if res.status != 0 or float(r @ (L @ res.x)) <= 1e-9 * scale:
            return r
    return None


def _support_points(P: Projection, D: np.ndarray):
    """The section's LP optima ``(n, 2)`` in directions ``D`` ``(n, 2)`` (one block-diagonal
    HiGHS problem, each block polished to its basic solution: exact to rounding) and the solver
    result; the points are ``None`` if the LP is not solved to optimality."""
    A, b, L = (np.asarray(x, float) for x in (P.A, P.b, P.L))
    n, m = len(D), A.shape[1]
    costs = -(D @ L)  # block i maximises D_i . L lam_i
    from scipy import sparse  # scipy imported on use: it would more than double `import stance3d`

    res = solve(costs.reshape(-1), sparse.block_diag([A] * n, format="csr"), np.tile(b, n))
    if res.status != 0:
        return None, res
    lam = res.x.reshape(n, m)
    return np.array([L @ polish(A, b, costs[i], lam[i]) for i in range(n)]) + P.offset, res


def _by_supports(P: Projection, poly: ConvexPolygon, rounds: int = 8) -> ConvexPolygon:
    """The bounded polygon rebuilt from section points: the LP optima in its edge normals and in
    the bisectors at its vertices, and again in the edge normals of the hull of those, until no
    new point appears.

    Facets that differ by 1e-9 rad (two soles' corners aligned to 1e-10 m) cut the plane in
    lines whose float intersection is off by ~1e-8 m even when the facets are exact; the optima
    are not, and an edge that cuts a vertex off returns that vertex as its optimum."""
    pts = np.zeros((0, 2))
    for _ in range(rounds):
        v = poly.vertices
        e = np.roll(v, -1, axis=0) - v
        en = np.column_stack([e[:, 1], -e[:, 0]])
        en /= np.linalg.norm(en, axis=1)[:, None]
        bis = en + np.roll(en, 1, axis=0)
        new, _ = _support_points(P, np.vstack([en, bis / np.linalg.norm(bis, axis=1)[:, None]]))
        if new is None:
            return poly
        gaps = np.linalg.norm(new[:, None] - pts[None], axis=2).min(axis=1) if len(pts) else [np.inf]
        fresh = np.max(gaps) > 1e-13
        pts = np.vstack([pts, new])
        poly = ConvexPolygon.from_points(pts)
        if not fresh or len(poly.vertices) < 3:
            break
    return poly


def vertex_enumeration(P: Projection) -> tuple[ConvexPolygon, dict]:
    """The section ``{L lam + offset : lam >= 0, A lam = b}`` by cdd, checked by LPs (module
    docstring). Returns the polygon (section coordinates, offset included) and stats:
    ``facets`` (inequality rows of the cone), ``equalities``, ``generators`` (distinct unit
    generators given to cdd), ``exact`` (whether exact arithmetic was used), ``attempts``."""
    world = np.asarray(P.offset, float)
    P = replace(P, offset=np.zeros(2))  # centred on the stance (module docstring)
    W, s = _generators(P)
    exact_available = _exact_cdd() is not None
    attempts = [(False, 0), (True, 0) if exact_available else (False, 1), ("dd", 0)]
    problems = []
    for exact, variant in attempts:
        try:
            if exact == "dd":
                ineq = _dd.facets(W)
                if ineq is None:
                    problems.append("exact double description: the cone is not full-dimensional")
                    continue
                eq = np.zeros((0, W.shape[1]))
            else:
                ineq, eq = _facets(W, exact, variant)
        except SolverError as exc:
            problems.append(f"{'exact' if exact else 'floating-point'} cdd failed: {exc.__cause__}")
            continue
        poly = _section(ineq, eq, P.b, s, P.offset)
        bad = _verify(P, poly)
        by_lp = bad is not None and exact == "dd" and poly.is_bounded and len(poly.vertices) >= 3
        if by_lp:
            poly = _by_supports(P, poly)
            bad = _verify(P, poly)
        if bad is None:
            stats = {"facets": len(ineq), "equalities": len(eq), "generators": len(W), "exact": bool(exact),
                     "attempts": len(problems) + 1,
                     "algorithm": "exact double description" if exact == "dd" else "cdd",
                     "vertices_by_lp": by_lp}
            return poly.translated(world), stats
        who = ("exact double description" if exact == "dd"
               else ("exact" if exact else "floating-point") + " cdd")
        problems.append(f"{who} disagrees with the LP check: {bad}")
    hint = "" if exact_available else " (exact arithmetic needs pycddlib built with GMP, cdd.gmp)"
    raise SolverError("vertex enumeration: " + "; ".join(problems) + hint
                      + "; the stance is probably nearly degenerate, use method='shadow' or 'projection'",
                      "mismatch", "cdd")
