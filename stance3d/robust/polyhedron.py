"""Convex polyhedra in 3D: the robust region's geometry, the 3D sibling of
:class:`stance2d.ConvexPolygon`.

A :class:`ConvexPolyhedron` is a closed convex set given both ways: half-spaces ``A x <= b``
(unit rows) and generators, ``P = conv(vertices) + cone(rays)``. When the set contains a line
(a prism: every force of the wrench set parallel), ``rays`` holds both directions of the line
and ``vertices`` are points of the set's section across it. Empty, point, segment, polygon,
polytope and unbounded sets are all values.

:meth:`ConvexPolyhedron.from_halfspaces` finds the generators by cutting a box that contains
the set (:mod:`stance3d.robust.clip`); without a box it takes one from six HiGHS LPs, and an
unbounded set is cut by a plane across its recession cone until every vertex of the cut set on
that plane is a found vertex plus a recession direction (then no vertex is missing: a point of a
bounded edge of the set is not such a sum). Every vertex is checked against every half-space
(1e-9, relative beyond 1 m); a result that fails is recomputed from the LP box once and
otherwise refused with :class:`SolverError`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from stance2d import ConvexPolygon
from stance2d.errors import SolverError, StanceError
from stance2d.frozen import readonly_mapping
from stance2d.validate import points as as_points

from . import clip as _clip

TOL = 1e-9  # m, relative beyond 1 m: vertex / half-space agreement of a returned polyhedron
_CAPS = (256, 128, 64)  # vertices, faces, face degree of the clipping work arrays (grown on overflow)
QHULL_ABOVE = 600  # half-spaces beyond which a bounded set goes to Qhull first
STATUSES = ("empty", "point", "segment", "polygon", "polytope", "unbounded")


def _frozen(a: object, shape_tail: tuple = ()) -> np.ndarray:
    arr = np.ascontiguousarray(a, dtype=float)
    if shape_tail and arr.size == 0:
        arr = arr.reshape((0, *shape_tail))
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, repr=False, eq=False)
class ConvexPolyhedron:
    """A closed convex subset of R^3 (module docstring).

    ``A`` ``(m, 3)`` unit rows and ``b`` ``(m,)``: the set is ``A x <= b``; ``vertices``
    ``(n, 3)`` and ``rays`` ``(r, 3)`` (unit) generate it; ``dimension`` is -1 (empty) to 3.
    Arrays are read-only."""

    A: np.ndarray
    b: np.ndarray
    vertices: np.ndarray
    rays: np.ndarray
    dimension: int
    stats: dict

    def __post_init__(self) -> None:
        object.__setattr__(self, "stats", readonly_mapping(self.stats))  # a result is a value

    # ------------------------------------------------------------------ construction
    @classmethod
    def empty(cls) -> ConvexPolyhedron:
        A = np.vstack([np.eye(3), -np.eye(3)])
        return cls(_frozen(A), _frozen(-np.ones(6)), _frozen(np.zeros((0, 3))), _frozen(np.zeros((0, 3))),
                   -1, {})

    @classmethod
    def prism(cls, polygon: ConvexPolygon, frame: object) -> ConvexPolyhedron:
        """``{s u1 + t u2 + h a : (s, t) in polygon, h real}`` for ``frame`` rows ``(u1, u2, a)``
        (orthonormal): the feasible set of one wrench, or of parallel ones."""
        F = np.asarray(frame, dtype=float)
        if polygon.is_empty:
            return cls.empty()
        A = polygon.normals @ F[:2]
        V = polygon.vertices if len(polygon.vertices) else polygon.anchors[:1]
        rays = np.vstack([polygon.rays @ F[:2], F[2], -F[2]])
        return cls(_frozen(A, (3,)), _frozen(polygon.offsets), _frozen(V @ F[:2], (3,)), _frozen(rays, (3,)),
                   polygon.dimension + 1, {"method": "prism"})

    @classmethod
    def from_halfspaces(cls, A: object, b: object, box: tuple | None = None,
                        tol: float = TOL) -> ConvexPolyhedron:
        """The intersection of half-spaces ``A x <= b`` (``A`` ``(m, 3)``, rows need not be
        unit; ``b`` ``(m,)``, ``+inf`` entries are no constraint). ``box``: optional
        ``(lo, hi)`` corners of a box known to contain the set strictly (the fast path); when
        the set reaches it after all, the box is discarded and found by LPs."""
        A = np.asarray(A, dtype=float)
        b = np.asarray(b, dtype=float)
        if A.ndim != 2 or A.shape[1] != 3:
            raise StanceError(f"halfspaces: A must have shape (m, 3), got {A.shape}")
        if b.shape != (len(A),):
            raise StanceError(f"halfspaces: b must have shape ({len(A)},), got {b.shape}")
        if not (np.all(np.isfinite(A)) and not np.any(np.isnan(b))):
            raise StanceError("halfspaces: A must be finite and b not NaN")
        norms = np.linalg.norm(A, axis=1)
        zero = norms <= 1e-300
        if np.any(zero & (b < -tol)) or np.any(b == -np.inf):
            return cls.empty()
        live = ~zero & (b < np.inf)
        A, b = A[live] / norms[live, None], b[live] / norms[live]
        if len(A) == 0:
            return cls(_frozen(np.zeros((0, 3))), _frozen(np.zeros(0)), _frozen(np.zeros((1, 3))),
                       _frozen(np.vstack([np.eye(3), -np.eye(3)])), 3, {"method": "space"})
        lam, vec = np.linalg.eigh(A.T @ A)  # 3x3: the row space and the lines the set contains
        Vt = vec[:, ::-1].T
        rank = int(np.sum(lam > 1e-24 * lam[-1]))
        if rank < 3:
            return cls._with_lines(A, b, Vt, rank, tol)
        if box is not None:
            lo, hi = (np.asarray(x, dtype=float) for x in box)
            if len(A) > QHULL_ABOVE:
                P = cls._qhull(A, b, lo, hi, tol)
                if P is not None:
                    return P
            P = cls._clipped(A, b, lo, hi, tol)
            if P is not None:
                return P
        return cls._general(A, b, tol)

    @classmethod
    def _qhull(cls, A, b, lo, hi, tol) -> ConvexPolyhedron | None:
        """Many half-spaces (an exact-cone region's thousands) and a bounding box: Qhull's
        half-space intersection about the Chebyshev centre (one HiGHS LP), O(m log m) where
        cutting is O(m n). ``None`` when the set is (nearly) flat or Qhull fails: the caller
        cuts instead."""
        from scipy.optimize import linprog
        from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

        c = 0.5 * (lo + hi)
        bc = b - A @ c
        Ab = np.vstack([A, np.eye(3), -np.eye(3)])
        bb = np.concatenate([bc, hi - c, c - lo])
        res = linprog(np.r_[0.0, 0.0, 0.0, -1.0], A_ub=np.c_[Ab, np.ones(len(Ab))], b_ub=bb,
                      bounds=[(None, None)] * 3 + [(0, None)], method="highs")
        size = max(1.0, float(np.max(hi - lo)))
        if res.status != 0 or res.x[3] <= 1e-6 * size:
            return None
        try:
            hs = HalfspaceIntersection(np.c_[A, -bc], res.x[:3])
            X = hs.intersections[ConvexHull(hs.intersections).vertices]
        except (QhullError, ValueError):
            return None
        if np.any(np.abs(X) >= 0.5 * (hi - lo) * (1.0 - 1e-9)):
            return None
        return cls._finish(A, b, X + c, np.zeros((0, 3)), tol, {"method": "qhull"})

    @classmethod
    def _with_lines(cls, A, b, Vt, rank, tol) -> ConvexPolyhedron:
        """A set containing lines (rank of ``A`` below 3): its section across them, extruded."""
        Q, N = Vt[:rank], Vt[rank:]
        if rank == 2:
            frame = np.vstack([Q, N])
            poly = ConvexPolygon.from_halfplanes(A @ Q.T, b, tol=1e-12)
            P = cls.prism(poly, frame)
            return cls(P.A, P.b, P.vertices, P.rays, P.dimension, {"method": "prism"})
        q = Q[0]
        s = A @ q  # +-1
        up = b[s > 0] / s[s > 0]
        down = b[s < 0] / s[s < 0]
        hi = up.min() if len(up) else np.inf
        lo = down.max() if len(down) else -np.inf
        scale = max(1.0, float(np.abs(b).max()))
        if lo > hi + tol * scale:
            return cls.empty()
        ends = [x for x in (lo, hi) if np.isfinite(x)]
        V = np.array([e * q for e in ends]) if ends else np.zeros((1, 3))
        rays = [N[0], -N[0], N[1], -N[1]]
        if not np.isfinite(hi):
            rays.append(q)
        if not np.isfinite(lo):
            rays.append(-q)
        dim = 2 if (len(ends) == 2 and hi - lo <= tol * scale) else 3
        keepA = np.array([q, -q])[[np.isfinite(hi), np.isfinite(lo)]]
        keepb = np.array([hi, -lo])[[np.isfinite(hi), np.isfinite(lo)]]
        return cls(_frozen(keepA, (3,)), _frozen(keepb), _frozen(V, (3,)), _frozen(np.array(rays), (3,)), dim,
                   {"method": "slab"})

    @classmethod
    def _clipped(cls, A, b, lo, hi, tol) -> ConvexPolyhedron | None:
        """Cut the box; ``None`` when the set reaches the box (so the box did not contain it)."""
        c = 0.5 * (lo + hi)
        half = 0.5 * (hi - lo)
        bc = b - A @ c  # about the box centre, for rounding
        size = max(1.0, float(half.max()))
        V, code = _run_clip(-half, half, A, bc, 1e-11 * size)
        if code == _clip.EMPTY:
            return cls.empty()
        if np.any(np.abs(V) >= half * (1.0 - 1e-9)):
            return None
        return cls._finish(A, b, V + c, np.zeros((0, 3)), tol, {"method": "clip"})

    @classmethod
    def _general(cls, A, b, tol) -> ConvexPolyhedron:
        """No box known: the recession cone by cutting the unit cube, then LP boxes."""
        from scipy.optimize import linprog

        cube, _ = _run_clip(-np.ones(3), np.ones(3), A, np.zeros(len(A)), 1e-13)
        R = cube[np.linalg.norm(cube, axis=1) > 1e-9] if len(cube) else cube
        R = R / np.linalg.norm(R, axis=1, keepdims=True) if len(R) else np.zeros((0, 3))
        R = _unique_rows(R, 1e-9)
        scale = max(1.0, float(np.abs(b).max()))

        def box(Aa, bb):
            lo, hi = np.empty(3), np.empty(3)
            for i in range(3):
                for sgn in (1.0, -1.0):
                    res = linprog(sgn * np.eye(3)[i], A_ub=Aa, b_ub=bb, bounds=[(None, None)] * 3,
                                  method="highs")
                    if res.status == 2:
                        return None
                    if res.status != 0:
                        raise SolverError(f"polyhedron: bounding LP failed ({res.message})", res.status,
                                          "HiGHS")
                    (lo if sgn > 0 else hi)[i] = res.x[i]
            pad = 1e-3 * max(1.0, float((hi - lo).max())) + 1e-6
            return lo - pad, hi + pad

        if not len(R):
            bx = box(A, b)
            if bx is None:
                return cls.empty()
            P = cls._clipped(A, b, bx[0], bx[1], tol)
            if P is None:
                raise SolverError("polyhedron: the LP box does not contain the set", 1, "clip")
            return cls._finish(A, b, P.vertices, np.zeros((0, 3)), tol, {"method": "lp-box"})
        # pointed and unbounded: cut across the recession cone (e . d > 0 on it)
        e = -A.sum(axis=0)
        e /= np.linalg.norm(e)
        res = linprog(e, A_ub=A, b_ub=b, bounds=[(None, None)] * 3, method="highs")
        if res.status == 2:
            return cls.empty()
        if res.status != 0:
            raise SolverError(f"polyhedron: LP failed ({res.message})", res.status, "HiGHS")
        beta0 = float(res.fun)
        for k in range(12):
            beta = beta0 + scale * 10.0 ** k
            Ac, bc = np.vstack([A, e]), np.append(b, beta)
            bx = box(Ac, bc)
            P = cls._clipped(Ac, bc, bx[0], bx[1], tol)
            if P is None or P.is_empty:
                continue
            X = P.vertices
            on = X @ e >= beta - tol * max(1.0, abs(beta))
            V, W = X[~on], X[on]
            if not len(V):
                continue
            # every cut-plane vertex must be a found vertex plus a recession direction
            D = W[:, None, :] - V[None]  # (w, v, 3)
            ok = np.all(np.einsum("kd,wvd->wvk", A, D) <= tol * (1.0 + np.linalg.norm(D, axis=2))[..., None],
                        axis=2).any(axis=1)
            if ok.all():
                return cls._finish(A, b, V, R, tol, {"method": "lp-cut", "cuts": k + 1})
        raise SolverError("polyhedron: could not separate the vertices of an unbounded set", 2, "clip")

    @classmethod
    def _finish(cls, A, b, X, R, tol, stats) -> ConvexPolyhedron:
        """Vertices from the cut points ``X``: merged, reduced to the extreme ones, checked."""
        scale = max(1.0, float(np.abs(X).max(initial=0.0)))
        X = _unique_rows(X, 1e-9 * scale)
        dim, V = _extreme(X, scale)
        A, b, V = (np.ascontiguousarray(x, dtype=float) for x in (A, b, V))
        worst, tight = _clip.violations(A, b, V, tol * scale)
        if worst > tol * scale:
            raise SolverError(f"polyhedron: a vertex violates a half-space by {worst:.2e}", 3,
                              stats.get("method", "clip"))
        if len(R):
            dim = max(dim, _rank(np.vstack([V - V[0], R]), 1e-9) if len(V) else 0)
        keep = tight | (len(R) > 0)
        stats = dict(stats, check=max(worst, 0.0))
        return cls(_frozen(A[keep], (3,)), _frozen(b[keep]), _frozen(V, (3,)), _frozen(R, (3,)), int(dim),
                   stats)

    # ------------------------------------------------------------------ queries
    @property
    def is_empty(self) -> bool:
        return self.dimension < 0

    @property
    def is_bounded(self) -> bool:
        return self.is_empty or len(self.rays) == 0

    @property
    def status(self) -> str:
        """``"empty"``, ``"point"``, ``"segment"``, ``"polygon"`` (flat), ``"polytope"`` or
        ``"unbounded"``."""
        if self.is_empty:
            return "empty"
        if not self.is_bounded:
            return "unbounded"
        return STATUSES[1 + self.dimension]

    @property
    def halfspaces(self) -> tuple[np.ndarray, np.ndarray]:
        """``(A, b)`` with ``A x <= b``."""
        return self.A, self.b

    @cached_property
    def volume(self) -> float:
        """Volume in m^3: 0 when flat, ``inf`` when unbounded with interior."""
        if self.dimension < 3:
            return 0.0
        if not self.is_bounded:
            return np.inf
        from scipy.spatial import ConvexHull

        return float(ConvexHull(self.vertices).volume)

    def support(self, direction: object) -> float:
        """``max d . x`` over the set (``inf`` if unbounded that way, ``-inf`` if empty)."""
        d = np.asarray(direction, dtype=float).reshape(3)
        if self.is_empty:
            return -np.inf
        if len(self.rays) and float(np.max(self.rays @ d)) > 1e-12 * np.linalg.norm(d):
            return np.inf
        return float(np.max(self.vertices @ d))

    def contains(self, points: object, tol: float = TOL) -> np.ndarray | bool:
        """Whether points ``(n, 3)`` (or one ``(3,)``) satisfy every half-space within ``tol``."""
        p, single = as_points(points, 3)
        if self.is_empty:
            out = np.zeros(len(p), bool)
        elif not len(self.A):
            out = np.ones(len(p), bool)
        else:
            out = np.all(p @ self.A.T - self.b <= tol, axis=1)
        return bool(out[0]) if single else out

    def slice(self, z: float) -> ConvexPolygon:
        """The horizontal section at height ``z`` (m) as a polygon in world ``(x, y)``."""
        if self.is_empty:
            return ConvexPolygon.empty()
        z = float(z)
        N, c = self.A[:, :2], self.b - self.A[:, 2] * z
        flat = np.linalg.norm(N, axis=1) <= 1e-12
        if np.any(flat & (c < -TOL * max(1.0, abs(z)))):
            return ConvexPolygon.empty()
        return ConvexPolygon.from_halfplanes(N[~flat], c[~flat])

    def max_height(self) -> tuple[np.ndarray | None, float]:
        """``(point, height)``: a highest point and its height (``(None, inf)`` when the set
        rises without bound, ``(None, -inf)`` when empty)."""
        if self.is_empty:
            return None, -np.inf
        h = self.support((0.0, 0.0, 1.0))
        if not np.isfinite(h):
            return None, np.inf
        V = self.vertices
        return V[int(np.argmax(V[:, 2]))].copy(), h

    def to_trimesh(self):
        """A bounded 3D set as a ``trimesh.Trimesh`` (its convex hull, outward faces)."""
        if self.dimension < 3 or not self.is_bounded:
            raise StanceError(f"to_trimesh: needs a bounded polytope with volume, this is {self.status}")
        import trimesh
        from scipy.spatial import ConvexHull

        hull = ConvexHull(self.vertices)
        V = self.vertices[hull.vertices]
        T = np.searchsorted(hull.vertices, hull.simplices)
        # outward winding: a convex set's face normal points away from its centroid
        n = np.cross(V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]])
        flip = np.einsum("ij,ij->i", n, V[T[:, 0]] - V.mean(axis=0)) < 0
        T[flip] = T[flip][:, ::-1]
        return trimesh.Trimesh(V, T, process=False)

    def translated(self, offset: object) -> ConvexPolyhedron:
        t = np.asarray(offset, dtype=float).reshape(3)
        if self.is_empty:
            return self
        return ConvexPolyhedron(self.A, _frozen(self.b + self.A @ t), _frozen(self.vertices + t, (3,)),
                                self.rays, self.dimension, self.stats)

    def __repr__(self) -> str:
        if self.is_empty:
            return "ConvexPolyhedron(empty)"
        return (f"ConvexPolyhedron({self.status}, {len(self.vertices)} vertices, {len(self.rays)} rays, "
                f"{len(self.A)} half-spaces)")


def _run_clip(lo, hi, A, b, eps):
    # capacities that fit the usual polytope of m half-spaces (Euler: at most 2m - 4 vertices and
    # m faces), grown when a cut overflows them
    m = len(A)
    caps = (max(_CAPS[0], 2 * m + 16), max(_CAPS[1], m + 8), _CAPS[2])
    for _ in range(6):
        try:
            V, _, _, code = _clip.clip(lo, hi, np.ascontiguousarray(A), np.ascontiguousarray(b), eps, *caps)
        except MemoryError:  # grown work arrays past the machine: a solver failure, said as one
            raise SolverError(f"polyhedron: clipping {m} half-spaces ran out of memory "
                              f"(work arrays {caps})", "memory", "clip") from None
        if code != _clip.OVERFLOW:
            return V, code
        caps = tuple(4 * c for c in caps)
    raise SolverError("polyhedron: clipping overflowed its work arrays", 4, "clip")


def _unique_rows(X: np.ndarray, tol: float) -> np.ndarray:
    """Rows of ``X`` with near-duplicates (within ``tol`` in every coordinate) merged, the first
    of each cluster kept."""
    if len(X) <= 1:
        return X
    if len(X) <= 2000:
        return X[~_clip.duplicates(np.ascontiguousarray(X, dtype=float), tol)]
    from scipy.spatial import cKDTree

    pairs = cKDTree(X).query_pairs(tol, p=np.inf, output_type="ndarray")
    dup = np.zeros(len(X), bool)
    if len(pairs):
        dup[np.max(pairs, axis=1)] = True
    return X[~dup]


def _rank(M: np.ndarray, rel: float) -> int:
    if not len(M):
        return 0
    s = np.linalg.svd(M, compute_uv=False)
    return int(np.sum(s > rel * max(1.0, s[0]))) if s[0] > 0 else 0


def _extreme(X: np.ndarray, scale: float) -> tuple[int, np.ndarray]:
    """Affine dimension of the cut points ``X`` and their extreme points. A cut keeps the old
    vertices on its side (still vertices) and adds edge crossings (vertices of the cut set: the
    edge is not in the plane, its ends being strictly on either side), so a full-dimensional
    result's points are its vertices; a flat one is reduced to its hull in its plane."""
    if len(X) == 1:
        return 0, X
    c = X.mean(axis=0)
    lam, vec = np.linalg.eigh((X - c).T @ (X - c))
    s = np.sqrt(np.maximum(lam[::-1], 0.0))
    Vt = vec[:, ::-1].T
    dim = int(np.sum(s > 1e-9 * scale))
    if dim == 0:
        return 0, c[None]
    if dim == 1:
        t = (X - c) @ Vt[0]
        return 1, X[[int(np.argmin(t)), int(np.argmax(t))]]
    if dim == 2:
        Y = (X - c) @ Vt[:2].T
        poly = ConvexPolygon.from_points(Y)
        return 2, poly.vertices @ Vt[:2] + c
    return 3, X
