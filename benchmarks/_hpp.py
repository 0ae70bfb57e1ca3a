"""hpp-centroidal-dynamics for the benchmarks: loading it, its cone generators, its (H, h) as a polygon.

hpp's shared library (and cddlib's, qpOASES') is found only when ``LD_LIBRARY_PATH`` holds
``<site-packages>/cmeel.prefix/lib`` before Python starts, so a script that imports
``hpp_centroidal_dynamics`` first calls :func:`_reexec_with_cmeel_libdir` with its own path; it
re-executes that script (``os.execve``) with the folder added, once. This module is imported
before that happens, so at import time it needs only the standard library and numpy
(``stance2d`` is imported by :func:`hpp_polygon` when it first runs).

:func:`hpp_generators` builds hpp's own linearised friction cones, to hand the same cones to
stancelab (``Stance.from_arrays(..., generators=...)``); :func:`hpp_polygon` turns hpp's
``getPolytopeInequalities()`` into the CoM polygon it describes.
"""

from __future__ import annotations

import os
import sys
import sysconfig
from pathlib import Path

import numpy as np

MASS = 1.0  # kg for hpp (the region does not depend on it)
GRAVITY = 9.81  # hpp hard-codes (0, 0, -9.81)
FAR_M = 1e6  # hpp_polygon: a half-plane that holds within this distance of the origin is dropped


def _cmeel_libdir() -> Path | None:
    for key in ("purelib", "platlib"):
        d = Path(sysconfig.get_paths()[key]) / "cmeel.prefix" / "lib"
        if d.is_dir():
            return d
    return None


def _reexec_with_cmeel_libdir(script: str | os.PathLike) -> None:
    """Re-run ``script`` (the calling script's ``__file__``) with hpp's library folder on
    LD_LIBRARY_PATH (read only at start-up), keeping its command-line arguments. Does nothing
    when there is no such folder, when it is already there, or after one re-execution."""
    libdir = _cmeel_libdir()
    if libdir is None or os.environ.get("STANCELAB_BENCH_REEXEC") == "1":
        return
    current = [p for p in os.environ.get("LD_LIBRARY_PATH", "").split(os.pathsep) if p]
    if str(libdir) in current:
        return
    env = dict(os.environ, LD_LIBRARY_PATH=os.pathsep.join([str(libdir), *current]),
               STANCELAB_BENCH_REEXEC="1")
    sys.stdout.flush()
    sys.stderr.flush()
    os.execve(sys.executable, [sys.executable, str(Path(script).resolve()), *sys.argv[1:]], env)


def import_hpp():
    """``(hpp_centroidal_dynamics, None)``, or ``(None, reason)`` when it cannot be imported
    (missing, or ``LD_LIBRARY_PATH`` not set: see :func:`_reexec_with_cmeel_libdir`)."""
    try:
        import hpp_centroidal_dynamics as hcd
    except ImportError as exc:
        return None, f"{type(exc).__name__}: {exc}"
    return hcd, None


def hpp_generators(normals: np.ndarray, mu: float, edges: int) -> list[np.ndarray]:
    """hpp-centroidal-dynamics' cone generators (src/centroidal_dynamics.cpp, computeGenerators):
    ``t1 = n x e_y`` (``n x e_x`` if ``|t1| < 1e-5``), ``t2 = n x t1``, both normalised,
    ``g_j = normalize(n + mu sin(th_j) t1 + mu cos(th_j) t2)``, ``th_j = pi/4 + 2 pi j / N``."""
    out = []
    theta = np.pi / 4 + 2 * np.pi * np.arange(edges) / edges
    for n in np.asarray(normals, dtype=float):
        t1 = np.cross(n, [0.0, 1.0, 0.0])
        if np.linalg.norm(t1) < 1e-5:
            t1 = np.cross(n, [1.0, 0.0, 0.0])
        t2 = np.cross(n, t1)
        t1, t2 = t1 / np.linalg.norm(t1), t2 / np.linalg.norm(t2)
        g = n + mu * np.sin(theta)[:, None] * t1 + mu * np.cos(theta)[:, None] * t2
        out.append(g / np.linalg.norm(g, axis=1, keepdims=True))
    return out


def hpp_polygon(H: np.ndarray, h: np.ndarray, mass: float = MASS):
    """hpp's (H, h) as a CoM polygon (a ``stance2d.ConvexPolygon``): c is in equilibrium iff
    H (D c + d) <= h with ``d = (m g_vec, 0)``, ``D = [0 ; [-m g_vec]x]``, ``g_vec = (0, 0, -9.81)``,
    so ``A2 = H D[:, :2]``, ``b2 = h - H d``; ``mass`` is the one the ``Equilibrium`` was built
    with. Rows are first normalised; rows whose ``A2`` part is zero to rounding only constrain
    the force (they hold, ``b2 >= 0``, or the set is empty). So do rows whose half-plane holds
    everywhere within ``FAR_M`` of the origin (``b2 > FAR_M |A2|``: a moment part at rounding
    level, e.g. 1e-11 relative, next to a positive force part): they cannot cut a region metres
    wide, and kept they would set ``ConvexPolygon.from_halfplanes``' tolerance, which is relative
    to the largest offset (1e11 m offsets make it 0.1 m and collapse the polygon)."""
    from stance2d import ConvexPolygon

    g = np.array([0.0, 0.0, -GRAVITY])
    mg = -mass * g  # (0, 0, m g)
    cross = np.array([[0, -mg[2], mg[1]], [mg[2], 0, -mg[0]], [-mg[1], mg[0], 0]])
    D = np.zeros((6, 3))
    D[3:, :] = cross
    d = np.concatenate([mass * g, np.zeros(3)])
    H = np.asarray(H, dtype=float)
    h = np.asarray(h, dtype=float)
    nrm = np.linalg.norm(H, axis=1)
    keep = nrm > 0
    H, h, nrm = H[keep], h[keep], nrm[keep]
    H, h = H / nrm[:, None], h / nrm
    A2 = H @ D[:, :2]
    b2 = h - H @ d
    a = np.linalg.norm(A2, axis=1)
    flat = a <= 1e-12 * max(1.0, float(a.max(initial=0.0)))
    if np.any(b2[flat] < -1e-9 * mass * GRAVITY):
        return ConvexPolygon.empty()
    flat |= b2 > FAR_M * a
    return ConvexPolygon.from_halfplanes(A2[~flat], b2[~flat])

