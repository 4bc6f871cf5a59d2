"""The whole learning pipeline, top down: plan -> expert check -> dataset -> BC (+DAgger) -> PPO ->
evaluation report.

    python -m train.pipeline --robot spejbl --planner optimal [--quick] [--out runs]

Writes ``runs/<robot>_<planner>[_quick]/``: ``config.json``, ``dataset.npz`` (expert rollouts with
DART noise and metadata), checkpoints ``bc``, ``bc_dagger``, ``bc_dagger_ppo``, ``ppo_scratch`` (SB3
``.zip`` + normaliser + config), ``learning_curves.csv`` / ``.png``, ``evaluation.md`` / ``.csv``, CoP
and joint-tracking plots and a GIF of the fine-tuned policy, and ``timings.json``. Hyperparameters come
from ``train/configs/<robot>.toml``.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from reference.plotting import save_figure


def run(config, out: Path, log=print) -> dict:
    import torch

    from .data import Normalizer, collect, make_env, save_dataset
    from .evaluate import evaluate
    from .learning import (
        behaviour_cloning,
        finetune,
        imitation_logger,
        log_evaluation,
        make_vec_env,
        new_model,
        save_checkpoint,
        student_function,
    )
    from .world import scaled_world

    torch.set_num_threads(1)
    out.mkdir(parents=True, exist_ok=True)
    (out / "config.json").write_text(json.dumps(config.to_dict(), indent=1, sort_keys=True))
    timings, started = {}, time.perf_counter()
    tensorboard = out / "tensorboard" if config.tensorboard else None
    tb = imitation_logger(tensorboard / "imitation") if tensorboard is not None else None
    epochs = config.bc_epochs  # the imitation log's step: BC's epochs, then each DAgger round's

    def stage(name):
        timings[name] = time.perf_counter() - stage.t0
        stage.t0 = time.perf_counter()
        log(f"[{time.perf_counter() - started:6.0f} s] {name} done")
    stage.t0 = time.perf_counter()

    log(f"== plan: the {config.planner} gait of {config.robot}; training world: {config.variant} "
        f"{config.train_world or ''}")
    env = make_env(config)
    gait = env.unwrapped.gait
    log(f"  half period {gait.half_period:.3f} s, step {gait.step_length:.3f} m, speed {gait.speed:.3f} m/s")
    env.close()
    stage("plan")

    log("== expert check")
    expert_eval = evaluate(None, config, None, config.eval_episodes, config.eval_steps, config.seed + 500)
    summary = expert_eval["summary"]
    log(f"  expert: {summary['half steps']:.1f} half steps, falls {summary['falls per episode']:.2f}")
    log_evaluation(tb, "expert", summary, 0)
    stage("expert check")

    log("== dataset: expert rollouts with DART noise")
    data = collect(config, config.dataset_episodes, config.dataset_steps, config.dart_sigma, config.seed, log=log)
    save_dataset(out / "dataset.npz", data, {"robot": config.robot, "planner": config.planner,
                                            "control": config.control, "env_kwargs": config.env_kwargs,
                                            "train_world": config.train_world,
                                            "seed": config.seed, "dart_sigma": config.dart_sigma,
                                            "env_id": config.env_id})
    normalizer = Normalizer.fit(data["obs"])
    stage("dataset")

    log("== behaviour cloning into the PPO policy")
    # with a curriculum, PPO's envs start in its first world (the nominal spread), not the full one
    start = (replace(config, train_world=scaled_world(config.train_world, 0.0)) if config.curriculum_timesteps
             else config)
    vec_env = make_vec_env(start, normalizer)
    model = new_model(config, vec_env, tensorboard_log=tensorboard)
    obs_all, act_all = normalizer(data["obs"]), data["actions"]
    bc_started = time.perf_counter()
    behaviour_cloning(model.policy, obs_all, act_all, config.bc_epochs, config.bc_batch_size,
                      config.bc_learning_rate, config.seed, log=log, logger=tb)
    timings["bc fit"] = time.perf_counter() - bc_started
    save_checkpoint(model, normalizer, config, out / "bc")
    bc_eval = evaluate(student_function(model.policy), config, normalizer, config.eval_episodes, config.eval_steps,
                       config.seed + 500)
    log_evaluation(tb, "BC", bc_eval["summary"], epochs)
    stage("bc")

    for r in range(config.dagger_rounds):
        log(f"== DAgger round {r + 1}/{config.dagger_rounds}: the student drives, the expert relabels")
        visited = collect(config, 1, config.dagger_steps, 0.0, config.seed + 10_000 * (r + 1),
                          student=student_function(model.policy), normalizer=normalizer, log=log)
        obs_all = np.concatenate([obs_all, normalizer(visited["obs"])])
        act_all = np.concatenate([act_all, visited["actions"]])
        behaviour_cloning(model.policy, obs_all, act_all, config.bc_epochs, config.bc_batch_size,
                          config.bc_learning_rate, config.seed + r + 1, log=log, logger=tb,
                          first_step=(r + 1) * epochs)
    save_checkpoint(model, normalizer, config, out / "bc_dagger")
    dagger_eval = evaluate(student_function(model.policy), config, normalizer, config.eval_episodes,
                           config.eval_steps, config.seed + 500)
    log_evaluation(tb, "BC+DAgger", dagger_eval["summary"], (config.dagger_rounds + 1) * epochs)
    stage("dagger")

    log("== PPO fine-tuning from the cloned policy (critic warm-up first)")
    ppo_started = time.perf_counter()
    finetune_curve = finetune(model, config, log=log)
    timings["ppo fine-tuning steps/s"] = config.ppo_timesteps / (time.perf_counter() - ppo_started)
    save_checkpoint(model, normalizer, config, out / "bc_dagger_ppo")
    ppo_eval = evaluate(student_function(model.policy), config, normalizer, config.eval_episodes, config.eval_steps,
                        config.seed + 500, frames=150)
    log_evaluation(tb, "BC+DAgger+PPO", ppo_eval["summary"], (config.dagger_rounds + 1) * epochs)
    vec_env.close()
    stage("ppo fine-tuning")

    results = {"expert": expert_eval, "BC": bc_eval, "BC+DAgger": dagger_eval, "BC+DAgger+PPO": ppo_eval}
    curves = {"BC+DAgger+PPO": finetune_curve}
    if config.scratch_timesteps == 0:
        log("== PPO from scratch: skipped (scratch_timesteps = 0)")
    else:
        scratch_eval, curves["PPO scratch"] = _scratch_stage(config, normalizer, tensorboard, tb, epochs, out, log)
        results["PPO scratch"] = scratch_eval
        stage("ppo from scratch")
    if on_mujoco(config):
        log("== every policy on PyBullet, zero-shot (trained on MuJoCo)")
        results.update(checkpoint_evaluations(on_pybullet(config), out, log, suffix=ZERO_SHOT))
        stage("zero-shot on PyBullet")
    if tb is not None:
        tb.close()
    write_report(out, config, results, curves)
    stage("report")
    timings["total"] = time.perf_counter() - started
    (out / "timings.json").write_text(json.dumps(timings, indent=1))
    log(f"== done in {timings['total']:.0f} s: {out}")
    return {name: r["summary"] for name, r in results.items()}


def _scratch_stage(config, normalizer, tensorboard, tb, epochs, out, log):
    """PPO from scratch in its task (``scratch_env_kwargs``) with its settings (``scratch_ppo``); its
    checkpoint saved, its evaluation and learning curve returned."""
    from .evaluate import evaluate
    from .learning import from_scratch, log_evaluation, make_vec_env, new_model, save_checkpoint, student_function

    log(f"== PPO from scratch, {config.scratch_budget} steps "
        f"({config.scratch_env_kwargs or 'the same task'}, {config.scratch_ppo})")
    scratch_config = config.scratch()
    vec_env = make_vec_env(scratch_config, normalizer)
    scratch = new_model(scratch_config, vec_env, seed=config.seed + 7, tensorboard_log=tensorboard,
                        **config.scratch_ppo)
    scratch_curve = from_scratch(scratch, scratch_config, log=log)
    save_checkpoint(scratch, normalizer, scratch_config, out / "ppo_scratch")
    scratch_eval = evaluate(student_function(scratch.policy), scratch_config, normalizer, config.eval_episodes,
                            config.eval_steps, config.seed + 500)
    log_evaluation(tb, "PPO_scratch", scratch_eval["summary"], (config.dagger_rounds + 1) * epochs)
    vec_env.close()
    return scratch_eval, scratch_curve


def report_only(config, out: Path, log=print) -> dict:
    """Re-evaluate the checkpoints of a finished run (BC, BC + DAgger, BC + DAgger + PPO and, unless the
    stage was skipped, PPO from scratch) and the expert, and rewrite its report (the learning curves are
    read back from ``learning_curves.csv``)."""
    import torch

    from .config import TrainConfig

    torch.set_num_threads(1)
    saved = json.loads((out / "config.json").read_text())
    if saved != config.to_dict():
        log("  the run was made with its own config.json, which differs from the current one: evaluating under it")
        config = TrainConfig.from_dict(saved, base=config)
    results = checkpoint_evaluations(config, out, log)
    if on_mujoco(config):
        results.update(checkpoint_evaluations(on_pybullet(config), out, log, suffix=ZERO_SHOT))
    write_report(out, config, results, read_learning_curves(out / "learning_curves.csv"))
    return {name: r["summary"] for name, r in results.items()}


ZERO_SHOT = " (PyBullet, zero-shot)"
"""The suffix of a report row evaluated on PyBullet from a run trained on MuJoCo."""


def on_mujoco(config) -> bool:
    """The run's envs are MuJoCo's (then its policies are evaluated zero-shot on PyBullet too)."""
    return config.env_kwargs.get("engine") == "mujoco"


def on_pybullet(config):
    """The config's task on PyBullet, the mission's engine (the same keywords, PPO unbatched)."""
    return replace(config, env_kwargs={**config.env_kwargs, "engine": "pybullet"}, ppo_batched=False)


def checkpoint_evaluations(config, out: Path, log=print, suffix: str = "") -> dict:
    """The expert and every checkpoint of a run (BC, BC + DAgger, BC + DAgger + PPO and, unless the stage
    was skipped, PPO from scratch) evaluated in ``config``'s task, each row named with ``suffix``."""
    from .data import Normalizer, make_env
    from .evaluate import evaluate
    from .learning import load_checkpoint, student_function

    results = {"expert" + suffix: evaluate(None, config, None, config.eval_episodes, config.eval_steps,
                                           config.seed + 500)}
    for name, file in (("BC", "bc"), ("BC+DAgger", "bc_dagger"), ("BC+DAgger+PPO", "bc_dagger_ppo"),
                       ("PPO scratch", "ppo_scratch")):
        if file == "ppo_scratch" and config.scratch_timesteps == 0:
            continue
        task = config.scratch() if file == "ppo_scratch" else config
        probe = make_env(task, Normalizer.load((out / file).with_suffix(".normalizer.npz")))
        model, normalizer = load_checkpoint(out / file, probe)  # checks the spaces
        probe.close()
        frames = 150 if name == "BC+DAgger+PPO" and not suffix else 0
        results[name + suffix] = evaluate(student_function(model.policy), task, normalizer, config.eval_episodes,
                                          config.eval_steps, config.seed + 500, frames=frames)
        log(f"  evaluated {name + suffix}")
    return results


def anchor_kl_second_half(rows) -> float:
    """The mean anchor KL [nat] of a fine-tuning curve's rows (:func:`read_learning_curves`') over the
    second half of its steps — where the policy has settled — or nan when no row there has one."""
    if not rows:
        return float("nan")
    last = rows[-1][0]
    values = [row[3] for row in rows if len(row) > 3 and row[0] >= last / 2 and np.isfinite(row[3])]
    return float(np.mean(values)) if values else float("nan")


def read_learning_curves(path) -> dict:
    """{run name: [(timesteps, episode return, episode length, anchor KL [nat], wall time [s]), ...]} of a
    ``learning_curves.csv`` (:func:`write_report`'s; a file of before the KL or the wall-time column has
    rows of three or four)."""
    curves = {}
    with open(path) as f:
        for row in list(csv.reader(f))[1:]:
            curves.setdefault(row[0], []).append(tuple(float(v) for v in row[1:]))
    return curves


def write_learning_curves(path, curves: dict) -> None:
    """``learning_curves.csv``: a row per rollout of each run in ``curves`` ({run name: rows of
    (timesteps, episode return, episode length[, anchor KL [nat][, wall time [s]]])}), the KL nan where no
    anchor acted (:func:`train.learning.finetune`), the wall time since the stage began (nan if unknown)."""
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["run", "timesteps", "episode return", "episode length", "anchor KL [nat]", "wall time [s]"])
        for name, rows in curves.items():
            for row in rows:
                writer.writerow([name, *row, *[float("nan")] * (5 - len(row))])


def write_report(out: Path, config, results: dict, curves: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = list(next(iter(results.values()))["summary"].keys())
    with open(out / "evaluation.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["policy"] + keys)
        for name, r in results.items():
            writer.writerow([name] + [r["summary"][k] for k in keys])
    lines = [f"# Evaluation: {config.robot} / {config.planner}, {config.control} control",
             "", f"{config.eval_episodes} episodes of up to {config.eval_steps} control steps each, deterministic "
             f"actions; PPO budget {config.ppo_timesteps} steps"
             + ("" if config.scratch_timesteps is None else f" (from scratch: {config.scratch_timesteps})") + ".", "",
             "| policy | " + " | ".join(keys) + " |", "|---|" + "---|" * len(keys)]
    for name, r in results.items():
        # an undefined figure (J_r of a policy that did not walk) is a dash, not nan
        cells = ("—" if np.isnan(r["summary"][k]) else f"{r['summary'][k]:.4g}" for k in keys)
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    (out / "evaluation.md").write_text("\n".join(lines) + "\n")

    write_learning_curves(out / "learning_curves.csv", curves)
    fig, ax = plt.subplots(figsize=(7, 4))
    for name, rows in curves.items():
        if rows:
            rows = np.array(rows, dtype=float)
            ax.plot(rows[:, 0], rows[:, 1], label=name)
    ax.set(xlabel="environment steps", ylabel="mean episode return (training)",
           title=f"{config.robot}: learning curves")
    ax.legend()
    save_figure(fig, out / "learning_curves.png", 90)

    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for name, r in results.items():
        tr = r["trace"]
        if tr is None or len(tr["times"]) == 0:
            continue
        ax[0].plot(tr["times"], 1e3 * np.sqrt(np.mean((tr["q"] - tr["q_ref"]) ** 2, axis=1)), lw=1, label=name)
        ax[1].plot(tr["times"], 1e3 * tr["cop_in_sole"][:, 0], ".", ms=1.5, label=name)
    reference = results["expert"]["trace"]  # every policy starts from the same seeded phase
    ax[1].plot(reference["times"], 1e3 * reference["cop_planned_in_sole"][:, 0], "k-", lw=0.8, label="planned")
    ax[1].set_xlim(reference["times"][0], reference["times"][0] + 3.0)
    ax[0].set(xlabel="t [s]", ylabel="joint rms tracking error [mrad]", title="joint tracking")
    ax[1].set(xlabel="t [s]", ylabel="CoP forward in the stance sole [mm] (toe 0)",
              title="CoP in the sole, single support (first 3 s)")
    ax[0].legend(fontsize=7)
    save_figure(fig, out / "tracking_and_cop.png", 90)

    frames = results["BC+DAgger+PPO"]["trace"]["frames"]
    if frames:
        from PIL import Image

        images = [Image.fromarray(f) for f in frames[::2]]
        images[0].save(out / "bc_dagger_ppo.gif", save_all=True, append_images=images[1:], duration=40, loop=0)


def main(argv=None) -> None:
    from .config import engine_suffix, load_config, with_engine

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="spejbl")
    parser.add_argument("--planner", default="optimal")
    parser.add_argument("--quick", action="store_true", help="a smoke test of every stage (< 2 minutes)")
    parser.add_argument("--out", default="runs", help="parent folder of the run")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--progress-bar", action="store_true", help="SB3's progress bar on the PPO stages")
    parser.add_argument("--variant", default="nominal",
                        help="the training world: nominal, or a [variants.<name>] of the robot's config (randomised)")
    parser.add_argument("--report-only", action="store_true",
                        help="re-evaluate the checkpoints of a finished run and rewrite its report")
    parser.add_argument("--engine", choices=("pybullet", "mujoco"), default=None,
                        help="the physics engine of every stage's envs (default: the config's, PyBullet)")
    parser.add_argument("--batched", type=int, default=None, metavar="N",
                        help="PPO on the native vector env of N robots in one process (MuJoCo's batch; with "
                             "--engine mujoco), instead of the config's subprocess envs")
    args = parser.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    try:
        config = load_config(args.robot, quick=args.quick, variant=args.variant, planner=args.planner, seed=args.seed,
                             progress_bar=args.progress_bar)
        config = with_engine(config, args.engine, args.batched)
    except ValueError as error:
        parser.error(str(error))
    name = (f"{config.robot}_{config.planner}" + ("" if args.variant == "nominal" else f"_{args.variant}")
            + engine_suffix(args.engine, args.batched) + ("_quick" if args.quick else ""))
    summaries = (report_only if args.report_only else run)(config, Path(args.out) / name)
    print((Path(args.out) / name / "evaluation.md").read_text())
    del summaries


if __name__ == "__main__":
    main()
