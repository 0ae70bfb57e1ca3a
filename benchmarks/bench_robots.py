"""Catalog robots on terrains: the robots pipeline timed, and stancelab against hpp-centroidal-dynamics.

For every robot of ``robots.NAMES`` (the 11 legged robots of example-robot-data) standing on the
terrains ``flat``, ``slope:20``, ``stairs:0.05:0.3`` and ``trough:15`` (mu = 0.6), in one process
and one run, this times:

- ``lump``         ``robots.lump(name, terrain=spec)``: loading the URDF/SRDF/meshes, building the
                   terrain, placing the robot on it, the contacts, the CoM and the mass;
- ``exact``        ``robots.analyse(body, friction="exact")``: certified exact-cone region (1e-6 m),
                   support polygon, CoM verdict and margin;
- ``polyhedral``   ``robots.analyse(body, friction="polyhedral", edges=8)``, the same with 8-edge cones;

and then, on the same linearised cones as hpp (hpp's own generators, ``_hpp.hpp_generators(normals,
mu, 8)``, given to stancelab with ``stance3d.Stance.from_arrays(..., generators=...)``), the question
"where may the CoM be, is it there, and how far from the edge" answered by each library:

- ``stancelab``    ``stance3d.cross_section(st, edges=8)`` + ``stance3d.polygon_margin(region, com)``:
                   region, margin (m) and verdict (``margin >= -1e-9``, which is
                   ``region.contains(com)`` with its 1e-9 m tolerance; checked, untimed);
- ``sl query``     ``polygon_margin`` alone, on that region (the cost of one more CoM);
- ``hpp region``   ``Equilibrium.setNewContacts(P, N, mu, EQUILIBRIUM_ALGORITHM_PP)`` +
                   ``getPolytopeInequalities()``: the region as (H, h) (cddlib's double description);
- ``hpp PP``       ``setNewContacts(..., PP)`` + ``checkRobustEquilibrium(com)``: hpp's verdict;
- ``hpp check``    ``checkRobustEquilibrium(com)`` alone, after ``setNewContacts``;
- ``hpp LP``       ``setNewContacts(..., EQUILIBRIUM_ALGORITHM_LP)`` + ``computeEquilibriumRobustness(com)``:
                   one qpOASES LP per CoM, verdict (robustness > 0) and a force-space robustness, no region;
- ``hpp LP query`` ``computeEquilibriumRobustness(com)`` alone (warm-started qpOASES).

Ratios are hpp's time over stancelab's (``stancelab`` for the first three, ``sl query`` for the
two per-CoM queries). hpp's ``Equilibrium`` objects (built with the body's mass, 8 generators,
qpOASES, warm start, no cdd retries, no canonicalisation, as in bench_3d_polyhedral) and all
inputs are built outside the timed part; ``time.perf_counter``, garbage collector off, median of
at least 3 calls, more until ~0.3 s per cell (``lump``: until ~1 s); a warm-up lump and analysis
(numba, pinocchio) come first.

Agreement, per case: the Hausdorff distance between ``_hpp.hpp_polygon(H, h)`` and stancelab's
region (flagged above 1e-6 m), hpp's ``checkRobustEquilibrium`` verdict and its LP verdict against
stancelab's ``inside`` for the CoM (flagged when they differ), and stancelab's region against 32
HiGHS LP support values (an independent reference, flagged above 1e-6 m; the only check of the
region left where hpp's PP fails). A flagged region says which answer is right: whether hpp's
polygon contains stancelab's (too large: facets missing) or the reverse, a witness CoM (a vertex of
one polygon moved 1% of the way to its centroid, the one farthest outside the other) put to
HiGHS, stancelab, hpp's ``checkRobustEquilibrium`` and hpp's LP, and how far from hpp's the region
of pycddlib-standalone's float cddlib on the same generators is (cddlib, or hpp's wrapper?). A
region marked ``*`` was not certified by the shadow-vertex simplex and came from its fallback,
iterative projection (``stats["fallback_reason"]``). Also reported: region status, CoM margins
(exact: the certified lower bound and the bound ``hausdorff_bound`` of the exact region), and the
area ratio of each region to the support polygon. When ``setNewContacts(PP)`` returns False
(cddlib's floating-point double description finding a "numerical inconsistency", e.g. on a
humanoid's coplanar sole corners) hpp's region and PP verdict are "n/a" with the reason captured
from hpp's output; the script then also tries what an hpp user would (``max_num_cdd_trials = 10``:
hpp perturbs mu, normals and positions by up to 2e-3 at random and retries) and reports how far
that region is from the unperturbed one, for information only (not checked, not reproducible run to
run).

    .venv/bin/python benchmarks/bench_robots.py            # 11 robots x 4 terrains (about 5 minutes)
    .venv/bin/python benchmarks/bench_robots.py --quick    # smoke run: solo12, hyq, talos on flat, slope:20
    .venv/bin/python benchmarks/bench_robots.py --limbs    # limb_disturbance + robust analyse per robot

hpp's shared library is found only when LD_LIBRARY_PATH holds ``<site-packages>/cmeel.prefix/lib``
before Python starts: the script re-executes itself with it (``_hpp._reexec_with_cmeel_libdir``).
Without hpp its columns show "n/a". Writes ``bench_robots.json`` and ``bench_robots.md`` into
``--out`` (default ``benchmarks/results``) and prints the markdown. Exit status 1 when one of
stancelab's own checks fails (its region more than 1e-6 m from the HiGHS support LPs, its verdict
against its margin, or an exception); hpp's regions and verdicts that disagree with stancelab are
flagged in the tables (with the HiGHS witness that says who is right) but do not fail the run.
Speed is reported, not judged.
"""

from __future__ import annotations

import sys
from pathlib import Path

from _hpp import _reexec_with_cmeel_libdir, hpp_generators, hpp_polygon, import_hpp

if __name__ == "__main__":
    _reexec_with_cmeel_libdir(__file__)

import argparse
import contextlib
import datetime as dt
import json
import math
import os
import statistics
import tempfile
import time

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
if str(ROOT) not in sys.path:  # run from a checkout without installing
    sys.path.insert(0, str(ROOT))

import _common  # noqa: E402  (benchmarks/ is sys.path[0] when a script runs)
import scipy  # noqa: E402
from bench_3d_polyhedral import lambda_lp, lp_support_error  # noqa: E402
from scipy.optimize import linprog  # noqa: E402

import robots  # noqa: E402
import stance3d  # noqa: E402
from stance2d.errors import StanceError  # noqa: E402

hcd, HPP_ERROR = import_hpp()

try:
    import cdd  # pycddlib-standalone: the same float cddlib, to confirm hpp's failures
except ImportError:
    cdd = None

TERRAINS = ("flat", "slope:20", "stairs:0.05:0.3", "trough:15")
QUICK_ROBOTS = ("solo12", "hyq", "talos")
QUICK_TERRAINS = ("flat", "slope:20")
MU = 0.6
EDGES = 8
MIN_REPEATS = 3
BUDGET_S = 0.3  # total timed seconds per cell, once MIN_REPEATS are done
MAX_REPEATS = 20_000
LUMP_BUDGET_S = 1.0  # lump loads the robot's files each call
LUMP_MAX_REPEATS = 50
AGREE_TOL = 1e-6  # metres
CONTAINS_TOL = 1e-9  # metres: ConvexPolygon.contains' default tolerance, for the verdict from the margin
LP_DIRECTIONS = 32
RETRY_TRIALS = 10  # hpp's max_num_cdd_trials for the informational retry

# timing cells: name -> label
CELLS = {
    "lump": "robots.lump(name, terrain=spec)",
    "exact": "robots.analyse(body, friction='exact')",
    "polyhedral": "robots.analyse(body, friction='polyhedral', edges=8)",
    "stancelab": "cross_section(st, edges=8) + polygon_margin(region, com) (verdict: margin >= -1e-9), "
                 "hpp's cones",
    "sl_query": "polygon_margin(region, com) on the computed region",
    "hpp_region": "hpp setNewContacts(PP) + getPolytopeInequalities()",
    "hpp_pp": "hpp setNewContacts(PP) + checkRobustEquilibrium(com)",
    "hpp_check": "hpp checkRobustEquilibrium(com) alone",
    "hpp_lp": "hpp setNewContacts(LP) + computeEquilibriumRobustness(com)",
    "hpp_lp_query": "hpp computeEquilibriumRobustness(com) alone (LP)",
}
# ratio name -> (hpp cell, stancelab cell)
RATIOS = {
    "region/stancelab": ("hpp_region", "stancelab"),
    "PP/stancelab": ("hpp_pp", "stancelab"),
    "LP/stancelab": ("hpp_lp", "stancelab"),
    "check/sl query": ("hpp_check", "sl_query"),
    "LP query/sl query": ("hpp_lp_query", "sl_query"),
}


# --------------------------------------------------------------------------------------------
# helpers


def time_call(fn, budget_s=BUDGET_S, max_repeats=MAX_REPEATS):
    """Median wall time (s) of ``fn()`` (see ``_common.time_call``)."""
    return _common.time_call(fn, MIN_REPEATS, max_repeats, budget_s)


@contextlib.contextmanager
def captured_output(sink: list):
    """Collect what C++ code writes to file descriptors 1 and 2 (hpp's error messages) into
    ``sink`` as one string, instead of the terminal."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        try:
            os.dup2(tmp.fileno(), 1)
            os.dup2(tmp.fileno(), 2)
            yield
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)
            tmp.seek(0)
            sink.append(tmp.read().decode(errors="replace").strip())


def cdd_float_check(positions: np.ndarray, gens: list[np.ndarray], mass: float):
    """pycddlib-standalone's float V->H of hpp's 6D generators (columns ``(-g, (-p) x g)``, as in
    hpp's computeGenerators), to tell cddlib's answer from hpp's wrapper: ``(text, polygon)``,
    ``text`` ``"ok (R rows)"`` or the error, ``polygon`` the CoM polygon (``None`` on error)."""
    if cdd is None:
        return None, None
    V = np.array([np.concatenate([-g, np.cross(-p, g)]) for p, G in zip(positions, gens, strict=True)
                  for g in G])
    try:
        mat = cdd.matrix_from_array(np.column_stack([np.zeros(len(V)), V]).tolist(),
                                    rep_type=cdd.RepType.GENERATOR)
        out = cdd.copy_inequalities(cdd.polyhedron_from_matrix(mat))
    except Exception as exc:  # cdd raises RuntimeError on a numerical inconsistency
        return f"{type(exc).__name__}: {' '.join(str(exc).split())}", None
    A = np.array(out.array, dtype=float).reshape(-1, 7)  # b + A x >= 0, i.e. H x <= h
    H, h = -A[:, 1:], A[:, 0]
    lin = sorted(out.lin_set)
    H, h = np.vstack([H, -H[lin]]), np.concatenate([h, -h[lin]])
    return f"ok ({len(A)} rows)", hpp_polygon(H, h, mass)


def highs_feasible(E, C, d, q) -> bool:
    """Whether the CoM ``q`` (2,) is in equilibrium: the lambda-LP (forces in units of m g) is
    feasible for HiGHS."""
    m = E.shape[1]
    res = linprog(np.zeros(m), A_eq=np.vstack([C, E]), b_eq=np.concatenate([d, q]),
                  bounds=[(0, None)] * m, method="highs")
    return res.status == 0


def witness(hpp_poly, region, inset: float = 0.01):
    """A CoM that one polygon holds strictly and the other does not: each vertex moved ``inset``
    of the way to its polygon's centroid (strictly inside it, about a millimetre for a robot, so
    that hpp's strict test ``H (D c + d) <= 0`` is not decided by rounding on the boundary), the
    one farthest outside the other polygon. Returns ``(point (2,), its distance outside the
    other, side)``, ``side`` ``"hpp"`` (a CoM hpp's region holds and stancelab's does not) or
    ``"stancelab"``."""
    best = (None, 0.0, None)
    for poly, other, side in ((hpp_poly, region, "hpp"), (region, hpp_poly, "stancelab")):
        if poly.is_empty or len(poly.vertices) == 0 or not poly.is_bounded:
            continue
        pts = poly.vertices + inset * (poly.centroid - poly.vertices)
        dist = np.atleast_1d(other.distance(pts))
        i = int(np.argmax(dist))
        if dist[i] > best[1]:
            best = (pts[i], float(dist[i]), side)
    return best


def num(x):
    """JSON-safe float (infinities and NaN as strings)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else str(x)


def status_name(s) -> str:
    return getattr(s, "name", str(s))


def hausdorff_or_none(a, b):
    try:
        return float(a.hausdorff(b))
    except (StanceError, ValueError) as exc:  # pragma: no cover - reported, not expected
        print(f"  !! hausdorff raised {type(exc).__name__}: {exc}", flush=True)
        return None


# --------------------------------------------------------------------------------------------
# one case


def same_cones(body, cells: dict, row: dict, flagged: list):
    """stancelab and hpp on hpp's cones for ``body``: fills ``cells`` (timings) and ``row``."""
    pos = np.ascontiguousarray(body.stance.positions, dtype=float)
    nor = np.ascontiguousarray(body.stance.normals, dtype=float)
    mus = np.asarray(body.stance.mu, dtype=float)
    mu = float(mus[0])
    com3 = np.ascontiguousarray(body.com, dtype=float)
    c = com3[:2]
    gens = hpp_generators(nor, mu, EDGES)
    st = stance3d.Stance.from_arrays(pos, nor, mus, generators=gens)
    where = f"{row['robot']} on {row['terrain']}"

    def stancelab():
        region = stance3d.cross_section(st, edges=EDGES)
        margin = stance3d.polygon_margin(region, c)
        return region, margin >= -CONTAINS_TOL, margin

    t, n, (region, inside, margin) = time_call(stancelab)
    cells["stancelab"] = {"time_s": t, "repeats": n}
    t, n, _ = time_call(lambda: stance3d.polygon_margin(region, c) >= -CONTAINS_TOL)
    cells["sl_query"] = {"time_s": t, "repeats": n}
    contains = region.status != "empty" and bool(region.contains(c, tol=CONTAINS_TOL))
    if contains != bool(inside):
        flagged.append({"case": where, "check": "stancelab_verdict", "value": contains,
                        "why": f"region.contains(com) = {contains} but polygon_margin = {margin:.3e} m"})
    sp = stance3d.support_polygon(st)
    same = {"status": region.status, "inside": bool(inside), "margin_m": num(margin),
            "area_m2": num(region.area),
            "area_ratio": num(region.area / sp.area) if sp.area > 0 else None,
            "vertices": region.vertices.tolist(), "method": region.method,
            "fallback_reason": region.stats.get("fallback_reason")}
    if region.status == "polygon":
        same["lp_check_m"] = lp_support_error(region, *lambda_lp(pos, gens), n_dir=LP_DIRECTIONS)
    else:
        same["lp_check_m"] = None
    row["same_cones"] = same
    if same["lp_check_m"] is not None and not same["lp_check_m"] <= AGREE_TOL:
        flagged.append({"case": where, "check": "lp_check", "value": same["lp_check_m"],
                        "why": f"stancelab's region is {same['lp_check_m']:.2e} m from HiGHS support values"})

    hpp = {"available": hcd is not None, "mu": mu}
    row["hpp"] = hpp
    if hcd is None:
        hpp["reason"] = HPP_ERROR
        return
    if np.ptp(mus) > 0:
        hpp["reason"] = "hpp takes one friction coefficient; the contacts have several"
        return
    mass = float(body.mass)

    E, _, _, C, d_lp = lambda_lp(pos, gens)
    eq_lp = hcd.Equilibrium("bench-lp", mass, EDGES, hcd.SOLVER_LP_QPOASES, True, 0, False)
    ok_lp = bool(eq_lp.setNewContacts(pos, nor, mu, hcd.EQUILIBRIUM_ALGORITHM_LP))

    def probe(q, eq_pp):
        """Every verdict at the CoM ``q`` (2,) (at the robot's CoM height): is it a witness?"""
        p3 = np.array([q[0], q[1], com3[2]])
        out = {"point": [float(q[0]), float(q[1])], "stancelab": bool(region.contains(q)),
               "stancelab_margin_m": num(stance3d.polygon_margin(region, q)),
               "highs_feasible": highs_feasible(E, C, d_lp, q),
               "hpp_check": bool(eq_pp.checkRobustEquilibrium(p3)[1])}
        if ok_lp:
            st_, rob = eq_lp.computeEquilibriumRobustness(p3)
            out["hpp_lp"] = bool(st_ == hcd.LP_STATUS_OPTIMAL and rob > 0)
            out["hpp_lp_robustness"] = num(rob)
        return out

    # PP: the region (cddlib), hpp's verdict
    eq = hcd.Equilibrium("bench", mass, EDGES, hcd.SOLVER_LP_QPOASES, True, 0, False)
    out: list[str] = []
    with captured_output(out):
        ok = bool(eq.setNewContacts(pos, nor, mu, hcd.EQUILIBRIUM_ALGORITHM_PP))
    hpp["pp_ok"] = ok
    if ok:
        def region_call():
            eq.setNewContacts(pos, nor, mu, hcd.EQUILIBRIUM_ALGORITHM_PP)
            return eq.getPolytopeInequalities()

        def pp_call():
            eq.setNewContacts(pos, nor, mu, hcd.EQUILIBRIUM_ALGORITHM_PP)
            return eq.checkRobustEquilibrium(com3)

        t, n, (H, h) = time_call(region_call)
        cells["hpp_region"] = {"time_s": t, "repeats": n}
        t, n, _ = time_call(pp_call)
        cells["hpp_pp"] = {"time_s": t, "repeats": n}
        t, n, (status, verdict) = time_call(lambda: eq.checkRobustEquilibrium(com3))
        cells["hpp_check"] = {"time_s": t, "repeats": n}
        poly = hpp_polygon(H, h, mass)
        dist = hausdorff_or_none(poly, region)
        hpp.update(rows=int(H.shape[0]), hausdorff_m=dist, check_status=status_name(status),
                   check_verdict=bool(verdict), margin_m=num(stance3d.polygon_margin(poly, c)))
        if dist is None or not dist <= AGREE_TOL:
            # which one is right? the vertex farthest outside the other polygon, asked of everyone
            q, wd, side = witness(poly, region)
            text, cpoly = cdd_float_check(pos, gens, mass)
            hpp["disagreement"] = {
                "hpp_contains_stancelab": bool(np.all(poly.contains(region.vertices, tol=1e-9))),
                "stancelab_contains_hpp": bool(np.all(region.contains(poly.vertices, tol=1e-9))),
                "witness_side": side, "witness_distance_m": wd,
                "witness": None if q is None else probe(q, eq),
                "cdd_float": text,
                "cdd_float_vs_hpp_m": None if cpoly is None else hausdorff_or_none(cpoly, poly)}
            dis = hpp["disagreement"]
            shape = ("too large (facets missing)" if dis["hpp_contains_stancelab"]
                     else "too small" if dis["stancelab_contains_hpp"] else "crossing stancelab's")
            why = (f"hpp's region is {dist:.3e} m from stancelab's (same cones), {shape}; stancelab's LP "
                   f"check {fmt_e(same['lp_check_m'])} m")
            w = dis["witness"]
            if w is not None:
                why += (f"; at the CoM ({w['point'][0]:.4f}, {w['point'][1]:.4f}) m, {wd:.3e} m outside "
                        f"{'stancelab' if side == 'hpp' else 'hpp'}'s region: HiGHS "
                        f"{'feasible' if w['highs_feasible'] else 'infeasible'}, stancelab "
                        f"{w['stancelab']}, hpp checkRobustEquilibrium {w['hpp_check']}, hpp LP "
                        f"{w.get('hpp_lp', 'n/a')}")
            if dis["cdd_float_vs_hpp_m"] is not None:
                why += (f"; pycddlib-standalone's float cddlib on the same generators gives a region "
                        f"{dis['cdd_float_vs_hpp_m']:.1e} m from hpp's")
            elif text is not None:
                why += f"; pycddlib-standalone's float cddlib on the same generators: {text}"
            flagged.append({"case": where, "check": "hpp_region", "value": dist, "why": why})
        if status != hcd.LP_STATUS_OPTIMAL or bool(verdict) != bool(inside):
            flagged.append({"case": where, "check": "hpp_check_verdict", "value": bool(verdict),
                            "why": f"checkRobustEquilibrium says {bool(verdict)} ({status_name(status)}), "
                                   f"stancelab inside={bool(inside)}, margin {margin:.3e} m"})
    else:
        hpp["pp_reason"] = ("setNewContacts(PP) returned False: hpp says "
                            + (repr(out[0]) if out and out[0] else "nothing"))
        hpp["cdd_float"] = cdd_float_check(pos, gens, mass)[0]
        # what an hpp user would try next: cdd retries on randomly perturbed cones
        eq_r = hcd.Equilibrium("bench-retry", mass, EDGES, hcd.SOLVER_LP_QPOASES, True, RETRY_TRIALS, False)
        out_r: list[str] = []
        with captured_output(out_r):
            ok_r = bool(eq_r.setNewContacts(pos, nor, mu, hcd.EQUILIBRIUM_ALGORITHM_PP))
        retry = {"trials": RETRY_TRIALS, "ok": ok_r,
                 "failed_attempts": out_r[0].count("numerical instability") if out_r else 0}
        if ok_r:
            Hr, hr = eq_r.getPolytopeInequalities()
            _, vr = eq_r.checkRobustEquilibrium(com3)
            pr = hpp_polygon(Hr, hr, mass)
            retry.update(rows=int(Hr.shape[0]), check_verdict=bool(vr),
                         hausdorff_m=hausdorff_or_none(pr, region),
                         polygon="empty" if pr.is_empty else "unbounded" if not pr.is_bounded else "bounded")
        hpp["retry"] = retry

    # LP: one LP per CoM
    hpp["lp_ok"] = ok_lp
    if ok_lp:
        def lp_call():
            eq_lp.setNewContacts(pos, nor, mu, hcd.EQUILIBRIUM_ALGORITHM_LP)
            return eq_lp.computeEquilibriumRobustness(com3)

        t, n, _ = time_call(lp_call)
        cells["hpp_lp"] = {"time_s": t, "repeats": n}
        t, n, (status, robustness) = time_call(lambda: eq_lp.computeEquilibriumRobustness(com3))
        cells["hpp_lp_query"] = {"time_s": t, "repeats": n}
        lp_verdict = status == hcd.LP_STATUS_OPTIMAL and robustness > 0
        hpp.update(lp_status=status_name(status), robustness=num(robustness), lp_verdict=bool(lp_verdict))
        if bool(lp_verdict) != bool(inside):
            flagged.append({"case": where, "check": "hpp_lp_verdict", "value": bool(lp_verdict),
                            "why": f"computeEquilibriumRobustness gives {robustness:.4g} "
                                   f"({status_name(status)}), stancelab inside={bool(inside)}, "
                                   f"margin {margin:.3e} m"})
    else:
        hpp["lp_reason"] = "setNewContacts(LP) returned False"


def run_case(name: str, spec: str, flagged: list, errors: list) -> dict:
    row = {"robot": name, "terrain": spec}
    cells = dict.fromkeys(CELLS)
    row["cells"] = cells
    try:
        t, n, body = time_call(lambda: robots.lump(name, terrain=spec, mu=MU), LUMP_BUDGET_S,
                               LUMP_MAX_REPEATS)
    except StanceError as exc:
        errors.append({"case": f"{name} on {spec}", "stage": "lump", "error": f"{type(exc).__name__}: {exc}"})
        row["error"] = errors[-1]["error"]
        return row
    cells["lump"] = {"time_s": t, "repeats": n}
    row.update(k=len(body.stance), mass_kg=body.mass, com=body.com.tolist(), configuration=body.configuration,
               positions=body.stance.positions.tolist(), normals=body.stance.normals.tolist(),
               max_gap_m=float(np.max(np.abs(body.gaps))))
    analyses = {}
    for key, kw in (("exact", {"friction": "exact"}),
                    ("polyhedral", {"friction": "polyhedral", "edges": EDGES})):
        try:
            t, n, a = time_call(lambda kw=kw: robots.analyse(body, **kw))
        except StanceError as exc:
            errors.append({"case": f"{name} on {spec}", "stage": key,
                           "error": f"{type(exc).__name__}: {exc}"})
            flagged.append({"case": f"{name} on {spec}", "check": key, "value": None,
                            "why": f"analyse raised {errors[-1]['error']}"})
            continue
        cells[key] = {"time_s": t, "repeats": n}
        entry = {"status": a.status, "inside": a.inside, "margin_m": num(a.margin),
                 "margin_bounds_m": [num(m) for m in a.margin_bounds], "area_m2": num(a.area),
                 "support_area_m2": num(a.support_area), "area_ratio": num(a.area_ratio)}
        if key == "polyhedral":
            entry.update(method=a.region.method, fallback_reason=a.region.stats.get("fallback_reason"))
        if key == "exact":
            entry.update(hausdorff_bound_m=num(a.region.hausdorff_bound), converged=bool(a.region.converged),
                         solves=a.region.stats.get("solves"))
        analyses[key] = entry
    row["analyse"] = analyses
    try:
        same_cones(body, cells, row, flagged)
    except StanceError as exc:
        errors.append({"case": f"{name} on {spec}", "stage": "same_cones",
                       "error": f"{type(exc).__name__}: {exc}"})
        flagged.append({"case": f"{name} on {spec}", "check": "stancelab", "value": None,
                        "why": f"cross_section on hpp's cones raised {errors[-1]['error']}"})
    return row


# --------------------------------------------------------------------------------------------
# output


def machine_info():
    return _common.machine_info(ROOT, {"numpy": np.__version__, "scipy": scipy.__version__},
                                ("numba", "hpp-centroidal-dynamics", "pin", "example-robot-data", "trimesh",
                                 "pycddlib-standalone"))


def t_of(row, name):
    c = row["cells"].get(name)
    return None if c is None else c["time_s"]


def fmt_t(x, scale):
    return "n/a" if x is None else f"{x * scale:.1f}" if x * scale < 1e4 else f"{x * scale:.0f}"


def fmt_ratio(x):
    return "n/a" if x is None else f"{x:.3g}"


def fmt_num(x, spec: str) -> str:
    """``x`` formatted by ``spec``; ``None`` is "n/a" and a string (a reason) passes through."""
    if x is None:
        return "n/a"
    return x if isinstance(x, str) else format(x, spec)


def fmt_m(x):
    return fmt_num(x, ".4f")


def fmt_e(x):
    return fmt_num(x, ".1e")


def fmt_bool(x):
    return {True: "yes", False: "no", None: "undecided"}[x]


def ratio(row, key):
    num_, den = RATIOS[key]
    a, b = t_of(row, num_), t_of(row, den)
    return None if a is None or b is None else a / b


def fallback_mark(entry: dict) -> str:
    """``" *"`` when shadow's certificate rejected its result and iterative projection answered."""
    return " *" if entry.get("fallback_reason") else ""


def hpp_note(h: dict) -> str:
    if not h.get("available", False):
        return f"n/a: {h.get('reason', HPP_ERROR)}"
    if h.get("pp_ok") is False:
        rt = h.get("retry", {})
        note = ("PP n/a: cddlib numerical inconsistency" if "instability" in h.get("pp_reason", "")
                else f"PP n/a: {h.get('pp_reason')}")
        if rt.get("ok"):
            shape = "" if rt.get("polygon") == "bounded" else f", {rt.get('polygon')}"
            note += (f"; with {rt['trials']} cdd retries (perturbed cones) {fmt_e(rt.get('hausdorff_m'))} m "
                     f"from the unperturbed region{shape}")
        elif rt:
            note += f"; still fails with {rt['trials']} cdd retries"
        return note
    dis = h.get("disagreement")
    if dis is None:
        return ""
    shape = ("too large (facets missing)" if dis["hpp_contains_stancelab"]
             else "too small" if dis["stancelab_contains_hpp"] else "crossing")
    note = f"hpp region {shape}"
    w = dis.get("witness")
    if w is not None:
        note += (f"; at ({w['point'][0]:.3f}, {w['point'][1]:.3f}) HiGHS "
                 f"{'feasible' if w['highs_feasible'] else 'infeasible'}, hpp check "
                 f"{fmt_bool(w['hpp_check'])}, hpp LP {fmt_bool(w.get('hpp_lp'))}")
    if dis.get("cdd_float_vs_hpp_m") is not None:
        note += f"; float pycddlib {fmt_e(dis['cdd_float_vs_hpp_m'])} m from hpp"
    elif dis.get("cdd_float"):
        note += f"; float pycddlib: {dis['cdd_float'].split(' Use ')[0]}"
    return note


def tables(rows):
    """(header, body) of the four tables: pipeline times, same-cone times, results, agreement."""
    ok = [r for r in rows if "error" not in r]
    pipe_h = ["robot", "terrain", "k", "mass kg", "lump ms", "exact ms", "polyhedral ms", "exact/polyhedral"]
    pipe = []
    for r in ok:
        e, p = t_of(r, "exact"), t_of(r, "polyhedral")
        mark = fallback_mark(r["analyse"].get("polyhedral", {}))
        pipe.append([r["robot"], r["terrain"], str(r["k"]), f"{r['mass_kg']:.2f}",
                     fmt_t(t_of(r, "lump"), 1e3), fmt_t(e, 1e3), fmt_t(p, 1e3) + mark,
                     fmt_ratio(None if e is None or p is None else e / p)])
    same_h = ["robot", "terrain", "hpp rows", "stancelab", "hpp region", "hpp PP", "hpp LP",
              *list(RATIOS)[:3], "sl query", "hpp check", "hpp LP query", *list(RATIOS)[3:]]
    same = []
    for r in ok:
        rows_ = r.get("hpp", {}).get("rows")
        mark = fallback_mark(r.get("same_cones", {}))
        same.append([r["robot"], r["terrain"], "n/a" if rows_ is None else str(rows_),
                     fmt_t(t_of(r, "stancelab"), 1e6) + mark,
                     *(fmt_t(t_of(r, x), 1e6) for x in ("hpp_region", "hpp_pp", "hpp_lp")),
                     *(fmt_ratio(ratio(r, k)) for k in list(RATIOS)[:3]),
                     *(fmt_t(t_of(r, x), 1e6) for x in ("sl_query", "hpp_check", "hpp_lp_query")),
                     *(fmt_ratio(ratio(r, k)) for k in list(RATIOS)[3:])])
    res_h = ["robot", "terrain", "status", "inside", "margin exact m", "exact bound m", "margin poly m",
             "margin hpp cones m", "area ratio exact", "area ratio poly", "area ratio hpp cones"]
    res = []
    for r in ok:
        ex, po = r["analyse"].get("exact", {}), r["analyse"].get("polyhedral", {})
        sc = r.get("same_cones", {})
        res.append([r["robot"], r["terrain"], ex.get("status", "n/a"),
                    fmt_bool(ex.get("inside")) if ex else "n/a", fmt_m(ex.get("margin_m")),
                    fmt_e(ex.get("hausdorff_bound_m")), fmt_m(po.get("margin_m")), fmt_m(sc.get("margin_m")),
                    fmt_m(ex.get("area_ratio")), fmt_m(po.get("area_ratio")), fmt_m(sc.get("area_ratio"))])
    agr_h = ["robot", "terrain", "H(hpp, stancelab) m", "LP check m", "stancelab inside", "hpp check",
             "hpp LP (robustness)", "note"]
    agr = []
    for r in ok:
        sc, h = r.get("same_cones", {}), r.get("hpp", {})
        lp = "n/a" if "lp_verdict" not in h else f"{fmt_bool(h['lp_verdict'])} ({h['robustness']:.3g})"
        agr.append([r["robot"], r["terrain"], fmt_e(h.get("hausdorff_m")), fmt_e(sc.get("lp_check_m")),
                    fmt_bool(sc["inside"]) if "inside" in sc else "n/a",
                    fmt_bool(h["check_verdict"]) if "check_verdict" in h else "n/a", lp, hpp_note(h)])
    return (pipe_h, pipe), (same_h, same), (res_h, res), (agr_h, agr)


STANCELAB_CHECKS = ("stancelab", "stancelab_verdict", "lp_check")


def fatal(flagged: list) -> list:
    """The flags that say stancelab is wrong: its region against the HiGHS support LPs, its
    verdict against its margin, or stancelab raising. A flag on hpp's region or verdict where
    those pass is hpp's error (reported in the tables, not a failure of this benchmark)."""
    return [f for f in flagged if f["check"] in STANCELAB_CHECKS]


def summary(rows, flagged):
    """Medians (and ranges) over the cases, the agreement counts, hpp's failures."""
    ok = [r for r in rows if "error" not in r]
    med = {}
    for name in CELLS:
        ts = [t_of(r, name) for r in ok if t_of(r, name) is not None]
        med[name] = {"median_s": statistics.median(ts) if ts else None, "min_s": min(ts, default=None),
                     "max_s": max(ts, default=None), "cases": len(ts)}
    rat = {}
    for key in RATIOS:
        xs = [ratio(r, key) for r in ok if ratio(r, key) is not None]
        rat[key] = {"median": statistics.median(xs) if xs else None, "min": min(xs, default=None),
                    "max": max(xs, default=None), "cases": len(xs)}
    hs = [r["hpp"]["hausdorff_m"] for r in ok if r.get("hpp", {}).get("hausdorff_m") is not None]
    lps = [r["same_cones"]["lp_check_m"] for r in ok if r.get("same_cones", {}).get("lp_check_m") is not None]
    checks = [(r["hpp"]["check_verdict"], r["same_cones"]["inside"]) for r in ok
              if "check_verdict" in r.get("hpp", {})]
    lpv = [(r["hpp"]["lp_verdict"], r["same_cones"]["inside"]) for r in ok
           if "lp_verdict" in r.get("hpp", {})]
    failures = [{"case": f"{r['robot']} on {r['terrain']}", "reason": r["hpp"]["pp_reason"],
                 "cdd_float": r["hpp"].get("cdd_float"), "retry": r["hpp"].get("retry")}
                for r in ok if r.get("hpp", {}).get("pp_ok") is False]
    # the robots' own analyses against hpp's LP verdict (different cones: information only)
    own = [(r["robot"], r["terrain"], r["analyse"]["exact"]["inside"], r["analyse"]["polyhedral"]["inside"],
            r["hpp"]["lp_verdict"]) for r in ok
           if "lp_verdict" in r.get("hpp", {}) and "exact" in r["analyse"] and "polyhedral" in r["analyse"]]
    wrong = []
    for r in ok:
        dis = r.get("hpp", {}).get("disagreement")
        if dis is None:
            continue
        w, lp = dis.get("witness"), r["same_cones"].get("lp_check_m")
        shape = ("too large" if dis["hpp_contains_stancelab"]
                 else "too small" if dis["stancelab_contains_hpp"] else "crossing")
        confirmed = (lp is not None and lp <= AGREE_TOL
                     and (w is None or w["highs_feasible"] == w["stancelab"]))
        wrong.append({"case": f"{r['robot']} on {r['terrain']}", "hausdorff_m": r["hpp"]["hausdorff_m"],
                      "shape": shape, "stancelab_confirmed": bool(confirmed),
                      "hpp_check_wrong_at_witness": None if w is None
                      else w["hpp_check"] != w["highs_feasible"],
                      "hpp_lp_right_at_witness": None if w is None or "hpp_lp" not in w
                      else w["hpp_lp"] == w["highs_feasible"]})
    return {
        "cases": len(rows), "cases_ok": len(ok), "times": med, "ratios": rat,
        "worst_hpp_hausdorff_m": max(hs, default=None), "hpp_region_cases": len(hs),
        "hpp_region_within": sum(x <= AGREE_TOL for x in hs), "hpp_region_wrong": wrong,
        "worst_lp_check_m": max(lps, default=None), "lp_check_cases": len(lps),
        "check_verdicts_agree": sum(a == b for a, b in checks), "check_verdicts": len(checks),
        "lp_verdicts_agree": sum(a == b for a, b in lpv), "lp_verdicts": len(lpv),
        "own_cones_vs_hpp_lp_differ": [o[:2] for o in own if not (o[2] == o[3] == o[4])],
        "not_balanced": [(r["robot"], r["terrain"]) for r in ok
                         if r.get("same_cones", {}).get("inside") is False],
        "hpp_pp_failures": failures, "flagged": len(flagged), "fatal": len(fatal(flagged)),
    }


def headline(s) -> list[str]:
    t, r = s["times"], s["ratios"]

    def ms(x):
        return "n/a" if x is None else f"{x * 1e3:.1f} ms"

    def us(x):
        return "n/a" if x is None else f"{x * 1e6:.1f} µs"

    def rr(key):
        x = r[key]
        if x["median"] is None:
            return "n/a"
        return f"{x['median']:.3g}x (range {x['min']:.3g}x to {x['max']:.3g}x, {x['cases']} cases)"

    lines = [
        f"- `robots.lump`: median {ms(t['lump']['median_s'])} (range {ms(t['lump']['min_s'])} to "
        f"{ms(t['lump']['max_s'])}); `analyse` exact {ms(t['exact']['median_s'])}, polyhedral (8 edges) "
        f"{ms(t['polyhedral']['median_s'])} (medians over {t['lump']['cases']} cases).",
        f"- Same cones, region + verdict + margin: stancelab median {us(t['stancelab']['median_s'])}; "
        f"hpp setNewContacts(PP) + getPolytopeInequalities {us(t['hpp_region']['median_s'])}, "
        f"setNewContacts(PP) + checkRobustEquilibrium {us(t['hpp_pp']['median_s'])}, "
        f"setNewContacts(LP) + computeEquilibriumRobustness {us(t['hpp_lp']['median_s'])}.",
        f"- Ratios hpp / stancelab (median): region {rr('region/stancelab')}; PP verdict "
        f"{rr('PP/stancelab')}; LP verdict {rr('LP/stancelab')}.",
        f"- One more CoM on a known region: stancelab {us(t['sl_query']['median_s'])}, hpp "
        f"checkRobustEquilibrium {us(t['hpp_check']['median_s'])} ({rr('check/sl query')}), hpp LP "
        f"computeEquilibriumRobustness {us(t['hpp_lp_query']['median_s'])} ({rr('LP query/sl query')}).",
    ]
    lines.append(
        f"- Agreement: hpp's region within {AGREE_TOL:g} m (Hausdorff) of stancelab's in "
        f"{s['hpp_region_within']}/{s['hpp_region_cases']} cases; stancelab vs {LP_DIRECTIONS} HiGHS support "
        f"LPs worst {fmt_e(s['worst_lp_check_m'])} m over {s['lp_check_cases']} cases; verdicts for the "
        f"robot's CoM: checkRobustEquilibrium = stancelab's in {s['check_verdicts_agree']}/"
        f"{s['check_verdicts']}, hpp's LP in {s['lp_verdicts_agree']}/{s['lp_verdicts']}; "
        + ("nothing flagged." if s["flagged"] == 0 else
           f"{s['flagged']} flagged, {s['fatal']} of them against stancelab's own checks (exit status "
           f"{1 if s['fatal'] else 0}: hpp's errors confirmed by HiGHS are reported, not fatal)."))
    if s["hpp_region_wrong"]:
        ws = s["hpp_region_wrong"]
        text = "- hpp's region is wrong (setNewContacts returns True) on " + ", ".join(
            f"{x['case']} ({x['shape']}, {x['hausdorff_m']:.2g} m)" for x in ws)
        if all(x["stancelab_confirmed"] for x in ws):
            text += ": stancelab is confirmed by the HiGHS LPs every time"
        checked = [x["hpp_check_wrong_at_witness"] for x in ws if x["hpp_check_wrong_at_witness"] is not None]
        if checked and all(checked):
            text += (f"; at a witness CoM ({len(checked)} cases) hpp's checkRobustEquilibrium contradicts "
                     "HiGHS")
            if all(x["hpp_lp_right_at_witness"] for x in ws if x["hpp_check_wrong_at_witness"] is not None):
                text += ", while hpp's own LP (computeEquilibriumRobustness) agrees with HiGHS"
        lines.append(text + ".")
    f = s["hpp_pp_failures"]
    if f:
        lines.append(f"- hpp's setNewContacts(PP) fails on {len(f)}/{s['cases_ok']} cases ("
                     + ", ".join(x["case"] for x in f) + "): cddlib's float double description reports a "
                     "numerical inconsistency" + (" (pycddlib-standalone's float cddlib fails the same way "
                                                  "on the same generators)" if all(
                                                      x["cdd_float"] and not x["cdd_float"].startswith("ok")
                                                      for x in f) else "") + ".")
    if s["not_balanced"]:
        lines.append("- CoM outside the region (both libraries agree): "
                     + ", ".join(f"{a} on {b}" for a, b in s["not_balanced"]) + ".")
    return lines


def write_markdown(path: Path, report: dict, tabs) -> str:
    info = report["machine"]
    load = info.get("loadavg_start")
    load_end = report.get("loadavg_end")
    (ph, pb), (sh, sb), (rh, rb), (ah, ab) = tabs
    s = report["summary"]
    lines = [
        "# bench_robots: catalog robots on terrains, stancelab vs hpp-centroidal-dynamics", "",
        f"Command: `{report['command']}`  ",
        f"Date: {report['date']}  ",
        f"Machine: {info['cpu_model']}, {info['cpu_count']} CPUs; Python {info['python']}, numpy "
        f"{info['numpy']}, numba {info['numba']}, hpp-centroidal-dynamics {info['hpp-centroidal-dynamics']}, "
        f"pin {info['pin']}, example-robot-data {info['example-robot-data']}; stancelab "
        f"{info['stancelab_commit']}"
        + (f"; load average at start {', '.join(f'{x:.2f}' for x in load)}" if load else "")
        + (f", at end {', '.join(f'{x:.2f}' for x in load_end)}" if load_end else "")
        + f"; total {report['elapsed_s']:.0f} s", "",
        "## Headline", "", *headline(s), "",
        "## The robots pipeline", "",
        f"Median wall time per call (ms): `robots.lump(name, terrain=spec, mu={MU})` (loads the robot's "
        "files each call; at least 3 calls, more until ~1 s), `robots.analyse(body, friction='exact')` "
        "(certified to 1e-6 m) and `robots.analyse(body, friction='polyhedral', edges=8)` (stancelab's own "
        "cones; `*`: shadow's certificate rejected its result, iterative projection answered); k is the "
        "number of contacts.", "",
        _common.markdown_table(ph, pb), "",
        "## Same cones: stancelab vs hpp-centroidal-dynamics", "",
        "Median wall time per call (µs) on hpp's own 8-edge cones (given to stancelab explicitly). "
        "`stancelab`: `cross_section` + `polygon_margin` (region, margin, verdict `margin >= -1e-9`); "
        "`hpp region`: `setNewContacts(PP)` + `getPolytopeInequalities()`; `hpp PP`: `setNewContacts(PP)` "
        "+ `checkRobustEquilibrium(com)`; `hpp LP`: `setNewContacts(LP)` + "
        "`computeEquilibriumRobustness(com)` "
        "(no region). `sl query`, `hpp check`, `hpp LP query`: one more CoM once the contacts are set "
        "(stancelab: `polygon_margin` on the region). Ratios are hpp's time over stancelab's; "
        "`hpp rows` the rows of hpp's H; n/a where hpp's setNewContacts(PP) fails. `*`: the shadow-vertex "
        "simplex's certificate rejected its result and stancelab answered by iterative projection.", "",
        _common.markdown_table(sh, sb), "",
        "## Regions and CoM margins", "",
        "`status`, `inside` and `margin exact` from `analyse(friction='exact')` (margin: the certified lower "
        "bound, metres, positive inside); `exact bound` its certified Hausdorff bound between inner and "
        "outer polygons; `margin poly` from `analyse(friction='polyhedral', edges=8)` (stancelab's "
        "cones), `margin hpp cones` on hpp's cones; area ratios: region area over support polygon area.", "",
        _common.markdown_table(rh, rb), "",
        "## Agreement", "",
        "`H(hpp, stancelab)`: Hausdorff distance (m) between hpp's region (`hpp_polygon(H, h)`) and "
        f"stancelab's on the same cones (flagged above {AGREE_TOL:g} m); `LP check`: stancelab's region "
        f"against {LP_DIRECTIONS} HiGHS support LPs (independent of both libraries); verdicts for the "
        "robot's CoM: stancelab's `inside`, hpp's `checkRobustEquilibrium` (PP) and its LP "
        "(`computeEquilibriumRobustness > 0`; robustness in brackets, hpp's force-space measure, newtons "
        f"here with the body's mass). Where PP fails, hpp with `max_num_cdd_trials = {RETRY_TRIALS}` "
        "(random perturbation of mu, normals and positions by up to 2e-3, then retry) is shown for "
        "information: its region is the perturbed cones', not checked.", "",
        _common.markdown_table(ah, ab), "",
    ]
    flagged = report["agreement"]["flagged"]
    lines.append(f"Agreement (tolerance {AGREE_TOL:g} m, verdicts equal): "
                 + ("all within." if not flagged else "FLAGGED:"))
    for f in flagged:
        lines.append(f"- {f['case']} {f['check']}: {f['why']}")
    fails = s["hpp_pp_failures"]
    if fails:
        lines += ["", "hpp setNewContacts(PP) failures:"]
        for f in fails:
            extra = "" if f["cdd_float"] is None else f"; pycddlib-standalone float V->H: {f['cdd_float']}"
            lines.append(f"- {f['case']}: {f['reason']}{extra}")
    if s["own_cones_vs_hpp_lp_differ"]:
        lines += ["", "Verdicts that differ between exact cones, stancelab's polyhedral cones and hpp's LP "
                  "(different cones, so possible near the boundary): "
                  + ", ".join(f"{a} on {b}" for a, b in s["own_cones_vs_hpp_lp_differ"])]
    if report["errors"]:
        lines += ["", "Errors: " + "; ".join(f"{e['case']} ({e['stage']}): {e['error']}"
                                             for e in report["errors"])]
    lines.append("")
    text = "\n".join(lines)
    path.write_text(text)
    return text


# --------------------------------------------------------------------------------------------
# main


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help=f"smoke run: robots {', '.join(QUICK_ROBOTS)} on {', '.join(QUICK_TERRAINS)}")
    ap.add_argument("--robots", nargs="+", default=None, help="catalog names (default: all of robots.NAMES)")
    ap.add_argument("--terrains", nargs="+", default=None,
                    help=f"terrain specs (default: {' '.join(TERRAINS)})")
    ap.add_argument("--out", type=Path, default=HERE / "results", help="output directory")
    ap.add_argument("--limbs", action="store_true", help="instead: limb_disturbance and the robust analyse "
                    "per robot (benchmarks/_limbs.py; with --quick polyhedral cones only)")
    args = ap.parse_args(argv)
    if args.limbs:
        import _limbs

        return _limbs.run(tuple(args.robots or robots.NAMES), args.out, args.quick)
    names = tuple(args.robots or (QUICK_ROBOTS if args.quick else robots.NAMES))
    specs = tuple(args.terrains or (QUICK_TERRAINS if args.quick else TERRAINS))
    command = " ".join([".venv/bin/python", "benchmarks/bench_robots.py",
                        *(argv if argv is not None else sys.argv[1:])])

    info = machine_info()
    print("bench_robots: catalog robots on terrains; robots pipeline timed; stancelab vs hpp on hpp's cones")
    for name, label in CELLS.items():
        print(f"  {name:>12} = {label}")
    print(f"  robots: {', '.join(names)}; terrains: {', '.join(specs)}; mu {MU}; {EDGES}-edge cones")
    print(f"  timing: perf_counter, median of >= {MIN_REPEATS} calls (more until {BUDGET_S} s per cell, "
          f"lump until {LUMP_BUDGET_S} s), gc off; agreement tolerance {AGREE_TOL:g} m")
    print(f"  Python {info['python']}, numpy {info['numpy']}, numba {info['numba']}, hpp-centroidal-dynamics "
          f"{info['hpp-centroidal-dynamics']}, pin {info['pin']}, {info['cpu_count']} CPUs "
          f"({info['cpu_model']})")
    if hcd is None:
        print(f"  hpp n/a: {HPP_ERROR}")
    if info["loadavg_start"] is not None:
        print(f"  load average at start: {', '.join(f'{x:.2f}' for x in info['loadavg_start'])}")
    print(flush=True)

    # warm-up: pinocchio and the robot loaders, numba kernels, HiGHS
    wb = robots.lump(names[0], terrain=specs[0], mu=MU)
    robots.analyse(wb, friction="exact")
    robots.analyse(wb, friction="polyhedral", edges=EDGES)
    wg = hpp_generators(wb.stance.normals, MU, EDGES)
    stance3d.cross_section(stance3d.Stance.from_arrays(wb.stance.positions, wb.stance.normals, wb.stance.mu,
                                                       generators=wg), edges=EDGES)

    rows, flagged, errors = [], [], []
    t_start = time.perf_counter()
    for name in names:
        for spec in specs:
            n_flag = len(flagged)
            r = run_case(name, spec, flagged, errors)
            rows.append(r)
            if "error" in r:
                print(f"{name:>9} {spec:<16} n/a: {r['error']}", flush=True)
                continue
            h, sc, ex = r.get("hpp", {}), r.get("same_cones", {}), r["analyse"].get("exact", {})
            pp = (f"H {fmt_e(h.get('hausdorff_m'))} m, check {h.get('check_verdict')}" if h.get("pp_ok")
                  else "PP n/a")
            ms = {x: fmt_t(t_of(r, x), 1e3) for x in ("lump", "exact", "polyhedral")}
            us = {x: fmt_t(t_of(r, x), 1e6) for x in ("stancelab", "hpp_region", "hpp_pp", "hpp_lp")}
            print(f"{name:>9} {spec:<16} k={r['k']}: lump {ms['lump']} ms, exact {ms['exact']} ms, poly "
                  f"{ms['polyhedral']} ms; same cones: stancelab {us['stancelab']} us, hpp region "
                  f"{us['hpp_region']} PP {us['hpp_pp']} LP {us['hpp_lp']} us; {pp}, LP "
                  f"{h.get('lp_verdict')}; inside {sc.get('inside')}, margin exact "
                  f"{fmt_m(ex.get('margin_m'))} m"
                  + ("  <-- FLAGGED" if len(flagged) > n_flag else ""), flush=True)
    elapsed = time.perf_counter() - t_start

    tabs = tables(rows)
    report = {
        "benchmark": "bench_robots",
        "description": "catalog robots on terrains: robots.lump and robots.analyse timed; on hpp's cones "
                       "stancelab's region + verdict + margin against hpp-centroidal-dynamics' PP region, "
                       "PP verdict and LP robustness, with their agreement",
        "command": command,
        "date": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
        "machine": info,
        "settings": {"robots": list(names), "terrains": list(specs), "mu": MU, "edges": EDGES,
                     "min_repeats": MIN_REPEATS, "budget_s": BUDGET_S, "lump_budget_s": LUMP_BUDGET_S,
                     "agree_tol_m": AGREE_TOL, "lp_directions": LP_DIRECTIONS, "retry_trials": RETRY_TRIALS,
                     "quick": args.quick},
        "cells": CELLS,
        "ratios": {k: f"{a} / {b}" for k, (a, b) in RATIOS.items()},
        "hpp_error": HPP_ERROR,
        "rows": rows,
        "summary": summary(rows, flagged),
        "agreement": {"flagged": flagged},
        "errors": errors,
        "elapsed_s": elapsed,
        "loadavg_end": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "bench_robots.json").write_text(json.dumps(report, indent=2, allow_nan=True) + "\n")
    text = write_markdown(args.out / "bench_robots.md", report, tabs)
    print()
    print(text)
    print(f"wrote {args.out / 'bench_robots.json'}, {args.out / 'bench_robots.md'}")
    return 1 if fatal(flagged) else 0


if __name__ == "__main__":
    sys.exit(main())
