"""Pictures of stances: the top view (robots.plot) and the 3D scene / glTF export (robots.scene).

Stances are built by hand so that every region shape appears: a bounded triangle, an unbounded
wedge and the whole plane (contacts on two facing walls), empty (one contact tilted past its
friction angle), a point (one flat contact) and a segment (two). Exact-cone sections come from one
module-scoped fixture, since the first exact solve compiles numba kernels.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")  # before pyplot: these tests never open a window

import matplotlib.image as mpimg
import matplotlib.pyplot as plt
import numpy as np
import pytest
import trimesh
from matplotlib.colors import to_rgba
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon as PolygonPatch

import stance3d
from robots.plot import (
    COM_COLOURS,
    cone_footprints,
    default_window,
    save_top_view,
    top_view,
)
from robots.scene import COM_RGBA, default_scene_window, export_glb, scene
from stance2d import ConvexPolygon
from stance3d import Stance, cross_section, support_polygon


def _stance(positions, normals, mu) -> Stance:
    return Stance.from_arrays(np.array(positions, float), np.array(normals, float), mu)


# a triangle of feet, one on a 17 deg slope and one slightly raised
TRIANGLE = _stance([[0, 0, 0], [0.4, 0, 0], [0.2, 0.3, 0.05]], [[0, 0, 1], [0, 0, 1], [0.3, 0, 1]],
                   [0.5, 0.6, 0.8])
# hands on two facing walls, grippy on the left and slippery on the right: a wedge opening to +x
WEDGE = _stance([[-0.5, -0.2, 1], [-0.5, 0.2, 1], [0.5, -0.2, 1], [0.5, 0.2, 1]],
                [[1, 0, 0.2], [1, 0, 0.2], [-1, 0, 0.2], [-1, 0, 0.2]], [0.5, 0.5, 0.05, 0.05])
# the same walls, all grippy: every CoM position balances
PLANE = _stance(WEDGE.positions, WEDGE.normals, 0.5)
# one contact tilted 57 deg with mu = 0.5 (27 deg cone): gravity is outside the cone
EMPTY = _stance([[0, 0, 0]], [[np.sin(1.0), 0, np.cos(1.0)]], 0.5)
POINT = _stance([[0.1, 0.2, 0]], [[0, 0, 1]], 0.5)
SEGMENT = _stance([[0, 0, 0], [0.4, 0.1, 0]], [[0, 0, 1], [0, 0, 1]], 0.5)

COM_IN = np.array([0.2, 0.1, 0.8])
COM_OUT = np.array([0.6, 0.3, 0.8])
TERRAIN = trimesh.creation.box(extents=[2.0, 2.0, 0.1]).apply_translation([0.2, 0.1, -0.05])


@pytest.fixture(scope="module")
def exact():
    """Exact-cone sections of the triangle, the wedge and the empty stance."""
    return {name: cross_section(st, friction="exact")
            for name, st in (("triangle", TRIANGLE), ("wedge", WEDGE), ("empty", EMPTY))}


@pytest.fixture(autouse=True)
def _no_figures_left():
    yield
    # the helpers build bare Figures, never pyplot ones: nothing may be left open
    assert plt.get_fignums() == []


def _by_gid(ax, gid: str) -> list:
    return [a for a in [*ax.lines, *ax.patches, *ax.texts] if a.get_gid() == gid]


def _legend_texts(ax) -> list[str]:
    return [t.get_text() for t in ax.get_legend().get_texts()]


def _limits(ax) -> np.ndarray:
    return np.array([*ax.get_xlim(), *ax.get_ylim()])


def _inside_view(ax, pts: np.ndarray) -> bool:
    x0, x1, y0, y1 = _limits(ax)
    p = np.atleast_2d(pts)[:, :2]
    return bool(np.all((p[:, 0] > x0) & (p[:, 0] < x1) & (p[:, 1] > y0) & (p[:, 1] < y1)))


def _undecided_point(region) -> np.ndarray:
    """A point in an ExactSection's band: an outer vertex (on certified half-planes, not past
    them), nudged towards the inner centroid until it is not outside."""
    c = region.inner.centroid
    for v in region.outer.vertices:
        if region.inner.distance(v) < 1e-9:
            continue
        for s in (0.0, 1e-12, 1e-10):
            p = (1 - s) * v + s * c
            if region.contains(p) == 0:
                return p
    raise AssertionError("no point found between inner and outer")


# ---------------------------------------------------------------------------------- sections used
def test_the_hand_built_stances_have_the_intended_shapes():
    assert cross_section(TRIANGLE).status == "polygon"
    wedge = cross_section(WEDGE)
    assert not wedge.is_bounded and len(wedge.vertices) == 4
    plane = cross_section(PLANE)
    assert not plane.is_bounded and len(plane.vertices) == 0
    assert cross_section(EMPTY).is_empty
    assert cross_section(POINT).status == "point"
    assert cross_section(SEGMENT).status == "segment"


# ---------------------------------------------------------------------------------- top view
def test_save_top_view_writes_a_readable_png(tmp_path):
    region = cross_section(TRIANGLE)
    out = save_top_view(tmp_path / "triangle.png", TRIANGLE, COM_IN, region, support_polygon(TRIANGLE),
                        title="triangle", labels=["LF", "RF", "LH"])
    assert out == tmp_path / "triangle.png" and out.stat().st_size > 10_000
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = mpimg.imread(out)
    assert img.ndim == 3 and img.shape[0] > 400 and img.shape[1] > 400
    assert float(img[..., :3].std()) > 0.05  # not a blank canvas


def test_top_view_draws_every_part_of_a_bounded_region():
    region = cross_section(TRIANGLE)
    ax = top_view(TRIANGLE, COM_IN, region, support_polygon(TRIANGLE), labels=["LF", "RF", "LH"],
                  title="triangle")
    k = len(TRIANGLE)
    (patch,) = _by_gid(ax, "region")
    assert isinstance(patch, PolygonPatch)
    np.testing.assert_allclose(patch.get_xy()[:3], region.vertices, atol=1e-12)
    (support,) = _by_gid(ax, "support polygon")
    assert support.get_linestyle() == "--" and len(support.get_xdata()) == k + 1  # closed outline
    (dots,) = _by_gid(ax, "contacts")
    np.testing.assert_allclose(np.column_stack(dots.get_data()), TRIANGLE.positions[:, :2])
    assert all(len(_by_gid(ax, f"cone {i}")) == 1 and len(_by_gid(ax, f"cone axis {i}")) == 1
               for i in range(k))
    assert [t.get_text() for t in ax.texts] == ["LF", "RF", "LH"]
    assert ax.get_title() == "triangle"
    texts = _legend_texts(ax)
    for expected in ("region (polygon)", "support polygon", "contacts", "CoM (inside)"):
        assert expected in texts
    assert sum(t.startswith("friction cones") for t in texts) == 1
    assert len(ax.lines) == 2 * k + 3  # cones, cone axes, support polygon, contacts, CoM
    ax.figure.canvas.draw()  # the whole figure renders


def test_cone_footprints_are_the_projected_cone_rims():
    h = 0.12
    ax = top_view(TRIANGLE, COM_IN, cross_section(TRIANGLE), None, cone_height=h)
    assert not _by_gid(ax, "support polygon")
    rims = []
    for i, (p, n) in enumerate(zip(TRIANGLE.positions, TRIANGLE.normals, strict=True)):
        (rim,) = _by_gid(ax, f"cone {i}")
        xy = np.column_stack(rim.get_data())
        np.testing.assert_allclose(xy[0], xy[-1])  # closed
        # a tilted normal shifts the footprint's centre by h n_xy
        np.testing.assert_allclose(xy[:-1].mean(axis=0), p[:2] + h * n[:2], atol=1e-12)
        (axis,) = _by_gid(ax, f"cone axis {i}")
        np.testing.assert_allclose(np.column_stack(axis.get_data()), [p[:2], p[:2] + h * n[:2]], atol=1e-15)
        rims.append(xy)
    np.testing.assert_allclose(np.array(rims), cone_footprints(TRIANGLE, h))
    # flat contact: a circle of radius h mu about the contact
    np.testing.assert_allclose(np.linalg.norm(rims[0] - TRIANGLE.positions[0, :2], axis=1), h * 0.5)
    # contact tilted by a about y: t2 = e_y, t1 tilted, so an ellipse of semi-axes h mu cos(a), h mu
    a = np.arctan(0.3)
    np.testing.assert_allclose(np.ptp(rims[2], axis=0), [2 * h * 0.8 * np.cos(a), 2 * h * 0.8], rtol=1e-3)


@pytest.mark.parametrize(("com", "verdict"), [(COM_IN, 1), (COM_OUT, -1)])
def test_com_marker_is_green_inside_and_red_outside(com, verdict):
    region = cross_section(TRIANGLE)
    assert bool(region.contains(com[:2])) == (verdict == 1)
    ax = top_view(TRIANGLE, com, region, support_polygon(TRIANGLE))
    (star,) = _by_gid(ax, "com")
    assert star.get_marker() == "*"
    assert to_rgba(star.get_color()) == to_rgba(COM_COLOURS[verdict])
    assert to_rgba(COM_COLOURS[1]) == to_rgba("tab:green") and to_rgba(COM_COLOURS[-1]) == to_rgba("tab:red")
    assert ("CoM (inside)" if verdict == 1 else "CoM (outside)") in _legend_texts(ax)
    assert _inside_view(ax, np.vstack([TRIANGLE.positions, com]))


def test_exact_section_shows_outer_and_inner_and_an_undecided_com(exact):
    region = exact["triangle"]
    ax = top_view(TRIANGLE, COM_IN, region, support_polygon(TRIANGLE))
    (outer,) = _by_gid(ax, "region outer")
    (inner,) = _by_gid(ax, "region inner")
    assert outer.get_alpha() < inner.get_alpha()  # the certified set is the stronger fill
    assert len(outer.get_xy()) >= len(region.outer.vertices)
    assert any("certified" in t for t in _legend_texts(ax))
    (star,) = _by_gid(ax, "com")
    assert to_rgba(star.get_color()) == to_rgba("tab:green")
    band = _undecided_point(region)
    ax = top_view(TRIANGLE, band, region, support_polygon(TRIANGLE))
    (star,) = _by_gid(ax, "com")
    assert to_rgba(star.get_color()) == to_rgba("tab:orange")
    assert "CoM (undecided)" in _legend_texts(ax)


@pytest.mark.parametrize("which", ["wedge", "plane", "wedge exact"])
def test_an_unbounded_region_is_clipped_to_a_finite_view(which, exact, tmp_path):
    st = PLANE if which == "plane" else WEDGE
    region = exact["wedge"] if which == "wedge exact" else cross_section(st)
    com = np.array([0.0, 0.0, 1.5])
    ax = top_view(st, com, region, support_polygon(st))
    lim = _limits(ax)
    assert np.all(np.isfinite(lim))
    assert lim[1] - lim[0] < 5.0 and lim[3] - lim[2] < 5.0  # the stance is 1 m across
    assert _inside_view(ax, np.vstack([st.positions, com]))
    patches = _by_gid(ax, "region outer" if which == "wedge exact" else "region")
    assert patches
    if which != "wedge exact":  # draw_polygon clips the unbounded set to the view
        xy = patches[0].get_xy()
        assert np.all(xy[:, 0] >= lim[0] - 1e-9) and np.all(xy[:, 0] <= lim[1] + 1e-9)
        assert np.all(xy[:, 1] >= lim[2] - 1e-9) and np.all(xy[:, 1] <= lim[3] + 1e-9)
    assert "region (unbounded)" in _legend_texts(ax) or "outer bound (unbounded)" in _legend_texts(ax)
    assert save_top_view(tmp_path / "u.png", st, com, region, support_polygon(st)).exists()


@pytest.mark.parametrize("friction", ["polyhedral", "exact"])
def test_an_empty_region_draws_nothing_and_says_so(friction, exact):
    region = exact["empty"] if friction == "exact" else cross_section(EMPTY)
    assert region.is_empty
    ax = top_view(EMPTY, [0.0, 0.0, 0.8], region, support_polygon(EMPTY), title="tilted")
    assert not ax.patches
    assert not any(_by_gid(ax, g) for g in ("region", "region outer", "region inner"))
    assert "region empty" in _legend_texts(ax)
    assert "region empty" in ax.get_title() and "tilted" in ax.get_title()
    (star,) = _by_gid(ax, "com")
    assert to_rgba(star.get_color()) == to_rgba("tab:red")
    assert _inside_view(ax, EMPTY.positions) and np.all(np.isfinite(_limits(ax)))


def test_point_and_segment_regions_are_a_marker_and_a_thick_line():
    point = cross_section(POINT)
    ax = top_view(POINT, [0.1, 0.2, 0.7], point, support_polygon(POINT))
    (mark,) = _by_gid(ax, "region")
    assert isinstance(mark, Line2D) and mark.get_marker() == "D"
    np.testing.assert_allclose(np.column_stack(mark.get_data()), point.vertices)
    assert "region (point)" in _legend_texts(ax)
    segment = cross_section(SEGMENT)
    ax = top_view(SEGMENT, [0.2, 0.05, 0.7], segment, support_polygon(SEGMENT))
    (line,) = _by_gid(ax, "region")
    assert isinstance(line, Line2D) and line.get_linewidth() >= 4
    np.testing.assert_allclose(np.column_stack(line.get_data()), segment.vertices)
    assert "region (segment)" in _legend_texts(ax)


def test_window_and_labels_are_honoured():
    region = cross_section(TRIANGLE)
    ax = top_view(TRIANGLE, COM_IN, region, support_polygon(TRIANGLE), window=(-1, 2, -0.5, 1.5))
    np.testing.assert_array_equal(_limits(ax), [-1, 2, -0.5, 1.5])
    w = default_window(TRIANGLE, COM_IN, region, support_polygon(TRIANGLE))
    assert w[0] < 0 < 0.4 < w[1] and w[2] < 0 < 0.3 < w[3]
    fig, own = plt.subplots()
    try:
        assert top_view(TRIANGLE, COM_IN, region, None, ax=own) is own
    finally:
        plt.close(fig)
    with pytest.raises(ValueError, match="labels"):
        top_view(TRIANGLE, COM_IN, region, None, labels=["only one"])
    with pytest.raises(ValueError, match="window"):
        top_view(TRIANGLE, COM_IN, region, None, window=(1, 0, 0, 1))


# ---------------------------------------------------------------------------------- 3D scene
def test_scene_has_the_named_nodes():
    sc = scene(TERRAIN, TRIANGLE, COM_IN, cross_section(TRIANGLE))
    expected = {"terrain", "com", "prism"} | {f"{kind} {i}" for kind in ("contact", "cone") for i in range(3)}
    assert set(sc.graph.nodes_geometry) == expected and set(sc.geometry) == expected
    for name in expected:  # geometry is stored in world coordinates
        np.testing.assert_array_equal(sc.graph[name][0], np.eye(4))
    np.testing.assert_allclose(sc.geometry["terrain"].vertices, TERRAIN.vertices)
    assert "terrain" not in scene(None, TRIANGLE, COM_IN, cross_section(TRIANGLE)).geometry
    empty = scene(None, EMPTY, [0.0, 0.0, 0.8], cross_section(EMPTY))
    assert set(empty.geometry) == {"contact 0", "cone 0", "com"}


@pytest.mark.parametrize("st", [TRIANGLE, WEDGE, EMPTY], ids=["triangle", "walls", "tilted"])
def test_cone_apex_at_the_contact_and_axis_along_the_normal(st):
    h = 0.15
    sc = scene(None, st, [0.0, 0.0, 1.5], cross_section(st), cone_height=h)
    for i, (p, n, mu) in enumerate(zip(st.positions, st.normals, st.mu, strict=True)):
        cone = sc.geometry[f"cone {i}"]
        v = cone.vertices
        depth = (v - p) @ n
        apex = v[np.argmin(depth)]
        np.testing.assert_allclose(apex, p, atol=1e-9)
        rim = v[depth > h / 2]
        np.testing.assert_allclose(depth[depth > h / 2], h, atol=1e-9)  # a flat base at length h
        centre = rim.mean(axis=0)
        axis = (centre - apex) / np.linalg.norm(centre - apex)
        np.testing.assert_allclose(axis, n, atol=1e-9)
        # half-angle atan(mu): the rim is a circle of radius h mu about the axis
        np.testing.assert_allclose(np.linalg.norm(rim - (p + h * n), axis=1)[1:], h * mu, atol=1e-9)
        assert cone.is_watertight and cone.volume > 0  # closed and wound outward
        np.testing.assert_allclose(cone.volume, np.pi * (h * mu) ** 2 * h / 3, rtol=0.01)
        np.testing.assert_allclose(sc.geometry[f"contact {i}"].centroid, p, atol=1e-9)


@pytest.mark.parametrize("friction", ["polyhedral", "exact"])
def test_prism_is_the_region_extruded(friction, exact):
    region = exact["triangle"] if friction == "exact" else cross_section(TRIANGLE)
    poly = region.inner if friction == "exact" else region
    sc = scene(TERRAIN, TRIANGLE, COM_IN, region)
    prism = sc.geometry["prism"]
    xy = prism.vertices[:, :2]
    assert np.all(poly.contains(xy, tol=1e-9))
    np.testing.assert_allclose(xy.min(axis=0), poly.vertices.min(axis=0), atol=1e-9)
    np.testing.assert_allclose(xy.max(axis=0), poly.vertices.max(axis=0), atol=1e-9)
    z_low, z_high = 0.0, COM_IN[2] * 1.2  # lowest contact at 0, 20% above the CoM's height
    np.testing.assert_allclose(np.unique(prism.vertices[:, 2]), [z_low, z_high], atol=1e-12)
    assert prism.is_watertight and prism.is_winding_consistent
    np.testing.assert_allclose(prism.volume, poly.area * (z_high - z_low), rtol=1e-9)
    assert prism.visual.material.alphaMode == "BLEND"
    top = scene(None, TRIANGLE, COM_IN, region, height=2.0).geometry["prism"]
    assert top.vertices[:, 2].max() == 2.0
    with pytest.raises(ValueError, match="height"):
        scene(None, TRIANGLE, COM_IN, region, height=-1.0)


@pytest.mark.parametrize("which", ["wedge", "plane", "wedge exact"])
def test_an_unbounded_prism_is_clipped_to_the_window(which, exact):
    st = PLANE if which == "plane" else WEDGE
    region = exact["wedge"] if which == "wedge exact" else cross_section(st)
    com = np.array([0.0, 0.0, 1.5])
    x0, x1, y0, y1 = default_scene_window(st)
    assert (x0, x1) == pytest.approx((-1.0, 1.0)) and (y0, y1) == pytest.approx((-0.7, 0.7))
    xy = scene(None, st, com, region).geometry["prism"].vertices[:, :2]
    inside = region.inner.contains(xy, tol=1e-9) if which == "wedge exact" else region.contains(xy, tol=1e-9)
    assert np.all(inside)
    assert np.all((xy[:, 0] >= x0 - 1e-9) & (xy[:, 0] <= x1 + 1e-9))
    assert np.all((xy[:, 1] >= y0 - 1e-9) & (xy[:, 1] <= y1 + 1e-9))
    assert xy[:, 0].max() == pytest.approx(x1, abs=1e-9)  # the wedge opens to +x: cut by the window
    if which == "plane":
        np.testing.assert_allclose([*xy.min(axis=0), *xy.max(axis=0)], [x0, y0, x1, y1], atol=1e-9)
    small = scene(None, st, com, region, window=(-0.1, 0.2, -0.1, 0.1)).geometry["prism"].vertices
    np.testing.assert_allclose([small[:, 0].max(), small[:, 1].min()], [0.2, -0.1], atol=1e-9)


def test_point_and_segment_prisms_are_thin_and_vertical():
    r = 0.02
    point = cross_section(POINT)
    rod = scene(None, POINT, [0.1, 0.2, 0.7], point, foot_radius=r).geometry["prism"]
    np.testing.assert_allclose(np.linalg.norm(rod.vertices[:, :2] - point.vertices[0], axis=1).max(), r / 4)
    np.testing.assert_allclose([rod.bounds[0, 2], rod.bounds[1, 2]], [0.0, 0.84], atol=1e-12)
    segment = cross_section(SEGMENT)
    slab = scene(None, SEGMENT, [0.2, 0.05, 0.7], segment, foot_radius=r).geometry["prism"]
    a, b = segment.vertices
    d = (b - a) / np.linalg.norm(b - a)
    rel = slab.vertices[:, :2] - a
    across = np.abs(rel @ np.array([-d[1], d[0]]))
    np.testing.assert_allclose(across, r / 4, atol=1e-12)
    np.testing.assert_allclose(np.sort(np.unique(np.round(rel @ d, 12))), [0.0, np.linalg.norm(b - a)],
                               atol=1e-12)
    assert slab.is_watertight and slab.volume > 0


@pytest.mark.parametrize(("com", "verdict"), [(COM_IN, 1), (COM_OUT, -1)])
def test_com_sphere_colour(com, verdict):
    sc = scene(None, TRIANGLE, com, cross_section(TRIANGLE))
    ball = sc.geometry["com"]
    np.testing.assert_allclose(ball.centroid, com, atol=1e-9)
    assert tuple(ball.visual.material.baseColorFactor) == COM_RGBA[verdict]
    assert COM_RGBA[1][1] > COM_RGBA[1][0] and COM_RGBA[-1][0] > COM_RGBA[-1][1]  # green, red


def test_com_sphere_is_orange_when_undecided(exact):
    region = exact["triangle"]
    band = _undecided_point(region)
    ball = scene(None, TRIANGLE, [*band, 0.8], region).geometry["com"]
    assert tuple(ball.visual.material.baseColorFactor) == COM_RGBA[0]


@pytest.mark.parametrize("stance", [TRIANGLE, WEDGE, EMPTY], ids=["triangle", "walls", "tilted"])
def test_glb_round_trips(stance, tmp_path):
    region = cross_section(stance)
    built = scene(TERRAIN, stance, [0.0, 0.0, 1.2], region)
    path = export_glb(tmp_path / "stance.glb", TERRAIN, stance, [0.0, 0.0, 1.2], region)
    assert path == tmp_path / "stance.glb" and path.read_bytes()[:4] == b"glTF"
    loaded = trimesh.load(path)
    assert isinstance(loaded, trimesh.Scene)
    assert len(loaded.geometry) == len(built.geometry)
    assert set(loaded.geometry) == set(built.geometry)
    for name, mesh in built.geometry.items():
        back = loaded.geometry[name]
        assert len(back.faces) == len(mesh.faces)
        np.testing.assert_allclose(back.bounds, mesh.bounds, atol=1e-6)  # glTF stores float32
    assert loaded.geometry["cone 0"].visual.material.alphaMode == "BLEND"


# ---------------------------------------------------------------------------------- top view extras
def test_polyhedral_cones_are_drawn_as_their_edge_polygons():
    h, edges = 0.1, 6
    ax = top_view(TRIANGLE, COM_IN, cross_section(TRIANGLE, edges=edges), None, cone_height=h, edges=edges)
    g, owner = TRIANGLE.generators(edges)
    for i, (p, n) in enumerate(zip(TRIANGLE.positions, TRIANGLE.normals, strict=True)):
        (rim,) = _by_gid(ax, f"cone {i}")
        xy = np.column_stack(rim.get_data())
        assert len(xy) == edges + 1  # an N-gon, closed; not a 64-point circle
        gi = g[owner == i] / (g[owner == i] @ n)[:, None]
        np.testing.assert_allclose(xy[:-1], p[:2] + h * gi[:, :2], atol=1e-15)
    assert any(t.startswith(f"friction cones, {edges} edges") for t in _legend_texts(ax))


def test_legend_is_beside_the_axes_so_it_covers_nothing():
    ax = top_view(TRIANGLE, COM_IN, cross_section(TRIANGLE), support_polygon(TRIANGLE))
    ax.figure.canvas.draw()
    legend = ax.get_legend().get_window_extent()
    assert legend.x0 >= ax.get_window_extent().x1  # so never over the CoM star (it used to be)


def test_margin_circle_and_uphill_arrow():
    region = cross_section(TRIANGLE)
    m = float(stance3d.polygon_margin(region, COM_IN[:2]))
    ax = top_view(TRIANGLE, COM_IN, region, None, margin=m, uphill=True)
    (circle,) = _by_gid(ax, "margin")
    xy = np.column_stack(circle.get_data())
    np.testing.assert_allclose(np.linalg.norm(xy - COM_IN[:2], axis=1), m, rtol=1e-12)
    assert f"CoM margin {m:.3g} m" in _legend_texts(ax)
    (arrow,) = _by_gid(ax, "uphill")
    # the mean normal tilts towards +x (one contact's normal (0.3, 0, 1)): the ground rises to -x
    d = np.subtract(arrow.xy, arrow.xyann)
    np.testing.assert_allclose(d / np.linalg.norm(d), [-1.0, 0.0], atol=1e-12)
    assert "uphill" in arrow.get_text()
    # flat ground (SEGMENT) has no uphill, and an empty region no margin circle
    ax = top_view(SEGMENT, [0.2, 0.05], cross_section(SEGMENT), None, margin=-np.inf, uphill=True)
    assert not _by_gid(ax, "uphill") and not _by_gid(ax, "margin")


def test_the_same_picture_gives_the_same_bytes(tmp_path):
    region = cross_section(TRIANGLE)
    a = save_top_view(tmp_path / "a.png", TRIANGLE, COM_IN, region, None, margin=0.05, uphill=True)
    b = save_top_view(tmp_path / "b.png", TRIANGLE, COM_IN, region, None, margin=0.05, uphill=True)
    assert a.read_bytes() == b.read_bytes()
    assert b"Matplotlib" not in a.read_bytes()  # no version stamp that changes with an upgrade


def test_analysis_pictures_use_the_interface_for_both_frictions(tmp_path, exact):
    # the drawing never asks a region's class: a polyhedral section is its own inner and outer
    poly = cross_section(TRIANGLE)
    assert poly.inner is poly and poly.outer is poly
    for region, n in ((poly, 1), (exact["triangle"], 2)):
        ax = top_view(TRIANGLE, COM_IN, region, None)
        assert len([a for a in ax.patches if str(a.get_gid()).startswith("region")]) == n


class _Region:
    """Only the shared region interface (no stance3d class): what the drawing and the analysis
    may use."""

    def __init__(self, inner, outer, status, rays=()):
        self.inner, self.outer, self.status = inner, outer, status
        self.rays = np.asarray(rays, dtype=float).reshape(-1, 2)
        self.is_empty, self.area = status == "empty", outer.area

    def contains(self, p):
        return 1 if self.inner.contains(p) else (-1 if not self.outer.contains(p) else 0)


def test_any_region_with_the_interface_is_drawn_and_measured():
    from robots.analyse import com_verdict, region_margin_bounds

    inner = cross_section(TRIANGLE)
    outer = inner.intersection(inner)  # a distinct object: a band of width 0
    region = _Region(inner, outer, "polygon")
    region.hausdorff_bound = 0.0
    ax = top_view(TRIANGLE, COM_IN, region, None)
    assert _by_gid(ax, "region outer") and _by_gid(ax, "region inner")
    assert com_verdict(region, COM_IN) == 1 and com_verdict(region, COM_OUT) == -1
    lo, hi = region_margin_bounds(region, COM_IN)
    assert lo == pytest.approx(stance3d.polygon_margin(inner, COM_IN[:2]), abs=1e-12) and hi >= lo - 1e-12
    plane = _Region(ConvexPolygon.plane(), ConvexPolygon.plane(), "unbounded",
                    np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]))
    assert region_margin_bounds(plane, COM_IN) == (np.inf, np.inf)
