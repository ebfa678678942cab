"""The planner: the exact null-space choice, the default limits' claims, the report's scenarios, reasons."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from basketbro_edu import court
from basketbro_edu.arm import Arm
from basketbro_edu.planner import ShotOptions, motion_check, null_space_speed, plan_shot
from basketbro_edu.shot import make_map, simulate_shot
from basketbro_edu.strategies import STRATEGIES

STRATEGY_NAMES = list(STRATEGIES)

FULL_COURT_HOOP = np.array([court.DEFAULT_RELEASE[0] + 28.0, 0.0, court.DEFAULT_HOOP[2]])
MODES = [False, True]


@given(arrays(np.float64, 4, elements=st.floats(-10, 10)), arrays(np.float64, 4, elements=st.floats(-1, 1)),
       arrays(np.float64, 4, elements=st.floats(0.5, 5)))
def test_null_space_speed_is_the_exact_minimiser(qdot, n, qdot_max):
    if np.linalg.norm(n) < 1e-3:
        n = np.array([0.5, -0.5, 0.5, 0.5])
    n = n / np.linalg.norm(n)  # a unit null vector, as ik.null_space returns
    s = float(null_space_speed(qdot, n, qdot_max))
    best = np.max(np.abs(qdot + s * n) / qdot_max)
    grid = np.linspace(-100, 100, 20001)
    brute = np.max(np.abs(qdot[None] + grid[:, None] * n[None]) / qdot_max, axis=1)
    assert best <= brute.min() + 1e-8 * (1 + best)  # joints moved by < 1e-9 of n count as idle
    # and no nearby s does better (the grid could miss a sharp minimum)
    for ds in (-1e-6, 1e-6):
        assert best <= np.max(np.abs(qdot + (s + ds) * n) / qdot_max) + 1e-8 * (1 + best)


def test_null_space_speed_is_vectorised():
    rng = np.random.default_rng(0)
    qdot, n = rng.normal(size=(5, 7, 4)), rng.normal(size=(7, 4))
    s = null_space_speed(qdot, n, np.ones(4))
    assert s.shape == (5, 7)
    assert float(s[2, 3]) == float(null_space_speed(qdot[2, 3], n[3], np.ones(4)))


@pytest.mark.parametrize("lock", MODES)
@pytest.mark.parametrize("release, hoop", [
    (court.DEFAULT_RELEASE, court.DEFAULT_HOOP),             # the default scene: 3.7 m in front, rim height
    (court.DEFAULT_RELEASE, court.DEFAULT_HOOP + [0.5, 0.0, 0.0]),
    (court.DEFAULT_RELEASE, court.DEFAULT_HOOP + [-0.5, 1.0, 0.0]),
    ([0.6, 0.3, 1.0], court.DEFAULT_HOOP),
    ([1.0, 0.0, 0.8], court.DEFAULT_HOOP + [0.0, -0.8, 0.0]),
])
def test_default_limits_make_free_throw_like_shots_feasible(lock, release, hoop):
    plan = plan_shot(Arm(lock_prismatic=lock), release, hoop)
    assert plan.feasible, plan.reason
    assert plan.expected_outcome == "made" and plan.reason == ""
    assert np.max(plan.peak_speed_ratio) <= 1.0


@pytest.mark.parametrize("lock", MODES)
def test_default_limits_make_a_full_court_shot_infeasible_with_the_reason(lock):
    plan = plan_shot(Arm(lock_prismatic=lock), court.DEFAULT_RELEASE, FULL_COURT_HOOP)
    assert not plan.feasible
    assert plan.expected_outcome == "missed"
    assert "times the speed limit of joint" in plan.reason and "move the hoop closer" in plan.reason
    assert np.max(plan.peak_speed_ratio) > 1.0


@pytest.mark.parametrize("lock", MODES)
def test_a_feasible_plan_releases_exactly_v0_and_clamped_equals_ideal(lock):
    arm = Arm(lock_prismatic=lock)
    plan = plan_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
    np.testing.assert_allclose(arm.jacobian(plan.q_rel) @ plan.qdot_rel, plan.v0, atol=1e-12)
    np.testing.assert_allclose(arm.fk(plan.q_rel), court.DEFAULT_RELEASE, atol=1e-12)
    clamped = simulate_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
    ideal = simulate_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP, tracking="ideal")
    assert clamped.release_velocity_error < 1e-9 and not clamped.saturated.any()
    n = min(len(clamped.t), len(ideal.t))
    np.testing.assert_allclose(clamped.q[:n], ideal.q[:n], atol=1e-9)
    np.testing.assert_allclose(clamped.qdot[:n], ideal.qdot[:n], atol=1e-9)


def test_report_scenario_fixed_shot_under_tight_limits_saturates_and_misses_planned_makes_it():
    arm = Arm(qdot_max=[3.0, 5.0, 2.5, 8.0])
    fixed = simulate_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP, strategy="fixed")
    assert fixed.plan.flight_time == 1.0
    assert fixed.saturated.any() and fixed.outcome == "missed" and fixed.release_velocity_error > 0.1
    assert not fixed.plan.feasible and "speed limit" in fixed.plan.reason
    assert "hit a limit" in fixed.diagnosis
    planned = simulate_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
    assert planned.plan.feasible and planned.outcome == "made" and not planned.saturated.any()


@pytest.mark.parametrize("lock", MODES)
def test_report_scenario_planned_declares_an_impossible_shot_infeasible_before_the_throw(lock):
    arm = Arm(lock_prismatic=lock, qdot_max=[2.0, 2.5, 2.0, 3.5])
    fixed = simulate_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP, strategy="fixed")
    assert fixed.saturated.any() and fixed.outcome == "missed"
    plan = plan_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
    assert not plan.feasible and plan.expected_outcome == "missed"
    assert "times the speed limit of joint" in plan.reason


def test_the_locked_arm_reports_an_out_of_workspace_release_with_its_distance():
    plan = plan_shot(Arm(lock_prismatic=True), [0.0, 0.0, 2.31], court.DEFAULT_HOOP)
    assert plan.expected_outcome == "unreachable" and not plan.feasible
    assert plan.reason == ("release (0.00, 0.00, 2.31) is outside the workspace of the locked arm "
                           "(|p| = 2.31 m > 2 m): move it closer")


def test_an_unreachable_pile_is_reported():
    plan = plan_shot(Arm(lock_prismatic=True), court.DEFAULT_RELEASE, court.DEFAULT_HOOP, pile=[3.0, 0.0, -1.38])
    assert plan.expected_outcome == "unreachable"
    assert plan.reason.startswith("the pile (3.00, 0.00, -1.38) is outside the workspace")


def test_strategies_choose_their_flight_times():
    from basketbro_edu import ballistics

    arm, release, hoop = Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP
    assert plan_shot(arm, release, hoop, strategy="fixed", flight_time=0.8).flight_time == 0.8
    t_star = ballistics.min_speed_flight_time(release, hoop)
    assert plan_shot(arm, release, hoop, strategy="min_speed").flight_time == pytest.approx(t_star)
    t_lo, t_hi = ballistics.clean_entry_flight_times(release, hoop)
    clean = plan_shot(arm, release, hoop, strategy="clean_entry")
    assert clean.flight_time == pytest.approx(min(max(t_star, t_lo), t_hi))
    assert clean.entry_angle >= ballistics.CLEAN_ENTRY_ANGLE - 1e-9
    planned = plan_shot(arm, release, hoop)
    assert t_lo <= planned.flight_time <= t_hi


def test_motion_check_sees_the_windup_not_only_the_release_instant():
    arm = Arm()
    opts = ShotOptions()
    q_rel = np.array([0.0, 0.5, 0.3, 0.5])
    ratio, past = motion_check(arm, opts, arm.home, q_rel, np.zeros(4))
    assert np.all(ratio < 1) and np.all(past == 0)
    # a release velocity within the limit that cocks the extension below d = 0
    ratio, past = motion_check(arm, opts, arm.home, q_rel, np.array([0.0, 0.0, 3.0, 0.0]))  # cocked at 0.3 - 3 * 0.125
    assert ratio[2] < 1 and past[2] > 0


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(strategy="best"), "strategy"),
        (dict(tracking="perfect"), "tracking"),
        (dict(flight_time=-1.0, strategy="fixed"), "flight_time"),
        (dict(flight_time=1.0), "flight_time"),
        (dict(durations=(3.0, 3.0)), "durations"),
        (dict(rate=0), "rate"),
        (dict(secondary="away"), "secondary"),
        (dict(spline="linear"), "spline"),
        (dict(pile=[1.0, 2.0]), "pile"),
        (dict(follow_through=5.0), "follow_through"),
    ],
)
def test_bad_options_are_rejected_by_name(kwargs, name):
    with pytest.raises(ValueError, match=name):
        plan_shot(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP, **kwargs)


@pytest.mark.parametrize("release, hoop, name", [([1.0, np.nan, 0.0], court.DEFAULT_HOOP, "release"),
                                                  (court.DEFAULT_RELEASE, "hoop", "hoop"),
                                                  (court.DEFAULT_RELEASE, [1.0, 2.0], "hoop")])
def test_bad_positions_are_rejected_by_name(release, hoop, name):
    with pytest.raises(ValueError, match=name):
        plan_shot(Arm(), release, hoop)


def test_the_arm_must_be_an_arm():
    with pytest.raises(ValueError, match="arm"):
        plan_shot("arm", court.DEFAULT_RELEASE, court.DEFAULT_HOOP)


@pytest.mark.parametrize("strategy", ["planned", "fixed", "min_speed", "clean_entry"])
def test_the_locked_arm_pulled_toward_home_releases_in_the_branch_nearest_home_for_every_strategy(strategy):
    from basketbro_edu.planner import home_distance

    arm = Arm(lock_prismatic=True)
    plan = plan_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP, strategy=strategy, secondary="home")
    branches = arm.ik_solutions(court.DEFAULT_RELEASE).configurations
    assert len(branches) > 1
    np.testing.assert_allclose(plan.q_rel, branches[np.argmin(home_distance(arm, branches))], atol=1e-12)
    result = simulate_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP, strategy=strategy, secondary="home")
    assert result.outcome == plan.expected_outcome


def test_a_ball_that_would_start_below_the_floor_is_said_so_not_the_tip():
    # the tip 0.06 m above the floor: the ball's centre is there, its bottom 0.06 m below the floor
    release = [1.2, 0.0, court.FLOOR_Z + 0.06]
    result = simulate_shot(Arm(qdot_max=[50.0] * 4), release, court.DEFAULT_HOOP)
    assert result.outcome == "missed"
    assert "tip is below" not in result.plan.reason
    assert result.plan.reason.startswith("the ball's bottom would be below the floor")
    assert result.plan.reason.endswith("raise the release point")
    i = np.searchsorted(result.t, result.t_release)
    assert result.tip[i, 2] > court.FLOOR_Z > result.tip[i, 2] - court.BALL_RADIUS
    assert [e.kind for e in result.events] == ["pickup", "release", "missed"]


@pytest.mark.parametrize("function", [plan_shot, simulate_shot])
@pytest.mark.parametrize("release", [court.DEFAULT_RELEASE, [0.0, 0.0, 2.31]])  # reachable, and not (locked)
def test_a_hoop_at_the_release_point_or_on_the_floor_is_a_value_error_naming_hoop(function, release):
    from basketbro_edu.hoop import Hoop

    arm = Arm(lock_prismatic=True)
    with pytest.raises(ValueError, match="hoop must .*at the release point"):
        function(arm, release, release)
    for hoop in ([4.5, 0.0, court.FLOOR_Z - 0.5], [4.5, 0.0, court.FLOOR_Z + court.BALL_RADIUS],
                 Hoop([4.5, 0.0, 0.0], floor_z=0.0)):
        with pytest.raises(ValueError, match="hoop must .*not above the floor"):
            function(arm, release, hoop)
    # a rim just high enough is a shot
    assert function(arm, release, [4.5, 0.0, court.FLOOR_Z + court.BALL_RADIUS + 0.01]) is not None


def test_a_new_strategy_is_one_registry_entry_and_the_planner_searches_it():
    from basketbro_edu import ballistics, cli
    from basketbro_edu.strategies import STRATEGIES, Strategy

    def steep_time(release, hoops, entry_bound, options):  # the README's "Extending" example
        t = ballistics.flight_time_for_entry_angle(release, hoops, np.radians(60.0))
        return np.reshape(t, (-1, 1)), np.ones(len(hoops), bool)

    STRATEGIES["steep"] = Strategy("steep", "a 60 deg entry", steep_time, release="every_branch",
                                   null_space="optimal")
    try:
        plan = plan_shot(Arm(qdot_max=[20.0] * 4), court.DEFAULT_RELEASE, court.DEFAULT_HOOP, strategy="steep")
        assert plan.strategy == "steep" and np.degrees(plan.entry_angle) == pytest.approx(60.0)
        assert simulate_shot(Arm(qdot_max=[20.0] * 4), court.DEFAULT_RELEASE, court.DEFAULT_HOOP,
                             strategy="steep").outcome == plan.expected_outcome
        assert cli.build_parser().parse_args(["shoot", "--strategy", "steep"]).strategy == "steep"
    finally:
        del STRATEGIES["steep"]
    with pytest.raises(ValueError, match="strategy"):
        plan_shot(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP, strategy="steep")


def test_unknown_options_and_several_hoops_are_refused_by_name():
    with pytest.raises(ValueError, match="flight_tme is not a shot option"):
        plan_shot(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP, flight_tme=1.0)
    for hoops in ([court.DEFAULT_HOOP, court.DEFAULT_HOOP + 1.0], np.empty((0, 3))):
        for function in (plan_shot, simulate_shot):
            with pytest.raises(ValueError, match="hoop must be one"):
                function(Arm(), court.DEFAULT_RELEASE, hoops)


@pytest.mark.parametrize("pile", [[1.0, 0.5, court.FLOOR_Z], [0.0, 0.0, 5.5], [4.0, 4.0, -1.38]])
def test_a_pile_below_the_floor_or_beyond_reach_is_refused_by_name(pile):
    for function in (plan_shot, simulate_shot):
        with pytest.raises(ValueError, match="pile must"):
            function(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP, pile=pile)


# -- completeness: every shot that can be made within the limits is made --------------------------------------

#: The brute force's flight times: every 10 ms from 50 ms to 4.5 s (the planner's longest flight).
BRUTE_TIMES = np.arange(0.05, 4.5 + 1e-9, 0.01)


def _scenes(arm, rng, kind, n):
    """(release, hoop) pairs: "close_high" hoops 0.4 to 2 m away and 0.8 to 2.5 m above the release, "below" hoops
    0.3 to 4 m away and down to the floor, "far" hoops 4 to 9 m away; releases anywhere reachable, the ball
    above the floor, not near a singular configuration."""
    reach = 2.0 + float(arm.q_max[2])
    out = []
    while len(out) < n:
        p = rng.uniform(-reach, reach, 3)
        if (np.linalg.norm(p) >= 0.95 * reach or p[2] < court.FLOOR_Z + 0.4 or np.hypot(p[0], p[1]) < 0.3
                or not arm.reachable(p)
                or arm.min_singular_value(arm.ik_solutions(p).configurations).max() < 0.2):
            continue
        angle = rng.uniform(-np.pi, np.pi)
        if kind == "below" and p[2] < court.FLOOR_Z + 0.6:
            continue
        distance, rise = {"close_high": lambda: (rng.uniform(0.4, 2.0), rng.uniform(0.8, 2.5)),
                          "below": lambda: (rng.uniform(0.3, 4.0), rng.uniform(court.FLOOR_Z + 0.2 - p[2], -0.3)),
                          "far": lambda: (rng.uniform(4.0, 9.0), rng.uniform(-0.5, 1.5))}[kind]()
        hoop = p + [distance * np.cos(angle), distance * np.sin(angle), rise]
        if hoop[2] > court.FLOOR_Z + court.BALL_RADIUS + 0.05:
            out.append((p, hoop))
    return out


def _fixed_makes(arm, release, hoop, q_pile):
    """Brute force over BRUTE_TIMES: where the "fixed" strategy's throw (the report's release configuration,
    Newton from home, and J^+ v0) stays within every limit and its ideal ball goes in."""
    from basketbro_edu.flight import fly_outcomes
    from basketbro_edu.hoop import hoops_facing

    v0 = (hoop - release) / BRUTE_TIMES[:, None] + np.outer(0.5 * court.G * BRUTE_TIMES, [0.0, 0.0, 1.0])
    solution = arm.ik(release, arm.home, start="q0")
    if not solution.converged:
        return np.zeros(len(v0), bool)
    qdot = np.zeros((len(v0), 4))
    qdot[:, arm.active] = v0 @ np.linalg.pinv(arm.active_jacobian(solution.q)).T
    ratio, past = motion_check(arm, ShotOptions(), q_pile, solution.q, qdot)
    makes = (ratio.max(-1) <= 1.0) & np.all(past == 0, axis=-1)
    if makes.any():
        target = hoops_facing([hoop], release)[0]
        makes[makes] = fly_outcomes(np.broadcast_to(release, (makes.sum(), 3)), v0[makes], target)[0]
    return makes


@pytest.mark.parametrize("lock", MODES)
@pytest.mark.parametrize("kind", ["close_high", "below", "far"])
@pytest.mark.parametrize("limits", ["generous", "default"])
def test_a_throw_the_fixed_strategy_makes_within_the_limits_at_any_flight_time_is_planned_and_made(lock, kind, limits):
    arm = Arm(lock_prismatic=lock, qdot_max=[1000.0] * 4 if limits == "generous" else None)
    rng = np.random.default_rng(["close_high", "below", "far"].index(kind) * 10 + lock + 100 * (limits == "default"))
    makeable = 0
    for release, hoop in _scenes(arm, rng, kind, 10):
        plan = plan_shot(arm, release, hoop)
        if _fixed_makes(arm, release, hoop, plan.q_pile).any():
            makeable += 1
            assert plan.feasible and plan.expected_outcome == "made", (release, hoop, plan.reason)
        if plan.feasible:
            assert plan.expected_outcome == "made" and plan.reason == ""
        else:
            assert plan.reason != ""
    assert makeable >= 3  # the scenes do hold shots to make


#: The throw-time factors the second brute force tries: the options' 0.25 s halved down to one sample at 100 Hz.
BRUTE_FACTORS = 0.5 ** np.arange(6)


def _branch_makes(arm, release, hoop, q_pile):
    """Brute force over BRUTE_TIMES, every closed-form branch at nine extensions and the throw and follow-through
    times halved down to one sample: where a release with J^+ v0 and its whole motion stay within every limit and
    its ideal ball goes in at x0.997, x1 and x1.003 the speed (a swish with room, not a knife edge)."""
    from basketbro_edu.flight import fly_outcomes
    from basketbro_edu.hoop import hoops_facing

    family = arm.ik_solutions(release)
    lo, hi = family.d_interval
    Q = np.concatenate([family.at(d) for d in np.linspace(lo, hi, 9 if hi > lo else 1)])
    Q = Q[arm.min_singular_value(Q) > 1e-3]
    v0 = (hoop - release) / BRUTE_TIMES[:, None] + np.outer(0.5 * court.G * BRUTE_TIMES, [0.0, 0.0, 1.0])
    qdot = np.zeros((len(v0), len(Q), 4))
    qdot[..., arm.active] = np.einsum("ckj,tj->tck", np.linalg.pinv(arm.active_jacobian(Q)), v0)
    within = np.zeros((len(v0), len(Q)), bool)
    for factor in BRUTE_FACTORS:
        ratio, past = motion_check(arm, ShotOptions().with_throw_times(0.25 * factor, 0.25 * factor), q_pile, Q, qdot)
        within |= (ratio.max(-1) <= 1.0) & np.all(past == 0, axis=-1)
    makes = within.any(-1)
    target = hoops_facing([hoop], release)[0]
    for scale in (1.0, 0.997, 1.003):
        if makes.any():
            makes[makes] = fly_outcomes(np.broadcast_to(release, (makes.sum(), 3)), scale * v0[makes], target)[0]
    return makes & np.roll(makes, 1) & np.roll(makes, -1)  # three flight times in a row: 30 ms of room


def _behind_scenes(arm, rng, n):
    """(release, hoop) pairs with the release behind the shoulder (x < 0) and the hoop 1 to 6 m in front of it:
    the arm reaches back, where the elbow or the pan works near a limit."""
    reach = 2.0 + float(arm.q_max[2])
    out = []
    while len(out) < n:
        p = np.array([rng.uniform(-0.8, -0.1) * reach, rng.uniform(-0.5, 0.5) * reach, rng.uniform(-0.5, 1.2)])
        if (np.linalg.norm(p) >= 0.95 * reach or np.hypot(p[0], p[1]) < 0.3 or not arm.reachable(p)
                or arm.min_singular_value(arm.ik_solutions(p).configurations).max() < 0.2):
            continue
        out.append((p, p + [rng.uniform(1.0, 6.0), rng.uniform(-2.0, 2.0), rng.uniform(-0.5, 2.0)]))
    return out


@pytest.mark.parametrize("lock", MODES)
@pytest.mark.parametrize("limits", ["generous", "narrow"])
def test_a_release_the_arm_can_reach_within_its_limits_at_some_throw_time_is_planned_and_made(lock, limits):
    narrow = dict(q_min=[-2.5, -1.2, 0.2, -2.2], q_max=[2.5, 2.6, 2.5, 2.2], home=[0.0, -1.0, 0.2, 1.0])
    if lock:
        narrow["home"][2] = 0.0
    arm = Arm(lock_prismatic=lock, qdot_max=[1000.0] * 4, **(narrow if limits == "narrow" else {}))
    rng = np.random.default_rng(40 + lock + 2 * (limits == "narrow"))
    makeable = 0
    for kind in ("close_high", "below", "far", "behind"):
        scenes = _behind_scenes(arm, rng, 4) if kind == "behind" else _scenes(arm, rng, kind, 3)
        for release, hoop in scenes:
            plan = plan_shot(arm, release, hoop)
            if _branch_makes(arm, release, hoop, plan.q_pile).any():
                makeable += 1
                assert plan.feasible and plan.expected_outcome == "made", (release, hoop, plan.reason)
    assert makeable >= 6  # the scenes do hold shots to make


def test_a_release_near_a_position_limit_is_made_with_a_quicker_throw():
    arm = Arm(lock_prismatic=True, qdot_max=[1000.0] * 4)
    release, hoop = [-0.29, -0.19, -0.43], [5.7, -0.02, -0.38]  # behind the shoulder, the elbow near its limit
    plan = plan_shot(arm, release, hoop)
    assert plan.feasible and plan.expected_outcome == "made" and plan.throw_time == plan.follow_through < 0.25
    slow = plan_shot(arm, release, hoop, strategy="fixed", flight_time=plan.flight_time)
    assert slow.throw_time == 0.25  # the report's strategies keep the options' times
    held = simulate_shot(arm, release, hoop)
    assert held.made and not held.saturated.any()
    assert np.all(held.q >= arm.q_min) and np.all(held.q <= arm.q_max)


@pytest.mark.parametrize("hoop", [[1.6, 0.0, 3.0], [2.0, 0.0, 3.0], [1.7, 0.0, 2.0]])
def test_close_high_hoops_are_made_with_a_lob(hoop):
    plan = plan_shot(Arm(qdot_max=[1000.0] * 4), court.DEFAULT_RELEASE, hoop)
    assert plan.feasible and plan.expected_outcome == "made", plan.reason
    assert simulate_shot(Arm(qdot_max=[1000.0] * 4), court.DEFAULT_RELEASE, hoop).outcome == "made"


def test_a_made_plan_never_says_no_clean_entry():
    for strategy in STRATEGY_NAMES:
        plan = plan_shot(Arm(), [1.5, 0.0, 1.2], [1.7, 0.0, -1.2], strategy=strategy)
        if plan.expected_outcome == "made":
            assert "clean entry" not in plan.reason, (strategy, plan.reason)
    plan = plan_shot(Arm(), [1.5, 0.0, 1.2], [1.7, 0.0, -1.2])
    assert plan.feasible and plan.reason == ""


def test_an_unthrown_plan_leaves_its_flight_undefined():
    plan = plan_shot(Arm(lock_prismatic=True), [0.0, 0.0, 2.31], court.DEFAULT_HOOP)
    assert plan.flight_time is None and plan.entry_angle is None
    assert plan.speed_scale_range is None and plan.launch_angle_error_range is None and plan.rim_clearance is None


@pytest.mark.parametrize("lock", MODES)
def test_the_make_margin_is_true_inside_its_ranges_and_the_widest_among_the_flight_times(lock):
    from basketbro_edu.flight import fly_outcomes
    from basketbro_edu.hoop import hoops_facing

    arm = Arm(lock_prismatic=lock)
    rng = np.random.default_rng(7 + lock)
    for hoop in court.DEFAULT_HOOP + rng.uniform([-1.5, -1.5, -0.5], [3.0, 1.5, 1.0], (8, 3)):
        plan = plan_shot(arm, court.DEFAULT_RELEASE, hoop)
        if not plan.feasible:
            continue
        k_lo, k_hi = plan.speed_scale_range
        a_lo, a_hi = np.radians(plan.launch_angle_error_range)
        assert k_lo < 1 < k_hi and a_lo < 0 < a_hi and plan.rim_clearance > 0
        # inside the ranges the ideal ball still goes in
        v = plan.v0
        horizontal = np.hypot(v[0], v[1])
        u = np.array([v[0], v[1], 0.0]) / horizontal
        tries = [v * k for k in np.linspace(k_lo, k_hi, 9)[1:-1]]
        for a in np.linspace(a_lo, a_hi, 9)[1:-1]:
            c, s = np.cos(a), np.sin(a)
            tries.append((c * horizontal - s * v[2]) * u + [0.0, 0.0, s * horizontal + c * v[2]])
        target = hoops_facing([hoop], court.DEFAULT_RELEASE)[0]
        made = fly_outcomes(np.broadcast_to(court.DEFAULT_RELEASE, (len(tries), 3)), np.array(tries), target)[0]
        assert made.all(), (hoop, plan.speed_scale_range, plan.launch_angle_error_range)
        # no flight time the "fixed" strategy makes within the limits tolerates a wider speed error and a degree
        # of launch-angle error (the planner's criterion, up to its flight-time grid)
        for t in (0.9, 1.1, 1.3):
            fixed = plan_shot(arm, court.DEFAULT_RELEASE, hoop, strategy="fixed", flight_time=t)
            if fixed.feasible and fixed.launch_angle_error_range and min(
                    -fixed.launch_angle_error_range[0], fixed.launch_angle_error_range[1]) >= 1.0:
                margin = min(1 - fixed.speed_scale_range[0], fixed.speed_scale_range[1] - 1)
                assert min(1 - k_lo, k_hi - 1) >= 0.9 * margin


def test_make_map_equals_simulate_shot_hoop_by_hoop_on_mixed_rims():
    from basketbro_edu.hoop import Hoop, facing_toward

    rng = np.random.default_rng(12)
    release = court.DEFAULT_RELEASE
    centres = release + rng.uniform([0.3, -3.0, -1.5], [7.0, 3.0, 2.0], (24, 3))
    centres[:, 2] = np.maximum(centres[:, 2], court.FLOOR_Z + 0.2)
    tubes = rng.choice([0.005, 0.01, 0.03, 0.05], len(centres))
    hoops = [Hoop(c, tube_radius=r, facing=f) for c, r, f in zip(centres, tubes, facing_toward(centres, release))]
    for arm in (Arm(), Arm(lock_prismatic=True)):
        batch = make_map(arm, release, hoops)
        for i, hoop in enumerate(hoops):
            single = simulate_shot(arm, release, hoop)
            assert batch.outcome[i] == single.outcome, (i, batch.reason[i], single.plan.reason)
            assert batch.feasible[i] == single.plan.feasible and batch.reason[i] == single.plan.reason


def test_the_readme_numbers_are_the_package_s():
    import re
    from pathlib import Path

    text = " ".join((Path(__file__).parent.parent / "README.md").read_text().split())
    free, locked = (plan_shot(Arm(lock_prismatic=lock), court.DEFAULT_RELEASE, court.DEFAULT_HOOP) for lock in MODES)
    far = [plan_shot(Arm(lock_prismatic=lock), court.DEFAULT_RELEASE, FULL_COURT_HOOP) for lock in MODES]
    claim = re.search(r"shot \(([\d.]+) m/s at release\) peaks at (\d+)% of a limit with the free arm and (\d+)% "
                      r"locked, while a 28 m full-court shot needs ([\d.]+) \(free\) and ([\d.]+) \(locked\)", text)
    assert claim, "the README's limits claim is missing"
    speed, free_pct, locked_pct, far_free, far_locked = claim.groups()
    assert speed == f"{np.linalg.norm(free.v0):.1f}"
    assert (free_pct, locked_pct) == (f"{free.peak_speed_ratio.max():.0%}"[:-1], f"{locked.peak_speed_ratio.max():.0%}"[:-1])
    assert (far_free, far_locked) == (f"{far[0].peak_speed_ratio.max():.2f}", f"{far[1].peak_speed_ratio.max():.2f}")
    shot = re.search(r"the default shot is a ([\d.]+) s throw entering at (\d+) deg", text)
    assert shot and shot.groups() == (f"{free.flight_time:.2f}", f"{np.degrees(free.entry_angle):.0f}")


@given(st.integers(0, 2**32 - 1))
def test_the_fine_search_keeps_exactly_the_fine_times_around_the_close_ones(seed):
    from basketbro_edu.planner import _around

    rng = np.random.default_rng(seed)
    coarse = rng.uniform(0.1, 4.5, (5, 7))
    fine = np.sort(rng.uniform(0.1, 4.5, (5, 30)), axis=1)
    close = rng.random((5, 7)) < 0.3
    kept = _around(fine, coarse, close)
    for row in range(5):
        ranked = np.sort(coarse[row])
        windows = [(ranked[max(i - 1, 0)], ranked[min(i + 1, 6)]) for i in range(7)
                   if close[row][np.argsort(coarse[row])][i]]
        wanted = {t for t in fine[row] if any(lo <= t <= hi for lo, hi in windows)} or set(fine[row])
        assert set(kept[row]) == wanted


@pytest.mark.parametrize("ratio, text", [(1.004, "needs 1.004 times"), (1.05, "needs 1.05 times"),
                                         (1.00002, "needs 1.00002 times")])
def test_a_speed_reason_never_reads_as_the_limit_itself(ratio, text):
    from basketbro_edu.planner import _limit_reason

    assert _limit_reason(np.array([0.5, ratio, 0.2, 0.1]), np.zeros(4)).startswith(text + " the speed limit of joint "
                                                                                   "theta_tilt")


# -- the quicker flick ---------------------------------------------------------------------------------------------

#: Scenes with the default limits whose planned throw is quickened: releases behind or beside the shoulder.
QUICKENED = [(False, [-0.3, 0.1, -0.1], [8.4, 0.0, 2.8]), (True, [0.7, -0.1, 1.0], [6.5, -4.3, 1.8])]


@pytest.mark.parametrize("lock, release, hoop", QUICKENED)
def test_a_quickened_plan_says_so_and_make_map_agrees_with_simulate_shot(lock, release, hoop):
    from basketbro_edu.planner import throw_sentence

    arm = Arm(lock_prismatic=lock)
    result = simulate_shot(arm, release, hoop)
    plan = result.plan
    assert plan.feasible and plan.quickened and result.made and not result.saturated.any()
    assert plan.throw_time < 0.25 and plan.follow_through < 0.25
    assert throw_sentence(plan).startswith(f"throw and follow-through quickened to {plan.throw_time:.3g} s")
    # the same hoops in one map, beside hoops that need no quickening: hoop by hoop as simulate_shot
    hoops = [hoop, court.DEFAULT_HOOP, np.array(hoop) + [0.5, 0.0, 0.0]]
    batch = make_map(arm, release, hoops)
    for i, target in enumerate(hoops):
        single = simulate_shot(arm, release, target)
        assert (batch.outcome[i], batch.feasible[i], batch.reason[i]) == (single.outcome, single.plan.feasible,
                                                                           single.plan.reason)


@pytest.mark.parametrize("options", [dict(throw_time=0.5), dict(rate=30.0), dict(strategy="fixed", rate=30.0),
                                     dict(follow_through=0.1)])
def test_a_throw_at_the_options_times_is_not_called_quickened(options):
    from basketbro_edu.planner import throw_sentence

    plan = plan_shot(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP, **options)
    assert not plan.quickened and throw_sentence(plan) == ""


def test_the_report_strategies_never_quicken():
    lock, release, hoop = QUICKENED[0]
    for strategy in ("fixed", "min_speed", "clean_entry"):
        plan = plan_shot(Arm(lock_prismatic=lock), release, hoop, strategy=strategy)
        assert not plan.quickened and plan.throw_time == 0.25


def test_with_throw_times_keeps_the_other_options_and_refuses_less_than_a_sample():
    fixed = ShotOptions(strategy="fixed", flight_time=0.8, rate=50.0)
    quick = fixed.with_throw_times(0.1, 0.04)
    assert (quick.strategy, quick.flight_time, quick.rate, quick.steps[2:4]) == ("fixed", 0.8, 50.0, (5, 2))
    assert ShotOptions().with_throw_times(0.1, 0.1).flight_time == ShotOptions().flight_time
    with pytest.raises(ValueError, match="at least one sample"):
        fixed.with_throw_times(0.001, 0.04)


def test_a_release_a_quicker_flick_cannot_save_says_so():
    # the release sits 0.0025 rad inside the elbow's limit, moving away from it: even a one-sample windup would
    # start beyond it
    arm = Arm(lock_prismatic=True, qdot_max=[1000.0] * 4, q_min=[-2.5, -1.2, 0.0, -2.2], q_max=[2.5, 2.6, 0.0, 2.2],
              home=[0.0, -1.0, 0.0, 1.0])
    plan = plan_shot(arm, [0.73, -0.21, 0.5], [2.05, -1.19, 0.82])
    assert not plan.feasible and not plan.quickened
    assert plan.reason.endswith("; quicker throws and follow-throughs, down to one sample (0.01 s), do not help")


def test_the_prepared_release_is_kept_per_arm_and_changes_no_plan():
    from basketbro_edu.planner import _arm_key, _prepared, _settings

    free, tight = Arm(), Arm(qdot_max=[2.0, 4.0, 2.0, 6.0])
    _prepared.cache_clear()
    first = [plan_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP) for arm in (free, tight)]
    again = [plan_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP) for arm in (free, tight)]
    assert _prepared.cache_info().hits >= 2  # the second plan of each arm reused the first's release candidates
    for a, b in zip(first, again):
        assert (a.feasible, a.reason, a.flight_time) == (b.feasible, b.reason, b.flight_time)
        np.testing.assert_array_equal(a.qdot_rel, b.qdot_rel)
    assert not np.allclose(first[0].peak_speed_ratio, first[1].peak_speed_ratio)  # each arm its own limits
    q_pile, releases = _prepared(_arm_key(free), tuple(court.DEFAULT_PILE), tuple(court.DEFAULT_RELEASE),
                                 "every_branch", "make_margin", None, _settings())
    assert not q_pile.flags.writeable and not releases.Q.flags.writeable


def test_a_changed_tunable_is_not_served_from_the_cache(monkeypatch):
    import basketbro_edu.planner as planner

    arm = Arm()
    before = plan_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
    monkeypatch.setattr(planner, "D_SAMPLES", 2)  # two extensions per branch instead of five: other candidates
    after = plan_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
    assert not np.allclose(before.q_rel, after.q_rel)


@pytest.mark.parametrize("options", [dict(throw_time=0.01), dict(throw_time=0.27), dict(rate=30.0)])
def test_a_throw_at_one_sample_or_an_odd_length_still_quickens_the_other(options):
    arm = Arm(lock_prismatic=True, qdot_max=[1000.0] * 4)
    plan = plan_shot(arm, [-0.29, -0.19, -0.43], [5.7, -0.02, -0.38], **options)
    assert plan.feasible and plan.quickened and plan.expected_outcome == "made"
    assert plan.follow_through < ShotOptions(**options).steps[3] / ShotOptions(**options).rate


def test_the_release_candidates_are_kept_by_the_arm_s_values_not_its_identity():
    from basketbro_edu.planner import _prepared

    _prepared.cache_clear()
    for _ in range(3):  # the shot lab builds a new Arm for every plan
        plan_shot(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
    assert _prepared.cache_info().hits == 2
    slower = plan_shot(Arm(qdot_max=[2.0, 4.0, 2.0, 6.0]), court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
    assert _prepared.cache_info().misses == 2 and slower.peak_speed_ratio.max() > 0.8


def test_a_release_resting_on_the_floor_flies():
    plan = plan_shot(Arm(), [0.3, 0.1, court.FLOOR_Z + court.BALL_RADIUS], [5.3, 0.1, 0.5])
    assert plan.expected_outcome == "made" and "below the floor" not in plan.reason
