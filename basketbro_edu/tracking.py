"""Executing a chain of joint-space segments, with or without the arm's limits.

``tracking="clamped"`` is the report's method. At every sample k, with the segment's target
(qf, qdotf) due at sample e, the tracker

1. re-splines from the actual state (q_k, qdot_k) to the target with the remaining time (e - k) dt, exactly as
   ``basketbro_edu.splines`` builds a segment (``c = M(T) b``);
2. takes that spline's state one step later, (q_s, qdot_s) at tau = dt;
3. enforces the limits with a clamp function (``clamp``, default ``per_joint_clamp``, the report's): each joint
   velocity to [-qdot_max, qdot_max] and each step q_s - q_k to [-qdot_max dt, qdot_max dt] (so the average
   speed over the step obeys the limit too), the position to [q_min, q_max]; a joint stopped by a position
   limit stops (its velocity becomes 0).

A clamp that changes a value by more than 1e-12 marks that joint and sample as saturated. The clamp is the one
place that decides how limits are enforced: any function with ``per_joint_clamp``'s signature can replace it
(for example one that scales the whole joint velocity vector down, keeping its direction).

Limits are therefore never exceeded at any sample. When no clamp binds, step 1 rebuilds the very spline being
followed (a cubic is fixed by its end states), so the clamped execution equals the ideal one to rounding.
A cubic segment that keeps every joint within its speed and position limits over its whole duration (checked in
closed form: the velocity is a quadratic, the position a cubic) can never be clamped if it starts where it was
planned to. So with the default clamp the tracker follows each shot's segments ideally up to the first one that
might clamp, and steps through the samples only from there on; a shot none of whose segments can clamp is its
ideal splines. When a clamp binds, the re-spline brings the joint back toward its target with the time left:
the arm arrives at the release point, but late joints arrive with the wrong velocity and the ball misses.

``tracking="ideal"`` evaluates the planned splines at the samples with no limit at all (for comparison plots).

Everything is vectorised over a batch of N shots: arrays of shape (N, 4); only time is a Python loop.
"""

from __future__ import annotations

import numpy as np

from ._checks import (JOINT_VECTOR, MAX_COORDINATE, MAX_SAMPLES, RATE_RANGE, as_arm, as_batch, as_choice, as_flag,
                      as_scalar)
from .results import Tracked
from .splines import boundary_matrix, monomials

TRACKING_MODES = ("clamped", "ideal")
#: A clamp that changes a value by less than this (m, rad, m/s, rad/s) is rounding, not saturation.
_ROUNDING = 1e-12


def _targets(segments, q_start):
    """Check the segments; return (steps, start state (N, 3, 4), targets [(N, 3, 4)]) broadcast to one N."""
    steps, goals = [], []
    for i, segment in enumerate(segments):
        if not isinstance(segment, (tuple, list)) or len(segment) != 3:
            raise ValueError(f"segments[{i}] must be (steps, q_target, qdot_target), got {segment!r}")
        count, q_target, qdot_target = segment
        if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
            raise ValueError(f"segments[{i}] steps must be a positive integer number of samples, got {count!r}")
        qf, _ = as_batch(q_target, f"segments[{i}] q_target", 4, JOINT_VECTOR, bound=MAX_COORDINATE)
        vf, _ = as_batch(qdot_target, f"segments[{i}] qdot_target", 4, "joint velocity (rad/s, m/s)",
                         bound=MAX_COORDINATE)
        steps.append(int(count))
        goals.append((qf, vf))
    q0, _ = as_batch(q_start, "q_start", 4, JOINT_VECTOR, bound=MAX_COORDINATE)
    if sum(steps) > MAX_SAMPLES:
        raise ValueError(f"segments must take at most {MAX_SAMPLES} samples in all (the tracker's work bound), "
                         f"got {sum(steps)}")
    sizes = {a.shape[0] for pair in goals for a in pair} | {q0.shape[0]}
    n = max(sizes)
    if sizes - {1, n}:
        raise ValueError(f"q_start and the segment targets must have 1 or N rows each, got sizes {sorted(sizes)}")
    state = np.zeros((n, 3, 4))
    state[:, 0] = q0
    targets = []
    for qf, vf in goals:
        goal = np.zeros((n, 3, 4))
        goal[:, 0], goal[:, 1] = qf, vf
        targets.append(goal)
    return steps, state, targets


def per_joint_clamp(q_now, q_spline, qdot_spline, limits, dt):
    """The report's limit enforcement: each joint on its own (steps 3 and 4 of the module docstring).

    ``q_now`` (N, 4) is the actual position, ``q_spline`` and ``qdot_spline`` (N, 4) the re-spline's state one
    step later, ``limits`` the arm (``q_min``, ``q_max``, ``qdot_max``, each (4,)), ``dt`` the step in s.
    Returns the next actual ``(q, qdot)``: the velocity clipped to +-qdot_max, the step to +-qdot_max dt, the
    position to [q_min, q_max], and a joint stopped by a position limit at rest.

    >>> from basketbro_edu.arm import Arm
    >>> q, qdot = per_joint_clamp(np.zeros((1, 4)), np.full((1, 4), 0.1), np.full((1, 4), 20.0), Arm(), 0.01)
    >>> q.round(3).tolist(), qdot.tolist()
    ([[0.04, 0.08, 0.04, 0.1]], [[4.0, 8.0, 4.0, 12.0]])
    """
    v_max = np.asarray(limits.qdot_max, dtype=float)
    step_max = v_max * dt
    qdot = np.minimum(np.maximum(qdot_spline, -v_max), v_max)
    q_try = q_now + np.minimum(np.maximum(q_spline - q_now, -step_max), step_max)
    q = np.minimum(np.maximum(q_try, limits.q_min), limits.q_max)
    qdot[q != q_try] = 0.0
    return q, qdot


def track(arm, q_start, segments, *, rate=100.0, tracking="clamped", order=3, record=True, clamp=per_joint_clamp,
          stop_after=None):
    """Execute a chain of segments from ``q_start`` (at rest) for a batch of shots; returns ``Tracked``.

    Parameters
    ----------
    arm:
        The ``Arm`` whose limits ``q_min``, ``q_max``, ``qdot_max`` the clamped tracker obeys.
    q_start:
        (4,) or (N, 4) start configuration (velocity and acceleration zero).
    segments:
        Sequence of ``(steps, q_target, qdot_target)``: the target state, (4,) or (N, 4), due ``steps``
        samples after the previous one (all shots share the timing). Target accelerations are zero.
    rate:
        Samples per second, Hz, in [1, 10000]; dt = 1 / rate. The segments take at most 100,000 samples in
        all (``_checks.MAX_SAMPLES``) and joint values lie within 1e6, so the work and every value are bounded.
    tracking:
        "clamped" (the report's re-spline with limits) or "ideal" (the splines, no limit).
    order:
        3 for cubic Hermite segments (the report), 5 for quintic (zero boundary accelerations).
    record:
        Keep every sample (N, K, 4); ``False`` keeps only the states at the segment ends (for make maps).
    clamp:
        How the limits are enforced at each sample of the clamped tracker: ``per_joint_clamp`` (the report's)
        or any function with its signature.
    stop_after:
        None, or with ``record=False`` a segment index s: a shot already clamped by the end of segment s is not
        followed further (its later segment ends are nan and unclamped). The planner's predictions without a
        record stop at the release: nothing after it changes a clamped shot's outcome. Only cubic segments stop
        early (a quintic re-spline needs the acceleration the loop carries); with quintic ones, and for s at or
        past the last segment, every shot is followed to the end.

    >>> from basketbro_edu.arm import Arm
    >>> arm = Arm()
    >>> run = track(arm, arm.home, [(100, [0.5, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 0.0])])
    >>> run.q_end[0, 0].round(12), bool(run.saturated.any())
    (array([0.5, 0. , 1. , 0. ]), False)
    """
    arm = as_arm(arm)
    tracking = as_choice(tracking, "tracking", TRACKING_MODES)
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order not in (3, 5):
        raise ValueError(f"order must be 3 (cubic) or 5 (quintic), got {order!r}")
    rate = as_scalar(rate, "rate", "sample rate in Hz", low=RATE_RANGE[0], high=RATE_RANGE[1])
    record = as_flag(record, "record")
    if stop_after is not None:
        if record or isinstance(stop_after, bool) or not isinstance(stop_after, (int, np.integer)) or stop_after < 0:
            raise ValueError(f"stop_after must be None, or a segment index >= 0 with record=False, got {stop_after!r}")
    if isinstance(segments, (str, bytes)) or not hasattr(segments, "__len__") or len(segments) == 0:
        raise ValueError(f"segments must be a non-empty sequence of (steps, q_target, qdot_target), got {segments!r}")
    steps, state, targets = _targets(segments, q_start)
    n = state.shape[0]
    dt = 1.0 / rate
    ends = np.cumsum(steps)
    K = int(ends[-1]) + 1
    t = np.arange(K) * dt
    q_end = np.empty((n, len(steps), 4))
    qdot_end = np.empty((n, len(steps), 4))
    sat_segment = np.zeros((n, len(steps), 4), dtype=bool)
    if record:
        Q = np.empty((n, K, 4))
        Qdot = np.empty((n, K, 4))
        Sat = np.zeros((n, K, 4), dtype=bool)
        Q[:, 0], Qdot[:, 0] = state[:, 0], 0.0
    if tracking == "ideal":
        _follow_ideal(state, steps, targets, dt, order, Q if record else None, Qdot if record else None)
        for s, end in enumerate(ends):
            q_end[:, s], qdot_end[:, s] = targets[s][:, 0], targets[s][:, 1]
        return Tracked(t, Q if record else None, Qdot if record else None, Sat if record else None,
                       ends, q_end, qdot_end, sat_segment, tracking)

    S = len(steps)
    if clamp is per_joint_clamp and order == 3:
        # A segment that stays within every limit between the samples, entered on its planned start state, is never
        # clamped (module docstring): a shot is ideal up to its first segment that might clamp (S if none).
        within = _stays_within(arm, state, steps, targets, dt)
        first = np.where(within.all(axis=1), S, np.argmin(within, axis=1))
    else:
        first = np.zeros(n, dtype=int)
    # The shots share the timing, so those with the same first clamping segment are stepped together from there.
    for f in np.unique(first):
        rows = np.flatnonzero(first == f)
        k = int(ends[f - 1]) if f else 0  # the sample where segment f begins
        for s in range(f):  # the ideal segments end exactly on their targets
            q_end[rows, s], qdot_end[rows, s] = targets[s][rows, 0], targets[s][rows, 1]
        if record and f:
            Qi, Qdoti = np.empty((len(rows), k + 1, 4)), np.empty((len(rows), k + 1, 4))
            Qi[:, 0], Qdoti[:, 0] = state[rows, 0], 0.0
            _follow_ideal(state[rows], steps[:f], [g[rows] for g in targets[:f]], dt, order, Qi, Qdoti)
            # inside the limits already, but for rounding
            Q[rows, :k + 1] = np.clip(Qi, arm.q_min, arm.q_max)
            Qdot[rows, :k + 1] = np.clip(Qdoti, -np.asarray(arm.qdot_max), arm.qdot_max)
        if f == S:
            continue
        # Segment f starts on the previous target with zero acceleration, where the stepped loop would carry the last
        # re-spline's: a cubic re-spline uses only the start's position and velocity (boundary_matrix), so the samples
        # are the same, to rounding.
        start = state[rows] if f == 0 else targets[f - 1][rows]
        legs = [(f, S)]
        if stop_after is not None and f <= stop_after < S - 1 and order == 3:
            legs = [(f, stop_after + 1), (stop_after + 1, S)]
        for first_segment, end in legs:
            if not len(rows):
                break
            part = _follow_clamped(arm, start, steps[first_segment:end],
                                   [g[rows] for g in targets[first_segment:end]], dt, order, clamp, record)
            q_end[rows, first_segment:end], qdot_end[rows, first_segment:end] = part[:2]
            sat_segment[rows, first_segment:end] = part[2]
            if end < S:  # the stop: only the shots not clamped yet go on (a cubic ignores the start acceleration)
                q_end[rows, end:] = qdot_end[rows, end:] = np.nan
                rows = rows[~part[2].any(axis=(1, 2))]
                start = np.zeros((len(rows), 3, 4))
                start[:, 0], start[:, 1] = q_end[rows, end - 1], qdot_end[rows, end - 1]
        if record:
            Q[rows, k + 1:], Qdot[rows, k + 1:], Sat[rows, k + 1:] = (a[:, 1:] for a in part[3:])
    return Tracked(t, Q if record else None, Qdot if record else None, Sat if record else None,
                   ends, q_end, qdot_end, sat_segment, tracking)


def _stays_within(arm, state, steps, targets, dt):
    """(N, S) True where cubic segment s, from its planned start state, keeps |qdot| <= qdot_max and q in
    [q_min, q_max] over its whole duration (so no sample, and no step between samples, can be clamped): checked
    in closed form, the velocity a quadratic and the position a cubic of the segment's time."""
    v_max, q_min, q_max = (np.asarray(x, dtype=float) for x in (arm.qdot_max, arm.q_min, arm.q_max))
    starts = np.stack([state] + list(targets[:-1]), axis=1)  # (N, S, 3, 4)
    goals = np.stack(targets, axis=1)
    T = np.asarray(steps, dtype=float) * dt
    c = np.einsum("sij,nsjk->nsik", boundary_matrix(T, 3), np.concatenate([starts, goals], axis=2))  # (N, S, 6, 4)
    c0, c1, c2, c3 = c[:, :, 0], c[:, :, 1], c[:, :, 2], c[:, :, 3]
    T = T[:, None]
    # velocity c1 + 2 c2 tau + 3 c3 tau^2: its extremes at the ends and at its vertex
    cubic = c3 != 0.0
    safe = np.where(cubic, c3, 1.0)
    taus = [np.zeros_like(c1), np.broadcast_to(T, c1.shape), np.clip(np.where(cubic, -c2 / (3.0 * safe), 0.0), 0.0, T)]
    # position extremes where the velocity vanishes inside the segment
    disc = c2 * c2 - 3.0 * c1 * c3
    root = np.sqrt(np.maximum(disc, 0.0))
    line = np.where(c2 != 0.0, -c1 / (2.0 * np.where(c2 != 0.0, c2, 1.0)), 0.0)
    for sign in (-1.0, 1.0):
        r = np.where(cubic, (-c2 + sign * root) / (3.0 * safe), line)
        taus.append(np.clip(np.where(disc >= 0.0, r, 0.0), 0.0, T))
    tau = np.stack(taus)
    v = c1 + 2.0 * c2 * tau + 3.0 * c3 * tau * tau
    q = c0 + c1 * tau + c2 * tau * tau + c3 * tau ** 3
    # within a tenth of the rounding the loop ignores: the loop would change nothing it marks
    slack = 0.1 * _ROUNDING
    inside = (np.abs(v) <= v_max + slack) & (q >= q_min - slack) & (q <= q_max + slack)
    return inside.all(axis=(0, 3))


def _follow_clamped(arm, state, steps, targets, dt, order, clamp, record):
    """The report's re-spline-and-clamp loop (module docstring) for n shots: (q_end, qdot_end, saturated_in_segment,
    and with ``record`` Q, Qdot, saturated per sample)."""
    n = state.shape[0]
    K = int(np.sum(steps)) + 1
    q_end = np.empty((n, len(steps), 4))
    qdot_end = np.empty((n, len(steps), 4))
    sat_segment = np.zeros((n, len(steps), 4), dtype=bool)
    Q = Qdot = Sat = None
    if record:
        Q, Qdot, Sat = np.empty((n, K, 4)), np.empty((n, K, 4)), np.zeros((n, K, 4), dtype=bool)
        Q[:, 0], Qdot[:, 0] = state[:, 0], 0.0
    # W[r] maps (start state, target state) to the re-spline's state one step later when r steps remain.
    longest = max(steps)
    W = monomials(dt) @ boundary_matrix(dt * np.arange(1, longest + 1), order)  # (longest, 3, 6)
    W_start, W_goal = W[:, :, :3], W[:, :, 3:]
    # Row-major (3, N * 4) states (q, qdot, qddot) so each re-spline is one small matrix product.
    X = np.ascontiguousarray(state.transpose(1, 0, 2)).reshape(3, -1)
    k = 0
    for s, (count, goal) in enumerate(zip(steps, targets)):
        G = np.ascontiguousarray(goal.transpose(1, 0, 2)).reshape(3, -1)
        for remaining in range(count, 0, -1):
            spline = (W_start[remaining - 1] @ X + W_goal[remaining - 1] @ G).reshape(3, n, 4)
            q_now = X[0].reshape(n, 4)
            q_s, v_s = spline[0], spline[1]
            q_new, v_new = clamp(q_now, q_s, v_s, arm, dt)
            # Without a clamp q_new equals q_s to rounding; any clamp that matters moves it (or v) further.
            saturated = (np.abs(q_new - q_s) > _ROUNDING) | (np.abs(v_new - v_s) > _ROUNDING)
            X = np.stack([q_new, v_new, np.where(saturated, 0.0, spline[2])]).reshape(3, -1)
            sat_segment[:, s] |= saturated
            k += 1
            if record:
                Q[:, k], Qdot[:, k], Sat[:, k] = q_new, v_new, saturated
        q_end[:, s], qdot_end[:, s] = X[0].reshape(n, 4), X[1].reshape(n, 4)
    return q_end, qdot_end, sat_segment, Q, Qdot, Sat



def _follow_ideal(state, steps, targets, dt, order, Q, Qdot):
    """Fill Q, Qdot with the planned segments themselves (each starts exactly at the previous target)."""
    k = 0
    for count, goal in zip(steps, targets):
        T = count * dt
        M = boundary_matrix(T, order)
        c = np.einsum("ij,njk->nik", M, np.concatenate([state, goal], axis=1))  # (N, 6, 4)
        if Q is not None:
            V = monomials(dt * np.arange(1, count + 1))  # (count, 3, 6)
            out = np.einsum("mij,njk->nmik", V, c)  # (N, count, 3, 4)
            Q[:, k + 1:k + count + 1] = out[:, :, 0]
            Qdot[:, k + 1:k + count + 1] = out[:, :, 1]
            # The segment ends exactly on its target (the polynomial's value there differs by rounding only).
            Q[:, k + count], Qdot[:, k + count] = goal[:, 0], goal[:, 1]
        state[:] = goal
        k += count
