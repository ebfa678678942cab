"""The server-less 3D view inside a notebook: meshcat's own viewer running in the cell's output, fed over the widget channel.

``MeshcatView(window)`` is an anywidget. Its front-end half builds a ``MeshCat.Viewer`` (the three.js
viewer meshcat's server pages use) in the output area and applies the scene's commands to it, the same
msgpack bytes ``StaticWindow`` records. Nothing is served: no process, no port, no URL to resolve, so the
view works wherever widgets work (JupyterLab, Notebook 7, VS Code, Colab with its custom widget manager).

How the bytes travel (all as binary buffers of custom widget messages):

1. A view that appears asks the kernel for the scene (``{"type": "hello"}``); the first view on a page
   also asks for the viewer bundle (``meshcat.viewer_assets_path()/dist/main.min.js``, about 0.85 MB).
2. The kernel answers with the bundle if asked, then the scene as it stands: every node's object,
   properties, transform and animation, in the order of meshcat's static page.
3. After that every command the scene sends reaches the view as it is sent: moving a slider sends a few
   transforms, a shot sends its animation. The view is updated in place, never rebuilt.

The bundle is evaluated once per browser page and kept on ``window``, and it is never part of the
widget's state, so a saved notebook holds no copy of it: a view restored from a saved notebook without
its kernel says "run the cell" instead (the notebook tooling stores a PNG snapshot beside it).
"""

from __future__ import annotations

import weakref
from pathlib import Path

import anywidget
import traitlets

from .windows import _meshcat

_ESM = r"""
const BUNDLE_KEY = "__basketbro_meshcat_viewer";

function bytes(buffer) {
  if (buffer instanceof Uint8Array) return buffer;
  if (buffer instanceof ArrayBuffer) return new Uint8Array(buffer);
  return new Uint8Array(buffer.buffer, buffer.byteOffset, buffer.byteLength);
}

// meshcat's bundle is UMD: evaluated with a local `module`, it exports MeshCat there (no global define/require).
function evaluate(source) {
  const module = { exports: {} };
  new Function("module", "exports", "define", source)(module, module.exports, undefined);
  return module.exports;
}

function render({ model, el }) {
  const height = model.get("height");
  el.classList.add("basketbro-meshcat-view");
  const frame = document.createElement("div");
  frame.style.cssText = `position: relative; width: 100%; height: ${height}px; overflow: hidden; background: #ececee`;
  const pane = document.createElement("div");
  pane.className = "basketbro-meshcat-pane";
  pane.style.cssText = "width: 100%; height: 100%";
  const notice = document.createElement("div");
  notice.className = "basketbro-meshcat-notice";
  notice.style.cssText = "position: absolute; left: 12px; top: 12px; color: #555; font: 13px sans-serif";
  notice.textContent = "3D view: waiting for the kernel (run this cell to start it).";
  frame.append(pane, notice);
  const caption = document.createElement("div");
  caption.style.cssText = "font-size: smaller; color: #555";
  caption.textContent = model.get("caption");
  el.append(frame, caption);

  const id = Math.random().toString(36).slice(2);
  let viewer = null;
  let alive = true;
  const waiting = [];

  function apply(buffers) {
    for (const buffer of buffers) viewer.handle_command_bytearray(bytes(buffer));
  }

  function start(MeshCat) {
    if (!alive || viewer) return;
    viewer = new MeshCat.Viewer(pane, false);
    const resize = MeshCat.Viewer.prototype.set_3d_pane_size;
    viewer.set_3d_pane_size = (w, h) => resize.call(viewer, w || pane.clientWidth || 600, h || pane.clientHeight || height);
    const animate = MeshCat.Viewer.prototype.animate;
    viewer.animate = () => { if (alive) animate.call(viewer); };
    viewer.animate();
    new ResizeObserver(() => viewer && viewer.set_3d_pane_size()).observe(pane);
    notice.remove();
    for (const buffers of waiting.splice(0)) apply(buffers);
  }

  function onMessage(message, buffers) {
    if (message.type === "bundle") {
      const pending = window[BUNDLE_KEY];
      const source = new TextDecoder().decode(bytes(buffers[0]));
      const MeshCat = evaluate(source);
      window[BUNDLE_KEY] = MeshCat;
      if (pending && pending.resolve) pending.resolve(MeshCat);
      return;
    }
    if (message.type === "scene" && message.view !== id) return;
    if (message.type !== "scene" && message.type !== "commands") return;
    if (viewer) apply(buffers); else waiting.push(buffers);
  }
  model.on("msg:custom", onMessage);

  // Every view that finds no evaluated bundle asks for it: a page restored without a kernel may have asked in vain.
  let loaded = window[BUNDLE_KEY];
  const needBundle = !(loaded && loaded.Viewer);
  if (!loaded) {
    let resolve;
    loaded = new Promise((r) => { resolve = r; });
    loaded.resolve = resolve;
    window[BUNDLE_KEY] = loaded;
  }
  Promise.resolve(loaded).then(start);
  model.send({ type: "hello", view: id, bundle: needBundle });

  return () => {
    alive = false;
    model.off("msg:custom", onMessage);
    if (viewer) {
      viewer.renderer.dispose();
      viewer.renderer.forceContextLoss();
      viewer = null;
    }
  };
}

export default { render };
"""


def _enable_colab_widgets():
    """In Colab, turn on its manager for third-party widgets (once; elsewhere nothing happens)."""
    import sys

    if "google.colab" in sys.modules and not getattr(_enable_colab_widgets, "done", False):
        from google.colab import output  # only importable inside Colab

        output.enable_custom_widget_manager()
        _enable_colab_widgets.done = True


def viewer_bundle() -> bytes:
    """The meshcat viewer's JavaScript bundle (three.js and the viewer, about 0.85 MB)."""
    return Path(_meshcat().viewer_assets_path(), "dist", "main.min.js").read_bytes()


class MeshcatView(anywidget.AnyWidget):
    """A meshcat view in a notebook cell, fed by a ``StaticWindow``'s commands (see the module docstring).

    ``window`` is the ``StaticWindow`` the scene draws into; ``height`` the view's height in pixels.
    ``sent`` counts the commands forwarded to the front end after the first view appeared.
    ``MeshcatView.views`` maps the widget id of every open view to it (the notebook tooling snapshots them).
    """

    views = weakref.WeakValueDictionary()

    _esm = _ESM
    height = traitlets.Int(420).tag(sync=True)
    caption = traitlets.Unicode("").tag(sync=True)

    def __init__(self, window, *, height=420, caption="3D view (meshcat, in this notebook: drag to orbit, scroll to zoom)"):
        _enable_colab_widgets()
        super().__init__(height=int(height), caption=caption)
        self.window = window
        self.sent = 0
        self._shown = False
        window.listeners.append(self._forward)
        self.on_msg(self._on_message)
        self._id = self.model_id
        MeshcatView.views[self._id] = self

    def close(self):
        MeshcatView.views.pop(self._id, None)
        if self._forward in self.window.listeners:
            self.window.listeners.remove(self._forward)
        super().close()

    def __repr__(self):
        # The text a saved notebook shows where widgets do not render: no memory address.
        return "MeshcatView(the 3D view: run the cell to see it)"

    def _on_message(self, _widget, content, _buffers):
        if not isinstance(content, dict) or content.get("type") != "hello":
            return
        if content.get("bundle"):
            self.send({"type": "bundle"}, buffers=[viewer_bundle()])
        self.send({"type": "scene", "view": content.get("view")}, buffers=self.window.scene_commands())
        self._shown = True

    def _forward(self, packed: bytes):
        if self._shown:
            self.send({"type": "commands"}, buffers=[packed])
            self.sent += 1
