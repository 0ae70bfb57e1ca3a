"""The package's numba kernels: compiled with numba's on-disk cache, tiered, and numba imported on
the first call.

:func:`kernel` replaces ``numba.njit(cache=True, ...)`` on every kernel of the package. Two things
happen behind it:

- **Tiered execution** (:mod:`stance2d.tiered`): in a fresh install, while a background warm-up
  compiles the kernels, a call runs the kernel's Python function instead of waiting ~15-20 s
  for numba; ``STANCELAB_JIT`` = ``tiered`` (default) / ``eager`` / ``interpret`` (:func:`mode`).
- **numba imported on first use.** numba's import is ~0.26 s of a quiet 0.43 s
  ``import stance3d`` (``benchmarks/bench_first_call.py``), and a script that only builds
  stances, reads a robot or draws a figure never needs it. So at import a kernel is a small
  :class:`LazyKernel` holding its Python function. The first call of any kernel imports numba,
  builds every kernel's dispatcher (a :class:`stance2d.tiered.TieredDispatcher`) and rebinds
  each module-level name bound to a :class:`LazyKernel` to its dispatcher, in every module of
  the packages that declared kernels. Rebinding is what lets compiled code call other kernels:
  numba types a kernel's globals when it compiles it, and it types dispatchers, not proxies.
  A kernel declared after that (a module imported later) is a dispatcher at once. A
  :class:`LazyKernel` kept elsewhere (a container, a closure) still works from Python: it
  forwards to its dispatcher.

With ``NUMBA_DISABLE_JIT=1`` in the environment a kernel is its plain Python function, as
under ``numba.njit``.

State: the kernels declared before numba was imported (:data:`_PENDING`) and whether it has been
(:data:`_LOADED`), one record per process, guarded by a lock (two threads' first calls load
once).
"""

from __future__ import annotations

import os
import sys
import threading

from .errors import StanceError

ENV = "STANCELAB_JIT"
MODES = ("tiered", "eager", "interpret")
WARM_ENV = "STANCELAB_JIT_WARM"
# the warm-up modules, widest first: the first whose package this process has imported
WARMUPS = ("stance3d.warm", "stance2d.warm")
LOCK = "stancelab-warm.lock"
LOG = "stancelab-warm.log"
POLL_S = 0.2  # how often a process that interprets looks at the warm-up's state
# seconds of interpreted calls a process may spend before it compiles for itself: a first call
# or a few (the README's exact section takes 1.6-2.3 s interpreted) answer at once, and a loop
# of many calls in a fresh install (a study's worker) costs at most this more than eager mode,
# instead of running ~300x slower until the warm-up is done
BUDGET_S = 10.0
WARM_TIMEOUT_S = 900.0  # a warm-up running longer (~70 s of CPU here) is taken as stuck

_PENDING: list[LazyKernel] = []  # declared before numba was imported, in declaration order
_LOADED = False
_LOAD_LOCK = threading.RLock()
# the names stance2d.tiered provides, read through this module (tests, tools)
_TIERED = ("TieredDispatcher", "_WARM", "fingerprint", "cache_dir", "warm_module")


def mode() -> str:
    """The execution mode named by ``STANCELAB_JIT`` (default ``tiered``)."""
    value = os.environ.get(ENV, "tiered").strip().lower() or "tiered"
    if value not in MODES:
        raise StanceError(f"{ENV}={os.environ[ENV]!r}: must be one of {', '.join(MODES)}")
    return value


def _jit_disabled() -> bool:
    """numba's ``NUMBA_DISABLE_JIT``, read as numba reads it (an integer, 0 when unset)."""
    try:
        return bool(int(os.environ.get("NUMBA_DISABLE_JIT", "0") or 0))
    except ValueError:
        return False


class LazyKernel:
    """A kernel before numba is imported: its Python function and compile options. Calling it
    (or reading a dispatcher attribute such as ``overloads``) loads every kernel (module
    docstring) and forwards to its dispatcher."""

    def __init__(self, func, options: dict):
        self.py_func = func
        self.options = options
        self.dispatcher = None
        self.__name__ = func.__name__
        self.__qualname__ = func.__qualname__
        self.__module__ = func.__module__
        self.__doc__ = func.__doc__
        self.__wrapped__ = func

    def __call__(self, *args, **kws):
        disp = self.dispatcher
        return (_load(self) if disp is None else disp)(*args, **kws)

    def __getattr__(self, name):
        if name.startswith("__"):  # copy, pickle and inspect probe dunders: not a reason to load
            raise AttributeError(name)
        disp = self.dispatcher
        return getattr(_load(self) if disp is None else disp, name)

    def __repr__(self) -> str:
        return f"<stancelab kernel {self.__module__}.{self.__qualname__} (numba not imported yet)>"


def _dispatcher(func, options: dict):
    from .tiered import TieredDispatcher

    disp = TieredDispatcher(py_func=func, locals={}, targetoptions=options)
    disp.enable_caching()
    return disp


def kernel(**options):
    """``numba.njit(cache=True, **options)`` with tiered execution (:mod:`stance2d.tiered`) and
    numba imported on the first call (module docstring). Compiled kernels call it as any numba
    function."""
    targetoptions = {"nopython": True, "boundscheck": None, **options}

    def wrap(func):
        if _jit_disabled():
            return func
        with _LOAD_LOCK:
            if _LOADED:
                return _dispatcher(func, targetoptions)
            lazy = LazyKernel(func, targetoptions)
            _PENDING.append(lazy)
            return lazy

    return wrap


def _load(lazy: LazyKernel):
    """Import numba, build the dispatcher of every pending kernel and rebind the module-level
    names bound to them (module docstring); ``lazy``'s dispatcher."""
    global _LOADED
    with _LOAD_LOCK:
        if not _LOADED:
            pending = list(_PENDING)
            for k in pending:
                k.dispatcher = _dispatcher(k.py_func, k.options)
            tops = {k.__module__.split(".")[0] for k in pending}
            for name, module in list(sys.modules.items()):
                if name.split(".")[0] not in tops or module is None:
                    continue
                space = getattr(module, "__dict__", None) or {}
                for attr, value in list(space.items()):
                    if type(value) is LazyKernel:
                        space[attr] = value.dispatcher
            _PENDING.clear()
            _LOADED = True
    return lazy.dispatcher


def loaded() -> bool:
    """Whether numba is imported and the kernels' dispatchers built (a kernel call now pays
    neither)."""
    return _LOADED


def __getattr__(name: str):
    if name in _TIERED:
        from . import tiered

        return getattr(tiered, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def main(argv: list[str]) -> int:
    """The warm-up process's entry point (:func:`stance2d.tiered.main`)."""
    from .tiered import main as tiered_main

    return tiered_main(argv)
