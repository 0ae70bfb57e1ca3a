"""Exact Coulomb cones against polyhedral ones: the 3D cross-section of section 6, certified.

One script that computes, with ``stance3d`` only, the cross-section of the equilibrium prism of
4-contact stances on uneven terrain with exact quadratic friction cones
(``cross_section(st, friction="exact")``: certified inner and outer polygons), compares it with the
inscribed and circumscribed N-edge polyhedral sections, measures how fast those converge, times
the exact computation and reads the contact modes along the exact boundary. It writes PNG figures
and ``results.md`` into ``results/`` next to this file (or ``--out DIR``) and prints a summary.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

# the timing tables are of compiled code: in a fresh numba cache, tiered execution (stance2d.jit)
# would time the first calls interpreted while its warm-up compiles
os.environ.setdefault("STANCELAB_JIT", "eager")
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Rectangle
from tqdm import tqdm

import stance3d as s3
from stance2d import plot as sp
from stance2d.errors import StanceError
from stance2d.polygon import ConvexPolygon

# reruns of unchanged code write the same bytes: no matplotlib version or date in the figures,
# a fixed SVG id salt, and no timings in the tracked results (those go to the untracked timings.md)
plt.rcParams["svg.hashsalt"] = "stancelab"
SAVE = {"metadata": {"Software": None}}

HERE = Path(__file__).resolve().parent
DPI = 120

# --- the stance family: k contacts on uneven terrain -------------------------------------------
K = 4
HALF_WIDTH = 0.4          # m: contact (x, y) uniform in [-0.4, 0.4]^2
HEIGHT = 0.1              # m: contact heights uniform in [-0.1, 0.1]
TILT_MAX = 40.0           # deg: normals tilted from the vertical by up to this, any azimuth
MU_RANGE = (0.3, 1.0)

FIG_SEED = 5              # chosen by eye from seeds 0..19: straight edges, corners and long curved arcs
FIG_EDGES = 8
RANDOM_SEEDS = range(100, 110)  # the convergence study (a separate stream from FIG_SEED)
EDGES = (4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128)
COMPARE_TOL = 1e-8        # m: exact section of the comparisons and of the mode analysis
FIGURE_TOL = 1e-6         # m: exact section whose support points are drawn (fewer, visible dots)
TAIL_N = 16               # the asymptotic fit uses N >= this
TIMING_TOLS = (1e-3, 1e-6, 1e-8)
TIMING_REPEATS = 7

# --- reading the exact boundary (see boundary_walk) --------------------------------------------
STRAIGHT_RADIUS = 1e3     # x diameter: a chord whose sagitta bound allows no smaller radius is straight
CORNER_RADIUS = 1e-3      # x diameter: a pattern run turning >= 1 deg with a smaller mean radius is a corner
CORNER_TURN = np.radians(1.0)
TANGENT_TURN = 1e-3       # rad: two long pieces meeting at a smaller turn are one flat arc

MODE_LETTER = {"broken": "B", "sticking": "St", "sliding": "Sl"}


# ================================================================================ bookkeeping
@dataclass
class Report:
    figures: list[tuple[str, str]] = field(default_factory=list)

    def figure(self, fig, out: Path, name: str, caption: str) -> None:
        fig.savefig(out / name, dpi=DPI, bbox_inches="tight", **SAVE)
        plt.close(fig)
        self.figures.append((name, caption))


def table(header: list[str], rows: list[list[object]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(fmt(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def fmt(v) -> str:
    if isinstance(v, str):
        return v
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
        return f"{v:.4g}"
    return str(v)


def pattern(modes) -> str:
    """A mode tuple as a short string, contact 1 first: ``"Sl Sl B Sl"``."""
    return " ".join(MODE_LETTER[m] for m in modes)


# ================================================================================ stances
def terrain_stance(seed: int, k: int = K) -> s3.Stance:
    """k contacts: (x, y) in [-0.4, 0.4]^2, heights in [-0.1, 0.1], normals tilted up to 40 deg
    (uniform tilt and azimuth), mu uniform in [0.3, 1.0]."""
    rng = np.random.default_rng(seed)
    pos = np.c_[rng.uniform(-HALF_WIDTH, HALF_WIDTH, (k, 2)), rng.uniform(-HEIGHT, HEIGHT, k)]
    tilt = np.radians(rng.uniform(0.0, TILT_MAX, k))
    az = rng.uniform(0.0, 2 * np.pi, k)
    nor = np.c_[np.sin(tilt) * np.cos(az), np.sin(tilt) * np.sin(az), np.cos(tilt)]
    return s3.Stance.from_arrays(pos, nor, rng.uniform(*MU_RANGE, k))


def describe_stance(st: s3.Stance) -> str:
    rows = []
    for i, (p, n, m) in enumerate(zip(st.positions, st.normals, st.mu, strict=True)):
        tilt = np.degrees(np.arccos(np.clip(n[2], -1, 1)))
        rows.append([f"x{i + 1}", f"({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f})",
                     f"({n[0]:.3f}, {n[1]:.3f}, {n[2]:.3f})",
                     f"{tilt:.1f}", f"{m:.3f}", f"{np.degrees(np.arctan(m)):.1f}",
                     "yes" if tilt <= np.degrees(np.arctan(m)) else "no"])
    return table(["contact", "position (m)", "normal", "tilt (deg)", "μ", "friction angle (deg)",
                  "vertical inside the cone"], rows)


# ================================================================================ the exact boundary
def ordered_support(ex: s3.ExactSection):
    """The certified support points in angular order of their directions: points, mode patterns,
    direction angles and the indices into ``ex``'s arrays."""
    has = np.all(np.isfinite(ex.points), axis=1)
    ang = np.arctan2(ex.directions[:, 1], ex.directions[:, 0])
    order = np.argsort(ang)
    order = order[has[order]]
    return ex.points[order], [pattern(ex.modes[i]) for i in order], ang[order], order


def _line_dist(a, b, P):
    d = b - a
    h = np.hypot(*d)
    if h == 0:
        return np.hypot(*(P - a).T)
    return np.abs((P[:, 0] - a[0]) * d[1] - (P[:, 1] - a[1]) * d[0]) / h


def _turn(u, v) -> float:
    """Signed angle from direction u to direction v."""
    return float(np.arctan2(u[0] * v[1] - u[1] * v[0], u @ v))


def boundary_walk(ex: s3.ExactSection, stance: s3.Stance | None = None) -> dict:
    """Split the exact boundary into straight edges, corners and curved arcs, from the support
    points alone (their modes are only carried along):

    * sites: consecutive support points closer than max(10 band, 1e-6 diameter) are one site, where
      the band is the larger of the certified bound and tol (points near a corner scatter along
      its edges by the solver's gap over the angle to their normals);
    * the site polyline (which is the inner polygon's boundary) is simplified greedily: a piece
      grows while every site it skips lies within the band of it (plus the scatter of its two end
      sites). The true boundary lies within that of the piece, so a piece of length L leaves a
      circular arc no radius below L^2 / (8 band); pieces where that exceeds STRAIGHT_RADIUS x
      the diameter are straight edges, unless two of them continue each other (turn below
      TANGENT_TURN): that is a very flat arc, split only because it is curved;
    * everything else is curved: split into runs of equal mode pattern, each with its length and
      its turn (the range of its support directions); a run that turns by a degree or more
      with a mean radius (length / turn) below CORNER_RADIUS x the diameter is a corner (rounded
      below plot scale), as is a site between two straight edges.
    """
    P, M, ang, order = ordered_support(ex)
    # the support points are optimal to the solver's gap, set from tol, whatever bound was reached
    band = max(ex.hausdorff_bound, ex.tol)
    diam = max(np.ptp(ex.inner.vertices, axis=0).max(), 1e-9)
    eps = max(10 * band, 1e-6 * diam)
    # sites (cyclic: a site at the end that touches the first one is merged into it)
    sites: list[list[int]] = [[0]]
    for i in range(1, len(P)):
        if np.hypot(*(P[i] - P[sites[-1][0]])) <= eps:
            sites[-1].append(i)
        else:
            sites.append([i])
    if len(sites) > 1 and np.hypot(*(P[sites[-1][0]] - P[sites[0][0]])) <= eps:
        sites[0] = sites.pop() + sites[0]
    S = np.array([P[s[0]] for s in sites])
    spread = np.array([np.hypot(*(P[s] - P[s[0]]).T).max() for s in sites])  # 0 for one point
    n = len(S)

    def slack(a: int, b: int) -> float:
        """How far the sites between walk positions a and b may lie from the chord: the band,
        plus how far the two end sites' points scatter (the chord's ends are uncertain by that)."""
        return band + spread[idx[a]] + spread[idx[b]]

    # start at the sharpest site so that the walk does not begin inside a straight piece
    turns = np.array([abs(_turn(S[j] - S[j - 1], S[(j + 1) % n] - S[j])) for j in range(n)])
    start = int(np.argmax(turns))
    idx = [(start + j) % n for j in range(n + 1)]  # closed
    pieces = []  # (first position in idx, last position in idx)
    a = 0
    while a < n:
        b = a + 1
        while b + 1 <= n:
            skipped = S[[idx[j] for j in range(a + 1, b + 1)]]
            if not np.all(_line_dist(S[idx[a]], S[idx[b + 1]], skipped) <= slack(a, b + 1)):
                break
            b += 1
        pieces.append((a, b))
        a = b
    min_radius = [np.hypot(*(S[idx[b]] - S[idx[a]])) ** 2 / (8 * slack(a, b)) for a, b in pieces]
    long = [r > STRAIGHT_RADIUS * diam for r in min_radius]
    m = len(pieces)
    # two long pieces that continue each other (a very flat arc split only by its curvature) are
    # pieces of a curved arc, not straight edges
    join = [abs(_turn(S[idx[pieces[q - 1][1]]] - S[idx[pieces[q - 1][0]]], S[idx[b]] - S[idx[a]]))
            for q, (a, b) in enumerate(pieces)]
    straight = [long[q] and not (long[q - 1] and join[q] < TANGENT_TURN)
                and not (long[(q + 1) % m] and join[(q + 1) % m] < TANGENT_TURN) for q in range(m)]
    elements: list[dict] = []
    arc: list[int] = []  # walk positions of the arc being collected

    def flush() -> None:
        if arc:
            elements.append({"kind": "arc", "positions": list(arc)})
            arc.clear()

    for q, (a, b) in enumerate(pieces):
        # the piece's first site: a corner between two straight edges, or a point of an arc
        if straight[q - 1] and straight[q]:
            flush()
            t = _turn(S[idx[a]] - S[idx[pieces[q - 1][0]]], S[idx[b]] - S[idx[a]])
            elements.append({"kind": "corner", "sharp": True, "points": list(sites[idx[a]]), "length": 0.0,
                             "turn": t, "radius": 0.0, "at": S[idx[a]]})
        else:
            arc.append(a)
        if straight[q]:
            flush()
            length = float(np.hypot(*(S[idx[b]] - S[idx[a]])))
            elements.append({"kind": "straight edge", "length": length, "turn": 0.0,
                             "points": [i for p in range(a + 1, b) for i in sites[idx[p]]],
                             "min_radius": min_radius[q], "ends": (S[idx[a]], S[idx[b]])})
        else:
            arc.extend(range(a + 1, b))
    if arc and elements and elements[0]["kind"] == "arc":  # the walk began inside this arc
        elements[0]["positions"] = arc + [p + n for p in elements[0]["positions"]]
        arc.clear()
    flush()
    out = []
    for e in elements:
        if e["kind"] == "arc":
            out += _pattern_runs(M, ang, S, sites, idx, e["positions"], n, diam)
        else:
            out.append(e)
    # where along its edge each interior point lies (0..1), and every point's relative cone slack
    for e in out:
        if e["kind"] == "straight edge":
            a, b = e["ends"]
            e["t"] = [float((P[i] - a) @ (b - a) / ((b - a) @ (b - a))) for i in e["points"]]
    cone_slack = None
    if stance is not None:
        F = ex.forces[order]
        fn = np.einsum("nkx,kx->nk", F, stance.normals)
        ft = np.linalg.norm(F - fn[..., None] * stance.normals, axis=2)
        cone_slack = (stance.mu * fn - ft) / np.linalg.norm(F, axis=2).max(axis=1, keepdims=True)
    turn = sum(e["turn"] for e in out)
    xy = None if stance is None else ex.from_world(stance.positions)
    return {"elements": out, "sites": n, "points": len(P), "band": band, "diameter": diam,
            "support": (P, M, ang), "slack": cone_slack, "total_turn": turn, "contacts": xy}


def _pattern_runs(M, ang, S, sites, idx, positions, n, diam) -> list[dict]:
    """The support points of one curved arc (site positions along the walk) as runs of equal
    mode pattern, with each run's length (of its polyline) and turn (the range of its support
    directions, which are the boundary's outward normals there)."""
    pts = [i for p in positions for i in sites[idx[p % n]]]
    pos_of = {i: p for p in positions for i in sites[idx[p % n]]}
    runs: list[list[int]] = []
    for i in pts:
        if runs and M[runs[-1][-1]] == M[i]:
            runs[-1].append(i)
        else:
            runs.append([i])
    out = []
    for r in runs:
        ps = sorted({pos_of[i] for i in r})
        V = np.array([S[idx[p % n]] for p in ps])
        length = float(np.sum(np.hypot(*np.diff(V, axis=0).T))) if len(V) > 1 else 0.0
        t = float((ang[r[-1]] - ang[r[0]]) % (2 * np.pi))
        radius = length / t if t > 0 else np.inf
        if t >= CORNER_TURN and radius < CORNER_RADIUS * diam:
            kind = "corner"  # rounded below plot scale (a few contacts carry almost everything)
        elif length == 0.0:
            kind = "transition"  # one site between two patterns
        else:
            kind = "curved arc"
        out.append({"kind": kind, "sharp": length == 0.0, "points": r, "length": length, "turn": t,
                    "radius": radius, "at": V[len(V) // 2]})
    return out


def walk_rows(walk: dict) -> list[list[object]]:
    M = walk["support"][1]
    rows = []
    for j, e in enumerate(walk["elements"], 1):
        pats: dict[str, int] = {}
        for i in e["points"]:
            pats[M[i]] = pats.get(M[i], 0) + 1
        modes = ", ".join(f"{p} ×{c}" if len(pats) > 1 else p for p, c in pats.items()) or "—"
        if e["kind"] == "straight edge":
            a, b = e["ends"]
            note = (f"({a[0]:.3f}, {a[1]:.3f}) → ({b[0]:.3f}, {b[1]:.3f}); no radius below "
                    f"{e['min_radius']:.1e} m")
            rows.append([j, "straight edge", modes + " (interior points)" if e["points"] else "—",
                         len(e["points"]), e["length"], "", note])
        elif e["kind"] == "corner":
            x = e["at"]
            note = f"at ({x[0]:.3f}, {x[1]:.3f})"
            if e["length"] > 0:
                note += f", rounded: mean radius {e['radius']:.1e} m"
            rows.append([j, "corner", modes, len(e["points"]), e["length"], f"{np.degrees(e['turn']):.1f}",
                         note])
        else:
            note = f"mean radius {e['radius']:.3g} m" if e["kind"] == "curved arc" else ""
            rows.append([j, e["kind"], modes, len(e["points"]), e["length"], f"{np.degrees(e['turn']):.2f}",
                         note])
    return rows


KINDS = ("corner (sharp)", "corner (rounded)", "straight edge (interior)", "curved arc", "transition")


def _kind(e: dict) -> str:
    if e["kind"] == "corner":
        return "corner (sharp)" if e["sharp"] else "corner (rounded)"
    return "straight edge (interior)" if e["kind"] == "straight edge" else e["kind"]


def kind_mode_stats(walks: list[dict]) -> tuple[list[list[object]], dict]:
    """Over boundary walks: per kind of piece, the number of support points, how many have a
    sticking contact, and the ranges of sticking / sliding / broken contacts per point. Also, for
    straight-edge interior points without a sticking contact: how close to an edge end they lie
    and the largest relative cone slack among their contacts."""
    acc: dict[str, list[tuple[int, int, int]]] = {}
    odd_t, odd_slack, corner_off, radii = [], [], [], []
    for w in walks:
        M = w["support"][1]
        for e in w["elements"]:
            kind = _kind(e)
            if kind == "corner (rounded)":
                radii.append(e["radius"])
            if kind == "corner (sharp)" and w["contacts"] is not None:
                # a corner held by one sticking contact should be that contact's projection
                for i in e["points"]:
                    c = M[i].split()
                    if c.count("St") == 1 and c.count("B") == len(c) - 1:
                        x = w["support"][0][i] - w["contacts"][c.index("St")]
                        corner_off.append(float(np.hypot(*x)))
            for j, i in enumerate(e["points"]):
                c = M[i].split()
                acc.setdefault(kind, []).append((c.count("St"), c.count("Sl"), c.count("B")))
                if kind == "straight edge (interior)" and "St" not in c:
                    odd_t.append(min(e["t"][j], 1 - e["t"][j]))
                    if w["slack"] is not None:
                        odd_slack.append(float(w["slack"][i].max()))
    rows = []
    for kind in KINDS:
        if kind not in acc:
            continue
        a = np.array(acc[kind])
        rows.append([kind, len(a), int(np.sum(a[:, 0] >= 1)), f"{a[:, 0].min()}..{a[:, 0].max()}",
                     f"{a[:, 1].min()}..{a[:, 1].max()}", f"{a[:, 2].min()}..{a[:, 2].max()}"])
    return rows, {"edge_t": odd_t, "edge_slack": odd_slack, "corner_off": corner_off, "radii": radii}


# ================================================================================ figure 1
def fig1_compute(seed: int) -> dict:
    st = terrain_stance(seed)
    ex = s3.cross_section(st, friction="exact", tol=FIGURE_TOL)
    if ex.status != "polygon":
        raise SystemExit(f"seed {seed}: the exact section is {ex.status}, not a bounded polygon")
    ins = s3.cross_section(st, edges=FIG_EDGES, cone="inscribed")
    cir = s3.cross_section(st, edges=FIG_EDGES, cone="circumscribed")
    comp = s3.compare_friction(st, edges=EDGES, tol=COMPARE_TOL)
    walk = boundary_walk(comp.exact, st)
    # nesting inscribed(N) ⊆ exact ⊆ circumscribed(N), checked against the certified bounds
    nest = nesting(st, comp.exact)
    return {"seed": seed, "stance": st, "exact": ex, "ins": ins, "cir": cir, "comp": comp, "walk": walk,
            "nest": nest, "support": s3.support_polygon(st)}


def nesting(st: s3.Stance, ex: s3.ExactSection, edges=EDGES) -> float:
    """The worst violation (m) of inscribed(N) ⊆ outer and inner ⊆ circumscribed(N) over ``edges``
    (0 when they nest; rounding-level positive values are harmless)."""
    worst = 0.0
    for N in edges:
        ins = s3.cross_section(st, edges=int(N), cone="inscribed")
        cir = s3.cross_section(st, edges=int(N), cone="circumscribed")
        if not ins.is_empty:
            worst = max(worst, float(np.max(_outside(ex.outer, ins.vertices))))
        worst = max(worst, float(np.max(_outside(cir, ex.inner.vertices))))
    return worst


def _outside(poly: ConvexPolygon, pts: np.ndarray) -> np.ndarray:
    """How far each point lies outside a bounded convex polygon (0 inside)."""
    V = poly.vertices
    E = np.roll(V, -1, axis=0) - V
    nrm = np.c_[E[:, 1], -E[:, 0]] / np.hypot(E[:, 0], E[:, 1])[:, None]
    return np.maximum(0.0, np.max(pts @ nrm.T - np.sum(nrm * V, axis=1), axis=1))


def mode_colors(patterns: list[str]) -> tuple[dict[str, object], dict[str, int]]:
    """A colour per mode pattern (most frequent first) and how many support points have it."""
    counts: dict[str, int] = {}
    for p in patterns:
        counts[p] = counts.get(p, 0) + 1
    order = sorted(counts, key=lambda p: (-counts[p], p))
    cmap = plt.get_cmap("tab10")
    skip = {2, 3}  # green and red are the polyhedral sections
    palette = [cmap(i) for i in range(10) if i not in skip] + [plt.get_cmap("Dark2")(i) for i in range(8)]
    return {p: palette[i % len(palette)] for i, p in enumerate(order)}, counts


def draw_sections(ax, r: dict, lw: float = 1.2, colors=None, dot: float = 6) -> None:
    """Support polygon, circumscribed and inscribed sections, the exact bounds, and the exact
    support points coloured by mode pattern (under the exact outline, so that it stays visible)."""
    ex, ins, cir = r["exact"], r["ins"], r["cir"]
    sp.draw_polygon(ax, cir, facecolor="tab:red", edgecolor="none", alpha=0.09, zorder=1)
    sp.draw_polygon(ax, ex.inner, facecolor="tab:blue", edgecolor="none", alpha=0.13, zorder=1.1)
    sp.draw_polygon(ax, r["support"], facecolor="none", edgecolor="0.35", ls="--", lw=1.0, alpha=1.0,
                    label="support polygon", zorder=2)
    sp.draw_polygon(ax, cir, facecolor="none", edgecolor="tab:red", lw=lw, alpha=1.0,
                    label=f"circumscribed {FIG_EDGES}-edge cones", zorder=3)
    sp.draw_polygon(ax, ins, facecolor="none", edgecolor="tab:green", lw=lw, alpha=1.0,
                    label=f"inscribed {FIG_EDGES}-edge cones", zorder=3)
    if colors:
        P, M, _, _ = ordered_support(ex)
        for pat, c in colors.items():
            sel = np.array([m == pat for m in M])
            if sel.any():
                ax.scatter(P[sel, 0], P[sel, 1], s=dot, color=c, zorder=4, linewidths=0)
    sp.draw_polygon(ax, ex.outer, facecolor="none", edgecolor="k", lw=lw * 0.8, alpha=1.0,
                    label="exact: outer bound", zorder=5)
    sp.draw_polygon(ax, ex.inner, facecolor="none", edgecolor="yellow", lw=lw * 0.45, ls=(0, (3, 3)),
                    alpha=1.0, label="exact: inner bound", zorder=6)


def fig1_draw(r: dict, report: Report, out: Path) -> dict:
    st, ex, ins, cir = r["stance"], r["exact"], r["ins"], r["cir"]
    M = ordered_support(ex)[1]
    colors, counts = mode_colors(M)
    xy = ex.from_world(st.positions)
    fig, axes = plt.subplots(1, 2, figsize=(14.5, 6.6), gridspec_kw={"width_ratios": [1.25, 1.0]})
    ax = axes[0]
    lo = np.minimum(cir.vertices.min(axis=0), xy.min(axis=0)) - 0.08
    hi = np.maximum(cir.vertices.max(axis=0), xy.max(axis=0)) + 0.08
    sp.setup(ax, (lo[0], hi[0]), (lo[1], hi[1]),
             f"(a) seed {r['seed']}: exact section, outer and inner bounds {ex.hausdorff_bound:.1e} m apart "
             f"(tol {FIGURE_TOL:g} m)")
    draw_sections(ax, r, colors=colors, dot=18)
    for i, (p, n) in enumerate(zip(xy, st.normals, strict=True)):
        ax.plot(*p, "o", color="k", ms=6, zorder=7)
        ax.annotate("", p + 0.25 * n[:2], p, arrowprops={"arrowstyle": "->", "color": "0.3", "lw": 1.0},
                    zorder=7)
        ax.annotate(f"$x_{{{i + 1}}}$ (z={st.positions[i, 2]:+.2f}, μ={st.mu[i]:.2f})", p,
                    textcoords="offset points", xytext=(6, -13), fontsize=8, zorder=8)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    # zoom where the two polyhedral sections are farthest apart (that is on a curved arc)
    ang = np.linspace(0, 2 * np.pi, 3600, endpoint=False)
    C = np.c_[np.cos(ang), np.sin(ang)]
    gap = cir.vertices @ C.T
    gap = gap.max(axis=0) - (ins.vertices @ C.T).max(axis=0)
    c = C[int(np.argmax(gap))]
    centre = ex.inner.vertices[int(np.argmax(ex.inner.vertices @ c))]
    half = 2.2 * float(gap.max())
    box = Rectangle(centre - half, 2 * half, 2 * half, fill=False, ec="tab:purple", lw=1.2, zorder=9)
    ax.add_patch(box)
    ax.annotate("(b)", centre + half, color="tab:purple", fontsize=9, xytext=(2, 2),
                textcoords="offset points")
    ax.plot([], [], "o", color="k", ms=6, label="contact (x, y); arrow: horizontal part of the normal")
    ax.legend(loc="upper left", fontsize=7.5, framealpha=0.9)
    ax = axes[1]
    sp.setup(ax, (centre[0] - half, centre[0] + half), (centre[1] - half, centre[1] + half),
             f"(b) zoom: inscribed({FIG_EDGES}) ⊂ exact ⊂ circumscribed({FIG_EDGES})")
    draw_sections(ax, r, lw=1.8, colors=colors, dot=22)
    ax.set_xlabel("x [m]")
    from matplotlib.lines import Line2D

    mode_handles = [Line2D([], [], ls="", marker="o", color=colors[p], label=f"{p}  ({counts[p]})")
                    for p in colors]
    leg = ax.legend(handles=mode_handles, loc="center left", bbox_to_anchor=(1.02, 0.5), fontsize=8,
                    title="contact modes x1 x2 x3 x4 at\nthe exact support points\n(Sl sliding, "
                          "St sticking,\nB broken; count)", title_fontsize=8)
    leg.get_title().set_multialignment("left")
    fig.tight_layout()
    report.figure(fig, out, "exact_vs_polyhedral.png",
                  f"Seed-{r['seed']} 4-contact stance: the exact section (outer and inner bounds, "
                  f"{ex.hausdorff_bound:.1e} m apart), the inscribed and circumscribed {FIG_EDGES}-edge "
                  "polyhedral sections, the support polygon and the contacts; the exact support points are "
                  "coloured by their contact-mode pattern. (b) zooms where the polyhedral sections are "
                  "farthest apart.")
    return {"zoom_centre": centre, "zoom_half": half, "gap8": float(gap.max())}


# ================================================================================ convergence
def convergence_compute(seeds) -> dict:
    rows, comps, skipped, flat, walks, nests = [], [], [], [], [], []
    for seed in tqdm(list(seeds), desc="random stances", leave=False, disable=not sys.stderr.isatty()):
        st = terrain_stance(seed)
        try:
            comp = s3.compare_friction(st, edges=EDGES, tol=COMPARE_TOL)
        except StanceError as err:
            skipped.append((seed, str(err)))
            continue
        walks.append(boundary_walk(comp.exact, st))
        nests.append(nesting(st, comp.exact))
        try:
            ei, ec = comp.exponents()
        except StanceError:  # no distance above 10 x the bound: polyhedral already exact
            cones = (("inscribed", comp.inscribed_hausdorff), ("circumscribed", comp.circumscribed_hausdorff))
            far = [f"{cone}({N}) by {d:.1e} m" for cone, ds in cones
                   for N, d in zip(EDGES, ds, strict=True) if d > 10 * comp.bound]
            vertical = bool(np.all(np.arccos(st.normals[:, 2]) <= np.arctan(st.mu)))
            flat.append((seed, comp.exact.inner.hausdorff(s3.support_polygon(st)), far, comp.bound, vertical))
            continue
        comps.append((seed, comp))
        tail = np.array(EDGES) >= TAIL_N
        slope = [float(np.polyfit(np.log(np.array(EDGES)[tail]), np.log(d[tail]), 1)[0])
                 for d in (comp.inscribed_hausdorff, comp.circumscribed_hausdorff)]
        scaled = np.r_[comp.inscribed_hausdorff, comp.circumscribed_hausdorff] * np.tile(EDGES, 2) ** 2.0
        rows.append({"seed": seed, "ins": ei, "cir": ec, "ins_tail": slope[0], "cir_tail": slope[1],
                     "n2d": (float(scaled.min()), float(scaled.max())),
                     "area": comp.exact.area,
                     "d8i": float(comp.inscribed_hausdorff[list(EDGES).index(8)]),
                     "d8c": float(comp.circumscribed_hausdorff[list(EDGES).index(8)]),
                     "d128i": float(comp.inscribed_hausdorff[-1]),
                     "d128c": float(comp.circumscribed_hausdorff[-1]),
                     "bound": comp.bound, "solves": comp.exact.stats["solves"]})
    return {"seeds": list(seeds), "rows": rows, "comps": comps, "skipped": skipped, "flat": flat,
            "walks": walks, "nest": max(nests) if nests else 0.0,
            "doubling": doubling_rise([c for _, c in comps])}


def doubling_rise(comps) -> float:
    """The largest increase of a Hausdorff distance from N to 2N (the N-edge cones' edges are among
    the 2N-edge ones', so the inscribed sections grow and the circumscribed ones shrink with
    doubling, and each distance can only fall): 0 if none rises."""
    pos = {N: j for j, N in enumerate(EDGES)}
    worst = 0.0
    for c in comps:
        for d in (c.inscribed_hausdorff, c.circumscribed_hausdorff):
            for N, j in pos.items():
                if 2 * N in pos:
                    worst = max(worst, float(d[pos[2 * N]] - d[j]))
    return worst


def convergence_draw(res: dict, report: Report, out: Path) -> None:
    fig, ax = plt.subplots(figsize=(7.2, 5.6))
    N = np.array(EDGES, dtype=float)
    for j, (_, comp) in enumerate(res["comps"]):
        ax.loglog(N, comp.inscribed_hausdorff, "-o", color="tab:green", ms=3, lw=1, alpha=0.75,
                  label="inscribed" if j == 0 else None)
        ax.loglog(N, comp.circumscribed_hausdorff, "--s", color="tab:red", ms=3, lw=1, alpha=0.75,
                  label="circumscribed" if j == 0 else None)
    ei = np.array([r["ins"] for r in res["rows"]])
    ec = np.array([r["cir"] for r in res["rows"]])
    allv = np.concatenate([c.inscribed_hausdorff for _, c in res["comps"]]
                          + [c.circumscribed_hausdorff for _, c in res["comps"]])
    ref0 = float(np.exp(np.median(np.log(allv[np.isfinite(allv) & (allv > 0)])))) if len(allv) else 1e-3
    ref = ref0 * (N / np.sqrt(N[0] * N[-1])) ** -2.0
    ax.loglog(N, ref, ":", color="k", lw=1.5, label="slope −2 reference")
    bound = max(r["bound"] for r in res["rows"]) if res["rows"] else COMPARE_TOL
    ax.axhline(10 * bound, color="0.5", lw=0.8, ls="-.",
               label=f"10 × exact bound ({10 * bound:.0e} m, fit floor)")
    ax.set_xlabel("cone edges N")
    ax.set_ylabel("Hausdorff distance to the exact section [m]")
    if len(ei):
        txt = (f"fitted exponents over {len(ei)} stances\n"
               f"inscribed: median {np.median(ei):.3f}, range [{ei.min():.3f}, {ei.max():.3f}]\n"
               f"circumscribed: median {np.median(ec):.3f}, range [{ec.min():.3f}, {ec.max():.3f}]")
        ax.text(0.03, 0.10, txt, transform=ax.transAxes, fontsize=8, va="bottom",
                bbox={"fc": "white", "ec": "0.7", "alpha": 0.9})
    extra = []
    if res["skipped"]:
        extra.append(f"{len(res['skipped'])} skipped (exact section not a bounded polygon)")
    if res["flat"]:
        extra.append(f"{len(res['flat'])} not fitted (no curved arc, see results.md)")
    ax.set_title(f"Polyhedral → exact: Hausdorff distance vs N, {len(res['comps'])} random stances"
                 + ("\n" + "; ".join(extra) if extra else ""), fontsize=10)
    ax.set_xticks(N)
    ax.set_xticklabels([str(int(n)) for n in N])
    ax.minorticks_off()
    ax.grid(alpha=0.25, which="both")
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    report.figure(fig, out, "convergence.png",
                  "Hausdorff distance of the inscribed and circumscribed N-edge sections to the exact one "
                  f"(tol {COMPARE_TOL:g} m), N = {EDGES[0]}..{EDGES[-1]}, with the fitted log-log slopes.")


# ================================================================================ timings
def timings(st: s3.Stance) -> list[dict]:
    s3.cross_section(st, friction="exact", tol=1e-3)  # load the compiled kernels
    out = []
    for tol in TIMING_TOLS:
        ts = []
        for _ in range(TIMING_REPEATS):
            t0 = time.perf_counter()
            ex = s3.cross_section(st, friction="exact", tol=tol)
            ts.append(time.perf_counter() - t0)
        out.append({"what": f"exact, tol {tol:g} m", "ms": 1e3 * float(np.median(ts)),
                    "min_ms": 1e3 * float(np.min(ts)), "solves": ex.stats["solves"],
                    "rounds": ex.stats["rounds"], "newton": ex.stats["newton_steps"],
                    "bound": ex.hausdorff_bound, "inner_vertices": len(ex.inner.vertices)})
    for N in (8, 128):
        ts = []
        for _ in range(TIMING_REPEATS):
            t0 = time.perf_counter()
            poly = s3.cross_section(st, edges=N, cone="inscribed")
            ts.append(time.perf_counter() - t0)
        out.append({"what": f"polyhedral, inscribed {N} edges (shadow)", "ms": 1e3 * float(np.median(ts)),
                    "min_ms": 1e3 * float(np.min(ts)), "solves": "", "rounds": "",
                    "newton": f"{poly.stats.get('pivots', '')} pivots", "bound": 0.0,
                    "inner_vertices": len(poly.vertices)})
    return out


def write_timings(times: list[dict], runtime: float, seed: int, out: Path) -> Path:
    """The run's timings, in ``timings.md`` (untracked: they differ from run to run)."""
    rows = [[t["what"], f"{t['ms']:.2f}", f"{t['min_ms']:.2f}", t["solves"]] for t in times]
    path = out / "timings.md"
    path.write_text(f"# Timings of the last run of papers/exact_cones/run.py ({runtime:.1f} s)\n\n"
                    f"Seed {seed}, median of {TIMING_REPEATS} runs after a warm-up.\n\n"
                    + table(["computation", "median ms", "min ms", "support solves"], rows))
    return path


# ================================================================================ results.md
def _share(a: int, b: int) -> str:
    return "all" if a == b else ("none" if a == 0 else f"{a} of {b}")


def mode_findings(stats: list[list[object]], odd: dict) -> str:
    """Sentences stating, from the counts, which modes make which boundary pieces."""
    by = {r[0]: r for r in stats}
    lines = []

    def counts(r) -> str:
        return f"sticking contacts {r[3]}, sliding {r[4]}, broken {r[5]} per point"

    for kind, what in (("corner (sharp)", "Sharp corners (all their directions give one point)"),
                       ("corner (rounded)", "Rounded corners (≥ 1° turned within a mean radius below 1e-3 of "
                                            "the diameter)"),
                       ("curved arc", "Curved arcs"), ("transition", "Transition points (between two arc "
                                                                      "patterns)")):
        if kind in by:
            r = by[kind]
            lines.append(f"- **{what}**, {r[1]} support points: {_share(r[2], r[1])} with a sticking "
                         f"contact; {counts(r)}.")
    if odd["corner_off"]:
        lines.append(f"- The {len(odd['corner_off'])} sharp-corner points held by one sticking contact lie "
                     f"within {max(odd['corner_off']):.1e} m of that contact's projection (a single contact "
                     "force balances gravity only with the CoM straight above the contact).")
    if odd["radii"]:
        lo, hi = min(odd["radii"]), max(odd["radii"])
        lines.append(f"- The rounded corners have mean radii {lo:.1e}…{hi:.1e} m.")
    if "straight edge (interior)" in by:
        r = by["straight edge (interior)"]
        line = (f"- **Straight-edge interiors** (directions at an edge's normal), {r[1]} support points: "
                f"{_share(r[2], r[1])} with a sticking contact; {counts(r)}.")
        if odd["edge_t"]:
            line += (f" The {len(odd['edge_t'])} without one lie within {100 * max(odd['edge_t']):.2f} % "
                     "of the edge's length from an end")
            if odd["edge_slack"]:
                line += (f", where the contact that sticks along the edge has a cone slack of at most "
                         f"{max(odd['edge_slack']):.1e} of the largest force (below the 1e-3 of `MODE_EPS`, "
                         "so it is labelled sliding: it is about to slide, which is what ends the edge)")
            line += "."
        lines.append(line)
    return "\n".join(lines) + "\n"


def write_results(report: Report, f1: dict, conv: dict, times: list[dict], runtime: float, out: Path) -> Path:
    st, comp, walk = f1["stance"], f1["comp"], f1["walk"]
    ex = comp.exact
    ei_fig, ec_fig = comp.exponents()
    parts = [
        "# Exact Coulomb cones vs polyhedral cones: results\n",
        "Generated by `papers/exact_cones/run.py`; every number below is computed by "
        "`stance3d` (`cross_section(friction=\"exact\")`, `cross_section(edges=N, cone=...)`, "
        "`compare_friction`, `support_polygon`). Stances: "
        f"{K} contacts, (x, y) uniform in [-{HALF_WIDTH}, {HALF_WIDTH}]² m, heights in "
        f"[-{HEIGHT}, {HEIGHT}] m, normals tilted up to {TILT_MAX:g}° (uniform tilt and azimuth), "
        f"μ uniform in [{MU_RANGE[0]}, {MU_RANGE[1]}], `numpy.random.default_rng(seed)`. Section "
        "coordinates are world (x, y) (gravity along -z).\n",
    ]
    # --- figure stance
    both = ex.inner.intersection(f1["support"]).area
    ins8 = f1["ins"]
    cir8 = f1["cir"]
    parts.append(f"## The figure-1 stance (seed {f1['seed']})\n\n" + describe_stance(st) + "\n"
                 + table(["quantity", "value"], [
                     ["exact section status", ex.status],
                     ["exact area (mean of inner and outer), m²", ex.area],
                     ["exact inner / outer area, m²", f"{ex.inner.area:.9f} / {ex.outer.area:.9f}"],
                     ["certified Hausdorff bound (tol 1e-8), m", ex.hausdorff_bound],
                     ["support solves / rounds", f"{ex.stats['solves']} / {ex.stats['rounds']}"],
                     ["support polygon area, m²", f1["support"].area],
                     ["exact section area outside the support polygon / support polygon area outside the "
                      "exact section, m²", f"{ex.inner.area - both:.6f} / {f1['support'].area - both:.6f}"],
                     ["farthest exact-section point outside the support polygon, m",
                      max(float(f1["support"].distance(v)) for v in ex.inner.vertices)],
                     ["distance of each contact's projection from the exact section, m",
                      ", ".join(f"x{i + 1}: {fmt(float(ex.inner.distance(p)))}"
                                for i, p in enumerate(ex.from_world(st.positions)))],
                     [f"inscribed({FIG_EDGES}) / circumscribed({FIG_EDGES}) area, m²",
                      f"{ins8.area:.6f} / {cir8.area:.6f}"],
                     [f"largest support gap circumscribed({FIG_EDGES}) - inscribed({FIG_EDGES}), m",
                      f1["zoom"]["gap8"]],
                     ["worst nesting violation inscribed(N) ⊆ outer, inner ⊆ circumscribed(N), N = 4..128, m",
                      f1["nest"]],
                 ]))
    parts.append("### compare_friction (tol 1e-8)\n\n" + comp.to_markdown()
                 + f"\nFitted exponents of this stance (`exponents()`): inscribed {ei_fig:.3f}, "
                 f"circumscribed {ec_fig:.3f}.\n")
    # --- convergence
    rows = conv["rows"]
    ei = np.array([r["ins"] for r in rows])
    ec = np.array([r["cir"] for r in rows])
    ti = np.array([r["ins_tail"] for r in rows])
    tc = np.array([r["cir_tail"] for r in rows])
    body = [[r["seed"], f"{r['ins']:.3f}", f"{r['cir']:.3f}", f"{r['ins_tail']:.3f}", f"{r['cir_tail']:.3f}",
             f"{r['n2d'][0]:.3f}..{r['n2d'][1]:.3f}", r["d8i"], r["d8c"], r["d128i"], r["d128c"], r["area"],
             r["solves"]] for r in rows]
    if len(rows):
        body.append(["**median**", f"**{np.median(ei):.3f}**", f"**{np.median(ec):.3f}**",
                     f"{np.median(ti):.3f}", f"{np.median(tc):.3f}", "",
                     float(np.median([r["d8i"] for r in rows])), float(np.median([r["d8c"] for r in rows])),
                     float(np.median([r["d128i"] for r in rows])),
                     float(np.median([r["d128c"] for r in rows])),
                     "", ""])
        body.append(["range", f"[{ei.min():.3f}, {ei.max():.3f}]", f"[{ec.min():.3f}, {ec.max():.3f}]",
                     f"[{ti.min():.3f}, {ti.max():.3f}]", f"[{tc.min():.3f}, {tc.max():.3f}]",
                     f"{min(r['n2d'][0] for r in rows):.3f}..{max(r['n2d'][1] for r in rows):.3f}",
                     "", "", "", "", "", ""])
    seeds = conv["seeds"]
    note = [f"Seeds {seeds[0]}..{seeds[-1]} ({len(seeds)} stances): {len(rows)} fitted"]
    if conv["skipped"]:
        note.append(f"{len(conv['skipped'])} skipped because the exact section is not a bounded polygon "
                    f"(seeds {', '.join(str(s) for s, _ in conv['skipped'])})")
    if conv["flat"]:
        flat = conv["flat"]
        far = [f"seed {f[0]}: {x}" for f in flat for x in f[2]]
        note.append(f"{len(flat)} not fitted because fewer than two distances exceed 10 × the exact bound "
                    f"(seeds {', '.join(str(f[0]) for f in flat)}): there the exact section has no curved "
                    f"arc, it is the support polygon to {max(f[1] for f in flat):.1e} m (the vertical is "
                    f"inside every contact's cone: {_share(sum(f[4] for f in flat), len(flat))} of these "
                    "stances), "
                    "and the polyhedral sections are exact to "
                    f"{10 * max(f[3] for f in flat):.0e} m for every N"
                    + (f" except {', '.join(far)}" if far else ""))
    parts.append("## Convergence: Hausdorff distance vs N\n\n"
                 f"`compare_friction(st, edges={EDGES}, tol={COMPARE_TOL:g})` per stance; the exponent is "
                 "the least-squares slope of log d_H against log N over the distances above 10 × the exact "
                 f"bound (`FrictionComparison.exponents()`); the N ≥ {TAIL_N} columns fit only "
                 f"N = {', '.join(str(N) for N in EDGES if N >= TAIL_N)} (the asymptotic slope, without the "
                 "coarse cones); N² d_H is over both cones and all N: it stays bounded (d_H = O(1/N²)) but "
                 "swings by a factor of a few from one N to the next, which scatters the fitted slopes "
                 "(presumably where the N cone edges happen to sit against the sliding directions at the "
                 "worst point).\n\n"
                 + table(["seed", "inscribed exponent", "circumscribed exponent",
                          f"inscribed, N ≥ {TAIL_N}", f"circumscribed, N ≥ {TAIL_N}", "N² d_H (m), all N",
                          "d_H ins(8) (m)",
                          "d_H circ(8) (m)", "d_H ins(128) (m)", "d_H circ(128) (m)", "exact area (m²)",
                          "exact solves"], body)
                 + "\n" + "; ".join(note) + ". Largest rise of a distance from N to 2N (it can only fall): "
                 f"{conv['doubling']:.1e} m. Worst nesting violation over these stances and all N: "
                 f"{conv['nest']:.1e} m.\n")
    # --- timings
    # the milliseconds change from run to run: they go to the untracked timings.md (write_timings),
    # the work done (solves, rounds, steps) stays here
    trows = [[t["what"], t["solves"], t["rounds"], t["newton"], t["bound"], t["inner_vertices"]]
             for t in times]
    parts.append(f"## Work per section (seed {f1['seed']}; the times of the last run are in the untracked "
                 "`timings.md`, measured ones in `benchmarks/`)\n\n"
                 + table(["computation", "support solves", "rounds", "Newton steps", "certified bound (m)",
                          "vertices"], trows))
    # --- mode arcs
    stats_fig, _ = kind_mode_stats([walk])
    stats_all, odd = kind_mode_stats([walk, *conv["walks"]])
    parts.append(
        f"## Contact modes along the exact boundary (seed {f1['seed']}, tol {COMPARE_TOL:g})\n\n"
        f"{walk['points']} certified support points (merged into {walk['sites']} distinct sites), walked "
        "counter-clockwise in the order of their directions. Modes are those of `ExactSection.modes` "
        "(contacts x1..x4; Sl sliding = on the cone surface, St sticking = strictly inside, B broken = "
        "force below 1e-3 of the largest). The geometry is read from the points alone (see "
        "`boundary_walk`): a chord that the certified band forces to be straight to a curvature radius "
        f"above {STRAIGHT_RADIUS:g} × the diameter ({STRAIGHT_RADIUS * walk['diameter']:.0f} m here) is a "
        "straight edge; the rest is split into runs of equal mode pattern (length = polyline length, turn = "
        "range of the run's support directions, i.e. of its outward normals); a run that turns ≥ 1° with a "
        f"mean radius below {CORNER_RADIUS:g} × the diameter is a (rounded) corner. Points at a straight "
        "edge's ends belong to the corner or arc there; an edge's interior points are those of directions "
        "that hit its normal.\n\n"
        + table(["#", "piece", "mode pattern (x1 x2 x3 x4)", "support points", "length (m)", "turn (deg)",
                 "note"], walk_rows(walk))
        + f"\nThe pieces' turns add up to {np.degrees(walk['total_turn']):.2f}° (a closed convex curve turns "
        "360°; the remainder is the angle between the last direction of one run and the first of the next).\n"
        + "\nModes by kind of boundary piece, this stance:\n\n"
        + table(["piece", "support points", "with a sticking contact", "sticking", "sliding", "broken"],
                stats_fig)
        + f"\nand over this stance plus the {len(conv['walks'])} random stances of the convergence study:\n\n"
        + table(["piece", "support points", "with a sticking contact", "sticking", "sliding", "broken"],
                stats_all)
        + "\n" + mode_findings(stats_all, odd))
    parts.append("## Figures\n\n" + "\n".join(f"- `{n}`: {c}" for n, c in report.figures) + "\n")
    path = out / "results.md"
    path.write_text("\n".join(parts))
    return path


# ================================================================================ main
def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=HERE / "results", help="output directory")
    args = parser.parse_args(argv)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    report = Report()

    f1 = fig1_compute(FIG_SEED)
    f1["zoom"] = fig1_draw(f1, report, out)
    conv = convergence_compute(RANDOM_SEEDS)
    convergence_draw(conv, report, out)
    times = timings(f1["stance"])
    runtime = time.perf_counter() - t0
    path = write_results(report, f1, conv, times, runtime, out)
    write_timings(times, runtime, f1["seed"], out)

    ei = np.array([r["ins"] for r in conv["rows"]])
    ec = np.array([r["cir"] for r in conv["rows"]])
    comp = f1["comp"]
    print("Exact Coulomb cones vs polyhedral cones (stance3d)")
    print(f"  seed {FIG_SEED}: exact section {comp.exact.status}, area {comp.exact.area:.6f} m^2, "
          f"bound {comp.exact.hausdorff_bound:.1e} m; exponents inscribed/circumscribed "
          f"{comp.exponents()[0]:.3f}/{comp.exponents()[1]:.3f}")
    print(f"  convergence over {len(ei)} stances ({len(conv['skipped'])} skipped, {len(conv['flat'])} "
          f"without curved arcs): inscribed median {np.median(ei):.3f} [{ei.min():.3f}, {ei.max():.3f}], "
          f"circumscribed median {np.median(ec):.3f} [{ec.min():.3f}, {ec.max():.3f}]")
    print("  exact section timings: " + ", ".join(f"{t['what'].split(', ')[1]}: {t['ms']:.1f} ms "
                                                  f"({t['solves']} solves)"
                                                  for t in times[:len(TIMING_TOLS)]))
    kinds: dict[str, int] = {}
    for e in f1["walk"]["elements"]:
        kinds[e["kind"]] = kinds.get(e["kind"], 0) + 1
    print(f"  boundary of seed {FIG_SEED}: " + ", ".join(f"{v} {k}" for k, v in kinds.items()))
    worst = max(f1["nest"], conv["nest"])
    print(f"  nesting inscribed ⊆ exact ⊆ circumscribed: worst violation {worst:.1e} m")
    print(f"  wrote {len(report.figures)} figures and {path.name} to {out}  ({runtime:.1f} s)")


if __name__ == "__main__":
    main()
