"""More survival curves on a finished sweep run: merged into its panels, status and report, on the same
trials as a panel that measured them from the start; resumable; mismatched trial counts refused."""
import json

import pytest

from train.panel_curves import extend_sweep, main
from train.sweep import RunSpec, jsonable, read_status, sweep

from .short_runs import SHORT


def test_curves_are_added_to_every_panel_of_a_finished_run_and_its_report(finished_sweep):
    from biped_envs.robustness import Panel, PanelSettings, expert_controller

    out, run = finished_sweep
    before = {name: json.loads((run / f"panel_{name}.json").read_text()) for name in ("expert", "bc_dagger_ppo")}
    spent = extend_sweep(out, {"mass_scale": (1.0, 2.5)}, log=lambda *a, **k: None)
    assert set(spent[run.name]) == {"expert", "bc_dagger_ppo"} and min(spent[run.name].values()) > 0
    status = read_status(run)
    for name, old in before.items():
        panel = json.loads((run / f"panel_{name}.json").read_text())
        assert panel["pushes"] == old["pushes"] and panel["curves"]["friction_scale"] == old["curves"]["friction_scale"]
        assert [p["value"] for p in panel["curves"]["mass_scale"]] == [1.0, 2.5]
        assert panel["extensions"][0]["factors"] == ["mass_scale"] and panel["trials"] == old["trials"] + 4
        # a curve's nominal point is the nominal world's trials, whichever factor it belongs to
        nominal = panel["curves"]["mass_scale"][0]
        assert nominal["survival"] == old["curves"]["friction_scale"][1]["survival"]
        assert nominal["J_r"] == old["curves"]["friction_scale"][1]["J_r"]  # bit for bit (None: none walked)
        assert status["panels"][name]["survival mass_scale 2.5"] == panel["curves"]["mass_scale"][1]["survival"]
        assert status["panels"][name]["critical push backward [m/s]"] == old["pushes"][1]["critical_dv"]
    # the merged curve is what a panel measuring it from the start finds on the same trials
    fresh = Panel("biped_envs/SpejblWalk-v2", before["expert"]["base"], expert_controller,
                  PanelSettings(seeds=2, factors={"mass_scale": (1.0, 2.5)}, pushes=False, curve_half_steps=2),
                  log=lambda *a, **k: None).run()
    merged = json.loads((run / "panel_expert.json").read_text())["curves"]["mass_scale"]
    assert [(p["survival"], p["J_r"]) for p in jsonable(fresh["curves"]["mass_scale"])] == \
        [(p["survival"], p["J_r"]) for p in merged]
    assert merged[0]["survival"] == 1.0 and merged[0]["J_r"] > 0  # the expert walks the nominal world
    assert "survival mass_scale 2.5" in (out / "report.md").read_text()
    # nothing left to add: skipped
    again = extend_sweep(out, {"mass_scale": (1.0, 2.5)}, log=lambda *a, **k: None)
    assert again[run.name] == {"expert": 0.0, "bc_dagger_ppo": 0.0}


def test_a_panels_trial_count_is_kept_and_bad_arguments_are_refused(finished_sweep, tmp_path, capsys):
    out, run = finished_sweep
    with pytest.raises(ValueError, match="measured 2 trials a setting, asked for 3"):
        extend_sweep(out, {"motor_strength": (0.4,)}, seeds=3, log=lambda *a, **k: None)
    for argv, message in (([str(out), "--factors", "mass_scale,gravity"], "gravity"),
                          ([str(tmp_path / "nowhere"), "--factors", "mass_scale"], "does not exist"),
                          ([str(out), "--factors", "mass_scale", "--seeds", "0"], "--seeds must be >= 1")):
        with pytest.raises(SystemExit):
            main(argv)
        assert message in capsys.readouterr().err


def test_a_run_without_a_panel_gets_one_of_curves_and_the_expert_once_per_configuration(tmp_path):
    specs = [RunSpec("spejbl", "optimal", seed, quick=True, overrides=SHORT) for seed in (0, 1)]
    statuses = sweep(specs, tmp_path, say=lambda *a, **k: None)
    assert all(s["state"] == "done" and "panels" not in s for s in statuses)
    with pytest.raises(ValueError, match="give seeds"):
        extend_sweep(tmp_path, {"mass_scale": (1.0,)}, log=lambda *a, **k: None)
    spent = extend_sweep(tmp_path, {"mass_scale": (1.0,)}, seeds=2, expert=True, log=lambda *a, **k: None)
    assert set(spent[specs[0].name]) == {"expert", "bc_dagger_ppo"} and set(spent[specs[1].name]) == {"bc_dagger_ppo"}
    panel = json.loads((tmp_path / specs[0].name / "panel_expert.json").read_text())
    assert panel["pushes"] == [] and panel["settings"]["seeds"] == 2 and panel["trials"] == 2
    assert panel["curves"]["mass_scale"][0]["survival"] == 1.0  # the expert walks its nominal world's 10 half steps
    second = read_status(tmp_path / specs[1].name)["panels"]["bc_dagger_ppo"]
    assert second["survival mass_scale 1.0"] in (0.0, 0.5, 1.0)  # two trials
    # asked again, the expert is not measured a second time in the other run
    assert extend_sweep(tmp_path, {"mass_scale": (1.0,)}, expert=True, log=lambda *a, **k: None) == \
        {specs[0].name: {"expert": 0.0, "bc_dagger_ppo": 0.0}, specs[1].name: {"bc_dagger_ppo": 0.0}}
