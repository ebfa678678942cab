"""Specification of basketbro_edu.arm: forward kinematics, the Jacobian, singularity measures, limits, input checks."""

import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from basketbro_edu import Arm

FREE, LOCKED = Arm(), Arm(lock_prismatic=True)
ANGLE = st.floats(-np.pi, np.pi)
Q_STRATEGY = st.tuples(ANGLE, ANGLE, st.floats(0.0, 3.0), ANGLE).map(np.array)


def random_q(n, seed=0, locked=False):
    rng = np.random.default_rng(seed)
    arm = LOCKED if locked else FREE
    return rng.uniform(arm.q_min, arm.q_max, size=(n, 4))


def central_differences(f, q, h=1e-6):
    """d f / d q by central differences: (3,) values of f, one column per joint."""
    columns = []
    for i in range(4):
        step = np.zeros(4)
        step[i] = h
        columns.append((f(q + step) - f(q - step)) / (2 * h))
    return np.stack(columns, axis=-1)


# -- forward kinematics ----------------------------------------------------------------------------------


def test_fk_named_configurations():
    # Straight arm along +x; home (upper arm 60 degrees down, forearm level); pan a quarter turn, d = 1.
    np.testing.assert_allclose(FREE.fk([0.0, 0.0, 0.0, 0.0]), [2.0, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(FREE.fk(FREE.home), [1.5, 0.0, -np.sqrt(3) / 2], atol=1e-15)
    np.testing.assert_allclose(FREE.fk([np.pi / 2, 0.0, 1.0, 0.0]), [0.0, 3.0, 0.0], atol=1e-15)
    # Tilt straight up with the elbow folded back: the tip is d above the shoulder.
    np.testing.assert_allclose(FREE.fk([0.3, np.pi / 2, 2.0, np.pi]), [0.0, 0.0, 2.0], atol=1e-14)


@given(Q_STRATEGY)
def test_fk_distance_is_law_of_cosines(q):
    # |p|^2 = a^2 + 1 + 2 a cos(elbow), a = 1 + d, whatever pan and tilt are.
    a = 1.0 + q[2]
    assert np.linalg.norm(FREE.fk(q)) ** 2 == pytest.approx(a * a + 1 + 2 * a * np.cos(q[3]), abs=1e-12)


def test_fk_shapes_and_batch_agrees_with_single():
    Q = random_q(50)
    P = FREE.fk(Q)
    assert FREE.fk(Q[0]).shape == (3,) and P.shape == (50, 3)
    np.testing.assert_array_equal(P[7], FREE.fk(Q[7]))
    assert FREE.fk(np.empty((0, 4))).shape == (0, 3)


# -- the Jacobian ----------------------------------------------------------------------------------------


@given(Q_STRATEGY)
def test_jacobian_matches_central_differences(q):
    np.testing.assert_allclose(FREE.jacobian(q), central_differences(FREE.fk, q), atol=1e-7)


def test_jacobian_batch_matches_central_differences():
    Q = random_q(2000, seed=1)
    numeric = np.stack([(FREE.fk(Q + h) - FREE.fk(Q - h)) / 2e-6 for h in np.eye(4) * 1e-6], axis=-1)
    J = FREE.jacobian(Q)
    assert J.shape == (2000, 3, 4) and FREE.jacobian(Q[0]).shape == (3, 4)
    np.testing.assert_allclose(J, numeric, atol=1e-7)


def test_active_jacobian_drops_d_when_locked():
    q = random_q(1, seed=2, locked=True)[0]
    assert LOCKED.active_jacobian(q).shape == (3, 3) and FREE.active_jacobian(q).shape == (3, 4)
    np.testing.assert_array_equal(LOCKED.active_jacobian(q), FREE.jacobian(q)[:, [0, 1, 3]])


# -- singularity measures ----------------------------------------------------------------------------------


def test_manipulability_closed_forms():
    # det(J J^T) = r^2 ((a + cos e)^2 + a^2 sin^2 e + cos^2 e) free (Cauchy-Binet);
    # |det J_a| = a |r| |sin e| locked.
    Q = random_q(500, seed=3)
    pan, tilt, d, elbow = Q.T
    a = 1 + d
    r = a * np.cos(tilt) + np.cos(tilt + elbow)
    free = np.abs(r) * np.sqrt((a + np.cos(elbow)) ** 2 + a**2 * np.sin(elbow) ** 2 + np.cos(elbow) ** 2)
    np.testing.assert_allclose(FREE.manipulability(Q), free, rtol=1e-9, atol=1e-12)
    QL = Q.copy()
    QL[:, 2] = 0.0
    rl = np.cos(tilt) + np.cos(tilt + elbow)
    np.testing.assert_allclose(LOCKED.manipulability(QL), np.abs(rl * np.sin(elbow)), rtol=1e-9, atol=1e-12)


def test_singular_sets_free_versus_locked():
    on_pan_axis = [0.4, np.pi / 2, 1.0, 0.0]  # arm straight up: r = 0
    assert FREE.manipulability(on_pan_axis) < 1e-12 and LOCKED.manipulability(on_pan_axis) < 1e-12
    # The free arm's d column keeps full rank when the elbow is straight or folded; the locked arm loses it.
    for elbow in (0.0, np.pi):
        assert FREE.manipulability([0.4, 0.3, 1.0, elbow]) > 0.5 and FREE.min_singular_value([0.4, 0.3, 1.0, elbow]) > 0.1
        assert LOCKED.manipulability([0.4, 0.3, 0.0, elbow]) < 1e-12
        assert LOCKED.min_singular_value([0.4, 0.3, 0.0, elbow]) < 1e-12


def test_min_singular_value_is_the_smallest_eigenvalue_root():
    Q = random_q(300, seed=4)
    Ja = FREE.active_jacobian(Q)
    smallest = np.linalg.eigvalsh(Ja @ np.swapaxes(Ja, -1, -2))[:, 0]
    np.testing.assert_allclose(FREE.min_singular_value(Q) ** 2, smallest, atol=1e-10)
    assert FREE.manipulability(Q).shape == (300,) and np.ndim(FREE.manipulability(Q[0])) == 0


# -- limits --------------------------------------------------------------------------------------------------


def test_limits_and_home():
    np.testing.assert_array_equal(FREE.q_min, [-np.pi, -np.pi, 0.0, -np.pi])
    np.testing.assert_array_equal(FREE.q_max, [np.pi, np.pi, 3.0, np.pi])
    assert LOCKED.q_min[2] == LOCKED.q_max[2] == 0.0 and LOCKED.home[2] == 0.0
    assert FREE.within_limits(FREE.home) and LOCKED.within_limits(LOCKED.home)
    assert FREE.qdot_max.shape == (4,) and np.all(FREE.qdot_max > 0)
    with pytest.raises(ValueError):
        FREE.q_min[0] = 0.0  # limits are read-only


def test_within_limits_single_batch_and_tolerance():
    assert FREE.within_limits([0.0, 0.0, 3.0, np.pi]) is True
    assert FREE.within_limits([0.0, 0.0, 3.0 + 1e-9, 0.0]) is False
    assert FREE.within_limits([0.0, 0.0, 3.0 + 1e-9, 0.0], tol=1e-6) is True
    assert not LOCKED.within_limits([0.0, 0.0, 0.1, 0.0])
    np.testing.assert_array_equal(FREE.within_limits([[0, 0, 0, 0], [4, 0, 0, 0]]), [True, False])


# -- bad input -----------------------------------------------------------------------------------------------


BAD_Q = [[0.0, 0.0, 0.0], [np.nan, 0, 0, 0], [0, np.inf, 0, 0], "0000", None, [[0, 0, 0]], np.zeros((2, 2, 4))]


@pytest.mark.parametrize("bad", BAD_Q, ids=["short", "nan", "inf", "string", "none", "n-by-3", "3-d"])
@pytest.mark.parametrize("method", ["fk", "jacobian", "manipulability", "min_singular_value", "within_limits"])
def test_bad_joint_vectors_are_rejected_by_name(method, bad):
    with pytest.raises(ValueError, match=r"^q must be"):
        getattr(FREE, method)(bad)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(lock_prismatic="yes"), "lock_prismatic"),
        (dict(q_min=[0, 0, 0]), "q_min"),
        (dict(q_max=[np.nan, 0, 0, 0]), "q_max"),
        (dict(q_min=[1, 0, 0, 0], q_max=[0, 1, 1, 1]), "q_min"),
        (dict(q_min=[-1, -1, -0.5, -1]), r"q_min\[2\]"),
        (dict(qdot_max=[1, 1, 0, 1]), "qdot_max"),
        (dict(home=[0, 0, 5.0, 0]), "home"),
    ],
)
def test_bad_arm_parameters_are_rejected_by_name(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name}"):
        Arm(**kwargs)


NOT_NUMBERS = {"strings": ["0", "0", "0", "1"], "complex": np.array([0, 0, 0, 1]) + 1j,
               "booleans": [True, False, False, True], "none": [0.0, None, 0.0, 1.0], "text": "0001"}


@pytest.mark.parametrize("name", ["q_min", "q_max", "qdot_max", "home"])
@pytest.mark.parametrize("bad", list(NOT_NUMBERS.values()), ids=list(NOT_NUMBERS))
def test_arm_vectors_must_be_real_numbers(name, bad):
    with pytest.raises(ValueError, match=rf"^{name} must be"):
        Arm(**{name: bad})


@pytest.mark.parametrize("bad", [np.array([0.1, 0.2, 0.3, 0.4]), [0.1, 0.2, 0.3, 0.4], (0.1, 0.2, 0.3, 0.4),
                                 [0, 0, 0, 1], np.array([0, 0, 0, 1]), np.float32([0.1, 0.2, 0.3, 0.4])])
def test_the_single_configuration_path_accepts_every_kind_of_vector_the_batch_path_does(bad):
    # fk and jacobian take one q on Python floats: the result must not depend on how q was spelled.
    q = np.asarray(bad, dtype=np.float64)
    np.testing.assert_array_equal(FREE.fk(bad), FREE.fk(q[None])[0])
    np.testing.assert_allclose(FREE.jacobian(bad), FREE.jacobian(q[None])[0], rtol=0, atol=1e-15)
    assert FREE.fk(bad).shape == (3,) and FREE.jacobian(bad).shape == (3, 4)


def test_limits_taken_from_another_arm_are_copied_not_shared():
    free = Arm()
    locked = Arm(lock_prismatic=True, q_min=free.q_min, q_max=free.q_max)
    assert locked.q_max[2] == 0.0
    assert free.q_max[2] == 3.0


@pytest.mark.parametrize("bad", [[True, False, True], np.array([1, 0, 1], dtype=bool)])
def test_booleans_are_not_positions(bad):
    with pytest.raises(ValueError, match="p must be"):
        Arm().ik(bad)
    with pytest.raises(ValueError, match="q must be"):
        Arm().fk([True, False, True, False])


def test_plain_newton_from_home_reports_running_out_of_iterations():
    # The report's Newton (no closed-form restart) from home, with a budget too small to converge.
    result = Arm().ik([0.3, 0.2, 0.1], start="q0", restart=False, max_iter=2)
    assert result.reason == "max_iterations" and not result.converged
    assert result.iterations == 2 and result.iterates.shape == (3, 4)


@given(Q_STRATEGY, st.booleans())
def test_velocity_ellipsoid_holds_the_tip_velocities_of_unit_joint_speed(q, locked):
    arm = LOCKED if locked else FREE
    if locked:
        q = q.copy()
        q[2] = 0.0
    lengths, axes = arm.velocity_ellipsoid(q)
    assert np.allclose(axes.T @ axes, np.eye(3), atol=1e-12)
    assert np.all(np.diff(lengths) <= 1e-12) and np.all(lengths >= 0.0)
    assert np.isclose(np.prod(lengths), arm.manipulability(q), atol=1e-12)
    assert np.isclose(lengths[-1], arm.min_singular_value(q), atol=1e-12)
    # Every unit joint velocity lands inside (or on) the ellipsoid, and the right joint velocity reaches each axis end
    J = arm.active_jacobian(q)
    rng = np.random.default_rng(0)
    qdot = rng.normal(size=(200, J.shape[1]))
    qdot /= np.linalg.norm(qdot, axis=1, keepdims=True)
    v = qdot @ J.T
    # Axes shorter than a millionth of the longest are numerically flat: dividing by them would amplify rounding.
    big = lengths > 1e-6 * lengths[0]
    coords = (v @ axes)[:, big] / lengths[big]
    assert np.all(np.sum(coords**2, axis=1) <= 1.0 + 1e-9)
    reach_major_axis = np.linalg.pinv(J, rcond=1e-9) @ (lengths[0] * axes[:, 0])  # near-zero axes dropped
    assert np.isclose(np.linalg.norm(reach_major_axis), 1.0)


def test_velocity_ellipsoid_per_limit_and_batch():
    q = random_q(5, seed=2)
    lengths, axes = FREE.velocity_ellipsoid(q, per_limit=True)
    assert lengths.shape == (5, 3) and axes.shape == (5, 3, 3)
    for k in range(5):
        scaled = np.linalg.svd(FREE.jacobian(q[k]) * FREE.qdot_max, compute_uv=False)
        assert np.allclose(lengths[k], scaled)
    # On the locked arm's singular set (elbow straight) one length vanishes and its axis is along the arm
    lengths, axes = LOCKED.velocity_ellipsoid([0.3, 0.4, 0.0, 0.0])
    along = np.array([np.cos(0.3) * np.cos(0.4), np.sin(0.3) * np.cos(0.4), np.sin(0.4)])
    assert lengths[-1] < 1e-12 and np.isclose(abs(axes[:, -1] @ along), 1.0)


@pytest.mark.parametrize("kwargs, words", [
    (dict(q_max=[1e300, 3.0, 3.0, 3.0]), "q_max of the revolute joints"),
    (dict(q_min=[-13.0, -3.0, 0.0, -3.0]), "q_min of the revolute joints"),
    (dict(q_max=[3.0, 3.0, 101.0, 3.0]), "q_max[2] (the extension d) must be at most 100 m"),
    (dict(qdot_max=[1e7, 1.0, 1.0, 1.0]), "qdot_max must be at most 1e+06"),
])
def test_arm_limits_outside_their_ranges_are_refused_by_name(kwargs, words):
    with pytest.raises(ValueError, match=re.escape(words)):
        Arm(**kwargs)


@settings(max_examples=60)
@given(st.floats(-4 * np.pi, -0.5), st.floats(0.5, 4 * np.pi), st.integers(0, 2**32 - 1), st.booleans())
def test_wide_revolute_limits_reach_every_pose_inside_them(low, high, seed, locked):
    """Limits up to two full turns either side of zero: every pose inside them is reachable and solved."""
    arm = Arm(lock_prismatic=locked, q_min=[low, low, 0.0, low], q_max=[high, high, 3.0, high],
              home=[0.0, 0.0, 0.0, 0.25])
    q = np.random.default_rng(seed).uniform(arm.q_min, arm.q_max)
    p = arm.fk(q)
    assert arm.reachable(p)
    result = arm.ik(p)
    assert result.converged and arm.within_limits(result.q)
    assert np.allclose(arm.fk(result.q), p, atol=1e-9)
