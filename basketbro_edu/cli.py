"""The ``basketbro`` command: inverse kinematics of a point, a whole shot, the README figures.

    basketbro ik X Y Z [--lock-prismatic] [--method newton|dls]
    basketbro shoot [--release X Y Z] [--hoop X Y Z] [--lock-prismatic] [--strategy S] [--out DIR]
    basketbro figures [--out DIR]
    basketbro exercises --student DIR [--key DIR] [--notebooks DIR]

Bad arguments print a one-line message and exit with code 2; nothing prints a traceback for them. Coordinates
are finite numbers in metres within 1e6 m of the shoulder (``_checks.MAX_COORDINATE``); negative ones may be
written in any float spelling (``-1e-3``, ``-inf`` is refused as infinite, not taken for an option).
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import sys
from pathlib import Path

import numpy as np

from . import court
from ._checks import MAX_COORDINATE
from .strategies import STRATEGIES


class _UsageError(Exception):
    """A user's argument was wrong: print the message, exit 2."""


def _fmt_number(value, spec="+.3f"):
    """``value`` in fixed notation, or in scientific notation from 1e6 on (no 300-digit numbers)."""
    return f"{value:{spec}}" if abs(value) < 1e6 else f"{value:{spec[0] if spec[0] == '+' else ''}.3e}"


def _fmt_vector(values, unit="m"):
    return "(" + ", ".join(_fmt_number(v) for v in values) + f") {unit}"


def _fmt_q(q):
    from .arm import JOINT_NAMES, JOINT_UNITS

    return ", ".join(
        f"{name} = {math.degrees(v):+7.2f} deg" if unit == "rad" else f"{name} = {v:.3f} m"
        for name, unit, v in zip(JOINT_NAMES, JOINT_UNITS, q)
    )


def _ik(args) -> int:
    from .arm import Arm

    arm = Arm(lock_prismatic=args.lock_prismatic)
    p = np.array(args.point, dtype=float)
    # Newton seeded by the closed-form solution nearest home (arm.ik(p, start="q0") is the report's plain start).
    result = arm.ik(p, method=args.method)
    mode = "locked (d = 0, reach 2 m)" if arm.lock_prismatic else "free (reach 5 m)"
    print(f"target p = {_fmt_vector(p)}, |p| = {_fmt_number(float(np.linalg.norm(p)), '.3f')} m, arm {mode}")
    print(f"{args.method} from the closed-form seed: {result.reason} after {result.iterations} iterations, error {result.error:.2e} m")
    if result.reason == "unreachable":
        limit = 2.0 if arm.lock_prismatic else 5.0
        print(f"The target is outside the workspace (|p| > {limit:g} m): the nearest pose still misses it by "
              f"{_fmt_number(result.error, '.3f')} m. Move it closer to the shoulder.")
        return 1
    print(f"q = {_fmt_q(result.q)}")
    family = arm.ik_solutions(p)
    lo, hi = family.d_interval
    if not arm.lock_prismatic:
        print(f"the prismatic interval: any d in [{lo:.3f}, {hi:.3f}] m reaches p")
    d = float(family.configurations[0][2]) if len(family.configurations) else lo
    print(f"redundant alternatives at d = {d:.3f} m:")
    for label, q in zip(family.labels_at(d), family.at(d)):
        print(f"  {label:<28} {_fmt_q(q)}   tip error {np.linalg.norm(arm.fk(q) - p):.1e} m")
    return 0 if result.converged else 1


def _shoot(args) -> int:
    from .arm import Arm
    from .planner import margin_sentence, throw_sentence
    from .shot import simulate_shot

    arm = Arm(lock_prismatic=args.lock_prismatic)
    release = np.array(args.release, dtype=float)
    hoop = np.array(args.hoop, dtype=float)
    result = simulate_shot(arm, release, hoop, strategy=args.strategy)
    plan = result.plan
    mode = "prismatic locked" if arm.lock_prismatic else "prismatic free"
    print(f"Basketbro shot ({mode}, strategy {args.strategy!r})")
    print(f"  release {_fmt_vector(release)}   hoop {_fmt_vector(hoop)}")
    if plan.expected_outcome != "unreachable":
        print(f"  flight time {plan.flight_time:.3f} s, release speed {np.linalg.norm(plan.v0):.3f} m/s, "
              f"entry angle {math.degrees(plan.entry_angle):.1f} deg")
        print(f"  q_rel    {_fmt_q(plan.q_rel)}")
        ratios = ", ".join(f"{r:.2f}" for r in plan.peak_speed_ratio)
        print(f"  peak joint speed / limit: {ratios}")
        print(f"  {margin_sentence(plan)}")
        if throw_sentence(plan):
            print(f"  {throw_sentence(plan)}")
    print(f"  plan: {'feasible' if plan.feasible else 'infeasible'}; expected outcome {plan.expected_outcome}")
    if plan.reason:
        print(f"  reason: {plan.reason}")
    print(f"Outcome: {result.outcome.upper()}. {result.diagnosis}")

    out = args.out
    from .viz import save_animation
    from .viz.plots import plot_joints

    figure = plot_joints(result)
    figure.savefig(out / "joints.png", dpi=110)
    page = save_animation(result, out / "shot.html")
    print(f"Wrote {out / 'joints.png'} and {page} (open it in a browser: it plays offline).")
    return 0


def _figures(args) -> int:
    from . import figures

    return figures.main(["--out", str(args.out)]) or 0


def _exercises(args) -> int:
    from .exercises.student import write_versions

    if not args.student and not args.key:
        raise _UsageError("give --student DIR (the student versions) and/or --key DIR (the instructor's key)")
    source = Path(args.notebooks)
    if not source.is_dir():
        raise _UsageError(f"--notebooks must name the folder of the instructor's notebooks, got {args.notebooks!r}")
    for version, folder in (("student", args.student), ("key", args.key)):
        if folder:
            written = write_versions(source, _output_folder(folder, "--" + version), version)
            what = "student versions" if version == "student" else "instructor's key"
            print(f"Wrote the {what} of {len(written)} notebooks to {folder}")
    return 0


def _output_folder(text, option="--out") -> Path:
    """The folder ``--out`` names, created if needed; a usage error if it cannot be a writable folder."""
    out = Path(text)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise _UsageError(f"{option} must name a folder that can be created, got {text!r} ({error.strerror})") from None
    if not os.access(out, os.W_OK):
        raise _UsageError(f"{option} must name a writable folder, got {text!r}")
    return out


def _vector3(text_values, name):
    text = " ".join(v.strip() for v in text_values)
    try:
        values = [float(v) for v in text_values]
    except ValueError:
        raise _UsageError(f"{name} must be three numbers in metres, got {text}") from None
    if not all(math.isfinite(v) for v in values):
        raise _UsageError(f"{name} must be three finite numbers in metres, got {text}")
    if any(abs(v) > MAX_COORDINATE for v in values):
        raise _UsageError(f"{name} must be three numbers in metres within +-{MAX_COORDINATE:g}, got {text}")
    return values


def _is_number(text) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _negative_numbers_as_values(argv):
    """argparse reads ``-inf`` or ``-1e-3`` as an unknown option (it knows only ``-1`` and ``-1.5`` as
    numbers); a leading space, which ``float`` ignores, keeps any negative number a value."""
    return [f" {a}" if a.startswith("-") and _is_number(a) else a for a in argv]


def _defaults(point):
    """A default point as the words a user would type (so --help shows 0.8 0.0 1.2, not numpy reprs)."""
    return [f"{float(v):g}" for v in point]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="basketbro", description="A robot arm that shoots a basketball.")
    commands = parser.add_subparsers(dest="command", required=True)

    ik = commands.add_parser("ik", help="inverse kinematics of one tip position, with its redundant alternatives")
    for axis in "XYZ":  # three positionals: argparse cannot report errors on a tuple metavar
        ik.add_argument(axis, help=f"target tip {axis.lower()} in metres")
    ik.add_argument("--lock-prismatic", action="store_true", help="fix d = 0 (reach 2 m)")
    ik.add_argument("--method", choices=("newton", "dls"), default="newton")
    ik.set_defaults(run=_ik)

    shoot = commands.add_parser("shoot", help="plan and simulate a throw; write its joint plot and animation")
    shoot.add_argument("--release", nargs=3, metavar=("X", "Y", "Z"), default=_defaults(court.DEFAULT_RELEASE),
                       help=f"release point in metres (default: {' '.join(_defaults(court.DEFAULT_RELEASE))})")
    shoot.add_argument("--hoop", nargs=3, metavar=("X", "Y", "Z"), default=_defaults(court.DEFAULT_HOOP),
                       help=f"centre of the rim in metres (default: {' '.join(_defaults(court.DEFAULT_HOOP))})")
    shoot.add_argument("--lock-prismatic", action="store_true", help="fix d = 0 (reach 2 m)")
    shoot.add_argument("--strategy", choices=list(STRATEGIES), default=next(iter(STRATEGIES)))
    shoot.add_argument("--out", default="shot_output", help="folder for joints.png and shot.html")
    shoot.set_defaults(run=_shoot)

    figures = commands.add_parser("figures", help="regenerate the figures/ folder")
    figures.add_argument("--out", default="figures")
    figures.set_defaults(run=_figures)

    exercises = commands.add_parser("exercises", help="write the notebooks' student versions (solutions cleared)")
    exercises.add_argument("--student", metavar="DIR", help="folder for the student versions: solutions replaced "
                           "by a stub, the 'Try this' answers and every output cleared")
    exercises.add_argument("--key", metavar="DIR", help="folder for the instructor's key: the answers shown open")
    exercises.add_argument("--notebooks", metavar="DIR", default="notebooks",
                           help="the instructor's notebooks (default: notebooks)")
    exercises.set_defaults(run=_exercises)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    if hasattr(signal, "SIGPIPE"):  # `basketbro ik ... | head` ends quietly, as command-line tools do
        signal.signal(signal.SIGPIPE, signal.SIG_DFL)
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(_negative_numbers_as_values(argv))  # argparse exits 2 itself on malformed arguments
    try:
        if args.command == "ik":
            args.point = _vector3([args.X, args.Y, args.Z], "the target X Y Z")
        elif args.command == "shoot":
            args.release = _vector3(args.release, "--release")
            args.hoop = _vector3(args.hoop, "--hoop")
        if args.command in ("shoot", "figures"):
            args.out = _output_folder(args.out)
        return args.run(args)
    except (_UsageError, ValueError) as error:
        print(f"basketbro {args.command}: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
