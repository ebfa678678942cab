"""Benchmark: how fast the shot lab answers, headless, against a naive redraw.

    python benchmarks/shot_lab.py

Measures, with the server-less 3D view attached as a browser would attach it (every scene command is
packed and handed to the widget channel):

- Shoot on the default shot: press -> outcome, diagnosis, joint plot and 3D view updated (goal: median
  at most 150 ms);
- one slider move of the hoop: the markers redrawn and the planner's verdict line updated (goal: median
  at most 50 ms);
- one teach-pendant slider move.

The peer is a naive redraw, run in the same process: for Shoot, a fresh ``plot_joints`` figure laid out
by constrained layout and saved as PNG, and the throw built key by key through meshcat's ``Animation`` API;
for a slider move (with no verdict), the markers redrawn and the whole standalone page (about 1 MB)
rewritten for a view to reload. Prints medians and the ratios.
"""

import io
import statistics
import tempfile
import time
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")

from basketbro_edu import court  # noqa: E402
from basketbro_edu.arm import Arm  # noqa: E402
from basketbro_edu.shot import simulate_shot  # noqa: E402
from basketbro_edu.viz import plots  # noqa: E402
from basketbro_edu.viz.scene import Scene, joint_transforms, translation  # noqa: E402
from basketbro_edu.viz.widgets import JointSliders, ShotLab  # noqa: E402

REPEAT = 15


def median_ms(function, repeat=REPEAT):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def watched(panel):
    """``panel`` with its 3D view shown as a browser shows it: commands are forwarded from now on."""
    panel.view.frame._shown = True
    return panel


def naive_shot(scene, arm):
    """The shot as the lab drew it before: simulate, a new joint figure and its PNG, the animation key by key."""
    import meshcat.animation

    result = simulate_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
    figure = plots.plot_joints(result)
    figure.savefig(io.BytesIO(), format="png", dpi=80)
    animation = meshcat.animation.Animation(default_framerate=30)
    t = result.t
    samples = np.searchsorted(t, t[0] + np.arange(int((t[-1] - t[0]) * 30) + 1) / 30 + 1e-9, side="right") - 1
    for k, i in enumerate(samples):
        with animation.at_frame(scene.vis, k) as frame:
            for path, T in joint_transforms(result.q[i]).items():
                frame[f"basketbro/arm/{path}"].set_transform(T)
            frame["basketbro/ball"].set_transform(translation(result.ball_position[i]))
    scene.vis.set_animation(animation)


def naive_marker_move(scene, page, hoop_x):
    """A marker slider as the lab handled it before: redraw the markers, rewrite the page the view reloads."""
    scene.set_release(court.DEFAULT_RELEASE)
    scene.set_hoop([hoop_x, 0.0, court.DEFAULT_HOOP[2]])
    scene.save(page)


def main():
    lab = watched(ShotLab(backend="static"))
    lab.shoot()  # warm up: imports, fonts, the first full draw of the joint figure
    shoot = median_ms(lab.shoot)
    peer_scene = Scene(backend="static")
    naive_shot(peer_scene, Arm())
    naive = median_ms(lambda: naive_shot(peer_scene, Arm()), 7)

    values = iter([4.0, 4.5] * REPEAT)
    slider = median_ms(lambda: setattr(lab.hoop_sliders[0], "value", next(values)))
    with tempfile.TemporaryDirectory() as folder:
        values = iter([4.0, 4.5] * REPEAT)
        naive_move = median_ms(lambda: naive_marker_move(peer_scene, Path(folder) / "lab.html", next(values)))
    verdict = median_ms(lab.verdict)
    pendant = watched(JointSliders(Arm(), backend="static"))
    angles = iter([0.3, 0.6] * REPEAT)
    pendant_move = median_ms(lambda: setattr(pendant.sliders[1], "value", next(angles)))
    print(f"{'what (median, headless)':<58} {'time':>10} {'goal':>8} {'vs naive':>12}")
    print(f"{'Shoot, default shot: outcome, plot and 3D view updated':<58} {shoot:>7.1f} ms {'150 ms':>8} "
          f"{naive / shoot:>10.1f}x")
    print(f"{'  naive redraw (new figure + PNG, key-by-key animation)':<58} {naive:>7.1f} ms")
    print(f"{'hoop slider moved: markers redrawn and verdict line updated':<58} {slider:>7.1f} ms {'50 ms':>8} "
          f"{naive_move / slider:>10.1f}x")
    print(f"{'  of which the verdict (plan_shot only)':<58} {verdict:>7.1f} ms")
    print(f"{'  naive move (markers redrawn, 1 MB page rewritten, no verdict)':<66} {naive_move:.1f} ms")
    print(f"{'teach-pendant slider moved: arm redrawn, tip text updated':<58} {pendant_move:>7.1f} ms")


if __name__ == "__main__":
    main()
