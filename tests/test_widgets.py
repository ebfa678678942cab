"""The shot lab and the teach pendant, driven headless: set sliders, click Shoot, read what the lab shows."""

import html

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

from basketbro_edu import court, shot
from basketbro_edu.arm import Arm
from basketbro_edu.viz.widgets import JointSliders, ShotLab


@pytest.fixture
def lab(tmp_path):
    lab = ShotLab(backend="static", page=tmp_path / "lab.html")
    yield lab
    lab.close()


def _set(sliders, values):
    for slider, value in zip(sliders, values):
        slider.value = float(value)


def _animation(lab):
    return [c for c in lab.scene.window.commands if c["type"] == "set_animation"]


def test_the_lab_starts_on_the_default_scene_with_continuous_update_off(lab):
    np.testing.assert_allclose(lab.release, court.DEFAULT_RELEASE)
    np.testing.assert_allclose(lab.hoop, court.DEFAULT_HOOP)
    for slider in lab.release_sliders + lab.hoop_sliders + [lab.speed_scale]:
        assert slider.continuous_update is False
    assert lab.result is None and lab.plot.value == b""
    assert "application/vnd.jupyter.widget-view+json" in lab._repr_mimebundle_()


def test_shoot_shows_the_outcome_the_diagnosis_the_joint_plot_and_the_throw(lab):
    _set(lab.hoop_sliders, [4.0, 0.5, 1.55])
    lab.shoot_button.click()
    result = lab.result
    expected = shot.simulate_shot(Arm(), lab.release, [4.0, 0.5, 1.55])
    assert result.outcome == expected.outcome and result.diagnosis == expected.diagnosis
    assert result.outcome.upper() in lab.outcome.value
    assert html.escape(result.diagnosis) in lab.diagnosis.value
    # The joint plot is this throw's, and the image widget holds it as a PNG.
    first = lab.figure.axes[0].lines[0]
    np.testing.assert_array_equal(first.get_ydata(), result.q[:, 0])
    assert lab.plot.value[:8] == b"\x89PNG\r\n\x1a\n"
    # The scene received the animation of this throw, and the hoop where the sliders put it.
    ball = next(a for a in _animation(lab)[-1]["animations"] if a["path"].endswith("basketbro/ball"))
    last = ball["clip"]["tracks"][0]["keys"][-1]["value"]
    np.testing.assert_allclose(last, result.ball_position[-1], atol=1e-9)
    rim = [c for c in lab.scene.window.commands if c["type"] == "set_transform" and c["path"].endswith("hoop/rim")]
    np.testing.assert_allclose(np.array(rim[-1]["matrix"]).reshape(4, 4).T[:3, 3], [4.0, 0.5, 1.55])
    assert "lab.html?v=" in lab.view.html.value  # the 3D view shows the rewritten page


def test_the_options_reach_the_simulator(lab, monkeypatch):
    calls, original = [], shot.simulate_shot

    def spy(arm, release, hoop, **options):
        calls.append((arm, release, hoop, options))
        return original(arm, release, hoop, **options)

    monkeypatch.setattr(shot, "simulate_shot", spy)
    lab.strategy.value = "fixed"
    lab.speed_scale.value = 0.5
    lab.secondary.value = True
    _set(lab.release_sliders, [0.5, 0.2, 1.0])
    lab.shoot_button.click()
    assert "cannot be simulated" not in lab.outcome.value, lab.outcome.value
    arm, release, hoop, options = calls[-1]
    assert not arm.lock_prismatic
    np.testing.assert_allclose(arm.qdot_max, Arm().qdot_max * 0.5)
    np.testing.assert_allclose(release, [0.5, 0.2, 1.0])
    np.testing.assert_allclose(hoop, court.DEFAULT_HOOP)
    assert options == {"strategy": "fixed", "secondary": "home"}
    lab.secondary.value = False
    lab.lock.value = True
    lab.shoot_button.click()
    arm, _, _, options = calls[-1]
    assert arm.lock_prismatic and arm.q_max[2] == 0.0 and options == {"strategy": "fixed"}


def test_a_release_outside_the_workspace_is_explained_not_raised(lab):
    lab.lock.value = True
    _set(lab.release_sliders, [0.0, 0.0, 4.0])  # 4 m above the shoulder: the locked arm reaches 2 m
    lab.shoot_button.click()
    assert lab.result.outcome == "unreachable"
    assert "UNREACHABLE" in lab.outcome.value
    assert lab.result.diagnosis and html.escape(lab.result.diagnosis) in lab.diagnosis.value


def test_any_failure_inside_the_simulation_becomes_a_message(lab, monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("the tracker diverged")

    monkeypatch.setattr(shot, "simulate_shot", broken)
    assert lab.shoot() is None
    assert "cannot be simulated" in lab.outcome.value and "the tracker diverged" in lab.outcome.value
    assert lab.result is None


def test_moving_a_marker_slider_moves_the_marker_in_the_scene(lab):
    lab.release_sliders[2].value = 1.5
    marker = [c for c in lab.scene.window.commands if c["type"] == "set_transform" and c["path"].endswith("/release")]
    np.testing.assert_allclose(np.array(marker[-1]["matrix"]).reshape(4, 4).T[:3, 3], [0.8, 0.0, 1.5])


def test_the_teach_pendant_moves_the_arm_and_reports_the_tip(tmp_path):
    pendant = JointSliders(Arm(), backend="static", page=tmp_path / "pendant.html")
    q = np.array([0.5, 0.3, 1.2, -0.4])
    _set(pendant.sliders, q)
    np.testing.assert_allclose(pendant.q, q)
    p = Arm().fk(q)
    assert f"({p[0]:+.3f}, {p[1]:+.3f}, {p[2]:+.3f}) m" in pendant.tip.value
    elbow = [c for c in pendant.scene.window.commands if c["type"] == "set_transform" and c["path"].endswith("tilt/elbow")]
    np.testing.assert_allclose(np.array(elbow[-1]["matrix"]).reshape(4, 4).T[0, 3], 1.0 + 1.2)
    assert all(s.continuous_update is False for s in pendant.sliders)
    pendant.close()


def test_the_locked_pendant_cannot_extend_the_arm(tmp_path):
    pendant = JointSliders(Arm(lock_prismatic=True), backend="static", page=tmp_path / "pendant.html")
    assert pendant.sliders[2].disabled and pendant.sliders[2].max == 0.0
    assert not any(s.disabled for k, s in enumerate(pendant.sliders) if k != 2)
    pendant.close()
