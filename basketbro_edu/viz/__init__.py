"""Seeing the throw: matplotlib plots, the meshcat scene and animation, and the ipywidgets shot lab.

- ``viz.plots``    joint plots, the ball's flight, workspace slices, singularity maps, make maps (matplotlib)
- ``viz.scene``    the arm, ball, pile and hoop in meshcat; ``Scene.animate(result)`` plays a ``ShotResult``
- ``viz.widgets``  ``ShotLab`` (sliders + Shoot button) and ``JointSliders`` (a teach pendant)

Everything here reads results; nothing recomputes physics. Importing ``basketbro_edu.viz`` loads neither
matplotlib nor meshcat: each name loads its module on first use.

The scene has two backends behind one interface: a live meshcat server for class use and a server-less
one that records the scene in-process and writes a standalone HTML page (no subprocess, no socket, no
port). ``save_animation(result, path)`` writes that page for a ``ShotResult``; it plays offline.
"""

from __future__ import annotations

from importlib import import_module
from typing import NamedTuple

import numpy as np

# Public name -> module that defines it, loaded on first access.
_EXPORTS = {
    "Scene": "scene",
    "StaticWindow": "scene",
    "save_animation": "scene",
    "plot_joints": "plots",
    "plot_flight": "plots",
    "plot_workspace": "plots",
    "plot_singularity_map": "plots",
    "plot_make_map": "plots",
    "ShotLab": "widgets",
    "JointSliders": "widgets",
}

__all__ = sorted(_EXPORTS) + ["HoopDrawing", "hoop_drawing"]


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value
        return value
    if name in ("plots", "scene", "widgets"):
        return import_module(f".{name}", __name__)
    raise AttributeError(f"module 'basketbro_edu.viz' has no attribute {name!r}")


def __dir__():
    return __all__


class HoopDrawing(NamedTuple):
    """What the plots and the scene need to draw a hoop to scale (metres; unit vectors)."""

    center: np.ndarray
    rim_radius: float
    tube_radius: float
    board_center: np.ndarray
    board_normal: np.ndarray  # unit, horizontal, pointing from the board toward the rim (the playing side)
    board_width: float
    board_height: float
    floor_z: float


def _attribute(obj, names, default):
    for name in names:
        value = getattr(obj, name, None)
        if value is not None:
            return value
    return default


def hoop_drawing(hoop) -> HoopDrawing:
    """The drawable geometry of a hoop: a ``basketbro_edu.hoop.Hoop`` or a (3,) rim centre in metres.

    For a bare centre the regulation layout is used: a 1.83 m x 1.07 m backboard whose face is 0.152 m
    behind the back of the rim, on the far side of the rim as seen from the shoulder (away from the
    shooter), its lower edge 0.15 m below the rim.

    >>> drawing = hoop_drawing([4.5, 0.0, 1.55])
    >>> drawing.board_center.round(4).tolist(), drawing.board_normal.tolist()
    [[4.8806, 0.0, 1.9335], [-1.0, -0.0, -0.0]]
    """
    from .. import court
    from .._checks import as_vector

    if hasattr(hoop, "center"):
        center = as_vector(hoop.center, "hoop.center")
    else:
        center = as_vector(hoop, "hoop", 3, "rim centre in metres (or a Hoop)")
        hoop = None
    rim_radius = float(_attribute(hoop, ("rim_radius",), court.RIM_RADIUS))
    tube_radius = float(_attribute(hoop, ("tube_radius",), 0.01))
    away = np.array([center[0], center[1], 0.0])
    away = away / np.linalg.norm(away) if np.linalg.norm(away) > 1e-9 else np.array([1.0, 0.0, 0.0])
    width = float(_attribute(hoop, ("backboard_width", "board_width"), 1.83))
    height = float(_attribute(hoop, ("backboard_height", "board_height"), 1.07))
    normal = _attribute(hoop, ("backboard_normal", "board_normal"), None)
    normal = -away if normal is None else np.asarray(normal, dtype=np.float64) / np.linalg.norm(normal)
    board = _attribute(hoop, ("backboard_center", "board_center"), None)
    if board is None:
        board = center - normal * (rim_radius + 0.152) + np.array([0.0, 0.0, height / 2 - 0.15])
    return HoopDrawing(
        center=center,
        rim_radius=rim_radius,
        tube_radius=tube_radius,
        board_center=np.asarray(board, dtype=np.float64),
        board_normal=normal,
        board_width=width,
        board_height=height,
        floor_z=float(_attribute(hoop, ("floor_z",), court.FLOOR_Z)),
    )
