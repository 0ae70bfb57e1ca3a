"""The catalog robots on five terrains: equilibrium region against the support polygon.

Every robot of ``robots.NAMES`` (example-robot-data), in its standing configuration, is placed on
flat ground, a 20 degree slope, stairs, a V trough and a random height field (``robots.lump``:
base tilted onto the terrain, legs settled onto it), and analysed with exact Coulomb cones
(certified to ``TOL``) and 8-edge inscribed polyhedral cones (``robots.analyse``). Writes
``results/catalog.md`` (one row per robot and terrain), ``results/overview.png`` (top views of
four robots on four terrains) and the untracked ``results/timings.md`` next to this file (or into
``--out DIR``), and prints the table.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from tqdm import tqdm

import robots
from robots.plot import top_view

# reruns of unchanged code write the same bytes: no matplotlib version or date in the figures,
# a fixed SVG id salt, and no timings in the tracked results (those go to the untracked timings.md)
plt.rcParams["svg.hashsalt"] = "stancelab"
SAVE = {"metadata": {"Software": None}}

HERE = Path(__file__).resolve().parent
MU = 0.6
TOL = 1e-6  # m: the exact sections' certified Hausdorff bound
EDGES = 8
TERRAINS = ("flat", "slope:20", "stairs:0.05:0.3", "trough:15", "random:1:0.02")
FIGURE_ROBOTS = ("anymal", "go2", "talos", "g1")
FIGURE_TERRAINS = ("flat", "slope:20", "stairs:0.05:0.3", "trough:15")


def study(names, terrains):
    rows, reports = [], {}
    for name in tqdm(names, desc="robots", disable=not sys.stderr.isatty()):
        for spec in terrains:
            t0 = time.perf_counter()
            body = robots.lump(name, terrain=spec, mu=MU)
            t_lump = time.perf_counter() - t0
            exact = robots.analyse(body, friction="exact", tol=TOL)
            poly = robots.analyse(body, friction="polyhedral", edges=EDGES)
            reports[name, spec] = exact
            rows.append({
                "robot": name, "terrain": body.terrain.spec, "contacts": len(body.stance),
                "max_gap": float(np.max(np.abs(body.gaps))), "status": exact.status,
                "inside": exact.inside, "margin": exact.margin, "area": exact.area,
                "support_area": exact.support_area, "ratio": exact.area_ratio,
                "poly_ratio": poly.area_ratio, "bound": exact.region.hausdorff_bound,
                "lump_s": t_lump, "exact_s": exact.seconds, "poly_s": poly.seconds,
            })
    return rows, reports


def fmt(x, spec=".4f"):
    if x is None:
        return "n/a"
    if isinstance(x, bool):
        return "yes" if x else "NO"
    return "inf" if not np.isfinite(x) else format(x, spec)


def table(rows) -> str:
    head = ("robot", "terrain", "k", "max gap (m)", "region", "CoM inside", "margin (m)", "region / support "
            "polygon (exact)", f"({EDGES}-edge)", "bound (m)")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        lines.append("| " + " | ".join([
            r["robot"], r["terrain"], str(r["contacts"]), f"{r['max_gap']:.1e}", r["status"],
            fmt(r["inside"]), fmt(r["margin"]), fmt(r["ratio"]), fmt(r["poly_ratio"]),
            f"{r['bound']:.1e}"]) + " |")
    return "\n".join(lines)


def timing_table(rows) -> str:
    """The run's timings (a first exact call in the process includes numba's compilation): kept out
    of the tracked catalog.md so that a rerun leaves it byte for byte unchanged."""
    lines = ["| robot | terrain | lump (s) | exact (ms) | polyhedral (ms) |", "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['robot']} | {r['terrain']} | {r['lump_s']:.2f} | {r['exact_s'] * 1e3:.1f} | "
                     f"{r['poly_s'] * 1e3:.1f} |")
    return "\n".join(lines)


def figure(reports, path: Path) -> None:
    fig, axes = plt.subplots(len(FIGURE_ROBOTS), len(FIGURE_TERRAINS), figsize=(4 * len(FIGURE_TERRAINS),
                             3.6 * len(FIGURE_ROBOTS)), squeeze=False)
    for i, name in enumerate(FIGURE_ROBOTS):
        for j, spec in enumerate(FIGURE_TERRAINS):
            rep = reports[name, spec]
            b = rep.body
            ax = axes[i, j]
            top_view(b.stance, b.com, rep.region, rep.support_polygon, ax=ax, cone_height=0.08,
                     title=f"{name} on {spec}: region/support {fmt(rep.area_ratio, '.3f')}")
            if ax.get_legend() is not None:  # one legend for the grid, below it (top_view puts
                ax.get_legend().remove()      # its own beside the axes, over the next column here)
            ax.title.set_fontsize(9)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.savefig(path, dpi=110, **SAVE)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=HERE / "results")
    ap.add_argument("--quick", action="store_true", help="the figure's robots and terrains only")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    names = FIGURE_ROBOTS if args.quick else robots.NAMES
    terrains = FIGURE_TERRAINS if args.quick else TERRAINS
    rows, reports = study(names, terrains)
    md = table(rows)
    (args.out / "catalog.md").write_text(
        f"# Catalog robots on five terrains (mu = {MU}, exact cones to {TOL:g} m, {EDGES}-edge inscribed)\n\n"
        "Written by `papers/robots/run.py`. Timings are in the untracked `timings.md` beside it (they "
        "change from run to run; see `benchmarks/` for measured ones).\n\n" + md + "\n")
    (args.out / "timings.md").write_text("# Timings of the last run of papers/robots/run.py\n\n"
                                         + timing_table(rows) + "\n")
    figure(reports, args.out / "overview.png")
    print(md)
    print(f"wrote {args.out / 'catalog.md'}, {args.out / 'overview.png'} and {args.out / 'timings.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
