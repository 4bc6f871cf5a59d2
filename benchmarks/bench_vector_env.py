"""The native vector env's throughput against a bare batched MuJoCo loop and the single envs, in one run.

    python benchmarks/bench_vector_env.py [--robot spejbl] [--sizes 1 8 32 64 128] [--steps 200] [--repeats 3]

Rates are robot control steps per second, residual control with the zero action (the expert's law),
each the median over ``--repeats`` runs of ``--steps`` control steps from the seed-0 reset, the options
alternating within a repeat (so a busy machine slows them alike):

* vector env: ``gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")``'s ``step``
  (autoreset included);
* bare batched loop: the same MuJoCo batch (biped_envs.mujoco_batch.MujocoBatch, the same threads)
  doing the same substeps from the same start — per substep the batched PD clip(bias - G [q; qd]) and
  one ``Batch.step``, the bias and gains the env gave it replayed —, without the task (reference,
  observation, reward, termination, resets) or the reads: ``vec / bare`` is what the task costs;
* single MuJoCo env and single PyBullet env: ``gym.make(id, engine=...)``'s ``step`` (resets untimed).

Memory per robot: the process's resident set after making the largest vector env and stepping it 10
times, less before, over its robots.
"""
from __future__ import annotations

import argparse
import os
import resource
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import biped_envs  # noqa: E402,F401
from biped_envs.registry import ENV_IDS  # noqa: E402


def timed(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


class Episodes:
    """A vector env of ``count`` robots walking ``steps`` control steps from its seed-0 reset, and the same
    substeps replayed on its batch alone: the PD bias and gains the env gave each substep, recorded once,
    from the same start state (the same motion, bit for bit: the same contacts and solver work)."""

    def __init__(self, env_id: str, count: int, steps: int):
        self.vec = gym.make_vec(env_id, num_envs=count, vectorization_mode="vector_entry_point")
        self.env, self.count, self.steps = self.vec.unwrapped, count, steps
        self.actions = np.zeros(self.vec.action_space.shape, dtype=np.float32)
        physics = self.env.physics
        self.vec.reset(seed=0)
        self.start = physics.batch.state.copy()
        self.calls, step_pd = [], physics.step_pd

        def recording(bias, gains, external=None):
            self.calls.append((bias.copy(), None if gains is None else gains.copy()))
            return step_pd(bias, gains, external)

        physics.step_pd = recording
        for _ in range(steps):
            self.vec.step(self.actions)
        del physics.step_pd

    def run_env(self) -> float:
        """Robot control steps/s of the vector env's ``step`` over the episodes (the reset untimed)."""
        self.vec.reset(seed=0)
        return self.steps * self.count / timed(lambda: [self.vec.step(self.actions) for _ in range(self.steps)])

    def run_bare(self) -> float:
        """Robot control steps/s of the batch replaying the recorded substeps (the start restored untimed)."""
        physics = self.env.physics
        physics.batch.state[:] = self.start
        physics.batch.forward()
        return self.steps * self.count / timed(lambda: [physics.step_pd(b, g) for b, g in self.calls])


def single_rate(env_id: str, engine: str, steps: int) -> float:
    """Steps/s of one env's ``step`` walking ``steps`` control steps from its seed-0 reset (resets untimed)."""
    env = gym.make(env_id, engine=engine)
    env.reset(seed=0)
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    elapsed, done = 0.0, 0
    while done < steps:
        start = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(action)
        elapsed += time.perf_counter() - start
        done += 1
        if terminated or truncated:
            env.reset()
    env.close()
    return steps / elapsed


def resident_mb() -> float:
    """The process's resident set now [MB]."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2 ** 20


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robot", default="spejbl", choices=sorted(ENV_IDS))
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 8, 32, 64, 128])
    parser.add_argument("--steps", type=int, default=200, help="control steps of each timed episode")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    env_id = ENV_IDS[args.robot]
    largest = max(args.sizes)
    before = resident_mb()
    vec = Episodes(env_id, largest, 10).vec
    growth = (resident_mb() - before) / largest
    vec.close()
    rows = []
    for count in args.sizes:
        episodes = Episodes(env_id, count, args.steps)
        measured = {"vec": [], "bare": [], "mujoco": [], "pybullet": []}
        for _ in range(args.repeats):
            measured["vec"].append(episodes.run_env())
            measured["bare"].append(episodes.run_bare())
            for engine in ("mujoco", "pybullet"):
                measured[engine].append(single_rate(env_id, engine, args.steps))
        rows.append((count, {k: float(np.median(v)) for k, v in measured.items()}))
        episodes.vec.close()
    print(f"{args.robot}: robot control steps/s (medians of {args.repeats} runs of {args.steps} control steps), "
          f"one process, {os.cpu_count()} cores")
    print("| N | vector env | bare batched loop | vec / bare | vec / single MuJoCo | vec / single PyBullet |")
    print("|---|---|---|---|---|---|")
    for count, r in rows:
        print(f"| {count} | {r['vec']:.0f} | {r['bare']:.0f} | {r['vec'] / r['bare']:.2f} | "
              f"{r['vec'] / r['mujoco']:.2f} | {r['vec'] / r['pybullet']:.2f} |")
    singles = {engine: float(np.median([r[engine] for _, r in rows])) for engine in ("mujoco", "pybullet")}
    print(f"single envs: MuJoCo {singles['mujoco']:.0f}, PyBullet {singles['pybullet']:.0f} steps/s")
    print(f"memory: {growth:.2f} MB per robot (resident set of a vector env of {largest} robots)")


if __name__ == "__main__":
    main()
