"""The background warm-up of tiered execution (:mod:`stance2d.jit`): representative calls that
compile, into numba's cache, the kernel signatures of the common entry points.

Run by the warm-up process (mode ``eager``); never needed by hand, but
``STANCELAB_JIT=eager python -c 'import stance3d.warm as w; w.warm()'`` fills a cache ahead
of time (as a Docker image or a CI job might).
"""

from __future__ import annotations

import numpy as np

import stance2d.warm

from . import ForceLimits, Stance, WrenchSet, cross_section, cross_sections, robust_region


def _stances() -> tuple[Stance, Stance]:
    """The README's two stances: front feet on a 30 degree slope, and uneven terrain."""
    feet = np.array([[0.35, 0.25, 0.2], [0.35, -0.25, 0.2], [-0.35, 0.25, 0.0], [-0.35, -0.25, 0.0]])
    normals = np.array([[-0.5, 0.0, 0.87], [-0.5, 0.0, 0.87], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
    slope = Stance.from_arrays(feet, normals, mu=0.3)
    feet = np.array([[0.35, 0.25, 0.2], [0.35, -0.25, 0.1], [-0.35, 0.25, 0.0], [-0.35, -0.25, 0.05]])
    normals = np.array([[-0.47, -0.17, 0.87], [-0.43, 0.25, 0.87], [0.22, -0.13, 0.97],
                        [0.09, 0.15, 0.98]])
    return slope, Stance.from_arrays(feet, normals, mu=0.4)


def warm() -> None:
    """The calls whose kernels a first script most likely reaches, cheapest to compile first (a
    process that starts interpreting meanwhile finds each kernel cached as soon as it is)."""
    slope, uneven = _stances()
    limits = ForceLimits.normal(slope, 2.0)
    cross_section(slope, edges=8)  # the shadow pipeline
    cross_sections([slope, uneven], edges=8)  # its batch
    cross_section(slope, edges=8, force_limits=limits)
    cross_sections([slope, uneven], edges=8, force_limits=limits)
    cross_section(uneven, friction="exact", tol=1e-6)
    cross_sections([slope, uneven], friction="exact", tol=1e-6)
    cross_section(slope, friction="exact", tol=1e-6, force_limits=limits)
    robust_region(slope, WrenchSet.box(p=((-0.05, 0.05), (-0.05, 0.05)), q=((-0.01, 0.01),) * 3))
    stance2d.warm.warm()  # polygons too large for the interpreted checks (and half-planes with rays)
