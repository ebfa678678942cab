"""The whole throw, simulated: pickup, windup and release, flight, follow-through, home; and make maps.

``simulate_shot`` runs exactly the pipeline ``planner.plan_shot`` runs (plan, track, fly) and packs every
sample into a ``results.ShotResult``: the arm's joints and tip, the ball's state machine ("ground" at the
pile, "held" at the tip, then the flight's "free" / "stuck" / "done"), the events and a diagnosis sentence.
Because it is the same computation, ``simulate_shot(...).outcome == plan_shot(...).expected_outcome`` always.

``make_map`` classifies many hoop positions for one release point at once: the planner, the clamped tracker
and the flight classifier ``flight.fly_outcomes`` each run on all shots as arrays.
"""

from __future__ import annotations

import sys

import numpy as np

from . import ballistics, court
from ._checks import as_arm, as_count, as_position
from .arm import JOINT_NAMES
from .flight import fall_through_net
from .hoop import aim_problems, shot_hoops
from .planner import PICKUP_SEGMENT, RELEASE_SEGMENT, clears_rim, one_hoop, predict, shot_options, shot_plan
from .results import Event, MakeMap, MakeWindow, ShotResult


def _ball_samples(opts, tracked, flight, picked_up, tip, tip_velocity, K, floor_z):
    """Ball position, velocity and state for K samples (the arm's samples, extended to the flight's end).

    After a make's ``stuck_time`` the ball drops through the net to the floor ("done": the outcome is decided)."""
    i_pick = int(tracked.segment_ends[PICKUP_SEGMENT])
    i_rel = int(tracked.segment_ends[RELEASE_SEGMENT])
    position = np.tile(opts.pile, (K, 1))
    velocity = np.zeros((K, 3))
    state = np.full(K, "ground", dtype=object)
    if not picked_up:
        return position, velocity, state
    held = slice(i_pick, i_rel + 1)
    position[held], velocity[held], state[held] = tip[held], tip_velocity[held], "held"
    if flight is not None:
        j = np.minimum(np.arange(K - i_rel - 1) + 1, len(flight.t) - 1)
        position[i_rel + 1:] = flight.position[j]
        velocity[i_rel + 1:] = flight.velocity[j]
        state[i_rel + 1:] = np.where(np.arange(K - i_rel - 1) + 1 < len(flight.t), flight.state[j], "done")
        after = i_rel + len(flight.t)  # the first sample past the flight's last
        if flight.made and after < K:
            tau = (np.arange(after, K) - after + 1) / opts.rate
            position[after:], velocity[after:] = fall_through_net(flight.position[-1], tau, floor_z)
    return position, velocity, state


def _missed_event(events, t_pickup, pile):
    """The "missed" event, where the miss was decided: the flight's end (the floor, or out of time), else the
    release (the ball cannot leave the tip above the floor), else the pickup instant (it stays on the pile)."""
    if events and events[-1].kind in ("floor", "out_of_time", "release"):
        return Event("missed", events[-1].t, events[-1].position.copy())
    return Event("missed", t_pickup, pile.copy())


#: Release-velocity error (m/s) below which a clamped throw counts as recovered in the diagnosis: a
#: quarter of the printed 0.01 m/s resolution, so "left at 6.43 instead of 6.43" is never said.
RECOVERED_ERROR = 0.0025


def _diagnosis(plan, flight, saturated, t, error, speed):
    if plan.expected_outcome == "unreachable":
        return f"The arm stays home: {plan.reason}."
    joint_peak = int(np.argmax(plan.peak_speed_ratio))
    if plan.feasible:
        contacts = [e.kind for e in flight.events if e.kind in ("rim", "backboard")]
        how = "a swish" if not contacts else "in off the " + " and the ".join(dict.fromkeys(contacts))
        return (f"Made ({how}): the whole motion stays within every limit (peak joint speed "
                f"{plan.peak_speed_ratio[joint_peak]:.0%} of the limit of {JOINT_NAMES[joint_peak]}) and the ball "
                f"leaves with the planned velocity to {error:.1e} m/s.")
    text = "Made, but not as planned" if plan.expected_outcome == "made" else "Missed"
    if saturated.any():
        k, joint = np.argwhere(saturated)[0]
        text += f": joint {JOINT_NAMES[joint]} hit a limit from t = {t[k]:.2f} s"
        if error < RECOVERED_ERROR:
            text += f", but the re-spline recovered before the release (velocity error {error:.1e} m/s)"
        else:
            text += (f", so the ball left at {speed:.2f} m/s instead of {np.linalg.norm(plan.v0):.2f} m/s "
                     f"(error {error:.2f} m/s)")
    return f"{text}. {plan.reason[0].upper()}{plan.reason[1:]}."


def simulate_shot(arm, release, hoop, **options):
    """Simulate the throw of ``plan_shot`` with the same arguments; returns a ``ShotResult``.

    ``hoop`` is a (3,) centre in m (the default ``Hoop``, its backboard facing the release point, as in
    ``plan_shot``) or a ``Hoop``, used as given; ``options`` are ``planner.ShotOptions``'s keyword arguments. The
    samples run from t = 0 (home) to the end of the last phase, or to the end of the ball's flight if that is
    later (the arm then rests at home). An unreachable release or pile is not an exception: the arm stays home,
    the outcome is "unreachable" and the diagnosis says what to move.

    >>> from basketbro_edu import Arm
    >>> result = simulate_shot(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
    >>> result.outcome, result.plan.expected_outcome, [e.kind for e in result.events][:2]
    ('made', 'made', ['pickup', 'release'])
    """
    opts = shot_options(options)
    release = as_position(release, "release")
    arm = as_arm(arm)
    hoop_object = one_hoop(release, hoop)
    prediction = predict(arm, release, [hoop_object], opts, record=True)
    plan = shot_plan(arm, release, hoop_object, opts, prediction)
    tracked, flight = prediction.tracked, prediction.flight
    p_rel, v_rel = prediction.position[0], prediction.velocity[0]
    q, qdot, saturated, t = tracked.q[0], tracked.qdot[0], tracked.saturated[0], tracked.t
    i_pick = int(tracked.segment_ends[PICKUP_SEGMENT])
    i_rel = int(tracked.segment_ends[RELEASE_SEGMENT])
    extra = 0 if flight is None else max(0, i_rel + len(flight.t) - len(t))
    if extra:
        t = np.concatenate([t, t[-1] + np.arange(1, extra + 1) / opts.rate])
        q = np.concatenate([q, np.repeat(q[-1:], extra, axis=0)])
        qdot = np.concatenate([qdot, np.zeros((extra, 4))])
        saturated = np.concatenate([saturated, np.zeros((extra, 4), dtype=bool)])
    tip = arm.fk(q)
    tip_velocity = np.einsum("nij,nj->ni", arm.jacobian(q), qdot)
    thrown = plan.expected_outcome != "unreachable"
    picked_up = thrown and bool(prediction.picked_up[0])
    ball_position, ball_velocity, ball_state = _ball_samples(opts, tracked, flight, picked_up, tip, tip_velocity,
                                                             len(t), hoop_object.floor_z)
    events = []
    if picked_up:
        events.append(Event("pickup", float(t[i_pick]), opts.pile.copy()))
        events.append(Event("release", float(t[i_rel]), p_rel.copy()))
        if flight is not None:
            events.extend(flight.events)
    if plan.expected_outcome == "missed":
        events.append(_missed_event(events, float(t[i_pick]), opts.pile))
    error = float(np.linalg.norm(v_rel - plan.v0)) if thrown else 0.0
    diagnosis = _diagnosis(plan, flight, saturated, t, error, float(np.linalg.norm(v_rel)))
    return ShotResult(
        t=t, q=q, qdot=qdot, tip=tip, ball_position=ball_position, ball_velocity=ball_velocity,
        ball_state=ball_state.astype(str), saturated=saturated, events=tuple(events),
        outcome=plan.expected_outcome, made=plan.expected_outcome == "made", diagnosis=diagnosis, plan=plan,
        hoop=hoop_object, phase_times=tracked.t[np.r_[0, tracked.segment_ends[[PICKUP_SEGMENT, RELEASE_SEGMENT, -1]]]],
        t_release=float(t[i_rel]), release_velocity_error=error, tracking=opts.tracking,
        q_min=arm.q_min.copy(), q_max=arm.q_max.copy(), qdot_max=arm.qdot_max.copy(),
    )


# -- make maps --------------------------------------------------------------------------------------------------


#: Hoops per batch of ``make_map``: big enough for the arrays to pay, small enough for a progress bar.
CHUNK = 1000
#: ``progress=None`` draws the bar when the map spans more than this many chunks (with ``CHUNK``: more than
#: 4,000 hoops, some four seconds; a 10,000-hoop map updates it ten times).
LONG_MAP_CHUNKS = 4


def _progress(done, total, width=30):
    """Draw the text bar ``make map [####------] done/total hoops`` on stderr (a new line when complete)."""
    stream = sys.stderr
    filled = int(width * done / total)
    stream.write(f"\rmake map [{'#' * filled}{'-' * (width - filled)}] {done}/{total} hoops")
    if done == total:
        stream.write("\n")
    stream.flush()


def make_map(arm, release, hoops, *, progress=None, chunk=CHUNK, **options):
    """Classify the throws from ``release`` (3,) into every hoop of ``hoops`` ((N, 3) centres or Hoops).

    ``options`` are ``simulate_shot``'s (``planner.ShotOptions``); the outcome per hoop equals
    ``simulate_shot``'s, each hoop planned with its own rim. Centres become default Hoops whose backboards face
    the release point (``hoop.hoops_facing``); Hoops are used as given. The hoops run in batches of ``chunk``.
    ``progress``: None (default) draws a text progress bar on stderr when the map spans more than
    ``LONG_MAP_CHUNKS`` chunks, True always, False never; it is updated after every chunk.

    A hoop ``simulate_shot`` would refuse (at the release point, or a rim not more than a ball radius above
    the floor: ``hoop.aim_problems``) does not stop the map: its outcome is "unreachable" and its reason says
    why; the other hoops are computed.

    >>> from basketbro_edu import Arm
    >>> result = make_map(Arm(), court.DEFAULT_RELEASE, [court.DEFAULT_HOOP, [30.0, 0.0, 1.55]])
    >>> result.outcome.tolist()
    ['made', 'missed']
    >>> make_map(Arm(), court.DEFAULT_RELEASE, [court.DEFAULT_RELEASE]).reason.tolist()
    ['the hoop is at the release point (0.80, 0.00, 1.20): move it away']
    """
    opts = shot_options(options)
    release = as_position(release, "release")
    arm = as_arm(arm)
    targets = shot_hoops(hoops, release, "hoops")
    if progress is not None and not isinstance(progress, (bool, np.bool_)):
        raise ValueError(f"progress must be None (automatic), True or False, got {progress!r}")
    chunk = as_count(chunk, "chunk", "hoops per batch", 1, 10**9)
    N = len(targets)
    centres = np.array([h.center for h in targets]).reshape(N, 3)
    if progress is None:
        progress = N > LONG_MAP_CHUNKS * chunk
    outcome = np.full(N, "unreachable", dtype=object)
    feasible = np.zeros(N, dtype=bool)
    reason = aim_problems(release, targets)
    speed = np.full(N, np.nan)
    peak = np.full(N, np.nan)
    if progress:
        _progress(0, N)
    for start in range(0, N, chunk):
        part = np.arange(start, min(start + chunk, N))
        part = part[reason[part] == ""]  # the hoops that can be aimed at
        if len(part):
            prediction = predict(arm, release, [targets[i] for i in part], opts)
            outcome[part], feasible[part], reason[part] = prediction.outcome, prediction.feasible, prediction.reason
            choice = prediction.choice
            thrown = choice.status != "unreachable"
            speed[part] = np.where(thrown, np.linalg.norm(choice.v0, axis=-1), np.nan)
            peak[part] = np.where(thrown, choice.peak_speed_ratio.max(-1), np.nan)
        if progress:
            _progress(min(start + chunk, N), N)
    return MakeMap(release.copy(), centres.copy(), outcome.astype(str), feasible, reason.astype(str), speed, peak,
                   opts.strategy, arm.lock_prismatic)


# -- the make window -------------------------------------------------------------------------------------------


def make_window(shot, *, resolution=301):
    """Which ideal releases go in, over (launch angle, release speed), around the throw of ``shot``.

    ``shot`` is a ``ShotResult`` (its own Hoop) or a ``ShotPlan`` (the default Hoop facing the release). The grid
    spans ``resolution`` launch angles from 10 deg below the least-speed throw's to 85 deg and as many speeds from
    0.97 times the least speed v* to 1.1 times the faster of the plan's throw and v*; each release goes in or not
    by the make margin's test (``planner.make_margin``, ``planner.clears_rim``), so the plan's speed and angle
    ranges are the window's extent through its throw. Returns ``results.MakeWindow``.

    >>> from basketbro_edu import Arm
    >>> window = make_window(simulate_shot(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP), resolution=11)
    >>> window.made.shape, bool(window.made.any())
    ((11, 11), True)
    """
    plan = getattr(shot, "plan", shot)
    if not hasattr(plan, "v0") or getattr(plan, "flight_time", None) is None:
        raise ValueError(f"shot must be a ShotResult or a ShotPlan of a thrown ball, got {shot!r:.80}")
    resolution = as_count(resolution, "resolution", "grid points per axis", 3, 2001)
    release, centre = plan.release, plan.hoop
    hoop = shot.hoop if hasattr(shot, "hoop") and hasattr(shot.hoop, "center") else shot_hoops(centre, release)[0]
    d = centre - release
    horizontal = np.hypot(d[0], d[1])
    u = np.array([d[0], d[1], 0.0]) / horizontal if horizontal > 0 else np.array([1.0, 0.0, 0.0])
    v = plan.v0
    chosen = (float(np.arctan2(v[2], np.dot(v[:2], u[:2]))), float(np.linalg.norm(v)))
    least = (float(ballistics.min_speed_launch_angle(release, centre)), float(ballistics.min_release_speed(release,
                                                                                                             centre)))
    angles = np.linspace(least[0] - np.radians(10.0), np.radians(85.0), resolution)
    speeds = np.linspace(0.97 * least[1], 1.1 * max(chosen[1], least[1]), resolution)
    S, A = np.meshgrid(speeds, angles, indexing="ij")
    velocities = (S * np.cos(A))[..., None] * u + (S * np.sin(A))[..., None] * np.array([0.0, 0.0, 1.0])
    made = clears_rim(release, hoop, velocities)
    return MakeWindow(release.copy(), centre.copy(), angles, speeds, made, chosen, least,
                      plan.strategy)
