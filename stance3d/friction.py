"""Exact against polyhedral friction: how far the N-edge cones' sections are from the exact one.

``inscribed(N) ⊆ exact ⊆ circumscribed(N)`` for every N (section 6; the cones nest that way and
the section is monotone in the cones), and both polyhedral sections approach the exact one like
``1/N^2`` (a regular N-gon inscribed in a circle of radius r leaves a gap of
``r (1 - cos(pi/N)) ≈ r pi^2 / (2 N^2)``). :func:`compare_friction` measures both.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from stance2d.errors import StanceError
from stance2d.frozen import readonly

from .contact import Stance
from .exact.section import ExactSection, exact_section
from .problem import Wrench3, as_stance, as_wrench3


@dataclass(frozen=True, repr=False, eq=False)
class FrictionComparison:
    """Per number of cone edges ``edges`` ``(m,)``: area ratios (polyhedral / exact) and
    Hausdorff distances (m) to the exact section, for inscribed and circumscribed cones.

    The exact section is known to within ``exact.hausdorff_bound``: each distance is
    ``d_H(polygon, exact.inner)``, within that bound of the distance to the true section, and each
    area ratio divides by the mean of the inner and outer areas (``exact.area``)."""

    edges: np.ndarray
    inscribed_area_ratio: np.ndarray
    circumscribed_area_ratio: np.ndarray
    inscribed_hausdorff: np.ndarray
    circumscribed_hausdorff: np.ndarray
    exact: ExactSection

    def __post_init__(self) -> None:
        # a result is a value: its arrays are read-only copies (eq stays identity, as for the
        # ExactSection it holds)
        object.__setattr__(self, "edges", readonly(self.edges, dtype=int))
        for f in ("inscribed_area_ratio", "circumscribed_area_ratio", "inscribed_hausdorff",
                  "circumscribed_hausdorff"):
            object.__setattr__(self, f, readonly(getattr(self, f)))

    @property
    def bound(self) -> float:
        return self.exact.hausdorff_bound

    def exponents(self) -> tuple[float, float]:
        """Least-squares slopes of log Hausdorff distance against log N (inscribed,
        circumscribed): about -2 (distances below 10 x the exact bound are left out, as
        they measure the bound rather than the cones)."""
        out = []
        for d in (self.inscribed_hausdorff, self.circumscribed_hausdorff):
            keep = d > 10.0 * self.bound
            if keep.sum() < 2:
                raise StanceError("compare_friction: fewer than two distances above the exact section's "
                                  "bound; use a smaller tol or fewer edges")
            out.append(float(np.polyfit(np.log(self.edges[keep]), np.log(d[keep]), 1)[0]))
        return out[0], out[1]

    def rows(self) -> list[dict]:
        return [{"edges": int(n), "inscribed_area_ratio": float(a), "circumscribed_area_ratio": float(b),
                 "inscribed_hausdorff_m": float(c), "circumscribed_hausdorff_m": float(d)}
                for n, a, b, c, d in zip(self.edges, self.inscribed_area_ratio, self.circumscribed_area_ratio,
                                         self.inscribed_hausdorff, self.circumscribed_hausdorff, strict=True)]

    def _table(self) -> tuple[list[str], list[list[str]]]:
        header = ["N", "inscribed area / exact", "circumscribed area / exact", "inscribed d_H (m)",
                  "circumscribed d_H (m)"]
        body = [[str(r["edges"]), f"{r['inscribed_area_ratio']:.6f}", f"{r['circumscribed_area_ratio']:.6f}",
                 f"{r['inscribed_hausdorff_m']:.3e}", f"{r['circumscribed_hausdorff_m']:.3e}"]
                for r in self.rows()]
        return header, body

    def to_markdown(self) -> str:
        header, body = self._table()
        lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        lines += ["| " + " | ".join(row) + " |" for row in body]
        return "\n".join(lines) + f"\n\nexact section known to {self.bound:.1e} m\n"

    def __str__(self) -> str:
        header, body = self._table()
        width = [max(len(h), *(len(r[j]) for r in body)) for j, h in enumerate(header)]
        fmt = "  ".join(f"{{:>{w}}}" for w in width)
        lines = [fmt.format(*header)] + [fmt.format(*row) for row in body]
        return "\n".join(lines) + f"\n(exact section known to {self.bound:.1e} m)"

    def __repr__(self) -> str:
        return f"FrictionComparison(edges={self.edges.tolist()}, bound={self.bound:.1e})"

    def _repr_markdown_(self) -> str:
        return self.to_markdown()


def compare_friction(stance: Stance, edges: Sequence[int] = (4, 8, 16, 32, 64), wrench: Wrench3 | None = None,
                     tol: float = 1e-8) -> FrictionComparison:
    """Area ratios and Hausdorff distances of the inscribed and circumscribed N-edge sections
    (:func:`stance3d.cross_section`, shadow method) against the exact section, computed to
    ``tol`` (m). The exact section must be a bounded polygon (the ratios are undefined
    otherwise)."""
    from .section import cross_section

    stance, w = as_stance(stance), as_wrench3(wrench)
    n = np.asarray(edges)
    if n.ndim != 1 or len(n) == 0 or not np.issubdtype(n.dtype, np.integer) or np.any(n < 3):
        raise StanceError(f"compare_friction: edges must be a non-empty sequence of integers >= 3, "
                          f"got {edges!r}")
    exact = exact_section(stance, w, tol)
    if exact.status != "polygon":
        raise StanceError(f"compare_friction: the exact section is {exact.status}; area ratios and distances "
                          "need a bounded polygon")
    area = exact.area
    cols: dict[str, list[float]] = {"ia": [], "ca": [], "ih": [], "ch": []}
    for N in n:
        for cone, a, h in (("inscribed", "ia", "ih"), ("circumscribed", "ca", "ch")):
            poly = cross_section(stance, edges=int(N), cone=cone, wrench=w)
            cols[a].append(poly.area / area)
            cols[h].append(poly.hausdorff(exact.inner) if not poly.is_empty else np.inf)
    arr = {k: np.array(v) for k, v in cols.items()}
    return FrictionComparison(n.astype(int), arr["ia"], arr["ca"], arr["ih"], arr["ch"], exact)
