"""The court: gravity, the floor, regulation ball and rim sizes, and the default scene.

World frame (shared by every module): origin at the arm's shoulder, where the
pan axis (world z, vertical, up) meets the tilt axis; metres and seconds.

The shoulder stands 1.5 m above the floor, about a person's shoulder height, so
the regulation rim height of 3.05 m above the floor is z = 1.55 m here.
"""

from __future__ import annotations

import numpy as np

#: Gravitational acceleration, m/s^2 (the report used 9.81 in code).
G = 9.81
#: Gravity as a vector in the world frame, m/s^2.
GRAVITY = np.array([0.0, 0.0, -G])

#: Height of the floor plane in the world frame, m (1.5 m below the shoulder).
FLOOR_Z = -1.5
#: Radius of a size-7 basketball, m (circumference 0.749 m).
BALL_RADIUS = 0.12
#: Inner radius of a regulation rim (18 in diameter), m.
RIM_RADIUS = 0.2286
#: Regulation rim height above the floor, m.
RIM_HEIGHT_ABOVE_FLOOR = 3.05

#: Where the pile of balls lies: on the floor, in front of the arm and to its left.
#: Reachable by the locked arm too (1.78 m from the shoulder).
DEFAULT_PILE = np.array([1.0, 0.5, FLOOR_Z + BALL_RADIUS])
#: Default release point, m: above and in front of the shoulder, inside both workspaces.
DEFAULT_RELEASE = np.array([0.8, 0.0, 1.2])
#: Default hoop centre, m: regulation height, 3.7 m in front of the release point.
DEFAULT_HOOP = np.array([4.5, 0.0, FLOOR_Z + RIM_HEIGHT_ABOVE_FLOOR])

#: Default simulation rate, Hz (the report's 100 frames per second).
DEFAULT_RATE = 100.0
#: Default durations of the three phases, s: home -> pile, pile -> release, release -> home.
DEFAULT_DURATIONS = (3.0, 3.0, 3.0)
