"""env.step throughput with every randomisation and random pushes on, against the nominal env, in one run.

    python benchmarks/bench_world.py [--steps 2000] [--repeats 5]

Both envs run residual control with the zero action (the expert's law) from seeded resets, resetting
on a fall (untimed: ``env.step`` alone is timed), alternating every 100 steps (a shared machine's speed
drifts by more than the differences measured); medians of ``--repeats`` runs. Columns: "runs", the
lowest and highest of the runs' ratios; "episodes", nominal / varied episodes in the first run;
"contacts", the ground contact points a step (counted untimed), nominal / varied: the physics' cost
grows with them. Worlds: "everything": masses, centre-of-mass offsets, friction, motor strength, PD
gains, latency up to 2 steps, observation noise and a push every 0.5-1 s; "everything, walk unchanged":
the same mechanisms at sizes that leave the walk the nominal one (spreads, offsets and pushes of 1e-9;
the latency and the noise do not act on the walk under the zero action) — what the code costs, apart
from what a different walk costs the physics (the first episode's walk: the noise's draws move the
env's generator on, so a reset after a fall starts elsewhere; "episodes" shows whether one came); then
parts of it (the centre-of-mass offsets at 1e-9 m: their code alone), the slope and the heightfield
alone; and a second nominal env, the measurement's own spread.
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
TINY = 1e-9
"""A size that runs a mechanism's code and leaves the walk (and its contacts) the nominal one."""
WALK_UNCHANGED = dict(WORLD, mass_scale=(1 - TINY, 1 + TINY), com_offset=TINY, friction_scale=(1 - TINY, 1 + TINY),
                      motor_strength=(1 - TINY, 1.0), pd_gain_scale=(1 - TINY, 1 + TINY), push_dv=(TINY, 2 * TINY))
PARTS = {"everything": WORLD, "everything, walk unchanged": WALK_UNCHANGED,
         "pushes only": {k: v for k, v in WORLD.items() if k.startswith("push")},
         "no centre-of-mass offset": {k: v for k, v in WORLD.items() if k != "com_offset"},
         "centre-of-mass offset 1e-9 m": {"com_offset": TINY}, "centre-of-mass offset 5 mm": {"com_offset": 0.005},
         "slope 0.1 rad": {"slope_pitch": 0.1}, "rough ground 1 cm": {"roughness": 0.01},
         "nominal (a second env)": {}}


def contact_points(env) -> int:
    """The contact points of the env's last step: PyBullet's with the ground, or all of MuJoCo's (the
    robot's geoms collide with the ground only)."""
    sim = env.sim
    data = getattr(sim, "data", None)
    return int(data.ncon) if data is not None else len(sim.contacts())


class Stepper:
    """Times ``env.step`` with the zero action (the expert's law), in blocks; resets after a fall untimed."""

    def __init__(self, env):
        self.env, self.elapsed, self.steps, self.episodes, self.contacts = env, 0.0, 0, 1, 0
        self.action = np.zeros(env.action_space.shape, dtype=np.float32)
        env.reset(seed=0)

    def block(self, steps: int) -> None:
        env, action = self.env, self.action
        for _ in range(steps):
            start = time.perf_counter()
            _, _, term, _, _ = env.step(action)
            self.elapsed += time.perf_counter() - start
            self.contacts += contact_points(env)
            if term:
                env.reset()
                self.episodes += 1
        self.steps += steps


def ratio(nominal, varied, steps: int, block: int = 100) -> tuple:
    """(nominal steps/s, varied steps/s, their ratio, episodes, contact points a step) over ``steps``
    steps each, the two envs alternating every ``block`` steps so that the machine's drift (a shared VM's)
    falls on both alike."""
    a, b = Stepper(nominal), Stepper(varied)
    for _ in range(steps // block):
        a.block(block)
        b.block(block)
    rate_a, rate_b = a.steps / a.elapsed, b.steps / b.elapsed
    return (rate_a, rate_b, rate_b / rate_a, f"{a.episodes}/{b.episodes}",
            f"{a.contacts / a.steps:.2f}/{b.contacts / b.steps:.2f}")


def compare(nominal, varied, steps: int, repeats: int) -> tuple:
    """Medians over ``repeats`` of :func:`ratio`'s (nominal steps/s, varied steps/s, ratio), the first
    run's episodes and contact points a step, and the runs' lowest and highest ratio (their spread)."""
    runs = [ratio(nominal, varied, steps) for _ in range(repeats)]
    a, b, r = (float(np.median([run[i] for run in runs])) for i in (0, 1, 2))
    ratios = [run[2] for run in runs]
    return a, b, r, runs[0][3], runs[0][4], f"{min(ratios):.2f}-{max(ratios):.2f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    print(f"{'env':<32} {'world':<30} {'nominal steps/s':>16} {'varied steps/s':>15} {'ratio':>7} "
          f"{'runs':>10} {'episodes':>9} {'contacts':>11}")
    for env_id in ENV_IDS.values():
        nominal = gym.make(env_id).unwrapped
        for name, kwargs in PARTS.items():
            varied = gym.make(env_id, **kwargs).unwrapped
            a, b, r, episodes, contacts, spread = compare(nominal, varied, args.steps, args.repeats)
            print(f"{env_id:<32} {name:<30} {a:>16.0f} {b:>15.0f} {r:>7.2f} {spread:>10} {episodes:>9} "
                  f"{contacts:>11}")
            varied.close()
        nominal.close()


if __name__ == "__main__":
    main()
