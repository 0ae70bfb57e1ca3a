"""The cross-section by double description (cdd) of the 6D contact wrench cone.

The columns ``w_j = (A_j; L_j)`` of :class:`~stance3d.problem.Projection` (a cone edge's force
and moment, in the section frame) generate the contact wrench cone ``C`` in ``R^6``. A section
point ``y`` (before the offset) is feasible when ``(b, y)`` is in ``C``, so with ``C``'s facets
``h . w >= 0`` (and its equalities ``h . w = 0`` when ``C`` is not full-dimensional) the section
is the set of half-planes ``-h_y . y <= h_b . b``. cdd's V->H conversion gives the facets.

Conditioning: the moment rows are divided by the largest moment entry (a metre-sized stance
then has entries of order one) and every generator is normalised; facets are normalised before
they are split into their ``b`` and ``y`` parts. Rows without a ``y`` part decide emptiness.

cdd works in floating point (``pycddlib-standalone`` has no exact arithmetic) and is known to
return wrong polygons *without any error* on nearly degenerate stances (two soles whose corner
contacts are nearly, but not exactly, coplanar; docs/notes/3d-reference-libraries.md §3.3).
Every result is therefore checked against independent LP support values (HiGHS) in eight
directions, including infeasible and unbounded answers. On a mismatch the conversion is redone
once, with exact rational arithmetic when the installed cdd offers it (``cdd.gmp``, full
pycddlib) and otherwise in floating point on a rotated and reordered copy of the generators; if
that answer fails the check too, :class:`~stance2d.errors.SolverError` is raised (use
``method="shadow"`` or ``method="projection"`` for such stances).
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from scipy.optimize import linprog

from stance2d import ConvexPolygon
from stance2d.errors import SolverError

from .problem import Projection

ZERO_Y = 1e-10  # |h_y| (of a unit facet row) below which a facet does not involve y
EMPTY_TOL = 1e-9  # a y-free facet violated by more than this (unit row) makes the section empty
CHECK_TOL = 1e-7  # support values must agree to this, relative to the problem's scale
CHECK_ANGLES = (np.arange(8) + 0.3719) * (2 * np.pi / 8)  # generic: no ray is orthogonal to one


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
            mat = gmp.matrix_from_array(arr, rep_type=gmp.RepType.GENERATOR)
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
    return ConvexPolygon.from_halfplanes(N, s * c + N @ offset)


def _lp_support(P: Projection, direction: np.ndarray) -> tuple[str, float]:
    """``("optimal", max d . (L lam + offset))``, ``("empty", -inf)`` or ``("unbounded", inf)``."""
    res = linprog(-(direction @ P.L), A_eq=P.A, b_eq=P.b, bounds=(0, None), method="highs",
                  options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10})
    if res.status == 0:
        return "optimal", float(-res.fun + direction @ P.offset)
    if res.status == 2:
        return "empty", -np.inf
    if res.status == 3:
        return "unbounded", np.inf
    raise SolverError(f"vertex enumeration check: {res.message}", res.status, "HiGHS")


def _mismatch(P: Projection, poly: ConvexPolygon, reference: list) -> str | None:
    """A description of the first direction where ``poly`` and the LP disagree, or ``None``."""
    tol = CHECK_TOL * max(P.scale, float(np.abs(P.offset).max(initial=0.0)))
    for theta, (status, value) in zip(CHECK_ANGLES, reference, strict=True):
        d = np.array([np.cos(theta), np.sin(theta)])
        got = poly.support(d)
        if status == "empty" or poly.is_empty:
            if not (status == "empty" and poly.is_empty):
                return f"LP says {status}, cdd's polygon is {'empty' if poly.is_empty else 'non-empty'}"
            continue
        if np.isinf(value) or np.isinf(got):
            if value != got:
                return f"support at {theta:.3f} rad: LP {value!r}, cdd {got!r}"
            continue
        if abs(got - value) > tol:
            return f"support at {theta:.3f} rad: LP {value:.12g}, cdd {got:.12g}"
    return None


def vertex_enumeration(P: Projection) -> tuple[ConvexPolygon, dict]:
    """The section ``{L lam + offset : lam >= 0, A lam = b}`` by cdd, checked by LPs (module
    docstring). Returns the polygon (section coordinates, offset included) and stats:
    ``facets`` (inequality rows of the cone), ``equalities``, ``generators`` (distinct unit
    generators given to cdd), ``exact`` (whether exact arithmetic was used), ``attempts``."""
    W, s = _generators(P)
    reference = [_lp_support(P, np.array([np.cos(t), np.sin(t)])) for t in CHECK_ANGLES]
    exact_available = _exact_cdd() is not None
    attempts = [(False, 0), (True, 0) if exact_available else (False, 1)]
    problems = []
    for exact, variant in attempts:
        try:
            ineq, eq = _facets(W, exact, variant)
        except SolverError as exc:
            problems.append(f"{'exact' if exact else 'floating-point'} cdd failed: {exc.__cause__}")
            continue
        poly = _section(ineq, eq, P.b, s, P.offset)
        bad = _mismatch(P, poly, reference)
        if bad is None:
            stats = {"facets": len(ineq), "equalities": len(eq), "generators": len(W), "exact": exact,
                     "attempts": len(problems) + 1}
            return poly, stats
        problems.append(f"{'exact' if exact else 'floating-point'} cdd disagrees with the LP check: {bad}")
    hint = "" if exact_available else " (exact arithmetic needs pycddlib built with GMP, cdd.gmp)"
    raise SolverError("vertex enumeration: " + "; ".join(problems) + hint
                      + "; the stance is probably nearly degenerate, use method='shadow' or 'projection'",
                      "mismatch", "cdd")
