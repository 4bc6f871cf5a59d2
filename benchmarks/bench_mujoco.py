"""env.step throughput on MuJoCo against PyBullet, and the MuJoCo env against a bare MuJoCo loop, in one run.

    python benchmarks/bench_mujoco.py [--steps 2000] [--repeats 5]

1. engine ratio: each robot's env with ``engine="mujoco"`` against the same env on PyBullet — residual
   control with the zero action (the expert's law), seeded resets (untimed), alternating every 100
   steps (bench_world's Stepper). Ratio = MuJoCo steps/s / PyBullet steps/s.
2. overhead: the MuJoCo env against bench_env's bare loop on MuJoCo — the same episodes restored from
   recorded start states, per substep q, qd read -> the PD torque from the recorded set points and
   gains -> clip -> ``data.ctrl`` -> ``mj_step``, per control step the reads one observation needs —
   the env's own MuJoCo calls without its Python (ratio 1); and against ``mj_step`` alone, replaying the
   recorded torques (ratio 2: physics only, no control law, no reads).
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MUJOCO_GL", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_env  # noqa: E402
import gymnasium as gym  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from bench_world import compare  # noqa: E402

import biped_envs  # noqa: E402,F401
from biped_envs.registry import ENV_IDS  # noqa: E402


def record(env, steps):
    """Episode start states (MuJoCo's integration state, warm starts included), lengths, per-substep PD biases
    G [q_ref; qd_ref] + tau_ff (steps, fs, n), gain matrices G = [Kp | Kd], and every substep's applied
    torques — bench_env's recording, on MuJoCo."""
    sim = env.sim
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    size = mujoco.mj_stateSize(sim.model, spec)

    def state():
        out = np.empty(size)
        mujoco.mj_getState(sim.model, sim.data, out, spec)
        return out

    torques = []
    step_pd = sim.step_pd

    def recording(bias, G, external=None):
        taus = step_pd(bias, G, external)
        torques.append(taus.copy())
        return taus

    sim.step_pd = recording
    starts, lengths, biases, gains = bench_env.record(env, steps, snapshot=state)
    del sim.step_pd
    return starts, lengths, biases, gains, torques


def bare_loop(env, starts, lengths, biases, gains, torques, pd=True):
    """bench_env's bare loop on MuJoCo: per substep read q, qd -> PD torque from the recorded set points
    and gains -> clip -> ctrl -> mj_step (the env's numpy calls, as tight); per control step the reads one
    observation needs (the kinematics, the torso's and root's velocities, every contact's force).
    ``pd=False``: the recorded torques written instead of the PD law, and no reads (physics alone)."""
    sim = env.sim
    m, d = sim.model, sim.data
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    n = env.robot.n_joints
    low, high = -sim.torque_limits, sim.torque_limits
    q_now, qd_now, ctrl = d.qpos[sim._joint_qpos], d.qvel[sim._joint_dofs], d.ctrl  # views, as the env's
    x, scratch, velocity, wrench = np.zeros(2 * n), np.zeros(n), np.zeros(6), np.zeros(6)
    body, root, xbody = sim.torso_body, sim.foot_bodies[0], mujoco.mjtObj.mjOBJ_XBODY
    step = 0
    t0 = time.perf_counter()
    for start, length in zip(starts, lengths):
        mujoco.mj_setState(m, d, start, spec)
        for _ in range(length):
            if pd:  # the env's substep loop, as tight
                for bias, G in zip(biases[step], gains[step]):
                    x[:n] = q_now
                    x[n:] = qd_now
                    np.matmul(G, x, out=scratch)
                    np.subtract(bias, scratch, out=scratch)
                    np.minimum(scratch, high, out=scratch)
                    np.maximum(scratch, low, out=ctrl)
                    mujoco.mj_step(m, d)
                mujoco.mj_kinematics(m, d)  # the reads: current poses and velocities, the last step's contacts
                mujoco.mj_comPos(m, d)
                mujoco.mj_comVel(m, d)
                mujoco.mj_objectVelocity(m, d, xbody, body, velocity, 0)
                mujoco.mj_objectVelocity(m, d, xbody, root, velocity, 0)
                for i in range(d.ncon):
                    mujoco.mj_contactForce(m, d, i, wrench)
            else:
                for tau in torques[step]:
                    ctrl[:] = tau
                    mujoco.mj_step(m, d)
            step += 1
    return step / (time.perf_counter() - t0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    print("1. env steps/s, MuJoCo against PyBullet (residual control, zero action; medians of "
          f"{args.repeats} alternating runs of {args.steps} steps)")
    print(f"{'env':<32} {'PyBullet steps/s':>17} {'MuJoCo steps/s':>15} {'ratio':>7} {'episodes':>9}")
    for env_id in ENV_IDS.values():
        bullet = gym.make(env_id).unwrapped
        mj = gym.make(env_id, engine="mujoco").unwrapped
        a, b, r, episodes, *_ = compare(bullet, mj, args.steps, args.repeats)
        print(f"{env_id:<32} {a:>17.0f} {b:>15.0f} {r:>7.2f} {episodes:>9}")
        bullet.close()
        mj.close()
    print("\n2. the MuJoCo env against a bare MuJoCo loop of the same substeps (bench_env's: the PD law from "
          "recorded set points, the observation's reads) and against mj_step alone (recorded torques)")
    print(f"{'env':<32} {'env steps/s':>12} {'bare loop':>10} {'ratio':>7} {'mj_step only':>13} {'ratio':>7}")
    for env_id in ENV_IDS.values():
        env = gym.make(env_id, engine="mujoco").unwrapped
        recorded = record(env, args.steps)
        runs = [(bench_env.env_loop(env, args.steps), bare_loop(env, *recorded), bare_loop(env, *recorded, pd=False))
                for _ in range(args.repeats)]
        e, b, p = (float(np.median([r[i] for r in runs])) for i in range(3))
        ratio_bare = float(np.median([r[0] / r[1] for r in runs]))
        ratio_physics = float(np.median([r[0] / r[2] for r in runs]))
        print(f"{env_id:<32} {e:>12.0f} {b:>10.0f} {ratio_bare:>7.2f} {p:>13.0f} {ratio_physics:>7.2f}")
        env.close()

if __name__ == "__main__":
    main()
