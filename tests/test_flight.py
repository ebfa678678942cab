"""The ball's flight: the report's scenarios, exact events, energy, integrators, the batch path, bad input."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from basketbro_edu import ballistics as B
from basketbro_edu.court import BALL_RADIUS, DEFAULT_HOOP, DEFAULT_RELEASE, G
from basketbro_edu.flight import STUCK_TIME, _board_pieces_clear, _rim_pieces_clear, fly, fly_outcomes
from basketbro_edu.hoop import Hoop

HOOP = Hoop(DEFAULT_HOOP)
GRAVITY = np.array([0.0, 0.0, -G])
TOWARD_BOARD = -HOOP.facing


def arriving(point, angle_deg, speed=7.0, T=0.6, heading=TOWARD_BOARD):
    """Release state (p0, v0) whose centre passes ``point`` after ``T`` s, descending at ``angle_deg``."""
    beta = np.radians(angle_deg)
    v_arrive = speed * (np.cos(beta) * heading + np.array([0.0, 0.0, -np.sin(beta)]))
    v0 = v_arrive - GRAVITY * T
    return point - v0 * T - 0.5 * GRAVITY * T**2, v0


def kinds(flight):
    return [e.kind for e in flight.events]


def contacts(flight):
    return [e for e in flight.events if e.kind in ("rim", "backboard")]


def energy(flight):
    return 0.5 * np.sum(flight.velocity**2, axis=1) + G * flight.position[:, 2]


# --- the report's scenarios --------------------------------------------------------------------------

def test_a_ball_dropped_straight_down_through_the_centre_is_made_without_contact():
    flight = fly(HOOP.center + [0.0, 0.0, 2.0], [0.0, 0.0, 0.0], HOOP)
    assert flight.made and kinds(flight) == ["made"]
    assert flight.t_made == pytest.approx(np.sqrt(2 * 2.0 / G), abs=1e-12)


def test_a_ball_entering_at_45_degrees_through_the_centre_is_made_cleanly():
    flight = fly(*arriving(HOOP.center, 45.0), HOOP)
    assert flight.made and kinds(flight) == ["made"]
    assert flight.t_made == pytest.approx(0.6, abs=1e-12)


def test_a_ball_entering_at_25_degrees_through_the_centre_touches_the_rim():
    flight = fly(*arriving(HOOP.center, 25.0), HOOP)
    assert flight.events[0].kind == "rim"
    assert flight.events[0].t < 0.6


def test_a_ball_aimed_0_3_m_short_hits_the_front_of_the_rim_and_stays_out():
    short = HOOP.center + 0.3 * HOOP.facing
    for t in (B.min_speed_flight_time(DEFAULT_RELEASE, short), 1.0, 1.2):
        flight = fly(DEFAULT_RELEASE, B.release_velocity(DEFAULT_RELEASE, short, t), HOOP)
        first = flight.events[0]
        assert first.kind == "rim" and not flight.made and flight.outcome == "missed"
        # the front of the rim: the contact lies on the shooter's side and pushes the ball back and up
        assert np.dot(first.position - HOOP.center, HOOP.facing) > 0
        assert np.dot(first.normal, HOOP.facing) > 0 and first.normal[2] > 0


def test_a_ball_that_touches_the_rim_can_still_drop_in():
    # dropped just inside the clean-drop radius (0.109 m): it brushes the inner rim and falls through
    flight = fly(HOOP.center + [-0.115, 0.0, 1.0], [0.0, 0.0, 0.0], HOOP)
    assert kinds(flight) == ["rim", "made"]


def bank_shot():
    """A shot that strikes the board 0.3 m above and 0.25 m beside the rim, then falls through the centre."""
    n, board = HOOP.facing, HOOP.backboard_center
    side = np.cross([0.0, 0.0, 1.0], n)
    to_board = np.dot(HOOP.center - board, n)                          # rim_radius + gap
    hit = HOOP.center - (to_board - BALL_RADIUS) * n + 0.25 * side + [0.0, 0.0, 0.3]
    v_out = B.release_velocity(hit, HOOP.center, 0.25)                 # after the bounce: into the hoop
    v_n = np.dot(v_out, n)
    v_in = v_out - v_n * n - (v_n / HOOP.backboard_restitution) * n    # before it: undo the restitution
    T = 0.8
    v0 = v_in - GRAVITY * T
    return hit - v0 * T - 0.5 * GRAVITY * T**2, v0


def test_a_bank_shot_off_the_backboard_goes_in():
    flight = fly(*bank_shot(), HOOP)
    assert kinds(flight) == ["backboard", "made"]
    assert flight.events[0].t == pytest.approx(0.8, abs=1e-9)
    np.testing.assert_allclose(flight.events[0].normal, HOOP.facing, atol=1e-9)
    assert flight.t_made == pytest.approx(1.05, abs=1e-9)


def test_the_report_rule_ignores_the_rim_and_counts_within_0_1_m():
    flat = arriving(HOOP.center + [0.05, 0.0, 0.0], 25.0)
    assert fly(*flat, HOOP, rule="report").made and kinds(fly(*flat, HOOP, rule="report")) == ["made"]
    assert contacts(fly(*flat, HOOP))
    wide = arriving(HOOP.center + [0.0, 0.12, 0.0], 60.0)
    assert not fly(*wide, HOOP, rule="report").made


def test_coming_up_through_the_ring_from_below_is_not_a_basket():
    from_below = HOOP.center - [0.0, 0.0, 1.0]
    flight = fly(from_below, [0.0, 0.0, 6.0], HOOP)
    assert not flight.made
    assert fly(from_below, [0.0, 0.0, 6.0], HOOP, rule="report").made  # the report only looks on the way down


# --- exactness ---------------------------------------------------------------------------------------

direction = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).map(np.array)


@given(st.floats(0, 2 * np.pi), direction)
def test_no_tunnelling_through_the_rim_rod_at_20_m_per_s(phi, heading):
    assume(np.linalg.norm(heading) > 0.1)
    heading = heading / np.linalg.norm(heading)
    target = HOOP.center + HOOP.ring_radius * np.array([np.cos(phi), np.sin(phi), 0.0])  # inside the rod
    start = target - 0.6 * heading
    assume(HOOP.board_distance(start)[0] > BALL_RADIUS + 0.01)
    assume(HOOP.rim_distance(start)[0] > HOOP.contact_distance + 0.01)
    t_hit = 0.6 / 20.0
    v0 = B.release_velocity(start, target, t_hit)
    flight = fly(start, v0, HOOP)
    first = contacts(flight)[0]
    assert first.t < t_hit
    if first.kind == "rim":
        assert HOOP.rim_distance(first.position)[0] == pytest.approx(HOOP.contact_distance, abs=1e-9)


@given(st.floats(-0.45, 0.45), st.floats(-0.45, 0.45), st.floats(-0.15, 0.3), st.floats(0.6, 1.6),
       st.floats(-0.5, 0.5), st.floats(-0.5, 0.5))
def test_total_energy_never_grows(dx, dy, dz, t, rx, ry):
    release = DEFAULT_RELEASE + [rx, ry, 0.0]
    target = HOOP.center + [dx, dy, dz]
    flight = fly(release, B.release_velocity(release, target, t), HOOP, rate=1000.0)
    e = energy(flight)[flight.state == "free"]
    assert np.all(np.diff(e) <= 1e-9 * e[0])
    for contact in contacts(flight):
        before = flight.t < contact.t
        after = (flight.t > contact.t) & (flight.state == "free")
        if before.any() and after.any():
            assert energy(flight)[after][0] <= energy(flight)[before][-1] + 1e-9


def test_bounces_lose_exactly_the_normal_energy_the_restitution_says():
    flight = fly(*bank_shot(), HOOP, rate=1e4)
    t_hit = flight.events[0].t
    e = energy(flight)
    before, after = e[flight.t < t_hit][-1], e[(flight.t > t_hit) & (flight.state == "free")][0]
    _, v0 = bank_shot()
    v_in = v0 + GRAVITY * t_hit
    v_n = np.dot(v_in, HOOP.facing)
    assert before - after == pytest.approx(0.5 * v_n**2 * (1 - HOOP.backboard_restitution**2), rel=1e-9)


def test_the_exact_integrator_lands_on_the_analytic_parabola():
    p0, v0 = np.array([0.0, 0.0, 1.0]), np.array([-3.0, 1.0, 5.0])       # away from the hoop
    flight = fly(p0, v0, HOOP, t0=2.0, rate=100.0)
    free = flight.state == "free"
    t = flight.t[free][:, None] - 2.0
    np.testing.assert_allclose(flight.position[free], p0 + v0 * t + 0.5 * GRAVITY * t**2, rtol=0, atol=1e-12)
    np.testing.assert_allclose(flight.velocity[free], v0 + GRAVITY * t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.diff(flight.t), 0.01, atol=1e-12)
    floor = flight.events[-1]
    assert floor.kind == "floor" and floor.position[2] == pytest.approx(HOOP.floor_z + BALL_RADIUS, abs=1e-12)


def test_the_euler_integrator_drifts_by_g_t_dt_over_2():
    p0, v0 = np.array([0.0, 0.0, 1.0]), np.array([-3.0, 0.0, 5.0])
    errors = []
    for rate in (100.0, 200.0):
        flight = fly(p0, v0, HOOP, rate=rate, integrator="euler")
        k = int(round(1.0 * rate))                                         # the sample at t = 1 s
        exact = p0 + v0 * 1.0 + 0.5 * GRAVITY
        error = flight.position[k] - exact
        assert error[2] == pytest.approx(G * 1.0 * (1 / rate) / 2, abs=1e-9)  # lags above
        assert abs(error[0]) < 1e-12
        errors.append(error[2])
    assert errors[0] / errors[1] == pytest.approx(2.0, rel=1e-6)


def test_euler_flights_still_resolve_events():
    flight = fly(HOOP.center + [0.0, 0.0, 2.0], [0.0, 0.0, 0.0], HOOP, integrator="euler")
    assert flight.made and kinds(flight) == ["made"]


def test_the_flight_is_sampled_uniformly_then_stuck_then_done():
    flight = fly(*arriving(HOOP.center, 50.0), HOOP, t0=1.0, rate=100.0)
    np.testing.assert_allclose(flight.t, 1.0 + 0.01 * np.arange(len(flight.t)), atol=1e-12)
    states = list(flight.state)
    assert states[0] == "free" and states[-1] == "done" and "stuck" in states
    assert states == sorted(states, key=["free", "stuck", "done"].index)
    stuck = flight.state == "stuck"
    np.testing.assert_allclose(flight.position[stuck], np.broadcast_to(flight.events[-1].position, (stuck.sum(), 3)))
    assert np.all(flight.velocity[stuck] == 0)
    assert flight.t[stuck][0] >= flight.t_made and flight.t[stuck][-1] < flight.t_made + STUCK_TIME
    assert flight.t[-1] >= flight.t_made + STUCK_TIME
    assert flight.rule == "regulation"


# --- the batch path ----------------------------------------------------------------------------------

def random_shots(n, seed, hoops=None):
    rng = np.random.default_rng(seed)
    centres = HOOP.center if hoops is None else hoops
    targets = centres + rng.uniform(-1, 1, (n, 3)) * [0.25, 0.25, 0.1]
    releases = DEFAULT_RELEASE + rng.uniform(-1, 1, (n, 3)) * [0.6, 0.6, 0.4]
    times = rng.uniform(0.7, 1.6, n)
    return releases, B.release_velocity(releases, targets, times)


def test_fly_outcomes_equals_fly_on_thousands_of_random_shots():
    releases, velocities = random_shots(2000, seed=1)
    made, t_made = fly_outcomes(releases, velocities, HOOP)
    flights = [fly(p, v, HOOP) for p, v in zip(releases, velocities)]
    np.testing.assert_array_equal(made, [f.made for f in flights])
    np.testing.assert_allclose(t_made, [f.t_made for f in flights], rtol=0, atol=1e-12)
    assert 0.1 < made.mean() < 0.9                       # the sample holds makes and misses
    assert np.mean([bool(contacts(f)) for f in flights]) > 0.3


near_rim_shot = st.tuples(st.floats(-0.4, 0.4), st.floats(-0.4, 0.4), st.floats(-0.2, 0.5),   # target offset, m
                          st.floats(0.4, 1.6),                                                 # flight time, s
                          st.floats(-0.8, 0.8), st.floats(-0.8, 0.8), st.floats(-0.4, 0.4))    # release offset, m


@settings(max_examples=100, deadline=None)
@given(st.lists(near_rim_shot, min_size=1, max_size=6), st.floats(0, 2 * np.pi), st.floats(0.0, 1.0),
       st.floats(0.0, 1.0))
def test_fly_outcomes_equals_fly_on_shots_that_come_near_the_rim_and_the_board(shots, heading, e_rim, e_board):
    # aimed within a rim radius or so of the hoop, from releases that face the board at any angle: most touch
    # the rim or the board, so the batch path hands them to the exact event solver
    hoop = Hoop(DEFAULT_HOOP, facing=[np.cos(heading), np.sin(heading), 0.0], rim_restitution=e_rim,
                backboard_restitution=e_board)
    shots = np.array(shots)
    targets = hoop.center + shots[:, :3]
    releases = hoop.center + 4.0 * hoop.facing + shots[:, 4:] + [0.0, 0.0, -0.35]
    velocities = B.release_velocity(releases, targets, shots[:, 3])
    made, t_made = fly_outcomes(releases, velocities, hoop)
    flights = [fly(p, v, hoop) for p, v in zip(releases, velocities)]
    np.testing.assert_array_equal(made, [f.made for f in flights])
    np.testing.assert_allclose(t_made, [f.t_made for f in flights], rtol=0, atol=1e-12)


def path_through(point, heading, elevation, speed, T):
    """Start state (p0, v0) of a free flight whose centre passes ``point`` at ``T`` s moving at ``speed`` m/s."""
    v_T = speed * np.array([np.cos(elevation) * np.cos(heading), np.cos(elevation) * np.sin(heading),
                            np.sin(elevation)])
    v0 = v_T - GRAVITY * T
    return point - v0 * T - 0.5 * GRAVITY * T**2, v0


def pieces_clear(hoop, p0, v0, ta, tb):
    """The closed-form clearance tests of the batch path for one flight over pieces ``ta``, ``tb`` (K,) s."""
    one = lambda x: np.array([x])
    ta, tb = one(ta), one(tb)
    rim = _rim_pieces_clear(one(p0), one(v0), ta, tb, one(hoop.center), one(hoop.ring_radius),
                            one(hoop.contact_distance))[0]
    board = _board_pieces_clear(one(p0), one(v0), one(-G), ta, tb, one(hoop.backboard_center), one(hoop.facing),
                                one(hoop.backboard_width), one(hoop.backboard_height))[0]
    return rim, board


def test_the_closed_form_tests_clear_a_drop_through_the_centre_and_a_pass_beside_the_rim_but_not_a_touch():
    above = HOOP.center + [0.0, 0.0, 0.5]
    through, beside, touching = ([above + [dx, 0.0, 0.0], [0.0, 0.0, 0.0]] for dx in (0.0, -0.6, -HOOP.ring_radius))
    for (p0, v0), expected in ((through, True), (beside, True), (touching, False)):
        rim, _ = pieces_clear(HOOP, p0, v0, [0.2], [0.45])              # the ball passes the rim plane at 0.32 s
        assert rim[0] == expected
    _, board = pieces_clear(HOOP, HOOP.backboard_center + [0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [0.0], [0.1])
    assert board[0]                                                     # well above the board's top edge


piece = st.tuples(st.floats(0.0, 0.3), st.floats(0.0, 0.3))           # from, to: s before and after the point


@settings(max_examples=500, deadline=None)
@given(st.floats(0, 2 * np.pi), st.booleans(), st.tuples(*[st.floats(-1.0, 1.0)] * 3), st.floats(-0.01, 0.01),
       st.floats(0, 2 * np.pi), st.just(0.0) | st.floats(-np.pi / 2, np.pi / 2), st.floats(0.0, 12.0),
       st.floats(0.0, 1.0), st.lists(piece, min_size=1, max_size=4))
def test_the_closed_form_tests_never_clear_a_piece_that_comes_within_contact_distance(
        facing, at_board, offset, gap, heading, elevation, speed, T, pieces):
    # paths in any direction (often at the top of their arc) through a point within 1 cm of touching the rim or
    # the board (its faces or edges): wherever a test says a piece is clear, the distance sampled densely along
    # it stays above the contact distance
    hoop = Hoop(DEFAULT_HOOP, facing=[np.cos(facing), np.sin(facing), 0.0])
    if at_board:
        across = np.array([-hoop.facing[1], hoop.facing[0], 0.0])
        near = (hoop.backboard_center + offset[0] * (hoop.backboard_width / 2 + 0.3) * across
                + offset[1] * (hoop.backboard_height / 2 + 0.3) * np.array([0.0, 0.0, 1.0])
                + 0.2 * offset[2] * hoop.facing)
        distance, normal = hoop.board_distance(near)
        reach = BALL_RADIUS
    else:
        near = hoop.center + np.array(offset) * [0.5, 0.5, 0.2]
        distance, normal = hoop.rim_distance(near)
        reach = hoop.contact_distance
    point = near + (reach + gap - distance) * normal                     # gap m from touching
    p0, v0 = path_through(point, heading, elevation, speed, T)
    ta = np.array([max(T - before, 0.0) for before, _ in pieces])
    tb = np.array([T + after for _, after in pieces])
    rim, board = pieces_clear(hoop, p0, v0, ta, tb)
    for k in range(len(ta)):
        t = np.linspace(ta[k], tb[k], 4001)[:, None]
        x = p0 + v0 * t + 0.5 * GRAVITY * t**2
        if rim[k]:
            assert hoop.rim_distance(x)[0].min() > hoop.contact_distance
        if board[k]:
            assert hoop.board_distance(x)[0].min() > BALL_RADIUS


def test_fly_outcomes_with_one_hoop_per_shot_and_the_report_rule():
    rng = np.random.default_rng(2)
    centres = np.array([4.5, 0.0, 1.55]) + rng.uniform(-1, 1, (400, 3)) * [1.5, 1.5, 0.5]
    releases, velocities = random_shots(400, seed=3, hoops=centres)
    for rule in ("regulation", "report"):
        made, t_made = fly_outcomes(releases, velocities, centres, rule=rule)
        flights = [fly(p, v, c, rule=rule) for p, v, c in zip(releases, velocities, centres)]
        np.testing.assert_array_equal(made, [f.made for f in flights])
        np.testing.assert_allclose(t_made, [f.t_made for f in flights], rtol=0, atol=1e-12)
    hoops = [Hoop(c, rim_restitution=0.3) for c in centres[:50]]
    made, _ = fly_outcomes(releases[:50], velocities[:50], hoops)
    np.testing.assert_array_equal(made, [fly(p, v, h).made for p, v, h in zip(releases, velocities, hoops)])


# --- bad input ---------------------------------------------------------------------------------------

@pytest.mark.parametrize(
    "call, argument",
    [
        (lambda: fly([0, np.nan, 1], [1, 0, 0], HOOP), "position"),
        (lambda: fly([0, 0, 1], [1, 0], HOOP), "velocity"),
        (lambda: fly([0, 0, 1], [1, 0, 0], "hoop"), "hoop"),
        (lambda: fly([0, 0, 1], [1, 0, 0], HOOP, rate=0.0), "rate"),
        (lambda: fly([0, 0, 1], [1, 0, 0], HOOP, integrator="rk4"), "integrator"),
        (lambda: fly([0, 0, 1], [1, 0, 0], HOOP, rule="nba"), "rule"),
        (lambda: fly([0, 0, 1], [1, 0, 0], HOOP, t_max=-1.0), "t_max"),
        (lambda: fly([0, 0, 1], [1, 0, 0], HOOP, t0=np.inf), "t0"),
        (lambda: fly([0, 0, -3.0], [1, 0, 0], HOOP), "position"),
        (lambda: fly([0, 0, 1], [1, 0, 0], HOOP, max_contacts=0), "max_contacts"),
        (lambda: fly_outcomes([[0, 0, 1]] * 2, [[1, 0, 0]] * 3, HOOP), "positions and velocities"),
        (lambda: fly_outcomes([[0, 0, 1]] * 2, [[1, 0, 0]] * 2, [HOOP] * 3), "hoops"),
        (lambda: fly_outcomes([[0, 0, 1]], [[1, 0, np.inf]], HOOP), "velocities"),
    ],
)
def test_bad_input_raises_a_value_error_naming_the_argument(call, argument):
    with pytest.raises(ValueError, match=argument):
        call()
