"""Polyhedral friction cones: the section's exact projection by the shadow-vertex simplex
(:mod:`.shadow` over the compiled kernel :mod:`.simplex`), double description of the contact
wrench cone (:mod:`.vertex`, with the integer fallback :mod:`.dd`) and Bretl-Lall iterative
projection (:mod:`.projection`); the HiGHS calls they share are :mod:`stance2d.lp`'s."""
