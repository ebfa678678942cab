"""Notebook 09: a make rate from a make map, and why the minimum-speed strategy makes fewer hoops than the fixed one."""

from __future__ import annotations

from functools import cache

import numpy as np

from .. import court
from ..arm import Arm
from .core import NotYet, answer_value, call, function_name, require_function
from .registry import exercise


def hoop_grid(n, z=court.DEFAULT_HOOP[2]):
    """n x n hoop centres at height z (m): x from 1.5 to 12 m in front of the shoulder, y from -6 to 6 m."""
    X, Y = np.meshgrid(np.linspace(1.5, 12.0, n), np.linspace(-6.0, 6.0, n))
    return np.stack([X.ravel(), Y.ravel(), np.full(X.size, z)], axis=1)


def _arms():
    return {"free": Arm(), "locked": Arm(lock_prismatic=True)}


@exercise("make_rate", notebook="09", title="the make rate of a 5 x 5 map", points=2)
def check_make_rate(marks, answer):
    fn = require_function(answer, "make_rate(arm, release, hoops, strategy) -> the fraction of hoops made")
    from ..shot import make_map

    name = function_name(fn)
    hoops = hoop_grid(5)
    for mode, arm in _arms().items():
        for strategy in ("planned", "fixed"):
            result = make_map(arm, court.DEFAULT_RELEASE, hoops, strategy=strategy)
            want = float(np.mean(result.outcome == "made"))
            value = call(fn, arm, court.DEFAULT_RELEASE.copy(), hoops.copy(), strategy)
            try:
                got = float(value)
            except (TypeError, ValueError):
                raise NotYet(f"{name} returned {value!r}: return one number, the fraction made") from None
            where = f"the {mode} arm, strategy {strategy!r}, on the 5 x 5 grid"
            if abs(got - want) < 1e-9:
                marks.part(True)
            elif abs(got - 100 * want) < 1e-6:
                marks.part(False, f"{where}: that is a percentage; return the fraction made, between 0 and 1")
            elif abs(got - np.count_nonzero(result.outcome == "made")) < 1e-9:
                marks.part(False, f"{where}: that is the number of hoops made; divide by the number of hoops")
            elif abs(got - np.mean(result.feasible)) < 1e-9:
                marks.part(False, f"{where}: that is the feasible fraction (made within every limit, as planned); "
                           "count the outcomes 'made', which include throws that go in after the tracker clamps")
            elif abs(got - np.mean(result.outcome != "missed")) < 1e-9:
                marks.part(False, f"{where}: you counted 'unreachable' hoops as made; count outcome == 'made'")
            else:
                way = "too high" if got > want else "too low"
                marks.part(False, f"{where}: your rate {got:.4g} is {way}; use make_map(arm, release, hoops, "
                           "strategy=strategy) and the share of its outcomes equal to 'made'")


#: The choices of "why does min_speed make fewer hoops than fixed?": letter -> (claim, hint when chosen wrongly).
WHY_CHOICES = {
    "A": ("The minimum-speed ball is faster, so it bounces off the rim.",
          "by construction the minimum-speed ball is the slowest that reaches the hoop: compare release_speed"),
    "B": ("Its flight time t* is shorter than 1 s for these hoops, so the sideways velocity dy / t is larger, and "
          "only the pan joint, with lever arm r, can supply it: the pan runs out of speed though the ball is slower.",
          ""),
    "C": ("The hoops it misses are outside the arm's workspace.",
          "the workspace is about where the release and the pile are, not the hoop: both strategies throw from the "
          "same release point"),
    "D": ("Its entry is too flat, so the ball meets the rim.",
          "at the minimum speed the ball arrives at 45 deg - alpha / 2, steeper than the clean-entry bound for "
          "hoops at the release's height: read the planner's reasons for the lost hoops"),
}


@cache
def lost_hoops():
    """Facts of the hoops "fixed" makes and "min_speed" does not, per arm, on the 9 x 9 grid of notebook 09."""
    from ..ballistics import min_speed_flight_time
    from ..planner import FIXED_FLIGHT_TIME
    from ..shot import make_map

    hoops = hoop_grid(9)
    facts = {}
    for mode, arm in _arms().items():
        fixed = make_map(arm, court.DEFAULT_RELEASE, hoops, strategy="fixed")
        slow = make_map(arm, court.DEFAULT_RELEASE, hoops, strategy="min_speed")
        lost = (fixed.outcome == "made") & (slow.outcome != "made")
        reasons = slow.reason[lost]
        facts[mode] = dict(
            count=int(lost.sum()),
            slower=bool(np.all(slow.release_speed[lost] <= fixed.release_speed[lost])),
            pan=float(np.mean(["speed limit of joint theta_pan" in r for r in reasons])) if lost.any() else 0.0,
            shorter=bool(np.all(min_speed_flight_time(court.DEFAULT_RELEASE, hoops[lost]) < FIXED_FLIGHT_TIME)),
            workspace=float(np.mean(["outside the workspace" in r for r in reasons])) if lost.any() else 0.0,
            rim=float(np.mean(["does not go in" in r for r in reasons])) if lost.any() else 0.0,
        )
    return facts


def why_answer():
    """The letter whose claim the make maps bear out, judged from ``lost_hoops`` (not typed in)."""
    facts = lost_hoops()
    holds = {
        "A": all(not f["slower"] for f in facts.values()),
        "B": all(f["slower"] and f["shorter"] and f["pan"] > 0.5 for f in facts.values()),
        "C": all(f["workspace"] > 0.5 for f in facts.values()),
        "D": all(f["rim"] > 0.5 for f in facts.values()),
    }
    true = [letter for letter, ok in holds.items() if ok]
    if len(true) != 1:
        raise RuntimeError(f"the make maps no longer single out one answer: {holds}")
    return true[0]


@exercise("why_min_speed", notebook="09", title="why min_speed makes fewer hoops than fixed", points=1)
def check_why_min_speed(marks, answer):
    value = answer_value(answer, "one letter, A to D")
    letter = str(value).strip().upper()
    if letter not in WHY_CHOICES:
        raise NotYet(f"answer with one letter of {', '.join(WHY_CHOICES)}, got {value!r}")
    right = why_answer()
    marks.part(letter == right, f"not {letter}: {WHY_CHOICES[letter][1]}")
