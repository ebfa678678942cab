"""What the computations hand back: plain frozen dataclasses of numpy arrays.

The data flows one way: arm -> plan -> simulate -> result -> plot / animate. Plots and animations read
these objects; they never recompute physics. Every public result type lives here; the planner's own
intermediate records (``planner.Choice``, ``planner.Prediction``) stay with the planner, which alone reads them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class IKResult:
    """The outcome of one inverse-kinematics solve.

    ``reason`` is one of "converged", "unreachable" (decided from geometry before iterating),
    "singular" or "max_iterations". ``error`` is |fk(q) - p| in metres. ``iterates`` holds every
    Newton / DLS iterate, start included, shape (iterations + 1, 4), so a notebook can draw the path.
    """

    q: np.ndarray
    converged: bool
    iterations: int
    error: float
    reason: str
    iterates: np.ndarray = field(default=None, repr=False)


@dataclass(frozen=True)
class IKBatch:
    """The outcome of ``Arm.ik_many`` for N targets: ``q`` (N, 4), ``converged`` (N,) bool, ``error`` (N,) in m
    (|fk(q) - p|), ``iterations`` (N,) int, ``reason`` (N,) str, each one of ``ik.REASONS``.

    (``ik.SolutionFamily``, what ``Arm.ik_solutions`` returns, stays in ``ik``: it is not a plain record but
    evaluates the closed form at any extension, ``family.at(d)``, which is that module's lesson.)
    """

    q: np.ndarray
    converged: np.ndarray
    error: np.ndarray
    iterations: np.ndarray
    reason: np.ndarray


@dataclass(frozen=True)
class Event:
    """Something that happened at time ``t`` (s) with the ball's centre at ``position`` (m).

    Kinds: "pickup", "release", "rim", "backboard", "made", "floor", "stuck", "out_of_time", "missed".
    ``normal`` is the unit contact normal for "rim" and "backboard", else None.
    """

    kind: str
    t: float
    position: np.ndarray
    normal: np.ndarray = None


@dataclass(frozen=True)
class Flight:
    """The ball's free flight from release to its outcome, sampled at the simulation rate.

    ``t`` (K,) in s (the first sample is the release instant), ``position`` and ``velocity`` (K, 3) of the
    ball's centre in m and m/s, ``state`` (K,) one of "free", "stuck", "done" per sample. ``events`` are
    the contacts and the outcome in time order, each solved exactly on the parabola between samples.
    ``outcome`` is "made" or "missed"; ``t_made`` is the time the make was decided (nan if missed).
    """

    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    state: np.ndarray
    events: tuple
    outcome: str
    made: bool
    t_made: float
    rule: str


@dataclass(frozen=True)
class ShotPlan:
    """A shot decided before the throw: release state, flight time and whether it can score.

    ``feasible`` means a motion within every position and velocity limit that scores exists and was
    chosen; otherwise ``reason`` is a sentence a student can act on. ``expected_outcome`` is "made",
    "missed" or "unreachable" and always equals the outcome ``simulate_shot`` produces with the same
    arguments. ``peak_speed_ratio`` (4,) is max_t |qdot_i(t)| / qdot_max_i over the whole planned motion.
    ``flight_time`` (s) and ``entry_angle`` (rad) are None when nothing is thrown (an unreachable release or pile).

    The make margin of the chosen throw (``planner.make_margin`` states the exact test; None when nothing is
    thrown or the throw itself does not pass it): ``speed_scale_range`` (k_lo, k_hi), the factors on the release
    speed over which the ideal ball still goes in (for example (0.987, 1.012)); ``launch_angle_error_range``
    (lo, hi) in degrees, the launch-angle errors over which it still goes in; ``rim_clearance`` (m), the least
    distance between the ideal ball's surface and the rim's rod along its path (negative: it would touch).
    ``throw_time`` and ``follow_through`` (s) are the times the motion uses, in whole samples at the rate: the
    options', or, with ``quickened`` True, quicker ones the "planned" strategy chose to keep the windup and
    follow-through inside the position limits.
    """

    feasible: bool
    reason: str
    expected_outcome: str
    strategy: str
    release: np.ndarray
    hoop: np.ndarray
    pile: np.ndarray
    flight_time: float
    v0: np.ndarray
    q_pile: np.ndarray
    q_rel: np.ndarray
    qdot_rel: np.ndarray
    peak_speed_ratio: np.ndarray
    entry_angle: float
    lock_prismatic: bool
    speed_scale_range: tuple = None
    launch_angle_error_range: tuple = None
    rim_clearance: float = None
    throw_time: float = None
    follow_through: float = None
    quickened: bool = False


@dataclass(frozen=True)
class ShotResult:
    """A simulated throw: pickup, windup and release, flight, follow-through, home.

    Per sample (N,): ``t`` (s), ``q`` and ``qdot`` (N, 4), ``tip`` (N, 3), ``ball_position`` and
    ``ball_velocity`` (N, 3), ``ball_state`` (N,) one of "ground", "held", "free", "stuck", "done",
    ``saturated`` (N, 4) True where the tracker clamped that joint's velocity or position.
    ``phase_times`` (4,) are the boundaries of the three phases; ``t_release`` the release instant.
    ``release_velocity_error`` is |J qdot - v0| at release, m/s. The limits the run obeyed are kept so a
    plot needs nothing else.
    """

    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    tip: np.ndarray
    ball_position: np.ndarray
    ball_velocity: np.ndarray
    ball_state: np.ndarray
    saturated: np.ndarray
    events: tuple
    outcome: str
    made: bool
    diagnosis: str
    plan: ShotPlan
    hoop: object
    phase_times: np.ndarray
    t_release: float
    release_velocity_error: float
    tracking: str
    q_min: np.ndarray
    q_max: np.ndarray
    qdot_max: np.ndarray


@dataclass(frozen=True)
class MakeMap:
    """Outcomes of throws from one release point into N hoop positions (``shot.make_map``).

    ``hoops`` (N, 3) centres in m; ``outcome`` (N,) "made" / "missed" / "unreachable" ("unreachable" also for
    a hoop that cannot be aimed at: at the release point, or a rim too near the floor); ``feasible`` (N,) as
    ``ShotPlan.feasible``; ``reason`` (N,) the planner's sentence ("" when feasible); ``release_speed`` (N,)
    |v0| in m/s (nan when nothing is thrown); ``peak_speed_ratio`` (N,) the largest joint's
    max |qdot| / qdot_max over the planned motion.
    """

    release: np.ndarray
    hoops: np.ndarray
    outcome: np.ndarray
    feasible: np.ndarray
    reason: np.ndarray
    release_speed: np.ndarray
    peak_speed_ratio: np.ndarray
    strategy: str
    lock_prismatic: bool


@dataclass(frozen=True)
class Tracked:
    """The executed joint motion of N shots sampled at ``rate`` Hz (``tracking.track``).

    ``t`` (K,) in s. With ``record=True``: ``q``, ``qdot`` (N, K, 4) and ``saturated`` (N, K, 4) (True where a
    clamp changed that joint's velocity, step or position at that sample); else these are None.
    ``segment_ends`` (S,) are the sample indices where each segment's target was due, ``q_end`` and ``qdot_end``
    (N, S, 4) the actual states there, and ``saturated_in_segment`` (N, S, 4) whether a joint was clamped at
    any sample of that segment.
    """

    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    saturated: np.ndarray
    segment_ends: np.ndarray
    q_end: np.ndarray
    qdot_end: np.ndarray
    saturated_in_segment: np.ndarray
    tracking: str


@dataclass(frozen=True)
class MakeWindow:
    """Which releases of one throw's ideal ball go in, over (launch angle, release speed) (``shot.make_window``).

    ``launch_angle`` (A,) rad above the horizontal and ``speed`` (S,) m/s, both in the throw's vertical plane
    from ``release`` (3,) toward ``hoop`` (3,) m; ``made`` (S, A) bool by the make margin's test. ``chosen`` and
    ``min_speed`` are the plan's throw and the least-speed throw, each (launch angle rad, speed m/s).
    """

    release: np.ndarray
    hoop: np.ndarray
    launch_angle: np.ndarray
    speed: np.ndarray
    made: np.ndarray
    chosen: tuple
    min_speed: tuple
    strategy: str
