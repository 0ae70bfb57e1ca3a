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

