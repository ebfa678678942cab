"""Specification of basketbro_edu.ik: reachability, the closed-form family, Newton / DLS, redundancy."""

import ast
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, note, settings
from hypothesis import strategies as st

from basketbro_edu import Arm, IKResult, ik

FREE, LOCKED = Arm(), Arm(lock_prismatic=True)
ANGLE = st.floats(-np.pi, np.pi)
Q_STRATEGY = st.tuples(ANGLE, ANGLE, st.floats(0.0, 3.0), ANGLE).map(np.array)
TOL = 1e-10


def random_q(arm, n, seed):
    return np.random.default_rng(seed).uniform(arm.q_min, arm.q_max, size=(n, 4))


def random_points(n, r_lo, r_hi, seed):
    rng = np.random.default_rng(seed)
    directions = rng.normal(size=(n, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    return directions * rng.uniform(r_lo, r_hi, size=(n, 1))


def assert_solved(arm, P, batch):
    assert np.all(batch.converged) and np.all(batch.reason == "converged")
    np.testing.assert_array_less(np.linalg.norm(arm.fk(batch.q) - P, axis=1), TOL)  # recomputed, not trusted
    np.testing.assert_allclose(batch.error, np.linalg.norm(arm.fk(batch.q) - P, axis=1), atol=1e-14)
    assert np.all(arm.within_limits(batch.q))
    if arm.lock_prismatic:
        assert np.all(batch.q[:, 2] == 0.0)


# -- the round trip FK -> IK -> FK ----------------------------------------------------------------------------


@pytest.mark.parametrize("arm", [FREE, LOCKED], ids=["free", "locked"])
@pytest.mark.parametrize("method", ["newton", "dls"])
def test_round_trip_on_thousands_of_configurations(arm, method):
    Q = random_q(arm, 5000, seed=11)
    if arm.lock_prismatic:
        Q[:, 2] = 0.0
    P = arm.fk(Q)
    assert_solved(arm, P, arm.ik_many(P, method=method))


@pytest.mark.parametrize("arm", [FREE, LOCKED], ids=["free", "locked"])
@pytest.mark.parametrize("method", ["newton", "dls"])
def test_round_trip_newton_from_home_as_in_the_report(arm, method):
    # Plain iteration from home, restarting from the closed form only when it stalls.
    Q = random_q(arm, 2000, seed=12)
    Q[:, 2] *= not arm.lock_prismatic
    P = arm.fk(Q)
    batch = arm.ik_many(P, method=method, start="q0")
    assert_solved(arm, P, batch)
    assert np.median(batch.iterations) > 2  # it really iterated


@given(Q_STRATEGY, st.booleans(), st.sampled_from(["closed_form", "q0"]))
def test_solve_round_trip_property(q, locked, start):
    arm = LOCKED if locked else FREE
    q = q.copy()
    if locked:
        q[2] = 0.0
    p = arm.fk(q)
    result = arm.ik(p, start=start)
    assert isinstance(result, IKResult)
    assert result.reason == "converged" and result.converged
    assert np.linalg.norm(arm.fk(result.q) - p) < TOL and result.error < TOL
    assert arm.within_limits(result.q) and (not locked or result.q[2] == 0.0)
    assert result.iterates.shape == (result.iterations + 1, 4)
    np.testing.assert_array_equal(result.iterates[-1], result.q)


def test_single_and_batch_agree():
    Q = random_q(FREE, 50, seed=13)
    P = FREE.fk(Q)
    batch = FREE.ik_many(P, start="q0")
    for i in range(0, 50, 7):
        single = FREE.ik(P[i], start="q0")
        np.testing.assert_allclose(single.q, batch.q[i], atol=1e-12)
        assert single.iterations == batch.iterations[i]


def test_the_arm_methods_are_the_one_spelling_and_ik_does_not_import_the_arm():
    p = [1.0, -0.5, 0.7]
    assert FREE.ik(p).reason == "converged" and FREE.ik_many([p, p]).q.shape == (2, 4)
    assert FREE.reachable(p) and FREE.ik_solutions(p).reachable
    for second_spelling in ("solve", "solve_many", "solutions", "reachable"):
        assert not hasattr(ik, second_spelling)
    package = Path(ik.__file__).parent
    for module in ("arm", "ik", "_kernels", "urdf"):
        tree = ast.parse((package / f"{module}.py").read_text(encoding="utf-8"))
        imports = [node for node in ast.walk(tree) if isinstance(node, (ast.Import, ast.ImportFrom))]
        assert all(node in tree.body for node in imports), f"{module} imports inside a function"
        if module in ("ik", "_kernels"):
            imported = {(node.module, alias.name) for node in imports if isinstance(node, ast.ImportFrom)
                        for alias in node.names}
            assert not any(name == "arm" or (source or "").endswith("arm") for source, name in imported), module


def test_iterates_record_the_path_from_home():
    result = FREE.ik([0.5, 1.5, 1.0], start="q0")
    assert result.iterations > 2 and result.iterates.shape == (result.iterations + 1, 4)
    np.testing.assert_array_equal(result.iterates[0], FREE.home)
    errors = np.linalg.norm(FREE.fk(result.iterates) - [0.5, 1.5, 1.0], axis=1)
    assert errors[-1] < TOL <= errors[-2]  # stops at the first iterate within tolerance


def test_q0_picks_the_nearby_branch():
    p = [1.0, 0.0, 1.0]
    family = LOCKED.ik_solutions(p)
    for branch in family.configurations:
        np.testing.assert_allclose(LOCKED.ik(p, q0=branch + 0.05).q, branch, atol=1e-9)


@given(Q_STRATEGY, Q_STRATEGY, st.booleans(), st.sampled_from(["newton", "dls"]))
def test_the_plain_lesson_step_is_the_step_the_fast_solver_takes(q0, q_target, locked, method):
    # ik.newton_step / ik.dls_step (np.linalg, one q) against the closed-form batched kernel: replay every
    # step of the solver's path from the iterate it was taken at. Where the joints that move (with d frozen
    # at a limit: pan, tilt, elbow) are singular the step is ill-defined, and Newton stops there anyway.
    arm = LOCKED if locked else FREE
    q0, q_target = q0 * [1, 1, not locked, 1], q_target * [1, 1, not locked, 1]
    p = arm.fk(q_target)
    result = arm.ik(p, q0, start="q0", restart=False, method=method, max_iter=20)
    plain = ik.newton_step if method == "newton" else ik.dls_step
    for k in range(result.iterations):
        q = result.iterates[k]
        J = arm.jacobian(q)
        if min(np.linalg.svd(J[:, columns], compute_uv=False)[-1] for columns in ([0, 1, 3], arm.active)) < 1e-3:
            break
        dq = plain(arm, q, p)
        moved = ik.into_limits(arm, q + dq) - result.iterates[k + 1]
        moved[[0, 1, 3]] = (moved[[0, 1, 3]] + np.pi) % (2 * np.pi) - np.pi  # the same angle, wrapped
        assert np.all(np.abs(moved) <= 1e-9 * (1.0 + np.abs(dq).max())), (k, moved)


def test_the_plain_steps_converge_like_the_report_says():
    # Newton's step is exact to first order: the error falls quadratically; DLS stays finite where J is singular.
    q, p = np.array([0.3, -0.8, 1.0, 1.2]), np.array([1.5, 1.0, 0.5])
    errors = []
    for _ in range(7):
        errors.append(np.linalg.norm(FREE.fk(q) - p))
        q = ik.into_limits(FREE, q + ik.newton_step(FREE, q, p))
    assert errors[-1] < 1e-14 and all(errors[k + 1] < errors[k] ** 1.5 for k in range(2, 5))
    straight = np.zeros(4)
    assert np.all(np.isfinite(ik.dls_step(LOCKED, straight, [1.0, 1.0, 0.5])))
    with pytest.raises(ValueError, match="^damping must be"):
        ik.dls_step(FREE, straight, p, damping=-1.0)


# -- reasons other than "converged" ------------------------------------------------------------------------


@pytest.mark.parametrize("arm, radius", [(FREE, 5.0), (LOCKED, 2.0)], ids=["free", "locked"])
def test_unreachable_targets_are_refused_before_iterating(arm, radius):
    P = random_points(500, radius * (1 + 1e-12), 3 * radius, seed=14)
    batch = arm.ik_many(P)
    assert np.all(batch.reason == "unreachable") and not batch.converged.any()
    assert np.all(batch.iterations == 0) and np.all(batch.error > 0)
    assert not arm.reachable(P).any()
    single = arm.ik(P[0], start="q0")
    assert (single.reason, single.iterations, single.converged) == ("unreachable", 0, False)
    assert single.iterates.shape == (1, 4) and arm.within_limits(single.q)


def test_reachability_is_the_exact_shell():
    shell = Arm(q_min=[-np.pi, -np.pi, 1.0, -np.pi], q_max=[np.pi, np.pi, 2.0, np.pi], home=[0, -1.0, 1.5, 1.0])
    # With d in [1, 2] the upper arm is 2 to 3 m long: reach |p| in [1, 4] m.
    for arm, lo, hi in [(FREE, 0.0, 5.0), (LOCKED, 0.0, 2.0), (shell, 1.0, 4.0)]:
        u = np.array([0.6, 0.0, 0.8])
        assert arm.reachable(u * hi) and not arm.reachable(u * hi * (1 + 1e-12))
        assert arm.reachable(u * lo) and (lo == 0 or not arm.reachable(u * lo * (1 - 1e-12)))
    P = random_points(3000, 0.0, 5.0, seed=15)
    rho = np.linalg.norm(P, axis=1)
    np.testing.assert_array_equal(shell.reachable(P), (rho >= 1.0) & (rho <= 4.0))
    inside = shell.reachable(P)
    batch = shell.ik_many(P)
    assert_solved(shell, P[inside], shell.ik_many(P[inside]))
    assert np.all(batch.reason[~inside] == "unreachable")


def test_singular_start_without_restart_reports_singular():
    # Locked arm, elbow straight: det J = -a r sin(elbow) = 0, so Newton cannot take its first step.
    p, q0 = [1.0, 1.0, 0.5], [0.0, 0.0, 0.0, 0.0]
    result = LOCKED.ik(p, q0=q0, start="q0", restart=False)
    assert (result.reason, result.converged, result.iterations) == ("singular", False, 0)
    assert LOCKED.ik(p, q0=q0, start="q0").reason == "converged"  # the closed-form restart
    # Damped least squares steps through the singular start.
    assert LOCKED.ik(p, q0=q0, start="q0", method="dls", restart=False).reason == "converged"


def test_budget_exhausted_reports_max_iterations():
    result = FREE.ik([-1.0, -2.0, 1.5], start="q0", max_iter=2, restart=False)
    assert (result.reason, result.converged, result.iterations) == ("max_iterations", False, 2)
    assert result.error > TOL and result.iterates.shape == (3, 4) and FREE.within_limits(result.q)
    batch = FREE.ik_many([[-1.0, -2.0, 1.5]], start="q0", max_iter=2, restart=False)
    assert batch.reason.tolist() == ["max_iterations"] and batch.iterations.tolist() == [2]


# -- the closed-form family ------------------------------------------------------------------------------------


@pytest.mark.parametrize("arm", [FREE, LOCKED], ids=["free", "locked"])
def test_every_branch_at_every_extension_reaches_the_target(arm):
    rng = np.random.default_rng(16)
    for p in random_points(300, 0.0, 5.0 if arm is FREE else 2.0, seed=17):
        family = arm.ik_solutions(p)
        lo, hi = family.d_interval
        assert family.reachable and lo <= hi
        for d in (lo, hi, rng.uniform(lo, hi), family.default_d):
            branches = family.at(d)
            assert 1 <= len(branches) <= 4 and len(family.labels_at(d)) == len(branches)
            np.testing.assert_allclose(arm.fk(branches), np.tile(p, (len(branches), 1)), atol=1e-12)
            assert np.all(arm.within_limits(branches)) and np.all(branches[:, 2] == d)
        assert len(family.configurations) == 4 and lo < family.default_d < hi or lo == hi


def test_family_interval_and_flip_structure():
    p = np.array([1.2, -2.0, 2.5])  # |p| = 3.41 m: d from |p| - 2 to 3 m
    family = FREE.ik_solutions(p)
    np.testing.assert_allclose(family.d_interval, (np.linalg.norm(p) - 2.0, 3.0))
    down, up, flip_down, flip_up = family.configurations
    assert family.labels == ("elbow down", "elbow up", "flipped pan, elbow down", "flipped pan, elbow up")
    wrap = lambda angle: (angle + np.pi) % (2 * np.pi) - np.pi  # noqa: E731
    for base, flip in ((down, flip_down), (up, flip_up)):
        assert wrap(flip[0] - base[0] - np.pi) == pytest.approx(0.0, abs=1e-12)
        assert wrap(flip[1] - (np.pi - base[1])) == pytest.approx(0.0, abs=1e-12)
        assert wrap(flip[3] + base[3]) == pytest.approx(0.0, abs=1e-12)
    # Elbow up: the elbow point lies above the shoulder-tip line (in the arm's plane, tip x elbow > 0).
    h = np.linalg.norm(p[:2])
    side = lambda q: h * np.sin(q[1]) - p[2] * np.cos(q[1])  # noqa: E731
    assert side(up) > 0 > side(down)
    # The flip is the same physical pose: the elbow point is where the base branch puts it.
    elbow_point = lambda q: (1 + q[2]) * np.array(  # noqa: E731
        [np.cos(q[1]) * np.cos(q[0]), np.cos(q[1]) * np.sin(q[0]), np.sin(q[1])])
    np.testing.assert_allclose(elbow_point(flip_up), elbow_point(up), atol=1e-12)
    np.testing.assert_allclose(elbow_point(flip_down), elbow_point(down), atol=1e-12)
    # At the straight end of the interval elbow up and down coincide: two branches remain.
    assert len(family.at(family.d_interval[0])) == 2
    with pytest.raises(ValueError, match="^d must"):
        family.at(family.d_interval[0] - 0.1)


def test_family_on_the_pan_axis_uses_home_pan():
    family = FREE.ik_solutions([0.0, 0.0, -1.5])
    np.testing.assert_allclose(family.configurations[:2, 0], FREE.home[0])
    np.testing.assert_allclose(FREE.fk(family.configurations), np.tile([0.0, 0.0, -1.5], (4, 1)), atol=1e-12)


def test_locked_family_and_unreachable_family():
    family = LOCKED.ik_solutions([0.3, 0.4, 1.0])
    assert family.d_interval == (0.0, 0.0) and np.all(family.configurations[:, 2] == 0.0)
    empty = LOCKED.ik_solutions([0.0, 0.0, 2.5])
    assert not empty.reachable and empty.configurations.shape == (0, 4) and empty.at(0.0).shape == (0, 4)


def test_narrow_revolute_limits_keep_solutions_inside():
    arm = Arm(q_min=[-1.0, -1.5, 0.0, 0.0], q_max=[1.0, 1.5, 3.0, 2.5], home=[0.0, -0.5, 0.5, 1.0])
    Q = random_q(arm, 400, seed=18)
    P = arm.fk(Q)
    assert arm.reachable(P).all()
    assert_solved(arm, P, arm.ik_many(P))
    for p in P[:20]:
        family = arm.ik_solutions(p)
        assert np.all(arm.within_limits(family.configurations))
    assert not arm.reachable([-1.0, 0.0, 0.0])  # behind the arm: pan cannot turn there


# -- redundancy: the null space and secondary tasks ------------------------------------------------------------


@given(Q_STRATEGY)
def test_null_space_is_in_the_kernel_of_the_jacobian(q):
    n = ik.null_space(FREE, q)
    assert n.shape == (4,) and np.linalg.norm(n) == pytest.approx(1.0) and n[3] >= 0.0
    np.testing.assert_allclose(FREE.jacobian(q) @ n, 0.0, atol=1e-12)


def test_null_space_projector_properties():
    Q = random_q(FREE, 300, seed=19)
    N = ik.null_space_projector(FREE, Q)
    J = FREE.jacobian(Q)
    n = ik.null_space(FREE, Q)
    np.testing.assert_allclose(J @ N, 0.0, atol=1e-10)
    np.testing.assert_allclose(N @ N, N, atol=1e-10)
    np.testing.assert_allclose(N, np.swapaxes(N, -1, -2), atol=1e-12)
    np.testing.assert_allclose(N, n[:, :, None] * n[:, None, :], atol=1e-9)  # rank one off the pan axis
    assert ik.null_space(LOCKED, Q[0]) is None
    np.testing.assert_allclose(ik.null_space_projector(LOCKED, Q[0] * [1, 1, 0, 1]), 0.0, atol=1e-10)


def test_null_space_motion_leaves_the_tip_still_to_first_order():
    rng = np.random.default_rng(20)
    for q in random_q(FREE, 50, seed=21):
        g = rng.normal(size=4)
        direction = ik.null_space_projector(FREE, q) @ g
        drift = [np.linalg.norm(FREE.fk(q + eps * direction) - FREE.fk(q)) for eps in (1e-3, 5e-4)]
        general = np.linalg.norm(FREE.fk(q + 1e-3 * g) - FREE.fk(q))
        assert drift[0] < 1e-5 * max(1.0, np.linalg.norm(g) ** 2) and drift[0] < 0.01 * general
        assert drift[0] / drift[1] == pytest.approx(4.0, rel=0.05)  # second order in eps


def test_manipulability_gradient_matches_finite_differences():
    for q in random_q(FREE, 200, seed=22):
        r = (1 + q[2]) * np.cos(q[1]) + np.cos(q[1] + q[3])
        if abs(r) < 1e-3:
            continue  # |r| has a kink on the pan axis
        numeric = [(FREE.manipulability(q + h) - FREE.manipulability(q - h)) / 2e-6 for h in np.eye(4) * 1e-6]
        np.testing.assert_allclose(ik.manipulability_gradient(FREE, q), numeric, atol=1e-6)


def interior_targets(n, seed):
    """Targets whose reaching interval of d is wide (|p| between 2.3 and 4.5 m), so the self-motion has room."""
    return random_points(n, 2.3, 4.5, seed)


def test_secondary_changes_the_solution_but_not_the_tip():
    def lean(q):  # any callable gradient: push the tilt up
        return np.array([0.0, 0.3, 0.0, 0.0])

    for objective in (ik.toward_home(FREE), ik.avoid_singularities(FREE), lean):
        for p in interior_targets(20, seed=23):
            plain, moved = FREE.ik(p), FREE.ik(p, secondary=objective)
            assert moved.reason == "converged" and np.linalg.norm(FREE.fk(moved.q) - p) < TOL
            assert FREE.within_limits(moved.q) and moved.iterates.shape == (moved.iterations + 1, 4)
            assert np.linalg.norm(moved.q - plain.q) > 1e-3  # it moved along the self-motion


def test_toward_home_moves_the_solution_toward_home():
    closer = []
    for p in interior_targets(40, seed=24):
        for start in ("closed_form", "q0"):
            plain = FREE.ik(p, start=start)
            homeward = FREE.ik(p, start=start, secondary=ik.toward_home(FREE, gain=0.5))
            closer.append(np.linalg.norm(homeward.q - FREE.home) < np.linalg.norm(plain.q - FREE.home) - 1e-6)
            # At the end the remaining pull toward home is perpendicular to the self-motion (a local optimum).
            if homeward.iterations < 100 - ik.SETTLE_ITERATIONS:
                assert abs(ik.null_space(FREE, homeward.q) @ (FREE.home - homeward.q)) < 1e-6
    assert np.mean(closer) > 0.9


def test_avoid_singularities_raises_manipulability():
    raised = []
    for p in interior_targets(40, seed=25):
        plain = FREE.ik(p)
        lifted = FREE.ik(p, secondary=ik.avoid_singularities(FREE, gain=0.1))
        assert FREE.manipulability(lifted.q) >= FREE.manipulability(plain.q) - 1e-9
        raised.append(FREE.manipulability(lifted.q) > FREE.manipulability(plain.q) + 1e-3)
    assert np.mean(raised) > 0.9


def test_secondary_gains_matter():
    p = interior_targets(1, seed=26)[0]
    weak = FREE.ik(p, secondary=ik.toward_home(FREE, gain=0.01), max_iter=10)
    strong = FREE.ik(p, secondary=ik.toward_home(FREE, gain=0.5), max_iter=10)
    assert np.linalg.norm(strong.q - FREE.home) < np.linalg.norm(weak.q - FREE.home)


def test_secondary_on_the_locked_arm_is_refused():
    with pytest.raises(ValueError, match="^secondary needs the free arm"):
        LOCKED.ik([1.0, 0.0, 0.5], secondary=ik.toward_home(LOCKED))


# -- bad input ---------------------------------------------------------------------------------------------------


BAD_POINTS = [[1.0, 2.0], [np.nan, 0.0, 0.0], [np.inf, 0, 0], "abc", None, {"x": 1}]


@pytest.mark.parametrize("bad", BAD_POINTS, ids=["short", "nan", "inf", "string", "none", "dict"])
def test_bad_targets_are_rejected_by_name(bad):
    with pytest.raises(ValueError, match="^p must be"):
        FREE.ik(bad)
    with pytest.raises(ValueError, match="^p must be"):
        FREE.ik_solutions(bad)
    with pytest.raises(ValueError, match="^p must be"):
        FREE.reachable(bad)
    with pytest.raises(ValueError, match="^points must be"):
        FREE.ik_many(bad if bad != [1.0, 2.0] else [[1.0, 2.0]])


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(method="gauss"), "method"),
        (dict(method=None), "method"),
        (dict(start="home"), "start"),
        (dict(tol=0.0), "tol"),
        (dict(tol=-1e-3), "tol"),
        (dict(tol=np.nan), "tol"),
        (dict(tol="small"), "tol"),
        (dict(max_iter=0), "max_iter"),
        (dict(max_iter=2.5), "max_iter"),
        (dict(max_iter=True), "max_iter"),
        (dict(q0=[0.0, 0.0, 0.0]), "q0"),
        (dict(q0=[0.0, np.nan, 0.0, 0.0]), "q0"),
    ],
)
def test_bad_options_are_rejected_by_name(kwargs, name):
    with pytest.raises(ValueError, match=f"^{name} must"):
        FREE.ik([1.0, 0.0, 0.5], **kwargs)
    with pytest.raises(ValueError, match=f"^{name} must"):
        FREE.ik_many([[1.0, 0.0, 0.5]], **kwargs)


def test_bad_secondary_and_gains_are_rejected_by_name():
    with pytest.raises(ValueError, match="^secondary must"):
        FREE.ik([1.0, 0.0, 0.5], secondary="home")
    with pytest.raises(ValueError, match="^secondary must return"):
        FREE.ik([3.0, 0.0, 0.5], secondary=lambda q: np.zeros(3))
    with pytest.raises(ValueError, match="^secondary must return"):
        FREE.ik([3.0, 0.0, 0.5], secondary=lambda q: np.full(4, np.nan))
    for objective in (ik.toward_home, ik.avoid_singularities):
        with pytest.raises(ValueError, match="^gain must"):
            objective(FREE, gain=0.0)
    with pytest.raises(ValueError, match="^q0 must"):
        FREE.ik_many(np.zeros((3, 3)) + 1.0, q0=np.zeros((2, 4)))
    with pytest.raises(ValueError, match="^q must"):
        ik.null_space(FREE, [0.0, 0.0])
    with pytest.raises(ValueError, match="^d must"):
        FREE.ik_solutions([1.0, 0.0, 0.0]).at("long")


@pytest.mark.parametrize("locked", [False, True])
def test_targets_on_the_workspace_boundary_are_reachable(locked):
    # fk of a pose with the elbow straight (and d at its top for the free arm) lies on the outer sphere up to
    # rounding: such targets must be solved, not refused as outside it.
    arm = LOCKED if locked else FREE
    rng = np.random.default_rng(3)
    Q = np.column_stack([rng.uniform(-3, 3, 500), rng.uniform(-3, 3, 500),
                         np.full(500, 0.0 if locked else 3.0), np.zeros(500)])
    P = arm.fk(Q)
    batch = arm.ik_many(P)
    assert_solved(arm, P, batch)


NARROW = Arm(q_min=[-1.0, -2.0, 0.0, -2.5], q_max=[2.0, 2.5, 3.0, 2.5], home=[0.0, -1.0, 0.0, 1.0])
SHELL = Arm(q_min=[-np.pi, -np.pi, 1.0, -np.pi], q_max=[np.pi, np.pi, 2.0, np.pi], home=[0, -1.0, 1.5, 1.0])


@pytest.mark.parametrize("arm", [FREE, LOCKED, NARROW, SHELL], ids=["free", "locked", "narrow", "shell"])
def test_single_and_batch_agree_from_the_closed_form_start(arm):
    # ik runs the closed form on floats, ik_many on arrays: the same formulas must give the same answers,
    # on the pan axis and outside the workspace too.
    P = np.vstack([random_points(300, 0.0, 5.5, seed=21), [[0.0, 0.0, 1.5], [0.0, 0.0, -0.7], [0.0, 0.0, 6.0]]])
    batch = arm.ik_many(P)
    for i, p in enumerate(P):
        single = arm.ik(p)
        assert single.reason == batch.reason[i]
        np.testing.assert_allclose(single.q, batch.q[i], atol=1e-12)
        assert single.iterations == batch.iterations[i]
    np.testing.assert_array_equal(arm.reachable(P), [arm.reachable(p) for p in P])


@pytest.mark.parametrize("arm, radius", [(FREE, 5.0), (LOCKED, 2.0)], ids=["free", "locked"])
def test_an_unreachable_target_gets_the_nearest_pose_and_how_far_outside_it_lies(arm, radius):
    P = random_points(200, radius * 1.01, radius * 3.0, seed=31)
    rho = np.linalg.norm(P, axis=1)
    batch = arm.ik_many(P)
    assert np.all(batch.reason == "unreachable") and np.all(batch.iterations == 0)
    np.testing.assert_allclose(batch.error, rho - radius, atol=1e-9)
    np.testing.assert_allclose(arm.fk(batch.q), P * (radius / rho)[:, None], atol=1e-9)  # on the ray to p
    assert np.all(arm.within_limits(batch.q))
    for i in range(0, 200, 37):
        single = arm.ik(P[i])
        assert single.reason == "unreachable" and abs(single.error - (rho[i] - radius)) < 1e-9
        np.testing.assert_allclose(single.q, batch.q[i], atol=1e-12)


# -- any joint limits: reachability is exact and the solver agrees with it --------------------------------------


@st.composite
def limited_arms(draw):
    """An arm, free or locked, with random (often narrow, sometimes zero-width) limits and a home inside them."""
    locked = draw(st.booleans())
    low, width = [], []
    for joint in range(4):
        if joint == 2:
            lo = draw(st.sampled_from([0.0, 0.5]) | st.floats(0.0, 3.0))
            low.append(lo)
            width.append(draw(st.sampled_from([0.0, 3.0 - lo]) | st.floats(0.0, 3.0 - lo)))
        else:
            low.append(draw(st.sampled_from([-np.pi, 0.0, 1.0]) | st.floats(-4.0, 4.0)))
            width.append(draw(st.sampled_from([0.0, 2 * np.pi]) | st.floats(0.0, 7.0)))
    q_min = np.array(low)
    q_max = q_min + width
    if locked:
        q_min[2] = q_max[2] = 0.0
    unit = np.array(draw(st.tuples(*[st.sampled_from([0.0, 1.0]) | st.floats(0.0, 1.0)] * 4)))
    return Arm(lock_prismatic=locked, q_min=q_min, q_max=q_max, home=inside(q_min, q_max, unit))


def inside(q_min, q_max, unit):
    """The joint vector at fractions ``unit`` of the way from q_min to q_max, rounding kept inside."""
    return np.minimum(q_min + unit * (q_max - q_min), q_max)


UNIT_Q = st.tuples(*[st.sampled_from([0.0, 0.5, 1.0]) | st.floats(0.0, 1.0)] * 4).map(np.array)


def assert_agrees_with_reachable(arm, p):
    """ik converged == reachable; a converged q inside the limits exactly, on the target; ik == ik_many."""
    result, batch = arm.ik(p), arm.ik_many([p])
    assert result.converged == arm.reachable(p) == bool(arm.reachable(np.array([p]))[0]), result.reason
    assert arm.within_limits(result.q) and arm.within_limits(batch.q[0])  # exactly, tol = 0
    assert result.reason == batch.reason[0]
    same = result.q - batch.q[0]
    same[[0, 1, 3]] = (same[[0, 1, 3]] + np.pi) % (2 * np.pi) - np.pi  # the same pose: angles up to whole turns
    np.testing.assert_allclose(same, 0.0, rtol=0, atol=1e-12)
    if result.converged:
        assert np.linalg.norm(arm.fk(result.q) - p) < TOL
        assert not arm.lock_prismatic or result.q[2] == 0.0
    return result


@settings(max_examples=300, deadline=None)
@given(limited_arms(), UNIT_Q)
def test_every_pose_inside_any_limits_is_reachable_and_solved_inside_them(arm, unit):
    q = inside(arm.q_min, arm.q_max, unit)
    note(f"q_min={arm.q_min.tolist()}, q_max={arm.q_max.tolist()}, home={arm.home.tolist()}, q={q.tolist()}")
    assert arm.reachable(arm.fk(q))
    assert_agrees_with_reachable(arm, arm.fk(q))


@settings(max_examples=300, deadline=None)
@given(limited_arms(), st.tuples(*[st.floats(-5.5, 5.5)] * 3).map(np.array))
def test_reachable_and_ik_agree_on_any_target_under_any_limits(arm, p):
    assert_agrees_with_reachable(arm, p)


@settings(max_examples=100, deadline=None)
@given(limited_arms(), st.floats(0.0, 5.0), st.sampled_from([0.0, 1e-300, 1e-15, 1e-9, 1e-3]))
def test_near_the_pan_axis_ik_and_ik_many_agree(arm, z, offset):
    assert_agrees_with_reachable(arm, np.array([offset, -offset, z]))
    assert_agrees_with_reachable(arm, np.array([0.0, offset, -z]))


def test_a_joint_exactly_at_its_limit_stays_there():
    arm = Arm(lock_prismatic=True, q_min=[0, 0, 0, 1], q_max=[1, 1, 0, 2], home=[0, 0, 0, 1])
    result = assert_agrees_with_reachable(arm, arm.fk([0, 0, 0, 1]))
    assert result.converged and result.q[3] == 1.0
    assert assert_agrees_with_reachable(arm, arm.fk([0, 0, 0, 1.0625])).converged


def test_narrow_revolute_limits_find_the_band_of_extensions_that_fits():
    arm = Arm(q_min=[0, 0, 0, 0.125], q_max=[1, 1, 2, 0.25], home=[0, 0, 0, 0.125])
    p = arm.fk([0.5, 0.5, 0.5, 0.1875])
    assert arm.reachable(p) and assert_agrees_with_reachable(arm, p).converged
    family = arm.ik_solutions(p)
    assert family.reachable and family.d_bands[0][0] <= 0.5 <= family.d_bands[-1][1]
    assert np.all(arm.within_limits(family.configurations)) and len(family.configurations) >= 1
    np.testing.assert_allclose(arm.fk(family.configurations), np.tile(p, (len(family.configurations), 1)),
                               atol=1e-12)


def test_solutions_at_the_limits_are_inside_them_to_the_last_bit():
    arm = Arm(lock_prismatic=True, q_min=[0, 2, 0, 0], q_max=[1, 3, 0, 1], home=[0, 2, 0, 0])
    corners = np.array([[pan, tilt, 0.0, elbow] for pan in (0.0, 1.0) for tilt in (2.0, 3.0) for elbow in (0.0, 1.0)])
    Q = np.vstack([corners, random_q(arm, 200, seed=41)])
    P = arm.fk(Q)
    batch = arm.ik_many(P)
    assert_solved(arm, P, batch)
    for p in P:
        assert assert_agrees_with_reachable(arm, p).converged
