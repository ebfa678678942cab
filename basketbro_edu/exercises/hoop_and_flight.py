"""Notebook 06: the entry angle at the hoop, and the Euler step rate that keeps the ball within 1 mm of its parabola."""

from __future__ import annotations

from functools import cache

import numpy as np

from .. import ballistics, court
from .ballistics import shots
from .core import Wrong, answer_value, check_function, check_value, require_function, rng
from .registry import exercise

G = court.G
#: The drift allowed, m, after a flight of FLIGHT_TIME s (the report's fixed flight time).
DRIFT = 1e-3
FLIGHT_TIME = 1.0


def _show(release, hoop, t):
    return (f"release ({', '.join(f'{v:.3g}' for v in release)}), hoop ({', '.join(f'{v:.3g}' for v in hoop)}), "
            f"t = {t:.3g} s")


@exercise("entry_angle", notebook="06", title="the entry angle at the hoop", points=2)
def check_entry_angle(marks, answer):
    fn = require_function(answer, "entry_angle(release, hoop, t) -> beta in rad")
    times = rng().uniform(0.3, 2.5, size=40)
    inputs = [(r, h, float(t)) for (r, h), t in zip(shots(), times)]
    D = lambda r, h: float(np.hypot(*(h - r)[:2]))  # noqa: E731
    dz = lambda r, h: float(h[2] - r[2])  # noqa: E731
    wrongs = (
        Wrong(lambda r, h, t: np.degrees(ballistics.entry_angle(r, h, t)), "that is in degrees: return radians "
              "(the check compares with ballistics.entry_angle)"),
        Wrong(lambda r, h, t: -ballistics.entry_angle(r, h, t), "the sign is reversed: the entry angle is "
              "measured below the horizontal, positive when the ball descends at the hoop"),
        Wrong(lambda r, h, t: np.arctan2(G * t**2 - dz(r, h), D(r, h)), "the vertical speed at the hoop is "
              "dz / t - g t / 2, so tan(beta) = (g t^2 / 2 - dz) / D: g / 2, not g"),
        Wrong(lambda r, h, t: np.arctan2(0.5 * G * t**2 - dz(r, h), float(np.linalg.norm(h - r))), "divide by the "
              "horizontal distance D, not the straight-line distance L: the angle is measured from the horizontal"),
        Wrong(lambda r, h, t: ballistics.launch_angle(r, h, t), "that is the launch angle at the release: the entry "
              "angle is the direction of the arrival velocity v0 + g t, below the horizontal"),
    )
    check_function(marks, fn, inputs, ballistics.entry_angle, labels=("beta",), shape=(), what="one angle in rad",
                   wrongs=wrongs, show=_show)


@cache
def euler_drift_per_step():
    """The explicit-Euler ball's distance from the parabola after FLIGHT_TIME s, per unit of the time step (m/s).

    Measured with the package's own Euler integrator (``fly(..., integrator="euler")``) at 100 Hz, on a free flight
    (a hoop far away, so nothing is touched before FLIGHT_TIME).
    """
    from ..flight import fly
    from ..hoop import Hoop

    rate = 100.0
    release = court.DEFAULT_RELEASE
    v0 = ballistics.release_velocity(release, court.DEFAULT_HOOP, FLIGHT_TIME)
    flight = fly(release, v0, Hoop([40.0, 0.0, court.DEFAULT_HOOP[2]]), rate=rate, integrator="euler")
    k = int(round(FLIGHT_TIME * rate))
    exact = release + v0 * FLIGHT_TIME + 0.5 * court.GRAVITY * FLIGHT_TIME**2
    return float(np.linalg.norm(flight.position[k] - exact)) * rate


@exercise("euler_rate", notebook="06", title="the Euler rate for 1 mm of drift after a 1 s flight", points=1)
def check_euler_rate(marks, answer):
    value = answer_value(answer, "the step rate in Hz")
    want = euler_drift_per_step() / DRIFT  # drift = (g t / 2) dt <= 1 mm
    check_value(marks, value, want, what="your rate", rtol=0.01, units=" Hz", wrongs=(
        (want / 1000, "that looks like kHz: give the rate in Hz (steps per second)"),
        (1 / want, "that is the time step dt in s: the rate is 1 / dt, in Hz"),
        (2 * want, "twice too fast: the Euler ball drifts (g t / 2) dt, not g t dt"),
        (want * 0.8, "that is the rate for t = 0.8 s (section 7's table): the question asks about a 1 s flight"),
    ))
