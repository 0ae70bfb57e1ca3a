"""Exact-cone cross-section of the 3D equilibrium prism: native barrier kernel vs cvxpy vs Clarabel.

Times, in one process and one run, ``stance3d.cross_section(st, friction="exact", tol=tol,
solver=S)`` for the three support solvers of :mod:`stance3d.exact.section`, each refined by the same
adaptive loop to the same certified Hausdorff gap ``tol``:

- ``native``    :mod:`stance3d.exact.barrier`, the compiled barrier method on the 4-variable dual;
- ``cvxpy``     :mod:`stance3d.exact.reference`, one parametrised DPP problem per stance re-solved by Clarabel
                through cvxpy for every support direction;
- ``clarabel``  :mod:`stance3d.exact.reference`, Clarabel's own Python API, one solver built per direction.

Every answer is certified in the same way (weak-duality half-planes checked by the native margin
test, forces projected and checked in the cones), so the three are comparable: each cell reports
the median time per stance, the median number of support solves, whether every run converged,
the worst ``hausdorff_bound``, the median per-stance time ratios cvxpy/native and clarabel/native,
and the agreement of the answers: the Hausdorff distance between the native inner polygon and
each reference inner polygon (which must not exceed the sum of the two bounds), and whether each
inner polygon lies in the other's outer polygon (to 1e-9 m).

Stances: for k in {3, 4, 6, 8} (``--quick``: {3, 4}), seeded random uneven-terrain stances, feet
uniform in a square of half-width 0.4 m (at least 0.1 m apart), heights uniform in +-0.1 m,
normals tilted from vertical by up to 40 deg (uniform tilt and azimuth), one mu per contact
uniform in [0.3, 1.0]; only draws whose section is a bounded polygon with interior (checked
with the native solver at tol 1e-3, not timed) are kept; the others are counted as skipped.

Timing: ``time.perf_counter``, garbage collector off (``_common.time_call``); the first call of
each solver is an untimed warm-up (numba compilation, cvxpy import); stance construction and the
agreement checks are not timed. The native solver is timed as the median of at least 3 calls
(more until ~0.2 s per stance), the reference solvers once per stance (they are 5-60x slower
and their time varies little). ``--cvxpy-tight N`` runs cvxpy at tol 1e-8 on the first N
stances of each k only (default: all; its ratio then uses the same stances).

    .venv/bin/python benchmarks/bench_3d_exact.py            # full grid (about 4 minutes)
    .venv/bin/python benchmarks/bench_3d_exact.py --quick    # k in {3, 4}, tol in {1e-3, 1e-6}, 3 stances

Targets of issue 17, in the same run (after the grid): the ratio clarabel / native at k = 4,
tol = 1e-6 (from the grid's cell; target >= 25x); the README's example (its 4-foot uneven stance
at tol 1e-6; best of ``README_REPEATS`` calls, CPU time ``time.process_time`` and wall time;
target <= 5 ms); ``stance3d.cross_sections(stances, friction="exact", tol=1e-6)`` over
``--batch`` (default 100) seeded k = 4 stances (drawn as above, another seed), CPU and wall time
per stance (best of 3 batch calls; the target on CPU time, which a loaded machine inflates less)
against the loop of single calls, every result checked identical to its
single call and converged (target <= 3 ms per stance); and the directions each k = 4, tol = 1e-6
section used against the minimum its boundary's curvature implies: an arc of radius R needs
directions ``2 sqrt(tol / R)`` apart for an outer vertex to come within tol of the inner chord
(its gap is ``R w^2 / 4`` for a turn w), i.e. ``perimeter / sqrt(4 R tol)``; summed over the
outer vertices of the same section refined to ``tol / 100`` this is ``sum_v sqrt(g_v / tol)``
("bracket minimum"; the issue's ``perimeter / sqrt(8 R tol)``, the sagitta of the chord alone,
is that / sqrt 2, also reported). Flat edges and corners need no more than one direction each
and count ~0 in the sum.

Writes ``bench_3d_exact.json`` (every run) and ``bench_3d_exact.md`` (the tables) into ``--out``
(default ``benchmarks/results``). Exit status 1 when two solvers disagree beyond their certified
bounds, or a solver raises (a bug), else 0; the speed targets (native median <= 5 ms at k = 4,
tol = 1e-6; native >= 10x faster than cvxpy in every cell) are reported, not asserted.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
if str(ROOT) not in sys.path:  # run from a checkout without installing
    sys.path.insert(0, str(ROOT))

import _common  # noqa: E402  (benchmarks/ is sys.path[0] when a script runs)

import stance3d  # noqa: E402
from stance2d.errors import SolverError, StanceError  # noqa: E402

SOLVERS = ("native", "cvxpy", "clarabel")
FULL_KS, FULL_TOLS, FULL_STANCES = (3, 4, 6, 8), (1e-3, 1e-6, 1e-8), 10
QUICK_KS, QUICK_TOLS, QUICK_STANCES = (3, 4), (1e-3, 1e-6), 3
CVXPY_TIGHT_TOL = 1e-8  # at (or below) this tol cvxpy runs on fewer stances (--cvxpy-tight)
NATIVE_MIN_REPEATS, NATIVE_BUDGET_S = 3, 0.2
REFERENCE_REPEATS = 1
MAX_DRAWS = 400  # per k
NEST_TOL = 1e-9  # m: an inner polygon's vertices must lie in the other outer polygon to this

# terrain / stance parameters
HALF_WIDTH_M = 0.4
HEIGHT_M = 0.1
MIN_SEP_M = 0.1
MAX_TILT_DEG = 40.0
MU_RANGE = (0.3, 1.0)

TARGET_NATIVE_MS = 5.0  # native median at k = 4, tol = 1e-6
TARGET_RATIO = 10.0  # cvxpy / native, every cell
TARGET_CLARABEL_RATIO = 25.0  # clarabel / native at k = 4, tol = 1e-6 (issue 17)
TARGET_README_MS = 5.0  # the README's exact example (issue 17)
TARGET_BATCH_MS = 3.0  # cross_sections(friction="exact") per stance, k = 4, tol = 1e-6, 100 stances
README_REPEATS = 30
MINIMUM_REFINE = 100.0  # the curvature minimum is measured on the section refined to tol / this

# the README's exact example (README.md, "With exact Coulomb cones")
README_FEET = [[0.35, 0.25, 0.2], [0.35, -0.25, 0.1], [-0.35, 0.25, 0.0], [-0.35, -0.25, 0.05]]
README_NORMALS = [[-0.47, -0.17, 0.87], [-0.43, 0.25, 0.87], [0.22, -0.13, 0.97], [0.09, 0.15, 0.98]]
README_MU = 0.4


# --------------------------------------------------------------------------------------------
# stances


def random_stance(k: int, rng: np.random.Generator) -> stance3d.Stance:
    """``k`` feet uniform in the square ``|x|, |y| <= HALF_WIDTH_M`` (at least ``MIN_SEP_M``
    apart), heights uniform in ``+-HEIGHT_M``, normals tilted by up to ``MAX_TILT_DEG`` (uniform
    tilt and azimuth), one ``mu`` per contact uniform on ``MU_RANGE``."""
    xy = np.zeros((0, 2))
    while len(xy) < k:
        p = rng.uniform(-HALF_WIDTH_M, HALF_WIDTH_M, 2)
        if len(xy) == 0 or np.min(np.linalg.norm(xy - p, axis=1)) >= MIN_SEP_M:
            xy = np.vstack([xy, p])
    z = rng.uniform(-HEIGHT_M, HEIGHT_M, k)
    tilt = np.radians(rng.uniform(0.0, MAX_TILT_DEG, k))
    az = rng.uniform(0.0, 2 * np.pi, k)
    normals = np.column_stack([np.sin(tilt) * np.cos(az), np.sin(tilt) * np.sin(az), np.cos(tilt)])
    mu = rng.uniform(*MU_RANGE, k)
    return stance3d.Stance.from_arrays(np.column_stack([xy, z]), normals, mu)


def draw_stances(k: int, n: int, seed: int):
    """The first ``n`` seeded draws whose exact section is a bounded polygon with interior;
    returns ``(stances, draw indices, skipped {reason: count})``."""
    stances, draws, skipped = [], [], {}
    for attempt in range(MAX_DRAWS):
        if len(stances) == n:
            break
        st = random_stance(k, np.random.default_rng([seed, k, attempt]))
        try:
            status = stance3d.cross_section(st, friction="exact", tol=1e-3).status
        except SolverError:
            status = "raised"
        if status == "polygon":
            stances.append(st)
            draws.append(attempt)
        else:
            skipped[status] = skipped.get(status, 0) + 1
    return stances, draws, skipped


# --------------------------------------------------------------------------------------------
# one run


def solve(st, tol: float, solver: str):
    return stance3d.cross_section(st, friction="exact", tol=tol, solver=solver)


def timed(st, tol: float, solver: str):
    """(median seconds, repeats, result) of one solver on one stance."""
    if solver == "native":
        return _common.time_call(lambda: solve(st, tol, solver), NATIVE_MIN_REPEATS, 10_000, NATIVE_BUDGET_S)
    return _common.time_call(lambda: solve(st, tol, solver), REFERENCE_REPEATS, REFERENCE_REPEATS, 0.0)


@njit(cache=True)
def _distances(P, V):
    """Distance of each point of ``P`` ``(n, 2)`` to the convex polygon with counter-clockwise
    vertices ``V`` ``(m, 2)`` (0 inside; a point or a segment when m is 1 or 2), and the largest
    signed excess over its edge lines (<= 0 inside)."""
    n, m = P.shape[0], V.shape[0]
    dist = np.empty(n)
    excess = np.empty(n)
    for a in range(n):
        px, py = P[a, 0], P[a, 1]
        best = np.inf
        worst = -np.inf
        for e in range(m):
            ax, ay = V[e, 0], V[e, 1]
            bx, by = V[(e + 1) % m, 0], V[(e + 1) % m, 1]
            ex, ey = bx - ax, by - ay
            l2 = ex * ex + ey * ey
            if l2 > 0.0:
                line = ((px - ax) * ey - (py - ay) * ex) / math.sqrt(l2)
                worst = max(worst, line)
                if abs(line) >= best:  # the segment is no nearer than its line
                    continue
            t = 0.0 if l2 == 0.0 else min(1.0, max(0.0, ((px - ax) * ex + (py - ay) * ey) / l2))
            best = min(best, math.hypot(px - ax - t * ex, py - ay - t * ey))
        inside = m >= 3 and worst <= 0.0
        dist[a] = 0.0 if inside else best
        excess[a] = worst if m >= 3 else best
    return dist, excess


def _ccw(poly) -> np.ndarray:
    V = np.ascontiguousarray(poly.vertices, dtype=float)
    if len(V) >= 3:
        area = np.sum(V[:, 0] * np.roll(V[:, 1], -1) - np.roll(V[:, 0], -1) * V[:, 1])
        if area < 0:
            V = np.ascontiguousarray(V[::-1])
    return V


def hausdorff(a, b) -> float:
    """Hausdorff distance (m) of two bounded convex polygons (their vertices' distances to the
    other polygon, in O(n m) compiled loops: ConvexPolygon.hausdorff is too slow for the
    thousands of vertices of a tol = 1e-8 bound)."""
    A, B = _ccw(a), _ccw(b)
    return float(max(_distances(A, B)[0].max(), _distances(B, A)[0].max()))


def nested(inner, outer) -> bool:
    """Whether the vertices of ``inner`` lie in ``outer`` to NEST_TOL."""
    if inner.is_empty:
        return True
    I, O = _ccw(inner), _ccw(outer)
    if len(O) < 3:
        return bool(np.all(_distances(I, O)[0] <= NEST_TOL))
    return bool(np.all(_distances(I, O)[1] <= NEST_TOL))


def agreement(a, b) -> dict:
    """Native result ``a`` against reference result ``b``."""
    h = hausdorff(a.inner, b.inner)
    allowed = a.hausdorff_bound + b.hausdorff_bound
    return {"hausdorff_inner_m": h, "sum_of_bounds_m": allowed,
            "within_bounds": bool(h <= allowed + 1e-12),
            "native_inner_in_ref_outer": nested(a.inner, b.outer),
            "ref_inner_in_native_outer": nested(b.inner, a.outer)}


# --------------------------------------------------------------------------------------------
# issue 17: the README example, the batch, the curvature minimum


def readme_example() -> dict:
    """The README's exact example at tol 1e-6: best CPU and wall time of README_REPEATS calls."""
    st = stance3d.Stance.from_arrays(np.array(README_FEET), np.array(README_NORMALS), README_MU)
    res = solve(st, 1e-6, "native")
    cpu, wall = [], []
    for _ in range(README_REPEATS):
        t0, c0 = time.perf_counter(), time.process_time()
        solve(st, 1e-6, "native")
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - t0)
    return {"solves": res.stats["solves"], "rounds": res.stats["rounds"],
            "newton_steps": res.stats["newton_steps"], "hausdorff_bound": float(res.hausdorff_bound),
            "inner_area": float(res.inner.area), "outer_area": float(res.outer.area),
            "best_cpu_ms": min(cpu) * 1e3, "best_wall_ms": min(wall) * 1e3,
            "median_wall_ms": statistics.median(wall) * 1e3}


def batch_run(n: int, seed: int, tol: float = 1e-6) -> dict:
    """``cross_sections`` of ``n`` k = 4 stances against the loop of single calls: time per
    stance (best of 3 each), and whether every result is the single call's and converged."""
    stances, _, _ = draw_stances(4, n, seed)
    batch = stance3d.cross_sections(stances, friction="exact", tol=tol)
    singles = [solve(st, tol, "native") for st in stances]
    identical = all(np.array_equal(a.inner.vertices, b.inner.vertices)
                    and np.array_equal(a.outer.vertices, b.outer.vertices)
                    and a.hausdorff_bound == b.hausdorff_bound and np.array_equal(a.values, b.values)
                    for a, b in zip(batch, singles, strict=True))
    certified = all(r.converged and r.hausdorff_bound <= tol for r in batch)
    t_batch = min(_common.time_call(lambda: stance3d.cross_sections(stances, friction="exact", tol=tol),
                                    1, 1, 0.0)[0] for _ in range(3))
    t_loop = min(_common.time_call(lambda: [solve(st, tol, "native") for st in stances], 1, 1, 0.0)[0]
                 for _ in range(3))
    cpu = []
    for _ in range(3):
        c0 = time.process_time()
        stance3d.cross_sections(stances, friction="exact", tol=tol)
        cpu.append(time.process_time() - c0)
    return {"stances": len(stances), "batch_ms_per_stance": t_batch / len(stances) * 1e3,
            "batch_cpu_ms_per_stance": min(cpu) / len(stances) * 1e3,
            "loop_ms_per_stance": t_loop / len(stances) * 1e3, "identical_to_single_calls": identical,
            "all_certified": certified, "median_solves": statistics.median(r.stats["solves"] for r in batch)}


def curvature_minimum(st, tol: float) -> dict:
    """Directions the section of ``st`` used at ``tol`` against ``sum_v sqrt(g_v / tol)`` over the
    outer vertices of the same section refined to ``tol / MINIMUM_REFINE`` (module docstring)."""
    used = solve(st, tol, "native").stats["solves"]
    fine = solve(st, tol / MINIMUM_REFINE, "native")
    V = np.ascontiguousarray(fine.outer.vertices)
    d = _distances(V, _ccw(fine.inner))[0]
    bracket = float(np.sqrt(d / tol).sum())
    return {"used": used, "bracket_minimum": bracket, "issue_minimum": bracket / math.sqrt(2.0),
            "used_over_bracket_minimum": used / max(bracket, 1.0)}


# --------------------------------------------------------------------------------------------
# output


def machine_info():
    return _common.machine_info(ROOT, {"numpy": np.__version__}, ("numba", "cvxpy", "clarabel"))


def fmt_ms(x):
    return "n/a" if x is None else f"{x * 1e3:.2f}"


def fmt_ratio(x):
    return "n/a" if x is None else f"{x:.3g}"


def fmt_g(x):
    return "n/a" if x is None else f"{x:g}"


def fmt_e(x):
    return "n/a" if x is None else ("inf" if not np.isfinite(x) else f"{x:.1e}")


def _median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def summarise(runs):
    """Per-cell numbers from the per-stance ``runs`` of one (k, tol)."""
    out = {"stances": len(runs)}
    for s in SOLVERS:
        rs = [r[s] for r in runs if r.get(s) is not None]
        out[s] = {
            "n": len(rs),
            "median_time_s": _median([r["time_s"] for r in rs]),
            "median_solves": _median([r["solves"] for r in rs]),
            "all_converged": all(r["converged"] for r in rs) if rs else None,
            "converged": sum(r["converged"] for r in rs),
            "worst_bound_m": max((r["hausdorff_bound"] for r in rs), default=None),
        }
    for s in ("cvxpy", "clarabel"):
        both = [r for r in runs if r.get(s) is not None and r.get("native") is not None]
        out[f"{s}_over_native"] = _median([r[s]["time_s"] / r["native"]["time_s"] for r in both])
        ag = [r[f"agree_{s}"] for r in both if r.get(f"agree_{s}") is not None]
        out[f"agree_{s}"] = {
            "max_hausdorff_m": max((a["hausdorff_inner_m"] for a in ag), default=None),
            "all_within_bounds": all(a["within_bounds"] for a in ag) if ag else None,
            "all_nested": all(a["native_inner_in_ref_outer"] and a["ref_inner_in_native_outer"]
                              for a in ag) if ag else None,
        }
    return out


TIME_HEADER = ["k", "tol", "stances", "native ms", "cvxpy ms", "clarabel ms", "solves native",
               "solves cvxpy", "solves clarabel", "cvxpy/native", "clarabel/native"]
ACC_HEADER = ["k", "tol", "converged native", "converged cvxpy", "converged clarabel", "worst bound",
              "H(native, cvxpy)", "H(native, clarabel)", "within bounds", "nested"]


def _yes(x):
    return "n/a" if x is None else ("yes" if x else "NO")


def table_rows(cells):
    tbody, abody = [], []
    for c in cells:
        s = c["summary"]
        n_cvx = s["cvxpy"]["n"]
        stances = str(s["stances"]) + ("" if n_cvx == s["stances"] else f" (cvxpy {n_cvx})")
        tbody.append([str(c["k"]), f"{c['tol']:g}", stances,
                      *(fmt_ms(s[x]["median_time_s"]) for x in SOLVERS),
                      *(fmt_g(s[x]["median_solves"]) for x in SOLVERS),
                      fmt_ratio(s["cvxpy_over_native"]), fmt_ratio(s["clarabel_over_native"])])
        bounds = [s[x]["worst_bound_m"] for x in SOLVERS if s[x]["worst_bound_m"] is not None]
        worst = max(bounds, default=None)
        within = [s[f"agree_{x}"]["all_within_bounds"] for x in ("cvxpy", "clarabel")]
        nest = [s[f"agree_{x}"]["all_nested"] for x in ("cvxpy", "clarabel")]
        abody.append([str(c["k"]), f"{c['tol']:g}",
                      *(f"{s[x]['converged']}/{s[x]['n']}" for x in SOLVERS), fmt_e(worst),
                      *(fmt_e(s[f"agree_{x}"]["max_hausdorff_m"]) for x in ("cvxpy", "clarabel")),
                      _yes(None if None in within else all(within)),
                      _yes(None if None in nest else all(nest))])
    return tbody, abody


def evaluate_targets(cells, issue=None):
    out = {}
    c4 = [c for c in cells if c["k"] == 4 and c["tol"] == 1e-6]
    t = c4[0]["summary"]["native"]["median_time_s"] if c4 else None
    out["a"] = {"text": f"native median <= {TARGET_NATIVE_MS:g} ms at k=4, tol=1e-6",
                "status": "n/a" if t is None else ("PASS" if t * 1e3 <= TARGET_NATIVE_MS else "FAIL"),
                "native_ms": None if t is None else t * 1e3}
    ratios = [(c["k"], c["tol"], c["summary"]["cvxpy_over_native"]) for c in cells]
    known = [r for r in ratios if r[2] is not None]
    failed = [(k, tol) for k, tol, r in known if not r >= TARGET_RATIO]
    out["b"] = {"text": f"native >= {TARGET_RATIO:g}x faster than cvxpy in every (k, tol) cell",
                "status": "n/a" if not known else ("PASS" if not failed else "FAIL"),
                "failed_cells": failed,
                "min_ratio": min((r for _, _, r in known), default=None)}
    if issue is None:
        return out
    r = issue.get("clarabel_ratio")
    out["c"] = {"text": f"clarabel / native >= {TARGET_CLARABEL_RATIO:g}x at k=4, tol=1e-6 "
                        "(median per stance)",
                "status": "n/a" if r is None else ("PASS" if r >= TARGET_CLARABEL_RATIO else "FAIL"),
                "value": r, "fmt": "{:.3g}x"}
    rm = issue["readme"]
    out["d"] = {"text": f"README example (tol 1e-6, {rm['solves']} solves, {rm['rounds']} rounds) <= "
                        f"{TARGET_README_MS:g} ms (best CPU time of {README_REPEATS})",
                "status": "PASS" if rm["best_cpu_ms"] <= TARGET_README_MS else "FAIL",
                "value": rm["best_cpu_ms"], "fmt": "{:.2f} ms"}
    b = issue["batch"]
    ok = (b["batch_cpu_ms_per_stance"] <= TARGET_BATCH_MS and b["identical_to_single_calls"]
          and b["all_certified"])
    out["e"] = {"text": f"cross_sections(friction='exact') <= {TARGET_BATCH_MS:g} ms per stance at k=4, "
                        "tol=1e-6 "
                        f"over {b['stances']} stances, each identical to its single call and certified "
                        f"(identical: {_yes(b['identical_to_single_calls'])}, "
                        f"certified: {_yes(b['all_certified'])}; best CPU time of 3 batches; wall "
                        f"{b['batch_ms_per_stance']:.2f} ms, loop of single calls "
                        f"{b['loop_ms_per_stance']:.2f} ms wall)",
                "status": "PASS" if ok else "FAIL", "value": b["batch_cpu_ms_per_stance"], "fmt": "{:.2f} ms"}
    mins = issue.get("minimum") or []
    if mins:
        ratio = statistics.median(m["used_over_bracket_minimum"] for m in mins)
        out["f"] = {"text": "directions used / bracket curvature minimum at k=4, tol=1e-6 (median; reported)",
                    "status": "reported", "value": ratio, "fmt": "{:.2f}"}
    return out


MIN_HEADER = ["stance", "directions used", "bracket minimum", "issue's minimum", "used / bracket minimum"]


def minimum_rows(mins):
    return [[str(j), str(m["used"]), f"{m['bracket_minimum']:.0f}", f"{m['issue_minimum']:.0f}",
             f"{m['used_over_bracket_minimum']:.2f}"] for j, m in enumerate(mins)]


def write_markdown(path, report, tbody, abody):
    m, s = report["machine"], report["settings"]
    skipped = report["skipped"]
    lines = [
        "# bench_3d_exact: exact-cone cross-section, native barrier kernel vs cvxpy vs Clarabel",
        "",
        f"Command: `{report['command']}`  ",
        f"Date: {report['date']}  ",
        f"Machine: {m['cpu_model']}, {m['cpu_count']} CPUs; Python {m['python']}, numpy {m['numpy']}, "
        f"numba {m['numba']}, cvxpy {m['cvxpy']}, clarabel {m['clarabel']}; "
        f"OPENBLAS_CORETYPE={m['OPENBLAS_CORETYPE'] or 'unset'}; stancelab {m['stancelab_commit']}; "
        f"load average at start {', '.join(f'{x:.2f}' for x in m['loadavg_start'] or [])}, "
        f"at end {', '.join(f'{x:.2f}' for x in report['loadavg_end'] or [])}; "
        f"total {report['elapsed_s']:.0f} s",
        "",
        "`stance3d.cross_section(st, friction=\"exact\", tol=tol, solver=S)`, every solver refined to the "
        "same certified Hausdorff gap `tol` by the same loop and certified by the same checks. Median wall "
        f"time per stance (ms; native: median of >= {NATIVE_MIN_REPEATS} calls per stance, the references "
        f"one call), median number of support solves, and the median per-stance time ratios. Seeded (seed "
        f"{s['seed']}) random uneven-terrain stances: feet in a {2 * HALF_WIDTH_M:g} m square (>= "
        f"{MIN_SEP_M:g} m apart), heights +-{HEIGHT_M:g} m, normals tilted <= {MAX_TILT_DEG:g} deg, mu "
        f"in {list(MU_RANGE)} per contact; only bounded polygons kept (skipped draws per k: "
        + ", ".join(f"k={k}: {v or 'none'}" for k, v in skipped.items()) + ")."
        + (f" At tol {CVXPY_TIGHT_TOL:g} cvxpy ran on the first {s['cvxpy_tight']} stances of each k only "
           "(`stances` column); its ratio uses those stances."
           if s["cvxpy_tight"] < s["stances_per_k"] and any(t <= CVXPY_TIGHT_TOL for t in s["tols"]) else ""),
        "",
        _common.markdown_table(TIME_HEADER, tbody),
        "",
        "Convergence (runs with `hausdorff_bound <= tol`), the worst `hausdorff_bound` (m) over all "
        "solvers and stances, and the agreement: `H(native, S)` is the largest Hausdorff distance (m) "
        "between the native and the reference inner polygons; `within bounds`: every one is at most the "
        "sum of the two bounds; `nested`: each inner polygon lies in the other's outer one "
        f"(to {NEST_TOL:g} m).",
        "",
        _common.markdown_table(ACC_HEADER, abody),
        "",
        "Targets (reported, not asserted):",
        "",
    ]
    issue = report.get("issue17")
    if issue:
        rm, b = issue["readme"], issue["batch"]
        lines[-2:-2] = [
            "",
            f"README example (`cross_section(stance, friction=\"exact\", tol=1e-6)` on its 4-foot uneven "
            f"stance): {rm['solves']} solves in {rm['rounds']} rounds, {rm['newton_steps']} Newton steps, "
            "best "
            f"CPU {rm['best_cpu_ms']:.2f} ms, best wall {rm['best_wall_ms']:.2f} ms, median wall "
            f"{rm['median_wall_ms']:.2f} ms ({README_REPEATS} calls); bound {rm['hausdorff_bound']:.2e} m.",
            "",
            f"Batch: `cross_sections(stances, friction=\"exact\", tol=1e-6)` over {b['stances']} k = 4 "
            "stances "
            f"(seed + 1): {b['batch_cpu_ms_per_stance']:.2f} ms CPU per stance and "
            f"{b['batch_ms_per_stance']:.2f} ms wall (best of 3), the loop of single calls "
            f"{b['loop_ms_per_stance']:.2f} ms; median {b['median_solves']:g} solves; every result "
            f"identical to its single call: {_yes(b['identical_to_single_calls'])}; all converged: "
            f"{_yes(b['all_certified'])}.",
        ]
        if issue.get("minimum"):
            lines[-2:-2] = ["", "Directions used at k = 4, tol = 1e-6 against the curvature minimum (module "
                            "docstring; bracket minimum = sum over the outer vertices of the section "
                            f"refined to tol / {MINIMUM_REFINE:g} of sqrt(gap / tol); the issue's formula "
                            "is that / sqrt 2):",
                            "", _common.markdown_table(MIN_HEADER, minimum_rows(issue["minimum"]))]
    for key, tgt in report["targets"].items():
        extra = ""
        if tgt.get("fmt") and tgt.get("value") is not None:
            extra = " (" + tgt["fmt"].format(tgt["value"]) + ")"
        if key == "a" and tgt.get("native_ms") is not None:
            extra = f" ({tgt['native_ms']:.2f} ms)"
        if key == "b":
            if tgt.get("failed_cells"):
                extra = " (failed: " + ", ".join(f"k={k} tol={t:g}" for k, t in tgt["failed_cells"]) + ")"
            if tgt.get("min_ratio") is not None:
                extra += f" (smallest ratio {tgt['min_ratio']:.3g}x)"
        lines.append(f"- ({key}) {tgt['text']}: **{tgt['status']}**{extra}")
    problems = report["problems"]
    lines += ["", "Agreement and errors: " + ("none flagged." if not problems else "FLAGGED:")]
    lines += [f"- {p}" for p in problems]
    lines += [f"- note: {x}" for x in report["notes"]]
    lines.append("")
    path.write_text("\n".join(lines))


# --------------------------------------------------------------------------------------------
# main


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="k in {3, 4}, tol in {1e-3, 1e-6}, 3 stances per k")
    ap.add_argument("--stances", type=int, default=None, help="stances per k (default 10, --quick 3)")
    ap.add_argument("--cvxpy-tight", type=int, default=None,
                    help=f"stances per k for cvxpy at tol <= {CVXPY_TIGHT_TOL:g} (default: all; cvxpy "
                         "takes about 3 s per stance there)")
    ap.add_argument("--out", type=Path, default=HERE / "results", help="output directory")
    ap.add_argument("--seed", type=int, default=20240601, help="stance seed (default %(default)s)")
    ap.add_argument("--batch", type=int, default=100,
                    help="stances in the cross_sections batch (default 100)")
    args = ap.parse_args(argv)
    Ks, tols, n = (QUICK_KS, QUICK_TOLS, QUICK_STANCES) if args.quick else (FULL_KS, FULL_TOLS, FULL_STANCES)
    n = args.stances or n
    if args.cvxpy_tight is None:
        args.cvxpy_tight = n
    command = " ".join([".venv/bin/python", "benchmarks/bench_3d_exact.py",
                        *(argv if argv is not None else sys.argv[1:])])
    info = machine_info()
    print("bench_3d_exact: exact-cone cross-section, solver in native / cvxpy / clarabel, same certified gap")
    print(f"  grid: k in {list(Ks)}, tol in {list(tols)}, {n} stances per k (cvxpy at tol <= "
          f"{CVXPY_TIGHT_TOL:g}: {min(n, args.cvxpy_tight)})")
    print(f"  Python {info['python']}, numpy {info['numpy']}, numba {info['numba']}, cvxpy {info['cvxpy']}, "
          f"clarabel {info['clarabel']}, {info['cpu_count']} CPUs ({info['cpu_model']})")
    if info["loadavg_start"] is not None:
        print(f"  load average at start: {', '.join(f'{x:.2f}' for x in info['loadavg_start'])}")
    print(flush=True)

    t_start = time.perf_counter()
    # warm-up: numba kernels, cvxpy import and canonicalisation, Clarabel
    warm = random_stance(4, np.random.default_rng([args.seed, 0]))
    for s in SOLVERS:
        try:
            solve(warm, 1e-3, s)
        except SolverError:
            pass

    cells, problems, notes, skipped, stance_record, kept = [], [], [], {}, {}, {}
    for k in Ks:
        stances, draws, skipped[k] = draw_stances(k, n, args.seed)
        kept[k] = stances
        stance_record[k] = [{"draw": d, "positions": st.positions.tolist(), "normals": st.normals.tolist(),
                             "mu": st.mu.tolist()} for d, st in zip(draws, stances, strict=True)]
        if len(stances) < n:
            notes.append(f"k={k}: only {len(stances)} bounded stances in {MAX_DRAWS} draws")
        for tol in tols:
            runs = []
            for j, st in enumerate(stances):
                run = {"stance": j}
                for s in SOLVERS:
                    if s == "cvxpy" and tol <= CVXPY_TIGHT_TOL and j >= args.cvxpy_tight:
                        run[s] = None
                        continue
                    try:
                        t, reps, res = timed(st, tol, s)
                    except (SolverError, StanceError) as exc:
                        run[s] = None
                        problems.append(f"k={k} tol={tol:g} stance {j} (draw {draws[j]}): {s} raised "
                                        f"{type(exc).__name__}: {exc}")
                        continue
                    run[s] = {"time_s": t, "repeats": reps, "solves": res.stats["solves"],
                              "rounds": res.stats["rounds"], "newton_steps": res.stats["newton_steps"],
                              "converged": bool(res.converged and res.hausdorff_bound <= tol),
                              "hausdorff_bound": float(res.hausdorff_bound), "status": res.status,
                              "area": float(res.area)}
                    run[f"_{s}"] = res
                for s in ("cvxpy", "clarabel"):
                    a, b = run.get("_native"), run.get(f"_{s}")
                    run[f"agree_{s}"] = None if a is None or b is None else agreement(a, b)
                    ag = run[f"agree_{s}"]
                    if ag is not None and not (ag["within_bounds"] and ag["native_inner_in_ref_outer"]
                                               and ag["ref_inner_in_native_outer"]):
                        problems.append(f"k={k} tol={tol:g} stance {j} (draw {draws[j]}): native and {s} "
                                        f"disagree: {ag}")
                for s in SOLVERS:
                    run.pop(f"_{s}", None)
                runs.append(run)
            summ = summarise(runs)
            cells.append({"k": k, "tol": tol, "summary": summ, "runs": runs})
            ms = ", ".join(f"{x} {fmt_ms(summ[x]['median_time_s'])}" for x in SOLVERS)
            solves = "/".join(fmt_g(summ[x]["median_solves"]) for x in SOLVERS)
            conv = ", ".join(f"{summ[x]['converged']}/{summ[x]['n']}" for x in SOLVERS)
            print(f"k={k} tol={tol:g}: median ms per stance {ms}; solves {solves}; ratios cvxpy/native "
                  f"{fmt_ratio(summ['cvxpy_over_native'])}, clarabel/native "
                  f"{fmt_ratio(summ['clarabel_over_native'])}; converged {conv}", flush=True)
    # issue 17: the Clarabel ratio at k = 4, tol = 1e-6, the README example, the batch, the minimum
    c4 = [c for c in cells if c["k"] == 4 and c["tol"] == 1e-6]
    issue = {"clarabel_ratio": c4[0]["summary"]["clarabel_over_native"] if c4 else None,
             "readme": readme_example(), "batch": batch_run(args.batch, args.seed + 1),
             "minimum": [curvature_minimum(st, 1e-6) for st in kept.get(4, [])] if c4 else []}
    if not (issue["batch"]["identical_to_single_calls"] and issue["batch"]["all_certified"]):
        problems.append(f"batch: identical to single calls {issue['batch']['identical_to_single_calls']}, "
                        f"all certified {issue['batch']['all_certified']}")
    elapsed = time.perf_counter() - t_start

    targets = evaluate_targets(cells, issue)
    tbody, abody = table_rows(cells)
    print()
    print("median time per stance (ms), median support solves, median time ratios:")
    print(_common.text_table(TIME_HEADER, tbody))
    print()
    print("convergence and agreement (m):")
    print(_common.text_table(ACC_HEADER, abody))
    print()
    if issue["minimum"]:
        print("directions used vs the curvature minimum (k=4, tol=1e-6):")
        print(_common.text_table(MIN_HEADER, minimum_rows(issue["minimum"])))
        print()
    rm = issue["readme"]
    print(f"README example: {rm['solves']} solves, {rm['rounds']} rounds, "
          f"best CPU {rm['best_cpu_ms']:.2f} ms, "
          f"best wall {rm['best_wall_ms']:.2f} ms, median wall {rm['median_wall_ms']:.2f} ms")
    b = issue["batch"]
    print(f"batch of {b['stances']} (k=4, tol 1e-6): {b['batch_cpu_ms_per_stance']:.2f} ms CPU, "
          f"{b['batch_ms_per_stance']:.2f} ms wall per stance, loop "
          f"{b['loop_ms_per_stance']:.2f} ms; identical {b['identical_to_single_calls']}, "
          f"certified {b['all_certified']}")
    for key, tgt in targets.items():
        print(f"target ({key}) {tgt['text']}: {tgt['status']}"
              + (" (" + tgt["fmt"].format(tgt["value"]) + ")"
                 if tgt.get("fmt") and tgt.get("value") is not None else "")
              + (f"  ({tgt['native_ms']:.2f} ms)" if tgt.get("native_ms") is not None else "")
              + (f"  failed: {tgt['failed_cells']}" if tgt.get("failed_cells") else "")
              + (f"  smallest ratio {tgt['min_ratio']:.3g}x" if tgt.get("min_ratio") is not None else ""))
    print(f"skipped draws (not a bounded polygon): {skipped}")
    print("agreement and errors: " + ("none flagged" if not problems else "FLAGGED:"))
    for p in problems:
        print(f"  {p}")
    for note in notes:
        print(f"note: {note}")
    print(f"total benchmark time {elapsed:.1f} s")

    report = {
        "benchmark": "bench_3d_exact",
        "description": "median wall time of one exact-cone cross-section per stance, solver native / cvxpy / "
                       "clarabel, to the same certified Hausdorff gap; agreement of the certified bounds",
        "command": command,
        "date": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
        "machine": info,
        "settings": {"ks": list(Ks), "tols": list(tols), "stances_per_k": n, "cvxpy_tight": args.cvxpy_tight,
                     "cvxpy_tight_tol": CVXPY_TIGHT_TOL, "seed": args.seed, "half_width_m": HALF_WIDTH_M,
                     "height_m": HEIGHT_M, "min_sep_m": MIN_SEP_M, "max_tilt_deg": MAX_TILT_DEG,
                     "mu_range": list(MU_RANGE), "native_min_repeats": NATIVE_MIN_REPEATS,
                     "native_budget_s": NATIVE_BUDGET_S, "reference_repeats": REFERENCE_REPEATS,
                     "nest_tol_m": NEST_TOL, "quick": args.quick},
        "stances": {str(k): v for k, v in stance_record.items()},
        "skipped": {str(k): v for k, v in skipped.items()},
        "cells": cells,
        "targets": targets,
        "issue17": issue,
        "problems": problems,
        "notes": notes,
        "elapsed_s": elapsed,
        "loadavg_end": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    stem = "bench_3d_exact"
    (args.out / f"{stem}.json").write_text(json.dumps(report, indent=2, allow_nan=True) + "\n")
    write_markdown(args.out / f"{stem}.md", report, tbody, abody)
    print(f"wrote {args.out / (stem + '.json')}, {args.out / (stem + '.md')}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
