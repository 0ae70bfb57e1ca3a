"""The background warm-up of tiered execution (:mod:`stance2d.jit`) in a process that uses only
stance2d: the polygon checks' kernels (``stance3d.warm`` covers them too)."""

from __future__ import annotations

import numpy as np

from .polygon import ConvexPolygon


def warm() -> None:
    """Polygons large enough for the compiled checks (a ring, and half-planes with rays)."""
    t = np.linspace(0.0, 2.0 * np.pi, 40, endpoint=False)
    ConvexPolygon.from_vertices(np.c_[np.cos(t), np.sin(t)])
    ConvexPolygon.from_halfplanes(np.c_[np.cos(t[:20] / 2), np.sin(t[:20] / 2)], np.ones(20))
