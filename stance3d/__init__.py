"""stance3d: the equilibrium prism of 3D multi-contact stances (section 6 of Or & Rimon).

Polyhedral friction: :func:`cross_section` (shadow-vertex simplex, double description, or
iterative projection), :func:`cross_sections` for batches, and :func:`support_polygon`.
Exact Coulomb cones: ``cross_section(st, friction="exact", tol=...)`` gives an
:class:`ExactSection` bracketed by certified inner and outer polygons, :func:`compare_friction`
measures the polyhedral cones against it, and :func:`is_feasible_exact` is an independent
membership oracle for exact cones (one SOCP at a given CoM). :func:`margin` is a CoM's signed
distance to the boundary of a region. Every region result offers the small :class:`Region`
interface (``status``, ``inner``, ``outer``, ``hausdorff_bound``, ``contains``, ``area``,
``is_empty``). :mod:`stance3d.silhouette` derives the exact section's silhouette
system with sympy (its degrees and, where sympy can, its eliminated boundary curves), and
:func:`exact_boundary` traces a 3-contact exact section's boundary as arcs labelled by contact
mode (curved arcs, contact-line edges and ruled straight pieces) to machine precision.
:mod:`stance3d.robust`: :func:`robust_region` of a :class:`WrenchSet` (a
:class:`ConvexPolyhedron`, the 3D form of Theorem 2), :func:`disturbance_scale` and
:func:`force_margin` at a CoM. :func:`conservative_polygon` is a subset of the section under
gravity computed without an LP: a support polygon that is always safe.
"""

from stance2d.contact import MU_MAX
from stance2d.errors import NotUpwardError, SolverError, StanceError

from .conservative import conservative_polygon
from .contact import Contact, Stance, cone_edges, rotation_z, tangent_frame
from .exact.membership import exact_balancing_forces, is_feasible_exact
from .exact.section import ExactSection
from .friction import FrictionComparison, compare_friction
from .limits import ForceLimits
from .margin import margin, margin_bounds, polygon_margin
from .oracle import balancing_forces, is_feasible
from .polyhedral.limited import binding_limits
from .problem import Projection, Wrench3, projection, section_frame
from .region import Region
from .robust.margins import Margin, disturbance_scale, force_margin
from .robust.polyhedron import ConvexPolyhedron
from .robust.region import RobustRegion3, robust_region
from .robust.wrenchset import WrenchSet
from .section import CrossSection, cross_section, cross_sections, support_polygon
from .silhouette.boundary import Arc, ExactBoundary, exact_boundary, silhouette_residual

__all__ = [
    "MU_MAX",
    "Arc",
    "Contact",
    "ConvexPolyhedron",
    "CrossSection",
    "ExactBoundary",
    "ExactSection",
    "ForceLimits",
    "FrictionComparison",
    "Margin",
    "NotUpwardError",
    "Projection",
    "Region",
    "RobustRegion3",
    "SolverError",
    "Stance",
    "StanceError",
    "Wrench3",
    "WrenchSet",
    "balancing_forces",
    "binding_limits",
    "compare_friction",
    "cone_edges",
    "conservative_polygon",
    "cross_section",
    "cross_sections",
    "disturbance_scale",
    "exact_balancing_forces",
    "exact_boundary",
    "force_margin",
    "is_feasible",
    "is_feasible_exact",
    "margin",
    "margin_bounds",
    "polygon_margin",
    "projection",
    "robust_region",
    "rotation_z",
    "section_frame",
    "silhouette_residual",
    "support_polygon",
    "tangent_frame",
]
