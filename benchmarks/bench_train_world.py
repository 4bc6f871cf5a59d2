"""PPO env steps/s in the randomised training world against the nominal world, in one run.

    python benchmarks/bench_train_world.py [--robot spejbl] [--steps 8192] [--repeats 3]

Both train the same configuration (the robot's, its PPO settings, 2 subprocess envs) on a fresh model
for the same number of env steps after a warm-up rollout; the randomised world is the config's
``[variants.randomised]`` (masses, friction, motor strength, PD gains, pushes). The two alternate
``--repeats`` times (a shared machine drifts); medians. Ratio = randomised / nominal.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402
import torch  # noqa: E402
from bench_train import ppo_rate  # noqa: E402

from train.config import load_config  # noqa: E402
from train.data import Normalizer, collect  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="spejbl")
    parser.add_argument("--steps", type=int, default=8192)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    torch.set_num_threads(1)
    nominal, varied = load_config(args.robot), load_config(args.robot, variant="randomised")
    data = collect(nominal, 2, 300, 0.0, 0, log=lambda *a: None)
    normalizer = Normalizer.fit(data["obs"])
    rates = {"nominal": [], "randomised": []}
    for _ in range(args.repeats):
        rates["nominal"].append(ppo_rate(nominal, normalizer, 2, args.steps))
        rates["randomised"].append(ppo_rate(varied, normalizer, 2, args.steps))
    a, b = (float(np.median(rates[k])) for k in ("nominal", "randomised"))
    print(f"{args.robot}: PPO steps/s, 2 subprocess envs, {args.steps} steps x {args.repeats}: nominal {a:.0f}, "
          f"randomised {b:.0f}, ratio {b / a:.2f}")


if __name__ == "__main__":
    main()
