"""The arm, the ball, the pile and the hoop in meshcat, and the animation of a whole throw.

The scene graph mirrors the joint chain, so one transform per joint moves everything below it::

    basketbro/arm/pan                      Rz(theta_pan)
    basketbro/arm/pan/tilt                 Ry(-theta_tilt)      (tilt raises the arm: elevation)
    basketbro/arm/pan/tilt/stage1..3       Tx(k d / 3)          the telescoping rod, three nested stages
    basketbro/arm/pan/tilt/elbow           Tx(1 + d) Ry(-theta_elbow)
    basketbro/ball                         T(ball position)     read from the ShotResult, never recomputed

The scene draws through a meshcat window chosen by ``Scene(backend=...)``: ``"live"`` (a meshcat server on
127.0.0.1), ``"static"`` (recorded in-process, no server) or ``"auto"``; the windows, the rules of the
choice and the pages written live in ``basketbro_edu.viz.windows``.

Every transform handed to meshcat is a float64 ndarray: its vendored ``transformations.py`` and umsgpack
fail on lists and float32 arrays under numpy 2.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from .. import court
from .._checks import (FPS_RANGE, JOINT_VECTOR, MAX_COORDINATE, MAX_SAMPLES, REPETITIONS_RANGE, as_arm, as_batch,
                       as_count, as_flag, as_position, as_scalar, as_vector)
from ..arm import LOWER_ARM, UPPER_ARM, Arm
from . import as_hoop, as_shot_result
from .windows import BACKENDS, StaticWindow, _meshcat, as_page_path, choose_backend, start_live_window, write_page  # noqa: F401

#: Colours (0xRRGGBB). Chosen distinct so a screenshot can be checked for them.
BALL_ORANGE = 0xEE6A1B
ARM_BLUE = 0x1E5FD0
JOINT_YELLOW = 0xF2C230
ROD_BLACK = 0x222222
BASE_GREY = 0x8A8A8A
RELEASE_GREEN = 0x22CC44
RIM_RED = 0xC81414
FLOOR_GREY = 0xB8B8B8

#: Animation frame rate, frames per second (meshcat's default).
DEFAULT_FPS = 30
#: Heights (px) of the scene's view in a notebook.
HEIGHT_RANGE = (50, 4000)


def _playback(fps, play, repetitions):
    """An animation's frame rate (``FPS_RANGE``), play flag and repetitions (``REPETITIONS_RANGE``), checked."""
    fps = as_scalar(fps, "fps", "frame rate in frames per second", low=FPS_RANGE[0], high=FPS_RANGE[1])
    return fps, as_flag(play, "play"), as_count(repetitions, "repetitions", "repetitions", *REPETITIONS_RANGE)
#: Number of nested stages of the telescoping upper arm (each 1 m long, sliding out by d / STAGES).
STAGES = 3

_ARM_RADIUS = 0.07
#: The world point drawn at the viewer's orbit centre (m), and the camera's position relative to it in
#: the viewer's y-up frame (x right, y up, z toward the viewer): world (x, -z, y).
COURT_MIDDLE = np.array([2.2, 0.0, 0.2])
CAMERA_POSITION = [-0.5, 1.4, 5.2]


# -- transforms (always float64 4x4) ---------------------------------------------------------------


def _identity(shape) -> np.ndarray:
    return np.broadcast_to(np.eye(4), tuple(shape) + (4, 4)).copy()


def translation(p) -> np.ndarray:
    """Homogeneous translation by p (m), a float64 (4, 4) array; p (..., 3) gives (..., 4, 4)."""
    p = np.asarray(p, dtype=np.float64)
    T = _identity(p.shape[:-1])
    T[..., :3, 3] = p
    return T


def rot_z(angle) -> np.ndarray:
    """Homogeneous rotation by ``angle`` rad about z; an array of angles gives a stack of them."""
    c, s = np.cos(angle), np.sin(angle)
    T = _identity(np.shape(angle))
    T[..., 0, 0], T[..., 0, 1], T[..., 1, 0], T[..., 1, 1] = c, -s, s, c
    return T


def rot_y(angle) -> np.ndarray:
    """Homogeneous rotation by ``angle`` rad about y (so ``rot_y(-tilt)`` raises +x by ``tilt``)."""
    c, s = np.cos(angle), np.sin(angle)
    T = _identity(np.shape(angle))
    T[..., 0, 0], T[..., 0, 2], T[..., 2, 0], T[..., 2, 2] = c, s, -s, c
    return T


def joint_transforms(q) -> dict:
    """The transform of every moving node for joint vector q, keyed by path below ``basketbro/arm``.

    q (4,) gives (4, 4) transforms; a path q (K, 4) gives (K, 4, 4) stacks, one per row (an animation).

    >>> T = joint_transforms([0.0, 0.0, 1.5, 0.0])
    >>> T["pan/tilt/elbow"][:3, 3].tolist()
    [2.5, 0.0, 0.0]
    """
    pan, tilt, d, elbow = np.moveaxis(np.asarray(q, dtype=np.float64), -1, 0)
    zero = np.zeros_like(d)
    out = {"pan": rot_z(pan), "pan/tilt": rot_y(-tilt),
           "pan/tilt/elbow": translation(np.stack([UPPER_ARM + d, zero, zero], -1)) @ rot_y(-elbow)}
    for k in range(1, STAGES + 1):
        out[f"pan/tilt/stage{k}"] = translation(np.stack([k * d / STAGES, zero, zero], -1))
    return out


def pose(node, q):
    """Set the joint transforms of joint vector q on ``node`` (the visualizer)."""
    for path, T in joint_transforms(q).items():
        node[f"basketbro/arm/{path}"].set_transform(T)


def quaternions(T) -> np.ndarray:
    """Unit quaternions (x, y, z, w), three.js's order, of the rotations in T (..., 4, 4) (Shepperd's method).

    Each row takes the formula whose square root is largest, so none divides by a small number.

    >>> quaternions(rot_z(np.pi / 2)).round(6).tolist()
    [0.0, 0.0, 0.707107, 0.707107]
    """
    R = np.asarray(T, dtype=np.float64)[..., :3, :3]
    m = {(i, j): R[..., i, j] for i in range(3) for j in range(3)}
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    # 4 w^2, 4 x^2, 4 y^2, 4 z^2 each equal 1 plus one of these.
    candidates = np.stack([trace, 2 * m[0, 0] - trace, 2 * m[1, 1] - trace, 2 * m[2, 2] - trace], -1)
    root = 0.5 * np.sqrt(np.maximum(1.0 + candidates, 0.0))  # |w|, |x|, |y|, |z| of the candidate formulas
    a, b, c = m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]   # 4 w (x, y, z)
    e, f, g = m[0, 1] + m[1, 0], m[0, 2] + m[2, 0], m[1, 2] + m[2, 1]   # 4 (xy, xz, yz)
    with np.errstate(divide="ignore", invalid="ignore"):
        by = [np.stack([a, b, c, 4 * root[..., 0] ** 2], -1) / (4 * root[..., :1]),            # w largest
              np.stack([4 * root[..., 1] ** 2, e, f, a], -1) / (4 * root[..., 1:2]),            # x largest
              np.stack([e, 4 * root[..., 2] ** 2, g, b], -1) / (4 * root[..., 2:3]),            # y largest
              np.stack([f, g, 4 * root[..., 3] ** 2, c], -1) / (4 * root[..., 3:4])]            # z largest
    choice = np.argmax(candidates, axis=-1)[..., None, None]
    return np.take_along_axis(np.stack(by, -2), choice, axis=-2)[..., 0, :]


class Keyframes:
    """A meshcat animation given as whole tracks, for ``Visualizer.set_animation``.

    ``add(path, T)`` gives node ``path`` one transform per frame (T (K, 4, 4)); frame k plays at k / fps s.
    Lowered, each node's clip holds three.js's own keyframe-track form, ``times`` (frames) and ``values``
    as float64 arrays (msgpack typed-array extension 0x18, which the viewer reads as a Float64Array):
    one array per track instead of meshcat's one dictionary per key, so building and packing a
    9 s throw takes milliseconds. ``AnimationClip.parse`` in the viewer reads both forms the same way.
    """

    def __init__(self, fps=DEFAULT_FPS):
        self.fps = float(fps)
        self.nodes = {}

    def add(self, path: str, T):
        T = np.asarray(T, dtype=np.float64)
        self.nodes[path] = (np.ascontiguousarray(T[:, :3, 3]), quaternions(T))

    def lower(self) -> list:
        import umsgpack

        def array(values):
            return umsgpack.Ext(0x18, np.ascontiguousarray(values, dtype="<f8").tobytes())

        out = []
        for path, (position, quaternion) in self.nodes.items():
            times = array(np.arange(len(position), dtype=np.float64))
            tracks = [{"name": ".position", "type": "vector3", "times": times, "values": array(position.ravel())},
                      {"name": ".quaternion", "type": "quaternion", "times": times, "values": array(quaternion.ravel())}]
            out.append({"path": path, "clip": {"fps": self.fps, "name": "default", "tracks": tracks}})
        return out


def keyframe_values(track) -> tuple:
    """(frames (K,), values (K, n)) of one lowered ``Keyframes`` track, e.g. to check what the viewer will play."""
    frames = np.frombuffer(track["times"].data, dtype="<f8")
    return frames, np.frombuffer(track["values"].data, dtype="<f8").reshape(len(frames), -1)


def _along_x(length: float, start: float = 0.0) -> np.ndarray:
    """Place a meshcat cylinder (axis y, centred) along +x from ``start`` to ``start + length``."""
    return translation([start + length / 2, 0.0, 0.0]) @ rot_z(-np.pi / 2)


def _torus(major: float, minor: float, n_major: int = 48, n_minor: int = 12):
    """Vertices and faces of a torus about z (the rim), for ``TriangularMeshGeometry``."""
    u = np.linspace(0.0, 2 * np.pi, n_major, endpoint=False)
    v = np.linspace(0.0, 2 * np.pi, n_minor, endpoint=False)
    U, V = np.meshgrid(u, v, indexing="ij")
    radius = major + minor * np.cos(V)
    vertices = np.stack([radius * np.cos(U), radius * np.sin(U), minor * np.sin(V)], axis=-1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n_major), np.arange(n_minor), indexing="ij")
    a = i * n_minor + j
    b = ((i + 1) % n_major) * n_minor + j
    c = ((i + 1) % n_major) * n_minor + (j + 1) % n_minor
    d = i * n_minor + (j + 1) % n_minor
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return vertices, faces


def _pile_positions(pile, count: int = 6) -> np.ndarray:
    """Balls lying around the pick-up point (the picked ball itself is the animated one)."""
    angles = np.linspace(0.0, 2 * np.pi, count, endpoint=False) + np.pi / 6
    ring = 2.05 * court.BALL_RADIUS * np.stack([np.cos(angles), np.sin(angles), np.zeros(count)], axis=-1)
    return np.asarray(pile, dtype=np.float64) + ring


# -- the scene -------------------------------------------------------------------------------------


class Scene:
    """The Basketbro scene in meshcat: floor, base, arm, ball, pile, release marker and hoop.

    Parameters
    ----------
    arm:
        The ``Arm`` drawn (default ``Arm()``); its home pose is shown first.
    backend:
        ``"auto"`` (default), ``"live"`` or ``"static"``; see the module docstring.
    release, hoop, pile:
        Where to draw the release marker (m), the hoop (a (3,) rim centre or a ``Hoop``) and the pile (m);
        defaults from ``basketbro_edu.court``.

    >>> scene = Scene(backend="static")
    >>> scene.set_configuration([0.0, 0.5, 1.0, -0.3])
    >>> [command["path"].rsplit("/", 1)[-1] for command in scene.window.commands[-6:]]
    ['pan', 'tilt', 'elbow', 'stage1', 'stage2', 'stage3']
    >>> len(scene.html()) > 500_000
    True
    """

    def __init__(self, arm=None, *, backend="auto", release=None, hoop=None, pile=None):
        self.arm = Arm() if arm is None else as_arm(arm)
        self._view = None
        self.backend = choose_backend(backend)
        m = _meshcat()
        if self.backend == "live":
            try:
                window = start_live_window()
            except (RuntimeError, OSError) as error:
                if backend == "live":
                    raise
                warnings.warn(f"the live meshcat viewer did not start ({error}); using the static page")
                self.backend, window = "static", StaticWindow()
        else:
            window = StaticWindow()
        self.window = window
        self.vis = m.Visualizer(window=window)
        self._g = m.geometry
        self._build_static()
        self.set_release(court.DEFAULT_RELEASE if release is None else release)
        self.set_hoop(court.DEFAULT_HOOP if hoop is None else hoop)
        self.set_pile(court.DEFAULT_PILE if pile is None else pile)
        self.set_configuration(self.arm.home)
        self.set_ball(self.pile)

    def __repr__(self):
        return f"Scene(backend={self.backend!r})"

    # -- building --------------------------------------------------------------------------------

    def _mesh(self, path, geometry, color, transform=None, opacity=1.0):
        material = self._g.MeshLambertMaterial(color=color, opacity=opacity)
        node = self.vis[path]
        node.set_object(geometry, material)
        if transform is not None:
            node.set_transform(np.asarray(transform, dtype=np.float64))

    def _build_static(self):
        g = self._g
        self.vis["/Axes"].set_property("visible", False)
        # A neutral gym instead of the default blue sky, so the arm's blue stands out.
        self.vis["/Background"].set_property("top_color", [0.94, 0.94, 0.95])
        self.vis["/Background"].set_property("bottom_color", [0.72, 0.72, 0.74])
        # The viewer orbits about the world origin: shift the court so that its middle sits there, and
        # look at it from the shooter's right side, a little above the rim (position in the camera's y-up frame).
        self.vis["basketbro"].set_transform(translation(-COURT_MIDDLE))
        self.vis["/Grid"].set_transform(translation(np.array([0.0, 0.0, court.FLOOR_Z + 0.002]) - COURT_MIDDLE))
        self.vis["/Cameras/default/rotated/<object>"].set_property("position", CAMERA_POSITION)
        self._mesh("basketbro/floor", g.Box([12.0, 8.0, 0.02]), FLOOR_GREY, translation([2.5, 0.0, court.FLOOR_Z - 0.01]))
        base_height = -court.FLOOR_Z
        self._mesh("basketbro/base", g.Cylinder(base_height, 0.12), BASE_GREY,
                   translation([0.0, 0.0, court.FLOOR_Z + base_height / 2]) @ _x_to_z())
        arm = "basketbro/arm/pan"
        self._mesh(f"{arm}/turret", g.Cylinder(0.25, 0.16), BASE_GREY, translation([0.0, 0.0, -0.12]) @ _x_to_z())
        self._mesh(f"{arm}/tilt/shoulder", g.Sphere(0.13), JOINT_YELLOW)
        self._mesh(f"{arm}/tilt/sleeve", g.Cylinder(UPPER_ARM, _ARM_RADIUS), ARM_BLUE, _along_x(UPPER_ARM))
        for k in range(1, STAGES + 1):
            radius = _ARM_RADIUS * (1.0 - 0.18 * k)
            self._mesh(f"{arm}/tilt/stage{k}/rod", g.Cylinder(UPPER_ARM, radius), ROD_BLACK, _along_x(UPPER_ARM))
        self._mesh(f"{arm}/tilt/elbow/joint", g.Sphere(0.1), JOINT_YELLOW)
        self._mesh(f"{arm}/tilt/elbow/forearm", g.Cylinder(LOWER_ARM, 0.055), ARM_BLUE, _along_x(LOWER_ARM))
        self._mesh(f"{arm}/tilt/elbow/magnet", g.Sphere(0.06), ROD_BLACK, translation([LOWER_ARM, 0.0, 0.0]))
        self._mesh("basketbro/ball", g.Sphere(court.BALL_RADIUS), BALL_ORANGE)

    def set_release(self, release):
        """Draw the release marker (green, as in the report) at ``release`` (m)."""
        self.release = as_position(release, "release")
        self._mesh("basketbro/release", self._g.Sphere(0.06), RELEASE_GREEN, translation(self.release), opacity=0.8)

    def set_pile(self, pile):
        """Draw the pile of balls around ``pile`` (m), the pick-up point on the floor."""
        self.pile = as_position(pile, "pile")
        self.vis["basketbro/pile"].delete()
        for k, p in enumerate(_pile_positions(self.pile)):
            self._mesh(f"basketbro/pile/ball{k}", self._g.Sphere(court.BALL_RADIUS), BALL_ORANGE, translation(p))

    def set_hoop(self, hoop):
        """Draw the hoop: the rim torus, a hint of the net and the backboard, to scale."""
        g = self._g
        self.hoop = hoop
        drawing = as_hoop(hoop)
        self.vis["basketbro/hoop"].delete()
        vertices, faces = _torus(drawing.rim_radius + drawing.tube_radius, drawing.tube_radius)
        self._mesh("basketbro/hoop/rim", g.TriangularMeshGeometry(vertices, faces), RIM_RED, translation(drawing.center))
        # The net: lines from the rim down to a narrower ring 0.4 m below.
        angles = np.linspace(0.0, 2 * np.pi, 16, endpoint=False)
        top = np.stack([drawing.rim_radius * np.cos(angles), drawing.rim_radius * np.sin(angles), np.zeros(16)], -1)
        bottom = top * [0.6, 0.6, 0.0] + [0.0, 0.0, -0.4]
        segments = np.stack([top, np.roll(bottom, 1, axis=0), top, np.roll(bottom, -1, axis=0)], 1).reshape(-1, 3)
        net = g.LineSegments(g.PointsGeometry(segments.T.astype(np.float32)), g.LineBasicMaterial(color=0xF4F4F4))
        self.vis["basketbro/hoop/net"].set_object(net)
        self.vis["basketbro/hoop/net"].set_transform(translation(drawing.center))
        normal = drawing.backboard_normal
        heading = np.arctan2(normal[1], normal[0])
        # backboard_center is the face toward the shooter; the 3 cm plate lies behind it.
        board = drawing.backboard_center - 0.015 * normal
        self._mesh("basketbro/hoop/backboard", g.Box([0.03, drawing.backboard_width, drawing.backboard_height]),
                   0xF8F8F8, translation(board) @ rot_z(heading), opacity=0.85)

    # -- moving ----------------------------------------------------------------------------------

    def set_configuration(self, q):
        """Pose the arm at joint vector q (rad, rad, m, rad)."""
        q = as_vector(q, "q", 4, JOINT_VECTOR, bound=MAX_COORDINATE)
        pose(self.vis, q)
        self.q = q

    def set_ball(self, position):
        """Put the ball's centre at ``position`` (m)."""
        self.vis["basketbro/ball"].set_transform(translation(as_position(position, "position")))

    def animate(self, result, *, fps=DEFAULT_FPS, play=True, repetitions=1):
        """Play a ``ShotResult`` at its real time base: frame k shows the state at t[0] + k / fps.

        The ball is drawn where the result says (at the pile, held at the tip, flying, stuck in the
        hoop); the arm follows through to home. The scene's release marker, hoop and pile are set from
        the result's plan first. Anything but a ``ShotResult`` is a ValueError; ``fps`` lies in [1, 240],
        ``play`` is True or False, ``repetitions`` a whole number in [1, 1000].
        """
        result = as_shot_result(result)
        fps, play, repetitions = _playback(fps, play, repetitions)
        plan = getattr(result, "plan", None)
        if plan is not None:
            self.set_release(plan.release)
            if plan.pile is not None:
                self.set_pile(plan.pile)
        if result.hoop is not None:
            self.set_hoop(result.hoop)
        t = np.asarray(result.t, dtype=np.float64)
        frames = np.arange(int(np.floor((t[-1] - t[0]) * fps + 1e-9)) + 1)
        times = t[0] + frames / fps
        # Each frame shows the latest sample at or before its time (at 100 Hz, at most 10 ms old), so a
        # held ball sits exactly on the tip and nothing is interpolated across the release.
        index = np.clip(np.searchsorted(t, times + 1e-9, side="right") - 1, 0, len(t) - 1)
        q = np.asarray(result.q, dtype=np.float64)[index]
        ball = np.asarray(result.ball_position, dtype=np.float64)[index]
        self.set_configuration(q[0])
        self.set_ball(ball[0])
        self._play(q, {"basketbro/ball": translation(ball)}, fps, play, repetitions)
        self.frame_times, self.frame_samples = times, index
        return self

    show_shot = animate

    def clear_animation(self):
        """Drop the throw: no animation plays, the arm stands at home and the ball lies at the pile. Returns the scene.

        An empty animation replaces the previous one, so the live viewer stops it and the static page no
        longer contains it; the shot lab calls this when a shot fails, so that the old throw is not shown
        next to the new shot's message.

        >>> scene = Scene(backend="static").animate_path([[0.0, 0.0, 0.0, 0.0], [0.0, 0.5, 1.0, -0.3]])
        >>> [c["animations"] for c in scene.clear_animation().window.commands if c["type"] == "set_animation"][-1]
        []
        """
        self.vis.set_animation(Keyframes(DEFAULT_FPS), play=False)
        self.set_configuration(self.arm.home)
        self.set_ball(self.pile)
        self.frame_times = self.frame_samples = None
        return self

    def animate_path(self, q, *, fps=2.0, play=True, repetitions=1):
        """Play a joint path, one frame per row of q (K, 4): Newton iterates, a null-space sweep, a branch tour.

        Frame k poses the arm at q[k] (rad, rad, m, rad), ``fps`` frames per second (default 2, slow enough
        to follow IK iterates one by one, in [1, 240]); the ball stays where it is. Returns the scene. The
        path has 1 to 100,000 rows; ``play`` is True or False, ``repetitions`` a whole number in [1, 1000].

        >>> scene = Scene(backend="static").animate_path([[0.0, 0.0, 0.0, 0.0], [0.0, 0.5, 1.0, -0.3]])
        >>> animation = [c for c in scene.window.commands if c["type"] == "set_animation"][-1]
        >>> elbow = next(a["clip"] for a in animation["animations"] if a["path"].endswith("tilt/elbow"))
        >>> frames, positions = keyframe_values(elbow["tracks"][0])
        >>> elbow["fps"], frames.tolist()   # frames 0 and 1 at 2 fps
        (2.0, [0.0, 1.0])
        >>> float(positions[-1, 0])   # the elbow sits at 1 + d = 2 m along the upper arm
        2.0
        """
        Q, _ = as_batch(q, "q", 4, "joint path (K, 4) of (theta_pan rad, theta_tilt rad, d m, theta_elbow rad)",
                        bound=MAX_COORDINATE)
        if not 1 <= len(Q) <= MAX_SAMPLES:
            raise ValueError(f"q must be a joint path (K, 4) with K in [1, {MAX_SAMPLES}] rows, got {len(Q)} rows")
        fps, play, repetitions = _playback(fps, play, repetitions)
        self.set_configuration(Q[0])
        self._play(Q, {}, fps, play, repetitions)
        return self

    def _play(self, q, others, fps, play, repetitions):
        """Send the animation of joint path q (K, 4) and of the ``others`` nodes' transforms (K, 4, 4)."""
        animation = Keyframes(fps)
        for path, T in {**{f"basketbro/arm/{p}": T for p, T in joint_transforms(q).items()}, **others}.items():
            animation.add(self.vis[path].path.lower(), T)
        self.vis.set_animation(animation, play=play, repetitions=repetitions)

    # -- output ----------------------------------------------------------------------------------

    def html(self) -> str:
        """The standalone page of the current scene (either backend)."""
        return self.window.get_scene()

    def save(self, path) -> Path:
        """Write the standalone page to ``path`` (parents created) and return the path.

        ``path`` that is not a str / ``os.PathLike``, or names a folder, is a ValueError; a path the file
        system refuses (no permission, a parent that is a file, a read-only disk) raises the ``OSError``
        of that cause (e.g. ``PermissionError``) with a message naming the path.
        """
        return write_page(as_page_path(path), self.html())

    def show(self, height=420, *, path=None, inline=False):
        """What a notebook cell returns to display the scene.

        Live: an iframe on the viewer's URL (127.0.0.1). Server-less: the scene's ``MeshcatView``, meshcat's
        viewer running inside the cell's output and fed over the widget channel (no URL, no file, no port;
        see ``basketbro_edu.viz.viewer``); every later change to the scene reaches it in place. ``path``
        also writes the standalone page there (to open in a browser tab). ``inline=True`` shows the
        standalone page in a ``srcdoc`` frame instead of the widget (about 1 MB in the saved notebook), for
        renderers without widgets.
        """
        from IPython.display import HTML, IFrame

        height = as_count(height, "height", "pixels", *HEIGHT_RANGE)
        inline = as_flag(inline, "inline")
        # Shown as HTML: an IFrame's text/plain repr carries its memory address ("at 0x..."), which a saved
        # notebook must not.
        if self.backend == "live":
            return HTML(IFrame(self.vis.url(), width="100%", height=height)._repr_html_())
        if path is not None:
            self.save(path)
        if inline:
            srcdoc = self.html().replace("&", "&amp;").replace('"', "&quot;")
            return HTML(f'<div><iframe srcdoc="{srcdoc}" style="width: 100%; height: {int(height)}px; border: none">'
                        "</iframe></div>")
        return self.view(height)

    def view(self, height=420):
        """The scene as a widget ``height`` px high, to lay out with other widgets (one per scene, made on first use).

        Server-less: its ``MeshcatView``. Live: an ``ipywidgets.HTML`` iframe on the viewer's URL.
        ``height`` is a whole number of pixels in [50, 4000].
        """
        height = as_count(height, "height", "pixels", *HEIGHT_RANGE)
        if self._view is None:
            if self.backend == "live":
                import ipywidgets as widgets

                self._view = widgets.HTML(layout=widgets.Layout(width="100%"))
            else:
                from .viewer import MeshcatView

                self._view = MeshcatView(self.window, height=height)
        if self.backend == "live":
            self._view.value = (f'<iframe src="{self.vis.url()}" style="width: 100%; height: {int(height)}px; '
                                'border: none"></iframe>')
        else:
            self._view.height = int(height)
        return self._view

    def _ipython_display_(self):
        from IPython.display import display

        display(self.show())

    def close(self):
        """Stop the live server (if any) and close the in-notebook view. The static backend owns no process."""
        if self._view is not None:
            self._view.close()
        close = getattr(self.window, "close", None)
        if callable(close):
            close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _x_to_z() -> np.ndarray:
    """Turn a meshcat cylinder (axis y) to stand along z."""
    return np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


def save_animation(result, path, *, fps=DEFAULT_FPS, arm=None) -> Path:
    """Write the self-contained animation page of a ``ShotResult`` to ``path``; return the path.

    The page embeds the viewer and the whole animation (no external URL) and plays from ``file://``.
    It is built by the server-less backend: no process, no socket. ``result`` must be a ``ShotResult``
    and ``path`` a file path (else ValueError); a path that cannot be written raises the ``OSError`` of
    the cause (e.g. ``PermissionError``), its message naming the path (see ``Scene.save``). ``arm`` is None or
    an ``Arm``, ``fps`` in [1, 240].
    """
    result = as_shot_result(result)
    as_page_path(path)
    _playback(fps, True, 1)
    scene = Scene(arm, backend="static")
    scene.animate(result, fps=fps)
    return scene.save(path)
