"""The ball in flight: exact parabolas between events, rim and backboard bounces, the make, the floor.

The ball follows the report's state machine. The shot simulator owns the first two states, this module the
rest:

- ``"ground"``: at rest on the pile; ``"held"``: at the arm's tip, moving with it;
- ``"free"``: released, gravity only;
- ``"stuck"``: the report's visual: a made ball frozen in the hoop for ``stuck_time`` (0.5 s);
- ``"done"``: the flight is over (made, on the floor, or out of time) and the outcome is decided.

Free flight uses the exact constant-gravity update ``p += v dt + g dt^2 / 2``, ``v += g dt``; samples are
evaluated in closed form from the last event, which is the same update without accumulated rounding. The
report's explicit Euler (``p += v dt`` then ``v += g dt``) is ``integrator="euler"``: stepping with the
velocity of the start of each step, it stays ``G t dt / 2`` above the parabola at time ``t`` (summing the
steps gives ``g dt^2 k (k - 1) / 2`` instead of ``g (k dt)^2 / 2``); events are then solved on its straight
steps.

Events are solved on the path between samples, not at samples:

- the floor and the rim plane are level crossings of ``z(t)``: quadratics, solved in closed form;
- a rim contact is a root of ``f(t) = |p(t) - nearest point of the rod's centre circle| - (tube + ball)``;
  a backboard contact a root of ``|p(t) - nearest point of the plate| - ball``. Both are bracketed on a
  grid fine enough that the ball moves at most half the contact distance (0.06 m) per step, checked for
  sign changes and for dips between samples (``f'`` going from negative to positive; a dip is narrowed by
  64-section until it shows a sign change or is proved clear), then refined by safeguarded Newton (bisection
  whenever a step would leave the bracket) to ``1e-12`` s. Over such a step the distance to a circle or to a
  convex plate has at most one minimum, so no contact is missed at any speed (no tunnelling). The grid covers
  only the windows in which the ball is within a contact distance of the rim's plane or of the board's plane
  (both sets of windows from one solve of their level crossings), and the board's only up to the rim contact
  found first.

At a contact the velocity is reflected about the contact normal ``n``: ``v' = v - (1 + e) (v . n) n``, with
the hoop's restitution ``e`` on the normal component and the tangential part kept, so kinetic energy never
increases. ``hoop.py`` gives the make rules. A flight ends made (then ``stuck_time`` in the hoop), on the
floor (a miss), or at ``t0 + t_max`` (a miss; also after ``max_contacts`` contacts, a ball resting on the rim).
"""

from __future__ import annotations

import math

import numpy as np

from ._checks import (DURATION_RANGE, GRAVITY_RANGE, RATE_RANGE, SPEED_RANGE, TIME_RANGE, as_batch, as_choice,
                      as_count, as_position, as_positions, as_scalar, as_vector, check_samples)
from .court import BALL_RADIUS, DEFAULT_RATE, G
from .hoop import (REPORT_MAKE_RADIUS, RULES, Hoop, _board_distance, _rim_distance, across_board, as_hoop, hoop_arrays,
                   shot_hoops, through_ring)
from .results import Event, Flight

#: The ball's states, in the order they occur (see the module docstring).
BALL_STATES = ("ground", "held", "free", "stuck", "done")
#: Longest flight, s: a ball still in the air after this is a miss.
T_MAX = 5.0
#: How long a made ball stays frozen in the hoop, s (the report's visual).
STUCK_TIME = 0.5
#: Most contacts in one flight; beyond it the ball is resting on the rim and the flight ends as a miss.
MAX_CONTACTS = 100
#: The largest ``max_contacts`` accepted.
MAX_CONTACTS_LIMIT = 1000
#: Precision of contact times, s.
TIME_TOL = 1e-12
#: Longest bracketing step when searching for a contact, s.
MAX_STEP = 0.01
#: Widening of the search bands, m: the contact distance lies strictly inside them.
_BAND_PAD = 1e-3
#: Subdivisions per refinement pass.
_SECTIONS = 64
#: Samples per band window in the batch clearance test.
_CLEARANCE_SAMPLES = 24
#: Clearance (m) below which the batch path hands a shot to the exact event solver.
_CLEARANCE_MARGIN = 1e-9
#: A ball this little (m) below its resting height on the floor still counts as on it: rounding.
FLOOR_TOLERANCE = 1e-9

_INTEGRATORS = ("exact", "euler")


# --- level crossings of z(t) = z0 + vz t + az t^2 / 2 (az <= 0), array-wise -----------------------------

def crossings(z0, vz, az, level):
    """Times ``(up, down)`` (s, > 0, nan if none) at which ``z0 + vz t + az t^2 / 2`` crosses ``level``.

    ``az`` is 0 (a straight segment) or negative (gravity). A tangent touch is not a crossing. Works
    element-wise on arrays (broadcasting) and on plain numbers.

    >>> up, down = crossings(0.0, 4.905, -9.81, 0.0)          # thrown up at 4.905 m/s: back after 1 s
    >>> float(up), float(down)
    (nan, 1.0)
    >>> [round(float(x), 6) for x in crossings(0.0, 5.0, -10.0, 1.0)]   # (5 -+ sqrt(5)) / 10
    [0.276393, 0.723607]
    """
    vz, az = np.asarray(vz, dtype=np.float64), np.asarray(az, dtype=np.float64)
    c0 = np.subtract(z0, level, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = vz * vz - 2.0 * az * c0
        q = -0.5 * (vz + np.copysign(np.sqrt(np.maximum(disc, 0.0)), vz))  # stable roots q / (az / 2), c0 / q
        r1, r2 = q / (0.5 * az), c0 / q
        t_line = -c0 / vz                                                    # az = 0: a straight segment
        para, line = (az < 0) & (disc > 0), az == 0
        up = np.where(para, np.fmin(r1, r2), np.where(line & (vz > 0), t_line, np.nan))
        down = np.where(para, np.fmax(r1, r2), np.where(line & (vz < 0), t_line, np.nan))
    return np.where(up > 0, up, np.nan), np.where(down > 0, down, np.nan)


def band_pieces(z0, vz, az, lo, hi, t_end):
    """Split ``[0, t_end]`` where ``z(t)`` crosses ``lo`` or ``hi``: ``(breaks (..., 6), inside (..., 5))``.

    ``inside[k]`` says whether piece ``[breaks[k], breaks[k + 1]]`` lies in the band ``lo <= z <= hi``
    (empty pieces are never inside). Array-wise, like ``crossings``.
    """
    z0, vz, az, lo, hi, t_end = (np.asarray(x, dtype=np.float64)[..., None] for x in (z0, vz, az, lo, hi, t_end))
    up, down = crossings(z0, vz, az, np.concatenate(np.broadcast_arrays(lo, hi), axis=-1))
    times = np.fmin(np.concatenate((up, down), axis=-1), t_end)    # a missing crossing (nan) becomes t_end
    breaks = np.concatenate((np.zeros_like(t_end), np.sort(times, axis=-1), t_end), axis=-1)
    mid = 0.5 * (breaks[..., 1:] + breaks[..., :-1])
    z_mid = z0 + vz * mid + 0.5 * az * mid * mid
    inside = (z_mid >= lo) & (z_mid <= hi)
    return breaks, inside & (breaks[..., 1:] > breaks[..., :-1])


# --- contact search along one path segment p(t) = p + v t + a t^2 / 2 -----------------------------------

def _path(p, v, a, t):
    t = np.asarray(t)[..., None]
    return p + v * t + 0.5 * a * t * t, v + a * t


def _speed(v, a, t):
    """|v(t)| = |v + a t|, m/s."""
    w = v + a * t
    return math.sqrt(w @ w)


def _gap(p, v, a, t, distance, reach):
    """``f(t) = distance - reach``, ``f'(t) = n . v(t)`` and the contact normal ``n`` along the segment."""
    position, velocity = _path(p, v, a, t)
    d, n = distance(position)
    return d - reach, (n * velocity).sum(axis=-1), n


def _refine(p, v, a, ta, tb, gap_a, distance, reach):
    """Last time before contact and its normal, given f(ta) > 0 >= f(tb) and ``gap_a = (f, f', n)`` at ta,
    to TIME_TOL.

    Safeguarded Newton (bisection whenever a step would leave the bracket), then one step back to the
    clear side of the root.
    """
    def gap(t):
        f, fp, n = _gap(p, v, a, t, distance, reach)
        return float(f), float(fp), n

    t, (f, fp, n) = ta, gap_a
    n_a = n
    for _ in range(100):
        step = -f / fp if fp != 0.0 else math.inf
        if abs(step) <= 0.1 * TIME_TOL:  # Newton has converged at t
            if f > 0.0:
                return t, n
            back = t - TIME_TOL
            if back > ta:
                f_back, _, n_back = gap(back)
                if f_back > 0.0:
                    return back, n_back
            return ta, n_a
        t_new = t + step if ta < t + step < tb else 0.5 * (ta + tb)
        f_new, fp_new, n_new = gap(t_new)
        if f_new > 0.0:
            ta, n_a = t_new, n_new
        else:
            tb = t_new
        if tb - ta <= TIME_TOL:
            break
        t, f, fp, n = t_new, f_new, fp_new, n_new
    return ta, n_a


def _dip(p, v, a, ta, tb, distance, reach, speed):
    """A bracket ``(ta', tb', (f, f', n) at ta')`` of a contact inside a dip of f between ta and tb, or None if f
    stays positive.

    Each pass splits the dip's interval and keeps the piece where f' turns positive; it stops early once the
    Lipschitz bound ``f >= (f_i + f_j - speed h) / 2`` proves that piece clear.
    """
    while tb - ta > TIME_TOL:
        ts = np.linspace(ta, tb, _SECTIONS + 1)
        f, fp, n = _gap(p, v, a, ts, distance, reach)
        touching = f <= 0.0
        if touching.any():
            j = int(np.argmax(touching))
            return float(ts[j - 1]), float(ts[j]), (float(f[j - 1]), float(fp[j - 1]), n[j - 1])
        j = int(np.argmax(fp[1:] >= 0.0)) + 1
        if f[j - 1] + f[j] > speed * (ts[j] - ts[j - 1]):
            return None
        ta, tb = ts[j - 1], ts[j]
    return None


def first_contact(p, v, a, windows, distance, reach):
    """Earliest time in ``windows`` [(ta, tb), ...] at which ``distance(p(t)) <= reach``, or None.

    Returns ``(t, unit normal)``. A ball touching at ``t = 0`` counts only if it is moving in.
    """
    for ta, tb in windows:
        speed = max(_speed(v, a, ta), _speed(v, a, tb), 1e-9)
        step = min(MAX_STEP, 0.5 * reach / speed)
        ts = np.linspace(ta, tb, max(2, int(math.ceil((tb - ta) / step)) + 1))
        f, fp, n = _gap(p, v, a, ts, distance, reach)
        h = ts[1] - ts[0]
        if f[0] <= 0.0:
            if fp[0] < 0.0:
                return ta, n[0]
            positive = f > 0.0
            if not positive.any():
                continue
            k = int(np.argmax(positive))  # leaving an initial overlap: search from the first clear sample
            ts, f, fp, n = ts[k:], f[k:], fp[k:], n[k:]
        crossing = (f[:-1] > 0.0) & (f[1:] <= 0.0)
        dip = (fp[:-1] < 0.0) & (fp[1:] > 0.0) & (f[:-1] + f[1:] <= speed * h)
        for i in (crossing | dip).nonzero()[0]:
            if crossing[i]:
                bracket = float(ts[i]), float(ts[i + 1]), (float(f[i]), float(fp[i]), n[i])
            else:
                bracket = _dip(p, v, a, ts[i], ts[i + 1], distance, reach, speed)
            if bracket is not None:
                return _refine(p, v, a, *bracket, distance, reach)
    return None


def _windows(z0, vz, az, lo, hi, t_end):
    """Per band k, the times in [0, t_end] with ``z_k`` in ``[lo_k, hi_k]``, widened by _BAND_PAD so a contact
    never sits on an end: a list of ``[(ta, tb), ...]``, one per band (all bands in one ``band_pieces``)."""
    breaks, inside = band_pieces(z0, vz, az, np.subtract(lo, _BAND_PAD), np.add(hi, _BAND_PAD),
                                 np.full(len(lo), t_end))
    return [[(b[k], b[k + 1]) for k, piece in enumerate(pieces) if piece] for b, pieces in zip(breaks.tolist(),
                                                                                          inside.tolist())]


# --- one event step -------------------------------------------------------------------------------------

def _next_event(p, v, a, span, hoop, rule, from_below):
    """The first event within ``span`` s of the segment start: ``((kind, t, normal) or None, from_below)``."""
    level, zc = hoop.floor_z + BALL_RADIUS, hoop.center[2]
    if p[2] <= level and v[2] <= 0.0:
        return ("floor", 0.0, None), from_below
    # how far the ball can get within the span: events beyond that reach are skipped without solving
    travel = math.sqrt(float(np.dot(v, v))) * span + 0.5 * math.sqrt(float(np.dot(a, a))) * span * span
    # the floor's and the rim plane's crossings in one call: (up, down) times for each level
    ups, downs = (x.tolist() for x in crossings(p[2], v[2], a[2], [level, zc]))
    t_floor, up, down = downs[0], ups[1], downs[1]
    if p[2] - travel > level:
        t_floor = math.nan
    horizon = min(span, t_floor) if t_floor == t_floor else span

    contact = None
    if rule == "regulation":
        # the rim (a contact distance from the rod's centre circle) and the board (a ball radius from the plate)
        # are searched where the ball is within their bands: heights about the rim plane, distances from the
        # board's plane
        n, board, reach = hoop.facing, hoop.backboard_center, hoop.contact_distance
        searches = []
        if math.dist(p, hoop.center) - travel <= hoop.ring_radius + reach:
            searches.append(("rim", p[2], v[2], a[2], zc - reach, zc + reach, reach,
                             lambda x: _rim_distance(x, hoop.center, hoop.ring_radius)))
        if math.dist(p, board) - travel <= 0.5 * math.hypot(hoop.backboard_width, hoop.backboard_height) + BALL_RADIUS:
            searches.append(("backboard", np.dot(p - board, n), np.dot(v, n), np.dot(a, n), -BALL_RADIUS,
                             BALL_RADIUS, BALL_RADIUS, lambda x: _board_distance(x, board, n, hoop.backboard_width,
                                                                                  hoop.backboard_height)))
        if searches:
            kinds, z0, vz, az, lo, hi, reaches, distances = zip(*searches)
            for kind, windows, reach, distance in zip(kinds, _windows(z0, vz, az, lo, hi, horizon), reaches,
                                                      distances):
                # only before the contact found so far: the windows end there
                windows = [(ta, min(tb, horizon)) for ta, tb in windows if ta < horizon]
                hit = first_contact(p, v, a, windows, distance, reach)
                if hit is not None and hit[0] < horizon:
                    contact, horizon = (kind, hit[0], hit[1]), hit[0]

    if abs(p[2] - zc) > travel:
        return (contact or (("floor", t_floor, None) if t_floor == t_floor and t_floor <= span else None)), from_below
    make_r = hoop.make_radius(rule)
    for t, going_down in sorted((t, k == 1) for k, t in enumerate((up, down)) if t == t and t <= horizon):
        x, y = p[0] + v[0] * t + 0.5 * a[0] * t * t - hoop.center[0], p[1] + v[1] * t + 0.5 * a[1] * t * t - hoop.center[1]
        if through_ring(x, y, make_r):
            if going_down and not from_below:
                return ("made", t, None), from_below
            if not going_down and rule == "regulation":
                from_below = True
    if contact is not None:
        return contact, from_below
    if t_floor == t_floor and t_floor <= span:
        return ("floor", t_floor, None), from_below
    return None, from_below


def _simulate(position, velocity, hoop, t0, rule, integrator, dt, t_max, g, max_contacts):
    """Run the event loop. Returns (segments, euler samples, events, outcome, t_free_end, p_end, t_made)."""
    gravity = np.array([0.0, 0.0, -g])
    a = gravity if integrator == "exact" else np.zeros(3)
    t, p, v = t0, position, velocity
    t_limit = t0 + t_max
    segments, samples, events = [(t, p, v)], [(t, p, v)], []
    from_below, contacts, step = False, 0, 0
    while True:
        t_stop = t_limit if integrator == "exact" else min(t0 + (step + 1) * dt, t_limit)
        event, from_below = _next_event(p, v, a, t_stop - t, hoop, rule, from_below)
        if event is None:
            if t_stop >= t_limit:
                p = _path(p, v, a, t_limit - t)[0]
                events.append(Event("out_of_time", t_limit, p))
                return segments, samples, events, "missed", t_limit, p, math.nan
            p, t, v, step = p + v * (t_stop - t), t_stop, v + gravity * dt, step + 1  # the report's Euler step
            samples.append((t, p, v))
            continue
        kind, tau, normal = event
        p_e, v_e = _path(p, v, a, tau)
        t_e = t + tau
        if kind == "made":
            events.append(Event("made", t_e, p_e))
            return segments, samples, events, "made", t_e, p_e, t_e
        if kind == "floor":
            events.append(Event("floor", t_e, p_e))
            return segments, samples, events, "missed", t_e, p_e, math.nan
        events.append(Event(kind, t_e, p_e, normal))
        e = hoop.rim_restitution if kind == "rim" else hoop.backboard_restitution
        v_n = float(np.dot(v_e, normal))
        if v_n < 0.0:
            v_e = v_e - (1.0 + e) * v_n * normal
        t, p, v = t_e, p_e, v_e
        segments.append((t, p, v))
        contacts += 1
        if contacts >= max_contacts:
            events.append(Event("out_of_time", t, p))
            return segments, samples, events, "missed", t, p, math.nan


def _options(t0, rate, rule, integrator, t_max, stuck_time, g, max_contacts):
    """The options of ``fly`` checked against their documented ranges (``basketbro_edu._checks``)."""
    t0 = as_scalar(t0, "t0", "start time in seconds", low=TIME_RANGE[0], high=TIME_RANGE[1])
    rate = as_scalar(rate, "rate", "sample rate in Hz", low=RATE_RANGE[0], high=RATE_RANGE[1])
    if rule is not None:
        rule = as_choice(rule, "rule", RULES)
    integrator = as_choice(integrator, "integrator", _INTEGRATORS)
    t_max = as_scalar(t_max, "t_max", "longest flight in seconds", low=DURATION_RANGE[0], high=DURATION_RANGE[1])
    stuck_time = as_scalar(stuck_time, "stuck_time", "time in seconds", low=0.0, high=DURATION_RANGE[1])
    g = as_scalar(g, "g", "gravitational acceleration in m/s^2", low=GRAVITY_RANGE[0], high=GRAVITY_RANGE[1])
    max_contacts = as_count(max_contacts, "max_contacts", "contacts", 1, MAX_CONTACTS_LIMIT)
    check_samples(t_max + stuck_time, rate, "t_max, stuck_time and rate")
    return t0, rate, rule, integrator, t_max, stuck_time, g, max_contacts


def _check_speed(V, name):
    """Ball velocities ``(N, 3)`` (m/s) must be no faster than ``SPEED_RANGE``: the contact search's work grows
    with the speed."""
    speed = np.hypot(np.hypot(V[:, 0], V[:, 1]), V[:, 2])
    if np.any(speed > SPEED_RANGE[1]):
        raise ValueError(f"{name} must be a ball velocity in m/s of speed at most {SPEED_RANGE[1]:g} m/s, got "
                         f"a speed of {float(speed.max()):.6g} m/s")
    return V


def _check_above_floor(z, floor_z, name):
    below = np.asarray(z) < np.asarray(floor_z) + BALL_RADIUS - FLOOR_TOLERANCE
    if np.any(below):
        raise ValueError(f"{name} must keep the ball above the floor (z >= floor_z + {BALL_RADIUS} m), got z = "
                         f"{np.asarray(z)[below].ravel()[0]!r}")


def fly(position, velocity, hoop, *, t0=0.0, rate=DEFAULT_RATE, rule=None, integrator="exact", t_max=T_MAX,
        stuck_time=STUCK_TIME, g=G, max_contacts=MAX_CONTACTS) -> Flight:
    """Fly the ball from ``position`` (m) with ``velocity`` (m/s) at time ``t0`` (s) until its outcome.

    ``hoop`` is a ``Hoop`` or a ``(3,)`` centre (default Hoop). ``rule`` overrides ``hoop.rule``.
    Ranges (``basketbro_edu._checks``): positions within 1e6 m of the origin on every axis, a speed of at most
    1000 m/s, ``t0`` in [-1e6, 1e6] s, ``rate`` in [1, 10000] Hz, ``t_max`` in [0.001, 60] s, ``stuck_time`` in
    [0, 60] s, ``g`` in [0.1, 100] m/s^2, ``max_contacts`` in [1, 1000], and at most 100,000 samples
    (``(t_max + stuck_time) rate``, ``_checks.MAX_SAMPLES``): the work is bounded by that many samples and
    ``max_contacts`` contact searches.
    Samples are taken at ``t0 + k / rate``: ``"free"`` before the outcome, ``"stuck"`` during the
    ``stuck_time`` after a make (position frozen, velocity zero), and a final ``"done"`` sample at or after the
    end. ``events`` lists every rim and backboard contact (with its unit normal), then ``"made"``, ``"floor"``
    or ``"out_of_time"``, at their exact times and positions.

    >>> from basketbro_edu.hoop import Hoop
    >>> hoop = Hoop([4.5, 0.0, 1.55])
    >>> flight = fly(hoop.center + [0, 0, 1.0], [0, 0, 0], hoop)      # dropped from 1 m above the centre
    >>> flight.outcome, [e.kind for e in flight.events], round(flight.t_made, 6)   # sqrt(2 / 9.81)
    ('made', ['made'], 0.451524)
    >>> str(flight.state[0]), str(flight.state[-1])
    ('free', 'done')
    """
    position = as_position(position, "position")
    velocity = as_vector(velocity, "velocity", what="velocity in m/s")
    _check_speed(velocity[np.newaxis], "velocity")
    hoop = as_hoop(hoop)
    t0, rate, rule, integrator, t_max, stuck_time, g, max_contacts = _options(
        t0, rate, rule, integrator, t_max, stuck_time, g, max_contacts)
    rule = hoop.rule if rule is None else rule
    _check_above_floor(position[2], hoop.floor_z, "position")
    dt = 1.0 / rate
    segments, samples, events, outcome, t_free, p_end, t_made = _simulate(
        position, velocity, hoop, t0, rule, integrator, dt, t_max, g, max_contacts)
    t_end = t_free + stuck_time if outcome == "made" else t_free

    count = int(math.ceil((t_end - t0) * rate - 1e-9)) + 1
    t = t0 + np.arange(count) * dt
    if t[-1] < t_end:
        t = np.append(t, t0 + count * dt)
    free = t < t_free
    pos, vel = np.empty((len(t), 3)), np.zeros((len(t), 3))
    if integrator == "exact":
        starts = np.array([s[0] for s in segments])
        idx = np.searchsorted(starts, t[free], side="right") - 1
        tau = (t[free] - starts[idx])[:, None]
        p_s, v_s = np.array([s[1] for s in segments])[idx], np.array([s[2] for s in segments])[idx]
        pos[free] = p_s + v_s * tau + 0.5 * np.array([0.0, 0.0, -g]) * tau**2
        vel[free] = v_s + np.array([0.0, 0.0, -g]) * tau
    else:
        kept = [s for s in samples if s[0] < t_free][: int(free.sum())]
        pos[free], vel[free] = np.array([s[1] for s in kept]), np.array([s[2] for s in kept])
    pos[~free] = p_end
    state = np.where(free, "free", np.where(t < t_end, "stuck", "done")).astype(object)
    state[-1] = "done"
    return Flight(t=t, position=pos, velocity=vel, state=state.astype(str), events=tuple(events),
                  outcome=outcome, made=outcome == "made", t_made=t_made, rule=rule)


def fall_through_net(position, tau, floor_z, *, g=G):
    """A made ball after its ``stuck_time``: from rest at ``position`` (the rim's centre), free fall straight
    down through the net, z = z0 - g tau^2 / 2, until it rests on the floor (centre ``BALL_RADIUS`` above
    ``floor_z``). ``tau`` (K,) s since the fall began; returns positions (K, 3) m and velocities (K, 3) m/s.

    >>> p, v = fall_through_net([4.5, 0.0, 1.55], [0.0, 0.5, 2.0], -1.5)
    >>> p[:, 2].round(4).tolist(), v[1, 2].round(4)   # 2.0 s later it lies on the floor
    ([1.55, 0.3238, -1.38], np.float64(-4.905))
    """
    position = as_position(position, "position")
    tau = np.asarray(tau, dtype=np.float64)
    level = float(floor_z) + BALL_RADIUS
    landing = math.sqrt(2.0 * max(position[2] - level, 0.0) / g)
    falling = tau < landing
    positions = np.tile(position, (len(tau), 1))
    positions[:, 2] = np.where(falling, position[2] - 0.5 * g * tau**2, level)
    velocities = np.zeros((len(tau), 3))
    velocities[:, 2] = np.where(falling, -g * tau, 0.0)
    return positions, velocities


def fly_outcomes(positions, velocities, hoops, *, t0=0.0, rule=None, t_max=T_MAX, g=G,
                 max_contacts=MAX_CONTACTS):
    """Outcomes of many flights at once: ``(made (N,) bool, t_made (N,) s, nan where missed)``.

    ``positions`` and ``velocities`` are ``(3,)`` or ``(N, 3)``; ``hoops`` a Hoop, a sequence of N Hoops,
    or ``(3,)`` / ``(N, 3)`` centres (default Hoops). The outcome equals ``fly``'s (exact integrator) for
    every shot: each flight's rim-plane and floor crossings are solved as arrays, and a flight whose path
    provably stays clear of the rim and the backboard is decided by them; the few that come near the rim or
    the board go through ``fly``'s exact event solver. Clearance is proved in closed form where it can be
    (the ball's horizontal distance from the rim's axis, its distance beyond the board's edges), elsewhere
    from sampled distances with a Lipschitz bound. Inputs have ``fly``'s ranges.

    >>> made, t_made = fly_outcomes([[4.5, 0, 2.55], [4.0, 0, 2.55]], [0, 0, 0], [4.5, 0, 1.55])
    >>> made.tolist(), round(float(t_made[0]), 6)
    ([True, False], 0.451524)
    """
    P, _ = as_positions(positions, "positions")
    V = _check_speed(as_batch(velocities, "velocities", what="velocity in m/s")[0], "velocities")
    n = max(len(P), len(V))
    if {len(P), len(V)} - {1, n}:
        raise ValueError(f"positions and velocities must have the same number of rows, got {len(P)} and {len(V)}")
    P, V = np.broadcast_to(P, (n, 3)), np.broadcast_to(V, (n, 3))
    t0, _, rule, _, t_max, _, g, max_contacts = _options(t0, 1.0, rule, "exact", t_max, 0.0, g, max_contacts)
    H = hoop_arrays(hoops, n)
    rules = H["rule"] if rule is None else np.full(n, rule)
    _check_above_floor(P[:, 2], H["floor_z"], "positions")
    az = np.full(n, -g)

    level = H["floor_z"] + BALL_RADIUS
    t_floor = crossings(P[:, 2], V[:, 2], az, level)[1]
    t_floor = np.where((P[:, 2] <= level) & (V[:, 2] <= 0), 0.0, t_floor)
    t_span = (t0 + t_max) - t0
    horizon = np.where(np.isnan(t_floor), t_span, np.minimum(t_span, t_floor))
    up, down = crossings(P[:, 2], V[:, 2], az, H["center"][:, 2])
    make_r = np.where(rules == "regulation", H["rim_radius"], REPORT_MAKE_RADIUS)

    def inside(t):
        tt = np.nan_to_num(t)[:, None]
        xy = P[:, :2] + V[:, :2] * tt - H["center"][:, :2]
        return through_ring(xy[:, 0], xy[:, 1], make_r)

    from_below = (rules == "regulation") & (up <= horizon) & (up < down) & inside(up)
    made = (down <= horizon) & inside(down) & ~from_below
    t_made = np.where(made, down, np.nan) + t0

    regulation = rules == "regulation"
    if regulation.any():
        t_end = np.where(made, down, horizon)
        near = ~_clear_of(P, V, az, t_end, H, regulation)
        for i in np.flatnonzero(near):
            hoop = _hoop_at(hoops, H, i)
            *_, outcome, _, _, t_m = _simulate(P[i], V[i], hoop, t0, "regulation", "exact", 1.0, t_max, g,
                                               max_contacts)
            made[i], t_made[i] = outcome == "made", t_m
    return made, t_made


def _hoop_at(hoops, H, i):
    """The Hoop of shot ``i``: the one given, or the default Hoop at its centre."""
    if isinstance(hoops, Hoop):
        return hoops
    if isinstance(hoops, (list, tuple)) and len(hoops) and isinstance(hoops[0], Hoop):
        return hoops[i if len(hoops) > 1 else 0]
    return Hoop(H["center"][i])


def _clear_of(P, V, az, t_end, H, which):
    """True where the path over [0, t_end] provably keeps out of contact with the rim and the board.

    Each piece of the path within the rim's height band, or within a ball radius of the board's plane, is
    first bounded in closed form (``_rim_pieces_clear``, ``_board_pieces_clear``); only the pieces these
    bounds cannot clear are sampled (``_sampled_clear``).
    """
    clear = ~which
    idx = np.flatnonzero(which)
    p, v, a, t_end = P[idx], V[idx], az[idx], t_end[idx]
    acc = np.zeros((len(idx), 3))
    acc[:, 2] = a
    center, zc = H["center"][idx], H["center"][idx, 2]
    reach_rim = H["tube_radius"][idx] + BALL_RADIUS
    ring = H["rim_radius"][idx] + H["tube_radius"][idx]
    n, board = H["facing"][idx], H["backboard_center"][idx]
    width, height = H["backboard_width"][idx], H["backboard_height"][idx]
    rim_breaks, rim_in = band_pieces(p[:, 2], v[:, 2], a, zc - reach_rim - _BAND_PAD, zc + reach_rim + _BAND_PAD,
                                     t_end)
    board_breaks, board_in = band_pieces(np.sum((p - board) * n, axis=1), np.sum(v * n, axis=1),
                                         np.sum(acc * n, axis=1), -BALL_RADIUS - _BAND_PAD, BALL_RADIUS + _BAND_PAD,
                                         t_end)
    rim_open = rim_in & ~_rim_pieces_clear(p, v, rim_breaks[:, :-1], rim_breaks[:, 1:], center, ring, reach_rim)
    board_open = board_in & ~_board_pieces_clear(p, v, a, board_breaks[:, :-1], board_breaks[:, 1:], board, n,
                                                 width, height)
    ok = np.ones(len(idx), dtype=bool)
    shot, piece = np.nonzero(rim_open)
    ok[shot[~_sampled_clear(p[shot], v[shot], acc[shot], rim_breaks[shot, piece], rim_breaks[shot, piece + 1],
                            reach_rim[shot],
                            lambda x: _rim_distance(x, center[shot, None], ring[shot, None])[0])]] = False
    shot, piece = np.nonzero(board_open & ok[:, None])      # a shot the rim check did not clear is exact anyway
    ok[shot[~_sampled_clear(p[shot], v[shot], acc[shot], board_breaks[shot, piece], board_breaks[shot, piece + 1],
                            np.full(len(shot), BALL_RADIUS),
                            lambda x: _board_distance(x, board[shot, None], n[shot, None], width[shot, None],
                                                      height[shot, None])[0])]] = False
    clear[idx] = ok
    return clear


def _rim_pieces_clear(p, v, ta, tb, center, ring, reach):
    """True where the ball stays more than ``reach`` from the rod's centre circle over each piece ``[ta, tb]``.

    Shots ``(m,)`` start at ``p`` with velocity ``v`` ``(m, 3)``; pieces are ``(m, K)``. A point at horizontal
    distance ``rho`` from the hoop's axis is at least ``|rho - ring|`` from the circle (the rest of the
    distance is the height above the rim plane). Gravity is vertical, so the horizontal motion is a straight
    line at constant speed: over a piece ``rho`` is smallest at the segment's point nearest the axis and
    largest at an end. A piece is clear if the ball stays outside ``ring + reach`` or inside ``ring - reach``.
    """
    w0, vh = (p - center)[:, :2, None], v[:, :2, None]
    vv = np.sum(vh * vh, axis=1)
    t_near = np.clip(-np.sum(w0 * vh, axis=1) / np.where(vv > 0, vv, 1.0), ta, tb)

    def rho(t):
        w = w0 + vh * t[:, None]
        return np.hypot(w[:, 0], w[:, 1])

    ring, reach = ring[:, None], reach[:, None]
    outside = rho(t_near) - ring - reach > _CLEARANCE_MARGIN
    inside = ring - np.maximum(rho(ta), rho(tb)) - reach > _CLEARANCE_MARGIN
    return outside | inside


def _board_pieces_clear(p, v, az, ta, tb, board, normal, width, height):
    """True where the ball stays more than a ball radius beyond the plate's edges over each piece ``[ta, tb]``.

    Shapes as in ``_rim_pieces_clear``. In the plate's frame the offset from its centre splits into three
    orthogonal parts (along the normal, across along ``u = z x normal``, and up), so the distance to the plate
    is at least how far the ball is beyond a side edge, and at least how far above the top or below the bottom
    edge. ``across`` is linear in t (the horizontal motion), the height a parabola: their ranges over a piece
    are at its ends and, for the height, at the apex. Only for a horizontal unit normal (the split needs it).
    """
    rel = p - board
    u = across_board(normal)
    x0, xv = np.sum(rel * u, axis=1)[:, None], np.sum(v * u, axis=1)[:, None]
    xa, xb = x0 + xv * ta, x0 + xv * tb
    side = (width / 2 + BALL_RADIUS + _CLEARANCE_MARGIN)[:, None]
    beside = (np.minimum(xa, xb) > side) | (np.maximum(xa, xb) < -side)
    z0, vz, az = rel[:, 2, None], v[:, 2, None], az[:, None]
    apex = np.clip(-vz / np.where(az < 0, az, -1.0), ta, tb)
    apex = np.where(az < 0, apex, ta)

    def z(t):
        return z0 + vz * t + 0.5 * az * t * t

    za, zb, zt = z(ta), z(tb), z(apex)
    level = (height / 2 + BALL_RADIUS + _CLEARANCE_MARGIN)[:, None]
    off = (np.minimum(np.minimum(za, zb), zt) > level) | (np.maximum(np.maximum(za, zb), zt) < -level)
    flat = ((normal[:, 2] == 0) & (np.abs(np.hypot(normal[:, 0], normal[:, 1]) - 1.0) < 1e-12))[:, None]
    return flat & (beside | off)


def _sampled_clear(p, v, acc, ta, tb, reach, distance):
    """True where a piece ``[ta, tb]`` keeps ``distance`` above ``reach``: one piece per row ``(k,)``.

    ``distance`` takes points ``(k, S, 3)``. The ball moves no faster than its speed at the piece's ends (the
    speed of a parabola is largest at an end), so between samples ``h`` s apart the distance dips at most
    ``speed * h / 2`` below the mean of the two sampled values.
    """
    s = np.linspace(0.0, 1.0, _CLEARANCE_SAMPLES)
    ts = (ta[:, None] + (tb - ta)[:, None] * s)[..., None]                # (k, S, 1)
    pos = p[:, None] + v[:, None] * ts + 0.5 * acc[:, None] * ts ** 2
    f = distance(pos) - reach[:, None]
    speed = np.maximum(np.linalg.norm(v + acc * ta[:, None], axis=-1), np.linalg.norm(v + acc * tb[:, None], axis=-1))
    h = (tb - ta) / (_CLEARANCE_SAMPLES - 1)
    bound = 0.5 * (f[:, 1:] + f[:, :-1]) - 0.5 * (speed * h)[:, None]
    return np.all(bound > _CLEARANCE_MARGIN, axis=-1)
