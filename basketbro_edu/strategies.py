"""Throwing strategies: what each one tries, and the one registry everything reads.

A ``Strategy`` is a frozen record of five choices the planner (``basketbro_edu.planner``) makes for it:

- ``flight_times``: a function ``(release (3,), hoops (H, 3), entry_bound (H,) rad, options) -> (T (H, F), clean
  (H,))`` giving the flight times to try per hoop, and whether a clean entry exists (``clean`` False only
  says so in the reason);
- ``release``: the release configurations it tries, "newton" (the one Newton-Raphson finds from home, as in the
  report) or "every_branch" (every closed-form branch at extensions across the prismatic interval);
- ``null_space``: for the free arm, "none" (the minimum-norm joint velocity J^+ v0) or "optimal" (the null-space
  part that minimises the largest joint-speed ratio, ``planner.null_space_speed``);
- ``criterion``: how the planner ranks the candidates within the limits: "peak_speed" (the lowest peak
  joint-speed ratio over the whole motion), or "make_margin" (the ball's flight decides: among the flight
  times whose ideal ball goes in, the widest release-speed margin, ``planner.make_margin``; then the lowest peak
  joint-speed ratio);
- ``quickens``: whether a shot whose windup or follow-through pose would pass a position limit is planned again
  with quicker ones (``planner.predict``).

``STRATEGIES`` maps each name to its record, in display order; the command line's ``--strategy`` choices, the
shot lab's dropdown and the notebooks list ``list(STRATEGIES)``. Adding a strategy is one more entry (README,
"Extending").

>>> list(STRATEGIES)
['planned', 'fixed', 'min_speed', 'clean_entry']
>>> STRATEGIES["fixed"].release, STRATEGIES["planned"].criterion
('newton', 'make_margin')
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from . import ballistics

#: Default flight time of the "fixed" strategy, s (the report's naive choice).
FIXED_FLIGHT_TIME = 1.0
#: The release configurations and null-space uses a strategy can ask for, and its selection criteria.
RELEASES = ("newton", "every_branch")
NULL_SPACE = ("none", "optimal")
CRITERIA = ("peak_speed", "make_margin")
#: The "planned" search's flight times: ``SEARCH_SAMPLES`` entry angles from ``SHALLOWEST_ENTRY`` to the entry of
#: the longest flight, ``LONGEST_FLIGHT`` s (its apex some 25 m up; ``flight.T_MAX`` ends a flight at 5 s), plus the
#: least-speed time t*. Nothing flatter than a few degrees can go in: the ball must come down through the ring.
SEARCH_SAMPLES = 16
SHALLOWEST_ENTRY = float(np.radians(3.0))
LONGEST_FLIGHT = 4.5
#: The shortest flight time any search tries, s (faster throws are far beyond any arm's limits).
SHORTEST_FLIGHT = 0.05


@dataclass(frozen=True)
class Strategy:
    """One way of choosing a throw (module docstring): its flight times, release candidates, null-space use and
    selection criterion. ``uses_flight_time``: the strategy reads the ``flight_time`` shot option. ``quickens``: a
    shot whose windup or follow-through would pass a position limit is planned again with quicker ones
    (``planner.predict``)."""

    name: str
    description: str
    flight_times: Callable
    release: str = "newton"
    null_space: str = "none"
    criterion: str = "peak_speed"
    uses_flight_time: bool = False
    quickens: bool = False

    def __post_init__(self):
        for field, allowed in (("release", RELEASES), ("null_space", NULL_SPACE), ("criterion", CRITERIA)):
            if getattr(self, field) not in allowed:
                raise ValueError(f"Strategy {field} must be one of {', '.join(map(repr, allowed))}, "
                                 f"got {getattr(self, field)!r}")


def _each(value, H):
    return np.broadcast_to(np.asarray(value, float), (H,))


def fixed_time(release, hoops, entry_bound, options):
    """The ``flight_time`` option (1 s by default, the report's): one time per hoop."""
    return np.full((len(hoops), 1), options.flight_time), np.ones(len(hoops), bool)


def least_speed_time(release, hoops, entry_bound, options):
    """t* = sqrt(2 L / g), the least release speed (``ballistics.min_speed_flight_time``)."""
    t_star = _each(ballistics.min_speed_flight_time(release, hoops), len(hoops))
    return t_star[:, None], np.ones(len(hoops), bool)


def least_clean_time(release, hoops, entry_bound, options):
    """The least-speed flight time whose entry clears the thin-rim bound ``ballistics.CLEAN_ENTRY_ANGLE``: t*
    if it does, else the flight time of that entry (|v0(t)| grows beyond t*). Steeper entries need longer
    flights, so one always exists; ``clean`` is False only if it is longer than ``LONGEST_FLIGHT``."""
    H = len(hoops)
    t_star = _each(ballistics.min_speed_flight_time(release, hoops), H)
    t_lo, _ = ballistics.clean_entry_flight_times(release, hoops, max_angle=None)
    t = np.maximum(t_star, _each(t_lo, H))
    return np.clip(t, SHORTEST_FLIGHT, LONGEST_FLIGHT)[:, None], t <= LONGEST_FLIGHT


def lob_sweep(release, hoops, entry_bound, options, samples=SEARCH_SAMPLES):
    """Flight times (H, samples + 1) from the flattest entry that can go in to the longest flight, lobs included.

    ``samples`` entry angles evenly from ``SHALLOWEST_ENTRY`` to the entry of a ``LONGEST_FLIGHT`` flight, each
    turned into its flight time (``ballistics.flight_time_for_entry_angle``; clipped to ``SHORTEST_FLIGHT`` for a
    hoop below the release, which is entered steeply even by the fastest throw), plus the least-speed time t*.
    A hoop straight above or below the release gets times evenly spaced up to ``LONGEST_FLIGHT``. ``clean``
    says whether some of these flights enter steeper than the hoop's own clean-entry bound ``entry_bound``.
    """
    d = np.asarray(hoops, float) - release
    D, dz = np.hypot(d[:, 0], d[:, 1]), d[:, 2]
    g = ballistics.G
    steepest = np.arctan2(0.5 * g * LONGEST_FLIGHT**2 - dz, np.where(D > 0, D, 1.0))
    fraction = np.linspace(0.0, 1.0, samples)
    angle = SHALLOWEST_ENTRY + (steepest - SHALLOWEST_ENTRY)[:, None] * fraction
    T = np.sqrt(2.0 * np.maximum(dz[:, None] + D[:, None] * np.tan(angle), 0.0) / g)
    lowest = np.maximum(np.sqrt(2.0 * np.maximum(dz, 0.0) / g), SHORTEST_FLIGHT)
    vertical = lowest[:, None] + (LONGEST_FLIGHT - lowest)[:, None] * fraction
    T = np.clip(np.where((D > 0)[:, None], T, vertical), SHORTEST_FLIGHT, LONGEST_FLIGHT)
    t_star = np.clip(_each(ballistics.min_speed_flight_time(release, hoops), len(hoops)), SHORTEST_FLIGHT,
                     LONGEST_FLIGHT)
    return np.concatenate([T, t_star[:, None]], axis=1), (D == 0) | (steepest > entry_bound)


#: Every strategy by name, in display order (the first is the default).
STRATEGIES = {
    "planned": Strategy("planned", "searches flight times (lobs included), every release branch and the null space "
                        "for the throw that goes in with the widest margin within the limits", lob_sweep,
                        release="every_branch", null_space="optimal", criterion="make_margin", quickens=True),
    "fixed": Strategy("fixed", "the report's: a fixed flight time (1 s)", fixed_time, uses_flight_time=True),
    "min_speed": Strategy("min_speed", "the least release speed, t* = sqrt(2 L / g)", least_speed_time),
    "clean_entry": Strategy("clean_entry", "the least speed whose entry clears the rim", least_clean_time),
}
