"""The meshcat scene: the scene graph reproduces fk, the animation replays the result, the backends behave."""

import base64
import json
import os
import re
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
import umsgpack
from hypothesis import given
from hypothesis import strategies as st

from basketbro_edu import court
from basketbro_edu.arm import D_MAX, Arm
from basketbro_edu.viz import save_animation, scene, viewer
from basketbro_edu.viz.scene import Scene, StaticWindow
from basketbro_edu.viz.viewer import MeshcatView
from test_plots import synthetic_result


@pytest.fixture(scope="module")
def static_scene():
    return Scene(backend="static")


def _matrix(command):
    """A lowered set_transform command back to its 4 x 4 matrix (meshcat sends it column-major)."""
    return np.array(command["matrix"], dtype=float).reshape(4, 4).T


def _latest_transforms(window):
    latest = {}
    for command in window.commands:
        if command["type"] == "set_transform":
            latest[command["path"]] = _matrix(command)
    return latest


def _world(latest, path):
    """Compose the transforms of every node from /meshcat down to ``path``."""
    parts = path.strip("/").split("/")
    T = np.eye(4)
    for k in range(1, len(parts) + 1):
        T = T @ latest.get("/" + "/".join(parts[:k]), np.eye(4))
    return T


joint_vectors = st.tuples(
    st.floats(-np.pi, np.pi), st.floats(-np.pi, np.pi), st.floats(0.0, D_MAX), st.floats(-np.pi, np.pi)
).map(np.array)


@given(q=joint_vectors)
def test_the_scene_graph_puts_the_magnet_where_fk_puts_the_tip(static_scene, q):
    static_scene.set_configuration(q)
    latest = _latest_transforms(static_scene.window)
    magnet = _world(latest, "/meshcat/basketbro/arm/pan/tilt/elbow/magnet")
    np.testing.assert_allclose(magnet[:3, 3] + scene.COURT_MIDDLE, Arm().fk(q), atol=1e-12)


@given(d=st.floats(0.0, D_MAX))
def test_the_telescoping_stages_cover_the_upper_arm_without_gaps(d):
    transforms = scene.joint_transforms([0.0, 0.0, d, 0.0])
    spans = [(0.0, 1.0)] + [(T[0, 3], T[0, 3] + 1.0) for key, T in transforms.items() if "stage" in key]
    spans.sort()
    for (_, end), (start, _) in zip(spans, spans[1:]):
        assert start <= end + 1e-12  # each stage starts inside the previous one
    assert max(end for _, end in spans) == pytest.approx(1.0 + d)  # the last one reaches the elbow
    assert transforms["pan/tilt/elbow"][0, 3] == pytest.approx(1.0 + d)


def test_every_transform_sent_is_float64(static_scene):
    static_scene.set_configuration([0.1, 0.2, 0.3, 0.4])
    static_scene.animate(synthetic_result(), fps=10)
    for command in static_scene.window.commands:
        if command["type"] == "set_transform":
            assert all(type(x) is np.float64 for x in command["matrix"])


def test_the_scene_has_every_part_with_its_colour(static_scene):
    objects = {c["path"].replace("/meshcat/basketbro/", ""): c for c in static_scene.window.commands
               if c["type"] == "set_object"}
    expected = ["floor", "base", "arm/pan/turret", "arm/pan/tilt/shoulder", "arm/pan/tilt/sleeve",
                "arm/pan/tilt/stage1/rod", "arm/pan/tilt/stage2/rod", "arm/pan/tilt/stage3/rod",
                "arm/pan/tilt/elbow/joint", "arm/pan/tilt/elbow/forearm", "ball", "release", "pile/ball0",
                "hoop/rim", "hoop/net", "hoop/backboard"]
    for name in expected:
        assert name in objects, name

    def color(name):
        return objects[name]["object"]["materials"][0]["color"]

    assert color("release") == scene.RELEASE_GREEN
    assert color("ball") == scene.BALL_ORANGE
    assert color("arm/pan/tilt/sleeve") == color("arm/pan/tilt/elbow/forearm") == scene.ARM_BLUE
    assert color("arm/pan/tilt/stage1/rod") == scene.ROD_BLACK
    assert objects["hoop/net"]["object"]["object"]["type"] == "LineSegments"


def test_the_rim_torus_has_the_hoop_dimensions():
    vertices, _ = scene._torus(0.2386, 0.01)
    radial = np.hypot(vertices[:, 0], vertices[:, 1])
    assert radial.min() == pytest.approx(0.2286) and radial.max() == pytest.approx(0.2486)
    assert np.abs(vertices[:, 2]).max() == pytest.approx(0.01, rel=1e-2)


def test_the_static_window_keeps_the_tree_like_the_meshcat_server():
    vis_scene = Scene(backend="static")
    window = vis_scene.window
    count = len(list(window._walk(window.tree)))
    vis_scene.set_hoop([3.0, 1.0, 1.0])  # re-drawing the hoop replaces its nodes, it does not add to them
    assert len(list(window._walk(window.tree))) == count
    vis_scene.vis["basketbro/hoop"].delete()
    assert "hoop" not in window.tree["meshcat"]["basketbro"]
    with pytest.raises(ValueError, match="command"):
        window.send(type("Bogus", (), {"lower": lambda self: {"type": "bogus", "path": ""}})())


def test_the_page_replays_the_recorded_commands():
    vis_scene = Scene(backend="static")
    vis_scene.set_configuration([0.3, 0.2, 1.0, 0.1])
    page = vis_scene.html()
    blobs = re.findall(r'data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"', page)
    decoded = [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]
    elbow = [c for c in decoded if c["type"] == "set_transform" and c["path"].endswith("tilt/elbow")]
    assert len(elbow) == 1  # only the latest transform of a node is kept
    np.testing.assert_allclose(_matrix(elbow[0]), scene.joint_transforms([0.3, 0.2, 1.0, 0.1])["pan/tilt/elbow"])
    assert "new MeshCat.Viewer" in page


def test_the_animation_replays_the_result_at_its_real_time_base():
    result = synthetic_result()
    vis_scene = Scene(backend="static").animate(result, fps=25)
    command = vis_scene.window.commands[-1]
    assert command["type"] == "set_animation" and command["options"]["play"]
    clips = {a["path"].replace("/meshcat/basketbro/", ""): a["clip"] for a in command["animations"]}
    assert clips["ball"]["fps"] == 25
    track = {t["name"]: t for t in clips["ball"]["tracks"]}[".position"]
    frames, positions = scene.keyframe_values(track)
    np.testing.assert_array_equal(frames, np.arange(len(frames)))
    assert frames[-1] / 25 == pytest.approx(result.t[-1] - result.t[0], abs=1 / 25)
    # Each frame shows the latest sample at or before t0 + k / fps.
    index = np.searchsorted(result.t, result.t[0] + frames / 25 + 1e-9, side="right") - 1
    np.testing.assert_allclose(positions, result.ball_position[index], atol=1e-12)
    # While held, the ball is at the tip: rebuild the tip from the arm's animated joint tracks.
    held = result.ball_state[index] == "held"
    assert held.any() and (result.ball_state[index] == "free").any()
    _, pan = scene.keyframe_values({t["name"]: t for t in clips["arm/pan"]["tracks"]}[".quaternion"])
    angles = 2 * np.arctan2(pan[:, 2], pan[:, 3])  # about z: (0, 0, s, c)
    np.testing.assert_allclose(np.unwrap(angles)[held], np.unwrap(result.q[index, 0])[held], atol=1e-9)
    np.testing.assert_allclose(positions[held], Arm().fk(result.q[index[held]]), atol=1e-12)


def test_save_animation_writes_a_self_contained_page(tmp_path):
    path = save_animation(synthetic_result(), tmp_path / "sub" / "shot.html")
    page = path.read_text(encoding="utf-8")
    assert path.exists() and 500_000 < len(page) < 3_000_000
    assert not re.search(r"""(src|href)\s*=\s*["']?\s*(https?:)?//""", page, flags=re.IGNORECASE)
    assert "<link" not in page and not re.search(r"<script[^>]+src", page)
    assert page.count("data:application/octet-binary;base64,") > 20


def _page_commands(page):
    blobs = re.findall(r'data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"', page)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


def test_clear_animation_drops_the_throw_from_the_viewer_and_the_page():
    vis_scene = Scene(backend="static").animate(synthetic_result(), fps=10)
    assert [len(c["animations"]) for c in _page_commands(vis_scene.html()) if c["type"] == "set_animation"][0] > 0
    vis_scene.clear_animation()
    animations = [c for c in _page_commands(vis_scene.html()) if c["type"] == "set_animation"]
    assert len(animations) == 1 and animations[0]["animations"] == []  # the page plays nothing
    latest = _latest_transforms(vis_scene.window)
    np.testing.assert_allclose(_world(latest, "/meshcat/basketbro/ball")[:3, 3] + scene.COURT_MIDDLE,
                               vis_scene.pile, atol=1e-12)
    magnet = _world(latest, "/meshcat/basketbro/arm/pan/tilt/elbow/magnet")[:3, 3] + scene.COURT_MIDDLE
    np.testing.assert_allclose(magnet, Arm().fk(Arm().home), atol=1e-12)


@pytest.mark.parametrize("value", [None, "result", synthetic_result().plan])
def test_animate_rejects_what_is_not_a_shot_result(static_scene, value):
    with pytest.raises(ValueError, match="^result must be a ShotResult from simulate_shot, got "):
        static_scene.animate(value)


def test_save_animation_names_the_bad_argument(tmp_path):
    result = synthetic_result()
    with pytest.raises(ValueError, match=r"^result must be a ShotResult from simulate_shot, got None$"):
        save_animation(None, tmp_path / "shot.html")
    for path in (None, 3, "", b"shot.html"):
        with pytest.raises(ValueError, match=r"^path must be a file path \(str or os.PathLike\), got "):
            save_animation(result, path)
    with pytest.raises(ValueError, match="^path must be a file path, got the folder"):
        save_animation(result, tmp_path)
    assert list(tmp_path.iterdir()) == []  # nothing was written


def test_an_unwritable_path_is_an_os_error_naming_the_path(tmp_path):
    blocker = tmp_path / "notes.txt"
    blocker.write_text("a file, not a folder")
    target = blocker / "shot.html"  # its parent is a file: no user (not even root) can create it
    with pytest.raises(OSError, match=re.escape(f"cannot write the page {str(target)!r}")) as caught:
        save_animation(synthetic_result(), target)
    assert caught.value.errno is not None and isinstance(caught.value.__cause__, OSError)
    with pytest.raises(OSError, match=re.escape(str(target))):
        Scene(backend="static").save(target)


def test_the_backend_choice():
    assert scene.choose_backend("auto") == "static"  # the test suite sets BASKETBRO_UNDER_TEST=1
    assert scene.choose_backend("live") == "live"
    with pytest.raises(ValueError, match="backend"):
        scene.choose_backend("server")


def test_the_backend_choice_outside_the_tests(monkeypatch):
    monkeypatch.delenv("BASKETBRO_UNDER_TEST")
    for name in ("JUPYTERHUB_SERVICE_PREFIX", "JUPYTERHUB_API_TOKEN", "BINDER_SERVICE_HOST", "KAGGLE_KERNEL_RUN_TYPE",
                 "BASKETBRO_VIEWER"):
        monkeypatch.delenv(name, raising=False)
    assert scene.choose_backend() == "live"
    monkeypatch.setenv("JUPYTERHUB_SERVICE_PREFIX", "/user/student/")
    assert scene.choose_backend() == "static"  # the browser cannot reach the kernel's localhost
    monkeypatch.setenv("BASKETBRO_VIEWER", "live")
    assert scene.choose_backend() == "live"


def test_the_static_scene_shows_in_the_notebook_without_a_page_or_a_port(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    first = Scene(backend="static")
    shown = first.show(height=300)
    assert isinstance(shown, MeshcatView) and shown.height == 300 and first.show() is shown  # one view per scene
    data = shown._repr_mimebundle_()[0]
    assert "application/vnd.jupyter.widget-view+json" in data and " at 0x" not in data["text/plain"]
    assert list(tmp_path.iterdir()) == []  # nothing written, nothing to serve
    # The widget's state (what a saved notebook stores) holds neither the viewer bundle nor the scene.
    state = json.dumps({k: v for k, v in shown.get_state().items() if isinstance(v, (str, int, float, list, dict))})
    assert len(state) < 20_000 and "MeshCat" in shown._esm and len(viewer.viewer_bundle()) > 500_000
    page = first.show(path=tmp_path / "page.html")
    assert page is shown and (tmp_path / "page.html").stat().st_size > 500_000  # the standalone page on request
    inline = Scene(backend="static").show(inline=True)
    assert "srcdoc=" in inline.data and len(inline.data) > 500_000


def test_a_view_gets_the_bundle_once_asked_then_the_scene_then_each_command(monkeypatch):
    vis_scene = Scene(backend="static")
    view = vis_scene.view()
    sent = []
    monkeypatch.setattr(view, "send", lambda content, buffers=None: sent.append((content, list(buffers or []))))
    vis_scene.set_configuration([0.1, 0.2, 0.3, 0.4])
    assert sent == []  # nobody is looking yet: nothing travels
    view._on_message(view, {"type": "hello", "view": "a", "bundle": True}, [])
    view._on_message(view, {"type": "hello", "view": "b", "bundle": False}, [])  # a second view of the same scene
    assert [(c["type"], c.get("view")) for c, _ in sent] == [("bundle", None), ("scene", "a"), ("scene", "b")]
    assert sent[0][1] == [viewer.viewer_bundle()]
    replayed = [umsgpack.unpackb(b) for b in sent[1][1]]
    elbow = [c for c in replayed if c["type"] == "set_transform" and c["path"].endswith("tilt/elbow")]
    np.testing.assert_allclose(_matrix(elbow[-1]), scene.joint_transforms([0.1, 0.2, 0.3, 0.4])["pan/tilt/elbow"])
    sent.clear()
    vis_scene.set_ball([1.0, 2.0, 0.5])
    assert [c["type"] for c, _ in sent] == ["commands"]
    assert _matrix(umsgpack.unpackb(sent[0][1][0]))[:3, 3].tolist() == [1.0, 2.0, 0.5]


rotations = st.tuples(st.floats(-np.pi, np.pi), st.floats(-np.pi, np.pi), st.floats(-np.pi, np.pi))


@given(angles=rotations)
def test_the_animation_quaternions_are_meshcats(angles):
    from meshcat import transformations

    a, b, c = angles
    T = scene.rot_z(a) @ scene.rot_y(b) @ scene.rot_z(c)
    w, x, y, z = transformations.quaternion_from_matrix(T)
    ours = scene.quaternions(T[None])[0]
    assert np.allclose(ours, [x, y, z, w], atol=1e-12) or np.allclose(ours, [-x, -y, -z, -w], atol=1e-12)


@given(q=joint_vectors)
def test_the_joint_transforms_of_a_path_are_those_of_its_rows(q):
    path = np.stack([q, q[::-1].copy(), np.zeros(4)])
    batch = scene.joint_transforms(path)
    for k in range(3):
        for name, T in scene.joint_transforms(path[k]).items():
            np.testing.assert_array_equal(batch[name][k], T)


def test_a_made_ball_drops_through_the_net_to_the_floor_under_the_hoop():
    from basketbro_edu.shot import simulate_shot

    result = simulate_shot(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
    assert result.outcome == "made"
    made = next(e.t for e in result.events if e.kind == "made")
    stuck = result.ball_state == "stuck"
    np.testing.assert_allclose(result.ball_position[stuck], np.tile(court.DEFAULT_HOOP, (stuck.sum(), 1)), atol=1e-9)
    after = result.t > result.t[stuck].max()
    z = result.ball_position[after, 2]
    assert np.all(np.diff(z) <= 1e-12) and z[0] == pytest.approx(court.DEFAULT_HOOP[2])  # from the rim it falls, never rises
    np.testing.assert_allclose(result.ball_position[after, :2], np.tile(court.DEFAULT_HOOP[:2], (after.sum(), 1)),
                               atol=1e-9)  # straight down through the net
    assert z[-1] == pytest.approx(court.FLOOR_Z + court.BALL_RADIUS)  # at rest on the floor under the hoop
    assert set(result.ball_state[after]) == {"done"} and result.t[after][0] > made
    # The animation plays that fall: its last ball key lies on the floor under the hoop.
    command = Scene(backend="static").animate(result).window.commands[-1]
    ball = next(a["clip"] for a in command["animations"] if a["path"].endswith("basketbro/ball"))
    _, positions = scene.keyframe_values(ball["tracks"][0])
    np.testing.assert_allclose(positions[-1], [*court.DEFAULT_HOOP[:2], court.FLOOR_Z + court.BALL_RADIUS], atol=1e-9)


def _alive(pid):
    try:
        with open(f"/proc/{pid}/status") as status:
            return "\nState:\tZ" not in status.read()
    except FileNotFoundError:
        return False


def test_the_live_server_listens_on_localhost_and_close_ends_it():
    live = Scene(backend="live")
    try:
        proc = live.window.server_proc
        assert proc.poll() is None
        assert live.vis.url().startswith("http://127.0.0.1:")
        live.set_configuration([0.1, 0.2, 0.3, 0.4])  # commands reach the server and are acknowledged
        assert f'src="{live.vis.url()}"' in live.view().value  # the live view is a frame on the server's page
    finally:
        live.close()
    assert proc.poll() is not None


def test_the_live_server_does_not_outlive_a_killed_parent():
    child = textwrap.dedent("""
        import time
        from basketbro_edu.viz.scene import Scene
        live = Scene(backend="live")
        print(live.window.server_proc.pid, flush=True)
        time.sleep(60)
    """)
    parent = subprocess.Popen([sys.executable, "-c", child], stdout=subprocess.PIPE, text=True,
                              env={**os.environ, "BASKETBRO_UNDER_TEST": "0"})
    try:
        server_pid = int(parent.stdout.readline())
        assert _alive(server_pid)
        parent.send_signal(signal.SIGKILL)  # what nbval does to a kernel: no atexit runs
        parent.wait(timeout=10)
        deadline = time.monotonic() + 5
        while _alive(server_pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not _alive(server_pid)
    finally:
        parent.kill()
        parent.wait()


def test_importing_viz_loads_neither_matplotlib_nor_meshcat():
    code = "import sys, basketbro_edu.viz; print('matplotlib' in sys.modules, 'meshcat' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.stdout.split() == ["False", "False"], done.stderr
