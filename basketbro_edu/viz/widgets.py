"""The shot lab and the teach pendant: ipywidgets around the planner, the simulator, the plots and the scene.

``ShotLab()`` is the report's RViz session in a notebook: sliders place the release point and the hoop
(the report's draggable markers), the Shoot button is its Enter key, and the lab shows the outcome, the
diagnosis in words, the joint plot and the throw in 3D. ``JointSliders(arm)`` is a teach pendant: one
slider per joint, the arm and its tip coordinates follow.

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
import io
from pathlib import Path

import numpy as np

from .. import court
from ..arm import JOINT_NAMES, JOINT_UNITS, Arm
from ..strategies import STRATEGIES


#: Slider ranges (m): wide enough to leave the locked arm's 2 m and the free arm's 5 m workspace.
RELEASE_RANGES = ((-3.0, 5.0), (-3.0, 3.0), (-1.4, 4.5))
HOOP_RANGES = ((0.5, 10.0), (-5.0, 5.0), (-1.0, 4.5))


def _png(figure) -> bytes:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=80)
    return buffer.getvalue()


def _message(text: str, color: str = "#333") -> str:
    return f'<span style="color: {color}">{html.escape(text)}</span>'


class _SceneView:
    """The 3D view inside a widget: an iframe on the live viewer, or on the static page written to ``page``."""

    def __init__(self, scene, page, height=420):
        import ipywidgets as widgets

        self.scene = scene
        self.page = Path(page)
        self.height = height
        self.version = 0
        self.html = widgets.HTML(layout=widgets.Layout(width="100%"))
        if scene.backend == "live":
            self.html.value = self._iframe(scene.vis.url())

    def _iframe(self, src):
        return (f'<iframe src="{html.escape(src)}" style="width: 100%; height: {self.height}px; '
                f'border: none"></iframe>')

    def _notice(self, notice):
        return f'<div style="color: #a15c00; font-weight: bold">{html.escape(notice)}</div>' if notice else ""

    def refresh(self, notice=""):
        """Show the scene's current state (the live viewer updates by itself), under ``notice`` if given."""
        if self.scene.backend == "live":
            value = self._notice(notice) + self._iframe(self.scene.vis.url())
            if self.html.value != value:  # an unchanged value keeps the live iframe as it is
                self.html.value = value
            return
        self.scene.save(self.page)
        self.version += 1  # a new query string makes the browser reload the rewritten page
        self.html.value = self._notice(notice) + self._iframe(f"{self.page.as_posix()}?v={self.version}")

    def blank(self, notice):
        """Show ``notice`` alone: the scene could not be shown, so no stale picture stays on screen."""
        self.html.value = self._notice(notice)


def _slider(description, low, high, value, step):
    import ipywidgets as widgets

    return widgets.FloatSlider(value=float(value), min=low, max=high, step=step, description=description,
                               continuous_update=False, readout_format=".2f",
                               style={"description_width": "initial"})


class _Panel:
    """What the lab and the pendant share: shown by Jupyter as their ``widget``, closed with their scene."""

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)

    def display(self):
        from IPython.display import display

        display(self.widget)

    def close(self):
        """Close the widgets and stop the scene's live server, if any."""
        self.widget.close()
        self.scene.close()


class ShotLab(_Panel):
    """Sliders for the release point and the hoop, options, a Shoot button, the outcome, the plot and the 3D view.

    Parameters
    ----------
    arm:
        The base arm (default ``Arm()``); the lock toggle and the velocity-limit scale derive the arm
        actually used for each shot from it.
    backend:
        The scene backend, ``"auto"``, ``"live"`` or ``"static"`` (see ``basketbro_edu.viz.scene``).
    page:
        Where the static backend writes the page the 3D view shows; default
        ``scene.output_page("shot_lab")`` (``_output/`` next to the notebook).
    """

    def __init__(self, arm=None, *, backend="auto", page=None):
        import ipywidgets as widgets

        from .scene import Scene, output_page

        self.base_arm = Arm() if arm is None else arm
        self.result = None
        self.figure = None
        self.scene = Scene(self.base_arm, backend=backend)
        self.view = _SceneView(self.scene, output_page("shot_lab") if page is None else page)
        axes = "xyz"
        self.release_sliders = [
            _slider(f"release {axes[i]} [m]", *RELEASE_RANGES[i], court.DEFAULT_RELEASE[i], 0.05) for i in range(3)
        ]
        self.hoop_sliders = [_slider(f"hoop {axes[i]} [m]", *HOOP_RANGES[i], court.DEFAULT_HOOP[i], 0.05) for i in range(3)]
        self.lock = widgets.Checkbox(value=self.base_arm.lock_prismatic, description="lock the prismatic joint (d = 0)")
        self.strategy = widgets.Dropdown(options=list(STRATEGIES), value=next(iter(STRATEGIES)), description="strategy")
        self.speed_scale = _slider("velocity-limit scale", 0.2, 3.0, 1.0, 0.05)
        self.secondary = widgets.Checkbox(value=False, description="secondary task: pull toward home")
        self._throw_shown = False
        self.shoot_button = widgets.Button(description="Shoot", button_style="warning", icon="basketball-ball")
        self.outcome = widgets.HTML(_message("Place the release point and the hoop, then press Shoot."))
        self.diagnosis = widgets.HTML("")
        self.plot = widgets.Image(format="png", layout=widgets.Layout(width="100%"))
        for slider in self.release_sliders + self.hoop_sliders:
            slider.observe(self._on_marker, names="value")
        self.lock.observe(self._on_lock, names="value")
        self._on_lock()
        self.shoot_button.on_click(lambda _button: self.shoot())
        controls = widgets.VBox(
            [widgets.HTML("<b>release point</b>"), *self.release_sliders, widgets.HTML("<b>hoop</b>"),
             *self.hoop_sliders, self.lock, self.strategy, self.speed_scale, self.secondary, self.shoot_button]
        )
        top = widgets.HBox([controls, widgets.VBox([self.view.html], layout=widgets.Layout(flex="1"))])
        self.widget = widgets.VBox([top, self.outcome, self.diagnosis, self.plot])
        self.view.refresh()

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
        """The keyword options handed to ``simulate_shot``."""
        options = {"strategy": self.strategy.value}
        if self.secondary.value and not self.lock.value:  # the locked arm has no null space to use
            options["secondary"] = "home"
        return options

    # -- reacting --------------------------------------------------------------------------------

    def _on_lock(self, _change=None):
        # Locked, the arm has 3 joints for a 3D tip position: no self-motion for a secondary task to use.
        self.secondary.disabled = bool(self.lock.value)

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
        try:
            self.view.refresh(notice)  # also after a failure: the view must not keep showing a stopped throw
        except Exception as error:  # noqa: BLE001
            problem = problem or error
            self.view.blank(notice or "The 3D view cannot be shown.")
        if problem is not None:
            self.outcome.value = _message(f"Cannot draw this scene: {problem}", "#b00")

    def _hoop_seen_from_release(self):
        """The hoop as a shot will build it: its board behind the rim as seen from the release point."""
        from ..hoop import hoops_facing

        return hoops_facing([self.hoop], self.release)[0]

    def _clear_throw(self, notice):
        """Take the previous throw off the screen: no joint plot; the 3D view shows the markers, no throw."""
        self.figure = None
        self.plot.value = b""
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
        from .plots import plot_joints

        self.outcome.value = _message("Shooting...")
        try:
            from ..shot import simulate_shot

            result = simulate_shot(self.arm(), self.release, self.hoop, **self.options())
        except Exception as error:  # noqa: BLE001 - a bad combination is a message, never a traceback
            self.result = None
            self._clear_throw("No throw shown: the last shot could not be simulated (see the message below).")
            self.outcome.value = _message(f"This shot cannot be simulated: {error}", "#b00")
            self.diagnosis.value = _message("Move the release point or the hoop, or change the options, and try again.")
            return None
        self.result = result
        color = {"made": "#1a7f1a", "missed": "#b00", "unreachable": "#a15c00"}.get(result.outcome, "#333")
        self.outcome.value = f'<b style="color: {color}">{html.escape(result.outcome.upper())}</b>'
        self.diagnosis.value = _message(result.diagnosis)
        if self.secondary.value and self.lock.value:
            self.diagnosis.value += "<br>" + _message(
                "(The secondary task was not used: the locked arm has no redundant joint to move without moving the tip.)")
        try:
            figure = plot_joints(result)
            png = _png(figure)
            self.scene.animate(result)
            self.view.refresh()
        except Exception as error:  # noqa: BLE001
            self._clear_throw("No throw shown: this shot could not be drawn (see the message below).")
            self.diagnosis.value += "<br>" + _message(f"(could not draw this shot: {error})", "#b00")
            return result
        self.figure, self.plot.value, self._throw_shown = figure, png, True
        return result



class JointSliders(_Panel):
    """A teach pendant: one slider per joint; the arm in the 3D view and the tip coordinates follow.

    ``q`` is the current joint vector; ``tip`` the text showing fk(q) (m) and the manipulability.
    The prismatic slider is disabled for a locked arm.
    """

    def __init__(self, arm=None, *, backend="auto", page=None):
        import ipywidgets as widgets

        from .scene import Scene, output_page

        self.arm = Arm() if arm is None else arm
        self.scene = Scene(self.arm, backend=backend)
        self.view = _SceneView(self.scene, output_page("joint_sliders") if page is None else page)
        self.sliders = []
        for j, (name, unit) in enumerate(zip(JOINT_NAMES, JOINT_UNITS)):
            step = 0.01 if unit == "m" else np.pi / 180
            slider = _slider(f"{name} [{unit}]", float(self.arm.q_min[j]), float(self.arm.q_max[j]),
                             float(self.arm.home[j]), step)
            slider.disabled = bool(self.arm.q_min[j] == self.arm.q_max[j])
            slider.observe(self._on_change, names="value")
            self.sliders.append(slider)
        self.tip = widgets.HTML()
        self.widget = widgets.HBox([widgets.VBox([*self.sliders, self.tip]),
                                    widgets.VBox([self.view.html], layout=widgets.Layout(flex="1"))])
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

