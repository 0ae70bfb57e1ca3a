"""Sections with force limits: vertex enumeration in force space, and which limit binds.

With limits ``G f <= h`` (:mod:`stance3d.limits`) the balancing forces no longer form a cone, so
the cone-facet route of :mod:`stance3d.polyhedral.vertex` does not apply. Instead the set of
balancing forces itself is enumerated: in force space ``f`` ``(3k,)`` it is the polyhedron

    F = {f : f_i in C_i (each cone's facets, by cdd from its generators),
             A_f f = b (the 4 equilibrium rows), G f <= h / |F|},

whose vertices and rays cdd lists (H -> V, a different conversion from the cone route's V -> H);
the section is the hull of their images ``L_f f + offset`` (plus the rays' images). ``A_f``,
``L_f`` are the rows of :mod:`stance3d.problem` with the three world axes as each contact's
"generators". The result is checked by the LPs of :mod:`stance3d.polyhedral.vertex` on the
lifted problem (every vertex balanced within the limits, the section's support in every edge
normal within the edge), so it is exact to 1e-9 m or the call raises.

Cost: ``F`` has dimension ``3k - 4``, so this suits point-foot robots (a quadruped: 8 dimensions);
many-corner soles make the vertex count explode (use ``method="shadow"``).
"""

from __future__ import annotations

import numpy as np

from stance2d import ConvexPolygon, lp
from stance2d.errors import SolverError, StanceError

from ..contact import Stance
from ..limits import ForceLimits, Lifted, lifted
from ..problem import Projection, Wrench3, _rows, section_frame
from . import dd as _dd
from .vertex import _import_cdd, _verify

BIND_TOL = 1e-9  # a limit row's dual (unit row, per unit weight) below this does not bind


def _cone_rows(g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Facet rows ``a . f >= 0`` and equality rows ``e . f = 0`` of ``cone(g)`` ``(E, 3)`` in R^3, by cdd."""
    cdd = _import_cdd()
    rows = np.vstack([[1.0, 0.0, 0.0, 0.0], np.hstack([np.zeros((len(g), 1)), g])])
    mat = cdd.matrix_from_array(rows, rep_type=cdd.RepType.GENERATOR)
    H = cdd.copy_inequalities(cdd.polyhedron_from_matrix(mat))
    arr = np.array(H.array, dtype=float).reshape(-1, 4)
    lin = np.zeros(len(arr), bool)
    lin[list(H.lin_set)] = True
    a = arr[:, 1:]
    nz = np.linalg.norm(a, axis=1) > 1e-12
    return a[nz & ~lin], a[nz & lin]


def force_rows(stance: Stance, wrench: Wrench3) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``A_f`` ``(4, 3k)``, ``b`` ``(4,)``, ``L_f`` ``(2, 3k)``, ``offset`` ``(2,)``: the section
    problem in stacked world forces per unit ``|F|`` (module docstring)."""
    k = len(stance)
    pts = np.ascontiguousarray(np.repeat(stance.positions, 3, axis=0))
    g = np.ascontiguousarray(np.tile(np.eye(3), (k, 1)))
    frame = section_frame(wrench.force)
    return _rows(pts, g, frame, wrench.torque / float(np.linalg.norm(wrench.force)))


def vertex_enumeration_limited(stance: Stance, wrench: Wrench3, generators: np.ndarray, owner: np.ndarray,
                               limits: ForceLimits, lift: Lifted) -> tuple[ConvexPolygon, dict]:
    """The section with limits by H -> V enumeration of the balancing forces (module docstring);
    ``generators`` ``(m, 3)`` and ``owner`` ``(m,)`` the cones of the section problem, ``lift`` its
    lifted form (for the check). Returns the polygon and stats."""
    k = len(stance)
    A, b, L, off = force_rows(stance, wrench)
    fnorm = float(np.linalg.norm(wrench.force))
    ineq, eq = [], []
    for i in range(k):
        a, e = _cone_rows(np.asarray(generators)[np.asarray(owner) == i])
        for rows, out in ((a, ineq), (e, eq)):
            blk = np.zeros((len(rows), 1 + 3 * k))
            blk[:, 1 + 3 * i:4 + 3 * i] = rows
            out.append(blk)
    keep = lift.rows
    G, h = limits.G[keep], limits.h[keep] / fnorm
    Hin = np.vstack([*ineq, np.column_stack([h, -G])])  # rows (c, -a): c - a . f >= 0
    Heq = np.vstack([*eq, np.column_stack([b, -A])])
    # the equalities eliminated: f = f0 + N z with N an orthonormal basis of their null space,
    # so cdd sees a full-dimensional polyhedron in z (it reports numerical inconsistency on the
    # lin-set form of a quadruped's force polytope)
    Ae, be = -Heq[:, 1:], Heq[:, 0]
    f0, *_ = np.linalg.lstsq(Ae, be, rcond=None)
    if np.abs(Ae @ f0 - be).max(initial=0.0) > 1e-9 * max(1.0, float(np.abs(be).max())):
        poly, algorithm, nv, nr = ConvexPolygon.empty(), "equilibrium rows inconsistent", 0, 0
    else:
        _, sv, Vt = np.linalg.svd(Ae)
        rank = int(np.sum(sv > 1e-12 * sv.max()))
        N = Vt[rank:].T  # (3k, d)
        c = Hin[:, 0] - (-Hin[:, 1:]) @ f0
        a = -Hin[:, 1:] @ N  # a . z <= c
        unit = np.linalg.norm(a, axis=1)
        live = unit > 1e-12
        if np.any(c[~live] < -1e-12):
            poly, algorithm, nv, nr = ConvexPolygon.empty(), "a limit no force meets", 0, 0
        else:
            a, c = a[live] / unit[live, None], c[live] / unit[live]
            problems = []
            for pts, dirs, algorithm in _attempts(a, c):
                nv, nr = len(pts), len(dirs)
                verts = (f0 + pts @ N.T) @ L.T + off if nv else np.zeros((0, 2))
                rays = dirs @ N.T @ L.T if nr else np.zeros((0, 2))
                poly = _hull(verts, rays)
                bad = _verify(lift.problem, poly)
                if bad is None:
                    break
                problems.append(f"{algorithm}: {bad}")
            else:
                raise SolverError("vertex enumeration (limits): no enumeration passed the LP check ("
                                  + "; ".join(problems) + "); use method='shadow' or 'projection'",
                                  "mismatch", "cdd")
    if algorithm in ("equilibrium rows inconsistent", "a limit no force meets"):
        bad = _verify(lift.problem, poly)
        if bad is not None:
            raise SolverError(f"vertex enumeration (limits): {bad}", "mismatch", "cdd")
    stats = {"algorithm": algorithm, "force_vertices": nv, "force_rays": nr, "force_limits": len(keep)}
    return poly, stats


def _attempts(a: np.ndarray, c: np.ndarray):
    """Candidate vertex lists of ``{z : a z <= c}`` (pointed), each ``(vertices (p, d), rays
    (q, d), algorithm)``: floating-point cdd on the polyhedron as given, then in rotated bases
    with other row orders (cdd's pivoting trips on some orders, with "numerical inconsistency"
    or -- worse -- a wrong answer, which the caller's LP check catches), and last the exact
    integer double description of :mod:`stance3d.polyhedral.dd` on the homogenised cone ``{(t, z) :
    c t - a z >= 0, t >= 0}``, whose extreme rays with ``t > 0`` are the vertices and with
    ``t = 0`` the rays."""
    cdd = _import_cdd()
    d = a.shape[1]
    orders = (None, cdd.RowOrderType.LEX_MIN, cdd.RowOrderType.MAX_CUTOFF, cdd.RowOrderType.RANDOM_ROW)
    for variant, order in enumerate(orders):
        Q = np.eye(d)
        if variant:
            Q, _ = np.linalg.qr(np.random.default_rng(variant).standard_normal((d, d)))
        try:
            mat = cdd.matrix_from_array(np.column_stack([c, -(a @ Q)]), rep_type=cdd.RepType.INEQUALITY)
            V = cdd.copy_generators(cdd.polyhedron_from_matrix(mat, order))
        except RuntimeError:
            continue
        if len(V.lin_set):
            raise SolverError("vertex enumeration (limits): the balancing forces contain a line (a cone "
                              "that is not pointed); use method='shadow'", "lineality", "cdd")
        arr = np.array(V.array, dtype=float).reshape(-1, 1 + d)
        arr[:, 1:] = arr[:, 1:] @ Q.T  # back from the rotated basis z' = Q^T z
        name = "cdd H->V of the balancing forces" + (f" (variant {variant})" if variant else "")
        yield (*_split(arr), name)
    R = _dd.facets(np.vstack([np.column_stack([c, -a]), np.eye(1, 1 + d)]))  # rays of {x : W x >= 0}
    if R is not None:
        yield (*_split(R), "exact double description of the balancing forces")


def _split(arr: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Homogeneous rows ``(t, z)``: vertices ``z / t`` (t > 0) and rays (t = 0)."""
    top = np.abs(arr[:, 1:]).max(axis=1, initial=0.0)
    is_vertex = arr[:, 0] > 1e-12 * np.maximum(1.0, top)
    return arr[is_vertex, 1:] / arr[is_vertex, :1], arr[~is_vertex, 1:]


def _hull(verts: np.ndarray, rays: np.ndarray) -> ConvexPolygon:
    """``conv(verts) + cone(rays)`` in the plane."""
    if len(verts) == 0:
        return ConvexPolygon.empty()
    rays = rays[np.linalg.norm(rays, axis=1) > 1e-12] if len(rays) else rays
    if len(rays) == 0:
        return ConvexPolygon.from_points(verts)
    cdd = _import_cdd()
    rows = np.vstack([np.column_stack([np.ones(len(verts)), verts]),
                      np.column_stack([np.zeros(len(rays)), rays / np.linalg.norm(rays, axis=1)[:, None]])])
    H = cdd.copy_inequalities(cdd.polyhedron_from_matrix(
        cdd.matrix_from_array(rows, rep_type=cdd.RepType.GENERATOR)))
    arr = np.array(H.array, dtype=float).reshape(-1, 3)
    lin = sorted(H.lin_set)
    N, c = -arr[:, 1:], arr[:, 0]  # c + a . y >= 0  <=>  -a . y <= c
    N, c = np.vstack([N, -N[lin]]), np.concatenate([c, -c[lin]])
    nz = np.linalg.norm(N, axis=1) > 1e-12
    if not nz.any():
        return ConvexPolygon.plane()
    return ConvexPolygon.from_halfplanes(N[nz], c[nz])


def _lp(P: Projection, cost: np.ndarray):
    return lp.solve(cost, np.asarray(P.A), np.asarray(P.b))


def binding(lift: Lifted, limits: ForceLimits, directions: np.ndarray) -> list[str]:
    """Per direction ``(n, 2)`` (e.g. a section's outward edge normals) the name of the limit
    that binds where the section's support in it is attained -- the limit row whose LP dual is
    largest (rows are unit-scaled) -- or ``"friction"`` when no limit row has a dual above
    ``BIND_TOL``: the edge is then where a cone, not a limit, stops the forces. A direction whose
    LP is unbounded is ``"unbounded"``; one whose LP fails otherwise (infeasible for these cones,
    or numerical trouble) is ``"unknown"``, never passed off as friction."""
    P = lift.problem
    rows = len(P.b) - len(lift.rows)
    out = []
    for d in np.atleast_2d(directions):
        res = _lp(P, -(d @ np.asarray(P.L)))
        if res.status != 0:
            out.append("unbounded" if res.status == 3 else "unknown")
            continue
        dual = np.abs(res.eqlin.marginals[rows:])
        j = int(np.argmax(dual)) if len(dual) else -1
        out.append(limits.names[lift.rows[j]] if j >= 0 and dual[j] > BIND_TOL else "friction")
    return out


def binding_limits(stance: Stance, force_limits: ForceLimits, directions: object,
                   wrench: Wrench3 | None = None, edges: int = 8, cone: str = "inscribed") -> list[str]:
    """Which limit binds where the polyhedral section with ``force_limits`` reaches farthest in
    each of ``directions`` ``(n, 2)`` (section frame; e.g. the outward normals of its edges): the
    limit's name, or ``"friction"`` (see :func:`binding`)."""
    from ..limits import as_limits
    from ..problem import as_stance, as_wrench3, projection

    stance, w = as_stance(stance), as_wrench3(wrench)
    limits = as_limits(force_limits, stance, "binding_limits")
    D = np.atleast_2d(np.asarray(directions, dtype=float))
    if D.ndim != 2 or D.shape[1] != 2 or not np.all(np.isfinite(D)):
        raise StanceError(f"binding_limits: directions must be finite and have shape (n, 2), got {D.shape}")
    lift = lifted(projection(stance, w, edges, cone), limits, float(np.linalg.norm(w.force)))
    return binding(lift, limits, D)


def blocking(lift: Lifted, limits: ForceLimits, fnorm: float) -> tuple[str, float]:
    """Why the section is empty with the limits: the name of the limit that must be exceeded most
    (and by how much, in the units of ``h``) when the total excess over all limits is as small as
    it can be (an elastic LP: ``G_lambda lambda - v + s = h``, ``v >= 0``, minimise ``sum v``).
    ``("friction", 0)`` when the region is empty without any limit too."""
    if lift.blocked >= 0:
        i = lift.blocked
        return limits.names[i], float(-limits.h[i])
    P = lift.problem
    r = len(lift.rows)
    rows, cols = P.A.shape
    E = np.hstack([np.asarray(P.A), np.vstack([np.zeros((rows - r, r)), -np.eye(r)])])
    cost = np.concatenate([np.zeros(cols), np.ones(r)])
    res = lp.solve(cost, E, np.asarray(P.b))
    if res.status != 0 or r == 0:
        return "friction", 0.0
    excess = res.x[cols:] * lift.size * fnorm  # back to the units of h
    j = int(np.argmax(excess))
    if excess[j] <= 1e-9 * max(1.0, float(np.abs(limits.h[lift.rows]).max())):
        return "friction", 0.0
    return limits.names[lift.rows[j]], float(excess[j])


__all__ = ["binding", "binding_limits", "blocking", "force_rows", "vertex_enumeration_limited"]
