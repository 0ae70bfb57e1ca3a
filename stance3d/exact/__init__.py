"""Exact quadratic Coulomb cones, one module per job:

* :mod:`.data` -- the problem in the section frame, in units of the stance's size (``ExactData``);
* :mod:`.barrier` -- the compiled barrier support solver and the certificates' checks;
* :mod:`.certify` -- certification of external solvers' answers (shared by the reference solvers);
* :mod:`.reference` -- the cvxpy and Clarabel support oracles (``solver="cvxpy"``, ``"clarabel"``);
* :mod:`.refine` -- the adaptive refinement of the certified bracket;
* :mod:`.plane` -- compiled polygon clipping, hulls and distances;
* :mod:`.section` -- :func:`exact_section` and its result :class:`ExactSection`;
* :mod:`.rows` -- the compiled support solver with a log-barrier term per force-limit row;
* :mod:`.limited` -- the section with force limits ``G f <= h`` (native, or bracketed by
  polyhedral cones when unbounded) and which limit binds (``exact_binding``);
* :mod:`.membership` -- the independent membership oracle (``is_feasible_exact``,
  ``exact_balancing_forces``), which shares no code with the section paths.
"""

from .membership import exact_balancing_forces, is_feasible_exact
from .section import ExactSection, exact_section

__all__ = ["ExactSection", "exact_balancing_forces", "exact_section", "is_feasible_exact"]
