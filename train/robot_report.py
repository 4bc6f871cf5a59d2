"""One report table per robot and gait, across sweeps: every policy of every training world, over seeds.

A sweep (:mod:`train.sweep`) reports each (robot, planner, training world) apart. The learning issue's
table puts them side by side: the expert, BC, BC + DAgger, BC + DAgger + PPO in the nominal world and
in each varied one, and PPO from scratch. This module reads the finished runs' ``status.json`` under any
number of sweep directories and writes, per (robot, planner), one table whose rows are (training world,
policy) and whose columns are the nominal evaluation's figures and the robustness panel's (where the
run has one), each the interquartile mean [95 % bootstrap interval] over the seeds
(:func:`train.statistics.aggregate`)::

    python -m train.robot_report docs/sweep docs/sweep_anchor docs/sweep_feet --out runs/robot_report

writes ``<out>/robot_report.md`` / ``.json``, ``<out>/<robot>_<planner>.png`` (J_r against the
expert's and the critical backward push, per row, with their intervals) and the learning curves of each
training world with their bands (``<robot>_<planner>_<world>_curves.png``, :func:`train.sweep.plot_learning_curves`).

J_r / expert's is taken per seed, against the expert evaluated on that run's own episodes (the same
reset seeds), then aggregated. A training world with TrainConfig overrides (``--overrides`` of the
sweep, e.g. a halved PPO budget) is its own row, its overrides named. Smoke-test runs (``--quick``) are
left out unless asked for.
"""
from __future__ import annotations

import argparse
import json
from dataclasses import asdict
from pathlib import Path

import numpy as np

from .statistics import aggregate

POLICIES = ("expert", "BC", "BC+DAgger", "BC+DAgger+PPO", "PPO scratch")
"""The policies of a run's evaluation (:func:`train.pipeline`'s summaries), in the table's order."""
PANEL_NAMES = {"expert": "expert", "BC": "bc", "BC+DAgger": "bc_dagger", "BC+DAgger+PPO": "bc_dagger_ppo"}
"""The panel's controller name of each policy (:func:`train.sweep.run_panels`; the clones'
:mod:`train.panel_stages`)."""
COLUMNS = (
    ("J_r / expert's", "J_r ratio"),
    ("falls / episode", "falls per episode"),
    ("half steps", "half steps"),
    ("return", "return"),
    ("ZMP margin min [mm]", "ZMP margin min [mm]"),
    ("critical push backward [m/s]", "critical push backward [m/s]"),
    ("critical push forward [m/s]", "critical push forward [m/s]"),
    ("friction x 0.5: survival", "survival friction_scale 0.5"),
    ("unpushed from the cycle's start: survival", "survival unpushed"),
    ("speed commands: worst error", "command worst speed error"),
    ("speed commands: every grid speed tracked", "command tracks every speed"),
)
"""(header, metric) of the table: the nominal evaluation's, then the panel's (a table shows the columns
some row of it measured: the speed commands' only on a library gait's)."""


def world_label(spec: dict) -> str:
    """The training world of a run's spec, with the TrainConfig overrides it ran under."""
    variant = spec.get("variant", "nominal")
    overrides = spec.get("overrides") or {}
    return variant + "".join(f", {key}={value}" for key, value in sorted(overrides.items()))


def read_runs(directories, quick: bool = False) -> list:
    """The ``status.json`` of every finished run directly under ``directories`` (those of ``--quick``
    only if ``quick``); FileNotFoundError naming a directory that does not exist."""
    runs = []
    for directory in map(Path, directories):
        if not directory.is_dir():
            raise FileNotFoundError(f"directories: {directory} is not a directory")
        for path in sorted(directory.glob("*/status.json")):
            status = json.loads(path.read_text())
            if status.get("state") == "done" and bool(status["spec"].get("quick")) == quick:
                runs.append({**status, "directory": str(path.parent)})
    return runs


def expert_world(status: dict) -> str:
    """The expert's row of a run: one over every training world, apart per control mode (its law, and
    so its panel, differs between pd and residual control), read from the run's ``config.json``."""
    config = Path(status.get("directory", "")) / "config.json"
    if not status.get("directory") or not config.is_file():
        return "any"
    return f"any, {json.loads(config.read_text())['control']} control"


def run_rows(status: dict) -> dict:
    """{policy: {metric: value}} of one run: its evaluation summaries with J_r over its expert's, and the
    panel's figures of the policies it measured."""
    summaries = status["summaries"]
    expert_cost = summaries["expert"]["J_r [N^2 m s]"]
    rows = {}
    for policy in POLICIES:
        if policy not in summaries:
            continue
        row = {**summaries[policy], **status.get("panels", {}).get(PANEL_NAMES.get(policy, ""), {})}
        row = {metric: np.nan if value is None else value for metric, value in row.items()}  # JSON's NaN
        row["J_r ratio"] = row["J_r [N^2 m s]"] / expert_cost
        rows[policy] = row
    return rows


def robot_tables(runs) -> dict:
    """{(robot, planner): {(world, policy): {"seeds": [...], metric: Aggregate}}}; the expert is one row
    over every run of the robot and gait per control mode (each run evaluates it on its own episodes;
    :func:`expert_world`), the others one per training world. Seeds run twice (the same world in two
    directories) count once, their figures merged: the later directory's where both have one (a re-run
    with a panel adds its pushes to the first run's survival curves)."""
    per_seed = {}
    for status in runs:
        spec = status["spec"]
        world = world_label(spec)
        for policy, row in run_rows(status).items():
            key_world = expert_world(status) if policy == "expert" else world
            seed_key = (world, spec["seed"]) if policy == "expert" else spec["seed"]
            runs_of_seed = per_seed.setdefault((spec["robot"], spec["planner"]), {}).setdefault((key_world, policy), {})
            runs_of_seed[seed_key] = {**runs_of_seed.get(seed_key, {}), **row}
    tables = {}
    for group, rows in per_seed.items():
        table = {}
        for (world, policy), by_seed in sorted(rows.items(), key=lambda item: _order(*item[0])):
            seeds = list(by_seed.values())
            table[(world, policy)] = {"seeds": sorted({k if isinstance(k, int) else k[1] for k in by_seed}),
                                     "runs": len(seeds)}
            for _, metric in COLUMNS:
                table[(world, policy)][metric] = aggregate([s.get(metric, np.nan) for s in seeds], seed=0)
            table[(world, policy)]["curves"] = {
                factor: [(value, aggregate([s.get(f"survival {factor} {value}", np.nan) for s in seeds], seed=0))
                         for value in values] for factor, values in survival_curves(seeds).items()}
        tables[group] = table
    return tables


def survival_curves(rows) -> dict:
    """{factor: [values, sorted]} of the panel's survival curves in any of ``rows`` (metrics named
    ``survival <factor> <value>``, :func:`train.sweep.panel_metrics`)."""
    curves = {}
    for row in rows:
        for metric in row:
            parts = metric.split(" ")
            if len(parts) == 3 and parts[0] == "survival":
                curves.setdefault(parts[1], set()).add(parts[2])
    return {factor: sorted(values, key=float) for factor, values in sorted(curves.items())}


def _order(world: str, policy: str) -> tuple:
    # the expert first, then the nominal world's policies, then each varied world's; from scratch last
    return (policy != "expert", policy == "PPO scratch", world != "nominal", world, POLICIES.index(policy))


def markdown(tables: dict) -> str:
    """The tables as markdown, one section per (robot, planner)."""
    lines = ["# Learning results per robot", "",
             "Interquartile mean [95 % bootstrap interval] over the seeds (`python -m train.robot_report`); "
             "nominal evaluation (3 episodes of 1200 control steps from random phases) and, where the run "
             "has one, the robustness panel (nominal task; '—': not measured).", ""]
    for (robot, planner), table in tables.items():
        columns = [(h, m) for h, m in COLUMNS if any(row[m].n for row in table.values())]
        lines += [f"## {robot}, {planner} gait", "",
                  "| training world | policy | seeds | " + " | ".join(h for h, _ in columns) + " |",
                  "|---" * (len(columns) + 3) + "|"]
        for (world, policy), row in table.items():
            seeds = f"{row['runs']} runs" if policy == "expert" else ",".join(map(str, row["seeds"]))
            cells = ["—" if row[m].n == 0 else str(row[m]) for _, m in columns]
            lines.append(f"| {world} | {policy} | {seeds} | " + " | ".join(cells) + " |")
        lines.append("")
        factors = {}
        for row in table.values():
            for factor, points in row["curves"].items():
                factors.setdefault(factor, set()).update(value for value, _ in points)
        if factors:
            factors = {f: sorted(values, key=float) for f, values in sorted(factors.items())}
            lines += ["Survival [%] of the panel's trials at each value of a factor (IQM over the seeds; the "
                      "intervals in robot_report.json; '—': not measured; rows of the policies a panel measured):", "",
                      "| training world | policy | " + " | ".join(f"{f} ({' / '.join(v)})" for f, v in factors.items())
                      + " |", "|---" * (len(factors) + 2) + "|"]
            for (world, policy), row in table.items():
                if not any(a.n for points in row["curves"].values() for _, a in points):
                    continue  # a policy no panel measured
                cells = []
                for factor, values in factors.items():
                    points = dict(row["curves"].get(factor, []))
                    cells.append(" / ".join("—" if value not in points or points[value].n == 0
                                            else f"{100 * points[value].iqm:.0f}" for value in values))
                lines.append(f"| {world} | {policy} | " + " | ".join(cells) + " |")
            lines.append("")
    return "\n".join(lines)


def _jsonable_cell(value):
    if hasattr(value, "iqm"):
        return asdict(value)
    if isinstance(value, dict):  # the survival curves: {factor: {value: aggregate}}
        return {factor: {v: asdict(a) for v, a in points} for factor, points in value.items()}
    return value


def plot(table: dict, path, title: str) -> None:
    """J_r / the expert's and the critical backward push of every row, IQM with its interval."""
    from reference.plotting import pyplot, save_figure

    plt = pyplot()
    labels = [f"{policy}\n({world})" for world, policy in table]  # the expert: one row per control mode
    fig, axes = plt.subplots(1, 2, figsize=(12, 0.45 * len(labels) + 1.5), sharey=True)
    for ax, (name, metric) in zip(axes, (("J_r / expert's (nominal)", "J_r ratio"),
                                         ("critical backward push [m/s]", "critical push backward [m/s]"))):
        rows = [table[key][metric] for key in table]
        y = np.arange(len(rows))
        centre = np.array([r.iqm for r in rows])
        # the IQM can lie outside its percentile-bootstrap interval (by a rounding, as five equal pushes'
        # 0.3925 under a low end of 0.39250000000000007, or by skew): that side's bar is then empty
        error = np.maximum(np.array([[r.iqm - r.low, r.high - r.iqm] for r in rows]).T, 0.0)
        ax.errorbar(centre, y, xerr=error, fmt="o", capsize=3)
        ax.set(xlabel=name)
        ax.grid(alpha=0.3)
        if metric == "J_r ratio":
            ax.axvline(1.0, color="k", lw=0.8)
            ax.set_xscale("log")
    axes[0].set_yticks(np.arange(len(labels)), labels, fontsize=7)
    axes[0].invert_yaxis()
    fig.suptitle(f"{title}: IQM and 95 % bootstrap interval over seeds")
    save_figure(fig, path, 90)


def write_report(directories, out, quick: bool = False) -> dict:
    """``robot_report.md`` / ``.json`` and a figure per (robot, planner) under ``out``; returns the tables."""
    runs = read_runs(directories, quick)
    if not runs:
        raise ValueError(f"directories: no finished {'quick ' if quick else ''}run under {list(map(str, directories))}")
    tables = robot_tables(runs)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "robot_report.md").write_text(markdown(tables))
    from .sweep import jsonable

    (out / "robot_report.json").write_text(json.dumps(jsonable({
        f"{robot}/{planner}": {f"{world}/{policy}": {k: _jsonable_cell(v) for k, v in row.items()}
                               for (world, policy), row in table.items()}
        for (robot, planner), table in tables.items()}), indent=1))
    for (robot, planner), table in tables.items():
        plot(table, out / f"{robot}_{planner}.png", f"{robot}, {planner} gait")
    from .sweep import plot_learning_curves

    worlds = {}
    for status in runs:
        spec = status["spec"]
        worlds.setdefault((spec["robot"], spec["planner"], world_label(spec)), {})[spec["seed"]] = status["directory"]
    for (robot, planner, world), directories in worlds.items():
        name = world.replace(", ", "_").replace("=", "")
        plot_learning_curves(list(directories.values()), out / f"{robot}_{planner}_{name}_curves.png",
                             f"{robot}, {planner}, {world}")
    return tables


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("directories", nargs="+", type=Path, help="sweep output directories (train.sweep --out)")
    parser.add_argument("--quick", action="store_true", help="the --quick smoke-test runs instead of the full ones")
    parser.add_argument("--out", type=Path, default=Path("runs") / "robot_report")
    args = parser.parse_args(argv)
    try:
        tables = write_report(args.directories, args.out, args.quick)
    except (FileNotFoundError, ValueError) as error:
        parser.error(str(error))
    print(markdown(tables))
    print(f"written: {args.out / 'robot_report.md'}")


if __name__ == "__main__":
    main()
