"""Benchmark: basketbro_edu's inverse kinematics against Robotics Toolbox for Python's compiled ik_LM.

The same arm is modelled in the toolbox as the ETS chain Rz, Ry (flipped: positive tilt raises the arm),
tx(1), tx(q) (the prismatic joint), Ry (flipped), tx(1), with the same joint limits. 1,000 random reachable
targets (fixed seed: random configurations inside the limits, through fk) are solved by

- ``arm.ik`` (one call per target), ``arm.ik_many`` (one call for all, time / N),
- ``arm.ik(p, start="q0")`` and ``arm.ik_many(P, start="q0")`` (plain Newton from home as in the course
  report, restart when stalled),
- the toolbox's C++ ``ik_LM`` with a position-only mask [1, 1, 1, 0, 0, 0], from home, joint limits enforced.

A solve succeeds when the tip is within 1e-10 m of the target AND q is inside the joint limits (checked here,
not taken from the solver's flag). ``ik_LM``'s tolerance is on E = 1/2 |e|^2, so tol = 0.5e-20.

Run: ``python benchmarks/ik.py`` (the toolbox comes with ``pip install -e .[bench]``).
"""

import sys
import time

import numpy as np

from basketbro_edu import Arm

N_TARGETS = 1000
SEED = 2024
TOL = 1e-10


def targets(arm, n, seed):
    q = np.random.default_rng(seed).uniform(arm.q_min, arm.q_max, size=(n, 4))
    return arm.fk(q)


def success(arm, P, Q):
    errors = np.linalg.norm(arm.fk(Q) - P, axis=1)
    return (errors < TOL) & arm.within_limits(Q)


def time_each(solve, P):
    """Median seconds per call of solve(p) and the solutions (N, 4)."""
    times, Q = [], []
    for p in P:
        t0 = time.perf_counter()
        q = solve(p)
        times.append(time.perf_counter() - t0)
        Q.append(q)
    return float(np.median(times)), np.array(Q)


def time_batch(solve, P, repeats=20):
    """Median seconds per target of one vectorised call over all of P, and its solutions."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        Q = solve(P)
        times.append(time.perf_counter() - t0)
    return float(np.median(times)) / len(P), Q


def toolbox_solver(arm):
    """ik_LM on the same chain, or (None, reason) when the toolbox is not usable here."""
    try:
        import roboticstoolbox as rtb
    except Exception as error:  # ImportError, or a binary incompatible with this numpy
        return None, f"roboticstoolbox-python could not be imported ({type(error).__name__}: {error})"
    ET = rtb.ET
    lim = list(zip(arm.q_min, arm.q_max))
    ets = (
        ET.Rz(qlim=lim[0])
        * ET.Ry(flip=True, qlim=lim[1])
        * ET.tx(1.0)
        * ET.tx(qlim=lim[2])
        * ET.Ry(flip=True, qlim=lim[3])
        * ET.tx(1.0)
    )
    check = np.array([0.3, -0.4, 1.2, 0.9])
    if not np.allclose(ets.eval(check)[:3, 3], arm.fk(check), atol=1e-12):
        return None, "the toolbox chain does not reproduce arm.fk"
    mask = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
    home = np.array(arm.home)
    pose = np.eye(4)

    def solve(p):
        pose[:3, 3] = p
        return ets.ik_LM(pose, q0=home, mask=mask, tol=0.5 * TOL**2, joint_limits=True).q

    try:
        solve(arm.fk(check))
    except Exception as error:  # e.g. the compiled extension missing
        return None, f"ik_LM failed to run ({type(error).__name__}: {error})"
    return solve, None


def main():
    arm = Arm()
    P = targets(arm, N_TARGETS, SEED)
    assert arm.reachable(P).all()
    arm.ik(P[0]), arm.ik_many(P[:10])  # warm up
    rows = []
    t, Q = time_each(lambda p: arm.ik(p).q, P)
    rows.append(("arm.ik", t, Q))
    t, Q = time_batch(lambda P: arm.ik_many(P).q, P)
    rows.append(("arm.ik_many (time / N)", t, Q))
    t, Q = time_each(lambda p: arm.ik(p, start="q0").q, P)
    rows.append(('arm.ik(start="q0")', t, Q))
    t, Q = time_batch(lambda P: arm.ik_many(P, start="q0").q, P, repeats=5)
    rows.append(('arm.ik_many(start="q0") / N', t, Q))
    solve_lm, problem = toolbox_solver(arm)
    if solve_lm is not None:
        solve_lm(P[0])
        t, Q = time_each(solve_lm, P)
        rows.append(("roboticstoolbox ik_LM (C++)", t, Q))
    reference = rows[-1][1] if solve_lm is not None else None

    print(f"{N_TARGETS} random reachable targets (seed {SEED}), free arm, success = within {TOL:g} m and limits")
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}")
    header = f"{'solver':34s} {'success':>8s} {'median time / target':>21s} {'speed-up vs ik_LM':>18s}"
    print(header)
    print("-" * len(header))
    for name, t, Q in rows:
        rate = success(arm, P, Q).mean()
        ratio = f"{reference / t:17.1f}x" if reference is not None else f"{'n/a':>18s}"
        print(f"{name:34s} {rate:8.1%} {t * 1e6:18.2f} us {ratio}")
    if problem:
        print(f"\nik_LM not measured: {problem}")
    else:
        single, batch = rows[0][1], rows[1][1]
        solved = all(success(arm, P, Q).all() for _, _, Q in rows[:2])
        print(f"\ngoals: 100% success {'met' if solved else 'MISSED'}; "
              f"arm.ik <= ik_LM {'met' if single <= reference else 'MISSED'}; "
              f"ik_many >= 20x ik_LM {'met' if reference / batch >= 20 else 'MISSED'}")


if __name__ == "__main__":
    main()
