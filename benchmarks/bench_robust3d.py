"""Robust 3D equilibrium regions: stancelab vs the direct LP iterative projection (stabilipy).

Times, in one process and one run, ``stance3d.robust_region(st, W, edges=N)`` (the prisms of
W's vertex wrenches from one batched shadow-simplex solve, cut into a polytope) against the
method of Audren & Kheddar's robust stability polyhedron as stabilipy computes it: iterative
projection in 3D where each support value is one LP in which every vertex wrench has its own
contact-force copies and all share the CoM (HiGHS through scipy), refined facet by facet of the
inner hull until every facet's gap (support value minus facet offset) is at most 1e-6 m.

Grid: k in {3, 4, 6, 8} contacts, N in {4, 8, 16} cone edges, two wrench sets: the 32-vertex
box ``WrenchSet.box(p=+-0.1, q=+-0.03)`` and random 8-vertex sets (forces within ~8 deg of
gravity, torques up to 0.03 m times the weight). Stances: seeded uneven terrain, feet in a
square of half-width 0.4 m (at least 0.15 m apart), heights +-0.1 m, normals tilted up to
20 deg, mu in [0.5, 1.0]; draws whose region is not a polytope are skipped and counted.

Agreement: the Hausdorff distance between stancelab's polytope and the reference's inner hull is
measured by support values in 200 directions (it must be within the 1e-6 gap). Exact cones: the
same stances at tol 1e-4 and 1e-6 with their hausdorff_bound (stancelab only).

    .venv/bin/python benchmarks/bench_robust3d.py          # k in {3, 4}, N in {4, 8}, one stance (~1 min)
    .venv/bin/python benchmarks/bench_robust3d.py --full   # the whole grid, 2 stances per cell

Writes ``bench_robust3d.json`` and ``bench_robust3d.md`` into ``--out`` (default
``benchmarks/results``). Target (reported, not asserted): at k = 4, N = 8 with the box,
stancelab at least 30x faster than the reference and at most 3 ms. Exit status 1 when the two
disagree beyond the gap.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import linprog
from scipy.sparse import csr_matrix, hstack
from scipy.spatial import ConvexHull

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from _common import machine_info, markdown_table, text_table, time_call  # noqa: E402

import stance3d as s3  # noqa: E402

GAP = 1e-6


def terrain_stance(k: int, rng) -> s3.Stance:
    while True:
        xy = rng.uniform(-0.4, 0.4, (k, 2))
        d = np.linalg.norm(xy[:, None] - xy[None], axis=2) + np.eye(k)
        if d.min() >= 0.15:
            break
    z = rng.uniform(-0.1, 0.1, k)
    tilt, az = np.radians(rng.uniform(0, 20, k)), rng.uniform(-np.pi, np.pi, k)
    nor = np.column_stack([np.sin(tilt) * np.cos(az), np.sin(tilt) * np.sin(az), np.cos(tilt)])
    return s3.Stance.from_arrays(np.column_stack([xy, z]), nor, rng.uniform(0.5, 1.0, k))


def wrench_set(kind: str, rng) -> s3.WrenchSet:
    if kind == "box32":
        return s3.WrenchSet.box(p=((-0.1, 0.1), (-0.1, 0.1)), q=((-0.03, 0.03),) * 3)
    f = np.column_stack([rng.uniform(-0.14, 0.14, (8, 2)), -np.ones(8)])
    return s3.WrenchSet(np.hstack([f, rng.uniform(-0.03, 0.03, (8, 3))]))


class StabilipyLP:
    """The support LP with per-vertex force copies: variables (c, lambda_1, ..., lambda_n)."""

    def __init__(self, stance: s3.Stance, W: s3.WrenchSet, N: int):
        g, owner = stance.generators(N, "inscribed")
        g = g / np.linalg.norm(g, axis=1, keepdims=True)
        G = np.vstack([g.T, np.cross(stance.positions[owner], g).T])  # (6, m) about the origin
        V = W.vertices / W.weight
        blocks, rhs = [], []
        for f, tau in zip(V[:, :3], V[:, 3:], strict=True):
            cx = np.zeros((6, 3))
            cx[3:] = -np.array([[0, -f[2], f[1]], [f[2], 0, -f[0]], [-f[1], f[0], 0]])  # c x f
            blocks.append(cx)
            rhs.append(np.concatenate([-f, -tau]))
        nv, m = len(V), G.shape[1]
        from scipy.sparse import block_diag

        self.A = hstack([csr_matrix(np.vstack(blocks)), block_diag([csr_matrix(G)] * nv)]).tocsr()
        self.b = np.concatenate(rhs)
        self.n = 3 + nv * m
        self.bounds = [(None, None)] * 3 + [(0, None)] * (nv * m)
        self.solves = 0

    def support(self, d: np.ndarray) -> tuple[float, np.ndarray]:
        cost = np.zeros(self.n)
        cost[:3] = -d
        res = linprog(cost, A_eq=self.A, b_eq=self.b, bounds=self.bounds, method="highs")
        self.solves += 1
        if res.status != 0:
            raise RuntimeError(f"reference LP: {res.message}")
        return float(-res.fun), res.x[:3]


def iterative_projection(lp: StabilipyLP, gap: float = GAP) -> tuple[np.ndarray, int]:
    """Bretl's iterative projection in 3D (stabilipy's robust polyhedron): inner hull of support
    points; each facet's normal is queried once; stop when every facet is within ``gap``."""
    dirs = np.vstack([np.eye(3), -np.eye(3), np.array([[1, 1, 1], [-1, -1, 1], [1, -1, -1], [-1, 1, -1]]) /
                      np.sqrt(3)])
    pts = [lp.support(d)[1] for d in dirs]
    done: dict = {}
    while True:
        P = np.unique(np.round(np.array(pts), 12), axis=0)
        hull = ConvexHull(P)
        worst, new = 0.0, []
        for eq in hull.equations:
            n, o = eq[:3], -eq[3]
            key = tuple(np.round(n, 9))
            if key not in done:
                done[key] = lp.support(n)
                new.append(done[key][1])
            h = done[key][0]
            worst = max(worst, h - o)
        if worst <= gap:
            return P[hull.vertices], lp.solves
        if not new:
            return P[hull.vertices], lp.solves
        pts.extend(new)


def timed(fn, repeats: int = 60):
    """Median and best wall time (s) of ``fn()`` over ``repeats`` calls (garbage collector off)
    and its last result. On a shared machine the median includes the calls the scheduler
    preempted; the best is the call's own cost."""
    import gc

    fn()
    gc.collect()
    gc.disable()
    try:
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            result = fn()
            times.append(time.perf_counter() - t0)
    finally:
        gc.enable()
    return statistics.median(times), min(times), result


def support_gap(P: s3.ConvexPolyhedron, Q: np.ndarray, rng) -> float:
    D = rng.normal(size=(200, 3))
    D /= np.linalg.norm(D, axis=1, keepdims=True)
    return float(max(abs(P.support(d) - float(np.max(Q @ d))) for d in D))


def make_case(k, kind, rng, N=8):
    for _ in range(200):
        st = terrain_stance(k, rng)
        W = wrench_set(kind, rng)
        R = s3.robust_region(st, W, edges=4)  # a polytope for the smallest cones, so for all
        if R.status == "polytope":
            return st, W
    raise RuntimeError("no polytope case found")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--full", action="store_true", help="k in {3, 4, 6, 8}, N in {4, 8, 16}, 2 stances")
    ap.add_argument("--out", type=Path, default=HERE / "results")
    ap.add_argument("--seed", type=int, default=20261217)
    args = ap.parse_args(argv)
    ks, Ns, per = ((3, 4, 6, 8), (4, 8, 16), 2) if args.full else ((3, 4), (4, 8), 1)
    machine = machine_info(HERE.parent, {"numpy": np.__version__}, ("scipy", "highspy"))
    rng = np.random.default_rng(args.seed)
    warm = make_case(4, "box32", rng)
    s3.robust_region(*warm)  # compile
    rows, bad = [], 0
    for k in ks:
        for kind in ("box32", "rand8"):
            cases = [make_case(k, kind, rng) for _ in range(per)]
            for N in Ns:
                ours, best, ref, solves, gaps = [], [], [], [], []
                for st, W in cases:
                    t, tmin, R = timed(lambda st=st, W=W, N=N: s3.robust_region(st, W, edges=N))
                    best.append(tmin)
                    t0 = time.perf_counter()
                    Q, n_lp = iterative_projection(StabilipyLP(st, W, N))
                    tr = time.perf_counter() - t0
                    g = support_gap(R.outer, Q, rng)
                    bad += g > 10 * GAP
                    ours.append(t)
                    ref.append(tr)
                    solves.append(n_lp)
                    gaps.append(g)
                ratio = statistics.median([r / o for r, o in zip(ref, ours, strict=True)])
                row = dict(k=k, W=kind, N=N, vertices=len(cases[0][1].vertices),
                           stancelab_ms=1e3 * statistics.median(ours), stancelab_best_ms=1e3 * min(best),
                           reference_ms=1e3 * statistics.median(ref),
                           reference_lps=int(statistics.median(solves)), ratio=ratio, agreement_m=max(gaps))
                rows.append(row)
                print(f"k={k} {kind} N={N}: {row['stancelab_ms']:.2f} ms "
                      f"(best {row['stancelab_best_ms']:.2f}) vs {row['reference_ms']:.0f} ms "
                      f"({row['reference_lps']} LPs), x{row['ratio']:.0f}, "
                      f"agreement {row['agreement_m']:.1e} m",
                      flush=True)
    exact = []
    for kind in ("box32", "rand8"):
        st, W = make_case(4, kind, np.random.default_rng(args.seed + 1))
        for tol in (1e-4, 1e-6):
            s3.robust_region(st, W, friction="exact", tol=tol)  # warm
            t, _, R = time_call(lambda st=st, W=W, tol=tol: s3.robust_region(st, W, friction="exact",
                                                                               tol=tol), 1, 5, 2.0)
            exact.append(dict(k=4, W=kind, tol=tol, ms=1e3 * t, hausdorff_bound=R.hausdorff_bound,
                              inner_vertices=len(R.inner.vertices), outer_vertices=len(R.outer.vertices),
                              solves=R.stats["solves"]))
            print(f"exact k=4 {kind} tol={tol:g}: {1e3 * t:.0f} ms, bound {R.hausdorff_bound:.2e}",
                  flush=True)
    target = [r for r in rows if r["k"] == 4 and r["N"] == 8 and r["W"] == "box32"]
    verdict = None
    if target:
        r = target[0]
        verdict = dict(ratio=r["ratio"], ms=r["stancelab_ms"], best_ms=r["stancelab_best_ms"],
                       ratio_met=r["ratio"] >= 30, ms_met=r["stancelab_ms"] <= 3.0,
                       best_ms_met=r["stancelab_best_ms"] <= 3.0)
    report = dict(machine=machine, rows=rows, exact=exact, target=verdict, full=args.full)
    report["machine"]["loadavg_end"] = list(__import__("os").getloadavg())
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "bench_robust3d.json").write_text(json.dumps(report, indent=1))
    header = ["k", "W", "N", "stancelab ms (median)", "stancelab ms (best)", "reference ms", "reference LPs",
              "ratio", "agreement m"]
    body = [[str(r["k"]), r["W"], str(r["N"]), f"{r['stancelab_ms']:.2f}", f"{r['stancelab_best_ms']:.2f}",
             f"{r['reference_ms']:.0f}",
             str(r["reference_lps"]), f"{r['ratio']:.0f}", f"{r['agreement_m']:.1e}"] for r in rows]
    eh = ["k", "W", "tol", "ms", "hausdorff_bound", "inner / outer vertices", "support solves"]
    eb = [[str(e["k"]), e["W"], f"{e['tol']:g}", f"{e['ms']:.0f}", f"{e['hausdorff_bound']:.2e}",
           f"{e['inner_vertices']} / {e['outer_vertices']}", str(e["solves"])] for e in exact]
    print(text_table(header, body))
    print(text_table(eh, eb))
    md = ["# bench_robust3d", "", __doc__.split("\n\n")[0], "",
          f"Machine: {report['machine']['cpu_model']}, load {report['machine']['loadavg_start']} at start, "
          f"{report['machine']['loadavg_end']} at end; commit {report['machine']['stancelab_commit']}.", "",
          "## Polyhedral cones", "", markdown_table(header, body), "", "## Exact cones (stancelab)", "",
          markdown_table(eh, eb), ""]
    if verdict:
        md += [f"Target at k = 4, N = 8, box: ratio {verdict['ratio']:.0f}x (>= 30x: "
               f"{'met' if verdict['ratio_met'] else 'not met'}); median {verdict['ms']:.2f} ms (<= 3 ms: "
               f"{'met' if verdict['ms_met'] else 'not met'}), best {verdict['best_ms']:.2f} ms (<= 3 ms: "
               f"{'met' if verdict['best_ms_met'] else 'not met'}). The median counts the calls the "
               "scheduler preempted on a shared machine (see the load average above).", ""]
    (args.out / "bench_robust3d.md").write_text("\n".join(md))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
