"""Silhouettes of the exact cross-section: degrees, eliminations and what each contact mode draws.

With ``stance3d.silhouette.derive`` (sympy, rational data) this script computes, for a 3-contact
and a 4-contact stance, the Bezout numbers of every contact mode's constraint and silhouette
systems from the derived polynomials (the paper's 8 and 24 for three sliding contacts), the
exact eliminations sympy finishes (the straight edges' lines), and draws a 3-contact exact
section (certified SOCP bounds) with its support points coloured by contact mode and the lines
of its broken-contact edges. Writes ``results/degrees.md`` and ``results/modes.png`` next to this
file (or into ``--out DIR``) and prints the tables.
"""

from __future__ import annotations

import argparse
import itertools
import time
from collections import Counter
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import sympy as sp

import stance3d as s3
from stance2d import plot as sp2
from stance3d import silhouette as sil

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
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return Counter(labels)


def markdown(tables) -> str:
    out = []
    for k, rows, t_derive in tables:
        out.append(f"## {k} contacts (derive: {t_derive:.2f} s)\n")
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
    print(f"wrote {args.out / 'degrees.md'} and {args.out / 'modes.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
