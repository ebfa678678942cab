"""Whole shots: the README's claims on thousands of random configurations (batched), ShotResult, make maps."""

import numpy as np
import pytest

from basketbro_edu import court
from basketbro_edu.arm import Arm
from basketbro_edu.hoop import shot_hoops
from basketbro_edu.planner import ShotOptions, plan_shot, predict
from basketbro_edu.shot import CHUNK, LONG_MAP_CHUNKS, MakeMap, make_map, simulate_shot

MODES = [False, True]
GENEROUS = [50.0, 50.0, 50.0, 50.0]


def random_releases(arm, rng, n):
    """Reachable release points above the shoulder's floor, away from the pan axis."""
    reach = 1.9 if arm.lock_prismatic else 3.0
    found = []
    while len(found) < n:
        p = np.array([*rng.uniform(-reach, reach, 2), rng.uniform(0.0, 0.8 * reach)])
        if 0.3 < np.linalg.norm(p[:2]) and np.linalg.norm(p) < reach and arm.reachable(p):
            found.append(p)
    return found


#: Releases closer than this to a singular configuration (the best closed-form branch's smallest singular
#: value of J, m/rad) are left out of the generous-limits claim: a joint speed there grows like |v0| / sigma,
#: so no finite limit makes every shot (a 10 m/s throw at 0.2 m/rad needs about 50 rad/s).
WELL_CONDITIONED = 0.2


def workspace_releases(arm, rng, n):
    """Releases drawn uniformly from the arm's whole workspace (|p| < 5 m free, < 2 m locked) with the ball
    above the floor, at least ``WELL_CONDITIONED`` from every singular configuration."""
    reach = 2.0 + float(arm.q_max[2])
    found = []
    while len(found) < n:
        p = rng.uniform(-reach, reach, 3)
        if (np.linalg.norm(p) >= reach or p[2] <= court.FLOOR_Z + court.BALL_RADIUS + 0.01
                or not arm.reachable(p)):
            continue
        if arm.min_singular_value(arm.ik_solutions(p).configurations).max() >= WELL_CONDITIONED:
            found.append(p)
    return found


def random_hoops(release, rng, n):
    """Hoops 2.5 to 8 m away horizontally in any direction, rim 0.5 to 2.5 m above the shoulder."""
    angle, distance = rng.uniform(-np.pi, np.pi, n), rng.uniform(2.5, 8.0, n)
    return np.stack([release[0] + distance * np.cos(angle), release[1] + distance * np.sin(angle),
                     rng.uniform(0.5, 2.5, n)], axis=1)


def random_maps(arm, seed, releases=10, hoops=100, sample=random_releases, **kwargs):
    """(release, hoops, MakeMap) for releases x hoops = 1,000 random configurations."""
    rng = np.random.default_rng(seed)
    out = []
    for release in sample(arm, rng, releases):
        centres = random_hoops(release, rng, hoops)
        out.append((release, centres, make_map(arm, release, centres, **kwargs)))
    return out


@pytest.mark.parametrize("lock", MODES)
def test_with_generous_velocity_limits_every_shot_from_a_reachable_release_is_made(lock):
    arm = Arm(lock_prismatic=lock, qdot_max=GENEROUS)
    maps = random_maps(arm, 10 + lock, sample=workspace_releases)
    releases = np.array([release for release, _, _ in maps])
    # the releases really span the workspace: far out (beyond the old 3 m for the free arm), low and high
    assert np.linalg.norm(releases, axis=1).max() > (1.7 if lock else 4.0)
    assert releases[:, 2].min() < -0.5 and releases[:, 2].max() > 0.5
    outcomes = np.concatenate([m.outcome for _, _, m in maps])
    reasons = np.concatenate([m.reason for _, _, m in maps])
    assert outcomes.size == 1000
    # every miss is a release whose windup or follow-through would pass a position limit: no speed limit binds
    missed = outcomes != "made"
    assert np.all(np.char.find(reasons[missed], "position limit") >= 0), reasons[missed]
    assert np.mean(outcomes == "made") >= 0.98, np.unique(outcomes, return_counts=True)


@pytest.mark.parametrize("lock", MODES)
def test_with_default_limits_every_feasible_plan_is_made_and_the_rest_say_why(lock):
    maps = random_maps(Arm(lock_prismatic=lock), 20 + lock)
    feasible = np.concatenate([m.feasible for _, _, m in maps])
    outcome = np.concatenate([m.outcome for _, _, m in maps])
    reason = np.concatenate([m.reason for _, _, m in maps])
    assert feasible.size == 1000 and feasible.any() and not feasible.all()
    assert np.all(outcome[feasible] == "made")
    assert np.all(reason[feasible] == "") and np.all(reason[~feasible] != "")


@pytest.mark.parametrize("lock", MODES)
def test_expected_outcome_equals_the_simulated_outcome(lock):
    arm = Arm(lock_prismatic=lock)
    rng = np.random.default_rng(30 + lock)
    # the batched pipeline (make_map: fly_outcomes) against single shots (simulate_shot: fly), 1,000 cases
    # in the maps and 40 single throws drawn from them, plus plan_shot against simulate_shot
    for release, centres, result in random_maps(arm, 30 + lock):
        for i in rng.choice(len(centres), 4, replace=False):
            shot = simulate_shot(arm, release, centres[i])
            assert shot.outcome == result.outcome[i] == shot.plan.expected_outcome
            assert plan_shot(arm, release, centres[i]).expected_outcome == shot.outcome
            assert shot.plan.feasible == result.feasible[i]


@pytest.mark.parametrize("lock", MODES)
@pytest.mark.parametrize("strategy", ["fixed", "planned"])
def test_no_sample_of_a_clamped_shot_exceeds_a_limit(lock, strategy):
    arm = Arm(lock_prismatic=lock, qdot_max=[2.0, 2.5, 2.0, 3.5])  # tight: many joints saturate
    rng = np.random.default_rng(40 + lock)
    opts = ShotOptions(strategy=strategy)
    saturated = 0
    for release in random_releases(arm, rng, 5):
        tracked = predict(arm, release, shot_hoops(random_hoops(release, rng, 200), release), opts,
                          record=True).tracked
        assert np.all(np.abs(tracked.qdot) <= arm.qdot_max)
        assert np.all((tracked.q >= arm.q_min) & (tracked.q <= arm.q_max))
        saturated += tracked.saturated.any(axis=(1, 2)).sum()
    assert saturated > 100  # the limits really bound


@pytest.mark.parametrize("lock", MODES)
def test_when_no_limit_binds_the_ball_leaves_with_v0(lock):
    arm = Arm(lock_prismatic=lock, qdot_max=GENEROUS)
    rng = np.random.default_rng(50 + lock)
    opts = ShotOptions()
    for release in random_releases(arm, rng, 5):
        prediction = predict(arm, release, shot_hoops(random_hoops(release, rng, 200), release), opts)
        assert not prediction.tracked.saturated_in_segment.any()
        np.testing.assert_allclose(prediction.velocity, prediction.choice.v0, atol=1e-9)
        np.testing.assert_allclose(prediction.position, np.broadcast_to(release, prediction.position.shape),
                                   atol=1e-9)


@pytest.mark.parametrize("lock", MODES)
def test_a_shot_result_holds_the_whole_throw(lock):
    arm = Arm(lock_prismatic=lock)
    result = simulate_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
    K = len(result.t)
    assert result.q.shape == result.qdot.shape == result.saturated.shape == (K, 4)
    assert result.tip.shape == result.ball_position.shape == result.ball_velocity.shape == (K, 3)
    np.testing.assert_allclose(result.phase_times, [0.0, 3.0, 6.0, 9.0])
    assert result.t_release == pytest.approx(6.0) and result.made and result.outcome == "made"
    np.testing.assert_allclose(result.q[0], arm.home)
    np.testing.assert_allclose(result.q[np.searchsorted(result.t, 9.0 - 1e-9):], np.tile(arm.home, (1, 1)),
                               atol=1e-9)
    kinds = [e.kind for e in result.events]
    assert kinds[:2] == ["pickup", "release"] and kinds[-1] == "made"
    states = list(dict.fromkeys(result.ball_state))
    assert states[:3] == ["ground", "held", "free"]
    held = result.ball_state == "held"
    np.testing.assert_allclose(result.ball_position[held], result.tip[held])
    ground = result.ball_position[result.ball_state == "ground"]
    np.testing.assert_allclose(ground, np.broadcast_to(court.DEFAULT_PILE, ground.shape))
    assert result.release_velocity_error < 1e-9 and result.diagnosis.startswith("Made")
    assert result.plan.lock_prismatic == lock and result.tracking == "clamped"
    np.testing.assert_array_equal(result.qdot_max, arm.qdot_max)


def test_an_unreachable_release_keeps_the_arm_home_and_says_what_to_move():
    arm = Arm(lock_prismatic=True)
    result = simulate_shot(arm, [0.0, 0.0, 2.31], court.DEFAULT_HOOP)
    assert result.outcome == "unreachable" and not result.made and result.events == ()
    np.testing.assert_allclose(result.q, np.tile(arm.home, (len(result.t), 1)))
    assert np.all(result.ball_state == "ground")
    assert "move it closer" in result.diagnosis and "2.31" in result.diagnosis


def test_make_map_is_a_frozen_record_and_reports_progress(capsys):
    hoops = np.array([court.DEFAULT_HOOP, [40.0, 0.0, 1.55], court.DEFAULT_HOOP + [1.0, 1.0, 0.0]])
    result = make_map(Arm(), court.DEFAULT_RELEASE, hoops, progress=True, chunk=2)
    assert isinstance(result, MakeMap)
    assert result.outcome.tolist() == ["made", "missed", "made"]
    assert result.reason[1].startswith("needs") and result.peak_speed_ratio[1] > 1
    assert result.release_speed.shape == (3,) and np.all(result.release_speed > 0)
    assert "3/3 hoops" in capsys.readouterr().err
    with pytest.raises(AttributeError):
        result.outcome = None
    unreachable = make_map(Arm(lock_prismatic=True), [0.0, 0.0, 2.5], hoops)
    assert np.all(unreachable.outcome == "unreachable") and np.all(np.isnan(unreachable.release_speed))


def test_the_secondary_pull_toward_home_and_quintic_splines_still_score():
    arm = Arm()
    for kwargs in (dict(secondary="home"), dict(spline="quintic"), dict(strategy="clean_entry", secondary="home")):
        result = simulate_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP, **kwargs)
        assert result.outcome == result.plan.expected_outcome
    home = plan_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP, secondary="home")
    plain = plan_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
    span = arm.q_max - arm.q_min
    assert np.max(np.abs(home.q_rel - arm.home) / span) <= np.max(np.abs(plain.q_rel - arm.home) / span)


@pytest.mark.parametrize("kwargs, name", [(dict(progress="yes"), "progress"), (dict(chunk=0), "chunk"),
                                          (dict(hoops=[[1.0, 2.0]]), "hoops")])
def test_make_map_rejects_bad_arguments_by_name(kwargs, name):
    arguments = dict(hoops=[court.DEFAULT_HOOP])
    arguments.update(kwargs)
    with pytest.raises(ValueError, match=name):
        make_map(Arm(), court.DEFAULT_RELEASE, arguments.pop("hoops"), **arguments)


def test_a_clamped_throw_that_recovers_is_not_said_to_leave_at_the_wrong_speed():
    # The report's fixed 1 s flight from the default scene clamps d at its position limit during the windup;
    # re-splining recovers before the release, and the diagnosis must say so rather than "6.43 instead of 6.43".
    result = simulate_shot(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP, strategy="fixed")
    assert result.saturated.any() and result.release_velocity_error < 1e-6
    assert "recovered" in result.diagnosis and "instead of" not in result.diagnosis


def test_the_backboard_stands_behind_the_rim_as_the_shooter_sees_it():
    # a release far out with the hoop between it and the shoulder: a board facing the shoulder was hit from behind
    arm, release, hoop = Arm(qdot_max=GENEROUS), np.array([2.919, -0.523, 1.044]), np.array([0.41, -0.072, 1.196])
    result = simulate_shot(arm, release, hoop)
    assert result.outcome == "made", result.diagnosis
    assert "backboard" not in [e.kind for e in result.events]
    toward = (release - hoop) * [1.0, 1.0, 0.0]
    np.testing.assert_allclose(result.hoop.facing, toward / np.linalg.norm(toward), atol=1e-12)
    assert np.dot(release - result.hoop.backboard_center, result.hoop.facing) > 0  # the shooter is in front
    assert plan_shot(arm, release, hoop).expected_outcome == "made"
    assert make_map(arm, release, [hoop, hoop + [0.1, 0.0, 0.0]]).outcome.tolist() == ["made", "made"]


def test_a_hoop_object_is_used_as_given():
    from basketbro_edu.hoop import Hoop

    arm, release, centre = Arm(qdot_max=GENEROUS), np.array([2.919, -0.523, 1.044]), np.array([0.41, -0.072, 1.196])
    shoulder_facing = Hoop(centre)   # the Hoop's own default: the board faces the shoulder, here away from the shooter
    result = simulate_shot(arm, release, shoulder_facing, strategy="min_speed")
    assert result.hoop is shoulder_facing
    assert result.outcome == "missed" and "backboard" in [e.kind for e in result.events]
    assert make_map(arm, release, [shoulder_facing], strategy="min_speed").outcome.tolist() == ["missed"]
    # the planner's search finds the lob that clears the board, as given, and drops in
    lob = simulate_shot(arm, release, shoulder_facing)
    assert lob.hoop is shoulder_facing and lob.outcome == "made" and "backboard" not in [e.kind for e in lob.events]
    assert lob.plan.flight_time > result.plan.flight_time


def test_progress_by_default_draws_the_bar_on_long_maps_and_not_on_short_ones(capsys):
    arm, release = Arm(), court.DEFAULT_RELEASE
    long = np.tile(court.DEFAULT_HOOP, (LONG_MAP_CHUNKS * 2 + 1, 1)) + np.linspace(0, 1, LONG_MAP_CHUNKS * 2 + 1)[:, None]
    make_map(arm, release, long, chunk=2)
    err = capsys.readouterr().err
    done = [int(part.split("/")[0].split()[-1]) for part in err.split("\r")[1:]]
    assert done == [0, *range(2, len(long), 2), len(long)]  # updated after every chunk
    assert err.endswith(f"{len(long)}/{len(long)} hoops\n")
    make_map(arm, release, long[:-1], chunk=2)  # LONG_MAP_CHUNKS chunks: short
    assert capsys.readouterr().err == ""
    make_map(arm, release, long[:3], chunk=2, progress=True)
    assert "3/3 hoops" in capsys.readouterr().err
    make_map(arm, release, long, chunk=2, progress=False)
    assert capsys.readouterr().err == ""


def test_a_long_map_with_the_default_chunk_updates_the_bar_several_times(capsys):
    # 10,000 hoops lying on the floor: each is refused without a throw, so the map is quick to run
    hoops = np.tile([4.5, 0.0, court.FLOOR_Z], (10_000, 1))
    result = make_map(Arm(), court.DEFAULT_RELEASE, hoops)
    assert np.all(result.outcome == "unreachable")
    assert capsys.readouterr().err.count("\r") >= 5 and 10_000 > LONG_MAP_CHUNKS * CHUNK


def test_make_map_marks_a_hoop_it_cannot_aim_at_and_computes_the_rest():
    arm, release = Arm(), court.DEFAULT_RELEASE
    good = np.array([court.DEFAULT_HOOP, court.DEFAULT_HOOP + [0.5, 0.5, 0.0]])
    hoops = np.array([good[0], release, [4.5, 0.0, court.FLOOR_Z - 0.2], good[1]])
    result = make_map(arm, release, hoops, chunk=3)
    assert result.outcome.tolist() == ["made", "unreachable", "unreachable", "made"]
    assert "release point" in result.reason[1] and result.reason[1].endswith("move it away")
    assert "is not above the floor" in result.reason[2]
    assert np.all(np.isnan(result.release_speed[1:3])) and not result.feasible[1:3].any()
    alone = make_map(arm, release, good)
    np.testing.assert_array_equal(result.outcome[[0, 3]], alone.outcome)
    np.testing.assert_array_equal(result.release_speed[[0, 3]], alone.release_speed)


def test_a_missed_shot_ends_its_events_with_the_miss_and_a_made_one_with_the_make():
    missed = simulate_shot(Arm(), court.DEFAULT_RELEASE, [court.DEFAULT_RELEASE[0] + 28.0, 0.0, 1.55])
    assert missed.outcome == "missed"
    kinds = [e.kind for e in missed.events]
    assert kinds[-1] == "missed" and kinds[-2] in ("floor", "out_of_time") and "made" not in kinds
    assert missed.events[-1].t == missed.events[-2].t
    np.testing.assert_array_equal(missed.events[-1].position, missed.events[-2].position)
    made = simulate_shot(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
    assert [e.kind for e in made.events][-1] == "made" and "missed" not in [e.kind for e in made.events]
    unreachable = simulate_shot(Arm(lock_prismatic=True), [0.0, 0.0, 2.31], court.DEFAULT_HOOP)
    assert unreachable.events == ()


def test_the_make_window_holds_the_planned_throw_and_its_margins_are_its_extent():
    from basketbro_edu.results import MakeWindow
    from basketbro_edu.shot import make_window
    from basketbro_edu.viz.plots import plot_make_window

    result = simulate_shot(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
    window = make_window(result, resolution=201)
    assert isinstance(window, MakeWindow) and window.made.shape == (201, 201)
    angle, speed = window.chosen
    i, j = np.searchsorted(window.speed, speed), np.searchsorted(window.launch_angle, angle)
    assert window.made[i - 1:i + 1, j - 1:j + 1].all()  # the planned throw sits inside the window
    k_lo, k_hi = result.plan.speed_scale_range
    column = window.made[:, j]  # along the speed axis at about the planned launch angle
    inside = window.speed[column]
    assert inside.min() == pytest.approx(k_lo * speed, rel=0.01) and inside.max() == pytest.approx(k_hi * speed, rel=0.01)
    assert window.min_speed[1] < speed
    figure = plot_make_window(window)
    assert figure.axes[0].get_xlabel() == "launch angle [deg]"
    with pytest.raises(ValueError, match="window"):
        plot_make_window(result)
    with pytest.raises(ValueError, match="shot"):
        make_window("no shot")


def test_basketbro_shoot_prints_the_make_margin(tmp_path, capsys):
    from basketbro_edu import cli

    assert cli.main(["shoot", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "make margin: release speed x0.9" in out and "launch angle -" in out and "rim clearance" in out


def test_the_shot_lab_shows_the_make_margin_and_lists_the_strategies_of_the_registry(monkeypatch, tmp_path):
    from basketbro_edu.strategies import STRATEGIES
    from basketbro_edu.viz.widgets import ShotLab

    monkeypatch.chdir(tmp_path)  # the server-less page is written below the working directory
    lab = ShotLab(backend="static")
    try:
        assert list(lab.strategy.options) == list(STRATEGIES)
        lab.shoot()
        assert "make margin: release speed x0.9" in lab.diagnosis.value
    finally:
        lab.close()
