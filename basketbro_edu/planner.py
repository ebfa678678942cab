"""Planning a shot: the release state, the motion around it, and whether it can score within the limits.

A shot is three phases (``court.DEFAULT_DURATIONS``, 3 s each at ``court.DEFAULT_RATE``, 100 Hz):

1. home -> pile, arriving at rest: the ball attaches to the tip at the pile;
2. pile -> release, arriving at ``q_rel`` with ``qdot_rel`` such that ``J(q_rel) qdot_rel = v0`` exactly. The
   arm first moves at rest-to-rest to the *cocked* pose ``q_rel - qdot_rel T_w / 2`` and then throws: in the
   last ``throw_time`` T_w s (0.25 s by default) every joint accelerates linearly from rest to ``qdot_rel``
   (the cubic from (q_w, 0) to (q_rel, qdot_rel) with q_rel - q_w = qdot_rel T_w / 2 has exactly that
   linear velocity). The report's single cubic from the pile swings back by about 0.15 |qdot_rel| T2
   (1.8 rad for 4 rad/s over 3 s) and runs into the position limits; the cocked windup swings back by
   |qdot_rel| T_w / 2 only, and its peaks are known exactly;
3. the follow-through, the mirror image: the release velocity carried on and decelerated linearly to rest in
   ``follow_through`` s (0.25 s), ending at ``q_rel + qdot_rel T_f / 2``, then home at rest.

Every segment but the throw and the follow-through is rest-to-rest, hence monotone with peak speed
1.5 |delta q| / T (cubic) or 15/8 |delta q| / T (quintic); the throw and the follow-through never exceed
|qdot_rel|. So the whole motion is inside the limits exactly when the four poses (pile, cocked, release,
follow-through) are inside the position limits and those peaks are inside the velocity limits: the planner
checks exactly that (``motion_check``), no sampling needed.

Release strategies (``basketbro_edu.strategies``, the registry ``STRATEGIES``; the flight time t fixes v0 by
``ballistics.release_velocity``):

- "fixed": the report's naive choice, a fixed flight time (1 s by default);
- "min_speed": the least release speed, t* = sqrt(2 L / g);
- "clean_entry": the least speed whose entry angle clears ``ballistics.CLEAN_ENTRY_ANGLE``;
  these three release in the configuration Newton-Raphson finds from home (the report's) with the
  minimum-norm joint velocity ``qdot_rel = J^+ v0``;
- "planned" (default): lets the ball's flight decide. It tries flight times from the flattest entry that can
  go in to the longest flight (``strategies.lob_sweep``: lobs included), every closed-form IK branch
  (``arm.ik_solutions``) at extensions across the prismatic interval plus the report's own release, and the
  null-space component of qdot_rel, and checks the **whole** motion (not only the release instant) against the
  position and velocity limits. The flight times are tried in order of their make margin (``make_margin``: the
  widest release-speed margin among throws that tolerate a degree of launch-angle error first); the first one
  with a candidate within the limits whose ideal ball goes in (``flight.fly_outcomes``, exact) is kept, with its
  candidate of lowest peak joint-speed ratio. A hoop without one is searched again on ``FINE_SAMPLES`` flight
  times (flat, rim-touching ones included: a rattle that goes in counts); only then is it infeasible, with the
  reason that binds (``_explain``: a speed limit, a position limit, no clean entry within the limits, the rim
  in the way at every flight time). A shot that fails only because its windup or follow-through pose would pass
  a position limit is planned again with the throw and follow-through halved, down to one sample (a quicker
  flick swings less far past the release; ``ShotPlan.throw_time`` says which was used).

For the free arm ``qdot_rel = J^+ v0 + s n`` (n the unit null vector): ``null_space_speed`` chooses s to
minimise max_i |qdot_i| / qdot_max_i exactly, then s is clipped into the interval (linear constraints) that
keeps the cocked and follow-through poses inside the position limits (with ``secondary="home"`` the
planner keeps the release configuration closest to home, in fractions of each joint's range, among those that
pass).

``secondary="home"`` (the report's section 6: a pull toward home) means, for the free arm, the null-space
pull ``ik.toward_home`` in the Newton-Raphson release and ``HOME_GAIN`` along n in qdot_rel ("fixed",
"min_speed", "clean_entry"), or the feasible release nearest home ("planned"). The locked arm has no null
space, so for it the pull can only choose among the closed-form branches: every strategy then releases in
the branch nearest home (for "planned": the feasible one nearest home).

Hoops the shot cannot be aimed at are not plans: a hoop at the release point, or a rim that is not more
than a ball radius above the floor (a ball could not pass through it). ``hoop.aim_problems`` names them;
``plan_shot`` and ``simulate_shot`` raise ValueError for such a hoop, ``shot.make_map`` marks it
"unreachable" with that sentence as the reason and computes the rest.

Whatever the strategy, the planner then predicts the outcome (``predict``) by executing the chosen motion with
the same deterministic tracker (``tracking.track``) and flight (``flight.fly``, ``flight.fly_outcomes``) as
``shot.simulate_shot``, so ``expected_outcome`` is by construction the simulated outcome, and ``feasible``
means: the planned motion is within every limit, the tracker never clamped, and the ball went in. (A throw the
search already flew from its ideal release, executed without a clamp so that it leaves in that very state, is
not flown a second time.)
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field, fields, replace
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from . import ballistics, court, ik
from ._checks import (DURATION_RANGE, FLIGHT_TIME_RANGE, RATE_RANGE, SPEED_RANGE, as_arm, as_choice, as_position,
                      as_scalar, check_samples)
from .arm import D_MAX, JOINT_NAMES, LOWER_ARM, UPPER_ARM, Arm
from .flight import FLOOR_TOLERANCE, fly, fly_outcomes
from .hoop import aim_problems, shot_hoops
from .results import ShotPlan
from .strategies import FIXED_FLIGHT_TIME, LONGEST_FLIGHT, STRATEGIES
from .tracking import TRACKING_MODES, track

SPLINES = ("cubic", "quintic")
#: Default throw (acceleration) time at the end of phase 2 and follow-through (deceleration) time at the start
#: of phase 3, s: about a human throw's.
THROW_TIME = 0.25
FOLLOW_THROUGH = 0.25
#: How many extensions across the prismatic interval the "every_branch" release candidates try.
D_SAMPLES = 5
#: A release configuration whose smallest singular value of J is below this (m/rad) counts as singular.
SINGULAR_SIGMA = 1e-6
#: The tip must come within this distance of the pile (m) to pick the ball up.
PICKUP_TOLERANCE = 1e-3
#: Null-space gain of ``secondary="home"`` for the fixed strategies, 1/s: qdot_rel += gain (n . (home - q)) n.
HOME_GAIN = 1.0
#: The farthest any pile can be from the shoulder, m: the arm at full extension.
PILE_REACH = UPPER_ARM + D_MAX + LOWER_ARM
_POSITION_TOL = 1e-9


@dataclass(frozen=True)
class ShotOptions:
    """Every option of a shot, validated once: ``plan_shot``, ``simulate_shot`` and ``make_map`` take these as
    keyword arguments.

    ``pile`` (3,) m (default ``court.DEFAULT_PILE``; on or above the floor and within the arm's full reach),
    ``strategy`` a name in ``strategies.STRATEGIES``, ``flight_time`` s (for a strategy that uses it, "fixed":
    default 1 s), ``tracking`` "clamped" or "ideal", ``durations`` three phase durations s, ``rate`` Hz,
    ``spline`` "cubic" or "quintic", ``secondary`` None or "home" (a pull toward home: module docstring),
    ``throw_time`` and ``follow_through`` s (the longest: a strategy that ``quickens`` may use quicker ones,
    ``predict``). Ranges (``basketbro_edu._checks``): ``flight_time`` in
    [0.001, 1000] s, ``rate`` in [1, 10000] Hz, each duration, ``throw_time`` and ``follow_through`` in
    [0.001, 60] s, and at most 100,000 samples in all (``sum(durations) rate``), which bounds the tracker's
    work. A bad value raises ValueError naming the option.

    >>> ShotOptions(strategy="fixed", flight_time=0.8).steps
    (300, 275, 25, 25, 275)
    >>> ShotOptions(spline="linear")
    Traceback (most recent call last):
    ...
    ValueError: spline must be one of 'cubic', 'quintic', got 'linear'
    """

    pile: np.ndarray = None
    strategy: str = "planned"
    flight_time: float = None
    tracking: str = "clamped"
    durations: tuple = court.DEFAULT_DURATIONS
    rate: float = court.DEFAULT_RATE
    spline: str = "cubic"
    secondary: str = None
    throw_time: float = THROW_TIME
    follow_through: float = FOLLOW_THROUGH
    #: samples of: home -> pile, pile -> cocked, throw, follow-through, -> home
    steps: tuple = field(init=False, repr=False)

    def __post_init__(self):
        set_ = object.__setattr__
        pile = court.DEFAULT_PILE.copy() if self.pile is None else as_position(self.pile, "pile")
        if pile[2] < court.FLOOR_Z + court.BALL_RADIUS - _POSITION_TOL:
            raise ValueError(f"pile must be on or above the floor (z >= {court.FLOOR_Z + court.BALL_RADIUS:.2f} m, "
                             f"the ball resting on it), got {self.pile!r}")
        if np.linalg.norm(pile) > PILE_REACH:
            raise ValueError(f"pile must be within the arm's full reach (|pile| <= {PILE_REACH:g} m from the "
                             f"shoulder), got {self.pile!r}")
        set_(self, "pile", pile)
        strategy = as_choice(self.strategy, "strategy", tuple(STRATEGIES))
        flight_time = self.flight_time
        if flight_time is None:
            flight_time = FIXED_FLIGHT_TIME
        elif not STRATEGIES[strategy].uses_flight_time:
            users = [name for name, s in STRATEGIES.items() if s.uses_flight_time]
            raise ValueError(f"flight_time is only used by strategy={' or '.join(map(repr, users))}, got "
                             f"flight_time={flight_time!r} with strategy={strategy!r}")
        set_(self, "flight_time", as_scalar(flight_time, "flight_time", "flight time in seconds",
                                            low=FLIGHT_TIME_RANGE[0], high=FLIGHT_TIME_RANGE[1]))
        as_choice(self.tracking, "tracking", TRACKING_MODES)
        as_choice(self.spline, "spline", SPLINES)
        if self.secondary is not None and not (isinstance(self.secondary, str) and self.secondary == "home"):
            raise ValueError(f"secondary must be None or 'home', got {self.secondary!r}")
        rate = as_scalar(self.rate, "rate", "sample rate in Hz", low=RATE_RANGE[0], high=RATE_RANGE[1])
        set_(self, "rate", rate)
        durations = self.durations
        if isinstance(durations, (str, bytes)) or np.shape(durations) != (3,):
            raise ValueError(f"durations must be three positive phase durations in seconds, got {durations!r}")
        low, high = DURATION_RANGE
        durations = tuple(as_scalar(d, "durations", "phase duration in seconds", low=low, high=high)
                          for d in durations)
        set_(self, "durations", durations)
        check_samples(sum(durations), rate, "durations and rate")
        throw_time = as_scalar(self.throw_time, "throw_time", "throw time in seconds", low=low, high=high)
        follow_through = as_scalar(self.follow_through, "follow_through", "follow-through time in seconds",
                                   low=low, high=high)
        set_(self, "throw_time", throw_time)
        set_(self, "follow_through", follow_through)
        n1, n2, n3 = (int(round(d * rate)) for d in durations)
        nw, nf = int(round(throw_time * rate)), int(round(follow_through * rate))
        if min(n1, nw, nf) < 1 or n2 - nw < 1 or n3 - nf < 1:
            raise ValueError(f"durations {durations} s, throw_time {throw_time} s and follow_through "
                             f"{follow_through} s must each span at least one sample at {rate} Hz, the throw "
                             f"shorter than the second phase and the follow-through shorter than the third")
        set_(self, "steps", (n1, n2 - nw, nw, nf, n3 - nf))

    @property
    def order(self):
        """The splines' polynomial order: 3 (cubic) or 5 (quintic)."""
        return 3 if self.spline == "cubic" else 5

    @property
    def plan(self):
        """The ``strategies.Strategy`` record of ``strategy``."""
        return STRATEGIES[self.strategy]

    def with_throw_times(self, throw_time, follow_through):
        """These options with other throw and follow-through times, s (ValueError if one spans less than a sample).

        >>> ShotOptions().with_throw_times(0.125, 0.0625).steps
        (300, 288, 12, 6, 294)
        """
        flight_time = self.flight_time if self.plan.uses_flight_time else None  # None: as given
        return replace(self, flight_time=flight_time, throw_time=throw_time, follow_through=follow_through)


def shot_options(options):
    """``ShotOptions(**options)`` for the keyword arguments of a shot function (ValueError for an unknown one)."""
    unknown = sorted(set(options) - set(ShotOptions.__dataclass_fields__) | ({"steps"} & set(options)))
    if unknown:
        known = ", ".join(name for name in ShotOptions.__dataclass_fields__ if name != "steps")
        raise ValueError(f"{unknown[0]} is not a shot option; the options are {known}")
    return ShotOptions(**options)


# -- the null-space choice ----------------------------------------------------------------------------------


def null_space_speed(qdot, n, qdot_max):
    """The s minimising max_i |qdot_i + s n_i| / qdot_max_i, exactly; qdot (..., 4), n (..., 4) -> s (...).

    With w_i = |n_i| / qdot_max_i and r_i = -qdot_i / n_i the objective is max_i w_i |s - r_i| (joints with
    n_i = 0 add a constant), a weighted 1-centre problem on a line. For one pair of joints the best value is
    w_i w_j |r_i - r_j| / (w_i + w_j), at s = (w_i r_i + w_j r_j) / (w_i + w_j); by Helly's theorem in one
    dimension the optimum over all joints is the largest such value, attained in the intersection of the
    intervals |s - r_i| <= value / w_i.

    >>> float(null_space_speed(np.array([1.0, -1.0]), np.array([1.0, 1.0]), np.array([1.0, 1.0])))
    0.0
    >>> float(null_space_speed(np.array([2.0, 0.0]), np.array([1.0, 1.0]), np.array([1.0, 1.0])))  # both at 1
    -1.0
    """
    qdot, n = np.broadcast_arrays(np.asarray(qdot, float), np.asarray(n, float))
    w = np.abs(n) / qdot_max
    # A joint the null motion moves by less than 1e-9 of the largest component counts as idle (constant).
    moving = np.abs(n) > 1e-9 * np.max(np.abs(n), axis=-1, keepdims=True)
    r = np.where(moving, -qdot / np.where(moving, n, 1.0), 0.0)
    best_value = np.zeros(qdot.shape[:-1])
    pair_point = np.zeros(qdot.shape[:-1])
    for i in range(qdot.shape[-1]):
        for j in range(i + 1, qdot.shape[-1]):
            wi, wj = w[..., i], w[..., j]
            both = moving[..., i] & moving[..., j]
            total = np.where(both, wi + wj, 1.0)
            value = np.where(both, wi * wj * np.abs(r[..., i] - r[..., j]) / total, 0.0)
            better = value > best_value
            best_value = np.where(better, value, best_value)
            pair_point = np.where(better, (wi * r[..., i] + wj * r[..., j]) / total, pair_point)
    candidates = [pair_point]
    # Every moving joint's interval |s - r_i| <= value / w_i holds the optimum; the middle of their
    # intersection covers a flat optimum (a nearly idle joint), the pairs' points the usual sharp one.
    reach = np.where(moving, best_value[..., None] / np.where(moving, w, 1.0), np.inf)
    lo = np.max(np.where(moving, r - reach, -np.inf), axis=-1)
    hi = np.min(np.where(moving, r + reach, np.inf), axis=-1)
    candidates.append(np.where(moving.any(-1), 0.5 * (lo + hi), 0.0))
    best_s, best_f = np.zeros(qdot.shape[:-1]), np.full(qdot.shape[:-1], np.inf)
    for s in candidates:  # evaluating each candidate keeps the answer exact to rounding
        f = np.max(np.abs(qdot + s[..., None] * n) / qdot_max, axis=-1)
        better = f < best_f
        best_s, best_f = np.where(better, s, best_s), np.where(better, f, best_f)
    return best_s


# -- peaks of the planned motion -----------------------------------------------------------------------------


# The largest and the sum over the last axis, the four joints, of (..., 4): written pairwise because numpy's
# reduction over an axis of four is several times slower on the search's arrays.
def _max_over_joints(x):
    return np.maximum(np.maximum(x[..., 0], x[..., 1]), np.maximum(x[..., 2], x[..., 3]))


def _sum_over_joints(x):
    return (x[..., 0] + x[..., 1]) + (x[..., 2] + x[..., 3])


def _rest_to_rest_peak(delta, T, order):
    """Peak speed of a rest-to-rest segment: 1.5 |delta| / T (cubic), 15/8 |delta| / T (quintic)."""
    return np.abs(delta) * ((1.5 if order == 3 else 1.875) / T)


def poses(arm, opts, q_rel, qdot_rel):
    """The cocked and follow-through poses ``q_rel - qdot_rel T_w / 2`` and ``q_rel + qdot_rel T_f / 2`` (..., 4),
    T_w and T_f the throw and follow-through times in whole samples at the rate."""
    _, _, nw, nf, _ = opts.steps
    dt = 1.0 / opts.rate
    return q_rel - qdot_rel * (nw * dt / 2), q_rel + qdot_rel * (nf * dt / 2)


def time_factor(arm, opts, q_rel, qdot_rel):
    """The largest factor k <= 1 on the throw and follow-through times that keeps both ``poses`` of q_rel,
    qdot_rel (..., 4) inside the position limits (...,): joint by joint k |qdot| T_w / 2 must fit the room behind
    the release and k |qdot| T_f / 2 the room ahead of it. 0 where a release sits on a limit, moving off it."""
    _, _, nw, nf, _ = opts.steps
    speed = np.abs(qdot_rel)
    # the room, with motion_check's tolerance: a joint on its limit with a rounding-level speed is not moving off it
    ahead = np.where(qdot_rel > 0, arm.q_max - q_rel, q_rel - arm.q_min) + _POSITION_TOL
    behind = np.where(qdot_rel > 0, q_rel - arm.q_min, arm.q_max - q_rel) + _POSITION_TOL
    moving = speed > 0
    safe = np.where(moving, speed, 1.0)
    k = np.minimum(2.0 * behind * opts.rate / (safe * nw), 2.0 * ahead * opts.rate / (safe * nf))
    return np.minimum(np.min(np.where(moving, np.maximum(k, 0.0), np.inf), axis=-1), 1.0)


def motion_check(arm, opts, q_pile, q_rel, qdot_rel):
    """Peak speed ratios (..., 4) and position-limit excesses (..., 4) (m or rad past a limit, 0 if none) of
    the whole planned motion, exactly (module docstring), for releases q_rel, qdot_rel of shape (..., 4)."""
    dt = 1.0 / opts.rate
    n1, n_cock, _, _, nh = opts.steps
    q_cocked, q_follow = poses(arm, opts, q_rel, qdot_rel)
    peak = np.maximum(np.abs(qdot_rel), _rest_to_rest_peak(q_pile - arm.home, n1 * dt, opts.order))
    for delta, count in ((q_cocked - q_pile, n_cock), (arm.home - q_follow, nh)):
        np.maximum(peak, _rest_to_rest_peak(delta, count * dt, opts.order), out=peak)
    # how far a pose is past [q_min, q_max] is |q - middle| - half the range, where positive
    middle, half = 0.5 * (arm.q_min + arm.q_max), 0.5 * (arm.q_max - arm.q_min)
    past = np.maximum(np.abs(q_cocked - middle), np.abs(q_follow - middle)) - (half + _POSITION_TOL)
    return peak / arm.qdot_max, np.maximum(past, 0.0)


def _null_space_interval(arm, opts, q_rel, qdot, n):
    """The interval [s_lo, s_hi] keeping both poses of q_rel, qdot + s n inside the position limits."""
    _, _, nw, nf, _ = opts.steps
    dt = 1.0 / opts.rate
    lo = np.full(qdot.shape[:-1], -np.inf)
    hi = np.full(qdot.shape[:-1], np.inf)
    for sign, T in ((-1.0, nw * dt / 2), (1.0, nf * dt / 2)):
        base = q_rel + sign * T * qdot  # pose at s = 0; it moves by sign T n per unit s
        slope = np.broadcast_to(sign * T * n, base.shape)
        moving = slope != 0
        safe = np.where(moving, slope, 1.0)
        a, b = (arm.q_min - base) / safe, (arm.q_max - base) / safe
        lo = np.maximum(lo, np.where(moving, np.minimum(a, b), -np.inf).max(-1))
        hi = np.minimum(hi, np.where(moving, np.maximum(a, b), np.inf).min(-1))
    return lo, hi


# -- choosing the release ------------------------------------------------------------------------------------


def _pile_configuration(arm, pile):
    """The closed-form configuration at the pile reached from home with the lowest peak speed ratio."""
    family = arm.ik_solutions(pile)
    if not family.reachable:
        return None
    lo, hi = family.d_interval
    candidates = np.concatenate([family.at(d) for d in np.linspace(lo, hi, D_SAMPLES if hi > lo else 1)])
    if len(candidates) == 0:
        return None
    ratio = np.max(np.abs(candidates - arm.home) / arm.qdot_max, axis=1)
    return candidates[int(np.argmin(ratio))]


def _every_branch(arm, release):
    """Release configurations (C, 4): every branch at D_SAMPLES extensions, non-singular."""
    family = arm.ik_solutions(release)
    lo, hi = family.d_interval
    candidates = np.concatenate([family.at(d) for d in np.linspace(lo, hi, D_SAMPLES if hi > lo else 1)])
    return candidates[arm.min_singular_value(candidates) > SINGULAR_SIGMA]


def _newton_release(arm, release, secondary):
    """The release configuration Newton-Raphson finds from home, as in the report ((1, 4), or (0, 4))."""
    result = arm.ik(release, arm.home, secondary=ik.toward_home(arm) if secondary == "home" else None, start="q0")
    if not result.converged:
        result = arm.ik(release, arm.home)
    if not result.converged or arm.min_singular_value(result.q) <= SINGULAR_SIGMA:
        return np.empty((0, 4))
    return result.q[None]


def release_candidates(arm, release, kind, secondary):
    """The release configurations (C, 4) a strategy tries: ``kind`` is its ``Strategy.release``; with
    ``secondary="home"`` the locked arm keeps only the branch nearest home."""
    if kind == "every_branch":
        return _every_branch(arm, release)
    if arm.lock_prismatic and secondary == "home":  # no null space: the branch nearest home
        Q = _every_branch(arm, release)
        return Q[np.argmin(home_distance(arm, Q))][None] if len(Q) else Q
    return _newton_release(arm, release, secondary)


def _settings():
    """The numbers ``_prepared`` depends on besides its arguments: this module's and ``ik``'s constants (a notebook
    may change one, ``ik.DLS_DAMPING`` say), as (name, value) pairs, so that a changed one is never served from
    the cache."""
    return tuple((name, value) for module in (ik, sys.modules[__name__]) for name, value in vars(module).items()
                 if name.isupper() and type(value) in (int, float))


def _arm_key(arm):
    """An arm by its values (``Arm`` compares by identity, and the shot lab builds a new one for every plan)."""
    return (arm.lock_prismatic,) + tuple(tuple(a.tolist()) for a in (arm.q_min, arm.q_max, arm.qdot_max, arm.home))


@lru_cache(maxsize=64)
def _prepared(arm_key, pile, release, kind, criterion, secondary, settings):
    """What ``choose`` needs before any hoop, for an arm given by ``_arm_key`` and a pile and a release given as
    tuples: the pile configuration (None if unreachable) and the release candidates (``_Releases``; None if every
    one is singular), read-only.

    Kept for the last 64 (arm, pile, release, strategy, ``_settings()``): they depend on nothing else, and a make
    map, the shot lab's hoop sliders and a sweep of hoops re-plan the same release many times.
    """
    lock, q_min, q_max, qdot_max, home = arm_key
    arm = Arm(lock_prismatic=lock, q_min=q_min, q_max=q_max, qdot_max=qdot_max, home=home)
    pile, release = np.array(pile), np.array(release)
    q_pile = _pile_configuration(arm, pile)
    if q_pile is None:
        return None, None
    q_pile.flags.writeable = False
    Q = release_candidates(arm, release, kind, secondary)
    plain = np.zeros(len(Q), bool)
    if criterion == "make_margin" and len(Q):
        # the report's release (Newton from home, minimum-norm qdot) is a candidate too, so the search never
        # misses a throw the "fixed" strategy would make
        newton = _newton_release(arm, release, None if arm.lock_prismatic else secondary)
        Q = np.concatenate([Q, newton, newton])
        plain = np.r_[plain, np.zeros(len(newton), bool), np.ones(len(newton), bool)]
    if len(Q) == 0:
        return q_pile, None
    R = _releases(arm, Q, plain)
    for array in (R.Q, R.plain, R.pinv) + (() if R.n is None else (R.n,)):
        array.flags.writeable = False
    return q_pile, R


def home_distance(arm, Q):
    """How far configurations Q (..., 4) are from home: max_i |q_i - home_i| / (range of joint i)."""
    span = np.where(arm.q_max > arm.q_min, arm.q_max - arm.q_min, 1.0)
    return np.max(np.abs(Q - arm.home) / span, axis=-1)


@dataclass(frozen=True)
class Choice:
    """The planner's choice for H hoops from one release (arrays with a leading H axis); internal to the
    planner (``predict`` turns it into outcomes, ``shot_plan`` into a ``ShotPlan``). ``speed_range`` (H, 2) and
    ``angle_range`` (H, 2, rad) are the chosen throw's make margin (``make_margin``), nan where nothing is
    thrown; ``ideal_made`` (H,) marks the throws whose ideal release the search flew and saw go in, clear of the
    rim's rod (``make_margin``'s test), so a motion executed without a clamp, releasing that same state, need not
    be flown again."""

    status: np.ndarray  # "ok", "unreachable" (no throw at all), "limits" (thrown, a limit binds), "rim"
    reason: np.ndarray
    flight_time: np.ndarray
    v0: np.ndarray
    q_pile: np.ndarray
    q_rel: np.ndarray
    qdot_rel: np.ndarray
    peak_speed_ratio: np.ndarray
    entry_angle: np.ndarray
    speed_range: np.ndarray
    angle_range: np.ndarray
    ideal_made: np.ndarray = None  # (H,) True where the search flew this very release and it went in cleanly
    #: (H,) where no throw was found but some candidate within the speed limits passed a position limit only at its
    #: cocked or follow-through pose, at a flight time whose ideal ball clears the rim: the largest factor (< 1) on
    #: the throw and follow-through times that brings such a pose back inside (``time_factor``); 0 elsewhere.
    time_factor: np.ndarray = None
    #: (H, 2) the throw and follow-through times (s) the motion uses, whole samples at the rate.
    throw_times: np.ndarray = None


def _fmt(p):
    return "(" + ", ".join(f"{v:.2f}" for v in p) + ")"


def _unreachable_reason(arm, what, p):
    reach = UPPER_ARM + LOWER_ARM + float(arm.q_max[2])
    mode = "locked arm" if arm.lock_prismatic else "free arm"
    norm = float(np.linalg.norm(p))
    if norm > reach:
        return (f"{what} {_fmt(p)} is outside the workspace of the {mode} (|p| = {norm:.2f} m > {reach:g} m): "
                f"move it closer")
    return f"{what} {_fmt(p)} cannot be reached within the joint limits of the {mode}: move it"


def _limit_reason(ratio, past, quick_fix=False):
    """A sentence for the motion that comes closest to the limits; with ``quick_fix`` (a quicker throw would bring
    its poses inside) a position excess beside a speed excess is left out: the speed is what binds."""
    k = int(np.argmax(ratio))
    parts = []
    if ratio[k] > 1.0:
        digits = 2  # and more where two would print the limit itself, "1.00"
        while f"{ratio[k]:.{digits}f}" == "1." + "0" * digits and digits < 6:
            digits += 1
        parts.append(f"needs {ratio[k]:.{digits}f} times the speed limit of joint {JOINT_NAMES[k]}")
    if np.any(past > 0) and not (quick_fix and parts):
        j = int(np.argmax(past))
        parts.append(f"the windup or follow-through would pass the position limit of joint {JOINT_NAMES[j]} "
                     f"(by {past[j]:.2g})")
    advice = "move the hoop closer or raise the limits" if ratio[k] > 1.0 else "move the release point or the hoop"
    return " and ".join(parts) + ": " + advice


# -- the make margin: how much error the ideal ball tolerates ----------------------------------------------------

#: The make margin's search brackets: release-speed scales in [1 - SPEED_BRACKET, 1 + SPEED_BRACKET], launch-angle
#: errors within +-ANGLE_BRACKET rad; bisection steps.
SPEED_BRACKET = 0.25
ANGLE_BRACKET = float(np.radians(15.0))
_BISECTIONS = 13
#: The launch-angle error, either way, a throw must tolerate to be ranked by its speed margin first, rad: about a
#: practised shooter's (Hamilton and Reinschmidt 1997).
ANGLE_TOLERANCE = float(np.radians(1.0))


def _goes_in(d_h, dz, v_h, v_z, ring, contact):
    """The make margin's test (``make_margin``) for a ball leaving with horizontal speed ``v_h`` (along the
    direction of the hoop, ``d_h`` m away horizontally, ``dz`` m above) and vertical speed ``v_z``; array-wise."""
    g = court.G
    disc = v_z * v_z - 2.0 * g * dz
    root = np.sqrt(np.maximum(disc, 0.0))  # the vertical speed at either crossing of the rim plane
    # 1 / sin(entry angle), the ball's speed over its vertical speed there (huge when it never gets there)
    slant = np.hypot(v_h, root) / np.maximum(root, 1e-300)
    offset = v_h * (v_z + root) / g - d_h  # where it comes down through the plane, past (+) the centre
    ok = (disc > 0) & (np.abs(offset) < ring - contact * slant)
    # a ball released below the rim crosses the plane on the way up first: in front of the rim, clear of it
    rising = v_h * (v_z - root) / g - d_h
    return ok & ((dz <= 0) | (rising < -(ring + contact * slant)))


def clears_rim(release, hoop, velocities):
    """Whether balls from ``release`` (3,) with ``velocities`` (..., 3) go in by ``make_margin``'s test at the Hoop
    ``hoop``: down through the rim plane, clear of the rod front and back (and up in front of it)."""
    d = hoop.center - release
    d_h = np.hypot(d[0], d[1])
    unit = d[:2] / d_h if d_h > 0 else np.array([1.0, 0.0])
    v = np.asarray(velocities, float)
    # off the throw's vertical plane, the sideways offset at the rim plane must fit too: this test is for the plane
    return _goes_in(d_h, d[2], v[..., :2] @ unit, v[..., 2], hoop.ring_radius, hoop.contact_distance)


def _ranges(test, far):
    """Bisection, for every throw at once, for the ends of the runs of ``test(x)`` True from x = 0 toward ``far``
    (each row of ``far`` one direction); test(0) is True where it matters."""
    ok_far = test(far)
    a, b = np.zeros_like(far), far
    for _ in range(_BISECTIONS):
        mid = 0.5 * (a + b)
        good = test(mid)
        a, b = np.where(good, mid, a), np.where(good, b, mid)
    return np.where(ok_far, far, a)


def make_margin(release, centres, v0, ring, contact, *, ranges=True):
    """The make margin of throws from ``release`` (3,) with velocities ``v0`` (..., 3) at rims ``centres``
    (..., 3) of ring radius ``ring`` and contact distance ``contact`` (m, ``Hoop.ring_radius``,
    ``Hoop.contact_distance``).

    Returns ``(criterion, speed_range, angle_range)``: the release-speed scales (..., 2) and launch-angle errors
    (..., 2, rad) over which the ball still goes in, and the planner's ``criterion`` (...), larger is better.

    "Goes in", for the margin: the parabola is solved exactly for where it comes down through the rim plane,
    and there the ball, continuing straight at that crossing's entry angle beta, clears the rim's rod front and
    back: its offset delta from the centre along the throw is less than the window w = ``ring - contact /
    sin(beta)`` (a ball released below the rim must also pass up in front of the rim, clear of it). Both errors
    keep the ball in the throw's vertical plane. The ranges are found by bisection, up to the brackets
    ``1 +- SPEED_BRACKET`` and ``+-ANGLE_BRACKET``; they are nan for a throw that does not pass the test itself
    (an entry flatter than ``Hoop.clean_entry_angle``, w <= 0). ``ranges=False`` skips them (nan).

    The criterion is their first-order estimate, in closed form: the speed margin m_k = w / |d delta / d k| (k the
    speed scale) for a throw whose angle margin w / |d delta / d phi| is at least ``ANGLE_TOLERANCE``, m_k - 0.5
    for one whose is not (a lob can be forgiving in speed and not in angle), and -1 + (sin(beta) - contact /
    ring) / 2 for one that does not pass the test (steeper is closer). With v_h, v_z the release velocity's
    horizontal and vertical parts, t_d the time it comes down through the rim plane and u its vertical speed
    there: d delta / d k = v_h t_d (1 + v_z / u) and d delta / d phi = v_h^2 (1 + v_z / u) / g - v_z t_d. So the
    planner prefers the widest speed margin among the throws that tolerate a degree of launch-angle error, then
    the widest speed margin, then the steepest entry.

    >>> from basketbro_edu.hoop import Hoop
    >>> hoop, t = Hoop(court.DEFAULT_HOOP), 1.0
    >>> v0 = (hoop.center - court.DEFAULT_RELEASE) / t + [0.0, 0.0, 0.5 * court.G * t]
    >>> criterion, speeds, angles = make_margin(court.DEFAULT_RELEASE, hoop.center, v0, hoop.ring_radius,
    ...                                         hoop.contact_distance)
    >>> speeds.round(4).tolist(), np.degrees(angles).round(2).tolist(), round(float(criterion), 4)
    ([0.9911, 1.0089], [-1.91, 1.73], 0.0089)
    """
    release = np.asarray(release, float)
    d = np.asarray(centres, float) - release
    v0 = np.asarray(v0, float)
    d, v0 = np.broadcast_arrays(d, v0)
    d_h = np.hypot(d[..., 0], d[..., 1])
    unit = np.where(d_h[..., None] > 0, d[..., :2] / np.where(d_h > 0, d_h, 1.0)[..., None], [1.0, 0.0])
    v_h = np.sum(v0[..., :2] * unit, axis=-1)
    v_z, dz = v0[..., 2], d[..., 2]
    ring, contact = np.broadcast_to(ring, dz.shape), np.broadcast_to(contact, dz.shape)
    good = _goes_in(d_h, dz, v_h, v_z, ring, contact)
    g = court.G
    u = np.sqrt(np.maximum(v_z * v_z - 2.0 * g * dz, 0.0))
    steep = u / np.where(np.hypot(v_h, u) > 0, np.hypot(v_h, u), 1.0)
    safe_u = np.maximum(u, 1e-300)
    t_d = (v_z + u) / g
    window = ring - contact / np.maximum(steep, 1e-300)
    along = 1.0 + v_z / safe_u
    m_k = window / np.maximum(np.abs(v_h * t_d * along), 1e-300)
    m_phi = window / np.maximum(np.abs(v_h * v_h * along / g - v_z * t_d), 1e-300)
    criterion = np.where(m_phi >= ANGLE_TOLERANCE, m_k, m_k - 0.5)
    criterion = np.where(good, np.minimum(criterion, SPEED_BRACKET), -1.0 + 0.5 * (steep - contact / ring))
    speed_range = np.full(dz.shape + (2,), np.nan)
    angle_range = np.full(dz.shape + (2,), np.nan)
    if ranges:
        def varied(x):  # rows: speed scale - 1 down, up; launch-angle error down, up (rad)
            k, phi = 1.0 + x[:2], x[2:]
            c, s = np.cos(phi), np.sin(phi)
            return _goes_in(d_h, dz, np.concatenate([k * v_h, c * v_h - s * v_z]),
                            np.concatenate([k * v_z, s * v_h + c * v_z]), ring, contact)

        brackets = np.array([-SPEED_BRACKET, SPEED_BRACKET, -ANGLE_BRACKET, ANGLE_BRACKET])
        ends = _ranges(varied, np.broadcast_to(brackets.reshape((4,) + (1,) * dz.ndim), (4,) + dz.shape))
        speed_range = np.where(good[..., None], np.stack([1.0 + ends[0], 1.0 + ends[1]], -1), np.nan)
        angle_range = np.where(good[..., None], np.stack([ends[2], ends[3]], -1), np.nan)
    return criterion, speed_range, angle_range


# -- searching the candidates ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Releases:
    """The release configurations a search tries, with what it reuses for every hoop and flight time: ``Q``
    (C, 4), ``plain`` (C,) True for those released with the minimum-norm qdot, the pseudo-inverses of their
    active Jacobians (C, k, 3) and their unit null vectors ``n`` (C, 4) (None for the locked arm)."""

    Q: np.ndarray
    plain: np.ndarray
    pinv: np.ndarray
    n: np.ndarray


def _releases(arm, Q, plain):
    n = None if arm.lock_prismatic else ik.null_space(arm, Q)
    return _Releases(Q, plain, np.linalg.pinv(arm.active_jacobian(Q)), n)


def _evaluate(arm, opts, q_pile, R, release, centres, T):
    """Release velocities v0 (H, F, 3), joint velocities (H, F, C, 4) and the motion's peak speed ratios and
    position excesses (H, F, C, 4) for hoops ``centres`` (H, 3), flight times ``T`` (H, F) and the release
    configurations of ``R`` (``_Releases``)."""
    strategy = opts.plan
    Q, plain = R.Q, R.plain
    v0 = (centres - release)[:, None, :] / T[..., None]
    v0[..., 2] += 0.5 * court.G * T  # ballistics.release_velocity, equation (1), for every (hoop, time)
    qdot = np.zeros(v0.shape[:-1] + (len(Q), 4))  # J^+ v0, the minimum-norm joint velocities (d stays 0 locked)
    qdot[..., arm.active] = np.einsum("ckj,...j->...ck", R.pinv, v0)
    if not arm.lock_prismatic:
        n = R.n
        if strategy.null_space == "optimal":
            s = null_space_speed(qdot, n, arm.qdot_max)
            s_lo, s_hi = _null_space_interval(arm, opts, Q, qdot, n)
            s = np.where(s_lo <= s_hi, np.clip(s, s_lo, s_hi), s)  # convex: the clip is the constrained optimum
        elif opts.secondary == "home":
            s = np.broadcast_to(HOME_GAIN * np.einsum("ck,ck->c", arm.home - Q, n), qdot.shape[:-1])
        else:
            s = np.zeros(qdot.shape[:-1])
        qdot = qdot + np.where(plain, 0.0, s)[..., None] * n
    ratio, past = motion_check(arm, opts, q_pile, Q, qdot)
    return v0, qdot, ratio, past


#: Flight times the "make_margin" search evaluates per round (in order of margin), the finer sweep it falls back
#: to for hoops the first pass finds no throw for, and how many flat (rim-touching) flight times within the limits
#: it then flies per hoop, steepest first, for a rattle that still goes in.
ROUND = 2
FINE_SAMPLES = 160
RATTLES = 24
#: Hoops whose every candidate on the first pass needs more than ``NEAR_LIMITS`` times a speed limit or passes a
#: position limit by more than ``NEAR_POSITION`` (rad or m, summed over the joints; for a strategy that ``quickens``,
#: only at flight times whose ideal ball does not clear the rim: a quicker throw brings the poses back) are not
#: searched again: between neighbouring flight times of the first pass the joint speeds change by far less.
NEAR_LIMITS = 1.1
NEAR_POSITION = 0.2
#: A ``make_margin`` criterion above this passes its clean test (the ideal ball clears the rim's rod).
_CLEAN = -0.5


def airborne(position, hoops):
    """(H,) True where a ball released at ``position`` (3,) or (H, 3) starts with its bottom on or above each hoop's
    floor (to the flight's ``FLOOR_TOLERANCE``): only then does it fly (``predict`` says why not)."""
    floor = np.array([h.floor_z for h in hoops]) + court.BALL_RADIUS - FLOOR_TOLERANCE
    return np.asarray(position)[..., 2] >= floor


class _Found(NamedTuple):
    """What ``_search`` found per hoop: ``found`` (H,), the flight time's column ``f`` and the candidate ``c`` (H,),
    the release ``v0`` (H, 3), ``qdot`` (H, 4) and peak ``ratio`` (H, 4) of the found ones, every flight time's
    ``margin`` (H, F), and ``evaluation`` (``_evaluate``'s result for every hoop and flight time in the order of T,
    with ``rattles``; else None)."""

    found: np.ndarray
    f: np.ndarray
    c: np.ndarray
    v0: np.ndarray
    qdot: np.ndarray
    ratio: np.ndarray
    margin: np.ndarray
    evaluation: list


def _search(arm, opts, q_pile, R, release, hoops, centres, flies, T, H, score, rattles=False):
    """The "make_margin" search over flight times T (H, F), in order of margin: the first flight time (per hoop)
    with a candidate within the limits whose ideal ball goes in (``flight.fly_outcomes``). Flight times whose
    ideal ball does not clear the rim's rod (``make_margin``'s test) are flown only with ``rattles``, the
    ``RATTLES`` steepest within the limits; only hoops a ball ``flies`` to (``airborne``, (H,)) are searched.
    Returns ``_Found``."""
    ring = np.array([h.ring_radius for h in hoops])
    contact = np.array([h.contact_distance for h in hoops])
    v_all = (centres - release)[:, None, :] / T[..., None]
    v_all[..., 2] += 0.5 * court.G * T
    margin = make_margin(release, centres[:, None], v_all, ring[:, None], contact[:, None], ranges=False)[0]
    order = np.argsort(-margin, axis=1, kind="stable")
    found = np.zeros(H, bool)
    f_best, c_best = np.zeros(H, int), np.zeros(H, int)
    v_best, qdot_best, ratio_best = np.zeros((H, 3)), np.zeros((H, 4)), np.zeros((H, 4))
    F = T.shape[1]
    evaluation = None
    # a few flight times at a time, best first: most hoops end in the first round
    for start, stop in ((0, F),) if rattles else ((k, k + ROUND) for k in range(0, F, ROUND)):
        rows = np.flatnonzero(~found & flies
                              & (margin[np.arange(H), order[:, start]] > (-np.inf if rattles else _CLEAN)))
        if not len(rows):
            break
        cols = order[rows, start:stop]  # in margin order
        # with ``rattles`` every flight time, evaluated in the order of T: ``at`` maps margin order to evaluated order
        at = cols if rattles else np.broadcast_to(np.arange(stop - start), cols.shape)
        times = T[rows] if rattles else T[rows[:, None], cols]
        v0, qdot, ratio, past = _evaluate(arm, opts, q_pile, R, release, centres[rows], times)
        if rattles and len(rows) == H:
            evaluation = [v0, qdot, ratio, past]
        within = (_max_over_joints(ratio) <= 1.0) & (_max_over_joints(past) == 0)  # (R, B, C)
        within &= (np.linalg.norm(v0, axis=-1) <= SPEED_RANGE[1])[..., None]  # a flight simulates no faster
        allowed = np.take_along_axis(within.any(-1), at, axis=1)  # (R, B) in margin order
        fly_it = allowed & (margin[rows[:, None], cols] > _CLEAN)
        if rattles:  # and the steepest flat ones within the limits
            flat = allowed & ~fly_it
            fly_it |= flat & (np.cumsum(flat, axis=1) <= RATTLES)
        # fly each hoop's next candidate in margin order until one goes in (usually the first does)
        while fly_it.any():
            i = np.flatnonzero(fly_it.any(1))
            j = np.argmax(fly_it[i], axis=1)
            fly_it[i, j] = False
            e = at[i, j]
            made = fly_outcomes(np.broadcast_to(release, (len(i), 3)), v0[i, e], [hoops[rows[k]] for k in i])[0]
            for k, jj, ee in zip(i[made], j[made], e[made]):
                h = rows[k]
                c = int(np.argmin(np.where(within[k, ee], score(ratio[k, ee]), np.inf)))
                found[h], f_best[h], c_best[h] = True, cols[k, jj], c
                v_best[h], qdot_best[h], ratio_best[h] = v0[k, ee], qdot[k, ee, c], ratio[k, ee, c]
                fly_it[k] = False
    return _Found(found, f_best, c_best, v_best, qdot_best, ratio_best, margin, evaluation)


def _around(fine, coarse, close):
    """The flight times of ``fine`` (H, G) between the neighbours of the ``close`` (H, F) flight times of ``coarse``
    (H, F), per hoop, as (H, K) (a row with fewer repeats its first): where the first pass came near the limits."""
    order = np.argsort(coarse, axis=1)
    ranked = np.take_along_axis(coarse, order, axis=1)
    near = np.take_along_axis(close, order, axis=1)
    low = np.concatenate([ranked[:, :1], ranked[:, :-1]], axis=1)  # each time's neighbours on the first pass
    high = np.concatenate([ranked[:, 1:], ranked[:, -1:]], axis=1)
    keep = np.any(near[:, None, :] & (fine[..., None] >= low[:, None, :]) & (fine[..., None] <= high[:, None, :]),
                  axis=-1)
    keep[~keep.any(1)] = True  # (no close time between the fine ones: every fine time)
    K = int(keep.sum(1).max())
    columns = np.argsort(~keep, axis=1, kind="stable")[:, :K]  # the kept ones first, in their order
    columns = np.where(np.arange(K) < keep.sum(1, keepdims=True), columns, columns[:, :1])
    return np.take_along_axis(fine, columns, axis=1)


def _clean_choice(found, f, margin):
    """Found throws whose ideal ball passes ``make_margin``'s clean test (H,)."""
    return found & (margin[np.arange(len(found)), f] > _CLEAN)


def choose(arm, release, hoops, opts):
    """Choose the release state for every Hoop of ``hoops`` (a list of H) from one release point; ``Choice``.

    Strategies ranked by "peak_speed" keep the candidate within the limits with the lowest peak joint-speed
    ratio (with ``secondary="home"`` and the null space: the one nearest home). "make_margin" (the "planned"
    strategy) lets the flight decide: its flight times are tried in order of their make margin
    (``make_margin``), and the first with a candidate within the limits whose ideal ball goes in
    (``flight.fly_outcomes``, exact) is kept, with that candidate's lowest peak ratio (or nearest home); hoops
    without one are searched again on ``FINE_SAMPLES`` flight times, and only then declared infeasible, with the
    reason that binds.
    """
    centres = np.array([h.center for h in hoops]).reshape(-1, 3)
    entry_bound = np.array([h.clean_entry_angle for h in hoops])
    H = len(hoops)
    status = np.full(H, "ok", dtype=object)
    reason = np.full(H, "", dtype=object)
    throw_times = np.tile(np.array(opts.steps[2:4]) / opts.rate, (H, 1))  # whole samples
    blank = dict(flight_time=np.full(H, np.nan), v0=np.zeros((H, 3)), q_rel=np.tile(arm.home, (H, 1)),
                 qdot_rel=np.zeros((H, 4)), peak_speed_ratio=np.zeros((H, 4)), entry_angle=np.full(H, np.nan),
                 speed_range=np.full((H, 2), np.nan), angle_range=np.full((H, 2), np.nan), ideal_made=np.zeros(H, bool),
                 time_factor=np.zeros(H), throw_times=throw_times)

    def nothing(why, q_pile=None):
        status[:] = "unreachable"
        reason[:] = why
        return Choice(status, reason, q_pile=arm.home.copy() if q_pile is None else q_pile, **blank)

    if not arm.reachable(release):
        return nothing(_unreachable_reason(arm, "release", release))
    strategy = opts.plan
    q_pile, R = _prepared(_arm_key(arm), tuple(opts.pile.tolist()), tuple(release.tolist()), strategy.release,
                          strategy.criterion, opts.secondary, _settings())
    if q_pile is None:
        return nothing(_unreachable_reason(arm, "the pile", opts.pile))
    if R is None:
        return nothing(f"release {_fmt(release)} is a singular configuration of the arm (the tip cannot move in "
                       f"every direction there): move it a little", q_pile)
    Q = R.Q
    if opts.secondary == "home" and strategy.null_space == "optimal":
        nearness = home_distance(arm, Q)

        def score(ratio):
            return np.broadcast_to(nearness, ratio.shape[:-1])
    else:
        def score(ratio):
            return ratio.max(-1)

    T, clean = strategy.flight_times(release, centres, entry_bound, opts)  # (H, F)
    rows = np.arange(H)
    factor = np.zeros(H)
    flies = airborne(release, hoops)
    if strategy.criterion == "make_margin":
        found, f, c, v0, qdot, ratio, margin, _ = _search(arm, opts, q_pile, R, release, hoops, centres, flies, T, H, score)
        ideal_made = _clean_choice(found, f, margin)
        t = T[rows, f]
        lost = np.flatnonzero(~found)
        if len(lost):
            # Hoops the first pass found no throw for: how near the limits do they come on its flight times?
            evaluated = _evaluate(arm, opts, q_pile, R, release, centres[lost], T[lost])
            ratio_l, past_l = evaluated[2], evaluated[3]
            posed = _sum_over_joints(past_l) <= NEAR_POSITION
            if strategy.quickens:  # a quicker throw brings a pose back inside (``predict``): for a clean ball, try
                posed |= (margin[lost] > _CLEAN)[..., None]
            close = (_max_over_joints(ratio_l) <= NEAR_LIMITS) & posed
            is_near = close.any(axis=(1, 2))
            near, far = lost[is_near], lost[~is_near]
            if len(near):
                fine, _ = strategy.flight_times(release, centres[near], entry_bound[near], opts, samples=FINE_SAMPLES)
                fine = _around(fine, T[near], close[is_near].any(-1))
                again = _search(arm, opts, q_pile, R, release, [hoops[i] for i in near], centres[near], flies[near],
                                fine, len(near), score, rattles=True)
                for k, h in enumerate(near):
                    if again.found[k]:
                        found[h], t[h], c[h] = True, fine[k, again.f[k]], again.c[k]
                        v0[h], qdot[h], ratio[h] = again.v0[k], again.qdot[k], again.ratio[k]
                unfound = ~again.found
                if unfound.any():  # explained over both passes' flight times
                    both = None if again.evaluation is None else [
                        np.concatenate([first[is_near][unfound], second[unfound]], axis=1)
                        for first, second in zip(evaluated, again.evaluation)]
                    _explain(arm, opts, q_pile, R, release, centres, entry_bound, flies, near[unfound],
                             np.concatenate([T[near[unfound]], fine[unfound]], axis=1),
                             np.concatenate([margin[near[unfound]], again.margin[unfound]], axis=1), status, reason, t,
                             c, v0, qdot, ratio, factor, both)
            if len(far):
                _explain(arm, opts, q_pile, R, release, centres, entry_bound, flies, far, T[far], margin[far], status,
                         reason, t, c, v0, qdot, ratio, factor, [part[~is_near] for part in evaluated])
        Qc = Q[c]
    else:
        v0_all, qdot_all, ratio_all, past_all = _evaluate(arm, opts, q_pile, R, release, centres, T)
        peak = _max_over_joints(ratio_all)
        within = (peak <= 1.0) & (_max_over_joints(past_all) == 0)
        # Feasible candidates by the criterion; if none, the one nearest the limits (position first, then speed).
        miss = np.where(within, score(ratio_all), np.inf)
        fallback = np.maximum(peak, 1.0) + 1e3 * _sum_over_joints(past_all)
        flat_best = np.where(np.isfinite(miss.reshape(H, -1).min(1)), np.argmin(miss.reshape(H, -1), 1),
                             np.argmin(fallback.reshape(H, -1), 1))
        f, c = np.unravel_index(flat_best, peak.shape[1:])
        ratio, past = ratio_all[rows, f, c], past_all[rows, f, c]
        ok = within[rows, f, c]
        status[~ok] = "limits"
        for h in np.flatnonzero(~ok):
            reason[h] = _limit_reason(ratio[h], past[h])
        for h in np.flatnonzero(~clean):
            reason[h] = (f"no clean entry possible within the longest flight ({LONGEST_FLIGHT:g} s)") + (
                "; " + reason[h] if reason[h] else "")
        t, v0, qdot, Qc = T[rows, f], v0_all[rows, f], qdot_all[rows, f, c], Q[c]
    entry = np.asarray(ballistics.entry_angle(np.broadcast_to(release, (H, 3)), centres, t), float).reshape(H)
    ring = np.array([h.ring_radius for h in hoops])
    contact = np.array([h.contact_distance for h in hoops])
    _, speed_range, angle_range = make_margin(release, centres, v0, ring, contact)
    return Choice(status, reason, t, v0, q_pile, Qc, qdot, ratio, entry, speed_range, angle_range,
                  ideal_made if strategy.criterion == "make_margin" else np.zeros(H, bool), factor, throw_times)


def _explain(arm, opts, q_pile, R, release, centres, entry_bound, flies, left, T, margin, status, reason, t, c, v0,
             qdot, ratio, factor, evaluated=None):
    """For hoops ``left`` with no throw that both stays within the limits and goes in (searched over flight times
    T (L, F) with their margins): choose the throw to execute anyway and say what binds, in place. For those with
    a candidate within the speed limits that passes a position limit, ``factor`` gets ``Choice.time_factor``.
    ``flies`` (H,) is ``airborne``; ``evaluated`` ``_evaluate``'s result for these hoops and flight times, when the
    caller has it."""
    if evaluated is None:
        evaluated = _evaluate(arm, opts, q_pile, R, release, centres[left], T)
    v_all, qdot_all, ratio_all, past_all = evaluated
    peak = _max_over_joints(ratio_all)
    posed = _max_over_joints(past_all) > 0
    within = (peak <= 1.0) & ~posed  # (L, F, C)
    clean = margin > _CLEAN  # (L, F) flight times whose ideal ball clears the rim
    leaves = flies[left]  # else no ball leaves, however quick the throw: ``predict`` says why
    helps = (peak <= 1.0) & posed & clean[..., None] & leaves[:, None, None]
    some = np.flatnonzero(helps.any(axis=(1, 2)))
    if len(some):
        factor[left[some]] = np.max(np.where(helps[some], time_factor(arm, opts, R.Q, qdot_all[some]), 0.0),
                                    axis=(1, 2))
    # a quicker throw would bring a pose inside if its time factor allows one sample each (``predict`` quickens)
    one_sample = 1.0 / min(opts.steps[2], opts.steps[3]) if opts.plan.quickens else np.inf
    entry = np.asarray(ballistics.entry_angle(np.broadcast_to(release, (T.size, 3)),
                                              np.repeat(centres[left], T.shape[1], axis=0), T.ravel())).reshape(T.shape)
    nearest = np.maximum(peak, 1.0) + 1e3 * _sum_over_joints(past_all)
    L, F, C = nearest.shape
    # the throw nearest the limits: among the clean flight times if there are any (clamped a little, it may still go
    # in), else among all; with no ball leaving, among all
    pool = np.where(clean.any(-1, keepdims=True) & leaves[:, None], clean, True)
    f_near, c_near = np.unravel_index(np.argmin(np.where(pool[..., None], nearest, np.inf).reshape(L, -1), axis=1),
                                      (F, C))
    allowed = within.any(-1)  # (L, F)
    # the limits allow throws, none goes in: the steepest-entering one (the widest margin)
    f_open = np.argmax(np.where(allowed, margin, -np.inf), axis=1)
    c_open = np.argmin(np.where(within[np.arange(L), f_open], peak[np.arange(L), f_open], np.inf), axis=1)

    # whether a quicker flick would bring the nearest throw's poses inside, for every hoop at once
    quick_fix = time_factor(arm, opts, R.Q[c_near], qdot_all[np.arange(L), f_near, c_near]) >= one_sample

    def binds(k, f, ci):  # what binds on the nearest throw (f, ci) of hoop k
        return _limit_reason(ratio_all[k, f, ci], past_all[k, f, ci], quick_fix[k])

    for k, h in enumerate(left):
        f, ci = f_near[k], c_near[k]
        if not leaves[k]:
            if not within[k, f, ci]:
                status[h], reason[h] = "limits", binds(k, f, ci)
        elif allowed[k].any():
            status[h] = "rim"
            if np.all(entry[k][allowed[k]] < entry_bound[h]):
                reason[h] = (f"no clean entry possible within the limits: every throw they allow comes in flatter "
                             f"than the rim's {np.degrees(entry_bound[h]):.1f} deg (at most "
                             f"{np.degrees(entry[k][allowed[k]].max()):.1f} deg) and none of them goes in")
            else:
                reason[h] = ("the rim is in the way at every flight time the limits allow (the ball meets the rim "
                             "or the backboard, or comes up through the ring)")
            if clean[k].any():
                status[h] = "limits"
                reason[h] += "; a clean throw " + binds(k, f, ci)
            else:
                f, ci = f_open[k], c_open[k]
                reason[h] += ": move the hoop or the release point"
        else:
            status[h] = "limits"
            reason[h] = binds(k, f, ci)
            if not clean[k].any():
                reason[h] = (f"the rim is in the way at every flight time from {T[k].min():.2f} to "
                             f"{T[k].max():.2f} s; and every throw " + reason[h])
        t[h], c[h] = T[k, f], ci
        v0[h], qdot[h], ratio[h] = v_all[k, f], qdot_all[k, f, ci], ratio_all[k, f, ci]


# -- predicting the outcome: the motion through the tracker, the ball through the flight ------------------------


def segments(arm, opts, choice):
    """The chain of tracker segments for every shot of a ``Choice``: (steps, q_target (H, 4), qdot_target).

    A shot that cannot be thrown (release or pile unreachable, singular release) stays home.
    """
    H = len(choice.status)
    n1, n_cock, nw, nf, nh = opts.steps
    thrown = (choice.status != "unreachable")[:, None]
    q_pile = np.where(thrown, choice.q_pile, arm.home)
    q_rel = np.where(thrown, choice.q_rel, arm.home)
    qdot_rel = np.where(thrown, choice.qdot_rel, 0.0)
    q_cocked, q_follow = (np.clip(q, arm.q_min, arm.q_max) for q in poses(arm, opts, q_rel, qdot_rel))
    zero = np.zeros((H, 4))
    home = np.tile(arm.home, (H, 1))
    return [(n1, q_pile, zero), (n_cock, q_cocked, zero), (nw, q_rel, qdot_rel), (nf, q_follow, zero),
            (nh, home, zero)]


#: Index of the segment that ends at the pile, and of the one that ends at the release.
PICKUP_SEGMENT, RELEASE_SEGMENT = 0, 2


@dataclass(frozen=True)
class Prediction:
    """What the planner predicts for H shots: its ``choice``, the ``tracked`` motion, the ball's state at the
    release sample (``position``, ``velocity`` = J qdot, (H, 3)), ``picked_up`` and ``flies`` (a ball leaves the
    tip above the floor) (H,), and the ``outcome``, ``feasible``, ``reason`` (H,). ``flight`` is the single
    shot's ``Flight`` when predicted with ``record=True`` (None if no ball flies)."""

    choice: Choice
    tracked: object
    position: np.ndarray
    velocity: np.ndarray
    picked_up: np.ndarray
    flies: np.ndarray
    outcome: np.ndarray
    feasible: np.ndarray
    reason: np.ndarray
    flight: object = None


def _outcome_reasons(choice, tracked, picked_up, flies, made, opts):
    """Final (outcome (H,), feasible (H,), reason (H,)) once the flights are known."""
    thrown = choice.status != "unreachable"
    outcome = np.where(~thrown, "unreachable", np.where(made & flies, "made", "missed")).astype(object)
    clamped = tracked.saturated_in_segment.any(axis=(1, 2))
    feasible = thrown & (choice.status == "ok") & ~clamped & (outcome == "made")
    reason = choice.reason.copy()
    for h in np.flatnonzero(thrown & ~feasible & (reason == "")):
        if opts.tracking == "clamped" and clamped[h]:
            seg, joint = np.argwhere(tracked.saturated_in_segment[h])[0]
            phase = 1 if seg == 0 else 2 if seg <= RELEASE_SEGMENT else 3
            reason[h] = f"the tracker had to clamp joint {JOINT_NAMES[joint]} in phase {phase}"
        elif not picked_up[h]:
            reason[h] = "the arm did not reach the pile in time: move the pile or raise the limits"
        elif not flies[h]:
            reason[h] = (f"the ball's bottom would be below the floor at the release instant (its centre, at the "
                         f"tip, must be at least a ball radius, {court.BALL_RADIUS:g} m, above it): raise the "
                         f"release point")
        else:
            reason[h] = ("the motion is within the limits but the ball does not go in (it meets the rim or the "
                         "backboard): try another hoop position")
    return outcome, feasible, reason


def predict(arm, release, hoops, opts, *, record=False):
    """Plan the shots from ``release`` (3,) into every Hoop of ``hoops`` (a list) and predict their outcome by
    executing them (tracker, then flight); returns ``Prediction``. With ``record=True`` (one hoop) the tracker
    keeps every sample and the flight is ``flight.fly``'s full record.

    For a strategy that ``quickens`` (``Strategy.quickens``), a shot that is not feasible because its windup or
    follow-through pose would pass a position limit is planned again with the throw and follow-through times
    halved, again and again while they span a sample at the rate (at 100 Hz from 0.25 s: 12, 6, 3, 2 and 1
    samples, 0.12 to 0.01 s), each time only once the halving is quick enough to bring a pose inside
    (``Choice.time_factor``). The first feasible plan is kept; ``Choice.throw_times`` says which times each shot
    uses. A shot planned again keeps the first try's ``tracked.t`` and ``segment_ends``, shared by the batch:
    only a single shot's record reads them, and a single shot's prediction is replaced whole.
    """
    prediction = _execute(arm, release, hoops, opts, record)
    if not opts.plan.quickens:
        return prediction
    # The windup and follow-through poses lie |qdot_rel| T / 2 either side of the release, so a quicker flick keeps
    # a release near a limit inside them (the model has no acceleration limit).
    wanted = np.where(prediction.feasible, 0.0, prediction.choice.time_factor)  # factors on the options' times
    tried = np.flatnonzero(wanted > 0)
    sample, given = 1.0 / opts.rate, np.array(opts.steps[2:4]) / opts.rate
    times = given
    while np.any(wanted > 0) and np.any(times > sample * 1.5):  # halve each, down to one sample
        quick = opts.with_throw_times(*np.maximum(np.round(times / 2 / sample), 1.0) * sample)
        times = np.array(quick.steps[2:4]) / opts.rate
        scale = float(np.min(times / given))  # the one that shrinks most: its pose moves in by this factor
        retry = np.flatnonzero(wanted >= scale)
        if not len(retry):
            continue
        again = _execute(arm, release, [hoops[i] for i in retry], quick, record)
        if len(hoops) == 1 and again.feasible[0]:
            return again
        prediction = _take_rows(prediction, retry, again, again.feasible)
        wanted[retry] = np.where(again.feasible, 0.0, again.choice.time_factor * scale)
    left = tried[~prediction.feasible[tried]]
    if len(left):
        reason = prediction.reason.copy()
        for h in left:
            reason[h] += (f"; quicker throws and follow-throughs, down to one sample ({1.0 / opts.rate:.3g} s), "
                          f"do not help")
        prediction = replace(prediction, reason=reason)
    return prediction


def _take_rows(base, rows, other, take):
    """``base`` (a ``Prediction``) with the shots ``rows[take]`` replaced by ``other``'s (planned for ``rows``)."""
    def merged(a, b, shared):
        changes = {}
        for f in fields(a):
            value = getattr(a, f.name)
            if f.name in shared or not isinstance(value, np.ndarray):
                continue
            value = value.copy()
            value[rows[take]] = getattr(b, f.name)[take]
            changes[f.name] = value
        return replace(a, **changes)

    return replace(merged(base, other, ()), choice=merged(base.choice, other.choice, ("q_pile",)),
                   tracked=merged(base.tracked, other.tracked, ("t", "segment_ends")))


def _execute(arm, release, hoops, opts, record):
    """``predict`` with the options as given: choose, track, fly."""
    choice = choose(arm, release, hoops, opts)
    tracked = track(arm, arm.home, segments(arm, opts, choice), rate=opts.rate, tracking=opts.tracking,
                    order=opts.order, record=record, stop_after=None if record else RELEASE_SEGMENT)
    q_pick = tracked.q_end[:, PICKUP_SEGMENT]
    q_rel, qdot_rel = tracked.q_end[:, RELEASE_SEGMENT], tracked.qdot_end[:, RELEASE_SEGMENT]
    picked_up = np.linalg.norm(arm.fk(q_pick) - opts.pile, axis=-1) <= PICKUP_TOLERANCE
    position = arm.fk(q_rel)
    velocity = np.einsum("nij,nj->ni", arm.jacobian(q_rel), qdot_rel)
    # A tip dragged below the floor by a clamped joint cannot release a ball: it stays on the floor (missed).
    flies = picked_up & airborne(position, hoops) & (choice.status != "unreachable")
    too_fast = flies & (np.linalg.norm(velocity, axis=-1) > SPEED_RANGE[1])  # beyond what a flight simulates
    thrown = flies & ~too_fast
    made = np.zeros(len(hoops), dtype=bool)
    flight = None
    if record and thrown[0]:
        t_release = tracked.t[tracked.segment_ends[RELEASE_SEGMENT]]
        flight = fly(position[0], velocity[0], hoops[0], t0=t_release, rate=opts.rate)
        made[0] = flight.made
    else:
        # a release the search already flew (executed exactly: no clamp, the same state to rounding) went in
        same = (choice.ideal_made & ~tracked.saturated_in_segment.any(axis=(1, 2))
                & (np.abs(velocity - choice.v0).max(-1) < 1e-9) & (np.abs(position - release).max(-1) < 1e-9))
        made[same & thrown] = True
        ask = thrown & ~same
        if ask.any():
            made[ask] = fly_outcomes(position[ask], velocity[ask], [h for h, a in zip(hoops, ask) if a])[0]
    outcome, feasible, reason = _outcome_reasons(choice, tracked, picked_up, flies, made, opts)
    for h in np.flatnonzero(too_fast):  # missed: the flight is not simulated
        reason[h] = (f"the ball would leave at {np.linalg.norm(velocity[h]):.4g} m/s, faster than the "
                     f"{SPEED_RANGE[1]:g} m/s a flight is simulated at: lengthen the flight time or move the hoop "
                     f"closer") + ("; " + choice.reason[h] if choice.reason[h] else "")
    return Prediction(choice, tracked, position, velocity, picked_up, thrown, outcome, feasible, reason, flight)


def rim_clearance(release, v0, hoop, t_flight):
    """The least distance (m) between the ball's surface and the rim's rod along the parabola from ``release``
    with ``v0`` (3,), over the flight time ``t_flight`` s and the quarter second after (the back of the rim):
    negative where the ideal ball would touch it. Sampled every 5 ms, then every 0.05 ms around the closest."""
    def gap(times):
        path = release + v0 * times[:, None]
        path[:, 2] -= 0.5 * court.G * times**2
        above = path[:, 2] >= hoop.floor_z + court.BALL_RADIUS
        return np.where(above, hoop.rim_distance(path)[0] - hoop.contact_distance, np.inf)

    coarse = np.arange(0.0, t_flight + 0.25, 5e-3)
    k = int(np.argmin(gap(coarse)))
    fine = np.linspace(max(coarse[k] - 5e-3, 0.0), coarse[k] + 5e-3, 201)
    return float(np.min(gap(fine)))


def _pair(values, scale=1.0):
    return None if np.any(np.isnan(values)) else (float(values[0] * scale), float(values[1] * scale))


def shot_plan(arm, release, hoop, opts, prediction, i=0):
    """The ``ShotPlan`` of shot ``i`` of a ``Prediction``, aimed at ``hoop`` (a Hoop)."""
    choice = prediction.choice
    thrown = choice.status[i] != "unreachable"
    t = float(choice.flight_time[i]) if thrown else None
    return ShotPlan(
        feasible=bool(prediction.feasible[i]), reason=str(prediction.reason[i]),
        expected_outcome=str(prediction.outcome[i]), strategy=opts.strategy, release=release.copy(),
        hoop=hoop.center.copy(), pile=opts.pile.copy(), flight_time=t,
        v0=choice.v0[i].copy(), q_pile=choice.q_pile.copy(), q_rel=choice.q_rel[i].copy(),
        qdot_rel=choice.qdot_rel[i].copy(), peak_speed_ratio=choice.peak_speed_ratio[i].copy(),
        entry_angle=float(choice.entry_angle[i]) if thrown else None, lock_prismatic=arm.lock_prismatic,
        speed_scale_range=_pair(choice.speed_range[i]),
        launch_angle_error_range=_pair(choice.angle_range[i], 180.0 / np.pi),
        rim_clearance=rim_clearance(release, choice.v0[i], hoop, t) if thrown else None,
        throw_time=float(choice.throw_times[i, 0]), follow_through=float(choice.throw_times[i, 1]),
        quickened=bool(np.any(choice.throw_times[i] < np.array(opts.steps[2:4]) / opts.rate)),
    )


def margin_sentence(plan):
    """The make margin of a ``ShotPlan`` in words, as the command line and the shot lab print it.

    >>> from basketbro_edu import Arm
    >>> margin_sentence(plan_shot(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP))
    'make margin: release speed x0.989 to x1.011, launch angle -1.05 to +1.03 deg, rim clearance 0.075 m'
    """
    if plan.rim_clearance is None:
        return "make margin: none (nothing is thrown)"
    clearance = f"rim clearance {plan.rim_clearance:.3f} m"
    if plan.speed_scale_range is None:
        return f"make margin: none (the ideal ball does not clear the rim's rod), {clearance}"
    (k_lo, k_hi), (a_lo, a_hi) = plan.speed_scale_range, plan.launch_angle_error_range
    return (f"make margin: release speed x{k_lo:.3f} to x{k_hi:.3f}, launch angle {a_lo:+.2f} to {a_hi:+.2f} deg, "
            f"{clearance}")


def throw_sentence(plan):
    """The quickened throw of a ``ShotPlan`` in words, or "" when it uses the options' times (``ShotPlan.quickened``):
    the "planned" strategy quickens the throw and follow-through for a release near a position limit.

    >>> from basketbro_edu import Arm
    >>> plan = plan_shot(Arm(lock_prismatic=True, qdot_max=[1000.0] * 4), [-0.29, -0.19, -0.43], [5.7, -0.02, -0.38])
    >>> throw_sentence(plan).split(" so that ")[0]
    'throw and follow-through quickened to 0.12 s and 0.12 s'
    >>> throw_sentence(plan_shot(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP, throw_time=0.5))
    ''
    """
    if not plan.quickened:
        return ""
    return (f"throw and follow-through quickened to {plan.throw_time:.3g} s and {plan.follow_through:.3g} s so that "
            f"the windup and follow-through stay inside the position limits")


def one_hoop(release, hoop):
    """The single Hoop a shot from ``release`` aims at (``hoop.shot_hoops``); ValueError naming ``hoop`` for
    several, none, or one the shot cannot be aimed at (``hoop.aim_problems``)."""
    hoops = shot_hoops(hoop, release, "hoop")
    if len(hoops) != 1:
        raise ValueError(f"hoop must be one (3,) rim centre in metres or a Hoop (use shot.make_map for several "
                         f"hoops), got {len(hoops)} hoops")
    problem = aim_problems(release, hoops)[0]
    if problem:
        raise ValueError(f"hoop must be a rim the ball can go through from release: {problem}")
    return hoops[0]


def plan_shot(arm, release, hoop, **options):
    """Plan a throw from ``release`` (3,) m into ``hoop`` ((3,) centre in m, or a ``Hoop``); returns ``ShotPlan``.

    A centre becomes the default ``Hoop`` with its backboard facing the release point (``hoop.facing_toward``:
    the board stands behind the rim as the shooter sees it, whatever the direction); a ``Hoop`` is used as given.

    ``options`` are the keyword arguments of ``ShotOptions``: ``pile``, ``strategy`` (a name in
    ``strategies.STRATEGIES``, default "planned"), ``flight_time``, ``tracking``, ``durations``, ``rate``,
    ``spline``, ``secondary``, ``throw_time``, ``follow_through``. An unreachable release or pile is not an
    error: the plan says so. A hoop at the release point, a rim not more than a ball radius above the floor, or
    several hoops are: ValueError naming ``hoop``.

    >>> from basketbro_edu import Arm
    >>> plan = plan_shot(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
    >>> plan.feasible, plan.expected_outcome
    (True, 'made')
    >>> plan_shot(Arm(lock_prismatic=True), [0.0, 0.0, 2.31], court.DEFAULT_HOOP).reason
    'release (0.00, 0.00, 2.31) is outside the workspace of the locked arm (|p| = 2.31 m > 2 m): move it closer'
    """
    opts = shot_options(options)
    release = as_position(release, "release")
    arm = as_arm(arm)
    target = one_hoop(release, hoop)
    return shot_plan(arm, release, target, opts, predict(arm, release, [target], opts))
