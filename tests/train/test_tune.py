"""The scratch baseline's hyperparameter search: seeded draws inside the space, trials that train and are
scored, the best one written as config lines the pipeline accepts, finished trials skipped, a failed
trial reported while the others finish; and the PPO overrides reaching the model."""
import numpy as np
import pytest
import tomllib
import torch

import train.tune as tune
from train.config import load_config
from train.data import Normalizer, make_env
from train.learning import make_vec_env, new_model


def test_draws_are_seeded_per_trial_and_inside_the_space():
    first = [tune.draw_trial(0, k) for k in range(40)]
    assert first == [tune.draw_trial(0, k) for k in range(40)]
    assert tune.draw_trial(1, 0) != first[0]
    for draw in first:
        assert set(draw) == set(tune.SEARCH_SPACE)
        for name, value in draw.items():
            assert tune.SEARCH_SPACE[name].contains(value), (name, value)
    for name, dim in tune.SEARCH_SPACE.items():  # the draws cover the space, not one corner of it
        seen = [d[name] for d in first]
        if dim.kind == "choice":
            assert set(seen) == set(dim.values), name
        else:
            span = np.log(dim.high / dim.low) if dim.kind == "log" else dim.high - dim.low
            spread = np.ptp(np.log(seen)) if dim.kind == "log" else np.ptp(seen)
            assert spread > 0.7 * span, name


def test_ppo_overrides_reach_the_model():
    config = load_config("spejbl", quick=True)
    env_config = config.scratch()
    probe = make_env(env_config)
    size = probe.observation_space.shape[0]
    probe.close()
    vec = make_vec_env(env_config, Normalizer(np.zeros(size), np.ones(size)), n_envs=1)
    model = new_model(env_config, vec, learning_rate=1e-4, target_kl="off", log_std_init=-1.5, n_epochs=7,
                      clip_range=0.3, gamma=0.98)
    assert model.target_kl is None and model.n_epochs == 7 and model.gamma == 0.98
    assert model.learning_rate == 1e-4 and model.clip_range(1.0) == 0.3
    assert torch.allclose(model.policy.log_std, torch.full_like(model.policy.log_std, -1.5))
    plain = new_model(env_config, vec)  # the fine-tuning's settings
    assert plain.target_kl == config.ppo_target_kl and plain.learning_rate == config.ppo_learning_rate
    with pytest.raises(ValueError, match="bogus"):
        new_model(env_config, vec, bogus=1)
    vec.close()
    with pytest.raises(ValueError, match="scratch_ppo"):
        load_config("spejbl", scratch_ppo={"learning_rate": 1e-3, "lr": 1e-3})


def test_search_scores_trials_writes_the_best_resumes_and_reports_a_failure(tmp_path, monkeypatch):
    config = load_config("spejbl", quick=True, ppo_n_steps=256, eval_steps=50, dataset_steps=100,
                         scratch_env_kwargs={"pd_center": "nominal", "feedforward": False})  # a bool for the TOML
    good = tune.draw_trial(0, 0)
    draws = {0: good, 1: {**good, "learning_rate": 1e-4, "pd_scale": 0.5}, 2: {**good, "bogus": 1.0}}
    monkeypatch.setattr(tune, "draw_trial", lambda seed, k, space=None: draws[k])
    messages = []
    statuses = tune.search(config, 3, 512, tmp_path, say=lambda *a, **k: messages.append(a[0]))
    assert [s["state"] for s in statuses] == ["done", "done", "failed"]
    assert "bogus" in statuses[2]["error"]
    for s in statuses[:2]:  # scored by the nominal evaluation's mean return, a real number
        assert np.isfinite(s["objective"]) and s["objective"] == s["summary"]["return"]
        assert s["curve"] and s["curve"][-1][0] >= 512
    best = max(statuses[:2], key=lambda s: s["objective"])
    lines = tomllib.loads((tmp_path / "best.toml").read_text())
    assert lines["scratch_ppo"]["learning_rate"] == best["draw"]["learning_rate"]
    assert lines["scratch_env_kwargs"] == {"pd_center": "nominal", "feedforward": False,
                                           "pd_scale": best["draw"]["pd_scale"]}
    reread = load_config("spejbl", quick=True, **lines)  # the lines are a valid config
    assert reread.scratch().env_kwargs["pd_scale"] == best["draw"]["pd_scale"]
    assert reread.scratch_ppo == {k: v for k, v in best["draw"].items() if k != "pd_scale"}
    rows = (tmp_path / "trials.csv").read_text().splitlines()
    assert len(rows) == 4 and rows[3].split(",")[1] == "failed"
    # started again: the two finished trials are skipped, the failed one runs again (and fails again)
    messages.clear()
    again = tune.search(config, 3, 512, tmp_path, say=lambda *a, **k: messages.append(a[0]))
    assert "2 done already, 1 to run" in messages[0]
    assert [s["objective"] for s in again[:2]] == [s["objective"] for s in statuses[:2]]
    # a changed configuration is not the same trial: run again
    messages.clear()
    tune.search(load_config("spejbl", quick=True, ppo_n_steps=256, eval_steps=40, dataset_steps=100), 1, 512,
                tmp_path, say=lambda *a, **k: messages.append(a[0]))
    assert "0 done already, 1 to run" in messages[0]
    with pytest.raises(ValueError, match="trials"):
        tune.search(config, 0, 512, tmp_path)
    with pytest.raises(ValueError, match="null|None"):
        tune._toml_line("x", {"target_kl": None})
