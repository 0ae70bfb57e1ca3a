"""Robust regions in 3D: wrench sets (:mod:`.wrenchset`), convex polyhedra (:mod:`.polyhedron`,
cut by :mod:`.clip`), the robust region of a wrench set (:mod:`.region`) and margins at a CoM
(:mod:`.margins`)."""
