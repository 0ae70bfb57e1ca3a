# make demo: the main job. make test: the test suite. Both bootstrap .venv on a fresh machine.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
BENCH_STAMP := $(VENV)/.installed-bench

.PHONY: demo test lint bench clean

# numba's cache keys a compiled kernel on its own source file only, so a kernel that calls
# another file's kernel would reload stale machine code after that file changed (numba issue
# 6845). The suite and the demo use a cache keyed by the hash of every package source instead:
# an unchanged tree reuses it, any change recompiles, and older keys are removed.
NUMBA_KEY := $(shell find stance2d stance3d robots -name '*.py' | LC_ALL=C sort | xargs cat | sha1sum | cut -c1-16)
NUMBA_DIR := .numba-cache
export NUMBA_CACHE_DIR := $(CURDIR)/$(NUMBA_DIR)/$(NUMBA_KEY)
PRUNE_CACHE = find $(NUMBA_DIR) -mindepth 1 -maxdepth 1 ! -name $(NUMBA_KEY) -exec rm -rf {} + 2>/dev/null || true

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

# the main job: a quadruped on a 20 degree slope (its region, support polygon and CoM margin;
# a top view PNG, a 3D scene .glb and the JSON analysis in stancelab-out/, replaced on a rerun)
demo: $(STAMP)
	@$(PRUNE_CACHE)
	MPLBACKEND=Agg $(BIN)/stancelab analyse anymal --terrain slope:20 --mu 0.6 --out stancelab-out --force

# one pytest worker per core (pytest-xdist): the suite is CPU-bound, and a 2-core machine halves it.
# STANCELAB_JIT=eager: the suite tests the compiled kernels (compiling them in its workers on a
# first run, as numba does) and starts no background warm-up; the demo runs tiered (stance2d.jit)
test: $(STAMP)
	@$(PRUNE_CACHE)
	STANCELAB_JIT=eager MPLBACKEND=Agg $(BIN)/python -m pytest -n auto
	$(BIN)/ruff check .

lint: $(STAMP)
	$(BIN)/ruff check .

# the benchmarks' reference libraries: the bench extra, plus pypoman without its declared
# dependency pycddlib (its sdist does not build here; pycddlib-standalone provides the same cdd module)
$(BENCH_STAMP): $(STAMP) pyproject.toml
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	$(BIN)/python -m pip install --quiet --no-deps 'pypoman>=2.0,<3'
	touch $(BENCH_STAMP)

bench: $(BENCH_STAMP)
	$(BIN)/python benchmarks/bench_2d.py
	MPLBACKEND=Agg $(BIN)/python benchmarks/bench_3d_polyhedral.py
	$(BIN)/python benchmarks/bench_3d_exact.py
	$(BIN)/python benchmarks/bench_robots.py
	MPLBACKEND=Agg $(BIN)/python benchmarks/bench_boundary.py
	$(BIN)/python benchmarks/bench_robust3d.py
	$(BIN)/python benchmarks/bench_actuation.py
	$(BIN)/python benchmarks/bench_exact_limits.py
	$(BIN)/python benchmarks/bench_first_call.py

clean:
	rm -rf $(VENV) build *.egg-info $(NUMBA_DIR)
