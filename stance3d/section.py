"""The cross-section of the equilibrium prism under one wrench: the facades that pick the
friction model (section 6).

``friction="polyhedral"`` goes to :func:`stance3d.polyhedral.section.polyhedral_section`
(a :class:`CrossSection`), ``friction="exact"`` to
:func:`stance3d.exact.section.exact_section` (an :class:`ExactSection`). Each facade passes on
only the arguments its model takes, and an argument given for the other model is an error
that names it, never silently ignored.
"""

from __future__ import annotations

from collections.abc import Sequence

from stance2d import ConvexPolygon
from stance2d.errors import StanceError

from .contact import Stance
from .exact.limited import limited_exact_section
from .exact.section import ExactSection, exact_section, exact_sections
from .limits import ForceLimits, as_limits
from .polyhedral.section import CrossSection, polyhedral_section, polyhedral_sections
from .problem import Projection, Wrench3, as_stance, as_wrench3

FRICTIONS = ("polyhedral", "exact")
# the arguments each friction model takes (beyond stance and wrench)
_APPLIES = {"polyhedral": ("edges", "cone", "method", "tol", "force_limits"),
            "exact": ("tol", "solver", "force_limits")}
_TAKES = {name: frozenset(args) for name, args in _APPLIES.items()}


def _options(where: str, friction: object, given: dict) -> dict:
    """The arguments of ``given`` that were passed (not None), after refusing any that the
    friction model does not take."""
    if friction not in FRICTIONS:
        raise StanceError(f"{where}: friction must be 'polyhedral' or 'exact', got {friction!r}")
    passed = {k: v for k, v in given.items() if v is not None}
    if passed.keys() <= _TAKES[friction]:  # (the common case, without building lists)
        return passed
    wrong = sorted(set(passed) - set(_APPLIES[friction]))
    if wrong:
        raise StanceError(f"{where}: {', '.join(wrong)} do{'es' if len(wrong) == 1 else ''} not apply "
                          f"to friction={friction!r} (it takes {', '.join(_APPLIES[friction])})")
    return passed


def cross_section(stance: Stance, friction: str = "polyhedral", edges: int | None = None,
                  cone: str | None = None, method: str | None = None, wrench: Wrench3 | None = None,
                  tol: float | None = None, solver: str | None = None,
                  force_limits: ForceLimits | None = None) -> CrossSection | ExactSection:
    """The set of CoM positions (across the external force) at which the contacts balance
    ``wrench`` (``None``: gravity).

    ``friction="polyhedral"``: cones of ``edges`` (default 8) edges, ``cone`` inscribed (default)
    or circumscribed, by ``method`` (``"shadow"``, ``"vertex-enumeration"`` or ``"projection"``,
    whose certified Hausdorff tolerance is ``tol``, default 1e-9 m): a :class:`CrossSection`.
    ``friction="exact"``: quadratic Coulomb cones, an :class:`ExactSection` bracketed by certified
    inner and outer polygons ``tol`` (default 1e-6 m) apart, support solves by ``solver``
    (``"native"``, ``"cvxpy"`` or ``"clarabel"``). ``force_limits`` (a :class:`ForceLimits`,
    both models) bounds the stacked contact forces, ``G f <= h`` in the wrench's units; with exact
    cones the native solver then carries a log-barrier term per limit row and certifies both
    bounds with the rows' multipliers in the dual (real forces at the certified points; which
    limit binds in ``stats["row_binding"]``); a section unbounded with the limits, or
    ``solver="polyhedral"``, is bracketed by the polyhedral sections of inscribed and
    circumscribed cones with the same limits (:mod:`stance3d.exact.limited`). An argument that
    does not apply to the chosen friction model raises :class:`StanceError`. Empty, point,
    segment, polygon and unbounded regions are all results.
    """
    return _section("cross_section", stance, friction, wrench,
                    dict(edges=edges, cone=cone, method=method, tol=tol, solver=solver,
                         force_limits=force_limits))


def _section(where: str, stance: Stance, friction: object, wrench: Wrench3 | None,
             given: dict) -> CrossSection | ExactSection:
    """The section of ``friction``'s model with the ``given`` arguments (None: its default),
    refusing those that do not apply (errors name ``where``): :func:`cross_section`'s body,
    shared with :func:`stance3d.margin`."""
    opts = _options(where, friction, given)
    stance = as_stance(stance)
    if friction == "exact":
        if "force_limits" in opts:
            lim = as_limits(opts.pop("force_limits"), stance)
            return limited_exact_section(stance, wrench, lim, **opts)
        return exact_section(stance, wrench, **opts)
    return polyhedral_section(stance, wrench=wrench, **opts)


def cross_sections(stances: Sequence[Stance], friction: str = "polyhedral", edges: int | None = None,
                   cone: str | None = None, wrench: Wrench3 | None = None, tol: float | None = None,
                   solver: str | None = None,
                   force_limits: ForceLimits | Sequence[ForceLimits | None] | None = None
                   ) -> list[CrossSection] | list[ExactSection]:
    """:func:`cross_section` for many stances in one call (polyhedral: the shadow method, stances
    of equal size solved as one batch; exact: the stances without force limits as one batch,
    :func:`stance3d.exact.section.exact_sections`, ``tol`` and ``solver`` as for
    :func:`cross_section`). ``force_limits``: one :class:`ForceLimits` for all stances, or one
    (or ``None``) per stance."""
    opts = _options("cross_sections", friction, dict(edges=edges, cone=cone, tol=tol, solver=solver,
                                                      force_limits=force_limits))
    if friction == "polyhedral" and "tol" in opts:
        raise StanceError("cross_sections: tol does not apply to the shadow method (it is exact)")
    try:
        stances = list(stances)
    except TypeError as exc:
        raise StanceError(f"cross_sections: stances must be a sequence of stance3d.Stance, got "
                          f"{type(stances).__name__}") from exc
    if friction == "exact":
        for i, s in enumerate(stances):
            if not isinstance(s, Stance):
                raise StanceError(f"cross_sections: stance {i} must be a stance3d.Stance, got "
                                  f"{type(s).__name__}")
        w = as_wrench3(wrench)
        per = _per_stance(opts.pop("force_limits", None), len(stances))
        # the stances without force limits as one batch (exact_sections), the others one by one
        plain = [i for i, lim in enumerate(per) if lim is None]
        out = dict(zip(plain, exact_sections([stances[i] for i in plain], w, **opts), strict=True))
        return [out[i] if lim is None
                else limited_exact_section(s, w, as_limits(lim, s, "cross_sections"), **opts)
                for i, (s, lim) in enumerate(zip(stances, per, strict=True))]
    return polyhedral_sections(stances, wrench=wrench, **opts)


def _per_stance(limits: object, n: int) -> list:
    """``force_limits`` of :func:`cross_sections` as one entry (or ``None``) per stance."""
    if limits is None or isinstance(limits, ForceLimits):
        return [limits] * n
    try:
        per = list(limits)  # type: ignore[call-overload]
    except TypeError as exc:
        raise StanceError("cross_sections: force_limits must be a ForceLimits, a sequence of them, "
                          "or None") from exc
    if len(per) != n:
        raise StanceError(f"cross_sections: force_limits has {len(per)} entries for {n} stances")
    return per


def support_polygon(stance: Stance) -> ConvexPolygon:
    """The classical support polygon: the convex hull of the contacts' horizontal projections."""
    stance = as_stance(stance)
    return ConvexPolygon.from_points(stance.positions[:, :2])


__all__ = ["CrossSection", "Projection", "Wrench3", "cross_section", "cross_sections", "support_polygon"]
