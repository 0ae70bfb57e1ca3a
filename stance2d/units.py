"""The length unit a stance is solved in, shared by the 2D and 3D solvers.

Every solver tolerance (HiGHS' feasibility and optimality tolerances, the 2x2 polish, the shadow
simplex's certificate, cdd's zero tests, the projection's gap) is absolute in the problem's
units, which suit a stance of about a metre: a 1e-6 m stance would be decided to one part in a
thousand and a 1e5 m one below its own rounding. A stance is therefore solved centred on its
contacts and, outside [1/16, 16] m, in units of its own size; its result is scaled back. The
unit is a power of two, so that scaling is exact, and stances of ordinary size take the
unscaled path unchanged.
"""

from __future__ import annotations

import math

import numpy as np


def length_unit(positions: np.ndarray) -> tuple[np.ndarray, float]:
    """A reference point ``(d,)`` of ``positions`` ``(k, d)`` (m), the first contact, and the
    power of two nearest to the contacts' extent about it (their largest coordinate
    difference), or 1 when that extent is zero or between 1/16 and 16 m.

    A contact, not the centroid: the difference of two nearby floats is exact, so a stance and
    its exact translate are centred to the same coordinates (and solved identically), and equal
    coordinates stay equal (a sum of k coordinates of 1e50 is off by 1e34)."""
    centre = np.array(positions[0], dtype=float)
    extent = float(np.abs(positions - centre).max(initial=0.0))
    if extent == 0.0 or 1.0 / 16.0 <= extent <= 16.0:
        return centre, 1.0
    return centre, float(2.0 ** round(math.log2(extent)))


def is_ordinary(centre: np.ndarray, unit: float) -> bool:
    """Whether a stance of this centre and unit is solved as given: about a metre across and
    within 16 m of the origin (every other stance is centred, and scaled, first)."""
    return unit == 1.0 and float(np.abs(centre).max(initial=0.0)) <= 16.0
