"""Notebook 04: det J of the locked arm (checked symbolically with sympy), the damped least-squares step and its bound."""

from __future__ import annotations

import numpy as np

from .core import NotYet, Wrong, answer_value, check_function, check_value, require_function, rng
from .registry import exercise


def _as_expression(value):
    """The student's answer as a sympy expression in the package's joint symbols (matched by name)."""
    import sympy as sp

    from .. import symbolic

    names = {s.name: s for s in symbolic.symbols()}
    try:
        expr = sp.sympify(value, locals=names) if isinstance(value, str) else sp.sympify(value)
    except (sp.SympifyError, TypeError, SyntaxError) as error:
        raise NotYet(f"give a sympy expression in theta_pan, theta_tilt, d, theta_elbow, got {value!r} ({error})") \
            from None
    if isinstance(expr, sp.MatrixBase):
        raise NotYet("you gave a matrix: give its determinant, a single expression (sympy: M.det())")
    unknown = sorted(s.name for s in expr.free_symbols if s.name not in names)
    if unknown:
        raise NotYet(f"your expression uses {', '.join(unknown)}: write it in theta_pan, theta_tilt, d and theta_elbow "
                     "(symbolic.symbols())")
    # Symbols of the same name but other assumptions (sp.symbols("theta_tilt") without real=True) are the same joint.
    return expr.subs({s: names[s.name] for s in expr.free_symbols})


def _same(a, b) -> bool:
    import sympy as sp

    return sp.simplify(sp.expand_trig(a - b)) == 0


@exercise("locked_det", notebook="04", title="det J of the locked arm, symbolically", points=2)
def check_locked_det(marks, answer):
    from .. import symbolic

    expr = _as_expression(answer_value(answer, "det J_a of the locked arm, a sympy expression"))
    want = symbolic.locked_jacobian_det_expr()
    pan, _, d, _ = symbolic.symbols()
    if _same(expr, want):
        marks.part(True)
        return
    if d in expr.free_symbols and _same(expr.subs(d, 0), want):
        marks.part(False, "right for the arm with d free, evaluated at d = 0: the locked arm has d fixed at 0, "
                   "so substitute it (expr.subs(d, 0)) and the expression has no d")
    elif _same(expr, -want):
        marks.part(False, "the sign is flipped: take the columns in the order of q, (theta_pan, theta_tilt, "
                   "theta_elbow); swapping two columns flips the determinant's sign")
    elif _same(expr, want**2):
        marks.part(False, "that is det(J_a J_a^T) = det(J_a)^2: the locked arm's J_a is square (3 x 3), take its "
                   "determinant itself")
    elif pan in expr.free_symbols:
        marks.part(False, "your determinant depends on theta_pan: the pan only turns the whole arm about z, "
                   "which cannot change how singular it is. Check the pan column: (-r sin(pan), r cos(pan), 0)")
    else:
        marks.part(False, "not det J_a: take the columns theta_pan, theta_tilt and theta_elbow of "
                   "symbolic.jacobian_expr() with d = 0 and factor the determinant (sp.factor). It should vanish "
                   "when the tip is on the pan axis and when the elbow is straight or folded")


def dls_inputs(n=30):
    """(J, e, damping): Jacobians of the free and locked arm (regular and near-singular), errors, dampings."""
    from ..arm import Arm

    generator = rng()
    free, locked = Arm(), Arm(lock_prismatic=True)
    inputs = []
    for k in range(n):
        arm = free if k % 2 else locked
        q = generator.uniform(arm.q_min, arm.q_max)
        if k % 5 == 0:
            q[3] = 1e-4  # elbow almost straight: a near-singular J
        inputs.append((arm.active_jacobian(q), generator.normal(size=3), float(generator.choice([0.02, 0.1, 0.5]))))
    return inputs


def dls_reference(J, e, damping):
    """J^T (J J^T + lambda^2 I)^-1 e: the step of least |J dq - e|^2 + lambda^2 |dq|^2."""
    return J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(J.shape[0]), e)


@exercise("dls_step", notebook="04", title="the damped least-squares step", points=2)
def check_dls_step(marks, answer):
    fn = require_function(answer, "dls_step(J, e, damping) -> dq")
    wrongs = (
        Wrong(lambda J, e, lam: J.T @ np.linalg.solve(J @ J.T + lam * np.eye(J.shape[0]), e), "you added lambda to "
              "the diagonal: damped least squares adds lambda^2 (J J^T + lambda^2 I)"),
        Wrong(lambda J, e, lam: J.T @ e, "J^T e is the transpose step, with no inverse at all: "
              "dq = J^T (J J^T + lambda^2 I)^-1 e"),
        Wrong(lambda J, e, lam: np.linalg.pinv(J) @ e, "that is the undamped step J^+ e: add lambda^2 I to J J^T "
              "before inverting, or the step explodes near a singularity"),
        Wrong(lambda J, e, lam: J.T @ np.linalg.solve(J @ J.T - lam**2 * np.eye(J.shape[0]), e), "the damping "
              "has the wrong sign: + lambda^2 I keeps J J^T + lambda^2 I positive definite"),
    )
    labels = [f"dq[{k}]" for k in range(4)]
    show = lambda J, e, lam: f"J of shape {J.shape}, e = ({', '.join(f'{v:.3g}' for v in e)}), damping {lam:g}"  # noqa: E731
    # The free arm's J is 3 x 4 and the locked arm's 3 x 3: the step has one entry per column of J.
    for shape in ((3, 3), (3, 4)):
        inputs = [args for args in dls_inputs() if args[0].shape == shape]
        if not check_function(marks, fn, inputs, dls_reference, labels=labels, shape=(shape[1],),
                              what=f"the joint step dq ({shape[1]},)", wrongs=wrongs, show=show):
            return


@exercise("dls_bound", notebook="04", title="the largest DLS step per metre of error", points=1)
def check_dls_bound(marks, answer):
    from .. import ik

    value = answer_value(answer, "the largest |dq| / |e| for the package's damping, in rad (or m) per m")
    lam = ik.DLS_DAMPING
    # Along a singular direction sigma, the step is sigma / (sigma^2 + lambda^2) times the error: maximise over sigma.
    sigma = np.geomspace(1e-6, 1e3, 200_001)
    want = float(np.max(sigma / (sigma**2 + lam**2)))
    check_value(marks, value, want, what="your bound", rtol=1e-3, wrongs=(
        (1 / lam**2, "1 / lambda^2 is the gain of the damped inverse at sigma -> 0 before multiplying by J^T; the "
         "step along a singular direction is sigma / (sigma^2 + lambda^2): maximise that over sigma"),
        (1 / lam, "1 / lambda is the undamped gain 1 / sigma at sigma = lambda: the damped gain there is "
         "sigma / (sigma^2 + lambda^2), half of it"),
        (lam / 2, "you have lambda / 2; the bound is its reciprocal-like: maximise sigma / (sigma^2 + lambda^2) "
         "over sigma (at sigma = lambda)"),
    ))
