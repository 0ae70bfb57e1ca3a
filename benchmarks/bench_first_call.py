"""The first call in a fresh install: ``import stance3d`` and the first polyhedral and exact
cross-sections with an empty numba cache, tiered (the default, :mod:`stance2d.jit`) and eager.

Each run makes a fresh temporary ``NUMBA_CACHE_DIR`` (removed afterwards) per mode and times new
Python processes (``sys.executable``) with ``time.perf_counter``; the package's own
``__pycache__`` of ``.pyc`` files is left alone (that is what pip's install writes), and the
import is also timed from a copy of the packages' sources without ``.pyc`` (the first import of a
fresh editable install, or every import under ``PYTHONDONTWRITEBYTECODE``):

* tiered (``STANCELAB_JIT`` unset), one cache for the run: a polyhedral process (its first
  kernel call starts the background warm-up), then an exact one while that warm-up runs (as a
  second script would: it finds the warm-up under way and starts none). Each reports
  ``import`` (``import stance3d`` with numpy; it does not import numba), ``stance`` (the first
  ``Stance.from_arrays``: the first kernel call, which imports numba), ``first`` (the README's call,
  ``cross_section(stance, edges=8)`` or ``cross_section(stance, friction="exact", tol=1e-6)``,
  interpreted) with its CPU time, and ``second`` (the same call again, still interpreted);
* ``warm-up``: from the start of the polyhedral process's first call until the warm-up's marker
  file appears (compiled code for every common entry point in the cache), and the warm-up
  process's own wall and CPU time (it runs at ``nice 10``, on the other core of a 2-core
  machine);
* ``after``: the first call of a new process once the warm-up is done (numba loading its cache),
  and its second call (compiled);
* eager (``STANCELAB_JIT=eager``, plain numba, the behaviour before tiering), one fresh cache per
  case: ``first`` compiles the kernels the call reaches (and only those), with its CPU time.

Every figure is the median over ``--runs`` runs (default 1). The machine is shared, so the load
average is recorded at the start and at the end; under load the wall times grow (the CPU times
less so).

    .venv/bin/python benchmarks/bench_first_call.py            # one run (~2 min: the warm-up ~70 s)
    .venv/bin/python benchmarks/bench_first_call.py --runs 3   # three (~6 min)

Writes ``bench_first_call.json`` and ``bench_first_call.md`` into ``--out`` (default
``benchmarks/results``). Targets (reported, not asserted): import within 0.5 s, the first
polyhedral section within 5 s and the first exact one within 10 s.
"""

from __future__ import annotations

import argparse
import glob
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

# The child: the README's two examples (one per process, so each compiles or interprets only what
# it needs), or the import alone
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
if case == "import":
    print(json.dumps(out))
    sys.exit(0)
if case == "polyhedral":
    feet = np.array([[0.35, 0.25, 0.2], [0.35, -0.25, 0.2], [-0.35, 0.25, 0.0], [-0.35, -0.25, 0.0]])
    normals = np.array([[-0.5, 0.0, 0.87], [-0.5, 0.0, 0.87], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
    mu, options = 0.3, {"edges": 8}
else:
    feet = np.array([[0.35, 0.25, 0.2], [0.35, -0.25, 0.1], [-0.35, 0.25, 0.0], [-0.35, -0.25, 0.05]])
    normals = np.array([[-0.47, -0.17, 0.87], [-0.43, 0.25, 0.87], [0.22, -0.13, 0.97],
                        [0.09, 0.15, 0.98]])
    mu, options = 0.4, {"friction": "exact", "tol": 1e-6}
t1 = time.perf_counter()
stance = s3.Stance.from_arrays(feet, normals, mu=mu)
out["stance"] = time.perf_counter() - t1
call = lambda: s3.cross_section(stance, **options)
out["start"] = time.time()
t0, c0 = time.perf_counter(), cpu()
region = call()
out["first"], out["first_cpu"] = time.perf_counter() - t0, cpu() - c0
t0 = time.perf_counter()
call()
out["second"] = time.perf_counter() - t0
out["area"] = float(region.area if case == "polyhedral" else region.inner.area)
print(json.dumps(out))
"""

MARKER = "stancelab-warm-stance3d.warm-*.done"


def child(case: str, cache: str, mode: str | None = None, tree: str | None = None) -> dict:
    """One process of ``case`` with ``NUMBA_CACHE_DIR=cache`` and ``STANCELAB_JIT=mode`` (None:
    unset, the default tiered mode), run in ``tree`` when given (a copy of the packages' sources
    without ``.pyc``, imported from there with ``PYTHONDONTWRITEBYTECODE``: every stancelab module
    compiled from source, numpy and numba from their installed ``.pyc``); its JSON line."""
    env = {**os.environ, "NUMBA_CACHE_DIR": cache}
    if tree:
        env["PYTHONDONTWRITEBYTECODE"] = "1"
    for var in ("NUMBA_DISABLE_JIT", "STANCELAB_JIT", "STANCELAB_JIT_WARM"):
        env.pop(var, None)
    if mode:
        env["STANCELAB_JIT"] = mode
    res = subprocess.run([sys.executable, "-W", "ignore", "-c", CHILD, case], capture_output=True, text=True,
                         env=env, cwd=tree or HERE.parent, timeout=900)
    if res.returncode != 0:
        raise RuntimeError(f"{case} child failed:\n{res.stderr[-2000:]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def wait_warmup(cache: str, timeout: float = 900.0) -> dict:
    """Wait for the warm-up's marker in ``cache``: its time (``time.time()``) and the warm-up's
    own wall and CPU seconds."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        found = glob.glob(os.path.join(cache, MARKER))
        if found:
            info = json.loads(Path(found[0]).read_text())
            return {"at": os.stat(found[0]).st_mtime, **info}
        failed = glob.glob(os.path.join(cache, MARKER.replace(".done", ".failed")))
        if failed:
            raise RuntimeError(f"the warm-up failed:\n{Path(failed[0]).read_text()[-2000:]}")
        time.sleep(0.2)
    raise RuntimeError(f"no warm-up marker in {cache} after {timeout} s")


def one_run() -> dict:
    """One run: the tiered processes, the warm-up, the after-warm-up ones, the eager ones."""
    out = {}
    cache = tempfile.mkdtemp(prefix="numba-first-call-")
    try:
        out["tiered"] = {case: child(case, cache) for case in ("polyhedral", "exact")}
        warm = wait_warmup(cache)
        out["warmup"] = {"until_s": warm["at"] - out["tiered"]["polyhedral"]["start"],
                         "wall_s": warm["wall_s"], "cpu_s": warm["cpu_s"]}
        out["after"] = {case: child(case, cache) for case in ("polyhedral", "exact")}
    finally:
        shutil.rmtree(cache, ignore_errors=True)
    # the import with the packages' sources and no .pyc of them (the first import of a fresh
    # editable install; sys.path[0] is the child's working directory, so the copy is imported)
    out["cold_import"] = []
    for _ in range(3):
        cache, tree = (tempfile.mkdtemp(prefix=p) for p in ("numba-first-call-", "tree-first-call-"))
        try:
            for pkg in ("stance2d", "stance3d"):
                shutil.copytree(HERE.parent / pkg, Path(tree) / pkg,
                                ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
            out["cold_import"].append(child("import", cache, tree=tree)["import"])
        finally:
            shutil.rmtree(cache, ignore_errors=True)
            shutil.rmtree(tree, ignore_errors=True)
    out["eager"] = {}
    for case in ("polyhedral", "exact"):
        cache = tempfile.mkdtemp(prefix="numba-first-call-")
        try:
            out["eager"][case] = child(case, cache, "eager")
        finally:
            shutil.rmtree(cache, ignore_errors=True)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1, help="runs (default 1; ~2 min each)")
    ap.add_argument("--out", type=Path, default=HERE / "results", help="output directory")
    args = ap.parse_args()
    import numba
    import numpy as np

    machine = machine_info(HERE.parent, {"numpy": np.__version__, "numba": numba.__version__}, ("llvmlite",))
    t0 = time.perf_counter()
    runs = [one_run() for _ in range(args.runs)]
    machine["loadavg_end"] = list(os.getloadavg()) if hasattr(os, "getloadavg") else None

    def med(*path):
        vals = []
        for r in runs:
            v = r
            for p in path:
                v = v[p]
            vals.append(v)
        return statistics.median(vals)

    imp = statistics.median(r[m][c]["import"] for r in runs for m in ("tiered", "eager")
                            for c in ("polyhedral", "exact"))
    cold = statistics.median(x for r in runs for x in r["cold_import"])
    stance = statistics.median(r["tiered"][c]["stance"] for r in runs for c in ("polyhedral", "exact"))
    rows = [["import stance3d", f"{imp:.2f}", "", "", "", "", "", f"{TARGETS['import']:g}",
             "yes" if imp <= TARGETS["import"] else "no"],
            ["import stance3d, no .pyc", f"{cold:.2f}", "", "", "", "", "", f"{TARGETS['import']:g}",
             "yes" if cold <= TARGETS["import"] else "no"],
            ["first Stance.from_arrays (imports numba)", f"{stance:.3f}", "", "", "", "", "", "", ""]]
    for case in ("polyhedral", "exact"):
        first = med("tiered", case, "first")
        rows.append([f"first {case} section", f"{first:.3f}", f"{med('tiered', case, 'first_cpu'):.3f}",
                     f"{med('tiered', case, 'second') * 1e3:.1f}", f"{med('after', case, 'first'):.3f}",
                     f"{med('after', case, 'second') * 1e3:.2f}",
                     f"{med('eager', case, 'first'):.2f} ({med('eager', case, 'first_cpu'):.2f} CPU)",
                     f"{TARGETS[case]:g}", "yes" if first <= TARGETS[case] else "no"])
    header = ["what", "first s", "CPU s", "second ms", "after warm-up s", "compiled ms", "eager first s",
              "target s", "met"]
    warmup = {k: med("warmup", k) for k in ("until_s", "wall_s", "cpu_s")}
    areas = {case: sorted({round(r[m][case]["area"], 12) for r in runs for m in ("tiered", "after", "eager")})
             for case in ("polyhedral", "exact")}
    report = {"runs": args.runs, "import_median_s": imp, "import_no_pyc_median_s": cold,
              "first_stance_median_s": stance, "warmup_median": warmup, "areas": areas,
              "raw": runs, "targets_s": TARGETS, "machine": machine, "elapsed_s": time.perf_counter() - t0}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "bench_first_call.json").write_text(json.dumps(report, indent=1))

    def fmt(avg):
        return "/".join(f"{x:.2f}" for x in avg) if avg else "?"

    load = (f"load average {fmt(machine['loadavg_start'])} at the start, "
            f"{fmt(machine['loadavg_end'])} at the end")
    wtext = (f"warm-up: compiled code for the common entry points {warmup['until_s']:.1f} s after the first "
             f"call (its process {warmup['wall_s']:.1f} s wall, {warmup['cpu_s']:.1f} s CPU at nice 10)")
    md = ["# bench_first_call", "",
          f"`benchmarks/bench_first_call.py --runs {args.runs}`: medians of {args.runs} runs, each with "
          "empty "
          "`NUMBA_CACHE_DIR`s; import over every first process "
          f"({machine.get('cpu_model')}, {machine['cpu_count']} CPUs, numba {numba.__version__}, "
          f"commit {machine['stancelab_commit']}, {load}).", "",
          markdown_table(header, rows), "", wtext + ".", "",
          "import: `import numpy, stance3d` in every first process, with the tree's `.pyc` files as "
          "they are; no .pyc: three more processes each importing a fresh copy of the packages' "
          "sources without `.pyc` (every stancelab module compiled from source, numpy from its "
          "installed `.pyc`). numba is imported by the first kernel call, which is the "
          "first `Stance.from_arrays` (timed separately, before the section's first call). "
          "first s / CPU s / second ms: the first and second call of a fresh-cache process in the default "
          "tiered mode (interpreted while the warm-up compiles; the exact process starts while the warm-up "
          "the polyhedral one started runs); after warm-up s / compiled ms: the first and second call of a "
          "process started once the warm-up is done (loading numba's cache); eager first s: the first call "
          "with `STANCELAB_JIT=eager` in a fresh cache (numba compiling in the process, the behaviour "
          f"before tiering). Areas in every mode: {areas}."]
    (args.out / "bench_first_call.md").write_text("\n".join(md) + "\n")
    print(text_table(header, rows))
    print(wtext)
    print(load)
    return 0


if __name__ == "__main__":
    sys.exit(main())
