"""Polyhedral cross-section of the 3D equilibrium prism: stancelab vs hpp-centroidal-dynamics vs pypoman.

Times, in one process and one run, on the same linearised friction cones (hpp's own generators,
passed explicitly to stancelab and pypoman), for k in {3, 4, 6, 8} contacts and N in {4, 8, 16}
cone edges, on seeded random uneven-terrain stances under nominal gravity:

- ``shadow``       ``stance3d.cross_section(st, edges=N)``: the certified shadow-vertex simplex (default);
- ``vertex``       ``stance3d.cross_section(..., method="vertex-enumeration")``: double description;
- ``projection``   ``stance3d.cross_section(..., method="projection")``: Bretl & Lall with LPs;
- ``batch``        ``stance3d.cross_sections(stances, edges=N)`` on a batch of ``--batch`` stances of
                   the same k (stancelab's own cones), time per stance;
- ``batch_hpp``    the same call on the same batch with hpp's generators given explicitly (the compiled
                   batch groups explicit cones by generator count), time per stance;
- ``hpp_get``      hpp ``Equilibrium.getPolytopeInequalities()`` alone (a copy of the stored H, h);
- ``hpp_total``    hpp ``setNewContacts(P, N, mu, PP)`` (the double description) and then
                   ``getPolytopeInequalities()``;
- ``pypoman``      ``pypoman.project_polytope_bretl`` on the lambda-polytope, in metres (its default);
- ``pypoman_mm``   the same projected in millimetres (``1e3 E``, vertices / 1e3), the notes' workaround for
                   pypoman's absolute 1e-4 m^2 / 1 cm tolerances.

Stances and LP data are built once per cell and not timed; only the calls are timed with
``time.perf_counter``: at least 3 repeats, more until ~0.3 s per cell, median kept, garbage
collector off. Every answer is compared with the shadow polygon by the Hausdorff distance (m), and
the shadow polygon itself with 32 HiGHS LP support values. hpp's (H, h) becomes a polygon with the
convention of docs/notes/3d-reference-libraries.md (CoM c feasible iff H (D c + d) <= h) through
``stance2d.ConvexPolygon.from_halfplanes``, outside the timed part.

    .venv/bin/python benchmarks/bench_3d_polyhedral.py            # full grid (about 2 minutes)
    .venv/bin/python benchmarks/bench_3d_polyhedral.py --quick    # smoke run, k in {3, 4}, N in {4, 8}

hpp's shared library is found only when LD_LIBRARY_PATH holds ``<site-packages>/cmeel.prefix/lib``
before Python starts: the script re-executes itself with it when needed. Missing libraries or
stancelab methods are reported as "n/a". Writes ``bench_3d_polyhedral.json`` and
``bench_3d_polyhedral.md`` (with ``--friction-binds``: ``bench_3d_polyhedral_friction.*``) into
``--out`` (default ``benchmarks/results``). Exit status 1 when an exact answer disagrees with the
shadow polygon by more than 1e-6 m, or shadow raises (a bug somewhere: the flagged entries say
whether the LP check confirms shadow and whether the other answer is an outer or inner
approximation), else 0: missed speed targets are reported, not fatal.
"""

from __future__ import annotations

import sys
from pathlib import Path

from _hpp import MASS, _reexec_with_cmeel_libdir, hpp_generators, hpp_polygon, import_hpp

if __name__ == "__main__":
    _reexec_with_cmeel_libdir(__file__)

import argparse
import datetime as dt
import importlib
import json
import os
import time
import warnings

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
if str(ROOT) not in sys.path:  # run from a checkout without installing
    sys.path.insert(0, str(ROOT))

import _common  # noqa: E402  (benchmarks/ is sys.path[0] when a script runs)
import scipy  # noqa: E402
from scipy.optimize import linprog  # noqa: E402

import stance3d  # noqa: E402
from stance2d import ConvexPolygon  # noqa: E402
from stance2d.errors import SolverError, StanceError  # noqa: E402

hcd, HPP_ERROR = import_hpp()

try:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import pypoman
    PYPOMAN_ERROR = None
except ImportError as exc:
    pypoman, PYPOMAN_ERROR = None, f"{type(exc).__name__}: {exc}"

FULL_KS, FULL_NS = (3, 4, 6, 8), (4, 8, 16)
QUICK_KS, QUICK_NS = (3, 4), (4, 8)
MIN_REPEATS = 3
BUDGET_S = 0.3  # total timed seconds per cell, once MIN_REPEATS are done
MAX_REPEATS = 20_000
AGREE_TOL = 1e-6  # metres: an exact answer further than this from shadow is a bug
LP_DIRECTIONS = 32  # HiGHS support values checking the shadow polygon

# terrain / stance parameters
FOOT_RADIUS_M = 0.5  # feet uniform in a disc of this radius about the origin ...
MIN_SEP_M = 0.15  # ... at least this far apart
MAX_TILT_DEG = 30.0  # normal = terrain normal + noise, tilt from vertical clipped to this
NOISE_DEG = 10.0
MU_RANGE = (0.5, 1.0)  # one mu per stance (hpp takes a single mu)

# method name -> (label, family); family "exact" answers must match shadow to AGREE_TOL
METHODS = {
    "shadow": ("stance3d.cross_section(method='shadow')", "exact"),
    "vertex": ("stance3d.cross_section(method='vertex-enumeration')", "exact"),
    "projection": ("stance3d.cross_section(method='projection'), tol 1e-9 m", "exact"),
    "batch": ("stance3d.cross_sections(batch), per stance, stancelab's own cones", "exact"),
    "batch_hpp": ("stance3d.cross_sections(batch), per stance, hpp's generators (explicit)", "exact"),
    "hpp_get": ("hpp getPolytopeInequalities() alone", "exact"),
    "hpp_total": ("hpp setNewContacts(PP) + getPolytopeInequalities()", "exact"),
    "pypoman": ("pypoman.project_polytope_bretl, metres (default)", "approximate"),
    "pypoman_mm": ("pypoman.project_polytope_bretl, projected in mm", "exact"),
}
STANCELAB_MODULES = {"vertex": ("stance3d.polyhedral.vertex", "vertex-enumeration"),
                     "projection": ("stance3d.polyhedral.projection", "projection")}


# --------------------------------------------------------------------------------------------
# stances


def terrain_stance(k: int, seed: int, *tag: int):
    """A reproducible random stance of ``k`` feet on smooth uneven terrain.

    Terrain ``z(x, y)``: a sum of five random plane waves (wavelengths 0.6 m to 3 m, amplitudes
    up to ~0.15 m). Feet: uniform in a disc of radius 0.5 m about the origin, at least 0.15 m
    apart. Each normal: the terrain normal rotated by up to 10 deg about a random horizontal axis,
    its tilt from vertical clipped to 30 deg. One ``mu`` uniform on ``MU_RANGE``.
    Returns ``(positions (k, 3), normals (k, 3), mu)``.
    """
    rng = np.random.default_rng([seed, k, *tag])
    n_waves = 5
    wavelength = rng.uniform(0.6, 3.0, n_waves)
    amp = rng.uniform(0.02, 0.06, n_waves) * wavelength
    ang = rng.uniform(0, 2 * np.pi, n_waves)
    phase = rng.uniform(0, 2 * np.pi, n_waves)
    kvec = (2 * np.pi / wavelength)[:, None] * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    xy = np.zeros((0, 2))
    while len(xy) < k:
        r = FOOT_RADIUS_M * np.sqrt(rng.uniform())
        t = rng.uniform(0, 2 * np.pi)
        p = np.array([r * np.cos(t), r * np.sin(t)])
        if len(xy) == 0 or np.min(np.linalg.norm(xy - p, axis=1)) >= MIN_SEP_M:
            xy = np.vstack([xy, p])
    arg = xy @ kvec.T + phase
    z = (amp * np.sin(arg)).sum(axis=1)
    grad = (amp * np.cos(arg)) @ kvec  # (k, 2)
    n = np.column_stack([-grad, np.ones(k)])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    # noise: rotate about a random horizontal axis by up to NOISE_DEG (Rodrigues)
    phi = rng.uniform(0, 2 * np.pi, k)
    axis = np.column_stack([np.cos(phi), np.sin(phi), np.zeros(k)])
    a = np.radians(rng.uniform(0, NOISE_DEG, k))[:, None]
    n = (n * np.cos(a) + np.cross(axis, n) * np.sin(a)
         + axis * np.sum(axis * n, 1, keepdims=True) * (1 - np.cos(a)))
    # clip the tilt from vertical
    tilt = np.arccos(np.clip(n[:, 2], -1, 1))
    lim = np.radians(MAX_TILT_DEG)
    over = tilt > lim
    if np.any(over):
        h = n[over, :2] / np.linalg.norm(n[over, :2], axis=1, keepdims=True)
        n[over] = np.column_stack([np.sin(lim) * h, np.full(int(over.sum()), np.cos(lim))])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    mu = float(rng.uniform(*MU_RANGE))
    return np.column_stack([xy, z]), n, mu


def good(section, stance=None) -> bool:
    """A bounded non-empty polygon; with ``stance`` (``--friction-binds``) also one that differs
    from the support polygon, i.e. one whose shape the friction cones decide."""
    if section.status != "polygon":
        return False
    return stance is None or section.hausdorff(stance3d.support_polygon(stance)) > 1e-9


SELECTION_ERRORS: list[dict] = []  # shadow raising while stances are drawn: a stancelab bug


def _shadow_or_none(st, N, where, k, tag):
    """``cross_section(st, edges=N)``, or None (recorded in SELECTION_ERRORS) when it raises."""
    try:
        return stance3d.cross_section(st, edges=N)
    except (SolverError, StanceError) as exc:
        SELECTION_ERRORS.append({"where": where, "k": k, "N": N, "terrain_stance_args": [k, *tag],
                                 "error": f"{type(exc).__name__}: {exc}"})
        print(f"  !! shadow raised on terrain_stance{(k, *tag)} N={N} ({where}): {exc}", flush=True)
        return None


def make_case(k: int, Ns, seed: int, binds: bool = False, max_attempts: int = 500):
    """The first seeded draw of ``k`` feet whose shadow polygon (hpp's cones) is bounded and
    non-empty for every N of the grid; the same terrain stance then serves every N."""
    for attempt in range(max_attempts):
        pos, nor, mu = terrain_stance(k, seed, 0, attempt)
        stances = {N: stance3d.Stance.from_arrays(pos, nor, mu, generators=hpp_generators(nor, mu, N))
                   for N in Ns}
        ok = True
        for N in Ns:
            sec = _shadow_or_none(stances[N], N, "case", k, (seed, 0, attempt))
            if sec is None or not good(sec, stances[N] if binds else None):
                ok = False
                break
        if ok:
            return (pos, nor, mu), stances, attempt
    raise RuntimeError(f"no bounded non-empty {k}-contact stance in {max_attempts} attempts")


def make_batch(k: int, N: int, size: int, seed: int, binds: bool = False, max_attempts: int = 500):
    """``size`` stances with stancelab's own cones (the batched path), each the first seeded draw
    with a bounded non-empty section, and their one-by-one shadow sections (the reference)."""
    stances, refs, draws = [], [], 0
    for i in range(size):
        for attempt in range(max_attempts):
            pos, nor, mu = terrain_stance(k, seed, 1 + i, attempt)
            st = stance3d.Stance.from_arrays(pos, nor, mu)
            ref = _shadow_or_none(st, N, "batch", k, (seed, 1 + i, attempt))
            draws += 1
            if ref is not None and good(ref, st if binds else None):
                stances.append(st)
                refs.append(ref)
                break
        else:
            raise RuntimeError(f"batch stance {i}: no bounded non-empty section in {max_attempts} draws")
    return stances, refs, draws


# --------------------------------------------------------------------------------------------
# the other libraries' inputs and outputs


def lambda_lp(pos: np.ndarray, gens: list[np.ndarray]):
    """The lambda-polytope of the notes (moments about the world origin; forces in units of m g):
    ``lambda >= 0``, ``sum lambda g = e_z``, ``(sum p x lambda g)_z = 0``, and the map
    ``(x, y) = (-tau_y, tau_x)``. Returns ``E, A, b, C, d`` (``A = -I``, ``b = 0``)."""
    G = np.vstack(gens)
    P = np.repeat(pos, [len(g) for g in gens], axis=0)
    tau = np.cross(P, G)  # (m, 3): moment of each generator about the origin
    C = np.vstack([G.T, tau[:, 2]])
    d = np.array([0.0, 0.0, 1.0, 0.0])
    E = np.vstack([-tau[:, 1], tau[:, 0]])
    m = len(G)
    return E, -np.eye(m), np.zeros(m), C, d


def lp_support_error(poly: ConvexPolygon, E, A, b, C, d, n_dir: int = LP_DIRECTIONS) -> float:
    """max over ``n_dir`` directions u of |h_poly(u) - max u . E lambda| (HiGHS), metres."""
    worst = 0.0
    m = E.shape[1]
    for t in np.linspace(0, 2 * np.pi, n_dir, endpoint=False):
        u = np.array([np.cos(t), np.sin(t)])
        res = linprog(-(u @ E), A_eq=C, b_eq=d, bounds=[(0, None)] * m, method="highs")
        if res.status != 0:
            return float("inf")
        worst = max(worst, abs(poly.support(u) - (-res.fun)))
    return worst


def is_inner(inner: ConvexPolygon, outer: ConvexPolygon, tol: float = 1e-9) -> bool:
    return bool(np.all(outer.contains(inner.vertices, tol=tol)))


# --------------------------------------------------------------------------------------------
# timing


def time_call(fn):
    """Median wall time (s) of ``fn()`` (see ``_common.time_call``)."""
    return _common.time_call(fn, MIN_REPEATS, MAX_REPEATS, BUDGET_S)


def stancelab_method_available(name: str) -> str | None:
    """None when the stancelab method can be imported, else the reason."""
    if name not in STANCELAB_MODULES:
        return None
    try:
        importlib.import_module(STANCELAB_MODULES[name][0])
    except ImportError as exc:
        return f"{type(exc).__name__}: {exc}"
    return None


# --------------------------------------------------------------------------------------------
# output


def machine_info():
    return _common.machine_info(ROOT, {"numpy": np.__version__, "scipy": scipy.__version__},
                                ("numba", "hpp-centroidal-dynamics", "pypoman", "pycddlib-standalone",
                                 "cvxopt"))


def fmt_us(cell):
    return "n/a" if cell is None or cell.get("time_s") is None else f"{cell['time_s'] * 1e6:.1f}"


def fmt_ratio(num, den):
    if num is None or den is None or num.get("time_s") is None or den.get("time_s") is None:
        return "n/a"
    return f"{num['time_s'] / den['time_s']:.3g}"


def fmt_dist(x):
    if x is None:
        return "n/a"
    return "inf" if not np.isfinite(x) else f"{x:.1e}"


TIME_HEADER = ["k", "N", "hpp rows", "shadow", "vertex", "projection", "batch/stance",
               "batch hpp cones/stance", "hpp get", "hpp set+get", "pypoman", "pypoman mm", "get/shadow",
               "set+get/shadow",
               "set+get/batch hpp cones", "pypoman/shadow", "pypoman mm/shadow"]
DIST_HEADER = ["k", "N", "vertices", "friction binds", "LP check", "vertex", "projection", "batch",
               "batch hpp cones", "hpp", "pypoman", "pypoman mm"]


def table_rows(rows):
    tbody, dbody = [], []
    for r in rows:
        c = r["cells"]
        tbody.append([str(r["k"]), str(r["N"]), str(r["hpp_rows"] if r["hpp_rows"] is not None else "n/a"),
                      fmt_us(c["shadow"]), fmt_us(c["vertex"]), fmt_us(c["projection"]), fmt_us(c["batch"]),
                      fmt_us(c["batch_hpp"]), fmt_us(c["hpp_get"]), fmt_us(c["hpp_total"]),
                      fmt_us(c["pypoman"]), fmt_us(c["pypoman_mm"]), fmt_ratio(c["hpp_get"], c["shadow"]),
                      fmt_ratio(c["hpp_total"], c["shadow"]), fmt_ratio(c["hpp_total"], c["batch_hpp"]),
                      fmt_ratio(c["pypoman"], c["shadow"]),
                      fmt_ratio(c["pypoman_mm"], c["shadow"])])
        h = r["hausdorff_vs_shadow"]
        nv, nl = r["shadow_vertices"], r["shadow_listed_vertices"]
        listed = "" if nl == nv else f" ({nl})"
        dbody.append([str(r["k"]), str(r["N"]), f"{r['shadow_vertices']}{listed}",
                      "yes" if r["friction_binds"] else "no", fmt_dist(r["lp_check_m"]),
                      fmt_dist(h["vertex"]), fmt_dist(h["projection"]), fmt_dist(h["batch"]),
                      fmt_dist(h["batch_hpp"]), fmt_dist(h["hpp"]), fmt_dist(h["pypoman"]),
                      fmt_dist(h["pypoman_mm"])])
    return tbody, dbody


text_table, markdown_table = _common.text_table, _common.markdown_table


def evaluate_targets(rows, batch_size):
    def t(r, name):
        c = r["cells"][name]
        return None if c is None else c["time_s"]

    out = {}
    # (a) shadow faster than hpp's getPolytopeInequalities alone, every case with k N >= 32
    cases = [r for r in rows if r["k"] * r["N"] >= 32]
    a_cases = [(r["k"], r["N"], t(r, "shadow"), t(r, "hpp_get")) for r in cases]
    a_known = [x for x in a_cases if x[2] is not None and x[3] is not None]
    a_fail = [x[:2] for x in a_known if not x[2] < x[3]]
    out["a"] = {
        "text": "shadow faster than hpp getPolytopeInequalities() alone on every case with k*N >= 32",
        "status": "n/a" if not a_known else ("FAIL" if a_fail else
                                             ("PASS" if len(a_known) == len(a_cases) else "n/a")),
        "failed_cases": a_fail,
        "also_vs_set_plus_get_failed": [(r["k"], r["N"]) for r in cases
                                        if t(r, "shadow") is not None and t(r, "hpp_total") is not None
                                        and not t(r, "shadow") < t(r, "hpp_total")],
    }
    # (b) shadow at least 5x faster than pypoman on every case (both pypoman variants)
    b_fail, b_fail_mm, b_known = [], [], 0
    for r in rows:
        s, p, pm = t(r, "shadow"), t(r, "pypoman"), t(r, "pypoman_mm")
        if s is None or p is None:
            continue
        b_known += 1
        if not p >= 5 * s:
            b_fail.append((r["k"], r["N"]))
        if pm is not None and not pm >= 5 * s:
            b_fail_mm.append((r["k"], r["N"]))
    out["b"] = {"text": "shadow at least 5x faster than pypoman (metres, its default) on every case",
                "status": "n/a" if b_known == 0 else ("PASS" if not b_fail else "FAIL"),
                "failed_cases": b_fail, "failed_cases_vs_pypoman_mm": b_fail_mm}
    # (c) cross_sections <= 50 us per stance for k = 4, N = 8
    c_rows = [r for r in rows if r["k"] == 4 and r["N"] == 8]
    tc = t(c_rows[0], "batch") if c_rows else None
    out["c"] = {"text": f"cross_sections <= 50 us per stance for k=4, N=8 (batch of {batch_size})",
                "status": "n/a" if tc is None else ("PASS" if tc <= 50e-6 else "FAIL"),
                "time_per_stance_us": None if tc is None else tc * 1e6}
    # (d) issue 17: the batch with hpp's generators at least 40x hpp set+get per stance, k = 4, N = 8
    td = t(c_rows[0], "batch_hpp") if c_rows else None
    th = t(c_rows[0], "hpp_total") if c_rows else None
    ratio = None if td is None or th is None else th / td
    out["d"] = {"text": "cross_sections with hpp's generators (explicit) at least 40x hpp setNewContacts + "
                        f"getPolytopeInequalities per stance for k=4, N=8 (batch of {batch_size})",
                "status": "n/a" if ratio is None else ("PASS" if ratio >= 40 else "FAIL"),
                "time_per_stance_us": None if td is None else td * 1e6, "ratio": ratio}
    return out


def describe_flag(f) -> str:
    if f.get("why"):
        return f["why"]
    out = f"{f['hausdorff_m']:.2e} m from shadow"
    if f.get("shadow_confirmed_by_lp"):
        out += " (shadow confirmed by the LP check"
        if f.get("answer_contains_shadow") and not f.get("shadow_contains_answer"):
            out += "; this answer is an outer approximation: too large, facets missing"
        elif f.get("shadow_contains_answer") and not f.get("answer_contains_shadow"):
            out += "; this answer is an inner approximation: too small"
        out += ")"
    return out


def write_markdown(path, report, tbody, dbody):
    m = report["machine"]
    s = report["settings"]
    lines = [
        "# bench_3d_polyhedral: polyhedral cross-section, stancelab vs hpp-centroidal-dynamics vs pypoman",
        "",
        f"Command: `{report['command']}`  ",
        f"Date: {report['date']}  ",
        f"Machine: {m['cpu_model']}, {m['cpu_count']} CPUs; Python {m['python']}, numpy {m['numpy']}, "
        f"scipy {m['scipy']}, numba {m['numba']}; hpp-centroidal-dynamics {m['hpp-centroidal-dynamics']}, "
        f"pypoman {m['pypoman']}, pycddlib-standalone {m['pycddlib-standalone']}, cvxopt {m['cvxopt']}; "
        f"OPENBLAS_CORETYPE={m['OPENBLAS_CORETYPE'] or 'unset'}; stancelab {m['stancelab_commit']}; "
        f"load average at start {', '.join(f'{x:.2f}' for x in m['loadavg_start'] or [])}, "
        f"at end {', '.join(f'{x:.2f}' for x in report['loadavg_end'] or [])}",
        "",
        f"Median wall time of one call (µs) on seeded (seed {s['seed']}) random uneven-terrain stances under "
        "gravity, hpp's cone generators given explicitly to stancelab and pypoman; `batch/stance` is one "
        f"`cross_sections` call on {s['batch']} stances (stancelab's own cones) divided by {s['batch']}, "
        "`batch hpp cones/stance` the same with hpp's generators (explicit). "
        "Ratios are the other method's time over shadow's. Stance and LP construction not timed. "
        + ("Stances: the first draw whose region is bounded, non-empty and shaped by friction (differs "
           "from the support polygon) at every N (`--friction-binds`)." if s["friction_binds"] else
           "Stances: the first draw whose region is bounded and non-empty at every N."),
        "",
        markdown_table(TIME_HEADER, tbody),
        "",
        "Hausdorff distance to the shadow polygon (m). `vertices`: the shadow polygon's corners (in "
        "parentheses the length of its vertex list when that also holds points on edges); `friction binds`: "
        "the region differs from the support polygon (else friction limits do not matter at that N). "
        "`LP check` is shadow's worst support-value error "
        f"against {LP_DIRECTIONS} HiGHS LPs, `batch` the worst over the batch against one-by-one "
        "`cross_section`. pypoman in metres is a known inner approximation (absolute 1e-4 m² / 1 cm "
        "tolerances), exempt from the 1e-6 m check.",
        "",
        markdown_table(DIST_HEADER, dbody),
        "",
        "Targets:",
        "",
    ]
    for key, tgt in report["targets"].items():
        extra = ""
        if tgt.get("failed_cases"):
            extra = f" (failed: {', '.join(f'k={k} N={n}' for k, n in tgt['failed_cases'])})"
        if key == "c" and tgt.get("time_per_stance_us") is not None:
            extra = f" ({tgt['time_per_stance_us']:.1f} µs)"
        if key == "d" and tgt.get("ratio") is not None:
            extra = f" ({tgt['time_per_stance_us']:.1f} µs per stance, {tgt['ratio']:.1f}x)"
        lines.append(f"- ({key}) {tgt['text']}: **{tgt['status']}**{extra}")
    if report["targets"]["a"]["status"] != "n/a":
        f2 = report["targets"]["a"]["also_vs_set_plus_get_failed"]
        lines.append("- (a') for reference, shadow vs hpp setNewContacts + getPolytopeInequalities "
                     "(where hpp's double description runs): "
                     + ("faster on every k*N >= 32 case" if not f2
                        else f"slower on {', '.join(f'k={k} N={n}' for k, n in f2)}"))
    flagged = report["agreement"]["flagged"]
    lines += ["", f"Agreement (exact answers within {AGREE_TOL:g} m of shadow): "
              + ("all within." if not flagged else "FLAGGED:")]
    for f in flagged:
        lines.append(f"- k={f['k']} N={f['N']} {f['method']}: " + describe_flag(f))
    if report["unavailable"]:
        lines += ["", "Not available: " + "; ".join(f"{k}: {v}" for k, v in report["unavailable"].items())]
    lines.append("")
    path.write_text("\n".join(lines))


# --------------------------------------------------------------------------------------------
# main


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small grid k in {3, 4}, N in {4, 8}, batch 100")
    ap.add_argument("--batch", type=int, default=None, help="stances per cross_sections batch (default 1000)")
    ap.add_argument("--out", type=Path, default=HERE / "results", help="output directory")
    ap.add_argument("--friction-binds", action="store_true",
                    help="only stances whose region differs from the support polygon (friction limits "
                         "matter), for every N; default: the first bounded non-empty draw")
    ap.add_argument("--seed", type=int, default=20240601, help="stance seed (default %(default)s)")
    args = ap.parse_args(argv)
    Ks, Ns = (QUICK_KS, QUICK_NS) if args.quick else (FULL_KS, FULL_NS)
    batch_size = args.batch or (100 if args.quick else 1000)
    command = " ".join([".venv/bin/python", "benchmarks/bench_3d_polyhedral.py",
                        *(argv if argv is not None else sys.argv[1:])])

    unavailable = {}
    for name in STANCELAB_MODULES:
        why = stancelab_method_available(name)
        if why:
            unavailable[name] = why
    if hcd is None:
        unavailable["hpp_get"] = unavailable["hpp_total"] = HPP_ERROR
    if pypoman is None:
        unavailable["pypoman"] = unavailable["pypoman_mm"] = PYPOMAN_ERROR
    active = [m for m in METHODS if m not in unavailable]

    info = machine_info()
    print("bench_3d_polyhedral: polyhedral cross-section of the equilibrium prism, same cones (hpp's)")
    for name, (label, _) in METHODS.items():
        print(f"  {name:>10} = {label}" + ("" if name in active else f"   [n/a: {unavailable[name]}]"))
    print(f"  stances: seeded (seed {args.seed}) random uneven terrain, k feet in a disc of radius "
          f"{FOOT_RADIUS_M} m (>= {MIN_SEP_M} m apart), normal tilt <= {MAX_TILT_DEG:.0f} deg, one mu in "
          f"{list(MU_RANGE)}; first draw whose shadow polygon is bounded and non-empty for every N"
          + (" and differs from the support polygon (--friction-binds)" if args.friction_binds else ""))
    print(f"  timing: perf_counter, median of >= {MIN_REPEATS} calls (more until {BUDGET_S} s per cell), "
          "gc off, construction not timed")
    print(f"  agreement: Hausdorff distance to shadow (m); exact answers flagged above {AGREE_TOL:g}")
    print(f"  Python {info['python']}, numpy {info['numpy']}, scipy {info['scipy']}, numba {info['numba']}, "
          f"hpp-centroidal-dynamics {info['hpp-centroidal-dynamics']}, pypoman {info['pypoman']}, "
          f"{info['cpu_count']} CPUs ({info['cpu_model']})")
    if info["loadavg_start"] is not None:
        print(f"  load average at start: {', '.join(f'{x:.2f}' for x in info['loadavg_start'])} "
              "(other processes on the machine inflate and scatter the times)")
    print(f"  grid: k in {list(Ks)}, N in {list(Ns)}; batch of {batch_size}")
    print(flush=True)

    # warm-up: numba kernels, HiGHS, GLPK, cdd before the first timed cell
    (wpos, wnor, wmu), wst, _ = make_case(4, (4,), args.seed + 1)
    for name in ("vertex", "projection"):
        if name in active:
            stance3d.cross_section(wst[4], edges=4, method=STANCELAB_MODULES[name][1])
    stance3d.cross_sections([stance3d.Stance.from_arrays(wpos, wnor, wmu)] * 4, edges=4)
    if pypoman is not None:
        E, A, b, C, d = lambda_lp(wpos, hpp_generators(wnor, wmu, 4))
        pypoman.project_polytope_bretl((E, np.zeros(2)), (A, b), (C, d), init_angle=0.0)

    rows = []
    flagged = []
    hpp_failures = []
    t_start = time.perf_counter()
    for k in Ks:
        (pos, nor, mu), stances, attempt = make_case(k, Ns, args.seed, args.friction_binds)
        for N in Ns:
            st = stances[N]
            gens = hpp_generators(nor, mu, N)
            cells = dict.fromkeys(METHODS)
            polys = {}

            t, n, ref = time_call(lambda st=st, N=N: stance3d.cross_section(st, edges=N))
            cells["shadow"] = {"time_s": t, "repeats": n}
            for name in ("vertex", "projection"):
                if name in active:
                    meth = STANCELAB_MODULES[name][1]
                    try:
                        t, n, res = time_call(lambda st=st, N=N, meth=meth:
                                              stance3d.cross_section(st, edges=N, method=meth))
                    except (SolverError, StanceError) as exc:
                        flagged.append({"k": k, "N": N, "method": name, "hausdorff_m": None,
                                        "why": f"raised {type(exc).__name__}: {exc}"})
                        continue
                    cells[name] = {"time_s": t, "repeats": n}
                    polys[name] = res

            # batch (stancelab's own cones: the vectorised path)
            bst, brefs, draws = make_batch(k, N, batch_size, args.seed, args.friction_binds)
            t, n, bres = time_call(lambda bst=bst, N=N: stance3d.cross_sections(bst, edges=N))
            cells["batch"] = {"time_s": t / len(bst), "repeats": n, "batch_time_s": t,
                              "batch_size": len(bst), "draws": draws}
            batch_dist = max(r.hausdorff(q) for r, q in zip(bres, brefs, strict=True))
            # the same batch with hpp's generators, explicit (grouped by generator count)
            hst = [stance3d.Stance.from_arrays(b.positions, b.normals, b.mu,
                                               generators=hpp_generators(b.normals, float(b.mu[0]), N))
                   for b in bst]
            t, n, hres = time_call(lambda hst=hst, N=N: stance3d.cross_sections(hst, edges=N))
            cells["batch_hpp"] = {"time_s": t / len(hst), "repeats": n, "batch_time_s": t,
                                  "batch_size": len(hst)}
            batch_hpp_dist = max(r.hausdorff(stance3d.cross_section(q, edges=N))
                                 for r, q in zip(hres, hst, strict=True))

            # hpp
            hpp_rows, hpp_ok = None, None
            if hcd is not None:
                eq = hcd.Equilibrium("bench", MASS, N, hcd.SOLVER_LP_QPOASES, True, 0, False)
                P = np.ascontiguousarray(pos, dtype=float)
                Nr = np.ascontiguousarray(nor, dtype=float)
                hpp_ok = bool(eq.setNewContacts(P, Nr, mu, hcd.EQUILIBRIUM_ALGORITHM_PP))
                if hpp_ok:
                    t, n, (H, h) = time_call(eq.getPolytopeInequalities)
                    cells["hpp_get"] = {"time_s": t, "repeats": n}

                    def total(eq=eq, P=P, Nr=Nr, mu=mu):
                        ok = eq.setNewContacts(P, Nr, mu, hcd.EQUILIBRIUM_ALGORITHM_PP)
                        return ok, eq.getPolytopeInequalities()

                    t, n, (ok2, (H2, h2)) = time_call(total)
                    cells["hpp_total"] = {"time_s": t, "repeats": n}
                    hpp_ok = hpp_ok and bool(ok2)
                    hpp_rows = int(H.shape[0])
                    polys["hpp"] = hpp_polygon(H, h)
                    polys["hpp_total"] = hpp_polygon(H2, h2)
                if not hpp_ok:
                    hpp_failures.append({"k": k, "N": N})

            # pypoman
            E, A, b, C, d = lambda_lp(pos, gens)
            if pypoman is not None:
                f0 = np.zeros(2)
                t, n, verts = time_call(lambda E=E, f0=f0, A=A, b=b, C=C, d=d: pypoman.project_polytope_bretl(
                    (E, f0), (A, b), (C, d), init_angle=0.0))
                cells["pypoman"] = {"time_s": t, "repeats": n, "vertices": len(verts)}
                polys["pypoman"] = ConvexPolygon.from_points(np.array(verts))
                Emm = 1e3 * E
                t, n, verts = time_call(lambda Emm=Emm, f0=f0, A=A, b=b, C=C, d=d:
                                        pypoman.project_polytope_bretl((Emm, f0), (A, b), (C, d),
                                                                       init_angle=0.0))
                cells["pypoman_mm"] = {"time_s": t, "repeats": n, "vertices": len(verts)}
                polys["pypoman_mm"] = ConvexPolygon.from_points(np.array(verts) / 1e3)

            dist = {"vertex": None, "projection": None, "batch": batch_dist, "batch_hpp": batch_hpp_dist,
                    "hpp": None,
                    "hpp_total": None, "pypoman": None, "pypoman_mm": None}
            for name, poly in polys.items():
                dist[name] = ref.hausdorff(poly)
            lp_err = lp_support_error(ref, E, A, b, C, d)
            # how much the cone convention matters: stancelab's own cones on the same contacts
            native = stance3d.cross_section(stance3d.Stance.from_arrays(pos, nor, mu), edges=N)
            native_shift = ref.hausdorff(native)
            # does friction shape the region, or is it the support polygon (friction not binding)?
            support_dist = ref.hausdorff(stance3d.support_polygon(st))
            true_vertices = len(ConvexPolygon.from_points(ref.vertices).vertices)
            pypoman_inner = None if "pypoman" not in polys else is_inner(polys["pypoman"], ref)
            checks = {"lp_check": lp_err, **{kk: v for kk, v in dist.items()
                                             if METHODS.get(kk, ("", "exact"))[1] == "exact"}}
            for name, v in checks.items():
                if v is not None and not v <= AGREE_TOL:
                    entry = {"k": k, "N": N, "method": name, "hausdorff_m": v,
                             "shadow_confirmed_by_lp": bool(lp_err <= AGREE_TOL)}
                    if name in polys:  # outer: the answer contains shadow's (facets missing)
                        entry["answer_contains_shadow"] = is_inner(ref, polys[name])
                        entry["shadow_contains_answer"] = is_inner(polys[name], ref)
                    flagged.append(entry)
            if pypoman_inner is False:
                flagged.append({"k": k, "N": N, "method": "pypoman", "hausdorff_m": dist["pypoman"],
                                "why": "not an inner approximation"})
            row = {"k": k, "N": N, "stance_attempt": attempt, "mu": mu, "positions": pos.tolist(),
                   "normals": nor.tolist(), "cells": cells, "shadow_vertices": true_vertices,
                   "shadow_listed_vertices": len(ref.vertices), "support_polygon_hausdorff_m": support_dist,
                   "friction_binds": bool(support_dist > 1e-9),
                   "shadow_pivots": ref.stats.get("pivots"), "shadow_area_m2": ref.area,
                   "hpp_rows": hpp_rows, "hpp_ok": hpp_ok, "lp_check_m": lp_err,
                   "hausdorff_vs_shadow": dist, "pypoman_inner": pypoman_inner,
                   "native_cones_hausdorff_m": native_shift}
            rows.append(row)
            bad = [f for f in flagged if f["k"] == k and f["N"] == N]
            print(f"k={k} N={N:>2}: shadow {fmt_us(cells['shadow'])} us ({true_vertices} vertices), "
                  f"vertex {fmt_us(cells['vertex'])}, projection {fmt_us(cells['projection'])}, "
                  f"batch {fmt_us(cells['batch'])}/stance, hpp get {fmt_us(cells['hpp_get'])} "
                  f"set+get {fmt_us(cells['hpp_total'])} ({hpp_rows} rows), pypoman "
                  f"{fmt_us(cells['pypoman'])} mm {fmt_us(cells['pypoman_mm'])} us; "
                  f"max dist exact {max((v for kk, v in checks.items() if v is not None), default=0):.1e} m, "
                  f"pypoman {fmt_dist(dist['pypoman'])} m; stancelab's own cones {native_shift:.1e} m away"
                  + ("  <-- DISAGREES" if bad else ""), flush=True)
    elapsed = time.perf_counter() - t_start
    for e in SELECTION_ERRORS:
        args_ = tuple(e["terrain_stance_args"])
        flagged.append({"k": e["k"], "N": e["N"], "method": "shadow", "hausdorff_m": None,
                        "why": f"raised while drawing stances: terrain_stance{args_}: {e['error']}"})

    targets = evaluate_targets(rows, batch_size)
    tbody, dbody = table_rows(rows)
    print()
    print("median time per call (us):")
    print(text_table(TIME_HEADER, tbody))
    print()
    print("Hausdorff distance to shadow (m):")
    print(text_table(DIST_HEADER, dbody))
    print()
    for key, tgt in targets.items():
        extra = ""
        if tgt.get("failed_cases"):
            extra = f"  failed: {tgt['failed_cases']}"
        if key == "c" and tgt.get("time_per_stance_us") is not None:
            extra = f"  ({tgt['time_per_stance_us']:.1f} us per stance)"
        print(f"target ({key}) {tgt['text']}: {tgt['status']}{extra}")
    if targets["b"].get("failed_cases_vs_pypoman_mm"):
        print(f"  (vs pypoman in mm, failed: {targets['b']['failed_cases_vs_pypoman_mm']})")
    if targets["a"]["status"] != "n/a":
        print(f"  for reference, shadow slower than hpp setNewContacts+getPolytopeInequalities on: "
              f"{targets['a']['also_vs_set_plus_get_failed'] or 'none'}")
    if hpp_failures:
        print(f"hpp setNewContacts returned False on: {hpp_failures}")
    print("agreement: " + ("all exact answers within " + f"{AGREE_TOL:g} m of shadow" if not flagged
                           else f"FLAGGED above {AGREE_TOL:g} m:"))
    for f in flagged:
        print(f"  k={f['k']} N={f['N']} {f['method']}: " + describe_flag(f))
    if unavailable:
        print("n/a: " + "; ".join(f"{kk}: {v}" for kk, v in unavailable.items()))
    print(f"total benchmark time {elapsed:.1f} s")

    report = {
        "benchmark": "bench_3d_polyhedral",
        "description": "median wall time of one polyhedral cross-section (CoM region) on the same cones: "
                       "stancelab shadow / vertex-enumeration / projection / batched, "
                       "hpp-centroidal-dynamics PP, pypoman Bretl; Hausdorff distance of each answer to "
                       "shadow's",
        "command": command,
        "date": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
        "machine": info,
        "settings": {"ks": list(Ks), "Ns": list(Ns), "seed": args.seed, "batch": batch_size,
                     "foot_radius_m": FOOT_RADIUS_M, "min_sep_m": MIN_SEP_M, "max_tilt_deg": MAX_TILT_DEG,
                     "noise_deg": NOISE_DEG, "mu_range": list(MU_RANGE), "min_repeats": MIN_REPEATS,
                     "budget_s": BUDGET_S, "agree_tol_m": AGREE_TOL, "lp_directions": LP_DIRECTIONS,
                     "hpp_mass_kg": MASS, "quick": args.quick, "friction_binds": args.friction_binds},
        "methods": {name: label for name, (label, _) in METHODS.items()},
        "unavailable": unavailable,
        "rows": rows,
        "targets": targets,
        "agreement": {"flagged": flagged, "hpp_failures": hpp_failures, "selection_errors": SELECTION_ERRORS},
        "elapsed_s": elapsed,
        "loadavg_end": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    stem = "bench_3d_polyhedral" + ("_friction" if args.friction_binds else "")
    (args.out / f"{stem}.json").write_text(json.dumps(report, indent=2, allow_nan=True) + "\n")
    write_markdown(args.out / f"{stem}.md", report, tbody, dbody)
    print(f"wrote {args.out / (stem + '.json')}, {args.out / (stem + '.md')}")
    return 1 if flagged else 0


if __name__ == "__main__":
    sys.exit(main())
