"""A real browser plays the animation page: headless Chromium renders it at two virtual times.

Checks that the scene rendered (the ball's orange and the arm's blue are in the screenshot), that the two
frames differ (the animation plays), and that the page's console shows no uncaught error. Skipped, with that
reason, where Chromium is not installed; CI installs it (.ci/run).
"""

import os
import shutil
import signal
import subprocess

import matplotlib

matplotlib.use("Agg")

import matplotlib.colors as mcolors
import matplotlib.image as mpimg
import numpy as np
import pytest

from basketbro_edu import Arm, court
from basketbro_edu.shot import simulate_shot
from basketbro_edu.viz import save_animation

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="headless Chromium is not installed (apt install chromium)")

#: Virtual times (ms) of the two screenshots: the arm on its way to the pile, and the ball in flight.
EARLY_MS, FLIGHT_MS = 500, 6400
TIMEOUT_S = 90


def screenshot(page, png, budget_ms, profile):
    """Render ``page`` in headless Chromium after ``budget_ms`` of virtual time; return its console log."""
    command = [
        CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--disable-default-apps", "--no-first-run", "--no-default-browser-check", "--mute-audio",
        f"--user-data-dir={profile}", "--window-size=800,600", f"--virtual-time-budget={budget_ms}",
        f"--screenshot={png}", "--enable-logging=stderr", "--v=0", page.as_uri(),
    ]
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)  # its own group, so every helper process can be ended
    try:
        _, log = proc.communicate(timeout=TIMEOUT_S)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()
    assert png.exists(), f"Chromium wrote no screenshot (exit {proc.returncode}):\n{log[-2000:]}"
    return log


def colour_fraction(rgb, hue_range, min_saturation=0.5, min_value=0.25):
    """Fraction of pixels whose hue lies in ``hue_range`` (0..1) and that are saturated and bright enough."""
    hsv = mcolors.rgb_to_hsv(np.clip(rgb[..., :3], 0.0, 1.0))
    h, s, v = hsv[..., 0], hsv[..., 1], hsv[..., 2]
    return float(np.mean((h >= hue_range[0]) & (h <= hue_range[1]) & (s >= min_saturation) & (v >= min_value)))


ORANGE = (0.02, 0.10)  # the ball, 0xEE6A1B: hue 0.0625 (the rim's red is 0, the joints' yellow 0.125)
BLUE = (0.55, 0.70)  # the arm, 0x1E5FD0: hue 0.60 (the background and the floor are grey)


@pytest.fixture(scope="module")
def frames(tmp_path_factory):
    folder = tmp_path_factory.mktemp("browser")
    result = simulate_shot(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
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
