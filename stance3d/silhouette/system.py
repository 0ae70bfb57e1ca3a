"""Silhouettes of the exact cross-section (the computation section 6 of Or & Rimon leaves open).

With exact Coulomb cones the set Q of contact forces and torques balancing gravity is
semi-algebraic; its projection onto the CoM plane is the cross-section, and the boundary of the
projection is made of *silhouette* curves. :func:`derive` writes the system with sympy for a
k-contact stance (rational data, so that elimination is exact):

* the six linear equilibrium equations (net force ``m g e_z``, zero vertical torque, horizontal
  torque ``(y, -x) m g``) are solved for ``6`` force components, leaving every force affine in the
  CoM ``(x, y)`` and ``r = 3k - 6`` free parameters ``u`` (components of the forces);
* each cone is its quadratic ``c_i = mu^2 (n.f)^2 - (|n|^2 |f|^2 - (n.f)^2) >= 0`` and the
  half-space ``n.f >= 0``;
* a **contact mode** labels each contact *sliding* (``c_i = 0``, force on the cone surface),
  *sticking* (strictly inside) or *broken* (``f_i = 0``). A boundary point of the projection is
  critical for it: the gradients in ``u`` of the active equations are linearly dependent with
  multipliers ``lambda`` (Lagrange): ``sum_S lambda_i grad_u c_i + sum_B J_b^T nu_b = 0``.

Degrees (:meth:`SilhouetteSystem.degrees`, computed from the derived polynomials, never typed
in): the constraint system's Bezout number is the product of the active cones' degrees -- for
three sliding contacts ``2^3 = 8``, the paper's "total degree 8" -- and the silhouette system's
is the multihomogeneous Bezout number of ``{c_i = 0, Lagrange equations}`` cut by a generic line
in the CoM plane: ``2^s C(r, s - 1)`` for ``s`` sliding contacts, ``24`` for three (the paper's
"24"), ``12`` for two, ``2`` for one.

What each mode draws on the boundary of a 3-contact section (:data:`MEANINGS`; found along the
boundaries :func:`stance3d.exact_boundary` traces):

============================  ==========================================================
mode                          boundary piece
============================  ==========================================================
3 sliding                     a curved arc (degree <= 24): every contact at its friction
                              limit, the CoM as far as friction lets it go
2 sliding, 1 sticking         a curved arc (degree <= 12), or a *ruled* straight piece:
                              a cone is a ruled surface, and where the two sliding
                              forces stay on fixed generators (one shrinking to zero)
                              the balancing set at one support direction is a segment
1 broken, 2 sticking          a straight edge on the line through the other two contacts:
                              a 2-contact stance, whose CoM must lie on that line
1 broken, 2 sliding           a corner: where a straight edge ends and a curved arc begins
1 sliding, 2 sticking         not a boundary piece: the system forces the sliding contact's
                              force to zero (its eliminant is the square of the other two
                              contacts' line), so it is the broken mode in disguise
2 broken, 1 sticking          a single point (the contact alone under the CoM)
============================  ==========================================================

:func:`stance3d.exact_boundary` traces these pieces numerically with the lambdified system.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from stance2d.errors import StanceError

from ..contact import Stance
from ..problem import as_stance

SLIDING, STICKING, BROKEN = "sliding", "sticking", "broken"

MEANINGS = {
    (3, 0, 0): "curved arc: every contact at its friction limit",
    (2, 1, 0): "curved arc: two contacts slide, the third holds with friction to spare; or a ruled straight "
               "piece: the sliding forces on fixed cone generators",
    (0, 2, 1): "straight edge on the line through the two unbroken contacts (a 2-contact stance)",
    (2, 0, 1): "corner: a straight edge meets a curved arc",
    (1, 2, 0): "no boundary piece: forces the sliding contact's force to zero (the broken mode)",
    (0, 1, 2): "a point: one contact alone, under the CoM",
    (1, 1, 1): "a corner between a straight edge and a sticking-sliding transition",
    (1, 0, 2): "a point: one contact alone, at its friction limit",
}


def _rational(v: float):
    import sympy as sp

    f = Fraction(float(v))
    return sp.Rational(f.numerator, f.denominator)


@dataclass(frozen=True, eq=False)
class SilhouetteSystem:
    """The sympy system of a stance's exact cross-section (module docstring). Immutable, with
    identity equality (``eq=False``: sympy expressions compare structurally, not as systems).

    ``x, y`` the CoM symbols, ``u`` the ``r`` free parameters, ``forces[i]`` the contact force
    ``(3,)`` affine in ``(x, y, u)`` (newtons per unit weight: ``m g = 1``), ``cones[i]`` the
    quadratic ``c_i``, ``pushes[i]`` the linear ``n_i . f_i``, ``free`` which force components
    ``u`` are (``(contact, axis)`` pairs)."""

    stance: Stance
    x: object
    y: object
    u: tuple
    forces: tuple
    cones: tuple
    pushes: tuple
    free: tuple

    @property
    def k(self) -> int:
        return len(self.forces)

    @property
    def r(self) -> int:
        return len(self.u)

    @property
    def variables(self) -> tuple:
        return (self.x, self.y, *self.u)

    def mode_key(self, mode) -> tuple[int, int, int]:
        """``(sliding, sticking, broken)`` counts of a mode."""
        mode = _check_mode(mode, self.k)
        return (mode.count(SLIDING), mode.count(STICKING), mode.count(BROKEN))

    def equations(self, mode) -> list:
        """The active equations of ``mode``: ``c_i`` for sliding contacts and the three force
        components of broken ones (sympy expressions, zero on the mode's variety)."""
        mode = _check_mode(mode, self.k)
        eqs = [self.cones[i] for i, m in enumerate(mode) if m == SLIDING]
        for i, m in enumerate(mode):
            if m == BROKEN:
                eqs += list(self.forces[i])
        return eqs

    def silhouette(self, mode) -> list:
        """The mode's silhouette equations without multipliers: its active equations and the
        maximal minors of their Jacobian in ``u`` (rank deficiency: the projection onto the CoM
        plane is critical)."""
        import sympy as sp

        eqs = self.equations(mode)
        J = sp.Matrix([[sp.diff(e, v) for v in self.u] for e in eqs])
        m = len(eqs)
        if m == 0:
            return []
        if m > self.r:
            return eqs
        minors = [sp.expand(J.extract(list(range(m)), list(cols)).det())
                  for cols in itertools.combinations(range(self.r), m)]
        return eqs + [q for q in minors if q != 0]

    def lagrange(self, mode) -> tuple[tuple, list]:
        """Unknowns and equations of the Lagrange form of the silhouette: ``(x, y, u, lam)`` with
        the active equations and ``sum lam_j grad_u e_j = 0`` (one multiplier per active
        equation)."""
        import sympy as sp

        eqs = self.equations(mode)
        lam = sp.symbols(f"lam0:{len(eqs)}")
        stat = [sum(l_ * sp.diff(e, v) for l_, e in zip(lam, eqs, strict=True)) for v in self.u]
        return (*self.variables, *lam), eqs + [sp.expand(s) for s in stat]

    def degrees(self, mode) -> dict:
        """``constraint``: the Bezout number (product of degrees) of the active equations;
        ``silhouette``: the multihomogeneous Bezout number of the Lagrange system with a generic
        line in the CoM plane (degrees read from the derived polynomials); ``equations``: their
        degrees. Computed on each call (about 0.1 s for 3 contacts; nothing is cached, so the
        system stays immutable) as a new dict."""
        import sympy as sp

        _check_mode(mode, self.k)
        eqs = self.equations(mode)
        X = self.variables
        dx = [sp.Poly(e, *X).total_degree() for e in eqs]
        constraint = math.prod(dx) if dx else 1
        unknowns, lag = self.lagrange(mode)
        lam = unknowns[len(X):]
        a, b = sp.symbols("a b")
        factors = [d * a for d in dx]
        for e in lag[len(eqs):]:
            dX = sp.Poly(e, *X).total_degree() if e.free_symbols & set(X) else 0
            dL = sp.Poly(e, *lam).total_degree() if lam else 0
            factors.append(dX * a + dL * b)
        factors.append(a)  # a generic line in the CoM plane
        poly = sp.Poly(sp.expand(sp.Mul(*factors)), a, b)
        silhouette = int(poly.coeff_monomial(a ** len(X) * b ** max(len(lam) - 1, 0)))
        return {"equations": dx, "constraint": int(constraint), "silhouette": silhouette}

    def implicit(self, mode, max_degree: int = 4):
        """The implicit polynomial in ``(x, y)`` of the mode's boundary piece, by a lex Groebner
        basis of its silhouette equations eliminating ``u`` (exact, rational data), or ``None``
        when its Bezout bound exceeds ``max_degree`` (for two sliding contacts, Bezout 12, sympy's
        lex Groebner basis did not finish in 10 minutes on a 3-contact stance; three sliding, 24,
        was not tried)."""
        import sympy as sp

        if self.degrees(mode)["silhouette"] > max_degree and self.mode_key(mode)[2] == 0:
            return None
        eqs = self.silhouette(mode)
        if not eqs:
            return None
        G = sp.groebner(eqs, *self.u, self.x, self.y, order="lex")
        elim = [g for g in G.exprs if not (g.free_symbols & set(self.u))]
        if not elim:
            return None
        return sp.factor(elim[0])


def _check_mode(mode, k: int) -> list[str]:
    mode = list(mode)
    if len(mode) != k:
        raise StanceError(f"mode must give one of sliding/sticking/broken for each of the {k} contacts, "
                          f"got {len(mode)}")
    for i, m in enumerate(mode):
        if m not in (SLIDING, STICKING, BROKEN):
            raise StanceError(f"contact {i}: mode must be 'sliding', 'sticking' or 'broken', got {m!r}")
    return mode


def derive(stance: Stance) -> SilhouetteSystem:
    """The exact system of a stance with sympy, from its data made rational (every float is a
    dyadic rational, so nothing is rounded). Forces are per unit weight (``m g = 1``)."""
    import sympy as sp

    stance = as_stance(stance)
    k = len(stance)
    if k < 3:
        raise StanceError(f"derive needs at least 3 contacts (the section of fewer is a line or a strip), "
                          f"got {k}")
    x, y = sp.symbols("x y", real=True)
    F = sp.symbols(f"f0:{3 * k}", real=True)
    P = [sp.Matrix([_rational(v) for v in p]) for p in stance.positions]
    N = [sp.Matrix([_rational(v) for v in n]) for n in stance.normals]
    mus = [_rational(m) for m in stance.mu]
    f = [sp.Matrix(F[3 * i:3 * i + 3]) for i in range(k)]
    total = sum(f, sp.zeros(3, 1))
    M = sum((P[i].cross(f[i]) for i in range(k)), sp.zeros(3, 1))
    eqs = [*(total - sp.Matrix([0, 0, 1])), M[2], M[0] - y, M[1] + x]
    A, b = sp.linear_eq_to_matrix(eqs, list(F))
    # which six components to solve for: the columns a float QR with column pivoting picks, so
    # that the exact solution's coefficients stay O(1) (Gauss-Jordan's first non-zero pivot can
    # be a 1e-200 difference of coordinates, and its inverse overflows every float evaluation)
    import scipy.linalg

    _, _, piv = scipy.linalg.qr(np.array(A.tolist(), dtype=float), pivoting=True)
    rank = A.rank()
    basic = sorted(int(c) for c in piv[:rank])
    free_cols = [c for c in range(3 * k) if c not in basic]
    u = sp.symbols(f"u0:{len(free_cols)}", real=True)
    AB = A.extract(list(range(A.rows)), basic)
    AN = A.extract(list(range(A.rows)), free_cols)
    rows = [int(r) for r in sp.Matrix(AB.T).rref()[1]] if AB.rows > rank else list(range(A.rows))
    rhs = b.extract(rows, [0]) - AN.extract(rows, list(range(len(u)))) * sp.Matrix(u)
    fB = AB.extract(rows, list(range(rank))).LUsolve(rhs)
    sol = [None] * (3 * k)
    for j, c in enumerate(basic):
        sol[c] = sp.expand(fB[j])
    for j, c in enumerate(free_cols):
        sol[c] = u[j]
    forces = tuple(sp.Matrix([sp.expand(sol[3 * i + j]) for j in range(3)]) for i in range(k))
    cones, pushes = [], []
    for i in range(k):
        nf = sp.expand((N[i].T * forces[i])[0])
        ff = sp.expand((forces[i].T * forces[i])[0])
        nn = (N[i].T * N[i])[0]
        cones.append(sp.expand(mus[i] ** 2 * nf ** 2 - (nn * ff - nf ** 2)))
        pushes.append(nf)
    free = tuple((c // 3, c % 3) for c in free_cols)
    return SilhouetteSystem(stance, x, y, tuple(u), forces, tuple(cones), tuple(pushes), free)


__all__ = ["BROKEN", "MEANINGS", "SLIDING", "STICKING", "SilhouetteSystem", "derive"]
