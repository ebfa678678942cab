"""Notebook 07: cubic segment coefficients, the best null-space speed, and the velocity-limit scale of the first miss."""

from __future__ import annotations

from functools import cache

import numpy as np

from .. import court
from ..arm import DEFAULT_QDOT_MAX, Arm
from .core import NotYet, Wrong, answer_value, as_numbers, call, check_function, check_value, describe_input, \
    function_name, require_function, rng
from .registry import exercise


def segment_inputs(n=30):
    """(q0, qdot0, qf, qdotf, T): scalars and (4,) joint vectors, durations 0.1 to 3 s (T = 1 hides T's powers)."""
    generator = rng()
    inputs = []
    for k in range(n):
        shape = () if k % 2 else (4,)
        q0, qdot0, qf, qdotf = (generator.uniform(-2, 2, size=shape) for _ in range(4))
        T = float(generator.uniform(0.1, 3.0)) if k != 3 else 1.0
        inputs.append((q0, qdot0, qf, qdotf, T))
    return inputs


def cubic_reference(q0, qdot0, qf, qdotf, T):
    from ..splines import cubic

    return cubic(q0, qdot0, qf, qdotf, T).coefficients[:4]


def _unit_time(q0, qdot0, qf, qdotf, T):
    """The coefficients for T = 1 (the powers of T forgotten)."""
    return np.stack([q0 + 0 * qf, qdot0 + 0 * qf, 3 * (qf - q0) - 2 * qdot0 - qdotf, -2 * (qf - q0) + qdot0 + qdotf])


@exercise("cubic", notebook="07", title="the cubic segment's coefficients", points=2)
def check_cubic(marks, answer):
    fn = require_function(answer, "cubic_coefficients(q0, qdot0, qf, qdotf, T) -> (c0, c1, c2, c3)")
    name = function_name(fn)
    wrongs = (
        Wrong(_unit_time, "right only for T = 1 s: c2 has 1/T^2 and 1/T, c3 1/T^3 and 1/T^2, "
              "c2 = (3 (qf - q0) - (2 qdot0 + qdotf) T) / T^2"),
        Wrong(lambda *a: cubic_reference(*a)[::-1], "your coefficients are in reverse order: return (c0, c1, c2, c3), "
              "c_k multiplying tau^k"),
        Wrong(lambda *a: cubic_reference(*a) * np.reshape([1, 1, 1, -1], (4,) + (1,) * np.ndim(a[0])),
              "c3 has the wrong sign: c3 = (-2 (qf - q0) + (qdot0 + qdotf) T) / T^3"),
        Wrong(lambda q0, qdot0, qf, qdotf, T: cubic_reference(q0, qdotf, qf, qdot0, T), "the start and end "
              "velocities are swapped: c1 = qdot0, the velocity at tau = 0"),
    )
    for shape in ((4,), (4, 4)):
        inputs = [a for a in segment_inputs() if (4,) + np.shape(a[0]) == shape]
        show = lambda q0, qdot0, qf, qdotf, T: (f"q0 = {describe_input(q0)}, qdot0 = {describe_input(qdot0)}, "  # noqa: E731
                                                f"qf = {describe_input(qf)}, qdotf = {describe_input(qdotf)}, T = {T:.3g} s")
        labels = [f"c{k}" if len(shape) == 1 else f"c{k}[{j}]" for k in range(4) for j in range(shape[-1] if
                  len(shape) > 1 else 1)]
        if not check_function(marks, _stacked(fn, name), inputs, cubic_reference, labels=labels, shape=shape,
                              what=f"four coefficients, each shaped like q0 (stacked: {shape})", wrongs=wrongs,
                              show=show):
            return


def _stacked(fn, name):
    """The student's (c0, c1, c2, c3) as one array, so a tuple of arrays compares like the package's (4, ...)."""
    def stacked(*args):
        value = call(fn, *args)
        if isinstance(value, (tuple, list)) and len(value) == 4:
            return np.stack([np.asarray(c, dtype=float) + 0 * np.asarray(args[0], dtype=float) for c in value])
        return value
    stacked.__name__ = name
    return stacked


def null_speed_inputs(n=40):
    """(qdot, n, qdot_max): joint velocities, unit null vectors of the free arm at random q, limits scaled 0.5 to 2."""
    from ..ik import null_space

    arm = Arm()
    generator = rng()
    inputs = []
    for _ in range(n):
        q = generator.uniform(arm.q_min, arm.q_max)
        inputs.append((generator.normal(scale=4.0, size=4), null_space(arm, q),
                       DEFAULT_QDOT_MAX * generator.uniform(0.5, 2.0)))
    return inputs


def peak_ratio(qdot, n, qdot_max, s):
    return float(np.max(np.abs(qdot + s * n) / qdot_max))


@exercise("null_space_speed", notebook="07", title="the best null-space speed s", points=2)
def check_null_space_speed(marks, answer):
    fn = require_function(answer, "best_null_speed(qdot, n, qdot_max) -> s")
    from ..planner import null_space_speed

    name = function_name(fn)
    for qdot, n, qdot_max in null_speed_inputs():
        s = as_numbers(call(fn, qdot.copy(), n.copy(), qdot_max.copy()), (), name, "one number s")
        best = float(null_space_speed(qdot, n, qdot_max))
        got, want = peak_ratio(qdot, n, qdot_max, float(s)), peak_ratio(qdot, n, qdot_max, best)
        if got <= want * (1 + 1e-6) + 1e-12:
            continue
        where = f"for qdot = {describe_input(qdot)}, qdot_max = {describe_input(qdot_max)}"
        least_squares = -float(n @ qdot) / float(n @ n)
        unweighted = float(null_space_speed(qdot, n, np.ones(4)))
        if abs(float(s) - least_squares) < 1e-9:
            hint = ("that s = -(n . qdot) / (n . n) minimises the sum of squares |qdot + s n|^2: the limits bound "
                    "the largest ratio max_i |qdot_i + s n_i| / qdot_max_i, a different minimum")
        elif abs(float(s)) < 1e-12:
            hint = "s = 0 is the minimum-norm velocity J^+ v0 itself: move along n to lower the busiest joint"
        elif abs(peak_ratio(qdot, n, np.ones(4), float(s)) - peak_ratio(qdot, n, np.ones(4), unweighted)) < 1e-9:
            hint = ("you minimised max_i |qdot_i + s n_i| without dividing by the limits: joints have different "
                    "limits, so compare |qdot_i + s n_i| / qdot_max_i")
        else:
            hint = (f"your s = {float(s):.4g} gives a peak ratio of {got:.4f}; a better s gives {want:.4f}. The "
                    "optimum is where two joints' ratios are equal and as small as possible")
        marks.part(False, f"{where}: {hint}")
        return
    marks.part(True)


#: The scales of the velocity limits searched for the report's first miss, from the default limits down.
MISS_SCALES = tuple(np.round(np.arange(1.0, 0.895, -0.01), 2))


@cache
def first_miss_scale():
    """The largest scale in MISS_SCALES at which the report's throw (strategy "fixed") misses the default hoop."""
    from ..shot import simulate_shot

    for scale in MISS_SCALES:
        shot = simulate_shot(Arm(qdot_max=DEFAULT_QDOT_MAX * scale), court.DEFAULT_RELEASE, court.DEFAULT_HOOP,
                             strategy="fixed")
        if shot.outcome != "made":
            return float(scale)
    raise RuntimeError("the report's throw makes every scale from 1.0 down to 0.9")  # pragma: no cover


@exercise("first_miss", notebook="07", title="the velocity-limit scale of the report's first miss", points=1)
def check_first_miss(marks, answer):
    value = answer_value(answer, "a scale of the velocity limits, to 0.01")
    want = first_miss_scale()
    if not isinstance(value, (int, float, np.floating, np.integer)) or isinstance(value, bool):
        raise NotYet(f"give one number, the scale (e.g. 0.95), got {value!r}")
    check_value(marks, value, want, what="your scale", atol=0.005, rtol=0.0, wrongs=(
        (0.9, "0.9 is the first miss of section 2's coarse sweep; the question asks for the largest missing scale on "
         "a 0.01 grid between 1.0 and 0.9"),
        (want + 0.01, f"the report's throw still goes in at {want + 0.01:.2f}: look one step lower"),
        (100 * want, "give the scale as a fraction of the default limits (e.g. 0.95), not a percentage"),
    ))
