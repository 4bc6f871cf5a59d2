"""Speed-command tracking of a saved policy (train.commands): a residual policy that outputs zero is its
expert (the residual action is added to the expert's law), so its measured speeds equal the expert's
at every grid speed; a policy that bends every joint by 0.3 rad falls and is reported as not tracking;
a policy of a one-gait env is refused."""
from __future__ import annotations

import numpy as np
import pytest
import torch
from stable_baselines3.common.vec_env import DummyVecEnv

from train.commands import markdown, tracking
from train.config import load_config
from train.data import Normalizer, make_env
from train.learning import new_model, save_checkpoint


def _checkpoint(directory, bias: float, planner="library"):
    config = load_config("spejbl", quick=True, planner=planner, control="residual",
                         env_kwargs={"feedforward": True})
    env = make_env(config)
    normalizer = Normalizer.fit([env.reset(seed=s)[0] for s in range(3)])
    model = new_model(config, DummyVecEnv([lambda: make_env(config, normalizer)]))
    with torch.no_grad():  # the mean action is the bias, whatever the observation
        model.policy.action_net.weight.zero_()
        model.policy.action_net.bias.fill_(bias)
    env.close()
    return save_checkpoint(model, normalizer, config, directory / "policy").with_suffix("")


def test_a_zero_residual_policy_tracks_as_its_expert_and_a_bent_one_falls(tmp_path):
    zero = tracking("spejbl", _checkpoint(tmp_path / "zero", 0.0), half_steps=1)
    assert len(zero["rows"]) >= 5
    for row in zero["rows"]:
        assert row["policy"] == row["expert"] and row["policy_fell"] == row["expert_fell"]
    assert zero["tracks_every_speed"] == all(abs(r["expert_error"]) <= 0.1 and not r["expert_fell"]
                                             for r in zero["rows"])
    assert zero["tracks_every_speed"]  # the expert walks every commanded speed (docs/commands_spejbl)
    bent = tracking("spejbl", _checkpoint(tmp_path / "bent", 1.0), half_steps=1)
    assert any(r["policy_fell"] or not np.isfinite(r["policy"]) for r in bent["rows"])
    assert not bent["tracks_every_speed"]
    assert "tracks every grid speed within 10% without a fall: no" in markdown(bent)


def test_a_one_gait_policy_and_bad_tolerances_are_refused(tmp_path):
    path = _checkpoint(tmp_path, 0.0, planner="optimal")
    with pytest.raises(ValueError, match="library"):
        tracking("spejbl", path)
    with pytest.raises(ValueError, match="tolerance"):
        tracking("spejbl", path, tolerance=1.5)
    with pytest.raises(ValueError, match="dany_walker"):
        tracking("dany_walker", path)


def test_the_sweeps_command_metrics_count_a_fall_as_an_infinite_error():
    from train.sweep import command_metrics

    rows = [{"expert_error": 0.02, "expert_fell": False, "policy_error": -0.05, "policy_fell": False},
            {"expert_error": -0.01, "expert_fell": False, "policy_error": float("nan"), "policy_fell": True}]
    result = {"rows": rows, "tolerance": 0.1}
    assert command_metrics(result, "expert") == {"command worst speed error": 0.02, "command tracks every speed": 1.0}
    assert command_metrics(result, "policy") == {"command worst speed error": float("inf"),
                                                 "command tracks every speed": 0.0}
    rows[0]["expert_error"] = 0.12
    assert command_metrics(result, "expert")["command tracks every speed"] == 0.0
