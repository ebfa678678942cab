"""Joint-space splines: cubic and quintic segments between two boundary states.

A segment moves every joint from a start state to a target state in a time ``T`` (s) as a polynomial of the
local time ``tau`` in [0, T]::

    q(tau) = c0 + c1 tau + c2 tau^2 + c3 tau^3 + c4 tau^4 + c5 tau^5

- a **cubic Hermite** segment fixes position and velocity at both ends (4 conditions, c4 = c5 = 0): the
  report's segments. Velocity is continuous where two segments meet, acceleration is not;
- a **quintic** segment also fixes the accelerations (6 conditions, zero by default), so the acceleration is
  continuous too: the report's "expansion goal".

The coefficients are linear in the boundary values, ``c = M(T) b`` with ``b = (q0, qdot0, qddot0, qf, qdotf,
qddotf)``; ``boundary_matrix`` is that one formula, and both the segments here and the tracker's re-spline
(``basketbro_edu.tracking``) use it. Every function is vectorised: boundary values of shape (..., J) (J joints,
any batch of shots in front) broadcast together.

``time_scaled``, ``peak_speed`` and ``min_time_scale`` are the textbook answer to velocity limits: travel the same
path more slowly (Lynch and Park, ch. 9).

``task_space_path`` is the alternative the report also tried: a cubic in Cartesian tip space followed by
velocity-level inverse kinematics, for comparison plots.

Inputs: durations ``T`` in [1e-6, 1e6] s, boundary values and local times within 1e6 (rad, m, s and their
rates), real and finite. Every coefficient and every value is then finite.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._checks import (MAX_COORDINATE, RATE_RANGE, TIME_RANGE, _require_within, as_arm, as_position,
                      as_real_array, as_scalar, as_vector, check_samples)

#: Segment durations, s, the formulas accept: 1 / T^5 stays far from overflow.
SEGMENT_DURATION_RANGE = (1e-6, 1e6)


def boundary_matrix(T, order=3):
    """M(T) with ``c = M(T) @ b``: polynomial coefficients from boundary values; shape T.shape + (6, 6).

    ``b = (q0, qdot0, qddot0, qf, qdotf, qddotf)`` and ``c = (c0, ..., c5)``. For ``order=3`` (cubic Hermite)
    the accelerations are ignored and c4 = c5 = 0::

        c2 = (3 (qf - q0) - (2 qdot0 + qdotf) T) / T^2,   c3 = (-2 (qf - q0) + (qdot0 + qdotf) T) / T^3

    For ``order=5`` (quintic)::

        c3 = (20 (qf - q0) - (8 qdotf + 12 qdot0) T - (3 qddot0 - qddotf) T^2) / (2 T^3)
        c4 = (30 (q0 - qf) + (14 qdotf + 16 qdot0) T + (3 qddot0 - 2 qddotf) T^2) / (2 T^4)
        c5 = (12 (qf - q0) - 6 (qdotf + qdot0) T - (qddot0 - qddotf) T^2) / (2 T^5)

    >>> boundary_matrix(1.0)[2]  # c2 = 3 (qf - q0) - 2 qdot0 - qdotf for T = 1
    array([-3., -2.,  0.,  3., -1.,  0.])
    """
    T = _durations(T)
    M = np.zeros(T.shape + (6, 6))
    M[..., 0, 0] = 1.0
    M[..., 1, 1] = 1.0
    if order == 3:
        M[..., 2, :] = np.stack(np.broadcast_arrays(-3 / T**2, -2 / T, 0.0 * T, 3 / T**2, -1 / T, 0.0 * T), -1)
        M[..., 3, :] = np.stack(np.broadcast_arrays(2 / T**3, 1 / T**2, 0.0 * T, -2 / T**3, 1 / T**2, 0.0 * T), -1)
    elif order == 5:
        M[..., 2, 2] = 0.5
        M[..., 3, :] = np.stack([-20 / T**3, -12 / T**2, -3 / T, 20 / T**3, -8 / T**2, 1 / T], -1) / 2
        M[..., 4, :] = np.stack([30 / T**4, 16 / T**3, 3 / T**2, -30 / T**4, 14 / T**3, -2 / T**2], -1) / 2
        M[..., 5, :] = np.stack([-12 / T**5, -6 / T**4, -1 / T**3, 12 / T**5, -6 / T**4, 1 / T**3], -1) / 2
    else:
        raise ValueError(f"order must be 3 (cubic) or 5 (quintic), got {order!r}")
    return M


def monomials(tau):
    """Rows (tau^k, d/dtau tau^k, d^2/dtau^2 tau^k) for k = 0..5: shape tau.shape + (3, 6); |tau| <= 1e6 s."""
    tau = _local_times(tau, "tau")
    k = np.arange(6)
    t = tau[..., None]
    V = np.zeros(tau.shape + (3, 6))
    V[..., 0, :] = t**k
    V[..., 1, 1:] = k[1:] * t ** (k[1:] - 1)
    V[..., 2, 2:] = k[2:] * (k[2:] - 1) * t ** (k[2:] - 2)
    return V


def _durations(T, name="T"):
    """Segment durations (s), a number or an array, each in SEGMENT_DURATION_RANGE."""
    T = as_real_array(T, name, "segment durations in seconds")
    low, high = SEGMENT_DURATION_RANGE
    if np.any(T < low) or np.any(T > high):
        raise ValueError(f"{name} must hold segment durations in seconds in [{low:g}, {high:g}], got "
                         f"{float(T.flat[np.argmax((T < low) | (T > high))]):.6g}")
    return T


def _local_times(t, name):
    t = as_real_array(t, name, "times in seconds")
    _require_within(t, name, "an array of times in seconds", TIME_RANGE[1])
    return t


def _as_state(value, name):
    array = as_real_array(value, name, "joint values (..., J)")
    _require_within(array, name, "an array of joint values (..., J)", MAX_COORDINATE)
    return array


@dataclass(frozen=True)
class Segment:
    """One polynomial segment: ``coefficients`` (6, ..., J) with c_k multiplying tau^k, over ``duration`` s.

    Evaluate with ``position(t)``, ``velocity(t)``, ``acceleration(t)`` or ``evaluate(t)`` (all three), where
    ``t`` is the local time in s (0 at the start), a scalar or an array of M times: the result has shape
    (..., J) for a scalar, (M, ..., J) for an array. The polynomial is meant for t in [0, duration]; any
    ``|t| <= 1e6`` s is accepted (the value stays finite).
    """

    coefficients: np.ndarray
    duration: np.ndarray
    order: int

    def evaluate(self, t):
        """(q, qdot, qddot) at local times t (s)."""
        t = _local_times(t, "t")
        V = monomials(t)  # t.shape + (3, 6)
        c = self.coefficients
        out = np.tensordot(V, c, axes=([-1], [0]))  # t.shape + (3,) + batch + (J,)
        axis = t.ndim
        return tuple(np.take(out, i, axis=axis) for i in range(3))

    def position(self, t):
        """q(t), rad or m per joint."""
        return self.evaluate(t)[0]

    def velocity(self, t):
        """qdot(t), rad/s or m/s per joint."""
        return self.evaluate(t)[1]

    def acceleration(self, t):
        """qddot(t), rad/s^2 or m/s^2 per joint."""
        return self.evaluate(t)[2]


def _segment(order, T, q0, qdot0, qddot0, qf, qdotf, qddotf):
    T = as_scalar(T, "T", "segment duration in seconds", low=SEGMENT_DURATION_RANGE[0], high=SEGMENT_DURATION_RANGE[1])
    names = ("q0", "qdot0", "qddot0", "qf", "qdotf", "qddotf")
    values = [_as_state(v, n) for v, n in zip((q0, qdot0, qddot0, qf, qdotf, qddotf), names)]
    try:
        b = np.stack(np.broadcast_arrays(*values))  # (6, ..., J)
    except ValueError:
        shapes = ", ".join(f"{n} {v.shape}" for n, v in zip(names, values))
        raise ValueError(f"the boundary values must have broadcastable shapes (..., J), got {shapes}") from None
    c = np.tensordot(boundary_matrix(T, order), b, axes=([1], [0]))
    return Segment(coefficients=c, duration=np.float64(T), order=order)


def cubic(q0, qdot0, qf, qdotf, T):
    """The cubic Hermite segment from (q0, qdot0) to (qf, qdotf) in T seconds.

    >>> s = cubic([0.0, 1.0], [0.0, 0.0], [1.0, 1.0], [0.0, 0.0], 2.0)
    >>> s.position(1.0), s.velocity(1.0)  # halfway, peak speed 1.5 (qf - q0) / T
    (array([0.5, 1. ]), array([0.75, 0.  ]))
    """
    return _segment(3, T, q0, qdot0, 0.0, qf, qdotf, 0.0)


def quintic(q0, qdot0, qf, qdotf, T, qddot0=0.0, qddotf=0.0):
    """The quintic segment from (q0, qdot0, qddot0) to (qf, qdotf, qddotf) in T s (accelerations 0 by default).

    >>> s = quintic(0.0, 0.0, 1.0, 0.0, 1.0)
    >>> float(s.velocity(0.5)), float(s.acceleration(0.0)), float(s.acceleration(1.0))  # peak 15/8
    (1.875, 0.0, 0.0)
    """
    return _segment(5, T, q0, qdot0, qddot0, qf, qdotf, qddotf)


# -- time scaling ------------------------------------------------------------------------------------


def time_scaled(segment, factor):
    """The same path traversed ``factor`` times slower: q_new(t) = q(t / factor) over ``factor * T`` s.

    Time scaling (Lynch and Park, *Modern Robotics*, ch. 9) keeps the path and changes only how fast it is
    travelled: with s = t / factor every velocity is divided by ``factor`` and every acceleration by
    ``factor^2``, so ``c_k -> c_k / factor^k``. A factor above 1 slows the motion down, below 1 speeds it up.
    The boundary velocities scale too: a segment that must *end* with a given velocity (a throw) does not keep
    it.

    >>> slow = time_scaled(cubic(0.0, 0.0, 1.0, 0.0, 1.0), 2.0)
    >>> float(slow.duration), float(slow.position(1.0)), float(slow.velocity(1.0))  # half-way, peak 1.5 / 2
    (2.0, 0.5, 0.75)
    """
    factor = as_scalar(factor, "factor", "time-scaling factor (dimensionless)", positive=True)
    powers = np.arange(6).reshape((6,) + (1,) * (segment.coefficients.ndim - 1))
    return Segment(coefficients=segment.coefficients / factor**powers, duration=np.float64(segment.duration * factor),
                   order=segment.order)


def peak_speed(segment):
    """max over [0, T] of |qdot_i(t)| per joint, exactly: at an end or where the acceleration is zero.

    Returns an array of the segment's batch shape (..., J), in rad/s or m/s.

    >>> float(peak_speed(quintic(0.0, 0.0, 1.0, 0.0, 1.0)))   # the rest-to-rest quintic peaks at 15/8
    1.875
    """
    c = segment.coefficients
    T = float(segment.duration)
    flat = c.reshape(6, -1)
    peaks = np.empty(flat.shape[1])
    velocity = np.arange(1, 6)[:, None] * flat[1:]  # qdot(t) = sum_k k c_k t^(k-1), lowest power first
    for j in range(flat.shape[1]):
        acceleration = np.arange(1, 5) * velocity[1:, j]  # d qdot / dt, lowest power first
        roots = np.roots(acceleration[::-1]) if np.any(acceleration) else np.empty(0)
        t = [0.0, T] + [r.real for r in roots if abs(r.imag) < 1e-12 and 0.0 < r.real < T]
        peaks[j] = np.max(np.abs(np.polynomial.polynomial.polyval(np.array(t), velocity[:, j])))
    return peaks.reshape(c.shape[1:])


def min_time_scale(segment, qdot_max):
    """The smallest uniform slow-down factor (>= 1) that keeps every |qdot_i| within ``qdot_max_i``.

    Velocities scale as 1 / factor (``time_scaled``), so it is the largest peak-speed ratio
    ``peak_speed / qdot_max``, or 1 when the segment already fits.

    >>> float(min_time_scale(cubic(0.0, 0.0, 3.0, 0.0, 1.0), 3.0))   # peaks at 4.5 rad/s: 1.5 times slower
    1.5
    """
    qdot_max = _as_state(qdot_max, "qdot_max")
    if np.any(qdot_max <= 0):
        raise ValueError(f"qdot_max must be positive speed limits (rad/s or m/s), got {qdot_max}")
    return max(1.0, float(np.max(peak_speed(segment) / qdot_max)))


# -- the task-space alternative --------------------------------------------------------------------------


def task_space_path(arm, q_start, p_goal, v_goal, T, *, rate=100.0):
    """Move the tip along a Cartesian cubic to ``p_goal`` with velocity ``v_goal``, joints by IK per sample.

    The tip reference is the cubic Hermite segment from (fk(q_start), 0) to (p_goal, v_goal) over T s. Each
    sample takes one Newton step of inverse kinematics toward the next reference point (pseudo-inverse for the
    free arm, the inverse over the active joints for the locked one), which is velocity-level IK with the
    tracking error fed back::

        q_{k+1} = q_k + J^+(q_k) (p_ref(t_{k+1}) - fk(q_k)),   qdot_{k+1} = (q_{k+1} - q_k) / dt

    No joint limit is applied: this is the comparison the report made (task-space paths look unnatural for a
    throw and can demand large joint speeds). Returns ``(t, q, qdot, p_ref)`` with shapes (K,), (K, 4),
    (K, 4), (K, 3), K = round(T rate) + 1. Ranges: ``T`` in [1e-6, 1e6] s, ``rate`` in [1, 10000] Hz and
    ``T rate`` at most 100,000 samples; positions and joint values within 1e6 (m, rad).

    >>> from basketbro_edu.arm import Arm
    >>> arm = Arm()
    >>> t, q, qdot, p_ref = task_space_path(arm, arm.home, [1.5, 0.0, 0.5], [0.0, 0.0, 1.0], 1.0)
    >>> bool(np.linalg.norm(arm.fk(q[-1]) - [1.5, 0.0, 0.5]) < 1e-4)
    True
    """
    arm = as_arm(arm)
    q = as_vector(q_start, "q_start", 4, "joint vector (rad, rad, m, rad)", bound=MAX_COORDINATE)
    p_goal = as_position(p_goal, "p_goal")
    v_goal = as_vector(v_goal, "v_goal", 3, "tip velocity in m/s", bound=MAX_COORDINATE)
    T = as_scalar(T, "T", "duration in seconds", low=SEGMENT_DURATION_RANGE[0], high=SEGMENT_DURATION_RANGE[1])
    rate = as_scalar(rate, "rate", "rate in Hz", low=RATE_RANGE[0], high=RATE_RANGE[1])
    check_samples(T, rate, "T and rate")
    steps = max(1, int(round(T * rate)))
    dt = T / steps
    t = np.arange(steps + 1) * dt
    p_ref = cubic(arm.fk(q), np.zeros(3), p_goal, v_goal, T).position(t)
    Q = np.empty((steps + 1, 4))
    Qdot = np.zeros((steps + 1, 4))
    Q[0] = q
    for k in range(steps):
        step = np.zeros(4)
        step[arm.active] = np.linalg.pinv(arm.active_jacobian(Q[k])) @ (p_ref[k + 1] - arm.fk(Q[k]))
        Q[k + 1] = Q[k] + step
        Qdot[k + 1] = step / dt
    return t, Q, Qdot, p_ref
