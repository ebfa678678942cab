"""Notebook 00: predict before you shoot. The outcomes come from ``simulate_shot`` and ``plan_shot`` at check time."""

from __future__ import annotations

from functools import cache

import numpy as np

from .. import court
from ..arm import DEFAULT_QDOT_MAX, JOINT_NAMES, Arm
from .core import NotYet, answer_value
from .registry import exercise

OUTCOMES = ("made", "missed", "unreachable")
#: The three throws to predict: (what the notebook calls it, arm options, release, hoop, the hint for a wrong guess).
PREDICTIONS = (
    ("the default shot with every velocity limit halved", dict(qdot_max=DEFAULT_QDOT_MAX / 2),
     court.DEFAULT_RELEASE, court.DEFAULT_HOOP,
     "the planner picks the flight time and the null-space speed for the limits it has: how close to a limit "
     "was the default shot (its diagnosis above)?"),
    ("the locked arm at a hoop 8 m away", dict(lock_prismatic=True), court.DEFAULT_RELEASE, [8.0, 0.0, 1.55],
     "the locked arm has no extension to share the work: at 3.7 m its elbow already ran at most of its limit (section 3 prints the share), "
     "and a farther hoop needs a faster ball"),
    ("the free arm releasing straight above the shoulder, at (0, 0, 3.5)", {}, [0.0, 0.0, 3.5],
     court.DEFAULT_HOOP, "(0, 0, 3.5) is inside the 5 m workspace, but it is on the pan axis: what happens to J "
     "there (notebook 04)?"),
)


@cache
def predicted_outcomes():
    from ..shot import simulate_shot

    return tuple(simulate_shot(Arm(**options), release, hoop).outcome
                 for _, options, release, hoop, _ in PREDICTIONS)


def _word(value, what, choices):
    if not isinstance(value, str) or value.strip().lower() not in choices:
        raise NotYet(f"{what} must be one of {', '.join(repr(c) for c in choices)}, got {value!r}")
    return value.strip().lower()


@exercise("predict_outcomes", notebook="00", title="predict three outcomes before shooting", points=3)
def check_predict_outcomes(marks, answer):
    guesses = answer_value(answer, "three outcomes, one per throw")
    if isinstance(guesses, str) or not hasattr(guesses, "__len__") or len(guesses) != len(PREDICTIONS):
        raise NotYet(f"give {len(PREDICTIONS)} outcomes in order, e.g. ('made', 'missed', 'unreachable'), "
                     f"got {guesses!r}")
    for k, (guess, actual, (name, *_, hint)) in enumerate(zip(guesses, predicted_outcomes(), PREDICTIONS)):
        guess = _word(guess, f"outcome {k + 1}", OUTCOMES)
        marks.part(guess == actual, f"throw {k + 1} ({name}): not {guess!r}. Hint: {hint}")


_SHORT_NAMES = {"pan": "theta_pan", "tilt": "theta_tilt", "d": "d", "elbow": "theta_elbow", "extension": "d"}


def joint_name(value, what="the joint"):
    """A joint given by its name ('theta_elbow', or 'elbow') or its index 0 to 3, as its name in JOINT_NAMES."""
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool) and 0 <= value < 4:
        return JOINT_NAMES[int(value)]
    if isinstance(value, str):
        text = value.strip().lower()
        if text in JOINT_NAMES:
            return text
        if text in _SHORT_NAMES:
            return _SHORT_NAMES[text]
    raise NotYet(f"{what} must be one of {', '.join(JOINT_NAMES)} (or its index 0 to 3), got {value!r}")


def busiest_joint(arm, release, hoop, **options):
    """The joint with the largest peak |qdot_i| / qdot_max_i over the planned motion, and every joint's ratio."""
    from ..planner import plan_shot

    ratios = np.asarray(plan_shot(arm, release, hoop, **options).peak_speed_ratio, dtype=float)
    return JOINT_NAMES[int(np.argmax(ratios))], ratios


def busiest_joint_hint(guess, ratios):
    share = ", ".join(f"{name} {ratio:.0%}" for name, ratio in zip(JOINT_NAMES, ratios))
    return f"not {guess}: the peak speeds as fractions of each joint's limit are {share}"


@exercise("predict_busiest_joint", notebook="00", title="which joint works hardest in the report's throw", points=1)
def check_predict_busiest_joint(marks, answer):
    guess = joint_name(answer_value(answer, "a joint name"))
    actual, ratios = busiest_joint(Arm(), court.DEFAULT_RELEASE, court.DEFAULT_HOOP, strategy="fixed")
    marks.part(guess == actual, "not " + guess + ": in the report's throw (a 1 s flight, Newton from home) the "
               "minimum-norm split J^+ v0 leans on one joint: which one moves the tip fastest per unit of its limit?")
