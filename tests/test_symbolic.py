"""The sympy derivations against the numeric package and against brute force.

sympy expression = numpy function (``Arm``, ``ballistics``) = central finite differences / a brute-force
sweep. The sympy builders are cached, so the expensive derivations run once for the whole file.
"""

import subprocess
import sys

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from basketbro_edu import Arm, ballistics, symbolic
from basketbro_edu.court import DEFAULT_HOOP, DEFAULT_RELEASE, G

FREE = Arm()
LOCKED = Arm(lock_prismatic=True)

# Hoops above (the default shot, and a steep lob), level with and below the default release point.
SHOTS = {
    "above": (DEFAULT_RELEASE, DEFAULT_HOOP),
    "steep above": (DEFAULT_RELEASE, np.array([1.5, 0.5, 4.0])),
    "level": (DEFAULT_RELEASE, np.array([4.0, 1.0, DEFAULT_RELEASE[2]])),
    "below": (DEFAULT_RELEASE, np.array([3.0, -1.0, -0.5])),
}

unit_batches = hnp.arrays(np.float64, (32, 4), elements=st.floats(0.0, 1.0))


def configurations(unit, arm=FREE):
    """Map a (N, 4) batch in [0, 1] onto the arm's joint box."""
    return arm.q_min + unit * (arm.q_max - arm.q_min)


def shot_vectors(release, hoop):
    d = np.asarray(hoop, float) - np.asarray(release, float)
    return d, np.hypot(d[0], d[1]), np.linalg.norm(d)


def evaluate(expr, d, t=1.0):
    """A ballistic expression at the shot d = hoop - release (D, L and alpha computed from d) and time t."""
    d, D, L = shot_vectors(np.zeros(3), d)
    return float(symbolic.ballistic_function(expr)(*d, D, L, G, t, np.arctan2(d[2], D)))


def v0_numeric(d, t, g=G):
    """The report's release velocity, written out in numpy, for times t (K,) -> (K, 3)."""
    t = np.atleast_1d(t)[:, None]
    return d / t + np.array([0.0, 0.0, 0.5 * g]) * t


# -- import and the chain -------------------------------------------------------------------------------


def test_importing_the_package_builds_no_sympy_expression():
    code = (
        "import sys, basketbro_edu\n"
        "assert 'sympy' not in sys.modules and 'basketbro_edu.symbolic' not in sys.modules\n"
        "s = basketbro_edu.symbolic\n"
        "assert s.fk_expr.cache_info().currsize == 0 and s.min_speed_derivation.cache_info().currsize == 0\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_chain_is_five_rigid_transforms_whose_product_is_the_tip_frame():
    chain = symbolic.chain()
    assert [factor.name for factor in chain] == [
        "Rz(theta_pan)", "Ry(-theta_tilt)", "Tx(1 + d)", "Ry(-theta_elbow)", "Tx(1)",
    ]  # fmt: skip
    q = dict(zip(symbolic.symbols(), [0.3, -0.7, 1.2, 2.1]))
    product = np.eye(4)
    for factor in chain:
        M = np.array(factor.matrix.subs(q), dtype=float)
        R = M[:3, :3]
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-14)
        assert np.isclose(np.linalg.det(R), 1.0)
        product = product @ M
    np.testing.assert_allclose(product, np.array(symbolic.transform_expr().subs(q), dtype=float), atol=1e-14)
    np.testing.assert_allclose(product[:3, 3], FREE.fk(list(q.values())), atol=1e-14)


def test_positive_tilt_raises_the_upper_arm_and_positive_elbow_raises_the_forearm():
    fk = symbolic.fk_function()
    assert fk([0.0, 0.1, 0.0, 0.0])[2] > 0
    assert fk([0.0, 0.0, 0.0, 0.1])[2] > 0
    assert fk([0.0, 0.0, 0.0, 0.1])[2] < fk([0.0, 0.1, 0.0, 0.0])[2]  # elbow lifts only the forearm


def test_fk_expr_is_the_readme_formula():
    pan, tilt, d, elbow = symbolic.symbols()
    assert all(s.is_real for s in (pan, tilt, d, elbow))
    r = (1 + d) * sp.cos(tilt) + sp.cos(tilt + elbow)
    z = (1 + d) * sp.sin(tilt) + sp.sin(tilt + elbow)
    expected = sp.Matrix([r * sp.cos(pan), r * sp.sin(pan), z])
    assert (symbolic.fk_expr() - expected).applyfunc(sp.simplify) == sp.zeros(3, 1)
    assert sp.simplify(symbolic.reach_expr() - r) == 0


# -- sympy = numpy = finite differences ---------------------------------------------------------------


@given(unit_batches)
def test_sympy_fk_equals_arm_fk(unit):
    Q = configurations(unit)
    np.testing.assert_allclose(symbolic.fk_function()(Q), FREE.fk(Q), atol=1e-12)
    np.testing.assert_allclose(symbolic.fk_function()(Q[0]), FREE.fk(Q[0]), atol=1e-12)


@given(unit_batches)
def test_sympy_jacobian_equals_arm_jacobian_equals_central_differences(unit):
    Q = configurations(unit)
    J_sym = symbolic.jacobian_function()(Q)
    np.testing.assert_allclose(J_sym, FREE.jacobian(Q), atol=1e-12)
    h = 1e-6
    J_fd = np.stack([(FREE.fk(Q + h * e) - FREE.fk(Q - h * e)) / (2 * h) for e in np.eye(4)], axis=-1)
    np.testing.assert_allclose(J_sym, J_fd, atol=1e-8)


def test_jacobian_expr_is_the_derivative_of_fk_expr_column_by_column():
    J, p = symbolic.jacobian_expr(), symbolic.fk_expr()
    assert J.shape == (3, 4)
    for j, q_j in enumerate(symbolic.symbols()):
        assert (J[:, j] - p.diff(q_j)).applyfunc(sp.simplify) == sp.zeros(3, 1)


def test_lambdified_functions_check_their_input():
    with pytest.raises(ValueError, match="q must be"):
        symbolic.fk_function()([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="q must be"):
        symbolic.jacobian_function()([0.0, np.nan, 0.0, 0.0])


# -- singular sets --------------------------------------------------------------------------------------


def on_pan_axis(d, elbow):
    """The tilt that puts the tip on the pan axis: r = R cos(tilt + phi) = 0 with phi = atan2(sin e, 1 + d + cos e)."""
    return np.pi / 2 - np.arctan2(np.sin(elbow), 1 + d + np.cos(elbow))


def test_the_minor_without_the_pan_column_vanishes_and_the_others_share_the_reach():
    minors = symbolic.jacobian_minors()
    assert minors[("theta_tilt", "d", "theta_elbow")] == 0
    r = sp.expand(symbolic.reach_expr())
    for columns, minor in minors.items():
        if columns[0] == "theta_pan":
            quotient, remainder = sp.div(sp.expand(minor), r)
            assert remainder == 0 and quotient != 0, columns


@given(unit_batches)
def test_manipulability_squared_expr_is_det_JJT_numerically(unit):
    Q = configurations(unit)
    J = symbolic.jacobian_function()(Q)
    det_numeric = np.linalg.det(J @ np.swapaxes(J, 1, 2))
    value = symbolic.joint_function(symbolic.manipulability_squared_expr())(Q)
    np.testing.assert_allclose(value, det_numeric, atol=1e-9, rtol=1e-9)
    np.testing.assert_allclose(np.sqrt(value), FREE.manipulability(Q), atol=1e-7)


def test_free_arm_singular_factors_are_named():
    factors = symbolic.singular_sets()
    assert [f.name for f in factors] == ["tip on the pan axis", "collapsed upper arm (outside the limits)"]
    assert all(isinstance(f, symbolic.SingularFactor) and f.meaning for f in factors)
    tip, collapsed = factors
    assert sp.simplify(tip.expr - symbolic.reach_expr()) == 0
    # det(J J^T) is r^2 times the second factor, exactly.
    assert sp.simplify(symbolic.manipulability_squared_expr() - tip.expr**2 * collapsed.expr) == 0


@given(hnp.arrays(np.float64, (32, 3), elements=st.floats(0.0, 1.0)))
def test_free_arm_is_singular_exactly_on_the_pan_axis(unit):
    pan = -np.pi + 2 * np.pi * unit[:, 0]
    d = 3.0 * unit[:, 1]
    elbow = -np.pi + 2 * np.pi * unit[:, 2]
    Q = np.stack([pan, on_pan_axis(d, elbow), d, elbow], axis=1)
    tip = symbolic.singular_sets()[0]
    np.testing.assert_allclose(tip.evaluate(Q), 0.0, atol=1e-12)
    np.testing.assert_allclose(FREE.fk(Q)[:, :2], 0.0, atol=1e-12)
    np.testing.assert_allclose(FREE.manipulability(Q), 0.0, atol=1e-6)
    # Off the axis: manipulability = |r| sqrt(S) >= |r| > 0 because S >= 1 on the joint box.
    Q_off = Q.copy()
    Q_off[:, 1] += 0.5
    r = tip.evaluate(Q_off)
    assert np.all(FREE.manipulability(Q_off) >= np.abs(r) - 1e-9)
    assert np.all(FREE.manipulability(Q_off)[np.abs(r) > 1e-3] > 0)


def test_collapsed_upper_arm_factor_vanishes_only_outside_the_limits():
    d, elbow = symbolic.symbols()[2], symbolic.symbols()[3]
    collapsed = symbolic.singular_sets()[1]
    cofactors = [sp.cancel(m / symbolic.reach_expr()) for m in symbolic.jacobian_minors().values() if m != 0]
    solutions = sp.solve(cofactors, [d, elbow], dict=True)
    assert solutions and all(s[d] == -1 and sp.cos(s[elbow]) == 0 for s in solutions)
    assert sp.simplify(collapsed.expr.subs({d: -1, elbow: sp.pi / 2})) == 0
    dd, ee = np.meshgrid(np.linspace(0.0, 3.0, 301), np.linspace(-np.pi, np.pi, 721))
    Q = np.stack([np.zeros(dd.size), np.zeros(dd.size), dd.ravel(), ee.ravel()], axis=1)
    values = collapsed.evaluate(Q)
    assert values.min() >= 1.0 - 1e-12
    assert np.isclose(values.min(), 1.0)  # at d = 0, elbow folded


def test_locked_arm_det_factors_into_reach_and_sin_elbow():
    pan, tilt, d, elbow = symbolic.symbols()
    det = symbolic.locked_jacobian_det_expr()
    assert not det.has(d)
    assert sp.simplify(det + (sp.cos(tilt) + sp.cos(tilt + elbow)) * sp.sin(elbow)) == 0
    factors = symbolic.singular_sets(lock_prismatic=True)
    assert [f.name for f in factors] == ["tip on the pan axis", "elbow straight or folded"]
    assert factors[1].expr == sp.sin(elbow)
    assert sp.simplify(symbolic.manipulability_squared_expr(lock_prismatic=True) - det**2) == 0


@given(unit_batches)
def test_locked_det_equals_numeric_det_of_the_active_jacobian(unit):
    Q = configurations(unit, LOCKED)
    det = symbolic.joint_function(symbolic.locked_jacobian_det_expr())(Q)
    np.testing.assert_allclose(det, np.linalg.det(LOCKED.active_jacobian(Q)), atol=1e-12)
    np.testing.assert_allclose(np.abs(det), LOCKED.manipulability(Q), atol=1e-7)


@given(hnp.arrays(np.float64, (32, 2), elements=st.floats(0.0, 1.0)))
def test_locked_arm_is_singular_with_the_elbow_in_line_or_the_tip_on_the_axis(unit):
    pan, tilt = -np.pi + 2 * np.pi * unit.T
    zero = np.zeros_like(pan)
    tip, elbow_in_line = symbolic.singular_sets(lock_prismatic=True)
    for elbow in (0.0, np.pi, -np.pi):
        Q = np.stack([pan, tilt, zero, zero + elbow], axis=1)
        np.testing.assert_allclose(elbow_in_line.evaluate(Q), 0.0, atol=1e-12)
        np.testing.assert_allclose(LOCKED.manipulability(Q), 0.0, atol=1e-6)
    elbow = -np.pi + 2 * np.pi * unit[:, 1]
    Q = np.stack([pan, on_pan_axis(0.0, elbow), zero, elbow], axis=1)
    np.testing.assert_allclose(tip.evaluate(Q), 0.0, atol=1e-12)
    np.testing.assert_allclose(LOCKED.manipulability(Q), 0.0, atol=1e-6)


def test_locked_arm_is_well_conditioned_away_from_its_singular_sets():
    Q = configurations(np.random.default_rng(7).random((2000, 4)), LOCKED)
    tip, elbow_in_line = symbolic.singular_sets(lock_prismatic=True)
    away = (np.abs(tip.evaluate(Q)) > 0.1) & (np.abs(elbow_in_line.evaluate(Q)) > 0.1)
    assert away.sum() > 1000
    assert np.all(LOCKED.manipulability(Q[away]) > 0.01 - 1e-12)


# -- ballistics: the minimum-speed shot --------------------------------------------------------------


def test_min_speed_flight_time_is_sqrt_2L_over_g_symbolically():
    s = symbolic.ballistic_symbols()
    t_star = symbolic.min_speed_flight_time_expr()
    assert sp.simplify(t_star - sp.sqrt(2 * s.L / s.g)) == 0
    steps = symbolic.min_speed_derivation()
    assert sp.simplify(steps.speed_squared.subs(s.dx**2, s.L**2 - s.dy**2 - s.dz**2) - steps.speed_squared_in_L) == 0
    assert sp.simplify(steps.derivative.subs(s.t, t_star)) == 0
    assert len(steps.candidates) == 4
    assert [bool(c.is_positive) for c in steps.candidates].count(True) == 1
    assert all(sp.simplify(c**4 - t_star**4) == 0 for c in steps.candidates)  # the report's "four solutions"
    assert steps.curvature.is_positive


def test_companion_closed_forms_symbolically():
    s = symbolic.ballistic_symbols()
    assert sp.simplify(symbolic.min_speed_squared_expr() - s.g * (s.L + s.dz)) == 0
    assert sp.simplify(symbolic.launch_angle_expr() - (sp.pi / 4 + s.alpha / 2)) == 0
    assert symbolic.arrival_dot_launch_expr() == 0
    assert sp.simplify(symbolic.arrival_dot_launch_expr(at_min_speed=False).subs(s.t, 1) - (s.L**2 - s.g**2 / 4)) == 0
    assert sp.simplify(symbolic.entry_angle_expr() - sp.atan((s.g * s.t**2 / 2 - s.dz) / s.D)) == 0


@pytest.mark.parametrize("name", SHOTS)
def test_min_speed_shot_matches_a_brute_force_search_over_flight_times(name):
    d, _, _ = shot_vectors(*SHOTS[name])
    t_star = evaluate(symbolic.min_speed_flight_time_expr(), d)
    v_star2 = evaluate(symbolic.min_speed_squared_expr(), d)
    t = np.linspace(0.01, 5.0, 200_001)
    speed2 = np.sum(v0_numeric(d, t) ** 2, axis=1)
    i = np.argmin(speed2)
    assert abs(t[i] - t_star) < 2 * (t[1] - t[0])
    assert np.isclose(speed2[i], v_star2, rtol=1e-8)


@pytest.mark.parametrize("name", SHOTS)
def test_min_speed_and_launch_angle_match_a_brute_force_sweep_of_launch_angles(name):
    d, D, _ = shot_vectors(*SHOTS[name])
    alpha = np.arctan2(d[2], D)
    theta = np.linspace(-np.pi / 2 + 1e-6, np.pi / 2 - 1e-6, 400_001)
    rising = D * np.tan(theta) > d[2]  # only launch angles above the line of sight reach the hoop
    theta = theta[rising]
    # z(D) = D tan(theta) - g D^2 / (2 v^2 cos^2 theta) = dz, solved for the speed v at each angle.
    speed2 = G * D**2 / (2 * np.cos(theta) ** 2 * (D * np.tan(theta) - d[2]))
    i = np.argmin(speed2)
    v_star2 = evaluate(symbolic.min_speed_squared_expr(), d)
    launch = evaluate(symbolic.launch_angle_expr(), d)
    assert np.isclose(speed2[i], v_star2, rtol=1e-8)
    assert abs(theta[i] - launch) < 1e-4
    assert np.isclose(launch, np.radians(45) + alpha / 2)


shots = st.tuples(
    st.floats(-6, 6), st.floats(-6, 6), st.floats(-4, 4)
).filter(lambda d: np.hypot(d[0], d[1]) > 0.1)


@given(shots)
def test_launch_angle_tangent_and_perpendicular_velocities_numerically(d):
    d = np.array(d)
    D, L = np.hypot(d[0], d[1]), np.linalg.norm(d)
    alpha = np.arctan2(d[2], D)
    t_star = np.sqrt(2 * L / G)
    v0 = v0_numeric(d, t_star)[0]
    v_arrival = v0 + np.array([0.0, 0.0, -G]) * t_star
    launch = np.arctan2(v0[2], np.hypot(v0[0], v0[1]))
    assert np.isclose(launch, np.pi / 4 + alpha / 2, atol=1e-12)
    tangent = evaluate(symbolic.launch_tangent_expr(), d)
    assert np.isclose(np.tan(launch), tangent, rtol=1e-10)
    assert abs(v0 @ v_arrival) < 1e-9 * (v0 @ v0)
    # Away from t* they are not perpendicular: v0 . v(t) is positive before t*, negative after.
    dots = []
    for t in (0.5 * t_star, 2.0 * t_star):
        v0_t = v0_numeric(d, t)[0]
        dots.append(evaluate(symbolic.arrival_dot_launch_expr(at_min_speed=False), d, t))
        assert np.isclose(dots[-1], v0_t @ (v0_t + np.array([0, 0, -G]) * t))
    assert dots[0] > 0 > dots[1]


@given(shots, st.floats(0.05, 4.0))
def test_entry_angle_expr_matches_the_arrival_velocity(d, t):
    d = np.array(d)
    v_arrival = v0_numeric(d, t)[0] + np.array([0.0, 0.0, -G]) * t
    expected = np.arctan2(-v_arrival[2], np.hypot(v_arrival[0], v_arrival[1]))
    beta = evaluate(symbolic.entry_angle_expr(), d, t)
    assert np.isclose(beta, expected, atol=1e-12)


# -- sympy = basketbro_edu.ballistics ---------------------------------------------------------------------


@given(shots, shots, st.floats(0.05, 4.0))
def test_symbolic_and_numeric_ballistics_agree(release, d, t):
    release, d = np.array(release), np.array(d)
    hoop = release + d
    t_star = ballistics.min_speed_flight_time(release, hoop)
    assert np.isclose(t_star, evaluate(symbolic.min_speed_flight_time_expr(), d), rtol=1e-12)
    v_star2 = evaluate(symbolic.min_speed_squared_expr(), d)
    assert np.isclose(ballistics.min_release_speed(release, hoop) ** 2, v_star2, rtol=1e-12, atol=1e-12)
    beta = evaluate(symbolic.entry_angle_expr(), d, t)
    assert np.isclose(ballistics.entry_angle(release, hoop, t), beta, atol=1e-12)
    launch = evaluate(symbolic.launch_angle_expr(), d)
    assert np.isclose(ballistics.min_speed_launch_angle(release, hoop), launch, atol=1e-12)
    v0 = ballistics.release_velocity(release, hoop, t_star)
    assert abs(v0 @ ballistics.arrival_velocity(release, hoop, t_star)) < 1e-9 * (v0 @ v0)


# -- the report's printed closed form ----------------------------------------------------------------


def test_report_formula_is_transcribed_term_by_term():
    expr = symbolic.report_flight_time_expr()
    coefficient, root = expr.as_coeff_Mul()
    assert coefficient == sp.Float("0.225762")
    radicand = root.args[0]
    assert len(radicand.args) == 15  # as printed, duplicates (4 h_z^2 twice, 1 twice) included
    hx, hy, hz, rx, ry, rz = symbolic.report_symbols()
    assert sp.expand(radicand - (8 * (hx - rx) ** 2 + 8 * (hy - ry) ** 2 + 4 * (hz - rz) ** 2
                                 + 4 * hz**2 - 2 * hz - 2 * rz + 2)) == 0  # fmt: skip


def test_report_formula_disagrees_with_t_star_for_the_default_shot():
    release, hoop = DEFAULT_RELEASE, DEFAULT_HOOP
    t_report = symbolic.report_flight_time(release, hoop)
    t_star = ballistics.min_speed_flight_time(release, hoop)
    relative = abs(t_report - t_star) / t_star
    assert relative > 0.5
    # At the report's flight time the release is not the slowest: the sympy minimum beats it.
    d = hoop - release
    assert np.sum(v0_numeric(d, t_report) ** 2) > np.sum(v0_numeric(d, t_star) ** 2) * 1.5


def test_report_formula_is_not_a_function_of_hoop_minus_release_nor_dimensionally_consistent():
    release, hoop = DEFAULT_RELEASE, DEFAULT_HOOP
    shift = np.array([1.0, -2.0, 0.5])
    t_star = ballistics.min_speed_flight_time
    assert np.isclose(t_star(release + shift, hoop + shift), t_star(release, hoop))
    assert not np.isclose(symbolic.report_flight_time(release + shift, hoop + shift),
                          symbolic.report_flight_time(release, hoop), rtol=1e-3)  # fmt: skip
    # Doubling every length must scale a flight time by sqrt(2) (t^2 g / L is dimensionless).
    k = 2.0
    assert np.isclose(t_star(k * release, k * hoop) / t_star(release, hoop), np.sqrt(k))
    ratio = symbolic.report_flight_time(k * release, k * hoop) / symbolic.report_flight_time(release, hoop)
    assert not np.isclose(ratio, np.sqrt(k), rtol=1e-2)


def test_report_flight_time_is_vectorised_and_checks_its_input():
    releases = np.array([DEFAULT_RELEASE, DEFAULT_RELEASE + 1.0])
    both = symbolic.report_flight_time(releases, DEFAULT_HOOP)
    assert both.shape == (2,)
    assert np.isclose(both[0], symbolic.report_flight_time(DEFAULT_RELEASE, DEFAULT_HOOP))
    with pytest.raises(ValueError, match="release must be"):
        symbolic.report_flight_time([0.0, np.nan, 1.0], DEFAULT_HOOP)
    with pytest.raises(ValueError, match="hoop must be"):
        symbolic.report_flight_time(DEFAULT_RELEASE, [1.0, 2.0])
