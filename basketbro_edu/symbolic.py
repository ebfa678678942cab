"""The arm and the ballistics derived by sympy, step by step, for the notebooks to show.

Nothing here is typed in as a final formula. The arm is a chain of homogeneous transforms, one per joint,
multiplied out by sympy::

    T(q) = Rz(theta_pan) Ry(-theta_tilt) Tx(1 + d) Ry(-theta_elbow) Tx(1)                 (1)

Tilt and elbow turn about the arm's horizontal axis in the sense that *raises* the arm: a positive rotation
about +y would lower the x axis (it maps x to (cos, 0, -sin)), so both are rotations about -y, written
``Ry(-angle)``. The tip is the translation column of (1); its Jacobian comes from ``Matrix.jacobian``.

The singular sets come from factoring. For the free arm, Cauchy-Binet writes det(J J^T) as the sum of the
squared 3x3 minors of J; the minor without the pan column vanishes (tilt, d and elbow all move the tip in
the arm's vertical plane) and the other three share the factor ``r``, the horizontal reach::

    det(J J^T) = r^2 [(1 + d + cos e)^2 + (1 + d)^2 sin^2 e + cos^2 e]                  (2)
    r = (1 + d) cos(theta_tilt) + cos(theta_tilt + theta_elbow),   e = theta_elbow

For the locked arm (d = 0, columns pan, tilt, elbow) the Jacobian is square and::

    det(J_active) = -r sin(theta_elbow)                                                   (3)

The ballistics start from the report's release velocity ``v0(t) = (d - g t^2 / 2) / t`` with
``d = p_hoop - p_rel``, ``g = (0, 0, -g)``, ``L = |d|``, ``D`` the horizontal part of ``d`` and ``dz`` its
height. sympy minimises ``|v0(t)|^2``, keeps the positive real root and finds::

    t* = sqrt(2 L / g)            v*^2 = g (L + dz)                                        (4)
    launch angle = pi/4 + alpha/2 (alpha = atan2(dz, D))      v0 . v(t*) = 0              (5)
    entry angle beta(t) = atan((g t^2 / 2 - dz) / D)                                       (6)

Every builder is cached (``functools.cache``): the first call does the sympy work (about a second or
two for the arm, well under a second for the ballistics), later calls are free. Importing this module
builds no expression. The ``*_function`` helpers lambdify the results, so a notebook can put the sympy
numbers next to ``Arm.fk`` and ``basketbro_edu.ballistics``.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cache
from typing import NamedTuple

import numpy as np
import sympy as sp

from ._checks import JOINT_VECTOR, as_batch, as_flag, as_positions, shown


# -- the arm ---------------------------------------------------------------------------------------------


class NamedTransform(NamedTuple):
    """One factor of the chain (1): a readable name and its 4x4 homogeneous transform."""

    name: str
    matrix: sp.Matrix


@dataclass(frozen=True)
class SingularFactor:
    """One factor of det(J J^T) (free arm) or det(J_active) (locked arm), named.

    ``expr`` is a sympy expression in the joint symbols, ``name`` a short label and ``meaning`` a sentence
    saying what the arm is doing where the factor vanishes.
    """

    expr: sp.Expr
    name: str
    meaning: str

    def evaluate(self, q):
        """The factor's value at q: (4,) -> float, (N, 4) -> (N,).

        >>> tip_on_axis = singular_sets()[0]
        >>> round(tip_on_axis.evaluate([0.0, np.pi / 2, 0.0, 0.0]), 12) + 0.0   # arm straight up
        0.0
        """
        return joint_function(self.expr)(q)


def symbols():
    """The joint symbols ``(theta_pan, theta_tilt, d, theta_elbow)``, real, in the order of q.

    >>> symbols()
    (theta_pan, theta_tilt, d, theta_elbow)
    """
    return sp.symbols("theta_pan theta_tilt d theta_elbow", real=True)


def _rz(angle):
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def _ry(angle):
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1]])


def _tx(length):
    T = sp.eye(4)
    T[0, 3] = length
    return T


def chain():
    """The factors of equation (1), base to tip, as a list of ``NamedTransform(name, matrix)`` pairs.

    >>> [factor.name for factor in chain()]
    ['Rz(theta_pan)', 'Ry(-theta_tilt)', 'Tx(1 + d)', 'Ry(-theta_elbow)', 'Tx(1)']
    >>> chain()[1].matrix[:3, 0].T   # tilt turns x up: a positive tilt raises the upper arm
    Matrix([[cos(theta_tilt), 0, sin(theta_tilt)]])
    """
    pan, tilt, d, elbow = symbols()
    return [
        NamedTransform("Rz(theta_pan)", _rz(pan)),
        NamedTransform("Ry(-theta_tilt)", _ry(-tilt)),
        NamedTransform("Tx(1 + d)", _tx(1 + d)),
        NamedTransform("Ry(-theta_elbow)", _ry(-elbow)),
        NamedTransform("Tx(1)", _tx(1)),
    ]


@cache
def transform_expr():
    """The tip frame T(q) of equation (1): the chain multiplied out, each entry trig-simplified (4x4)."""
    T = sp.eye(4)
    for factor in chain():
        T = T * factor.matrix
    return T.applyfunc(sp.trigsimp)


@cache
def fk_expr():
    """The tip position p(q) in metres, the translation column of T(q) (3x1 Matrix).

    >>> pan, tilt, d, elbow = symbols()
    >>> fk_expr()[2]
    d*sin(theta_tilt) + sin(theta_tilt) + sin(theta_elbow + theta_tilt)
    """
    return transform_expr()[:3, 3].applyfunc(sp.simplify)


@cache
def jacobian_expr():
    """J(q) = dp/dq by ``Matrix.jacobian`` (3x4), columns in the order of q."""
    return fk_expr().jacobian(sp.Matrix(symbols()))


@cache
def _reach_expr(lock_prismatic):
    pan, _, d, _ = symbols()
    r = sp.trigsimp((_rz(-pan)[:3, :3] * fk_expr())[0])
    return r.subs(d, 0) if lock_prismatic else r


def reach_expr(lock_prismatic=False):
    """The horizontal reach r(q) (m): the tip's coordinate along the arm's plane, (Rz(-pan) p)[0].

    With ``lock_prismatic`` d is set to 0.

    >>> reach_expr(lock_prismatic=True)
    cos(theta_tilt) + cos(theta_elbow + theta_tilt)
    """
    return _reach_expr(as_flag(lock_prismatic, "lock_prismatic"))


@cache
def jacobian_minors():
    """The four 3x3 minors of J, keyed by the names of their three columns, each trig-simplified and factored.

    Their squares add up to det(J J^T) (Cauchy-Binet), equation (2). The minor without the pan column is 0.

    >>> jacobian_minors()[("theta_tilt", "d", "theta_elbow")]
    0
    """
    names = tuple(str(s) for s in symbols())
    J = jacobian_expr()
    return {
        # Factoring first pulls out the pan lever arm r; trigsimp then closes each cofactor (fast, exact).
        tuple(names[j] for j in columns): sp.factor(sp.trigsimp(sp.factor(J[:, list(columns)].det())))
        for columns in itertools.combinations(range(4), 3)
    }


@cache
def locked_jacobian_det_expr():
    """det(J_active) for the locked arm: columns pan, tilt, elbow at d = 0, factored; equation (3).

    >>> locked_jacobian_det_expr()
    -(cos(theta_tilt) + cos(theta_elbow + theta_tilt))*sin(theta_elbow)
    """
    d = symbols()[2]
    return sp.factor(jacobian_minors()[("theta_pan", "theta_tilt", "theta_elbow")].subs(d, 0))


def _free_arm_factors():
    """(r, S) with det(J J^T) = r^2 S: r the common factor of the minors, S the sum of their squared cofactors."""
    minors = [m for m in jacobian_minors().values() if m != 0]
    r = sp.gcd(sp.gcd(minors[0], minors[1]), minors[2])
    return r, sp.Add(*[sp.factor(sp.cancel(m / r)) ** 2 for m in minors])


@cache
def _manipulability_squared_expr(lock_prismatic):
    if lock_prismatic:
        return locked_jacobian_det_expr() ** 2
    r, rest = _free_arm_factors()
    return r**2 * rest


def manipulability_squared_expr(lock_prismatic=False):
    """det(J J^T) over the active joints: equation (2) (free arm) or det(J_active)^2 (locked arm).

    The square of ``Arm.manipulability``; factored, so each factor can be read off.
    """
    return _manipulability_squared_expr(as_flag(lock_prismatic, "lock_prismatic"))


_TIP_ON_AXIS = (
    "tip on the pan axis",
    "r = 0: the tip is on the vertical pan axis, so turning the pan does not move it and no joint can move "
    "the tip out of the arm's vertical plane (J loses the direction normal to that plane).",
)
_ELBOW_IN_LINE = (
    "elbow straight or folded",
    "sin(theta_elbow) = 0: the forearm is in line with the upper arm, straight (theta_elbow = 0, the tip on "
    "the 2 m workspace sphere) or folded back (theta_elbow = +-pi, the tip at the shoulder); tilt and elbow "
    "then both move the tip perpendicular to the arm, so it cannot move along the arm.",
)
_COLLAPSED_UPPER_ARM = (
    "collapsed upper arm (outside the limits)",
    "(1 + d + cos e)^2 + (1 + d)^2 sin^2 e + cos^2 e, the squared planar minors of the columns tilt, d, elbow: "
    "all three vanish together only at d = -1 m with theta_elbow = +-pi/2 (an upper arm of zero length), "
    "which d >= 0 excludes; on d in [0, 3] m the sum is at least 1. In its vertical plane the free arm always "
    "moves the tip both ways, so its only singular set is the pan axis.",
)


def singular_sets(lock_prismatic=False):
    """The factors of det(J J^T) (free arm) or det(J_active) (locked arm), each named and explained.

    Returns a list of ``SingularFactor``; the constant factor and multiplicities are dropped (a singular
    set is where some factor vanishes).

    >>> [factor.name for factor in singular_sets()]
    ['tip on the pan axis', 'collapsed upper arm (outside the limits)']
    >>> [factor.name for factor in singular_sets(lock_prismatic=True)]
    ['tip on the pan axis', 'elbow straight or folded']
    """
    return list(_singular_factors(as_flag(lock_prismatic, "lock_prismatic")))


@cache
def _singular_factors(lock_prismatic):
    elbow = symbols()[3]
    r = reach_expr(lock_prismatic)
    if lock_prismatic:
        _, factors = sp.factor_list(locked_jacobian_det_expr())
    else:
        r_free, rest = _free_arm_factors()
        factors = [(r_free, 2), (rest, 1)]
    named = []
    for factor, _ in factors:
        if sp.expand(factor - r) == 0 or sp.expand(factor + r) == 0:
            named.append(SingularFactor(r, *_TIP_ON_AXIS))
        elif factor == sp.sin(elbow):
            named.append(SingularFactor(factor, *_ELBOW_IN_LINE))
        elif not lock_prismatic:
            named.append(SingularFactor(factor, *_COLLAPSED_UPPER_ARM))
        else:
            raise RuntimeError(f"det(J_active) has an unnamed factor {factor}")
    # The pan axis first: it is the singular set both arms share.
    return tuple(sorted(named, key=lambda factor: factor.name != _TIP_ON_AXIS[0]))


@cache
def _numeric(exprs):
    """A numpy function Q (N, 4) -> (N, len(exprs)) for expressions in the joint symbols."""
    f = sp.lambdify(symbols(), list(exprs), "numpy")

    def evaluate(Q):
        return np.stack(np.broadcast_arrays(*f(*Q.T), Q[:, 0]), axis=-1)[:, : len(exprs)].astype(float)

    return evaluate


def _as_expr(expr):
    """A sympy expression, as the lambdifying functions need."""
    if not isinstance(expr, sp.Basic):
        raise ValueError(f"expr must be a sympy expression (from this module's *_expr functions), got {shown(expr)}")
    return expr


@cache
def _joint_function(expr):
    f = _numeric((expr,))

    def evaluate(q):
        Q, single = as_batch(q, "q", 4, JOINT_VECTOR)
        value = f(Q)[:, 0]
        return float(value[0]) if single else value

    return evaluate


def joint_function(expr):
    """A sympy expression in the joint symbols, lambdified: q (4,) -> float, (N, 4) -> (N,).

    >>> manipulability_squared = joint_function(manipulability_squared_expr())
    >>> round(manipulability_squared([0.0, 0.0, 0.0, np.pi / 2]), 12)   # Arm().manipulability squared
    2.0
    """
    return _joint_function(_as_expr(expr))


@cache
def fk_function():
    """``fk_expr`` lambdified, called like ``Arm.fk``: (4,) -> (3,), (N, 4) -> (N, 3).

    >>> fk_function()([np.pi / 2, 0.0, 1.0, 0.0]).round(12) + 0.0
    array([0., 3., 0.])
    """
    f = _numeric(tuple(fk_expr()))

    def fk(q):
        Q, single = as_batch(q, "q", 4, JOINT_VECTOR)
        p = f(Q)
        return p[0] if single else p

    return fk


@cache
def jacobian_function():
    """``jacobian_expr`` lambdified, called like ``Arm.jacobian``: (4,) -> (3, 4), (N, 4) -> (N, 3, 4).

    >>> jacobian_function()([0.0, 0.0, 0.0, 0.0]).round(12) + 0.0
    array([[0., 0., 1., 0.],
           [2., 0., 0., 0.],
           [0., 2., 0., 1.]])
    """
    f = _numeric(tuple(jacobian_expr()))

    def jacobian(q):
        Q, single = as_batch(q, "q", 4, JOINT_VECTOR)
        J = f(Q).reshape(-1, 3, 4)
        return J[0] if single else J

    return jacobian


# -- the ballistics --------------------------------------------------------------------------------------


class BallisticSymbols(NamedTuple):
    """The symbols of equations (4) to (6): hoop minus release (dx, dy, dz) real; D (horizontal distance),
    L (straight-line distance), g, t (flight time) positive; alpha (elevation of the line of sight) real."""

    dx: sp.Symbol
    dy: sp.Symbol
    dz: sp.Symbol
    D: sp.Symbol
    L: sp.Symbol
    g: sp.Symbol
    t: sp.Symbol
    alpha: sp.Symbol


def ballistic_symbols():
    """The ``BallisticSymbols`` every ballistic expression here is written in.

    >>> ballistic_symbols().L.is_positive
    True
    """
    dx, dy, dz, alpha = sp.symbols("dx dy dz alpha", real=True)
    D, L, g, t = sp.symbols("D L g t", positive=True)
    return BallisticSymbols(dx, dy, dz, D, L, g, t, alpha)


def _velocities():
    """(v0(t), v(t)): the report's release velocity and the velocity on arrival at the hoop, v0 + g t."""
    s = ballistic_symbols()
    gravity = sp.Matrix([0, 0, -s.g])
    v0 = (sp.Matrix([s.dx, s.dy, s.dz]) - gravity * s.t**2 / 2) / s.t
    return v0, v0 + gravity * s.t


def _in_terms_of_L(expr):
    """Replace dx^2 + dy^2 + dz^2 by L^2 in an expression polynomial in dx."""
    s = ballistic_symbols()
    return sp.expand(sp.expand(expr).subs(s.dx**2, s.L**2 - s.dy**2 - s.dz**2))


@dataclass(frozen=True)
class MinSpeedDerivation:
    """The steps of the minimisation of |v0(t)|^2, for a notebook to display one by one.

    ``speed_squared`` |v0|^2 in dx, dy, dz; ``speed_squared_in_L`` the same with dx^2 + dy^2 + dz^2 = L^2;
    ``derivative`` d|v0|^2/dt; ``candidates`` the four roots of its numerator (the report's "four
    solutions"); ``kept_root`` the positive real one, t*; ``curvature`` d^2|v0|^2/dt^2 at t* (positive:
    a minimum).
    """

    speed_squared: sp.Expr
    speed_squared_in_L: sp.Expr
    derivative: sp.Expr
    candidates: tuple
    kept_root: sp.Expr
    curvature: sp.Expr


@cache
def min_speed_derivation():
    """Minimise |v0(t)|^2 over the flight time: differentiate, solve, keep the positive real root.

    >>> steps = min_speed_derivation()
    >>> steps.speed_squared_in_L
    L**2/t**2 + dz*g + g**2*t**2/4
    >>> len(steps.candidates), steps.kept_root
    (4, sqrt(2)*sqrt(L)/sqrt(g))
    """
    t = ballistic_symbols().t
    v0, _ = _velocities()
    speed_squared = sp.expand(v0.dot(v0))
    speed_squared_in_L = _in_terms_of_L(speed_squared)
    derivative = sp.diff(speed_squared_in_L, t)
    numerator, _ = sp.fraction(sp.together(derivative))
    candidates = tuple(sp.roots(sp.Poly(numerator, t)))
    kept = [root for root in candidates if root.is_positive]
    if len(kept) != 1:
        raise RuntimeError(f"expected exactly one positive real root, got {kept} from {candidates}")
    curvature = sp.simplify(sp.diff(speed_squared_in_L, t, 2).subs(t, kept[0]))
    return MinSpeedDerivation(speed_squared, speed_squared_in_L, derivative, candidates, kept[0], curvature)


@cache
def min_speed_flight_time_expr():
    """t* = sqrt(2 L / g) (s), equation (4), as derived by ``min_speed_derivation``.

    >>> min_speed_flight_time_expr()
    sqrt(2)*sqrt(L)/sqrt(g)
    """
    return sp.simplify(min_speed_derivation().kept_root)


@cache
def min_speed_squared_expr():
    """v*^2 = |v0(t*)|^2 = g (L + dz) (m^2/s^2), equation (4).

    >>> min_speed_squared_expr()
    g*(L + dz)
    """
    s = ballistic_symbols()
    return sp.factor(min_speed_derivation().speed_squared_in_L.subs(s.t, min_speed_flight_time_expr()))


@cache
def launch_tangent_expr():
    """tan(launch angle) of the minimum-speed shot: v0z / v0_horizontal = (dz + g t*^2 / 2) / D.

    >>> launch_tangent_expr()
    (L + dz)/D
    """
    s = ballistic_symbols()
    v0, _ = _velocities()
    # The horizontal speed is sqrt(dx^2 + dy^2) / t = D / t.
    return sp.simplify((v0[2] / (s.D / s.t)).subs(s.t, min_speed_flight_time_expr()))


@cache
def launch_angle_expr():
    """The minimum-speed launch angle (rad): pi/4 + alpha/2, equation (5).

    Proof: with dz = L sin(alpha), D = L cos(alpha) the tangent (L + dz) / D is
    (1 + sin alpha) / cos alpha; writing alpha = 2u and expanding, sympy shows it equals
    tan(pi/4 + alpha/2). Both angles lie in (0, pi/2) for alpha in (-pi/2, pi/2), where tan is one-to-one.

    >>> launch_angle_expr()
    alpha/2 + pi/4
    """
    s = ballistic_symbols()
    angle = sp.pi / 4 + s.alpha / 2
    tangent = launch_tangent_expr().subs({s.dz: s.L * sp.sin(s.alpha), s.D: s.L * sp.cos(s.alpha)})
    u = sp.Symbol("u", real=True)
    gap = sp.simplify(sp.expand_trig((sp.simplify(tangent) - sp.tan(angle)).subs(s.alpha, 2 * u)))
    if gap != 0:
        raise RuntimeError(f"tan(launch angle) - tan(pi/4 + alpha/2) did not simplify to 0 but to {gap}")
    return angle


@cache
def _arrival_dot_launch_expr(at_min_speed):
    s = ballistic_symbols()
    v0, v = _velocities()
    dot = _in_terms_of_L(v0.dot(v))
    return sp.simplify(dot.subs(s.t, min_speed_flight_time_expr())) if at_min_speed else dot


def arrival_dot_launch_expr(at_min_speed=True):
    """v0 . v(t), the dot product of launch and arrival velocities (m^2/s^2); 0 at t*, equation (5).

    With ``at_min_speed=False`` it is returned as a function of t: L^2/t^2 - g^2 t^2/4, which vanishes
    exactly at t* (the launch and arrival velocities are perpendicular only for the minimum-speed shot).

    >>> arrival_dot_launch_expr(at_min_speed=False)
    L**2/t**2 - g**2*t**2/4
    >>> arrival_dot_launch_expr()
    0
    """
    return _arrival_dot_launch_expr(as_flag(at_min_speed, "at_min_speed"))


@cache
def entry_angle_expr():
    """The descent angle below the horizontal at the hoop (rad) after a flight time t, equation (6).

    From the arrival velocity: beta = atan(-v_z / v_horizontal) with v_horizontal = D / t.

    >>> entry_angle_expr()
    atan((-dz + g*t**2/2)/D)
    """
    s = ballistic_symbols()
    _, v = _velocities()
    return sp.atan(sp.simplify(-v[2] / (s.D / s.t)))


@cache
def _ballistic_function(expr):
    return sp.lambdify(ballistic_symbols(), expr, "numpy")


def ballistic_function(expr):
    """Lambdify a ballistic expression over ``(dx, dy, dz, D, L, g, t, alpha)`` (numpy, broadcasting).

    >>> f = ballistic_function(min_speed_flight_time_expr())
    >>> round(float(f(3, 0, 4, 3, 5, 9.81, 1, 0)), 6)
    1.009638
    """
    return _ballistic_function(_as_expr(expr))


# -- the report's closed form ----------------------------------------------------------------------------

#: The report's printed flight time, character for character (h the hoop, r the release point).
REPORT_FLIGHT_TIME_PRINTED = (
    "t_opt ≈ 0.225762 sqrt(4h_z^2 - 8h_z r_z + 4h_z^2 + 4r_z^2 - 4r_z + 8h_x^2 - 16h_x r_x + 8r_x^2 "
    "+ 8h_y^2 - 16h_y r_y + 8r_y^2 + 1 - 2h_z + 2r_z + 1)"
)


def report_symbols():
    """The report's coordinates ``(hx, hy, hz, rx, ry, rz)`` (hoop, then release), real."""
    return sp.symbols("hx hy hz rx ry rz", real=True)


@cache
def report_flight_time_expr():
    """The report's printed t_opt, transcribed term by term and left unevaluated (15 terms, as printed).

    It is wrong: it depends on where the shot is, not only on hoop - release, and it adds squared metres
    (``8 h_x^2``) to pure numbers (``+ 1``), so it is not even dimensionally consistent. Compare
    ``min_speed_flight_time_expr``.
    """
    hx, hy, hz, rx, ry, rz = report_symbols()
    terms = [
        4 * hz**2, -8 * hz * rz, 4 * hz**2, 4 * rz**2, -4 * rz,
        8 * hx**2, -16 * hx * rx, 8 * rx**2,
        8 * hy**2, -16 * hy * ry, 8 * ry**2,
        sp.Integer(1), -2 * hz, 2 * rz, sp.Integer(1),
    ]  # fmt: skip
    return sp.Float("0.225762") * sp.sqrt(sp.Add(*terms, evaluate=False), evaluate=False)


@cache
def _report_numeric():
    return sp.lambdify(report_symbols(), report_flight_time_expr(), "numpy")


def report_flight_time(release, hoop):
    """The report's t_opt (its "s") for a release point and a hoop centre, (3,) -> float, (N, 3) -> (N,).

    Evaluated from ``report_flight_time_expr``. Its radicand is 8 (dx^2 + dy^2) plus a positive definite
    quadratic in (h_z, r_z) whose least value is 0.75 (at h_z = 0.5, r_z = 0.75), so it is always real.

    >>> round(report_flight_time([0.8, 0.0, 1.2], [4.5, 0.0, 1.55]), 3)   # t* = sqrt(2 L / g) is 0.870 s
    2.433
    """
    p_rel, single_rel = as_positions(release, "release")
    p_hoop, single_hoop = as_positions(getattr(hoop, "center", hoop), "hoop")
    if len(p_rel) != len(p_hoop) and 1 not in (len(p_rel), len(p_hoop)):
        raise ValueError(f"release and hoop must have the same number of rows (or one of them a single (3,) "
                         f"position), got {len(p_rel)} and {len(p_hoop)}")
    rel, hp = np.broadcast_arrays(p_rel, p_hoop)
    t = np.asarray(_report_numeric()(*hp.T, *rel.T), dtype=float)
    return float(t[0]) if single_rel and single_hoop else t
