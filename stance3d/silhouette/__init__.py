"""Silhouettes of the exact section: the polynomial system derived with sympy (:mod:`.system`)
and the boundary traced piece by piece with its contact modes (:mod:`.boundary`)."""

from .system import BROKEN, MEANINGS, SLIDING, STICKING, SilhouetteSystem, derive

__all__ = ["BROKEN", "MEANINGS", "SLIDING", "STICKING", "SilhouetteSystem", "derive"]
