"""The hoop: the rim (a torus), the backboard (a rectangle), the floor and the make rules.

Geometry, in the world frame (m):

- The rim is a steel rod bent into a horizontal circle. Its inner edge has radius ``rim_radius`` (0.2286 m,
  an 18 in opening) around ``center``; the rod has radius ``tube_radius`` (default 0.01 m: FIBA asks for a
  16 to 20 mm rod). The rod's own centre line is the circle of radius ``ring_radius = rim_radius +
  tube_radius``; the ball (radius ``BALL_RADIUS``) touches the rim when its centre is ``tube_radius +
  BALL_RADIUS`` from that circle.
- The backboard is a vertical rectangle, 1.83 m wide and 1.07 m high (6 ft x 3.5 ft), its bottom edge 0.15 m
  below the rim, its face 0.151 m behind the rim's inner edge (FIBA: 151 mm), i.e. ``rim_radius + 0.151``
  from the centre. ``facing`` is the board's unit normal, horizontal, pointing from the board toward the
  shooter. By default the board faces the arm's base: ``facing`` points from the hoop horizontally toward the
  shoulder's vertical axis (the world z axis), or +x when the hoop is right above or below the shoulder. The
  shot functions (``plan_shot``, ``simulate_shot``, ``make_map``) place a hoop given by its centre facing the
  release point instead (``facing_toward``), so the board always stands behind the rim, away from the shooter.
  It is modelled as an infinitely thin plate (both faces and its edges collide); the pole is not modelled.
- The floor is the plane ``z = floor_z`` (``court.FLOOR_Z``): touching it ends a flight as a miss.

Restitution (the fraction of the normal velocity kept in a bounce; tangential velocity is kept, so no bounce
ever adds energy) are chosen teaching values, not measurements. On a rigid floor a regulation ball keeps about
0.8 to 0.88 (the bounce test: dropped from 1.8 m it must rise 1.2 to 1.4 m, and e = sqrt(h / H)). A
backboard gives a little, so 0.7; the rim, a thin rod on a breakaway spring, gives more, so 0.6.

Make rules (``rule``):

- ``"regulation"`` (default): the ball's centre crosses the rim plane going down at a horizontal distance less
  than ``rim_radius`` from the centre, directly or after touching the rim or the board, and it did not come up
  through the ring from below earlier. Because contacts are resolved, a centre in the rim plane is either
  within ``ring_radius - tube_radius - BALL_RADIUS`` (0.109 m) of the axis, the ball inside the ring, or more
  than ``ring_radius + tube_radius + BALL_RADIUS`` (0.369 m) away: nothing in between, so a ball skimming over
  the rim cannot count. Below the plane inside the ring, every rim contact normal points down and in, and
  gravity points down: nothing can bring the ball back up, so the make is final at that instant.
- ``"report"``: the report's ghost hoop: no rim, no backboard (the ball passes through them), a make when the
  centre crosses the rim plane going down within 0.1 m of the centre.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

import numpy as np

from ._checks import (MAX_COORDINATE, as_choice, as_count, as_points, as_position, as_positions, as_real_array,
                      as_scalar, as_vector)
from .court import BALL_RADIUS, FLOOR_Z, RIM_RADIUS

#: Radius of the rim's rod, m (FIBA: a rod of 16 to 20 mm diameter; we take the thickest).
RIM_TUBE_RADIUS = 0.01
#: Gap between the rim's inner edge and the backboard's face, m (FIBA: 151 mm; NBA: 6 in).
BACKBOARD_GAP = 0.151
#: Backboard width and height, m (6 ft x 3.5 ft).
BACKBOARD_WIDTH = 1.83
BACKBOARD_HEIGHT = 1.07
#: Height of the rim above the backboard's bottom edge, m (rim at 3.05 m, board bottom at 2.90 m).
RIM_ABOVE_BOARD_BOTTOM = 0.15
#: Restitution coefficients (normal velocity kept in a bounce): see the module docstring.
RIM_RESTITUTION = 0.6
BACKBOARD_RESTITUTION = 0.7
#: The make rules, default first.
RULES = ("regulation", "report")
#: The report's make radius, m: the centre within 0.1 m of the hoop centre in its plane.
REPORT_MAKE_RADIUS = 0.1
#: Largest size (m) of a hoop part a Hoop accepts: rim and rod radii, board size, gap and placement.
MAX_HOOP_SIZE = 100.0
#: Most points ``Hoop.rim_points`` draws.
MAX_RIM_POINTS = 100_000


def default_facing(centers) -> np.ndarray:
    """The default backboard normal for hoop centres ``(N, 3)``: horizontal, toward the world z axis.

    A hoop right above or below the shoulder (no horizontal offset) faces +x.

    >>> default_facing([[4.5, 0.0, 1.55], [0.0, 0.0, 3.0], [0.0, -2.0, 1.0]]).tolist()
    [[-1.0, -0.0, 0.0], [1.0, 0.0, 0.0], [-0.0, 1.0, 0.0]]
    """
    c = np.asarray(centers, dtype=np.float64).reshape(-1, 3)
    rho = np.hypot(c[:, 0], c[:, 1])
    on_axis = rho == 0.0
    safe = np.where(on_axis, 1.0, rho)
    facing = np.stack([-c[:, 0] / safe, -c[:, 1] / safe, np.zeros(len(c))], axis=1)
    facing[on_axis] = (1.0, 0.0, 0.0)
    return facing


def facing_toward(centers, point) -> np.ndarray:
    """Backboard normals for hoop centres ``(N, 3)`` facing ``point`` (3,) m, the shooter's release point.

    The horizontal unit vector from each centre toward ``point``, so the board stands behind the rim as seen
    from there; where ``point`` is straight above or below a centre, ``default_facing``.

    >>> facing_toward([[4.5, 0.0, 1.55], [0.4, 0.0, 1.2], [0.8, 0.0, 3.0]], [0.8, 0.0, 1.2]).tolist()
    [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [-1.0, -0.0, 0.0]]
    """
    c = np.asarray(centers, dtype=np.float64).reshape(-1, 3)
    toward = np.asarray(point, dtype=np.float64)[:2] - c[:, :2]
    rho = np.hypot(toward[:, 0], toward[:, 1])
    above = rho < 1e-12
    facing = np.concatenate([toward / np.where(above, 1.0, rho)[:, None], np.zeros((len(c), 1))], axis=1)
    facing[above] = default_facing(c[above])
    return facing


def backboard_center(centers, facing, rim_radius=RIM_RADIUS, gap=BACKBOARD_GAP, height=BACKBOARD_HEIGHT,
                     rim_above_bottom=RIM_ABOVE_BOARD_BOTTOM) -> np.ndarray:
    """Centre of the backboard's face (m) for hoop centres and facings ``(N, 3)``.

    ``rim_radius + gap`` behind the hoop centre (against ``facing``) and ``height / 2 - rim_above_bottom``
    above the rim plane.

    >>> backboard_center([[4.5, 0.0, 1.55]], [[-1.0, 0.0, 0.0]]).round(4).tolist()
    [[4.8796, 0.0, 1.935]]
    """
    c = np.asarray(centers, dtype=np.float64).reshape(-1, 3)
    n = np.asarray(facing, dtype=np.float64).reshape(-1, 3)
    back = np.asarray(rim_radius + gap, dtype=np.float64).reshape(-1, 1)
    up = np.asarray(np.asarray(height) / 2 - np.asarray(rim_above_bottom), dtype=np.float64).reshape(-1)
    out = c - back * n
    out[:, 2] += up
    return out


def _broadcast(name_shapes):
    """The common shape of ``(name, shape)`` pairs, or a ValueError naming them all."""
    try:
        return np.broadcast_shapes(*(shape for _, shape in name_shapes))
    except ValueError:
        listed = ", ".join(f"{name} {shape}" for name, shape in name_shapes)
        raise ValueError(f"the arguments must broadcast together, got {listed}") from None


def _sizes(value, name, what):
    """Positive sizes in metres, a number or an array, at most MAX_HOOP_SIZE."""
    sizes = as_real_array(value, name, what)
    if np.any(sizes < 0) or np.any(sizes > MAX_HOOP_SIZE):
        raise ValueError(f"{name} must hold {what} in [0, {MAX_HOOP_SIZE:g}], got {value!r}")
    return sizes


def rim_distance(points, center, ring_radius):
    """Distance (m) from ``points`` (..., 3) to the horizontal circle of ``ring_radius`` about ``center``.

    Returns ``(distance (...,), unit normal (..., 3))``, the normal pointing from the circle's nearest point
    to the point (on the rim's axis every circle point is nearest; the one toward +x is taken). ``center``
    ((..., 3) m) and ``ring_radius`` (m, in [0, 100]) broadcast against ``points``.

    >>> d, n = rim_distance([[0.5, 0.0, 0.1]], [0.0, 0.0, 0.0], 0.2)
    >>> d.round(6).tolist(), n.round(6).tolist()
    ([0.316228], [[0.948683, 0.0, 0.316228]])
    >>> rim_distance([0.5, 0.0, 0.1], [0.0, 0.0, 0.0], -0.2)
    Traceback (most recent call last):
    ...
    ValueError: ring_radius must hold radii in metres in [0, 100], got -0.2
    """
    points, center = as_points(points, "points"), as_points(center, "center")
    radius = _sizes(ring_radius, "ring_radius", "radii in metres")
    _broadcast([("points", points.shape), ("center", center.shape), ("ring_radius", radius.shape + (1,))])
    return _rim_distance(points, center, radius)


def _rim_distance(points, center, ring_radius):
    """``rim_distance`` on checked arrays (the flight's contact search calls it thousands of times)."""
    rel = np.subtract(points, center, dtype=np.float64)
    rho = np.hypot(rel[..., 0], rel[..., 1])
    on_axis = rho < 1e-12  # there take the circle point toward +x
    # the nearest circle point lies in the point's own horizontal direction u = (x, y) / rho
    u = np.where(on_axis[..., None], (1.0, 0.0), rel[..., :2] / np.where(on_axis, 1.0, rho)[..., None])
    offset = rel.copy()
    offset[..., :2] -= np.asarray(ring_radius)[..., None] * u
    distance = np.sqrt(np.einsum("...i,...i->...", offset, offset))
    return distance, offset / np.where(distance == 0.0, 1.0, distance)[..., None]


def board_distance(points, center, normal, width, height):
    """Distance (m) from ``points`` (..., 3) to a vertical rectangle (a thin plate, faces and edges).

    ``center`` is the rectangle's centre, ``normal`` its horizontal unit normal, ``width`` along the
    horizontal in-plane axis ``u = z x normal``, ``height`` along z. Returns ``(distance, unit normal)``,
    the normal pointing from the plate's nearest point to the point.

    >>> d, n = board_distance([[0.3, 0.0, 0.0], [0.0, 2.0, 0.0]], [0, 0, 0], [1, 0, 0], 2.0, 1.0)
    >>> d.tolist(), n.tolist()
    ([0.3, 1.0], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    >>> board_distance([0.3, 0.0, 0.0], [0, 0, 0], [1, 0, 1], 2.0, 1.0)
    Traceback (most recent call last):
    ...
    ValueError: normal must be a horizontal unit vector (..., 3), got [1, 0, 1]
    """
    points, center = as_points(points, "points"), as_points(center, "center")
    n = as_real_array(normal, "normal", "unit vectors")
    if n.ndim == 0 or n.shape[-1] != 3 or np.any(np.abs(n[..., 2]) > 1e-9) or np.any(
            np.abs(np.hypot(n[..., 0], n[..., 1]) - 1.0) > 1e-9):
        raise ValueError(f"normal must be a horizontal unit vector (..., 3), got {normal!r}")
    width, height = _sizes(width, "width", "sizes in metres"), _sizes(height, "height", "sizes in metres")
    _broadcast([("points", points.shape), ("center", center.shape), ("normal", n.shape),
                ("width", width.shape + (1,)), ("height", height.shape + (1,))])
    return _board_distance(points, center, n, width, height)


def across_board(normal):
    """The direction across the plate, u = z x normal (..., 3): horizontal, in the plate, for a horizontal normal."""
    return np.asarray(normal, dtype=np.float64)[..., [1, 0, 2]] * (-1.0, 1.0, 0.0)


def _board_distance(points, center, normal, width, height):
    """``board_distance`` on checked arrays."""
    rel = np.subtract(points, center, dtype=np.float64)
    normal = np.asarray(normal, dtype=np.float64)
    u = across_board(normal)
    across = (rel * u).sum(axis=-1)
    half_w, half_h = np.asarray(width) / 2, np.asarray(height) / 2
    du = across - np.minimum(np.maximum(across, -half_w), half_w)   # beyond the plate's side edges
    dz = rel[..., 2] - np.minimum(np.maximum(rel[..., 2], -half_h), half_h)
    dn = (rel * normal).sum(axis=-1)
    offset = dn[..., None] * normal + du[..., None] * u
    offset[..., 2] += dz
    distance = np.sqrt((offset * offset).sum(axis=-1))
    return distance, offset / np.where(distance == 0.0, 1.0, distance)[..., None]


def _positive(value, name, what):
    return as_scalar(value, name, what, positive=True, high=MAX_HOOP_SIZE)


@dataclass(frozen=True)
class Hoop:
    """A rim, its backboard and the floor (see the module docstring for the geometry and the defaults).

    Parameters
    ----------
    center: the centre of the rim circle, (3,) m, anywhere within 1e6 m of the origin on every axis; the rim
        plane is horizontal.
    rim_radius: inner radius of the rim, m (above the ball's radius). tube_radius: radius of the rim's rod, m.
        Every size and distance of the hoop is at most ``MAX_HOOP_SIZE`` (100 m).
    facing: horizontal direction from the board toward the shooter, (3,) (its z part is dropped, it is
        normalised); default: toward the shoulder's vertical axis (+x for a hoop on that axis).
    backboard_gap, backboard_width, backboard_height, rim_above_board_bottom: board placement and size, m.
    floor_z: floor height, m. rim_restitution, backboard_restitution: in [0, 1].
    rule: "regulation" or "report".

    >>> hoop = Hoop([4.5, 0.0, 1.55])
    >>> hoop.backboard_normal.tolist(), round(hoop.ring_radius, 4)
    ([-1.0, -0.0, 0.0], 0.2386)
    >>> hoop.backboard_corners().round(3).tolist()[0]                      # bottom left, seen from the shooter
    [4.88, 0.915, 1.4]
    >>> Hoop([4.5, 0.0, 1.55], rule="nba")
    Traceback (most recent call last):
    ...
    ValueError: rule must be one of 'regulation', 'report', got 'nba'
    """

    center: np.ndarray
    rim_radius: float = RIM_RADIUS
    tube_radius: float = RIM_TUBE_RADIUS
    facing: np.ndarray = None
    backboard_gap: float = BACKBOARD_GAP
    backboard_width: float = BACKBOARD_WIDTH
    backboard_height: float = BACKBOARD_HEIGHT
    rim_above_board_bottom: float = RIM_ABOVE_BOARD_BOTTOM
    floor_z: float = FLOOR_Z
    rim_restitution: float = RIM_RESTITUTION
    backboard_restitution: float = BACKBOARD_RESTITUTION
    rule: str = "regulation"
    backboard_center: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "center", as_position(self.center, "center"))
        set_(self, "rim_radius", _positive(self.rim_radius, "rim_radius", "rim radius in metres"))
        set_(self, "tube_radius", _positive(self.tube_radius, "tube_radius", "rim rod radius in metres"))
        if self.rim_radius <= BALL_RADIUS:
            raise ValueError(f"rim_radius must be a rim radius in metres above the ball radius {BALL_RADIUS} m (and "
                             f"at most {MAX_HOOP_SIZE:g} m), got {self.rim_radius}")
        if self.facing is None:
            facing = default_facing(self.center)[0]
        else:
            facing = as_vector(self.facing, "facing", what="horizontal direction").copy()
            facing[2] = 0.0
            length = np.linalg.norm(facing)
            if length == 0.0:
                raise ValueError(f"facing must have a horizontal component, got {self.facing!r}")
            facing = facing / length
        set_(self, "facing", facing)
        for name in ("backboard_width", "backboard_height"):
            set_(self, name, _positive(getattr(self, name), name, "size in metres"))
        for name in ("backboard_gap", "rim_above_board_bottom"):
            set_(self, name, as_scalar(getattr(self, name), name, "distance in metres", low=0.0, high=MAX_HOOP_SIZE))
        set_(self, "floor_z", as_scalar(self.floor_z, "floor_z", "floor height in metres", low=-MAX_COORDINATE,
                                        high=MAX_COORDINATE))
        for name in ("rim_restitution", "backboard_restitution"):
            value = as_scalar(getattr(self, name), name, "restitution coefficient in [0, 1]", nonnegative=True)
            if value > 1.0:
                raise ValueError(f"{name} must be a restitution coefficient in [0, 1], got {value}")
            set_(self, name, value)
        set_(self, "rule", as_choice(self.rule, "rule", RULES))
        board = backboard_center(self.center, self.facing, self.rim_radius, self.backboard_gap,
                                 self.backboard_height, self.rim_above_board_bottom)[0]
        set_(self, "backboard_center", board)

    @property
    def ring_radius(self) -> float:
        """Radius of the rim rod's centre line, m: ``rim_radius + tube_radius``."""
        return self.rim_radius + self.tube_radius

    @property
    def backboard_normal(self) -> np.ndarray:
        """The board's unit normal, pointing toward the shooter (same as ``facing``)."""
        return self.facing

    @property
    def contact_distance(self) -> float:
        """Distance from the rod's centre line at which the ball touches the rim, m."""
        return self.tube_radius + BALL_RADIUS

    @property
    def clean_entry_angle(self) -> float:
        """Steepness (rad) a straight path through the centre needs to clear this rim's rod.

        ``asin((BALL_RADIUS + tube_radius) / ring_radius)``: the thin-rim bound ``CLEAN_ENTRY_ANGLE`` with the
        rod's thickness included.
        """
        return float(np.arcsin(self.contact_distance / self.ring_radius))

    def make_radius(self, rule=None) -> float:
        """Largest horizontal distance (m) of the centre from the hoop axis that counts as a make."""
        rule = self.rule if rule is None else as_choice(rule, "rule", RULES)
        return self.rim_radius if rule == "regulation" else REPORT_MAKE_RADIUS

    def rim_points(self, n: int = 64, radius=None) -> np.ndarray:
        """``(n + 1, 3)`` points around the rim (closed: last = first), ``n`` in [1, 100000].

        ``radius`` (m, in [0, 100]) defaults to ``ring_radius``.
        """
        n = as_count(n, "n", "points around the rim", 1, MAX_RIM_POINTS)
        angle = np.linspace(0.0, 2 * np.pi, n + 1)
        if radius is None:
            radius = self.ring_radius
        else:
            radius = as_scalar(radius, "radius", "radius in metres", low=0.0, high=MAX_HOOP_SIZE)
        return self.center + radius * np.stack([np.cos(angle), np.sin(angle), np.zeros_like(angle)], axis=1)

    def backboard_corners(self) -> np.ndarray:
        """The board's four corners ``(4, 3)``, m: bottom left, bottom right, top right, top left (shooter's view)."""
        n = self.facing
        right = np.array([-n[1], n[0], 0.0])  # the shooter's right: (-n) x z, looking along -n
        half_w, half_h = self.backboard_width / 2, self.backboard_height / 2
        up = np.array([0.0, 0.0, 1.0])
        signs = ((-1, -1), (1, -1), (1, 1), (-1, 1))
        return np.array([self.backboard_center + a * half_w * right + b * half_h * up for a, b in signs])

    def rim_distance(self, points):
        """Distance (m) and unit normal from the rim rod's centre line to ``points`` (..., 3) m."""
        return _rim_distance(as_points(points, "points"), self.center, self.ring_radius)

    def board_distance(self, points):
        """Distance (m) and unit normal from the backboard plate to ``points`` (..., 3) m."""
        return _board_distance(as_points(points, "points"), self.backboard_center, self.facing,
                               self.backboard_width, self.backboard_height)


def as_hoop(hoop, name: str = "hoop") -> Hoop:
    """A Hoop as given, or ``Hoop(center)`` for a ``(3,)`` centre."""
    if isinstance(hoop, Hoop):
        return hoop
    return Hoop(as_position(hoop, name, "rim centre in metres (or a Hoop)"))


def through_ring(dx, dy, make_radius):
    """The make rule's crossing test: the ball's centre crosses the rim plane at horizontal offset (dx, dy) m from
    the hoop's axis, closer than ``make_radius`` (``Hoop.make_radius``). Array-wise.

    Going down, not having come up through the ring before, it is a make (module docstring).

    >>> bool(through_ring(0.1, 0.0, 0.2286)), bool(through_ring(0.2, 0.2, 0.2286))
    (True, False)
    """
    return np.hypot(dx, dy) < make_radius


def shot_hoops(hoops, release, name: str = "hoops") -> list:
    """The Hoops a shot from ``release`` (3,) m aims at: a Hoop or a sequence of Hoops as given, centres
    (3,) or (N, 3) m as default Hoops whose boards face the release point (``hoops_facing``).

    The one adapter from "a hoop or its centre" the shot functions use.

    >>> [h.facing.tolist() for h in shot_hoops([[0.4, 0.0, 1.2]], [0.8, 0.0, 1.2])]
    [[1.0, 0.0, 0.0]]
    """
    if isinstance(hoops, Hoop):
        return [hoops]
    if isinstance(hoops, (list, tuple)) and hoops and all(isinstance(h, Hoop) for h in hoops):
        return list(hoops)
    centers, _ = as_positions(hoops, name, what="rim centre in metres (or a Hoop)")
    return hoops_facing(centers, release)


def aim_problems(release, hoops) -> np.ndarray:
    """Why each Hoop cannot be aimed at from ``release`` (3,) m: (N,) sentences, "" for a fine hoop.

    A hoop at the release point has no flight; a rim not more than ``BALL_RADIUS`` above its floor cannot let
    the ball through: the floor stops it first.

    >>> release = np.array([0.8, 0.0, 1.2])
    >>> aim_problems(release, shot_hoops([[4.5, 0.0, 1.55], release, [4.5, 0.0, -1.45]], release)).tolist()
    ['', 'the hoop is at the release point (0.80, 0.00, 1.20): move it away', 'the rim (4.50, 0.00, -1.45) is not above the floor: it must be more than a ball radius above it (z > -1.38 m)']
    """
    problem = np.full(len(hoops), "", dtype=object)
    for i, hoop in enumerate(hoops):
        centre = "(" + ", ".join(f"{v:.2f}" for v in hoop.center) + ")"
        lowest = hoop.floor_z + BALL_RADIUS
        if np.all(hoop.center == release):
            problem[i] = f"the hoop is at the release point {centre}: move it away"
        elif hoop.center[2] <= lowest:
            problem[i] = (f"the rim {centre} is not above the floor: it must be more than a ball radius above it "
                          f"(z > {lowest:.2f} m)")
    return problem


def hoops_facing(centers, point) -> list:
    """Default Hoops at ``centers`` (N, 3) m whose boards face ``point`` (3,) m (``facing_toward``).

    Equal to ``[Hoop(c, facing=f) for c, f in zip(centers, facing_toward(centers, point))]``; one Hoop is
    validated and the rest share its checked fields, so a make map's thousands of hoops cost little.

    >>> [h.facing.tolist() for h in hoops_facing([[4.5, 0.0, 1.55], [0.4, 0.0, 1.2]], [0.8, 0.0, 1.2])]
    [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
    """
    centers, _ = as_positions(centers, "centers", what="hoop centre in metres")
    if len(centers) == 0:
        return []
    facing = facing_toward(centers, as_position(point, "point"))
    boards = backboard_center(centers, facing)
    first = Hoop(centers[0], facing=facing[0])
    hoops = [first]
    for c, f, b in zip(centers[1:], facing[1:], boards[1:]):
        hoop = copy.copy(first)
        object.__setattr__(hoop, "center", c.copy())
        object.__setattr__(hoop, "facing", f.copy())
        object.__setattr__(hoop, "backboard_center", b.copy())
        hoops.append(hoop)
    return hoops


def hoop_arrays(hoops, n: int) -> dict:
    """Per-shot hoop parameters as arrays, for ``n`` shots: a Hoop, a sequence of n Hoops, or centres.

    Centres ``(3,)`` or ``(n, 3)`` get the default Hoop geometry. Keys: the Hoop field names plus
    ``backboard_center``; vectors are ``(n, 3)``, numbers ``(n,)``, ``rule`` an ``(n,)`` str array.
    """
    if isinstance(hoops, Hoop):
        hoops = [hoops]
    if isinstance(hoops, (list, tuple)) and len(hoops) and all(isinstance(h, Hoop) for h in hoops):
        if len(hoops) not in (1, n):
            raise ValueError(f"hoops must be one Hoop or {n} of them, got {len(hoops)}")
        keys = ("center", "facing", "backboard_center", "rim_radius", "tube_radius", "backboard_width",
                "backboard_height", "floor_z", "rim_restitution", "backboard_restitution", "rule")
        arrays = {k: np.array([getattr(h, k) for h in hoops]) for k in keys}
        return {k: np.repeat(v, n, axis=0) if len(v) == 1 else v for k, v in arrays.items()}
    centers, _ = as_positions(hoops, "hoops", what="hoop centre in metres, or Hoop objects")
    if len(centers) not in (1, n):
        raise ValueError(f"hoops must hold one centre or {n} of them, got {len(centers)}")
    centers = np.repeat(centers, n, axis=0) if len(centers) == 1 else centers
    facing = default_facing(centers)
    return {
        "center": centers, "facing": facing, "backboard_center": backboard_center(centers, facing),
        "rim_radius": np.full(n, RIM_RADIUS), "tube_radius": np.full(n, RIM_TUBE_RADIUS),
        "backboard_width": np.full(n, BACKBOARD_WIDTH), "backboard_height": np.full(n, BACKBOARD_HEIGHT),
        "floor_z": np.full(n, FLOOR_Z), "rim_restitution": np.full(n, RIM_RESTITUTION),
        "backboard_restitution": np.full(n, BACKBOARD_RESTITUTION), "rule": np.full(n, "regulation"),
    }
