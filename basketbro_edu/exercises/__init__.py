"""Checked exercises: students write the formulas, the package checks them and says what is wrong.

Each notebook ends with an "Exercises" section. A student writes a function (or finds a value) and calls::

    from basketbro_edu.exercises import check
    check("fk", my_fk)              # or: exercises.fk.check(my_fk)

The check compares the answer with the package on fixed random inputs and edge cases, never raises (the
student's exception becomes a message), prints one line ``[fk] passed: 3/3 points`` or ``[fk] not yet: ...``
followed by what is wrong (which component, which sign, which unit, at which input, with a targeted hint for
known mistakes), and returns a ``CheckResult`` (name, passed, score, max_score, messages) for a grader.
Expected values come from the package at check time (``Arm.fk``, ``ballistics``, ``plan_shot``, ...).

``EXERCISES`` lists them all, in notebook order; ``basketbro_edu.exercises.student`` writes the student versions
of the notebooks (``basketbro exercises --student DIR``).
"""

from . import (  # noqa: F401 - each module registers its exercises
    start_here,
    forward_kinematics,
    inverse_kinematics,
    redundancy,
    singularities,
    ballistics,
    hoop_and_flight,
    splines_and_limits,
    prismatic_locking,
    shot_maps,
)
from .core import CheckResult
from .registry import EXERCISES, Exercise, check

# Each exercise is also an attribute: exercises.fk.check(my_fk).
globals().update(EXERCISES)

__all__ = ["CheckResult", "EXERCISES", "Exercise", "check", *EXERCISES]
