"""More survival curves on finished sweep runs: the robustness panel's factors a sweep left out, added.

A sweep's panel (:func:`train.sweep.run_panels`) measures the critical pushes and the survival curves of
the factors it was given (``--panel-factors``); the pushes are the panel's long part, so sweeps often
ran one or two factors. This command runs the panel's *curves only* (no pushes) for more factors on the
same controllers — each run's fine-tuned policy, and the expert where that run's panel measured it — on
the same seeded trials as the panel's own (its settings; ``--seeds`` only for a run without a panel),
and merges them into the run::

    python -m train.panel_curves runs/anchor_spejbl --factors mass_scale,action_latency,slope_pitch --workers 2

For each run directory with a finished ``status.json``: ``panel_<controller>.json`` gains the new
curves (its pushes and earlier curves kept; ``extensions`` records each addition's factors, trials and
seconds), ``status.json``'s ``panels`` their figures (:func:`train.sweep.panel_metrics`), and the sweep
directory's ``report.md`` / ``report.json`` are written again from every finished run
(:func:`train.sweep.aggregate_report`). Resumable: a controller whose panel has every asked factor
already is skipped, so a stopped command picks up where it was.
"""
from __future__ import annotations

import argparse
import json
import os
import time
from dataclasses import replace
from functools import partial
from pathlib import Path

from .sweep import CLONE_POLICIES, PANEL_POLICIES, aggregate_report, jsonable, panel_metrics, read_status


def run_directories(sweep_directory) -> list:
    """The finished runs (``status.json`` with state ``done``) directly under ``sweep_directory``, by name."""
    sweep_directory = Path(sweep_directory)
    if not sweep_directory.is_dir():
        raise ValueError(f"sweep directory {str(sweep_directory)!r} does not exist")
    return [d for d in sorted(sweep_directory.iterdir())
            if d.is_dir() and (read_status(d) or {}).get("state") == "done"]


def controllers_of(directory, expert: bool = False) -> list:
    """The controllers whose panel a run measures: the fine-tuned policy, the clones whose panel
    :mod:`train.panel_stages` measured (their curves must stay the fine-tuned policy's), and the expert
    where the run's panel measured it (the sweep's seed 0), a ``panel_expert.json`` is there, or
    ``expert`` asks."""
    directory = Path(directory)
    measured = set((read_status(directory) or {}).get("panels", {}))
    names = [name for name in PANEL_POLICIES if (directory / f"{name}.zip").is_file()]
    names += [name for name in CLONE_POLICIES if (directory / f"panel_{name}.json").is_file()]
    if expert or "expert" in measured or (directory / "panel_expert.json").is_file():
        names = ["expert", *names]
    return names


def extend_run(directory, factors: dict, seeds: int | None = None, workers: int = 1, log=print,
               expert: bool = False) -> dict:
    """Add the survival curves of ``factors`` ({name: values}) to each of the run's panels (see the
    module docstring), the expert's too if ``expert``; returns {controller: seconds spent} (0 where
    nothing was missing)."""
    from biped_envs.robustness import Panel, PanelSettings, expert_controller

    from .config import TrainConfig
    from .robustness import policy_controller

    directory = Path(directory)
    status = read_status(directory)
    if status is None or status.get("state") != "done":
        raise ValueError(f"run {str(directory)!r} has not finished (no status.json with state 'done')")
    config = TrainConfig.from_dict(json.loads((directory / "config.json").read_text()))
    base = config.task_kwargs
    spent = {}
    for name in controllers_of(directory, expert):
        path = directory / f"panel_{name}.json"
        panel = json.loads(path.read_text()) if path.is_file() else None
        trials = seeds if seeds is not None else (panel["settings"]["seeds"] if panel else None)
        if trials is None:
            raise ValueError(f"{str(directory)!r} has no panel of {name!r} to take the trials from: give seeds")
        if panel is not None and panel["settings"]["seeds"] != trials:
            raise ValueError(f"{str(path)!r} measured {panel['settings']['seeds']} trials a setting, asked for "
                             f"{trials}: one panel's curves share their trials")
        missing = {f: tuple(v) for f, v in factors.items() if panel is None or f not in panel["curves"]}
        if not missing:
            spent[name] = 0.0
            continue
        log(f"== {directory.name}: {name}, curves of {', '.join(missing)} ({trials} trials a value)", flush=True)
        factory = expert_controller if name == "expert" else partial(policy_controller, str(directory / name))
        # the trials as the panel's own (their length above all), the pushes and the scan left out
        own = PanelSettings.from_dict(panel["settings"]) if panel is not None else PanelSettings()
        settings = replace(own, seeds=trials, factors=missing, pushes=False, push_scan=())
        result = Panel(config.env_id, base, factory, settings, workers=workers, log=log).run()
        if panel is None:
            panel = {**result, "extensions": []}
        else:
            panel["curves"].update(result["curves"])
            panel["settings"]["factors"] = {**panel["settings"]["factors"], **result["settings"]["factors"]}
            panel["trials"] = panel.get("trials", 0) + result["trials"]
            panel.setdefault("extensions", [])
        panel["extensions"].append({"factors": list(missing), "trials": result["trials"],
                                    "seconds": result["seconds"], "ended": time.time()})
        path.write_text(json.dumps(jsonable(panel), indent=1, default=str))
        status.setdefault("panels", {})[name] = panel_metrics(panel)
        (directory / "status.json").write_text(json.dumps(jsonable(status), indent=1))
        spent[name] = result["seconds"]
    return spent


def extend_sweep(sweep_directory, factors: dict, seeds: int | None = None, workers: int = 1, log=print,
                 expert: bool = False) -> dict:
    """:func:`extend_run` on every finished run under ``sweep_directory``, then its report written again;
    ``expert``: the expert's curves too, in the first run of each (robot, planner, training world) whose
    sweep measured no expert (as the sweep's panel does at seed 0); returns {run name: {controller: seconds}}."""
    sweep_directory = Path(sweep_directory)
    spent, has_expert = {}, set()
    directories = run_directories(sweep_directory)
    for directory in directories:
        if "expert" in controllers_of(directory):
            has_expert.add(_group(directory))
    for directory in directories:
        add_expert = expert and _group(directory) not in has_expert
        spent[directory.name] = extend_run(directory, factors, seeds, workers, log, expert=add_expert)
        if add_expert:
            has_expert.add(_group(directory))
    statuses = [read_status(d) for d in directories]
    if statuses:
        aggregate_report(statuses, sweep_directory)
    return spent


def _group(directory) -> tuple:
    spec = read_status(directory)["spec"]
    return spec["robot"], spec["planner"], spec.get("variant", "nominal"), bool(spec.get("quick"))


def main(argv=None) -> None:
    from biped_envs.robustness import select_factors

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("sweeps", nargs="+", type=Path, help="sweep directories (train.sweep --out)")
    parser.add_argument("--factors", required=True,
                        help="comma-separated survival factors (biped_envs.robustness.FACTORS, EXTRA_FACTORS)")
    parser.add_argument("--seeds", type=int, default=None,
                        help="trials per value (default: each panel's own; a run without a panel needs it)")
    parser.add_argument("--workers", type=int, default=1, help="processes of each panel's trials")
    parser.add_argument("--expert", action="store_true",
                        help="the expert's curves too, in one run of each configuration whose sweep measured none")
    args = parser.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    try:
        factors = select_factors(args.factors)
    except ValueError as error:
        parser.error(f"--factors: {error}")
    if args.seeds is not None and args.seeds < 1:
        parser.error(f"--seeds must be >= 1, got {args.seeds}")
    each_sweep(parser, args.sweeps, partial(extend_sweep, factors=factors, seeds=args.seeds, workers=args.workers,
                                            expert=args.expert), "panel curves")


def each_sweep(parser, sweeps, measure, name: str) -> None:
    """``measure(sweep directory)`` -> {run: {controller: seconds}} on each of ``sweeps``, each's panel
    seconds printed; a ValueError ends the command naming it (``parser.error``)."""
    start = time.perf_counter()
    for sweep_directory in sweeps:
        try:
            spent = measure(sweep_directory)
        except ValueError as error:
            parser.error(str(error))
        total = sum(s for run in spent.values() for s in run.values())
        print(f"{sweep_directory}: {len(spent)} runs, {total:.0f} s of panels", flush=True)
    print(f"{name}: {time.perf_counter() - start:.0f} s", flush=True)


if __name__ == "__main__":
    main()
