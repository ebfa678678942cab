"""Benchmark: basketbro_edu's forward kinematics and Jacobian against pinocchio loading the arm's URDF.

pinocchio (the C++ rigid-body library with Python bindings) loads ``basketbro_edu.urdf.to_urdf(Arm())``; the
script first checks that it reproduces ``arm.fk`` and ``arm.jacobian`` to 1e-12. Then, on 1,000 random
configurations inside the limits (fixed seed), in one run:

- one configuration per call: ``arm.fk(q)`` against ``pin.forwardKinematics`` + ``pin.updateFramePlacement``
  (the tip's position read back), and ``arm.jacobian(q)`` against ``pin.computeFrameJacobian(...,
  LOCAL_WORLD_ALIGNED)[:3]`` (its position rows);
- all configurations at once: ``arm.fk(Q)`` + ``arm.jacobian(Q)`` per configuration against a Python loop
  of pinocchio's fastest route to both (``computeJointJacobians``, ``updateFramePlacement``,
  ``getFrameJacobian``).

Each time is the best of several interleaved repeats of the whole loop, divided by the number of
configurations (on a shared machine the best repeat is the least disturbed one). Goals: single calls within
2x of pinocchio, the batch at least 3x faster per configuration than pinocchio's loop.

Run: ``python benchmarks/kinematics.py`` (pinocchio comes with ``pip install -e .[bench]``, PyPI name ``pin``).
"""

import sys
import time

import numpy as np

from basketbro_edu import Arm
from basketbro_edu.urdf import TIP_FRAME, to_urdf

N = 1000
SEED = 7
REPEATS = 15
#: The goals: single-call time at most this many times pinocchio's; the batch at least this many times faster.
SINGLE_GOAL, BATCH_GOAL = 2.0, 3.0


def pinocchio_calls(arm):
    """(fk(q), jacobian(q), fk + jacobian(q)) with pinocchio on the URDF, or None when pinocchio is missing."""
    try:
        import pinocchio as pin
    except ImportError:
        return None
    model = pin.buildModelFromXML(to_urdf(arm))
    data = model.createData()
    tip = model.getFrameId(TIP_FRAME, pin.FrameType.BODY)
    world_aligned = pin.LOCAL_WORLD_ALIGNED

    def fk(q):
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacement(model, data, tip)
        return data.oMf[tip].translation

    def jacobian(q):
        return pin.computeFrameJacobian(model, data, q, tip, world_aligned)[:3]

    def both(q):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacement(model, data, tip)
        return data.oMf[tip].translation, pin.getFrameJacobian(model, data, tip, world_aligned)[:3]

    return fk, jacobian, both


def best_time(runs):
    """Best seconds per configuration of each loop in ``runs`` (name -> (function, argument list)), interleaved."""
    best = {name: np.inf for name in runs}
    for _ in range(REPEATS):
        for name, (function, arguments) in runs.items():
            t0 = time.perf_counter()
            for argument in arguments:
                function(argument)
            best[name] = min(best[name], (time.perf_counter() - t0) / N)
    return best


def main():
    arm = Arm()
    Q = np.random.default_rng(SEED).uniform(arm.q_min, arm.q_max, size=(N, 4))
    calls = pinocchio_calls(arm)
    print(f"{N} random configurations (seed {SEED}), free arm; python {sys.version.split()[0]}, "
          f"numpy {np.__version__}")
    if calls is None:
        print("pinocchio not installed (pip install pin): no ratios measured")
        return
    pin_fk, pin_jacobian, pin_both = calls
    for q in Q[:50]:  # the same arm, or the ratios mean nothing
        assert np.abs(pin_fk(q) - arm.fk(q)).max() < 1e-12
        assert np.abs(pin_jacobian(q) - arm.jacobian(q)).max() < 1e-12
    singles = list(Q)  # (4,) float64 arrays, as a caller holds them

    def batch(Q):
        return arm.fk(Q), arm.jacobian(Q)

    t = best_time({
        "arm.fk": (arm.fk, singles), "pin fk": (pin_fk, singles),
        "arm.jacobian": (arm.jacobian, singles), "pin jacobian": (pin_jacobian, singles),
        "arm batch": (batch, [Q]), "pin loop": (pin_both, singles),
    })
    rows = [
        ("fk, one q per call", "arm.fk(q)", t["arm.fk"], "pinocchio fk + frame placement", t["pin fk"]),
        ("Jacobian, one q per call", "arm.jacobian(q)", t["arm.jacobian"], "computeFrameJacobian", t["pin jacobian"]),
        ("fk + Jacobian, N at once", "arm.fk(Q), arm.jacobian(Q)", t["arm batch"], "loop of N calls", t["pin loop"]),
    ]
    header = f"{'what':26s} {'basketbro_edu':>14s} {'pinocchio':>11s} {'time ratio':>11s}  goal"
    print(header)
    print("-" * len(header))
    for (what, _, ours, _, theirs), goal in zip(rows, ("single", "single", "batch")):
        ratio = ours / theirs
        if goal == "single":
            target, met = f"<= {SINGLE_GOAL:g}x pinocchio's time", ratio <= SINGLE_GOAL
        else:
            target, met = f">= {BATCH_GOAL:g}x faster", theirs / ours >= BATCH_GOAL
        print(f"{what:26s} {ours * 1e6:11.2f} us {theirs * 1e6:8.2f} us {ratio:10.2f}x  {target}: "
              f"{'met' if met else 'MISSED'}")
    print(f"\nthe batch is {t['pin loop'] / t['arm batch']:.1f}x faster per configuration than pinocchio's loop")


if __name__ == "__main__":
    main()
