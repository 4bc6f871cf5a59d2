"""The robustness panel of a finished run's clones: its checkpoints before PPO, on the fine-tuned policy's trials.

A sweep's panel (:func:`train.sweep.run_panels`) measures the fine-tuned policy (``bc_dagger_ppo``) and
the expert. Whether PPO made a policy robust, or its clone already was, needs the same panel on the
pipeline's earlier checkpoints: ``bc`` (behaviour cloning on the expert's rollouts) and ``bc_dagger``
(after DAgger). This command runs each finished run's own panel — the settings its
``panel_bc_dagger_ppo.json`` records: trials, push phases, push scan, survival factors (those
:mod:`train.panel_curves` added too) and trial length — on those checkpoints, and merges them into the
run::

    python -m train.panel_stages runs/sweep_nominal_spejbl --workers 2

For each finished run with a panel: ``panel_<stage>.json``, ``status.json``'s ``panels[<stage>]``
(:func:`train.sweep.panel_metrics`), and the sweep directory's ``report.md`` / ``report.json`` written
again (:func:`train.sweep.aggregate_report`: one row per stage in the panel table). Resumable: a stage
whose panel is there with the same settings is skipped; one measured with other settings is refused
(remove it to measure it again), since a stage's row must share the fine-tuned policy's trials.
"""
from __future__ import annotations

import argparse
import json
import os
from functools import partial
from pathlib import Path

from .panel_curves import each_sweep, run_directories
from .sweep import CLONE_POLICIES, PANEL_POLICIES, aggregate_report, jsonable, panel_metrics, read_status


def stage_run(directory, stages=CLONE_POLICIES, workers: int = 1, log=print) -> dict:
    """The panel of each of ``stages`` (checkpoint names) in the finished run ``directory``, on the trials of
    its fine-tuned policy's panel (see the module docstring); returns {stage: seconds spent} (0 where the
    stage's panel was there already)."""
    from biped_envs.robustness import Panel, PanelSettings

    from .config import TrainConfig
    from .robustness import policy_controller

    directory = Path(directory)
    status = read_status(directory)
    if status is None or status.get("state") != "done":
        raise ValueError(f"run {str(directory)!r} has not finished (no status.json with state 'done')")
    reference = directory / f"panel_{PANEL_POLICIES[0]}.json"
    if not reference.is_file():
        raise ValueError(f"run {str(directory)!r} has no panel of {PANEL_POLICIES[0]!r} to take the trials from "
                         "(train.sweep --panel)")
    reference_panel = json.loads(reference.read_text())
    settings = PanelSettings.from_dict(reference_panel["settings"])
    config = TrainConfig.from_dict(json.loads((directory / "config.json").read_text()))
    spent = {}
    for stage in stages:
        if not (directory / f"{stage}.zip").is_file():
            raise ValueError(f"run {str(directory)!r} has no checkpoint {stage!r} ({stage}.zip)")
        path = directory / f"panel_{stage}.json"
        if path.is_file():
            saved = json.loads(path.read_text())
            if saved["settings"] != reference_panel["settings"] or saved["base"] != reference_panel["base"]:
                raise ValueError(f"{str(path)!r} was measured with other settings than {str(reference)!r}: "
                                 "remove it to measure it again on the fine-tuned policy's trials")
            spent[stage] = 0.0
            continue
        log(f"== {directory.name}: panel of {stage}", flush=True)
        result = Panel(config.env_id, config.task_kwargs, partial(policy_controller, str(directory / stage)),
                       settings, workers=workers, log=log).run()
        path.write_text(json.dumps(jsonable(result), indent=1, default=str))
        status.setdefault("panels", {})[stage] = panel_metrics(result)
        (directory / "status.json").write_text(json.dumps(jsonable(status), indent=1))
        spent[stage] = result["seconds"]
    return spent


def stage_sweep(sweep_directory, stages=CLONE_POLICIES, workers: int = 1, log=print) -> dict:
    """:func:`stage_run` on every finished run under ``sweep_directory``, then its report written again;
    returns {run name: {stage: seconds}}."""
    sweep_directory = Path(sweep_directory)
    directories = run_directories(sweep_directory)
    spent = {d.name: stage_run(d, stages, workers, log) for d in directories}
    statuses = [read_status(d) for d in directories]
    if statuses:
        aggregate_report(statuses, sweep_directory)
    return spent


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("sweeps", nargs="+", type=Path, help="sweep directories (train.sweep --panel --out)")
    parser.add_argument("--stages", default=",".join(CLONE_POLICIES),
                        help=f"comma-separated checkpoints to measure (default: {','.join(CLONE_POLICIES)})")
    parser.add_argument("--workers", type=int, default=1, help="processes of each panel's trials")
    args = parser.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    stages = tuple(s.strip() for s in args.stages.split(",") if s.strip())
    unknown = [s for s in stages if s not in CLONE_POLICIES]
    if not stages or unknown:
        parser.error(f"--stages: {args.stages!r}: each must be one of {', '.join(CLONE_POLICIES)} (the fine-tuned "
                     f"policy {PANEL_POLICIES[0]!r} has its panel from the sweep)")
    if args.workers < 1:
        parser.error(f"--workers must be >= 1, got {args.workers}")
    each_sweep(parser, args.sweeps, partial(stage_sweep, stages=stages, workers=args.workers), "panel stages")


if __name__ == "__main__":
    main()
