"""Splines: boundary conditions, re-splining reproduces the path, the task-space comparison, input checks."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from basketbro_edu.arm import Arm
from basketbro_edu.splines import (boundary_matrix, cubic, min_time_scale, peak_speed, quintic, task_space_path,
                                   time_scaled)

values = arrays(np.float64, (3, 4), elements=st.floats(-5, 5))
durations = st.floats(0.05, 5.0)


@given(values, values, values, values, durations)
def test_cubic_boundary_conditions_hold_for_a_batch(q0, v0, qf, vf, T):
    segment = cubic(q0, v0, qf, vf, T)
    q, qdot, _ = segment.evaluate(np.array([0.0, T]))
    assert q.shape == (2, 3, 4)
    np.testing.assert_allclose(q[0], q0, atol=1e-9)
    np.testing.assert_allclose(qdot[0], v0, atol=1e-9)
    np.testing.assert_allclose(q[1], qf, atol=1e-8 * (1 + np.abs(qf).max() + np.abs(v0).max() * T))
    np.testing.assert_allclose(qdot[1], vf, atol=1e-8 * (1 + np.abs(qf - q0).max() / T + np.abs(v0).max()))


@given(values, values, values, values, values, values, durations)
def test_quintic_boundary_conditions_hold_including_accelerations(q0, v0, a0, qf, vf, af, T):
    segment = quintic(q0, v0, qf, vf, T, qddot0=a0, qddotf=af)
    q, qdot, qddot = segment.evaluate(np.array([0.0, T]))
    scale = 1 + np.abs(np.stack([q0, qf])).max() / T**2 + np.abs(np.stack([v0, vf])).max() / T + np.abs(a0).max()
    np.testing.assert_allclose(q[0], q0, atol=1e-9)
    np.testing.assert_allclose(qdot[0], v0, atol=1e-9)
    np.testing.assert_allclose(qddot[0], a0, atol=1e-9)
    np.testing.assert_allclose(q[1], qf, atol=1e-8 * scale * T**2)
    np.testing.assert_allclose(qdot[1], vf, atol=1e-8 * scale * T)
    np.testing.assert_allclose(qddot[1], af, atol=1e-7 * scale)


@given(values, values, values, values, durations, st.floats(0.05, 0.95), st.sampled_from([3, 5]))
def test_resplining_from_a_state_on_the_path_reproduces_the_path(q0, v0, qf, vf, T, fraction, order):
    build = cubic if order == 3 else quintic
    original = build(q0, v0, qf, vf, T)
    t1 = fraction * T
    q1, v1, a1 = original.evaluate(t1)
    rest = cubic(q1, v1, qf, vf, T - t1) if order == 3 else quintic(q1, v1, qf, vf, T - t1, qddot0=a1)
    tau = np.linspace(0.0, T - t1, 7)
    scale = 1 + np.abs(np.stack([q0, qf])).max() + np.abs(np.stack([v0, vf])).max() * T
    np.testing.assert_allclose(rest.position(tau), original.position(t1 + tau), atol=1e-8 * scale)
    np.testing.assert_allclose(rest.velocity(tau), original.velocity(t1 + tau), atol=1e-8 * scale / T)


def test_cubic_rest_to_rest_peak_speed_is_one_and_a_half_times_the_average():
    segment = cubic(0.0, 0.0, 2.0, 0.0, 4.0)
    assert float(segment.velocity(2.0)) == pytest.approx(1.5 * 2.0 / 4.0)
    assert np.all(np.diff(segment.position(np.linspace(0, 4, 50))) >= 0)


def test_boundary_matrix_rejects_other_orders():
    with pytest.raises(ValueError, match="order"):
        boundary_matrix(1.0, order=4)


@pytest.mark.parametrize("lock", [False, True])
def test_task_space_path_reaches_the_goal_with_the_tip_on_the_reference(lock):
    arm = Arm(lock_prismatic=lock)
    goal, velocity = np.array([1.0, 0.5, 1.0]), np.array([1.0, 0.0, 2.0])
    t, q, qdot, p_ref = task_space_path(arm, arm.home, goal, velocity, 2.0)
    assert q.shape == (201, 4) and p_ref.shape == (201, 3) and t[-1] == pytest.approx(2.0)
    assert np.max(np.linalg.norm(arm.fk(q) - p_ref, axis=1)) < 1e-3
    assert np.linalg.norm(arm.fk(q[-1]) - goal) < 1e-3  # one Newton step per sample: second-order lag
    if lock:
        assert np.all(q[:, 2] == 0.0)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: cubic([0, 0], [0, 0], [1, 1, 1], [0, 0, 0], 1.0), "boundary values"),
        (lambda: cubic(0.0, 0.0, 1.0, 0.0, 0.0), "T must be"),
        (lambda: cubic(0.0, np.nan, 1.0, 0.0, 1.0), "qdot0"),
        (lambda: quintic("a", 0.0, 1.0, 0.0, 1.0), "q0"),
        (lambda: cubic(0.0, 0.0, 1.0, 0.0, 1.0).position([np.inf]), "t must"),
        (lambda: task_space_path(Arm(), [0, 0, 0], [1, 0, 0], [0, 0, 0], 1.0), "q_start"),
    ],
)
def test_bad_arguments_are_rejected_by_name(call, name):
    with pytest.raises(ValueError, match=name):
        call()


row = arrays(np.float64, 4, elements=st.floats(-5, 5))


@given(row, row, row, row, durations, st.floats(0.2, 5.0), st.sampled_from([cubic, quintic]))
def test_time_scaling_keeps_the_path_and_divides_the_speeds(q0, v0, qf, vf, T, factor, make):
    segment = make(q0, v0, qf, vf, T)
    slow = time_scaled(segment, factor)
    tau = np.linspace(0.0, T, 7)
    q, qdot, qddot = segment.evaluate(tau)
    q_s, qdot_s, qddot_s = slow.evaluate(factor * tau)
    scale = 1 + np.abs(segment.coefficients).max() * (1 + T) ** 5
    np.testing.assert_allclose(q_s, q, atol=1e-9 * scale)
    np.testing.assert_allclose(qdot_s, qdot / factor, atol=1e-9 * scale)
    np.testing.assert_allclose(qddot_s, qddot / factor**2, atol=1e-9 * scale)
    assert np.isclose(slow.duration, factor * T)


@given(row, row, row, row, durations, st.sampled_from([cubic, quintic]))
def test_peak_speed_is_the_largest_speed_on_the_segment(q0, v0, qf, vf, T, make):
    segment = make(q0, v0, qf, vf, T)
    sampled = np.abs(segment.velocity(np.linspace(0.0, T, 4001))).max(axis=0)
    peak = peak_speed(segment)
    scale = 1e-9 * (1 + peak)
    assert np.all(peak >= sampled - scale)
    assert np.all(peak <= sampled + 1e-3 * (1 + peak))     # the grid misses the true peak only by a little


@given(row, row, row, row, durations, arrays(np.float64, 4, elements=st.floats(0.1, 10.0)))
def test_the_minimum_time_scale_makes_the_segment_just_fit(q0, v0, qf, vf, T, qdot_max):
    segment = cubic(q0, v0, qf, vf, T)
    factor = min_time_scale(segment, qdot_max)
    ratio = np.max(peak_speed(time_scaled(segment, factor)) / qdot_max)
    assert factor >= 1.0
    assert ratio <= 1.0 + 1e-9
    if factor > 1.0:
        assert np.isclose(ratio, 1.0)


def test_time_scaling_rejects_bad_factors_and_limits():
    segment = cubic(0.0, 0.0, 1.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="factor"):
        time_scaled(segment, 0.0)
    with pytest.raises(ValueError, match="qdot_max"):
        min_time_scale(segment, -1.0)
