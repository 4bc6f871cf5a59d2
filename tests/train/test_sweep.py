"""The sweep: runs in parallel on a local Ray of 2 CPUs, finished runs skipped, a killed run run again, a
failed run reported with its error while the others finish, and one aggregate report."""
import json

import pytest

from train.sweep import RunSpec, aggregate_report, read_status, sweep

SHORT = {"ppo_n_envs": 1, "ppo_timesteps": 1024, "ppo_n_steps": 512, "critic_warmup_timesteps": 512,
         "dataset_steps": 100, "dagger_steps": 100, "bc_epochs": 4, "eval_steps": 60}
"""A quick run shortened further (each about 20 s here)."""
PANEL = {"seeds": 1, "push_phases": [0.0], "dv_max": 0.2, "resolution": 0.1, "survive_after": 1,
         "curve_half_steps": 2, "factors": {"friction_scale": [0.5, 1.0]}}
"""A robustness panel cut to a few trials."""


@pytest.fixture(scope="module")
def ray_runner():
    from reference.optimal.parallel import RayRunner

    runner = RayRunner(num_cpus=2, verbose=False)
    yield runner
    runner.shutdown()


def test_a_sweep_on_ray_resumes_skips_and_reports(tmp_path, ray_runner):
    # seed 1 fine-tunes under the anchor: its status carries the KL to its clone
    anchored = {**SHORT, "ppo_anchor_kl": 0.1}
    specs = [RunSpec("spejbl", "optimal", seed, quick=True, overrides=anchored if seed == 1 else SHORT,
                     panel=PANEL if seed == 0 else None) for seed in range(3)]
    specs.append(RunSpec("spejbl", "no_such_planner", 0, quick=True, overrides=SHORT))
    # seed 2 finished in an earlier sitting: its status says so (and its numbers are these)
    done = tmp_path / specs[2].name
    done.mkdir()
    earlier = {"state": "done", "spec": {"robot": "spejbl", "planner": "optimal", "seed": 2, "variant": "nominal",
                                         "quick": True, "overrides": SHORT},
               "seconds": 5.0,
               "summaries": {"expert": {"return": 100.0, "half steps": 3.0, "falls per episode": 0.0}}}
    (done / "status.json").write_text(json.dumps(earlier))
    # seed 1 was killed mid-run: files, no status
    killed = tmp_path / specs[1].name
    killed.mkdir()
    (killed / "dataset.npz").write_bytes(b"half a file")

    statuses = sweep(specs, tmp_path, ray_runner, say=lambda *a, **k: None)

    assert [s["state"] for s in statuses] == ["done", "done", "done", "failed"]
    assert statuses[2] == earlier and not (done / "log.txt").exists()  # skipped, untouched
    assert read_status(killed)["state"] == "done"  # run again from its start
    assert "no_such_planner" in statuses[3]["error"]
    assert "Traceback" in (tmp_path / specs[3].name / "log.txt").read_text()
    # the two runs ran at once on the 2 CPUs
    a, b = statuses[0], statuses[1]
    assert a["began"] < b["ended"] and b["began"] < a["ended"]
    for s in statuses[:2]:
        assert set(s["summaries"]) >= {"expert", "BC", "BC+DAgger", "BC+DAgger+PPO", "PPO scratch"}
    # seed 0's run measured the panel of its fine-tuned policy and of the expert, in the nominal task
    panels = statuses[0]["panels"]
    assert set(panels) == {"expert", "bc_dagger_ppo"}
    for metrics in panels.values():
        expected = {"critical push forward [m/s]", "critical push left [m/s]", "survival friction_scale 0.5"}
        assert expected <= set(metrics)
        assert 0.0 <= metrics["critical push backward [m/s]"] <= 0.2
    assert json.loads((tmp_path / specs[0].name / "panel_expert.json").read_text())["base"]["control"] == "pd"
    assert "panels" not in statuses[1]
    assert statuses[1]["anchor KL [nat]"] >= 0 and "anchor KL [nat]" not in statuses[0]
    # one report: the three seeds aggregated, the failure listed with its error
    report = aggregate_report(statuses, tmp_path)
    assert report["spejbl/optimal/nominal"]["seeds"] == [0, 1, 2]
    assert report["spejbl/optimal/nominal"]["policies"]["expert"]["return"]["n"] == 3
    assert report["spejbl/no_such_planner/nominal"]["failed"][0]["error"] == statuses[3]["error"]
    text = (tmp_path / "report.md").read_text()
    assert "3 of 3 runs" in text and "0 of 1 runs" in text and "no_such_planner" in text
    assert "Robustness panel" in text and "| bc_dagger_ppo |" in text
    assert "each survival-curve trial walks 2 half steps" in text  # PANEL's curve_half_steps
    kl = report["spejbl/optimal/nominal"]["anchor KL [nat]"]
    assert kl["n"] == 1 and kl["iqm"] == pytest.approx(statuses[1]["anchor KL [nat]"])
    assert "mean over the second half of fine-tuning [nat]" in text and "(seeds [1])" in text
    # the learning curves of the two runs that left them (seed 2's status is an earlier sitting's)
    assert (tmp_path / "spejbl_optimal_nominal_curves.png").stat().st_size > 0 and "curves.png" in text
    assert not (tmp_path / "spejbl_no_such_planner_nominal_curves.png").exists()
    # started again, nothing is left to run
    again = sweep(specs[:3], tmp_path, ray_runner, say=lambda *a, **k: None)
    assert [s["ended"] for s in again[:2]] == [statuses[0]["ended"], statuses[1]["ended"]]


def test_the_command_line_takes_panel_factors_and_overrides_and_refuses_bad_ones(capsys):
    from train.sweep import parse_command_line

    _, specs = parse_command_line(["--robots", "planar7", "--seeds", "2", "--variants", "residual_timing_lead",
                                   "--panel", "--panel-seeds", "3", "--panel-factors", "friction_scale,mass_scale",
                                   "--overrides", '{"ppo_timesteps": 1000}', "--panel-push-scan", "0,0.1"])
    assert [s.seed for s in specs] == [0, 1] and all(s.overrides == {"ppo_timesteps": 1000} for s in specs)
    from biped_envs.robustness import FACTORS

    assert specs[0].panel == {"seeds": 3, "factors": {"friction_scale": list(FACTORS["friction_scale"]),
                                                      "mass_scale": list(FACTORS["mass_scale"])},
                              "push_scan": [0.0, 0.1]}
    _, plain = parse_command_line(["--robots", "planar7", "--seeds", "1", "--panel"])
    assert plain[0].panel == {"seeds": 10} and plain[0].overrides == {}
    _, longer = parse_command_line(["--robots", "planar7", "--seeds", "1", "--panel", "--panel-half-steps", "20"])
    assert longer[0].panel == {"seeds": 10, "curve_half_steps": 20}
    from biped_envs.robustness import PanelSettings

    assert PanelSettings(**longer[0].panel).curve_half_steps == 20  # as run_panels builds it
    for argv, named in ((["--panel", "--panel-factors", "gravity"], "gravity"),
                        (["--overrides", "not json"], "--overrides"), (["--overrides", "[1, 2]"], "--overrides"),
                        (["--panel-factors", "friction_scale"], "--panel-factors"),
                        (["--panel", "--panel-push-scan", "0,x"], "--panel-push-scan"),
                        (["--panel", "--panel-push-scan", "-0.1"], "--panel-push-scan"),
                        (["--panel-half-steps", "20"], "--panel-half-steps"),
                        (["--panel", "--panel-half-steps", "0"], "--panel-half-steps"),
                        (["--panel-push-scan", "0.1"], "--panel-push-scan"),
                        (["--seeds", "0"], "--seeds"), (["--workers", "0"], "--workers"),
                        # a run's configuration: made for every run before any runs
                        (["--robots", "spejbel"], "spejbel"), (["--planners", "foo"], "planner must be"),
                        (["--variants", "nominal,randomized"], "randomized"),
                        (["--overrides", '{"ppo_timestep": 1}'], "ppo_timestep"),
                        (["--overrides", '{"seed": 3}'], "seed")):
        with pytest.raises(SystemExit):
            parse_command_line(["--robots", "planar7", *argv])
        assert named in capsys.readouterr().err


def test_panel_metrics_carry_the_unpushed_survival_and_the_push_scan():
    from train.sweep import panel_metrics

    result = {"pushes": [{"direction": "forward", "critical_dv": 0.2, "survival_unpushed": 0.8},
                         {"direction": "backward", "critical_dv": 0.1, "survival_unpushed": 0.8}],
              "push_scan": {"forward": [{"dv": 0.0, "survival": 0.8}, {"dv": 0.1, "survival": 0.55}]},
              "curves": {"friction_scale": [{"value": 0.5, "survival": 1.0}]}}
    assert panel_metrics(result) == {"critical push forward [m/s]": 0.2, "critical push backward [m/s]": 0.1,
                                     "survival unpushed": 0.8, "push survival forward 0.0": 0.8,
                                     "push survival forward 0.1": 0.55, "survival friction_scale 0.5": 1.0}
    older = {"pushes": [{"direction": "forward", "critical_dv": 0.2}], "curves": {}}  # a panel of before
    assert panel_metrics(older) == {"critical push forward [m/s]": 0.2}


def test_a_finished_run_made_with_other_settings_is_refused_not_reused(tmp_path):
    """A finished run of the same name whose spec differs (here its panel's trials walked 10 half steps, 20
    are asked) stops the sweep before anything runs, naming the run and the field; the same spec is
    skipped; a field the earlier status leaves out counts as its default."""
    spec = RunSpec("planar7", "optimal", 0, panel={"seeds": 5, "curve_half_steps": 20})
    directory = tmp_path / spec.name
    directory.mkdir()
    earlier = {"state": "done", "seconds": 1.0, "summaries": {},
               "spec": {"robot": "planar7", "planner": "optimal", "seed": 0, "panel": {"seeds": 5}}}
    (directory / "status.json").write_text(json.dumps(earlier))

    class NoRuns:
        def map(self, function, items):
            if items:
                raise AssertionError(f"ran {items}")
            return []

    with pytest.raises(ValueError, match=r"curve_half_steps.*panel|panel.*curve_half_steps"):
        sweep([spec], tmp_path, NoRuns(), say=lambda *a, **k: None)
    earlier["spec"]["panel"]["curve_half_steps"] = 20
    (directory / "status.json").write_text(json.dumps(earlier))
    (status,) = sweep([spec], tmp_path, NoRuns(), say=lambda *a, **k: None)
    assert status == earlier
