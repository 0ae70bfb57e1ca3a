"""stance3d: the equilibrium prism of 3D multi-contact stances (section 6 of Or & Rimon).

Polyhedral friction: :func:`cross_section` (shadow-vertex simplex, double description, or
iterative projection), :func:`cross_sections` for batches, and :func:`support_polygon`.
Exact Coulomb cones: ``cross_section(st, friction="exact", tol=...)`` gives an
:class:`ExactSection` bracketed by certified inner and outer polygons; :func:`compare_friction`
measures the polyhedral cones against it. :func:`margin` is a CoM's signed distance to the
boundary of a region. :mod:`stance3d.silhouette` derives the exact section's silhouette
system with sympy (its degrees and, where sympy can, its eliminated boundary curves), and
:func:`exact_boundary` traces a 3-contact exact section's boundary as arcs labelled by contact
mode (curved arcs, contact-line edges and ruled straight pieces) to machine precision.
:func:`conservative_polygon` is a subset of the section under gravity computed without an LP:
a support polygon that is always safe.
"""

from stance2d.errors import NotUpwardError, SolverError, StanceError

from .conservative import conservative_polygon
from .contact import Contact, Stance, cone_edges, rotation_z, tangent_frame
from .exact.section import ExactSection
from .friction import FrictionComparison, compare_friction
from .margin import margin, margin_bounds, polygon_margin
from .oracle import balancing_forces, is_feasible
from .problem import Projection, Wrench3, projection, section_frame
from .section import CrossSection, cross_section, cross_sections, support_polygon
from .silhouette.boundary import Arc, ExactBoundary, exact_boundary, silhouette_residual

__all__ = [
    "Arc",
    "Contact",
    "CrossSection",
    "ExactBoundary",
    "ExactSection",
    "FrictionComparison",
    "NotUpwardError",
    "Projection",
    "SolverError",
    "Stance",
    "StanceError",
    "Wrench3",
    "balancing_forces",
    "compare_friction",
    "cone_edges",
    "conservative_polygon",
    "cross_section",
    "cross_sections",
    "exact_boundary",
    "is_feasible",
    "margin",
    "margin_bounds",
    "polygon_margin",
    "projection",
    "rotation_z",
    "section_frame",
    "silhouette_residual",
    "support_polygon",
    "tangent_frame",
]
