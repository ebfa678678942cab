"""Regenerate the figures the README and the notebooks' markdown show: ``python -m basketbro_edu.figures``.

    python -m basketbro_edu.figures [--out DIR]      (or: basketbro figures [--out DIR])

Writes, into ``figures/`` at the repository root by default:

- ``shot_joints.png``      the default throw's joint positions and velocities (the README figure)
- ``shot_flight.png``      its ball flight, side and top views, with the hoop to scale
- ``workspace.png``        workspace slices of the free and the locked arm
- ``singularity_map.png``  manipulability of the free arm over (tilt, elbow), singular sets overlaid
- ``make_map.png``         made / missed / unreachable over a small grid of hoop positions

The files are deterministic: matplotlib's default style, the Agg renderer and fixed PNG metadata (no
software version stamp), so running it twice gives identical bytes and a diff shows real changes only.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np

from . import court

#: Resolution of the saved figures, dots per inch.
DPI = 100
#: Hoop grid of the make-map figure: x from 1.5 m to 8 m, z from -0.5 m to 3.5 m, in the plane y = 0.
MAKE_MAP_X = np.linspace(1.5, 8.0, 27)
MAKE_MAP_Z = np.linspace(-0.5, 3.5, 17)


def default_output_dir() -> Path:
    """``figures/`` at the repository root (the package's parent), or in the working directory if installed."""
    root = Path(__file__).resolve().parent.parent
    return root / "figures" if (root / "pyproject.toml").exists() else Path("figures")


def make_map_hoops() -> np.ndarray:
    """The (N, 3) hoop centres of the make-map figure, m."""
    X, Z = np.meshgrid(MAKE_MAP_X, MAKE_MAP_Z)
    return np.stack([X.ravel(), np.zeros(X.size), Z.ravel()], axis=-1)


def _figures():
    """(file name, function building the Figure) for every figure, in the order they are written."""
    from .arm import Arm
    from .shot import make_map, simulate_shot
    from .viz import plots

    arm = Arm()
    shot = {}

    def default_shot():
        if "result" not in shot:
            shot["result"] = simulate_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
        return shot["result"]

    return [
        ("shot_joints.png", lambda: plots.plot_joints(default_shot())),
        ("shot_flight.png", lambda: plots.plot_flight(default_shot())),
        ("workspace.png", lambda: plots.plot_workspace()),
        ("singularity_map.png", lambda: plots.plot_singularity_map(arm, "manipulability")),
        ("make_map.png", lambda: plots.plot_make_map(make_map(arm, court.DEFAULT_RELEASE, make_map_hoops()))),
    ]


def generate(out_dir=None) -> list:
    """Write every figure into ``out_dir`` (created if needed; default ``default_output_dir()``).

    Returns the list of written paths.
    """
    import matplotlib.pyplot as plt

    if out_dir is not None and not isinstance(out_dir, (str, os.PathLike)):
        raise ValueError(f"out_dir must be a folder path (a str or a Path) or None, got {out_dir!r}")
    out = default_output_dir() if out_dir is None else Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    with plt.style.context("default"):
        for name, build in _figures():
            figure = build()
            path = out / name
            figure.savefig(path, dpi=DPI, format="png", metadata={"Software": None})
            written.append(path)
    return written


def main(argv=None) -> int:
    """The command line: ``python -m basketbro_edu.figures [--out DIR]``; returns the exit code."""
    parser = argparse.ArgumentParser(prog="python -m basketbro_edu.figures", description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=None, help="output folder (default: figures/ at the repository root)")
    args = parser.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    for path in generate(args.out):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
