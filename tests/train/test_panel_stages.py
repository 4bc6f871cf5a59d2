"""The clones' panels on a finished sweep run: the fine-tuned policy's trials, the checkpoint asked for,
merged into the run's status and report in the pipeline's order; resumable; other settings refused."""
import json
from functools import partial

import pytest

from train.panel_curves import controllers_of
from train.panel_stages import main, stage_sweep
from train.sweep import RunSpec, jsonable, read_status, sweep

from .short_runs import SHORT

QUIET = {"log": lambda *a, **k: None}


def test_the_clones_panels_run_the_fine_tuned_policys_trials_and_join_the_report(finished_sweep):
    from biped_envs.robustness import Panel, PanelSettings
    from train.robustness import policy_controller

    out, run = finished_sweep
    tuned = json.loads((run / "panel_bc_dagger_ppo.json").read_text())
    spent = stage_sweep(out, **QUIET)
    assert set(spent[run.name]) == {"bc", "bc_dagger"} and min(spent[run.name].values()) > 0
    status = read_status(run)
    for stage in ("bc", "bc_dagger"):
        panel = json.loads((run / f"panel_{stage}.json").read_text())
        assert panel["settings"] == tuned["settings"] and panel["base"] == tuned["base"]
        assert [p["direction"] for p in panel["pushes"]] == [p["direction"] for p in tuned["pushes"]]
        assert status["panels"][stage]["critical push forward [m/s]"] == panel["pushes"][0]["critical_dv"]
        friction = panel["curves"]["friction_scale"]
        assert status["panels"][stage]["survival friction_scale 0.2"] == friction[0]["survival"]
    # the bc row is bc's checkpoint: a panel of that checkpoint on the same settings finds the same, bit for bit
    fresh = Panel("biped_envs/SpejblWalk-v2", tuned["base"], partial(policy_controller, str(run / "bc")),
                  PanelSettings.from_dict(tuned["settings"]), workers=1, **QUIET).run()
    saved = json.loads((run / "panel_bc.json").read_text())
    assert json.loads(json.dumps(jsonable(fresh["pushes"]))) == saved["pushes"]
    assert json.loads(json.dumps(jsonable(fresh["curves"]))) == saved["curves"]
    # the report's panel table: the expert, then the checkpoints in the order the pipeline makes them
    report = (out / "report.md").read_text()
    rows = [line.split("|")[1].strip() for line in report.splitlines()
            if line.startswith("| ") and "critical push" not in line and line.split("|")[1].strip()
            in ("expert", "bc", "bc_dagger", "bc_dagger_ppo")]
    assert rows[-4:] == ["expert", "bc", "bc_dagger", "bc_dagger_ppo"]
    assert "bc" in json.loads((out / "report.json").read_text())["spejbl/optimal/nominal"]["policies"]["panel"]
    # train.panel_curves now extends the clones' panels too, so that they keep sharing the trials
    assert controllers_of(run) == ["expert", "bc_dagger_ppo", "bc", "bc_dagger"]
    # done already: skipped
    assert stage_sweep(out, **QUIET)[run.name] == {"bc": 0.0, "bc_dagger": 0.0}


def test_a_clone_panel_of_other_settings_is_refused_and_bad_arguments_named(finished_sweep, tmp_path, capsys):
    out, run = finished_sweep
    stage_sweep(out, stages=("bc",), **QUIET)  # skipped or measured: the first test may have run it
    path = run / "panel_bc.json"
    original = path.read_text()
    panel = json.loads(original)
    panel["settings"]["seeds"] = 3
    path.write_text(json.dumps(panel))
    try:
        with pytest.raises(ValueError, match="other settings"):
            stage_sweep(out, stages=("bc",), **QUIET)
    finally:
        path.write_text(original)
    for argv, message in (([str(out), "--stages", "bc,ppo"], "--stages"),
                          ([str(out), "--stages", "bc_dagger_ppo"], "has its panel from the sweep"),
                          ([str(out), "--workers", "0"], "--workers must be >= 1"),
                          ([str(tmp_path / "nowhere")], "does not exist")):
        with pytest.raises(SystemExit):
            main(argv)
        assert message in capsys.readouterr().err


def test_a_run_without_a_panel_is_named(tmp_path):
    (status,) = sweep([RunSpec("spejbl", "optimal", 0, quick=True, overrides=SHORT)], tmp_path,
                      say=lambda *a, **k: None)
    assert status["state"] == "done"
    with pytest.raises(ValueError, match="no panel of 'bc_dagger_ppo'"):
        stage_sweep(tmp_path, **QUIET)
