"""bench_robots --limbs: ``robots.limb_disturbance`` and the robust ``robots.analyse`` per catalog robot.

Per robot: a humanoid moves its left arm's first six joints (``arm_left`` / shoulder to wrist),
standing on both feet; a quadruped lifts its first leg and moves it (three joints), standing on the
other three. Bounds ``qdd = 5 rad/s^2`` (``qd = 0``, and ``qd = 1 rad/s`` for the velocity box).
Timed (median, ``_common.time_call``): ``limb_disturbance`` (Pinocchio's centroidal map and its
time variation), the robust part alone (``robots.robustness.robust_analysis``: robust region,
verdict, margin, disturbance scale) and the whole ``robots.analyse(body, disturbance=W)``, with
polyhedral (8-edge) cones and, unless ``--quick``, exact cones (1e-6 m). Writes
``bench_robots_limbs.{json,md}``.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import _common

import robots
from robots.catalog import entry
from robots.limbs import limb_feet, limbs
from robots.robustness import robust_analysis


def case(name: str):
    e = entry(name)
    if e.kind == "humanoid":
        body = robots.lump(name)
        joints = limbs(body)["arm_left"][:6]
        return body, {"joints": joints}, "arm_left[:6]"
    body0 = robots.lump(name)
    leg = next(iter(limb_feet(body0)))
    body = robots.lump(name, lift=[leg])
    return body, {"limb": leg}, f"{leg} (lifted)"


def _time(fn, repeats: int, budget: float) -> tuple[float, object]:
    t, _, out = _common.time_call(fn, repeats, 200, budget)
    return t, out


def measure(body, which: dict, qd: float, quick: bool, budget: float) -> dict:
    """One robot's figures at one velocity bound."""
    W = robots.limb_disturbance(body, qdd=5.0, qd=qd, **which)
    t, _ = _time(lambda: robots.limb_disturbance(body, qdd=5.0, qd=qd, **which), 3, budget)
    out = {"generators": len(W.generators), "vertices": len(W.vertices), "limb_disturbance_s": t}
    for fr in ("polyhedral",) if quick or qd > 0 else ("polyhedral", "exact"):
        edges = 8 if fr == "polyhedral" else None
        robust_analysis(body, W, fr, edges, 1e-6)  # warm
        tr, rr = _time(lambda fr=fr, edges=edges: robust_analysis(body, W, fr, edges, 1e-6), 3, budget)
        ta, _ = _time(lambda fr=fr: robots.analyse(body, friction=fr, disturbance=W),
                      1 if fr == "exact" else 3, budget)
        out[fr] = {"robust_s": tr, "analyse_s": ta, "inside": rr.inside, "scale": rr.scale,
                   "max_height_m": rr.max_height[1], "status": rr.region.status}
    return out


def _ms(x) -> str:
    return "n/a" if x is None else f"{x * 1e3:.1f}"


def run(names, out: Path, quick: bool, budget: float = 0.3) -> int:
    rows = []
    t_all = time.perf_counter()
    for name in names:
        body, which, label = case(name)
        row = {"robot": name, "limb": label, "contacts": len(body.stance)}
        for qd in (0.0, 1.0):
            row[f"qd{qd:g}"] = measure(body, which, qd, quick, budget)
        rows.append(row)
        a, p = row["qd0"], row["qd0"]["polyhedral"]
        print(f"{name:>9} {label:<16} k={row['contacts']}: "
              f"limb_disturbance {_ms(a['limb_disturbance_s'])} ms, "
              f"robust (poly) {_ms(p['robust_s'])} ms, analyse {_ms(p['analyse_s'])} ms, "
              f"scale {p['scale']:.4g}, top {p['max_height_m']:.3f} m; exact robust "
              f"{_ms(a.get('exact', {}).get('robust_s'))} ms", flush=True)
    lines = ["# bench_robots --limbs", "", "qdd = 5 rad/s^2 per joint; times are medians (ms).", "",
             "| robot | limb | k | gens (qd=0/1) | limb_disturbance | robust poly | analyse poly | "
             "robust poly qd=1 | robust exact | analyse exact | scale | highest robust CoM (m) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        a, b = r["qd0"], r["qd1"]
        ex = a.get("exact", {})
        lines.append(f"| {r['robot']} | {r['limb']} | {r['contacts']} | "
                     f"{a['generators']}/{b['generators']} | "
                     f"{a['limb_disturbance_s'] * 1e3:.2f} | {_ms(a['polyhedral']['robust_s'])} | "
                     f"{_ms(a['polyhedral']['analyse_s'])} | {_ms(b['polyhedral']['robust_s'])} | "
                     f"{_ms(ex.get('robust_s'))} | {_ms(ex.get('analyse_s'))} | "
                     f"{a['polyhedral']['scale']:.4g} | {a['polyhedral']['max_height_m']:.3f} |")
    out.mkdir(parents=True, exist_ok=True)
    report = {"rows": rows, "quick": quick, "elapsed_s": time.perf_counter() - t_all}
    (out / "bench_robots_limbs.json").write_text(json.dumps(report, indent=2, default=float) + "\n")
    (out / "bench_robots_limbs.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


__all__ = ["run"]
