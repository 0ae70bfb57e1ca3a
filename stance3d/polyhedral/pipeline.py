"""Shadow sections from the stances' arrays to the certified polygons in one compiled call.

:func:`shadow_sections` is the fast path of :func:`stance3d.polyhedral.section.polyhedral_section`
(``method="shadow"``) and of :func:`~stance3d.polyhedral.section.polyhedral_sections`: for each
stance of a group (the same number of contacts, of generators per contact and of force-limit
rows) one compiled loop (:func:`_sections`) builds the unit generators (polyhedral cones, or the
explicit ones normalised), the rows of :mod:`stance3d.problem`, the lifted rows of
:mod:`stance3d.limits`, runs the shadow-vertex simplex with its certificate
(:func:`stance3d.polyhedral.simplex.solve_batch` and ``certify_batch``, the very kernels of
:func:`stance3d.polyhedral.shadow.shadow`, on the batch of one) and finds the polygon's corners
and edge lines (:func:`stance3d.polyhedral.section._boundaries`). Each step is the arithmetic of the path it
replaces, in the same order, so the results are the same bits; what is saved is Python: no
:class:`~stance3d.problem.Projection`, :class:`~stance3d.polyhedral.shadow.Shadow` or history
arrays per stance, and one call instead of five or six.

Only the common case is taken: a bounded section, certified, of a stance of ordinary size
(:func:`stance2d.units.length_unit`) whose limits block nothing by themselves. Every other
stance (extraordinary size, an empty, unbounded or failed section, a limit that empties the
region alone, contacts with unequal generator counts) is returned as ``None`` for the caller's
general path, which then does exactly what it did before. Each polygon is still built by
:class:`stance2d.ConvexPolygon`'s checked constructor, and each basis still certified by the
kernel, as on the general path.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from types import MappingProxyType

import numpy as np

from stance2d import ConvexPolygon
from stance2d.jit import kernel

from ..contact import Stance
from ..limits import ZERO_ROW, ForceLimits
from ..problem import _ZERO_TORQUE, Wrench3, _frame_of, _polyhedral, _rows
from . import section as _section
from .shadow import CERT_TOL
from .simplex import _absmax, certify_batch, solve_batch

_NONE3 = np.zeros((0, 0, 3))  # no explicit generators / no normals (a fixed type: one signature)
_NONE2 = np.zeros((0, 0))
_ZERO3 = np.zeros(3)  # the torque over the force's norm of a wrench without torque (never written)


@kernel()
def _sections(pos, nor, mu, gens, edges, scale, phase, force, tau, G, h, fnorm):
    """The bounded shadow sections of ``S`` stances of ``k`` contacts: positions ``pos``
    ``(S, k, 3)``; polyhedral cones of ``edges`` edges (``scale``, ``phase`` of
    :func:`stance3d.contact.cone_parameters`) of ``nor`` ``(S, k, 3)`` and ``mu`` ``(S, k)``, or,
    when ``gens`` ``(S, m, 3)`` has columns, those explicit generators (``m / k`` per contact, in
    contact order); the external force ``force`` ``(3,)`` and ``tau`` its torque over its norm
    ``fnorm``; limits ``G`` ``(S, r, 3k)``, ``h`` ``(S, r)`` (``r = 0``: none).

    Returns ``ints`` ``(S, 4)`` = (0 for a certified bounded section, else 1: the caller's general
    path; pivots; limit rows kept; where its rows end) and one float array (few arrays to box:
    each costs a third of a microsecond) holding the ``frame`` ``(3, 3)``, the certificates
    ``(S,)`` and the corners ``V`` ``(T, 2)``, edge normals ``N`` ``(T, 2)`` and offsets ``(T,)``
    of all sections stacked (section ``s``'s rows end at ``ints[s, 3]``), in that order."""
    S, k = pos.shape[0], pos.shape[1]
    explicit = gens.shape[1] > 0
    m = gens.shape[1] if explicit else k * edges
    per = m // k
    r = G.shape[1]
    frame = _frame_of(force)
    # (np.empty of five kinds only, and no builtin max, np.isfinite or np.sqrt on scalars: each
    # distinct array constructor and generic builtin is typed and lowered anew, a fresh first
    # call's cost; Python's max(a, b) is written out as "b if b > a else a", the same value)
    ints = np.empty((S, 4), dtype=np.int64)
    cert = np.empty(S)
    # every stance's rows fit: a polygon has at most one corner per certified basis
    W = np.empty((S * (8 * (m + r) + 16), 5))
    g = np.empty((m, 3))
    points = np.empty((m, 3))
    Gl = np.empty((r, m))
    kept = np.empty(r, dtype=np.int64)
    # the kernels' batch arrays for a batch of one (called directly: numba links a callee's code
    # into every caller, so a wrapper between would compile the simplex once more)
    fb = bb = np.empty((1, 0, 0), dtype=np.int64)
    fa = ba = np.empty((1, 0))
    fv = bv = np.empty((1, 0, 2))
    fk = bk = np.empty((1, 0), dtype=np.bool_)
    info = np.empty((1, 5), dtype=np.int64)  # (both reset before each solve)
    ends = np.empty((1, 7))
    starts = np.zeros(2, dtype=np.int64)
    sizes = np.empty(r)
    at_ = 0
    for s in range(S):
        ints[s, 0], ints[s, 1], ints[s, 2], ints[s, 3] = 1, 0, 0, at_
        cert[s] = 0.0
        # the size test of stance2d.units.length_unit and is_ordinary, on the same numbers
        extent = 0.0
        for i in range(k):
            for q in range(3):
                d = abs(pos[s, i, q] - pos[s, 0, q])
                extent = d if d > extent else extent
        far = 0.0
        for q in range(3):
            d = abs(pos[s, 0, q])
            far = d if d > far else far
        if not ((extent == 0.0 or 1.0 / 16.0 <= extent <= 16.0) and far <= 16.0):
            continue
        # unit generators as stance3d.problem.unit_generators (np.linalg.norm's sum order)
        if explicit:
            for j in range(m):
                x0, x1, x2 = gens[s, j, 0], gens[s, j, 1], gens[s, j, 2]
                nrm = math.sqrt((x0 * x0 + x1 * x1) + x2 * x2)
                g[j, 0], g[j, 1], g[j, 2] = x0 / nrm, x1 / nrm, x2 / nrm
        else:
            gp = _polyhedral(nor[s], mu[s], edges, scale, phase)
            # (entry by entry: an array assignment compiles numba's shape-mismatch message,
            # seconds of a fresh first call)
            for j in range(m):
                g[j, 0], g[j, 1], g[j, 2] = gp[j, 0], gp[j, 1], gp[j, 2]
        for j in range(m):
            for q in range(3):
                points[j, q] = pos[s, j // per, q]
        A, b, L, o = _rows(points, g, frame, tau)
        # the limit rows in weights (stance3d.limits.lift_rows, its sum order) and the kept ones
        # (lift_rows' keep; lifted_arrays: each divided by its largest entry, a slack column each)
        nk = 0
        blocked = False
        for q in range(r):
            ref = 0.0
            for c in range(3 * k):
                d = abs(G[s, q, c])
                ref = d if d > ref else ref
            size = 0.0
            top = 0.0
            for j in range(m):
                c = 3 * (j // per)
                v = (G[s, q, c] * g[j, 0] + G[s, q, c + 2] * g[j, 2]) + G[s, q, c + 1] * g[j, 1]
                Gl[q, j] = v
                d = abs(v)
                size = d if d > size else size
                top = v if v > top else top
            sizes[q] = size
            zero = size <= ZERO_ROW * (1e-300 if 1e-300 > ref else ref)
            hq = h[s, q] / fnorm
            if zero and hq < 0:
                blocked = True  # the general path names the limit
            elif not zero and math.isfinite(hq) and not (top <= 0.0 and hq > 0.0):
                kept[nk] = q  # (a row without positive weights under a positive bound: never tight)
                nk += 1
        if blocked:
            continue
        rows, mm = 4 + nk, m + nk
        QA = np.empty((rows, mm))
        Qb = np.empty(rows)
        QL = np.empty((2, mm))
        for i in range(rows):
            for j in range(mm):
                QA[i, j] = 0.0
        for j in range(mm):
            QL[0, j] = 0.0
            QL[1, j] = 0.0
        for i in range(4):
            Qb[i] = b[i]
            for j in range(m):
                QA[i, j] = A[i, j]
        for j in range(m):
            QL[0, j] = L[0, j]
            QL[1, j] = L[1, j]
        for e in range(nk):
            q = kept[e]
            for j in range(m):
                QA[4 + e, j] = Gl[q, j] / sizes[q]
            QA[4 + e, m + e] = 1.0
            Qb[4 + e] = (h[s, q] / fnorm) / sizes[q]
        # the histories of shadow(), of its shapes, allocated once for the stances that share
        # them (every one in a group without limits) and not zeroed: the kernel writes each
        # entry before it reads it (a quadruped's lifted problem: 150 kB a stance otherwise)
        cap = 8 * mm + 16
        if fb.shape[1] != cap or fb.shape[2] != rows:
            fb = np.empty((1, cap, rows), dtype=np.int64)
            fa, fv = np.empty((1, cap)), np.empty((1, cap, 2))
            fk = np.empty((1, cap), dtype=np.bool_)
            # the backward sweep (an unbounded section, left to the general path) needs no room:
            # with one entry it stops at its first pivot, and the section goes there either way
            bb = np.empty((1, 1, rows), dtype=np.int64)
            ba, bv = np.empty((1, 1)), np.empty((1, 1, 2))
            bk = np.empty((1, 1), dtype=np.bool_)
        for q in range(5):
            info[0, q] = 0
        for q in range(7):
            ends[0, q] = 0.0
        QA1, Qb1, QL1 = QA.reshape((1, rows, mm)), Qb.reshape((1, rows)), QL.reshape((1, 2, mm))
        solve_batch(QA1, Qb1, QL1, fb, fa, bb, ba, fv, bv, fk, bk, info, ends)
        certify_batch(QA1, Qb1, QL1, fb, fa, bb, ba, fv, bv, fk, bk, info, ends)
        # shadow()'s acceptance: bounded, and every basis certified to CERT_TOL of the scale
        big = _absmax(QL, _absmax(QA, 1.0))
        worst = ends[0, 6] if math.isfinite(ends[0, 6]) else math.inf
        if info[0, 0] != 0 or not worst <= CERT_TOL * big:
            continue
        starts[1] = info[0, 2]
        Vo, No, oo, at, lost, size = _section._boundaries(fv[0], starts, o.reshape((1, 2)))
        n = at[1]
        if lost[0] > 1e-9 * size[0]:
            continue  # the general path raises
        # (the corners and lines moved to the world last by _boundaries, as on the general path)
        for q in range(n):
            W[at_ + q, 0] = Vo[q, 0]
            W[at_ + q, 1] = Vo[q, 1]
            if n >= 3:
                W[at_ + q, 2] = No[q, 0]
                W[at_ + q, 3] = No[q, 1]
                W[at_ + q, 4] = oo[q]
        at_ += n
        ints[s, 3] = at_
        ints[s, 0] = 0
        ints[s, 1] = info[0, 3]
        ints[s, 2] = nk
        cert[s] = worst
    T = at_
    out = np.empty(9 + S + 5 * T)
    for i in range(3):
        for q in range(3):
            out[3 * i + q] = frame[i, q]
    for e in range(S):
        out[9 + e] = cert[e]
    base = 9 + S
    for q in range(T):
        out[base + 2 * q] = W[q, 0]
        out[base + 2 * q + 1] = W[q, 1]
        out[base + 2 * T + 2 * q] = W[q, 2]
        out[base + 2 * T + 2 * q + 1] = W[q, 3]
        out[base + 4 * T + q] = W[q, 4]
    return ints, out


def _group(stances: Sequence[Stance], limits: Sequence[ForceLimits | None]) -> tuple:
    """The kernel's inputs for stances of one group (see :func:`group_key`): fresh writable
    C-contiguous float64 arrays, so that one compiled signature serves every call (a single
    stance's are copies given a leading axis, cheaper than stacking a list of one)."""
    s0 = stances[0]
    one = len(stances) == 1
    pos = s0.positions.copy()[None] if one else np.array([s.positions for s in stances])
    if s0.explicit[0] is None:
        if one:
            nor, mu = s0.normals.copy()[None], s0.mu.copy()[None]
        else:
            nor, mu = np.array([s.normals for s in stances]), np.array([s.mu for s in stances])
        gens = _NONE3
    else:
        nor, mu = _NONE3, _NONE2
        # (the (k, m, 3) array Stance.from_arrays keeps, when there is one: one copy, not k)
        stacked = [s.__dict__.get("_stacked_generators", s.explicit) for s in stances]
        gens = (np.array(stacked[0]) if one else np.array(stacked)).reshape(len(stances), -1, 3)
    lim0 = limits[0]
    if lim0 is None:
        G, h = _NONE3, _NONE2
    elif one:
        G, h = lim0.G.copy()[None], lim0.h.copy()[None]
    else:
        G = np.array([lim.G for lim in limits])  # type: ignore[union-attr]
        h = np.array([lim.h for lim in limits])  # type: ignore[union-attr]
    return pos, nor, mu, gens, G, h


def _wrench(w: Wrench3, limited: bool) -> tuple[np.ndarray, np.ndarray, float]:
    """The kernel's force (a writable copy), torque over the force's norm (as
    :func:`stance3d.problem.projection`) and, for the limits (``limited``; else 1, unused), the
    norm as the general path's lifting takes it: the same bits. Cached on the (immutable)
    wrench, as a stance caches its cones."""
    hit = w.__dict__.get("_kernel_inputs")
    if hit is None:
        f = w.force
        # np.linalg.norm's own arithmetic for a float vector (ravel, dot, sqrt), the same bits
        # without its ~2 us of wrapper; no torque (the default) divides to zeros, _ZERO3's bits
        tau = _ZERO3 if w.torque is _ZERO_TORQUE else w.torque / math.hypot(*f.tolist())
        hit = w.__dict__["_kernel_inputs"] = (np.array(f), tau, math.sqrt(f.dot(f)))
    return hit if limited else (hit[0], hit[1], 1.0)


def group_key(stance: Stance, limits: ForceLimits | None) -> tuple | None:
    """Stances the kernel solves together: the same number of contacts, all polyhedral cones or
    all explicit with the same generator count, and the same number of limit rows; ``None`` for
    a stance it does not take (explicit generators on some contacts only, or of unequal counts)."""
    stacked = stance.__dict__.get("_stacked_generators")
    if stacked is not None:  # (Stance.from_arrays: every contact explicit, equal counts)
        return len(stacked), stacked.shape[1], -1 if limits is None else len(limits.h)
    ex = stance.explicit
    if ex[0] is None:
        if any(e is not None for e in ex):
            return None
        cones: object = "polyhedral"
    else:
        c = len(ex[0])
        if any(e is None or len(e) != c for e in ex):
            return None
        cones = c
    return len(ex), cones, -1 if limits is None else len(limits.h)


def shadow_sections(stances: Sequence[Stance], w: Wrench3, edges: int, cone: str, scale: float,
                    phase: float, limits: Sequence[ForceLimits | None]) -> list:
    """The shadow sections of ``stances`` that :func:`_sections` takes (module docstring), each a
    :class:`~stance3d.polyhedral.section.CrossSection` equal to the general path's, ``None`` for
    the others. All stances share one group key (:func:`group_key`, not ``None``); ``limits``
    has one entry per stance, checked against it; ``scale``, ``phase`` are ``cone``'s."""
    pos, nor, mu, gens, G, h = _group(stances, limits)
    limited = limits[0] is not None
    force, tau, fnorm = _wrench(w, limited)
    ints, flat = _sections(pos, nor, mu, gens, edges, scale, phase, force, tau, G, h, fnorm)
    flat.setflags(write=False)  # fresh: its views become the results' own arrays, not copied
    S = len(stances)
    rows = ints.tolist()
    T = rows[-1][3]  # (every stance's row end, the last one's the total)
    frame = flat[:9].reshape(3, 3)
    base = 9 + S
    V = flat[base:base + 2 * T].reshape(T, 2)
    N = flat[base + 2 * T:base + 4 * T].reshape(T, 2)
    off = flat[base + 4 * T:]
    if S == 1:  # a single section (the common call): its rows are all of them, no slicing
        code, pivots, kept, _ = rows[0]
        if code:
            return [None]
        poly = ConvexPolygon.from_ring(N, off, V) if T >= 3 else ConvexPolygon.from_vertices(V)
        stats = {"force_limits": kept, "pivots": pivots} if limited else {"pivots": pivots}
        return [_cross_section(poly, frame, edges, cone, flat[9].item(), stats)]
    cert = flat[9:base].tolist()
    out: list = []
    a = 0  # stance s's rows are a:b (none when the kernel did not take it)
    for s, (code, pivots, kept, b) in enumerate(rows):
        if code:
            out.append(None)
            a = b
            continue
        if b - a < 3:
            poly = ConvexPolygon.from_vertices(V[a:b])
        else:
            poly = ConvexPolygon.from_ring(N[a:b], off[a:b], V[a:b])  # checked
        a = b
        stats = {"force_limits": kept, "pivots": pivots} if limited else {"pivots": pivots}
        out.append(_cross_section(poly, frame, edges, cone, cert[s], stats))
    return out


def _cross_section(poly: ConvexPolygon, frame: np.ndarray, edges: int, cone: str, certificate: float,
                   stats: dict) -> _section.CrossSection:
    """``CrossSection(poly, frame, "shadow", edges, cone, certificate, stats)`` of values built
    here (a checked polygon, a read-only frame, a fresh dict), its fields set directly (one
    update of the frozen instance's ``__dict__``, where ``object.__setattr__`` would do it field
    by field): what its ``__post_init__`` would check and convert holds by construction, and its
    two microseconds are a tenth of a small section."""
    self = object.__new__(_section.CrossSection)
    self.__dict__.update(polygon=poly, frame=frame, method="shadow", edges=edges, cone=cone,
                         certificate=float(certificate), stats=MappingProxyType(stats))
    return self
