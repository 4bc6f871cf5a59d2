"""Expert action computation against the env step, as a ratio: how much the expert slows a rollout.

    python benchmarks/bench_expert.py [--steps 1000]

For each env and control mode, one rollout driven by the expert; the time spent in ``expert.predict``
and in ``env.step`` are measured separately over the same steps (resets excluded), medians of
``--repeats`` rollouts. Slowdown =
(step + predict) / step; the expert issue requires <= 1.30. The expert's feed-forward (the planner's
inverse dynamics) is tabulated when the expert is made; its construction time is printed too.
"""
from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import biped_envs  # noqa: E402

IDS = ("biped_envs/SpejblWalk-v2", "biped_envs/Planar7Walk-v2", "biped_envs/DanyWalkerWalk-v2")


def measure(env_id, control, steps):
    env = gym.make(env_id, control=control, max_episode_steps=10 ** 6)
    t0 = time.perf_counter()
    expert = biped_envs.make_expert(env)
    build = time.perf_counter() - t0
    obs, _ = env.reset(seed=0)
    t_predict = t_step = 0.0
    for _ in range(steps):
        t0 = time.perf_counter()
        action, _ = expert.predict(obs, deterministic=True)
        t1 = time.perf_counter()
        obs, _, term, trunc, _ = env.step(action)
        t2 = time.perf_counter()
        t_predict += t1 - t0
        t_step += t2 - t1
        if term or trunc:
            obs, _ = env.reset()
    env.close()
    return t_predict / steps, t_step / steps, build


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=3, help="rollouts per row; the medians are printed")
    args = parser.parse_args()
    print(f"{'env':<32} {'control':<9} {'predict [us]':>13} {'step [us]':>10} {'slowdown':>9} {'build [ms]':>11}")
    for env_id in IDS:
        for control in ("residual", "pd", "torque"):
            p, s, b = (float(np.median(x)) for x in zip(*(measure(env_id, control, args.steps)
                                                           for _ in range(args.repeats))))
            print(f"{env_id:<32} {control:<9} {1e6 * p:>13.1f} {1e6 * s:>10.1f} {(p + s) / s:>9.3f} {1e3 * b:>11.1f}")


if __name__ == "__main__":
    main()
