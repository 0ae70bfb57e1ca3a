"""What the benchmark scripts share: the timing loop, the machine record and table formatting."""

from __future__ import annotations

import gc
import os
import platform
import statistics
import subprocess
import time
from pathlib import Path

# Timings are of compiled code: in a fresh cache, tiered execution (stance2d.jit) would run the
# first calls interpreted while its warm-up compiles, and time those (HyQ's region at 2.9 ms
# instead of 0.04). Eager mode compiles on the first call, which every bench makes untimed.
# bench_first_call sets the mode of each child it times itself.
os.environ.setdefault("STANCELAB_JIT", "eager")


def time_call(fn, min_repeats: int, max_repeats: int, budget_s: float):
    """Median wall time (s) of ``fn()``: at least ``min_repeats`` runs, more until ``budget_s``
    in total (at most ``max_repeats``). The garbage collector is off during the timed calls (as
    in ``timeit``). Returns ``(median, repeats, last result)``."""
    times = []
    result = None
    gc.collect()
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        while len(times) < max_repeats:
            t0 = time.perf_counter()
            result = fn()
            times.append(time.perf_counter() - t0)
            if len(times) >= min_repeats and sum(times) >= budget_s:
                break
    finally:
        if was_enabled:
            gc.enable()
    return statistics.median(times), len(times), result


def machine_info(root: Path, versions: dict, dists: tuple = ()) -> dict:
    """Python and library ``versions`` (plus the installed version of each distribution in
    ``dists``), CPU, load average and the stancelab commit (``+dirty`` when the packages have
    uncommitted changes)."""
    versions = {**versions, **{d: version(d) for d in dists}}
    info = {
        "python": platform.python_version(),
        "implementation": platform.python_implementation(),
        **versions,
        "cpu_count": os.cpu_count(),
        "machine": platform.machine(),
        "platform": platform.platform(),
        "cpu_model": None,
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE"),
        "loadavg_start": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
        "stancelab_commit": None,
    }
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    info["cpu_model"] = line.split(":", 1)[1].strip()
                    break
    except OSError:
        info["cpu_model"] = platform.processor() or None
    try:
        info["stancelab_commit"] = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True,
            text=True, check=True, timeout=10).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--", "stance2d", "stance3d", "robots"],
            capture_output=True, text=True, check=True, timeout=10).stdout.strip()
        if dirty:
            info["stancelab_commit"] += "+dirty"
    except (OSError, subprocess.SubprocessError):
        pass
    return info


def version(dist: str) -> str | None:
    """The installed version of distribution ``dist``, or ``None``."""
    import importlib.metadata as md

    try:
        return md.version(dist)
    except md.PackageNotFoundError:
        return None


def text_table(header, body):
    widths = [max(len(h), *(len(row[i]) for row in body)) for i, h in enumerate(header)]
    lines = ["  ".join(h.rjust(w) for h, w in zip(header, widths, strict=True))]
    lines += ["  ".join(x.rjust(w) for x, w in zip(row, widths, strict=True)) for row in body]
    return "\n".join(lines)


def markdown_table(header, body):
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---:" for _ in header) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in body]
    return "\n".join(lines)
