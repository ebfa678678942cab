"""Notebook 02: one Newton-Raphson step, and the order of convergence measured from the iterates."""

from __future__ import annotations

import math

import numpy as np

from ..arm import JOINT_NAMES, Arm
from .core import NotYet, Wrong, call, check_function, function_name, require_function, rng
from .registry import exercise

#: Errors at or below this are rounding noise, not convergence: the order is measured above it.
NOISE = 1e-12
#: The target of notebook 02, section 1 (m).
TARGET = np.array([1.0, 2.0, 0.5])


def regular_inputs(n=30):
    """(arm, q, p) with q away from every singular set and p = fk of another random q: a Newton step is defined."""
    arm = Arm()
    generator = rng()
    inputs = []
    while len(inputs) < n:
        q, q_target = generator.uniform(arm.q_min, arm.q_max, size=(2, 4))
        if arm.min_singular_value(q) > 0.05:
            inputs.append((arm, q, arm.fk(q_target)))
    return inputs


def newton_reference(arm, q, p):
    """q + J^+ (p - fk(q)), the free arm's Newton step (J^+ = J^T (J J^T)^-1, the minimum-norm solution)."""
    return q + np.linalg.pinv(arm.jacobian(q)) @ (p - arm.fk(q))


def _show(arm, q, p):
    return f"q = ({', '.join(f'{v:.4g}' for v in q)}), p = ({', '.join(f'{v:.4g}' for v in p)})"


@exercise("newton_step", notebook="02", title="one Newton-Raphson step", points=2)
def check_newton_step(marks, answer):
    fn = require_function(answer, "newton_step(arm, q, p) -> the next q (4,)")
    step = lambda arm, q, p: np.linalg.pinv(arm.jacobian(q)) @ (p - arm.fk(q))  # noqa: E731
    wrongs = (
        Wrong(lambda arm, q, p: q + arm.jacobian(q).T @ (p - arm.fk(q)), "you stepped by J^T e: the transpose "
              "points downhill but is not Newton's step; use the pseudo-inverse J^+ = J^T (J J^T)^-1 "
              "(np.linalg.pinv(J))"),
        Wrong(lambda arm, q, p: q - step(arm, q, p), "the step goes the wrong way: the error is e = p - fk(q) "
              "(target minus where the tip is) and q moves by +J^+ e"),
        Wrong(step, "you returned the step dq = J^+ e: return the next configuration q + dq"),
        Wrong(lambda arm, q, p: q + np.linalg.pinv(arm.jacobian(q)) @ (p - arm.fk(q)) / np.linalg.norm(p - arm.fk(q)),
              "you normalised the error: Newton uses e = p - fk(q) itself, so the step shrinks as the error does"),
    )
    check_function(marks, fn, regular_inputs(), newton_reference, labels=[f"q_next[{j}] ({n})" for j, n in
                   enumerate(JOINT_NAMES)], shape=(4,), what="the next joint vector (4,)", wrongs=wrongs,
                   show=_show)


def order_reference(errors):
    """The order p from the last three errors above NOISE: e_(k+1) = C e_k^p gives
    p = log(e_(k+1) / e_k) / log(e_k / e_(k-1))."""
    e = [float(x) for x in errors if float(x) > NOISE]
    if len(e) < 3:
        raise ValueError("need three errors above 1e-12")
    return math.log(e[-1] / e[-2]) / math.log(e[-2] / e[-3])


def _sequence(order, e0, C, n=8):
    errors = [e0]
    while len(errors) < n and errors[-1] > 1e-9:
        errors.append(C * errors[-1] ** order)
    errors.append(0.0)  # converged to rounding: the last error carries no information
    return errors


def order_inputs():
    """Error sequences of known order (linear, superlinear, quadratic, cubic) and the real Newton run of notebook 02."""
    arm = Arm()
    run = arm.ik(TARGET, arm.home, start="q0", restart=False)
    newton = np.linalg.norm(arm.fk(run.iterates) - TARGET, axis=1)
    return [
        ("a quadratic sequence", _sequence(2.0, 0.3, 0.8)),
        ("a linear sequence (ratio 0.5)", _sequence(1.0, 0.5, 0.5, n=30)),
        ("a superlinear sequence (order 1.618)", _sequence(1.618, 0.2, 1.0)),
        ("a cubic sequence", _sequence(3.0, 0.3, 2.0)),
        ("the Newton run of section 1", list(newton)),
    ]


@exercise("convergence_order", notebook="02", title="the order of convergence from the iterates", points=2)
def check_convergence_order(marks, answer):
    fn = require_function(answer, "convergence_order(errors) -> the order p")
    name = function_name(fn)
    for label, errors in order_inputs():
        want = order_reference(errors)
        got = call(fn, list(errors))
        try:
            got = float(got)
        except (TypeError, ValueError):
            raise NotYet(f"{name} returned {got!r}; it should return one number, the order p") from None
        if not math.isfinite(got):
            raise NotYet(f"{name} returned {got} for {label}: drop the errors at rounding level (below 1e-12, "
                         f"the last one here is 0) before taking logarithms")
        if abs(got - want) <= 0.05:
            marks.part(True)
            continue
        e = [x for x in errors if x > NOISE]
        if abs(got - e[-1] / e[-2]) < 1e-9:
            hint = "you returned the ratio e_(k+1) / e_k: that is the rate of linear convergence, not the order"
        elif abs(got * want - 1) < 0.05:
            hint = "you have the reciprocal: the order is log(e_(k+1) / e_k) / log(e_k / e_(k-1))"
        elif abs(got - math.log(e[-1]) / math.log(e[-2])) < 1e-9:
            hint = ("log(e_(k+1)) / log(e_k) assumes the constant C = 1 in e_(k+1) = C e_k^p; divide consecutive "
                    "errors first so that C cancels")
        else:
            hint = (f"for {label} you give {got:.4g}: use the last three errors above 1e-12 in "
                    f"p = log(e_(k+1) / e_k) / log(e_k / e_(k-1))")
        marks.part(False, hint)
