"""The sweep's parallel efficiency: the same runs one after another (serial runner) and as tasks on a
local Ray of 2 CPUs, in one run.

    python benchmarks/bench_sweep.py [--runs 4] [--robot spejbl] [--n-envs 1]

Each run is a quick pipeline run (``--quick``: every stage shortened) of its own seed, in a fresh
temporary directory each time. Efficiency = serial wall time / (CPUs x Ray wall time): 1 when the two
CPUs are both busy all the time and nothing is shared. ``--n-envs``: PPO's envs per run (the configs
train on 2 subprocess envs; with 1 a run is one process, one CPU). The Ray start-up is timed apart.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from train.sweep import RunSpec, sweep  # noqa: E402


def wall_time(specs, runner) -> float:
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        statuses = sweep(specs, out, runner, say=lambda *a, **k: None)
        seconds = time.perf_counter() - t0
    failed = [s for s in statuses if s["state"] != "done"]
    if failed:
        raise RuntimeError(f"{len(failed)} runs failed: {failed[0].get('error')}")
    return seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=4)
    parser.add_argument("--robot", default="spejbl")
    parser.add_argument("--n-envs", type=int, default=1)
    args = parser.parse_args()
    specs = [RunSpec(args.robot, "optimal", seed, quick=True, overrides={"ppo_n_envs": args.n_envs})
             for seed in range(args.runs)]
    serial = wall_time(specs, None)
    from reference.optimal.parallel import RayRunner

    t0 = time.perf_counter()
    runner = RayRunner(num_cpus=2, verbose=False)
    startup = time.perf_counter() - t0
    parallel = wall_time(specs, runner)
    runner.shutdown()
    print(f"{args.runs} quick runs of {args.robot} (PPO on {args.n_envs} env(s) each)")
    print(f"serial: {serial:.1f} s ({serial / args.runs:.1f} s a run)")
    print(f"Ray, 2 CPUs: {parallel:.1f} s (+ {startup:.1f} s to start Ray)")
    print(f"speed-up {serial / parallel:.2f}, parallel efficiency {serial / (2 * parallel):.2f}")


if __name__ == "__main__":
    main()
