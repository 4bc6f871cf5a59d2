"""The robustness panel for a planner's expert or a saved policy (:mod:`biped_envs.robustness`).

    python -m train.robustness --robot planar7 --planner lipm [--policy runs/planar7_lipm/bc_dagger_ppo]
        [--seeds 10] [--workers 2] [--out runs/robustness]
    python -m train.robustness --summary docs/robustness [--plot-robot spejbl]
    python -m train.robustness --robot planar7 --controller waiting_clock --timing-scale 0.5

Writes ``<out>/<robot>_<planner>_<controller>.md`` / ``.json`` and a plot of the survival curves and
critical pushes; prints progress. ``--summary DIR`` tabulates every expert panel saved in DIR (one row
per robot and planner, ``DIR/summary.md``) and plots one robot's three experts together
(``DIR/<robot>_experts.png``).

A policy checkpoint (the pipeline's ``.zip`` + normaliser + config)
runs in the env of its own config, through the same trials as the expert.
"""
from __future__ import annotations

import argparse
import json
import os
from functools import partial
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

from biped_envs.gaits import PLANNERS  # noqa: E402
from biped_envs.registry import ROBOT_ENVS  # noqa: E402
from biped_envs.robustness import (  # noqa: E402
    Panel,
    PanelSettings,
    expert_controller,
    markdown,
    plot,
    select_factors,
    summary,
    zero_controller,
)
from biped_envs.timing import waiting_clock_controller  # noqa: E402
from train.config import PUSH_SCAN_HELP, checkpoint_argument, comma_floats, json_object  # noqa: E402


def policy_controller(path, env):
    """A saved policy (:func:`train.learning.load_checkpoint`) as ``predict(obs) -> action``: the
    checkpoint's normaliser on the raw observation, deterministic actions, one torch thread."""
    import torch

    from .data import NormalizedObservation, Normalizer
    from .learning import load_checkpoint

    torch.set_num_threads(1)
    normalizer = Normalizer.load(Path(path).with_suffix(".normalizer.npz"))
    model, normalizer = load_checkpoint(path, NormalizedObservation(env, normalizer))  # the spaces checked
    return lambda obs: model.predict(normalizer(obs), deterministic=True)[0]


def controller_for(name: str, policy: str | None):
    """The factory of a controller name: "expert", "zero" (the env's PD on the reference),
    "waiting_clock" (the expert with a clock that waits for the robot, :mod:`biped_envs.timing`; with
    ``--timing-scale``), or a policy checkpoint path."""
    if policy is not None:
        return partial(policy_controller, str(policy))
    return {"expert": expert_controller, "zero": zero_controller, "waiting_clock": waiting_clock_controller}[name]


def write_summary(directory: Path, plot_robot: str) -> str:
    """The expert panels saved in ``directory``, robots and planners in registry order: summary.md and
    the plot of ``plot_robot``'s experts. Returns the table."""
    results = {}
    for robot in ROBOT_ENVS:
        for planner in PLANNERS:
            path = directory / f"{robot}_{planner}_expert.json"
            if path.is_file():
                results[(robot, planner)] = json.loads(path.read_text())
    if not results:
        raise FileNotFoundError(f"no expert panel (<robot>_<planner>_expert.json) in {directory}")
    table = summary(results)
    (directory / "summary.md").write_text(table + "\n")
    mine = {planner: r for (robot, planner), r in results.items() if robot == plot_robot}
    if mine:
        plot(mine, directory / f"{plot_robot}_experts.png")
    return table


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", choices=list(ROBOT_ENVS))
    parser.add_argument("--summary", type=Path, default=None,
                        help="tabulate the expert panels saved in this directory instead of running one")
    parser.add_argument("--plot-robot", default="spejbl", choices=list(ROBOT_ENVS),
                        help="with --summary: the robot whose three experts are plotted together")
    parser.add_argument("--planner", default="optimal", choices=(*PLANNERS, "library"),
                        help="the reference: a planner, or the robot's gait library (speed commands, the env's "
                             "default schedule unless --env-kwargs gives a command)")
    parser.add_argument("--controller", default="expert", choices=("expert", "zero", "waiting_clock"),
                        help="without --policy: the planner's expert, the zero action (PD on the reference), or "
                             "the expert with a clock that waits for the robot (needs --timing-scale)")
    parser.add_argument("--timing-scale", type=float, default=None,
                        help="without --policy: the env's timing_scale (biped_envs.timing; the timing entry)")
    parser.add_argument("--policy", default=None, type=checkpoint_argument,
                        help="a policy checkpoint (path without suffix, or the .zip)")
    parser.add_argument("--control", default="residual", help="the env's control mode for the expert")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--factors", default=None,
                        help="comma-separated factors (default: every one of FACTORS; EXTRA_FACTORS' on request)")
    parser.add_argument("--env-kwargs", default=None,
                        help='without --policy: more gym.make keywords of the env, a JSON object '
                             '(e.g. \'{"reference_lead_frame": "feet"}\')')
    parser.add_argument("--no-pushes", action="store_true", help="the survival curves only")
    parser.add_argument("--no-curves", action="store_true", help="no survival curves (the pushes, or the scan, only)")
    parser.add_argument("--push-phases", default=None,
                        help="comma-separated phases of the half step the push trials start their push at "
                             "(default: PanelSettings', 0,0.25,0.5,0.75)")
    parser.add_argument("--push-scan", default=None, help=PUSH_SCAN_HELP)
    parser.add_argument("--curve-half-steps", type=int, default=None,
                        help="half steps a survival-curve trial walks (default: PanelSettings', 10); the saved "
                             "panel's name ends in _<N>hs when given")
    parser.add_argument("--out", type=Path, default=Path("runs/robustness"))
    args = parser.parse_args(argv)
    if args.summary is not None:
        print(write_summary(args.summary, args.plot_robot))
        return
    if args.robot is None:
        parser.error("--robot is required (unless --summary)")
    base = {"planner": args.planner, "control": args.control}
    if args.timing_scale is not None:
        base["timing_scale"] = args.timing_scale
    try:
        env_kwargs = json_object(args.env_kwargs, "--env-kwargs", "gym.make keywords")
    except ValueError as error:
        parser.error(str(error))
    if args.no_curves and args.factors is not None:
        parser.error("--no-curves runs no factor's curve: leave out --factors")
    try:
        factors = {} if args.no_curves else select_factors(args.factors)
    except ValueError as error:
        parser.error(f"--factors: {error}")
    if env_kwargs and args.policy is not None:
        parser.error("--env-kwargs is for a controller; a policy runs in the env of its own config")
    base.update(env_kwargs)
    name = args.controller
    if args.policy is not None:
        from .learning import checkpoint_config

        config = checkpoint_config(args.policy)
        base = {"planner": config["planner"], "control": config["control"], **config.get("env_kwargs", {})}
        name = args.policy.name
    factory = controller_for(args.controller, None if args.policy is None else str(args.policy))
    env_id = ROBOT_ENVS[args.robot].env_id
    print(f"robustness panel: {env_id} {base}, controller {name}, {args.seeds} seeds, {args.workers} workers",
          flush=True)
    try:
        scan = () if args.push_scan is None else comma_floats(args.push_scan, "--push-scan")
        options = {} if args.push_phases is None else {"push_phases": comma_floats(args.push_phases, "--push-phases")}
    except ValueError as error:
        parser.error(str(error))
    if args.curve_half_steps is not None:
        if not factors:
            parser.error("--curve-half-steps sets the survival curves' trials: it needs curves (no --no-curves)")
        options["curve_half_steps"] = args.curve_half_steps
    if not (factors or scan or not args.no_pushes):
        parser.error("--no-pushes with --no-curves measures nothing: give --push-scan")
    try:
        settings = PanelSettings(seeds=args.seeds, factors=factors, pushes=not args.no_pushes, push_scan=scan,
                                 **options)
    except ValueError as error:
        parser.error(f"{error} (--push-scan, --push-phases, --curve-half-steps)")
    result = Panel(env_id, base, factory, settings, workers=args.workers).run()
    args.out.mkdir(parents=True, exist_ok=True)
    # a partial panel (some factors, or no pushes) is saved apart from the full one --summary reads
    stem = args.out / (f"{args.robot}_{base['planner']}_{name}"
                       + ("" if args.factors is None else "_" + "_".join(factors))
                       + ("_nopushes" if args.no_pushes and args.factors is None else "")
                       + ("_nocurves" if args.no_curves else "") + ("_scan" if scan else "")
                       + ("" if args.curve_half_steps is None else f"_{args.curve_half_steps}hs"))
    stem.with_suffix(".json").write_text(json.dumps(result, indent=1, default=str))
    table = markdown(result, f"{args.robot} / {base['planner']} / {name}")
    stem.with_suffix(".md").write_text(table + "\n")
    plot({name: result}, stem.with_suffix(".png"))
    print(table)


if __name__ == "__main__":
    main()
