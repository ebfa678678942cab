"""Notebook 03: the closed-form solution family (the d interval, one branch at a given d) and a null-space vector."""

from __future__ import annotations

import numpy as np

from ..arm import D_MAX, Arm
from .core import Wrong, as_numbers, call, check_function, close, describe_input, function_name, \
    require_function, rng
from .registry import exercise


def targets(n=40):
    """Reachable targets of the free arm: uniform directions at distances 0.2 to 4.9 m, plus the ends of the ranges."""
    generator = rng()
    directions = generator.normal(size=(n, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    distances = generator.uniform(0.2, 4.9, size=n)
    edges = np.array([[1.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.8, 0.0, 1.2], [4.5, 0.0, 1.55], [0.3, -0.2, 0.1]])
    return np.vstack([directions * distances[:, None], edges])


@exercise("d_interval", notebook="03", title="the interval of extensions that reach a target", points=2)
def check_d_interval(marks, answer):
    fn = require_function(answer, "d_interval(p) -> (d_lo, d_hi) in m")
    arm = Arm()
    rho = lambda p: float(np.linalg.norm(p))  # noqa: E731
    wrongs = (
        Wrong(lambda p: (rho(p) - 2.0, rho(p)), "right for far targets only: the extension cannot be negative, "
              "so d_lo = max(0, |p| - 2)"),
        Wrong(lambda p: (max(0.0, rho(p) - 2.0), rho(p)), "right for near targets only: d cannot exceed its limit "
              f"of {D_MAX:g} m, so d_hi = min({D_MAX:g}, |p|)"),
        Wrong(lambda p: (rho(p) - 2.0, min(D_MAX, rho(p))), "d_lo can be negative in yours: the extension starts at "
              "0, so d_lo = max(0, |p| - 2)"),
        Wrong(lambda p: tuple(reversed(arm.ik_solutions(p).d_interval)), "you return (d_hi, d_lo): give the "
              "lower end first"),
        Wrong(lambda p: (max(0.0, rho(p) - 1.0), min(D_MAX, rho(p) + 1.0)), "the upper arm is 1 + d long and the "
              "forearm 1 m: they reach exactly |1 + d - 1| <= |p| <= 1 + d + 1, i.e. d <= |p| <= d + 2"),
    )
    check_function(marks, fn, [(p,) for p in targets()], lambda p: arm.ik_solutions(p).d_interval,
                   labels=("d_lo", "d_hi"), shape=(2,), what="(d_lo, d_hi) in m", wrongs=wrongs, atol=1e-9)


@exercise("closed_form", notebook="03", title="one branch of the family, in closed form", points=2)
def check_closed_form(marks, answer):
    fn = require_function(answer, "closed_form(p, d) -> q (4,) with fk(q) = p and q[2] = d")
    arm = Arm()
    name = function_name(fn)
    cases = []
    for p in targets(20):
        lo, hi = arm.ik_solutions(p).d_interval
        cases += [(p, float(d)) for d in np.linspace(lo, hi, 3)[[1]]] + [(p, float(lo))]
    for p, d in cases:
        q = as_numbers(call(fn, p.copy(), d), (4,), name, "a joint vector (4,)")
        where = f"at p = {describe_input(p)}, d = {d:.4g}"
        if abs(q[2] - d) > 1e-9:
            marks.part(False, f"{where} your q[2] is {q[2]:.4g}: the extension must be the d you were given")
            return
        tip = arm.fk(q)
        if close(tip, p, 0.0, 1e-8):
            continue
        reach, wanted = np.linalg.norm(tip), np.linalg.norm(p)
        if abs(reach - wanted) > 1e-8:
            hint = (f"{where} your tip is {reach:.4g} m from the shoulder instead of {wanted:.4g} m, so the elbow "
                    "is wrong. The law of cosines gives cos(elbow) = (|p|^2 - a^2 - 1) / (2 a) with a = 1 + d; "
                    "the elbow is the angle between the two links' directions (0 = straight), not the triangle's "
                    "inner angle")
        elif abs(np.hypot(*tip[:2]) - np.hypot(*p[:2])) < 1e-8 and abs(tip[2] - p[2]) < 1e-8:
            hint = (f"{where} the reach and height are right but the direction is not: the pan is "
                    "atan2(y, x), the direction of the target seen from above")
        else:
            hint = (f"{where} the distance is right but the tip points the wrong way: the tilt is the direction "
                    "of the target in the arm's plane, atan2(z, hypot(x, y)), minus the angle the bent arm makes "
                    "with its upper link, atan2(sin(elbow), a + cos(elbow))")
        marks.part(False, hint)
        return
    marks.part(True)


def regular_q(n=40):
    """Joint vectors of the free arm off the pan axis (r > 0.1 m), where the null space is one-dimensional."""
    arm = Arm()
    Q = rng().uniform(arm.q_min, arm.q_max, size=(4 * n, 4))
    Q = Q[np.hypot(*arm.fk(Q)[:, :2].T) > 0.1][:n]
    return [(q,) for q in Q]


@exercise("null_vector", notebook="03", title="a null-space vector n(q) with J n = 0", points=2)
def check_null_vector(marks, answer):
    fn = require_function(answer, "null_vector(q) -> n (4,) with J(q) n = 0")
    from ..ik import null_space

    arm = Arm()
    name = function_name(fn)
    for (q,) in regular_q():
        n = as_numbers(call(fn, q.copy()), (4,), name, "a joint-space vector (4,)")
        where = f"at q = {describe_input(q)}"
        size = np.linalg.norm(n)
        if size < 1e-9:
            marks.part(False, f"{where} your n is the zero vector: J 0 = 0 always, so it says nothing. Give a "
                       "non-zero direction (the notebook's n has length 1)")
            return
        motion = arm.jacobian(q) @ (n / size)
        if np.linalg.norm(motion) > 1e-8:
            c, s = np.cos(q[3]), np.sin(q[3])
            unit = n / size
            with_a_1 = np.array([0.0, -c, s, 1.0 + c]) / np.linalg.norm([-c, s, 1.0 + c])
            if abs(unit[0]) > 1e-6:
                hint = "your n moves the pan: the pan turns the tip sideways and nothing else can undo it, so n_pan = 0"
            elif abs(abs(unit @ with_a_1) - 1.0) < 1e-9:
                hint = "right only at d = 0: use a = 1 + d, the upper arm's length, in n = (0, -cos e, a sin e, a + cos e)"
            else:
                hint = ("J n should be 0 but the tip moves by " + describe_input(motion) + " m per unit of n. The "
                        "generalised cross product of J's rows (its 3 x 3 minors with alternating signs) is a null "
                        "vector")
            marks.part(False, f"{where}: {hint}")
            return
        reference = null_space(arm, q)
        if not close(abs(reference @ (n / size)), 1.0, 0.0, 1e-8):  # pragma: no cover - one-dimensional null space
            marks.part(False, f"{where} your n is not parallel to the null space of J")
            return
    marks.part(True)
