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

Release strategies (the flight time t fixes v0 by ``ballistics.release_velocity``):

- "fixed": the report's naive choice, a fixed flight time (1 s by default);
- "min_speed": the least release speed, t* = sqrt(2 L / g);
- "clean_entry": the least speed whose entry angle clears ``ballistics.CLEAN_ENTRY_ANGLE``;
  these three release in the configuration Newton-Raphson finds from home (the report's) with the
  minimum-norm joint velocity ``qdot_rel = J^+ v0``;
- "planned" (default): searches flight times across the clean-entry interval, every closed-form IK branch
  (``ik.solutions``) at extensions across the prismatic interval, and the null-space component of qdot_rel,
  and checks the **whole** motion (not only the release instant) against the position and velocity limits.

For the free arm ``qdot_rel = J^+ v0 + s n`` (n the unit null vector): ``null_space_speed`` chooses s to
minimise max_i |qdot_i| / qdot_max_i exactly, then s is clipped into the interval (linear constraints) that
keeps the cocked and follow-through poses inside the position limits. Among the plans that pass, the planner keeps the one with the
lowest peak joint-speed ratio over the whole motion (with ``secondary="home"``: the release configuration
closest to home, in fractions of each joint's range).

``secondary="home"`` (the report's section 6: a pull toward home) means, for the free arm, the null-space
pull ``ik.toward_home`` in the Newton-Raphson release and ``HOME_GAIN`` along n in qdot_rel ("fixed",
"min_speed", "clean_entry"), or the feasible release nearest home ("planned"). The locked arm has no null
space, so for it the pull can only choose among the closed-form branches: every strategy then releases in
the branch nearest home (for "planned": the feasible one nearest home).

Hoops the shot cannot be aimed at are not plans: a hoop at the release point, or a rim that is not more
than a ball radius above the floor (a ball could not pass through it). ``hoop_problem`` names them;
``plan_shot`` and ``simulate_shot`` raise ValueError for such a hoop, ``shot.make_map`` marks it
"unreachable" with that sentence as the reason and computes the rest.

Whatever the strategy, ``plan_shot`` then executes the chosen motion with the same deterministic tracker and
flight as ``shot.simulate_shot``, so ``expected_outcome`` is by construction the simulated outcome, and
``feasible`` means: the planned motion is within every limit, the tracker never clamped, and the ball went in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import ballistics, court, ik
from ._checks import as_batch, as_choice, as_scalar, as_vector
from .arm import JOINT_NAMES
from .results import ShotPlan
from .tracking import TRACKING_MODES, track

STRATEGIES = ("planned", "fixed", "min_speed", "clean_entry")
SPLINES = ("cubic", "quintic")
#: Default flight time of the "fixed" strategy, s (the report's naive choice).
FIXED_FLIGHT_TIME = 1.0
#: Default throw (acceleration) time at the end of phase 2 and follow-through (deceleration) time at the start
#: of phase 3, s: about a human throw's.
THROW_TIME = 0.25
FOLLOW_THROUGH = 0.25
#: How many flight times across the clean-entry interval and extensions across the prismatic interval the
#: "planned" strategy tries (plus the least-speed clean flight time itself).
FLIGHT_TIME_SAMPLES = 4
D_SAMPLES = 5
#: A release configuration whose smallest singular value of J is below this (m/rad) counts as singular.
SINGULAR_SIGMA = 1e-6
#: The tip must come within this distance of the pile (m) to pick the ball up.
PICKUP_TOLERANCE = 1e-3
#: Null-space gain of ``secondary="home"`` for the fixed strategies, 1/s: qdot_rel += gain (n . (home - q)) n.
HOME_GAIN = 1.0
#: The "planned" strategy keeps its entry at least this much steeper than the hoop's clean-entry bound, rad
#: (the bound is for a straight path; the parabola's curvature and the rim rod need a little more).
PLANNED_ENTRY_MARGIN = float(np.radians(4.0))
_POSITION_TOL = 1e-9


@dataclass(frozen=True)
class Options:
    """Validated options shared by ``plan_shot``, ``simulate_shot`` and ``make_map``."""

    pile: np.ndarray
    strategy: str
    flight_time: float
    tracking: str
    durations: tuple
    rate: float
    spline: str
    secondary: object
    throw_time: float
    follow_through: float
    steps: tuple  # samples of: home -> pile, pile -> cocked, throw, follow-through, -> home

    @property
    def order(self):
        return 3 if self.spline == "cubic" else 5


def options(*, pile=None, strategy="planned", flight_time=None, tracking="clamped", durations=court.DEFAULT_DURATIONS,
            rate=court.DEFAULT_RATE, spline="cubic", secondary=None, throw_time=THROW_TIME,
            follow_through=FOLLOW_THROUGH):
    """Check every shot option and return ``Options`` (ValueError naming the argument otherwise)."""
    pile = court.DEFAULT_PILE.copy() if pile is None else as_vector(pile, "pile")
    strategy = as_choice(strategy, "strategy", STRATEGIES)
    if flight_time is None:
        flight_time = FIXED_FLIGHT_TIME
    elif strategy != "fixed":
        raise ValueError(f"flight_time is only used by strategy='fixed', got flight_time={flight_time!r} "
                         f"with strategy={strategy!r}")
    flight_time = as_scalar(flight_time, "flight_time", "flight time in seconds", positive=True)
    tracking = as_choice(tracking, "tracking", TRACKING_MODES)
    spline = as_choice(spline, "spline", SPLINES)
    if secondary is not None and secondary != "home":
        raise ValueError(f"secondary must be None or 'home', got {secondary!r}")
    rate = as_scalar(rate, "rate", "sample rate in Hz", positive=True)
    if isinstance(durations, (str, bytes)) or np.shape(durations) != (3,):
        raise ValueError(f"durations must be three positive phase durations in seconds, got {durations!r}")
    durations = tuple(as_scalar(d, "durations", "phase duration in seconds", positive=True) for d in durations)
    throw_time = as_scalar(throw_time, "throw_time", "throw time in seconds", positive=True)
    follow_through = as_scalar(follow_through, "follow_through", "follow-through time in seconds", positive=True)
    n1, n2, n3 = (int(round(d * rate)) for d in durations)
    nw, nf = int(round(throw_time * rate)), int(round(follow_through * rate))
    if min(n1, nw, nf) < 1 or n2 - nw < 1 or n3 - nf < 1:
        raise ValueError(f"durations {durations} s, throw_time {throw_time} s and follow_through {follow_through} s "
                         f"must each span at least one sample at {rate} Hz, the throw shorter than the second "
                         f"phase and the follow-through shorter than the third")
    return Options(pile, strategy, flight_time, tracking, durations, rate, spline, secondary, throw_time,
                   follow_through, (n1, n2 - nw, nw, nf, n3 - nf))


def hoop_problem(release, centres, floor_z=court.FLOOR_Z):
    """Why each hoop (N, 3) cannot be aimed at from ``release`` (3,): (N,) sentences, "" for a fine hoop.

    A hoop at the release point has no flight; a rim not more than ``BALL_RADIUS`` above the floor
    (``floor_z``, m, scalar or (N,)) cannot let the ball through: the floor stops it first.

    >>> hoop_problem(court.DEFAULT_RELEASE, [court.DEFAULT_HOOP, court.DEFAULT_RELEASE, [4.5, 0.0, -1.45]]).tolist()
    ['', 'the hoop is at the release point (0.80, 0.00, 1.20): move it away', 'the rim (4.50, 0.00, -1.45) is not above the floor: it must be more than a ball radius above it (z > -1.38 m)']
    """
    centres = np.asarray(centres, float).reshape(-1, 3)
    lowest = np.broadcast_to(np.asarray(floor_z, float), (len(centres),)) + court.BALL_RADIUS
    problem = np.full(len(centres), "", dtype=object)
    for h in np.flatnonzero(centres[:, 2] <= lowest):
        problem[h] = (f"the rim {_fmt(centres[h])} is not above the floor: it must be more than a ball radius "
                      f"above it (z > {lowest[h]:.2f} m)")
    for h in np.flatnonzero(np.all(centres == release, axis=1)):
        problem[h] = f"the hoop is at the release point {_fmt(centres[h])}: move it away"
    return problem


def hoop_centres(hoops, name="hoop"):
    """(N, 3) centres and the list of hoop objects (or None) from a (3,) / (N, 3) centre, a Hoop or Hoops."""
    if hasattr(hoops, "center"):
        return as_vector(hoops.center, name)[None], [hoops]
    if isinstance(hoops, (list, tuple)) and hoops and all(hasattr(h, "center") for h in hoops):
        return np.array([as_vector(h.center, name) for h in hoops]), list(hoops)
    centres, _ = as_batch(hoops, name, 3, "hoop centre in metres (or a Hoop)")
    return centres, None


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


def _rest_to_rest_peak(delta, T, order):
    """Peak speed of a rest-to-rest segment: 1.5 |delta| / T (cubic), 15/8 |delta| / T (quintic)."""
    return (1.5 if order == 3 else 1.875) * np.abs(delta) / T


def poses(arm, opts, q_rel, qdot_rel):
    """The cocked and follow-through poses ``q_rel -/+ qdot_rel T / 2`` (..., 4)."""
    _, _, nw, nf, _ = opts.steps
    dt = 1.0 / opts.rate
    return q_rel - qdot_rel * (nw * dt / 2), q_rel + qdot_rel * (nf * dt / 2)


def motion_check(arm, opts, q_pile, q_rel, qdot_rel):
    """Peak speed ratios (..., 4) and position-limit excesses (..., 4) (m or rad past a limit, 0 if none) of
    the whole planned motion, exactly (module docstring), for releases q_rel, qdot_rel of shape (..., 4)."""
    dt = 1.0 / opts.rate
    n1, n_cock, _, _, nh = opts.steps
    q_cocked, q_follow = poses(arm, opts, q_rel, qdot_rel)
    peak = np.abs(qdot_rel)
    for delta, count in ((q_pile - arm.home, n1), (q_cocked - q_pile, n_cock), (arm.home - q_follow, nh)):
        peak = np.maximum(peak, _rest_to_rest_peak(delta, count * dt, opts.order))
    past = np.maximum(np.maximum(arm.q_min - q_cocked, q_cocked - arm.q_max),
                      np.maximum(arm.q_min - q_follow, q_follow - arm.q_max))
    return peak / arm.qdot_max, np.maximum(past - _POSITION_TOL, 0.0)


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
    family = ik.solutions(arm, pile)
    if not family.reachable:
        return None
    lo, hi = family.d_interval
    candidates = np.concatenate([family.at(d) for d in np.linspace(lo, hi, D_SAMPLES if hi > lo else 1)])
    if len(candidates) == 0:
        return None
    ratio = np.max(np.abs(candidates - arm.home) / arm.qdot_max, axis=1)
    return candidates[int(np.argmin(ratio))]


def _release_candidates(arm, release):
    """Release configurations (C, 4) the planner tries: every branch at D_SAMPLES extensions, non-singular."""
    family = ik.solutions(arm, release)
    lo, hi = family.d_interval
    candidates = np.concatenate([family.at(d) for d in np.linspace(lo, hi, D_SAMPLES if hi > lo else 1)])
    return candidates[arm.min_singular_value(candidates) > SINGULAR_SIGMA]


def _joint_velocities(arm, Q, v0):
    """Minimum-norm joint velocities J^+ v0: Q (C, 4), v0 (..., 3) -> (..., C, 4) (d stays 0 when locked)."""
    Ja = arm.active_jacobian(Q)
    pinv = np.linalg.pinv(Ja)  # (C, k, 3)
    qdot = np.zeros(v0.shape[:-1] + (len(Q), 4))
    qdot[..., arm.active] = np.einsum("ckj,...j->...ck", pinv, v0)
    return qdot


def _flight_times(opts, release, hoops, entry_floor):
    """Flight times (H, F) to try per hoop, and whether a clean entry exists (H,).

    ``entry_floor`` is the hoop's own clean-entry bound (rad; ``Hoop.clean_entry_angle`` counts the rim rod).
    """
    H = len(hoops)
    t_star = ballistics.min_speed_flight_time(release, hoops)
    t_star = np.broadcast_to(np.asarray(t_star, float), (H,))
    if opts.strategy == "fixed":
        return np.full((H, 1), opts.flight_time), np.ones(H, bool)
    if opts.strategy == "min_speed":
        return t_star[:, None], np.ones(H, bool)
    angle = ballistics.CLEAN_ENTRY_ANGLE
    if opts.strategy == "planned":
        angle = max(angle, entry_floor) + PLANNED_ENTRY_MARGIN
    times = ballistics.clean_entry_flight_times(release, hoops, angle=angle)
    t_lo, t_hi = (np.broadcast_to(np.asarray(t, float), (H,)) for t in times)
    clean = (t_hi > t_lo) & np.isfinite(t_lo)
    t_lo = np.where(clean, np.maximum(t_lo, 1e-3), t_star)
    t_hi = np.where(clean, np.where(np.isfinite(t_hi), t_hi, np.maximum(4 * t_lo, t_lo + 2.0)), t_star)
    best = np.clip(t_star, t_lo, t_hi)  # |v0(t)| decreases then increases: least speed in the interval
    if opts.strategy == "clean_entry":
        return best[:, None], clean
    spread = t_lo[:, None] + (t_hi - t_lo)[:, None] * np.linspace(0.0, 1.0, FLIGHT_TIME_SAMPLES)
    return np.concatenate([best[:, None], spread], axis=1), clean


def home_distance(arm, Q):
    """How far configurations Q (..., 4) are from home: max_i |q_i - home_i| / (range of joint i)."""
    span = np.where(arm.q_max > arm.q_min, arm.q_max - arm.q_min, 1.0)
    return np.max(np.abs(Q - arm.home) / span, axis=-1)


def _newton_release(arm, release, secondary):
    result = ik.solve(arm, release, arm.home, secondary=ik.toward_home(arm) if secondary == "home" else None,
                      start="q0")
    if not result.converged:
        result = ik.solve(arm, release, arm.home)
    return result.q if result.converged else None


@dataclass(frozen=True)
class Choice:
    """The planner's choice for H hoops from one release (arrays with a leading H axis)."""

    status: np.ndarray  # "ok", "unreachable" (no throw at all), "limits" (thrown, a limit binds)
    reason: np.ndarray
    flight_time: np.ndarray
    v0: np.ndarray
    q_pile: np.ndarray
    q_rel: np.ndarray
    qdot_rel: np.ndarray
    peak_speed_ratio: np.ndarray
    entry_angle: np.ndarray


def entry_floor_of(objects):
    """The steepest clean-entry bound of the given Hoops (rad), or of a default Hoop when None."""
    from .hoop import Hoop

    objects = objects or [Hoop(court.DEFAULT_HOOP)]
    return max(float(getattr(h, "clean_entry_angle", ballistics.CLEAN_ENTRY_ANGLE)) for h in objects)


def _fmt(p):
    return "(" + ", ".join(f"{v:.2f}" for v in p) + ")"


def _unreachable_reason(arm, what, p):
    reach = 2.0 + float(arm.q_max[2])
    mode = "locked arm" if arm.lock_prismatic else "free arm"
    norm = float(np.linalg.norm(p))
    if norm > reach:
        return (f"{what} {_fmt(p)} is outside the workspace of the {mode} (|p| = {norm:.2f} m > {reach:g} m): "
                f"move it closer")
    return f"{what} {_fmt(p)} cannot be reached within the joint limits of the {mode}: move it"


def _limit_reason(ratio, past):
    """A sentence for the motion that comes closest to the limits."""
    k = int(np.argmax(ratio))
    parts = []
    if ratio[k] > 1.0:
        parts.append(f"needs {ratio[k]:.2f} times the speed limit of joint {JOINT_NAMES[k]}")
    if np.any(past > 0):
        j = int(np.argmax(past))
        parts.append(f"the windup or follow-through would pass the position limit of joint {JOINT_NAMES[j]} "
                     f"(by {past[j]:.2f})")
    advice = "move the hoop closer or raise the limits" if ratio[k] > 1.0 else "move the release point or the hoop"
    return " and ".join(parts) + ": " + advice


def choose(arm, release, hoops, opts, entry_floor=ballistics.CLEAN_ENTRY_ANGLE):
    """Choose the release state for every hoop (H, 3) from one release point; returns ``Choice``.

    ``entry_floor`` (rad) is the hoops' clean-entry bound (``entry_floor_of``)."""
    H = len(hoops)
    status = np.full(H, "ok", dtype=object)
    reason = np.full(H, "", dtype=object)
    blank = dict(flight_time=np.full(H, np.nan), v0=np.zeros((H, 3)), q_rel=np.tile(arm.home, (H, 1)),
                 qdot_rel=np.zeros((H, 4)), peak_speed_ratio=np.zeros((H, 4)), entry_angle=np.full(H, np.nan))

    def nothing(why, q_pile=None):
        status[:] = "unreachable"
        reason[:] = why
        return Choice(status, reason, q_pile=arm.home.copy() if q_pile is None else q_pile, **blank)

    if not ik.reachable(arm, release):
        return nothing(_unreachable_reason(arm, "release", release))
    q_pile = _pile_configuration(arm, opts.pile)
    if q_pile is None:
        return nothing(_unreachable_reason(arm, "the pile", opts.pile))
    if opts.strategy == "planned":
        Q = _release_candidates(arm, release)
    elif arm.lock_prismatic and opts.secondary == "home":  # no null space: the branch nearest home
        Q = _release_candidates(arm, release)
        Q = Q[np.argmin(home_distance(arm, Q))][None] if len(Q) else Q
    else:
        q = _newton_release(arm, release, opts.secondary)
        Q = np.empty((0, 4)) if q is None or arm.min_singular_value(q) <= SINGULAR_SIGMA else q[None]
    if len(Q) == 0:
        return nothing(f"release {_fmt(release)} is a singular configuration of the arm (the tip cannot move in "
                       f"every direction there): move it a little", q_pile)

    T, clean = _flight_times(opts, release, hoops, entry_floor)  # (H, F)
    d = hoops - release
    v0 = d[:, None, :] / T[..., None]
    v0[..., 2] += 0.5 * court.G * T  # ballistics.release_velocity, equation (1), for every (hoop, time)
    qdot = _joint_velocities(arm, Q, v0)  # (H, F, C, 4)
    if not arm.lock_prismatic:
        n = ik.null_space(arm, Q)  # (C, 4)
        if opts.strategy == "planned":
            s = null_space_speed(qdot, n, arm.qdot_max)
            s_lo, s_hi = _null_space_interval(arm, opts, Q, qdot, n)
            s = np.where(s_lo <= s_hi, np.clip(s, s_lo, s_hi), s)  # convex: the clip is the constrained optimum
        elif opts.secondary == "home":
            s = np.broadcast_to(HOME_GAIN * np.einsum("ck,ck->c", arm.home - Q, n), qdot.shape[:-1])
        else:
            s = np.zeros(qdot.shape[:-1])
        qdot = qdot + s[..., None] * n
    ratio, past = motion_check(arm, opts, q_pile, Q, qdot)  # (H, F, C, 4)
    peak = ratio.max(-1)
    within = (peak <= 1.0) & np.all(past == 0, axis=-1)
    if opts.secondary == "home" and opts.strategy == "planned":
        criterion = np.broadcast_to(home_distance(arm, Q), peak.shape)
    else:
        criterion = peak
    # Feasible candidates by the criterion; if none, the one nearest the limits (position first, then speed).
    miss = np.where(within, criterion, np.inf)
    fallback = np.maximum(peak, 1.0) + 1e3 * np.sum(past, axis=-1)
    flat_best = np.where(np.isfinite(miss.reshape(H, -1).min(1)), np.argmin(miss.reshape(H, -1), 1),
                         np.argmin(fallback.reshape(H, -1), 1))
    f, c = np.unravel_index(flat_best, peak.shape[1:])
    rows = np.arange(H)
    chosen_ratio, chosen_past = ratio[rows, f, c], past[rows, f, c]
    ok = within[rows, f, c]
    status[~ok] = "limits"
    for h in np.flatnonzero(~ok):
        reason[h] = _limit_reason(chosen_ratio[h], chosen_past[h])
    no_clean = ~clean
    for h in np.flatnonzero(no_clean):
        reason[h] = ("no clean entry possible (the ball would come in flatter than "
                     f"{np.degrees(ballistics.CLEAN_ENTRY_ANGLE):.1f} deg at every flight time): raise the release "
                     "or move the hoop") + ("; " + reason[h] if reason[h] else "")
    t = T[rows, f]
    entry = ballistics.entry_angle(np.broadcast_to(release, (H, 3)), hoops, t)
    return Choice(status, reason, t, v0[rows, f], q_pile, Q[c], qdot[rows, f, c], chosen_ratio,
                  np.asarray(entry, float).reshape(H))


# -- executing the plan ----------------------------------------------------------------------------------------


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


def execute(arm, opts, choice, *, record):
    """Run the tracker for every shot of a ``Choice``; returns ``(tracked, release_position, release_velocity,
    picked_up, flies)`` with the ball's state at the release sample (the actual tip position and velocity
    J qdot) and whether a ball leaves the tip there (picked up, and above the floor)."""
    tracked = track(arm, arm.home, segments(arm, opts, choice), rate=opts.rate, tracking=opts.tracking,
                    order=opts.order, record=record)
    q_pick = tracked.q_end[:, PICKUP_SEGMENT]
    q_rel, qdot_rel = tracked.q_end[:, RELEASE_SEGMENT], tracked.qdot_end[:, RELEASE_SEGMENT]
    picked_up = np.linalg.norm(arm.fk(q_pick) - opts.pile, axis=-1) <= PICKUP_TOLERANCE
    position = arm.fk(q_rel)
    velocity = np.einsum("nij,nj->ni", arm.jacobian(q_rel), qdot_rel)
    # A tip dragged below the floor by a clamped joint cannot release a ball: it stays on the floor (missed).
    flies = picked_up & (position[:, 2] >= court.FLOOR_Z + court.BALL_RADIUS) & (choice.status != "unreachable")
    return tracked, position, velocity, picked_up, flies


def outcome_reasons(choice, tracked, picked_up, flies, made, opts):
    """Final (outcome (H,), feasible (H,), reason (H,)) once the flights are known."""
    thrown = choice.status != "unreachable"
    made_possible = flies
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
        elif not made_possible[h]:
            reason[h] = (f"the ball's bottom would be below the floor at the release instant (its centre, at the "
                         f"tip, must be at least a ball radius, {court.BALL_RADIUS:g} m, above it): raise the "
                         f"release point")
        else:
            reason[h] = ("the motion is within the limits but the ball does not go in (it meets the rim or the "
                         "backboard): try another hoop position")
    return outcome, feasible, reason


def _fly_one(position, velocity, hoop, t0, rate):
    from .flight import fly

    return fly(position, velocity, hoop, t0=t0, rate=rate)


def plan_and_execute(arm, release, hoop, opts):
    """The single-shot pipeline shared by ``plan_shot`` and ``simulate_shot``: (plan, tracked, flight)."""
    from .hoop import hoops_facing

    centres, objects = hoop_centres(hoop)
    floor_z = objects[0].floor_z if objects else court.FLOOR_Z
    if np.all(centres[0] == release):
        raise ValueError(f"hoop must differ from release (a shot needs somewhere to go), got hoop == release == "
                         f"{release.tolist()}")
    if centres[0, 2] <= floor_z + court.BALL_RADIUS:
        raise ValueError(f"hoop must be above the floor: the rim must be more than a ball radius above it "
                         f"(z > {floor_z + court.BALL_RADIUS:.2f} m) for the ball to pass through, got z = "
                         f"{centres[0, 2]!r}")
    hoop_object = objects[0] if objects else hoops_facing(centres, release)[0]
    choice = choose(arm, release, centres, opts, entry_floor_of([hoop_object]))
    tracked, position, velocity, picked_up, flies = execute(arm, opts, choice, record=True)
    flight = None
    if flies[0]:
        t_release = tracked.t[tracked.segment_ends[RELEASE_SEGMENT]]
        flight = _fly_one(position[0], velocity[0], hoop_object, t_release, opts.rate)
    made = np.array([flight is not None and flight.made])
    outcome, feasible, reason = outcome_reasons(choice, tracked, picked_up, flies, made, opts)
    plan = ShotPlan(
        feasible=bool(feasible[0]), reason=str(reason[0]), expected_outcome=str(outcome[0]),
        strategy=opts.strategy, release=release.copy(), hoop=centres[0].copy(), pile=opts.pile.copy(),
        flight_time=float(choice.flight_time[0]), v0=choice.v0[0].copy(), q_pile=choice.q_pile.copy(),
        q_rel=choice.q_rel[0].copy(), qdot_rel=choice.qdot_rel[0].copy(),
        peak_speed_ratio=choice.peak_speed_ratio[0].copy(), entry_angle=float(choice.entry_angle[0]),
        lock_prismatic=arm.lock_prismatic,
    )
    return plan, tracked, flight, hoop_object, (position[0], velocity[0])


def check_arm(arm):
    if not all(hasattr(arm, a) for a in ("fk", "jacobian", "qdot_max", "lock_prismatic")):
        raise ValueError(f"arm must be a basketbro_edu.Arm, got {arm!r}")
    return arm


def plan_shot(arm, release, hoop, *, pile=None, strategy="planned", flight_time=None, tracking="clamped",
              durations=court.DEFAULT_DURATIONS, rate=court.DEFAULT_RATE, spline="cubic", secondary=None,
              throw_time=THROW_TIME, follow_through=FOLLOW_THROUGH):
    """Plan a throw from ``release`` (3,) m into ``hoop`` ((3,) centre in m, or a ``Hoop``); returns ``ShotPlan``.

    A centre becomes the default ``Hoop`` with its backboard facing the release point (``hoop.facing_toward``:
    the board stands behind the rim as the shooter sees it, whatever the direction); a ``Hoop`` is used as given.

    Options: ``pile`` (3,) m (default ``court.DEFAULT_PILE``), ``strategy`` one of ``STRATEGIES``,
    ``flight_time`` s (strategy "fixed" only, default 1 s), ``tracking`` "clamped" or "ideal", ``durations``
    three phase durations s, ``rate`` Hz, ``spline`` "cubic" or "quintic", ``secondary`` None or "home" (a
    pull toward home: the null space for the free arm, the branch nearest home for the locked arm, for every
    strategy; module docstring), ``throw_time`` and ``follow_through`` s. An unreachable release or pile is
    not an error: the plan says so. A hoop at the release point, or a rim not more than a ball radius above the
    floor, is: ValueError naming ``hoop``.

    >>> from basketbro_edu import Arm
    >>> plan = plan_shot(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
    >>> plan.feasible, plan.expected_outcome
    (True, 'made')
    >>> plan_shot(Arm(lock_prismatic=True), [0.0, 0.0, 2.31], court.DEFAULT_HOOP).reason
    'release (0.00, 0.00, 2.31) is outside the workspace of the locked arm (|p| = 2.31 m > 2 m): move it closer'
    """
    opts = options(pile=pile, strategy=strategy, flight_time=flight_time, tracking=tracking, durations=durations,
                   rate=rate, spline=spline, secondary=secondary, throw_time=throw_time,
                   follow_through=follow_through)
    release = as_vector(release, "release")
    return plan_and_execute(check_arm(arm), release, hoop, opts)[0]
