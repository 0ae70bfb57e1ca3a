"""The self-contained HTML page of a :class:`robots.view.View`: meshcat's viewer inlined, the
scene's meshcat commands (msgpack, base64) applied in order when the page loads, the camera set,
and a panel with the title, the notes and one switch per layer.

When the scene is drawn the page sets ``window.stancelab.ready``; ``window.stancelab.camera()``
returns the camera's projection and view matrices (three.js, column-major) and
``window.stancelab.capture()`` the canvas as a PNG data URL (what a test reads back).
"""

from __future__ import annotations

import html
import json

_SCRIPT = """
(function () {
  const scene = JSON.parse(document.getElementById("stancelab-scene").textContent);
  const viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
  window.viewer = viewer;
  for (const blob of scene.commands) {  // in order: an object before its transform
    const text = atob(blob);
    const bytes = new Uint8Array(text.length);
    for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
    viewer.handle_command_bytearray(bytes);
  }
  const cam = scene.camera;
  viewer.camera.fov = cam.fov;
  viewer.camera.near = cam.near;
  viewer.camera.far = cam.far;
  viewer.camera.position.set(cam.position[0], cam.position[1], cam.position[2]);
  viewer.controls.target.set(cam.target[0], cam.target[1], cam.target[2]);
  viewer.controls.update();
  viewer.set_3d_pane_size();
  for (const box of document.querySelectorAll("#stancelab-panel input[data-layer]")) {
    box.addEventListener("change", () => {
      viewer.set_property(["meshcat", box.dataset.layer], "visible", box.checked);
      viewer.set_dirty();
    });
  }
  viewer.render();
  window.stancelab = {
    ready: true,
    layers: scene.layers,
    camera: () => {
      viewer.camera.updateMatrixWorld(true);
      return {projection: Array.from(viewer.camera.projectionMatrix.elements),
              view: Array.from(viewer.camera.matrixWorldInverse.elements),
              width: viewer.renderer.domElement.width, height: viewer.renderer.domElement.height};
    },
    capture: () => viewer.capture_image(),
  };
})();
"""

_STYLE = """
body { margin: 0; font-family: sans-serif; }
#meshcat-pane { width: 100vw; height: 100vh; overflow: hidden; }
#stancelab-panel { position: absolute; left: 8px; top: 8px; max-width: 42em; padding: 6px 10px;
  background: rgba(255, 255, 255, 0.85); border-radius: 4px; font-size: 13px; }
#stancelab-panel h1 { font-size: 14px; margin: 0 0 4px 0; }
#stancelab-panel ul { margin: 2px 0 4px 1.2em; padding: 0; color: #8a4b00; }
#stancelab-panel label { margin-right: 0.8em; white-space: nowrap; }
"""


def page(title: str, notes: tuple[str, ...], data: dict, javascript: str) -> str:
    """The page: ``title``, ``notes``, ``data`` (``commands``, ``layers``, ``camera``, JSON-ready)
    and the viewer's ``javascript`` (meshcat's ``main.min.js``)."""
    if "</script" in javascript.lower():
        raise ValueError("the viewer's JavaScript contains '</script': it cannot be inlined")
    esc = html.escape
    note_items = "".join(f"<li>{esc(n)}</li>" for n in notes)
    switches = "".join(f'<label><input type="checkbox" data-layer="{esc(name)}" checked> {esc(name)}</label>'
                       for name in data["layers"])
    # inside <script>, "</" would end the element: JSON allows escaping the slash
    blob = json.dumps(data).replace("</", "<\\/")
    return (
        "<!DOCTYPE html>\n<html>\n<head>\n<meta charset=\"utf-8\">\n"
        f"<title>{esc(title)}</title>\n<style>{_STYLE}</style>\n</head>\n<body>\n"
        '<div id="meshcat-pane"></div>\n'
        f'<div id="stancelab-panel"><h1>{esc(title)}</h1>'
        + (f'<ul class="notes">{note_items}</ul>' if notes else "")
        + f'<div class="layers">layers: {switches}</div></div>\n'
        f"<script>\n{javascript}\n</script>\n"
        f'<script id="stancelab-scene" type="application/json">{blob}</script>\n'
        f"<script>{_SCRIPT}</script>\n</body>\n</html>\n"
    )


__all__ = ["page"]
