"""stance2d: the planar core of stancelab (Or & Rimon, sections 1-5 and the appendix).

Feasible equilibrium strips (Theorem 1), pairwise hulls and essential contacts (Prop. 2.1,
Cor. 2.2), the five-strip construction (Lemmas 3.1, 3.2), the line sweep (appendix), robust
parallelograms (Theorem 2), and the convex-polygon geometry the 3D code reuses.
"""

from .contact import MU_MAX, Contact, Stance
from .errors import NotUpwardError, SolverError, StanceError
from .graphical import PairwiseStrip, pairwise_strip
from .hull import hull_strip
from .oracle import balancing_forces, is_feasible, is_robust
from .polygon import ConvexPolygon
from .robust import RobustRegion, robust_region
from .strip import FeasibleStrip, essential_contacts, feasible_strip
from .sweep import line_sweep
from .wrench import Wrench, WrenchBox, WrenchPolygon

__all__ = [
    "MU_MAX",
    "Contact",
    "ConvexPolygon",
    "FeasibleStrip",
    "NotUpwardError",
    "PairwiseStrip",
    "RobustRegion",
    "SolverError",
    "Stance",
    "StanceError",
    "Wrench",
    "WrenchBox",
    "WrenchPolygon",
    "balancing_forces",
    "essential_contacts",
    "feasible_strip",
    "hull_strip",
    "is_feasible",
    "is_robust",
    "line_sweep",
    "pairwise_strip",
    "robust_region",
]
