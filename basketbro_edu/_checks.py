"""Input checks shared by the whole package: the one place that decides what an argument may be.

Every public function validates its arguments here, so a student who passes a list of the wrong length, a NaN
from a slider or a string gets a ``ValueError`` that names the argument and says what was expected, instead of
a numpy broadcast error three frames down. The contract, for every public function, constructor and command:

- numbers are real and finite: ``None``, strings (numeric ones too), bytes, complex numbers, booleans and boolean
  arrays are refused, never converted (numpy would read ``"1"`` as 1.0, ``True`` as 1.0 and drop an imaginary
  part);
- flags (``restart``, ``record``, ``play``, ...) are ``True`` or ``False``, choices one of the names listed;
- rates, durations, speeds, counts, resolutions and tolerances lie in documented ranges (the ``*_RANGE``
  constants below, or a module's own, named in its docstring), so the work of any accepted call is bounded;
- positions lie within ``MAX_COORDINATE`` of the origin on every axis, so no formula overflows;
- an ``arm`` argument is an ``Arm``.

Anything else raises ``ValueError("<name> must be <what was expected>, got <what was given>")``.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

#: Largest coordinate (m) of a position given to the ballistics, the hoop, the flight, the planner or the
#: scene: |x|, |y|, |z| <= 1e6 m (a thousand kilometres; the court is 28 m), so squares and products of
#: positions, speeds and times stay far from float overflow.
MAX_COORDINATE = 1e6
#: Sample rates, Hz, of simulations and tracking (the report's 100 Hz is the default).
RATE_RANGE = (1.0, 10_000.0)
#: Durations, s, of a motion phase, a flight time or a flight's time limit.
DURATION_RANGE = (0.001, 60.0)
#: Most samples one simulation takes (its duration times its rate): the work of a call stays bounded even
#: where each range alone would allow more (60 s at 10 kHz).
MAX_SAMPLES = 100_000
#: Flight times, s, given to the ballistics formulas (a ball 1e6 m away needs 450 s at least speed).
FLIGHT_TIME_RANGE = (0.001, 1000.0)
#: Start times, s (``fly``'s ``t0``): beyond 1e6 s a millisecond is below float resolution of the clock.
TIME_RANGE = (-1e6, 1e6)
#: Ball speeds, m/s, ``fly`` accepts (three times the speed of sound; a throw is about 10 m/s).
SPEED_RANGE = (0.0, 1000.0)
#: Gravitational accelerations, m/s^2 (the Moon 1.6, the Earth 9.81, Jupiter 24.8).
GRAVITY_RANGE = (0.1, 100.0)
#: Tip-error tolerances, m, of inverse kinematics (from about float resolution at the arm's 5 m to a metre).
TOLERANCE_RANGE = (1e-16, 1.0)
#: Most iterations an inverse-kinematics solve may be given.
MAX_ITERATIONS = 10_000
#: Frames per second of an animation.
FPS_RANGE = (1.0, 240.0)
#: Times an animation repeats.
REPETITIONS_RANGE = (1, 1000)
#: What a joint vector q holds, in order, for the messages of every check of a q.
JOINT_VECTOR = "joint vector (theta_pan rad, theta_tilt rad, d m, theta_elbow rad)"


def shown(value) -> str:
    """``value`` for an error message: its repr if short, else its type (and shape for an array).

    >>> shown([1, 2])
    '[1, 2]'
    >>> shown(np.zeros((100, 3)))
    'an array of shape (100, 3)'
    """
    text = repr(value)
    if len(text) <= 80:
        return text
    shape = getattr(value, "shape", None)
    kind = "array" if isinstance(value, np.ndarray) else type(value).__name__
    where = f" of shape {shape}" if shape is not None else f" of length {len(value)}" if hasattr(value, "__len__") else ""
    return f"{_article(kind)} {kind}{where}"


def _number(value) -> str:
    """A range bound as people write it: 1000, 0.001, 1e+06."""
    return f"{value:g}"


def _article(words: str) -> str:
    return "an" if words[:1].lower() in "aeiou" else "a"


def _is_bool(value) -> bool:
    return isinstance(value, (bool, np.bool_))


def _has_bool(value) -> bool:
    """True for booleans where numbers are expected: numpy would silently read True as 1.0."""
    if isinstance(value, np.ndarray):
        return value.dtype.kind == "b"
    if isinstance(value, (list, tuple)):
        return any(_is_bool(v) or (isinstance(v, (list, tuple, np.ndarray)) and _has_bool(v)) for v in value)
    return _is_bool(value)


def _is_real(value) -> bool:
    """A real number that is not a boolean (and not a string or a complex number)."""
    return isinstance(value, (numbers.Real, np.floating, np.integer)) and not _is_bool(value)


def _as_float_array(value, name: str, expected: str) -> np.ndarray:
    """``value`` as a new float64 array, if it holds only real numbers; else a ValueError naming ``name``."""
    if type(value) is np.ndarray and value.dtype.kind in "iuf":  # the common case, checked at numpy speed
        return value.astype(np.float64)
    refused = ValueError(f"{name} must be {expected}, got {shown(value)}")
    if value is None or isinstance(value, (str, bytes)) or _has_bool(value):
        raise refused
    try:
        raw = np.asarray(value)
        if raw.dtype.kind == "O" and not all(map(_is_real, raw.ravel().tolist())):
            raise refused
        if raw.dtype.kind not in "iufO":  # strings, complex, booleans, dates: never converted
            raise refused
        return raw.astype(np.float64)
    except (TypeError, ValueError, OverflowError):
        raise refused from None


def _require_finite(array: np.ndarray, name: str, expected: str, value) -> None:
    # A vector's few entries are checked as Python floats: numpy's per-call overhead would dominate.
    finite = all(map(math.isfinite, array.ravel().tolist())) if array.size <= 16 else np.isfinite(array).all()
    if not finite:
        raise ValueError(f"{name} must be {expected} with finite entries, got {shown(value)}")


def _require_within(array: np.ndarray, name: str, expected: str, bound) -> None:
    if bound is not None and array.size and float(np.max(np.abs(array))) > bound:
        raise ValueError(f"{name} must be {expected} with entries within +-{_number(bound)}, got an entry of "
                         f"{float(array.flat[np.argmax(np.abs(array))]):.6g}")


def as_vector(value, name: str, size: int = 3, what: str = "position in metres", *, bound=None) -> np.ndarray:
    """Return ``value`` as a finite float64 array of shape ``(size,)`` (entries within ``bound`` if given).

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
    >>> as_vector(["1", "2", "3"], "release")
    Traceback (most recent call last):
    ...
    ValueError: release must be a finite (3,) position in metres, got ['1', '2', '3']
    >>> as_vector([1j, 0, 0], "release")
    Traceback (most recent call last):
    ...
    ValueError: release must be a finite (3,) position in metres, got [1j, 0, 0]
    """
    expected = f"a finite ({size},) {what}"
    array = _as_float_array(value, name, expected)
    if array.shape != (size,):
        raise ValueError(f"{name} must be {expected}, got {shown(value)}")
    _require_finite(array, name, f"a ({size},) {what}", value)
    _require_within(array, name, f"a ({size},) {what}", bound)
    return array


def as_position(value, name: str, what: str = "position in metres") -> np.ndarray:
    """A ``(3,)`` position in metres within ``MAX_COORDINATE`` on every axis.

    >>> as_position([2e6, 0, 0], "hoop")
    Traceback (most recent call last):
    ...
    ValueError: hoop must be a (3,) position in metres with entries within +-1e+06, got an entry of 2e+06
    """
    return as_vector(value, name, 3, what, bound=MAX_COORDINATE)


def as_batch(value, name: str, size: int = 3, what: str = "position in metres", *, bound=None) -> tuple[np.ndarray, bool]:
    """Return ``(array of shape (N, size), was_single)`` for a ``(size,)`` or ``(N, size)`` input.

    >>> points, single = as_batch([[0, 0, 1], [1, 0, 0]], "points")
    >>> points.shape, single
    ((2, 3), False)
    """
    expected = f"a finite ({size},) or (N, {size}) array ({what})"
    array = _as_float_array(value, name, expected)
    if array.ndim == 1 and array.shape == (size,):
        array, single = array[np.newaxis, :], True
    elif array.ndim == 2 and array.shape[1] == size:
        single = False
    else:
        raise ValueError(f"{name} must be {expected}, got an array of shape {array.shape}")
    _require_finite(array, name, expected, value)
    _require_within(array, name, expected, bound)
    return array, single


def as_positions(value, name: str, what: str = "position in metres") -> tuple[np.ndarray, bool]:
    """``as_batch`` for ``(3,)`` or ``(N, 3)`` positions within ``MAX_COORDINATE`` on every axis."""
    return as_batch(value, name, 3, what, bound=MAX_COORDINATE)


def as_real_array(value, name: str, what: str) -> np.ndarray:
    """Any-shape array of finite real numbers (``what`` says what they are), as float64.

    >>> as_real_array([[0.0, 1.0]], "q", "joint values")
    array([[0., 1.]])
    """
    array = _as_float_array(value, name, f"an array of finite {what}")
    _require_finite(array, name, f"an array of {what}", value)
    return array


def as_points(value, name: str, what: str = "positions in metres") -> np.ndarray:
    """Any batch of points, shape ``(..., 3)``, finite and within ``MAX_COORDINATE`` on every axis.

    >>> as_points([[[0, 0, 1]]], "points").shape
    (1, 1, 3)
    """
    expected = f"a finite (..., 3) array of {what}"
    array = _as_float_array(value, name, expected)
    if array.ndim == 0 or array.shape[-1] != 3:
        raise ValueError(f"{name} must be {expected}, got an array of shape {array.shape}")
    _require_finite(array, name, f"a (..., 3) array of {what}", value)
    _require_within(array, name, f"a (..., 3) array of {what}", MAX_COORDINATE)
    return array


def _range_text(low, high) -> str:
    if low is not None and high is not None:
        return f" in [{_number(low)}, {_number(high)}]"
    if low is not None:
        return f" >= {_number(low)}"
    return f" <= {_number(high)}" if high is not None else ""


def as_scalar(value, name: str, what: str, *, positive: bool = False, nonnegative: bool = False,
              low=None, high=None) -> float:
    """Return ``value`` as a finite float: optionally > 0, >= 0, and inside ``[low, high]``.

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
    >>> as_scalar(1e9, "rate", "sample rate in Hz", low=1, high=1000)
    Traceback (most recent call last):
    ...
    ValueError: rate must be a sample rate in Hz in [1, 1000], got 1000000000.0
    """
    qualifier = "positive " if positive else "non-negative " if nonnegative else ""
    expected = f"{_article(qualifier + what)} {qualifier}{what}{_range_text(low, high)}"
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        value = value[()]
    if not _is_real(value):
        raise ValueError(f"{name} must be {expected}, got {shown(value)}")
    try:
        number = float(value)
    except OverflowError:  # an integer beyond float range
        raise ValueError(f"{name} must be {expected}, got {shown(value)}") from None
    if (not math.isfinite(number) or (positive and number <= 0) or (nonnegative and number < 0)
            or (low is not None and number < low) or (high is not None and number > high)):
        raise ValueError(f"{name} must be {expected}, got {shown(value)}")
    return number


def as_scalars(value, name: str, what: str, n=None, *, positive: bool = False, low=None, high=None) -> np.ndarray:
    """One number (as a 0-d array) or an ``(n,)`` array of them (any length if ``n`` is None), each as ``as_scalar``.

    >>> as_scalars([0.5, 1.0], "t", "flight time in seconds", 2, positive=True).tolist()
    [0.5, 1.0]
    >>> as_scalars([0.5, -1.0], "t", "flight time in seconds", 2, positive=True)
    Traceback (most recent call last):
    ...
    ValueError: t must be a positive flight time in seconds or a (2,) array of them, got [0.5, -1.0]
    """
    if not isinstance(value, (list, tuple, np.ndarray)) or np.ndim(value) == 0:
        return np.asarray(as_scalar(value, name, what, positive=positive, low=low, high=high))
    qualifier = "positive " if positive else ""
    expected = (f"{_article(qualifier + what)} {qualifier}{what}{_range_text(low, high)} "
                f"or a ({'N' if n is None else n},) array of them")
    array = _as_float_array(value, name, expected)
    if (array.ndim != 1 or (n is not None and len(array) != n) or not np.all(np.isfinite(array))
            or (positive and np.any(array <= 0)) or (low is not None and np.any(array < low))
            or (high is not None and np.any(array > high))):
        raise ValueError(f"{name} must be {expected}, got {shown(value)}")
    return array


def check_samples(duration: float, rate: float, names: str) -> None:
    """Refuse a simulation of ``duration`` s at ``rate`` Hz taking more than ``MAX_SAMPLES`` samples.

    >>> check_samples(60.0, 10_000.0, "t_max and rate")
    Traceback (most recent call last):
    ...
    ValueError: t_max and rate must give at most 100000 samples (duration 60 s times rate 10000 Hz), got 600000
    """
    samples = duration * rate
    if samples > MAX_SAMPLES:
        raise ValueError(f"{names} must give at most {MAX_SAMPLES} samples (duration {duration:g} s times rate "
                         f"{rate:g} Hz), got {samples:.0f}")


def as_count(value, name: str, what: str, low: int, high: int) -> int:
    """Return ``value`` as an int in ``[low, high]``: an integer (not a boolean, not a float).

    >>> as_count(64, "n", "number of rim points", 3, 10_000)
    64
    >>> as_count(1e6, "resolution", "grid size", 2, 1001)
    Traceback (most recent call last):
    ...
    ValueError: resolution must be a whole number of grid size in [2, 1001], got 1000000.0
    """
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iu":
        value = value[()]
    if _is_bool(value) or not isinstance(value, (numbers.Integral, np.integer)) or not low <= value <= high:
        raise ValueError(f"{name} must be a whole number of {what} in [{low}, {high}], got {shown(value)}")
    return int(value)


def as_flag(value, name: str) -> bool:
    """Return ``value`` if it is True or False (numpy booleans too), else a ValueError naming ``name``.

    >>> as_flag(True, "record")
    True
    >>> as_flag("no", "record")
    Traceback (most recent call last):
    ...
    ValueError: record must be True or False, got 'no'
    """
    if not _is_bool(value):
        raise ValueError(f"{name} must be True or False, got {shown(value)}")
    return bool(value)


def as_choice(value, name: str, choices) -> str:
    """Return ``value`` if it is one of ``choices``, else a ValueError listing them.

    >>> as_choice("dls", "method", ("newton", "dls"))
    'dls'
    """
    if not isinstance(value, str) or value not in choices:
        listed = ", ".join(repr(c) for c in choices)
        raise ValueError(f"{name} must be one of {listed}, got {shown(value)}")
    return value


def as_arm(value, name: str = "arm"):
    """Return ``value`` if it is an ``Arm``, else a ValueError naming ``name``.

    >>> as_arm("free")
    Traceback (most recent call last):
    ...
    ValueError: arm must be an Arm (basketbro_edu.Arm(...)), got 'free'
    """
    from .arm import Arm  # the arm module itself uses these checks

    if not isinstance(value, Arm):
        raise ValueError(f"{name} must be an Arm (basketbro_edu.Arm(...)), got {shown(value)}")
    return value
