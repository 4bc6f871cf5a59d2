"""The robustness panel: deterministic, separating controllers, one code path for experts and policies."""
import json
from functools import partial

import numpy as np
import pytest

from biped_envs.registry import ENV_IDS
from biped_envs.robustness import Panel, PanelSettings, expert_controller, factor_kwargs, markdown, zero_controller
from train.robustness import policy_controller

QUICK = PanelSettings(seeds=2, push_phases=(0.0, 0.5), resolution=0.04, factors={})
DANY = ENV_IDS["dany_walker"]


def _critical(base, factory, direction="forward", workers=2):
    panel = Panel(DANY, base, factory, QUICK, workers=workers, log=lambda *a, **k: None)
    try:
        return panel.critical_push(direction)["critical_dv"]
    finally:
        panel.close()


def test_the_panel_separates_the_expert_from_pd_on_the_reference_alone():
    """The expert (PD on the reference plus the planned torques) survives a harder forward push than the
    env's PD holding the reference without them."""
    expert = _critical({"planner": "optimal"}, expert_controller)
    pd_only = _critical({"planner": "optimal", "feedforward": False}, zero_controller)
    assert pd_only + 0.05 < expert


def test_the_panel_is_deterministic_for_a_seed():
    settings = PanelSettings(seeds=2, push_phases=(0.25,), factors={"mass_scale": (0.8, 1.2)}, curve_half_steps=3)
    runs = []
    for workers in (1, 2):
        panel = Panel(DANY, {"planner": "cubic"}, expert_controller, settings, workers=workers,
                      log=lambda *a, **k: None)
        runs.append((panel.push_survival("left", 0.2), panel.curve("mass_scale")))
        panel.close()
    assert runs[0] == runs[1]


def test_a_policy_checkpoint_runs_through_the_same_trials(tmp_path):
    """An (untrained) policy saved in the pipeline's format is measured by the same panel: its critical
    push and curve come back, and the report names them."""
    from train.config import load_config
    from train.data import Normalizer, make_env
    from train.learning import make_vec_env, new_model, save_checkpoint

    config = load_config("dany_walker", quick=True)
    env = make_env(config)
    obs = np.stack([env.reset(seed=s)[0] for s in range(4)])
    env.close()
    normalizer = Normalizer.fit(obs)
    vec = make_vec_env(config, normalizer, n_envs=1)
    model = new_model(config, vec)
    save_checkpoint(model, normalizer, config, tmp_path / "policy")
    vec.close()
    settings = PanelSettings(seeds=1, push_phases=(0.0,), resolution=0.2, factors={"friction_scale": (1.0,)},
                             curve_half_steps=2)
    panel = Panel(DANY, {"planner": config.planner, "control": config.control},
                  partial(policy_controller, str(tmp_path / "policy")), settings, workers=1, log=lambda *a, **k: None)
    result = panel.run()
    assert result["pushes"][0]["direction"] == "forward" and 0.0 <= result["pushes"][0]["critical_dv"] <= 1.5
    assert result["curves"]["friction_scale"][0]["survival"] in (0.0, 1.0)
    assert "critical push" in markdown(result, "policy")


@pytest.mark.parametrize("name, value, expected", [
    ("mass_scale", 1.2, {"mass_scale": (1.2, 1.2)}), ("mass_scale", 1.0, {}),
    ("action_latency", 2, {"action_latency": 2, "action_latency_min": 2}), ("roughness", 0.01, {"roughness": 0.01})])
def test_factor_settings_are_env_keywords(name, value, expected):
    assert factor_kwargs(name, value) == expected


def _curve(factor, pairs):
    return [{"factor": factor, "value": v, "survival": s, "speed_ratio": 1.0, "margin_mean": 0.02, "J_r": 1.0,
             "margin_min": 0.01} for v, s in pairs]


def test_the_summary_reports_the_unbroken_range_held_around_the_nominal_value():
    """held_range: the run of values at >= 80 % through the nominal one (a survived value beyond a failed
    one does not extend it), None when the nominal world already fails; summary: one row per panel,
    the pushes' note when the unpushed walk fails."""
    from biped_envs.robustness import FACTORS, held_range, summary

    curve = _curve("friction_scale", [(0.2, 0.9), (0.35, 0.5), (0.5, 0.8), (0.75, 1.0), (1.0, 1.0)])
    assert held_range(curve) == (0.5, 1.0)
    assert held_range(_curve("mass_scale", [(0.8, 1.0), (1.0, 0.7), (1.2, 1.0)])) is None
    assert held_range(_curve("action_latency", [(0, 0.8), (1, 0.79)])) == (0, 0)
    result = {"pushes": [{"direction": "forward", "critical_dv": 0.0, "note": "falls without a push"}],
              "curves": {f: _curve(f, [(v, 1.0) for v in values]) for f, values in FACTORS.items()},
              "trials": 10, "seconds": 60.0}
    result["curves"]["friction_scale"] = curve
    rows = summary({("planar7", "lipm"): result}).splitlines()
    assert len(rows) == 3 and "| 0.5–1.0 |" in rows[2] and "unpushed" in rows[2]


def test_action_noise_is_a_factor_on_request_and_topples_a_held_reference():
    """planar7's PD holding the reference (zero action, residual control) walks 3 half steps without noise
    and falls with action noise of 0.3 (x 0.3 rad on its set points); curves only, no pushes."""
    assert factor_kwargs("action_noise", 0.0) == {} and factor_kwargs("action_noise", 0.03) == {"action_noise": 0.03}
    settings = PanelSettings(seeds=2, factors={"action_noise": (0.0, 0.3)}, curve_half_steps=3, pushes=False)
    panel = Panel(ENV_IDS["planar7"], {"planner": "optimal"}, zero_controller, settings, workers=1,
                  log=lambda *a, **k: None)
    result = panel.run()
    assert result["pushes"] == []
    survival = [c["survival"] for c in result["curves"]["action_noise"]]
    assert survival == [1.0, 0.0]
    assert "action_noise" in markdown(result, "planar7")
    with pytest.raises(ValueError, match="factors"):
        PanelSettings(factors={"gravity": (1.0,)})


def test_a_workers_envs_are_reused_for_a_policy_factory_unpickled_per_trial(tmp_path):
    """A pool unpickles the controller factory for each task: a partial of the same checkpoint must find
    the env and controller the worker made for the first trial (not a new env per trial)."""
    import pickle

    import biped_envs.robustness as panel_module
    from biped_envs.robustness import Trial, run_trial
    from train.robustness import controller_for

    factory = controller_for("expert", str(tmp_path / "policy"))
    assert panel_module.factory_key(pickle.loads(pickle.dumps(factory))) == panel_module.factory_key(factory)
    _CALLS.clear()
    counted = partial(_counting_controller, "tag")
    before = len(panel_module._ENVS)
    trial = Trial("curve", ("curve", "mass_scale", 1.0), (), 0, None, 0.2)
    for _ in range(3):
        run_trial(DANY, (("planner", "cubic"),), pickle.loads(pickle.dumps(counted)), trial)
    assert len(panel_module._ENVS) == before + 1 and len(_CALLS) == 1


_CALLS = []


def _counting_controller(tag, env):
    _CALLS.append(tag)
    return zero_controller(env)


def test_the_waiting_clock_runs_through_the_panel_command(tmp_path):
    """``--controller waiting_clock --timing-scale``: the hand-made timing law on the panel's trials;
    without the timing entry the command refuses it."""
    from train.robustness import main

    main(["--robot", "planar7", "--controller", "waiting_clock", "--timing-scale", "0.5", "--seeds", "1",
          "--workers", "1", "--factors", "mass_scale", "--no-pushes", "--out", str(tmp_path)])
    (saved,) = tmp_path.glob("planar7_optimal_waiting_clock*.json")
    result = json.loads(saved.read_text())
    assert result["base"]["timing_scale"] == 0.5
    nominal = [c for c in result["curves"]["mass_scale"] if c["value"] == 1.0][0]
    assert nominal["survival"] == 1.0 and 0.9 < nominal["speed_ratio"] < 1.1
    with pytest.raises(ValueError, match="timing_scale"):
        main(["--robot", "planar7", "--controller", "waiting_clock", "--seeds", "1", "--workers", "1",
              "--factors", "mass_scale", "--no-pushes", "--out", str(tmp_path)])


def test_env_keywords_reach_a_controllers_panel_and_bad_ones_are_refused(tmp_path, capsys):
    """``--env-kwargs``: more gym.make keywords for a controller's env (the waiting clock over the feet);
    a JSON value that is not an object, and keywords beside a policy (which runs in its own config's
    env), are refused naming the flag."""
    from train.robustness import main

    main(["--robot", "planar7", "--controller", "waiting_clock", "--timing-scale", "0.5", "--env-kwargs",
          '{"reference_lead_frame": "feet"}', "--seeds", "1", "--workers", "1", "--factors", "mass_scale",
          "--no-pushes", "--out", str(tmp_path)])
    (saved,) = tmp_path.glob("planar7_optimal_waiting_clock*.json")
    result = json.loads(saved.read_text())
    assert result["base"]["reference_lead_frame"] == "feet"
    nominal = [c for c in result["curves"]["mass_scale"] if c["value"] == 1.0][0]
    assert nominal["survival"] == 1.0
    for bad in (["--env-kwargs", "[1]"], ["--env-kwargs", '{"timing_scale": 0.5}', "--policy", "runs/x"]):
        with pytest.raises(SystemExit):
            main(["--robot", "planar7", *bad, "--out", str(tmp_path)])
        assert "--env-kwargs" in capsys.readouterr().err


def test_unknown_factors_are_refused_naming_them(capsys):
    """``--factors`` with a name that is no factor exits naming it (it used to run an empty curve), as the
    sweep's ``--panel-factors`` does; a known extra factor is selected with its values."""
    from biped_envs.robustness import EXTRA_FACTORS, FACTORS, select_factors
    from train.robustness import main

    with pytest.raises(SystemExit):
        main(["--robot", "planar7", "--factors", "mass_scale,gravity", "--seeds", "1", "--workers", "1"])
    error = capsys.readouterr().err
    assert "--factors" in error and "gravity" in error
    assert select_factors("action_noise,mass_scale") == {"action_noise": EXTRA_FACTORS["action_noise"],
                                                         "mass_scale": FACTORS["mass_scale"]}
    assert select_factors(None) == FACTORS
    with pytest.raises(ValueError, match="unknown"):
        select_factors("")


def test_the_push_scan_and_the_unpushed_survival_are_measured_once_and_reported():
    """The unpushed walk from the push trials' start is measured once for every direction and recorded
    with each critical push; the scan's sizes the bisection already ran are not run again; a push of
    1.5 m/s topples the expert where it walks unpushed; the report shows both."""
    settings = PanelSettings(seeds=2, push_phases=(0.0, 0.5), resolution=0.04, factors={}, push_scan=(0.0, 1.5))
    panel = Panel(DANY, {"planner": "cubic"}, expert_controller, settings, workers=1, log=lambda *a, **k: None)
    try:
        forward = panel.critical_push("forward")
        after_forward = panel.trials_run
        assert panel.push_survival("backward", 0.0) == forward["survival_unpushed"] == 1.0
        assert panel.trials_run == after_forward  # the unpushed trials are every direction's
        assert panel.scan("forward") == [{"dv": 0.0, "survival": 1.0}, {"dv": 1.5, "survival": 0.0}]
        assert panel.trials_run == after_forward  # 1.5 m/s is the bisection's upper end, already run
        assert panel.push_survival("forward", forward["critical_dv"]) >= settings.threshold
    finally:
        panel.close()
    result = {"pushes": [forward], "push_scan": {"forward": panel.scan("forward")}, "curves": {}, "trials": 0,
              "seconds": 0.0}
    text = markdown(result, "dany")
    assert "| survival unpushed (the push trials' start) | 100% |" in text
    assert "Push survival forward: 0 m/s: 100%, 1.5 m/s: 0%" in text
    with pytest.raises(ValueError, match="push_scan"):
        PanelSettings(push_scan=(0.1, -0.1))
    for bad in (0, 2.5, True):  # the curve trials' length: whole half steps, at least one
        with pytest.raises(ValueError, match="curve_half_steps"):
            PanelSettings(curve_half_steps=bad)


def test_the_command_scans_the_unpushed_start_alone_and_refuses_empty_or_bad_panels(tmp_path, capsys):
    """``--no-pushes --no-curves --push-scan 0 --push-phases 0``: only the unpushed walks from the cycle's
    start, one trial per seed for both directions; panels measuring nothing or with phases outside
    [0, 1) are refused naming the flags."""
    from train.robustness import main

    main(["--robot", "planar7", "--seeds", "2", "--workers", "1", "--no-pushes", "--no-curves", "--push-scan", "0",
          "--push-phases", "0", "--out", str(tmp_path)])
    (saved,) = tmp_path.glob("planar7_optimal_expert_nopushes_nocurves_scan.json")
    result = json.loads(saved.read_text())
    assert result["trials"] == 2 and result["curves"] == {} and result["pushes"] == []
    unpushed = [{"dv": 0.0, "survival": 1.0}]
    assert result["push_scan"] == {"forward": unpushed, "backward": unpushed}
    for bad, named in ((["--no-pushes", "--no-curves"], "--push-scan"), (["--no-curves", "--factors", "mass_scale"],
                       "--factors"), (["--push-scan", "0", "--push-phases", "1"], "push_phases")):
        with pytest.raises(SystemExit):
            main(["--robot", "planar7", *bad, "--out", str(tmp_path)])
        assert named in capsys.readouterr().err


def test_a_library_trials_speed_is_measured_against_its_commanded_reference():
    """A library env's reference walks at its commands, not at one gait's speed: the expert walking a
    constant command (the slowest commandable speed, far from the library gait the env reports as its
    own) keeps to it, so its speed ratio is near 1."""
    from biped_envs.robustness import Trial, run_trial

    env_id = ENV_IDS["planar7"]
    settings = (("control", "residual"), ("feedforward", True), ("planner", "library"))
    import gymnasium as gym

    env = gym.make(env_id, **dict(settings))
    slowest, own = float(env.unwrapped.commands.speeds[0]), env.unwrapped.gait.speed
    env.close()
    assert slowest < 0.6 * own  # the case that tells the two reference speeds apart
    trial = Trial("curve", ("curve", "command", slowest), (("command", slowest),), 0, None, 4)
    result = run_trial(env_id, settings, expert_controller, trial)
    assert result["survived"] and 0.9 < result["speed_ratio"] < 1.1, result


def test_the_command_runs_a_library_experts_panel(tmp_path):
    """``--planner library``: the library env's expert through the panel's trials, its speed against its
    commanded reference."""
    from train.robustness import main

    main(["--robot", "dany_walker", "--planner", "library", "--seeds", "1", "--workers", "1", "--factors",
          "mass_scale", "--no-pushes", "--out", str(tmp_path)])
    (saved,) = tmp_path.glob("dany_walker_library_expert*.json")
    result = json.loads(saved.read_text())
    assert result["base"]["planner"] == "library"
    nominal = [c for c in result["curves"]["mass_scale"] if c["value"] == 1.0][0]
    assert nominal["survival"] == 1.0 and 0.9 < nominal["speed_ratio"] < 1.1


def test_the_command_sets_the_curve_trials_half_steps_and_refuses_a_bad_count(tmp_path, capsys):
    """``--curve-half-steps N`` reaches the panel's settings (its trials walk N half steps), the panel is
    saved under its own name beside the default one; 0 half steps is refused naming the flag."""
    from train.robustness import main

    main(["--robot", "planar7", "--seeds", "1", "--workers", "1", "--factors", "friction_scale",
          "--no-pushes", "--curve-half-steps", "1", "--out", str(tmp_path)])
    (saved,) = tmp_path.glob("*.json")
    assert saved.name == "planar7_optimal_expert_friction_scale_1hs.json"
    result = json.loads(saved.read_text())
    assert result["settings"]["curve_half_steps"] == 1
    nominal = [c for c in result["curves"]["friction_scale"] if c["value"] == 1.0][0]
    assert nominal["survival"] == 1.0
    with pytest.raises(SystemExit):
        main(["--robot", "planar7", "--factors", "friction_scale", "--curve-half-steps", "0", "--out", str(tmp_path)])
    assert "--curve-half-steps" in capsys.readouterr().err


def test_panel_settings_come_back_from_their_json_and_an_unknown_key_is_named():
    from dataclasses import asdict

    settings = PanelSettings(seeds=3, push_phases=(0.0, 0.5), curve_half_steps=20, push_scan=(0.1, 0.2),
                             factors={"friction_scale": (0.5, 1.0), "mass_scale": (0.8,)})
    assert PanelSettings.from_dict(json.loads(json.dumps(asdict(settings)))) == settings
    with pytest.raises(ValueError, match="no field 'trials'"):
        PanelSettings.from_dict({"seeds": 3, "trials": 4})
