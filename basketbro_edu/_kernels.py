"""The fast machinery behind ``arm.py`` and ``ik.py``: read those modules for the lessons.

What lives here, and why it is apart:

- the arm's dimensions and joint names, which ``arm``, ``ik``, ``urdf`` and the kernels all need (``arm``
  re-exports them as its public names: ``ik`` must not import ``arm``, which calls it);
- ``Floats``: numpy's function names for the ``math`` module, so one formula runs on Python floats for
  one configuration and on numpy arrays for many (numpy costs about a microsecond per call whatever the
  size, ``math`` about 40 ns);
- ``plane``: the one implementation of the forward kinematics, written against such a namespace ``xp``;
  ``Arm.fk``, ``Arm.jacobian`` and the IK step all evaluate it;
- the batched Newton / damped-least-squares iteration (``Limits``, ``wrap``, ``tip_error``,
  ``plane_step``, ``step``, ``iterate``): the step ``ik.newton_step`` and ``ik.dls_step`` write plainly
  with ``np.linalg``, evaluated here in closed form for N configurations at once (J is block diagonal in
  the arm's own frame). ``tests/test_ik.py`` checks the two against each other.
"""

from __future__ import annotations

import math
import weakref

import numpy as np

#: Names of the joints, in the order of q.
JOINT_NAMES = ("theta_pan", "theta_tilt", "d", "theta_elbow")
#: Units of the joints, in the order of q.
JOINT_UNITS = ("rad", "rad", "m", "rad")
#: Length of the upper arm with the prismatic joint retracted (d = 0), m.
UPPER_ARM = 1.0
#: Length of the lower arm, m.
LOWER_ARM = 1.0
#: Largest extension of the prismatic joint, m.
D_MAX = 3.0

TWO_PI = 2.0 * math.pi
REVOLUTE = np.array([0, 1, 3])
_FLOAT64 = np.dtype(np.float64)


class Floats:
    """numpy's names for the ``math`` module's functions, so one formula runs on Python floats as well."""

    cos, sin, sqrt, hypot, arccos, arctan2 = math.cos, math.sin, math.sqrt, math.hypot, math.acos, math.atan2
    minimum, maximum = min, max

    @staticmethod
    def where(condition, if_true, if_false):
        return if_true if condition else if_false

    any = staticmethod(bool)

    @staticmethod
    def zeros_like(value):
        return 0.0


def joint_floats(q):
    """``[pan, tilt, d, elbow]`` as Python floats when q is one float64 (4,) array or a list / tuple of four
    floats; None otherwise (the caller then runs the full check of ``_checks``).

    The cheap front door of the single-configuration path: a few type tests instead of the array
    conversion. The caller checks finiteness on its result: anything not passed goes to the full check.
    """
    kind = type(q)
    if kind is np.ndarray:
        if q.dtype is _FLOAT64 and q.shape == (4,):
            return q.tolist()
    elif (kind is list or kind is tuple) and len(q) == 4:
        for value in q:
            if type(value) is not float:
                return None
        return q
    return None


def plane(xp, tilt, d, elbow):
    """Forward kinematics in the arm's vertical plane: ``(a, cos t, sin t, l cos(t + e), l sin(t + e), r, z)``.

    ``a = 1 + d`` is the upper arm's length, ``l (cos(t + e), sin(t + e))`` the lower arm (l = 1 m),
    ``r = a cos t + l cos(t + e)`` the tip's horizontal reach and ``z = a sin t + l sin(t + e)`` its height
    (``arm.py``'s module docstring). Floats (xp = ``Floats``) or arrays (xp = numpy).
    """
    cos, sin = xp.cos, xp.sin
    a = UPPER_ARM + d
    c_t, s_t = cos(tilt), sin(tilt)
    lower = tilt + elbow  # the lower arm's angle above the horizontal
    l_c, l_s = LOWER_ARM * cos(lower), LOWER_ARM * sin(lower)
    return a, c_t, s_t, l_c, l_s, a * c_t + l_c, a * s_t + l_s


def tip(xp, pan, tilt, d, elbow):
    """The tip p(q) = Rz(pan) [r, 0, z] as a tuple (x, y, z), floats or arrays."""
    _, _, _, _, _, r, z = plane(xp, tilt, d, elbow)
    return r * xp.cos(pan), r * xp.sin(pan), z


def jacobian_rows(xp, pan, tilt, d, elbow):
    """J(q) as 12 entries, row by row (columns pan, tilt, d, elbow), floats or arrays.

    In the plane tilt moves the tip by (-z, r), d by (cos t, sin t), elbow by l (-sin(t+e), cos(t+e));
    the radial part is then turned by pan, and pan itself moves the tip sideways with lever arm r.
    """
    _, c_t, s_t, l_c, l_s, r, z = plane(xp, tilt, d, elbow)
    c_pan, s_pan = xp.cos(pan), xp.sin(pan)
    return (-r * s_pan, -z * c_pan, c_t * c_pan, -l_s * c_pan,
            r * c_pan, -z * s_pan, c_t * s_pan, -l_s * s_pan,
            r - r, r, s_t, l_c)  # r - r: a 0.0, or an array of zeros


# -- joint limits --------------------------------------------------------------------------------------------


class Limits:
    """Per-arm constants for wrapping joint vectors into the limits, built once per arm (see ``limits``)."""

    def __init__(self, arm):
        self.q_min, self.q_max, self.home_array = arm.q_min, arm.q_max, arm.home
        self.full_turns = bool(np.all(arm.q_max[REVOLUTE] - arm.q_min[REVOLUTE] >= TWO_PI - 1e-12))
        # Revolute joints wrap with period 2 pi from q_min; d does not wrap (period inf) and is clamped.
        self.origin = arm.q_min.copy()
        self.period = np.array([TWO_PI, TWO_PI, np.inf, TWO_PI])
        self.floor = np.array([-np.inf, -np.inf, arm.q_min[2], -np.inf])
        self.ceiling = arm.q_max.copy()
        # The extension's limits (m) and the shell of reachable distances d_min <= |p| <= d_max + 2.
        self.d_min, self.d_max = float(arm.q_min[2]), float(arm.q_max[2])
        self.rho_min = UPPER_ARM + self.d_min - LOWER_ARM
        self.rho_max = UPPER_ARM + self.d_max + LOWER_ARM
        # As Python floats for the closed form: home (4,), and (low, high, a full turn or more) for pan, tilt
        # and elbow.
        self.home = tuple(arm.home.tolist())
        self.windows = tuple((low, high, high - low >= TWO_PI - 1e-12)
                             for low, high in zip(arm.q_min[REVOLUTE].tolist(), arm.q_max[REVOLUTE].tolist()))


_LIMITS = weakref.WeakKeyDictionary()


def limits(arm):
    """The ``Limits`` of ``arm``, cached while its limit arrays and home stay the same objects."""
    cached = _LIMITS.get(arm)
    if cached is None or cached.q_min is not arm.q_min or cached.q_max is not arm.q_max \
            or cached.home_array is not arm.home:
        cached = _LIMITS[arm] = Limits(arm)
    return cached


def wrap(arm, Q, L=None):
    """Joint vectors (N, 4) brought inside the limits: revolute joints wrapped into [q_min, q_min + 2 pi)
    (for ranges narrower than a full turn, then clamped to the circularly nearer limit); d clamped.
    ``L`` is ``limits(arm)`` when the caller has it already."""
    L = limits(arm) if L is None else L
    W = L.origin + (np.maximum(Q, L.floor) - L.origin) % L.period
    if L.full_turns:
        return np.minimum(W, L.ceiling)
    nearer_ceiling = W - L.ceiling < L.origin + L.period - W
    return np.where(W > L.ceiling, np.where(nearer_ceiling, L.ceiling, L.origin), W)


# -- one Newton / DLS step for N configurations ------------------------------------------------------------------


def tip_error(xp, q, p):
    """``plane`` for q = (pan, tilt, d, elbow) and the tip error in the arm's own frame for p = (x, y, z):
    floats (xp = ``Floats``) or (N,) arrays (xp = numpy, e.g. ``Q.T`` and ``P.T``).

    Returns ``(parts, (e_radial, e_side, e_vertical), |e|)``, ``parts`` being ``plane``'s tuple.
    """
    pan, tilt, d, elbow = q
    parts = plane(xp, tilt, d, elbow)
    r, z = parts[5], parts[6]
    c_pan, s_pan = xp.cos(pan), xp.sin(pan)
    x, y, pz = p
    e_rad = c_pan * x + s_pan * y - r
    e_side = c_pan * y - s_pan * x
    e_z = pz - z
    return parts, (e_rad, e_side, e_z), xp.sqrt(e_rad * e_rad + e_side * e_side + e_z * e_z)


def plane_step(parts, e_rad, e_z, w_d, lam2):
    """The in-plane part of J_a^T (J_a J_a^T + lam2 I)^-1 e for (tilt, d, elbow).

    In the plane J is B = [[-z, cos t, -l sin(t+e)], [r, sin t, l cos(t+e)]]; ``w_d`` (0.0 or 1.0) drops the d
    column when d is locked or frozen at a limit. Returns (dtilt, dd, delbow, det) with det = det(B B^T + lam2).
    """
    a, c_t, s_t, l_c, l_s, r, z = parts  # l_c, l_s: the lower arm, l (cos(t+e), sin(t+e))
    minus_z = -z
    wc, ws = w_d * c_t, w_d * s_t  # the d column, (cos t, sin t), or 0
    # M = B B^T (+ lam2 I), a symmetric 2 x 2 per row.
    m11 = z * z + wc * c_t + l_s * l_s
    m12 = minus_z * r + wc * s_t - l_s * l_c
    m22 = r * r + ws * s_t + l_c * l_c
    if lam2:
        m11 += lam2
        m22 += lam2
    det = m11 * m22 - m12 * m12
    safe = det + (det <= 0.0)  # det, or 1 where J is singular (the caller reports those rows)
    y1 = (m22 * e_rad - m12 * e_z) / safe
    y2 = (m11 * e_z - m12 * e_rad) / safe
    return minus_z * y1 + r * y2, wc * y1 + ws * y2, l_c * y2 - l_s * y1, det


def step(arm, Q, parts, error, lam2, L, singular_tol):
    """One Newton (lam2 = 0) or damped-least-squares step for every row of Q (N, 4).

    Returns ``(dq (N, 4), singular (N,) or None)`` (None for damped least squares, which never is).
    J is block diagonal in the arm's frame: pan alone moves the tip sideways (lever arm r), the other joints
    move it in the plane, so J_a^+ e is e_side / r for pan and a 2 x 2 solve in the plane (``plane_step``).
    If the step would push d past a limit, d moves to the limit and the other joints solve for what is left
    (d frozen, like the locked arm). ``L`` is ``limits(arm)``; a row is singular when r or the square root
    of the in-plane determinant falls below ``singular_tol`` (m).
    """
    e_rad, e_side, e_z = error
    r = parts[5]
    n = Q.shape[0]
    dtilt, dd, delbow, det = plane_step(parts, e_rad, e_z, 0.0 if arm.lock_prismatic else 1.0, lam2)
    dq = np.empty((n, 4))
    lever = r * r + lam2 if lam2 else r * r
    dq[:, 0] = r * e_side / (lever + (lever <= 0.0))  # 0 on the pan axis (r = 0), where pan does not move the tip
    dq[:, 1], dq[:, 2], dq[:, 3] = dtilt, dd, delbow
    singular = (np.abs(r) < singular_tol) | (det < singular_tol**2) if lam2 == 0.0 else None
    if not arm.lock_prismatic:
        d_new = Q[:, 2] + dd
        out = (d_new < L.d_min) | (d_new > L.d_max)
        n_out = np.count_nonzero(out)
        if n_out:
            k = slice(None) if n_out == n else np.flatnonzero(out)
            sub = parts if n_out == n else tuple(v[k] for v in parts)
            dd_k = np.minimum(np.maximum(d_new[k], L.d_min), L.d_max) - Q[k, 2]
            # What is left once d has moved to its limit: e - J_d dd, J_d = (cos t, sin t) in the plane.
            rest = plane_step(sub, e_rad[k] - sub[1] * dd_k, e_z[k] - sub[2] * dd_k, 0.0, lam2)
            dq[k, 1], dq[k, 2], dq[k, 3] = rest[0], dd_k, rest[2]
            if singular is not None:
                singular[k] |= rest[3] < singular_tol**2
    return dq, singular


def null_vectors(Q):
    """Unit null vectors of the free arm's J for Q (N, 4): n = (0, -cos e, a sin e, a + cos e) / |.|.

    From the 3 x 3 minors of J (the generalised cross product of its rows); independent of pan and tilt, and
    never zero because a + cos e > 0 unless the arm is folded at d = 0, where n = (0, 1, 0, 0).
    """
    a = UPPER_ARM + Q[:, 2]
    c_e, s_e = np.cos(Q[:, 3]), np.sin(Q[:, 3])
    n = np.stack([np.zeros_like(a), -LOWER_ARM * c_e, a * s_e, a + LOWER_ARM * c_e], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def secondary_step(arm, q, dq, secondary):
    """The null-space motion N g for one configuration, shortened so d stays inside its limits."""
    g = secondary(q.copy())
    try:
        g = np.asarray(g, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"secondary must return a finite (4,) joint-space gradient, got {g!r}") from None
    if g.shape != (4,) or not np.all(np.isfinite(g)):
        raise ValueError(f"secondary must return a finite (4,) joint-space gradient, got {g!r}")
    n = null_vectors(q[None])[0]
    s = n * (n @ g)
    d_next = q[2] + dq[2]
    if s[2] != 0.0:
        room = (arm.q_max[2] if s[2] > 0.0 else arm.q_min[2]) - d_next
        s *= min(max(room / s[2], 0.0), 1.0)
    return s


# -- the iteration ------------------------------------------------------------------------------------------------

# Reason codes inside the iteration, indices into ``ik.REASONS``: converged, unreachable, singular, max_iterations.
CONVERGED, UNREACHABLE, SINGULAR, MAX_ITERATIONS = range(4)


def iterate(arm, P, Q, *, lam2, tol, max_iter, singular_tol, restart=None, secondary=None, settle=0,
            record=False):
    """Newton / DLS for all rows of P (N, 3) from Q (N, 4). Returns q, error, iterations, reason, iterates.

    ``reason`` holds the codes above; ``iterates`` (with ``record``, for N = 1) the path. A row stops when its
    error is below tol (and, with a secondary task, its null-space step too), when it hits a singular
    Jacobian (Newton only) or at max_iter. ``restart`` is None or a function ``(P, Q0, rho) -> Q`` (the
    closed-form solution nearest Q0): a row that is singular or has not converged after half the budget
    jumps there once (one iteration). With a secondary task the last ``settle`` iterations are plain.
    Every row still running at pass k has taken k steps, so a row stopping there has ``iterations = k``;
    the loop works on the running rows only and writes a row back when it stops.
    """
    n = P.shape[0]
    parts, e, norm = tip_error(np, Q.T, P.T)
    Q = Q.copy()
    if secondary is None and np.count_nonzero(norm < tol) == n:
        # A closed-form start is usually already within tol: one fk evaluation and done.
        return Q, norm, np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int8), Q[:1].copy()
    L = limits(arm)
    error = norm.copy()
    iterations = np.zeros(n, dtype=np.int64)
    reason = np.full(n, MAX_ITERATIONS, dtype=np.int8)
    path = np.empty((max_iter + 1, 4)) if record else None
    # The running rows: their indices into the outputs, their targets, iterates, starts, whether restarted.
    rows, P_run, Q_run, start, restarted = np.arange(n), P, Q.copy(), Q.copy(), np.zeros(n, dtype=bool)
    for k in range(max_iter + 1):
        if record:
            path[k] = Q_run[0]
        if k:
            parts, e, norm = tip_error(np, Q_run.T, P_run.T)
        done = tip_done = norm < tol
        if k == max_iter:
            stop, singular, dq = np.ones(rows.size, dtype=bool), None, None
        else:
            dq, singular = step(arm, Q_run, parts, e, lam2, L, singular_tol)
            if secondary is not None and k < max_iter - settle:
                s = secondary_step(arm, Q_run[0], dq[0], secondary)
                done = tip_done & (np.sqrt(s @ s) < tol)
                dq[0] += s
            if singular is not None:
                singular &= ~done
            if restart is not None and (k + 1 >= max_iter // 2
                                        or (singular is not None and np.count_nonzero(singular))):
                jump = ~tip_done & ~restarted
                if k + 1 < max_iter // 2:
                    jump &= singular
                if np.count_nonzero(jump):
                    j = np.flatnonzero(jump)
                    rho = np.sqrt(np.einsum("ij,ij->i", P_run[j], P_run[j]))
                    Q_run[j] = restart(P_run[j], start[j], rho)
                    restarted[j] = True
                    dq[j] = 0.0
                    singular = singular & ~jump if singular is not None else None
            stop = done | singular if singular is not None else done
        n_stop = np.count_nonzero(stop)
        if n_stop:
            i = rows[stop]
            Q[i], error[i], iterations[i] = Q_run[stop], norm[stop], k
            code = np.where(done[stop], CONVERGED, MAX_ITERATIONS)
            if singular is not None:
                code[singular[stop]] = SINGULAR
            reason[i] = code
            if n_stop == rows.size:
                break
            keep = ~stop
            rows, P_run, Q_run, start, restarted = rows[keep], P_run[keep], Q_run[keep], start[keep], restarted[keep]
            dq = dq[keep]
        Q_run = wrap(arm, Q_run + dq, L)
    return Q, error, iterations, reason, (path[: iterations[0] + 1].copy() if record else None)
