"""The first call in a fresh install: ``import stance3d`` and the first polyhedral and exact
cross-sections while numba compiles their kernels into an empty cache.

Each measurement is a new Python process (``sys.executable``) with ``NUMBA_CACHE_DIR`` set to a
fresh temporary directory (removed afterwards), so nothing compiled before is reused; the
package's own ``__pycache__`` of ``.pyc`` files is left alone (that is what pip's install
writes). A child times, with ``time.perf_counter``:

* ``import``: ``import stance3d`` (and numpy, which it imports first);
* ``first``: the README's call, ``cross_section(stance, edges=8)`` (polyhedral) or
  ``cross_section(stance, friction="exact", tol=1e-6)`` (exact), which compiles the kernels
  the call reaches (and only those), with the CPU time of the process during that call;
* ``second``: the same call again (compiled);
* ``warm``: the first call of one more process that finds the cache the first one wrote (what
  every later process pays: numba loading its cached machine code).

Every figure is the median over ``--runs`` (default 3) fresh-cache processes per case. The
machine is shared, so the load average is recorded at the start and at the end; under load the
wall times grow (the CPU times less so).

    .venv/bin/python benchmarks/bench_first_call.py            # 3 runs per case (~2 min)
    .venv/bin/python benchmarks/bench_first_call.py --runs 1   # one run (~40 s)

Writes ``bench_first_call.json`` and ``bench_first_call.md`` into ``--out`` (default
``benchmarks/results``). Targets (reported, not asserted): import within 0.5 s, the first
polyhedral section within 5 s and the first exact one within 10 s.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from _common import machine_info, markdown_table, text_table  # noqa: E402

TARGETS = {"import": 0.5, "polyhedral": 5.0, "exact": 10.0}

# The child: the README's two examples (one per process, so each compiles only what it needs).
CHILD = r"""
import json, resource, sys, time

def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime

t0 = time.perf_counter()
import numpy as np
import stance3d as s3
out = {"import": time.perf_counter() - t0}
case = sys.argv[1]
if case != "import":
    if case == "polyhedral":
        feet = np.array([[0.35, 0.25, 0.2], [0.35, -0.25, 0.2], [-0.35, 0.25, 0.0], [-0.35, -0.25, 0.0]])
        normals = np.array([[-0.5, 0.0, 0.87], [-0.5, 0.0, 0.87], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
        stance = s3.Stance.from_arrays(feet, normals, mu=0.3)
        call = lambda: s3.cross_section(stance, edges=8)
    else:
        feet = np.array([[0.35, 0.25, 0.2], [0.35, -0.25, 0.1], [-0.35, 0.25, 0.0], [-0.35, -0.25, 0.05]])
        normals = np.array([[-0.47, -0.17, 0.87], [-0.43, 0.25, 0.87], [0.22, -0.13, 0.97],
                            [0.09, 0.15, 0.98]])
        stance = s3.Stance.from_arrays(feet, normals, mu=0.4)
        call = lambda: s3.cross_section(stance, friction="exact", tol=1e-6)
    t0, c0 = time.perf_counter(), cpu()
    region = call()
    out["first"], out["first_cpu"] = time.perf_counter() - t0, cpu() - c0
    t0 = time.perf_counter()
    call()
    out["second"] = time.perf_counter() - t0
    out["area"] = float(region.area if case == "polyhedral" else region.inner.area)
print(json.dumps(out))
"""


def child(case: str, cache: str) -> dict:
    """One process of ``case`` with ``NUMBA_CACHE_DIR=cache``; its JSON line."""
    env = {**os.environ, "NUMBA_CACHE_DIR": cache}
    env.pop("NUMBA_DISABLE_JIT", None)
    res = subprocess.run([sys.executable, "-W", "ignore", "-c", CHILD, case], capture_output=True, text=True,
                         env=env, cwd=HERE.parent, timeout=900)
    if res.returncode != 0:
        raise RuntimeError(f"{case} child failed:\n{res.stderr[-2000:]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def measure(case: str, runs: int) -> dict:
    """``runs`` fresh-cache processes of ``case``, each followed by one warm-cache process."""
    fresh, warm = [], []
    for _ in range(runs):
        cache = tempfile.mkdtemp(prefix="numba-first-call-")
        try:
            fresh.append(child(case, cache))
            if case != "import":
                warm.append(child(case, cache))
        finally:
            shutil.rmtree(cache, ignore_errors=True)
    med = {key: statistics.median(r[key] for r in fresh) for key in fresh[0]}
    if warm:
        med["warm"] = statistics.median(r["first"] for r in warm)
    return {"median": med, "fresh": fresh, "warm": warm}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3, help="fresh-cache processes per case (default 3)")
    ap.add_argument("--out", type=Path, default=HERE / "results", help="output directory")
    args = ap.parse_args()
    import numba
    import numpy as np

    machine = machine_info(HERE.parent, {"numpy": np.__version__, "numba": numba.__version__}, ("llvmlite",))
    t0 = time.perf_counter()
    cases = {case: measure(case, args.runs) for case in ("import", "polyhedral", "exact")}
    machine["loadavg_end"] = list(os.getloadavg()) if hasattr(os, "getloadavg") else None
    imp = statistics.median(r["import"] for c in cases.values() for r in c["fresh"])
    rows = [["import stance3d", f"{imp:.2f}", "", "", "", f"{TARGETS['import']:g}",
             "yes" if imp <= TARGETS["import"] else "no"]]
    for case in ("polyhedral", "exact"):
        m = cases[case]["median"]
        met = "yes" if m["first"] <= TARGETS[case] else "no"
        rows.append([f"first {case} section", f"{m['first']:.2f}", f"{m['first_cpu']:.2f}",
                     f"{m['warm']:.3f}", f"{m['second'] * 1e3:.2f}", f"{TARGETS[case]:g}", met])
    header = ["what", "wall s", "CPU s", "warm-cache s", "compiled ms", "target s", "met"]
    report = {"runs": args.runs, "import_median_s": imp, "cases": cases, "targets_s": TARGETS,
              "machine": machine, "elapsed_s": time.perf_counter() - t0}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "bench_first_call.json").write_text(json.dumps(report, indent=1))
    def fmt(avg):
        return "/".join(f"{x:.2f}" for x in avg) if avg else "?"

    load = (f"load average {fmt(machine['loadavg_start'])} at the start, "
            f"{fmt(machine['loadavg_end'])} at the end")
    md = ["# bench_first_call", "",
          f"`benchmarks/bench_first_call.py --runs {args.runs}`: medians of {args.runs} processes per case, "
          "each with an empty `NUMBA_CACHE_DIR`; import over all of them "
          f"({machine.get('cpu_model')}, {machine['cpu_count']} CPUs, numba {numba.__version__}, "
          f"commit {machine['stancelab_commit']}, {load}).", "",
          markdown_table(header, rows), "",
          "wall s / CPU s: the first call with an empty cache (compiling); warm-cache s: the first call of "
          "a later process (loading the cache); compiled ms: the second call in the same process."]
    (args.out / "bench_first_call.md").write_text("\n".join(md) + "\n")
    print(text_table(header, rows))
    print(load)
    return 0


if __name__ == "__main__":
    sys.exit(main())
