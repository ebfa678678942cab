"""The machinery every check shares: the result record, calling a student's code safely, comparing numbers.

A check never raises. It calls the student's function on fixed inputs (a seeded generator, plus edge cases),
compares each output with the package's, and turns every difference into a sentence: which component, at
which input, off by what (the opposite sign, a factor, degrees for radians). Known wrong answers are modelled
as functions too (``Wrong``): when the student's outputs match one of them, its targeted hint is given.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

#: Relative and absolute tolerance of a numeric comparison.
RTOL = 1e-6
ATOL = 1e-9
#: The seed of the fixed random inputs: the same inputs in class, in CI and for every student.
SEED = 133


@dataclass(frozen=True)
class CheckResult:
    """What a check found: read by a grader (nbgrader, a script) and printed for the student.

    ``score`` is between 0 and ``max_score``; ``passed`` is True only for full marks; ``messages`` says what is
    wrong, one sentence each, in the order found (empty when passed).
    """

    name: str
    passed: bool
    score: float
    max_score: float
    messages: tuple = ()

    def summary(self) -> str:
        """The short line a check prints, then the messages indented."""
        verdict = "passed" if self.passed else "not yet"
        lines = [f"[{self.name}] {verdict}: {self.score:g}/{self.max_score:g} points"]
        lines += [f"  - {message}" for message in self.messages]
        return "\n".join(lines)

    def __str__(self):
        return self.summary()

    @property
    def _ipython_display_(self):
        # The check has printed the summary already, so a notebook shows nothing more. Under nbgrader the cell's
        # value must be the score (its partial credit), so the hook is absent there and _repr_pretty_ prints it.
        if under_grader():
            raise AttributeError("_ipython_display_")
        return _show_nothing

    def _repr_pretty_(self, printer, cycle):
        printer.text(f"{self.score:g}")


def _show_nothing():
    return None


class NotYet(Exception):
    """Raised inside a check to stop it with one message (the student's code is missing or unusable)."""


@dataclass
class Marks:
    """The parts of one check: each part passes or fails, and a failing part says why."""

    parts: list = field(default_factory=list)
    messages: list = field(default_factory=list)

    def part(self, ok: bool, *messages: str) -> bool:
        self.parts.append(bool(ok))
        if not ok:
            self.messages.extend(m for m in messages if m and m not in self.messages)
        return bool(ok)

    def note(self, message: str) -> None:
        if message and message not in self.messages:
            self.messages.append(message)


@dataclass(frozen=True)
class Wrong:
    """A known wrong answer: a model of it (same signature as the answer) and the hint to give when it matches."""

    model: Callable
    hint: str


def function_name(fn) -> str:
    return getattr(fn, "__name__", None) or type(fn).__name__


def call(fn, *args):
    """``fn(*args)``, with a student's exception turned into a ``NotYet`` message (never a traceback).

    Arrays are passed as copies, so an answer that changes its input in place cannot change the reference's.
    """
    try:
        return fn(*(a.copy() if isinstance(a, np.ndarray) else a for a in args))
    except NotImplementedError as error:
        detail = f"NotImplementedError({str(error)!r})" if str(error) else "NotImplementedError"
        raise NotYet(f"{function_name(fn)} raises {detail}: write your solution in its place") from None
    except (Exception, SystemExit) as error:  # a student's bug of any kind becomes a message (not Ctrl-C)
        shown = ", ".join(describe_input(a) for a in args)
        where = f" for input {shown}" if shown else ""
        hint = ""
        if isinstance(error, np.linalg.LinAlgError):
            hint = (": a matrix you inverted is singular (the free arm's J^T J is 4 x 4 of rank 3; invert the "
                    "3 x 3 J J^T instead, or use np.linalg.pinv)")
        raise NotYet(f"{function_name(fn)} raised {type(error).__name__}: {error}{where}{hint}") from None


def answer_value(answer, what: str):
    """A value exercise accepts the value or a function of no arguments returning it."""
    if callable(answer):
        return call(answer)
    if answer is None:
        raise NotYet(f"no answer yet: give {what}")
    return answer


def require_function(answer, signature: str):
    if not callable(answer):
        raise NotYet(f"pass your function itself, e.g. check(..., {signature.split('(')[0]}), "
                     f"not a value: it must be callable as {signature}")
    return answer


def as_numbers(value, shape, fn_name, what):
    """The student's output as a float array of ``shape``, or a NotYet saying what it was instead."""
    if value is None:
        raise NotYet(f"{fn_name} returned None: did you forget the return statement? It should return {what}")
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise NotYet(f"{fn_name} returned {type(value).__name__} {short(value)}; it should return {what}") from None
    if shape is not None and array.shape != tuple(shape):
        if array.size == int(np.prod(shape)) and array.ndim != len(shape):
            array = array.reshape(shape)
        elif len(shape) == 2 and array.shape == tuple(shape)[::-1]:
            raise NotYet(f"{fn_name} returned shape {array.shape}, expected {tuple(shape)}: you returned the "
                         f"transpose (rows and columns swapped)")
        else:
            raise NotYet(f"{fn_name} returned shape {array.shape}, expected {tuple(shape)} ({what})")
    if not np.all(np.isfinite(array)):
        raise NotYet(f"{fn_name} returned {short(value)}, which is not finite (nan or inf): {what} must be finite")
    return array


def short(value, width=80) -> str:
    text = repr(value)
    if isinstance(value, np.ndarray):
        text = np.array2string(np.asarray(value), precision=4, suppress_small=True, separator=", ")
    text = " ".join(text.split())
    return text if len(text) <= width else text[: width - 3] + "..."


def describe_input(value) -> str:
    if isinstance(value, (np.ndarray, list, tuple)) and np.asarray(value).dtype.kind in "fiu":
        return "(" + ", ".join(f"{v:.4g}" for v in np.ravel(np.asarray(value, dtype=float))) + ")"
    return short(value, 60)


def close(a, b, rtol=RTOL, atol=ATOL) -> bool:
    return bool(np.allclose(a, b, rtol=rtol, atol=atol))


def relation(got: float, want: float) -> str:
    """How a wrong number relates to the right one, in words: the opposite sign, a factor, degrees, an offset."""
    if abs(want) < 1e-12:
        return f"you give {got:.6g}, expected 0"
    if abs(got) < 1e-12:
        return f"you give 0, expected {want:.6g}"
    ratio = got / want
    if close(ratio, -1.0, rtol=1e-6):
        return f"you give {got:.6g}, expected {want:.6g}: the opposite sign"
    for factor, words in ((180 / math.pi, "degrees where radians are expected"),
                          (math.pi / 180, "radians where degrees are expected")):
        if close(ratio, factor, rtol=1e-6):
            return f"you give {got:.6g}, expected {want:.6g}: {words}"
    if close(abs(ratio), round(abs(ratio)), rtol=1e-6) or close(abs(1 / ratio), round(abs(1 / ratio)), rtol=1e-6):
        return f"you give {got:.6g}, expected {want:.6g}: off by a factor {ratio:.4g}"
    return f"you give {got:.6g}, expected {want:.6g} (off by {got - want:+.4g}, a factor {ratio:.4g})"


def component_report(got, want, labels, rtol=RTOL, atol=ATOL) -> list:
    """One phrase per wrong component: '<label>: you give ..., expected ...'."""
    got, want = np.ravel(got), np.ravel(want)
    phrases = []
    for k in range(len(want)):
        if not math.isclose(got[k], want[k], rel_tol=rtol, abs_tol=atol):
            phrases.append(f"{labels[k]}: {relation(float(got[k]), float(want[k]))}")
    return phrases


def direction_report(got, want, labels, atol) -> list:
    """For a value the student must find: which components are off and which way, without giving them away."""
    phrases = []
    for label, g, w in zip(labels, np.ravel(got), np.ravel(want)):
        if abs(g - w) > atol:
            way = "has the wrong sign" if g * w < 0 else "is too large" if g > w else "is too small"
            phrases.append(f"{label} {way}")
    return phrases


def check_value(marks, value, want, *, what, wrongs=(), rtol=1e-3, atol=0.0, units=""):
    """One part: a number the student found, within ``rtol`` of ``want``; known wrong values get their hints.

    ``wrongs`` is a sequence of (value, hint). Nothing in the message gives the right value away.
    """
    if value is None:
        raise NotYet(f"{what} is None: did your function forget its return statement?")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise NotYet(f"{what} must be a number{units}, got {short(value)}") from None
    if not math.isfinite(number):
        raise NotYet(f"{what} must be a finite number{units}, got {number}")
    tolerance = max(rtol * abs(want), atol)
    if abs(number - want) <= tolerance:
        return marks.part(True)
    for wrong_value, hint in wrongs:
        if abs(number - wrong_value) <= max(rtol * abs(wrong_value), atol):
            return marks.part(False, hint)
    way = "has the wrong sign" if number * want < 0 else "is too large" if number > want else "is too small"
    return marks.part(False, f"{what} {way} (you give {number:.6g}{units})")


def check_function(marks, fn, inputs, reference, *, labels, shape, what, wrongs=(), rtol=RTOL, atol=ATOL,
                   show=None):
    """Compare ``fn`` with ``reference`` on every input tuple; one part of ``marks``. True when all agree.

    On a difference: a known wrong answer (``wrongs``) that matches every output gives its hint; otherwise the
    first input where they differ is named with the wrong components.
    """
    name = function_name(fn)
    got, want = [], []
    for args in inputs:
        got.append(as_numbers(call(fn, *args), shape, name, what))
        want.append(np.asarray(reference(*args), dtype=float).reshape(got[-1].shape))
    bad = [k for k in range(len(inputs)) if not close(got[k], want[k], rtol, atol)]
    if not bad:
        return marks.part(True)
    for wrong in wrongs:
        try:
            if all(close(got[k], np.asarray(wrong.model(*inputs[k]), dtype=float).reshape(got[k].shape),
                         max(rtol, 1e-6), max(atol, 1e-9)) for k in range(len(inputs))):
                return marks.part(False, wrong.hint)
        except Exception:  # a model that does not apply to this input (e.g. a division by zero) is no match
            continue
    k = bad[0]
    shown = show(*inputs[k]) if show else ", ".join(describe_input(a) for a in inputs[k])
    phrases = component_report(got[k], want[k], labels, rtol, atol)
    return marks.part(False, f"wrong at {len(bad)} of {len(inputs)} inputs; the first is {shown}: "
                             + "; ".join(phrases[:4]))


def result_of(name, max_score, body) -> CheckResult:
    """Run a check body ``body(marks)``; a ``NotYet`` or any failure becomes a message, never an exception."""
    marks = Marks()
    try:
        body(marks)
    except NotYet as reason:
        marks.parts.append(False)
        marks.note(str(reason))
    except Exception as error:  # the check must never raise into the student's notebook
        marks.parts.append(False)
        marks.note(f"the check could not finish ({type(error).__name__}: {error}); "
                   "look at what your answer returns")
    passed_parts = sum(marks.parts)
    total = max(len(marks.parts), 1)
    score = round(max_score * passed_parts / total, 2)
    passed = bool(marks.parts) and passed_parts == total
    return CheckResult(name, passed, float(max_score if passed else score), float(max_score), tuple(marks.messages))


def under_grader() -> bool:
    """True when nbgrader executes the notebook (autograde or validate)."""
    return bool(os.environ.get("NBGRADER_EXECUTION"))


def rng():
    return np.random.default_rng(SEED)
