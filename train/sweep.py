"""Sweeps of the learning pipeline: every (robot, planner, training world, seed) one task on Ray,
resumable, one report.

    python -m train.sweep --robots all --seeds 5 [--planners optimal] [--variants nominal,randomised]
                          [--quick] [--address auto] [--workers N] [--out runs/sweep]

Each run is :func:`train.pipeline.run` of its robot's config (``train/configs/<robot>.toml``) with its
planner, training world (``nominal``, or a ``[variants.<name>]`` table: ``randomised``) and seed, in its
own directory ``<out>/<robot>_<planner>_<variant>_seed<k>[_quick]/`` — self-contained:
config, dataset, checkpoints, evaluation, TensorBoard events, ``log.txt`` (its progress lines) and
``status.json`` (``done`` with its evaluation summaries, wall time and, if anchored, the fine-tuning's
mean KL to its clone over its second half; or ``failed`` with the error).
A run whose status is ``done`` is skipped when the sweep is started again (a ``ValueError`` if it was made
with other settings than those asked, before anything runs); any other — failed, or
killed before it finished (no status) — is run again from its start. A run that raises is reported
with its error and the others go on.

The runs are tasks of a runner (:class:`reference.optimal.library.SerialRunner`, ``--workers 1``, or
:class:`reference.optimal.parallel.RayRunner`: a local Ray on the machine's cores by default, or the
cluster at ``--address``), one CPU and one thread each, with a progress line as each ends. Then
``report.md`` / ``report.json`` aggregate every policy's metrics over the seeds of each (robot,
planner): interquartile mean and 95 % bootstrap interval (:mod:`train.statistics`).
"""
from __future__ import annotations

import argparse
import json
import os
import time
import traceback
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .config import PUSH_SCAN_HELP, comma_floats, json_object
from .statistics import aggregate

METRICS = ("return", "half steps", "speed / planned", "falls per episode", "J_r [N^2 m s]", "ZMP margin min [mm]",
           "joint rms error [rad]")
"""The evaluation entries the report aggregates (:func:`train.evaluate.evaluate`'s summary)."""


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep."""

    robot: str
    planner: str
    seed: int
    quick: bool = False
    variant: str = "nominal"
    """The training world (:func:`train.config.load_config`'s variant)."""
    overrides: dict = field(default_factory=dict)
    """Further TrainConfig fields (e.g. a shorter budget)."""
    engine: str | None = None
    """Every stage's physics engine (None: the config's; :func:`train.config.with_engine`)."""
    batched: int | None = None
    """PPO on the native vector env of this many robots (None: the config's subprocess envs)."""
    panel: dict | None = None
    """The robustness panel after training (:class:`biped_envs.robustness.PanelSettings` fields; {}: its
    defaults; None: none) for the fine-tuned policy, and for the expert in seed 0's run (the expert and
    the panel's trials are the same in every seed's run)."""

    @property
    def name(self) -> str:
        from .config import engine_suffix

        return (f"{self.robot}_{self.planner}_{self.variant}" + engine_suffix(self.engine, self.batched)
                + f"_seed{self.seed}" + ("_quick" if self.quick else ""))

    def config(self):
        """The run's :class:`~train.config.TrainConfig` (ValueError or TypeError on a bad one)."""
        from .config import load_config, with_engine

        config = load_config(self.robot, quick=self.quick, variant=self.variant, planner=self.planner, seed=self.seed,
                             **self.overrides)
        return with_engine(config, self.engine, self.batched)


def read_status(directory) -> dict | None:
    """A run directory's ``status.json``, or None (never run, or killed before it finished)."""
    path = Path(directory) / "status.json"
    return json.loads(path.read_text()) if path.is_file() else None


def run_one(spec: dict, directory: str) -> dict:
    """A run as a task: the pipeline in ``directory``, its status written there and returned; whatever it
    raises is caught and reported (``failed`` with the error and its traceback)."""
    import torch

    from .pipeline import anchor_kl_second_half, read_learning_curves, run

    torch.set_num_threads(1)
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "status.json").unlink(missing_ok=True)
    started, began = time.perf_counter(), time.time()
    with open(directory / "log.txt", "w") as log_file:
        def log(*parts, **_):
            print(*parts, file=log_file, flush=True)

        try:
            config = RunSpec(**spec).config()
            summaries = run(config, directory, log=log)
            status = {"state": "done", "summaries": summaries}
            kl = anchor_kl_second_half(read_learning_curves(directory / "learning_curves.csv").get("BC+DAgger+PPO", []))
            if np.isfinite(kl):  # an anchored fine-tuning: how far it moved from the clone
                status["anchor KL [nat]"] = kl
            if spec.get("panel") is not None:
                status["panels"] = run_panels(config, directory, spec["panel"], spec["seed"] == 0, log)
        except Exception as err:  # reported, never lost: the other runs go on
            log(traceback.format_exc())
            status = {"state": "failed", "error": f"{type(err).__name__}: {err}"}
    status.update(spec=spec, seconds=time.perf_counter() - started, began=began, ended=time.time())
    (directory / "status.json").write_text(json.dumps(jsonable(status), indent=1))
    return status


PYBULLET = "_pybullet"
"""The suffix of a MuJoCo run's panels measured on PyBullet, zero-shot (``panel_<controller>_pybullet.json``)."""
PANEL_POLICIES = ("bc_dagger_ppo",)
"""The checkpoints of a run whose robustness panel the sweep measures (beside the expert's)."""
CLONE_POLICIES = ("bc", "bc_dagger")
"""The pipeline's checkpoints before PPO (:mod:`train.pipeline`), in the order it makes them: their
panels are :mod:`train.panel_stages`'s."""


def run_panels(config, directory, settings: dict, with_expert: bool, log=print) -> dict:
    """The robustness panel (:mod:`biped_envs.robustness`, in this process) of the run's fine-tuned policy
    and, ``with_expert``, of the planner's expert, in the nominal task; each written to
    ``panel_<controller>.json``; returns {controller: :func:`panel_metrics`}. A run on MuJoCo measures each
    on PyBullet too, zero-shot (``panel_<controller>_pybullet.json``, controller ``<name>_pybullet``). On a
    library env (speed commands) each also walks every commanded grid speed (:func:`train.commands.tracking`, written to
    ``commands.json``): its worst speed error and whether it tracks them all (:func:`command_metrics`)."""
    from functools import partial

    from biped_envs.robustness import Panel, PanelSettings, expert_controller

    from .robustness import policy_controller

    panel_settings = PanelSettings.from_dict(settings)
    base = config.task_kwargs
    controllers = {name: partial(policy_controller, str(Path(directory) / name)) for name in PANEL_POLICIES}
    if with_expert:
        controllers = {"expert": expert_controller, **controllers}
    out = {}
    # a run on MuJoCo: the same panels on PyBullet too, the mission's engine, zero-shot
    engines = [("", base)] + ([(PYBULLET, {**base, "engine": "pybullet"})] if base.get("engine") == "mujoco" else [])
    for suffix, kwargs in engines:
        for name, factory in controllers.items():
            log(f"== robustness panel: {name}{suffix}")
            result = Panel(config.env_id, kwargs, factory, panel_settings, workers=1, log=log).run()
            (Path(directory) / f"panel_{name}{suffix}.json").write_text(json.dumps(jsonable(result), indent=1,
                                                                                   default=str))
            out[name + suffix] = panel_metrics(result)
    if config.planner == "library":
        from .commands import tracking

        log("== speed commands: every commanded grid speed")
        result = tracking(config.robot, Path(directory) / PANEL_POLICIES[0])
        (Path(directory) / "commands.json").write_text(json.dumps(jsonable(result), indent=1))
        for name in out:
            out[name].update(command_metrics(result, "policy" if name in PANEL_POLICIES else "expert"))
    return out


def command_metrics(result: dict, who: str) -> dict:
    """Of :func:`train.commands.tracking`'s result, for ``who`` ("policy" or "expert"): the worst
    |measured / commanded - 1| over the grid speeds (inf after a fall) and whether every one is within
    the tolerance without a fall (1 or 0)."""
    from .commands import worst_error

    worst = worst_error(result["rows"], who)
    return {"command worst speed error": worst, "command tracks every speed": float(worst <= result["tolerance"])}


def panel_metrics(result: dict) -> dict:
    """A panel's figures the report aggregates: the critical push per direction [m/s] and the survival at
    each factor's values (``survival <factor> <value>``)."""
    metrics = {f"critical push {p['direction']} [m/s]": p["critical_dv"] for p in result["pushes"]}
    if result["pushes"] and "survival_unpushed" in result["pushes"][0]:  # the same trials for every direction
        metrics["survival unpushed"] = result["pushes"][0]["survival_unpushed"]
    for direction, points in result.get("push_scan", {}).items():
        for point in points:
            metrics[f"push survival {direction} {point['dv']}"] = point["survival"]
    for name, curve in result["curves"].items():
        for point in curve:
            metrics[f"survival {name} {point['value']}"] = point["survival"]
    return metrics


def sweep(specs, out, runner=None, say=print) -> list:
    """Run every spec not already done under ``out`` on ``runner`` (default serial); returns the statuses
    of all specs, in order (the skipped ones read from their directories)."""
    from reference.optimal.library import SerialRunner

    runner = runner or SerialRunner()
    out = Path(out)
    statuses, todo = {}, []
    for spec in specs:
        status = read_status(out / spec.name)
        if status is not None and status.get("state") == "done":
            _check_same_spec(status, spec, out / spec.name)
            statuses[spec.name] = status
        else:
            todo.append(spec)
    say(f"sweep: {len(specs)} runs, {len(statuses)} done already, {len(todo)} to run", flush=True)
    t0 = time.perf_counter()
    results = runner.map(run_one, [(asdict(spec), str(out / spec.name)) for spec in todo])
    for spec, status in zip(todo, results):
        statuses[spec.name] = status
        say(f"  {spec.name}: {status['state']} in {status['seconds']:.0f} s"
            + (f" — {status['error']}" if status["state"] == "failed" else ""), flush=True)
    say(f"sweep: {len(todo)} runs in {time.perf_counter() - t0:.0f} s", flush=True)
    return [statuses[spec.name] for spec in specs]


def _check_same_spec(status: dict, spec: RunSpec, directory: Path) -> None:
    """A finished run is reused only if it ran the spec asked for: a run of the same name made with other
    settings (a panel's other trial length, other overrides) would otherwise pass for this one."""
    def plain(value):
        return json.loads(json.dumps(jsonable(value)))

    done, asked = plain(asdict(RunSpec(**_spec_fields(status["spec"])))), plain(asdict(spec))
    differ = {k: (done[k], asked[k]) for k in asked if done[k] != asked[k]}
    if differ:
        fields = "; ".join(f"{k}: {a!r} there, {b!r} asked" for k, (a, b) in differ.items())
        raise ValueError(f"the finished run {directory} was made with other settings ({fields}): give the sweep "
                         "another --out, or remove that run to run it again")


def aggregate_report(statuses, out) -> dict:
    """``report.json`` and ``report.md`` under ``out``: per (robot, planner) and policy, every metric's IQM
    and 95 % interval over the seeds that finished; the failed runs listed with their errors."""
    out = Path(out)
    groups = {}
    for status in statuses:
        spec = status["spec"]
        groups.setdefault((spec["robot"], spec["planner"], spec.get("variant", "nominal")), []).append(status)
    report, lines = {}, ["# Learning sweep", "",
                         "Interquartile mean [95 % bootstrap interval] over the seeds of each configuration "
                         "(`python -m train.sweep`; train.statistics).", ""]
    for (robot, planner, variant), runs in groups.items():
        done = [r for r in runs if r["state"] == "done"]
        seeds = sorted(r["spec"]["seed"] for r in done)
        lines += [f"## {robot}, {planner} gait, {variant} training world: {len(done)} of {len(runs)} runs "
                  f"(seeds {seeds})", ""]
        policies = list(dict.fromkeys(p for r in done for p in r["summaries"]))  # every policy, in run order
        lines += ["| policy | " + " | ".join(METRICS) + " |", "|---" * (len(METRICS) + 1) + "|"]
        table = {}
        for policy in policies:
            row = {m: aggregate([r["summaries"].get(policy, {}).get(m, np.nan) for r in done], seed=0)
                   for m in METRICS}
            table[policy] = {m: asdict(a) for m, a in row.items()}
            lines.append(f"| {policy} | " + " | ".join(str(row[m]) for m in METRICS) + " |")
        panels = {}
        for r in done:
            for controller, metrics in r.get("panels", {}).items():
                for metric, value in metrics.items():
                    panels.setdefault(controller, {}).setdefault(metric, []).append(value)
        if panels:
            names = list(dict.fromkeys(m for metrics in panels.values() for m in metrics))
            from biped_envs.robustness import PanelSettings

            lengths = sorted({(r["spec"].get("panel") or {}).get("curve_half_steps", PanelSettings.curve_half_steps)
                              for r in done if r.get("panels")})
            lines += ["", f"Robustness panel (nominal task; the expert's once; each survival-curve trial walks "
                          f"{' or '.join(map(str, lengths))} half steps):", "",
                      "| controller | " + " | ".join(names) + " |", "|---" * (len(names) + 1) + "|"]
            table["panel"] = {}
            for controller, metrics in sorted(panels.items(), key=lambda item: _PANEL_ORDER.get(item[0], 99)):
                row = {m: aggregate(metrics.get(m, [np.nan]), seed=0) for m in names}
                table["panel"][controller] = {m: asdict(a) for m, a in row.items()}
                lines.append(f"| {controller} | " + " | ".join(str(row[m]) for m in names) + " |")
        kl = {r["spec"]["seed"]: r["anchor KL [nat]"] for r in done if "anchor KL [nat]" in r}
        kl_aggregate = aggregate(list(kl.values()), seed=0) if kl else None
        if kl:
            lines += ["", f"Anchor KL of BC+DAgger+PPO to its clone, mean over the second half of fine-tuning [nat]: "
                          f"{kl_aggregate} (seeds {sorted(kl)})"]
        figure = plot_learning_curves([out / RunSpec(**_spec_fields(r["spec"])).name for r in done],
                                      out / f"{robot}_{planner}_{variant}_curves.png", f"{robot}, {planner}, {variant}")
        if figure is not None:
            lines += ["", f"Learning curves (IQM over the seeds, 95 % bootstrap band): `{figure.name}`"]
        failed = [r for r in runs if r["state"] != "done"]
        for r in failed:
            lines.append(f"\nfailed: seed {r['spec']['seed']}: {r.get('error', 'no status')}")
        seconds = sum(r.get("seconds", 0.0) for r in runs)
        lines += ["", f"compute: {seconds / 3600:.2f} CPU-hours of runs (wall time of each run summed)", ""]
        report[f"{robot}/{planner}/{variant}"] = {
            "seeds": seeds, "policies": table, "seconds": seconds,
            "anchor KL [nat]": asdict(kl_aggregate) if kl_aggregate is not None else None,
            "failed": [{"seed": r["spec"]["seed"], "error": r.get("error")} for r in failed]}
    out.mkdir(parents=True, exist_ok=True)
    (out / "report.json").write_text(json.dumps(jsonable(report), indent=1))
    (out / "report.md").write_text("\n".join(lines) + "\n")
    return report


_PANEL_ORDER = {name + suffix: k for k, (suffix, name) in enumerate(
    (suffix, name) for suffix in ("", PYBULLET) for name in ("expert", *CLONE_POLICIES, *PANEL_POLICIES))}
"""The panel table's rows: the expert, then the pipeline's checkpoints in the order it makes them (a MuJoCo
run's PyBullet panels after them, in the same order)."""


def _spec_fields(spec: dict) -> dict:
    return {k: v for k, v in spec.items() if k in RunSpec.__dataclass_fields__}


def plot_learning_curves(directories, path, title: str):
    """The training curves (mean episode return against env steps, and against wall time where the runs
    recorded it) of the runs in ``directories``, per stage (fine-tuning, from scratch): the IQM over the
    runs with its 95 % bootstrap band
    (:func:`train.statistics.band`), on the steps all runs reached. Returns the figure's path, or None
    when no run left a ``learning_curves.csv``."""
    from reference.plotting import pyplot, save_figure

    from .pipeline import read_learning_curves
    from .statistics import band

    per_stage = {}
    for directory in directories:
        file = Path(directory) / "learning_curves.csv"
        if not file.is_file():
            continue
        for name, rows in read_learning_curves(file).items():
            rows = np.array([tuple(row) + (np.nan,) * (5 - len(row)) for row in rows])
            per_stage.setdefault(name, []).append(rows[:, [0, 1, 4]])  # (timesteps, return, wall time [s])
    if not per_stage:
        return None
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    for name, curves in per_stage.items():
        n = min(len(c) for c in curves)
        steps = curves[0][:n, 0]
        returns = np.stack([c[:n, 1] for c in curves])
        centre, low, high = band(returns)
        # against the wall time: each rollout at the runs' mean time to it (runs of before the wall-time
        # column have none)
        seconds = np.mean(np.stack([c[:n, 2] for c in curves]), axis=0)
        for ax, x in zip(axes, (steps, seconds)):
            if not np.isfinite(x).all():
                continue
            line, = ax.plot(x, centre, label=f"{name} ({len(curves)} seeds)")
            ax.fill_between(x, low, high, color=line.get_color(), alpha=0.25, lw=0)
    axes[0].set(xlabel="environment steps", ylabel="mean episode return (training)", title=f"{title}: learning curves")
    axes[1].set(xlabel="wall time of the stage [s]", ylabel="mean episode return (training)", title="against wall time")
    for ax in axes:
        if ax.lines:
            ax.legend(fontsize=8)
    save_figure(fig, path, 90)
    return Path(path)


def jsonable(value):
    """``value`` with numpy scalars as Python numbers, tuples as lists, keys as strings and non-finite
    floats as None (JSON's)."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def parse_command_line(argv=None):
    """(arguments, [RunSpec]) of the sweep's command line; exits with the parser's message on a bad one."""
    from biped_envs.registry import ROBOT_ENVS

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robots", default="all", help="comma-separated robot names, or all")
    parser.add_argument("--planners", default="optimal", help="comma-separated planners (each robot's)")
    parser.add_argument("--seeds", type=int, default=5, help="seeds 0..N-1")
    parser.add_argument("--variants", default="nominal,randomised",
                        help="comma-separated training worlds (nominal, or the configs' [variants.<name>])")
    parser.add_argument("--quick", action="store_true", help="every stage shortened (a smoke test)")
    parser.add_argument("--address", default=None, help="an existing Ray cluster (default: a local Ray)")
    parser.add_argument("--engine", choices=("pybullet", "mujoco"), default=None,
                        help="every run's physics engine (default: each config's, PyBullet)")
    parser.add_argument("--batched", type=int, default=None, metavar="N",
                        help="PPO on the native vector env of N robots (MuJoCo's batch: with --engine mujoco)")
    parser.add_argument("--workers", type=int, default=None,
                        help="CPUs of the local Ray (default: all); 1 runs serially without Ray")
    parser.add_argument("--panel", action="store_true",
                        help="the robustness panel of each fine-tuned policy (and of the expert, once)")
    parser.add_argument("--panel-seeds", type=int, default=10, help="the panel's trials per setting")
    parser.add_argument("--panel-factors", default=None,
                        help="comma-separated survival factors of the panel (default: every one of "
                             "biped_envs.robustness.FACTORS)")
    parser.add_argument("--panel-push-scan", default=None, help="with --panel: " + PUSH_SCAN_HELP)
    parser.add_argument("--panel-half-steps", type=int, default=None,
                        help="with --panel: half steps a survival-curve trial walks (the panel's default: 10)")
    parser.add_argument("--overrides", default=None,
                        help='TrainConfig fields over the configs\' values, as JSON '
                             '(e.g. \'{"ppo_timesteps": 150000}\')')
    parser.add_argument("--out", type=Path, default=Path("runs") / "sweep")
    args = parser.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    robots = tuple(ROBOT_ENVS) if args.robots == "all" else tuple(args.robots.split(","))
    panel = {"seeds": args.panel_seeds} if args.panel else None
    if args.panel_factors and panel is None:
        parser.error("--panel-factors needs --panel")
    try:
        if panel is not None and args.panel_factors:
            from biped_envs.robustness import select_factors

            panel["factors"] = {name: list(values) for name, values in select_factors(args.panel_factors).items()}
    except ValueError as error:
        parser.error(f"--panel-factors: {error}")
    if args.panel_half_steps is not None:
        if panel is None:
            parser.error("--panel-half-steps needs --panel")
        from biped_envs.robustness import PanelSettings

        try:
            PanelSettings(curve_half_steps=args.panel_half_steps, factors={})  # its check of the count
        except ValueError as error:
            parser.error(f"--panel-half-steps: {error}")
        panel["curve_half_steps"] = args.panel_half_steps
    if args.panel_push_scan and panel is None:
        parser.error("--panel-push-scan needs --panel")
    if args.panel_push_scan:
        from biped_envs.robustness import PanelSettings

        try:
            scan = comma_floats(args.panel_push_scan, "--panel-push-scan")
        except ValueError as error:
            parser.error(str(error))
        try:
            PanelSettings(push_scan=scan, factors={})  # its check of the sizes
        except ValueError as error:
            parser.error(f"--panel-push-scan: {error}")
        panel["push_scan"] = list(scan)
    try:
        overrides = json_object(args.overrides, "--overrides", "TrainConfig fields")
    except ValueError as error:
        parser.error(str(error))
    if args.seeds < 1:
        parser.error(f"--seeds must be >= 1, got {args.seeds}")
    if args.workers is not None and args.workers < 1:
        parser.error(f"--workers must be >= 1, got {args.workers}")
    if args.batched is not None and args.batched < 1:
        parser.error(f"--batched must be a number of robots >= 1, got {args.batched}")
    specs = [RunSpec(robot, planner, seed, args.quick, variant, overrides=overrides, engine=args.engine,
                     batched=args.batched, panel=panel) for robot in robots
             for planner in args.planners.split(",") for variant in args.variants.split(",")
             for seed in range(args.seeds)]
    # every run's configuration built now, as run_one builds it (robot, planner, variant, overrides and the env
    # keywords they give; seed 0's run of each stands for the others), so that a typo stops the sweep with its
    # message instead of failing every run
    for spec in specs:
        if spec.seed != 0:
            continue
        try:
            spec.config()
        except (ValueError, TypeError) as error:
            parser.error(f"run {spec.name}: {error}")
    return args, specs


def main(argv=None) -> None:
    args, specs = parse_command_line(argv)
    if args.workers == 1 and args.address is None:
        runner = None
    else:
        from reference.optimal.parallel import RayRunner

        runner = RayRunner(address=args.address, num_cpus=args.workers)
    statuses = sweep(specs, args.out, runner)
    aggregate_report(statuses, args.out)
    print((args.out / "report.md").read_text())


if __name__ == "__main__":
    main()
