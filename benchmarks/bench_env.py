"""env.step throughput against a bare PyBullet loop doing the same substeps and state reads.

    python benchmarks/bench_env.py

The baseline, in the same process: the same robot in its own client, ``frame_skip`` physics steps per
control step with a PD torque recomputed every substep, and per control step the reads an observation
needs (joint states, two link states, base velocity, contact points). Ratio = env steps/s / baseline.
"""
from __future__ import annotations

import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import pybullet as pb  # noqa: E402

import biped_envs  # noqa: E402,F401
from biped_envs.sim import BipedSim  # noqa: E402


def bare_loop(env, steps):
    robot = env.robot
    sim = BipedSim(robot, env.sim.timestep)
    q0, _, _ = env.gait.sample(np.array([0.0]))
    sim.reset(q0[0], np.zeros(robot.n_joints), env.gait.root_pose(np.array([0.0]))[0])
    c, body, joints = sim.client, sim.body, sim.joints
    kp, kd, target = env.kp, env.kd, q0[0]
    t0 = time.perf_counter()
    for _ in range(steps):
        for _ in range(env.frame_skip):
            states = pb.getJointStates(body, joints, physicsClientId=c)
            q = np.array([s[0] for s in states])
            qd = np.array([s[1] for s in states])
            tau = np.clip(kp * (target - q) - kd * qd, -robot.torque_limits, robot.torque_limits)
            pb.setJointMotorControlArray(body, joints, pb.TORQUE_CONTROL, forces=tau.tolist(), physicsClientId=c)
            pb.stepSimulation(physicsClientId=c)
        pb.getJointStates(body, joints, physicsClientId=c)
        pb.getLinkState(body, sim.link_id(robot.torso_link), computeLinkVelocity=True, physicsClientId=c)
        pb.getLinkState(body, sim.link_id(robot.torso_link + 1), physicsClientId=c)
        if sim.link_id(0) == -1:
            pb.getBaseVelocity(body, physicsClientId=c)
        else:
            pb.getLinkState(body, sim.link_id(0), computeLinkVelocity=True, physicsClientId=c)
        pb.getContactPoints(bodyA=body, physicsClientId=c)
    rate = steps / (time.perf_counter() - t0)
    sim.close()
    return rate


def env_loop(env, steps):
    env.reset(seed=0)
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, term, _, _ = env.step(action)
        if term:
            env.reset()
    return steps / (time.perf_counter() - t0)


def main(steps: int = 1000) -> None:
    print(f"{'env':<32} {'env steps/s':>12} {'bare loop steps/s':>18} {'ratio':>7}")
    for env_id in ("biped_envs/SpejblWalk-v0", "biped_envs/Planar7Walk-v0", "biped_envs/DanyWalkerWalk-v0"):
        env = gym.make(env_id).unwrapped
        rates = [(env_loop(env, steps), bare_loop(env, steps)) for _ in range(3)]
        e, b = np.median([r[0] for r in rates]), np.median([r[1] for r in rates])
        print(f"{env_id:<32} {e:>12.0f} {b:>18.0f} {e / b:>7.2f}")
        env.close()


if __name__ == "__main__":
    main()
