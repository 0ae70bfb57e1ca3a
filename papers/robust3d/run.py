"""The paper's height insight in 3D: robust equilibrium regions of wrench neighbourhoods.

Or & Rimon's conclusion names as its first open problem "the robust equilibrium region associated
with a wrench neighborhood centered on the gravitational wrench" in 3D. ``stance3d.robust_region``
computes it (the intersection of the vertex wrenches' prisms); this script shows what it says:

1. On uneven-terrain stances and on a quadruped (Solo-12 on a 20 deg slope, from ``robots``),
   how the highest robust CoM falls as the wrench box ``p in [-kappa, kappa]^2``,
   ``q in [-kappa/2, kappa/2]^3`` grows (figure ``height.png``).
2. Slices of one robust region at several heights (figure ``slices.png``): they shrink to the
   top, where the region ends.
3. Planar stances (contacts and normals in the x-z plane, W in that plane): the 3D region's
   highest point against stance2d's Theorem 2 parallelogram's, for polyhedral and exact cones.
4. At the quadruped's own CoM: how much larger the disturbances may be (``disturbance_scale``)
   and how large an extra force it resists (``force_margin``).

Writes PNG figures and ``results.md`` into ``results/`` next to this file (or ``--out DIR``).

    .venv/bin/python papers/robust3d/run.py          # about a minute
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import stance2d
import stance3d as s3

HERE = Path(__file__).resolve().parent
# byte-stable tracked results: PNGs without the matplotlib version, a fixed SVG id salt, and the
# run time in the untracked timings.md
plt.rcParams["svg.hashsalt"] = "stancelab"
SAVE = {"metadata": {"Software": None}}
KAPPAS = np.round(np.linspace(0.01, 0.2, 20), 3)
TERRAIN_SEEDS = (1, 2, 3, 4)
PLANAR = [  # (x, z, tilt towards +x in deg, mu)
    [(0.0, 0.0, 10.0, 0.5), (1.0, 0.3, -20.0, 0.6), (0.4, 0.8, 80.0, 0.4)],
    [(0.0, 0.0, 0.0, 0.6), (0.8, 0.0, 0.0, 0.6)],
    [(-0.3, 0.1, 15.0, 0.7), (0.3, -0.1, -25.0, 0.5), (0.0, 0.4, 60.0, 0.8), (0.6, 0.5, -70.0, 0.6)],
]


def box(kappa: float, weight: float = 1.0) -> s3.WrenchSet:
    return s3.WrenchSet.box(p=((-kappa, kappa),) * 2, q=((-kappa / 2, kappa / 2),) * 3, weight=weight)


def terrain_stance(seed: int, k: int = 4) -> s3.Stance:
    rng = np.random.default_rng(seed)
    while True:
        xy = rng.uniform(-0.4, 0.4, (k, 2))
        if (np.linalg.norm(xy[:, None] - xy[None], axis=2) + np.eye(k)).min() >= 0.2:
            break
    tilt, az = np.radians(rng.uniform(0, 25, k)), rng.uniform(-np.pi, np.pi, k)
    nor = np.column_stack([np.sin(tilt) * np.cos(az), np.sin(tilt) * np.sin(az), np.cos(tilt)])
    pos = np.column_stack([xy, rng.uniform(-0.1, 0.1, k)])
    return s3.Stance.from_arrays(pos, nor, rng.uniform(0.5, 0.9, k))


def quadruped():
    try:
        import robots

        body = robots.lump("solo12", terrain="slope:20")
        return body.stance, np.asarray(body.com), float(body.mass), "Solo-12 on a 20 deg slope (robots.lump)"
    except Exception as exc:  # the robot models are an optional extra
        return None, None, None, f"robots unavailable ({type(exc).__name__}: {exc})"


def heights(stance: s3.Stance) -> list[float]:
    out = []
    for kappa in KAPPAS:
        R = s3.robust_region(stance, box(kappa))
        out.append(R.max_height()[1] if not R.is_empty else -np.inf)
    return out


def planar_pair(rows):
    s2 = stance2d.Stance([stance2d.Contact((x, z), (math.sin(math.radians(t)), math.cos(math.radians(t))), mu)
                          for x, z, t, mu in rows])
    s3d = s3.Stance([s3.Contact((x, 0.0, z), (math.sin(math.radians(t)), 0.0, math.cos(math.radians(t))), mu)
                     for x, z, t, mu in rows])
    return s2, s3d


def table(header, rows) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(x) for x in r) + " |" for r in rows]
    return "\n".join(out)


def fmt(x: float, spec: str = ".4f") -> str:
    if x == -np.inf:
        return "empty"
    return "inf" if x == np.inf else format(x, spec)


def readme_picture(out: Path) -> None:
    """The README's five-line example: the uneven-ground stance, the box of p = +-0.1, q = +-0.05
    (32 vertex wrenches); a side view of the region and its slices."""
    feet = np.array([[0.35, 0.25, 0.2], [0.35, -0.25, 0.1], [-0.35, 0.25, 0.0], [-0.35, -0.25, 0.05]])
    normals = np.array([[-0.47, -0.17, 0.87], [-0.43, 0.25, 0.87], [0.22, -0.13, 0.97], [0.09, 0.15, 0.98]])
    stance = s3.Stance.from_arrays(feet, normals, mu=0.4)
    W = s3.WrenchSet.box(p=((-0.1, 0.1), (-0.1, 0.1)), q=((-0.05, 0.05),) * 3)
    R = s3.robust_region(stance, W)
    mesh = R.outer.to_trimesh()
    fig = plt.figure(figsize=(10, 4.6))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.plot_trisurf(mesh.vertices[:, 0], mesh.vertices[:, 1], mesh.vertices[:, 2], triangles=mesh.faces,
                    color="tab:blue", alpha=0.35, edgecolor="k", linewidth=0.2)
    ax.scatter(*feet.T, color="k", marker="^", s=30)
    top, h = R.max_height()
    ax.scatter(*top, color="r", marker="*", s=80)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(f"robust region: {R.status}, top at z = {h:.2f} m")
    ax2 = fig.add_subplot(1, 2, 2)
    from stance2d import plot as sp

    ax2.set_xlim(-0.5, 0.5)
    ax2.set_ylim(-0.45, 0.45)
    sp.draw_polygon(ax2, s3.cross_section(stance), facecolor="0.85", edgecolor="0.4", alpha=1.0,
                    label="nominal section (gravity only)")
    bottom = -R.outer.support((0, 0, -1))
    cmap = plt.get_cmap("viridis")
    zs = np.linspace(bottom, h, 6)[1:-1]
    for i, z in enumerate(zs):
        sp.draw_polygon(ax2, R.slice(z), facecolor=cmap(i / len(zs)), edgecolor="k", alpha=0.4,
                        label=f"slice z = {z:.2f} m")
    ax2.plot(*feet[:, :2].T, "k^")
    ax2.set_aspect("equal")
    ax2.legend(fontsize=7, loc="lower right")
    ax2.set_title("horizontal slices")
    fig.subplots_adjust(wspace=0.35)
    fig.savefig(out / "readme_example.png", dpi=110, bbox_inches="tight", **SAVE)
    plt.close(fig)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=HERE / "results")
    args = ap.parse_args(argv)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    md = ["# Robust 3D regions: results", "", "Generated by `papers/robust3d/run.py`. Wrench box: p in "
          "[-kappa, kappa]^2, q in [-kappa/2, kappa/2]^3 (32 vertex wrenches), polyhedral cones of 8 "
          "edges unless said otherwise.", ""]

    # ---------------------------------------------------------------- 1. height against kappa
    stances = {f"terrain {s}": terrain_stance(s) for s in TERRAIN_SEEDS}
    quad, com, mass, quad_note = quadruped()
    if quad is not None:
        stances["Solo-12, slope 20 deg"] = quad
    curves = {name: heights(st) for name, st in stances.items()}
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for name, h in curves.items():
        h = np.array(h)
        ok = np.isfinite(h)
        ax.plot(KAPPAS[ok], h[ok], "o-", ms=3, label=name)
    ax.set_xlabel("kappa (box half-width in p; q half-width kappa/2 m)")
    ax.set_ylabel("highest robust CoM height (m)")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.savefig(out / "height.png", dpi=120, bbox_inches="tight", **SAVE)
    plt.close(fig)
    shown = KAPPAS[::3]
    md += ["## 1. The highest robust CoM against the box size", "", f"Quadruped: {quad_note}.", "",
           "![height](height.png)", "",
           table(["stance"] + [f"kappa {k:g}" for k in shown],
                 [[n] + [fmt(h[i]) for i in range(0, len(KAPPAS), 3)] for n, h in curves.items()]), "",
           "Heights in metres (world z); `empty`: no CoM holds the whole box.", ""]
    # the largest box a CoM survives: emptiness is monotone in kappa, so bisect it
    last = []
    for n, st_ in stances.items():
        lo, hi = 0.0, 1.0
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if not s3.robust_region(st_, box(mid)).is_empty else (lo, mid)
        last.append([n, f"{lo:.4f}", fmt(s3.robust_region(st_, box(lo)).max_height()[1], ".4f")])
    md += ["The largest kappa for which some CoM holds the whole box (bisection, 30 steps; the region",
           "shrinks to a point or a segment there) and the height of that last robust CoM:", "",
           table(["stance", "largest kappa", "its robust CoM height (m)"], last), ""]

    # ---------------------------------------------------------------- 2. slices
    name = "terrain 1"
    st = stances[name]
    kappa = 0.1
    R = s3.robust_region(st, box(kappa))
    bottom = -R.outer.support((0, 0, -1))
    top = R.max_height()[1]
    zs = np.linspace(bottom, top, 7)[1:-1]
    nominal = s3.cross_section(st)
    fig, ax = plt.subplots(figsize=(5.5, 5.0))
    from stance2d import plot as sp

    ax.set_xlim(-0.6, 0.6)
    ax.set_ylim(-0.6, 0.6)
    sp.draw_polygon(ax, nominal, facecolor="0.85", edgecolor="0.4", alpha=1.0, label="nominal section")
    cmap = plt.get_cmap("viridis")
    rows = []
    for i, z in enumerate(zs):
        sl = R.slice(z)
        sp.draw_polygon(ax, sl, facecolor=cmap(i / len(zs)), edgecolor="k", alpha=0.35,
                        label=f"z = {z:.2f} m")
        rows.append([f"{z:.3f}", f"{sl.area:.4f}", len(sl.vertices)])
    ax.plot(*st.positions[:, :2].T, "k^", label="contacts")
    ax.plot(*R.max_height()[0][:2], "r*", ms=12, label=f"top, z = {top:.2f} m")
    ax.set_aspect("equal")
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title(f"{name}: slices of the robust region, kappa = {kappa}")
    fig.savefig(out / "slices.png", dpi=120, bbox_inches="tight", **SAVE)
    plt.close(fig)
    md += [f"## 2. Slices of one robust region ({name}, kappa = {kappa})", "",
           f"The region is a polytope with {len(R.outer.vertices)} vertices and {len(R.outer.A)} facets, "
           f"from z = {bottom:.3f} m to its top z = {top:.3f} m; nominal section area "
           f"{nominal.area:.4f} m^2.", "", "![slices](slices.png)", "",
           table(["z (m)", "slice area (m^2)", "vertices"], rows), ""]

    # ---------------------------------------------------------------- 3. planar stances
    prow = []
    for i, rows_ in enumerate(PLANAR):
        s2, s3d = planar_pair(rows_)
        for kappa in (0.05, 0.15):
            kap, nu = (-kappa, kappa), (-kappa / 2, kappa / 2)
            R2 = stance2d.robust_region(s2, stance2d.WrenchBox(kap, nu))
            W = s3.WrenchSet.box(p=(kap, (0.0, 0.0)), q=((0.0, 0.0), (-nu[1], -nu[0]), (0.0, 0.0)))
            Rp = s3.robust_region(s3d, W)
            Re = s3.robust_region(s3d, W, friction="exact", tol=1e-6)
            h2 = R2.max_height() if not R2.is_empty else -np.inf
            hp = Rp.max_height()[1]
            hi, ho = Re.max_height()[1], Re.outer.max_height()[1]
            prow.append([f"planar {i + 1} ({len(rows_)} contacts)", kappa, fmt(h2, ".6f"), fmt(hp, ".6f"),
                         f"{abs(hp - h2):.1e}" if np.isfinite(h2) else "-",
                         f"[{fmt(hi, '.6f')}, {fmt(ho, '.6f')}]", f"{Re.hausdorff_bound:.1e}"])
    md += ["## 3. Planar stances beside Theorem 2", "",
           "Contacts and normals in the x-z plane, W = the 2D box [-kappa, kappa] x [-kappa/2, kappa/2] "
           "carried to 3D (p_x = p, q_y = -q). The 3D region is mirror-symmetric in y, so its top lies in "
           "the plane and equals the top of Theorem 2's parallelogram.", "",
           table(["stance", "kappa", "Theorem 2 top (m)", "3D polyhedral top (m)", "|difference|",
                  "3D exact top [inner, outer] (m)", "exact hausdorff_bound (m)"], prow), ""]

    # ---------------------------------------------------------------- 4. margins at the quadruped's CoM
    if quad is not None:
        weight = mass * 9.81
        mrows = []
        for kappa in (0.05, 0.1, 0.2):
            W = box(kappa, weight)
            ds = s3.disturbance_scale(quad, com, W)
            gens = np.diag([kappa * weight] * 2 + [0] + [kappa / 2 * weight] * 3)[[0, 1, 3, 4, 5]]
            Z = s3.WrenchSet.zonotope(W.nominal, gens)
            dz = s3.disturbance_scale(quad, com, Z)
            mrows.append([kappa, f"{ds.value:.4f}", f"{dz.value:.4f}", ds.status])
        fm = s3.force_margin(quad, com, wrench=s3.Wrench3((0.0, 0.0, -weight)))
        fm1 = s3.force_margin(quad, com)
        md += ["## 4. Margins at the quadruped's CoM", "",
               f"CoM {np.round(com, 4).tolist()} m, mass {mass:.3f} kg. disturbance_scale by the per-vertex "
               "LP and, for the same box written as a zonotope, by the contact wrench cone's facets (no "
               "vertex enumeration):", "",
               table(["kappa", "scale (LP)", "scale (zonotope, facets)", "status"], mrows), "",
               f"force_margin: {fm.value:.3f} N ({fm1.value:.4f} per unit weight), binding extra force "
               f"direction {np.round(fm.direction, 3).tolist()}.", ""]
    readme_picture(out)
    md += ["## 5. The README example", "", "![README example](readme_example.png)", ""]
    (out / "timings.md").write_text(f"papers/robust3d/run.py: {time.perf_counter() - t0:.0f} s\n")
    (out / "results.md").write_text("\n".join(md))
    print("\n".join(md))


if __name__ == "__main__":
    main()
