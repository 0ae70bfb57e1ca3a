"""Tiered execution of the numba kernels: interpreted while a background process compiles them.

This module imports numba; :mod:`stance2d.jit` imports it on the first call of any kernel
(:func:`stance2d.jit.kernel`), so that importing the package does not pay numba's import.

Why: numba compiles a kernel on its first call. In a fresh install (an empty numba cache) the
first polyhedral cross-section paid 14.8 s of compilation and the first exact one 19.6 s
(``benchmarks/bench_first_call.py --runs 3``), after months of trimming the compiled code.
The same kernels run by CPython (``NUMBA_DISABLE_JIT=1``) answer those two calls in 8 ms and
1.36 s, with the same areas. So a first call needs no compiled code at all; what it needs is not
to wait for it. Tiered, those first calls take 16 ms and 2.3 s (1.4 s of CPU, beside the
warm-up), and the warm-up has the common entry points compiled ~65 s later (64 s of CPU at
nice 10; ``bench_first_call.py --runs 3``, load 2-4, ``benchmarks/README.md``).

How: :func:`stance2d.jit.kernel` replaces ``numba.njit(cache=True, ...)``. It builds a numba CPU dispatcher
(a :class:`TieredDispatcher`), so compiled callers link it as any numba function, with numba's
on-disk cache enabled. Only the Python path that numba's C ``__call__`` takes when no compiled
overload matches the arguments (``_compile_for_args``) is changed. In the ``tiered`` mode it

1. loads the overload from numba's cache when the cache has it (and calls that);
2. otherwise, while a background warm-up is under way, runs the kernel's Python function
   (``py_func``) instead of compiling. The kernels it calls are reached through their own
   dispatchers, which run their Python functions too (or their compiled code, if this process
   has it); where CPython raises and compiled code would not (an unchecked index past an
   array's end, a Python float divided by zero), the call is compiled and run compiled;
3. once the warm-up has finished (or failed, or cannot start), falls through to numba's own
   compilation, which loads what the warm-up wrote to the cache (or, for a signature the
   warm-up did not reach, compiles it in this process as plain numba does).

The warm-up is one process per cache location at a time, across processes (pytest-xdist
workers, process pools, Dask workers): ``python -c 'from stance2d.jit import main; ...' warm
MODULE`` at low priority (``os.nice(10)``), in its own session (it outlives a short script, and
a Ctrl-C to the script does not stop it), with the caller's numba cache directory, and with the
mode forced to ``eager``; it calls ``MODULE.warm()``, whose representative calls compile the
kernel signatures of the common entry points, and writes a marker file when done. MODULE is
``stance3d.warm`` in a process that has imported stance3d (its calls reach the polygon kernels
too), else ``stance2d.warm``; ``STANCELAB_JIT_WARM`` names another (the tests warm a tiny one).

The lock is ``stancelab-warm.lock`` in the cache directory, held with ``flock`` by the warm-up
process for its lifetime (inherited from the process that started it, and holding its pid for
whoever looks): the kernel releases it when that process ends however it ends, so a lock is
never stale and there is no take-over race. The markers ``stancelab-warm-MODULE-KEY.done`` /
``.failed`` are keyed by a fingerprint of the package sources (path, size, mtime of every
``.py``), numba's and Python's versions: a changed tree warms again. The cache directory is
``NUMBA_CACHE_DIR`` when set, else where numba's locator puts the cache of MODULE's source
(its ``__pycache__``, or the user-wide numba cache). The warm-up's output goes to
``stancelab-warm.log`` there.

Fallbacks, so a kernel is never interpreted forever and a call never waits: a cache directory
where the lock cannot be created, a platform without ``fcntl``, a warm-up that fails, dies
without its marker or has run for more than ``WARM_TIMEOUT_S``, or a process that has spent
``BUDGET_S`` (10 s) in interpreted calls: numba's in-process compilation (the ``eager``
behaviour). The budget bounds what a fresh install's loop of many calls loses against eager
mode; one call is never cut short, so a single large batch made during the warm-up runs
interpreted to its end (``STANCELAB_JIT=eager`` for such a job).

Mode (read by :func:`stance2d.jit.mode`): ``STANCELAB_JIT`` = ``tiered`` (default), ``eager``
(plain numba: compile in process on the first call; ``make test`` uses it, so the suite tests
compiled code and starts no warm-up), ``interpret`` (the Python functions, for tests: a kernel
this process has already compiled or loaded still runs compiled). It is read at each dispatch.

Interpreted and compiled results: the same code, so the same answers up to rounding where
numba and numpy differ (numba's ``np.sum`` adds in order where numpy's adds pairwise, BLAS
calls may differ). Under ``error_model="numpy"`` compiled code divides by zero into inf/nan
silently; the interpreted call runs under ``np.errstate(all="ignore")`` to match.

State: per thread, whether it runs an interpreted kernel (:data:`_LOCAL`); per process, one
record of the warm-up it found or started (:data:`_WARM`, reset in a forked child); on each
dispatcher the stamp and signatures of its cache index last read.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import os
import sys
import threading
import time
import traceback
from pathlib import Path

import numba
import numpy as np
from numba.core import config, registry, types
from numba.core.caching import FunctionCache, NullCache
from numba.core.compiler_lock import global_compiler_lock
from numba.core.dispatcher import OmittedArg

from .jit import BUDGET_S, ENV, LOCK, LOG, POLL_S, WARM_ENV, WARM_TIMEOUT_S, WARMUPS, mode

try:
    import fcntl
except ImportError:  # no flock (Windows): tiered runs as eager
    fcntl = None
_LOCAL = threading.local()  # .inside: this thread runs an interpreted kernel


class TieredDispatcher(registry.CPUDispatcher):
    """numba's CPU dispatcher whose uncompiled calls load from the cache or run interpreted
    while the warm-up compiles (module docstring)."""

    _tier_stamp = None  # the (mtime, size) of the cache index last read
    _tier_sigs: frozenset = frozenset()  # the argument types that index holds

    def _compile_for_args(self, *args, **kws):
        if getattr(_LOCAL, "inside", False):  # called by an interpreted kernel: interpreted too
            return self._interpret_inner
        m = mode()
        if (m == "tiered" and fcntl is not None and not isinstance(self._cache, NullCache)
                and _WARM.state() == "running" and _WARM.interpreted < BUDGET_S):
            entry = self._cached(args)
            return self._interpret if entry is None else entry
        if m == "interpret":
            return self._interpret
        return super()._compile_for_args(*args, **kws)

    def _interpret(self, *args):
        """The outermost interpreted call: the kernels it calls are interpreted without the
        checks of :meth:`_compile_for_args` (400 000 calls in the README's exact section, where
        each check would cost more than the call) and under one ``np.errstate``.

        Where CPython raises and compiled code does not (an index past an array's end, which
        compiled code does not check; a Python float divided by zero under
        ``error_model="numpy"``), the tiered mode compiles the kernel and runs the call compiled
        instead, so tiering never changes what a call returns; ``interpret`` lets it raise."""
        # numba's C dispatcher passes omitted defaults as OmittedArg
        args = [a.value if isinstance(a, OmittedArg) else a for a in args]
        _LOCAL.inside = True
        t0 = time.perf_counter()
        try:
            with np.errstate(all="ignore"):
                return self.py_func(*args)
        except Exception:
            if mode() != "tiered":
                raise
        finally:
            _LOCAL.inside = False
            _WARM.interpreted += time.perf_counter() - t0
        super()._compile_for_args(*args)
        return self(*args)

    @property
    def _interpret_inner(self):
        """The Python function a call from interpreted code runs (unwrapping omitted defaults
        only for a kernel that has some)."""
        if not self.py_func.__defaults__:
            return self.py_func
        return lambda *args: self.py_func(*(a.value if isinstance(a, OmittedArg) else a for a in args))

    def _cached(self, args):
        """The entry point of ``args``' overload loaded from numba's cache, or None when the cache
        lacks it. Reads the cache index only when its file changed, and types the arguments only
        when it holds something (an empty cache, the first call's case, costs one stat)."""
        cache_file = self._cache._cache_file
        try:
            st = os.stat(cache_file._index_path)
        except OSError:
            return None
        stamp = (st.st_mtime_ns, st.st_size)
        if stamp != self._tier_stamp:
            try:
                self._tier_sigs = frozenset(key[0] for key in cache_file._load_index())
            except Exception:  # a torn or foreign index: numba's own load would ignore it too
                self._tier_sigs = frozenset()
            self._tier_stamp = stamp
        if not self._tier_sigs:
            return None
        argtypes = tuple(types.Omitted(a.value) if isinstance(a, OmittedArg) else self.typeof_pyval(a)
                         for a in args)
        if argtypes not in self._tier_sigs:
            return None
        self._compilation_chain_init_hook()
        # numba's Dispatcher.compile, its cache branch only
        with global_compiler_lock:
            existing = self.overloads.get(argtypes)
            if existing is not None:
                return existing.entry_point
            cres = self._cache.load_overload(argtypes, self.targetctx)
            if cres is None:
                return None
            self._cache_hits[argtypes] += 1
            if not cres.objectmode:
                self.targetctx.insert_user_function(cres.entry_point, cres.fndesc, [cres.library])
            self.add_overload(cres)
            return cres.entry_point


def warm_module() -> str:
    """The module whose ``warm()`` the background warm-up runs (module docstring)."""
    if os.environ.get(WARM_ENV):
        return os.environ[WARM_ENV]
    for name in WARMUPS:
        if name.split(".")[0] in sys.modules:
            return name
    return WARMUPS[-1]


def _package_dir(module: str) -> Path:
    """The directory of ``module``'s top-level package (or of the module, if it has none)."""
    spec = importlib.util.find_spec(module.split(".")[0])
    if spec is None or spec.origin is None:
        raise ImportError(f"{WARM_ENV}: no module {module!r}")
    origin = Path(spec.origin).resolve()
    return origin.parent if spec.submodule_search_locations else origin


def fingerprint(module: str) -> str:
    """A key of the sources the warm-up compiles: path, size and mtime of every ``.py`` of
    ``module``'s package and of stance2d, with numba's and Python's versions."""
    h = hashlib.sha1(f"{module}|{numba.__version__}|{sys.version}".encode())
    for root in sorted({_package_dir(module), Path(__file__).resolve().parent}):
        files = sorted(root.rglob("*.py")) if root.is_dir() else [root]
        for path in files:
            st = path.stat()
            h.update(f"{path}|{st.st_size}|{st.st_mtime_ns}\n".encode())
    return h.hexdigest()[:16]


def cache_dir(module: str) -> Path:
    """Where the warm-up's lock and markers live: numba's cache directory (module docstring)."""
    if config.CACHE_DIR:
        return Path(config.CACHE_DIR)
    return Path(FunctionCache(importlib.import_module(module).warm).cache_path)


class _Warmup:
    """This process's view of the background warm-up: ``running`` while it runs (started here
    if nobody had), then ``done`` or ``failed`` for good."""

    def __init__(self):
        self.pid = os.getpid()
        self.final = None  # "done" / "failed" once known
        self.checked = -1e9  # time.monotonic() of the last look
        self.started = False  # a warm-up was started by this process
        self.interpreted = 0.0  # seconds spent in interpreted calls (BUDGET_S)
        self.proc = None  # the pid of the warm-up this process started
        self.where = self.base = None  # the cache directory, the markers' path less suffix

    def state(self) -> str:
        if self.pid != os.getpid():  # a forked child: its own view (it did not start the parent's)
            self.__init__()
        if self.final is not None:
            return self.final
        now = time.monotonic()
        if now - self.checked < POLL_S:
            return "running"
        self.checked = now
        try:
            self.final = self._look()
        except Exception:  # a cache directory without room for a lock, a module that won't import
            self.final = "failed"
        return self.final or "running"

    def _look(self):
        """``done``, ``failed``, or None while a warm-up runs (starting one if none does)."""
        module = warm_module()
        if self.base is None:
            self.where = cache_dir(module)
            self.base = self.where / f"stancelab-warm-{module}-{fingerprint(module)}"
        where, base = self.where, self.base
        done, failed = Path(f"{base}.done"), Path(f"{base}.failed")
        if self.proc is not None:  # reap ours once it ends (no zombie while this process lives)
            try:
                if os.waitpid(self.proc, os.WNOHANG)[0]:
                    self.proc = None
            except ChildProcessError:
                self.proc = None
        if done.exists():
            return "done"
        if failed.exists():
            return "failed"
        fd = os.open(where / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:  # another process's warm-up runs (its start: its pid's write)
                return "failed" if time.time() - os.fstat(fd).st_mtime > WARM_TIMEOUT_S else None
            # ours now: one that just finished may have left its marker before letting go
            if done.exists():
                return "done"
            if failed.exists() or self.started:  # ours ended without a marker: it died
                return "failed"
            self.proc = _spawn(module, fd, base, where)
            self.started = True
            return None
        finally:
            os.close(fd)  # the warm-up's inherited descriptor keeps the lock


def _spawn(module: str, fd: int, base: Path, where: Path) -> int:
    """Start the warm-up process, handing it the locked descriptor ``fd``; its pid. (posix_spawn,
    not subprocess: a Popen object of a child still running at exit warns, and the warm-up
    outlives a short script by design.)"""
    env = dict(os.environ)
    env[ENV] = "eager"
    env[WARM_ENV] = module
    if config.CACHE_DIR:
        env["NUMBA_CACHE_DIR"] = str(config.CACHE_DIR)
    # this package and the warm module importable from the child, whatever this process's sys.path
    roots = {str(Path(__file__).resolve().parent.parent), str(_package_dir(module).parent)}
    env["PYTHONPATH"] = os.pathsep.join([*sorted(roots), *filter(None, [env.get("PYTHONPATH")])])
    code = "import sys; from stance2d.jit import main; sys.exit(main(sys.argv[1:]))"
    actions = [(os.POSIX_SPAWN_OPEN, 0, os.devnull, os.O_RDONLY, 0),
               (os.POSIX_SPAWN_OPEN, 1, str(where / LOG), os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644),
               (os.POSIX_SPAWN_DUP2, 1, 2)]
    os.set_inheritable(fd, True)
    return os.posix_spawn(sys.executable, [sys.executable, "-c", code, "warm", module, str(fd), str(base)],
                          env, file_actions=actions, setsid=True)


_WARM = _Warmup()


def main(argv: list[str]) -> int:
    """The warm-up process: ``warm MODULE FD BASE`` runs ``MODULE.warm()`` holding the lock on
    descriptor FD, then writes ``BASE.done`` (or ``BASE.failed``)."""
    if len(argv) != 4 or argv[0] != "warm":
        print("usage: warm MODULE LOCK_FD MARKER_BASE", file=sys.stderr)
        return 2
    module, fd, base = argv[1], int(argv[2]), argv[3]
    try:
        os.nice(10)
    except OSError:
        pass
    os.ftruncate(fd, 0)
    os.write(fd, f"{os.getpid()}\n".encode())
    t0 = time.perf_counter()
    print(f"[{time.strftime('%Y-%m-%d %H:%M:%S')}] pid {os.getpid()}: warming {module}", flush=True)
    try:
        importlib.import_module(module).warm()
    except BaseException:
        traceback.print_exc()
        Path(f"{base}.failed").write_text(traceback.format_exc())
        return 1
    # the marker of this tree replaces older trees' ones
    for old in Path(base).parent.glob(f"stancelab-warm-{module}-*.done"):
        old.unlink(missing_ok=True)
    tmp = Path(f"{base}.done.tmp{os.getpid()}")
    wall, cpu = time.perf_counter() - t0, time.process_time()
    tmp.write_text(f'{{"wall_s": {wall:.2f}, "cpu_s": {cpu:.2f}}}\n')  # read by bench_first_call
    os.replace(tmp, f"{base}.done")
    print(f"done in {wall:.1f} s ({cpu:.1f} s CPU)", flush=True)
    return 0
