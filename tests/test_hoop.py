"""The hoop's geometry: regulation placement, the distance functions against brute force, input checks."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from basketbro_edu.court import BALL_RADIUS, DEFAULT_HOOP, FLOOR_Z, RIM_RADIUS
from basketbro_edu.hoop import Hoop, board_distance, facing_toward, hoop_arrays, hoops_facing, rim_distance

coordinate = st.floats(-1.5, 1.5, allow_nan=False)
offset = st.tuples(coordinate, coordinate, coordinate).map(np.array)


def test_the_default_board_faces_the_arm_at_regulation_distances():
    hoop = Hoop([3.0, 4.0, 1.55])
    np.testing.assert_allclose(hoop.facing, [-0.6, -0.8, 0.0])
    # the board's face is 0.151 m behind the rim's back inner edge, its bottom 0.15 m below the rim
    behind = np.dot(hoop.center - hoop.backboard_center, hoop.facing)
    assert behind == pytest.approx(RIM_RADIUS + 0.151)
    corners = hoop.backboard_corners()
    assert corners[:, 2].min() == pytest.approx(1.55 - 0.15)
    assert corners[:, 2].max() - corners[:, 2].min() == pytest.approx(1.07)
    assert np.linalg.norm(corners[1] - corners[0]) == pytest.approx(1.83)
    np.testing.assert_allclose((corners - hoop.backboard_center) @ hoop.facing, 0.0, atol=1e-12)
    assert hoop.floor_z == FLOOR_Z and hoop.rule == "regulation"
    assert hoop.rim_restitution == 0.6 and hoop.backboard_restitution == 0.7


def test_a_hoop_above_the_shoulder_faces_plus_x_and_facing_can_be_overridden():
    np.testing.assert_allclose(Hoop([0.0, 0.0, 3.0]).facing, [1.0, 0.0, 0.0])
    hoop = Hoop(DEFAULT_HOOP, facing=[0.0, 2.0, 5.0])
    np.testing.assert_allclose(hoop.facing, [0.0, 1.0, 0.0])
    assert hoop.backboard_center[1] < DEFAULT_HOOP[1]


def test_rim_points_lie_on_the_rod_centre_line():
    hoop = Hoop(DEFAULT_HOOP)
    points = hoop.rim_points(32)
    np.testing.assert_allclose(np.linalg.norm(points[:, :2] - hoop.center[:2], axis=1), hoop.ring_radius)
    np.testing.assert_allclose(points[:, 2], hoop.center[2])
    np.testing.assert_allclose(points[0], points[-1], atol=1e-12)
    np.testing.assert_allclose(hoop.rim_distance(points)[0], 0.0, atol=1e-12)


@given(offset)
def test_rim_distance_matches_a_brute_force_search_over_the_circle(rel):
    hoop = Hoop(DEFAULT_HOOP)
    point = hoop.center + rel
    circle = hoop.rim_points(20_000)
    brute = np.min(np.linalg.norm(circle - point, axis=1))
    d, n = hoop.rim_distance(point)
    assert d == pytest.approx(brute, abs=1e-6)
    assert np.linalg.norm(n) == pytest.approx(1.0) or d < 1e-9   # undefined on the circle itself
    # the normal points from the nearest circle point to the point (unique off the rim's axis)
    if np.hypot(rel[0], rel[1]) > 0.05:
        np.testing.assert_allclose(point - d * n, circle[np.argmin(np.linalg.norm(circle - point, axis=1))], atol=1e-3)


@given(offset)
def test_board_distance_matches_a_brute_force_search_over_the_plate(rel):
    hoop = Hoop(DEFAULT_HOOP)
    point = hoop.backboard_center + 1.5 * rel
    c = hoop.backboard_corners()
    s, t = np.meshgrid(np.linspace(0, 1, 400), np.linspace(0, 1, 400))
    plate = c[0] + s.ravel()[:, None] * (c[1] - c[0]) + t.ravel()[:, None] * (c[3] - c[0])
    brute = np.min(np.linalg.norm(plate - point, axis=1))
    d, n = hoop.board_distance(point)
    assert d == pytest.approx(brute, abs=5e-3)
    assert d <= brute + 1e-12
    assert np.linalg.norm(n) == pytest.approx(1.0) or d < 1e-9   # undefined on the plate itself


def test_distance_functions_broadcast_over_batches():
    points = np.random.default_rng(0).normal(size=(5, 7, 3))
    d, n = rim_distance(points, [0.0, 0.0, 0.0], 0.3)
    assert d.shape == (5, 7) and n.shape == (5, 7, 3)
    d, n = board_distance(points, [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 1.0, 1.0)
    assert d.shape == (5, 7) and n.shape == (5, 7, 3)


def test_clean_entry_angle_with_the_rod_and_the_make_radius_of_each_rule():
    hoop = Hoop(DEFAULT_HOOP)
    assert np.degrees(hoop.clean_entry_angle) == pytest.approx(33.0, abs=0.05)
    assert hoop.ring_radius * np.sin(hoop.clean_entry_angle) == pytest.approx(BALL_RADIUS + hoop.tube_radius)
    assert hoop.make_radius() == RIM_RADIUS and hoop.make_radius("report") == 0.1


def test_hoop_arrays_from_centres_equal_default_hoops():
    centres = np.array([[4.5, 0.0, 1.55], [0.0, 0.0, 2.0], [-2.0, 3.0, 1.0]])
    arrays = hoop_arrays(centres, 3)
    for i, centre in enumerate(centres):
        hoop = Hoop(centre)
        np.testing.assert_array_equal(arrays["backboard_center"][i], hoop.backboard_center)
        np.testing.assert_array_equal(arrays["facing"][i], hoop.facing)
    one = hoop_arrays(Hoop(centres[0], rule="report"), 4)
    assert one["center"].shape == (4, 3) and list(one["rule"]) == ["report"] * 4


@pytest.mark.parametrize(
    "kwargs, argument",
    [
        (dict(center=[0.0, np.nan, 1.0]), "center"),
        (dict(center=[0.0, 1.0]), "center"),
        (dict(center=[4.0, 0, 1], rim_radius=0.1), "rim_radius"),
        (dict(center=[4.0, 0, 1], tube_radius=0.0), "tube_radius"),
        (dict(center=[4.0, 0, 1], facing=[0.0, 0.0, 1.0]), "facing"),
        (dict(center=[4.0, 0, 1], rim_restitution=1.5), "rim_restitution"),
        (dict(center=[4.0, 0, 1], backboard_restitution=-0.1), "backboard_restitution"),
        (dict(center=[4.0, 0, 1], backboard_width=0.0), "backboard_width"),
        (dict(center=[4.0, 0, 1], rule="nba"), "rule"),
        (dict(center=[4.0, 0, 1], floor_z=float("inf")), "floor_z"),
    ],
)
def test_bad_input_raises_a_value_error_naming_the_argument(kwargs, argument):
    with pytest.raises(ValueError, match=argument):
        Hoop(**kwargs)


def test_hoops_facing_a_release_point_have_the_board_behind_the_rim_seen_from_there():
    release = np.array([2.9, -0.5, 1.0])
    centres = np.array([[0.4, -0.1, 1.2], [6.0, 2.0, 1.55], [-3.0, 0.0, 0.5], [2.9, -0.5, 3.0]])
    hoops = hoops_facing(centres, release)
    for hoop, centre in zip(hoops, centres):
        same = Hoop(centre, facing=hoop.facing)  # the fast copies equal fully checked Hoops
        np.testing.assert_array_equal(hoop.center, same.center)
        np.testing.assert_array_equal(hoop.backboard_center, same.backboard_center)
    for hoop in hoops[:3]:
        toward = (release - hoop.center) * [1.0, 1.0, 0.0]
        np.testing.assert_allclose(hoop.facing, toward / np.linalg.norm(toward), atol=1e-12)
        # the release is in front of the board and the rim centre between them
        assert np.dot(release - hoop.backboard_center, hoop.facing) > np.dot(hoop.center - hoop.backboard_center,
                                                                             hoop.facing) > 0
    # straight above the release: no horizontal direction to face, the Hoop's default
    np.testing.assert_array_equal(hoops[3].facing, Hoop(centres[3]).facing)
    np.testing.assert_array_equal(facing_toward(centres, release)[3], Hoop(centres[3]).facing)
