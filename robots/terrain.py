"""Terrains for the robots to stand on: trimesh meshes, and the surface point and normal under a foot.

A :class:`Terrain` is a triangle mesh (world frame, z up, SI units: metres) with the faces a foot can
stand on facing up (normal z > 0). :meth:`Terrain.surface` drops a vertical line through each query
point and returns where it meets those faces: the surface point, the face's unit normal and the face
index. The analytic terrains (:func:`flat`, :func:`slope`, :func:`stairs`, :func:`trough`) and the
seeded :func:`random` height field are square patches of side ``size`` centred on the origin, built
as closed solids (the surface, vertical walls below its rim and a flat bottom) whose top surface is
exact: a few big triangles, or one polygon per stair tread and one quad per riser. Angles are in
degrees wherever a user types them; internally everything is radians.

:func:`parse` reads the command-line strings (``"slope:20"``, ``"stairs:0.15:0.3"``,
``"mesh:ground.stl"``, ...); every terrain keeps the canonical ``spec`` it can be rebuilt from.
Bad input raises :class:`TerrainError` (a :class:`stance2d.errors.StanceError`, hence a
``ValueError``) with a one-line message that names the field.

The vertical-line query is plain vectorised numpy over the triangles' xy projections (barycentric
coordinates), so it needs none of trimesh's optional ray or proximity back ends.
"""

from __future__ import annotations

import math
import operator
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np
import trimesh

from stance2d.errors import StanceError

__all__ = [
    "KINDS",
    "MESH_SUFFIXES",
    "Surface",
    "Terrain",
    "TerrainError",
    "flat",
    "from_file",
    "from_mesh",
    "parse",
    "random",
    "slope",
    "stairs",
    "trough",
]

KINDS = ("flat", "slope", "stairs", "trough", "random", "mesh")
MESH_SUFFIXES = (".stl", ".obj", ".ply", ".glb", ".gltf", ".off")

_MAX_FACES = 1_000_000
# query points x faces per chunk: the chunk's (points, faces) boolean temporaries stay near 4 MB each
_CHUNK = 4_000_000
# a point exactly on a shared edge has a barycentric coordinate of 0 up to rounding on each side
_BARY_TOL = 1e-12
# |n_z| at or below this is a vertical face (a riser, a wall): its xy projection has no area to hit
_VERTICAL = 1e-9
# the closed solids' bottom lies this fraction of `size` below the lowest surface point
_DEPTH = 0.05
# a corner this close (relative to the patch's half-size) to a nosing or valley line is taken to lie on it
_SNAP = 1e-13
_FORMS_HELP = (
    "flat[:HEIGHT], slope:ANGLE[:AZIMUTH], stairs[:RISE:RUN[:AZIMUTH]], trough[:ANGLE[:AZIMUTH]], "
    "random[:SEED[:AMPLITUDE]], mesh:PATH, or a mesh file (" + " ".join(MESH_SUFFIXES) + ")"
)


_Arrays = tuple[np.ndarray, np.ndarray]  # a mesh's vertices (v, 3) and faces (f, 3)


class TerrainError(StanceError):
    """A terrain spec, parameter, mesh or query point that makes no sense."""


def _frozen(a: np.ndarray, dtype: type = float) -> np.ndarray:
    a = np.array(a, dtype=dtype)  # a copy, C-ordered; 0-d stays 0-d
    a.setflags(write=False)
    return a


def _num(x: float) -> str:
    """Shortest text that reads back as the same float; integers without ``.0``; no ``-0``."""
    text = repr(float(x) + 0.0)
    return text[:-2] if text.endswith(".0") else text


def _point_text(p: np.ndarray) -> str:
    return "(" + ", ".join(_num(c) for c in p) + ")"


# ------------------------------------------------------------------ parameters


@dataclass(frozen=True)
class _Param:
    """One builder parameter: how to read it and the range it must lie in."""

    name: str
    unit: str  # "m", "degrees", or "" for an integer
    low: float | None = None
    low_open: bool = False
    high: float | None = None  # the upper bound is always open

    def read(self, value: object, where: str) -> float | int:
        if self.unit == "":
            return self._read_int(value, where)
        words = "metres" if self.unit == "m" else self.unit
        try:
            if isinstance(value, bool):
                raise TypeError
            x = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError) as exc:
            raise TerrainError(f"{where}: {self.name} must be a number of {words}, got {value!r}") from exc
        if not math.isfinite(x):
            raise TerrainError(f"{where}: {self.name} must be finite, got {x}")
        below = self.low is not None and (x <= self.low if self.low_open else x < self.low)
        above = self.high is not None and x >= self.high
        if below or above:
            raise TerrainError(f"{where}: {self.name} must be {self._range()}, got {_num(x)}")
        return x + 0.0

    def _read_int(self, value: object, where: str) -> int:
        try:
            if isinstance(value, bool):
                raise TypeError
            k = int(value) if isinstance(value, str) else operator.index(value)  # type: ignore[arg-type]
        except (TypeError, ValueError) as exc:
            raise TerrainError(f"{where}: {self.name} must be a non-negative integer, got {value!r}") from exc
        if k < 0:
            raise TerrainError(f"{where}: {self.name} must be a non-negative integer, got {k}")
        return k

    def _range(self) -> str:
        unit = " degrees" if self.unit == "degrees" else " m"
        if self.high is not None:
            return f"in [{_num(self.low)}, {_num(self.high)}){unit}"
        return f"{'>' if self.low_open else '>='} {_num(self.low)}{unit}"


_PARAMS = MappingProxyType({
    p.name: p
    for p in (
        _Param("height", "m"),
        _Param("angle", "degrees", 0.0, False, 90.0),
        _Param("azimuth", "degrees"),
        _Param("rise", "m", 0.0),
        _Param("run", "m", 0.0, True),
        _Param("size", "m", 0.0, True),
        _Param("seed", ""),
        _Param("amplitude", "m", 0.0),
        _Param("wavelength", "m", 0.0, True),
        _Param("resolution", "m", 0.0, True),
    )
})
# each kind's parameters with their defaults (None: required), in signature order
_SIGNATURES: Mapping[str, tuple[tuple[str, float | int | None], ...]] = MappingProxyType({
    "flat": (("height", 0.0), ("size", 4.0)),
    "slope": (("angle", None), ("azimuth", 0.0), ("size", 4.0)),
    "stairs": (("rise", 0.15), ("run", 0.30), ("azimuth", 0.0), ("size", 4.0)),
    "trough": (("angle", 30.0), ("azimuth", 0.0), ("size", 4.0)),
    "random": (("seed", 0), ("amplitude", 0.05), ("wavelength", 0.5), ("size", 4.0), ("resolution", 0.05)),
})
# the numbers of positional fields parse accepts after "KIND:"; the canonical spec writes the most
_FORMS = MappingProxyType(
    {"flat": (0, 1), "slope": (1, 2), "stairs": (0, 2, 3), "trough": (0, 1, 2), "random": (0, 1, 2)}
)
_FORM_TEXT = MappingProxyType({
    "flat": "flat or flat:HEIGHT",
    "slope": "slope:ANGLE or slope:ANGLE:AZIMUTH",
    "stairs": "stairs, stairs:RISE:RUN or stairs:RISE:RUN:AZIMUTH",
    "trough": "trough, trough:ANGLE or trough:ANGLE:AZIMUTH",
    "random": "random, random:SEED or random:SEED:AMPLITUDE",
})


def _canonical(kind: str, values: dict[str, float | int]) -> str:
    """``KIND:POSITIONAL...`` (the longest form), then ``:name=value`` for other non-default parameters."""
    names = [name for name, _ in _SIGNATURES[kind]]
    n_pos = max(_FORMS[kind])
    fields = [str(values[name]) if name == "seed" else _num(values[name]) for name in names[:n_pos]]
    fields += [
        f"{name}={_num(values[name])}"
        for name, default in _SIGNATURES[kind][n_pos:]
        if values[name] != default
    ]
    return ":".join([kind, *fields])


def _build(kind: str, where: str, raw: dict[str, object]) -> Terrain:
    values = {name: _PARAMS[name].read(raw[name], where) for name, _ in _SIGNATURES[kind]}
    vertices, faces = _MAKERS[kind](where=where, **values)
    if not np.all(np.isfinite(vertices)):
        raise TerrainError(f"{where}: the parameters give non-finite heights")
    mesh = trimesh.Trimesh(vertices, _widest_at(vertices, faces, 1), process=False)
    return Terrain(mesh, kind, _canonical(kind, values))


# ------------------------------------------------------------------ mesh construction


def _cos_sin(degrees: float) -> tuple[float, float]:
    """cos and sin of ``degrees``, exact at multiples of 90 so that axis-aligned edges stay axis-aligned."""
    quarter, rest = divmod(degrees, 90.0)
    if rest == 0.0:
        return ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))[int(quarter) % 4]
    rad = math.radians(degrees)
    return math.cos(rad), math.sin(rad)


def _widest_at(vertices: np.ndarray, faces: np.ndarray, at: int) -> np.ndarray:
    """``faces`` (f, 3), each row turned cyclically (same winding) to put its widest angle at position ``at``.

    A normal from the two edges meeting at the widest angle (the two shortest) is accurate even for a
    sliver (a stair nosing or the trough's valley just missing a corner), where the two long, nearly
    parallel edges would cancel to a tilted normal. trimesh's ``(v1 - v0) x (v2 - v1)`` uses the edges
    at vertex 1, so meshes are stored with ``at=1``.
    """
    tri = vertices[faces]
    opposite = np.linalg.norm(tri[:, [1, 2, 0]] - tri[:, [2, 0, 1]], axis=2)
    turn = (np.argmax(opposite, axis=1)[:, None] - at + np.arange(3)) % 3
    return np.take_along_axis(faces, turn, axis=1)


def _orient(vertices: np.ndarray, faces: np.ndarray, want: np.ndarray) -> np.ndarray:
    """``faces`` (f, 3) rewound where their normal points away from ``want`` ((f, 3) or (3,))."""
    out = _widest_at(vertices, faces, 0)
    tri = vertices[out]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    flip = np.einsum("ij,ij->i", normal, np.broadcast_to(want, normal.shape)) < 0
    out[flip] = out[flip][:, [0, 2, 1]]
    return out


def _rim(half: float, w: np.ndarray, offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The boundary of the square ``[-half, half]^2``, counter-clockwise, cut by lines ``xy . w = offsets``.

    ``offsets`` (k,) increasing. Returns ``xy`` (p, 2): the corners and the lines' crossings with the sides;
    ``line`` (p,): the index of the line a point lies on, or -1; ``band`` (p,): for a point on no line, the
    number of lines below it (the band it lies in), else -1. A corner within ``_SNAP * half`` of a line is
    taken to lie on it, so no crossing lands a rounding error away from a corner (a degenerate triangle).
    """
    corners = half * np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    nxt = np.roll(corners, -1, axis=0)
    s = corners @ w
    tol = _SNAP * half
    near = np.abs(s[:, None] - offsets[None, :]) <= tol
    corner_line = np.where(near.any(axis=1), np.argmax(np.c_[near, np.zeros((4, 1), bool)], axis=1), -1)
    s_next = np.roll(s, -1)
    lo, hi = np.minimum(s, s_next), np.maximum(s, s_next)
    side, line = np.nonzero((offsets[None, :] > lo[:, None] + tol) & (offsets[None, :] < hi[:, None] - tol))
    t = (offsets[line] - s[side]) / (s_next[side] - s[side])
    # moving along one side changes one coordinate only: the side's own coordinate stays exactly +-half
    crossings = corners[side] + t[:, None] * (nxt[side] - corners[side])
    order = np.lexsort((np.r_[np.zeros(4), t], np.r_[np.arange(4), side]))
    xy = np.vstack([corners, crossings])[order]
    on = np.r_[corner_line, line][order]
    band = np.r_[np.searchsorted(offsets, s), np.full(len(line), -1)][order]
    band[on >= 0] = -1
    return xy + 0.0, on, band


def _cells(
    half: float,
    w: np.ndarray,
    offsets: np.ndarray,
    height: Callable[[np.ndarray, int, np.ndarray], np.ndarray],
    risers: np.ndarray | None = None,
) -> _Arrays:
    """The top surface of a terrain made of planar cells between parallel lines across the square.

    Band ``b`` (the strip between lines ``b - 1`` and ``b``, clipped to the square) is one convex polygon,
    fanned into triangles; its vertices' heights are ``height(xy (p, 2), b, on_line (p,) bool) -> (p,)``.
    With ``risers`` (a horizontal direction (3,)), each line between two non-empty bands also gets a
    vertical quad joining the two bands' heights, its normal towards ``risers``. Vertices shared by
    cells are merged when exactly equal. Returns ``vertices`` (v, 3) and faces (f, 3), normals up.
    """
    xy, on, band = _rim(half, w, offsets)
    online = on >= 0
    rows: list[np.ndarray] = []
    faces: list[np.ndarray] = []
    level: dict[int, float] = {}
    count = 0
    for b in range(len(offsets) + 1):
        member = np.flatnonzero(np.where(online, (on == b - 1) | (on == b), band == b))
        if len(member) < 3:  # the band only touches the square at a corner or along a side
            continue
        z = height(xy[member], b, online[member])
        level[b] = float(z[0])
        rows.append(np.column_stack([xy[member], z]))
        fan = np.arange(1, len(member) - 1)
        # the rim is counter-clockwise and a cell keeps its order: the fan's normals point up
        faces.append(count + np.column_stack([np.zeros_like(fan), fan, fan + 1]))
        count += len(member)
    if risers is not None:
        for k in range(len(offsets)):
            ends = np.flatnonzero(on == k)
            if len(ends) != 2 or k not in level or k + 1 not in level or level[k] == level[k + 1]:
                continue
            p = xy[ends]
            rows.append(np.column_stack([np.vstack([p, p[::-1]]), [level[k]] * 2 + [level[k + 1]] * 2]))
            faces.append(count + np.array([[0, 1, 2], [0, 2, 3]]))
            count += 4
    all_rows = np.vstack(rows) + 0.0
    vertices, index = np.unique(all_rows, axis=0, return_inverse=True)
    faces_merged = index.ravel()[np.vstack(faces)]
    if risers is not None:
        tri = vertices[faces_merged]
        vertical = np.abs(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])[:, 2]) == 0.0
        faces_merged[vertical] = _orient(vertices, faces_merged[vertical], risers)
    return vertices, faces_merged


def _solidify(vertices: np.ndarray, top: np.ndarray, depth: float) -> _Arrays:
    """Close a height-field surface over a square centred on the origin into a watertight solid.

    ``vertices`` (v, 3), ``top`` (f, 3) faces with upward normals (vertical risers allowed); the surface's
    rim must lie on the square's sides. Adds vertical walls from the rim down to a flat bottom ``depth``
    below the lowest vertex, and that bottom (a fan around the origin, so collinear rim points make no
    degenerate triangle). Where the rim has a cliff (a riser meeting a side) the wall below the higher
    edge includes the cliff's lower vertex, so every edge is shared by exactly two faces.
    Returns the vertices (v + p + 1, 3) and faces (f + walls + p, 3) of the solid.
    """
    xy, z = vertices[:, :2], vertices[:, 2]
    edges = top[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    _, inverse, counts = np.unique(np.sort(edges, axis=1), axis=0, return_inverse=True, return_counts=True)
    rim = edges[counts[inverse.ravel()] == 1]  # directed as in their face: counter-clockwise seen from above
    cliff = np.all(xy[rim[:, 0]] == xy[rim[:, 1]], axis=1)
    edge, cliffs = rim[~cliff], rim[cliff]
    rim_vertices = np.unique(rim)
    spots, spot_of = np.unique(xy[rim_vertices], axis=0, return_inverse=True)
    spot_of = spot_of.ravel()
    spot = np.full(len(vertices), -1)
    spot[rim_vertices] = spot_of
    n = len(spots)
    floor = z.min() - depth
    base = len(vertices) + np.arange(n)  # the bottom vertex under each rim spot
    centre = len(vertices) + n
    out = np.vstack([vertices, np.column_stack([spots, np.full(n, floor)]), [[0.0, 0.0, floor]]])
    leaving = np.empty(n, dtype=int)
    leaving[spot[edge[:, 0]]] = np.arange(len(edge))
    arriving = np.empty(n, dtype=int)
    arriving[spot[edge[:, 1]]] = np.arange(len(edge))
    by_spot = np.lexsort((z[rim_vertices], spot_of))
    first = np.r_[True, spot_of[by_spot][1:] != spot_of[by_spot][:-1]]
    lowest = rim_vertices[by_spot][first]
    up = z[cliffs[:, 0]] < z[cliffs[:, 1]]
    seg_lo = np.r_[base, np.where(up, cliffs[:, 0], cliffs[:, 1])]
    seg_hi = np.r_[lowest, np.where(up, cliffs[:, 1], cliffs[:, 0])]
    seg_spot = np.r_[np.arange(n), spot[seg_hi[n:]]]
    # the wall under rim edge A -> B is split by its diagonal (B bottom, A top): the lower triangle is a fan
    # from B's bottom over the vertical segments at A up to A's height, the upper one a fan from A's top
    # over the segments at B up to B's height
    a = leaving[seg_spot]
    use_a = z[seg_hi] <= z[edge[a, 0]]
    b = arriving[seg_spot]
    use_b = z[seg_hi] <= z[edge[b, 1]]
    walls = np.vstack([
        np.column_stack([base[spot[edge[a, 1]]], seg_lo, seg_hi])[use_a],
        np.column_stack([edge[b, 0], seg_lo, seg_hi])[use_b],
    ])
    outward = out[walls].mean(axis=1) * [1.0, 1.0, 0.0]
    bottom = np.column_stack([np.full(len(edge), centre), base[spot[edge[:, 0]]], base[spot[edge[:, 1]]]])
    faces = np.vstack([top, _orient(out, walls, outward), _orient(out, bottom, np.array([0.0, 0.0, -1.0]))])
    return out, faces


def _check_faces(estimate: float, what: str, where: str) -> None:
    if estimate > _MAX_FACES:
        raise TerrainError(f"{where}: {what} gives about {int(estimate)} faces (at most {_MAX_FACES})")


def _flat_mesh(height: float, size: float, where: str) -> _Arrays:
    v, f = _cells(size / 2, np.array([1.0, 0.0]), np.zeros(0), lambda xy, b, on: np.full(len(xy), height))
    return _solidify(v, f, _DEPTH * size)


def _slope_mesh(angle: float, azimuth: float, size: float, where: str) -> _Arrays:
    u = np.array(_cos_sin(azimuth))
    rate = math.tan(math.radians(angle))
    v, f = _cells(size / 2, u, np.zeros(0), lambda xy, b, on: rate * (xy @ u))
    return _solidify(v, f, _DEPTH * size)


def _trough_mesh(angle: float, azimuth: float, size: float, where: str) -> _Arrays:
    c, s = _cos_sin(azimuth)
    rate = math.tan(math.radians(angle))
    half = size / 2
    xy, on, _ = _rim(half, np.array([-s, c]), np.zeros(1))
    end = xy[on == 0]  # the valley's two end points on the rim, exact negatives of each other
    across = np.array([end[0, 1] - end[1, 1], end[1, 0] - end[0, 0]]) / np.linalg.norm(end[0] - end[1])

    def height(p: np.ndarray, band: int, online: np.ndarray) -> np.ndarray:
        # the distance to the mesh's valley line, measured from the nearer end point: a corner near the
        # valley is then a short, exact difference away, not a cancellation of two lengths ~ size
        near = end[np.argmin(np.linalg.norm(p[:, None, :] - end[None, :, :], axis=2), axis=1)]
        return rate * np.abs((p - near) @ across)

    v, f = _cells(half, np.array([-s, c]), np.zeros(1), height)
    return _solidify(v, f, _DEPTH * size)


def _stairs_mesh(rise: float, run: float, azimuth: float, size: float, where: str) -> _Arrays:
    u = np.array(_cos_sin(azimuth))
    half = size / 2
    reach = half * (abs(u[0]) + abs(u[1]))  # the square spans xy . u in [-reach, reach]
    tol = _SNAP * half
    _check_faces(16.0 * (2 * reach / run + 2), f"run {_num(run)} m over a {_num(size)} m patch", where)
    first = math.ceil((-reach - tol - run / 2) / run)
    last = math.floor((reach + tol - run / 2) / run)
    steps = np.arange(first, last + 1)
    nosings = run / 2 + steps * run
    v, f = _cells(half, u, nosings, lambda xy, b, on: np.full(len(xy), (first + b) * rise),
                  risers=np.array([-u[0], -u[1], 0.0]))
    return _solidify(v, f, _DEPTH * size)


def _random_mesh(
    seed: int, amplitude: float, wavelength: float, size: float, resolution: float, where: str
) -> _Arrays:
    cells = max(1, math.ceil(size / resolution - 1e-9))
    what = f"resolution {_num(resolution)} m over a {_num(size)} m patch"
    _check_faces(2.0 * cells**2 + 12.0 * cells, what, where)
    rng = np.random.default_rng(seed)
    waves = 8
    direction = rng.uniform(0.0, 2 * np.pi, waves)
    lengths = wavelength * 2.0 ** rng.uniform(-0.5, 0.5, waves)
    phase = rng.uniform(0.0, 2 * np.pi, waves)
    weight = rng.uniform(0.5, 1.0, waves)
    weight /= weight.sum()  # the weights sum to 1, so |z| <= amplitude
    k = (2 * np.pi / lengths)[:, None] * np.column_stack([np.cos(direction), np.sin(direction)])
    grid = np.linspace(-size / 2, size / 2, cells + 1)
    x, y = np.meshgrid(grid, grid)  # row r is y = grid[r], column c is x = grid[c]
    xy = np.column_stack([x.ravel(), y.ravel()])
    z = amplitude * (np.cos(xy @ k.T + phase) @ weight)
    r, c = np.meshgrid(np.arange(cells), np.arange(cells), indexing="ij")
    a = (r * (cells + 1) + c).ravel()
    b, d = a + 1, a + cells + 1
    # (a, b, b + n + 1) and (a, b + n + 1, d) are counter-clockwise seen from above: normals up
    faces = np.vstack([np.column_stack([a, b, d + 1]), np.column_stack([a, d + 1, d])])
    return _solidify(np.column_stack([xy, z]) + 0.0, faces, _DEPTH * size)


_MAKERS: Mapping[str, Callable[..., _Arrays]] = MappingProxyType({
    "flat": _flat_mesh,
    "slope": _slope_mesh,
    "stairs": _stairs_mesh,
    "trough": _trough_mesh,
    "random": _random_mesh,
})


# ------------------------------------------------------------------ the types


@dataclass(frozen=True, eq=False)
class Surface:
    """Where vertical lines through ``n`` query points meet a terrain.

    For a single query point (shape (2,) or (3,)) the leading axis is dropped: ``points`` and ``normals``
    are (3,) and ``faces`` is a 0-d array.
    """

    points: np.ndarray  # (n, 3) m: (x, y, z_surface) on the vertical line through each query point
    normals: np.ndarray  # (n, 3) unit normal of the face hit, normal[2] > 0
    faces: np.ndarray  # (n,) int: index of the face hit in the terrain's mesh


@dataclass(frozen=True)
class _Table:
    """The faces a foot can stand on, prepared for barycentric hits in their xy projection (m faces)."""

    index: np.ndarray  # (m,) face index in the mesh
    a: np.ndarray  # (m, 2) first vertex's xy
    e0: np.ndarray  # (m, 2) xy of vertex 1 - vertex 0
    e1: np.ndarray  # (m, 2) xy of vertex 2 - vertex 0
    det: np.ndarray  # (m,) e0 x e1, > 0
    lo: np.ndarray  # (m, 2) the xy box around each face, padded well beyond the barycentric tolerance
    hi: np.ndarray  # (m, 2)
    z: np.ndarray  # (m, 3) the vertices' heights
    normals: np.ndarray  # (m, 3) unit, z > 0
    ztol: float  # heights this close are one height (a shared edge seen from two faces)
    box: np.ndarray  # (2, 3) the faces' bounding box


@dataclass(frozen=True, eq=False)
class Terrain:
    """A terrain: a triangle mesh in the world frame (z up, metres) and the spec it was built from.

    ``mesh``'s faces with a normal of positive z (beyond ``1e-9``, so not vertical) are the ones a foot
    can stand on; the others (risers, walls, the bottom of a closed solid) are never hit by
    :meth:`surface`. The query tables are built once, here: do not modify ``mesh`` afterwards
    (:func:`from_mesh` copies the mesh it is given). Terrains compare by identity.
    """

    mesh: trimesh.Trimesh
    kind: str  # one of KINDS
    spec: str  # the canonical spec string parse() rebuilds it from (from_mesh's default "mesh" is not one)
    _table: _Table = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        where = f"terrain {self.spec!r}"
        if not isinstance(self.mesh, trimesh.Trimesh):
            raise TerrainError(f"{where}: mesh must be a trimesh.Trimesh, got {type(self.mesh).__name__}")
        if self.kind not in KINDS:
            raise TerrainError(f"{where}: kind must be one of {', '.join(KINDS)}, got {self.kind!r}")
        if not isinstance(self.spec, str):
            raise TerrainError(f"terrain spec must be a string, got {type(self.spec).__name__}")
        if len(self.mesh.faces) == 0:
            raise TerrainError(f"{where}: the mesh has no faces")
        if not np.all(np.isfinite(self.mesh.vertices)):
            raise TerrainError(f"{where}: the mesh has non-finite vertices")
        vertices = np.asarray(self.mesh.vertices, dtype=float)
        tri = vertices[_widest_at(vertices, np.asarray(self.mesh.faces), 0)]
        # the face normals as trimesh computes them, a cross product of two edges normalised, but always from
        # the widest angle, divided by the norm (exact for axis-aligned faces) and with no absolute zero-area
        # cut-off, which would punch holes in a small mesh
        cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        norm = np.linalg.norm(cross, axis=1)
        unit = np.zeros_like(cross)
        np.divide(cross, norm[:, None], out=unit, where=norm[:, None] > 0)
        keep = np.flatnonzero(unit[:, 2] > _VERTICAL)
        if len(keep) == 0:
            raise TerrainError(f"{where}: no face of the mesh faces up (all are vertical or face down)")
        t = tri[keep]
        e0, e1 = t[:, 1, :2] - t[:, 0, :2], t[:, 2, :2] - t[:, 0, :2]
        lo, hi = t[:, :, :2].min(axis=1), t[:, :, :2].max(axis=1)
        pad = 1e-9 * (1.0 + (hi - lo).max(axis=1, keepdims=True))
        table = _Table(
            index=_frozen(keep, int),
            a=_frozen(t[:, 0, :2]),
            e0=_frozen(e0),
            e1=_frozen(e1),
            det=_frozen(e0[:, 0] * e1[:, 1] - e0[:, 1] * e1[:, 0]),
            lo=_frozen(lo - pad),
            hi=_frozen(hi + pad),
            z=_frozen(t[:, :, 2]),
            normals=_frozen(unit[keep] + 0.0),
            ztol=1e-12 * (1.0 + float(np.abs(t[:, :, 2]).max())),
            box=_frozen([t.reshape(-1, 3).min(axis=0), t.reshape(-1, 3).max(axis=0)]),
        )
        object.__setattr__(self, "_table", table)

    @property
    def bounds(self) -> np.ndarray:
        """(2, 3) m: the lower and upper corners of the box around the faces a foot can stand on."""
        return self._table.box

    def surface(self, points: object) -> Surface:
        """Meet the vertical line through each of ``points`` with the terrain.

        ``points``: (n, 2) or (2,) xy, or (n, 3) or (3,) xyz, in metres. A line meeting several faces (a
        multi-level mesh, or a point exactly on an edge) takes, for xy queries, the highest hit and, for
        xyz queries, the hit nearest the query's z; hits within ``1e-12`` (relative) of each other are
        ties, won by the lowest face index, so points on an edge get a deterministic face.
        A point whose line misses every upward face is off the terrain: :class:`TerrainError`.
        Returns a :class:`Surface` (n points, or a single one for a single query point).
        """
        q, single = _query(points)
        t = self._table
        n = len(q)
        face = np.empty(n, dtype=int)
        z = np.empty(n)
        step = max(1, _CHUNK // len(t.index))
        for start in range(0, n, step):  # chunks keep the (points, faces) temporaries bounded
            face[start:start + step], z[start:start + step] = self._hit(q[start:start + step], start)
        points_out = np.column_stack([q[:, :2], z])
        normals = t.normals[face]
        index = t.index[face]
        if single:
            return Surface(_frozen(points_out[0]), _frozen(normals[0]), _frozen(index[0], int))
        return Surface(_frozen(points_out), _frozen(normals), _frozen(index, int))

    def height(self, xy: object) -> np.ndarray | float:
        """Surface height (m) under ``xy`` (n, 2) -> (n,), or (2,) -> float; xyz as in :meth:`surface`."""
        s = self.surface(xy)
        return float(s.points[2]) if s.points.ndim == 1 else s.points[:, 2]

    def normal(self, xy: object) -> np.ndarray:
        """Unit normal (z > 0) under ``xy`` (n, 2) -> (n, 3), or (2,) -> (3,); xyz as in :meth:`surface`."""
        return self.surface(xy).normals

    def _hit(self, q: np.ndarray, offset: int) -> tuple[np.ndarray, np.ndarray]:
        """For query rows ``q`` (k, 2|3): the winning table row (k,) and its height (k,)."""
        t = self._table
        x, y = q[:, 0, None], q[:, 1, None]
        # the boxes cost one byte per (point, face): only the few pairs inside them get barycentric weights
        row, col = np.nonzero((x >= t.lo[:, 0]) & (x <= t.hi[:, 0]) & (y >= t.lo[:, 1]) & (y <= t.hi[:, 1]))
        dx = q[row, 0] - t.a[col, 0]
        dy = q[row, 1] - t.a[col, 1]
        # dividing (not multiplying by 1 / det) makes a vertex's weights exactly 0 and 1: a query at a
        # vertex returns the vertex's own height
        u = (dx * t.e1[col, 1] - dy * t.e1[col, 0]) / t.det[col]
        v = (t.e0[col, 0] * dy - t.e0[col, 1] * dx) / t.det[col]
        w = 1.0 - u - v
        inside = (u >= -_BARY_TOL) & (v >= -_BARY_TOL) & (w >= -_BARY_TOL)
        row, col, u, v, w = row[inside], col[inside], u[inside], v[inside], w[inside]
        z = w * t.z[col, 0] + u * t.z[col, 1] + v * t.z[col, 2]
        missed = np.ones(len(q), dtype=bool)
        missed[row] = False
        if missed.any():
            i = int(np.argmax(missed))
            lo, hi = self.bounds
            raise TerrainError(
                f"point {offset + i} at {_point_text(q[i])} is off the terrain "
                f"(x in [{_num(lo[0])}, {_num(hi[0])}], y in [{_num(lo[1])}, {_num(hi[1])}])"
            )
        score = z if q.shape[1] == 2 else -np.abs(z - q[row, 2])
        # nonzero lists the pairs row by row, faces ascending: each row's hits are one contiguous run
        start = np.flatnonzero(np.r_[True, row[1:] != row[:-1]])
        best = np.maximum.reduceat(score, start)
        tie = score >= best[row] - t.ztol
        # row is sorted, so each row's ties form one run; its first has the lowest face index (the
        # same pick as np.unique(return_index=True), without sorting what is already sorted)
        tied = row[tie]
        first = np.flatnonzero(np.r_[True, tied[1:] != tied[:-1]])
        return col[tie][first], z[tie][first]


def _query(points: object) -> tuple[np.ndarray, bool]:
    try:
        q = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TerrainError(f"points must be numbers, got {type(points).__name__}") from exc
    single = q.ndim == 1
    if single:
        q = q[None, :]
    if q.ndim != 2 or q.shape[1] not in (2, 3):
        shape = q.shape[1:] if single else q.shape
        raise TerrainError(f"points must have shape (n, 2), (n, 3), (2,) or (3,), got shape {shape}")
    bad = ~np.all(np.isfinite(q), axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise TerrainError(f"point {i} at {_point_text(q[i])} is not finite")
    return q, single


# ------------------------------------------------------------------ public builders


def flat(height: float = 0.0, size: float = 4.0) -> Terrain:
    """Horizontal ground at ``height`` (m): a square of side ``size`` (m) centred on the origin."""
    return _build("flat", "flat", {"height": height, "size": size})


def slope(angle: float, azimuth: float = 0.0, size: float = 4.0) -> Terrain:
    """A plane through the origin rising at ``angle`` degrees (0 <= angle < 90) towards ``azimuth``.

    ``z = tan(angle) * (x cos(azimuth) + y sin(azimuth))``, azimuth in degrees from +x towards +y;
    a square of side ``size`` (m) centred on the origin.
    """
    return _build("slope", "slope", {"angle": angle, "azimuth": azimuth, "size": size})


def stairs(rise: float = 0.15, run: float = 0.30, azimuth: float = 0.0, size: float = 4.0) -> Terrain:
    """Steps of height ``rise`` (m, >= 0) and depth ``run`` (m, > 0) going up towards ``azimuth`` (degrees).

    Treads are horizontal, risers vertical. With ``s = x cos(azimuth) + y sin(azimuth)`` the tread
    ``j`` (an integer) covers ``s`` in ``[(j - 1/2) run, (j + 1/2) run]`` at ``z = j rise``: the origin is
    in the middle of the tread at z = 0, and the nosings are at ``s = run/2 + j run``. On a nosing
    itself an xy query gets the upper tread. A square of side ``size`` (m) centred on the origin.
    """
    return _build("stairs", "stairs", {"rise": rise, "run": run, "azimuth": azimuth, "size": size})


def trough(angle: float = 30.0, azimuth: float = 0.0, size: float = 4.0) -> Terrain:
    """A V-shaped trough: two planes rising at ``angle`` degrees away from a horizontal valley line.

    The valley runs through the origin along ``(cos(azimuth), sin(azimuth))`` (degrees);
    ``z = tan(angle) |d|`` with ``d = -x sin(azimuth) + y cos(azimuth)`` the signed horizontal distance
    to it (m). This is the two-wall terrain of section 5 of Or & Rimon extruded along the valley.
    A square of side ``size`` (m) centred on the origin.
    """
    return _build("trough", "trough", {"angle": angle, "azimuth": azimuth, "size": size})


def random(
    seed: int = 0,
    amplitude: float = 0.05,
    wavelength: float = 0.5,
    size: float = 4.0,
    resolution: float = 0.05,
) -> Terrain:
    """A smooth random height field: the same ``seed`` (a non-negative integer) gives the same mesh.

    Heights are ``amplitude`` (m) times a weighted mean of 8 cosine waves with random directions and
    phases and wavelengths within a factor sqrt(2) of ``wavelength`` (m), so ``|z| <= amplitude``. They
    are sampled on a square grid of spacing about ``resolution`` (m) over a square of side ``size`` (m)
    centred on the origin and triangulated (two triangles per grid cell, at most ~1e6 faces).
    """
    raw = {"seed": seed, "amplitude": amplitude, "wavelength": wavelength, "size": size}
    return _build("random", "random", {**raw, "resolution": resolution})


def from_mesh(mesh: trimesh.Trimesh, kind: str = "mesh", spec: str = "mesh") -> Terrain:
    """A terrain from a copy of ``mesh``, oriented so the faces a foot can stand on face up.

    A closed, consistently wound mesh (a solid) keeps its winding, turned inside out if its volume is
    negative, so its underside is never stood on. Any other mesh (an open surface, a triangle soup) has
    no inside: each face is turned to face up.
    """
    where = f"terrain {spec!r}"
    if not isinstance(mesh, trimesh.Trimesh):
        raise TerrainError(f"{where}: mesh must be a trimesh.Trimesh, got {type(mesh).__name__}")
    if len(mesh.faces) == 0:
        raise TerrainError(f"{where}: the mesh has no faces")
    if not np.all(np.isfinite(mesh.vertices)):
        raise TerrainError(f"{where}: the mesh has non-finite vertices")
    vertices = np.array(mesh.vertices, dtype=float)
    faces = np.array(mesh.faces, dtype=int)
    if mesh.is_watertight and mesh.is_winding_consistent:
        if mesh.volume < 0:
            faces = faces[:, ::-1]
    else:
        faces = _orient(vertices, faces, np.array([0.0, 0.0, 1.0]))
    return Terrain(trimesh.Trimesh(vertices, np.ascontiguousarray(faces), process=False), kind, spec)


def from_file(path: str | os.PathLike) -> Terrain:
    """A terrain from a mesh file trimesh reads (``trimesh.load(path, force="mesh")``), via :func:`from_mesh`.

    Its spec is ``"mesh:PATH"``. A missing or unreadable file is a :class:`TerrainError` naming the path.
    """
    try:
        name = os.fspath(path)
    except TypeError as exc:
        raise TerrainError(f"mesh path must be a string or a path, got {type(path).__name__}") from exc
    if not os.path.isfile(name):
        problem = "is not a file" if os.path.exists(name) else "does not exist"
        raise TerrainError(f"mesh file {name!r} {problem}")
    try:
        loaded = trimesh.load(name, force="mesh")
    except Exception as exc:  # trimesh's loaders raise anything from KeyError to struct.error on a bad file
        detail = (str(exc).splitlines() or [""])[0]
        why = f"{type(exc).__name__}: {detail}"
        raise TerrainError(f"mesh file {name!r} cannot be read by trimesh: {why}") from exc
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise TerrainError(f"mesh file {name!r} holds no triangles")
    return from_mesh(loaded, "mesh", f"mesh:{name}")


def parse(spec: str | os.PathLike | Terrain | None) -> Terrain:
    """The terrain a command-line string describes; a :class:`Terrain` is returned as is, ``None`` is flat().

    Forms: ``flat``, ``flat:HEIGHT``, ``slope:ANGLE``, ``slope:ANGLE:AZIMUTH``, ``stairs``,
    ``stairs:RISE:RUN``, ``stairs:RISE:RUN:AZIMUTH``, ``trough``, ``trough:ANGLE``,
    ``trough:ANGLE:AZIMUTH``, ``random``, ``random:SEED``, ``random:SEED:AMPLITUDE``, ``mesh:PATH``, or a
    bare path ending in a mesh suffix (:data:`MESH_SUFFIXES`). Lengths in metres, angles in degrees.
    The other parameters of a kind (``size``; ``wavelength`` and ``resolution`` for random) may follow
    as ``:name=value``; the canonical specs use that form for non-default values, so that
    ``parse(t.spec)`` rebuilds every analytic terrain ``t``.
    """
    if spec is None:
        return flat()
    if isinstance(spec, Terrain):
        return spec
    if isinstance(spec, os.PathLike):
        return from_file(spec)
    if not isinstance(spec, str):
        raise TerrainError(f"terrain spec must be a string, a Terrain or None, got {type(spec).__name__}")
    where = f"terrain {spec!r}"
    text = spec.strip()
    kind, colon, rest = text.partition(":")
    if kind == "mesh":
        if not rest.strip():
            raise TerrainError(f"{where}: mesh needs a path, mesh:PATH")
        return from_file(rest)
    if kind in _SIGNATURES:
        return _parse_fields(kind, rest.split(":") if colon else [], where)
    if text and Path(text).suffix.lower() in MESH_SUFFIXES:
        return from_file(text)
    what = "empty" if not text else f"unknown kind {kind!r}"
    raise TerrainError(f"{where}: {what}; kinds are {', '.join(KINDS)}: {_FORMS_HELP}")


def _parse_fields(kind: str, fields: list[str], where: str) -> Terrain:
    names = [name for name, _ in _SIGNATURES[kind]]
    n_pos = next((i for i, f in enumerate(fields) if "=" in f), len(fields))
    if any("=" not in f for f in fields[n_pos:]):
        raise TerrainError(f"{where}: positional fields must come before name=value fields")
    if n_pos not in _FORMS[kind]:
        raise TerrainError(f"{where}: {kind} takes {_FORM_TEXT[kind]}, got {n_pos} positional field(s)")
    raw: dict[str, object] = dict(zip(names, fields[:n_pos], strict=False))
    for item in fields[n_pos:]:
        name, _, value = item.partition("=")
        name = name.strip()
        if name not in names:
            raise TerrainError(f"{where}: {kind} has no parameter {name!r} (it has {', '.join(names)})")
        if name in raw:
            raise TerrainError(f"{where}: {name} is given twice")
        raw[name] = value
    for name, default in _SIGNATURES[kind]:
        raw.setdefault(name, default)
    return _build(kind, where, raw)
