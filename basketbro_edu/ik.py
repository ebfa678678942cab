"""Inverse kinematics of the Basketbro arm: Newton-Raphson, damped least squares, the closed-form family.

The public way to solve is through the arm: ``arm.ik(p)``, ``arm.ik_many(points)``, ``arm.ik_solutions(p)``
and ``arm.reachable(p)``; this module holds the lesson behind them, in four parts, with the tunables a
student may change (``DLS_DAMPING``, ``SINGULAR_TOL``, ...). The batched fast path the solver runs lives in
``basketbro_edu._kernels``; ``newton_step`` and ``dls_step`` here write the same step plainly.

1. **Reachability is geometry.** In the arm's plane the upper arm (length ``a = 1 + d``) and the lower arm
   (length 1) reach exactly the distances ``|a - 1| <= |p| <= a + 1`` from the shoulder. As ``a >= 1`` this is
   ``d <= |p| <= d + 2``, so over ``d`` in ``[d_min, d_max]`` the arm reaches ``d_min <= |p| <= d_max + 2``:
   a ball of radius 5 m for the free arm, 2 m with the prismatic joint locked. With revolute limits narrower
   than a full turn the closed form of part 2 also has to fit them: each angle is a known function of d, so
   the extensions where it does are intervals solved exactly (below), intersected with the limits of d.
   ``arm.reachable`` and ``arm.ik`` decide "unreachable" from this, before any iteration, and agree on
   every target: ``arm.ik`` converges exactly where ``arm.reachable`` is True.

2. **The closed form.** With ``rho = |p|`` the law of cosines gives the elbow,
   ``cos(elbow) = (rho**2 - a**2 - 1) / (2 a)``, and the tilt is the direction of the target in the arm's plane
   minus the angle the bent arm makes with its upper link, ``tilt = atan2(z, h) - atan2(sin elbow, a + cos elbow)``
   with ``h = hypot(x, y)``. Four branches follow: elbow up / down (the sign of the elbow), and the pan flip
   (``pan + pi`` with ``tilt -> pi - tilt`` and ``elbow -> -elbow``), which is the same physical pose reached with
   the upper arm swung over the top. For the free arm every ``d`` in ``[max(d_min, rho - 2), min(d_max, rho)]``
   reaches p (``arm.ik_solutions`` returns the interval and the branches at any ``d``). On the pan axis
   (``x = y = 0``) the pan angle is free; we use ``arm.home[0]``.
   Under joint limits, per branch: the elbow magnitude grows with d from 0 (straight) to pi (folded), so an
   elbow window is an interval of a, ``a = -cos e + sqrt(rho^2 - sin^2 e)`` at its ends (``_elbow_bands``);
   the angle beta at the shoulder, ``1 = a^2 + rho^2 - 2 a rho cos(beta)``, rises and falls with d, so a tilt
   window is at most two intervals of a, between and outside the roots ``a = rho cos b -+ sqrt(1 - rho^2
   sin^2 b)`` (``_tilt_bands``). The solver starts in the band nearest q0 and clips every angle into its limits,
   so a value at a limit stays exactly at it.
   The closed form (and the fk check of its result) is written once against a namespace ``xp`` and runs on
   (N,) numpy arrays for many targets or on Python floats with the ``math`` module for one (``Floats``): same
   formula, no per-call numpy overhead for a single target, and ``arm.ik`` and ``arm.ik_many`` return the same
   pose.

3. **Newton-Raphson and damped least squares.** Iterate ``q <- q + J_a^+ (p - fk(q))`` over the active joints,
   where for the free arm ``J^+ = J^T (J J^T)^-1`` (the minimum-norm step) and for the locked arm ``J_a`` is square
   and the same expression is ``J_a^-1``. Damped least squares (``method="dls"``) uses
   ``J^T (J J^T + lambda^2 I)^-1``, which stays finite at singular configurations. J is block diagonal in the
   arm's own frame (pan moves the tip sideways, the other joints in the plane), so the step is evaluated as
   ``e_side / r`` for pan and a 2 x 2 solve in the plane. One function (``_kernels.step``) takes the step for N
   configurations at once; ``arm.ik`` calls it with N = 1, ``arm.ik_many`` with all N. ``newton_step`` and
   ``dls_step`` are the same step written with ``np.linalg``, one configuration at a time.
   By default Newton starts at the closed-form solution nearest ``q0`` (home unless given) and only polishes it;
   ``start="q0"`` starts at ``q0`` itself, exactly as in the course report, and restarts once from the closed
   form if it stalls (half the iteration budget or a singular Jacobian).

4. **Redundancy.** The free arm has 4 joints for 3 coordinates: a one-dimensional null space spanned by
   ``n = (0, -cos elbow, a sin elbow, a + cos elbow) / |.|`` (``J n = 0`` for every q). A secondary task adds
   ``N g`` with ``N = I - J^+ J`` to each step; to first order it leaves the tip still.

Every returned q is inside the joint limits exactly (``arm.within_limits(q)`` with no tolerance): revolute
joints are wrapped into ``[q_min, q_min + 2 pi)`` (and clamped for limits narrower than a full turn, see
``into_limits``), ``d`` is clamped, and for the locked arm ``d`` is exactly 0.

>>> from basketbro_edu import Arm
>>> arm = Arm()
>>> plain = arm.ik([2.5, 0.0, 0.5])
>>> homeward = arm.ik([2.5, 0.0, 0.5], secondary=toward_home(arm))
>>> bool(np.linalg.norm(homeward.q - arm.home) < np.linalg.norm(plain.q - arm.home)), homeward.reason
(True, 'converged')
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _kernels
from ._checks import (JOINT_VECTOR, MAX_ITERATIONS, TOLERANCE_RANGE, as_arm, as_batch, as_choice, as_count, as_flag,
                      as_scalar, as_vector)
from ._kernels import LOWER_ARM, TWO_PI, UPPER_ARM, Floats, limits
from .results import IKBatch, IKResult

#: The methods ``arm.ik`` accepts.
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


_BRANCH_LABELS = ("elbow down", "elbow up", "flipped pan, elbow down", "flipped pan, elbow up")


@dataclass(frozen=True)
class SolutionFamily:
    """Every joint vector that puts the tip at ``target`` (m), in closed form.

    ``d_bands`` are the intervals (lo, hi) in m of extensions at which some branch reaches the target inside
    the joint limits, in order, and ``d_interval`` spans them (lo == hi == 0 when d is locked; with revolute
    limits of a full turn there is one band, the whole interval). ``at(d)`` returns the discrete branches at
    extension d as a (K, 4) array: elbow down / up and the pan flip of each, only those inside the joint
    limits that reach the target, duplicates (elbow straight or folded) removed; ``labels_at(d)`` names them.
    ``configurations`` and ``labels`` are ``at(default_d)`` with ``default_d`` the middle of the widest band
    (with full turns, the extension farthest from both the straight and the folded arm).
    An unreachable target has ``reachable`` False, an empty family, no bands and ``d_interval`` (nan, nan).

    >>> from basketbro_edu import Arm
    >>> family = Arm(lock_prismatic=True).ik_solutions([1.0, 0.0, 1.0])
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
    d_bands: tuple = ()

    def _branches(self, d):
        d = as_scalar(d, "d", "extension in metres")
        lo, hi = self.d_interval
        if not self.reachable:
            return np.empty((0, 4)), ()
        if not lo - 1e-12 <= d <= hi + 1e-12:
            raise ValueError(f"d must lie in the interval that reaches the target, [{lo}, {hi}] m, got {d!r}")
        d = min(max(d, lo), hi)
        x, y, z = self.target.tolist()
        L = limits(self.arm)
        branches, keep = [], []
        rho = math.sqrt(x * x + y * y + z * z)
        for k, (pan, pan_inside, psi, u, sign, _) in enumerate(_branch_bands(Floats, L, x, y, z, rho)):
            angles = _branch_at(Floats, L, pan, psi, u, sign, x, y, z, d)
            branches.append(angles)
            if pan_inside and _kernels.tip_error(Floats, (angles[0], angles[1], d, angles[2]), (x, y, z))[2] \
                    <= CLOSED_FORM_TOL:
                keep.append(k)
        # Elbow straight or folded: "up" coincides with "down" (and their flips with each other).
        (_, tilt_down, elbow_down), (_, tilt_up, elbow_up) = branches[:2]
        twin = np.pi - (np.pi - np.array([tilt_down - tilt_up, elbow_down - elbow_up])) % TWO_PI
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


# -- geometry: joint limits, reachability, the closed form (parts 1 and 2) -------------------------------------
#
# Every function below is written once against a namespace xp: numpy for (N,) arrays of targets (Arm.ik_many,
# Arm.reachable on many points), Floats (the math module) for the one target of Arm.ik.

#: Rounding allowance on the workspace boundary, m.
REACH_TOL = 1e-13
#: A joint angle within this (rad) of a limit counts as at the limit; the closed form then clips it there,
#: which moves the tip by at most LIMIT_TOL * 5 m, far below the 1e-10 m the solver promises.
LIMIT_TOL = 1e-12
#: For limits narrower than a full turn, a closed-form candidate whose tip is farther than this (m) from the
#: target (rounding near a band of d that is a single point) does not count.
CLOSED_FORM_TOL = 1e-11
#: Closer than this (m) to the shoulder the closed form aims the lower arm at the target from the elbow point
#: (``_branch_at``): there cos(elbow) rounds to -1 and the law of cosines alone misplaces the tip by up to |p|.
AIM_RADIUS = 1e-6
#: Scores (sums of three cosines) closer than this count as a tie: the first candidate wins, whichever of
#: numpy or the math module rounded the last bit.
SCORE_TOL = 1e-12

# The four branches in the order of _BRANCH_LABELS: (pan flipped, sign of the elbow).
_BRANCHES = ((False, 1.0), (False, -1.0), (True, -1.0), (True, 1.0))
_EVERYWHERE = (-np.inf, np.inf)


def _window(xp, angle, window):
    """``(angle inside the joint's limits, inside)``: ``window`` is (low, high, full) for one revolute joint.

    A full turn (high - low >= 2 pi): the angle wrapped into [low, low + 2 pi), never above high, and one
    within LIMIT_TOL below low taken as low (rather than a turn later, whichever way the last bit rounded). Narrower:
    the turn of the angle nearest the middle of [low, high]; ``inside`` where it lies within LIMIT_TOL of the
    limits, and then it is clipped into them, so a value at a limit stays exactly at it.
    """
    low, high, full = window
    if full:
        turn = (angle - low) % TWO_PI
        return xp.minimum(low + xp.where(turn > TWO_PI - LIMIT_TOL, 0.0, turn), high), True
    middle = 0.5 * (low + high)
    angle = middle + ((angle - middle + np.pi) % TWO_PI - np.pi)
    inside = (angle >= low - LIMIT_TOL) & (angle <= high + LIMIT_TOL)
    return xp.minimum(xp.maximum(angle, low), high), inside


def _d_interval(xp, L, rho):
    """Extensions d (m) that reach distance rho: |a - 1| <= rho <= a + 1 with a = 1 + d, i.e. rho - 2 <= d <= rho,
    within the limits of d (for a rho on the workspace boundary up to rounding, the end it touches)."""
    lo = rho - UPPER_ARM - LOWER_ARM
    hi = rho + LOWER_ARM - UPPER_ARM
    return (xp.minimum(xp.maximum(lo, L.d_min), L.d_max), xp.minimum(xp.maximum(hi, L.d_min), L.d_max))


def _arcs(xp, low, high, a, b):
    """The angles in [a, b] (b - a < 2 pi) that equal one in [low, high] (narrower than 2 pi) up to whole turns:
    two intervals, the first turn of the window at or after a and the one before it; empty ones have lo > hi."""
    start = a + (low - a) % TWO_PI
    end = start + (high - low)
    return (start, xp.minimum(end, b)), (a, xp.minimum(end - TWO_PI, b))


def _elbow_bands(xp, L, rho, sign):
    """Extensions d where the elbow ``sign * e(d)`` lies within its limits: 1 or 2 intervals (lo, hi) in m.

    ``e(d)`` is the law-of-cosines angle, ``cos e = (rho^2 - a^2 - l^2) / (2 a l)`` with a = 1 + d: it grows
    with d from 0 (straight, d = rho - 2) to pi (folded, d = rho). So e in [e1, e2] is exactly
    a in [a(e1), a(e2)], the positive root a(e) = -l cos e + sqrt(rho^2 - l^2 sin^2 e).
    """
    low, high, full = L.windows[2]
    if full:
        return (_EVERYWHERE,)
    low, high = (low, high) if sign > 0 else (-high, -low)
    l = LOWER_ARM
    bands = []
    for e1, e2 in _arcs(xp, low - LIMIT_TOL, high + LIMIT_TOL, 0.0, np.pi):
        # sqrt(rho^2 - l^2 sin^2 e) = sqrt(l^2 c^2 - l^2 + rho^2), but accurate near the straight and folded arm.
        lo = -l * xp.cos(e1) + xp.sqrt(xp.maximum(rho * rho - (l * xp.sin(e1)) ** 2, 0.0)) - UPPER_ARM
        hi = -l * xp.cos(e2) + xp.sqrt(xp.maximum(rho * rho - (l * xp.sin(e2)) ** 2, 0.0)) - UPPER_ARM
        bands.append((xp.where(e1 <= e2, lo, np.inf), hi))
    return tuple(bands)


def _tilt_bands(xp, L, psi, rho, sign):
    """Extensions d where the tilt ``psi - sign * beta(d)`` lies within its limits: up to 4 intervals in m.

    ``psi`` is the direction of the target in the arm's plane, ``beta`` the angle at the shoulder between the
    upper arm and the target, in [0, pi/2] (a >= 1 >= l). From l^2 = a^2 + rho^2 - 2 a rho cos(beta):
    beta >= b1 exactly where a lies between the roots a = rho cos b1 -+ sqrt(l^2 - rho^2 sin^2 b1), and
    beta <= b2 exactly where a lies outside the roots for b2 (everywhere if they are not real). A target
    within ``REACH_TOL`` of the shoulder is reached by the folded arm at any tilt: no band there.
    """
    low, high, full = L.windows[1]
    if full:
        return (_EVERYWHERE,)
    low, high = (psi - high, psi - low) if sign > 0 else (low - psi, high - psi)
    l2 = LOWER_ARM * LOWER_ARM
    bands = []
    for b1, b2 in _arcs(xp, low - LIMIT_TOL, high + LIMIT_TOL, 0.0, 0.5 * np.pi):
        disc1 = l2 - (rho * xp.sin(b1)) ** 2
        root1 = xp.sqrt(xp.maximum(disc1, 0.0))
        near1 = xp.where((disc1 >= 0.0) & (b1 <= b2), rho * xp.cos(b1) - root1, np.inf)
        far1 = rho * xp.cos(b1) + root1
        disc2 = l2 - (rho * xp.sin(b2)) ** 2
        root2 = xp.sqrt(xp.maximum(disc2, 0.0))
        near2 = xp.where(disc2 > 0.0, rho * xp.cos(b2) - root2, np.inf)
        far2 = xp.where(disc2 > 0.0, rho * xp.cos(b2) + root2, np.inf)
        bands.append((near1 - UPPER_ARM, xp.minimum(far1, near2) - UPPER_ARM))
        bands.append((xp.maximum(near1, far2) - UPPER_ARM, far1 - UPPER_ARM))
    at_shoulder = rho <= REACH_TOL
    return tuple((xp.where(at_shoulder, -np.inf, lo), xp.where(at_shoulder, np.inf, hi)) for lo, hi in bands)


def _branch_bands(xp, L, x, y, z, rho):
    """For each of the four branches: ``(pan, pan inside, psi, u, sign, bands)`` with ``bands`` the intervals of d
    (m) where the branch lies inside every joint limit (exact: the intersections of part 2's intervals)."""
    h = xp.hypot(x, y)
    phi = xp.arctan2(z, h)
    pan = xp.where(h == 0.0, L.home[0], xp.arctan2(y, x))  # on the pan axis any pan works: use home's
    D = _d_interval(xp, L, rho)
    out = []
    for flipped, sign in _BRANCHES:
        # The pan flip: pan + pi, and the target seen from the other side of the plane, (-h, z) at pi - phi.
        pan_k, pan_inside = _window(xp, pan + np.pi if flipped else pan, L.windows[0])
        psi, u = (np.pi - phi, -h) if flipped else (phi, h)
        # Each band exact, and widened by REACH_TOL: a band that is a single point (a joint at a limit with the
        # arm straight or folded) can round to empty, and near those poses a LIMIT_TOL of angle is far less
        # than an ulp of d. ``_nearest`` checks the tip of what it builds in a widened band.
        bands = []
        for e in _elbow_bands(xp, L, rho, sign):
            for t in _tilt_bands(xp, L, psi, rho, sign):
                lo, hi = xp.maximum(e[0], t[0]), xp.minimum(e[1], t[1])
                bands.append((xp.maximum(lo, D[0]), xp.minimum(hi, D[1]),
                              xp.maximum(lo - REACH_TOL, D[0]), xp.minimum(hi + REACH_TOL, D[1])))
        out.append((pan_k, pan_inside, psi, u, sign, bands))
    return out


def _branch_at(xp, L, pan, psi, u, sign, x, y, z, d):
    """One branch at extension d: ``(pan, tilt, elbow)``, each angle brought inside its limits.

    The target is (u, z) in the arm's plane, in direction psi. The elbow from the law of cosines, the tilt
    from that elbow, ``tilt = psi - atan2(l sin elbow, a + l cos elbow)``; for tilt limits narrower than a
    full turn (and next to the shoulder, ``AIM_RADIUS``) the elbow again from the tilt, pointing the lower
    arm from the elbow point at the target: where a limit clipped the tilt (arccos is poor near the straight
    and folded arm, where its rounding moves the tilt most) the lower arm still aims at the target, and the
    tip misses it only by the rounding of d. Where a limit clipped an angle by
    more than that, the tip misses the target: the callers check it (``CLOSED_FORM_TOL``).
    """
    a = UPPER_ARM + d
    # Law of cosines: rho^2 = a^2 + l^2 + 2 a l cos(elbow), l = LOWER_ARM.
    cos_elbow = (x * x + y * y + z * z - a * a - LOWER_ARM * LOWER_ARM) / (2.0 * LOWER_ARM * a)
    cos_elbow = xp.minimum(xp.maximum(cos_elbow, -1.0), 1.0)
    e = xp.arccos(cos_elbow)
    elbow = _window(xp, sign * e, L.windows[2])[0]
    if L.windows[2][2]:  # a full turn: the elbow is never clipped
        tilt = psi - sign * xp.arctan2(LOWER_ARM * xp.sin(e), a + LOWER_ARM * cos_elbow)
    else:
        tilt = psi - xp.arctan2(LOWER_ARM * xp.sin(elbow), a + LOWER_ARM * xp.cos(elbow))
    tilt = _window(xp, tilt, L.windows[1])[0]
    aimed = _window(xp, xp.arctan2(z - a * xp.sin(tilt), u - a * xp.cos(tilt)) - tilt, L.windows[2])[0]
    if not L.windows[1][2]:  # the tilt may have been clipped
        return pan, tilt, aimed
    # Within AIM_RADIUS of the shoulder cos(elbow) rounds to -1 and arccos loses the tilt: aim there too.
    return pan, tilt, xp.where(x * x + y * y + z * z < AIM_RADIUS * AIM_RADIUS, aimed, elbow)


def _seed(xp, rho, lo, hi, q0_d):
    """Where in the band [lo, hi] of d to start: q0's extension clamped into it, kept ``END_MARGIN`` (or a quarter
    of the band, if shorter) inside an end where the arm would be straight (d = rho - 2) or folded (d = rho)."""
    margin = xp.minimum(0.25 * (hi - lo), END_MARGIN)
    lo_seed = xp.maximum(rho - (UPPER_ARM + LOWER_ARM) + margin, lo)
    hi_seed = xp.minimum(rho + (LOWER_ARM - UPPER_ARM) - margin, hi)
    return xp.minimum(xp.maximum(xp.minimum(xp.maximum(q0_d, lo_seed), hi_seed), lo), hi)


def _nearest(xp, arm, L, x, y, z, rho, q0):
    """The closed-form solution nearest q0 for targets (x, y, z) at distance rho: ``((pan, tilt, d, elbow),
    found)``, columns as floats (xp = ``Floats``) or (N,) arrays (xp = numpy); q0 is (pan, tilt, d, elbow).

    In every band of every branch (``_branch_bands``) d starts at ``_seed`` (in a band that rounded to empty,
    at the middle of its widened band); among these candidates the one nearest q0 on the circle (largest sum
    of cos(q_i - q0_i) over pan, tilt, elbow) wins, the first on a tie (within ``SCORE_TOL``). For revolute
    limits narrower than a full turn a candidate counts only if its tip is within ``CLOSED_FORM_TOL`` of the
    target; ``found`` is False where no candidate is.
    """
    q0_pan, q0_tilt, q0_d, q0_elbow = q0
    best_score = best = None
    for pan, pan_inside, psi, u, sign, bands in _branch_bands(xp, L, x, y, z, rho):
        for lo, hi, wide_lo, wide_hi in bands:
            exact = lo <= hi
            exists = pan_inside & (wide_lo <= wide_hi)
            if not xp.any(exists):
                continue
            d = xp.where(exists, xp.where(exact, _seed(xp, rho, lo, hi, q0_d), 0.5 * (wide_lo + wide_hi)), L.d_min)
            pan_k, tilt, elbow = _branch_at(xp, L, pan, psi, u, sign, x, y, z, d)
            if not L.full_turns:
                exists = exists & (_kernels.tip_error(xp, (pan_k, tilt, d, elbow), (x, y, z))[2] <= CLOSED_FORM_TOL)
            score = xp.where(exists, xp.cos(pan_k - q0_pan) + xp.cos(tilt - q0_tilt) + xp.cos(elbow - q0_elbow),
                             -np.inf)
            if best is None:
                best_score, best = score, (pan_k, tilt, d, elbow)
            else:
                better = score > best_score + SCORE_TOL
                best_score = xp.where(better, score, best_score)
                best = (xp.where(better, pan_k, best[0]), xp.where(better, tilt, best[1]),
                        xp.where(better, d, best[2]), xp.where(better, elbow, best[3]))
    if best is None:
        return q0, xp.zeros_like(rho) > 0.0
    return best, best_score > -np.inf


def _nearest_solution(arm, P, Q0, rho):
    """``_nearest`` for targets P (N, 3) from starts Q0 (N, 4): ``(q (N, 4), found (N,))``."""
    (pan, tilt, d, elbow), found = _nearest(np, arm, limits(arm), *P.T, rho, Q0.T)
    q = np.empty((P.shape[0], 4))
    q[:, 0], q[:, 1], q[:, 2], q[:, 3] = pan, tilt, d, elbow
    return q, found


def _reachable(xp, arm, L, x, y, z):
    """Reachability and the distance rho (m) of targets (x, y, z): floats (xp = ``Floats``) or (N,) arrays.

    Within the shell ``d_min <= |p| <= d_max + 2`` (part 1), and for revolute limits narrower than a full turn
    also a branch inside the limits at some d: a band of ``_branch_bands`` whose closed form ``_nearest``
    builds. Exact, up to the rounding allowances ``REACH_TOL``, ``LIMIT_TOL`` and ``CLOSED_FORM_TOL``.
    """
    rho = xp.sqrt(x * x + y * y + z * z)
    # A target computed as fk of a boundary pose (elbow straight, d at a limit) can land a few ulps outside:
    # REACH_TOL absorbs that rounding, far below the 1e-10 m the solver promises.
    inside = (rho >= L.rho_min - REACH_TOL) & (rho <= L.rho_max + REACH_TOL)
    if L.full_turns or not xp.any(inside):
        return inside, rho
    return inside & _nearest(xp, arm, L, x, y, z, rho, L.home)[1], rho


def _closest_reachable(xp, arm, L, x, y, z, rho, q0):
    """For unreachable targets: the closed-form pose whose tip is the workspace point nearest the target.

    The target is moved along its ray from the shoulder onto the nearest workspace sphere (radius
    ``rho_max`` or ``rho_min``), so |fk(q) - p| is how far outside the workspace p lies. Where no branch fits
    revolute limits narrower than a full turn, q0 is kept. Floats (xp = ``Floats``) or (N,) arrays.
    """
    rho_near = xp.minimum(xp.maximum(rho, L.rho_min), L.rho_max)
    scale = rho_near / xp.maximum(rho, 1e-300)
    x_near = xp.where(rho > 0.0, x * scale, rho_near)  # a target at the shoulder: the ray along +x
    (pan, tilt, d, elbow), found = _nearest(xp, arm, L, x_near, y * scale, z * scale, rho_near, q0)
    return tuple(xp.where(found, a, b) for a, b in zip((pan, tilt, d, elbow), q0))


def _reachable_rows(arm, P):
    """Reachability (N,) bool and the distances rho (N,) in m for targets P (N, 3)."""
    return _reachable(np, arm, limits(arm), *P.T)


def _reachable_targets(arm, p):
    """``Arm.reachable``: (3,) -> bool, (N, 3) -> (N,) bool (``_reachable``)."""
    P, single = as_batch(p, "p", 3, "target position in metres")
    if single:
        return bool(_reachable(Floats, arm, limits(arm), *P[0].tolist())[0])
    return _reachable_rows(arm, P)[0]


def _family(arm, p):
    """``Arm.ik_solutions``: the closed-form solution family of target p (m), a ``SolutionFamily`` (part 2)."""
    target = as_vector(p, "p", 3, "target position in metres")
    L = limits(arm)
    x, y, z = target.tolist()
    inside, rho = _reachable(Floats, arm, L, x, y, z)
    if not inside:
        empty = np.empty((0, 4))
        return SolutionFamily(arm, target, False, (np.nan, np.nan), np.nan, empty, (), ())
    bands = sorted((lo, hi) if lo <= hi else (wide_lo, wide_hi)
                   for _, pan_inside, _, _, _, branch in _branch_bands(Floats, L, x, y, z, rho)
                   for lo, hi, wide_lo, wide_hi in branch if pan_inside and wide_lo <= wide_hi)
    merged = [list(bands[0])]
    for lo, hi in bands[1:]:
        if lo <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], hi)
        else:
            merged.append([lo, hi])
    d_bands = tuple((lo, hi) for lo, hi in merged)
    widest = max(d_bands, key=lambda band: band[1] - band[0])
    family = SolutionFamily(arm, target, True, (d_bands[0][0], d_bands[-1][1]), 0.5 * (widest[0] + widest[1]),
                            None, (), d_bands)
    configurations, labels = family._branches(family.default_d)
    object.__setattr__(family, "configurations", configurations)
    object.__setattr__(family, "labels", labels)
    return family


# -- Newton-Raphson and damped least squares, written plainly (part 3) -------------------------------------------


def newton_step(arm, q, p):
    """One Newton-Raphson step ``dq = J_a^+ (p - fk(q))`` over the active joints (module docstring, part 3).

    ``J_a^+`` is the Moore-Penrose pseudo-inverse: ``J^T (J J^T)^-1``, the smallest joint motion that removes
    the error to first order, for the free arm's 3 x 4 J; the inverse for the locked arm's square J_a. If
    the step would push d past a limit, d moves to the limit and the other joints solve for what is left.
    q (4,) in joint units, p (3,) in m; returns dq (4,). This is the step ``Arm.ik`` takes, here one
    configuration at a time with ``np.linalg``; the solver evaluates the same step in closed form for many
    configurations at once (``basketbro_edu._kernels.step``).

    >>> from basketbro_edu import Arm
    >>> arm = Arm(lock_prismatic=True)
    >>> q = np.array([0.0, -1.0, 0.0, 1.0])
    >>> p = arm.fk(q) + [0.0, 1e-6, 0.0]
    >>> bool(np.linalg.norm(arm.fk(q + newton_step(arm, q, p)) - p) < 1e-11)   # quadratic convergence
    True
    """
    return _plain_step(arm, q, p, lambda J, e: np.linalg.pinv(J) @ e)


def dls_step(arm, q, p, damping=DLS_DAMPING):
    """One damped-least-squares step ``dq = J_a^T (J_a J_a^T + lambda^2 I)^-1 (p - fk(q))``, lambda = damping (m).

    Finite at singular configurations, where ``newton_step`` divides by zero; it trades a slightly
    shorter step for that. Same d-limit rule as ``newton_step``.

    >>> from basketbro_edu import Arm
    >>> arm = Arm(lock_prismatic=True)
    >>> straight = np.zeros(4)                          # elbow straight: J_a is singular
    >>> bool(np.all(np.isfinite(dls_step(arm, straight, [1.0, 1.0, 0.5]))))
    True
    """
    damping = as_scalar(damping, "damping", "damping in metres", nonnegative=True)

    def damped(J, e):
        return J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(3), e)

    return _plain_step(arm, q, p, damped)


def _plain_step(arm, q, p, solve):
    """``solve(J, e)`` over the active joints, with d moved to its limit if the step would leave them."""
    q = as_vector(q, "q", 4, JOINT_VECTOR)
    e = as_vector(p, "p", 3, "target position in metres") - arm.fk(q)
    J = arm.jacobian(q)
    dq = np.zeros(4)
    dq[arm.active] = solve(J[:, arm.active], e)
    if not arm.lock_prismatic and not arm.q_min[2] <= q[2] + dq[2] <= arm.q_max[2]:
        dq[2] = np.clip(q[2] + dq[2], arm.q_min[2], arm.q_max[2]) - q[2]
        rest = [0, 1, 3]
        dq[rest] = solve(J[:, rest], e - J[:, 2] * dq[2])
    return dq


def into_limits(arm, q):
    """q (4,) or (N, 4) brought inside the joint limits, as every solver does after each step.

    Revolute joints are wrapped into ``[q_min, q_min + 2 pi)``; for limits narrower than a full turn an angle
    left outside is clamped to the circularly nearer limit. d is clamped into ``[q_min[2], q_max[2]]``.

    >>> from basketbro_edu import Arm
    >>> into_limits(Arm(), [4.0, 0.0, 3.5, -4.0]).round(6)
    array([-2.283185,  0.      ,  3.      ,  2.283185])
    """
    Q, single = as_batch(q, "q", 4, JOINT_VECTOR)
    W = _kernels.wrap(arm, Q)
    return W[0] if single else W


# -- what the Arm methods call: Arm.ik, Arm.ik_many, Arm.ik_solutions, Arm.reachable are the public names ----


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
    return _kernels.wrap(arm, Q0)


def _start(arm, P, q0, rho, start, reach):
    """Start configurations (N, 4): q0 (home by default), or the closed-form solution nearest it."""
    Q0 = _starts(arm, q0, P.shape[0])
    n_reach = np.count_nonzero(reach)
    if start == "q0" or n_reach == 0:
        return Q0
    if n_reach == reach.size:
        return _nearest_solution(arm, P, Q0, rho)[0]
    seeded = Q0.copy()
    seeded[reach] = _nearest_solution(arm, P[reach], Q0[reach], rho[reach])[0]
    return seeded


def _iterate(arm, P, Q, lam2, tol, max_iter, restart, secondary=None, record=False):
    """``_kernels.iterate`` with this module's tunables, and the closed form as its restart."""
    return _kernels.iterate(arm, P, Q, lam2=lam2, tol=tol, max_iter=max_iter, singular_tol=SINGULAR_TOL,
                            restart=_restart_at(arm) if restart else None, secondary=secondary,
                            settle=SETTLE_ITERATIONS, record=record)


def _restart_at(arm):
    def closed_form(P, Q0, rho):
        return _nearest_solution(arm, P, Q0, rho)[0]

    return closed_form


def _solve(arm, p, q0=None, *, method="newton", tol=1e-10, max_iter=100, secondary=None, start="closed_form",
           restart=True):
    """``Arm.ik``: one target p (m) -> ``IKResult`` (parameters there)."""
    p = as_vector(p, "p", 3, "target position in metres")
    lam2, tol, max_iter = _options(arm, method, tol, max_iter, start)
    restart = as_flag(restart, "restart")
    if secondary is not None:
        if not callable(secondary):
            raise ValueError(f"secondary must be None or a callable q -> (4,) gradient, got {secondary!r}")
        if arm.lock_prismatic:
            raise ValueError("secondary needs the free arm: with d locked, 3 joints meet 3 task coordinates and "
                             "there is no null space to move in")
    # One target: the closed form and the check of its tip error run on Python floats (see Floats).
    L = limits(arm)
    target = p.tolist()
    q_start = L.home if q0 is None else tuple(_starts(arm, q0, 1)[0].tolist())
    inside, rho = _reachable(Floats, arm, L, *target)
    if not inside:
        q = np.array(_closest_reachable(Floats, arm, L, *target, rho, q_start), dtype=np.float64)
        error = float(np.linalg.norm(arm.fk(q) - p))
        return IKResult(q, False, 0, error, "unreachable", q[None].copy())
    if start == "closed_form":
        q_start = _nearest(Floats, arm, L, *target, rho, q_start)[0]
    if secondary is None:
        error = _kernels.tip_error(Floats, q_start, target)[2]
        if error < tol:  # the usual case for the closed-form start: done without iterating
            q = np.array(q_start)
            return IKResult(q, True, 0, error, "converged", q[None].copy())
    Q, error, iterations, reason, path = _iterate(arm, p[None], np.array([q_start]), lam2, tol, max_iter, restart,
                                                  secondary=secondary, record=True)
    code = int(reason[0])
    return IKResult(Q[0], code == _kernels.CONVERGED, int(iterations[0]), float(error[0]), REASONS[code], path)


def _solve_many(arm, points, q0=None, *, method="newton", tol=1e-10, max_iter=100, start="closed_form",
                restart=True):
    """``Arm.ik_many``: targets (N, 3) in m -> ``IKBatch`` (parameters there)."""
    P, _ = as_batch(points, "points", 3, "target positions in metres")
    lam2, tol, max_iter = _options(arm, method, tol, max_iter, start)
    restart = as_flag(restart, "restart")
    reach, rho = _reachable_rows(arm, P)
    Q = _start(arm, P, q0, rho, start, reach).copy()
    n = P.shape[0]
    error = np.zeros(n)
    iterations = np.zeros(n, dtype=np.int64)
    reason = np.full(n, _kernels.UNREACHABLE, dtype=np.int8)
    out = np.flatnonzero(~reach)
    if out.size:
        near = _closest_reachable(np, arm, limits(arm), *P[out].T, rho[out], Q[out].T)
        Q[out] = np.column_stack(np.broadcast_arrays(*near))
        error[out] = np.linalg.norm(arm.fk(Q[out]) - P[out], axis=-1)
    if out.size < n:
        k = np.flatnonzero(reach)
        Q[k], error[k], iterations[k], reason[k], _ = _iterate(arm, P[k], Q[k], lam2, tol, max_iter, restart)
    return IKBatch(Q, reason == _kernels.CONVERGED, error, iterations, _REASON_NAMES[reason])


_REASON_NAMES = np.array(REASONS)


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
    n = _kernels.null_vectors(Q)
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
    >>> plain = arm.ik([0.5, 0.0, 1.2])
    >>> lifted = arm.ik([0.5, 0.0, 1.2], secondary=avoid_singularities(arm))
    >>> bool(arm.manipulability(lifted.q) > arm.manipulability(plain.q))
    True
    """
    arm = as_arm(arm)
    gain = _check_gain(gain)

    def gradient(q):
        return gain * manipulability_gradient(arm, q)

    return gradient
