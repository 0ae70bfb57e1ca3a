"""The exact boundary of 3-contact sections: ``stance3d.exact_boundary`` against the certified SOCP section.

A user who wants the exact section's boundary otherwise refines the SOCP section
(``cross_section(st, friction="exact", tol=...)``, certified inner and outer polygons) to a
smaller ``tol``. This script times, in one process and one run, per stance:

- ``socp 1e-8``   the SOCP section at tol 1e-8 (the tracer's seed, included in its time);
- ``trace``       ``exact_boundary(st, tol=1e-8)``: the SOCP section, the sympy derivation and
                  lambdification, the continuation and the edges;
- ``socp 1e-10``  the SOCP section at tol 1e-10 (where the native solver converges there),

and reports what each delivers: the SOCP's certified bracket (``hausdorff_bound``) against the
tracer's silhouette residual and closure, and the ratios trace / socp-1e-8 and
trace / socp-1e-10. Stances: ``bowl(seed)`` of ``papers/silhouettes`` (three contacts around
the origin on uneven ground, normals tilted 20-50 degrees inward, mu 0.5), the sections with a
closed boundary only.

    .venv/bin/python benchmarks/bench_boundary.py [--stances N] [--out DIR]

Writes ``bench_boundary.json`` and ``bench_boundary.md`` into ``--out`` (default
``benchmarks/results``). Exit status 1 when a traced boundary is not closed to 1e-11 m, has a
silhouette residual above 1e-10, or leaves the SOCP's certified bounds; else 0. Times are
reported, never asserted.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import statistics
import sys
import time
from pathlib import Path

import _common
import numpy as np
import scipy
import sympy

import stance3d as s3
from stance2d.errors import SolverError

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT / "papers" / "silhouettes"))
from run import agreement, bowl  # noqa: E402  (the study's stance family and its checks)


def check(B) -> dict:
    return {**agreement(B, 100), "pieces": len(B.arcs)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--stances", type=int, default=12, help="bowl seeds 0..N-1 (default %(default)s)")
    ap.add_argument("--out", type=Path, default=HERE / "results")
    args = ap.parse_args(argv)
    info = _common.machine_info(ROOT, {"numpy": np.__version__, "scipy": scipy.__version__,
                                       "sympy": sympy.__version__})
    print("bench_boundary: exact_boundary vs the certified SOCP section (3 contacts)")
    print(f"  Python {info['python']}, numpy {info['numpy']}, sympy {info['sympy']}, "
          f"{info['cpu_count']} CPUs ({info['cpu_model']})", flush=True)
    s3.cross_section(bowl(0), friction="exact", tol=1e-3)  # warm-up: compiled kernels
    rows, problems = [], []
    for seed in range(args.stances):
        st = bowl(seed)
        t_socp, _, sec = _common.time_call(
            lambda st=st: s3.cross_section(st, friction="exact", tol=1e-8), 1, 3, 0.5)
        if sec.status != "polygon":
            continue
        t0 = time.perf_counter()
        B = s3.exact_boundary(st, tol=1e-8)
        t_trace = time.perf_counter() - t0
        try:
            t_tight, _, tight = _common.time_call(
                lambda st=st: s3.cross_section(st, friction="exact", tol=1e-10), 1, 1, 0.0)
            tight_bound = float(tight.hausdorff_bound) if tight.converged else None
        except SolverError:
            t_tight, tight_bound = None, None
        c = check(B)
        if c["gap"] > 1e-11 or c["residual"] > 1e-10 or min(c["above_inner"], c["below_outer"]) < -1e-12:
            problems.append(f"bowl {seed}: {c}")
        rows.append({"seed": seed, "socp_s": t_socp, "trace_s": t_trace, "tight_s": t_tight,
                     "socp_bound": float(sec.hausdorff_bound), "tight_bound": tight_bound, **c})
        print(f"  bowl {seed:2d}: socp {t_socp * 1e3:7.1f} ms (bound {sec.hausdorff_bound:.1e})  trace "
              f"{t_trace:6.2f} s (residual {c['residual']:.0e}, closed {c['gap']:.0e})  socp 1e-10 "
              + (f"{t_tight * 1e3:7.1f} ms (bound {tight_bound:.1e})" if tight_bound is not None
                 else "failed"),
              flush=True)
    r1 = [r["trace_s"] / r["socp_s"] for r in rows]
    r2 = [r["trace_s"] / r["tight_s"] for r in rows if r["tight_bound"] is not None]
    header = ["bowl", "SOCP 1e-8 (ms)", "its bound (m)", "trace (s)", "pieces", "residual", "closure (m)",
              "SOCP 1e-10 (ms)", "its bound (m)"]
    body = [[str(r["seed"]), f"{r['socp_s'] * 1e3:.1f}", f"{r['socp_bound']:.1e}", f"{r['trace_s']:.2f}",
             str(r["pieces"]), f"{r['residual']:.0e}", f"{r['gap']:.0e}",
             f"{r['tight_s'] * 1e3:.1f}" if r["tight_bound"] is not None else "failed",
             f"{r['tight_bound']:.1e}" if r["tight_bound"] is not None else "—"] for r in rows]
    worst = max(r["residual"] for r in rows)
    summary = (f"Median ratio trace / SOCP(1e-8): {statistics.median(r1):.2g}x; trace / SOCP(1e-10): "
               + (f"{statistics.median(r2):.2g}x" if r2 else "—")
               + f" (the native SOCP reached 1e-10 on {len(r2)} of {len(rows)} stances and raised "
               "SolverError on the others). The trace gives the boundary to its silhouette residual "
               f"(at most {worst:.0e} here) with every piece labelled by its contact mode; the SOCP "
               "brackets it to its bound.")
    md = (f"# bench_boundary ({dt.date.today()})\n\nCommand: `.venv/bin/python benchmarks/bench_boundary.py"
          f" --stances {args.stances}`; commit {info['stancelab_commit']}; {info['cpu_count']} CPUs "
          f"({info['cpu_model']}).\n\n" + _common.markdown_table(header, body) + "\n\n" + summary + "\n")
    if problems:
        md += "\nProblems:\n\n" + "\n".join(f"- {p}" for p in problems) + "\n"
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "bench_boundary.md").write_text(md)
    (args.out / "bench_boundary.json").write_text(json.dumps({"machine": info, "rows": rows,
                                                              "problems": problems}, indent=1))
    print()
    print(_common.text_table(header, body))
    print(summary)
    for p in problems:
        print("PROBLEM", p)
    return 1 if problems else 0


if __name__ == "__main__":
    raise SystemExit(main())
