"""env.step throughput on MuJoCo against PyBullet, and the MuJoCo env against a bare MuJoCo loop, in one run.

    python benchmarks/bench_mujoco.py [--steps 2000] [--repeats 5]

1. engine ratio: each robot's env with ``engine="mujoco"`` against the same env on PyBullet — residual
   control with the zero action (the expert's law), seeded resets (untimed), alternating every 100
   steps (bench_world's Stepper). Ratio = MuJoCo steps/s / PyBullet steps/s.
2. overhead: the MuJoCo env against a bare loop doing the same substeps — ``data.ctrl`` written and
   ``mj_step`` called ``frame_skip`` times per control step, replaying the torques the env applied in
   a recorded episode from the same start, so both integrate the same states and contacts. Ratio = env
   steps/s / bare-loop control steps/s: what the task (reference, PD law, observation, reward) costs.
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

import gymnasium as gym  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from bench_world import ratio  # noqa: E402

import biped_envs  # noqa: E402,F401
from biped_envs.registry import ENV_IDS  # noqa: E402


def overhead(env, steps: int) -> tuple:
    """(env steps/s, bare-loop control steps/s, ratio) over one stretch of up to ``steps`` steps from a
    seeded reset (to a fall, if one comes first)."""
    sim, action = env.sim, np.zeros(env.action_space.shape, dtype=np.float32)
    recorded, step_pd = [], sim.step_pd

    def recording(bias, gains, external=None):
        taus = step_pd(bias, gains, external)
        recorded.append(taus.copy())
        return taus

    def run(count):
        env.reset(seed=0)
        for k in range(count):
            if env.step(action)[2]:
                return k + 1
        return count

    sim.step_pd = recording  # an untimed pass records every substep's torques
    count = run(steps)
    del sim.step_pd
    env.reset(seed=0)
    start = (sim.data.qpos.copy(), sim.data.qvel.copy())
    t0 = time.perf_counter()
    run(count)
    elapsed = time.perf_counter() - t0
    model, data = sim.model, mujoco.MjData(sim.model)
    data.qpos[:], data.qvel[:] = start
    mujoco.mj_forward(model, data)
    t0 = time.perf_counter()
    for taus in recorded:
        for tau in taus:
            data.ctrl[:] = tau
            mujoco.mj_step(model, data)
    bare = time.perf_counter() - t0
    env_rate, bare_rate = count / elapsed, len(recorded) / bare
    return env_rate, bare_rate, env_rate / bare_rate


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
        runs = [ratio(bullet, mj, args.steps) for _ in range(args.repeats)]
        a, b, r = (float(np.median([run[i] for run in runs])) for i in (0, 1, 2))
        print(f"{env_id:<32} {a:>17.0f} {b:>15.0f} {r:>7.2f} {runs[0][3]:>9}")
        bullet.close()
        mj.close()
    print("\n2. the MuJoCo env against a bare MuJoCo loop of the same substeps (mj_step, ctrl written)")
    print(f"{'env':<32} {'env steps/s':>12} {'bare loop steps/s':>18} {'ratio':>7}")
    for env_id in ENV_IDS.values():
        mj = gym.make(env_id, engine="mujoco").unwrapped
        runs = [overhead(mj, args.steps) for _ in range(args.repeats)]
        a, b, r = (float(np.median([run[i] for run in runs])) for i in (0, 1, 2))
        print(f"{env_id:<32} {a:>12.0f} {b:>18.0f} {r:>7.2f}")
        mj.close()


if __name__ == "__main__":
    main()
