"""Inverse kinematics of the Basketbro arm: Newton-Raphson, damped least squares, the closed-form family.

The lesson in four parts.

1. **Reachability is geometry.** In the arm's plane the upper arm (length ``a = 1 + d``) and the lower arm
   (length 1) reach exactly the distances ``|a - 1| <= |p| <= a + 1`` from the shoulder. As ``a >= 1`` this is
   ``d <= |p| <= d + 2``, so over ``d`` in ``[d_min, d_max]`` the arm reaches ``d_min <= |p| <= d_max + 2``:
   a ball of radius 5 m for the free arm, 2 m with the prismatic joint locked. ``reachable`` and ``solve``
   decide "unreachable" from this, before any iteration.

2. **The closed form.** With ``rho = |p|`` the law of cosines gives the elbow,
   ``cos(elbow) = (rho**2 - a**2 - 1) / (2 a)``, and the tilt is the direction of the target in the arm's plane
   minus the angle the bent arm makes with its upper link, ``tilt = atan2(z, h) - atan2(sin elbow, a + cos elbow)``
   with ``h = hypot(x, y)``. Four branches follow: elbow up / down (the sign of the elbow), and the pan flip
   (``pan + pi`` with ``tilt -> pi - tilt`` and ``elbow -> -elbow``), which is the same physical pose reached with
   the upper arm swung over the top. For the free arm every ``d`` in ``[max(d_min, rho - 2), min(d_max, rho)]``
   works (``solutions`` returns the interval and the branches at any ``d``). On the pan axis (``x = y = 0``)
   the pan angle is free; we use ``arm.home[0]``. The closed form (and the fk check of its result) is written
   once against a namespace ``xp`` and runs on (N,) numpy arrays for many targets or on Python floats with
   the ``math`` module for one (``_Floats``): same formula, no per-call numpy overhead for a single target.

3. **Newton-Raphson and damped least squares.** Iterate ``q <- q + J_a^+ (p - fk(q))`` over the active joints,
   where for the free arm ``J^+ = J^T (J J^T)^-1`` (the minimum-norm step) and for the locked arm ``J_a`` is square
   and the same expression is ``J_a^-1``. Damped least squares (``method="dls"``) uses
   ``J^T (J J^T + lambda^2 I)^-1``, which stays finite at singular configurations. J is block diagonal in the
   arm's own frame (pan moves the tip sideways, the other joints in the plane), so the step is evaluated as
   ``e_side / r`` for pan and a 2 x 2 solve in the plane. One function (``_step``) takes the step for N
   configurations at once; ``solve`` calls it with N = 1, ``solve_many`` with all N.
   By default Newton starts at the closed-form solution nearest ``q0`` (home unless given) and only polishes it;
   ``start="q0"`` starts at ``q0`` itself, exactly as in the course report, and restarts once from the closed
   form if it stalls (half the iteration budget or a singular Jacobian).

4. **Redundancy.** The free arm has 4 joints for 3 coordinates: a one-dimensional null space spanned by
   ``n = (0, -cos elbow, a sin elbow, a + cos elbow) / |.|`` (``J n = 0`` for every q). A secondary task adds
   ``N g`` with ``N = I - J^+ J`` to each step; to first order it leaves the tip still.

Every returned q is inside the joint limits: revolute joints are wrapped into ``[q_min, q_min + 2 pi)`` (and
clamped for limits narrower than a full turn), ``d`` is clamped, and for the locked arm ``d`` is exactly 0.

>>> from basketbro_edu import Arm
>>> arm = Arm()
>>> result = solve(arm, [1.0, 2.0, 0.5])
>>> result.reason, bool(result.error < 1e-10)
('converged', True)
>>> solve(arm, [6.0, 0.0, 0.0]).reason
'unreachable'
>>> newton = solve(arm, [1.0, 2.0, 0.5], start="q0")   # plain Newton from home, as in the report
>>> newton.reason, newton.iterates.shape == (newton.iterations + 1, 4)
('converged', True)
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np

from ._checks import (JOINT_VECTOR, MAX_ITERATIONS, TOLERANCE_RANGE, as_arm, as_batch, as_choice, as_count, as_flag,
                      as_scalar, as_vector)
from .arm import LOWER_ARM, UPPER_ARM
from .results import IKResult

#: The methods ``solve`` accepts.
METHODS = ("newton", "dls")
#: Where Newton starts: the nearest closed-form solution (default) or q0 itself (as in the report).
STARTS = ("closed_form", "q0")
#: The values ``IKResult.reason`` takes.
REASONS = ("converged", "unreachable", "singular", "max_iterations")
#: Damping lambda of damped least squares, in m: the step is J^T (J J^T + lambda^2 I)^-1 e.
DLS_DAMPING = 0.02
#: Newton reports "singular" when a factor of det(J_a J_a^T) (the lever arm r of pan, or the 2 x 2 in-plane
#: determinant's square root) falls below this, in m.
SINGULAR_TOL = 1e-12
#: With a secondary task, the last iterations of the budget are plain Newton so the tip settles.
SETTLE_ITERATIONS = 3
#: The closed-form start keeps d this far (m) from an end of its interval where the arm is straight or folded.
END_MARGIN = 0.1
#: Branches closer than this (rad) are one solution: at the straight or folded arm the elbow from arccos is
#: only good to about sqrt(machine epsilon) (the tip to 1e-15 m), so "up" and "down" differ by ~1e-8 rad there.
DUPLICATE_TOL = 1e-7
#: For revolute limits narrower than a full turn, the closed form is searched at this many extensions d.
D_GRID = 65

_TWO_PI = 2.0 * np.pi
_REVOLUTE = np.array([0, 1, 3])


# -- results -----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class IKBatch:
    """The outcome of ``solve_many`` for N targets: ``q`` (N, 4), ``converged`` (N,) bool, ``error`` (N,) in m
    (|fk(q) - p|), ``iterations`` (N,) int, ``reason`` (N,) str, each one of ``REASONS``."""

    q: np.ndarray
    converged: np.ndarray
    error: np.ndarray
    iterations: np.ndarray
    reason: np.ndarray


_BRANCH_LABELS = ("elbow down", "elbow up", "flipped pan, elbow down", "flipped pan, elbow up")


@dataclass(frozen=True)
class SolutionFamily:
    """Every joint vector that puts the tip at ``target`` (m), in closed form.

    ``d_interval`` (lo, hi) in m is the set of extensions that reach the target (lo == hi == 0 when d is
    locked). ``at(d)`` returns the discrete branches at extension d as a (K, 4) array: elbow down / up and the
    pan flip of each, only those inside the joint limits, duplicates (elbow straight or folded) removed;
    ``labels_at(d)`` names them. ``configurations`` and ``labels`` are ``at(default_d)`` with ``default_d``
    the middle of ``d_interval``, the extension farthest from both the straight and the folded arm.
    An unreachable target has ``reachable`` False, an empty family and ``d_interval`` (nan, nan).

    >>> from basketbro_edu import Arm
    >>> family = solutions(Arm(lock_prismatic=True), [1.0, 0.0, 1.0])
    >>> family.labels
    ('elbow down', 'elbow up', 'flipped pan, elbow down', 'flipped pan, elbow up')
    >>> np.degrees(family.configurations[:2]).round(6) + 0.0
    array([[  0.,   0.,   0.,  90.],
           [  0.,  90.,   0., -90.]])
    """

    arm: object
    target: np.ndarray
    reachable: bool
    d_interval: tuple
    default_d: float
    configurations: np.ndarray
    labels: tuple

    def _branches(self, d):
        d = as_scalar(d, "d", "extension in metres")
        lo, hi = self.d_interval
        if not self.reachable:
            return np.empty((0, 4)), ()
        if not lo - 1e-12 <= d <= hi + 1e-12:
            raise ValueError(f"d must lie in the interval that reaches the target, [{lo}, {hi}] m, got {d!r}")
        d = min(max(d, lo), hi)
        branches, valid = _branch_angles(_Floats, _limits(self.arm), *self.target.tolist(), d)
        keep = [k for k in range(4) if valid is None or valid[k]]
        # Elbow straight or folded: "up" coincides with "down" (and their flips with each other).
        (_, tilt_down, elbow_down), (_, tilt_up, elbow_up) = branches[:2]
        twin = np.pi - (np.pi - np.array([tilt_down - tilt_up, elbow_down - elbow_up])) % _TWO_PI
        if np.all(np.abs(twin) < DUPLICATE_TOL):
            keep = [k for k in keep if k in (0, 2) or k - 1 not in keep]
        branches = np.array([(branches[k][0], branches[k][1], d, branches[k][2]) for k in keep])
        return branches.reshape(-1, 4), tuple(_BRANCH_LABELS[k] for k in keep)

    def at(self, d):
        """The branches at extension ``d`` (m) inside ``d_interval``: a (K, 4) array, K <= 4."""
        return self._branches(d)[0]

    def labels_at(self, d):
        """The names of the rows of ``at(d)``, e.g. "elbow up" or "flipped pan, elbow down"."""
        return self._branches(d)[1]


# -- geometry: joint limits, reachability, the closed form ---------------------------------------------------


class _Floats:
    """numpy's names for the ``math`` module's functions, so one formula runs on Python floats as well.

    The closed form and fk below are written once, against a namespace ``xp``: numpy for (N,) arrays of
    targets (``solve_many``), this class for the one target of ``solve``. numpy spends about a microsecond
    per call whatever the array size, so for a single target the ~100 calls of the closed form cost far
    more than the arithmetic; ``math`` does the same IEEE arithmetic in about 40 ns a call.
    """

    cos, sin, sqrt, hypot, arccos, arctan2 = math.cos, math.sin, math.sqrt, math.hypot, math.acos, math.atan2
    minimum, maximum = min, max

    @staticmethod
    def where(condition, if_true, if_false):
        return if_true if condition else if_false


class _Limits:
    """Per-arm constants for wrapping joint vectors into the limits, built once per arm (see ``_limits``).

    The solvers look them up once per call, so the iteration does no per-step work on the limits.
    """

    def __init__(self, arm):
        self.q_min, self.q_max, self.home_array = arm.q_min, arm.q_max, arm.home
        self.full_turns = bool(np.all(arm.q_max[_REVOLUTE] - arm.q_min[_REVOLUTE] >= _TWO_PI - 1e-12))
        # Revolute joints wrap with period 2 pi from q_min; d does not wrap (period inf) and is clamped.
        self.origin = arm.q_min.copy()
        self.period = np.array([_TWO_PI, _TWO_PI, np.inf, _TWO_PI])
        self.floor = np.array([-np.inf, -np.inf, arm.q_min[2], -np.inf])
        self.ceiling = arm.q_max.copy()
        # The extension's limits (m) and the shell of reachable distances d_min <= |p| <= d_max + 2 (part 1).
        self.d_min, self.d_max = float(arm.q_min[2]), float(arm.q_max[2])
        self.rho_min = UPPER_ARM + self.d_min - LOWER_ARM
        self.rho_max = UPPER_ARM + self.d_max + LOWER_ARM
        # As Python floats for the closed form: home (4,), and the limits of (pan, tilt, elbow).
        self.home = tuple(arm.home.tolist())
        self.branch_min = tuple(arm.q_min[_REVOLUTE].tolist())
        self.branch_max = tuple((arm.q_max[_REVOLUTE] + 1e-12).tolist())


_LIMITS = weakref.WeakKeyDictionary()


def _limits(arm):
    cached = _LIMITS.get(arm)
    if cached is None or cached.q_min is not arm.q_min or cached.q_max is not arm.q_max \
            or cached.home_array is not arm.home:
        cached = _LIMITS[arm] = _Limits(arm)
    return cached


def _wrap(arm, Q, L=None):
    """Joint vectors (N, 4) brought inside the limits: revolute joints wrapped into [q_min, q_min + 2 pi)
    (for ranges narrower than a full turn, then clamped to the circularly nearer limit); d clamped.
    ``L`` is ``_limits(arm)`` when the caller has it already."""
    L = _limits(arm) if L is None else L
    W = L.origin + (np.maximum(Q, L.floor) - L.origin) % L.period
    if L.full_turns:
        return np.minimum(W, L.ceiling)
    nearer_ceiling = W - L.ceiling < L.origin + L.period - W
    return np.where(W > L.ceiling, np.where(nearer_ceiling, L.ceiling, L.origin), W)


def _d_interval(xp, L, rho):
    """Extensions d (m) that reach distance rho: |a - 1| <= rho <= a + 1 with a = 1 + d, i.e. rho - 2 <= d <= rho."""
    lo = rho - UPPER_ARM - LOWER_ARM
    hi = rho + LOWER_ARM - UPPER_ARM
    return xp.maximum(lo, L.d_min), xp.minimum(hi, L.d_max)


def _branch_angles(xp, L, x, y, z, d):
    """The four closed-form branches for targets (x, y, z) (m) at extensions d (m) (module docstring, part 2).

    Columns are floats (xp = ``_Floats``) or (N,) arrays (xp = numpy). Returns ``(branches, valid)``:
    ``branches`` holds one (pan, tilt, elbow) per branch in the order of ``_BRANCH_LABELS``, each wrapped into
    [q_min, q_min + 2 pi); ``valid`` says per branch whether it is inside revolute limits narrower than a full
    turn (None when every branch is inside).
    """
    h = xp.hypot(x, y)
    a = UPPER_ARM + d
    # Law of cosines: rho^2 = a^2 + l^2 + 2 a l cos(elbow), l = LOWER_ARM.
    cos_elbow = (h * h + z * z - a * a - LOWER_ARM * LOWER_ARM) / (2.0 * LOWER_ARM * a)
    cos_elbow = xp.minimum(xp.maximum(cos_elbow, -1.0), 1.0)
    elbow = xp.arccos(cos_elbow)
    beta = xp.arctan2(LOWER_ARM * xp.sin(elbow), a + LOWER_ARM * cos_elbow)
    phi = xp.arctan2(z, h)
    pan = xp.where(h == 0.0, L.home[0], xp.arctan2(y, x))  # on the pan axis any pan works: use home's
    # Each angle wrapped into [q_min, q_min + 2 pi) once; the branches share them.
    pan_low, tilt_low, elbow_low = L.branch_min
    pan, flipped = _turn(pan, pan_low), _turn(pan + np.pi, pan_low)
    down, up = _turn(elbow, elbow_low), _turn(-elbow, elbow_low)
    branches = ((pan, _turn(phi - beta, tilt_low), down),  # elbow down
                (pan, _turn(phi + beta, tilt_low), up),  # elbow up
                (flipped, _turn(np.pi - phi + beta, tilt_low), up),  # the pan flips: tilt -> pi - tilt
                (flipped, _turn(np.pi - phi - beta, tilt_low), down))
    if L.full_turns:
        return branches, None
    high = L.branch_max
    return branches, [(pan <= high[0]) & (tilt <= high[1]) & (elbow <= high[2]) for pan, tilt, elbow in branches]


def _turn(angle, low):
    """An angle (rad) wrapped into [low, low + 2 pi)."""
    return low + (angle - low) % _TWO_PI


def _nearest(xp, arm, L, x, y, z, rho, q0):
    """The closed-form solution nearest q0 for targets (x, y, z) at distance rho: ``((pan, tilt, d, elbow),
    found)``, columns as floats (xp = ``_Floats``) or (N,) arrays (xp = numpy); q0 is (pan, tilt, d, elbow).

    d is q0's extension clamped into the reaching interval, kept ``END_MARGIN`` (or a quarter of the interval,
    if shorter) inside an end where the arm would be straight or folded; among the branches the one nearest
    q0 on the circle (largest sum of cos(q_i - q0_i) over pan, tilt, elbow) wins, the first on a tie.
    For revolute limits narrower than a full turn, ``D_GRID`` more extensions across the interval are tried
    too, and ``found`` is False where no branch lies inside the limits.
    """
    q0_pan, q0_tilt, q0_d, q0_elbow = q0
    if arm.lock_prismatic:
        candidates = [0.0]
    else:
        lo, hi = _d_interval(xp, L, rho)
        margin = xp.minimum(0.25 * (hi - lo), END_MARGIN)
        # Away from the straight end (d = rho - 2) and the folded end (d = rho), not from the limits.
        lo_seed = xp.maximum(rho - (UPPER_ARM + LOWER_ARM) + margin, L.d_min)
        hi_seed = xp.minimum(rho + (LOWER_ARM - UPPER_ARM) - margin, L.d_max)
        candidates = [xp.minimum(xp.maximum(q0_d, lo_seed), hi_seed)]
        if not L.full_turns:
            candidates += [lo + (hi - lo) * s for s in _D_STEPS]
    best_score = None
    for d in candidates:
        branches, valid = _branch_angles(xp, L, x, y, z, d)
        for k, (pan, tilt, elbow) in enumerate(branches):
            score = xp.cos(pan - q0_pan) + xp.cos(tilt - q0_tilt) + xp.cos(elbow - q0_elbow)
            if valid is not None:
                score = xp.where(valid[k], score, -np.inf)
            if best_score is None:
                best_score, best = score, (pan, tilt, d, elbow)
            else:
                better = score > best_score
                best_score = xp.where(better, score, best_score)
                best = (xp.where(better, pan, best[0]), xp.where(better, tilt, best[1]),
                        xp.where(better, d, best[2]), xp.where(better, elbow, best[3]))
    return best, best_score > -np.inf


_D_STEPS = np.linspace(0.0, 1.0, D_GRID).tolist()


def _nearest_solution(arm, P, Q0, rho):
    """``_nearest`` for targets P (N, 3) from starts Q0 (N, 4): ``(q (N, 4), found (N,))``."""
    (pan, tilt, d, elbow), found = _nearest(np, arm, _limits(arm), *P.T, rho, Q0.T)
    q = np.empty((P.shape[0], 4))
    q[:, 0], q[:, 1], q[:, 2], q[:, 3] = pan, tilt, d, elbow
    return q, found


#: Rounding allowance on the workspace boundary, m.
REACH_TOL = 1e-13


def _reachable(xp, arm, L, x, y, z):
    """Reachability and the distance rho (m) of targets (x, y, z): floats (xp = ``_Floats``) or (N,) arrays."""
    rho = xp.sqrt(x * x + y * y + z * z)
    # A target computed as fk of a boundary pose (elbow straight, d at a limit) can land a few ulps outside:
    # REACH_TOL absorbs that rounding, far below the 1e-10 m the solver promises.
    inside = (rho >= L.rho_min - REACH_TOL) & (rho <= L.rho_max + REACH_TOL)
    if not L.full_turns:
        inside = inside & _nearest(xp, arm, L, x, y, z, rho, L.home)[1]
    return inside, rho


def _closest_reachable(xp, arm, L, x, y, z, rho, q0):
    """For unreachable targets: the closed-form pose whose tip is the workspace point nearest the target.

    The target is moved along its ray from the shoulder onto the nearest workspace sphere (radius
    ``rho_max`` or ``rho_min``), so |fk(q) - p| is how far outside the workspace p lies. Where no branch fits
    revolute limits narrower than a full turn, q0 is kept. Floats (xp = ``_Floats``) or (N,) arrays.
    """
    rho_near = xp.minimum(xp.maximum(rho, L.rho_min), L.rho_max)
    scale = rho_near / xp.maximum(rho, 1e-300)
    x_near = xp.where(rho > 0.0, x * scale, rho_near)  # a target at the shoulder: the ray along +x
    (pan, tilt, d, elbow), found = _nearest(xp, arm, L, x_near, y * scale, z * scale, rho_near, q0)
    if found is None:
        return pan, tilt, d, elbow
    return tuple(xp.where(found, a, b) for a, b in zip((pan, tilt, d, elbow), q0))


def _reachable_rows(arm, P):
    """Reachability (N,) bool and the distances rho (N,) in m for targets P (N, 3)."""
    return _reachable(np, arm, _limits(arm), *P.T)


def reachable(arm, p):
    """Exactly whether the tip can reach p (m) within the joint limits: (3,) -> bool, (N, 3) -> (N,) bool.

    The test is ``d_min <= |p| <= d_max + 2`` (module docstring, part 1). For revolute limits narrower than a
    full turn it also requires a closed-form branch inside the limits, searched on a grid of ``D_GRID``
    extensions (exact for the locked arm, whose d is fixed).

    >>> from basketbro_edu import Arm
    >>> reachable(Arm(), [0.0, 0.0, 5.0]), reachable(Arm(lock_prismatic=True), [0.0, 0.0, 2.5])
    (True, False)
    >>> reachable(Arm(), [[1.0, 0.0, 0.0], [6.0, 0.0, 0.0]])
    array([ True, False])
    """
    P, single = as_batch(p, "p", 3, "target position in metres")
    inside = _reachable_rows(arm, P)[0]
    return bool(inside[0]) if single else inside


def solutions(arm, p):
    """The closed-form solution family of target p (m), a ``SolutionFamily`` (module docstring, part 2).

    >>> from basketbro_edu import Arm
    >>> family = solutions(Arm(), [0.0, 3.0, 0.0])
    >>> family.d_interval, family.default_d
    ((1.0, 3.0), 2.0)
    >>> family.at(3.0).round(6) + 0.0          # folded: elbow up and down coincide
    array([[ 1.570796,  0.      ,  3.      , -3.141593],
           [-1.570796, -3.141593,  3.      , -3.141593]])
    >>> family.labels_at(3.0)
    ('elbow down', 'flipped pan, elbow down')
    """
    target = as_vector(p, "p", 3, "target position in metres")
    L = _limits(arm)
    inside, rho = _reachable(_Floats, arm, L, *target.tolist())
    if not inside:
        empty = np.empty((0, 4))
        return SolutionFamily(arm, target, False, (np.nan, np.nan), np.nan, empty, ())
    lo, hi = _d_interval(_Floats, L, rho)
    family = SolutionFamily(arm, target, True, (lo, hi), 0.5 * (lo + hi), None, ())
    configurations, labels = family._branches(family.default_d)
    object.__setattr__(family, "configurations", configurations)
    object.__setattr__(family, "labels", labels)
    return family


# -- the iteration ---------------------------------------------------------------------------------------------


def _tip_error(xp, q, p):
    """Forward kinematics in the arm's own frame and the tip error there, for q = (pan, tilt, d, elbow) and
    p = (x, y, z): floats (xp = ``_Floats``) or (N,) arrays (xp = numpy, e.g. ``Q.T`` and ``P.T``).

    Returns the pieces the step needs: sines and cosines, the reach r and height z of the tip, and the
    error (radial, sideways, vertical) in m, with its norm.
    """
    pan, tilt, d, elbow = q
    a = UPPER_ARM + d
    c_pan, s_pan = xp.cos(pan), xp.sin(pan)
    c_t, s_t = xp.cos(tilt), xp.sin(tilt)
    c_te, s_te = xp.cos(tilt + elbow), xp.sin(tilt + elbow)
    r = a * c_t + LOWER_ARM * c_te
    z = a * s_t + LOWER_ARM * s_te
    x, y, pz = p
    e_rad = c_pan * x + s_pan * y - r
    e_side = c_pan * y - s_pan * x
    e_z = pz - z
    norm = xp.sqrt(e_rad * e_rad + e_side * e_side + e_z * e_z)
    return (a, c_t, s_t, c_te, s_te, r, z), (e_rad, e_side, e_z), norm


def _plane_step(parts, e_rad, e_z, w_d, lam2):
    """The in-plane part of J_a^T (J_a J_a^T + lam2 I)^-1 e for (tilt, d, elbow).

    In the plane J is B = [[-z, cos t, -l sin(t+e)], [r, sin t, l cos(t+e)]]; ``w_d`` (0.0 or 1.0) drops the d
    column when d is locked or frozen at a limit. Returns (dtilt, dd, delbow, det) with det = det(B B^T + lam2).
    """
    a, c_t, s_t, c_te, s_te, r, z = parts
    l = LOWER_ARM
    minus_z = -z
    wc, ws = w_d * c_t, w_d * s_t  # the d column, (cos t, sin t), or 0
    ls, lc = (l * l) * s_te, (l * l) * c_te
    # M = B B^T (+ lam2 I), a symmetric 2 x 2 per row.
    m11 = z * z + wc * c_t + ls * s_te
    m12 = minus_z * r + wc * s_t - ls * c_te
    m22 = r * r + ws * s_t + lc * c_te
    if lam2:
        m11 += lam2
        m22 += lam2
    det = m11 * m22 - m12 * m12
    safe = det + (det <= 0.0)  # det, or 1 where J is singular (the caller reports those rows)
    y1 = (m22 * e_rad - m12 * e_z) / safe
    y2 = (m11 * e_z - m12 * e_rad) / safe
    return minus_z * y1 + r * y2, wc * y1 + ws * y2, l * (-s_te * y1 + c_te * y2), det


def _step(arm, Q, parts, error, lam2, L):
    """One Newton (lam2 = 0) or damped-least-squares step for every row of Q (N, 4).

    Returns ``(dq (N, 4), singular (N,) or None)`` (None for damped least squares, which never is).
    J is block diagonal in the arm's frame: pan alone moves the tip sideways (lever arm r), the other joints
    move it in the plane, so J_a^+ e is e_side / r for pan and a 2 x 2 solve in the plane (``_plane_step``).
    If the step would push d past a limit, d moves to the limit and the other joints solve for what is left
    (d frozen, like the locked arm). ``L`` is ``_limits(arm)``.
    """
    e_rad, e_side, e_z = error
    r = parts[5]
    n = Q.shape[0]
    dtilt, dd, delbow, det = _plane_step(parts, e_rad, e_z, 0.0 if arm.lock_prismatic else 1.0, lam2)
    dq = np.empty((n, 4))
    lever = r * r + lam2 if lam2 else r * r
    dq[:, 0] = r * e_side / (lever + (lever <= 0.0))  # 0 on the pan axis (r = 0), where pan does not move the tip
    dq[:, 1], dq[:, 2], dq[:, 3] = dtilt, dd, delbow
    singular = (np.abs(r) < SINGULAR_TOL) | (det < SINGULAR_TOL**2) if lam2 == 0.0 else None
    if not arm.lock_prismatic:
        d_new = Q[:, 2] + dd
        out = (d_new < L.d_min) | (d_new > L.d_max)
        n_out = np.count_nonzero(out)
        if n_out:
            k = slice(None) if n_out == n else np.flatnonzero(out)
            sub = parts if n_out == n else tuple(v[k] for v in parts)
            dd_k = np.minimum(np.maximum(d_new[k], L.d_min), L.d_max) - Q[k, 2]
            # What is left once d has moved to its limit: e - J_d dd, J_d = (cos t, sin t) in the plane.
            rest = _plane_step(sub, e_rad[k] - sub[1] * dd_k, e_z[k] - sub[2] * dd_k, 0.0, lam2)
            dq[k, 1], dq[k, 2], dq[k, 3] = rest[0], dd_k, rest[2]
            if singular is not None:
                singular[k] |= rest[3] < SINGULAR_TOL**2
    return dq, singular


def _null_vectors(Q):
    """Unit null vectors of the free arm's J for Q (N, 4): n = (0, -cos e, a sin e, a + cos e) / |.|.

    From the 3 x 3 minors of J (the generalised cross product of its rows); independent of pan and tilt, and
    never zero because a + cos e > 0 unless the arm is folded at d = 0, where n = (0, 1, 0, 0).
    """
    a = UPPER_ARM + Q[:, 2]
    c_e, s_e = np.cos(Q[:, 3]), np.sin(Q[:, 3])
    n = np.stack([np.zeros_like(a), -LOWER_ARM * c_e, a * s_e, a + LOWER_ARM * c_e], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def _secondary_step(arm, q, dq, secondary):
    """The null-space motion N g for one configuration, shortened so d stays inside its limits."""
    g = secondary(q.copy())
    try:
        g = np.asarray(g, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"secondary must return a finite (4,) joint-space gradient, got {g!r}") from None
    if g.shape != (4,) or not np.all(np.isfinite(g)):
        raise ValueError(f"secondary must return a finite (4,) joint-space gradient, got {g!r}")
    n = _null_vectors(q[None])[0]
    s = n * (n @ g)
    d_next = q[2] + dq[2]
    if s[2] != 0.0:
        room = (arm.q_max[2] if s[2] > 0.0 else arm.q_min[2]) - d_next
        s *= min(max(room / s[2], 0.0), 1.0)
    return s


# Reason codes inside the iteration: indices into REASONS, turned into strings once at the end.
_CONVERGED, _UNREACHABLE, _SINGULAR, _MAX_ITERATIONS = range(len(REASONS))
_REASON_NAMES = np.array(REASONS)


def _iterate(arm, P, Q, *, lam2, tol, max_iter, restart, secondary=None, record=False):
    """Newton / DLS for all rows of P (N, 3) from Q (N, 4). Returns q, error, iterations, reason, iterates.

    ``reason`` holds codes, indices into ``REASONS``; ``iterates`` (with ``record``, for N = 1) the path.
    A row stops when its error is below tol (and, with a secondary task, its null-space step too), when it
    hits a singular Jacobian (Newton only) or at max_iter. With ``restart`` a row that is singular or has not
    converged after half the budget jumps once to the closed-form solution nearest its start (one iteration).
    Every row still running at pass k has taken k steps, so a row stopping there has ``iterations = k``;
    the loop works on the running rows only and writes a row back when it stops.
    """
    n = P.shape[0]
    parts, e, norm = _tip_error(np, Q.T, P.T)
    Q = Q.copy()
    if secondary is None and np.count_nonzero(norm < tol) == n:
        # A closed-form start is usually already within tol: one fk evaluation and done.
        return Q, norm, np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int8), Q[:1].copy()
    L = _limits(arm)
    error = norm.copy()
    iterations = np.zeros(n, dtype=np.int64)
    reason = np.full(n, _MAX_ITERATIONS, dtype=np.int8)
    path = np.empty((max_iter + 1, 4)) if record else None
    # The running rows: their indices into the outputs, their targets, iterates, starts, whether restarted.
    rows, P_run, Q_run, start, restarted = np.arange(n), P, Q.copy(), Q.copy(), np.zeros(n, dtype=bool)
    for k in range(max_iter + 1):
        if record:
            path[k] = Q_run[0]
        if k:
            parts, e, norm = _tip_error(np, Q_run.T, P_run.T)
        done = tip_done = norm < tol
        if k == max_iter:
            stop, singular, dq = np.ones(rows.size, dtype=bool), None, None
        else:
            dq, singular = _step(arm, Q_run, parts, e, lam2, L)
            if secondary is not None and k < max_iter - SETTLE_ITERATIONS:
                s = _secondary_step(arm, Q_run[0], dq[0], secondary)
                done = tip_done & (np.sqrt(s @ s) < tol)
                dq[0] += s
            if singular is not None:
                singular &= ~done
            if restart and (k + 1 >= max_iter // 2 or (singular is not None and np.count_nonzero(singular))):
                jump = ~tip_done & ~restarted
                if k + 1 < max_iter // 2:
                    jump &= singular
                if np.count_nonzero(jump):
                    j = np.flatnonzero(jump)
                    rho = np.sqrt(np.einsum("ij,ij->i", P_run[j], P_run[j]))
                    Q_run[j] = _nearest_solution(arm, P_run[j], start[j], rho)[0]
                    restarted[j] = True
                    dq[j] = 0.0
                    singular = singular & ~jump if singular is not None else None
            stop = done | singular if singular is not None else done
        n_stop = np.count_nonzero(stop)
        if n_stop:
            i = rows[stop]
            Q[i], error[i], iterations[i] = Q_run[stop], norm[stop], k
            code = np.where(done[stop], _CONVERGED, _MAX_ITERATIONS)
            if singular is not None:
                code[singular[stop]] = _SINGULAR
            reason[i] = code
            if n_stop == rows.size:
                break
            keep = ~stop
            rows, P_run, Q_run, start, restarted = rows[keep], P_run[keep], Q_run[keep], start[keep], restarted[keep]
            dq = dq[keep]
        Q_run = _wrap(arm, Q_run + dq, L)
    return Q, error, iterations, reason, (path[: iterations[0] + 1].copy() if record else None)


# -- the public solvers ---------------------------------------------------------------------------------------


def _options(arm, method, tol, max_iter, start):
    as_choice(method, "method", METHODS)
    as_choice(start, "start", STARTS)
    tol = as_scalar(tol, "tol", "tolerance in metres", low=TOLERANCE_RANGE[0], high=TOLERANCE_RANGE[1])
    max_iter = as_count(max_iter, "max_iter", "iterations", 1, MAX_ITERATIONS)
    return (0.0 if method == "newton" else DLS_DAMPING**2), tol, max_iter


def _starts(arm, q0, n):
    """q0 as n joint vectors (n, 4) inside the limits: home by default, a (4,) for every target, or (n, 4)."""
    if q0 is None:
        return arm.home[None] if n == 1 else np.tile(arm.home, (n, 1))
    Q0, _ = as_batch(q0, "q0", 4, JOINT_VECTOR)
    if Q0.shape[0] == 1:
        Q0 = np.repeat(Q0, n, axis=0)
    elif Q0.shape[0] != n:
        raise ValueError(f"q0 must be a (4,) or (N, 4) joint vector with N = {n}, got {Q0.shape}")
    return _wrap(arm, Q0)


def _start(arm, P, q0, rho, start, reach):
    """Start configurations (N, 4) and q0 itself (home by default): q0, or the closed-form solution nearest it."""
    Q0 = _starts(arm, q0, P.shape[0])
    n_reach = np.count_nonzero(reach)
    if start == "q0" or n_reach == 0:
        return Q0, Q0
    if n_reach == reach.size:
        return _nearest_solution(arm, P, Q0, rho)[0], Q0
    seeded = Q0.copy()
    seeded[reach] = _nearest_solution(arm, P[reach], Q0[reach], rho[reach])[0]
    return seeded, Q0


def solve(arm, p, q0=None, *, method="newton", tol=1e-10, max_iter=100, secondary=None, start="closed_form",
          restart=True):
    """Solve fk(q) = p for one target p (m); returns an ``IKResult`` (module docstring, parts 1 to 4).

    Parameters
    ----------
    p: target tip position (3,) in m.
    q0: start configuration (4,), home by default; with ``start="closed_form"`` Newton starts at the
        closed-form solution nearest q0 (d clamped into the reaching interval, then the nearest branch).
    method: "newton" (pseudo-inverse, inverse for the locked arm) or "dls" (damped least squares).
    tol: tip error in m below which the solve has converged, in [1e-16, 1]; max_iter: iteration budget,
        a whole number in [1, 10000] (so the work is bounded).
    secondary: None, ``toward_home(arm)``, ``avoid_singularities(arm)`` or any callable q -> (4,) gradient;
        projected into the null space of J. Free arm only: the locked arm has no null space (ValueError).
        The solve then also waits for the null-space step to fall below tol (best effort within max_iter;
        the last ``SETTLE_ITERATIONS`` are plain Newton so the tip settles).
    start: "closed_form" (default) or "q0" (Newton from q0 itself, as in the course report).
    restart: True or False: restart once from the closed form when Newton stalls (see ``_iterate``).

    ``iterates`` has shape (iterations + 1, 4): the start and every iterate (a restart counts as one).

    >>> from basketbro_edu import Arm
    >>> arm = Arm()
    >>> plain = solve(arm, [2.5, 0.0, 0.5])
    >>> homeward = solve(arm, [2.5, 0.0, 0.5], secondary=toward_home(arm))
    >>> bool(np.linalg.norm(homeward.q - arm.home) < np.linalg.norm(plain.q - arm.home)), homeward.reason
    (True, 'converged')
    """
    p = as_vector(p, "p", 3, "target position in metres")
    lam2, tol, max_iter = _options(arm, method, tol, max_iter, start)
    restart = as_flag(restart, "restart")
    if secondary is not None:
        if not callable(secondary):
            raise ValueError(f"secondary must be None or a callable q -> (4,) gradient, got {secondary!r}")
        if arm.lock_prismatic:
            raise ValueError("secondary needs the free arm: with d locked, 3 joints meet 3 task coordinates and "
                             "there is no null space to move in")
    # One target: the closed form and the check of its tip error run on Python floats (see _Floats).
    L = _limits(arm)
    target = p.tolist()
    q_start = L.home if q0 is None else tuple(_starts(arm, q0, 1)[0].tolist())
    inside, rho = _reachable(_Floats, arm, L, *target)
    if not inside:
        q = np.array(_closest_reachable(_Floats, arm, L, *target, rho, q_start), dtype=np.float64)
        error = float(np.linalg.norm(arm.fk(q) - p))
        return IKResult(q, False, 0, error, "unreachable", q[None].copy())
    if start == "closed_form":
        q_start = _nearest(_Floats, arm, L, *target, rho, q_start)[0]
    if secondary is None:
        error = _tip_error(_Floats, q_start, target)[2]
        if error < tol:  # the usual case for the closed-form start: done without iterating
            q = np.array(q_start)
            return IKResult(q, True, 0, error, "converged", q[None].copy())
    Q, error, iterations, reason, path = _iterate(arm, p[None], np.array([q_start]), lam2=lam2, tol=tol,
                                                  max_iter=max_iter, restart=restart, secondary=secondary,
                                                  record=True)
    code = int(reason[0])
    return IKResult(Q[0], code == _CONVERGED, int(iterations[0]), float(error[0]), REASONS[code], path)


def solve_many(arm, points, q0=None, *, method="newton", tol=1e-10, max_iter=100, start="closed_form",
               restart=True):
    """``solve`` for N targets at once, points (N, 3) in m (or (3,)); returns an ``IKBatch``.

    The same step as ``solve`` on stacked arrays. q0 is None (home), (4,) for every target or (N, 4).
    Unreachable rows get the pose nearest the target (its ``error`` is how far outside the workspace the
    target lies), with reason "unreachable" and 0 iterations.

    >>> from basketbro_edu import Arm
    >>> batch = solve_many(Arm(), [[1.0, 2.0, 0.5], [0.0, 0.0, 6.0]])
    >>> batch.reason.tolist(), batch.iterations.tolist()
    (['converged', 'unreachable'], [0, 0])
    """
    P, _ = as_batch(points, "points", 3, "target positions in metres")
    lam2, tol, max_iter = _options(arm, method, tol, max_iter, start)
    restart = as_flag(restart, "restart")
    reach, rho = _reachable_rows(arm, P)
    Q = _start(arm, P, q0, rho, start, reach)[0].copy()
    n = P.shape[0]
    error = np.zeros(n)
    iterations = np.zeros(n, dtype=np.int64)
    reason = np.full(n, _UNREACHABLE, dtype=np.int8)
    out = np.flatnonzero(~reach)
    if out.size:
        near = _closest_reachable(np, arm, _limits(arm), *P[out].T, rho[out], Q[out].T)
        Q[out] = np.column_stack(np.broadcast_arrays(*near))
        error[out] = np.linalg.norm(arm.fk(Q[out]) - P[out], axis=-1)
    if out.size < n:
        k = np.flatnonzero(reach)
        Q[k], error[k], iterations[k], reason[k], _ = _iterate(arm, P[k], Q[k], lam2=lam2, tol=tol,
                                                               max_iter=max_iter, restart=restart)
    return IKBatch(Q, reason == _CONVERGED, error, iterations, _REASON_NAMES[reason])


# -- redundancy: the null space and secondary tasks -------------------------------------------------------------


def null_space(arm, q):
    """Unit vector (4,) spanning the null space of the free arm's J at q (J n = 0); None for the locked arm.

    n = (0, -cos elbow, a sin elbow, a + cos elbow) / |.| with a = 1 + d: the self-motion folds the elbow
    while d and tilt compensate, the tip and pan staying still. The sign makes the elbow component >= 0.
    On the pan axis (r = 0) J has rank 2 and this is one of two null directions (the other is pan).

    >>> from basketbro_edu import Arm
    >>> null_space(Arm(), [0.0, 0.0, 0.0, np.pi / 2]).round(6) + 0.0
    array([0.      , 0.      , 0.707107, 0.707107])
    >>> null_space(Arm(lock_prismatic=True), [0.0, 0.0, 0.0, 1.0]) is None
    True
    """
    arm = as_arm(arm)
    Q, single = as_batch(q, "q", 4, JOINT_VECTOR)
    if arm.lock_prismatic:
        return None
    n = _null_vectors(Q)
    return n[0] if single else n


def null_space_projector(arm, q):
    """N = I - J_a^+ J_a (4, 4) (or (N, 4, 4)), the projector onto joint motions that leave the tip still.

    For the free arm off the pan axis N = n n^T with n = ``null_space(arm, q)``; for the locked arm J_a is
    invertible (away from singular sets) and N = 0: there is no null space (the d row and column are 0).

    >>> from basketbro_edu import Arm
    >>> bool(np.allclose(null_space_projector(Arm(lock_prismatic=True), [0.0, -1.0, 0.0, 1.0]), 0.0))
    True
    """
    arm = as_arm(arm)
    Q, single = as_batch(q, "q", 4, JOINT_VECTOR)
    Ja = arm.active_jacobian(Q)
    projector = np.zeros((Q.shape[0], 4, 4))
    active = arm.active
    projector[:, active[:, None], active] = np.eye(active.size) - np.linalg.pinv(Ja) @ Ja
    return projector[0] if single else projector


#: Largest gain a secondary task accepts (dimensionless, per iteration).
MAX_GAIN = 10.0


def _check_gain(gain):
    return as_scalar(gain, "gain", "gain (dimensionless, per iteration)", positive=True, high=MAX_GAIN)


def toward_home(arm, gain=0.5):
    """Secondary task: the gradient of -gain/2 |q - home|^2, i.e. q -> gain (home - q), per joint unit.

    In the null space it pulls the solution toward home along the self-motion without moving the tip.
    ``gain`` is positive, at most ``MAX_GAIN`` (10).

    >>> from basketbro_edu import Arm
    >>> toward_home(Arm(), gain=0.5)(np.zeros(4)).round(6) + 0.0
    array([ 0.      , -0.523599,  0.      ,  0.523599])
    """
    arm = as_arm(arm)
    gain = _check_gain(gain)
    home = arm.home.copy()

    def gradient(q):
        return gain * (home - np.asarray(q, dtype=np.float64))

    return gradient


def manipulability_gradient(arm, q):
    """Gradient (4,) of the free arm's manipulability w = sqrt(det(J J^T)) at q, analytic.

    From the block structure of J: det(J J^T) = r^2 S with S = (a + cos e)^2 + a^2 sin^2 e + cos^2 e (the sum
    of the squared 2 x 2 minors of the in-plane block, Cauchy-Binet), so w = |r| sqrt(S) with
    dr/dtilt = -z, dr/dd = cos t, dr/delbow = -sin(t + e), dS/dd = 2 (a + cos e) + 2 a sin^2 e,
    dS/delbow = -2 a sin e - 4 sin e cos e + 2 a^2 sin e cos e. The tests check it against finite differences.
    """
    as_arm(arm)
    pan, tilt, d, elbow = as_vector(q, "q", 4, JOINT_VECTOR)
    a = UPPER_ARM + d
    c_e, s_e = np.cos(elbow), np.sin(elbow)
    r = a * np.cos(tilt) + np.cos(tilt + elbow)
    z = a * np.sin(tilt) + np.sin(tilt + elbow)
    S = (a + c_e) ** 2 + a * a * s_e * s_e + c_e * c_e
    sqrt_S = np.sqrt(S)
    dr = np.array([0.0, -z, np.cos(tilt), -np.sin(tilt + elbow)])
    dS = np.array([0.0, 0.0, 2.0 * (a + c_e) + 2.0 * a * s_e * s_e,
                   -2.0 * a * s_e - 4.0 * s_e * c_e + 2.0 * a * a * s_e * c_e])
    return np.sign(r) * sqrt_S * dr + np.abs(r) * dS / (2.0 * sqrt_S)


def avoid_singularities(arm, gain=0.1):
    """Secondary task: gradient ascent of the manipulability, q -> gain * grad w(q) (``manipulability_gradient``).

    In the null space it moves the solution away from singular configurations without moving the tip.

    >>> from basketbro_edu import Arm
    >>> arm = Arm()
    >>> plain = solve(arm, [0.5, 0.0, 1.2])
    >>> lifted = solve(arm, [0.5, 0.0, 1.2], secondary=avoid_singularities(arm))
    >>> bool(arm.manipulability(lifted.q) > arm.manipulability(plain.q))
    True
    """
    arm = as_arm(arm)
    gain = _check_gain(gain)

    def gradient(q):
        return gain * manipulability_gradient(arm, q)

    return gradient
