"""Benchmark: plan + simulate one shot, and a make map of 2,500 hoop positions.

    python benchmarks/shot.py

Goals (issue 4): one shot at least 300 times faster than its 9 s of real motion (< 30 ms), and the
2,500-hoop make map in about a second. Prints a table.
"""

import time

import numpy as np

from basketbro_edu import court
from basketbro_edu.arm import Arm
from basketbro_edu.planner import plan_shot
from basketbro_edu.shot import make_map, simulate_shot

REAL_MOTION = sum(court.DEFAULT_DURATIONS)


def best_of(function, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    rows = []
    xs, ys = np.meshgrid(np.linspace(1.0, 12.0, 50), np.linspace(-6.0, 6.0, 50))
    hoops = np.stack([xs.ravel(), ys.ravel(), np.full(xs.size, court.DEFAULT_HOOP[2])], axis=1)
    for lock in (False, True):
        arm = Arm(lock_prismatic=lock)
        mode = "locked" if lock else "free"
        simulate_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP)  # warm up imports and caches
        for strategy in ("planned", "fixed"):
            t = best_of(lambda: plan_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP, strategy=strategy), 15)
            rows.append((f"plan_shot, {strategy}", mode, t, REAL_MOTION / t))
            t = best_of(lambda: simulate_shot(arm, court.DEFAULT_RELEASE, court.DEFAULT_HOOP, strategy=strategy), 15)
            rows.append((f"simulate_shot, {strategy}", mode, t, REAL_MOTION / t))
        t = best_of(lambda: make_map(arm, court.DEFAULT_RELEASE, hoops), 3)
        made = (make_map(arm, court.DEFAULT_RELEASE, hoops).outcome == "made").mean()
        rows.append((f"make_map, {len(hoops)} hoops ({made:.0%} made)", mode, t,
                     len(hoops) * REAL_MOTION / t))
    print(f"{'what':<40} {'arm':<7} {'time':>10} {'x real time':>12}")
    for what, mode, t, ratio in rows:
        print(f"{what:<40} {mode:<7} {t * 1e3:>8.1f} ms {ratio:>12,.0f}")


if __name__ == "__main__":
    main()
