"""The one interface every region result shares, so that code using a region (margins, robots'
reports and plots) never asks which kind it holds.

A region is a set of CoM positions known between two certified bounds, ``inner ⊆ region ⊆
outer``, at most ``hausdorff_bound`` (m) apart:

* :class:`stance2d.ConvexPolygon`: known exactly, its own ``inner`` and ``outer``, bound 0;
* :class:`CrossSection` (polyhedral cones): the section itself as both; bound 0 for the exact
  methods (shadow, vertex enumeration), the certified gap for projection (whose polygon is the
  outer approximation);
* :class:`ExactSection` (exact cones): certified inner and outer polygons, bound their
  Hausdorff distance;
* 3D robust regions: certified inner and outer polyhedra.

``contains`` answers booleans for regions known exactly and ``1`` / ``0`` / ``-1`` (in,
undecided, out) for bracketed ones, so ``np.asarray(region.contains(p)) > 0`` means "certainly
in" for every kind. ``area`` is in m² (``inf`` when unbounded; for a bracketed region the mean
of its bounds' areas; a 3D robust region's is its volume, m³).
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Region(Protocol):
    """What every region result offers (module docstring): ``isinstance(x, Region)`` checks the
    names are there."""

    @property
    def status(self) -> str:
        """``"empty"``, ``"point"``, ``"segment"``, ``"polygon"`` (bounded, with interior) or
        ``"unbounded"`` (3D robust regions: their own words for the solid's kind)."""
        ...

    @property
    def inner(self) -> Any:
        """A certified subset (a polygon, or the region itself when it is known exactly)."""
        ...

    @property
    def outer(self) -> Any:
        """A certified superset (a polygon, or the region itself when it is known exactly)."""
        ...

    @property
    def hausdorff_bound(self) -> float:
        """The certified Hausdorff distance (m) between ``inner`` and ``outer``."""
        ...

    @property
    def area(self) -> float:
        """Area (m²), ``inf`` when unbounded."""
        ...

    @property
    def is_empty(self) -> bool:
        """No CoM position is balanced."""
        ...

    def contains(self, points: object) -> np.ndarray | bool | int:
        """Membership of points ``(n, 2)`` (or one ``(2,)``): booleans, or 1 / 0 / -1 (in,
        undecided, out) for bracketed regions."""
        ...


__all__ = ["Region"]
