"""Training throughput: PPO env steps/s with 2 subprocess envs against the env's own single-process
throughput (a bare env.step loop) and against PPO on one env in the process; PPO on the native vector
env against the 2 subprocess envs; the BC wall time.

    python benchmarks/bench_train.py [--steps 8192] [--robots 64]

Both PPO runs train the same configuration (SPEJBL, pd control, the pipeline's PPO settings) for the
same number of env steps. The env's single-process throughput: the same env stepped with the expert's
(tabulated) actions, no learning. BC: the pipeline's fit on its expert dataset (8 x 600 samples, 60
epochs). The vector env's run: the same configuration and network on MuJoCo's batch of ``--robots``
robots in this process (``ppo_batched``), rollouts of 128 steps a robot (the pipeline's 1024 a robot
would make one rollout of 65k steps) in minibatches of 2048 (few big ones: the learner scales with the
batch), measured over whole rollouts.
"""
from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

from dataclasses import replace  # noqa: E402

import torch  # noqa: E402

from train.config import load_config, with_engine  # noqa: E402
from train.data import Normalizer, collect, make_env  # noqa: E402
from train.learning import behaviour_cloning, make_vec_env, new_model  # noqa: E402


def ppo_rate(config, normalizer, n_envs, steps):
    vec = make_vec_env(config, normalizer, n_envs=n_envs)
    model = new_model(config, vec)
    model.learn(config.ppo_n_steps * n_envs)  # warm the subprocesses and the buffers up
    t0 = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    rate = steps / (time.perf_counter() - t0)
    vec.close()
    return rate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=8192)
    parser.add_argument("--robots", type=int, default=64, help="the vector env's robots")
    args = parser.parse_args()
    torch.set_num_threads(1)
    config = load_config("spejbl")
    t0 = time.perf_counter()
    data = collect(config, config.dataset_episodes, config.dataset_steps, config.dart_sigma, 0, log=lambda *a: None)
    collect_time = time.perf_counter() - t0
    normalizer = Normalizer.fit(data["obs"])
    vec = make_vec_env(config, normalizer, n_envs=1)
    model = new_model(config, vec)
    t0 = time.perf_counter()
    behaviour_cloning(model.policy, normalizer(data["obs"]), data["actions"], config.bc_epochs,
                      config.bc_batch_size, config.bc_learning_rate, 0, log=lambda *a: None)
    bc_time = time.perf_counter() - t0
    vec.close()
    env = make_env(config, normalizer)
    env.reset(seed=0)
    actions = data["executed"]
    t0 = time.perf_counter()
    for k in range(args.steps):
        _, _, term, trunc, _ = env.step(actions[k % len(actions)])
        if term or trunc:
            env.reset()
    env_rate = args.steps / (time.perf_counter() - t0)
    env.close()
    one = ppo_rate(config, normalizer, 1, args.steps)
    two = ppo_rate(config, normalizer, 2, args.steps)
    batched = replace(with_engine(config, "mujoco", args.robots), ppo_n_steps=128, ppo_batch_size=2048)
    rollout = 128 * args.robots
    vector = ppo_rate(batched, normalizer, args.robots, rollout * max(1, round(2 * args.steps / rollout)))
    print(f"expert dataset: {len(data['obs'])} samples in {collect_time:.1f} s")
    print(f"BC fit: {config.bc_epochs} epochs in {bc_time:.1f} s")
    print(f"env.step alone, one process: {env_rate:.0f} steps/s")
    print(f"PPO steps/s: 1 env in process {one:.0f}, 2 subprocess envs {two:.0f}")
    print(f"ratios: PPO 2 envs / env alone {two / env_rate:.2f}, PPO 2 envs / PPO 1 env {two / one:.2f}")
    print(f"PPO on the vector env of {args.robots} robots (MuJoCo, one process, minibatches of 2048): "
          f"{vector:.0f} steps/s, {vector / two:.2f} x the 2 subprocess envs")


if __name__ == "__main__":
    main()
