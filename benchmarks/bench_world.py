"""env.step throughput with every randomisation and random pushes on, against the nominal env, in one run.

    python benchmarks/bench_world.py [--steps 2000] [--repeats 5]

Both envs run residual control with the zero action (the expert's law) from seeded resets, resetting
on a fall (untimed: ``env.step`` alone is timed); medians of ``--repeats`` timed pairs; the episodes
column counts nominal / varied episodes in one run. "on": masses, centre-of-mass offsets, friction,
motor strength, PD gains, latency up to 2 steps, observation noise and a push every 0.5-1 s; then the
slope and the heightfield alone.
"""
from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import biped_envs  # noqa: E402,F401
from biped_envs.registry import ENV_IDS  # noqa: E402

WORLD = dict(mass_scale=(0.9, 1.1), com_offset=0.005, friction_scale=(0.8, 1.2), motor_strength=(0.9, 1.0),
             pd_gain_scale=(0.9, 1.1), action_latency=2, observation_noise={"joint_velocity": 0.01},
             push_interval=(0.5, 1.0), push_dv=(0.02, 0.05))
PARTS = {"everything": WORLD, "pushes only": {k: v for k, v in WORLD.items() if k.startswith("push")},
         "no centre-of-mass offset": {k: v for k, v in WORLD.items() if k != "com_offset"},
         "slope 0.1 rad": {"slope_pitch": 0.1}, "rough ground 1 cm": {"roughness": 0.01}}


def rate(env, steps):
    """Steps/s of ``env.step`` alone (resets after falls untimed) and the number of episodes."""
    env.reset(seed=0)
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    elapsed, episodes = 0.0, 1
    for _ in range(steps):
        start = time.perf_counter()
        _, _, term, _, _ = env.step(action)
        elapsed += time.perf_counter() - start
        if term:
            env.reset()
            episodes += 1
    return steps / elapsed, episodes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    print(f"{'env':<32} {'world':<26} {'nominal steps/s':>16} {'varied steps/s':>15} {'ratio':>7} "
          f"{'episodes':>9}")
    for env_id in ENV_IDS.values():
        nominal = gym.make(env_id).unwrapped
        for name, kwargs in PARTS.items():
            varied = gym.make(env_id, **kwargs).unwrapped
            pairs = [(rate(nominal, args.steps), rate(varied, args.steps)) for _ in range(args.repeats)]
            a, b = (float(np.median([p[i][0] for p in pairs])) for i in (0, 1))
            ratio = np.median([v[0] / n[0] for n, v in pairs])
            episodes = f"{pairs[0][0][1]}/{pairs[0][1][1]}"
            print(f"{env_id:<32} {name:<26} {a:>16.0f} {b:>15.0f} {ratio:>7.2f} {episodes:>9}")
            varied.close()
        nominal.close()


if __name__ == "__main__":
    main()
