"""Shared pytest configuration: a bounded, derandomized hypothesis profile so the suite stays fast
and reproducible.

``deadline=None``: single examples run several HiGHS LPs and their time varies with the machine
load; the example budget, not a per-example deadline, bounds the suite's runtime.
"""

from __future__ import annotations

import os
import sys

from hypothesis import HealthCheck, settings

sys.path.insert(0, os.path.dirname(__file__))  # `import strategies` from any test module

# The default profile is derandomized so that CI and `make test` see the same examples on every
# run (a failure is reproducible, not a coin toss); "thorough" explores new random examples
# with a larger budget and is how new edge cases are hunted.
settings.register_profile(
    "stance2d",
    max_examples=150,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("thorough", parent=settings.get_profile("stance2d"), max_examples=2000,
                          derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "stance2d"))


def _share_loaded_robots() -> None:
    """Load each catalog robot once per test process: parsing a URDF and its meshes costs 0.5-3 s,
    and the suite lumps the same eleven robots hundreds of times. Only the test process shares
    them (the package itself keeps no global state); no test mutates a loaded model, and the
    tests that check a model independently load their own copy from example_robot_data."""
    import functools
    import importlib

    # the modules, not the functions ``robots`` re-exports under the same names
    catalog, lump = importlib.import_module("robots.catalog"), importlib.import_module("robots.lump")
    shared = functools.lru_cache(maxsize=None)(catalog.load)
    catalog.load = shared
    lump.load = shared


_share_loaded_robots()
