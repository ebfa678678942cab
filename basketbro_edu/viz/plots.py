"""Plots a student would put in a report: joints over time, the ball's flight, workspaces, singularity and make maps.

Every function returns a matplotlib ``Figure`` and never calls ``show``; a notebook cell that ends with the
call displays it, a script saves it with ``fig.savefig``. The figures are closed in pyplot's registry as
soon as they are built, so a notebook shows each exactly once and a long session does not pile them up.
Plots read results; they never recompute physics.

Arguments are checked (``basketbro_edu._checks``): ``arm`` and ``arms`` must be ``Arm`` objects, ``resolution``
a whole number of grid points per axis in [2, 1001] (so a map evaluates at most a million points per slice),
``max_reasons`` in [0, 100], ``title`` None or a string; anything else is a ValueError naming the argument.
"""

from __future__ import annotations

import io
import textwrap

import numpy as np

from .. import court
from .._checks import MAX_COORDINATE, as_arm, as_choice, as_count, as_positions, as_scalar, shown
from ..arm import JOINT_NAMES, JOINT_UNITS, Arm
from . import _shown, as_hoop, as_shot_result

#: Shading of the three phases of a throw, and their names.
PHASE_NAMES = ("to the pile", "windup to release", "follow-through")
PHASE_COLORS = ("#dbe9f6", "#fde9c9", "#e3f1dc")
#: Colours of the make-map outcomes.
OUTCOME_COLORS = {"made": "#2ca02c", "missed": "#d62728", "unreachable": "#7f7f7f"}
_JOINT_LABELS = ("pan", "tilt", "d", "elbow")
#: Grid points per axis a workspace or singularity map accepts.
RESOLUTION_RANGE = (2, 1001)
#: Most reasons a make map lists per outcome.
MAX_REASONS = 100


def _title(title):
    """A figure title: None (the default title) or a string."""
    if title is not None and not isinstance(title, str):
        raise ValueError(f"title must be a string or None, got {shown(title)}")
    return title


def _resolution(resolution):
    return as_count(resolution, "resolution", "grid points per axis", *RESOLUTION_RANGE)


def _figure(**kwargs):
    import matplotlib.pyplot as plt

    fig = plt.figure(**kwargs)
    plt.close(fig)  # the caller owns it: displayed once as a cell's value, never again by pyplot
    return fig


# -- the joints over time --------------------------------------------------------------------------


def plot_joints(result, *, title=None):
    """Joint positions and velocities against time: one row per joint, positions left, velocities right.

    Drawn from a ``ShotResult``: the position limits ``q_min, q_max`` and the velocity limits
    ``+-qdot_max`` (dashed), the three phases shaded (``phase_times``), the release instant
    (``t_release``, vertical line) and the samples where the tracker clamped a joint (``saturated``,
    red dots) - the report's section 6 figures, with the limits and the clamping made visible.
    Units: s, and rad, m, rad/s, m/s per joint. ``title=""`` leaves the title out (default: the outcome
    and the diagnosis). Anything but a ``ShotResult`` is a ValueError.
    """
    result = as_shot_result(result)
    title = _title(title)
    fig = _figure(figsize=(10, 8), layout="constrained")
    _draw_joints(fig, result)
    if title != "":
        plan = getattr(result, "plan", None)
        strategy = f", strategy {plan.strategy!r}" if plan is not None else ""
        fig.suptitle(title or f"Shot {result.outcome}{strategy}: {result.diagnosis}", fontsize=10, wrap=True)
    return fig


def _joint_series(result):
    """Per panel (joint j, positions then velocities): (values (K,), low limit, high limit, label)."""
    q, qdot = np.asarray(result.q, dtype=float), np.asarray(result.qdot, dtype=float)
    for j in range(4):
        unit = JOINT_UNITS[j]
        yield q[:, j], result.q_min[j], result.q_max[j], f"{_JOINT_LABELS[j]} [{unit}]"
        yield qdot[:, j], -result.qdot_max[j], result.qdot_max[j], f"{_JOINT_LABELS[j]} rate [{unit}/s]"


def _draw_joints(fig, result):
    """Draw the 4 x 2 joint panels of ``result`` on ``fig``; return the artists that change from shot to shot
    (per panel: the curve, the clamped samples, the release line)."""
    t = np.asarray(result.t, dtype=float)
    saturated = np.asarray(result.saturated, dtype=bool)
    axes = fig.subplots(4, 2, sharex=True, squeeze=False)
    phases = np.asarray(result.phase_times, dtype=float)
    moving = []
    for panel, (values, low, high, what) in enumerate(_joint_series(result)):
        j, column = divmod(panel, 2)
        ax = axes[j, column]
        for k in range(len(phases) - 1):
            ax.axvspan(phases[k], phases[k + 1], color=PHASE_COLORS[k % 3], lw=0,
                       label=PHASE_NAMES[k % 3] if j == 0 and column == 0 else None)
        curve, = ax.plot(t, values, color="C0", lw=1.6, label="actual" if j == 0 else None)
        for limit in (low, high):
            ax.axhline(limit, color="0.3", ls="--", lw=0.9, label="limit" if j == 0 and limit == low else None)
        release = ax.axvline(result.t_release, color="C2", lw=1.2, label="release" if j == 0 else None)
        hit = saturated[:, j]
        clamped, = ax.plot(t[hit], values[hit], ".", color="C3", ms=3.5,
                           label="clamped" if j == 0 and saturated.any() else None)
        ax.set_ylabel(what)
        if low == high:  # a locked joint: show a little room around the fixed value
            ax.set_ylim(low - 0.1, high + 0.1)
        moving.append((curve, clamped, release))
    axes[0, 0].set_title("joint positions")
    axes[0, 1].set_title("joint velocities")
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    handles, labels = [], []
    for ax in axes[0]:
        for h, l in zip(*ax.get_legend_handles_labels()):
            if l not in labels:
                handles.append(h)
                labels.append(l)
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), frameon=False)
    return moving


class JointPlot:
    """The joint plot of ``plot_joints`` kept on one figure and redrawn per shot as fast as a slider needs.

    ``png(result)`` returns the PNG of ``result``'s joint plot (no title: the shot lab prints the
    diagnosis beside it). The axes, limits, phases and legend are drawn once and kept as a bitmap; a new
    result of the same time base and limits only redraws its curves, clamped samples and release line
    over that bitmap (matplotlib's blitting). A result with other limits, phases or a curve outside the
    axes draws the figure afresh (with constrained layout, once). The curves are the result's own samples.
    """

    def __init__(self, *, dpi=80):
        self.dpi = dpi
        self.figure = None
        self._key = None

    def _frame_key(self, result):
        t = np.asarray(result.t, dtype=float)
        return (t[0], t[-1], len(t), tuple(np.round(result.phase_times, 9)), tuple(result.q_min), tuple(result.q_max),
                tuple(result.qdot_max), bool(np.any(result.saturated)))  # the legend names "clamped" only if any

    def _fits(self, result):
        for (curve, _, _), (values, _, _, _) in zip(self._moving, _joint_series(result)):
            low, high = curve.axes.get_ylim()
            if not (np.all(values >= low) and np.all(values <= high)):
                return False
        return True

    def _redraw(self, result):
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        self.figure = _figure(figsize=(10, 8), dpi=self.dpi, layout="constrained")
        FigureCanvasAgg(self.figure)
        self._moving = _draw_joints(self.figure, result)
        for artist in (a for group in self._moving for a in group):
            artist.set_animated(True)  # left out of the background bitmap
        self.figure.canvas.draw()
        self.figure.set_layout_engine("none")  # the layout is fixed from now on: no relayout per shot
        self._background = self.figure.canvas.copy_from_bbox(self.figure.bbox)
        self._key = self._frame_key(result)

    def png(self, result) -> bytes:
        """The joint plot of ``result`` as PNG bytes (see the class docstring)."""
        import PIL.Image

        result = as_shot_result(result)
        if self._key != self._frame_key(result) or not self._fits(result):
            self._redraw(result)
        t = np.asarray(result.t, dtype=float)
        saturated = np.asarray(result.saturated, dtype=bool)
        canvas = self.figure.canvas
        canvas.restore_region(self._background)
        for panel, ((curve, clamped, release), (values, _, _, _)) in enumerate(zip(self._moving, _joint_series(result))):
            hit = saturated[:, panel // 2]
            curve.set_data(t, values)
            clamped.set_data(t[hit], values[hit])
            release.set_xdata([result.t_release, result.t_release])
            for artist in (curve, clamped, release):
                curve.axes.draw_artist(artist)
        buffer = io.BytesIO()
        PIL.Image.frombuffer("RGBA", canvas.get_width_height(), canvas.buffer_rgba(), "raw", "RGBA", 0, 1).save(
            buffer, format="png", compress_level=1)
        return buffer.getvalue()


# -- the ball's flight -----------------------------------------------------------------------------


def _flight_samples(flight):
    """(positions (K, 3), events, hoop or None) of a ShotResult's or a Flight's free flight."""
    from ..results import Flight, ShotResult

    if not isinstance(flight, (ShotResult, Flight)):
        raise ValueError(f"flight must be a ShotResult from simulate_shot or a Flight from flight.fly, "
                         f"got {_shown(flight)}")
    if isinstance(flight, ShotResult):  # the samples from the release on
        t = np.asarray(flight.t, dtype=float)
        after = t >= flight.t_release - 1e-12
        states = np.asarray(flight.ball_state).astype(str)
        after &= states != "done"
        return np.asarray(flight.ball_position, dtype=float)[after], flight.events, flight.hoop
    return np.asarray(flight.position, dtype=float), flight.events, None


_EVENT_MARKERS = {"release": ("o", "C2"), "rim": ("X", "C3"), "backboard": ("s", "C1"), "made": ("*", "C2"),
                  "floor": ("v", "0.3"), "stuck": ("P", "C4")}


def plot_flight(flight, hoop=None, *, title=None):
    """The ball's flight in a side view (along the throw) and a top view, with the hoop drawn to scale.

    ``flight`` is a ``ShotResult`` (its samples from the release on) or a ``results.Flight``; ``hoop``
    (a ``Hoop`` or a (3,) rim centre, m) defaults to the result's. The side view's horizontal axis is
    the distance along the horizontal line from the release point to the rim centre. The rim tube,
    the backboard and the floor are drawn at their real size (equal axis scales); contacts and the
    outcome are marked where the events say they happened. Any other ``flight`` is a ValueError.
    """
    positions, events, own_hoop = _flight_samples(flight)
    title = _title(title)
    hoop = own_hoop if hoop is None else hoop
    if hoop is None:
        raise ValueError("hoop must be given (a Hoop or a (3,) rim centre) when plotting a Flight")
    if len(positions) == 0:
        raise ValueError("flight must contain at least one sample after the release")
    drawing = as_hoop(hoop)
    start = positions[0]
    direction = drawing.center[:2] - start[:2]
    norm = np.linalg.norm(direction)
    direction = direction / norm if norm > 1e-9 else np.array([1.0, 0.0])

    def along(p):
        return (np.asarray(p, dtype=float)[..., :2] - start[:2]) @ direction

    from matplotlib.patches import Circle, Rectangle

    fig = _figure(figsize=(10, 4.8), layout="constrained")
    side, top = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.6, 1]})
    side.plot(along(positions), positions[:, 2], color="#ee6a1b", lw=1.8, label="ball centre")
    top.plot(positions[:, 0], positions[:, 1], color="#ee6a1b", lw=1.8)
    # The rim: its tube in cross-section at the front and the back (side), the circle (top).
    u_rim = along(drawing.center)
    for sign in (-1.0, 1.0):
        side.add_patch(Circle((u_rim + sign * (drawing.rim_radius + drawing.tube_radius), drawing.center[2]),
                              drawing.tube_radius, color="#c81414"))
    side.plot([u_rim - drawing.rim_radius, u_rim + drawing.rim_radius], [drawing.center[2]] * 2, color="#c81414",
              lw=0.8, ls=":", label="rim")
    for radius in (drawing.rim_radius, drawing.rim_radius + 2 * drawing.tube_radius):
        top.add_patch(Circle(drawing.center[:2], radius, fill=False, color="#c81414", lw=1.2))
    # The backboard: a vertical segment in the side view, a horizontal one in the top view.
    u_board = along(drawing.backboard_center)
    half = drawing.backboard_height / 2
    side.add_patch(Rectangle((u_board - 0.015, drawing.backboard_center[2] - half), 0.03, drawing.backboard_height,
                             color="0.35", label="backboard"))
    across = np.array([-drawing.backboard_normal[1], drawing.backboard_normal[0]]) * drawing.backboard_width / 2
    ends = np.stack([drawing.backboard_center[:2] - across, drawing.backboard_center[:2] + across])
    top.plot(ends[:, 0], ends[:, 1], color="0.35", lw=3)
    side.axhline(drawing.floor_z, color="0.5", lw=1.5, label="floor")
    # The ball's size at the release and the events.
    side.add_patch(Circle((0.0, start[2]), court.BALL_RADIUS, fill=False, color="#ee6a1b", lw=0.8))
    for event in events:
        if event.kind not in _EVENT_MARKERS or event.kind == "pickup":
            continue
        marker, color = _EVENT_MARKERS[event.kind]
        p = np.asarray(event.position, dtype=float)
        side.plot(along(p), p[2], marker, color=color, ms=9, mec="k", mew=0.5, label=f"{event.kind} t={event.t:.2f} s")
        top.plot(p[0], p[1], marker, color=color, ms=9, mec="k", mew=0.5)
    side.set_aspect("equal", adjustable="datalim")
    top.set_aspect("equal", adjustable="datalim")
    side.set_xlabel("distance along the throw [m]")
    side.set_ylabel("z [m]")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    side.set_title("side view")
    top.set_title("top view")
    side.legend(fontsize=7, loc="lower left")
    outcome = getattr(flight, "outcome", "")
    fig.suptitle(title or f"Ball flight: {outcome}", fontsize=10)
    return fig


# -- workspaces ------------------------------------------------------------------------------------


def plot_workspace(arms=None, *, resolution=161, z_top=None):
    """Workspace slices of one or more arms: the vertical plane y = 0 and a horizontal plane z = ``z_top``.

    ``arms`` is an ``Arm`` or a sequence of them (default: the free and the locked arm). A point is
    shaded where ``arm.reachable`` says the tip can get there within the joint limits (an exact test
    from geometry). ``z_top`` defaults to the regulation rim height (m). The floor, the default release
    point and the default hoop are drawn for scale.
    """
    if arms is None:
        arms = (Arm(), Arm(lock_prismatic=True))
    elif isinstance(arms, Arm):
        arms = (arms,)
    elif not isinstance(arms, (list, tuple)) or not arms:
        raise ValueError(f"arms must be an Arm or a non-empty list of Arms, got {shown(arms)}")
    arms = [as_arm(arm, f"arms[{k}]") for k, arm in enumerate(arms)]
    n = _resolution(resolution)
    z_top = court.DEFAULT_HOOP[2] if z_top is None else as_scalar(
        z_top, "z_top", "height in metres", low=-MAX_COORDINATE, high=MAX_COORDINATE)
    reach = 5.4
    axis = np.linspace(-reach, reach, n)
    A, B = np.meshgrid(axis, axis)
    zeros = np.zeros_like(A)
    slices = {"side": np.stack([A, zeros, B], -1).reshape(-1, 3), "top": np.stack([A, B, zeros + z_top], -1).reshape(-1, 3)}
    import matplotlib.colors as mcolors

    fig = _figure(figsize=(10, 5), layout="constrained")
    side, top = fig.subplots(1, 2)
    colors = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd")
    for k, arm in enumerate(arms):
        color = colors[k % len(colors)]
        label = "locked (d = 0)" if arm.lock_prismatic else "free"
        for ax, key in ((side, "side"), (top, "top")):
            inside = np.asarray(arm.reachable(slices[key]), dtype=bool).reshape(A.shape)
            cmap = mcolors.ListedColormap([(0, 0, 0, 0), mcolors.to_rgba(color, 0.35)])
            ax.pcolormesh(A, B, inside.astype(float), cmap=cmap, vmin=0, vmax=1, shading="nearest", rasterized=True)
            ax.contour(A, B, inside.astype(float), levels=[0.5], colors=[color], linewidths=1.2)
        side.plot([], [], color=color, lw=6, alpha=0.5, label=f"{label} arm")
    side.axhline(court.FLOOR_Z, color="0.4", lw=1.5, label="floor")
    for ax, (i, j) in ((side, (0, 2)), (top, (0, 1))):
        ax.plot(court.DEFAULT_RELEASE[i], court.DEFAULT_RELEASE[j], "o", color="#22cc44", mec="k", label="release")
        ax.plot(court.DEFAULT_HOOP[i], court.DEFAULT_HOOP[j], "o", color="#c81414", mec="k", label="hoop")
        ax.plot(0, 0, "+", color="k", ms=10)
        ax.set_aspect("equal")
    side.set_xlabel("x [m]")
    side.set_ylabel("z [m]")
    side.set_title("vertical slice y = 0")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.set_title(f"horizontal slice z = {z_top:.2f} m")
    side.legend(fontsize=8, loc="lower left")
    fig.suptitle("Where the tip can go", fontsize=11)
    return fig


# -- singularity maps ------------------------------------------------------------------------------

MEASURES = ("manipulability", "min_singular_value")


def plot_singularity_map(arm=None, measure="manipulability", *, d=None, resolution=181):
    """A map of ``measure`` over (tilt, elbow) at a fixed extension d, with the singular sets overlaid.

    The measure does not depend on pan. ``measure`` is "manipulability" (sqrt(det(J J^T)), Yoshikawa)
    or "min_singular_value" (the smallest singular value of J); both are 0 exactly on a singular set.
    Overlaid: the set where the tip is on the pan axis (r = 0: pan moves nothing), and for the locked
    arm the stretched and folded elbow (theta_elbow = 0, +-pi: the 3 x 3 J loses rank). ``d`` (m)
    defaults to 1 m for the free arm and 0 for the locked one (any d in [0, 1e6] m is drawn);
    ``resolution`` is the grid size per axis, in [2, 1001].
    """
    arm = Arm() if arm is None else as_arm(arm)
    measure = as_choice(measure, "measure", MEASURES)
    if d is None:
        d = 0.0 if arm.lock_prismatic else 1.0
    d = as_scalar(d, "d", "extension in metres", low=0.0, high=MAX_COORDINATE)
    n = _resolution(resolution)
    tilt = np.linspace(arm.q_min[1], arm.q_max[1], n)
    elbow = np.linspace(arm.q_min[3], arm.q_max[3], n)
    T, E = np.meshgrid(tilt, elbow)
    Q = np.stack([np.zeros(T.size), T.ravel(), np.full(T.size, d), E.ravel()], -1)
    values = getattr(arm, measure)(Q).reshape(T.shape)
    r = arm.fk(Q)[:, 0].reshape(T.shape)  # with pan = 0 the tip's horizontal reach is its x
    fig = _figure(figsize=(7, 5.6), layout="constrained")
    ax = fig.subplots()
    mesh = ax.pcolormesh(T, E, values, cmap="viridis", shading="nearest", rasterized=True)
    fig.colorbar(mesh, ax=ax, label=measure.replace("_", " "))
    ax.contour(T, E, r, levels=[0.0], colors=["#ff3b30"], linewidths=2.0)
    ax.plot([], [], color="#ff3b30", lw=2, label="r = 0: tip on the pan axis")
    if arm.lock_prismatic:
        for value in (0.0, -np.pi, np.pi):
            ax.axhline(value, color="white", lw=2.0, ls="--")
        ax.plot([], [], color="white", lw=2, ls="--", label="elbow 0 or +-pi: stretched / folded")
    ax.set_xlabel("theta_tilt [rad]")
    ax.set_ylabel("theta_elbow [rad]")
    mode = "locked arm" if arm.lock_prismatic else f"free arm, d = {d:g} m"
    ax.set_title(f"{measure.replace('_', ' ')} ({mode}); singular sets overlaid", fontsize=10)
    ax.legend(fontsize=8, loc="upper right", facecolor="0.6")
    return fig


# -- make maps -------------------------------------------------------------------------------------


def _map_axes(hoops):
    """The two hoop coordinates that vary over the map (indices into x, y, z)."""
    spread = np.ptp(hoops, axis=0)
    varying = [i for i in range(3) if spread[i] > 1e-12]
    if len(varying) == 2:
        return varying
    if len(varying) == 1:
        return [varying[0], 2 if varying[0] != 2 else 0]
    return [0, 2]


def _reason_kind(reason: str) -> str:
    """A reason without its numbers and its advice, so that shots failing the same way share a legend entry.

    >>> _reason_kind("needs 1.23 times the speed limit of joint d: move the hoop closer")
    'needs N times the speed limit of joint d'
    """
    import re

    return re.sub(r"\d+(\.\d+)?", "N", reason).split(":")[0].strip()


def plot_make_map(make_map, *, max_reasons=6, title=None):
    """Made / missed / unreachable over a grid of hoop positions, each reason a legend entry.

    ``make_map`` has ``hoops`` (N, 3) in m, ``outcome`` (N,) and ``reason`` (N,) string arrays, as
    ``basketbro_edu.make_map`` returns. The two coordinates that vary across the hoops are the axes.
    Misses and unreachable hoops are split by their reason (the ``max_reasons`` most frequent ones;
    the rest are grouped as "other"). A regular grid is drawn as cells, scattered hoops as squares.
    Anything without those three arrays is a ValueError.
    """
    import matplotlib
    import matplotlib.colors as mcolors

    max_reasons = as_count(max_reasons, "max_reasons", "reasons shown per outcome", 0, MAX_REASONS)
    title = _title(title)
    expected = "a make map from basketbro_edu.make_map (hoops (N, 3) in m, outcome (N,), reason (N,))"
    if not all(hasattr(make_map, field) for field in ("hoops", "outcome", "reason")):
        raise ValueError(f"make_map must be {expected}, got {_shown(make_map)}")
    try:
        hoops, single = as_positions(make_map.hoops, "make_map.hoops", "hoop centres in metres")
    except ValueError as error:
        raise ValueError(f"make_map must be {expected}, got hoops {_shown(make_map.hoops)} ({error})") from None
    if single:
        raise ValueError(f"make_map must be {expected}, got hoops of shape (3,)")
    outcome = np.atleast_1d(np.asarray(make_map.outcome).astype(str))
    reason = np.array([_reason_kind(text) for text in np.atleast_1d(np.asarray(make_map.reason).astype(str))],
                      dtype=str)
    if hoops.ndim != 2 or hoops.shape[1] != 3 or len(outcome) != len(hoops) or len(reason) != len(hoops):
        raise ValueError("make_map must have hoops (N, 3), outcome (N,) and reason (N,) of the same N")
    # One category per (outcome, reason) group: made; the most frequent reasons of each failure; other.
    categories, colors = ["made"], [OUTCOME_COLORS["made"]]
    code = np.zeros(len(hoops), dtype=int)
    for kind, cmap in (("missed", "Reds"), ("unreachable", "Greys")):
        mask = outcome == kind
        if not mask.any():
            continue
        labels, counts = np.unique(reason[mask], return_counts=True)
        shown = list(labels[np.argsort(-counts, kind="stable")][:max_reasons])
        shades = matplotlib.colormaps[cmap](np.linspace(0.85, 0.35, len(shown) + 1))
        groups = [(mask & (reason == text), f"{kind}: {text or 'no reason given'}") for text in shown]
        groups.append((mask & ~np.isin(reason, shown), f"{kind}: other"))
        for k, (members, label) in enumerate(groups):
            if members.any():
                code[members] = len(categories)
                categories.append(label)
                colors.append(mcolors.to_hex(shades[k]))
    i, j = _map_axes(hoops)
    fig = _figure(figsize=(8, 6), layout="constrained")
    ax = fig.subplots()
    cmap = mcolors.ListedColormap(colors)
    xs, ys = np.unique(hoops[:, i]), np.unique(hoops[:, j])
    if len(xs) * len(ys) == len(hoops) and len(hoops) > 1:
        grid = np.full((len(ys), len(xs)), -1)
        grid[np.searchsorted(ys, hoops[:, j]), np.searchsorted(xs, hoops[:, i])] = code
        ax.pcolormesh(xs, ys, np.ma.masked_less(grid, 0), cmap=cmap, vmin=-0.5, vmax=len(colors) - 0.5,
                      shading="nearest")
    else:
        ax.scatter(hoops[:, i], hoops[:, j], c=code, cmap=cmap, vmin=-0.5, vmax=len(colors) - 0.5, marker="s", s=60)
    for k, label in enumerate(categories):
        text = textwrap.fill(f"{label} ({int(np.sum(code == k))})", 90, subsequent_indent="    ")
        ax.plot([], [], "s", color=colors[k], ms=9, label=text)
    release = getattr(make_map, "release", None)
    if release is not None and np.shape(release) == (3,):
        release = np.asarray(release, dtype=float)
        ax.plot(release[i], release[j], "o", color="#22cc44", mec="k", ms=9, label="release")
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(f"hoop {'xyz'[i]} [m]")
    ax.set_ylabel(f"hoop {'xyz'[j]} [m]")
    fig.legend(*ax.get_legend_handles_labels(), fontsize=8, loc="outside lower center", ncol=1, frameon=False)
    made = float(np.mean(outcome == "made")) if len(outcome) else 0.0
    ax.set_title(title or f"Make map: {made:.0%} of {len(outcome)} hoop positions made", fontsize=10)
    return fig


def plot_make_window(window, *, title=None):
    """The make window: which (launch angle, release speed) send the ideal ball in, with the plan's throw and the
    least-speed throw marked. ``window`` is a ``results.MakeWindow`` (``shot.make_window``).

    The window is a thin band: near the least-speed throw it is widest in angle, and a lob trades speed margin
    for angle margin. Anything else is a ValueError.
    """
    from ..results import MakeWindow

    if not isinstance(window, MakeWindow):
        raise ValueError(f"window must be a MakeWindow from basketbro_edu.shot.make_window, got {_shown(window)}")
    import matplotlib.colors as mcolors

    fig = _figure(figsize=(7, 5), layout="constrained")
    ax = fig.subplots()
    cmap = mcolors.ListedColormap(["#f4f4f4", OUTCOME_COLORS["made"]])
    ax.pcolormesh(np.degrees(window.launch_angle), window.speed, window.made.astype(int), cmap=cmap, vmin=0, vmax=1,
                  shading="nearest")
    ax.plot([], [], "s", color=OUTCOME_COLORS["made"], label="the ideal ball goes in")
    ax.plot(np.degrees(window.chosen[0]), window.chosen[1], "*", color="k", ms=14,
            label=f"the planned throw ({window.strategy})")
    ax.plot(np.degrees(window.min_speed[0]), window.min_speed[1], "o", mfc="none", mec="#1f77b4", mew=2, ms=10,
            label="the least-speed throw")
    ax.set_xlabel("launch angle [deg]")
    ax.set_ylabel("release speed [m/s]")
    ax.set_title(title or "make window of the throw from "
                 + ", ".join(f"{v:.2f}" for v in window.release) + " m")
    ax.legend(loc="upper left", fontsize=8)
    return fig
