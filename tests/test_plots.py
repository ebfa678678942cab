"""The plots draw exactly what the results hold: data, limits, phases, release, clamped samples, hoop, maps."""

from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from matplotlib.collections import QuadMesh
from matplotlib.patches import Circle, Rectangle

from basketbro_edu import court
from basketbro_edu.arm import Arm
from basketbro_edu.hoop import Hoop
from basketbro_edu.results import Event, Flight, ShotPlan, ShotResult
from basketbro_edu.viz import plots


def synthetic_result(arm=None, rate=100.0, saturated_slice=slice(550, 580), saturated_joint=2):
    """A ShotResult built by hand from the arm's kinematics (no planner): controlled data for drawing tests.

    Home -> pile -> release -> home with cosine blends; the ball lies at the pile, rides on the tip
    (fk(q)) while held, then flies on a parabola; one joint is marked clamped on a chosen slice.
    """
    arm = arm or Arm()
    q_home = arm.home.copy()
    q_pile = np.array([0.46, -0.5, 0.0, -0.5])
    q_rel = np.array([0.0, 0.9, 0.0 if arm.lock_prismatic else 0.6, 0.4])
    t = np.arange(0.0, 9.0 + 1e-9, 1.0 / rate)

    def blend(a, b, s):
        w = (1.0 - np.cos(np.pi * np.clip(s, 0.0, 1.0))) / 2.0
        return a + np.outer(w, b - a)

    q = np.where((t < 3)[:, None], blend(q_home, q_pile, t / 3),
                 np.where((t < 6)[:, None], blend(q_pile, q_rel, (t - 3) / 3), blend(q_rel, q_home, (t - 6) / 3)))
    qdot = np.gradient(q, t, axis=0)
    tip = arm.fk(q)
    pile = arm.fk(q_pile)
    i_pick, i_rel = int(round(3 * rate)), int(round(6 * rate))
    ball = tip.copy()
    state = np.full(len(t), "held", dtype="<U6")
    ball[:i_pick], state[:i_pick] = pile, "ground"
    v0 = np.array([3.0, 0.0, 4.0])
    tau = t[i_rel:] - t[i_rel]
    ball[i_rel:] = tip[i_rel] + np.outer(tau, v0) + 0.5 * np.outer(tau**2, court.GRAVITY)
    state[i_rel + 1:] = "free"
    landed = ball[:, 2] < court.FLOOR_Z + court.BALL_RADIUS
    state[landed], ball[landed] = "done", ball[np.argmax(landed)]
    saturated = np.zeros((len(t), 4), dtype=bool)
    saturated[saturated_slice, saturated_joint] = True
    hoop = Hoop([3.2, 0.0, 1.55])
    plan = ShotPlan(True, "", "missed", "planned", tip[i_rel], hoop.center, pile, 1.0, v0, q_pile, q_rel,
                    qdot[i_rel], np.array([0.5, 0.6, 0.9, 0.3]), 0.8, arm.lock_prismatic)
    rim_at = i_rel + 80
    events = (Event("pickup", 3.0, pile), Event("release", 6.0, tip[i_rel]),
              Event("rim", float(t[rim_at]), ball[rim_at], np.array([0.0, 0.0, 1.0])))
    return ShotResult(t=t, q=q, qdot=qdot, tip=tip, ball_position=ball, ball_velocity=np.gradient(ball, t, axis=0),
                      ball_state=state, saturated=saturated, events=events, outcome="missed", made=False,
                      diagnosis="A hand-built throw.", plan=plan, hoop=hoop, phase_times=np.array([0.0, 3.0, 6.0, 9.0]),
                      t_release=6.0, release_velocity_error=0.0, tracking="clamped", q_min=arm.q_min, q_max=arm.q_max,
                      qdot_max=arm.qdot_max)


@pytest.fixture(scope="module")
def result():
    return synthetic_result()


def test_joint_plot_draws_positions_and_velocities_of_every_joint(result):
    fig = plots.plot_joints(result)
    axes = np.array(fig.axes).reshape(4, 2)
    for j in range(4):
        for column, data in ((0, result.q[:, j]), (1, result.qdot[:, j])):
            line = axes[j, column].lines[0]
            np.testing.assert_array_equal(line.get_xdata(), result.t)
            np.testing.assert_array_equal(line.get_ydata(), data)


def _horizontal_levels(ax):
    return sorted({float(line.get_ydata()[0]) for line in ax.lines
                   if len(set(np.atleast_1d(line.get_ydata()))) == 1 and len(line.get_xdata()) == 2
                   and line.get_xdata()[0] == 0 and line.get_xdata()[1] == 1})


def test_joint_plot_draws_the_limits_the_phases_and_the_release(result):
    fig = plots.plot_joints(result)
    axes = np.array(fig.axes).reshape(4, 2)
    for j in range(4):
        assert _horizontal_levels(axes[j, 0]) == [result.q_min[j], result.q_max[j]]
        assert _horizontal_levels(axes[j, 1]) == [-result.qdot_max[j], result.qdot_max[j]]
        spans = [p for p in axes[j, 0].patches if isinstance(p, Rectangle)]
        starts = sorted(round(p.get_x(), 9) for p in spans)
        assert starts == [0.0, 3.0, 6.0]
        verticals = [line for line in axes[j, 0].lines if list(line.get_xdata()) == [6.0, 6.0]]
        assert len(verticals) == 1  # the release instant


def test_joint_plot_highlights_exactly_the_clamped_samples():
    result = synthetic_result(saturated_slice=slice(100, 130), saturated_joint=1)
    axes = np.array(plots.plot_joints(result).axes).reshape(4, 2)
    for j in range(4):
        marked = [line for line in axes[j, 1].lines if line.get_linestyle() == "None" and len(line.get_xdata())]
        if j == 1:
            assert len(marked) == 1
            np.testing.assert_array_equal(marked[0].get_xdata(), result.t[100:130])
            np.testing.assert_array_equal(marked[0].get_ydata(), result.qdot[100:130, 1])
        else:
            assert marked == []


def test_joint_plot_of_the_locked_arm_shows_d_fixed():
    result = synthetic_result(Arm(lock_prismatic=True))
    ax = np.array(plots.plot_joints(result).axes).reshape(4, 2)[2, 0]
    np.testing.assert_array_equal(ax.lines[0].get_ydata(), 0.0)
    low, high = ax.get_ylim()
    assert low < 0.0 < high


def test_flight_plot_draws_the_ball_after_release_and_the_hoop_to_scale(result):
    fig = plots.plot_flight(result)
    side, top = fig.axes
    after = (result.t >= result.t_release) & (result.ball_state != "done")
    np.testing.assert_allclose(side.lines[0].get_ydata(), result.ball_position[after, 2])
    np.testing.assert_allclose(top.lines[0].get_xdata(), result.ball_position[after, 0])
    tubes = [p for p in side.patches if isinstance(p, Circle) and np.isclose(p.get_radius(), result.hoop.tube_radius)]
    assert len(tubes) == 2
    # The rim's front and back tube cross-sections lie 2 ring radii apart along the throw.
    xs = sorted(p.center[0] for p in tubes)
    assert xs[1] - xs[0] == pytest.approx(2 * result.hoop.ring_radius)
    rims = [p for p in top.patches if isinstance(p, Circle)]
    assert any(np.isclose(p.get_radius(), result.hoop.rim_radius) for p in rims)
    board = [p for p in side.patches if isinstance(p, Rectangle) and np.isclose(p.get_height(), result.hoop.backboard_height)]
    assert len(board) == 1 and board[0].get_y() == pytest.approx(result.hoop.backboard_center[2] - result.hoop.backboard_height / 2)
    assert side.get_aspect() == 1.0 and top.get_aspect() == 1.0


def test_flight_plot_marks_the_contacts_where_the_events_put_them(result):
    side, top = plots.plot_flight(result).axes
    rim_event = next(e for e in result.events if e.kind == "rim")
    marks = [line for line in top.lines if line.get_marker() == "X"]
    assert len(marks) == 1
    assert (marks[0].get_xdata()[0], marks[0].get_ydata()[0]) == pytest.approx(tuple(rim_event.position[:2]))
    labels = side.get_legend_handles_labels()[1]
    assert any(label.startswith("rim t=") for label in labels)


def _bare_flight():
    t = np.linspace(0.0, 1.0, 3)
    position = np.array([[0.8, 0.0, 1.2], [2.0, 0.0, 2.0], [3.2, 0.0, 1.55]])
    return Flight(t=t, position=position, velocity=np.zeros((3, 3)), state=np.array(["free"] * 3), events=(),
                  outcome="missed", made=False, t_made=float("nan"), rule="simple")


def test_flight_plot_needs_a_hoop_for_a_bare_flight():
    with pytest.raises(ValueError, match="hoop must be given"):
        plots.plot_flight(_bare_flight())
    side, _ = plots.plot_flight(_bare_flight(), [3.2, 0.0, 1.55]).axes
    np.testing.assert_array_equal(side.lines[0].get_ydata(), _bare_flight().position[:, 2])


@pytest.mark.parametrize("plot, argument, value, expected", [
    (plots.plot_joints, "result", None, "a ShotResult from simulate_shot"),
    (plots.plot_joints, "result", "x", "a ShotResult from simulate_shot"),
    (plots.plot_flight, "flight", "x", "a ShotResult from simulate_shot or a Flight"),
    (plots.plot_flight, "flight", None, "a ShotResult from simulate_shot or a Flight"),
    (plots.plot_make_map, "make_map", "x", "a make map from basketbro_edu.make_map"),
    (plots.plot_make_map, "make_map", None, "a make map from basketbro_edu.make_map"),
])
def test_plots_reject_what_is_not_their_result_naming_the_argument(plot, argument, value, expected):
    with pytest.raises(ValueError, match=f"^{argument} must be {expected}.*got {value!r}$"):
        plot(value)


def test_plots_reject_a_bad_hoop_or_bad_make_map_arrays(result):
    with pytest.raises(ValueError, match="^hoop must be"):
        plots.plot_flight(result, hoop="x")
    with pytest.raises(ValueError, match="^make_map must be .* got hoops"):
        plots.plot_make_map(SimpleNamespace(hoops=[["a", "b", "c"]], outcome=["made"], reason=[""]))
    with pytest.raises(ValueError, match="^max_reasons must be"):
        plots.plot_make_map(SimpleNamespace(hoops=np.zeros((1, 3)), outcome=["made"], reason=[""]), max_reasons="6")


def test_workspace_plot_shades_what_the_arm_can_reach():
    free, locked = Arm(), Arm(lock_prismatic=True)
    fig = plots.plot_workspace((free, locked), resolution=41)
    side = fig.axes[0]
    meshes = [c for c in side.collections if isinstance(c, QuadMesh)]
    assert len(meshes) == 2
    axis = np.linspace(-5.4, 5.4, 41)
    A, B = np.meshgrid(axis, axis)
    points = np.stack([A, np.zeros_like(A), B], -1).reshape(-1, 3)
    for mesh, arm in zip(meshes, (free, locked)):
        shaded = np.asarray(mesh.get_array()).ravel().astype(bool)
        np.testing.assert_array_equal(shaded, arm.reachable(points))
    # The locked arm reaches 2 m, the free arm 5 m (the report's two spheres).
    radius = np.linalg.norm(points, axis=1)
    locked_shaded = np.asarray(meshes[1].get_array()).ravel().astype(bool)
    assert radius[locked_shaded].max() <= 2.0 + 1e-9
    assert np.asarray(meshes[0].get_array()).ravel().astype(bool)[radius < 4.9].all()


@pytest.mark.parametrize("measure", plots.MEASURES)
@pytest.mark.parametrize("locked", [False, True])
def test_singularity_map_shows_the_measure_and_it_vanishes_on_the_overlaid_sets(measure, locked):
    arm = Arm(lock_prismatic=locked)
    fig = plots.plot_singularity_map(arm, measure, resolution=61)
    ax = fig.axes[0]
    mesh = next(c for c in ax.collections if isinstance(c, QuadMesh))
    values = np.asarray(mesh.get_array()).reshape(61, 61)
    tilt = np.linspace(-np.pi, np.pi, 61)
    T, E = np.meshgrid(tilt, tilt)
    d = 0.0 if locked else 1.0
    Q = np.stack([np.zeros(T.size), T.ravel(), np.full(T.size, d), E.ravel()], -1)
    np.testing.assert_allclose(values.ravel(), getattr(arm, measure)(Q))
    # On the set r = 0 (tip on the pan axis) the measure is 0: check at points of that set.
    tilt_on = np.linspace(1.1, 2.0, 7)  # where |(1 + d) cos(tilt)| <= 1, so that
    elbow_on = np.arccos(-(1 + d) * np.cos(tilt_on)) - tilt_on  # cos(tilt + elbow) = -(1 + d) cos(tilt)
    q_on = np.stack([np.zeros(7), tilt_on, np.full(7, d), elbow_on], -1)
    assert np.allclose(arm.fk(q_on)[:, 0], 0.0, atol=1e-12)
    assert np.allclose(getattr(arm, measure)(q_on), 0.0, atol=1e-9)
    if locked:  # the stretched and the folded elbow
        for elbow in (0.0, np.pi):
            q_line = np.stack([np.zeros(7), tilt_on, np.zeros(7), np.full(7, elbow)], -1)
            assert np.allclose(getattr(arm, measure)(q_line), 0.0, atol=1e-6)  # sqrt of a rounded det
    labels = ax.get_legend_handles_labels()[1]
    assert any(label.startswith("r = 0") for label in labels)
    dashed = [line for line in ax.lines if line.get_linestyle() == "--" and len(line.get_ydata())]
    assert sorted(float(line.get_ydata()[0]) for line in dashed) == ([-np.pi, 0.0, np.pi] if locked else [])


def test_singularity_map_rejects_an_unknown_measure():
    with pytest.raises(ValueError, match="measure"):
        plots.plot_singularity_map(Arm(), "condition")


def test_make_map_plot_colours_every_hoop_by_outcome_and_reason():
    X, Z = np.meshgrid(np.linspace(2.0, 7.0, 6), np.linspace(0.0, 3.0, 4))
    hoops = np.stack([X.ravel(), np.zeros(X.size), Z.ravel()], -1)
    outcome = np.where(X.ravel() < 5.5, "made", "missed").astype("<U12")
    outcome[Z.ravel() > 2.5] = "unreachable"
    reason = np.where(outcome == "missed", np.where(X.ravel() > 6.5, "needs 1.5 times the speed limit of tilt: move closer", "hit the rim"), "")
    reason = np.where(outcome == "unreachable", "release outside the workspace", reason)
    fig = plots.plot_make_map(SimpleNamespace(hoops=hoops, outcome=outcome, reason=reason, release=court.DEFAULT_RELEASE))
    ax = fig.axes[0]
    labels = fig.legends[0].get_texts()
    labels = [text.get_text().replace("\n    ", " ") for text in labels]
    counts = {label.rsplit(" (", 1)[0]: int(label.rsplit("(", 1)[1].rstrip(")")) for label in labels if "(" in label}
    assert counts["made"] == np.sum(outcome == "made")
    assert counts["missed: hit the rim"] == np.sum(reason == "hit the rim")
    assert counts["missed: needs N times the speed limit of tilt"] == np.sum(reason == "needs 1.5 times the speed limit of tilt: move closer")
    assert counts["unreachable: release outside the workspace"] == np.sum(outcome == "unreachable")
    mesh = next(c for c in ax.collections if isinstance(c, QuadMesh))
    grid = np.asarray(mesh.get_array()).reshape(4, 6)
    assert (grid[X < 5.5][Z[X < 5.5] <= 2.5] == 0).all()  # category 0 is "made"
    assert ax.get_xlabel() == "hoop x [m]" and ax.get_ylabel() == "hoop z [m]"


def test_make_map_plot_rejects_mismatched_arrays():
    with pytest.raises(ValueError, match="make_map"):
        plots.plot_make_map(SimpleNamespace(hoops=np.zeros((3, 3)), outcome=np.array(["made"]), reason=np.array([""])))


def test_plots_return_figures_that_pyplot_no_longer_tracks(result):
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    fig = plots.plot_joints(result)
    assert isinstance(fig, matplotlib.figure.Figure)
    assert plt.get_fignums() == before
