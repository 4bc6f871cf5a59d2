"""env.step throughput against a bare PyBullet loop doing the same substeps and state reads.

    python benchmarks/bench_env.py [--steps 2000]

Both loops run the same physics. A recording pass (untimed) runs the env with a zero action (residual
control: PD on the reference) and saves, for every episode, the PyBullet state right after its reset,
the episode's length and the PD set points of every substep. Then, in the same process and the env's
own client (zero action: PD on the reference plus the planned torques):

* **env**: ``env.reset(seed=0)`` and the same steps again (the env is deterministic);
* **bare loop**: restore each episode's saved state, and per control step: ``frame_skip`` substeps of
  read joint states -> PD torque from the recorded set points and gain matrices -> clip -> set
  torques -> step, then
  the reads one observation needs (joint states, the torso and feet link states with velocities, the
  base state, the contact points) — the env's own PyBullet calls, without its Python.

Ratio = env steps/s / bare-loop steps/s: the share of the env's time that is physics and reading.
"""
from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import biped_envs  # noqa: E402,F401
from biped_envs.bullet import pb  # noqa: E402
from biped_envs.registry import ENV_IDS  # noqa: E402

IDS = tuple(ENV_IDS.values())


def record(env, steps, snapshot=None):
    """Episode start states, lengths, per-substep PD biases G [q_ref; qd_ref] + tau_ff (steps, fs, n) and
    gain matrices G = [Kp | Kd]; ``snapshot()`` saves a start state (default: PyBullet's saveState)."""
    fs = env.frame_skip
    if snapshot is None:
        def snapshot():
            return pb.saveState(physicsClientId=env.sim.client)
    starts, lengths, biases, gains = [], [], [], []
    env.reset(seed=0)
    starts.append(snapshot())
    length = 0
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    for _ in range(steps):
        q_refs, qd_refs, tau_refs = env.track.window(env.tick, fs)
        G = env.controller.schedule.table[env.track.extra("gain_row", env.tick, fs)]
        bias = np.einsum("kij,kj->ki", G, np.concatenate([q_refs, qd_refs], axis=1))
        biases.append(bias if tau_refs is None else bias + tau_refs)
        gains.append(G)
        _, _, term, _, _ = env.step(action)
        length += 1
        if term:
            lengths.append(length)
            length = 0
            env.reset()
            starts.append(snapshot())
    lengths.append(length)
    return starts, lengths, np.array(biases), gains


def env_loop(env, steps):
    env.reset(seed=0)
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, term, _, _ = env.step(action)
        if term:
            env.reset()
    return steps / (time.perf_counter() - t0)


def bare_loop(env, starts, lengths, biases, gains):
    sim = env.sim
    c, body, joints, plane = sim.client, sim.body, sim.joints, sim.plane
    limit = sim.torque_limits
    links = sim.snapshot_links
    free = sim.foot_links[0] == -1
    step = 0
    t0 = time.perf_counter()
    for start, length in zip(starts, lengths):
        pb.restoreState(start, physicsClientId=c)
        for _ in range(length):
            for bias, G in zip(biases[step], gains[step]):
                states = pb.getJointStates(body, joints, physicsClientId=c)
                x = np.array([s[0] for s in states] + [s[1] for s in states])
                tau = np.minimum(np.maximum(bias - G @ x, -limit), limit)
                pb.setJointMotorControlArray(body, joints, pb.TORQUE_CONTROL, forces=tau.tolist(), physicsClientId=c)
                pb.stepSimulation(physicsClientId=c)
            pb.getJointStates(body, joints, physicsClientId=c)
            pb.getLinkStates(body, links, computeLinkVelocity=1, computeForwardKinematics=1, physicsClientId=c)
            if free:
                pb.getBasePositionAndOrientation(body, physicsClientId=c)
                pb.getBaseVelocity(body, physicsClientId=c)
            pb.getContactPoints(bodyA=body, bodyB=plane, physicsClientId=c)
            step += 1
    return step / (time.perf_counter() - t0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="control steps per timed loop")
    parser.add_argument("--repeats", type=int, default=5, help="timed pairs per env; the median is printed")
    args = parser.parse_args()
    print(f"{'env':<32} {'env steps/s':>12} {'bare loop steps/s':>18} {'ratio':>7} {'episodes':>9}")
    for env_id in IDS:
        env = gym.make(env_id).unwrapped
        recorded = record(env, args.steps)
        starts, lengths = recorded[:2]
        pairs = [(env_loop(env, args.steps), bare_loop(env, *recorded)) for _ in range(args.repeats)]
        ratios = [e / b for e, b in pairs]
        e, b = np.median([p[0] for p in pairs]), np.median([p[1] for p in pairs])
        print(f"{env_id:<32} {e:>12.0f} {b:>18.0f} {np.median(ratios):>7.2f} {len(lengths):>9}")
        env.close()


if __name__ == "__main__":
    main()
