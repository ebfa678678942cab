"""basketbro_edu: a robot arm that shoots a basketball, for teaching kinematics.

The package is read top to bottom as a pipeline, one module per lesson:

- ``arm``         the four-joint arm: limits, forward kinematics, Jacobian, singularity measures
- ``symbolic``    the same kinematics and the ballistics derived by sympy
- ``ik``          inverse kinematics: Newton-Raphson, damped least squares, the closed-form family,
                  null-space secondary tasks
- ``ballistics``  release velocity, the minimum-speed flight time, entry angle
- ``hoop``        the rim, the backboard and the floor; ``flight`` the ball and its bounces
- ``splines``     cubic and quintic joint-space segments; ``tracking`` the clamped re-spline execution
- ``planner``     a limit-aware shot planner; ``shot`` the whole throw, simulated
- ``viz``         plots, the meshcat scene and the widgets; ``cli`` the ``basketbro`` command
- ``exercises``   the notebooks' checked exercises: ``check("fk", my_fk)`` says what is wrong

Importing the package builds no sympy expression and starts no server: names load on first use.
"""

from importlib import import_module

__version__ = "0.1.0"

# Public name -> module that defines it; loaded on first access so `import basketbro_edu` stays light.
_EXPORTS = {
    "Arm": "arm",
    "IKResult": "results",
    "Event": "results",
    "Flight": "results",
    "ShotPlan": "results",
    "ShotResult": "results",
    "release_velocity": "ballistics",
    "min_speed_flight_time": "ballistics",
    "min_release_speed": "ballistics",
    "entry_angle": "ballistics",
    "flight_time_for_entry_angle": "ballistics",
    "clean_entry_flight_times": "ballistics",
    "CLEAN_ENTRY_ANGLE": "ballistics",
    "Hoop": "hoop",
    "fly": "flight",
    "fly_outcomes": "flight",
    "plan_shot": "planner",
    "simulate_shot": "shot",
    "make_map": "shot",
    "make_window": "shot",
    "STRATEGIES": "strategies",
}

__all__ = sorted(_EXPORTS) + ["symbolic", "viz"]


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value
        return value
    if name in ("symbolic", "viz", "splines", "ik", "tracking", "court", "notebook", "exercises"):
        return import_module(f".{name}", __name__)
    raise AttributeError(f"module 'basketbro_edu' has no attribute {name!r}")


def __dir__():
    return __all__
