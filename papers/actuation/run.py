"""How much joint-torque limits cut the friction region, as robots crouch and stretch, and on slopes.

Each robot of ``ROBOTS`` (catalog quadrupeds and humanoids) stands in its reference configuration
scaled by a posture factor ``s`` (every actuated joint angle times ``s``: ``s > 1`` crouches,
``s < 1`` stretches the legs towards straight; the hip/knee/ankle relation of a humanoid's flat
feet is linear, so scaling keeps its soles flat), placed on flat ground or a slope by
``robots.lump(..., place=True)``, with mu = 0.6. For each it computes with 8-edge inscribed
polyhedral cones (``robots.analyse``):

- the friction-only region and the region with the model's torque limits (``effortLimit``) and
  with half of them (``torque_limits=``), their area ratio;
- which joints bind along the boundary (``report.binding``), or why the region is empty.

Writes ``results/actuation.md`` (the table), ``results/actuation.json`` and
``results/postures.png`` (top views on flat ground: friction region, region with the model's
limits, region with half of them with its binding edges coloured by joint) next to this file
(or into ``--out DIR``); ``--quick`` runs a reduced grid.
"""

from __future__ import annotations

import argparse
import json
import os
import time

# the timing tables are of compiled code: in a fresh numba cache, tiered execution (stance2d.jit)
# would time the first calls interpreted while its warm-up compiles
os.environ.setdefault("STANCELAB_JIT", "eager")
from collections import Counter
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from tqdm import tqdm

import robots
from robots.actuation import actuated_joints

HERE = Path(__file__).resolve().parent
MU = 0.6
EDGES = 8
ROBOTS = ("hyq", "anymal", "go1", "a1", "solo12", "talos", "g1")
POSTURES = (0.6, 1.0, 1.4)
TERRAINS = ("flat", "slope:15")
SCALES = (1.0, 0.5)  # fractions of the model's effortLimit
FIGURE = ("hyq", "go1", "talos")


def posture(name: str, s: float) -> np.ndarray:
    """The reference configuration with every actuated joint angle scaled by ``s``."""
    body = robots.lump(name)
    model, q = body.model, np.array(body.q)
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if joint.shortname() != "JointModelFreeFlyer" and joint.nq == 1:
            q[joint.idx_q] *= s
    return q


def study(names, postures, terrains, scales):
    rows, figure = [], {}
    for name in tqdm(names, desc="robots"):
        for s in postures:
            q = posture(name, s)
            for spec in terrains:
                body = robots.lump(name, q=q, terrain=spec, mu=MU, place=True)
                tau_model = np.asarray(body.model.effortLimit)[actuated_joints(body.model)[0]]
                for frac in scales:
                    t0 = time.perf_counter()
                    rep = robots.analyse(body, friction="polyhedral", edges=EDGES,
                                         torque_limits=frac * tau_model)
                    dt = time.perf_counter() - t0
                    fr = rep.friction_region
                    ratio = rep.area / fr.area if fr.area > 0 and np.isfinite(fr.area) else float("nan")
                    binding = Counter(b for b in (rep.binding or ()) if b != "friction")
                    rows.append({
                        "robot": name, "posture": s, "terrain": spec, "limits": frac,
                        "com_height": float(body.com[2] - body.stance.positions[:, 2].mean()),
                        "friction_status": fr.status, "friction_area": float(fr.area), "status": rep.status,
                        "area": float(rep.area), "ratio": ratio, "inside": rep.inside,
                        "binding": dict(binding.most_common()),
                        "friction_edges": int(sum(1 for b in (rep.binding or ()) if b == "friction")),
                        "empty_reason": rep.region.stats.get("empty_reason", ""), "seconds": dt,
                    })
                    if name in FIGURE and spec == "flat":
                        figure[name, s, frac] = rep
    return rows, figure


def table(rows) -> str:
    head = ("robot", "posture s", "terrain", "limits", "CoM height (m)", "friction area (m²)",
            "with torque limits (m²)", "ratio", "binding joints (edges)")
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for r in rows:
        if r["status"] == "empty":
            bind = "empty: " + r["empty_reason"]
        else:
            bind = ", ".join(f"{k} ({v})" for k, v in r["binding"].items()) or "none (friction only)"
        lines.append(f"| {r['robot']} | {r['posture']:g} | {r['terrain']} | {r['limits']:g} x effortLimit | "
                     f"{r['com_height']:.3f} | {r['friction_area']:.4f} | {r['area']:.4f} | "
                     f"{r['ratio']:.3f} | {bind} |")
    return "\n".join(lines)


def figure(reports, path: Path, postures) -> None:
    names = [n for n in FIGURE if any((n, s, 0.5) in reports for s in postures)]
    fig, axes = plt.subplots(len(names), len(postures), figsize=(4 * len(postures), 3.6 * len(names)),
                             squeeze=False)
    colours = plt.get_cmap("tab10")
    for i, name in enumerate(names):
        for j, s in enumerate(postures):
            ax = axes[i, j]
            rep, full = reports.get((name, s, 0.5)), reports.get((name, s, 1.0))
            if rep is None:
                ax.axis("off")
                continue
            st = rep.body.stance
            ax.plot(st.positions[:, 0], st.positions[:, 1], "k.", ms=6)
            fr = rep.friction_region
            if len(fr.vertices) >= 3:
                v = np.vstack([fr.vertices, fr.vertices[:1]])
                ax.fill(v[:, 0], v[:, 1], color="0.85", label="friction only")
            if full is not None and len(full.region.vertices) >= 3:
                v = np.vstack([full.region.vertices, full.region.vertices[:1]])
                ax.plot(v[:, 0], v[:, 1], "k--", lw=1, label="model's limits")
            reg = rep.region
            if not reg.is_empty and len(reg.vertices) >= 3:
                V = reg.vertices
                joints = sorted({b for b in rep.binding if b != "friction"})
                for k, lab in enumerate(rep.binding):
                    a, b = V[k], V[(k + 1) % len(V)]
                    col = "tab:blue" if lab == "friction" else colours(1 + joints.index(lab) % 9)
                    ax.plot([a[0], b[0]], [a[1], b[1]], color=col, lw=2.2,
                            label=lab if lab not in ax.get_legend_handles_labels()[1] else None)
            else:
                ax.text(0.5, 0.5, "empty with torque limits", transform=ax.transAxes, ha="center")
            ax.plot(*rep.body.com[:2], "r+", ms=10)
            h = rep.body.com[2] - st.positions[:, 2].mean()
            ax.set_title(f"{name}, posture s = {s:g} (CoM {h:.2f} m up)", fontsize=9)
            ax.set_aspect("equal")
            ax.legend(fontsize=6, loc="lower right")
    fig.suptitle("friction region (grey), region with the model's torque limits (dashed) and with half of "
                 "them (edges coloured by the joint that binds; blue: friction)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=HERE / "results")
    ap.add_argument("--quick", action="store_true", help="hyq and talos, two postures, flat ground")
    args = ap.parse_args(argv)
    names, postures, terrains = ROBOTS, POSTURES, TERRAINS
    if args.quick:
        names, postures, terrains = ("hyq", "talos"), (1.0, 1.4), ("flat",)
    rows, reports = study(names, postures, terrains, SCALES)
    args.out.mkdir(parents=True, exist_ok=True)
    text = table(rows)
    (args.out / "actuation.md").write_text(text + "\n")
    (args.out / "actuation.json").write_text(json.dumps(rows, indent=2) + "\n")
    figure(reports, args.out / "postures.png", postures)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
