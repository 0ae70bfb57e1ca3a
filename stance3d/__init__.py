"""stance3d: the equilibrium prism of 3D multi-contact stances (section 6 of Or & Rimon).

Polyhedral friction: :func:`cross_section` (shadow-vertex simplex, double description, or
iterative projection), :func:`cross_sections` for batches, and :func:`support_polygon`.
"""

from stance2d.errors import NotUpwardError, SolverError, StanceError

from .contact import Contact, Stance, cone_edges, rotation_z, tangent_frame
from .oracle import balancing_forces, is_feasible
from .problem import Projection, Wrench3, projection, section_frame
from .section import CrossSection, cross_section, cross_sections, support_polygon

__all__ = [
    "Contact",
    "CrossSection",
    "NotUpwardError",
    "Projection",
    "SolverError",
    "Stance",
    "StanceError",
    "Wrench3",
    "balancing_forces",
    "cone_edges",
    "cross_section",
    "cross_sections",
    "is_feasible",
    "projection",
    "rotation_z",
    "section_frame",
    "support_polygon",
    "tangent_frame",
]
