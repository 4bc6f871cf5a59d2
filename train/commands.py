"""Speed-command tracking of a saved policy against its expert, at every commandable grid speed.

    python -m train.commands --policy runs/spejbl_library_residual_anchored/bc_dagger_ppo [--half-steps 8]
        [--tolerance 0.1] [--out runs/commands]

A policy trained on a library env (``planner = "library"``) walks each grid speed the env commands, one
constant command per episode, in the env of its own config; so does the planner's expert in the same
env (:func:`biped_envs.command_report.grid_table`, measured after the first two half steps). Writes
``<out>/<robot>_<policy>.md`` / ``.json``: per speed the measured speed and its error for both, whether
each fell, and whether the policy tracks every speed within ``--tolerance`` without a fall.
"""
from __future__ import annotations

import argparse
import json
import math
import os
from functools import partial
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

from biped_envs.command_report import expert_controller, grid_table  # noqa: E402

from .robustness import policy_controller  # noqa: E402


def policy_env_kwargs(config: dict) -> dict:
    """The library env keywords of a checkpoint's config (its control and task keywords)."""
    if config.get("planner") != "library":
        raise ValueError(f"the policy was trained on planner {config.get('planner')!r}: speed commands need "
                         "a policy of a library env (planner = \"library\")")
    return {"control": config["control"], **config.get("env_kwargs", {})}


def tracking(robot: str, policy, half_steps: int = 8, seed: int = 0, tolerance: float = 0.1) -> dict:
    """{"rows": [{speed, expert, policy: measured [m/s], errors, falls}], "tracks_every_speed": bool} of
    the checkpoint ``policy`` (path without suffix) and its expert at every commanded grid speed."""
    if not 0 < tolerance < 1:
        raise ValueError(f"tolerance must lie in (0, 1), got {tolerance!r}")
    from .learning import checkpoint_config, checkpoint_stem

    policy = checkpoint_stem(policy)
    config = checkpoint_config(policy)
    if config["robot"] != robot:
        raise ValueError(f"the policy {policy} is {config['robot']!r}'s, not {robot!r}'s")
    kwargs = policy_env_kwargs(config)
    tables = {name: grid_table(robot, half_steps, seed, controller=controller, **kwargs)
              for name, controller in (("expert", expert_controller),
                                       ("policy", partial(policy_controller, str(policy))))}
    rows = []
    for (v, e, n_e, fell_e, _), (w, p, n_p, fell_p, _) in zip(tables["expert"], tables["policy"]):
        if v != w:  # the same grid in the same order, by construction
            raise RuntimeError(f"the expert's and the policy's grids differ: {v} against {w} m/s")
        rows.append({"speed": v, "expert": e, "expert_error": e / v - 1, "expert_fell": fell_e, "policy": p,
                     "policy_error": p / v - 1, "policy_fell": fell_p, "half_steps": n_p})
    return {"robot": robot, "policy": str(policy), "half_steps": half_steps, "seed": seed, "tolerance": tolerance,
            "rows": rows, "tracks_every_speed": worst_error(rows, "policy") <= tolerance}


def worst_error(rows, who: str) -> float:
    """The worst |measured / commanded - 1| of ``who`` ("policy" or "expert") over :func:`tracking`'s
    ``rows``: inf after a fall, a non-finite speed, or no rows."""
    return max((math.inf if r[f"{who}_fell"] or not math.isfinite(r[f"{who}_error"]) else abs(r[f"{who}_error"])
                for r in rows), default=math.inf)


def markdown(result: dict) -> str:
    yes = {True: "yes", False: "no"}
    lines = [f"### {result['robot']}: speed commands, {Path(result['policy']).name} against the expert", "",
             f"One constant command per grid speed, seed {result['seed']}, measured over {result['half_steps']} "
             "half steps after the first two.", "",
             "| grid speed [m/s] | expert [m/s] | error | fell | policy [m/s] | error | fell |",
             "|---|---|---|---|---|---|---|"]
    lines += [f"| {r['speed']:.4f} | {r['expert']:.4f} | {r['expert_error']:+.1%} | {yes[r['expert_fell']]} | "
              f"{r['policy']:.4f} | {r['policy_error']:+.1%} | {yes[r['policy_fell']]} |" for r in result["rows"]]
    lines += ["", f"The policy tracks every grid speed within {result['tolerance']:.0%} without a fall: "
              f"{yes[result['tracks_every_speed']]}."]
    return "\n".join(lines)


def main(argv=None) -> None:
    from .config import checkpoint_argument

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--policy", required=True, type=checkpoint_argument,
                        help="a policy checkpoint of a library env (path without suffix)")
    parser.add_argument("--half-steps", type=int, default=8)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--tolerance", type=float, default=0.1, help="|measured / commanded - 1| allowed")
    parser.add_argument("--out", type=Path, default=Path("runs/commands"))
    args = parser.parse_args(argv)
    from .learning import checkpoint_config

    policy = args.policy
    robot = checkpoint_config(policy)["robot"]
    print(f"speed commands: {robot}, {policy}, every commanded grid speed, {args.half_steps} half steps", flush=True)
    result = tracking(robot, policy, args.half_steps, args.seed, args.tolerance)
    args.out.mkdir(parents=True, exist_ok=True)
    stem = args.out / f"{robot}_{policy.parent.name}_{policy.name}"
    stem.with_suffix(".json").write_text(json.dumps(result, indent=1))
    table = markdown(result)
    stem.with_suffix(".md").write_text(table + "\n")
    print(table)


if __name__ == "__main__":
    main()
