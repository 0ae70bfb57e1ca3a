"""Convex polygons in the plane: the one geometry module that 2D and 3D results share.

A :class:`ConvexPolygon` is a closed convex set given by half-planes ``normals @ x <= offsets``
together with its boundary: the finite ``vertices`` in counter-clockwise order and, when the set
is unbounded, the ``rays`` that generate its recession cone. It may be empty, a point, a segment,
a bounded polygon, or unbounded (a half-plane, a strip, a wedge, the whole plane); every one of
these is an ordinary value, never an exception and never clipped to a box.

Half-plane intersection (:meth:`ConvexPolygon.from_halfplanes`) works in a frame ``(e, d)``
chosen so that every constraint bounds ``b = d . x`` from below or above (or bounds ``a = e . x``):
the set is ``a`` in an interval and ``U(a) <= b <= L(a)`` between the upper envelope ``U`` of the
lower-bounding lines and the lower envelope ``L`` of the upper-bounding ones. This is the same
two-envelope picture as the appendix's line sweep, and it handles unbounded sets without a box.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from . import jit
from .errors import StanceError
from .frozen import Value, readonly
from .validate import array, rotation_matrix, tolerance, vector
from .validate import points as as_points

_EMPTY2 = readonly(np.zeros((0, 2)))
_EMPTY1 = readonly(np.zeros(0))
# How far (relative to the set's size, at least 1 m) a directly constructed polygon's vertices
# may sit off its half-planes: far above the rounding of any construction here (~1e-15), far
# below a wrong vertex.
CHECK_TOL = 1e-9
# The O(n m) vertex checks of a direct construction run up to this many vertex-line pairs
# (about 10 ms); larger polygons (exact-cone bounds with thousands of half-planes, built at a
# cost of seconds) get the O(n + m) checks only.
CHECK_PAIRS = 4_000_000
# Rings up to this many vertex-line pairs get the O(n m) scan alone (microseconds); larger ones
# are first checked in O(n + m) by _ring_fits (a separate kernel, compiled when first needed)
FIT_PAIRS = 2048


def _upper_envelope(alpha: np.ndarray, beta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lines ``alpha a + beta`` forming ``max_i`` over ``a`` in R, left to right.

    Returns the indices of the active lines (slopes increasing) and the ``a`` breakpoints
    between consecutive ones (length one less).
    """
    # Slopes equal to rounding (parallel normals normalised separately differ by ~1e-17) are
    # one slope: meeting far away, such lines would make a spurious vertex at ~1e15 m.
    by_slope = np.argsort(alpha, kind="stable")
    a_sorted = alpha[by_slope]
    run = np.concatenate([[0], np.cumsum(np.diff(a_sorted) > 1e-12 * (1.0 + np.abs(a_sorted[1:])))])
    slope_id = np.empty(len(alpha), dtype=int)
    slope_id[by_slope] = run
    order = np.lexsort((beta, slope_id))  # by slope, then intercept
    # among equal slopes only the highest intercept matters: it is the last of each run
    keep = np.append(slope_id[order][1:] != slope_id[order][:-1], True)
    order = order[keep]
    alpha, beta = alpha[order], beta[order]
    stack: list[int] = []
    for j in range(len(alpha)):
        while len(stack) >= 2:
            i, k = stack[-2], stack[-1]
            # line k is useless if line j overtakes i no later than k does
            if (beta[i] - beta[j]) * (alpha[k] - alpha[i]) <= (beta[i] - beta[k]) * (alpha[j] - alpha[i]):
                stack.pop()
            else:
                break
        stack.append(j)
    s = np.array(stack, dtype=int)
    bps = (beta[s[:-1]] - beta[s[1:]]) / (alpha[s[1:]] - alpha[s[:-1]])
    return order[s], bps


@dataclass(frozen=True)
class _Envelope:
    alpha: np.ndarray  # slopes of the active lines, left to right
    beta: np.ndarray
    breaks: np.ndarray  # a-values where the active line changes

    @classmethod
    def build(cls, alpha: np.ndarray, beta: np.ndarray, upper: bool) -> _Envelope | None:
        if len(alpha) == 0:
            return None
        sign = 1.0 if upper else -1.0
        idx, bps = _upper_envelope(sign * alpha, sign * beta)
        return cls(alpha[idx], beta[idx], bps)

    def piece(self, a: np.ndarray) -> np.ndarray:
        return np.searchsorted(self.breaks, a, side="right")

    def __call__(self, a: np.ndarray) -> np.ndarray:
        i = self.piece(a)
        return self.alpha[i] * a + self.beta[i]


@dataclass(frozen=True, eq=False)
class ConvexPolygon(Value):
    """A closed convex subset of the plane (see the module docstring).

    Attributes
    ----------
    normals, offsets:
        ``(m, 2)`` unit outward normals and ``(m,)`` offsets: the set is ``normals @ x <= offsets``.
    vertices:
        ``(n, 2)`` finite vertices, counter-clockwise along the boundary (for an unbounded set,
        from the end of the incoming ray to the start of the outgoing one).
    rays:
        ``(r, 2)`` unit directions generating the recession cone; empty when bounded.
    is_empty:
        whether the set is empty.
    anchors:
        ``(a, 2)`` boundary points used for distances when there are no vertices.

    Build one with :meth:`from_points`, :meth:`from_vertices`, :meth:`from_halfplanes`,
    :meth:`empty` or :meth:`plane`. Direct construction ``ConvexPolygon(normals, offsets,
    vertices, rays, is_empty, anchors)`` is checked (:func:`check_polygon`): shapes, finite
    numbers, unit normals and rays, rays in the recession cone, every vertex in the set and on
    its boundary, bounded vertices counter-clockwise; arrays are stored read-only.

    Polygons are immutable values: ``==`` compares the stored arrays exactly and ``hash`` hashes
    their bytes (:mod:`stance2d.frozen`); ``area``, ``dimension`` and ``centroid`` are computed
    once, when first asked. A polygon is also a region (:attr:`status`, :attr:`inner`,
    :attr:`outer`, :attr:`hausdorff_bound`), the simplest one: it is its own inner and outer
    bound.
    """

    normals: np.ndarray
    offsets: np.ndarray
    vertices: np.ndarray
    rays: np.ndarray
    is_empty: bool
    anchors: np.ndarray  # boundary points used for distances when there are no vertices

    def __post_init__(self) -> None:
        arrays = check_polygon(self.normals, self.offsets, self.vertices, self.rays, self.is_empty,
                               self.anchors)
        for name, a in zip(("normals", "offsets", "vertices", "rays", "anchors"), arrays, strict=True):
            if a is not getattr(self, name):  # a copy (the caller's array was writable or not float)
                object.__setattr__(self, name, a)
        if type(self.is_empty) is not bool:
            object.__setattr__(self, "is_empty", bool(self.is_empty))

    # ------------------------------------------------------------------ construction
    @classmethod
    def empty(cls) -> ConvexPolygon:
        """The empty set."""
        n = np.array([[1.0, 0.0], [-1.0, 0.0]])
        return _trusted(cls, n, np.array([-1.0, -1.0]), _EMPTY2, _EMPTY2, True, _EMPTY2)

    @classmethod
    def plane(cls) -> ConvexPolygon:
        """The whole plane."""
        rays = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
        return _trusted(cls, _EMPTY2, np.zeros(0), _EMPTY2, rays, False, np.zeros((1, 2)))

    @classmethod
    def from_points(cls, pts: object) -> ConvexPolygon:
        """The convex hull of ``(n, 2)`` points (Andrew's monotone chain); degenerate hulls are
        points and segments."""
        p, _ = as_points(pts, 2)
        if len(p) == 0:
            return cls.empty()
        p = np.unique(p, axis=0)  # sorted by x then y
        # points apart by a few ulps of their coordinates are one point: the half-plane form
        # cannot tell an edge that short from a corner (its normal would be rounding noise)
        same = 8 * np.finfo(float).eps * float(np.abs(p).max())
        if len(p) > 1 and np.abs(p - p[0]).max() <= same:
            p = p[:1]
        if len(p) <= 2:
            hull = p
        else:
            def chain(seq: list) -> list:
                out: list = []
                for q in seq:
                    if out and max(abs(q[0] - out[-1][0]), abs(q[1] - out[-1][1])) <= same:
                        continue  # a near-duplicate of the point just kept
                    while len(out) >= 2:
                        (ox, oy), (ax, ay) = out[-2], out[-1]
                        turn = (ax - ox) * (q[1] - oy) - (ay - oy) * (q[0] - ox)
                        # collinear to rounding (sine of the turn below 1e-12) is collinear: the
                        # half-plane form could not tell such a corner from a straight edge
                        # ... but only going on: a hairpin back along the line (ties in x broken
                        # by 1e-17) leaves an extreme point that must stay
                        forward = (ax - ox) * (q[0] - ax) + (ay - oy) * (q[1] - ay) > 0
                        if turn <= 0 or (forward and turn <= 1e-12 * math.hypot(ax - ox, ay - oy)
                                         * math.hypot(q[0] - ox, q[1] - oy)):
                            out.pop()
                        else:
                            break
                    out.append(q)
                return out
            seq = [tuple(q) for q in p.tolist()]
            lower, upper = chain(seq), chain(seq[::-1])
            hull = np.array(lower[:-1] + upper[:-1])
        return cls._bounded(hull)

    @classmethod
    def from_vertices(cls, vertices: object) -> ConvexPolygon:
        """The bounded set with the given vertices ``(n, 2)``: one (a point), two (a segment) or
        more, counter-clockwise around a convex polygon with interior.

        The list is checked, not repaired: repeated consecutive vertices, a clockwise, reflex,
        self-winding or collinear list raise :class:`StanceError` (use :meth:`from_points`
        for the hull of arbitrary points). A consecutive triple collinear to rounding (sine of
        the turn within ``CHECK_TOL``) is accepted."""
        v, _ = as_points(vertices, 2, "vertices")
        if len(v) == 0:
            raise StanceError("vertices: at least one is needed (ConvexPolygon.empty() is the empty set)")
        if len(v) >= 2:
            _check_ring(v, "vertices")
        return cls._bounded(v)

    @classmethod
    def from_ring(cls, normals: object, offsets: object, vertices: object) -> ConvexPolygon:
        """The bounded polygon with counter-clockwise ``vertices`` ``(n, 2)`` and the half-planes
        ``normals @ x <= offsets`` (``(m, 2)`` unit outward normals, ``(m,)`` offsets; anchors: the
        vertices), checked exactly as direct construction checks it (:func:`check_polygon`).

        A solver's own output in the form it computes it, built with the least Python: arrays
        already read-only, C-contiguous and float64 go to the compiled check as they are (any
        other input takes the direct constructor, with its conversions and messages)."""
        N, c, V = normals, offsets, vertices
        if (type(N) is np.ndarray and type(c) is np.ndarray and type(V) is np.ndarray
                and N.dtype.char == "d" and c.dtype.char == "d" and V.dtype.char == "d"
                and N.ndim == 2 and c.ndim == 1 and V.ndim == 2 and N.shape[1] == 2 and V.shape[1] == 2
                and 0 < len(c) == len(N) and len(V) > 0 and not (N.flags.writeable or c.flags.writeable
                                                               or V.flags.writeable)
                and N.flags.c_contiguous and c.flags.c_contiguous and V.flags.c_contiguous
                and jit.loaded()):
            n, m = len(V), len(N)
            # (_check_numbers' steps for arrays of the kernels' one type, without re-checking it)
            pairs = n * m <= CHECK_PAIRS
            if pairs and n >= 3 and n * m > FIT_PAIRS:
                pairs = not _fits_kernel(N, c, V)
            if _numbers_kernel(N, c, V, _EMPTY2, V, True, pairs)[0]:
                _check_numbers(N, c, V, _EMPTY2, True, A=V)  # raises, with its message
            self = object.__new__(cls)
            self.__dict__.update(normals=N, offsets=c, vertices=V, rays=_EMPTY2, is_empty=False, anchors=V)
            return self
        return cls(normals, offsets, vertices, _EMPTY2, False, vertices)

    @classmethod
    def _bounded(cls, v: np.ndarray) -> ConvexPolygon:
        """A bounded set from its checked counter-clockwise vertices (1, 2 or more)."""
        v = np.asarray(v, dtype=float)
        if len(v) == 1:
            normals = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
            offsets = normals @ v[0]
        else:
            edges = np.roll(v, -1, axis=0) - v
            if len(v) == 2:
                edges = edges[:1]
            lengths = np.hypot(edges[:, 0], edges[:, 1])  # no underflow for subnormal edges
            out = np.stack([edges[:, 1], -edges[:, 0]], axis=1) / lengths[:, None]
            if len(v) == 2:
                t = edges[0] / lengths[0]
                out = np.vstack([out, -out, t, -t])
                offsets = np.array([out[0] @ v[0], out[1] @ v[0], t @ v[1], -t @ v[0]])
            else:
                offsets = np.einsum("ij,ij->i", out, v)
            normals = out
        v = readonly(v)
        return _trusted(cls, normals, offsets, v, _EMPTY2, False, v)

    @classmethod
    def from_halfplanes(cls, normals: object, offsets: object, tol: float = 1e-12) -> ConvexPolygon:
        """The intersection of half-planes ``normals @ x <= offsets``.

        ``normals`` ``(m, 2)`` need not be unit; ``offsets`` ``(m,)``. ``tol`` is relative to
        the largest offset: constraints violated by less than that count as touching, which is
        what makes a zero-width strip a segment rather than empty.
        """
        N, c = array(normals, "normals", "halfplanes"), array(offsets, "offsets", "halfplanes")
        tol = tolerance(tol, "tol", "halfplanes")
        if N.shape == (2,):
            N = N[None]
        if N.ndim != 2 or N.shape[1] != 2:
            raise StanceError(f"halfplanes: normals must have shape (m, 2), got shape {N.shape}")
        c = c.reshape(-1) if c.ndim <= 1 else c
        if c.ndim != 1:
            raise StanceError(f"halfplanes: offsets must have shape (m,), got shape {c.shape}")
        if len(N) != len(c):
            raise StanceError(f"halfplanes: {len(N)} normals but {len(c)} offsets")
        if not (np.all(np.isfinite(N)) and np.all(~np.isnan(c))):
            raise StanceError("halfplanes: normals must be finite and offsets not NaN")
        norms = np.linalg.norm(N, axis=1)
        zero = norms <= 1e-300
        if np.any(zero & (c < 0)) or np.any(c == -np.inf):
            return cls.empty()
        live = ~zero & (c < np.inf)
        N, c = N[live] / norms[live, None], c[live] / norms[live]
        if len(N) == 0:
            return cls.plane()
        scale = max(1.0, float(np.max(np.abs(c))))
        eps = tol * scale
        theta = np.arctan2(N[:, 1], N[:, 0])
        ts = np.sort(theta)
        gaps = np.diff(np.append(ts, ts[0] + 2 * np.pi))
        g = int(np.argmax(gaps))
        gmax = gaps[g]
        ang_tol = 1e-10
        if gmax > np.pi - ang_tol:
            phi = ts[g] + gmax / 2  # inside the recession cone: every constraint bounds b below
        else:
            psi = np.sort(np.mod(theta + np.pi / 2, np.pi))
            pg = np.diff(np.append(psi, psi[0] + np.pi))
            h = int(np.argmax(pg))
            phi = psi[h] + pg[h] / 2
        d = np.array([np.cos(phi), np.sin(phi)])
        e = np.array([d[1], -d[0]])
        s = N @ d
        r = N @ e
        abound = np.abs(s) <= max(np.sin(ang_tol), 1e-9) if gmax > np.pi - ang_tol else np.zeros(len(s), bool)
        lower = (s < 0) & ~abound
        upper = (s > 0) & ~abound
        alpha, beta = -r / np.where(abound, 1.0, s), c / np.where(abound, 1.0, s)
        a_lo, a_hi = -np.inf, np.inf
        for ri, ci in zip(r[abound], c[abound], strict=True):
            if ri > 0:
                a_hi = min(a_hi, ci / ri)
            else:
                a_lo = max(a_lo, ci / ri)
        if a_lo > a_hi + eps:
            return cls.empty()
        a_hi = max(a_hi, a_lo)
        U = _Envelope.build(alpha[lower], beta[lower], upper=True)
        L = _Envelope.build(alpha[upper], beta[upper], upper=False)
        if U is not None and L is not None:
            interval = cls._feasible_interval(U, L, a_lo, a_hi, eps)
            if interval is None:
                return cls.empty()
            a_lo, a_hi = interval
        return cls._assemble(N, c, d, e, U, L, a_lo, a_hi, eps)

    @staticmethod
    def _feasible_interval(U: _Envelope, L: _Envelope, a_lo: float, a_hi: float,
                           eps: float) -> tuple[float, float] | None:
        """The interval of ``a`` in ``[a_lo, a_hi]`` where ``U(a) <= L(a) + eps``."""
        cuts = np.unique(np.concatenate([U.breaks, L.breaks]))
        cuts = cuts[(cuts > a_lo) & (cuts < a_hi)]
        lo_edges = np.concatenate([[a_lo], cuts])
        hi_edges = np.concatenate([cuts, [a_hi]])
        # a representative point of each piece picks its active lines
        mid = np.where(np.isfinite(lo_edges) & np.isfinite(hi_edges), (lo_edges + hi_edges) / 2,
                       np.where(np.isfinite(lo_edges), lo_edges + 1.0,
                                np.where(np.isfinite(hi_edges), hi_edges - 1.0, 0.0)))
        iu, il = U.piece(mid), L.piece(mid)
        slope = U.alpha[iu] - L.alpha[il]
        icpt = U.beta[iu] - L.beta[il]
        with np.errstate(divide="ignore", invalid="ignore"):
            root = -icpt / slope
        start = np.where(slope < 0, np.maximum(lo_edges, root), lo_edges)
        end = np.where(slope > 0, np.minimum(hi_edges, root), hi_edges)
        # roots are exact line crossings; the tolerance only decides whether a piece that
        # closes to a point (or a zero-width segment) still counts
        flat_bad = (np.abs(slope) <= 1e-15) & (icpt > eps)
        width_tol = eps / np.maximum(np.abs(slope), 1.0)
        ok = (start <= end + width_tol) & ~flat_bad
        if not np.any(ok):
            return None
        lo, hi = float(np.min(start[ok])), float(np.max(end[ok]))
        return lo, max(lo, hi)

    @classmethod
    def _assemble(cls, N, c, d, e, U, L, a_lo, a_hi, eps) -> ConvexPolygon:
        def world(a, b):
            return np.outer(a, e) + np.outer(b, d)

        def chain(env: _Envelope | None, forward: bool) -> np.ndarray:
            if env is None:
                return _EMPTY2
            inner = env.breaks[(env.breaks > a_lo) & (env.breaks < a_hi)]
            a = np.concatenate([[a_lo], inner, [a_hi]])
            a = a[np.isfinite(a)]
            if not forward:
                a = a[::-1]
            return world(a, env(a))

        verts = np.vstack([chain(U, True), chain(L, False)])
        if len(verts):
            # drop repeats (a point or segment meets itself), keeping the cyclic order
            keep = np.ones(len(verts), bool)
            last = verts[0]
            for i in range(1, len(verts)):
                if np.max(np.abs(verts[i] - last)) <= eps * 10:
                    keep[i] = False
                else:
                    last = verts[i]
            verts = verts[keep]
            if len(verts) > 1 and np.max(np.abs(verts[-1] - verts[0])) <= eps * 10:
                verts = verts[:-1]
        rays = []
        if U is None:
            rays.append(-d)
        if L is None:
            rays.append(d)
        for side, a_end in ((-1.0, a_lo), (1.0, a_hi)):
            if np.isfinite(a_end):
                continue
            env_slopes = [env.alpha[0 if side < 0 else -1] for env in (U, L) if env is not None]
            slope = env_slopes[0] if env_slopes else 0.0
            rays.append(side * e + side * slope * d)
        rays = np.array(rays).reshape(-1, 2)
        if len(rays):
            rays = rays / np.linalg.norm(rays, axis=1, keepdims=True)
        # keep only the half-planes that touch the set
        if len(rays):
            unbounded_dir = np.any(N @ rays.T > 1e-9, axis=1)
        else:
            unbounded_dir = np.zeros(len(N), bool)
        if len(verts):
            support = np.max(N @ verts.T, axis=1)
        else:
            support = np.full(len(N), -np.inf)
        touching = unbounded_dir | (support >= c - 10 * eps)
        if not len(verts):
            # no vertex: a half-plane, a strip or a line, so every normal is +-n (two non-parallel
            # lines would meet in a vertex); of each side only the tightest line is boundary
            side = N @ N[0] > 0
            touching = np.zeros(len(N), bool)
            for group in (side, ~side):
                if np.any(group):
                    touching[np.flatnonzero(group)[np.argmin(c[group])]] = True
        Nk, ck = N[touching], c[touching]
        key = np.round(np.column_stack([Nk, ck]), 12)
        _, first = np.unique(key, axis=0, return_index=True)
        Nk, ck = Nk[np.sort(first)], ck[np.sort(first)]
        order = np.argsort(np.arctan2(Nk[:, 1], Nk[:, 0]))
        Nk, ck = Nk[order], ck[order]
        if len(verts):
            anchors = verts
        else:
            anchors = Nk * ck[:, None] if len(Nk) else np.zeros((1, 2))
        return _trusted(cls, Nk, ck, verts, rays, False, anchors)

    # ------------------------------------------------------------------ queries
    @property
    def is_bounded(self) -> bool:
        return self.is_empty or len(self.rays) == 0

    @cached_property
    def dimension(self) -> int:
        """-1 empty, 0 point, 1 segment/ray/line, 2 with interior."""
        if self.is_empty:
            return -1
        if len(self.rays) == 0:
            v = self.vertices
            if len(v) == 1:
                return 0
            span = v - v[0]
            # relative to the set's own extent (plus the rounding of its coordinates): relative to
            # the coordinates, a 1 m triangle 1e12 m out would be a segment
            tol = 1e-12 * max(1.0, float(np.abs(span).max())) + 1e-15 * float(np.abs(v).max())
            return 1 if np.linalg.matrix_rank(span, tol=tol) < 2 else 2
        pts = np.vstack([self.anchors - self.anchors[0], self.rays])
        if np.linalg.matrix_rank(pts, tol=1e-12) < 2:
            return 1
        # a line or ray with both orientations of one direction is still one-dimensional
        return 2 if not self._is_line_like() else 1

    def _is_line_like(self) -> bool:
        # two opposite half-planes with equal offsets: width zero
        for i in range(len(self.normals)):
            for j in range(i + 1, len(self.normals)):
                if np.allclose(self.normals[i], -self.normals[j], atol=1e-12) and \
                        abs(self.offsets[i] + self.offsets[j]) <= 1e-12 * max(1.0, abs(self.offsets[i])):
                    return True
        return False

    @cached_property
    def area(self) -> float:
        """Area in m^2: ``inf`` for an unbounded set with interior, 0 when degenerate."""
        if self.is_empty:
            return 0.0
        if not self.is_bounded:
            return np.inf if self.dimension == 2 else 0.0
        v = self.vertices
        if len(v) < 3:
            return 0.0
        v = v - v[0]  # about a vertex: at 1e12 m the shoelace products would cancel to noise
        x, y = v[:, 0], v[:, 1]
        return float(0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))

    @property
    def centroid(self) -> np.ndarray:
        """Centroid of a bounded set (vertex mean when degenerate), read-only ``(2,)``."""
        if self.is_empty or not self.is_bounded:
            raise StanceError("centroid: the set is empty or unbounded")
        return self._centroid

    @cached_property
    def _centroid(self) -> np.ndarray:
        v = self.vertices
        if len(v) < 3 or self.area == 0:
            return readonly(v.mean(axis=0))
        x, y = v[:, 0] - v[0, 0], v[:, 1] - v[0, 1]  # about a vertex, as in ``area``
        xn, yn = np.roll(x, -1), np.roll(y, -1)
        w = x * yn - xn * y
        a = w.sum() / 2
        return readonly(v[0] + np.array([((x + xn) * w).sum(), ((y + yn) * w).sum()]) / (6 * a))

    # ------------------------------------------------------------------ the region interface
    @property
    def status(self) -> str:
        """``"empty"``, ``"point"``, ``"segment"``, ``"polygon"`` (bounded, with interior) or
        ``"unbounded"``."""
        if self.is_empty:
            return "empty"
        if not self.is_bounded:
            return "unbounded"
        return ("point", "segment", "polygon")[self.dimension]

    @property
    def inner(self) -> ConvexPolygon:
        """The set itself: a polygon is known exactly, so it is its own inner bound."""
        return self

    @property
    def outer(self) -> ConvexPolygon:
        """The set itself (see :attr:`inner`)."""
        return self

    @property
    def hausdorff_bound(self) -> float:
        """0: the distance between :attr:`inner` and :attr:`outer`."""
        return 0.0

    def contains(self, points: object, tol: float = 1e-9) -> np.ndarray | bool:
        """Whether points ``(n, 2)`` (or one ``(2,)``) lie in the set, within ``tol`` metres."""
        p, single = as_points(points, 2)
        tol = tolerance(tol, "tol", "contains")
        if self.is_empty:
            inside = np.zeros(len(p), bool)
        elif len(self.normals) == 0:
            inside = np.ones(len(p), bool)
        else:
            slack = np.max(p @ self.normals.T - self.offsets, axis=1)
            inside = slack <= 0.0
            # within tol of every half-plane is not within tol of the set near a sharp vertex
            # (or along a sliver): those points are decided by the exact distance
            band = ~inside & (slack <= tol)
            if np.any(band):
                inside[band] = np.atleast_1d(self.distance(p[band])) <= tol
        return bool(inside[0]) if single else inside

    def support(self, direction: object) -> float:
        """``max_{x in set} direction . x`` (``inf`` if unbounded that way, ``-inf`` if empty)."""
        u = vector(direction, 2, "direction", "support")
        if self.is_empty:
            return -np.inf
        if len(self.rays) and np.max(self.rays @ u) > 1e-12 * np.linalg.norm(u):
            return np.inf
        pts = self.vertices if len(self.vertices) else self.anchors
        return float(np.max(pts @ u))

    def max_height(self) -> float:
        """The highest point of the set (``max y``)."""
        return self.support((0.0, 1.0))

    def distance(self, points: object) -> np.ndarray | float:
        """Euclidean distance from points ``(n, 2)`` (or one ``(2,)``) to the set (0 inside).

        The nearest point of a convex polygon to an outside point is a vertex or the foot of
        the perpendicular on a boundary line that lies in the set, so the minimum over those
        candidates is exact, bounded or not.

        A foot lies in the set when it violates no half-plane by more than 1e-12 of the
        offsets' and its own coordinates' size, or than the polygon's own points (vertices,
        anchors) violate them (its rounding, checked to ``CHECK_TOL`` when it was built): a
        line's two nearly opposite lines, whose offsets disagree by 1e-12 relative (a line
        section scaled by 256 from units of its stance), or which diverge by their angle's
        rounding far along them, otherwise left no foot in the set, and the distance was
        infinite. The anchors (boundary points) bound it from above in any case.
        """
        p, single = as_points(points, 2)
        if self.is_empty:
            out = np.full(len(p), np.inf)
        elif len(self.normals) == 0:
            out = np.zeros(len(p))
        elif self.is_bounded and len(self.vertices):
            out = _distance_to_boundary(p, self.vertices)
            if len(self.vertices) >= 3:
                out[np.all(p @ self.normals.T - self.offsets <= 0, axis=1)] = 0.0
        else:
            N, c = self.normals, self.offsets
            excess = p @ N.T - c  # (n, m)
            feet = p[:, None, :] - excess[..., None] * N[None]  # projections on each line
            scale = max(1.0, float(np.max(np.abs(c))))
            own = np.vstack([self.vertices, self.anchors])
            slack = max(0.0, float(np.max(own @ N.T - c)))  # the polygon's own rounding
            tol = 1e-12 * np.maximum(scale, np.abs(feet).max(axis=2)) + slack  # (n, m)
            ok = np.all(feet @ N.T - c <= tol[..., None], axis=2)
            d = np.where(ok, np.abs(excess), np.inf).min(axis=1)
            dv = np.linalg.norm(p[:, None, :] - own[None], axis=2).min(axis=1)
            d = np.minimum(d, dv)
            out = np.where(np.all(excess <= 0, axis=1), 0.0, d)
        return float(out[0]) if single else out

    def hausdorff(self, other: ConvexPolygon) -> float:
        """Hausdorff distance in metres.

        For convex sets the distance to a convex set is convex, so its maximum over a bounded
        polygon is at a vertex; for unbounded sets with the same recession cone the maximum is
        at a finite vertex (or a boundary point when there is none), and with different cones
        the distance is infinite.
        """
        other = _as_polygon(other, "hausdorff")
        if self.is_empty and other.is_empty:
            return 0.0
        if self.is_empty or other.is_empty:
            return np.inf
        if self.is_bounded != other.is_bounded:
            return np.inf
        if not self.is_bounded and not _same_cone(self.rays, other.rays):
            return np.inf
        a = self.vertices if len(self.vertices) else self.anchors
        b = other.vertices if len(other.vertices) else other.anchors
        return float(max(np.max(other.distance(a)), np.max(self.distance(b))))

    def intersection(self, other: ConvexPolygon) -> ConvexPolygon:
        """The intersection of two convex sets."""
        other = _as_polygon(other, "intersection")
        if self.is_empty or other.is_empty:
            return ConvexPolygon.empty()
        return ConvexPolygon.from_halfplanes(np.vstack([self.normals, other.normals]),
                                             np.concatenate([self.offsets, other.offsets]))

    def translated(self, offset: object) -> ConvexPolygon:
        """The set moved by ``offset`` ``(2,)``."""
        t = vector(offset, 2, "offset", "translated")
        if self.is_empty:
            return self
        return _trusted(ConvexPolygon, self.normals, self.offsets + self.normals @ t, self.vertices + t,
                                   self.rays, False, self.anchors + t)

    def transformed(self, matrix: object, offset: object = (0.0, 0.0)) -> ConvexPolygon:
        """The image under ``x -> matrix @ x + offset`` for an orthogonal ``matrix`` (a rotation
        or a reflection; anything else is refused, since it would not map the unit normals)."""
        R = rotation_matrix(matrix, 2, "transformed", "matrix", reflections=True)
        t = vector(offset, 2, "offset", "transformed")
        if self.is_empty:
            return self
        normals = self.normals @ R.T
        vertices, anchors = self.vertices @ R.T + t, self.anchors @ R.T + t
        if np.linalg.det(R) < 0:  # a reflection reverses the boundary: keep it counter-clockwise
            vertices, anchors = vertices[::-1], anchors[::-1]
        return _trusted(ConvexPolygon, normals, self.offsets + normals @ t, vertices,
                        self.rays @ R.T, False, anchors)

    def __repr__(self) -> str:
        if self.is_empty:
            return "ConvexPolygon(empty)"
        if not self.is_bounded:
            return f"ConvexPolygon(unbounded, {len(self.vertices)} vertices, rays={self.rays.tolist()})"
        return f"ConvexPolygon({len(self.vertices)} vertices, area={self.area:.6g})"


def _as_polygon(other: object, where: str) -> ConvexPolygon:
    """``other`` as a polygon: a :class:`ConvexPolygon`, or a region made of one (``.polygon``,
    as a stance3d ``CrossSection``); anything else is an error naming the argument."""
    if isinstance(other, ConvexPolygon):
        return other
    poly = getattr(other, "polygon", None)
    if isinstance(poly, ConvexPolygon):
        return poly
    raise StanceError(f"{where}: other must be a ConvexPolygon, got {type(other).__name__}")


def _trusted(cls: type, normals, offsets, vertices, rays, is_empty, anchors) -> ConvexPolygon:
    """A polygon from arrays that this module computed and knows valid, without the checks of
    direct construction (half-plane intersection tolerates violations of its ``tol``, which the
    checks would not)."""
    self = object.__new__(cls)
    for name, v in (("normals", normals), ("offsets", offsets), ("vertices", vertices),
                    ("rays", rays), ("anchors", anchors)):
        object.__setattr__(self, name, readonly(v))
    object.__setattr__(self, "is_empty", bool(is_empty))
    return self


def _array(value: object, field: str, shape: tuple) -> np.ndarray:
    if (type(value) is np.ndarray and value.dtype.char == "d" and value.ndim == len(shape)
            and not value.flags.writeable and (value.ndim == 1 or value.shape[1] == 2)):
        return value  # already a read-only float array of the right shape (contiguity aside)
    try:
        a = readonly(value)
    except (TypeError, ValueError) as exc:
        raise StanceError(f"ConvexPolygon: {field} must be a float array, got {value!r}") from exc
    if a.ndim != len(shape) or (len(shape) == 2 and a.shape[1] != 2):
        want = "(n, 2)" if len(shape) == 2 else "(n,)"
        raise StanceError(f"ConvexPolygon: {field} must have shape {want}, got {a.shape}")
    return a


def _numbers(N, c, V, R, A, ring, pairs):  # compiled: _numbers_kernel
    """The numeric invariants, one pass each: returns ``(code, index, value)``, code 0 when all
    hold (the codes are :data:`_FAULTS`' keys). ``ring``: check ``V`` as a closed
    counter-clockwise ring; ``pairs``: run the O(n m) vertex checks (which a large ring skips
    when :func:`_ring_fits` has done them in O(n + m))."""
    n, m, r = V.shape[0], N.shape[0], R.shape[0]
    for i in range(A.shape[0]):
        if not (np.isfinite(A[i, 0]) and np.isfinite(A[i, 1])):
            return 10, i, 0.0
    size = 1.0
    for i in range(n):
        for d in range(2):
            if not np.isfinite(V[i, d]):
                return 1, i, V[i, d]
            size = max(size, abs(V[i, d]))
    for j in range(m):
        if not (np.isfinite(c[j]) and np.isfinite(N[j, 0]) and np.isfinite(N[j, 1])):
            return 1, j, c[j]
        size = max(size, abs(c[j]))
        q = N[j, 0] * N[j, 0] + N[j, 1] * N[j, 1]
        if abs(q - 1.0) > 2 * CHECK_TOL:
            return 2, j, q
    for k in range(r):
        q = R[k, 0] * R[k, 0] + R[k, 1] * R[k, 1]
        if not abs(q - 1.0) <= 2 * CHECK_TOL:
            return 3, k, q
        for j in range(m):
            q = N[j, 0] * R[k, 0] + N[j, 1] * R[k, 1]
            if q > CHECK_TOL:
                return 4, k, q
    tol = CHECK_TOL * size
    if pairs and m > 0:
        for i in range(n):
            out, near = -np.inf, np.inf
            for j in range(m):
                q = N[j, 0] * V[i, 0] + N[j, 1] * V[i, 1] - c[j]
                out = max(out, q)
                near = min(near, abs(q))
            if out > tol:
                return 5, i, out
            if near > tol:
                return 6, i, near
    if ring and n >= 2:
        total = 0.0
        prev = 0.0
        for i in range(n + 1):
            a, b = V[i % n], V[(i + 1) % n]
            ex, ey = b[0] - a[0], b[1] - a[1]
            if ex == 0.0 and ey == 0.0:
                return 7, i % n, 0.0
            ang = np.arctan2(ey, ex)
            if i > 0 and n > 2:
                turn = (ang - prev + np.pi) % (2 * np.pi) - np.pi  # in [-pi, pi)
                if turn < -CHECK_TOL:
                    return 8, i % n, turn
                total += turn
            prev = ang
        if n > 2 and not 3.0 < total < 9.0:  # once around (2 pi), not 0 or 4 pi
            return 9, 0, total
    return 0, 0, 0.0


def _ring_fits(N, c, V):  # compiled: _fits_kernel
    """Whether every vertex of the ring ``V`` lies inside the half-planes ``N x <= c`` and on one
    of their lines (to ``CHECK_TOL`` of the set's size), found in O(n + m) for a convex
    counter-clockwise ring whose normals come in (cyclic) angular order: the O(n m) vertex checks
    of :func:`_numbers`, which then need not run. False (the scan then decides, and reports a
    fault) when it finds one, or when the ring or the normals' order is not as assumed. Its own
    compiled function, called only for large rings (exact-cone bounds with hundreds of
    vertices and lines): a polyhedral section's first call does not compile it."""
    n, m = V.shape[0], N.shape[0]
    size = 1.0
    for i in range(n):
        size = max(size, abs(V[i, 0]), abs(V[i, 1]))
    for j in range(m):
        size = max(size, abs(c[j]))
    tol = CHECK_TOL * size
    # (inline rather than helper functions: each compiled function adds to the first call's
    # compile time). The ring conditions first (as _numbers', without reporting): a linear
    # function is unimodal around a convex ring, so the vertex maximising each normal, in angular
    # order, is followed around by climbing (a rotating caliper) and checked with its neighbours;
    # the vertices within tol of each line are the arc about it, walked to mark them; a vertex
    # left unmarked is scanned against every line
    ok = True
    total = 0.0
    prev = 0.0
    for i in range(n + 1):
        ex, ey = V[(i + 1) % n, 0] - V[i % n, 0], V[(i + 1) % n, 1] - V[i % n, 1]
        if ex == 0.0 and ey == 0.0:
            ok = False
            break
        ang = np.arctan2(ey, ex)
        if i > 0:
            turn = (ang - prev + np.pi) % (2 * np.pi) - np.pi
            if turn < -CHECK_TOL:
                ok = False
                break
            total += turn
        prev = ang
    ok = ok and 3.0 < total < 9.0
    on = np.zeros(n, dtype=np.bool_)
    # the normals must come in (cyclic) angular order, as the constructions here and the
    # exact-cone bounds give them: the kernel sorts nothing (a compiled sort would double
    # its compile time); otherwise _numbers' scan runs
    start, drops = 0, 0
    for j in range(m):
        j2 = (j + 1) % m
        if np.arctan2(N[j2, 1], N[j2, 0]) < np.arctan2(N[j, 1], N[j, 0]):
            drops += 1
            start = j2
    ok = ok and drops <= 1
    if ok:
        order = (start + np.arange(m)) % m
        e, best = 0, -np.inf
        for w in range(n):
            q = N[order[0], 0] * V[w, 0] + N[order[0], 1] * V[w, 1]
            if q > best:
                best, e = q, w
        for jj in range(m):
            j = order[jj]
            n0, n1, cj = N[j, 0], N[j, 1], c[j]
            cur = n0 * V[e, 0] + n1 * V[e, 1]
            for _ in range(n):
                f = (e + 1) % n
                q = n0 * V[f, 0] + n1 * V[f, 1]
                if q >= cur:
                    e, cur = f, q
                else:
                    break
            u = (e - 1) % n
            if max(cur, n0 * V[u, 0] + n1 * V[u, 1]) - cj > tol:
                ok = False
                break
            if cur - cj >= -tol:
                for step in (1, n - 1):
                    w = e
                    for _ in range(n):
                        if abs(n0 * V[w, 0] + n1 * V[w, 1] - cj) > tol:
                            break
                        on[w] = True
                        w = (w + step) % n
    if ok:
        for i in range(n):
            if not on[i]:
                near = np.inf
                for j in range(m):
                    near = min(near, abs(N[j, 0] * V[i, 0] + N[j, 1] * V[i, 1] - c[j]))
                if near > tol:
                    ok = False
                    break
    return ok


_FAULTS = {
    1: "{what} must be finite (entry {i}: {v:.3g})",
    10: "anchors must be finite (anchor {i})",
    2: "normals must be unit vectors (normal {i} has squared length {v:.17g})",
    3: "rays must be unit vectors (ray {i} has squared length {v:.17g})",
    4: "every ray must be a recession direction (ray {i} leaves a half-plane at rate {v:.3g})",
    5: "vertex {i} lies outside the half-planes by {v:.3g} m",
    6: "vertex {i} is not on the boundary (its nearest line is {v:.3g} m away)",
    7: "{field} {i} and the next one coincide",
    8: "{field} must be counter-clockwise around a convex polygon: the turn at vertex {i} is {v:.3g} rad",
    9: "{field} must turn once around a convex polygon with interior (total turn {v:.3g} rad; a "
       "collinear list turns back, a star turns twice)",
}


# the two checks compiled (numba is imported by a kernel's first call, stance2d.jit, so a
# process that builds only small polygons, which run the Python functions, never imports it)
_numbers_kernel = jit.kernel()(_numbers)
_fits_kernel = jit.kernel()(_ring_fits)


def _kernel_array(a: np.ndarray) -> np.ndarray:
    """``a`` (a float array) C-contiguous and read-only: the one array type the kernels are
    compiled for (a strided view, or a writable array, would compile them again)."""
    if not a.flags.c_contiguous:
        a = np.ascontiguousarray(a)
    if a.flags.writeable:
        a = a.view()
        a.flags.writeable = False
    return a


def _check_numbers(N, c, V, R, ring: bool, field: str = "vertices", A=_EMPTY2) -> None:
    # a small polygon in a process that has not loaded numba (2D robust regions, or before any
    # 3D section) is checked by the same code interpreted, in tens of microseconds, rather than
    # paying numba's import
    small = len(V) * max(len(N), 1) + len(A) <= 64 and not jit.loaded()
    N, c, V, R, A = (_kernel_array(x) for x in (N, c, V, R, A))
    pairs = len(V) * len(N) <= CHECK_PAIRS
    if pairs and ring and len(R) == 0 and len(V) >= 3 and len(V) * len(N) > FIT_PAIRS:
        pairs = not (_ring_fits if small else _fits_kernel)(N, c, V)
    code, i, v = (_numbers if small else _numbers_kernel)(N, c, V, R, A, ring, pairs)
    if code:
        what = "vertices" if code == 1 and i < len(V) and not np.isfinite(V).all() else "normals and offsets"
        raise StanceError(f"ConvexPolygon: {_FAULTS[code].format(i=i, v=v, what=what, field=field)}")


def _check_ring(V: np.ndarray, field: str) -> None:
    """``V`` ``(n >= 2, 2)`` is a counter-clockwise convex ring (two distinct points for n = 2):
    no repeated consecutive vertex, no clockwise turn (beyond ``CHECK_TOL`` rad), and the edge
    directions turn once around (a star turns twice; a collinear list turns back by pi)."""
    _check_numbers(_EMPTY2, _EMPTY1, V, _EMPTY2, True, field)


def check_polygon(normals: object, offsets: object, vertices: object, rays: object, is_empty: object,
                  anchors: object) -> tuple[np.ndarray, ...]:
    """The invariants of :class:`ConvexPolygon`'s fields, checked by one compiled pass: shapes,
    finite numbers, unit normals and rays, rays in the recession cone, every vertex inside the
    half-planes and on one of their lines (to ``CHECK_TOL`` of the set's size; this O(n m) part
    up to ``CHECK_PAIRS`` vertex-line pairs), an empty set without points, a set without
    half-planes (the plane) without vertices, a bounded set with at least one vertex, listed
    counter-clockwise once around. Returns ``(normals, offsets, vertices, rays, anchors)``
    read-only; a violation raises :class:`StanceError` saying which."""
    N = _array(normals, "normals", (0, 2))
    c = _array(offsets, "offsets", (0,))
    V = _array(vertices, "vertices", (0, 2))
    R = _array(rays, "rays", (0, 2))
    A = _array(anchors, "anchors", (0, 2))
    if len(c) != len(N):
        raise StanceError(f"ConvexPolygon: {len(N)} normals but {len(c)} offsets")
    if not isinstance(is_empty, (bool, np.bool_)):
        raise StanceError(f"ConvexPolygon: is_empty must be a bool, got {is_empty!r}")
    if is_empty:
        if len(V) or len(R) or len(A):
            raise StanceError("ConvexPolygon: an empty set has no vertices, rays or anchors")
        return N, c, V, R, A
    if not len(N):
        if len(V):
            raise StanceError(f"ConvexPolygon: a set without half-planes is the whole plane, which has no "
                              f"vertices (got {V.tolist()})")
        if not len(R):
            raise StanceError("ConvexPolygon: a set without half-planes is the whole plane: give its rays")
    if not len(R) and not len(V):
        raise StanceError("ConvexPolygon: a bounded non-empty set needs at least one vertex")
    if not len(A):
        raise StanceError("ConvexPolygon: a non-empty set needs one or more anchors (boundary points)")
    _check_numbers(N, c, V, R, ring=not len(R), A=A)
    return N, c, V, R, A


def _distance_to_boundary(p: np.ndarray, V: np.ndarray) -> np.ndarray:
    """Distance from points ``p`` ``(n, 2)`` to the closed polygonal boundary through ``V``
    ``(m, 2)`` (a point or a segment for one or two rows), in chunks of points so that memory
    stays O(m) per point (a 3000-vertex polygon is a normal exact-cone bound)."""
    E = np.roll(V, -1, axis=0) - V
    if len(V) == 2:
        E, V = E[:1], V[:1]
    l2 = np.einsum("ij,ij->i", E, E)
    l2 = np.where(l2 > 0, l2, 1.0)
    out = np.empty(len(p))
    step = max(1, 2_000_000 // max(1, len(V)))
    for lo in range(0, len(p), step):
        d = p[lo:lo + step, None, :] - V[None]  # (n, m, 2)
        s = np.clip(np.einsum("nmj,mj->nm", d, E) / l2, 0.0, 1.0)
        r = d - s[..., None] * E[None]
        out[lo:lo + step] = np.sqrt(np.einsum("nmj,nmj->nm", r, r).min(axis=1))
    return out


def _same_cone(r1: np.ndarray, r2: np.ndarray, tol: float = 1e-9) -> bool:
    """Whether two finite sets of rays generate the same 2D cone (compared by angular extent)."""
    def describe(r: np.ndarray):
        ang = np.sort(np.mod(np.arctan2(r[:, 1], r[:, 0]), 2 * np.pi))
        gaps = np.diff(np.append(ang, ang[0] + 2 * np.pi))
        g = np.argmax(gaps)
        if gaps[g] < np.pi - tol:
            return ("plane",)
        if len(gaps) > 1 and np.sort(gaps)[-2] >= np.pi - 1e-7:
            # two opposite rays: a line, whose two half-turn gaps tie to rounding
            return ("line", float(np.mod(ang[0], np.pi)))
        start = ang[(g + 1) % len(ang)]
        width = 2 * np.pi - gaps[g]
        return ("cone", start, width)

    a, b = describe(r1), describe(r2)
    if a[0] != b[0]:
        return False
    if a[0] == "plane":
        return True
    if a[0] == "line":
        return abs(np.mod(a[1] - b[1] + np.pi / 2, np.pi) - np.pi / 2) <= 1e-7
    ds = abs(np.mod(a[1] - b[1] + np.pi, 2 * np.pi) - np.pi)
    return ds <= 1e-7 and abs(a[2] - b[2]) <= 1e-7
