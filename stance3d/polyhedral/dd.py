"""Exact double description (Motzkin et al.; Fukuda & Prodon) in integer arithmetic.

The facets of a pointed-dual cone ``C = cone(rows of W)`` in ``R^d`` are the extreme rays of its
dual ``{h : W h >= 0}``, built one constraint at a time: the rays are split by the sign of
``w_j . h``, and every adjacent (positive, negative) pair -- no third ray's set of tight
constraints contains theirs (the combinatorial test) -- gives a new ray on ``w_j . h = 0``.

Floating-point cdd misclassifies signs on nearly degenerate input (two humanoid soles whose
corners line up to 1e-12 m), so this is the fallback: every float of ``W`` is a dyadic rational,
so each row scaled by a power of two is an integer vector with the same cone, and all the signs
below are exact. Rays are kept reduced by the gcd of their entries; Python integers do not
overflow. It is slower than cdd (pure Python over a few hundred rays) and used only when cdd's
answer fails its check.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np


def integer_rows(W: np.ndarray) -> list[list[int]]:
    """Each row of ``W`` times the power of two that makes it integral (same cone)."""
    out = []
    for row in W.tolist():
        fr = [Fraction(x) for x in row]
        scale = max(f.denominator for f in fr)
        out.append([int(f * scale) for f in fr])
    return out


def _reduce(v: list[int]) -> list[int]:
    g = 0
    for x in v:
        g = math.gcd(g, x)
    return v if g <= 1 else [x // g for x in v]


def _dot(a: list[int], b: list[int]) -> int:
    return sum(x * y for x, y in zip(a, b, strict=True))


def _solve_exact(M: list[list[int]]) -> list[list[Fraction]] | None:
    """The inverse of a square integer matrix in rationals, or ``None`` if singular."""
    n = len(M)
    A = [[Fraction(x) for x in row] + [Fraction(int(i == j)) for j in range(n)] for i, row in enumerate(M)]
    for c in range(n):
        p = next((r for r in range(c, n) if A[r][c] != 0), None)
        if p is None:
            return None
        A[c], A[p] = A[p], A[c]
        inv = 1 / A[c][c]
        A[c] = [x * inv for x in A[c]]
        for r in range(n):
            if r != c and A[r][c] != 0:
                f = A[r][c]
                A[r] = [x - f * y for x, y in zip(A[r], A[c], strict=True)]
    return [row[n:] for row in A]


def facets(W: np.ndarray, max_rays: int = 200_000) -> np.ndarray | None:
    """Unit facet normals ``(r, d)`` (``h . w >= 0`` for every generator row ``w``) of the cone
    spanned by the rows of ``W`` ``(m, d)``, exactly (then rounded to floats); ``None`` when the
    cone is not full-dimensional (its dual has a lineality space) or the rays exceed ``max_rays``."""
    rays = integer_facets(W, max_rays)
    if rays is None:
        return None
    # (r, d) even for r = 0: a cone spanning the whole space has no facets
    H = np.array([[float(Fraction(x)) for x in r] for r in rays], dtype=float).reshape(len(rays), W.shape[1])
    return H / np.linalg.norm(H, axis=1)[:, None]


def integer_facets(W: np.ndarray, max_rays: int = 200_000) -> list[list[int]] | None:
    """The facets of :func:`facets` as reduced integer vectors (exact)."""
    m, d = W.shape
    if m < d or np.linalg.matrix_rank(W) < d:
        return None
    rows = integer_rows(W)
    from scipy.linalg import qr  # scipy imported on use: it would more than double `import stance3d`

    # a well-conditioned starting basis, checked exactly
    _, _, piv = qr(W.T, pivoting=True)
    start = list(piv[:d])
    inv = _solve_exact([rows[j] for j in start])
    if inv is None:
        return None
    rays: list[list[int]] = []
    for i in range(d):
        col = [inv[r][i] for r in range(d)]
        den = 1
        for x in col:
            den = den * x.denominator // math.gcd(den, x.denominator)
        rays.append(_reduce([int(x * den) for x in col]))
    done = list(start)
    zero = np.zeros((d, m), bool)  # zero[r, j]: constraint j tight at ray r
    for i in range(d):
        zero[i, start] = True
        zero[i, start[i]] = False
    for j in _order(W, start):
        s = [_dot(rows[j], r) for r in rays]
        pos = [i for i, v in enumerate(s) if v > 0]
        neg = [i for i, v in enumerate(s) if v < 0]
        zer = [i for i, v in enumerate(s) if v == 0]
        new_rays, new_zero = [], []
        if pos and neg:
            Z = zero[:, done]
            Zi = Z.astype(np.int32)
            common = Zi[pos] @ Zi[neg].T  # tight constraints shared by each pair
            cand = np.argwhere(common >= d - 2)
            for a, b in cand:
                p, n = pos[a], neg[b]
                both = Z[p] & Z[n]
                # adjacent: only p and n are tight on all of `both`
                if int(np.count_nonzero(Z[:, both].all(axis=1))) != 2:
                    continue
                sp, sn = s[p], s[n]
                r = _reduce([sp * x - sn * y for x, y in zip(rays[n], rays[p], strict=True)])
                new_rays.append(r)
                z = zero[p] & zero[n]
                z[j] = True
                new_zero.append(z)
        keep = pos + zer
        zero[zer, j] = True
        rays = [rays[i] for i in keep] + new_rays
        zero = np.vstack([zero[keep], np.array(new_zero, bool).reshape(-1, m)])
        done.append(j)
        if len(rays) > max_rays:
            return None
    return rays


def _order(W: np.ndarray, start: list[int]) -> list[int]:
    """The remaining constraints in lexicographic order of their rows (a standard choice that
    keeps the intermediate ray sets small)."""
    rest = [j for j in range(len(W)) if j not in set(start)]
    return sorted(rest, key=lambda j: tuple(W[j]))


__all__ = ["facets", "integer_facets", "integer_rows"]
