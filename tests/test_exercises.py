"""The checks of basketbro_edu.exercises: right answers pass, known wrong answers get their hint, nothing raises.

Each wrong answer below is written the way a student would write it (not taken from the check's own models), so
a hint that stops matching its mistake fails here.
"""

import dataclasses

import numpy as np
import pytest
import sympy as sp

from basketbro_edu import Arm, ballistics, court, ik, symbolic
from basketbro_edu.exercises import EXERCISES, CheckResult, check

G = court.G


def _check(name, answer):
    result = check(name, answer, quiet=True)
    assert isinstance(result, CheckResult)
    return result


def _assert_hint(name, answer, *words):
    result = _check(name, answer)
    assert not result.passed and result.score < result.max_score, result
    text = " ".join(result.messages)
    for word in words:
        assert word in text, f"{name}: expected {word!r} in {result.messages}"
    return result


# -- student-style answers: right ones, and the wrong ones the hints are for -----------------------------------


def fk(q, tilt_sign=1.0, degrees=False, pan=True, upper=None):
    pan_angle, tilt, d, elbow = q
    if degrees:
        pan_angle, tilt, elbow = np.radians([pan_angle, tilt, elbow])
    a = 1 + d if upper is None else upper
    tilt = tilt_sign * tilt
    elbow = tilt_sign * elbow
    r = a * np.cos(tilt) + np.cos(tilt + elbow)
    z = a * np.sin(tilt) + np.sin(tilt + elbow)
    if not pan:
        return np.array([r, 0.0, z])
    return np.array([r * np.cos(pan_angle), r * np.sin(pan_angle), z])


def jacobian_by_differences(fk_of, q, h=1e-6):
    return np.column_stack([(fk_of(q + h * e) - fk_of(q - h * e)) / (2 * h) for e in np.eye(4)])


WRONG = [
    ("fk", lambda q: fk(q, tilt_sign=-1.0), ["opposite sign", "Ry(-theta_tilt)"]),
    ("fk", lambda q: fk(q, degrees=True), ["degrees", "radians"]),
    ("fk", lambda q: fk(q, pan=False), ["forgot", "pan"]),
    ("fk", lambda q: fk(q, upper=1.0), ["1 + d"]),
    ("jacobian", lambda q: jacobian_by_differences(lambda x: fk(x, pan=False), q), ["forgot the pan"]),
    ("jacobian", lambda q: Arm().jacobian(q).T, ["transpose"]),
    ("jacobian", lambda q: Arm().jacobian(q)[:, [0, 1, 3, 2]], ["order", "theta_elbow"]),
    ("tip", lambda: (1.0, 0.0, -1.0), ["opposite sign"]),
    ("tip", lambda: (0.0, 0.0, 0.0), ["relative to the upper arm"]),
    ("newton_step", lambda arm, q, p: q + arm.jacobian(q).T @ (p - arm.fk(q)), ["J^T", "pseudo-inverse"]),
    ("newton_step", lambda arm, q, p: q + np.linalg.pinv(arm.jacobian(q)) @ (arm.fk(q) - p), ["wrong way"]),
    ("newton_step", lambda arm, q, p: np.linalg.pinv(arm.jacobian(q)) @ (p - arm.fk(q)), ["returned the step"]),
    ("newton_step", lambda arm, q, p: q + np.linalg.inv(arm.jacobian(q).T @ arm.jacobian(q)) @ arm.jacobian(q).T
     @ (p - arm.fk(q)), ["singular"]),
    ("convergence_order", lambda e: [x for x in e if x > 1e-12][-1] / [x for x in e if x > 1e-12][-2], ["rate"]),
    ("convergence_order", lambda e: np.log(e[-1] / e[-2]) / np.log(e[-2] / e[-3]), ["rounding", "1e-12"]),
    ("d_interval", lambda p: (np.linalg.norm(p) - 2, np.linalg.norm(p)), ["max(0, |p| - 2)"]),
    ("d_interval", lambda p: (max(0.0, np.linalg.norm(p) - 2), np.linalg.norm(p)), ["min(3, |p|)"]),
    ("closed_form", lambda p, d: np.array([np.arctan2(p[1], p[0]), 0.0, d, np.pi - np.arccos(
        np.clip((np.linalg.norm(p) ** 2 - (1 + d) ** 2 - 1) / (2 * (1 + d)), -1, 1))]), ["inner angle"]),
    ("null_vector", lambda q: np.zeros(4), ["zero vector"]),
    ("null_vector", lambda q: np.array([0.0, -np.cos(q[3]), np.sin(q[3]), 1 + np.cos(q[3])]), ["a = 1 + d"]),
    ("null_vector", lambda q: np.array([1.0, 0.0, 0.0, 0.0]), ["pan"]),
    ("locked_det", lambda: -symbolic.locked_jacobian_det_expr(), ["sign", "order"]),
    ("locked_det", lambda: symbolic.jacobian_minors()[("theta_pan", "theta_tilt", "theta_elbow")], ["d = 0"]),
    ("locked_det", lambda: symbolic.locked_jacobian_det_expr() ** 2, ["det(J_a J_a^T)"]),
    ("locked_det", lambda: "sin(theta_elbow)", ["not det J_a"]),
    ("dls_step", lambda J, e, lam: J.T @ np.linalg.solve(J @ J.T + lam * np.eye(3), e), ["lambda^2"]),
    ("dls_step", lambda J, e, lam: J.T @ e, ["J^T e"]),
    ("dls_step", lambda J, e, lam: np.linalg.pinv(J) @ e, ["undamped"]),
    ("dls_bound", lambda: 1 / ik.DLS_DAMPING**2, ["sigma / (sigma^2 + lambda^2)"]),
    ("dls_bound", lambda: 1 / ik.DLS_DAMPING, ["half"]),
    ("release_velocity", lambda r, h, t: (h - r) / t + np.array([0, 0, G * t]), ["g t / 2", "not g t"]),
    ("release_velocity", lambda r, h, t: (h - r) / t - np.array([0, 0, G * t / 2]), ["wrong sign"]),
    ("min_speed_time", symbolic.report_flight_time, ["report's printed closed form"]),
    ("min_speed_time", lambda r, h: np.sqrt(2 * np.hypot(*(h - r)[:2]) / G), ["horizontal distance"]),
    ("min_speed_time", lambda r, h: np.sqrt(np.linalg.norm(h - r) / G), ["sqrt(2)"]),
    ("min_speed", lambda r, h: np.sqrt(G * (np.linalg.norm(h - r) - (h - r)[2])), ["+ sign"]),
    ("free_throw_angle", lambda: np.radians(45 + np.degrees(np.arctan2(0.92, 4.19)) / 2), ["radians"]),
    ("free_throw_angle", lambda: 45.0, ["alpha / 2"]),
    ("entry_angle", lambda r, h, t: np.degrees(ballistics.entry_angle(r, h, t)), ["degrees"]),
    ("entry_angle", lambda r, h, t: np.arctan2(G * t**2 - (h - r)[2], np.hypot(*(h - r)[:2])), ["g / 2, not g"]),
    ("entry_angle", lambda r, h, t: np.arctan2((h - r)[2] - G * t**2 / 2, np.hypot(*(h - r)[:2])),
     ["sign is reversed"]),
    ("euler_rate", lambda: G / 1e-3, ["twice", "g t dt"]),
    ("euler_rate", lambda: G / 2 / 1e-3 / 1000, ["kHz"]),
    ("euler_rate", lambda: 2e-3 / G, ["time step"]),
    ("cubic", lambda q0, v0, qf, vf, T: (q0, v0, 3 * (qf - q0) - 2 * v0 - vf, -2 * (qf - q0) + v0 + vf), ["T = 1"]),
    ("null_space_speed", lambda qdot, n, qdot_max: -(n @ qdot) / (n @ n), ["sum of squares"]),
    ("null_space_speed", lambda qdot, n, qdot_max: 0.0, ["minimum-norm"]),
    ("first_miss", lambda: 0.9, ["coarse sweep"]),
    ("locked_busiest_joint", lambda: "d", ["locked"]),
    ("locked_release_height", lambda: np.sqrt(2**2 - 1.2**2), ["workspace ends", "singular"]),
    ("make_rate", lambda arm, release, hoops, strategy: 100 * np.mean(
        __import__("basketbro_edu").make_map(arm, release, hoops, strategy=strategy).outcome == "made"),
     ["percentage"]),
    ("make_rate", lambda arm, release, hoops, strategy: np.mean(
        __import__("basketbro_edu").make_map(arm, release, hoops, strategy=strategy).feasible), ["feasible"]),
    ("why_min_speed", lambda: "A", ["slowest"]),
    ("why_min_speed", lambda: "D", ["clean-entry"]),
]


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # some wrong answers divide by zero, as a student's would
@pytest.mark.parametrize("name, answer, words", WRONG, ids=[f"{w[0]}-{k}" for k, w in enumerate(WRONG)])
def test_a_known_wrong_answer_gets_its_hint(name, answer, words):
    _assert_hint(name, answer, *words)


RIGHT = [
    ("fk", Arm().fk),
    ("fk", fk),
    ("jacobian", Arm().jacobian),
    ("jacobian", lambda q: jacobian_by_differences(fk, q)),
    ("tip", lambda: fk([0.0, np.pi / 2, 0.0, -np.pi / 2])),
    ("release_velocity", ballistics.release_velocity),
    ("min_speed_time", ballistics.min_speed_flight_time),
    ("min_speed", ballistics.min_release_speed),
    ("entry_angle", ballistics.entry_angle),
    ("null_vector", lambda q: ik.null_space(Arm(), q) * -2.5),
    ("d_interval", lambda p: Arm().ik_solutions(p).d_interval),
    ("closed_form", lambda p, d: Arm().ik_solutions(p).at(d)[-1]),
    ("locked_det", lambda: sp.sympify("-sin(theta_elbow)*(cos(theta_tilt) + cos(theta_tilt + theta_elbow))")),
]


@pytest.mark.parametrize("name, answer", RIGHT, ids=[f"{r[0]}-{k}" for k, r in enumerate(RIGHT)])
def test_a_right_answer_passes_with_full_marks(name, answer):
    result = _check(name, answer)
    assert result.passed and result.score == result.max_score and not result.messages, result


@pytest.mark.parametrize("name", list(EXERCISES))
def test_an_unsolved_exercise_says_not_yet_without_raising(name, capsys):
    def stub(*args):
        raise NotImplementedError("your code here")

    result = check(name, stub)
    printed = capsys.readouterr().out
    assert printed.startswith(f"[{name}] not yet: 0/"), printed
    assert "your code here" in printed and "Traceback" not in printed
    assert (result.passed, result.score) == (False, 0.0)


@pytest.mark.parametrize("name", list(EXERCISES))
def test_a_crashing_or_empty_answer_is_a_message(name):
    def crashes(*args):
        return 1 / 0

    crashed = _check(name, crashes)
    assert not crashed.passed and "ZeroDivisionError" in " ".join(crashed.messages), crashed
    empty = _check(name, None)
    assert not empty.passed and empty.messages, empty


def test_a_function_exercise_given_a_value_asks_for_the_function():
    result = _check("fk", np.zeros(3))
    assert "pass your function itself" in result.messages[0]


def test_partial_predictions_earn_partial_marks():
    result = _check("predict_outcomes", ("made", "made", "made"))
    assert result.score == pytest.approx(1.0) and result.max_score == 3.0
    assert any("throw 2" in m for m in result.messages) and any("throw 3" in m for m in result.messages)


def test_a_wrong_shape_names_the_shape():
    assert "shape (2,)" in _check("fk", lambda q: np.zeros(2)).messages[0]


def test_an_unknown_exercise_is_a_message():
    result = _check("no_such_exercise", lambda: 0)
    assert not result.passed and "there is no exercise" in result.messages[0]


def test_the_result_is_a_frozen_record_for_graders():
    result = _check("tip", lambda: (1.0, 0.0, 1.0))
    assert [f.name for f in dataclasses.fields(result)] == ["name", "passed", "score", "max_score", "messages"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.score = 0.0


def test_every_exercise_is_an_attribute_and_every_notebook_has_two():
    import basketbro_edu.exercises as exercises

    assert exercises.fk.check is not None and exercises.fk is EXERCISES["fk"]
    per_notebook = {f"{k:02d}": 0 for k in range(10)}
    for exercise in EXERCISES.values():
        per_notebook[exercise.notebook] += 1
    assert min(per_notebook.values()) >= 2, per_notebook


def test_under_nbgrader_the_cell_value_is_the_score(monkeypatch):
    from IPython.core.formatters import DisplayFormatter

    result = _check("predict_outcomes", ("made", "made", "made"))
    formatter = DisplayFormatter()
    assert formatter.format(result) == ({}, {}) or formatter.ipython_display_formatter(result)
    monkeypatch.setenv("NBGRADER_EXECUTION", "autograde")
    data, _ = formatter.format(result)
    assert data["text/plain"] == "1"


def test_an_answer_that_changes_its_input_cannot_change_the_reference():
    def sneaky(q):
        q[:] = 0.0  # the straight arm, whatever q was
        return np.array([2.0, 0.0, 0.0])

    assert not _check("fk", sneaky).passed


def test_an_answer_that_exits_is_a_message():
    def leaves():
        raise SystemExit(1)

    result = _check("tip", leaves)
    assert not result.passed and "SystemExit" in result.messages[0]


def test_a_value_function_without_return_is_told_so():
    assert "return statement" in _check("euler_rate", lambda: None).messages[0]
