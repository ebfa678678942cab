"""The one list of exercises: every check registers itself here, in notebook order."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from .core import CheckResult, result_of

#: name -> Exercise, in the order the notebooks ask them.
EXERCISES: dict = {}


@dataclass(frozen=True)
class Exercise:
    """One checked exercise: its name, the notebook (prefix "00" to "09") that asks it, its points and its check."""

    name: str
    notebook: str
    title: str
    points: float
    checker: Callable

    def check(self, answer=None, *, quiet=False) -> CheckResult:
        """Check ``answer`` (a function, or a value where the exercise asks for one); print and return the result."""
        result = result_of(self.name, self.points, lambda marks: self.checker(marks, answer))
        if not quiet:
            print(result.summary())
        return result


def exercise(name: str, *, notebook: str, title: str, points: float = 2):
    """Register ``checker(marks, answer)`` as the exercise ``name``."""

    def register(checker):
        if name in EXERCISES:
            raise ValueError(f"exercise {name!r} is registered twice")
        EXERCISES[name] = Exercise(name, notebook, title, float(points), checker)
        return checker

    return register


def check(name, answer=None, *, quiet=False) -> CheckResult:
    """Check ``answer`` for the exercise ``name``; an unknown name is a message, not an exception."""
    if name not in EXERCISES:
        known = ", ".join(EXERCISES)
        result = CheckResult(str(name), False, 0.0, 0.0, (f"there is no exercise {name!r}; the exercises are {known}",))
        if not quiet:
            print(result.summary())
        return result
    return EXERCISES[name].check(answer, quiet=quiet)
