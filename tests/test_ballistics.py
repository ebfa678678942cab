"""Ballistics closed forms against brute force, their identities, and their input checks."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from basketbro_edu import ballistics as B
from basketbro_edu.court import BALL_RADIUS, DEFAULT_HOOP, DEFAULT_RELEASE, G, RIM_RADIUS

RELEASE = np.array([0.8, 0.0, 1.2])
# hoops above, level with and below the release, plus one off to the side
HOOPS = {
    "above": np.array([4.5, 0.0, 1.55]),
    "level": np.array([4.0, 1.0, 1.2]),
    "below": np.array([3.5, -1.0, 0.0]),
    "steeply above": np.array([1.3, 0.2, 4.0]),
}

coordinate = st.floats(-4.0, 4.0, allow_nan=False)
point = st.tuples(coordinate, coordinate, coordinate).map(np.array)


def trajectory(release, v0, t):
    return release + v0 * t + 0.5 * np.array([0.0, 0.0, -G]) * t**2


@pytest.mark.parametrize("name", HOOPS)
def test_min_speed_flight_time_matches_a_brute_force_sweep_of_flight_times(name):
    hoop = HOOPS[name]
    times = np.linspace(0.01, 4.0, 400_001)
    speeds = np.linalg.norm(B.release_velocity(RELEASE, hoop, times), axis=1)
    best = np.argmin(speeds)
    assert B.min_speed_flight_time(RELEASE, hoop) == pytest.approx(times[best], abs=2e-5)
    assert B.min_release_speed(RELEASE, hoop) == pytest.approx(speeds[best], rel=1e-9)


@pytest.mark.parametrize("name", HOOPS)
def test_min_speed_and_launch_angle_match_a_brute_force_sweep_of_launch_angles(name):
    hoop = HOOPS[name]
    d = hoop - RELEASE
    D, dz = np.hypot(d[0], d[1]), d[2]
    theta = np.linspace(-np.pi / 2 + 1e-6, np.pi / 2 - 1e-6, 2_000_001)
    rise = D * np.tan(theta) - dz  # the speed that hits the hoop at launch angle theta needs rise > 0
    ok = rise > 0
    speed_sq = G * D**2 / (2 * np.cos(theta[ok]) ** 2 * rise[ok])
    best = np.argmin(speed_sq)
    assert B.min_release_speed(RELEASE, hoop) ** 2 == pytest.approx(speed_sq[best], rel=1e-9)
    assert B.min_speed_launch_angle(RELEASE, hoop) == pytest.approx(theta[ok][best], abs=1e-5)
    t_star = B.min_speed_flight_time(RELEASE, hoop)
    assert B.launch_angle(RELEASE, hoop, t_star) == pytest.approx(theta[ok][best], abs=1e-5)


@given(point, point, st.floats(0.05, 5.0))
def test_release_velocity_reaches_the_hoop_and_the_arrival_velocity_is_its_derivative(release, hoop, t):
    if np.allclose(release, hoop):
        return
    v0 = B.release_velocity(release, hoop, t)
    np.testing.assert_allclose(trajectory(release, v0, t), hoop, atol=1e-9)
    eps = 1e-6
    finite_difference = (trajectory(release, v0, t + eps) - trajectory(release, v0, t - eps)) / (2 * eps)
    np.testing.assert_allclose(B.arrival_velocity(release, hoop, t), finite_difference, atol=1e-6)


@given(point, point)
def test_min_speed_launch_and_arrival_velocities_are_perpendicular(release, hoop):
    if np.linalg.norm(hoop - release) < 1e-3:
        return
    t_star = B.min_speed_flight_time(release, hoop)
    v0, v1 = B.release_velocity(release, hoop, t_star), B.arrival_velocity(release, hoop, t_star)
    assert abs(np.dot(v0, v1)) <= 1e-9 * (1 + np.dot(v0, v0))
    assert np.linalg.norm(v0) == pytest.approx(B.min_release_speed(release, hoop), rel=1e-12)


def test_the_minimum_speed_ball_is_descending_at_the_hoop_unless_the_hoop_is_straight_above():
    for hoop in HOOPS.values():
        assert B.entry_angle(RELEASE, hoop, B.min_speed_flight_time(RELEASE, hoop)) > 0.05
    straight_above = RELEASE + [0.0, 0.0, 2.0]
    t_star = B.min_speed_flight_time(RELEASE, straight_above)
    np.testing.assert_allclose(B.arrival_velocity(RELEASE, straight_above, t_star), 0.0, atol=1e-12)


@given(point, point, st.floats(0.05, 5.0))
def test_entry_angle_is_the_descent_angle_of_the_path_at_the_hoop(release, hoop, t):
    d = hoop - release
    if np.hypot(d[0], d[1]) < 1e-3:
        return
    v0 = B.release_velocity(release, hoop, t)
    eps = 1e-7
    step = trajectory(release, v0, t) - trajectory(release, v0, t - eps)
    descent = np.arctan2(-step[2], np.hypot(step[0], step[1]))
    assert B.entry_angle(release, hoop, t) == pytest.approx(descent, abs=1e-5)


@given(point, point, st.floats(0.05, 5.0))
def test_flight_time_for_entry_angle_inverts_entry_angle(release, hoop, t):
    d = hoop - release
    if np.hypot(d[0], d[1]) < 1e-2:
        return
    angle = B.entry_angle(release, hoop, t)
    if angle > np.radians(89.9):
        return
    assert B.flight_time_for_entry_angle(release, hoop, angle) == pytest.approx(t, rel=1e-6)


def test_vertical_shots_enter_at_ninety_degrees_when_descending():
    above = RELEASE + [0.0, 0.0, 1.0]
    t_apex = np.sqrt(2 * 1.0 / G)
    assert B.entry_angle(RELEASE, above, 1.1 * t_apex) == pytest.approx(np.pi / 2)
    assert B.entry_angle(RELEASE, above, 0.9 * t_apex) == pytest.approx(-np.pi / 2)
    assert B.entry_angle(RELEASE, RELEASE - [0.0, 0.0, 1.0], 0.1) == pytest.approx(np.pi / 2)


def test_clean_entry_angle_is_where_the_foreshortened_rim_equals_the_ball():
    assert np.degrees(B.CLEAN_ENTRY_ANGLE) == pytest.approx(31.66, abs=0.01)
    assert 2 * RIM_RADIUS * np.sin(B.CLEAN_ENTRY_ANGLE) == pytest.approx(2 * BALL_RADIUS)


@pytest.mark.parametrize("name", HOOPS)
def test_clean_entry_flight_times_bound_the_entry_angle(name):
    hoop = HOOPS[name]
    t_lo, t_hi = B.clean_entry_flight_times(RELEASE, hoop)
    assert 0 < t_lo < t_hi < np.inf
    assert B.entry_angle(RELEASE, hoop, t_lo) == pytest.approx(B.CLEAN_ENTRY_ANGLE, abs=1e-12)
    assert B.entry_angle(RELEASE, hoop, t_hi) == pytest.approx(B.MAX_ENTRY_ANGLE, abs=1e-12)
    inside = np.linspace(t_lo, t_hi, 50)[1:-1]
    angles = B.entry_angle(RELEASE, hoop, inside)
    assert np.all((angles > B.CLEAN_ENTRY_ANGLE) & (angles < B.MAX_ENTRY_ANGLE))
    assert B.entry_angle(RELEASE, hoop, 0.99 * t_lo) < B.CLEAN_ENTRY_ANGLE
    assert B.clean_entry_flight_times(RELEASE, hoop, max_angle=None)[1] == np.inf


def test_clean_entry_special_cases():
    # far below at a steep sight line: every flight time enters steeply
    t_lo, t_hi = B.clean_entry_flight_times(RELEASE, RELEASE + [1.0, 0.0, -3.0])
    assert t_lo == 0.0 and t_hi > 0
    # steeper below than the cap: the interval is empty
    t_lo, t_hi = B.clean_entry_flight_times(RELEASE, RELEASE + [0.5, 0.0, -3.0])
    assert t_hi <= t_lo
    # straight above: any descending arrival is vertical
    t_lo, t_hi = B.clean_entry_flight_times(RELEASE, RELEASE + [0.0, 0.0, 2.0])
    assert t_lo == pytest.approx(np.sqrt(4.0 / G)) and t_hi == np.inf


def test_batch_calls_equal_row_by_row_calls():
    hoops = np.array(list(HOOPS.values()))
    times = np.array([0.7, 0.9, 1.1, 1.3])
    rows = [B.release_velocity(RELEASE, h, t) for h, t in zip(hoops, times)]
    np.testing.assert_array_equal(B.release_velocity(RELEASE, hoops, times), rows)
    np.testing.assert_array_equal(B.min_speed_flight_time(RELEASE, hoops),
                                  [B.min_speed_flight_time(RELEASE, h) for h in hoops])
    lo, hi = B.clean_entry_flight_times(RELEASE, hoops)
    pairs = [B.clean_entry_flight_times(RELEASE, h) for h in hoops]
    np.testing.assert_array_equal(lo, [p[0] for p in pairs])
    np.testing.assert_array_equal(hi, [p[1] for p in pairs])
    np.testing.assert_array_equal(B.entry_angle(RELEASE, hoops, 1.0), [B.entry_angle(RELEASE, h, 1.0) for h in hoops])


def test_default_scene_minimum_speed_shot():
    # the default shot: L = |(3.7, 0, 0.35)|, t* = sqrt(2 L / g), v*^2 = g (L + 0.35)
    L = np.hypot(3.7, 0.35)
    assert B.min_speed_flight_time(DEFAULT_RELEASE, DEFAULT_HOOP) == pytest.approx(np.sqrt(2 * L / 9.81))
    assert B.min_release_speed(DEFAULT_RELEASE, DEFAULT_HOOP) == pytest.approx(np.sqrt(9.81 * (L + 0.35)))


@pytest.mark.parametrize(
    "call, argument",
    [
        (lambda: B.release_velocity([1, 2, 3], [1, 2, 3], 1.0), "hoop"),
        (lambda: B.min_speed_flight_time([1, 2, 3], [1.0, 2.0, 3.0]), "hoop"),
        (lambda: B.release_velocity([0, 0, 0], [1, 0, 0], 0.0), "t"),
        (lambda: B.release_velocity([0, 0, 0], [1, 0, 0], -1.0), "t"),
        (lambda: B.release_velocity([0, 0, 0], [1, 0, 0], [1.0, -1.0]), "t"),
        (lambda: B.entry_angle([0, 0, 0], [1, 0, 0], float("nan")), "t"),
        (lambda: B.release_velocity([0, np.nan, 0], [1, 0, 0], 1.0), "release"),
        (lambda: B.release_velocity([0, 0], [1, 0, 0], 1.0), "release"),
        (lambda: B.min_release_speed([0, 0, 0], [[1, 0, 0, 1]]), "hoop"),
        (lambda: B.min_release_speed([0, 0, 0], "hoop"), "hoop"),
        (lambda: B.release_velocity([[0, 0, 0]] * 2, [[1, 0, 0]] * 3, 1.0), "release and hoop"),
        (lambda: B.release_velocity([0, 0, 0], [1, 0, 0], 1.0, g=0.0), "g"),
        (lambda: B.flight_time_for_entry_angle([0, 0, 0], [1, 0, 0], np.pi / 2), "angle"),
        (lambda: B.flight_time_for_entry_angle([0, 0, 0], [1, 0, 1], np.radians(-46)), "angle"),
        (lambda: B.flight_time_for_entry_angle([0, 0, 0], [0, 0, 1], 1.0), "straight above"),
        (lambda: B.clean_entry_flight_times([0, 0, 0], [1, 0, 0], angle=0.0), "angle"),
        (lambda: B.clean_entry_flight_times([0, 0, 0], [1, 0, 0], max_angle=0.3), "max_angle"),
    ],
)
def test_bad_input_raises_a_value_error_naming_the_argument(call, argument):
    with pytest.raises(ValueError, match=argument):
        call()
