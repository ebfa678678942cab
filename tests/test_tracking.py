"""The clamped tracker: limits never exceeded, equal to the ideal path when nothing binds, saturation recorded."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from basketbro_edu.arm import REVOLUTE_LIMIT_BOUND, Arm
from basketbro_edu.tracking import _follow_clamped, _targets, per_joint_clamp, track


def _random_segments(arm, rng, n):
    """Three segments to random in-limit targets with random (often too fast) target velocities."""
    span = arm.q_max - arm.q_min
    segments = []
    for steps in (120, 150, 90):
        q = arm.q_min + rng.uniform(0, 1, (n, 4)) * span
        v = rng.normal(0, 6, (n, 4))
        v[:, ~np.isin(np.arange(4), arm.active)] = 0.0
        segments.append((steps, q, v))
    segments.append((100, np.tile(arm.home, (n, 1)), np.zeros((n, 4))))
    return segments


@pytest.mark.parametrize("lock", [False, True])
@pytest.mark.parametrize("order", [3, 5])
def test_no_sample_of_a_clamped_execution_exceeds_a_limit(lock, order):
    arm = Arm(lock_prismatic=lock)
    run = track(arm, arm.home, _random_segments(arm, np.random.default_rng(4), 1000), order=order)
    assert run.q.shape == (1000, 461, 4)
    assert np.all(np.abs(run.qdot) <= arm.qdot_max)
    assert np.all((run.q >= arm.q_min) & (run.q <= arm.q_max))
    assert np.all(np.abs(np.diff(run.q, axis=1)) <= arm.qdot_max / 100 * (1 + 1e-12))
    assert run.saturated.any()  # these targets are far too fast: the clamps must have worked
    np.testing.assert_array_equal(run.saturated_in_segment.any(axis=1), run.saturated.any(axis=1))


@pytest.mark.parametrize("lock", [False, True])
@pytest.mark.parametrize("order", [3, 5])
def test_when_no_limit_binds_clamped_equals_ideal(lock, order):
    wide = REVOLUTE_LIMIT_BOUND  # the widest revolute limits an Arm takes: two turns either side
    roomy = Arm(lock_prismatic=lock, qdot_max=[1e3] * 4, q_min=[-wide, -wide, 0, -wide], q_max=[wide, wide, 50, wide])
    segments = _random_segments(Arm(lock_prismatic=lock), np.random.default_rng(5), 1000)
    for _, q, v in segments[:-1]:  # keep the extension d well clear of its hard stop at 0
        q[:, 2] = np.where(lock, 0.0, 1.5 + 0.5 * q[:, 2])
        v[:, 2] *= 0.1
    clamped = track(roomy, roomy.home, segments, order=order)
    ideal = track(roomy, roomy.home, segments, order=order, tracking="ideal")
    assert not clamped.saturated.any()
    np.testing.assert_allclose(clamped.q, ideal.q, atol=1e-9)
    np.testing.assert_allclose(clamped.qdot, ideal.qdot, atol=1e-9)
    for s, (_, q_target, qdot_target) in enumerate(segments):  # every segment arrives on its target state
        np.testing.assert_allclose(clamped.q_end[:, s], q_target, atol=1e-9)
        np.testing.assert_allclose(clamped.qdot_end[:, s], qdot_target, atol=1e-9)


def test_a_too_fast_target_saturates_and_arrives_with_the_wrong_velocity():
    arm = Arm()
    target = arm.home + [0.5, 0.5, 0.5, 0.5]
    wanted = np.array([0.0, 2 * arm.qdot_max[1], 0.0, 0.0])
    run = track(arm, arm.home, [(300, target, wanted)])
    assert run.saturated[0, :, 1].any() and not run.saturated[0, :, 0].any()
    assert run.qdot_end[0, 0, 1] == pytest.approx(arm.qdot_max[1])
    free = [0, 2, 3]  # the joints that were not clamped arrive exactly on their target
    np.testing.assert_allclose(run.q_end[0, 0, free], target[free], atol=1e-9)
    np.testing.assert_allclose(run.qdot_end[0, 0, free], wanted[free], atol=1e-9)


def test_record_false_keeps_only_the_segment_ends_and_agrees():
    arm = Arm()
    segments = _random_segments(arm, np.random.default_rng(6), 50)
    full, light = track(arm, arm.home, segments), track(arm, arm.home, segments, record=False)
    assert light.q is None and light.saturated is None
    np.testing.assert_array_equal(full.q_end, light.q_end)
    np.testing.assert_array_equal(full.q[:, full.segment_ends], full.q_end)
    np.testing.assert_array_equal(full.saturated_in_segment, light.saturated_in_segment)


@pytest.mark.parametrize("stop", [0, 1])
def test_stop_after_follows_only_the_shots_not_clamped_yet_and_changes_nothing_else(stop):
    arm = Arm()
    segments = _random_segments(arm, np.random.default_rng(11), 60)
    full = track(arm, arm.home, segments, record=False)
    light = track(arm, arm.home, segments, record=False, stop_after=stop)
    early = full.saturated_in_segment[:, :stop + 1].any(axis=(1, 2))
    assert early.any() and (~early).any()  # both kinds in the batch
    np.testing.assert_array_equal(full.saturated_in_segment[:, :stop + 1], light.saturated_in_segment[:, :stop + 1])
    np.testing.assert_allclose(light.q_end[:, :stop + 1], full.q_end[:, :stop + 1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(light.q_end[~early], full.q_end[~early], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(light.saturated_in_segment[~early], full.saturated_in_segment[~early])
    assert np.isnan(light.q_end[early, stop + 1:]).all() and not light.saturated_in_segment[early, stop + 1:].any()


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(stop_after=1, record=True), "stop_after"),
        (dict(stop_after=-1, record=False), "stop_after"),
        (dict(tracking="exact"), "tracking"),
        (dict(order=4), "order"),
        (dict(rate=0.0), "rate"),
        (dict(segments=[(0, np.zeros(4), np.zeros(4))]), "steps"),
        (dict(segments=[(10, np.zeros(3), np.zeros(4))]), "q_target"),
        (dict(segments=[(10, np.zeros((2, 4)), np.zeros((3, 4)))]), "rows"),
        (dict(segments=[]), "segments"),
    ],
)
def test_bad_arguments_are_rejected_by_name(kwargs, name):
    arm = Arm()
    arguments = dict(segments=[(10, arm.home, np.zeros(4))])
    arguments.update(kwargs)
    segments = arguments.pop("segments")
    with pytest.raises(ValueError, match=name):
        track(arm, arm.home, segments, **arguments)


def test_the_clamp_is_a_seam_another_enforcement_plugs_in():
    def scaled_clamp(q_now, q_spline, qdot_spline, limits, dt):  # the README's "Extending" example
        scale = np.max(np.abs(qdot_spline) / limits.qdot_max, axis=-1, keepdims=True)
        qdot = qdot_spline / np.maximum(scale, 1.0)
        q = np.clip(q_now + qdot * dt, limits.q_min, limits.q_max)
        return q, np.where(q == q_now + qdot * dt, qdot, 0.0)

    arm = Arm()
    segments = _random_segments(arm, np.random.default_rng(7), 200)
    run = track(arm, arm.home, segments, clamp=scaled_clamp)
    ratio = np.abs(run.qdot) / arm.qdot_max
    assert np.all(ratio <= 1 + 1e-12) and run.saturated.any()
    # scaling keeps the direction: where one joint is at its limit, the others are scaled alike, not clipped
    moving = ratio.max(-1) > 0.999
    assert moving.any()
    per_joint = track(arm, arm.home, segments)
    assert not np.allclose(run.q, per_joint.q)


def _segments_wild_from(arm, rng, wild, steps):
    """One segment chain per shot, slow and within the limits before segment ``wild[i]`` of shot i and random,
    often too fast, from it on (``wild[i] == len(steps)``: slow throughout)."""
    n, lo, hi = len(wild), np.array(arm.q_min, float), np.array(arm.q_max, float)
    q, segments = np.tile(arm.home, (n, 1)), []
    for s, count in enumerate(steps):
        slow = (wild > s)[:, None]
        # a rest-to-rest cubic over at least 0.3 s moving at most 0.2 stays between its ends below 1 rad/s
        near = np.clip(q + rng.uniform(-0.2, 0.2, (n, 4)), lo, hi)
        anywhere = lo + rng.uniform(0, 1, (n, 4)) * (hi - lo)
        q = np.where(slow, near, anywhere)
        v = np.where(slow, 0.0, rng.normal(0, 6, (n, 4)))
        v[:, ~np.isin(np.arange(4), arm.active)] = 0.0
        segments.append((count, q.copy(), v))
    return segments


def _stepped_everywhere(arm, segments, record):
    """The reference: the re-spline-and-clamp loop through every sample of every segment."""
    steps, state, targets = _targets(segments, arm.home)
    return _follow_clamped(arm, state, steps, targets, 0.01, 3, per_joint_clamp, record)


def _assert_equals_stepped(arm, segments, record):
    run = track(arm, arm.home, segments, record=record)
    reference = _stepped_everywhere(arm, segments, record)
    np.testing.assert_allclose(run.q_end, reference[0], rtol=0, atol=1e-10)
    np.testing.assert_allclose(run.qdot_end, reference[1], rtol=0, atol=1e-10)
    np.testing.assert_array_equal(run.saturated_in_segment, reference[2])
    if record:
        np.testing.assert_allclose(run.q, reference[3], rtol=0, atol=1e-10)
        np.testing.assert_allclose(run.qdot, reference[4], rtol=0, atol=1e-10)
        np.testing.assert_array_equal(run.saturated, reference[5])
    return run


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.lists(st.integers(30, 120), min_size=1, max_size=4), st.integers(1, 12),
       st.booleans(), st.booleans())
def test_skipping_the_segments_that_cannot_clamp_equals_stepping_every_sample(seed, steps, n, lock, record):
    arm, rng = Arm(lock_prismatic=lock), np.random.default_rng(seed)
    wild = rng.integers(0, len(steps) + 1, n)  # the first fast segment of each shot, or none
    _assert_equals_stepped(arm, _segments_wild_from(arm, rng, wild, steps), record)


@pytest.mark.parametrize("record", [True, False])
def test_shots_clamping_first_in_different_segments_equal_the_stepped_loop(record):
    arm = Arm()
    wild = np.array([0, 1, 2, 2, 3])  # the last shot is slow in all three segments
    segments = _segments_wild_from(arm, np.random.default_rng(8), wild, [100, 80, 60])
    run = _assert_equals_stepped(arm, segments, record)
    clamped = run.saturated_in_segment.any(axis=2)
    assert not clamped[4].any()
    np.testing.assert_array_equal(clamped[:4].argmax(axis=1), wild[:4])  # each clamps first in its fast segment


@pytest.mark.parametrize("kwargs", [dict(order=5, stop_after=0), dict(stop_after=3), dict(stop_after=10)])
def test_stop_after_changes_nothing_for_quintic_segments_or_past_the_last_one(kwargs):
    arm = Arm()
    segments = _random_segments(arm, np.random.default_rng(12), 20)
    order = kwargs.get("order", 3)
    full = track(arm, arm.home, segments, record=False, order=order)
    light = track(arm, arm.home, segments, record=False, **kwargs)
    np.testing.assert_array_equal(full.q_end, light.q_end)
    np.testing.assert_array_equal(full.saturated_in_segment, light.saturated_in_segment)
