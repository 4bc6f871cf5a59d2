"""A fair scratch baseline: a seeded random search of PPO-from-scratch hyperparameters, each trial a task
on Ray, resumable, one table and the best configuration.

    python -m train.tune --robot spejbl [--planner optimal] [--trials 8] [--timesteps 100000] [--seed 0]
                         [--quick] [--address auto] [--workers N] [--out runs/tune_spejbl_optimal]

PPO from scratch acts in the pipeline's scratch task (``TrainConfig.scratch_env_kwargs``: the ``pd``
action centred on the nominal pose, q_des = q_nominal + pd_scale a). Each trial draws its
hyperparameters from :data:`SEARCH_SPACE` (a generator seeded by ``--seed`` and the trial's index, so a
trial's draw does not depend on how many are asked), trains PPO from scratch for ``--timesteps`` env
steps with one env in its task (one CPU, one thread), and is scored by the pipeline's nominal
evaluation of its deterministic policy (``eval_episodes`` episodes of ``eval_steps`` control steps from
random phases): the objective is the mean return. Observations are normalised as in the pipeline, by
the statistics of the expert's dataset (collected once, before the trials).

Each trial has its own directory ``<out>/trial<k>/`` (``log.txt``, ``status.json``: ``done`` with its
draw, configuration, evaluation and learning curve, or ``failed`` with the error); started again, the
search skips the trials done with the same draw, budget and configuration.

The trials run as the search can afford, not as the pipeline runs: one env per trial (the pipeline's
PPO has ``ppo_n_envs``), ``--timesteps`` steps (100k by default against the pipeline's 300k), the
nominal world; they are scored on the pipeline's own evaluation episodes (seed + 500), which if anything
favours the baseline the search tunes. Then ``trials.csv``, ``tune.md`` (the trials by objective) and ``best.toml`` —
the best trial's ``scratch_ppo`` and ``scratch_env_kwargs``, the lines to put in
``train/configs/<robot>.toml`` — so that the pipeline's and the sweep's scratch runs use them.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import os
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .sweep import jsonable, read_status


@dataclass(frozen=True)
class Dimension:
    """One searched hyperparameter: ``kind`` "log" (log-uniform on [low, high]), "uniform" or "choice"
    (one of ``values``)."""

    kind: str
    low: float = 0.0
    high: float = 0.0
    values: tuple = ()

    def draw(self, rng):
        if self.kind == "log":
            return float(math.exp(rng.uniform(math.log(self.low), math.log(self.high))))
        if self.kind == "uniform":
            return float(rng.uniform(self.low, self.high))
        return self.values[int(rng.integers(len(self.values)))]

    def contains(self, value) -> bool:
        if self.kind == "choice":
            return value in self.values
        return self.low <= value <= self.high


SEARCH_SPACE = {
    "learning_rate": Dimension("log", 5e-5, 1e-3),   # Adam step
    "log_std_init": Dimension("uniform", -2.0, 0.0),  # initial log std of the Gaussian (action units)
    "clip_range": Dimension("choice", values=(0.1, 0.2, 0.3)),
    "n_epochs": Dimension("choice", values=(5, 10)),
    "gamma": Dimension("choice", values=(0.98, 0.99, 0.995)),
    "target_kl": Dimension("choice", values=("off", 0.02)),
    "pd_scale": Dimension("choice", values=(0.25, 0.5, 1.0)),  # [rad] the pd action's scale (the task's)
}
"""The searched dimensions. ``pd_scale`` is the task's (``scratch_env_kwargs``), the others PPO's
(``scratch_ppo``, :data:`train.learning.PPO_OVERRIDES`); SB3's defaults lie inside (3e-4, 0, 0.2, 10,
0.99, "off": no early stop) and the action scale's default (1 rad) too."""
TASK_KEYS = ("pd_scale",)


def draw_trial(seed: int, index: int, space=None) -> dict:
    """Trial ``index``'s hyperparameters: each dimension drawn, in the space's order, from a generator
    seeded by (seed, index)."""
    rng = np.random.default_rng([int(seed), int(index)])
    return {name: dim.draw(rng) for name, dim in (space or SEARCH_SPACE).items()}


def split_draw(draw: dict) -> tuple[dict, dict]:
    """(scratch_ppo, scratch_env_kwargs additions) of a draw."""
    return ({k: v for k, v in draw.items() if k not in TASK_KEYS},
            {k: v for k, v in draw.items() if k in TASK_KEYS})


def run_trial(spec: dict, directory: str) -> dict:
    """One trial as a task: PPO from scratch with its draw for ``spec["timesteps"]`` steps, then the
    nominal evaluation; its status written to ``directory`` and returned (an error is caught and
    reported as ``failed``)."""
    import torch

    from .config import TrainConfig
    from .data import Normalizer
    from .evaluate import evaluate
    from .learning import from_scratch, make_vec_env, new_model, student_function

    torch.set_num_threads(1)
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "status.json").unlink(missing_ok=True)
    started = time.perf_counter()
    with open(directory / "log.txt", "w") as log_file:
        def log(*parts, **_):
            print(*parts, file=log_file, flush=True)

        try:
            base = TrainConfig.from_dict(spec["config"])
            ppo, task = split_draw(spec["draw"])
            config = TrainConfig.from_dict({"ppo_timesteps": spec["timesteps"], "scratch_timesteps": spec["timesteps"],
                                            "ppo_n_envs": 1,
                                            "scratch_env_kwargs": {**base.scratch_env_kwargs, **task},
                                            "scratch_ppo": ppo}, base=base).scratch()
            normalizer = Normalizer(np.asarray(spec["normalizer"]["mean"]), np.asarray(spec["normalizer"]["std"]))
            log(f"trial {spec['index']}: {spec['draw']}")
            vec_env = make_vec_env(config, normalizer)
            try:
                model = new_model(config, vec_env, seed=base.seed + 7, **config.scratch_ppo)
                curve = from_scratch(model, config, log=log)
            finally:  # a failed trial leaves no simulator behind in a reused worker
                vec_env.close()
            result = evaluate(student_function(model.policy), config, normalizer, config.eval_episodes,
                              config.eval_steps, base.seed + 500)
            summary = result["summary"]
            status = {"state": "done", "objective": float(summary["return"]), "summary": summary,
                      "curve": [list(map(float, row)) for row in curve]}
            log(f"objective (mean evaluation return): {status['objective']:.1f}")
        except Exception as err:
            log(traceback.format_exc())
            status = {"state": "failed", "error": f"{type(err).__name__}: {err}"}
    status.update(index=spec["index"], draw=spec["draw"], timesteps=spec["timesteps"], config=spec["config"],
                  seconds=time.perf_counter() - started)
    (directory / "status.json").write_text(json.dumps(jsonable(status), indent=1))
    return status


def search(config, trials: int, timesteps: int, out, seed: int = 0, runner=None, say=print) -> list:
    """The search: every trial not done under ``out`` run on ``runner`` (default serial); returns the
    statuses of all trials in index order and writes ``trials.csv``, ``tune.md``, ``best.toml``."""
    from reference.optimal.library import SerialRunner

    from .data import Normalizer, collect

    if int(trials) != trials or trials < 1:
        raise ValueError(f"trials must be a positive integer, got {trials!r}")
    if int(timesteps) != timesteps or timesteps < 1:
        raise ValueError(f"timesteps must be a positive integer, got {timesteps!r}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    specs = [{"index": k, "draw": draw_trial(seed, k), "timesteps": int(timesteps), "config": config.to_dict()}
             for k in range(trials)]
    statuses, todo = {}, []
    for spec in specs:  # a trial is done if it finished with this draw, budget and configuration
        status = read_status(out / f"trial{spec['index']}")
        if status is not None and status.get("state") == "done" and \
                all(status.get(k) == jsonable(spec[k]) for k in ("draw", "timesteps", "config")):
            statuses[spec["index"]] = status
        else:
            todo.append(spec)
    say(f"tune: {trials} trials of {timesteps} PPO steps from scratch ({config.robot}, {config.planner}), "
        f"{len(statuses)} done already, {len(todo)} to run", flush=True)
    if todo:
        say("  the expert's dataset for the observation normaliser", flush=True)
        data = collect(config, config.dataset_episodes, config.dataset_steps, config.dart_sigma, config.seed,
                       log=lambda *a, **k: None)
        normalizer = Normalizer.fit(data["obs"])
        shared = {"normalizer": {"mean": normalizer.mean.tolist(), "std": normalizer.std.tolist()}}
        t0 = time.perf_counter()
        results = (runner or SerialRunner()).map(
            run_trial, [({**spec, **shared}, str(out / f"trial{spec['index']}")) for spec in todo])
        for spec, status in zip(todo, results):
            statuses[spec["index"]] = status
            say(f"  trial {spec['index']}: {status['state']} in {status['seconds']:.0f} s"
                + (f", objective {status['objective']:.1f}" if status["state"] == "done" else f" — {status['error']}"),
                flush=True)
        say(f"tune: {len(todo)} trials in {time.perf_counter() - t0:.0f} s", flush=True)
    ordered = [statuses[k] for k in range(trials)]
    write_results(ordered, config, out)
    return ordered


def best_trial(statuses) -> dict | None:
    """The finished trial of the highest objective (the lower index on a tie), None if none finished."""
    done = [s for s in statuses if s["state"] == "done"]
    return max(done, key=lambda s: (s["objective"], -s["index"])) if done else None


def write_results(statuses, config, out) -> None:
    out = Path(out)
    names = list(SEARCH_SPACE)
    metrics = ("return", "half steps", "falls per episode")
    with open(out / "trials.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["trial", "state", *names, "objective", *metrics, "seconds"])
        for s in statuses:
            summary = s.get("summary", {})
            writer.writerow([s["index"], s["state"], *[s["draw"][n] for n in names], s.get("objective", ""),
                             *[summary.get(m, "") for m in metrics], round(s["seconds"], 1)])
    ranked = sorted(statuses, key=lambda s: -s["objective"] if s["state"] == "done" else math.inf)
    lines = [f"# PPO from scratch: hyperparameter search ({config.robot}, {config.planner} gait)", "",
             f"`python -m train.tune --robot {config.robot} --planner {config.planner} --trials {len(statuses)} "
             f"--timesteps {statuses[0]['timesteps']}`: random search, one env per trial, the objective the "
             f"mean return of {config.eval_episodes} nominal evaluation episodes of {config.eval_steps} steps.", "",
             "| trial | " + " | ".join(names) + " | objective | half steps | falls / episode | seconds |",
             "|---" * (len(names) + 5) + "|"]
    for s in ranked:
        draw = " | ".join(_fmt(s["draw"][n]) for n in names)
        if s["state"] == "done":
            lines.append(f"| {s['index']} | {draw} | {s['objective']:.1f} | {s['summary']['half steps']:.1f} | "
                         f"{s['summary']['falls per episode']:.2f} | {s['seconds']:.0f} |")
        else:
            lines.append(f"| {s['index']} | {draw} | failed: {s['error']} | | | {s['seconds']:.0f} |")
    best = best_trial(statuses)
    if best is not None:
        ppo, task = split_draw(best["draw"])
        toml = ["# the best trial of `python -m train.tune` (" + f"trial {best['index']}, objective "
                f"{best['objective']:.1f}): PPO from scratch's settings", _toml_line("scratch_ppo", ppo),
                _toml_line("scratch_env_kwargs", {**config.scratch_env_kwargs, **task})]
        (out / "best.toml").write_text("\n".join(toml) + "\n")
        lines += ["", f"Best: trial {best['index']} (`best.toml`):", "", "```toml", *toml[1:], "```"]
    seconds = sum(s["seconds"] for s in statuses)
    lines += ["", f"compute: {seconds / 3600:.2f} CPU-hours (the trials' wall times summed)"]
    (out / "tune.md").write_text("\n".join(lines) + "\n")


def _fmt(value) -> str:
    return f"{value:.3g}" if isinstance(value, float) else str(value)


def _toml_value(value) -> str:
    """A TOML literal: bool, int, float, string, list (of these) or table; ValueError for anything else
    (TOML has no null)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        if not np.isfinite(value):
            raise ValueError(f"TOML has no {value!r}")
        return repr(float(value))
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + " }"
    raise ValueError(f"TOML has no value for {value!r} ({type(value).__name__})")


def _toml_line(name: str, values: dict) -> str:
    """``name = { key = value, ... }``."""
    return f"{name} = {_toml_value(dict(values))}"


def main(argv=None) -> None:
    from .config import load_config

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robot", default="spejbl")
    parser.add_argument("--planner", default="optimal")
    parser.add_argument("--trials", type=int, default=8)
    parser.add_argument("--timesteps", type=int, default=None,
                        help="PPO env steps per trial (default 100000; with --quick 2048)")
    parser.add_argument("--seed", type=int, default=0, help="seeds the draws (and the pipeline's seed)")
    parser.add_argument("--quick", action="store_true", help="the pipeline's --quick stages (a smoke test)")
    parser.add_argument("--address", default=None, help="an existing Ray cluster (default: a local Ray)")
    parser.add_argument("--workers", type=int, default=None,
                        help="CPUs of the local Ray (default: all); 1 runs serially without Ray")
    parser.add_argument("--out", type=Path, default=None, help="default runs/tune_<robot>_<planner>")
    args = parser.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    config = load_config(args.robot, quick=args.quick, planner=args.planner, seed=args.seed)
    out = args.out or Path("runs") / (f"tune_{args.robot}_{args.planner}" + ("_quick" if args.quick else ""))
    runner = None
    if not (args.workers == 1 and args.address is None):
        from reference.optimal.parallel import RayRunner

        runner = RayRunner(address=args.address, num_cpus=args.workers)
    timesteps = args.timesteps or (config.ppo_timesteps if args.quick else 100_000)
    search(config, args.trials, timesteps, out, args.seed, runner)
    print((Path(out) / "tune.md").read_text())


if __name__ == "__main__":
    main()
