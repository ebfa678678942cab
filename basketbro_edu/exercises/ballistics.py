"""Notebook 05: the release velocity v0(t), the minimum-speed flight time t* and speed v*, a real free throw's angle."""

from __future__ import annotations

import numpy as np

from .. import ballistics, court
from .core import Wrong, answer_value, check_function, check_value, require_function, rng
from .registry import exercise

G = court.G
#: A real free throw (Tran and Silverberg): released 2.13 m above the floor, 4.19 m from the rim's centre.
FREE_THROW_RELEASE = np.array([0.0, 0.0, 2.13 + court.FLOOR_Z])
FREE_THROW_HOOP = np.array([4.19, 0.0, court.DEFAULT_HOOP[2]])


def shots(n=30):
    """(release, hoop) pairs: random hoops around random releases, above and below, plus the default scene."""
    generator = rng()
    releases = generator.uniform([-1, -1, 0], [1, 1, 2], size=(n, 3))
    hoops = releases + generator.uniform([0.5, -4, -1.5], [9, 4, 3], size=(n, 3))
    pairs = [(r, h) for r, h in zip(releases, hoops)]
    return pairs + [(court.DEFAULT_RELEASE.copy(), court.DEFAULT_HOOP.copy()), (FREE_THROW_RELEASE, FREE_THROW_HOOP)]


def _L(release, hoop):
    return float(np.linalg.norm(np.asarray(hoop) - release))


def _dz(release, hoop):
    return float(hoop[2] - release[2])


def _show(release, hoop, *t):
    text = f"release ({', '.join(f'{v:.3g}' for v in release)}), hoop ({', '.join(f'{v:.3g}' for v in hoop)})"
    return text + (f", t = {t[0]:.3g} s" if t else "")


@exercise("release_velocity", notebook="05", title="the release velocity v0(t)", points=2)
def check_release_velocity(marks, answer):
    fn = require_function(answer, "release_velocity(release, hoop, t) -> v0 (3,) in m/s")
    times = rng().uniform(0.3, 2.5, size=40)
    inputs = [(r, h, float(t)) for (r, h), t in zip(shots(), times)]
    up = np.array([0.0, 0.0, 1.0])
    wrongs = (
        Wrong(lambda r, h, t: (h - r) / t + G * t * up, "the vertical component is off by g t / 2: the ball falls "
              "g t^2 / 2 in a time t, so v0 = (p_hoop - p_rel - g t^2 / 2) / t has g t / 2, not g t"),
        Wrong(lambda r, h, t: (h - r) / t - 0.5 * G * t * up, "gravity has the wrong sign: g = (0, 0, -g) points "
              "down, so to arrive the ball must start with an extra + g t / 2 upward"),
        Wrong(lambda r, h, t: (h - r) + 0.5 * G * t**2 * up, "you forgot to divide by t: v0 is a velocity, "
              "(p_hoop - p_rel - g t^2 / 2) / t in m/s"),
        Wrong(lambda r, h, t: (h - r) / t + 0.5 * 9.8 * t * up, "you used g = 9.8 m/s^2: the package uses "
              f"court.G = {G} m/s^2"),
        Wrong(lambda r, h, t: (r - h) / t + 0.5 * G * t * up, "the horizontal direction is reversed: the ball "
              "travels from the release to the hoop, d = p_hoop - p_rel"),
    )
    check_function(marks, fn, inputs, ballistics.release_velocity, labels=("v0_x", "v0_y", "v0_z"), shape=(3,),
                   what="the release velocity (3,) in m/s", wrongs=wrongs, show=_show)


@exercise("min_speed_time", notebook="05", title="the flight time of least release speed, t*", points=2)
def check_min_speed_time(marks, answer):
    fn = require_function(answer, "min_speed_time(release, hoop) -> t* in s")
    from .. import symbolic

    horizontal = lambda r, h: float(np.hypot(*(np.asarray(h) - r)[:2]))  # noqa: E731
    wrongs = (
        Wrong(symbolic.report_flight_time, "that is the report's printed closed form, which is wrong (it is not "
              "even dimensionally consistent): minimise |v0(t)|^2 yourself, t* = sqrt(2 L / g)"),
        Wrong(lambda r, h: np.sqrt(2 * horizontal(r, h) / G), "you used the horizontal distance D: t* uses the "
              "straight-line distance L = |p_hoop - p_rel|, height included"),
        Wrong(lambda r, h: np.sqrt(_L(r, h) / G), "off by a factor sqrt(2): t* = sqrt(2 L / g)"),
        Wrong(lambda r, h: np.sqrt(4 * _L(r, h) / G), "off by a factor sqrt(2): t* = sqrt(2 L / g)"),
        Wrong(lambda r, h: 2 * _L(r, h) / G, "you forgot the square root: t*^2 = 2 L / g"),
        Wrong(lambda r, h: np.sqrt(2 * _L(r, h)) / G, "the square root must cover g too: t* = sqrt(2 L / g)"),
    )
    check_function(marks, fn, shots(), ballistics.min_speed_flight_time, labels=("t*",), shape=(),
                   what="one flight time in s", wrongs=wrongs, show=_show)


@exercise("min_speed", notebook="05", title="the least release speed v*", points=2)
def check_min_speed(marks, answer):
    fn = require_function(answer, "min_speed(release, hoop) -> v* in m/s")
    wrongs = (
        Wrong(lambda r, h: np.sqrt(G * (_L(r, h) - _dz(r, h))), "the height enters with a + sign: a hoop above "
              "the release needs a faster ball, v*^2 = g (L + dz)"),
        Wrong(lambda r, h: np.sqrt(G * _L(r, h)), "you left out the height: v*^2 = g (L + dz)"),
        Wrong(lambda r, h: G * (_L(r, h) + _dz(r, h)), "that is v*^2: take the square root"),
        Wrong(lambda r, h: np.sqrt(2 * G * (_L(r, h) + _dz(r, h))), "off by a factor sqrt(2): v*^2 = g (L + dz)"),
    )
    check_function(marks, fn, shots(), ballistics.min_release_speed, labels=("v*",), shape=(),
                   what="one speed in m/s", wrongs=wrongs, show=_show)


@exercise("free_throw_angle", notebook="05", title="the minimum-speed launch angle of a real free throw", points=1)
def check_free_throw_angle(marks, answer):
    value = answer_value(answer, "the launch angle in degrees")
    alpha = float(ballistics.sight_elevation(FREE_THROW_RELEASE, FREE_THROW_HOOP))
    want = float(np.degrees(ballistics.min_speed_launch_angle(FREE_THROW_RELEASE, FREE_THROW_HOOP)))
    check_value(marks, value, want, what="your launch angle", rtol=2e-3, units=" deg", wrongs=(
        (np.radians(want), "that looks like radians: give the angle in degrees (np.degrees)"),
        (45.0, "45 deg is the minimum-speed angle on level ground only: the rim is above the release, add half the "
         "elevation of the line of sight, 45 deg + alpha / 2"),
        (45.0 + np.degrees(alpha), "add half the line of sight's elevation, not all of it: 45 deg + alpha / 2"),
        (45.0 - np.degrees(alpha) / 2, "that is the entry angle, 45 deg - alpha / 2: the launch is 45 deg + alpha / 2"),
        (np.degrees(alpha), "that is the elevation alpha of the line of sight itself: the launch is 45 deg + alpha / 2"),
    ))
