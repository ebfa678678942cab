"""Seeing the throw: matplotlib plots, the meshcat scene and animation, and the ipywidgets shot lab.

- ``viz.plots``    joint plots, the ball's flight, workspace slices, singularity maps, make maps (matplotlib)
- ``viz.scene``    the arm, ball, pile and hoop in meshcat; ``Scene.animate(result)`` plays a ``ShotResult``
- ``viz.windows``  where the scene is drawn: the live meshcat server or the server-less recorder, and the pages
- ``viz.viewer``   ``MeshcatView``: meshcat's viewer inside a notebook cell, fed the recorded scene over the widget channel
- ``viz.widgets``  ``ShotLab`` (sliders + Shoot button) and ``JointSliders`` (a teach pendant)

Everything here reads results; nothing recomputes physics. Importing ``basketbro_edu.viz`` loads neither
matplotlib nor meshcat: each name loads its module on first use.

The scene has two backends behind one interface: a live meshcat server for class use and a server-less
one that records the scene in-process (no subprocess, no socket, no port), shown inside the notebook by
``MeshcatView`` or written as a standalone HTML page: ``save_animation(result, path)`` writes that page
for a ``ShotResult``; it plays offline.
"""

from __future__ import annotations

from importlib import import_module

from .._checks import shown as _shown  # a short description of a bad argument for an error message

# Public name -> module that defines it, loaded on first access.
_EXPORTS = {
    "Scene": "scene",
    "StaticWindow": "windows",
    "save_animation": "scene",
    "plot_joints": "plots",
    "plot_flight": "plots",
    "plot_workspace": "plots",
    "plot_singularity_map": "plots",
    "plot_make_map": "plots",
    "plot_make_window": "plots",
    "ShotLab": "widgets",
    "JointSliders": "widgets",
}

__all__ = sorted(_EXPORTS) + ["as_hoop"]


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value
        return value
    if name in ("plots", "scene", "viewer", "widgets", "windows"):
        return import_module(f".{name}", __name__)
    raise AttributeError(f"module 'basketbro_edu.viz' has no attribute {name!r}")


def __dir__():
    return __all__


def as_hoop(hoop):
    """A ``basketbro_edu.hoop.Hoop`` from a Hoop (returned as is) or a (3,) rim centre in metres.

    Plots and the scene draw the rim, the backboard and the floor from its attributes, so a bare centre
    gets the documented regulation layout of ``Hoop``.

    >>> as_hoop([4.5, 0.0, 1.55]).backboard_center.round(4).tolist()
    [4.8796, 0.0, 1.935]
    """
    from .._checks import as_position
    from ..hoop import Hoop

    if isinstance(hoop, Hoop):
        return hoop
    return Hoop(as_position(hoop, "hoop", "rim centre in metres (or a Hoop)"))


def as_shot_result(result, name: str = "result"):
    """``result`` itself if it is a ``results.ShotResult``; else a ValueError naming ``name``.

    >>> as_shot_result(None)
    Traceback (most recent call last):
    ...
    ValueError: result must be a ShotResult from simulate_shot, got None
    """
    from ..results import ShotResult

    if not isinstance(result, ShotResult):
        raise ValueError(f"{name} must be a ShotResult from simulate_shot, got {_shown(result)}")
    return result
