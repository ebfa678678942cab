"""Throwing strategies: what each one tries, and the one registry everything reads.

A ``Strategy`` is a frozen record of four choices the planner (``basketbro_edu.planner``) makes for it:

- ``flight_times``: a function ``(release (3,), hoops (H, 3), entry_bound (H,) rad, options) -> (T (H, F), clean
  (H,))`` giving the flight times to try per hoop, and whether a clean entry exists (``clean`` False only
  says so in the reason);
- ``release``: the release configurations it tries, "newton" (the one Newton-Raphson finds from home, as in the
  report) or "every_branch" (every closed-form branch at extensions across the prismatic interval);
- ``null_space``: for the free arm, "none" (the minimum-norm joint velocity J^+ v0) or "optimal" (the null-space
  part that minimises the largest joint-speed ratio, ``planner.null_space_speed``);
- ``criterion``: how the planner ranks the candidates within the limits, "peak_speed" (the lowest peak
  joint-speed ratio over the whole motion).

``STRATEGIES`` maps each name to its record, in display order; the command line's ``--strategy`` choices, the
shot lab's dropdown and the notebooks list ``list(STRATEGIES)``. Adding a strategy is one more entry (README,
"Extending").

>>> list(STRATEGIES)
['planned', 'fixed', 'min_speed', 'clean_entry']
>>> STRATEGIES["fixed"].release, STRATEGIES["planned"].null_space
('newton', 'optimal')
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from . import ballistics

#: Default flight time of the "fixed" strategy, s (the report's naive choice).
FIXED_FLIGHT_TIME = 1.0
#: How many flight times across the clean-entry interval the "planned" strategy tries (plus the least-speed
#: clean flight time itself).
FLIGHT_TIME_SAMPLES = 4
#: The "planned" strategy keeps its entry at least this much steeper than the hoop's clean-entry bound, rad
#: (the bound is for a straight path; the parabola's curvature and the rim rod need a little more).
PLANNED_ENTRY_MARGIN = float(np.radians(4.0))
#: The release configurations and null-space uses a strategy can ask for, and its selection criteria.
RELEASES = ("newton", "every_branch")
NULL_SPACE = ("none", "optimal")
CRITERIA = ("peak_speed",)


@dataclass(frozen=True)
class Strategy:
    """One way of choosing a throw (module docstring): its flight times, release candidates, null-space use and
    selection criterion. ``uses_flight_time``: the strategy reads the ``flight_time`` shot option."""

    name: str
    description: str
    flight_times: Callable
    release: str = "newton"
    null_space: str = "none"
    criterion: str = "peak_speed"
    uses_flight_time: bool = False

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


def clean_interval(release, hoops, angle):
    """The clean-entry interval [t_lo, t_hi] (H,) for entry angles ``angle`` (H,) rad, whether it exists, and the
    least-speed time inside it (t* clipped: |v0(t)| decreases then increases)."""
    H = len(hoops)
    t_star = _each(ballistics.min_speed_flight_time(release, hoops), H)
    times = ballistics.clean_entry_flight_times(release, hoops, angle=angle)
    t_lo, t_hi = (_each(t, H) for t in times)
    clean = (t_hi > t_lo) & np.isfinite(t_lo)
    t_lo = np.where(clean, np.maximum(t_lo, 1e-3), t_star)
    t_hi = np.where(clean, np.where(np.isfinite(t_hi), t_hi, np.maximum(4 * t_lo, t_lo + 2.0)), t_star)
    return t_lo, t_hi, clean, np.clip(t_star, t_lo, t_hi)


def least_clean_time(release, hoops, entry_bound, options):
    """The least-speed flight time whose entry clears the thin-rim bound ``ballistics.CLEAN_ENTRY_ANGLE``."""
    _, _, clean, best = clean_interval(release, hoops, ballistics.CLEAN_ENTRY_ANGLE)
    return best[:, None], clean


def clean_entry_sweep(release, hoops, entry_bound, options):
    """The least-speed clean time and ``FLIGHT_TIME_SAMPLES`` times across the clean-entry interval of each
    hoop's own bound plus ``PLANNED_ENTRY_MARGIN``."""
    angle = np.maximum(ballistics.CLEAN_ENTRY_ANGLE, entry_bound) + PLANNED_ENTRY_MARGIN
    t_lo, t_hi, clean, best = clean_interval(release, hoops, angle)
    spread = t_lo[:, None] + (t_hi - t_lo)[:, None] * np.linspace(0.0, 1.0, FLIGHT_TIME_SAMPLES)
    return np.concatenate([best[:, None], spread], axis=1), clean


#: Every strategy by name, in display order (the first is the default).
STRATEGIES = {
    "planned": Strategy("planned", "searches flight times, every release branch and the null space within the "
                        "limits", clean_entry_sweep, release="every_branch", null_space="optimal"),
    "fixed": Strategy("fixed", "the report's: a fixed flight time (1 s)", fixed_time, uses_flight_time=True),
    "min_speed": Strategy("min_speed", "the least release speed, t* = sqrt(2 L / g)", least_speed_time),
    "clean_entry": Strategy("clean_entry", "the least speed whose entry clears the rim", least_clean_time),
}
