"""Ballistics: the release velocity for a flight time, the minimum-speed shot and the entry angle.

The ball flies under gravity alone, ``g = (0, 0, -g)``. Released at ``p_rel`` with velocity ``v0`` it is at::

    p(t) = p_rel + v0 t + g t^2 / 2

so reaching the hoop centre ``p_hoop`` after a flight time ``t`` takes the report's release velocity::

    v0(t) = (p_hoop - p_rel - g t^2 / 2) / t                                  (1)

Write ``d = p_hoop - p_rel``, ``D`` its horizontal length, ``dz`` its height and ``L = |d|`` the straight-line
distance. Minimising ``|v0(t)|^2 = L^2 / t^2 + g dz + g^2 t^2 / 4`` over ``t`` (``symbolic`` does it with sympy)::

    t* = sqrt(2 L / g)                                                        (2)
    v*^2 = g (L + dz)                                                         (3)

The minimum-speed launch angle is ``45 deg + alpha / 2`` (``alpha`` the elevation of the line of sight) and
the launch and arrival velocities are then perpendicular: the ball is already descending at the hoop unless
the hoop is straight above (``D = 0``). How steeply it descends is the entry angle (below the horizontal)::

    tan(beta) = (g t^2 / 2 - dz) / D                                          (4)

A ball descending at ``beta`` sees the rim opening foreshortened to ``2 r_rim sin(beta)``; that must exceed the
ball's diameter ``2 r_ball``, hence the clean-entry bound ``beta > asin(r_ball / r_rim)`` (about 31.7 deg).

Every function takes ``(3,)`` positions, or ``(N, 3)`` arrays (and ``(N,)`` times) for many shots at once;
one formula serves both. Units: m, s, rad. Inputs (``basketbro_edu._checks``): positions within 1e6 m of the
origin on every axis, flight times in [0.001, 1000] s, ``g`` in [0.1, 100] m/s^2; every result is then finite
except ``t_hi = inf`` where ``clean_entry_flight_times`` says so.
"""

from __future__ import annotations

import numpy as np

from ._checks import FLIGHT_TIME_RANGE, GRAVITY_RANGE, as_positions, as_scalar, as_scalars
from .court import BALL_RADIUS, G, RIM_RADIUS

#: The clean-entry angle, rad: ``asin(BALL_RADIUS / RIM_RADIUS)``, about 31.7 deg.
#:
#: Seen by a ball descending at ``beta`` below the horizontal, the rim circle (radius ``r_rim``) projects
#: onto the plane perpendicular to the ball's path as an ellipse whose short axis is ``2 r_rim sin(beta)``;
#: the ball (diameter ``2 r_ball``) passes without touching only if ``2 r_rim sin(beta) > 2 r_ball``.
#: This is the thin-rim, straight-path idealisation: a rim rod of radius ``a`` raises the bound to
#: ``asin((r_ball + a) / (r_rim + a))`` (33.0 deg for ``a`` = 0.01 m, see ``Hoop.clean_entry_angle``) and the
#: parabola's curvature adds a little more at the front of the rim.
CLEAN_ENTRY_ANGLE = float(np.arcsin(BALL_RADIUS / RIM_RADIUS))
#: Default steepest entry accepted by ``clean_entry_flight_times``, rad (80 deg). The flight time grows like
#: ``sqrt(tan(beta))`` and a vertical entry needs an infinitely high lob, so a finite cap keeps the interval
#: finite for a planner's search. Pass ``max_angle=None`` for no cap.
MAX_ENTRY_ANGLE = float(np.radians(80.0))


def _centre(hoop):
    """A Hoop's centre, or the argument itself (a position)."""
    return getattr(hoop, "center", hoop)


def shot_geometry(release, hoop):
    """Return ``(d, single)``: ``d = hoop - release`` as an ``(N, 3)`` array and whether both were ``(3,)``.

    ``release`` and ``hoop`` are ``(3,)`` or ``(N, 3)`` positions in m (a ``Hoop`` is accepted for ``hoop``);
    a single one is paired with every row of the other.

    >>> d, single = shot_geometry([0, 0, 0], [[3, 4, 1], [1, 0, 0]])
    >>> d.tolist(), single
    ([[3.0, 4.0, 1.0], [1.0, 0.0, 0.0]], False)
    >>> shot_geometry([1, 2, 3], [1, 2, 3])
    Traceback (most recent call last):
    ...
    ValueError: hoop must differ from release (a shot needs somewhere to go), got hoop == release == [1.0, 2.0, 3.0]
    """
    p_rel, single_rel = as_positions(release, "release")
    p_hoop, single_hoop = as_positions(_centre(hoop), "hoop")
    if len(p_rel) != len(p_hoop) and 1 not in (len(p_rel), len(p_hoop)):
        raise ValueError(
            f"release and hoop must have the same number of rows (or one of them a single (3,) position), "
            f"got {len(p_rel)} and {len(p_hoop)}"
        )
    d = p_hoop - p_rel
    same = np.all(d == 0.0, axis=1)
    if np.any(same):
        i = int(np.argmax(same))
        where = "" if len(d) == 1 else f" (row {i})"
        point = np.broadcast_to(p_rel, d.shape)[i].tolist()
        raise ValueError(
            f"hoop must differ from release (a shot needs somewhere to go){where}, got hoop == release == {point}"
        )
    return d, single_rel and single_hoop


def _times(t, n: int, name: str = "t") -> np.ndarray:
    """A flight time (0-d) in FLIGHT_TIME_RANGE, or ``(n,)`` of them (any length when ``n`` is 1)."""
    low, high = FLIGHT_TIME_RANGE
    return as_scalars(t, name, "flight time in seconds", None if n == 1 else n, low=low, high=high)


def _shot_and_times(release, hoop, t):
    """``(d (N, 3), t (N,) or 0-d, single)``; one shot with ``(M,)`` times becomes M shots."""
    d, single = shot_geometry(release, hoop)
    t = _times(t, len(d))
    if t.ndim == 1 and len(d) == 1:
        d, single = np.broadcast_to(d, (len(t), 3)), False
    return d, t, single


def _gravity(g) -> float:
    low, high = GRAVITY_RANGE
    return as_scalar(g, "g", "gravitational acceleration in m/s^2", low=low, high=high)


def _length(d):
    """``|d|`` row by row, without the underflow of squaring (points 1e-170 apart are not 0 apart)."""
    return np.hypot(np.hypot(d[:, 0], d[:, 1]), d[:, 2])


def _out(value, single: bool):
    """Scalars as float and (1, 3) as (3,) for single shots; arrays otherwise."""
    if not single:
        return value
    value = value[0]
    return float(value) if np.ndim(value) == 0 else value


def release_velocity(release, hoop, t, g=G):
    """The release velocity (m/s) that reaches the hoop centre after a flight time ``t`` (s), equation (1).

    ``v0 = (p_hoop - p_rel - g t^2 / 2) / t`` with ``g = (0, 0, -g)``. Shapes: ``(3,)`` -> ``(3,)``;
    ``(N, 3)`` release or hoop (``t`` a scalar or ``(N,)``) -> ``(N, 3)``.

    >>> release_velocity([0, 0, 0], [4, 0, 0], 1.0)
    array([4.   , 0.   , 4.905])
    >>> release_velocity([0, 0, 0], [4, 0, 0], 0.0)
    Traceback (most recent call last):
    ...
    ValueError: t must be a flight time in seconds in [0.001, 1000], got 0.0
    """
    d, t, single = _shot_and_times(release, hoop, t)
    g = _gravity(g)
    v0 = d / t[..., None]
    v0[:, 2] += 0.5 * g * t
    return _out(v0, single)


def arrival_velocity(release, hoop, t, g=G):
    """The ball's velocity (m/s) at the hoop after a flight time ``t`` (s): ``v0 + g t = d / t + g t / 2``.

    >>> arrival_velocity([0, 0, 0], [4, 0, 0], 1.0)
    array([ 4.   ,  0.   , -4.905])
    """
    d, t, single = _shot_and_times(release, hoop, t)
    v = d / t[..., None]
    v[:, 2] -= 0.5 * _gravity(g) * t
    return _out(v, single)


def min_speed_flight_time(release, hoop, g=G):
    """The flight time (s) of least release speed, ``t* = sqrt(2 L / g)``, equation (2).

    ``L`` is the straight-line distance from release to hoop. ``(3,)`` -> float, ``(N, 3)`` -> ``(N,)``.

    >>> round(min_speed_flight_time([0, 0, 0], [3, 0, 4]), 6)   # L = 5 m
    1.009638
    """
    d, single = shot_geometry(release, hoop)
    return _out(np.sqrt(2.0 * _length(d) / _gravity(g)), single)


def min_release_speed(release, hoop, g=G):
    """The least release speed (m/s) that reaches the hoop, ``v* = sqrt(g (L + dz))``, equation (3).

    >>> round(min_release_speed([0, 0, 0], [3, 0, 4]), 6)       # sqrt(9.81 * (5 + 4))
    9.396276
    """
    d, single = shot_geometry(release, hoop)
    # L + dz >= 0 exactly (L >= |dz|); the maximum keeps a rounding below 0 from giving NaN
    return _out(np.sqrt(_gravity(g) * np.maximum(_length(d) + d[:, 2], 0.0)), single)


def _horizontal(d):
    return np.hypot(d[:, 0], d[:, 1])


def sight_elevation(release, hoop):
    """The elevation ``alpha`` (rad) of the line of sight from release to hoop above the horizontal.

    >>> round(float(np.degrees(sight_elevation([0, 0, 0], [1, 0, 1]))), 6)
    45.0
    """
    d, single = shot_geometry(release, hoop)
    return _out(np.arctan2(d[:, 2], _horizontal(d)), single)


def launch_angle(release, hoop, t, g=G):
    """The elevation (rad) of the release velocity above the horizontal: ``atan2(dz + g t^2 / 2, D)``.

    >>> round(float(np.degrees(launch_angle([0, 0, 0], [4, 0, 0], 1.0))), 3)
    50.803
    """
    d, t, single = _shot_and_times(release, hoop, t)
    return _out(np.arctan2(d[:, 2] + 0.5 * _gravity(g) * t**2, _horizontal(d)), single)


def min_speed_launch_angle(release, hoop):
    """The launch angle (rad) of the minimum-speed shot: ``pi / 4 + alpha / 2`` (independent of g).

    >>> round(float(np.degrees(min_speed_launch_angle([0, 0, 0], [4, 0, 0]))), 6)
    45.0
    """
    return np.pi / 4 + sight_elevation(release, hoop) / 2


def entry_angle(release, hoop, t, g=G):
    """The descent angle (rad) below the horizontal at the hoop after a flight time ``t`` (s), equation (4).

    ``beta = atan2(g t^2 / 2 - dz, D)``: positive when the ball descends at the hoop, negative when it is
    still rising. A vertical shot (``D = 0``) arrives at ``pi / 2`` when descending, ``-pi / 2`` when rising
    (and 0 in the borderline case where the apex is exactly at the hoop).

    >>> round(float(np.degrees(entry_angle([0, 0, 0], [4, 0, 0], 1.0))), 3)
    50.803
    >>> float(entry_angle([0, 0, 0], [0, 0, 1], 1.0))                          # straight up and back down
    1.5707963267948966
    """
    d, t, single = _shot_and_times(release, hoop, t)
    return _out(np.arctan2(0.5 * _gravity(g) * t**2 - d[:, 2], _horizontal(d)), single)


def _time_for_angle(d, angle, g):
    """Equation (4) solved for t, clipped at 0: ``sqrt(2 max(dz + D tan(angle), 0) / g)``."""
    return np.sqrt(2.0 * np.maximum(d[:, 2] + _horizontal(d) * np.tan(angle), 0.0) / g)


def _angles(angle, n, name):
    return as_scalars(angle, name, "angle in radians", n)


def flight_time_for_entry_angle(release, hoop, angle, g=G):
    """The flight time (s) whose entry angle at the hoop is ``angle`` (rad): equation (4) inverted.

    ``t = sqrt(2 (dz + D tan(angle)) / g)``. As ``t`` runs from 0 to infinity the entry angle runs from
    ``-alpha`` (a straight, infinitely fast shot along the line of sight) to ``pi / 2``, so ``angle`` must lie
    strictly inside ``(-alpha, pi / 2)``; a vertical shot (``D = 0``) arrives vertically at every flight time
    and has no such inverse. Both raise ValueError.

    >>> round(flight_time_for_entry_angle([0, 0, 0], [4, 0, 0], np.radians(45)), 6)   # sqrt(2 * 4 / 9.81)
    0.903047
    >>> flight_time_for_entry_angle([0, 0, 0], [4, 0, 4], np.radians(-50))
    Traceback (most recent call last):
    ...
    ValueError: angle must lie strictly between -alpha = -45.0 deg and 90 deg for this release and hoop, got -50.0 deg
    """
    d, single = shot_geometry(release, hoop)
    g = _gravity(g)
    angle = np.broadcast_to(_angles(angle, len(d), "angle"), (len(d),))
    horizontal = _horizontal(d)
    if np.any(horizontal == 0.0):
        raise ValueError(
            "hoop is straight above or below release (no horizontal distance): every descending flight time "
            "enters at 90 deg, so the entry angle does not determine the flight time"
        )
    alpha = np.arctan2(d[:, 2], horizontal)
    bad = ~((angle > -alpha) & (angle < np.pi / 2) & (d[:, 2] + horizontal * np.tan(angle) > 0))
    if np.any(bad):
        i = int(np.argmax(bad))
        where = "" if len(d) == 1 else f" (row {i})"
        raise ValueError(
            f"angle must lie strictly between -alpha = {np.degrees(-alpha[i]):.1f} deg and 90 deg for this "
            f"release and hoop{where}, got {np.degrees(angle[i]):.1f} deg"
        )
    return _out(_time_for_angle(d, angle, g), single)


def clean_entry_flight_times(release, hoop, angle=CLEAN_ENTRY_ANGLE, max_angle=MAX_ENTRY_ANGLE, g=G):
    """The flight-time interval ``(t_lo, t_hi)`` (s) whose entry angle lies between ``angle`` and ``max_angle``.

    The entry angle grows with the flight time (equation (4)), so the interval is
    ``[t(angle), t(max_angle)]`` with ``t(beta) = sqrt(2 max(dz + D tan(beta), 0) / g)``. Special cases:

    - a hoop steeply below the release (``-alpha >= angle``) enters steeply at every flight time: ``t_lo = 0``;
    - ``max_angle=None`` means no cap: ``t_hi = inf``;
    - a vertical shot (``D = 0``) arrives vertically whenever it descends at the hoop, so
      ``t_lo = sqrt(2 max(dz, 0) / g)`` (the apex at the hoop) and ``t_hi = inf``, whatever the cap.

    The interval is empty when ``t_hi <= t_lo`` (possible only for a hoop below the release by more than
    ``max_angle``). Returns floats for ``(3,)`` inputs, ``(N,)`` arrays for ``(N, 3)``.

    >>> t_lo, t_hi = clean_entry_flight_times([0.8, 0, 1.2], [4.5, 0, 1.55])
    >>> round(t_lo, 3), round(t_hi, 3)
    (0.733, 2.086)
    """
    d, single = shot_geometry(release, hoop)
    g = _gravity(g)
    angle = _angles(angle, len(d), "angle")
    if np.any((angle <= 0) | (angle >= np.pi / 2)):
        raise ValueError(f"angle must be an entry angle in radians between 0 and pi/2, got {angle!r}")
    vertical = _horizontal(d) == 0.0
    t_lo = _time_for_angle(d, np.broadcast_to(angle, (len(d),)), g)
    t_lo = np.where(vertical, np.sqrt(2.0 * np.maximum(d[:, 2], 0.0) / g), t_lo)
    if max_angle is None:
        t_hi = np.full(len(d), np.inf)
    else:
        max_angle = _angles(max_angle, len(d), "max_angle")
        if np.any((max_angle <= angle) | (max_angle >= np.pi / 2)):
            raise ValueError(
                f"max_angle must be an angle in radians between angle and pi/2 (or None for no cap), got {max_angle!r}"
            )
        t_hi = np.where(vertical, np.inf, _time_for_angle(d, np.broadcast_to(max_angle, (len(d),)), g))
    return _out(t_lo, single), _out(t_hi, single)
