"""Benchmark: plan and simulate one shot, and a make map of 2,500 hoop positions, against the 9 s of real motion.

    python benchmarks/shot.py

Goals: ``plan_shot`` on the default shot at most 5 ms (median; the repeated shot reuses the release's IK
candidates, and a row beside it plans from a new release every call), ``simulate_shot`` at least 1,000 times faster than
its 9 s of motion, the 2,500-hoop make map (the planner's search, the tracker and the flight check of every hoop)
at most 0.5 s. Prints a table with the ratios and whether each goal is met, judged on the median CPU time of the
process (the 2-core machine is shared: the wall-clock column grows with the others' load, the CPU column much
less).
"""

import statistics
import time

import numpy as np

from basketbro_edu import court
from basketbro_edu.arm import Arm
from basketbro_edu.planner import plan_shot
from basketbro_edu.shot import make_map, simulate_shot

REAL_MOTION = sum(court.DEFAULT_DURATIONS)
PLAN_GOAL, SIMULATE_GOAL, MAP_GOAL = 5e-3, 1000.0, 0.5


def median_of(function, repeat):
    """Median CPU time of the process per call, s (and the wall-clock median, kept in WALL)."""
    cpu, wall = [], []
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        function()
        cpu.append(time.process_time() - start_cpu)
        wall.append(time.perf_counter() - start)
    WALL.append(statistics.median(wall))
    return statistics.median(cpu)


WALL = []


def benchmark_hoops():
    """The 50 x 50 hoop grid at rim height: 1 to 12 m in front of the shoulder, 6 m to either side."""
    xs, ys = np.meshgrid(np.linspace(1.0, 12.0, 50), np.linspace(-6.0, 6.0, 50))
    return np.stack([xs.ravel(), ys.ravel(), np.full(xs.size, court.DEFAULT_HOOP[2])], axis=1)


def main():
    rows, goals = [], []
    hoops = benchmark_hoops()
    for lock in (False, True):
        arm = Arm(lock_prismatic=lock)
        mode = "locked" if lock else "free"
        # warm up imports, caches and the machine (a virtual CPU runs its first second of work slower)
        start = time.process_time()
        while time.process_time() - start < 1.0:
            simulate_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP)
        for strategy in ("planned", "fixed"):
            t = median_of(lambda: plan_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP, strategy=strategy), 41)
            rows.append((f"plan_shot, {strategy}", mode, t, WALL[-1], REAL_MOTION / t))
            if strategy == "planned":
                goals.append((f"plan_shot ({mode}) <= {PLAN_GOAL * 1e3:g} ms", t <= PLAN_GOAL,
                              f"{t * 1e3:.1f} ms, {PLAN_GOAL / t:.1f}x under the goal"))
                # the first plan from a release computes its IK candidates, later ones reuse them: a new release
                # (1 mm apart) for every call
                shifted = iter(court.DEFAULT_RELEASE + [0.0, 0.0, 1e-3 * k] for k in range(1, 10**6))
                t = median_of(lambda: plan_shot(arm, next(shifted), court.DEFAULT_HOOP), 41)
                rows.append(("plan_shot, planned, a new release", mode, t, WALL[-1], REAL_MOTION / t))
            t = median_of(lambda: simulate_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP, strategy=strategy),
                          41)
            rows.append((f"simulate_shot, {strategy}", mode, t, WALL[-1], REAL_MOTION / t))
            if strategy == "planned":
                goals.append((f"simulate_shot ({mode}) >= {SIMULATE_GOAL:,.0f}x real time",
                              REAL_MOTION / t >= SIMULATE_GOAL, f"{REAL_MOTION / t:,.0f}x"))
        t = median_of(lambda: make_map(arm, court.DEFAULT_RELEASE, hoops), 5)
        made = (make_map(arm, court.DEFAULT_RELEASE, hoops).outcome == "made").mean()
        rows.append((f"make_map, {len(hoops):,} hoops ({made:.1%} made)", mode, t, WALL[-1],
                     len(hoops) * REAL_MOTION / t))
        goals.append((f"make_map ({mode}) <= {MAP_GOAL:g} s", t <= MAP_GOAL, f"{t:.2f} s, {MAP_GOAL / t:.1f}x under"))
    print(f"{'what':<40} {'arm':<7} {'CPU (median)':>13} {'wall (median)':>14} {'x real time':>12}")
    for what, mode, t, wall, ratio in rows:
        print(f"{what:<40} {mode:<7} {t * 1e3:>10.1f} ms {wall * 1e3:>11.1f} ms {ratio:>12,.0f}")
    print()
    for what, met, value in goals:
        print(f"goal {what:<42} {'met' if met else 'MISSED':<7} ({value})")


if __name__ == "__main__":
    main()
