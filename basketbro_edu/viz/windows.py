"""Where the scene is drawn: the meshcat windows behind ``Scene``, the choice between them, and the pages written.

A meshcat ``Visualizer`` sends its drawing commands to a *window*. Two windows stand behind one interface:

- ``"live"``: ``start_live_window()`` starts a meshcat server process (HTTP on 127.0.0.1 only) for class
  use. It is started through a small wrapper that exits as soon as its parent (the notebook kernel or the
  script) is gone, even when the parent was SIGKILLed; ``close()`` and interpreter exit terminate it.
- ``"static"``: ``StaticWindow`` records every command in-process into a ``meshcat.servers.tree.SceneTree``
  and writes the same standalone page the server's ``static_html`` gives: the viewer bundle inlined and
  each command as base64 data. No subprocess, no socket, no port.
- ``"auto"`` (default): ``$BASKETBRO_VIEWER`` (``live`` or ``static``) if set; else static under the test
  suite (``BASKETBRO_UNDER_TEST=1``) and in hosted notebooks whose browser cannot reach the kernel's
  localhost (Colab, JupyterHub, Binder, Kaggle); else live (``Scene`` falls back to static if the server
  does not start).
"""

from __future__ import annotations

import atexit
import base64
import os
import subprocess
import sys
import warnings
from pathlib import Path

from .._checks import as_choice
from . import _shown

BACKENDS = ("auto", "live", "static")


def _meshcat():
    """Import meshcat (once) without its ``zmq.eventloop.ioloop`` DeprecationWarning (upstream #136)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="zmq.eventloop.ioloop is deprecated")
        import meshcat
        import meshcat.animation
        import meshcat.geometry
        import meshcat.servers.tree
    return meshcat



# -- the server-less backend -----------------------------------------------------------------------


def _create_command(data: bytes) -> str:
    """One recorded command as the page's JavaScript (the format of meshcat's own static page)."""
    return (
        '\nfetch("data:application/octet-binary;base64,' + base64.b64encode(data).decode("ascii") + '")\n'
        "    .then(res => res.arrayBuffer())\n"
        "    .then(buffer => viewer.handle_command_bytearray(new Uint8Array(buffer)));\n"
    )


_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title>
<style>body {{margin: 0;}} #meshcat-pane {{width: 100vw; height: 100vh; overflow: hidden;}}</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>
{bundle}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
{commands}
</script>
</body>
</html>
"""


class StaticWindow:
    """A meshcat ``window`` that needs no server: it records commands and writes a standalone page.

    It implements the protocol ``meshcat.Visualizer(window=...)`` expects, ``send(command)`` and
    ``get_scene()``, keeping the scene tree exactly as meshcat's server does (a later ``set_object`` on a
    path replaces the earlier one, ``delete`` prunes). ``commands`` lists every lowered command received,
    in order, so tests can check what was sent. Each callable in ``listeners`` receives every command as
    the msgpack bytes meshcat's viewer reads (``MeshcatView`` forwards them to the notebook's front end).
    """

    title = "Basketbro"

    def __init__(self):
        m = _meshcat()
        self._tree_factory = m.servers.tree.SceneTree
        self._find_node = m.servers.tree.find_node
        self._walk = m.servers.tree.walk
        self.tree = self._tree_factory()
        self.commands = []
        self.listeners = []

    def send(self, command):
        import umsgpack

        data = command.lower()
        self.commands.append(data)
        packed = umsgpack.packb(data)
        path = [part for part in data["path"].split("/") if part]
        kind = data["type"]
        if kind == "set_transform":
            self._find_node(self.tree, path).transform = packed
        elif kind == "set_object":
            node = self._find_node(self.tree, path)
            node.object, node.properties = packed, []
        elif kind == "set_property":
            self._find_node(self.tree, path).properties.append(packed)
        elif kind == "set_animation":
            self._find_node(self.tree, path).animation = packed
        elif kind == "delete":
            if path:
                parent = self._find_node(self.tree, path[:-1])
                parent.pop(path[-1], None)
            else:
                self.tree = self._tree_factory()
        else:
            raise ValueError(f"command must be a meshcat drawing command, got type {kind!r}")
        for listener in self.listeners:
            listener(packed)

    def scene_commands(self) -> list:
        """The recorded scene as it stands, as msgpack commands in the order meshcat's static page replays them."""
        parts = []
        for node in self._walk(self.tree):
            if node.object is not None:
                parts.append(node.object)
            parts.extend(node.properties)
            if node.transform is not None:
                parts.append(node.transform)
            if node.animation is not None:
                parts.append(node.animation)
        return parts

    def get_scene(self) -> str:
        """The standalone HTML page of the recorded scene (about 0.9 MB: the viewer is inlined)."""
        m = _meshcat()
        parts = [_create_command(command) for command in self.scene_commands()]
        bundle = Path(m.viewer_assets_path(), "dist", "main.min.js").read_text(encoding="utf-8")
        return _PAGE.format(title=self.title, bundle=bundle, commands="".join(parts))

    def paths(self, kind=None) -> list:
        """The paths that received commands (of one ``kind``, e.g. "set_object"), in order."""
        return [c["path"] for c in self.commands if kind is None or c["type"] == kind]

    def close(self):
        """Nothing to stop: the static window owns no process."""


# -- the live backend ------------------------------------------------------------------------------

# Runs the meshcat server in a child that (1) serves HTTP on 127.0.0.1 only and (2) exits when its
# parent is gone: os.getppid() changes when the parent dies, even by SIGKILL, which atexit cannot catch.
_SERVER_WRAPPER = """
import os, sys, threading, time, warnings
parent = int(sys.argv[1])
def watch():
    while os.getppid() == parent:
        time.sleep(0.25)
    os._exit(0)
threading.Thread(target=watch, daemon=True).start()
warnings.filterwarnings("ignore", message="zmq.eventloop.ioloop is deprecated")
import tornado.web
_listen = tornado.web.Application.listen
tornado.web.Application.listen = lambda self, port, **kw: _listen(self, port, address="127.0.0.1", **kw)
sys.argv = ["meshcat-server"]
from meshcat.servers.zmqserver import main
main()
"""


def _stop(proc):
    if proc is not None and proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=3)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def start_live_window(timeout: float = 10.0):
    """Start a meshcat server (see the module docstring) and connect a ``ViewerWindow`` to it.

    The returned window has ``server_proc`` (the child process) and ``close()``; the process is also
    stopped at interpreter exit and exits by itself when this process dies.
    """
    import contextlib
    import io
    import time

    _meshcat()
    from meshcat.visualizer import ViewerWindow

    proc = subprocess.Popen(
        [sys.executable, "-u", "-c", _SERVER_WRAPPER, str(os.getpid())],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        start_new_session=True,  # a cell interrupt (SIGINT to the kernel's group) must not stop the viewer
    )
    atexit.register(_stop, proc)
    deadline = time.monotonic() + timeout
    zmq_url = web_url = None
    while web_url is None:
        line = proc.stdout.readline().decode("utf-8").strip()
        if line.startswith("zmq_url="):
            zmq_url = line.split("=", 1)[1]
        elif line.startswith("web_url="):
            web_url = line.split("=", 1)[1]
        elif not line and (proc.poll() is not None or time.monotonic() > deadline):
            _stop(proc)
            raise RuntimeError("the meshcat server did not start")
    proc.stdout.close()
    with contextlib.redirect_stdout(io.StringIO()):
        window = ViewerWindow(zmq_url=zmq_url, start_server=False, server_args=[])
    window.server_proc = proc
    window.web_url = web_url

    def close():
        window.zmq_socket.close(linger=0)
        _stop(proc)

    window.close = close
    return window


def _hosted_notebook() -> bool:
    """True where the browser usually cannot reach the kernel's localhost (hosted notebook services)."""
    hosted_env = ("JUPYTERHUB_SERVICE_PREFIX", "JUPYTERHUB_API_TOKEN", "BINDER_SERVICE_HOST", "KAGGLE_KERNEL_RUN_TYPE")
    return "google.colab" in sys.modules or any(os.environ.get(name) for name in hosted_env)


def choose_backend(backend: str = "auto") -> str:
    """Resolve ``"auto"`` to ``"live"`` or ``"static"`` (rules in the module docstring).

    >>> choose_backend("static")
    'static'
    """
    backend = as_choice(backend, "backend", BACKENDS)
    if backend != "auto":
        return backend
    forced = os.environ.get("BASKETBRO_VIEWER", "")
    if forced in ("live", "static"):
        return forced
    if os.environ.get("BASKETBRO_UNDER_TEST") == "1" or _hosted_notebook():
        return "static"
    return "live"

# -- pages ---------------------------------------------------------------------------------------


def as_page_path(path, name: str = "path") -> Path:
    """``path`` as a ``Path`` to a file to be written: a str or ``os.PathLike`` that is not a folder.

    >>> as_page_path(None)
    Traceback (most recent call last):
    ...
    ValueError: path must be a file path (str or os.PathLike), got None
    """
    if not isinstance(path, (str, os.PathLike)) or not str(path).strip():
        raise ValueError(f"{name} must be a file path (str or os.PathLike), got {_shown(path)}")
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{name} must be a file path, got the folder {str(path)!r}")
    return path


def write_page(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` (parents created); an ``OSError`` says which path could not be written."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    except OSError as error:
        message = f"cannot write the page {str(path)!r}: {error.strerror or error}"
        raise (OSError(error.errno, message) if error.errno is not None else OSError(message)) from error
    return path


