"""The shot lab and the teach pendant: ipywidgets around the planner, the simulator, the plots and the scene.

``ShotLab()`` is the report's RViz session in a notebook: sliders place the release point and the hoop
(the report's draggable markers), the Shoot button is its Enter key, and the lab shows the outcome, the
diagnosis in words, the joint plot and the throw in 3D; while a control is dragged its outcome line gives
the planner's verdict live. ``JointSliders(arm)`` is a teach pendant: one slider per joint, the arm and
its tip coordinates follow as the slider moves. The 3D view is updated in place (``viz.viewer``).

Both are plain objects holding their widgets, so they run headless: a test sets slider values, calls
``lab.shoot_button.click()`` and reads ``lab.outcome.value``, ``lab.figure`` (the matplotlib Figure
drawn) and ``lab.scene.window.commands`` (what the meshcat backend received). A notebook cell that
ends with ``ShotLab()`` displays it (``_repr_mimebundle_``); ``lab.widget`` is the box itself.

A bad combination (a release outside the workspace, an exception anywhere in planning or simulation)
shows a message in the lab, never a traceback, and takes the previous throw off the screen: the joint
plot is cleared and the 3D view shows the markers without a throw, under a notice saying why. Moving a
marker also stops the previous throw in the 3D view (it flew to the old markers).
"""

from __future__ import annotations

import html

import numpy as np

from .. import court
from .._checks import as_arm
from ..arm import JOINT_NAMES, JOINT_UNITS, Arm
from ..strategies import STRATEGIES


#: Slider ranges (m): wide enough to leave the locked arm's 2 m and the free arm's 5 m workspace.
RELEASE_RANGES = ((-3.0, 5.0), (-3.0, 3.0), (-1.4, 4.5))
HOOP_RANGES = ((0.5, 10.0), (-5.0, 5.0), (-1.0, 4.5))


def _message(text: str, color: str = "#333") -> str:
    return f'<span style="color: {color}">{html.escape(text)}</span>'


class _SceneView:
    """The 3D view inside a widget, under a notice line: the scene's in-notebook ``MeshcatView``, or an iframe on the live viewer.

    The server-less view receives every command the scene sends as it is sent, so nothing is rebuilt;
    the live viewer updates by itself.
    """

    def __init__(self, scene, height=420):
        import ipywidgets as widgets

        self.scene = scene
        self.notice = widgets.HTML("")
        self.frame = scene.view(height)
        self.widget = widgets.VBox([self.notice, self.frame], layout=widgets.Layout(flex="1"))

    def refresh(self, notice=""):
        """Show the scene (its current state reaches the view by itself) under ``notice`` if given."""
        self.notice.value = f'<div style="color: #a15c00; font-weight: bold">{html.escape(notice)}</div>' if notice else ""
        self.frame.layout.display = None

    def blank(self, notice):
        """Show ``notice`` alone: the scene could not be drawn, so no stale picture stays on screen."""
        self.refresh(notice)
        self.frame.layout.display = "none"


def _slider(description, low, high, value, step):
    import ipywidgets as widgets

    # continuous_update: the lab's verdict and the pendant's arm follow the slider while it is dragged.
    return widgets.FloatSlider(value=float(value), min=low, max=high, step=step, description=description,
                               continuous_update=True, readout_format=".2f",
                               style={"description_width": "initial"})


def _checkbox(description, value=False):
    import ipywidgets as widgets

    # indent=False and an automatic width: the whole label shows, never "lock the prismatic joint (d ...".
    return widgets.Checkbox(value=value, description=description, indent=False,
                            style={"description_width": "initial"}, layout=widgets.Layout(width="auto"))


def _no_unknown(unknown, what):
    """A ValueError naming the first keyword a panel does not take (its options are ``arm`` and ``backend``)."""
    if unknown:
        raise ValueError(f"{sorted(unknown)[0]} is not an option of {what}; the options are arm and backend")


class _Panel:
    """What the lab and the pendant share: shown by Jupyter as their ``widget``, closed with their scene."""

    def _repr_mimebundle_(self, **kwargs):
        bundle = self.widget._repr_mimebundle_(**kwargs)
        data = bundle[0] if isinstance(bundle, tuple) else bundle
        # What a front end without widgets shows instead of "VBox(children=(...": a line saying what this is.
        data["text/plain"] = f"{type(self).__name__}: sliders and a 3D view (run the cell to use them)"
        return bundle

    def display(self):
        from IPython.display import display

        display(self.widget)

    def close(self):
        """Close the widgets and stop the scene's live server, if any."""
        self.widget.close()
        self.scene.close()


_OUTCOME_COLORS = {"made": "#1a7f1a", "missed": "#b00", "unreachable": "#a15c00"}


def _outcome_line(outcome, text=""):
    color = _OUTCOME_COLORS.get(outcome, "#333")
    tail = f" {html.escape(text)}" if text else ""
    return f'<b style="color: {color}">{html.escape(outcome.upper())}</b>{tail}'


class ShotLab(_Panel):
    """Sliders for the release point and the hoop, options, a Shoot button, the outcome, the plot and the 3D view.

    While a control moves, the outcome line gives the planner's verdict for the controls as they stand
    (made / missed / unreachable and why: ``plan_shot`` alone, tens of milliseconds, and always the
    outcome the shot will have); Shoot runs the whole shot and shows its outcome, its diagnosis, the
    joint plot and the throw in the 3D view, updated in place.

    Parameters
    ----------
    arm:
        The base arm (default ``Arm()``); the lock toggle and the velocity-limit scale derive the arm
        actually used for each shot from it.
    backend:
        The scene backend, ``"auto"``, ``"live"`` or ``"static"`` (see ``basketbro_edu.viz.windows``).
    """

    def __init__(self, arm=None, *, backend="auto", **unknown):
        import ipywidgets as widgets

        from .plots import JointPlot
        from .scene import Scene

        _no_unknown(unknown, "ShotLab")
        self.base_arm = Arm() if arm is None else as_arm(arm)
        self.result = None
        self.figure = None
        self.joint_plot = JointPlot()
        self.scene = Scene(self.base_arm, backend=backend)
        self.view = _SceneView(self.scene)
        axes = "xyz"
        self.release_sliders = [
            _slider(f"release {axes[i]} [m]", *RELEASE_RANGES[i], court.DEFAULT_RELEASE[i], 0.05) for i in range(3)
        ]
        self.hoop_sliders = [_slider(f"hoop {axes[i]} [m]", *HOOP_RANGES[i], court.DEFAULT_HOOP[i], 0.05) for i in range(3)]
        self.lock = _checkbox("lock the prismatic joint (d = 0)", self.base_arm.lock_prismatic)
        self.strategy = widgets.Dropdown(options=list(STRATEGIES), value=next(iter(STRATEGIES)), description="strategy")
        self.speed_scale = _slider("velocity-limit scale", 0.2, 3.0, 1.0, 0.05)
        self.secondary = _checkbox("secondary task: pull toward home")
        self._throw_shown = False
        self.shoot_button = widgets.Button(description="Shoot", button_style="warning", icon="basketball-ball")
        self.outcome = widgets.HTML("")
        self.outcome.add_class("basketbro-outcome")  # the line a browser test (or a stylesheet) looks for
        self.diagnosis = widgets.HTML(_message("Place the release point and the hoop, then press Shoot."))
        # Hidden until the first shot: an empty image would show the browser's broken-image icon.
        self.plot = widgets.Image(format="png", layout=widgets.Layout(width="100%", display="none"))
        for slider in self.release_sliders + self.hoop_sliders:
            slider.observe(self._on_marker, names="value")
        for control in (self.lock, self.strategy, self.speed_scale, self.secondary):
            control.observe(self._on_option, names="value")
        self._on_lock()
        self.shoot_button.on_click(lambda _button: self.shoot())
        controls = widgets.VBox(
            [widgets.HTML("<b>release point</b>"), *self.release_sliders, widgets.HTML("<b>hoop</b>"),
             *self.hoop_sliders, self.lock, self.strategy, self.speed_scale, self.secondary, self.shoot_button],
            layout=widgets.Layout(min_width="320px"),
        )
        top = widgets.HBox([controls, self.view.widget])
        self.widget = widgets.VBox([top, self.outcome, self.diagnosis, self.plot])
        self.view.refresh()
        self.verdict()

    # -- reading the controls --------------------------------------------------------------------

    @property
    def release(self) -> np.ndarray:
        return np.array([s.value for s in self.release_sliders], dtype=np.float64)

    @property
    def hoop(self) -> np.ndarray:
        return np.array([s.value for s in self.hoop_sliders], dtype=np.float64)

    def arm(self) -> Arm:
        """The arm of the next shot: the base arm, locked or not, its velocity limits scaled."""
        base = self.base_arm
        home = base.home.copy()
        if self.lock.value:
            home[2] = 0.0
        return Arm(lock_prismatic=bool(self.lock.value), q_min=base.q_min.copy(), q_max=base.q_max.copy(),
                   qdot_max=base.qdot_max * float(self.speed_scale.value), home=home)

    def options(self) -> dict:
        """The keyword options handed to ``plan_shot`` and ``simulate_shot``."""
        options = {"strategy": self.strategy.value}
        if self.secondary.value and not self.lock.value:  # the locked arm has no null space to use
            options["secondary"] = "home"
        return options

    # -- reacting --------------------------------------------------------------------------------

    def verdict(self):
        """Show the planner's verdict for the controls as they stand (no simulation); return the ``ShotPlan``.

        The plan's ``expected_outcome`` is always the outcome Shoot will give, so this line is exact.
        Returns None (and says why) when the controls describe no shot that can be planned.
        """
        from ..planner import plan_shot

        try:
            plan = plan_shot(self.arm(), self.release, self.hoop, **self.options())
        except Exception as error:  # noqa: BLE001 - a bad combination is a message, never a traceback
            self.outcome.value = _message(f"This shot cannot be planned: {error}", "#b00")
            return None
        if plan.reason:
            text = f"(predicted) {plan.reason}"
        else:
            text = (f"(predicted) flight {plan.flight_time:.2f} s, the busiest joint at "
                    f"{100 * float(np.max(plan.peak_speed_ratio)):.0f}% of its speed limit")
        self.outcome.value = _outcome_line(plan.expected_outcome, text + ": press Shoot to throw.")
        return plan

    def _on_lock(self):
        # Locked, the arm has 3 joints for a 3D tip position: no self-motion for a secondary task to use.
        self.secondary.disabled = bool(self.lock.value)

    def _on_option(self, _change=None):
        self._on_lock()
        self.verdict()

    def _on_marker(self, _change=None):
        # A slider must never raise into the notebook: every failure becomes the lab's message.
        notice, problem = "", None
        try:
            if self._throw_shown:  # the previous throw flew to the old markers: stop it
                notice = "The markers moved: press Shoot to throw from here."
                self._throw_shown = False
                self.scene.clear_animation()
            self.scene.set_release(self.release)
            self.scene.set_hoop(self._hoop_seen_from_release())
        except Exception as error:  # noqa: BLE001
            problem = error
        self.view.refresh(notice)
        if problem is not None:
            self.outcome.value = _message(f"Cannot draw this scene: {problem}", "#b00")
        else:
            self.verdict()

    def _hoop_seen_from_release(self):
        """The hoop as a shot will build it: its board behind the rim as seen from the release point."""
        from ..hoop import hoops_facing

        return hoops_facing([self.hoop], self.release)[0]

    def _clear_throw(self, notice):
        """Take the previous throw off the screen: no joint plot; the 3D view shows the markers, no throw."""
        self.figure = None
        self.plot.value = b""
        self.plot.layout.display = "none"
        self._throw_shown = False
        try:
            self.scene.clear_animation()
            for draw, marker in ((self.scene.set_release, lambda: self.release),
                                 (self.scene.set_hoop, self._hoop_seen_from_release)):
                try:
                    draw(marker())
                except ValueError:  # e.g. a NaN slider: that marker stays where it was last drawn
                    pass
            self.view.refresh(notice)
        except Exception:  # noqa: BLE001 - the scene cannot be shown: show no picture rather than an old one
            self.view.blank(notice)

    def shoot(self):
        """Plan and simulate the shot the controls describe, then update the text, the plot and the view.

        Returns the ``ShotResult`` (None if the shot could not be simulated; the lab then says why).
        """
        self.outcome.value = _message("Shooting...")
        try:
            from ..planner import margin_sentence, throw_sentence
            from ..shot import simulate_shot

            result = simulate_shot(self.arm(), self.release, self.hoop, **self.options())
        except Exception as error:  # noqa: BLE001 - a bad combination is a message, never a traceback
            self.result = None
            self._clear_throw("No throw shown: the last shot could not be simulated (see the message below).")
            self.outcome.value = _message(f"This shot cannot be simulated: {error}", "#b00")
            self.diagnosis.value = _message("Move the release point or the hoop, or change the options, and try again.")
            return None
        self.result = result
        self.outcome.value = _outcome_line(result.outcome)
        lines = [result.diagnosis, margin_sentence(result.plan), throw_sentence(result.plan)]
        self.diagnosis.value = "<br>".join(_message(line) for line in lines if line)
        if self.secondary.value and self.lock.value:
            self.diagnosis.value += "<br>" + _message(
                "(The secondary task was not used: the locked arm has no redundant joint to move without moving the tip.)")
        try:
            self.scene.animate(result)  # the 3D view first: it is what the student watches
            self.view.refresh()
            png = self.joint_plot.png(result)
        except Exception as error:  # noqa: BLE001
            self._clear_throw("No throw shown: this shot could not be drawn (see the message below).")
            self.diagnosis.value += "<br>" + _message(f"(could not draw this shot: {error})", "#b00")
            return result
        self.figure, self.plot.value, self._throw_shown = self.joint_plot.figure, png, True
        self.plot.layout.display = None
        return result


class JointSliders(_Panel):
    """A teach pendant: one slider per joint; the arm in the 3D view and the tip coordinates follow while a slider moves.

    ``q`` is the current joint vector; ``tip`` the text showing fk(q) (m) and the manipulability.
    The prismatic slider is disabled for a locked arm.
    """

    def __init__(self, arm=None, *, backend="auto", **unknown):
        import ipywidgets as widgets

        from .scene import Scene

        _no_unknown(unknown, "JointSliders")
        self.arm = Arm() if arm is None else as_arm(arm)
        self.scene = Scene(self.arm, backend=backend)
        self.view = _SceneView(self.scene)
        self.sliders = []
        for j, (name, unit) in enumerate(zip(JOINT_NAMES, JOINT_UNITS)):
            step = 0.01 if unit == "m" else np.pi / 180
            slider = _slider(f"{name} [{unit}]", float(self.arm.q_min[j]), float(self.arm.q_max[j]),
                             float(self.arm.home[j]), step)
            slider.disabled = bool(self.arm.q_min[j] == self.arm.q_max[j])
            slider.observe(self._on_change, names="value")
            self.sliders.append(slider)
        self.tip = widgets.HTML()
        self.widget = widgets.HBox([widgets.VBox([*self.sliders, self.tip], layout=widgets.Layout(min_width="320px")),
                                    self.view.widget])
        self._on_change()

    @property
    def q(self) -> np.ndarray:
        return np.array([s.value for s in self.sliders], dtype=np.float64)

    def _on_change(self, _change=None):
        try:
            q = self.q
            p = self.arm.fk(q)
            w = float(self.arm.manipulability(q))
            self.scene.set_configuration(q)
            self.view.refresh()
            self.tip.value = (f"tip p = ({p[0]:+.3f}, {p[1]:+.3f}, {p[2]:+.3f}) m, |p| = {np.linalg.norm(p):.3f} m"
                              f"<br>manipulability = {w:.3f}")
        except Exception as error:  # noqa: BLE001
            self.tip.value = _message(f"Cannot show this configuration: {error}", "#b00")
