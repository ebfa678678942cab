"""Notebook 01: forward kinematics p(q) and the Jacobian J(q), checked against ``Arm.fk`` and ``Arm.jacobian``."""

from __future__ import annotations

import numpy as np

from ..arm import JOINT_NAMES, Arm
from .core import Wrong, answer_value, as_numbers, check_function, close, direction_report, require_function, rng
from .registry import exercise

TIP_Q = np.array([0.0, np.pi / 2, 0.0, -np.pi / 2])
_AXES = ("p_x", "p_y", "p_z")
_REVOLUTE = np.array([1.0, 1.0, 0.0, 1.0])


def sample_q(n=50):
    """Fixed joint vectors: n uniform inside the limits, then edge cases (straight, home, d at its ends, +-pi)."""
    arm = Arm()
    random = rng().uniform(arm.q_min, arm.q_max, size=(n, 4))
    edges = np.array([[0.0, 0.0, 0.0, 0.0], arm.home, TIP_Q, [np.pi / 2, 0.0, 3.0, 0.0],
                      [-np.pi, np.pi, 3.0, -np.pi], [0.3, -1.2, 1.5, np.pi]])
    return [(q,) for q in np.vstack([random, edges])]


def _degrees(q):
    """The joint vector a student's code uses when it converts radians it was given as if they were degrees."""
    return np.where(_REVOLUTE == 1.0, np.radians(q), q)


def _flip(q, *, tilt=1.0, elbow=1.0, d=None, elbow_absolute=False):
    pan, t, dd, e = q
    return np.array([pan, tilt * t, dd if d is None else d, elbow * e - (t if elbow_absolute else 0.0)])


def fk_wrongs(fk):
    """Known wrong forward kinematics, each a model built from the right one and the hint it earns."""
    def planar(q):
        r_z = fk(np.array([0.0, *q[1:]]))
        return np.array([r_z[0], 0.0, r_z[2]])

    return (
        Wrong(lambda q: fk(q) * [1, 1, -1], "p_z has the opposite sign everywhere: a positive tilt must raise the arm. "
              "Ry(+theta) turns x toward -z, so the chain uses Ry(-theta_tilt) and Ry(-theta_elbow)"),
        Wrong(lambda q: fk(_flip(q, tilt=-1.0)), "the tilt turns the wrong way: use Ry(-theta_tilt), so that a "
              "positive tilt raises the upper arm (the elbow is right)"),
        Wrong(lambda q: fk(_flip(q, elbow=-1.0)), "the elbow turns the wrong way: use Ry(-theta_elbow), the same "
              "sense as the tilt (the tilt is right)"),
        Wrong(lambda q: fk(_degrees(q)), "you converted the angles as if they were degrees: q is in radians "
              "already (np.cos(tilt), not np.cos(np.radians(tilt)))"),
        Wrong(planar, "p_y is always 0 and p_x is the reach r: you forgot to turn the arm's plane by the pan, "
              "p = Rz(theta_pan) [r, 0, z]"),
        Wrong(lambda q: fk(q) * [1, -1, 1], "p_y has the opposite sign: Rz(theta_pan) turns +x toward +y "
              "(counter-clockwise seen from above), so y = r sin(theta_pan)"),
        Wrong(lambda q: fk(q)[[1, 0, 2]], "p_x and p_y are swapped: x = r cos(theta_pan), y = r sin(theta_pan)"),
        Wrong(lambda q: fk(_flip(q, d=0.0)), "right only at d = 0: the upper arm is 1 + d metres long"),
        Wrong(lambda q: fk(_flip(q, elbow_absolute=True)), "the elbow angle is relative to the upper arm: the "
              "forearm points at theta_tilt + theta_elbow, not at theta_elbow alone"),
    )


@exercise("fk", notebook="01", title="forward kinematics p(q)", points=3)
def check_fk(marks, answer):
    fn = require_function(answer, "my_fk(q) -> (3,) tip position in m")
    arm = Arm()
    check_function(marks, fn, sample_q(), arm.fk, labels=_AXES, shape=(3,), what="the tip (x, y, z) in metres",
                   wrongs=fk_wrongs(arm.fk))


def _finite_difference(fk, q, h=1e-6):
    return np.column_stack([(fk(q + h * e) - fk(q - h * e)) / (2 * h) for e in np.eye(4)])


def _no_pan(jacobian):
    def model(q):
        J = jacobian(q).copy()
        J[:, 0] = 0.0
        return J
    return model


def _planar(jacobian):
    def model(q):
        J = jacobian(np.array([0.0, *q[1:]]))  # at pan = 0 the rows are (radial, sideways, vertical)
        J[1] = 0.0
        return J
    return model


@exercise("jacobian", notebook="01", title="the 3x4 Jacobian J(q)", points=3)
def check_jacobian(marks, answer):
    fn = require_function(answer, "my_jacobian(q) -> (3, 4) matrix")
    arm = Arm()
    inputs = sample_q()
    labels = [f"J[{i}, {j}] (d{_AXES[i]}/d{JOINT_NAMES[j]})" for i in range(3) for j in range(4)]
    wrongs = (
        Wrong(_planar(arm.jacobian), "your J is the planar arm's (p_y row 0, no pan column): you forgot the pan. "
              "Turn the in-plane columns by Rz(theta_pan) and add the pan column (-r sin(pan), r cos(pan), 0)"),
        Wrong(_no_pan(arm.jacobian), "the theta_pan column is 0: you forgot the pan. It moves the tip sideways "
              "with lever arm r: dp/dtheta_pan = (-r sin(pan), r cos(pan), 0)"),
        Wrong(lambda q: arm.jacobian(q) * np.array([[1], [1], [-1]]), "the p_z row has the opposite sign: "
              "differentiate p_z of the chain with Ry(-theta_tilt) and Ry(-theta_elbow)"),
        Wrong(lambda q: arm.jacobian(_degrees(q)), "you converted the angles as if they were degrees: q is in "
              "radians already"),
        Wrong(lambda q: arm.jacobian(q) * np.where(_REVOLUTE == 1.0, np.pi / 180, 1.0), "your revolute columns are "
              "per degree: J is per radian (m/rad), so no pi/180 factor"),
        Wrong(lambda q: arm.jacobian(_flip(q, d=0.0)), "right only at d = 0: the upper arm is 1 + d long"),
    )
    if check_function(marks, fn, inputs, arm.jacobian, labels=labels, shape=(3, 4), what="the (3, 4) Jacobian",
                      wrongs=wrongs):
        return
    # Name the columns against central finite differences of fk, the definition of J.
    for (q,) in inputs:
        got = as_numbers(fn(q), (3, 4), "", "")
        fd = _finite_difference(arm.fk, q)
        wrong_columns = [j for j in range(4) if not close(got[:, j], fd[:, j], 1e-5, 1e-6)]
        if wrong_columns:
            permutation = _column_permutation(got, fd)
            if permutation is not None:
                order = ", ".join(JOINT_NAMES[j] for j in permutation)
                marks.messages.insert(0, f"your columns are J's in the order ({order}): the columns follow "
                                         f"q = (theta_pan, theta_tilt, d, theta_elbow)")
            j = wrong_columns[0]
            marks.note(f"column {j} is dp/d{JOINT_NAMES[j]}; at q = ({', '.join(f'{v:.4g}' for v in q)}) the "
                       f"central finite difference (fk(q + h e_{j}) - fk(q - h e_{j})) / 2h gives "
                       f"({', '.join(f'{v:.4g}' for v in fd[:, j])}), yours is "
                       f"({', '.join(f'{v:.4g}' for v in got[:, j])})")
            return


def _column_permutation(got, want):
    perm = []
    for j in range(got.shape[1]):
        match = [k for k in range(want.shape[1]) if close(got[:, j], want[:, k], 1e-5, 1e-6)]
        if not match:
            return None
        perm.append(match[0])
    return perm if perm != list(range(got.shape[1])) else None


@exercise("tip", notebook="01", title="the tip at q = (0, pi/2, 0, -pi/2), by hand", points=1)
def check_tip(marks, answer):
    value = as_numbers(answer_value(answer, "the tip position (x, y, z) in m"), (3,), "your tip", "(x, y, z) in m")
    want = Arm().fk(TIP_Q)
    if close(value, want, 1e-3, 1e-3):
        marks.part(True)
        return
    for wrong in fk_wrongs(Arm().fk):
        if close(value, wrong.model(TIP_Q), 1e-3, 1e-3):
            marks.part(False, wrong.hint)
            return
    marks.part(False, "; ".join(direction_report(value, want, _AXES, 1e-3)) + ". Draw it: the upper arm "
               "points straight up (tilt pi/2); the forearm turns by the elbow relative to it")
