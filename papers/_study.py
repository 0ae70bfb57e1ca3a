"""What the study folders of ``papers/`` share: run a spec with ``robots.study``, time it, check a
slice of it on a Dask LocalCluster, and copy the small outputs into ``results/``.

``python papers/NAME/run.py`` runs a 1/50 slice of ``spec.toml`` (about a minute) into
``data-quick/``; ``--full`` runs the whole spec into ``data/`` (resumable: rerun to finish); both
then write the report (summary tables, figures) into ``results/`` (or ``results-quick/``)
with a ``timing.json``. ``--dask N`` runs a 1/N slice on a ``LocalCluster`` of two worker
processes and checks that its rows equal the loky run's rows for the same (group, sample,
friction model), every column but timings.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from robots import study
from robots.study.cases import TIMING


def sliced(spec: study.Spec, factor: int) -> study.Spec:
    """``spec`` with every group's sample count divided by ``factor`` (a multiple of the number of
    robots kept, so each robot stays in). The rows of the samples kept are unchanged: a case
    depends on (seed, group, sample, friction), not on the counts."""
    groups = []
    for g in spec.groups:
        n = max(1, g.count // factor)
        if g.robots:
            n = max(len(g.robots), n - n % len(g.robots))
        groups.append(dataclasses.replace(g, count=n))
    return dataclasses.replace(spec, name=f"{spec.name}-1/{factor}", groups=tuple(groups))


def _keyed(df):
    keys = ["group", "sample", "friction", "disturbance", "torque_limits"]
    return df.drop(columns=["case", *TIMING]).set_index(keys).sort_index()


def dask_check(spec: study.Spec, reference: Path, factor: int, out: Path) -> dict:
    """Run a 1/``factor`` slice of ``spec`` on a LocalCluster of 2 worker processes (127.0.0.1)
    into ``out`` and compare its rows with those of the finished run in ``reference``."""
    from distributed import Client

    part = sliced(spec, factor)
    t0 = time.perf_counter()
    with study.local_cluster(n_workers=2, processes=True) as cluster, Client(cluster) as client:
        res = study.run(part, out, scheduler=client)
    seconds = time.perf_counter() - t0
    mine, ref = _keyed(study.read(out)), _keyed(study.read(reference))
    ref = ref.loc[mine.index]
    import pandas as pd

    pd.testing.assert_frame_equal(mine, ref)
    return {"slice": f"1/{factor}", "cases": part.cases, "backend": res.backend, "workers": 2,
            "seconds_with_cluster_start": seconds, "identical_rows": len(mine)}


def _git(root: Path) -> str:
    try:
        return subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, check=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _cpu_seconds() -> float:
    """CPU time (user + system, s) of this process, its live children (loky keeps its workers
    alive after a run, so their time is still readable) and its children that ended and were
    reaped (a worker loky replaced when its memory grew): the load-independent cost."""
    import resource

    import psutil

    me = psutil.Process()
    procs = [me, *me.children(recursive=True)]
    done = resource.getrusage(resource.RUSAGE_CHILDREN)
    total = done.ru_utime + done.ru_stime
    for p in procs:
        try:
            t = p.cpu_times()
            total += t.user + t.system
        except psutil.Error:
            pass
    return total


def main(here: Path, argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="the whole spec (default: a 1/50 slice)")
    ap.add_argument("--n-jobs", type=int, default=2, help="loky workers (default 2)")
    ap.add_argument("--dask", type=int, default=0, metavar="N",
                    help="also run a 1/N slice on a Dask LocalCluster and compare it with the loky run")
    ap.add_argument("--data", type=Path, default=None, help="where the Parquet chunks go")
    args = ap.parse_args(argv)
    spec = study.load(here / "spec.toml")
    if not args.full:
        spec = sliced(spec, 50)
    data = args.data or here / ("data" if args.full else "data-quick")
    results = here / ("results" if args.full else "results-quick")
    load0 = os.getloadavg()
    cpu0 = _cpu_seconds()
    res = study.run(spec, data, n_jobs=args.n_jobs)
    cpu = _cpu_seconds() - cpu0
    timing = {"command": " ".join([Path(sys.executable).name, *sys.argv]), "cases": res.cases,
              "chunks computed": res.computed, "chunks already done": res.skipped, "seconds": res.seconds,
              "cpu_seconds": cpu, "ideal_seconds_on_free_cores": cpu / max(1, args.n_jobs),
              "backend": res.backend, "n_jobs": args.n_jobs, "cpu_count": os.cpu_count(),
              "nice": os.nice(0), "loadavg_start": load0, "loadavg_end": os.getloadavg(),
              "stancelab_commit": _git(here)}
    print(f"{spec.name}: {res.cases} cases, {res.computed} chunks computed in {res.seconds:.1f} s")
    if args.dask:
        timing["dask"] = dask_check(spec, data, args.dask, data.with_name(data.name + "-dask"))
        print(f"dask slice: {timing['dask']}")
    rep = study.report(data)
    results.mkdir(exist_ok=True)
    for p in (data / "report").iterdir():
        shutil.copy2(p, results / p.name)
    (results / "timing.json").write_text(json.dumps(timing, indent=2))
    print(rep.text)
    return 0
