"""The course in a real browser: JupyterLab 4 in headless Chromium opens notebooks 00 and 01, runs them, and a student uses them.

For each viewer backend (the server-less in-notebook view, then the live meshcat server) a JupyterLab
server starts on 127.0.0.1 with a token, rooted at a temporary copy of ``notebooks/`` (as
``jupyter lab notebooks/`` would be), and playwright drives Debian's Chromium through it:

- notebooks 00 and 01 open as stored: their figures load and neither is marked modified;
- Run All finishes with no error output; the sliders and the Shoot button are real controls;
- the 3D views of the shot lab and of the teach pendant show the arm (blue) and the ball (orange) in
  their own canvas (server-less) or frame (live), not a JupyterLab page;
- dragging the hoop slider changes the lab's verdict while it moves, Shoot changes the outcome text and
  the 3D view's pixels; dragging a pendant slider moves the arm in its view;
- after the kernels shut down, no meshcat server process of this run remains and its port is closed.

Skipped, with the reason, where Chromium, playwright or JupyterLab is missing; CI installs them (.ci/run).
"""

import json
import os
import shutil
import socket
import subprocess
import sys
import time
import uuid
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parent.parent
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="headless Chromium is not installed (apt install chromium)")
playwright_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed (the test extra)")
pytest.importorskip("jupyterlab", reason="JupyterLab is not installed (the test extra)")

NOTEBOOKS = ("00_start_here.ipynb", "01_forward_kinematics.ipynb")
TIMEOUT_MS = 120_000
#: Settings that keep the page quiet and complete: no news prompt, every cell rendered (no windowing).
SETTINGS = {
    "@jupyterlab/apputils-extension/notification.jupyterlab-settings": {"fetchNews": "false", "checkForUpdates": False},
    "@jupyterlab/notebook-extension/tracker.jupyterlab-settings": {"windowingMode": "none"},
}


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _tagged_processes(tag):
    """Ids of live processes whose environment carries ``tag`` (everything this run's servers started)."""
    found = []
    for environ in Path("/proc").glob("[0-9]*/environ"):
        try:
            if tag.encode() in environ.read_bytes():
                found.append(int(environ.parent.name))
        except OSError:  # ended meanwhile, or not ours to read
            pass
    return found


def _colour_fraction(png_bytes, hue_range):
    import io

    import matplotlib.colors as mcolors
    import matplotlib.image as mpimg

    rgb = mpimg.imread(io.BytesIO(png_bytes), format="png")[..., :3]
    hsv = mcolors.rgb_to_hsv(np.clip(rgb, 0.0, 1.0))
    inside = (hsv[..., 0] >= hue_range[0]) & (hsv[..., 0] <= hue_range[1]) & (hsv[..., 1] >= 0.5) & (hsv[..., 2] >= 0.25)
    return float(inside.mean()), rgb


ORANGE = (0.02, 0.10)  # the ball, 0xEE6A1B
BLUE = (0.55, 0.70)  # the arm, 0x1E5FD0


class Lab:
    """A JupyterLab server on a copy of the notebooks, and a Chromium page on it."""

    def __init__(self, root, viewer, tag, browser):
        self.root, self.tag = root, tag
        self.port, self.token = _free_port(), uuid.uuid4().hex
        settings = root.parent / f"settings-{viewer}"
        for name, values in SETTINGS.items():
            path = settings / name
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(values))
        env = {**os.environ, "BASKETBRO_VIEWER": viewer, "BASKETBRO_TEST_TAG": tag,
               "PYTHONPATH": os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH", "")])),
               "JUPYTERLAB_SETTINGS_DIR": str(settings), "JUPYTERLAB_WORKSPACES_DIR": str(root.parent / f"ws-{viewer}"),
               "JUPYTER_RUNTIME_DIR": str(root.parent / f"runtime-{viewer}"),
               "JUPYTER_DATA_DIR": str(root.parent / f"data-{viewer}")}
        env.pop("MPLBACKEND", None)  # the kernels draw inline, as in class
        # Trusted as on a class machine after `jupyter trust notebooks/*.ipynb`: stored widgets render on open.
        subprocess.run([sys.executable, "-m", "jupyter", "trust", *map(str, sorted(root.glob("*.ipynb")))], env=env,
                       check=True, capture_output=True, timeout=60)
        command = [sys.executable, "-m", "jupyter", "lab", "--no-browser", "--ip=127.0.0.1", f"--port={self.port}",
                   f"--IdentityProvider.token={self.token}", f"--ServerApp.root_dir={root}", "--ServerApp.open_browser=False",
                   "--LabApp.news_url=", "--ServerApp.disable_check_xsrf=False"]
        if os.geteuid() == 0:
            command.append("--allow-root")
        self.log = open(root.parent / f"lab-{viewer}.log", "w")
        self.server = subprocess.Popen(command, env=env, stdout=self.log, stderr=subprocess.STDOUT, start_new_session=True)
        deadline = time.monotonic() + 60
        while True:
            try:
                socket.create_connection(("127.0.0.1", self.port), 0.5).close()
                break
            except OSError:
                if time.monotonic() > deadline or self.server.poll() is not None:
                    raise RuntimeError(f"JupyterLab did not start: {(root.parent / f'lab-{viewer}.log').read_text()[-2000:]}")
                time.sleep(0.3)
        self.context = browser.new_context(viewport={"width": 1400, "height": 1000})
        self.page = self.context.new_page()
        self.console = []
        self.page.on("console", lambda message: self.console.append(f"{message.type}: {message.text}"))

    def api(self, method, path):
        import urllib.request

        request = urllib.request.Request(f"http://127.0.0.1:{self.port}{path}", method=method,
                                         headers={"Authorization": f"token {self.token}"})
        with urllib.request.urlopen(request, timeout=30) as response:
            body = response.read()
        return json.loads(body) if body else None

    def open(self, name):
        page = self.page
        # reset: a fresh workspace with only this notebook open, so the page holds one notebook's outputs
        page.goto(f"http://127.0.0.1:{self.port}/lab/tree/{name}?reset&token={self.token}")
        page.wait_for_selector(".jp-NotebookPanel .jp-Cell", timeout=TIMEOUT_MS)
        page.wait_for_function("() => document.querySelector('.jp-Notebook-ExecutionIndicator') !== null"
                               " || document.querySelector('.jp-KernelStatus') !== null", timeout=TIMEOUT_MS)
        time.sleep(3)  # the kernel connects and the saved widgets are restored: anything that would dirty the notebook

    def dirty(self):
        return self.page.evaluate("() => !!document.querySelector('.jp-mod-current.jp-mod-dirty, "
                                  ".lm-TabBar-tab.jp-mod-current.jp-mod-dirty')")

    def figures(self):
        """(naturalWidth, src) of every image in the rendered markdown cells."""
        return self.page.evaluate("() => Array.from(document.querySelectorAll('.jp-MarkdownCell img'))"
                                  ".map(img => [img.naturalWidth, img.getAttribute('src') || ''])")

    def run_all(self):
        page = self.page
        page.click("li.lm-MenuBar-item:has-text('Run')")
        page.click("li.lm-Menu-item:has-text('Run All Cells')")
        page.wait_for_timeout(1000)
        page.wait_for_function(
            "() => { const prompts = Array.from(document.querySelectorAll('.jp-InputArea-prompt'));"
            " return prompts.length > 0 && !prompts.some(p => p.textContent.includes('*')); }",
            timeout=TIMEOUT_MS * 3, polling=500)
        page.wait_for_timeout(1500)  # the last views receive their bundle and scene

    def errors(self):
        return self.page.evaluate(
            "() => Array.from(document.querySelectorAll('.jp-OutputArea-output'))"
            ".map(o => o.innerText).filter(t => /Traceback \\(most recent call last\\)|Error displaying widget|"
            "Failed to load model|[A-Za-z]+Error: /.test(t))")

    def outcome_text(self):
        return self.page.locator(".basketbro-outcome").first.inner_text()

    def close(self):
        try:
            for kernel in self.api("GET", "/api/kernels"):
                self.api("DELETE", f"/api/kernels/{kernel['id']}")
        finally:
            self.context.close()
            self.server.terminate()
            try:
                self.server.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(self.server.pid, 9)
                self.server.wait()
            self.log.close()


def _view(lab, index):
    """The ``index``-th 3D view on the page: the server-less view's frame or the live viewer's iframe."""
    page = lab.page
    server_less = page.locator(".basketbro-meshcat-view > div:first-child")
    if server_less.count():
        return server_less.nth(index)
    return page.locator(".jp-OutputArea-output iframe").nth(index)


def _drag(page, handle, dx, steps=8, pause_ms=120):
    """Drag a slider handle by ``dx`` pixels in ``steps`` moves; return the texts of the outcome line seen meanwhile."""
    box = handle.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    seen = []
    for k in range(1, steps + 1):
        page.mouse.move(x + dx * k / steps, y)
        page.wait_for_timeout(pause_ms)
        seen.append(page.locator(".basketbro-outcome").first.inner_text())
    page.mouse.up()
    return seen


def _session(root, viewer, browser):
    """Everything a student does, with what the page showed at each step (checked by the tests below)."""
    tag = f"basketbro-browser-{uuid.uuid4().hex}"
    lab = Lab(root, viewer, tag, browser)
    seen = {"viewer": viewer, "tag": tag, "timings": []}
    start = time.monotonic()

    def mark(what):
        seen["timings"].append((what, round(time.monotonic() - start, 1)))

    try:
        mark("lab started")
        # -- 00: the shot lab ---------------------------------------------------------------------
        lab.open(NOTEBOOKS[0])
        mark("00 open")
        seen["00 figures"], seen["00 dirty on open"] = lab.figures(), lab.dirty()
        try:  # the saved widgets render once the kernel is connected
            lab.page.wait_for_selector(".jp-OutputArea-output .widget-slider", timeout=60_000)
        except playwright_api.TimeoutError:
            pass
        seen["00 stored controls"] = lab.page.locator(".jp-OutputArea-output .widget-slider").count()
        seen["00 stored snapshots"] = lab.page.locator(".jp-OutputArea-output img[src^='data:image/png']").count()
        lab.run_all()
        page = lab.page
        mark("00 ran")
        seen["00 errors"] = lab.errors()
        seen["00 sliders"] = page.locator(".widget-slider .noUi-handle").count()
        seen["00 shoot buttons"] = page.locator("button.jupyter-button:has-text('Shoot')").count()
        seen["00 nested lab"] = page.evaluate("() => Array.from(document.querySelectorAll('iframe'))"
                                              ".some(f => (f.getAttribute('src') || '').includes('/lab'))")
        view = _view(lab, 0)
        view.scroll_into_view_if_needed()
        page.wait_for_timeout(1000)
        seen["00 view before"] = view.screenshot()
        seen["00 outcome before"] = lab.outcome_text()
        hoop_x = page.locator(".widget-slider:has-text('hoop x') .noUi-handle").first
        seen["00 outcomes while dragging"] = _drag(page, hoop_x, -60)
        page.wait_for_timeout(1500)
        seen["00 outcome after drag"] = lab.outcome_text()
        page.click("button.jupyter-button:has-text('Shoot')")
        page.wait_for_function("() => !Array.from(document.querySelectorAll('.widget-html-content'))"
                               ".some(e => e.innerText.includes('Shooting') || e.innerText.includes('predicted'))",
                               timeout=TIMEOUT_MS)
        page.wait_for_timeout(2500)  # into the throw
        seen["00 outcome after shoot"] = lab.outcome_text()
        seen["00 view after shoot"] = view.screenshot()
        seen["00 joint plots"] = page.locator(".jp-OutputArea-output img.widget-image").count()
        seen["00 errors after shoot"] = lab.errors()
        mark("00 shot")
        # -- 01: the teach pendant ----------------------------------------------------------------
        lab.open(NOTEBOOKS[1])
        seen["01 figures"], seen["01 dirty on open"] = lab.figures(), lab.dirty()
        lab.run_all()
        mark("01 ran")
        seen["01 errors"] = lab.errors()
        view = _view(lab, 0)
        view.scroll_into_view_if_needed()
        page.wait_for_timeout(1000)
        seen["01 view before"] = view.screenshot()
        tilt = page.locator(".widget-slider:has-text('theta_tilt') .noUi-handle").first
        box = tilt.bounding_box()
        page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
        page.mouse.down()
        page.mouse.move(box["x"] + 60, box["y"] + box["height"] / 2, steps=6)
        page.mouse.up()
        page.wait_for_timeout(2000)
        seen["01 view after"] = view.screenshot()
        seen["01 errors after drag"] = lab.errors()
        mark("01 dragged")
        seen["live ports"] = sorted({int(src.split(":")[2].split("/")[0]) for src in page.evaluate(
            "() => Array.from(document.querySelectorAll('iframe')).map(f => f.getAttribute('src') || '')")
            if src.startswith("http://127.0.0.1:")})
        # JupyterLab asks for a markdown image's "attachment:" address once before it resolves it: not a failure.
        seen["console errors"] = [line for line in lab.console if line.startswith("error")
                                  and "favicon" not in line and "ERR_UNKNOWN_URL_SCHEME" not in line]
    except Exception:
        lab.page.screenshot(path=str(root.parent / f"failure-{viewer}.png"), full_page=True)
        print(viewer, seen["timings"], "\n".join(lab.console[-40:]))
        raise
    finally:
        lab.close()
    deadline = time.monotonic() + 15
    while _tagged_processes(tag) and time.monotonic() < deadline:
        time.sleep(0.3)
    seen["processes after shutdown"] = _tagged_processes(tag)
    seen["open ports after shutdown"] = [p for p in seen.get("live ports", []) if _listening(p)]
    mark("shut down")
    for key, value in seen.items():  # kept beside the server's log, to look at when a check fails
        if isinstance(value, bytes):
            (root.parent / f"{viewer} {key}.png").write_bytes(value)
    print(viewer, seen["timings"])
    return seen


def _listening(port):
    try:
        socket.create_connection(("127.0.0.1", port), 0.5).close()
        return True
    except OSError:
        return False


@pytest.fixture(scope="module")
def sessions(tmp_path_factory):
    base = tmp_path_factory.mktemp("jupyterlab")
    results = {}
    with playwright_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox", "--enable-unsafe-swiftshader",
                                                                    "--disable-background-networking"])
        try:
            for viewer in ("static", "live"):
                root = base / viewer / "notebooks"
                root.mkdir(parents=True)
                for name in NOTEBOOKS:
                    shutil.copy(REPO / "notebooks" / name, root / name)
                results[viewer] = _session(root, viewer, browser)
        finally:
            browser.close()
    return results


BACKENDS = ("static", "live")


@pytest.mark.parametrize("viewer", BACKENDS)
def test_the_notebooks_open_clean_with_their_figures(sessions, viewer):
    seen = sessions[viewer]
    for notebook in ("00", "01"):
        figures = seen[f"{notebook} figures"]
        assert figures and all(width > 0 for width, _ in figures), f"{notebook}: a figure did not load: {figures}"
        assert not seen[f"{notebook} dirty on open"], f"{notebook} is marked modified as soon as it opens"
    assert seen["00 stored controls"] > 0  # the saved widget state renders the lab before anything runs
    assert seen["00 stored snapshots"] >= 1  # and each 3D view has its PNG snapshot


@pytest.mark.parametrize("viewer", BACKENDS)
def test_run_all_shows_no_error_and_real_controls(sessions, viewer):
    seen = sessions[viewer]
    for key in ("00 errors", "00 errors after shoot", "01 errors", "01 errors after drag"):
        assert seen[key] == [], f"{key}: {seen[key]}"
    assert seen["00 sliders"] >= 6 and seen["00 shoot buttons"] == 1
    assert not seen["00 nested lab"]
    assert not seen["console errors"], seen["console errors"]


@pytest.mark.parametrize("viewer", BACKENDS)
def test_the_3d_views_show_the_arm_and_the_ball(sessions, viewer):
    seen = sessions[viewer]
    for key in ("00 view before", "00 view after shoot", "01 view before"):
        orange, _ = _colour_fraction(seen[key], ORANGE)
        blue, _ = _colour_fraction(seen[key], BLUE)
        assert orange > 2e-4 and blue > 5e-4, f"{key}: orange {orange:.2e}, blue {blue:.2e}"


@pytest.mark.parametrize("viewer", BACKENDS)
def test_dragging_and_shooting_change_the_outcome_and_the_view(sessions, viewer):
    seen = sessions[viewer]
    assert len(set(seen["00 outcomes while dragging"]) | {seen["00 outcome before"]}) > 1, "the verdict did not follow the drag"
    assert all("predicted" in text for text in seen["00 outcomes while dragging"])
    assert "predicted" not in seen["00 outcome after shoot"] and seen["00 outcome after shoot"] != seen["00 outcome after drag"]
    assert seen["00 joint plots"] == 1
    for before, after in (("00 view before", "00 view after shoot"), ("01 view before", "01 view after")):
        _, a = _colour_fraction(seen[before], ORANGE)
        _, b = _colour_fraction(seen[after], ORANGE)
        rows, cols = min(a.shape[0], b.shape[0]), min(a.shape[1], b.shape[1])  # a scrollbar may come and go
        a, b = a[:rows, :cols], b[:rows, :cols]
        assert rows > 200 and cols > 300
        assert np.any(np.abs(a - b) > 0.05, axis=-1).mean() > 2e-3, f"{after}: the 3D view did not change"


def test_the_live_viewer_leaves_no_process_or_port_behind(sessions):
    live = sessions["live"]
    assert live["live ports"], "the live backend showed no viewer on 127.0.0.1"
    assert live["processes after shutdown"] == [] and live["open ports after shutdown"] == []
    assert sessions["static"]["live ports"] == [] and sessions["static"]["processes after shutdown"] == []
