"""env.step throughput of a speed-command env (a gait library's ladder) against the one-gait env, in one run.

    python benchmarks/bench_commands.py [--steps 2000] [--repeats 5]

Both envs run residual control with the zero action (the expert's law) from seeded resets (untimed),
alternating every 100 steps (bench_world's Stepper); the library env walks a random speed schedule
(new commands every few half steps, through the transitions), the other its shipped optimal gait.
Ratio = library env steps/s / one-gait env steps/s: what following the commands costs.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent))

import gymnasium as gym  # noqa: E402
from bench_world import compare  # noqa: E402

import biped_envs  # noqa: E402,F401
from biped_envs.registry import ENV_IDS  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    print(f"{'env':<32} {'one gait steps/s':>17} {'library steps/s':>16} {'ratio':>7} {'episodes':>9}")
    for env_id in ENV_IDS.values():
        nominal = gym.make(env_id).unwrapped
        library = gym.make(env_id, planner="library").unwrapped
        a, b, r, episodes, *_ = compare(nominal, library, args.steps, args.repeats)
        print(f"{env_id:<32} {a:>17.0f} {b:>16.0f} {r:>7.2f} {episodes:>9}")
        library.close()
        nominal.close()


if __name__ == "__main__":
    main()
