"""Reference support solves for exact Coulomb cones: cvxpy and Clarabel.

:func:`reference_oracle` gives :func:`stance3d.exact.section.exact_section` the support solves of
``solver="cvxpy"`` (one parametrised DPP problem per stance, re-solved by Clarabel through
cvxpy) and ``solver="clarabel"`` (Clarabel's own Python API, one solver built per direction).
Both solve the primal of :mod:`stance3d.exact.barrier` and hand every answer to
:class:`stance3d.exact.certify.Certifier`, so a solver's tolerance never decides a side. The
solver tolerances are tight (``_solver_tol``: 1e-10) because each repair costs in proportion.
Where a direction has no certified half-plane (the solver found the problem unbounded, or did
not finish next to the edge of the recession cone's polar) the ray of largest gain,
``max c . sum_i E_i^T v_i`` over ``v_i in Q``, ``sum_i B_i^T v_i = 0``, ``sum_i v_i0 <= 1``, is
solved by the same solver (it lies on the recession cone's edge, which the inner bound near the
window depends on; the solver's own certificate is any improving ray, and cvxpy keeps none).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable

import clarabel
import numpy as np

from stance2d.errors import StanceError

from . import barrier as kb
from .certify import Certifier, Outputs

REFERENCE_SOLVERS = ("cvxpy", "clarabel")

Oracle = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple]


def _stacked(data) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``Bt`` ``(m, 3k)`` (the active rows of ``sum_i B_i^T w_i``), ``Et`` ``(2, 3k)`` and the
    active dual components ``(m,)``, for ``w`` flattened contact by contact."""
    active = np.flatnonzero(np.any(data.B != 0.0, axis=(0, 1)))
    k = len(data.B)
    Bt = np.ascontiguousarray(data.B[:, :, active].transpose(2, 0, 1).reshape(len(active), 3 * k))
    Et = np.ascontiguousarray(data.E.transpose(2, 0, 1).reshape(2, 3 * k))
    return Bt, Et, active


def _solver_tol(tol: float) -> float:
    """Clarabel's gap and feasibility tolerances for a section tolerance ``tol`` (m): never
    looser than 1e-10, so that the duals' infeasibility (about this relative size; each costs a
    repair in proportion) and the per-direction gap stay far below ``tol``."""
    return max(min(1e-10, tol / 100.0), 1e-12)


def _settings(tol: float) -> dict:
    t = _solver_tol(tol)
    return {"tol_gap_abs": t, "tol_gap_rel": t, "tol_feas": t, "tol_infeas_abs": t, "tol_infeas_rel": t,
            "tol_ktratio": min(1e-6, t * 100.0), "max_iter": 200}


# --------------------------------------------------------------------------------------------
# Clarabel's own API


def _clarabel_oracle(data, tol: float) -> Oracle:
    """One :class:`clarabel.DefaultSolver` built and solved per direction on

        min -c . Et w   s.t.  Bt w + s0 = b (s0 = 0),   -w_i + s_i = 0 (s_i in SOC(3)),

    whose dual ``z = (z0, z_1 .. z_k)`` has ``z_i = B_i z0 - E_i c``: ``y = z0`` directly."""
    from scipy import sparse  # scipy imported on use: it would more than double `import stance3d`

    k = len(data.B)
    Bt, Et, active = _stacked(data)
    m = len(active)
    A = sparse.csc_matrix(np.vstack([Bt, -np.eye(3 * k)]))
    rhs = np.concatenate([data.b[active], np.zeros(3 * k)])
    cones = ([clarabel.ZeroConeT(m)] if m else []) + [clarabel.SecondOrderConeT(3)] * k
    P = sparse.csc_matrix((3 * k, 3 * k))
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    for key, val in _settings(tol).items():
        setattr(settings, key, val)
    S = clarabel.SolverStatus
    solved = (S.Solved, S.AlmostSolved, S.MaxIterations, S.MaxTime, S.InsufficientProgress, S.NumericalError)

    def solve(c: np.ndarray):
        return clarabel.DefaultSolver(P, -(Et.T @ c), A, rhs, cones, settings).solve()

    def y_of(z: np.ndarray) -> np.ndarray:
        y = np.zeros(4)
        y[active] = z[:m]
        return y

    def interior():
        sol = solve(np.zeros(2))
        return np.array(sol.x) if sol.status in (S.Solved, S.AlmostSolved) else None

    def interior_ray():
        # sum_i B_i^T v_i = 0, sum_i v_i0 = 1, v_i in Q, no objective: near the analytic centre
        norm = np.zeros((1, 3 * k))
        norm[0, 0::3] = 1.0
        Ar = sparse.csc_matrix(np.vstack([Bt, norm, -np.eye(3 * k)]))
        br = np.concatenate([np.zeros(m), [1.0], np.zeros(3 * k)])
        cr = [clarabel.ZeroConeT(m + 1)] + [clarabel.SecondOrderConeT(3)] * k
        sol = clarabel.DefaultSolver(P, np.zeros(3 * k), Ar, br, cr, settings).solve()
        return np.array(sol.x) if sol.status in (S.Solved, S.AlmostSolved) else None

    # the ray of largest gain: max c . Et v s.t. Bt v = 0, sum_i v_i0 <= 1, v_i in SOC(3)
    norm_row = np.zeros((1, 3 * k))
    norm_row[0, 0::3] = 1.0
    A_ray = sparse.csc_matrix(np.vstack([Bt, norm_row, -np.eye(3 * k)]))
    b_ray = np.concatenate([np.zeros(m), [1.0], np.zeros(3 * k)])
    cones_ray = ([clarabel.ZeroConeT(m)] if m else []) + [clarabel.NonnegativeConeT(1)] + \
        [clarabel.SecondOrderConeT(3)] * k

    def best_ray(c: np.ndarray):
        sol = clarabel.DefaultSolver(P, -(Et.T @ c), A_ray, b_ray, cones_ray, settings).solve()
        return sol, (np.array(sol.x) if sol.status in (S.Solved, S.AlmostSolved) else None)

    # largest-margin dual: x = (y_active, s), max s s.t. u_i - s e0 in SOC(3), s <= 1
    Am = np.zeros((3 * k + 1, m + 1))
    for i in range(k):
        Am[3 * i:3 * i + 3, :m] = -data.B[i][:, active]
        Am[3 * i, m] = 1.0
    Am[3 * k, m] = 1.0
    Am = sparse.csc_matrix(Am)
    qm = np.zeros(m + 1)
    qm[m] = -1.0
    cm = [clarabel.SecondOrderConeT(3)] * k + [clarabel.NonnegativeConeT(1)]
    Pm = sparse.csc_matrix((m + 1, m + 1))

    def anchor(c: np.ndarray):
        bm = np.concatenate([-(data.E @ c).reshape(3 * k), [1.0]])
        sol = clarabel.DefaultSolver(Pm, qm, Am, bm, cm, settings).solve()
        if sol.status not in (S.Solved, S.AlmostSolved):
            return None
        return y_of(np.array(sol.x))

    cert = Certifier(data, interior, interior_ray, anchor)

    def oracle(C, Y0, warm):
        out = Outputs(len(C), k)
        for d in range(len(C)):
            c = np.ascontiguousarray(C[d], dtype=float)
            sol = solve(c)
            out.steps[d] = sol.iterations
            x, z = np.array(sol.x), np.array(sol.z)
            if sol.status in (S.PrimalInfeasible, S.AlmostPrimalInfeasible):
                out.infeasible(cert, d, c, [y_of(z)])
            elif sol.status in solved and len(x) == 3 * k and len(z) == m + 3 * k:
                y = y_of(z)
                out.solved(cert, d, c, [y, -y], x)
            if out.status[d] == kb.UNDECIDED:
                # unbounded, or a direction next to the recession cone's polar that the solver
                # could not finish: the ray of largest gain (the solver's own certificate is any
                # improving ray; the best one lies on the cone's edge, which the inner bound near
                # the window depends on)
                sol_r, v = best_ray(c)
                out.steps[d] += sol_r.iterations
                out.unbounded(cert, d, c, v)
                if out.status[d] == kb.UNDECIDED and sol.status in (S.DualInfeasible, S.AlmostDualInfeasible):
                    out.unbounded(cert, d, c, x)
        return out.result()

    oracle.certifier = cert  # type: ignore[attr-defined]  (repair counters, for diagnostics)
    return oracle


# --------------------------------------------------------------------------------------------
# cvxpy (DPP, compiled once) + Clarabel


def _cvxpy_oracle(data, tol: float) -> Oracle:
    """One parametrised problem (parameter ``c``), compiled on the first solve and re-solved per
    direction; a second one (same parameter) for recession rays where the first is unbounded."""
    import cvxpy as cp

    k = len(data.B)
    Bt, Et, active = _stacked(data)
    m = len(active)
    c = cp.Parameter(2)
    w = cp.Variable(3 * k)
    socs = [cp.SOC(w[3 * i], w[3 * i + 1:3 * i + 3]) for i in range(k)]
    eq = Bt @ w == data.b[active]
    prob = cp.Problem(cp.Maximize(c @ (Et @ w)), ([eq] if m else []) + socs)
    assert prob.is_dcp(dpp=True)
    v = cp.Variable(3 * k)
    ray_cons = [cp.SOC(v[3 * i], v[3 * i + 1:3 * i + 3]) for i in range(k)]
    ray_cons.append(cp.sum(v[0::3]) <= 1.0)
    if m:
        ray_cons.append(Bt @ v == 0.0)
    ray_prob = cp.Problem(cp.Maximize(c @ (Et @ v)), ray_cons)
    assert ray_prob.is_dcp(dpp=True)
    opts = {"solver": cp.CLARABEL, "accept_unknown": True, **_settings(tol)}
    ok = (cp.OPTIMAL, cp.OPTIMAL_INACCURATE, cp.USER_LIMIT)

    def run(p) -> bool:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                p.solve(**opts)
        except cp.error.SolverError:
            return False
        return True

    def y_of(dual) -> np.ndarray | None:
        if dual is None or not m:
            return None if m else np.zeros(4)
        y = np.zeros(4)
        y[active] = np.asarray(dual, dtype=float).reshape(m)
        return y

    def interior():
        c.value = np.zeros(2)
        if run(prob) and prob.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) and w.value is not None:
            return np.array(w.value)
        return None

    def interior_ray():
        c.value = np.zeros(2)
        if run(ray_prob) and ray_prob.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) and v.value is not None:
            return np.array(v.value)
        return None

    # largest-margin dual (parameter c as well): max s s.t. u_i(y) - s e0 in Q, s <= 1
    ym, sm = cp.Variable(m), cp.Variable()
    margin_cons = [sm <= 1.0]
    for i in range(k):
        u = data.B[i][:, active] @ ym - data.E[i] @ c
        margin_cons.append(cp.SOC(u[0] - sm, u[1:]))
    margin_prob = cp.Problem(cp.Maximize(sm), margin_cons)
    assert margin_prob.is_dcp(dpp=True)

    def anchor(cd: np.ndarray):
        c.value = cd
        if run(margin_prob) and margin_prob.status in ok and ym.value is not None:
            y = np.zeros(4)
            y[active] = ym.value
            return y
        return None

    cert = Certifier(data, interior, interior_ray, anchor)

    def oracle(C, Y0, warm):
        out = Outputs(len(C), k)
        for d in range(len(C)):
            cd = np.ascontiguousarray(C[d], dtype=float)
            c.value = cd
            if run(prob):
                out.steps[d] = prob.solver_stats.num_iters or 0
                y = y_of(eq.dual_value) if m else np.zeros(4)
                if prob.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
                    out.infeasible(cert, d, cd, [] if y is None else [y, -y])
                elif prob.status in ok:
                    out.solved(cert, d, cd, [] if y is None else [y, -y],
                               None if w.value is None else np.array(w.value))
            if out.status[d] == kb.UNDECIDED and run(ray_prob):
                # unbounded (cvxpy keeps no certificate), or a direction next to the recession
                # cone's polar that the solver could not finish: the ray of largest gain
                out.steps[d] += ray_prob.solver_stats.num_iters or 0
                if ray_prob.status in ok and v.value is not None:
                    out.unbounded(cert, d, cd, np.array(v.value))
        return out.result()

    oracle.certifier = cert  # type: ignore[attr-defined]
    return oracle


def reference_oracle(data, tol: float, solver: str) -> Oracle:
    """Support solves for :func:`stance3d.exact.section.exact_section` by ``solver`` (``"cvxpy"``:
    a DPP problem re-solved by Clarabel through cvxpy; ``"clarabel"``: Clarabel's API, a solver
    per direction) for ``data`` (:class:`stance3d.exact.section.ExactData`) and section tolerance ``tol``
    (m). Returns ``oracle(C, Y0, warm)`` for unit directions ``C`` ``(D, 2)`` with the outputs of
    :func:`stance3d.exact.barrier.support_batch`: ``status`` ``(D,)`` int64 (``OK``, ``UNBOUNDED``,
    ``UNDECIDED``, ``EMPTY``), ``outer`` ``(D,)`` certified upper bounds of ``c . x`` (m; inf
    without a certificate), ``P`` ``(D, 2)`` certified section points (NaN without one), ``W``
    ``(D, k, 3)`` their local forces, ``Y`` ``(D, 4)`` the certified duals, ``rays`` ``(D, 2)``
    certified unit recession directions (NaN unless ``UNBOUNDED``), ``steps`` ``(D,)`` the
    solver's iterations for the direction. ``Y0`` and ``warm`` (warm starts) are ignored. The
    returned function carries ``.certifier`` (repair counters, for diagnostics)."""
    if solver not in REFERENCE_SOLVERS:
        raise StanceError(f"reference_oracle: unknown solver {solver!r} "
                          f"(one of {', '.join(REFERENCE_SOLVERS)})")
    return _cvxpy_oracle(data, tol) if solver == "cvxpy" else _clarabel_oracle(data, tol)


__all__ = ["REFERENCE_SOLVERS", "reference_oracle"]
