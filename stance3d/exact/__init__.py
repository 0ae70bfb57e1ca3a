"""Exact quadratic Coulomb cones, one module per job:

* :mod:`.data` -- the problem in the section frame, in units of the stance's size (``ExactData``);
* :mod:`.barrier` -- the compiled barrier support solver and the certificates' checks;
* :mod:`.certify` -- certification of external solvers' answers (shared by the reference solvers);
* :mod:`.reference` -- the cvxpy and Clarabel support oracles (``solver="cvxpy"``, ``"clarabel"``);
* :mod:`.refine` -- the adaptive refinement of the certified bracket (also as a generator);
* :mod:`.placement` -- compiled placement of new directions (curvature-aware splits, warm starts);
* :mod:`.plane` -- compiled polygon clipping, hulls, support values and distances;
* :mod:`.section` -- :func:`exact_section`, the batch :func:`exact_sections` (one compiled support
  call per round for many stances) and their result :class:`ExactSection`;
* :mod:`.rows` -- the compiled support solver with a log-barrier term per force-limit row;
* :mod:`.limited` -- the section with force limits ``G f <= h`` (native, or bracketed by
  polyhedral cones when unbounded) and which limit binds (``exact_binding``);
* :mod:`.membership` -- the independent membership oracle (``is_feasible_exact``,
  ``exact_balancing_forces``), which shares no code with the section paths.
"""

from .membership import exact_balancing_forces, is_feasible_exact
from .section import ExactSection, exact_section, exact_sections

__all__ = ["ExactSection", "exact_balancing_forces", "exact_section", "exact_sections", "is_feasible_exact"]
