"""The shot lab and the teach pendant, driven headless: set sliders, click Shoot, read what the lab shows."""

import html

import matplotlib

matplotlib.use("Agg")

import matplotlib.text

import numpy as np
import pytest
import umsgpack

from basketbro_edu import court, shot
from basketbro_edu.arm import Arm
from basketbro_edu.viz import scene
from basketbro_edu.viz.widgets import JointSliders, ShotLab


@pytest.fixture
def lab(tmp_path):
    lab = ShotLab(backend="static")
    yield lab
    lab.close()


def _set(sliders, values):
    for slider, value in zip(sliders, values):
        slider.value = float(value)


def _animation(lab):
    return [c for c in lab.scene.window.commands if c["type"] == "set_animation"]


def test_the_lab_starts_on_the_default_scene_with_its_verdict_and_no_empty_image(lab):
    np.testing.assert_allclose(lab.release, court.DEFAULT_RELEASE)
    np.testing.assert_allclose(lab.hoop, court.DEFAULT_HOOP)
    for slider in lab.release_sliders + lab.hoop_sliders + [lab.speed_scale]:
        assert slider.continuous_update is True  # the verdict follows a dragged slider
    assert lab.result is None and lab.plot.value == b""
    assert lab.plot.layout.display == "none"  # no broken-image icon before the first shot
    assert "MADE" in lab.outcome.value and "predicted" in lab.outcome.value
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
    last = scene.keyframe_values(ball["clip"]["tracks"][0])[1][-1]
    np.testing.assert_allclose(last, result.ball_position[-1], atol=1e-9)
    rim = [c for c in lab.scene.window.commands if c["type"] == "set_transform" and c["path"].endswith("hoop/rim")]
    np.testing.assert_allclose(np.array(rim[-1]["matrix"]).reshape(4, 4).T[:3, 3], [4.0, 0.5, 1.55])
    assert lab.plot.layout.display is None
    # The diagnosis is said once: in the text, not again as the plot's title.
    assert all(result.diagnosis not in text.get_text() for text in lab.figure.findobj(matplotlib.text.Text))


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


def test_the_teach_pendant_moves_the_arm_and_reports_the_tip():
    pendant = JointSliders(Arm(), backend="static")
    q = np.array([0.5, 0.3, 1.2, -0.4])
    _set(pendant.sliders, q)
    np.testing.assert_allclose(pendant.q, q)
    p = Arm().fk(q)
    assert f"({p[0]:+.3f}, {p[1]:+.3f}, {p[2]:+.3f}) m" in pendant.tip.value
    elbow = [c for c in pendant.scene.window.commands if c["type"] == "set_transform" and c["path"].endswith("tilt/elbow")]
    np.testing.assert_allclose(np.array(elbow[-1]["matrix"]).reshape(4, 4).T[0, 3], 1.0 + 1.2)
    assert all(s.continuous_update is True for s in pendant.sliders)  # the arm follows a dragged slider
    pendant.close()


def test_the_locked_pendant_cannot_extend_the_arm():
    pendant = JointSliders(Arm(lock_prismatic=True), backend="static")
    assert pendant.sliders[2].disabled and pendant.sliders[2].max == 0.0
    assert not any(s.disabled for k, s in enumerate(pendant.sliders) if k != 2)
    pendant.close()


PNG = b"\x89PNG\r\n\x1a\n"


def _page_state(lab):
    """(animations of the scene the 3D view shows, the ball's position there): what a view appearing now receives."""
    commands = [umsgpack.unpackb(c) for c in lab.scene.window.scene_commands()]
    animations = [c["animations"] for c in commands if c["type"] == "set_animation"]
    ball = [c for c in commands if c["type"] == "set_transform" and c["path"].endswith("basketbro/ball")]
    return animations, np.array(ball[-1]["matrix"]).reshape(4, 4).T[:3, 3]


def _shoot_a_good_shot(lab):
    lab.shoot_button.click()
    assert lab.result is not None and lab.figure is not None and lab.plot.value[:8] == PNG
    animations, _ = _page_state(lab)
    assert len(animations) == 1 and len(animations[0]) > 0  # the view plays this throw
    assert "No throw shown" not in lab.view.notice.value and lab.view.frame.layout.display is None


def _broken(*args, **kwargs):
    raise RuntimeError("the tracker diverged")


FAILURES = {
    "hoop at the release point": lambda lab, patch: _set(lab.hoop_sliders, lab.release),
    "a NaN slider": lambda lab, patch: setattr(lab.release_sliders[0], "value", float("nan")),
    "an exception in the simulator": lambda lab, patch: patch.setattr(shot, "simulate_shot", _broken),
}


@pytest.mark.parametrize("failure", FAILURES)
def test_a_failed_shot_takes_the_previous_throw_off_the_screen(lab, monkeypatch, failure):
    _shoot_a_good_shot(lab)
    FAILURES[failure](lab, monkeypatch)
    lab.shoot_button.click()
    assert "cannot be simulated" in lab.outcome.value  # the message stays
    assert lab.result is None and lab.figure is None and lab.plot.value == b""  # no joint plot of the old throw
    animations, ball = _page_state(lab)
    assert animations == [[]]  # the page the view shows plays nothing
    np.testing.assert_allclose(ball, court.DEFAULT_PILE)  # the ball lies at the pile, not in the old flight
    assert "No throw shown" in lab.view.notice.value and lab.view.frame.layout.display is None
    monkeypatch.undo()
    _set(lab.hoop_sliders, court.DEFAULT_HOOP)
    _set(lab.release_sliders, court.DEFAULT_RELEASE)
    _shoot_a_good_shot(lab)  # the next good shot is shown again, without the notice


def test_a_shot_that_cannot_be_drawn_shows_no_old_picture(lab, monkeypatch):
    from basketbro_edu.viz import plots

    _shoot_a_good_shot(lab)

    def no_plot(*args, **kwargs):
        raise RuntimeError("no fonts")

    monkeypatch.setattr(plots.JointPlot, "png", no_plot)
    result = lab.shoot()
    assert result is not None and result.outcome.upper() in lab.outcome.value
    assert "could not draw this shot: no fonts" in lab.diagnosis.value
    assert lab.figure is None and lab.plot.value == b"" and lab.plot.layout.display == "none"
    assert _page_state(lab)[0] == [[]] and "No throw shown" in lab.view.notice.value


def test_moving_a_marker_after_a_shot_stops_the_old_throw(lab):
    _shoot_a_good_shot(lab)
    png = lab.plot.value
    lab.hoop_sliders[0].value = 5.0
    animations, ball = _page_state(lab)
    assert animations == [[]] and np.allclose(ball, court.DEFAULT_PILE)
    assert "markers moved" in lab.view.notice.value
    assert lab.plot.value == png  # the joint plot is the last shot's record, titled with its outcome
    _shoot_a_good_shot(lab)
    assert "markers moved" not in lab.view.notice.value


def test_the_locked_arm_with_the_secondary_task_on_gets_a_note_not_a_traceback(lab, monkeypatch):
    calls, original = [], shot.simulate_shot

    def spy(arm, release, hoop, **options):
        calls.append(options)
        return original(arm, release, hoop, **options)

    monkeypatch.setattr(shot, "simulate_shot", spy)
    lab.secondary.value = True
    assert lab.options()["secondary"] == "home" and not lab.secondary.disabled
    lab.lock.value = True
    assert lab.secondary.disabled  # no redundancy: nothing for the secondary task to use
    result = lab.shoot()
    assert "secondary" not in calls[-1]
    assert result is not None and result.outcome.upper() in lab.outcome.value
    assert "secondary task was not used" in lab.diagnosis.value
    lab.lock.value = False
    assert not lab.secondary.disabled and lab.options()["secondary"] == "home"


def test_the_preview_draws_the_board_behind_the_rim_as_seen_from_the_release():
    lab = ShotLab(backend="static")
    lab.release_sliders[0].value, lab.hoop_sliders[0].value = 3.0, 0.5  # the hoop between release and shoulder
    drawn = lab.scene.hoop
    assert drawn.backboard_center[0] < drawn.center[0]  # behind the rim from x = 3 is toward -x
    lab.close()


def test_the_verdict_follows_every_control_and_is_the_planners(lab):
    from basketbro_edu.planner import plan_shot

    lab.speed_scale.value = 0.3
    _set(lab.hoop_sliders, [9.5, 0.0, 4.0])  # far and high: more speed than 0.3 of the limits allow
    plan = plan_shot(lab.arm(), lab.release, lab.hoop, **lab.options())
    assert plan.expected_outcome != "made"
    assert plan.expected_outcome.upper() in lab.outcome.value and html.escape(plan.reason) in lab.outcome.value
    lab.speed_scale.value = 3.0  # the same hoop with three times the speed limits
    plan = plan_shot(lab.arm(), lab.release, lab.hoop, **lab.options())
    assert plan.expected_outcome.upper() in lab.outcome.value and "predicted" in lab.outcome.value
    lab.lock.value = True
    assert plan_shot(lab.arm(), lab.release, lab.hoop).expected_outcome.upper() in lab.outcome.value
    assert lab.result is None  # the verdict never runs the shot


def _front_end(view, monkeypatch):
    """Stand in for a browser showing ``view``: say hello as the front end does, record what the kernel sends."""
    sent = []
    monkeypatch.setattr(view, "send", lambda content, buffers=None: sent.append((content, list(buffers or []))))
    view._on_message(view, {"type": "hello", "view": "v1", "bundle": True}, [])
    return sent


def test_the_3d_view_is_updated_in_place_on_a_slider_move_and_on_shoot(lab, monkeypatch):
    view = lab.view.frame
    sent = _front_end(view, monkeypatch)
    assert [content["type"] for content, _ in sent] == ["bundle", "scene"]
    assert sent[1][0]["view"] == "v1" and sent[1][1] == lab.scene.window.scene_commands()
    sent.clear()
    lab.hoop_sliders[0].value = 5.0
    moved = [umsgpack.unpackb(b) for content, buffers in sent for b in buffers]
    assert all(content["type"] == "commands" for content, _ in sent)
    assert any(c["path"].endswith("hoop/rim") and c["type"] == "set_transform" for c in moved)
    sent.clear()
    lab.shoot_button.click()
    assert lab.view.frame is view  # the same view, sent the new commands: never rebuilt
    shot_commands = [umsgpack.unpackb(b) for _, buffers in sent for b in buffers]
    assert [c for c in shot_commands if c["type"] == "set_animation" and c["animations"]]


def test_the_teach_pendant_moves_the_arm_in_the_view_it_already_shows(monkeypatch):
    pendant = JointSliders(Arm(), backend="static")
    sent = _front_end(pendant.view.frame, monkeypatch)
    sent.clear()
    pendant.sliders[1].value = 0.7
    paths = [umsgpack.unpackb(b)["path"] for _, buffers in sent for b in buffers]
    assert any(path.endswith("arm/pan/tilt") for path in paths)
    pendant.close()


def test_a_quickened_throw_is_said_in_the_diagnosis(lab):
    _set(lab.release_sliders, [-0.3, 0.1, -0.1])  # behind the shoulder: the planner quickens the flick
    _set(lab.hoop_sliders, [8.4, 0.0, 2.8])
    lab.shoot_button.click()
    assert lab.result.plan.quickened
    assert "quickened to" in lab.diagnosis.value and "Traceback" not in lab.diagnosis.value
