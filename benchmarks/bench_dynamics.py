"""Batched Newton–Euler inverse dynamics of ``reference`` vs PyBullet's ``calculateInverseDynamics``.

    python benchmarks/bench_dynamics.py [--samples 100]

For each robot: the median time per sample of one batched call over a grid of T samples, against one
PyBullet call per sample in a Python loop (the same states), measured in one process, one thread.
Also the mass matrix D (Walker & Orin, 6+n Newton–Euler columns per sample) and the impact map.
"""
from __future__ import annotations

import argparse
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from biped_envs.bullet import connect, load_robot, pb  # noqa: E402
from reference.dynamics import impact, inverse_dynamics, mass_matrix  # noqa: E402
from reference.robots import ROBOT_NAMES, get_robot  # noqa: E402
from reference.spatial import matrix_from_quaternion_xyzw  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import median_time  # noqa: E402


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--samples", type=int, default=100, help="time-grid size T")
    args = parser.parse_args(argv)
    T = args.samples
    print(f"T = {T} samples per batched call; times are medians per sample [us]")
    print(f"{'robot':<12} {'NE batched':>11} {'PyBullet ID':>12} {'ratio':>7} {'D batched':>10} "
          f"{'PyBullet M':>11} {'impact':>8}")
    for name in ROBOT_NAMES:
        robot = get_robot(name)
        rng = np.random.default_rng(0)
        q = rng.uniform(robot.lower_limits, robot.upper_limits, size=(T, robot.n_joints))
        qd = rng.uniform(-3, 3, q.shape)
        qdd = rng.uniform(-10, 10, q.shape)
        client = connect()
        body = load_robot(client, robot, fixed_base=True)
        R_inertial = matrix_from_quaternion_xyzw(pb.getDynamicsInfo(body, -1, physicsClientId=client)[4])
        pb.setGravity(*(R_inertial.T @ np.asarray(robot.gravity_in_base)), physicsClientId=client)
        rows = [(list(a), list(b), list(c)) for a, b, c in zip(q, qd, qdd)]

        def bullet_id():
            for a, b, c in rows:
                pb.calculateInverseDynamics(body, a, b, c, physicsClientId=client)

        def bullet_mass():
            for a, _, _ in rows:
                pb.calculateMassMatrix(body, a, physicsClientId=client)

        t_ne = median_time(lambda: inverse_dynamics(robot, q, qd, qdd)) / T
        t_pb = median_time(bullet_id) / T
        t_D = median_time(lambda: mass_matrix(robot, q), repeats=7) / T
        t_M = median_time(bullet_mass, repeats=7) / T
        t_imp = median_time(lambda: impact(robot, q, qd), repeats=7) / T
        pb.disconnect(physicsClientId=client)
        print(f"{name:<12} {t_ne * 1e6:>11.2f} {t_pb * 1e6:>12.2f} {t_ne / t_pb:>7.2f} {t_D * 1e6:>10.1f} "
              f"{t_M * 1e6:>11.1f} {t_imp * 1e6:>8.1f}")


if __name__ == "__main__":
    main()
