"""Scaling of the three planar feasible-strip methods with the number of contacts k.

Times, in one process and one run, on seeded random uneven-terrain stances under nominal gravity:

- ``stance2d.line_sweep``      the appendix's line sweep (practically O(k));
- ``stance2d.feasible_strip``  Theorem 1, two LPs solved with scipy's HiGHS;
- ``stance2d.hull_strip``      Prop. 2.1, the O(k^2) pairwise hull, vectorised.

Each stance is built once per k (``Stance.from_arrays``, not timed); only the method calls are
timed with ``time.perf_counter``: at least 3 repeats, more until ~0.3 s per cell, median kept.
The three answers are checked against each other (reference: the LP) and the growth exponent of
each method is the least-squares slope of log(time) against log(k) over k >= 64.

    .venv/bin/python benchmarks/bench_2d.py            # full grid, k = 2 ... 10^4
    .venv/bin/python benchmarks/bench_2d.py --quick    # smoke run, k = 2 ... 256

Writes ``bench_2d.json``, ``bench_2d.md`` and ``bench_2d.png`` into ``--out``
(default ``benchmarks/results``).
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
if str(ROOT) not in sys.path:  # run from a checkout without installing
    sys.path.insert(0, str(ROOT))

import _common  # noqa: E402  (benchmarks/ is sys.path[0] when a script runs)
import scipy  # noqa: E402

import stance2d  # noqa: E402

FULL_GRID = (2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096, 10000)
QUICK_GRID = (2, 4, 8, 16, 32, 64, 128, 256)
METHODS = {  # name -> (function, label)
    "sweep": (stance2d.line_sweep, "line_sweep (appendix)"),
    "lp": (stance2d.feasible_strip, "feasible_strip (Thm 1, 2 LPs, HiGHS)"),
    "hull": (stance2d.hull_strip, "hull_strip (Prop 2.1, O(k^2))"),
}
FIT_MIN_K = 64
MIN_REPEATS = 3
BUDGET_S = 0.3  # total timed seconds per cell, once MIN_REPEATS are done
MAX_REPEATS = 10_000
SKIP_ABOVE_S = 20.0  # skip an O(k^2) cell whose single run the fit predicts above this
AGREE_TOL = 1e-9  # metres

# terrain / stance parameters
SPAN_M = 4.0  # contacts spread along x over [0, SPAN_M]
MAX_TILT_DEG = 60.0  # inward normals tilted at most this much from vertical ...
MAX_EDGE_DEG = 85.0  # ... and every cone edge stays this far inside the upper half-plane
MU_RANGE = (0.3, 0.8)


# --------------------------------------------------------------------------------------------
# stances


def terrain_stance(k: int, seed: int, attempt: int = 0):
    """A reproducible random stance of ``k`` contacts on smooth uneven terrain.

    Terrain ``h(x)`` is a sum of six random sinusoids (wavelengths 0.3 m to 3 m); the contacts are
    uniform in ``x`` on ``[0, SPAN_M]``; each inward normal is the terrain normal plus up to
    +-15 deg of noise, its tilt from vertical clipped to ``min(60 deg, 85 deg - atan(mu))`` so that
    every cone edge points strictly upward (the sweep's precondition); ``mu`` is uniform on
    ``MU_RANGE``. Returns ``(positions, normals, mu)``.
    """
    rng = np.random.default_rng([seed, k, attempt])
    n_waves = 6
    wavelength = rng.uniform(0.3, 3.0, n_waves)
    amp = rng.uniform(0.02, 0.12, n_waves) * wavelength / 1.5
    phase = rng.uniform(0, 2 * np.pi, n_waves)
    omega = 2 * np.pi / wavelength
    x = np.sort(rng.uniform(0.0, SPAN_M, k))
    arg = omega[None, :] * x[:, None] + phase[None, :]
    h = (amp * np.sin(arg)).sum(axis=1)
    slope = (amp * omega * np.cos(arg)).sum(axis=1)
    mu = rng.uniform(*MU_RANGE, k)
    tilt = np.arctan(slope) + np.radians(rng.uniform(-15.0, 15.0, k))
    limit = np.minimum(np.radians(MAX_TILT_DEG), np.radians(MAX_EDGE_DEG) - np.arctan(mu))
    tilt = np.clip(tilt, -limit, limit)
    # terrain normal of slope s is (-s, 1)/norm: tilt > 0 leans the normal to -x
    normals = np.stack([-np.sin(tilt), np.cos(tilt)], axis=1)
    positions = np.stack([x, h], axis=1)
    assert np.all(np.abs(tilt) + np.arctan(mu) <= np.radians(MAX_EDGE_DEG) + 1e-12)
    return positions, normals, mu


def make_case(k: int, seed: int, max_attempts: int = 100):
    """The first seeded stance of ``k`` contacts whose strip is non-empty and bounded (a random
    2-contact stance with both normals leaning the same way cannot hold the body)."""
    for attempt in range(max_attempts):
        pos, nor, mu = terrain_stance(k, seed, attempt)
        stance = stance2d.Stance.from_arrays(pos, nor, mu)
        ref = stance2d.feasible_strip(stance)
        if ref.is_bounded:
            return stance, attempt
    raise RuntimeError(f"no feasible {k}-contact stance in {max_attempts} attempts")


# --------------------------------------------------------------------------------------------
# timing


def time_call(fn, stance):
    """Median wall time (s) of ``fn(stance)`` (see ``_common.time_call``)."""
    return _common.time_call(lambda: fn(stance), MIN_REPEATS, MAX_REPEATS, BUDGET_S)


def fit_exponent(ks, ts, min_k=FIT_MIN_K):
    """Least-squares ``log t = a log k + b`` over ``k >= min_k``; ``(a, b, n_points)`` or None."""
    pts = [(k, t) for k, t in zip(ks, ts, strict=True) if t is not None and k >= min_k]
    if len(pts) < 2:
        return None
    lk, lt = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    a, b = np.polyfit(lk, lt, 1)
    return float(a), float(b), len(pts)


def estimate_time(ks, ts, k):
    """Single-run time at ``k`` predicted from the timed cells: the growth exponent fitted over
    k >= 64 (or over the last two cells when there are fewer), anchored at the largest timed cell
    so that the constant factor is the one measured nearest to ``k``."""
    fit = fit_exponent(ks, ts)
    if fit is None:
        fit = fit_exponent(ks[-2:], ts[-2:], min_k=0)
    if fit is None:
        return None
    a = fit[0]
    return float(ts[-1] * (k / ks[-1]) ** a)


# --------------------------------------------------------------------------------------------
# output


def machine_info():
    return _common.machine_info(ROOT, {"numpy": np.__version__, "scipy": scipy.__version__})


def fmt_ms(cell):
    if cell["time_s"] is None:
        return f"skipped (O(k^2), est. {cell['estimate_s']:.0f} s)"
    return f"{cell['time_s'] * 1e3:.3f}"


def fmt_ratio(num, den):
    if num["time_s"] is None or den["time_s"] is None:
        return "-"
    return f"{num['time_s'] / den['time_s']:.1f}"


def table_rows(rows):
    header = ["k", "sweep ms", "LP ms", "hull ms", "LP/sweep", "hull/sweep", "sweep iters"]
    body = []
    for r in rows:
        c = r["cells"]
        body.append([str(r["k"]), fmt_ms(c["sweep"]), fmt_ms(c["lp"]), fmt_ms(c["hull"]),
                     fmt_ratio(c["lp"], c["sweep"]), fmt_ratio(c["hull"], c["sweep"]),
                     str(r["sweep_iterations"])])
    return header, body


text_table, markdown_table = _common.text_table, _common.markdown_table


def exponent_lines(fits):
    out = []
    for name, (_, label) in METHODS.items():
        f = fits[name]
        if f is None:
            out.append(f"{name:>5}: n/a (fewer than 2 timed sizes with k >= {FIT_MIN_K})  {label}")
        else:
            out.append(f"{name:>5}: time ~ k^{f['exponent']:.2f}  "
                       f"(fit over {f['points']} sizes, k >= {FIT_MIN_K})  {label}")
    return out


def write_markdown(path, report, header, body):
    m = report["machine"]
    agree = report["agreement"]
    lines = [
        "# bench_2d: feasible strip, line sweep vs two LPs vs pairwise hull",
        "",
        f"Command: `{report['command']}`  ",
        f"Date: {report['date']}  ",
        f"Machine: {m['cpu_model']}, {m['cpu_count']} CPUs; Python {m['python']}, numpy {m['numpy']}, "
        f"scipy {m['scipy']}; OPENBLAS_CORETYPE={m['OPENBLAS_CORETYPE']}; "
        f"stancelab {m['stancelab_commit']}; load average at start "
        f"{', '.join(f'{x:.2f}' for x in m['loadavg_start'] or [])}",
        "",
        "Median wall time of one call (ms) under nominal gravity, on seeded random uneven-terrain "
        "stances; stance construction not timed.",
        "",
        markdown_table(header, body),
        "",
        f"Growth exponents (least-squares slope of log time vs log k, k >= {FIT_MIN_K}):",
        "",
    ]
    lines += [f"- `{x.strip()}`" for x in exponent_lines(report["fits"])]
    lines += [
        "",
        f"Agreement with the LP (max over all k of |lo - lo_lp|, |hi - hi_lp|, metres): "
        f"sweep {agree['sweep']['max_abs_diff']:.2e}, hull {agree['hull']['max_abs_diff']:.2e}; "
        f"tolerance {AGREE_TOL:g}: "
        + ("all within." if not agree["flagged"] else f"FLAGGED {agree['flagged']}."),
        "",
    ]
    path.write_text("\n".join(lines))


def plot(path, report):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    colors = {"sweep": "tab:blue", "lp": "tab:orange", "hull": "tab:green"}
    for name, (_, label) in METHODS.items():
        ks = [r["k"] for r in report["rows"] if r["cells"][name]["time_s"] is not None]
        ts = [r["cells"][name]["time_s"] for r in report["rows"] if r["cells"][name]["time_s"] is not None]
        ax.loglog(ks, np.array(ts) * 1e3, "o", color=colors[name], label=label)
        skipped = [(r["k"], r["cells"][name]["estimate_s"]) for r in report["rows"]
                   if r["cells"][name]["time_s"] is None]
        if skipped:
            ax.loglog([s[0] for s in skipped], [s[1] * 1e3 for s in skipped], "o", mfc="none",
                      color=colors[name], label=f"{name}: skipped, fitted estimate")
        f = report["fits"][name]
        if f is not None:
            kk = np.geomspace(FIT_MIN_K, max(r["k"] for r in report["rows"]), 50)
            ax.loglog(kk, np.exp(f["intercept"]) * kk ** f["exponent"] * 1e3, "--", color=colors[name],
                      label=f"fit k>={FIT_MIN_K}: slope {f['exponent']:.2f}")
    ax.set_xlabel("contacts k")
    ax.set_ylabel("median time per call (ms)")
    ax.set_title("Feasible strip under gravity: time vs number of contacts")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


# --------------------------------------------------------------------------------------------
# main


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--max-k", type=int, default=10000, help="largest k in the grid (default 10000)")
    ap.add_argument("--quick", action="store_true", help=f"small grid {QUICK_GRID} for a smoke run")
    ap.add_argument("--out", type=Path, default=HERE / "results", help="output directory")
    ap.add_argument("--seed", type=int, default=20240601, help="stance seed (default %(default)s)")
    args = ap.parse_args(argv)

    grid = [k for k in (QUICK_GRID if args.quick else FULL_GRID) if k <= args.max_k]
    if not args.quick and args.max_k > FULL_GRID[-1]:
        grid += [int(k) for k in np.geomspace(2 * FULL_GRID[-1], args.max_k,
                                              max(1, round(np.log2(args.max_k / FULL_GRID[-1]))))]
    if not grid:
        ap.error("--max-k must be at least 2")
    command = " ".join([".venv/bin/python", "benchmarks/bench_2d.py", *(argv if argv is not None
                                                                        else sys.argv[1:])])
    info = machine_info()
    print("bench_2d: time of one feasible-strip computation under nominal gravity vs contacts k")
    for name, (_, label) in METHODS.items():
        print(f"  {name:>5} = stance2d.{label}")
    print(f"  stances: seeded (seed {args.seed}) random uneven terrain, x in [0, {SPAN_M}] m, normal tilt "
          f"<= {MAX_TILT_DEG:.0f} deg, mu in {list(MU_RANGE)}, every cone edge <= {MAX_EDGE_DEG:.0f} deg "
          "from vertical")
    print(f"  timing: perf_counter, median of >= {MIN_REPEATS} calls (more until {BUDGET_S} s per cell), "
          "stance built once and not timed; hull cells whose fitted single-run estimate exceeds "
          f"{SKIP_ABOVE_S:.0f} s are skipped")
    print(f"  agreement: max |lo - lo_lp|, |hi - hi_lp| (m), flagged above {AGREE_TOL:g}")
    print(f"  Python {info['python']}, numpy {info['numpy']}, scipy {info['scipy']}, "
          f"{info['cpu_count']} CPUs ({info['cpu_model']}), OPENBLAS_CORETYPE={info['OPENBLAS_CORETYPE']}")
    if info["loadavg_start"] is not None:
        print(f"  load average at start: {', '.join(f'{x:.2f}' for x in info['loadavg_start'])} "
              "(other processes on the machine inflate and scatter the times)")
    print(f"  grid: {grid}")
    print(flush=True)

    # warm-up: imports, HiGHS start-up and numpy code paths before the first timed cell
    warm, _ = make_case(8, args.seed + 1)
    for fn, _ in METHODS.values():
        fn(warm)

    rows = []
    agree = {"sweep": {"max_abs_diff": 0.0, "worst_k": None},
             "hull": {"max_abs_diff": 0.0, "worst_k": None}, "flagged": []}
    t_start = time.perf_counter()
    for k in grid:
        stance, attempt = make_case(k, args.seed)
        cells, results = {}, {}
        for name, (fn, _) in METHODS.items():
            est = None
            if name == "hull":
                prev = [(r["k"], r["cells"]["hull"]["time_s"]) for r in rows
                        if r["cells"]["hull"]["time_s"] is not None]
                if len(prev) >= 2:
                    est = estimate_time([p[0] for p in prev], [p[1] for p in prev], k)
                if est is not None and est > SKIP_ABOVE_S:
                    cells[name] = {"time_s": None, "repeats": 0, "estimate_s": est}
                    continue
            t, n, res = time_call(fn, stance)
            cells[name] = {"time_s": t, "repeats": n, "estimate_s": est}
            results[name] = res
        ref = results["lp"]
        diffs = {}
        for name in ("sweep", "hull"):
            if name not in results:
                diffs[name] = None
                continue
            r = results[name]
            if r.is_empty != ref.is_empty:
                d = float("inf")
            else:
                d = max(abs(r.lo - ref.lo), abs(r.hi - ref.hi))
            diffs[name] = d
            if agree[name]["worst_k"] is None or d > agree[name]["max_abs_diff"]:
                agree[name]["max_abs_diff"], agree[name]["worst_k"] = d, k
            if d > AGREE_TOL:
                agree["flagged"].append({"k": k, "method": name, "abs_diff": d})
        row = {"k": k, "stance_attempt": attempt, "cells": cells,
               "sweep_iterations": results["sweep"].iterations,
               "sweep_iterations_per_edge": results["sweep"].extra.get("iterations"),
               "lp_iterations": ref.iterations, "lo": ref.lo, "hi": ref.hi,
               "edge_contacts_lp": [list(e) for e in ref.edge_contacts], "abs_diff_vs_lp": diffs}
        rows.append(row)
        note = "" if all(d is None or d <= AGREE_TOL for d in diffs.values()) else "  <-- DISAGREES"
        print(f"k={k:>6}: sweep {fmt_ms(cells['sweep'])} ms, LP {fmt_ms(cells['lp'])} ms, "
              f"hull {fmt_ms(cells['hull'])}{'' if cells['hull']['time_s'] is None else ' ms'}"
              f"  [strip x in [{ref.lo:.4f}, {ref.hi:.4f}], sweep iters {results['sweep'].iterations}, "
              f"max diff vs LP: sweep {diffs['sweep']:.1e}"
              + (f", hull {diffs['hull']:.1e}" if diffs["hull"] is not None else "") + f"]{note}",
              flush=True)
    elapsed = time.perf_counter() - t_start

    ks = [r["k"] for r in rows]
    fits = {}
    for name in METHODS:
        f = fit_exponent(ks, [r["cells"][name]["time_s"] for r in rows])
        fits[name] = None if f is None else {"exponent": f[0], "intercept": f[1], "points": f[2]}

    header, body = table_rows(rows)
    print()
    print(text_table(header, body))
    print()
    print(f"growth exponents (least-squares slope of log time vs log k over k >= {FIT_MIN_K}):")
    for line in exponent_lines(fits):
        print("  " + line)
    print()
    print(f"agreement with the LP, worst over all k (m): sweep {agree['sweep']['max_abs_diff']:.2e} "
          f"(k={agree['sweep']['worst_k']}), hull {agree['hull']['max_abs_diff']:.2e} "
          f"(k={agree['hull']['worst_k']}); "
          + ("all within " + f"{AGREE_TOL:g}" if not agree["flagged"]
             else f"FLAGGED above {AGREE_TOL:g}: {agree['flagged']}"))
    if any(r["cells"]["hull"]["time_s"] is None for r in rows):
        print(f"note: hull cells marked 'skipped' were not run; their single-run time estimated from the "
              f"fitted curve exceeds {SKIP_ABOVE_S:.0f} s")
    print(f"total benchmark time {elapsed:.1f} s")

    report = {
        "benchmark": "bench_2d",
        "description": "median wall time of one feasible-strip computation under nominal gravity vs "
                       "number of contacts k, for the line sweep, the two LPs and the pairwise hull",
        "command": command,
        "date": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
        "machine": info,
        "settings": {"grid": grid, "seed": args.seed, "span_m": SPAN_M, "max_tilt_deg": MAX_TILT_DEG,
                     "max_edge_deg": MAX_EDGE_DEG, "mu_range": list(MU_RANGE),
                     "min_repeats": MIN_REPEATS, "budget_s": BUDGET_S, "skip_above_s": SKIP_ABOVE_S,
                     "fit_min_k": FIT_MIN_K, "agree_tol_m": AGREE_TOL, "quick": args.quick},
        "methods": {name: f"stance2d.{fn.__name__}" for name, (fn, _) in METHODS.items()},
        "rows": rows,
        "fits": fits,
        "agreement": agree,
        "elapsed_s": elapsed,
        "loadavg_end": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "bench_2d.json").write_text(json.dumps(report, indent=2, allow_nan=True) + "\n")
    write_markdown(args.out / "bench_2d.md", report, header, body)
    plot(args.out / "bench_2d.png", report)
    print(f"wrote {args.out / 'bench_2d.json'}, {args.out / 'bench_2d.md'}, {args.out / 'bench_2d.png'}")
    return 1 if agree["flagged"] else 0


if __name__ == "__main__":
    sys.exit(main())
