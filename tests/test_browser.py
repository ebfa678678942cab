"""A real browser plays the animation page: headless Chromium renders it at two virtual times.

Checks that the scene rendered (the ball's orange and the arm's blue are in the screenshot), that the two
frames differ (the animation plays), that the thrown ball itself rendered and moved (the pile's balls are
orange too: the late frame must hold a new orange ball on the projected flight path, away from the pile),
that the page's console shows no uncaught error, and that no browser process outlives the screenshots.
Skipped, with that reason, where Chromium is not installed; CI installs it (.ci/run).
"""

import shutil
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.colors as mcolors
import matplotlib.image as mpimg
import numpy as np
import pytest

from basketbro_edu import Arm, court
from basketbro_edu.shot import simulate_shot
from basketbro_edu.viz import save_animation, scene

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tools"))
import execute_notebooks  # noqa: E402  (the one place that drives headless Chromium)

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="headless Chromium is not installed (apt install chromium)")

#: Virtual times (ms) of the two screenshots: the arm on its way to the pile, and the ball in flight.
EARLY_MS, FLIGHT_MS = 500, 6400
TIMEOUT_S = 90


def screenshot(page, png, budget_ms, profile):
    """Render ``page`` in headless Chromium after ``budget_ms`` of virtual time; return its console log."""
    return execute_notebooks.screenshot(CHROMIUM, page, png, budget_ms, profile, timeout=TIMEOUT_S)


def colour_fraction(rgb, hue_range, min_saturation=0.5, min_value=0.25):
    """Fraction of pixels whose hue lies in ``hue_range`` (0..1) and that are saturated and bright enough."""
    hsv = mcolors.rgb_to_hsv(np.clip(rgb[..., :3], 0.0, 1.0))
    h, s, v = hsv[..., 0], hsv[..., 1], hsv[..., 2]
    return float(np.mean((h >= hue_range[0]) & (h <= hue_range[1]) & (s >= min_saturation) & (v >= min_value)))


ORANGE = (0.02, 0.10)  # the ball, 0xEE6A1B: hue 0.0625 (the rim's red is 0, the joints' yellow 0.125)
BLUE = (0.55, 0.70)  # the arm, 0x1E5FD0: hue 0.60 (the background and the floor are grey)


def orange_mask(rgb):
    """Pixels of the basketball's orange (hue, saturation and value as in ``colour_fraction``)."""
    hsv = mcolors.rgb_to_hsv(np.clip(rgb[..., :3], 0.0, 1.0))
    return (hsv[..., 0] >= ORANGE[0]) & (hsv[..., 0] <= ORANGE[1]) & (hsv[..., 1] >= 0.5) & (hsv[..., 2] >= 0.25)


def dilate(mask, pixels):
    """``mask`` grown by ``pixels`` in every direction (a square neighbourhood)."""
    padded = np.pad(mask, pixels)
    grown = np.zeros_like(mask)
    for dy in range(2 * pixels + 1):
        for dx in range(2 * pixels + 1):
            grown |= padded[dy:dy + mask.shape[0], dx:dx + mask.shape[1]]
    return grown


WIDTH, HEIGHT, FOV_DEG = 800, 600, 75.0  # the window size above and three.js's default camera in meshcat


def project(points):
    """Pixel (column, row) of court points (N, 3) in m, seen by the page's default camera.

    The camera sits at ``scene.CAMERA_POSITION`` (given in the viewer's y-up frame: world (x, -z, y)) relative
    to the orbit centre, where the court's ``scene.COURT_MIDDLE`` is drawn, looks at that centre with z up,
    and has a vertical field of view of 75 degrees (a pinhole projection).
    """
    x, y, z = scene.CAMERA_POSITION
    camera = np.array([x, -z, y], dtype=float)
    forward = -camera / np.linalg.norm(camera)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    relative = np.asarray(points, dtype=float) - scene.COURT_MIDDLE - camera
    focal = 1.0 / np.tan(np.radians(FOV_DEG) / 2)
    depth = relative @ forward
    ndc_x = focal * (relative @ right) / depth * HEIGHT / WIDTH
    ndc_y = focal * (relative @ up) / depth
    return np.stack([(ndc_x + 1) / 2 * WIDTH, (1 - ndc_y) / 2 * HEIGHT], axis=-1)


def _processes_mentioning(text):
    """Ids of live processes whose command line contains ``text``."""
    found = []
    for cmdline in Path("/proc").glob("[0-9]*/cmdline"):
        try:
            if text.encode() in cmdline.read_bytes():
                found.append(int(cmdline.parent.name))
        except OSError:  # the process ended meanwhile
            pass
    return found


@pytest.fixture(scope="module")
def result():
    return simulate_shot(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("browser")


@pytest.fixture(scope="module")
def frames(result, folder):
    page = save_animation(result, folder / "shot.html")
    shots = {}
    for budget in (EARLY_MS, FLIGHT_MS):
        png = folder / f"frame_{budget}.png"
        log = screenshot(page, png, budget, folder / f"profile_{budget}")
        shots[budget] = (mpimg.imread(png), log)
    return shots


def test_the_scene_renders_the_ball_and_the_arm(frames):
    for budget, (image, _) in frames.items():
        assert colour_fraction(image, ORANGE) > 2e-4, f"no basketball orange at {budget} ms"
        assert colour_fraction(image, BLUE) > 5e-4, f"no arm blue at {budget} ms"


def test_the_animation_plays(frames):
    early, late = frames[EARLY_MS][0], frames[FLIGHT_MS][0]
    assert early.shape == late.shape
    changed = np.any(np.abs(early[..., :3] - late[..., :3]) > 0.05, axis=-1)
    assert changed.mean() > 2e-3  # the arm and the ball moved between the two virtual times


def test_the_console_has_no_uncaught_error(frames):
    for budget, (_, log) in frames.items():
        console = [line for line in log.splitlines() if "CONSOLE" in line]
        assert not [line for line in console if "Uncaught" in line], "\n".join(console)


def test_the_thrown_ball_rendered_in_flight_not_just_the_pile(frames, result):
    early, late = orange_mask(frames[EARLY_MS][0]), orange_mask(frames[FLIGHT_MS][0])
    assert early.shape == (HEIGHT, WIDTH)
    pile = project([result.plan.pile if result.plan.pile is not None else court.DEFAULT_PILE])[0]
    # Early, the orange is the pile (with the ball still lying in it), where the camera sees the pile.
    rows, cols = np.nonzero(early)
    assert np.hypot(cols.mean() - pile[0], rows.mean() - pile[1]) < 25, "the pile is not where it should be"
    # Late, a ball-sized patch of orange has appeared where there was none: the thrown ball.
    rows, cols = np.nonzero(late & ~dilate(early, 3))
    assert len(rows) >= 80, f"{len(rows)} new orange pixels, not a ball: the thrown ball did not show up in flight"
    row, col = np.median(rows), np.median(cols)
    assert np.mean(np.hypot(cols - col, rows - row) < 30) > 0.9, "the new orange is scattered, not one ball"
    # It lies on the projected flight (the ball in the air after the release), far from the pile.
    t, ball = np.asarray(result.t), np.asarray(result.ball_position)
    airborne = (t >= result.t_release) & (ball[:, 2] > court.FLOOR_Z + 2 * court.BALL_RADIUS)
    path = project(ball[airborne])
    assert np.hypot(path[:, 0] - col, path[:, 1] - row).min() < 15, f"the new orange at ({col:.0f}, {row:.0f}) is off the flight path"
    assert np.hypot(col - pile[0], row - pile[1]) > 60


def test_no_browser_process_outlives_the_screenshots(frames, folder):
    assert _processes_mentioning(str(folder)) == []

