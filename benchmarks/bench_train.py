"""Training throughput: PPO env steps/s with 2 subprocess envs against one env in the same process,
and the behaviour-cloning wall time.

    python benchmarks/bench_train.py [--steps 8192]

Both runs train the same configuration (SPEJBL, pd control, the pipeline's PPO settings) for the same
number of env steps; the ratio is (2-worker steps/s) / (single-process steps/s). BC: the pipeline's fit
on its expert dataset (8 x 600 samples, 60 epochs).
"""
from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import torch  # noqa: E402

from train.config import load_config  # noqa: E402
from train.data import Normalizer, collect  # noqa: E402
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
    one = ppo_rate(config, normalizer, 1, args.steps)
    two = ppo_rate(config, normalizer, 2, args.steps)
    print(f"expert dataset: {len(data['obs'])} samples in {collect_time:.1f} s")
    print(f"BC fit: {config.bc_epochs} epochs in {bc_time:.1f} s")
    print(f"PPO steps/s: 1 env in process {one:.0f}, 2 subprocess envs {two:.0f}, ratio {two / one:.2f}")


if __name__ == "__main__":
    main()
