"""The sim-to-sim table: every planner's expert, and saved policies, run on both physics engines.

    python -m train.sim_to_sim [--robots spejbl planar7 dany_walker] [--half-steps 20]
        [--policies runs/spejbl_optimal/bc_dagger_ppo runs/spejbl_optimal_mujoco/bc_dagger_ppo ...]
        [--out runs/sim_to_sim]

Each controller walks from the start of the cycle without reset noise (the expert report's runs,
:func:`biped_envs.expert_report.record`) for ``--half-steps`` half steps, once with ``engine="pybullet"``
and once with ``engine="mujoco"``; an expert in residual control, a policy in its checkpoint's own task
(its config's control mode and keywords; only the engine changes). Per run: half steps walked, the end
(fall or not), speed / the reference's, the share of steps with the CoP inside the support polygon,
J_r measured / planned (the torque cost per metre) and the mean normal force in single support,
measured / planned. Writes ``table.md`` / ``table.json``; prints progress.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

ENGINES = ("pybullet", "mujoco")
COLUMNS = ("controller", "trained in", "run in", "half steps", "falls", "speed / reference", "CoP inside [%]",
           "J_r measured / planned", "normal force measured / planned")


def row(controller: str, trained_in: str, engine: str, summary: dict) -> dict:
    """One table row from an expert-report summary."""
    return dict(zip(COLUMNS, (
        controller, trained_in, engine, round(summary["half steps"], 2), summary["falls"],
        summary["speed ratio"], summary["CoP inside [%]"],
        summary["J_r measured [N^2 m s]"] / summary["J_r planned [N^2 m s]"],
        summary["normal force SS measured [N]"] / summary["normal force SS planned [N]"])))


def expert_rows(robot: str, planner: str, half_steps: int) -> list:
    from biped_envs.expert_report import run_expert, summarise

    rows = []
    for engine in ENGINES:
        summary = summarise(run_expert(robot, planner, half_steps, progress=False, engine=engine))
        rows.append(row(f"{robot} / {planner} expert", "—", engine, summary))
        print(f"  {robot}/{planner} expert on {engine}: {summary['half steps']:.1f} half steps, "
              f"falls {summary['falls']}, speed x{summary['speed ratio']:.3f}", flush=True)
    return rows


def policy_rows(path: str, half_steps: int) -> list:
    import gymnasium as gym

    from biped_envs.expert_report import clean_start, record, summarise

    from .config import TrainConfig
    from .learning import checkpoint_config, checkpoint_stem
    from .robustness import policy_controller

    path = checkpoint_stem(path)
    config = TrainConfig.from_dict(checkpoint_config(path))
    trained_in = config.env_kwargs.get("engine", "pybullet")
    name = f"{config.robot} / {config.planner} {path.name} ({config.control} control)"
    rows = []
    for engine in ENGINES:
        env = gym.make(config.env_id, **{**config.env_kwargs, **clean_start(config.planner),
                                         "control": config.control, "engine": engine})
        summary = summarise(record(env, policy_controller(path, env), half_steps, progress=False))
        env.close()
        rows.append(row(name, trained_in, engine, summary))
        print(f"  {name} on {engine}: {summary['half steps']:.1f} half steps, falls {summary['falls']}", flush=True)
    return rows


def markdown(rows: list) -> str:
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for r in rows:
        lines.append("| " + " | ".join(f"{v:.3g}" if isinstance(v, float) else str(v) for v in r.values()) + " |")
    return "\n".join(lines)


def main(argv=None) -> None:
    from biped_envs.registry import ROBOT_ENVS

    from .config import checkpoint_argument

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=list(ROBOT_ENVS), choices=list(ROBOT_ENVS))
    parser.add_argument("--half-steps", type=int, default=20)
    parser.add_argument("--policies", nargs="*", default=[], type=checkpoint_argument,
                        help="checkpoints (the pipeline's, without .zip; checked before the experts walk)")
    parser.add_argument("--out", type=Path, default=Path("runs") / "sim_to_sim")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    for robot in args.robots:
        for planner in ROBOT_ENVS[robot].planners:
            rows += expert_rows(robot, planner, args.half_steps)
    for policy in args.policies:
        rows += policy_rows(policy, args.half_steps)
    table = markdown(rows)
    command = "python -m train.sim_to_sim " + " ".join(argv if argv is not None else sys.argv[1:])
    (args.out / "table.md").write_text(f"# Sim-to-sim\n\nCommand: `{command.strip()}`\n\n{table}\n")
    (args.out / "table.json").write_text(json.dumps(rows, indent=1))
    print(table)


if __name__ == "__main__":
    main()
