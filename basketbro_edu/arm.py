"""The Basketbro arm: joint limits, forward kinematics, the Jacobian and singularity measures.

Joints from base to tip, ``q = (theta_pan, theta_tilt, d, theta_elbow)`` in rad, rad, m, rad:

- ``theta_pan`` turns the arm's vertical plane about world z (0 along +x, counter-clockwise from above);
- ``theta_tilt`` is the elevation of the upper arm above the horizontal plane;
- ``d`` extends the upper arm, whose length is ``1 m + d`` with ``d`` in [0, 3] m;
- ``theta_elbow`` is the angle of the 1 m lower arm relative to the upper arm, in the same plane and the
  same sense as tilt (0 means straight).

In the arm's plane the tip is at horizontal reach ``r`` and height ``z``::

    r = (1 + d) cos(tilt) + cos(tilt + elbow)
    z = (1 + d) sin(tilt) + sin(tilt + elbow)
    p(q) = Rz(theta_pan) [r, 0, z]

``basketbro_edu.symbolic`` derives the same formula with sympy from the joint-by-joint chain; the tests
check that the two agree and that the Jacobian here matches central finite differences.
"""

from __future__ import annotations

import struct

import numpy as np

from . import ik
from ._checks import JOINT_VECTOR, as_batch, as_flag, as_scalar, as_vector
from ._kernels import (D_MAX, JOINT_NAMES, JOINT_UNITS, LOWER_ARM, REVOLUTE, UPPER_ARM, Floats, jacobian_rows,
                       joint_floats, tip)

_FLOAT64 = np.dtype(np.float64)
_NDARRAY = np.ndarray
# J's 12 entries written straight into a new (3, 4) array's buffer: about 0.25 us quicker than np.fromiter, which
# matters on the one-configuration path benchmarked against pinocchio (benchmarks/kinematics.py).
_PACK_JACOBIAN = struct.Struct("@12d").pack_into

# The arm's dimensions and joint names (JOINT_NAMES, JOINT_UNITS, UPPER_ARM = LOWER_ARM = 1 m, D_MAX = 3 m) are
# defined in basketbro_edu._kernels, beside the formulas that use them, and are public here.
__all__ = ["Arm", "JOINT_NAMES", "JOINT_UNITS", "UPPER_ARM", "LOWER_ARM", "D_MAX", "DEFAULT_Q_MIN", "DEFAULT_Q_MAX",
           "DEFAULT_QDOT_MAX", "DEFAULT_HOME"]

#: Default position limits: revolute joints in [-pi, pi], d in [0, 3] m.
DEFAULT_Q_MIN = np.array([-np.pi, -np.pi, 0.0, -np.pi])
DEFAULT_Q_MAX = np.array([np.pi, np.pi, D_MAX, np.pi])

#: Default velocity limits (rad/s, rad/s, m/s, rad/s): pan 4, tilt 8, d 4, elbow 12. A human shoulder and
#: elbow reach about 10 to 20 rad/s in a throw. With these values the default free-throw-like shot (3.7 m,
#: about 6.4 m/s at release) is feasible in both modes (the README prints the peak share of a limit for each)
#: and a full-court shot (28 m, about 17 m/s) is not: tests/test_planner.py proves both claims.
DEFAULT_QDOT_MAX = np.array([4.0, 8.0, 4.0, 12.0])

#: The ranges an Arm accepts, so that every computation on it stays bounded: revolute limits within two full
#: turns either side of zero (rad), the extension's limits up to 100 m, velocity limits up to 1e6 (rad/s or m/s).
REVOLUTE_LIMIT_BOUND = 4.0 * np.pi
D_LIMIT_BOUND = 100.0
QDOT_MAX_BOUND = 1e6

#: Home: a natural rest pose, the upper arm hanging 60 degrees below the horizontal and the forearm held
#: level in front (tip at (1.5, 0, -0.87) m). Away from every singular set, so IK from home is well posed.
DEFAULT_HOME = np.array([0.0, -np.pi / 3, 0.0, np.pi / 3])


class Arm:
    """The four-joint Basketbro arm, free or with the prismatic joint locked at d = 0.

    Parameters
    ----------
    lock_prismatic:
        Fix ``d = 0`` (workspace radius 2 m instead of 5 m). Inverse kinematics and planning then use only
        the three revolute joints, and the limits of ``d`` become [0, 0].
    q_min, q_max:
        Position limits, shape (4,), in rad, rad, m, rad. Default: [-pi, pi] for the revolute joints and
        [0, 3] m for ``d``. Accepted: revolute limits within [-4 pi, 4 pi] (``REVOLUTE_LIMIT_BOUND``), ``d``'s
        within [0, 100] m (``D_LIMIT_BOUND``); a ValueError naming the argument otherwise.
    qdot_max:
        Velocity limits, shape (4,), positive and at most 1e6 (``QDOT_MAX_BOUND``), in rad/s, rad/s, m/s,
        rad/s. Default ``DEFAULT_QDOT_MAX``.
    home:
        The rest configuration, shape (4,), inside the limits. Default ``DEFAULT_HOME``.

    >>> arm = Arm()
    >>> arm.fk([0.0, 0.0, 0.0, 0.0])
    array([2., 0., 0.])
    >>> float(Arm(lock_prismatic=True).q_max[2])
    0.0
    """

    def __init__(self, lock_prismatic=False, q_min=None, q_max=None, qdot_max=None, home=None):
        if not isinstance(lock_prismatic, (bool, np.bool_)):
            raise ValueError(f"lock_prismatic must be True or False, got {lock_prismatic!r}")
        self.lock_prismatic = bool(lock_prismatic)
        self.q_min = DEFAULT_Q_MIN.copy() if q_min is None else as_vector(q_min, "q_min", 4, "joint limit")
        self.q_max = DEFAULT_Q_MAX.copy() if q_max is None else as_vector(q_max, "q_max", 4, "joint limit")
        self.qdot_max = (
            DEFAULT_QDOT_MAX.copy() if qdot_max is None else as_vector(qdot_max, "qdot_max", 4, "velocity limit")
        )
        if np.any(self.q_min > self.q_max):
            raise ValueError(f"q_min must not exceed q_max joint by joint, got q_min={self.q_min}, q_max={self.q_max}")
        if self.q_min[2] < 0.0:
            raise ValueError(f"q_min[2] (the extension d) must be >= 0 m, got {self.q_min[2]}")
        if np.any(self.qdot_max <= 0.0):
            raise ValueError(f"qdot_max must be positive for every joint, got {self.qdot_max}")
        for name, limits in (("q_min", self.q_min), ("q_max", self.q_max)):
            if np.any(np.abs(limits[REVOLUTE]) > REVOLUTE_LIMIT_BOUND):
                raise ValueError(f"{name} of the revolute joints (theta_pan, theta_tilt, theta_elbow) must lie within "
                                 f"[-4 pi, 4 pi] rad, got {limits[REVOLUTE]}")
            if limits[2] > D_LIMIT_BOUND:
                raise ValueError(f"{name}[2] (the extension d) must be at most {D_LIMIT_BOUND:g} m, got {limits[2]}")
        if np.any(self.qdot_max > QDOT_MAX_BOUND):
            raise ValueError(f"qdot_max must be at most {QDOT_MAX_BOUND:g} (rad/s or m/s) for every joint, got "
                             f"{self.qdot_max}")
        if self.lock_prismatic:
            self.q_min[2] = self.q_max[2] = 0.0
        self.home = DEFAULT_HOME.copy() if home is None else as_vector(home, "home", 4, JOINT_VECTOR)
        if self.lock_prismatic and home is None:
            self.home[2] = 0.0
        if not self.within_limits(self.home):
            raise ValueError(f"home must lie inside [q_min, q_max], got {self.home}")
        for array in (self.q_min, self.q_max, self.qdot_max, self.home):
            array.flags.writeable = False
        #: Indices of the joints that move: all four, or pan, tilt and elbow when d is locked.
        self.active = np.array([0, 1, 3]) if self.lock_prismatic else np.arange(4)

    def __repr__(self):
        return f"Arm(lock_prismatic={self.lock_prismatic})"

    # -- kinematics ------------------------------------------------------------------------------------

    def fk(self, q):
        """Tip position p(q) in metres: (4,) -> (3,), (N, 4) -> (N, 3).

        One formula (``_kernels.tip``) serves both shapes: for one configuration it runs on Python floats
        with the ``math`` module, for N on numpy arrays.

        >>> Arm().fk([np.pi / 2, 0.0, 1.0, 0.0]).round(12)
        array([0., 3., 0.])
        """
        floats = q.tolist() if type(q) is _NDARRAY and q.dtype is _FLOAT64 and q.size == 4 else joint_floats(q)
        if floats is not None:
            try:
                p = tip(Floats, *floats)
            except (TypeError, ValueError):  # not (4,) but (1, 4), (4, 1) or (2, 2), or math.cos of an infinity:
                p = None  # the full check below names it
            if p is not None and p[0] - p[0] == 0.0:  # finite: r cos(pan) involves every joint
                return np.array(p)
        Q, single = as_batch(q, "q", 4, JOINT_VECTOR)
        p = np.stack(tip(np, *Q.T), axis=-1)
        return p[0] if single else p

    def jacobian(self, q):
        """J(q) = dp/dq, (4,) -> (3, 4), (N, 4) -> (N, 3, 4); columns in the order of q.

        In the arm's plane, tilt moves the tip perpendicular to the line to the shoulder
        (dr/dtilt = -z, dz/dtilt = r), d moves it along the upper arm and elbow along the normal of
        the lower arm; pan moves it horizontally with lever arm r (``_kernels.jacobian_rows``, evaluated
        on floats for one configuration and on arrays for N, like ``fk``).

        >>> Arm().jacobian([0.0, 0.0, 0.0, 0.0]).round(12) + 0.0  # + 0.0 prints -0 as 0
        array([[0., 0., 1., 0.],
               [2., 0., 0., 0.],
               [0., 2., 0., 1.]])
        """
        floats = q.tolist() if type(q) is _NDARRAY and q.dtype is _FLOAT64 and q.size == 4 else joint_floats(q)
        if floats is not None:
            try:
                rows = jacobian_rows(Floats, *floats)
            except (TypeError, ValueError):  # not (4,) but (1, 4), (4, 1) or (2, 2), or math.cos of an infinity:
                rows = None  # the full check below names it
            if rows is not None and rows[0] - rows[0] == 0.0:  # finite: -r sin(pan) involves every joint
                J = np.empty((3, 4))
                _PACK_JACOBIAN(J, 0, *rows)
                return J
        Q, single = as_batch(q, "q", 4, JOINT_VECTOR)
        J = np.stack(jacobian_rows(np, *Q.T), axis=-1).reshape(-1, 3, 4)
        return J[0] if single else J

    def active_jacobian(self, q):
        """The columns of J for the joints that move: (3, 4) free, (3, 3) locked (pan, tilt, elbow)."""
        return self.jacobian(q)[..., self.active]

    def manipulability(self, q):
        """Yoshikawa's manipulability sqrt(det(J J^T)) over the active joints; 0 exactly on a singular set.

        Computed as the product of J's singular values, which equals sqrt(det(J J^T)) (|det J| for the
        locked arm's square J) but stays accurate near the singular sets, where the determinant of J J^T
        cancels to rounding noise (about 1e-8 after the square root).

        >>> round(float(Arm().manipulability([0.0, 0.0, 0.0, np.pi / 2])) ** 2, 12)
        2.0
        """
        return np.prod(np.linalg.svd(self.active_jacobian(q), compute_uv=False), axis=-1)

    def min_singular_value(self, q):
        """The smallest singular value of J over the active joints, in m per unit joint motion.

        It measures how far the arm is from losing a direction of tip motion.
        """
        return np.linalg.svd(self.active_jacobian(q), compute_uv=False)[..., -1]

    def velocity_ellipsoid(self, q, *, per_limit=False):
        """The velocity ellipsoid {J qdot : |qdot| <= 1} (Yoshikawa; Corke ch. 8): semi-axis lengths and directions.

        With the singular value decomposition J = U S V^T over the active joints, unit joint speed moves the tip
        anywhere inside the ellipsoid whose semi-axes are the columns u_i of U, of lengths sigma_i (m/s per unit
        joint speed, largest first). Their product is the manipulability, the smallest is ``min_singular_value``,
        and on a singular set the ellipsoid flattens: a length is 0 and its direction is the one the arm lost.
        With ``per_limit=True`` the joint speeds are measured in units of their limits (J diag(qdot_max)), so the
        ellipsoid holds the tip velocities of |qdot_i / qdot_max_i| of unit norm, in m/s: joints of different
        units (rad/s and m/s) become comparable.

        Returns ``(lengths, axes)``: (3,) and (3, 3) with the axes as columns for q (4,); (N, 3) and (N, 3, 3) for
        q (N, 4).

        >>> lengths, axes = Arm(lock_prismatic=True).velocity_ellipsoid([0.0, 0.0, 0.0, 0.0])   # straight arm
        >>> np.round(lengths, 6) + 0.0, np.round(np.abs(axes[:, 2]), 6) + 0.0   # lost: along the arm (x)
        (array([2.236068, 2.      , 0.      ]), array([1., 0., 0.]))
        """
        J = self.active_jacobian(q)
        if as_flag(per_limit, "per_limit"):
            J = J * self.qdot_max[self.active]
        U, lengths, _ = np.linalg.svd(J)
        return lengths, U

    # -- limits ----------------------------------------------------------------------------------------

    def within_limits(self, q, tol=0.0):
        """True where q lies inside [q_min - tol, q_max + tol] joint by joint; (4,) -> bool, (N, 4) -> (N,).

        ``tol`` is a non-negative margin (rad or m).
        """
        Q, single = as_batch(q, "q", 4, JOINT_VECTOR)
        tol = as_scalar(tol, "tol", "margin (rad or m)", nonnegative=True)
        inside = np.all((Q >= self.q_min - tol) & (Q <= self.q_max + tol), axis=-1)
        return bool(inside[0]) if single else inside

    # -- inverse kinematics (the lesson and the algorithms live in basketbro_edu.ik) ----------------------

    def ik(self, p, q0=None, *, method="newton", tol=1e-10, max_iter=100, secondary=None, start="closed_form",
           restart=True):
        """Solve fk(q) = p (m) for one target; returns an ``IKResult`` (``basketbro_edu.ik``, parts 1 to 4).

        By default Newton (or DLS) starts from the closed-form solution nearest q0 (home unless given), so a
        reachable target is solved at once and ``method`` only matters for the polish. ``start="q0"`` runs
        Newton from q0 itself, as in the course report; it restarts once from the closed form when it stalls,
        unless ``restart=False``: that is the report's plain Newton, which can end "singular" or
        "max_iterations".

        Parameters
        ----------
        p: target tip position (3,) in m.
        q0: start configuration (4,), home by default; with ``start="closed_form"`` Newton starts at the
            closed-form solution nearest q0.
        method: "newton" (pseudo-inverse, inverse for the locked arm) or "dls" (damped least squares,
            damping ``ik.DLS_DAMPING``).
        tol: tip error in m below which the solve has converged, in [1e-16, 1]; max_iter: iteration budget,
            a whole number in [1, 10000] (so the work is bounded).
        secondary: None, ``ik.toward_home(arm)``, ``ik.avoid_singularities(arm)`` or any callable
            q -> (4,) gradient, projected into the null space of J. Free arm only (ValueError when locked).
            The solve then also waits for the null-space step to fall below tol (best effort within
            max_iter; the last ``ik.SETTLE_ITERATIONS`` are plain Newton so the tip settles).
        start: "closed_form" (default) or "q0" (Newton from q0 itself, as in the course report).
        restart: True or False: restart once from the closed form when Newton stalls.

        ``iterates`` has shape (iterations + 1, 4): the start and every iterate (a restart counts as one).

        >>> arm = Arm()
        >>> result = arm.ik([1.0, 2.0, 0.5])
        >>> result.reason, bool(result.error < 1e-10)
        ('converged', True)
        >>> arm.ik([6.0, 0.0, 0.0]).reason
        'unreachable'
        >>> newton = arm.ik([1.0, 2.0, 0.5], start="q0")   # plain Newton from home, as in the report
        >>> newton.reason, newton.iterates.shape == (newton.iterations + 1, 4)
        ('converged', True)
        """
        return ik._solve(self, p, q0, method=method, tol=tol, max_iter=max_iter, secondary=secondary, start=start,
                         restart=restart)

    def ik_many(self, points, q0=None, *, method="newton", tol=1e-10, max_iter=100, start="closed_form",
                restart=True):
        """``ik`` for N targets at once, points (N, 3) in m (or (3,)); returns an ``IKBatch``.

        The same step as ``ik`` on stacked arrays, and the same pose for every target. q0 is None (home),
        (4,) for every target or (N, 4). Unreachable rows get the pose nearest the target (its ``error`` is
        how far outside the workspace the target lies), with reason "unreachable" and 0 iterations.

        >>> batch = Arm().ik_many([[1.0, 2.0, 0.5], [0.0, 0.0, 6.0]])
        >>> batch.reason.tolist(), batch.iterations.tolist()
        (['converged', 'unreachable'], [0, 0])
        """
        return ik._solve_many(self, points, q0, method=method, tol=tol, max_iter=max_iter, start=start,
                              restart=restart)

    def ik_solutions(self, p):
        """The closed-form solution family of target p (m), an ``ik.SolutionFamily``.

        >>> family = Arm().ik_solutions([0.0, 3.0, 0.0])
        >>> family.d_interval, family.default_d
        ((1.0, 3.0), 2.0)
        >>> family.at(3.0).round(6) + 0.0          # folded: elbow up and down coincide
        array([[ 1.570796,  0.      ,  3.      , -3.141593],
               [-1.570796, -3.141593,  3.      , -3.141593]])
        >>> family.labels_at(3.0)
        ('elbow down', 'flipped pan, elbow down')
        """
        return ik._family(self, p)

    def reachable(self, p):
        """Exactly whether the tip can reach p (m) within the joint limits: (3,) -> bool, (N, 3) -> (N,) bool.

        ``ik`` converges exactly where this is True (``basketbro_edu.ik``, part 1).

        >>> Arm().reachable([0.0, 0.0, 5.0]), Arm(lock_prismatic=True).reachable([0.0, 0.0, 2.5])
        (True, False)
        >>> Arm().reachable([[1.0, 0.0, 0.0], [6.0, 0.0, 0.0]])
        array([ True, False])
        """
        return ik._reachable_targets(self, p)
