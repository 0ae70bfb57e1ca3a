"""Silhouettes of the exact cross-section: degrees, eliminations, what each contact mode draws,
and the traced exact boundary.

With ``stance3d.silhouette.derive`` (sympy, rational data) this script computes, for a 3-contact
and a 4-contact stance, the Bezout numbers of every contact mode's constraint and silhouette
systems from the derived polynomials (the paper's 8 and 24 for three sliding contacts), the
exact eliminations sympy finishes (the straight edges' lines), and draws a 3-contact exact
section (certified SOCP bounds) with its support points coloured by contact mode and the lines
of its broken-contact edges. It then traces ``stance3d.exact_boundary`` on bowl and random
stances and tabulates the pieces found (curved arcs, contact-line edges, ruled pieces), their
silhouette residuals, closure and agreement with the certified SOCP bounds. Writes
``results/degrees.md``, ``results/modes.png``, ``results/boundaries.md`` and
``results/boundaries.png`` next to this file (or into ``--out DIR``) and prints the tables.
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time
from collections import Counter
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import sympy as sp
from tqdm import tqdm

import stance3d as s3
from stance2d import plot as sp2
from stance3d import silhouette as sil

# reruns of unchanged code write the same bytes: no matplotlib version or date in the figures,
# a fixed SVG id salt, and no timings in the tracked results (those go to the untracked timings.md)
plt.rcParams["svg.hashsalt"] = "stancelab"
SAVE = {"metadata": {"Software": None}}

HERE = Path(__file__).resolve().parent
TOL = 1e-8  # m: the exact section drawn
COLOURS = {"curved, 3 sliding": "tab:red", "curved, 2 sliding": "tab:orange",
           "corner (1 broken, 2 sliding)": "tab:purple", "straight edge (1 broken)": "tab:blue",
           "vertex (2 broken)": "black", "other": "tab:gray"}


def bowl(seed: int, k: int = 3, mu: float = 0.5) -> s3.Stance:
    """k contacts on uneven ground around the origin, normals tilted 20-50 degrees inward."""
    rng = np.random.default_rng(seed)
    ang = 2 * np.pi * np.arange(k) / k + rng.normal(scale=0.3, size=k)
    P = np.column_stack([np.cos(ang), np.sin(ang), rng.uniform(-0.2, 0.4, k)])
    tilt = np.radians(rng.uniform(20, 50, k))
    inward = -P[:, :2] / np.linalg.norm(P[:, :2], axis=1)[:, None]
    N = np.column_stack([np.sin(tilt)[:, None] * inward, np.cos(tilt)])
    return s3.Stance.from_arrays(P, N, mu)


def degree_table(stance: s3.Stance) -> tuple[list[dict], float]:
    t0 = time.perf_counter()
    S = sil.derive(stance)
    t_derive = time.perf_counter() - t0
    rows, seen = [], set()
    for mode in itertools.product((sil.SLIDING, sil.STICKING, sil.BROKEN), repeat=S.k):
        key = S.mode_key(mode)
        if key in seen or key[0] + key[1] == 0 or key[0] + key[2] == 0:  # all broken / all sticking
            continue
        seen.add(key)
        t0 = time.perf_counter()
        deg = S.degrees(mode)
        implicit = None
        if key[0] <= 1 and S.k == 3:  # what sympy eliminates quickly (the curved arcs do not finish)
            poly = S.implicit(mode)
            if poly is not None:
                factors = sp.factor_list(poly)[1]
                implicit = " · ".join(f"(degree {sp.Poly(f, S.x, S.y).total_degree()})^{m}"
                                      for f, m in factors)
        rows.append({"mode": key, "equations": deg["equations"], "constraint": deg["constraint"],
                     "silhouette": deg["silhouette"], "implicit": implicit,
                     "meaning": sil.MEANINGS.get(key, ""), "seconds": time.perf_counter() - t0})
    return rows, t_derive


def label(mode) -> str:
    m = list(mode)
    s, b = m.count(sil.SLIDING), m.count(sil.BROKEN)
    if b == 0 and s == 3:
        return "curved, 3 sliding"
    if b == 0 and s == 2:
        return "curved, 2 sliding"
    if b == 1 and s == 2:
        return "corner (1 broken, 2 sliding)"
    if b == 1:
        return "straight edge (1 broken)"
    if b == 2:
        return "vertex (2 broken)"
    return "other"


def figure(stance: s3.Stance, path: Path) -> Counter:
    sec = s3.cross_section(stance, friction="exact", tol=TOL)
    S = sil.derive(stance)
    ok = np.isfinite(sec.points[:, 0])
    P, M = sec.points[ok], sec.modes[ok]
    labels = [label(m) for m in M]
    fig, ax = plt.subplots(figsize=(9.5, 6.5))
    sp2.draw_polygon(ax, sec.outer, facecolor="0.92", edgecolor="0.6", lw=0.8,
                     label="exact section (certified)")
    sp2.draw_polygon(ax, s3.support_polygon(stance), facecolor="none", edgecolor="k", ls="--", lw=0.8,
                     label="support polygon")
    for name, colour in COLOURS.items():
        sel = np.array([lab == name for lab in labels])
        if sel.any():
            ax.plot(*P[sel].T, ".", ms=3 if name.startswith("curved") else 7, color=colour, label=name)
    xy = stance.positions[:, :2]
    for b in range(3):  # the straight edges' lines, from the eliminated broken-contact mode
        mode = tuple(sil.BROKEN if i == b else sil.STICKING for i in range(3))
        line = sp.Poly(S.implicit(mode), S.x, S.y)
        a_, b_, c_ = (float(line.coeff_monomial(m)) for m in (S.x, S.y, 1))
        t = np.linspace(-1.5, 1.5, 2)
        if abs(b_) > abs(a_):
            ax.plot(t, -(a_ * t + c_) / b_, ":", color="tab:blue", lw=0.8)
        else:
            ax.plot(-(b_ * t + c_) / a_, t, ":", color="tab:blue", lw=0.8)
    ax.plot(*xy.T, "k^", ms=8, label="contacts")
    for i, p in enumerate(xy):
        ax.annotate(f"{i}", p, textcoords="offset points", xytext=(6, 6))
    lo, hi = np.vstack([xy, P]).min(0) - 0.2, np.vstack([xy, P]).max(0) + 0.2
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Exact section of a 3-contact bowl stance: support points by contact mode\n"
                 "(dotted: the lines eliminated from the broken-contact silhouettes)", fontsize=9)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    fig.tight_layout()
    fig.savefig(path, dpi=130, **SAVE)
    plt.close(fig)
    return Counter(labels)


def random_stance(seed: int) -> s3.Stance:
    """Three contacts on a 2 m patch, heights within 0.3 m, normals tilted in any azimuth."""
    rng = np.random.default_rng(1000 + seed)
    P = np.column_stack([rng.uniform(-1, 1, (3, 2)), rng.uniform(-0.3, 0.3, 3)])
    N = rng.normal(size=(3, 3))
    N[:, 2] = np.abs(N[:, 2]) + 1.0
    N /= np.linalg.norm(N, axis=1)[:, None]
    return s3.Stance.from_arrays(P, N, rng.uniform(0.2, 1.0, 3))


def piece_kind(a) -> str:
    if a.kind == "curved":
        return "curved, 3 sliding" if a.mode.count(sil.SLIDING) == 3 else "curved, 2 sliding"
    return "contact-line edge" if sil.BROKEN in a.mode else "ruled piece"


PIECE_COLOURS = {"curved, 3 sliding": "tab:red", "curved, 2 sliding": "tab:orange",
                 "contact-line edge": "tab:blue", "ruled piece": "tab:green"}


def agreement(B, samples: int) -> dict:
    """A traced boundary against its SOCP section: the largest silhouette residual, the largest
    gap between consecutive pieces, and the smallest margins of the traced support value above
    the certified inner point and below the certified half-plane over ``samples`` of the SOCP's
    directions (both must be >= 0)."""
    sec = B.section
    ok = np.flatnonzero(np.isfinite(sec.points[:, 0]) & np.isfinite(sec.values))
    above_inner = below_outer = np.inf
    for j in ok[:: max(1, len(ok) // samples)]:
        d = sec.directions[j]
        h = float(d @ B.support_point(np.arctan2(d[1], d[0])))
        above_inner = min(above_inner, h - float(d @ sec.points[j]))
        below_outer = min(below_outer, float(sec.values[j]) - h)
    gap = max(np.linalg.norm(b.start - a.end) for a, b in zip(B.arcs, B.arcs[1:] + B.arcs[:1], strict=True))
    return {"residual": max(a.residual for a in B.arcs), "gap": float(gap), "above_inner": above_inner,
            "below_outer": below_outer}


def trace(name: str, stance: s3.Stance) -> dict:
    t0 = time.perf_counter()
    B = s3.exact_boundary(stance, tol=TOL)
    seconds = time.perf_counter() - t0
    sec = B.section
    row = {"name": name, "status": sec.status, "seconds": seconds, "boundary": B}
    if not B.arcs:
        if sec.status == "polygon":
            row["status"] = "a point to the SOCP's tol"
        return row
    kinds = Counter(piece_kind(a) for a in B.arcs)
    ruled = [a.length for a in B.arcs if piece_kind(a) == "ruled piece"]
    row.update(arcs=len(B.arcs), kinds=kinds, ruled=max(ruled, default=0.0), hausdorff=sec.hausdorff_bound,
               **agreement(B, 200))
    return row


def boundary_figure(rows: list[dict], path: Path) -> None:
    fig, axes = plt.subplots(2, 2, figsize=(11, 9.5))
    for ax, row in zip(axes.flat, rows, strict=False):
        B = row["boundary"]
        st = B.system.stance
        sp2.draw_polygon(ax, B.section.outer, facecolor="0.93", edgecolor="none",
                         label="SOCP section (outer)")
        sp2.draw_polygon(ax, s3.support_polygon(st), facecolor="none", edgecolor="k", ls="--", lw=0.8,
                         label="support polygon")
        drawn = set()
        for a in B.arcs:
            k = piece_kind(a)
            ax.plot(*a.points.T, "-", color=PIECE_COLOURS[k], lw=2.2, label=None if k in drawn else k)
            drawn.add(k)
        ax.plot(*B.corners.T, "o", ms=4, mfc="white", mec="k", label="mode changes")
        xy = st.positions[:, :2]
        ax.plot(*xy.T, "k^", ms=8, label="contacts")
        for i, p in enumerate(xy):
            ax.annotate(f"{i}", p, textcoords="offset points", xytext=(6, 6))
        ax.set_aspect("equal")
        ax.set_title(f"{row['name']}: {row['arcs']} pieces, residual {row['residual']:.0e}, "
                     f"closed to {row['gap']:.0e} m", fontsize=8)
        ax.set_xlabel("x (m)", fontsize=8)
        ax.set_ylabel("y (m)", fontsize=8)
        ax.legend(fontsize=6, loc="best")
    fig.suptitle("stance3d.exact_boundary: the exact section's boundary, piece by piece", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=130, **SAVE)
    plt.close(fig)


def boundary_markdown(rows: list[dict]) -> str:
    out = ["| stance | section | pieces | curved (3 / 2 sliding) | edges | ruled (longest, m) | "
           "max residual | closure (m) | traced − SOCP inner (min, m) | SOCP outer − traced (min, m) | "
           "SOCP bound (m) |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "arcs" not in r:
            out.append(f"| {r['name']} | {r['status']} | — | | | | | | | | |")
            continue
        k = r["kinds"]
        out.append(f"| {r['name']} | {r['status']} | {r['arcs']} | {k['curved, 3 sliding']} / "
                   f"{k['curved, 2 sliding']} | {k['contact-line edge']} | {k['ruled piece']} "
                   f"({r['ruled']:.3g}) | {r['residual']:.1e} | {r['gap']:.1e} | {r['above_inner']:.1e} | "
                   f"{r['below_outer']:.1e} | {r['hausdorff']:.1e} |")
    return "\n".join(out)


def markdown(tables) -> str:
    out = []
    for k, rows, _ in tables:
        out.append(f"## {k} contacts\n")
        out.append("| sliding, sticking, broken | equation degrees | constraint Bezout | silhouette Bezout "
                   "| eliminated (x, y) polynomial | meaning |")
        out.append("|---|---|---|---|---|---|")
        for r in rows:
            sil_deg = r["silhouette"] if r["mode"][2] == 0 else "— (broken: degenerate count)"
            out.append(f"| {r['mode']} | {r['equations']} | {r['constraint']} | {sil_deg} | "
                       f"{r['implicit'] or 'not attempted'} | {r['meaning']} |")
        out.append("")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=HERE / "results")
    ap.add_argument("--bowls", type=int, default=30, help="bowl stances to trace (seeds 0..N-1)")
    ap.add_argument("--random", type=int, default=30, help="random stances to trace")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    tables = []
    for k in (3, 4):
        rows, t = degree_table(bowl(1, k))
        tables.append((k, rows, t))
    counts = figure(bowl(1), args.out / "modes.png")
    text = ("# Silhouette degrees by contact mode\n\nWritten by `papers/silhouettes/run.py` (stances: "
            "`bowl(1, k)`, mu = 0.5). Bezout numbers are read off the polynomials `derive` builds.\n\n"
            + markdown(tables) + "\n## Support points of the drawn section by mode\n\n"
            + "\n".join(f"- {name}: {n}" for name, n in counts.most_common()) + "\n")
    (args.out / "degrees.md").write_text(text)
    print(text)
    named = [(f"bowl {i}", bowl(i)) for i in range(args.bowls)]
    named += [(f"random {i}", random_stance(i)) for i in range(args.random)]
    b1 = bowl(1)
    frictionless = s3.Stance.from_arrays(b1.positions, b1.normals, [0.5, 0.0, 0.5])
    named.append(("bowl 1, contact 1 frictionless", frictionless))
    bar = tqdm(named, desc="exact boundaries", disable=not sys.stderr.isatty())
    rows = [trace(name, st) for name, st in bar]
    by_name = {r["name"]: r for r in rows}
    boundary_figure([by_name[n] for n in ("bowl 1", "bowl 3", "bowl 24", "bowl 1, contact 1 frictionless")
                     if n in by_name and "arcs" in by_name[n]], args.out / "boundaries.png")
    traced = [r for r in rows if "arcs" in r]
    total = Counter()
    for r in traced:
        total.update(r["kinds"])
    text = ("# Exact boundaries traced\n\nWritten by `papers/silhouettes/run.py`: "
            f"`stance3d.exact_boundary(stance, tol={TOL:g})` on {args.bowls} bowl stances "
            "(`bowl(seed)`, mu 0.5) "
            f"and {args.random} random ones (`random_stance(seed)`), and bowl 1 with a frictionless contact. "
            "Residual: the largest first-order distance of a traced point to its mode's silhouette "
            "equations (`silhouette_residual`); closure: the largest gap between consecutive pieces; "
            "the two SOCP columns are the smallest margins, over the SOCP's own directions, of the traced "
            "support value above the certified inner point's and below the certified half-plane's "
            "(both must be >= 0, to rounding).\n\n"
            + boundary_markdown(rows) + "\n\n"
            + f"Traced: {len(traced)} of {len(rows)} sections (the others are empty, a point, a segment or "
            "unbounded). Pieces: " + ", ".join(f"{k} {n}" for k, n in total.most_common()) + ".\n")
    (args.out / "boundaries.md").write_text(text)
    # timings change from run to run: kept out of the tracked files, in the untracked timings.md
    times = ["# Timings of the last run of papers/silhouettes/run.py\n",
             *(f"- derive, {k} contacts: {t:.2f} s" for k, _, t in tables),
             "", "| stance | seconds |", "|---|---|",
             *(f"| {r['name']} | {r['seconds']:.1f} |" for r in rows)]
    (args.out / "timings.md").write_text("\n".join(times) + "\n")
    print(text)
    print(f"wrote {args.out / 'degrees.md'}, {args.out / 'modes.png'}, {args.out / 'boundaries.md'}, "
          f"{args.out / 'boundaries.png'} and {args.out / 'timings.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
