"""Tiered execution (:mod:`stance2d.jit`): interpreted kernels give the compiled answers, and the
tiered mode interprets while one background warm-up fills the cache, then loads compiled code.

Each check that needs a fresh process (no overload compiled or loaded yet) runs one; the tiered
ones each get a fresh ``NUMBA_CACHE_DIR`` and warm a tiny dedicated kernel
(``STANCELAB_JIT_WARM``), not the package's ~70 s of compilation.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import stance3d as s3
from stance2d import StanceError, jit

ROOT = Path(__file__).resolve().parent.parent

# the README's two stances, the cases compared, and each result as plain lists (one JSON line)
CASES = r"""
import json, sys
import numpy as np
import stance3d as s3
from stance2d import StanceError

feet = np.array([[0.35, 0.25, 0.2], [0.35, -0.25, 0.2], [-0.35, 0.25, 0.0], [-0.35, -0.25, 0.0]])
normals = np.array([[-0.5, 0.0, 0.87], [-0.5, 0.0, 0.87], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
slope = s3.Stance.from_arrays(feet, normals, mu=0.3)
feet = np.array([[0.35, 0.25, 0.2], [0.35, -0.25, 0.1], [-0.35, 0.25, 0.0], [-0.35, -0.25, 0.05]])
normals = np.array([[-0.47, -0.17, 0.87], [-0.43, 0.25, 0.87], [0.22, -0.13, 0.97], [0.09, 0.15, 0.98]])
uneven = s3.Stance.from_arrays(feet, normals, mu=0.4)
limits = s3.ForceLimits.normal(slope, 2.0)

def v(p):
    return p.vertices.tolist()

def error(call):
    try:
        call()
    except StanceError as exc:
        return str(exc)
    return None

def cases():
    exact = s3.cross_section(uneven, friction="exact", tol=1e-6)
    return {
        "polyhedral": v(s3.cross_section(slope, edges=8).polygon),
        "batch": [v(r.polygon) for r in s3.cross_sections([slope, uneven, slope], edges=8)],
        "limited": v(s3.cross_section(slope, edges=8, force_limits=limits).polygon),
        "exact": [v(exact.inner), v(exact.outer), exact.hausdorff_bound],
        "zero normal": error(lambda: s3.Stance.from_arrays(feet, np.zeros((4, 3)), mu=0.4)),
        "mu": error(lambda: s3.Stance.from_arrays(feet, normals, mu=[0.4, 0.4, -0.1, 0.4])),
    }
"""

# every TieredDispatcher of the package, and how many have an overload (compiled or loaded)
OVERLOADS = r"""
def overloads():
    from stance2d.jit import TieredDispatcher
    mods = [m for m in list(sys.modules.values())
            if (getattr(m, "__name__", "") or "").startswith(("stance2d", "stance3d"))]
    disps = {id(d): d for m in mods for d in vars(m).values() if isinstance(d, TieredDispatcher)}
    return len(disps), sum(bool(d.overloads) for d in disps.values())
"""


def run(code: str, env: dict, timeout: float = 120) -> dict:
    """``code`` in a new process with ``env`` added; the JSON of its last line."""
    full = {**os.environ, **env, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    full.pop("NUMBA_DISABLE_JIT", None)
    res = subprocess.run([sys.executable, "-c", code], env=full, capture_output=True, text=True,
                         timeout=timeout, cwd=ROOT)
    assert res.returncode == 0, res.stderr[-3000:]
    return json.loads(res.stdout.strip().splitlines()[-1])


def test_interpreted_kernels_give_the_compiled_results(monkeypatch):
    monkeypatch.setenv(jit.ENV, "eager")
    scope: dict = {}
    exec(CASES, scope)
    compiled = json.loads(json.dumps(scope["cases"]()))
    out = run(CASES + OVERLOADS + "print(json.dumps({'cases': cases(), 'overloads': overloads()}))",
              {jit.ENV: "interpret"})
    total, loaded = out["overloads"]
    assert total >= 60 and loaded == 0, out["overloads"]  # every kernel ran interpreted
    inter = out["cases"]
    # the polyhedral kernels (simplex pivots, row checks): the same arithmetic in the same order,
    # bitwise
    for key in ("polyhedral", "batch", "limited"):
        assert inter[key] == compiled[key], key
    # the exact section: its support solves' Newton steps sum (np.sum, np.dot) in numba's order
    # compiled and numpy's pairwise / BLAS order interpreted, a few ulp per solve; the polygons'
    # vertices agree to 1e-12 m (each certified by the same code either way, gap below tol)
    for a, b in zip(inter["exact"][:2], compiled["exact"][:2], strict=True):
        assert np.asarray(a).shape == np.asarray(b).shape
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)
    assert inter["exact"][2] <= 1e-6 and compiled["exact"][2] <= 1e-6
    for key in ("zero normal", "mu"):  # the same StanceError, naming the contact and field
        assert inter[key] is not None and inter[key] == compiled[key], key


LAZY = r"""
import json, sys, threading
import numpy as np
import stance3d as s3
from stance2d import jit
from stance3d.polyhedral import simplex

imported = "numba" in sys.modules
kept = simplex.solve_batch  # a kernel kept outside its module, before the load
lazy_before = type(kept) is jit.LazyKernel and not jit.loaded()
feet = np.array([[0.35, 0.25, 0.2], [0.35, -0.25, 0.2], [-0.35, 0.25, 0.0], [-0.35, -0.25, 0.0]])
normals = np.array([[-0.5, 0.0, 0.87], [-0.5, 0.0, 0.87], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
slope = s3.Stance.from_arrays(feet, normals, mu=0.3)
out = []
def first():
    out.append(s3.cross_section(slope, edges=8).polygon.vertices.tolist())

threads = [threading.Thread(target=first) for _ in range(2)]  # two first calls at once: one load
for t in threads:
    t.start()
for t in threads:
    t.join()
mods = [m for name, m in list(sys.modules.items()) if name.split(".")[0] in ("stance2d", "stance3d")]
left = [f"{m.__name__}.{k}" for m in mods for k, v in vars(m).items() if type(v) is jit.LazyKernel]
disps = {id(v) for m in mods for v in vars(m).values() if isinstance(v, jit.TieredDispatcher)}
import tiny  # its kernels declared after the load

print(json.dumps({"numba at import": imported, "lazy before": lazy_before, "left": left,
                  "dispatchers": len(disps), "same": out[0] == out[1], "v": out[0],
                  # the module's name rebound to the dispatcher the proxy forwards to, which
                  # the section ran compiled
                  "kept forwards": simplex.solve_batch is kept.dispatcher and bool(kept.overloads),
                  "later": [type(tiny.twice).__name__, tiny.twice(1.0)]}))
"""


def test_numba_is_imported_on_the_first_kernel_call(monkeypatch, tmp_path):
    # import stance3d without numba (~0.26 s of it); the first call loads every kernel once,
    # rebinds every module-level name to its dispatcher, and gives the eager answer
    monkeypatch.setenv(jit.ENV, "eager")
    scope: dict = {}
    exec(CASES, scope)
    expected = scope["v"](s3.cross_section(scope["slope"], edges=8).polygon)
    out = run_tiny(tmp_path, LAZY, **{jit.ENV: "eager"})
    assert out["numba at import"] is False and out["lazy before"] is True
    assert out["left"] == [] and out["dispatchers"] >= 60, out
    assert out["same"] and out["v"] == expected
    assert out["kept forwards"]
    assert out["later"] == ["TieredDispatcher", 2.0]  # declared after the load: a dispatcher at once


def test_a_lazy_kernel_is_its_function_without_jit(monkeypatch):
    monkeypatch.setenv("NUMBA_DISABLE_JIT", "1")

    def f(x):
        return x * 3.0

    assert jit.kernel()(f) is f


def test_bad_mode_names_the_variable(monkeypatch):
    monkeypatch.setenv(jit.ENV, "fast")
    with pytest.raises(StanceError, match="STANCELAB_JIT"):
        jit.mode()


# a tiny kernel and its warm-up (slow enough that two processes started together both see it run)
TINY = '''
import os, time
from stance2d.jit import kernel

@kernel()
def twice(x):
    return 2.0 * x

@kernel(error_model="numpy")
def inv(x):
    return 1.0 / x  # a Python float: CPython raises at 0.0 where the compiled kernel gives inf

def warm():
    time.sleep(float(os.environ.get("TINY_SLEEP", "0")))
    if os.environ.get("TINY_FAIL"):
        raise RuntimeError("this warm-up fails")
    twice(1.0)
'''

FIRST = r"""
import json, sys, time
import tiny
from stance2d import jit
t0 = time.perf_counter()
y = tiny.twice(1.5)
out = {"y": y, "s": time.perf_counter() - t0, "compiled": bool(tiny.twice.overloads),
       "hits": len(tiny.twice.stats.cache_hits), "misses": len(tiny.twice.stats.cache_misses)}
"""


def tiny_env(tmp_path: Path, cache: str = "cache", **extra: str) -> dict:
    (tmp_path / "mods").mkdir(exist_ok=True)
    (tmp_path / "mods" / "tiny.py").write_text(TINY)
    cache = tmp_path / cache
    cache.mkdir(exist_ok=True)
    return {"NUMBA_CACHE_DIR": str(cache), jit.ENV: "tiered", jit.WARM_ENV: "tiny",
            **extra}


def run_tiny(tmp_path: Path, code: str, cache: str = "cache", **extra: str) -> dict:
    env = tiny_env(tmp_path, cache, **extra)
    return run(f"import sys; sys.path.insert(0, {str(tmp_path / 'mods')!r})\n" + code, env)


def wait_for(path_glob: Path, timeout: float = 60.0) -> list[Path]:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        found = sorted(path_glob.parent.glob(path_glob.name))
        if found:
            return found
        time.sleep(0.2)
    raise AssertionError(f"no {path_glob} after {timeout} s")


def test_tiered_first_call_interprets_while_one_warmup_runs_then_loads(tmp_path):
    # the README's polyhedral section, tiered, in a fresh cache: the right answer interpreted
    scope: dict = {}
    exec(CASES, scope)
    expected = scope["v"](s3.cross_section(scope["slope"], edges=8).polygon)
    out = run_tiny(tmp_path, CASES + OVERLOADS + textwrap.dedent("""
        r = s3.cross_section(slope, edges=8)
        print(json.dumps({"v": v(r.polygon), "overloads": overloads()}))"""))
    assert out["v"] == expected and out["overloads"][1] == 0
    wait_for(tmp_path / "cache" / "stancelab-warm-tiny-*.done")  # the warm-up it started finishes
    assert "warming tiny" in (tmp_path / "cache" / jit.LOG).read_text()
    # two processes at once in another fresh cache: one warm-up
    cache = tmp_path / "cache2"
    code = f"import sys; sys.path.insert(0, {str(tmp_path / 'mods')!r})\n" + FIRST + "print(json.dumps(out))"
    env = {**os.environ, **tiny_env(tmp_path, "cache2", TINY_SLEEP="3"),
           "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    procs = [subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.PIPE, text=True)
             for _ in range(2)]
    outs = [json.loads(p.communicate(timeout=60)[0].strip().splitlines()[-1]) for p in procs]
    for o in outs:  # both answered interpreted, during the warm-up
        assert o["y"] == 3.0 and not o["compiled"], o
    wait_for(cache / "stancelab-warm-tiny-*.done")
    log = (cache / jit.LOG).read_text()
    assert log.count("warming tiny") == 1, log  # one warm-up for the two
    # a new process loads what the warm-up compiled: a cache hit, no compilation, no interpretation
    out = run_tiny(tmp_path, FIRST + "print(json.dumps(out))", cache="cache2")
    assert out == {**out, "y": 3.0, "compiled": True, "hits": 1, "misses": 0}, out


def test_a_failed_warmup_falls_back_to_compiling(tmp_path):
    code = FIRST + textwrap.dedent("""
        first = dict(out)
        t0 = time.monotonic()
        while not tiny.twice.overloads and time.monotonic() - t0 < 60:
            time.sleep(0.1)
            tiny.twice(1.0)
        print(json.dumps({"first": first, "compiled": bool(tiny.twice.overloads),
                          "misses": len(tiny.twice.stats.cache_misses)}))""")
    out = run_tiny(tmp_path, code, TINY_FAIL="1")
    assert not out["first"]["compiled"] and out["first"]["y"] == 3.0
    assert out["compiled"] and out["misses"] == 1  # compiled in the process, as numba does
    failed = list((tmp_path / "cache").glob("stancelab-warm-tiny-*.failed"))
    assert len(failed) == 1 and "this warm-up fails" in failed[0].read_text()


def test_a_cache_without_room_for_the_lock_compiles_in_process(tmp_path):
    env = tiny_env(tmp_path)
    (Path(env["NUMBA_CACHE_DIR"]) / jit.LOCK).mkdir()  # the lock file cannot be created
    out = run_tiny(tmp_path, FIRST + "print(json.dumps(out))")
    assert out["y"] == 3.0 and out["compiled"] and out["misses"] == 1, out
    assert not (Path(env["NUMBA_CACHE_DIR"]) / jit.LOG).exists()  # no warm-up started


def test_where_cpython_raises_and_compiled_code_does_not_tiered_runs_compiled(tmp_path):
    code = FIRST + textwrap.dedent("""
        z = tiny.inv(0.0)
        print(json.dumps({"first": out, "z": str(z), "inv compiled": bool(tiny.inv.overloads)}))""")
    out = run_tiny(tmp_path, code, TINY_SLEEP="3")
    assert not out["first"]["compiled"]  # the warm-up runs: twice interpreted
    assert out["z"] == "inf" and out["inv compiled"]  # inv compiled in the process, numba's answer
    code = "import tiny\ntry:\n    tiny.inv(0.0)\nexcept ZeroDivisionError:\n    print('{\"raised\": true}')"
    assert run_tiny(tmp_path, code, "cache_interpret", **{jit.ENV: "interpret"}) == {"raised": True}


def test_a_warmup_stuck_past_the_timeout_falls_back_to_compiling(tmp_path):
    import fcntl

    for cache, age, compiled in (("stuck", jit.WARM_TIMEOUT_S + 60, True), ("running", 0.0, False)):
        lock = Path(tiny_env(tmp_path, cache)["NUMBA_CACHE_DIR"]) / jit.LOCK
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)  # held, as by a warm-up that started `age` s ago
            os.utime(lock, (time.time() - age,) * 2)
            out = run_tiny(tmp_path, FIRST + "print(json.dumps(out))", cache)
        finally:
            os.close(fd)
        # stuck: compiled in the process; running: interpreted meanwhile
        assert out["y"] == 3.0 and out["compiled"] is compiled and out["misses"] == int(compiled), out


def test_without_numba_cache_dir_the_warmup_lives_where_numba_caches(tmp_path):
    # numba's locator: the kernels' source folder's __pycache__ (here the tiny module's)
    env = tiny_env(tmp_path, "unused")
    code = (f"import sys; sys.path.insert(0, {str(tmp_path / 'mods')!r})\n" + FIRST
            + "print(json.dumps(out))")
    full = {**os.environ, **env, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    full.pop("NUMBA_CACHE_DIR")
    res = subprocess.run([sys.executable, "-c", code], env=full, capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr[-3000:]
    assert json.loads(res.stdout.strip().splitlines()[-1])["y"] == 3.0
    wait_for(tmp_path / "mods" / "__pycache__" / "stancelab-warm-tiny-*.done")
    assert not any((tmp_path / "unused").iterdir())


def test_a_process_past_its_interpreted_budget_compiles(tmp_path):
    # a warm-up that runs (its lock held, fresh) keeps calls interpreted, until the process has
    # spent BUDGET_S in interpreted calls: then it compiles for itself
    import fcntl

    lock = Path(tiny_env(tmp_path, "budget")["NUMBA_CACHE_DIR"]) / jit.LOCK
    code = FIRST + textwrap.dedent("""
        first = dict(out)
        jit._WARM.interpreted = jit.BUDGET_S  # as if the budget were spent
        y = tiny.twice(2.0)
        print(json.dumps({"first": first, "y": y, "compiled": bool(tiny.twice.overloads),
                          "misses": len(tiny.twice.stats.cache_misses)}))""")
    fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        out = run_tiny(tmp_path, code, "budget")
    finally:
        os.close(fd)
    assert not out["first"]["compiled"] and out["first"]["y"] == 3.0  # within budget: interpreted
    assert out["y"] == 4.0 and out["compiled"] and out["misses"] == 1, out
