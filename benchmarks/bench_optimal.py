"""Time to solve the optimal cyclic gait from the default initial guess, per robot.

    python benchmarks/bench_optimal.py [--robot spejbl]

Prints the wall time of the solve, the SQP iterations, and the solve time as a multiple of one
gradient evaluation (2 n_P + 1 perturbed parameter vectors through IK, impact, splines and
Newton–Euler: the unit of work of the solver) measured in the same run. One thread.
"""
from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from reference.optimal import DEFAULT_STEP_DURATION, SolverSettings, optimize_gait  # noqa: E402
from reference.optimal.problem import HalfStepProblem, ProblemSettings  # noqa: E402
from reference.robots import ROBOT_NAMES, get_robot  # noqa: E402


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", action="append", choices=ROBOT_NAMES, help="default: all")
    args = parser.parse_args(argv)
    print(f"{'robot':<12} {'Ts [s]':>6} {'solve [s]':>10} {'iterations':>10} {'gradient [ms]':>14} "
          f"{'solve / gradient':>17} {'J_r':>10} {'v [m/s]':>8}")
    for name in args.robot or ROBOT_NAMES:
        Ts = DEFAULT_STEP_DURATION[name]
        problem = HalfStepProblem(get_robot(name), ProblemSettings(step_duration=Ts))
        P = problem.initial_guess()
        batch = P + 1e-6 * np.vstack([np.zeros(len(P)), np.eye(len(P)), -np.eye(len(P))])
        problem.evaluate(batch)
        times = []
        for _ in range(5):
            t0 = time.perf_counter()
            problem.evaluate(batch)
            times.append(time.perf_counter() - t0)
        gradient = float(np.median(times))
        t0 = time.perf_counter()
        gait = optimize_gait(name, Ts, solver=SolverSettings(verbose=False))
        solve = time.perf_counter() - t0
        print(f"{name:<12} {Ts:>6.2f} {solve:>10.1f} {gait.report.iterations:>10d} {gradient * 1e3:>14.1f} "
              f"{solve / gradient:>17.0f} {gait.cost:>10.5g} {gait.speed:>8.4f}")


if __name__ == "__main__":
    main()
