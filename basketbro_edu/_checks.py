"""Input checks shared by the whole package.

Every public function validates its arguments here, so a student who passes a
list of the wrong length, a NaN from a slider or a string gets a ``ValueError``
that names the argument and says what was expected, instead of a numpy
broadcast error three frames down.
"""

from __future__ import annotations

import math
import numbers

import numpy as np


def _has_bool(value) -> bool:
    """True for booleans where numbers are expected: numpy would silently read True as 1.0."""
    if isinstance(value, np.ndarray):
        return value.dtype.kind == "b"
    if isinstance(value, (list, tuple)):
        return any(type(v) is bool or isinstance(v, np.bool_) or _has_bool(v) for v in value)
    return isinstance(value, (bool, np.bool_))


def _article(words: str) -> str:
    return "an" if words[:1].lower() in "aeiou" else "a"


def _as_float_array(value, name: str, expected: str) -> np.ndarray:
    if isinstance(value, (str, bytes)) or value is None or _has_bool(value):
        raise ValueError(f"{name} must be {expected}, got {value!r}")
    try:
        array = np.array(value, dtype=np.float64)  # a copy: callers may keep and freeze it
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {expected}, got {value!r}") from None
    return array


def _require_finite(array: np.ndarray, name: str, expected: str, value) -> None:
    # A vector's few entries are checked as Python floats: numpy's per-call overhead would dominate.
    finite = all(map(math.isfinite, array.ravel().tolist())) if array.size <= 16 else np.isfinite(array).all()
    if not finite:
        raise ValueError(f"{name} must be {expected} with finite entries, got {value!r}")


def as_vector(value, name: str, size: int = 3, what: str = "position in metres") -> np.ndarray:
    """Return ``value`` as a finite float64 array of shape ``(size,)``.

    >>> as_vector([1, 2, 3], "release")
    array([1., 2., 3.])
    >>> as_vector([1, 2], "release")
    Traceback (most recent call last):
    ...
    ValueError: release must be a finite (3,) position in metres, got [1, 2]
    >>> as_vector([True, False, True], "release")
    Traceback (most recent call last):
    ...
    ValueError: release must be a finite (3,) position in metres, got [True, False, True]
    """
    expected = f"a finite ({size},) {what}"
    array = _as_float_array(value, name, expected)
    if array.shape != (size,):
        raise ValueError(f"{name} must be {expected}, got {value!r}")
    _require_finite(array, name, f"a ({size},) {what}", value)
    return array


def as_batch(value, name: str, size: int = 3, what: str = "position in metres") -> tuple[np.ndarray, bool]:
    """Return ``(array of shape (N, size), was_single)`` for a ``(size,)`` or ``(N, size)`` input.

    >>> points, single = as_batch([[0, 0, 1], [1, 0, 0]], "points")
    >>> points.shape, single
    ((2, 3), False)
    """
    expected = f"a finite ({size},) or (N, {size}) array ({what})"
    array = _as_float_array(value, name, expected)
    if array.ndim == 1 and array.shape == (size,):
        _require_finite(array, name, expected, value)
        return array[np.newaxis, :], True
    if array.ndim == 2 and array.shape[1] == size:
        _require_finite(array, name, expected, value)
        return array, False
    raise ValueError(f"{name} must be {expected}, got an array of shape {array.shape}")


def as_scalar(value, name: str, what: str, *, positive: bool = False, nonnegative: bool = False) -> float:
    """Return ``value`` as a finite float, optionally required to be > 0 or >= 0.

    >>> as_scalar(1.5, "t", "flight time in seconds", positive=True)
    1.5
    >>> as_scalar(0, "t", "flight time in seconds", positive=True)
    Traceback (most recent call last):
    ...
    ValueError: t must be a positive flight time in seconds, got 0
    >>> as_scalar(float("nan"), "angle", "angle in radians")
    Traceback (most recent call last):
    ...
    ValueError: angle must be an angle in radians, got nan
    """
    qualifier = "positive " if positive else "non-negative " if nonnegative else ""
    expected = f"{_article(qualifier + what)} {qualifier}{what}"
    if type(value) is not float and (
        isinstance(value, bool) or not isinstance(value, (numbers.Real, np.floating, np.integer))
    ):
        raise ValueError(f"{name} must be {expected}, got {value!r}")
    number = float(value)
    if not math.isfinite(number) or (positive and number <= 0) or (nonnegative and number < 0):
        raise ValueError(f"{name} must be {expected}, got {value!r}")
    return number


def as_choice(value, name: str, choices) -> str:
    """Return ``value`` if it is one of ``choices``, else a ValueError listing them.

    >>> as_choice("dls", "method", ("newton", "dls"))
    'dls'
    """
    if not isinstance(value, str) or value not in choices:
        listed = ", ".join(repr(c) for c in choices)
        raise ValueError(f"{name} must be one of {listed}, got {value!r}")
    return value
