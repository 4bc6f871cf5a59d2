"""Time to solve the optimal cyclic gait from the default initial guess, per robot, with exact derivatives
against central finite differences, in one run.

    python benchmarks/bench_optimal.py [--robot spejbl] [--repeats 5]

Prints, per robot and derivative mode: the wall time of the solve, the SQP iterations, J_r; and the time
of one derivative evaluation at the default guess — exact (:mod:`reference.optimal.derivatives`) against
central differences (2 n_P + 1 perturbed parameter vectors through IK, impact, splines and Newton–Euler
in one batch) — with their ratio. One thread.
"""
from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from _timing import median_time  # noqa: E402

from reference.optimal import DEFAULT_STEP_DURATION, SolverSettings, optimize_gait  # noqa: E402
from reference.optimal.derivatives import evaluate_with_gradients  # noqa: E402
from reference.optimal.problem import HalfStepProblem, ProblemSettings  # noqa: E402
from reference.robots import ROBOT_NAMES, get_robot  # noqa: E402


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", action="append", choices=ROBOT_NAMES, help="default: all")
    parser.add_argument("--repeats", type=int, default=5, help="timings of one derivative evaluation")
    args = parser.parse_args(argv)
    print(f"{'robot':<12} {'derivatives':<18} {'solve [s]':>10} {'iterations':>10} {'J_r':>10} {'v [m/s]':>8} "
          f"{'derivative [ms]':>16} {'FD / exact':>11}")
    for name in args.robot or ROBOT_NAMES:
        Ts = DEFAULT_STEP_DURATION[name]
        problem = HalfStepProblem(get_robot(name), ProblemSettings(step_duration=Ts))
        P = problem.initial_guess()
        h = 1e-6 * problem.scales()
        batch = P + np.vstack([np.zeros(len(P)), np.diag(h), -np.diag(h)])
        derivative = {"finite-difference": median_time(lambda: problem.evaluate(batch), args.repeats),
                      "exact": median_time(lambda: evaluate_with_gradients(problem, P), args.repeats)}
        for mode in ("exact", "finite-difference"):
            t0 = time.perf_counter()
            gait = optimize_gait(name, Ts, solver=SolverSettings(verbose=False, derivatives=mode))
            solve = time.perf_counter() - t0
            ratio = derivative["finite-difference"] / derivative["exact"]
            print(f"{name:<12} {mode:<18} {solve:>10.1f} {gait.report.iterations:>10d} {gait.cost:>10.5g} "
                  f"{gait.speed:>8.4f} {derivative[mode] * 1e3:>16.1f} {ratio if mode == 'exact' else 1.0:>11.2f}",
                  flush=True)


if __name__ == "__main__":
    main()
