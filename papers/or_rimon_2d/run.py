"""Reproduction of the 2D results of Or & Rimon, *Robust multiple-contact postures*.

One script (``.venv/bin/python papers/or_rimon_2d/run.py``) that recomputes, with the general
``stance2d`` machinery only, the
paper's Figs. 1, 2, 3 and 6, Example 3, section 5 and the appendix example, writes PNG figures
and ``results.md`` into ``results/`` next to this file (or ``--out DIR``) and prints a summary.

The paper gives no coordinates, so the stances below are chosen to look like its figures (see
README.md). Where the paper prints a number we compute ours and report both with the difference.
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from scipy.interpolate import CubicHermiteSpline
from scipy.optimize import brentq
from tqdm import tqdm

import stance2d as s2
from stance2d import plot as sp
from stance2d.polygon import ConvexPolygon

# reruns of unchanged code write the same bytes: no matplotlib version or date in the figures,
# a fixed SVG id salt, and no timings in the tracked results (those go to the untracked timings.md)
plt.rcParams["svg.hashsalt"] = "stancelab"
SAVE = {"metadata": {"Software": None}}

HERE = Path(__file__).resolve().parent
DPI = 120

# --- section 5: the two-legged prototype (numbers from the paper's text) -----------------------
PROTO_L = 0.237                 # m, horizontal distance between the feet
PROTO_ALPHA = np.radians(26.7)  # slope of each side of the V
PROTO_MU = 0.25
PROTO_GAMMA_PAPER = np.radians(13.8)  # the paper's "atan(0.25) = 13.8 deg"
PAPER_H0 = 0.517                # m, printed h0 = l cot(alpha - gamma)/2 = 517 mm
H_GRID = np.round(np.arange(0.02, 1.2 + 1e-9, 0.02), 10)

# --- Example 3 ----------------------------------------------------------------------------------
EX3_MU = 0.4
EX3_KAPPA = 0.3

# --- appendix ------------------------------------------------------------------------------------
APPENDIX_MU = 0.4
PAPER_NAIVE_PAIRS = 36          # "a naive computation would require inspection of 6^2 = 36 points"
PAPER_RIGHT_ITERATIONS = 1      # "after the first iteration ... the algorithm terminates"
RANDOM_K = (6, 20, 100, 1000)
RANDOM_SEEDS = 20

COLORS = {"S++": "tab:blue", "S+-": "tab:orange", "S-+": "tab:green", "S--": "tab:purple"}
POLY_LABEL = {"S++": r"$C_1\cap C_2$", "S+-": r"$C_1\cap C_2^-$", "S-+": r"$C_1^-\cap C_2$",
              "S--": r"$C_1^-\cap C_2^-$"}


# ================================================================================ bookkeeping
@dataclass
class Row:
    """One number of results.md: ours, the paper's (if it prints one) and the difference."""

    section: str
    quantity: str
    ours: object
    paper: object = None
    unit: str = ""
    note: str = ""

    def cells(self) -> list[str]:
        diff = ""
        if isinstance(self.ours, int | float) and isinstance(self.paper, int | float):
            diff = fmt(self.ours - self.paper)
        return [self.section, self.quantity, fmt(self.ours), fmt(self.paper), diff, self.unit, self.note]


@dataclass
class Report:
    rows: list[Row] = field(default_factory=list)
    figures: list[tuple[str, str]] = field(default_factory=list)

    def add(self, *args, **kw) -> None:
        self.rows.append(Row(*args, **kw))

    def figure(self, fig, out: Path, name: str, caption: str) -> None:
        fig.savefig(out / name, dpi=DPI, bbox_inches="tight", **SAVE)
        plt.close(fig)
        self.figures.append((name, caption))


def fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool | np.bool_):
        return "yes" if v else "no"
    if isinstance(v, int | np.integer):
        return str(int(v))
    if isinstance(v, float | np.floating):
        v = float(v)
        if v == 0:
            return "0"
        if not np.isfinite(v):
            return str(v)
        if abs(v) < 1e-3 or abs(v) >= 1e5:
            return f"{v:.2e}"
        return f"{v:.6g}"
    return str(v)


# ================================================================================ stances
def terrain_stance(xs, ys, slopes_deg, mu) -> s2.Stance:
    """Contacts on a terrain: at ``(x, y)`` on a surface of the given slope (deg, rising to the
    right positive), the inward normal is ``(-sin a, cos a)``."""
    a = np.radians(np.asarray(slopes_deg, dtype=float))
    return s2.Stance.from_arrays(np.c_[xs, ys], np.c_[-np.sin(a), np.cos(a)], mu)


def terrain_curve(stance: s2.Stance, margin: float = 0.25, n: int = 300):
    """A smooth ground line through the contacts with their tangents (for drawing only)."""
    p, nor = stance.positions, stance.normals
    slope = -nor[:, 0] / nor[:, 1]
    order = np.argsort(p[:, 0])
    x, y, m = p[order, 0], p[order, 1], slope[order]
    inner = np.linspace(x[0], x[-1], n)
    yin = CubicHermiteSpline(x, y, m)(inner) if len(x) > 1 else y
    left = np.linspace(x[0] - margin, x[0], 20)
    right = np.linspace(x[-1], x[-1] + margin, 20)
    return (np.concatenate([left, inner, right]),
            np.concatenate([y[0] + m[0] * (left - x[0]), yin, y[-1] + m[-1] * (right - x[-1])]))


def draw_ground(ax, stance: s2.Stance, margin: float = 0.25) -> None:
    """A continuous ground line through all contacts (drawn over the strips)."""
    X, Y = terrain_curve(stance, margin)
    ax.fill_between(X, Y, Y.min() - 10, color="0.86", zorder=1.5)
    ax.plot(X, Y, color="0.3", lw=1.2, zorder=1.6)


def draw_patches(ax, stance: s2.Stance, half: float = 0.16, depth: float = 0.06) -> None:
    """A short piece of supporting surface under each contact (for sparse stances)."""
    for p, n in zip(stance.positions, stance.normals, strict=True):
        t = np.array([n[1], -n[0]])
        quad = np.array([p - half * t, p + half * t, p + half * t - depth * n, p - half * t - depth * n])
        ax.fill(quad[:, 0], quad[:, 1], facecolor="0.86", edgecolor="none", zorder=1.5)
        ax.plot(quad[:2, 0], quad[:2, 1], color="0.3", lw=1.6, zorder=1.6)


def fig1a_stance() -> s2.Stance:
    """Two contacts on uneven ground whose cones both exclude the vertical (Example 1)."""
    return terrain_stance([0.0, 0.9], [0.0, 0.15], [-45.0, 45.0], 0.45)


def fig1b_stance(mu: float = 0.45) -> s2.Stance:
    """Six contacts on uneven ground; chosen so that, as in Example 2, the left edge comes from
    R_13, the right edge from R_56 and x2, x4 are non-essential (checked, not assumed)."""
    return terrain_stance([0.0, 0.31, 0.59, 0.80, 0.98, 1.30], [0.01, 0.15, 0.0, 0.02, 0.11, 0.10],
                          [-30.0, -17.0, 23.0, 7.0, -27.0, 29.0], mu)


def example3_stance() -> s2.Stance:
    """Two contacts at different heights, mu = 0.4 (the stance of the project README)."""
    return s2.Stance([s2.Contact((0.0, 0.0), (0.45, 1.0), mu=EX3_MU),
                      s2.Contact((1.0, 0.25), (-0.3, 1.0), mu=EX3_MU)])


def prototype_stance(gamma: float) -> s2.Stance:
    """Section 5: feet at (+-l/2, 0) on a symmetric V of slope alpha, friction angle gamma."""
    a, mu = PROTO_ALPHA, float(np.tan(gamma))
    return s2.Stance([s2.Contact((-PROTO_L / 2, 0.0), (np.sin(a), np.cos(a)), mu),
                      s2.Contact((PROTO_L / 2, 0.0), (-np.sin(a), np.cos(a)), mu)])


def random_stance(k: int, rng: np.random.Generator, mu: float = APPENDIX_MU) -> s2.Stance:
    """k contacts on random rough ground: x in [0, 1], heights in [0, 0.2], slopes +-30 deg."""
    xs = np.sort(rng.uniform(0.0, 1.0, k))
    return terrain_stance(xs, rng.uniform(0.0, 0.2, k), rng.uniform(-30.0, 30.0, k), mu)


def band(normal, lo, hi) -> ConvexPolygon:
    """The strip ``lo <= normal . x <= hi`` (infinite ends allowed) as a polygon."""
    n = np.asarray(normal, dtype=float)
    return ConvexPolygon.from_halfplanes([n, -n], [hi, -lo])


def label_pair(pair) -> str:
    return "R_" + "".join(str(i + 1) for i in pair) if len(pair) == 2 else f"x_{pair[0] + 1} alone"


# ================================================================================ Fig. 1
def fig1_compute(report: Report) -> dict:
    st_a, st_b = fig1a_stance(), fig1b_stance()
    res = {"a": st_a, "b": st_b}
    res["strip_a"] = s2.feasible_strip(st_a)
    res["poly_a"] = s2.pairwise_strip(st_a, 0, 1).polygons["S++"]
    strip = s2.feasible_strip(st_b)
    ess = s2.essential_contacts(st_b)
    res["strip_b"], res["ess_b"] = strip, ess
    lo, hi = strip.x_interval()
    a_lo, a_hi = res["strip_a"].x_interval()
    report.add("Fig. 1(a)", "2-contact strip R(w0), x-interval", f"[{a_lo:.4f}, {a_hi:.4f}]", unit="m",
               note="mu = 0.45; spanned by C1 ∩ C2 (Example 1)")
    span = res["poly_a"].support((1, 0)), -res["poly_a"].support((-1, 0))
    report.add("Fig. 1(a)", "|x-span of polygon C1∩C2 - strip|",
               max(abs(span[0] - a_hi), abs(span[1] - a_lo)), unit="m")
    report.add("Fig. 1(b)", "6-contact strip R(w0), x-interval", f"[{lo:.4f}, {hi:.4f}]", unit="m",
               note="mu = 0.45")
    report.add("Fig. 1(b)", "essential contacts", ", ".join(f"x{i + 1}" for i in ess), "x1, x3, x5, x6")
    non = [i for i in range(len(st_b)) if i not in ess]
    report.add("Fig. 1(b)", "non-essential contacts", ", ".join(f"x{i + 1}" for i in non), "x2, x4")
    report.add("Fig. 1(b)", "left / right edge from", f"{label_pair(strip.edge_contacts[0])} / "
               f"{label_pair(strip.edge_contacts[1])}", "R_13 / R_56")
    # Prop. 2.1: the strip is the hull of the 15 pairwise strips (graphical construction)
    pairs = [s2.pairwise_strip(st_b, i, j).strip for i, j in itertools.combinations(range(len(st_b)), 2)]
    hull_lo = min(p.lo for p in pairs if not p.is_empty)
    hull_hi = max(p.hi for p in pairs if not p.is_empty)
    report.add("Fig. 1(b)", "|hull of 15 graphical pairwise strips - LP strip| (Prop. 2.1)",
               max(abs(hull_lo - strip.lo), abs(hull_hi - strip.hi)), unit="m")
    reduced = s2.feasible_strip(st_b.subset(ess))
    report.add("Fig. 1(b)", "|strip of essential contacts only - full strip| (Cor. 2.2)",
               max(abs(reduced.lo - strip.lo), abs(reduced.hi - strip.hi)), unit="m")
    return res


def draw_fig1b(ax, res: dict, title: str = "(b) six contacts", top: float = 0.75) -> None:
    st, strip, ess = res["b"], res["strip_b"], res["ess_b"]
    sp.setup(ax, (-0.3, 1.6), (-0.2, top), title)
    sp.draw_strip(ax, strip, color="tab:blue", alpha=0.18)
    draw_ground(ax, st)
    sp.draw_stance(ax, st, cone_length=0.2, essential=ess)
    lo, hi = strip.x_interval()
    for x, pair, ha in ((lo, strip.edge_contacts[0], "left"), (hi, strip.edge_contacts[1], "right")):
        name = "$R_{" + "".join(str(i + 1) for i in pair) + "}$"
        ax.annotate(f"edge of {name}", (x, top - 0.07), ha=ha, fontsize=8, color="tab:blue",
                    xytext=(3 if ha == "left" else -3, 0), textcoords="offset points")
    ax.text(0.65, top - 0.25, "$R(w_0)$", ha="center", color="tab:blue", fontsize=10)
    ax.plot([], [], "o", color="tab:red", label="essential")
    ax.plot([], [], "o", color="k", label="non-essential")
    ax.legend(loc="lower right", fontsize=7, framealpha=0.9)


def fig1_draw(res: dict, report: Report, out: Path) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
    ax = axes[0]
    st = res["a"]
    sp.setup(ax, (-0.35, 1.25), (-0.2, 1.4), "(a) two contacts")
    sp.draw_strip(ax, res["strip_a"], color="tab:blue", alpha=0.18)
    draw_patches(ax, st)
    sp.draw_polygon(ax, res["poly_a"], facecolor="tab:blue", edgecolor="tab:blue", alpha=0.35)
    sp.draw_stance(ax, st, cone_length=0.6)
    ax.text(0.5, 0.62, r"$C_1\cap C_2$", ha="center", fontsize=9)
    ax.text(0.5, 1.3, "$R(w_0)$", ha="center", color="tab:blue", fontsize=10)
    draw_fig1b(axes[1], res)
    fig.tight_layout()
    report.figure(fig, out, "fig1_strips.png",
                  "Fig. 1: feasible strips R(w0) of a 2-contact and a 6-contact stance "
                  "(essential contacts red)")


# ================================================================================ Fig. 2
def fig2_cases() -> list[tuple[str, s2.Stance, s2.Wrench | None]]:
    tilted = s2.Wrench.from_pq(-0.25, 0.12)
    return [
        ("(a) $R = S^{++}\\cap\\Pi$", terrain_stance([0.0, 1.0], [0.0, 0.5], [-35.0, 10.0], 0.4), None),
        ("(b) $R = (S^{++}\\cap\\Pi)\\cup(S^{+-}\\cap\\bar\\Pi)$",
         terrain_stance([0.0, 0.5], [0.0, 0.6], [-40.0, 50.0], 0.4), None),
        ("(c) common segment: $S^{++}=S^{--}=\\mathbb{R}^2$, $R=\\Pi$",
         terrain_stance([0.0, 1.0], [0.0, 0.0], [0.0, 0.0], 0.4), None),
        ("(d) general wrench $(p,q)=(-0.25,0.12)$",
         terrain_stance([0.0, 1.0], [0.0, 0.1], [-35.0, 30.0], 0.4), tilted),
    ]


def fig2(report: Report, out: Path) -> None:
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    limits = [((-0.4, 1.6), (-0.6, 1.6)), ((-0.4, 1.3), (-0.4, 1.4)), ((-0.5, 1.5), (-0.8, 1.0)),
              ((-0.4, 1.6), (-0.5, 1.5))]
    for ax, (title, st, w), (xl, yl) in zip(axes.flat, fig2_cases(), limits, strict=True):
        ps = s2.pairwise_strip(st, 0, 1, w)
        lp = s2.feasible_strip(st, w)
        tag = title.split(")")[0] + ")"
        report.add(f"Fig. 2{tag}", "|five-strip construction - LP| (lo, hi edges)",
                   max(abs(ps.strip.lo - lp.lo), abs(ps.strip.hi - lp.hi)), unit="m",
                   note="non-empty parts: " + ", ".join(k for k, v in ps.parts.items() if v is not None))
        sp.setup(ax, xl, yl, title)
        draw_patches(ax, st, half=0.22 if w is None else 0.16)
        n = ps.strip.normal
        # the torque offset shifts the strips, not the cone intersections (Lemma 3.2)
        for name in ("S++", "S+-", "S-+", "S--"):
            poly, part = ps.polygons[name], ps.parts[name]
            if part is None:
                continue
            c = COLORS[name]
            sp.draw_polygon(ax, poly, facecolor=c, edgecolor=c, alpha=0.4, label=POLY_LABEL[name])
            if ps.shift and poly.is_bounded:  # Lemma 3.2: the strip of the polygon moved by -d
                moved = np.vstack([poly.vertices, poly.vertices[:1]]) + ps.shift * n
                ax.plot(moved[:, 0], moved[:, 1], color=c, ls="--", lw=1)
            strip_poly = band(n, *part)
            sp.draw_polygon(ax, strip_poly, facecolor=c, alpha=0.07)
            for u in part:
                if np.isfinite(u):
                    draw_line(ax, u * n, ps.strip.direction, color=c, ls=":", lw=1.2)
        for u in ps.parts["Pi"]:
            draw_line(ax, u * n, ps.strip.direction, color="k", ls="--", lw=1)
        r = ps.strip
        sp.draw_polygon(ax, r.polygon, facecolor="none", edgecolor="tab:red", hatch="///", alpha=0.6, lw=0)
        for point, d in r.edges():
            draw_line(ax, point, d, color="tab:red", lw=2)
        sp.draw_stance(ax, st, cone_length=0.35)
        if w is not None:
            d = ps.strip.direction
            base = np.array([1.3, 0.95])
            ax.annotate("", base + 0.3 * d, base, arrowprops={"arrowstyle": "-|>", "color": "k"})
            ax.text(base[0] + 0.04, base[1] - 0.1, "$f_{ext}$", fontsize=9)
            ax.text(xl[0] + 0.05, yl[0] + 0.06, f"strips moved by $\\tau/|f|$ = {ps.shift:+.3f} m along n\n"
                    "(dashed outline: $C_1\\cap C_2$ moved likewise)", fontsize=7.5, zorder=6,
                    bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "none"})
        handles = [plt.Rectangle((0, 0), 1, 1, color=COLORS[k], alpha=0.4) for k in COLORS
                   if ps.parts[k] is not None]
        labels = [POLY_LABEL[k] for k in COLORS if ps.parts[k] is not None]
        handles += [plt.Line2D([], [], color="k", ls="--"), plt.Line2D([], [], color="tab:red", lw=2)]
        labels += [r"$\Pi$", "$R(w)$"]
        ax.legend(handles, labels, loc="upper right", fontsize=7, framealpha=0.9)
    fig.tight_layout()
    report.figure(fig, out, "fig2_five_strips.png",
                  "Fig. 2: five-strip construction (Lemmas 3.1/3.2): cone intersections (filled), "
                  "their strips (dotted), Pi (dashed), result R(w) (red, hatched)")


def draw_line(ax, point, direction, **style) -> None:
    """An infinite line through ``point`` clipped to the current view."""
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    view = ConvexPolygon.from_points([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    far = 100.0 * max(abs(x0), abs(x1), abs(y0), abs(y1), 1.0)
    seg = ConvexPolygon.from_points([point - far * direction, point + far * direction]).intersection(view)
    if not seg.is_empty and len(seg.vertices) >= 2:
        ax.plot(seg.vertices[:, 0], seg.vertices[:, 1], **style)


# ================================================================================ Example 3
def example3_compute(report: Report) -> dict:
    st = example3_stance()
    nu = float(np.linalg.norm(st.positions[1] - st.positions[0]) / 8)
    W = s2.WrenchBox.symmetric(EX3_KAPPA, nu)
    R = s2.robust_region(st, W)
    R_sweep = s2.robust_region(st, W, method="sweep")
    haus = R.hausdorff(R_sweep)
    report.add("Example 3", "nu = |x2 - x1|/8", nu, unit="m")
    report.add("Example 3", "robust region: number of vertices", len(R.vertices), 4,
               note="Theorem 2: a parallelogram")
    report.add("Example 3", "area of R(W)", R.area, unit="m^2")
    report.add("Example 3", "max_height() of R(W)", R.max_height(), unit="m",
               note="robustness caps the CoM height")
    report.add("Example 3", "Hausdorff(sweep variant, LP)", haus, unit="m",
               note="2 sweeps at (±κ, 0) + shifted edges vs 4 LP strips")
    # independent check: classify points with the direct LP oracle (eq. 1 at each vertex of W)
    rng = np.random.default_rng(7)
    lo, hi = R.vertices.min(axis=0) - 0.15, R.vertices.max(axis=0) + 0.15
    pts = rng.uniform(lo, hi, size=(120, 2))
    dist = R.distance(pts)
    inner = np.array([R.contains(p) and min(np.abs(R.normals @ p - R.offsets)) > 1e-6 for p in pts])
    clear = inner | (dist > 1e-6)
    agree = np.asarray(s2.is_robust(st, pts[clear], W)) == inner[clear]
    report.add("Example 3", "oracle (is_robust) agrees with R(W).contains",
               f"{agree.sum()}/{clear.sum()} points")
    sides = np.linalg.norm(np.roll(R.vertices, -1, axis=0) - R.vertices, axis=1)
    report.add("Example 3", "|opposite sides differ| (parallelogram check)",
               max(abs(sides[0] - sides[2]), abs(sides[1] - sides[3])), unit="m")
    kappas = np.linspace(0.02, 0.6, 59)
    heights = {}
    for label, nu_k in (("nu = |x2-x1|/8", nu), ("nu = 0", 0.0)):
        hs = []
        for k in kappas:
            Rk = s2.robust_region(st, s2.WrenchBox.symmetric(k, nu_k))
            hs.append(Rk.max_height() if not Rk.is_empty else np.nan)
        heights[label] = np.array(hs)
    empty_from = kappas[np.isnan(heights["nu = |x2-x1|/8"])]
    report.add("Example 3", "max_height at kappa = 0.1 / 0.2 / 0.3 (nu = |x2-x1|/8)",
               " / ".join(f"{np.interp(k, kappas, heights['nu = |x2-x1|/8']):.3f}" for k in (0.1, 0.2, 0.3)),
               unit="m", note="decreases with kappa")
    if len(empty_from):
        report.add("Example 3", "R(W) empty from kappa ≈", float(empty_from[0]),
                   note="W too large for any CoM location")
    return {"stance": st, "W": W, "R": R, "nu": nu, "kappas": kappas, "heights": heights, "hausdorff": haus}


def draw_example3(ax, res: dict, title: str = "(b) vertex strips and R(W)") -> None:
    st, R = res["stance"], res["R"]
    sp.setup(ax, (-0.6, 1.6), (-0.3, 1.9), title)
    draw_patches(ax, st, half=0.2)
    colors = ["tab:orange", "tab:green", "tab:purple", "tab:brown"]
    for (p, q), strip, c in zip(res["W"].vertices, R.strips, colors, strict=True):
        sp.draw_strip(ax, strip, color=c, alpha=0.06)
        ax.plot([], [], color=c, label=f"$R(w)$, $(p,q)=({p:+.1f},{q:+.2f})$")
    sp.draw_polygon(ax, R, facecolor="tab:red", edgecolor="tab:red", alpha=0.45)
    top = R.vertices[np.argmax(R.vertices[:, 1])]
    ax.axhline(top[1], color="tab:red", ls=":", lw=1)
    ax.annotate(f"max height {top[1]:.2f} m", top, xytext=(8, 4), textcoords="offset points",
                fontsize=8, color="tab:red")
    sp.draw_stance(ax, st, cone_length=0.35)
    ax.text(R.centroid[0], R.centroid[1] - 0.05, "$R(W)$", ha="center", fontsize=9)
    ax.legend(loc="upper left", fontsize=6.5, framealpha=0.9)


def example3_draw(res: dict, report: Report, out: Path) -> None:
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.6), gridspec_kw={"width_ratios": [0.8, 1.2, 1.0]})
    ax = axes[0]
    W = res["W"]
    v = np.vstack([W.vertices, W.vertices[:1]])
    ax.fill(v[:-1, 0], v[:-1, 1], color="tab:red", alpha=0.2)
    ax.plot(v[:, 0], v[:, 1], color="tab:red")
    for (p, q), name in zip(W.vertices, ("$w_{11}$", "$w_{21}$", "$w_{22}$", "$w_{12}$"), strict=True):
        ax.annotate(name, (p, q), xytext=(4 * np.sign(p), 4 * np.sign(q)), textcoords="offset points",
                    ha="left" if p > 0 else "right", fontsize=9)
    ax.plot(0, 0, "k+", ms=10)
    ax.annotate("gravity $w_0$", (0, 0), xytext=(4, 4), textcoords="offset points", fontsize=8)
    ax.set_xlim(-0.5, 0.5)
    ax.set_ylim(-0.25, 0.25)
    ax.set_xlabel(r"$p = f_x/f_y$ (force direction)")
    ax.set_ylabel(r"$q = \tau/f_y$ [m] (line offset)")
    ax.set_title(rf"(a) $W=[-\kappa,\kappa]\times[-\nu,\nu]$, $\kappa={EX3_KAPPA}$, $\nu={res['nu']:.3f}$",
                 fontsize=10)
    ax.grid(alpha=0.2)
    draw_example3(axes[1], res)
    draw_height_vs_kappa(axes[2], res)
    fig.tight_layout()
    report.figure(fig, out, "fig3_example3.png",
                  "Fig. 3 / Example 3: wrench box W, the four vertex strips and the robust "
                  "parallelogram R(W), and the maximal robust CoM height versus kappa")


def draw_height_vs_kappa(ax, res: dict) -> None:
    for (label, hs), style in zip(res["heights"].items(), ("-", "--"), strict=True):
        ax.plot(res["kappas"], hs, style, color="tab:red", label=label)
    ax.axvline(EX3_KAPPA, color="0.5", lw=0.8, ls=":")
    ax.plot(EX3_KAPPA, res["R"].max_height(), "o", color="tab:red")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\kappa$ (half-width of the force-direction interval)")
    ax.set_ylabel("max CoM height of R(W) [m]")
    ax.set_title("(c) robustness caps the CoM height", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.2, which="both")


# ================================================================================ section 5
def closed_forms(h, gamma):
    """The derivation's closed forms (DERIVATION.md; see README): beta1 (rolling about x2),
    corrected beta2 (both slide left), beta3 (both slide right), the paper's printed beta2."""
    a, l = PROTO_ALPHA, PROTO_L
    h = np.asarray(h, dtype=float)
    b1 = np.arctan2(l, 2 * h)
    b2 = np.arctan2(l * np.sin(2 * gamma), 2 * h * np.sin(2 * a) - l * (np.cos(2 * a) + np.cos(2 * gamma)))
    b3 = np.arctan2(l * np.sin(2 * gamma), l * (np.cos(2 * a) + np.cos(2 * gamma)) - 2 * h * np.sin(2 * a))
    s2g = np.sin(2 * gamma)
    cot_b2_printed = (2 * h * s2g - l * np.cos(2 * a) - l * np.cos(2 * gamma)) / (l * s2g)
    return b1, b2, b3, cot_b2_printed


def disturbance_strip(stance: s2.Stance, beta: float) -> s2.FeasibleStrip:
    """Strip of f_ext = mg (tan beta, -1) with no torque about the point (0, h) (taken as the CoM)."""
    return s2.feasible_strip(stance, s2.Wrench((np.tan(beta), -1.0), 0.0))


def margin(stance: s2.Stance, h: float, beta: float) -> float:
    """Signed distance of (0, h) inside the strip (negative outside; -1 for an empty strip)."""
    s = disturbance_strip(stance, beta)
    if s.is_empty:
        return -1.0
    u = float(s.normal @ np.array([0.0, h]))
    return min(u - s.lo, s.hi - u)


def critical_beta(stance: s2.Stance, h: float) -> tuple[float, str]:
    """Largest beta for which (0, h) stays in the strip, and the binding mode there."""
    hi = np.radians(89.5)
    if margin(stance, h, hi) >= 0:
        return hi, "none"
    beta = brentq(lambda b: margin(stance, h, b), 0.0, hi, xtol=1e-14, rtol=4 * np.finfo(float).eps)
    s = disturbance_strip(stance, beta)
    u = float(s.normal @ np.array([0.0, h]))
    side = 1 if abs(s.hi - u) <= abs(u - s.lo) else 0
    contacts = s.edge_contacts[side]
    if side == 1 and contacts == (1,):
        return beta, "x1 breaks, rolls about x2"
    if side == 1:
        return beta, "both slide left"
    return beta, "both slide right"


def mode_boundary(stance: s2.Stance, h_a: float, h_b: float, tol: float = 1e-10) -> float:
    """Bisect on h for the height where the binding contact mode changes."""
    mode_a = critical_beta(stance, h_a)[1]
    while h_b - h_a > tol:
        mid = 0.5 * (h_a + h_b)
        if critical_beta(stance, mid)[1] == mode_a:
            h_a = mid
        else:
            h_b = mid
    return 0.5 * (h_a + h_b)


def kink_by_fit(h, cot, lo, hi, split) -> float:
    """Intersection of straight-line fits of cot(beta) on either side of ``split`` (within [lo, hi])."""
    left = (h >= lo) & (h < split - 0.03)
    right = (h > split + 0.03) & (h <= hi)
    a1, b1 = np.polyfit(h[left], cot[left], 1)
    a2, b2 = np.polyfit(h[right], cot[right], 1)
    return float((b2 - b1) / (a1 - a2))


def section5_compute(report: Report) -> dict:
    out = {}
    for key, gamma in (("atan", float(np.arctan(PROTO_MU))), ("paper", PROTO_GAMMA_PAPER)):
        st = prototype_stance(gamma)
        betas, modes = [], []
        for h in tqdm(H_GRID, desc=f"section 5, gamma={np.degrees(gamma):.2f} deg", leave=False,
                      disable=not sys.stderr.isatty()):
            b, m = critical_beta(st, float(h))
            betas.append(b)
            modes.append(m)
        betas = np.array(betas)
        b1, b2, b3, _ = closed_forms(H_GRID, gamma)
        closed = np.minimum(np.minimum(b1, b2), b3)
        dev = float(np.max(np.abs(betas - closed)))
        idx = [i for i in range(1, len(modes)) if modes[i] != modes[i - 1]]
        bounds = {modes[i]: mode_boundary(st, float(H_GRID[i - 1]), float(H_GRID[i])) for i in idx}
        h0 = bounds.get("both slide left", np.nan)
        hb = bounds.get("x1 breaks, rolls about x2", np.nan)
        h0_fit = kink_by_fit(H_GRID, 1 / np.tan(betas), hb, 1.2, h0)
        out[key] = {"gamma": gamma, "stance": st, "beta": betas, "modes": modes, "h0": h0, "hb": hb,
                    "h0_fit": h0_fit, "dev": dev}
        g_deg = np.degrees(gamma)
        a = PROTO_ALPHA
        h0_formula = PROTO_L / (2 * np.tan(a - gamma))
        hb_formula = PROTO_L / (2 * np.tan(a + gamma))
        sec = f"Sec. 5, γ={g_deg:.2f}°"
        report.add(sec, "h0: binding mode changes rolling -> sliding (bisection on h)", h0 * 1e3,
                   PAPER_H0 * 1e3, "mm", "paper: h0 = 517 mm")
        report.add(sec, "h0: kink of the computed cot(beta) curve (line fits)", h0_fit * 1e3, PAPER_H0 * 1e3,
                   "mm")
        report.add(sec, "h0 = l cot(α-γ)/2 (the paper's formula, evaluated)", h0_formula * 1e3,
                   PAPER_H0 * 1e3, "mm", "reference, not the machinery")
        report.add(sec, "|h0 machinery - l cot(α-γ)/2|", abs(h0 - h0_formula) * 1e3, unit="mm")
        report.add(sec, "hb: mode changes sliding right -> rolling", hb * 1e3, unit="mm",
                   note="not in the paper")
        report.add(sec, "|hb machinery - l cot(α+γ)/2|", abs(hb - hb_formula) * 1e3, unit="mm")
        report.add(sec, "max |beta_LP - min(beta1, beta2, beta3)| over h = 0.02..1.2 m", np.degrees(dev),
                   unit="deg", note=f"{len(H_GRID)} heights")
        above = H_GRID > hb
        dev2 = np.max(np.abs(betas[above] - np.minimum(b1, b2)[above]))
        report.add(sec, "max |beta_LP - min(beta1, beta2)| for h > hb", np.degrees(dev2), unit="deg",
                   note="the paper's rule, with corrected beta2")
        below = H_GRID < hb
        if np.any(below):
            miss = np.max(np.degrees(np.minimum(b1, b2)[below] - betas[below]))
            report.add(sec, "max over h < hb of min(beta1, beta2) - beta_LP", miss, unit="deg",
                       note="the paper's rule over-predicts the critical force there")
    g = out["atan"]["gamma"]
    _, _, _, cot_printed = closed_forms(H_GRID, g)
    gap = cot_printed - 2 * H_GRID / PROTO_L
    report.add("Sec. 5", "printed cot(beta2) - cot(beta1): spread over h (parallel lines)",
               float(gap.max() - gap.min()), note=f"constant offset {gap.mean():.4f}, never crosses")
    report.add("Sec. 5", "γ = atan(0.25)", float(np.degrees(g)), 13.8, "deg")
    poly = s2.pairwise_strip(out["atan"]["stance"], 0, 1).polygons["S++"]
    prr = poly.vertices[np.argmax(poly.vertices[:, 0])]
    a = PROTO_ALPHA
    prr_formula = PROTO_L * np.array([np.sin(2 * g), np.cos(2 * a) + np.cos(2 * g)]) / (2 * np.sin(2 * a))
    report.add("Sec. 5", "p_rr (rightmost vertex of C1∩C2), mm",
               f"({prr[0] * 1e3:.3f}, {prr[1] * 1e3:.3f})", note="from the library's cone intersection")
    report.add("Sec. 5", "|p_rr - closed form|", float(np.linalg.norm(prr - prr_formula)) * 1e3, unit="mm")
    out["poly"] = poly
    return out


def draw_cot_beta(ax, res: dict, title: str = "(b) critical disturbance, $\\gamma=\\arctan 0.25$") -> None:
    r = res["atan"]
    g = r["gamma"]
    h = np.linspace(0.0, 1.25, 400)
    b1, b2, b3, cot_printed = closed_forms(h, g)
    with np.errstate(divide="ignore"):
        ax.plot(h, 1 / np.tan(b1), "--", color="tab:blue", label=r"$\cot\beta_1 = 2h/l$ (rolling)")
        ax.plot(h, 1 / np.tan(b2), "-", color="tab:orange", label=r"$\cot\beta_2$ corrected (slide left)")
        ax.plot(h, 1 / np.tan(b3), "-", color="tab:green", label=r"$\cot\beta_3$ (slide right)")
    ax.plot(h, cot_printed, ":", color="tab:orange", lw=1.5, label=r"$\cot\beta_2$ as printed")
    ax.plot(H_GRID, 1 / np.tan(r["beta"]), "k.", ms=4, label="LP strips + root finding")
    rp = res["paper"]
    ax.plot(H_GRID[::3], 1 / np.tan(rp["beta"][::3]), "x", color="0.5", ms=4, label=r"same, $\gamma=13.8°$")
    for hh, name in ((r["h0"], "$h_0$"), (r["hb"], "$h_b$")):
        ax.axvline(hh, color="0.4", lw=0.8, ls=":")
        ax.text(hh, 13.6, f" {name} = {hh * 1e3:.0f} mm", fontsize=8, rotation=90, va="top")
    ax.set_xlim(0, 1.25)
    ax.set_ylim(-4, 14)
    ax.set_xlabel("height $h$ of the disturbance [m]")
    ax.set_ylabel(r"$\cot\beta = mg/|f_d|$")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(alpha=0.2)


def section5_draw(res: dict, report: Report, out: Path) -> None:
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), gridspec_kw={"width_ratios": [1.0, 1.2, 0.8]})
    ax = axes[0]
    r = res["atan"]
    st = r["stance"]
    sp.setup(ax, (-0.3, 0.3), (-0.08, 0.72), "(a) prototype on the V, critical force lines")
    X = np.array([-0.35, 0.0, 0.35])
    Y = np.abs(X) * np.tan(PROTO_ALPHA) - PROTO_L / 2 * np.tan(PROTO_ALPHA)
    ax.fill_between(X, Y, -1, color="0.85")
    ax.plot(X, Y, color="0.3")
    sp.draw_polygon(ax, res["poly"], facecolor="tab:blue", edgecolor="tab:blue", alpha=0.3)
    sp.draw_stance(ax, st, cone_length=0.55)
    v = res["poly"].vertices
    for p, name in ((v[np.argmax(v[:, 0])], "$p_{rr}$"), (v[np.argmin(v[:, 0])], "$p_{ll}$"),
                    (v[np.argmax(v[:, 1])], "top"), (v[np.argmin(v[:, 1])], "bottom")):
        ax.plot(*p, "s", color="tab:blue", ms=4)
        ax.annotate(name, p, xytext=(4, 2), textcoords="offset points", fontsize=8)
    for hh, c in ((0.08, "tab:green"), (0.3, "tab:blue"), (0.65, "tab:orange")):
        b, mode = critical_beta(st, hh)
        d = np.array([np.sin(b), -np.cos(b)])
        p0 = np.array([0.0, hh])
        seg = np.array([p0 - 0.3 * d, p0 + 0.9 * d])
        ax.plot(seg[:, 0], seg[:, 1], color=c, lw=1.2,
                label=f"h = {hh} m, β = {np.degrees(b):.1f}°: {mode}")
        ax.plot(*p0, "o", color=c, ms=4)
    ax.legend(loc="upper right", fontsize=6.5, framealpha=0.9)
    draw_cot_beta(axes[1], res)
    ax = axes[2]
    for key, style in (("atan", "k."), ("paper", "x")):
        g = res[key]["gamma"]
        b1, b2, b3, _ = closed_forms(H_GRID, g)
        err = np.abs(res[key]["beta"] - np.minimum(np.minimum(b1, b2), b3))
        ax.semilogy(H_GRID, np.degrees(np.maximum(err, 1e-17)), style, ms=4,
                    label=rf"$\gamma$ = {np.degrees(g):.2f}°")
    ax.set_xlabel("height $h$ [m]")
    ax.set_ylabel(r"$|\beta_{LP} - \min(\beta_1,\beta_2,\beta_3)|$ [deg]")
    ax.set_title("(c) machinery vs closed forms", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.2, which="both")
    fig.tight_layout()
    report.figure(fig, out, "fig6_prototype.png",
                  "Fig. 5/6: V-terrain prototype: critical force lines, cot(beta) vs h (LP points, "
                  "closed-form lines, the printed beta2 dotted), and the residual")


# ================================================================================ appendix
def naive_pairs(stance: s2.Stance, up=(0.0, 1.0)) -> int:
    """Number of intersection points |L1| x |L2| a naive method inspects (left- x right-pointing edges)."""
    g = stance.generators
    side = g[:, 0] * up[1] - g[:, 1] * up[0]
    return int(np.sum(side < 0) * np.sum(side > 0))


def appendix_compute(report: Report) -> dict:
    st = fig1b_stance(APPENDIX_MU)
    sweep = s2.line_sweep(st)
    lp = s2.feasible_strip(st)
    it = sweep.extra["iterations"]
    report.add("Appendix", "line sweep loop passes, left / right edge (library count)",
               f"{it['left']} / {it['right']}", note="the last pass ends the loop without moving")
    report.add("Appendix", "sweep-line moves before termination, right edge (passes - 1)", it["right"] - 1,
               PAPER_RIGHT_ITERATIONS, note="paper: l(0) -> l(1), then L1, L2 empty (its own stance)")
    report.add("Appendix", "intersection points a naive method inspects (|L1|·|L2|)", naive_pairs(st),
               PAPER_NAIVE_PAIRS)
    report.add("Appendix", "|sweep strip - LP strip|", max(abs(sweep.lo - lp.lo), abs(sweep.hi - lp.hi)),
               unit="m")
    report.add("Appendix", "edge contacts sweep / LP",
               f"{label_pair(sweep.edge_contacts[0])}, {label_pair(sweep.edge_contacts[1])} / "
               f"{label_pair(lp.edge_contacts[0])}, {label_pair(lp.edge_contacts[1])}")
    table = []
    for k in RANDOM_K:
        iters, naive, errs = [], [], []
        for seed in range(RANDOM_SEEDS):
            rs = random_stance(k, np.random.default_rng(1000 * k + seed))
            a = s2.line_sweep(rs)
            b = s2.feasible_strip(rs)
            iters.append(a.iterations)
            naive.append(naive_pairs(rs))
            errs.append(max(abs(a.lo - b.lo), abs(a.hi - b.hi)))
        table.append({"k": k, "mean": float(np.mean(iters)), "max": int(np.max(iters)),
                      "naive": float(np.mean(naive)), "err": float(np.max(errs))})
    return {"stance": st, "sweep": sweep, "table": table}


def appendix_draw(res: dict, report: Report, out: Path) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2), gridspec_kw={"width_ratios": [1.4, 1.0]})
    ax = axes[0]
    st, sweep = res["stance"], res["sweep"]
    sp.setup(ax, (-0.3, 1.6), (-0.62, 1.1),
             rf"(a) 6 contacts, $\mu$={APPENDIX_MU}: cone-edge lines and R($w_0$)")
    sp.draw_strip(ax, sweep, color="tab:blue", alpha=0.15)
    draw_ground(ax, st)
    g, p = st.generators, st.generator_points
    left = g[:, 0] < 0
    for gi, pi, is_left in zip(g, p, left, strict=True):
        draw_line(ax, pi, gi, color="tab:purple" if is_left else "tab:olive", lw=0.6, alpha=0.7)
    L1, L2 = np.flatnonzero(left), np.flatnonzero(~left)
    S = []
    for i, j in itertools.product(L1, L2):
        M = np.column_stack([g[i], -g[j]])
        if abs(np.linalg.det(M)) > 1e-12:
            t = np.linalg.solve(M, p[j] - p[i])
            S.append(p[i] + t[0] * g[i])
    S = np.array(S)
    ax.plot(S[:, 0], S[:, 1], ".", color="k", ms=3, label=f"S: {len(S)} points (naive)")
    ext = S[[np.argmin(S[:, 0]), np.argmax(S[:, 0])]]
    ax.plot(ext[:, 0], ext[:, 1], "o", mfc="none", mec="tab:blue", ms=9, mew=1.5,
            label="leftmost / rightmost point of S")
    ax.plot([], [], color="tab:purple", lw=0.8, label="$L_1$ (left-pointing)")
    ax.plot([], [], color="tab:olive", lw=0.8, label="$L_2$ (right-pointing)")
    sp.draw_stance(ax, st, cone_length=0.2, essential=s2.essential_contacts(st))
    it = sweep.extra["iterations"]
    ax.text(0.65, 1.0, f"sweep: {it['left']} + {it['right']} iterations (left + right)", ha="center",
            fontsize=8, color="tab:blue")
    ax.legend(loc="lower center", fontsize=7, framealpha=0.9, ncol=2)
    res["S_extent"] = (float(S[:, 0].min()), float(S[:, 0].max()))
    ax = axes[1]
    ks = np.array([r["k"] for r in res["table"]])
    ax.loglog(ks, [r["mean"] for r in res["table"]], "o-", label="line sweep: mean iterations (both edges)")
    ax.loglog(ks, [r["naive"] for r in res["table"]], "s--", label=r"naive: $|L_1|\cdot|L_2|$ points")
    ax.loglog(ks, ks, ":", color="0.5", label="$k$")
    ax.set_xlabel("number of contacts $k$")
    ax.set_ylabel("count")
    ax.set_title(f"(b) random stances, mean over {RANDOM_SEEDS} seeds", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.2, which="both")
    fig.tight_layout()
    report.figure(fig, out, "fig7_line_sweep.png",
                  "Fig. 7(b) / appendix: cone-edge lines, their intersection set S and R(w0); "
                  "sweep iterations for random k-contact stances")


# ================================================================================ overview
def overview(f1: dict, ex3: dict, s5: dict, report: Report, out: Path) -> None:
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.4), gridspec_kw={"width_ratios": [1.35, 1.0, 1.0]})
    draw_fig1b(axes[0], f1, "feasible strip of 6 contacts (Fig. 1b)", top=0.55)
    draw_example3(axes[1], ex3, "robust parallelogram (Example 3)")
    draw_cot_beta(axes[2], s5, "two-legged prototype (Fig. 6)")
    fig.tight_layout()
    report.figure(fig, out, "overview.png", "Overview for the project README")


# ================================================================================ output
def write_results(report: Report, appendix: dict, out: Path) -> Path:
    lines = ["# Or & Rimon, 2D results: reproduction", "",
             "Generated by `.venv/bin/python papers/or_rimon_2d/run.py`; every number below is computed by "
             "`stance2d` (feasible_strip, pairwise_strip, line_sweep, robust_region, essential_contacts). "
             "Paper values are the ones printed in the paper; the difference is ours minus the paper's. "
             "Our stances are our own (the paper gives no coordinates), see README.md.", "",
             "| section | quantity | ours | paper | ours - paper | unit | note |",
             "|---|---|---|---|---|---|---|"]
    for r in report.rows:
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in r.cells()) + " |")
    lines += ["", "## Line sweep on random stances", "",
              f"Random stances: x uniform in [0, 1], heights in [0, 0.2] m, slopes ±30°, μ = {APPENDIX_MU}; "
              f"{RANDOM_SEEDS} seeds per k. Iterations count both edges.", "",
              "| k | mean iterations | max iterations | mean iterations / k | mean naive |L1|·|L2| | "
              "max |sweep - LP| [m] |",
              "|---|---|---|---|---|---|"]
    for r in appendix["table"]:
        lines.append(f"| {r['k']} | {r['mean']:.2f} | {r['max']} | {r['mean'] / r['k']:.3g} | "
                     f"{r['naive']:.0f} | {r['err']:.1e} |")
    lines += ["", "## Figures", ""]
    for name, caption in report.figures:
        lines.append(f"- [`{name}`]({name}): {caption}")
    lines += ["", "Timings are left out on purpose (this file is committed); see `benchmarks/`.", ""]
    path = out / "results.md"
    path.write_text("\n".join(lines))
    return path


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=HERE / "results", help="output directory")
    args = parser.parse_args(argv)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    report = Report()

    f1 = fig1_compute(report)
    fig1_draw(f1, report, out)
    fig2(report, out)
    ex3 = example3_compute(report)
    example3_draw(ex3, report, out)
    s5 = section5_compute(report)
    section5_draw(s5, report, out)
    app = appendix_compute(report)
    appendix_draw(app, report, out)
    lo, hi = app["sweep"].x_interval()
    report.add("Appendix", "x-extent of S (naive) vs sweep strip",
               f"[{app['S_extent'][0]:.6f}, {app['S_extent'][1]:.6f}] vs [{lo:.6f}, {hi:.6f}]", unit="m",
               note="edges pass through the extreme points of S")
    overview(f1, ex3, s5, report, out)
    runtime = time.perf_counter() - t0
    path = write_results(report, app, out)

    a, p = s5["atan"], s5["paper"]
    print("Or & Rimon 2D reproduction (stance2d)")
    print(f"  Fig. 1(b): essential contacts {', '.join(f'x{i + 1}' for i in f1['ess_b'])} "
          "(paper: x1, x3, x5, x6)")
    R = ex3["R"]
    print(f"  Example 3: R(W) has {len(R.vertices)} vertices, area {R.area:.4f} m^2, "
          f"max height {R.max_height():.4f} m; Hausdorff(sweep, LP) = {ex3['hausdorff']:.1e} m")
    print(f"  Sec. 5: h0 = {a['h0'] * 1e3:.2f} mm (gamma = atan 0.25), {p['h0'] * 1e3:.2f} mm "
          f"(gamma = 13.8 deg); paper 517 mm -> differences {(a['h0'] - PAPER_H0) * 1e3:+.2f}, "
          f"{(p['h0'] - PAPER_H0) * 1e3:+.2f} mm")
    print(f"          max |beta_LP - min(b1, b2, b3)| = {np.degrees(a['dev']):.1e} deg; "
          f"hb = {a['hb'] * 1e3:.2f} mm (sliding right below it, not in the paper)")
    it = app["sweep"].extra["iterations"]
    print(f"  Appendix: sweep loop passes left/right = {it['left']}/{it['right']} (right edge: "
          f"{it['right'] - 1} move, paper 1) vs {naive_pairs(app['stance'])} naive points (paper 36)")
    print("  random stances, mean sweep iterations: "
          + ", ".join(f"k={r['k']}: {r['mean']:.1f}" for r in app["table"]))
    print(f"  wrote {len(report.figures)} figures and {path.name} to {out}  ({runtime:.1f} s)")


if __name__ == "__main__":
    main()
