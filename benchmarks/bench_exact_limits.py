"""Exact-cone sections with joint-torque limits: the native solver (a log-barrier term per limit
row, ``stance3d.exact.rows``) against the polyhedral bracket it replaced (inscribed and
circumscribed polyhedral sections with the same limits, edges doubling to 1024;
``solver="polyhedral"``).

For catalog robots at their reference posture (``robots.lump``, the body's weight as the
wrench, ``robots.torque_limits``) at ``tol`` 1e-6 m: the time of
``stance3d.cross_section(stance, friction="exact", tol=1e-6, wrench=..., force_limits=...)``
(``time.perf_counter``, best of ``--repeat`` calls after one warm-up that compiles the kernels),
``hausdorff_bound``, solves and active rows (native) or edges (bracket), and the difference of
the two sections' areas (each the mean of its inner and outer areas). Prints a Markdown
table. The default cases take ~1 minute; ``--full`` adds HyQ at 80 N m and ANYmal at
20 N m, whose brackets take minutes or fail (``SolverError``; reported as such).
"""

from __future__ import annotations

import argparse
import time

import _common  # noqa: F401  (compiled timings: STANCELAB_JIT=eager unless set)
import numpy as np

import stance3d
from robots import lump, torque_limits
from robots.actuation import weight
from stance2d.errors import SolverError

CASES = (("hyq", 40.0), ("hyq", None), ("anymal", 40.0), ("anymal", None), ("talos", 40.0), ("talos", None))
FULL = (("hyq", 80.0), ("anymal", 20.0))


def _timed(stance, w, lim, solver, repeat):
    stance3d.cross_section(stance, friction="exact", tol=1e-6, wrench=w, force_limits=lim, solver=solver)
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = stance3d.cross_section(stance, friction="exact", tol=1e-6, wrench=w, force_limits=lim,
                                   solver=solver)
        best = min(best, time.perf_counter() - t0)
    return best, r


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="also the slow bracket cases")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    print("| robot | limit (N m) | rows | native (s) | solves | active rows | bound (m) | bracket (s) "
          "| edges | bound (m) | area native - bracket (m²) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name, tau in CASES + (FULL if args.full else ()):
        body = lump(name)
        w = stance3d.Wrench3(force=weight(body))
        lim = torque_limits(body, tau)
        tn, rn = _timed(body.stance, w, lim, "native", args.repeat)
        try:
            tb, rb = _timed(body.stance, w, lim, "polyhedral", 1)
            bracket = (f"{tb:.3f}", rb.stats["edges"], f"{rb.hausdorff_bound:.1e}",
                       f"{rn.area - rb.area:.1e}")
        except SolverError as exc:
            bracket = ("SolverError", "", "", str(exc)[:60])
        print(f"| {name} | {'model' if tau is None else format(tau, 'g')} | {lim.G.shape[0]} | {tn:.3f} | "
              f"{rn.stats['solves']} | {rn.stats.get('active_rows', 0)} | {rn.hausdorff_bound:.1e} | "
              + " | ".join(map(str, bracket)) + " |", flush=True)


if __name__ == "__main__":
    main()
