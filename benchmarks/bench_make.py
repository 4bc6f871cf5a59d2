"""gym.make time per robot and planner, against the PyBullet world it must build, in one run.

    python benchmarks/bench_make.py [--repeats 7]

For each env id and planner (medians of ``--repeats``):

* **warm**: ``gym.make`` of an id already made once in the process (the gait and its derived tables
  cached per gait);
* **rebuilt**: the same with the derived tables (PD gain schedule, planned-torque table, reference
  torso) dropped first: what a vector-env worker or an unpickled env pays after loading the gait;
* **bare**: a new PyBullet client with the plane and the robot's URDF loaded and its state saved —
  the part of a make no Python can remove.

Ratios warm / bare and rebuilt / bare; the issue asks warm <= 100 ms, aims at <= 30 ms.
"""
from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

from biped_envs import gait_tables  # noqa: E402
from biped_envs.registry import ROBOT_ENVS  # noqa: E402
from biped_envs.sim import BulletSim  # noqa: E402
from reference.robots import get_robot  # noqa: E402


def timed(make, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        env = make()
        times.append(time.perf_counter() - start)
        env.close()
    return float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    print(f"{'env':<32} {'planner':<8} {'warm [ms]':>10} {'rebuilt [ms]':>13} {'bare [ms]':>10} "
          f"{'warm/bare':>10} {'rebuilt/bare':>13}")
    for row in ROBOT_ENVS.values():
        robot = get_robot(row.robot)
        for planner in row.planners:
            gym.make(row.env_id, planner=planner).close()  # the gait, planned or loaded once
            warm = timed(lambda: gym.make(row.env_id, planner=planner), args.repeats)

            def rebuilt_make():
                gait_tables.clear()
                return gym.make(row.env_id, planner=planner)

            rebuilt = timed(rebuilt_make, args.repeats)
            bare = timed(lambda: BulletSim(robot, 0.001), args.repeats)
            print(f"{row.env_id:<32} {planner:<8} {1e3 * warm:>10.1f} {1e3 * rebuilt:>13.1f} {1e3 * bare:>10.1f} "
                  f"{warm / bare:>10.2f} {rebuilt / bare:>13.2f}")


if __name__ == "__main__":
    main()
