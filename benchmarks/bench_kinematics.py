"""Batched forward kinematics of ``reference`` vs PyBullet's forward kinematics, per configuration.

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/bench_kinematics.py

Prints the median time per configuration of each, and their ratio, measured in one process.
"""
from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from biped_envs.bullet import connect, load_robot, pb  # noqa: E402
from reference.kinematics import forward_kinematics  # noqa: E402
from reference.robots import ROBOT_NAMES, get_robot  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import median_time  # noqa: E402


def main(samples: int = 100) -> None:
    print(f"{'robot':<12} {'reference [us/config]':>22} {'pybullet [us/config]':>21} {'ratio':>7}")
    for name in ROBOT_NAMES:
        robot = get_robot(name)
        rng = np.random.default_rng(0)
        qs = rng.uniform(robot.lower_limits, robot.upper_limits, size=(samples, robot.n_joints))
        client = connect()
        body = load_robot(client, robot, fixed_base=True)
        links = list(range(robot.n_joints))

        def bullet():
            for q in qs:
                for j, qj in enumerate(q):
                    pb.resetJointState(body, j, qj, physicsClientId=client)
                pb.getLinkStates(body, links, computeForwardKinematics=True, physicsClientId=client)

        t_ref = median_time(lambda: forward_kinematics(robot, qs)) / samples
        t_pb = median_time(bullet) / samples
        pb.disconnect(physicsClientId=client)
        print(f"{name:<12} {t_ref * 1e6:>22.2f} {t_pb * 1e6:>21.2f} {t_ref / t_pb:>7.2f}")


if __name__ == "__main__":
    main()
