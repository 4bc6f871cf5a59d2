"""train.robot_report: the per-robot table across sweeps, from run directories written as the sweep does."""
import json

import numpy as np
import pytest

from train.robot_report import main, read_runs, robot_tables, write_report
from train.statistics import aggregate


def _run(directory, seed, variant, expert_cost, policy_cost, overrides=None, quick=False, panel=None,
         scratch_cost=None):
    summaries = {"expert": {"J_r [N^2 m s]": expert_cost, "falls per episode": 0.0, "return": 10.0},
                 "BC+DAgger+PPO": {"J_r [N^2 m s]": policy_cost, "falls per episode": 0.0, "return": 9.0}}
    if scratch_cost is not None:
        summaries["PPO scratch"] = {"J_r [N^2 m s]": scratch_cost, "falls per episode": 1.0, "return": None}
    status = {"state": "done", "seconds": 1.0, "summaries": summaries,
              "spec": {"robot": "planar7", "planner": "optimal", "seed": seed, "quick": quick, "variant": variant,
                       "overrides": overrides or {}, "panel": None}}
    if panel is not None:
        status["panels"] = {"bc_dagger_ppo": {"critical push backward [m/s]": panel}}
    name = f"planar7_optimal_{variant}_seed{seed}" + ("_quick" if quick else "")
    (directory / name).mkdir(parents=True)
    (directory / name / "status.json").write_text(json.dumps(status))


def test_rows_are_per_world_with_each_seeds_ratio_to_its_own_expert(tmp_path):
    """J_r / expert's is taken per seed against that run's expert (not the ratio of the aggregates);
    a world run with overrides is its own row, named; the expert is one row over every run; quick runs
    and unfinished ones are left out; a JSON null (a NaN the sweep wrote) stays out of the aggregate."""
    a, b = tmp_path / "a", tmp_path / "b"
    experts, costs = [100.0, 200.0, 400.0], [110.0, 180.0, 480.0]
    for seed, (e, c) in enumerate(zip(experts, costs)):
        _run(a, seed, "nominal", e, c, scratch_cost=1e5, panel=(0.1, 0.11, 0.12)[seed])
        _run(b, seed, "anchored", e, 2 * c, overrides={"ppo_timesteps": 1000})
    _run(b, 0, "anchored", 1.0, 1.0, quick=True)
    (b / "unfinished").mkdir()
    (b / "unfinished" / "status.json").write_text(json.dumps({"state": "failed", "spec": {}}))
    table = robot_tables(read_runs([a, b]))[("planar7", "optimal")]
    assert list(table) == [("any", "expert"), ("nominal", "BC+DAgger+PPO"),
                           ("anchored, ppo_timesteps=1000", "BC+DAgger+PPO"), ("nominal", "PPO scratch")]
    ratios = np.array(costs) / np.array(experts)
    assert table[("nominal", "BC+DAgger+PPO")]["J_r ratio"] == aggregate(ratios, seed=0)
    assert table[("anchored, ppo_timesteps=1000", "BC+DAgger+PPO")]["J_r ratio"] == aggregate(2 * ratios, seed=0)
    assert table[("any", "expert")]["runs"] == 6 and table[("any", "expert")]["J_r ratio"].iqm == 1.0
    assert table[("nominal", "BC+DAgger+PPO")]["critical push backward [m/s]"] == aggregate([0.1, 0.11, 0.12], seed=0)
    assert table[("anchored, ppo_timesteps=1000", "BC+DAgger+PPO")]["critical push backward [m/s]"].n == 0
    assert table[("nominal", "PPO scratch")]["return"].n == 0
    assert table[("nominal", "PPO scratch")]["seeds"] == [0, 1, 2]


def test_the_command_writes_the_table_and_a_figure_and_refuses_bad_directories(tmp_path, capsys):
    _run(tmp_path / "s", 0, "nominal", 100.0, 120.0, panel=0.2)
    _run(tmp_path / "s", 1, "nominal", 100.0, 130.0, panel=0.3)
    for seed in (0, 1):  # the training curves of each run, as the pipeline writes them
        rows = "".join(f"BC+DAgger+PPO,{k * 2048},{10.0 + k + seed},1000.0\n" for k in range(1, 4))
        (tmp_path / "s" / f"planar7_optimal_nominal_seed{seed}" / "learning_curves.csv").write_text(
            "run,timesteps,episode return,episode length\n" + rows)
    main([str(tmp_path / "s"), "--out", str(tmp_path / "out")])
    assert (tmp_path / "out" / "planar7_optimal_nominal_curves.png").stat().st_size > 0
    text = (tmp_path / "out" / "robot_report.md").read_text()
    assert "## planar7, optimal gait" in text and f"| nominal | BC+DAgger+PPO | 0,1 | {aggregate([1.2, 1.3])} |" in text
    assert (tmp_path / "out" / "planar7_optimal.png").stat().st_size > 0
    saved = json.loads((tmp_path / "out" / "robot_report.json").read_text())
    assert saved["planar7/optimal"]["nominal/BC+DAgger+PPO"]["J_r ratio"]["iqm"] == pytest.approx(1.25)
    for bad in ([str(tmp_path / "missing")], [str(tmp_path / "s"), "--quick"]):
        with pytest.raises(SystemExit):
            main([*bad, "--out", str(tmp_path / "out")])
        assert "directories" in capsys.readouterr().err
    with pytest.raises(ValueError, match="no finished"):
        write_report([tmp_path / "out"], tmp_path / "out2")


def test_the_panels_survival_curves_are_aggregated_per_value_and_tabled(tmp_path):
    """Each ``survival <factor> <value>`` of the runs' panels is aggregated per row over the seeds that
    measured it (a seed without it stays out), values in numeric order; the markdown tables them."""
    for seed, (light, heavy) in enumerate(((1.0, 0.6), (1.0, 0.2), (0.8, 0.4))):
        _run(tmp_path, seed, "nominal", 100.0, 110.0, panel=0.1)
        path = tmp_path / f"planar7_optimal_nominal_seed{seed}" / "status.json"
        status = json.loads(path.read_text())
        status["panels"]["bc_dagger_ppo"].update({"survival mass_scale 1.4": heavy, "survival mass_scale 0.6": light,
                                                 "survival unpushed": 1.0, "push survival backward 0.1": 0.5})
        if seed == 2:
            status["panels"]["bc_dagger_ppo"]["survival action_latency 4"] = 0.0
        path.write_text(json.dumps(status))
    table = robot_tables(read_runs([tmp_path]))[("planar7", "optimal")]
    curves = table[("nominal", "BC+DAgger+PPO")]["curves"]
    assert list(curves) == ["action_latency", "mass_scale"]
    assert [v for v, _ in curves["mass_scale"]] == ["0.6", "1.4"]
    assert dict(curves["mass_scale"])["1.4"] == aggregate([0.6, 0.2, 0.4], seed=0)
    assert dict(curves["action_latency"])["4"].n == 1
    assert table[("any", "expert")]["curves"] == {}
    write_report([tmp_path], tmp_path / "out")
    text = (tmp_path / "out" / "robot_report.md").read_text()
    assert "| action_latency (4) | mass_scale (0.6 / 1.4) |" in text
    light, heavy = (100 * aggregate(v, seed=0).iqm for v in ([1.0, 1.0, 0.8], [0.6, 0.2, 0.4]))
    assert f"| nominal | BC+DAgger+PPO | 0 | {light:.0f} / {heavy:.0f} |" in text
    assert "| any | expert | — |" not in text  # no panel measured the expert here: no row of dashes
    saved = json.loads((tmp_path / "out" / "robot_report.json").read_text())
    assert saved["planar7/optimal"]["nominal/BC+DAgger+PPO"]["curves"]["mass_scale"]["1.4"]["n"] == 3


def test_the_expert_has_a_row_per_control_mode_its_runs_used(tmp_path):
    """pd and residual control are two laws of the expert (their panels differ): one row each."""
    for seed, control in enumerate(("pd", "pd", "residual")):
        _run(tmp_path, seed, "nominal" if control == "pd" else "anchored", 100.0, 110.0)
        name = f"planar7_optimal_{'nominal' if control == 'pd' else 'anchored'}_seed{seed}"
        (tmp_path / name / "config.json").write_text(json.dumps({"control": control}))
    table = robot_tables(read_runs([tmp_path]))[("planar7", "optimal")]
    assert [key for key in table if key[1] == "expert"] == [("any, pd control", "expert"),
                                                            ("any, residual control", "expert")]
    assert table[("any, pd control", "expert")]["runs"] == 2


def test_a_table_shows_the_columns_its_rows_measured(tmp_path):
    """The speed commands' columns appear in a group whose panels measured them (a library gait's) with
    the seeds' aggregate, and not in one whose panels did not."""
    for seed in range(3):
        _run(tmp_path / "s", seed, "nominal", 100.0, 100.0, panel=0.2)
    for seed, error in enumerate((0.01, 0.02, 0.04)):
        name = f"planar7_library_nominal_seed{seed}"
        (tmp_path / "s" / name).mkdir()
        status = json.loads((tmp_path / "s" / f"planar7_optimal_nominal_seed{seed}" / "status.json").read_text())
        status["spec"]["planner"] = "library"
        status["panels"]["bc_dagger_ppo"].update({"command worst speed error": error,
                                                  "command tracks every speed": 1.0})
        (tmp_path / "s" / name / "status.json").write_text(json.dumps(status))
    main([str(tmp_path / "s"), "--out", str(tmp_path / "out")])
    text = (tmp_path / "out" / "robot_report.md").read_text()
    sections = {part.split("\n")[0]: part for part in text.split("## ")[1:]}
    optimal, library = sections["planar7, optimal gait"], sections["planar7, library gait"]
    assert "speed commands" not in optimal and "half steps" not in optimal  # no row measured them
    assert "| speed commands: worst error | speed commands: every grid speed tracked |" in library
    assert f"| {aggregate([0.01, 0.02, 0.04])} | 1 [1, 1] |" in library


def test_the_figure_draws_an_iqm_that_lies_outside_its_interval(tmp_path):
    from train.robot_report import plot
    from train.statistics import Aggregate

    outside = Aggregate(0.3925, 0.39250000000000007, 0.4043, 5)  # measured: five equal pushes' bootstrap
    inside = Aggregate(1.0, 0.99, 1.01, 5)
    table = {("any", "expert"): {"J_r ratio": inside, "critical push backward [m/s]": outside},
             ("randomised", "BC+DAgger+PPO"): {"J_r ratio": inside, "critical push backward [m/s]": inside}}
    plot(table, tmp_path / "figure.png", "a robot")
    assert (tmp_path / "figure.png").stat().st_size > 0


def test_a_seed_run_twice_merges_its_figures_and_the_clones_panels_reach_their_rows(tmp_path):
    """A re-run of the same seed and world in another directory (with a panel) adds its figures to the
    first run's (its survival curves) rather than replacing the row; the later directory wins where
    both measured; the clones' panels (train.panel_stages: ``bc``, ``bc_dagger``) fill their own rows."""
    first, again = tmp_path / "first", tmp_path / "again"
    for seed, push in ((0, 0.3), (1, 0.4)):
        _run(first, seed, "nominal", 100.0, 110.0)
        _run(again, seed, "nominal", 100.0, 120.0, panel=push)
        path = first / f"planar7_optimal_nominal_seed{seed}" / "status.json"
        status = json.loads(path.read_text())
        status["panels"] = {"bc_dagger_ppo": {"survival mass_scale 0.6": 0.2 + 0.2 * seed}}
        path.write_text(json.dumps(status))
        path = again / f"planar7_optimal_nominal_seed{seed}" / "status.json"
        status = json.loads(path.read_text())
        status["summaries"]["BC"] = {"J_r [N^2 m s]": 105.0, "falls per episode": 0.0, "return": 9.5}
        status["panels"]["bc"] = {"critical push backward [m/s]": push / 2}
        path.write_text(json.dumps(status))
    table = robot_tables(read_runs([first, again]))[("planar7", "optimal")]
    tuned, clone = table[("nominal", "BC+DAgger+PPO")], table[("nominal", "BC")]
    assert tuned["seeds"] == [0, 1] and tuned["J_r ratio"] == aggregate([1.2, 1.2], seed=0)  # the later run's
    assert tuned["critical push backward [m/s]"] == aggregate([0.3, 0.4], seed=0)
    assert dict(tuned["curves"]["mass_scale"])["0.6"] == aggregate([0.2, 0.4], seed=0)  # kept from the first
    assert clone["critical push backward [m/s]"] == aggregate([0.15, 0.2], seed=0)
    assert clone["J_r ratio"] == aggregate([1.05, 1.05], seed=0)
