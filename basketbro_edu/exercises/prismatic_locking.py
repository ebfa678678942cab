"""Notebook 08: which joint of the locked arm saturates first, and the highest release it can throw from."""

from __future__ import annotations

from functools import cache

import numpy as np

from .. import court
from ..arm import Arm
from .core import answer_value, check_value
from .registry import exercise
from .start_here import busiest_joint, busiest_joint_hint, joint_name

#: The hoop of the prediction, m: farther than the default, at the regulation height.
FAR_HOOP = np.array([6.0, 0.0, court.DEFAULT_HOOP[2]])
#: Release points (1.2, 0, z) searched from HEIGHTS[0] down, m: the top is where the locked arm's reach ends.
RELEASE_X = 1.2
HEIGHTS = tuple(np.round(np.arange(1.60, 0.995, -0.01), 2))


@exercise("locked_busiest_joint", notebook="08", title="which joint of the locked arm is closest to its limit",
          points=1)
def check_locked_busiest_joint(marks, answer):
    guess = joint_name(answer_value(answer, "a joint name"))
    actual, ratios = busiest_joint(Arm(lock_prismatic=True), court.DEFAULT_RELEASE, FAR_HOOP)
    if guess == "d":
        marks.part(False, "d is locked at 0 in this arm: it does not move at all")
        return
    marks.part(guess == actual, busiest_joint_hint(guess, ratios) + " (planned throw, hoop at 6 m)")


@cache
def highest_locked_release():
    """The first z in HEIGHTS (from the top) whose release (1.2, 0, z) the locked arm's planner calls feasible."""
    from ..planner import plan_shot

    locked = Arm(lock_prismatic=True)
    for z in HEIGHTS:
        if plan_shot(locked, [RELEASE_X, 0.0, z], court.DEFAULT_HOOP).feasible:
            return float(z)
    raise RuntimeError("no feasible release height above 1.0 m")  # pragma: no cover


@exercise("locked_release_height", notebook="08", title="the highest feasible release of the locked arm", points=2)
def check_locked_release_height(marks, answer):
    value = answer_value(answer, "a release height z in m, to 0.01")
    want = highest_locked_release()
    edge = float(np.sqrt(2.0**2 - RELEASE_X**2))
    check_value(marks, value, want, what="your height", atol=0.005, rtol=0.0, units=" m", wrongs=(
        (edge, "sqrt(2^2 - 1.2^2) = 1.6 m is where the workspace ends: there the arm is stretched straight, a "
         "singular pose, and just below it J^-1 v0 asks the elbow for many times its speed limit. Scan lower"),
        (edge - 0.01, "just inside the workspace the arm is nearly straight, close to the singular set: the elbow "
         "would need several times its speed limit (read plan.reason). Scan lower"),
        (want - court.FLOOR_Z, "give z in the world frame (the shoulder at z = 0), not above the floor"),
    ))
