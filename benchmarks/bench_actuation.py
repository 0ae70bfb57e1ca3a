"""Torque-limited equilibrium regions: stancelab against jet-leg (Orsolino et al.'s feasible region).

jet-leg 0.4.0 (PyPI, installed ``--no-deps``; it needs pypoman, cvxopt and pinocchio) computes the
region of a HyQ or ANYmal standing on four point feet by pypoman's iterative (Bretl) projection
of its own constraint matrices. For each robot, on jet-leg's own example stance (the
``IterativeProjectionParameters`` defaults: 85 kg, mu 0.8, 4-edge pyramids, 50 N m per joint,
feet at (+-0.3, +-0.2, -0.5) m, flat ground) and for both constraint modes, ``ONLY_FRICTION`` and
``FRICTION_AND_ACTUATION``, this runs

- ``jet-leg``   ``ComputationalDynamics(robot).iterative_projection_bretl(params)`` (its inverse
                kinematics, Jacobians, constraint matrices and pypoman projection; timed whole);
- ``stancelab`` ``stance3d.cross_section`` (shadow simplex) on the same inputs: the same contacts,
                jet-leg's pyramid edges ``(+-mu, +-mu, 1)`` as explicit generators (jet-leg leaves
                the normals out of its cones), the weight ``m g``, and ``ForceLimits`` built from the
                leg Jacobians jet-leg computed in that very call, ``|J_leg^T f_leg| <= tau_lim``
                (jet-leg's hexahedra, with its ``legs_gravity = 0``); timed: building the stance,
                the limits and the section.

Agreement is the Hausdorff distance (m) between jet-leg's vertices' hull and stancelab's region,
and between stancelab's region and an LP-certified reference (stancelab's iterative projection to
1e-10 m on the same lifted problem). The time ratio is jet-leg's median over stancelab's.

The legs' weight: jet-leg sets the torques the legs' own weight needs to zero. On the
example-robot-data HyQ and ANYmal (``robots.lump``, reference posture, model effort limits and
at 0.6 of them) the region with ``g_a(q)`` (``robots.torque_limits``) is compared with the one
without (the same rows with ``g_a = 0``): area and Hausdorff distance.

Trajectories (the batched comparison): jet-leg users compute the region along a trajectory of
many configurations. For each robot and mode, ``--configurations`` (default 100) seeded
perturbations of the example stance (each foot moved by up to 5 cm horizontally and 2 cm
vertically) are solved by

- ``jet-leg``   one ``iterative_projection_bretl`` call per configuration (its own IK, Jacobians and
                projection each time), timed as the whole loop;
- ``stancelab`` building the stances and ``ForceLimits`` of all configurations (from the Jacobians
                jet-leg computed for each) and one ``stance3d.cross_sections`` call (the compiled
                batch: stances of equal size and generator counts and limits of equal rows are
                lifted and solved together), timed as a whole;

and the per-configuration time ratio is reported beside the single-call one, with the largest
Hausdorff distance of the batch to one-by-one ``cross_section`` calls and to jet-leg's regions.

Timings: ``time.perf_counter``, garbage collector off, median of at least 3 calls (``--full``:
more, until ~1 s per cell; the trajectory loops: a median of 3, ``--full`` 5). Writes
``bench_actuation.json`` and ``.md`` to ``--out`` (default ``benchmarks/results``).
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import io
import json
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(HERE))

import _common  # noqa: E402

import stance3d  # noqa: E402
from stance2d import ConvexPolygon  # noqa: E402

MODES = ("ONLY_FRICTION", "FRICTION_AND_ACTUATION")
ROBOTS = ("hyq", "anymal")
FEET = np.array([[0.3, 0.2, -0.5], [0.3, -0.2, -0.5], [-0.3, 0.2, -0.5], [-0.3, -0.2, -0.5]])
NORMALS = np.tile([0.0, 0.0, 1.0], (4, 1))  # flat ground: the same input to both tools


def jetleg_params(mode: str):
    from jet_leg.maths.iterative_projection_parameters import IterativeProjectionParameters

    p = IterativeProjectionParameters()
    p.setContactsPosWF(FEET.copy())
    p.setCoMPosWF(np.zeros(3))
    p.setActiveContacts([1, 1, 1, 1])
    p.setConstraintModes([mode] * 4)
    p.setContactNormals(NORMALS.copy())
    return p


def run_jetleg(cd, params):
    """jet-leg's region vertices ``(n, 2)`` and the leg Jacobians ``(4, 3, 3)`` of that call
    (its prints swallowed)."""
    with contextlib.redirect_stdout(io.StringIO()):
        hull, _, _ = cd.iterative_projection_bretl(params)
        J = cd.kin.get_jacobians()[:4]
    return np.asarray(hull, dtype=float), np.array(J)


def own_matrices_gap(cd, params, region) -> float:
    """How far stancelab's region is from the exact projection of jet-leg's *own* matrices
    (``proj``, ``eq``, ``ineq`` from its ``setup_iterative_projection``): the largest difference of
    support values, by HiGHS LPs ``max c . (E x + f)`` s.t. ``A x = t``, ``C x <= d``, over the
    region's edge normals and 64 uniform directions."""
    from scipy.optimize import linprog

    with contextlib.redirect_stdout(io.StringIO()):
        (E, f), (A, t), (C, d), _, _ = cd.setup_iterative_projection(params, False)
    ang = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    dirs = np.vstack([region.normals, np.column_stack([np.cos(ang), np.sin(ang)])])
    worst = 0.0
    for c in dirs:
        res = linprog(-(c @ E), A_ub=C, b_ub=np.ravel(d), A_eq=A, b_eq=t, bounds=(None, None), method="highs",
                      options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10})
        if res.status != 0:
            return float("nan")
        worst = max(worst, abs(-res.fun + c @ f - region.support(c)))
    return worst


def stancelab_inputs(params, J, mode):
    mu, mass = float(params.friction), float(params.robotMass)
    pyramid = np.array([[mu, mu, 1.0], [-mu, mu, 1.0], [-mu, -mu, 1.0], [mu, -mu, 1.0]])
    tau = np.asarray(params.torque_limits, dtype=float)  # (4 legs, 3 joints)
    return mu, mass, pyramid, tau


def stancelab_region(params, J, mode, method="shadow", tol=None):
    mu, mass, pyramid, tau = stancelab_inputs(params, J, mode)
    st = stance3d.Stance.from_arrays(FEET, NORMALS, mu, [pyramid] * 4)
    w = stance3d.Wrench3(force=(0.0, 0.0, -9.81 * mass))
    limits = None
    if mode == "FRICTION_AND_ACTUATION":
        G = np.zeros((12, 12))
        for leg in range(4):
            G[3 * leg:3 * leg + 3, 3 * leg:3 * leg + 3] = J[leg].T  # row (leg, joint): J_leg^T f_leg
        limits = stance3d.ForceLimits(np.vstack([G, -G]), np.concatenate([tau.ravel(), tau.ravel()]))
    kw = {"tol": tol} if tol else {}
    return stance3d.cross_section(st, method=method, wrench=w, force_limits=limits, **kw)


def trajectory(n: int, seed: int = 20241217) -> list[np.ndarray]:
    """``n`` seeded foot placements ``(4, 3)`` around :data:`FEET` (module docstring)."""
    rng = np.random.default_rng(seed)
    step = np.array([0.05, 0.05, 0.02])
    return [FEET + rng.uniform(-1.0, 1.0, (4, 3)) * step for _ in range(n)]


def batch_inputs(params, feet: list[np.ndarray], Js: list[np.ndarray], mode: str):
    """The stances, one wrench and the limits (``None`` friction-only) of a trajectory: the same
    construction as :func:`stancelab_region`, per configuration."""
    mu, mass, pyramid, tau = stancelab_inputs(params, None, mode)
    stances = [stance3d.Stance.from_arrays(f, NORMALS, mu, [pyramid] * 4) for f in feet]
    w = stance3d.Wrench3(force=(0.0, 0.0, -9.81 * mass))
    if mode != "FRICTION_AND_ACTUATION":
        return stances, w, None
    limits = []
    for J in Js:
        G = np.zeros((12, 12))
        for leg in range(4):
            G[3 * leg:3 * leg + 3, 3 * leg:3 * leg + 3] = J[leg].T
        limits.append(stance3d.ForceLimits(np.vstack([G, -G]), np.concatenate([tau.ravel(), tau.ravel()])))
    return stances, w, limits


def run_trajectory(cd, robot: str, mode: str, n: int, loops: int) -> dict:
    """jet-leg once per configuration against one stancelab batch (module docstring)."""

    feet = trajectory(n)
    params = []
    for f in feet:
        p = jetleg_params(mode)
        p.setContactsPosWF(f.copy())
        params.append(p)

    def jetleg_loop():
        return [run_jetleg(cd, p) for p in params]

    def stancelab_batch():
        stances, w, limits = batch_inputs(params[0], feet, Js, mode)
        return stance3d.cross_sections(stances, wrench=w, force_limits=limits)

    t_jl, _, out = _common.time_call(jetleg_loop, loops, loops, 0.0)
    Js = [J for _, J in out]
    t_sl, _, regions = _common.time_call(stancelab_batch, loops, 10 * loops, 0.5)

    def fresh(solve) -> float:
        """Median time of ``solve(stances, w, limits)`` on inputs built anew (untimed) for every
        repeat: a stance caches its cone generators, so a repeat on the same objects would be
        faster than a trajectory's one pass."""
        times = []
        for _ in range(max(loops, 5)):
            inputs = batch_inputs(params[0], feet, Js, mode)
            gc.collect()
            gc.disable()  # (as _common.time_call)
            t0 = time.perf_counter()
            solve(*inputs)
            times.append(time.perf_counter() - t0)
            gc.enable()
        return float(np.median(times))

    t_call = fresh(lambda st, w, lim: stance3d.cross_sections(st, wrench=w, force_limits=lim))
    t_one = fresh(lambda st, w, lim: [stance3d.cross_section(s, wrench=w, force_limits=None if lim is None
                                                             else lim[i]) for i, s in enumerate(st)])
    stances, w, limits = batch_inputs(params[0], feet, Js, mode)
    singles = [stance3d.cross_section(s, wrench=w, force_limits=None if limits is None else limits[i])
               for i, s in enumerate(stances)]
    jl = [ConvexPolygon.from_points(h) for h, _ in out]
    return {"robot": robot, "mode": mode, "configurations": n, "jetleg_total_s": t_jl,
            "stancelab_batch_total_s": t_sl, "stancelab_batch_call_s": t_call,
            "stancelab_single_total_s": t_one,
            "jetleg_per_configuration_s": t_jl / n, "stancelab_per_configuration_s": t_sl / n,
            "ratio_per_configuration": t_jl / t_sl, "batch_over_single": t_one / t_sl,
            "hausdorff_batch_vs_single": max(r.hausdorff(q) for r, q in zip(regions, singles, strict=True)),
            "hausdorff_batch_vs_jetleg": max(j.hausdorff(r) for j, r in zip(jl, regions, strict=True)),
            "methods": sorted({r.method for r in regions}),
            "empty": sum(r.is_empty for r in regions)}


def legs_weight(full: bool) -> list[dict]:
    import robots
    from robots.actuation import torque_limits, weight

    rows = []
    for name in ROBOTS:
        body = robots.lump(name)
        w = stance3d.Wrench3(force=weight(body))
        for scale in (1.0, 0.6):
            tau = scale * np.asarray(body.model.effortLimit)[robots.actuation.actuated_joints(body.model)[0]]
            lim = torque_limits(body, tau)
            na = len(tau)
            no_g = stance3d.ForceLimits(lim.G, np.concatenate([tau, tau]), lim.names)
            with_g = stance3d.cross_section(body.stance, wrench=w, force_limits=lim)
            without = stance3d.cross_section(body.stance, wrench=w, force_limits=no_g)
            g = robots.actuation.gravity_torques(body)[robots.actuation.actuated_joints(body.model)[0]]
            rows.append({"robot": name, "limits": f"{scale:g} x effortLimit", "area_with_legs": with_g.area,
                         "area_without_legs": without.area,
                         "hausdorff": (with_g.hausdorff(without) if not (with_g.is_empty or without.is_empty)
                                       else None),
                         "max_leg_gravity_torque": float(np.abs(g).max()), "joints": na,
                         "status_with": with_g.status, "status_without": without.status})
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=HERE / "results")
    ap.add_argument("--full", action="store_true", help="longer timing budget per cell")
    ap.add_argument("--configurations", type=int, default=100,
                    help="configurations per trajectory for the batched comparison (default 100)")
    args = ap.parse_args(argv)
    try:
        from jet_leg.dynamics.computational_dynamics import ComputationalDynamics
    except ImportError as exc:
        print(f"jet-leg cannot be imported here: {exc!r}")
        return 2
    budget, reps = (1.0, 50) if args.full else (0.3, 20)
    info = _common.machine_info(ROOT, {"numpy": np.__version__}, ("jet-leg", "pypoman", "cvxopt", "pin"))
    stancelab_region(jetleg_params(MODES[1]), np.tile(np.eye(3), (4, 1, 1)), MODES[1])  # numba warm-up
    results = []
    for robot in ROBOTS:
        with contextlib.redirect_stdout(io.StringIO()):
            cd = ComputationalDynamics(robot)
        for mode in MODES:
            params = jetleg_params(mode)
            t_jl, n_jl, (hull, J) = _common.time_call(lambda cd=cd, p=params: run_jetleg(cd, p), 3, reps,
                                                      budget)
            t_sl, n_sl, region = _common.time_call(lambda p=params, J=J, m=mode: stancelab_region(p, J, m),
                                                   3, 10 * reps, budget)
            ref = stancelab_region(params, J, mode, method="projection", tol=1e-10)
            vx = stancelab_region(params, J, mode, method="vertex-enumeration")
            jl = ConvexPolygon.from_points(hull)
            results.append({"robot": robot, "mode": mode, "jetleg_s": t_jl, "jetleg_runs": n_jl,
                            "stancelab_s": t_sl, "stancelab_runs": n_sl, "ratio": t_jl / t_sl,
                            "hausdorff_jetleg": jl.hausdorff(region),
                            "hausdorff_reference": ref.hausdorff(region),
                            "support_gap_jetleg_matrices": own_matrices_gap(cd, params, region),
                            "hausdorff_vertex_enumeration": vx.hausdorff(region),
                            "area_stancelab": region.area, "area_jetleg": jl.area,
                            "vertices_stancelab": len(region.vertices), "vertices_jetleg": len(hull),
                            "jetleg_contains_stancelab": bool(np.all(jl.distance(region.vertices) <= 1e-9)),
                            "stancelab_contains_jetleg": bool(np.all(region.distance(hull) <= 1e-9))})
    trajectories = []
    for robot in ROBOTS:
        with contextlib.redirect_stdout(io.StringIO()):
            cd = ComputationalDynamics(robot)
        for mode in MODES:
            trajectories.append(run_trajectory(cd, robot, mode, args.configurations, 5 if args.full else 3))
    legs = legs_weight(args.full)
    info["loadavg_end"] = list(__import__("os").getloadavg())
    report = {"machine": info, "results": results, "trajectories": trajectories, "legs_weight": legs}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "bench_actuation.json").write_text(json.dumps(report, indent=2, allow_nan=True) + "\n")
    header = ("robot", "mode", "jet-leg (ms)", "stancelab (ms)", "ratio", "H(jet-leg) m", "H(ref) m",
              "H(vertex) m", "LP on jet-leg's matrices m", "area sl m²", "area jl m²", "jl ⊇ sl", "sl ⊇ jl")
    body = [(r["robot"], r["mode"], f"{r['jetleg_s'] * 1e3:.2f}", f"{r['stancelab_s'] * 1e3:.3f}",
             f"{r['ratio']:.0f}x", f"{r['hausdorff_jetleg']:.2e}", f"{r['hausdorff_reference']:.1e}",
             f"{r['hausdorff_vertex_enumeration']:.1e}", f"{r['support_gap_jetleg_matrices']:.1e}",
             f"{r['area_stancelab']:.6f}", f"{r['area_jetleg']:.6f}", str(r["jetleg_contains_stancelab"]),
             str(r["stancelab_contains_jetleg"])) for r in results]
    th = ("robot", "mode", "configurations", "jet-leg per config (ms)",
          "stancelab batch incl. construction per config (ms)", "ratio per config",
          "cross_sections call alone per config (ms)", "ratio, call alone",
          "cross_section one by one per config (ms)", "H(batch, one by one) m", "H(batch, jet-leg) m",
          "empty")
    tb = [(r["robot"], r["mode"], str(r["configurations"]), f"{r['jetleg_per_configuration_s'] * 1e3:.2f}",
           f"{r['stancelab_per_configuration_s'] * 1e3:.4f}", f"{r['ratio_per_configuration']:.0f}x",
           f"{r['stancelab_batch_call_s'] / r['configurations'] * 1e3:.4f}",
           f"{r['jetleg_total_s'] / r['stancelab_batch_call_s']:.0f}x",
           f"{r['stancelab_single_total_s'] / r['configurations'] * 1e3:.4f}",
           f"{r['hausdorff_batch_vs_single']:.1e}", f"{r['hausdorff_batch_vs_jetleg']:.2e}", str(r["empty"]))
          for r in trajectories]
    lh = ("robot", "limits", "joints", "max |g_a| (N m)", "area with legs' weight m²", "area without m²",
          "Hausdorff m")
    lb = [(r["robot"], r["limits"], str(r["joints"]), f"{r['max_leg_gravity_torque']:.2f}",
           f"{r['area_with_legs']:.6f}", f"{r['area_without_legs']:.6f}",
           "n/a" if r["hausdorff"] is None else f"{r['hausdorff']:.4f}") for r in legs]
    md = ["# bench_actuation", "", f"machine: {info['cpu_model']}, load {info['loadavg_start']}, "
          f"jet-leg {info.get('jet-leg')}, pypoman {info.get('pypoman')}, "
          f"commit {info['stancelab_commit']}", "",
          "Single call: one region, jet-leg's `iterative_projection_bretl` against building the "
          "stance, the limits and one `cross_section`.", "",
          _common.markdown_table(header, body), "",
          f"## Trajectories: {args.configurations} configurations, jet-leg once per configuration against "
          "one `cross_sections` batch", "",
          "Per configuration: jet-leg's loop over the configurations (its IK, Jacobians, matrices and "
          "projection each time), and stancelab's construction of every stance and limit plus one "
          "`cross_sections` call, each divided by the number of configurations; then the "
          "`cross_sections` call alone (fresh stances and limits built beforehand, untimed) and, for "
          "comparison, `cross_section` once per configuration (likewise). H: the largest "
          "Hausdorff distance over the trajectory (to jet-leg: its linearised torque hexahedra "
          "differ from the exact limits, as in the single-call table).", "",
          _common.markdown_table(th, tb), "",
          f"load average at the end: {info['loadavg_end']}", "",
          "## The legs' weight (example-robot-data models)", "",
          _common.markdown_table(lh, lb), ""]
    text = "\n".join(md)
    (args.out / "bench_actuation.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
