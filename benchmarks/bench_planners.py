"""The pattern generators' speed: one full gait cycle with inverse kinematics on a 1 kHz grid, and one
ZMP-compensation run, against the issue's budgets (50 ms, 10 s) and against a baseline measured in the
same run — the Newton-Euler inverse dynamics of the same cycle on the same grid.

    python benchmarks/bench_planners.py [--repeats 7]

"plan" is ``reference.<planner>.plan(robot)``: the task-space trajectories, the IK of one half step on
the 1 ms grid with exact rates (the other half step is its mirror image, E q), the reach checks; then
``sample`` of the whole cycle at 1 kHz. Medians of ``--repeats`` runs after a warm-up.
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402
from _timing import median_time  # noqa: E402

from reference.dynamics import inverse_dynamics  # noqa: E402

ROBOTS = ("planar7", "spejbl", "dany_walker")
PLANNERS = ("lipm", "cubic")


def bench_cycle(planner: str, robot: str, repeats: int):
    module = importlib.import_module(f"reference.{planner}")
    try:
        gait = module.plan(robot)
    except Exception as exc:  # a planner that does not support this robot says so
        return f"{planner:6s} {robot:12s} not available: {exc}"
    t = np.arange(0.0, gait.period, 1e-3)

    def full_cycle():
        module.plan(robot).sample(t)

    q, qd, qdd = gait.sample(t)
    cycle = median_time(full_cycle, repeats)
    dynamics = median_time(lambda: inverse_dynamics(gait.robot, q, qd, qdd), repeats)
    return (f"{planner:6s} {robot:12s} cycle {gait.period:5.2f} s ({len(t):4d} samples): plan + sample "
            f"{1e3 * cycle:6.1f} ms = {cycle / 0.050:4.2f} x the 50 ms budget, {cycle / dynamics:5.1f} x the "
            f"inverse dynamics of the cycle ({1e3 * dynamics:.1f} ms)")


def bench_compensation(repeats: int):
    from reference.lipm import plan
    from reference.lipm.compensation import compensate

    run = lambda: compensate("planar7", H=0.88, double_support=0.125, single_support=0.5,  # noqa: E731
                             step_length=0.5, pattern=3, verbose=False)
    result = run()
    elapsed = median_time(run, repeats)
    one = median_time(lambda: plan("planar7", pattern=3, H=0.86, step_length=0.5, single_support=0.5,
                                   double_support=0.125, check_limits=False), repeats)
    return (f"compensation (planar7, pattern 3, Table 1-2's start, {len(result.history)} iterations): "
            f"{elapsed:.3f} s = {elapsed / 10.0:.4f} x the 10 s budget, {elapsed / one:.1f} x one plan "
            f"({1e3 * one:.1f} ms)")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args(argv)
    started = time.perf_counter()
    for planner in PLANNERS:
        for robot in ROBOTS:
            print(bench_cycle(planner, robot, args.repeats), flush=True)
    print(bench_compensation(args.repeats), flush=True)
    print(f"({time.perf_counter() - started:.0f} s)")


if __name__ == "__main__":
    main()
