"""Exact quadratic Coulomb cones: the certified section (:mod:`.section`), its compiled barrier
support solver (:mod:`.barrier`), polygon clipping (:mod:`.plane`) and the reference SOCP
solvers with the independent membership check (:mod:`.socp`)."""
