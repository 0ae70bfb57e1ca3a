"""How fast may a limb move, and at which CoM heights? The paper's insight on real robots.

A humanoid (talos) swings its left arm (seven joints) standing on both soles, in configurations
from stretched to crouched; a quadruped (anymal, go2) stands on three feet and swings the fourth
leg, on flat ground and on a 20 degree slope. For each: the largest joint acceleration the stance
holds (``stance3d.disturbance_scale`` of ``robots.limb_disturbance(qdd=1)``, so ``s*`` rad/s^2 on
every joint at once, qd = 0) against the CoM height, and the highest robust CoM
(``RobustRegion3.max_height``) against the acceleration bound -- set beside the 2D Theorem 2
height bound (``stance2d.robust_region``) of the sagittal (x-z) stance and the wrench box that
bounds the projected disturbance.

    .venv/bin/python papers/limb_motion/run.py [--out DIR] [--quick]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

import robots
import stance2d
import stance3d
from robots.limbs import limb_joints

HERE = Path(__file__).resolve().parent
QDDS = (1.0, 2.0, 5.0, 10.0, 20.0, 50.0)


def scale_at(body, W, com) -> float:
    """s* by the per-vertex LP (cdd's cone facets fail their check on talos' 64 generators)."""
    return float(stance3d.disturbance_scale(body.stance, com, W, method="lp").value)


def top(body, W) -> float:
    """Highest robust CoM above the lowest contact (m)."""
    R = stance3d.robust_region(body.stance, W)
    return float(R.max_height()[1] - body.stance.positions[:, 2].min())


def theorem2_height(body, W) -> float:
    """The 2D Theorem 2 bound: the sagittal stance (the contacts' x extremes, on their plane,
    mu) under the (kappa, nu) box bounding W's vertices in homogeneous coordinates, x-z plane."""
    P = body.stance.positions
    z0 = P[:, 2].min()
    n = body.stance.normals.mean(axis=0)
    n2 = np.array([n[0], n[2]]) / np.hypot(n[0], n[2])
    i, j = int(np.argmin(P[:, 0])), int(np.argmax(P[:, 0]))
    st = stance2d.Stance([((P[i, 0], P[i, 2] - z0), n2, float(body.stance.mu[i])),
                          ((P[j, 0], P[j, 2] - z0), n2, float(body.stance.mu[j]))])
    V = W.vertices
    p = V[:, 0] / V[:, 2]          # 2D p = f_x / f_z
    q = -V[:, 4] / V[:, 2]         # 2D torque is -tau_y
    box = stance2d.WrenchBox((p.min(), p.max()), (q.min(), q.max()))
    R = stance2d.robust_region(st, box)
    if R.is_empty:
        return float("-inf")
    if not R.is_bounded:
        return float("inf")
    return float(R.vertices[:, 1].max())


def crouch(body0, theta: float) -> np.ndarray:
    """talos' half-sitting with hip, knee and ankle pitch at -theta, 2 theta, -theta."""
    model, q = body0.model, np.array(body0.q)
    for side in ("left", "right"):
        for k, f in ((3, -1.0), (4, 2.0), (5, -1.0)):
            q[model.idx_qs[model.getJointId(f"leg_{side}_{k}_joint")]] = f * theta
    return q


def humanoid(quick: bool) -> dict:
    base = robots.lump("talos")
    rows = []
    for theta in np.linspace(0.05, 1.0, 4 if quick else 8):
        body = robots.lump("talos", q=crouch(base, theta), place=True)
        W1 = robots.limb_disturbance(body, limb="arm_left", qdd=1.0)
        s = scale_at(body, W1, body.com)
        h = float(body.com[2] - body.stance.positions[:, 2].min())
        W5 = robots.limb_disturbance(body, limb="arm_left", qdd=5.0)
        rows.append({"theta": float(theta), "com_height": h, "max_qdd": s, "top_qdd5_3d": top(body, W5),
                     "top_qdd5_2d": theorem2_height(body, W5)})
        print(f"talos crouch {theta:.2f}: CoM {h:.3f} m, arm may accelerate {s:.3g} rad/s^2; highest robust "
              f"CoM at 5 rad/s^2: 3D {rows[-1]['top_qdd5_3d']:.3f} m, 2D {rows[-1]['top_qdd5_2d']:.3f} m",
              flush=True)
    return {"robot": "talos", "limb": "arm_left", "joints": list(limb_joints(base, "arm_left")),
            "configurations": rows, "curve": curve(base, "arm_left", quick)}


def curve(body, limb, quick: bool) -> dict:
    """Highest robust CoM (3D and 2D Theorem 2) against the acceleration bound, and the largest
    acceleration held on the vertical line through the CoM against the height."""
    tops3, tops2 = [], []
    for a in QDDS:
        W = robots.limb_disturbance(body, limb=limb, qdd=a)
        tops3.append(top(body, W))
        tops2.append(theorem2_height(body, W))
    W1 = robots.limb_disturbance(body, limb=limb, qdd=1.0)
    z0 = body.stance.positions[:, 2].min()
    heights = np.linspace(0.1, 3.0, 12 if quick else 30)
    line = [scale_at(body, W1, np.array([body.com[0], body.com[1], z0 + z])) for z in heights]
    return {"qdd": list(QDDS), "top_3d": tops3, "top_2d": tops2, "heights": heights.tolist(),
            "max_qdd_on_line": line, "com_height": float(body.com[2] - z0),
            "max_qdd_at_com": scale_at(body, W1, body.com)}


def quadrupeds(quick: bool) -> list:
    out = []
    for name, leg in (("anymal", "LF"), ("go2", "FL")):
        for terrain in ("flat", "slope:20"):
            body = robots.lump(name, terrain=terrain, lift=[leg])
            c = curve(body, leg, quick)
            out.append({"robot": name, "leg": leg, "terrain": terrain, **c})
            print(f"{name} on {terrain}, {leg} swinging: CoM {c['com_height']:.3f} m, leg may accelerate "
                  f"{c['max_qdd_at_com']:.3g} rad/s^2 at the CoM; highest robust CoM at 10 rad/s^2 3D "
                  f"{c['top_3d'][3]:.3f} m, 2D {c['top_2d'][3]:.3f} m", flush=True)
    return out


def fmt(x, spec=".3f"):
    return "inf" if x == float("inf") else "-inf" if x == float("-inf") else format(x, spec)


def figures(h: dict, quads: list, out: Path) -> None:
    fig = Figure(figsize=(12, 4.4))
    ax = fig.add_subplot(131)
    rows = h["configurations"]
    ax.plot([r["com_height"] for r in rows], [r["max_qdd"] for r in rows], "o-")
    ax.set_xlabel("CoM height (m), crouched -> stretched")
    ax.set_ylabel("largest arm acceleration held (rad/s², all 7 joints)")
    ax.set_title("talos swinging arm_left: real configurations", fontsize=9)
    ax.grid(alpha=0.3)
    ax = fig.add_subplot(132)
    c = h["curve"]
    ax.semilogy(c["heights"], c["max_qdd_on_line"], label="talos (half-sitting)")
    for qd in quads:
        label = f"{qd['robot']} {qd['terrain']} ({qd['leg']})"
        ax.semilogy(qd["heights"], qd["max_qdd_on_line"], label=label)
    ax.set_xlabel("CoM height above the lowest contact (m), same x, y")
    ax.set_ylabel("largest limb acceleration held (rad/s²)")
    ax.set_title("acceleration held vs CoM height", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    ax = fig.add_subplot(133)
    ax.loglog(c["qdd"], c["top_3d"], "o-", label="talos 3D")
    ax.loglog(c["qdd"], c["top_2d"], "o--", label="talos 2D Thm 2")
    for qd in quads:
        if qd["terrain"] == "flat":
            ax.loglog(qd["qdd"], qd["top_3d"], "s-", label=f"{qd['robot']} 3D")
            ax.loglog(qd["qdd"], qd["top_2d"], "s--", label=f"{qd['robot']} 2D Thm 2")
    ax.set_xlabel("acceleration bound (rad/s², every limb joint)")
    ax.set_ylabel("highest robust CoM (m)")
    ax.set_title("height cap vs limb acceleration", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(out / "limb_motion.png", dpi=130)


def table(h: dict, quads: list) -> str:
    lines = ["# Limb motion: how fast, at which CoM heights", "",
             "## talos swinging arm_left (7 joints), crouched to stretched", "",
             "| hip/knee/ankle theta (rad) | CoM height (m) | largest arm acceleration held (rad/s²) | "
             "highest robust CoM at 5 rad/s², 3D (m) | same, 2D Theorem 2 (m) |", "|---|---|---|---|---|"]
    for r in h["configurations"]:
        lines.append(f"| {r['theta']:.2f} | {r['com_height']:.3f} | {fmt(r['max_qdd'], '.3g')} | "
                     f"{fmt(r['top_qdd5_3d'])} | {fmt(r['top_qdd5_2d'])} |")
    lines += ["", "## Highest robust CoM against the acceleration bound (3D / 2D Theorem 2, m)", "",
              "| robot | terrain | limb | CoM height (m) | largest acceleration held at the CoM (rad/s²) | "
              + " | ".join(f"{a:g} rad/s²" for a in QDDS) + " |",
              "|---|---|---|---|---|" + "---|" * len(QDDS)]
    c = h["curve"]
    for name, terrain, limb, d in [("talos", "flat", "arm_left", c)] + [
            (q["robot"], q["terrain"], q["leg"] + " (3 feet)", q) for q in quads]:
        pairs = zip(d["top_3d"], d["top_2d"], strict=True)
        lines.append(f"| {name} | {terrain} | {limb} | {d['com_height']:.3f} | "
                     f"{fmt(d['max_qdd_at_com'], '.3g')} | "
                     + " | ".join(f"{fmt(a)} / {fmt(b)}" for a, b in pairs)
                     + " |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=HERE / "results")
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    h = humanoid(args.quick)
    quads = quadrupeds(args.quick)
    figures(h, quads, args.out)
    text = table(h, quads)
    (args.out / "limb_motion.md").write_text(text)
    # tracked results stay byte-stable: the run time goes to the untracked timings.md
    (args.out / "limb_motion.json").write_text(json.dumps({"humanoid": h, "quadrupeds": quads}, indent=2,
                                                          default=float) + "\n")
    (args.out / "timings.md").write_text(f"papers/limb_motion/run.py: {time.perf_counter() - t0:.1f} s\n")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
