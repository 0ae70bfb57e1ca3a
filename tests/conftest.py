"""Shared pytest configuration: a bounded hypothesis profile so the 2D suite stays fast.

``deadline=None``: single examples run several HiGHS LPs and their time varies with the machine
load; the example budget, not a per-example deadline, bounds the suite's runtime.
"""

from __future__ import annotations

import os
import sys

from hypothesis import HealthCheck, settings

sys.path.insert(0, os.path.dirname(__file__))  # `import strategies` from any test module

settings.register_profile(
    "stance2d",
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("thorough", parent=settings.get_profile("stance2d"), max_examples=2000)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "stance2d"))
