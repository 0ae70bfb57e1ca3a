"""The 3D view (robots.view): the robot's visual geometry placed where Pinocchio puts it, in the
meshcat scene, the HTML page's commands and the .glb; bad geometry still giving a page; and the
page itself opened from a file URL in a headless Chromium (software WebGL), whose console must stay
clean and whose canvas must show the robot where the camera projects it.

One robot (solo12, flat ground) and one page keep this file to a few seconds plus the browser's.
"""

from __future__ import annotations

import base64
import io
import json
import os
import re

import numpy as np
import pytest
import trimesh

import robots
from robots.cli import EXIT_BAD_INPUT, main
from robots.scene import COM_RGBA
from robots.view import LAYERS, View, view

PLACEMENT_TOL = 1e-9  # m: the placements are Pinocchio's own numbers, passed through in float64
WIDTH, HEIGHT = 960, 600


@pytest.fixture(scope="module")
def solo():
    """solo12 in its standing pose on flat ground, its analysis and view, and a fresh
    example-robot-data load of the same robot for independent placements."""
    import example_robot_data

    body = robots.lump("solo12")
    report = robots.analyse(body)
    fresh = example_robot_data.load("solo12")
    return {"body": body, "report": report, "view": report.view(), "fresh": fresh}


def _expected_placements(fresh, q) -> dict[str, np.ndarray]:
    """Each visual geometry's world placement by Pinocchio's updateGeometryPlacements, checked
    against the joint placement times the geometry's placement in its joint."""
    import pinocchio as pin

    model, vm = fresh.model, fresh.visual_model
    data, gdata = model.createData(), vm.createData()
    pin.forwardKinematics(model, data, q)
    pin.updateGeometryPlacements(model, data, vm, gdata)
    out = {}
    for i, g in enumerate(vm.geometryObjects):
        by_joint = (data.oMi[g.parentJoint] * g.placement).homogeneous
        assert np.abs(gdata.oMg[i].homogeneous - by_joint).max() <= PLACEMENT_TOL
        out[g.name] = np.array(gdata.oMg[i].homogeneous)
    return out


def _page_commands(html: str) -> list[dict]:
    """The meshcat commands embedded in a page, decoded."""
    import umsgpack

    blob = re.search(r'<script id="stancelab-scene" type="application/json">(.*?)</script>', html, re.S)
    data = json.loads(blob.group(1))
    return [umsgpack.unpackb(base64.b64decode(c)) for c in data["commands"]]


def test_one_node_per_visual_geometry_at_its_placement(solo):
    v, fresh = solo["view"], solo["fresh"]
    expected = _expected_placements(fresh, solo["body"].q)
    nodes = v.layer("robot")
    assert v.robot.source == "visual" and v.notes == ()
    assert [n.path for n in nodes] == [f"robot/{g.name}" for g in fresh.visual_model.geometryObjects]
    for node, g in zip(nodes, fresh.visual_model.geometryObjects, strict=True):
        assert np.abs(node.placement - expected[g.name]).max() <= PLACEMENT_TOL, g.name
        # the mesh is the geometry Pinocchio loaded (scaled), in the geometry's own frame
        assert np.array_equal(np.asarray(node.mesh.vertices), np.asarray(g.geometry.vertices())), g.name
        assert len(node.mesh.faces) == g.geometry.num_tris
    # the page carries the same scene: one set_object per node, each robot part's transform = oMg
    commands = _page_commands(v.html())
    objects = [c["path"] for c in commands if c["type"] == "set_object"]
    assert objects == [f"/meshcat/{p}" for p in v.paths]
    transforms = {c["path"]: np.array(c["matrix"]).reshape(4, 4).T
                  for c in commands if c["type"] == "set_transform"}
    for g in fresh.visual_model.geometryObjects:
        T = transforms[f"/meshcat/robot/{g.name}"]
        assert np.abs(T - expected[g.name]).max() <= PLACEMENT_TOL, g.name


def test_glb_has_the_robot_at_its_placements(solo, tmp_path):
    v, fresh = solo["view"], solo["fresh"]
    expected = _expected_placements(fresh, solo["body"].q)
    _, glb = solo["report"].save_pictures(tmp_path / "solo", robot=v.robot)
    loaded = trimesh.load(glb, force="scene")
    names = set(loaded.graph.nodes_geometry)
    assert {"terrain", "com", "prism", "contact 0", "cone 3"} <= names
    for g in fresh.visual_model.geometryObjects:
        T, geom = loaded.graph[f"robot {g.name}"]
        assert np.abs(T - expected[g.name]).max() <= PLACEMENT_TOL, g.name
        assert len(loaded.geometry[geom].faces) == g.geometry.num_tris
    assert len([n for n in names if n.startswith("robot ")]) == fresh.visual_model.ngeoms


def test_title_layers_and_scene_contents(solo):
    v, report = solo["view"], solo["report"]
    assert v.title == "solo12 on flat:0, mu 0.6, exact cones: balanced" and report.inside is True
    assert {n.layer for n in v.nodes} == set(LAYERS)
    assert len(v.layer("contacts")) == len(v.layer("cones")) == len(report.body.stance) == 4
    paths = set(v.paths)
    assert {"com/com", "com/plumb line", "region/prism", "region/at com height"} <= paths
    # the plumb line runs from the CoM down to the ground under it
    line = next(n for n in v.nodes if n.path == "com/plumb line").world_vertices()
    com = report.body.com
    assert np.allclose(line[:, :2].mean(axis=0), com[:2], atol=1e-9)
    assert line[:, 2].max() == pytest.approx(com[2], abs=1e-9)
    assert line[:, 2].min() == pytest.approx(0.0, abs=1e-9)
    # the region's slice sits at the CoM's height and is the region (inner bound) there
    cut = next(n for n in v.nodes if n.path == "region/at com height").world_vertices()
    assert np.all(np.abs(cut[:, 2] - com[2]) <= 0.02 / 20 + 1e-12)
    inner = report.region.inner.vertices
    assert np.allclose(np.sort(cut[:, :2], axis=0)[[0, -1]], np.sort(inner, axis=0)[[0, -1]], atol=1e-9)
    page = v.html()
    assert f"<title>{v.title}</title>" in page
    for layer in LAYERS:
        assert f'data-layer="{layer}"' in page
    assert "<link" not in page.split("<script>", 1)[0]  # no stylesheet to fetch (the browser test checks all)
    # a notebook shows the page inline, escaped into an iframe
    inline = v._repr_html_()
    assert inline.startswith('<iframe srcdoc="&lt;!DOCTYPE html&gt;')
    assert '"' not in inline[len('<iframe srcdoc="'):inline.rindex('" style=')]


def _without_meshes(vm, names):
    """A copy of a visual model whose named geometries lost their triangles and point at mesh
    files that do not exist."""
    import coal
    import pinocchio as pin

    out = pin.GeometryModel()
    for g in vm.geometryObjects:
        if g.name in names:
            g = pin.GeometryObject(g.name, g.parentJoint, g.parentFrame, g.placement, coal.BVHModelOBBRSS(),
                                   "/nonexistent/meshes/" + g.name + ".stl")
        out.addGeometryObject(g)
    return out


def test_bad_geometry_still_gives_a_page(solo):
    report, fresh = solo["report"], solo["fresh"]
    vm, cm = fresh.visual_model, fresh.collision_model
    lost = [vm.geometryObjects[1].name, vm.geometryObjects[5].name]
    # missing mesh files: those parts become axis markers at their placements, and a note names them
    v = view(report, visual_model=_without_meshes(vm, lost), collision_model=cm)
    markers = [p for p in v.robot.parts if p.source == "marker"]
    assert [p.name for p in markers] == lost and len(v.layer("robot")) == vm.ngeoms
    assert any(all(n in note for n in lost) for note in v.notes)
    # every mesh missing: the collision model is drawn instead
    every = [g.name for g in vm.geometryObjects]
    v = view(report, visual_model=_without_meshes(vm, every), collision_model=cm)
    assert v.robot.source == "collision" and len(v.layer("robot")) == cm.ngeoms
    assert any("collision geometry" in n for n in v.notes)
    # no visual model at all
    v = view(report, collision_model=cm)
    assert v.robot.source == "collision" and "no visual model" in v.notes
    # a model that is not in the catalog, with no geometry: its kinematic tree, and a note on the page
    body = robots.lump(fresh.model, q=report.body.q, contact_frames=report.body.contact_frames, place=False)
    v = robots.analyse(body).view()
    assert v.robot.source == "frames" and v.layer("robot")
    note = next(n for n in v.notes if "kinematic tree" in n)
    assert note in v.html()
    # a geometry model that does not fit the robot (joint indices beyond it): kinematic tree, a note
    import pinocchio as pin

    odd = pin.GeometryModel()
    odd.addGeometryObject(pin.GeometryObject("stray", 99, pin.SE3.Identity(), vm.geometryObjects[0].geometry))
    v = view(report, visual_model=odd)
    assert v.robot.source == "frames" and any("could not be placed" in n for n in v.notes)


class _Box3D:
    """A stand-in for a 3D region (a robust polytope): a box of CoM positions."""

    def __init__(self, lo, hi):
        self.lo, self.hi = np.asarray(lo, float), np.asarray(hi, float)

    def to_trimesh(self):
        return trimesh.creation.box(bounds=[self.lo, self.hi])

    def contains(self, points):
        p = np.atleast_2d(points)
        return np.all((p >= self.lo) & (p <= self.hi), axis=1)


def test_region_hook_draws_a_polytope_and_its_slice(solo):
    report = solo["report"]
    com = report.body.com
    half = np.array([0.05, 0.04, 0.1])
    box = _Box3D(com - half, com + half)
    v = view(report, region=box, visual_model=solo["fresh"].visual_model)
    paths = set(v.paths)
    assert "region/polytope" in paths and "region/prism" not in paths
    cut = next(n for n in v.nodes if n.path == "region/at com height").world_vertices()
    assert np.allclose(cut[:, :2].min(axis=0), box.lo[:2], atol=1e-9)
    assert np.allclose(cut[:, :2].max(axis=0), box.hi[:2], atol=1e-9)
    assert v.title.endswith(": balanced; the CoM is inside the region drawn")
    outside = _Box3D(com + 2 * half, com + 4 * half)  # the CoM is not in it
    v = view(report, region=outside, visual_model=solo["fresh"].visual_model)
    assert v.title.endswith("the CoM is outside the region drawn")
    assert next(n for n in v.nodes if n.path == "com/com").rgba == COM_RGBA[-1]
    broken = type("Broken", (), {"to_trimesh": lambda self: 1 / 0,
                                 "contains": lambda self, p: np.array([True])})()
    v = view(report, region=broken, visual_model=solo["fresh"].visual_model)
    assert any("region could not be drawn" in n for n in v.notes) and "region/polytope" not in v.paths


def test_cli_writes_the_page(tmp_path, capsys):
    page = tmp_path / "deep" / "solo.html"
    assert main(["analyse", "solo12", "--html", str(page), "--no-pictures"]) == 0
    assert f"wrote {page}" in capsys.readouterr().out
    text = page.read_text()
    assert "<title>solo12 on flat:0, mu 0.6, exact cones: balanced</title>" in text
    assert main(["analyse", "solo12", "--html", "/proc/no/such.html", "--no-pictures"]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert err.startswith("stancelab: error: --html /proc/no/such.html") and err.count("\n") == 1
    assert main(["analyse", "solo12", "--html", str(tmp_path), "--no-pictures"]) == EXIT_BAD_INPUT
    assert "cannot write it" in capsys.readouterr().err


def test_live_meshcat_server_holds_the_scene(solo):
    """View.show sends the scene to a meshcat server (started here, on 127.0.0.1); the server's
    own static page then holds one object per view node at the same paths."""
    import warnings

    import umsgpack

    with warnings.catch_warnings():  # meshcat 0.3.2 imports pyzmq's deprecated zmq.eventloop.ioloop
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat

    v = solo["view"]
    vis = meshcat.Visualizer()
    try:
        assert v.show(vis) is vis
        page = vis.static_html()
    finally:
        vis.window.server_proc.kill()
        vis.window.server_proc.wait()
    commands = [umsgpack.unpackb(base64.b64decode(b)) for b in re.findall(r'base64,([A-Za-z0-9+/=]+)"', page)]
    objects = sorted(c["path"] for c in commands
                     if c["type"] == "set_object" and c["path"].startswith("/meshcat/"))
    assert objects == sorted(f"/meshcat/{p}" for p in v.paths)


# ----------------------------------------------------------------------------------- the browser
def _png(data: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB")).astype(int)


def _robot_mask(v: View, width: int, height: int) -> np.ndarray:
    """Where the robot's triangles project with the view's camera, rasterised independently of
    the browser (PIL polygons): ``(height, width)`` booleans."""
    from PIL import Image, ImageDraw

    image = Image.new("1", (width, height), 0)
    draw = ImageDraw.Draw(image)
    for node in v.layer("robot"):
        px, front = v.camera.project(node.world_vertices(), width, height)
        faces = np.asarray(node.mesh.faces)
        for tri in faces[np.all(front[faces], axis=1)]:
            draw.polygon([tuple(px[i]) for i in tri], fill=1)
    return np.asarray(image, dtype=bool)


def _magenta(rgb: np.ndarray) -> np.ndarray:
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return (r > g + 40) & (b > g + 40)


def test_page_in_headless_chromium(solo, tmp_path):
    from chromium import Chromium, find_chromium
    from scipy import ndimage

    exe = find_chromium()
    if exe is None and os.environ.get("STANCELAB_REQUIRE_CHROMIUM"):  # .ci/run: the check must run
        pytest.fail("no Chromium found, and $STANCELAB_REQUIRE_CHROMIUM is set")
    if exe is None:
        pytest.skip("no Chromium found: install Debian's chromium package (or set $CHROMIUM) to open the "
                    "HTML view in a headless browser")
    v = solo["view"]
    page = v.save(tmp_path / "solo12.html")
    with Chromium(exe, WIDTH, HEIGHT) as browser:
        browser.open(page.resolve().as_uri(), "window.stancelab && window.stancelab.ready")

        def capture() -> np.ndarray:
            browser.frames(2)
            return _png(base64.b64decode(browser.evaluate("window.stancelab.capture()").split(",", 1)[1]))

        def switch(layer: str) -> None:  # the page's own layer switch, clicked
            browser.evaluate(f'document.querySelector("input[data-layer={layer}]").click(), true')

        shot = browser.screenshot()
        canvas = capture()
        camera = browser.evaluate("window.stancelab.camera()")
        title = browser.evaluate("document.title")
        # the robot alone on its terrain, then in one known colour (meshcat's colour property),
        # then switched off too
        for layer in ("contacts", "cones", "com", "region"):
            switch(layer)
        alone = capture()
        browser.evaluate('viewer.set_property(["meshcat", "robot"], "color", [1, 0, 1, 1]), true')
        recoloured = capture()
        switch("robot")
        hidden = capture()
        # the console is watched: a message logged now must be seen
        browser.evaluate('console.error("stancelab probe"), true')
        browser.frames(1)
        messages = list(browser.messages)
        requests = list(browser.requests)
    if os.environ.get("STANCELAB_VIEW_SCREENSHOT"):  # how the README's picture is made
        with open(os.environ["STANCELAB_VIEW_SCREENSHOT"], "wb") as f:
            f.write(shot)
    assert ("console", "error", "stancelab probe") in messages
    bad = [m for m in messages if m[1] in ("error", "assert") and m[2] != "stancelab probe"]
    assert bad == [], bad
    assert title == v.title
    # nothing fetched from a network: the page's own file, and nothing but file and data URLs
    assert page.resolve().as_uri() in requests
    assert all(u.startswith(("file:", "data:", "about:", "blob:")) for u in requests), requests
    # the browser's camera is the one the view set: the same matrices (three.js keeps them in
    # double precision; orbit controls rebuild the view matrix from position and target)
    assert (camera["width"], camera["height"]) == (WIDTH, HEIGHT)
    three = np.diag([1.0, 1.0, 1.0, 1.0])
    three[1:3, 1:3] = [[0.0, 1.0], [-1.0, 0.0]]  # meshcat's three.js world: (x, z, -y)
    view_matrix = np.array(camera["view"]).reshape(4, 4).T @ three
    assert np.abs(view_matrix - v.camera.view_matrix()).max() <= 1e-12
    assert np.abs(np.array(camera["projection"]).reshape(4, 4).T
                  - v.camera.projection_matrix(WIDTH / HEIGHT)).max() <= 1e-12
    # not blank: the page and the canvas have structure
    assert _png(shot).shape == (HEIGHT, WIDTH, 3) and _png(shot).std() > 20 and canvas.std() > 20
    # the robot's colour is where the robot projects, and nowhere else
    mask = _robot_mask(v, WIDTH, HEIGHT)
    assert mask.sum() > 0.02 * mask.size  # the robot fills a good part of the view
    core = ndimage.binary_erosion(mask, iterations=2)
    halo = ndimage.binary_dilation(mask, iterations=2)
    colour = _magenta(recoloured)
    assert colour[core].mean() >= 0.98, colour[core].mean()
    assert colour[~halo].mean() <= 0.002, colour[~halo].mean()
    assert not _magenta(canvas)[core].any() and not _magenta(alone)[core].any()  # solo12's own colour is grey
    # the other layers' switches took their meshes away (the cones, the prism, ... changed pixels off
    # the robot), and the robot's took the robot away
    assert (np.abs(canvas - alone).sum(axis=-1) > 30)[~halo].mean() > 0.01
    assert not _magenta(hidden)[halo].any()
    assert np.abs(hidden - alone)[core].sum(axis=-1).mean() > 10
