"""robots.terrain: analytic terrains against their formulas, the random height field, mesh files, parse."""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest
import trimesh
from hypothesis import example, given, settings
from hypothesis import strategies as st

from robots import terrain as rt
from robots.terrain import TerrainError
from stance2d.errors import StanceError

# Heights: the mesh vertices come from the same formula (error ~eps |z|) and barycentric interpolation adds a
# few roundings of |z| <= tan(80 deg) * 4 * sqrt(2) ~ 32 m, so errors stay below ~1e-14 m; a wrong face or
# formula is off by at least ~1e-9 m (the closest the tests go to an edge), usually by centimetres.
HEIGHT_TOL = 1e-12
# Normals: one cross product of the two edges at the face's widest angle and a normalisation, a few eps
# per component (trimesh's face_normals multiply by 1 / |n|, so even +z can be an ulp off).
NORMAL_TOL = 1e-15
UP = np.array([0.0, 0.0, 1.0])

angles = st.floats(0.0, 80.0)
azimuths = st.floats(-360.0, 360.0)
sizes = st.floats(0.5, 8.0)
seeds = st.integers(0, 2**32 - 1)


def patch_points(size: float, seed: int, n: int = 60) -> np.ndarray:
    """Random points in the patch, plus its corners and the midpoints of its sides (on the rim)."""
    h = size / 2
    rim = h * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [0, -1], [1, 0], [0, 1], [-1, 0]], dtype=float)
    return np.vstack([np.random.default_rng(seed).uniform(-h, h, (n, 2)), rim])


def direction(azimuth: float) -> np.ndarray:
    a = math.radians(azimuth)
    return np.array([math.cos(a), math.sin(a)])


def up_faces(t: rt.Terrain) -> np.ndarray:
    return np.flatnonzero(t.mesh.face_normals[:, 2] > 1e-9)


# ------------------------------------------------------------------ analytic terrains


@given(st.floats(-5.0, 5.0), sizes, seeds)
def test_flat_height_and_normal(height, size, seed):
    t = rt.flat(height, size)
    p = patch_points(size, seed)
    np.testing.assert_allclose(t.height(p), height, rtol=0, atol=HEIGHT_TOL)
    np.testing.assert_allclose(t.normal(p), np.tile(UP, (len(p), 1)), rtol=0, atol=NORMAL_TOL)


@given(angles, azimuths, sizes, seeds)
def test_slope_heights_and_normals_match_the_plane(angle, azimuth, size, seed):
    t = rt.slope(angle, azimuth, size)
    p = patch_points(size, seed)
    a = math.radians(angle)
    u = direction(azimuth)
    s = t.surface(p)
    np.testing.assert_allclose(s.points[:, 2], math.tan(a) * (p @ u), rtol=0, atol=HEIGHT_TOL)
    np.testing.assert_array_equal(s.points[:, :2], p)
    want = np.array([-math.sin(a) * u[0], -math.sin(a) * u[1], math.cos(a)])
    np.testing.assert_allclose(s.normals, np.tile(want, (len(p), 1)), rtol=0, atol=NORMAL_TOL)
    # the normals are the mesh's own
    np.testing.assert_allclose(s.normals, t.mesh.face_normals[s.faces], rtol=0, atol=1e-15)


@given(angles, azimuths, sizes, seeds)
@example(60.0, 45.0, 4.0, 0)  # the valley through two corners
@example(60.0, 45.0000001, 4.0, 0)  # just missing them: slivers whose normals must be exact too
@example(30.0, 135.001, 1.0, 0)
def test_trough_heights_and_the_normal_of_each_wall(angle, azimuth, size, seed):
    t = rt.trough(angle, azimuth, size)
    p = patch_points(size, seed)
    a = math.radians(angle)
    u = direction(azimuth)
    across = np.array([-u[1], u[0]])
    d = p @ across
    p, d = p[np.abs(d) > 1e-9], d[np.abs(d) > 1e-9]  # off the valley line: one wall each
    np.testing.assert_allclose(t.height(p), math.tan(a) * np.abs(d), rtol=0, atol=HEIGHT_TOL)
    # z = tan(a) |d| has gradient sign(d) tan(a) across: the wall's normal is (-sign(d) sin(a) across, cos a)
    want = np.column_stack([-np.sign(d)[:, None] * math.sin(a) * across, np.full(len(d), math.cos(a))])
    s = t.surface(p)
    np.testing.assert_allclose(s.normals, want, rtol=0, atol=NORMAL_TOL)
    # the mesh's own normals (trimesh's) are as exact, slivers included
    np.testing.assert_allclose(t.mesh.face_normals[s.faces], want, rtol=0, atol=NORMAL_TOL)


@given(st.floats(1.0, 80.0), azimuths, seeds)
def test_trough_valley_line_is_deterministic(angle, azimuth, seed):
    t = rt.trough(angle, azimuth)
    u = direction(azimuth)
    p = np.random.default_rng(seed).uniform(-1.9, 1.9, (20, 1)) * u
    s = t.surface(p)
    np.testing.assert_allclose(s.points[:, 2], 0.0, rtol=0, atol=HEIGHT_TOL)
    a = math.radians(angle)
    across = np.array([-u[1], u[0]])
    walls = [np.array([*(sign * math.sin(a) * across), math.cos(a)]) for sign in (-1, 1)]
    for n in s.normals:
        assert min(np.abs(n - w).max() for w in walls) < NORMAL_TOL
    # the same face one point at a time, and in reverse order: the answer does not depend on the batch
    singles = np.array([int(t.surface(q).faces) for q in p])
    assert np.array_equal(singles, s.faces)
    assert np.array_equal(t.surface(p[::-1]).faces, s.faces[::-1])


def containing_up_faces(t: rt.Terrain, q: np.ndarray) -> np.ndarray:
    """The upward faces whose xy projection holds ``q`` (2,), to 1e-12 in barycentric coordinates."""
    up = up_faces(t)
    tri = t.mesh.triangles[up][:, :, :2]
    e0, e1, d = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0], q - tri[:, 0]
    det = e0[:, 0] * e1[:, 1] - e0[:, 1] * e1[:, 0]
    u = (d[:, 0] * e1[:, 1] - d[:, 1] * e1[:, 0]) / det
    v = (e0[:, 0] * d[:, 1] - e0[:, 1] * d[:, 0]) / det
    return up[(u >= -1e-12) & (v >= -1e-12) & (1 - u - v >= -1e-12)]


@pytest.mark.parametrize("t, q", [
    (rt.trough(30.0), (0.7, 0.0)),  # on the valley
    (rt.trough(30.0, 45.0), (0.0, 0.0)),  # the valley along the square's diagonal
    (rt.slope(20.0), (0.3, 0.3)),  # on the diagonal of the square's two triangles
    (rt.random(resolution=0.5), (0.0, 0.0)),  # a grid vertex
])
def test_a_point_on_shared_edges_gets_the_lowest_face_index(t, q):
    ties = containing_up_faces(t, np.array(q))
    assert len(ties) >= 2
    s = t.surface(q)
    assert int(s.faces) == ties.min()
    assert int(t.surface([*q, s.points[2]]).faces) == ties.min()


@pytest.mark.parametrize("azimuth", [37.0, 100.0, -61.0])
def test_valley_points_get_the_lowest_face_index_even_when_rounding_differs(azimuth):
    # off the axes, the two walls' heights on the valley differ by rounding (~1e-17) at most points: a
    # bare "highest hit" would pick either wall
    t = rt.trough(30.0, azimuth)
    p = np.linspace(-1.9, 1.9, 41)[:, None] * direction(azimuth)
    lowest = [containing_up_faces(t, q).min() for q in p]
    assert np.array_equal(t.surface(p).faces, lowest)


@given(st.floats(0.01, 0.4), st.floats(0.1, 0.8), azimuths, seeds)
def test_stairs_heights_are_steps_of_rise(rise, run, azimuth, seed):
    t = rt.stairs(rise, run, azimuth)
    p = patch_points(4.0, seed, 100)
    u = direction(azimuth)
    s_along = p @ u
    j = np.floor(s_along / run + 0.5)
    clear = np.abs(s_along - (j + 0.5) * run) > 1e-9
    clear &= np.abs(s_along - (j - 0.5) * run) > 1e-9
    h = t.height(p[clear])
    np.testing.assert_allclose(h, j[clear] * rise, rtol=0, atol=HEIGHT_TOL)
    np.testing.assert_allclose(h / rise, np.round(h / rise), rtol=0, atol=1e-9)
    np.testing.assert_allclose(t.normal(p), np.tile(UP, (len(p), 1)), rtol=0, atol=NORMAL_TOL)  # treads


@given(st.floats(0.01, 0.4), st.floats(0.1, 0.8), azimuths, seeds)
def test_stairs_jump_by_one_rise_at_each_nosing(rise, run, azimuth, seed):
    t = rt.stairs(rise, run, azimuth)
    u = direction(azimuth)
    p = np.random.default_rng(seed).uniform(-1.9, 1.9, (100, 2))
    k = np.floor((p @ u) / run - 0.5)  # nosing k at run/2 + k run, between treads k and k + 1
    on = p + ((0.5 + k) * run - p @ u)[:, None] * u
    below, above = on - 1e-7 * u, on + 1e-7 * u
    keep = (np.abs(below) < 1.99).all(axis=1) & (np.abs(above) < 1.99).all(axis=1)
    np.testing.assert_allclose(t.height(below[keep]), k[keep] * rise, rtol=0, atol=HEIGHT_TOL)
    np.testing.assert_allclose(t.height(above[keep]), (k[keep] + 1) * rise, rtol=0, atol=HEIGHT_TOL)


def test_stairs_on_a_nosing_xy_takes_the_upper_tread_and_xyz_the_nearest():
    # dyadic rise and run: the nosing x = 0.25 and the mesh's vertices on it are exact floats
    t = rt.stairs(0.25, 0.5)
    ys = np.linspace(-1.5, 1.5, 7)
    on = np.column_stack([np.full(7, 0.25), ys])
    np.testing.assert_array_equal(t.height(on), 0.25)
    np.testing.assert_array_equal(t.height(np.column_stack([on, np.full(7, 0.01)])), 0.0)
    np.testing.assert_array_equal(t.height(np.column_stack([on, np.full(7, 0.3)])), 0.25)
    np.testing.assert_array_equal(t.height(np.column_stack([on, np.full(7, -5.0)])), 0.0)
    assert t.height([-0.25, 0.0]) == 0.0 and t.height([-0.2500001, 0.0]) == -0.25


def test_stairs_with_zero_rise_are_flat():
    t = rt.stairs(0.0, 0.3, 17.0)
    np.testing.assert_allclose(t.height(patch_points(4.0, 3)), 0.0, rtol=0, atol=HEIGHT_TOL)
    assert t.mesh.is_watertight


def closed_solid_cases():
    return [
        rt.flat(),
        rt.flat(-1.0, 0.7),
        rt.slope(0.0),
        rt.slope(60.0, 123.0, 3.0),
        rt.trough(30.0, 45.0),  # the valley runs through two corners
        rt.trough(0.0),
        rt.stairs(),
        rt.stairs(0.1, 0.8),  # nosings at x = +-2.0: along two sides of the square
        rt.stairs(0.1, 0.25, 45.0),
        rt.stairs(1e-30, 0.3, 20.0),  # risers so low that their walls' orientation is a matter of rounding
        # nosing run/2 through the corner (2, -2), a chord ending at a corner
        rt.stairs(0.2, 4 * math.cos(math.radians(30)) - 4 * math.sin(math.radians(30)), 30.0),
        rt.random(),
        rt.random(5, 0.2, 0.3, 2.0, 0.1),
    ]


@pytest.mark.parametrize("t", closed_solid_cases(), ids=lambda t: t.spec)
def test_terrains_are_closed_solids_whose_top_covers_the_square(t):
    check_closed_solid(t)


# no subnormal angles: a rise of 1e-268 m makes trimesh's face areas underflow to 0 (the mesh stays closed)
@given(st.sampled_from(["slope", "trough", "stairs"]), st.just(0.0) | st.floats(1e-4, 80.0), azimuths, sizes)
def test_terrains_are_closed_solids_for_any_azimuth(kind, angle, azimuth, size):
    if kind == "stairs":
        t = rt.stairs(angle / 200, 0.3, azimuth, size)
    else:
        t = getattr(rt, kind)(angle, azimuth, size)
    check_closed_solid(t)


def check_closed_solid(t: rt.Terrain) -> None:
    m = t.mesh
    assert m.is_watertight and m.is_winding_consistent and m.volume > 0
    assert m.area_faces.min() > 0
    side = t.bounds[1, 0] - t.bounds[0, 0]
    up = up_faces(t)
    # the upward faces' xy projections tile the square: their projected areas add up to its area
    assert math.isclose((m.area_faces[up] * m.face_normals[up, 2]).sum(), side**2, rel_tol=1e-12)
    # and the rest is walls and the bottom
    rest = np.setdiff1d(np.arange(len(m.faces)), up)
    assert np.all((np.abs(m.face_normals[rest, 2]) < 1e-12) | (m.face_normals[rest, 2] < -1 + 1e-12))


# ------------------------------------------------------------------ random


def test_random_is_seeded():
    a, b, c = rt.random(7), rt.random(7), rt.random(8)
    assert np.array_equal(a.mesh.vertices, b.mesh.vertices) and np.array_equal(a.mesh.faces, b.mesh.faces)
    assert not np.allclose(a.mesh.vertices, c.mesh.vertices)
    assert a.spec == "random:7:0.05" and c.spec == "random:8:0.05"


@settings(max_examples=3)
@given(st.integers(0, 2**31), st.floats(0.0, 0.3), st.floats(0.2, 2.0))
def test_random_heights_at_the_grid_vertices_are_the_mesh_vertices(seed, amplitude, wavelength):
    t = rt.random(seed, amplitude, wavelength)
    top = t.mesh.vertices[np.unique(t.mesh.faces[up_faces(t)])]
    assert len(top) == 81 * 81
    # at a vertex the barycentric weights are exactly 1 and 0: the height is the vertex's, bit for bit
    assert np.array_equal(t.height(top[:, :2]), top[:, 2])
    assert np.abs(top[:, 2]).max() <= amplitude


@pytest.mark.parametrize("t", [rt.slope(23.0, 31.0), rt.trough(23.0, 31.0), rt.stairs(0.13, 0.37, 31.0),
                               rt.random(2, 0.1, 0.3, 3.0, 0.13)], ids=lambda t: t.spec)
def test_xyz_queries_at_the_mesh_vertices_return_them_exactly(t):
    top = t.mesh.vertices[np.unique(t.mesh.faces[up_faces(t)])]
    s = t.surface(top)  # xyz: on a nosing, the tread at the vertex's own height
    assert np.array_equal(s.points, top)


@settings(max_examples=20)
@given(st.integers(0, 2**31), seeds)
def test_random_normal_is_perpendicular_to_the_face_hit(seed, points_seed):
    t = rt.random(seed, 0.1, 0.4, 2.0, 0.1)
    p = patch_points(2.0, points_seed)
    s = t.surface(p)
    tri = t.mesh.triangles[s.faces]
    edges = np.stack([tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]], axis=1)
    # unit normal times an edge of ~0.1 m: a few eps of 0.1
    assert np.abs(np.einsum("nj,nkj->nk", s.normals, edges)).max() < 1e-16
    assert np.all(s.normals[:, 2] > 0)
    np.testing.assert_allclose(np.linalg.norm(s.normals, axis=1), 1.0, rtol=0, atol=1e-15)
    # the surface point is in the plane of the face hit, within a few eps of the heights (~0.1 m)
    assert np.abs(np.einsum("nj,nj->n", s.points - tri[:, 0], s.normals)).max() < 1e-16


def test_random_batches_are_chunked_without_changing_the_answer():
    t = rt.random(3)
    p = np.random.default_rng(0).uniform(-2, 2, (1000, 2))  # > 4e6 / 12800 faces: several chunks
    s = t.surface(p)
    pick = np.arange(0, 1000, 97)
    single = [t.surface(q) for q in p[pick]]
    assert np.array_equal(s.faces[pick], [int(x.faces) for x in single])
    assert np.array_equal(s.points[pick], [x.points for x in single])
    p[700] = [2.5, 0.0]
    with pytest.raises(TerrainError, match=r"^point 700 at \(2\.5, 0\) is off the terrain"):
        t.surface(p)


def test_random_resolution_is_bounded():
    with pytest.raises(TerrainError, match=r"^random: resolution 0\.001 m .* faces"):
        rt.random(resolution=0.001)


# ------------------------------------------------------------------ mesh files and meshes


@pytest.mark.parametrize("suffix", [".stl", ".ply", ".obj"])
def test_mesh_file_round_trip(tmp_path, suffix):
    s = rt.slope(20.0, 30.0)
    path = tmp_path / f"slope{suffix}"
    s.mesh.export(path)
    p = patch_points(4.0, 1, 200) * 0.999
    for t in (rt.from_file(path), rt.parse(str(path)), rt.parse(f"mesh:{path}"), rt.parse(path)):
        assert t.kind == "mesh" and t.spec == f"mesh:{path}"
        # STL and PLY store float32 vertices (~1e-7 m over 2 m), OBJ 8 significant digits
        np.testing.assert_allclose(t.height(p), s.height(p), rtol=0, atol=1e-6)
        np.testing.assert_allclose(t.normal(p), s.normal(p), rtol=0, atol=1e-6)


def test_mesh_file_errors_name_the_path(tmp_path):
    missing = tmp_path / "missing.stl"
    for spec in (str(missing), f"mesh:{missing}"):
        with pytest.raises(TerrainError, match="does not exist") as err:
            rt.parse(spec)
        assert str(missing) in str(err.value)
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"\x00\x01 not a mesh\n\n")
    with pytest.raises(TerrainError) as err:
        rt.from_file(bad)
    assert str(bad) in str(err.value) and "\n" not in str(err.value)
    empty = tmp_path / "empty.stl"
    empty.write_text("solid nothing\nendsolid nothing\n")
    with pytest.raises(TerrainError) as err:
        rt.from_file(empty)
    assert str(empty) in str(err.value)
    with pytest.raises(TerrainError, match="is not a file"):
        rt.from_file(tmp_path)


def grid_surface(heights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A 2 x 2 m open surface, one quad per cell of ``heights``, wound counter-clockwise from above."""
    n = heights.shape[0] - 1
    g = np.linspace(-1, 1, n + 1)
    x, y = np.meshgrid(g, g)
    v = np.column_stack([x.ravel(), y.ravel(), heights.ravel()])
    r, c = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a = (r * (n + 1) + c).ravel()
    f = np.vstack([np.column_stack([a, a + 1, a + n + 2]), np.column_stack([a, a + n + 2, a + n + 1])])
    return v, f


def test_from_mesh_turns_an_open_surface_up_and_copies_it():
    v, f = grid_surface(np.array([[0.0, 0.1, 0.2], [0.1, 0.2, 0.3], [0.2, 0.3, 0.4]]))
    f[::2] = f[::2, ::-1]  # half the faces wound downwards
    mesh = trimesh.Trimesh(v, f, process=False)
    t = rt.from_mesh(mesh)
    assert t.kind == "mesh" and t.spec == "mesh"
    p = np.array([[0.3, -0.2], [-0.7, 0.9], [1.0, 1.0]])
    np.testing.assert_allclose(t.height(p), 0.1 * (p[:, 0] + p[:, 1]) + 0.2, rtol=0, atol=1e-15)
    assert np.all(t.normal(p)[:, 2] > 0)
    mesh.vertices[:, 2] += 1.0
    np.testing.assert_allclose(t.height(p), 0.1 * (p[:, 0] + p[:, 1]) + 0.2, rtol=0, atol=1e-15)


@pytest.mark.parametrize("inverted", [False, True])
def test_from_mesh_of_a_solid_stands_on_its_top_only(inverted):
    box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    if inverted:
        box.invert()
    t = rt.from_mesh(box, spec="box")
    q = np.array([[0.1, 0.2, -3.0], [0.1, 0.2, 0.0], [0.3, -0.4, 3.0]])
    np.testing.assert_array_equal(t.height(q), 0.5)  # the bottom faces down: never stood on
    np.testing.assert_array_equal(t.normal(q), np.tile([0.0, 0.0, 1.0], (3, 1)))
    np.testing.assert_array_equal(t.bounds, [[-0.5, -0.5, 0.5], [0.5, 0.5, 0.5]])


def test_xyz_queries_take_the_nearest_level():
    lower, f = grid_surface(np.zeros((2, 2)))
    upper = lower + np.array([0.0, 0.0, 1.0])
    t = rt.from_mesh(trimesh.Trimesh(np.vstack([lower, upper]), np.vstack([f, f + 4]), process=False))
    xy = np.array([[0.2, 0.3]] * 4)
    np.testing.assert_array_equal(t.height(xy), 1.0)  # xy: the highest
    np.testing.assert_array_equal(t.height(np.column_stack([xy, [-1.0, 0.4, 0.6, 7.0]])), [0, 0, 1, 1])


def test_meshes_that_cannot_be_terrains():
    with pytest.raises(TerrainError, match=r"trimesh\.Trimesh"):
        rt.from_mesh("ground.stl")
    with pytest.raises(TerrainError, match="no faces"):
        rt.from_mesh(trimesh.Trimesh())
    wall = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 0, 1]], [[0, 1, 2]], process=False)
    with pytest.raises(TerrainError, match=r"^terrain 'wall': no face of the mesh faces up"):
        rt.from_mesh(wall, spec="wall")
    with pytest.raises(TerrainError, match="kind must be one of flat, slope"):
        rt.Terrain(rt.flat().mesh, "cliff", "cliff")


# ------------------------------------------------------------------ parse


@pytest.mark.parametrize("spec, kind, canonical, xy, z", [
    ("flat", "flat", "flat:0", (0.3, -0.2), 0.0),
    ("flat:0.5", "flat", "flat:0.5", (0.3, -0.2), 0.5),
    ("slope:20", "slope", "slope:20:0", (1.0, 0.5), math.tan(math.radians(20))),
    ("slope:20:90", "slope", "slope:20:90", (0.5, 1.0), math.tan(math.radians(20))),
    ("  slope:20  ", "slope", "slope:20:0", (-1.0, 0.5), -math.tan(math.radians(20))),
    ("stairs", "stairs", "stairs:0.15:0.3:0", (0.4, 0.0), 0.15),
    ("stairs:0.2:0.4", "stairs", "stairs:0.2:0.4:0", (0.5, 0.0), 0.2),
    ("stairs:0.2:0.4:90", "stairs", "stairs:0.2:0.4:90", (0.0, -0.5), -0.2),
    ("trough", "trough", "trough:30:0", (0.0, 1.0), math.tan(math.radians(30))),
    ("trough:20", "trough", "trough:20:0", (0.3, -1.0), math.tan(math.radians(20))),
    ("trough:20:90", "trough", "trough:20:90", (1.0, 0.3), math.tan(math.radians(20))),
    ("slope:20:0:size=8", "slope", "slope:20:0:size=8", (3.9, 0.0), 3.9 * math.tan(math.radians(20))),
])
def test_parse_builds_the_right_terrain(spec, kind, canonical, xy, z):
    t = rt.parse(spec)
    assert (t.kind, t.spec) == (kind, canonical)
    assert math.isclose(t.height(xy), z, rel_tol=0, abs_tol=HEIGHT_TOL)
    assert rt.parse(t.spec).spec == canonical


@pytest.mark.parametrize("spec, canonical, same", [
    ("random", "random:0:0.05", lambda: rt.random()),
    ("random:3", "random:3:0.05", lambda: rt.random(3)),
    ("random:3:0.1", "random:3:0.1", lambda: rt.random(3, 0.1)),
    ("random:3:0.1:wavelength=0.8:size=2", "random:3:0.1:wavelength=0.8:size=2",
     lambda: rt.random(3, 0.1, 0.8, 2)),
])
def test_parse_random(spec, canonical, same):
    t = rt.parse(spec)
    assert t.kind == "random" and t.spec == canonical
    assert np.array_equal(t.mesh.vertices, same().mesh.vertices)


def test_parse_passes_terrains_through_and_none_is_flat():
    t = rt.stairs()
    assert rt.parse(t) is t
    assert rt.parse(None).spec == "flat:0"


@settings(max_examples=40)
@given(st.sampled_from(["flat", "slope", "stairs", "trough"]), st.floats(0.0, 80.0), azimuths, sizes)
def test_canonical_spec_rebuilds_the_same_mesh(kind, angle, azimuth, size):
    t = {
        "flat": lambda: rt.flat(angle / 10, size),
        "slope": lambda: rt.slope(angle, azimuth, size),
        "stairs": lambda: rt.stairs(angle / 200, 0.1 + angle / 100, azimuth, size),
        "trough": lambda: rt.trough(angle, azimuth, size),
    }[kind]()
    again = rt.parse(t.spec)
    assert again.spec == t.spec
    assert np.array_equal(again.mesh.vertices, t.mesh.vertices)
    assert np.array_equal(again.mesh.faces, t.mesh.faces)


@pytest.mark.parametrize("spec, fragment", [
    ("slope", "slope:ANGLE"),
    ("slope:abc", "angle must be a number of degrees, got 'abc'"),
    ("slope:95", "angle must be in [0, 90) degrees, got 95"),
    ("stairs:0.1", "stairs:RISE:RUN"),
    ("cliff:3", "unknown kind 'cliff'"),
    ("mesh:/nonexistent.stl", "/nonexistent.stl"),
    ("", "empty"),
    ("slope:20:0:0", "got 3 positional"),
    ("slope:inf", "angle must be finite"),
    ("trough:90", "angle must be in [0, 90)"),
    ("flat:nan", "height must be finite"),
    ("stairs:0.1:0", "run must be > 0 m, got 0"),
    ("stairs:-0.1:0.3", "rise must be >= 0 m, got -0.1"),
    ("random:1.5", "seed must be a non-negative integer, got '1.5'"),
    ("random:-1", "seed must be a non-negative integer, got -1"),
    ("random:0:-1", "amplitude must be >= 0 m"),
    ("slope:20:size=-1", "size must be > 0 m"),
    ("slope:20:foo=1", "no parameter 'foo'"),
    ("slope:20:angle=3", "angle is given twice"),
    ("slope:size=4:20", "positional fields must come before"),
    ("mesh:", "mesh needs a path"),
    ("mesh", "mesh needs a path"),
    ("ground.txt", "unknown kind 'ground.txt'"),
])
def test_parse_rejects_bad_specs_in_one_line(spec, fragment):
    with pytest.raises(TerrainError) as err:
        rt.parse(spec)
    message = str(err.value)
    assert isinstance(err.value, StanceError) and isinstance(err.value, ValueError)
    assert "\n" not in message and fragment in message
    if not spec.startswith("mesh:"):
        assert message.startswith(f"terrain {spec!r}: ")
    if "kind" in fragment or fragment == "empty":
        assert all(kind in message for kind in rt.KINDS)


def test_parse_rejects_other_types():
    with pytest.raises(TerrainError, match="got int"):
        rt.parse(3)


@pytest.mark.parametrize("build, message", [
    (lambda: rt.slope(90), "slope: angle must be in [0, 90) degrees, got 90"),
    (lambda: rt.slope(-1), "slope: angle must be in [0, 90) degrees, got -1"),
    (lambda: rt.slope(float("nan")), "slope: angle must be finite, got nan"),
    (lambda: rt.slope("steep"), "slope: angle must be a number of degrees, got 'steep'"),
    (lambda: rt.slope(10, azimuth=float("inf")), "slope: azimuth must be finite, got inf"),
    (lambda: rt.trough(30, size=0), "trough: size must be > 0 m, got 0"),
    (lambda: rt.stairs(run=0), "stairs: run must be > 0 m, got 0"),
    (lambda: rt.stairs(run=1e-7), "stairs: run 1e-07 m over a 4 m patch gives about"),
    (lambda: rt.flat(None), "flat: height must be a number of metres, got None"),
    (lambda: rt.random(seed=1.5), "random: seed must be a non-negative integer, got 1.5"),
    (lambda: rt.random(seed=True), "random: seed must be a non-negative integer, got True"),
    (lambda: rt.random(wavelength=0), "random: wavelength must be > 0 m, got 0"),
    (lambda: rt.random(resolution=-0.1), "random: resolution must be > 0 m, got -0.1"),
])
def test_builders_validate_their_parameters(build, message):
    with pytest.raises(TerrainError, match=f"^{re.escape(message)}"):
        build()


# ------------------------------------------------------------------ queries


QUERY_TERRAINS = [rt.flat(), rt.slope(30, 10), rt.stairs(), rt.trough(), rt.random(resolution=0.2)]


@pytest.mark.parametrize("t", QUERY_TERRAINS, ids=lambda t: t.kind)
def test_off_terrain_points_are_named(t):
    bad = [[0.0, 0.0], [1.0, 1.0], [5.1, 0.3]]
    message = re.escape("point 2 at (5.1, 0.3) is off the terrain (x in [-2, 2], y in [-2, 2])")
    with pytest.raises(TerrainError, match=f"^{message}$"):
        t.height(bad)
    with pytest.raises(TerrainError, match=r"^point 0 at \(-2\.0000001, 0, 1\) is off"):
        t.surface([-2.0000001, 0.0, 1.0])


def test_bad_query_points():
    t = rt.flat()
    with pytest.raises(TerrainError, match=r"^point 1 at \(nan, 1\) is not finite$"):
        t.height([[0.0, 0.0], [np.nan, 1.0]])
    with pytest.raises(TerrainError, match=r"^point 0 at \(0, 0, inf\) is not finite$"):
        t.surface([0.0, 0.0, np.inf])
    with pytest.raises(TerrainError, match=r"shape \(4,\)"):
        t.height([1.0, 2.0, 3.0, 4.0])
    with pytest.raises(TerrainError, match=r"shape \(2, 2, 2\)"):
        t.height(np.zeros((2, 2, 2)))
    with pytest.raises(TerrainError, match="must be numbers"):
        t.height("here")


def test_shapes():
    t = rt.slope(10.0)
    h = t.height([0.5, 0.1])
    assert type(h) is float and math.isclose(h, 0.5 * math.tan(math.radians(10)), abs_tol=HEIGHT_TOL)
    assert t.normal([0.5, 0.1]).shape == (3,) and t.normal([0.5, 0.1, 0.0]).shape == (3,)
    s = t.surface([0.5, 0.1])
    assert s.points.shape == (3,) and s.normals.shape == (3,) and s.faces.shape == ()
    p = patch_points(4.0, 0, 5)
    for q in (p, np.column_stack([p, np.zeros(len(p))])):
        assert t.height(q).shape == (len(p),) and t.normal(q).shape == (len(p), 3)
        s = t.surface(q)
        assert s.points.shape == (len(p), 3) and s.normals.shape == (len(p), 3) and s.faces.shape == (len(p),)
    assert t.height(np.zeros((0, 2))).shape == (0,) and t.normal(np.zeros((0, 3))).shape == (0, 3)
    assert t.bounds.shape == (2, 3)


def test_results_are_immutable():
    t = rt.flat()
    s = t.surface([[0.0, 0.0]])
    for a in (s.points, s.normals, s.faces, t.bounds):
        with pytest.raises(ValueError, match="read-only"):
            a[...] = 0
    with pytest.raises(dataclasses.FrozenInstanceError):
        t.spec = "slope:10"  # type: ignore[misc]
    assert issubclass(TerrainError, StanceError) and issubclass(TerrainError, ValueError)
