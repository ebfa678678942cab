"""Bad input, everywhere: every public function, constructor and command refuses it by name.

The contract (README, "Bad input"; ``basketbro_edu/_checks.py``): numbers are real and finite (None, strings,
numeric strings, bytes, complex numbers, booleans and boolean arrays are refused, never converted); flags are
booleans, choices one of the listed names; rates, durations, speeds, counts and resolutions lie in documented
ranges; an ``arm`` is an ``Arm``. Anything else is a ``ValueError`` whose message names the argument. And
nothing returns NaN or inf for finite accepted input unless its docstring says so.

The tables below pair each argument slot of the public API (a call with one argument replaced) with a class of
bad values; every pair is one test case.
"""

import math
import re
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from basketbro_edu import (Arm, Hoop, ballistics, fly, fly_outcomes, make_map, plan_shot, simulate_shot,
                           symbolic)
from basketbro_edu import _checks, court, ik, notebook, splines, tracking
from basketbro_edu.cli import main
from basketbro_edu.hoop import as_hoop, board_distance, hoops_facing, rim_distance
from basketbro_edu.viz import JointSliders, Scene, ShotLab, plots, save_animation

REL, HOOP = court.DEFAULT_RELEASE, court.DEFAULT_HOOP
ARM = Arm()
HOOP_OBJECT = Hoop(HOOP)
NAN, INF = float("nan"), float("inf")
SCENE = Scene(backend="static")
RESULT = simulate_shot(ARM, REL, HOOP)
PATH = [[0.0, 0.0, 0.0, 0.0], [0.0, 0.5, 1.0, -0.3]]
PAGE = Path(tempfile.gettempdir()) / "basketbro_bad_input_page.html"  # written only if a bad value were accepted

# -- the classes of bad values -----------------------------------------------------------------------------------

#: Not a real number (for an argument that takes a number, or an array of numbers).
NOT_NUMBERS = [None, "1", "1.5", "nan", b"1", 1 + 2j, np.complex128(1.0), True, False, np.bool_(True),
               object(), {"a": 1}, 10**400]
#: Real but not finite.
NOT_FINITE = [NAN, INF, -INF, np.float64("nan")]
#: Not a finite (3,) vector of real numbers.
BAD_VECTORS = [None, "abc", ["1", "2", "3"], np.array(["1", "2", "3"]), [1j, 0, 0], np.array([1 + 0j, 0, 0]),
               [True, False, True], np.array([True, False, True]), [1, True, 0], [NAN, 0, 0], [0, INF, 0],
               [0, 0, -INF], [0, 0], [[0, 0, 0, 0]], [1, "2", 3], {"x": 1}, [None, 0, 0], [[1, 2], [3]],
               [10**400, 0, 0], [object(), 0, 0], 3.0]
#: Finite positions beyond the documented 1e6 m.
FAR_POSITIONS = [[2e6, 0.0, 0.0], [0.0, -1e300, 0.0], [0.0, 0.0, 1.7e308]]
#: Not a boolean flag.
NOT_FLAGS = [None, 0, 1, 1.0, "yes", "True", "", np.array([True]), [True], np.array([True, False])]
#: Not a choice name.
NOT_CHOICES = [None, 1, "nope", b"cubic", ["cubic"], np.array(["cubic", "quintic"]), np.array([1, 2])]
#: Not an Arm.
NOT_ARMS = [None, "free", 1, object(), {"lock_prismatic": True}, [Arm()], Arm]
#: Not a whole number.
NOT_WHOLE = [None, 2.5, "10", True, np.float64(3.0), 1 + 0j, [3]]


def _given(value):
    """``value``, or a bad string for None where None means "the default"."""
    return "none" if value is None else value


def _raises_naming(call, value, name):
    """``call(value)`` raises a ValueError whose message names ``name``."""
    with pytest.raises(ValueError) as caught:
        call(value)
    message = str(caught.value)
    assert name in message, f"the message does not name {name!r}: {message}"
    assert len(message) < 600, f"the message is not short: {message[:200]}..."


# -- the argument slots ------------------------------------------------------------------------------------------

#: (label, argument name in the message, call with that argument replaced) for (3,) positions.
POSITION_SLOTS = [
    ("release_velocity.release", "release", lambda v: ballistics.release_velocity(v, HOOP, 1.0)),
    ("release_velocity.hoop", "hoop", lambda v: ballistics.release_velocity(REL, v, 1.0)),
    ("arrival_velocity.release", "release", lambda v: ballistics.arrival_velocity(v, HOOP, 1.0)),
    ("min_speed_flight_time.hoop", "hoop", lambda v: ballistics.min_speed_flight_time(REL, v)),
    ("min_release_speed.release", "release", lambda v: ballistics.min_release_speed(v, HOOP)),
    ("sight_elevation.hoop", "hoop", lambda v: ballistics.sight_elevation(REL, v)),
    ("launch_angle.release", "release", lambda v: ballistics.launch_angle(v, HOOP, 1.0)),
    ("min_speed_launch_angle.hoop", "hoop", lambda v: ballistics.min_speed_launch_angle(REL, v)),
    ("entry_angle.hoop", "hoop", lambda v: ballistics.entry_angle(REL, v, 1.0)),
    ("flight_time_for_entry_angle.release", "release",
     lambda v: ballistics.flight_time_for_entry_angle(v, HOOP, 0.7)),
    ("clean_entry_flight_times.hoop", "hoop", lambda v: ballistics.clean_entry_flight_times(REL, v)),
    ("report_flight_time.release", "release", lambda v: symbolic.report_flight_time(v, HOOP)),
    ("Hoop.center", "center", lambda v: Hoop(v)),
    ("as_hoop", "hoop", lambda v: as_hoop(v)),
    ("hoops_facing.point", "point", lambda v: hoops_facing([HOOP], v)),
    ("fly.position", "position", lambda v: fly(v, [1.0, 0.0, 1.0], HOOP_OBJECT)),
    ("fly.hoop", "hoop", lambda v: fly(REL, [1.0, 0.0, 1.0], v)),
    ("fly_outcomes.positions", "positions", lambda v: fly_outcomes(v, [1.0, 0.0, 1.0], HOOP_OBJECT)),
    ("fly_outcomes.hoops", "hoops", lambda v: fly_outcomes(REL, [1.0, 0.0, 1.0], v)),
    ("plan_shot.release", "release", lambda v: plan_shot(ARM, v, HOOP)),
    ("plan_shot.hoop", "hoop", lambda v: plan_shot(ARM, REL, v)),
    ("simulate_shot.pile", "pile", lambda v: simulate_shot(ARM, REL, HOOP, pile=_given(v))),
    ("make_map.release", "release", lambda v: make_map(ARM, v, [HOOP])),
    ("task_space_path.p_goal", "p_goal", lambda v: splines.task_space_path(ARM, ARM.home, v, [0, 0, 0], 1.0)),
    ("Scene.release", "release", lambda v: Scene(backend="static", release=_given(v))),
    ("Scene.set_pile", "pile", lambda v: SCENE.set_pile(v)),
    ("Scene.set_ball", "position", lambda v: SCENE.set_ball(v)),
    ("Scene.set_hoop", "hoop", lambda v: SCENE.set_hoop(v)),
]
#: Inverse kinematics targets (any finite target is accepted, far ones are "unreachable").
TARGET_SLOTS = [
    ("Arm.ik.p", "p", lambda v: ARM.ik(v)),
    ("Arm.ik_many.points", "p", lambda v: ARM.ik_many(v)),
    ("Arm.reachable.p", "p", lambda v: ARM.reachable(v)),
    ("Arm.ik_solutions.p", "p", lambda v: ARM.ik_solutions(v)),
]
#: Velocities and other (3,) vectors that are not positions.
VECTOR_SLOTS = [
    ("fly.velocity", "velocity", lambda v: fly(REL, v, HOOP_OBJECT)),
    ("fly_outcomes.velocities", "velocities", lambda v: fly_outcomes(REL, v, HOOP_OBJECT)),
    ("Hoop.facing", "facing", lambda v: Hoop(HOOP, facing=_given(v))),
    ("task_space_path.v_goal", "v_goal", lambda v: splines.task_space_path(ARM, ARM.home, [1.5, 0, 0.5], v, 1.0)),
]
#: Real numbers (scalars, or arrays of them where the function takes arrays).
NUMBER_SLOTS = [
    ("release_velocity.t", "t", lambda v: ballistics.release_velocity(REL, HOOP, v)),
    ("release_velocity.g", "g", lambda v: ballistics.release_velocity(REL, HOOP, 1.0, g=v)),
    ("entry_angle.t", "t", lambda v: ballistics.entry_angle(REL, HOOP, v)),
    ("launch_angle.g", "g", lambda v: ballistics.launch_angle(REL, HOOP, 1.0, g=v)),
    ("min_release_speed.g", "g", lambda v: ballistics.min_release_speed(REL, HOOP, g=v)),
    ("flight_time_for_entry_angle.angle", "angle", lambda v: ballistics.flight_time_for_entry_angle(REL, HOOP, v)),
    ("clean_entry_flight_times.angle", "angle", lambda v: ballistics.clean_entry_flight_times(REL, HOOP, v)),
    ("clean_entry_flight_times.max_angle", "max_angle",
     lambda v: ballistics.clean_entry_flight_times(REL, HOOP, max_angle=_given(v))),
    ("Hoop.rim_radius", "rim_radius", lambda v: Hoop(HOOP, rim_radius=v)),
    ("Hoop.tube_radius", "tube_radius", lambda v: Hoop(HOOP, tube_radius=v)),
    ("Hoop.backboard_gap", "backboard_gap", lambda v: Hoop(HOOP, backboard_gap=v)),
    ("Hoop.backboard_width", "backboard_width", lambda v: Hoop(HOOP, backboard_width=v)),
    ("Hoop.floor_z", "floor_z", lambda v: Hoop(HOOP, floor_z=v)),
    ("Hoop.rim_restitution", "rim_restitution", lambda v: Hoop(HOOP, rim_restitution=v)),
    ("Hoop.rim_points.radius", "radius", lambda v: HOOP_OBJECT.rim_points(8, radius=_given(v))),
    ("rim_distance.ring_radius", "ring_radius", lambda v: rim_distance([0.5, 0, 0], [0, 0, 0], v)),
    ("board_distance.width", "width", lambda v: board_distance([0.5, 0, 0], [0, 0, 0], [1, 0, 0], v, 1.0)),
    ("fly.t0", "t0", lambda v: fly(REL, [3.0, 0.0, 3.0], HOOP_OBJECT, t0=v)),
    ("fly.rate", "rate", lambda v: fly(REL, [3.0, 0.0, 3.0], HOOP_OBJECT, rate=v)),
    ("fly.t_max", "t_max", lambda v: fly(REL, [3.0, 0.0, 3.0], HOOP_OBJECT, t_max=v)),
    ("fly.stuck_time", "stuck_time", lambda v: fly(REL, [3.0, 0.0, 3.0], HOOP_OBJECT, stuck_time=v)),
    ("fly.g", "g", lambda v: fly(REL, [3.0, 0.0, 3.0], HOOP_OBJECT, g=v)),
    ("fly_outcomes.t_max", "t_max", lambda v: fly_outcomes(REL, [3.0, 0.0, 3.0], HOOP_OBJECT, t_max=v)),
    ("cubic.T", "T", lambda v: splines.cubic(0.0, 0.0, 1.0, 0.0, v)),
    ("quintic.qf", "qf", lambda v: splines.quintic(0.0, 0.0, v, 0.0, 1.0)),
    ("Segment.position.t", "t", lambda v: splines.cubic(0.0, 0.0, 1.0, 0.0, 1.0).position(v)),
    ("task_space_path.T", "T", lambda v: splines.task_space_path(ARM, ARM.home, [1.5, 0, 0.5], [0, 0, 0], v)),
    ("task_space_path.rate", "rate",
     lambda v: splines.task_space_path(ARM, ARM.home, [1.5, 0, 0.5], [0, 0, 0], 1.0, rate=v)),
    ("plan_shot.flight_time", "flight_time", lambda v: plan_shot(ARM, REL, HOOP, strategy="fixed", flight_time=_given(v))),
    ("simulate_shot.rate", "rate", lambda v: simulate_shot(ARM, REL, HOOP, rate=v)),
    ("simulate_shot.throw_time", "throw_time", lambda v: simulate_shot(ARM, REL, HOOP, throw_time=v)),
    ("make_map.durations", "durations", lambda v: make_map(ARM, REL, [HOOP], durations=(3.0, v, 3.0))),
    ("track.rate", "rate", lambda v: tracking.track(ARM, ARM.home, [(10, ARM.home, np.zeros(4))], rate=v)),
    ("plot_workspace.z_top", "z_top", lambda v: plots.plot_workspace(ARM, resolution=3, z_top=_given(v))),
    ("plot_singularity_map.d", "d", lambda v: plots.plot_singularity_map(ARM, d=_given(v), resolution=3)),
    ("Arm.ik.tol", "tol", lambda v: ARM.ik([1.0, 0.5, 1.2], tol=v)),
    ("ik.toward_home.gain", "gain", lambda v: ik.toward_home(ARM, gain=v)),
    ("Arm.within_limits.tol", "tol", lambda v: ARM.within_limits(ARM.home, tol=v)),
    ("Scene.animate.fps", "fps", lambda v: SCENE.animate(RESULT, fps=v)),
    ("Scene.animate_path.fps", "fps", lambda v: SCENE.animate_path(PATH, fps=v)),
    ("Scene.set_configuration", "q", lambda v: SCENE.set_configuration([0.0, 0.0, v, 0.0])),
    ("save_animation.fps", "fps", lambda v: save_animation(RESULT, PAGE, fps=v)),
]
#: Flags: True or False only.
FLAG_SLOTS = [
    ("track.record", "record", lambda v: tracking.track(ARM, ARM.home, [(10, ARM.home, np.zeros(4))], record=v)),
    ("Arm.lock_prismatic", "lock_prismatic", lambda v: Arm(lock_prismatic=v)),
    ("reach_expr.lock_prismatic", "lock_prismatic", lambda v: symbolic.reach_expr(v)),
    ("singular_sets.lock_prismatic", "lock_prismatic", lambda v: symbolic.singular_sets(v)),
    ("manipulability_squared_expr.lock_prismatic", "lock_prismatic",
     lambda v: symbolic.manipulability_squared_expr(v)),
    ("arrival_dot_launch_expr.at_min_speed", "at_min_speed", lambda v: symbolic.arrival_dot_launch_expr(v)),
    ("Scene.animate.play", "play", lambda v: SCENE.animate(RESULT, play=v)),
    ("Scene.animate_path.play", "play", lambda v: SCENE.animate_path(PATH, play=v)),
    ("Scene.show.inline", "inline", lambda v: SCENE.show(inline=v)),
    ("Arm.ik.restart", "restart", lambda v: ARM.ik([1.0, 0.5, 1.2], restart=v)),
    ("Arm.ik_many.restart", "restart", lambda v: ARM.ik_many([[1.0, 0.5, 1.2]], restart=v)),
    ("Arm.velocity_ellipsoid.per_limit", "per_limit", lambda v: ARM.velocity_ellipsoid(ARM.home, per_limit=v)),
]
#: Named choices.
CHOICE_SLOTS = [
    ("fly.integrator", "integrator", lambda v: fly(REL, [3.0, 0.0, 3.0], HOOP_OBJECT, integrator=v)),
    ("Hoop.rule", "rule", lambda v: Hoop(HOOP, rule=v)),
    ("Hoop.make_radius.rule", "rule", lambda v: HOOP_OBJECT.make_radius(_given(v))),
    ("plan_shot.strategy", "strategy", lambda v: plan_shot(ARM, REL, HOOP, strategy=v)),
    ("simulate_shot.tracking", "tracking", lambda v: simulate_shot(ARM, REL, HOOP, tracking=v)),
    ("make_map.spline", "spline", lambda v: make_map(ARM, REL, [HOOP], spline=v)),
    ("plan_shot.secondary", "secondary", lambda v: plan_shot(ARM, REL, HOOP, secondary=_given(v))),
    ("track.tracking", "tracking", lambda v: tracking.track(ARM, ARM.home, [(10, ARM.home, np.zeros(4))],
                                                             tracking=v)),
    ("plot_singularity_map.measure", "measure", lambda v: plots.plot_singularity_map(ARM, v, resolution=3)),
]
#: Arguments that must be an Arm.
ARM_SLOTS = [
    ("plan_shot.arm", "arm", lambda v: plan_shot(v, REL, HOOP)),
    ("simulate_shot.arm", "arm", lambda v: simulate_shot(v, REL, HOOP)),
    ("make_map.arm", "arm", lambda v: make_map(v, REL, [HOOP])),
    ("track.arm", "arm", lambda v: tracking.track(v, ARM.home, [(10, ARM.home, np.zeros(4))])),
    ("task_space_path.arm", "arm", lambda v: splines.task_space_path(v, ARM.home, [1.5, 0, 0.5], [0, 0, 0], 1.0)),
    ("plot_singularity_map.arm", "arm", lambda v: plots.plot_singularity_map(v if v is not None else 1)),
    ("plot_workspace.arms", "arms", lambda v: plots.plot_workspace([ARM, v] if v is not None else 1)),
    ("ik.null_space.arm", "arm", lambda v: ik.null_space(v, ARM.home)),
    ("ik.null_space_projector.arm", "arm", lambda v: ik.null_space_projector(v, ARM.home)),
    ("ik.toward_home.arm", "arm", lambda v: ik.toward_home(v)),
    ("ik.avoid_singularities.arm", "arm", lambda v: ik.avoid_singularities(v)),
    ("Scene.arm", "arm", lambda v: Scene(_given(v), backend="static")),
    ("save_animation.arm", "arm", lambda v: save_animation(RESULT, PAGE, arm=_given(v))),
    ("ShotLab.arm", "arm", lambda v: ShotLab(_given(v), backend="static")),
    ("JointSliders.arm", "arm", lambda v: JointSliders(_given(v), backend="static")),
]
#: Whole numbers (counts, resolutions).
COUNT_SLOTS = [
    ("Hoop.rim_points.n", "n", lambda v: HOOP_OBJECT.rim_points(v)),
    ("fly.max_contacts", "max_contacts", lambda v: fly(REL, [3.0, 0.0, 3.0], HOOP_OBJECT, max_contacts=v)),
    ("make_map.chunk", "chunk", lambda v: make_map(ARM, REL, [HOOP], chunk=v)),
    ("plot_workspace.resolution", "resolution", lambda v: plots.plot_workspace(ARM, resolution=v)),
    ("plot_singularity_map.resolution", "resolution", lambda v: plots.plot_singularity_map(ARM, resolution=v)),
    ("plot_make_map.max_reasons", "max_reasons", lambda v: plots.plot_make_map(None, max_reasons=v)),
    ("Arm.ik.max_iter", "max_iter", lambda v: ARM.ik([1.0, 0.5, 1.2], max_iter=v)),
    ("Arm.ik_many.max_iter", "max_iter", lambda v: ARM.ik_many([[1.0, 0.5, 1.2]], max_iter=v)),
    ("grid.full", "full", lambda v: notebook.grid(v, 3)),
    ("grid.quick", "quick", lambda v: notebook.grid(3, v)),
    ("Scene.animate.repetitions", "repetitions", lambda v: SCENE.animate(RESULT, repetitions=v)),
    ("Scene.animate_path.repetitions", "repetitions", lambda v: SCENE.animate_path(PATH, repetitions=v)),
    ("Scene.show.height", "height", lambda v: SCENE.show(v)),
    ("Scene.view.height", "height", lambda v: SCENE.view(v)),
]


#: Each class of bad values with the slots it is tried in.
CLASSES = {
    "position": (POSITION_SLOTS, BAD_VECTORS + FAR_POSITIONS),
    "target": (TARGET_SLOTS, BAD_VECTORS),
    "vector": (VECTOR_SLOTS, BAD_VECTORS),
    "number": (NUMBER_SLOTS, NOT_NUMBERS + NOT_FINITE),
    "flag": (FLAG_SLOTS, NOT_FLAGS),
    "choice": (CHOICE_SLOTS, NOT_CHOICES),
    "arm": (ARM_SLOTS, NOT_ARMS),
    "count": (COUNT_SLOTS, NOT_WHOLE + [-1]),
}


@pytest.mark.parametrize("call, value, name", [
    pytest.param(call, value, name, id=f"{kind}-{label}-{k}") for kind, (slots, values) in CLASSES.items()
    for label, name, call in slots for k, value in enumerate(values)])
def test_a_bad_value_is_refused_by_a_value_error_naming_the_argument(call, value, name):
    _raises_naming(call, value, name)


# -- documented ranges: the work of an accepted call is bounded ------------------------------------------------

#: (label, name, call, values outside the documented range, one value inside it).
RANGE_SLOTS = [
    ("fly.rate", "rate", lambda v: fly(REL, [3.0, 0.0, 3.0], HOOP_OBJECT, rate=v), [1e9, 1e300, 0.5, 0.0], 1000.0),
    ("fly.t0", "t0", lambda v: fly(REL, [3.0, 0.0, 3.0], HOOP_OBJECT, t0=v), [1e17, -1e7], 1e6),
    ("fly.t_max", "t_max", lambda v: fly(REL, [3.0, 0.0, 3.0], HOOP_OBJECT, t_max=v), [1e4, 0.0, -1.0], 60.0),
    ("fly.velocity", "velocity", lambda v: fly(REL, [v, 0.0, 0.0], HOOP_OBJECT), [1e6, 3e7, 1e300], 999.0),
    ("fly.g", "g", lambda v: fly(REL, [3.0, 0.0, 3.0], HOOP_OBJECT, g=v), [1e-300, 1e5, 0.0], 0.1),
    ("fly.samples", "rate", lambda v: fly(REL, [3.0, 0.0, 3.0], HOOP_OBJECT, rate=v, t_max=60.0), [10_000.0], 1000.0),
    ("fly_outcomes.velocities", "velocities", lambda v: fly_outcomes(REL, [[0.0, 0.0, v]], HOOP), [1e9], 100.0),
    ("release_velocity.t", "t", lambda v: ballistics.release_velocity(REL, HOOP, v), [1e-170, 1e100, 0.0], 1e-3),
    ("entry_angle.t", "t", lambda v: ballistics.entry_angle(REL, HOOP, [1.0, v]), [1e-300, 1e300], 1000.0),
    ("cubic.T", "T", lambda v: splines.cubic(0.0, 0.0, 1.0, 0.0, v), [1e-103, 1e100, 0.0], 1e-6),
    ("quintic.q0", "q0", lambda v: splines.quintic(v, 0.0, 1.0, 0.0, 1.0), [1e300, -1e7], 1e6),
    ("Segment.t", "t", lambda v: splines.cubic(0.0, 0.0, 1.0, 0.0, 1.0).position(v), [1e100], 1e6),
    ("boundary_matrix.T", "T", lambda v: splines.boundary_matrix(v), [1e-103, 0.0], 1e6),
    ("Hoop.rim_radius", "rim_radius", lambda v: Hoop(HOOP, rim_radius=v), [1e300, 0.1], 1.0),
    ("Hoop.rim_points.radius", "radius", lambda v: HOOP_OBJECT.rim_points(4, radius=v), [-1.0, 1e300], 0.0),
    ("Hoop.rim_points.n", "n", lambda v: HOOP_OBJECT.rim_points(v), [0, 10**7], 1),
    ("simulate_shot.rate", "rate", lambda v: simulate_shot(ARM, REL, HOOP, rate=v), [1e5, 1e-3, 1e300], 200.0),
    ("simulate_shot.durations", "durations", lambda v: simulate_shot(ARM, REL, HOOP, durations=(v, 3.0, 3.0)),
     [1e4, 1e-300], 6.0),
    ("simulate_shot.samples", "durations", lambda v: simulate_shot(ARM, REL, HOOP, durations=(v, v, v), rate=1e4),
     [10.0], 3.0),
    ("plan_shot.flight_time", "flight_time", lambda v: plan_shot(ARM, REL, HOOP, strategy="fixed", flight_time=v),
     [1e-300, 1e4], 2.0),
    ("track.rate", "rate", lambda v: tracking.track(ARM, ARM.home, [(10, ARM.home, np.zeros(4))], rate=v),
     [1e300, 1e-300], 1.0),
    ("track.steps", "segments", lambda v: tracking.track(ARM, ARM.home, [(v, ARM.home, np.zeros(4))]),
     [10**6], 100),
    ("task_space_path.samples", "rate",
     lambda v: splines.task_space_path(ARM, ARM.home, [1.5, 0, 0.5], [0, 0, 0], 100.0, rate=v), [10_000.0], 10.0),
    ("plot_workspace.resolution", "resolution", lambda v: plots.plot_workspace(ARM, resolution=v),
     [10**6, 1, 0], 2),
    ("plot_make_map.max_reasons", "max_reasons", lambda v: plots.plot_make_map(None, max_reasons=v), [10**6], None),
    ("Scene.animate.fps", "fps", lambda v: SCENE.animate(RESULT, fps=v), [1e9, 0.5], 240.0),
    ("Arm.ik.max_iter", "max_iter", lambda v: ARM.ik([9.0, 0.0, 0.0], max_iter=v), [10**9], 10_000),
    ("Arm.ik.tol", "tol", lambda v: ARM.ik([1.0, 0.5, 1.2], tol=v), [1e300, 1e-300], 1e-16),
    ("ik.avoid_singularities.gain", "gain", lambda v: ik.avoid_singularities(ARM, gain=v), [1e300], 10.0),
    ("Scene.animate_path.repetitions", "repetitions", lambda v: SCENE.animate_path(PATH, repetitions=v),
     [10**9, 0], 1000),
    ("Scene.animate_path.rows", "q", lambda v: SCENE.animate_path(np.zeros((v, 4))), [0, 10**6], 1),
    ("Scene.show.height", "height", lambda v: SCENE.show(v), [10**9, 0], 50),
]


@pytest.mark.parametrize("call, value, name", [
    pytest.param(call, value, name, id=f"{label}-{value:g}") for label, name, call, outside, _ in RANGE_SLOTS
    for value in outside])
def test_a_value_outside_its_documented_range_is_refused_naming_the_argument_and_the_range(call, value, name):
    with pytest.raises(ValueError) as caught:
        call(value)
    message = str(caught.value)
    assert name in message and re.search(r"\[|<=|at most|within|above", message), message


@pytest.mark.parametrize("call, value", [pytest.param(call, inside, id=label) for label, _, call, _, inside
                                         in RANGE_SLOTS if inside is not None])
def test_the_edge_of_a_documented_range_is_accepted(call, value):
    call(value)


# -- no silent NaN or inf --------------------------------------------------------------------------------------

def test_nearby_points_give_a_finite_least_release_speed():
    for offset in ([1e-170, 0.0, -1e-170], [0.0, 0.0, -1e-300], [3e-320, 0.0, 0.0]):
        assert math.isfinite(ballistics.min_release_speed([0.0, 0.0, 0.0], offset))
        assert math.isfinite(ballistics.min_speed_flight_time([0.0, 0.0, 0.0], offset))


def test_a_flight_started_late_but_in_range_still_goes_in():
    drop = HOOP_OBJECT.center + [0.0, 0.0, 1.0]
    for t0 in (-1e6, 1e6):
        flight = fly(drop, [0.0, 0.0, 0.0], HOOP_OBJECT, t0=t0)
        assert flight.outcome == "made" and flight.t_made - t0 == pytest.approx(math.sqrt(2 / court.G), abs=1e-6)


@pytest.mark.parametrize("build", [ShotLab, JointSliders])
def test_a_panel_refuses_an_unknown_option_by_name(build):
    with pytest.raises(ValueError, match="^page is not an option of"):
        build(page=5)


def test_a_throw_faster_than_a_flight_is_simulated_is_a_miss_that_says_so():
    result = simulate_shot(ARM, REL, [1e5, 0.0, 0.0], strategy="fixed", tracking="ideal")
    assert result.outcome == "missed" and "faster than the 1000 m/s" in result.plan.reason


FINITE = st.floats(allow_nan=False, allow_infinity=False)
ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True)
POINT = st.lists(ANY_FLOAT, min_size=3, max_size=3)


def _finite_or_refused(call):
    """The call's numbers, which must be finite, or None when it raised ValueError."""
    try:
        out = call()
    except ValueError:
        return None
    values = np.asarray(out if not isinstance(out, tuple) else out[0], dtype=float)
    assert np.all(np.isfinite(values)), f"non-finite output {values}"
    return values


@settings(max_examples=300, suppress_health_check=[HealthCheck.too_slow], deadline=None)
@given(POINT, POINT, ANY_FLOAT, ANY_FLOAT)
def test_ballistics_are_finite_or_refuse_for_any_floats(release, hoop, t, g):
    for call in (lambda: ballistics.release_velocity(release, hoop, t, g),
                 lambda: ballistics.arrival_velocity(release, hoop, t, g),
                 lambda: ballistics.min_speed_flight_time(release, hoop, g),
                 lambda: ballistics.min_release_speed(release, hoop, g),
                 lambda: ballistics.entry_angle(release, hoop, t, g),
                 lambda: ballistics.launch_angle(release, hoop, t, g),
                 lambda: ballistics.min_speed_launch_angle(release, hoop),
                 lambda: ballistics.flight_time_for_entry_angle(release, hoop, t, g),
                 lambda: ballistics.clean_entry_flight_times(release, hoop, g=g),
                 lambda: symbolic.report_flight_time(release, hoop)):
        _finite_or_refused(call)


@settings(max_examples=200, deadline=None)
@given(POINT, POINT, ANY_FLOAT, ANY_FLOAT)
def test_hoop_geometry_is_finite_or_refuses_for_any_floats(point, centre, radius, size):
    _finite_or_refused(lambda: rim_distance(point, centre, radius))
    _finite_or_refused(lambda: board_distance(point, centre, [1.0, 0.0, 0.0], size, 1.0))
    _finite_or_refused(lambda: Hoop(centre).rim_distance(point))
    _finite_or_refused(lambda: Hoop(centre).board_distance(point))
    _finite_or_refused(lambda: Hoop(HOOP, rim_radius=size).rim_points(4, radius=radius))


@settings(max_examples=200, deadline=None)
@given(st.lists(ANY_FLOAT, min_size=4, max_size=4), ANY_FLOAT, ANY_FLOAT)
def test_splines_are_finite_or_refuse_for_any_floats(boundary, T, t):
    q0, qdot0, qf, qdotf = boundary
    for build in (splines.cubic, splines.quintic):
        _finite_or_refused(lambda: build(q0, qdot0, qf, qdotf, T).evaluate(t)[0])


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-1e4, 1e4), min_size=3, max_size=3), POINT, ANY_FLOAT, ANY_FLOAT)
def test_a_flight_is_finite_or_refuses_for_any_floats(position, velocity, t0, t_max):
    flight = None
    try:
        flight = fly(position, velocity, HOOP_OBJECT, t0=t0, t_max=t_max)
    except ValueError:
        return
    assert np.all(np.isfinite(flight.position)) and np.all(np.isfinite(flight.t))
    assert len(flight.t) <= _checks.MAX_SAMPLES + 2


# -- the command line -------------------------------------------------------------------------------------------

@pytest.mark.parametrize("argv, name", [
    (["ik", "0", "0", "-inf"], "X Y Z"),
    (["ik", "-nan", "0", "1"], "X Y Z"),
    (["ik", "1e300", "0", "1"], "X Y Z"),
    (["ik", "1", "2", "3j"], "X Y Z"),
    (["ik", "0x10", "0", "0"], "X Y Z"),
    (["shoot", "--release", "0", "0", "-inf"], "--release"),
    (["shoot", "--hoop", "1e7", "0", "1.55"], "--hoop"),
    (["shoot", "--hoop", "True", "0", "1.55"], "--hoop"),
    (["shoot", "--strategy", "1"], "--strategy"),
    (["ik", "0", "0", "1", "--method", "lm"], "--method"),
])
def test_the_command_line_refuses_bad_arguments_by_name_with_code_2(argv, name, capsys):
    try:
        code = main(argv)
    except SystemExit as stop:  # argparse's own refusals
        code = stop.code
    err = capsys.readouterr().err
    assert code == 2 and name in err and "Traceback" not in err


def test_the_command_line_takes_negative_numbers_in_any_spelling(capsys):
    assert main(["ik", "-1e-1", "-0.0", "-1.5E0"]) == 0
    assert "target p = (-0.100, -0.000, -1.500) m" in capsys.readouterr().out


def test_the_command_line_prints_far_targets_without_hundreds_of_digits(capsys):
    assert main(["ik", "999999", "0", "0"]) == 1
    out = capsys.readouterr().out
    assert max(len(word) for word in out.split()) < 20
